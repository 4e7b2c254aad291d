"""Ear-clipping triangulation of polygons, many at once.

Polygons come in CSR form (``offsets``, ``corner_vertex``) over one position array. Each polygon
is projected onto the plane of its Newell normal and clipped ear by ear, always taking the ear
with the shortest diagonal (a binary heap keyed by diagonal length, stale entries skipped by a
per-corner stamp). Only reflex corners can lie inside an ear, and corners only ever turn from
reflex to convex while clipping, so the ear test looks at the reflex corners alone, found through
a uniform grid over the polygon (about one cell per corner). A convex k-gon therefore costs
O(k log k); a polygon whose reflex corners are spread out costs about the same.
"""

import numpy as np
from numba import njit


@njit(inline="always")
def _cross(ax, ay, bx, by, cx, cy):
    return (bx - ax) * (cy - ay) - (by - ay) * (cx - ax)


@njit(inline="always")
def _heap_push(hkey, hval, hstamp, n, key, val, stamp):
    i = n
    hkey[i] = key
    hval[i] = val
    hstamp[i] = stamp
    while i > 0:
        parent = (i - 1) >> 1
        if hkey[parent] <= hkey[i]:
            break
        hkey[parent], hkey[i] = hkey[i], hkey[parent]
        hval[parent], hval[i] = hval[i], hval[parent]
        hstamp[parent], hstamp[i] = hstamp[i], hstamp[parent]
        i = parent
    return n + 1


@njit(inline="always")
def _heap_pop(hkey, hval, hstamp, n):
    n -= 1
    hkey[0] = hkey[n]
    hval[0] = hval[n]
    hstamp[0] = hstamp[n]
    i = 0
    while True:
        left = 2 * i + 1
        if left >= n:
            break
        c = left
        if left + 1 < n and hkey[left + 1] < hkey[left]:
            c = left + 1
        if hkey[i] <= hkey[c]:
            break
        hkey[c], hkey[i] = hkey[i], hkey[c]
        hval[c], hval[i] = hval[i], hval[c]
        hstamp[c], hstamp[i] = hstamp[i], hstamp[c]
        i = c
    return n


@njit(cache=True)
def _is_ear(i, prv, nxt, qx, qy, reflex, cell_start, cell_items, x0, y0, inv_cell, g):
    a = prv[i]
    b = nxt[i]
    ax, ay = qx[a], qy[a]
    ix, iy = qx[i], qy[i]
    bx, by = qx[b], qy[b]
    if _cross(ax, ay, ix, iy, bx, by) <= 0.0:
        return False
    lo_x = min(ax, min(ix, bx))
    hi_x = max(ax, max(ix, bx))
    lo_y = min(ay, min(iy, by))
    hi_y = max(ay, max(iy, by))
    c0 = min(g - 1, max(0, int((lo_x - x0) * inv_cell)))
    c1 = min(g - 1, max(0, int((hi_x - x0) * inv_cell)))
    r0 = min(g - 1, max(0, int((lo_y - y0) * inv_cell)))
    r1 = min(g - 1, max(0, int((hi_y - y0) * inv_cell)))
    for r in range(r0, r1 + 1):
        for c in range(c0, c1 + 1):
            cell = r * g + c
            for k in range(cell_start[cell], cell_start[cell + 1]):
                o = cell_items[k]
                if not reflex[o] or o == a or o == i or o == b:
                    continue
                ox, oy = qx[o], qy[o]
                if ox < lo_x or ox > hi_x or oy < lo_y or oy > hi_y:
                    continue
                if (_cross(ax, ay, ix, iy, ox, oy) >= 0.0 and _cross(ix, iy, bx, by, ox, oy) >= 0.0
                        and _cross(bx, by, ax, ay, ox, oy) >= 0.0):
                    return False
    return True


@njit(cache=True)
def _clip_one(p, out, base):
    """Triangulate one polygon p (k, 3); write k - 2 local corner triples to out[base:]."""
    k = p.shape[0]
    # Newell normal and an orthonormal basis (u, w) of its plane, (u, w, n) right-handed
    nx = 0.0
    ny = 0.0
    nz = 0.0
    for i in range(k):
        j = (i + 1) % k
        nx += (p[i, 1] - p[j, 1]) * (p[i, 2] + p[j, 2])
        ny += (p[i, 2] - p[j, 2]) * (p[i, 0] + p[j, 0])
        nz += (p[i, 0] - p[j, 0]) * (p[i, 1] + p[j, 1])
    nn = np.sqrt(nx * nx + ny * ny + nz * nz)
    if not nn > 0.0:
        nx, ny, nz = 0.0, 0.0, 1.0
    else:
        nx, ny, nz = nx / nn, ny / nn, nz / nn
    if abs(nx) < 0.9:
        ex, ey, ez = 1.0, 0.0, 0.0
    else:
        ex, ey, ez = 0.0, 1.0, 0.0
    ux, uy, uz = ny * ez - nz * ey, nz * ex - nx * ez, nx * ey - ny * ex
    un = np.sqrt(ux * ux + uy * uy + uz * uz)
    ux, uy, uz = ux / un, uy / un, uz / un
    wx, wy, wz = ny * uz - nz * uy, nz * ux - nx * uz, nx * uy - ny * ux
    qx = np.empty(k)
    qy = np.empty(k)
    for i in range(k):
        qx[i] = p[i, 0] * ux + p[i, 1] * uy + p[i, 2] * uz
        qy[i] = p[i, 0] * wx + p[i, 1] * wy + p[i, 2] * wz
    prv = np.empty(k, np.int64)
    nxt = np.empty(k, np.int64)
    for i in range(k):
        prv[i] = i - 1 if i > 0 else k - 1
        nxt[i] = i + 1 if i < k - 1 else 0
    reflex = np.zeros(k, np.bool_)
    n_reflex = 0
    for i in range(k):
        a = prv[i]
        b = nxt[i]
        if _cross(qx[a], qy[a], qx[i], qy[i], qx[b], qy[b]) <= 0.0:
            reflex[i] = True
            n_reflex += 1
    # grid of the reflex corners
    x0 = qx.min()
    y0 = qy.min()
    span = max(qx.max() - x0, qy.max() - y0)
    g = max(1, int(np.sqrt(max(n_reflex, 1))))
    inv_cell = g / span if span > 0.0 and np.isfinite(span) else 0.0
    cell_start = np.zeros(g * g + 1, np.int64)
    cell_of = np.empty(k, np.int64)
    for i in range(k):
        if reflex[i]:
            c = min(g - 1, max(0, int((qx[i] - x0) * inv_cell)))
            r = min(g - 1, max(0, int((qy[i] - y0) * inv_cell)))
            cell_of[i] = r * g + c
            cell_start[r * g + c + 1] += 1
    for c in range(g * g):
        cell_start[c + 1] += cell_start[c]
    fill = cell_start[:-1].copy()
    cell_items = np.empty(max(n_reflex, 1), np.int64)
    for i in range(k):
        if reflex[i]:
            cell_items[fill[cell_of[i]]] = i
            fill[cell_of[i]] += 1
    # heap of ears by squared 3D diagonal length
    cap = 3 * k + 3
    hkey = np.empty(cap)
    hval = np.empty(cap, np.int64)
    hstamp = np.empty(cap, np.int64)
    stamp = np.zeros(k, np.int64)
    alive = np.ones(k, np.bool_)
    nh = 0
    for i in range(k):
        if _is_ear(i, prv, nxt, qx, qy, reflex, cell_start, cell_items, x0, y0, inv_cell, g):
            a = prv[i]
            b = nxt[i]
            d = (p[a, 0] - p[b, 0]) ** 2 + (p[a, 1] - p[b, 1]) ** 2 + (p[a, 2] - p[b, 2]) ** 2
            nh = _heap_push(hkey, hval, hstamp, nh, d, i, 0)
    remaining = k
    t = base
    last = 0   # a live corner: the neighbour of the latest cut
    n_forced = 0
    while remaining > 3:
        i = -1
        while nh > 0:
            cand = hval[0]
            st = hstamp[0]
            nh = _heap_pop(hkey, hval, hstamp, nh)
            if alive[cand] and st == stamp[cand]:
                i = cand
                break
        if i < 0:
            # no ear left (self-overlapping or degenerate projection): cut at any corner so the
            # loop always ends; the topology stays a valid fan of the polygon
            i = last
            n_forced += 1
        a = prv[i]
        b = nxt[i]
        out[t, 0] = a
        out[t, 1] = i
        out[t, 2] = b
        t += 1
        alive[i] = False
        nxt[a] = b
        prv[b] = a
        remaining -= 1
        last = b
        for v in (a, b):
            stamp[v] += 1
            if reflex[v]:
                pa = prv[v]
                pb = nxt[v]
                if _cross(qx[pa], qy[pa], qx[v], qy[v], qx[pb], qy[pb]) > 0.0:
                    reflex[v] = False
            if _is_ear(v, prv, nxt, qx, qy, reflex, cell_start, cell_items, x0, y0, inv_cell, g):
                pa = prv[v]
                pb = nxt[v]
                d = ((p[pa, 0] - p[pb, 0]) ** 2 + (p[pa, 1] - p[pb, 1]) ** 2
                     + (p[pa, 2] - p[pb, 2]) ** 2)
                if nh >= cap:   # compact: drop stale entries
                    m = 0
                    for e in range(nh):
                        if alive[hval[e]] and hstamp[e] == stamp[hval[e]]:
                            hkey[m] = hkey[e]
                            hval[m] = hval[e]
                            hstamp[m] = hstamp[e]
                            m += 1
                    nh = 0
                    for e in range(m):
                        nh = _heap_push(hkey, hval, hstamp, nh, hkey[e], hval[e], hstamp[e])
                nh = _heap_push(hkey, hval, hstamp, nh, d, v, stamp[v])
    # the last triangle
    a = prv[last]
    b = nxt[last]
    out[t, 0] = a
    out[t, 1] = last
    out[t, 2] = b
    return n_forced


@njit(cache=True)
def ear_clip_polygons(positions, corner_vertex, offsets, out):
    """Triangulate polygons given in CSR form.

    Parameters
    ----------
    positions : (n_vertices, 3) float64
    corner_vertex : (n_corners,) int
        Vertex of each corner, polygon after polygon.
    offsets : (n_polygons + 1,) int64
    out : (n_corners - 2 * n_polygons, 3) int64
        Filled with local corner indices (0..k-1 within each polygon), k - 2 rows per polygon,
        polygon after polygon.

    Returns
    -------
    int
        Number of cuts made without a valid ear (degenerate or self-overlapping polygons).
    """
    n_forced = 0
    base = 0
    for f in range(offsets.size - 1):
        a = offsets[f]
        b = offsets[f + 1]
        k = b - a
        p = np.empty((k, 3))
        for i in range(k):
            v = corner_vertex[a + i]
            p[i, 0] = positions[v, 0]
            p[i, 1] = positions[v, 1]
            p[i, 2] = positions[v, 2]
        n_forced += _clip_one(p, out, base)
        base += k - 2
    return n_forced
