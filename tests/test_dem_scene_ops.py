"""Editing a bed as a DEM user does: random insertion in a region, deletion keeping the engine."""
import numpy as np
import pytest
from scipy.spatial import cKDTree

from sinkenv.dem import DEMEngine, lattice_bed, random_insertion, settle


def test_random_insertion_places_the_count_inside_the_region_without_overlap():
    region = ((0.0, 0.10), (0.0, 0.08), (0.02, 0.12))
    pos, rad = random_insertion(region, n=2000, radius=0.002, polydispersity=0.1, seed=3)
    assert pos.shape == (2000, 3) and rad.shape == (2000,)
    for d, (lo, hi) in enumerate(region):
        assert np.all(pos[:, d] - rad >= lo) and np.all(pos[:, d] + rad <= hi)
    i, j = np.array(sorted(cKDTree(pos).query_pairs(2 * rad.max()))).T
    assert np.all(np.linalg.norm(pos[i] - pos[j], axis=1) >= rad[i] + rad[j])
    again, _ = random_insertion(region, n=2000, radius=0.002, polydispersity=0.1, seed=3)
    other, _ = random_insertion(region, n=2000, radius=0.002, polydispersity=0.1, seed=4)
    assert np.array_equal(pos, again) and not np.array_equal(pos, other)


def test_random_insertion_by_packing_target():
    region = ((0.0, 0.1), (0.0, 0.1), (0.0, 0.1))
    pos, rad = random_insertion(region, packing=0.2, radius=0.003, seed=0)
    assert (4 / 3 * np.pi * rad**3).sum() / 1e-3 == pytest.approx(0.2, rel=0.02)


@pytest.mark.parametrize("kwargs, needle", [
    (dict(n=5000, radius=0.002), "no room for n = 5000"),
    (dict(packing=0.5, radius=0.002), "packing must be in"),
    (dict(n=10, packing=0.1), "exactly one of n"),
    (dict(n=10, radius=0.03), "thinner than one sphere"),
    (dict(n=10, radius=-0.001), "radius must be"),
])
def test_random_insertion_refuses_what_cannot_be_placed(kwargs, needle):
    with pytest.raises(ValueError, match=needle):
        random_insertion(((0, 0.05), (0, 0.05), (0, 0.05)), **kwargs)


@pytest.fixture(scope="module")
def settled():
    pos, rad = lattice_bed((0.08, 0.08), depth=0.04, radius=0.004, seed=1, polydispersity=0.1)
    eng = DEMEngine(pos, rad, "toyoura", box=(0.08, 0.08))
    settle(eng, t_max=0.5)
    return eng


def _histories(eng) -> dict:
    """{(id a, id b): (tangential spring, rolling spring)} of the active contacts."""
    out = {}
    for p in np.flatnonzero(eng._flag):
        a, b = sorted((int(eng.ids[eng._pair_i[p]]), int(eng.ids[eng._pair_j[p]])))
        out[(a, b)] = (eng._ht[p].copy(), eng._hr[p].copy())
    return out


def test_a_strike_off_by_remove_keeps_the_engine_and_every_surviving_contact_history(settled):
    import copy

    eng = copy.deepcopy(settled)
    before, t0, steps0 = _histories(eng), eng.time, eng.step_count
    doomed = eng.pos[:, 2] + eng.radius > 0.025
    survivors = np.sort(eng.ids[~doomed])  # new id k is old id survivors[k]
    assert eng.remove(lambda p, r: p[:, 2] + r > 0.025) == doomed.sum() > 0
    assert eng.n == survivors.size and eng.time == t0 and eng.step_count == steps0
    after = {(int(survivors[a]), int(survivors[b])): h for (a, b), h in _histories(eng).items()}
    kept = {k: h for k, h in before.items() if k[0] in set(survivors) and k[1] in set(survivors)}
    assert kept and set(after) == set(kept)
    for k, (ht, hr) in kept.items():
        assert np.array_equal(after[k][0], ht) and np.array_equal(after[k][1], hr)
    assert sorted(eng.ids) == list(range(eng.n))
    eng.step(500)  # and it runs on
    assert np.all(np.isfinite(eng.pos))


def test_remove_refuses_a_wrong_mask_or_everything(settled):
    import copy

    eng = copy.deepcopy(settled)
    with pytest.raises(ValueError, match="doomed must be a mask of shape"):
        eng.remove(np.ones(3, bool))
    with pytest.raises(ValueError, match="every particle"):
        eng.remove(np.ones(eng.n, bool))
    assert eng.remove(np.zeros(eng.n, bool)) == 0


def test_a_pickled_engine_restarts_with_the_same_bits(settled):
    import copy
    import pickle

    a = copy.deepcopy(settled)
    a.step(300)
    b = pickle.loads(pickle.dumps(a))
    a.step(700)
    b.step(700)
    assert np.array_equal(a.pos, b.pos) and np.array_equal(a.omega, b.omega)
    assert np.array_equal(a._ht, b._ht) and a.time == b.time


def test_set_material_changes_the_friction_and_keeps_the_engine_and_histories(settled):
    """Lowering the friction of a settled bed in place: the same engine and histories, and the
    new constants are those a new engine of that material would have."""
    import copy

    eng = copy.deepcopy(settled)
    before, t0 = _histories(eng), eng.time
    slippery = eng.material.replace(friction=0.1, rolling_friction=0.05)
    eng.set_material(slippery)
    fresh = DEMEngine(eng.pos, eng.radius, slippery, box=(0.08, 0.08), dt=eng.dt)
    assert np.array_equal(eng._params, fresh._params)
    assert eng.time == t0 and _histories(eng).keys() == before.keys()
    eng.step(300)
    assert np.all(np.isfinite(eng.pos))


def test_set_material_refuses_a_change_of_mass_or_stiffness_by_name(settled):
    import copy

    eng = copy.deepcopy(settled)
    with pytest.raises(ValueError, match="material.young must stay"):
        eng.set_material(eng.material.scaled_young(0.5))
    with pytest.raises(ValueError, match="material.density must stay"):
        eng.set_material(eng.material.replace(density=1000.0))
