"""Cheap sinkage models beside the DEM: pressure-sinkage (Bekker/Reece) and resistive force theory.

Both share one slope law (:mod:`sinkenv.terramechanics.slope_law`) and report what they were
fitted to in ``models/fast_backends.json``.
"""

from sinkenv.terramechanics.slope_law import SlopeLaw, shear_level
from sinkenv.terramechanics.bekker import BekkerModel, OutOfRangeWarning

__all__ = ["BekkerModel", "OutOfRangeWarning", "SlopeLaw", "shear_level"]
