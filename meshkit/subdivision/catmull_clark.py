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
Only the masks are here; the rest of a level (the child wiring: one quad per parent corner)
is :mod:`meshkit.subdivision._refinement`.
"""

import numpy as np

from . import _refinement as rf


class Refinement(rf.Refinement):
    """One Catmull-Clark level (see :class:`meshkit.subdivision._refinement.Refinement`)."""

    is_loop = False

    @property
    def n_face_points(self):
        return self.p.nf

    @property
    def children_per_face(self):
        return self.p.deg                 # one quad per corner

    # -- masks ------------------------------------------------------------------------------------
    def smooth_vertex_mask(self, faces_at):
        from .._kernels import subdivide as ks

        p = self.p
        if self.smooth:
            # nothing sharp, so closed: the neighbour and face weights of every outgoing
            # halfedge are 1 / n^2 of its tail; the kernel reads them per vertex
            n_safe = np.maximum(faces_at, 1.0)
            self.w_vertex = 1.0 / (n_safe * n_safe)
            return (faces_at - 2.0) / n_safe, None, None
        w_self, w_nbr = np.empty(p.nv), np.empty(2 * p.ne)
        w_face = w_nbr if self.closed else np.empty(2 * p.ne)
        ks.catmark_smooth_weights(p.tail, p.face, faces_at, w_self, w_nbr, w_face)
        return w_self, w_nbr, w_face

    def halfedge_weights(self):
        if self.w_nbr is None:
            w = self.w_vertex[self.p.tail]
            return w, w
        return self.w_nbr, self.w_face

    def points(self, x, out):
        from .._kernels import subdivide as ks

        p = self.p
        p.face_means(x, p.tail, p.corners, out[p.nv + p.ne:])
        smooth = self.w_nbr is None       # per-vertex weights, pe = 0
        w_nbr = self.w_vertex if smooth else self.w_nbr
        w_face = self.w_vertex if smooth else self.w_face
        ks.catmark_points(p.tail, p.face, self.w_self, w_nbr, w_face, self.pe, x, out, smooth)

    def face_operator(self):
        import scipy.sparse as sp

        p = self.p
        return sp.csr_matrix((1.0 / p.deg[p.corner_face], (p.corner_face, p.tail[p.corners])),
                             shape=(p.nf, p.nv))

    def edge_operator(self, faces):
        import scipy.sparse as sp

        p = self.p
        e = np.arange(p.ne)
        a, b = p.edge_ends
        f1, f2 = p.edge_faces
        wv, wf = rf.edge_point_weights(self.pe, 0.25, 0.25)
        ends = sp.csr_matrix((np.concatenate([wv, wv]), (np.concatenate([e, e]),
                                                         np.concatenate([a, b]))),
                             shape=(p.ne, p.nv))
        ok1, ok2 = f1 >= 0, f2 >= 0
        sides = sp.csr_matrix((np.concatenate([wf[ok1], wf[ok2]]),
                               (np.concatenate([e[ok1], e[ok2]]),
                                np.concatenate([f1[ok1], f2[ok2]]))), shape=(p.ne, p.nf))
        return ends + sides @ faces


def refine(mesh, *, boundary="edge_only", crease_rule="uniform"):
    """One level of Catmull-Clark on a compact mesh; returns the :class:`Refinement` (its
    ``child`` is built by :func:`meshkit.subdivision.subdivide`)."""
    return Refinement(mesh, boundary, crease_rule)
