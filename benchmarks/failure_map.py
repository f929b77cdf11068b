"""Where each sinkage method fails: a slope-by-load map per backend (``--plot``, ``--json``).

* ``bekker`` and ``rft``: each cell (slope, load) is classified by the method's own checks,
  the ones a user meets: ``ok``; ``extrapolated`` (an OutOfRangeWarning: beyond twice the
  fitted load); ``slope failure`` (the slope law leaves no bearing: at or beyond the peak
  friction angle, :mod:`sinkenv.terramechanics.strength`); ``refused`` (a ValueError: outside
  the hard limits).
  On the ``rft`` panel the cases of :data:`RFT_RUNS` were also run (fast entry), marked
  with their sinkage; ``palm in the sand`` means the sinkage passed the palm's height
  (42 mm): the disc law no longer describes the foot (RFT keeps computing, with the palm's
  own elements).
* ``dem``: measured cases only (the x5 DEM campaign's slow entry at every slope, at 66 and 99
  N, ``benchmarks/results/campaign_toyoura_earth.csv``, or ``--campaign``'s bench JSON where
  no table is given or found; and the bench validation's 132 N case): a bed that avalanched when tilted, a run that finished (with its
  deepest grain-geom overlap), and the edges the plugin refuses (clipping, the box floor)
  where they were met. Cells not run are left blank: the DEM has no closed-form domain.

    python benchmarks/failure_map.py [--plot benchmarks/results/failure_map.png] [--json PATH]
"""

from __future__ import annotations

import argparse
import json
import warnings
from pathlib import Path

import numpy as np

from sinkenv.io import write_json_atomic
from sinkenv.terramechanics.bekker import BekkerModel, OutOfRangeWarning
from sinkenv.terramechanics.slope_law import SlopeLaw
from sinkenv.terramechanics.strength import peak_friction_angle

HERE = Path(__file__).resolve().parent
STATES = ("ok", "extrapolated", "palm in the sand", "slope failure", "refused")
#: RFT cases actually run for the map (slope deg, load N)
RFT_RUNS = [(0.0, 132.0), (0.0, 300.0), (0.0, 600.0), (25.0, 132.0), (25.0, 300.0)]
SLOPES = np.arange(0.0, 45.1, 1.0)
LOADS = np.geomspace(5.0, 2000.0, 60)


def classify(backend: str, slope: float, load: float) -> str:
    """The state a user meets for one (slope, load) on Earth, Toyoura."""
    from sinkenv.bench import BenchCase

    model = BekkerModel.calibrated()
    law = model.slope_law if backend == "bekker" else SlopeLaw(peak_friction_angle("toyoura"))
    fails = law.fails(slope)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error", OutOfRangeWarning)
            if backend == "bekker":
                model.check(load, slope, 9.81)
            else:  # rft: the bench case's checks, then the slope law at attach
                BenchCase(slope_deg=slope, backend="rft", peak_load=load)
            if fails:
                return "slope failure"
            if backend == "bekker":
                model.sinkage(load, slope, 9.81)
    except OutOfRangeWarning as w:
        if "palm" in str(w):
            return "palm in the sand"
        return "slope failure" if fails else "extrapolated"
    except ValueError:
        return "refused"
    return "ok"


def dem_points(campaign: Path) -> list[dict]:
    from sinkenv.bench import default_restraint

    pts = []
    if campaign.is_file():
        for key, c in json.loads(campaign.read_text())["cases"].items():
            if not default_restraint(c):
                continue  # the map is of the default restraint; the others are in the README
            if c.get("slope_failed"):
                pts.append({"slope_deg": c["slope_deg"], "load_N": 66.0, "state": "slope failure"})
            else:
                pts.append({"slope_deg": c["slope_deg"], "load_N": c["peak_load_N"], "state": "ok",
                            "max_geom_depth_ratio": c.get("max_geom_depth_ratio")})
    return pts + [HIGH_LOAD_POINT]


#: the bench validation's high-load case (tests/test_bench_validation.py): no clipping at 132 N
HIGH_LOAD_POINT = {"slope_deg": 0.0, "load_N": 132.0, "state": "ok", "max_geom_depth_ratio": 0.150,
                   "source": "test_no_particle_centre_enters_a_gripper_geom_up_to_132N"}


def sweep_points(table: Path) -> list[dict]:
    """The DEM campaign table's slow-entry cases (the defaults' ensembles): a slope whose every
    bed kept flowing is a slope failure; a standing one is ok at 66 N and at the highest load
    its mean curve reaches, with the deepest grain-geom overlap of its rows."""
    from sinkenv.campaign_table import read_results
    from sinkenv.distilled import campaign_cases

    rows = read_results(table)
    pts = []
    for c in campaign_cases(rows):
        if c["entry"] != "slow" or abs(c["gravity"] - 9.81) > 1e-9 or c["soil"] != "toyoura":
            continue
        if c["failed"]:
            pts += [{"slope_deg": c["slope_deg"], "load_N": w, "state": "slope failure"}
                    for w in (66.0, 99.0)]
            continue
        depth = max(float(r["max_geom_depth_ratio"]) for r in rows
                    if r["status"] == "ok" and r["entry"] == "slow"
                    and float(r["slope_deg"]) == c["slope_deg"] and r["max_geom_depth_ratio"])
        top = float(max(c["curve"]["load_N"]))
        pts += [{"slope_deg": c["slope_deg"], "load_N": w, "state": "ok",
                 "max_geom_depth_ratio": depth, "source": str(table)} for w in (66.0, top)]
    return pts


def rft_points(done: dict) -> list[dict]:
    """Run (or reuse from ``done``) the RFT bench at the loads of :data:`RFT_RUNS`."""
    from tqdm import tqdm

    from sinkenv.bench import BenchCase
    from sinkenv.constants import PALM_HEIGHT
    from sinkenv.errors import SimulationError

    for slope, load in tqdm(RFT_RUNS, desc="rft runs"):
        key = f"{slope:g}|{load:g}"
        if key in done:
            continue
        try:
            r = BenchCase(slope_deg=slope, entry="fast", backend="rft", peak_load=load).run()
            z = r.sinkage_m
            done[key] = {"slope_deg": slope, "load_N": load, "sinkage_mm": 1e3 * z,
                         "state": "palm in the sand" if z > PALM_HEIGHT else "ok"}
        except SimulationError as exc:
            done[key] = {"slope_deg": slope, "load_N": load, "state": "refused", "error": str(exc)}
    return list(done.values())


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--plot", type=Path, default=HERE / "results" / "failure_map.png")
    ap.add_argument("--json", type=Path, default=HERE / "results" / "failure_map.json")
    ap.add_argument("--campaign", type=Path, default=HERE / "results" / "bench_campaign.json",
                    help="a bench JSON of DEM cases, used where no --sweep table is found")
    ap.add_argument("--sweep", type=Path,
                    default=HERE / "results" / "campaign_toyoura_earth.csv",
                    help="the DEM campaign table whose slow-entry cases go on the dem panel")
    args = ap.parse_args(argv)
    warnings.simplefilter("ignore", OutOfRangeWarning)
    grids = {b: [[classify(b, s, w) for s in SLOPES] for w in LOADS] for b in ("bekker", "rft")}
    if args.sweep and args.sweep.is_file():
        dem = sweep_points(args.sweep) + [HIGH_LOAD_POINT]
    else:
        dem = dem_points(args.campaign)
    old = json.loads(args.json.read_text()) if args.json.is_file() else {}
    runs = {f"{p['slope_deg']:g}|{p['load_N']:g}": p for p in old.get("rft_runs", [])}
    rft = rft_points(runs)
    write_json_atomic(args.json, {"slopes_deg": SLOPES.tolist(), "loads_N": LOADS.tolist(),
                                  "grids": grids, "dem": dem, "rft_runs": rft})
    from sinkenv.plots import plot_failure_map

    plot_failure_map(SLOPES, LOADS, grids, {"rft": rft, "dem": dem}, STATES, args.plot,
                     phi_peak=peak_friction_angle("toyoura"))
    for b, g in grids.items():
        flat = [x for row in g for x in row]
        print(b, {s: flat.count(s) for s in STATES})
    print(f"wrote {args.plot} and {args.json}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
