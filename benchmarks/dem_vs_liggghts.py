"""sinkenv DEM engine vs LIGGGHTS 3.8 on the same settled 30k-particle bed.

    python benchmarks/dem_vs_liggghts.py [--json PATH] [--steps 3000] [--repeats 2]
        [--threads 2] [--nprocs 2] [--max-load 1.2] [--min-idle C] [--wait-load 600]
        [--skip-liggghts] [--pair-kernel blocked,scalar] [--moving-steps 20000]
        [--scaling [--sizes 10000,30000,100000]]

Workload (identical for both codes):

* bed: 30 000 spheres, R = 4 mm, settled by sinkenv (:func:`sinkenv.dem.settled_bed`,
  cached as .npz under ``cache/dem_beds``, git-ignored) in the 446 x 332 mm sandbox
  (floor + 4 side walls, open top; LIGGGHTS gets a box 0.20 m high); the very same
  positions and radii are written to the LIGGGHTS data file (%.17g); everything
  starts at rest;
* material Toyoura (sinkenv ``materials.csv``: rho 2650, E 5e7, nu 0.25, e 0.3,
  mu 0.65, mu_r 0.15) and rolling damping eta_r = 0.3 (the engine default);
* contact law: Hertz + Mindlin history + Ai et al. (2011) Type C rolling with
  k_r = 2.25 k_n mu_r^2 R*^2 and a viscous rolling dashpot below the cap, i.e.
  LIGGGHTS ``pair_style gran model hertz tangential history rolling_friction epsd``
  with ``coefficientRollingViscousDamping`` = eta_r, and sinkenv with
  ``restitution_model="edem"`` (beta = ln e / sqrt(ln^2 e + pi^2), as LIGGGHTS);
* dt = 0.2 Rayleigh time (3.1536e-5 s), the same Verlet skin (0.15 R = 0.6 mm,
  LIGGGHTS ``neighbor 0.0006 bin``, ``neigh_modify delay 0``), ``--steps`` steps.

Timing: sinkenv runs ``engine.step(steps)`` on a fresh engine (its construction, like
LIGGGHTS' setup and first neighbour build, is not timed; numba compilation and the
thread pool are warmed up on a throw-away engine first); LIGGGHTS' own "Loop time" of
``mpirun -np <nprocs> liggghts``. Each code is measured ``--repeats`` times (alternating)
and the best is reported as particle-steps/s = N steps / wall time. Before each run
the script waits (up to ``--wait-load`` s in total) for a quiet machine: 1-minute load
average below ``--max-load`` before the first run, and ~``threads`` idle cores (from
/proc/stat, ``--min-idle``) before every run (the load average then still counts our
own previous run); it prints a warning and records the load when it had to go on anyway.
Memory per particle: sinkenv = bytes of the engine's numpy arrays / N
(``engine.state_nbytes()``); LIGGGHTS = its "Memory usage per processor" x ranks / N.

Remaining differences between the two implementations (same law otherwise; see
benchmarks/liggghts/NOTES.md for the LIGGGHTS formulas):

* sinkenv clips the normal force at Fn >= 0 (no attraction while the dashpot pulls);
  LIGGGHTS (``limitForce off``) does not;
* sinkenv also caps the sticking tangential force (spring + dashpot) at mu Fn and the
  total rolling torque (spring + dashpot) at mu_r R* Fn; LIGGGHTS caps the spring
  parts only (tangential: it drops the dashpot while sliding, as sinkenv does);
* sinkenv projects the rolling-torque history onto the current tangent plane every
  step; LIGGGHTS epsd stores it unprojected;
* walls: sinkenv uses w_rel = w_i for rolling, LIGGGHTS w_i (R - dn/2)/(R - dn);
* integration: sinkenv symplectic Euler (v, w, then x), LIGGGHTS velocity Verlet
  (``nve/sphere``), the same trajectories up to where the velocities are sampled;
* LIGGGHTS prints "not located in any whitelist" for hertz/history/epsd: it runs its
  generic (unoptimised) template path for this model (reported as whitelist_warning);
* parallelism: sinkenv shares memory (numba OpenMP threads, fixed chunks, results
  bit-identical for any thread count); LIGGGHTS decomposes the box over MPI ranks.

The moving workload (``--moving-steps``, 0 to skip): the same bed, and a rigid disc (D = 100 mm,
20 mm thick, axis vertical, over the box's centre, its face 0.5 mm above the highest grain
top) pushed down at :data:`PUNCH_SPEED` for ``--moving-steps`` steps (20 000: 0.63 s, 12.6
mm of travel, a few millimetres into the bed): grains move, the lists rebuild, the tool's
contacts are computed. sinkenv drives an analytic cylinder through its particle-geom
contacts (:class:`~sinkenv.coupling.geom_contacts.GeomContacts`, one Python call a step, as
a kinematic tool of one's own is driven: ``examples/disc_punch.py``), LIGGGHTS a 96-sided
mesh (``fix mesh/surface/stress`` + ``wall/gran mesh`` + ``move/mesh linear``). Timed the
same way, best of ``--repeats``; the disc's final force is recorded to show it pushed.

``--scaling`` runs ``benchmarks/dem_scaling.py`` (sinkenv only: N = 10k, 30k, 100k,
1 and 2 threads) after the comparison; the 100k bed has to be settled once (minutes).
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import time
from pathlib import Path

import sinkenv  # noqa: F401  (first: it picks numba's threading layer before numba loads)
import numba
import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

import liggghts_runner as L  # noqa: E402

from sinkenv.dem import DEMEngine, load_material, rayleigh_time, settled_bed  # noqa: E402

N_PARTICLES = 30_000
RADIUS = 0.004
BOX = (0.446, 0.332)
LZ = 0.20
ETA_R = 0.3
CACHE = HERE.parent / "cache" / "dem_beds"
#: the moving workload's disc: diameter, thickness, gap above the highest grain top (m), speed
PUNCH_DIAMETER, PUNCH_THICKNESS, PUNCH_GAP = 0.100, 0.020, 0.0005
PUNCH_SPEED = 0.020  # m/s


def liggghts_material(mat, eta_r):
    return {"density": mat.density, "youngs_modulus": mat.young, "poisson": mat.poisson,
            "restitution": mat.restitution, "friction": mat.friction,
            "rolling_friction": mat.rolling_friction, "rolling_viscous_damping": eta_r}


def load_bed(n, verbose=True):
    t0 = time.perf_counter()
    key = CACHE / (f"bed_toyoura_5e+07_{n}_{BOX[0]:g}x{BOX[1]:g}_r{RADIUS:g}_p0_s0.npz")
    if verbose and not key.is_file():
        print(f"settling a {n}-particle bed with sinkenv (cached afterwards under {CACHE})"
              " ...", flush=True)
    pos, rad, info = settled_bed(n, box=BOX, radius=RADIUS, material="toyoura",
                                 cache_dir=CACHE)
    return pos, rad, info, time.perf_counter() - t0


def wait_quiet(max_load, idle_needed, deadline, first):
    """Wait until the machine looks quiet or the deadline passes; returns
    (loadavg_1min, idle_cores, waited_s, quiet)."""
    t0 = time.time()
    while True:
        load = os.getloadavg()[0]
        idle = L.idle_cores(1.0)
        quiet = idle >= idle_needed and (load < max_load or not first)
        if quiet or time.time() >= deadline:
            return load, idle, time.time() - t0, quiet
        time.sleep(10.0)


def time_sinkenv(pos, rad, mat, dt, skin, steps, threads, pair_kernel="scalar"):
    numba.set_num_threads(threads)
    eng = DEMEngine(pos, rad, mat, box=BOX, dt=dt, skin=skin, restitution_model="edem",
                    rolling_damping=ETA_R, pair_kernel=pair_kernel)
    b0 = eng.n_builds
    t0 = time.perf_counter()
    eng.step(steps)
    wall = time.perf_counter() - t0
    return {"wall_s": wall, "particle_steps_per_s": eng.n * steps / wall,
            "rebuilds": eng.n_builds - b0, "bytes_per_particle": eng.state_nbytes() / eng.n,
            "pairs_per_particle": eng.n_pairs / eng.n,
            "contacts_per_particle": eng.n_contacts / eng.n}


def _punch_scene(pos, rad):
    """The moving workload's disc as a :class:`punch_vs_liggghts.Scene` (its face 0.5 mm
    above the highest grain top), for the disc's geometry and LIGGGHTS' STL."""
    from punch_vs_liggghts import Scene

    top = float((pos[:, 2] + rad).max())
    return Scene(box=BOX, radius=RADIUS, strike_z=top - RADIUS, disc_gap=PUNCH_GAP,
                 disc_diameter=PUNCH_DIAMETER, disc_thickness=PUNCH_THICKNESS,
                 punch_speed=PUNCH_SPEED)


def moving_sinkenv(pos, rad, mat, dt, skin, steps, threads, pair_kernel="blocked"):
    """The disc pushed into the bed in sinkenv: a kinematic tool, one contact call and one
    step a step."""
    from sinkenv.coupling.geometry import CYLINDER
    from sinkenv.coupling.kinematic_tool import KinematicTool

    numba.set_num_threads(threads)
    scene = _punch_scene(pos, rad)
    eng = DEMEngine(pos, rad, mat, box=BOX, dt=dt, skin=skin, restitution_model="edem",
                    rolling_damping=ETA_R, pair_kernel=pair_kernel, max_overlap_ratio=0.3)
    disc = KinematicTool(eng, [CYLINDER], [[0.5 * PUNCH_DIAMETER, 0.5 * PUNCH_THICKNESS, 0.0]],
                         start=[0.5 * BOX[0], 0.5 * BOX[1],
                                scene.disc_start + 0.5 * PUNCH_THICKNESS],
                         velocity=[0.0, 0.0, -PUNCH_SPEED])
    b0 = eng.n_builds
    t0 = time.perf_counter()
    wrench = disc.step(steps)
    wall = time.perf_counter() - t0
    return {"wall_s": wall, "particle_steps_per_s": eng.n * steps / wall,
            "rebuilds": eng.n_builds - b0, "final_force_N": float(wrench[2]),
            "travel_m": PUNCH_SPEED * steps * dt}


def moving_liggghts(pos, rad, lmat, dt, skin, steps, nprocs):
    """The disc pushed into the bed in LIGGGHTS: a moving mesh, its force logged at the end."""
    import shutil
    import tempfile

    from punch_vs_liggghts import _disc_stl

    scene = _punch_scene(pos, rad)
    work = Path(tempfile.mkdtemp(prefix="liggghts_moving_"))
    try:
        L.write_data_file(work / "bed.data", pos, rad, lmat["density"], (BOX[0], BOX[1], LZ))
        _disc_stl(work / "disc.stl", scene)
        model = L._model_string("epsd")
        lines = L._common_head("bed.data", lmat, dt, (BOX[0], BOX[1], LZ), "epsd", skin, RADIUS,
                               ETA_R)
        lines += ["fix disc all mesh/surface/stress file disc.stl type 1",
                  f"fix wdisc all wall/gran {model} mesh n_meshes 1 meshes disc",
                  f"fix push all move/mesh mesh disc linear 0.0 0.0 {-PUNCH_SPEED!r}",
                  "variable fz equal f_disc[3]",
                  f'fix log all print {steps} "${{fz}}" file force.txt screen no title none',
                  f"thermo {steps}", f"run {steps}"]
        (work / "in.moving").write_text("\n".join(lines) + "\n")
        text = L._execute(work / "in.moving", nprocs, work, timeout=3600)
        res = L.parse_log(text)
        force = np.loadtxt(work / "force.txt", ndmin=1)
    finally:
        shutil.rmtree(work, ignore_errors=True)
    return {"wall_s": res["wall_s"], "n_particles": res["n_particles"],
            "particle_steps_per_s": res["n_particles"] * res["n_steps"] / res["wall_s"],
            "final_force_N": float(np.ravel(force)[-1]), "nprocs": res["procs"],
            "travel_m": PUNCH_SPEED * steps * dt}


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--json", type=Path, default=None, help="write the results here")
    ap.add_argument("--steps", type=int, default=3000)
    ap.add_argument("--repeats", type=int, default=2)
    ap.add_argument("--threads", type=int, default=2, help="numba threads for sinkenv")
    ap.add_argument("--nprocs", type=int, default=2, help="MPI ranks for LIGGGHTS")
    ap.add_argument("--skin", type=float, default=0.15 * RADIUS, help="Verlet skin (m)")
    ap.add_argument("--max-load", type=float, default=1.2,
                    help="1-min load average regarded as quiet before the first run")
    ap.add_argument("--min-idle", type=float, default=None,
                    help="idle cores required before each run (default: workers - 0.3)")
    ap.add_argument("--wait-load", type=float, default=600.0,
                    help="total seconds to wait for a quiet machine")
    ap.add_argument("--skip-liggghts", action="store_true")
    ap.add_argument("--pair-kernel", default="blocked,scalar",
                    help="sinkenv pair kernels to time, comma-separated (the first is the "
                         "headline figure): blocked (vector lanes) and/or scalar")
    ap.add_argument("--moving-steps", type=int, default=20000,
                    help="steps of the moving workload (a disc pushed into the bed); 0: skip")
    ap.add_argument("--scaling", action="store_true",
                    help="afterwards run benchmarks/dem_scaling.py (1 and 2 threads)")
    ap.add_argument("--sizes", default="10000,30000,100000", help="sizes for --scaling")
    args = ap.parse_args(argv)

    mat = load_material("toyoura")
    dt = 0.2 * rayleigh_time(mat, RADIUS)
    dt_l = L.default_dt(liggghts_material(mat, ETA_R), RADIUS)
    assert abs(dt - dt_l) <= 1e-12 * dt, (dt, dt_l)
    pos, rad, info, prep_s = load_bed(N_PARTICLES)
    n = len(pos)
    print(f"bed: N={n}, R={RADIUS * 1e3:g} mm, box {BOX[0]}x{BOX[1]} m, top z={pos[:, 2].max():.4f} m,"
          f" dt={dt:.6g} s, steps={args.steps}, skin={args.skin * 1e3:g} mm "
          f"(loaded/prepared in {prep_s:.1f} s)", flush=True)

    # numba compilation + thread-pool warm-up on a throw-away engine
    numba.set_num_threads(args.threads)
    kernels = args.pair_kernel.split(",")
    for kernel in kernels:
        warm = DEMEngine(pos, rad, mat, box=BOX, dt=dt, skin=args.skin,
                         restitution_model="edem", rolling_damping=ETA_R, pair_kernel=kernel)
        warm.step(100)
        del warm

    lmat = liggghts_material(mat, ETA_R)
    deadline = time.time() + args.wait_load
    runs = {**{f"sinkenv/{k}": [] for k in kernels}, "liggghts": [],
            **({f"moving/sinkenv/{k}": [] for k in kernels} if args.moving_steps else {}),
            **({"moving/liggghts": []} if args.moving_steps and not args.skip_liggghts else {})}
    warnings = []
    first = True
    for rep in range(args.repeats):
        codes = [f"sinkenv/{k}" for k in kernels] + ([] if args.skip_liggghts else ["liggghts"])
        if args.moving_steps:
            codes += [f"moving/{c}" for c in codes]
        for code in codes:
            need = args.threads if "sinkenv" in code else args.nprocs
            need = need - 0.3 if args.min_idle is None else args.min_idle
            load, idle, waited, quiet = wait_quiet(args.max_load, need, deadline, first)
            first = False
            if not quiet:
                msg = (f"WARNING: machine busy before {code} run {rep}: load1={load:.2f}, "
                       f"idle cores={idle:.2f} (other work is running; figures are low)")
                print(msg, flush=True)
                warnings.append(msg)
            if code.startswith("moving/sinkenv"):
                r = moving_sinkenv(pos, rad, mat, dt, args.skin, args.moving_steps, args.threads,
                                   code.split("/")[2])
            elif code == "moving/liggghts":
                r = moving_liggghts(pos, rad, lmat, dt, args.skin, args.moving_steps, args.nprocs)
            elif code.startswith("sinkenv"):
                r = time_sinkenv(pos, rad, mat, dt, args.skin, args.steps, args.threads,
                                 code.split("/")[1])
            else:
                r = L.run_liggghts(pos, rad, lmat, dt, args.steps, (BOX[0], BOX[1], LZ),
                                   nprocs=args.nprocs, rolling="epsd", skin=args.skin,
                                   rolling_damping=ETA_R, timeout=1800)
                r["bytes_per_particle"] = r["memory_mb_per_proc"] * 1e6 * r["nprocs"] / n
            r.update(loadavg_1min_before=load, idle_cores_before=idle, waited_s=waited,
                     loadavg_1min_after=os.getloadavg()[0])
            runs[code].append(r)
            print(f"  {code:15s} run {rep}: {r['particle_steps_per_s']:.4g} particle-steps/s "
                  f"(wall {r['wall_s']:.2f} s; load1 {load:.2f} -> {r['loadavg_1min_after']:.2f},"
                  f" idle cores before {idle:.2f})", flush=True)

    best = {k: max(v, key=lambda r: r["particle_steps_per_s"]) for k, v in runs.items() if v}
    s = best[f"sinkenv/{kernels[0]}"]
    lig = best["liggghts"]["particle_steps_per_s"] if "liggghts" in best else None
    out = {
        "pair_kernel": kernels[0],
        "by_pair_kernel": {k: {"particle_steps_per_s": best[f"sinkenv/{k}"]["particle_steps_per_s"],
                               "ratio": (best[f"sinkenv/{k}"]["particle_steps_per_s"] / lig
                                         if lig else None)} for k in kernels},
        "sinkenv_particle_steps_per_s": s["particle_steps_per_s"],
        "liggghts_particle_steps_per_s": (best["liggghts"]["particle_steps_per_s"]
                                          if "liggghts" in best else None),
        "ratio": (s["particle_steps_per_s"] / best["liggghts"]["particle_steps_per_s"]
                  if "liggghts" in best else None),
        "sinkenv_bytes_per_particle": s["bytes_per_particle"],
        "liggghts_bytes_per_particle": (best["liggghts"]["bytes_per_particle"]
                                        if "liggghts" in best else None),
        "sinkenv_threads": args.threads, "liggghts_ranks": args.nprocs,
        "n_particles": n, "n_steps": args.steps, "dt_s": dt, "skin_m": args.skin,
        "rolling_damping": ETA_R, "liggghts_pair_style": (best["liggghts"]["pair_style"]
                                                          if "liggghts" in best else None),
        "liggghts_whitelist_warning": (best["liggghts"].get("whitelist_warning")
                                       if "liggghts" in best else None),
        "numba_threading_layer": numba.threading_layer(),
        "cpu_count": os.cpu_count(), "machine": platform.processor() or platform.machine(),
        "warnings": warnings, "runs": runs, "bed_info": info,
    }
    if args.moving_steps:
        lig_m = best.get("moving/liggghts", {}).get("particle_steps_per_s")
        out["moving"] = {
            "n_steps": args.moving_steps, "punch_speed_m_s": PUNCH_SPEED,
            "travel_m": best[f"moving/sinkenv/{kernels[0]}"]["travel_m"],
            "liggghts_particle_steps_per_s": lig_m,
            "by_pair_kernel": {k: {
                "particle_steps_per_s": best[f"moving/sinkenv/{k}"]["particle_steps_per_s"],
                "final_force_N": best[f"moving/sinkenv/{k}"]["final_force_N"],
                "ratio": (best[f"moving/sinkenv/{k}"]["particle_steps_per_s"] / lig_m
                          if lig_m else None)} for k in kernels},
            "liggghts_final_force_N": best.get("moving/liggghts", {}).get("final_force_N")}
        out["moving_ratio"] = out["moving"]["by_pair_kernel"][kernels[0]]["ratio"]
    rows = [("code", "workers", "particle-steps/s", "wall (s)", "bytes/particle", "load1 before")]
    for k in kernels:
        b = best[f"sinkenv/{k}"]
        rows.append((f"sinkenv ({k})", f"{args.threads} threads",
                     f"{b['particle_steps_per_s']:.4g}", f"{b['wall_s']:.2f}",
                     f"{b['bytes_per_particle']:.0f}", f"{b['loadavg_1min_before']:.2f}"))
    if "liggghts" in best:
        g = best["liggghts"]
        rows.append(("LIGGGHTS 3.8", f"{args.nprocs} ranks", f"{g['particle_steps_per_s']:.4g}",
                     f"{g['wall_s']:.2f}", f"{g['bytes_per_particle']:.0f}",
                     f"{g['loadavg_1min_before']:.2f}"))
    widths = [max(len(r[c]) for r in rows) for c in range(len(rows[0]))]
    print()
    for r in rows:
        print("  ".join(x.ljust(w) for x, w in zip(r, widths)))
    if out["ratio"] is not None:
        for k in kernels:
            print(f"ratio sinkenv ({k}) / LIGGGHTS = {out['by_pair_kernel'][k]['ratio']:.3f}  "
                  f"(best of {args.repeats} each; N={n}, {args.steps} steps)")
    if args.moving_steps:
        m = out["moving"]
        for k in kernels:
            b = m["by_pair_kernel"][k]
            print(f"moving (disc pushed {1e3 * m['travel_m']:.1f} mm): sinkenv ({k}) "
                  f"{b['particle_steps_per_s']:.4g} particle-steps/s, final force "
                  f"{b['final_force_N']:.1f} N"
                  + (f"; ratio to LIGGGHTS {b['ratio']:.3f}" if b["ratio"] else ""))
        if m["liggghts_particle_steps_per_s"]:
            print(f"moving: LIGGGHTS {m['liggghts_particle_steps_per_s']:.4g} particle-steps/s, "
                  f"final force {m['liggghts_final_force_N']:.1f} N")
    if warnings:
        print(f"{len(warnings)} run(s) started on a busy machine, see warnings above")
    if args.json is not None:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(out, indent=2, default=float))
    if args.scaling:
        import dem_scaling
        out["scaling"] = dem_scaling.main(["--sizes", args.sizes, "--threads", "1,2"])
        if args.json is not None:
            args.json.write_text(json.dumps(out, indent=2, default=float))
    return out


if __name__ == "__main__":
    main()
