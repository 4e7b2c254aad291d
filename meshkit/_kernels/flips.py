"""Edge-flip passes over triangle pairs: the local-Delaunay (minimum angle) pass and the
valence pass. Both flip only interior non-feature edges between two triangles
(:func:`flippable_quad`) through the topology kernel's flip (its predicate included).

The quad of edge e: halfedge 2e runs a -> b in triangle (a b c), its twin in (b a d); the flip
replaces a-b by c-d, giving triangles (d c a) and (c d b).
"""

from collections import namedtuple

import numpy as np
from numba import njit

from . import NOALLOC
from .geom import angle_beyond, cross_at, min_angle_cos
from .layout import E_SLOTS
from .status import OK
from .topology import flip_edge

# orientation tests of the Delaunay pass
#: each new triangle is non-degenerate and faces like the old triangle (a b c)
ORIENT_EACH = 0
#: each new triangle faces like the sum of the two old normals
ORIENT_SUM = 1

#: Options of :func:`delaunay_flips` (a numba record): cos_dihedral (float, > 0), cos_gate
#: (float, -1: no gate), eps (float), orient (ORIENT_EACH / ORIENT_SUM), max_passes (int),
#: has_uv (bool: carry corner UVs).
FlipOptions = namedtuple("FlipOptions", ["cos_dihedral", "cos_gate", "eps", "orient",
                                         "max_passes", "has_uv"])

# valence flips may bend the surface by this much (cos 20 degrees)
COS_BEND = 0.9396926207859084


@njit(inline="always")
def flippable_quad(conn, feat, e, quad):
    """True if e is a live interior non-feature edge between two triangles; quad = [a, b, c,
    d]: its halfedge 2e runs a -> b in triangle (a b c), its twin in (b a d)."""
    he_next = conn.he_next
    he_prev = conn.he_prev
    he_tail = conn.he_tail
    he_face = conn.he_face
    e_dead = conn.e_dead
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
def delaunay_flips(conn, positions, feat, uv, opts, tmp, quad, queued):
    """Flip interior non-feature edges whose two triangles are coplanar to within
    acos(opts.cos_dihedral) (> 0) when that raises the smaller of their minimum angles by more
    than ``opts.eps`` (in cosine), only where that angle is below acos(opts.cos_gate) (-1:
    everywhere), and the new pair passes the orientation test ``opts.orient`` (ORIENT_EACH or
    ORIENT_SUM). Corner UVs ``uv`` move with their vertices when ``opts.has_uv``. Returns the
    number of flips. ``opts``: a :class:`FlipOptions`.

    The first pass looks at every edge, later ones (up to ``opts.max_passes``) only at the four
    outer edges of the quads flipped in the pass before (no other edge's pair of triangles
    changed): ``queued`` is a zeroed uint8 array as long as e_dead (1 element is enough for
    one pass); queued[e] = p when pass p is to look at e. ``tmp``: 12 floats, ``quad``: 4
    ints of scratch."""
    he_next = conn.he_next
    he_prev = conn.he_prev
    counts = conn.counts
    cos_dihedral = opts.cos_dihedral
    cos_gate = opts.cos_gate
    eps = opts.eps
    orient = opts.orient
    has_uv = opts.has_uv
    n_flips = 0
    n1 = tmp[0:3]
    n2 = tmp[3:6]
    m1 = tmp[6:9]
    m2 = tmp[9:12]
    passes = min(opts.max_passes, 250)
    for p in range(passes):
        changed = 0
        for e in range(counts[E_SLOTS]):
            if p > 0 and queued[e] != p:
                continue
            if not flippable_quad(conn, feat, e, quad):
                continue
            a, b, c, d = quad[0], quad[1], quad[2], quad[3]
            # normals of the old pair (a b c) -> n1, (b a d) -> n2: one inlined cross_at in a
            # loop (compile time)
            aa = bb = 0.0
            for k in range(2):
                if k == 0:
                    aa = cross_at(positions, a, b, c, n1)
                    if aa <= 0.0:
                        break
                else:
                    bb = cross_at(positions, b, a, d, n2)
            if aa <= 0.0 or bb <= 0.0:
                continue
            dot = n1[0] * n2[0] + n1[1] * n2[1] + n1[2] * n2[2]
            if angle_beyond(dot, aa, bb, cos_dihedral):
                continue
            # smallest angles of the old pair (a b c), (b a d), then of the new one (d c a),
            # (c d b): one inlined min_angle_cos in a loop (compile time)
            before = -1.0
            after = -1.0
            for k in range(4):
                if k == 0:
                    i, j, l = a, b, c
                elif k == 1:
                    i, j, l = b, a, d
                elif k == 2:
                    if before < cos_gate:
                        break
                    i, j, l = d, c, a
                else:
                    i, j, l = c, d, b
                mc = min_angle_cos(positions, i, j, l)
                if k < 2:
                    before = max(before, mc)
                else:
                    after = max(after, mc)
            if before < cos_gate or after >= before - eps:
                continue
            # normals of the new pair into m1, m2: ORIENT_EACH, (d c a) and (c d b), each
            # non-degenerate and facing like the old (a b c) (a convex quad in the plane);
            # ORIENT_SUM, (a d c) and (d b c), each facing like n1 + n2. One inlined cross_at
            # in a loop (compile time)
            turned = False
            for k in range(2):
                nk = m1 if k == 0 else m2
                if orient == ORIENT_EACH:
                    if k == 0:
                        i, j, l = d, c, a
                    else:
                        i, j, l = c, d, b
                else:
                    if k == 0:
                        i, j, l = a, d, c
                    else:
                        i, j, l = d, b, c
                mm = cross_at(positions, i, j, l, nk)
                if orient == ORIENT_EACH:
                    if mm <= 0.0 or (nk[0] * n1[0] + nk[1] * n1[1] + nk[2] * n1[2]) <= 0.0:
                        turned = True
                        break
                elif ((nk[0] * n1[0] + nk[1] * n1[1] + nk[2] * n1[2])
                      + (nk[0] * n2[0] + nk[1] * n2[1] + nk[2] * n2[2])) <= 0.0:
                    turned = True
                    break
            if turned:
                continue
            h = 2 * e
            t = h + 1
            u0 = u1 = w0 = w1 = 0.0
            if has_uv:      # the corners the flip moves (read before, written if it flips)
                tp = he_prev[t]
                hp = he_prev[h]
                u0 = uv[tp, 0]
                u1 = uv[tp, 1]
                w0 = uv[hp, 0]
                w1 = uv[hp, 1]
            if flip_edge(conn, e) != OK:      # its predicate refused
                continue
            if has_uv:
                uv[h, 0] = u0
                uv[h, 1] = u1
                uv[t, 0] = w0
                uv[t, 1] = w1
            if p + 1 < passes:
                for g in (he_next[h], he_prev[h], he_next[t], he_prev[t]):
                    queued[g >> 1] = p + 1
            changed += 1
        n_flips += changed
        if changed == 0:
            break
    return n_flips


@njit(**NOALLOC)
def valence_flips(conn, pos, feat, val, target, buf, ibuf):
    """Flip interior non-feature edges between two triangles when that lowers the total
    deviation of the four vertices' valences ``val`` from their targets ``target`` (kept
    current), and the new triangles neither turn over nor bend the surface more than by
    acos(COS_BEND) or the old pair did. ``buf``: 12 floats, ``ibuf``: 4 ints of scratch.
    Returns the flip count."""
    counts = conn.counts
    n1 = buf[0:3]
    n2 = buf[3:6]
    m1 = buf[6:9]
    m2 = buf[9:12]
    quad = ibuf[0:4]
    nflip = 0
    for e in range(counts[E_SLOTS]):
        if not flippable_quad(conn, feat, e, quad):
            continue
        a, b, c, d = quad[0], quad[1], quad[2], quad[3]
        ta = target[a]
        tb = target[b]
        tc = target[c]
        td = target[d]
        before = (abs(val[a] - ta) + abs(val[b] - tb) + abs(val[c] - tc)
                  + abs(val[d] - td))
        after = (abs(val[a] - 1 - ta) + abs(val[b] - 1 - tb) + abs(val[c] + 1 - tc)
                 + abs(val[d] + 1 - td))
        if after >= before:
            continue
        # old faces (a b c), (b a d); new faces (a d c), (d b c) into buf[0:12], 3 floats each
        # (n1, n2, m1, m2): one inlined cross_at in a loop (compile time)
        for k in range(4):
            if k == 0:
                i, j, l = a, b, c
            elif k == 1:
                i, j, l = b, a, d
            elif k == 2:
                i, j, l = a, d, c
            else:
                i, j, l = d, b, c
            cross_at(pos, i, j, l, buf[3 * k:3 * k + 3])
        sx = n1[0] + n2[0]
        sy = n1[1] + n2[1]
        sz = n1[2] + n2[2]
        if m1[0] * sx + m1[1] * sy + m1[2] * sz <= 0.0:
            continue
        if m2[0] * sx + m2[1] * sy + m2[2] * sz <= 0.0:
            continue
        # no flip across a bend: the new pair of triangles may bend by at most 20 degrees, or
        # by no more than the old pair did (so no flip can fold the surface)
        # (dot products written out: an inlined helper per use costs compile time)
        nn_new = ((m1[0] * m1[0] + m1[1] * m1[1] + m1[2] * m1[2])
                  * (m2[0] * m2[0] + m2[1] * m2[1] + m2[2] * m2[2]))
        nn_old = ((n1[0] * n1[0] + n1[1] * n1[1] + n1[2] * n1[2])
                  * (n2[0] * n2[0] + n2[1] * n2[1] + n2[2] * n2[2]))
        if nn_new <= 0.0 or nn_old <= 0.0:
            continue
        c_new = (m1[0] * m2[0] + m1[1] * m2[1] + m1[2] * m2[2]) / np.sqrt(nn_new)
        c_old = (n1[0] * n2[0] + n1[1] * n2[1] + n1[2] * n2[2]) / np.sqrt(nn_old)
        if c_new < min(c_old, COS_BEND):
            continue
        if flip_edge(conn, e) == OK:
            val[a] -= 1
            val[b] -= 1
            val[c] += 1
            val[d] += 1
            nflip += 1
    return nflip
