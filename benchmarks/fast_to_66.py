"""The bench protocol's fast entry (a rise that ends at 66 N) against the slow entry and against
the campaign's fast rows (read at 66 N on a rise to 99 N), paired by footprint.

    # the runs (one thread each, about 2.5 min a footprint at x5), then the comparison:
    for slope in 25 35; do for s in 0 1 2; do
      NUMBA_NUM_THREADS=1 sinkenv bench --entry fast --slopes $slope --time-compression 5 \\
        --seeds $s --footprints-mm 0 --json benchmarks/results/fast_to_66/${slope}_fast_tc5_s${s}_x0.json
    done; done
    # 5 to 20 deg on the campaign's bed 3, its 3 footprints (2026-12-24), under the pinned
    # environment of benchmarks/campaign_tranches.sh (NUMBA_CPU_NAME=x86-64-v3 ... and its
    # SINKENV_CACHE_DIR), so that the beds are the table's:
    for x in 0 -30 30; do for slope in 5 10 15 20; do
      NUMBA_NUM_THREADS=1 sinkenv bench --entry fast --slopes $slope --time-compression 5 \\
        --seeds 3 --footprints-mm=$x --json benchmarks/results/fast_to_66/${slope}_fast_tc5_s3_x${x}.json
    done; done
    python benchmarks/fast_to_66.py

The fast entry's rise is the study's cubic STEP, ending with zero slope at its peak. The
campaign's rows rise to 99 N and pass 66 N at 60 % of their STEP, 1.44 times the mean rate, so
their 66-N reading is not the bench protocol's (docs/validation.md, "The campaign's fast rows
are read on a rise to 99 N"). The slow partner of a footprint is its 66-N run of the compression
study (``time_compression/fp/<slope>_slow_tc5_*``) where one exists, else the campaign's slow
row read at 66 N (between its 65 and 70 N levels). The JSONs and the table are read by
``compression_summary.py``'s readers; the statistic is
:func:`sinkenv.campaign_table.paired_difference` (per bed, then over beds with a t-CI).
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from sinkenv.campaign_table import paired_difference

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
from compression_summary import read_campaign, read_footprints  # noqa: E402  (its readers)

RESULTS = HERE / "results"
K = 5.0  # the default time compression, the runs' and the campaign's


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
    # the committed runs are of the DEM code before 2026-12-25 (the placement fix): their table
    ap.add_argument("--campaign", type=Path,
                    default=RESULTS / "campaign_x5_825c4ea" / "campaign_toyoura_earth.csv")
    a = ap.parse_args(argv)
    runs, slow_runs = read_footprints(a.runs), read_footprints(a.slow_runs)
    campaign = read_campaign(a.campaign, K)
    for slope in sorted({s for s, entry, k in runs if entry == "fast" and k == K}):
        fast = runs[(slope, "fast", K)]
        slow = {**campaign.get((slope, "slow", K), {}), **slow_runs.get((slope, "slow", K), {})}
        print(f"{slope:g} deg, the fast entry to 66 N: "
              + ", ".join(f"bed {seed} x {x:+.0f} mm {z:.2f}" for (seed, x), z in fast.items()))
        print(line("against the slow entry", paired_difference(slow, fast)))
        print(line("against the campaign's fast rows read on the rise to 99 N",
                   paired_difference(campaign.get((slope, "fast", K), {}), fast)))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
