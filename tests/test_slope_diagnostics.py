"""The slope diagnostics (benchmarks/slope_diagnostics.py): how a study's values are read,
and how the 25-degree / flat ratios are formed from the recorded cases."""

import pytest
from script_loader import load_script


@pytest.fixture(scope="module")
def diag():
    return load_script("benchmarks/slope_diagnostics.py")


def test_strip_options_default_to_the_bench_law_and_parse_each_key(diag):
    assert diag.strip_options("16") == {"B_over_d": 16.0, "r": 1.25, "t": 8.0, "L": 6.0,
                                        "D": 2.5, "v": 10.0, "ff": 1.5}
    o = diag.strip_options("8:ff=0.65:r=2:v=5")
    assert (o["B_over_d"], o["ff"], o["r"], o["v"]) == (8.0, 0.65, 2.0, 5.0)
    assert "fill friction 0.65" in diag.strip_label("8:ff=0.65")
    assert "fill friction" not in diag.strip_label("8")


def test_strip_options_refuse_an_unknown_key_by_name(diag):
    with pytest.raises(ValueError, match="strip option must be one of .*'depth'"):
        diag.strip_options("16:depth=3")


def test_punch_options_read_a_bare_number_as_the_fill_friction(diag):
    assert diag.punch_options("24:0.65")["ff"] == 0.65
    assert diag.punch_options("24:box=12")["box"] == 12.0


def test_ratios_pair_each_slope_with_the_same_values_flat_case(diag):
    cases = {"strip|16|0.0": {"pressure_Pa": 10.0}, "strip|16|25.0": {"pressure_Pa": 8.0},
             "strip|8|0.0": {"pressure_Pa": 4.0},  # no sloped case: no ratio
             "strip|4|25.0": {"error": "blow-up"},  # no flat case and no result: none
             "punch|16|25.0": {"pressure_Pa": 1.0}}  # another study
    assert diag.ratios(cases, "strip", "pressure_Pa") == {"16": (25.0, 0.8)}


def test_steep_options_read_the_rest_time_the_mount_the_pivot_and_the_wrist(diag):
    assert diag.steep_options("1") == (1.0, "turret", 0.0, 0.0)
    assert diag.steep_options("0.8:free") == (0.8, "free", 0.0, 0.0)
    assert diag.steep_options("1:pivot=120") == (1.0, "turret", 120.0, 0.0)
    assert diag.steep_options("1:wrist=10000") == (1.0, "turret", 0.0, 1e4)
    with pytest.raises(ValueError, match="mount must be one of"):
        diag.steep_options("1:gantry")


def test_lateral_study_refuses_a_stiffness_that_is_not_positive(diag):
    with pytest.raises(ValueError, match="stiffness must be > 0 N/m"):
        diag.lateral_case(25.0, "0")
    with pytest.raises(ValueError, match="stiffness must be > 0 N/m"):
        diag.lateral_case(25.0, "nan")


def test_pivot_study_refuses_a_height_out_of_range_before_any_run(diag):
    with pytest.raises(ValueError, match=r"pivot_height.*\[0, 0\.25\] m"):
        diag.pivot_case(25.0, "-5")
    with pytest.raises(ValueError, match=r"pivot_height.*\[0, 0\.25\] m"):
        diag.pivot_case(25.0, "400")


def test_pivot_options_read_the_height_and_the_entry(diag):
    assert diag.pivot_options("120") == (120.0, "slow")
    assert diag.pivot_options("60:fast") == (60.0, "fast")
    with pytest.raises(ValueError, match="entry must be one of"):
        diag.pivot_options("60:medium")


def test_wrist_study_refuses_a_stiffness_that_is_not_positive(diag):
    with pytest.raises(ValueError, match=r"stiffness must be > 0 N m/rad"):
        diag.wrist_case(25.0, "0")
