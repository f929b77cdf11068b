"""``sinkenv recertify``: a table of older code takes this code's rows only once rows of it,
rerun under this code, gave the same bits."""

from __future__ import annotations

import json

import pytest

ray = pytest.importorskip("ray")

from sinkenv.campaign_table import (MixedVersionsError, certificates_path, datasheet_path,  # noqa: E402
                                    equivalent_versions, read_campaign, read_certificates,
                                    read_results, write_results)
from sinkenv.io import code_version  # noqa: E402
from sinkenv.sweep import (VersionsDifferError, case_of_row, grid, recertify,  # noqa: E402
                           rows_to_rerun, sweep)


@pytest.fixture(scope="module")
def local_ray():
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    yield
    ray.shutdown()


def _cases(seeds=(0,)):
    # cheap cases of both entries: sinkages at 0 and 20 deg, a slope failure at 41 deg (past
    # Toyoura's 40.5-deg peak friction angle), an error (g = 0.01 is refused)
    return (grid("bekker", [0.0, 20.0, 41.0], ["slow", "fast"], ["toyoura"], ["earth"], [4.0],
                 list(seeds))
            + grid("bekker", [0.0], ["slow"], ["toyoura"], ["0.01"], [4.0], list(seeds)))


@pytest.fixture
def old_table(local_ray, tmp_path):
    """A table as an older code version ("0ld") left it: this code's rows, relabelled."""
    out = tmp_path / "campaign.csv"
    rows = sweep(_cases(), out, progress=False)
    write_results(out, [dict(r, code_version="0ld") for r in rows])
    return out


def test_rows_that_this_code_reproduces_certify_it_and_the_table_goes_on(old_table):
    with pytest.raises(MixedVersionsError, match="sinkenv recertify"):
        sweep(_cases(seeds=(1,)), old_table, progress=False)
    cert = recertify(old_table, progress=False)
    assert (cert["from"], cert["to"]) == ("0ld", code_version("all"))
    # each entry's quickest tilted row, and the slope failure
    keys = [r["key"] for r in cert["rows_rerun"]]
    assert keys[:2] == ["bekker|toyoura|earth|20|fast|4|0", "bekker|toyoura|earth|20|slow|4|0"]
    assert len(keys) == 3 and keys[2].startswith("bekker|toyoura|earth|41|")
    assert json.loads(certificates_path(old_table).read_text())["certificates"] == [cert]
    # the table now takes this version's rows beside the old ones, and a fit reads it whole
    rows = sweep(_cases(seeds=(1,)), old_table, progress=False)
    assert {r["code_version"] for r in rows} == {"0ld", code_version("all")}
    assert read_campaign([old_table])[1] == "=".join(sorted({"0ld", code_version("all")}))
    sheet = datasheet_path(old_table).read_text()
    assert f"Versions certified equal: 0ld = {code_version('all')}" in sheet
    assert "(7 rows)" in sheet  # each version's rows counted


def test_a_row_this_code_does_not_reproduce_refuses_the_certificate(old_table):
    rows = read_results(old_table)
    target = next(r for r in rows_to_rerun(rows) if r["status"] == "ok")
    tampered = [dict(r, sinkage_mm=repr(float(r["sinkage_mm"]) * 1.001))
                if r["key"] == target["key"] else r for r in rows]
    write_results(old_table, tampered)
    with pytest.raises(VersionsDifferError, match=rf"(?s)1 of the 3 rows.*{target['key']}.*sinkage_mm"):
        recertify(old_table, progress=False)
    assert not certificates_path(old_table).exists()
    assert read_results(old_table) == tampered  # the table as it was
    assert len(read_results(old_table.with_name("campaign.reruns.csv"))) == 3  # reruns kept
    with pytest.raises(MixedVersionsError):
        sweep(_cases(seeds=(1,)), old_table, progress=False)


def test_old_error_rows_can_be_moved_aside_for_the_next_sweep_to_rerun(old_table):
    errors = [r for r in read_results(old_table) if r["status"] == "error"]
    assert len(errors) == 1
    cert = recertify(old_table, rerun_errors=True, progress=False)
    assert cert["errors_superseded"] == [errors[0]["key"]]
    assert read_results(old_table.with_name("campaign.superseded.csv")) == errors  # not lost
    assert errors[0]["key"] not in {r["key"] for r in read_results(old_table)}
    rows = sweep(_cases(), old_table, progress=False)
    again = next(r for r in rows if r["key"] == errors[0]["key"])
    assert again["code_version"] == code_version("all") and again["status"] == "error"


def test_nothing_to_certify_and_unknown_rows_are_refused_by_name(local_ray, old_table):
    with pytest.raises(ValueError, match="keys must be rows.*no-such-row"):
        recertify(old_table, keys=["no-such-row"], progress=False)
    recertify(old_table, keys=["bekker|toyoura|earth|0|slow|4|0"], progress=False)
    with pytest.raises(ValueError, match="nothing to recertify"):
        recertify(old_table, progress=False)


def test_certified_versions_link_through_a_chain_both_ways():
    certs = [{"from": "a", "to": "b"}, {"from": "b", "to": "c"}, {"from": "x", "to": "y"}]
    assert equivalent_versions("c", certs) == {"a", "b", "c"}
    assert equivalent_versions("a", certs) == {"a", "b", "c"}
    assert equivalent_versions("z", certs) == {"z"}


def test_a_row_is_rerun_as_the_case_its_key_names():
    (case,) = grid("dem", [25.0], ["fast"], ["toyoura"], ["earth"], [4.0], [2], [-30.0], 1.5)
    row = {"key": case.key, "backend": "dem", "slope_deg": "25.0", "entry": "fast",
           "soil": "toyoura", "gravity": "earth", "radius_mm": "4.0", "seed": "2",
           "footprint_mm": "-30.0"}
    assert case_of_row(row) == case
    with pytest.raises(ValueError, match="does not say the case"):
        case_of_row(dict(row, seed="1"))


def test_the_cli_reports_the_certificate(old_table, capsys):
    from sinkenv.cli import main

    assert main(["recertify", str(old_table), "--quiet"]) == 0
    out = capsys.readouterr().out
    assert "bit for bit" in out and str(certificates_path(old_table)) in out


def test_a_table_of_versions_certified_equal_is_recertified_from_its_latest(old_table):
    """Rows of "0lder" and "0ld", certified equal, and a change since: the rows of the latest
    version ("0ld") are rerun, and the new certificate links all three."""
    rows = read_results(old_table)
    first = [dict(r, code_version="0lder", finished_at="2026-01-01T00:00:00")
             for r in rows if r["key"].startswith("bekker|toyoura|earth|0|")]
    rest = [r for r in rows if not r["key"].startswith("bekker|toyoura|earth|0|")]
    write_results(old_table, first + rest)
    certificates_path(old_table).write_text(json.dumps({"certificates": [
        {"from": "0lder", "to": "0ld", "rows_rerun": [], "fields": ["sinkage_mm"],
         "date": "2026-01-02T00:00:00", "cpu": "test", "numba_target": "test"}]}))
    cert = recertify(old_table, progress=False, rerun_errors=True)
    assert (cert["from"], cert["to"]) == ("0ld", code_version("all"))
    assert equivalent_versions(code_version("all"), read_certificates(old_table)) == {
        "0lder", "0ld", code_version("all")}
    # the error row of the older version is moved aside too
    assert cert["errors_superseded"] == ["bekker|toyoura|0.01|0|slow|4|0"]
    # versions not certified equal are still refused
    write_results(old_table, [dict(r, code_version="other") for r in first] + rest)
    certificates_path(old_table).unlink()
    with pytest.raises(ValueError, match="not certified equal"):
        recertify(old_table, progress=False)
