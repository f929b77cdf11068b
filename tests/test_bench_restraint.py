"""How the bench holds the gripper: the rigid wrist (the default, the bench as built), the
study's universal joint, the free palm, the joint's pivot height and a wrist spring, from the
command line to the recorded case."""

import json
import math

import pytest

from sinkenv.bench import BenchCase, default_restraint
from sinkenv.cli import main


def test_the_default_wrist_is_rigid_and_the_universal_joint_one_flag_away(tmp_path):
    assert BenchCase().wrist == "rigid"
    path = tmp_path / "u.json"
    assert main(["bench", "--backend", "rigid", "--entry", "slow", "--wrist", "universal",
                 "--json", str(path), "--quiet"]) == 0
    (case,) = json.loads(path.read_text())["cases"]
    assert case["wrist"] == "universal" and not default_restraint(case)


def test_the_rigid_wrist_holds_the_palm_level_within_a_tenth_of_a_degree_at_132_N():
    """The force meter "rigidly linked to the gripper": on a rigid 25-degree slope at twice the
    bench's peak the palm stays level (it has no joint to turn on); on the study's universal
    joint it lies down with the slope."""
    held = BenchCase(slope_deg=25.0, entry="slow", backend="rigid", peak_load=132.0).run()
    free = BenchCase(slope_deg=25.0, entry="slow", backend="rigid", peak_load=132.0,
                     wrist="universal").run()
    assert held.extras["palm_tilt_deg"] < 0.1
    assert free.extras["palm_tilt_deg"] > 20.0
    assert held.sinkage_m > 2.0 * free.sinkage_m  # the uphill fingers fold instead


def test_the_pivot_height_reaches_the_json_and_lowers_the_turret_on_a_slope(tmp_path, capsys):
    # on the rigid floor the gripper's own compliance is all there is. With the universal joint
    # at the palm centre the palm lies down parallel to the slope; 100 mm above it the floor's
    # reaction must pass through the pivot, the palm stays nearer level and the uphill fingers
    # fold, so the turret (the pivot) travels several times further down
    out = {}
    for h in ("0", "100"):
        path = tmp_path / f"pivot{h}.json"
        assert main(["bench", "--backend", "rigid", "--slopes", "25", "--entry", "slow",
                     "--wrist", "universal", "--pivot-height-mm", h, "--json", str(path),
                     "--quiet"]) == 0
        (case,) = json.loads(path.read_text())["cases"]
        assert case["pivot_height_mm"] == pytest.approx(float(h))
        out[h] = case["sinkage_mm"]
    assert out["100"] > 2.0 * out["0"]


def test_rft_sand_gives_way_more_on_a_slope_under_a_raised_pivot():
    # the reaction must pass through the pivot, so the palm cannot lie down parallel to the
    # slope and the load moves onto the downhill fingers (docs/validation.md, "The wrist's pivot")
    low = BenchCase(slope_deg=25.0, entry="slow", backend="rft", wrist="universal").run()
    high = BenchCase(slope_deg=25.0, entry="slow", backend="rft", wrist="universal",
                     pivot_height=0.12).run()
    assert high.sinkage_m > 1.3 * low.sinkage_m
    assert high.extras["pivot_height_mm"] == pytest.approx(120.0)


def test_only_turret_cases_on_the_rigid_wrist_count_as_the_default_restraint():
    assert default_restraint({"mount": "turret", "wrist": "rigid"})
    assert default_restraint({"wrist": "rigid"})
    assert not default_restraint({})  # recorded before the rigid wrist: the universal joint
    assert not default_restraint({"mount": "free", "wrist": "rigid"})
    assert not default_restraint({"mount": "turret", "wrist": "universal"})


def test_the_universal_joints_options_are_refused_on_the_rigid_wrist_by_name():
    with pytest.raises(ValueError, match=r"pivot_height 0\.1 m.*wrist='universal'"):
        BenchCase(pivot_height=0.1)
    with pytest.raises(ValueError, match=r"wrist_stiffness 10000 N m/rad.*wrist='universal'"):
        BenchCase(wrist_stiffness=1e4)
    with pytest.raises(ValueError, match=r"wrist must be one of \('rigid', 'universal'\)"):
        BenchCase(wrist="ball")


def test_a_held_wrist_keeps_the_palm_level_where_the_universal_joint_lets_it_tilt(tmp_path):
    """A stiff spring on the study's universal joint approaches the rigid wrist: on a rigid
    25-degree slope the free joint lets the palm lie down with the slope; held by the spring it
    stays level, and the uphill fingers fold instead, so the turret travels much further."""
    tilt, travel = {}, {}
    for k in (None, 1e4):
        bench, result = BenchCase(slope_deg=25.0, entry="slow", backend="rigid",
                                  wrist="universal", wrist_stiffness=k).simulate()
        m = bench.model
        tilt[k] = abs(math.degrees(bench.data.qpos[m.jnt_qposadr[m.joint("wrist_pitch").id]]))
        travel[k] = result.sinkage_m
        assert result.extras["wrist_stiffness_N_m_rad"] == (k or 0.0)
    assert tilt[None] > 20.0 and tilt[1e4] < 0.1
    assert travel[1e4] > 3.0 * travel[None]
    # the weld: 19.42 mm against the spring's 17.97 (2026-12-25, the gripper started 2 mm
    # above the slope); the curves run parallel from 10 N, the gap is the first load step's
    # (5 to 10 N: 4.98 against 3.30 mm at k = 1e5), where a finger snaps on the rigid floor
    rigid = BenchCase(slope_deg=25.0, entry="slow", backend="rigid").run()
    assert rigid.sinkage_m == pytest.approx(travel[1e4], rel=0.10)


def test_the_wrist_spring_reaches_the_json_from_the_command_line(tmp_path):
    path = tmp_path / "wrist.json"
    assert main(["bench", "--backend", "rigid", "--entry", "slow", "--wrist", "universal",
                 "--wrist-stiffness", "1e4", "--json", str(path), "--quiet"]) == 0
    (case,) = json.loads(path.read_text())["cases"]
    assert case["wrist_stiffness_N_m_rad"] == 1e4 and not default_restraint(case)


def test_a_stiff_wrist_shortens_the_default_step_and_refuses_an_explicit_one_too_long():
    from sinkenv.model import ModelError, bench_model, max_stable_timestep

    model = bench_model(wrist_stiffness=1e4, wrist="universal")  # 0.5 ms is too long for it
    assert model.opt.timestep == pytest.approx(0.9 * max_stable_timestep(model))
    assert bench_model().opt.timestep == 5e-4  # no spring: the scene's own step
    with pytest.raises(ModelError, match=r"timestep 0\.0005 s is too large"):
        BenchCase(slope_deg=25.0, backend="rigid", wrist="universal", wrist_stiffness=1e4,
                  timestep=5e-4).simulate()
