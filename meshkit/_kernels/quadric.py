"""Garland-Heckbert quadrics per vertex.

A vertex quadric is 11 floats: the upper triangle of the symmetric 4x4 matrix
(a11 a12 a13 a14 a22 a23 a24 a33 a34 a44) and the total weight (area) accumulated in it
(column ``Q_AREA``). Functions of an edge take the two endpoint rows a, b and work on their sum.
"""

import numpy as np
from numba import njit

from . import NOALLOC
from .geom import cross_at

# columns of a vertex quadric row
Q_AREA = 10        # accumulated face area
Q_SIZE = 11



@njit(inline="always")
def q_eval(Q, a, b, x, y, z):
    """Error of the summed quadric Q[a] + Q[b] at (x, y, z)."""
    q0 = Q[a, 0] + Q[b, 0]
    q1 = Q[a, 1] + Q[b, 1]
    q2 = Q[a, 2] + Q[b, 2]
    q3 = Q[a, 3] + Q[b, 3]
    q4 = Q[a, 4] + Q[b, 4]
    q5 = Q[a, 5] + Q[b, 5]
    q6 = Q[a, 6] + Q[b, 6]
    q7 = Q[a, 7] + Q[b, 7]
    q8 = Q[a, 8] + Q[b, 8]
    q9 = Q[a, 9] + Q[b, 9]
    v = (q0 * x * x + 2.0 * q1 * x * y + 2.0 * q2 * x * z + q4 * y * y + 2.0 * q5 * y * z
         + q7 * z * z + 2.0 * (q3 * x + q6 * y + q8 * z) + q9)
    return v if v > 0.0 else 0.0


@njit(inline="always")
def q_optimal(Q, a, b, out):
    """Minimizer of Q[a] + Q[b] into out[0:3]; False if the 3x3 system is ill-conditioned."""
    q0 = Q[a, 0] + Q[b, 0]
    q1 = Q[a, 1] + Q[b, 1]
    q2 = Q[a, 2] + Q[b, 2]
    q3 = Q[a, 3] + Q[b, 3]
    q4 = Q[a, 4] + Q[b, 4]
    q5 = Q[a, 5] + Q[b, 5]
    q6 = Q[a, 6] + Q[b, 6]
    q7 = Q[a, 7] + Q[b, 7]
    q8 = Q[a, 8] + Q[b, 8]
    c00 = q4 * q7 - q5 * q5
    c01 = q2 * q5 - q1 * q7
    c02 = q1 * q5 - q2 * q4
    det = q0 * c00 + q1 * c01 + q2 * c02
    s = max(abs(q0), abs(q1), abs(q2), abs(q4), abs(q5), abs(q7))
    # condition guard: reject systems close to singular (flat or cylindrical neighbourhoods)
    if s == 0.0 or abs(det) <= 1e-10 * s * s * s:
        return False
    c11 = q0 * q7 - q2 * q2
    c12 = q1 * q2 - q0 * q5
    c22 = q0 * q4 - q1 * q1
    inv = 1.0 / det
    out[0] = -(c00 * q3 + c01 * q6 + c02 * q8) * inv
    out[1] = -(c01 * q3 + c11 * q6 + c12 * q8) * inv
    out[2] = -(c02 * q3 + c12 * q6 + c22 * q8) * inv
    return True


@njit(**NOALLOC)
def setup_vertex_data(he_next, he_tail, f_he, f_dead, p_in, center, scale, regularization,
                      pos, Q, fnormal):
    """One pass over the faces of a triangle mesh: normalized positions
    pos = (p_in - center) / scale, unnormalized face normals (twice the area) into fnormal[f],
    and the vertex quadrics Q[v] += area * [n; d][n; d]^T (upper triangle, n unit normal,
    d = -n . p) with Q[v, 10] += area; then every vertex gets the point quadric
    w |x - p_v|^2 with w = regularization * Q[v, 10]. (numpy needs one pass per coefficient
    and corner for this scatter-add, and strided passes over the packed vertex rows.)"""
    nv = p_in.shape[0]
    for v in range(nv):
        for r in range(3):
            pos[v, r] = (p_in[v, r] - center[r]) / scale
        for k in range(Q_SIZE):
            Q[v, k] = 0.0
    for f in range(f_dead.size):
        if f_dead[f]:
            continue
        h = f_he[f]
        i = he_tail[h]
        h = he_next[h]
        j = he_tail[h]
        k = he_tail[he_next[h]]
        ln2 = cross_at(pos, i, j, k, fnormal[f])
        if ln2 <= 0.0:
            continue
        ln = np.sqrt(ln2)
        area = 0.5 * ln
        nx = fnormal[f, 0] / ln
        ny = fnormal[f, 1] / ln
        nz = fnormal[f, 2] / ln
        d = -(nx * pos[i, 0] + ny * pos[i, 1] + nz * pos[i, 2])
        c0 = area * nx * nx
        c1 = area * nx * ny
        c2 = area * nx * nz
        c3 = area * nx * d
        c4 = area * ny * ny
        c5 = area * ny * nz
        c6 = area * ny * d
        c7 = area * nz * nz
        c8 = area * nz * d
        c9 = area * d * d
        for v in (i, j, k):
            Q[v, 0] += c0
            Q[v, 1] += c1
            Q[v, 2] += c2
            Q[v, 3] += c3
            Q[v, 4] += c4
            Q[v, 5] += c5
            Q[v, 6] += c6
            Q[v, 7] += c7
            Q[v, 8] += c8
            Q[v, 9] += c9
            Q[v, Q_AREA] += area
    for v in range(nv):
        w = regularization * Q[v, Q_AREA]
        x = pos[v, 0]
        y = pos[v, 1]
        z = pos[v, 2]
        Q[v, 0] += w
        Q[v, 4] += w
        Q[v, 7] += w
        Q[v, 3] -= w * x
        Q[v, 6] -= w * y
        Q[v, 8] -= w * z
        Q[v, 9] += w * (x * x + y * y + z * z)
