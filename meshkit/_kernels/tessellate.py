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


@njit(cache=True)
def grid_side_corners(labels, n_patches, r, n_vertices, tri_ok):
    """Drop the degenerate slot triangles; list the kept corners of the side cells.

    Only the cells along the patch sides (i or j = 0 or r - 1) can hold a repeated label (the
    inner samples are unique), so only their triangles are tested; ``tri_ok`` (one flag per
    slot triangle, coming in all True) gets False for those with a repeated label.

    Returns
    -------
    K, tl, hl, key, arith : int64 arrays
        The kept side-cell slot corners, their tail and head labels, the key of their
        undirected edge, their arithmetic twin (-1 across a side).
    special : bool array
        The arithmetic twin is across a side or was dropped.
    """
    R = r + 1
    g = R * R
    nc_patch = 6 * r * r
    di = np.array([0, 1, 1, 0, 1, 0])
    dj = np.array([0, 0, 1, 0, 1, 1])
    n_side = 4 * r - 4 if r > 1 else 1
    K = np.empty(n_patches * n_side * 6, np.int64)
    tl = np.empty(K.size, np.int64)
    hl = np.empty(K.size, np.int64)
    nk = 0
    lab = np.empty(3, np.int64)
    for p in range(n_patches):
        for i in range(r):
            for j in range(r):
                if not (i == 0 or i == r - 1 or j == 0 or j == r - 1):
                    continue
                for h in range(2):
                    for m in range(3):
                        c = 3 * h + m
                        lab[m] = labels[p * g + (i + di[c]) * R + j + dj[c]]
                    s0 = p * nc_patch + 6 * (i * r + j) + 3 * h
                    if lab[0] == lab[1] or lab[1] == lab[2] or lab[2] == lab[0]:
                        tri_ok[s0 // 3] = False
                        continue
                    for m in range(3):
                        K[nk] = s0 + m
                        tl[nk] = lab[m]
                        hl[nk] = lab[(m + 1) % 3]
                        nk += 1
    key = np.empty(nk, np.int64)
    for k in range(nk):
        key[k] = min(tl[k], hl[k]) * n_vertices + max(tl[k], hl[k])
    arith = np.empty(nk, np.int64)
    special = np.empty(nk, np.bool_)
    for k in range(nk):
        s = K[k]
        base = s - s % nc_patch
        loc = s % nc_patch
        cell = loc // 6
        tw = grid_slot_twin(r, loc % 6, cell // r, cell % r)
        arith[k] = base + tw if tw >= 0 else -1
        special[k] = tw < 0 or not tri_ok[(base + tw) // 3]
    return K[:nk], tl[:nk], hl[:nk], key, arith, special


@njit(cache=True)
def grid_side_match(r, K, tl, hl, key, arith, special, order):
    """Group the corners from :func:`grid_side_corners` by edge (``order`` sorts ``key``).

    A corner alone is a boundary edge (special) or an edge towards the inner cells (its
    arithmetic twin is kept and outside the side cells); two corners are an edge used once in
    each direction, paired here when their arithmetic twins are not.

    Returns
    -------
    status : int
        0, or 1 when some edge is used by more than two faces, twice in one direction, or
        otherwise not as the arithmetic pairing says (the caller falls back to from_faces).
    fix_slot, fix_twin : int64 arrays
        Corners whose twin differs from the arithmetic one, and that twin (-1: boundary).
    """
    nc_patch = 6 * r * r
    nk = K.size
    fix_slot = np.empty(nk, np.int64)
    fix_twin = np.empty(nk, np.int64)
    nfix = 0
    a = 0
    while a < nk:
        b = a + 1
        while b < nk and key[order[b]] == key[order[a]]:
            b += 1
        if b - a > 2:
            return 1, fix_slot[:0], fix_twin[:0]
        x = order[a]
        if b - a == 1:
            if special[x]:
                fix_slot[nfix] = K[x]
                fix_twin[nfix] = -1
                nfix += 1
            else:
                t = arith[x] % nc_patch // 6
                ti = t // r
                tj = t % r
                if ti == 0 or ti == r - 1 or tj == 0 or tj == r - 1:
                    return 1, fix_slot[:0], fix_twin[:0]
        else:
            y = order[a + 1]
            if tl[x] != hl[y] or special[x] != special[y]:
                return 1, fix_slot[:0], fix_twin[:0]
            if special[x]:
                fix_slot[nfix] = K[x]
                fix_twin[nfix] = K[y]
                fix_slot[nfix + 1] = K[y]
                fix_twin[nfix + 1] = K[x]
                nfix += 2
            elif arith[x] != K[y]:
                return 1, fix_slot[:0], fix_twin[:0]
        a = b
    return 0, fix_slot[:nfix].copy(), fix_twin[:nfix].copy()
