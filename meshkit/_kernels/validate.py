"""Validation of the half-edge invariants over raw arrays (see docs/conventions.md)."""

import numpy as np
from numba import njit

from .layout import E_LIVE, F_LIVE, V_LIVE
from .status import (BOUNDARY_VERTEX_HALFEDGE, COUNT_MISMATCH, DANGLING_REFERENCE,
                     DOUBLE_BOUNDARY_EDGE, FACE_HALFEDGE, FACE_LOOP, ISOLATED_VERTEX_HAS_EDGES,
                     MULTI_EDGE, NEXT_FACE_MISMATCH, NEXT_PREV_MISMATCH, NEXT_TAIL_MISMATCH,
                     NONMANIFOLD_VERTEX, OK, SELF_LOOP_EDGE, SHORT_FACE, VERTEX_HALFEDGE)


@njit(cache=True)
def validate(conn, out):
    """Check every invariant; return a status code, the element in out[0] (and a kind-specific
    second element in out[1]).

    Element kinds by status: halfedge for the 1x codes before VERTEX_HALFEDGE, vertex for
    VERTEX_HALFEDGE / BOUNDARY_VERTEX_HALFEDGE / NONMANIFOLD_VERTEX / MULTI_EDGE /
    ISOLATED_VERTEX_HAS_EDGES, face for FACE_HALFEDGE / SHORT_FACE / FACE_LOOP, and for
    COUNT_MISMATCH out[0] is 0 vertices, 1 edges, 2 faces with out[1] the live count found.
    ``conn`` (:class:`.layout.Conn`) holds the arrays sliced to the slots in use.
    """
    he_next, he_prev, he_tail, he_face = conn.he_next, conn.he_prev, conn.he_tail, conn.he_face
    v_he, f_he, counts = conn.v_he, conn.f_he, conn.counts
    v_dead, e_dead, f_dead = conn.v_dead, conn.e_dead, conn.f_dead
    nv = v_dead.size
    ne = e_dead.size
    nf = f_dead.size
    nh = 2 * ne
    out[0] = -1
    out[1] = -1
    # live counts
    live_v = 0
    for v in range(nv):
        if not v_dead[v]:
            live_v += 1
    live_e = 0
    for e in range(ne):
        if not e_dead[e]:
            live_e += 1
    live_f = 0
    for f in range(nf):
        if not f_dead[f]:
            live_f += 1
    if live_v != counts[V_LIVE]:
        out[0] = 0
        out[1] = live_v
        return COUNT_MISMATCH
    if live_e != counts[E_LIVE]:
        out[0] = 1
        out[1] = live_e
        return COUNT_MISMATCH
    if live_f != counts[F_LIVE]:
        out[0] = 2
        out[1] = live_f
        return COUNT_MISMATCH
    # halfedges
    for h in range(nh):
        if e_dead[h >> 1]:
            continue
        out[0] = h
        n = he_next[h]
        p = he_prev[h]
        if n < 0 or n >= nh or p < 0 or p >= nh:
            return DANGLING_REFERENCE
        if e_dead[n >> 1] or e_dead[p >> 1]:
            return DANGLING_REFERENCE
        t = he_tail[h]
        if t < 0 or t >= nv or v_dead[t]:
            return DANGLING_REFERENCE
        f = he_face[h]
        if f < -1 or f >= nf:
            return DANGLING_REFERENCE
        if f >= 0 and f_dead[f]:
            return DANGLING_REFERENCE
    for h in range(nh):
        if e_dead[h >> 1]:
            continue
        out[0] = h
        n = he_next[h]
        if he_prev[n] != h or he_next[he_prev[h]] != h:
            return NEXT_PREV_MISMATCH
        if he_face[n] != he_face[h]:
            return NEXT_FACE_MISMATCH
        if he_tail[n] != he_tail[h ^ 1]:
            return NEXT_TAIL_MISMATCH
        if (h & 1) == 0:
            if he_tail[h] == he_tail[h ^ 1]:
                return SELF_LOOP_EDGE
            if he_face[h] < 0 and he_face[h ^ 1] < 0:
                return DOUBLE_BOUNDARY_EDGE
    # vertices
    n_out = np.zeros(nv, np.int32)
    n_bnd = np.zeros(nv, np.int32)
    for h in range(nh):
        if e_dead[h >> 1]:
            continue
        n_out[he_tail[h]] += 1
        if he_face[h] < 0:
            n_bnd[he_tail[h]] += 1
    stamp = np.full(nv, -1, np.int64)
    for v in range(nv):
        if v_dead[v]:
            continue
        out[0] = v
        h = v_he[v]
        if h == -1:
            if n_out[v] > 0:
                return ISOLATED_VERTEX_HAS_EDGES
            continue
        if h < 0 or h >= nh or e_dead[h >> 1]:
            out[1] = h
            return DANGLING_REFERENCE
        if he_tail[h] != v:
            out[1] = h
            return VERTEX_HALFEDGE
        if n_bnd[v] > 1:
            return NONMANIFOLD_VERTEX
        if n_bnd[v] == 1 and he_face[h] >= 0:
            out[1] = h
            return BOUNDARY_VERTEX_HALFEDGE
        k = 0
        g = h
        while True:
            w = he_tail[g ^ 1]
            if stamp[w] == v:
                out[1] = w
                return MULTI_EDGE
            stamp[w] = v
            k += 1
            g = he_next[g ^ 1]
            if g == h or k > n_out[v]:
                break
        if k != n_out[v]:
            out[1] = k
            return NONMANIFOLD_VERTEX
    # faces
    n_side = np.zeros(nf, np.int32)
    for h in range(nh):
        if e_dead[h >> 1]:
            continue
        if he_face[h] >= 0:
            n_side[he_face[h]] += 1
    for f in range(nf):
        if f_dead[f]:
            continue
        out[0] = f
        h = f_he[f]
        if h < 0 or h >= nh or e_dead[h >> 1]:
            out[1] = h
            return DANGLING_REFERENCE
        if he_face[h] != f:
            out[1] = h
            return FACE_HALFEDGE
        k = 0
        g = h
        while True:
            k += 1
            g = he_next[g]
            if g == h or k > n_side[f]:
                break
        if k != n_side[f]:
            out[1] = k
            return FACE_LOOP
        if k < 3:
            out[1] = k
            return SHORT_FACE
    out[0] = -1
    return OK
