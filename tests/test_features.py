"""The shared feature rules of meshkit/_kernels/features.py: one vertex-class rule, one
feature-edge flag rule and one after-collapse attribute rule, checked against closed-form
expectations and against each other through the Mesh operator, the simplification loop and the
remeshing passes."""

import numpy as np

import meshkit as mk
from meshkit import shapes
from meshkit._kernels import features as kf


def _classes(m, feat, cos_kink, sharp=None):
    nv = m.n_vertex_slots
    vclass = np.full(nv, -1, np.int8)
    sharp = np.zeros(nv, np.bool_) if sharp is None else sharp
    kf.vertex_classes(m._conn(), np.ascontiguousarray(m.vertex_data.raw("position")), feat,
                      sharp, cos_kink, vclass)
    return vclass


def _gridded_cube(n):
    """Surface of the cube [0, n]^3 with every face an n x n grid of triangle pairs."""
    pts, faces = [], []
    for k, (i, j) in enumerate(((1, 2), (2, 0), (0, 1))):
        for side in (0, n):
            base = len(pts)
            for a in range(n + 1):
                for b in range(n + 1):
                    p = [0, 0, 0]
                    p[k], p[i], p[j] = side, a, b
                    pts.append(p)
            for a in range(n):
                for b in range(n):
                    q00 = base + a * (n + 1) + b
                    q10, q01, q11 = q00 + n + 1, q00 + 1, q00 + n + 2
                    tris = [(q00, q10, q11), (q00, q11, q01)]
                    faces += tris if side == n else [t[::-1] for t in tris]
    pts = np.array(pts, float)
    uniq, inv = np.unique(pts, axis=0, return_inverse=True)
    return mk.Mesh.from_faces(uniq, inv.reshape(-1)[np.array(faces)])


def test_vertex_classes_of_a_cube_with_its_sharp_edges_as_features():
    # the 8 corners of a gridded cube meet 3 sharp edges (CORNER), the other vertices on its
    # 12 edges meet 2 (LINE), face-interior vertices none (SMOOTH): closed form from the
    # integer coordinates (how many of them are on the box's faces)
    n = 3
    m = _gridded_cube(n)
    m.validate()
    feat = kf.feature_edge_flags(m.he_face, m.he_next, face_normals=mk.geometry.face_normals(m),
                                 cos_sharp=np.cos(np.radians(40.0)))
    assert set(np.unique(feat)) == {0, kf.SHARP}
    assert np.count_nonzero(feat) == 12 * n
    on_faces = np.isin(m.positions, (0.0, n)).sum(axis=1)
    expect = np.where(on_faces == 3, kf.CORNER, np.where(on_faces == 2, kf.LINE, kf.SMOOTH))
    for cos_kink in (kf.NO_KINK, np.cos(np.radians(35.0))):   # the edge lines are straight
        assert np.array_equal(_classes(m, feat, cos_kink), expect)
    assert np.count_nonzero(expect == kf.CORNER) == 8


def test_vertex_classes_kinks_tags_and_isolated_vertices():
    # a flat grid with its boundary as the feature line: the four corners of the square turn
    # by 90 degrees (LINE without a kink limit, CORNER with one of 35 degrees), other boundary
    # vertices are straight LINE vertices, inner ones SMOOTH; a tagged vertex and an isolated
    # vertex are CORNER under either rule
    g = shapes.grid(4, 4)
    v = np.vstack([g.positions, [[5.0, 5.0, 0.0]]])
    m = mk.Mesh.from_faces(v, g.to_faces()[1])
    feat = kf.feature_edge_flags(m.he_face, m.he_next)
    assert set(np.unique(feat)) == {0, kf.BOUNDARY}
    p = m.positions
    box_corner = np.isin(p[:, 0], (0.0, 1.0)) & np.isin(p[:, 1], (0.0, 1.0))
    on_boundary = np.isin(p[:, 0], (0.0, 1.0)) | np.isin(p[:, 1], (0.0, 1.0))
    isolated = np.arange(m.n_vertices) == m.n_vertices - 1
    tagged = np.zeros(m.n_vertices, np.bool_)
    tagged[6] = True            # an inner vertex of the 5 x 5 lattice
    assert not on_boundary[6] and not isolated[6]
    for cos_kink, corner_class in ((kf.NO_KINK, kf.LINE), (np.cos(np.radians(35.0)), kf.CORNER)):
        cls = _classes(m, feat, cos_kink, tagged)
        assert np.all(cls[isolated] == kf.CORNER)
        assert cls[6] == kf.CORNER
        assert np.all(cls[box_corner] == corner_class)
        assert np.all(cls[on_boundary & ~box_corner] == kf.LINE)
        inner = ~on_boundary & ~isolated & ~tagged
        assert np.all(cls[inner] == kf.SMOOTH)


def test_feature_flags_combine_reasons():
    m = shapes.uv_sphere(8, 16, uv=True)
    crease = np.zeros(m.n_edges)
    crease[:5] = 2.0
    feat = kf.feature_edge_flags(m.he_face, m.he_next, crease=crease,
                                 uv=np.asarray(m.corner_data["uv"]))
    assert np.all(feat[:5] & kf.CREASE)
    assert np.count_nonzero(feat & kf.CREASE) == 5
    assert not np.any(feat & kf.BOUNDARY)          # closed
    assert np.any(feat & kf.SEAM)                  # the UV sphere has a seam meridian
    # a seam edge's two faces see different UVs at one of its endpoints
    uv = np.asarray(m.corner_data["uv"])
    nxt = m.he_next
    for e in np.flatnonzero(feat & kf.SEAM):
        h, t = 2 * e, 2 * e + 1
        assert not (np.all(uv[h] == uv[nxt[t]]) and np.all(uv[t] == uv[nxt[h]]))


# -- the after-collapse attribute rule through its three users --------------------------------

def _noisy_sphere(seed=1):
    m = shapes.icosphere(2)
    rng = np.random.default_rng(seed)
    m.positions[:] = m.positions * (1.0 + 0.02 * rng.standard_normal((m.n_vertices, 1)))
    m.edge_data["crease"] = rng.choice([0.0, 0.0, 0.5, 1.0, 3.0], m.n_edges)
    return m


def _expected_crease(pre_mesh, pre_crease, post_mesh):
    """Oracle for one collapse: find the removed vertex a and its survivor b (the neighbour
    into which a maps so that every edge that died becomes the self-loop b-b or coincides with
    a live edge), then every live edge's crease is the largest of those mapped onto it."""
    dead_v = np.flatnonzero(post_mesh._v_dead[:pre_mesh.n_vertex_slots] & ~pre_mesh._v_dead[
        :pre_mesh.n_vertex_slots])
    assert len(dead_v) == 1
    a = int(dead_v[0])
    ne = pre_mesh.n_edge_slots
    ends = pre_mesh._he_tail[:2 * ne].reshape(-1, 2)
    live_pre = ~pre_mesh._e_dead[:ne]
    died = np.flatnonzero(live_pre & post_mesh._e_dead[:ne])
    post_ends = post_mesh._he_tail[:2 * ne].reshape(-1, 2)
    live_post = np.flatnonzero(~post_mesh._e_dead[:ne])
    by_ends = {tuple(sorted(map(int, post_ends[e]))): int(e) for e in live_post}
    for b in {int(x) for x in ends[died].ravel()} - {a}:
        mapped = {}
        ok = True
        for g in died:
            u, w = (b if int(x) == a else int(x) for x in ends[g])
            if u == w:
                continue
            key = tuple(sorted((u, w)))
            if key not in by_ends:
                ok = False
                break
            mapped[int(g)] = by_ends[key]
        if ok:
            break
    assert ok
    expect = pre_crease.copy()
    for g, e in mapped.items():
        expect[e] = max(expect[e], pre_crease[g])
    assert len(mapped) == 2
    return expect, live_post


def test_after_collapse_rule_mesh_operator():
    m = _noisy_sphere()
    rng = np.random.default_rng(5)
    for _ in range(20):
        pre = m.copy()
        crease0 = m.edge_data.raw("crease")[:m.n_edge_slots].copy()
        live = np.flatnonzero(~m._e_dead[:m.n_edge_slots])
        h = int(2 * rng.choice(live) + rng.integers(2))
        if not m.can_collapse_edge(h):
            continue
        m.collapse_edge(h)
        expect, live_post = _expected_crease(pre, crease0, m)
        got = m.edge_data.raw("crease")[:m.n_edge_slots]
        assert np.array_equal(got[live_post], expect[live_post])


def test_after_collapse_rule_remesh_collapse_pass():
    # collapse_short with the threshold just above the shortest edge: exactly that edge
    # collapses (crease is not a feature here, so only the attribute rule carries it)
    from meshkit._kernels import remesh as kr

    m = _noisy_sphere(2)
    pre = m.copy()
    n, ne = m.n_vertex_slots, m.n_edge_slots
    pos = np.ascontiguousarray(m.vertex_data.raw("position"))
    crease = np.ascontiguousarray(m.edge_data.raw("crease"), np.float64)
    crease0 = crease[:ne].copy()
    ev = m.edge_vertices()
    length = np.linalg.norm(pos[ev[:, 0]] - pos[ev[:, 1]], axis=1)
    L = float(length.mean())
    lo = float(np.sort(length)[:2].mean()) / L     # between the two shortest
    feat = np.zeros(m._e_dead.size, np.uint8)
    vclass = np.zeros(n, np.int8)
    count = kr.collapse_short(m._conn(), pos, np.full(n, L), feat, crease, vclass, lo,
                              10.0, np.zeros(8, np.int64))
    assert count == 1
    m._touch()
    expect, live_post = _expected_crease(pre, crease0, m)
    assert np.array_equal(crease[:ne][live_post], expect[live_post])


def test_after_collapse_rule_simplification_loop():
    # one QEM collapse (creases carried, not preserved as features), compared before the
    # result is compacted
    from meshkit.simplify import _PLACEMENTS, _State

    m = _noisy_sphere(3)
    pre = m.copy()
    crease0 = np.array(m.edge_data["crease"], np.float64)
    work = m.copy()
    state = _State(work, True, 10.0, False, True, None, 0.3)
    state.run(work.n_faces - 2, _PLACEMENTS["optimal"], np.cos(np.radians(60.0)), 0.15, None)
    assert int(state.stats[0]) == 1
    expect, live_post = _expected_crease(pre, crease0, work)
    assert np.array_equal(state.crease[live_post], expect[live_post])


def test_after_collapse_rule_is_one_rule():
    # the compiled rule the Mesh operator calls, on a hand-made case
    feat = np.array([0, kf.CREASE, kf.BOUNDARY, 0], np.uint8)
    crease = np.array([0.5, 2.0, 0.0, 1.0])
    corner = np.array([0.0, 3.0, 1.0, 0.0])
    out = np.array([2, 1, 3, -1, -1], np.int64)     # survivor 2; edge 1 into 0, 3 into 2
    kf.collapse_attributes(feat, crease, corner, out, 1, 0, 2)
    assert list(feat) == [kf.CREASE, kf.CREASE, kf.BOUNDARY, 0]
    assert list(crease) == [2.0, 2.0, 1.0, 1.0]
    assert list(corner) == [0.0, 3.0, 3.0, 0.0]
    # placeholders (size 1) mean "no such attribute"
    none = np.zeros(1)
    kf.collapse_attributes(np.zeros(1, np.uint8), none, none, out, 1, 0, 2)
    assert none[0] == 0.0


# -- the one Delaunay flip pass ---------------------------------------------------------------

def _convex_random_flips(m, rng, n):
    """Flip n random interior edges whose quad is convex (the planar mesh stays embedded)."""
    p = m.positions
    done = 0
    for _ in range(20 * n):
        e = int(rng.integers(m.n_edges))
        if not m.can_flip_edge(e):
            continue
        h, t = 2 * e, 2 * e + 1
        a, b = m.he_tail[h], m.he_tail[t]
        c, d = m.he_tail[m.he_prev[h]], m.he_tail[m.he_prev[t]]

        def orient(i, j, k):
            return ((p[j, 0] - p[i, 0]) * (p[k, 1] - p[i, 1])
                    - (p[j, 1] - p[i, 1]) * (p[k, 0] - p[i, 0]))

        if orient(d, c, a) > 0 and orient(c, d, b) > 0:
            m.flip_edge(e)
            done += 1
            if done == n:
                break
    return done


def test_delaunay_flips_recover_the_delaunay_triangulation():
    # on a planar point set in general position, flipping to raise the smaller minimum angle
    # (Lawson's local max-min angle rule) ends at the Delaunay triangulation: scipy's is the
    # oracle, for both orientation tests and both ways of running passes
    from scipy.spatial import Delaunay

    from meshkit._kernels import flips

    rng = np.random.default_rng(7)
    xy = rng.random((300, 2))
    tri = Delaunay(xy).simplices
    expect = {tuple(sorted(t)) for t in tri.tolist()}
    v = np.column_stack([xy, np.zeros(len(xy))])
    for orient, passes, rounds in ((flips.ORIENT_EACH, 250, 1), (flips.ORIENT_SUM, 1, 400)):
        m = mk.Mesh.from_faces(v, tri)
        assert _convex_random_flips(m, rng, 150) == 150
        assert {tuple(sorted(f)) for f in m.to_faces()[1].tolist()} != expect
        feat = kf.feature_edge_flags(m.he_face, m.he_next)     # the hull is fixed
        opts = flips.FlipOptions(cos_dihedral=float(np.cos(np.radians(0.05))), cos_gate=-1.0,
                                 eps=1e-12, orient=orient, max_passes=passes, has_uv=False)
        pos = np.ascontiguousarray(m.vertex_data.raw("position"))
        total = 0
        for _ in range(rounds):
            n = flips.delaunay_flips(m._conn(), pos, feat, np.zeros((1, 2)), opts,
                                     np.zeros(16), np.zeros(4, np.int64),
                                     np.zeros(m._e_dead.size, np.uint8))
            total += n
            if n == 0:
                break
        m._touch()
        m.validate()
        assert total >= 150 // 2
        assert {tuple(sorted(f)) for f in m.to_faces()[1].tolist()} == expect
