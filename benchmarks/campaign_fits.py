"""Bekker and RFT fitted to the DEM campaign instead of the bench, scored against both.

    python benchmarks/campaign_fits.py benchmarks/results/campaign_x10/campaign_toyoura_earth.csv \\
        [--json benchmarks/results/campaign_fits.json] [--no-rft]

Bekker: ``n`` and ``k_phi'`` from the campaign's 0-degree slow ensemble curve alone
(:func:`sinkenv.bench.cheap_models.fit_bekker`, target ``"campaign"``). RFT: ``xi`` so the RFT
bench hits the campaign's 0-degree sinkage at 66 N (:func:`~sinkenv.bench.cheap_models.calibrate_rft`,
a few MuJoCo runs of about 15 s). No bench point is fitted by either, so all four bench errors
are predictions. Each is printed beside the shipped fit (to the bench's 0-degree point) and
against the campaign's DEM means at every slope it holds. Nothing is written to ``models/``:
``sinkenv fit-models --target campaign --sweep CSV`` adopts the fits (with the env's switch to
the distilled model, since the env's nominal sinkage is Bekker's).
"""
from __future__ import annotations

import argparse
from dataclasses import replace
from pathlib import Path

import numpy as np

from sinkenv.bench.cheap_models import calibrate_rft, campaign_case, fit_bekker
from sinkenv.campaign_table import read_results
from sinkenv.distilled import campaign_cases
from sinkenv.reference import bench_sinkage
from sinkenv.terramechanics.bekker import BekkerModel


def errors(z: dict[float, float], truth: dict[float, float]) -> dict[str, float]:
    """Percent error of ``z`` against ``truth`` (mm) at every slope both hold."""
    return {f"{s:g}": 100.0 * (z[s] - truth[s]) / truth[s] for s in sorted(truth) if s in z}


def mean_abs(errs: dict[str, float]) -> float:
    return float(np.mean(np.abs(list(errs.values()))))


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("table", type=Path)
    ap.add_argument("--json", type=Path, default=None)
    ap.add_argument("--no-rft", action="store_true", help="skip the RFT fit (its MuJoCo runs)")
    a = ap.parse_args(argv)
    rows = read_results(a.table)
    flat = campaign_case(rows)
    dem = {c["slope_deg"]: c["sinkage_mm"] for c in campaign_cases(rows)
           if not c["failed"] and c["entry"] == "slow" and c["soil"] == "toyoura"
           and abs(c["gravity"] - 9.81) < 1e-9}
    bench = {s: 1e3 * z for s, z in bench_sinkage().items()}
    out: dict = {"table": str(a.table), "dem_mm": dem, "bench_mm": bench}

    shipped = BekkerModel.calibrated("toyoura")
    fit = fit_bekker(flat, target="campaign")["toyoura"]
    refit = replace(shipped, n=fit["n"], k_phi=fit["k_phi"], density=fit["density"])
    for name, model in (("bekker, shipped (bench 0 deg)", shipped),
                        ("bekker, fitted to the campaign", refit)):
        z = {s: 1e3 * model.sinkage(66.0, s, check=False) for s in sorted(set(dem) | set(bench))}
        out[name] = {"n": model.n, "k_phi": model.k_phi, "sinkage_mm": z,
                     "vs_bench_percent": errors(z, bench), "vs_dem_percent": errors(z, dem)}

    if not a.no_rft:
        from sinkenv.bench import BenchCase

        for name, xi in (("rft, shipped (bench 0 deg)", None),
                         ("rft, fitted to the campaign", calibrate_rft(campaign=flat)["xi"])):
            z = {s: 1e3 * BenchCase(slope_deg=s, entry="slow", backend="rft", rft_xi=xi)
                 .run().sinkage_m for s in sorted(set(dem) | set(bench))}
            out[name] = {"xi": xi, "sinkage_mm": z, "vs_bench_percent": errors(z, bench),
                         "vs_dem_percent": errors(z, dem)}

    print(f"campaign {a.table.name}: flat DEM {flat['sinkage_mm']:.2f} mm at 66 N "
          f"({flat['n_beds']} beds)")
    for name, r in out.items():
        if not isinstance(r, dict) or "vs_bench_percent" not in r:
            continue
        vb, vd = r["vs_bench_percent"], r["vs_dem_percent"]
        print(f"{name:>32}: bench " + " / ".join(f"{v:+.1f}" for v in vb.values())
              + f" % ({mean_abs(vb):.1f} % mean); DEM mean |miss| {mean_abs(vd):.1f} % over "
              f"{len(vd)} slopes")
        r["vs_bench_mean_abs_percent"], r["vs_dem_mean_abs_percent"] = mean_abs(vb), mean_abs(vd)
    if a.json:
        from sinkenv.io import write_json_atomic

        write_json_atomic(a.json, out)
        print(f"wrote {a.json}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
