"""PyVista conversion, plotting, off-screen screenshots and side-by-side comparison.

PyVista (extra ``meshkit[viz]``) is imported when a function here is first called; without
it they raise :class:`meshkit.MissingDependencyError`. Off-screen rendering works without a
display (``screenshot`` and ``compare(..., path=...)`` always render off-screen).
"""

import os

import numpy as np

from ._optional import require
from .errors import InvalidInputError

__all__ = ["to_pyvista", "plot", "screenshot", "compare"]


def to_pyvista(mesh, *, point_data=True, cell_data=True):
    """A ``pyvista.PolyData`` of the live elements (compact numbering).

    Vertex attributes with one value or one vector per vertex become point data and face
    attributes cell data (``position`` excluded).
    """
    pv = require("pyvista", "meshkit.viz")

    verts, faces = mesh.to_faces()
    if isinstance(faces, np.ndarray):
        sizes = np.full(len(faces), faces.shape[1] if len(faces) else 3)
        flat = faces.ravel()
    else:
        sizes = np.array([len(f) for f in faces])
        flat = np.concatenate(faces) if faces else np.zeros(0, int)
    offsets = np.concatenate([[0], np.cumsum(sizes)])
    cells = np.insert(flat, offsets[:-1], sizes) if len(sizes) else np.zeros(0, int)
    poly = pv.PolyData(verts, cells.astype(np.int64))
    if point_data:
        live = ~mesh.v_dead
        for name, arr in mesh.vertex_data.items():
            if name != "position" and arr.ndim <= 2:
                poly.point_data[name] = arr[live]
    if cell_data:
        face_ids, _, _ = mesh.face_loops()
        for name, arr in mesh.face_data.items():
            if arr.ndim <= 2:
                poly.cell_data[name] = arr[face_ids]
    return poly


def _edge_lines(mesh, edges):
    pv = require("pyvista", "meshkit.viz")

    edges = np.asarray(edges, dtype=np.int64)
    ev = mesh.edge_vertices()[edges]
    pts = np.concatenate([mesh.positions[ev[:, 0]], mesh.positions[ev[:, 1]]])
    n = len(edges)
    lines = np.column_stack([np.full(n, 2), np.arange(n), np.arange(n) + n]).ravel()
    return pv.PolyData(pts, lines=lines)


def _add(plotter, mesh, *, scalars=None, show_edges=True, color="lightsteelblue",
         highlight_edges=None, highlight_vertices=None, cmap="viridis", title=None):
    poly = to_pyvista(mesh)
    kwargs = dict(show_edges=show_edges, edge_color="black", line_width=1, smooth_shading=False)
    if scalars is not None:
        s = np.asarray(scalars)
        if len(s) == mesh.n_face_slots:
            face_ids, _, _ = mesh.face_loops()
            poly.cell_data["scalars"] = s[face_ids]
        elif len(s) == mesh.n_vertex_slots:
            poly.point_data["scalars"] = s[~mesh.v_dead]
        else:
            raise InvalidInputError("scalars must have one value per face or per vertex slot")
        plotter.add_mesh(poly, scalars="scalars", cmap=cmap, **kwargs)
    else:
        plotter.add_mesh(poly, color=color, **kwargs)
    if highlight_edges is not None and len(highlight_edges):
        plotter.add_mesh(_edge_lines(mesh, highlight_edges), color="crimson", line_width=5)
    if highlight_vertices is not None and len(highlight_vertices):
        plotter.add_points(mesh.positions[np.asarray(highlight_vertices)], color="orange",
                           point_size=14, render_points_as_spheres=True)
    if title:
        plotter.add_text(title, font_size=12)


def plot(mesh, *, off_screen=None, **options):
    """Show a mesh in an interactive PyVista window (or off-screen when there is no display).

    Options: ``scalars`` (per face or per vertex slot), ``show_edges``, ``color``,
    ``highlight_edges`` / ``highlight_vertices`` (indices drawn in red / orange), ``title``.
    Returns the ``pyvista.Plotter`` after showing it.
    """
    pv = require("pyvista", "meshkit.viz")

    p = pv.Plotter(off_screen=off_screen)
    _add(p, mesh, **options)
    p.show()
    return p


def _save(plotter, path, camera):
    path = os.fspath(path)
    directory = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(directory):
        raise InvalidInputError(f"{path}: directory {directory} does not exist")
    if camera is not None:
        plotter.camera_position = camera
    tmp = path + ".tmp.png"
    try:
        plotter.screenshot(tmp)
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)
        plotter.close()
    return path


def screenshot(mesh, path, *, window_size=(800, 600), camera=None, **options):
    """Render a mesh off-screen to a PNG file (written atomically). Options as :func:`plot`;
    ``camera`` is anything ``Plotter.camera_position`` accepts ("xy", "iso", or a triple)."""
    pv = require("pyvista", "meshkit.viz")

    p = pv.Plotter(off_screen=True, window_size=list(window_size))
    _add(p, mesh, **options)
    return _save(p, path, camera)


def compare(a, b, path=None, *, titles=("before", "after"), window_size=(1200, 550),
            camera=None, options_a=None, options_b=None):
    """Two meshes side by side with linked cameras; written to ``path`` (PNG, off-screen) if
    given, else shown interactively."""
    pv = require("pyvista", "meshkit.viz")

    p = pv.Plotter(shape=(1, 2), off_screen=path is not None, window_size=list(window_size))
    for k, (m, title, opts) in enumerate(((a, titles[0], options_a), (b, titles[1], options_b))):
        p.subplot(0, k)
        _add(p, m, title=title, **(opts or {}))
        if camera is not None:
            p.camera_position = camera
    p.link_views()
    if path is None:
        p.show()
        return p
    return _save(p, path, None)
