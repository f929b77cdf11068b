"""The DEM plugin for MuJoCo: a sand bed under the gripper, coupled through ``xfrc_applied``.

Each MuJoCo step (between ``mj_step1`` and ``mj_step2``, so positions and velocities are
current) :meth:`DEMGround.before_step`

1. reads the pose of every gripper collision geom (``geom_xpos``, ``geom_xmat``) and the
   velocity of its body at the body's centre of mass (``xipos``, from ``cvel``);
2. maps them into the bed frame (x uphill along the slope, z normal to the sandbox floor);
3. computes the particle-geom contacts (:class:`~sinkenv.coupling.geom_contacts.GeomContacts`:
   the DEM's own Hertz-Mindlin + Type C law, exact distances to capsule/box/cylinder/sphere),
   applies them to the particles and advances the DEM by ``substeps`` steps;
4. writes, for every gripper body, minus the total force on the particles and its torque
   about the body's centre of mass, averaged over the substeps, rotated to the world frame,
   into ``mjData.xfrc_applied`` (MuJoCo keeps that array between steps: these rows are
   overwritten every step and nothing else writes them).

Coupling step. The exchange is explicit (staggered): the gripper's pose is frozen while the
particles take their substeps, and the bodies feel the particles' reaction during the next
MuJoCo step. It is stable when the coupling step resolves the stiffest particle-geom contact
seen by the *lightest* party. The particles already need the DEM step for that (0.2 Rayleigh
times); the gripper's bodies are 15-25 times heavier than one particle and touch a few of
them at a time, so one MuJoCo step per DEM step (``substeps=1``, the default) is stable with
a wide margin; MuJoCo's step then costs ~2 % of the DEM's. ``substeps > 1`` (geoms moved
along their rigid-body velocity between substeps) trades accuracy for speed and is refused
once ``substeps * dt`` exceeds the joint springs' own limit (:func:`sinkenv.model.max_stable_timestep`).

Frames: the world is the MuJoCo bench's (z vertical, the ground tilted by ``-theta`` about y,
:func:`sinkenv.model.ground_quat`); the bed is the DEM's box frame. ``p_world = R (p_bed - c)``
with ``R`` the ground's rotation and ``c`` the bed point that sits at the world origin: the
centre of the box (plus ``offset``) at the height of the highest particle top under the gripper, so the
rigid-floor placement (lowest geom ``clearance`` above the floor plane) clears every grain.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np

from sinkenv.beds import Bed, BedSpec, prepare_bed
from sinkenv.errors import SimulationError, SlopeFailure
from sinkenv.slope_verdict import slope_failure, surface_slump_deg
from sinkenv.coupling.edges import check_edges, floor_pinch, lowest_points
from sinkenv.coupling.geom_contacts import GeomContacts
from sinkenv.dem.errors import DEMBlowUpError
from sinkenv.model import (GripperIndex, ModelError, body_com_velocities, ground_quat,
                           max_stable_timestep)
from sinkenv.validation import check_range

@dataclass(frozen=True)
class ToolIndex:
    """The geoms a :class:`DEMGround` couples to bodies of one's own MuJoCo model (the bench
    passes the gripper's :class:`~sinkenv.model.GripperIndex`, which has the same field)."""

    collision_geoms: np.ndarray

    @classmethod
    def of(cls, model: mujoco.MjModel, bodies) -> ToolIndex:
        """The colliding geoms (``contype`` or ``conaffinity`` set) of ``bodies`` (names or
        ids) and of every body below them. Raises ValueError naming an unknown body or a tool
        without a colliding geom."""
        ids = []
        for b in bodies:
            i = b if isinstance(b, (int, np.integer)) else mujoco.mj_name2id(
                model, mujoco.mjtObj.mjOBJ_BODY, str(b))
            if not 0 < int(i) < model.nbody:
                raise ValueError(f"bodies: no body {b!r} in the model (the world is not a tool)")
            ids.append(int(i))

        def below(body: int) -> bool:
            while body > 0:
                if body in ids:
                    return True
                body = int(model.body_parentid[body])
            return False

        geoms = [g for g in range(model.ngeom) if below(int(model.geom_bodyid[g]))
                 and (model.geom_contype[g] or model.geom_conaffinity[g])]
        if not geoms:
            raise ValueError(f"bodies: {list(bodies)!r} have no colliding geom")
        return cls(np.asarray(geoms, dtype=np.int64))


#: radius (m) around the box centre within which the surface height sets the bed's placement
FOOTPRINT_RADIUS = 0.14
#: blow-up guard on grain overlaps (delta / r) under the gripper: the tips press single grains
#: with up to several newtons, far more than a resting bed's contacts (guard 0.1)
MAX_OVERLAP_RATIO = 0.3


def ground_rotation(slope_deg: float) -> np.ndarray:
    """3x3 rotation bed -> world of the tilted ground (columns: bed axes in the world)."""
    R = np.zeros(9)
    mujoco.mju_quat2Mat(R, ground_quat(slope_deg))
    return R.reshape(3, 3)


class DEMGround:
    """A DEM sand bed as the gripper's ground (the ``dem`` backend).

    ``bed`` is a prepared :class:`~sinkenv.beds.Bed` or a :class:`~sinkenv.beds.BedSpec`
    (prepared through the on-disk cache). The bed's slope must be the bench's. ``substeps``
    DEM steps are taken per MuJoCo step (MuJoCo's timestep is set to ``substeps * dt``).
    ``offset`` (m) moves the footprint from the box centre along the bed's x and y.
    ``tool_material`` is the coupled geoms' :class:`~sinkenv.dem.Material` (default the
    grains'). ``engine_kw`` go to :class:`~sinkenv.dem.engine.DEMEngine` (e.g. ``dt``,
    ``wall_material``).
    """

    name = "dem"

    def __init__(self, bed: Bed | BedSpec, substeps: int = 1, cache_dir=None,
                 offset: tuple[float, float] = (0.0, 0.0), tool_material=None,
                 **engine_kw):
        check_range("substeps", substeps, 1, 1000)
        self.offset = (float(offset[0]), float(offset[1]))
        self.tool_material = tool_material
        self.substeps = int(substeps)
        self.bed = bed if isinstance(bed, Bed) else prepare_bed(bed, cache_dir)
        engine_kw.setdefault("max_overlap_ratio", MAX_OVERLAP_RATIO)
        self.engine_kw = engine_kw
        self.engine = None
        self.contacts: GeomContacts | None = None
        #: deepest particle-geom overlap seen, as depth / particle radius (>= 1: a centre inside)
        self.max_depth_ratio = 0.0
        self.n_steps = 0

    # ------------------------------------------------------------------ set-up
    def attach(self, model: mujoco.MjModel, data: mujoco.MjData,
               index: GripperIndex | ToolIndex) -> None:
        """Build the engine, take over the floor's role, match MuJoCo's timestep to the DEM's.
        ``index`` names the geoms to couple: the gripper's, or a :class:`ToolIndex` of bodies
        of one's own model (drive them as MuJoCo drives any body: joints, actuators, or a
        prescribed ``qvel``)."""
        spec = self.bed.spec
        slope = self._model_slope(model)
        if abs(slope - spec.slope_deg) > 1e-6:
            raise ValueError(f"bed slope {spec.slope_deg:g} deg differs from the bench slope "
                             f"{slope:g} deg")
        g_model = float(np.linalg.norm(model.opt.gravity))
        if abs(g_model - spec.gravity) > 1e-9 * max(1.0, g_model):
            raise ValueError(f"bed gravity {spec.gravity} m/s^2 differs from the bench's "
                             f"{g_model} m/s^2")
        why = slope_failure(self.bed)
        if why is not None:
            raise SlopeFailure(f"the {spec.soil} bed (seed {spec.seed}) failed when tilted to "
                               f"{spec.slope_deg:g} deg: {why}: the slope exceeds what the "
                               "sand holds")
        self.engine = self.bed.engine(**self.engine_kw)
        dt_mj = self.substeps * self.engine.dt
        limit = max_stable_timestep(model)
        if dt_mj > limit:
            raise ModelError(f"substeps * dt = {dt_mj:.3g} s exceeds the joint springs' stable "
                             f"step {limit:.3g} s: lower substeps (now {self.substeps})")
        model.opt.timestep = dt_mj
        floor = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, "floor")
        if floor >= 0:  # the bed replaces the rigid floor
            model.geom_contype[floor] = 0
            model.geom_conaffinity[floor] = 0
        self.R = ground_rotation(spec.slope_deg)
        self.c = self._origin()
        self.geoms = np.asarray(index.collision_geoms, dtype=np.int64)
        self.bodies = np.unique(model.geom_bodyid[self.geoms]).astype(np.int64)
        body_slot = {int(b): k for k, b in enumerate(self.bodies)}
        gbody = np.array([body_slot[int(model.geom_bodyid[g])] for g in self.geoms])
        self.roots = model.body_rootid[self.bodies].astype(np.int64)
        self.contacts = GeomContacts(self.engine, model.geom_type[self.geoms],
                                     model.geom_size[self.geoms], gbody, len(self.bodies),
                                     material=self.tool_material)
        self._wrench = np.zeros((len(self.bodies), 6))
        self.gtype = model.geom_type[self.geoms].copy()
        self.gsize = model.geom_size[self.geoms].copy()
        data.xfrc_applied[self.bodies] = 0.0

    @staticmethod
    def _model_slope(model: mujoco.MjModel) -> float:
        floor = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, "floor")
        if floor < 0:
            return 0.0
        q = model.geom_quat[floor]
        return math.degrees(2.0 * math.atan2(-q[2], q[0]))

    def _origin(self) -> np.ndarray:
        """Bed point placed at the world origin: box centre, top of the highest grain under
        the gripper's footprint."""
        e, (lx, ly) = self.engine, self.bed.spec.box
        cx, cy = 0.5 * lx + self.offset[0], 0.5 * ly + self.offset[1]
        under = (e.pos[:, 0] - cx) ** 2 + (e.pos[:, 1] - cy) ** 2 < FOOTPRINT_RADIUS**2
        top = e.pos[under, 2] + e.radius[under] if under.any() else e.pos[:, 2] + e.radius
        return np.array([cx, cy, float(top.max())])

    # ------------------------------------------------------------------ frames
    def to_world(self, p_bed: np.ndarray) -> np.ndarray:
        """Bed-frame points (..., 3) to world coordinates."""
        return (np.asarray(p_bed) - self.c) @ self.R.T

    def to_bed(self, p_world: np.ndarray) -> np.ndarray:
        """World points (..., 3) to bed-frame coordinates."""
        return np.asarray(p_world) @ self.R + self.c

    def particles_world(self) -> tuple[np.ndarray, np.ndarray]:
        """(positions in the world frame, radii) of all particles."""
        return self.to_world(self.engine.pos), self.engine.radius

    # ------------------------------------------------------------------ stepping
    def body_velocities(self, data: mujoco.MjData) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(COM positions, linear velocities at the COM, angular velocities), world frame."""
        return body_com_velocities(data, self.bodies, self.roots)

    def before_step(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        """Exchange forces with the bed and advance it (see the module docstring)."""
        R, e = self.R, self.engine
        gpos_w = data.geom_xpos[self.geoms]
        gmat_w = data.geom_xmat[self.geoms].reshape(-1, 3, 3)
        com_w, v_w, w_w = self.body_velocities(data)
        gpos = gpos_w @ R + self.c
        gmat = np.einsum("ji,gjk->gik", R, gmat_w).reshape(-1, 9)
        com, vel, omega = com_w @ R + self.c, v_w @ R, w_w @ R
        self._wrench[:] = 0.0
        gvel = None
        for k in range(self.substeps):
            if k:  # move the geoms (and COMs) rigidly along their velocity
                if gvel is None:
                    slot = self.contacts.gbody
                    gvel = vel[slot] + np.cross(omega[slot], gpos - com[slot])
                gpos = gpos + gvel * e.dt
                com = com + vel * e.dt
            fext, text, wrench = self.contacts.compute(gpos, gmat, com, vel, omega)
            self.max_depth_ratio = max(self.max_depth_ratio, self.contacts.worst_depth_ratio)
            self._check_edges(gpos, gmat, data.time)
            try:
                e.step(1, fext, text)
            except DEMBlowUpError as exc:
                raise SimulationError(self._stop_message(exc, gpos, gmat, data.time)) from exc
            self._wrench += wrench
        self._wrench /= self.substeps
        out = data.xfrc_applied
        out[self.bodies, :3] = self._wrench[:, :3] @ R.T
        out[self.bodies, 3:] = self._wrench[:, 3:] @ R.T
        self.n_steps += 1

    def _stop_message(self, exc: DEMBlowUpError, gpos: np.ndarray, gmat: np.ndarray,
                      t: float) -> str:
        """Why the bed stopped: the gripper pressing grains onto the sandbox floor (an edge of
        the box, :func:`~sinkenv.coupling.edges.floor_pinch`) or a blow-up of the bed."""
        e, k = self.engine, exc.particle
        if 0 <= k < e.n and exc.overlap_ratio >= e.max_overlap_ratio:
            z, r = float(e.pos[k, 2]), float(e.radius[k])
            low = floor_pinch(z, r, self.lowest_points(gpos, gmat))
            if low is not None:
                return (f"the gripper pressed grains onto the sandbox floor at t = {t:.4f} s: "
                        f"a geom's lowest point {1e3 * low:.1f} mm ({low / (2 * r):.1f} grain "
                        f"diameters) above it, a grain {1e3 * z:.1f} mm above it past the "
                        f"overlap guard; the bed is too shallow for this load ({exc})")
        return f"DEM bed blew up at t = {t:.4f} s: {exc}"

    def lowest_points(self, gpos: np.ndarray, gmat: np.ndarray) -> np.ndarray:
        """Bed-frame height of each gripper geom's lowest point (:func:`edges.lowest_points`)."""
        return lowest_points(self.gtype, self.gsize, gpos, gmat)

    def _check_edges(self, gpos: np.ndarray, gmat: np.ndarray, t: float) -> None:
        """Refuse to go on past the DEM's edges (:func:`sinkenv.coupling.edges.check_edges`):
        clipping, or a geom at the sandbox floor."""
        check_edges(self.contacts.worst_depth_ratio, self.lowest_points(gpos, gmat), t)

    def body_wrenches(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(body ids, force (B, 3) N, torque about each body's centre of mass (B, 3) N m) that
        the grains applied to each coupled body over the last MuJoCo step, world frame: the
        rows written into ``xfrc_applied``. A tool's log is these, step by step."""
        f, t = self._wrench[:, :3] @ self.R.T, self._wrench[:, 3:] @ self.R.T
        return self.bodies.copy(), f, t

    def clipped(self) -> bool:
        """True if a particle centre has ever been inside a gripper geom."""
        return self.max_depth_ratio >= 1.0

    def summary(self) -> dict:
        """What a bench result records about the bed and the coupling."""
        info = self.bed.info
        return {"n_particles": int(self.engine.n) if self.engine is not None else self.bed.n,
                "particle_radius_mm": 1e3 * self.bed.spec.radius,
                "young_scale": self.bed.spec.young_scale,
                "dem_dt_s": float(self.engine.dt) if self.engine is not None else None,
                "packing_bulk": info.get("packing_bulk"),
                "max_geom_depth_ratio": self.max_depth_ratio, "clipped": self.clipped(),
                "slope_failed": bool(info.get("slope_failed", False)),
                "runout_diameters": info.get("runout_diameters"),
                "surface_slump_deg": surface_slump_deg(self.bed.pos, self.bed.radius,
                                                       self.bed.spec.box),
                "surface_speed_mm_s": info.get("surface_speed_mm_s"),
                "bed_seed": int(self.bed.spec.seed)}
