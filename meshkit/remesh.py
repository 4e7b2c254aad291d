"""Isotropic remeshing with feature preservation (Botsch & Kobbelt 2004).

``mk.remesh(mesh, edge_length=L)`` turns a triangulation into near-equilateral triangles of
edge length about L with valences close to 6, staying on the input surface, keeping its
boundaries and sharp features. Each iteration splits edges longer than 4/3 L, collapses edges
shorter than 4/5 L (when no resulting edge exceeds 4/3 L), flips edges towards valence 6 (4 on
the boundary), collapses edges whose removal regularizes clusters of irregular vertices that
flips cannot resolve, smooths tangentially and projects the vertices back onto the input.
"""

import time
from dataclasses import dataclass

import numpy as np

from . import geometry
from ._options import OptionChecker
from .errors import InvalidInputError

__all__ = ["remesh", "check_options", "RemeshReport", "remesh_quality"]

_SPLIT = 4.0 / 3.0
_COLLAPSE = 4.0 / 5.0
# a line vertex whose two feature edges turn by more than this is a corner of its line
_KINK_DEGREES = 35.0
# final clean-up: flips between triangles this close to coplanar (degrees)
_FLAT_DEGREES = 15.0
# valence flips: sweeps over all edges per iteration (each sweep sees the previous flips)
_FLIP_SWEEPS = 3
# relaxation rounds after the iterations (flips, smoothing, projection; no splits/collapses)
_RELAX = 5
# triangles below this minimum angle (degrees) get a last flip across a bend of up to 60
_MIN_ANGLE = 20.0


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


def _normals(pos, tris):
    return np.cross(pos[tris[:, 1]] - pos[tris[:, 0]], pos[tris[:, 2]] - pos[tris[:, 0]])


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
    ne = mesh.n_edge_slots
    live = np.flatnonzero(~mesh._e_dead[:ne])
    ends = mesh._he_tail[: 2 * ne].reshape(-1, 2)[live]
    p = mesh.vertex_data.raw("position")
    return float(np.linalg.norm(p[ends[:, 0]] - p[ends[:, 1]], axis=1).mean())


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
    bnd_e = (hf < 0).any(axis=1)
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


def check_options(*, edge_length=None, iterations=10, feature_angle=None, diagonal=None,
                  names=None):
    """Check the options of :func:`remesh` without a mesh (the CLI and
    :func:`meshkit.crossval.compare` call it too, so every entry point refuses the same values
    with the same message, before reading anything).

    Parameters
    ----------
    edge_length, iterations, feature_angle
        As for :func:`remesh`.
    diagonal : float, optional
        The input's bounding-box diagonal: with it, an edge_length under 1e-4 of it (more
        than ~10^8 triangles) is refused too.
    names : dict, optional
        Name to show for each parameter in the message (e.g. ``{"edge_length":
        "--edge-length"}``).

    Raises
    ------
    InvalidInputError
        The first bad option; its ``option`` attribute is the parameter name.
    """
    check = OptionChecker(names)
    bad, number = check.bad, check.number

    it = number("iterations", iterations)
    if not (np.isfinite(it) and it == int(it) and it >= 0):
        bad("iterations", f"must be a non-negative integer, got {iterations}")
    if feature_angle is not None and not 0.0 < number("feature_angle", feature_angle) < 180.0:
        bad("feature_angle", f"must lie in (0, 180) degrees, got {feature_angle}")
    if edge_length is not None:
        L = number("edge_length", edge_length)
        if not (np.isfinite(L) and L > 0):
            bad("edge_length", f"must be a positive number, got {edge_length}")
        if diagonal is not None and L < 1e-4 * diagonal:
            bad("edge_length", f"{L:g} is below 1e-4 of the bounding-box diagonal "
                               f"({diagonal:g}): that would make more than ~10^8 triangles")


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
        length.
    iterations : int
        Split / collapse / flip / smooth / project rounds (default 10).
    preserve_boundary : bool
        Boundary edges are feature lines.
    feature_angle : float, optional
        Degrees: interior edges whose two faces' normals differ by more than this are feature
        lines too (e.g. 40 for CAD models).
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

    Notes
    -----
    Feature rules: feature edges may be split but are never flipped; a feature-line vertex
    (exactly two feature edges) only collapses along its line and only smooths and projects
    along it; feature corners (other numbers of feature edges, kinks of a feature line by more
    than 35 degrees, tagged corners) never move and are never removed. Collapses also refuse to
    turn a face by more than 60 degrees. After the valence flips of each iteration, interior
    edges between smooth vertices whose collapse (to the midpoint) lowers the valence deviation
    of the vertices involved are collapsed, within the same 4/3 L bound: flips alone stall at
    clusters of 5-7 pairs (docs/remeshing.md). After the iterations, edges between nearly
    coplanar triangles (within 15 degrees) are flipped where that raises the smaller minimum
    angle, followed by one smoothing and projection step.
    After each iteration the sizing is rescaled by L / (mean edge length), within [0.8, 1.5]
    of L overall (not with ``adaptive``), so the mean edge length lands on L (within 3% on the
    tested meshes): the split and collapse thresholds alone settle 2-15% under it.
    """
    from ._kernels import features as kf
    from ._kernels import flips as kfl
    from ._kernels import remesh as kr

    t_start = time.perf_counter()
    check_options(edge_length=edge_length, iterations=iterations, feature_angle=feature_angle)
    mesh.check_positions()
    scale = geometry.power_of_two_scale(mesh)
    if scale != 1.0:
        # extreme coordinates (squared lengths would overflow or underflow): remesh an exactly
        # rescaled copy (a power of two changes no digit) and scale the result back
        scaled = mesh.compacted()
        scaled.positions = scaled.positions * scale
        out, rep = remesh(scaled, edge_length=None if edge_length is None else edge_length * scale,
                          iterations=iterations, preserve_boundary=preserve_boundary,
                          feature_angle=feature_angle, preserve_creases=preserve_creases,
                          project=project, adaptive=adaptive, progress=progress,
                          return_report=True)
        out.positions = out.positions / scale
        rep.edge_length /= scale
        rep.quality["edge_mean"] /= scale   # the other measures are scale-free
        return (out, rep) if return_report else out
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
    feat0 = _feature_edges(work, preserve_boundary, preserve_creases, feature_angle)
    # projection targets: the input triangles, and its feature edges for line vertices
    import igl

    tree = igl.AABB()
    tree.init(v0, f0)
    fe = np.ascontiguousarray(ev0[feat0 != 0], np.int64)
    nv = work.n_vertices
    work.edge_data["feature"] = feat0
    crease = (np.asarray(work.edge_data["crease"], np.float64) if "crease" in work.edge_data
              else np.zeros(work.n_edges))
    had_crease = "crease" in work.edge_data
    work.edge_data["crease"] = crease
    work.vertex_data["size"] = _sizing(work, L, adaptive)
    sharp = np.zeros(nv, np.bool_)
    if preserve_creases and "corner" in work.vertex_data:
        sharp |= np.asarray(work.vertex_data["corner"]) > 0
    work.vertex_data["sharp"] = sharp
    work.vertex_data["vclass"] = np.zeros(nv, np.int8)
    cos_kink = float(np.cos(np.radians(_KINK_DEGREES)))
    m = work

    def arrays():
        vd, ed = m.vertex_data, m.edge_data
        return (vd.raw("position"), vd.raw("size"), ed.raw("feature"), ed.raw("crease"),
                vd.raw("vclass"), vd.raw("sharp"))

    pos, size, feat, crease_a, vclass, sharp_a = arrays()
    kf.vertex_classes(m._conn(), pos, feat, sharp_a, cos_kink, vclass)
    sharp_a |= vclass == kf.CORNER      # input corners stay corners
    n_corners = int(np.count_nonzero(sharp_a[:nv]))
    out = np.zeros(8, np.int64)
    buf = np.zeros(16)
    ibuf = np.zeros(4, np.int64)
    no_uv = np.zeros((1, 2))              # the Delaunay flips carry no corner UVs here
    no_queue = np.zeros(1, np.uint8)      # one pass per call: no queue

    def project_now():
        pos, size, feat, _, vclass, _ = arrays()
        live = np.flatnonzero(~m._v_dead[:m.n_vertex_slots] & (m._v_he[:m.n_vertex_slots] >= 0))
        cls = vclass[live]
        smooth = live[cls == kf.SMOOTH]
        line = live[cls == kf.LINE]
        if len(smooth):
            _, fi, c = tree.squared_distance(v0, f0, np.ascontiguousarray(pos[smooth]))
            pos[smooth] = c
            if adaptive:
                size[smooth] = size0[f0[fi]].mean(axis=1)
        if len(line) and len(fe):
            _, _, c = igl.point_mesh_squared_distance(np.ascontiguousarray(pos[line]), v0, fe)
            pos[line] = c

    def smooth_and_project():
        """Tangential smoothing and projection; a vertex whose move turned one of its faces by
        more than 60 degrees (a fold in the making, on thin or strongly curved parts) goes
        back to where it was."""
        m._touch()
        pos, _, feat, _, vclass, _ = arrays()
        tris = m.he_tail[m.face_corner_matrix()]
        before = pos.copy()
        n0 = _normals(before, tris)
        kr.tangential_smooth(m._conn(), pos, feat, vclass, 1.0, np.empty_like(pos))
        if project:
            project_now()
        for _ in range(4):
            n1 = _normals(pos, tris)
            dot = np.einsum("ij,ij->i", n0, n1)
            bad = dot < 0.5 * np.linalg.norm(n0, axis=1) * np.linalg.norm(n1, axis=1)
            bad |= ~(np.linalg.norm(n1, axis=1) > 0)
            if not bad.any():
                break
            vs = np.unique(tris[bad])
            pos[vs] = before[vs]
        m._touch()

    def valence_collapses():
        """Collapse edges whose removal regularizes the valences around them (within the same
        4/3 length bound as the length collapses); ``val`` stays current."""
        pos, size, feat, crease_a, vclass, _ = arrays()
        n = int(kr.collapse_valence(m._conn(), pos, size, feat, crease_a, vclass, val,
                                    bnd, _SPLIT, out, ibuf))
        stats["valence_collapses"] += n
        return n

    size0 = work.vertex_data["size"].copy()
    scale = 1.0
    stats = {"splits": 0, "collapses": 0, "valence_collapses": 0, "flips": 0}
    for it in range(int(iterations)):
        # 1. split long edges (grow capacity as needed)
        start = 0
        while True:
            pos, size, feat, crease_a, vclass, _ = arrays()
            lengths_need = m.n_edge_slots
            m.reserve(m.n_vertex_slots + lengths_need // 2 + 16,
                      m.n_edge_slots + 3 * (lengths_need // 2) + 48,
                      m.n_face_slots + lengths_need + 32)
            pos, size, feat, crease_a, vclass, _ = arrays()
            out[6] = 0
            start = kr.split_long(m._conn(), pos, size, feat, crease_a, vclass, _SPLIT,
                                  start, out)
            stats["splits"] += int(out[6])
            if start < 0:
                break
        # 2. collapse short edges
        pos, size, feat, crease_a, vclass, _ = arrays()
        stats["collapses"] += int(kr.collapse_short(m._conn(), pos, size, feat, crease_a,
                                                    vclass, _COLLAPSE, _SPLIT, out))
        # 3. flips towards regular valence
        val = np.zeros(m.n_vertex_slots, np.int64)
        bnd = np.zeros(m.n_vertex_slots, np.int64)
        kr.valences(m._conn(), pos, val, bnd)
        for _ in range(_FLIP_SWEEPS):
            nf = int(kfl.valence_flips(m._conn(), pos, feat, val, bnd, buf, ibuf))
            stats["flips"] += nf
            if nf == 0:
                break
        # clusters of irregular vertices that flips cannot resolve: collapse them away
        if valence_collapses():
            stats["flips"] += int(kfl.valence_flips(m._conn(), pos, feat, val, bnd, buf,
                                                   ibuf))
        # 4. tangential smoothing, 5. projection
        smooth_and_project()
        # 6. hit the target: split at 4/3 and collapse at 4/5 of the sizing settle on a mean
        # edge length 2-15% under it (the balance depends on the surface), so the sizing is
        # rescaled until the mean edge length is L (a fixed point: scale * L / mean)
        if not adaptive:
            new = float(np.clip(scale * L / _mean_edge_length(m), 0.8, 1.5))
            arrays()[1][:m.n_vertex_slots] *= new / scale
            scale = new
        if progress is not None:
            progress(it + 1, int(iterations))
    # relaxation: valence flips, smoothing and projection without splits and collapses, then
    # Delaunay-like flips in near-flat regions and one last smoothing + projection
    if iterations:
        for _ in range(_RELAX):
            val = np.zeros(m.n_vertex_slots, np.int64)
            bnd = np.zeros(m.n_vertex_slots, np.int64)
            kr.valences(m._conn(), pos, val, bnd)
            valence_collapses()
            stats["flips"] += int(kfl.valence_flips(m._conn(), pos, feat, val, bnd, buf,
                                                   ibuf))
            smooth_and_project()
        pos, size, feat, crease_a, vclass, _ = arrays()
        # one pass per call, no UVs: flat regions first, then the steep remaining slivers
        flat = kfl.FlipOptions(cos_dihedral=float(np.cos(np.radians(_FLAT_DEGREES))),
                               cos_gate=-1.0, eps=1e-12, orient=kfl.ORIENT_SUM, max_passes=1,
                               has_uv=False)
        steep = flat._replace(cos_dihedral=0.5, cos_gate=float(np.cos(np.radians(_MIN_ANGLE))))
        for _ in range(3):
            if kfl.delaunay_flips(m._conn(), pos, feat, no_uv, flat, buf, ibuf, no_queue) == 0:
                break
        # triangles still below the minimum angle: flip them across creases up to 60 degrees
        kfl.delaunay_flips(m._conn(), pos, feat, no_uv, steep, buf, ibuf, no_queue)
        smooth_and_project()
    m.compact()
    feature_out = np.asarray(m.edge_data["feature"]).astype(np.float64)
    for name in ("size", "sharp", "vclass"):
        del m.vertex_data[name]
    m.edge_data["feature"] = feature_out
    if not had_crease:
        del m.edge_data["crease"]
    report = RemeshReport(faces_in=faces_in, faces_out=m.n_faces, edge_length=L,
                          iterations=int(iterations),
                          feature_edges=int(np.count_nonzero(feature_out)),
                          feature_corners=n_corners, seconds=time.perf_counter() - t_start,
                          quality=remesh_quality(m, feature_out > 0))
    report.quality.update(stats)
    return (m, report) if return_report else m
