"""A campaign as data: rows per footprint, curves past the peak, one code version a table."""
from __future__ import annotations

import json

import pytest

from sinkenv.io import code_version, hashed_files
from sinkenv.sweep import grid, run_case


def test_a_row_per_footprint_and_curves_past_the_peak_have_keys_of_their_own():
    cases = grid("dem", [0.0], ["slow"], ["toyoura"], ["earth"], [4.0], [0, 1],
                 footprints_mm=[-30.0, 0.0], peak_factor=1.5)
    assert [c.key for c in cases] == [
        "dem|toyoura|earth|0|slow|4|0|x-30|peak1.5", "dem|toyoura|earth|0|slow|4|0|x0|peak1.5",
        "dem|toyoura|earth|0|slow|4|1|x-30|peak1.5", "dem|toyoura|earth|0|slow|4|1|x0|peak1.5"]
    # the defaults keep the keys of tables written before footprints and peaks had columns
    assert grid("dem", [0.0], ["slow"], ["toyoura"], ["earth"], [4.0], [0])[0].key == \
        "dem|toyoura|earth|0|slow|4|0"


def test_a_peak_factor_out_of_range_is_refused_by_name():
    with pytest.raises(ValueError, match=r"peak_factor must be in \[0.2, 3\]"):
        grid("dem", [0.0], ["slow"], ["toyoura"], ["earth"], [4.0], [0], peak_factor=10.0)


def test_the_rigid_bench_row_rises_to_one_and_a_half_times_the_peak():
    case = grid("rigid", [0.0], ["fast"], ["toyoura"], ["earth"], [4.0], [0],
                footprints_mm=[0.0], peak_factor=1.5)[0]
    row = run_case(case)
    assert row["status"] == "ok", row["message"]
    assert float(row["peak_load_N"]) == pytest.approx(99.0)
    assert max(json.loads(row["curve"])["load_N"]) == pytest.approx(99.0, rel=1e-3)
    assert row["footprint_mm"] == "0.0" and row["code_version"] == code_version("dem")


def test_the_dem_scope_hashes_the_physics_and_leaves_out_the_env_and_cheap_models():
    dem = {p.as_posix() for p in hashed_files("dem")}
    every = {p.as_posix() for p in hashed_files("all")}
    assert dem < every
    for part in ("sinkenv/dem/engine.py", "sinkenv/beds.py", "sinkenv/coupling/dem_ground.py",
                 "sinkenv/bench/simulation.py", "sinkenv/gripper_design.py",
                 "bench_calibration.json", "repose_calibration.json", "gripper.xml"):
        assert any(p.endswith(part) for p in dem), part
    for part in ("sinkenv/envs/gripper_sinkage.py", "sinkenv/terramechanics/bekker.py",
                 "sinkenv/chart.py", "sinkenv/sweep.py", "fast_backends.json"):
        assert not any(p.endswith(part) for p in dem), part
        assert any(p.endswith(part) for p in every), part
    assert code_version("dem") != code_version("all")


def test_an_unknown_scope_is_refused_by_name():
    with pytest.raises(ValueError, match="scope must be one of"):
        code_version("physics")


def test_a_slope_failures_run_out_is_read_from_its_message():
    from sinkenv.campaign_table import runout_from_message

    msg = ("SlopeFailure: its surface still flows at the end of the rest (205 mm/s; run-out "
           "16.4 particle diameters)")
    assert runout_from_message(msg) == 16.4
    assert runout_from_message("OverlapError: a grain reached 0.3 R") is None
