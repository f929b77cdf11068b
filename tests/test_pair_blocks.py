"""The pair kernel in blocks (vector lanes) against the scalar reference, pair by pair."""
import os

import mujoco
import numba
import numpy as np
import pytest

from sinkenv.coupling.geom_contacts import GeomContacts
from sinkenv.dem import DEMEngine, Material, random_insertion
from sinkenv.dem.forces import pair_forces
from sinkenv.dem.pair_blocks import _laws, pair_forces_blocked

SAND = Material(friction=0.6, rolling_friction=0.2, name="sand")
RTOL = 1e-12


def _bed(pair_kernel="scalar", n=2500, steps=8000):
    pos, rad = random_insertion(((0.004, 0.096), (0.004, 0.096), (0.004, 0.36)), n=n,
                                radius=0.004, polydispersity=0.1, seed=1)
    eng = DEMEngine(pos, rad, SAND, box=(0.1, 0.1), dt=3e-5, pair_kernel=pair_kernel)
    eng.step(steps)
    return eng


@pytest.fixture(scope="module")
def settled():
    return _bed()


@pytest.fixture(scope="module")
def pressed(settled):
    """The settled bed with a disc (r 30 mm) pushed 4 mm into it at 40 mm/s: contacts that
    slide and rolling torques at their cap."""
    import copy

    eng = copy.deepcopy(settled)
    top = float(np.max(eng.pos[:, 2] + eng.radius))
    cyl = int(mujoco.mjtGeom.mjGEOM_CYLINDER)
    disc = GeomContacts(eng, [cyl], [[0.03, 0.01, 0.0]], [0], 1)
    v, w, rot = np.array([[0.0, 0.0, -0.04]]), np.zeros((1, 3)), np.eye(3).reshape(1, 9)
    start = np.array([[0.05, 0.05, top + 0.01]])
    for k in range(4000):
        gpos = start + v * (k * eng.dt)
        f, t, _ = disc.compute(gpos, rot, gpos, v, w)
        eng.step(1, external_force=f, external_torque=t)
    return eng


def _one_pass(eng, blocked: bool) -> dict:
    out = dict(flag=eng._flag.copy(), ht=eng._ht.copy(), hr=eng._hr.copy(),
               jout=eng._jout.copy(), force=np.zeros_like(eng.force),
               torque=np.zeros_like(eng.torque), overlap=np.zeros_like(eng._pair_ov))
    common = (eng._row_ptr, eng._pair_j, eng._pconst, out["flag"], out["ht"], out["hr"],
              out["jout"], out["force"], out["torque"], eng._params, eng._rlo, eng._rhi,
              out["overlap"])
    state = (eng.pos, eng.vel, eng.omega, eng.radius)
    if blocked:
        pair_forces_blocked(*state, eng._pair_i, *common)
    else:
        pair_forces(*state, *common)
    return out


def _assert_same(eng):
    ref, new = _one_pass(eng, False), _one_pass(eng, True)
    assert np.array_equal(ref["flag"], new["flag"])
    for key in ("ht", "hr", "jout", "force", "torque", "overlap"):
        scale = np.abs(ref[key]).max(axis=0)  # per component
        assert np.all(np.abs(new[key] - ref[key]) <= RTOL * scale + 1e-300), key
    return ref


def test_the_blocked_kernel_matches_the_scalar_one_pair_by_pair_on_a_settled_bed(settled):
    ref = _assert_same(settled)
    assert np.count_nonzero(ref["flag"]) > settled.n  # a bed in contact, not a gas


def test_the_blocked_kernel_matches_on_a_bed_under_a_tool_with_sliding_and_capped_rolling(
        pressed):
    ref = _assert_same(pressed)
    # the pressed bed exercises the laws' branches: sliding contacts (|Ft| = mu Fn) and
    # rolling torques at their cap, which the blocked kernel takes as selects
    i, j = pressed._pair_i.astype(np.int64), pressed._pair_j.astype(np.int64)
    on = ref["flag"] != 0
    d = pressed.pos[j[on]] - pressed.pos[i[on]]
    dist = np.linalg.norm(d, axis=1)
    n = d / dist[:, None]
    f = ref["jout"][on, :3]
    fn = -np.einsum("ij,ij->i", f, n)
    ft = np.linalg.norm(f + fn[:, None] * n, axis=1)
    sliding = np.isclose(ft, SAND.friction * fn, rtol=1e-9) & (fn > 0)
    hr = np.linalg.norm(ref["hr"][on], axis=1)
    r_eff = pressed._pconst[on, 0]
    capped = np.isclose(hr, SAND.rolling_friction * r_eff * fn, rtol=1e-9) & (fn > 0)
    assert sliding.sum() > 10 and capped.sum() > 10


@pytest.mark.skipif(os.environ.get("NUMBA_CPU_NAME", "host") != "host",
                    reason="a check of the host build: NUMBA_CPU_NAME names another target")
def test_the_laws_loop_is_vectorised():
    """The compiler turned the laws' loop into packed (4-lane AVX2 or wider) arithmetic: the
    assembly holds packed square roots (scalar builds have only vsqrtsd / sqrtsd)."""
    from sinkenv.dem.contact import FAST
    from sinkenv.dem.pair_blocks import BLOCK, N_FIELDS

    laws = numba.njit(**{**FAST, "cache": False})(_laws.py_func)  # cached code hides its asm
    laws(np.ones(N_FIELDS * BLOCK), 8, 1e7, 1e7, -1.0, -1.0, 0.5, 0.1, 1.0, 1e-5)
    asm = laws.inspect_asm(laws.signatures[0])
    assert "sqrtpd" in asm, "the laws' loop was not vectorised"


def test_a_blocked_run_is_deterministic_and_independent_of_the_thread_count():
    old = numba.get_num_threads()
    runs = []
    try:
        for threads in (1, numba.config.NUMBA_NUM_THREADS, 1):
            numba.set_num_threads(threads)
            runs.append(_bed("blocked", steps=600).pos)
    finally:
        numba.set_num_threads(old)
    assert np.array_equal(runs[0], runs[2])
    assert np.array_equal(runs[0], runs[1])


def test_a_blocked_run_follows_the_scalar_one_until_chaos_takes_over():
    """Equal to rounding per step, so two short runs agree far below a grain's scale."""
    a, b = _bed("scalar", steps=300), _bed("blocked", steps=300)
    assert np.abs(a.pos - b.pos).max() < 1e-9  # m; a grain is 8e-3 m across


def test_an_unknown_pair_kernel_is_refused_by_name():
    with pytest.raises(ValueError, match="pair_kernel='simd'; allowed values"):
        DEMEngine([[0.05, 0.05, 0.01]], 0.004, SAND, box=(0.1, 0.1), pair_kernel="simd")
