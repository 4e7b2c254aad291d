"""meshkit.shapes: every shape validates and has its closed-form topology and geometry."""

import numpy as np
import pytest

from meshkit import geometry, shapes


@pytest.mark.parametrize("make, V, F, genus, loops", [
    (shapes.tetrahedron, 4, 4, 0, 0),
    (shapes.cube, 8, 6, 0, 0),
    (lambda: shapes.cube(triangles=True), 8, 12, 0, 0),
    (shapes.icosahedron, 12, 20, 0, 0),
    (lambda: shapes.icosphere(3), 642, 1280, 0, 0),
    (lambda: shapes.uv_sphere(6, 8), 2 + 5 * 8, 2 * 8 + 2 * 4 * 8, 0, 0),
    (lambda: shapes.uv_sphere(6, 8, quads=True), 2 + 5 * 8, 2 * 8 + 4 * 8, 0, 0),
    (lambda: shapes.torus(n_major=10, n_minor=6), 60, 120, 1, 0),
    (lambda: shapes.torus(n_major=10, n_minor=6, quads=True), 60, 60, 1, 0),
    (lambda: shapes.grid(4, 3), 20, 24, 0, 1),
    (lambda: shapes.grid(4, 3, quads=True), 20, 12, 0, 1),
])
def test_shape_topology(make, V, F, genus, loops):
    m = make().validate()
    t = m.topology()
    assert (t.n_vertices, t.n_faces, t.genus, t.n_boundary_loops) == (V, F, genus, loops)
    assert t.n_components == 1


def test_icosphere_is_on_the_sphere_with_valences_5_and_6():
    m = shapes.icosphere(3, radius=2.0)
    assert np.allclose(np.linalg.norm(m.positions, axis=1), 2.0)
    vals, counts = np.unique(m.valence(), return_counts=True)
    assert dict(zip(vals.tolist(), counts.tolist())) == {5: 12, 6: 630}


def test_torus_quads_are_all_valence_4():
    m = shapes.torus(n_major=128, n_minor=64, quads=True)
    assert (m.valence() == 4).all()
    vol = (geometry.face_area_vectors(m) * geometry.face_centroids(m)).sum() / 3
    assert vol == pytest.approx(2 * np.pi ** 2 * 1.0 * 0.3 ** 2, rel=5e-3)  # O(h^2) error


def test_grid_area():
    m = shapes.grid(5, 7, size=(2.0, 3.0))
    assert geometry.face_areas(m).sum() == pytest.approx(6.0)
    assert np.allclose(geometry.face_normals(m), [0, 0, 1])
