"""One-footprint variants (``benchmarks/footprint_variant.py --peak-factor 1.5``) against the
campaign's rows of the same bed, footprint, slope and entry, at 66 N.

    python benchmarks/variant_vs_campaign.py benchmarks/results/tool_friction/*.json
        [--table benchmarks/results/campaign_x5_825c4ea/campaign_toyoura_earth.csv] [--json PATH]

A variant pairs with a row only where the row's bed is the one the variant ran on: the same
bed fingerprint (``packing_bulk``, the bed's packing to the last bit; recorded by variants
from 2026-12-24 on), or for an older variant without it, both compiled for the campaign's
pinned target (``numba_target`` ``x86-64-v3``; a variant run under
``benchmarks/campaign_tranches.sh``'s ``pinned`` environment and cache). A row of another
realization of the bed's seed (another CPU target) is another bed: the variant is then listed
against the case's mean over beds, unpaired. Prints, per variant, the table's value, the variant's,
and their difference in per cent; then each slope's paired mean.
"""
from __future__ import annotations

import argparse
import json
from collections import defaultdict
from pathlib import Path

from sinkenv.bench.load_law import bench_peak_load
from sinkenv.campaign_table import bed_means, sinkage_at
from sinkenv.io import write_json_atomic
from sinkenv.sweep import read_results

PINNED = "x86-64-v3"


def compare(variants: list[dict], rows: list[dict], load: float) -> list[dict]:
    """One entry per variant: its sinkage, the table row's of the same bed and footprint
    (``paired`` True where the row is of the pinned target) or the case's mean over beds."""
    ok = [r for r in rows if r["status"] == "ok"]
    means = {k: sum(v) / len(v) for k, v in bed_means(ok, load).items() if v}
    out = []
    for v in variants:
        key = (float(v["slope_deg"]), v["entry"], int(v["seed"]), float(v["offset_mm"]))
        same = [r for r in ok if (float(r["slope_deg"]), r["entry"], int(r["seed"]),
                                  float(r["footprint_mm"])) == key]
        pinned = [r for r in same if same_bed(v, r)]
        entry = {"slope_deg": key[0], "entry": key[1], "seed": key[2], "offset_mm": key[3],
                 "variant_mm": float(v["sinkage_mm"]), "changes": _changes(v)}
        if pinned:
            entry.update(paired=True, table_mm=sinkage_at(pinned[0], load))
        elif (key[0], key[1]) in means:
            entry.update(paired=False, table_mm=means[(key[0], key[1])])
        else:
            continue
        entry["difference_percent"] = 100.0 * (entry["variant_mm"] / entry["table_mm"] - 1.0)
        out.append(entry)
    return sorted(out, key=lambda e: (e["changes"], e["slope_deg"], e["seed"], e["offset_mm"]))


def same_bed(variant: dict, row: dict) -> bool:
    """Whether a table row ran on the variant's bed: equal ``packing_bulk`` where the variant
    recorded it, else the row compiled for the pinned target."""
    pack = variant.get("packing_bulk")
    if pack is not None:
        return bool(row.get("packing_bulk")) and float(row["packing_bulk"]) == float(pack)
    return row.get("numba_target") == PINNED


def _changes(v: dict) -> str:
    """What a variant changed, as its flags would say it ("none": the model as it is)."""
    parts = [f"{k} {v[k]:g}" for k in ("dashpot_divisor", "hinge_factor", "slider_factor")
             if v.get(k, 1.0) != 1.0]
    parts += [f"{k} {v[k]:g}" for k in ("sliding_friction", "rolling_friction", "tool_friction",
                                        "tool_rolling_friction", "opening_limit_deg",
                                        "stop_timeconst_s")
              if v.get(k) is not None]
    return ", ".join(parts) or "none"


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("variants", nargs="+", type=Path)
    # the committed variants ran on the DEM code before 2026-12-25 (the placement fix): its table
    ap.add_argument("--table", type=Path,
                    default=Path("benchmarks/results/campaign_x5_825c4ea/campaign_toyoura_earth.csv"))
    ap.add_argument("--json", type=Path, default=None)
    a = ap.parse_args(argv)
    variants = [json.loads(p.read_text()) for p in a.variants]
    short = [str(p) for p, v in zip(a.variants, variants) if v.get("peak_load_N", 0) < 98.9]
    if short:
        ap.error(f"variants not run to the campaign's 99 N (--peak-factor 1.5): {short}")
    load = bench_peak_load("earth")
    result = compare(variants, read_results(a.table), load)
    print(f"at {load:g} N; table {a.table}")
    print("| change | slope | bed | x, mm | table, mm | variant, mm | difference |")
    print("|---|---|---|---|---|---|---|")
    paired = defaultdict(list)
    for e in result:
        tag = "" if e["paired"] else " (unpaired: the case's mean over beds)"
        print(f"| {e['changes']} | {e['slope_deg']:g} | {e['seed']} | {e['offset_mm']:+g} | "
              f"{e['table_mm']:.2f}{tag} | {e['variant_mm']:.2f} | {e['difference_percent']:+.1f} % |")
        if e["paired"]:
            paired[(e["changes"], e["slope_deg"])].append(e)
    for (change, slope), es in sorted(paired.items()):
        t = sum(e["table_mm"] for e in es) / len(es)
        v = sum(e["variant_mm"] for e in es) / len(es)
        print(f"{change}, {slope:g} deg, {len(es)} paired footprints: table {t:.2f} mm, "
              f"variant {v:.2f} mm ({100 * (v / t - 1):+.1f} %)")
    if a.json:
        write_json_atomic(a.json, {"load_N": load, "table": str(a.table), "variants": result})


if __name__ == "__main__":
    main()
