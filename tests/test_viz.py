"""meshkit.viz: PyVista conversion and off-screen screenshots."""

import numpy as np
import pytest

from meshkit import shapes, viz


def test_to_pyvista_counts_and_data():
    m = shapes.uv_sphere(6, 8, quads=True)
    m.face_data["id"] = np.arange(m.n_faces)
    poly = viz.to_pyvista(m)
    assert poly.n_points == m.n_vertices and poly.n_cells == m.n_faces
    assert np.array_equal(poly.cell_data["id"], np.arange(m.n_faces))
    assert poly.area == pytest.approx(float(np.nansum(__import__("meshkit").geometry.face_areas(m))))


def test_screenshot_and_compare_write_pngs(tmp_path):
    m = shapes.icosphere(2)
    p = viz.screenshot(m, tmp_path / "a.png", window_size=(200, 150),
                       highlight_edges=[0, 1], highlight_vertices=[3])
    data = open(p, "rb").read()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 1000
    q = viz.compare(m, shapes.cube(), tmp_path / "b.png", window_size=(300, 150))
    assert open(q, "rb").read()[:4] == b"\x89PNG"
    assert sorted(x.name for x in tmp_path.iterdir()) == ["a.png", "b.png"]
