"""One scene in sinkenv and in LIGGGHTS 3.8: a rigid disc punched into a bed of spheres.

    python benchmarks/punch_vs_liggghts.py [--json PATH] [--plot PATH] [--seeds 0,1,2]
        [--codes sinkenv,liggghts] [--variant matched|defaults|totalcaps|crossbed] [--side-by-side]
        [--small] [--results PATH] [--report-only]

The scene (issue 23; the recipe a LIGGGHTS user writes for the bench's sandbox):

* box 446 x 332 mm (floor and four side walls, open top); 37 000 spheres of radius 4 mm placed
  at random without overlap with their centres between z = 5 and 295 mm
  (:func:`sinkenv.dem.random_insertion`, one seed per bed), all falling at 0.3 m/s;
* 0.9 s of settling, every centre above z = 100 mm deleted, 0.45 s more;
* a rigid flat disc (D = 100 mm, 20 mm thick, axis vertical, over the box's centre), its face
  starting 0.5 mm above the highest grain top a strike can leave (z = 104.5 mm), pushed down
  at 10 mm/s for 3 s; the vertical force on it is logged every millisecond;
* material: rho 2650, E 5e7 Pa, nu 0.25, e 0.3, mu 0.65, mu_r 0.15, rolling damping 0.3
  (particles, walls and disc alike); Hertz + Mindlin with history + EPSD rolling
  (LIGGGHTS ``rolling_friction epsd``, Ai et al. 2011 Type C); dt 3e-5 s; skin 0.8 mm.

Both codes start from the same positions (the random insertion is done once, by sinkenv,
and written to LIGGGHTS' data file at full precision), so the two beds differ only by what
each code does with them. Each code runs the whole recipe itself.

Laws: sinkenv clips the normal force at zero (no pull while the dashpot would pull), and by
default recalibrates the damping for it so that a binary impact restores e; it caps the
sticking tangential force and the whole rolling torque (spring and dashpot) at their Coulomb
limits, where LIGGGHTS caps the springs only. ``--variant matched`` (the default) matches
every law an option of either code reaches: LIGGGHTS with ``limitForce on`` (the same clip),
sinkenv with LIGGGHTS' damping law (``restitution_model="edem"``) and LIGGGHTS' caps (the
springs capped, the dashpots on top while sticking: ``friction_caps="spring"``).
``--variant totalcaps`` runs sinkenv with its own caps (``friction_caps="total"``) against the
matched LIGGGHTS runs: what that one law moves. ``--variant defaults`` runs each code as it
comes (LIGGGHTS ``limitForce off``; sinkenv's calibrated damping and its own caps). Left, with
no option in either code to remove them: sinkenv projects the rolling history onto the
tangent plane every step; at walls sinkenv takes w_i for the rolling velocity, LIGGGHTS
w_i (R - dn/2) / (R - dn); sinkenv integrates by symplectic Euler, LIGGGHTS by velocity
Verlet; the disc is an analytic cylinder in sinkenv and a triangle mesh (96 sides) in
LIGGGHTS. (benchmarks/liggghts/NOTES.md has LIGGGHTS' formulas.)

Reported (JSON, printed): the depth of the disc's face below where the force first reached
5 N, at 10, 20, 30, 40, 50, 66, 100 and 132 N (the first time the running maximum of the
force, averaged over 0.5 mm of travel, reaches each), per code the mean over seeds with its 95 % CI; the packing of each bed
after the second settling (the solid fraction of the spheres whose centres lie in the core
x, y in the central 80 %, z 10 to 80 mm); each code's wall time. Every finished run is
written to ``--results`` at once (atomically), so an interrupted comparison resumes.
``--side-by-side`` runs the two codes of one seed at the same time on one core each
(sinkenv ``NUMBA_NUM_THREADS=1``, LIGGGHTS one rank); otherwise each code runs alone on
``--threads`` / ``--nprocs``. Wall times compare only within one of these modes.
``--variant crossbed`` runs sinkenv's punch (matched laws) on LIGGGHTS' own bed of each
seed (saved by the matched runs under ``cache/punch_beds``) and compares it with LIGGGHTS'
punch of that bed: the difference left is the punch's, the rest was the beds'. (Until
2026-12-21 ``matched`` left sinkenv's own caps in and ``springcaps`` named today's matched
sinkenv; the runs file was renamed to match: ``totalcaps`` is the old ``matched`` sinkenv,
``crossbed_totalcaps`` the one crossbed run made with it.)
``--small`` is a scaled scene (3 000 spheres in a 150 x 110 mm box, 40 mm disc, 1.5 s of
punch) that runs in about a minute: a check that the script works, not a comparison.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys
import tempfile
import time
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

FORCES_N = (10.0, 20.0, 30.0, 40.0, 50.0, 66.0, 100.0, 132.0)
CONTACT_N = 5.0
#: the travel over which the logged force is averaged before depths are read off (m)
SMOOTH_M = 0.5e-3
RESULTS = HERE / "results" / "punch_vs_liggghts_runs.json"
#: LIGGGHTS' beds after the second settling (git-ignored), for the ``crossbed`` variant
BEDS = HERE.parent / "cache" / "punch_beds"
VARIANTS = ("matched", "defaults", "totalcaps", "crossbed")
#: variants that run sinkenv only and compare it with the matched LIGGGHTS runs
SINKENV_ONLY = ("totalcaps", "crossbed")


def side_variant(variant: str, code: str) -> str:
    """The variant whose runs are ``code``'s side of ``variant``: a variant that runs sinkenv
    only is compared with the matched LIGGGHTS runs."""
    return "matched" if code == "liggghts" and variant in SINKENV_ONLY else variant


@dataclass(frozen=True)
class Scene:
    """The punch scene; SI units."""

    n: int = 37_000
    radius: float = 0.004
    box: tuple[float, float] = (0.446, 0.332)
    fill_z: tuple[float, float] = (0.005, 0.295)
    fall_speed: float = 0.3
    settle_1: float = 0.9
    strike_z: float = 0.100
    settle_2: float = 0.45
    disc_diameter: float = 0.100
    disc_thickness: float = 0.020
    disc_gap: float = 0.0005
    punch_speed: float = 0.010
    punch_time: float = 3.0
    record_dt: float = 1e-3
    dt: float = 3e-5
    skin: float = 0.0008
    density: float = 2650.0
    young: float = 5e7
    poisson: float = 0.25
    restitution: float = 0.3
    friction: float = 0.65
    rolling_friction: float = 0.15
    rolling_damping: float = 0.3
    core_z: tuple[float, float] = (0.010, 0.080)

    @property
    def disc_start(self) -> float:
        """z of the disc's face at the start: above any grain top the strike can leave."""
        return self.strike_z + self.radius + self.disc_gap

    def steps(self, t: float) -> int:
        return int(round(t / self.dt))


SMALL = Scene(n=3_000, box=(0.150, 0.110), fill_z=(0.005, 0.250), strike_z=0.050,
              settle_1=0.5, settle_2=0.2, disc_diameter=0.040, punch_time=1.5,
              core_z=(0.010, 0.040))


# ---------------------------------------------------------------------------------------------
# the two codes
# ---------------------------------------------------------------------------------------------
def initial_fill(scene: Scene, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """Random, overlap-free centres in the fill region (the same for both codes)."""
    from sinkenv.dem import random_insertion

    r = scene.radius
    region = ((r, scene.box[0] - r), (r, scene.box[1] - r), scene.fill_z)
    return random_insertion(region, n=scene.n, radius=r, seed=seed)


def core_packing(pos: np.ndarray, radius: np.ndarray, scene: Scene) -> float:
    """Solid fraction of the spheres whose centres lie in the core region (same for both)."""
    lx, ly = scene.box
    lo = np.array([0.1 * lx, 0.1 * ly, scene.core_z[0]])
    hi = np.array([0.9 * lx, 0.9 * ly, scene.core_z[1]])
    inside = np.all((pos >= lo) & (pos < hi), axis=1)
    return float((4.0 / 3.0 * np.pi * radius[inside] ** 3).sum() / np.prod(hi - lo))


def _sinkenv_engine(scene: Scene, pos, rad, variant: str, vel=None):
    """sinkenv's engine for the variant's laws: LIGGGHTS' damping law and friction caps where
    they are matched, sinkenv's own caps in ``totalcaps`` and ``defaults``, sinkenv's own
    damping in ``defaults``."""
    from sinkenv.dem import DEMEngine, Material

    mat = Material(density=scene.density, young=scene.young, poisson=scene.poisson,
                   restitution=scene.restitution, friction=scene.friction,
                   rolling_friction=scene.rolling_friction, name="punch")
    return DEMEngine(pos, rad, mat, box=scene.box, vel=vel, dt=scene.dt, skin=scene.skin,
                     rolling_damping=scene.rolling_damping,
                     restitution_model="calibrated" if variant == "defaults" else "edem",
                     friction_caps="spring" if variant in ("matched", "crossbed") else "total")


def _sinkenv_punch(scene: Scene, eng, seed: int) -> tuple[list, list, float]:
    """The disc driven down through the particle-geom contacts; (face z, force, wall s)."""
    from tqdm import tqdm

    from sinkenv.coupling.geometry import CYLINDER
    from sinkenv.coupling.kinematic_tool import KinematicTool

    disc = KinematicTool(eng, [CYLINDER], [[0.5 * scene.disc_diameter,
                                            0.5 * scene.disc_thickness, 0.0]],
                         start=[0.5 * scene.box[0], 0.5 * scene.box[1],
                                scene.disc_start + 0.5 * scene.disc_thickness],
                         velocity=[0.0, 0.0, -scene.punch_speed])
    t1 = time.perf_counter()
    with tqdm(total=scene.steps(scene.punch_time), desc=f"sinkenv {seed}: punch", unit="step",
              leave=False, mininterval=5.0) as bar:
        _, origin, wrench = disc.run(scene.steps(scene.punch_time) * scene.dt, scene.record_dt,
                                     progress=lambda done, total: bar.update(1))
    face = (origin[:, 2] - 0.5 * scene.disc_thickness).tolist()
    return face, wrench[:, 2].tolist(), time.perf_counter() - t1


def _threads() -> int:
    return int(os.environ.get("NUMBA_NUM_THREADS", os.cpu_count() or 1))


def run_sinkenv(scene: Scene, seed: int, variant: str) -> dict:
    """The recipe in sinkenv: engine, kinematic cylinder through the particle-geom contacts."""
    from tqdm import tqdm

    pos, rad = initial_fill(scene, seed)
    vel = np.tile([0.0, 0.0, -scene.fall_speed], (len(rad), 1))
    t0 = time.perf_counter()
    eng = _sinkenv_engine(scene, pos, rad, variant, vel)
    chunk = scene.steps(0.05)
    for _ in tqdm(range(scene.steps(scene.settle_1) // chunk), desc=f"sinkenv {seed}: settle",
                  unit="50 ms", leave=False):
        eng.step(chunk)
    eng.step(scene.steps(scene.settle_1) % chunk)
    eng.remove(eng.pos[:, 2] > scene.strike_z)
    eng.step(scene.steps(scene.settle_2))
    packing = core_packing(eng.pos, eng.radius, scene)
    n_bed = eng.n
    t_bed = time.perf_counter() - t0
    face, force, t_punch = _sinkenv_punch(scene, eng, seed)
    return {"face_z_m": face, "force_N": force, "packing": packing, "n_particles": n_bed,
            "wall_s": t_bed + t_punch, "bed_wall_s": t_bed, "punch_wall_s": t_punch,
            "threads": _threads()}


def run_sinkenv_on_liggghts_bed(scene: Scene, seed: int, small: bool) -> dict:
    """The ``crossbed`` variant: sinkenv's punch (matched laws) from LIGGGHTS' own bed of
    the same seed (its positions after the second settling, at rest, no contact history):
    what is left of the difference once both punch the same grains is the punch's own
    (laws, integration, analytic against mesh disc), the rest was the beds'."""
    bed = np.load(_liggghts_bed_path(seed, small))
    eng = _sinkenv_engine(scene, bed["pos"], bed["radius"], "crossbed")
    packing = core_packing(eng.pos, eng.radius, scene)
    face, force, t_punch = _sinkenv_punch(scene, eng, seed)
    return {"face_z_m": face, "force_N": force, "packing": packing, "n_particles": eng.n, "wall_s": t_punch, "bed_wall_s": 0.0, "punch_wall_s": t_punch,
            "threads": _threads(), "bed": "liggghts"}


def _liggghts_bed_path(seed: int, small: bool) -> Path:
    return BEDS / f"liggghts_matched_{'small_' if small else ''}{seed}.npz"


def _disc_stl(path: Path, scene: Scene, sides: int = 96) -> None:
    """A closed cylinder (ASCII STL), face at z = disc_start, centred over the box."""
    cx, cy = 0.5 * scene.box[0], 0.5 * scene.box[1]
    r, z0 = 0.5 * scene.disc_diameter, scene.disc_start
    z1 = z0 + scene.disc_thickness
    ang = 2 * math.pi * np.arange(sides + 1) / sides
    ring = [(cx + r * math.cos(a), cy + r * math.sin(a)) for a in ang]
    tris = []
    for (xa, ya), (xb, yb) in zip(ring[:-1], ring[1:]):
        tris += [((cx, cy, z0), (xb, yb, z0), (xa, ya, z0)),      # face, normal -z
                 ((cx, cy, z1), (xa, ya, z1), (xb, yb, z1)),      # top, normal +z
                 ((xa, ya, z0), (xb, yb, z0), (xb, yb, z1)),      # side
                 ((xa, ya, z0), (xb, yb, z1), (xa, ya, z1))]
    out = ["solid disc"]
    for a, b, c in tris:
        n = np.cross(np.subtract(b, a), np.subtract(c, a))
        n = n / np.linalg.norm(n)
        out += [f"facet normal {n[0]:.9g} {n[1]:.9g} {n[2]:.9g}", "outer loop",
                *[f"vertex {p[0]:.12g} {p[1]:.12g} {p[2]:.12g}" for p in (a, b, c)],
                "endloop", "endfacet"]
    path.write_text("\n".join(out + ["endsolid disc"]) + "\n")


def liggghts_input(scene: Scene, variant: str) -> str:
    """The LIGGGHTS input of the recipe (reads ``fill.data`` and ``disc.stl`` in its folder)."""
    lx, ly = scene.box
    model = "model hertz tangential history rolling_friction epsd"
    # the normal model's keyword follows every model (pair) or the wall's geometry (walls)
    clip = " limitForce on" if variant == "matched" else ""
    every = max(1, int(round(scene.record_dt / scene.dt)))
    walls = [f"fix w{n} all wall/gran {model} primitive type 1 {p}{clip}"
             for n, p in (("z0", "zplane 0.0"), ("x0", "xplane 0.0"), ("x1", f"xplane {lx!r}"),
                          ("y0", "yplane 0.0"), ("y1", f"yplane {ly!r}"))]
    return "\n".join([
        "# generated by benchmarks/punch_vs_liggghts.py",
        "units si", "atom_style granular", "atom_modify map array", "boundary f f f",
        "newton off", "communicate single vel yes", "processors * * 1",
        "read_data fill.data",
        f"neighbor {scene.skin!r} bin", "neigh_modify delay 0",
        f"fix m1 all property/global youngsModulus peratomtype {scene.young!r}",
        f"fix m2 all property/global poissonsRatio peratomtype {scene.poisson!r}",
        f"fix m3 all property/global coefficientRestitution peratomtypepair 1 {scene.restitution!r}",
        f"fix m4 all property/global coefficientFriction peratomtypepair 1 {scene.friction!r}",
        "fix m5 all property/global coefficientRollingFriction peratomtypepair 1 "
        f"{scene.rolling_friction!r}",
        "fix m6 all property/global coefficientRollingViscousDamping peratomtypepair 1 "
        f"{scene.rolling_damping!r}",
        f"pair_style gran {model}{clip}", "pair_coeff * *",
        *walls,
        "fix gravi all gravity 9.81 vector 0.0 0.0 -1.0",
        "fix integr all nve/sphere",
        f"timestep {scene.dt!r}",
        f"velocity all set 0.0 0.0 {-scene.fall_speed!r} units box",
        "thermo_style custom step atoms ke cpu", "thermo_modify lost ignore norm no",
        "thermo 10000",
        f"run {scene.steps(scene.settle_1)}",
        f"region above block INF INF INF INF {scene.strike_z!r} INF units box",
        "delete_atoms region above",
        f"run {scene.steps(scene.settle_2)}",
        "write_dump all custom bed.dump id type radius x y z modify format "
        '"%d %d %.17g %.17g %.17g %.17g"',
        "fix disc all mesh/surface/stress file disc.stl type 1",
        f"fix wdisc all wall/gran {model} mesh n_meshes 1 meshes disc{clip}",
        f"fix push all move/mesh mesh disc linear 0.0 0.0 {-scene.punch_speed!r}",
        "variable t equal step*dt",
        "variable fz equal f_disc[3]",
        f'fix log all print {every} "${{t}} ${{fz}}" file force.txt screen no title none',
        f"run {scene.steps(scene.punch_time)}",
    ]) + "\n"


def run_liggghts(scene: Scene, seed: int, variant: str, nprocs: int) -> dict:
    """The recipe in LIGGGHTS, from the same initial positions."""
    import liggghts_runner as L

    pos, rad = initial_fill(scene, seed)
    with tempfile.TemporaryDirectory(prefix="punch_liggghts_") as tmp:
        work = Path(tmp)
        L.write_data_file(work / "fill.data", pos, rad, scene.density,
                          (*scene.box, scene.fill_z[1] + 2 * scene.radius))
        _disc_stl(work / "disc.stl", scene)
        (work / "in.punch").write_text(liggghts_input(scene, variant))
        t0 = time.perf_counter()
        log = L._execute(work / "in.punch", nprocs, work)
        wall = time.perf_counter() - t0
        bed_pos, bed_rad = L._read_dump(work / "bed.dump")
        rec = np.loadtxt(work / "force.txt", ndmin=2)
    if variant == "matched":  # kept for the crossbed variant (written whole, then renamed)
        BEDS.mkdir(parents=True, exist_ok=True)
        path = _liggghts_bed_path(seed, scene.n == SMALL.n)
        tmp = path.with_suffix(".tmp.npz")
        np.savez(tmp, pos=bed_pos, radius=bed_rad)
        os.replace(tmp, path)
    t = rec[:, 0] - (scene.steps(scene.settle_1) + scene.steps(scene.settle_2)) * scene.dt
    face = scene.disc_start - scene.punch_speed * t
    return {"face_z_m": face.tolist(), "force_N": rec[:, 1].tolist(),
            "packing": core_packing(bed_pos, bed_rad, scene), "n_particles": len(bed_rad),
            "wall_s": wall, "nprocs": nprocs, "version": L.parse_log(log).get("version")}


# ---------------------------------------------------------------------------------------------
# the comparison
# ---------------------------------------------------------------------------------------------
def smoothed(face_z, force, window_m: float = SMOOTH_M) -> np.ndarray:
    """The force averaged over ``window_m`` of the disc's travel (a centred moving mean): a
    grain-scale force chain that builds and breaks within a fraction of a grain diameter
    should not set the depth at a force level, in either code."""
    z = np.asarray(face_z, dtype=float)
    f = np.asarray(force, dtype=float)
    step = abs(float(np.median(np.diff(z)))) if z.size > 1 else 0.0
    k = int(round(window_m / step)) if step > 0 else 1
    if k <= 1 or f.size < k:
        return f
    kernel = np.ones(k) / k
    return np.convolve(np.pad(f, (k // 2, k - 1 - k // 2), mode="edge"), kernel, mode="valid")


def _contact(face_z, force, contact=CONTACT_N) -> tuple[np.ndarray, np.ndarray, int | None]:
    """(face z, running maximum of the smoothed force, the record where it first reaches
    ``contact`` N or None): the depths' zero, the one definition every reading uses."""
    z = np.asarray(face_z, dtype=float)
    f = np.maximum.accumulate(smoothed(z, force))
    hit = np.flatnonzero(f >= contact)
    return z, f, (int(hit[0]) if hit.size else None)


def depths_at(face_z, force, forces=FORCES_N, contact=CONTACT_N) -> list[float | None]:
    """Depth of the face below where the (smoothed) force first reached ``contact`` N, at each
    force level: the first time the running maximum of the smoothed force reaches it
    (interpolated between records; None if never)."""
    z, f, i0 = _contact(face_z, force, contact)
    if i0 is None:
        return [None] * len(forces)
    z0 = z[i0]
    out = []
    for target in forces:
        k = np.flatnonzero(f >= target)
        if k.size == 0:
            out.append(None)
            continue
        j = k[0]
        if j == 0 or f[j] == f[j - 1]:
            out.append(float(z0 - z[j]))
        else:  # interpolate between the records either side of the crossing
            a = (target - f[j - 1]) / (f[j] - f[j - 1])
            out.append(float(z0 - (z[j - 1] + a * (z[j] - z[j - 1]))))
    return out


def contact_height(face_z, force, strike_z: float, contact=CONTACT_N) -> float | None:
    """Height (m) of the disc's face above the strike level where the smoothed force first
    reached ``contact`` N: where the bed's surface stands for the disc (the depths' zero)."""
    z, _, i0 = _contact(face_z, force, contact)
    return None if i0 is None else float(z[i0] - strike_z)


def depth_rows(runs: list[dict]) -> np.ndarray:
    """The depths (mm) at :data:`FORCES_N` of each run, a row a run (NaN where not reached)."""
    return np.array([[np.nan if v is None else 1e3 * v
                      for v in depths_at(r["face_z_m"], r["force_N"])] for r in runs])


def difference_ci(a, b, level: float = 0.95) -> tuple[float, float, int | None]:
    """(mean(a) - mean(b), its ``level`` half-width by Welch's t, and the number of seeds per
    code with which that half-width would fall to 10 % of mean(b) at the same scatter, None
    where it already does). Welch, because the two codes' scatter differ."""
    from scipy import stats as st

    a, b = np.asarray(a, float), np.asarray(b, float)
    a, b = a[np.isfinite(a)], b[np.isfinite(b)]
    if a.size < 2 or b.size < 2:
        return float(a.mean() - b.mean()) if a.size and b.size else math.nan, math.nan, None
    va, vb = a.var(ddof=1) / a.size, b.var(ddof=1) / b.size
    se = math.sqrt(va + vb)
    dof = (va + vb) ** 2 / (va ** 2 / (a.size - 1) + vb ** 2 / (b.size - 1)) if se > 0 else 1.0
    half = float(st.t.ppf(0.5 + level / 2, dof) * se)
    target = 0.10 * abs(float(b.mean()))
    need = None
    if half > target:
        pooled = (a.var(ddof=1) + b.var(ddof=1))  # the variance of a difference of one seed each
        need = next((n for n in range(2, 10_000)
                     if st.t.ppf(0.5 + level / 2, 2 * n - 2) * math.sqrt(pooled / n) <= target),
                    None)
    return float(a.mean() - b.mean()), half, need


def summarize(runs: dict[str, dict], seeds, strike_z: float) -> dict:
    """Per code: mean depth and 95 % CI over seeds at each force, and each seed's depths;
    packing; the 5 N contact's height above the strike level; wall time."""
    from sinkenv.stats import mean_ci

    out = {}
    for code in ("sinkenv", "liggghts"):
        have = [s for s in seeds if f"{code}/{s}" in runs]
        got = [runs[f"{code}/{s}"] for s in have]
        if not got:
            continue
        d = depth_rows(got)
        means, cis = [], []
        for col in d.T:
            ok = col[np.isfinite(col)]
            m, c = mean_ci(ok) if ok.size else (float("nan"), float("nan"))
            means.append(m)
            cis.append(c if ok.size > 1 else None)
        pk = mean_ci([r["packing"] for r in got])
        h = [contact_height(r["face_z_m"], r["force_N"], strike_z) for r in got]
        h = [1e3 * v for v in h if v is not None]
        hm, hc = mean_ci(h) if h else (math.nan, math.nan)
        out[code] = {"depth_mm": means, "depth_ci_mm": cis, "depths_mm": d.tolist(),
                     "contact_height_mm": hm, "contact_height_ci_mm": hc if len(h) > 1 else None,
                     "packing": pk[0], "packing_ci": pk[1] if len(got) > 1 else None,
                     "packings": [r["packing"] for r in got],
                     "n_particles": [r["n_particles"] for r in got],
                     "wall_s": float(np.mean([r["wall_s"] for r in got])),
                     # each run's seconds with how it ran: only runs of one mode compare
                     "wall_runs": [{"seed": sd, "wall_s": r["wall_s"], "mode": r.get("mode", "?")}
                                   for sd, r in zip(have, got)],
                     "seeds": have}
    return out


def report(summary: dict, variant: str, mode: str) -> dict:
    s, g = summary.get("sinkenv", {}), summary.get("liggghts", {})
    out = {"variant": variant, "mode": mode, "forces_N": list(FORCES_N),
           "sinkenv_depth_mm": s.get("depth_mm"), "sinkenv_depth_ci_mm": s.get("depth_ci_mm"),
           "liggghts_depth_mm": g.get("depth_mm"), "liggghts_depth_ci_mm": g.get("depth_ci_mm"),
           "sinkenv_packing": s.get("packing"), "sinkenv_packing_ci": s.get("packing_ci"),
           "liggghts_packing": g.get("packing"), "liggghts_packing_ci": g.get("packing_ci"),
           "sinkenv_wall_s": s.get("wall_s"), "liggghts_wall_s": g.get("wall_s"),
           "sinkenv_wall_runs": s.get("wall_runs"), "liggghts_wall_runs": g.get("wall_runs"),
           "sinkenv_n_particles": s.get("n_particles"),
           "liggghts_n_particles": g.get("n_particles"),
           "seeds": sorted(set(s.get("seeds", [])) | set(g.get("seeds", [])))}
    if s and g:
        out["depth_difference_pct"] = [
            None if not (math.isfinite(a) and math.isfinite(b)) or b == 0 else 100 * (a - b) / b
            for a, b in zip(s["depth_mm"], g["depth_mm"])]
        out["packing_difference_pct"] = 100 * (s["packing"] - g["packing"]) / g["packing"]
        diffs = [difference_ci(a, b) for a, b in zip(np.array(s["depths_mm"]).T,
                                                     np.array(g["depths_mm"]).T)]
        out["depth_difference_mm"] = [d for d, _, _ in diffs]
        out["depth_difference_ci_mm"] = [c for _, c, _ in diffs]
        # seeds a code that would make the difference's CI at most 10 % of LIGGGHTS' depth
        out["seeds_to_resolve_10pct"] = [n for _, _, n in diffs]
        for code, part in (("sinkenv", s), ("liggghts", g)):
            out[f"{code}_contact_height_mm"] = part["contact_height_mm"]
            out[f"{code}_contact_height_ci_mm"] = part["contact_height_ci_mm"]
    return out


def versus(done: dict, variant: str, other: str, seeds) -> dict:
    """Each code's runs of ``variant`` against the same code's runs of ``other`` on the seeds
    both have: what the variant's change of that code's laws moves (each side by
    :func:`side_variant`)."""
    out = {}
    for code in ("sinkenv", "liggghts"):
        a, b = side_variant(variant, code), side_variant(other, code)
        both = [s for s in seeds if f"{a}/{code}/{s}" in done and f"{b}/{code}/{s}" in done]
        if a == b or not both:
            continue
        da = depth_rows([done[f"{a}/{code}/{s}"] for s in both])
        db = depth_rows([done[f"{b}/{code}/{s}"] for s in both])
        pa = np.mean([done[f"{a}/{code}/{s}"]["packing"] for s in both])
        pb = np.mean([done[f"{b}/{code}/{s}"]["packing"] for s in both])
        diffs = [difference_ci(x, y) for x, y in zip(da.T, db.T)]
        out[code] = {"variant": a, "against": b, "seeds": both,
                     "depth_mm": np.nanmean(da, axis=0).tolist(),
                     "against_depth_mm": np.nanmean(db, axis=0).tolist(),
                     "difference_mm": [d for d, _, _ in diffs],
                     "difference_ci_mm": [c for _, c, _ in diffs],
                     "packing_difference_pct": 100 * (pa - pb) / pb}
    return out


def print_versus(vs: dict) -> None:
    for code, r in vs.items():
        print(f"{code}: {r['variant']} against {r['against']}, seeds {r['seeds']}, packing "
              f"{r['packing_difference_pct']:+.2f} %")
        for k, f in enumerate(FORCES_N):
            d, c, b = r["difference_mm"][k], r["difference_ci_mm"][k], r["against_depth_mm"][k]
            ci = f" +- {c:.2f}" if math.isfinite(c) else ""
            print(f"{f:8.0f} N | {r['depth_mm'][k]:6.2f} against {b:6.2f} mm | "
                  f"{100 * d / b:+6.1f} % | {d:+.2f}{ci} mm")


def print_table(rep: dict) -> None:
    def fmt(m, c):
        if m is None or not math.isfinite(m):
            return "-"
        return f"{m:6.2f}" + (f" +- {c:4.2f}" if c is not None else "")
    print(f"disc punch, variant {rep['variant']} ({rep['mode']}), seeds {rep['seeds']}")
    print(f"{'force N':>8} | {'sinkenv depth mm':>18} | {'LIGGGHTS depth mm':>18} | diff % | "
          f"diff mm +- 95 % CI | seeds for +-10 %")
    for k, f in enumerate(rep["forces_N"]):
        s = (rep["sinkenv_depth_mm"] or [None] * 8)[k]
        sc = (rep["sinkenv_depth_ci_mm"] or [None] * 8)[k]
        g = (rep["liggghts_depth_mm"] or [None] * 8)[k]
        gc = (rep["liggghts_depth_ci_mm"] or [None] * 8)[k]
        d = (rep.get("depth_difference_pct") or [None] * 8)[k]
        dm = (rep.get("depth_difference_mm") or [None] * 8)[k]
        dc = (rep.get("depth_difference_ci_mm") or [None] * 8)[k]
        need = (rep.get("seeds_to_resolve_10pct") or [None] * 8)[k]
        has_ci = dm is not None and dc is not None and math.isfinite(dc)  # 2 seeds a code
        diff_mm = f"{dm:+.2f} +- {dc:.2f}" if has_ci else "-"
        print(f"{f:8.0f} | {fmt(s, sc):>18} | {fmt(g, gc):>18} | "
              + ("-" if d is None else f"{d:+6.1f}") + f" | {diff_mm:>18} | "
              + (("resolved" if need is None else str(need)) if has_ci else "-"))
    for code in ("sinkenv", "liggghts"):
        if rep[f"{code}_packing"] is not None:
            ci = rep[f"{code}_packing_ci"]
            print(f"{code}: packing {rep[f'{code}_packing']:.4f}"
                  + (f" +- {ci:.4f}" if ci is not None else "")
                  + f", {rep[f'{code}_n_particles']} grains, wall {rep[f'{code}_wall_s']:.0f} s a run")
    if "packing_difference_pct" in rep:
        print(f"packing difference {rep['packing_difference_pct']:+.2f} %")
        print("the 5 N contact (the depths' zero), face above the strike level: "
              + ", ".join(f"{c} {fmt(rep[f'{c}_contact_height_mm'], rep[f'{c}_contact_height_ci_mm'])} mm"
                          for c in ("sinkenv", "liggghts")))


def plot(runs: dict, seeds, rep: dict, path: str, scene: Scene) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4.5))
    colours = {"sinkenv": "tab:orange", "liggghts": "tab:blue"}
    for code, colour in colours.items():
        for k, s in enumerate(seeds):
            r = runs.get(f"{code}/{s}")
            if r is None:
                continue
            z, _, i0 = _contact(r["face_z_m"], r["force_N"])
            if i0 is None:
                continue
            f = smoothed(z, r["force_N"])  # the force as logged, smoothed (not its running max)
            depth = 1e3 * (z[i0] - z)
            keep = depth >= 0
            ax.plot(depth[keep], f[keep], color=colour, lw=0.8, alpha=0.6,
                    label=f"{'sinkenv' if code == 'sinkenv' else 'LIGGGHTS 3.8'}" if k == 0 else None)
        m = rep.get(f"{code}_depth_mm")
        c = rep.get(f"{code}_depth_ci_mm")
        if m:
            ax.errorbar(m, rep["forces_N"], xerr=[0 if v is None else v for v in c], fmt="o",
                        color=colour, ms=4, capsize=3)
    ax.set_xlabel("depth below the 5 N contact, mm")
    ax.set_ylabel("force on the disc, N")
    ax.set_ylim(0, 1.15 * max(FORCES_N))
    ax.set_title(f"disc punch (D {1e3 * scene.disc_diameter:.0f} mm, "
                 f"{1e3 * scene.punch_speed:.0f} mm/s), {rep['variant']} laws, seeds "
                 f"{', '.join(str(s) for s in rep['seeds'])}\nlines: every run (force averaged "
                 f"over {1e3 * SMOOTH_M:g} mm of travel); dots: mean depth +- 95 % CI",
                 fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    print(f"wrote {path}")


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--seeds", default="0,1,2")
    p.add_argument("--codes", default="sinkenv,liggghts")
    p.add_argument("--variant", choices=VARIANTS, default="matched")
    p.add_argument("--side-by-side", action="store_true",
                   help="run the two codes of a seed at once, one core each")
    p.add_argument("--threads", type=int, default=2, help="sinkenv's numba threads (alone)")
    p.add_argument("--nprocs", type=int, default=2, help="LIGGGHTS' MPI ranks (alone)")
    p.add_argument("--small", action="store_true", help="the scaled check scene (a minute)")
    p.add_argument("--results", default=None, help=f"runs file (default {RESULTS})")
    p.add_argument("--report-only", action="store_true")
    p.add_argument("--json", default=None)
    p.add_argument("--plot", default=None)
    p.add_argument("--against", choices=VARIANTS, default=None,
                   help="also compare each code's runs with its runs of this variant")
    p.add_argument("--worker", default=None, help=argparse.SUPPRESS)
    p.add_argument("--worker-out", default=None, help=argparse.SUPPRESS)
    args = p.parse_args(argv)
    scene = SMALL if args.small else Scene()
    seeds = [int(s) for s in args.seeds.split(",")]
    codes = args.codes.split(",")
    mode = "side by side, one core each" if args.side_by_side else \
        f"alone, sinkenv {args.threads} threads / LIGGGHTS {args.nprocs} ranks"
    results = Path(args.results) if args.results else (
        RESULTS.with_name("punch_vs_liggghts_small_runs.json") if args.small else RESULTS)

    if args.worker:  # one run in a child process: code/seed, result as JSON on stdout's last line
        code, seed = args.worker.split("/")
        if args.variant == "crossbed":
            run = run_sinkenv_on_liggghts_bed(scene, int(seed), args.small)
        elif code == "sinkenv":
            run = run_sinkenv(scene, int(seed), args.variant)
        else:
            run = run_liggghts(scene, int(seed), args.variant, args.nprocs)
        # to a file, not stdout: a run's curves are some 100 kB, more than a pipe holds, and a
        # parent that waits on its child before reading would block it on its last print
        from sinkenv.io import write_json_atomic
        write_json_atomic(args.worker_out, run)
        return 0

    from sinkenv.io import update_json_locked

    key = lambda code, s: f"{args.variant}/{code}/{s}"  # noqa: E731
    done = json.loads(results.read_text()).get("runs", {}) if results.is_file() else {}
    if args.variant in SINKENV_ONLY:  # compared with the matched LIGGGHTS runs
        codes = ["sinkenv"]
    if args.variant == "crossbed":  # sinkenv on LIGGGHTS' beds
        missing = [s for s in seeds if not _liggghts_bed_path(s, args.small).is_file()]
        if missing and not args.report_only:
            raise SystemExit(f"crossbed: no LIGGGHTS bed for seeds {missing} "
                             f"({BEDS}): run --variant matched for them first")
    if not args.report_only:
        for s in seeds:
            todo = [c for c in codes if key(c, s) not in done]
            procs = {}
            for c in todo:
                env = dict(os.environ)
                if args.side_by_side:
                    env["NUMBA_NUM_THREADS"] = "1"
                    n = 1
                else:
                    env["NUMBA_NUM_THREADS"] = str(args.threads)
                    n = args.nprocs
                out_file = results.with_name(f".{results.stem}_{args.variant}_{c}_{s}.json")
                cmd = [sys.executable, __file__, "--worker", f"{c}/{s}", "--variant", args.variant,
                       "--nprocs", str(n), "--worker-out", str(out_file)] + (
                           ["--small"] if args.small else [])
                print(f"{c} seed {s}: running ({mode})", flush=True)
                procs[c] = (subprocess.Popen(cmd, env=env), out_file)
                if not args.side_by_side:
                    procs[c][0].wait()
            for c, (proc, out_file) in procs.items():
                if proc.wait() != 0:
                    raise SystemExit(f"{c} seed {s} failed (exit {proc.returncode})")
                run = json.loads(out_file.read_text())
                out_file.unlink()
                run["mode"] = mode
                done[key(c, s)] = run
                update_json_locked(results, lambda d, k=key(c, s), r=run:
                                   d.setdefault("runs", {}).__setitem__(k, r))
                print(f"{c} seed {s}: done in {run['wall_s']:.0f} s, packing {run['packing']:.4f}",
                      flush=True)
    runs = {f"{c}/{s}": done[f"{side_variant(args.variant, c)}/{c}/{s}"]
            for c in ("sinkenv", "liggghts") for s in seeds
            if f"{side_variant(args.variant, c)}/{c}/{s}" in done}
    modes = sorted({r.get("mode", "?") for k, r in runs.items()
                    if int(k.rsplit("/", 1)[1]) in seeds})
    rep = report(summarize(runs, seeds, scene.strike_z), args.variant, "; ".join(modes) or mode)
    rep["scene"] = asdict(scene)
    print_table(rep)
    if args.against:
        rep["versus"] = versus(done, args.variant, args.against, seeds)
        print_versus(rep["versus"])
    if args.json:
        from sinkenv.io import write_json_atomic
        write_json_atomic(args.json, rep)
        print(f"wrote {args.json}")
    if args.plot:
        plot(runs, seeds, rep, args.plot, scene)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
