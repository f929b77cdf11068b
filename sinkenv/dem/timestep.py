"""Time step of the explicit DEM integration: Rayleigh time, default and stable limit."""
from __future__ import annotations

import math

from .materials import Material

#: Default dt as a fraction of the Rayleigh time (EDEM guidance: 20 % for dense,
#: quasi-static beds such as a settling/loaded sand bed).
DT_SAFETY = 0.2

#: Largest dt accepted, as a fraction of the Rayleigh time. Justification: the stiffest
#: normal mode of one Hertz pair at the blow-up overlap delta = 0.1 R has
#: 2/omega = 2 sqrt(m*/(2 E* sqrt(R* delta))) ~= 1.1 T_R (nu = 0.25; the ratio only
#: depends on nu and delta/R because T_R and 1/omega both scale as R sqrt(rho/E)); a
#: particle in a packing with ~6 contacts and the rotational (tangential-spring) modes
#: is about sqrt(6) ~ 2.4 times stiffer, so the explicit (symplectic Euler) stability
#: limit drops to ~0.45-0.5 T_R. Above 0.5 T_R the scheme is not trusted.
DT_MAX_FRACTION = 0.5


def rayleigh_time(material: Material, r_min: float) -> float:
    """T_R = pi R_min sqrt(rho / G) / (0.1631 nu + 0.8766), G = E / (2(1 + nu))
    (Rayleigh-wave time of the smallest particle; EDEM / Li, Xu & Thornton 2005)."""
    if not r_min > 0:
        raise ValueError(f"r_min must be > 0, got {r_min!r}")
    g = material.shear_modulus
    return math.pi * r_min * math.sqrt(material.density / g) / (0.1631 * material.poisson + 0.8766)


def default_dt(material: Material, r_min: float, safety: float = DT_SAFETY) -> float:
    """dt = safety * T_R (default safety 0.2)."""
    return safety * rayleigh_time(material, r_min)


def check_dt(dt: float, material: Material, r_min: float) -> float:
    """Return dt as float; ValueError naming ``dt`` if it is <= 0 or above DT_MAX_FRACTION T_R."""
    t_r = rayleigh_time(material, r_min)
    dt_max = DT_MAX_FRACTION * t_r
    if not (dt > 0.0 and math.isfinite(dt)):
        raise ValueError(f"dt must be a positive finite time step, got dt={dt!r}")
    if dt > dt_max:
        raise ValueError(
            f"dt={dt:.4g} s exceeds the stable limit: the allowed maximum is "
            f"dt <= {DT_MAX_FRACTION} * T_R = {dt_max:.4g} s (Rayleigh time T_R = {t_r:.4g} s "
            f"for R_min = {r_min:.4g} m, material {material.name!r})")
    return float(dt)
