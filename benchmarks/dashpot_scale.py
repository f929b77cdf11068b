"""Is the load ramp's rate effect the contact dashpots'? One footprint with every dashpot scaled.

    python benchmarks/dashpot_scale.py --time-compression 5 --dashpot-divisor 5 --json PATH
        [--slope 0] [--entry slow] [--seed 0] [--offset-mm 0]

The load law compressed K times runs every velocity K times faster, so a viscous force c v is
K times larger than on the bench; dividing every dashpot coefficient by K (``--dashpot-divisor
K``) gives back the bench's viscous forces while keeping the compression's cost. If the
sinkage's dependence on the compression (docs/validation.md, "The load ramp's compression")
were those viscous forces, the divided run would sink as deep as a slow, uncompressed one.

The divisor acts on the normal, tangential and rolling dashpots of every contact (grain-grain,
grain-wall, grain-tool) for the run; the cached bed was prepared with the default. A
diagnostic, not an engine option: it wraps :func:`sinkenv.dem.contact.dashpot_constants`
before the engine is built, so nothing in the DEM code (and its code version) changes.
"""
from __future__ import annotations

import argparse
import time

import sinkenv.dem.contact as contact
from sinkenv.io import provenance, write_json_atomic


def _divide_dashpots(divisor: float) -> None:
    """Every (cn, ct, cr) the engine and the grain-tool contacts compute from now on, / divisor."""
    original = contact.dashpot_constants

    def divided(*args):
        return tuple(c / divisor for c in original(*args))

    contact.dashpot_constants = divided


def run(k: float, divisor: float, slope: float, entry: str, seed: int, offset_mm: float) -> dict:
    from sinkenv.bench import BenchCase, DEMSettings

    _divide_dashpots(divisor)
    dem = DEMSettings(time_compression=k, seeds=(seed,), footprints=(1e-3 * offset_mm,))
    case = BenchCase(slope_deg=slope, entry=entry, backend="dem", dem=dem)
    wall = time.perf_counter()
    _, result = case.simulate(False, 1e-3 * offset_mm, seed)
    c = result.curve
    return {"time_compression": k, "dashpot_divisor": divisor, "slope_deg": slope,
            "entry": entry, "seed": seed, "offset_mm": offset_mm,
            "sinkage_mm": 1e3 * result.sinkage_m, "wall_s": time.perf_counter() - wall,
            "curve": {"load_N": list(map(float, c.load_N)),
                      "sinkage_mm": [1e3 * float(z) for z in c.sinkage_m]},
            "provenance": provenance()}


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--time-compression", type=float, default=5.0)
    ap.add_argument("--dashpot-divisor", type=float, default=5.0)
    ap.add_argument("--slope", type=float, default=0.0)
    ap.add_argument("--entry", choices=("slow", "fast"), default="slow")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--offset-mm", type=float, default=0.0)
    ap.add_argument("--json", default=None)
    a = ap.parse_args(argv)
    if not 0.01 <= a.dashpot_divisor <= 100.0:
        ap.error(f"--dashpot-divisor must be in [0.01, 100], got {a.dashpot_divisor}")
    r = run(a.time_compression, a.dashpot_divisor, a.slope, a.entry, a.seed, a.offset_mm)
    print(f"x{r['time_compression']:g}, dashpots / {r['dashpot_divisor']:g}: "
          f"{r['sinkage_mm']:.2f} mm at the peak ({a.slope:g} deg, {a.entry}, bed {a.seed}, "
          f"x {a.offset_mm:+g} mm); wall {r['wall_s']:.0f} s")
    if a.json:
        write_json_atomic(a.json, r)


if __name__ == "__main__":
    main()
