"""``sinkenv chart``: one point per setting, error over the bench's points, resumable."""

from __future__ import annotations

import json

import pytest

import sinkenv.chart as chart
from sinkenv.chart import ChartSetting, run_chart


def test_a_chart_point_scores_every_reference_slope(tmp_path):
    out = run_chart(tmp_path / "c.json", [ChartSetting("bekker", "closed form")], progress=False)
    (p,) = out["points"]
    assert set(p["errors_percent"]) == {"0", "15", "25", "35"}
    assert p["failed_slopes"] == []  # the peak friction angle (40.5 deg) holds 35 deg
    from sinkenv.terramechanics.fitted import load_fast_backends

    if load_fast_backends()["bekker"].get("target", "bench") == "bench":
        assert p["errors_percent"]["0"] == pytest.approx(0.0, abs=1e-6)  # the fitted point
    else:  # fitted to the DEM campaign's flat curve: the bench's flat point is predicted
        assert 0 < p["errors_percent"]["0"] < 10
    assert p["mape_percent"] == pytest.approx(sum(p["errors_percent"].values()) / 4)
    assert p["mape_percent_where_defined"] == pytest.approx(p["mape_percent"])
    assert 0 < p["wall_s_per_step"] < 1.0
    data = json.loads((tmp_path / "c.json").read_text())
    assert {"backend", "setting", "wall_s_per_step", "mape_percent"} <= set(data["points"][0])


def test_a_failed_slope_counts_as_a_full_miss(tmp_path, monkeypatch):
    from dataclasses import replace

    from sinkenv.terramechanics.bekker import BekkerModel

    fitted = BekkerModel.calibrated
    # the slope law's limit at the angle of repose (the choice before 2026-12-17): 35 deg fails
    monkeypatch.setattr(BekkerModel, "calibrated", classmethod(
        lambda cls, soil="toyoura": replace(fitted(soil), friction_angle_deg=34.0)))
    out = run_chart(tmp_path / "c.json", [ChartSetting("bekker", "closed form")], progress=False)
    (p,) = out["points"]
    assert p["failed_slopes"] == [35.0] and p["errors_percent"]["35"] == 100.0
    assert p["mape_percent"] == pytest.approx(sum(p["errors_percent"].values()) / 4)
    assert p["mape_percent_where_defined"] < p["mape_percent"]


def test_a_rerun_resumes_without_running_a_finished_case(tmp_path, monkeypatch):
    path = tmp_path / "c.json"
    first = run_chart(path, [ChartSetting("bekker", "closed form")], progress=False)
    monkeypatch.setattr(chart, "run_point", lambda *a: pytest.fail("a finished case was rerun"))
    again = run_chart(path, [ChartSetting("bekker", "closed form")], progress=False)
    assert again["points"][0]["mape_percent"] == first["points"][0]["mape_percent"]


def test_the_convergence_plot_draws_every_setting_and_names_the_refused_ones(tmp_path):
    from sinkenv.plots import _convergence_label, plot_convergence

    cases = {"baseline": {"sinkage_mm": 11.6, "wall_s": 140.0},
             "radius=0.0033": {"sinkage_mm": 12.1, "wall_s": 257.0},
             "box=(0.36, 0.3)": {"sinkage_mm": 10.5, "wall_s": 99.0},
             "young_scale=0.05": {"error": "DEMBlowUpError: overlap"}}
    out = plot_convergence(cases, tmp_path / "c.png", reference_mm=12.98)
    assert out.is_file() and out.stat().st_size > 10_000
    assert _convergence_label("radius=0.0033") == ("radius", "radius 3.3 mm")
    assert _convergence_label("box=(0.36, 0.3)") == ("box", "box 360 x 300 mm")
    assert _convergence_label("young_scale=0.05") == ("young_scale", "E x0.05")


def test_the_slope_ratio_chart_reaches_the_bench_ratio(tmp_path, monkeypatch):
    from sinkenv import plots

    limits = []
    real_save = plots._save

    def save(fig, path):
        limits.append(fig.axes[0].get_xlim())
        return real_save(fig, path)

    monkeypatch.setattr(plots, "_save", save)
    rows = [("defaults", 0.89, "sinkage"), ("flat punch, 6 grains", 0.82, "pressure")]
    out = plots.plot_slope_ratios(rows, tmp_path / "r.png", bench_ratio=1.71, theory_ratio=0.29)
    assert out.is_file() and out.stat().st_size > 10_000
    assert limits[0][1] >= 1.71  # the bench's ratio is on the chart, not cut off


def test_the_campaign_and_its_distilled_model_join_the_chart(tmp_path, monkeypatch):
    import sinkenv.distilled as distilled
    from sinkenv.campaign_table import read_results
    from sinkenv.reference import bench_sinkage
    from test_distilled import _sweep_csv

    table = _sweep_csv(tmp_path / "campaign.csv")
    model = tmp_path / "distilled.json"
    distilled.distill([table], out=model)
    monkeypatch.setattr(distilled, "distilled_path", lambda: model)
    out = run_chart(tmp_path / "c.json", [ChartSetting("bekker", "closed form")], progress=False,
                    campaign=table)
    bekker, dem, dist = out["points"]
    assert dem["backend"] == "dem" and "3 beds x 2 footprints" in dem["setting"]
    assert dem["wall_s_per_step"] == 60.0  # the rows' median wall time
    cases = {c["slope_deg"]: c for c in distilled.campaign_cases(read_results(table))}
    ref = bench_sinkage()
    assert dem["errors_percent"]["15"] == pytest.approx(
        100 * abs(cases[15.0]["sinkage_mm"] - 1e3 * ref[15.0]) / (1e3 * ref[15.0]))
    assert dist["backend"] == "distilled" and dist["wall_s_per_step"] < 1e-3
    assert set(dist["errors_percent"]) == {"0", "15", "25", "35"}
    assert dist["cv_mean_abs_percent"] is not None and dist["cv_max_abs_percent"] is not None


def test_a_run_of_another_fit_or_code_is_rerun_and_others_kept(tmp_path, monkeypatch):
    path = tmp_path / "c.json"
    settings = [ChartSetting("bekker", "closed form"), ChartSetting("rigid", "no soil")]
    monkeypatch.setattr(chart, "run_bench_point", lambda s, a: {
        "slope_deg": a, "failed": False, "sinkage_mm": 10.0 + a, "wall_s_per_step": 1e-3})
    first = run_chart(path, settings, progress=False)
    assert first["runs"]["bekker|closed form|0"]["stamp"] == chart.stamp_of(settings[0])
    assert "fit" in first["runs"]["bekker|closed form|0"]["stamp"]
    assert "fit" not in first["runs"]["rigid|no soil|0"]["stamp"]
    real = chart.fit_of
    monkeypatch.setattr(chart, "fit_of", lambda b: "another fit" if b == "bekker" else real(b))
    rerun = []
    monkeypatch.setattr(chart, "run_bench_point", lambda s, a: rerun.append(s.backend) or {
        "slope_deg": a, "failed": False, "sinkage_mm": 20.0, "wall_s_per_step": 1e-3})
    again = run_chart(path, settings, progress=False)
    assert rerun == ["bekker"] * 4  # the rigid floor's runs stand
    assert again["runs"]["bekker|closed form|15"]["sinkage_mm"] == 20.0
    assert again["runs"]["bekker|closed form|15"]["stamp"]["fit"] == "another fit"
    # a run without a stamp (the record before stamps: another wrist, another code) is rerun
    data = json.loads(path.read_text())
    del data["runs"]["rigid|no soil|25"]["stamp"]
    path.write_text(json.dumps(data))
    rerun.clear()
    run_chart(path, settings, progress=False)
    assert rerun == ["rigid"]


def test_campaign_points_carry_their_label_and_the_default_chart_runs_no_dem(tmp_path):
    from sinkenv.chart import campaign_point, default_settings, dem_settings

    assert {s.backend for s in default_settings()} == {"bekker", "rft", "rigid"}
    assert all(s.backend == "dem" and s.wrist == "rigid" and s.dem.seeds == (0,)
               for s in dem_settings())
    rows = []
    for slope, z in ((0.0, 13.0), (15.0, 19.0), (25.0, 27.0), (35.0, 37.0)):
        for seed in (0, 1):
            loads = [5.0 + 5 * i for i in range(19)] + [99.0]  # linear in load: read exactly
            curve = json.dumps({"load_N": loads,
                                "sinkage_mm": [(z + seed) * (w - 5) / 61 for w in loads]})
            rows.append({"key": f"k{slope}{seed}", "backend": "dem", "slope_deg": repr(slope),
                         "entry": "slow", "soil": "toyoura", "gravity": "earth",
                         "radius_mm": "4.0", "seed": str(seed), "footprint_mm": "0.0",
                         "status": "ok", "sinkage_mm": repr(z + seed), "wall_s": "500.0",
                         "curve": curve, "packing_bulk": "0.52", "peak_load_N": "99.0"})
    p = campaign_point(rows, "x5")
    assert p["setting"] == "the campaign x5: 2 beds x 1 footprints, to 99 N"
    assert p["sinkage_mm"]["15"] == pytest.approx(19.5) and p["wall_s_per_step"] == 500.0
    # a campaign still running (no 35-deg case yet) is left off the chart, with a warning
    from sinkenv.campaign_table import write_results
    from sinkenv.chart import IncompleteCampaign, run_chart

    partial = [r for r in rows if r["slope_deg"] != "35.0"]
    with pytest.raises(IncompleteCampaign, match=r"\[35\.0\] deg"):
        campaign_point(partial)
    table = tmp_path / "partial.csv"
    write_results(table, partial)
    with pytest.warns(UserWarning, match="partial.csv is left off the chart"):
        out = run_chart(tmp_path / "chart.json", [], progress=False, campaign=[(table, "x5")])
    assert not any(q["backend"] == "dem" for q in out["points"])
