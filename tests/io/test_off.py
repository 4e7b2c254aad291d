"""OFF: ASCII variants, binary (both byte orders), polygons, malformed files."""

import numpy as np
import pytest

import meshkit as mk
from meshkit import shapes

from ..conftest import face_set, shared_file


@pytest.mark.parametrize("binary", [False, True])
def test_round_trip_polygons(tmp_path, binary):
    m = shapes.uv_sphere(6, 8, quads=True)
    m.positions[:] = np.round(m.positions * 64) / 64  # float32-exact for binary OFF
    out = tmp_path / "s.off"
    mk.write(m, out, binary=binary)
    r = mk.read(out).validate()
    assert np.array_equal(r.positions, m.positions)
    assert face_set(*r.to_faces()) == face_set(*m.to_faces())


def test_binary_little_endian_from_pmp_equals_ascii():
    a = mk.read(shared_file("pmp/fairing-cross_ascii.off"))
    b = mk.read(shared_file("pmp/fairing-cross.off"))
    assert np.allclose(a.positions, b.positions, atol=1e-6)
    assert face_set(*a.to_faces()) == face_set(*b.to_faces())


def test_comments_before_header_and_noff():
    m = mk.read(shared_file("defective/cgal/nm_edges_simple.off"))
    assert m.n_faces == 8 and m.n_vertices == 12


def test_against_trimesh():
    import trimesh

    p = shared_file("boundary/camelhead.off")
    m = mk.read(p)
    t = trimesh.load(p, process=False)
    v, f = m.to_faces()
    assert np.allclose(v, t.vertices) and np.array_equal(f, t.faces)


@pytest.mark.parametrize("text, match", [
    ("PFF\n3 1 0\n", "not an OFF file"),
    ("OFF\n3 1\n0 0 0\n1 0 0\n", "announces 3 vertices"),
    ("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n", "announces 1 faces"),
    ("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1\n3 0 1 2\n", ":5: vertex needs 3 numbers"),
    ("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1\n", ":6: face must be"),
    ("OFF\nx y z\n", ":2: expected 'n_vertices n_faces"),
])
def test_malformed(tmp_path, text, match):
    p = tmp_path / "bad.off"
    p.write_text(text)
    with pytest.raises(mk.MeshIOError, match=match):
        mk.read(p)


def test_truncated_binary(tmp_path):
    p = tmp_path / "t.off"
    mk.write(shapes.cube(), p, binary=True)
    p.write_bytes(p.read_bytes()[:-9])
    with pytest.raises(mk.MeshIOError, match="binary OFF"):
        mk.read(p)
