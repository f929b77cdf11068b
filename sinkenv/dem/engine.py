"""DEM engine for a sand bed: spheres in an open-top rectangular box, numba kernels.

Frame convention (the *bed frame*): z is normal to the bed floor (floor at z = 0, walls
at x = 0, x = Lx, y = 0, y = Ly, open top). A slope of theta degrees is represented by
tilting gravity in the bed frame, ``g_bed = g (-sin theta, 0, -cos theta)`` (downhill is
-x); see :func:`slope_gravity`.

Integration: symplectic (semi-implicit) Euler, v += dt F/m, w += dt T/I, x += dt v
(spheres, I = 2/5 m r^2), which is the leapfrog form of the velocity-Verlet scheme of
LIGGGHTS. External per-particle forces/torques (e.g. from MuJoCo geoms) are added to
the contact forces and gravity at every step of a :meth:`DEMEngine.step` call.
"""
from __future__ import annotations

import contextlib
import math

import numba
import numpy as np

from .contact import contact_constants
from .errors import DEMBlowUpError
from .forces import (all_finite, fastest, kinetic_energy_sum, pair_constants, pair_pass,
                     particle_update, run_steps, within_skin)
from .params import (CONTACT_BLOCK, FRICTION_CAPS, N_PARAMS, N_WALLS, P_BETA, P_CAPTOTAL, P_DT,
                     P_ETAR, P_GX, P_GZ, P_LX, P_LY, P_WALLS, WALL_BLOCK, WALL_NAMES,
                     set_contact_block)
from .materials import Material, load_material
from .neighbors import (N_CHUNKS, build_pairs, carry_history, cell_keys, chunk_bounds,
                        grid_for, transpose_pairs)
from .timestep import DT_SAFETY, check_dt, rayleigh_time

#: Default Type C rolling viscous damping ratio eta_r (Ai et al. 2011). Chosen here, not
#: taken from a source: with eta_r = 0 (undamped EPSD spring) the rocking of resting
#: particles on their rolling springs is undamped (pure rolling has no slip, so the
#: tangential dashpot cannot act) and a 3000-particle bed still had 5-9 mm/s speeds
#: after 2.5 s; with 0.3 it was below 0.5 mm/s after 0.6 s.
ROLLING_DAMPING = 0.3

#: Below this many particles the kernels run on one numba thread (parallel-region launch
#: and barrier latency exceed the work; results are identical for any thread count).
SERIAL_BELOW = 2000

#: allowed values of ``pair_kernel``
PAIR_KERNELS = ("scalar", "blocked")



def _check_walls(walls, box) -> tuple[str, ...]:
    """The walls present, in kernel order; none without a box."""
    if box is None:
        if walls not in (None, (), []):
            raise ValueError(f"walls={walls!r} needs a box: give box=(Lx, Ly) or walls=None")
        return ()
    chosen = WALL_NAMES if walls is None else tuple(walls)
    unknown = [w for w in chosen if w not in WALL_NAMES]
    if unknown:
        raise ValueError(f"walls: unknown wall(s) {unknown}; allowed values: {WALL_NAMES}")
    return tuple(w for w in WALL_NAMES if w in chosen)


def row_chunk_bounds(row_ptr, n_chunks: int = N_CHUNKS, per_particle: float = 0.25):
    """[lo, hi) particle bounds of ``n_chunks`` contiguous chunks with about equal
    pair-kernel work (row length + ``per_particle``), so that the statically scheduled
    chunks of :func:`~sinkenv.dem.forces.pair_forces` are balanced between threads."""
    n = row_ptr.size - 1
    cost = row_ptr[1:] + per_particle * np.arange(1, n + 1)
    edges = np.searchsorted(cost, np.linspace(0.0, cost[-1] if n else 0.0, n_chunks + 1),
                            side="left")
    edges[0], edges[-1] = 0, n
    edges = np.maximum.accumulate(edges).astype(np.int64)
    return edges[:-1].copy(), edges[1:].copy()


def slope_gravity(theta_deg: float, g: float = 9.81) -> np.ndarray:
    """Gravity in the bed frame for a bed inclined by ``theta_deg`` (downhill = -x):
    g (-sin theta, 0, -cos theta)."""
    t = math.radians(theta_deg)
    return np.array([-g * math.sin(t), 0.0, -g * math.cos(t)])


@contextlib.contextmanager
def _one_thread():
    old = numba.get_num_threads()
    numba.set_num_threads(1)
    try:
        yield
    finally:
        numba.set_num_threads(old)


class DEMEngine:
    """Spheres with Hertz-Mindlin + EPSD (Type C) rolling contacts in an open-top box.

    State (plain C-contiguous float64 numpy arrays, modify them *in place*): ``pos``,
    ``vel``, ``omega`` (N, 3); ``radius``, ``mass``, ``inertia`` (N,); after a step
    ``force``, ``torque`` (N, 3) hold the total load of the last step. Particles are
    periodically re-sorted in memory by cell for cache locality: ``ids[k]`` is the
    original index (id) of the particle now stored in slot k (histories follow).

    Parameters: ``box`` = (Lx, Ly) of the sandbox or None for no walls/floor; ``walls``
    the walls present, a subset of ``("floor", "x0", "x1", "y0", "y1")`` (default all five:
    an open-top box; ``("floor",)`` is a floor open on every side); ``wall_material`` the
    walls' material (default the particles'), whose E and nu combine with the grains' and
    whose e, mu and mu_r are those of the grain-wall contact
    (:func:`~sinkenv.dem.contact.contact_constants`);
    ``gravity`` bed-frame 3-vector (m/s^2); ``dt`` (default ``dt_safety`` x Rayleigh
    time; above 0.5 T_R raises ValueError); ``skin`` of the Verlet list (default
    0.2 r_max); ``restitution_model``: "calibrated" (beta solved so that the
    no-attraction Hertz dashpot returns exactly the material's e) or "edem" (beta from
    ln e, literally as EDEM/LIGGGHTS; gives e_eff ~0.397 for e = 0.3 because of the
    Fn >= 0 clip); ``rolling_damping``: Type C rolling damping ratio eta_r (default
    :data:`ROLLING_DAMPING` = 0.3, as LIGGGHTS ``rolling_friction epsd`` with
    ``coefficientRollingViscousDamping`` = eta_r; 0 = undamped rolling spring);
    blow-up limits ``max_overlap_ratio`` (delta/r_min), ``max_speed`` (default
    0.05 r_min/dt: faster particles cross 5 % of a radius per step), ``ke_factor``;
    checks every ``check_every`` steps; re-sort every ``resort_every`` list rebuilds
    (0 = never); ``pair_kernel``: "blocked" (the default,
    :func:`~sinkenv.dem.pair_blocks.pair_forces_blocked`: the laws in vector lanes, 1.2 x
    faster) or "scalar" (:func:`~sinkenv.dem.forces.pair_forces`, one pair at a time, the
    reference it is tested against); the two agree to rounding (1e-16 relative), not to
    the bit, so a run's history differs between them as between two CPUs;
    ``friction_caps``: "total" (the sticking tangential force and the rolling torque,
    spring and dashpot together, never exceed mu Fn and mu_r R* Fn) or "spring" (only the
    springs are capped and the dashpots add on top while sticking, as LIGGGHTS does).

    Restarts: an engine pickles (``pickle``, ``copy.deepcopy``) with its whole state, the
    contact histories and the neighbour list included, so a run saved mid-way and loaded
    again continues with the same bits as one never stopped (same thread count).
    """

    def __init__(self, pos, radius, material: Material | str = "toyoura", *,
                 box: tuple[float, float] | None = (0.446, 0.332),
                 gravity=(0.0, 0.0, -9.81), dt: float | None = None,
                 dt_safety: float = DT_SAFETY, vel=None, omega=None,
                 skin: float | None = None, restitution_model: str = "calibrated",
                 rolling_damping: float = ROLLING_DAMPING, check_every: int = 100,
                 resort_every: int = 4, max_overlap_ratio: float = 0.1,
                 max_speed: float | None = None, ke_factor: float = 100.0,
                 walls=None, wall_material: Material | None = None,
                 pair_kernel: str = "blocked", friction_caps: str = "total"):
        if isinstance(material, str):
            material = load_material(material)
        self.material = material
        pos = np.ascontiguousarray(pos, dtype=np.float64)
        if pos.ndim != 2 or pos.shape[1] != 3 or pos.shape[0] < 1:
            raise ValueError(f"pos must have shape (N, 3), got {pos.shape}")
        n = pos.shape[0]
        radius = np.ascontiguousarray(np.broadcast_to(np.asarray(radius, np.float64), (n,)))
        if not np.all(radius > 0):
            raise ValueError("radius must be > 0 for every particle")
        self.n = n
        self.pos = pos.copy()
        self.radius = radius.copy()
        self.mass = material.density * 4.0 / 3.0 * np.pi * self.radius**3
        self.inertia = 0.4 * self.mass * self.radius**2
        self.vel = self._vec3(vel, "vel")
        self.omega = self._vec3(omega, "omega")
        self.force = np.zeros((n, 3))
        self.torque = np.zeros((n, 3))
        self.ids = np.arange(n, dtype=np.int64)
        self.r_min = float(self.radius.min())
        self.r_max = float(self.radius.max())
        self.rayleigh_time = rayleigh_time(material, self.r_min)
        self.dt = check_dt(dt if dt is not None else dt_safety * self.rayleigh_time,
                           material, self.r_min)
        self.skin = float(skin) if skin is not None else 0.2 * self.r_max
        if not self.skin > 0:
            raise ValueError(f"skin must be > 0, got {skin!r}")
        self.box = None if box is None else (float(box[0]), float(box[1]))
        self.restitution_model = restitution_model
        self.rolling_damping = float(rolling_damping)
        if pair_kernel not in PAIR_KERNELS:
            raise ValueError(f"pair_kernel={pair_kernel!r}; allowed values: {PAIR_KERNELS}")
        self.pair_kernel = pair_kernel
        if friction_caps not in FRICTION_CAPS:
            raise ValueError(f"friction_caps={friction_caps!r}; allowed values: {FRICTION_CAPS}")
        self.friction_caps = friction_caps
        p = np.zeros(N_PARAMS)
        p[P_ETAR] = float(rolling_damping)
        p[P_DT] = self.dt
        p[P_CAPTOTAL] = 1.0 if friction_caps == "total" else 0.0
        self.walls = _check_walls(walls, self.box)
        self.wall_material = wall_material
        if self.walls:
            p[P_LX], p[P_LY] = self.box
            p[P_WALLS] = float(sum(1 << WALL_NAMES.index(w) for w in self.walls))
        self._params = p
        self._set_contact_constants(material)
        self.gravity = gravity
        self.check_every = int(check_every)
        self.resort_every = int(resort_every)
        self.max_overlap_ratio = float(max_overlap_ratio)
        self.max_speed = float(max_speed) if max_speed is not None else 0.05 * self.r_min / self.dt
        self.ke_factor = float(ke_factor)
        self.step_count = 0
        self.time = 0.0
        self.n_builds = 0
        # per-particle wall contacts (floor, x0, x1, y0, y1) and external loads
        self._wflag = np.zeros((n, N_WALLS), dtype=np.uint8)
        self._wht = np.zeros((n, N_WALLS, 3))
        self._whr = np.zeros((n, N_WALLS, 3))
        self._fext = np.zeros((n, 3))
        self._text = np.zeros((n, 3))
        self._klo, self._khi = chunk_bounds(n)
        self._disp = np.zeros(N_CHUNKS)
        self._wall_ov = np.zeros(N_CHUNKS)
        self._pair_ov = np.zeros(N_CHUNKS)
        self._speed2 = np.zeros(N_CHUNKS)
        self._worst_overlap = 0.0
        self._ke_prev = None
        self._since_check = 0
        # empty pair list, then the first build
        self._pair_i = np.zeros(0, np.int32)
        self._pair_j = np.zeros(0, np.int32)
        self._flag = np.zeros(0, np.uint8)
        self._ht = np.zeros((0, 3))
        self._hr = np.zeros((0, 3))
        self.rebuild()

    # ------------------------------------------------------------------ helpers
    def _vec3(self, a, name: str) -> np.ndarray:
        if a is None:
            return np.zeros((self.n, 3))
        a = np.array(a, dtype=np.float64, order="C")
        if a.shape != (self.n, 3):
            raise ValueError(f"{name} must have shape ({self.n}, 3), got {a.shape}")
        return a

    @property
    def gravity(self) -> np.ndarray:
        """Gravity in the bed frame (m/s^2), see :func:`slope_gravity`."""
        return self._params[P_GX:P_GZ + 1].copy()

    @gravity.setter
    def gravity(self, g) -> None:
        g = np.asarray(g, dtype=np.float64).reshape(3)
        if not np.all(np.isfinite(g)):
            raise ValueError(f"gravity must be finite, got {g}")
        self._params[P_GX:P_GZ + 1] = g

    @property
    def n_pairs(self) -> int:
        """Number of pairs in the Verlet list."""
        return int(self._pair_i.size)

    @property
    def n_contacts(self) -> int:
        """Particle-particle pairs in contact at the last force evaluation."""
        return int(np.count_nonzero(self._flag))

    def slots_of(self, ids) -> np.ndarray:
        """Current storage slots of the particles with the given ids."""
        inv = np.empty(self.n, dtype=np.int64)
        inv[self.ids] = np.arange(self.n)
        return inv[np.asarray(ids, dtype=np.int64)]

    def kinetic_energy(self) -> float:
        """Translational + rotational kinetic energy (J)."""
        return float(kinetic_energy_sum(self.mass, self.inertia, self.vel, self.omega))

    def state_nbytes(self) -> int:
        """Bytes held in the engine's arrays (particle state, pair list, histories)."""
        return sum(v.nbytes for v in vars(self).values() if isinstance(v, np.ndarray))

    # ------------------------------------------------------------------ editing the bed
    def set_material(self, material: Material | str) -> None:
        """Give the grains another material from now on, keeping the engine, its time step and
        every contact history: a fill friction lowered to the soil's after a strike-off, say.
        The density and the elastic constants must stay those of the current material (the
        masses and the time step depend on them: build a new engine instead); the friction,
        rolling friction and restitution may change. The walls follow the grains unless they
        have a ``wall_material`` of their own. A spring that the new caps cannot hold slips at
        the next step, as under any cap."""
        if isinstance(material, str):
            material = load_material(material)
        for name in ("density", "young", "poisson"):
            old, new = getattr(self.material, name), getattr(material, name)
            if new != old:
                raise ValueError(f"material.{name} must stay {old!r} (the masses and the time "
                                 f"step depend on it), got {new!r}: build a new engine instead")
        self.material = material
        self._set_contact_constants(material)

    def _set_contact_constants(self, material: Material) -> None:
        """Write the grain-grain and grain-wall contact constants of ``material`` (the walls'
        own ``wall_material`` if set) into the kernels' parameters."""
        grains = contact_constants(material, restitution_model=self.restitution_model,
                                   rolling_damping=self.rolling_damping)
        self.beta = grains.beta
        self._params[P_BETA] = grains.beta
        set_contact_block(self._params, CONTACT_BLOCK, grains)
        set_contact_block(self._params, WALL_BLOCK, grains if self.wall_material is None else
                          contact_constants(material, self.wall_material,
                                            restitution_model=self.restitution_model,
                                            rolling_damping=self.rolling_damping))

    def remove(self, doomed) -> int:
        """Delete particles and keep everything else: the engine, its time and step count,
        and the contact histories (tangential and rolling springs, wall contacts) of every
        contact between two survivors. ``doomed`` is a boolean mask over the current slots,
        or a predicate ``doomed(pos, radius) -> mask`` (e.g. a strike-off:
        ``lambda p, r: p[:, 2] + r > 0.1``). The survivors keep their order and are given
        the ids ``0 .. n-1`` in the order of their old ids. Returns how many were removed.
        (A new engine built from the survivors' state would start every contact afresh:
        the tangential springs lose their history and the packing readjusts.)"""
        mask = doomed(self.pos, self.radius) if callable(doomed) else doomed
        mask = np.asarray(mask, dtype=bool)
        if mask.shape != (self.n,):
            raise ValueError(f"doomed must be a mask of shape ({self.n},), got {mask.shape}")
        removed = int(mask.sum())
        if removed == 0:
            return 0
        if removed == self.n:
            raise ValueError("doomed selects every particle: an engine needs at least one")
        keep = ~mask
        old_to_new = np.full(self.n, -1, dtype=np.int64)
        old_to_new[keep] = np.arange(self.n - removed)
        both = keep[self._pair_i] & keep[self._pair_j]
        self._pair_i = old_to_new[self._pair_i[both]].astype(np.int32)
        self._pair_j = old_to_new[self._pair_j[both]].astype(np.int32)
        self._flag, self._ht, self._hr = self._flag[both], self._ht[both], self._hr[both]
        for name in ("pos", "vel", "omega", "radius", "mass", "inertia", "force", "torque",
                     "_wflag", "_wht", "_whr", "_fext", "_text"):
            setattr(self, name, np.ascontiguousarray(getattr(self, name)[keep]))
        rank = np.argsort(np.argsort(self.ids[keep], kind="stable"), kind="stable")
        self.ids = rank.astype(np.int64)
        self.n -= removed
        self.r_min, self.r_max = float(self.radius.min()), float(self.radius.max())
        self._klo, self._khi = chunk_bounds(self.n)
        self._ke_prev = None
        self.rebuild()  # carries the survivors' contacts over by particle pair
        return removed

    # ------------------------------------------------------------------ neighbour list
    def rebuild(self) -> None:
        """Rebuild the Verlet list now (optionally re-sorting particles by cell),
        carrying the contact histories over by particle pair."""
        self._check_finite()
        n = self.n
        cell_min = 2.0 * self.r_max + self.skin
        old_i, old_j, old_flag = self._pair_i, self._pair_j, self._flag
        old_ht, old_hr = self._ht, self._hr
        old_to_new = np.arange(n, dtype=np.int64)
        if self.resort_every > 0 and self.n_builds % self.resort_every == 0:
            origin, inv, dims = grid_for(self.pos, cell_min)
            perm = np.argsort(cell_keys(self.pos, origin, inv, dims), kind="stable")
            if np.any(perm != old_to_new):
                for a in (self.pos, self.vel, self.omega, self.radius, self.mass, self.inertia,
                          self.force, self.torque, self.ids, self._wflag, self._wht, self._whr,
                          self._fext, self._text):
                    a[:] = a[perm]
                old_to_new[perm] = np.arange(n, dtype=np.int64)
        max_pairs = 64 * n + 1000
        pair_i, pair_j, row_ptr = build_pairs(self.pos, self.radius, self.skin, cell_min,
                                              max_pairs, self._klo, self._khi)
        if row_ptr[-1] < 0:
            self._blow_up(f"neighbour list exceeds {max_pairs} pairs (particles piled up)")
        col_ptr, col_pairs = transpose_pairs(n, pair_j)
        npairs = pair_i.size
        flag = np.zeros(npairs, np.uint8)
        ht = np.zeros((npairs, 3))
        hr = np.zeros((npairs, 3))
        if old_i.size:
            olo, ohi = chunk_bounds(old_i.size)
            carry_history(old_i, old_j, old_flag, old_ht, old_hr, old_to_new, row_ptr, pair_j,
                          flag, ht, hr, olo, ohi)
        self._pair_i, self._pair_j, self._row_ptr = pair_i, pair_j, row_ptr
        self._col_ptr, self._col_pairs = col_ptr, col_pairs
        self._flag, self._ht, self._hr = flag, ht, hr
        self._jout = np.zeros((npairs, 6))
        self._plo, self._phi = chunk_bounds(npairs)
        self._rlo, self._rhi = row_chunk_bounds(row_ptr)
        self._pconst = pair_constants(self.radius, self.mass, self.inertia, pair_i, pair_j,
                                      self._plo, self._phi)
        self._pos_build = self.pos.copy()
        self.n_builds += 1

    def _list_valid(self) -> bool:
        """False if a particle moved more than skin/2 since the build (also after
        in-place edits of ``pos``); O(N) numba loop, cheap enough for every step(1)."""
        return within_skin(self.pos, self._pos_build, (0.5 * self.skin) ** 2)

    # ------------------------------------------------------------------ stepping
    def _set_external(self, external_force, external_torque) -> bool:
        if external_force is None and external_torque is None:
            return False
        for buf, a, name in ((self._fext, external_force, "external_force"),
                             (self._text, external_torque, "external_torque")):
            if a is None:
                buf[:] = 0.0
            else:
                a = np.asarray(a, dtype=np.float64)
                if a.shape != (self.n, 3):
                    raise ValueError(f"{name} must have shape ({self.n}, 3), got {a.shape}")
                buf[:] = a
        return True

    def _threads(self):
        """Context: one numba thread for small systems (see :data:`SERIAL_BELOW`)."""
        if self.n >= SERIAL_BELOW or numba.get_num_threads() == 1:
            return contextlib.nullcontext()
        return _one_thread()

    def step(self, n: int = 1, external_force=None, external_torque=None) -> None:
        """Advance ``n`` steps of ``dt``.

        ``external_force`` / ``external_torque`` (N, 3), in N and N m, indexed like
        ``pos`` at the time of the call (they follow the particles if a re-sort happens
        during the call), are added at every one of the ``n`` steps. Raises
        :class:`DEMBlowUpError` (state left as is) instead of ever returning NaN."""
        n = int(n)
        if n < 0:
            raise ValueError(f"n must be >= 0, got {n}")
        with self._threads():
            self._step(n, self._set_external(external_force, external_torque))

    def _step(self, n: int, has_ext: bool) -> None:
        if not self._list_valid():
            self.rebuild()
        remaining = n
        while remaining > 0:
            chunk = min(remaining, self.check_every - self._since_check)
            done, worst, need_rebuild, vmax2 = run_steps(
                chunk, self.pos, self.vel, self.omega, self.radius, self.mass, self.inertia,
                self.force, self.torque, self._pair_j, self._pconst, self._row_ptr,
                self._col_ptr, self._col_pairs, self._flag, self._ht, self._hr, self._jout,
                self._wflag, self._wht, self._whr, self._fext, self._text, has_ext,
                self._params, self._pos_build, (0.5 * self.skin) ** 2, self._rlo, self._rhi,
                self._klo, self._khi, self._pair_ov, self._wall_ov, self._disp, self._speed2,
                self._pair_i, self.pair_kernel == "blocked")
            self.step_count += done
            self.time += done * self.dt
            remaining -= done
            self._since_check += done
            self._worst_overlap = max(self._worst_overlap, worst / self.r_min)
            if self._since_check >= self.check_every or need_rebuild:
                self.check()
            elif remaining == 0 and not (vmax2 <= self.max_speed**2
                                         and self._worst_overlap <= self.max_overlap_ratio):
                # end of the call: the kernels' max speed (inf if anything is non-finite)
                # and the overlap are checked on every call; the full check (with the
                # kinetic-energy growth test) runs every check_every steps
                self.check()
            if need_rebuild:
                self.rebuild()

    def compute_forces(self, external_force=None, external_torque=None):
        """Evaluate force/torque at the current state without integrating.

        Note: like a step, this advances the contact histories by one ``dt`` of
        relative motion (positions stay fixed). Returns (force, torque) views."""
        has_ext = self._set_external(external_force, external_torque)
        with self._threads():
            return self._compute_forces(has_ext)

    def _compute_forces(self, has_ext: bool):
        if not self._list_valid():
            self.rebuild()
        pair_pass(self.pair_kernel == "blocked", self.pos, self.vel, self.omega, self.radius,
                  self._pair_i, self._row_ptr, self._pair_j, self._pconst, self._flag, self._ht,
                  self._hr, self._jout, self.force, self.torque, self._params, self._rlo,
                  self._rhi, self._pair_ov)
        particle_update(self.pos, self.vel, self.omega, self.radius, self.mass, self.inertia,
                        self.force, self.torque, self._col_ptr, self._col_pairs, self._jout,
                        self._wflag, self._wht, self._whr, self._fext, self._text, has_ext,
                        self._params, False, self._pos_build, self._klo, self._khi,
                        self._disp, self._wall_ov, self._speed2)
        self._worst_overlap = max(self._worst_overlap,
                                  max(self._pair_ov.max(), self._wall_ov.max()) / self.r_min)
        self.check()
        return self.force, self.torque

    # ------------------------------------------------------------------ blow-up checks
    def _speeds2(self) -> np.ndarray:
        return np.einsum("ij,ij->i", self.vel, self.vel)

    def _worst_particle_overlap(self) -> tuple[int, float]:
        """(slot, delta/r) of the particle in the largest contact overlap now."""
        best, ratio = -1, 0.0
        if self._pair_i.size:
            i, j = self._pair_i.astype(np.int64), self._pair_j.astype(np.int64)
            dist = np.linalg.norm(self.pos[j] - self.pos[i], axis=1)
            ov = (self.radius[i] + self.radius[j] - dist) / np.minimum(self.radius[i],
                                                                       self.radius[j])
            if ov.size and np.nanmax(ov) > 0:
                p = int(np.nanargmax(ov))
                best, ratio = int(i[p]), float(ov[p])
        if self.walls:
            x, y, z = self.pos.T
            gaps = np.stack([z, x, self.box[0] - x, y, self.box[1] - y], axis=1)
            gaps = gaps[:, [WALL_NAMES.index(w) for w in self.walls]]
            ov = (self.radius[:, None] - gaps) / self.radius[:, None]
            k = int(np.nanargmax(ov.max(axis=1)))
            if ov[k].max() > ratio:
                best, ratio = k, float(ov[k].max())
        return best, ratio

    def _blow_up(self, reason: str, particle: int | None = None):
        s2 = self._speeds2()
        finite = np.isfinite(s2)
        vmax = float(np.sqrt(s2[finite].max())) if finite.any() else float("nan")
        if particle is None:
            bad = np.flatnonzero(~np.all(np.isfinite(np.hstack([self.pos, self.vel,
                                                                self.omega])), axis=1))
            particle = int(bad[0]) if bad.size else int(np.argmax(np.where(finite, s2, -1)))
        with np.errstate(all="ignore"):
            _, ratio = self._worst_particle_overlap()
            ke = self.kinetic_energy()
        raise DEMBlowUpError(reason, step=self.step_count, particle=particle,
                             particle_id=int(self.ids[particle]) if particle >= 0 else -1,
                             overlap_ratio=max(ratio, self._worst_overlap), max_speed=vmax,
                             kinetic_energy=ke)

    def _check_finite(self) -> None:
        if not all_finite(self.pos, self.vel, self.omega):
            self._blow_up("non-finite position/velocity/angular velocity (NaN or inf)")

    def check(self) -> None:
        """Raise :class:`DEMBlowUpError` if the state is non-finite, an overlap exceeds
        ``max_overlap_ratio`` r, a speed exceeds ``max_speed`` or the kinetic energy grew
        more than ``ke_factor`` x (previous check + reference energy)."""
        self._since_check = 0
        self._check_finite()
        if self._worst_overlap > self.max_overlap_ratio:
            k, ratio = self._worst_particle_overlap()
            self._blow_up(f"overlap/R = {self._worst_overlap:.4g} exceeds "
                          f"max_overlap_ratio = {self.max_overlap_ratio:g}", particle=k)
        self._worst_overlap = 0.0
        k, s2k = fastest(self.vel)
        k = int(k)
        if s2k > self.max_speed**2:
            self._blow_up(f"speed {math.sqrt(s2k):.4g} m/s exceeds max_speed = "
                          f"{self.max_speed:.4g} m/s", particle=k)
        ke = self.kinetic_energy()
        g = float(np.linalg.norm(self._params[P_GX:P_GZ + 1]))
        zspan = float(self.pos[:, 2].max() - self.pos[:, 2].min()) + 2.0 * self.r_max
        e_ref = float(self.mass.sum()) * (g * zspan + 0.5 * (0.1 * self.max_speed) ** 2)
        if self._ke_prev is not None and ke > self.ke_factor * (self._ke_prev + e_ref):
            self._blow_up(f"kinetic energy exploded from {self._ke_prev:.4g} J to {ke:.4g} J",
                          particle=k)
        self._ke_prev = ke
