"""Exact signed distance from a sphere (a DEM particle) to the gripper's analytic geoms.

Each function returns ``(depth, nx, ny, nz)``: ``depth = r - distance(centre, geom surface)``
(positive when overlapping) and the unit normal pointing from the geom to the particle
centre, in world coordinates. Geoms are given as MuJoCo stores them: centre ``pos``,
row-major rotation ``mat`` (3x3, local-to-world) and ``size`` (MuJoCo's convention:
sphere ``r``; capsule ``r, half-length``; cylinder ``r, half-height``; box ``half-extents``).
When the particle centre lies inside a box or cylinder, the normal is that of the nearest
face and ``depth = r + distance to that face`` (the particle is pushed out the shortest way).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

# MuJoCo's mjtGeom codes for the shapes the gripper uses
SPHERE, CAPSULE, CYLINDER, BOX = 2, 3, 5, 6


@njit(cache=True, inline="always")
def _to_local(cx, cy, cz, pos, mat):
    dx, dy, dz = cx - pos[0], cy - pos[1], cz - pos[2]
    # local = mat^T (c - pos); mat row-major, columns are the local axes in world
    lx = mat[0] * dx + mat[3] * dy + mat[6] * dz
    ly = mat[1] * dx + mat[4] * dy + mat[7] * dz
    lz = mat[2] * dx + mat[5] * dy + mat[8] * dz
    return lx, ly, lz


@njit(cache=True, inline="always")
def _to_world(vx, vy, vz, mat):
    return (mat[0] * vx + mat[1] * vy + mat[2] * vz,
            mat[3] * vx + mat[4] * vy + mat[5] * vz,
            mat[6] * vx + mat[7] * vy + mat[8] * vz)


@njit(cache=True)
def sphere_sphere(cx, cy, cz, r, pos, rs):
    """Particle against a sphere geom of radius ``rs``."""
    dx, dy, dz = cx - pos[0], cy - pos[1], cz - pos[2]
    d = math.sqrt(dx * dx + dy * dy + dz * dz)
    if d < 1e-15:
        return r + rs, 0.0, 0.0, 1.0
    return r + rs - d, dx / d, dy / d, dz / d


@njit(cache=True)
def sphere_capsule(cx, cy, cz, r, pos, mat, rc, half):
    """Particle against a capsule: the closest point of its axis segment, then a sphere."""
    lx, ly, lz = _to_local(cx, cy, cz, pos, mat)
    qz = min(max(lz, -half), half)
    vx, vy, vz = lx, ly, lz - qz
    d = math.sqrt(vx * vx + vy * vy + vz * vz)
    if d < 1e-15:
        vx, vy, vz, d = 1.0, 0.0, 0.0, 1.0  # centre on the axis: any radial direction
        depth = r + rc
    else:
        depth = r + rc - d
    nx, ny, nz = _to_world(vx / d, vy / d, vz / d, mat)
    return depth, nx, ny, nz


@njit(cache=True)
def sphere_box(cx, cy, cz, r, pos, mat, hx, hy, hz):
    """Particle against a box of half-extents ``hx, hy, hz``."""
    lx, ly, lz = _to_local(cx, cy, cz, pos, mat)
    qx, qy, qz = min(max(lx, -hx), hx), min(max(ly, -hy), hy), min(max(lz, -hz), hz)
    vx, vy, vz = lx - qx, ly - qy, lz - qz
    d2 = vx * vx + vy * vy + vz * vz
    if d2 > 0.0:
        d = math.sqrt(d2)
        nx, ny, nz = _to_world(vx / d, vy / d, vz / d, mat)
        return r - d, nx, ny, nz
    # centre inside: leave through the nearest face
    gx, gy, gz = hx - abs(lx), hy - abs(ly), hz - abs(lz)
    if gx <= gy and gx <= gz:
        nx, ny, nz = _to_world(1.0 if lx >= 0 else -1.0, 0.0, 0.0, mat)
        return r + gx, nx, ny, nz
    if gy <= gz:
        nx, ny, nz = _to_world(0.0, 1.0 if ly >= 0 else -1.0, 0.0, mat)
        return r + gy, nx, ny, nz
    nx, ny, nz = _to_world(0.0, 0.0, 1.0 if lz >= 0 else -1.0, mat)
    return r + gz, nx, ny, nz


@njit(cache=True)
def sphere_cylinder(cx, cy, cz, r, pos, mat, rc, half):
    """Particle against a solid cylinder (radius ``rc``, half-height ``half``, axis local z)."""
    lx, ly, lz = _to_local(cx, cy, cz, pos, mat)
    rho = math.sqrt(lx * lx + ly * ly)
    if rho > 1e-15:
        ux, uy = lx / rho, ly / rho
    else:
        ux, uy = 1.0, 0.0
    if rho <= rc and abs(lz) <= half:  # centre inside
        g_side, g_cap = rc - rho, half - abs(lz)
        if g_side < g_cap:
            nx, ny, nz = _to_world(ux, uy, 0.0, mat)
            return r + g_side, nx, ny, nz
        nx, ny, nz = _to_world(0.0, 0.0, 1.0 if lz >= 0 else -1.0, mat)
        return r + g_cap, nx, ny, nz
    qr = min(rho, rc)
    qz = min(max(lz, -half), half)
    vx, vy, vz = lx - qr * ux, ly - qr * uy, lz - qz
    d = math.sqrt(vx * vx + vy * vy + vz * vz)
    nx, ny, nz = _to_world(vx / d, vy / d, vz / d, mat)
    return r - d, nx, ny, nz


@njit(cache=True)
def sphere_geom(cx, cy, cz, r, gtype, pos, mat, size):
    """Dispatch on MuJoCo's geom type; unsupported types return no contact (depth -inf)."""
    if gtype == CAPSULE:
        return sphere_capsule(cx, cy, cz, r, pos, mat, size[0], size[1])
    if gtype == BOX:
        return sphere_box(cx, cy, cz, r, pos, mat, size[0], size[1], size[2])
    if gtype == CYLINDER:
        return sphere_cylinder(cx, cy, cz, r, pos, mat, size[0], size[1])
    if gtype == SPHERE:
        return sphere_sphere(cx, cy, cz, r, pos, size[0])
    return -np.inf, 0.0, 0.0, 1.0


def bounding_radius(gtype: int, size: np.ndarray) -> float:
    """Radius of a sphere around the geom centre that contains the geom (for broad phase)."""
    if gtype == CAPSULE:
        return float(size[0] + size[1])
    if gtype == BOX:
        return float(np.linalg.norm(size[:3]))
    if gtype == CYLINDER:
        return float(math.hypot(size[0], size[1]))
    if gtype == SPHERE:
        return float(size[0])
    raise ValueError(f"geom type {gtype} is not an analytic shape the DEM supports "
                     f"(sphere {SPHERE}, capsule {CAPSULE}, cylinder {CYLINDER}, box {BOX})")
