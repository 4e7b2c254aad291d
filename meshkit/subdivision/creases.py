"""Sharpness rules shared by Loop and Catmull-Clark: OpenSubdiv's Sdc semantics, vectorized.

Sharpness is a float per edge (``edge_data["crease"]``) and per vertex (``vertex_data["corner"]``):
0 (or less) smooth, 10 or more (``inf`` too) infinitely sharp, semi-sharp in between. Boundary
edges are always infinitely sharp; with ``boundary="edge_and_corner"`` a boundary vertex with a
single incident face is an infinitely sharp corner too.

Like OpenSubdiv, sharpness arithmetic (decrements, Chaikin averages, transition weights) is done
in single precision, so results agree with OpenSubdiv to double-precision round-off rather than
to ~1e-8; mask weights themselves are double precision.

Vertex rules: a vertex with sharpness > 0 is a corner; otherwise by its number of sharp
incident edges: 0 smooth, 1 dart, 2 crease, more corner. Per level a sharpness s becomes 0 if
s <= 1, s - 1 if 1 < s < 10, and stays 10 if s >= 10 (uniform rule); with the Chaikin rule the
child edge at an end vertex gets 0.75 s + 0.25 (mean of the other semi-sharp edges there) - 1
when that vertex has two or more semi-sharp edges. Edge points blend with the unclamped parent
sharpness whenever a child half goes smooth (see :func:`edge_point_crease_weight`), and float32
sums of three or more terms follow OpenSubdiv's order (:func:`ordered_sum`).
"""

import numpy as np

__all__ = ["RULE_SMOOTH", "RULE_DART", "RULE_CREASE", "RULE_CORNER", "SHARP_INFINITE",
           "parent_sharpness", "decrement", "child_edge_sharpness", "vertex_rules",
           "edge_point_crease_weight", "vertex_mask_weights", "ordered_sum"]

RULE_SMOOTH, RULE_DART, RULE_CREASE, RULE_CORNER = 1, 2, 4, 8
SHARP_INFINITE = np.float32(10.0)
F32 = np.float32


def parent_sharpness(mesh, boundary):
    """Working sharpness of a compact mesh: (edge (E,), vertex (V,)) float32 with the boundary
    rules applied (boundary edges 10; corners of one face 10 with ``edge_and_corner``)."""
    ne, nv = mesh.n_edges, mesh.n_vertices
    s_e = np.zeros(ne, F32)
    if "crease" in mesh.edge_data:
        s_e[:] = np.minimum(np.nan_to_num(mesh.edge_data["crease"], nan=0.0), 10.0)
    hf = mesh.he_face
    s_e[(hf[0::2] < 0) | (hf[1::2] < 0)] = SHARP_INFINITE
    s_v = np.zeros(nv, F32)
    if "corner" in mesh.vertex_data:
        s_v[:] = np.minimum(np.nan_to_num(mesh.vertex_data["corner"], nan=0.0), 10.0)
    if boundary == "edge_and_corner":
        faces_at = np.bincount(mesh.he_tail[mesh.he_face >= 0], minlength=nv)
        corner = mesh.is_boundary_vertex() & (faces_at == 1)
        s_v[corner] = SHARP_INFINITE
    s_e[s_e < 0] = 0
    s_v[s_v < 0] = 0
    return s_e, s_v


def decrement(s):
    """Uniform sharpness decrement of OpenSubdiv (float32): 0 if s <= 1, 10 if s >= 10, else
    s - 1."""
    s = np.asarray(s, F32)
    out = np.where(s > F32(1.0), s - F32(1.0), F32(0.0)).astype(F32)
    out[s >= SHARP_INFINITE] = SHARP_INFINITE
    return out


def child_edge_sharpness(mesh, s_e, crease_rule):
    """Sharpness of the two child edges of every parent edge, per halfedge: ``out[h]`` is the
    child edge next to tail(h) (so edge e's halves are out[2e] at tail(2e) and out[2e+1] at
    tail(2e+1)). float32, (2E,)."""
    s_h = np.repeat(s_e, 2)
    if crease_rule == "uniform":
        return decrement(s_h)
    tails = mesh.he_tail
    nv = mesh.n_vertices
    semi = (s_h > 0) & (s_h < SHARP_INFINITE)
    # outgoing halfedges of v are exactly those with tail v: one per incident edge
    count = np.bincount(tails, weights=semi, minlength=nv)
    total = ordered_sum(mesh, np.where(semi, s_h, F32(0.0)), count)
    n = count[tails]
    valence = np.bincount(tails, minlength=nv)[tails]
    other = (total[tails] - s_h) / np.maximum(n - 1, 1).astype(F32)
    chaikin = (F32(0.75) * s_h + F32(0.25) * other.astype(F32)) - F32(1.0)
    out = decrement(s_h)
    use = semi & (n > 1) & (valence >= 2)
    out[use] = np.where(chaikin[use] > 0, chaikin[use], F32(0.0))
    return out.astype(F32)


def vertex_rules(mesh, s_e, s_v, child_h, crease_rule):
    """Per vertex: parent rule, child rule, fraction of the parent mask in the blend.

    ``child_h`` is :func:`child_edge_sharpness`. The blend weight follows
    ``Crease::ComputeFractionalWeightAtVertex``: the mean of the parent sharpness values that
    become smooth at this level (the vertex's own, and every incident edge's: uniform rule
    0 < s <= 1, Chaikin rule child sharpness 0), clamped to 1; it is 1 where nothing
    transitions.
    """
    nv = mesh.n_vertices
    tails = mesh.he_tail
    s_h = np.repeat(s_e, 2)
    p_count = np.bincount(tails, weights=s_h > 0, minlength=nv)
    c_count = np.bincount(tails, weights=child_h > 0, minlength=nv)
    c_s_v = decrement(s_v)
    p_rule = _rule(s_v, p_count)
    c_rule = _rule(c_s_v, c_count)
    if crease_rule == "uniform":
        trans = (s_h > 0) & (s_h <= F32(1.0))
    else:
        trans = (s_h > 0) & (child_h <= 0)
    v_trans = (s_v > 0) & (c_s_v <= 0)
    t_count = np.bincount(tails, weights=trans, minlength=nv) + v_trans
    # OpenSubdiv starts the sum with the vertex's own sharpness, then adds the edges in order
    t_sum = ordered_sum(mesh, np.where(trans, s_h, F32(0.0)), t_count,
                        first=np.where(v_trans, s_v, F32(0.0)))
    with np.errstate(invalid="ignore", divide="ignore"):
        w = np.where(t_count > 0, t_sum / t_count.astype(F32), F32(0.0)).astype(F32)
    w = np.minimum(w, F32(1.0))
    same = (p_rule == c_rule) | (p_rule == RULE_SMOOTH) | (p_rule == RULE_DART)
    weight = np.where(same, 1.0, w.astype(np.float64))
    return p_rule, c_rule, weight


def ordered_sum(mesh, values_h, n_terms, first=None):
    """Per-vertex float32 sum of ``values_h`` over the outgoing halfedges, added one by one in
    OpenSubdiv's order, float32 (V,).

    Sharpness sums are float32 in OpenSubdiv, so with three or more terms the result depends on
    the order of the additions (one ulp, ~1e-10 of the diagonal in positions after a few
    levels). ``Vtr::Level::orderVertexFacesAndEdges`` orders the edges of an interior vertex
    from its outgoing edge in its lowest-numbered face, of a boundary vertex from the boundary
    edge whose face lies ahead of it, then walks from each outgoing halfedge h to
    twin(prev(h)). Child faces are numbered parent face first, so the order carries over to
    later levels. ``first`` (V,) is added before the edges; vertices with fewer than three
    terms (``n_terms``) take the exactly rounded sum, which is then the same.
    """
    nv = mesh.n_vertices
    tails = mesh.he_tail
    values_h = np.asarray(values_h, F32)
    exact = np.bincount(tails, weights=values_h, minlength=nv)
    if first is not None:
        exact = exact + first
    total = exact.astype(F32)
    many = np.asarray(n_terms) >= 3
    if not many.any():
        return total
    face = mesh.he_face
    inner = np.flatnonzero((face >= 0) & many[tails])
    inner = inner[np.lexsort((face[inner], tails[inner]))]
    verts, at = np.unique(tails[inner], return_index=True)
    start = np.full(nv, -1, np.int64)
    start[verts] = inner[at]
    bnd = np.flatnonzero(many & mesh.is_boundary_vertex())
    start[bnd] = mesh.he_prev[mesh.v_he[bnd]] ^ 1
    verts = np.flatnonzero(many & (start >= 0))
    cur = start[verts]
    acc = np.zeros(len(verts), F32) if first is None else np.asarray(first, F32)[verts]
    valence = np.bincount(tails, minlength=nv)[verts]
    for k in range(int(valence.max())):
        live = k < valence
        acc[live] = acc[live] + values_h[cur[live]]
        cur = np.where(live, mesh.he_prev[cur] ^ 1, cur)
    total[verts] = acc
    return total


def _rule(s_v, sharp_count):
    rule = np.full(len(s_v), RULE_SMOOTH, np.int8)
    rule[sharp_count == 1] = RULE_DART
    rule[sharp_count == 2] = RULE_CREASE
    rule[(sharp_count > 2) | (s_v > 0)] = RULE_CORNER
    return rule


def edge_point_crease_weight(s_e, child_h, crease_rule):
    """Weight of the crease (midpoint) mask in each edge point, float64 (E,).

    Follows ``Far::PrimvarRefiner`` + ``Sdc::Scheme::ComputeEdgeVertexMask``: the parent rule
    is crease when s > 0 and the child rule is that of the new edge vertex, which is a crease
    exactly when both child halves stay sharp. Smooth parent: 0. Both halves sharp: 1.
    Otherwise (the new vertex is smooth or a dart) the smooth mask is blended with the parent
    sharpness s itself as the crease weight, *not* clamped to 1: with the Chaikin rule an edge
    of s slightly above 1 can lose one child half (its neighbours' sharpness pulls the
    average under 1), and OpenSubdiv then extrapolates with weight s > 1. ``crease_rule`` only
    matters through ``child_h``: under the uniform rule both halves stay sharp iff s > 1.
    """
    both = (child_h[0::2] > 0) & (child_h[1::2] > 0)
    p = np.where(both, 1.0, s_e.astype(np.float64))
    p[s_e <= 0] = 0.0
    return p


def vertex_mask_weights(mesh, rule, sharp_h, smooth_self, smooth_nbr, smooth_face):
    """Mask of each vertex under ``rule`` as per-vertex self weight and per-outgoing-halfedge
    neighbour (tip) and face weights.

    smooth_* are the scheme's smooth weights (per vertex for self, per halfedge for the others);
    ``sharp_h`` marks, per halfedge, edges that are sharp under the sharpness this rule was
    determined from (for a crease vertex exactly its two crease edges get 1/8).
    """
    tails = mesh.he_tail
    smooth = (rule == RULE_SMOOTH) | (rule == RULE_DART)
    crease = rule == RULE_CREASE
    w_self = np.where(smooth, smooth_self, np.where(crease, 0.75, 1.0))
    st = smooth[tails]
    w_nbr = np.where(st, smooth_nbr, np.where(crease[tails] & sharp_h, 0.125, 0.0))
    w_face = np.where(st, smooth_face, 0.0) if smooth_face is not None else None
    return w_self, w_nbr, w_face
