"""Triangle rasterization kernels: a z-buffer at image resolution (which triangle owns each
pixel) and a coverage count of triangles in a square texture grid.

Pixels are sampled at their centres: pixel (row i, column j) of a ``width x height`` grid has its
centre at ``x = j + 0.5``, ``y = i + 0.5`` in the coordinates the caller passes. Triangles are
given as three vertex rows into coordinate arrays.
"""

import numpy as np
from numba import njit


@njit(inline="always")
def _owns_edge(dx, dy):
    # tie rule for pixel centres exactly on an edge: of the two opposite directions of a shared
    # edge exactly one owns it, so adjacent triangles never both cover such a pixel
    return dy > 0.0 or (dy == 0.0 and dx < 0.0)


# _pixel_test results
_OUTSIDE = 0      # the centre is outside the triangle
_COVERED = 1      # inside, or on an edge the triangle owns
_NOT_OWNED = 2    # on an edge the neighbouring triangle owns


@njit(inline="always")
def _pixel_box(ax, ay, bx, by, cx, cy, width, height):
    """Rows i0..i1 and columns j0..j1 of the pixel centres a triangle can cover."""
    j0 = max(int(np.floor(min(ax, bx, cx) - 0.5)), 0)
    j1 = min(int(np.ceil(max(ax, bx, cx) - 0.5)), width - 1)
    i0 = max(int(np.floor(min(ay, by, cy) - 0.5)), 0)
    i1 = min(int(np.ceil(max(ay, by, cy) - 0.5)), height - 1)
    return i0, i1, j0, j1


@njit(inline="always")
def _pixel_test(ax, ay, bx, by, cx, cy, px, py):
    """Where the centre (px, py) lies against the triangle a, b, c (positive orientation in
    these coordinates): (_OUTSIDE | _COVERED | _NOT_OWNED, and its edge functions w0, w1, w2,
    twice the areas of the sub-triangles opposite a, b, c)."""
    w0 = (cx - bx) * (py - by) - (cy - by) * (px - bx)
    w1 = (ax - cx) * (py - cy) - (ay - cy) * (px - cx)
    w2 = (bx - ax) * (py - ay) - (by - ay) * (px - ax)
    if w0 < 0.0 or w1 < 0.0 or w2 < 0.0:
        return _OUTSIDE, w0, w1, w2
    if ((w0 == 0.0 and not _owns_edge(cx - bx, cy - by))
            or (w1 == 0.0 and not _owns_edge(ax - cx, ay - cy))
            or (w2 == 0.0 and not _owns_edge(bx - ax, by - ay))):
        return _NOT_OWNED, w0, w1, w2
    return _COVERED, w0, w1, w2


@njit(cache=True)
def zbuffer(x, y, depth, inside, tris, skip, width, height, owner, zbuf, front):
    """Cull and z-buffer triangles: the nearest front-facing triangle per pixel centre.

    x, y : (n_points,) float64 pixel coordinates (x right, y down); depth : (n_points,) float64,
    affine in screen space (smaller is nearer); inside : (n_points,) bool, the point lies
    between the near and far planes; tris : (3, n_tris) int64, corner k of triangle t is point
    ``tris[k, t]``; skip : (n_tris,) bool, triangles not to draw. A triangle is drawn when its
    three points are inside and it is counter-clockwise on screen (negative signed area in
    these y-down coordinates); ``front`` ((n_tris,) bool output) says which were. owner :
    (height * width,) int32 output, -1 where no triangle covers the pixel; zbuf :
    (height * width,) float64 scratch. Returns the number of covered pixels.
    """
    npix = width * height
    for p in range(npix):
        owner[p] = -1
        zbuf[p] = np.inf
    for t in range(tris.shape[1]):
        front[t] = False
        if skip[t]:
            continue
        a = tris[0, t]
        b = tris[1, t]
        c = tris[2, t]
        if not (inside[a] and inside[b] and inside[c]):
            continue
        ax, ay, az = x[a], y[a], depth[a]
        bx, by, bz = x[b], y[b], depth[b]
        cx, cy, cz = x[c], y[c], depth[c]
        area = (bx - ax) * (cy - ay) - (by - ay) * (cx - ax)
        if not area < 0.0:         # back-facing, edge-on or not finite
            continue
        front[t] = True
        bx, by, bz, cx, cy, cz = cx, cy, cz, bx, by, bz
        area = -area
        i0, i1, j0, j1 = _pixel_box(ax, ay, bx, by, cx, cy, width, height)
        inv = 1.0 / area
        for i in range(i0, i1 + 1):
            py = i + 0.5
            entered = False
            for j in range(j0, j1 + 1):
                px = j + 0.5
                state, w0, w1, w2 = _pixel_test(ax, ay, bx, by, cx, cy, px, py)
                if state == _OUTSIDE:
                    if entered:     # a triangle is convex: its row span has ended
                        break
                    continue
                entered = True
                if state == _NOT_OWNED:
                    continue
                z = (w0 * az + w1 * bz + w2 * cz) * inv
                p = i * width + j
                if z < zbuf[p]:
                    zbuf[p] = z
                    owner[p] = t
    n = 0
    for p in range(npix):
        if owner[p] >= 0:
            n += 1
    return n


@njit(cache=True)
def coverage(u, v, label, resolution, count, first, other):
    """Count the triangles over each pixel centre of a ``resolution``-square grid on the unit
    UV square (row 0 at v = 1).

    u, v : (3, n_tris) float64 corner texture coordinates; label : (n_tris,) int64 (the UV
    island of each triangle, < 0 to skip it). Outputs, (resolution ** 2,) int32 each: count
    (how many triangles cover the pixel), first (the label of the first one, -1 if none), other
    (the first label different from ``first`` seen there, -1 if none).
    """
    width = resolution
    height = resolution
    r = float(resolution)
    for p in range(width * height):
        count[p] = 0
        first[p] = -1
        other[p] = -1
    for t in range(u.shape[1]):
        if label[t] < 0:
            continue
        ax, ay = u[0, t] * r, (1.0 - v[0, t]) * r
        bx, by = u[1, t] * r, (1.0 - v[1, t]) * r
        cx, cy = u[2, t] * r, (1.0 - v[2, t]) * r
        area = (bx - ax) * (cy - ay) - (by - ay) * (cx - ax)
        if area == 0.0 or not np.isfinite(area):
            continue
        if area < 0.0:
            bx, by, cx, cy = cx, cy, bx, by
        i0, i1, j0, j1 = _pixel_box(ax, ay, bx, by, cx, cy, width, height)
        lab = label[t]
        for i in range(i0, i1 + 1):
            py = i + 0.5
            entered = False
            for j in range(j0, j1 + 1):
                px = j + 0.5
                state, w0, w1, w2 = _pixel_test(ax, ay, bx, by, cx, cy, px, py)
                if state == _OUTSIDE:
                    if entered:     # a triangle is convex: its row span has ended
                        break
                    continue
                entered = True
                if state == _NOT_OWNED:
                    continue
                p = i * width + j
                count[p] += 1
                if first[p] < 0:
                    first[p] = lab
                elif other[p] < 0 and lab != first[p]:
                    other[p] = lab


@njit(cache=True)
def owner_stats(owner, width, count, sum_x, sum_y):
    """Per triangle: how many pixels it owns and the sums of their centres' x and y.

    owner : (height * width,) int32 from :func:`zbuffer`; count (int64), sum_x, sum_y
    (float64) : (n_tris,) outputs.
    """
    for t in range(count.size):
        count[t] = 0
        sum_x[t] = 0.0
        sum_y[t] = 0.0
    for p in range(owner.size):
        t = owner[p]
        if t >= 0:
            count[t] += 1
            sum_x[t] += (p % width) + 0.5
            sum_y[t] += (p // width) + 0.5
