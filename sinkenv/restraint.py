"""How the gripper is held: the mount across the load axis and the wrist between slider and palm.

One place for the names, the ranges and the rules that ``BenchCase``, ``footstep_model`` and
the env all apply (they used to write them three times).

- ``mount`` (:data:`MOUNTS`): ``turret``, the bench's linear turret, holds the palm on the
  load axis; ``free`` leaves it free across the axis (the net load is the study's load law and
  the ground carries its downslope part, as under a walking robot's foot).
- ``wrist`` (:data:`WRISTS`): ``rigid`` (the default) welds the palm to the turret's slider,
  as the bench was built: a force meter "rigidly linked to the gripper" on a linear turret
  (``bench_and_gripper.md``); the palm cannot tilt. ``universal`` is the study's multibody
  model: a universal joint at the palm centre "so the load acts at the gripper centre whatever
  the ground inclination", free, or raised by ``pivot_height`` (m), or held by a torsional
  spring of ``wrist_stiffness`` (N m/rad) on each hinge. Those two belong to the universal
  joint and are refused on the rigid wrist.
- The closed-form ``bekker`` backend is a level plate under a turret: it takes the defaults
  (turret, rigid) only.
"""

from __future__ import annotations

from sinkenv.constants import PIVOT_HEIGHT_MAX, WRIST_STIFFNESS_MAX
from sinkenv.validation import check_range

MOUNTS = ("turret", "free")
WRISTS = ("rigid", "universal")
#: the wrist of the bench as built, the default everywhere
DEFAULT_WRIST = "rigid"


def check_restraint(backend: str, mount: str = "turret", wrist: str = DEFAULT_WRIST,
                    pivot_height: float | None = None, wrist_stiffness: float | None = None,
                    pivot_name: str = "pivot_height", pivot_unit: str = "m",
                    pivot_scale: float = 1.0) -> tuple[float | None, float | None]:
    """Validate a restraint; return ``(pivot_height, wrist_stiffness)`` checked (m, N m/rad).

    ``pivot_name`` / ``pivot_unit`` / ``pivot_scale`` let a caller that takes the height in
    other units (the env: ``pivot_height_mm``) have its own name in the message; the value
    returned is always in metres. Raises ValueError naming the parameter and its allowed
    values."""
    if not isinstance(mount, str) or mount not in MOUNTS:
        raise ValueError(f"mount must be one of {MOUNTS}, got {mount!r}")
    if not isinstance(wrist, str) or wrist not in WRISTS:
        raise ValueError(f"wrist must be one of {WRISTS}, got {wrist!r}")
    if pivot_height is not None:
        pivot_height = check_range(pivot_name, pivot_height, 0.0,
                                   PIVOT_HEIGHT_MAX / pivot_scale, pivot_unit) * pivot_scale
    if wrist_stiffness is not None:
        wrist_stiffness = check_range("wrist_stiffness", wrist_stiffness, 0.0,
                                      WRIST_STIFFNESS_MAX, "N m/rad")
    if wrist == "rigid" and (pivot_height or wrist_stiffness):
        given = [f"{pivot_name} {pivot_height / pivot_scale:g} {pivot_unit}"] if pivot_height else []
        given += [f"wrist_stiffness {wrist_stiffness:g} N m/rad"] if wrist_stiffness else []
        raise ValueError(f"{' and '.join(given)}: set{'s' if len(given) == 1 else ''} the "
                         "study's universal joint and needs wrist='universal' (the default "
                         "wrist 'rigid' welds the palm to the turret)")
    if backend == "bekker" and (mount != "turret" or wrist != DEFAULT_WRIST):
        raise ValueError(f"mount {mount!r} and wrist {wrist!r} need a simulated gripper (backend "
                         "dem, rft or rigid): the bekker backend is a closed-form level plate "
                         "under a turret (it takes mount 'turret' and wrist 'rigid' only)")
    return pivot_height, wrist_stiffness


def is_default_restraint(case: dict) -> bool:
    """Whether a recorded case (a ``BenchResult.as_dict()``, or a failed-case record) held the
    gripper as the defaults do: on the turret, the palm welded to the slider. Records written
    before the rigid wrist became the default carry no ``wrist`` field: they ran the
    universal joint."""
    return (case.get("mount", "turret") == "turret"
            and case.get("wrist", "universal") == DEFAULT_WRIST)
