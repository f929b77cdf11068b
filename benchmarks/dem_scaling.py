"""DEM engine throughput on settled Toyoura beds of 10k, 30k and 100k particles.

    python benchmarks/dem_scaling.py [--json PATH] [--sizes 10000,30000,100000]
                                     [--threads 1,2] [--seconds 3] [--repeats 3] [--cache DIR]

Each bed: 4 mm spheres, lattice fill then settling under gravity (sinkenv.dem.settled_bed;
the 30k bed is the 446 x 332 mm sandbox of the study, other sizes scale the box
laterally by sqrt(N / 30000) so the depth stays ~0.1 m). Settled beds are cached as
.npz under --cache (default: <repo>/cache/dem_beds, git-ignored). Since the cache holds
positions only (no contact histories), each bed is briefly re-settled before timing.
Reports particle-steps/s (N x steps / wall time, dt = 0.2 Rayleigh time; the best of
``--repeats`` timings of ``--seconds`` each, thread counts alternating) for each numba
thread count, neighbour-list rebuilds during the timing, and bytes of engine arrays per
particle. Head-to-head against LIGGGHTS 3.8 (same bed, same law, same dt):
benchmarks/dem_vs_liggghts.py (LIGGGHTS 2 ranks ~1.0e7 particle-steps/s on an idle
machine with hertz/history/epsd; target sinkenv >= 1.5x that on 2 threads).
"""
from __future__ import annotations

import argparse
import math
import time
from pathlib import Path

import sinkenv  # noqa: F401  (first: it picks numba's threading layer before numba loads)
import numba

from sinkenv.dem import DEMEngine, load_material, packing_fraction, settle, settled_bed
from sinkenv.io import write_json_atomic

BOX_30K = (0.446, 0.332)
RADIUS = 0.004


def box_for(n: int) -> tuple[float, float]:
    s = math.sqrt(n / 30_000)
    return (BOX_30K[0] * s, BOX_30K[1] * s)


def measure(engine: DEMEngine, threads: int, seconds: float) -> dict:
    numba.set_num_threads(threads)
    engine.step(50)  # warm-up (thread pool, caches)
    builds, steps, t0 = engine.n_builds, 0, time.perf_counter()
    while time.perf_counter() - t0 < seconds:
        engine.step(100)
        steps += 100
    wall = time.perf_counter() - t0
    return {"threads": threads, "steps": steps, "wall_s": wall,
            "particle_steps_per_s": engine.n * steps / wall,
            "rebuilds": engine.n_builds - builds}


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--json", type=Path, default=None, help="write results here")
    ap.add_argument("--sizes", default="10000,30000,100000")
    ap.add_argument("--threads", default="1,2")
    ap.add_argument("--pair-kernel", default="blocked", choices=("blocked", "scalar"),
                    help="the engine's pair kernel (default: the engine's default, blocked)")
    ap.add_argument("--seconds", type=float, default=3.0, help="timing per measurement")
    ap.add_argument("--repeats", type=int, default=3, help="timings per thread count (best kept)")
    ap.add_argument("--cache", type=Path,
                    default=Path(__file__).resolve().parent.parent / "cache" / "dem_beds")
    args = ap.parse_args(argv)
    threads = [t for t in (int(x) for x in args.threads.split(","))
               if t <= numba.config.NUMBA_NUM_THREADS]
    material = load_material("toyoura")
    results = {"material": material.name, "radius_m": RADIUS,
               "numba_threading_layer": None, "beds": []}
    for n in (int(x) for x in args.sizes.split(",")):
        box = box_for(n)
        t0 = time.perf_counter()
        pos, rad, info = settled_bed(n, box=box, radius=RADIUS, material=material,
                                     cache_dir=args.cache)
        prep = time.perf_counter() - t0
        eng = DEMEngine(pos, rad, material, box=box, pair_kernel=args.pair_kernel)
        resettle = settle(eng, t_max=0.5)
        pack = packing_fraction(eng.pos, eng.radius, box)
        bed = {"n": n, "pair_kernel": eng.pair_kernel, "box_m": box, "dt_s": eng.dt,
               "prepare_s": prep,
               "settle_info": info, "resettle": resettle, "packing": pack,
               "pairs_per_particle": eng.n_pairs / n,
               "contacts_per_particle": eng.n_contacts / n,
               "bytes_per_particle": eng.state_nbytes() / n, "runs": []}
        best: dict[int, dict] = {}
        for _ in range(args.repeats):  # alternate the thread counts; keep each one's best
            for t in threads:
                r = measure(eng, t, args.seconds)
                if t not in best or r["particle_steps_per_s"] > best[t]["particle_steps_per_s"]:
                    best[t] = r
        bed["runs"] = [best[t] for t in threads]
        results["beds"].append(bed)
        runs = ", ".join(f"{r['threads']} thr: {r['particle_steps_per_s']:.3g} p-steps/s "
                         f"({r['rebuilds']} rebuilds)" for r in bed["runs"])
        print(f"N={n:>6}: {runs}; {bed['bytes_per_particle']:.0f} B/particle; "
              f"packing bulk {pack['bulk']:.3f} overall {pack['overall']:.3f}; "
              f"contacts/N {bed['contacts_per_particle']:.2f}", flush=True)
    results["numba_threading_layer"] = numba.threading_layer()
    from sinkenv.io import provenance

    results["provenance"] = provenance()
    if args.json is not None:
        write_json_atomic(args.json, results)
    return results


if __name__ == "__main__":
    main()
