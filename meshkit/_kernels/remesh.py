"""Isotropic remeshing passes (Botsch & Kobbelt 2004) over the half-edge arrays.

Each pass is one kernel: split long edges, collapse short ones, flip towards regular valence,
tangential smoothing. Projection back onto the input is done by the caller (igl's AABB tree).
The topology changes go through the compiled operators of ``topology`` (one implementation of
each operator), called, not inlined: these passes run once per iteration, so compile time
matters more than the call overhead.

Per-vertex ``size`` is the target edge length at that vertex (an edge's target is the mean of
its endpoints'); ``feat`` flags feature edges (nonzero: boundary, crease or sharp dihedral);
``vclass`` is SMOOTH (no feature edge), LINE (exactly two) or CORNER (any other number, or a
kink or a tagged corner: never moves, never removed).
"""

import numpy as np
from numba import njit

from . import NOALLOC
from . import topology as tk
from .features import CORNER, LINE, SMOOTH, merge_collapsed_edges
from .flips import flippable_quad
from .geom import dist2, tri_normal
from .layout import E_SLOTS, F_SLOTS, V_SLOTS
from .status import OK, OUT_OF_CAPACITY

# the after-collapse edge rule, compiled once for both collapse passes
_merge_edges = njit(**NOALLOC)(merge_collapsed_edges.py_func)


@njit(**NOALLOC)
def split_long(conn, pos, size, feat, crease, vclass, ratio, start, out):
    """Split every edge longer than ``ratio`` times its target at its midpoint, the halves too
    (edges are visited in slot order, new ones are appended). Returns the edge to resume from
    when capacity ran out, or -1 when done; out[6] counts the splits."""
    he_tail = conn.he_tail
    e_dead = conn.e_dead
    counts = conn.counts
    e = start
    while e < counts[E_SLOTS]:
        if not e_dead[e]:
            a = he_tail[2 * e]
            b = he_tail[2 * e + 1]
            t = ratio * 0.5 * (size[a] + size[b])
            if dist2(pos, a, b) > t * t:
                st = tk.split_edge(conn, e, out)
                if st == OUT_OF_CAPACITY:
                    return e
                if st == OK:
                    m = out[0]
                    for k in range(3):
                        pos[m, k] = 0.5 * (pos[a, k] + pos[b, k])
                    size[m] = 0.5 * (size[a] + size[b])
                    vclass[m] = LINE if feat[e] != 0 else SMOOTH
                    e1 = out[1]
                    feat[e1] = feat[e]
                    crease[e1] = crease[e]
                    for k in (2, 3):
                        if out[k] >= 0:
                            feat[out[k]] = 0
                            crease[out[k]] = 0.0
                    out[6] += 1
                    continue          # look at the shortened edge again
        e += 1
    return -1


@njit(**NOALLOC)
def _move_ok(conn, pos, size, v, other, x, y, z, hi_ratio):
    """Checks of moving vertex v to (x, y, z) as it merges with its neighbour ``other``: no
    edge to another neighbour longer than hi_ratio times its target (``size[v]`` stands for
    the merged vertex's size), and none of v's faces that survive the merge (those without
    ``other``) turning by more than ~60 degrees or becoming degenerate. A kernel of its own
    (not inlined): both collapse passes call it, so it compiles once."""
    he_next = conn.he_next
    he_tail = conn.he_tail
    he_face = conn.he_face
    v_he = conn.v_he
    g0 = v_he[v]
    g = g0
    while True:
        w = he_tail[g ^ 1]
        if w != other:
            t = hi_ratio * 0.5 * (size[v] + size[w])
            dx = pos[w, 0] - x
            dy = pos[w, 1] - y
            dz = pos[w, 2] - z
            if dx * dx + dy * dy + dz * dz > t * t:
                return False
        f = he_face[g]
        if f >= 0:
            k = he_tail[he_next[he_next[g]]]
            if w != other and k != other:
                # normal of (v, w, k) before and with v at (x, y, z)
                n0x, n0y, n0z = tri_normal(pos, pos[v, 0], pos[v, 1], pos[v, 2], w, k)
                n1x, n1y, n1z = tri_normal(pos, x, y, z, w, k)
                d = n0x * n1x + n0y * n1y + n0z * n1z
                nn0 = n0x * n0x + n0y * n0y + n0z * n0z
                nn1 = n1x * n1x + n1y * n1y + n1z * n1z
                # at most ~60 degrees of turning, never a degenerate face
                if nn1 <= 1e-30 * nn0 or d <= 0.0 or d * d < 0.25 * nn0 * nn1:
                    return False
        g = he_next[g ^ 1]
        if g == g0:
            break
    return True


@njit(inline="always")
def _collapse_ok(conn, pos, size, feat, vclass, h, hi_ratio):
    """Checks of moving a = tail(h) into b = tip(h) (a takes b's position): feature rules, no
    resulting edge longer than hi_ratio times its target, no face turning over."""
    he_tail = conn.he_tail
    a = he_tail[h]
    b = he_tail[h ^ 1]
    if vclass[a] == CORNER:
        return False
    if vclass[a] == LINE and feat[h >> 1] == 0:
        return False
    return _move_ok(conn, pos, size, a, b, pos[b, 0], pos[b, 1], pos[b, 2], hi_ratio)


@njit(**NOALLOC)
def collapse_short(conn, pos, size, feat, crease, vclass, lo_ratio, hi_ratio, out):
    """Collapse edges shorter than ``lo_ratio`` times their target into one endpoint (a smooth
    vertex into a feature vertex, a line vertex only along its line), where the checks of
    :func:`_collapse_ok` and the link condition allow. Returns the number of collapses."""
    he_next = conn.he_next
    he_prev = conn.he_prev
    he_tail = conn.he_tail
    e_dead = conn.e_dead
    counts = conn.counts
    n = 0
    for e in range(counts[E_SLOTS]):
        if e_dead[e]:
            continue
        a = he_tail[2 * e]
        b = he_tail[2 * e + 1]
        t = lo_ratio * 0.5 * (size[a] + size[b])
        if dist2(pos, a, b) >= t * t:
            continue
        # move the vertex of lower class (smooth before line): a feature vertex stays put
        first = 2 * e if vclass[a] <= vclass[b] else 2 * e + 1
        for k in range(2):
            h = first if k == 0 else first ^ 1
            if not _collapse_ok(conn, pos, size, feat, vclass, h, hi_ratio):
                continue
            hn = he_next[h]
            tp = he_prev[h ^ 1]
            st = tk.collapse_edge(conn, h, out)
            if st == OK:
                _merge_edges(feat, crease, out, hn >> 1, tp >> 1)
                n += 1
                break
    return n


@njit(inline="always")
def _on_boundary(he_face, he_next, v_he, v):
    g0 = v_he[v]
    g = g0
    while True:
        if he_face[g] < 0:
            return True
        g = he_next[g ^ 1]
        if g == g0:
            return False


@njit(**NOALLOC)
def collapse_valence(conn, pos, size, feat, crease, vclass, val, target, hi_ratio, out, quad):
    """Collapse interior edges between two smooth interior vertices where that lowers the
    total valence deviation of the vertices involved: the survivor gets valence
    val(a) + val(b) - 4, the two opposite vertices lose one each (a 5-5 edge between two
    7s leaves four regular vertices). Such clusters of irregular vertices cannot be undone by
    flips, which only move valence between the four vertices of a quad. The merged vertex
    goes to the midpoint, and the ring checks of :func:`_move_ok` apply to both endpoints
    (no edge longer than ``hi_ratio`` times its target, no face turning by more than ~60
    degrees), so this only happens where the mesh is locally dense enough. ``val`` is kept
    current. ``out``: scratch of the collapse (8), ``quad``: scratch (4). Returns the
    number of collapses."""
    he_next = conn.he_next
    he_prev = conn.he_prev
    he_face = conn.he_face
    v_he = conn.v_he
    counts = conn.counts
    n = 0
    for e in range(counts[E_SLOTS]):
        if not flippable_quad(conn, feat, e, quad):
            continue
        a, b, c, d = quad[0], quad[1], quad[2], quad[3]
        if vclass[a] != SMOOTH or vclass[b] != SMOOTH:
            continue
        before = (abs(val[a] - 6) + abs(val[b] - 6) + abs(val[c] - target[c])
                  + abs(val[d] - target[d]))
        after = (abs(val[a] + val[b] - 10) + abs(val[c] - 1 - target[c])
                 + abs(val[d] - 1 - target[d]))
        if after >= before:
            continue
        inner = True
        for v in (a, b):        # one inlined _on_boundary in a loop (compile time)
            if _on_boundary(he_face, he_next, v_he, v):
                inner = False
                break
        if not inner:
            continue
        # the merged vertex goes to the midpoint (smoothing and projection follow)
        x = 0.5 * (pos[a, 0] + pos[b, 0])
        y = 0.5 * (pos[a, 1] + pos[b, 1])
        z = 0.5 * (pos[a, 2] + pos[b, 2])
        moves = True
        for k in range(2):      # a, then b: one inlined _move_ok in a loop (compile time)
            v, o = (a, b) if k == 0 else (b, a)
            if not _move_ok(conn, pos, size, v, o, x, y, z, hi_ratio):
                moves = False
                break
        if not moves:
            continue
        va = val[a]
        vb = val[b]
        hn = he_next[2 * e]
        tp = he_prev[2 * e + 1]
        if tk.collapse_edge(conn, 2 * e, out) == OK:
            _merge_edges(feat, crease, out, hn >> 1, tp >> 1)
            pos[b, 0] = x
            pos[b, 1] = y
            pos[b, 2] = z
            size[b] = 0.5 * (size[a] + size[b])
            val[b] = va + vb - 4
            val[c] -= 1
            val[d] -= 1
            n += 1
    return n


@njit(**NOALLOC)
def valences(conn, pos, val, target):
    """Valence of every vertex and its ideal valence: 6 inside; on the boundary the number of
    60-degree wedges its face angles sum to, plus one (4 on a straight boundary, 3 at a
    right-angled corner), at least 2 (the angles are summed only at boundary vertices)."""
    he_next = conn.he_next
    he_tail = conn.he_tail
    he_face = conn.he_face
    v_he = conn.v_he
    v_dead = conn.v_dead
    for v in range(v_dead.size):
        if v_dead[v] or v_he[v] < 0:
            continue
        g0 = v_he[v]
        g = g0
        k = 0
        bd = False
        while True:
            k += 1
            if he_face[g] < 0:
                bd = True
            g = he_next[g ^ 1]
            if g == g0:
                break
        val[v] = k
        if not bd:
            target[v] = 6
            continue
        total = 0.0
        while True:
            if he_face[g] >= 0:
                u = he_tail[g ^ 1]
                w = he_tail[he_next[he_next[g]]]
                cx, cy, cz = tri_normal(pos, pos[v, 0], pos[v, 1], pos[v, 2], u, w)
                dot = ((pos[u, 0] - pos[v, 0]) * (pos[w, 0] - pos[v, 0])
                       + (pos[u, 1] - pos[v, 1]) * (pos[w, 1] - pos[v, 1])
                       + (pos[u, 2] - pos[v, 2]) * (pos[w, 2] - pos[v, 2]))
                total += np.arctan2(np.sqrt(cx * cx + cy * cy + cz * cz), dot)
            g = he_next[g ^ 1]
            if g == g0:
                break
        # round() is round-half-even like np.round, and compiles without its ndigits path
        target[v] = max(2, round(total / (np.pi / 3.0)) + 1)


@njit(**NOALLOC)
def edge_lengths(conn, pos, out):
    """Lengths of the live edges in slot order into ``out`` (edge capacity,) float64, each
    sqrt((dx^2 + dy^2) + dz^2) of tail minus tip, as numpy's norm sums it; returns their
    number."""
    he_tail = conn.he_tail
    e_dead = conn.e_dead
    n = 0
    for e in range(conn.counts[E_SLOTS]):
        if e_dead[e]:
            continue
        a = he_tail[2 * e]
        b = he_tail[2 * e + 1]
        dx = pos[a, 0] - pos[b, 0]
        dy = pos[a, 1] - pos[b, 1]
        dz = pos[a, 2] - pos[b, 2]
        out[n] = np.sqrt((dx * dx + dy * dy) + dz * dz)
        n += 1
    return n


@njit(**NOALLOC)
def undo_folds(conn, pos, before, cos_fold, rounds, mark):
    """Put back (to ``before``) the vertices of every live face whose normal turned by more
    than acos(cos_fold) from its normal at ``before`` or became zero, and again, up to
    ``rounds`` times or until no face is turned. Normals are (p1 - p0) x (p2 - p0), p0 the
    tail of the face's f_he; the test is dot(n0, n1) < cos_fold |n0| |n1|, summed in the
    order numpy's einsum / norm use ((x0 y0 + x2 y2) + x1 y1 for the dot, left to right for
    the norms), so it decides exactly as the array version did. ``mark``: (vertex
    capacity,) uint8 scratch. Returns the number of rounds that put vertices back."""
    he_next = conn.he_next
    he_tail = conn.he_tail
    f_he = conn.f_he
    f_dead = conn.f_dead
    nv = conn.counts[V_SLOTS]
    nf = conn.counts[F_SLOTS]
    done = 0
    for _ in range(rounds):
        for v in range(nv):
            mark[v] = 0
        bad_any = False
        for f in range(nf):
            if f_dead[f]:
                continue
            h = f_he[f]
            h1 = he_next[h]
            i = he_tail[h]
            j = he_tail[h1]
            k = he_tail[he_next[h1]]
            # before (m), now (n): one inlined tri_normal in a loop (compile time)
            mx = my = mz = nx = ny = nz = 0.0
            for r in range(2):
                p = before if r == 0 else pos
                x, y, z = tri_normal(p, p[i, 0], p[i, 1], p[i, 2], j, k)
                if r == 0:
                    mx, my, mz = x, y, z
                else:
                    nx, ny, nz = x, y, z
            dot = (mx * nx + mz * nz) + my * ny
            l0 = np.sqrt((mx * mx + my * my) + mz * mz)
            l1 = np.sqrt((nx * nx + ny * ny) + nz * nz)
            if dot < cos_fold * l0 * l1 or not l1 > 0.0:
                bad_any = True
                mark[i] = 1
                mark[j] = 1
                mark[k] = 1
        if not bad_any:
            break
        for v in range(nv):
            if mark[v]:
                for c in range(3):
                    pos[v, c] = before[v, c]
        done += 1
    return done


@njit(**NOALLOC)
def tangential_smooth(conn, pos, feat, vclass, lam, new):
    """One Jacobi step of tangential smoothing into ``new`` (then copied to pos): a smooth
    vertex moves towards the area-weighted mean of its faces' centroids, the displacement
    projected onto its tangent plane (area-weighted normal); a line vertex towards the
    midpoint of its two feature neighbours, along the line; corners stay."""
    he_next = conn.he_next
    he_tail = conn.he_tail
    he_face = conn.he_face
    v_he = conn.v_he
    v_dead = conn.v_dead
    nv = v_dead.size
    for v in range(nv):
        if v_dead[v] or v_he[v] < 0:
            continue
        for k in range(3):
            new[v, k] = pos[v, k]
        if vclass[v] == CORNER:
            continue
        g0 = v_he[v]
        g = g0
        if vclass[v] == LINE:
            n1 = -1
            n2 = -1
            while True:
                if feat[g >> 1] != 0:
                    if n1 < 0:
                        n1 = he_tail[g ^ 1]
                    else:
                        n2 = he_tail[g ^ 1]
                g = he_next[g ^ 1]
                if g == g0:
                    break
            if n1 < 0 or n2 < 0:
                continue
            tx = pos[n2, 0] - pos[n1, 0]
            ty = pos[n2, 1] - pos[n1, 1]
            tz = pos[n2, 2] - pos[n1, 2]
            tt = tx * tx + ty * ty + tz * tz
            if tt <= 0.0:
                continue
            dx = 0.5 * (pos[n1, 0] + pos[n2, 0]) - pos[v, 0]
            dy = 0.5 * (pos[n1, 1] + pos[n2, 1]) - pos[v, 1]
            dz = 0.5 * (pos[n1, 2] + pos[n2, 2]) - pos[v, 2]
            s = lam * (dx * tx + dy * ty + dz * tz) / tt
            new[v, 0] += s * tx
            new[v, 1] += s * ty
            new[v, 2] += s * tz
            continue
        cx = 0.0
        cy = 0.0
        cz = 0.0
        aw = 0.0
        nx = 0.0
        ny = 0.0
        nz = 0.0
        while True:
            if he_face[g] >= 0:
                u = he_tail[g ^ 1]
                w = he_tail[he_next[he_next[g]]]
                fx, fy, fz = tri_normal(pos, pos[v, 0], pos[v, 1], pos[v, 2], u, w)
                ar = np.sqrt(fx * fx + fy * fy + fz * fz)
                nx += fx
                ny += fy
                nz += fz
                cx += ar * (pos[v, 0] + pos[u, 0] + pos[w, 0]) / 3.0
                cy += ar * (pos[v, 1] + pos[u, 1] + pos[w, 1]) / 3.0
                cz += ar * (pos[v, 2] + pos[u, 2] + pos[w, 2]) / 3.0
                aw += ar
            g = he_next[g ^ 1]
            if g == g0:
                break
        nn = np.sqrt(nx * nx + ny * ny + nz * nz)
        if aw <= 0.0 or nn <= 0.0:
            continue
        nx /= nn
        ny /= nn
        nz /= nn
        dx = cx / aw - pos[v, 0]
        dy = cy / aw - pos[v, 1]
        dz = cz / aw - pos[v, 2]
        dn = dx * nx + dy * ny + dz * nz
        new[v, 0] += lam * (dx - dn * nx)
        new[v, 1] += lam * (dy - dn * ny)
        new[v, 2] += lam * (dz - dn * nz)
    for v in range(nv):
        if not v_dead[v] and v_he[v] >= 0:
            for k in range(3):
                pos[v, k] = new[v, k]
