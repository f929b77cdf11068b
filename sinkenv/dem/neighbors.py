"""O(N) neighbour search: cell list -> Verlet half pair list (i < j) with a skin.

A pair (i, j) is listed when |x_i - x_j| < r_i + r_j + skin; the list stays valid
while no particle has moved more than skin/2 since it was built (the engine checks
this every step). Rows are stored CSR-style (``row_ptr``, ``pair_j``; ``pair_i``
repeated for the pair kernel) plus the transposed index (``col_ptr``, ``col_pairs``)
so every particle can gather its pair forces in a fixed order. Contact histories are
carried from the old list to the new one keyed by the particle pair.
All parallel loops run over fixed contiguous chunks and write disjoint memory.
"""
from __future__ import annotations

import numpy as np
from numba import njit, prange

#: Number of chunks each parallel loop is cut into (fixed, so results never depend on
#: the thread count; only max-reductions are combined across chunks).
N_CHUNKS = 64


def chunk_bounds(n: int, n_chunks: int = N_CHUNKS):
    """Contiguous [lo, hi) bounds splitting range(n) into ``n_chunks`` pieces."""
    edges = np.linspace(0, n, n_chunks + 1).round().astype(np.int64)
    return edges[:-1].copy(), edges[1:].copy()


@njit(cache=True)
def grid_for(pos, cell_min):
    """Cell grid over the particles' bounding box: (origin[3], inv_cell[3], dims[3]).

    Cells are at least ``cell_min`` wide; the total count is capped near 2N + 27 by
    widening the cells (keeps memory O(N) if a particle flies far away)."""
    n = pos.shape[0]
    lo = np.empty(3)
    hi = np.empty(3)
    for a in range(3):
        lo[a] = np.inf
        hi[a] = -np.inf
    for i in range(n):
        for a in range(3):
            x = pos[i, a]
            if x < lo[a]:
                lo[a] = x
            if x > hi[a]:
                hi[a] = x
    cell = cell_min
    dims = np.ones(3, dtype=np.int64)
    inv = np.empty(3)
    while True:
        total = 1
        for a in range(3):
            ext = hi[a] - lo[a]
            d = int(ext / cell)
            dims[a] = max(1, d)
            total *= dims[a]
        if total <= 2 * n + 27:
            break
        cell *= 1.25
    for a in range(3):
        ext = hi[a] - lo[a]
        inv[a] = dims[a] / ext if ext > 0 else 0.0
    return lo, inv, dims


@njit(cache=True)
def _cell_coord(x, origin, inv, dim):
    c = (x - origin) * inv
    if not c > 0.0:  # also catches NaN
        return 0
    k = int(c)
    return k if k < dim else dim - 1


@njit(cache=True)
def cell_keys(pos, origin, inv, dims):
    """Linear cell index of every particle, x fastest (used for spatial sorting)."""
    n = pos.shape[0]
    keys = np.empty(n, dtype=np.int64)
    for i in range(n):
        cx = _cell_coord(pos[i, 0], origin[0], inv[0], dims[0])
        cy = _cell_coord(pos[i, 1], origin[1], inv[1], dims[1])
        cz = _cell_coord(pos[i, 2], origin[2], inv[2], dims[2])
        keys[i] = (cz * dims[1] + cy) * dims[0] + cx
    return keys


@njit(cache=True)
def _bin(keys, ncell):
    """Counting sort of particle indices by cell: (cell_start[ncell+1], cell_items)."""
    n = keys.size
    start = np.zeros(ncell + 1, dtype=np.int64)
    for i in range(n):
        start[keys[i] + 1] += 1
    for c in range(ncell):
        start[c + 1] += start[c]
    fill = start[:-1].copy()
    items = np.empty(n, dtype=np.int64)
    for i in range(n):
        k = keys[i]
        items[fill[k]] = i
        fill[k] += 1
    return start, items


#: Pairs per particle reserved by the one-pass scan of :func:`build_pairs`; a chunk that
#: needs more falls back to a counting pass (any count stays correct).
PAIRS_PER_PARTICLE_GUESS = 16


@njit(parallel=True, cache=True)
def _scan_pairs(pos, radius, skin, keys, dims, start, items, spos, row_ptr, out_j, cap,
                lo_c, hi_c, overflow):
    """For every particle i, the j > i closer than r_i + r_j + skin, scanned over the
    27 neighbour cells in a fixed order; ``spos`` = (x, y, z, r) in cell order.

    One pass: chunk c writes its rows into ``out_j[cap * lo_c[c] ...]`` (``cap`` pairs
    per particle of the chunk reserved) and the row lengths into ``row_ptr[i + 1]``;
    ``overflow[c] = 1`` if the reservation was too small (then only counts are exact).
    With cap = 0 only the row lengths are computed."""
    nx, ny, nz = dims[0], dims[1], dims[2]
    for c in prange(lo_c.size):
        w = cap * lo_c[c]
        w_end = cap * hi_c[c]
        for i in range(lo_c[c], hi_c[c]):
            k = keys[i]
            cx = k % nx
            cy = (k // nx) % ny
            cz = k // (nx * ny)
            xi, yi, zi, ri = pos[i, 0], pos[i, 1], pos[i, 2], radius[i]
            m = 0
            for dz in range(-1, 2):
                z = cz + dz
                if z < 0 or z >= nz:
                    continue
                for dy in range(-1, 2):
                    y = cy + dy
                    if y < 0 or y >= ny:
                        continue
                    for dx in range(-1, 2):
                        x = cx + dx
                        if x < 0 or x >= nx:
                            continue
                        cell = (z * ny + y) * nx + x
                        for q in range(start[cell], start[cell + 1]):
                            j = items[q]
                            if j <= i:
                                continue
                            ddx = spos[q, 0] - xi
                            ddy = spos[q, 1] - yi
                            ddz = spos[q, 2] - zi
                            cut = ri + spos[q, 3] + skin
                            if ddx * ddx + ddy * ddy + ddz * ddz < cut * cut:
                                if w < w_end:
                                    out_j[w] = j
                                    w += 1
                                else:
                                    overflow[c] = 1
                                m += 1
            row_ptr[i + 1] = m


@njit(cache=True)
def build_pairs(pos, radius, skin, cell_min, max_pairs, lo_c, hi_c):
    """Half Verlet list. Returns (pair_i, pair_j, row_ptr) or a row_ptr with
    row_ptr[-1] = -1 (and empty pairs) if more than ``max_pairs`` pairs were found."""
    n = pos.shape[0]
    origin, inv, dims = grid_for(pos, cell_min)
    keys = cell_keys(pos, origin, inv, dims)
    start, items = _bin(keys, dims[0] * dims[1] * dims[2])
    spos = np.empty((n, 4))
    for q in range(n):
        i = items[q]
        spos[q, 0] = pos[i, 0]
        spos[q, 1] = pos[i, 1]
        spos[q, 2] = pos[i, 2]
        spos[q, 3] = radius[i]
    row_ptr = np.zeros(n + 1, dtype=np.int64)
    cap = PAIRS_PER_PARTICLE_GUESS
    buf = np.empty(cap * n, dtype=np.int32)
    overflow = np.zeros(lo_c.size, dtype=np.uint8)
    _scan_pairs(pos, radius, skin, keys, dims, start, items, spos, row_ptr, buf, cap,
                lo_c, hi_c, overflow)
    if overflow.any():  # rare (dense polydisperse packings): exact counts, then fill
        for i in range(n):
            row_ptr[i + 1] += row_ptr[i]
        cap = 0
        for i in range(n):
            cap = max(cap, row_ptr[i + 1] - row_ptr[i])
        buf = np.empty(max(cap * n, 1), dtype=np.int32)
        overflow[:] = 0
        _scan_pairs(pos, radius, skin, keys, dims, start, items, spos, row_ptr, buf, cap,
                    lo_c, hi_c, overflow)
    for i in range(n):
        row_ptr[i + 1] += row_ptr[i]
    npairs = row_ptr[n]
    if npairs > max_pairs:
        row_ptr[n] = -1
        return np.empty(0, dtype=np.int32), np.empty(0, dtype=np.int32), row_ptr
    pair_j = np.empty(npairs, dtype=np.int32)
    pair_i = np.empty(npairs, dtype=np.int32)
    for c in range(lo_c.size):
        src = cap * lo_c[c]
        for p in range(row_ptr[lo_c[c]], row_ptr[hi_c[c]]):
            pair_j[p] = buf[src]
            src += 1
    for i in range(n):
        for p in range(row_ptr[i], row_ptr[i + 1]):
            pair_i[p] = i
    return pair_i, pair_j, row_ptr


@njit(cache=True)
def transpose_pairs(n, pair_j):
    """For each particle j, the pairs where it is the second member, by increasing pair
    index: (col_ptr[n+1], col_pairs)."""
    col_ptr = np.zeros(n + 1, dtype=np.int64)
    for p in range(pair_j.size):
        col_ptr[pair_j[p] + 1] += 1
    for k in range(n):
        col_ptr[k + 1] += col_ptr[k]
    fill = col_ptr[:-1].copy()
    col_pairs = np.empty(pair_j.size, dtype=np.int32)
    for p in range(pair_j.size):
        j = pair_j[p]
        col_pairs[fill[j]] = p
        fill[j] += 1
    return col_ptr, col_pairs


@njit(parallel=True, cache=True)
def carry_history(old_i, old_j, old_flag, old_ht, old_hr, old_to_new, row_ptr, pair_j,
                  flag, ht, hr, lo_c, hi_c):
    """Copy each active old contact's histories to the new pair with the same particles
    (old indices mapped through ``old_to_new``). Each old pair maps to a distinct new
    pair, so the parallel writes never collide. Returns nothing; a contact not found in
    the new list (impossible while the skin criterion holds) is dropped."""
    for c in prange(lo_c.size):
        for p in range(lo_c[c], hi_c[c]):
            if old_flag[p] == 0:
                continue
            a = old_to_new[old_i[p]]
            b = old_to_new[old_j[p]]
            if a > b:
                a, b = b, a
            for q in range(row_ptr[a], row_ptr[a + 1]):
                if pair_j[q] == b:
                    flag[q] = 1
                    for d in range(3):
                        ht[q, d] = old_ht[p, d]
                        hr[q, d] = old_hr[p, d]
                    break
