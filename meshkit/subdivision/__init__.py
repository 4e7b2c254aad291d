"""Subdivision surfaces: Loop (triangles) and Catmull-Clark (any polygons), with boundaries,
semi-sharp creases and corners following OpenSubdiv's Sdc rules, corner UVs carried along.

See docs/subdivision.md for the rules, the references and how the results were validated.
"""

import numpy as np

from ..errors import InvalidInputError

__all__ = ["subdivide", "SCHEMES"]

SCHEMES = ("loop", "catmull-clark")
_ALIASES = {"loop": "loop", "catmull-clark": "catmull-clark", "catmull_clark": "catmull-clark",
            "catmark": "catmull-clark", "cc": "catmull-clark"}


def _choice(name, value, allowed):
    if value not in allowed:
        raise InvalidInputError(f"{name} must be one of {', '.join(map(repr, allowed))}; "
                                f"got {value!r}")
    return value


def subdivide(mesh, scheme="loop", levels=1, *, weights="loop", boundary="edge_only",
              crease_rule="uniform", return_operator=False, progress=None):
    """Subdivide a mesh ``levels`` times (a new mesh; the input is not changed).

    Parameters
    ----------
    mesh : Mesh
        Triangles for Loop; any polygons for Catmull-Clark. Edge sharpness is read from
        ``edge_data["crease"]`` (0 smooth, >= 10 or inf infinitely sharp) and vertex sharpness
        from ``vertex_data["corner"]``; both are optional.
    scheme : {"loop", "catmull-clark"}
    levels : int
        Number of refinement levels (0 returns a compact copy).
    weights : {"loop", "warren"}
        Loop only: Loop's 1987 smooth-vertex weights (OpenSubdiv, pymeshlab, trimesh) or
        Warren's (libigl, gpytoolbox).
    boundary : {"edge_only", "edge_and_corner"}
        Boundary edges are always infinitely sharp; ``edge_and_corner`` also pins boundary
        vertices that have a single incident face (OpenSubdiv VTX_BOUNDARY_EDGE_AND_CORNER).
    crease_rule : {"uniform", "chaikin"}
        How sharpness decreases per level (OpenSubdiv CREASE_UNIFORM / CREASE_CHAIKIN).
    return_operator : bool
        Also return the sparse matrix S (scipy CSR, n_child_vertices x n_vertices) with
        ``child_positions = S @ positions``; any vertex attribute can be pushed through it.
    progress : callable, optional
        Called as ``progress(level, levels)`` after each level.

    Returns
    -------
    Mesh, or (Mesh, scipy.sparse.csr_matrix) with ``return_operator``.
        Compact; child edge and vertex sharpness are stored as decremented for the next level,
        so ``levels=2`` equals subdividing twice. Vertex order: the parent's vertices first
        (moved), then one point per edge (edge e -> vertex V + e), then for Catmull-Clark one
        per face.

    Raises
    ------
    InvalidInputError
        Bad options; Loop on a mesh with a non-triangle face (the message names it and
        suggests ``mesh.triangulate()``).
    TopologyError
        Loop on a "pillow": two triangles on the same three vertices (a closed two-face
        component, valid as a mesh). Its Loop refinement joins two child vertices by two
        distinct edges, which a half-edge mesh cannot hold; Catmull-Clark handles it, and
        loading with ``repair=True`` drops the duplicate face.

    Notes
    -----
    Rules and masks are OpenSubdiv 3.5's (Sdc): smooth, dart, crease and corner vertices,
    fractional sharpness blending, boundaries; Catmull-Clark treats triangles with the plain
    rules (TRI_SUB_CATMARK); corner UVs are interpolated linearly inside each face
    (FVAR_LINEAR_ALL), so UV seams stay seams. Sharpness arithmetic is single precision, like
    OpenSubdiv's.
    """
    key = _ALIASES.get(str(scheme).lower().replace(" ", "-"))
    if key is None:
        raise InvalidInputError(f"unknown subdivision scheme {scheme!r}; use 'loop' or "
                                f"'catmull-clark'")
    if isinstance(levels, bool) or int(levels) != levels or levels < 0:
        raise InvalidInputError(f"levels must be a non-negative integer, got {levels!r}")
    levels = int(levels)
    _choice("weights", weights, ("loop", "warren"))
    _choice("boundary", boundary, ("edge_only", "edge_and_corner"))
    _choice("crease_rule", crease_rule, ("uniform", "chaikin"))
    if key == "catmull-clark" and weights != "loop":
        raise InvalidInputError("weights applies to Loop subdivision only")
    mesh.check_positions()
    current = mesh if mesh.is_compact else mesh.compacted()
    if key == "loop" and not current.is_triangle_mesh():
        deg = current.face_degrees()
        f = int(np.flatnonzero(deg != 3)[0])
        raise InvalidInputError(
            f"Loop subdivision needs triangles, but face {f} has {int(deg[f])} sides; "
            f"triangulate first (mesh.triangulate(), CLI: --triangulate) or use "
            f"scheme='catmull-clark'")
    if key == "loop" and levels > 0:
        _refuse_pillows(current)
    if levels == 0:
        out = current.copy()
        return (out, _identity(out.n_vertices)) if return_operator else out
    from ..mesh import Mesh
    from . import catmull_clark, loop

    operator = None
    for level in range(levels):
        if key == "loop":
            ref = loop.refine(current, boundary=boundary, crease_rule=crease_rule,
                              weights=weights)
        else:
            ref = catmull_clark.refine(current, boundary=boundary, crease_rule=crease_rule)
        if return_operator:
            s = ref.operator()
            operator = s if operator is None else s @ operator
        current = ref.child(Mesh)
        if progress is not None:
            progress(level + 1, levels)
    return (current, operator) if return_operator else current


def _refuse_pillows(mesh):
    from ..build import _duplicate_faces
    from ..errors import TopologyError

    _, faces = mesh.to_faces()
    faces = np.asarray(faces).reshape(-1, 3)
    flat = faces.ravel().astype(np.int64)
    start = np.arange(len(faces) + 1, dtype=np.int64) * 3
    dup = _duplicate_faces(flat, start)
    if len(dup):
        f = int(dup[0])
        rows = np.sort(faces, axis=1)
        other = int(np.flatnonzero((rows == rows[f]).all(axis=1))[0])
        raise TopologyError(
            f"Loop subdivision cannot refine the pillow of faces {other} and {f} (two "
            f"triangles on the vertices {sorted(faces[f].tolist())}; {len(dup)} such face(s)): "
            f"its refinement would join two vertices by two edges. Drop the duplicate face "
            f"(repair=True, CLI: --repair) or use scheme='catmull-clark'", )


def _identity(n):
    import scipy.sparse as sp

    return sp.identity(n, format="csr")
