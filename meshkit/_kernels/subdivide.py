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


@njit(cache=True)
def refine_connectivity(par, is_loop):
    """Child half-edge arrays of one Loop (``is_loop``) or Catmull-Clark level.

    Returns
    -------
    he_next, he_prev, he_tail, he_face : (2 (2E + C),) int32
    v_he : (V + E [+ F],) int32
    f_he : (4F,) int32 for Loop, (C,) int32 for Catmull-Clark
    """
    he_next, he_prev, he_tail, he_face = par.he_next, par.he_prev, par.he_tail, par.he_face
    corners, offsets = par.corners, par.offsets
    nh = he_next.size
    ne = nh // 2
    nv = par.v_he.size
    nf = offsets.size - 1
    nc = corners.size
    nch = 2 * (2 * ne + nc)
    c_next = np.empty(nch, np.int32)
    c_prev = np.empty(nch, np.int32)
    c_tail = np.empty(nch, np.int32)
    c_face = np.empty(nch, np.int32)
    n_fp = 0 if is_loop else nf
    c_vhe = np.empty(nv + ne + n_fp, np.int32)
    c_fhe = np.empty(4 * nf if is_loop else nc, np.int32)
    for f in range(nf):
        o = offsets[f]
        deg = offsets[f + 1] - o
        for i in range(deg):
            k = o + i
            kn = o + (i + 1 if i + 1 < deg else 0)
            kp = o + (i - 1 if i > 0 else deg - 1)
            h = corners[k]
            hp = he_prev[h]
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
    return c_next, c_prev, c_tail, c_face, c_vhe, c_fhe


@njit(cache=True)
def _pairwise_sum(a, lo, n):
    # numpy's pairwise summation of a[lo:lo + n] (what np.add.reduce and reduceat use), so a
    # mean here rounds exactly like np.add.reduceat's
    if n < 8:
        res = 0.0
        for i in range(lo, lo + n):
            res += a[i]
        return res
    if n <= 128:
        r0, r1, r2, r3 = a[lo], a[lo + 1], a[lo + 2], a[lo + 3]
        r4, r5, r6, r7 = a[lo + 4], a[lo + 5], a[lo + 6], a[lo + 7]
        i = 8
        while i < n - (n % 8):
            r0 += a[lo + i]
            r1 += a[lo + i + 1]
            r2 += a[lo + i + 2]
            r3 += a[lo + i + 3]
            r4 += a[lo + i + 4]
            r5 += a[lo + i + 5]
            r6 += a[lo + i + 6]
            r7 += a[lo + i + 7]
            i += 8
        res = ((r0 + r1) + (r2 + r3)) + ((r4 + r5) + (r6 + r7))
        while i < n:
            res += a[lo + i]
            i += 1
        return res
    n2 = n // 2
    n2 -= n2 % 8
    return _pairwise_sum(a, lo, n2) + _pairwise_sum(a, lo + n2, n - n2)


@njit(cache=True)
def _face_mean(vals, o, deg):
    # np.add.reduceat(vals, offsets)[f] / deg: the first value plus the pairwise sum of the rest
    return (vals[o] + _pairwise_sum(vals, o + 1, deg - 1)) / deg


@njit(cache=True)
def _vertex_points(he_tail, w_self, w_nbr, x, out):
    # out[v] = w_self[v] x[v] + sum over the outgoing halfedges h of v, in halfedge order,
    # of w_nbr[h] x[tip(h)]: the order of np.bincount's scatter
    nv = w_self.size
    d = x.shape[1]
    for v in range(nv):
        for j in range(d):
            out[v, j] = 0.0
    for h in range(he_tail.size):
        v = he_tail[h]
        t = he_tail[h ^ 1]
        w = w_nbr[h]
        for j in range(d):
            out[v, j] += w * x[t, j]


@njit(cache=True)
def loop_points(he_prev, he_tail, w_self, w_nbr, wv, wo, x):
    """Loop child values of vertex data x (V, d) float64: (V + E, d), vertex points first.

    Vertex point v: ``w_self[v] x[v] + sum_h w_nbr[h] x[tip(h)]`` over its outgoing
    halfedges; edge point e (ends a, b, opposite vertices c, d):
    ``(x[a] + x[b]) wv[e] + (x[c] + x[d]) wo[e]``.
    """
    nv = w_self.size
    ne = he_tail.size // 2
    d = x.shape[1]
    out = np.empty((nv + ne, d))
    _vertex_points(he_tail, w_self, w_nbr, x, out)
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
    return out


@njit(cache=True)
def catmark_points(par, w_self, w_nbr, w_face, pe, x):
    """Catmull-Clark child values of vertex data x (V, d) float64: (V + E + F, d), vertex
    points, edge points, face points.

    Face point: the mean of the face's corners; edge point e (ends a, b, faces f1, f2):
    ``pe 0.5 (x[a] + x[b]) + (1 - pe) 0.25 (x[a] + x[b] + fp[f1] + fp[f2])``; vertex point v:
    ``w_self[v] x[v] + sum_h w_nbr[h] x[tip(h)] + sum_h w_face[h] fp[face(h)]``.
    """
    he_tail, he_face, corners, offsets = par.he_tail, par.he_face, par.corners, par.offsets
    nv = w_self.size
    ne = he_tail.size // 2
    nf = offsets.size - 1
    d = x.shape[1]
    out = np.empty((nv + ne + nf, d))
    fp0 = nv + ne
    col = np.empty(corners.size)
    for j in range(d):
        for k in range(corners.size):
            col[k] = x[he_tail[corners[k]], j]
        for f in range(nf):
            out[fp0 + f, j] = _face_mean(col, offsets[f], offsets[f + 1] - offsets[f])
    _vertex_points(he_tail, w_self, w_nbr, x, out)
    acc = np.zeros((nv, d))
    for h in range(he_tail.size):
        f = he_face[h]
        if f < 0:
            continue
        v = he_tail[h]
        w = w_face[h]
        for j in range(d):
            acc[v, j] += w * out[fp0 + f, j]
    for v in range(nv):
        for j in range(d):
            out[v, j] = (w_self[v] * x[v, j] + out[v, j]) + acc[v, j]
    for e in range(ne):
        a = he_tail[2 * e]
        b = he_tail[2 * e + 1]
        f1 = max(he_face[2 * e], 0)
        f2 = max(he_face[2 * e + 1], 0)
        p = pe[e]
        for j in range(d):
            mid = 0.5 * (x[a, j] + x[b, j])
            smooth = 0.25 * (((x[a, j] + x[b, j]) + out[fp0 + f1, j]) + out[fp0 + f2, j])
            out[nv + e, j] = p * mid + (1 - p) * smooth
    return out


@njit(cache=True)
def corner_values(par, is_loop, vals):
    """Child corner data (2 (2E + C), d) of parent corner data ``vals`` (C, d) float64 in
    corner order, interpolated linearly inside each parent face: a child corner at a parent
    vertex keeps that corner's value, at an edge point takes the midpoint of its edge in the
    face, at a Catmull-Clark face point the mean over the face; boundary halfedges 0."""
    corners, offsets = par.corners, par.offsets
    ne = par.he_next.size // 2
    nf = offsets.size - 1
    nc = corners.size
    d = vals.shape[1]
    out = np.zeros((2 * (2 * ne + nc), d))
    mean = np.empty(d)
    col = np.empty(0) if is_loop else np.empty(nc)
    means = np.empty((0, d)) if is_loop else np.empty((nf, d))
    if not is_loop:
        for j in range(d):
            for k in range(nc):
                col[k] = vals[k, j]
            for f in range(nf):
                means[f, j] = _face_mean(col, offsets[f], offsets[f + 1] - offsets[f])
    for f in range(nf):
        o = offsets[f]
        deg = offsets[f + 1] - o
        if not is_loop:
            for j in range(d):
                mean[j] = means[f, j]
        for i in range(deg):
            k = o + i
            kn = o + (i + 1 if i + 1 < deg else 0)
            kp = o + (i - 1 if i > 0 else deg - 1)
            kpn = k                                   # the corner after kp
            h = corners[k]
            hp = par.he_prev[h]
            out_h = 4 * (h >> 1) + 3 * (h & 1)
            in_h = 4 * (hp >> 1) + 2 - (hp & 1)
            spoke = 2 * (2 * ne + k)
            for j in range(d):
                mid_k = 0.5 * (vals[k, j] + vals[kn, j])
                mid_p = 0.5 * (vals[kp, j] + vals[kpn, j])
                out[out_h, j] = vals[k, j]
                out[spoke, j] = mid_k
                out[in_h, j] = mid_p
                if is_loop:
                    out[spoke + 1, j] = mid_p
                else:
                    out[2 * (2 * ne + kp) + 1, j] = mean[j]
    return out
