"""What Loop and Catmull-Clark share: one refinement level built straight from the parent's
half-edge arrays (vectorized numpy, no face-list rebuild).

A scheme module subclasses :class:`Refinement` and supplies only its masks (smooth vertex
weights, edge points, face points for Catmull-Clark, and the same masks as a sparse operator)
and its face wiring (how the new halfedges close into child faces). Everything else is here,
once: the sharpness of the level and the blending of the smooth and sharp masks, the vertex
points, the child scaffolding (split edges, boundary loops, vertex and edge point halfedges),
and the transfer of corner, edge, vertex and face data.

Numbering of the child (parent compact, V vertices, E edges, F faces, C face corners):

- vertices: the V vertex points first (vertex i stays vertex i), then one edge point per parent
  edge (V + e), then, for Catmull-Clark, one face point per parent face (V + E + f);
- edges: parent edge e splits into child edges 2e (at tail(2e)) and 2e + 1 (at tail(2e+1));
  their halfedges are 4e (tail(2e) -> edge point), 4e + 1 (edge point -> tail(2e)),
  4e + 2 (edge point -> tail(2e+1)), 4e + 3 (tail(2e+1) -> edge point). So parent halfedge h
  has the child halves ``first_half(h)`` (from its tail) and ``second_half(h)`` (to its tip),
  in the same direction. New interior edges follow, 2E + k for the parent corner k; its even
  halfedge 2(2E + k) leaves the edge point of corner k's halfedge.
"""

from functools import cached_property

import numpy as np

from . import creases as cr

INDEX = np.int32


def first_half(h):
    """Child halfedge from tail(h) to the edge point, same direction as h."""
    return 4 * (h >> 1) + 3 * (h & 1)


def second_half(h):
    """Child halfedge from the edge point to tip(h), same direction as h."""
    return 4 * (h >> 1) + 2 - (h & 1)


def blend(t, sharp, smooth):
    """Sharpness blend of two masks: ``t * sharp + (1 - t) * smooth`` (t the sharp fraction)."""
    return t * sharp + (1 - t) * smooth


def edge_point_weights(pe, end, other):
    """Edge-point weights blended between the crease midpoint and a smooth mask.

    Parameters
    ----------
    pe : (E,) float64
        Crease fraction of each edge point (:func:`creases.edge_point_crease_weight`).
    end, other : float
        Smooth-mask weight of each endpoint and of each other point (opposite vertex, face
        point).

    Returns
    -------
    (E,) float64, (E,) float64
        Weight of each endpoint and of each other point.
    """
    return 0.5 * pe + end * (1 - pe), other * (1 - pe)


def scatter_sum(index, weights, values, n):
    """out[i] = sum of weights * values over entries with index i; values (m,) or (m, d)."""
    if values.ndim == 1:
        return np.bincount(index, weights=weights * values, minlength=n)
    out = np.empty((n, values.shape[1]))
    for j in range(values.shape[1]):
        out[:, j] = np.bincount(index, weights=weights * values[:, j], minlength=n)
    return out


class Parent:
    """Arrays of a compact parent mesh that both schemes use."""

    def __init__(self, mesh):
        self.mesh = mesh
        self.nv, self.ne, self.nf = mesh.n_vertices, mesh.n_edges, mesh.n_faces
        # int32 throughout: child indices stay below 2**31 for meshes that fit in memory, and
        # halving the index traffic is most of the speed of this module
        self.next = mesh.he_next
        self.prev = mesh.he_prev
        self.tail = mesh.he_tail
        self.face = mesh.he_face
        _, offsets, hes = mesh.face_loops()
        self.offsets = offsets.astype(INDEX)
        self.corners = hes                                # corner k -> halfedge
        self.deg = np.diff(self.offsets)
        self.n_corners = len(self.corners)
        self.corner_face = np.repeat(np.arange(self.nf, dtype=INDEX), self.deg)
        self.corner_of = np.full(2 * self.ne, -1, INDEX)  # halfedge -> corner k
        self.corner_of[self.corners] = np.arange(self.n_corners, dtype=INDEX)
        self.prev_corner = self.corner_of[self.prev[self.corners]]
        self.boundary = np.flatnonzero(self.face < 0)     # boundary halfedges
        self.tip = self.tail.reshape(-1, 2)[:, ::-1].ravel()

    @cached_property
    def edge_ends(self):
        """(E,) int32 twice: the two endpoints of every edge, tail(2e) and tail(2e + 1)."""
        e2 = 2 * np.arange(self.ne)
        return self.tail[e2], self.tail[e2 + 1]

    @cached_property
    def edge_faces(self):
        """(E,) int32 twice: the faces on both sides of every edge, -1 for the boundary."""
        e2 = 2 * np.arange(self.ne)
        return self.face[e2], self.face[e2 + 1]

    def face_means(self, values):
        """Mean over each face of per-corner values (C,) or (C, d): (F,) or (F, d)."""
        return np.add.reduceat(values, self.offsets[:-1], axis=0) / (
            self.deg[:, None] if values.ndim == 2 else self.deg)

    def corner_midpoints(self, values):
        """Value at the middle of each corner's edge inside its face: mean of the corner value
        at the start and at the end of the corner's halfedge (face-varying linear
        interpolation)."""
        k = np.arange(self.n_corners)
        nk = self.corner_of[self.next[self.corners]]
        return 0.5 * (values[k] + values[nk])


class Scaffold:
    """Child connectivity arrays with everything both schemes wire the same way.

    Per parent corner k (halfedge h, previous halfedge hp in its face) the child has a corner
    face at the parent vertex tail(h), child face ``corner_child_face[k]``, that starts with
    ``out_h = first_half(h)`` (vertex -> edge point of h), goes on with ``spoke = 2 (2E + k)``
    (edge point of h -> inward, the even halfedge of the new interior edge 2E + k), and closes
    with ``in_h = second_half(hp)`` (edge point of hp -> vertex). Written here: the tails and
    faces of those three, ``next[out_h] = spoke``, ``next[in_h] = out_h``, the child boundary
    loops, and ``v_he`` of the vertex and edge points. The scheme writes ``next[spoke]``, the
    odd halfedges ``spoke + 1`` (tail, next, face), ``v_he`` of its face points and ``f_he``.

    ``corner_values`` lists, per kind of point a child halfedge starts at (``"vertex"``,
    ``"edge"`` point of corner k's halfedge, ``"prev_edge"`` point of the previous corner's,
    ``"face"`` point), the (C,) arrays of such child halfedges per parent corner k; a scheme
    appends its own, and corner data are interpolated from it
    (:meth:`Refinement.transfer_corner_data`).
    """

    def __init__(self, p, k, n_face_points, corner_child_face):
        nv, ne, nc = p.nv, p.ne, p.n_corners
        n_child_h = 2 * (2 * ne + nc)
        self.next = next_ = np.empty(n_child_h, INDEX)
        self.tail = tail = np.empty(n_child_h, INDEX)
        self.face = face = np.empty(n_child_h, INDEX)
        self.v_he = np.empty(nv + ne + n_face_points, INDEX)
        self.f_he = None
        self.k, self.corner_child_face = k, corner_child_face
        h = p.corners
        self.hp = hp = p.prev[h]
        self.out_h = out_h = first_half(h)
        self.spoke = spoke = 2 * (2 * ne + k)
        self.in_h = in_h = second_half(hp)
        next_[out_h], next_[in_h] = spoke, out_h
        tail[out_h] = p.tail[h]
        tail[spoke] = nv + (h >> 1)
        tail[in_h] = nv + (hp >> 1)
        face[out_h] = face[spoke] = face[in_h] = corner_child_face
        self._boundary_halves(p)
        self._vertex_and_edge_point_halfedges(p)
        self.corner_values = {"vertex": [out_h], "edge": [spoke], "prev_edge": [in_h],
                              "face": []}

    def _boundary_halves(self, p):
        """Child boundary loops: each parent boundary halfedge b becomes first_half(b) ->
        second_half(b) -> first_half(next(b))."""
        b = p.boundary
        if len(b) == 0:
            return
        fb, sb = first_half(b), second_half(b)
        self.tail[fb] = p.tail[b]
        self.tail[sb] = p.nv + (b >> 1)
        self.face[fb] = -1
        self.face[sb] = -1
        self.next[fb] = sb
        self.next[sb] = first_half(p.next[b])

    def _vertex_and_edge_point_halfedges(self, p):
        """v_he of the vertex points (the first half of the parent's v_he, boundary if that
        was) and of the edge points (a second half, the boundary one on a boundary edge)."""
        pv = p.mesh.v_he
        self.v_he[:p.nv] = np.where(pv >= 0, first_half(np.maximum(pv, 0)), -1)
        e = np.arange(p.ne, dtype=INDEX)
        self.v_he[p.nv:p.nv + p.ne] = np.where(p.face[2 * e + 1] < 0, 4 * e + 1, 4 * e + 2)


class Refinement:
    """One level of a scheme: the child mesh plus what is needed to push more vertex data
    (or the sparse operator) through the same masks.

    A scheme subclass defines its masks (:meth:`smooth_vertex_mask`, :meth:`edge_points`,
    :meth:`edge_operator`; Catmull-Clark also :meth:`face_points`, :meth:`face_operator` and
    a nonzero :attr:`n_face_points`) and its face wiring (:meth:`corner_faces`,
    :meth:`wire_faces`, :attr:`children_per_face`).
    """

    #: face points of the child (placed after the edge points)
    n_face_points = 0
    #: child faces per parent face: an int, or (F,) ints (consecutive child faces per parent)
    children_per_face = 4

    def __init__(self, mesh, boundary, crease_rule):
        p = self.p = Parent(mesh)
        s_e, s_v = cr.parent_sharpness(mesh, boundary)
        child_h = cr.child_edge_sharpness(mesh, s_e, crease_rule)
        self.s_e, self.s_v, self.child_h = s_e, s_v, child_h
        self.pe = cr.edge_point_crease_weight(s_e, child_h, crease_rule)
        faces_at = np.bincount(p.tail[p.face >= 0], minlength=p.nv).astype(np.float64)
        self._blend_vertex_masks(cr.vertex_rules(mesh, s_e, s_v, child_h, crease_rule),
                                 *self.smooth_vertex_mask(faces_at))

    # -- masks (the scheme's) ---------------------------------------------------------------------
    def smooth_vertex_mask(self, faces_at):
        """Smooth (and dart) vertex mask from the number of faces at each vertex (V,) float64:
        self weight (V,), neighbour (tip) weight per outgoing halfedge (2E,), face-point weight
        per outgoing halfedge (2E,) or None."""
        raise NotImplementedError

    def edge_points(self, x, fp):
        """Edge points (E,) or (E, d) of vertex data x, face points fp (None without)."""
        raise NotImplementedError

    def face_points(self, x):
        """Face points (F,) or (F, d) of vertex data x, or None for a scheme without."""
        return None

    def edge_operator(self, faces):
        """Sparse (E, V) edge-point rows; ``faces`` is :meth:`face_operator` (or None)."""
        raise NotImplementedError

    def face_operator(self):
        """Sparse (F, V) face-point rows, or None for a scheme without."""
        return None

    def corner_faces(self, k):
        """Child face (C,) of the corner face of each parent corner k (C,)."""
        raise NotImplementedError

    def wire_faces(self, c):
        """Complete the child connectivity in the :class:`Scaffold` c (in place)."""
        raise NotImplementedError

    # -- sharpness blending -----------------------------------------------------------------------
    def _blend_vertex_masks(self, rules, smooth_self, smooth_nbr, smooth_face):
        """Vertex masks of the parent's and of the child's rule, blended by the fraction of
        the parent's (1 where the rule does not change); isolated vertices stay put."""
        p = self.p
        mesh = p.mesh
        p_rule, c_rule, w = rules
        s_h = np.repeat(self.s_e, 2)
        ps, pn, pf = cr.vertex_mask_weights(mesh, p_rule, s_h > 0, smooth_self, smooth_nbr,
                                            smooth_face)
        cs, cn, cf = cr.vertex_mask_weights(mesh, c_rule, self.child_h > 0, smooth_self,
                                            smooth_nbr, smooth_face)
        wh = w[p.tail]
        self.w_self = blend(w, ps, cs)
        self.w_nbr = blend(wh, pn, cn)
        self.w_face = None if smooth_face is None else blend(wh, pf, cf)
        self.w_self[mesh.v_he[: p.nv] < 0] = 1.0

    # -- vertex data ------------------------------------------------------------------------------
    def vertex_points(self, x, fp):
        """Child values at the parent vertices (V,) or (V, d) of vertex data x, face points fp."""
        p = self.p
        ws = self.w_self if x.ndim == 1 else self.w_self[:, None]
        vp = ws * x + scatter_sum(p.tail, self.w_nbr, x[p.tip], p.nv)
        if fp is not None:
            inner = p.face >= 0
            vp += scatter_sum(p.tail[inner], self.w_face[inner], fp[p.face[inner]], p.nv)
        return vp

    def apply(self, x):
        """Child values (vertex, edge, then face points) of vertex data x (V rows, float)."""
        x = np.asarray(x, np.float64)
        fp = self.face_points(x)
        out = [self.vertex_points(x, fp), self.edge_points(x, fp)]
        return np.concatenate(out if fp is None else out + [fp])

    def operator(self):
        """Sparse S (n_child_vertices, V) with child = S @ parent for vertex data."""
        import scipy.sparse as sp

        p = self.p
        v = np.arange(p.nv)
        vertex = sp.csr_matrix((np.concatenate([self.w_self, self.w_nbr]),
                                (np.concatenate([v, p.tail]), np.concatenate([v, p.tip]))),
                               shape=(p.nv, p.nv))
        faces = self.face_operator()
        if faces is not None:
            inner = p.face >= 0
            vertex = vertex + sp.csr_matrix(
                (self.w_face[inner], (p.tail[inner], p.face[inner])), shape=(p.nv, p.nf)) @ faces
        rows = [vertex, self.edge_operator(faces)]
        return sp.vstack(rows if faces is None else rows + [faces]).tocsr()

    # -- connectivity and attributes --------------------------------------------------------------
    def child(self, cls):
        """The child mesh (a ``cls``, :class:`meshkit.Mesh`) with its attributes."""
        p = self.p
        k = np.arange(p.n_corners, dtype=INDEX)
        c = Scaffold(p, k, self.n_face_points, self.corner_faces(k))
        self.wire_faces(c)
        positions = self.apply(p.mesh.positions)
        prev = np.empty_like(c.next)
        prev[c.next] = np.arange(len(c.next), dtype=c.next.dtype)
        child = cls._from_arrays(positions, c.next, prev, c.tail, c.face, c.v_he, c.f_he)
        self.transfer_corner_data(child, c.corner_values)
        self.transfer_edge_and_vertex_data(child)
        for name, arr in p.mesh.face_data.items():
            child.face_data[name] = np.repeat(arr, self.children_per_face, axis=0)
        return child

    def transfer_corner_data(self, child, placed):
        """Float corner data, interpolated linearly inside each parent face (FVAR_LINEAR_ALL):
        a child corner at a parent vertex keeps that corner's value, at an edge point takes
        the midpoint of its edge in the face, at a face point the mean over the face.
        ``placed`` is :attr:`Scaffold.corner_values`."""
        p = self.p
        for name, arr in p.mesh.corner_data.items():
            vals = arr[p.corners]
            if not np.issubdtype(vals.dtype, np.floating):
                continue
            mid = p.corner_midpoints(vals)
            out = np.zeros((child.n_halfedge_slots,) + vals.shape[1:])
            for kind, halves in placed.items():
                if not halves:
                    continue
                if kind == "vertex":
                    value = vals
                elif kind == "edge":
                    value = mid
                elif kind == "prev_edge":
                    value = mid[p.prev_corner]
                else:
                    value = p.face_means(vals)[p.corner_face]
                for q in halves:
                    out[q] = value
            child.corner_data[name] = out

    def transfer_edge_and_vertex_data(self, child):
        """Creases, vertex sharpness and other edge / vertex attributes of the child."""
        p = self.p
        mesh = p.mesh
        n_inner = child.n_edges - 2 * p.ne
        for name, arr in mesh.edge_data.items():
            if name == "crease":
                user = np.asarray(arr, np.float32)
                halves = self.child_h.copy()
                bnd = np.repeat(mesh.is_boundary_edge()[: p.ne], 2)
                halves[bnd] = cr.decrement(np.repeat(user, 2))[bnd]
                halves = halves.astype(np.float64)
                halves[np.repeat(np.isinf(arr), 2)] = np.inf  # keep the user's "infinite"
                child.edge_data[name] = np.concatenate([halves, np.zeros(n_inner)])
            else:
                child.edge_data[name] = np.concatenate(
                    [np.repeat(arr, 2, axis=0), np.zeros((n_inner,) + arr.shape[1:], arr.dtype)])
        n_new = p.ne + self.n_face_points
        for name, arr in mesh.vertex_data.items():
            if name == "position":
                continue
            if name == "corner":
                vals = cr.decrement(np.asarray(arr, np.float32)).astype(np.float64)
                vals[np.isinf(arr)] = np.inf
                child.vertex_data[name] = np.concatenate([vals, np.zeros(n_new)])
            elif np.issubdtype(arr.dtype, np.floating):
                child.vertex_data[name] = self.apply(arr)
            else:
                # a new point inherits from its first parent vertex
                extra = [arr[p.edge_ends[0]]]
                if self.n_face_points:
                    extra.append(arr[p.tail[p.corners[p.offsets[:-1]]]])
                child.vertex_data[name] = np.concatenate([arr] + extra)
