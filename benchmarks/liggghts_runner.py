"""Run LIGGGHTS 3.8 (Debian package ``liggghts``) as a benchmark peer.

Importable module and CLI.  Everything is in SI units.

API
---
write_data_file(path, positions, radii, density, box)
    Write a LIGGGHTS data file (atom_style granular:
    ``id type diameter density x y z``).
write_input(path, data_file, material, dt, nsteps, box, nprocs, ...)
    Write the benchmark input script (hertz / tangential history /
    rolling_friction epsd2, 5 primitive walls: floor + 4 sides, gravity,
    nve/sphere).  Returns the pair_style string it used.
parse_log(text) -> dict
    Loop time, steps, atoms, procs, memory per processor, version.
run_liggghts(positions, radii, material, dt, nsteps, box, nprocs=2,
             workdir=None) -> dict
    Keys: wall_s, n_particles, n_steps, particle_steps_per_s,
    memory_mb_per_proc, version, pair_style (+ a few extra diagnostics).
liggghts_settled_bed(...) -> (positions, radii)
    Settled bed of ~30 000 spheres (R = 4 mm) in a 0.446 x 0.332 m box,
    made by LIGGGHTS itself, cached in benchmarks/liggghts/bed_30k.npz.
rayleigh_time(radius, density, youngs, poisson)
TOYOURA
    The material dict used by the benchmark.

CLI
---
    python benchmarks/liggghts_runner.py --selftest [--steps 3000]
        [--nprocs 1 2] [--repeats 2] [--rolling epsd2|epsd] [--wait-idle S]
        [--rebuild-bed]

Requires ``apt-get install -y liggghts`` (ships ``liggghts`` and the
OpenMPI ``mpirun``).
"""
from __future__ import annotations

import argparse
import math
import os
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
LIGGGHTS_DIR = HERE / "liggghts"
BED_CACHE = LIGGGHTS_DIR / "bed_30k.npz"

# Toyoura-sand-like properties used for the benchmark bed.
TOYOURA = {
    "density": 2650.0,            # kg/m^3
    "youngs_modulus": 5.0e7,      # Pa
    "poisson": 0.25,
    "restitution": 0.3,
    "friction": 0.65,
    "rolling_friction": 0.15,
    # only used by rolling_friction epsd (not epsd2):
    "rolling_viscous_damping": 0.3,
}

BOX = (0.446, 0.332, 0.20)        # (Lx, Ly, Lz) in m; floor at z = 0
RADIUS = 0.004                    # m

PAIR_MODEL = "model hertz tangential history rolling_friction {rolling}"
DEFAULT_ROLLING = "epsd2"

_LOOP_RE = re.compile(
    r"Loop time of\s+([0-9.eE+-]+)\s+on\s+(\d+)\s+procs?\s+"
    r"(?:\(\d+ MPI x \d+ OpenMP\)\s+)?for\s+(\d+)\s+steps\s+with\s+(\d+)\s+atoms")
_MEM_RE = re.compile(r"Memory usage per processor\s*=\s*([0-9.eE+-]+)\s*Mbytes")
_VER_RE = re.compile(r"LIGGGHTS \(Version ([^,)]+)")


# --------------------------------------------------------------------------
# helpers
# --------------------------------------------------------------------------
def rayleigh_time(radius, density, youngs, poisson):
    """T_R = pi R sqrt(rho/G) / (0.1631 nu + 0.8766), G = E / (2 (1 + nu))."""
    g = youngs / (2.0 * (1.0 + poisson))
    return math.pi * radius * math.sqrt(density / g) / (0.1631 * poisson + 0.8766)


def default_dt(material=TOYOURA, radius=RADIUS, fraction=0.2):
    return fraction * rayleigh_time(radius, material["density"],
                                    material["youngs_modulus"], material["poisson"])


def find_liggghts():
    """Return (liggghts_exe, mpirun_exe or None); raise RuntimeError if absent."""
    exe = shutil.which("liggghts") or shutil.which("lmp_auto")
    if exe is None:
        raise RuntimeError(
            "LIGGGHTS is not installed (no 'liggghts' on PATH). "
            "Install it with: apt-get update && apt-get install -y liggghts")
    return exe, shutil.which("mpirun")


def _command(input_file, nprocs, log_file):
    exe, mpirun = find_liggghts()
    cmd = [exe, "-in", str(input_file), "-log", str(log_file), "-echo", "none"]
    stdbuf = shutil.which("stdbuf")
    if stdbuf:
        # line-buffer stdout so that ERROR lines survive MPI_Abort
        cmd = [stdbuf, "-oL", "-eL"] + cmd
    if nprocs > 1:
        if mpirun is None:
            raise RuntimeError("mpirun not found; cannot run LIGGGHTS on "
                               f"{nprocs} ranks (apt-get install -y openmpi-bin)")
        pre = [mpirun, "-np", str(nprocs)]
        if os.geteuid() == 0:
            pre.insert(1, "--allow-run-as-root")
        # allow more ranks than detected cores (shared machine)
        pre[1:1] = ["--oversubscribe"]
        cmd = pre + cmd
    return cmd


def idle_cores(sample_s=0.5):
    """Idle CPU cores over ``sample_s`` seconds from /proc/stat (nan if n/a)."""
    def snap():
        with open("/proc/stat") as f:
            v = [float(x) for x in f.readline().split()[1:]]
        return v[3] + v[4], sum(v)          # idle + iowait, total
    try:
        import time
        i0, t0 = snap()
        time.sleep(sample_s)
        i1, t1 = snap()
        return (os.cpu_count() or 1) * (i1 - i0) / max(t1 - t0, 1e-9)
    except OSError:
        return float("nan")


def wait_for_idle(nprocs, max_wait_s, min_idle=None):
    """Block until ~nprocs cores are idle or max_wait_s elapsed; returns the last
    idle-core reading."""
    import time
    if min_idle is None:
        min_idle = nprocs - 0.3
    t_end = time.time() + max_wait_s
    while True:
        idle = idle_cores(1.0)
        if idle >= min_idle or time.time() >= t_end:
            return idle


def _tail(text, n=40):
    return "\n".join(text.strip().splitlines()[-n:])


def _execute(input_file, nprocs, workdir, timeout=None):
    log = Path(workdir) / "log.liggghts"
    if log.exists():
        log.unlink()
    cmd = _command(input_file, nprocs, log)
    env = dict(os.environ)
    env.setdefault("OMPI_MCA_btl_vader_single_copy_mechanism", "none")
    env.setdefault("OMPI_ALLOW_RUN_AS_ROOT", "1")
    env.setdefault("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1")
    env.setdefault("OMP_NUM_THREADS", "1")
    # own process group, so that a timeout can stop mpirun and all its ranks
    proc = subprocess.Popen(cmd, cwd=str(workdir), stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True, env=env,
                            start_new_session=True)
    try:
        out, _ = proc.communicate(timeout=timeout)
    except subprocess.TimeoutExpired as exc:
        try:
            os.killpg(proc.pid, 9)
        except ProcessLookupError:
            pass
        out, _ = proc.communicate()
        text = log.read_text(errors="replace") if log.exists() else ""
        raise RuntimeError(f"LIGGGHTS timed out after {timeout}s: {' '.join(cmd)}\n"
                           f"log tail:\n{_tail(text)}\nscreen tail:\n{_tail(out)}") from exc
    text = log.read_text(errors="replace") if log.exists() else ""
    if proc.returncode != 0 or "ERROR" in text or "ERROR" in out:
        raise RuntimeError(
            f"LIGGGHTS failed (rc={proc.returncode}): {' '.join(cmd)}\n"
            f"log tail:\n{_tail(text)}\nscreen (stdout+stderr) tail:\n{_tail(out)}")
    return text


# --------------------------------------------------------------------------
# files
# --------------------------------------------------------------------------
def write_data_file(path, positions, radii, density, box):
    """Write a LIGGGHTS data file for atom_style granular (SI units).

    positions: (N, 3) m; radii: scalar or (N,) m; density: scalar or (N,)
    kg/m^3; box = (Lx, Ly, Lz) with x in [0, Lx], y in [0, Ly], z in [0, Lz].
    Atoms line format: ``id type diameter density x y z``.
    """
    pos = np.asarray(positions, dtype=float).reshape(-1, 3)
    n = len(pos)
    rad = np.broadcast_to(np.asarray(radii, dtype=float), (n,))
    rho = np.broadcast_to(np.asarray(density, dtype=float), (n,))
    lx, ly, lz = (float(v) for v in box)
    lines = [
        "LIGGGHTS data file written by benchmarks/liggghts_runner.py",
        "",
        f"{n} atoms",
        "1 atom types",
        "",
        f"0.0 {lx:.17g} xlo xhi",
        f"0.0 {ly:.17g} ylo yhi",
        f"0.0 {lz:.17g} zlo zhi",
        "",
        "Atoms",
        "",
    ]
    body = [f"{i + 1} 1 {2.0 * r:.17g} {d:.17g} {x:.17g} {y:.17g} {z:.17g}"
            for i, (r, d, (x, y, z)) in enumerate(zip(rad.tolist(), rho.tolist(),
                                                      pos.tolist()))]
    Path(path).write_text("\n".join(lines + body) + "\n")


def _model_string(rolling):
    """'model hertz tangential history rolling_friction <rolling>'; rolling in
    {'epsd2', 'epsd', 'cdt'} or None/'none' for no rolling resistance."""
    if rolling in (None, "none", "off", ""):
        return "model hertz tangential history"
    return PAIR_MODEL.format(rolling=rolling)


def _material_block(material, rolling, rolling_damping=None):
    m = {k: (float(v) if isinstance(v, (int, float, np.floating)) else v)
         for k, v in material.items()}
    out = [
        f"fix m1 all property/global youngsModulus peratomtype {m['youngs_modulus']:.17g}",
        f"fix m2 all property/global poissonsRatio peratomtype {m['poisson']:.17g}",
        f"fix m3 all property/global coefficientRestitution peratomtypepair 1 {m['restitution']:.17g}",
        f"fix m4 all property/global coefficientFriction peratomtypepair 1 {m['friction']:.17g}",
        f"fix m5 all property/global coefficientRollingFriction peratomtypepair 1 "
        f"{m['rolling_friction']:.17g}",
    ]
    if rolling in ("epsd", "epsd3"):
        # epsd (not epsd2) also needs the rolling viscous damping ratio eta_r
        eta = (float(rolling_damping) if rolling_damping is not None
               else m.get("rolling_viscous_damping", 0.3))
        out.append("fix m6 all property/global coefficientRollingViscousDamping "
                   f"peratomtypepair 1 {eta:.17g}")
    return out


def _data_ref(data_file, input_file):
    """How the input script names the data file: bare name when both live in
    the same folder (LIGGGHTS is run with that folder as cwd), else absolute."""
    d, i = Path(data_file).resolve(), Path(input_file).resolve()
    return d.name if d.parent == i.parent else str(d)


def _common_head(data_ref, material, dt, box, rolling, skin, radius, rolling_damping=None):
    lx, ly, lz = (float(v) for v in box)
    model = _model_string(rolling)
    lines = [
        "# generated by benchmarks/liggghts_runner.py",
        "units si",
        "atom_style granular",
        "atom_modify map array",
        "boundary f f f",
        "newton off",
        "communicate single vel yes",
        "processors * * 1",
        f"region domain block 0.0 {lx:.17g} 0.0 {ly:.17g} 0.0 {lz:.17g} units box",
        f"read_data {data_ref}",
        f"neighbor {skin:.17g} bin",
        "neigh_modify delay 0",
        *_material_block(material, rolling, rolling_damping),
        f"pair_style gran {model}",
        "pair_coeff * *",
        f"fix wz0 all wall/gran {model} primitive type 1 zplane 0.0",
        f"fix wx0 all wall/gran {model} primitive type 1 xplane 0.0",
        f"fix wx1 all wall/gran {model} primitive type 1 xplane {lx:.17g}",
        f"fix wy0 all wall/gran {model} primitive type 1 yplane 0.0",
        f"fix wy1 all wall/gran {model} primitive type 1 yplane {ly:.17g}",
        "fix gravi all gravity 9.81 vector 0.0 0.0 -1.0",
        "fix integr all nve/sphere",
        f"timestep {dt:.17g}",
        "compute rke all erotate/sphere",
        "thermo_style custom step atoms ke c_rke cpu",
        "thermo_modify lost ignore norm no",
    ]
    return lines


def write_input(path, data_file, material, dt, nsteps, box, nprocs=2,
                rolling=DEFAULT_ROLLING, skin=None, radius=RADIUS,
                thermo_every=None, rolling_damping=None):
    """Write the timing input script; returns the ``pair_style`` string.

    ``rolling_damping``: eta_r written as ``coefficientRollingViscousDamping`` for
    ``rolling='epsd'`` (default: ``material['rolling_viscous_damping']``, else 0.3).

    ``nprocs`` is only recorded in a comment (the rank count is chosen by
    mpirun); LIGGGHTS decomposes the box itself (``processors * * 1``).
    """
    if skin is None:
        skin = 0.15 * radius
    if thermo_every is None:
        thermo_every = max(int(nsteps), 1)   # sparse: first + last step only
    lines = _common_head(_data_ref(data_file, path), material, dt, box, rolling,
                         skin, radius, rolling_damping)
    lines.insert(1, f"# intended for {nprocs} MPI rank(s)")
    lines += [
        f"thermo {int(thermo_every)}",
        f"run {int(nsteps)}",
    ]
    Path(path).write_text("\n".join(lines) + "\n")
    return f"gran {_model_string(rolling)}"


# --------------------------------------------------------------------------
# log parsing / running
# --------------------------------------------------------------------------
def parse_log(text):
    """Parse the LIGGGHTS log of a run: the last 'Loop time' line and the
    'Memory usage per processor' that precedes it."""
    loops = list(_LOOP_RE.finditer(text))
    if not loops:
        raise RuntimeError("no 'Loop time of ...' line in LIGGGHTS log; tail:\n"
                           + _tail(text))
    last = loops[-1]
    mems = [m for m in _MEM_RE.finditer(text) if m.start() < last.start()]
    ver = _VER_RE.search(text)
    return {
        "wall_s": float(last.group(1)),
        "procs": int(last.group(2)),
        "n_steps": int(last.group(3)),
        "n_particles": int(last.group(4)),
        "memory_mb_per_proc": float(mems[-1].group(1)) if mems else float("nan"),
        "version": ver.group(1).strip() if ver else "unknown",
    }


def run_liggghts(positions, radii, material, dt, nsteps, box, nprocs=2,
                 workdir=None, rolling=DEFAULT_ROLLING, skin=None, timeout=None,
                 keep=False, rolling_damping=None):
    """Run LIGGGHTS on the given particles and return timing figures.

    material: dict with density, youngs_modulus, poisson, restitution,
    friction, rolling_friction (+ rolling_viscous_damping for rolling='epsd'),
    see TOYOURA.  box = (Lx, Ly, Lz): floor z = 0 and four side walls at
    x = 0, Lx, y = 0, Ly; open top (atoms above Lz would be lost).
    rolling: 'epsd2' (default), 'epsd', 'cdt' or 'none'; rolling_damping: eta_r
    for 'epsd' (default material['rolling_viscous_damping']).  skin defaults to
    0.15 * max radius.  workdir: kept if given, else a temp dir (removed).

    Returns dict with wall_s (LIGGGHTS 'Loop time', i.e. the run loop only,
    no setup / file reading), n_particles, n_steps, particle_steps_per_s,
    memory_mb_per_proc, version, pair_style, and extras nprocs,
    n_particles_start, dt, loadavg_1min (before, after), whitelist_warning
    (True when LIGGGHTS runs the contact model un-optimised).
    Raises RuntimeError (with the log tail) when LIGGGHTS is missing/fails.
    """
    find_liggghts()
    pos = np.asarray(positions, dtype=float).reshape(-1, 3)
    rad = np.broadcast_to(np.asarray(radii, dtype=float), (len(pos),))
    tmp = None
    if workdir is None:
        tmp = tempfile.mkdtemp(prefix="liggghts_run_")
        workdir = tmp
    workdir = Path(workdir)
    workdir.mkdir(parents=True, exist_ok=True)
    try:
        data = workdir / "bed.data"
        inp = workdir / "in.bench"
        write_data_file(data, pos, rad, material["density"], box)
        pair = write_input(inp, data, material, dt, nsteps, box, nprocs,
                           rolling=rolling, skin=skin,
                           radius=float(np.max(rad)) if len(rad) else RADIUS,
                           rolling_damping=rolling_damping)
        idle_before = idle_cores(0.5)
        load_before = os.getloadavg()[0]
        text = _execute(inp, nprocs, workdir, timeout=timeout)
        load_after = os.getloadavg()[0]
        res = parse_log(text)
    finally:
        if tmp is not None and not keep:
            shutil.rmtree(tmp, ignore_errors=True)
    out = {
        "wall_s": res["wall_s"],
        "n_particles": res["n_particles"],
        "n_steps": res["n_steps"],
        "particle_steps_per_s": res["n_particles"] * res["n_steps"] / res["wall_s"],
        "memory_mb_per_proc": res["memory_mb_per_proc"],
        "version": res["version"],
        "pair_style": pair,
        "nprocs": res["procs"],
        "n_particles_start": len(pos),
        "dt": dt,
        # 1-min load average before/after (other jobs share the machine)
        "loadavg_1min": (load_before, load_after),
        "idle_cores_before": idle_before,
        "whitelist_warning": "not located in any whitelist" in text,
        "rolling_damping": (None if rolling not in ("epsd", "epsd3") else
                            float(rolling_damping) if rolling_damping is not None
                            else float(material.get("rolling_viscous_damping", 0.3))),
    }
    return out


# --------------------------------------------------------------------------
# settled bed made by LIGGGHTS itself
# --------------------------------------------------------------------------
def _lattice_positions(n_target, box, radius, spacing_factor=1.25, seed=0):
    """Jittered cubic lattice filling the box from the floor up."""
    lx, ly, _ = box
    a = spacing_factor * 2.0 * radius
    nx = int((lx - 2 * radius) // a) + 1
    ny = int((ly - 2 * radius) // a) + 1
    nz = int(math.ceil(n_target / (nx * ny)))
    # centre the lattice horizontally
    x0 = radius + 0.5 * ((lx - 2 * radius) - (nx - 1) * a)
    y0 = radius + 0.5 * ((ly - 2 * radius) - (ny - 1) * a)
    ix, iy, iz = np.meshgrid(np.arange(nx), np.arange(ny), np.arange(nz),
                             indexing="ij")
    pos = np.stack([x0 + ix.ravel() * a, y0 + iy.ravel() * a,
                    radius + 0.001 + iz.ravel() * a], axis=1)
    order = np.lexsort((pos[:, 1], pos[:, 0], pos[:, 2]))
    pos = pos[order][:n_target]
    rng = np.random.default_rng(seed)
    gap = a - 2.0 * radius
    jit = 0.45 * gap / math.sqrt(3.0)          # keeps every pair apart
    pos += rng.uniform(-jit, jit, size=pos.shape)
    pos[:, 0] = np.clip(pos[:, 0], radius * 1.001, lx - radius * 1.001)
    pos[:, 1] = np.clip(pos[:, 1], radius * 1.001, ly - radius * 1.001)
    return pos


def _read_dump(path):
    lines = Path(path).read_text().splitlines()
    i = lines.index(next(l for l in lines if l.startswith("ITEM: ATOMS")))
    cols = lines[i].split()[2:]
    arr = np.loadtxt(lines[i + 1:], ndmin=2)
    col = {c: k for k, c in enumerate(cols)}
    arr = arr[np.argsort(arr[:, col["id"]])]
    pos = arr[:, [col["x"], col["y"], col["z"]]]
    rad = arr[:, col["radius"]]
    return pos, rad


def make_settled_bed(n=30000, box=BOX, radius=RADIUS, material=TOYOURA, dt=None,
                     nprocs=2, chunk=2000, max_chunks=60, ke_per_particle=1e-10,
                     workdir=None, seed=0, verbose=True):
    """Pour n spheres from a jittered lattice under gravity in LIGGGHTS and
    run in chunks of ``chunk`` steps until the translational kinetic energy
    per particle is below ``ke_per_particle`` J (1e-10 J ~ rms speed
    0.53 mm/s for R = 4 mm, rho = 2650).  Returns (positions, radii, info)."""
    if dt is None:
        dt = default_dt(material, radius)
    lx, ly, _ = box
    pos0 = _lattice_positions(n, box, radius, seed=seed)
    lz_settle = max(float(box[2]), float(pos0[:, 2].max()) + 4 * radius)
    sbox = (lx, ly, lz_settle)
    tmp = None
    if workdir is None:
        tmp = tempfile.mkdtemp(prefix="liggghts_settle_")
        workdir = tmp
    workdir = Path(workdir)
    workdir.mkdir(parents=True, exist_ok=True)
    try:
        data = workdir / "pour.data"
        write_data_file(data, pos0, radius, material["density"], sbox)
        inp = workdir / "in.settle"
        lines = _common_head(_data_ref(data, inp), material, dt, sbox, DEFAULT_ROLLING,
                             0.15 * radius, radius)
        ke_thresh = ke_per_particle * n
        lines += [
            "fix ctg all check/timestep/gran 1000 0.2 0.2",
            f"thermo {chunk}",
            # translational KE only: a sphere resting on one contact can keep
            # spinning about the contact normal (no torsional resistance with
            # epsd2 / torsionTorque off), so rotational KE need not decay.
            "variable ketot equal ke",
            f"variable ichunk loop {int(max_chunks)}",
            "label settle",
            f"run {int(chunk)}",
            f'if "${{ketot}} < {ke_thresh:.17g}" then "jump SELF settled"',
            "next ichunk",
            "jump SELF settle",
            "label settled",
            "variable stp equal step",
            'print "SETTLED ketot=${ketot} step=${stp}"',
            "dump dsettled all custom 1 settled.dump id type radius x y z",
            'dump_modify dsettled format "%d %d %.17g %.17g %.17g %.17g"',
            "run 0",
        ]
        inp.write_text("\n".join(lines) + "\n")
        text = _execute(inp, nprocs, workdir)
        pos, rad = _read_dump(workdir / "settled.dump")
        m = re.search(r"SETTLED ketot=([0-9.eE+-]+) step=(\d+)", text)
        rke = re.findall(r"^\s*\d+\s+\d+\s+\S+\s+(\S+)\s+\S+\s*$", text, re.M)
        info = {
            "ke_final": float(m.group(1)) if m else float("nan"),
            "settle_steps": int(m.group(2)) if m else -1,
            "ke_threshold": ke_thresh,
            "rke_final": float(rke[-1]) if rke else float("nan"),
            "converged": bool(m) and float(m.group(1)) < ke_thresh,
            "dt": dt,
            "n_inserted": n,
        }
        if verbose:
            print(f"[settle] {info}", flush=True)
    finally:
        if tmp is not None:
            shutil.rmtree(tmp, ignore_errors=True)
    return pos, rad, info


def liggghts_settled_bed(n=30000, box=BOX, radius=RADIUS, material=TOYOURA,
                         cache=BED_CACHE, nprocs=2, rebuild=False, **kw):
    """Return (positions (N,3), radii (N,)) of a LIGGGHTS-settled bed.

    Cached in ``cache`` (default benchmarks/liggghts/bed_30k.npz); the cache
    is reused when n / radius / box footprint match."""
    cache = Path(cache) if cache is not None else None
    if cache is not None and cache.exists() and not rebuild:
        z = np.load(cache)
        if (int(z["n_inserted"]) == n and np.isclose(float(z["radius"]), radius)
                and np.allclose(z["box"][:2], box[:2])):
            return z["positions"].copy(), z["radii"].copy()
    pos, rad, info = make_settled_bed(n=n, box=box, radius=radius,
                                      material=material, nprocs=nprocs, **kw)
    if cache is not None:
        cache.parent.mkdir(parents=True, exist_ok=True)
        np.savez_compressed(cache, positions=pos, radii=rad,
                            n_inserted=n, radius=radius, box=np.asarray(box, float),
                            ke_final=info["ke_final"],
                            settle_steps=info["settle_steps"], dt=info["dt"])
    return pos, rad


# --------------------------------------------------------------------------
# CLI
# --------------------------------------------------------------------------
def selftest(steps=3000, nprocs_list=(1, 2), repeats=2, rolling=DEFAULT_ROLLING,
             wait_idle_s=0.0):
    dt = default_dt()
    pos, rad = liggghts_settled_bed()
    print(f"bed: N={len(pos)} R={rad.mean():.4g} m  z_max={pos[:, 2].max():.4f} m "
          f"(top of bed ~ {np.percentile(pos[:, 2], 99) + rad.mean():.4f} m) dt={dt:.4g} s",
          flush=True)
    results = []
    for nprocs in nprocs_list:
        for rep in range(repeats):
            if wait_idle_s > 0:
                wait_for_idle(nprocs, wait_idle_s)
            r = run_liggghts(pos, rad, TOYOURA, dt, steps, BOX, nprocs=nprocs,
                             rolling=rolling)
            results.append(r)
            print(f"nprocs={r['nprocs']} rep={rep} N={r['n_particles']} "
                  f"steps={r['n_steps']} wall={r['wall_s']:.2f}s "
                  f"particle_steps/s={r['particle_steps_per_s']:.3e} "
                  f"mem/proc={r['memory_mb_per_proc']:.1f}MB "
                  f"idle_cores={r['idle_cores_before']:.2f} "
                  f"load1={r['loadavg_1min'][0]:.2f}->{r['loadavg_1min'][1]:.2f} "
                  f"version={r['version']} pair_style='{r['pair_style']}'",
                  flush=True)
    return results


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--selftest", action="store_true",
                    help="build/load the settled 30k bed and time LIGGGHTS on it")
    ap.add_argument("--steps", type=int, default=3000)
    ap.add_argument("--nprocs", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--repeats", type=int, default=2)
    ap.add_argument("--rolling", default=DEFAULT_ROLLING,
                    choices=["epsd2", "epsd", "cdt", "none"])
    ap.add_argument("--rebuild-bed", action="store_true")
    ap.add_argument("--wait-idle", type=float, default=0.0, metavar="S",
                    help="before each run wait up to S s for ~nprocs idle cores "
                         "(the machine is shared)")
    args = ap.parse_args(argv)
    if args.rebuild_bed:
        liggghts_settled_bed(rebuild=True)
    if args.selftest:
        selftest(args.steps, args.nprocs, args.repeats, args.rolling,
                 args.wait_idle)
    elif not args.rebuild_bed:
        ap.print_help()
    return 0


if __name__ == "__main__":
    sys.exit(main())
