"""Angle of repose by the lifting-cylinder test, at the bench's particle size."""

import math

import numpy as np
import pytest

from sinkenv.repose import heap_profile, lifting_cylinder, repose_angle, target_angle
from sinkenv.stats import band_contains

BENCH_RADIUS = 0.004


def test_heap_profile_recovers_the_angle_of_a_synthetic_cone():
    rng = np.random.default_rng(0)
    r = 0.004
    angle = 31.0
    base = 0.15
    h = base * math.tan(math.radians(angle))
    pts = []
    for _ in range(20000):  # spheres filling a cone, tops on its surface
        rho, phi = base * math.sqrt(rng.uniform()), rng.uniform(0, 2 * math.pi)
        z_top = h - rho * math.tan(math.radians(angle))
        z = rng.uniform(r, max(z_top - r, r)) if rng.uniform() < 0.7 else max(z_top - r, r)
        pts.append((0.2 + rho * math.cos(phi), 0.2 + rho * math.sin(phi), z))
    pos = np.array(pts)
    prof = heap_profile(pos, np.full(len(pos), r), 0.2, 0.2)
    assert prof["angle_deg"] == pytest.approx(angle, abs=1.5)
    assert prof["height"] == pytest.approx(h, rel=0.1)


def test_heap_profile_fits_the_flank_of_a_flat_topped_heap_with_a_sparse_centre():
    """A frustum (plateau, then a 36-degree flank) whose innermost bin holds one low sphere:
    the fit starts outside the crest, so the centre cannot flatten the flank."""
    rng = np.random.default_rng(1)
    r, angle, plateau, h = 0.004, 36.0, 0.035, 0.06
    t = math.tan(math.radians(angle))
    base = plateau + h / t
    pts = []
    for _ in range(20000):
        rho, phi = base * math.sqrt(rng.uniform()), rng.uniform(0, 2 * math.pi)
        if rho < 2 * r:
            continue  # the centre bin is left to the one sphere below
        z_top = h if rho < plateau else h - (rho - plateau) * t
        pts.append((0.2 + rho * math.cos(phi), 0.2 + rho * math.sin(phi), max(z_top - r, r)))
    pts.append((0.2 + 0.001, 0.2, 0.7 * h))  # a lone sphere in the centre bin, 30 % below the top
    pos = np.array(pts)
    prof = heap_profile(pos, np.full(len(pos), r), 0.2, 0.2)
    assert prof["angle_deg"] == pytest.approx(angle, abs=1.5)
    assert prof["height"] == pytest.approx(h, rel=0.05)


#: heaps in the ensemble: single heaps scatter by about 1.3 deg (SD), so 12 give a 95 % CI of
#: about +-0.8 deg (docs/dem.md, "Repose angle as an ensemble")
ENSEMBLE_SEEDS = tuple(range(12))


@pytest.mark.parametrize("soil", [
    pytest.param("toyoura", marks=pytest.mark.bench),
    # regolith's heaps scatter about twice as much (single heaps 35.8 to 41.7 deg): 12 heaps
    # give a CI near +-2 deg, and +-1 deg needs some 40 (an hour on 2 cores): heavier than CI
    pytest.param("regolith", marks=pytest.mark.slow)])
def test_repose_angle_ensemble_meets_the_published_angle_within_2_degrees(soil):
    """A stochastic figure: the mean of 12 independent heaps with its 95 % CI; the CI must be
    at most +-1 deg (Toyoura; regolith +-2.5) and must reach the published angle +-2 deg (on
    any CPU: the heaps' spread across code targets is inside the CI, docs/dem.md)."""
    res = repose_angle(soil, BENCH_RADIUS, seeds=ENSEMBLE_SEEDS, progress=False, workers=2)
    assert res["n_particles"] > 1500
    target = target_angle(soil)
    assert res["ci_deg"] <= (1.0 if soil == "toyoura" else 2.5), res["angles_deg"]
    assert band_contains(res["angle_deg"], res["ci_deg"], target - 2.0, target + 2.0), (
        f"{soil}: {res['angle_deg']:.2f} +- {res['ci_deg']:.2f} deg against {target} +- 2; "
        f"heaps {res['angles_deg']}")


def test_heaps_run_side_by_side_give_the_same_angles_as_one_by_one():
    kw = dict(radius=BENCH_RADIUS, tube_radius_factor=6, fill_ratio=1.5, lift_speed=0.05)
    one = repose_angle("toyoura", seeds=(0, 1), progress=False, **kw)
    two = repose_angle("toyoura", seeds=(0, 1), progress=False, workers=2, **kw)
    assert one["angles_deg"] == two["angles_deg"]  # bit for bit: threads do not change a heap
    assert one["ci_deg"] is not None and one["seeds"] == [0, 1]


def test_more_rolling_friction_makes_a_steeper_heap():
    kw = dict(radius=BENCH_RADIUS, tube_radius_factor=10, fill_ratio=2.0, lift_speed=0.05, progress=False)
    low = lifting_cylinder("toyoura", rolling_friction=0.05, **kw).angle_deg
    high = lifting_cylinder("toyoura", rolling_friction=0.6, **kw).angle_deg
    assert high > low + 8.0


@pytest.mark.parametrize("kw,name", [(dict(radius=-0.001), "radius"), (dict(lift_speed=5.0), "lift_speed"),
                                      (dict(rolling_friction=float("nan")), "rolling_friction")])
def test_bad_arguments_name_the_parameter(kw, name):
    with pytest.raises(ValueError, match=name):
        lifting_cylinder("toyoura", **kw)
