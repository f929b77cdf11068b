"""Does this machine give the DEM's bits of another? A hash of one short, fixed DEM history.

    python benchmarks/target_bits.py [--n 10000] [--steps 2000]
    NUMBA_CPU_NAME=x86-64-v3 NUMBA_CPU_FEATURES="" python benchmarks/target_bits.py

Settles a bed of ``n`` Toyoura spheres (4 mm; the sandbox scaled as in
``benchmarks/dem_scaling.py``) from its lattice fill, on one numba thread, in a cache folder of
its own for the compile target (so a bed built by other code is never reused), re-settles it
0.1 s and steps it ``steps`` more times, and prints the compile target with the first 16 hex
digits of a SHA-256 of the positions and velocities. The DEM is chaotic: any change of code,
rounding or summation order gives another hash, the same code on any CPU the same one. Two
machines whose hashes agree for a target build the same campaign beds on it (the campaigns'
target: docs/campaigns.md, "A bed is one realization"; recorded hashes there).
"""
from __future__ import annotations

import argparse
import hashlib
import math
import os
import tempfile
from pathlib import Path

import sinkenv  # noqa: F401  (first: it picks numba's threading layer before numba loads)
import numba

from sinkenv.dem import DEMEngine, load_material, settle, settled_bed
from sinkenv.sweep import host_target


def main(argv: list[str] | None = None) -> str:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--n", type=int, default=10000, help="spheres (1000 to 100000)")
    ap.add_argument("--steps", type=int, default=2000, help="steps after the re-settle")
    args = ap.parse_args(argv)
    if not 1000 <= args.n <= 100_000:
        ap.error(f"--n must be in [1000, 100000], got {args.n}")
    if not 1 <= args.steps <= 100_000:
        ap.error(f"--steps must be in [1, 100000], got {args.steps}")
    cpu, target = host_target()
    cache = Path(tempfile.gettempdir()) / "sinkenv_target_bits" / target
    numba.set_num_threads(1)
    material = load_material("toyoura")
    scale = math.sqrt(args.n / 30000)
    box = (0.446 * scale, 0.332 * scale)
    pos, rad, _ = settled_bed(args.n, box=box, radius=0.004, material=material, cache_dir=cache)
    eng = DEMEngine(pos, rad, material, box=box)
    settle(eng, t_max=0.1)
    eng.step(args.steps)
    digest = hashlib.sha256(eng.pos.tobytes() + eng.vel.tobytes()).hexdigest()[:16]
    print(f"{cpu}, numba target {target}, NUMBA_CPU_FEATURES="
          f"{os.environ.get('NUMBA_CPU_FEATURES')!r}: n {args.n}, steps {args.steps}: {digest}")
    return digest


if __name__ == "__main__":
    main()
