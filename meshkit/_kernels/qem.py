"""Greedy quadric-error edge collapse (Garland & Heckbert 1997) over the half-edge arrays.

Every collapse is the topology kernel's ``_collapse_edge`` (link condition, boundary rules)
plus geometric checks here (normal deviation, triangle quality, degenerate faces) and feature
rules: vertices are smooth, on a feature line (exactly two feature edges: boundary, crease or
UV seam), or feature corners (one or more than two feature edges, or a sharp vertex). A corner
is never removed and never moves; a line vertex only collapses along its line, into the other
endpoint; a smooth vertex collapses into a feature vertex at that vertex's position, or with a
smooth neighbour at the optimal (or requested) position.

Quadrics are stored per vertex as 11 floats: the upper triangle of the symmetric 4x4 matrix
(a11 a12 a13 a14 a22 a23 a24 a33 a34 a44) and the total weight (area) accumulated in it.

The heap is an indexed 8-ary min-heap over edges with in-place key updates, each node one int64
(float32 key bits and edge index) so that a node's eight children share a cache line. Its keys
are the costs rounded down to one significant binary digit (1 or 1.5 times a power of two), so
collapses of nearly equal cost come out in edge order, which follows the input's face order:
consecutive collapses then touch nearby memory instead of random places (see _KEY_MASK).
"""

import numpy as np
from numba import njit

from . import NOALLOC
from . import topology as _topo
from .topology import _collapse_edge_unchecked
from .nav import prefetch

# Compile time (numba's type inference dominates it): the main loop inlines its helpers at
# numba's IR level, which costs ~75 s of cold compile on this machine but runs ~20-35% faster
# than calling them as separately compiled functions (measured both ways). Code outside the
# hot loop (the initial costing, re-insertion, the final flips) calls compiled copies instead,
# so those helpers are compiled once rather than inlined again at every use.
HELPER = {"cache": True, "_nrt": False}


def _compiled(f):
    return njit(**HELPER)(f.py_func)


_can_flip_edge = _compiled(_topo._can_flip_edge)
_can_collapse_edge = _compiled(_topo._can_collapse_edge)
_flip_edge = _compiled(_topo._flip_edge)

BOUNDARY, CREASE, SEAM = 1, 2, 4
SMOOTH, LINE, CORNER = 0, 1, 2
PLACE_OPTIMAL, PLACE_MIDPOINT, PLACE_ENDPOINT = 0, 1, 2
INF = np.inf

# status of the main loop
DONE_TARGET, DONE_EXHAUSTED, DONE_BUDGET = 0, 1, 2


# ---------------------------------------------------------------------------------------------
# heap: 8-ary min-heap of nodes packed in one int64 each, (float32 bits of the key, rounded down
# to one significant bit) << 32 | edge. Keys are >= 0, whose float32 bit patterns order like the
# floats, so nodes compare as integers (ties by edge index). The eight children of a node are
# one 64-byte cache line when the caller aligns element 1 to a line (simplify._heap_array);
# hpos[e] is edge e's node (-1 if absent).
# ---------------------------------------------------------------------------------------------

_EDGE_BITS = 0xFFFFFFFF

# Bits of a float32 key that order the heap: sign, exponent and the leading mantissa bit, i.e.
# costs in [1, 1.5) and [1.5, 2) times a power of two tie, and ties pop in edge order. Edges
# are numbered along the input's faces, so the loop then sweeps through memory instead of
# jumping to a random place for every collapse: same-process A/B against exact float32 keys,
# 0.79-0.89x the time on 328k and 1.3M icospheres (clean and noisy); mean Hausdorff at 10% and
# 1% within +-6% on bunny, armadillo, nefertiti, spot, bun_zipper and a noisy sphere (better as
# often as worse), fandisk +13% at 10% (still 0.72x pymeshlab's) and -7% at 1%. No mantissa
# bit (power-of-two bins) was 0.65-0.85x but cost ~10% of mean Hausdorff; two bits ~0.95x.
_KEY_MASK = np.uint32(0xFFC00000)


@njit(inline="always")
def _node(e, key):
    return (np.int64(np.float32(key).view(np.uint32) & _KEY_MASK) << 32) | e


@njit(inline="always")
def _node_edge(v):
    return v & _EDGE_BITS


@njit(inline="always")
def _sift_up(heap, hpos, i, v):
    while i > 0:
        p = (i - 1) >> 3
        pv = heap[p]
        if pv <= v:
            break
        heap[i] = pv
        hpos[pv & _EDGE_BITS] = i
        i = p
    heap[i] = v
    hpos[v & _EDGE_BITS] = i


@njit(inline="always")
def _sift_down(heap, hpos, i, n, v):
    while True:
        c = 8 * i + 1
        if c >= n:
            break
        best = c
        m = heap[c]
        if c + 8 <= n:
            for j in range(c + 1, c + 8):
                t = heap[j]
                if t < m:
                    m = t
                    best = j
        else:
            for j in range(c + 1, n):
                t = heap[j]
                if t < m:
                    m = t
                    best = j
        if m >= v:
            break
        heap[i] = m
        hpos[m & _EDGE_BITS] = i
        i = best
    heap[i] = v
    hpos[v & _EDGE_BITS] = i


@njit(inline="always")
def _heap_set(heap, hpos, hsize, e, key):
    """Insert edge e or change its key in place."""
    v = _node(e, key)
    i = hpos[e]
    if i < 0:
        i = hsize[0]
        hsize[0] = i + 1
        _sift_up(heap, hpos, i, v)
    elif v < heap[i]:
        _sift_up(heap, hpos, i, v)
    else:
        _sift_down(heap, hpos, i, hsize[0], v)


@njit(inline="always")
def _heap_remove(heap, hpos, hsize, e):
    i = hpos[e]
    if i < 0:
        return
    hpos[e] = -1
    n = hsize[0] - 1
    hsize[0] = n
    if i == n:
        return
    v = heap[n]
    if i > 0 and v < heap[(i - 1) >> 3]:
        _sift_up(heap, hpos, i, v)
    else:
        _sift_down(heap, hpos, i, n, v)


@njit(**NOALLOC)
def heapify(heap, hpos, hsize, plan, valid):
    """Build the heap from every edge with ``valid`` set (O(E))."""
    n = 0
    for e in range(plan.shape[0]):
        if valid[e]:
            heap[n] = _node(e, plan[e, 0])
            hpos[e] = n
            n += 1
        else:
            hpos[e] = -1
    hsize[0] = n
    for i in range((n - 2) // 8, -1, -1):
        _sift_down(heap, hpos, i, n, heap[i])


# ---------------------------------------------------------------------------------------------
# quadrics
# ---------------------------------------------------------------------------------------------

@njit(inline="always")
def _q_eval(Q, a, b, x, y, z):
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
def _q_optimal(Q, a, b, out):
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


@njit(inline="always")
def _q_segment_min(Q, positions, a, b, out):
    """Minimizer of Q[a] + Q[b] on the segment from a to b (into out); returns the error.
    The error along a + t (b - a) is a parabola in t."""
    ax, ay, az = positions[a, 0], positions[a, 1], positions[a, 2]
    dx = positions[b, 0] - ax
    dy = positions[b, 1] - ay
    dz = positions[b, 2] - az
    e0 = _q_eval(Q, a, b, ax, ay, az)
    e1 = _q_eval(Q, a, b, ax + dx, ay + dy, az + dz)
    em = _q_eval(Q, a, b, ax + 0.5 * dx, ay + 0.5 * dy, az + 0.5 * dz)
    # f(t) = alpha t^2 + beta t + e0 through f(0), f(1/2), f(1)
    alpha = 2.0 * (e0 + e1) - 4.0 * em
    beta = e1 - e0 - alpha
    t = 0.5
    if alpha > 0.0:
        t = min(max(-beta / (2.0 * alpha), 0.0), 1.0)
    elif e0 < e1:
        t = 0.0
    else:
        t = 1.0
    out[0] = ax + t * dx
    out[1] = ay + t * dy
    out[2] = az + t * dz
    return _q_eval(Q, a, b, out[0], out[1], out[2])


# ---------------------------------------------------------------------------------------------
# features
# ---------------------------------------------------------------------------------------------

@njit(inline="always")
def _vertex_class(he_next, v_he, feat, sharp_vertex, v):
    if sharp_vertex[v]:
        return CORNER
    h0 = v_he[v]
    if h0 < 0:
        return CORNER
    n = 0
    h = h0
    while True:
        if feat[h >> 1] != 0:
            n += 1
        h = he_next[h ^ 1]
        if h == h0:
            break
    if n == 0:
        return SMOOTH
    if n == 2:
        return LINE
    return CORNER


@njit(inline="always")
def _edge_plan(he_tail, positions, Q, vclass, feat, placement, e, target):
    """Cost, collapsing halfedge and target (written to ``target``) of edge e under the
    feature rules; cost inf when the edge may not collapse."""
    h = 2 * e
    a = he_tail[h]
    b = he_tail[h + 1]
    ca = vclass[a]
    cb = vclass[b]
    fe = feat[e] != 0
    a_ok = ca == SMOOTH or (ca == LINE and fe)
    b_ok = cb == SMOOTH or (cb == LINE and fe)
    if not a_ok and not b_ok:
        return INF, -1
    if a_ok and b_ok and ca == SMOOTH and cb == SMOOTH:
        if placement == PLACE_OPTIMAL and _q_optimal(Q, a, b, target):
            # keep the optimum near the edge: far-away minima of a nearly degenerate system
            # are numerical, not geometric
            mx = 0.5 * (positions[a, 0] + positions[b, 0])
            my = 0.5 * (positions[a, 1] + positions[b, 1])
            mz = 0.5 * (positions[a, 2] + positions[b, 2])
            dx = positions[b, 0] - positions[a, 0]
            dy = positions[b, 1] - positions[a, 1]
            dz = positions[b, 2] - positions[a, 2]
            ox = target[0] - mx
            oy = target[1] - my
            oz = target[2] - mz
            if ox * ox + oy * oy + oz * oz <= 4.0 * (dx * dx + dy * dy + dz * dz):
                return _q_eval(Q, a, b, target[0], target[1], target[2]), h
        if placement == PLACE_OPTIMAL:
            # singular system (flat or cylindrical neighbourhood): the best point of the edge
            return _q_segment_min(Q, positions, a, b, target), h
        best = INF
        hb = h
        for k in range(3):
            if k == 2 and placement == PLACE_ENDPOINT:
                break
            if k < 2 and placement == PLACE_MIDPOINT:
                continue
            if k == 0:
                x, y, z = positions[b, 0], positions[b, 1], positions[b, 2]
            elif k == 1:
                x, y, z = positions[a, 0], positions[a, 1], positions[a, 2]
            else:
                x = 0.5 * (positions[a, 0] + positions[b, 0])
                y = 0.5 * (positions[a, 1] + positions[b, 1])
                z = 0.5 * (positions[a, 2] + positions[b, 2])
            c = _q_eval(Q, a, b, x, y, z)
            if c < best:
                best = c
                target[0], target[1], target[2] = x, y, z
                hb = h + 1 if k == 1 else h   # k == 1: b moves into a
        return best, hb
    # one endpoint stays where it is: collapse into the better allowed one
    cost_into_b = INF
    cost_into_a = INF
    if a_ok:
        cost_into_b = _q_eval(Q, a, b, positions[b, 0], positions[b, 1], positions[b, 2])
    if b_ok:
        cost_into_a = _q_eval(Q, a, b, positions[a, 0], positions[a, 1], positions[a, 2])
    if cost_into_b <= cost_into_a:
        target[0], target[1], target[2] = positions[b, 0], positions[b, 1], positions[b, 2]
        return cost_into_b, h
    target[0], target[1], target[2] = positions[a, 0], positions[a, 1], positions[a, 2]
    return cost_into_a, h + 1


# ---------------------------------------------------------------------------------------------
# geometric validity of a collapse
# ---------------------------------------------------------------------------------------------

@njit(inline="always")
def _quality(px, py, pz, qx, qy, qz, rx, ry, rz):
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
def _cross_at(positions, i, j, k, out):
    """Unnormalized normal (p_j - p_i) x (p_k - p_i) into out; returns its squared length."""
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
def _angle_beyond(dot, aa, bb, cos_limit):
    """True when the angle between two vectors (dot product ``dot``, squared lengths aa, bb)
    is larger than acos(cos_limit); squared comparisons, no square roots."""
    if cos_limit >= 0.0:
        return dot < 0.0 or dot * dot < cos_limit * cos_limit * aa * bb
    return dot < 0.0 and dot * dot > cos_limit * cos_limit * aa * bb


# faces turning by less than this in one collapse are not checked against their outer
# neighbour: a new fold would need a dihedral angle already within 2 degrees of folding
_COS_SMALL_TURN = 0.9993908270190958   # cos(2 degrees)


# squared quality below which a face counts as degenerate (quality 0.01: a cap triangle whose
# apex is 0.6% of its base length off the base, a needle of ~0.3 degrees)
_DEGENERATE_Q2 = 1e-4


@njit(inline="always")
def _sq_edges(positions, i, j, k):
    s = 0.0
    for r in range(3):
        s += ((positions[j, r] - positions[i, r]) ** 2 + (positions[k, r] - positions[j, r]) ** 2
              + (positions[i, r] - positions[k, r]) ** 2)
    return s


@njit(**HELPER)
def _ring_faces_ok(he_next, he_tail, he_face, positions, fnormal, g_start, g_stop, other, x, y,
                   z, cos_max, cos_fold, buf, state, new_normals):
    """Check the faces around v = tail(g_start) that survive the collapse (those without
    ``other``), in clockwise order from g_start up to g_stop (exclusive), with v moved to
    (x, y, z): each turns by at most the normal-deviation bound, stays non-degenerate, and
    folds neither onto its outer neighbour nor onto the previous face of the survivor's ring;
    the worst new squared quality goes to ``state`` for the caller's quality rule.
    ``buf``: [prev normal (3), first normal (3), scratch (3)]; ``state``: [has_prev,
    has_first, ring open, worst new squared quality, |prev|^2, |first|^2, faces in
    new_normals (-1: more than fit)]; ``new_normals``
    receives (face, new unnormalized normal) per surviving face, 4 floats each, for the caller
    to store once the collapse is done."""
    tmp = buf[6:9]
    g = g_start
    while g != g_stop:
        f = he_face[g]
        if f < 0:
            state[0] = 0.0       # the ring is open here: no neighbour across the boundary
            state[2] = 1.0
        else:
            u = he_tail[g ^ 1]
            gn = he_next[g]
            prefetch(he_face, gn ^ 1)    # the outer neighbour, needed if this face turns
            w = he_tail[he_next[gn]]
            if u != other and w != other:
                v = he_tail[g]
                ax = positions[u, 0] - x
                ay = positions[u, 1] - y
                az = positions[u, 2] - z
                bx = positions[w, 0] - x
                by = positions[w, 1] - y
                bz = positions[w, 2] - z
                nx = ay * bz - az * by
                ny = az * bx - ax * bz
                nz = ax * by - ay * bx
                nn = nx * nx + ny * ny + nz * nz
                if nn <= 1e-300:
                    return False
                oo = _cross_at(positions, v, u, w, tmp)
                dot = tmp[0] * nx + tmp[1] * ny + tmp[2] * nz
                # the normal of a (near-)degenerate face says nothing about the surface: it
                # may turn freely (the fold and quality checks still apply), else a degenerate
                # input triangle could never be collapsed away
                # (the degeneracy test only when it matters: the turn is too large)
                if _angle_beyond(dot, oo, nn, cos_max):
                    if oo > _DEGENERATE_Q2 * _sq_edges(positions, v, u, w) ** 2 / 12.0:
                        return False
                # fold onto the unchanged neighbour across the edge opposite v
                if oo == 0.0 or _angle_beyond(dot, oo, nn, _COS_SMALL_TURN):
                    of = he_face[gn ^ 1]
                    if of >= 0:
                        # the neighbour's normal is cached (faces change only around survivors)
                        gx = fnormal[of, 0]
                        gy = fnormal[of, 1]
                        gz = fnormal[of, 2]
                        gg = gx * gx + gy * gy + gz * gz
                        gd = gx * nx + gy * ny + gz * nz
                        if gg > 0.0 and _angle_beyond(gd, gg, nn, cos_fold):
                            # unless that neighbour also touches the collapse (then it moves)
                            # or is degenerate (its normal is noise)
                            k = gn ^ 1
                            p2 = he_tail[he_next[he_next[k]]]
                            if (p2 != v and p2 != other and gg > _DEGENERATE_Q2
                                    * _sq_edges(positions, u, w, p2) ** 2 / 12.0):
                                return False
                # fold onto the previous face around the survivor
                if state[0] > 0.0:
                    pd = buf[0] * nx + buf[1] * ny + buf[2] * nz
                    if _angle_beyond(pd, state[4], nn, cos_fold):
                        return False
                if state[1] == 0.0:
                    buf[3], buf[4], buf[5] = nx, ny, nz
                    state[5] = nn
                    state[1] = 1.0
                buf[0], buf[1], buf[2] = nx, ny, nz
                state[4] = nn
                state[0] = 1.0
                # quality^2 = 12 |n|^2 / (sum of squared edge lengths)^2
                cx = positions[w, 0] - positions[u, 0]
                cy = positions[w, 1] - positions[u, 1]
                cz = positions[w, 2] - positions[u, 2]
                den = (ax * ax + ay * ay + az * az + bx * bx + by * by + bz * bz
                       + cx * cx + cy * cy + cz * cz)
                q2 = 12.0 * nn / (den * den) if den > 0.0 else 0.0
                if q2 < state[3]:
                    state[3] = q2
                k = np.int64(state[6])
                if k >= 0:
                    if 4 * k + 4 <= new_normals.size:
                        new_normals[4 * k] = f
                        new_normals[4 * k + 1] = nx
                        new_normals[4 * k + 2] = ny
                        new_normals[4 * k + 3] = nz
                        state[6] = k + 1
                    else:
                        state[6] = -1.0
        g = he_next[g ^ 1]
    return True


@njit(**HELPER)
def _worst_quality_at(he_next, he_tail, he_face, positions, g0):
    """Worst quality of the triangles around tail(g0) (g0 outgoing)."""
    worst = 1.0
    v = he_tail[g0]
    g = g0
    while True:
        if he_face[g] >= 0:
            u = he_tail[g ^ 1]
            w = he_tail[he_next[he_next[g]]]
            q = _quality(positions[v, 0], positions[v, 1], positions[v, 2],
                         positions[u, 0], positions[u, 1], positions[u, 2],
                         positions[w, 0], positions[w, 1], positions[w, 2])
            worst = min(worst, q)
        g = he_next[g ^ 1]
        if g == g0:
            break
    return worst


@njit(inline="always")
def _collapse_geometry_ok(he_next, he_tail, he_face, positions, fnormal, h, x, y, z, cos_max,
                          min_quality, cos_fold, buf, state, new_normals):
    """Geometric checks of collapsing h = a -> b to (x, y, z), over the survivor's future
    ring: a's faces clockwise after the twin's face, then b's faces clockwise after h's face
    (the two runs meet at the third vertices of the removed triangles). Afterwards
    ``state[3]`` is the worst new triangle quality and ``new_normals`` holds the survivor's
    faces with their new normals (``state[6]`` of them, -1 if they did not fit).

    Quality rule: a new triangle may be below ``min_quality`` only if the worst triangle
    around the edge (the removed two included) was already worse, so a collapse never lowers
    the worst quality of its neighbourhood below ``min_quality``, but may replace a sliver by
    a better poor triangle. (A rule per face -- each new face at least as good as itself
    before -- trapped input slivers and the collapses around them: on camelhead at 1% it left
    63% of the triangles under 10 degrees and a Hausdorff error 12x pymeshlab's.)"""
    t = h ^ 1
    a = he_tail[h]
    b = he_tail[t]
    state[0] = 0.0
    state[1] = 0.0
    state[2] = 0.0
    state[3] = 1.0
    state[6] = 0.0
    if not _ring_faces_ok(he_next, he_tail, he_face, positions, fnormal,
                          he_next[he_next[h ^ 1] ^ 1], h, b, x, y, z, cos_max,
                          cos_fold, buf, state, new_normals):
        return False
    if not _ring_faces_ok(he_next, he_tail, he_face, positions, fnormal,
                          he_next[he_next[h] ^ 1], t, a, x, y, z, cos_max,
                          cos_fold, buf, state, new_normals):
        return False
    # close the ring: last face against the first, unless it is open
    if state[2] == 0.0 and state[0] > 0.0 and state[1] > 0.0:
        d = buf[0] * buf[3] + buf[1] * buf[4] + buf[2] * buf[5]
        if _angle_beyond(d, state[4], state[5], cos_fold):
            return False
    state[3] = np.sqrt(state[3])
    if state[3] < min_quality:
        # rare: compare with the worst triangle around the edge now (before the move)
        if state[3] < min(_worst_quality_at(he_next, he_tail, he_face, positions, h),
                          _worst_quality_at(he_next, he_tail, he_face, positions, t)):
            return False
    return True


# ---------------------------------------------------------------------------------------------
# corner UVs
# ---------------------------------------------------------------------------------------------

@njit(inline="always")
def _same_uv(uv, g, k):
    return uv[g, 0] == uv[k, 0] and uv[g, 1] == uv[k, 1]


@njit(**HELPER)
def _uv_walk_into_tip(he_next, he_prev, he_face, uv, h, scratch):
    """Before collapsing h = a -> b with b staying put: give a's corners the UV of b in the
    removed face they reach around a without crossing a UV discontinuity. Returns how many
    corners were written (their halfedges in scratch)."""
    t = h ^ 1
    n = 0
    for side in range(2):
        if side == 0:
            if he_face[t] < 0:
                continue
            a_corner = he_next[t]
            b_corner = t
        else:
            if he_face[h] < 0:
                continue
            a_corner = h
            b_corner = he_next[h]
        u0 = uv[a_corner, 0]
        u1 = uv[a_corner, 1]
        bu0 = uv[b_corner, 0]
        bu1 = uv[b_corner, 1]
        g = he_next[a_corner ^ 1] if side == 0 else he_prev[a_corner] ^ 1
        while g != h and g != he_next[t] and he_face[g] >= 0:
            if uv[g, 0] != u0 or uv[g, 1] != u1:
                break
            seen = False
            for i in range(n):
                if scratch[i] == g:
                    seen = True
                    break
            if seen or n >= scratch.size:
                break
            scratch[n] = g
            n += 1
            uv[g, 0] = bu0
            uv[g, 1] = bu1
            g = he_next[g ^ 1] if side == 0 else he_prev[g] ^ 1
    return n


# ---------------------------------------------------------------------------------------------
# main loop
# ---------------------------------------------------------------------------------------------

_edge_plan_call = _compiled(_edge_plan)


@njit(**NOALLOC)
def init_costs(he_tail, e_dead, positions, Q, vclass, feat, placement, max_error,
               plan, valid):
    """Cost, target and collapsing halfedge of every live edge; ``valid`` marks the edges that
    may collapse and whose error (mean squared distance) is within ``max_error``, the others
    are marked dropped (``plan[e, 5]``). The plan is inlined here (not the compiled copy):
    a third of this pass's time was the call (~170 -> ~115 ms at 2M edges)."""
    for e in range(e_dead.size):
        if e_dead[e]:
            valid[e] = False
            continue
        c, hh = _edge_plan(he_tail, positions, Q, vclass, feat, placement, e, plan[e, 1:4])
        plan[e, 0] = c
        plan[e, 4] = hh
        ok = hh >= 0 and c < INF
        if ok and max_error >= 0.0:
            w = Q[he_tail[2 * e], 10] + Q[he_tail[2 * e + 1], 10]
            if w > 0.0 and c / w > max_error:
                ok = False
        valid[e] = ok
        # edges that may not collapse at all right now (features, max_error) wait as dropped
        plan[e, 5] = 0.0 if ok else 1.0


@njit(inline="always")
def _prefetch_step(he_next, he_tail, he_face, positions, g):
    """One step of a look-ahead walk around tail(g): start loading the neighbour's position
    and the next halfedge's lines (read here one step later). Returns the next halfedge.

    The walk may run over halfedges the current collapse just removed: removed halfedges keep
    their (in-range) links, so it only ever reads valid memory, and prefetches never change
    results."""
    if g < 0:
        return g
    prefetch(positions, he_tail[g ^ 1])
    prefetch(he_face, g)
    gn = he_next[g ^ 1]
    prefetch(he_next, gn ^ 1)
    prefetch(he_tail, gn ^ 1)
    return gn


@njit(inline="always")
def _prefetch_steps(he_next, he_tail, he_face, positions, ga, gb):
    """One step of the look-ahead walks around both endpoints of the next candidate."""
    return (_prefetch_step(he_next, he_tail, he_face, positions, ga),
            _prefetch_step(he_next, he_tail, he_face, positions, gb))


@njit(inline="always")
def _replan_ring(he_next, he_tail, v_he, positions, Q, vclass, feat, placement, heap, hpos,
                 hsize, plan, v):
    """New plan and heap key for every edge at vertex v."""
    g0 = v_he[v]
    g = g0
    while True:
        prefetch(hpos, g >> 1)
        g = he_next[g ^ 1]
        if g == g0:
            break
    while True:
        ee = g >> 1
        prefetch(heap, hpos[ee])
        cc, hh = _edge_plan(he_tail, positions, Q, vclass, feat, placement, ee, plan[ee, 1:4])
        plan[ee, 0] = cc
        plan[ee, 4] = hh
        plan[ee, 6] = 0.0
        if hh >= 0 and cc < INF:
            plan[ee, 5] = 0.0
            _heap_set(heap, hpos, hsize, ee, cc)
        else:
            _heap_remove(heap, hpos, hsize, ee)
        g = he_next[g ^ 1]
        if g == g0:
            break


# rare paths (feature class changes) call compiled copies
_replan_ring_call = _compiled(_replan_ring)
_vertex_class_call = _compiled(_vertex_class)


@njit(**NOALLOC)
def collapse_loop(he_next, he_prev, he_tail, he_face, v_he, f_he, v_dead, e_dead, f_dead,
                  counts, positions, fnormal, Q, vclass, feat, crease, sharp_vertex, uv, has_uv,
                  placement,
                  max_error, cos_max, min_quality, cos_fold, soft_quality, target_faces,
                  budget, heap, hpos, hsize, plan,
                  scratch_i, scratch_f, stats):
    """Collapse the cheapest valid edge until the face count reaches ``target_faces``, the heap
    empties, or ``budget`` collapses were done (for progress reports; call again to go on).

    Edges that fail the geometric checks when popped are marked ``dropped`` and leave the
    heap; they come back when an edge of their survivor's one-ring is re-costed, or when the
    caller re-inserts all dropped edges. stats: [collapses, dropped, deferred] (accumulated).

    ``plan`` holds one 64-byte row per edge: cost, target x y z, collapsing halfedge, dropped
    flag, deferred flag, spare. ``crease`` is the per-edge sharpness, or a 1-element
    placeholder when the mesh has none (merged edges then skip it).

    The loop is bound by memory latency (rings are pointer chains at random places), so while
    one candidate is processed the next one's (the heap's new top) data is prefetched: its
    plan row and halfedges right after the pop, then one more step around both of its
    endpoints at each stage. Same-process A/B on 1.3M-triangle icospheres: 0.87x the time.
    """
    out = scratch_i[:5]
    walked = scratch_i[8:]
    has_crease = crease.size > 1
    x3 = scratch_f[3:6]
    new_normals = scratch_f[32:]
    done = 0
    while counts[5] > target_faces:
        if done >= budget:
            return DONE_BUDGET
        if hsize[0] == 0:
            return DONE_EXHAUSTED
        e = _node_edge(heap[0])
        _heap_remove(heap, hpos, hsize, e)
        # the next candidate's data starts loading while this one is processed
        e_next = -1
        ga_n = -1
        gb_n = -1
        if hsize[0] > 0:
            e_next = _node_edge(heap[0])
            prefetch(plan, e_next)
            prefetch(he_tail, 2 * e_next)
            prefetch(he_next, 2 * e_next)
            prefetch(he_face, 2 * e_next)
            prefetch(he_prev, 2 * e_next)
        if e_dead[e]:
            continue
        # plans are kept current: an edge is re-planned whenever one of its endpoints moves,
        # gains quadric or changes feature class
        c = plan[e, 0]
        h = np.int64(plan[e, 4])
        if h < 0 or c == INF:
            plan[e, 5] = 1.0
            stats[1] += 1
            continue
        a = he_tail[h]
        b = he_tail[h ^ 1]
        both_smooth = 1 if (vclass[a] == SMOOTH and vclass[b] == SMOOTH) else 0
        x = plan[e, 1]
        y = plan[e, 2]
        z = plan[e, 3]
        if max_error >= 0.0:
            w = Q[a, 10] + Q[b, 10]
            if w > 0.0 and c / w > max_error:
                plan[e, 5] = 1.0
                stats[1] += 1
                continue
        if not _can_collapse_edge(he_next, he_prev, he_tail, he_face, v_he, f_he, v_dead,
                                  e_dead, f_dead, counts, h):
            plan[e, 5] = 1.0
            stats[1] += 1
            continue
        if e_next >= 0:
            ga_n = np.int64(plan[e_next, 4])
            if ga_n >= 0:
                gb_n = ga_n ^ 1
                a2 = he_tail[ga_n]
                b2 = he_tail[gb_n]
                prefetch(vclass, a2)
                prefetch(vclass, b2)
                prefetch(positions, a2)
                prefetch(positions, b2)
                prefetch(v_he, a2)
                prefetch(v_he, b2)
                ga_n, gb_n = _prefetch_steps(he_next, he_tail, he_face, positions, ga_n, gb_n)
        if not _collapse_geometry_ok(he_next, he_tail, he_face, positions, fnormal, h, x, y, z,
                                     cos_max, min_quality, cos_fold, scratch_f[8:17],
                                     scratch_f[17:24], new_normals):
            plan[e, 5] = 1.0
            stats[1] += 1
            continue
        # a collapse that would leave a poor triangle waits once, behind collapses of similar
        # error that do not (quality is part of the order, never a reason to go below target);
        # the penalty is at least 1.5x so that the key lands in a later bin (_KEY_MASK)
        q_new = scratch_f[20]
        if q_new < soft_quality and plan[e, 6] == 0.0:
            plan[e, 6] = 1.0
            pen = 1.5 + 10.0 * (soft_quality - q_new) / soft_quality
            _heap_set(heap, hpos, hsize, e, (c + 1e-14) * pen)
            stats[2] += 1
            continue
        # corner UVs: into the tip's charts, or re-interpolated at the new position
        interp = False
        if has_uv:
            interp = vclass[a] == SMOOTH and vclass[b] == SMOOTH
            if interp:
                bx = positions[b, 0] - positions[a, 0]
                by = positions[b, 1] - positions[a, 1]
                bz = positions[b, 2] - positions[a, 2]
                ll = bx * bx + by * by + bz * bz
                s = 0.0
                if ll > 0.0:
                    s = ((x - positions[a, 0]) * bx + (y - positions[a, 1]) * by
                         + (z - positions[a, 2]) * bz) / ll
                s = min(max(s, 0.0), 1.0)
                ca = h if he_face[h] >= 0 else he_next[h ^ 1]
                cb = he_next[h] if he_face[h] >= 0 else h ^ 1
                x3[0] = (1.0 - s) * uv[ca, 0] + s * uv[cb, 0]
                x3[1] = (1.0 - s) * uv[ca, 1] + s * uv[cb, 1]
            else:
                _uv_walk_into_tip(he_next, he_prev, he_face, uv, h, walked)
        hn = he_next[h]
        hp = he_prev[h]
        tn = he_next[h ^ 1]
        tp = he_prev[h ^ 1]
        f1 = he_face[h]
        f2 = he_face[h ^ 1]
        c_v = he_tail[hp] if f1 >= 0 else -1
        d_v = he_tail[tp] if f2 >= 0 else -1
        if has_uv and not interp:
            v1u = uv[hp ^ 1, 0]
            v1v = uv[hp ^ 1, 1]
            v2u = uv[tn ^ 1, 0]
            v2v = uv[tn ^ 1, 1]
        ga_n, gb_n = _prefetch_steps(he_next, he_tail, he_face, positions, ga_n, gb_n)
        _collapse_edge_unchecked(he_next, he_prev, he_tail, he_face, v_he, f_he, v_dead,
                                 e_dead, f_dead, counts, h, out)
        done += 1
        stats[0] += 1
        positions[b, 0] = x
        positions[b, 1] = y
        positions[b, 2] = z
        for k in range(11):
            Q[b, k] += Q[a, k]
        # merged edges keep the features of both
        if out[1] >= 0:
            feat[hn >> 1] |= feat[out[1]]
            if has_crease:
                crease[hn >> 1] = max(crease[hn >> 1], crease[out[1]])
            _heap_remove(heap, hpos, hsize, out[1])
        if out[2] >= 0:
            feat[tp >> 1] |= feat[out[2]]
            if has_crease:
                crease[tp >> 1] = max(crease[tp >> 1], crease[out[2]])
            _heap_remove(heap, hpos, hsize, out[2])
        if has_uv:
            if interp:
                g0 = v_he[b]
                g = g0
                while True:
                    if he_face[g] >= 0:
                        uv[g, 0] = x3[0]
                        uv[g, 1] = x3[1]
                    g = he_next[g ^ 1]
                    if g == g0:
                        break
            else:
                if out[1] >= 0:
                    uv[hn, 0] = v1u
                    uv[hn, 1] = v1v
                if out[2] >= 0:
                    uv[tp, 0] = v2u
                    uv[tp, 1] = v2v
        ga_n, gb_n = _prefetch_steps(he_next, he_tail, he_face, positions, ga_n, gb_n)
        # cached normals of the faces that moved with the survivor: those the geometry check
        # computed (the same expression, so the same values), or computed again
        n_new = np.int64(scratch_f[23])
        if n_new >= 0:
            for k in range(n_new):
                f = np.int64(new_normals[4 * k])
                fnormal[f, 0] = new_normals[4 * k + 1]
                fnormal[f, 1] = new_normals[4 * k + 2]
                fnormal[f, 2] = new_normals[4 * k + 3]
        else:
            g0 = v_he[b]
            g = g0
            while True:
                f = he_face[g]
                if f >= 0:
                    _cross_at(positions, b, he_tail[g ^ 1], he_tail[he_prev[g]], fnormal[f])
                g = he_next[g ^ 1]
                if g == g0:
                    break
        ga_n, gb_n = _prefetch_steps(he_next, he_tail, he_face, positions, ga_n, gb_n)
        # two smooth endpoints have no feature edge: no class can change
        features_involved = both_smooth == 0
        if features_involved:
            vclass[b] = _vertex_class_call(he_next, v_he, feat, sharp_vertex, b)
        _replan_ring(he_next, he_tail, v_he, positions, Q, vclass, feat, placement, heap, hpos,
                     hsize, plan, b)
        # the third vertices of removed triangles lost an edge: if that changed their feature
        # class, their other edges need new plans too
        if features_involved:
            for w in (c_v, d_v):
                if w >= 0:
                    cw = _vertex_class_call(he_next, v_he, feat, sharp_vertex, w)
                    if cw != vclass[w]:
                        vclass[w] = cw
                        _replan_ring_call(he_next, he_tail, v_he, positions, Q, vclass, feat,
                                     placement, heap, hpos, hsize, plan, w)
    return DONE_TARGET


@njit(**NOALLOC)
def reinsert_dropped(he_tail, e_dead, positions, Q, vclass, feat, placement, heap, hpos, hsize,
                     plan):
    """Put every dropped live edge back into the heap (re-costed). Returns how many."""
    n = 0
    for e in range(e_dead.size):
        if e_dead[e] or plan[e, 5] == 0.0:
            continue
        plan[e, 5] = 0.0
        c, hh = _edge_plan_call(he_tail, positions, Q, vclass, feat, placement, e, plan[e, 1:4])
        plan[e, 0] = c
        plan[e, 4] = hh
        if hh >= 0 and c < INF:
            _heap_set(heap, hpos, hsize, e, c)
            n += 1
    return n


@njit(**NOALLOC)
def vertex_classes(he_next, v_he, v_dead, feat, sharp_vertex, vclass):
    for v in range(v_dead.size):
        if not v_dead[v]:
            vclass[v] = _vertex_class(he_next, v_he, feat, sharp_vertex, v)


# ---------------------------------------------------------------------------------------------
# clean-up: flips inside flat regions
# ---------------------------------------------------------------------------------------------

@njit(inline="always")
def _min_angle_cos(positions, i, j, k):
    """Largest cosine among the three corner angles of triangle i j k (the smallest angle)."""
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


@njit(inline="always")
def _flippable_quad(he_next, he_prev, he_tail, he_face, e_dead, feat, e, quad):
    """True if e is a live interior non-feature edge between two triangles; quad = [a, b, c,
    d]: its halfedge 2e runs a -> b in triangle (a b c), its twin in (b a d)."""
    if e_dead[e] or feat[e] != 0:
        return False
    h = 2 * e
    t = h + 1
    if he_face[h] < 0 or he_face[t] < 0:
        return False
    if he_next[he_next[he_next[h]]] != h or he_next[he_next[he_next[t]]] != t:
        return False
    quad[0] = he_tail[h]
    quad[1] = he_tail[t]
    quad[2] = he_tail[he_prev[h]]
    quad[3] = he_tail[he_prev[t]]
    return True


@njit(**NOALLOC)
def flat_flips(he_next, he_prev, he_tail, he_face, v_he, f_he, v_dead, e_dead, f_dead, counts,
               positions, feat, uv, has_uv, cos_flat, max_passes, tmp, quad, queued):
    """Flip non-feature edges whose two triangles are coplanar to within acos(cos_flat) when
    that raises the smaller of their minimum angles: slivers left in flat regions become
    better triangles without changing the surface. Returns the number of flips.

    The first pass looks at every edge, later ones only at the four outer edges of the quads
    flipped in the pass before (no other edge's pair of triangles changed): ``queued`` is a
    zeroed uint8 array as long as e_dead; queued[e] = p when pass p is to look at e."""
    n_flips = 0
    n1 = tmp[0:3]
    n2 = tmp[3:6]
    for p in range(min(max_passes, 250)):
        changed = 0
        for e in range(e_dead.size):
            if p > 0 and queued[e] != p:
                continue
            if not _flippable_quad(he_next, he_prev, he_tail, he_face, e_dead, feat, e, quad):
                continue
            a, b, c, d = quad[0], quad[1], quad[2], quad[3]
            aa = _cross_at(positions, a, b, c, n1)
            bb = _cross_at(positions, b, a, d, n2)
            if aa <= 0.0 or bb <= 0.0:
                continue
            dot = n1[0] * n2[0] + n1[1] * n2[1] + n1[2] * n2[2]
            if _angle_beyond(dot, aa, bb, cos_flat):
                continue
            before = max(_min_angle_cos(positions, a, b, c), _min_angle_cos(positions, b, a, d))
            after = max(_min_angle_cos(positions, d, c, a), _min_angle_cos(positions, c, d, b))
            if after >= before - 1e-9:
                continue
            # the flipped pair must keep the orientation (a convex quad in the plane)
            ff = _cross_at(positions, d, c, a, n1)
            gg = _cross_at(positions, c, d, b, n2)
            if ff <= 0.0 or gg <= 0.0:
                continue
            _cross_at(positions, a, b, c, tmp[6:9])
            if n1[0] * tmp[6] + n1[1] * tmp[7] + n1[2] * tmp[8] <= 0.0:
                continue
            if n2[0] * tmp[6] + n2[1] * tmp[7] + n2[2] * tmp[8] <= 0.0:
                continue
            if not _can_flip_edge(he_next, he_prev, he_tail, he_face, v_he, f_he, v_dead,
                                  e_dead, f_dead, counts, e):
                continue
            h = 2 * e
            t = h + 1
            if has_uv:
                tp = he_prev[t]
                hp = he_prev[h]
                u0 = uv[tp, 0]
                u1 = uv[tp, 1]
                w0 = uv[hp, 0]
                w1 = uv[hp, 1]
            _flip_edge(he_next, he_prev, he_tail, he_face, v_he, f_he, v_dead, e_dead, f_dead,
                       counts, e)
            if has_uv:
                uv[h, 0] = u0
                uv[h, 1] = u1
                uv[t, 0] = w0
                uv[t, 1] = w1
            for g in (he_next[h], he_prev[h], he_next[t], he_prev[t]):
                queued[g >> 1] = p + 1
            changed += 1
        n_flips += changed
        if changed == 0:
            break
    return n_flips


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
        for k in range(11):
            Q[v, k] = 0.0
    for f in range(f_dead.size):
        if f_dead[f]:
            continue
        h = f_he[f]
        i = he_tail[h]
        h = he_next[h]
        j = he_tail[h]
        k = he_tail[he_next[h]]
        ln2 = _cross_at(pos, i, j, k, fnormal[f])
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
            Q[v, 10] += area
    for v in range(nv):
        w = regularization * Q[v, 10]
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
