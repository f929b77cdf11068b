"""Pool the compression study's footprints: mean +- 95 % CI over beds, and fast against slow.

    python benchmarks/compression_summary.py [--dir benchmarks/results/time_compression/fp]
        [--campaign benchmarks/results/campaign_x10/campaign_toyoura_earth.csv] [--json PATH]
        [--plot PATH] [--single benchmarks/results/time_compression]

Reads the one-footprint JSONs that ``benchmarks/compression_convergence.sh`` writes
(``<slope>_<entry>_tc<K>_s<bed>_x<mm>.json``, each a ``sinkenv bench --json`` file). For each
(slope, entry, compression) it prints the sinkage at 66 N as the mean over beds of the bed
means with its 95 % CI over beds (:func:`sinkenv.stats.nested_summary`), and for each
(slope, compression) the fast entry against the slow paired by footprint (the same bed and
offset; :func:`sinkenv.campaign_table.paired_difference`, the campaign datasheet's statistic
too), mean +- 95 % CI over the beds' mean ratios. ``--plot`` draws the sinkage against the
compression, each entry's ensemble means with their CI as error bars, and the single-footprint runs of ``--single``
(``slow_tc<K>.json`` / ``fast_tc<K>.json``, bed 0 at x = 0) as open markers. ``--campaign`` adds a campaign table's rows (at ``--campaign-compression``, default x10:
the archived table), read at 66 N off each row's curve, for comparison.
"""
from __future__ import annotations

import argparse
import json
import re
from collections import defaultdict
from pathlib import Path

import numpy as np

from sinkenv.campaign_table import paired_difference, read_results, sinkage_at
from sinkenv.stats import nested_summary

NAME = re.compile(r"^(?P<slope>[\d.]+)_(?P<entry>slow|fast)_tc(?P<k>[\d.]+)_s(?P<seed>\d+)"
                  r"_x(?P<x>-?[\d.]+)\.json$")
PEAK_N = 66.0


def read_footprints(folder: Path) -> dict:
    """{(slope, entry, k): {(seed, x_mm): sinkage_mm}} from the one-footprint JSONs."""
    out: dict = defaultdict(dict)
    for path in sorted(folder.glob("*.json")):
        m = NAME.match(path.name)
        if m is None:
            continue
        cases = json.loads(path.read_text())["cases"]
        if not cases:  # a slope failure: no sinkage
            continue
        key = (float(m["slope"]), m["entry"], float(m["k"]))
        out[key][(int(m["seed"]), float(m["x"]))] = float(cases[0]["sinkage_mm"])
    return out


def read_campaign(path: Path, k: float) -> dict:
    """The campaign table's rows at 66 N (interpolated along each row's curve), same layout."""
    out: dict = defaultdict(dict)
    for row in read_results(path):
        if row["status"] != "ok" or row["gravity"] != "earth" or row["soil"] != "toyoura":
            continue
        key = (float(row["slope_deg"]), row["entry"], k)
        out[key][(int(row["seed"]), float(row["footprint_mm"]))] = sinkage_at(row, PEAK_N)
    return out


def by_bed(samples: dict) -> list[list[float]]:
    beds: dict = defaultdict(list)
    for (seed, _x), z in sorted(samples.items()):
        beds[seed].append(z)
    return [beds[s] for s in sorted(beds)]


def summarise(data: dict) -> dict:
    rows = {}
    for key in sorted(data):
        s = nested_summary(by_bed(data[key]))
        rows[key] = {"slope_deg": key[0], "entry": key[1], "time_compression": key[2],
                     "sinkage_mm": s["mean"], "ci_mm": s["ci"], "n": len(data[key]),
                     "sd_bed_mm": s["sd_bed"], "sd_footprint_mm": s["sd_footprint"],
                     "samples": {f"{seed}:{x:g}": z for (seed, x), z in sorted(data[key].items())}}
    pairs = {}
    for slope, entry, k in sorted(data):
        if entry != "slow" or (slope, "fast", k) not in data:
            continue
        d = paired_difference(data[(slope, "slow", k)], data[(slope, "fast", k)])
        if d is None:
            continue
        pairs[(slope, k)] = {"slope_deg": slope, "time_compression": k,
                             "fast_vs_slow_percent": d["diff_percent"],
                             "ci_percent": d["diff_ci_percent"], "n_pairs": d["n_pairs"],
                             "n_beds": d["n_beds"]}
    return {"cases": list(rows.values()), "fast_vs_slow": list(pairs.values())}


def read_single(folder: Path) -> dict:
    """{(entry, k): sinkage_mm} of the single-footprint runs (``<entry>_tc<K>.json``)."""
    out = {}
    for path in sorted(folder.glob("*_tc*.json")):
        m = re.match(r"^(slow|fast)_tc([\d.]+)\.json$", path.name)
        if m:
            out[(m[1], float(m[2]))] = float(json.loads(path.read_text())["cases"][0]["sinkage_mm"])
    return out


def plot(res: dict, single: dict, path: Path, slope: float = 0.0) -> None:
    """Sinkage at 66 N against the compression at one slope, both entries."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    colours = {"slow": "tab:blue", "fast": "tab:orange"}
    shift = {"slow": 0.97, "fast": 1.03}  # side by side at the same compression
    for entry, colour in colours.items():
        rows = sorted((r for r in res["cases"] if r["entry"] == entry and r["slope_deg"] == slope
                       and r["n"] > 1), key=lambda r: r["time_compression"])
        if rows:
            k = np.array([r["time_compression"] for r in rows]) * shift[entry]
            ax.errorbar(k, [r["sinkage_mm"] for r in rows], yerr=[r["ci_mm"] for r in rows],
                        fmt="o-", color=colour, capsize=4,
                        label=f"{entry} entry, 3 beds x 3 footprints (95 % CI)")
        pts = sorted((k, z) for (e, k), z in single.items() if e == entry)
        if pts and slope == 0.0:
            ax.plot([k * shift[entry] for k, _ in pts], [z for _, z in pts], "o--", mfc="none",
                    color=colour, alpha=0.7, label=f"{entry} entry, one footprint (bed 0, x = 0)")
    if slope == 0.0:
        ax.axhline(12.98, color="k", lw=1, ls=":", label="bench, slow entry (12.98 mm)")
    ax.set_xscale("log")
    ticks = [1.25, 2.5, 5, 10]
    ax.set_xticks(ticks, [f"x{t:g}" for t in ticks])
    ax.minorticks_off()
    ax.invert_xaxis()  # slower ramps to the right
    ax.set_xlabel("load law's time compression (slower ramp to the right)")
    ax.set_ylabel("sinkage at 66 N, mm")
    ax.set_title(f"The load ramp's compression, {slope:g} deg, Toyoura, 66 N")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dir", type=Path, default=Path("benchmarks/results/time_compression/fp"))
    ap.add_argument("--campaign", type=Path, default=None)
    ap.add_argument("--campaign-compression", type=float, default=10.0,
                    help="the time compression the campaign table ran at (its code version's "
                         "default: x10 for the archived table of 2026-12-18 to 21)")
    ap.add_argument("--json", type=Path, default=None)
    ap.add_argument("--plot", type=Path, default=None)
    ap.add_argument("--single", type=Path, default=Path("benchmarks/results/time_compression"))
    a = ap.parse_args(argv)
    data = read_footprints(a.dir)
    if a.campaign is not None:  # footprint by footprint: a one-footprint run to 66 N wins
        for key, samples in read_campaign(a.campaign, a.campaign_compression).items():
            data[key] = samples | data.get(key, {})
    res = summarise(data)
    print(f"{'slope':>5} {'entry':>5} {'x':>5} {'n':>3} {'sinkage mm (95% CI)':>20} "
          f"{'sd bed':>7} {'sd fp':>6}")
    for r in res["cases"]:
        print(f"{r['slope_deg']:5g} {r['entry']:>5} {r['time_compression']:5g} {r['n']:3d} "
              f"{r['sinkage_mm']:10.2f} +- {r['ci_mm']:5.2f}   {r['sd_bed_mm']:7.2f} "
              f"{r['sd_footprint_mm']:6.2f}")
    print("\nfast against slow, paired by footprint (mean over beds +- 95 % CI)")
    for p in res["fast_vs_slow"]:
        print(f"{p['slope_deg']:5g} deg x{p['time_compression']:<5g} {p['fast_vs_slow_percent']:+6.1f} "
              f"+- {p['ci_percent']:4.1f} %  ({p['n_pairs']} pairs on {p['n_beds']} beds)")
    if a.json is not None:
        from sinkenv.io import write_json_atomic
        write_json_atomic(a.json, res)
    if a.plot is not None:
        plot(res, read_single(a.single), a.plot)
        print(f"wrote {a.plot}")


if __name__ == "__main__":
    main()
