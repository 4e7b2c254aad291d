"""Half-edge connectivity of welded uniform triangle grids (meshkit.bezier's uniform path).

Every patch is an r x r grid of cells over its (r + 1)^2 samples (sample (i, j) at i (r + 1) + j
of the patch's block); cell (i, j) holds the slot triangles T0 = (a, a + R, a + R + 1) and
T1 = (a, a + R + 1, a + 1) (R = r + 1, a = i R + j), slot corners 6 (i r + j) + 0..5 of the
patch's block. ``labels`` maps samples to welded vertices. The twins of slot corners inside a
patch are arithmetic; the caller supplies the twins it matched for the corners along the patch
sides (``fix_slot``, ``fix_twin``; -1 = boundary).
"""

import numpy as np
from numba import njit


@njit(cache=True)
def grid_slot_twin(r, c, i, j):
    """Arithmetic twin (patch-local slot corner) of corner c of cell (i, j); -1 across a side."""
    if c == 0:
        return 6 * (i * r + j - 1) + 4 if j > 0 else -1
    if c == 1:
        return 6 * ((i + 1) * r + j) + 5 if i < r - 1 else -1
    if c == 2:
        return 6 * (i * r + j) + 3
    if c == 3:
        return 6 * (i * r + j) + 2
    if c == 4:
        return 6 * (i * r + j + 1) + 0 if j < r - 1 else -1
    return 6 * ((i - 1) * r + j) + 1 if i > 0 else -1


@njit(cache=True)
def grid_corners(labels, n_patches, r, tri_ok, fix_slot, fix_twin, reverse,
                 newc, twin, tail, sample, face_patch, corner_he):
    """Corners of the kept slot triangles (``tri_ok``) and their numbering.

    Writes, per output corner (face after face, three each): ``twin`` (output corner or -1),
    ``tail`` (welded vertex), ``sample`` (patch-local grid sample), and ``corner_he`` (its
    halfedge, numbered like ``meshkit._kernels.build.assemble`` numbers the same face list:
    edges in order of their first corner); per face ``face_patch``. ``newc`` is scratch (one
    entry per slot corner). With ``reverse`` each triangle's corners are reversed (output
    corner m is slot corner 2 - m's vertex). Returns the number of edges.
    """
    R = r + 1
    g = R * R
    nc_patch = 6 * r * r
    ns = n_patches * nc_patch
    nt = ns // 3
    # grid offsets of the vertex of each slot corner; the slot corner whose vertex a reversed
    # output corner starts from; the output position of a reversed slot corner
    di = np.array([0, 1, 1, 0, 1, 0])
    dj = np.array([0, 0, 1, 0, 1, 1])
    rev_c = np.array([1, 2, 0, 4, 5, 3])
    rev_m = np.array([1, 0, 2])
    nf = 0
    for t in range(nt):
        if tri_ok[t]:
            for m in range(3):
                newc[3 * t + m] = 3 * nf + (rev_m[m] if reverse else m)
            nf += 1
        else:
            for m in range(3):
                newc[3 * t + m] = -1
    for p in range(n_patches):
        base = p * nc_patch
        for i in range(r):
            for j in range(r):
                for c in range(6):
                    n = newc[base + 6 * (i * r + j) + c]
                    if n < 0:
                        continue
                    tw = grid_slot_twin(r, c, i, j)
                    twin[n] = newc[base + tw] if tw >= 0 else -1
                    cc = rev_c[c] if reverse else c
                    q = (i + di[cc]) * R + j + dj[cc]
                    tail[n] = labels[p * g + q]
                    sample[n] = q
                    if c == 0 or c == 3:
                        face_patch[n // 3] = p
    for k in range(fix_slot.size):
        t = fix_twin[k]
        twin[newc[fix_slot[k]]] = newc[t] if t >= 0 else -1
    e = 0
    for n in range(3 * nf):
        t = twin[n]
        if t == -1:
            corner_he[n] = 2 * e
            e += 1
        elif n < t:
            corner_he[n] = 2 * e
            corner_he[t] = 2 * e + 1
            e += 1
    return e


@njit(cache=True)
def grid_assemble(tail, sample, twin, corner_he, r, he_next, he_prev, he_tail, he_face, v_he,
                  f_he, uv):
    """Write the half-edge arrays of the triangles from :func:`grid_corners` (as
    ``meshkit._kernels.build.assemble`` does), and ``uv`` ((n_halfedges, 2)): the grid
    parameters (i / r, j / r) of each face corner, zero on boundary halfedges. ``v_he`` comes
    in filled with -1.

    Returns 0, or the number of vertices with more than one outgoing boundary halfedge (the
    arrays are then incomplete).
    """
    R = r + 1
    nc = tail.size
    grid_u = np.empty(R * R, np.float64)
    grid_v = np.empty(R * R, np.float64)
    for q in range(R * R):
        grid_u[q] = (q // R) / r
        grid_v[q] = (q % R) / r
    n_unpaired = 0
    for f in range(nc // 3):
        a = 3 * f
        h0 = corner_he[a]
        h1 = corner_he[a + 1]
        h2 = corner_he[a + 2]
        f_he[f] = h0
        he_tail[h0] = tail[a]
        he_tail[h1] = tail[a + 1]
        he_tail[h2] = tail[a + 2]
        he_face[h0] = f
        he_face[h1] = f
        he_face[h2] = f
        he_next[h0] = h1
        he_next[h1] = h2
        he_next[h2] = h0
        he_prev[h0] = h2
        he_prev[h1] = h0
        he_prev[h2] = h1
        v_he[tail[a]] = h0
        v_he[tail[a + 1]] = h1
        v_he[tail[a + 2]] = h2
        for k in range(3):
            h = corner_he[a + k]
            q = sample[a + k]
            uv[h, 0] = grid_u[q]
            uv[h, 1] = grid_v[q]
            if twin[a + k] == -1:
                n_unpaired += 1
    if n_unpaired == 0:
        return 0
    n_bnd = np.zeros(v_he.size, np.int32)
    for n in range(nc):
        if twin[n] == -1:
            bh = corner_he[n] ^ 1
            t = tail[n + 1] if n % 3 != 2 else tail[n - 2]
            he_tail[bh] = t
            he_face[bh] = -1
            uv[bh, 0] = 0.0
            uv[bh, 1] = 0.0
            v_he[t] = bh
            n_bnd[t] += 1
    status = 0
    for v in range(v_he.size):
        if n_bnd[v] > 1:
            status += 1
    if status:
        return status
    for n in range(nc):
        if twin[n] == -1:
            bh = corner_he[n] ^ 1
            nb = v_he[tail[n]]
            he_next[bh] = nb
            he_prev[nb] = bh
    return 0
