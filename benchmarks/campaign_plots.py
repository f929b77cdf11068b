"""A campaign table drawn: sinkage against slope with its CI, and the load-sinkage curves.

    python benchmarks/campaign_plots.py benchmarks/results/campaign_toyoura_earth.csv \
        [--sinkage-vs-slope benchmarks/results/sinkage_vs_slope.png]

Reads a ``sinkenv sweep`` table (a row per bed and footprint), takes each case's ensemble over
its beds (:func:`sinkenv.distilled.campaign_cases`: the mean curve, the 95 % CI over beds),
prints the sinkage at the bench's 66 N against the bench, and draws
``<table>_slopes.png`` (the ensemble means with their CI, the closed-form Bekker model and
the bench's points) and ``<table>_curves.png`` (each slope's mean curve and band).
``--sinkage-vs-slope PATH`` also draws the README's figure: the bench, the DEM campaign with its
CI, and every cheap model at the campaign's slopes (Bekker, RFT run here, about 15 s a slope,
and the distilled model with its 95 % band where ``models/distilled_model.json`` exists).
"""
from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from sinkenv.campaign_table import read_results
from sinkenv.distilled import campaign_cases
from sinkenv.plots import plot_load_sinkage, plot_sinkage_vs_slope
from sinkenv.reference import bench_sinkage
from sinkenv.stats import nested_summary
from sinkenv.terramechanics.bekker import BekkerModel


def scatter(rows: list[dict], slope: float, entry: str) -> str:
    """The bed and footprint standard deviations of the sinkage at 66 N (each footprint row's
    curve read at 66 N; :func:`sinkenv.stats.nested_summary`), mm."""
    beds: dict[str, list[float]] = {}
    for r in rows:
        if r["status"] == "ok" and float(r["slope_deg"]) == slope and r["entry"] == entry:
            c = json.loads(r["curve"])
            beds.setdefault(r["seed"], []).append(float(np.interp(66.0, c["load_N"], c["sinkage_mm"])))
    if len(beds) < 2:
        return "-"
    s = nested_summary(list(beds.values()))
    return f"{s['sd_bed']:.2f} / {s['sd_footprint']:.2f}"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("table", type=Path)
    ap.add_argument("--sinkage-vs-slope", type=Path, default=None,
                    help="also draw the bench, the DEM and every cheap model here")
    a = ap.parse_args(argv)
    rows = read_results(a.table)
    if not rows:
        ap.error(f"{a.table} holds no finished rows")
    cases = campaign_cases(rows)
    ref = bench_sinkage()
    print(f"{'slope':>5} {'entry':>5} {'beds':>4} {'sinkage at 66 N, mm':>22} {'bench':>7} {'diff %':>7}"
          f" {'sd bed / footprint, mm':>23}")
    for c in cases:
        z = ("slope failure" if c["failed"] else f"{c['sinkage_mm']:.2f} +- {c['sinkage_ci_mm']:.2f}"
             if c["n_beds"] > 1 else f"{c['sinkage_mm']:.2f} (1 bed)")
        r = ref.get(c["slope_deg"])
        d = f"{100 * (c['sinkage_mm'] - 1e3 * r) / (1e3 * r):+.1f}" if r and not c["failed"] else "-"
        print(f"{c['slope_deg']:5g} {c['entry']:>5} {c['n_beds']:4d} {z:>22} "
              f"{'-' if r is None else f'{1e3 * r:.2f}':>7} {d:>7} "
              f"{scatter(rows, c['slope_deg'], c['entry']):>23}")
    standing = [c for c in cases if not c["failed"]]
    bekker = BekkerModel.calibrated("toyoura")
    slopes = sorted({c["slope_deg"] for c in standing})
    lines = standing + [{"backend": "bekker", "entry": "slow", "soil": "toyoura", "gravity": 9.81,
                         "slope_deg": s, "wrist": "rigid",
                         "sinkage_mm": 1e3 * bekker.sinkage(66.0, s, check=False)} for s in slopes]
    stem = a.table.with_suffix("")
    failed = [c["slope_deg"] for c in cases if c["failed"]]
    p1 = plot_sinkage_vs_slope(lines, f"{stem}_slopes.png", failed_slopes=failed,
                               title=f"{a.table.name}: sinkage at 66 N against slope "
                                     f"({len(rows)} rows)")
    p2 = plot_load_sinkage(standing, f"{stem}_curves.png",
                           title=f"{a.table.name}: mean curves")
    print(f"wrote {p1} and {p2}")
    if a.sinkage_vs_slope:
        every = standing + lines[len(standing):] + cheap_models(slopes)
        p3 = plot_sinkage_vs_slope(every, a.sinkage_vs_slope, failed_slopes=failed,
                                   title="Slow entry, Toyoura: bench, DEM campaign, cheap models")
        print(f"wrote {p3}")
    return 0


def cheap_models(slopes: list[float]) -> list[dict]:
    """RFT (run: the MuJoCo gripper on its RFT bed) and the distilled model (where fitted) at
    ``slopes``, slow entry, 66 N, Earth, as plot cases."""
    from tqdm import tqdm

    from sinkenv.bench import BenchCase
    from sinkenv.errors import SlopeFailure

    out = []
    for s in tqdm(slopes, desc="rft", unit="slope"):
        try:
            r = BenchCase(slope_deg=s, entry="slow", backend="rft").run()
        except SlopeFailure:
            continue
        out.append({"backend": "rft", "entry": "slow", "soil": "toyoura", "gravity": 9.81,
                    "slope_deg": s, "wrist": "rigid", "sinkage_mm": 1e3 * r.sinkage_m})
    try:
        from sinkenv.distilled import load_distilled

        model = load_distilled()
    except FileNotFoundError:
        return out
    # between the campaign's slopes (at them it is the campaign's mean): its own band shows
    for s in np.arange(slopes[0] + 2.5, slopes[-1], 5.0):
        z, u, failed = model.sinkage(66.0, float(s), 9.81, 0.0, "toyoura")
        if not failed:
            out.append({"backend": "distilled", "entry": "slow", "soil": "toyoura",
                        "gravity": 9.81, "slope_deg": float(s), "wrist": "rigid",
                        "sinkage_mm": 1e3 * z, "sinkage_ci_mm": 1e3 * u})
    return out


if __name__ == "__main__":
    raise SystemExit(main())
