"""``sinkenv bench --json`` resumes: a long ``--slopes all`` run that stops keeps every case it
finished, a rerun of the same request runs only the rest, and a file of other options or code
is never overwritten."""

import json

import pytest

from sinkenv import cli


def _bench(path, *extra):
    return cli.main(["bench", "--backend", "bekker", "--entry", "slow", "--json", str(path),
                     *extra])


def _count_runs(monkeypatch):
    """Count the cases that are computed (not resumed)."""
    from sinkenv.bench import BenchCase

    ran = []
    real = BenchCase.run

    def counting(self, *a, **kw):
        ran.append(self.slope_deg)
        return real(self, *a, **kw)

    monkeypatch.setattr(BenchCase, "run", counting)
    return ran


def test_a_rerun_of_the_same_request_runs_only_what_the_file_lacks(tmp_path, monkeypatch):
    out = tmp_path / "out.json"
    ran = _count_runs(monkeypatch)
    assert _bench(out, "--slopes", "0,15") == 0
    first = json.loads(out.read_text())
    assert first["complete"] and [c["slope_deg"] for c in first["cases"]] == [0.0, 15.0]
    assert _bench(out, "--slopes", "0,15,25") == 0
    assert ran == [0.0, 15.0, 25.0]  # 0 and 15 resumed, not run again
    again = json.loads(out.read_text())
    assert [c["sinkage_mm"] for c in again["cases"][:2]] == [c["sinkage_mm"] for c in first["cases"]]
    # a run of fewer slopes keeps the others in the file
    assert _bench(out, "--slopes", "25") == 0
    assert sorted(c["slope_deg"] for c in json.loads(out.read_text())["cases"]) == [0.0, 15.0, 25.0]


def test_a_stopped_run_keeps_the_cases_it_finished(tmp_path, monkeypatch):
    from sinkenv.bench import BenchCase

    out = tmp_path / "out.json"
    real = BenchCase.run

    def stop_at_25(self, *a, **kw):
        if self.slope_deg == 25.0:
            raise KeyboardInterrupt
        return real(self, *a, **kw)

    monkeypatch.setattr(BenchCase, "run", stop_at_25)
    with pytest.raises(KeyboardInterrupt):
        _bench(out, "--slopes", "0,15,25,35")
    partial = json.loads(out.read_text())
    assert not partial["complete"] and [c["slope_deg"] for c in partial["cases"]] == [0.0, 15.0]
    monkeypatch.setattr(BenchCase, "run", real)
    ran = _count_runs(monkeypatch)
    assert _bench(out, "--slopes", "0,15,25,35") == 0
    assert ran == [25.0, 35.0] and json.loads(out.read_text())["complete"]


def test_a_file_of_other_options_is_refused_not_overwritten(tmp_path, capsys):
    out = tmp_path / "out.json"
    assert _bench(out, "--slopes", "0") == 0
    before = out.read_text()
    assert _bench(out, "--slopes", "0", "--peak-load", "50") == 2
    assert "--json" in capsys.readouterr().err and out.read_text() == before
    out.write_text('{"cases": []}')  # a file from before requests were recorded
    assert _bench(out, "--slopes", "0") == 2
    out.write_text("not json")
    assert _bench(out, "--slopes", "0") == 2
    assert "not a sinkenv bench file" in capsys.readouterr().err
