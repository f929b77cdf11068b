"""A kinematic tool: the punch loop as a library piece, the same bits as writing it by hand."""
from __future__ import annotations

import copy

import numpy as np
import pytest

from sinkenv.coupling.geom_contacts import GeomContacts
from sinkenv.coupling.geometry import CYLINDER
from sinkenv.coupling.kinematic_tool import KinematicTool
from sinkenv.dem import DEMEngine, lattice_bed, settle

BOX = (0.08, 0.08)


@pytest.fixture(scope="module")
def bed():
    pos, rad = lattice_bed(BOX, depth=0.03, radius=0.004, seed=2, polydispersity=0.1)
    eng = DEMEngine(pos, rad, "toyoura", box=BOX, max_overlap_ratio=0.3)
    settle(eng, t_max=0.4)
    return eng


def _disc_start(eng):
    top = float((eng.pos[:, 2] + eng.radius).max())
    return np.array([0.04, 0.04, top + 0.0005 + 0.005])  # face 0.5 mm above the highest grain


def test_a_pushed_disc_meets_a_rising_force_and_matches_the_hand_written_loop(bed):
    a, b = copy.deepcopy(bed), copy.deepcopy(bed)
    start, v = _disc_start(bed), np.array([0.0, 0.0, -0.05])
    tool = KinematicTool(a, [CYLINDER], [[0.015, 0.005, 0.0]], start, v)
    t, origin, wrench = tool.run(0.1, record_dt=0.005)
    # the same loop by hand
    disc = GeomContacts(b, [CYLINDER], [[0.015, 0.005, 0.0]], [0], 1)
    rot, w = np.eye(3).reshape(1, 9), np.zeros((1, 3))
    for k in range(int(round(0.1 / b.dt))):
        gpos = start.reshape(1, 3) + v.reshape(1, 3) * (k * b.dt)
        f, tq, _ = disc.compute(gpos, rot, gpos, v.reshape(1, 3), w)
        b.step(1, external_force=f, external_torque=tq)
    assert np.array_equal(a.pos, b.pos) and np.array_equal(a.omega, b.omega)
    assert origin[-1, 2] == pytest.approx(start[2] + v[2] * t[-1])
    assert wrench[0, 2] == 0.0 and wrench[-1, 2] > 1.0  # out of contact, then pushed back up
    assert tool.time == pytest.approx(0.1, abs=bed.dt)


def test_a_path_gives_the_pose_and_a_tool_outside_the_box_is_refused_by_name(bed):
    eng = copy.deepcopy(bed)
    start = _disc_start(bed)
    tool = KinematicTool(eng, [CYLINDER], [[0.015, 0.005, 0.0]], start,
                         path=lambda t: (start + [0.3 * t, 0.0, 0.0], [0.3, 0.0, 0.0]))
    tool.step(10)
    assert tool.pose()[0][0, 0] == pytest.approx(start[0] + 0.3 * 10 * eng.dt)
    far = KinematicTool(copy.deepcopy(bed), [CYLINDER], [[0.015, 0.005, 0.0]],
                        start + [0.05, 0.0, 0.0])
    with pytest.raises(ValueError, match="gpos"):
        far.step()


def test_bad_tool_input_is_refused_by_name(bed):
    with pytest.raises(ValueError, match=r"velocity must have shape \(3,\)"):
        KinematicTool(bed, [CYLINDER], [[0.01, 0.005, 0.0]], [0.04, 0.04, 0.05], [0.0, 1.0])
    with pytest.raises(ValueError, match="start must be finite"):
        KinematicTool(bed, [CYLINDER], [[0.01, 0.005, 0.0]], [0.04, np.nan, 0.05])
    with pytest.raises(ValueError, match=r"offsets must have shape \(1, 3\)"):
        KinematicTool(bed, [CYLINDER], [[0.01, 0.005, 0.0]], [0.04, 0.04, 0.05],
                      offsets=np.zeros((2, 3)))
