"""``sinkenv sweep``: Ray tasks, one atomic CSV row per finished case, resumable."""

from __future__ import annotations

import pytest

ray = pytest.importorskip("ray")

from sinkenv.campaign_table import read_results  # noqa: E402
from sinkenv.sweep import grid, sweep  # noqa: E402


@pytest.fixture(scope="module")
def local_ray():
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    yield
    ray.shutdown()


def _cases():
    # 12 cheap cases: sinkages, slope failures (41 deg on Toyoura, past its 40.5-deg peak
    # friction angle), refused (g = 0.01)
    return grid("bekker", [0.0, 20.0, 41.0], ["slow"], ["toyoura", "regolith"],
                ["earth", "0.01"], [4.0], [0])


def test_an_interrupted_sweep_resumes_without_losing_or_repeating_a_case(local_ray, tmp_path):
    out = tmp_path / "sweep.csv"
    cases = _cases()
    first = sweep(cases, out, progress=False, stop_after=5)
    on_disk = read_results(out)
    assert 5 <= len(on_disk) < len(cases)
    assert [r["key"] for r in on_disk] == [r["key"] for r in first]
    rows = sweep(cases, out, progress=False)
    keys = [r["key"] for r in rows]
    assert sorted(keys) == sorted(c.key for c in cases)  # every case, each once
    assert read_results(out)[: len(on_disk)] == on_disk  # finished rows kept as they were


def test_cases_are_shared_between_the_ray_workers(local_ray, tmp_path):
    # cases of about a second each (the rigid bench): Ray hands the queued ones to a second
    # worker (microsecond cases, such as bekker's, may all run on the first before it is leased)
    cases = grid("rigid", [0.0, 10.0, 20.0, 30.0], ["fast"], ["toyoura"], ["earth"], [4.0], [0])
    rows = sweep(cases, tmp_path / "r.csv", progress=False)
    assert all(r["status"] == "ok" for r in rows)
    assert len({r["worker"] for r in rows}) >= 2


def test_failing_cases_are_recorded_and_do_not_stop_the_sweep(local_ray, tmp_path):
    rows = {r["key"]: r for r in sweep(_cases(), tmp_path / "s.csv", progress=False)}
    assert rows["bekker|toyoura|earth|41|slow|4|0"]["status"] == "slope_failure"
    assert rows["bekker|regolith|earth|41|slow|4|0"]["status"] == "ok"  # regolith: 42 deg
    bad = rows["bekker|toyoura|0.01|0|slow|4|0"]
    assert bad["status"] == "error" and "gravity must be at least" in bad["message"]
    ok = rows["bekker|toyoura|earth|0|slow|4|0"]
    from sinkenv.terramechanics.bekker import BekkerModel

    model_mm = 1e3 * BekkerModel.calibrated("toyoura").sinkage(66.0, 0.0)
    assert ok["status"] == "ok" and float(ok["sinkage_mm"]) == pytest.approx(model_mm)


def test_the_same_sweep_gives_the_same_numbers(local_ray, tmp_path):
    a = sweep(_cases(), tmp_path / "a.csv", progress=False)
    b = sweep(_cases(), tmp_path / "b.csv", progress=False)
    num = lambda rows: {r["key"]: r["sinkage_mm"] for r in rows}  # noqa: E731
    assert num(a) == num(b)


def test_a_truncated_results_file_is_not_half_trusted(local_ray, tmp_path):
    out = tmp_path / "t.csv"
    sweep(_cases()[:4], out, progress=False)
    text = out.read_text()
    last = text.rstrip("\n").rsplit("\n", 1)[1]
    torn = text[: len(text) - len(last) // 2 - 1]  # half a last row, as a foreign crash might leave
    out.write_text(torn)
    assert len(read_results(out)) == 3  # the torn row is not trusted
    rows = sweep(_cases()[:4], out, progress=False)
    assert sorted(r["key"] for r in rows) == sorted(c.key for c in _cases()[:4])
    assert all(r["status"] in ("ok", "slope_failure", "error") for r in rows)


def test_a_sweep_row_carries_its_curve_for_the_calibrations(local_ray, tmp_path):
    from sinkenv.campaign_table import bench_case

    rows = sweep(grid("bekker", [0.0], ["slow"], ["toyoura"], ["earth"], [4.0], [0]),
                 tmp_path / "c.csv", progress=False)
    case = bench_case(read_results(tmp_path / "c.csv")[0])
    assert case["slope_deg"] == 0.0 and case["entry"] == "slow" and case["gravity"] == 9.81
    assert case["curve"]["load_N"][0] == 5.0 and case["curve"]["load_N"][-1] == 66.0
    assert case["curve"]["sinkage_mm"][-1] == pytest.approx(float(rows[0]["sinkage_mm"]))


def test_a_sweep_refuses_to_mix_rows_of_another_code_version(tmp_path):
    """A table is of one code version: rows of another (or of none, written before the column
    existed) are refused before any case runs, naming the file and both versions."""
    import csv

    from sinkenv.io import code_version
    from sinkenv.campaign_table import COLUMNS, MixedVersionsError

    out = tmp_path / "old.csv"
    (case,) = grid("bekker", [0.0], ["slow"], ["toyoura"], ["earth"], [4.0], [0])
    row = {c: "" for c in COLUMNS} | {"key": "bekker|toyoura|earth|0|slow|4|1", "status": "ok",
                                      "finished_at": "2026-12-17T08:00:00", "code_version": "0ld"}
    with out.open("w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=COLUMNS)
        w.writeheader()
        w.writerow(row)
    with pytest.raises(MixedVersionsError, match=rf"old\.csv.*0ld.*{code_version()}"):
        sweep([case], out, progress=False)
    assert len(read_results(out)) == 1  # nothing run, nothing written


def test_a_sweep_writes_a_datasheet_whose_command_regenerates_its_grid(local_ray, tmp_path):
    import shlex

    from sinkenv.campaign_table import datasheet_path, regenerate_command
    from sinkenv.cli import _attach_negative_lists, build_parser

    out = tmp_path / "s.csv"
    cases = grid("bekker", [0.0, 41.0], ["slow"], ["toyoura"], ["earth", "0.01"], [4.0], [0],
                 [-30.0, 30.0], 1.5)
    sweep(cases, out, progress=False, stop_after=3)  # interrupted: the sheet says so
    assert "rows of the 8 planned" in datasheet_path(out).read_text()
    rows = sweep(cases, out, progress=False)
    sheet = datasheet_path(out).read_text()
    assert "8 rows of the 8 planned: 2 ok, 2 slope failures, 4 errors" in sheet
    assert "bekker|toyoura|earth|41|slow|4|0|x-30|peak1.5" in sheet.split("## Slope failures")[1]
    assert "gravity must be at least" in sheet.split("## Errors")[1]
    assert "| bekker | toyoura | earth | slow | 0 | 99.0 | 2 / 0 / 0 |" in sheet
    # the command in the datasheet makes the same grid again
    argv = shlex.split(regenerate_command(rows, out))[1:]
    a = build_parser().parse_args(_attach_negative_lists(argv))
    again = grid(a.backend, a.slopes, a.entries, a.soils, a.gravities, a.radii_mm, a.seeds,
                 a.footprints_mm, a.peak_factor)
    assert sorted(c.key for c in again) == sorted(r["key"] for r in rows)
    assert a.out == out


def test_a_sweep_of_a_part_first_says_so_and_its_sheet_spans_the_whole_table(local_ray, tmp_path):
    """campaign_tranches.sh's PRIORITY runs some slopes first into the table, then the rest:
    the datasheet must not call the first sweep's grid the table's plan."""
    from sinkenv.campaign_table import datasheet_path

    out = tmp_path / "s.csv"
    first = grid("bekker", [15.0], ["slow"], ["toyoura"], ["earth"], [4.0], [0, 1], [0.0], 1.5)
    sweep(first, out, progress=False)
    part = grid("bekker", [35.0], ["slow"], ["toyoura"], ["earth"], [4.0], [0], [0.0], 1.5)
    sweep(part, out, progress=False)
    sheet = datasheet_path(out).read_text()
    assert "3 rows (1 of the 1 cases of the last sweep's grid, 2 from other sweeps" in sheet
    assert "of the 1 planned" not in sheet
    # the command spans every row of the table, not the last sweep's grid only
    assert "--slopes 15,35" in sheet and "--seeds 0,1" in sheet


def test_a_row_of_code_that_changed_during_the_sweep_is_refused_not_mixed_in(tmp_path):
    from sinkenv.sweep import CodeChangedError, check_row_version

    row = {"key": "dem|toyoura|earth|0|slow|4|0", "code_version": "new"}
    check_row_version(dict(row, code_version="old"), "old", tmp_path / "t.csv", 3)  # same: fine
    with pytest.raises(CodeChangedError, match="changed while the sweep ran.*3 finished rows are kept"):
        check_row_version(row, "old", tmp_path / "t.csv", 3)


def test_the_workers_start_on_different_beds():
    from sinkenv.sweep import spread_beds

    cases = grid("dem", [0.0, 5.0], ["slow"], ["toyoura"], ["earth"], [4.0], [0, 1, 2],
                 [-30.0, 0.0, 30.0])
    order = spread_beds(cases)
    assert sorted(c.key for c in order) == sorted(c.key for c in cases)  # a permutation
    assert [c.slope_deg for c in order] == sorted(c.slope_deg for c in cases)  # slope by slope
    first = order[:3]
    assert [c.seed for c in first] == [0, 1, 2] and {c.footprint_mm for c in first} == {-30.0}
    assert all(a.seed != b.seed for a, b in zip(order, order[1:]))  # neighbours: other beds
