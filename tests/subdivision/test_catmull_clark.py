"""Catmull-Clark: closed-form B-spline oracle, pymeshlab (where it agrees and where not),
invariants, UVs, composition of levels."""

import numpy as np
import pytest

import meshkit as mk
from meshkit import shapes

from ..conftest import BUNDLED, GOLDEN, shared_file
from ._compare import assert_same_geometry, max_vertex_distance
from .test_loop import assert_corner_uvs_inside_parent_faces, count_uv_seams


def test_regular_torus_equals_bicubic_bspline_refinement():
    """On a closed quad torus (every vertex valence 4) one level of Catmull-Clark is uniform
    bicubic B-spline refinement of the periodic control grid: tensor products of the 1D masks
    (1/8, 6/8, 1/8) for vertex points and (1/2, 1/2) for edge points."""
    nu, nv = 9, 7
    m = shapes.torus(1.0, 0.35, nu, nv, quads=True)
    P = m.positions.reshape(nu, nv, 3)
    roll = lambda a, du, dv: np.roll(np.roll(a, -du, axis=0), -dv, axis=1)  # noqa: E731
    vert = np.array([1 / 8, 6 / 8, 1 / 8])
    half = np.array([1 / 2, 1 / 2])

    def tensor(wu, su, wv, sv):
        out = np.zeros_like(P)
        for i, a in enumerate(wu):
            for j, b in enumerate(wv):
                out += a * b * roll(P, i + su, j + sv)
        return out.reshape(-1, 3)

    expected = np.concatenate([
        tensor(vert, -1, vert, -1),    # vertex points
        tensor(half, 0, vert, -1),     # edge points along u
        tensor(vert, -1, half, 0),     # edge points along v
        tensor(half, 0, half, 0)])     # face points
    out = mk.subdivide(m, "catmull-clark").validate()
    err, idx = max_vertex_distance(out.positions, expected)
    assert err < 1e-12 and len(set(idx.tolist())) == out.n_vertices == len(expected)


def test_face_counts_and_quads():
    m = mk.read(shared_file("keenan/spot_control_mesh.obj"))
    assert m.topology().face_degrees == {3: 4, 4: 160, 5: 16}
    one = mk.subdivide(m, "catmull-clark").validate()
    assert one.n_faces == int(m.face_degrees().sum())
    assert one.topology().face_degrees == {4: one.n_faces}
    two = mk.subdivide(m, "catmull-clark", 2).validate()
    assert two.n_faces == 4 * one.n_faces
    assert two.topology().genus == m.topology().genus == 0


def test_open_mesh_keeps_boundary_loops():
    m = mk.read(shared_file("boundary/halftunnel.off"))
    out = mk.subdivide(m, "catmull-clark", 2, boundary="edge_and_corner").validate()
    t, t0 = out.topology(), m.topology()
    assert (t.n_boundary_loops, t.genus, t.euler_characteristic) == (
        t0.n_boundary_loops, t0.genus, t0.euler_characteristic)


def _cases_for_composition():
    cases = [(BUNDLED / "cube_creases.obj", "catmull-clark", "uniform"),
             (BUNDLED / "cube_creases.obj", "catmull-clark", "chaikin"),
             (BUNDLED / "grid_open.obj", "catmull-clark", "uniform")]
    for name, scheme in (("cube_fractional", "catmull-clark"), ("ico_loop_crease", "loop")):
        p = GOLDEN / name / "input.obj"
        if p.exists():
            cases += [(p, scheme, "uniform"), (p, scheme, "chaikin")]
    return cases


@pytest.mark.parametrize("path, scheme, rule", _cases_for_composition(),
                         ids=lambda x: getattr(x, "stem", x))
def test_two_levels_equal_one_level_twice(path, scheme, rule, tmp_path):
    m = mk.read(path)
    two = mk.subdivide(m, scheme, 2, crease_rule=rule)
    once = mk.subdivide(mk.subdivide(m, scheme, crease_rule=rule), scheme, crease_rule=rule)
    assert np.array_equal(two.positions, once.positions)
    assert np.array_equal(two.he_next, once.he_next)
    if "crease" in m.edge_data:
        assert np.array_equal(two.edge_data["crease"], once.edge_data["crease"])
    # and the same through an OBJ file (positions and sharpness written with all their digits)
    mk.write(mk.subdivide(m, scheme, crease_rule=rule), tmp_path / "level1.obj")
    again = mk.subdivide(mk.read(tmp_path / "level1.obj"), scheme, crease_rule=rule)
    # the file's edge order differs (from_faces numbers edges by first corner): compare shapes
    assert_same_geometry(again, *two.to_faces(), tol=1e-15)


def test_child_sharpness_is_decremented_per_level():
    m = mk.read(BUNDLED / "cube_creases.obj")
    s = m.edge_data["crease"]
    out = mk.subdivide(m, "catmull-clark")
    cs = out.edge_data["crease"]
    # each parent edge e becomes child edges 2e and 2e + 1
    for e in range(m.n_edges):
        expect = s[e] if s[e] >= 10 else np.float32(max(s[e] - 1, 0))  # >= 10: infinite
        assert cs[2 * e] == cs[2 * e + 1] == expect
    assert (cs[2 * m.n_edges:] == 0).all()
    assert out.vertex_data["corner"][1] == 2.0 and out.vertex_data["corner"][m.n_vertices:].max() == 0


def test_operator():
    m = mk.read(BUNDLED / "cube_creases.obj")
    out, S = mk.subdivide(m, "catmull-clark", 3, return_operator=True)
    assert np.allclose(S @ m.positions, out.positions, atol=1e-14)
    assert np.allclose(np.asarray(S.sum(axis=1)).ravel(), 1.0)


def test_uvs_bilinear_inside_faces_and_seams():
    m = mk.read(shared_file("keenan/spot_control_mesh.obj"))
    one = mk.subdivide(m, "catmull-clark")
    # child faces of parent face f are consecutive: one per corner of f
    deg = m.face_degrees()
    parent_of = np.repeat(np.arange(m.n_faces), deg)
    _, po, ph = m.face_loops()
    _, co, ch = one.face_loops()
    puv, cuv = m.corner_data["uv"], one.corner_data["uv"]
    from .test_loop import _in_hull

    for cf in range(one.n_faces):
        pf = parent_of[cf]
        poly = puv[ph[po[pf]:po[pf + 1]]]
        for q in cuv[ch[co[cf]:co[cf + 1]]]:
            assert _in_hull(q, poly)
    assert count_uv_seams(one) == 2 * count_uv_seams(m) > 0


def test_quad_uvs_loop_on_spot():
    m = mk.read(shared_file("keenan/spot_triangulated.obj"))
    out = mk.subdivide(m, "loop")
    assert_corner_uvs_inside_parent_faces(m, out, children_per_face=4)
    assert count_uv_seams(out) == 2 * count_uv_seams(m) == 2 * 288


def _pymeshlab_cc(mesh):
    import pymeshlab

    v, f = mesh.to_faces()
    ms = pymeshlab.MeshSet()
    ms.add_mesh(pymeshlab.Mesh(vertex_matrix=v,
                               face_list_of_indices=[np.asarray(x, np.uint32) for x in f]))
    ms.meshing_surface_subdivision_catmull_clark(iterations=1)  # default is 2 iterations
    c = ms.current_mesh()
    return c.vertex_matrix(), c.polygonal_face_list()  # triangles with faux edges -> quads


@pytest.mark.parametrize("make", [lambda: shapes.torus(1, 0.3, 12, 8, quads=True),
                                  lambda: shapes.cube(),
                                  lambda: shapes.uv_sphere(6, 9, quads=True)],
                         ids=["torus", "cube", "uv_sphere"])
def test_pymeshlab_agrees_on_face_and_edge_points_not_on_vertex_points(make):
    """pymeshlab (2025.7) computes face points and smooth edge points like OpenSubdiv (to its
    float32 precision), but its vertex rule uses the new edge points E_i instead of the old
    neighbours: v' = (n-2)/n v + sum(F_i)/n^2 + sum(E_i)/n^2. That rule is checked here as the
    oracle of what pymeshlab does, and it moves vertices by up to a few percent of an edge
    length against OpenSubdiv's (n-2)/n v + sum(e_i)/n^2 + sum(F_i)/n^2, which meshkit follows."""
    m = make()
    pv, pf = _pymeshlab_cc(m)
    out = mk.subdivide(m, "catmull-clark")
    assert len(pv) == out.n_vertices and len(pf) == out.n_faces
    assert all(len(f) == 4 for f in pf)
    nv, ne = m.n_vertices, m.n_edges
    scale = np.linalg.norm(np.ptp(m.positions, axis=0))
    d, idx = max_vertex_distance(out.positions[nv:], pv)
    assert d < 1e-6                     # edge and face points: agree to float32
    # pymeshlab's vertex points: its formula evaluated on meshkit's face and edge points
    V = np.zeros((nv, 3))
    for v in range(nv):
        hs = m.vertex_halfedges(v)
        n = len(hs)
        F = out.positions[nv + ne + m.he_face[hs]]
        E = out.positions[nv + (hs >> 1)]
        V[v] = (n - 2) / n * m.positions[v] + F.sum(0) / n ** 2 + E.sum(0) / n ** 2
    d_pml, _ = max_vertex_distance(V, pv)
    assert d_pml < 1e-6
    d_ours, _ = max_vertex_distance(out.positions[:nv], pv)
    lengths = mk.geometry.edge_lengths(m)
    assert d_ours * scale > 1e-3 * lengths.mean()    # the vertex rules really differ
    assert d_ours * scale < 0.06 * lengths.max()


@pytest.mark.parametrize("n", [5, 8, 9, 12, 150])
def test_face_points_of_large_polygons_are_their_centroids(n):
    # prism with n-gon caps: faces above 8 corners take a different summation path
    t = np.linspace(0, 2 * np.pi, n, endpoint=False)
    rng = np.random.default_rng(n)
    v = np.concatenate([np.c_[np.cos(t), np.sin(t), np.zeros(n)],
                        np.c_[np.cos(t), np.sin(t), np.ones(n)]]) + 0.01 * rng.random((2 * n, 3))
    faces = [list(range(n))[::-1], list(range(n, 2 * n))] + [
        [i, (i + 1) % n, n + (i + 1) % n, n + i] for i in range(n)]
    m = mk.Mesh.from_faces(v, faces)
    uv = rng.random((m.n_halfedge_slots, 2))
    m.corner_data["uv"] = uv
    out = mk.subdivide(m, "catmull-clark").validate()
    _, f = m.to_faces()
    nv, ne = m.n_vertices, m.n_edges
    centroids = np.array([v[list(face)].mean(axis=0) for face in f])
    np.testing.assert_allclose(out.positions[nv + ne:], centroids, rtol=0, atol=1e-14)
    # the child corners at a face point carry the mean of the face's UVs
    _, offsets, hes = m.face_loops()
    child_uv = out.corner_data["uv"]
    for face in range(m.n_faces):
        mean_uv = uv[hes[offsets[face]:offsets[face + 1]]].mean(axis=0)
        at_fp = np.flatnonzero((out.he_tail == nv + ne + face) & (out.he_face >= 0))
        np.testing.assert_allclose(child_uv[at_fp], np.broadcast_to(mean_uv, (len(at_fp), 2)),
                                   rtol=0, atol=1e-14)
