"""The study's free palm on the DEM bed against the bench: a study's record (the universal joint,
one bed), not the defaults, so it runs with ``-m slow``, outside CI's bench run."""

import pytest

from sinkenv.bench import BenchCase, DEMSettings
from sinkenv.reference import bench_sinkage

pytestmark = pytest.mark.slow

TOLERANCE = 0.10

#: the study's free palm (the universal joint, free across the load axis: the study's load law
#: as the net force on it; docs/validation.md, "How the load is held"), on the seed-0 bed:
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
    result = BenchCase(slope_deg=slope, entry="slow", backend="dem", mount="free",
                       wrist="universal", dem=DEMSettings(seeds=(0,))).run()
    ref = bench_sinkage()[slope]
    assert result.sinkage_m == pytest.approx(ref, rel=TOLERANCE), (
        f"{slope} deg, free palm: {1e3 * result.sinkage_m:.2f} mm against the bench's "
        f"{1e3 * ref:.2f} mm")


