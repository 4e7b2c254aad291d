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
    """A ``pyvista.PolyData`` of the live elements: :func:`meshkit.interop.to_pyvista`
    (polygons kept, points split at UV seams, ``point_data["meshkit_vertex"]`` mapping points
    to compact vertex numbers when they are)."""
    from .interop import to_pyvista as convert

    return convert(mesh, point_data=point_data, cell_data=cell_data)


def _point_values(poly, mesh, s):
    """Per-point values of a per-vertex-slot array ``s`` (points split at seams repeat their
    vertex's value)."""
    from .interop import SOURCE_VERTEX

    values = s[~mesh.v_dead[:len(s)]]
    if SOURCE_VERTEX in poly.point_data:
        values = values[np.asarray(poly.point_data[SOURCE_VERTEX])]
    return values


def _edge_lines(mesh, edges):
    pv = require("pyvista", "meshkit.viz")

    edges = np.asarray(edges, dtype=np.int64)
    ev = mesh.edge_vertices()[edges]
    pts = np.concatenate([mesh.positions[ev[:, 0]], mesh.positions[ev[:, 1]]])
    n = len(edges)
    lines = np.column_stack([np.full(n, 2), np.arange(n), np.arange(n) + n]).ravel()
    return pv.PolyData(pts, lines=lines)


def _add(plotter, mesh, *, scalars=None, show_edges=True, color="lightsteelblue",
         highlight_edges=None, highlight_vertices=None, cmap="viridis", title=None,
         scalars_on=None, scalar_name="scalars", clim=None):
    poly = to_pyvista(mesh)
    kwargs = dict(show_edges=show_edges, edge_color="black", line_width=1, smooth_shading=False)
    if scalars is not None:
        s = np.asarray(scalars)
        if scalars_on is None:
            scalars_on = ("face" if len(s) == mesh.n_face_slots else
                          "vertex" if len(s) == mesh.n_vertex_slots else None)
        if scalars_on == "face" and len(s) == mesh.n_face_slots:
            face_ids, _, _ = mesh.face_loops()
            poly.cell_data[scalar_name] = s[face_ids]
        elif scalars_on == "vertex" and len(s) == mesh.n_vertex_slots:
            poly.point_data[scalar_name] = _point_values(poly, mesh, s)
        else:
            raise InvalidInputError("scalars must have one value per face or per vertex slot")
        if clim is None:
            clim = _robust_range([s])
        if clim is None and not np.isfinite(s).any():
            clim = [0.0, 1.0]    # nothing defined (min-angle of quads): all in nan_color
        plotter.add_mesh(poly, scalars=scalar_name, cmap=cmap, nan_color="gray", clim=clim,
                         **kwargs)
    else:
        plotter.add_mesh(poly, color=color, **kwargs)
    if highlight_edges is not None and len(highlight_edges):
        plotter.add_mesh(_edge_lines(mesh, highlight_edges), color="crimson", line_width=5)
    if highlight_vertices is not None and len(highlight_vertices):
        plotter.add_points(mesh.positions[np.asarray(highlight_vertices)], color="orange",
                           point_size=14, render_points_as_spheres=True)
    if title:
        plotter.add_text(title, font_size=12)


def _robust_range(fields):
    """Colour range over the 2nd..98th percentile of all finite values, so a few outliers do
    not wash out the rest; None when there is no spread."""
    finite = np.concatenate([np.asarray(f, np.float64)[np.isfinite(f)] for f in fields])
    if len(finite) == 0:
        return None
    lo, hi = np.percentile(finite, [2, 98])
    return [float(lo), float(hi)] if hi > lo else None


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


def _quiet_vtk():
    """Off-screen rendering without X: VTK logs a 'bad X server connection' warning to stderr
    before it falls back to its off-screen context. Silence VTK's logger and warnings."""
    try:
        from vtkmodules.vtkCommonCore import vtkLogger, vtkObject

        vtkLogger.SetStderrVerbosity(vtkLogger.VERBOSITY_OFF)
        vtkObject.GlobalWarningDisplayOff()
    except Exception:  # noqa: BLE001 - an older VTK without these: the warning stays
        pass


def _save(plotter, path, camera, view_angle=None):
    path = os.fspath(path)
    directory = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(directory):
        raise InvalidInputError(f"{path}: directory {directory} does not exist")
    if camera is not None:
        plotter.camera_position = camera
    if view_angle is not None:
        plotter.camera.view_angle = float(view_angle)
    from .io import atomic_output

    try:
        with atomic_output(path, suffix=".tmp.png", error=InvalidInputError) as tmp:
            plotter.screenshot(tmp)
            if not os.path.getsize(tmp):
                raise InvalidInputError(f"{path}: cannot write (the renderer wrote nothing)")
    finally:
        plotter.close()
    return path


def screenshot(mesh, path, *, window_size=(800, 600), camera=None, view_angle=None,
               **options):
    """Render a mesh off-screen to a PNG file (written atomically). Options as :func:`plot`;
    ``camera`` is anything ``Plotter.camera_position`` accepts ("xy", "iso", or a triple);
    ``view_angle`` is the vertical field of view in degrees, in (0, 180) (default: VTK's 30),
    e.g. a :class:`meshkit.texture.Camera`'s ``fov``.

    Raises
    ------
    InvalidInputError
        view_angle not in (0, 180), or the output directory does not exist."""
    pv = require("pyvista", "meshkit.viz")

    if view_angle is not None:
        try:
            ok = 0.0 < float(view_angle) < 180.0
        except (TypeError, ValueError):
            ok = False
        if not ok:
            raise InvalidInputError(f"view_angle must be in (0, 180) degrees, got "
                                    f"{view_angle!r}")
    _quiet_vtk()
    p = pv.Plotter(off_screen=True, window_size=list(window_size))
    _add(p, mesh, **options)
    return _save(p, path, camera, view_angle)


def compare(a, b, path=None, *, titles=("before", "after"), window_size=(1200, 550),
            camera=None, options_a=None, options_b=None):
    """Two meshes side by side with linked cameras; written to ``path`` (PNG, off-screen) if
    given, else shown interactively."""
    pv = require("pyvista", "meshkit.viz")

    if path is not None:
        _quiet_vtk()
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


# ---------------------------------------------------------------------------------------------
# inspection: what `meshkit view` shows
# ---------------------------------------------------------------------------------------------

#: Computed scalar fields of :func:`scalar_field`, besides the mesh's own attributes.
COMPUTED_SCALARS = ("valence", "min-angle", "area", "curvature", "distance")

#: Colours of the highlighted element sets of :func:`highlights`.
HIGHLIGHT_COLORS = {"boundary": "crimson", "crease": "gold", "non-manifold": "magenta"}


def has_display():
    """Whether an interactive window can open: on Linux and other X11/Wayland systems, a
    ``DISPLAY`` or ``WAYLAND_DISPLAY`` in the environment; macOS and Windows always have one."""
    import sys

    if sys.platform in ("darwin", "win32"):
        return True
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def highlights(mesh):
    """Element sets worth highlighting when inspecting a mesh.

    Returns
    -------
    dict
        ``"boundary"``: (k,) int boundary edges; ``"crease"``: edges with
        ``edge_data["crease"] > 0``; ``"non-manifold"``: (edges, vertices) that
        ``Mesh.from_faces(..., repair=True)`` cut open or split (from ``mesh.build_info``;
        empty for a mesh built without repairs). Empty sets are left out.
    """
    live_e = ~np.asarray(mesh.e_dead)
    out = {}
    b = np.flatnonzero(mesh.is_boundary_edge() & live_e)
    if len(b):
        out["boundary"] = b
    if "crease" in mesh.edge_data:
        c = np.flatnonzero((np.asarray(mesh.edge_data["crease"]) > 0) & live_e)
        if len(c):
            out["crease"] = c
    info = getattr(mesh, "build_info", None)
    # the origin maps describe the mesh as built: skip them once it has changed size
    if (info is not None and mesh.is_compact
            and len(info.vertex_origin) == mesh.n_vertex_slots):
        origin = np.asarray(info.vertex_origin)
        split = np.flatnonzero(np.bincount(origin)[origin] > 1)
        edges = np.zeros(0, np.int64)
        if info.cut_edges and len(b):
            cut = {tuple(sorted(map(int, p))) for p in info.cut_edges}
            ev = origin[mesh.edge_vertices()[b]]
            mask = np.array([tuple(sorted(map(int, p))) in cut for p in ev])
            edges = b[mask]
        if len(split) or len(edges):
            out["non-manifold"] = (edges, split)
    return out


def angle_defect_curvature(mesh):
    """(n_vertex_slots,) float: discrete Gaussian curvature, the angle defect 2 pi - sum of the
    corner angles at the vertex divided by a third of its faces' area (1 / length^2); NaN for
    boundary, isolated and dead vertices."""
    from . import geometry

    ang = geometry.corner_angles(mesh)
    nv, nh = mesh.n_vertex_slots, mesh.n_halfedge_slots
    tail = np.asarray(mesh.he_tail[:nh])
    ok = np.isfinite(ang)
    total = np.bincount(tail[ok], ang[ok], nv)
    face = np.asarray(mesh.he_face[:nh])
    area = geometry.face_areas(mesh)
    deg = np.zeros(mesh.n_face_slots)
    face_ids, offsets, _ = mesh.face_loops()
    deg[face_ids] = np.diff(offsets)
    w = np.where(ok, area[np.maximum(face, 0)] / np.maximum(deg[np.maximum(face, 0)], 1), 0.0)
    a = np.bincount(tail[ok], w[ok], nv)
    with np.errstate(divide="ignore", invalid="ignore"):
        k = (2 * np.pi - total) / a
    bad = mesh.is_boundary_vertex() | mesh.v_dead[:nv] | (a <= 0)
    return np.where(bad, np.nan, k)


def distance_to(mesh, other):
    """(n_vertex_slots,) float: distance of each vertex to the surface of ``other`` (exact
    point-to-triangle distances, libigl's AABB tree); NaN for dead vertices."""
    from .interop import to_arrays

    igl = require("igl", "meshkit.viz.distance_to")
    V, F = to_arrays(other, triangulate=True)
    p = np.ascontiguousarray(mesh.positions, np.float64)
    d2 = igl.point_mesh_squared_distance(p, V, F)[0]
    d = np.sqrt(np.maximum(np.asarray(d2, np.float64), 0.0))
    return np.where(mesh.v_dead[:len(d)], np.nan, d)


def _location(mesh, name):
    if name in ("min-angle", "area"):
        return "face"
    if name in COMPUTED_SCALARS or name in mesh.vertex_data:
        return "vertex"
    return "face"


def scalar_field(mesh, name, other=None):
    """Values to colour a mesh by: a vertex or face attribute (vectors by their length) or one
    of :data:`COMPUTED_SCALARS`.

    Parameters
    ----------
    mesh : Mesh
    name : str
        ``"valence"`` (per vertex), ``"min-angle"`` (per triangle, degrees), ``"area"`` (per
        face), ``"curvature"`` (per vertex, :func:`angle_defect_curvature`), ``"distance"``
        (per vertex, to ``other``), or the name of a vertex or face attribute.
    other : Mesh, optional
        The mesh ``"distance"`` measures to.

    Returns
    -------
    (n_vertex_slots,) or (n_face_slots,) float

    Raises
    ------
    InvalidInputError
        Unknown name (the message lists what exists), or ``"distance"`` without ``other``.
    """
    from . import geometry

    if name == "valence":
        return mesh.valence().astype(np.float64)
    if name == "min-angle":
        return geometry.triangle_quality(mesh)[0]
    if name == "area":
        return geometry.face_areas(mesh)
    if name == "curvature":
        return angle_defect_curvature(mesh)
    if name == "distance":
        if other is None:
            raise InvalidInputError("scalars 'distance' needs a second mesh to measure to")
        return distance_to(mesh, other)
    for table in (mesh.vertex_data, mesh.face_data):
        if name in table and name != "position":
            a = np.asarray(table[name], np.float64)
            return np.linalg.norm(a, axis=1) if a.ndim == 2 else a
    have = sorted(set(COMPUTED_SCALARS) | (set(mesh.vertex_data) - {"position"})
                  | set(mesh.face_data))
    raise InvalidInputError(f"no scalar field {name!r}; choose one of {', '.join(have)}")


def view(meshes, path=None, *, titles=None, scalars=None, show_edges=False, highlight=True,
         color="lightsteelblue", window_size=None, camera=None, off_screen=None):
    """Show one or more meshes side by side with linked cameras, or render them to a PNG.

    Parameters
    ----------
    meshes : Mesh or sequence of Mesh
    path : str or path, optional
        Write a PNG there (off-screen, atomically) instead of opening a window.
    titles : sequence of str, optional
        One per mesh, drawn in its corner.
    scalars : str, optional
        Colour by :func:`scalar_field`; ``"distance"`` colours each mesh by its distance to the
        first one (the first one by its distance to the second).
    show_edges : bool
        Draw the edges in black.
    highlight : bool
        Draw :func:`highlights` (boundary crimson, creases gold, non-manifold magenta).
    color : str
        Surface colour without ``scalars``.
    window_size : (int, int), optional
        Pixels; default 800 x 600 per mesh.
    camera : str or camera position, optional
        As ``Plotter.camera_position`` ("xy", "xz", "yz", "iso", ...).
    off_screen : bool, optional
        Force off-screen rendering without ``path`` (the plotter is returned unshown).

    Returns
    -------
    str or pyvista.Plotter
        The PNG path, else the plotter.

    Raises
    ------
    MissingDependencyError
        PyVista is not installed.
    InvalidInputError
        Bad ``scalars`` or output directory.
    """
    pv = require("pyvista", "meshkit.viz.view")
    from .mesh import Mesh

    if isinstance(meshes, Mesh):
        meshes = [meshes]
    meshes = list(meshes)
    if not meshes:
        raise InvalidInputError("nothing to view")
    n = len(meshes)
    fields = [None] * n
    if scalars is not None:
        for k, m in enumerate(meshes):
            other = None
            if scalars == "distance" and n > 1:
                other = meshes[1] if k == 0 else meshes[0]
            fields[k] = scalar_field(m, scalars, other)
    clim = _robust_range(fields) if scalars is not None else None   # one range for all panels
    size = list(window_size) if window_size else [800 * n if n < 4 else 2400, 600]
    off = True if path is not None else off_screen
    if off:
        _quiet_vtk()
    p = pv.Plotter(shape=(1, n), off_screen=off, window_size=size, border=False)
    for k, m in enumerate(meshes):
        p.subplot(0, k)
        marks = highlights(m) if highlight else {}
        boundary = marks.get("boundary")
        if boundary is not None and "non-manifold" in marks:    # drawn in their own colour
            boundary = np.setdiff1d(boundary, marks["non-manifold"][0])
        _add(p, m, scalars=fields[k], show_edges=show_edges, color=color,
             highlight_edges=boundary, title=titles[k] if titles else None,
             scalars_on=None if scalars is None else _location(m, scalars),
             scalar_name=scalars or "scalars", clim=clim)
        if "crease" in marks:
            p.add_mesh(_edge_lines(m, marks["crease"]), color=HIGHLIGHT_COLORS["crease"],
                       line_width=5)
        if "non-manifold" in marks:
            e, v = marks["non-manifold"]
            if len(e):
                p.add_mesh(_edge_lines(m, e), color=HIGHLIGHT_COLORS["non-manifold"],
                           line_width=6)
            if len(v):
                p.add_points(m.positions[v], color=HIGHLIGHT_COLORS["non-manifold"],
                             point_size=14, render_points_as_spheres=True)
        if camera is not None:
            p.camera_position = camera
    if n > 1:
        p.link_views()
    if path is not None:
        return _save(p, path, None)
    if not off:
        p.show()
    return p
