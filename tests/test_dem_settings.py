"""The DEM settings of a bench case: how its numerical devices follow gravity."""
import math

import pytest

from sinkenv.bench import DEMSettings
from sinkenv.bench.cases import DEFAULT_TIME_COMPRESSION


def test_earth_beds_and_protocols_are_the_same_under_either_scaling():
    a = DEMSettings().bed_spec("toyoura", 25.0, 9.81, 1)
    b = DEMSettings(gravity_scaling="fixed").bed_spec("toyoura", 25.0, 9.81, 1)
    assert a == b and a.key() == b.key() and a.young_scale == 0.1
    assert DEMSettings().speed_scale(9.81) == 1.0


@pytest.mark.parametrize("g", [1.62, 3.71])
def test_the_similar_scaling_keeps_earths_grain_units_on_other_planets(g):
    """kappa = E / (rho g d) as on Earth; the protocol's speed-up the same in sqrt(d / g)."""
    s = DEMSettings()
    kappa = lambda gravity: s.modulus_factor(gravity) / gravity  # noqa: E731 (E, rho, d fixed)
    assert kappa(g) == pytest.approx(kappa(9.81), rel=1e-12)
    speed_up = s.time_compression * s.speed_scale(g) * math.sqrt(9.81 / g)
    assert speed_up == pytest.approx(DEFAULT_TIME_COMPRESSION)
    fixed = DEMSettings(gravity_scaling="fixed")
    assert (fixed.modulus_factor(g), fixed.speed_scale(g)) == (0.1, 1.0)


def test_an_unknown_scaling_is_refused_by_name():
    with pytest.raises(ValueError, match="gravity_scaling must be one of"):
        DEMSettings(gravity_scaling="soft")


class _Captured(Exception):
    pass


@pytest.mark.parametrize("compression", [10.0, math.sqrt(9.81 / 1.62)])
def test_the_slow_entry_reads_rest_in_the_grains_units_at_any_compression(compression,
                                                                           monkeypatch):
    """On the Moon the settling speed is x sqrt(g / 9.81), whether or not the load law is
    compressed (at compression 2.46 the lunar speed-up is exactly 1)."""
    from sinkenv.bench import BenchCase, GripperBench
    from sinkenv.bench.simulation import RigidFloor

    seen = {}

    def capture(self, entry):
        seen["entry"] = entry
        raise _Captured

    monkeypatch.setattr(GripperBench, "run_slow", capture)
    monkeypatch.setattr(BenchCase, "ground", lambda self, *a, **k: RigidFloor())
    case = BenchCase(entry="slow", gravity="moon",
                     dem=DEMSettings(time_compression=compression, footprints=(0.0,)))
    with pytest.raises(_Captured):
        case.simulate()
    assert seen["entry"].settle_speed == pytest.approx(2e-4 * math.sqrt(1.62 / 9.81))
    assert seen["entry"].quiet == pytest.approx(0.2 / (compression * math.sqrt(1.62 / 9.81)))
