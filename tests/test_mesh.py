"""Mesh: arrays and invariants, attributes, capacity, compaction, navigation, validation."""

import numpy as np
import pytest

import meshkit as mk
from meshkit import shapes

from .conftest import face_set


def test_implicit_twins_and_edges(any_mesh):
    m = any_mesh
    nh = m.n_halfedge_slots
    h = np.arange(nh)
    # tip(h) == tail(twin(h)), and the edge of both halfedges is h >> 1
    assert np.array_equal(m.tip(h), m.he_tail[h ^ 1])
    assert np.array_equal(mk.Mesh.edge(h), mk.Mesh.edge(h ^ 1))
    assert mk.Mesh.halfedge(5, 1) == 11 and mk.Mesh.twin(11) == 10


def test_public_arrays_are_read_only(any_mesh):
    for name in ("he_next", "he_prev", "he_tail", "he_face", "v_he", "f_he", "v_dead"):
        with pytest.raises(ValueError):
            getattr(any_mesh, name)[0] = 0
    any_mesh.positions[0] = [9.0, 9.0, 9.0]  # positions are writeable
    assert any_mesh.vertex_data["position"][0, 0] == 9.0


def test_vertex_rotation_matches_faces(any_mesh):
    """Outgoing halfedges around a vertex, counter-clockwise: each next one is the twin of the
    previous halfedge of the current one (an independent check through the face lists)."""
    m = any_mesh
    v, f = m.to_faces()
    for vid in range(m.n_vertices):
        hs = m.vertex_halfedges(vid)
        assert (m.he_tail[hs] == vid).all()
        assert len(hs) == m.valence()[vid]
        nbrs = set(m.vertex_neighbors(vid).tolist())
        expected = set()
        for face in f:
            face = list(face)
            if vid in face:
                k = face.index(vid)
                expected |= {int(face[k - 1]), int(face[(k + 1) % len(face)])}
        assert nbrs == expected
        assert len(m.vertex_faces(vid)) == sum(vid in list(face) for face in f)


def test_face_navigation(any_mesh):
    v, f = any_mesh.to_faces()
    for fid in range(any_mesh.n_faces):
        assert list(any_mesh.face_vertices(fid)) == list(f[fid])


def test_find_halfedge(any_mesh):
    m = any_mesh
    ev = m.edge_vertices()
    h = m.find_halfedge(ev[:, 0], ev[:, 1])
    assert np.array_equal(h, np.arange(0, m.n_halfedge_slots, 2))
    assert np.array_equal(m.find_edge(ev[:, 1], ev[:, 0]), np.arange(m.n_edges))
    assert m.find_halfedge(0, 0) == -1


def test_boundary_loops(boundary_mesh):
    m = boundary_mesh
    loops = m.boundary_loops()
    assert len(loops) == 1
    lp = loops[0]
    assert (m.he_face[lp] < 0).all()
    assert np.array_equal(m.he_next[lp], np.roll(lp, -1))
    # consecutive boundary halfedges chain tip -> tail
    assert np.array_equal(m.tip(lp), m.he_tail[np.roll(lp, -1)])


def test_topology_of_shapes():
    assert shapes.torus().topology().genus == 1
    t = shapes.grid(3, 3).topology()
    assert (t.genus, t.n_boundary_loops, t.euler_characteristic) == (0, 1, 1)
    t = shapes.icosphere(1).topology()
    assert (t.genus, t.n_boundary_loops, t.is_closed) == (0, 0, True)


def test_attribute_table_rules():
    m = shapes.cube()
    m.edge_data["crease"] = np.full(12, 2.0)
    assert m.edge_data["crease"].shape == (12,)
    with pytest.raises(mk.InvalidInputError, match="rows"):
        m.edge_data["crease"] = np.zeros(11)
    with pytest.raises(mk.InvalidInputError, match="shape"):
        m.corner_data["uv"] = np.zeros((24, 3))
    with pytest.raises(mk.InvalidInputError):
        del m.vertex_data["position"]
    m.face_data["label"] = np.arange(6)
    assert sorted(m.face_data) == ["label"]
    assert "AttributeTable" in repr(m.face_data)


def test_reserve_grows_every_table_and_keeps_data():
    m = shapes.cube()
    m.edge_data["crease"] = np.arange(12.0)
    m.corner_data["uv"] = np.arange(48.0).reshape(24, 2)
    m.vertex_data["corner"] = np.arange(8.0)
    before = m.copy()
    m.reserve(n_vertices=100, n_edges=300, n_faces=50)
    assert m.capacity[0] >= 100 and m.capacity[1] >= 300 and m.capacity[2] >= 50
    assert m.vertex_data.raw("position").shape[0] == m.capacity[0]
    assert m.corner_data.raw("uv").shape[0] == 2 * m.capacity[1]
    m.validate()
    assert np.array_equal(m.edge_data["crease"], before.edge_data["crease"])
    assert np.array_equal(m.corner_data["uv"], before.corner_data["uv"])
    assert np.array_equal(m.positions, before.positions)
    assert face_set(*m.to_faces()) == face_set(*before.to_faces())


def _kill_face_and_reglue(m):
    """Delete face 0 of a closed triangle mesh by hand (turning it into a hole), the way an
    operator kernel would: tombstone the face, turn its halfedges into a boundary loop."""
    hs = m.face_halfedges(0)
    m._f_dead[0] = True
    m._counts[5] -= 1
    for h in hs:
        m._he_face[h] = -1
        m._v_he[m._he_tail[h]] = h
    m._touch()
    return hs


def test_compact_is_stable_and_maps_indices():
    m = shapes.icosphere(1)
    m.corner_data["uv"] = np.arange(2.0 * m.n_halfedge_slots).reshape(-1, 2)
    m.face_data["id"] = np.arange(m.n_faces)
    _kill_face_and_reglue(m)
    m.validate()
    ref = m.copy()
    maps = m.compact()
    m.validate()
    assert m.is_compact and m.n_faces == ref.n_faces and m.n_face_slots == ref.n_faces
    assert maps["face"][0] == -1 and np.array_equal(maps["face"][1:], np.arange(m.n_faces))
    # attributes moved with their elements, order kept
    assert np.array_equal(m.face_data["id"], np.arange(1, ref.n_face_slots))
    live_h = np.flatnonzero(maps["halfedge"] >= 0)
    assert np.array_equal(m.corner_data["uv"][maps["halfedge"][live_h]],
                          ref.corner_data["uv"][live_h])
    assert face_set(*m.to_faces()) == face_set(*ref.to_faces())


def test_to_faces_skips_dead_elements():
    m = shapes.icosphere(1)
    _kill_face_and_reglue(m)
    v, f = m.to_faces()
    assert len(f) == m.n_faces == 79
    assert m.topology().n_boundary_loops == 1


@pytest.mark.parametrize("corrupt, message", [
    (lambda m: m._he_next.__setitem__(0, 4), "he_prev is not the inverse"),
    (lambda m: m._he_tail.__setitem__(1, m._he_tail[0]), "does not start where"),
    (lambda m: m._v_he.__setitem__(0, 1 if m._he_tail[1] != 0 else 3), "does not leave vertex"),
    (lambda m: m._f_he.__setitem__(0, m.face_halfedges(1)[0]), "lies in another face"),
    (lambda m: m._he_face.__setitem__(0, 10 ** 6), "dead or out-of-range"),
    (lambda m: m._counts.__setitem__(5, 3), "live face count"),
    (lambda m: (m._f_dead.__setitem__(1, True), m._counts.__setitem__(5, 79)),
     "dead or out-of-range"),
])
def test_validate_names_the_broken_invariant(corrupt, message):
    m = shapes.icosphere(1)
    corrupt(m)
    with pytest.raises(mk.TopologyError, match=message):
        m.validate()
    assert not m.is_valid()


def test_validate_boundary_vertex_must_point_at_boundary():
    m = shapes.grid(2, 2)
    v = int(np.flatnonzero(m.is_boundary_vertex())[0])
    interior = [h for h in m.vertex_halfedges(v) if m.he_face[h] >= 0][0]
    m._v_he[v] = interior
    with pytest.raises(mk.TopologyError, match="boundary vertex"):
        m.validate()


def test_copy_is_deep():
    m = shapes.cube()
    c = m.copy()
    c.positions[0] = 100
    c._he_next[0] = 3
    assert m.positions[0, 0] != 100 and m.is_valid()


def test_mesh_is_freed_by_reference_counting_alone():
    """No reference cycle inside a Mesh (its attribute tables hold the counts array, not the
    mesh): dropping the last reference frees it at once, without the cycle collector."""
    import gc
    import weakref

    from meshkit import shapes

    m = shapes.torus(quads=False)
    m.corner_data["uv"] = np.zeros((m.n_halfedges, 2))
    c = m.copy()
    refs = [weakref.ref(m), weakref.ref(c)]
    gc.disable()
    try:
        del m, c
        assert [r() for r in refs] == [None, None]
    finally:
        gc.enable()


def test_attribute_tables_follow_counts_after_copy_and_growth():
    from meshkit import shapes

    m = shapes.icosphere(1)
    c = m.copy()
    c.split_edge(0)                   # a fresh icosphere: every edge is live
    assert c.vertex_data.size == c.n_vertex_slots == m.n_vertex_slots + 1
    assert len(c.vertex_data["position"]) == c.n_vertex_slots
    assert m.vertex_data.size == m.n_vertex_slots
