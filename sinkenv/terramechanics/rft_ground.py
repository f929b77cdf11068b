"""Resistive force theory on the MuJoCo gripper: the ``rft`` backend, through ``xfrc_applied``.

Every collision geom of the gripper is covered with surface elements (position, outward
normal, area; spacing :data:`ELEMENT_SPACING`). Each MuJoCo step (between ``mj_step1`` and
``mj_step2``, like the DEM plugin) the elements below the ground plane get the RFT stress of
:mod:`sinkenv.terramechanics.rft` for their depth, orientation and direction of motion, and
each body receives the sum as a force and a torque about its centre of mass (``xipos``),
world frame, in ``data.xfrc_applied``; the floor's own contacts are switched off.

RFT is rigid-plastic: it says what the sand resists while the element moves, nothing about a
foot at rest, where the direction of motion is undefined and a velocity-switched force would
chatter (or, regularised with a small velocity, make the foot creep forever). So each body
carries a small elastic displacement ``u`` (the sand's elastic give; a return mapping like the
tangential spring of a DEM contact): ``u += v dt``; the trial force ``k |u|`` is capped by the RFT
resultant for the loading direction ``u / |u|``; at the cap the body flows plastically and
``u`` is shortened to the cap. ``k = m (OMEGA_DT / dt)^2`` (``m`` the body's mass) keeps the
explicit exchange stable (a spring of period ``2 pi / OMEGA_DT`` steps); the elastic give this
adds to the sinkage is reported (``rft_final_elastic_mm``: 0.09 mm at 66 N, slow entry;
``rft_max_elastic_mm`` also counts the transients of a fast drop).

The slope: the ground plane is the tilted floor, depth is vertical depth below it, and the
stresses are scaled by the slope law's bearing factor (the same law as the Bekker backend,
:mod:`sinkenv.terramechanics.slope_law`); a slope beyond it raises SlopeFailure.
"""

from __future__ import annotations

import math

import mujoco
import numba as nb
import numpy as np

from sinkenv.errors import SimulationError, SlopeFailure
from sinkenv.model import GripperIndex, body_com_velocities
from sinkenv.terramechanics.rft import PER_CM3, element_force
from sinkenv.terramechanics.slope_law import SlopeLaw
from sinkenv.terramechanics.strength import peak_friction_angle
from sinkenv.validation import check_range

#: target spacing of the surface elements, m
ELEMENT_SPACING = 0.002
#: elastic sand spring per body: omega * dt (stable below 2). 0.3, 0.6 and 1.0 give 19.13,
#: 19.12 and 19.10 mm at 66 N (xi = 0.3): the regularisation does not set the sinkage
OMEGA_DT = 1.0
#: damping ratio of that spring while elastic
DAMPING_RATIO = 0.3


# ------------------------------------------------------------------ surface elements
def _fibonacci_sphere(n: int, upper_only: bool = False) -> np.ndarray:
    k = np.arange(n) + 0.5
    z = 1.0 - k / n if upper_only else 1.0 - 2.0 * k / n
    phi = k * math.pi * (3.0 - math.sqrt(5.0))
    rho = np.sqrt(np.clip(1.0 - z * z, 0.0, None))
    return np.stack([rho * np.cos(phi), rho * np.sin(phi), z], axis=1)


def _disc(n: int) -> np.ndarray:
    k = np.arange(n) + 0.5
    rho = np.sqrt(k / n)
    phi = k * math.pi * (3.0 - math.sqrt(5.0))
    return np.stack([rho * np.cos(phi), rho * np.sin(phi), np.zeros(n)], axis=1)


def _side(r: float, hl: float, h: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    nt = max(8, math.ceil(2 * math.pi * r / h))
    nz = max(1, math.ceil(2 * hl / h))
    t = (np.arange(nt) + 0.5) * 2 * math.pi / nt
    z = -hl + (np.arange(nz) + 0.5) * 2 * hl / nz
    T, Z = np.meshgrid(t, z, indexing="ij")
    n = np.stack([np.cos(T).ravel(), np.sin(T).ravel(), np.zeros(T.size)], axis=1)
    p = np.column_stack([r * n[:, :2], Z.ravel()])
    return p, n, np.full(len(p), 2 * math.pi * r * 2 * hl / len(p))


def geom_elements(gtype: int, size: np.ndarray, h: float = ELEMENT_SPACING):
    """Surface elements of one MuJoCo geom in its local frame: (positions, normals, areas)."""
    parts = []
    if gtype == mujoco.mjtGeom.mjGEOM_SPHERE:
        r = size[0]
        n = max(12, math.ceil(4 * math.pi * r * r / h**2))
        u = _fibonacci_sphere(n)
        parts.append((r * u, u, np.full(n, 4 * math.pi * r * r / n)))
    elif gtype in (mujoco.mjtGeom.mjGEOM_CAPSULE, mujoco.mjtGeom.mjGEOM_CYLINDER):
        r, hl = size[0], size[1]
        parts.append(_side(r, hl, h))
        for s in (1.0, -1.0):
            if gtype == mujoco.mjtGeom.mjGEOM_CAPSULE:
                n = max(8, math.ceil(2 * math.pi * r * r / h**2))
                u = _fibonacci_sphere(n, upper_only=True) * np.array([1.0, 1.0, s])
                parts.append((r * u + np.array([0.0, 0.0, s * hl]), u,
                              np.full(n, 2 * math.pi * r * r / n)))
            else:
                n = max(8, math.ceil(math.pi * r * r / h**2))
                p = r * _disc(n) + np.array([0.0, 0.0, s * hl])
                parts.append((p, np.tile([0.0, 0.0, s], (n, 1)), np.full(n, math.pi * r * r / n)))
    elif gtype == mujoco.mjtGeom.mjGEOM_BOX:
        half = np.asarray(size[:3], float)
        for ax in range(3):
            a, b = [i for i in range(3) if i != ax]
            na, nb_ = max(1, math.ceil(2 * half[a] / h)), max(1, math.ceil(2 * half[b] / h))
            ua = -half[a] + (np.arange(na) + 0.5) * 2 * half[a] / na
            ub = -half[b] + (np.arange(nb_) + 0.5) * 2 * half[b] / nb_
            A, B = np.meshgrid(ua, ub, indexing="ij")
            for s in (1.0, -1.0):
                p = np.zeros((A.size, 3))
                p[:, a], p[:, b], p[:, ax] = A.ravel(), B.ravel(), s * half[ax]
                nrm = np.zeros_like(p)
                nrm[:, ax] = s
                parts.append((p, nrm, np.full(A.size, 4 * half[a] * half[b] / A.size)))
    else:
        raise ValueError(f"RFT: unsupported geom type {gtype} (sphere, capsule, cylinder, box)")
    return tuple(np.concatenate([q[i] for q in parts]) for i in range(3))


# ------------------------------------------------------------------ kernel
@nb.njit(cache=True)
def _body_wrenches(lpos, lnrm, area, egeom, gpos, gmat, gslot, com, direction, active,
                   p0, up, scale, sin_basis, wrench, depth_max):
    """RFT resultant (force, torque about COM) per body for its loading ``direction``."""
    wrench[:] = 0.0
    depth_max[:] = 0.0
    p = np.empty(3)
    n = np.empty(3)
    for e in range(lpos.shape[0]):
        g = egeom[e]
        b = gslot[g]
        for i in range(3):
            p[i] = gpos[g, i] + gmat[g, 3 * i] * lpos[e, 0] + gmat[g, 3 * i + 1] * lpos[e, 1] \
                + gmat[g, 3 * i + 2] * lpos[e, 2]
            n[i] = gmat[g, 3 * i] * lnrm[e, 0] + gmat[g, 3 * i + 1] * lnrm[e, 1] \
                + gmat[g, 3 * i + 2] * lnrm[e, 2]
        height = (p[0] - p0[0]) * up[0] + (p[1] - p0[1]) * up[1] + (p[2] - p0[2]) * up[2]
        depth = -height / up[2]
        if depth <= 0.0:
            continue
        if depth > depth_max[b]:
            depth_max[b] = depth
        if not active[b]:
            continue
        f = element_force(n, direction[b], depth, area[e], scale, sin_basis)
        rx, ry, rz = p[0] - com[b, 0], p[1] - com[b, 1], p[2] - com[b, 2]
        wrench[b, 0] += f[0]
        wrench[b, 1] += f[1]
        wrench[b, 2] += f[2]
        wrench[b, 3] += ry * f[2] - rz * f[1]
        wrench[b, 4] += rz * f[0] - rx * f[2]
        wrench[b, 5] += rx * f[1] - ry * f[0]


class RFTGround:
    """Resistive force theory as the gripper's ground (the ``rft`` backend).

    ``xi``: the medium scaling factor (None: the calibrated value,
    ``models/fast_backends.json``); ``soil``: for its friction angle in the slope law;
    ``slope_law``: scale the stresses by the slope law's bearing factor; ``basis``: the
    horizontal Fourier basis (``"cos"``; ``"sin"`` only to show why not).
    """

    name = "rft"

    def __init__(self, xi: float | None = None, soil: str = "toyoura", slope_law: bool = True,
                 basis: str = "cos", spacing: float = ELEMENT_SPACING):
        if xi is None:
            xi = calibrated_xi(soil)
        self.xi = check_range("xi", xi, 1e-4, 1e3)
        if basis not in ("cos", "sin"):
            raise ValueError(f"basis must be 'cos' or 'sin', got {basis!r}")
        self.sin_basis = basis == "sin"
        self.soil = soil
        self.law = SlopeLaw(peak_friction_angle(soil)) if slope_law else None
        self.spacing = check_range("spacing", spacing, 2e-4, 0.02, "m")
        self.max_depth = 0.0
        self.max_elastic = 0.0

    def attach(self, model: mujoco.MjModel, data: mujoco.MjData, index: GripperIndex) -> None:
        floor = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, "floor")
        mujoco.mj_forward(model, data)
        q = model.geom_quat[floor]
        slope = math.degrees(2.0 * math.atan2(-q[2], q[0]))
        factor = 1.0
        if self.law is not None:
            factor = self.law.bearing_factor(slope)
            if factor <= 0.0:
                raise SlopeFailure(f"slope {slope:g} deg is beyond the {self.soil} friction angle "
                                   f"({self.law.friction_angle_deg:g} deg): the slope fails")
        g = float(np.linalg.norm(model.opt.gravity))
        self.scale = self.xi * (g / 9.81) * PER_CM3 * factor
        self.p0 = data.geom_xpos[floor].copy()
        self.up = data.geom_xmat[floor].reshape(3, 3)[:, 2].copy()
        model.geom_contype[floor] = 0
        model.geom_conaffinity[floor] = 0
        geoms = np.asarray(index.collision_geoms, dtype=np.int64)
        self.geoms = geoms
        self.bodies = np.unique(model.geom_bodyid[geoms]).astype(np.int64)
        slot = {int(b): k for k, b in enumerate(self.bodies)}
        self.gslot = np.array([slot[int(model.geom_bodyid[gg])] for gg in geoms], dtype=np.int64)
        parts = [geom_elements(int(model.geom_type[gg]), model.geom_size[gg], self.spacing)
                 for gg in geoms]
        self.lpos = np.ascontiguousarray(np.concatenate([p[0] for p in parts]))
        self.lnrm = np.ascontiguousarray(np.concatenate([p[1] for p in parts]))
        self.area = np.concatenate([p[2] for p in parts])
        self.egeom = np.concatenate([np.full(len(p[0]), k, dtype=np.int64) for k, p in enumerate(parts)])
        self.roots = model.body_rootid[self.bodies].astype(np.int64)
        dt = float(model.opt.timestep)
        mass = model.body_mass[self.bodies]
        omega = OMEGA_DT / dt
        self.k = mass * omega**2
        self.c = 2.0 * DAMPING_RATIO * mass * omega
        self.dt = dt
        nbod = len(self.bodies)
        self.u = np.zeros((nbod, 3))
        self._wrench = np.zeros((nbod, 6))
        self._depth = np.zeros(nbod)
        self._dir = np.zeros((nbod, 3))
        self._active = np.zeros(nbod, dtype=np.bool_)
        data.xfrc_applied[self.bodies] = 0.0

    def before_step(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        com, vel, _ = body_com_velocities(data, self.bodies, self.roots)
        u_trial = self.u + vel * self.dt
        norm = np.linalg.norm(u_trial, axis=1)
        self._active[:] = norm > 0.0
        self._dir[:] = 0.0
        self._dir[self._active] = u_trial[self._active] / norm[self._active, None]
        gmat = np.ascontiguousarray(data.geom_xmat[self.geoms])
        gpos = np.ascontiguousarray(data.geom_xpos[self.geoms])
        _body_wrenches(self.lpos, self.lnrm, self.area, self.egeom, gpos, gmat, self.gslot,
                       np.ascontiguousarray(com), self._dir, self._active, self.p0, self.up,
                       self.scale, self.sin_basis, self._wrench, self._depth)
        cap = np.linalg.norm(self._wrench[:, :3], axis=1)
        buried = self._depth > 0.0
        trial = self.k * norm
        with np.errstate(divide="ignore", invalid="ignore"):
            s = np.where(cap > 0.0, np.minimum(1.0, trial / cap), 0.0)
        elastic = buried & (s < 1.0)
        out = self._wrench * s[:, None]
        out[elastic, :3] -= self.c[elastic, None] * vel[elastic]
        # return mapping: at the cap the spring is shortened to what the cap holds
        shrink = np.where(s >= 1.0, cap / np.where(trial > 0, trial, 1.0), 1.0)
        self.u = np.where(buried[:, None], u_trial * shrink[:, None], 0.0)
        if not np.all(np.isfinite(out)):
            raise SimulationError(f"RFT ground produced a non-finite force at t = {data.time:.4f} s")
        data.xfrc_applied[self.bodies] = out
        self.max_depth = max(self.max_depth, float(self._depth.max()))
        self.max_elastic = max(self.max_elastic, float(np.linalg.norm(self.u, axis=1).max()))

    @property
    def elastic_now(self) -> float:
        """Largest elastic give of any body now, m (the regularisation's share of the sinkage)."""
        return float(np.linalg.norm(self.u, axis=1).max())

    def summary(self) -> dict:
        return {"rft_xi": self.xi, "rft_elements": int(len(self.area)),
                "rft_max_depth_mm": 1e3 * self.max_depth,
                "rft_max_elastic_mm": 1e3 * self.max_elastic,
                "rft_final_elastic_mm": 1e3 * self.elastic_now}


def calibrated_xi(soil: str = "toyoura") -> float:
    """The medium scaling factor fitted to the 0-degree point (``models/fast_backends.json``):
    the soil's own fit where the campaign held its flat case (``soils``), else Toyoura's times
    :func:`soil_factor`."""
    from sinkenv.terramechanics.fitted import load_fast_backends

    try:
        entry = load_fast_backends()["rft"]
    except (FileNotFoundError, KeyError):
        raise FileNotFoundError("no calibrated RFT xi: run `sinkenv fit-models "
                                "--only rft`, or pass xi=") from None
    own = entry.get("soils", {}).get(soil)
    return float(own["xi"]) if own else float(entry["xi"]) * soil_factor(soil)


def soil_factor(soil: str) -> float:
    """``xi`` of ``soil`` over Toyoura's, a prediction: Vesic's ``N_gamma`` ratio at the two
    peak friction angles times the grain density ratio (1 for Toyoura)."""
    if soil == "toyoura":
        return 1.0
    from sinkenv.dem.materials import load_material
    from sinkenv.terramechanics.bekker import regolith_bearing_ratio

    if soil != "regolith":
        raise ValueError(f"soil must be 'toyoura' or 'regolith', got {soil!r}")
    return regolith_bearing_ratio() * load_material("regolith").density / load_material("toyoura").density
