"""Read-only traversal kernels: face loops, boundary loops, components."""

import numpy as np
from numba import njit


@njit(cache=True)
def face_loops(he_next, f_he, f_dead):
    """Halfedges of every live face in loop order starting at f_he, as CSR.

    Returns (face_ids, offsets, halfedges): face ``face_ids[i]`` owns
    ``halfedges[offsets[i]:offsets[i+1]]``.
    """
    nf = f_dead.size
    n_live = 0
    total = 0
    for f in range(nf):
        if f_dead[f]:
            continue
        n_live += 1
        h0 = f_he[f]
        h = h0
        while True:
            total += 1
            h = he_next[h]
            if h == h0:
                break
    face_ids = np.empty(n_live, np.int32)
    offsets = np.empty(n_live + 1, np.int64)
    halfedges = np.empty(total, np.int32)
    k = 0
    i = 0
    offsets[0] = 0
    for f in range(nf):
        if f_dead[f]:
            continue
        face_ids[i] = f
        h0 = f_he[f]
        h = h0
        while True:
            halfedges[k] = h
            k += 1
            h = he_next[h]
            if h == h0:
                break
        i += 1
        offsets[i] = k
    return face_ids, offsets, halfedges


@njit(cache=True)
def boundary_loops(he_next, he_face, e_dead):
    """Every boundary loop as CSR (offsets, halfedges), each loop starting at its lowest
    halfedge, loops ordered by that halfedge."""
    nh = he_face.size
    seen = np.empty(nh, np.bool_)
    total = 0
    for h in range(nh):
        seen[h] = False
        if not e_dead[h >> 1] and he_face[h] < 0:
            total += 1
    halfedges = np.empty(total, np.int32)
    offsets = np.empty(total + 1, np.int64)
    offsets[0] = 0
    k = 0
    n_loops = 0
    for h0 in range(nh):
        if e_dead[h0 >> 1] or he_face[h0] >= 0 or seen[h0]:
            continue
        h = h0
        while True:
            seen[h] = True
            halfedges[k] = h
            k += 1
            h = he_next[h]
            if h == h0 or seen[h]:
                break
        n_loops += 1
        offsets[n_loops] = k
    return offsets[: n_loops + 1].copy(), halfedges


@njit(cache=True)
def vertex_components(he_tail, e_dead, v_dead):
    """Connected-component label per vertex (-1 for dead vertices), labels 0..n-1 in order of
    the lowest vertex. Returns (labels, n_components)."""
    nv = v_dead.size
    parent = np.empty(nv, np.int32)
    labels = np.empty(nv, np.int32)
    for v in range(nv):
        parent[v] = v
        labels[v] = -1
    ne = e_dead.size
    for e in range(ne):
        if e_dead[e]:
            continue
        a = he_tail[2 * e]
        b = he_tail[2 * e + 1]
        while parent[a] != a:
            parent[a] = parent[parent[a]]
            a = parent[a]
        while parent[b] != b:
            parent[b] = parent[parent[b]]
            b = parent[b]
        if a != b:
            if a < b:
                parent[b] = a
            else:
                parent[a] = b
    n = 0
    for v in range(nv):
        if v_dead[v]:
            continue
        r = v
        while parent[r] != r:
            r = parent[r]
        if labels[r] == -1:
            labels[r] = n
            n += 1
        labels[v] = labels[r]
    return labels, n


@njit(cache=True)
def bounds(p, v_dead, lo, hi):
    """Per-coordinate minimum and maximum of the live points p[v] (not v_dead[v]) into lo and
    hi; zeros when there is none. One pass: numpy's min/max along axis 0 of an (n, 3) array
    take ~10x longer (and masking the dead ones first copies the array)."""
    first = True
    for r in range(3):
        lo[r] = 0.0
        hi[r] = 0.0
    for v in range(p.shape[0]):
        if v_dead[v]:
            continue
        for r in range(3):
            x = p[v, r]
            if first or x < lo[r]:
                lo[r] = x
            if first or x > hi[r]:
                hi[r] = x
        first = False
