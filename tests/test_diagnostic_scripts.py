"""The one-footprint variants of the compression and slope studies
(``benchmarks/footprint_variant.py``) change what they say they change: every dashpot the
engine and the grain-tool contacts compute, or the finger springs of the bench's model, and
nothing else."""

import numpy as np
import pytest
from script_loader import load_script

import sinkenv.dem.contact as contact
from sinkenv.dem.materials import load_material


def test_the_dashpot_divisor_reaches_every_coefficient_of_a_contact(monkeypatch):
    variant = load_script("benchmarks/footprint_variant.py")
    monkeypatch.setattr(contact, "dashpot_constants", contact.dashpot_constants)  # restored after
    sand = load_material("toyoura")
    before = contact.contact_constants(sand)
    variant.divide_dashpots(4.0)
    after = contact.contact_constants(sand)
    assert (after.cn, after.ct, after.cr) == pytest.approx((before.cn / 4, before.ct / 4,
                                                            before.cr / 4))
    # the springs and caps are the calibrated ones
    assert (after.e_eff, after.g_eff, after.mu, after.mu_r) == (before.e_eff, before.g_eff,
                                                                before.mu, before.mu_r)


@pytest.mark.parametrize("flag", ["--dashpot-divisor", "--hinge-factor", "--slider-factor"])
def test_a_factor_out_of_range_is_refused_by_name(flag, capsys):
    variant = load_script("benchmarks/footprint_variant.py")
    with pytest.raises(SystemExit):
        variant.main([flag, "1000"])
    assert flag in capsys.readouterr().err


def test_scaled_fingers_scale_the_hinges_and_slides_only():
    from sinkenv.bench.simulation import GripperBench
    from sinkenv.model import GripperIndex

    variant = load_script("benchmarks/footprint_variant.py")
    plain, scaled = GripperBench(), GripperBench()
    variant.scale_fingers(scaled, 3.0, 0.5)
    ix = GripperIndex.of(plain.model)
    k0, k1 = plain.model.jnt_stiffness, scaled.model.jnt_stiffness
    np.testing.assert_allclose(k1[ix.hinge_joints], 3.0 * k0[ix.hinge_joints])
    np.testing.assert_allclose(k1[ix.slider_joints], 0.5 * k0[ix.slider_joints])
    rest = np.setdiff1d(np.arange(plain.model.njnt), np.r_[ix.hinge_joints, ix.slider_joints])
    np.testing.assert_array_equal(k1[rest], k0[rest])
    assert k0[ix.hinge_joints].min() > 0 and k0[ix.slider_joints].min() > 0


def test_grain_friction_makes_beds_of_their_own_material(monkeypatch):
    import sinkenv.beds as beds
    from sinkenv.bench import DEMSettings

    variant = load_script("benchmarks/footprint_variant.py")
    monkeypatch.setattr(beds, "soil_material", beds.soil_material)  # restored after
    spec = DEMSettings().bed_spec("toyoura", 25.0, 9.81, seed=0)
    default_key, default_mat = spec.key(), spec.material()
    variant.grain_friction(1.0, 0.2)
    mat = spec.material()
    assert (mat.friction, mat.rolling_friction) == (1.0, 0.2)
    # the rest of the material is the model's, and the bed is cached apart from the default
    assert mat.replace(friction=default_mat.friction,
                       rolling_friction=default_mat.rolling_friction) == default_mat
    assert spec.key() != default_key


def test_the_gripper_friction_changes_the_grain_gripper_contact_only():
    from sinkenv.soils import soil_material

    variant = load_script("benchmarks/footprint_variant.py")
    assert variant.tool_material("toyoura", 0.004, None, None) is None  # the default: the grains'
    grains = soil_material("toyoura", 0.004)
    tool = variant.tool_material("toyoura", 0.004, 0.35, None)
    assert (tool.friction, tool.rolling_friction) == (0.35, grains.rolling_friction)
    # the rest is the grains' own, so the contact's stiffness and damping are the same
    assert tool.replace(friction=grains.friction) == grains
    a = contact.contact_constants(grains, grains)
    b = contact.contact_constants(grains, tool)
    assert (b.mu, b.mu_r) == (0.35, a.mu_r)
    assert (b.e_eff, b.g_eff, b.cn, b.ct, b.cr) == (a.e_eff, a.g_eff, a.cn, a.ct, a.cr)


def test_the_opening_limit_and_the_stop_time_constant_change_the_hinges_stops_only():
    import math

    from sinkenv.bench.simulation import GripperBench
    from sinkenv.model import GripperIndex

    variant = load_script("benchmarks/footprint_variant.py")
    plain, stopped = GripperBench(), GripperBench()
    variant.set_opening_limit(stopped, 0.0)
    ix = GripperIndex.of(plain.model)
    r0, r1 = plain.model.jnt_range, stopped.model.jnt_range
    assert r0[ix.hinge_joints, 0] == pytest.approx(math.radians(-15.0))  # the design's
    np.testing.assert_array_equal(r1[ix.hinge_joints, 0], 0.0)
    np.testing.assert_array_equal(r1[ix.hinge_joints, 1], r0[ix.hinge_joints, 1])  # closing kept
    rest = np.setdiff1d(np.arange(plain.model.njnt), ix.hinge_joints)
    np.testing.assert_array_equal(r1[rest], r0[rest])
    variant.set_opening_limit(plain, None)  # None: the design's
    np.testing.assert_array_equal(plain.model.jnt_range, r0)
    variant.set_stop_timeconst(stopped, 5e-4)
    s0, s1 = plain.model.jnt_solref, stopped.model.jnt_solref
    np.testing.assert_array_equal(s1[ix.hinge_joints], [[5e-4, s0[ix.hinge_joints[0], 1]]] * 32)
    np.testing.assert_array_equal(s1[rest], s0[rest])


@pytest.mark.parametrize("flag", ["--sliding-friction", "--rolling-friction", "--tool-friction",
                                  "--tool-rolling-friction", "--peak-factor", "--opening-limit",
                                  "--stop-timeconst"])
def test_a_friction_out_of_range_is_refused_by_name(flag, capsys):
    variant = load_script("benchmarks/footprint_variant.py")
    with pytest.raises(SystemExit):
        variant.main([flag, "5"])
    assert flag in capsys.readouterr().err


def test_the_repose_ensemble_refuses_a_sliding_friction_out_of_range(tmp_path):
    ensemble = load_script("benchmarks/repose_ensemble.py")
    with pytest.raises(ValueError, match="sliding_friction"):
        ensemble.main(["--sliding-friction", "3", "--seeds", "0",
                       "--json", str(tmp_path / "r.json")])
    assert not (tmp_path / "r.json").exists()  # nothing run, nothing written


def test_a_variant_pairs_only_with_the_row_of_its_own_bed_realization():
    import json

    compare = load_script("benchmarks/variant_vs_campaign.py").compare

    def row(seed, x, sink, target):
        return {"slope_deg": "15.0", "entry": "slow", "seed": str(seed), "footprint_mm": str(x),
                "status": "ok", "numba_target": target,
                "curve": json.dumps({"load_N": [0.0, 132.0], "sinkage_mm": [0.0, 2.0 * sink]})}

    rows = [row(3, 0.0, 18.0, "x86-64-v3"), row(0, 0.0, 20.0, ""), row(0, 30.0, 22.0, "")]
    variant = {"slope_deg": 15.0, "entry": "slow", "offset_mm": 0.0, "sinkage_mm": 16.2,
               "tool_friction": 0.35}
    other, pinned = compare([dict(variant, seed=3), dict(variant, seed=0)], rows, 66.0)  # by bed
    assert pinned["paired"] and pinned["table_mm"] == pytest.approx(18.0)
    assert pinned["difference_percent"] == pytest.approx(-10.0)
    assert pinned["changes"] == "tool_friction 0.35"
    # bed 0's rows are another target's realization: the variant meets the mean over beds
    assert not other["paired"] and other["table_mm"] == pytest.approx((18.0 + 21.0) / 2)


def test_a_variant_with_its_bed_packing_pairs_by_the_packing_not_the_target():
    import json

    compare = load_script("benchmarks/variant_vs_campaign.py").compare

    def row(x, sink, target, pack):
        return {"slope_deg": "0.0", "entry": "slow", "seed": "1", "footprint_mm": str(x),
                "status": "ok", "numba_target": target, "packing_bulk": pack,
                "curve": json.dumps({"load_N": [0.0, 132.0], "sinkage_mm": [0.0, 2.0 * sink]})}

    rows = [row(0.0, 12.0, "", "0.5301"), row(30.0, 13.0, "", "0.5301")]
    variant = {"slope_deg": 0.0, "entry": "slow", "seed": 1, "offset_mm": 0.0,
               "sinkage_mm": 11.4, "opening_limit_deg": 0.0}
    same, = compare([dict(variant, packing_bulk=0.5301)], rows, 66.0)
    assert same["paired"] and same["table_mm"] == pytest.approx(12.0)  # no target, same bed
    assert same["changes"] == "opening_limit_deg 0"
    other, = compare([dict(variant, packing_bulk=0.5302)], rows, 66.0)  # another realization
    assert not other["paired"] and other["table_mm"] == pytest.approx(12.5)


def test_the_rigid_floor_design_screen_builds_the_changed_design_and_restores_the_model():
    import math

    from sinkenv.bench.simulation import GripperBench
    from sinkenv.gripper_design import DEFAULT_DESIGN
    from sinkenv.model import GripperIndex

    screen = load_script("benchmarks/rigid_floor_design.py")
    assert screen.parse_setting("phalanx_range=0,40", DEFAULT_DESIGN) == ("phalanx_range", (0.0, 40.0))
    assert screen.parse_setting("phalanx_stiffness=30", DEFAULT_DESIGN) == ("phalanx_stiffness", 30.0)
    with pytest.raises(ValueError, match="phalanx_range"):  # the allowed names are listed
        screen.parse_setting("phalanx_rnage=0,40", DEFAULT_DESIGN)
    changed = DEFAULT_DESIGN.__class__(phalanx_range=(0.0, 40.0))
    with screen.design_in_use(changed):
        inside = GripperBench()
    after = GripperBench()
    hinges = GripperIndex.of(after.model).hinge_joints
    np.testing.assert_allclose(inside.model.jnt_range[hinges], [[0.0, math.radians(40.0)]] * 32)
    np.testing.assert_allclose(after.model.jnt_range[hinges, 0], math.radians(-15.0))
