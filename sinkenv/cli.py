"""The ``sinkenv`` command line: ``bench`` (the main job) and ``render``."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from tqdm import tqdm


def _slopes(text: str) -> list[float]:
    try:
        return [float(s) for s in text.split(",") if s.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError(f"--slopes must be comma-separated numbers in deg, got {text!r}") from None


def _cmd_bench(args: argparse.Namespace) -> int:
    from sinkenv.bench import BenchCase, format_table
    from sinkenv.io import write_json_atomic

    cases = [BenchCase(slope_deg=s, entry=args.entry, gravity=args.gravity, backend=args.backend,
                       peak_load=args.peak_load, rate=args.rate, timestep=args.timestep)
             for s in args.slopes]
    results = [c.run() for c in tqdm(cases, desc="bench", unit="case", disable=args.quiet)]
    print(format_table(results))
    dicts = [r.as_dict() for r in results]
    if args.json:
        write_json_atomic(args.json, {"cases": dicts})
        print(f"wrote {args.json}")
    if args.plot:
        from sinkenv.plots import plot_load_sinkage
        plot_load_sinkage(dicts, args.plot, title=f"{args.entry} entry, {args.backend} ground")
        print(f"wrote {args.plot}")
    return 0


def _cmd_render(args: argparse.Namespace) -> int:
    import mujoco

    from sinkenv.bench_sim import GripperBench
    from sinkenv.render import render_rgb, save_png

    bench = GripperBench(slope_deg=args.slope, clearance=0.002)
    mujoco.mj_forward(bench.model, bench.data)
    path = save_png(render_rgb(bench.model, bench.data, args.width, args.height), args.out)
    print(f"wrote {path}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="sinkenv", description="Sinkage of the SCAR-E gripper foot in granular soil.")
    sub = ap.add_subparsers(dest="command", required=True)

    b = sub.add_parser("bench", help="run the bench protocol (load-sinkage curves at given slopes)")
    b.add_argument("--slopes", type=_slopes, default=[0.0, 15.0, 25.0, 35.0], help="deg, comma-separated")
    b.add_argument("--entry", choices=["slow", "fast"], default="fast")
    b.add_argument("--gravity", default="earth", help="earth | moon | mars | m/s^2")
    b.add_argument("--backend", choices=["rigid"], default="rigid", help="ground model")
    b.add_argument("--peak-load", type=float, default=None, help="N (default: 66 N x g/9.81)")
    b.add_argument("--rate", type=float, default=None, help="fast-entry load rate, N/s")
    b.add_argument("--timestep", type=float, default=None, help="MuJoCo time step, s")
    b.add_argument("--json", type=Path, default=None)
    b.add_argument("--plot", type=Path, default=None)
    b.add_argument("--quiet", action="store_true", help="no progress bar")
    b.set_defaults(func=_cmd_bench)

    r = sub.add_parser("render", help="offscreen PNG of the gripper in its resting pose")
    r.add_argument("--out", type=Path, required=True)
    r.add_argument("--slope", type=float, default=0.0, help="ground slope, deg")
    r.add_argument("--width", type=int, default=960)
    r.add_argument("--height", type=int, default=720)
    r.set_defaults(func=_cmd_render)
    return ap


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return int(args.func(args))
    except (ValueError, RuntimeError, FileNotFoundError) as exc:
        print(f"sinkenv {args.command}: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    raise SystemExit(main())
