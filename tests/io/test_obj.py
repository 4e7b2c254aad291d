"""OBJ reading and writing: polygons, corner UVs, normals, crease tags, malformed files."""

import numpy as np
import pytest

import meshkit as mk
from meshkit import shapes

from ..conftest import face_set, shared_file


def write_text(tmp_path, text, name="m.obj"):
    p = tmp_path / name
    p.write_text(text)
    return p


def test_polygons_uvs_and_negative_indices(tmp_path):
    text = """# a quad and a triangle, the triangle with relative indices
v 0 0 0
v 1 0 0
v 1 1 0
v 0 1 0
vt 0 0
vt 1 0
vt 1 1
vt 0 1
f 1/1 2/2 3/3 4/4
v 2 0.5 0
vt 0.5 0.5
f -4/1 -1/-1 -3/3
"""
    m = mk.read(write_text(tmp_path, text)).validate()
    assert m.topology().face_degrees == {3: 1, 4: 1}
    _, f = m.to_faces()
    assert [list(x) for x in f] == [[0, 1, 2, 3], [1, 4, 2]]
    _, offsets, hes = m.face_loops()
    uv = m.corner_data["uv"][hes]
    assert np.allclose(uv, [[0, 0], [1, 0], [1, 1], [0, 1], [0, 0], [0.5, 0.5], [1, 1]])


def test_seams_survive_a_round_trip(tmp_path):
    src = shared_file("keenan/spot_triangulated.obj")
    m = mk.read(src)
    assert "uv" in m.corner_data
    out = tmp_path / "spot.obj"
    mk.write(m, out)
    r = mk.read(out).validate()
    assert np.array_equal(r.positions, m.positions)
    assert face_set(*r.to_faces()) == face_set(*m.to_faces())
    _, _, h1 = m.face_loops()
    _, _, h2 = r.face_loops()
    assert np.array_equal(m.corner_data["uv"][h1], r.corner_data["uv"][h2])
    # seam edges: the two faces of an edge see different UVs at a shared vertex
    assert _seam_edges(m) == _seam_edges(r) == 288


def _seam_edges(m):
    uv = m.corner_data["uv"]
    n = 0
    for e in range(m.n_edges):
        h, t = 2 * e, 2 * e + 1
        # corner of h's tail in h's face vs corner of the same vertex in t's face (next(t))
        a = uv[h]
        b = uv[m.he_next[t]]
        c = uv[m.he_next[h]]
        d = uv[t]
        if not (np.allclose(a, b) and np.allclose(c, d)):
            n += 1
    return n


def test_read_matches_trimesh_positions(tmp_path):
    import trimesh

    p = shared_file("scans/armadillo.obj")
    m = mk.read(p)
    t = trimesh.load(p, process=False)
    v, f = m.to_faces()
    assert np.allclose(v, t.vertices) and np.array_equal(f, t.faces)


def test_crease_and_corner_tags_round_trip(tmp_path):
    m = shapes.cube()
    crease = np.zeros(m.n_edges)
    crease[[0, 3, 5]] = [2.5, np.inf, 0.75]
    m.edge_data["crease"] = crease
    corner = np.zeros(8)
    corner[6] = 3.0
    m.vertex_data["corner"] = corner
    out = tmp_path / "cube.obj"
    mk.write(m, out)
    text = out.read_text()
    assert "t crease 2/1/0" in text and "t corner 1/1/0 6 3" in text
    r = mk.read(out)
    assert np.array_equal(r.edge_data["crease"], np.minimum(crease, 10.0))  # inf written as 10
    assert np.array_equal(r.vertex_data["corner"], corner)


def test_opensubdiv_tags_on_golden_input():
    from ..conftest import GOLDEN, missing_shared

    p = GOLDEN / "cube_fractional" / "input.obj"
    if not p.exists():
        missing_shared("golden data not available")
    m = mk.read(p)
    n_tags = sum(1 for line in p.read_text().splitlines() if line.startswith("t crease"))
    assert np.count_nonzero(m.edge_data["crease"]) == n_tags
    assert np.count_nonzero(m.vertex_data["corner"]) == 1


def test_crease_chain_tag(tmp_path):
    text = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\nt crease 3/1/0 0 1 2 4.0\n"
    m = mk.read(write_text(tmp_path, text))
    e01, e12 = m.find_edge(0, 1), m.find_edge(1, 2)
    assert m.edge_data["crease"][e01] == m.edge_data["crease"][e12] == 4.0
    assert np.count_nonzero(m.edge_data["crease"]) == 2


@pytest.mark.parametrize("text, match", [
    ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n", r":4: vertex index 4 refers"),
    ("v 0 0 0\nv 1 0 x\nv 0 1 0\nf 1 2 3\n", r":2: vertex has a value that is not a number"),
    ("v 0 0 0\nv 1 0\nv 0 1 0\nf 1 2 3\n", r":2: vertex needs 3 numbers"),
    ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2\n", r":4: a face needs at least 3"),
    ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n", r":4: vertex index 0"),
    ("v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/a 2 3\n", r":5: texture coordinate index 'a'"),
    ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1/1 2/1 3/1\n", r":4: face refers to texture coordinates"),
    ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nt crease 2/1/0 0 7 1\n", r":5: tag refers to vertex 7"),
    ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nt crease 2/1/0 0\n", r":5: tag announces"),
    ("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3\nt crease 2/1/0 0 3 1\n",
     r":6: crease tag on \(0, 3\), which is not an edge"),
    ("# nothing\n", "no vertices"),
])
def test_malformed_obj_names_the_line(tmp_path, text, match):
    with pytest.raises(mk.MeshIOError, match=match):
        mk.read(write_text(tmp_path, text))


def test_binary_garbage_is_refused(tmp_path):
    p = tmp_path / "x.obj"
    p.write_bytes(b"\x00\x01\x02v 1 2 3")
    with pytest.raises(mk.MeshIOError, match="binary data"):
        mk.read(p)


def test_normals_are_corner_data(tmp_path):
    m = mk.read(shared_file("uv/fuze.obj"))
    assert m.corner_data["normal"].shape == (m.n_halfedge_slots, 3)
    out = tmp_path / "fuze.obj"
    mk.write(m, out)
    r = mk.read(out)
    _, _, h = m.face_loops()
    assert np.allclose(r.corner_data["normal"][r.face_loops()[2]], m.corner_data["normal"][h])


@pytest.mark.parametrize("rel", ["keenan/spot_quadrangulated.obj", "keenan/spot_control_mesh.obj",
                                 "uv/fuze.obj", "scans/armadillo.obj", "pmp/suzanne.obj"])
def test_fast_and_careful_parsers_agree(rel):
    from meshkit.io import obj

    raw = shared_file(rel).read_bytes()
    fast = obj._parse_fast(raw)
    careful = obj._parse_careful(raw.decode("latin-1"), rel)
    assert fast is not None
    for key in ("positions", "corners", "face_start", "uv", "normal"):
        a, b = fast[key], careful[key]
        assert (a is None and b is None) or np.array_equal(a, b, equal_nan=True), key


def test_fast_parser_defers_on_relative_indices_and_mixed_styles():
    from meshkit.io import obj

    base = b"v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\n"
    assert obj._parse_fast(base + b"f -3 -2 -1\n") is None
    assert obj._parse_fast(base + b"f 1/1 2 3\n") is None
    assert obj._parse_fast(base + b"f 1/1/1 2 3/1\n") is None
    ok = obj._parse_fast(base + b"f 1 2 3\nt crease 2/1/0 0 1 2.5\n")
    assert ok is not None and ok["creases"] == [(6, 0, 1, 2.5)]
