"""Ensemble statistics of chaotic DEM figures: means with Student-t confidence intervals.

A DEM result moves with the grain-scale history: another bed seed, another CPU (numba
compiles for the host, so rounding differs), another thread count of a non-associative sum.
A single run is one sample; a figure is a mean over independent runs with its confidence
interval, and a test asserts the band, not the sample.

Two-level ensembles (:func:`nested_summary`): several footprints on each of several
independently prepared beds. Footprints on one bed share its packing, so they are
correlated; the independent unit is the bed. The interval is therefore taken over the bed
means ``y_b`` (each the mean of ``F`` footprints), with ``B - 1`` degrees of freedom:

    mean = (1/B) sum_b y_b,        half-width = t_{1-a/2, B-1} s_y / sqrt(B)

``s_y^2`` estimates ``sigma_bed^2 + sigma_fp^2 / F``, so both variance components are in it
(the balanced one-way random-effects model; Searle, Casella & McCulloch, *Variance
Components*, 1992, ch. 3). The components themselves come from the ANOVA mean squares:
``sigma_fp^2 = MS_within`` and ``sigma_bed^2 = max(0, (MS_between - MS_within) / F)``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from scipy import stats as _st

#: confidence level of every interval sinkenv reports
CONFIDENCE = 0.95


def t_factor(n: int, level: float = CONFIDENCE) -> float:
    """Student-t quantile ``t_{(1+level)/2, n-1}`` for a mean of ``n`` samples (n >= 2)."""
    if n < 2:
        raise ValueError(f"a confidence interval needs at least 2 samples, got {n}")
    return float(_st.t.ppf(0.5 * (1.0 + level), n - 1))


def mean_ci(values: Sequence[float], level: float = CONFIDENCE) -> tuple[float, float]:
    """(mean, half-width of its ``level`` CI) of independent samples; the half-width is
    ``nan`` for a single sample (no scatter measured: the figure carries no interval)."""
    x = np.asarray(values, dtype=float)
    if x.size == 0:
        raise ValueError("mean_ci needs at least one value")
    if not np.all(np.isfinite(x)):
        raise ValueError(f"mean_ci got non-finite values: {x.tolist()}")
    if x.size == 1:
        return float(x[0]), float("nan")
    return float(x.mean()), t_factor(x.size, level) * float(x.std(ddof=1)) / math.sqrt(x.size)


def nested_summary(groups: Sequence[Sequence[float]], level: float = CONFIDENCE) -> dict:
    """Mean and CI of a two-level ensemble: ``groups[b]`` holds the footprint values on bed ``b``.

    Returns ``mean``, ``ci`` (half-width over the bed means, see the module docstring),
    ``bed_means``, ``n_beds``, ``n_footprints`` (per bed), ``sd_bed`` and ``sd_footprint``
    (the variance components' square roots; ``nan`` where not estimable), ``sd_total``
    (one footprint on a random bed). Unequal group sizes are allowed for the mean and CI;
    the components then use the mean group size (an approximation, said so here)."""
    if not groups or any(len(g) == 0 for g in groups):
        raise ValueError("nested_summary needs at least one bed, each with at least one footprint")
    arrays = [np.asarray(g, dtype=float) for g in groups]
    if not all(np.all(np.isfinite(a)) for a in arrays):
        raise ValueError("nested_summary got non-finite values")
    bed_means = np.array([a.mean() for a in arrays])
    mean, ci = mean_ci(bed_means, level)
    sizes = np.array([a.size for a in arrays])
    f = float(sizes.mean())
    ss_within = float(sum(((a - a.mean()) ** 2).sum() for a in arrays))
    df_within = int((sizes - 1).sum())
    ms_within = ss_within / df_within if df_within > 0 else float("nan")
    b = len(arrays)
    ms_between = (float((sizes * (bed_means - bed_means.mean()) ** 2).sum()) / (b - 1)
                  if b > 1 else float("nan"))
    var_fp = ms_within
    # nan where not estimable: one bed, or one footprint a bed (the components then mix)
    var_bed = (ms_between - ms_within) / f
    var_bed = max(0.0, var_bed) if math.isfinite(var_bed) else float("nan")
    return {"mean": mean, "ci": ci, "bed_means": bed_means.tolist(), "n_beds": b,
            "n_footprints": sizes.tolist(), "sd_bed": _sqrt_or_nan(var_bed),
            "sd_footprint": _sqrt_or_nan(var_fp), "sd_total": _sqrt_or_nan(var_bed + var_fp),
            "level": level}


def _sqrt_or_nan(v: float) -> float:
    return math.sqrt(v) if math.isfinite(v) else float("nan")


def band_contains(mean: float, ci: float, lo: float, hi: float) -> bool:
    """Whether the interval ``mean +- ci`` meets ``[lo, hi]`` (a stochastic figure agrees with
    a tolerance band when its CI reaches the band)."""
    if not math.isfinite(ci):
        ci = 0.0
    return mean + ci >= lo and mean - ci <= hi


def agree(a: tuple[float, float], b: tuple[float, float]) -> bool:
    """Whether two (mean, CI half-width) figures agree: the difference of the means lies within
    the root sum of squares of the half-widths (two independent ensembles)."""
    return abs(a[0] - b[0]) <= math.hypot(a[1], b[1])


def bed_mean_sd(sd_bed: float, sd_footprint: float, footprints: int) -> float:
    """How much the mean of ``footprints`` footprints on one bed scatters from bed to bed,
    given the two variance components: ``sqrt(sd_bed^2 + sd_footprint^2 / F)``."""
    return math.sqrt(sd_bed**2 + sd_footprint**2 / footprints)


def predicted_ci(sd_bed: float, sd_footprint: float, beds: int, footprints: int,
                 level: float = CONFIDENCE) -> float:
    """Half-width of the CI an ensemble of ``beds`` x ``footprints`` would have, given the two
    measured variance components: ``t_{beds-1} bed_mean_sd / sqrt(B)`` (to choose the default
    ensemble by measurement)."""
    return t_factor(beds, level) * bed_mean_sd(sd_bed, sd_footprint, footprints) / math.sqrt(beds)
