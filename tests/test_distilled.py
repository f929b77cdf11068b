"""The distilled model: monotone in load, smooth in slope, scaled in gravity, honest about its
domain and its error. Checked on a synthetic campaign whose truth is known."""
from __future__ import annotations

import json
import math
import warnings
from pathlib import Path

import numpy as np
import pytest

from sinkenv.distilled import (DistilledSinkage, EnsembleCurve, ensemble_curves, fit,
                               leave_one_slope_out, peak_load, pool_adjacent_violators,
                               target_score, MODEL_CLASSES, SAME_AS_BOUND)

F0 = 5.0 / 66.0  # the preload as a fraction of the peak: zero sinkage there


def truth_mm(f_star, slope, g=9.81, entry="slow"):
    """A smooth campaign: deeper on slopes and (a little) under weaker gravity and fast entry."""
    a = 12.0 * (1.0 + (slope / 28.0) ** 2) * (1.0 + 0.08 * math.log(9.81 / g))
    a *= 1.05 if entry == "fast" else 1.0
    x = np.clip((np.asarray(f_star) - F0) / (1.0 - F0), 0.0, None)
    return a * x**0.9


def campaign(noise=0.02, seed=0, failed_from=None, soils=(("toyoura", (9.81,)),
                                                         ("regolith", (1.62, 3.71, 9.81))),
             ci_rel=0.05):
    rng = np.random.default_rng(seed)
    f = np.linspace(F0, 1.5, 30)
    out = []
    for soil, gs in soils:
        for g in gs:
            for entry in ("slow", "fast"):
                for slope in range(0, 40, 5):
                    if failed_from is not None and slope >= failed_from:
                        out.append(EnsembleCurve(soil, g, entry, float(slope), [], [], [], 0,
                                                 failed=True))
                        continue
                    z = truth_mm(f, slope, g, entry) * (1 + noise * rng.standard_normal())
                    out.append(EnsembleCurve(soil, g, entry, float(slope), f.tolist(),
                                             z.tolist(), (ci_rel * z + 0.1).tolist(), 3))
    return out


@pytest.fixture(scope="module")
def model():
    return fit(campaign(), "table")


def test_pool_adjacent_violators_gives_the_closest_nondecreasing_sequence():
    assert pool_adjacent_violators([1, 3, 2, 4]).tolist() == [1, 2.5, 2.5, 4]
    assert pool_adjacent_violators([3, 2, 1]).tolist() == [2, 2, 2]


def test_the_sinkage_grows_with_load_everywhere(model):
    for slope in np.arange(0, 35.1, 2.5):
        for g in (1.62, 2.5, 3.71, 9.81):
            z = [model.sinkage(f, slope, g, 0.3, "regolith")[0]
                 for f in np.linspace(peak_load(g) * 0.1, peak_load(g) * 1.5, 50)]
            assert np.all(np.diff(z) >= -1e-15), (slope, g)


def test_the_sinkage_is_smooth_in_slope(model):
    zs = np.array([model.sinkage(66.0, s, 9.81, 0.0, "toyoura")[0]
                   for s in np.arange(0, 35.01, 0.25)])
    steps = np.abs(np.diff(zs))
    assert steps.max() < 5 * np.median(steps) + 1e-6  # no jump at a campaign slope


def test_it_answers_what_the_campaign_answers_at_its_own_slopes(model):
    for slope in (0, 15, 30):
        z, u, failed = model.sinkage(66.0, slope, 9.81, 0.0, "toyoura")
        assert not failed
        assert 1e3 * z == pytest.approx(truth_mm(1.0, slope), rel=0.05)
        assert u > 0


def test_it_says_which_soils_and_gravities_the_campaign_holds(model):
    assert model.soils == ["regolith", "toyoura"]
    assert model.gravities("regolith", "fast") == [1.62, 3.71, 9.81]
    assert model.gravities("toyoura") == [9.81]
    assert model.gravities("sand") == []


def test_a_gravity_between_the_campaigns_interpolates_in_log_g(model):
    g = math.sqrt(1.62 * 3.71)
    z = 1e3 * model.sinkage(peak_load(g), 12.0, g, 0.0, "regolith")[0]
    lo = 1e3 * model.sinkage(peak_load(3.71), 12.0, 3.71, 0.0, "regolith")[0]
    hi = 1e3 * model.sinkage(peak_load(1.62), 12.0, 1.62, 0.0, "regolith")[0]
    assert min(lo, hi) <= z <= max(lo, hi)
    assert z == pytest.approx(truth_mm(1.0, 12.0, g), rel=0.06)


def test_a_row_of_slopes_answers_what_each_lookup_answers(model):
    # the env's per-candidate nominal sinkage: several slopes at one load and gravity at once
    slopes = [0.0, 3.3, 12.0, 29.9, 35.0]
    for soil, g in (("toyoura", 9.81), ("regolith", 9.81), ("regolith", 2.5)):
        row = model.slow_row_mm(40.0 * g / 9.81, slopes, g, soil)
        one = [1e3 * model.sinkage(40.0 * g / 9.81, x, g, 0.0, soil)[0] for x in slopes]
        assert row == pytest.approx(one, rel=1e-12)
    failing = fit(campaign(failed_from=30), "table")
    row = failing.slow_row_mm(40.0, [10.0, 27.0, 33.0], 9.81, "toyoura")
    assert row[0] < row[1] < math.inf and row[2] == math.inf  # fails from 27.5 deg on
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the lookup warns between 25 and 27.5 deg; the row does not
        assert row[1] == pytest.approx(1e3 * failing.sinkage(40.0, 27.0, 9.81, 0.0, "toyoura")[0])


def test_an_entry_speed_between_slow_and_fast_lies_between_them(model):
    slow, fast = (model.sinkage(50.0, 20.0, 9.81, s, "toyoura")[0] for s in (0.0, 1.0))
    mid = model.sinkage(50.0, 20.0, 9.81, 0.5, "toyoura")[0]
    assert mid == pytest.approx(0.5 * (slow + fast))


def test_leave_one_slope_out_measures_the_interpolation_and_covers_it():
    cv = leave_one_slope_out(campaign(), "table")
    assert cv["mean_abs_percent"] < 5.0 and cv["max_abs_percent"] < 10.0
    assert cv["coverage"] >= 0.9
    assert {r["slope_deg"] for r in cv["held_out"]} == {5.0, 10.0, 15.0, 20.0, 25.0, 30.0}


def test_the_classes_are_compared_by_the_same_cross_validation():
    # curves that start at the preload are no power law of the load: the power class is
    # biased there, and the cross-validation shows it
    data = campaign(soils=(("toyoura", (9.81,)),))
    table, power = (leave_one_slope_out(data, c) for c in ("table", "power"))
    assert table["mean_abs_percent"] < power["mean_abs_percent"]
    assert power["n_points"] == table["n_points"] > 0


def _noisy_campaign_misses(classes, seeds=range(6)):
    """Per class, the mean relative miss at 66 N of the model fitted to each of six noisy
    campaigns (each slope's ensemble mean off the smooth truth by 6 %, three beds' scatter,
    its CI saying so: t(2) x 6 %) against the truth; and the fitted models."""
    truth = truth_mm(1.0, np.arange(0, 35.1, 5.0))
    miss, models = {mc: [] for mc in classes}, {mc: [] for mc in classes}
    for seed in seeds:
        data = campaign(noise=0.06, seed=seed, soils=(("toyoura", (9.81,)),),
                        ci_rel=4.3 * 0.06)
        for mc in classes:
            model = fit(data, mc)
            got = [1e3 * model.sinkage(66.0, s, soil="toyoura")[0] for s in range(0, 36, 5)]
            miss[mc].append(np.abs(np.array(got) / truth - 1).mean())
            models[mc].append(model)
    return {mc: float(np.mean(v)) for mc, v in miss.items()}, models


def test_the_smoother_lies_nearer_the_truth_than_the_noisy_means_it_was_fitted_to():
    # the interpolant passes every noisy mean, the smoother nearer the trend (over six
    # campaigns: one campaign's noise can favour either)
    miss, _ = _noisy_campaign_misses(("table", "smooth"))
    assert miss["smooth"] < 0.8 * miss["table"]


def test_the_even_class_is_flat_at_zero_slope_and_nearer_a_noisy_campaigns_truth():
    # the sinkage is an even function of the slope (the gripper and bed are mirror-symmetric):
    # the even class is flat at 0 deg by construction, and over six noisy campaigns it lies
    # nearer the smooth truth than the interpolant through the noisy means
    miss, models = _noisy_campaign_misses(("table", "even"))
    assert miss["even"] < 0.8 * miss["table"]
    for even in models["even"]:
        z0, z1 = (even.sinkage(66.0, s, soil="toyoura")[0] for s in (0.0, 1.0))
        assert abs(z1 / z0 - 1) < 2e-3  # flat: a 1-degree tilt moves it by < 0.2 %


def test_the_cross_validation_scores_the_envs_loads_only():
    cv = leave_one_slope_out(campaign(soils=(("toyoura", (9.81,)),)), "table")
    assert cv["f_star_range"] == [0.5, 1.5]
    wide = leave_one_slope_out(campaign(soils=(("toyoura", (9.81,)),)), "table", (0.0, 9.0))
    assert wide["n_points"] > cv["n_points"] > 0


def test_auto_keeps_the_class_nearest_both_targets():
    # a low mean miss does not excuse a max miss past its target
    assert target_score({"mean_abs_percent": 2.0, "max_abs_percent": 20.0}) == 2.0
    assert target_score({"mean_abs_percent": 4.0, "max_abs_percent": 9.0}) == 0.9


def test_slope_failure_comes_from_the_campaign():
    m = fit(campaign(failed_from=35, soils=(("toyoura", (9.81,)),)))
    with pytest.warns(UserWarning, match="past the campaign's last standing slope 30 deg"):
        z32, _, failed = m.sinkage(66.0, 32.0, soil="toyoura")  # standing, not measured
    assert failed is False and z32 == m.sinkage(66.0, 30.0, soil="toyoura")[0]
    assert m.sinkage(66.0, 33.0, soil="toyoura")[2] is True  # past the midpoint 32.5
    assert m.sinkage(66.0, 40.0, soil="toyoura")[2] is True
    # a caller that checked its range once (the env) asks quietly, and is told once
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert m.sinkage(66.0, 32.0, soil="toyoura", check=False)[0] == z32
    with pytest.warns(UserWarning, match=r"slope_range \(0, 40\) reaches past .* 30 deg"):
        m.check_domain("toyoura", [9.81], (0, 40), (60.0, 70.0), (0.0, 0.0))


def test_outside_the_domain_it_warns_near_a_bound_and_refuses_beyond(model):
    with pytest.warns(UserWarning, match="past the campaign's bound 35"):
        model.sinkage(66.0, 37.0, soil="toyoura")
    with pytest.raises(ValueError, match=r"slope_deg = 45 deg is outside .* \(bound 35 deg\)"):
        model.sinkage(66.0, 45.0, soil="toyoura")
    with pytest.raises(ValueError, match=r"gravity = 1.62 m/s\^2 is outside .*bound 9.81"):
        model.sinkage(10.0, 0.0, 1.62, soil="toyoura")  # Toyoura was run on Earth only
    with pytest.warns(UserWarning, match="past the campaign's bound 1.62"):
        model.sinkage(10.0, 0.0, 1.2, soil="regolith")
    with pytest.raises(ValueError, match="load / planet's bench peak"):
        model.sinkage(200.0, 0.0, soil="toyoura")
    with pytest.raises(ValueError, match="soil must be one of the campaign's"):
        model.sinkage(66.0, 0.0, soil="basalt")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        model.sinkage(66.0, 35.0, soil="toyoura")  # on the bound: no warning
        # past it by less than the curves' own sampling (a fast row's first load is 5.00013 N
        # for the 5 N preload): the bound itself
        model.sinkage(66.0, 35.0 * (1 + 0.5 * SAME_AS_BOUND), soil="toyoura")


def test_the_model_saves_and_loads_to_the_same_numbers(model, tmp_path):
    path = model.save(tmp_path / "m.json")
    again = DistilledSinkage.load(path)
    for args in ((66.0, 17.0, 9.81, 0.2, "toyoura"), (8.0, 3.0, 2.0, 1.0, "regolith")):
        assert again.sinkage(*args) == model.sinkage(*args)


def test_campaign_rows_become_ensemble_curves_with_their_ci_over_beds():
    def row(seed, x, scale, status="ok"):
        f = [5.0, 30.0, 66.0]
        return {"status": status, "soil": "toyoura", "gravity": "earth", "entry": "slow",
                "slope_deg": "10.0", "seed": str(seed), "footprint_mm": str(x),
                "curve": "" if status == "error" else  # a blow-up that kept no curve
                json.dumps({"load_N": f, "sinkage_mm": [0.0, 5 * scale, 10 * scale]})}

    rows = [row(0, -30, 1.0), row(0, 30, 1.2), row(1, 0, 0.9), row(1, 30, 1.1),
            row(2, 0, 0.0, "error")]
    (c,) = ensemble_curves(rows, n_load=3)
    beds = np.array([1.1, 1.0]) * 10.0  # bed means at 66 N
    assert c.n_beds == 2 and c.mean_mm[-1] == pytest.approx(beds.mean())
    from sinkenv.stats import mean_ci

    assert c.ci_mm[-1] == pytest.approx(mean_ci(beds)[1])
    assert c.f_star[0] == pytest.approx(5.0 / 66.0) and c.f_star[-1] == pytest.approx(1.0)


def _sweep_csv(path, version="v1", slopes=range(0, 40, 5)):
    """A campaign table as ``sinkenv sweep`` writes it: Toyoura, Earth, slow; 3 beds x 2
    footprints a slope, each row a curve of the synthetic truth with a bed and footprint scatter."""
    from sinkenv.campaign_table import write_results

    rng = np.random.default_rng(1)
    loads = np.linspace(5.0, 99.0, 20)
    rows = []
    for slope in slopes:
        for seed in range(3):
            bed = 1 + 0.03 * rng.standard_normal()
            for x in (-30, 30):
                z = truth_mm(loads / 66.0, slope) * bed * (1 + 0.02 * rng.standard_normal())
                rows.append(_table_row("toyoura", slope, seed, x, loads, z, version))
    write_results(path, rows)
    return path


def _table_row(soil, slope, seed, x, loads, z, version, **extra):
    """One finished slow-entry Earth row of a campaign table, as ``sinkenv sweep`` writes it."""
    from sinkenv.campaign_table import COLUMNS

    row = dict.fromkeys(COLUMNS, "")
    row.update(key=f"dem|{soil}|earth|{slope:g}|slow|4|{seed}|x{x}|peak1.5", backend="dem",
               slope_deg=str(float(slope)), entry="slow", soil=soil, gravity="earth",
               radius_mm="4.0", seed=str(seed), footprint_mm=str(float(x)), peak_load_N="99.0",
               status="ok", sinkage_mm=str(float(z[-1])), wall_s="60.0",
               curve=json.dumps({"load_N": list(map(float, loads)), "sinkage_mm": list(map(float, z))}),
               worker="test:1", finished_at="2026-12-18T01:00:00", code_version=version, **extra)
    return row


def test_the_band_pools_the_bed_scatter_of_the_sheets_slopes(tmp_path):
    # three beds a slope give each case's own CI t(2) = 4.30; pooled over the sheet's 8 slopes
    # the bed means' relative scatter has 16 degrees of freedom: t(16) s m / sqrt(3), where
    # s^2 is the mean of the cases' relative bed-mean variances (equal bed counts)
    from scipy import stats as st

    from sinkenv.campaign_table import read_results

    rows = read_results(_sweep_csv(tmp_path / "campaign.csv"))
    curves = ensemble_curves(rows)
    model = fit(curves, "table")
    sheet = model.sheets["toyoura|slow|9.81"]
    assert sheet.ci_pooled_df == 16
    rel_var, means = [], {}
    for slope in range(0, 40, 5):
        beds = [np.mean([float(r["sinkage_mm"]) for r in rows  # the rows end at 99 N
                         if float(r["slope_deg"]) == slope and r["seed"] == str(b)])
                for b in range(3)]
        rel_var.append(np.var(beds, ddof=1) / np.mean(beds) ** 2)
        means[slope] = np.mean(beds)
    t_s = st.t.ppf(0.975, 16) * np.sqrt(np.mean(rel_var))
    for slope, m in means.items():
        i = sheet.slopes.index(float(slope))
        assert sheet.f_star[-1] == pytest.approx(99.0 / 66.0)
        assert sheet.ci_mm[i][-1] == pytest.approx(t_s * m / np.sqrt(3), rel=1e-9)
        own = next(c for c in curves if c.slope_deg == slope).ci_mm[-1]
        assert own == pytest.approx(st.t.ppf(0.975, 2) / np.sqrt(3) * np.sqrt(
            rel_var[slope // 5]) * m, rel=1e-9)  # the case's own CI: the same scatter, t(2)


def test_a_campaign_of_one_bed_a_case_keeps_no_band_of_its_beds():
    one_bed = [EnsembleCurve("toyoura", 9.81, "slow", float(s), [F0, 1.0], [0.0, 10.0 + s],
                             [math.nan, math.nan], 1, sd_mm=[math.nan] * 2, beds_at=[1, 1])
               for s in range(0, 40, 5)]
    sheet = fit(one_bed, "table", relative_error=0.1).sheets["toyoura|slow|9.81"]
    assert sheet.ci_pooled_df is None and np.all(np.asarray(sheet.ci_mm) == 0.0)


def test_distill_fits_a_campaign_table_and_the_backend_answers_from_it(tmp_path, capsys):
    from sinkenv.backends import DistilledFootstep
    from sinkenv.cli import main

    csv_path = _sweep_csv(tmp_path / "campaign.csv")
    out = tmp_path / "distilled.json"
    assert main(["distill", "--sweep", str(csv_path), "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "leave-one-slope-out against the DEM" in printed and "kept" in printed
    doc = json.loads(out.read_text())
    assert doc["provenance"]["code_version"] == "v1" and doc["provenance"]["rows"] == 48
    assert set(doc["provenance"]["cross_validation"]) == set(MODEL_CLASSES)
    held = doc["provenance"]["held_out"]  # the kept class's misses, slope by slope, as printed
    assert held and {h["slope_deg"] for h in held} <= {5.0, 10.0, 15.0, 20.0, 25.0, 30.0}
    for h in held:
        assert f"{h['slope_deg']:4g} deg: {h['mean_abs_percent']:.1f} / " in printed
    step = DistilledFootstep("toyoura", path=out).footstep(66.0, 12.0, 9.81, speed=0.0)
    assert not step.failed and step.uncertainty_m > 0.0
    assert 1e3 * step.sinkage_m == pytest.approx(truth_mm(1.0, 12.0), rel=0.06)


def test_distill_takes_the_entries_it_is_given_and_names_a_bad_one(tmp_path):
    from sinkenv.distilled import distill

    csv_path = _sweep_csv(tmp_path / "campaign.csv")
    out = distill([csv_path], "table", tmp_path / "d.json", entries=["slow"])
    assert json.loads(Path(out["path"]).read_text())["provenance"]["entries"] == ["slow"]
    with pytest.raises(ValueError, match="no rows of the entries"):
        distill([csv_path], "table", tmp_path / "d.json", entries=["fast"])
    with pytest.raises(ValueError, match=r"entries must be a non-empty subset of \('slow', 'fast'\)"):
        distill([csv_path], "table", tmp_path / "d.json", entries=["medium"])


def test_distill_refuses_tables_of_two_code_versions_and_a_missing_model_names_the_command(tmp_path):
    from sinkenv.distilled import distill, load_distilled

    a = _sweep_csv(tmp_path / "a.csv", "v1")
    b = _sweep_csv(tmp_path / "b.csv", "v2")
    with pytest.raises(ValueError, match="code versions"):
        distill([a, b], out=tmp_path / "m.json")
    with pytest.raises(FileNotFoundError, match="sinkenv distill"):
        load_distilled(tmp_path / "none.json")


@pytest.fixture
def model_on_disk(tmp_path, monkeypatch):
    """A model distilled from :func:`_sweep_csv`'s table, where the package looks for its
    fitted model; the footstep backends' cache cleared around it."""
    import sinkenv.backends as backends
    import sinkenv.distilled as distilled

    model = tmp_path / "distilled.json"
    distilled.distill([_sweep_csv(tmp_path / "campaign.csv")], out=model)
    monkeypatch.setattr(distilled, "distilled_path", lambda: model)
    backends._footstep_model.cache_clear()
    yield model
    backends._footstep_model.cache_clear()


def test_the_env_steps_on_the_distilled_backend_and_reports_its_uncertainty(model_on_disk):
    from sinkenv.envs.gripper_sinkage import GripperSinkageEnv

    env = GripperSinkageEnv(backend="distilled", soil="toyoura", gravity="earth",
                            slope_range=(0, 30), load_jitter=0.0, step_speed_range=(0, 0))
    env.reset(seed=0)
    _, _, _, _, info = env.step(env.action_for(0, 10.0, 0.0))
    assert info["backend"] == "distilled" and not info["failed"]
    assert 0.0 < info["sinkage_uncertainty_mm"] < 0.5 * info["sinkage_mm"]
    # a use that would leave the campaign is refused when the env is made, naming why
    kw = dict(backend="distilled", soil="toyoura", gravity="earth", slope_range=(0, 30),
              step_speed_range=(0, 0))
    for bad, match in (({"step_speed_range": (0, 1)}, r"step_speed_range must be \(0, 0\)"),
                       ({"slope_range": (0, 40)}, r"slope_range must lie within .* \[0, 35\]"),
                       ({"soil": "random"}, "soil must be one of the distilled model's"),
                       ({"gravity": "moon"}, "gravity 1.62 m/s\\^2 is outside"),
                       ({"load_jitter": 0.5, "robot_mass": 40.0}, "the foot load .* is outside")):
        with pytest.raises(ValueError, match=match):
            GripperSinkageEnv(**{**kw, **bad})


def test_the_nominal_sinkage_can_be_the_distilled_model_on_any_backend(model_on_disk):
    # an agent trained on the distilled model keeps its soil-ratio input when it is scored on
    # another backend: the nominal model is an argument of its own
    from sinkenv.envs.gripper_sinkage import GripperSinkageEnv

    kw = dict(soil="toyoura", gravity="earth", slope_range=(0, 30), load_jitter=0.0,
              step_speed_range=(0, 0), sinkage_noise=0.0)
    same = GripperSinkageEnv(backend="distilled", nominal="distilled", **kw)
    same.reset(seed=0)
    u = same.unwrapped
    assert u.nominal_sinkage_mm(0, 0.0) == u.oracle_sinkage_mm(0, 0.0) == \
        u.model_sinkage_mm(0, 0.0, "toyoura")
    obs, *_ = same.step(same.action_for(0, 10.0, 0.0))
    assert obs[-2] == pytest.approx(1.0)  # measured over nominal: the same model, no scatter
    other = GripperSinkageEnv(backend="bekker", nominal="distilled", **kw)
    other.reset(seed=0)
    zb, zd = other.unwrapped.oracle_sinkage_mm(0, 0.0), other.unwrapped.nominal_sinkage_mm(0, 0.0)
    obs, *_ = other.step(other.action_for(0, 10.0, 0.0))
    assert zb != zd and obs[-2] == pytest.approx(zb / zd, rel=1e-5)
    with pytest.raises(ValueError, match="soil must be one of the campaign's"):
        other.unwrapped.model_sinkage_mm(0, 0.0, "regolith")  # this campaign holds Toyoura only
    with pytest.raises(ValueError, match=r"nominal must be one of \('bekker', 'distilled'\)"):
        GripperSinkageEnv(nominal="rft", **kw)


def test_bekker_fits_a_campaign_table_with_no_bench_point(tmp_path):
    # the 0-degree ensemble of a per-footprint table, both n and k_phi' from the DEM curve
    from sinkenv.bench.cheap_models import campaign_case, fit_bekker
    from sinkenv.campaign_table import read_results
    from sinkenv.terramechanics.bekker import BekkerModel

    rows = read_results(_sweep_csv(tmp_path / "c.csv"))
    for r in rows:
        r["packing_bulk"] = "0.52"
    case = campaign_case(rows)
    assert case["n_beds"] == 3 and case["rows"] == 6 and case["footprint_offsets_mm"] == [-30.0, 30.0]
    assert case["sinkage_mm"] == pytest.approx(truth_mm(1.0, 0.0), rel=0.05)
    entry = fit_bekker(case, target="campaign")
    assert entry["target"] == "campaign" and "no bench point" in entry["fitted"]["k_phi"]
    t = entry["toyoura"]
    model = BekkerModel(n=t["n"], k_phi=t["k_phi"], density=t["density"],
                        friction_angle_deg=t["friction_angle_deg"])
    assert 1e3 * model.sinkage(66.0) == pytest.approx(case["sinkage_mm"], rel=0.05)
    bench_fit = fit_bekker(case, target="bench")  # the same curve's shape, k_phi' to 12.98 mm
    assert bench_fit["toyoura"]["n"] == t["n"] and bench_fit["toyoura"]["k_phi"] != t["k_phi"]


def _regolith_flat_csv(path, version="v1", n=1.4, k=7.7e3):
    """A regolith tranche's 0-degree slow rows (Earth): a Reece curve of its own ``n`` and load
    scale ``k`` (N; 7 mm at 66 N), the beds 1 % apart."""
    from sinkenv.campaign_table import write_results
    from sinkenv.constants import GRIPPER_DIAMETER as b

    loads = np.linspace(5.0, 99.0, 20)
    rows = []
    for seed in range(3):
        z = 1e3 * b * ((loads / k) ** (1 / n) - (5.0 / k) ** (1 / n)) * (1 + 0.01 * (seed - 1))
        rows.append(_table_row("regolith", 0, seed, 0, loads, z, version, packing_bulk="0.55"))
    write_results(path, rows)
    return path


def test_a_soil_with_its_own_flat_campaign_case_gets_its_own_bekker_fit(tmp_path, monkeypatch):
    # the regolith's tranche replaces the prediction from Toyoura's fit (Vesic's ratio)
    from sinkenv.bench import cheap_models
    from sinkenv.campaign_table import read_campaign, write_results
    from sinkenv.terramechanics import fitted
    from sinkenv.terramechanics.bekker import BekkerModel

    toy = tmp_path / "toyoura.csv"
    rows = read_results_with_packing(_sweep_csv(toy))
    write_results(toy, rows)
    reg = _regolith_flat_csv(tmp_path / "regolith.csv")
    table = tmp_path / "fast_backends.json"
    table.write_text(json.dumps({"rft": {"xi": 0.6}}))
    monkeypatch.setattr(cheap_models, "fast_backends_path", lambda: table)
    monkeypatch.setattr(fitted, "fast_backends_path", lambda: table)
    fitted.load_fast_backends.cache_clear()
    try:
        entry = cheap_models.fit_models(sweep=[toy, reg], only="bekker", target="campaign")["bekker"]
        case = cheap_models.campaign_case(read_campaign([reg])[0], "regolith")
        r = entry["regolith"]
        assert r["n"] == pytest.approx(1.4, abs=0.01) and r["n"] != entry["toyoura"]["n"]
        assert "own DEM campaign" in r["fitted"] and r["vesic_prediction_k_phi"] != r["k_phi"]
        model = BekkerModel.calibrated("regolith")  # read back from the table just written
        assert model.n == r["n"]
        assert 1e3 * model.sinkage(66.0) == pytest.approx(case["sinkage_mm"], rel=0.01)
        # one table alone: the regolith stays a prediction from Toyoura's n
        alone = cheap_models.fit_models(sweep=toy, only="bekker", target="campaign")["bekker"]
        assert "n" not in alone["regolith"] and "Vesic" in alone["regolith"]["note"]
        with pytest.raises(ValueError, match="target 'campaign' only"):
            cheap_models.fit_bekker(cheap_models.campaign_case(rows), target="bench",
                                    own={"regolith": case})
    finally:
        fitted.load_fast_backends.cache_clear()


def read_results_with_packing(path):
    from sinkenv.campaign_table import read_results

    rows = read_results(path)
    for r in rows:
        r["packing_bulk"] = "0.52"
    return rows


def test_a_model_of_one_entry_refuses_the_other_speed_naming_it(tmp_path):
    from sinkenv.distilled import distill, load_distilled

    model = load_distilled(distill([_sweep_csv(tmp_path / "c.csv")], out=tmp_path / "m.json")["path"])
    assert model.sinkage(66.0, 10.0, speed=0.0)[0] > 0.0
    with pytest.raises(ValueError, match="slow entry of toyoura only, so the speed must be 0"):
        model.sinkage(66.0, 10.0, speed=0.5)
    with pytest.raises(ValueError, match="soil must be one of"):
        model.sinkage(66.0, 10.0, soil="regolith")


def test_campaign_cases_read_each_case_at_the_bench_peak_with_its_ci_over_beds(tmp_path):
    from sinkenv.campaign_table import read_results
    from sinkenv.distilled import campaign_cases

    rows = read_results(_sweep_csv(tmp_path / "c.csv", slopes=(0, 10)))
    rows += [dict(rows[0], key="dem|toyoura|earth|40|slow|4|0|x-30|peak1.5", slope_deg="40.0",
                  status="slope_failure", curve="")]
    cases = {c["slope_deg"]: c for c in campaign_cases(rows)}
    assert cases[40.0]["failed"] and "sinkage_mm" not in cases[40.0]
    c = cases[10.0]
    assert c["n_beds"] == 3 and c["sinkage_ci_mm"] > 0.0
    assert c["sinkage_mm"] == pytest.approx(truth_mm(1.0, 10.0), rel=0.06)
    assert len(c["curve"]["sinkage_ci_mm"]) == len(c["curve"]["load_N"])
    assert c["curve"]["load_N"][0] == pytest.approx(5.0) and c["curve"]["load_N"][-1] == pytest.approx(99.0)


def test_sinkenv_bench_answers_every_slope_from_the_distilled_model(model_on_disk, tmp_path,
                                                                     capsys):
    from sinkenv.cli import main

    out = tmp_path / "bench.json"
    assert main(["bench", "--backend", "distilled", "--slopes", "0,10,20,30", "--entry", "slow",
                 "--json", str(out), "--quiet"]) == 0
    cases = json.loads(out.read_text())["cases"]
    assert [c["slope_deg"] for c in cases] == [0.0, 10.0, 20.0, 30.0]
    for c in cases:
        assert c["backend"] == "distilled" and c["peak_load_N"] == pytest.approx(66.0)
        assert c["sinkage_mm"] == pytest.approx(truth_mm(1.0, c["slope_deg"]), rel=0.08)
        assert 0.0 < c["sinkage_ci_mm"] < 0.5 * c["sinkage_mm"]
        assert np.all(np.diff(c["curve"]["sinkage_mm"]) >= 0.0)  # monotone in load
    assert "distilled" in capsys.readouterr().out
    assert main(["bench", "--backend", "distilled", "--seeds", "0,1"]) == 2
    assert "--seeds set the simulation" in capsys.readouterr().err
    assert main(["bench", "--backend", "distilled", "--wrist", "universal"]) == 2
    assert "distilled backend answers for the bench as built" in capsys.readouterr().err


def test_both_env_checkers_pass_on_the_distilled_backend(model_on_disk):
    import warnings

    from gymnasium.utils.env_checker import check_env
    from stable_baselines3.common.env_checker import check_env as sb3_check_env

    from sinkenv.envs.gripper_sinkage import GripperSinkageEnv

    env = GripperSinkageEnv(backend="distilled", soil="toyoura", gravity="earth",
                            slope_range=(0, 35), step_speed_range=(0, 0))
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # a checker's warning fails the test
        check_env(env, skip_render_check=True)  # step determinism: info included
        sb3_check_env(env, warn=True)
