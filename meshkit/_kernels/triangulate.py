"""Ear-clipping triangulation of polygons, many at once.

Polygons come in CSR form (``offsets``, ``corner_vertex``) over one position array. Each polygon
is projected onto the plane of its Newell normal and clipped ear by ear, always taking the ear
with the shortest diagonal (a binary heap keyed by diagonal length, stale entries skipped by a
per-corner stamp). Only reflex corners can lie inside an ear, and corners only ever turn from
reflex to convex while clipping, so the ear test looks at the reflex corners alone, found through
a uniform grid over the reflex corners' bounding box (about one cell per reflex corner, of the
box's aspect, rows along its longer side); each row is scanned only over the ear's extent in it,
so a comb (many aligned reflex corners) costs O(1) per ear test too. A convex k-gon therefore costs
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


@njit(inline="always")
def _cell(x, x0, inv, g):
    """Cell index of coordinate x, clamped to 0..g-1 (computed in float first: no overflow)."""
    f = (x - x0) * inv
    if f <= 0.0:
        return 0
    if f >= g - 1:
        return g - 1
    return int(f)


@njit(inline="always")
def _band_x(ax, ay, ix, iy, bx, by, ya, yb):
    """x-extent of triangle (a, i, b) inside the horizontal band ya <= y <= yb (lo > hi if empty)."""
    lo = np.inf
    hi = -np.inf
    for (px, py) in ((ax, ay), (ix, iy), (bx, by)):
        if ya <= py <= yb:
            lo = min(lo, px)
            hi = max(hi, px)
    for (px, py, qx, qy) in ((ax, ay, ix, iy), (ix, iy, bx, by), (bx, by, ax, ay)):
        if py != qy:
            for yl in (ya, yb):
                if (py - yl) * (qy - yl) <= 0.0:
                    x = px + (yl - py) * (qx - px) / (qy - py)
                    lo = min(lo, x)
                    hi = max(hi, x)
    return lo, hi


@njit(cache=True)
def _is_ear(i, prv, nxt, qx, qy, reflex, cell_start, cell_items, grid, gx, gy, stats):
    """Whether corner i is an ear: convex, and no live reflex corner in its triangle.

    The grid covers the reflex corners' bounding box (``grid`` = x0, y0, x1, y1, inv_cx,
    inv_cy, cy); each row of cells is scanned only over the triangle's x-extent inside that row,
    so a thin triangle along a row of reflex corners visits O(1) cells, not its bounding box.
    ``stats`` counts ear tests, cells visited and reflex corners looked at.
    """
    a = prv[i]
    b = nxt[i]
    ax, ay = qx[a], qy[a]
    ix, iy = qx[i], qy[i]
    bx, by = qx[b], qy[b]
    if _cross(ax, ay, ix, iy, bx, by) <= 0.0:
        return False
    stats[0] += 1
    lo_x = min(ax, min(ix, bx))
    hi_x = max(ax, max(ix, bx))
    lo_y = min(ay, min(iy, by))
    hi_y = max(ay, max(iy, by))
    x0, y0, x1, y1, inv_cx, inv_cy, cy = grid[0], grid[1], grid[2], grid[3], grid[4], grid[5], grid[6]
    if hi_x < x0 or lo_x > x1 or hi_y < y0 or lo_y > y1:
        return True
    r0 = _cell(lo_y, y0, inv_cy, gy)
    r1 = _cell(hi_y, y0, inv_cy, gy)
    for r in range(r0, r1 + 1):
        # the row's y-range, widened by 1% of a cell against rounding of the cell index
        ya = max(lo_y, max(y0, y0 + (r - 0.01) * cy))
        yb = min(hi_y, min(y1, y0 + (r + 1.01) * cy))
        if r == gy - 1:
            yb = min(hi_y, y1)
        if r == 0:
            ya = max(lo_y, y0)
        if ya > yb:
            continue
        bl, bh = _band_x(ax, ay, ix, iy, bx, by, ya, yb)
        if bl > bh:
            continue
        c0 = max(0, _cell(max(bl, lo_x), x0, inv_cx, gx) - 1)
        c1 = min(gx - 1, _cell(min(bh, hi_x), x0, inv_cx, gx) + 1)
        for c in range(c0, c1 + 1):
            cell = r * gx + c
            stats[1] += 1
            for k in range(cell_start[cell], cell_start[cell + 1]):
                o = cell_items[k]
                stats[2] += 1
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
def _clip_one(p, out, base, stats):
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
    # grid over the reflex corners' bounding box, gx * gy ~ n_reflex cells of its aspect
    rx0 = np.inf
    ry0 = np.inf
    rx1 = -np.inf
    ry1 = -np.inf
    for i in range(k):
        if reflex[i]:
            rx0 = min(rx0, qx[i])
            rx1 = max(rx1, qx[i])
            ry0 = min(ry0, qy[i])
            ry1 = max(ry1, qy[i])
    if n_reflex > 0 and ry1 - ry0 > rx1 - rx0:
        # rotate by 90 degrees (orientation kept) so the grid rows run along the longer side:
        # the ear test scans each row over the triangle's extent in it
        for i in range(k):
            tmp = qx[i]
            qx[i] = -qy[i]
            qy[i] = tmp
        rx0, rx1, ry0, ry1 = -ry1, -ry0, rx0, rx1
    wx = rx1 - rx0 if n_reflex > 0 else 0.0
    wy = ry1 - ry0 if n_reflex > 0 else 0.0
    nr = max(n_reflex, 1)
    if not (wx > 0.0 and np.isfinite(wx)):
        wx = 0.0
    if not (wy > 0.0 and np.isfinite(wy)):
        wy = 0.0
    if wx > 0.0 and wy > 0.0:
        gx = int(min(float(nr), max(1.0, np.sqrt(nr * wx / wy))))
        gy = int(min(float(nr), max(1.0, np.sqrt(nr * wy / wx))))
    elif wx > 0.0:
        gx, gy = nr, 1
    elif wy > 0.0:
        gx, gy = 1, nr
    else:
        gx, gy = 1, 1
    while gx * gy > 2 * nr:   # rounding of the aspect: keep about one cell per reflex corner
        if gx > gy:
            gx -= 1
        else:
            gy -= 1
    grid = np.zeros(7)
    if n_reflex > 0:
        grid[0], grid[1], grid[2], grid[3] = rx0, ry0, rx1, ry1
    grid[4] = gx / wx if wx > 0.0 else 0.0
    grid[5] = gy / wy if wy > 0.0 else 0.0
    grid[6] = wy / gy
    cell_start = np.zeros(gx * gy + 1, np.int64)
    cell_of = np.empty(k, np.int64)
    for i in range(k):
        if reflex[i]:
            c = _cell(qx[i], grid[0], grid[4], gx)
            r = _cell(qy[i], grid[1], grid[5], gy)
            cell_of[i] = r * gx + c
            cell_start[r * gx + c + 1] += 1
    for c in range(gx * gy):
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
        if _is_ear(i, prv, nxt, qx, qy, reflex, cell_start, cell_items, grid, gx, gy, stats):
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
            if _is_ear(v, prv, nxt, qx, qy, reflex, cell_start, cell_items, grid, gx, gy, stats):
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
def ear_clip_polygons(positions, corner_vertex, offsets, out, stats):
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
    stats : (3,) int64
        Incremented by the work done: ear tests, grid cells visited, reflex corners looked at
        (a scaling check; pass ``np.zeros(3, np.int64)`` and ignore it otherwise).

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
        n_forced += _clip_one(p, out, base, stats)
        base += k - 2
    return n_forced
