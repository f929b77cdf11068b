"""A campaign table drawn: sinkage against slope with its CI, and the load-sinkage curves.

    python benchmarks/campaign_plots.py benchmarks/results/campaign_x10/campaign_toyoura_earth.csv \
        [--sinkage-vs-slope benchmarks/results/sinkage_vs_slope.png]

Reads a ``sinkenv sweep`` table of one soil and gravity (a row per bed and footprint), takes
each case's ensemble over its beds (:func:`sinkenv.distilled.campaign_cases`: the mean curve,
the 95 % CI over beds), prints the sinkage at the planet's bench peak (66 N x g / 9.81)
against the bench (Toyoura on Earth only: the bench's soil and planet), the bed means' scatter
pooled over the cases (:func:`sinkenv.campaign_table.pooled_bed_scatter`), the fast entry
against the slow one paired by footprint (:func:`sinkenv.campaign_table.entry_difference`), and
draws ``<table>_slopes.png`` (the ensemble means with their CI, the closed-form Bekker model
and the bench's points) and ``<table>_curves.png`` (each slope's mean curve and band).
``--sinkage-vs-slope PATH`` also draws the README's figure: the bench, the DEM campaign with its
CI, and every cheap model at the campaign's slopes (Bekker, RFT run here, about 15 s a slope,
and the distilled model with its 95 % band where ``models/distilled_model.json`` exists).
"""
from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from sinkenv.campaign_table import (bed_footprints, bed_means, entry_difference,
                                    pooled_bed_scatter, pooled_ci_percent, pooled_components,
                                    read_results, sinkage_at)
from sinkenv.distilled import peak_load
from sinkenv.distilled import campaign_cases
from sinkenv.plots import plot_load_sinkage, plot_sinkage_vs_slope
from sinkenv.reference import bench_sinkage
from sinkenv.stats import bed_mean_sd, nested_summary, predicted_ci, t_factor
from sinkenv.terramechanics.bekker import BekkerModel


def scatter(rows: list[dict], slope: float, entry: str, peak: float = 66.0) -> str:
    """The bed and footprint standard deviations of the sinkage at ``peak`` N (each footprint
    row's curve read there; :func:`sinkenv.stats.nested_summary`), mm."""
    beds: dict[str, list[float]] = {}
    for r in rows:
        if r["status"] == "ok" and float(r["slope_deg"]) == slope and r["entry"] == entry:
            beds.setdefault(r["seed"], []).append(sinkage_at(r, peak))
    if len(beds) < 2:
        return "-"
    s = nested_summary(list(beds.values()))
    return f"{s['sd_bed']:.2f} / {s['sd_footprint']:.2f}"


def print_ensemble_sizes(pooled: dict, components: dict | None, beds=range(3, 9)) -> None:
    """What ensemble a 95 % CI within 5 % of the mean needs (3 footprints a bed), at the
    table's pooled bed scatter: with the pooled t (the scatter taken as the method's, known
    from the table) and with the case's own t (B - 1 degrees of freedom, what a case's CI
    over its own beds comes to on average), and from the variance components
    (:func:`sinkenv.stats.predicted_ci`)."""
    print("beds (3 footprints each) and the 95 % CI they give, % of the mean:")
    print(f"{'beds':>4} {'pooled t':>9} {'own t':>7}" + (f" {'components, own t':>18}"
                                                         if components is not None else ""))
    for b in beds:
        own = 100 * t_factor(b) * pooled["sd"] / b ** 0.5
        line = f"{b:4d} {pooled_ci_percent(b, pooled):9.1f} {own:7.1f}"
        if components is not None:
            pred = predicted_ci(components["sd_bed"], components["sd_footprint"], b, 3)
            line += f" {100 * pred:18.1f}"
        print(line)


def write_scatter_record(out: Path, table: Path, rows: list[dict], cases: list[dict],
                         pooled: dict) -> None:
    """The table's pooled bed scatter as the record of where it was measured (soil, gravity,
    entries, slopes of the cases pooled, footprints a bed, the code version), which ``sinkenv
    bench`` uses for a pooled CI on cases inside it (:func:`sinkenv.cli.pooled_ci_record`)."""
    import time
    from collections import Counter

    from sinkenv.io import write_json_atomic

    per_bed = Counter((r["slope_deg"], r["entry"], r["seed"]) for r in rows)  # a whole bed's
    standing = [c for c in cases if not c["failed"] and c["n_beds"] > 1]
    write_json_atomic(out, {
        "what": "the scatter of a DEM case's bed means (each the mean of its footprints), as a "
                "fraction of the case's mean, pooled over a campaign table's cases of 2 or more "
                "whole beds (sinkenv.campaign_table.pooled_bed_scatter)",
        "soil": rows[0]["soil"], "gravity": rows[0]["gravity"],
        "entries": sorted({c["entry"] for c in standing}),
        "slopes_deg": sorted({c["slope_deg"] for c in standing}),
        "footprints_per_bed": max(per_bed.values()), **pooled,
        "table": table.as_posix(), "rows": len(rows),
        "code_versions": sorted({r["code_version"] for r in rows}),
        "date": time.strftime("%Y-%m-%d")})


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("table", type=Path)
    ap.add_argument("--sinkage-vs-slope", type=Path, default=None,
                    help="also draw the bench, the DEM and every cheap model here")
    ap.add_argument("--load-sinkage", type=Path, default=None,
                    help="also draw the slow entry's mean curves with their bands at the bench's "
                         "slopes, against its points, here")
    ap.add_argument("--scatter-json", type=Path, default=None,
                    help="write the pooled bed scatter here as the record `sinkenv bench` "
                         "takes its pooled CI from (models/ensemble_scatter.json)")
    a = ap.parse_args(argv)
    rows = read_results(a.table)
    if not rows:
        ap.error(f"{a.table} holds no finished rows")
    (soil, gravity), *more = sorted({(r["soil"], r["gravity"]) for r in rows})
    if more:
        ap.error(f"{a.table} mixes soils or gravities: one tranche a table")
    cases = campaign_cases(rows)
    g = cases[0]["gravity"]
    peak = peak_load(g)
    on_bench = soil == "toyoura" and gravity == "earth"
    ref = bench_sinkage() if on_bench else {}
    print(f"{soil}, {gravity} (g = {g:g} m/s^2): the sinkage at the planet's bench peak, "
          f"{peak:.3g} N")
    print(f"{'slope':>5} {'entry':>5} {'beds':>4} {'sinkage at peak, mm':>22} {'bench':>7} {'diff %':>7}"
          f" {'sd bed / footprint, mm':>23}")
    for c in cases:
        z = ("slope failure" if c["failed"] else f"{c['sinkage_mm']:.2f} +- {c['sinkage_ci_mm']:.2f}"
             if c["n_beds"] > 1 else f"{c['sinkage_mm']:.2f} (1 bed)")
        r = ref.get(c["slope_deg"])
        d = f"{100 * (c['sinkage_mm'] - 1e3 * r) / (1e3 * r):+.1f}" if r and not c["failed"] else "-"
        print(f"{c['slope_deg']:5g} {c['entry']:>5} {c['n_beds']:4d} {z:>22} "
              f"{'-' if r is None else f'{1e3 * r:.2f}':>7} {d:>7} "
              f"{scatter(rows, c['slope_deg'], c['entry'], peak):>23}")
    pooled = pooled_bed_scatter(bed_means(rows, peak, whole_beds=True))
    if pooled is not None:
        print(f"\nthe bed means' scatter (whole beds) pooled over the table's {pooled['n_cases']} "
              f"cases of 2 or more: {100 * pooled['sd']:.2f} % of the case's mean ({pooled['df']} degrees "
              f"of freedom; Bartlett's test of equal scatter p = {pooled['bartlett_p']:.2f}); with "
              f"it a case of 3 beds has a 95 % CI of +-{pooled_ci_percent(3, pooled):.1f} % of its "
              f"mean (the CIs above: each case's own beds, t = {t_factor(3):.2f} for 3)")
        comp = pooled_components(bed_footprints(rows, peak))
        if comp is not None:
            bed3 = bed_mean_sd(comp["sd_bed"], comp["sd_footprint"], 3)
            print(f"the variance components pooled over its {comp['n_cases']} complete cases: "
                  f"between beds {100 * comp['sd_bed']:.1f} %, between footprints "
                  f"{100 * comp['sd_footprint']:.1f} %; they predict a bed mean of 3 footprints "
                  f"to scatter by {100 * bed3:.1f} %, a 3-bed CI of "
                  f"+-{pooled_ci_percent(3, dict(pooled, sd=bed3)):.1f} % at the same degrees "
                  "of freedom")
        print_ensemble_sizes(pooled, comp)
        if a.scatter_json:
            write_scatter_record(a.scatter_json, a.table, rows, cases, pooled)
            print(f"wrote {a.scatter_json}")
    standing = [c for c in cases if not c["failed"]]
    slopes = sorted({c["slope_deg"] for c in standing})
    print("\nfast entry against slow, paired by footprint (mean over beds of the bed's mean ratio, "
          "95 % CI over beds):")
    for s in slopes:
        d = entry_difference(rows, s, peak)
        if d is not None:
            ci = f" +- {d['diff_ci_percent']:.1f} %" if d["n_beds"] > 1 else " % (no CI)"
            print(f"{s:5g} deg: slow {d['slow_mm']:.2f} mm, fast {d['fast_mm']:.2f} mm, "
                  f"{d['diff_percent']:+.1f}{ci} ({d['n_beds']} of the beds)")
    bekker = BekkerModel.calibrated(soil)
    lines = standing + [{"backend": "bekker", "entry": "slow", "soil": soil, "gravity": g,
                         "slope_deg": s, "wrist": "rigid",
                         "sinkage_mm": 1e3 * bekker.sinkage(peak, s, gravity=g, check=False)}
                        for s in slopes]
    stem = a.table.with_suffix("")
    failed = [c["slope_deg"] for c in cases if c["failed"]]
    p1 = plot_sinkage_vs_slope(lines, f"{stem}_slopes.png", failed_slopes=failed,
                               bench=on_bench, peak_N=peak,
                               title=f"{a.table.name}: sinkage at {peak:.3g} N against slope "
                                     f"({len(rows)} rows)")
    p2 = plot_load_sinkage(standing, f"{stem}_curves.png",
                           title=f"{a.table.name}: mean curves")
    print(f"wrote {p1} and {p2}")
    if a.load_sinkage:
        measured = sorted(ref) or slopes  # the bench's slopes (the slow entry's), where it has them
        slow = [c for c in standing if c["entry"] == "slow" and c["slope_deg"] in measured]
        p4 = plot_load_sinkage(slow, a.load_sinkage,
                               title=f"DEM campaign, slow entry, {soil}")
        print(f"wrote {p4}")
    if a.sinkage_vs_slope:
        if not on_bench:
            ap.error("--sinkage-vs-slope draws the bench's soil and planet (Toyoura, Earth) only")
        slow = [c for c in standing if c["entry"] == "slow"]  # the bench published the slow entry
        every = slow + lines[len(standing):] + cheap_models(sorted({c["slope_deg"] for c in slow}))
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
