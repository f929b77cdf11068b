"""Force kernels: pair contacts (parallel over pairs) and per-particle gather, wall
contacts, gravity, external loads and the time integration (parallel over particles).

Race-free by construction: the pair kernel writes only its own pair's slots
(``flag``, ``fout``, histories); the particle kernel writes only its own particle's
slots, summing its pairs in a fixed order (its row, then its column), so results are
bit-for-bit reproducible and independent of the thread count.

``fout[p]`` holds, for pair p = (i, j): [0:3] force on i (j receives minus it), [3:6]
torque on i, [6:9] torque on j. The contact point is the middle of the overlap, at
lever arms a_i = r_i - delta/2 and a_j = r_j - delta/2 from the centres: torque on i =
a_i n x Ft_i + M, on j = a_j n x Ft_i - M (M the rolling torque on i); with these arms
(a_i + a_j = centre distance) a pair conserves angular momentum exactly.

Walls (``params[P_WALLS] = 1``): floor z = 0 and the four planes x = 0, x = Lx, y = 0,
y = Ly (open top), same material as the particles, R* = r_i, m* = m_i, at rest.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from .contact import FAST, contact_force

# indices into the float64 ``params`` vector
(P_EEFF, P_GEFF, P_BETA, P_MU, P_MUR, P_ETAR, P_DT, P_GX, P_GY, P_GZ, P_LX, P_LY, P_WALLS,
 P_CN, P_CT, P_CR) = range(16)
N_PARAMS = 16
N_WALLS = 5


@njit(parallel=True, **FAST)
def pair_forces(pos, vel, omega, radius, pair_i, pair_j, pconst, flag, ht, hr, fout,
                params, lo_c, hi_c, chunk_overlap):
    """Contact force of every listed pair; ``chunk_overlap[c]`` = max overlap delta (m).
    ``pconst[p]`` = (R*, sqrt(m*), sqrt(I_r)) of the pair (:func:`pair_constants`)."""
    e_eff = params[P_EEFF]
    g_eff = params[P_GEFF]
    cn = params[P_CN]
    ct = params[P_CT]
    mu = params[P_MU]
    mu_r = params[P_MUR]
    cr = params[P_CR]
    dt = params[P_DT]
    for c in prange(lo_c.size):
        worst = 0.0
        for p in range(lo_c[c], hi_c[c]):
            i = pair_i[p]
            j = pair_j[p]
            dx = pos[j, 0] - pos[i, 0]
            dy = pos[j, 1] - pos[i, 1]
            dz = pos[j, 2] - pos[i, 2]
            ri = radius[i]
            rj = radius[j]
            rsum = ri + rj
            d2 = dx * dx + dy * dy + dz * dz
            if not d2 < rsum * rsum:
                if flag[p] != 0:  # contact just ended: clear history and output once
                    flag[p] = 0
                    for d in range(3):
                        ht[p, d] = 0.0
                        hr[p, d] = 0.0
                    for d in range(9):
                        fout[p, d] = 0.0
                continue
            dist = math.sqrt(d2)
            delta = rsum - dist
            if dist > 1e-12 * rsum:
                inv = 1.0 / dist
                nx = dx * inv
                ny = dy * inv
                nz = dz * inv
            else:  # coincident centres: arbitrary normal (a blow-up is reported anyway)
                nx, ny, nz = 0.0, 0.0, 1.0
            if delta > worst:
                worst = delta
            # velocity of i's contact point relative to j's: v_i - v_j + (a_i w_i + a_j w_j) x n
            # with the lever arms a = r - delta/2
            hd = 0.5 * delta
            ai = ri - hd
            aj = rj - hd
            sx = ai * omega[i, 0] + aj * omega[j, 0]
            sy = ai * omega[i, 1] + aj * omega[j, 1]
            sz = ai * omega[i, 2] + aj * omega[j, 2]
            vx = vel[i, 0] - vel[j, 0] + (sy * nz - sz * ny)
            vy = vel[i, 1] - vel[j, 1] + (sz * nx - sx * nz)
            vz = vel[i, 2] - vel[j, 2] + (sx * ny - sy * nx)
            wx = omega[i, 0] - omega[j, 0]
            wy = omega[i, 1] - omega[j, 1]
            wz = omega[i, 2] - omega[j, 2]
            fn, ftx, fty, ftz, mx, my, mz, h0, h1, h2, g0, g1, g2 = contact_force(
                e_eff, g_eff, cn, ct, mu, mu_r, cr, pconst[p, 0], pconst[p, 1], pconst[p, 2],
                delta, nx, ny, nz, vx, vy, vz, wx, wy, wz,
                ht[p, 0], ht[p, 1], ht[p, 2], hr[p, 0], hr[p, 1], hr[p, 2], dt)
            flag[p] = 1
            ht[p, 0] = h0
            ht[p, 1] = h1
            ht[p, 2] = h2
            hr[p, 0] = g0
            hr[p, 1] = g1
            hr[p, 2] = g2
            fout[p, 0] = ftx - fn * nx
            fout[p, 1] = fty - fn * ny
            fout[p, 2] = ftz - fn * nz
            cx = ny * ftz - nz * fty  # n x Ft_i
            cy = nz * ftx - nx * ftz
            cz = nx * fty - ny * ftx
            fout[p, 3] = ai * cx + mx
            fout[p, 4] = ai * cy + my
            fout[p, 5] = ai * cz + mz
            fout[p, 6] = aj * cx - mx
            fout[p, 7] = aj * cy - my
            fout[p, 8] = aj * cz - mz
        chunk_overlap[c] = worst


@njit(parallel=True, **FAST)
def pair_constants(radius, mass, inertia, pair_i, pair_j, lo_c, hi_c):
    """Per-pair constants (R*, sqrt(m*), sqrt(I_r)) with R* = ri rj/(ri + rj),
    m* = mi mj/(mi + mj) and I_r = 1/(1/(I_i + m_i r_i^2) + 1/(I_j + m_j r_j^2)) (the
    rolling inertia of Ai et al. 2011), computed once per neighbour-list build."""
    out = np.empty((pair_i.size, 3))
    for c in prange(lo_c.size):
        for p in range(lo_c[c], hi_c[c]):
            i = pair_i[p]
            j = pair_j[p]
            ri = radius[i]
            rj = radius[j]
            mi = mass[i]
            mj = mass[j]
            ia = inertia[i] + mi * ri * ri
            ib = inertia[j] + mj * rj * rj
            out[p, 0] = ri * rj / (ri + rj)
            out[p, 1] = math.sqrt(mi * mj / (mi + mj))
            out[p, 2] = math.sqrt(ia * ib / (ia + ib))
    return out


@njit(**FAST)
def _wall_gap(w, x, y, z, lx, ly):
    """Distance from the centre to wall w and the wall's outward unit normal n
    (pointing from the particle towards the wall)."""
    if w == 0:
        return z, 0.0, 0.0, -1.0
    if w == 1:
        return x, -1.0, 0.0, 0.0
    if w == 2:
        return lx - x, 1.0, 0.0, 0.0
    if w == 3:
        return y, 0.0, -1.0, 0.0
    return ly - y, 0.0, 1.0, 0.0


@njit(parallel=True, **FAST)
def particle_update(pos, vel, omega, radius, mass, inertia, force, torque,
                    row_ptr, col_ptr, col_pairs, flag, fout, wflag, wht, whr,
                    fext, text, has_ext, params, integrate, pos_build, lo_c, hi_c,
                    chunk_disp, chunk_overlap):
    """Sum pair forces, wall contacts, gravity and external loads into force/torque; if
    ``integrate``, advance one step by symplectic (semi-implicit) Euler:
    v += dt F/m, w += dt T/I, x += dt v. ``chunk_disp[c]`` = max |x - x_build|^2,
    ``chunk_overlap[c]`` = max wall overlap delta (m) in the chunk."""
    e_eff = params[P_EEFF]
    g_eff = params[P_GEFF]
    cn = params[P_CN]
    ct = params[P_CT]
    mu = params[P_MU]
    mu_r = params[P_MUR]
    cr = params[P_CR]
    dt = params[P_DT]
    gx = params[P_GX]
    gy = params[P_GY]
    gz = params[P_GZ]
    lx = params[P_LX]
    ly = params[P_LY]
    walls = params[P_WALLS] != 0.0
    for c in prange(lo_c.size):
        worst_d2 = 0.0
        worst_ov = 0.0
        for k in range(lo_c[c], hi_c[c]):
            rk = radius[k]
            fx = 0.0
            fy = 0.0
            fz = 0.0
            tx = 0.0
            ty = 0.0
            tz = 0.0
            # pairs not in contact have fout == 0 (cleared when the contact ended, zero
            # from the build), so they are summed without a branch (adding +-0 is exact)
            for p in range(row_ptr[k], row_ptr[k + 1]):
                fx += fout[p, 0]
                fy += fout[p, 1]
                fz += fout[p, 2]
                tx += fout[p, 3]
                ty += fout[p, 4]
                tz += fout[p, 5]
            for q in range(col_ptr[k], col_ptr[k + 1]):
                p = col_pairs[q]
                fx -= fout[p, 0]
                fy -= fout[p, 1]
                fz -= fout[p, 2]
                tx += fout[p, 6]
                ty += fout[p, 7]
                tz += fout[p, 8]
            mk = mass[k]
            if walls:
                x = pos[k, 0]
                y = pos[k, 1]
                z = pos[k, 2]
                for w in range(N_WALLS):
                    gap, nx, ny, nz = _wall_gap(w, x, y, z, lx, ly)
                    if not gap < rk:
                        if wflag[k, w] != 0:
                            wflag[k, w] = 0
                            for d in range(3):
                                wht[k, w, d] = 0.0
                                whr[k, w, d] = 0.0
                        continue
                    delta = rk - gap
                    if delta > worst_ov:
                        worst_ov = delta
                    ox = omega[k, 0]
                    oy = omega[k, 1]
                    oz = omega[k, 2]
                    # contact point (middle of the overlap) velocity v + w x (arm n);
                    # the wall is at rest
                    arm = rk - 0.5 * delta
                    vx = vel[k, 0] + arm * (oy * nz - oz * ny)
                    vy = vel[k, 1] + arm * (oz * nx - ox * nz)
                    vz = vel[k, 2] + arm * (ox * ny - oy * nx)
                    fn, ftx, fty, ftz, mx, my, mz, h0, h1, h2, g0, g1, g2 = contact_force(
                        e_eff, g_eff, cn, ct, mu, mu_r, cr, rk, math.sqrt(mk),
                        math.sqrt(inertia[k] + mk * rk * rk), delta,
                        nx, ny, nz, vx, vy, vz, ox, oy, oz,
                        wht[k, w, 0], wht[k, w, 1], wht[k, w, 2],
                        whr[k, w, 0], whr[k, w, 1], whr[k, w, 2], dt)
                    wflag[k, w] = 1
                    wht[k, w, 0] = h0
                    wht[k, w, 1] = h1
                    wht[k, w, 2] = h2
                    whr[k, w, 0] = g0
                    whr[k, w, 1] = g1
                    whr[k, w, 2] = g2
                    fx += ftx - fn * nx
                    fy += fty - fn * ny
                    fz += ftz - fn * nz
                    tx += arm * (ny * ftz - nz * fty) + mx
                    ty += arm * (nz * ftx - nx * ftz) + my
                    tz += arm * (nx * fty - ny * ftx) + mz
            fx += mk * gx
            fy += mk * gy
            fz += mk * gz
            if has_ext:
                fx += fext[k, 0]
                fy += fext[k, 1]
                fz += fext[k, 2]
                tx += text[k, 0]
                ty += text[k, 1]
                tz += text[k, 2]
            force[k, 0] = fx
            force[k, 1] = fy
            force[k, 2] = fz
            torque[k, 0] = tx
            torque[k, 1] = ty
            torque[k, 2] = tz
            if integrate:
                a = dt / mk
                vel[k, 0] += a * fx
                vel[k, 1] += a * fy
                vel[k, 2] += a * fz
                b = dt / inertia[k]
                omega[k, 0] += b * tx
                omega[k, 1] += b * ty
                omega[k, 2] += b * tz
                pos[k, 0] += dt * vel[k, 0]
                pos[k, 1] += dt * vel[k, 1]
                pos[k, 2] += dt * vel[k, 2]
                ex = pos[k, 0] - pos_build[k, 0]
                ey = pos[k, 1] - pos_build[k, 1]
                ez = pos[k, 2] - pos_build[k, 2]
                d2 = ex * ex + ey * ey + ez * ez
                if d2 > worst_d2 or d2 != d2:
                    worst_d2 = d2 if d2 == d2 else math.inf
        chunk_disp[c] = worst_d2
        chunk_overlap[c] = worst_ov


@njit(**FAST)
def run_steps(n_steps, pos, vel, omega, radius, mass, inertia, force, torque,
              pair_i, pair_j, pconst, row_ptr, col_ptr, col_pairs, flag, ht, hr, fout,
              wflag, wht, whr, fext, text, has_ext, params, pos_build, half_skin2,
              plo, phi, klo, khi, pair_ov, wall_ov, disp):
    """Advance up to ``n_steps`` steps; stop early when a particle has moved more than
    skin/2 since the last neighbour-list build.
    Returns (steps_done, max_overlap (m), rebuild_needed)."""
    worst = 0.0
    done = 0
    rebuild = False
    while done < n_steps:
        pair_forces(pos, vel, omega, radius, pair_i, pair_j, pconst, flag, ht, hr,
                    fout, params, plo, phi, pair_ov)
        particle_update(pos, vel, omega, radius, mass, inertia, force, torque,
                        row_ptr, col_ptr, col_pairs, flag, fout, wflag, wht, whr,
                        fext, text, has_ext, params, True, pos_build, klo, khi, disp, wall_ov)
        done += 1
        for c in range(pair_ov.size):
            if pair_ov[c] > worst:
                worst = pair_ov[c]
        for c in range(wall_ov.size):
            if wall_ov[c] > worst:
                worst = wall_ov[c]
        dmax = 0.0
        for c in range(disp.size):
            if disp[c] > dmax:
                dmax = disp[c]
        if not dmax <= half_skin2:
            rebuild = True
            break
    return done, worst, rebuild
