"""Engine behaviour: blow-up detection, determinism, conservation, history carry-over."""
import numpy as np
import numba
import pytest

import sinkenv.dem.engine as engine_module
from sinkenv.dem import DEMBlowUpError, DEMEngine, lattice_bed, load_material

R = 0.004


def small_bed(n=1500, seed=3):
    box = (0.08, 0.06)
    pos, rad = lattice_bed(box, radius=R, seed=seed, polydispersity=0.1, n_particles=n)
    return pos, rad, box


def test_blowup_on_huge_overlap():
    pos = np.array([[0.05, 0.05, 0.05], [0.05 + R, 0.05, 0.05]])  # delta = R
    eng = DEMEngine(pos, R, "toyoura", box=None, gravity=(0, 0, 0))
    with pytest.raises(DEMBlowUpError) as exc:
        eng.step(5)
    assert isinstance(exc.value, RuntimeError)
    assert exc.value.overlap_ratio > 0.1 and exc.value.particle in (0, 1)
    assert "overlap" in str(exc.value)


def test_blowup_on_huge_velocity():
    pos = np.array([[0.05, 0.05, 0.05]])
    eng = DEMEngine(pos, R, "toyoura", box=None, gravity=(0, 0, 0),
                    vel=np.array([[100.0, 0, 0]]))
    with pytest.raises(DEMBlowUpError) as exc:
        eng.step(1)
    assert exc.value.max_speed == pytest.approx(100.0) and exc.value.step == 1


def test_blowup_on_nan_never_returns_nan():
    pos, rad, box = small_bed(200)
    eng = DEMEngine(pos, rad, "toyoura", box=box)
    eng.vel[17, 0] = np.nan
    with pytest.raises(DEMBlowUpError) as exc:
        eng.step(10)
    assert exc.value.particle == 17 and "non-finite" in str(exc.value)


def run_bed(steps, threads):
    old = numba.get_num_threads()
    numba.set_num_threads(threads)
    try:
        pos, rad, box = small_bed()
        eng = DEMEngine(pos, rad, "toyoura", box=box, resort_every=1)
        eng.step(steps)
        return eng
    finally:
        numba.set_num_threads(old)


@pytest.fixture
def parallel_small(monkeypatch):
    """Run small systems on all numba threads (normally serial below SERIAL_BELOW)."""
    monkeypatch.setattr(engine_module, "SERIAL_BELOW", 0)


def test_deterministic_same_seed_same_threads(parallel_small):
    threads = numba.config.NUMBA_NUM_THREADS
    a = run_bed(1500, threads)
    b = run_bed(1500, threads)
    assert a.n_builds > 3 and a.n_contacts > 0  # rebuilds/resorts and contacts exercised
    assert np.array_equal(a.ids, b.ids)
    assert np.array_equal(a.pos, b.pos) and np.array_equal(a.omega, b.omega)
    assert np.array_equal(a._ht, b._ht)


def test_same_result_for_1_and_n_threads(parallel_small):
    a = run_bed(200, 1)
    b = run_bed(200, numba.config.NUMBA_NUM_THREADS)
    assert np.array_equal(a.pos, b.pos) and np.array_equal(a.vel, b.vel)


def test_momentum_conserved_closed_system(parallel_small):
    rng = np.random.default_rng(1)
    pos, rad = lattice_bed((0.05, 0.05), radius=R, seed=1, polydispersity=0.1,
                           n_particles=400, spacing=1.0)
    vel = rng.normal(0.0, 0.2, pos.shape)
    omega = rng.normal(0.0, 20.0, pos.shape)
    eng = DEMEngine(pos, rad, "regolith", box=None, gravity=(0, 0, 0), vel=vel, omega=omega)

    def momenta():
        p = eng.mass @ eng.vel
        l = (eng.mass[:, None] * np.cross(eng.pos, eng.vel)).sum(0) + eng.inertia @ eng.omega
        return p, l

    p0, l0 = momenta()
    scale_p = eng.mass @ np.linalg.norm(eng.vel, axis=1)
    eng.step(600)
    assert eng.n_contacts > 0
    p1, l1 = momenta()
    assert np.abs(p1 - p0).max() < 1e-12 * scale_p
    scale_l = eng.mass @ (np.linalg.norm(eng.pos, axis=1) * np.linalg.norm(eng.vel, axis=1))
    assert np.abs(l1 - l0).max() < 1e-10 * scale_l


def test_history_survives_rebuild_and_resort():
    """Stick two particles tangentially, then rebuild (with re-sort) mid-contact."""
    pos = np.array([[0.06, 0.0, 0.0], [0.0, 0.0, 0.0], [2 * R - 1e-4, 0.0, 0.0]])

    def make():
        eng = DEMEngine(pos, R, "toyoura", box=None, gravity=(0, 0, 0), resort_every=0)
        eng.vel[eng.slots_of([2])[0], 1] = 0.01
        for _ in range(5):
            eng.compute_forces()
        return eng

    a, b = make(), make()
    b.resort_every = 1
    b.rebuild()
    assert not np.array_equal(b.ids, a.ids)  # the re-sort did permute the particles
    fa, _ = a.compute_forces()
    fb, _ = b.compute_forces()
    sa, sb = a.slots_of([1, 2]), b.slots_of([1, 2])
    assert abs(fa[sa[0], 1]) > 0
    assert np.array_equal(fa[sa], fb[sb])
    c = make()  # a fresh history would give a different tangential force
    c._flag[:] = 0
    c._ht[:] = 0
    fc, _ = c.compute_forces()
    assert not np.isclose(fc[c.slots_of([1])[0], 1], fa[sa[0], 1])


def test_external_force_added_each_step():
    eng = DEMEngine(np.array([[0.05, 0.05, 0.05]]), R, "toyoura", box=None,
                    gravity=(0, 0, 0))
    f = np.array([[1e-3, 0.0, 0.0]])
    eng.step(10, external_force=f, external_torque=np.array([[0.0, 0.0, 1e-7]]))
    assert eng.vel[0, 0] == pytest.approx(10 * eng.dt * 1e-3 / eng.mass[0], rel=1e-12)
    assert eng.omega[0, 2] == pytest.approx(10 * eng.dt * 1e-7 / eng.inertia[0], rel=1e-12)
    assert eng.force[0, 0] == pytest.approx(1e-3)


def test_settles_on_floor_under_gravity():
    pos, rad, box = small_bed(300)
    eng = DEMEngine(pos, rad, load_material("toyoura"), box=box)
    eng.step(12000)
    assert eng.pos[:, 2].min() > 0.9 * rad.min()
    assert (eng.pos[:, 0] > 0).all() and (eng.pos[:, 0] < box[0]).all()
    assert (eng.pos[:, 1] > 0).all() and (eng.pos[:, 1] < box[1]).all()
    assert np.sqrt(eng.kinetic_energy() / (0.5 * eng.mass.sum())) < 0.01
