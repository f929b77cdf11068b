"""Pressure-sinkage of the gripper foot: Reece's form of Bekker's law, with the slope law.

Reece (1965), for a cohesionless soil, writes Bekker's pressure-sinkage law with the soil's
weight made explicit: ``p = rho g b k_phi' (z / b) ** n`` (``b`` the plate's smaller
dimension, here the relaxed gripper diameter D; ``k_phi'`` dimensionless). The foot is a
disc of area ``A = pi D^2 / 4`` carrying the vertical load ``W``; on a slope ``beta`` its
normal component ``W cos(beta)`` presses the sand, the bearing modulus is reduced by the
:class:`~sinkenv.terramechanics.slope_law.SlopeLaw`, and the sinkage is measured along the
vertical (``z_normal / cos(beta)``):

    z(W) = b / cos(beta) * (W cos(beta) / (A rho g b k_phi' f(beta))) ** (1/n)

Sinkage is read, as on the bench, from the 5 N preload: ``z(W) - z(W_preload)``. Gravity
enters through ``rho g``: the same robot mass on the Moon loads the foot 6 times less and the
sand resists 6 times less, so the sinkage is unchanged (the study's lunar observation).

Published Bekker sets for dry sand (Wong, "Theory of Ground Vehicles", 4th ed., table 2.3:
``n = 1.1, k_c = 0.99 kN/m^(n+1), k_phi = 1528.43 kN/m^(n+2)``) predict 1.5 mm at 66 N for this
foot, against 13 mm measured: a plate law knows nothing of a foot that touches the sand
with its finger tips. So ``n`` and ``k_phi'`` are fitted (:mod:`sinkenv.bench.cheap_models`):
``n`` to the shape of the DEM's 0-degree load-sinkage curve, ``k_phi'`` to the 0-degree bench
point; the slope law's friction angle is the soil's peak friction angle
(:mod:`sinkenv.terramechanics.strength`, with its source), not its angle of repose. The
regolith's ``k_phi'`` is the Toyoura one scaled by Vesic's bearing factor ``N_gamma`` at the
two peak friction angles (a prediction: no regolith bench point exists).
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

from sinkenv.constants import GRIPPER_DIAMETER, PALM_HEIGHT, PRELOAD
from sinkenv.errors import SlopeFailure
from sinkenv.terramechanics.slope_law import SlopeLaw
from sinkenv.terramechanics.strength import peak_friction_angle
from sinkenv.validation import check_range

#: published Bekker set for dry sand (Wong 2008, table 2.3): n, k_c (N/m^(n+1)), k_phi (N/m^(n+2))
WONG_DRY_SAND = {"n": 1.1, "k_c": 0.99e3, "k_phi": 1528.43e3}

#: the model's validated domain; outside it a warning (beyond the hard limits an error)
LOAD_FITTED_N = (5.0, 66.0)
LOAD_LIMIT_N = (0.0, 1000.0)
GRAVITY_FITTED = (1.62, 9.81)
GRAVITY_LIMIT = (0.1, 100.0)


class OutOfRangeWarning(UserWarning):
    """A fast sinkage model evaluated outside the range it was fitted on."""


def warn_outside_fitted(backend: str, load: float, gravity: float, stacklevel: int = 3) -> bool:
    """Warn (:class:`OutOfRangeWarning`) beyond twice the fitted load or outside the gravity
    range the fast backends were checked on; True if it warned."""
    warned = False
    if load > 2.0 * LOAD_FITTED_N[1]:
        warnings.warn(f"{backend}: load {load:g} N is beyond twice the fitted range "
                      f"{LOAD_FITTED_N} N: the model is extrapolated", OutOfRangeWarning,
                      stacklevel=stacklevel)
        warned = True
    if not GRAVITY_FITTED[0] <= gravity <= GRAVITY_FITTED[1]:
        warnings.warn(f"{backend}: gravity {gravity:g} m/s^2 is outside {GRAVITY_FITTED} m/s^2, "
                      "where the rho*g scaling of a cohesionless sand was checked",
                      OutOfRangeWarning, stacklevel=stacklevel)
        warned = True
    return warned


def vesic_n_gamma(phi_deg: float) -> float:
    """Vesic's bearing capacity factor ``N_gamma = 2 (N_q + 1) tan(phi)`` (Vesic 1973)."""
    t = math.tan(math.radians(phi_deg))
    nq = math.exp(math.pi * t) * math.tan(math.radians(45.0 + phi_deg / 2.0)) ** 2
    return 2.0 * (nq + 1.0) * t


def regolith_bearing_ratio() -> float:
    """``N_gamma(phi_regolith) / N_gamma(phi_toyoura)`` at the soils' peak friction angles: how
    much stiffer the fast backends make regolith than Toyoura (no regolith bench point)."""
    return vesic_n_gamma(peak_friction_angle("regolith")) / vesic_n_gamma(peak_friction_angle("toyoura"))


def plate_sinkage(load: float, n: float, k_c: float, k_phi: float,
                  diameter: float = GRIPPER_DIAMETER, preload: float = PRELOAD) -> float:
    """Sinkage (m) from the preload of a disc of ``diameter`` under Bekker's law
    ``p = (k_c / b + k_phi) z^n`` (the classic form, for published parameter sets)."""
    area = math.pi * diameter ** 2 / 4.0
    k = k_c / diameter + k_phi
    return (load / (area * k)) ** (1.0 / n) - (preload / (area * k)) ** (1.0 / n)


@dataclass(frozen=True)
class BekkerModel:
    """Reece-Bekker sinkage of the gripper foot with the slope law (SI units)."""

    n: float
    k_phi: float  #: Reece's dimensionless k_phi'
    density: float  #: bulk density of the bed, kg/m^3
    friction_angle_deg: float
    diameter: float = GRIPPER_DIAMETER
    preload: float = PRELOAD
    soil: str = "toyoura"

    def __post_init__(self) -> None:
        check_range("n", self.n, 0.2, 3.0)
        check_range("k_phi", self.k_phi, 1e-3, 1e9)
        check_range("density", self.density, 100.0, 1e4, "kg/m^3")
        check_range("diameter", self.diameter, 0.01, 2.0, "m")
        object.__setattr__(self, "_law", SlopeLaw(self.friction_angle_deg))
        object.__setattr__(self, "_area", math.pi * self.diameter ** 2 / 4.0)

    @property
    def slope_law(self) -> SlopeLaw:
        return self._law  # type: ignore[attr-defined]

    def fails(self, slope_deg: float) -> bool:
        """True when the slope is beyond what the sand holds (see the slope law)."""
        return self.slope_law.fails(slope_deg)

    def depth(self, load: float, slope_deg: float, gravity: float) -> float:
        """Absolute vertical depth (m) under ``load`` (N), no range checks, no preload."""
        c = math.cos(math.radians(slope_deg))
        f = self.slope_law.bearing_factor(slope_deg)
        if f <= 0.0:
            raise SlopeFailure(
                f"slope_deg {slope_deg:g} is at or beyond the {self.soil} friction angle "
                f"({self.friction_angle_deg:g} deg): the slope fails, there is no sinkage")
        p_ref = self.density * gravity * self.diameter * self.k_phi * f
        return self.diameter / c * (load * c / (self._area * p_ref)) ** (1.0 / self.n)  # type: ignore[attr-defined]

    def sinkage(self, load: float, slope_deg: float = 0.0, gravity: float = 9.81,
                speed: float = 0.0, check: bool = True) -> float:
        """Sinkage (m) from the preload at vertical ``load`` (N) on ``slope_deg``, ``gravity``
        (m/s^2), entry ``speed`` (0 slow .. 1 the bench's fast entry).

        Raises ValueError for impossible input, :class:`~sinkenv.errors.SlopeFailure` when the slope
        fails; warns (:class:`OutOfRangeWarning`) outside the fitted load and gravity range.
        """
        if check:
            self.check(load, slope_deg, gravity, speed)
        z = self.depth(load, slope_deg, gravity) - self.depth(self.preload, slope_deg, gravity)
        z *= self.slope_law.speed_factor(slope_deg, speed)
        if check and z > PALM_HEIGHT:
            warnings.warn(f"bekker: sinkage {1e3 * z:.0f} mm is deeper than the palm's height above "
                          f"the finger tips ({1e3 * PALM_HEIGHT:.0f} mm): the palm is in the sand and "
                          "the disc law no longer describes the foot", OutOfRangeWarning, stacklevel=2)
        return z

    def curve(self, loads, slope_deg: float = 0.0, gravity: float = 9.81,
              speed: float = 0.0) -> list[float]:
        """Sinkage (m) at each load of ``loads`` (checked once, for the largest)."""
        loads = [float(x) for x in loads]
        if not loads:
            raise ValueError("loads must hold at least one load in [5, 1000] N")
        self.check(max(loads), slope_deg, gravity, speed)
        return [self.sinkage(x, slope_deg, gravity, speed, check=False) for x in loads]

    def check(self, load: float, slope_deg: float, gravity: float, speed: float = 0.0) -> None:
        """Refuse impossible input (naming the parameter); warn outside the fitted range."""
        check_range("load", load, self.preload, LOAD_LIMIT_N[1], "N")
        check_range("slope_deg", slope_deg, 0.0, 45.0, "deg")
        check_range("gravity", gravity, *GRAVITY_LIMIT, "m/s^2")
        check_range("speed", speed, 0.0, 1.0)
        warn_outside_fitted("bekker", load, gravity, stacklevel=4)

    @classmethod
    def calibrated(cls, soil: str = "toyoura") -> "BekkerModel":
        """The model fitted by :mod:`sinkenv.bench.cheap_models` (``models/fast_backends.json``)."""
        from sinkenv.terramechanics.fitted import load_fast_backends

        entry = load_fast_backends()["bekker"]
        from sinkenv.soils import SOILS

        if soil not in SOILS:
            raise ValueError(f"soil must be one of {SOILS}, got {soil!r}")
        base = entry["toyoura"]
        if soil == "toyoura":
            return cls(n=base["n"], k_phi=base["k_phi"], density=base["density"],
                       friction_angle_deg=base["friction_angle_deg"], soil="toyoura")
        other = entry[soil]  # its own campaign fit (n and k_phi'), or k_phi' predicted with Toyoura's n
        return cls(n=other.get("n", base["n"]), k_phi=other["k_phi"], density=other["density"],
                   friction_angle_deg=other["friction_angle_deg"], soil=soil)


