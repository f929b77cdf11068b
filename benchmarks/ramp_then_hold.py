"""Is the load ramp's rate effect a creep? The fast entry to 66 N, then the peak held long.

    python benchmarks/ramp_then_hold.py --time-compression 10 --hold 4 --json PATH
        [--seed 0] [--offset-mm 0] [--slope 0] [--rolling-damping ETA]

One footprint of the default bed (``--seed``, ``--offset-mm``): the fast entry's rise compressed
``--time-compression`` times, as ``sinkenv bench --entry fast`` runs it, then ``--hold``
simulated seconds at the peak (not compressed), the palm's sinkage logged every 10 ms. If the
sinkage were a function of the time under load (a creep), a fast rise followed by a hold would
reach what a slow rise reaches in the same time; if it depends on the rise's rate itself, the
hold does not make up the difference (docs/validation.md, "The load ramp's compression").
``--rolling-damping`` overrides the grains' Type C rolling viscous damping for the run (the bed
is prepared with the default), to see how much of the rate effect is that dashpot's.
Prints the sinkage at the peak and after 0.1 / 0.5 / 1 / 2 / 4 s of hold.
"""
from __future__ import annotations

import argparse
import dataclasses
import time

import numpy as np

from sinkenv.bench.cases import BenchCase, DEMSettings
from sinkenv.io import provenance, write_json_atomic

PEAK_N = 66.0


def run(k: float, hold: float, seed: int, offset_mm: float, slope: float,
        rolling_damping: float | None) -> dict:
    case = BenchCase(slope_deg=slope, entry="fast", peak_load=PEAK_N,
                     dem=DEMSettings(time_compression=k))
    kw = {} if rolling_damping is None else {"rolling_damping": rolling_damping}
    bench, entry = case.prepare(False, 1e-3 * offset_mm, seed, **kw)
    # the case's compressed fast entry, then the hold set in simulated seconds
    entry = dataclasses.replace(entry, hold=hold)
    wall = time.perf_counter()
    result = bench.run_fast(entry, record_dt=0.01)
    c = result.curve
    t, load, z = (np.asarray(c.time_s), np.asarray(c.load_N), 1e3 * np.asarray(c.sinkage_m))
    i_peak = int(np.argmax(load >= PEAK_N - 1e-6))
    after = {f"{h:g}": float(np.interp(t[i_peak] + h, t, z)) for h in (0.1, 0.5, 1, 2, 4)
             if t[i_peak] + h <= t[-1] + 1e-9}
    return {"time_compression": k, "hold_s": hold, "seed": seed, "offset_mm": offset_mm,
            "slope_deg": slope, "rolling_damping": rolling_damping,
            "t_peak_s": float(t[i_peak]), "sinkage_at_peak_mm": float(z[i_peak]),
            "sinkage_after_hold_mm": after, "wall_s": time.perf_counter() - wall,
            "curve": {"time_s": t.tolist(), "load_N": load.tolist(), "sinkage_mm": z.tolist()},
            "provenance": provenance()}


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--time-compression", type=float, default=10.0)
    ap.add_argument("--hold", type=float, default=4.0, help="s at the peak, not compressed")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--offset-mm", type=float, default=0.0)
    ap.add_argument("--slope", type=float, default=0.0)
    ap.add_argument("--rolling-damping", type=float, default=None)
    ap.add_argument("--json", default=None)
    a = ap.parse_args(argv)
    r = run(a.time_compression, a.hold, a.seed, a.offset_mm, a.slope, a.rolling_damping)
    print(f"x{r['time_compression']:g}: {r['sinkage_at_peak_mm']:.2f} mm at {PEAK_N:g} N "
          f"(t = {r['t_peak_s']:.2f} s); after the hold: "
          + ", ".join(f"{h} s {z:.2f}" for h, z in r["sinkage_after_hold_mm"].items())
          + f" mm; wall {r['wall_s']:.0f} s")
    if a.json:
        write_json_atomic(a.json, r)


if __name__ == "__main__":
    main()
