"""``benchmarks/campaign_plots.py`` on a small table: each case against the bench, the bed
means' pooled scatter and the CI it gives, and both figures written."""
import json

from sinkenv.campaign_table import COLUMNS, write_results

from script_loader import load_script


def _row(slope: float, seed: int, sink66: float) -> dict:
    row = dict.fromkeys(COLUMNS, "")
    row.update(key=f"dem|toyoura|earth|{slope:g}|slow|4|{seed}|x0|peak1.5", backend="dem",
               slope_deg=repr(slope), entry="slow", soil="toyoura", gravity="earth",
               radius_mm="4.0", seed=str(seed), footprint_mm="0.0", peak_load_N="99.0",
               status="ok", sinkage_mm=repr(1.5 * sink66), wall_s="600.0",
               curve=json.dumps({"load_N": [5.0, 66.0, 99.0],
                                 "sinkage_mm": [sink66 * 5 / 66, sink66, 1.5 * sink66]}),
               worker="w:1", finished_at="2026-12-21T20:00:00", code_version="test")
    return row


def test_the_table_prints_each_case_and_the_pooled_scatter_and_draws_both_figures(tmp_path, capsys):
    table = tmp_path / "campaign_toyoura_earth.csv"
    write_results(table, [_row(0.0, b, z) for b, z in enumerate([12.0, 13.0, 14.0])]
                  + [_row(25.0, b, z) for b, z in enumerate([26.0, 28.0, 27.0])])
    record = tmp_path / "ensemble_scatter.json"
    assert load_script("benchmarks/campaign_plots.py").main(
        [str(table), "--scatter-json", str(record), "--load-sinkage",
         str(tmp_path / "load_sinkage_slow.png")]) == 0
    out = capsys.readouterr().out
    assert "13.00 +- " in out and "27.00 +- " in out
    # (m_b / m - 1)^2: 2 (1/13)^2 + 2 (1/27)^2 over 4 degrees of freedom
    sd = 100 * ((2 / 13 ** 2 + 2 / 27 ** 2) / 4) ** 0.5
    assert f"pooled over the table's 2 cases of 2 or more: {sd:.2f} %" in out
    # the ensemble sizes: 4 beds with the pooled t (4 degrees of freedom: 2.776) and their own (3.182)
    four = next(ln for ln in out.splitlines() if ln.split()[:1] == ["4"])
    assert four.split()[1:] == [f"{2.776 * sd / 2:.1f}", f"{3.182 * sd / 2:.1f}"]
    # the record `sinkenv bench` takes its pooled CI from: the same scatter, where it was measured
    rec = json.loads(record.read_text())
    assert f"{100 * rec['sd']:.2f}" == f"{sd:.2f}" and rec["df"] == 4 and rec["n_cases"] == 2
    assert (rec["soil"], rec["gravity"], rec["entries"]) == ("toyoura", "earth", ["slow"])
    assert rec["slopes_deg"] == [0.0, 25.0] and rec["footprints_per_bed"] == 1
    assert (tmp_path / "campaign_toyoura_earth_slopes.png").is_file()
    assert (tmp_path / "campaign_toyoura_earth_curves.png").is_file()
    assert (tmp_path / "load_sinkage_slow.png").is_file()  # the bench's slopes, slow entry
