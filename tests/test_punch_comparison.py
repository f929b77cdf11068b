"""The disc-punch comparison with LIGGGHTS reads its depths and their difference correctly
(benchmarks/punch_vs_liggghts.py: the arithmetic, not the runs)."""

import math

import numpy as np
import pytest
from script_loader import load_script


@pytest.fixture(scope="module")
def punch():
    return load_script("benchmarks/punch_vs_liggghts.py")


def _linear_run(k_n_per_mm: float, contact_z: float = 0.103, n: int = 12_000):
    """A disc moving down 1 um a record onto a linear spring of k N/mm touching at contact_z."""
    z = 0.1045 - 1e-6 * np.arange(n)
    force = np.clip(k_n_per_mm * 1e3 * (contact_z - z), 0.0, None)
    return z, force


def test_depths_are_read_below_the_5_newton_contact(punch):
    z, f = _linear_run(10.0)                   # 10 N/mm: 5 N at 0.5 mm, 20 N at 2.0 mm
    d = punch.depths_at(z, f, forces=(10.0, 20.0, 66.0))
    assert d == pytest.approx([0.5e-3, 1.5e-3, 6.1e-3], abs=2e-6)


def test_the_contact_height_is_the_face_above_the_strike_where_5_newton_is_reached(punch):
    z, f = _linear_run(10.0, contact_z=0.103)
    assert punch.contact_height(z, f, strike_z=0.100) == pytest.approx(2.5e-3, abs=2e-6)
    assert punch.contact_height(z, 0 * f, strike_z=0.100) is None


def test_the_difference_ci_is_welchs(punch):
    from scipy import stats

    a, b = [1.8, 2.3, 1.5, 1.9, 2.1], [1.6, 1.5, 1.7, 1.55]
    diff, half, _ = punch.difference_ci(a, b)
    res = stats.ttest_ind(a, b, equal_var=False)
    ci = res.confidence_interval(0.95)
    assert diff == pytest.approx(np.mean(a) - np.mean(b))
    assert half == pytest.approx((ci.high - ci.low) / 2, rel=1e-9)


def test_the_seeds_needed_to_resolve_10_percent_are_the_fewest_that_do(punch):
    from scipy import stats

    rng = np.random.default_rng(0)
    narrow = punch.difference_ci(10 + 0.1 * rng.standard_normal(6), 10 + 0.1 * rng.standard_normal(6))
    assert narrow[2] is None                   # already resolved at 6 seeds
    a, b = 10 + 2 * rng.standard_normal(6), 10 + 2 * rng.standard_normal(6)
    n = punch.difference_ci(a, b)[2]
    var = np.var(a, ddof=1) + np.var(b, ddof=1)
    half = lambda k: stats.t.ppf(0.975, 2 * k - 2) * math.sqrt(var / k)  # noqa: E731
    target = 0.1 * np.mean(b)
    assert n > 6 and half(n) <= target < half(n - 1)


def test_versus_compares_each_code_with_its_own_runs_of_the_other_variant(punch):
    def run(k):
        z, f = _linear_run(k, n=20_000)                        # to 136 N and more
        return {"face_z_m": z.tolist(), "force_N": f.tolist(), "packing": 0.56}
    done = {f"defaults/sinkenv/{s}": run(10.0) for s in (0, 1)}      # stiffer: shallower
    done |= {f"totalcaps/sinkenv/{s}": run(8.0) for s in (0, 1)}
    done |= {"defaults/liggghts/0": run(10.0), "matched/liggghts/0": run(10.0)}
    vs = punch.versus(done, "defaults", "totalcaps", seeds=[0, 1])
    assert vs["sinkenv"]["against"] == "totalcaps" and vs["sinkenv"]["seeds"] == [0, 1]
    assert all(d < 0 for d in vs["sinkenv"]["difference_mm"][1:])
    # totalcaps runs sinkenv only: its LIGGGHTS side is the matched runs
    assert vs["liggghts"]["against"] == "matched"
    assert vs["liggghts"]["difference_mm"] == pytest.approx([0.0] * 8, abs=1e-9)
