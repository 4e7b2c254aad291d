"""Bézier curves, surfaces, the .bpt reader and tessellation.

Oracles: the Bernstein closed form (binomials and powers, math.comb), central finite
differences, scipy.integrate.quad, the Barry-Goldman pyramid for Catmull-Rom, geomdl (an
independent NURBS library) on the teapot patches, libigl point-to-mesh distances, and the
enclosed volume computed exactly from the patches by Gauss-Legendre quadrature.
"""

import math

import numpy as np
import pytest

import meshkit as mk
from meshkit import bezier as bz
from meshkit.errors import InvalidInputError, MeshIOError

from .conftest import BUNDLED, shared_file

TEAPOT = BUNDLED / "teapot.bpt"
RNG = np.random.default_rng(14)


def bernstein(n, i, t):
    return math.comb(n, i) * t ** i * (1 - t) ** (n - i)


def closed_form_curve(p, t):
    n = len(p) - 1
    return sum(bernstein(n, i, t)[:, None] * p[i] for i in range(n + 1))


def closed_form_surface(net, u, v):
    m, n = net.shape[0] - 1, net.shape[1] - 1
    return sum(bernstein(m, i, u)[:, None] * bernstein(n, j, v)[:, None] * net[i, j]
               for i in range(m + 1) for j in range(n + 1))


# -- curves ------------------------------------------------------------------------------------

@pytest.mark.parametrize("degree", range(1, 8))
@pytest.mark.parametrize("dim", [1, 2, 3, 4])
def test_curve_equals_bernstein_closed_form(degree, dim):
    p = RNG.uniform(-1, 1, (degree + 1, dim))
    t = np.r_[0.0, 1.0, RNG.uniform(0, 1, 200)]
    c = mk.BezierCurve(p)
    np.testing.assert_allclose(c.evaluate(t), closed_form_curve(p, t), rtol=0, atol=1e-12)
    assert c.evaluate(0.3).shape == (dim,)
    np.testing.assert_array_equal(c.evaluate(0.0), p[0])
    np.testing.assert_array_equal(c.evaluate(1.0), p[-1])


@pytest.mark.parametrize("degree", range(1, 8))
def test_curve_derivatives_equal_finite_differences(degree):
    c = mk.BezierCurve(RNG.uniform(-1, 1, (degree + 1, 3)))
    t = RNG.uniform(0.05, 0.95, 50)
    h = 1e-5
    fd = (c.evaluate(t + h) - c.evaluate(t - h)) / (2 * h)
    np.testing.assert_allclose(c.derivative().evaluate(t), fd, atol=1e-8)
    fd2 = (c.evaluate(t + h) - 2 * c.evaluate(t) + c.evaluate(t - h)) / h ** 2
    np.testing.assert_allclose(c.derivative(2).evaluate(t), fd2, atol=2e-4)
    assert c.derivative(degree + 1).degree == 0
    np.testing.assert_array_equal(c.derivative(degree + 1).evaluate(t), 0.0)


@pytest.mark.parametrize("degree", [1, 2, 3, 5, 7])
@pytest.mark.parametrize("t", [0.5, 0.2, 0.9])
def test_split_halves_reproduce_the_curve(degree, t):
    c = mk.BezierCurve(RNG.uniform(-1, 1, (degree + 1, 2)))
    left, right = c.split(t)
    s = np.linspace(0, 1, 101)
    np.testing.assert_allclose(left.evaluate(s), c.evaluate(t * s), atol=1e-13)
    np.testing.assert_allclose(right.evaluate(s), c.evaluate(t + (1 - t) * s), atol=1e-13)
    assert left.degree == right.degree == degree


@pytest.mark.parametrize("degree", [1, 2, 3, 6])
def test_degree_elevation_leaves_the_curve_unchanged(degree):
    c = mk.BezierCurve(RNG.uniform(-1, 1, (degree + 1, 3)))
    e = c.elevate(3)
    assert e.degree == degree + 3
    s = np.linspace(0, 1, 101)
    np.testing.assert_allclose(e.evaluate(s), c.evaluate(s), atol=1e-13)


def test_bounding_box_holds_the_curve():
    c = mk.BezierCurve(RNG.uniform(-1, 1, (6, 3)))
    lo, hi = c.bounding_box()
    pts = c.evaluate(np.linspace(0, 1, 1001))
    assert np.all(pts >= lo - 1e-15) and np.all(pts <= hi + 1e-15)


def test_arc_length_against_quad_and_a_line():
    from scipy.integrate import quad

    c = mk.BezierCurve([[0, 0], [1, 2], [3, -1], [4, 1], [2, 3]])
    d = c.derivative()
    ref, _ = quad(lambda t: np.linalg.norm(d.evaluate(t)), 0, 1, epsabs=1e-13, epsrel=1e-13,
                  limit=200)
    assert c.arc_length() == pytest.approx(ref, rel=1e-9)
    ref2, _ = quad(lambda t: np.linalg.norm(d.evaluate(t)), 0.2, 0.7, epsabs=1e-13)
    assert c.arc_length(0.2, 0.7) == pytest.approx(ref2, rel=1e-9)
    # collinear, monotone control points: the length is the chord, whatever the speed
    line = mk.BezierCurve([[0, 0, 0], [0.1, 0.2, 0.2], [0.9, 1.8, 1.8], [1, 2, 2]])
    assert line.arc_length() == pytest.approx(3.0, rel=1e-12)


@pytest.mark.parametrize("tol", [1e-1, 1e-3, 1e-5])
def test_flatten_within_tolerance(tol):
    c = mk.BezierCurve([[0, 0], [1, 3], [2, -3], [3, 0]])
    pts, params = c.flatten(tol)
    assert np.all(np.diff(params) > 0) and params[0] == 0 and params[-1] == 1
    np.testing.assert_allclose(pts, c.evaluate(params), atol=1e-15)
    dense = c.evaluate(np.linspace(0, 1, 4001))
    # distance of every dense sample to the polyline
    a, b = pts[:-1], pts[1:]
    ab = b - a
    w = np.clip(((dense[:, None] - a) * ab).sum(-1) / (ab * ab).sum(-1), 0, 1)
    dist = np.linalg.norm(dense[:, None] - (a + w[..., None] * ab), axis=-1).min(axis=1)
    assert dist.max() <= tol
    # and not absurdly fine: halving the tolerance at most quadruples the points
    assert len(c.flatten(tol / 2)[0]) <= 4 * len(pts) + 2


def test_bad_curve_input():
    with pytest.raises(InvalidInputError):
        mk.BezierCurve([[0, np.nan]])
    with pytest.raises(InvalidInputError):
        mk.BezierCurve([1, 2, 3])
    with pytest.raises(InvalidInputError):
        mk.BezierCurve([[0, 0], [1, 1]]).flatten(0)


# -- Hermite and Catmull-Rom -------------------------------------------------------------------

def test_hermite_interpolates_points_and_tangents():
    p0, p1 = np.array([0.0, 1, 2]), np.array([3.0, -1, 0])
    m0, m1 = np.array([1.0, 5, 0]), np.array([-2.0, 0, 4])
    c = mk.hermite(p0, p1, m0, m1)
    assert c.degree == 3
    np.testing.assert_allclose(c.evaluate(0.0), p0, atol=1e-15)
    np.testing.assert_allclose(c.evaluate(1.0), p1, atol=1e-15)
    d = c.derivative()
    np.testing.assert_allclose(d.evaluate(0.0), m0, atol=1e-14)
    np.testing.assert_allclose(d.evaluate(1.0), m1, atol=1e-14)
    t = np.linspace(0, 1, 33)[:, None]
    h00, h10 = 2 * t ** 3 - 3 * t ** 2 + 1, t ** 3 - 2 * t ** 2 + t
    h01, h11 = -2 * t ** 3 + 3 * t ** 2, t ** 3 - t ** 2
    np.testing.assert_allclose(c.evaluate(t[:, 0]), h00 * p0 + h10 * m0 + h01 * p1 + h11 * m1,
                               atol=1e-14)


def barry_goldman(P, tk, t):
    """Direct evaluation of the Catmull-Rom pyramid on [tk[1], tk[2]]."""
    def lerp(a, b, ta, tb):
        return ((tb - t)[:, None] * a + (t - ta)[:, None] * b) / (tb - ta)

    A1 = lerp(P[0], P[1], tk[0], tk[1])
    A2 = lerp(P[1], P[2], tk[1], tk[2])
    A3 = lerp(P[2], P[3], tk[2], tk[3])
    B1 = lerp(A1, A2, tk[0], tk[2])
    B2 = lerp(A2, A3, tk[1], tk[3])
    return lerp(B1, B2, tk[1], tk[2])


@pytest.mark.parametrize("alpha", [0.0, 0.5, 1.0])
@pytest.mark.parametrize("closed", [False, True])
def test_catmull_rom_interpolates_and_matches_barry_goldman(alpha, closed):
    pts = np.array([[0, 0], [1, 2], [3, 2.5], [4, 0], [6, 1], [5, 4.0]])
    s = mk.catmull_rom(pts, closed=closed, alpha=alpha)
    n_seg = len(pts) if closed else len(pts) - 1
    assert len(s.segments) == n_seg
    ring = np.vstack([pts, pts[:1]]) if closed else pts
    np.testing.assert_allclose(s.evaluate(s.knots), ring, atol=1e-13)
    # C1 in the knot parameter at every joint
    for k in range(1, n_seg):
        a = s.segments[k - 1].derivative().evaluate(1.0) / (s.knots[k] - s.knots[k - 1])
        b = s.segments[k].derivative().evaluate(0.0) / (s.knots[k + 1] - s.knots[k])
        np.testing.assert_allclose(a, b, atol=1e-12)
    # interior segments against the pyramid with knots |dP|^alpha
    for i in range(1, len(pts) - 2):
        quad = pts[i - 1:i + 3]
        tk = np.concatenate([[0], np.cumsum(np.linalg.norm(np.diff(quad, axis=0), axis=1)
                                            ** alpha)])
        t = np.linspace(tk[1], tk[2], 21)
        ref = barry_goldman(quad, tk, t)
        local = (t - tk[1]) / (tk[2] - tk[1])
        np.testing.assert_allclose(s.segments[i].evaluate(local), ref, atol=1e-12)


def test_uniform_catmull_rom_tangents():
    pts = RNG.uniform(-1, 1, (7, 3))
    s = mk.catmull_rom(pts)
    for i in range(1, 6):
        np.testing.assert_allclose(s.segments[i].derivative().evaluate(0.0),
                                   (pts[i + 1] - pts[i - 1]) / 2, atol=1e-14)
        np.testing.assert_allclose(s.derivative_at(float(i)), (pts[i + 1] - pts[i - 1]) / 2,
                                   atol=1e-14)
    with pytest.raises(InvalidInputError):
        mk.catmull_rom([[0, 0], [0, 0], [1, 1]])
    with pytest.raises(InvalidInputError):
        mk.catmull_rom(pts, alpha=2)


# -- surfaces ----------------------------------------------------------------------------------

DEGREES = [(1, 1), (2, 2), (3, 3), (1, 7), (7, 2), (4, 5), (7, 7), (3, 1)]


@pytest.mark.parametrize("m, n", DEGREES)
def test_surface_equals_bernstein_closed_form(m, n):
    net = RNG.uniform(-1, 1, (m + 1, n + 1, 3))
    s = mk.BezierSurface(net)
    u, v = RNG.uniform(0, 1, 300), RNG.uniform(0, 1, 300)
    np.testing.assert_allclose(s.evaluate(u, v), closed_form_surface(net, u, v), atol=1e-12)
    g = s.evaluate_grid(np.linspace(0, 1, 5), np.linspace(0, 1, 7))
    assert g.shape == (5, 7, 3)
    np.testing.assert_allclose(g[2, 3], closed_form_surface(net, np.array([0.5]),
                                                            np.array([0.5]))[0], atol=1e-12)
    np.testing.assert_array_equal(g[-1, 0], net[-1, 0])
    # the tessellator's grid evaluation agrees as well
    S, _, _ = bz._grid_samples([s], 6)
    t = np.linspace(0, 1, 7)
    U, V = np.meshgrid(t, t, indexing="ij")
    np.testing.assert_allclose(S[0].reshape(-1, 3), closed_form_surface(net, U.ravel(),
                                                                        V.ravel()), atol=1e-12)
    np.testing.assert_allclose(S[0], s.evaluate_grid(t, t), rtol=0, atol=1e-12)   # de Casteljau


@pytest.mark.parametrize("m, n", DEGREES)
def test_surface_derivatives_equal_finite_differences(m, n):
    s = mk.BezierSurface(RNG.uniform(-1, 1, (m + 1, n + 1, 3)))
    u, v = RNG.uniform(0.05, 0.95, 40), RNG.uniform(0.05, 0.95, 40)
    h = 1e-5
    _, su, sv = s.derivatives(u, v)
    np.testing.assert_allclose(su, (s(u + h, v) - s(u - h, v)) / (2 * h), atol=1e-8)
    np.testing.assert_allclose(sv, (s(u, v + h) - s(u, v - h)) / (2 * h), atol=1e-8)
    np.testing.assert_allclose(s.derivative(1, 0).evaluate(u, v), su, atol=1e-12)
    np.testing.assert_allclose(s.derivative(0, 1).evaluate(u, v), sv, atol=1e-12)
    suv = (s(u + h, v + h) - s(u + h, v - h) - s(u - h, v + h) + s(u - h, v - h)) / (4 * h * h)
    np.testing.assert_allclose(s.derivative(1, 1).evaluate(u, v), suv, atol=1e-4)
    S, Su, Sv = bz._grid_samples([s], 4)
    t = np.linspace(0, 1, 5)
    _, su, sv = s.derivatives(t[:, None], t[None, :])
    np.testing.assert_allclose(Su[0], su, atol=1e-12)
    np.testing.assert_allclose(Sv[0], sv, atol=1e-12)


@pytest.mark.parametrize("m, n", [(3, 3), (2, 5)])
def test_surface_split_and_flatness(m, n):
    s = mk.BezierSurface(RNG.uniform(-1, 1, (m + 1, n + 1, 3)))
    a, b = s.split_u(0.3)
    c, d = s.split_v(0.6)
    w = np.linspace(0, 1, 11)
    U, V = np.meshgrid(w, w, indexing="ij")
    np.testing.assert_allclose(a(U, V), s(0.3 * U, V), atol=1e-13)
    np.testing.assert_allclose(b(U, V), s(0.3 + 0.7 * U, V), atol=1e-13)
    np.testing.assert_allclose(c(U, V), s(U, 0.6 * V), atol=1e-13)
    np.testing.assert_allclose(d(U, V), s(U, 0.6 + 0.4 * V), atol=1e-13)
    w = np.linspace(0, 1, 101)
    U, V = np.meshgrid(w, w, indexing="ij")
    k = s.control_net
    bil = ((1 - U) * (1 - V))[..., None] * k[0, 0] + (U * (1 - V))[..., None] * k[-1, 0] + \
        ((1 - U) * V)[..., None] * k[0, -1] + (U * V)[..., None] * k[-1, -1]
    gap = np.linalg.norm(s(U, V) - bil, axis=-1).max()
    assert gap <= s.flatness() + 1e-12
    assert gap >= 0.2 * s.flatness()          # a bound, but not a vacuous one
    lo, hi = s.bounding_box()
    assert np.all(s(U, V) >= lo - 1e-15) and np.all(s(U, V) <= hi + 1e-15)


def test_normals_with_the_degenerate_fallback():
    patches = mk.read_bpt(TEAPOT)
    lid_tip, bottom = patches[20], patches[28]        # row u = 0 collapsed to one point
    assert np.all(lid_tip.control_net[0] == lid_tip.control_net[0, 0])
    v = np.linspace(0, 1, 9)
    for p in (lid_tip, bottom):
        n0 = p.normal(np.zeros_like(v), v)
        near = p.normal(np.full_like(v, 1e-7), v)     # the limit from inside the patch
        np.testing.assert_allclose(n0, near, atol=1e-5)
        np.testing.assert_allclose(np.abs(n0[:, 2]), 1.0, atol=1e-9)   # the axis is vertical
    # regular points: the normalized cross product
    u, w = RNG.uniform(0.1, 0.9, 20), RNG.uniform(0.1, 0.9, 20)
    _, su, sv = patches[5].derivatives(u, w)
    cr = np.cross(su, sv)
    np.testing.assert_allclose(patches[5].normal(u, w), cr / np.linalg.norm(cr, axis=1)[:, None],
                               atol=1e-15)


@pytest.mark.parametrize("scale", [1e-100, 1e100])
def test_normals_are_unit_at_extreme_coordinate_scales(scale):
    """The derivatives are taken in units of the net's extent: squared lengths of 1e-400 or
    1e400 would otherwise underflow to 0 / overflow to inf and leave zero normals."""
    patches = mk.read_bpt(TEAPOT)
    big = [mk.BezierSurface(p.control_net * scale) for p in patches]
    u, v = RNG.uniform(0, 1, 20), RNG.uniform(0, 1, 20)
    for p, q in ((patches[5], big[5]), (patches[20], big[20])):
        np.testing.assert_allclose(q.normal(u, v), p.normal(u, v), atol=1e-12)
        np.testing.assert_allclose(q.normal(np.zeros(3), np.linspace(0, 1, 3)),
                                   p.normal(np.zeros(3), np.linspace(0, 1, 3)), atol=1e-12)
    for kw in (dict(resolution=6), dict(resolution=6, quads=True), dict(tolerance=1e-2)):
        ref = mk.tessellate(patches, **kw).vertex_data["normal"]
        out = mk.tessellate(big, **kw).vertex_data["normal"]
        np.testing.assert_allclose(out, ref, atol=1e-12)
        np.testing.assert_allclose(np.einsum("ij,ij->i", ref, ref), 1.0, atol=1e-12)


def test_geomdl_agrees_on_the_teapot_patches():
    geomdl = pytest.importorskip("geomdl")
    from geomdl import BSpline

    for k, patch in enumerate(mk.read_bpt(TEAPOT)):
        g = BSpline.Surface()
        g.degree_u, g.degree_v = patch.degree
        g.ctrlpts2d = patch.control_net.tolist()
        g.knotvector_u = [0.0] * 4 + [1.0] * 4
        g.knotvector_v = [0.0] * 4 + [1.0] * 4
        uv = np.r_[RNG.uniform(0, 1, (40, 2)), [[0, 0], [1, 1], [0, 1], [0.5, 0.5]]]
        ref = np.array(g.evaluate_list(uv.tolist()))
        s, su, sv = patch.derivatives(uv[:, 0], uv[:, 1])
        np.testing.assert_allclose(s, ref, rtol=0, atol=1e-12, err_msg=f"patch {k}")
        for (a, b), mine in zip(uv[:5], zip(su, sv)):
            d = g.derivatives(a, b, order=1)
            np.testing.assert_allclose(mine[0], d[1][0], atol=1e-12)
            np.testing.assert_allclose(mine[1], d[0][1], atol=1e-12)
    assert geomdl.__version__


# -- .bpt --------------------------------------------------------------------------------------

def test_read_bpt_teapot():
    patches = mk.read_bpt(TEAPOT)
    assert len(patches) == 32 and all(p.degree == (3, 3) for p in patches)
    np.testing.assert_array_equal(patches[0].control_net[0, 0], [1.4, 0.0, 2.4])
    last = [float(x) for x in TEAPOT.read_text().split()[-3:]]
    np.testing.assert_array_equal(patches[31].control_net[-1, -1], last)


def test_bundled_teapot_equals_the_original_newell_file():
    """data/teapot.bpt against the 1991 indexed file (patch index lists + 'x,y,z' points)."""
    lines = shared_file("teapot/newell_original/teapot").read_text().split()
    n = int(lines[0])
    index = np.array([[int(i) - 1 for i in ln.split(",")] for ln in lines[1:n + 1]])
    n_points = int(lines[n + 1])
    points = np.array([[float(x) for x in ln.split(",")] for ln in lines[n + 2:]])
    assert len(points) == n_points == 306 and len(np.unique(points, axis=0)) == 294
    patches = mk.read_bpt(TEAPOT)
    for k, patch in enumerate(patches):
        np.testing.assert_array_equal(patch.control_net.reshape(-1, 3), points[index[k]])


def test_read_bpt_round_trip_and_rectangular(tmp_path):
    from meshkit.io.bpt import dumps_bpt

    nets = [RNG.uniform(-1, 1, (2, 5, 3)), RNG.uniform(-1, 1, (4, 4, 3))]
    path = tmp_path / "two.bpt"
    path.write_bytes(b"# two patches\n" + dumps_bpt(nets) + b"\n\n")
    back = mk.read_bpt(path)
    assert [p.degree for p in back] == [(1, 4), (3, 3)]
    for a, b in zip(nets, back):
        np.testing.assert_array_equal(a, b.control_net)


@pytest.mark.parametrize("text, line, words", [
    ("", 1, "ends early"),
    ("two\n", 1, "integer"),
    ("0\n", 1, ">= 1"),
    ("1\n3\n", 2, "degree line"),
    ("1\n0 3\n", 2, "out of range"),
    ("1\n3 400\n", 2, "out of range"),
    ("1\n1 1\n0 0 0\n1 0 0\n0 1 0\n", 5, "ends early"),
    ("1\n1 1\n0 0 0\n1 0 0\n0 1\n1 1 1\n", 5, "3 coordinates"),
    ("1\n1 1\n0 0 0\n1 0 x\n0 1 0\n1 1 1\n", 4, "not a number"),
    ("1\n1 1\n0 0 0\n1 0 nan\n0 1 0\n1 1 1\n", 4, "not finite"),
    ("1\n1 1\n0 0 0\n1 0 0\n0 1 0\n1 1 1\n1 1\n", 7, "after the 1 patches"),
    ("2\n1 1\n0 0 0\n1 0 0\n0 1 0\n1 1 1\n", 6, "patch 2 of 2"),
])
def test_read_bpt_errors_name_file_and_line(tmp_path, text, line, words):
    path = tmp_path / "bad.bpt"
    path.write_text(text)
    with pytest.raises(MeshIOError) as exc:
        mk.read_bpt(path)
    msg = str(exc.value)
    assert msg.startswith(f"{path}:{line}:") and words in msg, msg


def test_read_bpt_missing_and_binary(tmp_path):
    with pytest.raises(MeshIOError, match="no such file"):
        mk.read_bpt(tmp_path / "nope.bpt")
    (tmp_path / "b.bpt").write_bytes(b"\xff\xfe\x00")
    with pytest.raises(MeshIOError, match="not a text"):
        mk.read_bpt(tmp_path / "b.bpt")


# -- uniform tessellation ------------------------------------------------------------------------

BODY = list(range(0, 12))          # rim (0-3) and body (4-11)
HANDLE, SPOUT = list(range(12, 16)), list(range(16, 20))
LID, BOTTOM = list(range(20, 28)), list(range(28, 32))


def loop_summary(mesh):
    """Per boundary loop: (number of edges, patches of its faces, radius range, z range)."""
    out = []
    p = mesh.positions
    for loop in mesh.boundary_loops():
        tails = mesh.he_tail[loop]
        faces = mesh.he_face[np.asarray(loop) ^ 1]
        patches = frozenset(np.unique(mesh.face_data["patch"][faces]).tolist())
        r = np.hypot(p[tails, 0], p[tails, 1])
        out.append((len(loop), patches, r, p[tails, 2]))
    return out


def enclosed_volume(v, f, z0):
    a, b, c = v[f[:, 0]], v[f[:, 1]], v[f[:, 2]]
    n = np.cross(b - a, c - a) / 2
    return float((((a + b + c)[:, 2] / 3 - z0) * n[:, 2]).sum())


def exact_volume(patches, z0):
    """Flux of (0, 0, z - z0) through the patches: a polynomial of degree (3m - 1, 3n - 1) in
    (u, v), integrated exactly by 8-point Gauss-Legendre."""
    x, w = np.polynomial.legendre.leggauss(8)
    x, w = (x + 1) / 2, w / 2
    total = 0.0
    for p in patches:
        s, su, sv = p.derivatives(x[:, None], x[None, :])
        total += ((s[..., 2] - z0) * np.cross(su, sv)[..., 2] * np.outer(w, w)).sum()
    return -total     # the teapot's dS/du x dS/dv points inwards


def assert_teapot_loops(mesh, edges_per_patch_side=None):
    """The boundary loops are exactly the model's own (and no crack or hole anywhere else)."""
    r = edges_per_patch_side
    # exactly the model's own boundary loops:
    #  - the inner edge of the rim, r = 1.4 at z = 2.4, where the lid sits on the body
    #  - the lid's lower edge, r = 1.3 at z = 2.4
    #  - handle: both ends, where it enters the body;  spout: its base (in the body) and its tip
    loops = loop_summary(mesh)
    assert len(loops) == 6 == mesh.topology().n_boundary_loops
    found = {}
    for n_edges, pset, rad, z in loops:
        if pset <= set(BODY):
            # (the cubic 'circles' of the teapot bulge by up to 0.4%)
            assert pset == {0, 1, 2, 3} and np.all(np.abs(rad - 1.4) < 0.006)
            assert np.all(np.abs(z - 2.4) < 1e-14)
            found["rim"] = n_edges
        elif pset <= set(LID):
            assert np.all(np.abs(rad - 1.3) < 0.006) and np.all(np.abs(z - 2.4) < 1e-14)
            found["lid"] = n_edges
        elif pset <= set(HANDLE):
            found.setdefault("handle", []).append(n_edges)
        elif pset <= set(SPOUT):
            found.setdefault("spout", []).append((n_edges, float(rad.mean())))
        else:
            raise AssertionError(f"unexpected loop on patches {sorted(pset)}")
    assert len(found["handle"]) == 2 and len(found["spout"]) == 2
    if r is not None:
        assert found["rim"] == found["lid"] == 4 * r
        assert found["handle"] == [2 * r, 2 * r]
        assert [n for n, _ in found["spout"]] == [2 * r, 2 * r]
    base, tip = sorted(r for _, r in found["spout"])
    assert base < 2.0 and tip > 2.7                     # the base in the body, the tip far out


@pytest.mark.parametrize("quads", [False, True])
def test_uniform_teapot_is_a_valid_watertight_mesh(quads):
    patches = mk.read_bpt(TEAPOT)
    r = 8
    mesh = mk.tessellate(patches, resolution=r, quads=quads)
    mesh.validate()
    topo = mesh.topology()
    # four parts: body with bottom and rim, lid with knob, handle, spout
    assert topo.n_components == 4 and topo.genus == 0
    assert_teapot_loops(mesh, edges_per_patch_side=r)
    # collapsed edges (lid tip, bottom centre) leave no zero-area faces
    areas = mk.geometry.face_areas(mesh)
    assert areas.min() > 1e-6 * areas.mean()
    tri = mesh if mesh.is_triangle_mesh() else mesh.triangulate()
    assert mk.geometry.face_areas(tri).min() > 1e-6 * areas.mean()
    # one vertex at the lid tip and one at the bottom centre, each with a full fan
    for point, patch_set in (([0, 0, 3.15], LID), ([0, 0, 0], BOTTOM)):
        hits = np.flatnonzero(np.all(mesh.positions == point, axis=1))
        assert len(hits) == 1
        assert len(mesh.vertex_faces(int(hits[0]))) == 4 * r
        assert not mesh.is_boundary_vertex()[hits[0]]
    # attributes
    assert mesh.face_data["patch"].dtype == np.int32
    assert set(np.unique(mesh.face_data["patch"])) == set(range(32))
    # 8 patches with a collapsed edge: r cells each lose a corner (quads) or a triangle
    if quads:
        assert topo.face_degrees == {3: 8 * r, 4: 32 * r * r - 8 * r}
    else:
        assert mesh.n_faces == 2 * 32 * r * r - 8 * r


def test_uniform_attributes_are_the_patch_parameters():
    patches = mk.read_bpt(TEAPOT)
    mesh = mk.tessellate(patches, resolution=6)
    uv = mesh.corner_data["uv"]
    fp = mesh.face_data["patch"]
    for f in RNG.choice(mesh.n_faces, 60, replace=False):
        for h in mesh.face_halfedges(int(f)):
            u, v = uv[h]
            np.testing.assert_allclose(patches[fp[f]].evaluate(u, v),
                                       mesh.positions[mesh.he_tail[h]], atol=1e-14)
            assert u * 6 == pytest.approx(round(u * 6)) and v * 6 == pytest.approx(round(v * 6))
    # vertex normals agree with the face normals (pointing into the pot: see reverse=True)
    fn = mk.geometry.face_normals(mesh)
    vn = mesh.vertex_data["normal"]
    f = np.arange(mesh.n_faces)
    corner_vertex = mesh.he_tail[mesh.f_he[f]]
    agree = (fn * vn[corner_vertex]).sum(1)
    assert agree.min() > 0.3 and np.median(agree) > 0.97
    # inside a patch the vertex normal is the patch normal: orthogonal to finite-difference
    # tangents
    h = 1e-6
    for f in RNG.choice(mesh.n_faces, 40, replace=False):
        for he in mesh.face_halfedges(int(f)):
            u, v = uv[he]
            if not (0 < u < 1 and 0 < v < 1):
                continue
            p = patches[fp[f]]
            tu = (p.evaluate(u + h, v) - p.evaluate(u - h, v)) / (2 * h)
            tv = (p.evaluate(u, v + h) - p.evaluate(u, v - h)) / (2 * h)
            n = vn[mesh.he_tail[he]]
            assert abs(n @ tu) < 1e-6 * np.linalg.norm(tu)
            assert abs(n @ tv) < 1e-6 * np.linalg.norm(tv)
    out = mk.tessellate(patches, resolution=6, reverse=True)
    assert enclosed_volume(*out.to_faces(), 0.0) > 0 > enclosed_volume(*mesh.to_faces(), 0.0)
    np.testing.assert_allclose(out.vertex_data["normal"], -vn)
    out.validate()


def test_uniform_volume_converges():
    """Body with its rim, bottom and lid: closed except the planar gap z = 2.4, 1.3 < r < 1.4
    between lid and rim, where the field (0, 0, z - 2.4) has no flux; so the flux is the
    enclosed volume."""
    patches = mk.read_bpt(TEAPOT)
    part = [patches[k] for k in BODY + LID + BOTTOM]
    limit = exact_volume(part, 2.4)
    assert limit == pytest.approx(25.2511459434, abs=1e-9)
    errors = []
    for r in (4, 8, 16, 32, 64):
        mesh = mk.tessellate(part, resolution=r, reverse=True)
        vol = enclosed_volume(*mesh.to_faces(), 2.4)
        errors.append(limit - vol)
    # inscribed in a convex-ish surface: the volume grows towards the limit, second order
    assert all(e > 0 for e in errors)
    ratios = [a / b for a, b in zip(errors, errors[1:])]
    assert all(3.8 < q < 4.2 for q in ratios), ratios
    assert errors[-1] < 5e-3


def test_welding_is_by_adjacency_not_by_distance():
    quad = np.array([[[0, 0, 0], [0, 1, 0]], [[1, 0, 0], [1, 1, 0]]], float)
    right = quad + [1, 0, 0]
    mesh = mk.tessellate([quad, right], resolution=3)     # shared row x = 1: glued
    assert mesh.topology().n_boundary_loops == 1 and mesh.topology().n_components == 1
    # the same line as a degree-2 row, or 1e-12 away: not the same control points, not glued
    elevated = np.stack([right[:, 0], (right[:, 0] + right[:, 1]) / 2, right[:, 1]], axis=1)
    near = right.copy()
    near[0, :, 2] += 1e-12
    for other in (elevated, near):
        m = mk.tessellate([quad, other], resolution=3)
        assert m.topology().n_components == 2 and m.topology().n_boundary_loops == 2
    # reversed rows glue too (a patch written the other way round, orientation kept)
    flipped = right[:, ::-1][::-1]
    m = mk.tessellate([quad, flipped], resolution=3)
    m.validate()
    assert m.topology().n_components == 1
    # glued, but the second patch faces the other way: refused, not silently flipped
    with pytest.raises(mk.NonManifoldError, match="oriented manifold"):
        mk.tessellate([quad, right[:, ::-1]], resolution=2)
    # three patches on one edge: refused with the patches named
    with pytest.raises(mk.NonManifoldError, match="patch 0 side 1"):
        mk.tessellate([quad, right, right.copy()[:, ::-1]], resolution=2)


def assert_same_mesh(a, b):
    """Identical connectivity arrays and attributes (positions and normals to 1e-12)."""
    for name in ("he_next", "he_prev", "he_tail", "he_face", "v_he", "f_he"):
        np.testing.assert_array_equal(getattr(a, "_" + name), getattr(b, "_" + name), name)
    np.testing.assert_allclose(a.positions, b.positions, rtol=0, atol=1e-12)
    np.testing.assert_allclose(a.vertex_data["normal"], b.vertex_data["normal"], rtol=0,
                               atol=1e-12)
    np.testing.assert_array_equal(a.corner_data["uv"], b.corner_data["uv"])
    np.testing.assert_array_equal(a.face_data["patch"], b.face_data["patch"])


def quad_patches():
    quad = np.array([[[0, 0, 0], [0, 1, 0]], [[1, 0, 0], [1, 1, 0]]], float)
    right = quad + [1, 0, 0]
    flipped = right[:, ::-1][::-1]                 # glued with the row reversed
    cone = quad.copy()
    cone[0] = [0.5, 0.5, 1.0]                      # a collapsed u = 0 side
    return [quad, flipped, cone + [0, 0, 3]]


def mixed_degree_patches():
    rng = np.random.default_rng(1)
    a = rng.uniform(-1, 1, (4, 4, 3))
    b = rng.uniform(-1, 1, (3, 4, 3))
    b[0] = a[-1]                                   # glued: b's u = 0 side is a's u = 1 side
    c = rng.uniform(-1, 1, (2, 5, 3))
    c[0] = c[0, 0]                                 # a collapsed side
    return [a, b, c]


@pytest.mark.parametrize("source", ["teapot", "teacup", "teaspoon", "quads", "mixed"])
@pytest.mark.parametrize("reverse", [False, True])
def test_direct_grid_connectivity_equals_from_faces(source, reverse):
    """The uniform path writes the half-edge arrays from the grid arithmetic; they are the
    arrays Mesh.from_faces builds from the same welded triangle list."""
    if source == "quads":
        patches = bz._as_patches(quad_patches())
    elif source == "mixed":
        patches = bz._as_patches(mixed_degree_patches())
    elif source == "teapot":
        patches = mk.read_bpt(TEAPOT)
    else:
        patches = mk.read_bpt(shared_file(f"teapot/{source}.bpt"))
    for r in (2, 3, 5, 8):
        labels, first, _ = bz._weld(len(patches), r, *bz._patch_edges(patches))
        assert bz._uniform_connectivity(len(patches), r, labels, len(first), reverse) \
            is not None                            # the direct path is the one taken
        direct = mk.tessellate(patches, resolution=r, reverse=reverse)
        generic = bz._tessellate_uniform(patches, r, False, reverse, direct=False)
        direct.validate()
        assert_same_mesh(direct, generic)


def test_direct_grid_connectivity_refuses_what_from_faces_refuses():
    # the teapot at resolution 1: the rim's two one-cell patches share an edge 4 times
    patches = mk.read_bpt(TEAPOT)
    labels, first, _ = bz._weld(len(patches), 1, *bz._patch_edges(patches))
    assert bz._uniform_connectivity(len(patches), 1, labels, len(first), False) is None
    with pytest.raises(mk.NonManifoldError, match="shared by 4 faces"):
        mk.tessellate(patches, resolution=1)
    # inconsistently oriented glued patches
    quad = quad_patches()[0]
    pair = bz._as_patches([quad, (quad + [1, 0, 0])[:, ::-1]])
    labels, first, _ = bz._weld(2, 3, *bz._patch_edges(pair))
    assert bz._uniform_connectivity(2, 3, labels, len(first), False) is None


def test_tessellation_grid_matches_de_casteljau_on_the_teapot():
    """tessellate evaluates by Bernstein-matrix products; they agree with the de Casteljau
    evaluator (BezierSurface.derivatives) to 1e-12 on every teapot patch."""
    patches = mk.read_bpt(TEAPOT)
    t = np.linspace(0, 1, 17)
    S, Su, Sv = bz._grid_samples(patches, 16)
    for k, p in enumerate(patches):
        s, su, sv = p.derivatives(t[:, None], t[None, :])
        np.testing.assert_allclose(S[k], s, rtol=0, atol=1e-12)
        np.testing.assert_allclose(Su[k], su, rtol=0, atol=1e-12)
        np.testing.assert_allclose(Sv[k], sv, rtol=0, atol=1e-12)


@pytest.mark.parametrize("name, parts, loops", [("teacup", 2, 4), ("teaspoon", 1, 2)])
def test_teacup_and_teaspoon_tessellate_to_valid_meshes(name, parts, loops):
    patches = mk.read_bpt(shared_file(f"teapot/{name}.bpt"))
    for mesh in (mk.tessellate(patches, resolution=6), mk.tessellate(patches, tolerance=3e-3)):
        mesh.validate()
        topo = mesh.topology()
        assert (topo.n_components, topo.n_boundary_loops) == (parts, loops)
        assert mk.geometry.face_areas(mesh).min() > 0


def test_tessellate_bad_input():
    with pytest.raises(InvalidInputError):
        mk.tessellate([], resolution=4)
    with pytest.raises(InvalidInputError):
        mk.tessellate(mk.read_bpt(TEAPOT)[:1], resolution=0)
    with pytest.raises(InvalidInputError):
        mk.tessellate(mk.read_bpt(TEAPOT)[:1], tolerance=-1)
    with pytest.raises(InvalidInputError, match="patch 1"):
        mk.tessellate([np.zeros((2, 2, 3)), np.zeros((2, 2))])
    with pytest.raises(InvalidInputError, match="3-D"):
        mk.tessellate([np.zeros((2, 2, 2))])
    with pytest.raises(InvalidInputError):
        mk.tessellate(mk.read_bpt(TEAPOT), resolution=2000)
    with pytest.raises(InvalidInputError):
        mk.tessellate(mk.read_bpt(TEAPOT), resolution="many")
    with pytest.raises(InvalidInputError):
        mk.hermite([0, 0], [1, 0, 0], [1, 1], [0, 1])


# -- adaptive tessellation -----------------------------------------------------------------------

def surface_to_mesh_distance(patches, mesh, k=96):
    """Largest libigl point-to-mesh distance of k x k samples per patch (offset from the
    tessellation grids) and of the k + 1 samples along every patch side."""
    import igl

    v, f = mesh.to_faces()
    t = (np.arange(k) + 0.5) / k
    e = np.linspace(0, 1, k + 1)
    pts = []
    for p in patches:
        pts.append(p.evaluate_grid(t, t).reshape(-1, 3))
        for a, b in ((e, [0.0]), (e, [1.0]), ([0.0], e), ([1.0], e)):
            pts.append(p.evaluate_grid(np.asarray(a), np.asarray(b)).reshape(-1, 3))
    d2, _, _ = igl.point_mesh_squared_distance(np.concatenate(pts), v, np.asarray(f, np.int64))
    return float(np.sqrt(d2.max()))


# tolerance -> (smallest uniform resolution within it, faces saved by adaptive at least)
ADAPTIVE_CASES = {1e-2: (5, 1.9), 3e-3: (8, 1.4), 1e-3: (14, 1.45)}


@pytest.mark.parametrize("tol", sorted(ADAPTIVE_CASES))
def test_adaptive_teapot_within_tolerance_crack_free_and_cheaper(tol):
    pytest.importorskip("igl")
    patches = mk.read_bpt(TEAPOT)
    pts = np.concatenate([p.control_net.reshape(-1, 3) for p in patches])
    diag = np.linalg.norm(pts.max(0) - pts.min(0))
    mesh = mk.tessellate(patches, tolerance=tol)
    mesh.validate()
    assert mesh.topology().n_components == 4
    assert_teapot_loops(mesh)                  # no cracks: only the model's own six loops
    areas = mk.geometry.face_areas(mesh)
    assert areas.min() > 1e-6 * areas.mean()
    assert surface_to_mesh_distance(patches, mesh) <= tol * diag
    # corner UVs are the patch parameters, faces know their patch
    uv = mesh.corner_data["uv"]
    for f in RNG.choice(mesh.n_faces, 30, replace=False):
        for h in mesh.face_halfedges(int(f)):
            np.testing.assert_allclose(patches[mesh.face_data["patch"][f]].evaluate(*uv[h]),
                                       mesh.positions[mesh.he_tail[h]], atol=1e-13)
    # the uniform resolution that meets the same tolerance, and the one below that does not
    r, saving = ADAPTIVE_CASES[tol]
    uniform = mk.tessellate(patches, resolution=r)
    assert surface_to_mesh_distance(patches, uniform) <= tol * diag
    assert surface_to_mesh_distance(patches, mk.tessellate(patches, resolution=r - 1)) > tol * diag
    assert uniform.n_faces / mesh.n_faces >= saving, (uniform.n_faces, mesh.n_faces)


def test_adaptive_t_junctions_are_closed_across_patches():
    """A flat patch next to a strongly curved one: the flat side is coarse, the shared edge is
    tessellated once and the coarse cells fan to the fine vertices."""
    flat = np.array([[[0, 0, 0], [0, 1, 0]], [[1, 0, 0], [1, 1, 0]]], float)
    bent = np.zeros((4, 4, 3))
    for i in range(4):
        for j in range(4):
            bent[i, j] = [1 + i / 3, j / 3, 0.8 * np.sin(np.pi * i / 3) * (j % 3 == 0) + 0.3 * i * j / 9]
    bent[0] = [[1, j / 3, 0] for j in range(4)]
    flat_c = np.stack([flat[:, 0], (2 * flat[:, 0] + flat[:, 1]) / 3,
                       (flat[:, 0] + 2 * flat[:, 1]) / 3, flat[:, 1]], axis=1)     # (2, 4, 3)
    flat_c = np.stack([flat_c[0], flat_c[0] * 2 / 3 + flat_c[1] / 3,
                       flat_c[0] / 3 + flat_c[1] * 2 / 3, flat_c[1]])             # (4, 4, 3)
    assert np.array_equal(flat_c[-1], bent[0])
    mesh = mk.tessellate([flat_c, bent], tolerance=2e-3)
    mesh.validate()
    topo = mesh.topology()
    assert topo.n_components == 1 and topo.n_boundary_loops == 1
    per_patch = np.bincount(mesh.face_data["patch"])
    assert per_patch[1] > 8 * per_patch[0]       # the curved patch is much finer
    # every boundary edge lies on the outer square's sides (none inside: no crack)
    loop = mesh.boundary_loops()[0]
    p = mesh.positions[mesh.he_tail[loop]]
    on_side = (np.abs(p[:, 1]) < 1e-12) | (np.abs(p[:, 1] - 1) < 1e-12) | \
        (np.abs(p[:, 0]) < 1e-12) | (np.abs(p[:, 0] - 2) < 1e-12)
    assert on_side.all()


def test_adaptive_cell_limit_counts_all_patches(monkeypatch):
    """The adaptive cell limit is a total over the patches, not a per-patch limit: with a
    budget each patch fits in but the sum does not, tessellate refuses, naming the tolerance
    and the limit."""
    from meshkit import bezier

    patches = mk.read_bpt(BUNDLED / "teapot.bpt")
    per_patch = [bezier._adaptive_leaves(p, 1e-3 * bezier.control_diagonal(patches))[1]
                 for p in patches]
    limit = max(per_patch) + 1
    assert sum(per_patch) > limit
    monkeypatch.setattr(bezier, "_MAX_CELLS", limit)
    with pytest.raises(mk.InvalidInputError, match=rf"tolerance 0\.001 .*{limit:,} cells"):
        mk.tessellate(patches, tolerance=1e-3)


def test_adaptive_tiny_tolerance_refused_before_splitting(monkeypatch):
    """teapot --tolerance 1e-7 would need ~60 million cells: refused from the root cells'
    error estimate, before any patch is split."""
    from meshkit import bezier

    def no_split(*a, **k):
        raise AssertionError("split before the refusal")

    patches = mk.read_bpt(BUNDLED / "teapot.bpt")
    monkeypatch.setattr(bezier, "_adaptive_leaves", no_split)
    with pytest.raises(mk.InvalidInputError, match=r"tolerance 1e-07 needs more than"):
        mk.tessellate(patches, tolerance=1e-7)


def test_adaptive_refuses_quads():
    """quads applies to the uniform mode only: with a tolerance it is refused, not ignored."""
    with pytest.raises(InvalidInputError, match="quads"):
        mk.tessellate(mk.read_bpt(BUNDLED / "teapot.bpt"), tolerance=1e-2, quads=True)


@pytest.mark.parametrize("mode", [{"resolution": 4}, {"tolerance": 1e-3}])
def test_degenerate_patches_dropped_in_both_modes(mode):
    """A collapsed patch (one point) or a line-shaped patch has no area: both modes drop it
    (no zero-area faces), keep the input patch indices, and refuse when nothing is left."""
    point = np.zeros((4, 4, 3))
    t = np.linspace(0.0, 1.0, 4)
    line = np.zeros((4, 4, 3))
    line[..., 0] = t[:, None] + 2 * t[None, :]          # collinear control points
    for only in ([point], [line], [point, line]):
        with pytest.raises(InvalidInputError, match="degenerate"):
            mk.tessellate(only, **mode)
    flat = np.zeros((4, 4, 3))
    flat[..., 0], flat[..., 1] = np.meshgrid(t, t, indexing="ij")
    mesh = mk.tessellate([point, flat, line], **mode)
    assert set(mesh.face_data["patch"].tolist()) == {1}
    v, f = mesh.to_faces()
    a = np.linalg.norm(np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]]), axis=1)
    assert a.min() > 0 and np.isclose(a.sum() / 2, 1.0)
