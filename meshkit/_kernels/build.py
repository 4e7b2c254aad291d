"""Kernels that build half-edge connectivity from a flat face list.

The face list is ``corners`` (all face vertex indices, face after face) and ``face_start``
(offsets, ``n_faces + 1`` long). A *corner* ``i`` is also the directed edge from ``corners[i]`` to
the next corner of its face; it becomes one face halfedge.
"""

import numpy as np
from numba import njit

from .nav import find_root


@njit(cache=True)
def face_flags(corners, face_start, seen, flags):
    """Per face a flag: 0 fine, 1 fewer than 3 corners, 2 a vertex repeated in the face.
    Returns the number of flagged faces, or -1 when a face has more than 8 corners and ``seen``
    is empty (call again with a full one).

    Faces of up to 8 corners compare their corners pairwise. A larger face stamps each vertex
    with the last face that used it in ``seen`` ((n_vertices,) int64, filled with -1), so the
    pass stays linear in the number of corners (a face of 10^6 corners costs 10^6 steps, not
    10^12).
    """
    n_bad = 0
    for f in range(face_start.size - 1):
        a = face_start[f]
        b = face_start[f + 1]
        flag = 1 if b - a < 3 else 0
        if b - a == 3:   # the common case, without loops
            c0 = corners[a]
            c1 = corners[a + 1]
            c2 = corners[a + 2]
            if c0 == c1 or c1 == c2 or c0 == c2:
                flag = 2
        elif b - a <= 8:
            for i in range(a + 1, b):
                for j in range(a, i):
                    if corners[j] == corners[i] and flag == 0:
                        flag = 2
        else:
            if seen.size == 0:
                return -1
            for i in range(a, b):
                ci = corners[i]
                if seen[ci] == f and flag == 0:
                    flag = 2
                seen[ci] = f
        flags[f] = flag
        if flag:
            n_bad += 1
    return n_bad


@njit(cache=True)
def clean_faces(corners, face_start, n_vertices):
    """Drop cyclically repeated consecutive vertices; drop faces left degenerate (fewer than 3
    corners, or a vertex still repeated: linear, with a last-face stamp per vertex).

    Returns (new_corners, new_face_start, kept_corner_index, kept_face_index).
    """
    n_faces = face_start.size - 1
    seen = np.empty(n_vertices, np.int64)
    for v in range(n_vertices):
        seen[v] = -1
    out = np.empty(corners.size, np.int32)
    kept_c = np.empty(corners.size, np.int64)
    starts = np.empty(n_faces + 1, np.int64)
    kept_f = np.empty(n_faces, np.int64)
    nc = 0
    nf = 0
    starts[0] = 0
    for f in range(n_faces):
        a = face_start[f]
        b = face_start[f + 1]
        begin = nc
        for i in range(a, b):
            prev_i = i - 1 if i > a else b - 1
            if corners[i] != corners[prev_i] or b - a == 1:
                out[nc] = corners[i]
                kept_c[nc] = i
                nc += 1
        ok = nc - begin >= 3
        if ok:
            for i in range(begin, nc):
                if seen[out[i]] == f:
                    ok = False
                    break
                seen[out[i]] = f
        if ok:
            kept_f[nf] = f
            nf += 1
            starts[nf] = nc
        else:
            nc = begin
    return out[:nc].copy(), starts[: nf + 1].copy(), kept_c[:nc].copy(), kept_f[:nf].copy()


@njit(cache=True)
def pair_halfedges(corners, face_start, n_vertices, twin, problems, scratch):
    """Match each directed edge u->v (corner i and the next corner of its face) with one v->u.

    An undirected edge is manifold when it carries at most one u->v and at most one v->u. For a
    non-manifold one, its lowest corner is written to ``problems`` and none of its halfedges is
    paired (they become boundary: the surface is cut open along that edge).

    Directed edges are bucketed by their lower vertex with a counting sort, so both directions of
    an edge land in the same small, contiguous bucket; ``scratch`` ((2 * n_corners,) int32) holds
    the buckets, each entry the corner and the other vertex side by side. Returns
    (number of problems, number of corners left unpaired).
    """
    nc = corners.size
    n_faces = face_start.size - 1
    bucket = np.empty(n_vertices + 1, np.int32)
    for m in range(n_vertices + 1):
        bucket[m] = 0
    for f in range(n_faces):
        a = face_start[f]
        b = face_start[f + 1]
        u = corners[b - 1]
        for i in range(a, b):
            v = corners[i]
            bucket[min(u, v)] += 1
            u = v
    s = 0
    for m in range(n_vertices):
        s += bucket[m]
        bucket[m] = s          # end of bucket m; the filling below moves it to the start
    bucket[n_vertices] = nc
    # back to front, so every bucket holds its corners in increasing order
    for f in range(n_faces - 1, -1, -1):
        a = face_start[f]
        b = face_start[f + 1]
        v = corners[a]
        for i in range(b - 1, a - 1, -1):
            u = corners[i]
            if u < v:
                k = bucket[u] - 1
                bucket[u] = k
                scratch[2 * k] = v
            else:
                k = bucket[v] - 1
                bucket[v] = k
                scratch[2 * k] = -u - 1   # the w -> lower direction
            scratch[2 * k + 1] = i
            twin[i] = -1
            v = u
    done = -n_vertices - 2  # marks entries already handled as part of an earlier group
    n_problems = 0
    n_paired = 0
    for m in range(n_vertices):
        s = bucket[m]
        e = bucket[m + 1]
        for k in range(s, e):
            o = scratch[2 * k]
            if o == done:
                continue
            w = o if o >= 0 else -o - 1
            n_fwd = 0
            n_bwd = 0
            fwd = -1
            bwd = -1
            for k2 in range(k, e):
                o2 = scratch[2 * k2]
                if o2 == w:
                    n_fwd += 1
                    fwd = scratch[2 * k2 + 1]
                elif o2 == -w - 1:
                    n_bwd += 1
                    bwd = scratch[2 * k2 + 1]
                else:
                    continue
                scratch[2 * k2] = done
            if n_fwd > 1 or n_bwd > 1:
                # a bucket is in corner order: its entry k is the group's lowest corner
                problems[n_problems] = scratch[2 * k + 1]
                n_problems += 1
            elif n_fwd == 1 and n_bwd == 1:
                twin[fwd] = bwd
                twin[bwd] = fwd
                n_paired += 1
    return n_problems, nc - 2 * n_paired


@njit(cache=True)
def vertex_fans(corners, face_start, twin, n_vertices, fan_vertex):
    """Group the corners around each vertex into fans (edge-connected sets of faces).

    Corner i joins corner twin[p] for the previous corner p of its face (the next face around
    the same vertex). The first fan of each vertex keeps the vertex index, every further fan
    gets a new index n_vertices, n_vertices + 1, ... written to ``fan_vertex``. Returns the
    origin vertex of every new index.
    """
    nc = corners.size
    parent = np.empty(nc, np.int32)
    root_vertex = np.empty(nc, np.int32)
    for i in range(nc):
        parent[i] = i
        root_vertex[i] = -1
    for f in range(face_start.size - 1):
        a = face_start[f]
        b = face_start[f + 1]
        p = b - 1
        for i in range(a, b):
            j = twin[p]
            p = i
            if j != -1:
                r1 = find_root(parent, i)
                r2 = find_root(parent, j)
                if r1 != r2:
                    if r1 < r2:
                        parent[r2] = r1
                    else:
                        parent[r1] = r2
    claimed = np.empty(n_vertices, np.bool_)
    for v in range(n_vertices):
        claimed[v] = False
    extra = np.empty(nc, np.int32)
    n_extra = 0
    for i in range(nc):
        r = find_root(parent, i)
        if root_vertex[r] == -1:
            v = corners[i]
            if not claimed[v]:
                claimed[v] = True
                root_vertex[r] = v
            else:
                root_vertex[r] = n_vertices + n_extra
                extra[n_extra] = v
                n_extra += 1
        fan_vertex[i] = root_vertex[r]
    return extra[:n_extra].copy()


@njit(cache=True)
def assemble(tail, face_start, twin, n_vertices,
             he_next, he_prev, he_tail, he_face, v_he, f_he, corner_he):
    """Write the half-edge arrays; return the number of vertices with more than one boundary
    halfedge leaving them (0 for a manifold input; the arrays are then complete and valid up to
    closed extra fans, see :func:`count_bad_fans`).

    Edges are numbered in order of first corner; the face halfedge of corner i is 2e (or 2e+1
    for the second face of an edge); an unpaired corner's twin 2e+1 is a boundary halfedge.
    ``v_he`` must come in filled with -1. One pass over the faces numbers their corners and
    writes their halfedges (a corner's twin, when it comes first, is numbered already).
    """
    n_faces = face_start.size - 1
    e = 0
    n_unpaired = 0
    for f in range(n_faces):
        a = face_start[f]
        b = face_start[f + 1]
        for i in range(a, b):
            j = twin[i]
            if j == -1:
                corner_he[i] = 2 * e
                e += 1
                n_unpaired += 1
            elif i < j:
                corner_he[i] = 2 * e
                e += 1
            else:
                corner_he[i] = corner_he[j] + 1
        first = corner_he[a]
        f_he[f] = first
        prev_h = corner_he[b - 1]
        h = first
        for i in range(a, b):
            nh = corner_he[i + 1] if i + 1 < b else first
            he_tail[h] = tail[i]
            he_face[h] = f
            he_next[h] = nh
            he_prev[h] = prev_h
            v_he[tail[i]] = h
            prev_h = h
            h = nh
    if n_unpaired == 0:
        return 0
    n_bnd = np.empty(n_vertices, np.int32)
    for v in range(n_vertices):
        n_bnd[v] = 0
    for f in range(n_faces):
        a = face_start[f]
        b = face_start[f + 1]
        for i in range(a, b):
            if twin[i] == -1:
                bh = corner_he[i] ^ 1
                t = tail[i + 1] if i + 1 < b else tail[a]
                he_tail[bh] = t
                he_face[bh] = -1
                v_he[t] = bh
                n_bnd[t] += 1
    n_multi = 0
    for v in range(n_vertices):
        if n_bnd[v] > 1:
            n_multi += 1
    if n_multi:
        return n_multi
    for i in range(tail.size):
        if twin[i] == -1:
            bh = corner_he[i] ^ 1
            nb = v_he[tail[i]]
            he_next[bh] = nb
            he_prev[nb] = bh
    return 0


@njit(cache=True)
def count_bad_fans(he_next, he_tail, v_he):
    """0 when the rotation from every vertex's ``v_he`` visits all its outgoing halfedges,
    else the number of halfedges these rotations miss (those of the vertices whose faces form
    several fans).

    On arrays :func:`assemble` completed, h -> next(twin(h)) permutes the halfedges and keeps
    their tail, so the rotations are disjoint cycles and one walk of at most n_halfedges steps
    decides.
    """
    nh = he_tail.size
    total = 0
    for v in range(v_he.size):
        h0 = v_he[v]
        if h0 < 0:
            continue
        h = h0
        while total <= nh:
            total += 1
            h = he_next[h ^ 1]
            if h == h0:
                break
    return nh - total if total <= nh else nh


@njit(cache=True)
def find_halfedges(he_next, he_tail, v_he, us, vs, out):
    """out[k] = the halfedge from us[k] to vs[k], or -1."""
    for k in range(us.size):
        u = us[k]
        v = vs[k]
        out[k] = -1
        h0 = v_he[u]
        if h0 < 0:
            continue
        h = h0
        while True:
            if he_tail[h ^ 1] == v:
                out[k] = h
                break
            h = he_next[h ^ 1]
            if h == h0:
                break
