"""``sinkenv bench`` on worker processes: a DEM case's footsteps (one bed, one footprint each)
run in parallel and are kept as they finish, with the ensemble the serial run gives."""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field

import pytest

from sinkenv.bench import BenchCase
from sinkenv.bench.simulation import BenchResult, LoadCurve
from sinkenv.cli import FootstepStore, main, run_ensemble
from sinkenv.errors import SlopeFailure


def fake_result(seed: int, offset: float) -> BenchResult:
    """A footstep whose numbers depend on its bed and footprint, with floats that a round trip
    through millimetres would not give back bit for bit."""
    z = 0.01 + 1e-3 * seed / 3.0 + 0.1 * offset / 7.0
    loads = [5.0, 35.0, 66.0]
    return BenchResult(slope_deg=25.0, entry="slow", gravity=9.81, backend="dem",
                       peak_load_N=66.0, sinkage_m=z,
                       curve=LoadCurve(time_s=[0.0, 1.0, 2.0], load_N=loads,
                                       sinkage_m=[0.0, z / math.pi, z]),
                       palm_speed_end=1e-5, max_limit_violation_rad=0.0,
                       max_limit_violation_m=0.0, wall_s=1.0, sim_time_s=2.0, soil="toyoura",
                       extras={"packing_bulk": 0.52 + seed / 1e4, "drift_mm": 0.0,
                               "max_geom_depth_ratio": 0.1, "prepare_s": 0.0})


@dataclass
class Settings:
    seeds: tuple = (0, 1, 2)
    footprints: tuple = (-0.03, 0.0, 0.03)


@dataclass
class FakeCase:
    """A DEM case's interface as run_ensemble uses it; bed ``failing`` has a failed slope."""
    slope_deg: float = 25.0
    entry: str = "slow"
    soil: str = "toyoura"
    gravity: str = "earth"
    dem: Settings = field(default_factory=Settings)
    failing: tuple = ()

    def simulate(self, progress=False, offset=0.0, seed=None):
        if seed in self.failing:
            raise SlopeFailure(f"bed {seed} still flows")
        return None, fake_result(seed, offset)


def same(a: BenchResult, b: BenchResult) -> bool:
    return (a.sinkage_m == b.sinkage_m and a.curve.sinkage_m == b.curve.sinkage_m
            and a.curve.ci_m == b.curve.ci_m and a.extras == b.extras)


def test_the_ensemble_is_what_the_bench_case_itself_gives(monkeypatch):
    monkeypatch.setattr(BenchCase, "simulate",
                        lambda self, progress=False, offset=0.0, seed=None:
                        (None, fake_result(seed, offset)))
    case = BenchCase(slope_deg=25.0, entry="slow")
    assert same(run_ensemble(case), case.run())


@pytest.mark.parametrize("workers", [1, 2])
def test_worker_processes_give_the_serial_runs_bits(workers):
    serial = run_ensemble(FakeCase())
    assert same(run_ensemble(FakeCase(), workers=workers), serial)
    assert serial.extras["n_beds"] == 3 and len(serial.extras["samples"]) == 9


def test_a_stopped_run_keeps_its_footsteps_and_the_rerun_runs_only_the_rest(tmp_path):
    calls = []

    @dataclass
    class Stopping(FakeCase):
        stop_after: int | None = None

        def simulate(self, progress=False, offset=0.0, seed=None):
            if self.stop_after is not None and len(calls) == self.stop_after:
                raise KeyboardInterrupt
            calls.append((seed, offset))
            return super().simulate(progress, offset, seed)

    path, request = tmp_path / "out.json.footsteps.json", {"options": {"x": 1}}
    with pytest.raises(KeyboardInterrupt):
        run_ensemble(Stopping(stop_after=4), store=FootstepStore(path, request))
    assert len(json.loads(path.read_text())["footsteps"]) == 4
    calls.clear()
    resumed = run_ensemble(Stopping(), store=FootstepStore(path, request))
    assert len(calls) == 5  # the other five footsteps only
    assert same(resumed, run_ensemble(FakeCase()))  # exactly the unbroken run's numbers
    # a store of other options or code is not read
    calls.clear()
    run_ensemble(Stopping(), store=FootstepStore(path, {"options": {"x": 2}}))
    assert len(calls) == 9


def test_a_failed_bed_is_recorded_and_every_bed_failing_is_a_slope_failure():
    r = run_ensemble(FakeCase(failing=(1,)), workers=2)
    assert r.extras["bed_seeds"] == [0, 2]
    assert r.extras["failed_beds"] == [{"seed": 1, "error": "bed 1 still flows"}]
    with pytest.raises(SlopeFailure, match="every bed failed"):
        run_ensemble(FakeCase(failing=(0, 1, 2)))


def test_bench_refuses_a_bad_worker_count_naming_it(capsys):
    assert main(["bench", "--workers", "0", "--quiet"]) == 2
    assert "--workers" in capsys.readouterr().err


@dataclass
class BlowingUp(FakeCase):
    def simulate(self, progress=False, offset=0.0, seed=None):
        from sinkenv.errors import SimulationError

        if seed == 0:
            raise SimulationError("a grain at 3 m/s")
        return super().simulate(progress, offset, seed)


@pytest.mark.parametrize("workers", [1, 2])
def test_a_footstep_that_blows_up_stops_the_case_and_says_why(workers, tmp_path):
    from sinkenv.errors import SimulationError

    store = FootstepStore(tmp_path / "f.json", {"options": {}})
    with pytest.raises(SimulationError, match="3 m/s"):
        run_ensemble(BlowingUp(dem=Settings(seeds=(1, 0, 2))), workers=workers, store=store)
    assert all("|0|" not in k for k in store.done)  # the failed footstep is not kept as done
