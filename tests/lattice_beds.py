"""Cheap beds for tests: one resting layer of spheres on a square lattice, no settling."""

from __future__ import annotations

import numpy as np

from sinkenv.beds import Bed, BedSpec


def layer_bed(radius: float = 0.005, box=(0.30, 0.30), slope_deg: float = 0.0,
              failed: bool = False) -> Bed:
    """One layer of touching spheres of ``radius`` resting on the floor of ``box``;
    ``failed`` marks it as a bed that avalanched when tilted."""
    spec = BedSpec(radius=radius, polydispersity=0.0, box=box, depth=4 * radius,
                   slope_deg=slope_deg)
    xs = np.arange(radius, box[0] - radius + 1e-9, 2 * radius)
    ys = np.arange(radius, box[1] - radius + 1e-9, 2 * radius)
    x, y = np.meshgrid(xs, ys, indexing="ij")
    pos = np.column_stack([x.ravel(), y.ravel(), np.full(x.size, radius)])
    n = len(pos)
    info = {"slope_failed": failed, "runout_diameters": 5.0 if failed else 0.0}
    return Bed(spec, pos, np.zeros((n, 3)), np.zeros((n, 3)), np.full(n, radius), info)
