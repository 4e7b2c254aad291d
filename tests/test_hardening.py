"""Regression tests for issue #20: every repro of the hardening report, by class.

1 segfault / output left behind on a mesh without faces, 2 from_faces memory safety, 3 Loop
on a pillow, 4 triangulate() with shared consecutive edges, 5 hangs (huge polygons, huge
repeated-vertex faces), 6 foreign exceptions from readers and from_faces, 7 silent acceptance
of garbage, 8 extreme scale, 9 CLI output handling. Oracles: closed forms (polygon areas,
face counts), invariants (validate()), and the exact bytes of the files written.
"""

import os
import time
import warnings

import numpy as np
import pytest

import meshkit as mk
from meshkit import shapes
from meshkit.crossval import hausdorff
from meshkit_cli.main import main as cli_main

from .conftest import shared_file


def write(tmp_path, name, text):
    p = tmp_path / name
    p.write_bytes(text.encode() if isinstance(text, str) else text)
    return p


def run(argv, capsys):
    """The CLI in-process: (exit code, stdout, stderr)."""
    try:
        code = cli_main([str(a) for a in argv])
    except SystemExit as exc:   # argparse usage errors
        code = exc.code
    out, err = capsys.readouterr()
    return code, out, err


def only_expected_files(directory, expected):
    assert sorted(os.listdir(directory)) == sorted(expected)


PTS = "v 0 0 0\nv 1 0 0\nv 0 1 0\n"
PILLOW = PTS + "f 1 2 3\nf 1 3 2\n"
QUADS = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1.5 1.5 0.3\nv 1.5 1.5 -0.3\nf 1 2 4 3\nf 5 2 1 3\n"


# -- 1. a mesh without faces -------------------------------------------------------------------

def test_class1_simplify_points_only_mesh_no_crash(tmp_path, capsys):
    src = write(tmp_path, "pts.obj", PTS)
    code, out, err = run(["simplify", src, tmp_path / "out.obj", "--ratio", "0.5"], capsys)
    assert code == 0, err
    assert "Hausdorff n/a (no faces)" in out
    got = mk.read(tmp_path / "out.obj")
    assert got.n_vertices == 3 and got.n_faces == 0


def test_class1_hausdorff_defined_for_empty_and_degenerate_meshes():
    v = np.eye(3)
    none = np.zeros((0, 3), int)
    tri = np.array([[0, 1, 2]])
    # no surface on a side: NaN, never a crash
    assert np.isnan(hausdorff((v, none), (v, none))).all()
    assert np.isnan(hausdorff((v, tri), (np.zeros((0, 3)), none))).all()
    # the same triangle, b with an unused far-away vertex: distance 0
    vb = np.vstack([v, [[100.0, 0, 0]]])
    assert hausdorff((v, tri), (vb, tri))[0] < 1e-12
    # zero-area triangles (all on one point): sampled by their vertices, absolute units
    p0 = np.zeros((3, 3))
    p1 = np.ones((3, 3))
    assert hausdorff((p0, tri), (p1, tri))[0] == pytest.approx(np.sqrt(3))
    # a unit right triangle against itself shifted by 1 along z: every point is 1 away,
    # a's diagonal is sqrt(2)
    hmax, hmean = hausdorff((v[[0, 1, 2]] * [1, 1, 0], tri), (v * [1, 1, 0] + [0, 0, 1], tri))
    assert hmax == pytest.approx(1 / np.sqrt(2)) and hmean == pytest.approx(1 / np.sqrt(2))
    with pytest.raises(mk.InvalidInputError, match="non-finite"):
        hausdorff((v * np.nan, tri), (v, tri))


# -- 2. from_faces memory safety -----------------------------------------------------------------

@pytest.mark.parametrize("faces, match", [
    ([np.zeros((3, 0), int)], "face 0 must be a flat sequence"),
    ([np.zeros((1000, 0), int), [0, 1, 2]], "face 0 must be a flat sequence"),
    ([[0, 1, 2], [[0, 1, 2]]], "face 1 must be a flat sequence"),
    ([[[0, 1, 2]]], "face 0 must be a flat sequence"),
])
def test_class2_face_len_differs_from_its_values(faces, match):
    with pytest.raises(mk.InvalidInputError, match=match):
        mk.Mesh.from_faces(np.eye(3), faces)


def test_class2_zero_width_face_array_is_not_dropped():
    with pytest.raises(mk.NonManifoldError, match="face 0 has fewer than 3 vertices"):
        mk.Mesh.from_faces(np.eye(3), np.zeros((4, 0), int))
    m = mk.Mesh.from_faces(np.eye(3), np.zeros((4, 0), int), repair=True)
    assert m.n_faces == 0 and len(m.build_info.dropped_faces) == 4


# -- 3. Loop on a pillow -------------------------------------------------------------------------

def test_class3_loop_refuses_pillow_before_writing(tmp_path, capsys):
    src = write(tmp_path, "p.obj", PILLOW)
    mesh = mk.read(src).validate()            # a valid mesh ...
    with pytest.raises(mk.TopologyError, match="pillow of faces 0 and 1"):
        mk.subdivide(mesh, "loop")            # ... that Loop cannot refine
    code, _, err = run(["subdivide", src, tmp_path / "o.obj", "--scheme", "loop"], capsys)
    assert code == 1 and err.startswith("error: ") and "pillow" in err
    only_expected_files(tmp_path, ["p.obj"])
    # Catmull-Clark handles it: 2 faces x 3 quads, 3 + 3 + 2 vertices
    cc = mk.subdivide(mesh, "catmull-clark").validate()
    assert (cc.n_faces, cc.n_vertices) == (6, 8)
    # repair drops the duplicate face; Loop then refines the single triangle
    fixed = mk.read(src, repair=True)
    assert fixed.n_faces == 1 and "duplicate" in str(fixed.build_info)
    assert mk.subdivide(fixed, "loop").validate().n_faces == 4


def test_class3_dragon_with_repair_through_loop_is_valid():
    d = mk.read(shared_file("scans/dragon_vrip_res2.ply"), repair=True)
    out = mk.subdivide(d, "loop").validate()
    assert out.n_faces == 4 * d.n_faces


# -- 4. triangulate with shared consecutive edges ------------------------------------------------

def test_class4_two_quads_sharing_two_edges(tmp_path, capsys):
    src = write(tmp_path, "q.obj", QUADS)
    m = mk.read(src).validate()
    t = m.triangulate().validate()
    assert t.n_faces == 4 and t.n_edges == 8       # 6 input edges + 2 distinct diagonals
    # the oracle: the input edges are kept and each quad got a diagonal of its own
    ev = {tuple(sorted(e)) for e in t.edge_vertices().tolist()}
    assert {(0, 1), (1, 3), (2, 3), (0, 2), (1, 4), (2, 4)} <= ev
    assert len(ev) == 8
    code, out, err = run(["simplify", src, tmp_path / "o.obj", "--ratio", "0.5",
                          "--samples", "0"], capsys)
    assert code == 0, err


def test_class4_centroid_fan_when_no_diagonal_is_free():
    # pentagon whose shortest ear (at vertex 1) needs diagonal 0-2, which the back side
    # (a fan from 0) already uses: the pentagon is fanned around a new centroid vertex
    v = np.array([[0, 0, 0], [1, -0.1, 0], [2, 0, 0], [2, 2, 0], [0, 2, 0.]])
    m = mk.Mesh.from_faces(v, [[0, 1, 2, 3, 4], [0, 4, 3], [0, 3, 2], [0, 2, 1]])
    m.vertex_data["w"] = np.arange(5.0)
    m.corner_data["uv"] = np.arange(2.0 * m.n_halfedge_slots).reshape(-1, 2)
    t = m.triangulate().validate()
    assert t.n_vertices == 6 and t.n_faces == 8
    np.testing.assert_allclose(t.positions[5], v.mean(axis=0))
    assert t.vertex_data["w"][5] == pytest.approx(2.0)
    assert t.topology().genus == 0 and t.topology().is_closed


def test_class4_suzanne_simplify_and_remesh():
    m = mk.read(shared_file("pmp/suzanne.obj"))
    t = m.triangulate().validate()
    assert t.n_faces == int((m.face_degrees() - 2).sum())
    mk.simplify(m, ratio=0.5).validate()
    mk.remesh(m, iterations=1).validate()


# -- 5. hangs --------------------------------------------------------------------------------------

def _regular(n):
    a = 2 * np.pi * np.arange(n) / n
    return np.column_stack([np.cos(a), np.sin(a), np.zeros(n)])


def test_class5_100k_gon_loads_and_triangulates(tmp_path):
    n = 100_000
    v = _regular(n)
    text = "".join(f"v {x!r} {y!r} 0\n" for x, y, _ in v.tolist())
    text += "f " + " ".join(map(str, range(1, n + 1))) + "\n"
    src = write(tmp_path, "big.obj", text)
    mk.Mesh.from_faces(_regular(5), [np.arange(5)]).triangulate()   # compile first
    t0 = time.perf_counter()
    m = mk.read(src)
    t = m.triangulate()
    seconds = time.perf_counter() - t0
    t.validate()
    assert t.n_faces == n - 2
    area = mk.geometry.face_areas(t).sum()
    assert area == pytest.approx(0.5 * n * np.sin(2 * np.pi / n), rel=1e-9)
    assert seconds < 5.0   # under a second on the reference machine; generous for CI


def test_class5_star_polygon_ear_clipping_is_exact():
    n = 20_000
    r = np.where(np.arange(n) % 2 == 0, 1.0, 0.6)
    v = _regular(n) * r[:, None]
    t = mk.Mesh.from_faces(v, [np.arange(n)]).triangulate().validate()
    x, y = v[:, 0], v[:, 1]
    shoelace = 0.5 * abs(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))
    assert mk.geometry.face_areas(t).sum() == pytest.approx(shoelace, rel=1e-9)
    # every triangle keeps the polygon's orientation (no fold-over)
    assert (mk.geometry.face_normals(t)[:, 2] > 0).all()


def _comb(m, h=1.0):
    """A counter-clockwise comb: base strip y in [-1, 0] of width m, then m teeth of width 0.5
    and height h (2m aligned reflex corners on y = 0); 4m + 2 corners, area m + m * h / 2."""
    j = np.arange(m - 1, -1, -1, dtype=float)
    teeth = np.stack([np.column_stack([j + 1, 0 * j]), np.column_stack([j + 0.5, 0 * j]),
                      np.column_stack([j + 0.5, 0 * j + h]), np.column_stack([j, 0 * j + h])],
                     axis=1).reshape(-1, 2)
    v = np.vstack([[[0.0, -1.0], [float(m), -1.0]], teeth])
    return np.column_stack([v, np.zeros(len(v))])


def _comb_work(m):
    from meshkit._kernels import triangulate as kt
    v = _comb(m)
    n = len(v)
    out = np.empty((n - 2, 3), np.int64)
    stats = np.zeros(3, np.int64)
    kt.ear_clip_polygons(v, np.arange(n), np.array([0, n]), out, stats)
    return n, stats


def test_class5_100k_comb_triangulates_exactly():
    m = 25_000
    v = _comb(m)
    n = len(v)
    assert n > 100_000
    t = mk.Mesh.from_faces(v, [np.arange(n)]).triangulate().validate()
    assert t.n_faces == n - 2
    assert mk.geometry.face_areas(t).sum() == pytest.approx(m * 1.5, rel=1e-9)
    assert (mk.geometry.face_normals(t)[:, 2] > 0).all()   # each triangle counter-clockwise


def test_class5_comb_ear_test_work_per_corner_is_bounded():
    # the work counters of the kernel (not time): reflex corners looked at per corner stays
    # constant from 5k to 100k corners (it was O(sqrt(n)) with a grid over the whole polygon)
    for m in (1_250, 25_000):
        n, stats = _comb_work(m)
        assert stats[0] < 3 * n      # ear tests
        assert stats[1] < 10 * n     # cells visited
        assert stats[2] < 10 * n     # reflex corners looked at


def test_class5_repeated_vertex_check_is_linear():
    n = 1_000_000
    f = np.arange(n)
    f[-1] = 0
    t0 = time.perf_counter()
    with pytest.raises(mk.NonManifoldError) as exc:
        mk.Mesh.from_faces(np.random.default_rng(0).random((n, 3)), [f])
    assert time.perf_counter() - t0 < 10.0
    assert "repeats a vertex" in str(exc.value) and len(str(exc.value)) < 500


# -- 6. foreign exceptions ------------------------------------------------------------------------

PLY_HEAD = ("ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
            "property float z\n")


@pytest.mark.parametrize("name, text", [
    ("ovf.obj", PTS + "f 1 2 99999999999999999999999\n"),
    ("ovf.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 99999999999999999999999\n"),
    ("uv.ply", PLY_HEAD.replace("property float z\n", "property float z\nproperty float u\n"
                                "property float v\n")
     + "element face 1\nproperty list uchar int vertex_indices\nend_header\n"
       "0 0 0 0 0\n1 0 0 1 0\n0 1 0 0 1\n3 0 1 5\n"),
    ("tc.ply", PLY_HEAD + "element face 1\nproperty list uchar int vertex_indices\n"
     "property list uchar float texcoord\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2 5 0 0 1 0 0\n"),
    ("strip.ply", PLY_HEAD + "element tristrips 1\nproperty int vertex_indices\nend_header\n"
     "0 0 0\n1 0 0\n0 1 0\n0\n"),
    ("xlist.ply", PLY_HEAD.replace("property float x", "property list uchar float x")
     + "element face 1\nproperty list uchar int vertex_indices\nend_header\n"
       "1 0 0 0\n1 1 0 0\n1 0 1 0\n3 0 1 2\n"),
])
def test_class6_reader_errors_are_typed_and_name_the_file(tmp_path, capsys, name, text):
    src = write(tmp_path, name, text)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(mk.MeshIOError, match=str(src).replace(".", r"\.")):
            mk.read(src)
    code, out, err = run(["info", src], capsys)
    assert code == 1 and err.startswith(f"error: {src}") and err.count("\n") == 1
    assert "internal error" not in err


@pytest.mark.parametrize("faces", ["abc", None, 7, [None], ["012"], [[0, 1, 2], 5],
                                   [[0, 1, 2.5]], [[0, 1, np.nan]], [[0, 1, 2 ** 70]],
                                   np.array([["0", "1", "2"]])])
def test_class6_from_faces_bad_types(faces):
    with pytest.raises(mk.InvalidInputError):
        mk.Mesh.from_faces(np.eye(3), faces)


@pytest.mark.parametrize("vertices", [None, "xyz", [[0, 0], [1, 1, 1]], [[0, "a", 0]] * 3])
def test_class6_from_faces_bad_vertices(vertices):
    with pytest.raises(mk.InvalidInputError):
        mk.Mesh.from_faces(vertices, [[0, 1, 2]])


# -- 7. silent acceptance of garbage ----------------------------------------------------------------

@pytest.mark.parametrize("name, text", [
    ("zero.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n0\n"),
    ("bare.obj", PTS + "f\n"),
    ("zero.ply", PLY_HEAD + "element face 1\nproperty list uchar int vertex_indices\n"
     "end_header\n0 0 0\n1 0 0\n0 1 0\n0\n"),
    ("under.obj", "v 0 0 0\nv -0_5 0 0\nv 0 1 0\nf 1 2 3\n"),
    ("under1000.obj", "v 0 0 0\nv 1_000 0 0\nv 0 1 0\nf 1 2 3\n"),
    ("under.off", "OFF\n3 1 0\n0 0 0\n1_0 0 0\n0 1 0\n3 0 1 2\n"),
    ("float.ply", PLY_HEAD + "element face 1\nproperty list uchar float vertex_indices\n"
     "end_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2.5\n"),
    ("vt.obj", PTS + "vt nan 0\nvt 0 0\nvt 1 1\nf 1/1 2/2 3/3\n"),
    ("crease.obj", PTS + "f 1 2 3\nt crease 2/1/0 0 1 nan\n"),
    ("negcrease.obj", PTS + "f 1 2 3\nt crease 2/1/0 0 1 -1\n"),
])
def test_class7_garbage_is_refused(tmp_path, name, text):
    with pytest.raises(mk.MeshkitError):
        mk.read(write(tmp_path, name, text))


def test_class7_nan_positions_never_enter_or_leave(tmp_path):
    m = shapes.icosphere(1)
    with pytest.raises(mk.InvalidInputError, match="vertex 0 has a non-finite position"):
        m.positions = np.full_like(m.positions, np.nan)
    with pytest.raises(mk.InvalidInputError):
        m.vertex_data["position"] = np.where(m.positions > 0, np.inf, m.positions)
    with pytest.raises(mk.InvalidInputError, match="sharpness"):
        m.edge_data["crease"] = np.full(m.n_edge_slots, -1.0)
    m.positions[3] = np.nan                      # in place, through the writeable view
    for op in (lambda: mk.simplify(m, ratio=0.5), lambda: mk.subdivide(m, "loop"),
               lambda: mk.subdivide(m, "catmull-clark"), lambda: mk.remesh(m),
               m.triangulate, m.validate):
        with pytest.raises(mk.InvalidInputError, match="vertex 3 has a non-finite position"):
            op()
    assert not m.is_valid()
    with pytest.raises(mk.MeshIOError, match="not written"):
        mk.write(m, tmp_path / "nan.obj")
    only_expected_files(tmp_path, [])


# -- 8. extreme scale -------------------------------------------------------------------------------

@pytest.mark.parametrize("scale", [1e200, 1e-200])
def test_class8_extreme_scale(tmp_path, capsys, scale):
    m = shapes.icosphere(2)
    m.positions = m.positions * scale
    src = tmp_path / "big.obj"
    mk.write(m, src)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        out = mk.simplify(m, ratio=0.5).validate()
        r = mk.remesh(m, iterations=2).validate()
    # still a sphere of radius `scale`
    for mesh in (out, r):
        radius = np.linalg.norm(mesh.positions / scale, axis=1)
        assert np.all(np.abs(radius - 1) < 0.1)
    code, text, err = run(["simplify", src, tmp_path / "o.obj", "--ratio", "0.5"], capsys)
    assert code == 0, err
    assert "nan" not in text and err == ""
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        code, text, err = run(["info", src, "--json"], capsys)
    assert code == 0 and err == "", err
    import json

    rep = json.loads(text)
    assert rep["bounding_box"]["diagonal"] == pytest.approx(2 * np.sqrt(3) * scale, rel=1e-6)
    assert rep["triangle_min_angle_deg"]["min"] > 50      # icosphere(2): about 54 degrees
    unit = shapes.icosphere(2)
    ev = unit.edge_vertices()
    mean = np.linalg.norm(unit.positions[ev[:, 0]] - unit.positions[ev[:, 1]], axis=1).mean()
    assert rep["edge_length"]["mean"] / scale == pytest.approx(mean, rel=1e-9)


def test_class8_coincident_vertices_remesh_message():
    m = mk.Mesh.from_faces(np.zeros((4, 3)), shapes.tetrahedron().to_faces()[1])
    with pytest.raises(mk.InvalidInputError, match="all vertices coincide"):
        mk.remesh(m)


# -- 9. CLI output handling -------------------------------------------------------------------------

@pytest.mark.parametrize("argv, code, needle", [
    (["simplify", "{src}", "{d}/o.obj", "--ratio", "1.5"], 2, "--ratio must lie in (0, 1]"),
    (["simplify", "{src}", "{d}/o.obj", "--faces", "-2"], 2, "--faces must be a non-negative"),
    (["simplify", "{src}", "{d}/o.obj", "--ratio", "0.5", "--min-quality", "2"], 2,
     "--min-quality must lie in [0, 1)"),
    (["simplify", "{src}", "{d}/o.obj", "--ratio", "nan"], 2, "--ratio"),
    (["simplify", "{src}", "{d}/o.obj", "--ratio", "0.5", "--max-normal-deviation", "0"], 2,
     "--max-normal-deviation"),
    (["simplify", "{src}", "{d}/o.xyz", "--ratio", "0.5"], 2, "o.xyz: unknown mesh format"),
    (["simplify", "{src}", "{d}/missing/o.obj", "--ratio", "0.5"], 1,
     "missing/o.obj: directory"),
    (["simplify", "{src}", "{d}", "--ratio", "0.5"], 1, "is a directory"),
    (["simplify", "{src}", "/proc/o.obj", "--ratio", "0.5"], 1, "/proc/o.obj"),
    (["remesh", "{src}", "{d}/o.obj", "--edge-length", "-1"], 2, "--edge-length"),
    (["remesh", "{src}", "{d}/o.obj", "--feature-angle", "200"], 2, "--feature-angle"),
    (["subdivide", "{src}", "{d}/o.stl", "--levels", "40"], 2, "--levels 40 would make"),
    (["subdivide", "{src}", "{d}/o.foo"], 2, "o.foo: unknown mesh format"),
    (["subdivide", "{src}", "{d}/o.obj", "--feature-angle", "500"], 2,
     "--feature-angle must lie in (0, 180)"),
    (["compare", "{src}", "--operation", "loop", "--feature-angle", "500"], 2,
     "--feature-angle must lie in (0, 180)"),
    (["convert", "{src}", "{d}/o"], 2, "unknown mesh format"),
])
def test_class9_output_and_options_checked_before_work(tmp_path, capsys, argv, code, needle):
    src = write(tmp_path, "in.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\n"
                                    "f 1 3 2\nf 1 2 4\nf 2 3 4\nf 3 1 4\n")
    argv = [a.format(src=src, d=tmp_path) for a in argv]
    got, out, err = run(argv, capsys)
    assert got == code, err
    assert needle in err and "internal error" not in err and ".tmp" not in err
    only_expected_files(tmp_path, ["in.obj"])


def test_class9_temp_file_name_never_shown(tmp_path):
    with pytest.raises(mk.MeshIOError) as exc:
        mk.write(shapes.tetrahedron(), "/proc/x.obj")
    assert str(exc.value).startswith("/proc/x.obj:") and ".tmp" not in str(exc.value)


def test_class9_shortest_round_trip_float_text(tmp_path):
    m = mk.Mesh.from_faces([[0.006242, 0.1, 1 / 3], [1.0, 0, 0], [0, 1e-300, 2.5e200]],
                           [[0, 1, 2]])
    m.corner_data["uv"] = np.array([[0.1, 0.7]] * m.n_halfedge_slots)
    for name, opts in (("a.obj", {}), ("a.off", {}), ("a.ply", {"binary": False}),
                       ("a.stl", {"binary": False})):
        p = mk.write(m, tmp_path / name, **opts)
        text = open(p).read()
        assert "0.006242 " in text and "0.00624200000000000015" not in text
        assert repr(1 / 3) in text and "2.5e+200" in text
        back = mk.read(p)
        np.testing.assert_array_equal(np.sort(back.positions, axis=0),
                                      np.sort(m.positions, axis=0))
    assert "vt 0.1 0.7" in open(tmp_path / "a.obj").read()


def test_class9_convert_reports_the_triangles_it_writes(tmp_path, capsys):
    src = write(tmp_path, "cube.obj", open(mk.write(shapes.cube(), tmp_path / "c.obj")).read())
    code, out, err = run(["convert", src, tmp_path / "cube.stl"], capsys)
    assert code == 0, err
    back = mk.read(tmp_path / "cube.stl")
    assert f"{back.n_faces} triangles" in out and back.n_faces == 12
    assert f"{back.n_vertices} vertices" in out


def test_class9_reader_errors_from_from_faces_name_the_file(tmp_path):
    src = write(tmp_path, "nan.stl", b"solid x\nfacet normal 0 0 1\nouter loop\nvertex nan 0 0\n"
                                     b"vertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid\n")
    with pytest.raises(mk.MeshIOError, match=f"^{src}: vertex"):
        mk.read(src)


# -- review fixes ---------------------------------------------------------------------------------

@pytest.mark.parametrize("scheme", ["loop", "catmull-clark"])
def test_subdivision_size_refused_by_the_library(tmp_path, scheme):
    from meshkit.batch import _compute

    m = shapes.icosphere(1)
    with pytest.raises(mk.InvalidInputError, match="levels 40 would make about"):
        mk.subdivide(m, scheme, 40)
    with pytest.raises(mk.InvalidInputError, match="levels 40 would make about"):
        mk.crossval.compare(m, scheme, against=[], levels=40)
    src = mk.write(m, tmp_path / "in.obj")
    task = {"operation": "subdivide", "options": {"scheme": scheme, "levels": 40}}
    with pytest.raises(mk.InvalidInputError, match="levels 40"):
        _compute(task, str(src), str(tmp_path / "out.obj"))
    assert not (tmp_path / "out.obj").exists()
    # Catmull-Clark's first level counts corners: 80 triangles -> 240 quads, then x4
    assert mk.subdivision.predicted_faces(m, "catmull-clark", 2) == 240 * 4
    assert mk.subdivision.predicted_faces(m, "loop", 2) == 80 * 16


@pytest.mark.parametrize("extra", [["--ratio", "0.5"],
                                   ["--ratio", "0.5", "--against", "fast-simplification"],
                                   ["--operation", "loop"], ["--operation", "catmull-clark"],
                                   ["--operation", "remesh"]])
def test_compare_refuses_a_mesh_without_faces(tmp_path, capsys, extra):
    src = write(tmp_path, "pts.obj", PTS)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        code, out, err = run(["compare", src] + extra, capsys)
    assert code == 1, err
    assert err.count("\n") == 1 and "no faces" in err and "internal error" not in err


def test_compare_at_extreme_scale():
    pytest.importorskip("pymeshlab")
    m = shapes.icosphere(2)
    ref = mk.crossval.compare(m, "remesh", against="pymeshlab", samples=2000)
    big = m.copy()
    big.positions = m.positions * 1e200
    c = mk.crossval.compare(big, "remesh", against="pymeshlab", samples=2000)
    assert c.params["edge_length"] == pytest.approx(ref.params["edge_length"] * 1e200,
                                                    rel=1e-6)
    for r, r0 in zip(c.rows, ref.rows):
        assert np.isfinite(r.min_angle) and r.min_angle == pytest.approx(r0.min_angle, abs=1)
        assert r.extra["edge/target"] == pytest.approx(r0.extra["edge/target"], abs=0.02)
    loop = mk.crossval.compare(big, "loop", against="pymeshlab", samples=2000)
    assert np.isfinite(loop.rows[1].extra["max dev"]) and loop.rows[1].extra["max dev"] < 1e-12


def test_nan_written_in_place_never_leaves_a_mesh():
    m = shapes.tetrahedron()
    m.positions[0] = np.nan
    exporters = [m.to_faces, lambda: mk.interop.to_arrays(m)]
    for module, fn in (("trimesh", "to_trimesh"), ("pyvista", "to_pyvista"),
                       ("pymeshlab", "to_pymeshlab")):
        try:
            __import__(module)
        except ImportError:
            continue
        exporters.append(lambda fn=fn: getattr(mk.interop, fn)(m))
    assert len(exporters) >= 3
    for export in exporters:
        with pytest.raises(mk.InvalidInputError, match="vertex 0 has a non-finite position"):
            export()


def test_hausdorff_shapes_and_unused_vertices():
    cube = shapes.cube()
    v, quads = cube.to_faces()
    vt, tris = cube.triangulate().to_faces()
    assert hausdorff((vt, tris), (vt, tris), samples=500)[0] < 1e-12
    with pytest.raises(mk.InvalidInputError, match=r"faces must be \(m, 3\)"):
        hausdorff((v, quads), (vt, tris))
    with pytest.raises(mk.InvalidInputError, match=r"vertices must be \(n, 3\)"):
        hausdorff((np.zeros((3, 2)), [[0, 1, 2]]), (vt, tris))
    # one triangle plus an isolated vertex, against itself: 0 (the isolated vertex is no surface)
    va = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [5, 5, 5]], float)
    assert max(hausdorff((va, [[0, 1, 2]]), (va, [[0, 1, 2]]), samples=500)) < 1e-12


def test_convert_to_stl_reports_what_it_writes(tmp_path, capsys):
    src = write(tmp_path, "pts.obj", PTS)
    code, out, err = run(["convert", src, tmp_path / "x.stl"], capsys)
    assert code == 1 and err.count("\n") == 1 and "no faces" in err
    only_expected_files(tmp_path, ["pts.obj"])
    src = write(tmp_path, "tri.obj", PTS + "v 5 5 5\nf 1 2 3\n")     # plus an isolated vertex
    code, out, err = run(["convert", src, tmp_path / "x.stl"], capsys)
    assert code == 0, err
    back = mk.read(tmp_path / "x.stl")
    assert back.n_vertices == 3 and "3 vertices, 1 faces" in out


def test_remesh_summary_without_interior_vertices(tmp_path, capsys):
    src = write(tmp_path, "tri.obj", PTS + "f 1 2 3\n")
    code, out, err = run(["remesh", src, tmp_path / "o.obj", "--edge-length", "10"], capsys)
    assert code == 0, err
    assert "valence 6: n/a" in out and "nan" not in out
    _, rep = mk.remesh(mk.read(src), edge_length=10, return_report=True)
    assert "valence 6: n/a" in str(rep)
