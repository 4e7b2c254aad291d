"""Loop subdivision against libigl (Warren weights), pymeshlab and trimesh (Loop weights),
closed forms and invariants."""

import numpy as np
import pytest

import meshkit as mk
from meshkit import shapes

from ..conftest import shared_file
from ._compare import assert_same_geometry, max_vertex_distance


def irregular_sphere():
    """An icosphere with random flips: valences 3 to 9 present (Loop and Warren agree only at
    valence 3 and 6, so an icosphere alone would prove little)."""
    m = shapes.icosphere(2)
    rng = np.random.default_rng(5)
    for e in rng.permutation(m.n_edges)[:150]:
        if m.can_flip_edge(int(e)):
            m.flip_edge(int(e))
    m.compact()
    return m


def irregular_grid():
    """An open grid with flipped interior edges: boundary plus valences 4, 5, 7, 8."""
    m = shapes.grid(6, 5)
    p = m.positions
    p[:, 2] = 0.3 * np.sin(3 * p[:, 0]) * np.cos(2 * p[:, 1]) + 0.1 * p[:, 0] ** 2
    rng = np.random.default_rng(2)
    for e in rng.permutation(m.n_edges)[:40]:
        if m.can_flip_edge(int(e)):
            m.flip_edge(int(e))
    m.compact()
    return m


def _cases():
    return {"irregular_sphere": irregular_sphere, "irregular_grid": irregular_grid,
            "tetrahedron": shapes.tetrahedron, "torus": lambda: shapes.torus(1, 0.3, 10, 7)}


def test_test_meshes_have_the_irregular_valences():
    for make in (irregular_sphere, irregular_grid):
        vals = set(make().valence().tolist())
        assert {4, 5, 7, 8} <= vals


@pytest.mark.parametrize("name", sorted(_cases()))
@pytest.mark.parametrize("levels", [1, 2])
def test_warren_equals_igl_loop(name, levels):
    import igl

    m = _cases()[name]()
    v, f = m.to_faces()
    iv, i_f = igl.loop(v, f, levels)
    out = mk.subdivide(m, "loop", levels, weights="warren").validate()
    assert_same_geometry(out, iv, i_f, tol=1e-12)


@pytest.mark.parametrize("rel", ["bunny/bunny_closed_small.off", "boundary/hemisphere.obj",
                                 "boundary/camelhead.off"])
def test_warren_equals_igl_loop_on_real_meshes(rel):
    import igl

    m = mk.read(shared_file(rel))
    v, f = m.to_faces()
    iv, i_f = igl.loop(v, f, 1)
    assert_same_geometry(mk.subdivide(m, "loop", weights="warren"), iv, i_f, tol=1e-12)


def _pymeshlab_loop(v, f):
    import pymeshlab

    ms = pymeshlab.MeshSet()
    ms.add_mesh(pymeshlab.Mesh(v, f))
    # threshold 0 so that every edge is split (the default splits only long edges)
    ms.meshing_surface_subdivision_loop(loopweight="Loop", iterations=1,
                                        threshold=pymeshlab.PureValue(0))
    c = ms.current_mesh()
    return c.vertex_matrix(), c.face_matrix()


@pytest.mark.parametrize("name", sorted(_cases()))
def test_loop_weights_equal_pymeshlab(name):
    m = _cases()[name]()
    pv, pf = _pymeshlab_loop(*m.to_faces())
    assert_same_geometry(mk.subdivide(m, "loop"), pv, pf, tol=1e-12)


@pytest.mark.parametrize("rel", ["bunny/bunny_closed_small.off", "boundary/camelhead.off"])
def test_loop_weights_equal_pymeshlab_on_real_meshes(rel):
    m = mk.read(shared_file(rel))
    pv, pf = _pymeshlab_loop(*m.to_faces())
    assert_same_geometry(mk.subdivide(m, "loop"), pv, pf, tol=1e-12)


@pytest.mark.parametrize("name", ["irregular_sphere", "tetrahedron", "torus"])
def test_loop_weights_equal_trimesh_on_closed_meshes(name):
    import trimesh

    m = _cases()[name]()
    v, f = m.to_faces()
    tv, tf = trimesh.remesh.subdivide_loop(v, f, 1)
    assert_same_geometry(mk.subdivide(m, "loop"), tv, tf, tol=1e-12)


def test_trimesh_boundary_rule_differs():
    """trimesh moves some boundary vertices of a triangulated grid off the boundary line,
    where OpenSubdiv's crease rule (3/4, 1/8, 1/8), pymeshlab and meshkit keep them on it."""
    import trimesh

    m = shapes.grid(5, 4)
    v, f = m.to_faces()
    tv, _ = trimesh.remesh.subdivide_loop(v, f, 1)
    out = mk.subdivide(m, "loop")
    on_line = lambda p: (np.isclose(p[:, 0], 0) | np.isclose(p[:, 0], 1)  # noqa: E731
                         | np.isclose(p[:, 1], 0) | np.isclose(p[:, 1], 1))
    # boundary vertices that are not one of the 4 grid corners (those are cut, EDGE_ONLY)
    corner = np.isin(m.positions[:, 0], (0, 1)) & np.isin(m.positions[:, 1], (0, 1))
    side = m.is_boundary_vertex() & ~corner
    assert on_line(out.positions[: m.n_vertices][side]).all()
    assert not on_line(tv[: m.n_vertices][side]).all()
    err, _ = max_vertex_distance(out.positions, tv)
    assert err > 1e-3
    pv, pf = _pymeshlab_loop(v, f)
    assert_same_geometry(out, pv, pf, tol=1e-12)


def test_loop_and_warren_agree_only_at_valence_3_and_6():
    m = irregular_sphere()
    a = mk.subdivide(m, "loop")
    b = mk.subdivide(m, "loop", weights="warren")
    val = m.valence()
    diff = np.linalg.norm(a.positions[: m.n_vertices] - b.positions[: m.n_vertices], axis=1)
    assert (diff[(val == 3) | (val == 6)] < 1e-14).all()
    assert (diff[(val != 3) & (val != 6)] > 1e-6).all()
    assert np.allclose(a.positions[m.n_vertices:], b.positions[m.n_vertices:])  # edge points


@pytest.mark.parametrize("levels", [1, 2, 3])
def test_face_counts_and_validity(levels):
    m = irregular_grid()
    out = mk.subdivide(m, "loop", levels).validate()
    assert out.n_faces == m.n_faces * 4 ** levels
    t, t0 = out.topology(), m.topology()
    assert (t.genus, t.n_boundary_loops, t.euler_characteristic) == (
        t0.genus, t0.n_boundary_loops, t0.euler_characteristic)
    assert out.is_triangle_mesh()


def test_operator_reproduces_positions_and_attributes():
    m = irregular_grid()
    m.vertex_data["temperature"] = m.positions[:, 0] * 3.0 - 1.0
    out, S = mk.subdivide(m, "loop", 2, return_operator=True)
    assert S.shape == (out.n_vertices, m.n_vertices)
    assert np.allclose(S @ m.positions, out.positions, atol=1e-14)
    assert np.allclose(S.sum(axis=1), 1.0)  # affine invariance
    assert np.allclose(S @ m.vertex_data["temperature"], out.vertex_data["temperature"])
    # a linear function of position stays that linear function (all masks are affine)
    assert np.allclose(out.vertex_data["temperature"], out.positions[:, 0] * 3.0 - 1.0)


def test_non_triangle_input_is_refused():
    with pytest.raises(mk.InvalidInputError, match=r"face 0 has 4 sides.*triangulate"):
        mk.subdivide(shapes.cube(), "loop")
    out = mk.subdivide(shapes.cube().triangulate(), "loop").validate()
    assert out.n_faces == 48


def test_bad_options():
    m = shapes.icosphere(1)
    for kw in ({"scheme": "butterfly"}, {"levels": -1}, {"levels": 1.5}, {"weights": "x"},
               {"boundary": "none"}, {"crease_rule": "sharp"}):
        with pytest.raises(mk.InvalidInputError):
            mk.subdivide(m, **kw)


def test_uvs_are_convex_combinations_and_seams_stay_seams():
    m = mk.read(shared_file("uv/fuze.obj"))
    out = mk.subdivide(m, "loop", 1)
    assert_corner_uvs_inside_parent_faces(m, out, children_per_face=4)
    assert count_uv_seams(out) == 2 * count_uv_seams(m)


def assert_corner_uvs_inside_parent_faces(parent, child, children_per_face):
    """Every child corner UV is a convex combination of its parent face's corner UVs."""
    _, po, ph = parent.face_loops()
    _, co, ch = child.face_loops()
    puv = parent.corner_data["uv"]
    cuv = child.corner_data["uv"]
    for cf in range(child.n_faces):
        pf = cf // children_per_face if children_per_face else None
        poly = puv[ph[po[pf]:po[pf + 1]]]
        for q in cuv[ch[co[cf]:co[cf + 1]]]:
            assert _in_hull(q, poly), (cf, q, poly)


def _in_hull(q, pts, eps=1e-12):
    n = len(pts)
    for i in range(n):
        for j in range(i + 1, n):
            for k in range(j + 1, n):
                a, b, c = pts[i], pts[j], pts[k]
                m = np.array([b - a, c - a]).T
                if abs(np.linalg.det(m)) < 1e-18:
                    continue
                lam = np.linalg.solve(m, q - a)
                if lam.min() >= -eps and lam.sum() <= 1 + eps:
                    return True
    # degenerate (collinear) UV polygon: check the segment hull
    return bool(np.allclose(q, pts.mean(axis=0)) or any(
        np.allclose(q, p) for p in pts))


def count_uv_seams(m):
    uv = m.corner_data["uv"]
    h = np.arange(0, m.n_halfedge_slots, 2)
    t = h + 1
    inner = (m.he_face[h] >= 0) & (m.he_face[t] >= 0)
    h, t = h[inner], t[inner]
    same = np.isclose(uv[h], uv[m.he_next[t]]).all(axis=1) & np.isclose(
        uv[t], uv[m.he_next[h]]).all(axis=1)
    return int(np.count_nonzero(~same))


@pytest.mark.parametrize("scheme", ["loop", "catmull-clark"])
def test_empty_and_isolated_vertices(scheme):
    empty = mk.subdivide(mk.Mesh.from_faces(np.zeros((0, 3)), np.zeros((0, 3), int)), scheme)
    assert (empty.n_vertices, empty.n_faces) == (0, 0)
    # isolated vertices stay where they are (and in order), the triangle is refined
    v = np.random.default_rng(0).random((6, 3))
    out = mk.subdivide(mk.Mesh.from_faces(v, [[0, 1, 2]]), scheme, 2).validate()
    np.testing.assert_array_equal(out.positions[3:6], v[3:6])
    assert out.n_faces == (16 if scheme == "loop" else 12)
