"""The gripper under a bench load schedule, on a ground model; sinkage read-out.

The ground is pluggable: ``RigidFloor`` uses MuJoCo's own contacts with the floor plane of
``scene_bench.xml``; the DEM and other sinkage backends (later) write their reactions into
``mjData.xfrc_applied`` before every MuJoCo step through the same :class:`Ground` interface.

Sinkage is the palm's displacement along the load axis (world z, the ``wrist_slide``
coordinate) from its position at the preload (5 N on Earth, scaled by g / 9.81 elsewhere),
positive downward (bench protocol). On the ``free`` mount the palm may also move across the
load axis; that drift, from the same zero, is reported beside the sinkage (``drift_mm``:
world-horizontal, positive uphill).
"""

from __future__ import annotations

import math
import time
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import Protocol

import mujoco
import numpy as np

from sinkenv.bench.load_law import FastEntry, LoadLaw, SlowEntry, step
from sinkenv.model import GripperIndex, bench_model, wrist_hinge
from sinkenv.restraint import DEFAULT_WRIST


from sinkenv.errors import SimulationError, SlopeFailure  # noqa: E402,F401  (re-exported)


class Ground(Protocol):
    """What a sinkage backend provides to the gripper simulation."""

    name: str

    def attach(self, model: mujoco.MjModel, data: mujoco.MjData, index: GripperIndex) -> None:
        """Called once before the run (e.g. to disable MuJoCo's floor and build a bed)."""

    def before_step(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        """Called between ``mj_step1`` and ``mj_step2`` of every step (positions and
        velocities current); may overwrite ``data.xfrc_applied`` rows."""


class RigidFloor:
    """MuJoCo's native contact with the rigid floor plane; nothing to do per step."""

    name = "rigid"

    def attach(self, model, data, index) -> None:  # noqa: D102
        pass

    def before_step(self, model, data) -> None:  # noqa: D102
        pass


@dataclass
class LoadCurve:
    """Load-sinkage curve: push beyond the gripper's weight (N) against sinkage (m)."""

    time_s: list[float] = field(default_factory=list)
    load_N: list[float] = field(default_factory=list)
    sinkage_m: list[float] = field(default_factory=list)
    #: half-width of the 95 % CI of ``sinkage_m`` at each load (an ensemble's mean curve), m
    ci_m: list[float] | None = None

    def add(self, t: float, load: float, sinkage: float) -> None:
        self.time_s.append(float(t))
        self.load_N.append(float(load))
        self.sinkage_m.append(float(sinkage))


@dataclass
class BenchResult:
    """Outcome of one bench case (SI units)."""

    slope_deg: float
    entry: str
    gravity: float
    backend: str
    peak_load_N: float
    sinkage_m: float
    curve: LoadCurve
    palm_speed_end: float
    max_limit_violation_rad: float
    max_limit_violation_m: float
    wall_s: float
    sim_time_s: float
    soil: str = "-"
    mount: str = "turret"
    extras: dict = field(default_factory=dict)

    def as_dict(self) -> dict:
        """JSON-ready summary (sinkage in mm, where a person reads it)."""
        return {
            "slope_deg": self.slope_deg, "entry": self.entry, "soil": self.soil,
            "gravity": self.gravity,
            "backend": self.backend, "mount": self.mount, "peak_load_N": self.peak_load_N,
            "sinkage_mm": 1e3 * self.sinkage_m,
            "curve": {"load_N": self.curve.load_N,
                      "sinkage_mm": [1e3 * s for s in self.curve.sinkage_m],
                      **({} if self.curve.ci_m is None else
                         {"sinkage_ci_mm": [1e3 * c for c in self.curve.ci_m]})},
            "palm_speed_end_mm_s": 1e3 * self.palm_speed_end,
            "wall_s": self.wall_s, "sim_time_s": self.sim_time_s, **self.extras,
        }


    @classmethod
    def from_dict(cls, d: dict) -> "BenchResult":
        """The result back from :meth:`as_dict` (a resumed ``sinkenv bench --json`` case):
        the summary's fields, every other key in ``extras``. The joint-limit checks are not in
        the summary: nan."""
        core = ("slope_deg", "entry", "soil", "gravity", "backend", "mount", "peak_load_N",
                "sinkage_mm", "curve", "palm_speed_end_mm_s", "wall_s", "sim_time_s")
        c = d["curve"]
        ci = c.get("sinkage_ci_mm")
        curve = LoadCurve(load_N=list(c["load_N"]), sinkage_m=[1e-3 * z for z in c["sinkage_mm"]],
                          ci_m=None if ci is None else [1e-3 * x for x in ci])
        nan = float("nan")
        return cls(slope_deg=d["slope_deg"], entry=d["entry"], gravity=d["gravity"],
                   backend=d["backend"], peak_load_N=d["peak_load_N"],
                   sinkage_m=1e-3 * d["sinkage_mm"], curve=curve,
                   palm_speed_end=1e-3 * d["palm_speed_end_mm_s"],
                   max_limit_violation_rad=nan, max_limit_violation_m=nan,
                   wall_s=d["wall_s"], sim_time_s=d["sim_time_s"], soil=d["soil"],
                   mount=d["mount"], extras={k: v for k, v in d.items() if k not in core})


class GripperBench:
    """One gripper over one ground, driven by the study's load law along world z."""

    #: palm speed check for "at rest", m/s; limits are checked every ``check_every`` steps
    check_every = 20
    max_speed = 50.0

    def __init__(self, slope_deg: float = 0.0, gravity: str | float = "earth",
                 ground: Ground | None = None, timestep: float | None = None,
                 clearance: float = 0.002, mount: str = "turret",
                 pivot_height: float | None = None, wrist_stiffness: float | None = None,
                 wrist: str = DEFAULT_WRIST):
        self.model = bench_model(slope_deg, gravity, timestep, mount=mount,
                                 pivot_height=pivot_height, wrist_stiffness=wrist_stiffness,
                                 wrist=wrist)
        self.mount = mount
        #: ``rigid`` (the palm welded to the slider) or ``universal`` (sinkenv.restraint)
        self.wrist = wrist
        self.data = mujoco.MjData(self.model)
        self.index = GripperIndex.of(self.model)
        #: the universal joint's centre above the palm centre, m (``pivot_height`` or the design's)
        hinge = wrist_hinge(self.model)  # None on the rigid wrist
        self.pivot_height = 0.0 if hinge is None else float(self.model.jnt_pos[hinge][2])
        #: the torsional spring holding the palm level on each wrist hinge, N m/rad (0: free)
        self.wrist_stiffness = 0.0 if hinge is None else float(self.model.jnt_stiffness[hinge])
        self.slope_deg = float(slope_deg)
        self.gravity = float(-self.model.opt.gravity[2])
        self.ground = ground if ground is not None else RigidFloor()
        self.gripper_mass = self.index.gripper_mass(self.model)
        self._place(clearance)
        self.ground.attach(self.model, self.data, self.index)
        self._viol_rad = 0.0
        self._viol_m = 0.0

    # -- set-up ---------------------------------------------------------------------------
    def _place(self, clearance: float) -> None:
        """Lower the relaxed gripper until its lowest collision geom is ``clearance`` above the floor.

        The gap is measured along the floor's normal, the slide moves along world z: on a
        slope of theta a move dz changes every geom's gap by dz cos(theta), so the move is
        the gap's error over cos(theta). (Until 2026-12-25 it was the error itself: the
        uphill fingertip started 0.2 / 2.3 / 5.5 / 9.8 mm inside the ground at 20 / 25 /
        30 / 35 deg.)"""
        m, d = self.model, self.data
        mujoco.mj_forward(m, d)
        floor = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "floor")
        fromto = np.zeros(6)
        gap = min(mujoco.mj_geomDistance(m, d, int(g), floor, 1.0, fromto)
                  for g in self.index.collision_geoms)
        normal_z = float(d.geom_xmat[floor][8])  # the floor normal's world z: cos(theta)
        d.qpos[self.index.slide_qpos] -= (gap - clearance) / normal_z
        mujoco.mj_forward(m, d)

    def law(self, **kw) -> LoadLaw:
        """The study's load law for this gripper and gravity (keywords override)."""
        kw.setdefault("gravity", self.gravity)
        return LoadLaw(gripper_mass=self.gripper_mass, **kw)

    # -- read-outs ------------------------------------------------------------------------
    @property
    def palm_z(self) -> float:
        return float(self.data.qpos[self.index.slide_qpos])

    @property
    def palm_x(self) -> float:
        """The palm's horizontal position along world x (uphill), m: moves on the free mount only."""
        return float(self.data.xpos[self.index.palm_body][0])

    @property
    def palm_tilt_deg(self) -> float:
        """Angle between the palm's axis and the load axis (world z), deg: 0 on the rigid wrist."""
        zz = float(self.data.xmat[self.index.palm_body][8])  # R[2, 2]: palm z . world z
        return math.degrees(math.acos(min(1.0, max(-1.0, zz))))

    @property
    def palm_speed(self) -> float:
        return abs(float(self.data.qvel[self.index.slide_dof]))

    def limit_violation(self) -> tuple[float, float]:
        """Largest excursion beyond a finger joint's range: (hinges in rad, slides in m)."""
        m, d = self.model, self.data
        out = []
        for ids in (self.index.hinge_joints, self.index.slider_joints):
            q = d.qpos[m.jnt_qposadr[ids]]
            lo, hi = m.jnt_range[ids, 0], m.jnt_range[ids, 1]
            out.append(float(np.max(np.maximum(lo - q, q - hi).clip(min=0.0))))
        return out[0], out[1]

    # -- stepping -------------------------------------------------------------------------
    def _step(self, s: float) -> None:
        # mj_step split in two so the ground sees current positions and velocities
        self.data.ctrl[self.index.load_actuator] = s
        mujoco.mj_step1(self.model, self.data)
        self.ground.before_step(self.model, self.data)
        mujoco.mj_step2(self.model, self.data)

    _BAD = (mujoco.mjtWarning.mjWARN_BADQACC, mujoco.mjtWarning.mjWARN_BADQVEL,
            mujoco.mjtWarning.mjWARN_BADQPOS)

    def _check(self) -> None:
        d = self.data
        # MuJoCo resets the state silently on NaN/inf (and warns): treat that as a blow-up too
        bad = [w for w in self._BAD if d.warning[int(w)].number > 0]
        if bad:
            w = bad[0]
            raise SimulationError(
                f"NaN/inf or huge value detected by MuJoCo ({w.name}, dof/index {d.warning[int(w)].lastinfo}) "
                f"by t = {d.time:.4f} s (slope {self.slope_deg} deg, timestep {self.model.opt.timestep} s)")
        if not (np.all(np.isfinite(d.qpos)) and np.all(np.isfinite(d.qvel))):
            raise SimulationError(f"NaN/inf in the gripper state at t = {d.time:.4f} s "
                                  f"(slope {self.slope_deg} deg, timestep {self.model.opt.timestep} s)")
        vmax = float(np.max(np.abs(d.qvel)))
        if vmax > self.max_speed:
            dof = int(np.argmax(np.abs(d.qvel)))
            raise SimulationError(f"runaway joint velocity {vmax:.3g} at dof {dof} "
                                  f"({mujoco.mj_id2name(self.model, mujoco.mjtObj.mjOBJ_JOINT, int(self.model.dof_jntid[dof]))}) "
                                  f"at t = {d.time:.4f} s")
        vr, vm = self.limit_violation()
        self._viol_rad = max(self._viol_rad, vr)
        self._viol_m = max(self._viol_m, vm)

    def advance(self, s_of_t, until: float) -> None:
        """Step with load ``s_of_t(t)`` (signed, N) until simulated time ``until``."""
        k = 0
        while self.data.time < until - 0.5 * self.model.opt.timestep:
            self._step(float(s_of_t(self.data.time)))
            k += 1
            if k % self.check_every == 0:
                self._check()
        self._check()

    def hold_until_settled(self, s: float, min_hold: float, max_hold: float, quiet: float,
                           settle_speed: float) -> float:
        """Hold load ``s`` until the palm has settled: its mean speed over the last ``quiet``
        seconds (displacement / ``quiet``) is below ``settle_speed``, after at least
        ``min_hold`` and at most ``max_hold`` s. A mean over a window, not the instantaneous
        speed: on grains the palm rattles at the contact scale while it no longer sinks."""
        t0 = self.data.time
        dt = self.model.opt.timestep
        window = max(1, int(round(quiet / dt)))
        z = [self.palm_z]
        k = 0
        while True:
            self._step(s)
            k += 1
            z.append(self.palm_z)
            if len(z) > window + 1:
                z.pop(0)
            held = self.data.time - t0
            if k % self.check_every == 0:
                self._check()
            settled = len(z) == window + 1 and abs(z[-1] - z[0]) < settle_speed * window * dt
            if (held >= min_hold and settled) or held >= max_hold:
                break
        self._check()
        return self.data.time - t0

    # -- protocols ------------------------------------------------------------------------
    def run_fast(self, entry: FastEntry, record_dt: float = 0.01) -> BenchResult:
        """Continuous rise to the peak at ``entry.rate``; zero sinkage at the preload (t3)."""
        law = entry.law
        wall = time.perf_counter()
        self.advance(law.s, law.t3)
        if entry.preload_max_hold > 0.0:
            self.hold_until_settled(-law.preload, min_hold=0.0, max_hold=entry.preload_max_hold,
                                    quiet=entry.quiet, settle_speed=entry.settle_speed)
        shift = self.data.time - law.t3  # the rise starts now: the law delayed by the hold
        s_of_t = lambda t: law.s(t - shift)  # noqa: E731
        z0, self._x0 = self.palm_z, self.palm_x
        curve = LoadCurve()
        t, end = self.data.time, entry.end_time + shift
        with self._keeping_partial("fast", law, curve, wall):
            while t < end - 1e-12:
                t = min(t + record_dt, end)
                self.advance(s_of_t, t)
                curve.add(self.data.time, law.push(self.data.time - shift), z0 - self.palm_z)
        return self._result("fast", law, curve, wall)

    def run_slow(self, entry: SlowEntry) -> BenchResult:
        """Preload, then increments each held until the palm settles; one point per level."""
        law = entry.law
        wall = time.perf_counter()
        self.advance(law.s, law.t2)
        hold = dict(min_hold=entry.min_hold, max_hold=entry.max_hold, quiet=entry.quiet,
                    settle_speed=entry.settle_speed)
        self.hold_until_settled(-entry.levels[0], **hold)
        z0, self._x0 = self.palm_z, self.palm_x
        curve = LoadCurve()
        curve.add(self.data.time, entry.levels[0], 0.0)
        with self._keeping_partial("slow", law, curve, wall):
            for lo, hi in zip(entry.levels[:-1], entry.levels[1:]):
                t0 = self.data.time
                self.advance(lambda t, t0=t0, lo=lo, hi=hi: -step(t, t0, lo, t0 + entry.ramp, hi),
                             t0 + entry.ramp)
                self.hold_until_settled(-hi, **hold)
                curve.add(self.data.time, hi, z0 - self.palm_z)
        return self._result("slow", law, curve, wall)

    @contextmanager
    def _keeping_partial(self, entry: str, law: LoadLaw, curve: LoadCurve, wall: float):
        """Re-raise a :class:`SimulationError` of the load rise with the curve so far attached
        (``exc.partial``, a result whose sinkage is the last recorded one): the loads the
        footprint reached before a blow-up or an edge stay measured. A slope failure has no
        curve to keep."""
        try:
            yield
        except SlopeFailure:
            raise
        except SimulationError as exc:
            if exc.partial is None and len(curve.load_N) > 1:
                part = self._result(entry, law, LoadCurve(list(curve.time_s), list(curve.load_N),
                                                           list(curve.sinkage_m)), wall)
                part.extras.update(partial=True, stopped=str(exc),
                                   stopped_at_load_N=curve.load_N[-1])
                exc.partial = part
            raise

    def _result(self, entry: str, law: LoadLaw, curve: LoadCurve, wall: float) -> BenchResult:
        return BenchResult(
            slope_deg=self.slope_deg, entry=entry, gravity=self.gravity,
            backend=self.ground.name, peak_load_N=float(law.peak),
            sinkage_m=curve.sinkage_m[-1], curve=curve, palm_speed_end=self.palm_speed,
            max_limit_violation_rad=self._viol_rad, max_limit_violation_m=self._viol_m,
            wall_s=time.perf_counter() - wall, sim_time_s=float(self.data.time),
            mount=self.mount,
            extras={"drift_mm": 1e3 * (self.palm_x - self._x0),
                    "wrist": self.wrist, "palm_tilt_deg": self.palm_tilt_deg,
                    "pivot_height_mm": 1e3 * self.pivot_height, "preload_N": float(law.preload),
                    "wrist_stiffness_N_m_rad": self.wrist_stiffness})
