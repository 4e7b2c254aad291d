"""mk.simplify: validity, topology, features, UVs, options; checked by invariants and closed forms.

The side-by-side quality checks against pymeshlab and fast-simplification are in
test_crossval.py.
"""

import math

import numpy as np
import pytest

import meshkit as mk
from meshkit import shapes
from meshkit.crossval import face_list_quality

from .conftest import BUNDLED, DATA, MANIFOLD_FILES, missing_shared, shared_file


def noisy(mesh, amount, seed=0):
    """Copy with every vertex moved radially by a relative ``amount`` of Gaussian noise."""
    out = mesh.copy()
    rng = np.random.default_rng(seed)
    out.positions[:] *= (1.0 + amount * rng.standard_normal(out.n_vertices))[:, None]
    return out


def boundary_vertices(mesh):
    hb = np.flatnonzero((mesh.he_face < 0) & ~mesh.e_dead[np.arange(mesh.n_halfedge_slots) >> 1])
    return np.unique(mesh.he_tail[hb])


def assert_clean(out, src):
    """Valid manifold, same genus and boundary loops as ``src``, no degenerate triangle (none
    with a corner below 0.1 degrees, unless the input already had a worse one that the checks
    could not remove: a crumpled scan region or a mesh too small to collapse)."""
    out.validate()
    assert out.is_triangle_mesh()
    a, b = src.topology(), out.topology()
    assert (b.genus, b.n_boundary_loops, b.n_components) == (a.genus, a.n_boundary_loops,
                                                             a.n_components)
    v, f = out.to_faces()
    min_angle, _, nonmanifold, _ = face_list_quality(v, np.asarray(f))
    assert nonmanifold == 0
    tri = src if src.is_triangle_mesh() else src.triangulate()
    v0, f0 = tri.to_faces()
    floor = min(0.1, face_list_quality(v0, np.asarray(f0))[0])
    assert min_angle >= floor - 1e-6, f"degenerate triangle (min angle {min_angle:.3g} deg)"


SHAPES = {
    "icosphere4": lambda: shapes.icosphere(4),
    "noisy_icosphere4": lambda: noisy(shapes.icosphere(4), 0.01),
    "torus": lambda: shapes.torus(1.0, 0.3, 48, 24),
    "noisy_torus": lambda: noisy(shapes.torus(1.0, 0.3, 48, 24), 0.01, seed=3),
    "uv_sphere_quads": lambda: shapes.uv_sphere(16, 32, quads=True),
    "grid": lambda: shapes.grid(24, 16),
    "bumpy_grid": lambda: bumpy_grid(),
}


def bumpy_grid():
    g = shapes.grid(24, 16)
    x, y = g.positions[:, 0], g.positions[:, 1]
    g.positions[:, 2] = 0.05 * np.sin(6 * x) * np.cos(5 * y)
    g.positions[:, 2] += 0.002 * np.random.default_rng(1).standard_normal(g.n_vertices)
    return g


def worst_quality(mesh):
    """min over triangles of 4 sqrt(3) area / (sum of squared edge lengths), in numpy."""
    v, f = mesh.to_faces()
    p = np.asarray(v)[np.asarray(f)]
    area = 0.5 * np.linalg.norm(np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]), axis=1)
    sq = sum(np.sum((p[:, (k + 1) % 3] - p[:, k]) ** 2, axis=1) for k in range(3))
    return float(np.min(4.0 * np.sqrt(3.0) * area / sq))


@pytest.mark.parametrize("name", ["noisy_icosphere4", "noisy_torus", "bumpy_grid", "torus"])
@pytest.mark.parametrize("min_quality", [0.15, 0.4])
def test_worst_quality_never_drops_below_min_quality_or_the_input(name, min_quality):
    # the quality rule (a new triangle below min_quality only where the neighbourhood already
    # had a worse one) keeps the mesh's worst triangle at min(min_quality, input's worst)
    src = SHAPES[name]()
    floor = min(min_quality, worst_quality(src.triangulate() if not src.is_triangle_mesh()
                                           else src))
    for ratio in (0.3, 0.05):
        out = mk.simplify(src, ratio=ratio, min_quality=min_quality)
        assert worst_quality(out) >= floor * (1 - 1e-9), (ratio, worst_quality(out), floor)


@pytest.mark.parametrize("name", sorted(SHAPES))
@pytest.mark.parametrize("ratio", [0.5, 0.1, 0.02])
def test_shapes_stay_clean_and_hit_the_budget(name, ratio):
    src = SHAPES[name]()
    out, rep = mk.simplify(src, ratio=ratio, return_report=True)
    assert_clean(out, src)
    tri = src.triangulate() if not src.is_triangle_mesh() else src
    assert rep.faces_in == tri.n_faces
    assert rep.triangulated == (not src.is_triangle_mesh())
    if rep.stopped == "target":
        # an interior collapse removes two faces, a boundary one a single face
        assert rep.target_faces - 2 < out.n_faces <= rep.target_faces
    else:
        # only possible when the topology or the features leave nothing to collapse
        assert ratio == 0.02, rep


@pytest.mark.parametrize("rel", sorted(MANIFOLD_FILES))
def test_every_manifold_file_keeps_topology_and_boundary(rel):
    src = mk.read(shared_file(rel))
    out = mk.simplify(src, ratio=0.1)
    assert_clean(out, src)
    # boundary vertices are feature vertices: they never move, so they are input boundary
    # vertices (and so on the input boundary polyline), up to the rounding of the normalized
    # coordinates the kernel works in
    if src.topology().n_boundary_loops:
        before = src.positions[boundary_vertices(src)]
        after = out.positions[boundary_vertices(out)]
        d = np.linalg.norm(after[:, None, :] - before[None, :, :], axis=2).min(axis=1)
        assert d.max() <= 1e-12 * np.linalg.norm(np.ptp(src.positions, axis=0))


def test_boundary_without_preservation_still_keeps_loops():
    src = shapes.icosphere(4)
    keep = src.positions[:, 2] < 0.5            # cut a cap off: one boundary loop
    v, f = src.to_faces()
    f = np.asarray(f)
    f = f[keep[f].all(axis=1)]
    open_sphere = mk.Mesh.from_faces(v, f)
    out = mk.simplify(open_sphere, ratio=0.05, preserve_boundary=False)
    assert_clean(out, open_sphere)
    kept = mk.simplify(open_sphere, ratio=0.05)
    # preserved, the boundary keeps all its input vertices' positions; free, it need not
    assert len(boundary_vertices(kept)) >= len(boundary_vertices(out))


def crease_cube():
    """A cube made of 768 triangles (Catmull-Clark with all 12 edges infinitely sharp keeps the
    faces flat) whose 96 edges along the cube's 12 edges are infinitely sharp creases."""
    c = shapes.cube()
    c.edge_data["crease"] = np.full(c.n_edges, np.inf)
    return mk.subdivide(c, scheme="catmull-clark", levels=3).triangulate()


def test_crease_cube_simplifies_to_its_12_triangles():
    src = crease_cube()
    assert np.isinf(src.edge_data["crease"]).sum() == 96
    out = mk.simplify(src, target_faces=12)
    out.validate()
    assert out.n_faces == 12 and out.n_vertices == 8
    corners = np.array([[x, y, z] for x in (-0.5, 0.5) for y in (-0.5, 0.5) for z in (-0.5, 0.5)])
    d = np.linalg.norm(out.positions[:, None] - corners[None], axis=2)
    assert np.allclose(d.min(axis=0), 0.0, atol=1e-12)      # every corner is there
    sharp = np.flatnonzero(np.isinf(out.edge_data["crease"]))
    assert len(sharp) == 12
    ends = out.positions[out.he_tail[2 * sharp]] - out.positions[out.he_tail[2 * sharp + 1]]
    # each sharp edge is a cube edge: unit length along one axis
    assert np.allclose(np.sort(np.abs(ends), axis=1), [[0, 0, 1]] * 12, atol=1e-12)


def charts(mesh):
    """Number of UV charts: face components joined across edges whose two sides agree."""
    import scipy.sparse as sp

    uv = mesh.corner_data["uv"]
    h = np.flatnonzero((mesh.he_face >= 0) & (mesh.he_face[np.arange(mesh.n_halfedge_slots) ^ 1]
                                               >= 0))
    h = h[h % 2 == 0]
    t = h + 1
    same = (np.all(uv[h] == uv[mesh.he_next[t]], axis=1)
            & np.all(uv[t] == uv[mesh.he_next[h]], axis=1))
    a, b = mesh.he_face[h[same]], mesh.he_face[t[same]]
    n = mesh.n_face_slots
    g = sp.coo_matrix((np.ones(len(a)), (a, b)), shape=(n, n))
    k, labels = sp.csgraph.connected_components(g, directed=False)
    return len(np.unique(labels[~mesh.f_dead]))


def seam_vertices(mesh):
    uv = mesh.corner_data["uv"]
    h = np.arange(0, mesh.n_halfedge_slots, 2)
    live = ~mesh.e_dead & (mesh.he_face[h] >= 0) & (mesh.he_face[h + 1] >= 0)
    h = h[live]
    t = h + 1
    same = (np.all(uv[h] == uv[mesh.he_next[t]], axis=1)
            & np.all(uv[t] == uv[mesh.he_next[h]], axis=1))
    return np.unique(np.r_[mesh.he_tail[h[~same]], mesh.he_tail[t[~same]]])


@pytest.mark.parametrize("placement,tol", [("optimal", 0.01), ("midpoint", 0.01),
                                           ("endpoint", 1e-9)])
def test_uvs_are_reinterpolated_on_the_equirectangular_sphere(placement, tol):
    # bundled sphere: u = longitude / 2 pi, v = 1 - colatitude / pi at every input corner; after
    # simplification each corner's UV must still be that function of its vertex's direction
    # (exactly for endpoint placement, to interpolation accuracy otherwise: the input's UV
    # spacing is 0.042 in u and 0.083 in v, stale UVs would be off by that order)
    src = mk.read(BUNDLED / "sphere_uv.obj")
    out = mk.simplify(src, ratio=0.5, placement=placement)
    assert_clean(out, src)
    hes = np.flatnonzero(out.he_face >= 0)
    uv = out.corner_data["uv"][hes]
    n = out.positions[out.he_tail[hes]]
    n = n / np.linalg.norm(n, axis=1)[:, None]
    pole = np.abs(n[:, 2]) > 1 - 1e-9
    u = (np.arctan2(n[:, 1], n[:, 0]) % (2 * np.pi)) / (2 * np.pi)
    du = np.abs((uv[:, 0] - u + 0.5) % 1.0 - 0.5)
    dv = np.abs(uv[:, 1] - (1 - np.arccos(np.clip(n[:, 2], -1, 1)) / np.pi))
    assert du[~pole].max() < tol and dv.max() < tol


def test_uv_seams_stay_seams():
    src = mk.read(BUNDLED / "sphere_uv.obj")
    out = mk.simplify(src, ratio=0.4)
    assert charts(out) == charts(src)
    # seam vertices are feature vertices: they stay at input seam vertex positions
    before = src.positions[seam_vertices(src)]
    after = out.positions[seam_vertices(out)]
    d = np.linalg.norm(after[:, None] - before[None], axis=2).min(axis=1)
    assert d.max() < 1e-12


def test_uv_seams_on_a_real_texture_atlas():
    src = mk.read(shared_file("keenan/spot_triangulated.obj"))
    out = mk.simplify(src, ratio=0.2)
    assert_clean(out, src)
    assert charts(out) == charts(src)


def test_endpoint_placement_keeps_input_positions():
    src = noisy(shapes.icosphere(4), 0.01)
    out = mk.simplify(src, ratio=0.1, placement="endpoint")
    d = np.linalg.norm(out.positions[:, None] - src.positions[None], axis=2).min(axis=1)
    assert d.max() < 1e-12


def test_optimal_placement_beats_endpoint_on_a_smooth_surface():
    # closed form: a sphere of radius 1; optimal placement can put merged vertices on the
    # sphere's outside, as the planes' least-squares point, so the mean distance is smaller
    from meshkit.crossval import hausdorff

    src = shapes.icosphere(5)
    v, f = src.to_faces()
    errs = {}
    for placement in ("optimal", "endpoint"):
        ov, of = mk.simplify(src, ratio=0.05, placement=placement).to_faces()
        errs[placement] = hausdorff((v, np.asarray(f)), (ov, np.asarray(of)), samples=20_000)[1]
    assert errs["optimal"] < errs["endpoint"]


def test_max_error_bounds_the_collapses():
    src = noisy(shapes.icosphere(4), 0.002)
    faces = []
    for e in (1e-7, 1e-6, 1e-5, 1e-4):
        out, rep = mk.simplify(src, max_error=e, return_report=True)
        assert_clean(out, src)
        assert rep.stopped in ("max_error", "no valid collapse left")
        faces.append(out.n_faces)
    assert faces == sorted(faces, reverse=True) and faces[0] > faces[-1]
    # zero error: no collapse on a curved surface has zero cost
    out = mk.simplify(src, max_error=0.0)
    assert out.n_faces == src.n_faces
    # with a budget, whichever comes first stops
    out, rep = mk.simplify(src, max_error=1e-4, target_faces=2000, return_report=True)
    assert out.n_faces >= 1999 and rep.stopped in ("target", "max_error")


def test_max_error_is_in_squared_distance_units():
    # scale the mesh by 10: the same result needs a 100x larger max_error
    src = noisy(shapes.icosphere(4), 0.002)
    big = src.copy()
    big.positions[:] *= 10.0
    a = mk.simplify(src, max_error=1e-6)
    b = mk.simplify(big, max_error=1e-4)
    assert a.n_faces == b.n_faces
    np.testing.assert_allclose(b.positions, 10 * a.positions, atol=1e-9)


def test_polygons_are_triangulated_first():
    src = shapes.torus(1.0, 0.3, 32, 16, quads=True)
    out, rep = mk.simplify(src, ratio=0.25, return_report=True)
    assert rep.triangulated and rep.faces_in == 2 * src.n_faces
    assert "triangulated" in str(rep)
    assert_clean(out, src)


def test_input_is_not_modified_and_result_is_deterministic():
    src = noisy(shapes.icosphere(4), 0.01)
    before = src.copy()
    a = mk.simplify(src, ratio=0.1)
    b = mk.simplify(src, ratio=0.1)
    np.testing.assert_array_equal(src.positions, before.positions)
    np.testing.assert_array_equal(src.he_next, before.he_next)
    np.testing.assert_array_equal(a.positions, b.positions)
    assert a.to_faces()[1].tolist() == b.to_faces()[1].tolist()
    assert a.is_compact


def test_progress_is_reported():
    seen = []
    mk.simplify(shapes.icosphere(5), ratio=0.05, progress=lambda f, t: seen.append((f, t)))
    assert seen and seen[-1][0] <= seen[-1][1]
    assert [f for f, _ in seen] == sorted([f for f, _ in seen], reverse=True)


def test_no_folds_where_the_input_had_none():
    src = mk.read(shared_file("cad/fandisk.obj"))
    for ratio in (0.1, 0.02):
        v, f = mk.simplify(src, ratio=ratio).to_faces()
        assert face_list_quality(v, np.asarray(f))[3] == 0


def test_face_quadrics_closed_form():
    # one triangle in the plane z = 2 with area 0.5: Q = 0.5 [0 0 1 -2][0 0 1 -2]^T
    from meshkit.simplify import face_quadrics

    q, area = face_quadrics(np.array([[0, 0, 2.0], [1, 0, 2], [0, 1, 2]]), np.array([[0, 1, 2]]))
    assert area[0] == 0.5
    np.testing.assert_allclose(q[0], 0.5 * np.array([0, 0, 0, 0, 0, 0, 0, 1, -2, 4]))


def test_bounds_kernel_matches_numpy_and_handles_no_points():
    from meshkit._kernels import query

    p = np.random.default_rng(5).normal(size=(1000, 3)) * [1.0, 10.0, 0.1]
    dead = np.random.default_rng(6).random(1000) < 0.3
    lo, hi = np.empty(3), np.empty(3)
    query.bounds(p, dead, lo, hi)
    np.testing.assert_array_equal(lo, p[~dead].min(axis=0))
    np.testing.assert_array_equal(hi, p[~dead].max(axis=0))
    query.bounds(np.empty((0, 3)), np.zeros(0, np.bool_), lo, hi)
    assert not lo.any() and not hi.any()
    empty = mk.simplify(mk.Mesh.from_faces(np.zeros((0, 3)), np.zeros((0, 3), int)), ratio=0.5)
    assert empty.n_vertices == 0 and empty.n_faces == 0


@pytest.mark.parametrize("ne", [500, 300_000])
def test_queue_pops_in_key_order_under_updates_and_removals(ne):
    # the collapse loop's bucket queue, driven by random inserts, key changes (up and down),
    # removals and pops, against a plain dict: every pop is the minimum of (key bin, edge), the
    # bin being the float32 key rounded down to 1 or 1.5 times a power of two; 300k edge slots
    # give the bitsets four levels, keys over 70 orders of magnitude (float32 overflow to inf
    # included) fill many buckets
    from numba import njit

    from meshkit._kernels import bucketq as kb

    @njit
    def drive(ops, edges, keys, q, popped):
        n = 0
        for k in range(ops.size):
            if ops[k] == 0:
                kb.queue_set(q, edges[k], keys[k])
            elif ops[k] == 1:
                kb.queue_remove(q, edges[k])
            else:
                e = kb.top(q)
                if e >= 0:
                    kb.queue_remove(q, e)
                    popped[n] = e
                    n += 1
        return n

    rng = np.random.default_rng(3)
    nops = 20_000
    ops = rng.choice(3, nops, p=[0.6, 0.15, 0.25])
    # few distinct edges on the small queue (many updates of one edge), spread on the large one
    edges = rng.integers(0, ne, nops)
    keys = np.where(rng.random(nops) < 0.2, 0.0, 10.0 ** rng.uniform(-30, 40, nops))
    q = kb.allocate(ne)
    popped = np.empty(nops, np.int64)
    n = drive(ops, edges, keys, q, popped)

    def rounded(key):
        k32 = float(np.float32(key))
        if k32 == 0.0 or math.isinf(k32):
            return k32
        m, ex = math.frexp(k32)     # m in [0.5, 1)
        return math.ldexp(math.floor(4.0 * m) / 4.0, ex)

    live, expect = {}, []
    for op, e, key in zip(ops, edges, keys):
        if op == 0:
            live[e] = rounded(key)
        elif op == 1:
            live.pop(e, None)
        elif live:
            e_min = min(live, key=lambda x: (live[x], x))
            expect.append(e_min)
            del live[e_min]
    assert n == len(expect) > 3000
    np.testing.assert_array_equal(popped[:n], expect)
    assert q.count[0] == len(live)
    assert set(np.flatnonzero(q.ebin >= 0)) == set(live)
    # bulk fill orders as the inserts do; the empty queue has no top
    q2 = kb.allocate(ne)
    valid = rng.random(ne) < 0.5
    kfill = 10.0 ** rng.uniform(-12, 0, ne)
    kb.fill(q2, kfill, valid)
    order = sorted(np.flatnonzero(valid), key=lambda x: (rounded(kfill[x]), x))
    got = []

    @njit
    def drain(q, out):
        n = 0
        while True:
            e = kb.top(q)
            if e < 0:
                return n
            kb.queue_remove(q, e)
            out[n] = e
            n += 1

    out = np.empty(ne, np.int64)
    got = out[:drain(q2, out)]
    np.testing.assert_array_equal(got, order)
    assert q2.count[0] == 0 and not q2.words.any()


@pytest.mark.parametrize("kwargs,match", [
    ({}, "target_faces, ratio or max_error"),
    ({"ratio": 0.5, "target_faces": 10}, "not both"),
    ({"ratio": 0.0}, "ratio"),
    ({"ratio": 1.5}, "ratio"),
    ({"target_faces": -1}, "target_faces"),
    ({"target_faces": 2.5}, "target_faces"),
    ({"max_error": -1.0}, "max_error"),
    ({"ratio": 0.5, "placement": "best"}, "placement"),
    ({"ratio": 0.5, "min_quality": 1.0}, "min_quality"),
    ({"ratio": 0.5, "max_normal_deviation": 0.0}, "max_normal_deviation"),
])
def test_bad_options(kwargs, match):
    with pytest.raises(mk.InvalidInputError, match=match):
        mk.simplify(shapes.icosphere(1), **kwargs)


def test_shared_data_location_is_consistent():
    # the manifold list names real files (guards the list above against typos)
    if not DATA.exists():
        missing_shared("../shared absent")
    missing = [rel for rel in MANIFOLD_FILES if not (DATA / rel).exists()]
    assert not missing
