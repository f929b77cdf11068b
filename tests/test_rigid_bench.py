"""The gripper on the rigid floor under the bench load schedules."""

import math

import mujoco
import numpy as np
import pytest

from sinkenv.bench.simulation import GripperBench, SimulationError
from sinkenv.bench.load_law import FastEntry, SlowEntry

#: stated tolerances on the (soft) joint limits of MuJoCo
HINGE_LIMIT_TOL = math.radians(1.0)
SLIDE_LIMIT_TOL = 0.5e-3
#: "at rest": palm speed along the load axis, m/s
REST_SPEED = 1e-4


RISES_ON_A_STEEP_FLOOR = pytest.mark.xfail(strict=True, reason=(
    "known, open: the palm welded level on the rigid 35-deg floor rises by up to 5.7 mm early in "
    "the fast rise (sinkage curve not monotone; 66 N: 5.7 mm, 5.3 with a 1 s preload hold; 132 N: "
    "2.9 / 2.3), MuJoCo's soft contacts under folding fingers, not seen on sand or on the universal "
    "joint. Up to 19 mm until 2026-12-25, when the uphill fingertip started 9.8 mm inside the "
    "floor (GripperBench._place)"))


@pytest.mark.parametrize("slope", [0.0, 15.0, 25.0, 35.0, 45.0])
def test_the_gripper_starts_its_clearance_above_the_ground_at_every_slope(slope):
    """The slide moves along world z, the gap is along the slope's normal (until 2026-12-25
    the uphill fingertip started 9.8 mm inside the 35-deg ground)."""
    bench = GripperBench(slope_deg=slope, clearance=0.002)
    m, d = bench.model, bench.data
    floor = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "floor")
    gap = min(mujoco.mj_geomDistance(m, d, int(g), floor, 1.0, np.zeros(6))
              for g in bench.index.collision_geoms)
    assert gap == pytest.approx(0.002, abs=1e-9)


@pytest.mark.parametrize("wrist", ["universal", "rigid"])
@pytest.mark.parametrize("slope,peak", [(0.0, 66.0), (0.0, 132.0), (35.0, 66.0), (35.0, 132.0)])
def test_fast_entry_on_rigid_floor_is_stable_and_comes_to_rest(slope, peak, wrist, request):
    if wrist == "rigid" and slope > 0:
        request.applymarker(RISES_ON_A_STEEP_FLOOR)
    bench = GripperBench(slope_deg=slope, wrist=wrist)
    r = bench.run_fast(FastEntry(bench.law(peak=peak)))
    assert np.all(np.isfinite(r.curve.sinkage_m))
    assert r.max_limit_violation_rad <= HINGE_LIMIT_TOL
    assert r.max_limit_violation_m <= SLIDE_LIMIT_TOL
    if wrist == "rigid" and slope > 0:
        # held level on a steep floor the uphill fingers are still folding when the ramp
        # ends (0.4 mm/s at 35 deg, 66 N); held at the peak they stop within 3 s
        for _ in range(int(3.0 / bench.model.opt.timestep)):
            mujoco.mj_step(bench.model, bench.data)
        assert bench.palm_speed < REST_SPEED
    else:
        assert r.palm_speed_end < REST_SPEED
    assert r.curve.load_N[-1] == pytest.approx(peak)
    # compliance of the fingers only: a few mm, growing with the load
    assert 0.5e-3 < r.sinkage_m < 20e-3
    assert np.all(np.diff(r.curve.sinkage_m) > -1e-5)


def test_double_load_sinks_the_palm_further():
    a = GripperBench().run_fast(FastEntry(GripperBench().law(peak=66.0)))
    b = GripperBench().run_fast(FastEntry(GripperBench().law(peak=132.0)))
    assert b.sinkage_m > 1.5 * a.sinkage_m


def test_slow_entry_records_one_point_per_increment():
    bench = GripperBench()
    entry = SlowEntry(bench.law(peak=66.0))
    r = bench.run_slow(entry)
    assert r.curve.load_N == list(entry.levels)
    assert r.curve.sinkage_m[0] == 0.0
    assert np.all(np.diff(r.curve.sinkage_m) > 0.0)
    assert r.palm_speed_end < entry.settle_speed


def _finger_q(bench):
    m, d = bench.model, bench.data
    return d.qpos[m.jnt_qposadr[bench.index.finger_joints]].copy()


def test_unloaded_fingers_spring_back_to_rest_pose():
    # reference: the gripper hanging in the air, its weight carried by the wrist
    hang = GripperBench(clearance=0.05)
    w = hang.gripper_mass * hang.gravity
    hang.advance(lambda t: w, 1.5)
    rest = _finger_q(hang)
    assert np.max(np.abs(rest)) < math.radians(0.5)  # springs hold the relaxed shape

    bench = GripperBench()
    bench.run_fast(FastEntry(bench.law(peak=132.0)))
    assert np.max(np.abs(_finger_q(bench) - rest)) > math.radians(1.0)  # it was deformed
    t0 = bench.data.time
    bench.advance(lambda t: w + 3.0, t0 + 2.0)  # net lift: the foot leaves the ground
    assert bench.data.ncon == 0
    assert np.max(np.abs(_finger_q(bench) - rest)) < math.radians(0.05)


def test_blow_up_is_reported_not_returned():
    bench = GripperBench()
    bench.data.qvel[bench.index.slide_dof + 5] = np.nan
    with pytest.raises(SimulationError, match="NaN"):
        bench.advance(lambda t: 0.0, 0.05)


def test_moon_gravity_case_runs_at_the_scaled_load():
    bench = GripperBench(gravity="moon")
    law = bench.law()
    assert law.peak == pytest.approx(20 * 1.62 / 3)
    r = bench.run_fast(FastEntry(law))
    assert r.curve.load_N[-1] == pytest.approx(20 * 1.62 / 3)
    assert bench.model.opt.gravity[2] == pytest.approx(-1.62)
    assert 0.0 < r.sinkage_m < 5e-3


def _floor_contacts(bench):
    """(position, force on the gripper) of each rigid-floor contact, world frame (m, N)."""
    m, d = bench.model, bench.data
    f = np.zeros(6)
    for i in range(d.ncon):
        c = d.contact[i]
        mujoco.mj_contactForce(m, d, i, f)
        # the contact frame's rows are its axes; the force acts on geom2, minus on geom1
        world = c.frame.reshape(3, 3).T @ f[:3]
        yield c.pos.copy(), (world if c.geom2 in bench.index.collision_geoms else -world)


def _floor_reaction(bench) -> np.ndarray:
    """Sum of the rigid floor's contact forces on the gripper, world frame, N."""
    return sum((force for _, force in _floor_contacts(bench)), np.zeros(3))


def test_free_mount_makes_the_ground_carry_the_load_laws_downslope_part():
    # on the free mount nothing but the ground holds the palm across the load axis: at rest
    # on a 25-deg slope the floor's reaction is vertical (the study's load law as a net
    # force), its along-slope part sin(25 deg) of the whole
    bench = GripperBench(slope_deg=25.0, mount="free", wrist="universal")
    r = bench.run_slow(SlowEntry(bench.law(peak=66.0)))
    total = _floor_reaction(bench)
    weight = 66.0 + bench.gripper_mass * bench.gravity
    assert total[2] == pytest.approx(weight, rel=0.02)
    assert abs(total[0]) < 0.02 * weight and abs(total[1]) < 0.02 * weight
    th = math.radians(25.0)
    along_slope_down = total[2] * math.sin(th) - total[0] * math.cos(th)
    assert along_slope_down == pytest.approx(weight * math.sin(th), rel=0.03)
    assert r.mount == "free" and r.as_dict()["mount"] == "free"
    assert abs(r.extras["drift_mm"]) < 1.0  # the noslip pass: no creep on MuJoCo's floor


def test_turret_mount_holds_the_palm_on_the_load_axis():
    bench = GripperBench(slope_deg=25.0)
    x0 = bench.palm_x
    r = bench.run_slow(SlowEntry(bench.law(peak=66.0)))
    assert bench.palm_x == pytest.approx(x0, abs=1e-12)
    assert r.extras["drift_mm"] == 0.0 and r.mount == "turret"


def _moment_about(bench, point) -> np.ndarray:
    """Moment about ``point`` of the floor's contact forces and the gripper's weight, N m."""
    m, d = bench.model, bench.data
    total = np.zeros(3)
    for pos, force in _floor_contacts(bench):
        total += np.cross(pos - point, force)
    for b in bench.index.gripper_bodies:
        total += np.cross(d.xipos[b] - point, m.body_mass[b] * m.opt.gravity)
    return total


def test_the_floors_reaction_passes_through_a_raised_wrist_pivot():
    # the load acts through the universal joint's centre and the joint carries no moment about
    # its two axes, so at rest the floor's reaction and the gripper's weight balance about the
    # pivot, not about the palm centre 100 mm below it (about the vertical the turret holds)
    bench = GripperBench(slope_deg=25.0, pivot_height=0.1, wrist="universal")
    r = bench.run_slow(SlowEntry(bench.law(peak=66.0)))
    m, d = bench.model, bench.data
    pivot = d.xanchor[m.joint("wrist_pitch").id]
    palm = d.xpos[m.body("palm").id]
    assert np.linalg.norm(pivot - palm) == pytest.approx(0.1, rel=1e-9)
    axes = [d.xaxis[m.joint(n).id] for n in ("wrist_roll", "wrist_pitch")]
    for axis in axes:
        assert abs(_moment_about(bench, pivot) @ axis) < 1e-3  # N m, at ~70 N
    assert abs(_moment_about(bench, palm) @ axes[1]) > 0.1
    assert r.extras["pivot_height_mm"] == pytest.approx(100.0)
