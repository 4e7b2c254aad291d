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
The two agree only at valence 3 and 6. Only the masks are here; the rest of a level (the
child wiring: three corner triangles and a centre one per face) is
:mod:`meshkit.subdivision._refinement`.
"""

import numpy as np

from . import _refinement as rf


def loop_beta(n, weights="loop"):
    """Neighbour weight beta(n) of a smooth vertex of valence n (float array)."""
    n = np.asarray(n, np.float64)
    n_safe = np.maximum(n, 1.0)
    if weights == "warren":
        return np.where(n == 3, 3.0 / 16.0, 3.0 / (8.0 * n_safe))
    beta = 0.25 * np.cos(2.0 * np.pi / n_safe) + 0.375
    b = (0.625 - beta * beta) / n_safe
    return np.where(n == 6, 1.0 / 16.0, b)


class Refinement(rf.Refinement):
    """One Loop level (see :class:`meshkit.subdivision._refinement.Refinement`)."""

    def __init__(self, mesh, boundary, crease_rule, weights):
        self.weights = weights
        super().__init__(mesh, boundary, crease_rule)

    # -- masks ------------------------------------------------------------------------------------
    def smooth_vertex_mask(self, faces_at):
        n = faces_at
        beta = loop_beta(n, self.weights)
        return np.where(n == 6, 0.625, 1.0 - n * beta), beta[self.p.tail], None

    def _edge_stencil(self):
        p = self.p
        e2 = 2 * np.arange(p.ne)
        a, b = p.edge_ends
        c = p.tail[p.prev[e2]]        # opposite vertex on 2e's side (if a triangle)
        d = p.tail[p.prev[e2 + 1]]
        return a, b, c, d

    def _edge_weights(self):
        """Edge-point weights of the endpoints and of the opposite vertices (crease blend)."""
        if self.smooth:    # pe = 0: the same values, without the arithmetic
            return np.full(self.p.ne, 0.375), np.full(self.p.ne, 0.125)
        return rf.edge_point_weights(self.pe, 0.375, 0.125)

    def points(self, x, out):
        from .._kernels import subdivide as ks

        p = self.p
        wv, wo = self._edge_weights()
        ks.loop_points(p.prev, p.tail, self.w_self, self.w_nbr, wv, wo, x, out)

    def edge_operator(self, faces):
        import scipy.sparse as sp

        p = self.p
        a, b, c, d = self._edge_stencil()
        e = np.arange(p.ne)
        wv, wo = self._edge_weights()
        return sp.csr_matrix((np.concatenate([wv, wv, wo, wo]),
                              (np.tile(e, 4), np.concatenate([a, b, c, d]))), shape=(p.ne, p.nv))


def refine(mesh, *, boundary="edge_only", crease_rule="uniform", weights="loop"):
    """One level of Loop on a compact triangle mesh; returns the :class:`Refinement`."""
    return Refinement(mesh, boundary, crease_rule, weights)
