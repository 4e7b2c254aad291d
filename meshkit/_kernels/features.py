"""Feature rules shared by simplification, remeshing and the Mesh operators.

- Feature-edge flags (:func:`feature_edge_flags`): one uint8 per edge, a bit per reason
  (BOUNDARY, CREASE, SEAM, SHARP); nonzero means the edge is a feature line.
- Vertex classes (:func:`vertex_class`): SMOOTH (no feature edge), LINE (exactly two), CORNER
  (any other number, a tagged sharp vertex, an isolated vertex, or -- when a kink limit is
  given -- a line vertex whose two feature edges turn by more than it). A corner never moves
  and is never removed; a line vertex only moves along its line.
- The after-collapse attribute rule (:func:`merge_collapsed_edges`): when a collapse merges
  the two other edges of a removed triangle, the kept edge gets the features of both
  (bitwise or) and the larger crease sharpness; the surviving vertex gets the larger vertex
  sharpness. The Mesh operator, the simplification loop and the remeshing passes apply it.

Arrays of size 1 stand for an absent attribute (a mesh without creases passes a 1-element
placeholder), so one compiled rule serves every caller.
"""

import numpy as np
from numba import njit

# feature-edge flag bits
BOUNDARY, CREASE, SEAM, SHARP = 1, 2, 4, 8
# vertex classes
SMOOTH, LINE, CORNER = 0, 1, 2
#: ``cos_kink`` value that switches the kink test off (line vertices stay lines at any turn)
NO_KINK = -2.0


def feature_edge_flags(he_face, he_next, *, boundary=True, crease=None, uv=None,
                       face_normals=None, cos_sharp=None):
    """Feature flags of the edges of a compact mesh.

    Parameters
    ----------
    he_face, he_next : (2 n_edges,) int arrays
        Face and next halfedge of every halfedge (halfedges 2e, 2e + 1 form edge e).
    boundary : bool
        Flag boundary edges (one side without a face) BOUNDARY.
    crease : (n_edges,) float array, optional
        Edges with crease > 0 are flagged CREASE.
    uv : (2 n_edges, 2) float array, optional
        Corner UVs: interior edges whose two faces see different UVs at either endpoint are
        flagged SEAM.
    face_normals : (n_faces, 3) float array, optional
        Unit face normals; with ``cos_sharp``, interior edges whose two normals have a cosine
        below ``cos_sharp`` are flagged SHARP.

    Returns
    -------
    (n_edges,) uint8 bit flags.
    """
    hf = np.asarray(he_face).reshape(-1, 2)
    ne = hf.shape[0]
    is_boundary = (hf[:, 0] < 0) | (hf[:, 1] < 0)   # (a 2-wide any(axis=1) is ~10x slower)
    feat = np.zeros(ne, np.uint8)
    if boundary:
        feat[is_boundary] |= BOUNDARY
    if crease is not None:
        feat[np.asarray(crease) > 0] |= CREASE
    inner = ~is_boundary
    if uv is not None:
        h = np.arange(0, 2 * ne, 2)
        t = h + 1
        same = (np.all(uv[h] == uv[he_next[t]], axis=1) & np.all(uv[t] == uv[he_next[h]], axis=1))
        feat[inner & ~same] |= SEAM
    if face_normals is not None and cos_sharp is not None:
        n = face_normals
        f0, f1 = hf[inner, 0], hf[inner, 1]
        cosang = np.einsum("ij,ij->i", n[f0], n[f1])
        sharp = np.zeros(ne, bool)
        sharp[np.flatnonzero(inner)] = cosang < cos_sharp
        feat[sharp] |= SHARP
    return feat


@njit(inline="always")
def vertex_class(conn, pos, feat, sharp, cos_kink, v):
    """Class of vertex v (SMOOTH, LINE or CORNER) from the feature edges around it (``feat``
    nonzero), its tag ``sharp[v]`` and the kink limit ``cos_kink`` (NO_KINK: none)."""
    he_next = conn.he_next
    he_tail = conn.he_tail
    v_he = conn.v_he
    if sharp[v]:
        return CORNER
    h0 = v_he[v]
    if h0 < 0:
        return CORNER
    n = 0
    g1 = -1
    g2 = -1
    h = h0
    while True:
        if feat[h >> 1] != 0:
            n += 1
            if g1 < 0:
                g1 = h
            else:
                g2 = h
        h = he_next[h ^ 1]
        if h == h0:
            break
    if n == 0:
        return SMOOTH
    if n != 2:
        return CORNER
    if cos_kink > -1.0:
        n1 = he_tail[g1 ^ 1]
        n2 = he_tail[g2 ^ 1]
        ux = pos[v, 0] - pos[n1, 0]
        uy = pos[v, 1] - pos[n1, 1]
        uz = pos[v, 2] - pos[n1, 2]
        wx = pos[n2, 0] - pos[v, 0]
        wy = pos[n2, 1] - pos[v, 1]
        wz = pos[n2, 2] - pos[v, 2]
        d = ux * wx + uy * wy + uz * wz
        uu = ux * ux + uy * uy + uz * uz
        ww = wx * wx + wy * wy + wz * wz
        if d <= 0.0 or d * d < cos_kink * cos_kink * uu * ww:
            return CORNER
    return LINE


@njit(cache=True, _nrt=False)
def vertex_classes(conn, pos, feat, sharp, cos_kink, vclass):
    """:func:`vertex_class` of every live vertex into ``vclass`` (int8)."""
    v_dead = conn.v_dead
    for v in range(v_dead.size):
        if not v_dead[v]:
            vclass[v] = vertex_class(conn, pos, feat, sharp, cos_kink, v)


@njit(inline="always")
def merge_collapsed_edges(feat, crease, out, keep1, keep2):
    """Edge attributes after a collapse whose ``out`` (the collapse kernel's) names the edges
    merged away (out[1] into ``keep1``, the edge of next(h); out[2] into ``keep2``, the edge of
    prev(twin h); -1 where none): the kept edge gets the features of both and the larger
    crease sharpness."""
    if out[1] >= 0:
        if feat.size > 1:
            feat[keep1] |= feat[out[1]]
        if crease.size > 1:
            crease[keep1] = max(crease[keep1], crease[out[1]])
    if out[2] >= 0:
        if feat.size > 1:
            feat[keep2] |= feat[out[2]]
        if crease.size > 1:
            crease[keep2] = max(crease[keep2], crease[out[2]])


@njit(cache=True, _nrt=False)
def collapse_attributes(feat, crease, vsharp, out, a, keep1, keep2):
    """The whole after-collapse rule, for the Mesh operator: :func:`merge_collapsed_edges`,
    and the survivor out[0] gets the larger vertex sharpness of itself and the removed
    vertex a (the bulk kernels never remove a sharp vertex, so there it changes nothing)."""
    merge_collapsed_edges(feat, crease, out, keep1, keep2)
    if vsharp.size > 1:
        b = out[0]
        vsharp[b] = max(vsharp[a], vsharp[b])
