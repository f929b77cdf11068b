"""How much of the sinkage is the fingers' own give? One footprint with the finger springs scaled.

    python benchmarks/finger_stiffness.py --slope 25 --hinge-factor 3 --json PATH
        [--slider-factor 1] [--time-compression 10] [--entry slow] [--seed 0] [--offset-mm 0]

The gripper's springs are not published (mjcf/README.md: the 32 phalanx hinges' 15 N m/rad and
the 8 finger slides' 2000 N/m are chosen). The palm's sinkage is the sand's give plus the
fingers' bending, so a slope's sinkage, and its ratio to the flat one, may depend on that
choice. This runs the DEM bench case on one footprint with every phalanx hinge's stiffness
times ``--hinge-factor`` and every slide's times ``--slider-factor`` (the model built as
always, then the factors applied before the run), and records the joints' final deflections.
"""
from __future__ import annotations

import argparse
import math
import time

from sinkenv.io import provenance, write_json_atomic


def scaled_fingers(hinge_factor: float, slider_factor: float):
    """A :class:`~sinkenv.bench.simulation.GripperBench` whose phalanx hinges' and finger
    slides' spring stiffnesses are the model's times the factors."""
    from sinkenv.bench.simulation import GripperBench
    from sinkenv.model import GripperIndex

    class ScaledFingers(GripperBench):
        def __init__(self, *args, **kw):
            super().__init__(*args, **kw)
            ix = GripperIndex.of(self.model)
            self.model.jnt_stiffness[ix.hinge_joints] *= hinge_factor
            self.model.jnt_stiffness[ix.slider_joints] *= slider_factor

    return ScaledFingers


def run(slope: float, hinge_factor: float, slider_factor: float, k: float, entry: str,
        seed: int, offset_mm: float) -> dict:
    import sinkenv.bench.cases as cases
    from sinkenv.bench import BenchCase, DEMSettings
    from sinkenv.model import GripperIndex

    # BenchCase.simulate builds its bench through this name
    cases.GripperBench = scaled_fingers(hinge_factor, slider_factor)
    dem = DEMSettings(time_compression=k, seeds=(seed,), footprints=(1e-3 * offset_mm,))
    wall = time.perf_counter()
    bench, result = BenchCase(slope_deg=slope, entry=entry, backend="dem",
                              dem=dem).simulate(False, 1e-3 * offset_mm, seed)
    ix = GripperIndex.of(bench.model)
    q = lambda j: float(bench.data.qpos[bench.model.jnt_qposadr[j]])  # noqa: E731
    return {"slope_deg": slope, "hinge_factor": hinge_factor, "slider_factor": slider_factor,
            "time_compression": k, "entry": entry, "seed": seed, "offset_mm": offset_mm,
            "sinkage_mm": 1e3 * result.sinkage_m, "wall_s": time.perf_counter() - wall,
            "slider_mm": [1e3 * q(j) for j in ix.slider_joints],
            "hinge_deg": [math.degrees(q(j)) for j in ix.hinge_joints],
            "curve": {"load_N": list(map(float, result.curve.load_N)),
                      "sinkage_mm": [1e3 * float(z) for z in result.curve.sinkage_m]},
            "provenance": provenance()}


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--slope", type=float, default=0.0)
    ap.add_argument("--hinge-factor", type=float, default=1.0)
    ap.add_argument("--slider-factor", type=float, default=1.0)
    ap.add_argument("--time-compression", type=float, default=10.0)
    ap.add_argument("--entry", choices=("slow", "fast"), default="slow")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--offset-mm", type=float, default=0.0)
    ap.add_argument("--json", default=None)
    a = ap.parse_args(argv)
    for name, v in (("--hinge-factor", a.hinge_factor), ("--slider-factor", a.slider_factor)):
        if not 0.05 <= v <= 20.0:
            ap.error(f"{name} must be in [0.05, 20], got {v}")
    r = run(a.slope, a.hinge_factor, a.slider_factor, a.time_compression, a.entry, a.seed,
            a.offset_mm)
    print(f"{a.slope:g} deg, hinges x{a.hinge_factor:g}, slides x{a.slider_factor:g}, "
          f"x{a.time_compression:g} {a.entry}: {r['sinkage_mm']:.2f} mm; proximal hinges "
          f"{', '.join(f'{d:.1f}' for d in r['hinge_deg'][::4])} deg; wall {r['wall_s']:.0f} s")
    if a.json:
        write_json_atomic(a.json, r)


if __name__ == "__main__":
    main()
