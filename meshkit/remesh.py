"""Isotropic remeshing with feature preservation (Botsch & Kobbelt 2004).

``mk.remesh(mesh, edge_length=L)`` turns a triangulation into near-equilateral triangles of
edge length about L with valences close to 6, staying on the input surface, keeping its
boundaries and sharp features. Each iteration splits edges longer than 4/3 L, collapses edges
shorter than 4/5 L (when no resulting edge exceeds 4/3 L), flips edges towards valence 6 (4 on
the boundary), collapses edges whose removal regularizes clusters of irregular vertices that
flips cannot resolve, smooths tangentially and projects the vertices back onto the input.
"""

import time
from dataclasses import asdict, dataclass, fields

import numpy as np

from . import geometry
from ._options import Option, OptionChecker, OptionSpec
from .errors import InvalidInputError

__all__ = ["remesh", "check_options", "RemeshReport", "remesh_quality"]

# The fixed constants of the algorithm (docs/remeshing.md lists them). Changing one changes
# the results; they are not options because the tested guarantees rest on them.
# edges longer than this times the sizing are split, shorter than _COLLAPSE times collapsed
# (Botsch & Kobbelt's 4/3 and 4/5)
_SPLIT = 4.0 / 3.0
_COLLAPSE = 4.0 / 5.0
# a line vertex whose two feature edges turn by more than this is a corner of its line
_KINK_DEGREES = 35.0
# final clean-up: flips between triangles this close to coplanar (degrees) ...
_FLAT_DEGREES = 15.0
# ... in up to this many sweeps
_FLAT_FLIP_SWEEPS = 3
# valence flips: sweeps over all edges per iteration (each sweep sees the previous flips)
_FLIP_SWEEPS = 3
# relaxation rounds after the iterations (flips, smoothing, projection; no splits/collapses)
_RELAX = 5
# triangles below this minimum angle (degrees) get a last flip across a bend of up to 60
# degrees (the 0.5 = cos 60 of that flip_angles call)
_MIN_ANGLE = 20.0
# smoothing and projection undo the move of a vertex that turned one of its faces by more
# than acos(_COS_FOLD) = 60 degrees, in up to _UNFOLD_ROUNDS rounds
_COS_FOLD = 0.5
_UNFOLD_ROUNDS = 4
# after each iteration the sizing is rescaled towards the target, by an overall factor in
# this range
_SIZING_SCALE_RANGE = (0.8, 1.5)
# an edge_length under this fraction of the bounding-box diagonal (more than ~10^8
# triangles) is refused
_MIN_EDGE_LENGTH = 1e-4


@dataclass
class RemeshReport:
    """What :func:`remesh` did (``return_report=True``)."""

    faces_in: int
    faces_out: int
    edge_length: float
    iterations: int
    feature_edges: int
    feature_corners: int
    seconds: float
    quality: dict

    def __str__(self):
        q = self.quality
        v6 = "n/a" if np.isnan(q["valence6"]) else f"{100 * q['valence6']:.1f}%"
        return (f"{self.faces_in:,} -> {self.faces_out:,} faces in {self.seconds:.2f} s; edge "
                f"length mean {q['edge_mean']:.4g} (target {self.edge_length:.4g}), CV "
                f"{q['edge_cv']:.3f}; valence 6: {v6}; min angle "
                f"{q['min_angle']:.1f} deg")


def _feature_edges(mesh, preserve_boundary, preserve_creases, feature_angle):
    from ._kernels import features as kf

    crease = None
    if preserve_creases and "crease" in mesh.edge_data:
        crease = np.asarray(mesh.edge_data["crease"])
    normals = cos_sharp = None
    if feature_angle is not None:
        normals = geometry.face_normals(mesh)
        cos_sharp = np.cos(np.radians(feature_angle))
    flags = kf.feature_edge_flags(mesh.he_face, mesh.he_next, boundary=preserve_boundary,
                                  crease=crease, face_normals=normals, cos_sharp=cos_sharp)
    return (flags != 0).astype(np.uint8)


def _mean_edge_length(mesh):
    """Mean length of the live edges of a (possibly non-compact) mesh."""
    from ._kernels import remesh as kr

    lengths = np.empty(len(mesh._e_dead))
    n = kr.edge_lengths(mesh._conn(), mesh.vertex_data.raw("position"), lengths)
    return float(lengths[:n].mean())


def _mean_length(v, ev):
    """Mean length of the edges ``ev`` ((m, 2) indices into the (n, 3) positions ``v``),
    computed on differences rescaled by an exact power of two, so lengths of any magnitude
    neither overflow nor underflow when squared."""
    d = v[ev[:, 0]] - v[ev[:, 1]]
    if len(d) == 0:
        return float("nan")
    m = float(np.abs(d).max())
    scale = 1.0
    if m > 1e50 or 0 < m < 1e-50:
        scale = float(2.0 ** -int(np.round(np.log2(m))))
    return float(np.linalg.norm(d * scale, axis=1).mean() / scale)


def default_edge_length(mesh):
    """The edge length :func:`remesh` targets by default: the mean edge length of ``mesh``
    (compacted and triangulated first if needed), exact for coordinates of any magnitude
    (float, units of the positions; NaN without edges)."""
    work = mesh if mesh.is_compact else mesh.compacted()
    work = work.triangulate() if not work.is_triangle_mesh() else work
    return _mean_length(np.asarray(work.positions, np.float64), work.edge_vertices())


def _sizing(mesh, L, adaptive):
    """Per-vertex target edge length. Adaptive: from the largest absolute principal curvature
    k (libigl's quadric fitting), the length whose chord deviates from a circle of radius 1/k
    by a tolerance e: sqrt(6 e / k - 3 e^2) (Dunyach et al. 2013), with e chosen so that the
    median-curvature region gets L, bounded to [L/3, 3L] and smoothed over the one-rings."""
    nv = mesh.n_vertices
    if not adaptive:
        return np.full(nv, L)
    import igl

    v, f = mesh.to_faces()
    try:
        _, _, k1, k2 = igl.principal_curvature(np.asarray(v, np.float64),
                                               np.asarray(f, np.int64))[:4]
        k = np.maximum(np.abs(k1), np.abs(k2))
    except Exception:  # pragma: no cover - libigl refuses some degenerate inputs
        k = np.zeros(nv)
    k = np.nan_to_num(k, nan=0.0, posinf=0.0)
    km = float(np.median(k[k > 0])) if np.any(k > 0) else 0.0
    if km <= 0:
        return np.full(nv, L)
    eps = L * L * km / 6.0
    with np.errstate(divide="ignore", invalid="ignore"):
        s = np.sqrt(np.maximum(6.0 * eps / k - 3.0 * eps * eps, 0.0))
    s = np.where(k > 0, s, 3 * L)
    s = np.clip(s, L / 3.0, 3.0 * L)
    # smooth the field (two Jacobi passes over the edges) so sizes grade gently
    ev = mesh.edge_vertices()
    for _ in range(2):
        acc = np.bincount(ev[:, 0], s[ev[:, 1]], nv) + np.bincount(ev[:, 1], s[ev[:, 0]], nv)
        cnt = np.bincount(ev[:, 0], minlength=nv) + np.bincount(ev[:, 1], minlength=nv)
        s = np.where(cnt > 0, 0.5 * s + 0.5 * acc / np.maximum(cnt, 1), s)
    return s


def remesh_quality(mesh, feature=None):
    """Quality summary of a triangle mesh: edge length mean and coefficient of variation
    (std / mean) over non-feature edges, share of interior vertices of valence 6, min and
    mean of the triangles' minimum angles (degrees), and the min angle over triangles without
    a feature corner (``feature``: per-edge flags)."""
    from . import geometry

    ev = mesh.edge_vertices()
    p = mesh.positions
    length = np.linalg.norm(p[ev[:, 0]] - p[ev[:, 1]], axis=1)
    keep = np.ones(len(length), bool) if feature is None else ~np.asarray(feature, bool)
    ls = length[keep] if keep.any() else length
    val = mesh.valence()
    hf = mesh.he_face.reshape(-1, 2)
    bnd_e = (hf[:, 0] < 0) | (hf[:, 1] < 0)
    bnd_v = np.zeros(mesh.n_vertices, bool)
    bnd_v[ev[bnd_e].ravel()] = True
    interior = ~bnd_v
    min_angle = geometry.triangle_quality(mesh)[0]
    mean = float(ls.mean()) if len(ls) else float("nan")
    return {
        "edge_mean": mean,
        "edge_cv": float(ls.std() / mean) if mean > 0 else float("nan"),
        "valence6": float(np.mean(val[interior] == 6)) if interior.any() else float("nan"),
        "min_angle": float(min_angle.min()),
        "mean_min_angle": float(min_angle.mean()),
    }


# The rules of remesh's options (the defaults are remesh's signature).
OPTIONS = OptionSpec("remesh", {
    "edge_length": Option("float", low=0, low_open=True, none=True),
    "iterations": Option("int", low=0),
    "preserve_boundary": Option("flag"),
    "feature_angle": Option("float", low=0, low_open=True, high=180, high_open=True, none=True,
                            unit=" degrees"),
    "preserve_creases": Option("flag"),
    "project": Option("flag"),
    "adaptive": Option("flag"),
    "progress": Option("callable"),
    "return_report": Option("flag"),
})


def check_options(*, names=None, diagonal=None, **options):
    """Check options of :func:`remesh` without a mesh (the CLI, :func:`meshkit.batch.run`
    and :func:`meshkit.crossval.compare` call it too, so every entry point refuses the same
    values with the same message, before reading anything or importing a kernel).

    Parameters
    ----------
    names : dict, optional
        Name to show for each parameter in the message (e.g. ``{"edge_length":
        "--edge-length"}``).
    diagonal : float, optional
        The input's bounding-box diagonal: with it, an edge_length under
        :data:`_MIN_EDGE_LENGTH` of it (more than ~10^8 triangles) is refused too.
    **options
        Keyword options of :func:`remesh`; those not given are not checked.

    Returns
    -------
    dict
        The given options, converted (``iterations`` int, numbers float).

    Raises
    ------
    InvalidInputError
        An unknown option or the first bad value (a bool or a string where a number belongs,
        NaN or infinity, out of range); its ``option`` attribute is the parameter name.
    """
    values = OPTIONS.check(options, names)
    L = values.get("edge_length")
    if L is not None and diagonal is not None and L < _MIN_EDGE_LENGTH * diagonal:
        OptionChecker(names).bad("edge_length", f"{L:g} is below {_MIN_EDGE_LENGTH:g} of the "
                                                f"bounding-box diagonal ({diagonal:g}): that "
                                                f"would make more than ~10^8 triangles")
    return values


@dataclass(frozen=True)
class RemeshOptions:
    """The validated options of one :func:`remesh` run (see there); built by
    :meth:`from_arguments` through :func:`check_options`."""

    edge_length: float
    iterations: int
    preserve_boundary: bool
    feature_angle: float
    preserve_creases: bool
    project: bool
    adaptive: bool

    @classmethod
    def from_arguments(cls, **arguments):
        """Validate ``arguments`` (every field, plus ``progress`` and ``return_report``,
        which are checked but not kept) and build the options."""
        values = check_options(**arguments)
        return cls(**{f.name: values[f.name] for f in fields(cls)})


def remesh(mesh, *, edge_length=None, iterations=10, preserve_boundary=True,
           feature_angle=None, preserve_creases=True, project=True, adaptive=False,
           progress=None, return_report=False):
    """Isotropic remeshing (Botsch & Kobbelt 2004) with feature preservation.

    Parameters
    ----------
    mesh : Mesh
        Input surface (polygons are triangulated first). Not changed.
    edge_length : float, optional
        Target edge length L, in the units of the positions. Default: the mean input edge
        length. At least :data:`_MIN_EDGE_LENGTH` times the bounding-box diagonal.
    iterations : int
        Split / collapse / flip / smooth / project rounds (default 10).
    preserve_boundary : bool
        Boundary edges are feature lines.
    feature_angle : float, optional
        Degrees in (0, 180): interior edges whose two faces' normals differ by more than this
        are feature lines too (e.g. 40 for CAD models).
    preserve_creases : bool
        Edges with ``edge_data["crease"] > 0`` are feature lines; vertices with
        ``vertex_data["corner"] > 0`` are feature corners.
    project : bool
        Project vertices back onto the input after each iteration (smooth vertices onto the
        closest point of the input triangles, feature-line vertices onto the closest input
        feature edge), with libigl's AABB tree.
    adaptive : bool
        Vary the target with curvature: shorter where curved, within [L/3, 3L] (see
        :func:`_sizing` for the sizing field).
    progress : callable, optional
        ``progress(iteration, iterations)`` after each iteration.
    return_report : bool
        Also return a :class:`RemeshReport`.

    Returns
    -------
    Mesh (and RemeshReport)
        Compact triangle mesh. Feature edges are flagged in ``edge_data["feature"]`` (1.0);
        crease sharpness is carried along. Corner attributes (UVs) are not carried: the
        triangulation is new.

    Raises
    ------
    InvalidInputError
        Bad option values (checked by :func:`check_options` before anything else); a mesh
        without faces, or whose vertices all coincide.

    Notes
    -----
    The run is a pipeline of stages (the functions named below), in this order:

    1. :func:`_prepare`: triangulate, detect feature edges, classify vertices
       (:func:`_classify_vertices`), build the sizing field and the projection targets;
    2. ``iterations`` times :func:`_iteration`: :func:`_split_long` (edges longer than
       :data:`_SPLIT` x the sizing), :func:`_collapse_short` (shorter than :data:`_COLLAPSE` x,
       when no resulting edge exceeds :data:`_SPLIT` x), :func:`_flip_valence` (up to
       :data:`_FLIP_SWEEPS` sweeps towards valence 6, 4 on the boundary),
       :func:`_collapse_valence` (then one more flip sweep), :func:`_smooth_and_project`,
       :func:`_rescale_sizing`;
    3. :data:`_RELAX` times :func:`_relax` (valence collapses, one flip sweep,
       smoothing and projection; no splits or collapses by length);
    4. :func:`_clean_up`: :func:`_flip_flat`, :func:`_flip_min_angle`, one last
       :func:`_smooth_and_project`.

    Feature rules: feature edges may be split but are never flipped; a feature-line vertex
    (exactly two feature edges) only collapses along its line and only smooths and projects
    along it; feature corners (other numbers of feature edges, kinks of a feature line by more
    than :data:`_KINK_DEGREES`, tagged corners) never move and are never removed. Collapses
    also refuse to turn a face by more than 60 degrees. The valence collapses take interior
    edges between smooth vertices whose collapse (to the midpoint) lowers the valence
    deviation of the vertices involved, within the same :data:`_SPLIT` bound: flips alone stall
    at clusters of 5-7 pairs (docs/remeshing.md). The clean-up flips edges between nearly
    coplanar triangles (within :data:`_FLAT_DEGREES`) where that raises the smaller minimum
    angle, then triangles still under :data:`_MIN_ANGLE` degrees across bends of up to 60
    degrees.
    After each iteration the sizing is rescaled by L / (mean edge length), within
    :data:`_SIZING_SCALE_RANGE` of L overall (not with ``adaptive``), so the mean edge length
    lands on L (within 3% on the tested meshes): the split and collapse thresholds alone
    settle 2-15% under it.
    """
    t_start = time.perf_counter()
    opts = RemeshOptions.from_arguments(
        edge_length=edge_length, iterations=iterations, preserve_boundary=preserve_boundary,
        feature_angle=feature_angle, preserve_creases=preserve_creases, project=project,
        adaptive=adaptive, progress=progress, return_report=return_report)
    mesh.check_positions()
    scale = geometry.power_of_two_scale(mesh)
    if scale != 1.0:
        # extreme coordinates (squared lengths would overflow or underflow): remesh an exactly
        # rescaled copy (a power of two changes no digit) and scale the result back
        scaled = mesh.compacted()
        scaled.positions = scaled.positions * scale
        L = None if opts.edge_length is None else opts.edge_length * scale
        out, rep = remesh(scaled, **{**asdict(opts), "edge_length": L}, progress=progress,
                          return_report=True)
        out.positions = out.positions / scale
        rep.edge_length /= scale
        rep.quality["edge_mean"] /= scale   # the other measures are scale-free
        return (out, rep) if return_report else out
    run = _prepare(mesh, opts)
    # first run: another process compiles the later stages' kernels meanwhile
    with _start_ahead(run) as run.ahead:
        for it in range(opts.iterations):
            _iteration(run)
            if progress is not None:
                progress(it + 1, opts.iterations)
        if opts.iterations:
            for _ in range(_RELAX):
                _relax(run)
            _clean_up(run)
        out, report = _finish(run, t_start, report=return_report)
    return (out, report) if return_report else out


def _start_ahead(run):
    """The second process of :mod:`._ahead` on a first run (numba's cache empty): it compiles
    the kernels of the stages from :func:`_smooth_and_project` on (:func:`_compile_stages`)
    while this one compiles those of the splits, collapses and flips."""
    from . import _ahead
    from ._kernels import remesh as kr

    if not run.opts.iterations:
        return _ahead.Ahead()   # no stage after the first one would use it
    pos, _, feat, _, vclass, _ = run.arrays()
    return _ahead.start("meshkit.remesh:_compile_stages", {}, kr.tangential_smooth,
                        (run.mesh._conn(), pos, feat, vclass, 1.0, pos))


def _compile_stages():
    """Run the stages of :func:`remesh` from :func:`_smooth_and_project` on, once each, on a
    tiny mesh (the default options): their kernels get compiled. :mod:`._ahead` does this in
    a second process on a first run."""
    from . import shapes

    mesh = shapes.icosphere(1)
    opts = RemeshOptions.from_arguments(
        edge_length=None, iterations=1, preserve_boundary=True, feature_angle=None,
        preserve_creases=True, project=True, adaptive=False, progress=None,
        return_report=True)
    run = _prepare(mesh, opts)
    _smooth_and_project(run)
    _rescale_sizing(run)
    _clean_up(run)
    if run.mesh.can_collapse_edge(0):
        run.mesh.collapse_edge(0)   # so that the compaction has something to remove
    _finish(run, time.perf_counter())


# -- the stages -------------------------------------------------------------------------------

class _Run:
    """The working state the stages share: the mesh being remeshed (its attribute tables
    hold positions, sizing, feature flags, crease, vertex classes and sharp flags), the
    projection targets, kernel scratch buffers, valences and counters."""

    def __init__(self, mesh, opts, L, v0, f0, fe, tree, faces_in):
        self.mesh = mesh
        self.opts = opts
        self.L = L                  # target edge length
        self.v0, self.f0 = v0, f0   # the input triangles (projection targets)
        self.fe = fe                # the input feature edges, (k, 2) vertex indices
        self.tree = tree            # libigl AABB tree over (v0, f0)
        self.faces_in = faces_in
        self.size0 = None           # the input's sizing (adaptive projection carries it)
        self.sizing_scale = 1.0     # current factor of the sizing over the initial one
        self.n_corners = 0
        self.had_crease = False     # the input had edge_data["crease"] (kept in the result)
        self.out = np.zeros(8, np.int64)
        self.buf = np.zeros(16)
        self.ibuf = np.zeros(4, np.int64)
        self.val = self.bnd = None  # valences and boundary flags per vertex slot
        self.stats = {"splits": 0, "collapses": 0, "valence_collapses": 0, "flips": 0}
        self.ahead = None           # the second process compiling later stages (first run)

    def arrays(self):
        """The raw (capacity-long) attribute buffers the kernels work on: positions, sizing,
        feature flags, crease, vertex class, sharp flags."""
        vd, ed = self.mesh.vertex_data, self.mesh.edge_data
        return (vd.raw("position"), vd.raw("size"), ed.raw("feature"), ed.raw("crease"),
                vd.raw("vclass"), vd.raw("sharp"))


def _prepare(mesh, opts):
    """Stage 1: the working copy (compact, triangulated, no corner attributes) with its
    feature flags, crease, sizing, sharp flags and vertex classes, and the projection
    targets."""
    work = mesh if mesh.is_compact else mesh.compacted()
    work = work.triangulate() if not work.is_triangle_mesh() else work.copy()
    if work.n_faces == 0:
        raise InvalidInputError("mesh has no faces to remesh")
    for name in list(work.corner_data):
        del work.corner_data[name]
    faces_in = work.n_faces
    v0, f0 = work.to_faces()
    v0 = np.ascontiguousarray(v0, np.float64)
    f0 = np.ascontiguousarray(np.asarray(f0), np.int64)
    ev0 = work.edge_vertices()
    edge_length = opts.edge_length
    if edge_length is None:
        edge_length = _mean_length(v0, ev0)
    L = float(edge_length)
    diag = geometry.diagonal_length(v0.min(axis=0), v0.max(axis=0))
    if diag == 0:
        raise InvalidInputError("all vertices coincide (the bounding-box diagonal is 0): "
                                "nothing to remesh")
    if not np.isfinite(diag):
        raise InvalidInputError("the bounding-box diagonal overflows float64")
    check_options(edge_length=L, diagonal=diag)
    feat0 = _feature_edges(work, opts.preserve_boundary, opts.preserve_creases,
                           opts.feature_angle)
    # projection targets: the input triangles, and its feature edges for line vertices
    import igl

    tree = igl.AABB()
    tree.init(v0, f0)
    fe = np.ascontiguousarray(ev0[feat0 != 0], np.int64)
    nv = work.n_vertices
    work.edge_data["feature"] = feat0
    crease = (np.asarray(work.edge_data["crease"], np.float64) if "crease" in work.edge_data
              else np.zeros(work.n_edges))
    run = _Run(work, opts, L, v0, f0, fe, tree, faces_in)
    run.had_crease = "crease" in work.edge_data
    work.edge_data["crease"] = crease
    work.vertex_data["size"] = _sizing(work, L, opts.adaptive)
    sharp = np.zeros(nv, np.bool_)
    if opts.preserve_creases and "corner" in work.vertex_data:
        sharp |= np.asarray(work.vertex_data["corner"]) > 0
    work.vertex_data["sharp"] = sharp
    work.vertex_data["vclass"] = np.zeros(nv, np.int8)
    run.n_corners = _classify_vertices(run)
    run.size0 = work.vertex_data["size"].copy()
    return run


def _classify_vertices(run):
    """Vertex classes (smooth, feature line, corner) from the feature edges, kinks of more
    than :data:`_KINK_DEGREES` and tagged corners; input corners stay corners for good.
    Returns the number of corners."""
    from ._kernels import features as kf

    m = run.mesh
    nv = m.n_vertices
    cos_kink = float(np.cos(np.radians(_KINK_DEGREES)))
    pos, size, feat, crease_a, vclass, sharp_a = run.arrays()
    kf.vertex_classes(m._conn(), pos, feat, sharp_a, cos_kink, vclass)
    sharp_a |= vclass == kf.CORNER      # input corners stay corners
    return int(np.count_nonzero(sharp_a[:nv]))


def _iteration(run):
    """Stage 2, one iteration: split, collapse, flip, valence collapses, smooth and project,
    and the sizing rescaled towards the target."""
    _split_long(run)
    _collapse_short(run)
    _count_valences(run)
    for _ in range(_FLIP_SWEEPS):
        if _flip_valence(run) == 0:
            break
    # clusters of irregular vertices that flips cannot resolve: collapse them away
    if _collapse_valence(run):
        _flip_valence(run)
    _smooth_and_project(run)
    if not run.opts.adaptive:
        _rescale_sizing(run)


def _relax(run):
    """Stage 3, one round: valence collapses, one valence flip sweep, smoothing and
    projection, without splits and collapses by length."""
    _count_valences(run)
    _collapse_valence(run)
    _flip_valence(run)
    _smooth_and_project(run)


def _clean_up(run):
    """Stage 4: Delaunay-like flips in near-flat regions, flips of the triangles still under
    the minimum angle, one last smoothing and projection."""
    _flip_flat(run)
    _flip_min_angle(run)
    _smooth_and_project(run)


def _split_long(run):
    """Split every edge longer than :data:`_SPLIT` x the sizing at its ends (growing the
    mesh's capacity as the kernel asks for it)."""
    from ._kernels import remesh as kr

    m, out = run.mesh, run.out
    start = 0
    while True:
        lengths_need = m.n_edge_slots
        m.reserve(m.n_vertex_slots + lengths_need // 2 + 16,
                  m.n_edge_slots + 3 * (lengths_need // 2) + 48,
                  m.n_face_slots + lengths_need + 32)
        pos, size, feat, crease_a, vclass, _ = run.arrays()
        out[6] = 0
        start = kr.split_long(m._conn(), pos, size, feat, crease_a, vclass, _SPLIT,
                              start, out)
        run.stats["splits"] += int(out[6])
        if start < 0:
            break


def _collapse_short(run):
    """Collapse edges shorter than :data:`_COLLAPSE` x the sizing when no resulting edge
    exceeds :data:`_SPLIT` x."""
    from ._kernels import remesh as kr

    m, out = run.mesh, run.out
    pos, size, feat, crease_a, vclass, _ = run.arrays()
    run.stats["collapses"] += int(kr.collapse_short(m._conn(), pos, size, feat, crease_a,
                                                    vclass, _COLLAPSE, _SPLIT, out))


def _count_valences(run):
    """Fresh valences and boundary flags per vertex slot (``run.val``, ``run.bnd``); the
    flips and valence collapses keep them current."""
    from ._kernels import remesh as kr

    m = run.mesh
    pos = run.arrays()[0]
    val = np.zeros(m.n_vertex_slots, np.int64)
    bnd = np.zeros(m.n_vertex_slots, np.int64)
    kr.valences(m._conn(), pos, val, bnd)
    run.val, run.bnd = val, bnd


def _flip_valence(run):
    """One sweep of flips towards valence 6 (4 on the boundary); returns the flip count."""
    from ._kernels import flips as kfl

    m, val, bnd, buf, ibuf = run.mesh, run.val, run.bnd, run.buf, run.ibuf
    pos, _, feat, _, _, _ = run.arrays()
    nf = int(kfl.valence_flips(m._conn(), pos, feat, val, bnd, buf, ibuf))
    run.stats["flips"] += nf
    return nf


def _collapse_valence(run):
    """Collapse edges whose removal regularizes the valences around them (within the same
    :data:`_SPLIT` length bound as the length collapses); ``run.val`` stays current. Returns
    the collapse count."""
    from ._kernels import remesh as kr

    m, val, bnd, out, ibuf = run.mesh, run.val, run.bnd, run.out, run.ibuf
    pos, size, feat, crease_a, vclass, _ = run.arrays()
    n = int(kr.collapse_valence(m._conn(), pos, size, feat, crease_a, vclass, val,
                                bnd, _SPLIT, out, ibuf))
    run.stats["valence_collapses"] += n
    return n


def _smooth_and_project(run):
    """Tangential smoothing and (with ``project``) projection; a vertex whose move turned
    one of its faces by more than acos(:data:`_COS_FOLD`) = 60 degrees (a fold in the
    making, on thin or strongly curved parts) goes back to where it was, over up to
    :data:`_UNFOLD_ROUNDS` rounds."""
    from ._kernels import remesh as kr

    if run.ahead is not None:
        run.ahead.wait()    # it compiled the kernels from here on (first run)
    m = run.mesh
    m._touch()
    pos = run.arrays()[0]
    conn = m._conn()
    before = pos.copy()
    _smooth(run)
    if run.opts.project:
        _project(run)
    kr.undo_folds(conn, pos, before, _COS_FOLD, _UNFOLD_ROUNDS, np.empty(len(pos), np.uint8))
    m._touch()


def _smooth(run):
    """One full Jacobi step (``lam`` = 1.0 in the call) of tangential smoothing: a smooth
    vertex moves towards the area-weighted mean of its faces' centroids, within its tangent
    plane; a feature-line vertex towards the midpoint of its two feature neighbours, along
    the line; corners stay."""
    from ._kernels import remesh as kr

    m = run.mesh
    pos, _, feat, _, vclass, _ = run.arrays()
    kr.tangential_smooth(m._conn(), pos, feat, vclass, 1.0, np.empty_like(pos))


def _project(run):
    """Smooth vertices onto the closest point of the input triangles (with ``adaptive``,
    taking the input sizing there along), feature-line vertices onto the closest input
    feature edge."""
    import igl

    from ._kernels import features as kf

    m = run.mesh
    pos, size, feat, _, vclass, _ = run.arrays()
    live = np.flatnonzero(~m._v_dead[:m.n_vertex_slots] & (m._v_he[:m.n_vertex_slots] >= 0))
    cls = vclass[live]
    smooth = live[cls == kf.SMOOTH]
    line = live[cls == kf.LINE]
    if len(smooth):
        _, fi, c = run.tree.squared_distance(run.v0, run.f0, np.ascontiguousarray(pos[smooth]))
        pos[smooth] = c
        if run.opts.adaptive:
            size[smooth] = run.size0[run.f0[fi]].mean(axis=1)
    if len(line) and len(run.fe):
        _, _, c = igl.point_mesh_squared_distance(np.ascontiguousarray(pos[line]), run.v0,
                                                  run.fe)
        pos[line] = c


def _rescale_sizing(run):
    """Hit the target: split at :data:`_SPLIT` and collapse at :data:`_COLLAPSE` x the sizing
    settle on a mean edge length 2-15% under it (the balance depends on the surface), so the
    sizing is rescaled until the mean edge length is L (a fixed point: scale * L / mean),
    the overall factor kept within :data:`_SIZING_SCALE_RANGE`."""
    m = run.mesh
    lo, hi = _SIZING_SCALE_RANGE
    new = float(np.clip(run.sizing_scale * run.L / _mean_edge_length(m), lo, hi))
    run.arrays()[1][:m.n_vertex_slots] *= new / run.sizing_scale
    run.sizing_scale = new


_NO_UV = np.zeros((1, 2))              # the Delaunay flips carry no corner UVs here
_NO_QUEUE = np.zeros(1, np.uint8)      # one pass per call: no queue


def _flat_flip_options():
    """The clean-up's Delaunay flip options: one pass per call, no UVs, between triangles
    within :data:`_FLAT_DEGREES` of coplanar."""
    from ._kernels import flips as kfl

    return kfl.FlipOptions(cos_dihedral=float(np.cos(np.radians(_FLAT_DEGREES))),
                           cos_gate=-1.0, eps=1e-12, orient=kfl.ORIENT_SUM, max_passes=1,
                           has_uv=False)


def _flip_flat(run):
    """Up to :data:`_FLAT_FLIP_SWEEPS` sweeps of flips between triangles within
    :data:`_FLAT_DEGREES` of coplanar, where a flip raises the smaller minimum angle."""
    from ._kernels import flips as kfl

    m, buf, ibuf = run.mesh, run.buf, run.ibuf
    pos, size, feat, crease_a, vclass, _ = run.arrays()
    for _ in range(_FLAT_FLIP_SWEEPS):
        if kfl.delaunay_flips(m._conn(), pos, feat, _NO_UV, _flat_flip_options(), buf, ibuf,
                              _NO_QUEUE) == 0:
            break


def _flip_min_angle(run):
    """Triangles still under :data:`_MIN_ANGLE` degrees: flip them across bends of up to 60
    degrees (the cosine 0.5 in the call) where that raises the smaller minimum angle."""
    from ._kernels import flips as kfl

    m, buf, ibuf = run.mesh, run.buf, run.ibuf
    pos, size, feat, crease_a, vclass, _ = run.arrays()
    steep = _flat_flip_options()._replace(cos_dihedral=0.5,
                                          cos_gate=float(np.cos(np.radians(_MIN_ANGLE))))
    kfl.delaunay_flips(m._conn(), pos, feat, _NO_UV, steep, buf, ibuf, _NO_QUEUE)


def _finish(run, t_start, report=True):
    """The compact result (feature flags as float, crease only if the input had it, the
    working attributes dropped) and its report (None unless ``report``: its quality
    measures take a pass over the result)."""
    m = run.mesh
    m.compact()
    feature_out = np.asarray(m.edge_data["feature"]).astype(np.float64)
    for name in ("size", "sharp", "vclass"):
        del m.vertex_data[name]
    m.edge_data["feature"] = feature_out
    if not run.had_crease:
        del m.edge_data["crease"]
    if not report:
        return m, None
    report = RemeshReport(faces_in=run.faces_in, faces_out=m.n_faces, edge_length=run.L,
                          iterations=run.opts.iterations,
                          feature_edges=int(np.count_nonzero(feature_out)),
                          feature_corners=run.n_corners, seconds=time.perf_counter() - t_start,
                          quality=remesh_quality(m, feature_out > 0))
    report.quality.update(run.stats)
    return m, report
