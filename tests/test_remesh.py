"""mk.remesh: validity, topology, features, quality bars, options; checked against invariants,
closed forms and pymeshlab."""

from pathlib import Path

import numpy as np
import pytest

import meshkit as mk
from meshkit import crossval, geometry, shapes
from meshkit.remesh import remesh_quality

from .conftest import MANIFOLD_FILES, shared_file


def noisy_icosphere(sub=5, amount=0.01):
    m = shapes.icosphere(sub)
    rng = np.random.default_rng(0)
    m.positions[:] *= (1.0 + amount * rng.standard_normal(m.n_vertices))[:, None]
    return m


def boundary_edges(mesh):
    return mesh.edge_vertices()[(mesh.he_face.reshape(-1, 2) < 0).any(axis=1)]


def segment_distance(points, vertices, edges):
    import igl

    return np.sqrt(igl.point_mesh_squared_distance(np.ascontiguousarray(points, np.float64),
                                                   np.ascontiguousarray(vertices, np.float64),
                                                   np.ascontiguousarray(edges, np.int64))[0])


def assert_valid_same_topology(out, src):
    out.validate()
    assert out.is_triangle_mesh()
    a, b = src.topology(), out.topology()
    assert (b.genus, b.n_boundary_loops) == (a.genus, a.n_boundary_loops)


@pytest.mark.parametrize("name,make", [
    ("noisy_icosphere", lambda: noisy_icosphere(4)),
    ("torus", lambda: shapes.torus(1.0, 0.3, 40, 16)),
    ("torus_quads", lambda: shapes.torus(1.0, 0.3, 40, 16, quads=True)),
    ("grid", lambda: shapes.grid(12, 8)),
    ("uv_sphere", lambda: shapes.uv_sphere(12, 24)),
])
def test_shapes_stay_valid(name, make):
    src = make()
    out = mk.remesh(src)
    assert_valid_same_topology(out, src)
    v, f = out.to_faces()
    assert crossval.face_list_quality(v, np.asarray(f))[2:] == (0, 0)


@pytest.mark.parametrize("rel", sorted(MANIFOLD_FILES))
def test_every_manifold_file_keeps_topology(rel):
    src = mk.read(shared_file(rel))
    out = mk.remesh(src, iterations=5)
    assert_valid_same_topology(out, src)


BUNDLED_TORUS = Path(__file__).resolve().parents[1] / "data" / "bumpy_torus.obj"

CASES = {
    "bumpy_torus": (lambda: mk.read(BUNDLED_TORUS), {}),
    "noisy_icosphere": (lambda: noisy_icosphere(5), {}),
    "bunny": (lambda: mk.read(shared_file("pmp/bunny.off")), {}),
    "fandisk": (lambda: mk.read(shared_file("cad/fandisk.obj")), {"feature_angle": 40}),
    "camelhead": (lambda: mk.read(shared_file("boundary/camelhead.off")), {}),
}


@pytest.fixture(scope="module")
def remeshed():
    cache = {}

    def get(case):
        if case not in cache:
            make, kw = CASES[case]
            src = make()
            cache[case] = (src, mk.remesh(src, **kw))
        return cache[case]

    return get


@pytest.mark.parametrize("case", sorted(CASES))
def test_quality_bars(case, remeshed):
    src, out = remeshed(case)
    assert_valid_same_topology(out, src)
    feature = np.asarray(out.edge_data["feature"]) > 0
    q = remesh_quality(out, feature)
    assert q["edge_cv"] <= 0.15, q
    # no triangle under 15 degrees except at feature corners
    ev = out.edge_vertices()
    n_feat = np.bincount(ev[feature].ravel(), minlength=out.n_vertices)
    corner = (n_feat != 0) & (n_feat != 2)
    v, f = out.to_faces()
    f = np.asarray(f)
    min_angle = geometry.triangle_quality(out)[0]
    free = ~corner[f].any(axis=1)
    assert min_angle[free].min() >= 15.0, min_angle[free].min()
    v0, f0 = src.to_faces()
    _, hmean = crossval.hausdorff((v0, np.asarray(f0)), (v, f), samples=50_000)
    assert hmean <= 1e-3, hmean


def _mean_length(mesh):
    ev = mesh.edge_vertices()
    return float(np.linalg.norm(mesh.positions[ev[:, 0]] - mesh.positions[ev[:, 1]],
                                axis=1).mean())


@pytest.mark.parametrize("case", sorted(CASES))
def test_mean_edge_length_hits_the_target(case, remeshed):
    # default target: the input's mean edge length; measured 0.982 (noisy icosphere) to
    # 1.006 (bunny, bumpy torus) of it, over all edges, features included
    src, out = remeshed(case)
    assert _mean_length(out) == pytest.approx(_mean_length(src), rel=0.03)


@pytest.mark.parametrize("factor", [0.7, 2.0])
@pytest.mark.parametrize("case", ["bumpy_torus", "noisy_icosphere"])
def test_mean_edge_length_hits_other_targets(case, factor):
    make, kw = CASES[case]
    src = make()
    if case == "noisy_icosphere":
        src = noisy_icosphere(4)
    L = factor * _mean_length(src)
    out = mk.remesh(src, edge_length=L, **kw)
    assert _mean_length(out) == pytest.approx(L, rel=0.03)


@pytest.mark.parametrize("case", sorted(CASES))
def test_valence_six_share(case, remeshed):
    src, out = remeshed(case)
    q = remesh_quality(out, np.asarray(out.edge_data["feature"]) > 0)
    assert q["valence6"] >= 0.80, q


def test_fandisk_sharp_edges_stay_sharp(remeshed):
    src, out = remeshed("fandisk")
    # input feature edges (dihedral > 40 degrees) and corners
    n0 = geometry.face_normals(src)
    hf = src.he_face.reshape(-1, 2)
    cos0 = np.einsum("ij,ij->i", n0[hf[:, 0]], n0[hf[:, 1]])
    e_in = src.edge_vertices()[cos0 < np.cos(np.radians(40))]
    feature = np.asarray(out.edge_data["feature"]) > 0
    e_out = out.edge_vertices()[feature]
    diag = np.linalg.norm(np.ptp(src.positions, axis=0))
    # every input feature edge is covered by output feature edges: its midpoint and ends lie
    # on the output feature polylines ...
    p_in = np.vstack([0.5 * (src.positions[e_in[:, 0]] + src.positions[e_in[:, 1]]),
                      src.positions[e_in.ravel()]])
    assert segment_distance(p_in, out.positions, e_out).max() < 1e-3 * diag
    # ... which lie on the input's, and are still sharp
    p_out = 0.5 * (out.positions[e_out[:, 0]] + out.positions[e_out[:, 1]])
    assert segment_distance(p_out, src.positions, e_in).max() < 1e-3 * diag
    n1 = geometry.face_normals(out)
    hf1 = out.he_face.reshape(-1, 2)[feature]
    cos1 = np.einsum("ij,ij->i", n1[hf1[:, 0]], n1[hf1[:, 1]])
    assert (cos1 < np.cos(np.radians(30))).all()
    # the feature corners of the input are output vertices, unmoved
    cnt = np.bincount(e_in.ravel(), minlength=src.n_vertices)
    corners = src.positions[(cnt != 0) & (cnt != 2)]
    d = np.linalg.norm(corners[:, None] - out.positions[None], axis=2).min(axis=1)
    assert d.max() < 1e-12 * diag


def test_boundary_stays_on_the_input_boundary(remeshed):
    src, out = remeshed("camelhead")
    diag = np.linalg.norm(np.ptp(src.positions, axis=0))
    bo = boundary_edges(out)
    d = segment_distance(out.positions[np.unique(bo)], src.positions, boundary_edges(src))
    assert d.max() < 1e-9 * diag


@pytest.mark.parametrize("factor", [0.5, 2.0])
def test_edge_length_is_honoured(factor):
    src = noisy_icosphere(4)
    ev = src.edge_vertices()
    mean = np.linalg.norm(src.positions[ev[:, 0]] - src.positions[ev[:, 1]], axis=1).mean()
    out = mk.remesh(src, edge_length=factor * mean)
    q = remesh_quality(out)
    assert q["edge_mean"] == pytest.approx(factor * mean, rel=0.15)
    # closed form: a sphere's area over the area of an equilateral triangle of side L
    expected = 4 * np.pi / (np.sqrt(3) / 4 * q["edge_mean"] ** 2)
    assert out.n_faces == pytest.approx(expected, rel=0.1)


def test_adaptive_refines_where_curved():
    # an ellipsoid 3 x 1 x 1: curvature 3 at the tips (x = +-3), 1/3 .. 1 around the waist
    src = shapes.icosphere(5)
    src.positions[:, 0] *= 3.0
    out = mk.remesh(src, edge_length=0.15, adaptive=True)
    out.validate()
    ev = out.edge_vertices()
    p = out.positions
    mid_x = np.abs(0.5 * (p[ev[:, 0], 0] + p[ev[:, 1], 0]))
    length = np.linalg.norm(p[ev[:, 0]] - p[ev[:, 1]], axis=1)
    assert length[mid_x > 2.7].mean() < 0.7 * length[mid_x < 0.5].mean()
    uniform = mk.remesh(src, edge_length=0.15)
    q = remesh_quality(uniform)
    assert q["edge_cv"] < 0.15


def test_creases_are_features_and_carried():
    c = shapes.cube()
    c.edge_data["crease"] = np.full(c.n_edges, np.inf)
    out = mk.remesh(c, edge_length=0.1)
    out.validate()
    crease = np.asarray(out.edge_data["crease"])
    assert np.isinf(crease).sum() == np.count_nonzero(out.edge_data["feature"])
    # all crease edges lie on the cube's edges: two coordinates at +-0.5
    ev = out.edge_vertices()[np.isinf(crease)]
    mid = 0.5 * (out.positions[ev[:, 0]] + out.positions[ev[:, 1]])
    assert (np.sum(np.isclose(np.abs(mid), 0.5, atol=1e-9), axis=1) >= 2).all()
    # and every face stays flat on a cube face
    p = out.positions[np.asarray(out.to_faces()[1])]
    assert (np.isclose(np.abs(p), 0.5, atol=1e-9).all(axis=1).any(axis=1)).all()


def test_no_projection_and_zero_iterations():
    src = noisy_icosphere(3)
    same = mk.remesh(src, iterations=0)
    assert same.n_faces == src.n_faces
    np.testing.assert_allclose(same.positions, src.positions)
    free = mk.remesh(src, project=False)
    free.validate()


def test_input_is_not_modified():
    src = noisy_icosphere(3)
    before = src.positions.copy()
    mk.remesh(src, edge_length=0.1)
    np.testing.assert_array_equal(src.positions, before)


@pytest.mark.parametrize("kwargs,match", [
    ({"edge_length": -1.0}, "edge_length"),
    ({"edge_length": 1e-9}, "edge_length"),
    ({"iterations": -2}, "iterations"),
    ({"iterations": 1.5}, "iterations"),
    ({"feature_angle": 0.0}, "feature_angle"),
    ({"feature_angle": 200.0}, "feature_angle"),
])
def test_bad_options(kwargs, match):
    with pytest.raises(mk.InvalidInputError, match=match):
        mk.remesh(shapes.icosphere(1), **kwargs)


@pytest.mark.parametrize("case", ["bunny", "fandisk"])
def test_against_pymeshlab(case):
    make, kw = CASES[case]
    c = crossval.compare(make(), "remesh", samples=20_000, **kw)
    mine, pml = c.row("meshkit"), c.row("pymeshlab")
    report = "\n" + c.table()
    assert mine.extra["valence 6"] > pml.extra["valence 6"], report
    assert mine.min_angle > pml.min_angle - 1.0, report
    assert mine.nonmanifold_edges == 0 and mine.folded_edges == 0, report


def test_valence_collapses_lower_the_valence_deviation():
    """collapse_valence on a Delaunay triangulation of random points (many irregular
    vertices): the mesh stays valid, the valences it keeps are the true ones, every collapse
    lowers the total deviation from the targets by at least one, and no edge ends up longer
    than the bound."""
    from scipy.spatial import Delaunay

    from meshkit._kernels import features as kf
    from meshkit._kernels import remesh as kr

    rng = np.random.default_rng(3)
    xy = rng.random((1500, 2))
    tri = Delaunay(xy).simplices
    v = np.column_stack([xy, 0.01 * rng.standard_normal(len(xy))])
    m = mk.Mesh.from_faces(v, tri)
    ev = m.edge_vertices()
    lengths0 = np.linalg.norm(v[ev[:, 0]] - v[ev[:, 1]], axis=1)
    L = float(lengths0.mean())
    n = m.n_vertex_slots
    pos = np.ascontiguousarray(m.positions, np.float64)
    size = np.full(n, L)
    feat = np.zeros(m.n_edge_slots, np.uint8)
    feat[(m.he_face.reshape(-1, 2) < 0).any(axis=1)] = 1
    crease = np.zeros(m.n_edge_slots)
    vclass = np.zeros(n, np.int8)
    kf.vertex_classes(m._conn(), pos, feat, np.zeros(n, np.bool_), np.cos(np.radians(35.0)),
                      vclass)
    val = np.zeros(n, np.int64)
    target = np.zeros(n, np.int64)
    kr.valences(m._conn(), pos, val, target)
    live0 = ~m.v_dead
    before = int(np.abs(val[live0] - target[live0]).sum())
    count = kr.collapse_valence(m._conn(), pos, size, feat, crease, vclass, val, target,
                                4.0 / 3.0, np.zeros(8, np.int64), np.zeros(4, np.int64))
    assert count > 10
    m._touch()
    m.positions[:] = pos
    m.validate()
    live = ~m.v_dead
    assert np.array_equal(val[live], m.valence()[live])
    after = int(np.abs(val[live] - target[live]).sum())
    assert after <= before - count
    mc = m.compacted()
    ev = mc.edge_vertices()
    lengths = np.linalg.norm(mc.positions[ev[:, 0]] - mc.positions[ev[:, 1]], axis=1)
    assert lengths.max() <= max(4.0 / 3.0 * L, lengths0.max()) + 1e-12
