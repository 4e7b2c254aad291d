"""Catmull-Clark subdivision (OpenSubdiv Catmark scheme) of polygon meshes with boundaries,
semi-sharp creases and corners; one level per call of :func:`refine`.

Masks (parent vertex v of valence n, face points f_i, neighbours e_i):

- face point: centroid of the face;
- edge point: smooth 1/4 (a + b + f_1 + f_2); crease (sharpness >= 1, boundary) midpoint;
  a fractional sharpness s blends s * crease + (1 - s) * smooth;
- vertex point: smooth (n - 2)/n v + 1/n^2 sum(e_i) + 1/n^2 sum(f_i) (darts too); crease
  3/4 v + 1/8 (two crease neighbours); corner v; a rule change between parent and child
  blends the two masks (see :mod:`meshkit.subdivision.creases`).

Triangles use the same rules (OpenSubdiv TRI_SUB_CATMARK); after one level every face is a quad.
Face-varying data (corner UVs) is interpolated bilinearly inside each face (FVAR_LINEAR_ALL).
"""

import numpy as np

from . import creases as cr
from ._topology import (INDEX, Parent, assemble, boundary_halves, corner_midpoints, first_half,
                        scatter_sum, second_half, vertex_and_edge_point_halfedges)


class Refinement:
    """One Catmull-Clark level: the child mesh plus what is needed to push more vertex data
    (or the sparse operator) through the same masks."""

    def __init__(self, mesh, boundary, crease_rule):
        p = self.p = Parent(mesh)
        s_e, s_v = cr.parent_sharpness(mesh, boundary)
        child_h = cr.child_edge_sharpness(mesh, s_e, crease_rule)
        p_rule, c_rule, w = cr.vertex_rules(mesh, s_e, s_v, child_h, crease_rule)
        self.s_e, self.s_v, self.child_h = s_e, s_v, child_h
        self.pe = cr.edge_point_crease_weight(s_e, child_h, crease_rule)
        tails = p.tail
        interior = p.face >= 0
        n = np.bincount(tails[interior], minlength=p.nv).astype(np.float64)  # faces at v
        n_safe = np.maximum(n, 1.0)
        smooth_self = (n - 2.0) / n_safe
        inv_n2 = 1.0 / (n_safe * n_safe)
        smooth_nbr = inv_n2[tails]
        smooth_face = np.where(interior, inv_n2[tails], 0.0)
        s_h = np.repeat(s_e, 2)
        ps, pn, pf = cr.vertex_mask_weights(mesh, p_rule, s_h > 0, smooth_self, smooth_nbr,
                                            smooth_face)
        cs, cn, cf = cr.vertex_mask_weights(mesh, c_rule, child_h > 0, smooth_self,
                                            smooth_nbr, smooth_face)
        wh = w[tails]
        self.w_self = w * ps + (1 - w) * cs
        self.w_nbr = wh * pn + (1 - wh) * cn
        self.w_face = wh * pf + (1 - wh) * cf
        isolated = mesh.v_he[: p.nv] < 0
        self.w_self[isolated] = 1.0

    # -- vertex data ------------------------------------------------------------------------
    def face_points(self, x):
        p = self.p
        return np.add.reduceat(x[p.tail[p.corners]], p.offsets[:-1], axis=0) / (
            p.deg[:, None] if x.ndim == 2 else p.deg)

    def apply(self, x):
        """Child values (V + E + F rows) of vertex data x (V rows, float)."""
        p = self.p
        x = np.asarray(x, np.float64)
        fp = self.face_points(x)
        e2 = 2 * np.arange(p.ne)
        a, b = p.tail[e2], p.tail[e2 + 1]
        f1, f2 = np.maximum(p.face[e2], 0), np.maximum(p.face[e2 + 1], 0)
        pe = self.pe if x.ndim == 1 else self.pe[:, None]
        mid = 0.5 * (x[a] + x[b])
        smooth = 0.25 * (x[a] + x[b] + fp[f1] + fp[f2])
        ep = pe * mid + (1 - pe) * smooth
        ws = self.w_self if x.ndim == 1 else self.w_self[:, None]
        vp = ws * x + scatter_sum(p.tail, self.w_nbr, x[p.tip], p.nv)
        inner = p.face >= 0
        vp += scatter_sum(p.tail[inner], self.w_face[inner], fp[p.face[inner]], p.nv)
        return np.concatenate([vp, ep, fp])

    def operator(self):
        """Sparse S (V + E + F, V) with child = S @ parent for vertex data."""
        import scipy.sparse as sp

        p = self.p
        nv, ne, nf = p.nv, p.ne, p.nf
        A = sp.csr_matrix((1.0 / p.deg[p.corner_face], (p.corner_face, p.tail[p.corners])),
                          shape=(nf, nv))
        e = np.arange(ne)
        a, b = p.tail[2 * e], p.tail[2 * e + 1]
        wv = 0.5 * self.pe + 0.25 * (1 - self.pe)
        wf = 0.25 * (1 - self.pe)
        f1, f2 = p.face[2 * e], p.face[2 * e + 1]
        Ex = sp.csr_matrix((np.concatenate([wv, wv]), (np.concatenate([e, e]),
                                                       np.concatenate([a, b]))), shape=(ne, nv))
        ok1, ok2 = f1 >= 0, f2 >= 0
        Ef = sp.csr_matrix((np.concatenate([wf[ok1], wf[ok2]]),
                            (np.concatenate([e[ok1], e[ok2]]),
                             np.concatenate([f1[ok1], f2[ok2]]))), shape=(ne, nf))
        v = np.arange(nv)
        Vx = sp.csr_matrix((np.concatenate([self.w_self, self.w_nbr]),
                            (np.concatenate([v, p.tail]), np.concatenate([v, p.tip]))),
                           shape=(nv, nv))
        inner = p.face >= 0
        Vf = sp.csr_matrix((self.w_face[inner], (p.tail[inner], p.face[inner])),
                           shape=(nv, nf))
        return sp.vstack([Vx + Vf @ A, Ex + Ef @ A, A]).tocsr()

    # -- connectivity ------------------------------------------------------------------------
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
        q0 = first_half(h)
        q1 = 2 * (2 * ne + k)
        q2 = 2 * (2 * ne + kprev) + 1
        q3 = second_half(hp)
        next_[q0], next_[q1], next_[q2], next_[q3] = q1, q2, q3, q0
        tail[q0] = p.tail[h]
        tail[q1] = nv + (h >> 1)
        tail[q2] = nv + ne + p.corner_face
        tail[q3] = nv + (hp >> 1)
        face[q0] = face[q1] = face[q2] = face[q3] = k
        boundary_halves(p, tail, next_, face)
        v_he = np.empty(nv + ne + nf, INDEX)
        vertex_and_edge_point_halfedges(p, v_he)
        v_he[nv + ne:] = 2 * (2 * ne + p.offsets[:-1]) + 1
        positions = self.apply(p.mesh.positions)
        child = assemble(cls, positions, next_, tail, face, v_he, q0)
        self._attributes(child, (q0, q1, q2, q3))
        return child

    def _attributes(self, child, quads):
        p = self.p
        mesh = p.mesh
        q0, q1, q2, q3 = quads
        for name, arr in mesh.corner_data.items():
            vals = arr[p.corners]
            if not np.issubdtype(vals.dtype, np.floating):
                continue
            mid = corner_midpoints(p, vals)
            kprev = p.corner_of[p.prev[p.corners]]
            center = np.add.reduceat(vals, p.offsets[:-1], axis=0) / (
                p.deg[:, None] if vals.ndim == 2 else p.deg)
            out = np.zeros((child.n_halfedge_slots,) + vals.shape[1:])
            out[q0] = vals
            out[q1] = mid
            out[q2] = center[p.corner_face]
            out[q3] = mid[kprev]
            child.corner_data[name] = out
        transfer_edge_and_vertex_data(self, child, n_new_points=p.nf)
        for name, arr in mesh.face_data.items():
            child.face_data[name] = arr[p.corner_face]


def transfer_edge_and_vertex_data(ref, child, n_new_points):
    """Creases, vertex sharpness and other edge / vertex attributes of a refined mesh."""
    p = ref.p
    mesh = p.mesh
    n_inner = child.n_edges - 2 * p.ne
    for name, arr in mesh.edge_data.items():
        if name == "crease":
            user = np.asarray(arr, np.float32)
            halves = ref.child_h.copy()
            bnd = np.repeat(mesh.is_boundary_edge()[: p.ne], 2)
            halves[bnd] = cr.decrement(np.repeat(user, 2))[bnd]
            halves = halves.astype(np.float64)
            halves[np.repeat(np.isinf(arr), 2)] = np.inf   # keep the user's spelling of "infinite"
            child.edge_data[name] = np.concatenate([halves, np.zeros(n_inner)])
        else:
            child.edge_data[name] = np.concatenate(
                [np.repeat(arr, 2, axis=0), np.zeros((n_inner,) + arr.shape[1:], arr.dtype)])
    for name, arr in mesh.vertex_data.items():
        if name == "position":
            continue
        if name == "corner":
            vals = cr.decrement(np.asarray(arr, np.float32)).astype(np.float64)
            vals[np.isinf(arr)] = np.inf
            child.vertex_data[name] = np.concatenate(
                [vals, np.zeros(p.ne + n_new_points)])
        elif np.issubdtype(arr.dtype, np.floating):
            child.vertex_data[name] = ref.apply(arr)
        else:
            e2 = 2 * np.arange(p.ne)
            extra = [arr[p.tail[e2]]]
            if n_new_points:
                extra.append(arr[p.tail[p.corners[p.offsets[:-1]]]])
            child.vertex_data[name] = np.concatenate([arr] + extra)


def refine(mesh, *, boundary="edge_only", crease_rule="uniform"):
    """One level of Catmull-Clark on a compact mesh; returns the :class:`Refinement` (its
    ``child`` is built by :func:`meshkit.subdivision.subdivide`)."""
    return Refinement(mesh, boundary, crease_rule)
