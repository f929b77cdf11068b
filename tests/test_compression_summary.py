"""The compression study's summary (benchmarks/compression_summary.py): how footprint files are
named and read, and how fast is paired against slow."""

import json
from pathlib import Path

import pytest
from script_loader import load_script


@pytest.fixture(scope="module")
def summary():
    return load_script("benchmarks/compression_summary.py")


def _write(folder: Path, name: str, sinkage: float | None) -> None:
    cases = [] if sinkage is None else [{"sinkage_mm": sinkage}]
    (folder / name).write_text(json.dumps({"cases": cases, "failed": []}))


def test_footprint_files_are_read_by_slope_entry_compression_bed_and_offset(summary, tmp_path):
    _write(tmp_path, "0_slow_tc5_s1_x-30.json", 12.0)
    _write(tmp_path, "25_fast_tc2.5_s0_x0.json", 20.0)
    _write(tmp_path, "35_slow_tc5_s2_x30.json", None)  # a slope failure: no sinkage
    _write(tmp_path, "notes.json", 1.0)  # not a footprint file
    data = summary.read_footprints(tmp_path)
    assert data == {(0.0, "slow", 5.0): {(1, -30.0): 12.0}, (25.0, "fast", 2.5): {(0, 0.0): 20.0}}


def test_fast_against_slow_is_paired_by_footprint_and_averaged_per_bed(summary):
    slow = {(0, -30.0): 10.0, (0, 0.0): 20.0, (1, -30.0): 10.0, (1, 0.0): 10.0}
    fast = {(0, -30.0): 11.0, (0, 0.0): 18.0, (1, -30.0): 10.0, (1, 30.0): 99.0}  # (1, 30) unpaired
    res = summary.summarise({(0.0, "slow", 5.0): slow, (0.0, "fast", 5.0): fast})
    (pair,) = res["fast_vs_slow"]
    # bed 0: (+10 % and -10 %) / 2 = 0; bed 1: 0 (its (1, 30) footprint has no slow partner)
    assert pair["fast_vs_slow_percent"] == pytest.approx(0.0)
    assert (pair["n_pairs"], pair["n_beds"]) == (3, 2)
    slow_case = next(c for c in res["cases"] if c["entry"] == "slow")
    assert slow_case["sinkage_mm"] == pytest.approx(12.5)  # the mean of the bed means 15 and 10
