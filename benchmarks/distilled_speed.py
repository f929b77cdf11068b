"""Cost of one footstep of the distilled model (``sinkenv.distilled``), one core.

    python benchmarks/distilled_speed.py [--n 20000] [--shipped]

The campaign is not run yet, so the model is fitted to a synthetic campaign of the real one's
shape (2 soils, Toyoura on Earth and the regolith on the Moon, Mars and Earth, slow and fast
entries, 0 to 35 deg in 5-deg steps, curves to 1.5 x the peak): the cost depends on the
tables' sizes, not on their values. Prints microseconds a footstep at a pure entry speed
(one entry evaluated) and at an intermediate one (both), on Earth and between two gravities.
``--shipped`` times the fitted model (``models/distilled_model.json``) instead, on each of its
sheets (soil, entry, gravity) over the loads and slopes its campaign holds.
"""
from __future__ import annotations

import argparse
import time

import numpy as np

from sinkenv.distilled import EnsembleCurve, fit, peak_load


def synthetic_campaign() -> list[EnsembleCurve]:
    f = np.linspace(5.0 / 66.0, 1.5, 30)
    out = []
    for soil, gs in (("toyoura", (9.81,)), ("regolith", (1.62, 3.71, 9.81))):
        for g in gs:
            for entry in ("slow", "fast"):
                for slope in range(0, 40, 5):
                    z = 12.0 * (1 + (slope / 28.0) ** 2) * np.clip(f - f[0], 0, None) ** 0.9
                    out.append(EnsembleCurve(soil, g, entry, float(slope), f.tolist(),
                                             z.tolist(), (0.05 * z).tolist(), 3))
    return out


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=20000, help="footsteps per timing")
    ap.add_argument("--shipped", action="store_true",
                    help="time models/distilled_model.json on its own sheets")
    a = ap.parse_args(argv)
    rng = np.random.default_rng(0)
    out = {}
    if a.shipped:
        from sinkenv.distilled import load_distilled

        model = load_distilled()
        cases = []
        for key, sheet in model.sheets.items():
            soil, entry, g = key.split("|")
            cases.append((f"{soil}, {entry}, g {float(g):g}", soil, float(g),
                          0.0 if entry == "slow" else 1.0, sheet.f_star[0], sheet.f_star[-1],
                          sheet.campaign_slopes[-1]))
    else:
        model = fit(synthetic_campaign(), "table")
        cases = [("earth, slow", "toyoura", 9.81, 0.0, 0.1, 1.5, 34.0),
                 ("earth, speed 0.5", "toyoura", 9.81, 0.5, 0.1, 1.5, 34.0),
                 ("g 2.5 (two gravities), slow", "regolith", 2.5, 0.0, 0.1, 1.5, 34.0),
                 ("g 2.5, speed 0.5", "regolith", 2.5, 0.5, 0.1, 1.5, 34.0)]
    for label, soil, g, speed, f_lo, f_hi, top in cases:
        loads = rng.uniform(f_lo, f_hi, a.n) * peak_load(g)
        slopes = rng.uniform(0.0, top, a.n)
        best = float("inf")
        for _ in range(3):
            t0 = time.perf_counter()
            for load, slope in zip(loads.tolist(), slopes.tolist()):
                model.sinkage(load, slope, g, speed, soil)
            best = min(best, (time.perf_counter() - t0) / a.n)
        out[label] = 1e6 * best
        print(f"{label:>30}: {1e6 * best:6.2f} us a footstep (best of 3 x {a.n})")
    return out


if __name__ == "__main__":
    main()
