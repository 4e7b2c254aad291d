"""Vectorized geometric quantities of a mesh.

Every function returns one row per *slot* (``mesh.n_face_slots`` rows for face quantities, and so
on); rows of dead elements are NaN. Lengths are in the units of the positions, areas in those
units squared, angles in radians unless the name says degrees.
"""

import numpy as np

__all__ = [
    "face_area_vectors", "face_normals", "face_areas", "face_centroids", "edge_lengths",
    "vertex_normals", "corner_angles", "triangle_quality", "bounding_box", "bounding_box_diagonal",
]


def _corners(mesh):
    face_ids, offsets, hes = mesh.face_loops()
    return face_ids, offsets, hes


def face_area_vectors(mesh):
    """(n_face_slots, 3) float: Newell area vector of each face (normal times area).

    For a planar polygon its length is the area; for a non-planar one it is the area of the
    projection onto the best plane (Newell's method), computed about the face centroid so large
    coordinates lose no precision.
    """
    face_ids, offsets, hes = _corners(mesh)
    out = np.full((mesh.n_face_slots, 3), np.nan)
    if len(face_ids) == 0:
        return out
    p = mesh.positions[mesh.he_tail[hes]]
    nxt = mesh.he_next[hes]
    q = mesh.positions[mesh.he_tail[nxt]]
    deg = np.diff(offsets)
    if deg.min() == deg.max() == 3:
        t = p.reshape(-1, 3, 3)
        out[face_ids] = 0.5 * np.cross(t[:, 1] - t[:, 0], t[:, 2] - t[:, 0])
        return out
    c = np.add.reduceat(p, offsets[:-1], axis=0) / deg[:, None]
    cc = np.repeat(c, deg, axis=0)
    out[face_ids] = 0.5 * np.add.reduceat(np.cross(p - cc, q - cc), offsets[:-1], axis=0)
    return out


def face_normals(mesh):
    """(n_face_slots, 3) float: unit normals (Newell for polygons); zero for zero-area faces."""
    a = face_area_vectors(mesh)
    n = np.linalg.norm(a, axis=1, keepdims=True)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(n > 0, a / np.where(n > 0, n, 1), 0.0 * a)


def face_areas(mesh):
    """(n_face_slots,) float: face areas (Newell area for polygons)."""
    return np.linalg.norm(face_area_vectors(mesh), axis=1)


def face_centroids(mesh):
    """(n_face_slots, 3) float: average of each face's vertex positions."""
    face_ids, offsets, hes = _corners(mesh)
    out = np.full((mesh.n_face_slots, 3), np.nan)
    if len(face_ids):
        p = mesh.positions[mesh.he_tail[hes]]
        out[face_ids] = np.add.reduceat(p, offsets[:-1], axis=0) / np.diff(offsets)[:, None]
    return out


def edge_lengths(mesh):
    """(n_edge_slots,) float: Euclidean edge lengths."""
    ev = mesh.edge_vertices()
    p = mesh.positions
    out = np.linalg.norm(p[ev[:, 1]] - p[ev[:, 0]], axis=1) if len(ev) else np.zeros(0)
    out[mesh.e_dead] = np.nan
    return out


def vertex_normals(mesh):
    """(n_vertex_slots, 3) float: area-weighted unit vertex normals.

    The normal of a vertex is the normalized sum of the Newell area vectors of its faces (so
    each face counts with its area). Isolated vertices get a zero vector, dead ones NaN.
    """
    face_ids, offsets, hes = _corners(mesh)
    a = face_area_vectors(mesh)
    acc = np.zeros((mesh.n_vertex_slots, 3))
    if len(hes):
        fa = np.repeat(a[face_ids], np.diff(offsets), axis=0)
        _scatter_add(acc, mesh.he_tail[hes], fa)
    n = np.linalg.norm(acc, axis=1, keepdims=True)
    out = np.where(n > 0, acc / np.where(n > 0, n, 1), 0.0)
    out[mesh.v_dead] = np.nan
    return out


def _scatter_add(acc, idx, val):
    for k in range(acc.shape[1]):
        acc[:, k] += np.bincount(idx, weights=val[:, k], minlength=acc.shape[0])


def corner_angles(mesh):
    """(n_halfedge_slots,) float: interior angle (radians) at the tail of each halfedge inside
    its face; NaN for boundary and dead halfedges."""
    face_ids, offsets, hes = _corners(mesh)
    out = np.full(mesh.n_halfedge_slots, np.nan)
    if len(hes) == 0:
        return out
    p = mesh.positions
    v = p[mesh.he_tail[hes]]
    a = p[mesh.he_tail[mesh.he_next[hes]]] - v
    b = p[mesh.he_tail[mesh.he_prev[hes]]] - v
    cross = np.linalg.norm(np.cross(a, b), axis=1)
    dot = np.einsum("ij,ij->i", a, b)
    out[hes] = np.arctan2(cross, dot)
    return out


def triangle_quality(mesh):
    """Quality of triangles: minimum angle (degrees) and aspect ratio.

    Returns
    -------
    min_angle : (n_face_slots,) float
        Smallest interior angle in degrees (60 for an equilateral triangle); NaN for dead faces
        and non-triangles.
    aspect_ratio : (n_face_slots,) float
        Circumradius over twice the inradius, R / (2 r): 1 for an equilateral triangle, growing
        without bound as the triangle degenerates (inf for zero area).
    """
    face_ids, offsets, hes = _corners(mesh)
    nf = mesh.n_face_slots
    min_angle = np.full(nf, np.nan)
    aspect = np.full(nf, np.nan)
    deg = np.diff(offsets)
    tri = deg == 3
    if not tri.any():
        return min_angle, aspect
    start = offsets[:-1][tri]
    h = np.stack([hes[start], hes[start + 1], hes[start + 2]], axis=1)
    p = mesh.positions[mesh.he_tail[h]]
    ang = corner_angles(mesh)[h]
    min_angle[face_ids[tri]] = np.degrees(ang.min(axis=1))
    la = np.linalg.norm(p[:, 1] - p[:, 2], axis=1)
    lb = np.linalg.norm(p[:, 2] - p[:, 0], axis=1)
    lc = np.linalg.norm(p[:, 0] - p[:, 1], axis=1)
    s = 0.5 * (la + lb + lc)
    area = 0.5 * np.linalg.norm(np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]), axis=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        r = area / s
        R = la * lb * lc / (4 * area)
        ar = np.where(area > 0, R / (2 * r), np.inf)
    aspect[face_ids[tri]] = ar
    return min_angle, aspect


def bounding_box(mesh):
    """(2, 3) float: min and max corner of the live vertices' positions (zeros if none)."""
    from ._kernels import query

    box = np.zeros((2, 3))
    query.bounds(mesh.positions, mesh.v_dead, box[0], box[1])
    return box


def bounding_box_diagonal(mesh):
    """Length of the bounding-box diagonal (the scale that relative tolerances refer to)."""
    lo, hi = bounding_box(mesh)
    return diagonal_length(lo, hi)


def diagonal_length(lo, hi):
    """|hi - lo| without overflow or underflow (coordinates of 1e200 give 3.5e200, not inf)."""
    d = np.abs(np.asarray(hi, np.float64) - np.asarray(lo, np.float64))
    m = float(d.max()) if d.size else 0.0
    if not m > 0 or not np.isfinite(m):
        return m if np.isfinite(m) else float("inf")
    return m * float(np.linalg.norm(d / m))


def power_of_two_scale(mesh, lo=1e-50, hi=1e50):
    """1.0 when the bounding-box diagonal lies in [lo, hi] (or is 0), else the power of two
    that brings it to about 1: multiplying positions by it is exact, and algorithms that square
    lengths (quadrics, areas, distances) then neither overflow nor underflow."""
    d = bounding_box_diagonal(mesh)
    if d == 0 or not np.isfinite(d) or lo <= d <= hi:
        return 1.0
    return float(2.0 ** -int(np.round(np.log2(d))))
