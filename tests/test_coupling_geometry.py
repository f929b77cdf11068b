"""Exact sphere-geom distances, checked against MuJoCo's own narrow phase (mj_geomDistance)."""

import mujoco
import numpy as np
import pytest

from sinkenv.coupling.geometry import sphere_geom

SHAPES = {
    "capsule": '<geom name="g" type="capsule" size="0.006 0.012" pos="0.01 -0.02 0.03" euler="20 40 -10"/>',
    "box": '<geom name="g" type="box" size="0.005 0.007 0.006" pos="-0.01 0.02 0.01" euler="-30 15 60"/>',
    "cylinder": '<geom name="g" type="cylinder" size="0.03 0.01" pos="0.0 0.0 0.02" euler="10 -25 5"/>',
    "sphere": '<geom name="g" type="sphere" size="0.008" pos="0.01 0.01 0.0"/>',
}


def _model(shape, r):
    xml = f"""<mujoco><worldbody>{SHAPES[shape]}
      <body name="p" mocap="true"><geom name="s" type="sphere" size="{r}"/></body>
    </worldbody></mujoco>"""
    return mujoco.MjModel.from_xml_string(xml)


@pytest.mark.parametrize("shape", sorted(SHAPES))
def test_distance_matches_mujoco_outside_the_geom(shape):
    r = 0.004
    m = _model(shape, r)
    d = mujoco.MjData(m)
    g = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "g")
    s = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "s")
    rng = np.random.default_rng(0)
    checked = 0
    for _ in range(400):
        d.mocap_pos[0] = rng.uniform(-0.05, 0.05, 3)
        mujoco.mj_forward(m, d)
        fromto = np.zeros(6)
        dist = mujoco.mj_geomDistance(m, d, g, s, 1.0, fromto)
        if dist < 0.0:
            continue  # MuJoCo's penetration depth convention differs inside; tested below
        c = d.geom_xpos[s]
        depth, nx, ny, nz = sphere_geom(c[0], c[1], c[2], r, m.geom_type[g], d.geom_xpos[g],
                                        d.geom_xmat[g], m.geom_size[g])
        assert -depth == pytest.approx(dist, abs=1e-7)
        # the normal points from the geom's closest surface point to the particle centre
        surf = fromto[:3]
        n = np.array([nx, ny, nz])
        assert np.linalg.norm(n) == pytest.approx(1.0)
        assert np.allclose(surf + n * (dist + r), c, atol=1e-6)
        checked += 1
    assert checked > 100


@pytest.mark.parametrize("shape", ["box", "cylinder", "capsule"])
def test_centre_inside_is_pushed_out_through_the_nearest_face(shape):
    r = 0.004
    m = _model(shape, r)
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    g = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "g")
    pos, mat, size = d.geom_xpos[g], d.geom_xmat[g], m.geom_size[g]
    R = mat.reshape(3, 3)
    # a point just inside the local +x face (box) / the side (cylinder, capsule)
    inset = 0.001
    local = np.array([size[0] - inset, 0.0, 0.0])
    c = pos + R @ local
    depth, nx, ny, nz = sphere_geom(*c, r, m.geom_type[g], pos, mat, size)
    assert depth == pytest.approx(r + inset, abs=1e-9)
    assert np.allclose([nx, ny, nz], R[:, 0], atol=1e-9)
    # moving the centre out along the normal by depth - r just touches the surface
    c2 = c + np.array([nx, ny, nz]) * (depth - r + r)
    assert sphere_geom(*c2, r, m.geom_type[g], pos, mat, size)[0] == pytest.approx(0.0, abs=1e-9)


def test_the_edge_checks_apply_to_any_tool():
    """A disc of one's own (a cylinder, r 50 mm, half-height 10 mm) tipped by 90 degrees: its
    lowest point is its rim, r below its centre; clipping and the floor are refused by name."""
    from sinkenv.coupling.edges import check_edges, lowest_points
    from sinkenv.errors import SimulationError

    T = mujoco.mjtGeom
    gtype = np.array([T.mjGEOM_CYLINDER, T.mjGEOM_BOX])
    gsize = np.array([[0.05, 0.01, 0.0], [0.02, 0.03, 0.04]])
    tipped = np.array([[1, 0, 0], [0, 0, -1], [0, 1, 0]], float).ravel()
    gmat = np.stack([tipped, np.eye(3).ravel()])
    gpos = np.array([[0.1, 0.1, 0.2], [0.2, 0.2, 0.3]])
    assert lowest_points(gtype, gsize, gpos, gmat) == pytest.approx([0.15, 0.26])
    check_edges(0.5, [0.15, 0.26], t=1.0, tool="disc")  # inside the DEM's edges: no error
    with pytest.raises(SimulationError, match="inside a disc geom"):
        check_edges(1.2, [0.15], t=1.0, tool="disc")
    with pytest.raises(SimulationError, match="disc reached the sandbox floor"):
        check_edges(0.1, [-0.001], t=1.0, tool="disc")


def test_half_extents_bound_every_geom_type_tightly_at_any_orientation():
    """The bounding half-widths against points sampled on each geom's surface."""
    from scipy.spatial.transform import Rotation

    from sinkenv.coupling.edges import half_extents
    from sinkenv.coupling.geometry import BOX, CAPSULE, CYLINDER, SPHERE

    rng = np.random.default_rng(4)
    th = np.linspace(0, 2 * np.pi, 721)
    for _ in range(5):
        rot = Rotation.random(random_state=rng).as_matrix()
        size = {BOX: [0.01, 0.02, 0.03], CAPSULE: [0.01, 0.03, 0.0],
                CYLINDER: [0.02, 0.01, 0.0], SPHERE: [0.015, 0.0, 0.0]}
        pts = {BOX: np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
               * size[BOX],
               CYLINDER: np.concatenate([np.c_[0.02 * np.cos(th), 0.02 * np.sin(th),
                                               np.full_like(th, z)] for z in (-0.01, 0.01)])}
        for t, local in pts.items():
            reach = np.abs(local @ rot.T).max(axis=0)
            got = half_extents([t], [size[t]], rot.reshape(1, 9))[0]
            assert got == pytest.approx(reach, rel=1e-4, abs=1e-9)
        axis = rot[:, 2]
        got = half_extents([CAPSULE], [size[CAPSULE]], rot.reshape(1, 9))[0]
        assert got == pytest.approx(np.abs(axis) * 0.03 + 0.01)
        assert half_extents([SPHERE], [size[SPHERE]], rot.reshape(1, 9))[0] == pytest.approx(
            [0.015] * 3)
