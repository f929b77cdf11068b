"""Bed preparation helpers (sinkenv.dem.bed): the packing measure and the settled-bed cache."""

import math

import numpy as np
import pytest

from sinkenv.dem.bed import lattice_bed, packing_fraction, settled_bed


def test_packing_has_no_bulk_value_in_a_slab_thinner_than_its_wall_margins():
    # 8 grain diameters thick: the 4-diameter margins from both walls leave no core
    pos, rad = lattice_bed((0.2, 0.016), depth=0.05, radius=0.001, seed=0)
    pf = packing_fraction(pos, rad, (0.2, 0.016))
    assert math.isnan(pf["bulk"])
    assert 0.0 < pf["overall"] < 0.75


def test_packing_bulk_of_a_wide_box_is_its_core_value():
    pos, rad = lattice_bed((0.1, 0.1), depth=0.06, radius=0.002, seed=0)
    pf = packing_fraction(pos, rad, (0.1, 0.1))
    assert 0.0 < pf["bulk"] < 0.75


def test_settled_bed_cache_round_trips_and_a_truncated_file_is_rebuilt(tmp_path):
    kw = dict(n_particles=60, box=(0.04, 0.04), radius=0.003, seed=1, cache_dir=tmp_path,
              t_max=0.02, t_min=0.01)
    pos, rad, info = settled_bed(**kw)
    (cache,) = list(tmp_path.glob("bed_*.npz"))
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]  # no temporary left
    pos2, rad2, info2 = settled_bed(**kw)
    np.testing.assert_array_equal(pos, pos2)
    np.testing.assert_array_equal(rad, rad2)
    cache.write_bytes(cache.read_bytes()[:100])  # a write cut short
    with pytest.warns(UserWarning, match="unreadable"):
        pos3, _, _ = settled_bed(**kw)
    np.testing.assert_array_equal(pos, pos3)  # rebuilt, the same (deterministic)
