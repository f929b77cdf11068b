"""``benchmarks/bench_tolerances.py`` reads ``sinkenv bench --json`` files against issue 19's
tolerances: the slow entry's mean within 10 % of the bench and its CI inside +-15 %, the fast
entry paired with the slow by bed and footprint."""
import json

import pytest
from script_loader import load_script


def _case(slope, samples, ci=None, pooled=None):
    beds = {}
    for seed, _, z in samples:
        beds.setdefault(seed, []).append(z)
    mean = sum(sum(v) / len(v) for v in beds.values()) / len(beds)
    return {"slope_deg": slope, "sinkage_mm": mean, "sinkage_ci_mm": ci,
            "sinkage_ci_pooled_mm": pooled,
            "samples": [{"seed": s, "offset_mm": x, "sinkage_mm": z} for s, x, z in samples]}


def _file(tmp_path, name, cases, failed=()):
    p = tmp_path / name
    p.write_text(json.dumps({"cases": cases, "failed": [{"slope_deg": s} for s in failed]}))
    return p


def test_the_slow_entry_is_held_to_its_mean_and_ci_bands():
    script = load_script("benchmarks/bench_tolerances.py")
    # bench 12.98 mm at 0 deg: 13.5 is +4.0 % (mean ok); +-1.0 reaches 14.5 (+11.7 %, inside 15)
    v = script.slow_verdict({"sinkage_mm": 13.5, "sinkage_ci_mm": 1.0}, 12.98)
    assert v["diff"] == pytest.approx(0.52 / 12.98) and v["mean_ok"] and v["ci_ok"]
    # +-2.0 reaches 15.5 mm, +19 %: the CI is not inside +-15 % though the mean is
    v = script.slow_verdict({"sinkage_mm": 13.5, "sinkage_ci_mm": 2.0}, 12.98)
    assert v["mean_ok"] and not v["ci_ok"] and v["ci_pooled_ok"] is None
    v = script.slow_verdict({"sinkage_mm": 16.0, "sinkage_ci_mm": 0.1}, 12.98)
    assert not v["mean_ok"] and not v["ci_ok"]


def test_fast_is_paired_with_slow_by_bed_and_footprint(tmp_path, capsys):
    script = load_script("benchmarks/bench_tolerances.py")
    slow = [_case(0.0, [(0, -30, 10.0), (0, 0, 20.0), (1, -30, 10.0), (1, 0, 10.0)], 1.0),
            _case(35.0, [(0, -30, 30.0), (1, -30, 30.0)], 2.0), _case(5.0, [(0, 0, 11.0)])]
    fast = [_case(0.0, [(0, -30, 11.0), (0, 0, 20.0), (1, -30, 9.0), (1, 0, 9.0)]),
            _case(35.0, [(0, -30, 27.0), (1, -30, 31.5)])]
    out = script.report(_file(tmp_path, "slow.json", slow, failed=[40.0]),
                        _file(tmp_path, "fast.json", fast))
    # bed 0: (+10 % + 0 %) / 2 = +5 %; bed 1: -10 %; the mean over beds -2.5 %
    assert out["fast"][0.0]["diff"] == pytest.approx(-0.025) and out["fast"][0.0]["ok"]
    assert out["fast"][0.0]["n_beds"] == 2
    # 35 deg: -10 % and +5 %, the mean -2.5 %: not deeper than slow
    assert out["fast"][35.0]["diff"] == pytest.approx(-0.025)
    assert out["fast"][35.0]["ok"] is False and not out["fast"][35.0]["significant"]
    assert out["failed_slopes"] == [40.0]
    text = capsys.readouterr().out
    assert "MISSED" in text and "slope failure" in text
    assert "ci_mm" in out["slow"][5.0] and "diff" not in out["slow"][5.0]  # no bench number at 5
