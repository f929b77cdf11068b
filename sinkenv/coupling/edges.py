"""The DEM's edges, checked for any rigid tool in a bed (public: a scene of one's own
applies the same checks as the bench).

Past these edges a result is not to be trusted, so the run stops with a
:class:`~sinkenv.errors.SimulationError` naming what happened:
- **clipping**: a grain centre inside a geom (overlap at least one particle radius). The
  contact law then pushes the grain out through the wrong side; the study's EDEM run showed it
  as sinkage jumps above 50 N;
- **the floor**: a geom's lowest point below the bed's floor (z = 0, bed frame): the box, not
  the sand, would carry the load.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from sinkenv.coupling.geometry import BOX, CAPSULE, CYLINDER, SPHERE
from sinkenv.errors import SimulationError


def half_extents(gtype: np.ndarray, gsize: np.ndarray, gmat: np.ndarray) -> np.ndarray:
    """(G, 3) half-widths of each geom's bounding box along the bed's x, y, z: exact for
    sphere, capsule, cylinder and box (MuJoCo geom types and sizes; ``gmat`` (G, 9), the
    geoms' rotation in the bed frame); 0 for other types."""
    gtype = np.ascontiguousarray(gtype, dtype=np.int64).reshape(-1)
    gsize = np.ascontiguousarray(gsize, dtype=np.float64).reshape(-1, 3)
    gmat = np.ascontiguousarray(gmat, dtype=np.float64).reshape(-1, 9)
    out = np.zeros((gtype.size, 3))
    _half_extents(gtype, gsize, gmat, out)
    return out


@njit(cache=True)
def _half_extents(gtype, gsize, gmat, out):
    """The bounding half-widths, one geom at a time (the checks run every DEM step: a numpy
    version with a mask per geom type cost 0.5 ms a step for the gripper's 41 geoms).
    ``|gmat[g, 3 d + k]|`` is |bed axis d . geom axis k|."""
    for g in range(gtype.size):
        t, r, h = gtype[g], gsize[g, 0], gsize[g, 1]
        for d in range(3):
            a0, a1, a2 = abs(gmat[g, 3 * d]), abs(gmat[g, 3 * d + 1]), abs(gmat[g, 3 * d + 2])
            if t == BOX:
                out[g, d] = a0 * gsize[g, 0] + a1 * gsize[g, 1] + a2 * gsize[g, 2]
            elif t == CAPSULE:
                out[g, d] = a2 * h + r
            elif t == CYLINDER:
                out[g, d] = a2 * h + r * math.sqrt(min(max(1.0 - a2 * a2, 0.0), 1.0))
            elif t == SPHERE:
                out[g, d] = r


def lowest_points(gtype: np.ndarray, gsize: np.ndarray, gpos: np.ndarray,
                  gmat: np.ndarray) -> np.ndarray:
    """Bed-frame height of each geom's lowest point (see :func:`half_extents`; ``gpos``
    (G, 3) in the bed frame)."""
    return np.asarray(gpos, dtype=float)[:, 2] - half_extents(gtype, gsize, gmat)[:, 2]


def check_in_box(gtype: np.ndarray, gsize: np.ndarray, gpos: np.ndarray, gmat: np.ndarray,
                 box: tuple[float, float] | None, walls=("x0", "x1", "y0", "y1"),
                 tool: str = "tool") -> None:
    """ValueError naming ``gpos`` if a geom reaches past one of the box's side walls (those
    in ``walls``): the walls are planes the grains cannot cross, so a tool beyond one would
    press grains through it. (The floor is :func:`check_edges`' business.)"""
    if box is None:
        return
    gpos = np.asarray(gpos, dtype=float).reshape(-1, 3)
    ext = half_extents(gtype, gsize, gmat)
    sides = {"x0": (0, -1, 0.0), "x1": (0, 1, box[0]), "y0": (1, -1, 0.0), "y1": (1, 1, box[1])}
    for wall in walls:
        if wall not in sides:
            continue
        d, sign, plane = sides[wall]
        reach = gpos[:, d] + sign * ext[:, d]
        past = np.flatnonzero(sign * (reach - plane) > 0)
        if past.size:
            g = int(past[0])
            raise ValueError(
                f"gpos: the {tool}'s geom {g} reaches {'xy'[d]} = {reach[g]:.4g} m, past the "
                f"box's wall {wall} at {plane:.4g} m (the box spans [0, {box[0]:.4g}] x "
                f"[0, {box[1]:.4g}] m): place the {tool} inside the box")


def check_edges(worst_depth_ratio: float, lowest: np.ndarray, t: float,
                tool: str = "gripper") -> None:
    """Raise :class:`SimulationError` if a grain centre is inside a geom of ``tool``
    (``worst_depth_ratio`` >= 1: the deepest grain-geom overlap in particle radii, as
    :attr:`~sinkenv.coupling.geom_contacts.GeomContacts.worst_depth_ratio` reports it) or if a
    geom's lowest point (``lowest``, bed frame) is below the floor. ``t``: the time, s."""
    if worst_depth_ratio >= 1.0:
        raise SimulationError(
            f"particle clipping at t = {t:.4f} s: a grain centre is inside a {tool} geom "
            f"(overlap {worst_depth_ratio:.2f} radii); the load is beyond what this particle "
            "size resolves")
    low = float(np.min(lowest)) if np.size(lowest) else np.inf
    if low < 0.0:
        raise SimulationError(
            f"the {tool} reached the sandbox floor at t = {t:.4f} s ({-1e3 * low:.2f} mm into "
            "it): the bed is too shallow for this load")


#: an overlap blow-up is the gripper pressing grains onto the floor when the worst grain's
#: centre is within this many of its radii of the floor (three diameters: one of the 2 or 3
#: grains of a force chain between a geom and the floor) ...
FLOOR_PINCH_GRAIN_RADII = 6.0
#: ... and a gripper geom's lowest point within this many grain radii (4 diameters) of it.
#: Both from the campaign's first such stops (35 deg, 99 N: the worst grain 2.3 and 4.0 radii
#: up, the grain under the fingertip 4.0 and 5.5, the lowest geom 5.6 radii (21.9 mm) above
#: the floor; docs/validation.md)
FLOOR_PINCH_GEOM_RADII = 8.0


def floor_pinch(grain_z: float, grain_r: float, lowest: np.ndarray) -> float | None:
    """The lowest geom point's height above the floor (m), if an overlap beyond the engine's
    guard at a grain of centre height ``grain_z`` and radius ``grain_r`` (bed frame) is the
    tool pressing grains onto the box floor: the grain within ``FLOOR_PINCH_GRAIN_RADII`` of
    the floor and a geom (``lowest``: each geom's lowest point, bed frame) within
    ``FLOOR_PINCH_GEOM_RADII``. Else None: the overlap is the bed's own (a blow-up).

    Not a numerical failure but the box's edge: the grains between the tool and the floor
    carry the tool's force in a chain only a few grains long, the overlaps of soft grains grow
    past what the contact law is meant for, and the floor, not the sand, bears the load."""
    low = float(np.min(lowest)) if np.size(lowest) else np.inf
    if grain_z <= FLOOR_PINCH_GRAIN_RADII * grain_r and low <= FLOOR_PINCH_GEOM_RADII * grain_r:
        return low
    return None
