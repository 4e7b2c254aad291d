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


# ---------------------------------------------------------------------------------------------
# inspection helpers and viz.view (what `meshkit view` draws)
# ---------------------------------------------------------------------------------------------

import meshkit as mk  # noqa: E402
from meshkit import geometry  # noqa: E402
from meshkit.errors import InvalidInputError  # noqa: E402

from .conftest import BUNDLED  # noqa: E402


def _png(path):
    mi = pytest.importorskip("matplotlib.image")
    return np.asarray(mi.imread(str(path)))[..., :3]


def test_highlights_boundary_crease_non_manifold():
    grid = mk.read(BUNDLED / "grid_open.obj")
    h = viz.highlights(grid)
    assert set(h) == {"boundary"} and len(h["boundary"]) == 20      # data/README.md
    cube = mk.read(BUNDLED / "cube_creases.obj")
    h = viz.highlights(cube)
    assert set(h) == {"crease"} and len(h["crease"]) == 5           # 4 top edges + 1 vertical
    # three triangles on one edge: the reader cuts the edge open; all three copies are marked
    v = [[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1]]
    fin = mk.Mesh.from_faces(v, [[0, 1, 2], [1, 0, 3], [0, 1, 4]], repair=True)
    edges, verts = viz.highlights(fin)["non-manifold"]
    ev = fin.build_info.vertex_origin[fin.edge_vertices()[edges]]
    assert len(edges) == 3 and all(sorted(p) == [0, 1] for p in ev.tolist())
    # a bow tie: the shared vertex is split, both copies are marked
    tie = mk.Mesh.from_faces([[0, 0, 0], [1, 0, 0], [0, 1, 0], [-1, 0, 0], [0, -1, 0]],
                             [[0, 1, 2], [0, 3, 4]], repair=True)
    edges, verts = viz.highlights(tie)["non-manifold"]
    assert len(edges) == 0 and sorted(tie.build_info.vertex_origin[verts]) == [0, 0]
    assert "non-manifold" not in viz.highlights(shapes.icosphere(1))


def test_scalar_fields_against_closed_forms():
    sphere = shapes.icosphere(3)                      # unit sphere
    k = viz.scalar_field(sphere, "curvature")
    area3 = np.bincount(sphere.he_tail[sphere.face_loops()[2]],
                        np.repeat(geometry.face_areas(sphere) / 3, 3), sphere.n_vertices)
    assert np.sum(k * area3) == pytest.approx(4 * np.pi)          # Gauss-Bonnet, chi = 2
    assert np.median(k) == pytest.approx(1.0, rel=0.05)           # 1 / r^2
    val = viz.scalar_field(sphere, "valence")
    assert val.sum() == 2 * sphere.n_edges
    assert np.nanmin(viz.scalar_field(sphere, "min-angle")) > 40
    big = sphere.copy()
    big.positions = 1.1 * sphere.positions
    d = viz.scalar_field(big, "distance", sphere)
    assert np.allclose(d, 0.1, atol=1e-12)                        # vertices to vertices
    d = viz.scalar_field(sphere, "distance", big)                 # to chords: <= 0.1
    assert d.max() <= 0.1 + 1e-12 and d.min() > 0.09
    grid = mk.read(BUNDLED / "grid_open.obj")
    assert np.isnan(viz.scalar_field(grid, "curvature")[grid.is_boundary_vertex()]).all()
    m = shapes.cube()
    m.face_data["w"] = np.arange(6.0)
    m.vertex_data["vec"] = np.ones((8, 3))
    assert np.array_equal(viz.scalar_field(m, "w"), np.arange(6.0))
    assert np.allclose(viz.scalar_field(m, "vec"), np.sqrt(3))
    with pytest.raises(InvalidInputError, match="valence"):
        viz.scalar_field(m, "nope")
    with pytest.raises(InvalidInputError):
        viz.scalar_field(m, "distance")


def test_view_centre_pixel_has_the_mesh_colour(tmp_path):
    square = shapes.grid(4, 4)                        # flat, facing +z, seen from +z
    for color, rgb in (("#ff0000", (1, 0, 0)), ("#0000ff", (0, 0, 1)),
                       ("lightsteelblue", (176 / 255, 196 / 255, 222 / 255))):
        path = viz.view(square, tmp_path / "c.png", color=color, camera="xy",
                        window_size=(200, 150), highlight=False)
        centre = _png(path)[75, 100]
        assert 0.5 < centre.max() <= 1.0              # lit, not background white or black
        # same chromaticity as the colour: lighting scales the brightness, not the hue
        rgb = np.asarray(rgb)
        assert np.allclose(centre / centre.sum(), rgb / rgb.sum(), atol=0.02), (color, centre)


def test_view_highlighting_changes_the_image(tmp_path):
    grid = mk.read(BUNDLED / "grid_open.obj")
    on = _png(viz.view(grid, tmp_path / "on.png", window_size=(300, 200)))
    off = _png(viz.view(grid, tmp_path / "off.png", window_size=(300, 200), highlight=False))
    assert on.shape == off.shape and not np.array_equal(on, off)
    crimson = (on[..., 0] > 0.6) & (on[..., 1] < 0.25) & (on[..., 2] < 0.35)
    assert crimson.sum() > 50                         # boundary drawn in crimson
    assert ((off[..., 0] > 0.6) & (off[..., 1] < 0.25) & (off[..., 2] < 0.35)).sum() == 0
    # several meshes side by side, coloured by a shared field
    two = viz.view([grid, grid.triangulate()], tmp_path / "two.png", scalars="area",
                   window_size=(400, 200))
    assert _png(two).shape == (200, 400, 3)


def test_to_pyvista_is_interops_seams_split_and_vertex_scalars_follow(tmp_path):
    """viz draws interop.to_pyvista's PolyData (points split at UV seams); per-vertex scalars
    reach every split point with their vertex's value."""
    import meshkit as mk
    from meshkit import interop

    from .conftest import BUNDLED

    m = mk.read(BUNDLED / "sphere_uv.obj")
    poly, ref = viz.to_pyvista(m), interop.to_pyvista(m)
    assert poly.n_points == ref.n_points > m.n_vertices            # seams split
    assert poly.active_texture_coordinates is not None
    src = np.asarray(poly.point_data[interop.SOURCE_VERTEX])
    assert np.allclose(poly.points, m.positions[~m.v_dead][src])
    s = viz.scalar_field(m, "valence")
    assert np.array_equal(viz._point_values(poly, m, s), s[~m.v_dead][src])
    p = viz.screenshot(m, tmp_path / "v.png", window_size=(160, 120), scalars=s)
    assert open(p, "rb").read()[:4] == b"\x89PNG"


def test_screenshot_view_angle(tmp_path):
    """view_angle sets the vertical field of view: a unit sphere seen from distance 8 at 20
    degrees fills about (tan 15 / tan 10)^2 = 2.3 times the pixels it fills at the default 30."""
    pytest.importorskip("pyvista")
    m = shapes.icosphere(3)
    cam = [(0, 0, 8), (0, 0, 0), (0, 1, 0)]
    fg = {}
    for angle in (None, 20):
        p = viz.screenshot(m, tmp_path / f"{angle}.png", window_size=(200, 200), camera=cam,
                           view_angle=angle, show_edges=False)
        img = _png(p)
        fg[angle] = (np.abs(img - img[0, 0]).sum(axis=-1) > 0.05).mean()
    ratio = (np.tan(np.radians(15)) / np.tan(np.radians(10))) ** 2
    assert fg[20] / fg[None] == pytest.approx(ratio, rel=0.1)
    with pytest.raises(InvalidInputError, match="view_angle"):
        viz.screenshot(m, tmp_path / "x.png", view_angle=180)
