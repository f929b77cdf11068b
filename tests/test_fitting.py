"""The one-parameter calibration search."""

import math

import pytest

from sinkenv.fitting import regula_falsi


def test_finds_the_root_of_an_increasing_function_within_tolerance():
    evals = []
    x, r = regula_falsi(lambda x: math.tanh(3 * (x - 0.3)), 0.0, 1.0, 1e-3, 30, evals)
    assert abs(r) <= 1e-3 and x == pytest.approx(0.3, abs=1e-3)
    assert len(evals) <= 30


def test_reuses_recorded_evaluations_when_resumed():
    calls = []

    def f(x):
        calls.append(x)
        return x - 0.42

    evals = [(0.0, -0.42), (1.0, 0.58)]
    regula_falsi(f, 0.0, 1.0, 1e-6, 20, evals)
    assert 0.0 not in calls and 1.0 not in calls


def test_refuses_an_interval_that_does_not_bracket_the_root():
    with pytest.raises(RuntimeError, match="not bracketed"):
        regula_falsi(lambda x: x + 1.0, 0.0, 1.0, 1e-3, 5, what="the thing")


def test_an_end_that_already_meets_the_tolerance_ends_the_search():
    """A calibration evaluation costs an hour: none is spent past a bracket end within tol."""
    calls = []

    def f(x):
        calls.append(x)
        return x - 0.995  # the upper end, 1.0, is within tol of the root

    x, r = regula_falsi(f, 0.0, 1.0, 0.01, 5)
    assert (x, calls) == (1.0, [0.0, 1.0]) and r == pytest.approx(0.005)
