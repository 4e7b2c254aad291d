"""Triangle geometry over a (n, 3) float64 position array: cross products and normals, angles,
squared edge lengths and triangle quality. Inline helpers (``@njit(inline="always")``), so they
compile into the kernels that use them.
"""

import numpy as np
from numba import njit


@njit(inline="always")
def cross_at(positions, i, j, k, out):
    """Unnormalized normal (p_j - p_i) x (p_k - p_i) into out[0:3]; returns its squared length
    (twice the triangle's area, squared)."""
    ax = positions[j, 0] - positions[i, 0]
    ay = positions[j, 1] - positions[i, 1]
    az = positions[j, 2] - positions[i, 2]
    bx = positions[k, 0] - positions[i, 0]
    by = positions[k, 1] - positions[i, 1]
    bz = positions[k, 2] - positions[i, 2]
    out[0] = ay * bz - az * by
    out[1] = az * bx - ax * bz
    out[2] = ax * by - ay * bx
    return out[0] * out[0] + out[1] * out[1] + out[2] * out[2]


@njit(inline="always")
def tri_normal(pos, px, py, pz, u, w):
    """Unnormalized normal (p_u - p) x (p_w - p) of the triangle (p, u, w) as three floats,
    p = (px, py, pz) a point that need not be a vertex (a vertex's position, or where it would
    move)."""
    ax = pos[u, 0] - px
    ay = pos[u, 1] - py
    az = pos[u, 2] - pz
    bx = pos[w, 0] - px
    by = pos[w, 1] - py
    bz = pos[w, 2] - pz
    return ay * bz - az * by, az * bx - ax * bz, ax * by - ay * bx


@njit(inline="always")
def dot3(p, q):
    """Dot product of two 3-vectors (arrays)."""
    return p[0] * q[0] + p[1] * q[1] + p[2] * q[2]


@njit(inline="always")
def dist2(pos, a, b):
    """Squared distance between vertices a and b."""
    dx = pos[a, 0] - pos[b, 0]
    dy = pos[a, 1] - pos[b, 1]
    dz = pos[a, 2] - pos[b, 2]
    return dx * dx + dy * dy + dz * dz


@njit(inline="always")
def angle_beyond(dot, aa, bb, cos_limit):
    """True when the angle between two vectors (dot product ``dot``, squared lengths aa, bb)
    is larger than acos(cos_limit); squared comparisons, no square roots."""
    if cos_limit >= 0.0:
        return dot < 0.0 or dot * dot < cos_limit * cos_limit * aa * bb
    return dot < 0.0 and dot * dot > cos_limit * cos_limit * aa * bb


@njit(inline="always")
def sq_edges(positions, i, j, k):
    """Sum of the squared edge lengths of triangle i j k."""
    s = 0.0
    for r in range(3):
        s += ((positions[j, r] - positions[i, r]) ** 2 + (positions[k, r] - positions[j, r]) ** 2
              + (positions[i, r] - positions[k, r]) ** 2)
    return s


@njit(inline="always")
def quality(px, py, pz, qx, qy, qz, rx, ry, rz):
    """4 sqrt(3) area / (sum of squared edge lengths): 1 equilateral, 0 degenerate."""
    ax, ay, az = qx - px, qy - py, qz - pz
    bx, by, bz = rx - px, ry - py, rz - pz
    cx, cy, cz = rx - qx, ry - qy, rz - qz
    nx = ay * bz - az * by
    ny = az * bx - ax * bz
    nz = ax * by - ay * bx
    area2 = np.sqrt(nx * nx + ny * ny + nz * nz)
    den = ax * ax + ay * ay + az * az + bx * bx + by * by + bz * bz + cx * cx + cy * cy + cz * cz
    if den <= 0.0:
        return 0.0
    return 3.4641016151377544 * area2 / den   # 4 sqrt 3 * (area2 / 2) / den


@njit(inline="always")
def min_angle_cos(positions, i, j, k):
    """Largest cosine among the three corner angles of triangle i j k (the cosine of its
    smallest angle); 1 for a triangle with a zero-length edge."""
    best = -1.0
    for r in range(3):
        if r == 0:
            o, p, q = i, j, k
        elif r == 1:
            o, p, q = j, k, i
        else:
            o, p, q = k, i, j
        ux = positions[p, 0] - positions[o, 0]
        uy = positions[p, 1] - positions[o, 1]
        uz = positions[p, 2] - positions[o, 2]
        vx = positions[q, 0] - positions[o, 0]
        vy = positions[q, 1] - positions[o, 1]
        vz = positions[q, 2] - positions[o, 2]
        uu = ux * ux + uy * uy + uz * uz
        vv = vx * vx + vy * vy + vz * vz
        if uu <= 0.0 or vv <= 0.0:
            return 1.0
        c = (ux * vx + uy * vy + uz * vz) / np.sqrt(uu * vv)
        if c > best:
            best = c
    return best
