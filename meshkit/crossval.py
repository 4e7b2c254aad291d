"""Run the same job through meshkit and the established libraries and compare, side by side.

``mk.crossval.compare(mesh, operation, against=..., **params)`` with ``operation`` one of

- ``"loop"``: meshkit (Loop 1987 weights) against pymeshlab (``threshold=PureValue(0)``, else
  it splits only long edges) and trimesh, which use the same weights, and meshkit with
  ``weights="warren"`` against ``igl.loop``, which uses Warren's;
- ``"catmull-clark"``: meshkit against pymeshlab (quads recovered with ``polygonal_face_list``;
  its vertex rule differs from OpenSubdiv's) and against OpenSubdiv itself through the
  ``osd_ref`` oracle when it is built (``$MESHKIT_OSD_REF``, ``../shared/tools/osd_ref`` or
  ``PATH``);
- ``"simplify"``: meshkit against pymeshlab (default settings and ``preservetopology=True``),
  fast-simplification and ``igl.qslim``, at the same face budget;
- ``"remesh"``: meshkit against pymeshlab's isotropic remeshing at the same absolute target
  length, iterations and feature angle.

Each library and operation is one small adapter function (registered with :func:`adapter`),
so a new library is one function. Parameters are validated once, before anything runs, by the
operation's own validator (``meshkit.simplify.check_options``, ``meshkit.remesh.check_options``,
``meshkit.subdivision.check_options``), so compare refuses exactly what the operation refuses,
with the same message.

Measures, computed the same way for every row from its plain face list: time, faces, the
largest vertex deviation from the meshkit row with the same rules after matching vertices by
position (subdivision), symmetric Hausdorff distance to the input (max and mean; every vertex
plus ``samples`` area-uniform points per side, exact point-to-triangle distances with libigl's
AABB tree), smallest corner angle, share of faces whose smallest angle is under 10 degrees,
non-manifold edges (more than two faces, or two faces using it in the same direction), folded
edges (two face normals with a dot product below -0.9), and for remeshing the valence-6 share of
interior vertices, the edge-length coefficient of variation and the mean edge length over the
target. Distances are fractions of the input's bounding-box diagonal.
"""

import os
import shutil
import subprocess
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ._options import Option, OptionChecker, OptionSpec, defaults
from .errors import InvalidInputError

__all__ = ["compare", "check_params", "Comparison", "Row", "hausdorff", "face_list_quality",
           "sample_surface", "adapter", "OPERATIONS", "AGAINST", "find_osd_oracle"]

OPERATIONS = ("loop", "catmull-clark", "simplify", "remesh")

# library name (the ``against`` vocabulary) -> implementations it contributes, per operation
AGAINST = {
    "loop": {"pymeshlab": ["pymeshlab"], "trimesh": ["trimesh"], "libigl": ["igl.loop"]},
    "catmull-clark": {"pymeshlab": ["pymeshlab"], "opensubdiv": ["opensubdiv"]},
    "simplify": {"pymeshlab": ["pymeshlab", "pymeshlab preservetopology"],
                 "fast-simplification": ["fast-simplification"], "libigl": ["igl.qslim"]},
    "remesh": {"pymeshlab": ["pymeshlab"]},
}

# rows whose rules coincide: implementation -> the meshkit row it must equal (subdivision)
SAME_RULES = {
    ("loop", "pymeshlab"): "meshkit",
    ("loop", "trimesh"): "meshkit",
    ("loop", "igl.loop"): "meshkit warren",
    ("catmull-clark", "opensubdiv"): "meshkit",
    ("catmull-clark", "pymeshlab"): "meshkit",   # face and edge points only: see docs
}

_PARAMS = {
    "loop": ("levels", "boundary", "crease_rule", "feature_angle"),
    "catmull-clark": ("levels", "boundary", "crease_rule", "feature_angle"),
    "simplify": ("ratio", "target_faces", "placement", "preserve_boundary", "preserve_creases",
                 "preserve_seams", "boundary_weight", "max_normal_deviation", "min_quality"),
    "remesh": ("edge_length", "iterations", "feature_angle", "preserve_boundary",
               "preserve_creases", "project", "adaptive"),
}

# The rules of compare's own options (the operation's options are the operation's rules)
OPTIONS = OptionSpec("compare", {
    "operation": Option("choice", choices=OPERATIONS),
    "samples": Option("int", low=0),
})

_MODULES = {"pymeshlab": "pymeshlab", "trimesh": "trimesh", "libigl": "igl",
            "fast-simplification": "fast_simplification"}


@dataclass
class Row:
    """One implementation's result (distances as fractions of the input's diagonal)."""

    name: str
    seconds: float
    faces: int
    hausdorff_max: float = float("nan")
    hausdorff_mean: float = float("nan")
    min_angle: float = float("nan")
    slivers: float = float("nan")           # share of faces with min angle < 10 degrees
    nonmanifold_edges: int = 0
    folded_edges: int = 0
    extra: dict = field(default_factory=dict)

    def as_dict(self):
        d = dict(self.__dict__)
        d.update(d.pop("extra"))
        return d


# extra columns, in table order; "max dev" goes right after the face count
_EXTRA_FORMAT = {"max dev": ".1e", "valence 6": ".3f", "edge CV": ".3f", "edge/target": ".3f"}


@dataclass
class Comparison:
    """Rows of one comparison, meshkit first; ``.table()`` formats them."""

    operation: str
    input_faces: int
    rows: list
    params: dict = field(default_factory=dict)

    def row(self, name):
        for r in self.rows:
            if r.name == name:
                return r
        raise KeyError(name)

    def _columns(self):
        keys = [k for k in _EXTRA_FORMAT if any(k in r.extra for r in self.rows)]
        lead = [k for k in keys if k == "max dev"]
        return lead, [k for k in keys if k != "max dev"]

    def table(self):
        lead, tail = self._columns()
        head = (f"{'implementation':28} {'time s':>8} {'faces':>9}"
                + "".join(f" {k:>10}" for k in lead)
                + f" {'H max':>9} {'H mean':>9} {'min ang':>8} {'<10deg':>8} {'non-man':>8}"
                  f" {'folded':>7}" + "".join(f" {k:>11}" for k in tail))
        shown = ", ".join(f"{k}={v}" for k, v in self.params.items())
        lines = [f"{self.operation} of {self.input_faces:,} faces"
                 + (f" ({shown})" if shown else "")
                 + "; distances as fractions of the input's bounding-box diagonal",
                 head, "-" * len(head)]
        for r in self.rows:
            dev = "".join(f" {r.extra[k]:10.2e}" if k in r.extra else f" {'':>10}"
                          for k in lead)
            lines.append(
                f"{r.name:28} {r.seconds:8.3f} {r.faces:9,d}{dev} {r.hausdorff_max:9.2e} "
                f"{r.hausdorff_mean:9.2e} {r.min_angle:8.2f} {100 * r.slivers:7.2f}% "
                f"{r.nonmanifold_edges:8d} {r.folded_edges:7d}"
                + "".join(f" {r.extra.get(k, float('nan')):11.3f}" for k in tail))
        return "\n".join(lines)

    def markdown(self):
        """The table as GitHub markdown."""
        lead, tail = self._columns()
        cols = (["implementation", "time s", "faces"] + lead
                + ["H max", "H mean", "min angle", "< 10 deg", "non-manifold", "folded"] + tail)
        out = ["| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
        for r in self.rows:
            cells = [r.name, f"{r.seconds:.3f}", f"{r.faces:,}"]
            cells += [format(r.extra[k], _EXTRA_FORMAT[k]) if k in r.extra else "" for k in lead]
            cells += [f"{r.hausdorff_max:.2e}", f"{r.hausdorff_mean:.2e}", f"{r.min_angle:.2f}",
                      f"{100 * r.slivers:.2f}%", str(r.nonmanifold_edges), str(r.folded_edges)]
            cells += [format(r.extra.get(k, float("nan")), _EXTRA_FORMAT[k]) for k in tail]
            out.append("| " + " | ".join(cells) + " |")
        return "\n".join(out)

    def __str__(self):
        return self.table()


# ---------------------------------------------------------------------------------------------
# measures on plain face lists (so every library's output is judged the same way)
# ---------------------------------------------------------------------------------------------

def _corners(faces):
    """Flat corner arrays of a face list ((n, k) array or a sequence of polygons): vertex,
    face, next corner, previous corner, face offsets."""
    if isinstance(faces, np.ndarray) and faces.ndim == 2:
        n, k = faces.shape
        deg = np.full(n, k, np.int64)
        vert = faces.reshape(-1).astype(np.int64)
    else:
        polys = [np.asarray(x, np.int64).reshape(-1) for x in faces]
        deg = np.array([len(x) for x in polys], np.int64)
        vert = np.concatenate(polys) if polys else np.zeros(0, np.int64)
    offsets = np.concatenate([[0], np.cumsum(deg)])
    face = np.repeat(np.arange(len(deg)), deg)
    local = np.arange(len(vert)) - offsets[face]
    nxt = offsets[face] + (local + 1) % deg[face]
    prv = offsets[face] + (local - 1) % deg[face]
    return vert, face, nxt, prv, offsets


def triangles(faces):
    """(m, 3) int64 fan triangulation of a face list (triangles pass through)."""
    if isinstance(faces, np.ndarray) and faces.ndim == 2 and faces.shape[1] == 3:
        return faces.astype(np.int64)
    vert, face, nxt, _, offsets = _corners(faces)
    first = offsets[face]
    local = np.arange(len(vert)) - first
    deg = np.diff(offsets)[face]
    keep = (local >= 1) & (local <= deg - 2)
    c = np.flatnonzero(keep)
    return np.stack([vert[first[c]], vert[c], vert[nxt[c]]], axis=1)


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


def simplification_error(mesh, simplified, report, samples=100_000):
    """Symmetric Hausdorff distance between a mesh and its simplification (what
    ``meshkit simplify`` prints and ``meshkit batch simplify`` records).

    Parameters
    ----------
    mesh : Mesh
        The input of :func:`meshkit.simplify`.
    simplified : Mesh
        Its output.
    report : SimplifyReport
        Its report (``report.triangulated``: the input was triangulated first, and the
        distance is measured to those triangles).
    samples : int
        Area-uniform samples per side, as for :func:`hausdorff`.

    Returns
    -------
    (float, float) or None
        (max, mean), fractions of the input's bounding-box diagonal; None when ``samples``
        is 0 or either mesh has no face (nothing to measure).
    """
    if not samples or mesh.n_faces == 0 or simplified.n_faces == 0:
        return None
    src = mesh.triangulate() if report.triangulated else mesh
    v0, f0 = src.to_faces()
    v1, f1 = simplified.to_faces()
    hmax, hmean = hausdorff((v0, np.asarray(f0)), (v1, np.asarray(f1)), samples=samples)
    return float(hmax), float(hmean)


def hausdorff(a, b, samples=100_000, seed=0):
    """Symmetric Hausdorff distance between two triangle soups ``a`` and ``b`` (each a
    (vertices, faces) pair): (max, mean) over both directions, relative to a's bounding-box
    diagonal. Uses every vertex plus ``samples`` area-uniform points per side; NaN when either
    side has no triangle (there is no surface to measure against).

    Defined for every finite input: vertices that no face uses are left out, zero-area
    triangles contribute their vertices, a zero diagonal (a single point) measures in absolute
    units, and coordinates of any magnitude work (both sides are rescaled by the same power of
    two first, which is exact, so squared distances neither overflow nor underflow).

    Raises
    ------
    InvalidInputError
        Vertices not (n, 3), non-finite coordinates, or faces that are not (m, 3) in-range
        vertex indices (polygons: split them with :func:`triangles` first).
    """
    from .errors import InvalidInputError
    from .geometry import diagonal_length

    sides = []
    for name, (v, f) in (("a", a), ("b", b)):
        try:
            v = np.asarray(v, np.float64)
            f = np.asarray(f, np.int64)
        except (TypeError, ValueError):
            raise InvalidInputError(f"hausdorff: mesh {name} must be an (n, 3) float array of "
                                    f"vertices and an (m, 3) integer array of triangles") from None
        if v.ndim != 2 or v.shape[1] != 3:
            raise InvalidInputError(f"hausdorff: mesh {name} vertices must be (n, 3), got shape "
                                    f"{v.shape}")
        if f.size == 0:
            f = np.zeros((0, 3), np.int64)
        elif f.ndim != 2 or f.shape[1] != 3:
            raise InvalidInputError(f"hausdorff: mesh {name} faces must be (m, 3) triangles, got "
                                    f"shape {f.shape} (triangulate polygons first, e.g. with "
                                    f"crossval.triangles)")
        if not np.isfinite(v).all():
            raise InvalidInputError(f"hausdorff: mesh {name} has non-finite coordinates")
        if f.size and (f.min() < 0 or f.max() >= len(v)):
            raise InvalidInputError(f"hausdorff: mesh {name} has faces with out-of-range indices")
        sides.append((v, f))
    (va, fa), (vb, fb) = sides
    if len(fa) == 0 or len(fb) == 0:
        return float("nan"), float("nan")
    # vertices that no face uses are not on the surface: left out on both sides
    used_a = np.unique(fa.ravel())
    va, fa = va[used_a], np.searchsorted(used_a, fa)
    used_b = np.unique(fb.ravel())
    vb, fb = vb[used_b], np.searchsorted(used_b, fb)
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
    """(min corner angle in degrees, share of faces whose smallest angle is under 10 degrees,
    non-manifold edges, folded edges) of a face list (triangles or polygons), computed without
    assuming it is manifold. Face normals are Newell normals."""
    vertices = np.asarray(vertices, np.float64)
    vert, face, nxt, prv, offsets = _corners(faces)
    if len(vert) == 0:
        return float("nan"), float("nan"), 0, 0
    p = vertices[vert]
    u, w = vertices[vert[nxt]] - p, vertices[vert[prv]] - p
    ang = np.degrees(np.arctan2(np.linalg.norm(np.cross(u, w), axis=1),
                                np.einsum("ij,ij->i", u, w)))
    min_ang = np.minimum.reduceat(ang, offsets[:-1])
    nv1 = len(vertices) + 1
    a, b = vert, vert[nxt]
    key_dir = a * nv1 + b
    key = np.minimum(a, b) * nv1 + np.maximum(a, b)
    uk, inv, cnt = np.unique(key, return_inverse=True, return_counts=True)
    dk, dcnt = np.unique(key_dir, return_counts=True)
    same_direction = np.unique(key[np.isin(key_dir, dk[dcnt > 1])])
    nonmanifold = len(np.union1d(uk[cnt > 2], same_direction))
    n = np.zeros((len(offsets) - 1, 3))
    np.add.at(n, face, np.cross(p, vertices[vert[nxt]]))
    ln = np.linalg.norm(n, axis=1, keepdims=True)
    n = np.where(ln > 0, n / np.where(ln > 0, ln, 1), 0)
    order = np.argsort(inv, kind="stable")
    start = np.searchsorted(inv[order], np.arange(len(uk)))
    two = np.flatnonzero(cnt == 2)
    f1, f2 = face[order[start[two]]], face[order[start[two] + 1]]
    folded = int(np.count_nonzero(np.einsum("ij,ij->i", n[f1], n[f2]) < -0.9))
    return float(min_ang.min()), float(np.mean(min_ang < 10.0)), nonmanifold, folded


def edge_statistics(vertices, faces):
    """(mean edge length, coefficient of variation, share of interior vertices of valence 6)
    of a face list; interior = not on an edge with a single face."""
    vertices = np.asarray(vertices, np.float64)
    vert, _, nxt, _, _ = _corners(faces)
    a, b = np.minimum(vert, vert[nxt]), np.maximum(vert, vert[nxt])
    e, cnt = np.unique(np.stack([a, b], 1), axis=0, return_counts=True)
    if len(e) == 0:
        return float("nan"), float("nan"), float("nan")
    length = np.linalg.norm(vertices[e[:, 0]] - vertices[e[:, 1]], axis=1)
    used = np.unique(vert)
    valence = np.bincount(e.ravel(), minlength=len(vertices))
    border = np.zeros(len(vertices), bool)
    border[e[cnt == 1].ravel()] = True
    interior = used[~border[used]]
    mean = float(length.mean())
    v6 = float(np.mean(valence[interior] == 6)) if len(interior) else float("nan")
    return mean, float(length.std() / mean) if mean > 0 else float("nan"), v6


def max_vertex_deviation(a, b, diagonal):
    """Largest distance from a vertex of ``a`` to the nearest vertex of ``b`` and back, over
    ``diagonal`` ((n, 3) arrays; only vertices that faces use should be passed). inf when the
    counts differ (the refinements are not the same)."""
    from scipy.spatial import cKDTree

    if len(a) != len(b) or len(a) == 0:
        return float("inf")
    d1 = cKDTree(b).query(a)[0].max()
    d2 = cKDTree(a).query(b)[0].max()
    return float(max(d1, d2) / diagonal)


def _used(vertices, faces):
    vert = _corners(faces)[0]
    return np.asarray(vertices, np.float64)[np.unique(vert)]


# ---------------------------------------------------------------------------------------------
# adapters: (operation, implementation) -> function(job) -> (vertices, faces, seconds)
# ---------------------------------------------------------------------------------------------

@dataclass
class Job:
    """What an adapter gets: the input mesh (compact; triangulated for simplify/remesh), its
    face list and the validated parameters."""

    mesh: object
    vertices: np.ndarray
    faces: object
    params: dict


ADAPTERS = {}
# (operation, implementation) -> function(job) -> reason it cannot run this job, or None
REFUSES = {}


def adapter(operation, name):
    """Register ``function(job) -> (vertices, faces, seconds)`` as implementation ``name`` of
    ``operation``."""
    def wrap(fn):
        ADAPTERS[(operation, name)] = fn
        return fn
    return wrap


def _timed(fn, *args, **kwargs):
    t0 = time.perf_counter()
    out = fn(*args, **kwargs)
    return out, time.perf_counter() - t0


def _meshkit_subdivide(scheme, weights):
    def run(job):
        from .subdivision import subdivide

        out, dt = _timed(subdivide, job.mesh, scheme, job.params["levels"], weights=weights,
                         **{k: v for k, v in job.params.items() if k != "levels"})
        v, f = out.to_faces()
        return v, f, dt
    return run


adapter("loop", "meshkit")(_meshkit_subdivide("loop", "loop"))
adapter("loop", "meshkit warren")(_meshkit_subdivide("loop", "warren"))
adapter("catmull-clark", "meshkit")(_meshkit_subdivide("catmull-clark", "loop"))


class _QuietStdout:
    """Silence file descriptor 1 (pymeshlab's C++ code prints "Mesh has ..." when it builds a
    polygon mesh, which would end up in ``meshkit compare --json``)."""

    def __enter__(self):
        import sys

        sys.stdout.flush()
        self.saved = os.dup(1)
        self.null = os.open(os.devnull, os.O_WRONLY)
        os.dup2(self.null, 1)

    def __exit__(self, *exc):
        os.dup2(self.saved, 1)
        os.close(self.saved)
        os.close(self.null)


def _require(module):
    """An adapter's library, or MissingDependencyError naming the extra that provides it."""
    from ._optional import require

    return require(module, "meshkit compare")


def _pymeshlab_set(v, f):
    pymeshlab = _require("pymeshlab")

    ms = pymeshlab.MeshSet()
    if isinstance(f, np.ndarray) and f.ndim == 2:
        ms.add_mesh(pymeshlab.Mesh(np.asarray(v, np.float64), np.asarray(f, np.int32)))
    else:
        with _QuietStdout():
            ms.add_mesh(pymeshlab.Mesh(vertex_matrix=np.asarray(v, np.float64),
                                       face_list_of_indices=[np.asarray(x, np.uint32)
                                                             for x in f]))
    return ms


@adapter("loop", "pymeshlab")
def _loop_pymeshlab(job):
    pymeshlab = _require("pymeshlab")

    ms = _pymeshlab_set(job.vertices, job.faces)
    # threshold 0: every edge is split (the default splits only edges over 1% of the diagonal)
    _, dt = _timed(ms.meshing_surface_subdivision_loop, loopweight="Loop",
                   iterations=job.params["levels"], threshold=pymeshlab.PureValue(0))
    c = ms.current_mesh()
    return c.vertex_matrix(), c.face_matrix(), dt


@adapter("loop", "trimesh")
def _loop_trimesh(job):
    trimesh = _require("trimesh")

    (v, f), dt = _timed(trimesh.remesh.subdivide_loop, job.vertices, job.faces,
                        job.params["levels"])
    return v, f, dt


@adapter("loop", "igl.loop")
def _loop_igl(job):
    import igl

    (v, f), dt = _timed(igl.loop, np.asarray(job.vertices, np.float64),
                        np.asarray(job.faces, np.int64), job.params["levels"])
    return v, f, dt


def _cc_pymeshlab_refuses(job):
    if any(len(x) > 4 for x in job.faces):
        # pymeshlab 2025.7 never returns from building a mesh with pentagons or larger
        return "pymeshlab cannot take faces with more than 4 sides (it hangs)"
    return None


@adapter("catmull-clark", "pymeshlab")
def _cc_pymeshlab(job):
    ms = _pymeshlab_set(job.vertices, job.faces)
    with _QuietStdout():
        _, dt = _timed(ms.meshing_surface_subdivision_catmull_clark,
                       iterations=job.params["levels"])        # its default is 2
    c = ms.current_mesh()
    # triangles with faux diagonals: polygonal_face_list recovers the quads
    with _QuietStdout():
        quads = [np.asarray(x) for x in c.polygonal_face_list()]
    return c.vertex_matrix(), quads, dt


def find_osd_oracle():
    """Path of the OpenSubdiv oracle ``osd_ref`` ($MESHKIT_OSD_REF, next to its sources in
    ../shared/tools/osd_ref of a checkout, or on PATH), or None."""
    here = Path(__file__).resolve().parents[1]
    for c in (os.environ.get("MESHKIT_OSD_REF"),
              str(here.parent / "shared" / "tools" / "osd_ref" / "osd_ref"),
              shutil.which("osd_ref")):
        if c and Path(c).is_file() and os.access(c, os.X_OK):
            return Path(c)
    return None


@adapter("catmull-clark", "opensubdiv")
def _cc_opensubdiv(job):
    from . import io

    oracle = find_osd_oracle()
    if oracle is None:
        raise InvalidInputError("the OpenSubdiv oracle osd_ref is not built (see "
                                "../shared/tools/osd_ref/README.md or set MESHKIT_OSD_REF)")
    mesh = job.mesh
    if job.params.get("feature_angle") is not None:
        from .subdivision import tag_features

        mesh = tag_features(mesh, job.params["feature_angle"])
    with tempfile.TemporaryDirectory(prefix="meshkit-osd-") as tmp:
        src, dst = Path(tmp) / "in.obj", Path(tmp) / "out.obj"
        io.write(mesh, src)
        args = [str(oracle), "--scheme", "catmark", "--levels", str(job.params["levels"]),
                "--boundary", job.params.get("boundary", "edge_only").replace("_", "-"),
                "--quiet"]
        if job.params.get("crease_rule") == "chaikin":
            args.append("--chaikin")
        t0 = time.perf_counter()
        subprocess.run(args + [str(src), str(dst)], check=True, capture_output=True)
        dt = time.perf_counter() - t0
        v, f = io.read(dst).to_faces()
    return v, f, dt


@adapter("simplify", "meshkit")
def _simplify_meshkit(job):
    from .simplify import simplify

    out, dt = _timed(simplify, job.mesh, **job.params)
    v, f = out.to_faces()
    return v, f, dt


def _target(job):
    p = job.params
    return (int(round(float(p["ratio"]) * len(job.faces))) if p.get("ratio") is not None
            else int(p["target_faces"]))


def _pymeshlab_simplify(**options):
    def run(job):
        ms = _pymeshlab_set(job.vertices, job.faces)
        _, dt = _timed(ms.meshing_decimation_quadric_edge_collapse,
                       targetfacenum=_target(job), **options)
        c = ms.current_mesh()
        return c.vertex_matrix(), c.face_matrix(), dt
    return run


adapter("simplify", "pymeshlab")(_pymeshlab_simplify())
adapter("simplify", "pymeshlab preservetopology")(_pymeshlab_simplify(preservetopology=True))


@adapter("simplify", "fast-simplification")
def _simplify_fast(job):
    fast_simplification = _require("fast_simplification")

    reduction = min(max(1.0 - _target(job) / len(job.faces), 0.0), 1.0)
    (v, f), dt = _timed(fast_simplification.simplify, job.vertices, job.faces,
                        target_reduction=reduction)
    return v, f, dt


@adapter("simplify", "igl.qslim")
def _simplify_qslim(job):
    import igl

    res, dt = _timed(igl.qslim, np.asfortranarray(job.vertices, np.float64),
                     np.asfortranarray(job.faces, dtype=np.int32), _target(job))
    return res[0], res[1], dt


@adapter("remesh", "meshkit")
def _remesh_meshkit(job):
    from .remesh import remesh

    out, dt = _timed(remesh, job.mesh, **job.params)
    v, f = out.to_faces()
    return v, f, dt


@adapter("remesh", "pymeshlab")
def _remesh_pymeshlab(job):
    pymeshlab = _require("pymeshlab")

    from .geometry import power_of_two_scale

    # pymeshlab crashes on extreme coordinates (1e200): give it an exactly rescaled copy
    scale = power_of_two_scale(job.mesh)
    ms = _pymeshlab_set(job.vertices * scale, job.faces)
    fa = job.params.get("feature_angle")
    # pymeshlab's featuredeg defaults to 30; without a feature angle meshkit detects none, so
    # 180 (no dihedral angle exceeds it) is the like-for-like setting
    _, dt = _timed(ms.meshing_isotropic_explicit_remeshing,
                   targetlen=pymeshlab.PureValue(job.params["edge_length"] * scale),
                   iterations=int(job.params["iterations"]),
                   featuredeg=180.0 if fa is None else float(fa))
    c = ms.current_mesh()
    return c.vertex_matrix() / scale, c.face_matrix(), dt


REFUSES[("catmull-clark", "pymeshlab")] = _cc_pymeshlab_refuses


# ---------------------------------------------------------------------------------------------
# parameters, then the comparison
# ---------------------------------------------------------------------------------------------

def check_params(operation, params, mesh=None):
    """Validate ``params`` of ``operation`` with the operation's own validator and return them
    completed with the defaults compare uses (subdivision ``levels=1``; remesh ``edge_length``
    = mean input edge length and ``iterations=10``, when ``mesh`` is given).

    Raises
    ------
    InvalidInputError
        Unknown operation or parameter; whatever the operation itself refuses (same message);
        simplify without a face budget (the libraries need one: ``max_error`` is meshkit's
        alone); a ``mesh`` without faces.
    """
    OPTIONS.check({"operation": operation})
    unknown = sorted(set(params) - set(_PARAMS[operation]))
    if unknown:
        raise InvalidInputError(f"{operation} takes no parameter {unknown[0]!r} in compare "
                                f"(allowed: {', '.join(_PARAMS[operation])})")
    params = {k: v for k, v in params.items() if v is not None or k == "feature_angle"}
    if mesh is not None and mesh.n_faces == 0:
        raise InvalidInputError(f"{operation} compares surfaces, but the mesh has no faces "
                                f"({mesh.n_vertices} isolated vertices)")
    if operation in ("loop", "catmull-clark"):
        from .subdivision import check_mesh, check_options, check_size

        from .subdivision import subdivide

        params.setdefault("levels", defaults(subdivide)["levels"])
        check_options(operation, **params)
        params["levels"] = int(params["levels"])
        if mesh is not None:
            compact = mesh if mesh.is_compact else mesh.compacted()
            check_mesh(compact, operation)
            check_size(compact, operation, params["levels"])
    elif operation == "simplify":
        from .simplify import check_options

        if params.get("ratio") is None and params.get("target_faces") is None:
            raise InvalidInputError("give target_faces or ratio (the libraries need a face "
                                    "budget)")
        check_options(**params)
    else:
        from .remesh import check_options, remesh

        params.setdefault("iterations", defaults(remesh)["iterations"])
        if mesh is not None and params.get("edge_length") is None:
            from .remesh import default_edge_length

            params["edge_length"] = default_edge_length(mesh)
        diag = None
        if mesh is not None:
            from .geometry import bounding_box_diagonal

            diag = bounding_box_diagonal(mesh) or 1.0
        check_options(diagonal=diag, **params)
    return params


def _available(library):
    if library == "opensubdiv":
        return find_osd_oracle() is not None
    import importlib.util

    return importlib.util.find_spec(_MODULES[library]) is not None


def implementations(operation, against=None):
    """Rows compare runs for ``operation``: meshkit's (with "meshkit warren" for Loop when
    libigl is among ``against``), then each library's. ``against=None``: every library that has
    the operation and is installed (the OpenSubdiv oracle when it is built)."""
    table = AGAINST[operation]
    if against is None:
        against = [a for a in table if _available(a)]
    elif isinstance(against, str):
        against = [against]
    elif not (isinstance(against, (list, tuple)) and all(isinstance(a, str) for a in against)):
        OptionChecker().bad("against", f"must be a library name or a list of them, got "
                                       f"{against!r}")
    for a in against:
        if a not in table:
            OptionChecker().fail("against", f"{operation} is compared with "
                                            f"{', '.join(table)}; against: not {a!r}")
        if a == "opensubdiv" and not _available(a):
            raise InvalidInputError("the OpenSubdiv oracle is not built (run "
                                    "../shared/tools/osd_ref/build.sh, or set MESHKIT_OSD_REF)")
        if not _available(a):
            from ._optional import require

            require(_MODULES[a], "meshkit compare")   # MissingDependencyError naming the extra
    names = ["meshkit"]
    if operation == "loop" and "libigl" in against:
        names.append("meshkit warren")
    for a in table:
        if a in against:
            names += table[a]
    return names


def _run_row(operation, name, job, reference, samples):
    """Run implementation ``name`` on ``job`` and measure its Hausdorff distance to the
    reference: (vertices, faces ((n, k) int64 array, or a list for mixed polygons), seconds,
    max, mean)."""
    ov, of, dt = ADAPTERS[(operation, name)](job)
    ov = np.asarray(ov, np.float64)
    if isinstance(of, np.ndarray) or (len(of) and len({len(x) for x in of}) == 1):
        of = np.asarray(of, np.int64).reshape(len(of), -1) if len(of) else \
            np.zeros((0, 3), np.int64)
    hmax, hmean = hausdorff(reference, (ov, triangles(of)), samples=samples)
    return ov, of, dt, hmax, hmean


# meshkit's first kernel of each operation whose first use compiles for seconds (numba's
# on-disk cache is empty on the first run after installing)
_FIRST_KERNEL = {"simplify": ("qem", "collapse_loop"), "remesh": ("remesh", "split_long")}


def _compiles_first(operation):
    """True when meshkit's kernels of ``operation`` are not in numba's cache yet (so its row
    spends seconds compiling). False when unknown."""
    if operation not in _FIRST_KERNEL or os.environ.get("NUMBA_DISABLE_JIT", "0") != "0":
        return False
    try:
        import importlib

        module, function = _FIRST_KERNEL[operation]
        kernel = getattr(importlib.import_module(f"meshkit._kernels.{module}"), function)
        return not os.path.exists(kernel._cache._cache_file._index_path)
    except Exception:   # noqa: BLE001 - numba internals moved: run the rows in order
        return False


class _SideRows:
    """The rows of ``names`` computed by :func:`_run_row` in another Python process (started
    at once, read by :meth:`result`), so that they run while this process compiles meshkit's
    kernels. Anything going wrong there (the process cannot start, a library raises) makes
    :meth:`result` compute the rows here instead, with the same errors as without it."""

    def __init__(self, operation, names, job, reference, samples):
        import pickle
        import sys

        self.args = (operation, names, job, reference, samples)
        self.results = None
        self.tmp = tempfile.mkdtemp(prefix="meshkit-compare-")
        self.out = os.path.join(self.tmp, "rows.pickle")
        src = os.path.join(self.tmp, "job.pickle")
        root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
        code = ("import pickle, sys; sys.path.insert(0, sys.argv[1]); "
                "from meshkit.crossval import _side_main; _side_main(sys.argv[2], sys.argv[3])")
        try:
            with open(src, "wb") as fh:
                pickle.dump(self.args, fh, protocol=pickle.HIGHEST_PROTOCOL)
            # stdout to nowhere: nothing a library prints can get into this one's (--json)
            self.proc = subprocess.Popen([sys.executable, "-c", code, root, src, self.out],
                                         stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL)
        except Exception:   # noqa: BLE001 - no second process: compute the rows here
            self.proc = None

    def close(self):
        """Stop the process if its rows were not read (this one failed first) and clean up."""
        if self.proc is not None and self.proc.poll() is None:
            self.proc.kill()
            self.proc.wait()
        shutil.rmtree(self.tmp, ignore_errors=True)

    def result(self, name):
        if self.results is None:
            import pickle

            rows = None
            if self.proc is not None and self.proc.wait() == 0:
                try:
                    with open(self.out, "rb") as fh:
                        rows = pickle.load(fh)
                except Exception:   # noqa: BLE001
                    rows = None
            shutil.rmtree(self.tmp, ignore_errors=True)
            if rows is None:
                operation, names, job, reference, samples = self.args
                rows = {n: _run_row(operation, n, job, reference, samples) for n in names}
            self.results = rows
        return self.results[name]


def _side_main(src, out):
    """The other process of :class:`_SideRows`: compute the rows, write them to ``out``
    (nothing when a library raises: the caller then computes them itself)."""
    import pickle

    try:
        with open(src, "rb") as fh:
            operation, names, job, reference, samples = pickle.load(fh)
        rows = {n: _run_row(operation, n, job, reference, samples) for n in names}
    except Exception:   # noqa: BLE001 - the caller runs them again and reports the error
        raise SystemExit(1) from None
    with open(out + ".part", "wb") as fh:
        pickle.dump(rows, fh, protocol=pickle.HIGHEST_PROTOCOL)
    os.replace(out + ".part", out)


def compare(mesh, operation="simplify", against=None, *, samples=100_000, **params):
    """Run ``operation`` through meshkit and the libraries named in ``against``.

    Parameters
    ----------
    mesh : Mesh
        Input. Loop needs triangles (refused otherwise, as by :func:`meshkit.subdivide`);
        simplify and remesh triangulate polygons first; Catmull-Clark takes any polygons.
    operation : {"loop", "catmull-clark", "simplify", "remesh"}
    against : str or sequence of str, optional
        Libraries (see ``AGAINST``): loop "pymeshlab", "trimesh", "libigl"; catmull-clark
        "pymeshlab", "opensubdiv" (the osd_ref oracle); simplify "pymeshlab" (default and
        preservetopology), "fast-simplification", "libigl" (igl.qslim); remesh "pymeshlab".
        Default: every one that has the operation and is installed.
    samples : int
        Random surface samples per direction for the Hausdorff distance (plus all vertices).
    **params
        loop / catmull-clark: ``levels`` (default 1), ``boundary``, ``crease_rule``,
        ``feature_angle`` (meshkit and OpenSubdiv honour them; the other libraries have no
        such options). simplify: ``ratio`` or ``target_faces``, and options of
        :func:`meshkit.simplify` (meshkit only). remesh: ``edge_length`` (default: the mean
        input edge length), ``iterations`` (10), ``feature_angle``, and options of
        :func:`meshkit.remesh`; pymeshlab gets the same length, iterations and feature angle.

    Returns
    -------
    Comparison
        ``.rows`` (one :class:`Row` per implementation, meshkit first), ``.table()``,
        ``.markdown()``.

    Raises
    ------
    InvalidInputError
        Bad parameters (checked before anything runs, by the operation's own validator, with
        its message; ``operation`` and ``samples`` by :data:`OPTIONS`), an unknown or
        unavailable library.

    Notes
    -----
    On the first run after installing, meshkit's simplify and remesh kernels are not in
    numba's on-disk cache yet and its row spends seconds compiling them; the other libraries'
    rows then run meanwhile in a second Python process (the same adapter and measuring
    functions, so the same rows; only their ``seconds`` are measured beside the compile).
    If that process cannot run, they run here afterwards.
    """
    # every option first, before the mesh is touched or a kernel imported
    samples = OPTIONS.check({"operation": operation, "samples": samples})["samples"]
    check_params(operation, dict(params))
    implementations(operation, against)
    work = mesh if mesh.is_compact else mesh.compacted()
    params = check_params(operation, dict(params), work)
    names = implementations(operation, against)
    if operation in ("simplify", "remesh") and not work.is_triangle_mesh():
        work = work.triangulate()
    v, f = work.to_faces()
    ref_tris = triangles(np.asarray(f) if isinstance(f, np.ndarray) else f)
    reference = (np.asarray(v, np.float64), ref_tris)
    # metrics on copies rescaled by an exact power of two: squared lengths of extreme
    # coordinates neither overflow nor underflow (all reported measures are relative)
    from .geometry import diagonal_length, power_of_two_scale

    scale = power_of_two_scale(work)
    diag = diagonal_length(np.min(v, axis=0) * scale, np.max(v, axis=0) * scale) or 1.0
    job = Job(work, np.asarray(v, np.float64), f, params)
    for name in list(names):
        reason = REFUSES.get((operation, name), lambda job: None)(job)
        if reason is not None:
            if against is not None:
                raise InvalidInputError(reason)
            names.remove(name)          # by default, leave out what cannot run this input
    rows, outputs = [], {}
    # the first run compiles meshkit's kernels: the libraries' rows meanwhile run in a process
    # of their own (the same functions, so the same rows; only the timing overlaps)
    others = [n for n in names if not n.startswith("meshkit")]
    side = (_SideRows(operation, others, job, reference, samples)
            if others and _compiles_first(operation) else None)
    try:
        for name in names:
            if side is not None and name in others:
                ov, of, dt, hmax, hmean = side.result(name)
            else:
                ov, of, dt, hmax, hmean = _run_row(operation, name, job, reference, samples)
            rows.append(_row(operation, name, ov * scale, of, dt, hmax, hmean, outputs, diag,
                             params, scale))
    finally:
        if side is not None:
            side.close()
    shown = {k: (round(v, 6) if isinstance(v, float) else v) for k, v in params.items()}
    return Comparison(operation, int(work.n_faces), rows, shown)


def _row(operation, name, ov, of, dt, hmax, hmean, outputs, diag, params, scale):
    """The Row of one implementation's output (``ov`` rescaled by ``scale``, as the
    comparison's metrics are computed); ``outputs`` collects the outputs so far."""
    outputs[name] = (ov, of)
    min_ang, sliv, nm, fold = face_list_quality(ov, of)
    row = Row(name, dt, len(of), hmax, hmean, min_ang, sliv, nm, fold)
    base = SAME_RULES.get((operation, name))
    if base in outputs:
        row.extra["max dev"] = max_vertex_deviation(_used(ov, of), _used(*outputs[base]),
                                                    diag)
    if operation == "remesh":
        mean, cv, v6 = edge_statistics(ov, of)
        row.extra.update({"valence 6": v6, "edge CV": cv,
                          "edge/target": mean / (params["edge_length"] * scale)})
    return row
