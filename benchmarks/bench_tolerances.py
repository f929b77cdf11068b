"""The bench reproduction against issue 19's tolerances, from ``sinkenv bench --json`` files.

    python benchmarks/bench_tolerances.py benchmarks/results/bench_slow_all.json \
        [--fast benchmarks/results/bench_fast.json] [--plot benchmarks/results/sinkage_vs_slope.png]

Slow entry (the bench published this one), at each slope the bench measured (0, 15, 25, 35
deg): the ensemble mean within 10 % of the measurement, and its 95 % CI inside +-15 % of it
(the case's own CI over its beds, and beside it the CI the campaign's pooled bed scatter gives
that many beds, where the file has it). At the slopes the bench ran but did not publish (5, 10,
20, 30 deg) there is no number to meet: the script prints the DEM's figures and the bench's
words ("similar from 0 to 10 degrees", "grows sharply beyond 20 degrees") beside them.

Fast entry (``--fast``, the same beds and footprints): paired by bed and footprint, per bed the
mean of its footprints' fast / slow ratios, then the mean over beds with its 95 % CI over beds
(the beds are the independent unit): within 10 % of the slow entry at 0 to 25 deg, deeper than
slow at 35 deg (the bench: a faster entry collapsed more, most at 35 deg).

``--plot``: the README's figure, sinkage against slope: the bench's points, the DEM's means
with their CI, and every cheap model (RFT run here, about 15 s a slope; Bekker; the distilled
model where fitted).
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from sinkenv.campaign_table import paired_difference
from sinkenv.reference import bench_sinkage

MEAN_TOLERANCE = 0.10   # the mean within 10 % of the bench
CI_TOLERANCE = 0.15     # the CI inside +-15 % of the bench
FAST_TOLERANCE = 0.10   # fast within 10 % of slow at 0 to 25 deg


def read_cases(path: Path) -> tuple[dict[float, dict], list[float]]:
    """A ``sinkenv bench --json`` file's cases by slope, and its failed slopes."""
    d = json.loads(path.read_text())
    cases = {float(c["slope_deg"]): c for c in d.get("cases", [])}
    return cases, sorted(float(f["slope_deg"]) for f in d.get("failed", []))


def slow_verdict(case: dict, bench_mm: float) -> dict:
    """The slow entry's case against the bench's measurement ``bench_mm``."""
    m, ci = case["sinkage_mm"], case.get("sinkage_ci_mm")
    pooled = case.get("sinkage_ci_pooled_mm")
    diff = (m - bench_mm) / bench_mm

    def inside(c):
        return None if c is None else (abs(m + c - bench_mm) <= CI_TOLERANCE * bench_mm
                                       and abs(m - c - bench_mm) <= CI_TOLERANCE * bench_mm)
    return {"mean_mm": m, "ci_mm": ci, "ci_pooled_mm": pooled, "bench_mm": bench_mm,
            "diff": diff, "mean_ok": abs(diff) <= MEAN_TOLERANCE, "ci_ok": inside(ci),
            "ci_pooled_ok": inside(pooled)}


def paired_fast_slow(slow: dict, fast: dict) -> dict | None:
    """Fast against slow on the same beds and footprints, the campaign's own statistic
    (:func:`sinkenv.campaign_table.paired_difference`: per bed the mean of its footprints'
    fast / slow - 1, then the mean over beds and its 95 % CI over beds), as fractions."""
    def by_footprint(case: dict) -> dict:
        return {(s["seed"], s["offset_mm"]): s["sinkage_mm"] for s in case.get("samples", [])}

    d = paired_difference(by_footprint(slow), by_footprint(fast))
    if d is None:
        return None
    return {"diff": d["diff_percent"] / 100.0, "ci": d["diff_ci_percent"] / 100.0,
            "n_beds": d["n_beds"], "slow_mm": d["slow_mm"], "fast_mm": d["fast_mm"]}


def fast_verdict(slope: float, pair: dict) -> bool | None:
    """Within 10 % at 0 to 25 deg; deeper than slow at 35 deg (the mean over beds above zero;
    the report says beside it whether the CI excludes zero); None elsewhere (no target)."""
    if slope <= 25.0:
        return abs(pair["diff"]) <= FAST_TOLERANCE
    if slope == 35.0:
        return pair["diff"] > 0.0
    return None


def _yes(ok: bool | None) -> str:
    return "-" if ok is None else "yes" if ok else "MISSED"


def report(slow_path: Path, fast_path: Path | None = None) -> dict:
    """Print the verdicts; return them (JSON-ready)."""
    slow, failed = read_cases(slow_path)
    ref = {s: 1e3 * v for s, v in bench_sinkage().items()}
    out = {"slow": {}, "fast": {}, "failed_slopes": failed, "slow_json": str(slow_path)}
    print(f"slow entry at 66 N ({slow_path}): mean +- 95 % CI over beds, against the bench "
          f"(mean within {100 * MEAN_TOLERANCE:.0f} %, CI inside +-{100 * CI_TOLERANCE:.0f} %)")
    print(f"{'slope':>5} {'DEM mm':>16} {'pooled CI':>9} {'bench':>6} {'diff %':>7} "
          f"{'mean':>6} {'CI':>6} {'pooled':>6}")
    for s, c in sorted(slow.items()):
        ci = c.get("sinkage_ci_mm")
        z = f"{c['sinkage_mm']:.2f}" + (f" +- {ci:.2f}" if ci is not None else "")
        pooled = c.get("sinkage_ci_pooled_mm")
        pz = "-" if pooled is None else f"+-{pooled:.2f}"
        if s in ref:
            v = slow_verdict(c, ref[s])
            out["slow"][s] = v
            print(f"{s:5g} {z:>16} {pz:>9} {ref[s]:6.2f} {100 * v['diff']:+7.1f} "
                  f"{_yes(v['mean_ok']):>6} {_yes(v['ci_ok']):>6} {_yes(v['ci_pooled_ok']):>6}")
        else:
            out["slow"][s] = {"mean_mm": c["sinkage_mm"], "ci_mm": ci, "ci_pooled_mm": pooled}
            print(f"{s:5g} {z:>16} {pz:>9} {'-':>6} {'-':>7} {'-':>6} {'-':>6} {'-':>6}")
    for s in failed:
        print(f"{s:5g} {'slope failure':>16}")
    have = {s: c["sinkage_mm"] for s, c in slow.items()}
    if {0.0, 5.0, 10.0} <= have.keys():
        spread = (max(have[s] for s in (0.0, 5.0, 10.0)) / min(have[s] for s in (0.0, 5.0, 10.0))
                  - 1.0)
        print(f"the bench's 'similar from 0 to 10 degrees': the DEM's 0 / 5 / 10 deg differ by "
              f"{100 * spread:.0f} % (largest over smallest)")
        out["spread_0_to_10"] = spread
    if {20.0, 25.0, 30.0, 35.0} <= have.keys():
        rises = [have[b] - have[a] for a, b in ((0.0, 10.0), (10.0, 20.0), (20.0, 30.0))
                 if a in have and b in have]
        print("the bench's 'grows sharply beyond 20 degrees': the DEM's rise per 10 deg "
              + " / ".join(f"{r:.1f}" for r in rises) + " mm over 0-10 / 10-20 / 20-30 deg")
    if fast_path is not None:
        fast, _ = read_cases(fast_path)
        print(f"\nfast entry against slow ({fast_path}), paired by bed and footprint:")
        for s in sorted(fast.keys() & slow.keys()):
            pair = paired_fast_slow(slow[s], fast[s])
            if pair is None:
                continue
            ok = fast_verdict(s, pair)
            target = ("within 10 %" if s <= 25 else "deeper" if s == 35 else "no target")
            # the difference told from the beds' scatter: its CI excludes zero
            pair.update(ok=ok, target=target,
                        significant=bool(abs(pair["diff"]) > pair["ci"]))
            out["fast"][s] = pair
            print(f"{s:5g} deg: slow {pair['slow_mm']:.2f} mm, fast {pair['fast_mm']:.2f} mm, "
                  f"{100 * pair['diff']:+.1f} +- {100 * pair['ci']:.1f} % ({pair['n_beds']} beds; "
                  f"{target}: {_yes(ok)}; "
                  f"{'outside' if pair['significant'] else 'inside'} the beds' scatter)")
    return out


def plot(slow_path: Path, path: Path) -> Path:
    """The bench, the DEM ensemble of ``slow_path`` with its CI, and every cheap model."""
    sys.path.insert(0, str(Path(__file__).parent))
    from campaign_plots import cheap_models

    from sinkenv.plots import plot_sinkage_vs_slope
    from sinkenv.terramechanics.bekker import BekkerModel

    slow, failed = read_cases(slow_path)
    cases = [dict(c, wrist=c.get("wrist", "rigid")) for _, c in sorted(slow.items())]
    slopes = sorted(slow)
    bekker = BekkerModel.calibrated("toyoura")
    cases += [{"backend": "bekker", "entry": "slow", "soil": "toyoura", "gravity": 9.81,
               "slope_deg": s, "wrist": "rigid",
               "sinkage_mm": 1e3 * bekker.sinkage(66.0, s, check=False)} for s in slopes]
    cases += cheap_models(slopes)
    return plot_sinkage_vs_slope(cases, path, failed_slopes=failed,
                                 title="Slow entry, 66 N: bench, DEM (sinkenv bench), cheap models")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("slow", type=Path, help="sinkenv bench --entry slow --json file")
    ap.add_argument("--fast", type=Path, default=None, help="sinkenv bench --entry fast --json file")
    ap.add_argument("--json", type=Path, default=None, help="write the verdicts here")
    ap.add_argument("--plot", type=Path, default=None, help="draw sinkage against slope here")
    a = ap.parse_args(argv)
    out = report(a.slow, a.fast)
    if a.json:
        from sinkenv.io import provenance, write_json_atomic

        write_json_atomic(a.json, {**out, "provenance": provenance()})
        print(f"wrote {a.json}")
    if a.plot:
        print(f"wrote {plot(a.slow, a.plot)}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
