"""meshkit.interop: round trips through trimesh, PyVista, pymeshlab and libigl arrays.

Oracles: the input itself (positions, faces, corner UVs and attributes must come back exactly),
the target library's own view of the exported object (point counts after seam splitting, its
area), and libigl's doublearea on the exported arrays.
"""

import numpy as np
import pytest

import meshkit as mk
from meshkit import geometry, interop, shapes
from meshkit.errors import InvalidInputError

from .conftest import BUNDLED

trimesh = pytest.importorskip("trimesh")
pv = pytest.importorskip("pyvista")
pymeshlab = pytest.importorskip("pymeshlab")


def _uv_sphere():
    m = mk.read(BUNDLED / "sphere_uv.obj")
    m.vertex_data["height"] = m.positions[:, 2].copy()
    m.vertex_data["normal3"] = m.positions / np.linalg.norm(m.positions, axis=1)[:, None]
    m.face_data["id"] = np.arange(m.n_faces, dtype=np.float64)
    return m


def _corner_uv(m):
    return np.asarray(m.corner_data["uv"])[m.face_loops()[2]]


def _same(a, b, *, uv=True, vertex=(), face=(), uv_atol=0.0):
    va, fa = a.to_faces()
    vb, fb = b.to_faces()
    assert np.array_equal(va, vb)
    if isinstance(fa, list):
        assert len(fa) == len(fb) and all(np.array_equal(x, y) for x, y in zip(fa, fb))
    else:
        assert np.array_equal(fa, fb)
    if uv:
        assert np.allclose(_corner_uv(a), _corner_uv(b), rtol=0, atol=uv_atol)
    for k in vertex:
        assert np.allclose(a.vertex_data[k], b.vertex_data[k]), k
    for k in face:
        assert np.allclose(a.face_data[k], b.face_data[k]), k
    b.validate()


def _n_vertex_uv_pairs(m):
    tails = m.he_tail[m.face_loops()[2]]
    return len(np.unique(np.column_stack([tails, _corner_uv(m)]), axis=0))


def test_trimesh_round_trip_with_seams_and_attributes():
    m = _uv_sphere()
    tm = interop.to_trimesh(m)
    # trimesh holds one vertex per (vertex, uv) pair: the seam is split there
    assert len(tm.vertices) == _n_vertex_uv_pairs(m) > m.n_vertices
    assert tm.area == pytest.approx(float(geometry.face_areas(m).sum()), rel=1e-12)
    _same(m, interop.from_trimesh(tm), vertex=["height", "normal3"], face=["id"])
    # without the source-vertex attribute the seam is welded by position
    del tm.vertex_attributes[interop.SOURCE_VERTEX]
    _same(m, interop.from_trimesh(tm), vertex=["height"], face=["id"])


def test_trimesh_triangulates_polygons_and_reads_foreign_meshes():
    quads = shapes.torus(1.0, 0.3, 12, 8, quads=True)
    tm = interop.to_trimesh(quads)
    assert len(tm.faces) == 2 * quads.n_faces and tm.is_watertight
    back = interop.from_trimesh(tm)
    _same(quads.triangulate(), back, uv=False)
    box = trimesh.creation.box()
    m = interop.from_trimesh(box)
    assert m.n_vertices == 8 and m.n_faces == 12 and m.topology().genus == 0
    with pytest.raises(InvalidInputError):
        interop.from_trimesh(trimesh.Scene([box]))


def test_pyvista_round_trip_keeps_polygons_uvs_and_data():
    m = _uv_sphere()
    poly = interop.to_pyvista(m)
    assert poly.n_points == _n_vertex_uv_pairs(m) and poly.n_cells == m.n_faces
    tc = np.asarray(poly.active_texture_coordinates)
    assert np.array_equal(tc[np.asarray(poly.regular_faces)].reshape(-1, 2), _corner_uv(m))
    _same(m, interop.from_pyvista(poly), vertex=["height", "normal3"], face=["id"])
    # mixed polygons, no UVs
    v = [[0, 0, 0], [1, 0, 0], [2, 0, 0], [0, 1, 0], [1, 1, 0], [2, 1.5, 0], [1.5, 2, 0]]
    mixed = mk.Mesh.from_faces(v, [[0, 1, 4, 3], [1, 2, 5, 6, 4]])
    mixed.face_data["k"] = np.array([4.0, 5.0])
    poly = interop.to_pyvista(mixed)
    assert [len(f) for f in poly.irregular_faces] == [4, 5]
    _same(mixed, interop.from_pyvista(poly), uv=False, face=["k"])


def test_pyvista_foreign_datasets():
    sphere = pv.Sphere(theta_resolution=16, phi_resolution=10)
    m = interop.from_pyvista(sphere)
    assert m.n_faces == sphere.n_cells and m.topology().is_closed
    assert float(geometry.face_areas(m).sum()) == pytest.approx(sphere.area, rel=1e-9)
    # texture coordinates of a plane become corner UVs equal to the point UVs
    plane = pv.Plane(i_resolution=3, j_resolution=2)
    m = interop.from_pyvista(plane)
    tc = np.asarray(plane.active_texture_coordinates)
    assert np.allclose(_corner_uv(m), tc[np.asarray(plane.regular_faces)].reshape(-1, 2))
    # an unstructured grid is reduced to its surface; strips are triangulated
    grid = pv.ImageData(dimensions=(3, 3, 3)).cast_to_unstructured_grid()
    box = interop.from_pyvista(grid)
    assert box.n_faces == 24 and box.topology().is_closed
    strip = pv.PolyData(np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0.0]]),
                        strips=np.array([4, 0, 1, 2, 3]))
    assert interop.from_pyvista(strip).n_faces == 2
    with pytest.raises(InvalidInputError):
        interop.from_pyvista(np.zeros((3, 3)))


def test_pymeshlab_round_trip_with_wedge_uvs_and_custom_attributes():
    m = _uv_sphere()
    m.vertex_data["quality"] = np.linspace(0, 1, m.n_vertices)
    pm = interop.to_pymeshlab(m)
    assert pm.vertex_number() == m.n_vertices and pm.face_number() == m.n_faces
    assert pm.has_wedge_tex_coord()
    ms = pymeshlab.MeshSet()
    ms.add_mesh(pm)
    area = ms.get_geometric_measures()["surface_area"]
    assert area == pytest.approx(float(geometry.face_areas(m).sum()), rel=1e-6)  # float32
    back = interop.from_pymeshlab(ms.current_mesh(), vertex_attributes=["height", "quality",
                                                                        "normal3"],
                                  face_attributes=["id"])
    # pymeshlab stores texture coordinates in single precision
    _same(m, back, vertex=["height", "quality", "normal3"], face=["id"], uv_atol=1e-7)
    with pytest.raises(InvalidInputError):
        interop.from_pymeshlab(pm, vertex_attributes=["nope"])


def test_pymeshlab_result_comes_back_as_a_valid_mesh():
    ms = pymeshlab.MeshSet()
    ms.add_mesh(interop.to_pymeshlab(shapes.icosphere(3)))
    ms.meshing_decimation_quadric_edge_collapse(targetfacenum=200)
    out = interop.from_pymeshlab(ms.current_mesh())
    assert out.n_faces == ms.current_mesh().face_number() and out.topology().genus == 0


def test_to_arrays_for_igl():
    igl = pytest.importorskip("igl")
    m = shapes.icosphere(2)
    V, F = interop.to_arrays(m)
    assert V.dtype == np.float64 and F.dtype == np.int64 and V.flags.c_contiguous
    assert np.allclose(igl.doublearea(V, F) / 2, geometry.face_areas(m))
    _same(m, mk.Mesh.from_faces(V, F), uv=False)
    quads = shapes.cube()
    with pytest.raises(InvalidInputError, match="triangulate"):
        interop.to_arrays(quads)
    V, F = interop.to_arrays(quads, triangulate=True)
    assert F.shape == (12, 3) and igl.doublearea(V, F).sum() / 2 == pytest.approx(
        float(geometry.face_areas(quads).sum()))


def test_dead_elements_are_not_exported():
    m = shapes.icosphere(2)
    assert m.can_collapse_edge(4)
    m.collapse_edge(4)
    assert not m.is_compact
    tm = interop.to_trimesh(m)
    assert len(tm.vertices) == m.n_vertices and len(tm.faces) == m.n_faces
    _same(m, interop.from_trimesh(tm), uv=False)
