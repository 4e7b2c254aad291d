"""Inline navigation helpers: the one vocabulary every kernel uses.

Halfedges come in pairs: ``twin(h) = h ^ 1``, ``edge(h) = h >> 1``, ``halfedge(e, i) = 2 e + i``.
Rotations follow pmp-library's names for counter-clockwise oriented faces: ``ccw_rotated(h)`` is the
next outgoing halfedge of the same tail vertex counter-clockwise, ``cw_rotated(h)`` clockwise.
"""

from numba import njit


@njit(inline="always")
def twin(h):
    return h ^ 1


@njit(inline="always")
def edge_of(h):
    return h >> 1


@njit(inline="always")
def halfedge_of(e, i):
    return 2 * e + i


@njit(inline="always")
def tip(he_tail, h):
    return he_tail[h ^ 1]


@njit(inline="always")
def cw_rotated(he_next, h):
    """Next outgoing halfedge of tail(h), clockwise (h must be outgoing)."""
    return he_next[h ^ 1]


@njit(inline="always")
def ccw_rotated(he_prev, h):
    """Next outgoing halfedge of tail(h), counter-clockwise."""
    return he_prev[h] ^ 1


@njit(inline="always")
def is_boundary_halfedge(he_face, h):
    return he_face[h] < 0


@njit(inline="always")
def is_boundary_edge(he_face, e):
    return he_face[2 * e] < 0 or he_face[2 * e + 1] < 0


@njit(inline="always")
def is_boundary_vertex(he_face, v_he, v):
    h = v_he[v]
    return h >= 0 and he_face[h] < 0


@njit(inline="always")
def link(he_next, he_prev, a, b):
    """Make b follow a in its loop (sets next and prev together)."""
    he_next[a] = b
    he_prev[b] = a
