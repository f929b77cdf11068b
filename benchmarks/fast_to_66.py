"""The bench protocol's fast entry (a rise that ends at 66 N) against the slow entry and against
the campaign's fast rows (read at 66 N on a rise to 99 N), paired by footprint.

    # the runs (one thread each, about 2.5 min a footprint at x5), then the comparison:
    for slope in 25 35; do for s in 0 1 2; do
      NUMBA_NUM_THREADS=1 sinkenv bench --entry fast --slopes $slope --time-compression 5 \\
        --seeds $s --footprints-mm 0 --json benchmarks/results/fast_to_66/${slope}_fast_tc5_s${s}_x0.json
    done; done
    python benchmarks/fast_to_66.py

The fast entry's rise is the study's cubic STEP, ending with zero slope at its peak. The
campaign's rows rise to 99 N and pass 66 N at 60 % of their STEP, 1.44 times the mean rate, so
their 66-N reading is not the bench protocol's (docs/validation.md, "The campaign's fast rows
are read on a rise to 99 N"). The slow partner of a footprint is its 66-N run of the compression
study (``time_compression/fp/<slope>_slow_tc5_*``) where one exists, else the campaign's slow
row read at 66 N (between its 65 and 70 N levels). Statistic:
:func:`sinkenv.campaign_table.paired_difference` (per bed, then over beds with a t-CI).
"""
from __future__ import annotations

import argparse
import json
import re
from pathlib import Path

from sinkenv.campaign_table import paired_difference, read_results, sinkage_at

RESULTS = Path(__file__).resolve().parent / "results"


def footprint_runs(folder: Path, slope: float, entry: str) -> dict:
    """``{(bed seed, offset mm): sinkage at the run's peak, mm}`` of the one-footprint bench
    JSONs ``<slope>_<entry>_tc5_s<seed>_x<mm>.json`` in ``folder``."""
    out = {}
    for path in sorted(folder.glob(f"{slope:g}_{entry}_tc5_s*_x*.json")):
        m = re.search(r"_s(\d+)_x(-?\d+)\.json$", path.name)
        out[(m[1], str(float(m[2])))] = json.loads(path.read_text())["cases"][0]["sinkage_mm"]
    return out


def campaign_rows(rows: list[dict], slope: float, entry: str, load: float = 66.0) -> dict:
    """The campaign's finished rows of one slope and entry, read at ``load`` N, same layout."""
    return {(r["seed"], str(float(r["footprint_mm"]))): sinkage_at(r, load) for r in rows
            if r["status"] == "ok" and float(r["slope_deg"]) == slope and r["entry"] == entry}


def line(label: str, d: dict | None) -> str:
    if d is None:
        return f"  {label}: no footprint has both"
    ci = f" +- {d['diff_ci_percent']:.1f}" if d["n_beds"] > 1 else " (no CI)"
    return (f"  {label}: {d['diff_percent']:+.1f}{ci} % ({d['n_pairs']} pairs on {d['n_beds']} "
            f"beds; {d['slow_mm']:.2f} -> {d['fast_mm']:.2f} mm)")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=Path, default=RESULTS / "fast_to_66")
    ap.add_argument("--slow-runs", type=Path, default=RESULTS / "time_compression" / "fp")
    ap.add_argument("--campaign", type=Path, default=RESULTS / "campaign_toyoura_earth.csv")
    a = ap.parse_args(argv)
    rows = read_results(a.campaign)
    slopes = sorted({float(p.name.split("_")[0]) for p in a.runs.glob("*_fast_tc5_s*_x*.json")})
    for slope in slopes:
        fast = footprint_runs(a.runs, slope, "fast")
        slow = {**campaign_rows(rows, slope, "slow"), **footprint_runs(a.slow_runs, slope, "slow")}
        print(f"{slope:g} deg, the fast entry to 66 N: "
              + ", ".join(f"bed {k[0]} x {float(k[1]):+.0f} mm {v:.2f}" for k, v in fast.items()))
        print(line("against the slow entry", paired_difference(slow, fast)))
        print(line("against the campaign's fast rows read on the rise to 99 N",
                   paired_difference(campaign_rows(rows, slope, "fast"), fast)))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
