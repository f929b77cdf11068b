"""One interface to every sinkage method: a footstep in, a sinkage (or a slope failure) out.

``footstep_model(backend, soil)`` returns an object with
``footstep(load, slope_deg, gravity, speed) -> Footstep``: the sinkage (m) of one load cycle
from the 5 N preload to ``load`` (N) at entry ``speed`` (0: the bench's slow, quasi-static
entry; 1: its fast entry), or a slope failure. ``bekker`` is closed form (microseconds);
``distilled`` looks the DEM campaign up (:mod:`sinkenv.distilled`, microseconds, with its 95 %
uncertainty); ``rft`` and ``dem`` run the MuJoCo gripper through a bench case (seconds to
minutes).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

from sinkenv.validation import check_range

#: every backend; ``rigid`` (MuJoCo's rigid floor, the gripper's compliance alone) is a bench-only reference
FOOTSTEP_BACKENDS = ("bekker", "distilled", "rft", "dem")


@dataclass(frozen=True)
class Footstep:
    """Outcome of one footstep (SI units)."""

    sinkage_m: float
    failed: bool
    wall_s: float
    backend: str
    #: the backend's own 95 % half-width of ``sinkage_m`` (nan where it states none)
    uncertainty_m: float = math.nan


class BekkerFootstep:
    """The closed-form pressure-sinkage model as a footstep backend."""

    name = "bekker"

    def __init__(self, soil: str = "toyoura"):
        from sinkenv.terramechanics.bekker import BekkerModel

        self.model = BekkerModel.calibrated(soil)
        self.soil = soil

    def footstep(self, load: float, slope_deg: float, gravity: float = 9.81,
                 speed: float = 0.0) -> Footstep:
        t0 = time.perf_counter()
        check_range("slope_deg", slope_deg, 0.0, 45.0, "deg")  # inf or 90: an error, not a failed slope
        if self.model.fails(slope_deg):
            self.model.check(load, slope_deg, gravity, speed)  # bad load etc.: an error too
            return Footstep(math.nan, True, time.perf_counter() - t0, self.name)
        z = self.model.sinkage(load, slope_deg, gravity, speed)
        return Footstep(z, False, time.perf_counter() - t0, self.name)


class DistilledFootstep:
    """The DEM campaign distilled (``models/distilled_model.json``) as a footstep backend."""

    name = "distilled"

    def __init__(self, soil: str = "toyoura", path=None):
        from sinkenv.distilled import load_distilled

        self.model = load_distilled(path)
        self.soil = soil

    def footstep(self, load: float, slope_deg: float, gravity: float = 9.81,
                 speed: float = 0.0) -> Footstep:
        t0 = time.perf_counter()
        check_range("slope_deg", slope_deg, 0.0, 45.0, "deg")
        z, u, failed = self.model.sinkage(load, slope_deg, gravity, speed, self.soil)
        return Footstep(z, failed, time.perf_counter() - t0, self.name, u)


@lru_cache(maxsize=1)
def _this_source_hash() -> str:
    """This module's source hash: a cached footstep's key changes with the case it builds."""
    import hashlib

    return hashlib.sha256(Path(__file__).read_bytes()).hexdigest()


class BenchFootstep:
    """A MuJoCo bench case per footstep (``rft`` or ``dem``); speed < 0.5 is the slow entry.

    ``bed_seed``: the DEM bed's seed (default the ensemble's first, 0; the campaign ran beds
    0, 1 and 2, so a DEM-truth evaluation of a model distilled from it takes another).
    ``cache`` (default: on for ``dem``, minutes a footstep): keep every finished footstep on
    disk (``$SINKENV_CACHE_DIR/footsteps``, by a key of its inputs, the DEM code version and
    this module's source, written atomically), so a long evaluation on this backend resumes:
    the same footstep on the same code is read back, not rerun (the DEM is deterministic on
    one machine, README "Scatter and ensembles"). A footstep read back reports its wall time
    as 0."""

    def __init__(self, backend: str, soil: str = "toyoura", bed_seed: int | None = None,
                 cache: bool | None = None, **case_kw):
        self.name = backend
        self.soil = soil
        self.bed_seed = bed_seed
        self.cache = backend == "dem" if cache is None else bool(cache)
        self.case_kw = case_kw

    def _cache_path(self, load, slope_deg, gravity, entry):
        import hashlib
        import json

        from sinkenv.beds import default_cache_dir
        from sinkenv.io import code_version

        key = json.dumps({"backend": self.name, "soil": self.soil, "bed_seed": self.bed_seed,
                          "case": {k: self.case_kw[k] for k in sorted(self.case_kw)},
                          "load": float(load), "slope_deg": float(slope_deg),
                          "gravity": float(gravity), "entry": entry,
                          "code": code_version("dem"), "case_code": _this_source_hash()},
                         sort_keys=True)
        digest = hashlib.sha256(key.encode()).hexdigest()[:24]
        return default_cache_dir().parent / "footsteps" / f"{self.name}_{digest}.json"

    def footstep(self, load: float, slope_deg: float, gravity: float = 9.81,
                 speed: float = 0.0) -> Footstep:
        import json

        from sinkenv.bench import BenchCase, DEMSettings
        from sinkenv.errors import SlopeFailure
        from sinkenv.constants import PRELOAD
        from sinkenv.bench.load_law import FastEntry
        from sinkenv.io import write_json_atomic

        t0 = time.perf_counter()
        entry = "fast" if speed >= 0.5 else "slow"
        path = self._cache_path(load, slope_deg, gravity, entry) if self.cache else None
        if path is not None and path.is_file():
            done = json.loads(path.read_text())
            return Footstep(math.nan if done["failed"] else done["sinkage_m"], done["failed"],
                            0.0, self.name)
        # the footstep's zero is the 5 N touch-down and its fast rise the bench's 6.4 N/s at
        # every gravity, as for the bekker backend (the bench scales both with g instead)
        # one bed and its footprints: a footstep is one sample of the sand, not a bench
        # figure (those carry their CI over beds)
        seed = DEMSettings().seed if self.bed_seed is None else self.bed_seed
        case = BenchCase(slope_deg=slope_deg, entry=entry,
                         gravity=gravity, backend=self.name, soil=self.soil,
                         peak_load=load, preload=PRELOAD, rate=FastEntry.rate,
                         dem=DEMSettings(seeds=(seed,)), **self.case_kw)
        try:
            result = case.run()
            out = Footstep(result.sinkage_m, False, time.perf_counter() - t0, self.name)
        except SlopeFailure:
            out = Footstep(math.nan, True, time.perf_counter() - t0, self.name)
        if path is not None:
            write_json_atomic(path, {"sinkage_m": None if out.failed else out.sinkage_m,
                                     "failed": out.failed, "wall_s": out.wall_s})
        return out


def check_backend_restraint(backend: str, mount: str = "turret", wrist: str = "rigid",
                            pivot_height: float | None = None,
                            wrist_stiffness: float | None = None,
                            **names) -> tuple[float | None, float | None]:
    """:func:`sinkenv.restraint.check_restraint` for a footstep backend: it also refuses a
    restraint other than the bench as built (the turret, the palm welded) for the ``distilled``
    model, which answers for the campaign's gripper only (as ``bekker`` answers for a plate
    under the turret). ``names`` are ``check_restraint``'s message names
    (``pivot_name``, ``pivot_unit``, ``pivot_scale``)."""
    from sinkenv.restraint import DEFAULT_WRIST, check_restraint

    checked = check_restraint(backend, mount, wrist, pivot_height, wrist_stiffness, **names)
    if backend == "distilled" and (mount != "turret" or wrist != DEFAULT_WRIST):
        raise ValueError(f"mount {mount!r} and wrist {wrist!r} need a simulated gripper (backend "
                         "dem, rft or rigid): the distilled backend answers for the bench as "
                         "built (it takes mount 'turret' and wrist 'rigid' only)")
    return checked


def footstep_model(backend: str = "bekker", soil: str = "toyoura", mount: str = "turret",
                   pivot_height: float | None = None, wrist_stiffness: float | None = None,
                   wrist: str = "rigid", bed_seed: int | None = None):
    """The footstep backend ``backend`` for ``soil`` (cached: one instance per combination).

    ``mount``, ``wrist``, ``pivot_height`` (m) and ``wrist_stiffness`` (N m/rad) hold the
    simulated gripper as :class:`sinkenv.bench.BenchCase` does (:mod:`sinkenv.restraint`; the
    default is the bench as built: the turret, the palm welded to it); the closed-form
    ``bekker`` plate takes the defaults only. ``bed_seed``: the ``dem`` backend's bed
    (:class:`BenchFootstep`; None: seed 0)."""
    from sinkenv.soils import SOILS

    if not isinstance(backend, str) or backend not in FOOTSTEP_BACKENDS:
        raise ValueError(f"backend must be one of {FOOTSTEP_BACKENDS}, got {backend!r}")
    if not isinstance(soil, str) or soil not in SOILS:
        raise ValueError(f"soil must be one of {SOILS}, got {soil!r}")
    pivot_height, wrist_stiffness = check_backend_restraint(backend, mount, wrist, pivot_height,
                                                            wrist_stiffness)
    if bed_seed is not None:
        if backend != "dem":
            raise ValueError(f"bed_seed is the dem backend's bed, got backend {backend!r}")
        if isinstance(bed_seed, bool) or not isinstance(bed_seed, int) or not 0 <= bed_seed < 2**31:
            raise ValueError(f"bed_seed must be an integer in [0, 2**31), got {bed_seed!r}")
    return _footstep_model(backend, soil, mount, pivot_height, wrist_stiffness, wrist, bed_seed)


@lru_cache(maxsize=None)
def _footstep_model(backend: str, soil: str, mount: str, pivot_height: float | None,
                    wrist_stiffness: float | None, wrist: str, bed_seed: int | None = None):
    if backend == "bekker":
        return BekkerFootstep(soil)
    if backend == "distilled":
        return DistilledFootstep(soil)
    return BenchFootstep(backend, soil, bed_seed=bed_seed, mount=mount, pivot_height=pivot_height,
                         wrist_stiffness=wrist_stiffness, wrist=wrist)


def distilled_bench_result(slope_deg: float, entry: str = "slow",
                           gravity: str | float = "earth", soil: str = "toyoura",
                           peak_N: float | None = None, model=None):
    """The bench protocol answered by the distilled model (``sinkenv bench --backend
    distilled``): the load-sinkage curve at the slow entry's load levels (1 N steps for the
    fast entry), from the planet's preload to ``peak_N`` (default the planet's bench peak),
    with the model's 95 % half-width at each level; ``model`` a
    :class:`~sinkenv.distilled.DistilledSinkage` (default the fitted one). A slope the campaign saw fail raises
    :class:`~sinkenv.errors.SlopeFailure`, as the simulated backends do."""
    from sinkenv.bench.load_law import bench_increment, bench_preload
    from sinkenv.bench.simulation import BenchResult, LoadCurve
    from sinkenv.constants import gravity_value
    from sinkenv.errors import SlopeFailure
    from sinkenv.distilled import EARTH_G, load_distilled, peak_load
    from sinkenv.restraint import DEFAULT_WRIST

    t0 = time.perf_counter()
    model = model if model is not None else load_distilled()
    g = gravity_value(gravity)
    pre = bench_preload(g)
    peak = peak_load(g) if peak_N is None else float(peak_N)
    step = bench_increment(g) if entry == "slow" else 1.0 * g / EARTH_G
    loads = [pre + step * k for k in range(int((peak - pre) / step + 1e-9) + 1)]
    if loads[-1] < peak - 1e-9:
        loads.append(peak)
    speed = 0.0 if entry == "slow" else 1.0
    out = [model.sinkage(f, slope_deg, g, speed, soil) for f in loads]
    if out[-1][2]:
        raise SlopeFailure(f"the campaign's DEM bed kept flowing there (the distilled model "
                           f"fails from {model.fail_from(soil, entry, g):g} deg)")
    z = [a for a, _, _ in out]
    ci = [u for _, u, _ in out]
    wall = time.perf_counter() - t0
    return BenchResult(slope_deg=float(slope_deg), entry=entry, gravity=g, backend="distilled",
                       peak_load_N=float(peak), sinkage_m=z[-1],
                       curve=LoadCurve(time_s=[0.0] * len(loads), load_N=loads, sinkage_m=z,
                                       ci_m=ci),
                       palm_speed_end=0.0, max_limit_violation_rad=0.0, max_limit_violation_m=0.0,
                       wall_s=wall, sim_time_s=0.0, soil=soil,
                       extras={"sinkage_ci_mm": 1e3 * ci[-1], "preload_N": pre,
                               "wrist": DEFAULT_WRIST, "model_class": model.model_class,
                               "code_version": model.provenance.get("code_version")})
