"""Mesh.from_faces: construction, diagnosis of non-manifold input, repair."""

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

import meshkit as mk
from meshkit import shapes

from .conftest import MANIFOLD_FILES, NON_MANIFOLD_FILES, face_set, shared_file
from .reference import faces as ref


def test_round_trip_preserves_faces_and_order(any_mesh):
    v, f = any_mesh.to_faces()
    m = mk.Mesh.from_faces(v, f)
    v2, f2 = m.to_faces()
    assert np.array_equal(v, v2)
    assert [list(x) for x in f] == [list(x) for x in f2]  # same corner order, corner 0 first


def test_counts_match_reference(any_mesh):
    v, f = any_mesh.to_faces()
    counts = ref.edge_face_counts(f)
    assert any_mesh.n_edges == len(counts)
    assert any_mesh.n_faces == len(f)
    assert any_mesh.topology().n_boundary_edges == ref.boundary_edge_count(f)
    assert any_mesh.n_vertices - any_mesh.n_edges + any_mesh.n_faces == ref.euler_characteristic(
        len(v), f)


def test_mixed_polygons_from_list():
    v = np.array([[0, 0, 0], [1, 0, 0], [2, 0, 0], [0, 1, 0], [1, 1, 0], [2, 1, 0], [1, 2, 0]],
                 float)
    faces = [[0, 1, 4, 3], [1, 2, 5, 4], [3, 4, 6], [4, 5, 6]]
    m = mk.Mesh.from_faces(v, faces).validate()
    assert m.topology().face_degrees == {3: 2, 4: 2}
    _, f2 = m.to_faces()
    assert [list(x) for x in f2] == faces


def test_unreferenced_vertices_are_kept_isolated():
    v = np.zeros((6, 3))
    v[:3] = [[0, 0, 0], [1, 0, 0], [0, 1, 0]]
    m = mk.Mesh.from_faces(v, [[0, 1, 2]]).validate()
    assert m.n_vertices == 6
    assert list(m.v_he[3:]) == [-1, -1, -1]
    t = m.topology()
    assert t.n_isolated_vertices == 3 and t.n_components == 4 and t.genus == 0


def test_boundary_vertices_point_at_boundary_halfedges(boundary_mesh):
    m = boundary_mesh
    bv = m.is_boundary_vertex()
    hb = m.he_face < 0
    tails = np.unique(m.he_tail[hb])
    assert set(np.flatnonzero(bv)) == set(tails)
    assert (m.he_face[m.v_he[bv]] < 0).all()


def test_float_integer_faces_accepted():
    m = mk.Mesh.from_faces(np.eye(3), np.array([[0.0, 1.0, 2.0]]))
    assert m.n_faces == 1


@pytest.mark.parametrize("faces, match", [
    ([[0, 1, 5]], "refers to vertex 5"),
    ([[0, 1, -1]], "refers to vertex -1"),
    ([[0.5, 1, 2]], "integer"),
])
def test_bad_indices(faces, match):
    with pytest.raises(mk.InvalidInputError, match=match):
        mk.Mesh.from_faces(np.eye(3), faces)


def test_bad_vertices():
    with pytest.raises(mk.InvalidInputError, match="shape"):
        mk.Mesh.from_faces(np.zeros((3, 4)), [[0, 1, 2]])
    with pytest.raises(mk.InvalidInputError, match="non-finite"):
        mk.Mesh.from_faces([[0, 0, 0], [1, 0, np.nan], [0, 1, 0]], [[0, 1, 2]])


def test_edge_with_three_faces_is_named():
    v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1]], float)
    faces = [[0, 1, 2], [1, 0, 3], [0, 1, 4]]
    with pytest.raises(mk.NonManifoldError, match=r"edge \(0, 1\) is shared by 3 faces") as e:
        mk.Mesh.from_faces(v, faces)
    assert (0, 1) in e.value.edges
    m = mk.Mesh.from_faces(v, faces, repair=True).validate()
    assert m.n_faces == 3 and m.build_info.changed


def test_inconsistent_orientation_is_named():
    v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0]], float)
    faces = [[0, 1, 2], [1, 2, 3]]  # edge 1->2 used by both faces in the same direction
    with pytest.raises(mk.NonManifoldError, match="inconsistent orientation"):
        mk.Mesh.from_faces(v, faces)
    m = mk.Mesh.from_faces(v, faces, repair=True).validate()
    assert m.n_faces == 2


def test_bowtie_vertex_is_named_and_split():
    v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [-1, 0, 0], [0, -1, 0]], float)
    faces = [[0, 1, 2], [0, 3, 4]]
    with pytest.raises(mk.NonManifoldError, match="vertex 0") as e:
        mk.Mesh.from_faces(v, faces)
    assert e.value.vertices == [0]
    m = mk.Mesh.from_faces(v, faces, repair=True).validate()
    assert m.n_vertices == 6
    assert list(m.build_info.vertex_origin) == [0, 1, 2, 3, 4, 0]
    assert np.array_equal(m.positions[5], v[0])


def test_two_closed_cones_sharing_an_apex():
    # two tetrahedra glued at one vertex: every edge is fine, the shared vertex has two
    # closed fans (no boundary): found by the rotation check, not by edge counts
    a = shapes.tetrahedron()
    va, fa = a.to_faces()
    vb = va[1:] + [3.0, 0, 0]
    v = np.vstack([va, vb])
    fb = np.where(fa == 0, 0, fa + 3)
    faces = np.vstack([fa, fb])
    with pytest.raises(mk.NonManifoldError, match="several fans"):
        mk.Mesh.from_faces(v, faces)
    m = mk.Mesh.from_faces(v, faces, repair=True).validate()
    t = m.topology()
    assert t.n_components == 2 and t.genus == 0 and t.is_closed


def test_degenerate_faces():
    v = np.eye(3)
    with pytest.raises(mk.NonManifoldError, match="repeats a vertex"):
        mk.Mesh.from_faces(v, [[0, 1, 2], [0, 0, 1]])
    with pytest.raises(mk.NonManifoldError, match="fewer than 3"):
        mk.Mesh.from_faces(v, [[0, 1, 2], [0, 1]])
    m = mk.Mesh.from_faces(np.eye(4)[:, :3], [[0, 1, 2], [0, 0, 1], [2, 1, 1, 3]], repair=True)
    m.validate()
    assert m.n_faces == 2  # [0,0,1] dropped, [2,1,1,3] cleaned to [2,1,3]
    assert list(m.build_info.dropped_faces) == [1]
    assert list(m.build_info.face_origin) == [0, 2]


def test_attributes_follow_faces_and_corners():
    v, f = shapes.grid(3, 2).to_faces()
    corner_uv = v[f.ravel(), :2] * 2.0
    face_id = np.arange(len(f)) * 10
    m = mk.Mesh.from_faces(v, f, corner_data={"uv": corner_uv}, face_data={"id": face_id},
                           vertex_data={"w": np.arange(len(v))})
    _, offsets, hes = m.face_loops()
    assert np.allclose(m.corner_data["uv"][hes], corner_uv)
    assert np.array_equal(m.face_data["id"], face_id)
    assert np.array_equal(m.vertex_data["w"], np.arange(len(v)))
    with pytest.raises(mk.InvalidInputError, match="rows"):
        mk.Mesh.from_faces(v, f, corner_data={"uv": corner_uv[:-1]})


@st.composite
def face_subsets(draw):
    base = draw(st.sampled_from(["icosphere1", "grid", "torus", "cube_tri"]))
    mesh = {"icosphere1": shapes.icosphere(1), "grid": shapes.grid(4, 4),
            "torus": shapes.torus(1, 0.3, 6, 5), "cube_tri": shapes.cube(triangles=True)}[base]
    v, f = mesh.to_faces()
    keep = draw(st.lists(st.booleans(), min_size=len(f), max_size=len(f)))
    flip = draw(st.lists(st.booleans(), min_size=len(f), max_size=len(f)))
    faces = [list(x[::-1]) if fl else list(x) for x, k, fl in zip(f, keep, flip) if k]
    dup = draw(st.lists(st.integers(0, len(f) - 1), max_size=3))
    faces += [list(f[i]) for i in dup]
    return v, faces


@settings(max_examples=150, deadline=None)
@given(face_subsets())
def test_any_soup_is_diagnosed_or_repaired(case):
    """Strict construction succeeds exactly when the reference says the faces are manifold, and
    repair always yields a valid mesh with every face."""
    v, faces = case
    if not faces:
        return
    manifold = ref.is_manifold(faces)
    try:
        m = mk.Mesh.from_faces(v, faces)
        m.validate()
        assert manifold
        assert face_set(*m.to_faces()) == face_set(v, faces)
    except mk.NonManifoldError:
        assert not manifold
    r = mk.Mesh.from_faces(v, faces, repair=True).validate()
    # repair keeps every face but later copies of a vertex set (doubled faces, pillows)
    distinct = {frozenset(int(i) for i in f) for f in faces}
    assert r.n_faces == len(distinct)
    origin = r.build_info.vertex_origin
    _, rf = r.to_faces()
    kept = face_set(None, [[origin[i] for i in x] for x in rf])
    assert kept <= face_set(v, faces)
    assert {frozenset(f) for f in kept} == distinct


@pytest.mark.parametrize("rel", sorted(MANIFOLD_FILES))
def test_shared_manifold_files(rel):
    path = shared_file(rel)
    m = mk.read(path).validate()
    genus, loops = MANIFOLD_FILES[rel]
    t = m.topology()
    assert t.genus == genus and t.n_boundary_loops == loops
    # V - E + F over the used vertices equals 2 (1 component) - 2 genus - loops
    used = t.n_vertices - t.n_isolated_vertices
    assert used - t.n_edges + t.n_faces == 2 * (t.n_components - t.n_isolated_vertices) \
        - 2 * genus - loops


@pytest.mark.parametrize("rel", NON_MANIFOLD_FILES)
def test_shared_non_manifold_files(rel):
    path = shared_file(rel)
    with pytest.raises(mk.NonManifoldError) as e:
        mk.read(path)
    assert e.value.edges or e.value.vertices  # element indices named
    msg = str(e.value)
    assert str(path) in msg and ("edge (" in msg or "vertex" in msg)
    m = mk.read(path, repair=True).validate()
    assert m.build_info.changed


def test_build_arrays_gives_plain_arrays_that_from_faces_wraps():
    """The construction layer returns arrays (no Mesh): checked against the definitions of the
    layout, and Mesh.from_faces is exactly their wrapping."""
    from meshkit.build import MeshArrays, build_arrays, faces_of

    v, f = shapes.cube().to_faces()
    uv = np.random.default_rng(0).random((f.size, 2))
    a = build_arrays(v, f, corner_data={"uv": uv}, face_data={"id": np.arange(len(f))})
    assert isinstance(a, MeshArrays) and a.build_info is None
    h = np.arange(len(a.he_next))
    assert (a.he_prev[a.he_next] == h).all()
    assert (a.he_tail[a.he_next] == a.he_tail[h ^ 1]).all()
    # corner k of face i is f_he[i] advanced k times, carrying the k-th input corner's uv
    corner = a.f_he.copy()
    for k in range(f.shape[1]):
        assert np.array_equal(a.he_tail[corner], f[:, k])
        assert np.array_equal(a.corner_data["uv"][corner], uv[k::f.shape[1]])
        corner = a.he_next[corner]
    m = mk.Mesh.from_faces(v, f, corner_data={"uv": uv}, face_data={"id": np.arange(len(f))})
    for name in ("he_next", "he_prev", "he_tail", "he_face", "v_he", "f_he"):
        assert np.array_equal(getattr(m, name), getattr(a, name)), name
    assert np.array_equal(m.corner_data["uv"], a.corner_data["uv"])
    v2, f2 = faces_of(a.positions, np.zeros(len(v), bool), a.he_tail,
                      *m.face_loops()[1:])
    assert np.array_equal(v2, v) and np.array_equal(f2, f)


def test_build_arrays_records_repairs():
    from meshkit.build import build_arrays

    # a bow-tie: two triangles sharing only vertex 0
    v = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [-1, 0, 0], [-1, -1, 0]], float)
    a = build_arrays(v, [[0, 1, 2], [0, 3, 4]], repair=True)
    assert a.build_info.vertex_origin.tolist() == [0, 1, 2, 3, 4, 0]
    assert len(a.positions) == 6 and np.array_equal(a.positions[5], v[0])


def test_triangulate_arrays_leaves_triangle_meshes_to_the_caller():
    from meshkit.triangulate import triangulate_arrays

    assert triangulate_arrays(shapes.icosphere(1)) is None
    m = shapes.cube()
    a = triangulate_arrays(m)
    t = m.triangulate()
    assert np.array_equal(a.he_tail, t.he_tail) and len(a.f_he) == 2 * m.n_faces
