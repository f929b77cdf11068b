"""The cheap sinkage models: Bekker/Reece with the slope law, and RFT on the gripper."""

from __future__ import annotations

import json
import math
import warnings

import mujoco
import numpy as np
import pytest

from sinkenv.errors import SlopeFailure
from sinkenv.reference import bench_sinkage
from sinkenv.terramechanics.bekker import (WONG_DRY_SAND, BekkerModel, OutOfRangeWarning,
                                           plate_sinkage)
from sinkenv.terramechanics.rft import alpha, element_force
from sinkenv.terramechanics.rft_ground import geom_elements
from sinkenv.terramechanics.slope_law import SlopeLaw, shear_level
from sinkenv.terramechanics.strength import bolton_peak_friction_angle, peak_friction, peak_friction_angle


@pytest.fixture(scope="module")
def bekker():
    return BekkerModel.calibrated("toyoura")


# ---------------------------------------------------------------- slope law
def test_slope_law_keeps_full_bearing_on_flat_ground_and_none_at_the_friction_angle():
    law = SlopeLaw(34.0)
    assert law.bearing_factor(0.0) == 1.0
    assert law.bearing_factor(34.0) == pytest.approx(0.0, abs=1e-12)
    assert not law.fails(33.9) and law.fails(34.0)
    assert shear_level(15.0, 34.0) == pytest.approx(math.tan(math.radians(15)) / math.tan(math.radians(34)))


def test_fast_entry_sinks_more_only_on_slopes_and_by_at_most_ten_percent():
    law = SlopeLaw(34.0)
    assert law.speed_factor(0.0, 1.0) == 1.0
    assert 1.0 < law.speed_factor(25.0, 1.0) < law.speed_factor(33.0, 1.0) <= 1.10
    assert law.speed_factor(25.0, 0.0) == 1.0


# ---------------------------------------------------------------- Bekker
def test_published_dry_sand_predicts_far_too_little_sinkage_for_this_foot():
    z = plate_sinkage(66.0, **WONG_DRY_SAND)
    assert z < 0.25 * bench_sinkage()[0.0]


def test_calibrated_bekker_meets_the_zero_degree_point_it_was_fitted_to(bekker):
    """Fitted to the bench point (target "bench"), Bekker gives it exactly; fitted to the DEM
    campaign's flat curve alone ("campaign"), it meets the campaign's 66-N mean within the
    recorded rms of the curve fit."""
    from sinkenv.terramechanics.fitted import load_fast_backends

    entry = load_fast_backends()["bekker"]
    if entry.get("target", "bench") == "bench":
        assert bekker.sinkage(66.0, 0.0) == pytest.approx(bench_sinkage()[0.0], rel=1e-6)
    else:
        dem_mm = entry["dem_case"]["sinkage_mm"]
        assert abs(1e3 * bekker.sinkage(66.0, 0.0) - dem_mm) <= 2 * entry["dem_curve_rms_mm"]
    assert bekker.sinkage(5.0, 0.0) == 0.0  # read from the 5 N preload, as on the bench


def test_sinkage_grows_with_load_and_with_slope(bekker):
    loads = np.linspace(5, 66, 13)
    curve = bekker.curve(loads, 10.0)
    assert np.all(np.diff(curve) > 0)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", OutOfRangeWarning)  # the steepest pass the palm's height
        by_slope = [bekker.sinkage(66.0, s) for s in range(0, 34, 3)]
    assert np.all(np.diff(by_slope) > 0)


def test_same_robot_mass_sinks_the_same_under_any_gravity(bekker):
    """rho g scaling: a lighter load on a weaker sand (the study's lunar observation)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", OutOfRangeWarning)
        earth = bekker.sinkage(20 * 9.81 / 3, 0.0, 9.81)
        moon = bekker.sinkage(20 * 1.62 / 3, 0.0, 1.62)
    # the absolute depths are equal; read from the fixed 5 N preload the Moon's is smaller
    assert moon < earth
    assert bekker.depth(20 * 1.62 / 3, 0.0, 1.62) == pytest.approx(bekker.depth(20 * 9.81 / 3, 0.0, 9.81))


def test_the_lunar_bench_is_the_earth_bench_with_every_force_scaled_by_g():
    """The bench scales its preload and increments with its peak (the study's comparison with
    the Earth curve "whose forces were scaled by 1.62/9.81"), so on a law whose pressure scales
    with rho g the same robot sinks the same on the Moon, read from the same 5/66 of its weight."""
    from sinkenv.bench import BenchCase

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", OutOfRangeWarning)
        earth = BenchCase(backend="bekker", entry="slow").run()
        moon = BenchCase(backend="bekker", entry="slow", gravity="moon").run()
        moon_fixed_zero = BenchCase(backend="bekker", entry="slow", gravity="moon", preload=5.0).run()
    k = 1.62 / 9.81
    assert moon.curve.load_N == pytest.approx([k * f for f in earth.curve.load_N])
    assert moon.extras["preload_N"] == pytest.approx(5.0 * k)
    assert moon.sinkage_m == pytest.approx(earth.sinkage_m, rel=1e-9)
    assert moon_fixed_zero.curve.load_N[0] == 5.0 and moon_fixed_zero.sinkage_m < 0.7 * moon.sinkage_m


def test_a_footstep_reads_its_sinkage_from_the_5N_touch_down_at_every_gravity():
    """The footstep interface (the env's, every backend) keeps its zero at 5 N on every planet,
    where the bench scales it with g; on the Moon the scaled zero counts more of the travel."""
    from sinkenv.backends import BenchFootstep
    from sinkenv.bench import BenchCase

    step = BenchFootstep("rigid").footstep(10.9, 0.0, 1.62, speed=0.0)
    fixed = BenchCase(backend="rigid", gravity="moon", entry="slow", peak_load=10.9,
                      preload=5.0).run()
    scaled = BenchCase(backend="rigid", gravity="moon", entry="slow", peak_load=10.9).run()
    assert step.sinkage_m == fixed.sinkage_m
    assert scaled.sinkage_m > 1.2 * step.sinkage_m


def test_the_slope_law_fails_at_the_peak_friction_angle_not_at_the_angle_of_repose(bekker):
    # the bench's sandbox held at 35 deg, above Toyoura's 34 deg repose, and its gripper sank
    # 36 mm there: the slope law's limit is the peak friction angle (strength.py)
    phi = peak_friction_angle("toyoura")
    assert bekker.friction_angle_deg == phi
    assert not bekker.fails(35.0) and bekker.fails(phi)
    assert bekker.sinkage(66.0, 35.0, check=False) > bekker.sinkage(66.0, 25.0)
    with pytest.raises(SlopeFailure, match="friction angle"):
        bekker.sinkage(66.0, 41.0)


def test_the_peak_friction_angles_follow_their_sources():
    # Bolton (1986), plane strain, low-stress form: 33 + 5 (5 I_D - 1), I_D 0.5 (0.3 to 0.7)
    toy = peak_friction("toyoura")
    assert (toy.low_deg, toy.angle_deg, toy.high_deg) == pytest.approx((35.48, 40.47, 45.46), abs=0.01)
    assert peak_friction_angle("regolith") == 42.0  # Lunar Sourcebook, table 9.11
    # above the repose angles of materials.csv: a poured bed stands steeper than a heap
    for soil, repose in (("toyoura", 34.0), ("regolith", 39.0)):
        assert peak_friction(soil).low_deg > repose
    # Bolton's stress term stops below 150 kPa, grows with density, caps at I_R = 4
    assert bolton_peak_friction_angle(33.0, 0.5, 1.0) == bolton_peak_friction_angle(33.0, 0.5, 150.0)
    assert bolton_peak_friction_angle(33.0, 0.5, 1000.0) < bolton_peak_friction_angle(33.0, 0.5)
    assert bolton_peak_friction_angle(33.0, 1.0, mode="triaxial") == pytest.approx(33.0 + 3 * 3.99, abs=0.01)
    assert bolton_peak_friction_angle(33.0, 0.0) == 33.0  # loose: the critical state


@pytest.mark.parametrize("kw, name", [({"phi_crit_deg": 80.0}, "phi_crit_deg"),
                                      ({"density_index": 1.5}, "density_index"),
                                      ({"mode": "shear"}, "mode")])
def test_bolton_refuses_impossible_input_naming_the_parameter(kw, name):
    args = {"phi_crit_deg": 33.0, "density_index": 0.5, **kw}
    with pytest.raises(ValueError, match=name):
        bolton_peak_friction_angle(**args)
    with pytest.raises(ValueError, match="soil"):
        peak_friction("clay")


def test_regolith_is_predicted_stiffer_than_toyoura():
    reg = BekkerModel.calibrated("regolith")
    assert reg.sinkage(66.0) < BekkerModel.calibrated("toyoura").sinkage(66.0)
    assert not reg.fails(41.0) and reg.fails(42.0)


@pytest.mark.parametrize("kw, name", [
    ({"load": -1.0}, "load"), ({"load": 2000.0}, "load"), ({"load": math.nan}, "load"),
    ({"slope_deg": 50.0}, "slope_deg"), ({"gravity": 0.01}, "gravity"), ({"speed": 1.5}, "speed"),
])
def test_bekker_refuses_impossible_input_naming_the_parameter(bekker, kw, name):
    args = {"load": 66.0, "slope_deg": 0.0, "gravity": 9.81, "speed": 0.0, **kw}
    with pytest.raises(ValueError, match=name):
        bekker.sinkage(**args)


def test_bekker_warns_outside_its_fitted_range(bekker):
    for kw, what in (({"load": 300.0}, "load 300 N"), ({"load": 30.0, "gravity": 0.5}, "gravity 0.5")):
        with pytest.warns(OutOfRangeWarning) as seen:
            bekker.sinkage(**kw)
        assert any(what in str(w.message) for w in seen), what
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        bekker.sinkage(66.0, 20.0, gravity=9.81)  # inside: silent


def test_bekker_warns_when_the_palm_would_be_in_the_sand(bekker):
    with pytest.warns(OutOfRangeWarning, match="palm"):
        bekker.sinkage(66.0, 37.0)  # 64 mm: the palm (42 mm above the tips) is in the sand


def test_palm_height_constant_matches_the_gripper_model():
    from sinkenv.bench.simulation import GripperBench
    from sinkenv.constants import PALM_HEIGHT

    bench = GripperBench(0.0, clearance=0.0)
    m, d = bench.model, bench.data
    palm = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "palm_collision")
    assert d.geom_xpos[palm][2] - m.geom_size[palm][1] == pytest.approx(PALM_HEIGHT, abs=5e-4)


# ---------------------------------------------------------------- RFT stresses
def test_generic_coefficients_are_normalised_to_one_for_a_plate_pushed_down():
    assert alpha(0.0, math.pi / 2, False)[1] == pytest.approx(1.0)


def test_symmetry_settles_the_horizontal_basis():
    """A horizontal plate pushed straight down feels no horizontal force: the cosine basis
    gives none, the sine basis a spurious one."""
    p, n, a = geom_elements(mujoco.mjtGeom.mjGEOM_BOX, np.array([0.02, 0.02, 0.001]))
    down = np.array([0.0, 0.0, -1.0])
    for basis, expect_zero in (("cos", True), ("sin", False)):
        f = sum(element_force(nn, down, 0.01, aa, 1e6, basis == "sin") for nn, aa in zip(n, a))
        ratio = math.hypot(f[0], f[1]) / f[2]
        assert (ratio < 1e-9) if expect_zero else (ratio > 0.05), (basis, ratio)


def test_mirror_image_motion_gets_the_mirror_image_force():
    n, v = np.array([0.6, 0.0, -0.8]), np.array([0.5, 0.2, -1.0])
    f = element_force(n, v, 0.02, 1e-4, 1e6, False)
    m = np.array([-1.0, 1.0, 1.0])
    g = element_force(n * m, v * m, 0.02, 1e-4, 1e6, False)
    np.testing.assert_allclose(g, f * m, atol=1e-12)


def test_only_the_leading_side_resists_and_the_force_opposes_the_motion():
    n = np.array([1.0, 0.0, 0.0])
    assert np.all(element_force(n, np.array([-1.0, 0.0, 0.0]), 0.02, 1e-4, 1e6, False) == 0)
    f = element_force(n, np.array([1.0, 0.0, 0.0]), 0.02, 1e-4, 1e6, False)
    assert f[0] < 0
    assert np.all(element_force(n, n, -0.01, 1e-4, 1e6, False) == 0)  # above the surface


@pytest.mark.parametrize("gtype, size, area", [
    (mujoco.mjtGeom.mjGEOM_SPHERE, [0.01, 0, 0], 4 * math.pi * 0.01**2),
    (mujoco.mjtGeom.mjGEOM_CAPSULE, [0.006, 0.012, 0], 4 * math.pi * 0.006**2 + 2 * math.pi * 0.006 * 0.024),
    (mujoco.mjtGeom.mjGEOM_CYLINDER, [0.03, 0.01, 0], 2 * math.pi * 0.03**2 + 2 * math.pi * 0.03 * 0.02),
    (mujoco.mjtGeom.mjGEOM_BOX, [0.005, 0.007, 0.006], 8 * (0.005 * 0.007 + 0.007 * 0.006 + 0.005 * 0.006)),
])
def test_surface_elements_cover_each_geom_with_unit_outward_normals(gtype, size, area):
    p, n, a = geom_elements(gtype, np.array(size, float))
    assert a.sum() == pytest.approx(area, rel=1e-9)
    np.testing.assert_allclose(np.linalg.norm(n, axis=1), 1.0, atol=1e-12)
    assert np.all(np.einsum("ij,ij->i", p, n) > 0)  # outward from the geom's centre


# ---------------------------------------------------------------- RFT on the gripper
@pytest.fixture(scope="module")
def rft_bench():
    from sinkenv.bench.simulation import GripperBench
    from sinkenv.bench.load_law import FastEntry
    from sinkenv.terramechanics.rft_ground import RFTGround

    ground = RFTGround()
    bench = GripperBench(0.0, ground=ground)
    result = bench.run_fast(FastEntry(bench.law(peak=40.0)).compressed(4.0), record_dt=0.0025)
    return bench, ground, result


def test_rft_foot_comes_to_rest_under_a_constant_load_and_does_not_creep(rft_bench):
    bench, ground, result = rft_bench
    z0 = bench.palm_z
    bench.advance(lambda t: -40.0, bench.data.time + 0.3)
    assert abs(bench.palm_z - z0) < 1e-5  # 0.01 mm in 0.3 s
    assert 0.002 < result.sinkage_m < 0.02
    assert ground.elastic_now < 2e-4  # the regularisation's own give: below 0.2 mm at rest


def test_rft_writes_only_the_gripper_bodies_and_switches_the_floor_off(rft_bench):
    bench, ground, _ = rft_bench
    m, d = bench.model, bench.data
    others = np.setdiff1d(np.arange(m.nbody), ground.bodies)
    assert np.all(d.xfrc_applied[others] == 0)
    assert abs(d.xfrc_applied[ground.bodies, 2].sum()) > 30.0  # the sand carries the load
    floor = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "floor")
    assert m.geom_contype[floor] == 0 and m.geom_conaffinity[floor] == 0


def test_fit_models_refuses_a_campaign_without_the_case_it_fits_to(tmp_path):
    import json

    from sinkenv.bench.cheap_models import fit_models

    path = tmp_path / "campaign.json"
    path.write_text(json.dumps({"cases": [{"slope_deg": 25.0, "entry": "slow", "soil": "toyoura",
                                           "backend": "dem", "gravity": 9.81}]}))
    with pytest.raises(ValueError, match="holds no DEM 0-degree slow Toyoura case"):
        fit_models(dem_json=path, only="bekker")
    with pytest.raises(ValueError, match="only must be"):
        fit_models(only="chart")
    with pytest.raises(ValueError, match="target 'campaign' needs the campaign table"):
        fit_models(only="rft", target="campaign")


def test_rft_fitted_to_the_campaign_hits_the_campaigns_flat_point_not_the_bench(monkeypatch):
    import sinkenv.bench.cases as cases
    from sinkenv.bench.cheap_models import calibrate_rft

    # a stand-in RFT run, linear in xi, so the fit's target is all that is tested here
    class Run:
        def __init__(self, **kw):
            self.xi = kw["rft_xi"]

        def run(self):
            return type("R", (), {"sinkage_m": 1e-3 * (30.0 - 30.0 * self.xi)})()

    monkeypatch.setattr(cases, "BenchCase", Run)
    out = calibrate_rft(campaign={"sinkage_mm": 11.5, "n_beds": 3})
    assert out["sinkage_mm"] == pytest.approx(11.5, abs=0.05) and out["target"] == "campaign"
    assert "no bench point" in out["fitted"]["xi"]
    assert calibrate_rft()["sinkage_mm"] == pytest.approx(12.98, abs=0.05)


def test_a_soil_fitted_to_its_own_campaign_case_keeps_its_own_rft_xi(monkeypatch, tmp_path):
    import sinkenv.bench.cases as cases
    from sinkenv.bench.cheap_models import calibrate_rft
    from sinkenv.terramechanics import fitted
    from sinkenv.terramechanics.rft_ground import calibrated_xi, soil_factor

    class Run:  # a stand-in RFT run: the regolith resists more than Toyoura at one xi
        def __init__(self, **kw):
            self.xi, self.soil = kw["rft_xi"], kw["soil"]

        def run(self):
            scale = 10.0 if self.soil == "regolith" else 30.0
            return type("R", (), {"sinkage_m": 1e-3 * scale / self.xi})()

    monkeypatch.setattr(cases, "BenchCase", Run)
    own = calibrate_rft(campaign={"soil": "regolith", "sinkage_mm": 7.0, "n_beds": 3},
                        soil="regolith")
    assert own["soil"] == "regolith" and own["sinkage_mm"] == pytest.approx(7.0, abs=0.05)
    with pytest.raises(ValueError, match="no bench point"):
        calibrate_rft(soil="regolith")
    with pytest.raises(ValueError, match="not soil"):
        calibrate_rft(campaign={"soil": "toyoura", "sinkage_mm": 7.0}, soil="regolith")
    table = tmp_path / "fast_backends.json"
    monkeypatch.setattr(fitted, "fast_backends_path", lambda: table)
    try:
        table.write_text(json.dumps({"rft": {"xi": 0.6, "soils": {"regolith": own}}}))
        fitted.load_fast_backends.cache_clear()
        assert calibrated_xi("regolith") == own["xi"] and calibrated_xi("toyoura") == 0.6
        table.write_text(json.dumps({"rft": {"xi": 0.6}}))  # no own fit: the prediction
        fitted.load_fast_backends.cache_clear()
        assert calibrated_xi("regolith") == pytest.approx(0.6 * soil_factor("regolith"))
    finally:
        fitted.load_fast_backends.cache_clear()


def test_a_dem_footstep_is_kept_on_disk_and_read_back_on_its_bed(monkeypatch, tmp_path):
    # a long DEM-truth evaluation resumes: the same footstep on the same code is not rerun
    import sinkenv.bench as bench
    from sinkenv.backends import BenchFootstep, footstep_model
    from sinkenv.errors import SlopeFailure

    runs = []

    class Case:  # a stand-in bench case: records its bed, sinks 1 mm per 10 N, fails past 40 deg
        def __init__(self, **kw):
            self.kw = kw

        def run(self):
            runs.append((self.kw["peak_load"], self.kw["slope_deg"], self.kw["dem"].seeds))
            if self.kw["slope_deg"] > 40.0:
                raise SlopeFailure("flows")
            return type("R", (), {"sinkage_m": 1e-4 * self.kw["peak_load"]})()

    monkeypatch.setattr(bench, "BenchCase", Case)
    monkeypatch.setenv("SINKENV_CACHE_DIR", str(tmp_path))
    step = BenchFootstep("dem", "toyoura", bed_seed=10)
    first = step.footstep(60.0, 10.0)
    again = step.footstep(60.0, 10.0)
    assert runs == [(60.0, 10.0, (10,))] and again.sinkage_m == first.sinkage_m == 6e-3
    assert again.wall_s == 0.0 and len(list((tmp_path / "footsteps").glob("dem_*.json"))) == 1
    assert step.footstep(60.0, 42.0).failed and step.footstep(60.0, 42.0).failed
    assert len(runs) == 2  # the failure is kept too
    BenchFootstep("dem", "toyoura", bed_seed=11).footstep(60.0, 10.0)  # another bed: run
    assert runs[-1] == (60.0, 10.0, (11,))
    BenchFootstep("rft", "toyoura").footstep(60.0, 10.0)
    BenchFootstep("rft", "toyoura").footstep(60.0, 10.0)  # seconds a footstep: not kept
    assert len(runs) == 5
    with pytest.raises(ValueError, match="bed_seed is the dem backend's bed"):
        footstep_model("rft", "toyoura", bed_seed=3)
    with pytest.raises(ValueError, match=r"bed_seed must be an integer in \[0, 2\*\*31\)"):
        footstep_model("dem", "toyoura", bed_seed=-1)
