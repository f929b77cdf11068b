"""One footprint of the DEM bench with one part of the model changed: the dashpots or the fingers.

    python benchmarks/footprint_variant.py [--dashpot-divisor D] [--hinge-factor F]
        [--slider-factor F] [--sliding-friction MU --rolling-friction MU_R]
        [--tool-friction MU] [--tool-rolling-friction MU_R] [--peak-factor 1]
        [--opening-limit DEG] [--stop-timeconst S] [--time-compression K] [--slope 0]
        [--entry slow] [--seed 0] [--offset-mm 0] [--json PATH]

Five questions of docs/validation.md, each a one-footprint diagnostic (bed ``--seed``, offset
``--offset-mm``, the cached bed prepared as always; only the run is changed, except for the
grains' friction, which makes beds of their own):

- ``--dashpot-divisor D``: is the load ramp's rate effect the contacts' viscous forces? A
  compression K runs every velocity K times faster, so a dashpot force ``c v`` is K times the
  bench's; D = K gives back the bench's viscous forces at the compression's cost. It divides
  the normal, tangential and rolling dashpots of every contact (grain-grain, grain-wall,
  grain-tool) by wrapping :func:`sinkenv.dem.contact.dashpot_constants` before the engine is
  built ("The load ramp's compression").
- ``--hinge-factor F`` / ``--slider-factor F``: how much of the sinkage is the fingers' own
  give? The gripper's springs are not published (mjcf/README.md: the 32 phalanx hinges' 15 N
  m/rad and the 8 slides' 2000 N/m are chosen); this multiplies their stiffnesses after the
  model is built, and records the joints' final deflections ("The fingers' unpublished
  stiffness").
- ``--sliding-friction MU`` / ``--rolling-friction MU_R``: the grains' sliding and rolling
  friction (default the study's 0.65 and the repose-fitted 0.314 for Toyoura). Do the slopes
  trade against the flat differently when a higher sliding friction with a lower rolling
  friction gives the same angle of repose (``benchmarks/repose_ensemble.py
  --sliding-friction MU --rolling-friction MU_R`` measures the pair's heaps)? The beds are
  filled, settled and tilted with this material (their cache key holds it, so they are
  built once and kept apart from the defaults'); the gripper's and the walls' contacts take
  the grains' friction as always ("The grains' sliding friction at one angle of repose").
- ``--tool-friction MU`` / ``--tool-rolling-friction MU_R``: the gripper's own friction
  against the grains (default the grains' 0.65 / 0.314: the study gives no gripper material,
  so the model takes the sand's). The beds are the defaults'; only the grain-gripper contacts
  change (a tool :class:`~sinkenv.dem.Material`, the grains' with these coefficients, so the
  contact stiffness is the same). 0.35 stands for a smooth polymer finger, an assumption
  ("The fingers' friction against the sand").
- ``--opening-limit DEG``: the phalanx hinges' opening stop, degrees past the relaxed pose
  (the design's ``phalanx_range`` starts at -15; 0: a finger cannot open past relaxed, as
  one held open by its tension springs against a stop would be). Set on the compiled model's
  32 hinge ranges before the run ("The fingers' geometry and their opening stop").
  ``--stop-timeconst S``: the hinges' joint-limit time constant (the design's
  ``limit_timeconst``, 2 ms, makes a soft stop: with the phalanges' small inertia the
  limit's restoring torque is of the order of the hinge spring's, and a loaded finger runs
  4 to 6 degrees past it; 0.5 ms holds it within 1). MuJoCo keeps it at least 2 steps.

``--peak-factor 1.5`` runs the curve to 99 N, as the campaign's rows do, so a variant of bed
``--seed`` and footprint ``--offset-mm`` pairs with the campaign's row of the same bed and
footprint (run it under the campaign's build, ``benchmarks/campaign_tranches.sh``'s
``pinned``, to share its beds); the sinkage is then read at 66 N off the curve, as the
campaign's tables read it.

Nothing in the DEM code (and its code version) changes: the variants are applied from here.
"""
from __future__ import annotations

import argparse
import math
import time

from sinkenv.io import provenance, write_json_atomic

#: each factor's flag and allowed range
RANGES = {"--dashpot-divisor": (0.01, 100.0), "--hinge-factor": (0.05, 20.0),
          "--slider-factor": (0.05, 20.0)}
#: the phalanx hinges' opening stop, deg from relaxed (default None: the design's)
OPENING_LIMIT = (-45.0, 0.0)
#: the phalanx hinges' joint-limit time constant, s (default None: the design's)
STOP_TIMECONST = (1e-5, 0.05)
#: the grains' friction coefficients (default None: the model's)
FRICTIONS = {"--sliding-friction": (0.05, 2.0), "--rolling-friction": (0.0, 2.0)}
#: the gripper's friction against the grains (default None: the grains' own)
TOOL_FRICTIONS = {"--tool-friction": (0.0, 2.0), "--tool-rolling-friction": (0.0, 2.0)}


def divide_dashpots(divisor: float) -> None:
    """Every (cn, ct, cr) the engine and the grain-tool contacts compute from now on, / divisor."""
    import sinkenv.dem.contact as contact

    original = contact.dashpot_constants

    def divided(*args):
        return tuple(c / divisor for c in original(*args))

    contact.dashpot_constants = divided


def scale_fingers(bench, hinge_factor: float, slider_factor: float) -> None:
    """Multiply the phalanx hinges' and finger slides' spring stiffnesses of ``bench`` (a
    :class:`~sinkenv.bench.simulation.GripperBench`, before it runs) by the factors."""
    from sinkenv.model import GripperIndex

    ix = GripperIndex.of(bench.model)
    bench.model.jnt_stiffness[ix.hinge_joints] *= hinge_factor
    bench.model.jnt_stiffness[ix.slider_joints] *= slider_factor


def set_opening_limit(bench, limit_deg: float | None) -> None:
    """The phalanx hinges' opening stop of ``bench`` (before it runs) at ``limit_deg`` from the
    relaxed pose (negative opens; None keeps the design's); the closing stop is kept."""
    if limit_deg is None:
        return
    from sinkenv.model import GripperIndex

    ix = GripperIndex.of(bench.model)
    bench.model.jnt_range[ix.hinge_joints, 0] = math.radians(limit_deg)


def set_stop_timeconst(bench, timeconst: float | None) -> None:
    """The phalanx hinges' joint-limit time constant of ``bench`` (before it runs), s (None
    keeps the design's); the damping ratio is kept."""
    if timeconst is None:
        return
    from sinkenv.model import GripperIndex

    ix = GripperIndex.of(bench.model)
    bench.model.jnt_solref[ix.hinge_joints, 0] = timeconst


def with_friction(mat, sliding: float | None, rolling: float | None):
    """``mat`` with this sliding and rolling friction (None keeps its own)."""
    if sliding is not None:
        mat = mat.replace(friction=sliding)
    if rolling is not None:
        mat = mat.replace(rolling_friction=rolling)
    return mat


def grain_friction(sliding: float | None, rolling: float | None) -> None:
    """Every bed prepared from now on is made of grains with this sliding and rolling
    friction (None keeps the model's)."""
    import sinkenv.beds as beds

    original = beds.soil_material

    def changed(soil: str, radius: float, calibrated: bool = True):
        return with_friction(original(soil, radius, calibrated), sliding, rolling)

    beds.soil_material = changed


def tool_material(soil: str, radius: float, sliding: float | None, rolling: float | None):
    """The gripper's material against the grains: the grains' own with the given sliding and
    rolling friction (None: the default, the grains' material for the tool as well)."""
    if (sliding, rolling) == (None, None):
        return None
    from sinkenv.soils import soil_material

    return with_friction(soil_material(soil, radius), sliding, rolling)


def run(slope: float, entry: str, k: float, seed: int, offset_mm: float,
        dashpot_divisor: float = 1.0, hinge_factor: float = 1.0,
        slider_factor: float = 1.0, sliding_friction: float | None = None,
        rolling_friction: float | None = None, tool_friction: float | None = None,
        tool_rolling_friction: float | None = None, peak_factor: float = 1.0,
        opening_limit: float | None = None, stop_timeconst: float | None = None) -> dict:
    import numpy as np

    from sinkenv.bench import BenchCase, DEMSettings
    from sinkenv.bench.load_law import bench_peak_load
    from sinkenv.model import GripperIndex

    if dashpot_divisor != 1.0:
        divide_dashpots(dashpot_divisor)
    if (sliding_friction, rolling_friction) != (None, None):
        grain_friction(sliding_friction, rolling_friction)
    dem = DEMSettings(time_compression=k, seeds=(seed,), footprints=(1e-3 * offset_mm,))
    wall = time.perf_counter()
    bench_peak = bench_peak_load("earth")
    peak = None if peak_factor == 1.0 else peak_factor * bench_peak
    case = BenchCase(slope_deg=slope, entry=entry, backend="dem", dem=dem, peak_load=peak)
    tool = tool_material(case.soil, dem.radius, tool_friction, tool_rolling_friction)
    bench, protocol = case.prepare(False, 1e-3 * offset_mm, seed,
                                   **({} if tool is None else {"tool_material": tool}))
    scale_fingers(bench, hinge_factor, slider_factor)
    set_opening_limit(bench, opening_limit)
    set_stop_timeconst(bench, stop_timeconst)
    result = case.execute(bench, protocol)
    ix = GripperIndex.of(bench.model)
    q = lambda j: float(bench.data.qpos[bench.model.jnt_qposadr[j]])  # noqa: E731
    load, sink = result.curve.load_N, 1e3 * np.asarray(result.curve.sinkage_m)
    at_bench_peak = float(np.interp(bench_peak, load, sink))
    return {"slope_deg": slope, "entry": entry, "time_compression": k, "seed": seed,
            "offset_mm": offset_mm, "dashpot_divisor": dashpot_divisor,
            "hinge_factor": hinge_factor, "slider_factor": slider_factor,
            "sliding_friction": sliding_friction, "rolling_friction": rolling_friction,
            "tool_friction": tool_friction, "tool_rolling_friction": tool_rolling_friction,
            "opening_limit_deg": opening_limit, "stop_timeconst_s": stop_timeconst,
            "max_limit_violation_deg": math.degrees(result.max_limit_violation_rad),
            "packing_bulk": result.extras.get("packing_bulk"),
            "peak_load_N": float(case.peak_N), "sinkage_mm": at_bench_peak,
            "sinkage_at_peak_mm": 1e3 * result.sinkage_m, "wall_s": time.perf_counter() - wall,
            "slider_mm": [1e3 * q(j) for j in ix.slider_joints],
            "hinge_deg": [math.degrees(q(j)) for j in ix.hinge_joints],
            "curve": {"load_N": list(map(float, result.curve.load_N)),
                      "sinkage_mm": [1e3 * float(z) for z in result.curve.sinkage_m]},
            "provenance": provenance()}


def _or_model(value: float | None) -> str:
    return "model" if value is None else f"{value:g}"


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    for flag in RANGES:
        ap.add_argument(flag, type=float, default=1.0)
    for flag in (*FRICTIONS, *TOOL_FRICTIONS):
        ap.add_argument(flag, type=float, default=None)
    ap.add_argument("--opening-limit", type=float, default=None,
                    help="the phalanx hinges' opening stop, deg from relaxed (design: -15)")
    ap.add_argument("--stop-timeconst", type=float, default=None,
                    help="the phalanx hinges' joint-limit time constant, s (design: 0.002)")
    ap.add_argument("--peak-factor", type=float, default=1.0,
                    help="the curve's peak, x the bench's 66 N (1.5: the campaign's rows)")
    ap.add_argument("--time-compression", type=float, default=5.0)
    ap.add_argument("--slope", type=float, default=0.0)
    ap.add_argument("--entry", choices=("slow", "fast"), default="slow")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--offset-mm", type=float, default=0.0)
    ap.add_argument("--json", default=None)
    a = ap.parse_args(argv)
    for flag, (lo, hi) in {**RANGES, **FRICTIONS, **TOOL_FRICTIONS,
                           "--peak-factor": (1.0, 3.0), "--opening-limit": OPENING_LIMIT,
                           "--stop-timeconst": STOP_TIMECONST}.items():
        v = getattr(a, flag[2:].replace("-", "_"))  # a friction left out is None: the model's
        if v is not None and not lo <= v <= hi:
            ap.error(f"{flag} must be in [{lo:g}, {hi:g}], got {v:g}")
    r = run(a.slope, a.entry, a.time_compression, a.seed, a.offset_mm, a.dashpot_divisor,
            a.hinge_factor, a.slider_factor, a.sliding_friction, a.rolling_friction,
            a.tool_friction, a.tool_rolling_friction, a.peak_factor, a.opening_limit,
            a.stop_timeconst)
    print(f"{a.slope:g} deg, {a.entry}, x{a.time_compression:g}, bed {a.seed}, x "
          f"{a.offset_mm:+g} mm; dashpots / {a.dashpot_divisor:g}, hinges x{a.hinge_factor:g}, "
          f"slides x{a.slider_factor:g}, grain friction {_or_model(a.sliding_friction)} / "
          f"{_or_model(a.rolling_friction)}, gripper friction {_or_model(a.tool_friction)} / "
          f"{_or_model(a.tool_rolling_friction)}, opening stop {_or_model(a.opening_limit)} deg, stop time constant "
          f"{_or_model(a.stop_timeconst)} s: "
          f"{r['sinkage_mm']:.2f} mm at 66 N; proximal hinges "
          f"{', '.join(f'{d:.1f}' for d in r['hinge_deg'][::4])} deg; wall {r['wall_s']:.0f} s")
    if a.json:
        write_json_atomic(a.json, r)


if __name__ == "__main__":
    main()
