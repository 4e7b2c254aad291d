"""What Loop and Catmull-Clark share: one refinement level built straight from the parent's
half-edge arrays (no face-list rebuild, no pairing).

A scheme module subclasses :class:`Refinement` and supplies only its masks (smooth vertex
weights, the edge- and face-point weights, and the same masks as a sparse operator) and the
kernel that applies them. Everything else is here, once: the sharpness of the level and the
blending of the smooth and sharp masks, the child connectivity (one pass of
:func:`meshkit._kernels.subdivide.refine_connectivity` over the parent's corners), and the
transfer of corner, edge, vertex and face data.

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


def _rows(a):
    """``a`` (n, ...) as an (n, d) array (a view where possible; d = 1 for (n,))."""
    return a.reshape(len(a), int(np.prod(a.shape[1:], dtype=np.int64)))


class Parent:
    """Arrays of a compact parent mesh that both schemes use (the numpy-side ones on demand)."""

    def __init__(self, mesh):
        self.mesh = mesh
        self.nv, self.ne, self.nf = mesh.n_vertices, mesh.n_edges, mesh.n_faces
        self.next = mesh.he_next
        self.prev = mesh.he_prev
        self.tail = mesh.he_tail
        self.face = mesh.he_face
        _, offsets, hes = mesh.face_loops()
        self.offsets = offsets                            # int64, as the kernels take it
        self.corners = hes                                # corner k -> halfedge
        self.n_corners = len(self.corners)

    @cached_property
    def record(self):
        """The kernels' :class:`meshkit._kernels.subdivide.Parent` record."""
        from .._kernels.subdivide import Parent as Record

        return Record(self.next, self.prev, self.tail, self.face, self.mesh.v_he,
                      self.corners, self.offsets)

    @cached_property
    def deg(self):
        return np.diff(self.offsets)

    def face_means(self, vals, index, rows, out):
        """Mean over each face of ``vals[index[rows]]`` (rows (C,) per corner) into ``out``
        (F, d), rounded exactly like ``np.add.reduceat(vals[index[rows]], offsets[:-1]) /
        deg``."""
        from .._kernels import subdivide as ks

        ks.face_means(vals, index, rows, self.offsets, out)
        big = np.flatnonzero(self.deg > ks.MAX_PLAIN_DEGREE)
        if len(big):      # numpy's own pairwise sums for the large faces
            lo, hi = self.offsets[big], self.offsets[big + 1]
            sel = np.concatenate([np.arange(a, b) for a, b in zip(lo, hi)])
            starts = np.concatenate([[0], np.cumsum(hi - lo)[:-1]])
            out[big] = (np.add.reduceat(vals[index[rows[sel]]], starts, axis=0)
                        / self.deg[big][:, None])
        return out

    @cached_property
    def corner_face(self):
        return np.repeat(np.arange(self.nf, dtype=INDEX), self.deg)

    @cached_property
    def tip(self):
        return self.tail.reshape(-1, 2)[:, ::-1].ravel()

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


class Refinement:
    """One level of a scheme: the child mesh plus what is needed to push more vertex data
    (or the sparse operator) through the same masks.

    A scheme subclass defines its masks (:meth:`smooth_vertex_mask`, :meth:`points`,
    :meth:`edge_operator`; Catmull-Clark also :meth:`face_operator` and a nonzero
    :attr:`n_face_points`), :attr:`is_loop` (the child wiring) and
    :attr:`children_per_face`.
    """

    #: face points of the child (placed after the edge points)
    n_face_points = 0
    #: child faces per parent face: an int, or (F,) ints (consecutive child faces per parent)
    children_per_face = 4
    #: Loop's wiring (three corner triangles and a centre one per face), else Catmull-Clark's
    is_loop = True

    def __init__(self, mesh, boundary, crease_rule):
        from .._kernels import subdivide as ks

        p = self.p = Parent(mesh)
        s_e, s_v = cr.parent_sharpness(mesh, boundary)
        self.s_e, self.s_v = s_e, s_v
        faces_at = np.empty(p.nv)
        n_boundary = ks.faces_at_vertices(p.tail, p.face, faces_at)
        #: no boundary halfedge: every outgoing halfedge has a face
        self.closed = n_boundary == 0
        #: nothing sharp (closed, no creases, no corners): every vertex keeps the smooth rule
        #: and no rule changes, so the blended masks are exactly the smooth ones
        self.smooth = not s_e.any() and not s_v.any()
        smooth = self.smooth_vertex_mask(faces_at)
        if self.smooth:
            self.child_h = np.zeros(2 * p.ne, cr.F32)
            self.pe = np.zeros(p.ne)
            self.w_self, self.w_nbr, self.w_face = smooth
            self.w_self = np.array(self.w_self, np.float64)
            self.w_self[mesh.v_he[: p.nv] < 0] = 1.0
            return
        child_h = cr.child_edge_sharpness(mesh, s_e, crease_rule)
        self.child_h = child_h
        self.pe = cr.edge_point_crease_weight(s_e, child_h, crease_rule)
        self._blend_vertex_masks(cr.vertex_rules(mesh, s_e, s_v, child_h, crease_rule),
                                 *smooth)

    # -- masks (the scheme's) ---------------------------------------------------------------------
    def smooth_vertex_mask(self, faces_at):
        """Smooth (and dart) vertex mask from the number of faces at each vertex (V,) float64:
        self weight (V,), neighbour (tip) weight per outgoing halfedge (2E,), face-point weight
        per outgoing halfedge (2E,) or None."""
        raise NotImplementedError

    def points(self, x, out):
        """Write the child values (vertex, edge, then face points) of vertex data x (V, d)
        float64, C-contiguous, into ``out`` (n_child_vertices, d)."""
        raise NotImplementedError

    def edge_operator(self, faces):
        """Sparse (E, V) edge-point rows; ``faces`` is :meth:`face_operator` (or None)."""
        raise NotImplementedError

    def face_operator(self):
        """Sparse (F, V) face-point rows, or None for a scheme without."""
        return None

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
    def apply(self, x):
        """Child values (vertex, edge, then face points) of vertex data x (V rows, float)."""
        x = np.asarray(x, np.float64)
        flat = x.ndim == 1
        x2 = np.ascontiguousarray(_rows(x))
        out = np.empty((self.p.nv + self.p.ne + self.n_face_points, x2.shape[1]))
        self.points(x2, out)
        return out[:, 0].copy() if flat else out

    def halfedge_weights(self):
        """Neighbour and face-point weights (2E,) float64 per outgoing halfedge (face weights
        None for a scheme without face points)."""
        return self.w_nbr, self.w_face

    def operator(self):
        """Sparse S (n_child_vertices, V) with child = S @ parent for vertex data."""
        import scipy.sparse as sp

        p = self.p
        v = np.arange(p.nv)
        w_nbr, w_face = self.halfedge_weights()
        vertex = sp.csr_matrix((np.concatenate([self.w_self, w_nbr]),
                                (np.concatenate([v, p.tail]), np.concatenate([v, p.tip]))),
                               shape=(p.nv, p.nv))
        faces = self.face_operator()
        if faces is not None:
            inner = p.face >= 0
            vertex = vertex + sp.csr_matrix(
                (w_face[inner], (p.tail[inner], p.face[inner])), shape=(p.nv, p.nf)) @ faces
        rows = [vertex, self.edge_operator(faces)]
        return sp.vstack(rows if faces is None else rows + [faces]).tocsr()

    # -- connectivity and attributes --------------------------------------------------------------
    def child(self, cls):
        """The child mesh (a ``cls``, :class:`meshkit.Mesh`) with its attributes."""
        from .._kernels import subdivide as ks

        p = self.p
        n_child_h = 2 * (2 * p.ne + p.n_corners)
        c = ks.Child(*(np.empty(n, INDEX) for n in (n_child_h,) * 4 + (
            p.nv + p.ne + self.n_face_points, 4 * p.nf if self.is_loop else p.n_corners)))
        ks.refine_connectivity(p.record, self.is_loop, c)
        positions = self.apply(p.mesh.positions)
        child = cls._from_arrays(positions, *c, adopt=True)
        self.transfer_corner_data(child)
        self.transfer_edge_and_vertex_data(child)
        for name, arr in p.mesh.face_data.items():
            child.face_data[name] = np.repeat(arr, self.children_per_face, axis=0)
        return child

    def transfer_corner_data(self, child):
        """Float corner data, interpolated linearly inside each parent face (FVAR_LINEAR_ALL):
        a child corner at a parent vertex keeps that corner's value, at an edge point takes
        the midpoint of its edge in the face, at a face point the mean over the face."""
        from .._kernels import subdivide as ks

        p = self.p
        for name, arr in p.mesh.corner_data.items():
            vals = arr[p.corners]
            if not np.issubdtype(vals.dtype, np.floating):
                continue
            if vals.dtype != np.float64:
                # float32 / float16 data is averaged in its own precision (stored as float64)
                child.corner_data[name] = self._corner_values_numpy(vals, child.n_halfedge_slots)
                continue
            flat = _rows(vals)
            flat = np.ascontiguousarray(flat, np.float64)
            means = np.empty((0 if self.is_loop else p.nf, flat.shape[1]))
            if not self.is_loop:
                rows = np.arange(p.n_corners)
                p.face_means(flat, rows, rows, means)
            out = np.zeros((child.n_halfedge_slots, flat.shape[1]))
            ks.corner_values(p.record, self.is_loop, flat, means, out)
            child.corner_data[name] = out.reshape((len(out),) + vals.shape[1:])

    def _corner_values_numpy(self, vals, n_child_h):
        """:func:`meshkit._kernels.subdivide.corner_values` in numpy, with the arithmetic in
        the dtype of ``vals`` (C, ...) (float64 output)."""
        p = self.p
        start = np.repeat(p.offsets[:-1], p.deg)
        deg = np.repeat(p.deg, p.deg)
        k = np.arange(p.n_corners)
        kn = start + (k - start + 1) % deg
        kp = start + (k - start - 1) % deg
        h, hp = p.corners, p.corners[kp]
        mid = 0.5 * (vals[k] + vals[kn])
        spoke = 2 * (2 * p.ne + k)
        out = np.zeros((n_child_h,) + vals.shape[1:])
        out[first_half(h)] = vals
        out[spoke] = mid
        out[second_half(hp)] = mid[kp]
        if self.is_loop:
            out[spoke + 1] = mid[kp]
        else:
            d = p.deg[:, None] if vals.ndim == 2 else p.deg
            means = np.add.reduceat(vals, p.offsets[:-1], axis=0) / d
            out[spoke[kp] + 1] = means[p.corner_face]
        return out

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
