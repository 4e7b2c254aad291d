"""Run the same job through meshkit and the established libraries and compare, side by side.

``mk.crossval.compare(mesh, "simplify", ratio=0.1)`` runs meshkit, pymeshlab (default settings
and ``preservetopology=True``), fast-simplification and igl.qslim on the same input and reports
time, face count, symmetric Hausdorff distance (max and mean, as a fraction of the input's
bounding-box diagonal, from dense surface sampling), smallest angle, share of triangles under 10
degrees, non-manifold edges and folded edges. ``"remesh"`` compares isotropic remeshing with
pymeshlab's ``meshing_isotropic_explicit_remeshing``.

Measures (docs/simplification.md): Hausdorff samples every vertex plus ``samples`` random points
spread over the faces by area, in both directions (input -> output and output -> input), with
exact point-to-triangle distances (libigl's AABB tree). A folded edge is an interior edge whose
two face normals have a dot product below -0.9; a sliver a triangle whose smallest angle is
under 10 degrees; a non-manifold edge an edge with more than two faces or two faces using it in
the same direction.
"""

import time
from dataclasses import dataclass, field

import numpy as np

from .errors import InvalidInputError

__all__ = ["compare", "Comparison", "Row", "hausdorff", "face_list_quality", "sample_surface"]


@dataclass
class Row:
    """One implementation's result."""

    name: str
    seconds: float
    faces: int
    hausdorff_max: float = float("nan")
    hausdorff_mean: float = float("nan")
    min_angle: float = float("nan")
    slivers: float = float("nan")           # share of triangles with min angle < 10 degrees
    nonmanifold_edges: int = 0
    folded_edges: int = 0
    extra: dict = field(default_factory=dict)

    def as_dict(self):
        d = dict(self.__dict__)
        d.update(d.pop("extra"))
        return d


@dataclass
class Comparison:
    operation: str
    input_faces: int
    rows: list

    def row(self, name):
        for r in self.rows:
            if r.name == name:
                return r
        raise KeyError(name)

    def table(self):
        extra_keys = sorted({k for r in self.rows for k in r.extra})
        head = (f"{'implementation':30} {'time s':>8} {'faces':>9} {'H max':>9} {'H mean':>9} "
                f"{'min ang':>8} {'<10deg':>8} {'non-man':>8} {'folded':>7}"
                + "".join(f" {k:>10}" for k in extra_keys))
        lines = [f"{self.operation} of {self.input_faces:,} faces (Hausdorff as a fraction of "
                 f"the input's bounding-box diagonal)", head, "-" * len(head)]
        for r in self.rows:
            lines.append(
                f"{r.name:30} {r.seconds:8.3f} {r.faces:9,d} {r.hausdorff_max:9.2e} "
                f"{r.hausdorff_mean:9.2e} {r.min_angle:8.2f} {100 * r.slivers:7.2f}% "
                f"{r.nonmanifold_edges:8d} {r.folded_edges:7d}"
                + "".join(f" {r.extra.get(k, float('nan')):10.3f}" for k in extra_keys))
        return "\n".join(lines)

    def __str__(self):
        return self.table()


# ---------------------------------------------------------------------------------------------
# measures on plain face lists (so every library's output is judged the same way)
# ---------------------------------------------------------------------------------------------

def sample_surface(vertices, faces, n, seed=0):
    """The vertices plus ``n`` points spread uniformly (by area) over the triangles."""
    rng = np.random.default_rng(seed)
    p = vertices[faces]
    area = 0.5 * np.linalg.norm(np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]), axis=1)
    if n <= 0 or len(faces) == 0 or not np.isfinite(area.sum()) or area.sum() <= 0:
        return vertices.copy()
    f = rng.choice(len(faces), size=n, p=area / area.sum())
    r1, r2 = rng.random(n), rng.random(n)
    s = np.sqrt(r1)
    w = np.stack([1 - s, s * (1 - r2), s * r2], axis=1)
    pts = np.einsum("ij,ijk->ik", w, p[f])
    return np.concatenate([vertices, pts])


def _distances(points, vertices, faces):
    """Distance of each point to the triangles, or to the vertices when there are none."""
    if len(points) == 0:
        return np.zeros(0)
    if len(faces) == 0:
        from scipy.spatial import cKDTree

        return cKDTree(vertices).query(points)[0]
    import igl

    d2 = igl.point_mesh_squared_distance(np.ascontiguousarray(points, np.float64),
                                         np.ascontiguousarray(vertices, np.float64),
                                         np.ascontiguousarray(faces, np.int64))[0]
    return np.sqrt(np.maximum(d2, 0.0))


def hausdorff(a, b, samples=100_000, seed=0):
    """Symmetric Hausdorff distance between two triangle soups ``a`` and ``b`` (each a
    (vertices, faces) pair): (max, mean) over both directions, relative to a's bounding-box
    diagonal. Uses every vertex plus ``samples`` area-uniform points per side; NaN when either
    side has no triangle (there is no surface to measure against).

    Defined for every finite input: b's vertices that no face uses are left out, zero-area
    triangles contribute their vertices, a zero diagonal (a single point) measures in absolute
    units, and coordinates of any magnitude work (both sides are rescaled by the same power of
    two first, which is exact, so squared distances neither overflow nor underflow).

    Raises
    ------
    InvalidInputError
        Non-finite coordinates, or faces that are not (n, 3) in-range vertex indices.
    """
    from .errors import InvalidInputError
    from .geometry import diagonal_length

    sides = []
    for name, (v, f) in (("a", a), ("b", b)):
        v = np.asarray(v, np.float64).reshape(-1, 3)
        f = np.asarray(f, np.int64)
        f = f.reshape(-1, 3) if f.size else np.zeros((0, 3), np.int64)
        if not np.isfinite(v).all():
            raise InvalidInputError(f"hausdorff: mesh {name} has non-finite coordinates")
        if f.size and (f.min() < 0 or f.max() >= len(v)):
            raise InvalidInputError(f"hausdorff: mesh {name} has faces with out-of-range indices")
        sides.append((v, f))
    (va, fa), (vb, fb) = sides
    if len(fa) == 0 or len(fb) == 0:
        return float("nan"), float("nan")
    used_b = np.unique(fb.ravel())
    vb = vb[used_b]
    fb = np.searchsorted(used_b, fb)
    diag = diagonal_length(va.min(axis=0), va.max(axis=0)) or 1.0
    span = max(diag, float(np.abs(va).max()), float(np.abs(vb).max()))
    scale = 1.0
    if span > 1e50 or 0 < span < 1e-50:
        scale = float(2.0 ** -int(np.round(np.log2(span))))
    va, vb, diag = va * scale, vb * scale, diag * scale
    dab = _distances(sample_surface(va, fa, samples, seed), vb, fb)
    dba = _distances(sample_surface(vb, fb, samples, seed + 1), va, fa)
    return (float(max(dab.max(), dba.max()) / diag),
            float(0.5 * (dab.mean() + dba.mean()) / diag))


def face_list_quality(vertices, faces):
    """(min angle in degrees, share of triangles under 10 degrees, non-manifold edges, folded
    edges) of a triangle list, computed without assuming it is manifold."""
    p = vertices[faces]
    ang = []
    for i in range(3):
        u = p[:, (i + 1) % 3] - p[:, i]
        v = p[:, (i + 2) % 3] - p[:, i]
        ang.append(np.degrees(np.arctan2(np.linalg.norm(np.cross(u, v), axis=1),
                                         np.einsum("ij,ij->i", u, v))))
    min_ang = np.min(np.stack(ang, 1), axis=1)
    # edges
    e = np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]])
    fid = np.tile(np.arange(len(faces)), 3)
    key_dir = e[:, 0].astype(np.int64) * (len(vertices) + 1) + e[:, 1]
    lo, hi = np.minimum(e[:, 0], e[:, 1]), np.maximum(e[:, 0], e[:, 1])
    key = lo.astype(np.int64) * (len(vertices) + 1) + hi
    uk, inv, cnt = np.unique(key, return_inverse=True, return_counts=True)
    dk, dcnt = np.unique(key_dir, return_counts=True)
    same_direction = np.unique(key[np.isin(key_dir, dk[dcnt > 1])])
    nonmanifold = len(np.union1d(uk[cnt > 2], same_direction))
    n = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
    ln = np.linalg.norm(n, axis=1, keepdims=True)
    n = np.where(ln > 0, n / np.where(ln > 0, ln, 1), 0)
    order = np.argsort(inv, kind="stable")
    inv_s = inv[order]
    start = np.searchsorted(inv_s, np.arange(len(uk)))
    two = np.flatnonzero(cnt == 2)
    f1 = fid[order[start[two]]]
    f2 = fid[order[start[two] + 1]]
    folded = int(np.count_nonzero(np.einsum("ij,ij->i", n[f1], n[f2]) < -0.9))
    return (float(min_ang.min()) if len(min_ang) else float("nan"),
            float(np.mean(min_ang < 10.0)) if len(min_ang) else float("nan"),
            nonmanifold, folded)


def _row(name, seconds, v, f, reference, samples):
    f = np.asarray(f, np.int64)
    v = np.asarray(v, np.float64)
    hmax, hmean = hausdorff(reference, (v, f), samples=samples)
    min_ang, sliv, nm, fold = face_list_quality(v, f)
    return Row(name, seconds, len(f), hmax, hmean, min_ang, sliv, nm, fold)


# ---------------------------------------------------------------------------------------------
# runners
# ---------------------------------------------------------------------------------------------

def _run_simplify(name, v, f, target, params):
    if name == "meshkit":
        import meshkit as mk

        mesh = mk.Mesh.from_faces(v, f)
        t0 = time.perf_counter()
        out = mk.simplify(mesh, target_faces=target, **params)
        dt = time.perf_counter() - t0
        ov, of = out.to_faces()
        return dt, ov, of
    if name.startswith("pymeshlab"):
        import pymeshlab

        ms = pymeshlab.MeshSet()
        ms.add_mesh(pymeshlab.Mesh(v, f))
        kwargs = {"targetfacenum": int(target)}
        if "preservetopology" in name:
            kwargs["preservetopology"] = True
        t0 = time.perf_counter()
        ms.meshing_decimation_quadric_edge_collapse(**kwargs)
        dt = time.perf_counter() - t0
        c = ms.current_mesh()
        return dt, c.vertex_matrix(), c.face_matrix()
    if name == "fast-simplification":
        import fast_simplification

        t0 = time.perf_counter()
        ov, of = fast_simplification.simplify(v, f, target_reduction=1.0 - target / len(f))
        return time.perf_counter() - t0, ov, of
    if name == "igl.qslim":
        import igl

        t0 = time.perf_counter()
        res = igl.qslim(np.asfortranarray(v), np.asfortranarray(f, dtype=np.int32), int(target))
        dt = time.perf_counter() - t0
        return dt, res[0], res[1]
    raise InvalidInputError(f"unknown implementation {name!r}")


_SIMPLIFY_AGAINST = {
    "pymeshlab": ["pymeshlab", "pymeshlab preservetopology"],
    "fast-simplification": ["fast-simplification"],
    "libigl": ["igl.qslim"],
}


def compare(mesh, operation="simplify", against=None, *, samples=100_000, **params):
    """Run ``operation`` through meshkit and the libraries named in ``against``.

    Parameters
    ----------
    mesh : Mesh
        Input (triangulated first if it has polygons).
    operation : {"simplify", "remesh"}
    against : str or sequence of {"pymeshlab", "fast-simplification", "libigl"}, optional
        Default: all that apply to the operation. For simplification "pymeshlab" runs both its default settings and
        ``preservetopology=True``, "libigl" runs igl.qslim; for remeshing only "pymeshlab"
        applies (``meshing_isotropic_explicit_remeshing`` at the same target length and
        iterations, ``featuredeg`` from ``feature_angle``).
    samples : int
        Random surface samples per direction for the Hausdorff distance (plus all vertices).
    **params
        simplify: ``ratio`` or ``target_faces``, and options of :func:`meshkit.simplify`
        (applied to meshkit only); remesh: options of :func:`meshkit.remesh`.

    Returns
    -------
    Comparison
        ``.rows`` (one :class:`Row` per implementation, meshkit first), ``.table()``.
    """
    if against is None:
        against = (("pymeshlab", "fast-simplification", "libigl") if operation == "simplify"
                   else ("pymeshlab",))
    if isinstance(against, str):
        against = (against,)
    work = mesh if mesh.is_triangle_mesh() else mesh.triangulate()
    v, f = work.to_faces()
    reference = (v, np.asarray(f, np.int64))
    rows = []
    if operation == "simplify":
        ratio = params.pop("ratio", None)
        target = params.pop("target_faces", None)
        if (ratio is None) == (target is None):
            raise InvalidInputError("give exactly one of ratio and target_faces")
        target = int(round(ratio * len(f))) if target is None else int(target)
        names = ["meshkit"]
        for a in against:
            if a not in _SIMPLIFY_AGAINST:
                raise InvalidInputError(f"against must be among {sorted(_SIMPLIFY_AGAINST)}")
            names += _SIMPLIFY_AGAINST[a]
        for name in names:
            dt, ov, of = _run_simplify(name, v, f, target, params if name == "meshkit" else {})
            rows.append(_row(name, dt, ov, of, reference, samples))
    elif operation == "remesh":
        from .remesh import compare_remesh

        rows = compare_remesh(work, against, reference, samples, params, _row)
    else:
        raise InvalidInputError(f"operation must be 'simplify' or 'remesh', got {operation!r}")
    return Comparison(operation, len(f), rows)
