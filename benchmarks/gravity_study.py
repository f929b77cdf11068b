"""The Moon and Mars against Earth, as the study compared them: each curve against load / peak
(the Earth curve with its forces scaled by g / 9.81), the sand's share (the DEM sinkage less
the gripper's own travel on the rigid floor at the same gravity), and the mean difference
along the curve from the Earth curve.

The cases are `sinkenv bench --json` files (slow entry, 0 deg); the Earth reference is the
campaign's Toyoura case (`benchmarks/results/bench_campaign.json`, slow/0: the x10 record), or
with ``--earth`` the mean curve of the given `sinkenv bench --json` files (every footprint in
them pooled). Usage:

    python benchmarks/gravity_study.py [--plot benchmarks/results/gravity.png]
    python benchmarks/gravity_study.py --earth benchmarks/results/time_compression/fp/0_slow_tc5_*.json \
        --case "toyoura, Moon, similar=benchmarks/results/gravity_x5/toyoura_moon_slow.json" ... \
        --plot benchmarks/results/gravity_x5/gravity.png      # the x5 default (2026-12-21)

Each "similar" case is run with (the figures of 2026-12-17 in docs/validation.md, "Gravity"):

    sinkenv bench --soil S --gravity G --entry slow --seeds 0,1 --footprints-mm 0 --json ...

and a "kappa kept, speed-up x10" case with ``--gravity-scaling fixed --young-scale F`` (F =
0.1 x g / 9.81: the modulus scaled, the protocol's speed-up not).
"""
from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from sinkenv.bench import BenchCase
from sinkenv.plots import plot_gravity_comparison

RESULTS = Path(__file__).resolve().parent / "results"
CASES = {  # label: file (missing files are skipped)
    "toyoura, Moon, similar": "gravity_similar_toyoura_moon.json",
    "toyoura, Moon, kappa kept, speed-up x10": "gravity_kappa_toyoura_moon.json",
    "regolith, Earth": "gravity_similar_regolith_earth.json",
    "regolith, Moon, similar": "gravity_similar_regolith_moon.json",
    "regolith, Moon, kappa kept, speed-up x10": "gravity_kappa_regolith_moon.json",
    "regolith, Mars, similar": "gravity_similar_regolith_mars.json",
}


def rigid_floor(gravity: float) -> np.ndarray:
    """The gripper's own travel (rigid floor, slow entry) at each load level, mm."""
    r = BenchCase(slope_deg=0.0, entry="slow", backend="rigid", gravity=gravity).run()
    return 1e3 * np.asarray(r.curve.sinkage_m)


def pooled(paths: list[Path]) -> dict:
    """One Earth case from several `sinkenv bench --json` files of the same case: the mean
    curve over their footprints (the same load levels), every footprint kept in ``samples``."""
    cases = [json.loads(Path(p).read_text())["cases"][0] for p in paths]
    loads = cases[0]["curve"]["load_N"]
    for p, c in zip(paths, cases):
        if c["curve"]["load_N"] != loads or (c["slope_deg"], c["entry"]) != (0.0, "slow"):
            raise ValueError(f"{p}: not the same flat slow case at the same load levels")
    z = np.mean([c["curve"]["sinkage_mm"] for c in cases], axis=0)
    samples = [s for c in cases for s in c["samples"]]
    return dict(cases[0], curve={"load_N": loads, "sinkage_mm": z.tolist()},
                sinkage_mm=float(z[-1]), samples=samples)


def along_curve(z: np.ndarray, ref: np.ndarray) -> float:
    """Mean of |z - ref| / ref over the load levels above the preload, %."""
    return float(100 * np.mean(np.abs(z[1:] - ref[1:]) / ref[1:]))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--plot", default=str(RESULTS / "gravity.png"))
    ap.add_argument("--earth", nargs="+", type=Path, default=None,
                    help="sinkenv bench --json files of the Earth's flat slow case (pooled)")
    ap.add_argument("--case", action="append", default=None, metavar="LABEL=FILE",
                    help="a case to compare (repeatable; default the x10 record's files)")
    args = ap.parse_args(argv)
    earth = (pooled(args.earth) if args.earth else
             json.loads((RESULTS / "bench_campaign.json").read_text())["cases"]["slow/0"])
    cases = (dict(c.split("=", 1) for c in args.case) if args.case
             else {label: RESULTS / name for label, name in CASES.items()})
    z_e = np.asarray(earth["curve"]["sinkage_mm"])
    sand_e = z_e - rigid_floor(9.81)
    n_earth = len(earth.get("samples") or [])
    rows, curves = [], [dict(earth, soil=f"toyoura, Earth ({n_earth} footprints)")]
    floors: dict[float, np.ndarray] = {}
    for label, name in cases.items():
        path = Path(name)
        if not path.is_file():
            continue
        case = json.loads(path.read_text())
        case = case["cases"][0] if "cases" in case else case
        g = case["gravity"]
        z = np.asarray(case["curve"]["sinkage_mm"])
        if not np.allclose(np.asarray(case["curve"]["load_N"]) / case["peak_load_N"],
                           np.asarray(earth["curve"]["load_N"]) / earth["peak_load_N"]):
            raise ValueError(f"{name}: its load levels are not the Earth's scaled by g / 9.81")
        floors.setdefault(g, rigid_floor(g))
        sand = z - floors[g]
        samples = ", ".join(f"{s['sinkage_mm']:.2f}" for s in case["samples"])
        rows.append((label, case["sinkage_mm"], samples, case.get("packing_bulk"),
                     100 * (z[-1] / z_e[-1] - 1), along_curve(z, z_e), sand[-1],
                     100 * (sand[-1] / sand_e[-1] - 1), along_curve(sand, sand_e)))
        curves.append(dict(case, soil=label))
    print(f"Earth, Toyoura ({n_earth} footprints): {z_e[-1]:.2f} mm at 66 N; its sand's share "
          f"{sand_e[-1]:.2f} mm (rigid floor {z_e[-1] - sand_e[-1]:.2f} mm)")
    print(f"{'case':<42} {'mm':>6} {'beds':>14} {'pack':>6} {'peak %':>7} {'curve %':>8} "
          f"{'sand mm':>8} {'peak %':>7} {'curve %':>8}")
    for r in rows:
        print(f"{r[0]:<42} {r[1]:6.2f} {r[2]:>14} {r[3] or float('nan'):6.3f} {r[4]:+7.1f} "
              f"{r[5]:8.1f} {r[6]:8.2f} {r[7]:+7.1f} {r[8]:8.1f}")
    if args.plot:
        plot_gravity_comparison(curves, args.plot,
                                title="Same robot, other gravities (slow entry, 0 deg)")
        print(f"wrote {args.plot}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
