"""Child connectivity shared by the subdivision schemes, built straight from the parent's
half-edge arrays (vectorized numpy, no face-list rebuild).

Numbering of the child (parent compact, V vertices, E edges, F faces, C face corners):

- vertices: the V vertex points first (vertex i stays vertex i), then one edge point per parent
  edge (V + e), then, for Catmull-Clark, one face point per parent face (V + E + f);
- edges: parent edge e splits into child edges 2e (at tail(2e)) and 2e + 1 (at tail(2e+1));
  their halfedges are 4e (tail(2e) -> edge point), 4e + 1 (edge point -> tail(2e)),
  4e + 2 (edge point -> tail(2e+1)), 4e + 3 (tail(2e+1) -> edge point). So parent halfedge h
  has the child halves ``first_half(h)`` (from its tail) and ``second_half(h)`` (to its tip),
  in the same direction. New interior edges follow, 2E + k for the parent corner k.
"""

import numpy as np

INDEX = np.int32


def first_half(h):
    """Child halfedge from tail(h) to the edge point, same direction as h."""
    return 4 * (h >> 1) + 3 * (h & 1)


def second_half(h):
    """Child halfedge from the edge point to tip(h), same direction as h."""
    return 4 * (h >> 1) + 2 - (h & 1)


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
        self.boundary = np.flatnonzero(self.face < 0)     # boundary halfedges
        self.tip = self.tail.reshape(-1, 2)[:, ::-1].ravel()


def boundary_halves(p, tail, next_, face):
    """Write the child boundary loops: each parent boundary halfedge b becomes first_half(b) ->
    second_half(b) -> first_half(next(b))."""
    b = p.boundary
    if len(b) == 0:
        return
    fb, sb = first_half(b), second_half(b)
    tail[fb] = p.tail[b]
    tail[sb] = p.nv + (b >> 1)
    face[fb] = -1
    face[sb] = -1
    next_[fb] = sb
    next_[sb] = first_half(p.next[b])


def vertex_and_edge_point_halfedges(p, v_he):
    """v_he of the vertex points (the first half of the parent's v_he, boundary if that was)
    and of the edge points (a second half, the boundary one on a boundary edge)."""
    pv = p.mesh.v_he
    out = np.where(pv >= 0, first_half(np.maximum(pv, 0)), -1)
    v_he[:p.nv] = out
    e = np.arange(p.ne, dtype=INDEX)
    v_he[p.nv:p.nv + p.ne] = np.where(p.face[2 * e + 1] < 0, 4 * e + 1, 4 * e + 2)


def assemble(cls, positions, next_, tail, face, v_he, f_he):
    """A Mesh from child arrays (he_prev derived from he_next)."""
    prev = np.empty_like(next_)
    prev[next_] = np.arange(len(next_), dtype=next_.dtype)
    return cls._from_arrays(positions, next_, prev, tail, face, v_he, f_he)


def corner_midpoints(p, values):
    """Value at the middle of each corner's edge inside its face: mean of the corner value at
    the start and at the end of the corner's halfedge (face-varying linear interpolation)."""
    k = np.arange(p.n_corners)
    nk = p.corner_of[p.next[p.corners]]
    return 0.5 * (values[k] + values[nk])


def scatter_sum(index, weights, values, n):
    """out[i] = sum of weights * values over entries with index i; values (m,) or (m, d)."""
    if values.ndim == 1:
        return np.bincount(index, weights=weights * values, minlength=n)
    out = np.empty((n, values.shape[1]))
    for j in range(values.shape[1]):
        out[:, j] = np.bincount(index, weights=weights * values[:, j], minlength=n)
    return out
