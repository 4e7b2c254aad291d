"""Quadric-error (Garland-Heckbert) simplification that keeps the mesh a valid manifold.

``mk.simplify(mesh, ratio=0.1)`` collapses edges, cheapest first, until the face budget is met.
Every collapse passes the link condition and boundary rules of
:meth:`Mesh.can_collapse_edge`, must not turn any face by more than ``max_normal_deviation``,
must not create a triangle of quality below ``min_quality`` (unless its neighbourhood already
had a worse one), and respects features: boundaries, creases and UV seams are feature lines
whose vertices only slide along them, into existing feature vertices, and feature corners
never move. So the output keeps genus, boundary loops, sharp edges and UV charts.
"""

import time
from dataclasses import dataclass

import numpy as np

from . import geometry
from ._options import Option, OptionChecker, OptionSpec

__all__ = ["simplify", "check_options", "SimplifyReport", "face_quadrics"]

_PLACEMENTS = {"optimal": 0, "midpoint": 1, "endpoint": 2}
# a collapse may not make two adjacent faces fold onto each other (normals at more than
# ~154 degrees, the fold-over measure of the acceptance checks)
_COS_FOLD = -0.9
# two triangles this close to coplanar are one flat region for the final sliver flips
_COS_FLAT = float(np.cos(np.radians(0.05)))
# sweeps of those final flips over all edges (each sweep sees the previous flips)
_FLAT_FLIP_SWEEPS = 5
# the collapse loop returns to Python (for ``progress``) after this many collapses, or a 50th
# of the faces if that is more; the result does not depend on it
_PROGRESS_COLLAPSES = 1000


@dataclass
class SimplifyReport:
    """What :func:`simplify` did (``return_report=True``)."""

    faces_in: int
    faces_out: int
    target_faces: int
    collapses: int
    triangulated: bool
    stopped: str          # "target", "max_error" or "no valid collapse left"
    seconds: float
    feature_edges: int

    def __str__(self):
        tri = " (polygons triangulated first)" if self.triangulated else ""
        return (f"{self.faces_in:,} -> {self.faces_out:,} faces{tri} in {self.seconds:.2f} s, "
                f"stopped: {self.stopped}")


def face_quadrics(positions, tris):
    """Area-weighted plane quadrics of triangles: (n_tris, 10) upper-triangle coefficients of
    area * [n; d][n; d]^T (n unit normal, d = -n . p), and the areas."""
    p0, p1, p2 = positions[tris[:, 0]], positions[tris[:, 1]], positions[tris[:, 2]]
    n = np.cross(p1 - p0, p2 - p0)
    area2 = np.linalg.norm(n, axis=1)
    ok = area2 > 0
    n[ok] /= area2[ok, None]
    d = -np.einsum("ij,ij->i", n, p0)
    return _plane_quadrics(n, d, 0.5 * area2), 0.5 * area2


def _plane_quadrics(n, d, w):
    a, b, c = n[:, 0], n[:, 1], n[:, 2]
    return w[:, None] * np.stack([a * a, a * b, a * c, a * d, b * b, b * c, b * d, c * c, c * d,
                                  d * d], axis=1)


# Regularization: every vertex also gets a small isotropic point quadric w |x - p_v|^2, with
# w = _REGULARIZATION times the vertex's face area (added in quadric.setup_vertex_data). In flat
# and cylindrical regions the plane quadrics leave the optimum undetermined along the valley, so
# numerical noise would decide where merged vertices go; the point term keeps the 3x3 systems
# invertible and the optimum near the merged vertices (the idea of Trettner and Kobbelt's
# probabilistic quadrics, 2020, in its simplest form). It lowered the spread of the Hausdorff
# error on fandisk at 1% from 0.85-1.29x to 0.94-1.0x of pymeshlab's over perturbed copies,
# and changed nothing on smooth meshes.
_REGULARIZATION = 1e-4


def _scatter(target, index, values):
    for k in range(values.shape[1]):
        target[:, k] += np.bincount(index, weights=values[:, k], minlength=target.shape[0])


# The rules of simplify's options (the defaults are simplify's signature).
OPTIONS = OptionSpec("simplify", {
    "target_faces": Option("int", low=0, none=True),
    "ratio": Option("float", low=0, low_open=True, high=1, none=True),
    "max_error": Option("float", low=0, finite=False, none=True),
    "preserve_boundary": Option("flag"),
    "boundary_weight": Option("float", low=0),
    "preserve_creases": Option("flag"),
    "preserve_seams": Option("flag"),
    "placement": Option("choice", choices=tuple(_PLACEMENTS)),
    "max_normal_deviation": Option("float", low=0, low_open=True, high=180, unit=" degrees"),
    "min_quality": Option("float", low=0, high=1, high_open=True),
    "soft_quality": Option("float", low=0, high=1),
    "progress": Option("callable"),
    "return_report": Option("flag"),
})


def check_options(*, names=None, **options):
    """Check options of :func:`simplify` without a mesh (the CLI, :func:`meshkit.batch.run`
    and :func:`meshkit.crossval.compare` call it too, so every entry point refuses the same
    values with the same message, before reading anything or importing a kernel).

    Parameters
    ----------
    names : dict, optional
        Name to show for each parameter in the message (e.g. ``{"target_faces": "--faces"}``);
        parameters not in it are shown by their own name.
    **options
        Keyword options of :func:`simplify` (those not given are not checked; at least one of
        ``target_faces``, ``ratio`` and ``max_error`` must be given and not None).

    Returns
    -------
    dict
        The given options, converted (``target_faces`` int, numbers float).

    Raises
    ------
    InvalidInputError
        An unknown option or the first bad value (a bool or a string where a number belongs,
        NaN, out of range, an unknown choice); no budget; both ``target_faces`` and
        ``ratio``. Its ``option`` attribute is the parameter name.
    """
    check = OptionChecker(names)
    values = OPTIONS.check(options, names)
    name = check.name
    if all(values.get(k) is None for k in ("target_faces", "ratio", "max_error")):
        check.fail("target_faces", f"give {name('target_faces')}, {name('ratio')} or "
                                   f"{name('max_error')}")
    if values.get("target_faces") is not None and values.get("ratio") is not None:
        check.fail("ratio", f"give {name('target_faces')} or {name('ratio')}, not both")
    return values


def simplify(mesh, *, target_faces=None, ratio=None, max_error=None, preserve_boundary=True,
             boundary_weight=10.0, preserve_creases=True, preserve_seams=True,
             placement="optimal", max_normal_deviation=60.0, min_quality=0.15,
             soft_quality=0.3, progress=None, return_report=False):
    """Simplify a triangle mesh (polygons are triangulated first) by quadric-error edge
    collapses; a new compact mesh is returned, the input is not changed.

    Parameters
    ----------
    mesh : Mesh
    target_faces : int, optional
        Face budget.
    ratio : float in (0, 1], optional
        Face budget as a fraction of the (triangulated) input.
    max_error : float, optional
        Largest error a collapse may have, in squared distance units of the positions: the
        area-weighted mean squared distance from the new vertex to the planes of the faces
        merged into it (Garland-Heckbert's quadric error divided by the quadric's area).
        Alone, it simplifies as far as this error allows; with a face budget, whichever comes
        first stops.
    preserve_boundary : bool
        Boundary edges are feature lines (boundary vertices stay on the input boundary
        polyline, boundary loops are never closed) and get constraint quadrics on the planes
        through them perpendicular to their face, weighted by ``boundary_weight`` times the
        squared edge length.
    preserve_creases : bool
        Edges with ``edge_data["crease"] > 0`` are feature lines too (with constraint
        quadrics on both sides), vertices with ``vertex_data["corner"] > 0`` are corners.
    preserve_seams : bool
        UV seams (edges whose two faces see different corner UVs) are feature lines, so a seam
        vertex only moves along its seam and charts stay separate; elsewhere the survivor's
        corner UVs are re-interpolated along the collapsed edge at the new position.
    placement : {"optimal", "midpoint", "endpoint"}
        Where a vertex merged from two smooth vertices goes: the quadric's minimizer (with a
        condition-number guard and a fallback to the best of the endpoints and the midpoint),
        the midpoint, or the better endpoint. Feature vertices always stay put.
    max_normal_deviation : float
        Degrees a face may turn in one collapse (prevents fold-overs).
    min_quality : float in [0, 1)
        Triangle quality 4 sqrt(3) area / (sum of squared edge lengths) (1 equilateral) below
        which a collapse may not push a triangle, unless a triangle around the collapsed edge
        was already worse (so a sliver can be replaced by a better poor triangle, and the
        mesh's worst triangle never gets worse than min(min_quality, the input's worst)).
    soft_quality : float in [0, 1]
        A collapse that would leave a triangle of quality below this (but above
        ``min_quality``) waits once: it goes back into the queue behind collapses of similar
        error that do not, with its cost raised by 1.5 to 11.5x (more the worse the triangle).
        Quality only reorders collapses, it never stops simplification short of the budget.
        0 turns the reordering off.
    progress : callable, optional
        ``progress(faces_now, target_faces)`` called periodically.
    return_report : bool
        Also return a :class:`SimplifyReport`.

    Returns
    -------
    Mesh (and SimplifyReport)

    Raises
    ------
    InvalidInputError
        No budget given, or bad option values (checked by :func:`check_options` before
        anything else, see there).

    Notes
    -----
    Garland & Heckbert 1997, "Surface simplification using quadric error metrics"; the link
    condition of Dey et al. 1999. The greedy loop runs in numba (meshkit/_kernels/qem.py)
    with a bucket queue of edges (costs within 1.5x of each other tie and pop in edge order,
    for memory locality); an edge whose collapse fails a check is set aside and tried again
    when its neighbourhood changes or when no other collapse is left.
    """
    t_start = time.perf_counter()
    opts = check_options(target_faces=target_faces, ratio=ratio, max_error=max_error,
                         preserve_boundary=preserve_boundary, boundary_weight=boundary_weight,
                         preserve_creases=preserve_creases, preserve_seams=preserve_seams,
                         placement=placement, max_normal_deviation=max_normal_deviation,
                         min_quality=min_quality, soft_quality=soft_quality,
                         progress=progress, return_report=return_report)
    mesh.check_positions()

    work = mesh if mesh.is_compact else mesh.compacted()
    triangulated = not work.is_triangle_mesh()
    work = work.triangulate() if triangulated else work.copy()
    faces_in = work.n_faces
    if ratio is not None:
        target = int(round(float(ratio) * faces_in))
    elif target_faces is not None:
        target = int(target_faces)
    else:
        target = 0
    if faces_in == 0:
        # nothing to collapse (a point set): the kernels never see zero-edge arrays
        report = SimplifyReport(faces_in=0, faces_out=0, target_faces=target, collapses=0,
                                triangulated=triangulated, stopped="target",
                                seconds=time.perf_counter() - t_start, feature_edges=0)
        return (work, report) if return_report else work
    state = _State(work, preserve_boundary, boundary_weight, preserve_creases, preserve_seams,
                   max_error, opts["soft_quality"])
    stopped = state.run(target, _PLACEMENTS[placement],
                        np.cos(np.radians(float(max_normal_deviation))), float(min_quality),
                        progress)
    out = state.finish()
    report = SimplifyReport(faces_in=faces_in, faces_out=out.n_faces, target_faces=target,
                            collapses=int(state.stats[0]), triangulated=triangulated,
                            stopped=stopped, seconds=time.perf_counter() - t_start,
                            feature_edges=int(np.count_nonzero(state.feat0)))
    return (out, report) if return_report else out


def _tiny(features=False):
    """A closed 80-triangle icosphere; with ``features``, one crease edge."""
    from . import shapes

    mesh = shapes.icosphere(1)
    if features:
        crease = np.zeros(mesh.n_edges)
        crease[0] = 1.0
        mesh.edge_data["crease"] = crease
    return mesh


def _compile_stages(features=False):
    """Run the stages of :func:`simplify` but the collapse loop on a tiny mesh with features
    or without (the default options): their kernels get compiled for that kind (UVs change
    only the loop's). :mod:`._ahead` does this in a second process on a first run.

    First one collapse: the loop's link-condition check is a kernel of its own (the other
    process may find it compiled when it gets there) and the compaction only runs on a mesh
    with removed elements."""
    mesh = _tiny(features)
    work = mesh.copy()
    if work.can_collapse_edge(0):
        work.collapse_edge(0)
    state = _State(mesh, True, 10.0, True, True, None, 0.3)
    state.run(mesh.n_faces // 2, _PLACEMENTS["optimal"], 0.5, 0.15, None, loop=False)
    # finish on the copy with the collapse: same slots as the state's arrays, and something
    # for the compaction to remove
    state.mesh = work
    state.finish()


class _State:
    """Arrays of one simplification run (normalized coordinates)."""

    def __init__(self, mesh, preserve_boundary, boundary_weight, preserve_creases,
                 preserve_seams, max_error, soft_quality):
        from ._kernels import features as kf
        from ._kernels import qem
        from ._kernels import bucketq as kb
        from ._kernels import quadric as kq

        self.mesh = mesh
        nv, ne = mesh.n_vertices, mesh.n_edges
        p = mesh.positions
        lo, hi = geometry.bounding_box(mesh)
        self.center = 0.5 * (lo + hi)
        self.scale = geometry.diagonal_length(lo, hi) or 1.0
        # a vertex's position and quadric share one 128-byte row (two adjacent cache lines):
        # the collapse loop reads both for every vertex it touches, at random places
        self.vdata = np.empty((nv, 16))
        self.pos = self.vdata[:, 0:3]
        self.max_error = -1.0 if max_error is None else float(max_error) / self.scale ** 2
        Q = self.vdata[:, 3:14]
        self.fnormal = np.empty((mesh.n_faces, 3))
        kq.setup_vertex_data(mesh._he_next, mesh._he_tail, mesh._f_he, mesh.f_dead, p,
                              self.center, self.scale, _REGULARIZATION, self.pos, Q,
                              self.fnormal)
        hf = mesh.he_face.reshape(-1, 2)
        boundary = (hf[:, 0] < 0) | (hf[:, 1] < 0)
        self.crease = np.zeros(1)   # placeholder without a crease attribute (kernel skips it)
        if "crease" in mesh.edge_data:
            self.crease = np.array(mesh.edge_data["crease"], np.float64)
        self.has_uv = "uv" in mesh.corner_data
        self.uv = (np.ascontiguousarray(mesh.corner_data["uv"]) if self.has_uv
                   else np.zeros((1, 2)))
        feat = kf.feature_edge_flags(
            mesh.he_face, mesh.he_next, boundary=preserve_boundary,
            crease=self.crease if preserve_creases and "crease" in mesh.edge_data else None,
            uv=self.uv if self.has_uv and preserve_seams else None)
        # constraint planes through feature edges, perpendicular to their faces
        constrained = (boundary & preserve_boundary) | ((feat & kf.CREASE) != 0)
        if constrained.any():
            self._add_constraints(Q, np.flatnonzero(constrained), boundary_weight)
        self.Q = Q
        self.feat = feat
        self.feat0 = feat.copy()
        self.sharp_vertex = np.zeros(nv, np.bool_)
        if preserve_creases and "corner" in mesh.vertex_data:
            self.sharp_vertex[:] = mesh.vertex_data["corner"] > 0
        self.vclass = np.zeros(nv, np.int8)
        if feat.any() or self.sharp_vertex.any():
            kf.vertex_classes(mesh._conn(), self.pos, feat, self.sharp_vertex, kf.NO_KINK,
                              self.vclass)
        else:   # no feature anywhere: every vertex is smooth, isolated ones are corners
            self.vclass[mesh._v_he[:nv] < 0] = kf.CORNER
        # per edge, one 64-byte row (qem.PLAN_* columns): cost, target xyz, halfedge, dropped,
        # deferred, spare
        self.plan = np.zeros((ne, qem.PLAN_WIDTH))
        self.valid = np.empty(ne, np.bool_)
        self.soft_quality = soft_quality
        self.queue = kb.allocate(ne)
        self.stats = np.zeros(4, np.int64)
        self.scratch_i = np.empty(qem.SI_WALK + 1024, np.int64)
        # small scratch (qem.SF_* slots), then (face, new normal) of up to 64 faces
        self.scratch_f = np.empty(qem.SF_NEW_NORMALS + 4 * 64)

    def _add_constraints(self, Q, edges, weight):
        mesh = self.mesh
        p = self.pos
        for side in (0, 1):
            h = 2 * edges + side
            f_ok = mesh.he_face[h] >= 0
            h = h[f_ok]
            if len(h) == 0:
                continue
            a = mesh.he_tail[h]
            b = mesh.he_tail[h ^ 1]
            c = mesh.he_tail[mesh.he_prev[h]]
            fn = np.cross(p[b] - p[a], p[c] - p[a])
            ab = p[b] - p[a]
            m = np.cross(ab, fn)
            ln = np.linalg.norm(m, axis=1)
            ok = ln > 0
            m[ok] /= ln[ok, None]
            d = -np.einsum("ij,ij->i", m, p[a])
            w = weight * np.einsum("ij,ij->i", ab, ab)
            cq = _plane_quadrics(m, d, w * ok)
            cq = np.column_stack([cq, np.zeros(len(h))])
            _scatter(Q, a, cq)
            _scatter(Q, b, cq)

    def run(self, target, placement, cos_max, min_quality, progress, loop=True):
        """The initial costs, the collapse loop down to ``target`` faces, the flips of flat
        slivers. Without ``loop``, everything but the loop (:func:`_compile_stages`)."""
        from . import _ahead
        from ._kernels import bucketq, flips, qem

        m = self.mesh
        conn = m._conn()
        surf = qem.Surface(self.pos, self.fnormal, self.Q, self.vclass)
        # None without feature edges, sharp vertices and creases: that specialization of the
        # kernels has no feature code (compile time); every vertex of an edge is smooth then
        has_features = (self.feat.any() or self.sharp_vertex.any()
                        or np.any(self.crease != 0.0))
        fe = (qem.Features(self.feat, self.crease, self.sharp_vertex) if has_features
              else None)
        # None without UVs: that specialization of the loop has no UV code (compile time)
        uv = self.uv if self.has_uv else None
        queue = self.queue
        opts = qem.LoopOptions(placement=int(placement), max_error=float(self.max_error),
                               cos_max=float(cos_max), min_quality=float(min_quality),
                               cos_fold=float(_COS_FOLD), soft_quality=float(self.soft_quality))
        loop_args = (conn, surf, fe, uv, queue, self.plan, opts, target)
        scratch = (self.scratch_i, self.scratch_f, self.stats)
        if loop:
            # first run: another process compiles the other stages' kernels (which depend on
            # features, not on UVs) while this one compiles the loop
            with _ahead.start("meshkit.simplify:_compile_stages",
                              {"features": bool(has_features)}, qem.init_costs,
                              (conn, surf, fe, opts, self.plan, self.valid)) as ahead:
                if ahead.proc is not None:
                    qem.collapse_loop(*loop_args, 0, *scratch)   # budget 0: compiles only
                    ahead.wait()
        qem.init_costs(conn, surf, fe, opts, self.plan, self.valid)
        bucketq.fill(queue, self.plan[:, qem.PLAN_COST], self.valid)
        budget = max(_PROGRESS_COLLAPSES, m.n_faces // 50)
        stopped = "target"
        last_reinsert_faces = -1
        while loop:
            status = qem.collapse_loop(*loop_args, budget, *scratch)
            if progress is not None:
                progress(m.n_faces, target)
            if status == qem.DONE_TARGET:
                break
            if status == qem.DONE_EXHAUSTED:
                # retry the set-aside edges once per stretch of progress
                if m.n_faces == last_reinsert_faces:
                    stopped = ("max_error" if self.max_error >= 0 else
                               "no valid collapse left")
                    break
                last_reinsert_faces = m.n_faces
                n = qem.reinsert_dropped(conn, surf, fe, opts.placement, queue, self.plan)
                if n == 0:
                    stopped = ("max_error" if self.max_error >= 0 else
                               "no valid collapse left")
                    break
        if not loop:
            qem.reinsert_dropped(conn, surf, fe, opts.placement, queue, self.plan)
        # slivers left in flat regions: flip them into better triangles (the surface is the same)
        flat = flips.FlipOptions(cos_dihedral=_COS_FLAT, cos_gate=-1.0, eps=1e-9,
                                 orient=flips.ORIENT_EACH, max_passes=_FLAT_FLIP_SWEEPS,
                                 has_uv=bool(self.has_uv))
        # the flips only read positions: a C-contiguous copy (instead of the strided view into
        # vdata) lets them share remeshing's compiled specialization (~2 s of cold compile)
        self.n_flips = flips.delaunay_flips(conn, np.ascontiguousarray(self.pos), self.feat,
                                            self.uv, flat,
                                            self.scratch_f, self.scratch_i[:4],
                                            np.zeros(m._e_dead.size, np.uint8))
        m._touch()
        return stopped

    def finish(self):
        m = self.mesh
        if self.has_uv:
            m.corner_data["uv"] = self.uv
        if "crease" in m.edge_data:
            m.edge_data["crease"] = self.crease
        vmap = m.compact()["vertex"]
        # back to input coordinates, for the survivors only
        m.positions[:] = self.pos[vmap >= 0] * self.scale + self.center
        return m
