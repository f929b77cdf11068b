"""Where a DEM footstep's time goes: timers on its stages, and the fused steps split.

Used by ``footstep_vs_previous.py --profile`` in a worker process. The timers wrap methods
of this tree's classes (nested stages are subtracted when the report is made):

- ``lists``: :meth:`DEMEngine.rebuild` (cell sort, Verlet list, history carried over);
- ``checks``: :meth:`DEMEngine.check` (the blow-up checks every ``check_every`` steps);
- ``dem_step``: :meth:`DEMEngine._step`, which holds both of the above and the fused
  ``run_steps`` kernel (pair kernel + particle pass, walls included);
- ``geom``: :meth:`GeomContacts.compute` (the gripper's 41 bodies against the grains);
- ``coupling``: :meth:`DEMGround.before_step`, which holds ``geom`` and ``dem_step``.
Everything else in the footstep is MuJoCo's step and the bench's Python around it.
"""
from __future__ import annotations

import time

import numpy as np


def _wrap(cls, name: str, key: str, timers: dict) -> None:
    orig = getattr(cls, name)

    def timed(*args, **kw):
        t0 = time.perf_counter()
        try:
            return orig(*args, **kw)
        finally:
            timers[key] = timers.get(key, 0.0) + time.perf_counter() - t0

    setattr(cls, name, timed)


def install(timers: dict) -> None:
    """Put the stage timers on (they add up into ``timers``, s)."""
    from sinkenv.coupling.dem_ground import DEMGround
    from sinkenv.coupling.geom_contacts import GeomContacts
    from sinkenv.dem.engine import DEMEngine

    _wrap(DEMEngine, "rebuild", "lists", timers)
    _wrap(DEMEngine, "check", "checks", timers)
    _wrap(DEMEngine, "_step", "dem_step", timers)
    _wrap(GeomContacts, "compute", "geom", timers)
    _wrap(DEMGround, "before_step", "coupling", timers)


def split_fused(eng, n: int = 200) -> dict:
    """Time ``n`` calls of the pair kernel, ``n`` of the pair kernel followed by the particle
    pass (a step without the checks; the particle pass is the difference), and ``n`` fused
    steps, on ``eng``'s state at the end of the footstep (s per step each): the two parts'
    shares of a fused step."""
    import copy

    from sinkenv.dem.forces import pair_pass, particle_update

    eng.step(1)  # a valid list, no external load
    fused = copy.deepcopy(eng)  # the pair kernel alone, repeated, winds the springs up: on a copy
    blocked = eng.pair_kernel == "blocked"

    def pairs():
        pair_pass(blocked, eng.pos, eng.vel, eng.omega, eng.radius, eng._pair_i, eng._row_ptr,
                  eng._pair_j, eng._pconst, eng._flag, eng._ht, eng._hr, eng._jout, eng.force,
                  eng.torque, eng._params, eng._rlo, eng._rhi, eng._pair_ov)

    def particles():
        particle_update(eng.pos, eng.vel, eng.omega, eng.radius, eng.mass, eng.inertia,
                        eng.force, eng.torque, eng._col_ptr, eng._col_pairs, eng._jout,
                        eng._wflag, eng._wht, eng._whr, eng._fext, eng._text, False,
                        eng._params, True, eng._pos_build, eng._klo, eng._khi, eng._disp,
                        eng._wall_ov, eng._speed2)

    def step():  # what a fused step does, less the list and blow-up checks
        pairs()
        particles()

    out = {}
    for name, f in (("pair_and_particle_pass", step), ("pair_kernel", pairs)):
        f()
        t0 = time.perf_counter()
        for _ in range(n):
            f()
        out[f"{name}_s_per_step"] = (time.perf_counter() - t0) / n
    out["particle_pass_s_per_step"] = (out["pair_and_particle_pass_s_per_step"]
                                       - out["pair_kernel_s_per_step"])
    t0 = time.perf_counter()
    fused.step(n)
    out["fused_s_per_step"] = (time.perf_counter() - t0) / n
    out["n_pairs"] = int(eng.n_pairs)
    out["n_contacts"] = int(np.count_nonzero(eng._flag))
    return out
