"""Converters between :class:`meshkit.Mesh` and trimesh, PyVista, pymeshlab and libigl arrays.

Every converter exports the live elements with compact numbering (vertex i of the export is the
i-th live vertex, face j the j-th live face) and imports into a new compact mesh. What each target
keeps:

=============  ========  =============================  ===============  ====================
target         polygons  UVs                            vertex / face    edge data (creases)
                                                        attributes
=============  ========  =============================  ===============  ====================
trimesh        no [1]_   per vertex: seams split [2]_   yes / yes        no
PyVista        yes       per point: seams split [2]_    point / cell     no
pymeshlab      no [1]_   per corner (wedge) UVs         custom scalar    no
                                                        and point
                                                        attributes [3]_
igl arrays     no [1]_   no                             no               no
=============  ========  =============================  ===============  ====================

.. [1] Polygons are triangulated first (:meth:`Mesh.triangulate`, shortest diagonals; the
   triangles copy their polygon's face attributes).
.. [2] Texture coordinates live on points there, so a vertex whose corners see different UVs
   (a seam) becomes one point per distinct UV. The export records each point's meshkit vertex
   in the point attribute ``"meshkit_vertex"``, and the import welds the points back by it
   (or, when it is absent, welds points at exactly the same position), so seams survive the
   round trip as corner UVs.
.. [3] Attributes of one value per element become custom scalar attributes, of three values
   custom point attributes; ``"quality"`` maps to pymeshlab's own vertex / face quality.
   pymeshlab cannot list custom attribute names: ask for them on import.

trimesh, PyVista and pymeshlab are optional (``pip install "meshkit[compare]"`` for trimesh and
pymeshlab, ``"meshkit[viz]"`` for PyVista); each is imported when its converter is called.
"""

import numpy as np

from ._optional import require
from .errors import InvalidInputError
from .mesh import Mesh

__all__ = ["to_trimesh", "from_trimesh", "to_pyvista", "from_pyvista", "to_pymeshlab",
           "from_pymeshlab", "to_arrays", "SOURCE_VERTEX"]

#: Point attribute naming, for each exported point, the meshkit vertex it came from.
SOURCE_VERTEX = "meshkit_vertex"


# ---------------------------------------------------------------------------------------------
# export / import plumbing shared by the converters
# ---------------------------------------------------------------------------------------------

class _Export:
    """Compact arrays of a mesh: positions, per-corner vertex, CSR offsets, attributes."""

    def __init__(self, mesh, triangles=False):
        if not isinstance(mesh, Mesh):
            raise InvalidInputError(f"expected a meshkit.Mesh, got {type(mesh).__name__}")
        mesh.check_positions()       # NaN written in place never leaves meshkit
        if triangles and not mesh.is_triangle_mesh():
            mesh = mesh.triangulate()
        self.mesh = mesh
        nv = mesh.n_vertex_slots
        live = ~mesh.v_dead[:nv]
        vmap = np.cumsum(live) - 1
        face_ids, offsets, hes = mesh.face_loops()
        self.positions = np.ascontiguousarray(mesh.positions[live], np.float64)
        self.corners = vmap[mesh.he_tail[hes]].astype(np.int64)
        self.offsets = np.asarray(offsets, np.int64)
        self.n_vertices = len(self.positions)
        self.vertex_data = {k: np.asarray(a)[live] for k, a in mesh.vertex_data.items()
                            if k != "position" and np.asarray(a).ndim <= 2}
        self.face_data = {k: np.asarray(a)[face_ids] for k, a in mesh.face_data.items()
                          if np.asarray(a).ndim <= 2}
        self.corner_uv = (np.asarray(mesh.corner_data["uv"], np.float64)[hes]
                          if "uv" in mesh.corner_data else None)

    def faces(self):
        """(n_faces, k) array when all faces have k sides, else a list of arrays."""
        deg = np.diff(self.offsets)
        if len(deg) == 0:
            return np.zeros((0, 3), np.int64)
        if deg.min() == deg.max():
            return self.corners.reshape(len(deg), int(deg[0]))
        return np.split(self.corners, self.offsets[1:-1])

    def split_seams(self):
        """One point per (vertex, UV) pair: (source vertex per point, UV per point, corner ->
        point). Points 0..n_vertices-1 are the vertices themselves (with their first UV)."""
        nv = self.n_vertices
        uv = self.corner_uv
        key_uv = np.where(np.isnan(uv), np.inf, uv)          # NaN never compares equal
        keys = np.column_stack([self.corners.astype(np.float64), key_uv])
        uniq, inv = np.unique(keys, axis=0, return_inverse=True)
        inv = np.asarray(inv).ravel()
        orig = uniq[:, 0].astype(np.int64)
        first = np.ones(len(uniq), bool)
        first[1:] = orig[1:] != orig[:-1]                    # rows are sorted by vertex
        new = np.empty(len(uniq), np.int64)
        new[first] = orig[first]
        extra = np.flatnonzero(~first)
        new[extra] = nv + np.arange(len(extra))
        source = np.concatenate([np.arange(nv), orig[extra]])
        point_uv = np.full((nv + len(extra), 2), np.nan)
        vals = uniq[:, 1:]
        point_uv[new] = np.where(np.isinf(vals), np.nan, vals)
        return source, point_uv, new[inv]


def _faces_from_csr(corners, offsets):
    deg = np.diff(offsets)
    if len(deg) and deg.min() == deg.max():
        return corners.reshape(len(deg), int(deg[0]))
    if len(deg) == 0:
        return np.zeros((0, 3), np.int64)
    return np.split(corners, offsets[1:-1])


def _import(points, corners, offsets, *, point_uv=None, corner_uv=None, point_data=None,
            face_data=None, source=None):
    """Build a Mesh from point arrays, welding split seam points back together.

    ``source``: per point, the vertex it belongs to (``SOURCE_VERTEX``); without it, points at
    exactly the same position are welded when the points carry UVs (they were split at seams).
    """
    points = np.asarray(points, np.float64)
    corners = np.asarray(corners, np.int64)
    n = len(points)
    if point_uv is not None and corner_uv is None:
        corner_uv = np.asarray(point_uv, np.float64)[corners]
    if source is not None:
        source = np.asarray(source).astype(np.int64).ravel()
        if len(source) != n or (n and (source.min() < 0 or source.max() >= n)):
            source = None
    if source is None and point_uv is not None:
        _, idx, inv = np.unique(points, axis=0, return_index=True, return_inverse=True)
        inv = np.asarray(inv).ravel()
        order = np.argsort(idx)
        rank = np.empty(len(idx), np.int64)
        rank[order] = np.arange(len(idx))
        vertex_of = rank[inv]
        keep = idx[order]
    elif source is not None:
        keep = np.unique(source)
        rank = np.full(n, -1, np.int64)
        rank[keep] = np.arange(len(keep))
        vertex_of = rank[source]
    else:
        keep, vertex_of = np.arange(n), None
    if vertex_of is not None:
        corners = vertex_of[corners]
    vdata = {k: np.asarray(a)[keep] for k, a in (point_data or {}).items()}
    cdata = {"uv": corner_uv} if corner_uv is not None else None
    return Mesh.from_faces(points[keep], _faces_from_csr(corners, np.asarray(offsets, np.int64)),
                           vertex_data=vdata or None, face_data=dict(face_data or {}) or None,
                           corner_data=cdata)


def _numeric(a):
    a = np.asarray(a)
    return a.dtype.kind in "biuf" and a.ndim <= 2


# ---------------------------------------------------------------------------------------------
# libigl
# ---------------------------------------------------------------------------------------------

def to_arrays(mesh, *, triangulate=False):
    """Vertex and face arrays in the layout libigl's functions take.

    Parameters
    ----------
    mesh : Mesh
    triangulate : bool
        Triangulate polygon meshes first; without it a polygon mesh is refused.

    Returns
    -------
    V : (n_vertices, 3) float64, C-contiguous
    F : (n_faces, 3) int64, C-contiguous
        Build the mesh back with ``Mesh.from_faces(V, F)``.

    Raises
    ------
    InvalidInputError
        ``mesh`` has polygons and ``triangulate`` is False; a non-finite position.
    """
    if not isinstance(mesh, Mesh):
        raise InvalidInputError(f"expected a meshkit.Mesh, got {type(mesh).__name__}")
    if not mesh.is_triangle_mesh() and not triangulate:
        raise InvalidInputError("libigl needs triangles: this mesh has polygons "
                                "(pass triangulate=True)")
    ex = _Export(mesh, triangles=True)
    return ex.positions, np.ascontiguousarray(ex.corners.reshape(-1, 3))


# ---------------------------------------------------------------------------------------------
# trimesh
# ---------------------------------------------------------------------------------------------

def to_trimesh(mesh):
    """A ``trimesh.Trimesh`` of the mesh (polygons triangulated).

    Vertex attributes go to ``vertex_attributes``, face attributes to ``face_attributes``,
    corner UVs to ``visual.uv`` (a ``TextureVisuals``) with vertices split at UV seams; then
    ``vertex_attributes["meshkit_vertex"]`` holds each trimesh vertex's meshkit vertex. The
    Trimesh is built with ``process=False``, so trimesh neither merges nor reorders anything.

    Raises
    ------
    MissingDependencyError
        trimesh is not installed.
    InvalidInputError
        A vertex has a non-finite position (written into ``mesh.positions`` in place).
    """
    trimesh = require("trimesh", "meshkit.interop.to_trimesh")
    ex = _Export(mesh, triangles=True)
    vdata = dict(ex.vertex_data)
    faces = ex.corners.reshape(-1, 3)
    verts = ex.positions
    visual = None
    if ex.corner_uv is not None:
        source, point_uv, corner_point = ex.split_seams()
        verts = verts[source]
        faces = corner_point.reshape(-1, 3)
        vdata = {k: a[source] for k, a in vdata.items()}
        vdata[SOURCE_VERTEX] = source
        visual = trimesh.visual.TextureVisuals(uv=point_uv)
    tm = trimesh.Trimesh(verts, faces, process=False, validate=False, visual=visual)
    for k, a in vdata.items():
        tm.vertex_attributes[k] = a
    for k, a in ex.face_data.items():
        tm.face_attributes[k] = a
    return tm


def from_trimesh(tm):
    """A :class:`Mesh` from a ``trimesh.Trimesh``.

    UVs (``visual.uv``, per vertex) become corner UVs; vertices split at seams are welded back
    (by ``vertex_attributes["meshkit_vertex"]`` when present, else by exact position).
    Numeric ``vertex_attributes`` / ``face_attributes`` become vertex / face attributes.

    Raises
    ------
    InvalidInputError
        ``tm`` is not a Trimesh (a ``trimesh.Scene``: concatenate it first with
        ``scene.to_geometry()``).
    NonManifoldError
        As :meth:`Mesh.from_faces` (trimesh accepts any triangle soup).
    """
    trimesh = require("trimesh", "meshkit.interop.from_trimesh")
    if not isinstance(tm, trimesh.Trimesh):
        raise InvalidInputError(f"expected a trimesh.Trimesh, got {type(tm).__name__} "
                                "(concatenate a Scene with scene.to_geometry())")
    faces = np.asarray(tm.faces, np.int64)
    uv = getattr(tm.visual, "uv", None) if getattr(tm.visual, "kind", None) == "texture" else None
    attrs = dict(tm.vertex_attributes)
    source = attrs.pop(SOURCE_VERTEX, None)
    vdata = {k: a for k, a in attrs.items() if _numeric(a) and len(a) == len(tm.vertices)}
    fdata = {k: a for k, a in tm.face_attributes.items() if _numeric(a) and len(a) == len(faces)}
    offsets = np.arange(len(faces) + 1) * 3
    return _import(tm.vertices, faces.ravel(), offsets,
                   point_uv=None if uv is None else np.asarray(uv, np.float64),
                   point_data=vdata, face_data=fdata, source=source)


# ---------------------------------------------------------------------------------------------
# PyVista
# ---------------------------------------------------------------------------------------------

def to_pyvista(mesh, *, uv=True, point_data=True, cell_data=True):
    """A ``pyvista.PolyData`` of the mesh (polygons kept).

    Parameters
    ----------
    mesh : Mesh
    uv : bool
        Corner UVs become the active texture coordinates, with points split at UV seams
        (``point_data["meshkit_vertex"]`` then maps points to meshkit vertices).
    point_data, cell_data : bool
        Vertex attributes (one value or vector per vertex) become point data, face attributes
        cell data.

    Raises
    ------
    MissingDependencyError
        PyVista is not installed.
    InvalidInputError
        A vertex has a non-finite position (written into ``mesh.positions`` in place).
    """
    pv = require("pyvista", "meshkit.interop.to_pyvista")
    ex = _Export(mesh)
    verts, corners = ex.positions, ex.corners
    vdata = dict(ex.vertex_data) if point_data else {}
    point_uv = None
    if uv and ex.corner_uv is not None:
        source, point_uv, corners = ex.split_seams()
        verts = verts[source]
        vdata = {k: a[source] for k, a in vdata.items()}
        vdata[SOURCE_VERTEX] = source
    sizes = np.diff(ex.offsets)
    cells = np.insert(corners, ex.offsets[:-1], sizes) if len(sizes) else np.zeros(0, np.int64)
    poly = pv.PolyData(verts, cells.astype(np.int64))
    for k, a in vdata.items():
        poly.point_data[k] = a
    if cell_data:
        for k, a in ex.face_data.items():
            poly.cell_data[k] = a
    if point_uv is not None:
        poly.active_texture_coordinates = point_uv
    return poly


def from_pyvista(data):
    """A :class:`Mesh` from a PyVista dataset (``PolyData``; other datasets are reduced to their
    surface with ``extract_surface()``; triangle strips are triangulated).

    Polygons (the ``faces`` cells) become faces; lines and vertex cells are ignored. Active
    texture coordinates become corner UVs, with points welded back (by
    ``point_data["meshkit_vertex"]`` when present, else by exact position). Numeric point data
    becomes vertex attributes, cell data face attributes.

    Raises
    ------
    InvalidInputError
        ``data`` is not a PyVista dataset.
    NonManifoldError
        As :meth:`Mesh.from_faces`.
    """
    pv = require("pyvista", "meshkit.interop.from_pyvista")
    from vtkmodules.util.numpy_support import vtk_to_numpy

    if not isinstance(data, pv.DataSet):
        raise InvalidInputError(f"expected a pyvista dataset, got {type(data).__name__}")
    poly = data
    if not isinstance(poly, pv.PolyData):
        try:        # PyVista >= 0.47 warns unless the algorithm is named
            poly = data.extract_surface(algorithm="dataset_surface")
        except TypeError:
            poly = data.extract_surface()
    if poly.n_strips:
        poly = poly.triangulate()
    n_verts, n_lines = poly.GetNumberOfVerts(), poly.GetNumberOfLines()
    polys = poly.GetPolys()
    corners = vtk_to_numpy(polys.GetConnectivityArray()).astype(np.int64)
    offsets = vtk_to_numpy(polys.GetOffsetsArray()).astype(np.int64)
    if len(offsets) == 0:
        offsets = np.zeros(1, np.int64)
    tc = poly.GetPointData().GetTCoords()
    tc_name = tc.GetName() if tc is not None else None
    point_uv = np.asarray(vtk_to_numpy(tc), np.float64)[:, :2] if tc is not None else None
    pdata = {k: np.asarray(poly.point_data[k]) for k in poly.point_data.keys() if k != tc_name}
    source = pdata.pop(SOURCE_VERTEX, None)
    pdata = {k: a for k, a in pdata.items() if _numeric(a)}
    # cell data is ordered verts, lines, polys, strips: keep the polygons' rows
    n_faces = len(offsets) - 1
    first = n_verts + n_lines
    fdata = {k: np.asarray(poly.cell_data[k])[first:first + n_faces]
             for k in poly.cell_data.keys() if _numeric(poly.cell_data[k])}
    return _import(np.asarray(poly.points, np.float64), corners, offsets, point_uv=point_uv,
                   point_data=pdata, face_data=fdata, source=source)


# ---------------------------------------------------------------------------------------------
# pymeshlab
# ---------------------------------------------------------------------------------------------

def to_pymeshlab(mesh):
    """A ``pymeshlab.Mesh`` of the mesh (polygons triangulated); add it to a ``MeshSet`` with
    ``ms.add_mesh(m)``.

    Corner UVs become wedge texture coordinates (missing UVs as 0; pymeshlab stores them in
    single precision). ``vertex_data["quality"]``
    and ``face_data["quality"]`` become pymeshlab's vertex / face quality; other attributes with
    one value per element become custom scalar attributes and those with three values custom
    point attributes, under the same names.

    Raises
    ------
    MissingDependencyError
        pymeshlab is not installed.
    InvalidInputError
        A vertex has a non-finite position (written into ``mesh.positions`` in place).
    """
    pymeshlab = require("pymeshlab", "meshkit.interop.to_pymeshlab")
    ex = _Export(mesh, triangles=True)
    kw = {}
    vdata, fdata = dict(ex.vertex_data), dict(ex.face_data)
    if "quality" in vdata and vdata["quality"].ndim == 1:
        kw["v_scalar_array"] = np.asarray(vdata.pop("quality"), np.float64)
    if "quality" in fdata and fdata["quality"].ndim == 1:
        kw["f_scalar_array"] = np.asarray(fdata.pop("quality"), np.float64)
    if ex.corner_uv is not None:
        kw["w_tex_coords_matrix"] = np.nan_to_num(ex.corner_uv, nan=0.0)
    m = pymeshlab.Mesh(ex.positions, ex.corners.reshape(-1, 3).astype(np.int32), **kw)
    for kind, table in (("vertex", vdata), ("face", fdata)):
        for name, a in table.items():
            a = np.asarray(a, np.float64)
            if a.ndim == 1:
                getattr(m, f"add_{kind}_custom_scalar_attribute")(a, name)
            elif a.ndim == 2 and a.shape[1] == 3:
                getattr(m, f"add_{kind}_custom_point_attribute")(np.ascontiguousarray(a), name)
    return m


def from_pymeshlab(m, *, vertex_attributes=(), face_attributes=()):
    """A :class:`Mesh` from a ``pymeshlab.Mesh`` (e.g. ``ms.current_mesh()``).

    Parameters
    ----------
    m : pymeshlab.Mesh
    vertex_attributes, face_attributes : sequence of str
        Names of custom scalar or point attributes to carry (pymeshlab cannot list them);
        ``"quality"`` reads pymeshlab's own vertex / face quality.

    Wedge texture coordinates become corner UVs (per-vertex ones when there are no wedge ones).

    Raises
    ------
    InvalidInputError
        ``m`` is not a pymeshlab.Mesh, or a named attribute does not exist.
    """
    pymeshlab = require("pymeshlab", "meshkit.interop.from_pymeshlab")
    if not isinstance(m, pymeshlab.Mesh):
        raise InvalidInputError(f"expected a pymeshlab.Mesh, got {type(m).__name__}")
    v = np.asarray(m.vertex_matrix(), np.float64)
    f = np.asarray(m.face_matrix(), np.int64)
    corner_uv = None
    if m.has_wedge_tex_coord():
        corner_uv = np.asarray(m.wedge_tex_coord_matrix(), np.float64)
    elif m.has_vertex_tex_coord():
        corner_uv = np.asarray(m.vertex_tex_coord_matrix(), np.float64)[f.ravel()]

    def custom(kind, names, table):
        for name in names:
            for shape in ("scalar", "point"):
                suffix = "array" if shape == "scalar" else "matrix"
                getter = getattr(m, f"{kind}_custom_{shape}_attribute_{suffix}")
                try:
                    table[name] = np.asarray(getter(name))
                    break
                except Exception:  # noqa: BLE001 - pymeshlab raises its own error types
                    continue
            else:
                raise InvalidInputError(f"the pymeshlab mesh has no custom {kind} attribute "
                                        f"{name!r}")

    vdata, fdata = {}, {}
    if "quality" in vertex_attributes:
        vdata["quality"] = np.asarray(m.vertex_scalar_array(), np.float64)
    if "quality" in face_attributes:
        fdata["quality"] = np.asarray(m.face_scalar_array(), np.float64)
    custom("vertex", [n for n in vertex_attributes if n != "quality"], vdata)
    custom("face", [n for n in face_attributes if n != "quality"], fdata)
    return _import(v, f.ravel(), np.arange(len(f) + 1) * 3, corner_uv=corner_uv,
                   point_data=vdata, face_data=fdata)
