"""Angle of repose by the lifting-cylinder test (heap test).

A vertical tube of inner radius ``Rc`` standing on the floor is filled with particles, the
fill settles, the tube is lifted at constant speed, the released material spreads into a
conical heap on the (same-material) floor, and the heap settles. The angle of repose is the
slope of the heap's flank: the surface height (highest sphere top) in radial bins, fitted by
a straight line between 20 % and 80 % of the heap height. This is the standard calibration
test of EDEM-type DEM studies (e.g. the "lifting cylinder" of the study's soil models).

The tube is a ring of ``n_segments`` thin frictional boxes (exact box distances through
:class:`sinkenv.coupling.geom_contacts.GeomContacts`, the same code path as the gripper),
a 24-gon whose flat inner faces lie at ``Rc``.
"""

from __future__ import annotations

import math
import time
from dataclasses import asdict, dataclass, field, replace

import numpy as np
from tqdm import tqdm

from sinkenv.coupling.geom_contacts import GeomContacts
from sinkenv.coupling.geometry import BOX
from sinkenv.dem.bed import settle
from sinkenv.dem.engine import DEMEngine
from sinkenv.dem.materials import Material, load_material
from sinkenv.fitting import regula_falsi
from sinkenv.validation import check_int, check_range


@dataclass(frozen=True)
class ReposeResult:
    """Measured angle of repose and how it was obtained (SI units, angle in degrees)."""

    soil: str
    angle_deg: float
    angle_std_deg: float
    particle_radius: float
    n_particles: int
    rolling_friction: float
    young: float
    heap_height: float
    wall_s: float
    sim_time_s: float
    profile: dict = field(default=None, repr=False, compare=False)

    def as_dict(self) -> dict:
        d = asdict(self)
        d.pop("profile")
        d["particle_radius_mm"] = 1e3 * d.pop("particle_radius")
        d["heap_height_mm"] = 1e3 * d.pop("heap_height")
        return d


def _tube(rc: float, height: float, n: int, thick: float, cx: float, cy: float):
    """Centres, rotation matrices and half-sizes of the boxes of an n-gon tube."""
    half_w = rc * math.tan(math.pi / n) + thick
    pos, mat = [], []
    for k in range(n):
        a = 2 * math.pi * k / n
        u = np.array([math.cos(a), math.sin(a), 0.0])   # local x: radial
        v = np.array([-math.sin(a), math.cos(a), 0.0])  # local y: tangential
        w = np.array([0.0, 0.0, 1.0])
        pos.append([cx + (rc + thick) * u[0], cy + (rc + thick) * u[1], height / 2])
        mat.append(np.stack([u, v, w], axis=1).ravel())  # columns = local axes
    size = np.tile([thick, half_w, height / 2], (n, 1))
    return np.array(pos), np.array(mat), size


def _fill(rc: float, height: float, radius: float, poly: float, rng) -> tuple[np.ndarray, np.ndarray]:
    """Jittered lattice of spheres inside the tube, up to ``height``."""
    rmax = radius * (1 + poly)
    a = 2.05 * rmax
    xs = np.arange(-rc + rmax, rc - rmax + 1e-12, a)
    zs = np.arange(rmax, height, a)
    X, Y, Z = np.meshgrid(xs, xs, zs, indexing="ij")
    p = np.stack([X.ravel(), Y.ravel(), Z.ravel()], axis=1)
    p = p[np.lexsort((p[:, 0], p[:, 1], p[:, 2]))]
    gap = 0.5 * (a - 2 * rmax) * 0.99
    p = p + rng.uniform(-gap, gap, p.shape)
    p[:, 2] = np.maximum(p[:, 2], rmax)
    p = p[np.hypot(p[:, 0], p[:, 1]) < rc - 1.05 * rmax]  # clear of the tube's flat faces
    rad = radius * (1 + poly * rng.uniform(-1, 1, len(p)))
    return p, rad


def heap_profile(pos: np.ndarray, radius: np.ndarray, cx: float, cy: float,
                 n_sectors: int = 8) -> dict:
    """Surface of a conical heap and its flank angle.

    The surface height in each azimuthal sector and radial bin (width one mean diameter) is
    the highest sphere top there; the sector profiles are averaged bin by bin. The flank is
    the part of the mean profile outside its crest (its highest bin) that lies between 20 %
    and 80 % of the crest height ``H``; a straight line is fitted to it and the angle is
    ``atan(-slope)``. ``angle_std_deg`` is the spread of the same fit over single sectors.

    Only bins outside the crest count: a cohesionless heap from a lifting cylinder can keep a
    flat top (a frustum), and the innermost bin, a disc of one diameter, holds so few spheres
    that its highest top can lie well below the plateau; fitted together with the flank it
    flattened a 36-degree heap to 21 degrees (regolith, seed 0).
    """
    rho = np.hypot(pos[:, 0] - cx, pos[:, 1] - cy)
    top = pos[:, 2] + radius
    rm = float(radius.mean())
    width = 2.0 * rm
    nb = int(rho.max() / width) + 1
    phi = np.arctan2(pos[:, 1] - cy, pos[:, 0] - cx)
    sector = ((phi + np.pi) / (2 * np.pi) * n_sectors).astype(int) % n_sectors
    flat = np.full(n_sectors * nb, -np.inf)
    np.maximum.at(flat, sector * nb + (rho / width).astype(int), top)
    surf = np.where(np.isfinite(flat), flat, np.nan).reshape(n_sectors, nb)
    centres = (np.arange(nb) + 0.5) * width

    def fit(z):
        if not np.isfinite(z).any():
            return None
        crest = int(np.nanargmax(z))
        h = float(z[crest])
        ok = np.isfinite(z) & (np.arange(z.size) > crest) & (z > 0.2 * h) & (z < 0.8 * h)
        if ok.sum() < 3:
            return None
        slope, icpt = np.polyfit(centres[ok], z[ok], 1)
        return math.degrees(math.atan(max(-slope, 0.0))), slope, icpt, ok, h

    counts = np.isfinite(surf).sum(axis=0)
    mean = np.where(counts > 0, np.nansum(surf, axis=0) / np.maximum(counts, 1), np.nan)
    main = fit(mean)
    if main is None:
        raise RuntimeError("no heap flank found: the heap is too flat or too small to measure")
    per_sector = [f[0] for f in (fit(z) for z in surf) if f is not None]
    return {"angle_deg": main[0], "angle_std_deg": float(np.std(per_sector)) if per_sector else float("nan"),
            "height": main[4], "rho": centres, "surface": mean, "fit": (main[1], main[2]), "fitted": main[3]}


def lifting_cylinder(soil: str | Material = "toyoura", radius: float = 0.004,
                     polydispersity: float = 0.1, tube_radius_factor: float = 15.0,
                     fill_ratio: float = 2.0, lift_speed: float = 0.02,
                     rolling_friction: float | None = None, young_scale: float = 1.0,
                     seed: int = 0, progress: bool = True) -> ReposeResult:
    """Run the lifting-cylinder test and measure the heap's angle of repose.

    ``radius``: mean particle radius (m); tube inner radius ``tube_radius_factor * radius``;
    fill height ``fill_ratio * tube radius``; ``lift_speed`` in m/s; ``rolling_friction``
    overrides the material's mu_r (for calibration); ``young_scale`` scales E.
    """
    check_range("radius", radius, 2e-4, 0.02, "m")
    check_range("polydispersity", polydispersity, 0.0, 0.5)
    check_range("lift_speed", lift_speed, 1e-3, 1.0, "m/s")
    check_range("tube_radius_factor", tube_radius_factor, 4.0, 100.0)
    check_range("fill_ratio", fill_ratio, 0.5, 10.0)
    check_range("young_scale", young_scale, 1e-4, 1.0)
    wall = time.perf_counter()
    mat = load_material(soil) if isinstance(soil, str) else soil
    if rolling_friction is not None:
        mat = mat.replace(rolling_friction=check_range("rolling_friction", rolling_friction, 0.0, 2.0))
    if young_scale != 1.0:
        mat = mat.scaled_young(young_scale)
    rng = np.random.default_rng(seed)
    rc = tube_radius_factor * radius
    fill_h = fill_ratio * rc
    # floor wide enough for the heap: base radius of a 25-degree cone of the fill volume
    vol = math.pi * rc * rc * fill_h
    base = (3 * vol / (math.pi * math.tan(math.radians(25)))) ** (1 / 3)
    L = 2 * (base + 6 * radius)
    cx = cy = L / 2
    pos, rad = _fill(rc, fill_h, radius, polydispersity, rng)
    pos[:, 0] += cx
    pos[:, 1] += cy
    eng = DEMEngine(pos, rad, mat, box=(L, L), gravity=(0.0, 0.0, -9.81))
    tube_h = fill_h * 1.5
    gpos, gmat, gsize = _tube(rc, tube_h, 24, max(radius, 0.002), cx, cy)
    ng = len(gpos)
    geoms = GeomContacts(eng, np.full(ng, BOX), gsize, np.zeros(ng, dtype=np.int64), 1)
    bcom = np.array([[cx, cy, tube_h / 2]])
    zero = np.zeros((1, 3))

    def run(steps: int, v: float) -> None:
        nonlocal gpos, bcom
        for _ in range(steps):
            f, t, _ = geoms.compute(gpos, gmat, bcom, np.array([[0.0, 0.0, v]]), zero)
            eng.step(1, external_force=f, external_torque=t)
            if v:
                gpos = gpos + np.array([0.0, 0.0, v * eng.dt])
                bcom = bcom + np.array([0.0, 0.0, v * eng.dt])

    # 1. the fill settles inside the tube
    chunk = max(1, int(0.01 / eng.dt))
    for _ in range(int(0.6 / 0.01)):
        run(chunk, 0.0)
        if np.sqrt(np.einsum("ij,ij->i", eng.vel, eng.vel).max()) < 0.01:
            break
    # 2. lift until the tube's bottom clears the top of the fill
    clear = float((eng.pos[:, 2] + eng.radius).max()) + 2 * radius
    lift_t = clear / lift_speed
    n_chunks = max(1, int(math.ceil(lift_t / 0.01)))
    for _ in tqdm(range(n_chunks), desc=f"repose {mat.name}", unit="x10ms", disable=not progress):
        run(chunk, lift_speed)
    # 3. the heap settles (tube gone)
    settle(eng, t_max=3.0)
    inside = (eng.pos[:, 0] > 0) & (eng.pos[:, 0] < L)
    prof = heap_profile(eng.pos[inside], eng.radius[inside], cx, cy)
    angle, std, h = prof["angle_deg"], prof["angle_std_deg"], prof["height"]
    return ReposeResult(soil=mat.name, angle_deg=angle, angle_std_deg=std, particle_radius=radius,
                        n_particles=eng.n, rolling_friction=mat.rolling_friction, young=mat.young,
                        heap_height=h, wall_s=time.perf_counter() - wall, sim_time_s=eng.time,
                        profile=prof)


def target_angle(soil: str) -> float:
    """The published angle of repose of ``soil`` (materials.csv), deg."""
    return float(load_material(soil).angle_of_repose_deg)


def _one_thread() -> None:
    """Worker initializer: a heap of 1500 grains does not scale past one thread (its per-step
    Python work dominates), so two heaps side by side on 2 cores beat one heap on two."""
    import numba

    numba.set_num_threads(1)


def _heap(args: tuple) -> ReposeResult:
    mat, radius, seed, kw = args
    res = lifting_cylinder(mat, radius=radius, seed=seed, progress=False, **kw)
    return replace(res, profile=None)  # the profile's arrays stay in the worker


def repose_angle(soil: str, radius: float = 0.004, seeds: tuple[int, ...] = (0,),
                 rolling_friction: float | None = None, progress: bool = True,
                 workers: int = 1, **kw) -> dict:
    """Angle of repose over ``seeds`` (independent heaps) at the calibrated (or given) mu_r.

    Each heap is one sample of a chaotic process (its angle moves with the seed and with the
    compiled code's rounding), so the figure is the mean with its 95 % CI over the heaps
    (:func:`sinkenv.stats.mean_ci`; ``ci_deg`` is None for a single heap). ``workers > 1``
    runs heaps side by side in that many processes of one numba thread each; the angles are
    the same as in one process (the engine is bit-identical across thread counts)."""
    from sinkenv.soils import soil_material
    from sinkenv.stats import mean_ci

    mat = soil_material(soil, radius)
    if rolling_friction is not None:
        mat = mat.replace(rolling_friction=rolling_friction)
    check_int("workers", workers, 1, 64)
    if workers == 1 or len(seeds) == 1:
        runs = [lifting_cylinder(mat, radius=radius, seed=s, progress=progress, **kw) for s in seeds]
    else:
        import multiprocessing as mp
        from concurrent.futures import ProcessPoolExecutor

        with ProcessPoolExecutor(max_workers=workers, mp_context=mp.get_context("spawn"),
                                 initializer=_one_thread) as pool:
            jobs = pool.map(_heap, [(mat, radius, s, kw) for s in seeds])
            runs = list(tqdm(jobs, total=len(seeds), desc=f"heaps {soil}", unit="heap",
                             disable=not progress))
    angles = [r.angle_deg for r in runs]
    mean, ci = mean_ci(angles)
    return {"soil": soil, "angle_deg": mean, "ci_deg": ci if math.isfinite(ci) else None,
            "angles_deg": angles, "seeds": list(seeds),
            "target_deg": target_angle(soil), "rolling_friction": mat.rolling_friction,
            "particle_radius_mm": 1e3 * radius, "n_particles": runs[0].n_particles,
            "wall_s": float(sum(r.wall_s for r in runs)), "runs": runs}


def calibrate_rolling_friction(soil: str, radius: float = 0.004, lo: float = 0.1, hi: float = 1.0,
                               tol_deg: float = 0.75, max_evals: int = 7,
                               seeds: tuple[int, ...] = (0, 1), progress: bool = True) -> dict:
    """Fit mu_r so the mean repose angle over ``seeds`` matches the published angle.

    Regula falsi on ``angle(mu_r) - target`` inside ``[lo, hi]`` (the angle rises with mu_r,
    then saturates); stops within ``tol_deg`` or after ``max_evals`` evaluations, returning
    the evaluated point closest to the target. Only the angle of repose is used.
    """
    target = target_angle(soil)
    evals: list[tuple[float, float]] = []

    def f(mur: float) -> float:
        a = repose_angle(soil, radius, seeds, rolling_friction=mur, progress=progress)["angle_deg"]
        evals.append((mur, a))
        if progress:
            print(f"  mu_r = {mur:.4f}: {a:.2f} deg (target {target:.1f})", flush=True)
        return a - target

    regula_falsi(f, lo, hi, tol_deg, max_evals, what=f"{soil}: the {target} deg repose angle")
    best = min(evals, key=lambda e: abs(e[1] - target))
    return {"soil": soil, "radius_mm": 1e3 * radius, "rolling_friction": best[0],
            "angle_deg": best[1], "target_deg": target, "seeds": list(seeds),
            "published_rolling_friction": float(load_material(soil).rolling_friction),
            "evaluations": [{"rolling_friction": m, "angle_deg": a} for m, a in evals]}
