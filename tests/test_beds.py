"""Prepared beds: strike-off, packing, slope failure, and a cache that is never trusted blindly."""

import multiprocessing as mp
import warnings

import numpy as np
import pytest

from sinkenv.beds import BedSpec, build_bed, cache_path, load_bed, prepare_bed, save_bed
from sinkenv.slope_verdict import SLUMP_MAX_DEG, slope_failure, surface_slump_deg

SMALL = dict(radius=0.004, box=(0.12, 0.09), depth=0.04, seed=3)


@pytest.fixture(scope="module")
def flat_bed(tmp_path_factory):
    cache = tmp_path_factory.mktemp("beds")
    return cache, prepare_bed(BedSpec(**SMALL), cache_dir=cache)


def test_bed_is_struck_off_at_depth_and_packed_like_sand(flat_bed):
    _, bed = flat_bed
    top = bed.pos[:, 2] + bed.radius
    # the blade's level, give or take the grains' elastic rebound once the overburden is gone
    # (their contacts keep their springs through the strike-off): micrometres, not a grain
    assert top.max() <= SMALL["depth"] + 0.005 * SMALL["radius"]
    assert top.max() > SMALL["depth"] - 2 * SMALL["radius"]  # filled up to the blade
    assert bed.info["n_struck_off"] > 0
    assert 0.40 < bed.info["packing_overall"] < 0.64  # loose; the walls of a small box loosen it
    assert bed.info["settle_strike"]["quiet"]
    assert not bed.info["slope_failed"]
    assert np.all(bed.pos[:, 0] > 0) and np.all(bed.pos[:, 0] < SMALL["box"][0])


def test_second_call_loads_the_identical_bed_from_cache(flat_bed):
    cache, bed = flat_bed
    again = prepare_bed(BedSpec(**SMALL), cache_dir=cache)
    assert np.array_equal(again.pos, bed.pos) and np.array_equal(again.radius, bed.radius)
    assert again.info == bed.info


def test_a_saved_bed_loads_back_with_its_spec_and_a_broken_file_is_refused(flat_bed, tmp_path):
    _, bed = flat_bed
    path = save_bed(bed, tmp_path / "mine.npz")
    back = load_bed(path)
    assert back.spec == bed.spec and back.info == bed.info
    for name in ("pos", "vel", "omega", "radius"):
        assert np.array_equal(getattr(back, name), getattr(bed, name))
    path.write_bytes(path.read_bytes()[:100])
    with pytest.raises(ValueError, match="unreadable"):
        load_bed(path)


def test_key_changes_with_everything_that_changes_the_bed():
    base = BedSpec(**SMALL)
    variants = [BedSpec(**{**SMALL, "seed": 4}), BedSpec(**{**SMALL, "radius": 0.0035}),
                BedSpec(**SMALL, soil="regolith"), BedSpec(**SMALL, slope_deg=10.0),
                BedSpec(**SMALL, gravity="moon"), BedSpec(**SMALL, young_scale=0.1),
                BedSpec(**SMALL, rolling_friction=0.3), BedSpec(**SMALL, polydispersity=0.0),
                BedSpec(**SMALL, fill_friction=1.0), BedSpec(**SMALL, rest_time=0.2),
                BedSpec(**SMALL, fill_rolling_friction=0.5)]
    keys = {v.key() for v in variants}
    assert base.key() not in keys and len(keys) == len(variants)


def test_code_version_is_part_of_the_key(monkeypatch):
    import sinkenv.beds as beds

    k = BedSpec(**SMALL).key()
    monkeypatch.setattr(beds, "CODE_VERSION", "another-version")
    assert BedSpec(**SMALL).key() != k


def test_truncated_cache_is_detected_and_rebuilt(flat_bed):
    cache, bed = flat_bed
    path = cache_path(BedSpec(**SMALL), cache)
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])
    with pytest.warns(UserWarning, match="unreadable"):
        again = prepare_bed(BedSpec(**SMALL), cache_dir=cache)
    assert np.array_equal(again.pos, bed.pos)  # rebuilt deterministically
    assert path.read_bytes() == data


def test_cache_of_another_spec_is_not_trusted(flat_bed, tmp_path):
    cache, _ = flat_bed
    other = BedSpec(**{**SMALL, "seed": 9})
    # a valid file of the base spec, copied to where the other spec's bed would be
    cache_path(other, tmp_path).write_bytes(cache_path(BedSpec(**SMALL), cache).read_bytes())
    with pytest.warns(UserWarning, match="does not match"):
        bed = prepare_bed(other, cache_dir=tmp_path)
    assert bed.spec == other


def test_flat_and_tilted_beds_rest_equally_long_from_one_struck_off_bed(flat_bed, tmp_path):
    cache, flat = flat_bed
    tilted = prepare_bed(BedSpec(**SMALL, slope_deg=10.0), cache_dir=cache)
    base = prepare_bed(BedSpec(**SMALL, rest_time=0.0), cache_dir=cache)
    for bed in (flat, tilted):
        # the rest runs in two parts (the surface's speed is measured over the last
        # FLOW_WINDOW); info["rest"] records the whole of it. Each part ends at a settle
        # check (every 10 ms), so the whole may run up to two checks long
        assert 0.0 <= bed.info["rest"]["time"] - bed.spec.rest_time <= 0.021
        assert bed.info["n_filled"] == base.info["n_filled"] and bed.n == base.n
    assert "rest" not in base.info


def test_slope_beyond_the_repose_angle_is_reported_as_a_failure(flat_bed):
    """60 deg: the sand runs down and piles against the downhill wall (it may have stopped by
    the end of the rest, but its surface leans back: slumped); 10 deg stands as prepared."""
    steep = build_bed(BedSpec(**SMALL, slope_deg=60.0))
    assert steep.info["runout_diameters"] > 2.0
    assert surface_slump_deg(steep.pos, steep.radius, steep.spec.box) > SLUMP_MAX_DEG
    assert slope_failure(steep) is not None
    gentle = build_bed(BedSpec(**SMALL, slope_deg=10.0))
    assert not gentle.info["slope_failed"] and slope_failure(gentle) is None
    assert abs(surface_slump_deg(gentle.pos, gentle.radius, gentle.spec.box)) < SLUMP_MAX_DEG


def test_a_bed_is_tilted_and_rested_under_the_tilt_guard(flat_bed, monkeypatch):
    """A surge's impacts on the way to the slope are not a blow-up up to TILT_OVERLAP_LIMIT
    (above the engine's default for a bed at rest, below the landing fill's)."""
    import inspect

    import sinkenv.beds as beds
    from sinkenv.dem.engine import DEMEngine
    from sinkenv.dem.errors import DEMBlowUpError

    default = inspect.signature(DEMEngine).parameters["max_overlap_ratio"].default
    assert default < beds.TILT_OVERLAP_LIMIT < beds.FILL_OVERLAP_LIMIT
    cache, _ = flat_bed
    base = prepare_bed(BedSpec(**SMALL, rest_time=0.0), cache_dir=cache)
    monkeypatch.setattr(beds, "TILT_OVERLAP_LIMIT", 1e-9)  # the guard the tilt runs under
    with pytest.raises(DEMBlowUpError, match="max_overlap_ratio = 1e-09"):
        beds.rest_bed(base, BedSpec(**SMALL, slope_deg=10.0))


def test_a_bed_that_still_flows_is_a_failure_whatever_its_surface():
    from sinkenv.beds import Bed

    flowing = Bed(BedSpec(**SMALL, slope_deg=35.0), np.zeros((1, 3)), np.zeros((1, 3)),
                  np.zeros((1, 3)), np.full(1, 0.004),
                  info={"slope_failed": True, "surface_speed_mm_s": 12.0, "runout_diameters": 3.0})
    assert "still flows" in slope_failure(flowing)


def _prepare(cache):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        return prepare_bed(BedSpec(**{**SMALL, "seed": 11}), cache_dir=cache).pos.sum()


def test_concurrent_workers_prepare_one_valid_bed(tmp_path):
    ctx = mp.get_context("spawn")
    with ctx.Pool(2) as pool:
        sums = pool.map(_prepare, [tmp_path, tmp_path])
    assert sums[0] == sums[1]
    # one final bed and the one struck-off bed it rested from
    assert len(list(tmp_path.glob("*.npz"))) == 2


@pytest.mark.parametrize("kw,name", [(dict(radius=-1.0), "radius"), (dict(slope_deg=75.0), "slope_deg"),
                                      (dict(soil="clay"), "clay"), (dict(gravity="pluto"), "gravity"),
                                      (dict(fill_rolling_friction=3.0), "fill_rolling_friction")])
def test_bad_spec_names_the_parameter(kw, name):
    with pytest.raises(ValueError, match=name):
        BedSpec(**kw)


def test_tilt_turns_gravity_gradually_either_way_and_reports_its_time(flat_bed):
    from sinkenv.beds import TILT_RATE, tilt
    from sinkenv.dem.engine import slope_gravity

    _, bed = flat_bed
    eng = bed.engine()
    t_up = tilt(eng, 10.0, 9.81)
    assert np.allclose(eng.gravity, slope_gravity(10.0, 9.81))
    assert t_up == pytest.approx(10.0 / TILT_RATE, rel=0.05)  # 20 deg/s, a step per 0.5 deg
    t_down = tilt(eng, 0.0, 9.81, start_deg=10.0)
    assert np.allclose(eng.gravity, slope_gravity(0.0, 9.81))
    assert t_down == pytest.approx(t_up)


def test_tilt_and_rest_with_a_detour_is_for_flat_beds_only(flat_bed):
    from sinkenv.beds import tilt_and_rest

    _, bed = flat_bed
    with pytest.raises(ValueError, match="via_deg needs a flat spec"):
        tilt_and_rest(bed.engine(), BedSpec(**SMALL, slope_deg=10.0), via_deg=20.0)
