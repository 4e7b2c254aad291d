"""Subdivision kernels: one refinement level of Loop or Catmull-Clark, straight from the
parent's half-edge arrays.

The child connectivity is known in closed form from the parent's halfedges (see
:mod:`meshkit.subdivision._refinement` for the numbering), so a level is one pass over the
parent's face corners and one over its boundary halfedges: no pairing, no sorting. The point
kernels apply the masks the Python side computed (smooth weights, or the blended creased ones)
and add the terms in the same order as the vectorized formulation they replace (``np.bincount``
scatters in halfedge order), so results are bitwise the same.

Parent record :class:`Parent` (compact mesh): ``he_next, he_prev, he_tail, he_face`` (2E,)
int32, ``v_he`` (V,) int32, ``corners`` (C,) int32 (the halfedges of every face in loop order
from ``f_he``) and ``offsets`` (F + 1,) int64 (face f owns ``corners[offsets[f]:offsets[f+1]]``).
"""

from collections import namedtuple

import numpy as np
from numba import njit

#: the parent's arrays a refinement reads (a module-level record, see the module docstring)
Parent = namedtuple("Parent", ["he_next", "he_prev", "he_tail", "he_face", "v_he", "corners",
                               "offsets"])
#: the child's connectivity, preallocated by the caller (numpy's allocator gives large arrays
#: transparent huge pages, which halves the cost of first touching the output)
Child = namedtuple("Child", ["he_next", "he_prev", "he_tail", "he_face", "v_he", "f_he"])


@njit(cache=True)
def faces_at_vertices(he_tail, he_face, out):
    """Number of faces at each vertex (its outgoing halfedges inside a face) into ``out``
    (V,) float64; returns the number of boundary halfedges."""
    out[:] = 0.0
    n_boundary = 0
    for h in range(he_tail.size):
        if he_face[h] >= 0:
            out[he_tail[h]] += 1.0
        else:
            n_boundary += 1
    return n_boundary


@njit(cache=True)
def catmark_smooth_weights(he_tail, he_face, faces_at, w_self, w_nbr, w_face):
    """Catmull-Clark's smooth vertex mask for n = faces_at[v] (V,) float64: w_self (V,)
    ``(n - 2) / n``, and per outgoing halfedge (2E,) the neighbour weight w_nbr and the face
    weight w_face (0 on the boundary), both ``1 / n^2`` (n taken as at least 1). w_face may
    be w_nbr itself on a closed mesh."""
    nv = faces_at.size
    for v in range(nv):
        n = faces_at[v]
        w_self[v] = (n - 2.0) / max(n, 1.0)
    for h in range(he_tail.size):
        n = max(faces_at[he_tail[h]], 1.0)
        w = 1.0 / (n * n)
        w_nbr[h] = w
        w_face[h] = w if he_face[h] >= 0 else 0.0


@njit(cache=True)
def refine_connectivity(par, is_loop, child):
    """Write the child half-edge arrays of one Loop (``is_loop``) or Catmull-Clark level into
    the :class:`Child` record: ``he_next, he_prev, he_tail, he_face`` (2 (2E + C),) int32,
    ``v_he`` (V + E [+ F],) int32, ``f_he`` (4F,) int32 for Loop, (C,) int32 for
    Catmull-Clark. Every entry is written."""
    he_next, he_tail, he_face = par.he_next, par.he_tail, par.he_face
    corners, offsets = par.corners, par.offsets
    nh = he_next.size
    ne = nh // 2
    nv = par.v_he.size
    nf = offsets.size - 1
    c_next, c_prev, c_tail, c_face = child.he_next, child.he_prev, child.he_tail, child.he_face
    c_vhe, c_fhe = child.v_he, child.f_he
    for f in range(nf):
        o = offsets[f]
        deg = offsets[f + 1] - o
        for i in range(deg):
            k = o + i
            kn = o + (i + 1 if i + 1 < deg else 0)
            kp = o + (i - 1 if i > 0 else deg - 1)
            h = corners[k]
            hp = corners[kp]                          # prev(h), read from the face's corners
            out_h = 4 * (h >> 1) + 3 * (h & 1)        # tail(h) -> edge point of h
            in_h = 4 * (hp >> 1) + 2 - (hp & 1)       # edge point of prev(h) -> tail(h)
            spoke = 2 * (2 * ne + k)                  # edge point of h -> inward
            ep_h = nv + (h >> 1)
            ep_hp = nv + (hp >> 1)
            c_tail[out_h] = he_tail[h]
            c_tail[spoke] = ep_h
            c_tail[in_h] = ep_hp
            c_next[out_h] = spoke
            c_prev[spoke] = out_h
            c_next[in_h] = out_h
            c_prev[out_h] = in_h
            if is_loop:
                cf = 4 * f + i
                cen = spoke + 1                       # centre triangle: ep(prev h) -> ep(h)
                cen_n = 2 * (2 * ne + kn) + 1
                c_next[spoke] = in_h
                c_prev[in_h] = spoke
                c_next[cen] = cen_n
                c_prev[cen_n] = cen
                c_tail[cen] = ep_hp
                c_face[cen] = 4 * f + 3
                if i == 0:
                    c_fhe[4 * f + 3] = cen
            else:
                cf = k
                to_ep = 2 * (2 * ne + kp) + 1         # face point -> ep(prev h)
                c_next[spoke] = to_ep
                c_prev[to_ep] = spoke
                c_next[to_ep] = in_h
                c_prev[in_h] = to_ep
                c_tail[to_ep] = nv + ne + f
                c_face[to_ep] = k
                if i == 0:
                    c_vhe[nv + ne + f] = 2 * (2 * ne + k) + 1
            c_face[out_h] = cf
            c_face[spoke] = cf
            c_face[in_h] = cf
            c_fhe[cf] = out_h
    # boundary loops: b -> first_half(b) -> second_half(b) -> first_half(next(b))
    for b in range(nh):
        if he_face[b] >= 0:
            continue
        fb = 4 * (b >> 1) + 3 * (b & 1)
        sb = 4 * (b >> 1) + 2 - (b & 1)
        bn = he_next[b]
        fn = 4 * (bn >> 1) + 3 * (bn & 1)
        c_tail[fb] = he_tail[b]
        c_tail[sb] = nv + (b >> 1)
        c_face[fb] = -1
        c_face[sb] = -1
        c_next[fb] = sb
        c_prev[sb] = fb
        c_next[sb] = fn
        c_prev[fn] = sb
    v_he = par.v_he
    for v in range(nv):
        h = v_he[v]
        c_vhe[v] = 4 * (h >> 1) + 3 * (h & 1) if h >= 0 else -1
    for e in range(ne):
        c_vhe[nv + e] = 4 * e + 1 if he_face[2 * e + 1] < 0 else 4 * e + 2


#: faces with more corners than this get their means from numpy (see :func:`face_means`)
MAX_PLAIN_DEGREE = 8


@njit(cache=True)
def face_means(vals, index, rows, offsets, out):
    """out[f] = the mean of ``vals[index[rows[c]]]`` over the corners c of face f, rounded
    like ``np.add.reduceat(vals[index[rows]], offsets[:-1]) / deg`` (the first value plus the
    plain sum of the others) for faces of up to :data:`MAX_PLAIN_DEGREE` corners; larger
    faces are left for the caller (numpy sums 8 or more terms pairwise). vals (n, d),
    index and rows int, rows (C,), out (F, d)."""
    nf = offsets.size - 1
    d = vals.shape[1]
    for f in range(nf):
        o = offsets[f]
        deg = offsets[f + 1] - o
        if deg > MAX_PLAIN_DEGREE:
            continue
        for j in range(d):
            out[f, j] = 0.0
        for i in range(o + 1, o + deg):       # the sum of the others, per column in order
            r = index[rows[i]]
            for j in range(d):
                out[f, j] += vals[r, j]
        r0 = index[rows[o]]
        for j in range(d):
            out[f, j] = (vals[r0, j] + out[f, j]) / deg


@njit(cache=True)
def loop_points(he_prev, he_tail, w_self, w_nbr, wv, wo, x, out):
    """Loop child values of vertex data x (V, d) float64 into ``out`` (V + E, d), vertex
    points first.

    Vertex point v: ``w_self[v] x[v] + sum_h w_nbr[h] x[tip(h)]`` over its outgoing
    halfedges in halfedge order (the order of np.bincount's scatter); edge point e (ends a,
    b, opposite vertices c, d): ``(x[a] + x[b]) wv[e] + (x[c] + x[d]) wo[e]``.
    """
    nv = w_self.size
    ne = he_tail.size // 2
    d = x.shape[1]
    out[:nv] = 0.0
    for h in range(he_tail.size):
        v = he_tail[h]
        t = he_tail[h ^ 1]
        w = w_nbr[h]
        for j in range(d):
            out[v, j] += w * x[t, j]
    for v in range(nv):
        for j in range(d):
            out[v, j] = w_self[v] * x[v, j] + out[v, j]
    for e in range(ne):
        a = he_tail[2 * e]
        b = he_tail[2 * e + 1]
        c = he_tail[he_prev[2 * e]]
        dd = he_tail[he_prev[2 * e + 1]]
        for j in range(d):
            out[nv + e, j] = (x[a, j] + x[b, j]) * wv[e] + (x[c, j] + x[dd, j]) * wo[e]


@njit(cache=True)
def catmark_points(he_tail, he_face, w_self, w_nbr, w_face, pe, x, out, smooth):
    """Catmull-Clark vertex and edge points of vertex data x (V, d) float64 into ``out``
    (V + E + F, d), whose last F rows already hold the face points (:func:`face_means`).

    Edge point e (ends a, b, faces f1, f2):
    ``pe 0.5 (x[a] + x[b]) + (1 - pe) 0.25 (x[a] + x[b] + fp[f1] + fp[f2])``; vertex point v:
    ``w_self[v] x[v] + sum_h w_nbr[h] x[tip(h)] + sum_h w_face[h] fp[face(h)]`` (each sum in
    halfedge order). w_nbr, w_face and pe (E,) are per outgoing halfedge (2E,); with
    ``smooth`` (nothing sharp) w_nbr and w_face are (V,) per tail vertex and pe is 0.
    """
    nv = w_self.size
    ne = he_tail.size // 2
    d = x.shape[1]
    fp0 = nv + ne
    # the second sum goes into the edge-point rows while they are free
    acc = out[nv:2 * nv] if nv <= ne else np.empty((nv, d))
    acc[:] = 0.0
    out[:nv] = 0.0
    for h in range(he_tail.size):
        v = he_tail[h]
        t = he_tail[h ^ 1]
        f = he_face[h]
        w = w_nbr[v] if smooth else w_nbr[h]
        for j in range(d):
            out[v, j] += w * x[t, j]
        if f >= 0:
            w = w_face[v] if smooth else w_face[h]
            for j in range(d):
                acc[v, j] += w * out[fp0 + f, j]
    for v in range(nv):
        for j in range(d):
            out[v, j] = (w_self[v] * x[v, j] + out[v, j]) + acc[v, j]
    for e in range(ne):
        a = he_tail[2 * e]
        b = he_tail[2 * e + 1]
        f1 = fp0 + max(he_face[2 * e], 0)
        f2 = fp0 + max(he_face[2 * e + 1], 0)
        p = 0.0 if smooth else pe[e]
        q = 1 - p
        for j in range(d):
            ab = x[a, j] + x[b, j]
            out[nv + e, j] = p * (0.5 * ab) + q * (0.25 * ((ab + out[f1, j]) + out[f2, j]))


@njit(cache=True)
def corner_values(par, is_loop, vals, means, out):
    """Child corner data into ``out`` (2 (2E + C), d), zeros, of parent corner data ``vals``
    (C, d) float64 in corner order, interpolated linearly inside each parent face: a child
    corner at a parent vertex keeps that corner's value, at an edge point takes the midpoint
    of its edge in the face, at a Catmull-Clark face point the face's mean ``means`` (F, d)
    (unused for Loop); boundary halfedges stay 0."""
    corners, offsets = par.corners, par.offsets
    ne = par.he_next.size // 2
    nf = offsets.size - 1
    d = vals.shape[1]
    for f in range(nf):
        o = offsets[f]
        deg = offsets[f + 1] - o
        for i in range(deg):
            k = o + i
            kn = o + (i + 1 if i + 1 < deg else 0)
            kp = o + (i - 1 if i > 0 else deg - 1)
            h = corners[k]
            hp = corners[kp]
            out_h = 4 * (h >> 1) + 3 * (h & 1)
            in_h = 4 * (hp >> 1) + 2 - (hp & 1)
            spoke = 2 * (2 * ne + k)
            for j in range(d):
                mid_k = 0.5 * (vals[k, j] + vals[kn, j])
                mid_p = 0.5 * (vals[kp, j] + vals[k, j])
                out[out_h, j] = vals[k, j]
                out[spoke, j] = mid_k
                out[in_h, j] = mid_p
                if is_loop:
                    out[spoke + 1, j] = mid_p
                else:
                    out[2 * (2 * ne + kp) + 1, j] = means[f, j]
