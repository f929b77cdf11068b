"""The 41-body gripper MJCF: structure, springs, limits, mass and size as documented."""

import math
import re

import mujoco
import numpy as np
import pytest

from sinkenv.gripper_design import DEFAULT_DESIGN as D
from sinkenv.gripper_design import GripperDesign
from sinkenv.mjcf_build import gripper_xml, readme_with_table
from sinkenv.model import GripperIndex, ModelError, bench_model, max_stable_timestep, mjcf_path

ANALYTIC = {int(mujoco.mjtGeom.mjGEOM_CAPSULE), int(mujoco.mjtGeom.mjGEOM_BOX),
            int(mujoco.mjtGeom.mjGEOM_CYLINDER), int(mujoco.mjtGeom.mjGEOM_SPHERE)}


@pytest.fixture(scope="module")
def gripper():
    return mujoco.MjModel.from_xml_path(str(mjcf_path("gripper.xml")))


def test_committed_mjcf_and_readme_match_the_design_table():
    assert mjcf_path("gripper.xml").read_text() == gripper_xml(D)
    readme = mjcf_path("README.md").read_text()
    assert readme == readme_with_table(readme, D)


def test_exactly_41_named_bodies(gripper):
    names = {mujoco.mj_id2name(gripper, mujoco.mjtObj.mjOBJ_BODY, b) for b in range(1, gripper.nbody)}
    expected = {"palm"} | {f"finger{i}_slider" for i in range(1, 9)} | {
        f"finger{i}_phalanx{j}" for i in range(1, 9) for j in range(1, 5)}
    assert gripper.nbody - 1 == 41
    assert names == expected


def test_phalanx_chain_topology(gripper):
    bid = lambda n: mujoco.mj_name2id(gripper, mujoco.mjtObj.mjOBJ_BODY, n)  # noqa: E731
    for i in range(1, 9):
        assert gripper.body_parentid[bid(f"finger{i}_slider")] == bid("palm")
        assert gripper.body_parentid[bid(f"finger{i}_phalanx1")] == bid(f"finger{i}_slider")
        for j in range(2, 5):
            assert gripper.body_parentid[bid(f"finger{i}_phalanx{j}")] == bid(f"finger{i}_phalanx{j - 1}")


def _joint(m, name):
    j = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, name)
    assert j >= 0, name
    return j


def test_finger_joints_have_springs_and_limits_as_documented(gripper):
    m = gripper
    lo, hi = (math.radians(a) for a in D.phalanx_range)
    for i in range(1, 9):
        s = _joint(m, f"finger{i}_slide")
        assert m.jnt_type[s] == mujoco.mjtJoint.mjJNT_SLIDE
        assert m.jnt_stiffness[s] == pytest.approx(D.slider_stiffness)
        assert m.dof_damping[m.jnt_dofadr[s]] == pytest.approx(D.slider_damping)
        assert m.jnt_limited[s] and tuple(m.jnt_range[s]) == pytest.approx(D.slider_range)
        for j in range(1, 5):
            h = _joint(m, f"finger{i}_phalanx{j}_hinge")
            assert m.jnt_type[h] == mujoco.mjtJoint.mjJNT_HINGE
            assert m.jnt_stiffness[h] == pytest.approx(D.phalanx_stiffness)
            assert m.qpos_spring[m.jnt_qposadr[h]] == 0.0  # springref = relaxed pose
            assert m.dof_damping[m.jnt_dofadr[h]] == pytest.approx(D.phalanx_damping)
            assert m.jnt_limited[h] and tuple(m.jnt_range[h]) == pytest.approx((lo, hi))
    assert m.ntendon == 0  # the tether is a joint torque, zero while walking


def test_wrist_slides_along_the_load_axis_and_tilts_freely(gripper):
    m = gripper
    palm = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "palm")
    joints = [j for j in range(m.njnt) if m.jnt_bodyid[j] == palm]
    kinds = [(int(m.jnt_type[j]), tuple(m.jnt_axis[j])) for j in joints]
    assert kinds == [(int(mujoco.mjtJoint.mjJNT_SLIDE), (0, 0, 1)),
                     (int(mujoco.mjtJoint.mjJNT_HINGE), (1, 0, 0)),
                     (int(mujoco.mjtJoint.mjJNT_HINGE), (0, 1, 0))]
    for j in joints[1:]:
        assert m.jnt_stiffness[j] == 0.0  # universal joint: no restoring spring
    act = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_ACTUATOR, "load")
    assert m.actuator_trnid[act, 0] == joints[0]


def test_total_mass_as_documented(gripper):
    assert gripper.body_mass[1:].sum() == pytest.approx(D.total_mass, rel=1e-9)
    assert 0.5 <= D.total_mass <= 1.0


def test_collision_geoms_analytic_visual_geoms_inert(gripper):
    m = gripper
    coll = [g for g in range(m.ngeom) if m.geom_group[g] == 3]
    vis = [g for g in range(m.ngeom) if m.geom_group[g] == 2]
    assert len(coll) == 41 and len(vis) >= 41
    assert all(int(m.geom_type[g]) in ANALYTIC for g in coll)
    assert all(m.geom_contype[g] == 0 and m.geom_conaffinity[g] == 0 for g in vis)
    # collision geoms never touch each other, and do touch a ground with contype 1 / conaffinity 2
    assert all((m.geom_contype[g] & m.geom_conaffinity[h]) == 0 for g in coll for h in coll)
    assert all(m.geom_contype[g] & 2 and m.geom_conaffinity[g] & 1 for g in coll)


def test_relaxed_diameter_is_250_mm(gripper):
    m = gripper
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    axis = d.xpos[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "palm")][:2]
    extent = 0.0
    for g in range(m.ngeom):
        if m.geom_group[g] != 3 or m.geom_type[g] != mujoco.mjtGeom.mjGEOM_CAPSULE:
            continue
        half = m.geom_size[g, 1] * d.geom_xmat[g].reshape(3, 3)[:, 2]
        for end in (d.geom_xpos[g] + half, d.geom_xpos[g] - half):
            extent = max(extent, np.linalg.norm(end[:2] - axis) + m.geom_size[g, 0])
    assert 2 * extent == pytest.approx(0.250, abs=1e-6)


def test_repeated_parts_use_default_classes():
    xml = mjcf_path("gripper.xml").read_text()
    for cls in ("finger_slide", "phalanx_hinge", "phalanx_collision", "phalanx_visual", "slider_collision"):
        assert len(re.findall(f'class="{cls}"', xml)) >= 8, cls
    # no per-instance physical parameters: they live in the defaults
    body_part = xml.split("<worldbody>")[1]
    assert "stiffness=" not in body_part and "mass=" not in body_part


def test_timestep_too_large_for_the_joint_springs_is_refused():
    limit = max_stable_timestep(bench_model())
    assert 1e-4 < limit < 0.01
    bench_model(timestep=0.9 * limit)
    with pytest.raises(ModelError, match="timestep"):
        bench_model(timestep=1.1 * limit)


def test_index_finds_the_gripper(gripper):
    ix = GripperIndex.of(bench_model())
    assert len(ix.gripper_bodies) == 41 and len(ix.collision_geoms) == 41
    assert len(ix.hinge_joints) == 32 and len(ix.slider_joints) == 8


def test_free_mount_adds_two_horizontal_slides_before_the_universal_joint():
    m = bench_model(0.0, mount="free", wrist="universal")
    turret = bench_model(0.0, wrist="universal")
    assert m.njnt == turret.njnt + 2
    # the rigid wrist (the default) has no hinges: the palm is welded to its slides
    assert bench_model(0.0, mount="free").njnt == m.njnt - 2
    palm = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "palm")
    names = [mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_JOINT, j)
             for j in range(m.njnt) if m.jnt_bodyid[j] == palm]
    # the slides come before the hinges, so they stay horizontal however the palm tilts
    assert names == ["wrist_slide", "wrist_x", "wrist_y", "wrist_roll", "wrist_pitch"]
    for n, axis in (("wrist_x", [1, 0, 0]), ("wrist_y", [0, 1, 0])):
        j = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, n)
        assert m.jnt_type[j] == mujoco.mjtJoint.mjJNT_SLIDE
        assert np.allclose(m.jnt_axis[j], axis)
        assert m.jnt_stiffness[j] == 0.0 and m.dof_damping[m.jnt_dofadr[j]] == 0.0


def test_unknown_mount_is_refused_by_name():
    with pytest.raises(ValueError, match="mount must be one of"):
        bench_model(0.0, mount="gantry")


def test_pivot_height_moves_the_universal_joints_centre_up_the_palm_axis():
    for mount in ("turret", "free"):
        m = bench_model(0.0, mount=mount, pivot_height=0.05, wrist="universal")
        for name in ("wrist_roll", "wrist_pitch"):
            assert np.allclose(m.jnt_pos[m.joint(name).id], [0.0, 0.0, 0.05])
    # the default is the design's: the palm centre, as in the study's model
    assert GripperDesign().wrist_pivot_height == 0.0
    m = bench_model(0.0, wrist="universal")
    assert np.allclose(m.jnt_pos[m.joint("wrist_pitch").id], 0.0)


@pytest.mark.parametrize("h,says", [(-0.01, r"\[0, 0\.25\] m"), (0.3, r"\[0, 0\.25\] m"),
                                     (float("nan"), "finite")])
def test_pivot_height_out_of_range_is_refused_by_name(h, says):
    with pytest.raises(ValueError, match=rf"pivot_height.*{says}"):
        bench_model(0.0, pivot_height=h, wrist="universal")
