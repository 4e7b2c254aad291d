"""STL: binary and ASCII, welding of coincident corners."""

import numpy as np
import pytest

import meshkit as mk
from meshkit import shapes

from ..conftest import face_set, shared_file


def test_pmp_icosahedron_binary_and_ascii_agree():
    a = mk.read(shared_file("pmp/icosahedron_ascii.stl")).validate()
    b = mk.read(shared_file("pmp/icosahedron_binary.stl")).validate()
    assert a.n_vertices == b.n_vertices == 12 and a.topology().is_closed
    assert np.allclose(a.positions, b.positions, atol=1e-6)


@pytest.mark.parametrize("binary", [True, False])
def test_round_trip_welds(tmp_path, binary):
    m = shapes.icosphere(2)
    m.positions[:] = m.positions.astype(np.float32)
    out = tmp_path / "s.stl"
    mk.write(m, out, binary=binary)
    r = mk.read(out).validate()
    assert r.n_vertices == m.n_vertices and r.topology().genus == 0
    # same triangles up to vertex renumbering: compare by coordinates
    key = lambda mesh: {tuple(sorted(map(tuple, np.round(mesh.positions[f], 6))))  # noqa: E731
                        for f in mesh.to_faces()[1]}
    assert key(r) == key(m)


def test_quads_are_triangulated(tmp_path):
    out = tmp_path / "c.stl"
    mk.write(shapes.cube(), out)
    assert mk.read(out).n_faces == 12


def test_not_an_stl(tmp_path):
    p = tmp_path / "x.stl"
    p.write_bytes(b"hello")
    with pytest.raises(mk.MeshIOError, match="neither a binary STL"):
        mk.read(p)
