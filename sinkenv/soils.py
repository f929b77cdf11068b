"""Soil materials as the bench uses them: the study's parameters, plus the rolling friction
recalibrated for coarse particles against the angle of repose (and nothing else).

The study's particles are 1 mm; a bed of the bench sandbox at that size has over a million
particles, out of reach of two cores. Coarser spheres keep the study's density, stiffness,
restitution and sliding friction, but their heap angle with the published rolling friction
is too low (Toyoura: 20.6 deg at mu_r = 0.15 with 4 mm spheres), so the rolling friction
mu_r is recalibrated, per soil and particle radius, until the lifting-cylinder angle of
repose matches the published one (``sinkenv repose --calibrate``). The cause is not the
radius itself: the heap test is the same in particle units, and the 4 mm Toyoura value
gives 35.4 / 33.7 / 35.2 deg at 3.3 / 4 / 5 mm (within the heaps' scatter), so those radii
share it; it is more likely the rolling model (EPSD here, the study's EDEM rolling friction
unnamed) and the heap's size in grains. The values and how they were obtained live in
``models/repose_calibration.json`` (installed as ``sinkenv.models``).
"""

from __future__ import annotations

import json
from functools import lru_cache
from importlib import resources
from pathlib import Path

from sinkenv.dem.materials import Material, load_material

SOILS = ("toyoura", "regolith")
CALIBRATION_FILE = "repose_calibration.json"


def calibration_path() -> Path:
    """Path of the repose calibration table (``models/repose_calibration.json``)."""
    try:
        return Path(str(resources.files("sinkenv.models") / CALIBRATION_FILE))
    except ModuleNotFoundError:  # source checkout with the repository root on sys.path
        return Path(__file__).resolve().parent.parent / "models" / CALIBRATION_FILE


@lru_cache(maxsize=None)
def calibration_table() -> dict:
    """``{"<soil>@<radius_mm>": {"rolling_friction": .., "angle_deg": .., ...}}`` or empty."""
    path = calibration_path()
    if not path.is_file():
        return {}
    return json.loads(path.read_text())["entries"]


def calibration_key(soil: str, radius: float) -> str:
    return f"{soil}@{1e3 * radius:.3g}mm"


def calibrated_rolling_friction(soil: str, radius: float) -> float | None:
    """The recalibrated mu_r for ``soil`` at particle ``radius`` (m), or None if not calibrated."""
    entry = calibration_table().get(calibration_key(soil, radius))
    return None if entry is None else float(entry["rolling_friction"])


def soil_material(soil: str, radius: float, calibrated: bool = True) -> Material:
    """The study's material for ``soil``; with ``calibrated``, mu_r recalibrated for ``radius``."""
    mat = load_material(soil)
    if calibrated:
        mur = calibrated_rolling_friction(soil, radius)
        if mur is not None:
            mat = mat.replace(rolling_friction=mur)
    return mat
