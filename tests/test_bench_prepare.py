"""A study changes one part of a bench case and runs the rest as the case does:
``BenchCase.prepare`` gives the bench and its entry, ``BenchCase.execute`` runs them, and
``simulate`` is exactly the two; a resumed result comes back whole from its dict."""

import dataclasses

import pytest

from sinkenv.bench import BenchCase
from sinkenv.bench.load_law import FastEntry, SlowEntry
from sinkenv.bench.simulation import BenchResult


@pytest.mark.parametrize("entry", ["slow", "fast"])
def test_simulate_is_prepare_then_execute(entry):
    case = BenchCase(backend="rigid", entry=entry, peak_load=20.0)
    _, whole = case.simulate()
    bench, protocol = case.prepare()
    assert isinstance(protocol, SlowEntry if entry == "slow" else FastEntry)
    parts = case.execute(bench, protocol)
    assert parts.sinkage_m == whole.sinkage_m
    assert parts.curve.sinkage_m == whole.curve.sinkage_m


def test_a_changed_entry_is_what_runs():
    case = BenchCase(backend="rigid", entry="fast", peak_load=20.0)
    bench, protocol = case.prepare()
    longer = dataclasses.replace(protocol, hold=protocol.hold + 0.5)
    result = case.execute(bench, longer)
    assert result.sim_time_s == pytest.approx(case.simulate()[1].sim_time_s + 0.5, abs=0.02)


def test_ground_options_are_the_dems_only():
    with pytest.raises(ValueError, match="rolling_damping.*rigid"):
        BenchCase(backend="rigid").prepare(rolling_damping=0.1)


def test_a_result_comes_back_from_its_dict():
    _, r = BenchCase(backend="rigid", entry="slow", peak_load=20.0).simulate()
    back = BenchResult.from_dict(r.as_dict())
    assert back.as_dict() == r.as_dict()
