"""The DEM campaign distilled: sinkage from tabulated ensemble curves, in microseconds.

The env needs a sinkage model that costs microseconds and answers what the DEM answers. This
module turns a campaign (``sinkenv sweep`` rows, one per footprint, each a load-sinkage curve)
into a model of the sinkage as a function of load, slope, entry speed, soil and gravity, with
an uncertainty, and says how well it predicts slopes it has not seen.

Scaling: loads are taken as a fraction of the planet's bench peak, ``F* = F / (66 N g/9.81)``
(the same robot's weight share on any planet, as the study compared the Moon with the Earth),
and a gravity between two of the campaign's is interpolated linearly in ``log g`` at the same
``F*``. (A rigid cohesionless bed under loads scaled with g sinks the same; the gripper's
springs, which do not scale with g, make the curves of two gravities differ, smoothly.)

Four model classes, compared by :func:`leave_one_slope_out` on the campaign itself (the choice
is the measured one, recorded with the fitted model):

- ``"table"``: each campaign slope's ensemble mean curve, made monotone in load (pool-adjacent
  violators), on a common grid of ``F*``; across slopes a monotone-preserving cubic (PCHIP, C1)
  at each load; evaluated by bilinear interpolation on a 0.5-degree x ``F*`` grid tabulated at
  fit time (monotone in load by construction, smooth in slope to the grid).
- ``"smooth"``: as ``"table"``, but across slopes a cubic smoothing spline (Reinsch's
  criterion: the spline passes the campaign slopes within their standard errors, chi-square
  equal to the number of slopes) instead of an interpolant. The campaign's ensemble means carry
  their beds' scatter (a few percent); an interpolant reproduces it, the smoother averages it
  over neighbouring slopes.
- ``"power"``: each slope's curve fitted by ``z = a F*^n`` (least squares on the logs), and
  ``log a``, ``n`` interpolated across slopes by PCHIP: two numbers a slope, smoother, biased
  where a curve is not a power law.
- ``"even"``: at each load, ``log z`` a polynomial in ``tan^2(slope)`` of degree
  :data:`EVEN_DEGREE` (least squares over the campaign slopes). Three pieces of physics the
  interpolants ignore: the gripper and the bed are mirror-symmetric, so the sinkage is an
  even, smooth function of the slope, flat at 0 deg (a spline treats 0 deg as an end and
  bends there); the slope enters the statics through ``tan`` (the downslope share of the
  load); the beds' scatter is a fraction of the depth, so it is fitted on the logs (which
  also keeps the sinkage positive). A smoother with four numbers a load across the slopes.

Uncertainty: the stated half-width (95 %) at a point is ``hypot(ci, e z)``: ``ci`` the
campaign ensemble's CI there (interpolated like the mean; its bed scatter pooled over the
sheet's slopes, :func:`pooled_ci`, so that a case of 2 or 3 beds is not given t = 12.7 or
4.3), ``e`` the model's relative
interpolation error, measured at fit time by leaving out each interior slope of the data it
is given (a 95 % quantile of the relative misses). Outside the campaign's domain the model
warns within 10 % of a bound and refuses beyond, naming the bound.

Slope failure comes from the campaign: a case whose every bed failed (the surface kept
flowing, :mod:`sinkenv.slope_verdict`) is a failed slope; the model fails from the midpoint
between the last standing and the first failed campaign slope on.
"""
from __future__ import annotations

import bisect
import json
import math
import warnings
from dataclasses import asdict, dataclass, field
from functools import lru_cache
from pathlib import Path
from typing import Iterable, Sequence

import numpy as np

from sinkenv.constants import BENCH_PEAK_LOAD, GRAVITY

EARTH_G = GRAVITY["earth"]

#: the model classes :func:`fit` knows
MODEL_CLASSES = ("table", "smooth", "power", "even")
#: the degree in tan^2(slope) of the ``even`` class's log-sinkage at each load; chosen by the
#: leave-one-slope-out misses on the Toyoura/Earth slow tranche (2: 10.8 / 28.0 % mean / max,
#: underfit; 3: 3.8 / 9.5 %; 4: 8.7 / 50.9 %, overfit): fewer slopes than degree + 2 lower it
EVEN_DEGREE = 3
#: how far past a bound of the campaign the model warns instead of refusing (fraction)
WARN_MARGIN = 0.10
#: past a bound by less than this (relative), a value is the bound itself, silently: the
#: curves' own sampling (the fast entry's first logged load is 5.00013 N for the 5 N preload)
SAME_AS_BOUND = 1e-4
#: the slope grid the table model is tabulated on, deg
SLOPE_STEP = 0.5
#: points of the common F* grid every curve is put on
N_LOAD = 40
#: the loads (F*) the cross-validation scores: the env's, its robot's share x (1 +- 0.5), the
#: widest payload jitter it takes (below, the sinkage is a few millimetres, the footprints'
#: own scatter, and a relative miss there says nothing about a footstep)
CV_F_STAR = (0.5, 1.5)
#: the cross-validation targets (issue 20): mean and max relative miss, percent
CV_TARGETS = {"mean_abs_percent": 5.0, "max_abs_percent": 10.0}


# ---------------------------------------------------------------------------------------------
# the campaign as ensemble curves
# ---------------------------------------------------------------------------------------------
@dataclass
class EnsembleCurve:
    """One campaign case: the mean over beds of the load-sinkage curve, on an ``F*`` grid.

    ``f_star`` load / the planet's bench peak; ``mean_mm`` and ``ci_mm`` (95 % half-width over
    beds; nan with one bed) at each; ``failed``: every bed of the case was a slope failure
    (``mean_mm`` then empty). ``sd_mm`` and ``beds_at``: the bed means' standard deviation
    (nan with one bed) and how many beds reached each load (where a campaign's rows give them;
    the sheet pools the scatter of its slopes from them, :func:`pooled_ci`)."""

    soil: str
    gravity: float
    entry: str
    slope_deg: float
    f_star: list[float]
    mean_mm: list[float]
    ci_mm: list[float]
    n_beds: int
    failed: bool = False
    sd_mm: list[float] = field(default_factory=list)
    beds_at: list[int] = field(default_factory=list)


def pool_adjacent_violators(y: Sequence[float]) -> np.ndarray:
    """The non-decreasing sequence closest to ``y`` in least squares (isotonic regression)."""
    vals: list[float] = []
    sizes: list[int] = []
    for v in np.asarray(y, dtype=float):
        vals.append(float(v))
        sizes.append(1)
        while len(vals) > 1 and vals[-2] > vals[-1]:
            n = sizes[-2] + sizes[-1]
            vals[-2] = (vals[-2] * sizes[-2] + vals[-1] * sizes[-1]) / n
            sizes[-2] = n
            vals.pop()
            sizes.pop()
    return np.repeat(vals, sizes)


def peak_load(gravity: float) -> float:
    """The planet's bench peak, N (66 N x g / 9.81): the unit of ``F*``."""
    return BENCH_PEAK_LOAD * gravity / EARTH_G


def ensemble_curves(rows: Iterable[dict], n_load: int = N_LOAD) -> list[EnsembleCurve]:
    """The campaign's cases from ``sinkenv sweep`` rows (a row per bed or per footprint).

    Rows of one case (soil, gravity, entry, slope) are grouped by bed seed; each footprint's
    curve is put on a common ``F*`` grid (linear interpolation; the grid spans what every
    finished row of the case covers), a bed's curve is its footprints' mean, and the case's is
    the mean over beds with a Student-t CI over beds (:func:`sinkenv.stats.mean_ci`). A case
    whose rows are all slope failures is ``failed``.

    An error row that kept the curve it had measured before it stopped (a blow-up or an edge
    of the box past some load: ``curve`` filled) counts at the loads it reached and no
    further: there a bed's mean is over its footprints that reached the load, and a bed none
    of whose footprints did is left out (``n_beds`` counts the beds at the grid's start).
    Above such a stop the mean is over the footprints that went on, which may be the
    shallower ones: the datasheet lists the stops. Error rows without a curve are skipped."""
    from sinkenv.constants import gravity_value
    from sinkenv.stats import mean_ci

    cases: dict[tuple, dict] = {}
    for r in rows:
        partial = r["status"] == "error"
        if partial and not r.get("curve"):
            continue
        g = gravity_value(r["gravity"])
        key = (r["soil"], g, r["entry"], float(r["slope_deg"]))
        beds = cases.setdefault(key, {})
        if r["status"] == "slope_failure":
            continue
        curve = json.loads(r["curve"])
        f = np.asarray(curve["load_N"], float) / peak_load(g)
        z = np.asarray(curve["sinkage_mm"], float)
        if partial and f.size < 2:
            continue
        beds.setdefault(int(r["seed"]), []).append((f, z, partial))
    out = []
    for (soil, g, entry, slope), beds in sorted(cases.items()):
        if not beds:  # every row of the case a slope failure
            out.append(EnsembleCurve(soil, g, entry, slope, [], [], [], 0, failed=True))
            continue
        curves = [c for fps in beds.values() for c in fps]
        finished = [c for c in curves if not c[2]] or curves
        lo = max(f[0] for f, _, _ in curves)
        hi = min(f[-1] for f, _, _ in finished)
        grid = np.linspace(lo, hi, n_load)
        mean, ci, sd, count = [], [], [], []
        for x in grid:
            bed_means = [np.mean([np.interp(x, f, z) for f, z, _ in fps if f[-1] >= x - 1e-12])
                         for fps in beds.values() if any(f[-1] >= x - 1e-12 for f, _, _ in fps)]
            m, c = mean_ci(bed_means)
            mean.append(m)
            ci.append(c)
            sd.append(float(np.std(bed_means, ddof=1)) if len(bed_means) > 1 else math.nan)
            count.append(len(bed_means))
        out.append(EnsembleCurve(soil, g, entry, slope, grid.tolist(), mean, ci, len(beds),
                                 sd_mm=sd, beds_at=count))
    return out


def pooled_ci(curves: Sequence[EnsembleCurve], f: np.ndarray,
              means: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
    """The 95 % half-widths of the ``means`` (one row per curve of ``curves``, on the ``F*``
    grid ``f``) from the bed scatter pooled over the curves (one sheet's slopes), with the
    degrees of freedom at each load; None where fewer than two curves have two beds.

    A case's own CI over 3 beds has 2 degrees of freedom (t = 4.30; 12.7 over 2 beds). The
    campaign's bed means scatter by the same fraction of their case's mean at every slope
    (Bartlett's test over the Toyoura/Earth x5 cases at the bench peak: p = 0.8,
    docs/validation.md "Scatter"), so at each load the cases' relative variances pool, weighted
    by their degrees of freedom, ``s^2 = sum (B_i - 1) (sd_i / m_i)^2 / sum (B_i - 1)``, and a
    case of B beds has the half-width ``t_df s m / sqrt(B)`` (the statistic of
    :func:`sinkenv.campaign_table.pooled_ci_percent`, here at every load). Where fewer than 2
    degrees of freedom pool (near the preload, where the sinkage is zero) the half-width is nan."""
    from sinkenv.stats import t_factor

    usable = [c for c in curves if c.sd_mm and c.n_beds > 1]
    if len(usable) < 2:
        return None
    out = np.full(means.shape, math.nan)
    dfs = np.zeros(len(f), dtype=int)

    def beds_at(c: EnsembleCurve, x: float) -> int:  # the beds that reached load x
        return int(np.interp(x, c.f_star, c.beds_at)) if c.beds_at else c.n_beds

    for k, x in enumerate(f):
        var = df = 0.0
        for c in usable:
            z = float(np.interp(x, c.f_star, c.mean_mm))
            n = beds_at(c, x)
            if n > 1 and z > 1e-9:
                var += (n - 1) * (float(np.interp(x, c.f_star, np.nan_to_num(c.sd_mm))) / z) ** 2
                df += n - 1
        dfs[k] = int(df)
        if df < 2:
            continue
        t_sd = t_factor(int(df) + 1) * math.sqrt(var / df)  # t on df degrees of freedom
        for i, c in enumerate(curves):
            out[i, k] = t_sd * means[i, k] / math.sqrt(max(beds_at(c, x), 1))
    return out, dfs


# ---------------------------------------------------------------------------------------------
# the model
# ---------------------------------------------------------------------------------------------
@dataclass
class _Sheet:
    """One (soil, entry, gravity) of the model: a table over slope x F*."""

    slopes: list[float]          # the tabulated slope grid, deg
    f_star: list[float]          # the common F* grid
    mean_mm: list[list[float]]   # [slope][f*]
    ci_mm: list[list[float]]     # [slope][f*]
    fail_from_deg: float | None  # slope failure from here on (None: never in the campaign)
    campaign_slopes: list[float]
    #: degrees of freedom of the pooled bed scatter ``ci_mm`` is from, at the bench peak
    #: (:func:`pooled_ci`); None: each campaign case's own CI over its beds
    ci_pooled_df: int | None = None


def _cell(grid: list[float], x: float) -> tuple[int, float]:
    """(i, t): x lies at fraction t between grid[i] and grid[i + 1] (clipped to the grid)."""
    n = len(grid)
    if n == 1:
        return 0, 0.0
    i = bisect.bisect_right(grid, x) - 1
    i = 0 if i < 0 else (n - 2 if i > n - 2 else i)
    t = (x - grid[i]) / (grid[i + 1] - grid[i])
    return i, (0.0 if t < 0.0 else (1.0 if t > 1.0 else t))


def _bilinear(sheet: _Sheet, slope: float, f_star: float) -> tuple[float, float]:
    """Bilinear (slope, F*) value of the sheet's mean and CI, mm."""
    i, ts = _cell(sheet.slopes, slope)
    j, tf = _cell(sheet.f_star, f_star)
    i1 = i + 1 if len(sheet.slopes) > 1 else i
    out = []
    for table in (sheet.mean_mm, sheet.ci_mm):
        a, b = table[i], table[i1]
        out.append((1 - ts) * ((1 - tf) * a[j] + tf * a[j + 1])
                   + ts * ((1 - tf) * b[j] + tf * b[j + 1]))
    return out[0], out[1]


def _gravity_weights(gs: list[float], g: float) -> tuple[tuple[float, float], ...]:
    """The campaign gravities ``gs`` (sorted) that ``g`` (inside them) is interpolated between,
    linearly in log g, with their weights: ``((1, g_k),)`` at a campaign gravity."""
    k = bisect.bisect_left(gs, g)
    if k < len(gs) and gs[k] == g:
        return ((1.0, gs[k]),)
    t = (math.log(g) - math.log(gs[k - 1])) / (math.log(gs[k]) - math.log(gs[k - 1]))
    return ((1.0 - t, gs[k - 1]), (t, gs[k]))


@dataclass
class DistilledSinkage:
    """The distilled model: ``sinkage(load, slope_deg, gravity, speed, soil)``; see the module
    docstring. Build it with :func:`fit`; :meth:`save` / :meth:`load` keep it as JSON."""

    model_class: str
    sheets: dict[str, _Sheet]            # key "soil|entry|g"
    relative_error: float                # e of the uncertainty (95 % quantile, fit data)
    provenance: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        # lookups the footstep makes, precomputed: (soil, entry) -> sorted gravities, and the
        # sheets by (soil, entry, g)
        self._by = {}
        self._gs: dict[tuple[str, str], list[float]] = {}
        for k, sheet in self.sheets.items():
            soil, entry, g = k.split("|")
            self._by[(soil, entry, float(g))] = sheet
            self._gs.setdefault((soil, entry), []).append(float(g))
        for v in self._gs.values():
            v.sort()
        self._soils = sorted({s for s, _ in self._gs})

    @property
    def soils(self) -> list[str]:
        """The soils the campaign holds, sorted (a footstep on another is refused)."""
        return list(self._soils)

    def gravities(self, soil: str, entry: str = "slow") -> list[float]:
        """The campaign's gravities (m/s^2, ascending) for ``soil`` and ``entry``; empty where
        the campaign has no such rows."""
        return list(self._gs.get((soil, entry), []))

    # -- evaluation ---------------------------------------------------------------------------
    @staticmethod
    def _bounded(name: str, value: float, lo: float, hi: float, unit: str,
                 warn: bool = True) -> float:
        """``value`` clipped into [lo, hi]: a warning (unless ``warn`` is False) within
        :data:`WARN_MARGIN` of the domain's width past a bound (of the bound itself where the
        domain is one value), a ValueError naming the bound further."""
        if lo <= value <= hi:
            return value
        if not math.isfinite(value):
            raise ValueError(f"{name} must be finite, got {value!r}")
        margin = WARN_MARGIN * ((hi - lo) if hi > lo else abs(hi))
        bound, past = (lo, lo - value) if value < lo else (hi, value - hi)
        if past <= SAME_AS_BOUND * max(1.0, abs(bound)):
            return bound
        if past > margin:
            raise ValueError(f"{name} = {value:g} {unit} is outside the campaign's domain "
                             f"[{lo:g}, {hi:g}] {unit} by more than {100 * WARN_MARGIN:.0f} % "
                             f"(bound {bound:g} {unit})")
        if warn:
            warnings.warn(f"{name} = {value:g} {unit} is past the campaign's bound {bound:g} "
                          f"{unit} (within {100 * WARN_MARGIN:.0f} %): the value at the bound is "
                          "used", stacklevel=4)
        return bound

    def sinkage(self, load: float, slope_deg: float, gravity: float = EARTH_G,
                speed: float = 0.0, soil: str = "toyoura",
                check: bool = True) -> tuple[float, float, bool]:
        """(sinkage m, its 95 % half-width m, slope failed) of one footstep: ``load`` N on
        ``slope_deg``, under ``gravity`` m/s^2, at entry ``speed`` (0 the bench's slow entry,
        1 its fast one; linear between), zero at the planet's preload (5 N x g / 9.81).
        ``check=False``: no warning near the domain's bounds (a caller that checked its whole
        range once, :meth:`check_domain`); a value far outside is refused either way."""
        speed = self._bounded("speed", float(speed), 0.0, 1.0, "", check)
        if speed <= 0.0:
            z, u, failed = self._entry_value(load, slope_deg, gravity, soil, "slow", check)
        elif speed >= 1.0:
            z, u, failed = self._entry_value(load, slope_deg, gravity, soil, "fast", check)
        else:
            z0, u0, f0 = self._entry_value(load, slope_deg, gravity, soil, "slow", check)
            z1, u1, f1 = self._entry_value(load, slope_deg, gravity, soil, "fast", check)
            failed = f0 or f1
            z, u = (1 - speed) * z0 + speed * z1, (1 - speed) * u0 + speed * u1
        return (math.nan, math.nan, True) if failed else (1e-3 * z, 1e-3 * u, False)

    def _entry_value(self, load, slope_deg, gravity, soil, entry, warn=True):
        gs = self._gs.get((soil, entry))
        if gs is None:
            if soil not in self._soils:
                raise ValueError(f"soil must be one of the campaign's {self._soils}, got {soil!r}")
            held = sorted(e for s, e in self._gs if s == soil)
            speed = "0 (the slow entry)" if held == ["slow"] else "1 (the fast entry)"
            raise ValueError(f"speed: the campaign holds the {' and '.join(held)} entry of "
                             f"{soil} only, so the speed must be {speed} (the env: give "
                             f"step_speed_range to match)")
        g = self._bounded("gravity", float(gravity), gs[0], gs[-1], "m/s^2", warn)
        f_star = float(load) / peak_load(g)
        slope = float(slope_deg)
        m = c = 0.0
        for w, gk in _gravity_weights(gs, g):
            sheet = self._by[(soil, entry, gk)]
            if sheet.fail_from_deg is not None:
                if slope >= sheet.fail_from_deg:
                    return math.nan, math.nan, True
                s = self._bounded("slope_deg", slope, sheet.campaign_slopes[0],
                                  sheet.fail_from_deg, "deg", warn)
                if warn and s > sheet.campaign_slopes[-1]:  # past the last standing slope
                    warnings.warn(f"slope_deg = {slope:g} deg is past the campaign's last "
                                  f"standing slope {sheet.campaign_slopes[-1]:g} deg (it fails "
                                  f"from {sheet.fail_from_deg:g}): the value at "
                                  f"{sheet.campaign_slopes[-1]:g} deg is used", stacklevel=3)
            else:
                s = self._bounded("slope_deg", slope, sheet.campaign_slopes[0],
                                  sheet.campaign_slopes[-1], "deg", warn)
            f = self._bounded("load / planet's bench peak", f_star, sheet.f_star[0],
                              sheet.f_star[-1], "", warn)
            mk, ck = _bilinear(sheet, s, f)
            m += w * mk
            c += w * (ck if ck == ck else 0.0)
        return m, math.hypot(c, self.relative_error * m), False

    def slow_row_mm(self, load: float, slopes: Sequence[float], gravity: float,
                    soil: str) -> list[float]:
        """The slow-entry sinkage (mm, before any scatter; ``inf`` where the slope fails) at
        one ``load`` and ``gravity`` on each of ``slopes``: the env's per-candidate nominal
        sinkage, several lookups sharing their load and gravity work. The load and gravity
        must lie in the campaign's domain (the env checks them when it is made); a slope
        between the last standing campaign slope and the failure takes the standing value,
        silently (an observation, not a prediction to warn about)."""
        gs = self._gs.get((soil, "slow"))
        if gs is None:
            raise ValueError(f"soil must be one of the campaign's {self._soils} with its slow "
                             f"entry, got {soil!r}")
        g = min(max(float(gravity), gs[0]), gs[-1])
        f_star = float(load) / peak_load(g)
        out = [0.0] * len(slopes)
        for w, gk in _gravity_weights(gs, g):
            sheet = self._by[(soil, "slow", gk)]
            fail, top = sheet.fail_from_deg, sheet.campaign_slopes[-1]
            j, tf = _cell(sheet.f_star, f_star)
            uf = 1.0 - tf
            table, grid, n = sheet.mean_mm, sheet.slopes, len(sheet.slopes)
            for q, slope in enumerate(slopes):
                if fail is not None and slope >= fail:
                    out[q] = math.inf
                    continue
                i, ts = _cell(grid, slope if slope < top else top)
                a, b = table[i], table[i + 1 if n > 1 else i]
                out[q] += w * ((1.0 - ts) * (uf * a[j] + tf * a[j + 1])
                               + ts * (uf * b[j] + tf * b[j + 1]))
        return out

    def check_domain(self, soil: str, gravities: Sequence[float], slope_range: tuple[float, float],
                     load_range: tuple[float, float], speed_range: tuple[float, float],
                     names: dict[str, str] | None = None, warn_hold: bool = True) -> None:
        """Refuse, naming the parameter, a use whose every step may leave the campaign's domain:
        a soil or an entry speed it does not hold, a gravity outside its gravities, a slope
        range past its highest slope (where no failure was seen above it), a load range past
        its ``F*`` at some gravity. ``names`` maps ``soil``, ``gravity``, ``slope_range``,
        ``load``, ``step_speed_range`` to the caller's parameter names (the env's).
        ``warn_hold=False``: no warning that slopes between the last standing slope and the
        failure take the standing slope's sinkage (a caller that documents that hold itself,
        as the env does)."""
        n = {k: k for k in ("soil", "gravity", "slope_range", "load", "step_speed_range")}
        n.update(names or {})
        entries = sorted(e for s, e in self._gs if s == soil)
        if not entries:
            raise ValueError(f"{n['soil']} must be one of the distilled model's soils "
                             f"{self._soils}, got {soil!r}")
        need = {"slow"} if speed_range[1] <= 0.0 else (
            {"fast"} if speed_range[0] >= 1.0 else {"slow", "fast"})
        if not need <= set(entries):
            allowed = "(0, 0), the slow entry" if entries == ["slow"] else "(1, 1), the fast entry"
            raise ValueError(f"{n['step_speed_range']} must be {allowed}: the campaign of the "
                             f"distilled model holds the {' and '.join(entries)} entry of {soil} "
                             f"only, got {tuple(speed_range)}")
        for entry in need:
            gs = self._gs[(soil, entry)]
            for g in gravities:
                if not gs[0] - 1e-9 <= g <= gs[-1] + 1e-9:
                    raise ValueError(f"{n['gravity']} {g:g} m/s^2 is outside the distilled "
                                     f"model's gravities [{gs[0]:g}, {gs[-1]:g}] m/s^2 for {soil}")
                sheet = self._nearest_sheet(soil, entry, g)
                top = sheet.fail_from_deg if sheet.fail_from_deg is not None else sheet.slopes[-1]
                if slope_range[0] < sheet.slopes[0] - 1e-9 or (
                        sheet.fail_from_deg is None and slope_range[1] > top + 1e-9):
                    raise ValueError(f"{n['slope_range']} must lie within the distilled model's "
                                     f"slopes [{sheet.slopes[0]:g}, {top:g}] deg for {soil} "
                                     f"({entry} entry; no slope failure was seen in its "
                                     f"campaign), got {tuple(slope_range)}")
                standing = sheet.campaign_slopes[-1]
                if warn_hold and sheet.fail_from_deg is not None and slope_range[1] > standing + 1e-9:
                    warnings.warn(f"{n['slope_range']} {tuple(slope_range)} reaches past the "
                                  f"distilled model's last standing slope {standing:g} deg for "
                                  f"{soil} ({entry} entry; it fails from "
                                  f"{sheet.fail_from_deg:g}): steps between take the "
                                  f"{standing:g}-deg sinkage", stacklevel=3)
                lo, hi = (x / peak_load(g) for x in load_range)
                if lo < sheet.f_star[0] - 1e-9 or hi > sheet.f_star[-1] + 1e-9:
                    raise ValueError(f"{n['load']} {load_range[0]:.3g} to {load_range[1]:.3g} N "
                                     f"at {g:g} m/s^2 is outside the distilled model's "
                                     f"{sheet.f_star[0] * peak_load(g):.3g} to "
                                     f"{sheet.f_star[-1] * peak_load(g):.3g} N")

    def fail_from(self, soil: str, entry: str, gravity: float) -> float | None:
        """The slope (deg) from which the model calls a slope failure at ``gravity`` (the
        nearest campaign gravity's sheet), or None where the campaign saw none."""
        if (soil, entry) not in self._gs:
            return None
        return self._nearest_sheet(soil, entry, gravity).fail_from_deg

    def _nearest_sheet(self, soil: str, entry: str, gravity: float) -> _Sheet:
        """The sheet of the campaign gravity nearest ``gravity`` in log g (the scale the model
        interpolates gravity on)."""
        g = min(self._gs[(soil, entry)], key=lambda x: abs(math.log(x) - math.log(gravity)))
        return self._by[(soil, entry, g)]

    # -- storage ------------------------------------------------------------------------------
    def save(self, path: str | Path) -> Path:
        from sinkenv.io import write_json_atomic

        doc = {"model_class": self.model_class, "relative_error": self.relative_error,
               "provenance": self.provenance,
               "sheets": {k: asdict(v) for k, v in self.sheets.items()}}
        return write_json_atomic(path, doc)

    @classmethod
    def load(cls, path: str | Path) -> "DistilledSinkage":
        doc = json.loads(Path(path).read_text())
        return cls(doc["model_class"], {k: _Sheet(**v) for k, v in doc["sheets"].items()},
                   float(doc["relative_error"]), doc.get("provenance", {}))


# ---------------------------------------------------------------------------------------------
# fitting
# ---------------------------------------------------------------------------------------------
def _across_slopes(slopes: np.ndarray, values: np.ndarray, grid: np.ndarray) -> np.ndarray:
    """Each column of ``values`` (one row per campaign slope) carried onto the slope ``grid``
    by PCHIP (linear with two slopes, constant with one)."""
    from scipy.interpolate import PchipInterpolator

    if len(slopes) == 1:
        return np.repeat(values, len(grid), axis=0)
    if len(slopes) == 2:
        return np.stack([np.interp(grid, slopes, values[:, k]) for k in range(values.shape[1])],
                        axis=1)
    return PchipInterpolator(slopes, values, axis=0)(grid)


def _smoothed_across_slopes(slopes: np.ndarray, values: np.ndarray, se: np.ndarray,
                            grid: np.ndarray) -> np.ndarray:
    """Each column of ``values`` carried onto the slope ``grid`` by a cubic smoothing spline
    with Reinsch's criterion (``scipy.interpolate.UnivariateSpline``, weights 1/SE,
    ``s`` = the number of slopes). ``se`` is each value's standard error; a column's relative
    SEs are pooled (three beds give each slope's SE to no better than a factor of two, so one
    slope's lucky agreement must not pin the curve), weights ``1 / (pooled * value)``. Fewer
    than four slopes: PCHIP."""
    from scipy.interpolate import UnivariateSpline

    if len(slopes) < 4:
        return _across_slopes(slopes, values, grid)
    out = np.empty((len(grid), values.shape[1]))
    for k in range(values.shape[1]):
        y = values[:, k]
        pos = y > 1e-9
        rel = se[pos, k] / y[pos]
        rel = rel[np.isfinite(rel) & (rel > 0)]
        if not rel.size or not pos.all():  # at the preload (zero), or no scatter measured
            out[:, k] = _across_slopes(slopes, y[:, None], grid)[:, 0]
            continue
        w = 1.0 / (math.sqrt(float(np.mean(rel**2))) * y)
        out[:, k] = UnivariateSpline(slopes, y, w=w, k=3, s=len(slopes))(grid)
    return out


def _even_across_slopes(slopes: np.ndarray, values: np.ndarray, grid: np.ndarray,
                        degree: int = EVEN_DEGREE) -> np.ndarray:
    """The ``even`` class: each column of ``values`` fitted by ``log z = sum_k c_k tan^2k(s)``,
    k = 0 .. ``degree`` (least squares over the slopes), evaluated on the slope ``grid``. The
    degree drops to keep one more slope than coefficients (PCHIP below one); a column with a
    zero (the preload) is carried by PCHIP."""
    degree = min(degree, len(slopes) - 2)
    if degree < 1:
        return _across_slopes(slopes, values, grid)
    t2, t2g = np.tan(np.radians(slopes)) ** 2, np.tan(np.radians(grid)) ** 2
    basis = np.vander(t2, degree + 1, increasing=True)
    basis_grid = np.vander(t2g, degree + 1, increasing=True)
    out = np.empty((len(grid), values.shape[1]))
    for k in range(values.shape[1]):
        y = values[:, k]
        if np.any(y <= 1e-9):
            out[:, k] = _across_slopes(slopes, y[:, None], grid)[:, 0]
            continue
        coef = np.linalg.lstsq(basis, np.log(y), rcond=None)[0]
        out[:, k] = np.exp(basis_grid @ coef)
    return out


def _power_curves(f: np.ndarray, means: np.ndarray, slopes: np.ndarray,
                  grid: np.ndarray) -> np.ndarray:
    """The ``power`` class: z = a F*^n fitted per slope (logs, z > 0 only), log a and n
    carried across slopes by PCHIP, evaluated on the F* grid."""
    params = []
    for z in means:
        ok = z > 1e-6
        if ok.sum() < 2:
            raise ValueError("the power model needs at least two positive sinkages a curve")
        n, log_a = np.polyfit(np.log(f[ok]), np.log(z[ok]), 1)
        params.append((log_a, n))
    p = _across_slopes(slopes, np.array(params), grid)
    return np.exp(p[:, :1]) * f[None, :] ** p[:, 1:2]


def _sheet(curves: list[EnsembleCurve], model_class: str) -> _Sheet:
    """One (soil, entry, gravity) sheet from its campaign slopes."""
    from sinkenv.stats import t_factor

    standing = sorted((c for c in curves if not c.failed), key=lambda c: c.slope_deg)
    failed = sorted(c.slope_deg for c in curves if c.failed)
    if not standing:
        raise ValueError(f"every slope of {curves[0].soil}/{curves[0].entry}/g "
                         f"{curves[0].gravity:g} failed: nothing to fit")
    lo = max(c.f_star[0] for c in standing)
    hi = min(c.f_star[-1] for c in standing)
    f = np.linspace(lo, hi, N_LOAD)
    slopes = np.array([c.slope_deg for c in standing])
    means = np.array([pool_adjacent_violators(np.interp(f, c.f_star, c.mean_mm))
                      for c in standing])
    cis = np.array([np.interp(f, c.f_star, np.nan_to_num(c.ci_mm, nan=0.0)) for c in standing])
    ses = cis / np.array([[t_factor(c.n_beds) if c.n_beds > 1 else np.inf] for c in standing])
    s_grid = np.arange(slopes[0], slopes[-1] + 1e-9, SLOPE_STEP)
    if s_grid[-1] < slopes[-1]:
        s_grid = np.append(s_grid, slopes[-1])
    if model_class == "table":
        table = _across_slopes(slopes, means, s_grid)
    elif model_class == "smooth":
        table = _smoothed_across_slopes(slopes, means, ses, s_grid)
    elif model_class == "power":
        table = _power_curves(f, means, slopes, s_grid)
    elif model_class == "even":
        table = _even_across_slopes(slopes, means, s_grid)
    else:
        raise ValueError(f"model_class must be one of {MODEL_CLASSES}, got {model_class!r}")
    table = np.array([pool_adjacent_violators(row) for row in table])  # monotone in load
    pooled = pooled_ci(standing, f, means)
    pooled_df = None
    if pooled is not None:  # the slopes' pooled bed scatter, the cases' own CI where none pools
        cis = np.where(np.isfinite(pooled[0]), pooled[0], cis)
        pooled_df = int(pooled[1][int(np.argmin(np.abs(f - 1.0)))])
    ci = np.clip(_across_slopes(slopes, cis, s_grid), 0.0, None)
    above = [s for s in failed if s > slopes[-1]]
    fail_from = 0.5 * (slopes[-1] + above[0]) if above else None
    return _Sheet(s_grid.tolist(), f.tolist(), table.tolist(), ci.tolist(), fail_from,
                  slopes.tolist(), pooled_df)


def _key(soil: str, entry: str, g: float) -> str:
    return f"{soil}|{entry}|{g!r}"


def _groups(curves: list[EnsembleCurve]) -> dict[str, list[EnsembleCurve]]:
    out: dict[str, list[EnsembleCurve]] = {}
    for c in curves:
        out.setdefault(_key(c.soil, c.entry, c.gravity), []).append(c)
    return out


def fit(curves: list[EnsembleCurve], model_class: str = "table",
        provenance: dict | None = None, relative_error: float | None = None) -> DistilledSinkage:
    """The model of ``model_class`` on the campaign ``curves``; its ``relative_error`` is
    measured by leaving out each interior slope of these curves (unless given)."""
    if model_class not in MODEL_CLASSES:
        raise ValueError(f"model_class must be one of {MODEL_CLASSES}, got {model_class!r}")
    groups = _groups(curves)
    sheets = {k: _sheet(v, model_class) for k, v in groups.items()}
    if relative_error is None:
        misses = [m for v in groups.values() for m in _group_misses(v, model_class)[0]]
        relative_error = _quantile95(misses)
    return DistilledSinkage(model_class, sheets, relative_error, provenance or {})


def _quantile95(misses: list[float]) -> float:
    return float(np.quantile(np.abs(misses), 0.95)) if misses else 0.0


def _points(held: EnsembleCurve, sheet: _Sheet, f_range: tuple[float, float] = CV_F_STAR):
    """The held-out curve's points that a miss is measured at: the loads ``f_range`` (F*;
    :data:`CV_F_STAR`, the env's) inside the sheet's, past the first half millimetre (the
    curve's zero at the preload makes relative misses meaningless there)."""
    lo, hi = max(f_range[0], sheet.f_star[0]), min(f_range[1], sheet.f_star[-1])
    for f, z in zip(held.f_star, held.mean_mm):
        if z > 0.5 and lo - 1e-12 <= f <= hi + 1e-12:
            yield f, z


def _group_misses(own: list[EnsembleCurve], model_class: str,
                  f_range: tuple[float, float] = CV_F_STAR):
    """Leave each interior standing slope of one (soil, entry, gravity) out: the relative
    misses (model - DEM) / DEM at its loads in ``f_range``, all together and per held-out
    curve."""
    standing = sorted((c for c in own if not c.failed), key=lambda c: c.slope_deg)
    out, per = [], []
    for held in standing[1:-1]:
        sheet = _sheet([c for c in own if c is not held], model_class)
        rel = [(_bilinear(sheet, held.slope_deg, f)[0] - z) / z
               for f, z in _points(held, sheet, f_range)]
        out += rel
        per.append((held, sheet, rel))
    return out, per


def leave_one_slope_out(curves: list[EnsembleCurve], model_class: str = "table",
                        f_range: tuple[float, float] = CV_F_STAR) -> dict:
    """Leave-one-slope-out cross-validation: each interior campaign slope is left out and the
    model fitted to the rest predicts its curve. Reports the relative misses against the DEM's
    ensemble means at the loads ``f_range`` (F*; :data:`CV_F_STAR`, the env's): mean and max
    over loads and slopes, per held-out slope at its loads and at the bench peak; and how
    often the stated uncertainty covers the held-out mean (the model fitted without the
    slope, its ``e`` measured on what that model was given). ``noise_floor_percent`` is the
    mean miss a perfect model would have, from the held-out means' own noise (E|N(0, SE)| =
    0.8 SE, SE their CI over t): a mean miss near it is as good as the campaign can tell."""
    from sinkenv.stats import t_factor

    groups = _groups(curves)
    by_group = {k: _group_misses(v, model_class, f_range) for k, v in groups.items()}
    report, misses, floor = [], [], []
    covered = total = 0
    for k, (_, per) in by_group.items():
        others = [m for k2, (rel2, _) in by_group.items() if k2 != k for m in rel2]
        for held, sheet, rel in per:
            if not rel:
                continue
            misses += rel
            inner = _group_misses([c for c in groups[k] if c is not held], model_class,
                                  f_range)[0]
            e = _quantile95(others + inner)
            for f, z in _points(held, sheet, f_range):
                m, c = _bilinear(sheet, held.slope_deg, f)
                covered += abs(m - z) <= math.hypot(c, e * m)
                total += 1
            # the miss a perfect model would have: the held-out mean's own noise, E|N(0, SE)|
            se = [np.interp(f, held.f_star, held.ci_mm) / z / t_factor(held.n_beds)
                  for f, z in _points(held, sheet, f_range)] if held.n_beds > 1 else []
            floor += [math.sqrt(2 / math.pi) * x for x in se]
            at_peak = _bilinear(sheet, held.slope_deg, 1.0)[0]
            z_peak = float(np.interp(1.0, held.f_star, held.mean_mm))
            report.append({"soil": held.soil, "entry": held.entry, "gravity": held.gravity,
                           "slope_deg": held.slope_deg,
                           "mean_abs_percent": 100 * float(np.mean(np.abs(rel))),
                           "max_abs_percent": 100 * float(np.max(np.abs(rel))),
                           "peak_percent": 100 * (at_peak - z_peak) / z_peak,
                           "se_percent": 100 * float(np.mean(se)) if se else None})
    return {"model_class": model_class, "f_star_range": list(f_range), "held_out": report,
            "mean_abs_percent": 100 * float(np.mean(np.abs(misses))) if misses else None,
            "max_abs_percent": 100 * float(np.max(np.abs(misses))) if misses else None,
            "noise_floor_percent": 100 * float(np.mean(floor)) if floor else None,
            "coverage": covered / total if total else None, "n_points": total}


# ---------------------------------------------------------------------------------------------
# the fitted model, as the package ships it
# ---------------------------------------------------------------------------------------------
#: the fitted model's file in ``models/`` (installed as ``sinkenv.models``)
DISTILLED_FILE = "distilled_model.json"


def distilled_path() -> Path:
    """``models/distilled_model.json`` (installed as ``sinkenv.models``)."""
    from sinkenv.terramechanics.fitted import models_path

    return models_path(DISTILLED_FILE)


def load_distilled(path: str | Path | None = None) -> DistilledSinkage:
    """The fitted model (``models/distilled_model.json`` unless ``path``), with a clear error
    naming the command that makes it when there is none."""
    path = Path(path) if path is not None else distilled_path()
    if not path.is_file():
        raise FileNotFoundError(f"no distilled model at {path}: fit one to a DEM campaign with "
                                "`sinkenv distill --sweep CAMPAIGN.csv` (docs/models.md)")
    return _load_cached(str(path), path.stat().st_mtime_ns)


@lru_cache(maxsize=4)
def _load_cached(path: str, _mtime: int) -> DistilledSinkage:
    return DistilledSinkage.load(path)


def target_score(cv: dict) -> float:
    """How far a cross-validation is from the targets: the larger of its mean miss over
    :data:`CV_TARGETS`' mean and its max miss over theirs (at most 1: both met)."""
    return max(cv["mean_abs_percent"] / CV_TARGETS["mean_abs_percent"],
               cv["max_abs_percent"] / CV_TARGETS["max_abs_percent"])


def distill(sweeps: Sequence[str | Path], model_class: str = "auto",
            out: str | Path | None = None, entries: Sequence[str] | None = None) -> dict:
    """Fit the distilled model to campaign tables (``sinkenv sweep`` CSVs) and save it.

    ``entries``: the entries to take from the tables (default: every one they hold), for
    example the slow entry alone while the fast one's tranche is still running.

    Every class is cross-validated (:func:`leave_one_slope_out`); ``"auto"`` keeps the one
    nearest the targets (:func:`target_score`: the worse of its mean and max miss, each over
    its target). The tables must share one code version (rows of two codes are
    two different chaotic histories, and maybe two physics). The saved provenance names the
    tables, their code version, the commit, the date and every class's cross-validation (at
    the env's loads, and at every load past half a millimetre), and the kept class's misses
    per held-out slope (``held_out``: where in the campaign the model is weakest). Returns
    ``{"model_class", "path", "cross_validation": {class: report}}``."""
    import time

    from sinkenv.campaign_table import read_campaign
    from sinkenv.io import git_commit

    if model_class not in MODEL_CLASSES + ("auto",):
        raise ValueError(f"model_class must be one of {MODEL_CLASSES + ('auto',)}, got {model_class!r}")
    rows, version = read_campaign(sweeps)
    if entries is not None:
        unknown = sorted(set(entries) - {"slow", "fast"})
        if unknown or not entries:
            raise ValueError(f"entries must be a non-empty subset of ('slow', 'fast'), got "
                             f"{list(entries)!r}")
        rows = [r for r in rows if r["entry"] in entries]
        if not rows:
            raise ValueError(f"the sweeps hold no rows of the entries {list(entries)}")
    curves = ensemble_curves(rows)
    cv = {mc: leave_one_slope_out(curves, mc) for mc in MODEL_CLASSES}
    cv_all = {mc: leave_one_slope_out(curves, mc, (0.0, math.inf)) for mc in MODEL_CLASSES}
    if model_class == "auto":
        scored = [mc for mc in MODEL_CLASSES if cv[mc]["mean_abs_percent"] is not None]
        if not scored:
            raise ValueError("the campaign has no interior slope to cross-validate on: it needs "
                             "at least three standing slopes of one soil, entry and gravity")
        model_class = min(scored, key=lambda mc: target_score(cv[mc]))
    provenance = {"sweeps": [str(p) for p in sweeps], "code_version": version,
                  "entries": sorted({r["entry"] for r in rows}),
                  "rows": len(rows), "commit": git_commit(), "date": time.strftime("%Y-%m-%d"),
                  "chosen_by": "target_score: the worse of the leave-one-slope-out mean and "
                               f"max miss over its target {CV_TARGETS}",
                  "cross_validation": {mc: {k: v for k, v in r.items() if k != "held_out"}
                                       for mc, r in cv.items()},
                  "cross_validation_all_loads": {
                      mc: {k: v for k, v in r.items() if k != "held_out"}
                      for mc, r in cv_all.items()},
                  "held_out": cv[model_class]["held_out"]}
    model = fit(curves, model_class, provenance)
    path = model.save(Path(out) if out is not None else distilled_path())
    _load_cached.cache_clear()
    return {"model_class": model_class, "path": str(path), "cross_validation": cv}


def campaign_cases(rows: Iterable[dict]) -> list[dict]:
    """The campaign's cases as bench case dicts (the ``sinkenv bench --json`` fields the plots
    and tables read): the ensemble mean curve over beds with its 95 % band, and the sinkage
    and its CI at the planet's bench peak (66 N x g / 9.81, interpolated on the curve, which
    may rise past it). A case whose beds all failed is ``{"failed": True}`` with no sinkage."""
    from sinkenv.restraint import DEFAULT_WRIST

    out = []
    for c in ensemble_curves(rows):  # a sweep runs every case on the default restraint
        case = {"backend": "dem", "entry": c.entry, "soil": c.soil, "gravity": c.gravity,
                "slope_deg": c.slope_deg, "mount": "turret", "wrist": DEFAULT_WRIST,
                "n_beds": c.n_beds, "failed": c.failed}
        if not c.failed:
            load = (np.asarray(c.f_star) * peak_load(c.gravity)).tolist()
            case.update(sinkage_mm=float(np.interp(1.0, c.f_star, c.mean_mm)),
                        sinkage_ci_mm=float(np.interp(1.0, c.f_star, c.ci_mm)),
                        curve={"load_N": load, "sinkage_mm": list(c.mean_mm),
                               "sinkage_ci_mm": list(c.ci_mm)})
        out.append(case)
    return out
