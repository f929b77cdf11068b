"""How the bench holds the gripper: the turret, the free palm, the wrist's pivot height and a
wrist held level, from the command line to the recorded case."""

import json
import math

import pytest

from sinkenv.bench import BenchCase, default_restraint
from sinkenv.cli import main


def test_the_pivot_height_reaches_the_json_and_lowers_the_turret_on_a_slope(tmp_path, capsys):
    # on the rigid floor the gripper's own compliance is all there is. With the universal joint
    # at the palm centre the palm lies down parallel to the slope; 100 mm above it the floor's
    # reaction must pass through the pivot, the palm stays nearer level and the uphill fingers
    # fold, so the turret (the pivot) travels several times further down
    out = {}
    for h in ("0", "100"):
        path = tmp_path / f"pivot{h}.json"
        assert main(["bench", "--backend", "rigid", "--slopes", "25", "--entry", "slow",
                     "--pivot-height-mm", h, "--json", str(path), "--quiet"]) == 0
        (case,) = json.loads(path.read_text())["cases"]
        assert case["pivot_height_mm"] == pytest.approx(float(h))
        out[h] = case["sinkage_mm"]
    assert out["100"] > 2.0 * out["0"]


def test_rft_sand_gives_way_more_on_a_slope_under_a_raised_pivot():
    # the reaction must pass through the pivot, so the palm cannot lie down parallel to the
    # slope and the load moves onto the downhill fingers (README, "The wrist's pivot")
    low = BenchCase(slope_deg=25.0, entry="slow", backend="rft").run()
    high = BenchCase(slope_deg=25.0, entry="slow", backend="rft", pivot_height=0.12).run()
    assert high.sinkage_m > 1.3 * low.sinkage_m
    assert high.extras["pivot_height_mm"] == pytest.approx(120.0)


def test_only_turret_cases_at_the_palm_centre_count_as_the_default_restraint():
    assert default_restraint({"mount": "turret", "pivot_height_mm": 0.0})
    assert default_restraint({})  # recorded before either option existed
    assert not default_restraint({"mount": "free"})
    assert not default_restraint({"mount": "turret", "pivot_height_mm": 120.0})
    assert not default_restraint({"mount": "turret", "wrist_stiffness_N_m_rad": 1e4})
    assert default_restraint({"mount": "turret", "wrist_stiffness_N_m_rad": 0.0})


def test_a_held_wrist_keeps_the_palm_level_where_the_universal_joint_lets_it_tilt(tmp_path):
    """The bench's force meter "rigidly linked to the gripper": on a rigid 25-degree slope the
    palm on the free universal joint lies down with the slope; held by the wrist's spring it
    stays level, and the uphill fingers fold instead, so the turret travels much further."""
    from sinkenv.bench import BenchCase

    tilt, travel = {}, {}
    for k in (None, 1e4):
        bench, result = BenchCase(slope_deg=25.0, entry="slow", backend="rigid",
                                  wrist_stiffness=k).simulate()
        m = bench.model
        tilt[k] = abs(math.degrees(bench.data.qpos[m.jnt_qposadr[m.joint("wrist_pitch").id]]))
        travel[k] = result.sinkage_m
        assert result.extras["wrist_stiffness_N_m_rad"] == (k or 0.0)
    assert tilt[None] > 20.0 and tilt[1e4] < 0.1
    assert travel[1e4] > 3.0 * travel[None]


def test_the_wrist_spring_reaches_the_json_from_the_command_line(tmp_path):
    path = tmp_path / "wrist.json"
    assert main(["bench", "--backend", "rigid", "--entry", "slow", "--wrist-stiffness", "1e4",
                 "--json", str(path), "--quiet"]) == 0
    (case,) = json.loads(path.read_text())["cases"]
    assert case["wrist_stiffness_N_m_rad"] == 1e4 and not default_restraint(case)


def test_a_stiff_wrist_shortens_the_default_step_and_refuses_an_explicit_one_too_long():
    from sinkenv.model import ModelError, bench_model, max_stable_timestep

    model = bench_model(wrist_stiffness=1e4)  # the scene's 0.5 ms is too long for it
    assert model.opt.timestep == pytest.approx(0.9 * max_stable_timestep(model))
    assert bench_model().opt.timestep == 5e-4  # no spring: the scene's own step
    with pytest.raises(ModelError, match=r"timestep 0\.0005 s is too large"):
        BenchCase(slope_deg=25.0, backend="rigid", wrist_stiffness=1e4, timestep=5e-4).simulate()
