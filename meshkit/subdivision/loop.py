"""Loop subdivision (OpenSubdiv Loop scheme) of triangle meshes with boundaries, semi-sharp
creases and corners; one level per call of :func:`refine`.

Masks (parent vertex v of valence n, neighbours e_i; edge a-b with opposite vertices c, d):

- edge point: smooth 3/8 (a + b) + 1/8 (c + d); crease (sharpness >= 1, boundary) midpoint;
  a fractional sharpness s blends s * crease + (1 - s) * smooth;
- vertex point: smooth (1 - n beta) v + beta sum(e_i) (darts too); crease 3/4 v + 1/8 (two
  crease neighbours); corner v; rule changes blend (see :mod:`meshkit.subdivision.creases`).

``weights="loop"`` (default) is Loop's 1987 beta(n) = (5/8 - (3/8 + cos(2 pi/n)/4)^2)/n, as
OpenSubdiv, pmp-library, CGAL, OpenMesh, pymeshlab and trimesh use; ``weights="warren"`` is
Warren's beta = 3/16 for n = 3 and 3/(8n) otherwise, as libigl (``igl.loop``) and gpytoolbox use.
The two agree only at valence 3 and 6.
"""

import numpy as np

from . import creases as cr
from ._topology import (INDEX, Parent, assemble, boundary_halves, corner_midpoints, first_half,
                        scatter_sum, second_half, vertex_and_edge_point_halfedges)
from .catmull_clark import transfer_edge_and_vertex_data


def loop_beta(n, weights="loop"):
    """Neighbour weight beta(n) of a smooth vertex of valence n (float array)."""
    n = np.asarray(n, np.float64)
    n_safe = np.maximum(n, 1.0)
    if weights == "warren":
        return np.where(n == 3, 3.0 / 16.0, 3.0 / (8.0 * n_safe))
    beta = 0.25 * np.cos(2.0 * np.pi / n_safe) + 0.375
    b = (0.625 - beta * beta) / n_safe
    return np.where(n == 6, 1.0 / 16.0, b)


class Refinement:
    """One Loop level (see :class:`meshkit.subdivision.catmull_clark.Refinement`)."""

    def __init__(self, mesh, boundary, crease_rule, weights):
        p = self.p = Parent(mesh)
        s_e, s_v = cr.parent_sharpness(mesh, boundary)
        child_h = cr.child_edge_sharpness(mesh, s_e, crease_rule)
        p_rule, c_rule, w = cr.vertex_rules(mesh, s_e, s_v, child_h, crease_rule)
        self.child_h = child_h
        self.pe = cr.edge_point_crease_weight(s_e, child_h, crease_rule)
        tails = p.tail
        n = np.bincount(tails[p.face >= 0], minlength=p.nv).astype(np.float64)
        beta = loop_beta(n, weights)
        smooth_self = np.where(n == 6, 0.625, 1.0 - n * beta)
        smooth_nbr = beta[tails]
        s_h = np.repeat(s_e, 2)
        ps, pn, _ = cr.vertex_mask_weights(mesh, p_rule, s_h > 0, smooth_self, smooth_nbr, None)
        cs, cn, _ = cr.vertex_mask_weights(mesh, c_rule, child_h > 0, smooth_self, smooth_nbr,
                                           None)
        wh = w[tails]
        self.w_self = w * ps + (1 - w) * cs
        self.w_nbr = wh * pn + (1 - wh) * cn
        self.w_self[mesh.v_he[: p.nv] < 0] = 1.0

    def _edge_stencil(self):
        p = self.p
        e2 = 2 * np.arange(p.ne)
        a, b = p.tail[e2], p.tail[e2 + 1]
        c = p.tail[p.prev[e2]]        # opposite vertex on 2e's side (if a triangle)
        d = p.tail[p.prev[e2 + 1]]
        return a, b, c, d

    def apply(self, x):
        """Child values (V + E rows) of vertex data x (V rows, float)."""
        p = self.p
        x = np.asarray(x, np.float64)
        a, b, c, d = self._edge_stencil()
        wv, wo = self._edge_weights(x.ndim)
        ep = np.take(x, a, axis=0)
        ep += np.take(x, b, axis=0)
        ep *= wv
        cd = np.take(x, c, axis=0)
        cd += np.take(x, d, axis=0)
        cd *= wo          # boundary edges: pe = 1, so c and d (any vertex) get weight 0
        ep += cd
        ws = self.w_self if x.ndim == 1 else self.w_self[:, None]
        vp = ws * x + scatter_sum(p.tail, self.w_nbr, x[p.tip], p.nv)
        return np.concatenate([vp, ep])

    def _edge_weights(self, ndim=1):
        """Edge-point weights of the endpoints and of the opposite vertices (crease blend)."""
        wv = 0.5 * self.pe + 0.375 * (1 - self.pe)
        wo = 0.125 * (1 - self.pe)
        return (wv, wo) if ndim == 1 else (wv[:, None], wo[:, None])

    def operator(self):
        """Sparse S (V + E, V) with child = S @ parent for vertex data."""
        import scipy.sparse as sp

        p = self.p
        a, b, c, d = self._edge_stencil()
        e = np.arange(p.ne)
        wv, wo = self._edge_weights()
        E = sp.csr_matrix((np.concatenate([wv, wv, wo, wo]),
                           (np.tile(e, 4), np.concatenate([a, b, c, d]))), shape=(p.ne, p.nv))
        v = np.arange(p.nv)
        Vm = sp.csr_matrix((np.concatenate([self.w_self, self.w_nbr]),
                            (np.concatenate([v, p.tail]), np.concatenate([v, p.tip]))),
                           shape=(p.nv, p.nv))
        return sp.vstack([Vm, E]).tocsr()

    def child(self, cls):
        p = self.p
        nv, ne, nf, nc = p.nv, p.ne, p.nf, p.n_corners
        n_child_h = 2 * (2 * ne + nc)
        next_ = np.empty(n_child_h, INDEX)
        tail = np.empty(n_child_h, INDEX)
        face = np.empty(n_child_h, INDEX)
        k = np.arange(nc, dtype=INDEX)
        h = p.corners
        hp = p.prev[h]
        kprev = p.corner_of[hp]
        knext = p.corner_of[p.next[h]]
        f = p.corner_face
        local = k - p.offsets[f]
        # corner triangle of corner k: tail(h) -> ep(h) -> ep(prev h) -> tail(h)
        q0 = first_half(h)
        q1 = 2 * (2 * ne + k)
        q2 = second_half(hp)
        next_[q0], next_[q1], next_[q2] = q1, q2, q0
        tail[q0] = p.tail[h]
        tail[q1] = nv + (h >> 1)
        tail[q2] = nv + (hp >> 1)
        face[q0] = face[q1] = face[q2] = 4 * f + local
        # centre triangle of face f: ep(prev h_k) -> ep(h_k), chained along the face
        cen = 2 * (2 * ne + k) + 1
        next_[cen] = 2 * (2 * ne + knext) + 1
        tail[cen] = nv + (hp >> 1)
        face[cen] = 4 * f + 3
        boundary_halves(p, tail, next_, face)
        v_he = np.empty(nv + ne, INDEX)
        vertex_and_edge_point_halfedges(p, v_he)
        f_he = np.empty(4 * nf, INDEX)
        f_he[4 * f + local] = q0
        f_he[4 * np.arange(nf) + 3] = cen[p.offsets[:-1]]
        positions = self.apply(p.mesh.positions)
        child = assemble(cls, positions, next_, tail, face, v_he, f_he)
        for name, arr in p.mesh.corner_data.items():
            vals = arr[p.corners]
            if not np.issubdtype(vals.dtype, np.floating):
                continue
            mid = corner_midpoints(p, vals)
            out = np.zeros((child.n_halfedge_slots,) + vals.shape[1:])
            out[q0] = vals
            out[q1] = mid
            out[q2] = mid[kprev]
            out[cen] = mid[kprev]
            child.corner_data[name] = out
        transfer_edge_and_vertex_data(self, child, n_new_points=0)
        for name, arr in p.mesh.face_data.items():
            child.face_data[name] = np.repeat(arr, 4, axis=0)
        return child


def refine(mesh, *, boundary="edge_only", crease_rule="uniform", weights="loop"):
    """One level of Loop on a compact triangle mesh; returns the :class:`Refinement`."""
    return Refinement(mesh, boundary, crease_rule, weights)
