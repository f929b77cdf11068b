"""The angle of repose as an ensemble: many heaps (seeds), mean and 95 % CI, per code target.

Each heap is one sample of a chaotic process: its angle depends on the seed and on the
rounding of the compiled code (numba compiles for the host CPU; ``NUMBA_CPU_NAME=generic``
compiles other code for the same source on the same machine). This script runs heaps one by
one, writes every finished heap into the JSON at once (atomically; a rerun skips the seeds
already there, so an interrupted ensemble resumes), and prints the mean with its CI. The
record is keyed by the code target (``NUMBA_CPU_NAME`` or ``host``) and the rolling friction.

    python benchmarks/repose_ensemble.py --soil toyoura --seeds 0-15 \
        --json benchmarks/results/repose_ensemble.json
    NUMBA_CPU_NAME=generic python benchmarks/repose_ensemble.py --soil toyoura --seeds 0-15 ...

``--plot`` draws every target's heaps and mean +- CI against the published angle.
"""

from __future__ import annotations

import argparse
import json
import os
import time
from pathlib import Path

from tqdm import tqdm

from sinkenv.io import provenance, update_json_locked
from sinkenv.stats import mean_ci
from sinkenv.validation import parse_seeds


def target_name() -> str:
    """The code target: ``NUMBA_CPU_NAME`` (+ features) or ``host`` (numba's default)."""
    name = os.environ.get("NUMBA_CPU_NAME", "host")
    feats = os.environ.get("NUMBA_CPU_FEATURES")
    return f"{name}[{feats}]" if feats else name


def record(path: Path, key: str, run: dict, seed: str) -> dict:
    """Merge one heap into the table on disk (two targets may run side by side, each with
    ``NUMBA_NUM_THREADS=1``: :func:`sinkenv.io.update_json_locked`); returns the merged table."""

    def merge(table: dict) -> None:
        disk = table.setdefault("runs", {}).setdefault(
            key, {k: v for k, v in run.items() if k != "heaps"} | {"heaps": {}})
        disk["heaps"][seed] = run["heaps"][seed]
        disk.update(summarize([h["angle_deg"] for h in disk["heaps"].values()]))

    return update_json_locked(path, merge)


def summarize(angles: list[float]) -> dict:
    mean, ci = mean_ci(angles)
    return {"n": len(angles), "mean_deg": mean, "ci_deg": ci}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--soil", choices=["toyoura", "regolith"], default="toyoura")
    ap.add_argument("--seeds", type=parse_seeds, default=parse_seeds("0-15"))
    ap.add_argument("--rolling-friction", type=float, default=None)
    ap.add_argument("--sliding-friction", type=float, default=None,
                    help="the grains' sliding friction (default the study's: Toyoura 0.65); "
                         "a trade of sliding against rolling friction at one repose angle")
    ap.add_argument("--json", type=Path, default=Path("benchmarks/results/repose_ensemble.json"))
    ap.add_argument("--plot", type=Path, default=None)
    ap.add_argument("--plot-only", action="store_true")
    args = ap.parse_args(argv)

    from sinkenv.repose import lifting_cylinder, target_angle
    from sinkenv.soils import soil_material
    from sinkenv.validation import check_range

    table = json.loads(args.json.read_text()) if args.json.is_file() else {"runs": {}}
    mat = soil_material(args.soil, 0.004)
    if args.rolling_friction is not None:
        mat = mat.replace(rolling_friction=args.rolling_friction)
    mur = mat.rolling_friction
    key = f"{args.soil}|mu_r={mur:.6g}|{target_name()}"
    if args.sliding_friction is not None:
        mat = mat.replace(friction=check_range("sliding_friction", args.sliding_friction, 0.0, 2.0))
        key = f"{args.soil}|mu_r={mur:.6g}|mu={mat.friction:.6g}|{target_name()}"
    run = table["runs"].setdefault(key, {"soil": args.soil, "rolling_friction": mur,
                                         "sliding_friction": mat.friction,
                                         "target": target_name(), "heaps": {}})
    if not args.plot_only:
        todo = [s for s in args.seeds if str(s) not in run["heaps"]]
        for s in tqdm(todo, desc=f"heaps {key}", unit="heap"):
            t0 = time.perf_counter()
            # one heap: what repose_angle(soil, 0.004, (s,), ...) runs, with this material
            res = lifting_cylinder(mat, radius=0.004, seed=s, progress=False)
            run["heaps"][str(s)] = {"angle_deg": res.angle_deg,
                                    "wall_s": time.perf_counter() - t0,
                                    "date": time.strftime("%Y-%m-%d"),
                                    "provenance": provenance()}
            table = record(args.json, key, run, str(s))  # kept as soon as it is done
    for k, r in sorted(table["runs"].items()):
        a = [h["angle_deg"] for h in r["heaps"].values()]
        if len(a) >= 2:
            m, ci = mean_ci(a)
            print(f"{k}: {len(a)} heaps, {m:.2f} +- {ci:.2f} deg (95 % CI; target "
                  f"{target_angle(r['soil']):.0f}; single heaps {min(a):.2f} to {max(a):.2f})")
    if args.plot:
        plot(table, args.plot)
        print(f"wrote {args.plot}")
    return 0


def plot(table: dict, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from sinkenv.repose import target_angle

    runs = sorted(table["runs"].items())
    fig, ax = plt.subplots(figsize=(7, 0.9 + 0.7 * len(runs)))
    for i, (k, r) in enumerate(runs):
        a = [h["angle_deg"] for h in r["heaps"].values()]
        ax.plot(a, [i] * len(a), "o", color="0.6", ms=4, zorder=1)
        if len(a) >= 2:
            m, ci = mean_ci(a)
            ax.errorbar([m], [i], xerr=[ci], fmt="D", color="C0", capsize=4, zorder=2)
    soils = {r["soil"] for _, r in runs}
    for s in soils:
        t = target_angle(s)
        ax.axvspan(t - 2, t + 2, color="C2", alpha=0.15, label=f"{s}: published {t:g} +- 2 deg")
        ax.axvline(t, color="C2")
    ax.set_yticks(range(len(runs)), [k.replace("|", "\n", 1) for k, _ in runs], fontsize=7)
    ax.set_xlabel("angle of repose, deg (grey: single heaps; blue: mean +- 95 % CI)")
    ax.legend(loc="upper left", fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


if __name__ == "__main__":
    raise SystemExit(main())
