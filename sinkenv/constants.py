"""Physical constants and published bench facts, in SI units, in one place.

Sources: ``sinkenv/data/bench_and_gripper.md`` and ``simulation_protocol.csv`` (copied from
the study this project reproduces: Candalot et al., "Sinkage Study in Granular Material for
Space Exploration Legged Robot Gripper", arXiv 2411.07261).
"""

from __future__ import annotations

import math

#: Surface gravity presets, m/s^2 (standard values).
GRAVITY: dict[str, float] = {"earth": 9.81, "moon": 1.62, "mars": 3.71}

#: Mass of the SCAR-E hexapod, kg (study: "a ~20 kg hexapod").
ROBOT_MASS = 20.0
#: Legs in stance while standing (study: the 66 N bench load is 20 kg on 3 legs).
LEGS_IN_STANCE = 3
#: Peak bench load in the study, N ("66 N"; 20 kg x 9.81 / 3 = 65.4 N, rounded up by the study).
BENCH_PEAK_LOAD = 66.0
#: Preload that defines zero sinkage, N.
PRELOAD = 5.0
#: Load increment of the slow (quasi-static) protocol, N.
SLOW_INCREMENT = 5.0

#: Gripper diameter with the fingers relaxed, m.
GRIPPER_DIAMETER = 0.250
#: highest wrist pivot above the palm centre a run accepts, m (the gripper's diameter)
PIVOT_HEIGHT_MAX = GRIPPER_DIAMETER
#: stiffest torsional spring a run accepts on each wrist hinge, N m/rad (1e4 already turns the
#: palm by 0.04 deg under the 6.6 N m of 66 N at 0.1 m; stiffer needs a shorter MuJoCo step)
WRIST_STIFFNESS_MAX = 1e5
#: Height of the palm's underside above the finger tips in the resting pose, m (mjcf/gripper.xml;
#: checked by tests/test_terramechanics.py). A foot sunk deeper has its palm in the sand.
PALM_HEIGHT = 0.0424

#: Load-law times of the study's simulation, s (simulation_protocol.csv).
T1_SETTLE_START = 0.0
T2_SETTLE_END = 0.5
T3_LOAD_START = 0.5
T4_LOAD_END = 10.0

#: Sandbox of the bench, m (length x width x height) and sand depth.
SANDBOX = (0.446, 0.332, 0.218)
SAND_DEPTH = 0.100

#: Slopes tested on the bench, deg.
SLOPE_MIN_DEG = 0.0
SLOPE_MAX_DEG = 35.0


def gravity_value(gravity: str | float) -> float:
    """Return the gravity magnitude in m/s^2 for a preset name or a positive number.

    Raises ValueError naming ``gravity`` and the allowed values.
    """
    if isinstance(gravity, str):
        key = gravity.strip().lower()
        if key in GRAVITY:
            return GRAVITY[key]
        try:
            gravity = float(key)
        except ValueError:
            raise ValueError(
                f"gravity must be one of {sorted(GRAVITY)} or a number in (0, 100] m/s^2, got {gravity!r}"
            ) from None
    if isinstance(gravity, bool) or not isinstance(gravity, (int, float)):
        raise ValueError(f"gravity must be a name or a number in (0, 100] m/s^2, got {gravity!r}")
    g = float(gravity)
    if not math.isfinite(g) or not 0.0 < g <= 100.0:
        raise ValueError(f"gravity must be in (0, 100] m/s^2, got {gravity!r}")
    return g
