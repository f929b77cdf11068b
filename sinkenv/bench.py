"""Bench cases: one slope, entry, gravity and backend per case; the reference comparison."""

from __future__ import annotations

from dataclasses import dataclass

from sinkenv.bench_sim import BenchResult, GripperBench, RigidFloor
from sinkenv.constants import gravity_value
from sinkenv.load_law import FastEntry, SlowEntry, bench_peak_load
from sinkenv.reference import bench_sinkage
from sinkenv.validation import check_range

ENTRIES = ("slow", "fast")
BACKENDS = ("rigid",)


@dataclass(frozen=True)
class BenchCase:
    """What one bench run needs; validated on construction."""

    slope_deg: float = 0.0
    entry: str = "fast"
    gravity: float | str = "earth"
    backend: str = "rigid"
    peak_load: float | None = None
    rate: float | None = None
    timestep: float | None = None

    def __post_init__(self) -> None:
        check_range("slope_deg", self.slope_deg, 0.0, 45.0, "deg")
        if self.entry not in ENTRIES:
            raise ValueError(f"entry must be one of {ENTRIES}, got {self.entry!r}")
        if self.backend not in BACKENDS:
            raise ValueError(f"backend must be one of {BACKENDS}, got {self.backend!r}")
        object.__setattr__(self, "gravity", gravity_value(self.gravity))
        if self.peak_load is not None:
            check_range("peak_load", self.peak_load, 5.0, 1000.0, "N")

    def run(self) -> BenchResult:
        ground = RigidFloor()
        bench = GripperBench(self.slope_deg, self.gravity, ground=ground, timestep=self.timestep)
        peak = self.peak_load if self.peak_load is not None else bench_peak_load(self.gravity)
        law = bench.law(peak=peak)
        if self.entry == "fast":
            entry = FastEntry(law) if self.rate is None else FastEntry(law, rate=self.rate)
            return bench.run_fast(entry)
        return bench.run_slow(SlowEntry(law))


def reference_row(result: BenchResult) -> tuple[float | None, float | None]:
    """(measured sinkage in mm, difference in %) where the bench measured this slope."""
    ref = bench_sinkage().get(float(result.slope_deg))
    if ref is None or abs(result.gravity - 9.81) > 1e-9:
        return None, None
    return 1e3 * ref, 100.0 * (result.sinkage_m - ref) / ref


def format_table(results: list[BenchResult]) -> str:
    """Plain-text table: slope, sinkage at peak, reference, difference."""
    lines = [f"{'slope':>6} {'entry':>5} {'backend':>7} {'g':>5} {'peak N':>7} "
             f"{'sinkage mm':>10} {'ref mm':>7} {'diff %':>7} {'wall s':>7}"]
    for r in results:
        ref, diff = reference_row(r)
        lines.append(
            f"{r.slope_deg:6.1f} {r.entry:>5} {r.backend:>7} {r.gravity:5.2f} {r.peak_load_N:7.2f} "
            f"{1e3 * r.sinkage_m:10.3f} {'-' if ref is None else f'{ref:.2f}':>7} "
            f"{'-' if diff is None else f'{diff:+.1f}':>7} {r.wall_s:7.2f}")
    return "\n".join(lines)
