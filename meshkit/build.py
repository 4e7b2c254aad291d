"""Half-edge arrays from faces (and faces from half-edge arrays).

:func:`build_arrays` does the work of :meth:`Mesh.from_faces <meshkit.mesh.Mesh.from_faces>`
and returns plain arrays (a :class:`MeshArrays`); the Mesh wraps them. This module sits below
:mod:`meshkit.mesh` and never imports it (docs/conventions.md, "Package layering").

The work is done by numba kernels in :mod:`meshkit._kernels.build`: directed edges are bucketed by
their lower vertex with a counting sort, so both directions of an edge meet in one small bucket;
corners are grouped into fans around each vertex with a union-find (only when repairing or
reporting), and the arrays are written in one pass over the faces. No kernel makes a per-corner
next/previous array: each walks the faces through ``face_start``. Nothing loops over faces in
Python.
"""

from dataclasses import dataclass, field

import numpy as np

from .errors import InvalidInputError, NonManifoldError

__all__ = ["build_arrays", "MeshArrays", "BuildInfo", "flatten_faces", "faces_of"]

INDEX = np.int32


@dataclass
class BuildInfo:
    """What ``Mesh.from_faces(..., repair=True)`` changed.

    Attributes
    ----------
    dropped_faces : (k,) int
        Input faces removed for having fewer than 3 distinct vertices.
    cut_edges : list of (int, int)
        Input vertex pairs of edges the surface was cut open along (non-manifold or
        inconsistently oriented edges, and edges that would otherwise be doubled).
    vertex_origin : (n_vertices,) int
        Input vertex of each mesh vertex: identity, then the copies made by splitting
        non-manifold vertices.
    face_origin : (n_faces,) int
        Input face of each mesh face.
    corner_origin : (n_corners,) int
        Input corner (flat face-order index) of each kept corner.
    """

    dropped_faces: np.ndarray
    cut_edges: list
    vertex_origin: np.ndarray
    face_origin: np.ndarray
    corner_origin: np.ndarray
    messages: list = field(default_factory=list)

    @property
    def changed(self):
        return bool(self.messages)

    def __str__(self):
        return "; ".join(self.messages) if self.messages else "no repairs needed"


@dataclass
class MeshArrays:
    """A compact half-edge mesh as plain arrays: what :func:`build_arrays` and
    :func:`meshkit.triangulate.triangulate_arrays` return and ``Mesh._from_build`` wraps.

    Attributes
    ----------
    positions : (n_vertices, 3) float64
    he_next, he_prev, he_tail, he_face : (n_halfedges,) int32
    v_he : (n_vertices,) int32
    f_he : (n_faces,) int32
    vertex_data, edge_data, face_data, corner_data : dict of name -> ndarray
        Attributes with one row per vertex / edge / face / halfedge.
    build_info : BuildInfo or None
        What a repairing build changed.
    """

    positions: np.ndarray
    he_next: np.ndarray
    he_prev: np.ndarray
    he_tail: np.ndarray
    he_face: np.ndarray
    v_he: np.ndarray
    f_he: np.ndarray
    vertex_data: dict = field(default_factory=dict)
    edge_data: dict = field(default_factory=dict)
    face_data: dict = field(default_factory=dict)
    corner_data: dict = field(default_factory=dict)
    build_info: "BuildInfo | None" = None


def _index_array(a, what):
    """An array of vertex indices as int64, or InvalidInputError (strings, None, fractions,
    NaN/inf, booleans). Range checks come later."""
    if a.dtype.kind in "iu":
        return a
    if a.dtype.kind == "f":
        with np.errstate(invalid="ignore"):
            integral = np.isfinite(a) & (np.mod(a, 1) == 0)
        if not integral.all():
            bad = a.ravel()[np.flatnonzero(~integral.ravel())[0]]
            raise InvalidInputError(f"{what} must hold integer vertex indices; got {bad.item()!r}")
        return a
    if a.size == 0:
        return a.astype(np.int64)
    kind = {"U": "strings", "S": "bytes", "b": "booleans", "O": "Python objects",
            "c": "complex numbers"}.get(a.dtype.kind, f"dtype {a.dtype}")
    raise InvalidInputError(f"{what} must hold integer vertex indices, not {kind}")


def _clip_list(vals, limit=12):
    vals = list(vals)
    if len(vals) <= limit:
        return vals
    return vals[:limit] + [f"... {len(vals)} vertices in all"]


def flatten_faces(faces, n_vertices):
    """Faces as (corners, face_start): int32 flat vertex indices and int64 offsets.

    Sizes are taken from the index arrays themselves, never from ``len()`` of the caller's
    objects, so a face whose ``len`` disagrees with its number of values (an (3, 0) array)
    cannot desynchronize the offsets.

    Raises InvalidInputError for bad shapes, non-integer values and out-of-range indices.
    """
    if isinstance(faces, (str, bytes)) or faces is None or np.isscalar(faces):
        raise InvalidInputError(f"faces must be an (n_faces, k) array or a list of index "
                                f"sequences, not {type(faces).__name__}")
    if isinstance(faces, np.ndarray) and faces.dtype != object:
        if faces.ndim == 1 and faces.size == 0:
            return np.empty(0, INDEX), np.zeros(1, np.int64)
        if faces.ndim != 2:
            raise InvalidInputError(f"faces must be an (n_faces, k) array or a list of index "
                                    f"sequences; got an array of shape {faces.shape}")
        faces = _index_array(faces, "faces")
        n, k = faces.shape
        corners = faces.ravel()
        face_start = np.arange(n + 1, dtype=np.int64) * k
    else:
        try:
            faces = list(faces)
        except TypeError:
            raise InvalidInputError(f"faces must be an (n_faces, k) array or a list of index "
                                    f"sequences, not {type(faces).__name__}") from None
        arrays = []
        for f in faces:   # one np.asarray per face: the caller's objects, not a computation
            if isinstance(f, (str, bytes)) or f is None:
                arr = np.asarray([f], dtype=object)
            else:
                try:
                    arr = np.asarray(f)
                except ValueError:   # ragged nested sequences
                    arr = np.asarray([None], dtype=object)
            if arr.ndim != 1:
                i = len(arrays)
                raise InvalidInputError(
                    f"face {i} must be a flat sequence of vertex indices; got "
                    + (f"a scalar ({f!r})" if arr.ndim == 0 else f"an array of shape {arr.shape}"))
            arrays.append(arr)
        sizes = np.fromiter((a.size for a in arrays), dtype=np.int64, count=len(arrays))
        face_start = np.zeros(len(arrays) + 1, np.int64)
        np.cumsum(sizes, out=face_start[1:])
        if len(arrays) == 0:
            return np.empty(0, INDEX), face_start
        nonempty = [a for a in arrays if a.size]
        for i, a in enumerate(arrays):
            if a.size and a.dtype.kind not in "iuf":
                _index_array(a, f"face {i}")
        corners = np.concatenate(nonempty) if nonempty else np.empty(0, np.int64)
        if corners.dtype.kind == "f":
            try:
                _index_array(corners, "faces")
            except InvalidInputError:
                bad = np.flatnonzero(~(np.isfinite(corners) & (np.mod(np.nan_to_num(corners), 1)
                                                                == 0)))[0]
                f = int(np.searchsorted(face_start, bad, side="right") - 1)
                raise InvalidInputError(f"face {f} must hold integer vertex indices; got "
                                        f"{corners[bad].item()!r}") from None
    if corners.size:
        lo, hi = corners.min(), corners.max()
        if lo < 0 or hi >= n_vertices:
            bad = int(np.flatnonzero((corners < 0) | (corners >= n_vertices))[0])
            f = int(np.searchsorted(face_start, bad, side="right") - 1)
            val = corners[bad]
            val = int(val) if np.isfinite(val) else val
            raise InvalidInputError(
                f"face {f} refers to vertex {val}, but there are {n_vertices} "
                f"vertices" + (f" (indices 0..{n_vertices - 1})" if n_vertices else ""))
    return np.ascontiguousarray(corners, dtype=INDEX), face_start


def _positions(vertices):
    if vertices is None or isinstance(vertices, (str, bytes)):
        raise InvalidInputError(f"vertices must be an (n, 3) array of numbers, not "
                                f"{type(vertices).__name__}")
    try:
        v = np.asarray(vertices, dtype=np.float64)
    except (ValueError, TypeError) as exc:
        raise InvalidInputError(f"vertices must be an (n, 3) array of numbers ({exc})") from None
    if v.ndim != 2 or v.shape[1] not in (2, 3):
        if v.size == 0:
            return np.zeros((0, 3))
        raise InvalidInputError(f"vertices must be an (n, 3) array, got shape {v.shape}")
    if v.shape[1] == 2:
        v = np.column_stack([v, np.zeros(len(v))])
    if not np.isfinite(v).all():
        bad = int(np.flatnonzero(~np.isfinite(v).all(axis=1))[0])
        raise InvalidInputError(f"vertex {bad} has a non-finite coordinate {v[bad].tolist()}")
    return np.ascontiguousarray(v)


def _duplicate_faces(corners, face_start):
    """Faces whose vertex set equals an earlier face's (either orientation): (k,) int face
    indices, first copies excluded. Grouped by face size, sorted rows, np.unique: n log n."""
    sizes = np.diff(face_start)
    dup = []
    for k in np.unique(sizes):
        ids = np.flatnonzero(sizes == k)
        if len(ids) < 2:
            continue
        rows = np.sort(corners[face_start[ids][:, None] + np.arange(k)], axis=1)
        _, first = np.unique(rows, axis=0, return_index=True)
        keep = np.zeros(len(ids), bool)
        keep[first] = True
        dup.append(ids[~keep])
    return np.sort(np.concatenate(dup)) if dup else np.empty(0, np.int64)


def _edge_problem_message(tail, head, problems):
    parts = []
    for i in problems[:3]:
        u, v = int(tail[i]), int(head[i])
        same = int(np.count_nonzero((tail == u) & (head == v)))
        opp = int(np.count_nonzero((tail == v) & (head == u)))
        if same + opp > 2:
            parts.append(f"edge ({u}, {v}) is shared by {same + opp} faces")
        else:
            parts.append(f"edge ({u}, {v}) is used twice in the same direction "
                         f"(inconsistent orientation)")
    n = len(problems)
    more = f" (and {n - 3} more)" if n > 3 else ""
    return (f"non-manifold input: {n} bad edge{'s' if n > 1 else ''}: "
            + "; ".join(parts) + more + ". Load with repair=True (CLI: --repair) to cut the surface "
            "open there.")


def _next_corners(face_start, n_corners):
    """(n_corners,) int64: the next corner of every corner inside its face."""
    nxt = np.arange(1, n_corners + 1, dtype=np.int64)
    ends = face_start[1:] > face_start[:-1]
    nxt[face_start[1:][ends] - 1] = face_start[:-1][ends]
    return nxt


def _repair_fans(kb, corners, face_start, twin, n_in_vertices, messages, problems, scratch):
    """Split vertices into one copy per fan, re-pairing edges between the copies, until the
    pairing and the fans agree; returns (fan vertex of every corner, origin of every extra
    vertex, number of corners left unpaired).

    Each round pairs directed edges by their current (fan) vertices, leaving every non-manifold
    group unpaired, then regroups corners into fans. New pairs join corners of one fan only and
    dropped pairs can only split fans, so the fan partition refines monotonically and the loop
    ends; at its fixed point every vertex is a single fan and no two edges join the same pair
    of vertices (two unpaired halfedges u->v at u would be two outgoing fan ends of one fan).
    """
    n_corners = len(corners)
    fan_vertex = np.empty(n_corners, INDEX)
    extra = kb.vertex_fans(corners, face_start, twin, n_in_vertices, fan_vertex)
    n_fans = n_in_vertices + len(extra)
    while True:
        _, n_unpaired = kb.pair_halfedges(fan_vertex, face_start, n_fans, twin, problems,
                                          scratch)
        extra = kb.vertex_fans(corners, face_start, twin, n_in_vertices, fan_vertex)
        if n_in_vertices + len(extra) == n_fans:
            break
        n_fans = n_in_vertices + len(extra)
    if len(extra):
        messages.append(f"split {len(np.unique(extra))} non-manifold vertex(es) into "
                        f"{len(extra)} extra vertex copies")
    return fan_vertex, extra, n_unpaired


def build_arrays(vertices, faces, *, repair=False, vertex_data=None, face_data=None,
                 corner_data=None):
    """The half-edge arrays of the mesh on ``faces`` (what :meth:`Mesh.from_faces` wraps).

    Parameters
    ----------
    vertices, faces, repair, vertex_data, face_data, corner_data
        As for :meth:`Mesh.from_faces <meshkit.mesh.Mesh.from_faces>`.

    Returns
    -------
    MeshArrays
        Compact connectivity (no tombstones), positions and the attributes mapped onto the
        mesh's vertices, faces and halfedges; ``build_info`` is set when ``repair``.

    Raises
    ------
    InvalidInputError, NonManifoldError
        As :meth:`Mesh.from_faces` documents.
    """
    from ._kernels import build as kb

    positions = _positions(vertices)
    n_in_vertices = len(positions)
    corners, face_start = flatten_faces(faces, n_in_vertices)
    n_in_faces = len(face_start) - 1
    n_in_corners = len(corners)
    messages = []
    kept_faces = np.arange(n_in_faces)
    kept_corners = np.arange(n_in_corners)
    dropped = np.empty(0, np.int64)

    flags = np.empty(n_in_faces, np.int8)
    n_bad = kb.face_flags(corners, face_start, np.empty(0, np.int64), flags)
    if n_bad < 0:   # a face of more than 8 corners: check with per-vertex stamps
        n_bad = kb.face_flags(corners, face_start, np.full(n_in_vertices, -1, np.int64), flags)
    if n_bad and not repair:
        f = int(np.flatnonzero(flags)[0])
        verts = corners[face_start[f]:face_start[f + 1]].tolist()
        why = "has fewer than 3 vertices" if flags[f] == 1 else "repeats a vertex"
        raise NonManifoldError(
            f"face {f} {why} ({_clip_list(verts)}); {n_bad} such face{'s' if n_bad > 1 else ''} "
            f"in all. Load with repair=True (CLI: --repair) to drop them.", vertices=verts[:10])
    if repair:
        if n_bad:
            corners, face_start, kept_corners, kept_faces = kb.clean_faces(
                corners, face_start, n_in_vertices)
            dropped = np.setdiff1d(np.arange(n_in_faces), kept_faces)
            if len(dropped):
                messages.append(f"dropped {len(dropped)} degenerate face(s)")
            if n_bad > len(dropped):
                messages.append(f"removed repeated vertices from {n_bad - len(dropped)} face(s)")
        # faces on the same vertex set as an earlier one (a doubled face, or a "pillow" of two
        # opposite triangles): keep the first copy, as pymeshlab's remove_duplicate_faces does
        dup = _duplicate_faces(corners, face_start)
        if len(dup):
            keep = np.ones(len(face_start) - 1, bool)
            keep[dup] = False
            sizes = np.diff(face_start)
            ckeep = np.repeat(keep, sizes)
            corners, kept_corners = corners[ckeep], kept_corners[ckeep]
            kept_faces = kept_faces[keep]
            face_start = np.zeros(int(keep.sum()) + 1, np.int64)
            np.cumsum(sizes[keep], out=face_start[1:])
            dropped = np.union1d(dropped, np.setdiff1d(np.arange(n_in_faces), kept_faces))
            messages.append(f"dropped {len(dup)} duplicate face(s) (same vertices as an "
                            f"earlier face)")

    n_corners = len(corners)
    twin = np.empty(n_corners, INDEX)
    problem_buf = np.empty(n_corners, INDEX)   # np.empty: pages are touched only if written
    scratch = np.empty(2 * n_corners, INDEX)   # the edge buckets, later the corner halfedges
    n_problems, n_unpaired = kb.pair_halfedges(corners, face_start, n_in_vertices, twin,
                                               problem_buf, scratch)
    cut = []
    if n_problems:
        problems = problem_buf[:n_problems].copy()
        head = corners[_next_corners(face_start, n_corners)]
        if not repair:
            raise NonManifoldError(_edge_problem_message(corners, head, problems),
                                   edges=[(int(corners[i]), int(head[i])) for i in problems[:10]])
        cut = [(int(corners[i]), int(head[i])) for i in problems]
        messages.append(f"cut the surface open along {n_problems} non-manifold edge(s)")

    if repair:
        tail, extra, n_unpaired = _repair_fans(kb, corners, face_start, twin, n_in_vertices,
                                               messages, problem_buf, scratch)
    else:
        tail, extra = corners, np.empty(0, INDEX)
    n_vertices = n_in_vertices + len(extra)

    n_edges = (n_corners + n_unpaired) // 2
    n_faces = len(face_start) - 1
    he_next = np.empty(2 * n_edges, INDEX)
    he_prev = np.empty(2 * n_edges, INDEX)
    he_tail = np.empty(2 * n_edges, INDEX)
    he_face = np.empty(2 * n_edges, INDEX)
    v_he = np.full(n_vertices, -1, INDEX)
    f_he = np.empty(n_faces, INDEX)
    corner_he = scratch[:n_corners]   # the buckets are done with
    n_bad = kb.assemble(tail, face_start, twin, n_vertices, he_next, he_prev, he_tail, he_face,
                        v_he, f_he, corner_he)
    if n_bad == 0 and not repair:
        n_bad = kb.count_bad_fans(he_next, he_tail, v_he)
    if n_bad:
        # only reachable without repair (repair splits every vertex into single fans)
        fan_vertex = np.empty(n_corners, INDEX)
        extra = kb.vertex_fans(corners, face_start, twin, n_in_vertices, fan_vertex)
        vs = np.unique(extra)
        raise NonManifoldError(
            f"non-manifold input: {len(vs)} vertex(es) where faces meet in several fans, e.g. "
            f"vertex {', '.join(map(str, vs[:5].tolist()))}. Load with repair=True (CLI: --repair) to split them.",
            vertices=vs[:10].tolist())
    vertex_origin = None
    if repair or vertex_data or len(extra):
        vertex_origin = np.concatenate([np.arange(n_in_vertices), extra]).astype(np.int64)
    if len(extra):
        positions = positions[vertex_origin]
    v_attrs, f_attrs, c_attrs = {}, {}, {}
    if vertex_data:
        for name, arr in vertex_data.items():
            arr = np.asarray(arr)
            if len(arr) != n_in_vertices:
                raise InvalidInputError(f"vertex attribute {name!r} has {len(arr)} rows for "
                                        f"{n_in_vertices} vertices")
            v_attrs[name] = arr[vertex_origin]
    if face_data:
        for name, arr in face_data.items():
            arr = np.asarray(arr)
            if len(arr) != n_in_faces:
                raise InvalidInputError(f"face attribute {name!r} has {len(arr)} rows for "
                                        f"{n_in_faces} faces")
            f_attrs[name] = arr[kept_faces]
    if corner_data:
        for name, arr in corner_data.items():
            arr = np.asarray(arr)
            if len(arr) != n_in_corners:
                raise InvalidInputError(f"corner attribute {name!r} has {len(arr)} rows for "
                                        f"{n_in_corners} face corners")
            full = np.zeros((2 * n_edges,) + arr.shape[1:], dtype=arr.dtype)
            full[corner_he] = arr[kept_corners]
            c_attrs[name] = full
    info = None
    if repair:
        info = BuildInfo(dropped_faces=dropped, cut_edges=cut, vertex_origin=vertex_origin,
                         face_origin=np.asarray(kept_faces, np.int64),
                         corner_origin=np.asarray(kept_corners, np.int64), messages=messages)
    return MeshArrays(positions, he_next, he_prev, he_tail, he_face, v_he, f_he,
                      vertex_data=v_attrs, face_data=f_attrs, corner_data=c_attrs,
                      build_info=info)


def faces_of(positions, v_dead, he_tail, offsets, halfedges):
    """Positions and faces of the live elements, renumbered compactly (the work of
    :meth:`Mesh.to_faces <meshkit.mesh.Mesh.to_faces>`).

    Parameters
    ----------
    positions : (n_vertex_slots, 3) float64
    v_dead : (n_vertex_slots,) bool
    he_tail : (n_halfedge_slots,) int32
    offsets : (n_faces + 1,) int64
    halfedges : (n_corners,) int32
        The live faces' corners in CSR form (``Mesh.face_loops()``).

    Returns
    -------
    vertices : (n_vertices, 3) float64
    faces : (n_faces, k) int32 array when all faces have k sides, else a list of (k_i,) arrays
    """
    v_live = ~v_dead
    vmap = np.cumsum(v_live) - 1
    corners = vmap[he_tail[halfedges]].astype(INDEX)
    verts = positions[v_live].copy()
    deg = np.diff(offsets)
    if len(deg) and deg.min() == deg.max():
        return verts, corners.reshape(len(deg), int(deg[0]))
    if len(deg) == 0:
        return verts, np.empty((0, 3), INDEX)
    return verts, np.split(corners, offsets[1:-1])
