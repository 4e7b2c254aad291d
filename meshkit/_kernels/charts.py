"""UV charts: faces joined across edges whose two sides carry the same corner UVs."""

import numpy as np
from numba import njit

from .nav import find_root


@njit(cache=True)
def uv_islands(he_next, he_face, e_dead, u, v, tol, face_pos, labels, seam):
    """Union-find of faces over the interior edges whose corner UVs agree on both sides.

    he_next, he_face : (n_halfedge_slots,) int32; e_dead : (n_edge_slots,) bool; u, v :
    (n_halfedge_slots,) float64 corner UVs; face_pos : (n_face_slots,) int64, the compact index
    of each live face (-1 for dead); labels : (n_live_faces,) int64 output, island 0, 1, ... in
    order of first face; seam : (n_edge_slots,) bool output, True on seam edges (interior edges
    whose UVs differ by more than tol, or are NaN). Returns the number of islands.
    """
    n = labels.size
    parent = np.empty(n, np.int64)
    for i in range(n):
        parent[i] = i
    for e in range(e_dead.size):
        seam[e] = False
        if e_dead[e]:
            continue
        h = 2 * e
        t = h + 1
        fh = he_face[h]
        ft = he_face[t]
        if fh < 0 or ft < 0:
            continue
        a = h
        b = he_next[t]          # the same vertex (tail of h) seen from the other face
        c = he_next[h]
        d = t                   # the tip of h seen from the other face
        if (abs(u[a] - u[b]) <= tol and abs(v[a] - v[b]) <= tol
                and abs(u[c] - u[d]) <= tol and abs(v[c] - v[d]) <= tol):
            ra = find_root(parent, face_pos[fh])
            rb = find_root(parent, face_pos[ft])
            if ra != rb:
                if ra < rb:
                    parent[rb] = ra
                else:
                    parent[ra] = rb
        else:
            seam[e] = True
    k = 0
    for i in range(n):
        r = find_root(parent, i)
        if r == i:
            labels[i] = k
            k += 1
        else:
            labels[i] = labels[r]
    return k
