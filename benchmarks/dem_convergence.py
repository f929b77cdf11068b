"""Convergence study of the DEM bench: which resolution settings change the 66 N sinkage.

One slow-entry case at 0 deg per setting, each setting varied alone around the baseline
(:class:`sinkenv.bench.DEMSettings` defaults, the bed packing held at the calibrated fill
friction):
particle radius, Young's-modulus scaling, load-ramp time compression, domain (box and depth),
and the bed seed (the noise floor: a different random packing of the same material).
A setting is *converged* when it changes the sinkage by less than 3 % from the baseline.

Results go to ``--json`` (default ``benchmarks/results/dem_convergence.json``), written
atomically after every case; a rerun skips the finished cases (resume). ``--plot`` draws
sinkage against wall time.

    python benchmarks/dem_convergence.py [--only radius,young_scale] [--json PATH] [--plot PATH]
"""

from __future__ import annotations

import argparse
import json
import time
from dataclasses import asdict, replace
from pathlib import Path

from tqdm import tqdm

from sinkenv.bench import BenchCase, DEMSettings, calibrated_fill_friction
from sinkenv.io import write_json_atomic

HERE = Path(__file__).resolve().parent
#: setting -> values tried (the baseline's own value is run once, as "baseline")
GRID = {
    "radius": [0.005, 0.0033],
    "young_scale": [0.05, 0.3, 1.0],
    "box": [(0.36, 0.30)],
    "depth": [0.07],
    "seed": [1, 2],
    "time_compression": [5.0, 20.0, 2.5],
}


def case_key(name: str, value) -> str:
    return f"{name}={value}"


def run_case(settings: DEMSettings, slope: float, entry: str) -> dict:
    t0 = time.perf_counter()
    res = BenchCase(slope_deg=slope, entry=entry, backend="dem", dem=settings).run()
    d = res.as_dict()
    d.pop("curve")
    d["total_wall_s"] = time.perf_counter() - t0
    d["settings"] = asdict(settings)
    return d


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", type=Path, default=HERE / "results" / "dem_convergence.json")
    ap.add_argument("--plot", type=Path, default=None)
    ap.add_argument("--only", default=None, help="comma-separated settings to vary")
    ap.add_argument("--slope", type=float, default=0.0)
    ap.add_argument("--entry", default="slow", choices=("fast", "slow"))
    args = ap.parse_args(argv)
    # the packing is held at the calibrated fill friction of the baseline for every variation
    ff = calibrated_fill_friction("toyoura", DEMSettings().radius)
    base = DEMSettings(fill_friction=ff)
    done = json.loads(args.json.read_text()) if args.json.is_file() else {"cases": {}}
    grid = {k: v for k, v in GRID.items() if args.only is None or k in args.only.split(",")}
    todo = [("baseline", None)] + [(k, v) for k, vs in grid.items() for v in vs]
    for name, value in tqdm(todo, desc="convergence", unit="case"):
        key = "baseline" if name == "baseline" else case_key(name, value)
        if key in done["cases"]:
            continue
        s = base if name == "baseline" else replace(base, **{name: value})
        try:
            done["cases"][key] = run_case(s, args.slope, args.entry)
        except Exception as exc:  # recorded, the study goes on
            done["cases"][key] = {"error": f"{type(exc).__name__}: {exc}"}
        write_json_atomic(args.json, done)
        tqdm.write(f"{key}: {done['cases'][key].get('sinkage_mm', done['cases'][key].get('error'))}")
    b = done["cases"].get("baseline", {})
    print(f"{'setting':>26} {'sinkage mm':>10} {'change %':>8} {'wall s':>7} {'particles':>9}")
    for key, d in done["cases"].items():
        if "sinkage_mm" not in d:
            print(f"{key:>26} {d.get('error')}")
            continue
        ch = 100 * (d["sinkage_mm"] / b["sinkage_mm"] - 1) if "sinkage_mm" in b else float("nan")
        print(f"{key:>26} {d['sinkage_mm']:10.2f} {ch:+8.1f} {d['wall_s']:7.1f} {d['n_particles']:9d}")
    if args.plot:
        from sinkenv.plots import plot_convergence
        from sinkenv.reference import bench_sinkage

        ref = bench_sinkage().get(args.slope) if args.entry == "slow" else None
        plot_convergence(done["cases"], args.plot, reference_mm=None if ref is None else 1e3 * ref,
                         title=f"DEM convergence at {args.slope:g} deg, {args.entry} entry: "
                               "each setting varied alone")
        print(f"wrote {args.plot}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
