"""Bench cases: one slope, entry, soil, gravity and backend per case; the reference comparison.

The ``dem`` backend runs the gripper on a DEM sand bed (:class:`~sinkenv.coupling.dem_ground.DEMGround`)
at the resolution of :class:`DEMSettings`, whose defaults were chosen by the convergence study
(``benchmarks/dem_convergence.py``, numbers in the README); ``rigid`` is MuJoCo's own rigid
floor (the gripper's compliance alone); ``rft`` is resistive force theory on the MuJoCo
gripper (:mod:`sinkenv.terramechanics.rft_ground`) and ``bekker`` the closed-form
pressure-sinkage model (:mod:`sinkenv.terramechanics.bekker`, no MuJoCo).
"""

from __future__ import annotations

import json
import math
import time
from dataclasses import dataclass, field, replace
from functools import lru_cache
from importlib import resources
from pathlib import Path

import numpy as np

from sinkenv.bench.simulation import BenchResult, GripperBench, LoadCurve, RigidFloor
from sinkenv.constants import SAND_DEPTH, SANDBOX, gravity_value
from sinkenv.bench.load_law import (FastEntry, SlowEntry, bench_increment, bench_peak_load,
                               bench_preload, bench_rate)
from sinkenv.reference import bench_sinkage
from sinkenv.soils import SOILS
from sinkenv.progress import phase_bar
from sinkenv.restraint import DEFAULT_WRIST, check_restraint, is_default_restraint
from sinkenv.stats import nested_summary
from sinkenv.validation import check_int, check_range

ENTRIES = ("slow", "fast")
#: independent beds of a DEM case by default (see README, "Scatter and ensembles"): 4, so that
#: at the bed means' scatter pooled over the x5 Toyoura campaign (4.26 % of the mean, 23
#: degrees of freedom, 2026-12-22) a case's 95 % CI is +-4.4 % of its mean (3 beds: +-5.1 %,
#: over issue 19's 5 %; ``benchmarks/campaign_plots.py`` prints the table of sizes)
DEFAULT_BED_SEEDS = (0, 1, 2, 3)
#: below this gravity (m/s^2) the sand backends refuse: no frictional strength, no settled bed
SOIL_GRAVITY_MIN = 0.1
BACKENDS = ("dem", "rft", "bekker", "rigid")
#: how the DEM's two numerical devices follow gravity. ``"similar"`` (the default): the
#: softened modulus scales with g (E x young_scale x g / 9.81: the grains' stiffness number
#: E / (rho g d) is Earth's on every planet) and the protocol's speed-up with the grains' own
#: time sqrt(d/g) (time_compression x sqrt(g / 9.81), the slow entry's settling speed x
#: sqrt(g / 9.81)), so a lunar bed is the Earth bed in grain units. ``"fixed"``: the same E and
#: time compression on every planet (as the study's lunar run kept E), which makes the lunar
#: grains 6 times stiffer against their own weight and the protocol 2.5 times faster in their
#: own time. On Earth both are the same to the bit (docs/validation.md, "Gravity")
GRAVITY_SCALINGS = ("similar", "fixed")
EARTH_G = 9.81
#: how many times faster than the bench the DEM runs the load law by default. x5 since
#: 2026-12-21 (x10 before): the slowest the campaign can afford at which the protocol's own
#: two rates agree as on the bench (0 deg, 66 N, 3 beds x 3 footprints, fast against slow
#: paired by footprint: x10 -10.8 +- 5.3 %, x5 +0.6 +- 7.6 %). Not converged: the sinkage
#: keeps growing as the ramp slows (docs/validation.md, "The load ramp's compression"), and the
#: fitted fill friction belongs to this value
DEFAULT_TIME_COMPRESSION = 5.0
BENCH_CALIBRATION_FILE = "bench_calibration.json"


def bench_calibration_path() -> Path:
    """``models/bench_calibration.json``: the bed packing fitted to the 0-degree bench point."""
    try:
        return Path(str(resources.files("sinkenv.models") / BENCH_CALIBRATION_FILE))
    except ModuleNotFoundError:
        return Path(__file__).resolve().parent.parent / "models" / BENCH_CALIBRATION_FILE


@lru_cache(maxsize=None)
def _calibration_entry(soil: str, radius: float) -> dict | None:
    path = bench_calibration_path()
    if not path.is_file():
        return None
    from sinkenv.soils import calibration_key

    return json.loads(path.read_text())["entries"].get(calibration_key(soil, radius))


def reload_calibration() -> None:
    """Read ``bench_calibration.json`` afresh at the next use (after a calibration wrote it)."""
    _calibration_entry.cache_clear()


def calibrated_fill_friction(soil: str, radius: float) -> float | None:
    """Fill friction fitted to the 0-degree bench sinkage for ``soil`` at ``radius`` (m), or None."""
    entry = _calibration_entry(soil, radius)
    return None if entry is None else float(entry["fill_friction"])


def calibrated_fill_rolling_friction(soil: str, radius: float) -> float | None:
    """Fill rolling friction fitted with it (None: not a knob of that calibration)."""
    entry = _calibration_entry(soil, radius)
    v = None if entry is None else entry.get("fill_rolling_friction")
    return None if v is None else float(v)


@dataclass(frozen=True)
class DEMSettings:
    """Resolution of the DEM backend (SI units). The domain defaults to the bench's sandbox;
    radius, modulus scaling and time compression are a cost compromise measured by
    ``benchmarks/dem_convergence.py`` (at 0 deg: 5 / 3.3 mm change the sinkage by -13 / +4 %,
    E x0.3 by -12 %; bed seeds by <= 2.2 %) and ``benchmarks/compression_convergence.sh`` (the
    ensemble's slow entry at x10 / x5: 11.55 / 12.98 mm), not converged to 3 %
    (:data:`DEFAULT_TIME_COMPRESSION`).

    ``radius``: particle radius; ``young_scale``: Young's modulus factor (softer grains allow
    a longer step, dt ~ E^-1/2); ``time_compression``: the load law run this many times faster
    (quasi-static as long as the sinkage does not change); ``box``/``depth``: the domain
    (default the bench sandbox); ``fill_friction`` and ``fill_rolling_friction``: the packing
    knobs of the bed preparation, the grains' sliding and rolling friction while the bed is
    filled (None: the calibrated values, :func:`calibrated_fill_friction`,
    :func:`calibrated_fill_rolling_friction`); ``substeps``: DEM steps per MuJoCo step.

    The ensemble: ``seeds`` are independent beds (each filled, settled and tilted from its
    own random lattice), ``footprints`` the offsets (m, along the bed's x) of the gripper's
    placements on each bed. A case's sinkage is the mean over beds of each bed's footprint
    mean, with a 95 % CI taken over the beds (footprints on one bed are correlated;
    :func:`sinkenv.stats.nested_summary`).
    """

    radius: float = 0.004
    young_scale: float = 0.1
    time_compression: float = DEFAULT_TIME_COMPRESSION
    box: tuple[float, float] = (SANDBOX[0], SANDBOX[1])
    depth: float = SAND_DEPTH
    seeds: tuple[int, ...] = DEFAULT_BED_SEEDS
    fill_friction: float | None = None
    fill_rolling_friction: float | None = None
    substeps: int = 1
    footprints: tuple[float, ...] = (-0.03, 0.0, 0.03)
    gravity_scaling: str = "similar"

    def __post_init__(self) -> None:
        if self.gravity_scaling not in GRAVITY_SCALINGS:
            raise ValueError(f"gravity_scaling must be one of {GRAVITY_SCALINGS}, got "
                             f"{self.gravity_scaling!r}")
        if isinstance(self.seeds, (int, np.integer)) and not isinstance(self.seeds, bool):
            object.__setattr__(self, "seeds", (int(self.seeds),))
        try:
            seeds = tuple(self.seeds)
        except TypeError:
            raise ValueError(f"seeds must be a sequence of bed seeds (integers in [0, 2^32)), "
                             f"got {self.seeds!r}") from None
        if not seeds:
            raise ValueError("seeds must hold at least one bed seed")
        object.__setattr__(self, "seeds", tuple(check_int("seeds[i]", x, 0, 2**32 - 1)
                                                for x in seeds))
        if len(set(self.seeds)) != len(self.seeds):
            raise ValueError(f"seeds must be distinct (independent beds), got {self.seeds!r}")
        try:
            object.__setattr__(self, "footprints", tuple(float(x) for x in self.footprints))
        except (TypeError, ValueError):
            raise ValueError("footprints must be a sequence of offsets in [-0.06, 0.06] m, "
                             f"got {self.footprints!r}") from None
        if not self.footprints:
            raise ValueError("footprints must hold at least one offset")
        for x in self.footprints:
            check_range("footprints[i]", x, -0.06, 0.06, "m")
        check_range("radius", self.radius, 1e-3, 0.01, "m")
        check_range("young_scale", self.young_scale, 0.01, 1.0)
        check_range("time_compression", self.time_compression, 1.0, 100.0)
        check_range("depth", self.depth, 0.02, 0.2, "m")
        try:
            _, _ = self.box
        except (TypeError, ValueError):
            raise ValueError(f"box must be a pair (length, width) in [0.28, 1] m, got {self.box!r}") from None
        check_range("box[0]", self.box[0], 0.28, 1.0, "m")
        check_range("box[1]", self.box[1], 0.28, 1.0, "m")
        check_int("substeps", self.substeps, 1, 100)
        if self.fill_friction is not None:
            check_range("fill_friction", self.fill_friction, 0.0, 5.0)
        if self.fill_rolling_friction is not None:
            check_range("fill_rolling_friction", self.fill_rolling_friction, 0.0, 2.0)

    @property
    def seed(self) -> int:
        """The first bed's seed (a single-bed run's)."""
        return self.seeds[0]

    def bed_spec(self, soil: str, slope_deg: float, gravity: float, seed: int | None = None):
        """The bed of bed seed ``seed`` (default: the first of :attr:`seeds`)."""
        from sinkenv.beds import BedSpec

        from sinkenv.dem.materials import load_material

        ff = self.fill_friction
        if ff is None:
            ff = calibrated_fill_friction(soil, self.radius)
        if ff is not None and ff == load_material(soil).friction:
            ff = None  # the soil's own friction: the same bed as no fill friction
        fr = self.fill_rolling_friction
        if fr is None:
            fr = calibrated_fill_rolling_friction(soil, self.radius)
        return BedSpec(soil=soil, radius=float(self.radius), box=self.box,
                       depth=float(self.depth), slope_deg=float(slope_deg),
                       gravity=float(gravity), seed=int(self.seed if seed is None else seed),
                       young_scale=self.modulus_factor(gravity), fill_friction=ff,
                       fill_rolling_friction=fr)

    def modulus_factor(self, gravity: float) -> float:
        """The factor on the soil's Young's modulus at ``gravity`` (m/s^2): ``young_scale``,
        times ``g / 9.81`` under the ``"similar"`` scaling (:data:`GRAVITY_SCALINGS`)."""
        if self.gravity_scaling == "similar":
            return self.young_scale * (float(gravity) / EARTH_G)
        return self.young_scale

    def speed_scale(self, gravity: float) -> float:
        """``sqrt(g / 9.81)`` under the ``"similar"`` scaling, else 1: the grains' speed scale
        sqrt(g d) against Earth's (their time scale sqrt(d / g) is its inverse)."""
        return math.sqrt(float(gravity) / EARTH_G) if self.gravity_scaling == "similar" else 1.0


@dataclass(frozen=True)
class BenchCase:
    """What one bench run needs; validated on construction.

    How the gripper is held (:mod:`sinkenv.restraint`): ``mount`` ``turret`` (the bench's linear
    turret holds the palm on the load axis) or ``free`` (nothing but the ground holds it
    sideways); ``wrist`` ``rigid`` (the default: the palm welded to the turret's slider, the
    bench as built) or ``universal`` (the study's universal joint at the palm centre), which
    ``pivot_height`` (m) raises and ``wrist_stiffness`` (N m/rad) holds with a torsional spring
    on each hinge (docs/validation.md, "How the load is held").

    The protocol's forces default to the bench's scaled by ``g / 9.81`` (the same robot on
    another planet): the peak (66 N on Earth), the preload that defines zero sinkage and the
    slow entry's increments (5 N each on Earth) and the fast entry's rate; ``peak_load``,
    ``preload`` (N) and ``rate`` (N/s) override them."""

    slope_deg: float = 0.0
    entry: str = "fast"
    gravity: float | str = "earth"
    backend: str = "dem"
    soil: str = "toyoura"
    peak_load: float | None = None
    rate: float | None = None
    timestep: float | None = None
    dem: DEMSettings = field(default_factory=DEMSettings)
    rft_xi: float | None = None
    mount: str = "turret"
    pivot_height: float | None = None
    preload: float | None = None
    wrist_stiffness: float | None = None
    wrist: str = DEFAULT_WRIST

    def __post_init__(self) -> None:
        check_range("slope_deg", self.slope_deg, 0.0, 45.0, "deg")
        object.__setattr__(self, "slope_deg", float(self.slope_deg))  # 0 and 0.0: one bed key
        if self.entry not in ENTRIES:
            raise ValueError(f"entry must be one of {ENTRIES}, got {self.entry!r}")
        if self.backend not in BACKENDS:
            raise ValueError(f"backend must be one of {BACKENDS}, got {self.backend!r}")
        if self.soil not in SOILS:
            raise ValueError(f"soil must be one of {SOILS}, got {self.soil!r}")
        check_restraint(self.backend, self.mount, self.wrist, self.pivot_height,
                        self.wrist_stiffness)
        object.__setattr__(self, "gravity", gravity_value(self.gravity))
        if self.backend != "rigid" and self.gravity < SOIL_GRAVITY_MIN:
            # a cohesionless sand has no strength without weight, and a bed would not settle
            raise ValueError(f"gravity must be at least {SOIL_GRAVITY_MIN:g} m/s^2 for a sand "
                             f"backend ({self.backend}), got {self.gravity:g}: cohesionless "
                             "sand has no strength without weight")
        if self.preload is not None:
            check_range("preload", self.preload, 0.01, 1000.0, "N")
        if self.peak_load is not None:
            check_range("peak_load", self.peak_load, 0.1, 1000.0, "N")
        if not self.peak_N > self.preload_N:
            raise ValueError(f"peak_load must exceed the preload ({self.preload_N:.3g} N"
                             f"{'' if self.preload is not None else ' at this gravity'}), "
                             f"got {self.peak_N:.3g} N")
        # checked here, not when the run gets to them (after the DEM bed is prepared)
        if self.rate is not None:
            check_range("rate", self.rate, 0.01, 1e5, "N/s")
        if self.timestep is not None:
            check_range("timestep", self.timestep, 1e-6, 0.05, "s")
        if self.rft_xi is not None:
            check_range("rft_xi", self.rft_xi, 1e-4, 1e3)
        if not isinstance(self.dem, DEMSettings):
            raise ValueError(f"dem must be a DEMSettings, got {self.dem!r}")
        if self.backend == "rft":
            from sinkenv.terramechanics.bekker import warn_outside_fitted

            warn_outside_fitted("rft", self.peak_load or 66.0, self.gravity)

    @property
    def preload_N(self) -> float:
        """The preload that defines zero sinkage, N (``preload``, or 5 N x g / 9.81)."""
        return self.preload if self.preload is not None else bench_preload(self.gravity)

    @property
    def peak_N(self) -> float:
        """The peak load, N (``peak_load``, or 66 N x g / 9.81)."""
        return self.peak_load if self.peak_load is not None else bench_peak_load(self.gravity)

    def ground(self, progress: bool = False, offset: float = 0.0, seed: int | None = None,
               **dem_kw):
        """The ground model of this case (the DEM bed of bed seed ``seed``, default the
        ensemble's first, is prepared through the cache); ``offset`` moves the footprint along
        the bed's x axis, m; ``dem_kw`` go to :class:`~sinkenv.coupling.dem_ground.DEMGround`
        (a study's change of its options; refused off the DEM)."""
        if dem_kw and self.backend != "dem":
            raise ValueError(f"ground options {sorted(dem_kw)} are the DEM's; backend is "
                             f"{self.backend!r}")
        if self.backend == "rigid":
            return RigidFloor()
        if self.backend == "rft":
            from sinkenv.terramechanics.rft_ground import RFTGround

            return RFTGround(xi=self.rft_xi, soil=self.soil)
        if self.backend == "bekker":
            raise ValueError("the bekker backend is closed form: it has no ground to simulate on")
        from sinkenv.coupling.dem_ground import DEMGround

        spec = self.dem.bed_spec(self.soil, self.slope_deg, self.gravity, seed)
        return DEMGround(spec, substeps=self.dem.substeps,
                         offset=(offset, 0.0), **dem_kw)

    def run(self, progress: bool = False) -> BenchResult:
        """Run the case. On the DEM, the ensemble of :class:`DEMSettings`: every footprint on
        every bed seed; the sinkage is the mean over beds of the bed means, with its 95 % CI
        over beds (``extras``: ``sinkage_ci_mm``, ``samples``, the variance components), and
        the curve the same mean (with its CI band) at the first run's load levels. A bed
        whose slope failed is recorded in ``failed_beds``; if every bed failed, the case
        raises :class:`~sinkenv.errors.SlopeFailure`."""
        if self.backend == "bekker":
            return self.closed_form()
        if self.backend != "dem":
            return self.simulate(progress, self.dem.footprints[0])[1]
        from sinkenv.errors import SlopeFailure

        by_seed: dict[int, list[BenchResult]] = {}
        failures: dict[int, str] = {}
        n = len(self.dem.seeds) * len(self.dem.footprints)
        if progress:
            with phase_bar(1, "DEM kernels", unit="phase") as kernels:
                kernels.update(1, f"ready in {ready_dem_kernels():.0f} s (numba compiles them "
                                  "once per machine and caches them)")
        with phase_bar(n, f"{self.slope_deg:g} deg, {self.entry} entry", enabled=progress,
                       unit="footprint") as bar:
            for seed in self.dem.seeds:
                runs: list[BenchResult] = []
                try:
                    if progress:
                        self._prepare_bed(seed)
                    for dx in self.dem.footprints:
                        r = self.simulate(False, dx, seed)[1]
                        runs.append(r)
                        prep = r.extras.get("prepare_s", 0.0)
                        bar.update(1, f"bed {seed}, x {1e3 * dx:+.0f} mm: "
                                      f"{1e3 * r.sinkage_m:.2f} mm"
                                      + (f" (bed ready in {prep:.0f} s)" if prep > 5.0 else ""))
                    by_seed[seed] = runs
                except SlopeFailure as exc:
                    failures[seed] = str(exc)
                    bar.update(len(self.dem.footprints) - len(runs), f"bed {seed}: slope failure")
        if not by_seed:
            raise SlopeFailure(f"every bed failed at {self.slope_deg:g} deg (seeds "
                               f"{list(failures)}): {next(iter(failures.values()))}")
        return ensemble_result(by_seed, self.dem.footprints, failures)

    def _prepare_bed(self, seed: int) -> None:
        """Bring bed ``seed`` into the cache, on a bar of its own: a bed is the long phase of a
        first run (a tqdm bar on a terminal, one line when it is built elsewhere)."""
        from sinkenv.beds import cache_path, prepare_bed

        spec = self.dem.bed_spec(self.soil, self.slope_deg, self.gravity, seed)
        if cache_path(spec).is_file():
            return
        steps = f"fill, settle, strike off{', tilt' if spec.slope_deg else ''}, rest"
        with phase_bar(1, f"bed {seed} ({steps}; minutes, then cached)", unit="bed") as bar:
            bed = prepare_bed(spec)
            pack = bed.info.get("packing_bulk")
            bar.update(1, f"built, {bed.n} grains" + (f", packing {pack:.3f}" if pack else ""))

    def prepare(self, progress: bool = False, offset: float = 0.0, seed: int | None = None,
                **ground_kw) -> tuple[GripperBench, FastEntry | SlowEntry]:
        """The bench of one footprint (``offset`` along the bed's x, m) of one bed (``seed``,
        default the first of the ensemble), and the entry it will run, both not yet run.

        :meth:`simulate` is ``execute(*prepare(...))``. A study that changes one part of the
        case (the gripper's springs, the entry's hold, the ground's options ``ground_kw``, for
        example ``rolling_damping``) changes what this returns, then runs :meth:`execute`:
        the rest is the case's own set-up, not a copy of it."""
        t0 = time.perf_counter()
        ground = self.ground(progress, offset, seed, **ground_kw)
        prepare_s = time.perf_counter() - t0
        bench = GripperBench(self.slope_deg, self.gravity, ground=ground, timestep=self.timestep,
                             mount=self.mount, pivot_height=self.pivot_height,
                             wrist_stiffness=self.wrist_stiffness, wrist=self.wrist)
        bench.prepare_s = prepare_s  # the bed's preparation (or its cache load), s
        return bench, self.entry_protocol(bench)

    def entry_protocol(self, bench: GripperBench) -> FastEntry | SlowEntry:
        """The case's entry on ``bench``'s load law, compressed as the DEM runs it (the
        compression, and on other planets the grains' speed scale, :class:`DEMSettings`)."""
        law = bench.law(peak=self.peak_N, preload=self.preload_N)
        v, k = self.speed_and_compression()
        if self.entry == "fast":
            entry = FastEntry(law, rate=self.rate if self.rate is not None
                              else bench_rate(self.gravity))
            if self.backend == "dem":
                entry = replace(entry, preload_max_hold=1.0)
            return entry.compressed(k) if k != 1.0 else entry
        entry = SlowEntry(law, increment=bench_increment(self.gravity))
        if k != 1.0:
            entry = entry.compressed(k)
        if v != 1.0:  # the settling criterion is a speed: in the grains' own units
            entry = replace(entry, settle_speed=entry.settle_speed * v)
        return entry

    def speed_and_compression(self) -> tuple[float, float]:
        """(the grains' speed scale against Earth's, the protocol's total speed-up): both 1
        off the DEM."""
        if self.backend != "dem":
            return 1.0, 1.0
        v = self.dem.speed_scale(self.gravity)
        return v, self.dem.time_compression * v

    def execute(self, bench: GripperBench, entry: FastEntry | SlowEntry) -> BenchResult:
        """Run ``entry`` on ``bench`` (from :meth:`prepare`) and label the result as this case's."""
        from sinkenv.errors import SimulationError

        _, k = self.speed_and_compression()
        try:
            if isinstance(entry, FastEntry):
                result = bench.run_fast(entry, record_dt=0.01 / k)
            else:
                result = bench.run_slow(entry)
        except SimulationError as exc:  # the curve up to the stop, labelled as this case's
            if exc.partial is not None:
                self._label(exc.partial, bench, k)
            raise
        return self._label(result, bench, k)

    def _label(self, result: BenchResult, bench: GripperBench, k: float) -> BenchResult:
        result.soil = self.soil
        result.extras.update(getattr(bench.ground, "summary", dict)())
        result.extras["prepare_s"] = getattr(bench, "prepare_s", 0.0)
        result.extras["time_compression"] = k
        if self.backend == "dem":
            result.extras["gravity_scaling"] = self.dem.gravity_scaling
        return result

    def simulate(self, progress: bool = False, offset: float = 0.0,
                 seed: int | None = None) -> tuple[GripperBench, BenchResult]:
        """Run the case on one footprint (``offset`` along the bed's x, m) of one bed (``seed``,
        default the first of the ensemble); (the bench in its final state, the result)."""
        bench, entry = self.prepare(progress, offset, seed)
        return bench, self.execute(bench, entry)

    def closed_form(self) -> BenchResult:
        """The ``bekker`` backend: the load-sinkage curve at the entry's load levels, closed form.

        A slope the law says fails raises :class:`~sinkenv.bench.simulation.SlopeFailure`, as the
        DEM and RFT backends do."""
        from sinkenv.errors import SlopeFailure
        from sinkenv.terramechanics.bekker import BekkerModel

        t0 = time.perf_counter()
        model = replace(BekkerModel.calibrated(self.soil), preload=self.preload_N)
        if model.fails(self.slope_deg):
            raise SlopeFailure(f"slope {self.slope_deg:g} deg is beyond the {self.soil} friction "
                               f"angle ({model.friction_angle_deg:g} deg): the slope fails")
        peak, pre = self.peak_N, self.preload_N
        step = bench_increment(self.gravity) if self.entry == "slow" else 1.0
        loads = [pre + step * k for k in range(int((peak - pre) / step + 1e-9) + 1)]
        if loads[-1] < peak:
            loads.append(float(peak))
        speed = 0.0 if self.entry == "slow" else 1.0
        sink = model.curve(loads, self.slope_deg, self.gravity, speed)
        wall = time.perf_counter() - t0
        return BenchResult(slope_deg=self.slope_deg, entry=self.entry, gravity=self.gravity,
                           backend="bekker", peak_load_N=float(peak), sinkage_m=sink[-1],
                           curve=LoadCurve(time_s=[0.0] * len(loads), load_N=loads, sinkage_m=sink),
                           palm_speed_end=0.0, max_limit_violation_rad=0.0,
                           max_limit_violation_m=0.0, wall_s=wall, sim_time_s=0.0, soil=self.soil,
                           extras={"bekker_n": model.n, "bekker_k_phi": model.k_phi,
                                   "preload_N": pre, "wrist": DEFAULT_WRIST})


def ready_dem_kernels() -> float:
    """Compile (or load from numba's cache) the DEM's kernels on a bed of 8 grains; s taken."""
    from sinkenv.dem.engine import DEMEngine

    t0 = time.perf_counter()
    grid = np.stack(np.meshgrid(*[np.arange(2)] * 3, indexing="ij"), -1).reshape(-1, 3)
    eng = DEMEngine(0.01 + 0.0085 * grid, np.full(8, 0.004), box=(0.05, 0.05))
    eng.step(2)
    return time.perf_counter() - t0


def ensemble_result(by_seed: dict[int, list[BenchResult]], offsets,
                    failures: dict[int, str] | None = None) -> BenchResult:
    """One result from an ensemble: ``by_seed[seed]`` holds the footprints' results on that bed.

    Sinkage: the mean over beds of each bed's footprint mean; ``sinkage_ci_mm``: its 95 % CI
    over beds (None with one bed); ``sd_bed_mm`` / ``sd_footprint_mm``: the two variance
    components (:func:`sinkenv.stats.nested_summary`). The curve is the same statistic at each
    load level of the first run (every footprint's curve interpolated there), with its CI band.
    ``samples`` lists every footprint (seed, offset, sinkage, drift, palm tilt)."""
    seeds = list(by_seed)
    runs = [r for s in seeds for r in by_seed[s]]
    first = runs[0]
    loads = np.asarray(first.curve.load_N)
    summ = nested_summary([[r.sinkage_m for r in by_seed[s]] for s in seeds])
    curves = {s: [np.interp(loads, r.curve.load_N, r.curve.sinkage_m) for r in by_seed[s]]
              for s in seeds}
    levels = [nested_summary([[c[k] for c in curves[s]] for s in seeds]) for k in range(loads.size)]
    band = [lv["ci"] for lv in levels]
    finite = all(np.isfinite(band))
    out = replace(first, sinkage_m=float(summ["mean"]),
                  curve=LoadCurve(time_s=list(first.curve.time_s), load_N=list(loads),
                                  sinkage_m=[float(lv["mean"]) for lv in levels],
                                  ci_m=[float(v) for v in band] if finite else None),
                  wall_s=float(sum(r.wall_s for r in runs)),
                  sim_time_s=float(sum(r.sim_time_s for r in runs)), extras=dict(first.extras))

    def mm(v):
        return None if not np.isfinite(v) else 1e3 * float(v)

    packs = [r.extras["packing_bulk"] for r in runs if r.extras.get("packing_bulk") is not None]

    out.extras.update({
        "sinkage_ci_mm": mm(summ["ci"]), "ci_level": summ["level"],
        "n_beds": summ["n_beds"], "footprints_per_bed": len(offsets),
        "bed_seeds": seeds, "bed_sinkage_mm": [1e3 * v for v in summ["bed_means"]],
        "sd_bed_mm": mm(summ["sd_bed"]), "sd_footprint_mm": mm(summ["sd_footprint"]),
        "samples": [{"seed": s, "offset_mm": 1e3 * o, "sinkage_mm": 1e3 * r.sinkage_m,
                     "drift_mm": r.extras.get("drift_mm", 0.0),
                     "palm_tilt_deg": r.extras.get("palm_tilt_deg"),
                     "packing_bulk": r.extras.get("packing_bulk")}
                    for s in seeds for o, r in zip(offsets, by_seed[s])],
        "failed_beds": [{"seed": s, "error": e} for s, e in (failures or {}).items()],
        "footprint_offsets_mm": [1e3 * o for o in offsets],
        "drift_mm": float(np.mean([r.extras.get("drift_mm", 0.0) for r in runs])),
        "max_geom_depth_ratio": max(r.extras.get("max_geom_depth_ratio", 0.0) for r in runs),
        "clipped": any(r.extras.get("clipped", False) for r in runs),
        "packing_bulk": float(np.mean(packs)) if packs else None,  # mean over the runs
        "prepare_s": sum(r.extras.get("prepare_s", 0.0) for r in runs)})
    return out


#: whether a recorded case held the gripper as the defaults do (the turret, the rigid wrist);
#: studies of other restraints share the campaign's file and must not stand in for it
default_restraint = is_default_restraint


def reference_row(result: BenchResult) -> tuple[float | None, float | None]:
    """(measured sinkage in mm, difference in %) where the bench measured this case: the
    published sinkages are slow-entry, Toyoura, Earth gravity (a fast entry has no reference;
    the study only reports it within about 10 % of the slow one)."""
    ref = bench_sinkage().get(float(result.slope_deg))
    if (ref is None or abs(result.gravity - 9.81) > 1e-9 or result.entry != "slow"
            or result.soil != "toyoura"):
        return None, None
    return 1e3 * ref, 100.0 * (result.sinkage_m - ref) / ref


def format_table(results: list[BenchResult]) -> str:
    """Plain-text table: slope, sinkage at peak (mean +- 95 % CI over beds, where the case is an
    ensemble), reference, difference, and the ensemble's size."""
    free = any(r.mount != "turret" for r in results)  # the drift column only where it can move
    wb = max([7] + [len(r.backend) for r in results])  # "distilled" is 9 wide
    lines = [f"{'slope':>6} {'entry':>5} {'backend':>{wb}} {'g':>5} {'peak N':>7} "
             f"{'sinkage mm (95% CI)':>20} {'ref mm':>7} {'diff %':>7} {'beds x fp':>9} "
             f"{'wall s':>7}" + (f" {'drift mm':>8}" if free else "")]
    for r in results:
        ref, diff = reference_row(r)
        ci = r.extras.get("sinkage_ci_mm")
        sink = f"{1e3 * r.sinkage_m:.2f}" + (f" +- {ci:.2f}" if ci is not None else "")
        size = (f"{r.extras['n_beds']} x {r.extras['footprints_per_bed']}"
                if "n_beds" in r.extras else "-")
        lines.append(
            f"{r.slope_deg:6.1f} {r.entry:>5} {r.backend:>{wb}} {r.gravity:5.2f} {r.peak_load_N:7.2f} "
            f"{sink:>20} {'-' if ref is None else f'{ref:.2f}':>7} "
            f"{'-' if diff is None else f'{diff:+.1f}':>7} {size:>9} {r.wall_s:7.1f}"
            + (f" {r.extras.get('drift_mm', 0.0):8.2f}" if free else ""))
    return "\n".join(lines)
