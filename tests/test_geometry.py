"""meshkit.geometry against closed forms and against trimesh."""

import numpy as np
import pytest

import meshkit as mk
from meshkit import geometry, shapes

from .conftest import shared_file


def test_cube_faces():
    m = shapes.cube(2.0)
    assert np.allclose(geometry.face_areas(m), 4.0)
    n = geometry.face_normals(m)
    c = geometry.face_centroids(m)
    # each normal is the axis direction of its face centre (outward)
    assert np.allclose(n, c / np.linalg.norm(c, axis=1, keepdims=True))
    assert np.allclose(geometry.edge_lengths(m), 2.0)
    assert np.allclose(np.degrees(geometry.corner_angles(m)[m.he_face >= 0]), 90.0)


def test_polygon_newell_area_is_translation_invariant():
    ang = np.linspace(0, 2 * np.pi, 7)[:-1]
    hexagon = np.c_[np.cos(ang), np.sin(ang), np.zeros(6)]
    m = mk.Mesh.from_faces(hexagon + 1e6, [list(range(6))])
    assert geometry.face_areas(m)[0] == pytest.approx(1.5 * np.sqrt(3), rel=1e-9)
    assert np.allclose(geometry.face_normals(m)[0], [0, 0, 1])


def test_regular_tetrahedron():
    m = shapes.tetrahedron(2.0)
    edge = 2.0 * np.sqrt(2)
    assert np.allclose(geometry.edge_lengths(m), edge)
    assert np.allclose(geometry.face_areas(m), np.sqrt(3) / 4 * edge ** 2)
    min_angle, aspect = geometry.triangle_quality(m)
    assert np.allclose(min_angle, 60.0) and np.allclose(aspect, 1.0)


def test_sphere_area_and_normals_converge():
    m = shapes.icosphere(5)
    area = geometry.face_areas(m).sum()
    assert area == pytest.approx(4 * np.pi, rel=2e-3)
    n = geometry.vertex_normals(m)
    assert np.abs(np.einsum("ij,ij->i", n, m.positions) - 1).max() < 1e-3


def test_signed_volume_of_closed_shapes(closed_mesh):
    a = geometry.face_area_vectors(closed_mesh)
    c = geometry.face_centroids(closed_mesh)
    assert (a * c).sum() / 3 > 0  # outward orientation


def test_right_triangle_quality():
    m = mk.Mesh.from_faces([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]])
    min_angle, aspect = geometry.triangle_quality(m)
    assert min_angle[0] == pytest.approx(45.0)
    # R = sqrt(2)/2, r = (2 - sqrt 2)/2  ->  R / 2r
    assert aspect[0] == pytest.approx((np.sqrt(2) / 2) / (2 - np.sqrt(2)))
    deg = mk.Mesh.from_faces([[0, 0, 0], [1, 0, 0], [2, 0, 0]], [[0, 1, 2]])
    assert np.isinf(geometry.triangle_quality(deg)[1][0])


def test_against_trimesh():
    import trimesh

    m = mk.read(shared_file("bunny/bunny_closed_small.off"))
    v, f = m.to_faces()
    t = trimesh.Trimesh(v, f, process=False)
    assert np.allclose(geometry.face_areas(m), t.area_faces, rtol=1e-10, atol=1e-18)
    assert np.allclose(geometry.face_normals(m), t.face_normals, atol=1e-10)
    assert np.allclose(np.sort(geometry.edge_lengths(m)),
                       np.sort(t.edges_unique_length), rtol=1e-12)
    ang = geometry.corner_angles(m)
    _, _, hes = m.face_loops()
    assert np.allclose(ang[hes].reshape(-1, 3), t.face_angles, atol=1e-10)
    assert geometry.bounding_box(m) == pytest.approx(t.bounds)


def test_dead_slots_are_nan():
    m = shapes.icosphere(1)
    m._f_dead[0] = True  # geometry only reads face loops of live faces
    m._counts[5] -= 1
    m._touch()
    assert np.isnan(geometry.face_areas(m)[0]) and np.isfinite(geometry.face_areas(m)[1:]).all()
