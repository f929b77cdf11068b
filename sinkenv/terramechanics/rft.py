"""Resistive force theory (RFT) stresses: the generic coefficients of Li, Zhang and Goldman (2013).

Li, Zhang, Goldman, "A terradynamics of legged locomotion on granular media", Science 339
(2013) 1408, supplementary eqs. S3-S4: the force on a small plate element of area ``dA`` at
depth ``|z|`` below the free surface, moving through dry granular media, is

    dF = (alpha_x(beta, gamma), alpha_z(beta, gamma)) |z| dA,

in the vertical plane of the motion, with ``beta`` the plate's inclination (its tangent
``(cos beta, sin beta)``) and ``gamma`` the direction of ``-v`` (``(cos gamma, sin gamma)``),
both in ``[-pi/2, pi/2]`` after mirroring the plane so ``-v`` has a non-negative horizontal
component; a plate moving straight down has ``gamma = pi/2``. The stresses per unit depth are
a first-order Fourier fit

    alpha_z = xi * [A00 + A10 cos 2b + B01 sin g + B11 sin(2b + g) + B_11 sin(-2b + g)]
    alpha_x = xi * [C11 cos(2b + g) + C01 cos g + C_11 cos(-2b + g) + D10 sin 2b]

with the generic coefficients below (N/cm^3 for ``xi = 1``) and the medium's scaling factor
``xi``. Gravity: RFT stresses are frictional, proportional to the hydrostatic pressure
``rho g |z|``, so ``xi`` scales with ``g / 9.81``.

The horizontal basis. Public implementations disagree on whether the ``C`` terms go with
cosines (as above) or sines. Symmetry settles it: a horizontal plate (``beta = 0``) pushed
straight down (``gamma = pi/2``) must feel no horizontal force. The cosine basis gives
``alpha_x = 0`` there; the sine basis gives ``-(C11 + C01 + C_11) = -0.136 xi``, a horizontal push
in whatever direction the plane happened to be drawn (``tests/test_rft.py``).
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

#: generic coefficients (N/cm^3), Li et al. 2013, table S2
A00, A10, B11, B01, B_11 = 0.206, 0.169, 0.212, 0.358, 0.055
C11, C01, C_11, D10 = -0.124, 0.253, 0.007, 0.088
#: N/cm^3 -> N/m^3
PER_CM3 = 1e6
#: the horizontal Fourier basis that passes the symmetry test
BASES = ("cos", "sin")


@nb.njit(cache=True, fastmath=False)
def alpha(beta: float, gamma: float, sin_basis: bool) -> tuple[float, float]:
    """Generic ``(alpha_x, alpha_z)`` in N/cm^3 for ``xi = 1``; ``sin_basis`` is the wrong basis,
    kept only so a test can show it breaks the symmetry."""
    az = (A00 + A10 * math.cos(2 * beta) + B01 * math.sin(gamma)
          + B11 * math.sin(2 * beta + gamma) + B_11 * math.sin(-2 * beta + gamma))
    if sin_basis:
        ax = (C11 * math.sin(2 * beta + gamma) + C01 * math.sin(gamma)
              + C_11 * math.sin(-2 * beta + gamma) + D10 * math.sin(2 * beta))
    else:
        ax = (C11 * math.cos(2 * beta + gamma) + C01 * math.cos(gamma)
              + C_11 * math.cos(-2 * beta + gamma) + D10 * math.sin(2 * beta))
    return ax, az


@nb.njit(cache=True)
def _wrap_half_pi(a: float) -> float:
    """An undirected line's angle mapped into [-pi/2, pi/2]."""
    while a > 0.5 * math.pi:
        a -= math.pi
    while a < -0.5 * math.pi:
        a += math.pi
    return a


@nb.njit(cache=True)
def element_force(n: np.ndarray, v: np.ndarray, depth: float, area: float,
                  scale: float, sin_basis: bool) -> np.ndarray:
    """World-frame RFT force (N) on one element of outward normal ``n`` moving along ``v``
    (any length), ``depth`` m below the surface, ``area`` m^2; ``scale`` = xi * (g/9.81) * PER_CM3.

    Only the leading side resists (``n . v > 0``). The plane of the motion is spanned by the
    vertical and the horizontal direction of ``v`` (of ``n`` when ``v`` is vertical)."""
    out = np.zeros(3)
    vn = n[0] * v[0] + n[1] * v[1] + n[2] * v[2]
    if depth <= 0.0 or vn <= 0.0:
        return out
    # horizontal axis of the plane: along -v, so that -v has a non-negative x component
    hx, hy = -v[0], -v[1]
    h = math.sqrt(hx * hx + hy * hy)
    vv = math.sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2])
    if h < 1e-9 * vv:
        hx, hy = -n[0], -n[1]  # vertical motion: the plane of the normal
        h = math.sqrt(hx * hx + hy * hy)
        if h < 1e-12:
            hx, hy, h = 1.0, 0.0, 1.0  # horizontal plate, vertical motion: any plane
    hx /= h
    hy /= h
    ux = -(v[0] * hx + v[1] * hy)
    uz = -v[2]
    gamma = math.atan2(uz, ux)
    # plate tangent in the plane: perpendicular to the in-plane normal
    nx = n[0] * hx + n[1] * hy
    nz = n[2]
    beta = _wrap_half_pi(math.atan2(-nx, nz))
    ax, az = alpha(beta, gamma, sin_basis)
    f = depth * area * scale
    out[0] = f * ax * hx
    out[1] = f * ax * hy
    out[2] = f * az
    return out
