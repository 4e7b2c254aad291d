"""Greedy quadric-error edge collapse (Garland & Heckbert 1997) over the half-edge arrays: the
collapse loop and its per-edge plan.

Every collapse is the topology kernel's collapse (link condition, boundary rules) plus geometric
checks here (normal deviation, triangle quality, degenerate faces) and the feature rules of
:mod:`.features`: a corner is never removed and never moves; a line vertex only collapses along
its line, into the other endpoint; a smooth vertex collapses into a feature vertex at that
vertex's position, or with a smooth neighbour at the optimal (or requested) position. Quadrics
are :mod:`.quadric`'s, the priority queue is :mod:`.bucketq`'s.
"""

from collections import namedtuple

import numpy as np
from numba import njit

from . import NOALLOC
from .layout import E_SLOTS, F_LIVE
from .features import LINE, NO_KINK, SMOOTH, merge_collapsed_edges, vertex_class
from .geom import angle_beyond, cross_at, quality, sq_edges
from .bucketq import leaf_word, queue_remove, queue_set, queue_update, top
from .nav import prefetch, prefetch_at
from .quadric import Q_AREA, Q_SIZE, q_eval, q_optimal
from .topology import can_collapse_edge, collapse_edge_unchecked

# Compile time (numba's type inference dominates it): the main loop inlines its helpers at
# numba's IR level, which costs ~75 s of cold compile on this machine but runs ~20-35% faster
# than calling them as separately compiled functions (measured both ways). Code outside the
# hot loop (the initial costing, re-insertion, the final flips) calls compiled copies instead,
# so those helpers are compiled once rather than inlined again at every use.
HELPER = {"cache": True, "_nrt": False}


def _compiled(f):
    return njit(**HELPER)(f.py_func)


# Small helpers as compiled copies rather than inlined IR: numba types and lowers them once,
# and LLVM inlines them into every caller (they are linked in as linkonce_odr functions), so
# the loop runs the same code for a fraction of the compile time.
_q_eval = _compiled(q_eval)
_merge_edges = _compiled(merge_collapsed_edges)

PLACE_OPTIMAL, PLACE_MIDPOINT, PLACE_ENDPOINT = 0, 1, 2
INF = np.inf

# columns of the per-edge plan (one 64-byte row per edge)
PLAN_COST = 0          # collapse cost (inf: may not collapse)
PLAN_X = 1             # target position x, y, z in columns 1..3
PLAN_HALFEDGE = 4      # the halfedge that collapses (its tail moves into its tip), -1 none
PLAN_DROPPED = 5       # 1.0: failed a check when popped, out of the queue until re-planned
PLAN_DEFERRED = 6      # 1.0: deferred once for a poor new triangle (soft quality)
PLAN_WIDTH = 8         # one spare column

# status of the main loop
DONE_TARGET, DONE_EXHAUSTED, DONE_BUDGET = 0, 1, 2

# stats: counters accumulated over calls of the loop
STAT_COLLAPSES, STAT_DROPPED, STAT_DEFERRED = 0, 1, 2

# scratch_i (int64): the collapse kernel's out (5 slots), then the corners the UV walk wrote
SI_OUT = 0
SI_WALK = 8
# scratch_f (float64): the survivor's interpolated UV (2 of 3 slots), the ring check's buffers
# (prev normal, first normal, scratch: 9 slots) and state (7 slots, RS_* below), the UVs the
# kept edges take over (4 slots), then (face, new normal) of up to 64 faces (4 floats each)
SF_UV = 3
SF_RING_BUF = 8
SF_RING_STATE = 17
SF_UV_KEEP = 24
SF_NEW_NORMALS = 32
# slots of the ring check's state (offsets from SF_RING_STATE)
RS_HAS_PREV = 0        # a previous face around the survivor exists (its normal in buf[0:3])
RS_HAS_FIRST = 1       # the first face's normal is in buf[3:6]
RS_OPEN = 2            # the ring is open (boundary)
RS_WORST_Q = 3         # worst new squared quality; its square root after the check
RS_PREV_NN = 4         # |prev normal|^2
RS_FIRST_NN = 5        # |first normal|^2
RS_N_NORMALS = 6       # faces in the new-normals list (-1: more than fit)

#: What the loop works on, in normalized coordinates: vertex positions (n_v, 3), face normals
#: (n_f, 3, unnormalized), vertex quadrics (n_v, 11; see .quadric), vertex classes (int8; every
#: vertex with an edge SMOOTH when there are no features).
Surface = namedtuple("Surface", ["positions", "fnormal", "Q", "vclass"])
#: Feature data: feature-edge flags (uint8), crease per edge (float64, 1-element placeholder
#: without creases), sharp vertex tags (bool). The kernels take None instead for a mesh without
#: feature edges, sharp vertices and creases: numba then prunes the feature code (the
#: ``fe is None`` branches), so that specialization never compiles it (a mesh with features
#: compiles its own). (The corner UVs are an argument of :func:`collapse_loop` of their own, for
#: the same reason.)
Features = namedtuple("Features", ["feat", "crease", "sharp_vertex"])
#: Options of the loop: placement (PLACE_*), max_error (mean squared distance,
#: -1: none), cos_max (normal deviation bound), min_quality, cos_fold (fold-over bound),
#: soft_quality (new triangles below it wait once).
LoopOptions = namedtuple("LoopOptions", ["placement", "max_error", "cos_max", "min_quality",
                                         "cos_fold", "soft_quality"])


# ---------------------------------------------------------------------------------------------
# features
# ---------------------------------------------------------------------------------------------

@njit(inline="always")
def _segment_plan(Q, positions, placement, h, a, b, target):
    """(cost, collapsing halfedge) of the edge of h = a -> b between two smooth vertices at a
    point of the edge, written to ``target``: under PLACE_OPTIMAL the minimizer of Q[a] + Q[b]
    on the segment (the error along a + t (b - a) is a parabola in t, through its values at
    t = 0, 1/2 and 1), under PLACE_MIDPOINT the midpoint, under PLACE_ENDPOINT the better
    endpoint (b, then a: then b moves into a, halfedge h ^ 1). One inlined loop with one
    quadric evaluation for all (compile time: the fixed placements are no function of their
    own)."""
    ax, ay, az = positions[a, 0], positions[a, 1], positions[a, 2]
    dx = positions[b, 0] - ax
    dy = positions[b, 1] - ay
    dz = positions[b, 2] - az
    fixed = placement != PLACE_OPTIMAL
    e0 = e1 = em = v = 0.0
    for k in range(4):
        if k == 0:
            x, y, z = ax, ay, az
        elif k == 1:
            if fixed:
                x, y, z = positions[b, 0], positions[b, 1], positions[b, 2]
            else:
                x, y, z = ax + dx, ay + dy, az + dz
        elif k == 2:
            if fixed:
                x = 0.5 * (positions[a, 0] + positions[b, 0])
                y = 0.5 * (positions[a, 1] + positions[b, 1])
                z = 0.5 * (positions[a, 2] + positions[b, 2])
            else:
                x, y, z = ax + 0.5 * dx, ay + 0.5 * dy, az + 0.5 * dz
        else:
            if placement == PLACE_MIDPOINT:
                target[0] = 0.5 * (positions[a, 0] + positions[b, 0])
                target[1] = 0.5 * (positions[a, 1] + positions[b, 1])
                target[2] = 0.5 * (positions[a, 2] + positions[b, 2])
                return em, h
            if placement == PLACE_ENDPOINT:
                if e0 < e1:
                    target[0], target[1], target[2] = ax, ay, az
                    return e0, h ^ 1
                target[0], target[1], target[2] = positions[b, 0], positions[b, 1], positions[b, 2]
                return e1, h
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
            target[0] = ax + t * dx
            target[1] = ay + t * dy
            target[2] = az + t * dz
            x, y, z = target[0], target[1], target[2]
        v = _q_eval(Q, a, b, x, y, z)
        if k == 0:
            e0 = v
        elif k == 1:
            e1 = v
        elif k == 2:
            em = v
    return v, h


@njit(inline="always")
def _smooth_plan(positions, Q, placement, h, a, b, target):
    """(cost, collapsing halfedge) of the edge of h = a -> b between two smooth vertices, its
    target written to ``target``: the quadric's optimum, or a point of the edge
    (:func:`_segment_plan`) under the fixed placements and when the optimum is not usable."""
    # a singular system (flat or cylindrical neighbourhood) or a far-away optimum (the
    # minimum of a nearly degenerate system is numerical, not geometric): the best point
    # of the edge (one inlined copy for both; frequent on rough surfaces, so not a call)
    on_segment = placement != PLACE_OPTIMAL or not q_optimal(Q, a, b, target)
    if not on_segment:
        mx = 0.5 * (positions[a, 0] + positions[b, 0])
        my = 0.5 * (positions[a, 1] + positions[b, 1])
        mz = 0.5 * (positions[a, 2] + positions[b, 2])
        dx = positions[b, 0] - positions[a, 0]
        dy = positions[b, 1] - positions[a, 1]
        dz = positions[b, 2] - positions[a, 2]
        ox = target[0] - mx
        oy = target[1] - my
        oz = target[2] - mz
        on_segment = ox * ox + oy * oy + oz * oz > 4.0 * (dx * dx + dy * dy + dz * dz)
    if on_segment:
        return _segment_plan(Q, positions, placement, h, a, b, target)
    return _q_eval(Q, a, b, target[0], target[1], target[2]), h


@njit(inline="always")
def _smooth_edge_plan(he_tail, positions, Q, placement, e, target):
    """:func:`_edge_plan` of a mesh without features (every vertex of an edge is smooth)."""
    h = 2 * e
    return _smooth_plan(positions, Q, placement, h, he_tail[h], he_tail[h + 1], target)


@njit(inline="always")
def _edge_plan(he_tail, positions, Q, vclass, feat, placement, e, target):
    """Cost, collapsing halfedge and target (written to ``target``) of edge e under the
    feature rules; cost inf when the edge may not collapse.

    Inlined into the initial costing and the main loop (compile time grows with every inlined
    copy: the endpoint costs share one quadric evaluation)."""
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
    if ca == SMOOTH and cb == SMOOTH:
        return _smooth_plan(positions, Q, placement, h, a, b, target)
    # collapse into the better allowed endpoint (one endpoint stays where it is)
    cost_into_b = INF
    cost_into_a = INF
    for k in range(2):
        if a_ok if k == 0 else b_ok:
            v = b if k == 0 else a
            cv = _q_eval(Q, a, b, positions[v, 0], positions[v, 1], positions[v, 2])
            if k == 0:
                cost_into_b = cv
            else:
                cost_into_a = cv
    if cost_into_b <= cost_into_a:
        target[0], target[1], target[2] = positions[b, 0], positions[b, 1], positions[b, 2]
        return cost_into_b, h
    target[0], target[1], target[2] = positions[a, 0], positions[a, 1], positions[a, 2]
    return cost_into_a, h + 1


# ---------------------------------------------------------------------------------------------
# geometric validity of a collapse
# ---------------------------------------------------------------------------------------------

# faces turning by less than this in one collapse are not checked against their outer
# neighbour: a new fold would need a dihedral angle already within 2 degrees of folding
_COS_SMALL_TURN = 0.9993908270190958   # cos(2 degrees)


# squared quality below which a face counts as degenerate (quality 0.01: a cap triangle whose
# apex is 0.6% of its base length off the base, a needle of ~0.3 degrees)
_DEGENERATE_Q2 = 1e-4


@njit(**HELPER)
def _ring_faces_ok(he_next, he_tail, he_face, positions, fnormal, opts, g_start, g_stop, other,
                   target, scratch_f):
    """Check the faces around v = tail(g_start) that survive the collapse (those without
    ``other``), in clockwise order from g_start up to g_stop (exclusive), with v moved to
    (x, y, z) = ``target``: each turns by at most the normal-deviation bound, stays non-degenerate, and
    folds neither onto its outer neighbour nor onto the previous face of the survivor's ring;
    the worst new squared quality goes to ``state`` for the caller's quality rule.
    In ``scratch_f``: the buffers at SF_RING_BUF ([prev normal (3), first normal (3), scratch
    (3)]), the state at SF_RING_STATE (RS_* slots), and from SF_NEW_NORMALS (face, new
    unnormalized normal) per surviving face, 4 floats each, for the caller to store once the
    collapse is done."""
    buf = scratch_f[SF_RING_BUF:SF_RING_BUF + 9]
    state = scratch_f[SF_RING_STATE:SF_RING_STATE + 7]
    new_normals = scratch_f[SF_NEW_NORMALS:]
    x = target[0]
    y = target[1]
    z = target[2]
    cos_max = opts.cos_max
    cos_fold = opts.cos_fold
    tmp = buf[6:9]
    g = g_start
    while g != g_stop:
        f = he_face[g]
        if f < 0:
            state[RS_HAS_PREV] = 0.0    # the ring is open here: no neighbour across it
            state[RS_OPEN] = 1.0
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
                oo = cross_at(positions, v, u, w, tmp)
                dot = tmp[0] * nx + tmp[1] * ny + tmp[2] * nz
                # the normal of a (near-)degenerate face says nothing about the surface: it
                # may turn freely (the fold and quality checks still apply), else a degenerate
                # input triangle could never be collapsed away
                # (the degeneracy test only when it matters: the turn is too large)
                if angle_beyond(dot, oo, nn, cos_max):
                    if oo > _DEGENERATE_Q2 * sq_edges(positions, v, u, w) ** 2 / 12.0:
                        return False
                # fold onto the unchanged neighbour across the edge opposite v
                if oo == 0.0 or angle_beyond(dot, oo, nn, _COS_SMALL_TURN):
                    of = he_face[gn ^ 1]
                    if of >= 0:
                        # the neighbour's normal is cached (faces change only around survivors)
                        gx = fnormal[of, 0]
                        gy = fnormal[of, 1]
                        gz = fnormal[of, 2]
                        gg = gx * gx + gy * gy + gz * gz
                        gd = gx * nx + gy * ny + gz * nz
                        if gg > 0.0 and angle_beyond(gd, gg, nn, cos_fold):
                            # unless that neighbour also touches the collapse (then it moves)
                            # or is degenerate (its normal is noise)
                            k = gn ^ 1
                            p2 = he_tail[he_next[he_next[k]]]
                            if (p2 != v and p2 != other and gg > _DEGENERATE_Q2
                                    * sq_edges(positions, u, w, p2) ** 2 / 12.0):
                                return False
                # fold onto the previous face around the survivor
                if state[RS_HAS_PREV] > 0.0:
                    pd = buf[0] * nx + buf[1] * ny + buf[2] * nz
                    if angle_beyond(pd, state[RS_PREV_NN], nn, cos_fold):
                        return False
                if state[RS_HAS_FIRST] == 0.0:
                    buf[3], buf[4], buf[5] = nx, ny, nz
                    state[RS_FIRST_NN] = nn
                    state[RS_HAS_FIRST] = 1.0
                buf[0], buf[1], buf[2] = nx, ny, nz
                state[RS_PREV_NN] = nn
                state[RS_HAS_PREV] = 1.0
                # quality^2 = 12 |n|^2 / (sum of squared edge lengths)^2
                cx = positions[w, 0] - positions[u, 0]
                cy = positions[w, 1] - positions[u, 1]
                cz = positions[w, 2] - positions[u, 2]
                den = (ax * ax + ay * ay + az * az + bx * bx + by * by + bz * bz
                       + cx * cx + cy * cy + cz * cz)
                q2 = 12.0 * nn / (den * den) if den > 0.0 else 0.0
                if q2 < state[RS_WORST_Q]:
                    state[RS_WORST_Q] = q2
                k = np.int64(state[RS_N_NORMALS])
                if k >= 0:
                    if 4 * k + 4 <= new_normals.size:
                        new_normals[4 * k] = f
                        new_normals[4 * k + 1] = nx
                        new_normals[4 * k + 2] = ny
                        new_normals[4 * k + 3] = nz
                        state[RS_N_NORMALS] = k + 1
                    else:
                        state[RS_N_NORMALS] = -1.0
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
            q = quality(positions[v, 0], positions[v, 1], positions[v, 2],
                         positions[u, 0], positions[u, 1], positions[u, 2],
                         positions[w, 0], positions[w, 1], positions[w, 2])
            worst = min(worst, q)
        g = he_next[g ^ 1]
        if g == g0:
            break
    return worst


@njit(inline="always")
def _collapse_geometry_ok(he_next, he_tail, he_face, positions, fnormal, opts, h, target,
                          scratch_f):
    """Geometric checks of collapsing h = a -> b to (x, y, z) = ``target``, over the survivor's future
    ring: a's faces clockwise after the twin's face, then b's faces clockwise after h's face
    (the two runs meet at the third vertices of the removed triangles). Afterwards the ring
    state's RS_WORST_Q is the worst new triangle quality and the list at SF_NEW_NORMALS holds
    the survivor's faces with their new normals (RS_N_NORMALS of them, -1 if they did not fit).

    Quality rule: a new triangle may be below ``min_quality`` only if the worst triangle
    around the edge (the removed two included) was already worse, so a collapse never lowers
    the worst quality of its neighbourhood below ``min_quality``, but may replace a sliver by
    a better poor triangle. (A rule per face -- each new face at least as good as itself
    before -- trapped input slivers and the collapses around them: on camelhead at 1% it left
    63% of the triangles under 10 degrees and a Hausdorff error 12x pymeshlab's.)"""
    buf = scratch_f[SF_RING_BUF:SF_RING_BUF + 9]
    state = scratch_f[SF_RING_STATE:SF_RING_STATE + 7]
    cos_fold = opts.cos_fold
    min_quality = opts.min_quality
    t = h ^ 1
    a = he_tail[h]
    b = he_tail[t]
    state[RS_HAS_PREV] = 0.0
    state[RS_HAS_FIRST] = 0.0
    state[RS_OPEN] = 0.0
    state[RS_WORST_Q] = 1.0
    state[RS_N_NORMALS] = 0.0
    if not _ring_faces_ok(he_next, he_tail, he_face, positions, fnormal, opts,
                          he_next[he_next[h ^ 1] ^ 1], h, b, target, scratch_f):
        return False
    if not _ring_faces_ok(he_next, he_tail, he_face, positions, fnormal, opts,
                          he_next[he_next[h] ^ 1], t, a, target, scratch_f):
        return False
    # close the ring: last face against the first, unless it is open
    if state[RS_OPEN] == 0.0 and state[RS_HAS_PREV] > 0.0 and state[RS_HAS_FIRST] > 0.0:
        d = buf[0] * buf[3] + buf[1] * buf[4] + buf[2] * buf[5]
        if angle_beyond(d, state[RS_PREV_NN], state[RS_FIRST_NN], cos_fold):
            return False
    state[RS_WORST_Q] = np.sqrt(state[RS_WORST_Q])
    if state[RS_WORST_Q] < min_quality:
        # rare: compare with the worst triangle around the edge now (before the move)
        if state[RS_WORST_Q] < min(_worst_quality_at(he_next, he_tail, he_face, positions, h),
                          _worst_quality_at(he_next, he_tail, he_face, positions, t)):
            return False
    return True


# ---------------------------------------------------------------------------------------------
# corner UVs
# ---------------------------------------------------------------------------------------------

@njit(inline="always")      # into its one caller, _uv_before_collapse (compile time)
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

@njit(**HELPER)
def _uv_before_collapse(he_next, he_prev, he_face, positions, uv, vclass, h, a, b, target,
                        scratch_f, walked):
    """Corner UVs before collapsing h = a -> b to ``target``. Between two smooth vertices
    (returns True): the survivor's UV re-interpolated along the edge at the new position, into
    scratch_f[SF_UV:SF_UV + 2]. Otherwise (returns False): a's corners walk into the tip's
    charts (:func:`_uv_walk_into_tip`, the corners written listed in ``walked``), then the UVs
    that the kept edges of the removed triangles take over go to scratch_f[SF_UV_KEEP:+4]."""
    if vclass[a] == SMOOTH and vclass[b] == SMOOTH:
        x = target[0]
        y = target[1]
        z = target[2]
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
        scratch_f[SF_UV] = (1.0 - s) * uv[ca, 0] + s * uv[cb, 0]
        scratch_f[SF_UV + 1] = (1.0 - s) * uv[ca, 1] + s * uv[cb, 1]
        return True
    _uv_walk_into_tip(he_next, he_prev, he_face, uv, h, walked)
    hp = he_prev[h]
    tn = he_next[h ^ 1]
    scratch_f[SF_UV_KEEP] = uv[hp ^ 1, 0]
    scratch_f[SF_UV_KEEP + 1] = uv[hp ^ 1, 1]
    scratch_f[SF_UV_KEEP + 2] = uv[tn ^ 1, 0]
    scratch_f[SF_UV_KEEP + 3] = uv[tn ^ 1, 1]
    return False


@njit(**HELPER)
def _uv_after_collapse(he_next, he_face, v_he, uv, interp, b, hn, tp, out, scratch_f):
    """Corner UVs after the collapse (see :func:`_uv_before_collapse`): the survivor b's
    corners get the interpolated UV, or the kept edges hn and tp (next(h) and prev(twin h)
    before the collapse) the UVs saved for them."""
    if interp:
        g0 = v_he[b]
        g = g0
        while True:
            if he_face[g] >= 0:
                uv[g, 0] = scratch_f[SF_UV]
                uv[g, 1] = scratch_f[SF_UV + 1]
            g = he_next[g ^ 1]
            if g == g0:
                break
    else:
        if out[1] >= 0:
            uv[hn, 0] = scratch_f[SF_UV_KEEP]
            uv[hn, 1] = scratch_f[SF_UV_KEEP + 1]
        if out[2] >= 0:
            uv[tp, 0] = scratch_f[SF_UV_KEEP + 2]
            uv[tp, 1] = scratch_f[SF_UV_KEEP + 3]


@njit(**HELPER)
def _face_normals_at(he_next, he_prev, he_tail, he_face, v_he, positions, fnormal, v):
    """Unnormalized normals of the faces around v into fnormal (the loop's fallback when the
    ring check's list of new normals overflowed)."""
    g0 = v_he[v]
    g = g0
    while True:
        f = he_face[g]
        if f >= 0:
            cross_at(positions, v, he_tail[g ^ 1], he_tail[he_prev[g]], fnormal[f])
        g = he_next[g ^ 1]
        if g == g0:
            break


_edge_plan_call = _compiled(_edge_plan)
_smooth_edge_plan_call = _compiled(_smooth_edge_plan)


@njit(**NOALLOC)
def init_costs(conn, surf, fe, opts, plan, valid):
    """Cost, target and collapsing halfedge of every live edge; ``valid`` marks the edges that
    may collapse and whose error (mean squared distance) is within ``opts.max_error``, the
    others are marked dropped (PLAN_DROPPED). ``fe``: a :class:`Features`, or None (no
    features). The plan is inlined here (not the compiled copy): a third of this pass's time
    was the call (~170 -> ~115 ms at 2M edges)."""
    he_tail = conn.he_tail
    e_dead = conn.e_dead
    positions = surf.positions
    Q = surf.Q
    vclass = surf.vclass
    placement = opts.placement
    max_error = opts.max_error
    for e in range(conn.counts[E_SLOTS]):
        if e_dead[e]:
            valid[e] = False
            continue
        if fe is None:
            c, hh = _smooth_edge_plan(he_tail, positions, Q, placement, e,
                                      plan[e, PLAN_X:PLAN_X + 3])
        else:
            c, hh = _edge_plan(he_tail, positions, Q, vclass, fe.feat, placement, e,
                               plan[e, PLAN_X:PLAN_X + 3])
        plan[e, PLAN_COST] = c
        plan[e, PLAN_HALFEDGE] = hh
        ok = hh >= 0 and c < INF
        if ok and max_error >= 0.0:
            w = Q[he_tail[2 * e], Q_AREA] + Q[he_tail[2 * e + 1], Q_AREA]
            if w > 0.0 and c / w > max_error:
                ok = False
        valid[e] = ok
        # edges that may not collapse at all right now (features, max_error) wait as dropped
        plan[e, PLAN_DROPPED] = 0.0 if ok else 1.0


@njit(**HELPER)
def _prefetch_steps(he_next, he_tail, he_face, positions, Q, plan, fnormal, vclass, e_next,
                    ga, gb):
    """Two steps of the look-ahead walks around both endpoints of the next candidate (tails of
    ga and gb): start loading what its checks, its collapse and its re-planning will read
    around the ring: the neighbour's whole position + quadric row (both cache lines) and
    class, the plan row of the edge to it, the cached normal of the face after it, and the
    next halfedge's lines (read here one step later). Returns the next halfedges (negative:
    no walk, or the walk came back to the candidate's edge ``e_next``: its ring is done). The
    loop calls this four times per collapse: up to eight steps around each endpoint.

    The walk may run over halfedges the current collapse just removed: removed halfedges keep
    their (in-range) links, so it only ever reads valid memory, and prefetches never change
    results."""
    for _ in range(2):
        if ga >= 0:
            f = he_face[ga]
            if f >= 0:
                prefetch(fnormal, f)
            u = he_tail[ga ^ 1]
            prefetch(vclass, u)
            prefetch(positions, u)
            prefetch_at(Q, u, Q_SIZE - 1)
            prefetch(plan, ga >> 1)
            ga = he_next[ga ^ 1]
            if ga >> 1 == e_next:     # back at the candidate's edge: this ring is done
                ga = -1
            else:
                prefetch(he_next, ga ^ 1)
                prefetch(he_tail, ga ^ 1)
                prefetch(he_face, ga)
        if gb >= 0:
            f = he_face[gb]
            if f >= 0:
                prefetch(fnormal, f)
            u = he_tail[gb ^ 1]
            prefetch(vclass, u)
            prefetch(positions, u)
            prefetch_at(Q, u, Q_SIZE - 1)
            prefetch(plan, gb >> 1)
            gb = he_next[gb ^ 1]
            if gb >> 1 == e_next:     # back at the candidate's edge: this ring is done
                gb = -1
            else:
                prefetch(he_next, gb ^ 1)
                prefetch(he_tail, gb ^ 1)
                prefetch(he_face, gb)
    return ga, gb


# rare path (feature class changes): a compiled copy
_vertex_class_call = _compiled(vertex_class)


@njit(**NOALLOC)
def collapse_loop(conn, surf, fe, uv, queue, plan, opts, target_faces, budget, scratch_i,
                  scratch_f, stats):
    """Collapse the cheapest valid edge until the face count reaches ``target_faces``, the queue
    empties, or ``budget`` collapses were done (for progress reports; call again to go on).
    Returns DONE_TARGET, DONE_EXHAUSTED or DONE_BUDGET.

    ``conn``: the connectivity record (.layout.Conn); ``surf``, ``fe``, ``queue``, ``opts``:
    a :class:`Surface`, :class:`Features` (or None: no features, that specialization has no
    feature code), a :class:`.bucketq.Queue` and a :class:`LoopOptions`. ``uv``:
    the corner UVs ((2 n_e, 2) float64), or None for a mesh without them: numba then prunes
    the UV code (the ``uv is not None`` branches), so that specialization never compiles it
    (a mesh with UVs compiles its own).
    ``plan`` holds one 64-byte row per edge (PLAN_* columns). ``scratch_i`` (8 + 1024 int64)
    and ``scratch_f`` (32 + 4 * 64 float64) are laid out as the SI_* and SF_* slots say.

    Edges that fail the geometric checks when popped are marked dropped and leave the queue;
    they come back when an edge of their survivor's one-ring is re-costed, or when the caller
    re-inserts all dropped edges. ``stats`` accumulates STAT_COLLAPSES, STAT_DROPPED and
    STAT_DEFERRED.

    The loop is bound by memory latency (rings are pointer chains at random places), so while
    one candidate is processed the next one's (the queue's new top) data is prefetched: its
    plan row and halfedges right after the pop, then one more step around both of its
    endpoints at each stage. Same-process A/B on 1.3M-triangle icospheres: 0.87x the time.
    """
    he_next = conn.he_next
    he_prev = conn.he_prev
    he_tail = conn.he_tail
    he_face = conn.he_face
    v_he = conn.v_he
    e_dead = conn.e_dead
    counts = conn.counts
    positions = surf.positions
    fnormal = surf.fnormal
    Q = surf.Q
    vclass = surf.vclass
    ebin = queue.ebin
    qwords = queue.words
    placement = opts.placement
    max_error = opts.max_error
    soft_quality = opts.soft_quality
    out = scratch_i[SI_OUT:SI_OUT + 5]
    walked = scratch_i[SI_WALK:]
    new_normals = scratch_f[SF_NEW_NORMALS:]
    done = 0
    while counts[F_LIVE] > target_faces:
        if done >= budget:
            return DONE_BUDGET
        e = top(queue)
        if e < 0:
            return DONE_EXHAUSTED
        queue_remove(queue, e)
        # the next candidate's data starts loading while this one is processed
        ga_n = -1
        gb_n = -1
        e_next = top(queue)
        if e_next >= 0:
            prefetch(plan, e_next)
            prefetch(he_tail, 2 * e_next)
            prefetch(he_next, 2 * e_next)
            prefetch(he_face, 2 * e_next)
            prefetch(he_prev, 2 * e_next)
        if e_dead[e]:
            continue
        # plans are kept current: an edge is re-planned whenever one of its endpoints moves,
        # gains quadric or changes feature class
        c = plan[e, PLAN_COST]
        h = np.int64(plan[e, PLAN_HALFEDGE])
        if h < 0 or c == INF:
            plan[e, PLAN_DROPPED] = 1.0
            stats[STAT_DROPPED] += 1
            continue
        a = he_tail[h]
        b = he_tail[h ^ 1]
        both_smooth = 1     # without features, every vertex of an edge is smooth
        if fe is not None:
            both_smooth = 1 if (vclass[a] == SMOOTH and vclass[b] == SMOOTH) else 0
        x = plan[e, PLAN_X]
        y = plan[e, PLAN_X + 1]
        z = plan[e, PLAN_X + 2]
        if max_error >= 0.0:
            w = Q[a, Q_AREA] + Q[b, Q_AREA]
            if w > 0.0 and c / w > max_error:
                plan[e, PLAN_DROPPED] = 1.0
                stats[STAT_DROPPED] += 1
                continue
        if not can_collapse_edge(conn, h):
            plan[e, PLAN_DROPPED] = 1.0
            stats[STAT_DROPPED] += 1
            continue
        if e_next >= 0:
            ga_n = np.int64(plan[e_next, PLAN_HALFEDGE])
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
                ga_n, gb_n = _prefetch_steps(he_next, he_tail, he_face, positions, Q, plan,
                                             fnormal, vclass, e_next, ga_n, gb_n)
        if not _collapse_geometry_ok(he_next, he_tail, he_face, positions, fnormal, opts, h,
                                     plan[e, PLAN_X:PLAN_X + 3], scratch_f):
            plan[e, PLAN_DROPPED] = 1.0
            stats[STAT_DROPPED] += 1
            continue
        # a collapse that would leave a poor triangle waits once, behind collapses of similar
        # error that do not (quality is part of the order, never a reason to go below target);
        # the penalty is at least 1.5x so that the key lands in a later bucket (bucketq.KEY_MASK)
        q_new = scratch_f[SF_RING_STATE + RS_WORST_Q]
        if q_new < soft_quality and plan[e, PLAN_DEFERRED] == 0.0:
            plan[e, PLAN_DEFERRED] = 1.0
            pen = 1.5 + 10.0 * (soft_quality - q_new) / soft_quality
            queue_set(queue, e, (c + 1e-14) * pen)   # e was popped
            stats[STAT_DEFERRED] += 1
            continue
        # corner UVs: into the tip's charts, or re-interpolated at the new position
        # (compiled helpers: meshes without UVs never call them)
        interp = False
        if uv is not None:
            interp = _uv_before_collapse(he_next, he_prev, he_face, positions, uv, vclass, h, a,
                                         b, plan[e, PLAN_X:PLAN_X + 3], scratch_f, walked)
        hn = he_next[h]
        hp = he_prev[h]
        tp = he_prev[h ^ 1]
        f1 = he_face[h]
        f2 = he_face[h ^ 1]
        c_v = he_tail[hp] if f1 >= 0 else -1
        d_v = he_tail[tp] if f2 >= 0 else -1
        ga_n, gb_n = _prefetch_steps(he_next, he_tail, he_face, positions, Q, plan, fnormal,
                                     vclass, e_next, ga_n, gb_n)
        collapse_edge_unchecked(conn, h, out)
        done += 1
        stats[STAT_COLLAPSES] += 1
        positions[b, 0] = x
        positions[b, 1] = y
        positions[b, 2] = z
        for k in range(Q_SIZE):
            Q[b, k] += Q[a, k]
        # merged edges keep the features of both (the one after-collapse rule)
        if fe is not None:
            _merge_edges(fe.feat, fe.crease, out, hn >> 1, tp >> 1)
        for k in range(1, 3):
            if out[k] >= 0:
                queue_remove(queue, out[k])
        if uv is not None:
            _uv_after_collapse(he_next, he_face, v_he, uv, interp, b, hn, tp, out, scratch_f)
        ga_n, gb_n = _prefetch_steps(he_next, he_tail, he_face, positions, Q, plan, fnormal,
                                     vclass, e_next, ga_n, gb_n)
        # cached normals of the faces that moved with the survivor: those the geometry check
        # computed (the same expression, so the same values), or computed again
        n_new = np.int64(scratch_f[SF_RING_STATE + RS_N_NORMALS])
        if n_new >= 0:
            for k in range(n_new):
                f = np.int64(new_normals[4 * k])
                fnormal[f, 0] = new_normals[4 * k + 1]
                fnormal[f, 1] = new_normals[4 * k + 2]
                fnormal[f, 2] = new_normals[4 * k + 3]
        else:
            _face_normals_at(he_next, he_prev, he_tail, he_face, v_he, positions, fnormal, b)
        ga_n, gb_n = _prefetch_steps(he_next, he_tail, he_face, positions, Q, plan, fnormal,
                                     vclass, e_next, ga_n, gb_n)
        # new plans for the survivor's edges, then for those of the third vertices of the
        # removed triangles if losing an edge changed their feature class (two smooth
        # endpoints have no feature edge: no class can change): one re-planning in a loop
        # rather than several copies, it is the largest part of this kernel to compile
        # (one call site of the compiled class rule, with an int64 vertex: one specialization)
        features_involved = False
        if fe is not None:
            features_involved = both_smooth == 0
        for k in range(3):
            if k == 0:
                w = np.int64(b)
            else:
                if not features_involved:
                    break
                w = c_v if k == 1 else d_v
                if w < 0:
                    continue
            if fe is not None:
                if features_involved:
                    cw = _vertex_class_call(conn, positions, fe.feat, fe.sharp_vertex, NO_KINK,
                                            w)
                    if k > 0 and cw == vclass[w]:
                        continue
                    vclass[w] = cw
            # new plan and queue key for every edge at w (written out here, not an inlined
            # helper: numba copies an inlined function's IR block by block with its whole
            # scope, so a large inlined helper costs seconds of compile)
            g0 = v_he[w]
            g = g0
            while True:
                prefetch(ebin, g >> 1)
                g = he_next[g ^ 1]
                if g == g0:
                    break
            while True:
                ee = g >> 1
                if ebin[ee] >= 0:
                    prefetch(qwords, leaf_word(queue, ee))
                if fe is None:
                    cc, hh = _smooth_edge_plan(he_tail, positions, Q, placement, ee,
                                               plan[ee, PLAN_X:PLAN_X + 3])
                else:
                    cc, hh = _edge_plan(he_tail, positions, Q, vclass, fe.feat, placement, ee,
                                        plan[ee, PLAN_X:PLAN_X + 3])
                plan[ee, PLAN_COST] = cc
                plan[ee, PLAN_HALFEDGE] = hh
                plan[ee, PLAN_DEFERRED] = 0.0
                keep = hh >= 0 and cc < INF
                if keep:
                    plan[ee, PLAN_DROPPED] = 0.0
                queue_update(queue, ee, cc, keep)
                g = he_next[g ^ 1]
                if g == g0:
                    break
    return DONE_TARGET


@njit(**NOALLOC)
def reinsert_dropped(conn, surf, fe, placement, queue, plan):
    """Put every dropped live edge back into the queue (re-costed). Returns how many."""
    e_dead = conn.e_dead
    n = 0
    for e in range(conn.counts[E_SLOTS]):
        if e_dead[e] or plan[e, PLAN_DROPPED] == 0.0:
            continue
        plan[e, PLAN_DROPPED] = 0.0
        if fe is None:
            c, hh = _smooth_edge_plan_call(conn.he_tail, surf.positions, surf.Q, placement, e,
                                           plan[e, PLAN_X:PLAN_X + 3])
        else:
            c, hh = _edge_plan_call(conn.he_tail, surf.positions, surf.Q, surf.vclass, fe.feat,
                                    placement, e, plan[e, PLAN_X:PLAN_X + 3])
        plan[e, PLAN_COST] = c
        plan[e, PLAN_HALFEDGE] = hh
        if hh >= 0 and c < INF:
            queue_set(queue, e, c)
            n += 1
    return n
