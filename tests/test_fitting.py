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


def test_a_bracket_grows_from_a_guess_below_the_root_and_its_evaluations_are_reused():
    from sinkenv.fitting import expand_bracket

    calls = []

    def f(x):
        calls.append(x)
        return math.log(x / 3.1)  # increasing, root at 3.1, above the guess's 2 x

    evals = []
    lo, hi = expand_bracket(f, 0.4, 1.6, evals)
    assert (lo, hi) == (1.6, 3.2) and dict(evals)[lo] < 0 < dict(evals)[hi]
    x, r = regula_falsi(f, lo, hi, 1e-4, 20 + len(evals), evals)
    assert x == pytest.approx(3.1, rel=1e-3)
    assert calls.count(1.6) == 1 and calls.count(3.2) == 1  # the ends not evaluated again


def test_a_bracket_moves_down_as_well():
    from sinkenv.fitting import expand_bracket

    assert expand_bracket(lambda x: x - 0.3, 1.0, 2.0, []) == (0.25, 0.5)


def test_a_root_out_of_reach_is_refused_by_name():
    from sinkenv.fitting import NotBracketed, expand_bracket

    with pytest.raises(NotBracketed, match="xi not bracketed.*after 4 moves"):
        expand_bracket(lambda x: -1.0, 1.0, 2.0, [], what="xi")
    with pytest.raises(ValueError, match="0 < lo < hi"):
        expand_bracket(lambda x: x, 0.0, 1.0, [])
