"""A table's bed is one realization: a row on another realization of the same seed (another
CPU target, numba or libm) is kept beside the table, never in it."""

from __future__ import annotations

import pytest

from sinkenv.campaign_table import (COLUMNS, OTHER_BED, bed_fingerprints, other_beds_path,
                                    read_results, rows_on_other_beds, write_results)
from sinkenv.sweep import file_row, grid, run_case


@pytest.fixture(autouse=True)
def numba_threads():
    """run_case pins numba to one thread (a Ray worker's); give the suite its threads back."""
    import numba

    n = numba.get_num_threads()
    yield
    numba.set_num_threads(n)


def _row(seed=2, slope=30.0, x=0.0, entry="slow", packing="0.53", at="2026-12-22T04:00:00",
         status="ok"):
    key = f"dem|toyoura|earth|{slope:g}|{entry}|4|{seed}|x{x:g}|peak1.5"
    return dict(dict.fromkeys(COLUMNS, ""), key=key, backend="dem", slope_deg=repr(slope),
                entry=entry, soil="toyoura", gravity="earth", radius_mm="4.0", seed=str(seed),
                footprint_mm=repr(x), status=status, packing_bulk=packing, finished_at=at,
                code_version="v1")


def test_a_beds_fingerprint_is_its_earliest_rows_packing_and_later_others_are_flagged():
    rows = [_row(x=-30.0, packing="0.5323", at="2026-12-22T04:44:41"),
            _row(x=0.0, entry="fast", packing="0.5323", at="2026-12-22T04:59:45"),
            _row(x=30.0, packing="0.5320", at="2026-12-22T12:25:31"),  # built elsewhere
            _row(seed=3, x=30.0, packing="", status="error"),  # no bed: nothing to compare
            _row(seed=1, packing="0.5302")]
    prints = bed_fingerprints(rows)
    assert prints[("dem", "toyoura", "earth", 30.0, 4.0, 2)] == "0.5323"
    assert [r["key"] for r in rows_on_other_beds(rows)] == ["dem|toyoura|earth|30|slow|4|2|x30|peak1.5"]


def test_a_bed_of_another_packing_is_not_run_on(monkeypatch):
    import sinkenv.beds as beds
    from sinkenv.bench import BenchCase

    class Bed:
        info = {"packing_bulk": 0.5320272268}

    monkeypatch.setattr(beds, "prepare_bed", lambda spec, cache_dir=None: Bed())

    def must_not_run(self, progress=False):
        raise AssertionError("ran on another bed")

    monkeypatch.setattr(BenchCase, "run", must_not_run)
    (case,) = grid("dem", [30.0], ["slow"], ["toyoura"], ["earth"], [4.0], [2], [30.0], 1.5)
    row = run_case(case, bed_packing="0.5323302136290151")
    assert row["status"] == OTHER_BED
    assert "0.5320272268" in row["message"] and "0.5323302136290151" in row["message"]
    assert "numba target" in row["message"]
    # the same packing: the case runs (here: the patched run says so)
    row = run_case(case, bed_packing="0.5320272268")
    assert row["status"] == "error" and "ran on another bed" in row["message"]


def test_a_bed_that_cannot_be_built_here_is_another_bed(monkeypatch):
    import sinkenv.beds as beds

    def blows_up(spec, cache_dir=None):
        raise RuntimeError("DEM blow-up at step 16207")

    monkeypatch.setattr(beds, "prepare_bed", blows_up)
    (case,) = grid("dem", [30.0], ["slow"], ["toyoura"], ["earth"], [4.0], [3], [30.0], 1.5)
    row = run_case(case, bed_packing="0.5299953861585791")
    assert row["status"] == OTHER_BED and "DEM blow-up at step 16207" in row["message"]


def test_rows_of_another_realization_are_kept_beside_the_table(tmp_path):
    path = tmp_path / "campaign.csv"
    rows = [_row(x=-30.0, packing="0.5323")]
    write_results(path, rows)
    refused = dict(_row(x=30.0, packing="0.5320"), status=OTHER_BED, message="another bed")
    assert not file_row(refused, rows, path, None, "c0")
    # a row that ran unchecked (its bed new when it was sent) is checked against the table
    late = _row(x=0.0, packing="0.5320", at="2026-12-22T12:30:00")
    assert not file_row(late, rows, path, None, "c0")
    assert [r["key"] for r in read_results(path)] == [rows[0]["key"]]
    side = other_beds_path(path).read_text()
    assert "x30|peak1.5" in side and "x0|peak1.5" in side and "0.5323" in side
    # a refusal of the same case again replaces the first; a row of the bed joins the table
    assert not file_row(dict(refused, message="again"), rows, path, None, "c0")
    assert other_beds_path(path).read_text().count("x30|peak1.5") == 1
    # the same refusal once more (a resumed sweep) leaves the side file as it was
    before = other_beds_path(path).read_text()
    assert not file_row(dict(refused, message="again", finished_at="2026-12-23T20:26:16"),
                        rows, path, None, "c0")
    assert other_beds_path(path).read_text() == before
    assert file_row(_row(x=0.0, entry="fast", packing="0.5323"), rows, path, None, "c0")
    assert len(read_results(path)) == 2


def test_the_datasheet_lists_the_cases_waiting_for_the_tables_machine_until_they_are_run(tmp_path):
    from sinkenv.campaign_table import datasheet

    path = tmp_path / "campaign.csv"
    rows = [_row(x=-30.0, packing="0.5323")]
    write_results(path, rows)
    file_row(dict(_row(x=30.0, packing="0.5320"), status=OTHER_BED, message="another bed"),
             rows, path, None, "c0")
    sheet = datasheet(rows, path)
    assert "## Cases to run on another machine" in sheet and "x30|peak1.5" in sheet
    assert "Compiled for" in sheet and "not recorded (1 rows)" in sheet
    rows.append(_row(x=30.0, packing="0.5323", at="2026-12-23T01:00:00"))  # run where it belongs
    assert "## Cases to run on another machine" not in datasheet(rows, path)


def test_a_row_records_the_cpu_target_its_bits_are_tied_to(monkeypatch):
    from sinkenv.sweep import host_target

    (case,) = grid("bekker", [0.0], ["slow"], ["toyoura"], ["earth"], [4.0], [0])
    row = run_case(case)
    assert row["status"] == "ok" and row["numba_target"] == host_target()[1] != ""
    monkeypatch.setenv("NUMBA_CPU_NAME", "x86-64-v3")  # a pinned target is the one recorded,
    monkeypatch.setenv("NUMBA_CPU_FEATURES", "")  # with its own features only
    assert run_case(case)["numba_target"] == "x86-64-v3"
    monkeypatch.delenv("NUMBA_CPU_FEATURES")  # numba would add the host's: not portable
    assert run_case(case)["numba_target"] == "x86-64-v3+host-features"


def test_a_bed_whose_rows_were_compiled_for_another_target_is_not_built_to_find_out(tmp_path,
                                                                                   monkeypatch):
    import sinkenv.sweep as sw
    from sinkenv.io import code_version

    path = tmp_path / "campaign.csv"
    write_results(path, [dict(_row(x=-30.0, packing="0.5323"), numba_target="znver4",
                              code_version=code_version("dem"))])
    monkeypatch.setattr(sw, "host_target", lambda: ("AMD EPYC", "znver3"))
    cases = grid("dem", [30.0], ["slow"], ["toyoura"], ["earth"], [4.0], [2], [0.0], 1.5)
    rows = sw.sweep(cases, path, progress=False)  # returns before starting Ray: nothing to run
    assert [r["key"] for r in rows] == [_row(x=-30.0)["key"]]
    side = other_beds_path(path).read_text()
    assert "compiled for znver4, this machine's for znver3" in side


def test_a_pinned_target_never_takes_a_bed_of_rows_whose_target_was_not_recorded(tmp_path,
                                                                                 monkeypatch):
    import sinkenv.sweep as sw
    from sinkenv.io import code_version

    path = tmp_path / "campaign.csv"
    write_results(path, [dict(_row(x=-30.0, packing="0.5323"), code_version=code_version("dem"))])
    (case,) = grid("dem", [30.0], ["slow"], ["toyoura"], ["earth"], [4.0], [2], [0.0], 1.5)
    from dataclasses import asdict

    from sinkenv.campaign_table import bed_of

    targets = {bed_of(asdict(case)): {""}}
    monkeypatch.delenv("NUMBA_CPU_NAME", raising=False)
    assert sw._on_another_target(case, targets, "znver4") is None  # the host's? its bed tells
    monkeypatch.setenv("NUMBA_CPU_NAME", "x86-64-v3")
    row = sw._on_another_target(case, targets, "x86-64-v3")
    assert row["status"] == OTHER_BED and "a host not recorded" in row["message"]


def test_recertify_reruns_only_rows_compiled_like_this_machine(tmp_path, monkeypatch):
    import sinkenv.sweep as sw

    monkeypatch.setattr(sw, "host_target", lambda: ("AMD EPYC", "x86-64-v3"))
    monkeypatch.setenv("NUMBA_CPU_NAME", "x86-64-v3")
    legacy, pinned = _row(x=-30.0), dict(_row(x=0.0), numba_target="x86-64-v3")
    assert not sw._compiled_like_here(legacy, "x86-64-v3")
    assert sw._compiled_like_here(pinned, "x86-64-v3")
    monkeypatch.delenv("NUMBA_CPU_NAME")
    monkeypatch.setattr(sw, "host_target", lambda: ("AMD EPYC", "znver4"))
    assert sw._compiled_like_here(legacy, "znver4")
    assert not sw._compiled_like_here(pinned, "znver4")


def test_the_target_check_script_gives_one_hash_for_one_code(tmp_path, monkeypatch):
    from script_loader import load_script

    monkeypatch.setenv("TMPDIR", str(tmp_path))  # its bed cache
    import tempfile

    monkeypatch.setattr(tempfile, "tempdir", None)
    run = load_script("benchmarks/target_bits.py").main
    first = run(["--n", "1000", "--steps", "20"])
    assert len(first) == 16 and run(["--n", "1000", "--steps", "20"]) == first
    assert run(["--n", "1000", "--steps", "21"]) != first  # the hash sees one more step
