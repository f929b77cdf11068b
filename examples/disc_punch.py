"""A scene of one's own: fill a box with sand, strike it off, push a disc into it.

    python examples/disc_punch.py [--n 37000] [--box-mm 446,332] [--disc-mm 100]
        [--time 3.0] [--seed 0] [--plot punch.png]

Each step is one call of sinkenv's scene API (docs/dem.md, "A scene of one's own"):
random insertion in a region, a fall and a settle, a strike-off that keeps the engine and its
contact histories, then a rigid disc (an analytic MuJoCo cylinder) driven down at a prescribed
speed (:class:`~sinkenv.coupling.kinematic_tool.KinematicTool`), its force logged. The defaults are issue 23's scene,
the one `benchmarks/punch_vs_liggghts.py` runs in both codes (about 20 minutes on one core);
the test suite runs it at a few hundred grains (`tests/test_examples.py`).
"""
from __future__ import annotations

import argparse

import numpy as np

from sinkenv.coupling.geometry import CYLINDER
from sinkenv.coupling.kinematic_tool import KinematicTool
from sinkenv.dem import DEMEngine, Material, random_insertion

RADIUS = 0.004  # m


def fill_and_strike(n: int, box: tuple[float, float], fill_top: float, strike_z: float,
                    seed: int, settle_s: tuple[float, float] = (0.9, 0.45)) -> DEMEngine:
    """``n`` spheres placed at random (centres from 5 mm to ``fill_top``) and dropped at
    0.3 m/s, settled, struck off at ``strike_z`` (every centre above it deleted), settled
    again."""
    sand = Material(friction=0.65, rolling_friction=0.15, name="punch sand")
    pos, rad = random_insertion(((RADIUS, box[0] - RADIUS), (RADIUS, box[1] - RADIUS),
                                 (0.005, fill_top)), n=n, radius=RADIUS, seed=seed)
    # a tool presses single grains far harder than a resting bed's contacts: the blow-up
    # guard on grain overlaps is the one the DEM ground uses under the gripper (0.3 r)
    eng = DEMEngine(pos, rad, sand, box=box, dt=3e-5, max_overlap_ratio=0.3,
                    vel=np.tile([0.0, 0.0, -0.3], (len(rad), 1)))
    eng.step(int(settle_s[0] / eng.dt))
    eng.remove(lambda p, r: p[:, 2] > strike_z)
    eng.step(int(settle_s[1] / eng.dt))
    return eng


def punch(eng: DEMEngine, diameter: float, thickness: float, start_z: float, speed: float,
          duration: float, record_dt: float = 1e-3) -> tuple[np.ndarray, np.ndarray]:
    """Drive a disc (face at ``start_z``, over the box's centre) down at ``speed`` for
    ``duration``; returns the face height and the grains' vertical force on it, every
    ``record_dt``."""
    lx, ly = eng.box
    disc = KinematicTool(eng, [CYLINDER], [[0.5 * diameter, 0.5 * thickness, 0.0]],
                         start=[0.5 * lx, 0.5 * ly, start_z + 0.5 * thickness],
                         velocity=[0.0, 0.0, -speed])
    _, origin, wrench = disc.run(duration, record_dt)
    return origin[:, 2] - 0.5 * thickness, wrench[:, 2]


def main(argv=None) -> dict:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--n", type=int, default=37_000, help="spheres filled in (radius 4 mm)")
    p.add_argument("--box-mm", default="446,332", help="the box's floor, mm")
    p.add_argument("--fill-top-mm", type=float, default=295.0, help="top of the fill region, mm")
    p.add_argument("--strike-mm", type=float, default=100.0, help="strike-off height, mm")
    p.add_argument("--disc-mm", type=float, default=100.0, help="disc diameter, mm")
    p.add_argument("--speed-mm-s", type=float, default=10.0)
    p.add_argument("--time", type=float, default=3.0, help="punch duration, s")
    p.add_argument("--settle", default="0.9,0.45", help="settling before / after the strike, s")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--plot", default=None)
    a = p.parse_args(argv)
    box = tuple(1e-3 * float(v) for v in a.box_mm.split(","))
    strike = 1e-3 * a.strike_mm
    eng = fill_and_strike(a.n, box, 1e-3 * a.fill_top_mm, strike, a.seed,
                          tuple(float(v) for v in a.settle.split(",")))
    print(f"bed: {eng.n} grains after the strike-off at {a.strike_mm:g} mm")
    face, force = punch(eng, 1e-3 * a.disc_mm, 0.020, strike + RADIUS + 0.5e-3,
                        1e-3 * a.speed_mm_s, a.time)
    print(f"disc: {1e3 * (face[0] - face[-1]):.1f} mm of travel, peak force {force.max():.1f} N")
    if a.plot:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, ax = plt.subplots(figsize=(6, 4))
        ax.plot(1e3 * (face[0] - face), force)
        ax.set_xlabel("disc travel, mm")
        ax.set_ylabel("force on the disc, N")
        fig.tight_layout()
        fig.savefig(a.plot, dpi=120)
        print(f"wrote {a.plot}")
    return {"n": eng.n, "face_z_m": face, "force_N": force}


if __name__ == "__main__":
    main()
