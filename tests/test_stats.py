"""The ensemble arithmetic: Student-t intervals over independent beds, variance components."""

import math

import numpy as np
import pytest

from sinkenv.stats import agree, band_contains, mean_ci, nested_summary, t_factor


def test_the_t_factor_is_students_quantile():
    assert t_factor(2) == pytest.approx(12.7062, rel=1e-4)
    assert t_factor(3) == pytest.approx(4.3027, rel=1e-4)
    assert t_factor(10_000) == pytest.approx(1.960, rel=1e-3)
    with pytest.raises(ValueError, match="at least 2"):
        t_factor(1)


def test_mean_ci_of_known_samples():
    mean, ci = mean_ci([1.0, 2.0, 3.0, 4.0])
    assert mean == 2.5
    assert ci == pytest.approx(t_factor(4) * math.sqrt(5.0 / 3.0) / 2.0)
    assert math.isnan(mean_ci([7.0])[1])  # one sample: no interval
    with pytest.raises(ValueError, match="non-finite"):
        mean_ci([1.0, float("nan")])


def test_the_ci_covers_the_true_mean_95_percent_of_the_time():
    rng = np.random.default_rng(0)
    hits = sum(abs(m - 10.0) <= ci for m, ci in
               (mean_ci(rng.normal(10.0, 2.0, 4)) for _ in range(4000)))
    assert 0.94 < hits / 4000 < 0.96


def test_nested_ci_is_taken_over_bed_means_with_both_variance_components():
    groups = [[1.0, 2.0, 3.0], [2.0, 3.0, 4.0], [5.0, 6.0, 7.0]]
    s = nested_summary(groups)
    assert s["mean"] == pytest.approx(11.0 / 3.0)
    assert s["bed_means"] == [2.0, 3.0, 6.0]
    assert s["ci"] == pytest.approx(mean_ci([2.0, 3.0, 6.0])[1])
    # within-bed variance 1; between-bed mean square 3 * var(2, 3, 6) = 13 -> (13 - 1) / 3 = 4
    assert s["sd_footprint"] == pytest.approx(1.0)
    assert s["sd_bed"] == pytest.approx(2.0)
    assert s["sd_total"] == pytest.approx(math.sqrt(5.0))


def test_nested_components_are_recovered_from_a_simulated_ensemble():
    rng = np.random.default_rng(1)
    sd_bed, sd_fp, beds, fps = 0.5, 1.0, 400, 3
    groups = [rng.normal(rng.normal(10.0, sd_bed), sd_fp, fps) for _ in range(beds)]
    s = nested_summary(groups)
    assert s["sd_bed"] == pytest.approx(sd_bed, rel=0.15)
    assert s["sd_footprint"] == pytest.approx(sd_fp, rel=0.05)


def test_correlated_footprints_do_not_narrow_the_interval():
    """Nine footprints on three beds are three independent samples, not nine: a CI taken over
    the footprints as if independent would be too narrow where beds differ."""
    groups = [[10.0, 10.1, 9.9], [12.0, 12.1, 11.9], [11.0, 11.1, 10.9]]
    naive = mean_ci([x for g in groups for x in g])[1]
    assert nested_summary(groups)["ci"] > 2.0 * naive


def test_one_footprint_a_bed_leaves_the_components_unestimated_but_the_ci_defined():
    s = nested_summary([[1.0], [2.0], [3.0]])
    assert s["ci"] == pytest.approx(mean_ci([1.0, 2.0, 3.0])[1])
    assert math.isnan(s["sd_bed"]) and math.isnan(s["sd_footprint"])


def test_bands_and_agreement():
    assert band_contains(37.0, 1.2, 32.0, 36.0)       # the CI reaches the band
    assert not band_contains(37.0, 0.5, 32.0, 36.0)
    assert band_contains(34.0, float("nan"), 32.0, 36.0)
    assert agree((36.6, 0.8), (35.5, 0.8))
    assert not agree((36.6, 0.3), (35.0, 0.3))


def test_the_predicted_ci_of_an_ensemble_size_follows_from_the_two_components():
    from sinkenv.stats import predicted_ci

    assert predicted_ci(0.0, 1.0, 3, 4) == pytest.approx(t_factor(3) * 0.5 / math.sqrt(3))
    assert predicted_ci(1.0, 0.0, 5, 1) == pytest.approx(t_factor(5) / math.sqrt(5))
    # more footprints cannot beat the bed-to-bed scatter; more beds can
    from sinkenv.stats import bed_mean_sd

    assert bed_mean_sd(0.03, 0.04, 4) == pytest.approx(math.hypot(0.03, 0.02))
    assert predicted_ci(1.0, 1.0, 3, 100) > predicted_ci(1.0, 1.0, 6, 1)
