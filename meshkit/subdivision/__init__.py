"""Subdivision surfaces: Loop (triangles) and Catmull-Clark (any polygons), with boundaries,
semi-sharp creases and corners following OpenSubdiv's Sdc rules, corner UVs carried along.

See docs/subdivision.md for the rules, the references and how the results were validated.
"""

import numpy as np

from .._options import Option, OptionChecker, OptionSpec, defaults
from ..errors import InvalidInputError

__all__ = ["subdivide", "SCHEMES", "OPTIONS", "check_options", "check_mesh", "check_size",
           "predicted_faces", "MAX_FACES", "tag_features", "check_feature_angle"]

# more output faces than this would need tens of GB: refused before any work
MAX_FACES = 2e8

SCHEMES = ("loop", "catmull-clark")
_ALIASES = {"loop": "loop", "catmull-clark": "catmull-clark", "catmull_clark": "catmull-clark",
            "catmark": "catmull-clark", "cc": "catmull-clark"}

# The rules of subdivide's options (the defaults are subdivide's signature).
OPTIONS = OptionSpec("subdivide", {
    "scheme": Option("choice", choices=SCHEMES, aliases=_ALIASES),
    "levels": Option("int", low=0),
    "weights": Option("choice", choices=("loop", "warren")),
    "boundary": Option("choice", choices=("edge_only", "edge_and_corner")),
    "crease_rule": Option("choice", choices=("uniform", "chaikin")),
    "feature_angle": Option("float", low=0, low_open=True, high=180, high_open=True, none=True,
                            unit=" degrees"),
    "return_operator": Option("flag"),
    "progress": Option("callable"),
})
# check_options(scheme, levels) without them: subdivide's defaults
_DEFAULT = object()


def subdivide(mesh, scheme="loop", levels=1, *, weights="loop", boundary="edge_only",
              crease_rule="uniform", feature_angle=None, return_operator=False, progress=None):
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
    feature_angle : float, optional
        Degrees in (0, 180). Interior edges whose dihedral angle (the angle between their two
        faces' normals) exceeds it become infinitely sharp, and vertices where three or more
        infinitely sharp edges meet (boundary edges included) become infinitely sharp corners:
        untagged CAD meshes keep their feature lines. Sharpness already present wins: an edge
        with ``crease > 0`` or a vertex with ``corner > 0`` keeps its value. Applied once, to
        the input (the child levels inherit the sharpness). Default None: off.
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
    key = check_options(scheme, levels, weights=weights, boundary=boundary,
                        crease_rule=crease_rule, feature_angle=feature_angle,
                        return_operator=return_operator, progress=progress)
    levels = int(levels)
    if not np.isfinite(mesh.positions).all():   # one flat pass; the check names the vertex
        mesh.check_positions()
    current = mesh if mesh.is_compact else mesh.compacted()
    check_mesh(current, key)
    check_size(current, key, levels)
    if key == "loop" and levels > 0:
        _refuse_pillows(current)
    if feature_angle is not None:
        current = tag_features(current, feature_angle)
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


def check_options(scheme=_DEFAULT, levels=_DEFAULT, *, names=None, **options):
    """Validate options of :func:`subdivide` without a mesh and return the canonical scheme
    name (the CLI, :func:`meshkit.batch.run` and :func:`meshkit.crossval.compare` call it
    too, so every entry point refuses the same values with the same message, before reading
    anything or importing a kernel).

    ``names`` maps parameter names to the names shown in messages (a CLI passes its flags,
    e.g. ``{"feature_angle": "--feature-angle"}``). Options not given are not checked
    (``scheme`` then is subdivide's default).

    Raises
    ------
    InvalidInputError
        An unknown option; unknown scheme, weights, boundary or crease_rule; levels not a
        non-negative integer (a bool or a string is not one); weights other than "loop" with
        Catmull-Clark; feature_angle outside (0, 180) or not a number. Its ``option``
        attribute is the parameter name.
    """
    given = dict(options)
    if scheme is not _DEFAULT:
        given["scheme"] = scheme
    if levels is not _DEFAULT:
        given["levels"] = levels
    values = OPTIONS.check(given, names)
    key = values.get("scheme", defaults(subdivide)["scheme"])
    if key == "catmull-clark" and values.get("weights", "loop") != "loop":
        OptionChecker(names).fail("weights", "weights applies to Loop subdivision only")
    return key


def check_mesh(mesh, scheme):
    """Raise InvalidInputError if the compact ``mesh`` cannot be subdivided with ``scheme``
    (canonical name): Loop needs triangles (the message names the first other face)."""
    if scheme == "loop" and not mesh.is_triangle_mesh():
        deg = mesh.face_degrees()
        f = int(np.flatnonzero(deg != 3)[0])
        raise InvalidInputError(
            f"Loop subdivision needs triangles, but face {f} has {int(deg[f])} sides; "
            f"triangulate first (mesh.triangulate(), CLI: --triangulate) or use "
            f"scheme='catmull-clark'")


def predicted_faces(mesh, scheme, levels):
    """Number of faces (float) that ``levels`` levels of ``scheme`` (canonical name) make from
    ``mesh``: every level splits a triangle or quad in 4; Catmull-Clark's first level splits
    each face into as many quads as it has corners."""
    levels = min(int(levels), 200)          # 4.0**200 is already far beyond any limit
    if levels == 0:
        return float(mesh.n_faces)
    if scheme == "catmull-clark":
        return float(mesh.face_degrees().sum()) * 4.0 ** (levels - 1)
    return float(mesh.n_faces) * 4.0 ** levels


def check_size(mesh, scheme, levels, *, name="levels", limit=None):
    """Raise InvalidInputError if ``levels`` levels of ``scheme`` would make more than
    ``limit`` (default :data:`MAX_FACES`) faces from ``mesh``; refused before any work.
    ``name`` is the option named in the message (the CLI passes ``--levels``)."""
    limit = MAX_FACES if limit is None else limit
    predicted = predicted_faces(mesh, scheme, levels)
    if int(levels) > 0 and predicted > limit:
        raise InvalidInputError(
            f"{name} {int(levels)} would make about {predicted:.3g} faces from "
            f"{mesh.n_faces:,} (the limit is {limit:.0e}); use fewer levels")


def check_feature_angle(feature_angle, name="feature_angle"):
    """Raise InvalidInputError unless ``feature_angle`` is None or a number of degrees in
    (0, 180); ``name`` is the name shown in the message."""
    OPTIONS.check({"feature_angle": feature_angle}, {"feature_angle": name})


def tag_features(mesh, feature_angle):
    """A copy of ``mesh`` whose sharp features are tagged infinitely sharp.

    Parameters
    ----------
    mesh : Mesh
        Compact mesh, any polygons.
    feature_angle : float
        Degrees in (0, 180): interior edges whose two face normals (Newell normals for
        polygons) differ by more than this get ``edge_data["crease"] = inf``.

    Returns
    -------
    Mesh
        Copy with ``edge_data["crease"]`` and ``vertex_data["corner"]`` set: the detected
        edges, and a corner of ``inf`` where three or more infinitely sharp edges (boundary
        edges included) meet. Edges with a crease > 0 and vertices with a corner > 0 keep
        their values (tags in the file win). Faces of zero area never make a feature.

    Raises
    ------
    InvalidInputError
        ``feature_angle`` outside (0, 180).
    """
    from .. import geometry

    check_feature_angle(feature_angle)
    out = mesh.copy()
    ne, nv = out.n_edges, out.n_vertices
    hf = out.he_face.reshape(-1, 2)
    boundary = (hf[:, 0] < 0) | (hf[:, 1] < 0)
    n = geometry.face_normals(out)
    inner = np.flatnonzero(~boundary)
    a, b = n[hf[inner, 0]], n[hf[inner, 1]]
    cosang = np.einsum("ij,ij->i", a, b)
    valid = (np.einsum("ij,ij->i", a, a) > 0) & (np.einsum("ij,ij->i", b, b) > 0)
    feature = np.zeros(ne, bool)
    feature[inner] = valid & (cosang < np.cos(np.radians(float(feature_angle))))
    crease = (np.array(out.edge_data["crease"], np.float64) if "crease" in out.edge_data
              else np.zeros(ne))
    tagged = np.nan_to_num(crease, nan=0.0) > 0
    crease[feature & ~tagged] = np.inf
    sharp = boundary | (crease >= 10)
    ev = out.he_tail.reshape(-1, 2)[sharp]
    n_sharp = np.bincount(ev.ravel(), minlength=nv)
    corner = (np.array(out.vertex_data["corner"], np.float64) if "corner" in out.vertex_data
              else np.zeros(nv))
    corner[(n_sharp >= 3) & ~(np.nan_to_num(corner, nan=0.0) > 0)] = np.inf
    out.edge_data["crease"] = crease
    if (corner > 0).any() or "corner" in out.vertex_data:
        out.vertex_data["corner"] = corner
    return out


def _refuse_pillows(mesh):
    """Raise TopologyError on a pillow of the compact triangle mesh: two triangles on the same
    three vertices. In a valid mesh no two edges join the same two vertices, so such triangles
    share all three edges: a face is (half of) a pillow iff its three twins lie in one face."""
    from ..errors import TopologyError

    _, _, hes = mesh.face_loops()
    other = mesh.he_face[hes ^ 1].reshape(-1, 3)
    pillow = (other[:, 0] == other[:, 1]) & (other[:, 1] == other[:, 2]) & (other[:, 0] >= 0)
    # the later face of each pair, as "faces on the same vertices as an earlier face"
    dup = np.flatnonzero(pillow & (other[:, 0] < np.arange(len(other))))
    if len(dup):
        f = int(dup[0])
        first = int(other[f, 0])
        verts = sorted(mesh.he_tail[hes[3 * f:3 * f + 3]].tolist())
        raise TopologyError(
            f"Loop subdivision cannot refine the pillow of faces {first} and {f} (two "
            f"triangles on the vertices {verts}; {len(dup)} such face(s)): "
            f"its refinement would join two vertices by two edges. Drop the duplicate face "
            f"(repair=True, CLI: --repair) or use scheme='catmull-clark'", )


def _identity(n):
    import scipy.sparse as sp

    return sp.identity(n, format="csr")
