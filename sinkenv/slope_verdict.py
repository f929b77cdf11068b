"""Whether a prepared, tilted bed is a slope the gripper can stand on.

The bench tilted its sand in its box and loaded it; at 35 deg (about the angle of repose) the
sand surged and stood, and the gripper sank 36 mm. A bed is therefore a slope failure only if

1. it **keeps flowing**: its surface layer still runs downhill at the end of the rest
   (:data:`sinkenv.beds.FLOW_SPEED`, measured by :func:`sinkenv.beds.tilt_and_rest` into
   ``bed.info["slope_failed"]``), or
2. it has **slumped**: the sand ran down and piled against the downhill wall, so its surface is
   no longer the box's slope but leans back towards the angle of repose. Measured as the
   inclination of the surface relative to the box floor (a line fitted to the column tops
   along the bed's x axis over the box's central 80 %); above :data:`SLUMP_MAX_DEG` the ground
   under the foot is not the slope that was asked for.

A surge that moved the surface a few grains and stopped is neither: the bed is measured, and its
run-out (``bed.info["runout_diameters"]``) is reported beside the sinkage.
"""

from __future__ import annotations

import math

import numpy as np

#: a surface leaning back by more than this against the box floor has slumped, deg
SLUMP_MAX_DEG = 5.0


def surface_slump_deg(pos: np.ndarray, radius: np.ndarray, box: tuple[float, float]) -> float:
    """How far the free surface leans back against the box floor, deg (positive: lower uphill,
    the sand slumped downhill; 0 for a level struck-off bed). Bed frame: x uphill, z normal to
    the floor; the surface is the highest sphere top in columns one mean diameter wide."""
    d = 2.0 * float(np.mean(radius))
    lx = float(box[0])
    nx = max(2, int(lx // d))
    col = np.clip((pos[:, 0] / lx * nx).astype(int), 0, nx - 1)
    top = np.full(nx, -np.inf)
    np.maximum.at(top, col, pos[:, 2] + radius)
    x = (np.arange(nx) + 0.5) * lx / nx
    keep = np.isfinite(top) & (x > 0.1 * lx) & (x < 0.9 * lx)
    if keep.sum() < 2:
        return 0.0
    slope = np.polyfit(x[keep], top[keep], 1)[0]
    return math.degrees(math.atan(-slope))


def slope_failure(bed) -> str | None:
    """Why ``bed`` (a :class:`sinkenv.beds.Bed`) is not a slope to stand on, or None."""
    info, spec = bed.info, bed.spec
    if info.get("slope_failed"):
        return (f"its surface still flows at the end of the rest "
                f"({info.get('surface_speed_mm_s', float('nan')):.3g} mm/s; run-out "
                f"{info.get('runout_diameters', float('nan')):.1f} particle diameters)")
    if spec.slope_deg > 0.0:
        slump = surface_slump_deg(bed.pos, bed.radius, spec.box)
        if slump > SLUMP_MAX_DEG:
            return (f"it slumped: its surface leans back {slump:.1f} deg against the box floor "
                    f"(limit {SLUMP_MAX_DEG:g}; run-out "
                    f"{info.get('runout_diameters', float('nan')):.1f} particle diameters)")
    return None
