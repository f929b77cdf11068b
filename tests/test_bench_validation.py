"""Bench validation against the published measurements, at the default DEM settings.

Heavy (a cached bed per slope, a minute or two per run on 2 cores): marked ``bench`` and run
by CI with ``python -m pytest -m bench``. 0 degrees is the calibration point (the bed packing
was fitted to it); 25 degrees is a prediction.
"""

from functools import lru_cache

import pytest

from sinkenv.bench import BenchCase
from sinkenv.reference import bench_sinkage

pytestmark = pytest.mark.bench

#: the issue's target: within 10 % of the measured sinkage
TOLERANCE = 0.10


#: measured misses (README, "Fitted and predicted"): kept as strict known failures, so the
#: day the physics gets there the marker must go
KNOWN_MISSES = {
    0.0: "11.62 mm against 12.98 (-10.5 %): the packing knob saturates (models/README.md)",
    25.0: "10.34 mm against 22.26 (-54 %): the DEM bed keeps its bearing strength on slopes",
}


@pytest.mark.parametrize("slope", [
    pytest.param(s, marks=pytest.mark.xfail(reason=KNOWN_MISSES[s], strict=True))
    for s in (0.0, 25.0)])
def test_slow_entry_sinkage_at_66N_is_within_10_percent_of_the_bench(slope):
    result = _slow(slope)
    ref = bench_sinkage()[slope]
    assert result.sinkage_m == pytest.approx(ref, rel=TOLERANCE), (
        f"{slope} deg: {1e3 * result.sinkage_m:.2f} mm against the bench's {1e3 * ref:.2f} mm")


@lru_cache(maxsize=None)
def _slow(slope: float, wrist_stiffness: float | None = None):
    """The slow-entry DEM case at the defaults (one run per module, shared by the tests)."""
    return BenchCase(slope_deg=slope, entry="slow", backend="dem",
                     wrist_stiffness=wrist_stiffness).run()


def test_the_bench_lies_between_the_free_universal_joint_and_the_palm_held_level_at_25_deg():
    """README, "The wrist held level": the study's wrist (free at the palm centre) lets the palm
    lie down on the slope and sinks well short of the bench; the palm held level (the force
    meter "rigidly linked to the gripper") sinks past it. Measured after the misses were
    known: a check that the bracket stays, not a prediction."""
    ref = bench_sinkage()[25.0]
    free, held = _slow(25.0).sinkage_m, _slow(25.0, 1e4).sinkage_m
    assert free < ref < held, (f"25 deg: free joint {1e3 * free:.2f} mm, palm held level "
                               f"{1e3 * held:.2f} mm, bench {1e3 * ref:.2f} mm")
    assert held < 1.3 * ref  # +13 % measured


#: the free palm (the study's load law as the net force on it; README, "How the load is held"):
#: measured after the turret's misses were known, so a check that it stays where it was
#: measured, not a prediction
FREE_MOUNT_MISSES = {
    25.0: "26.69 mm against 22.26 (+20 %): the free palm slips downhill in jumps",
}


@pytest.mark.parametrize("slope", [
    pytest.param(s, marks=[pytest.mark.xfail(reason=FREE_MOUNT_MISSES[s], strict=True)]
                 if s in FREE_MOUNT_MISSES else [])
    for s in (0.0, 15.0, 25.0)])
def test_free_palm_slow_entry_sinkage_at_66N_is_within_10_percent_of_the_bench(slope):
    result = BenchCase(slope_deg=slope, entry="slow", backend="dem", mount="free").run()
    ref = bench_sinkage()[slope]
    assert result.sinkage_m == pytest.approx(ref, rel=TOLERANCE), (
        f"{slope} deg, free palm: {1e3 * result.sinkage_m:.2f} mm against the bench's "
        f"{1e3 * ref:.2f} mm")


def test_no_particle_centre_enters_a_gripper_geom_up_to_132N():
    """The study's simulation let grains through the gripper above 50 N; here the deepest
    particle-geom overlap over the whole run stays well short of a particle radius."""
    bench, result = BenchCase(slope_deg=0.0, entry="fast", backend="dem",
                              peak_load=132.0).simulate()
    ratio = bench.ground.max_depth_ratio
    assert result.peak_load_N == 132.0
    assert ratio < 0.5, f"a grain sank {ratio:.2f} radii into a gripper geom"
    assert not bench.ground.clipped()


def test_render_bed_shows_the_gripper_sunk_in_sand(tmp_path):
    import matplotlib.image

    from sinkenv.cli import main

    png = tmp_path / "bed.png"
    assert main(["render", "--bed", "--out", str(png), "--width", "480", "--height", "360"]) == 0
    img = matplotlib.image.imread(png)[..., :3]
    r, g, b = img[..., 0], img[..., 1], img[..., 2]
    # grains: warm sand hues (red > green > blue), lit or shaded; the sky is blue, the
    # phalanges near white. (Measured on a 960 x 600 frame: 8 % warm, 13 % in its lower half.)
    warm = (r > g) & (g > b) & (r - b > 0.2)
    white = (img > 0.85).all(axis=-1)
    half = img.shape[0] // 2
    assert warm.mean() > 0.04, "no bed in the picture"
    assert warm[half:].mean() > warm[:half].mean(), "the bed is not below the gripper"
    assert white.mean() > 0.002, "no gripper in the picture"
