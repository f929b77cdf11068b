"""Prepared sand beds of the bench sandbox, cached on disk.

Preparation (each step's criterion stated):
1. fill: spheres on a jittered lattice sized to fill the sandbox to ``depth`` at a packing
   fraction of 0.6, i.e. about 15-20 % more than the loose packing that results, so that the
   strike-off has material to remove (:func:`sinkenv.dem.bed.lattice_bed`). With
   ``fill_friction`` set, the grains land with that sliding friction instead of the soil's
   (the usual DEM way to set the packing: lower friction while depositing packs denser), and
   with ``fill_rolling_friction`` that rolling friction: rolling resistance while the grains
   land holds open packings that sliding friction alone cannot (sliding friction saturates
   near a packing of 0.52 here, ``models/bench_calibration.json``); the soil's own friction
   and rolling friction are restored from the strike-off on;
2. settle under gravity normal to the floor until quiet (:func:`sinkenv.dem.bed.settle`:
   max translational speed < 5 mm/s and rms speed < 1 mm/s at 3 checks 10 ms apart);
3. strike off: remove every sphere whose top is above ``depth`` (a blade at 100 mm) from the
   same engine (:meth:`~sinkenv.dem.engine.DEMEngine.remove`: every surviving contact keeps
   its history, as in a scene of one's own); settle;
4. tilt and rest: starting from the cached struck-off bed of the same spec, gravity turns
   gradually (:data:`TILT_RATE`) to ``g (-sin theta, 0, -cos theta)`` in the bed frame
   (downhill -x, :func:`sinkenv.dem.engine.slope_gravity`; unchanged on flat ground), then
   the bed rests for ``rest_time`` (:data:`REST_TIME`; to the next 10 ms check of each of
   its two parts), the same for every slope, under the overlap guard of a surge
   (:data:`TILT_OVERLAP_LIMIT`).
   The surface layer's downhill run-out over the tilt and rest is recorded (90th
   percentile, in particle diameters); the slope failed only if the surface still flows at
   the end of the rest (90th-percentile downhill speed over its last 0.1 s above
   :data:`FLOW_SPEED`, 5 mm/s): the bed is then marked ``slope_failed``. A bed that surged
   on the tilt and stood again, as the bench's sand did at 35 deg, is kept and measured.

Cache: one ``.npz`` per bed, named by a SHA-256 key of everything that changes the bed
(soil and its parameters, particle size and spread, box, depth, slope, gravity, seed) and
of the source code that made it (:data:`CODE_VERSION`). Files are written atomically (a
temporary file renamed over the target) under a per-key lock, so concurrent workers never
see half a file; a file that cannot be read, or whose stored key or arrays do not match, is
rebuilt, never trusted.
"""

from __future__ import annotations

import hashlib
import io
import json
import math
import os
import warnings
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path

import numpy as np

from sinkenv.constants import SAND_DEPTH, SANDBOX, gravity_value
from sinkenv.dem.bed import lattice_bed, packing_fraction, settle
from sinkenv.dem.engine import DEMEngine, slope_gravity
from sinkenv.dem.materials import load_material
from sinkenv.io import file_lock, write_bytes_atomic
from sinkenv.soils import SOILS, soil_material
from sinkenv.validation import check_int, check_range

#: run-out (in particle diameters) of the surface layer over the tilt and rest above which a
#: tilted bed is reported as having surged (a diagnostic; failure is :data:`FLOW_SPEED`)
FAILURE_RUNOUT = 2.0
#: a tilted bed has failed when its surface layer still runs downhill faster than this at the
#: end of the rest (90th percentile over the last :data:`FLOW_WINDOW`), m/s: the quiet
#: criterion of :func:`sinkenv.dem.bed.settle` (5 mm/s); a bed that stands creeps at < 1 mm/s
FLOW_SPEED = 0.005
#: the closing part of the rest over which the surface's speed is measured, s
FLOW_WINDOW = 0.1
#: duration of the final rest under the final gravity (tilted or not), s: the same for every
#: bed, because a loose bed keeps compacting while it rests (3 s more stiffened the flat bed's
#: sinkage by 11 %): beds of different slopes must have the same age
REST_TIME = 0.5
#: how fast a bed is tilted to its slope, deg/s (see :func:`tilt`)
TILT_RATE = 20.0
#: overlap guard (delta / r) while the lattice fill lands (impacts of up to ~2 m/s)
FILL_OVERLAP_LIMIT = 0.4
#: overlap guard (delta / r) while a bed is tilted and rests (the engine's default, 10 %,
#: before 2026-12-23): near its angle of repose the surface of a loose bed surges, and its
#: soft (Young-scaled) grains meet at up to ~0.3 m/s. Bed 3 of the x5 Toyoura campaign
#: (seed 3, the x86-64-v3 build) passed 10 % at step 16 207 on the way to 30 deg (0.30 m/s,
#: 0.0019 J of kinetic energy in the whole bed: no blow-up); under this guard it stands at
#: 35 deg (worst overlap 0.105, run-out 5.4 diameters, surface 2.8 mm/s at the end of the
#: rest). The speed and kinetic-energy guards stay; a footstep has its own (0.3,
#: :data:`sinkenv.coupling.dem_ground.MAX_OVERLAP_RATIO`)
TILT_OVERLAP_LIMIT = 0.2
#: speed guard while the fill lands, m/s: free fall from the lattice top reaches ~2 m/s
FILL_MAX_SPEED = 5.0


def _code_version() -> str:
    """Hash of the sources that make a bed: the DEM engine and this module."""
    root = Path(__file__).resolve().parent
    h = hashlib.sha256()
    for p in sorted([*(root / "dem").glob("*.py"), root / "beds.py"]):
        h.update(p.name.encode())
        h.update(p.read_bytes())
    return h.hexdigest()[:16]


CODE_VERSION = _code_version()


def default_cache_dir() -> Path:
    """``$SINKENV_CACHE_DIR`` or ``~/.cache/sinkenv``, with a ``beds/`` folder."""
    base = os.environ.get("SINKENV_CACHE_DIR") or Path.home() / ".cache" / "sinkenv"
    return Path(base) / "beds"


@dataclass(frozen=True)
class BedSpec:
    """Everything that changes a prepared bed (SI units; slope in degrees)."""

    soil: str = "toyoura"
    radius: float = 0.004
    polydispersity: float = 0.1
    box: tuple[float, float] = (SANDBOX[0], SANDBOX[1])
    depth: float = SAND_DEPTH
    slope_deg: float = 0.0
    gravity: float = 9.81
    seed: int = 0
    young_scale: float = 1.0
    rolling_friction: float | None = None
    fill_friction: float | None = None
    fill_rolling_friction: float | None = None
    rest_time: float = REST_TIME

    def __post_init__(self) -> None:
        try:
            load_material(self.soil)
        except ValueError:
            raise ValueError(f"soil must be one of {SOILS}, got {self.soil!r}") from None
        check_range("radius", self.radius, 5e-4, 0.02, "m")
        check_range("polydispersity", self.polydispersity, 0.0, 0.5)
        check_range("box[0]", self.box[0], 0.02, 5.0, "m")
        check_range("box[1]", self.box[1], 0.02, 5.0, "m")
        check_range("depth", self.depth, 4 * self.radius, 2.0, "m")
        check_range("slope_deg", self.slope_deg, 0.0, 60.0, "deg")
        object.__setattr__(self, "gravity", gravity_value(self.gravity))
        check_range("young_scale", self.young_scale, 1e-4, 1.0)
        if self.rolling_friction is not None:
            check_range("rolling_friction", self.rolling_friction, 0.0, 2.0)
        if self.fill_friction is not None:
            check_range("fill_friction", self.fill_friction, 0.0, 5.0)
        if self.fill_rolling_friction is not None:
            check_range("fill_rolling_friction", self.fill_rolling_friction, 0.0, 2.0)
        object.__setattr__(self, "box", (float(self.box[0]), float(self.box[1])))
        check_range("rest_time", self.rest_time, 0.0, 10.0, "s")
        for name in ("radius", "polydispersity", "depth", "slope_deg", "young_scale", "rest_time"):
            object.__setattr__(self, name, float(getattr(self, name)))  # 0 and 0.0: one key
        object.__setattr__(self, "seed", check_int("seed", self.seed, 0, 2**32 - 1))

    def material(self):
        """The soil's material at this particle size (mu_r recalibrated, see :mod:`sinkenv.soils`)."""
        mat = soil_material(self.soil, self.radius)
        if self.rolling_friction is not None:
            mat = mat.replace(rolling_friction=self.rolling_friction)
        return mat.scaled_young(self.young_scale) if self.young_scale != 1.0 else mat

    def key(self) -> str:
        blob = json.dumps({"spec": asdict(self), "material": asdict(self.material()),
                           "code": CODE_VERSION}, sort_keys=True)
        return hashlib.sha256(blob.encode()).hexdigest()[:24]


@dataclass
class Bed:
    """A prepared bed: particle state in the bed frame plus how it was made."""

    spec: BedSpec
    pos: np.ndarray
    vel: np.ndarray
    omega: np.ndarray
    radius: np.ndarray
    info: dict = field(default_factory=dict)

    @property
    def n(self) -> int:
        return int(self.radius.size)

    def engine(self, **kw) -> DEMEngine:
        """A DEM engine holding this bed (gravity of the spec, tilted by its slope)."""
        kw.setdefault("gravity", slope_gravity(self.spec.slope_deg, self.spec.gravity))
        return DEMEngine(self.pos, self.radius, self.spec.material(), box=self.spec.box,
                         vel=self.vel, omega=self.omega, **kw)


def _surface_ids(pos: np.ndarray, radius: np.ndarray, box, cell: float) -> np.ndarray:
    """Indices of the highest sphere in each square column of side ``cell``."""
    nx, ny = max(1, int(box[0] // cell)), max(1, int(box[1] // cell))
    cx = np.clip((pos[:, 0] / box[0] * nx).astype(int), 0, nx - 1)
    cy = np.clip((pos[:, 1] / box[1] * ny).astype(int), 0, ny - 1)
    col = cx * ny + cy
    order = np.lexsort((pos[:, 2] + radius, col))
    last = np.r_[col[order][1:] != col[order][:-1], True]
    return order[last]


def build_bed(spec: BedSpec, cache_dir=None) -> Bed:
    """Fill, settle, strike off, settle, then rest (tilted if sloped): see the module docstring.

    The rest stage (:func:`rest_bed`) starts from the struck-off flat bed of the same spec
    (prepared through the cache in ``cache_dir``, as the spec with ``rest_time = 0``), so every
    slope of a campaign shares one fill, and every final bed, flat or tilted, has rested for
    the same time."""
    if spec.rest_time == 0.0 and spec.slope_deg == 0.0:
        eng, info = _fill_and_strike(spec, spec.material())
        info["slope_failed"] = False
        info["runout_diameters"] = 0.0
        return _as_bed(spec, eng, info)
    base = prepare_bed(replace(spec, slope_deg=0.0, rest_time=0.0), cache_dir)
    bed = rest_bed(base, spec)
    bed.info = {**{k: base.info[k] for k in ("n_filled", "settle_fill", "n_struck_off",
                                               "settle_strike") if k in base.info}, **bed.info}
    return bed


def rest_bed(base: Bed, spec: BedSpec, via_deg: float | None = None) -> Bed:
    """Stage 4 of the preparation as a bed of its own: the struck-off flat ``base`` with the
    contact law of ``spec`` (its material: the same as the base's in a campaign, another mu_r
    in a diagnostic), tilted to ``spec``'s slope and rested ``spec.rest_time``
    (:func:`tilt_and_rest`; ``via_deg``: the detour of a flat diagnostic bed)."""
    eng = DEMEngine(base.pos, base.radius, spec.material(), box=spec.box, vel=base.vel,
                    omega=base.omega, gravity=slope_gravity(0.0, spec.gravity),
                    max_overlap_ratio=TILT_OVERLAP_LIMIT)
    info: dict = {"slope_failed": False, "runout_diameters": 0.0}
    if spec.rest_time > 0.0:
        info.update(tilt_and_rest(eng, spec, via_deg=via_deg))
    return _as_bed(spec, eng, info)


def _as_bed(spec: BedSpec, eng: DEMEngine, info: dict) -> Bed:
    """The engine's state as a :class:`Bed` (canonical particle order), with its packing."""
    pf = packing_fraction(eng.pos, eng.radius, spec.box)
    bulk = pf["bulk"] if math.isfinite(pf["bulk"]) else None  # None: box too small for a core
    info.update({"packing_bulk": bulk, "packing_overall": pf["overall"],
                 "height": pf["height"], "n_particles": int(eng.n), "code_version": CODE_VERSION})
    order = np.argsort(eng.ids, kind="stable")  # store in a canonical order
    return Bed(spec, eng.pos[order].copy(), eng.vel[order].copy(), eng.omega[order].copy(),
               eng.radius[order].copy(), info)


def tilt_and_rest(eng: DEMEngine, spec: BedSpec, via_deg: float | None = None) -> dict:
    """Tilt gravity to the spec's slope (:func:`tilt`), rest exactly ``spec.rest_time``, and
    measure the surface layer meanwhile: its downhill run-out over the tilt and rest (90th
    percentile, in particle diameters; above :data:`FAILURE_RUNOUT` the bed surged, a
    diagnostic) and its downhill speed over the rest's last :data:`FLOW_WINDOW` (90th
    percentile). The slope failed if the surface still flows then (speed above
    :data:`FLOW_SPEED`); a bed that surged and stood again is a bed to stand on. With
    ``via_deg`` (a flat spec only), gravity is first turned to ``via_deg`` and back at the same
    rate: the tilt's disturbance without the slope (a diagnostic). Returns ``tilt_time``,
    ``rest`` (the settle report of the whole rest), ``runout_diameters``,
    ``surface_speed_mm_s``, ``slope_failed``."""
    if via_deg is not None and spec.slope_deg != 0.0:
        raise ValueError(f"via_deg needs a flat spec, got slope_deg {spec.slope_deg!r}")
    surf = _surface_ids(eng.pos, eng.radius, spec.box, 4 * spec.radius)
    ids = eng.ids[surf].copy()
    before = eng.pos[surf].copy()
    if via_deg is None:
        tilt_time = tilt(eng, spec.slope_deg, spec.gravity)
    else:
        tilt_time = tilt(eng, via_deg, spec.gravity)
        tilt_time += tilt(eng, 0.0, spec.gravity, start_deg=via_deg)
    window = min(FLOW_WINDOW, spec.rest_time)
    early = (settle(eng, t_min=spec.rest_time - window, t_max=spec.rest_time - window)
             if spec.rest_time > window else {"time": 0.0, "steps": 0})
    late = eng.pos[eng.slots_of(ids)].copy()
    t_late = eng.time
    rest = settle(eng, t_min=window, t_max=window)
    rest = dict(rest, time=early["time"] + rest["time"], steps=early["steps"] + rest["steps"])
    after = eng.pos[eng.slots_of(ids)]
    runout = float(np.quantile(-(after[:, 0] - before[:, 0]), 0.9) / (2 * spec.radius))
    speed = float(np.quantile(-(after[:, 0] - late[:, 0]), 0.9) / max(eng.time - t_late, 1e-12))
    return {"tilt_time": tilt_time, "rest": rest, "runout_diameters": runout,
            "surface_speed_mm_s": 1e3 * speed, "slope_failed": bool(speed > FLOW_SPEED)}


def tilt(eng: DEMEngine, slope_deg: float, g: float, start_deg: float = 0.0) -> float:
    """Turn gravity from ``start_deg`` to ``slope_deg`` at :data:`TILT_RATE`, a step per
    0.5 deg, as the bench's sandbox was inclined: slowly. (Turned at once, gravity's new
    sideways component shakes a loose bed: a 10-degree jump and back stiffened the flat bed's
    sinkage by 23 %, and 30 degrees avalanched.) Returns the simulated time taken, s."""
    span = abs(slope_deg - start_deg)
    n = max(1, int(math.ceil(span / 0.5)))
    per = max(1, int(round(span / TILT_RATE / n / eng.dt)))
    for k in range(1, n + 1):
        eng.gravity = slope_gravity((start_deg * (n - k) + slope_deg * k) / n, g)
        eng.step(per)
    return n * per * eng.dt


def _fill_and_strike(spec: BedSpec, mat):
    """Steps 1-3: lattice fill (with ``fill_friction`` and ``fill_rolling_friction`` if set),
    settle, strike off, settle."""
    pos, rad = lattice_bed(spec.box, depth=spec.depth, radius=spec.radius, material=mat,
                           seed=spec.seed, polydispersity=spec.polydispersity)
    fill_mat = mat
    if spec.fill_friction is not None:
        fill_mat = fill_mat.replace(friction=spec.fill_friction)
    if spec.fill_rolling_friction is not None:
        fill_mat = fill_mat.replace(rolling_friction=spec.fill_rolling_friction)
    # the lattice rains from up to ~2.5 bed depths: soft (Young-scaled) grains overlap more on
    # impact than the 10 % guard of a resting bed; the guard is back once they have landed
    eng = DEMEngine(pos, rad, fill_mat, box=spec.box, gravity=(0.0, 0.0, -spec.gravity),
                    max_overlap_ratio=FILL_OVERLAP_LIMIT, max_speed=FILL_MAX_SPEED)
    info: dict = {"n_filled": int(eng.n)}
    info["settle_fill"] = settle(eng, t_max=3.0)
    # the strike-off as a scene operation: the same engine, every surviving contact keeps its
    # history; with a fill friction, the soil's friction from now on (springs beyond its cap
    # slip at the next step, so the packing readjusts once: the fill's guards hold meanwhile)
    info["n_struck_off"] = eng.remove(lambda p, r: p[:, 2] + r > spec.depth)
    if fill_mat is not mat:
        eng.set_material(mat)
    info["settle_strike"] = settle(eng, t_max=1.0)
    return eng, info


def save_bed(bed: Bed, path: str | os.PathLike) -> Path:
    """Write ``bed`` to ``path`` (an ``.npz``, written atomically: whole or not at all).

    The format: ``pos``, ``vel``, ``omega`` (N, 3) and ``radius`` (N,) as float64 arrays, SI
    units, in the bed frame (floor at z = 0, walls at x = 0, Lx and y = 0, Ly); ``meta``, the
    UTF-8 bytes of a JSON object ``{"key", "spec", "info"}``: the cache key, the
    :class:`BedSpec` as a dict, and how the bed was made (settle reports, packing, run-out,
    the code version). Read it back with :func:`load_bed`; ``numpy.load`` reads it too."""
    buf = io.BytesIO()
    meta = {"key": bed.spec.key(), "spec": asdict(bed.spec), "info": bed.info}
    np.savez(buf, pos=bed.pos, vel=bed.vel, omega=bed.omega, radius=bed.radius,
             meta=np.frombuffer(json.dumps(meta).encode(), dtype=np.uint8))
    return write_bytes_atomic(Path(path), buf.getvalue())


def _read(path: Path) -> tuple[dict, dict]:
    """(meta, arrays) of a bed file; ValueError naming what is wrong with it."""
    try:
        with np.load(path, allow_pickle=False) as z:
            meta = json.loads(bytes(z["meta"]).decode())
            arrays = {k: np.array(z[k]) for k in ("pos", "vel", "omega", "radius")}
    except Exception as exc:  # truncated zip, bad JSON, missing member...
        raise ValueError(f"bed file {path} is unreadable ({exc!r})") from None
    n = arrays["radius"].shape[0] if arrays["radius"].ndim == 1 else -1
    if not (n > 0 and all(arrays[k].shape == (n, 3) for k in ("pos", "vel", "omega"))
            and all(np.isfinite(a).all() for a in arrays.values())
            and np.all(arrays["radius"] > 0)):
        raise ValueError(f"bed file {path} is inconsistent (shapes, non-finite values or "
                         "radii <= 0)")
    return meta, arrays


def load_bed(path: str | os.PathLike) -> Bed:
    """The bed written by :func:`save_bed` (or kept in the cache) at ``path``, with the
    :class:`BedSpec` it records. Raises ValueError if the file is unreadable or inconsistent."""
    meta, arrays = _read(Path(path))
    fields = dict(meta["spec"])
    fields["box"] = tuple(fields["box"])
    return Bed(BedSpec(**fields), info=meta["info"], **arrays)


def _load(spec: BedSpec, path: Path) -> Bed | None:
    """The cached bed, or None if missing, unreadable, stale or inconsistent."""
    if not path.is_file():
        return None
    try:
        meta, arrays = _read(path)
    except ValueError as exc:
        warnings.warn(f"{exc}; rebuilding", stacklevel=3)
        return None
    if meta.get("key") != spec.key():
        warnings.warn(f"bed cache {path} does not match its key; rebuilding", stacklevel=3)
        return None
    return Bed(spec, info=meta["info"], **arrays)


def prepare_bed(spec: BedSpec, cache_dir: str | os.PathLike | None = None) -> Bed:
    """The bed for ``spec``: from the cache if a valid one exists, else built and cached."""
    path = cache_path(spec, cache_dir)
    bed = _load(spec, path)
    if bed is not None:
        return bed
    with file_lock(path.with_suffix(".lock")):
        bed = _load(spec, path)  # another worker may have built it meanwhile
        if bed is None:
            bed = build_bed(spec, cache_dir=cache_dir)
            save_bed(bed, path)
    return bed


def cache_path(spec: BedSpec, cache_dir: str | os.PathLike | None = None) -> Path:
    """Where :func:`prepare_bed` keeps the bed of ``spec``."""
    folder = Path(cache_dir) if cache_dir is not None else default_cache_dir()
    return folder / f"bed_{spec.soil}_{spec.key()}.npz"


def bed_mass(bed: Bed) -> float:
    """Total particle mass, kg."""
    return float(bed.spec.material().density * 4.0 / 3.0 * math.pi * np.sum(bed.radius**3))
