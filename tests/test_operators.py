"""Local operators: flip, split, collapse (and triangulate), property-tested against the
pure-Python reference and the invariants, with attributes riding along."""

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

import meshkit as mk
from meshkit import shapes

from .conftest import face_set
from .reference import operators as ref


def slot_faces(m):
    """Live faces as tuples of vertex *slot* ids (no renumbering)."""
    face_ids, offsets, hes = m.face_loops()
    tails = m.he_tail[hes]
    return {ref._rot(tuple(int(x) for x in tails[a:b]))
            for a, b in zip(offsets[:-1], offsets[1:])}


def snapshot(m):
    return (m._counts.copy(), m._he_next.copy(), m._he_prev.copy(), m._he_tail.copy(),
            m._he_face.copy(), m._v_he.copy(), m._f_he.copy(), m._v_dead.copy(),
            m._e_dead.copy(), m._f_dead.copy(), m.positions.copy())


def assert_unchanged(m, snap):
    for a, b in zip(snapshot(m), snap):
        assert np.array_equal(a, b)


def linear_uv(p):
    return np.stack([0.3 * p[:, 0] + 0.7 * p[:, 1] - 0.2 * p[:, 2],
                     -0.5 * p[:, 0] + 0.1 * p[:, 1] + 0.9 * p[:, 2]], axis=1)


def with_attributes(m, seam=False):
    """Corner UVs = linear function of position (+ an offset per chart when ``seam``: faces
    with centroid x > 0 form a second chart), random creases, vertex sharpness."""
    face_ids, offsets, hes = m.face_loops()
    uv = np.zeros((m.n_halfedge_slots, 2))
    uv[hes] = linear_uv(m.positions[m.he_tail[hes]])
    if seam:
        from meshkit import geometry

        right = geometry.face_centroids(m)[:, 0] > 0
        uv[hes, 0] += np.where(right[m.he_face[hes]], 10.0, 0.0)
    m.corner_data["uv"] = uv
    rng = np.random.default_rng(1)
    m.edge_data["crease"] = np.where(rng.random(m.n_edges) < 0.2, rng.uniform(0.5, 4, m.n_edges),
                                     0.0)
    m.vertex_data["corner"] = np.where(rng.random(m.n_vertices) < 0.1, 2.0, 0.0)
    return m


def check_uvs(m, seam):
    """Every live corner's UV is the linear function of its vertex position, plus a chart
    offset (0 or 10 in u) when the mesh has a seam."""
    face_ids, offsets, hes = m.face_loops()
    d = m.corner_data["uv"][hes] - linear_uv(m.positions[m.he_tail[hes]])
    if seam:
        d[:, 0] = np.where(np.abs(d[:, 0] - 10.0) < 1e-9, 0.0, d[:, 0])
    assert np.abs(d).max() < 1e-9


def is_uv_seam(m, e):
    h, t = 2 * e, 2 * e + 1
    if m.he_face[h] < 0 or m.he_face[t] < 0:
        return False
    uv = m.corner_data["uv"]
    return not (np.allclose(uv[h], uv[m.he_next[t]]) and np.allclose(uv[t], uv[m.he_next[h]]))


BASES = {
    "icosphere": lambda: shapes.icosphere(1),
    "torus": lambda: shapes.torus(1.0, 0.35, 8, 6),
    "grid": lambda: shapes.grid(4, 3),
    "grid_quads": lambda: shapes.grid(3, 3, quads=True),
    "cube_quads": lambda: shapes.cube(),
    "open_cube_tri": lambda: mk.Mesh.from_faces(*_open_cube_tri()),
}


def _open_cube_tri():
    v, f = shapes.cube(triangles=True).to_faces()
    return v, f[2:]


ops = st.lists(st.tuples(st.sampled_from(["flip", "split", "collapse"]),
                         st.integers(0, 10 ** 6), st.floats(0.05, 0.95)),
               min_size=1, max_size=40)


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.sampled_from(sorted(BASES)), st.booleans(), ops)
def test_random_operator_sequences(base, seam, sequence):
    m = with_attributes(BASES[base](), seam=seam)
    topo0 = m.topology()
    for op, r, t in sequence:
        before = slot_faces(m)
        counts = (m.n_vertices, m.n_edges, m.n_faces)
        if op == "flip":
            e = r % m.n_edge_slots
            if m.e_dead[e] or (seam and is_uv_seam(m, e)):
                continue  # flipping a seam mixes two charts in a face (documented)
            a, b = int(m.he_tail[2 * e]), int(m.he_tail[2 * e + 1])
            if m.can_flip_edge(e):
                m.flip_edge(e)
                assert slot_faces(m) == ref.flip(before, a, b)
                delta = (0, 0, 0)
            else:
                snap = snapshot(m)
                with pytest.raises(mk.TopologyError):
                    m.flip_edge(e)
                assert_unchanged(m, snap)
                delta = (0, 0, 0)
        elif op == "split":
            e = r % m.n_edge_slots
            if m.e_dead[e]:
                continue
            if not m.can_split_edge(e):
                snap = snapshot(m)
                with pytest.raises(mk.TopologyError):
                    m.split_edge(e, t)
                assert_unchanged(m, snap)
                continue
            a, b = int(m.he_tail[2 * e]), int(m.he_tail[2 * e + 1])
            pa, pb = m.positions[a].copy(), m.positions[b].copy()
            crease = m.edge_data["crease"][e]
            n_tri = sum(1 for f in (m.he_face[2 * e], m.he_face[2 * e + 1])
                        if f >= 0 and len(m.face_halfedges(f)) == 3)
            v = m.split_edge(e, t)
            assert v == m.n_vertex_slots - 1
            assert slot_faces(m) == ref.split(before, a, b, v)
            assert np.allclose(m.positions[v], (1 - t) * pa + t * pb)
            e2 = m.find_edge(v, b)
            assert m.edge_data["crease"][e] == m.edge_data["crease"][e2] == crease
            assert m.vertex_data["corner"][v] == 0
            delta = (1, 1 + n_tri, n_tri)
        else:
            h = r % m.n_halfedge_slots
            if m.e_dead[h >> 1]:
                continue
            a, b = int(m.he_tail[h]), int(m.he_tail[h ^ 1])
            if m.can_collapse_edge(h):
                n_tri = sum(1 for f in (m.he_face[h], m.he_face[h ^ 1])
                            if f >= 0 and len(m.face_halfedges(f)) == 3)
                pb = m.positions[b].copy()
                assert m.collapse_edge(h) == b
                assert slot_faces(m) == ref.collapse(before, a, b)
                assert m.v_dead[a] and np.array_equal(m.positions[b], pb)
                delta = (-1, -1 - n_tri, -n_tri)
            else:
                snap = snapshot(m)
                with pytest.raises(mk.TopologyError):
                    m.collapse_edge(h)
                assert_unchanged(m, snap)
                delta = (0, 0, 0)
        m.validate()
        assert (m.n_vertices - counts[0], m.n_edges - counts[1], m.n_faces - counts[2]) == delta
        topo = m.topology()
        assert topo.euler_characteristic == topo0.euler_characteristic
        assert topo.genus == topo0.genus and topo.n_boundary_loops == topo0.n_boundary_loops
        check_uvs(m, seam)
    # compact, then a round trip through face lists gives the same connectivity
    ref_faces = slot_faces(m)
    maps = m.compact()
    m.validate()
    vmap = maps["vertex"]
    assert slot_faces(m) == {ref._rot(tuple(int(vmap[x]) for x in f)) for f in ref_faces}
    v, f = m.to_faces()
    r = mk.Mesh.from_faces(v, f).validate()
    assert face_set(*r.to_faces()) == face_set(v, f)
    check_uvs(m, seam)


def test_flip_refusals():
    g = shapes.grid(2, 2)
    bnd = int(np.flatnonzero(g.is_boundary_edge())[0])
    assert not g.can_flip_edge(bnd)
    with pytest.raises(mk.TopologyError, match="boundary edge"):
        g.flip_edge(bnd)
    # tetrahedron: every flipped edge would already exist
    tet = shapes.tetrahedron()
    assert not any(tet.can_flip_edge(e) for e in range(6))
    with pytest.raises(mk.TopologyError, match="already joined"):
        tet.flip_edge(0)
    q = shapes.cube()
    with pytest.raises(mk.TopologyError, match="triangle"):
        q.flip_edge(0)
    with pytest.raises(mk.InvalidInputError):
        q.flip_edge(99)


def test_flip_valence_rule():
    # a vertex of valence 3 inside an icosahedron after splitting: flipping one of its edges
    # would leave it with valence 2
    m = shapes.icosahedron()
    v = m.split_edge(0)
    tri = [f for f in m.vertex_faces(v)]
    assert len(tri) == 4 and m.valence()[v] == 4
    e = m.find_edge(v, int(m.vertex_neighbors(v)[0]))
    m.flip_edge(e)
    assert m.valence()[v] == 3
    for e in [m.find_edge(v, int(w)) for w in m.vertex_neighbors(v)]:
        assert not m.can_flip_edge(e)


def test_split_boundary_edge_and_polygon():
    g = shapes.grid(1, 1, quads=True)
    v = g.split_edge(0, 0.25)
    g.validate()
    assert g.topology().face_degrees == {5: 1}
    assert g.is_boundary_vertex()[v] and g.he_face[g.v_he[v]] < 0
    t = shapes.grid(1, 1)
    e = int(np.flatnonzero(t.is_boundary_edge())[0])
    t.split_edge(e)
    t.validate()
    assert t.n_faces == 3 and t.topology().n_boundary_edges == 5
    with pytest.raises(mk.InvalidInputError, match=r"\[0, 1\]"):
        t.split_edge(0, 1.5)


def test_split_refuses_pillow_edge():
    pillow = mk.Mesh.from_faces([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2], [0, 2, 1]])
    assert pillow.validate().topology().is_closed
    assert not any(pillow.can_split_edge(e) for e in range(3))
    assert not any(pillow.can_collapse_edge(h) for h in range(6))
    with pytest.raises(mk.TopologyError, match="coincide"):
        pillow.split_edge(0)


def test_collapse_refusals():
    tet = shapes.tetrahedron()
    assert not any(tet.can_collapse_edge(h) for h in range(12))  # would flatten the pocket
    with pytest.raises(mk.TopologyError, match="link condition"):
        tet.collapse_edge(0)
    single = mk.Mesh.from_faces(np.eye(3), [[0, 1, 2]])
    assert not any(single.can_collapse_edge(h) for h in range(6))
    # an interior edge joining two boundary vertices
    strip = shapes.grid(3, 1)
    inner = [e for e in range(strip.n_edges) if not strip.is_boundary_edge()[e]]
    assert not any(strip.can_collapse_edge(2 * e) or strip.can_collapse_edge(2 * e + 1)
                   for e in inner)


def test_collapse_to_position_and_sharpness():
    m = shapes.icosphere(1)
    m.edge_data["crease"] = np.zeros(m.n_edges)
    h = 0
    a, b = int(m.he_tail[h]), int(m.he_tail[h ^ 1])
    e_prev = int(m.he_prev[h]) >> 1
    e_next = int(m.he_next[h]) >> 1
    m.edge_data["crease"][e_prev] = 3.0
    m.vertex_data["corner"] = np.zeros(m.n_vertices)
    m.vertex_data["corner"][a] = 5.0
    mid = 0.5 * (m.positions[a] + m.positions[b])
    assert m.collapse_edge(h, position=mid) == b
    m.validate()
    assert np.allclose(m.positions[b], mid)
    assert m.edge_data["crease"][e_next] == 3.0      # merged edge keeps the larger crease
    assert m.vertex_data["corner"][b] == 5.0


def test_collapse_until_minimal():
    """Collapsing everything collapsible on a sphere ends at a tetrahedron (4 vertices)."""
    m = shapes.icosphere(2)
    changed = True
    while changed:
        changed = False
        for h in range(m.n_halfedge_slots):
            if m.can_collapse_edge(h):
                m.collapse_edge(h)
                changed = True
    m.validate()
    assert (m.n_vertices, m.n_faces) == (4, 4)


def test_triangulate_polygons_and_attributes():
    m = with_attributes(shapes.uv_sphere(5, 7, quads=True))
    m.face_data["id"] = np.arange(m.n_faces)
    t = m.triangulate().validate()
    assert t.is_triangle_mesh()
    assert t.n_faces == sum(d - 2 for d in m.face_degrees())
    assert t.topology().genus == 0
    check_uvs(t, seam=False)
    # each input edge keeps its crease
    ev = m.edge_vertices()
    ne = t.find_edge(ev[:, 0], ev[:, 1])
    assert (ne >= 0).all() and np.array_equal(t.edge_data["crease"][ne], m.edge_data["crease"])
    assert np.count_nonzero(t.edge_data["crease"]) == np.count_nonzero(m.edge_data["crease"])
    # areas are preserved for planar polygons
    from meshkit import geometry

    assert geometry.face_areas(t).sum() == pytest.approx(
        geometry.face_areas(shapes.uv_sphere(5, 7, quads=True)).sum())


def test_triangulate_shorter_diagonal_and_nonconvex():
    # a kite: the 1-3 diagonal is much shorter than 0-2
    v = np.array([[0, 0, 0], [2, -0.3, 0], [4, 0, 0], [2, 0.3, 0]], float)
    t = mk.Mesh.from_faces(v, [[0, 1, 2, 3]]).triangulate()
    assert t.find_edge(1, 3) >= 0 and t.find_edge(0, 2) < 0
    # an L-shaped hexagon (non-convex): the triangles cover exactly its area
    L = np.array([[0, 0, 0], [2, 0, 0], [2, 1, 0], [1, 1, 0], [1, 2, 0], [0, 2, 0]], float)
    t = mk.Mesh.from_faces(L, [list(range(6))]).triangulate().validate()
    from meshkit import geometry

    assert geometry.face_areas(t).sum() == pytest.approx(3.0)
    assert (geometry.face_normals(t)[:, 2] > 0).all()


def test_long_random_run_keeps_the_mesh_valid():
    """Thousands of random operations on a torus with UVs and creases, validated as it goes."""
    rng = np.random.default_rng(7)
    m = with_attributes(shapes.torus(1.0, 0.35, 24, 12))
    chi = m.topology().euler_characteristic
    for step in range(3000):
        op = rng.integers(3)
        if op == 0:
            e = int(rng.integers(m.n_edge_slots))
            if not m.e_dead[e] and m.can_flip_edge(e):
                m.flip_edge(e)
        elif op == 1:
            e = int(rng.integers(m.n_edge_slots))
            if not m.e_dead[e] and m.can_split_edge(e) and m.n_faces < 4000:
                m.split_edge(e, float(rng.uniform(0.2, 0.8)))
        else:
            h = int(rng.integers(m.n_halfedge_slots))
            if not m.e_dead[h >> 1] and m.can_collapse_edge(h):
                m.collapse_edge(h)
        if step % 250 == 0:
            m.validate()
    m.validate()
    assert m.topology().euler_characteristic == chi and m.topology().genus == 1
    check_uvs(m, seam=False)
    m.compact()
    m.validate()
    check_uvs(m, seam=False)


def test_kernel_batch_drivers_match_single_operations():
    """The numba batch drivers (used by benchmarks and bulk edits) do what the single public
    operations do, one after the other."""
    from meshkit._kernels import topology as kt

    base = shapes.icosphere(2)
    rng = np.random.default_rng(3)
    edges = rng.integers(0, base.n_edges, 200).astype(np.int64)
    a, b = base.copy(), base.copy()
    n = kt.flip_edges(a._conn(), edges)
    a._touch()
    done = 0
    for e in edges:
        if b.can_flip_edge(int(e)):
            b.flip_edge(int(e))
            done += 1
    assert n == done and slot_faces(a) == slot_faces(b)
    hs = rng.integers(0, base.n_halfedge_slots, 300).astype(np.int64)
    n = kt.collapse_halfedges(a._conn(), hs, np.empty(5, np.int64))
    a._touch()
    done = 0
    for h in hs:
        if not b.e_dead[h >> 1] and b.can_collapse_edge(int(h)):
            b.collapse_edge(int(h))
            done += 1
    assert n == done and slot_faces(a) == slot_faces(b)
    a.validate()
