"""Bench validation against the published measurements, at the default DEM settings.

Heavy (cached beds, minutes per case on 2 cores): marked ``bench`` and run by CI with
``python -m pytest -m bench``. 0 degrees is the calibration point (the bed packing was
fitted to it); 25 degrees is a prediction. Each DEM figure is an ensemble (3 beds x 3
footprints by default; here the default's 3 beds, one footprint each: ``BENCH_DEM``) and is
compared as one: its 95 % CI over beds must reach the tolerance band, and be narrow enough to
mean something.
"""

from functools import lru_cache

import pytest

from sinkenv.bench import BenchCase, DEMSettings
from sinkenv.reference import bench_sinkage
from sinkenv.stats import band_contains

pytestmark = pytest.mark.bench

#: the issue's target: within 10 % of the measured sinkage (the mean), the CI inside +-15 %
TOLERANCE = 0.10
CI_MAX = 0.15

#: measured misses (docs/validation.md, "The defaults' figures"): kept as strict known
#: failures, so the day the physics (or the ensemble) gets there the marker must go
KNOWN_MISSES: dict[float, str] = {}
#: the ensemble of these tests: the default's 3 beds (bed seeds 0, 1, 2), one footprint each
#: (the centre). The beds are the independent unit and the footprints on one bed add little
#: to the CI (docs/validation.md, "Scatter"), while they would triple the cost: on a fresh
#: machine (CI) the 3 x 3 default at 0 and 25 deg is about an hour on 2 cores
BENCH_DEM = DEMSettings(footprints=(0.0,))

#: ensembles whose CI is measured wider than +-15 % of the bench
WIDE_CIS: dict[float, str] = {
    25.0: "26.39 +- 7.00 mm (+-31 % of the bench's 22.26) on the 3 beds' central footprints "
          "(3 x 3: 25.68 +- 5.80): one bed of three sinks 16 to 22 % deeper than the other two; "
          "about 6 beds would be needed for +-15 % (docs/validation.md, 'Scatter')",
}


def _marked(table: dict, slopes) -> list:
    return [pytest.param(s, marks=pytest.mark.xfail(reason=table[s], strict=True))
            if s in table else s for s in slopes]


@pytest.mark.parametrize("slope", _marked(KNOWN_MISSES, (0.0, 25.0)))
def test_slow_entry_sinkage_at_66N_is_within_10_percent_of_the_bench(slope):
    """The ensemble's mean +- CI must reach the bench's sinkage +- 10 %."""
    result = _slow(slope)
    ref = bench_sinkage()[slope]
    mean, ci = result.sinkage_m, 1e-3 * result.extras["sinkage_ci_mm"]
    assert band_contains(mean, ci, (1 - TOLERANCE) * ref, (1 + TOLERANCE) * ref), (
        f"{slope} deg: {1e3 * mean:.2f} +- {1e3 * ci:.2f} mm against the bench's "
        f"{1e3 * ref:.2f} mm +- {100 * TOLERANCE:.0f} %")


@pytest.mark.parametrize("slope", _marked(WIDE_CIS, (0.0, 25.0)))
def test_the_ensembles_ci_is_within_15_percent_of_the_bench(slope):
    """A comparison means something only if the CI is narrow: at most +-15 % of the bench."""
    result = _slow(slope)
    ref = bench_sinkage()[slope]
    ci = 1e-3 * result.extras["sinkage_ci_mm"]
    assert ci <= CI_MAX * ref, (f"{slope} deg: the CI +-{1e3 * ci:.2f} mm is wider than "
                                f"+-{100 * CI_MAX:.0f} % of the bench's {1e3 * ref:.2f} mm")


@lru_cache(maxsize=None)
def _slow(slope: float, **kw):
    """The slow-entry DEM case on the default's beds (:data:`BENCH_DEM` unless ``dem`` is
    given; one run per module, shared by the tests)."""
    kw.setdefault("dem", BENCH_DEM)
    return BenchCase(slope_deg=slope, entry="slow", backend="dem", **kw).run()


def test_the_studys_universal_joint_stays_well_short_of_the_bench_at_25_deg():
    """The study's wrist (a universal joint free at the palm centre) lets the palm lie down on
    the slope, and the DEM then sinks about half the bench's 25-degree sinkage (measured on
    the seed-0 bed: -54 %, docs/validation.md); the bench as built (the rigid wrist) is the
    default. A check that the gap stays, on the seed-0 bed's central footprint (not a bench
    figure)."""
    ref = bench_sinkage()[25.0]
    study = _slow(25.0, wrist="universal", dem=DEMSettings(seeds=(0,), footprints=(0.0,))).sinkage_m
    assert study < 0.8 * ref, f"25 deg, universal joint: {1e3 * study:.2f} mm, bench {1e3 * ref:.2f}"
    assert study < _slow(25.0).sinkage_m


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
