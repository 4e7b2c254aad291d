"""PLY through plyfile: ASCII/binary, polygons, UVs, triangle strips."""

import numpy as np
import pytest

import meshkit as mk
from meshkit import shapes

from ..conftest import face_set, shared_file


@pytest.mark.parametrize("binary", [False, True])
def test_round_trip_with_uvs(tmp_path, binary):
    m = shapes.grid(3, 2, quads=True)
    _, offsets, hes = m.face_loops()
    uv = np.zeros((m.n_halfedge_slots, 2))
    uv[hes] = np.random.default_rng(0).random((len(hes), 2))
    m.corner_data["uv"] = uv
    out = tmp_path / "g.ply"
    mk.write(m, out, binary=binary)
    r = mk.read(out).validate()
    assert np.array_equal(r.positions, m.positions)
    assert face_set(*r.to_faces()) == face_set(*m.to_faces())
    assert np.array_equal(r.corner_data["uv"][r.face_loops()[2]], uv[hes])


def test_binary_and_ascii_real_files_match_trimesh():
    import trimesh

    for rel in ("defective/cube_with_fold.ply", "bunny/bun_zipper.ply"):
        p = shared_file(rel)
        m = mk.read(p)
        t = trimesh.load(p, process=False)
        v, f = m.to_faces()
        assert np.allclose(v, t.vertices) and np.array_equal(f, t.faces)


def test_tristrips_become_oriented_triangles(tmp_path):
    # a 2x1 strip of a grid: 0 1 2 3 4 5 with positions on two rows
    v = np.array([[0, 0, 0], [0, 1, 0], [1, 0, 0], [1, 1, 0], [2, 0, 0], [2, 1, 0]], float)
    text = ("ply\nformat ascii 1.0\nelement vertex 6\nproperty float x\nproperty float y\n"
            "property float z\nelement tristrips 1\nproperty list int int vertex_indices\n"
            "end_header\n" + "\n".join(" ".join(map(str, r)) for r in v) + "\n"
            "8 0 1 2 3 -1 2 3 4\n")
    p = tmp_path / "strip.ply"
    p.write_text(text)
    m = mk.read(p).validate()
    assert m.n_faces == 3
    from meshkit import geometry

    n = geometry.face_normals(m)
    assert np.allclose(np.abs(n[:, 2]), 1) and len(set(np.sign(n[:, 2]))) == 1


def test_point_cloud_is_refused(tmp_path):
    p = tmp_path / "pc.ply"
    p.write_text("ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
                 "property float z\nend_header\n0 0 0\n")
    with pytest.raises(mk.MeshIOError, match="point cloud"):
        mk.read(p)


def test_garbage_is_refused(tmp_path):
    p = tmp_path / "bad.ply"
    p.write_text("ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nend_header\n1\n")
    with pytest.raises(mk.MeshIOError):
        mk.read(p)
