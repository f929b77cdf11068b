"""A run that stops on the way up keeps what it measured: the curve up to the stop rides on
the error (``SimulationError.partial``), the sweep writes it into the error row, and the
campaign's ensemble counts that footprint at the loads it reached. A grain pressed past the
overlap guard between the gripper and the box floor is named as the box's edge, not as a
blow-up of the bed."""

import json

import mujoco
import numpy as np
import pytest

from sinkenv.bench import BenchCase
from sinkenv.bench.simulation import GripperBench, SimulationError, SlopeFailure
from sinkenv.campaign_table import datasheet
from sinkenv.coupling.dem_ground import DEMGround
from sinkenv.coupling.edges import FLOOR_PINCH_GEOM_RADII, floor_pinch
from sinkenv.distilled import ensemble_curves

from lattice_beds import layer_bed


class StopsAfter:
    """A ground that is the case's own until step ``n``, then fails as a blow-up would."""

    def __init__(self, ground, n: int, error=SimulationError):
        self.ground, self.n, self.k, self.error = ground, n, 0, error
        self.name = ground.name

    def attach(self, *a):
        self.ground.attach(*a)

    def before_step(self, model, data):
        self.k += 1
        if self.k >= self.n:
            raise self.error(f"stopped at step {self.k}")
        self.ground.before_step(model, data)


def _stopping(entry: str, fraction: float, error=SimulationError):
    case = BenchCase(backend="rigid", entry=entry, peak_load=20.0)
    bench, protocol = case.prepare()
    steps = int(round(case.simulate()[1].sim_time_s / bench.model.opt.timestep))
    bench.ground = StopsAfter(bench.ground, int(fraction * steps), error)
    with pytest.raises(error) as info:
        case.execute(bench, protocol)
    return case, info.value


@pytest.mark.parametrize("entry, when", [("slow", 0.8), ("fast", 0.4)])
def test_a_run_stopped_on_the_rise_keeps_its_curve_up_to_the_stop(entry, when):
    case, exc = _stopping(entry, when)
    whole = case.simulate()[1]
    part = exc.partial
    assert part is not None and part.extras["partial"] and "stopped at step" in part.extras["stopped"]
    n = len(part.curve.load_N)
    assert 1 < n < len(whole.curve.load_N)
    # the same run up to the stop: the kept points are the finished run's first points
    assert part.curve.load_N == whole.curve.load_N[:n]
    assert part.curve.sinkage_m == whole.curve.sinkage_m[:n]
    assert part.sinkage_m == part.curve.sinkage_m[-1]
    assert part.extras["stopped_at_load_N"] == part.curve.load_N[-1] < case.peak_N
    assert part.soil == case.soil and "time_compression" in part.extras  # labelled as the case's


def test_a_stop_before_the_rise_and_a_slope_failure_carry_no_curve():
    assert _stopping("fast", 0.001)[1].partial is None
    assert _stopping("slow", 0.8, SlopeFailure)[1].partial is None


# ------------------------------------------------------------------ the gripper at the floor
def test_an_overlap_is_the_floor_pinch_only_with_the_grain_and_a_geom_near_the_floor():
    r = 0.002
    near = np.array([0.05, FLOOR_PINCH_GEOM_RADII * r * 0.9])
    assert floor_pinch(2.5 * r, r, near) == pytest.approx(near.min())
    assert floor_pinch(7.0 * r, r, near) is None             # the grain up in the bed
    assert floor_pinch(2.5 * r, r, near + 0.02) is None      # the gripper far above the floor


@pytest.mark.parametrize("gap_radii, says", [(2.6, "pressed grains onto the sandbox floor"),
                                              (16.0, "DEM bed blew up")])
def test_a_grain_crushed_on_the_floor_under_the_gripper_is_named_as_the_box_edge(gap_radii, says):
    """One layer of grains; the gripper's lowest point ``gap_radii`` grain radii above the
    floor (above the layer's top, touching none), one grain pushed 0.35 radii into the floor:
    past the guard (0.3). Near the gripper it is the box's edge, far from it a blow-up."""
    rad = 0.005
    ground = DEMGround(layer_bed(rad, (0.30, 0.30)))
    bench = GripperBench(0.0, ground=ground)
    m, d = bench.model, bench.data

    def lowest() -> float:
        gpos = d.geom_xpos[ground.geoms] @ ground.R + ground.c
        gmat = np.einsum("ji,gjk->gik", ground.R, d.geom_xmat[ground.geoms].reshape(-1, 3, 3))
        return float(ground.lowest_points(gpos, gmat.reshape(-1, 9)).min())

    d.qpos[bench.index.slide_qpos] -= lowest() - gap_radii * rad
    mujoco.mj_forward(m, d)
    assert lowest() == pytest.approx(gap_radii * rad, abs=1e-6)
    e = ground.engine
    k = int(np.argmin(np.linalg.norm(e.pos[:, :2] - ground.c[:2], axis=1)))  # under the palm
    e.pos[k, 2] = 0.65 * rad
    with pytest.raises(SimulationError, match=says):
        mujoco.mj_step1(m, d)
        ground.before_step(m, d)


# ------------------------------------------------------------------ the campaign's rows
def _row(seed, x, load, sink, status="ok"):
    return {"soil": "toyoura", "gravity": "earth", "entry": "slow", "slope_deg": "35.0",
            "seed": str(seed), "footprint_mm": str(x), "status": status,
            "key": f"dem|toyoura|earth|35|slow|4|{seed}|x{x}|peak1.5",
            "message": "SimulationError: stopped" if status == "error" else "",
            "curve": json.dumps({"load_N": load, "sinkage_mm": sink})}


def test_a_partial_footprint_counts_at_the_loads_it_reached_and_no_further():
    loads = [0.0, 33.0, 66.0, 99.0]
    full = [_row(b, x, loads, [0.0, 10.0 + b + x, 20.0 + b + x, 30.0 + b + x])
            for b in (0, 1, 2) for x in (0, 1)]
    part = _row(2, 2, loads[:3], [0.0, 40.0, 50.0], status="error")
    [with_part] = ensemble_curves(full + [part], n_load=4)
    [without] = ensemble_curves(full, n_load=4)
    assert with_part.f_star == without.f_star  # the finished rows span the grid
    # at 66 N (grid point 2) bed 2's mean holds the partial footprint, at 99 N it does not
    bed2_at_66 = np.mean([22.0, 23.0, 50.0])
    assert with_part.mean_mm[2] == pytest.approx(np.mean([20.5, 21.5, bed2_at_66]))
    assert with_part.mean_mm[3] == pytest.approx(without.mean_mm[3])
    assert with_part.n_beds == 3


def test_without_partial_rows_the_ensemble_is_unchanged_and_curveless_errors_are_skipped():
    loads = [5.0, 66.0]
    rows = [_row(b, 0, loads, [0.0, 10.0 + b]) for b in (0, 1, 2)]
    blown = dict(_row(1, 1, loads, [0.0, 99.0], status="error"), curve="")
    [a] = ensemble_curves(rows)
    [b] = ensemble_curves(rows + [blown])
    assert a.mean_mm == b.mean_mm and a.ci_mm == b.ci_mm


def test_the_datasheet_says_how_far_a_stopped_row_got(tmp_path):
    rows = [dict(_row(0, 0, [5.0, 33.0, 71.5], [0.0, 1.0, 2.0], status="error"),
                 code_version="x", wall_s="1.0", finished_at="2026-12-21T00:00:00",
                 backend="dem", radius_mm="4.0", peak_load_N="99.0", sinkage_mm="",
                 max_geom_depth_ratio="", packing_bulk="", runout_diameters="", worker="w")]
    sheet = datasheet(rows, tmp_path / "campaign.csv")
    assert "its curve kept up to 71.5 N, where it stopped" in sheet
