"""meshkit.texture: UV footprint against libigl, closed forms, a software rasterizer written in
the tests, and the sampling identities of bilinear / mipmap / trilinear lookup."""

import json
import math

import numpy as np
import pytest

import meshkit as mk
from meshkit import shapes
from meshkit.errors import InvalidInputError
from meshkit.texture import Camera, MipPyramid, Texture, lod, sample_at_footprint

from .conftest import BUNDLED, shared_file
from .reference import raster as ref

SPHERE = BUNDLED / "sphere_uv.obj"


def _corner_arrays(mesh, report):
    """Per-corner vertex positions, triangles and UVs of the report's rows (seams split)."""
    hes = report.corners
    V = mesh.positions[mesh.he_tail[hes]].reshape(-1, 3)
    F = np.arange(len(V)).reshape(-1, 3)
    uv = mesh.corner_data["uv"][hes].reshape(-1, 2)
    return V, F, uv


def _mesh_with_uv(vertices, faces, corner_uv):
    return mk.Mesh.from_faces(np.asarray(vertices, float), np.asarray(faces),
                              corner_data={"uv": np.asarray(corner_uv, float).reshape(-1, 2)})


def _grid(n=6, uv_map=lambda x, y: np.stack([x, y], -1), z=None):
    """n x n unit-square grid of triangles in the plane z = 0 (or z(x, y)), UVs from uv_map."""
    g = np.linspace(0, 1, n + 1)
    X, Y = np.meshgrid(g, g, indexing="ij")
    V = np.c_[X.ravel(), Y.ravel(), np.zeros(X.size) if z is None else z(X.ravel(), Y.ravel())]
    idx = np.arange(V.shape[0]).reshape(n + 1, n + 1)
    a, b, c, d = idx[:-1, :-1].ravel(), idx[1:, :-1].ravel(), idx[1:, 1:].ravel(), \
        idx[:-1, 1:].ravel()
    F = np.concatenate([np.stack([a, b, c], 1), np.stack([a, c, d], 1)])
    uv = uv_map(V[F][..., 0], V[F][..., 1])
    return V, F, uv


# -- libigl ---------------------------------------------------------------------------------

@pytest.mark.parametrize("path", ["keenan/spot_triangulated.obj", "uv/fuze.obj", "bundled"])
def test_gradients_match_igl(path):
    igl = pytest.importorskip("igl")
    mesh = mk.read(SPHERE if path == "bundled" else shared_file(path))
    for size in ((1, 1), (2048, 1024)):
        r = mk.uv_footprint(mesh, texture_size=size)
        V, F, uv = _corner_arrays(mesh, r)
        G = igl.grad(V, F)
        n = len(F)
        gu = (G @ (uv[:, 0] * size[0])).reshape(3, n).T
        gv = (G @ (uv[:, 1] * size[1])).reshape(3, n).T
        scale = max(1.0, np.abs(gu).max(), np.abs(gv).max())
        assert np.abs(r.grad_u - gu).max() <= 1e-10 * scale
        assert np.abs(r.grad_v - gv).max() <= 1e-10 * scale
        # the 2x2 Jacobian carries the same map: its singular values are those of [gu; gv]
        sv = np.linalg.svd(np.stack([gu, gv], 1), compute_uv=False)
        assert np.abs(r.singular_values - sv).max() <= 1e-10 * scale
        assert np.array_equal(r.flipped, np.einsum("ij,ij->i", np.cross(gu, gv),
                                                   np.cross(V[F[:, 1]] - V[F[:, 0]],
                                                            V[F[:, 2]] - V[F[:, 0]])) < 0)


@pytest.mark.parametrize("path,seams", [("keenan/spot_triangulated.obj", 288),
                                        ("uv/fuze.obj", 158)])
def test_seams_match_manifest(path, seams):
    # MANIFEST.md counts edges whose two faces use different vt indices
    mesh = mk.read(shared_file(path))
    r = mk.uv_footprint(mesh)
    assert r.summary["seam_edges"] == seams


def _islands_by_python(faces, corner_uv):
    """Union-find over faces sharing an edge with equal UVs at both ends (plain Python)."""
    parent = list(range(len(faces)))

    def find(i):
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    owner = {}
    seams = 0
    for fi, f in enumerate(faces):
        for k in range(3):
            a, b = int(f[k]), int(f[(k + 1) % 3])
            ua, ub = tuple(corner_uv[fi][k]), tuple(corner_uv[fi][(k + 1) % 3])
            if (b, a) in owner:
                fj, vb, va = owner.pop((b, a))
                if vb == ub and va == ua:
                    parent[find(fi)] = find(fj)
                else:
                    seams += 1
            else:
                owner[(a, b)] = (fi, ua, ub)
    labels = [find(i) for i in range(len(faces))]
    return len(set(labels)), seams, labels


@pytest.mark.parametrize("path", ["keenan/spot_triangulated.obj", "bundled"])
def test_islands_and_seams_match_python(path):
    mesh = mk.read(SPHERE if path == "bundled" else shared_file(path))
    r = mk.uv_footprint(mesh)
    faces = mesh.he_tail[r.corners]
    uv = mesh.corner_data["uv"][r.corners]
    n, seams, labels = _islands_by_python(faces.tolist(), uv.tolist())
    assert r.summary["islands"] == n
    assert r.summary["seam_edges"] == seams
    # the same partition: labels map one-to-one
    pairs = set(zip(labels, r.island.tolist()))
    assert len(pairs) == n


# -- closed forms -----------------------------------------------------------------------------

def test_affine_plane_gives_the_map_singular_values():
    A = np.array([[0.7, 0.3], [-0.2, 0.5]])
    V, F, uv = _grid(5, lambda x, y: np.stack([A[0, 0] * x + A[0, 1] * y + 0.1,
                                               A[1, 0] * x + A[1, 1] * y + 0.2], -1))
    r = mk.uv_footprint(_mesh_with_uv(V, F, uv), texture_size=(256, 128))
    T = np.diag([256.0, 128.0]) @ A
    s = np.linalg.svd(T, compute_uv=False)
    assert np.allclose(r.singular_values, s, rtol=1e-12, atol=0)
    assert np.allclose(r.det, np.linalg.det(T), rtol=1e-12)
    assert np.allclose(r.density, math.sqrt(abs(np.linalg.det(T))), rtol=1e-12)
    assert np.allclose(r.conformal_distortion, s[0] / s[1], rtol=1e-12)
    assert np.allclose(r.area_distortion, 1.0, rtol=1e-12)     # uniform map: fair share
    assert not r.flipped.any() and not r.degenerate.any()
    rho = math.sqrt(abs(np.linalg.det(T)))
    assert np.allclose(r.stretch_l2, math.sqrt((s[0] ** 2 + s[1] ** 2) / 2) / rho, rtol=1e-12)
    assert np.allclose(r.sander_linf, rho / s[1], rtol=1e-12)
    assert r.summary["islands"] == 1 and r.summary["seam_edges"] == 0


def test_scaling_uvs_doubles_density_and_raises_d_by_one():
    mesh = mk.read(SPHERE)
    big = mesh.copy()
    big.corner_data["uv"] = 2.0 * mesh.corner_data["uv"]
    cam = Camera(eye=(0.4, -3.2, 1.1), target=(0, 0, 0), up=(0, 0, 1), fov=35, size=(160, 120))
    a = mk.uv_footprint(mesh, texture_size=512, camera=cam)
    b = mk.uv_footprint(big, texture_size=512, camera=cam)
    assert np.allclose(b.density, 2 * a.density, rtol=1e-13)
    vis = a.visible
    assert vis.sum() > 50 and np.array_equal(vis, b.visible)
    assert np.allclose(b.D[vis], a.D[vis] + 1, rtol=0, atol=1e-12)
    assert b.summary["outside_faces"] > 0 and a.summary["outside_faces"] == 0
    # stretch is scale-free
    assert np.allclose(b.stretch_l2, a.stretch_l2, rtol=1e-12)


def test_mirrored_island_is_flipped():
    V, F, uv = _grid(4, lambda x, y: np.stack([0.4 * x, y], -1))
    V2 = V + [2.0, 0, 0]
    uv2 = np.stack([1.0 - 0.4 * (V2[F][..., 0] - 2.0), V2[F][..., 1]], -1)   # mirrored in u
    mesh = _mesh_with_uv(np.vstack([V, V2]), np.vstack([F, F + len(V)]),
                         np.concatenate([uv, uv2]))
    r = mk.uv_footprint(mesh)
    n = len(F)
    assert not r.flipped[:n].any() and r.flipped[n:].all()
    assert r.summary["flipped_faces"] == n and r.summary["islands"] == 2
    assert np.all(r.det[n:] < 0)


def _cylinder(n=24, rings=5, radius=0.7, height=2.0):
    """Open cylinder with the standard unwrap u = j / n, v = z / height (seam at j = 0)."""
    ang = 2 * np.pi * np.arange(n) / n
    z = np.linspace(0, height, rings + 1)
    V = np.array([[radius * math.cos(a), radius * math.sin(a), zz] for zz in z for a in ang])
    faces, uvs = [], []
    for r in range(rings):
        for j in range(n):
            a, b = r * n + j, r * n + (j + 1) % n
            c, d = b + n, a + n
            ua, ub = j / n, (j + 1) / n
            va, vb = z[r] / height, z[r + 1] / height
            faces += [[a, b, c], [a, c, d]]
            uvs += [[(ua, va), (ub, va), (ub, vb)], [(ua, va), (ub, vb), (ua, vb)]]
    return V, np.array(faces), np.array(uvs)


def test_cylinder_unwrap_has_stretch_one():
    n, radius, height = 24, 0.7, 2.0
    V, F, uv = _cylinder(n, 5, radius, height)
    perimeter = n * 2 * radius * math.sin(math.pi / n)     # of the faceted cylinder
    size = (1000.0 * perimeter / height, 1000.0)
    r = mk.uv_footprint(_mesh_with_uv(V, F, uv), texture_size=size)
    assert np.allclose(r.stretch_l2, 1.0, rtol=0, atol=1e-12)
    assert np.allclose(r.stretch_linf, 1.0, atol=1e-12)
    assert np.allclose(r.sander_l2, 1.0, atol=1e-12)
    assert np.allclose(r.conformal_distortion, 1.0, atol=1e-12)
    assert abs(r.summary["stretch"]["l2"] - 1.0) < 1e-12
    assert r.summary["islands"] == 1 and r.summary["seam_edges"] == 5
    assert abs(r.summary["seam_length"] - height) < 1e-12


def test_sphere_stretch_grows_toward_poles_as_closed_form():
    n_lat, n_lon = 64, 128
    mesh = shapes.uv_sphere(n_lat, n_lon, uv=True)
    h = 512
    r = mk.uv_footprint(mesh, texture_size=(2 * h, h))
    uv = mesh.corner_data["uv"][r.corners]
    # the face's edge along a parallel: the two corners with equal v
    same = np.isclose(uv[:, [0, 1, 2], 1], uv[:, [1, 2, 0], 1], atol=1e-15)
    body = same.sum(axis=1) == 1
    k = np.argmax(same, axis=1)
    theta = np.pi * (1.0 - uv[np.arange(len(uv)), k, 1])
    # equirectangular map of the unit sphere, w = 2h: s_phi = w / (2 pi sin t), s_theta = h / pi
    s_phi = 2 * h / (2 * np.pi * np.sin(theta))
    s_theta = h / np.pi
    closed_conformal = np.maximum(s_phi, s_theta) / np.minimum(s_phi, s_theta)
    away = body & (np.abs(np.cos(theta)) < 0.95)
    rel = np.abs(r.conformal_distortion[away] / closed_conformal[away] - 1)
    assert rel.max() < 0.01
    rho = math.sqrt(2 * h * h / (4 * np.pi))
    closed_l2 = np.sqrt((s_phi ** 2 + s_theta ** 2) / 2) / rho
    rel = np.abs(r.stretch_l2[away] / closed_l2[away] - 1)
    assert rel.max() < 0.01
    # mean stretch of each latitude band grows monotonically from the equator to the poles
    band = np.round(theta[body] / (np.pi / n_lat)).astype(int)
    means = np.array([r.stretch_l2[body][band == b].mean() for b in range(1, n_lat)])
    north, south = means[: n_lat // 2][::-1], means[n_lat // 2 - 1:]
    assert np.all(np.diff(north) > 0) and np.all(np.diff(south) > 0)


def test_polygon_faces_are_fans():
    tri = shapes.uv_sphere(8, 16, uv=True)
    quad = shapes.uv_sphere(8, 16, quads=True, uv=True)
    a, b = mk.uv_footprint(tri), mk.uv_footprint(quad)
    assert b.summary["faces"] == quad.n_faces and b.summary["triangles"] == tri.n_faces
    assert np.allclose(np.sort(a.stretch_l2), np.sort(b.stretch_l2), rtol=1e-12)
    deg = quad.face_degrees()
    assert np.array_equal(np.bincount(b.face, minlength=quad.n_face_slots)[
        quad.face_loops()[0]], deg - 2)
    assert a.summary["islands"] == b.summary["islands"] == 1
    # one value per face slot: the area-weighted mean over the face's fan
    fv = b.face_values("stretch_l2")
    for f in quad.face_loops()[0][:40]:
        rows = b.face == f
        want = np.sum(b.area[rows] * b.stretch_l2[rows]) / np.sum(b.area[rows])
        assert abs(fv[f] - want) <= 1e-12 * want
    assert np.array_equal(a.face_values("stretch_l2")[tri.face_loops()[0]], a.stretch_l2)


def test_coverage_and_overlap():
    V, F, uv = _grid(4, lambda x, y: np.stack([0.5 * x, y], -1))
    one = mk.uv_footprint(_mesh_with_uv(V, F, uv), coverage_resolution=64)
    assert one.summary["coverage"]["covered"] == 0.5
    assert one.summary["coverage"]["overlap"] == 0.0
    # a copy of the island on the same UVs: everything it covers is overlapped
    two = _mesh_with_uv(np.vstack([V, V + [3, 0, 0]]), np.vstack([F, F + len(V)]),
                        np.concatenate([uv, uv]))
    r = mk.uv_footprint(two, coverage_resolution=64)
    c = r.summary["coverage"]
    assert c["covered"] == 0.5 and c["overlap"] == 0.5
    assert c["overlapping_island_pairs"] == 1 and c["island_pairs"] == [[0, 1]]


def test_degenerate_and_missing_uvs():
    V, F, uv = _grid(2)
    uv = uv.copy()
    uv[0] = uv[0, 0]               # all three corners at one point
    uv[1, 2] = np.nan
    r = mk.uv_footprint(_mesh_with_uv(V, F, uv))
    assert r.degenerate[0] and r.degenerate[1] and not r.degenerate[2:].any()
    assert r.summary["degenerate_faces"] == 2 and r.summary["missing_uv_faces"] == 1
    assert np.isfinite(r.summary["stretch"]["l2"])


# -- camera footprint against the software rasterizer --------------------------------------

def _scene():
    """The bundled UV sphere, with a textured quad in front of its lower half (an occluder)."""
    sphere = mk.read(SPHERE)
    V, F = sphere.to_faces()
    _, _, hes = sphere.face_loops()
    uv = sphere.corner_data["uv"][hes].reshape(-1, 3, 2)
    quad = np.array([[-1.5, -1.6, -1.4], [1.5, -1.6, -1.4], [1.5, -1.6, -0.2],
                     [-1.5, -1.6, -0.2]])
    qf = np.array([[0, 1, 2], [0, 2, 3]]) + len(V)
    quv = np.array([[[0, 0], [1, 0], [1, 1]], [[0, 0], [1, 1], [0, 1]]], float) * 0.25
    return _mesh_with_uv(np.vstack([V, quad]), np.vstack([F, qf]), np.concatenate([uv, quv]))


@pytest.mark.parametrize("view", ["close", "far"])
def test_camera_footprint_matches_software_rasterizer(view):
    mesh = _scene()
    eye = (0.5, -4.0, 0.6) if view == "close" else (1.5, -12.0, 1.8)
    fov = 40.0 if view == "close" else 12.0
    W, H = 200, 150
    size = (1024, 512)
    cam = Camera(eye=eye, target=(0, 0, 0), up=(0, 0, 1), fov=fov, size=(W, H))
    r = mk.uv_footprint(mesh, texture_size=size, camera=cam)
    tails = mesh.he_tail[r.corners]
    px, py, depth = ref.pinhole(mesh.positions, eye, (0, 0, 0), (0, 0, 1), fov, W, H)
    corner_uv = mesh.corner_data["uv"][r.corners] * size
    face, u, v = ref.rasterize(px, py, depth, tails, corner_uv, W, H)
    counts = np.bincount(face[face >= 0], minlength=len(tails))
    # ownership of pixels agrees except for centres within rounding of a shared edge
    assert np.count_nonzero(r.pixel_face != face) <= 0.002 * W * H
    assert np.abs(r.pixels - counts).sum() <= 0.004 * W * H
    # occluded faces: front-facing, in the frustum, but hidden behind the quad
    hidden = (counts == 0) & r.front_facing
    assert hidden.sum() > 20
    assert not r.visible[hidden].any()
    assert r.summary["camera"]["hidden_faces"] >= hidden.sum() - 5
    assert r.summary["camera"]["covered_pixels"] == int(r.pixels.sum())
    assert abs(int(r.pixels.sum()) - np.count_nonzero(face >= 0)) <= 0.002 * W * H
    hist = r.summary["camera"]["D_histogram"]
    assert sum(hist["pixels"]) == r.summary["camera"]["covered_pixels"]
    # per-face L against finite differences, on pixels away from the face's edges
    Lfd = ref.footprint_by_differences(face, u, v)
    checked = 0
    for t in np.flatnonzero(counts >= 12):
        vals = Lfd[face == t]
        vals = vals[np.isfinite(vals)]
        if len(vals) < 6:
            continue
        assert abs(r.L[t] / vals.mean() - 1) < 0.02, (t, r.L[t], vals.mean())
        checked += 1
    assert checked > 30


def test_matrix_camera_equals_pinhole():
    mesh = mk.read(SPHERE)
    cam = Camera(eye=(2, -2, 1), target=(0, 0, 0.1), up=(0, 0, 1), fov=50, size=(120, 90))
    same = Camera(matrix=cam.matrix, size=(120, 90))
    a = mk.uv_footprint(mesh, camera=cam)
    b = mk.uv_footprint(mesh, camera=same)
    assert np.array_equal(a.pixel_face, b.pixel_face)
    assert np.allclose(a.D, b.D, equal_nan=True)


def test_camera_parse_and_errors():
    c = Camera.parse("eye=0,-3,1,target=0,0,0,up=0,0,1,fov=30,size=320x200")
    assert (c.width, c.height, c.fov) == (320, 200, 30.0)
    assert np.allclose(c.eye, [0, -3, 1])
    for bad in ["eye=0,0,1", "eye=0,0,1,target=0,0,1", "eye=1,2,target=0,0,0",
                "eye=0,0,1,target=0,0,0,fov=200", "eye=0,0,1,target=0,0,0,size=12",
                "eye=0,0,1,target=0,0,0,zoom=2", "eye=0,0,1,target=0,0,0,up=0,0,1",
                "eye=a,0,1,target=0,0,0"]:
        with pytest.raises(InvalidInputError):
            Camera.parse(bad)
    with pytest.raises(InvalidInputError):
        Camera(matrix=np.zeros((4, 4)))


def test_report_is_json_and_table():
    mesh = mk.read(SPHERE)
    cam = Camera(eye=(0, -3, 0.5), target=(0, 0, 0), up=(0, 0, 1), size=(64, 48))
    r = mk.uv_footprint(mesh, camera=cam)
    text = json.dumps(r.as_dict(per_face=True))
    back = json.loads(text)
    assert back["islands"] == 1 and len(back["faces"]["stretch_l2"]) == mesh.n_faces
    assert back["camera"]["visible_faces"] == int(r.visible.sum())
    t = r.table()
    assert "UV islands" in t and "D (log2" in t


def test_bad_input():
    mesh = shapes.icosphere(1)
    with pytest.raises(InvalidInputError, match="no corner attribute 'uv'"):
        mk.uv_footprint(mesh)
    m = mk.read(SPHERE)
    for size in (0, (1, -2), (1, 2, 3), "big", float("nan")):
        with pytest.raises(InvalidInputError):
            mk.uv_footprint(m, texture_size=size)
    with pytest.raises(InvalidInputError):
        mk.uv_footprint(m, camera="eye=0,0,1")
    with pytest.raises(InvalidInputError):
        mk.uv_footprint(m, coverage_resolution=0)
    empty = mk.Mesh.from_faces(np.zeros((3, 3)), np.zeros((0, 3), int))
    empty.corner_data["uv"] = np.zeros((empty.n_halfedge_slots, 2))
    with pytest.raises(InvalidInputError, match="no faces"):
        mk.uv_footprint(empty)


# -- sampling ----------------------------------------------------------------------------------

def _ramp(h=8, w=16, channels=None):
    i, j = np.meshgrid(np.arange(h, dtype=float), np.arange(w, dtype=float), indexing="ij")
    img = 3.0 + 2.0 * j + 5.0 * i
    if channels:
        img = np.stack([img * (c + 1) for c in range(channels)], -1)
    return img


def test_bilinear_is_exact_on_a_linear_ramp():
    tex = Texture(_ramp())
    rng = np.random.default_rng(1)
    # dyadic coordinates whose texel-centre position stays inside [0, W - 1] x [0, H - 1]
    x = rng.integers(0, 15 * 64, 500) / 64.0
    y = rng.integers(0, 7 * 64, 500) / 64.0
    uv = np.stack([(x + 0.5) / 16, 1 - (y + 0.5) / 8], -1)
    assert np.array_equal(tex.bilinear(uv), 3.0 + 2.0 * x + 5.0 * y)
    rgb = Texture(_ramp(channels=3)).bilinear(uv)
    assert rgb.shape == (500, 3)
    assert np.array_equal(rgb[:, 2], 3 * (3.0 + 2.0 * x + 5.0 * y))
    # texel centres: nearest and bilinear return the texel
    i, j = 2, 5
    c = np.array([(j + 0.5) / 16, 1 - (i + 0.5) / 8])
    assert tex.nearest(c) == tex.bilinear(c) == _ramp()[i, j]
    # clamp keeps the edge, repeat wraps
    assert Texture(_ramp()).bilinear([-0.3, 0.99]) == _ramp()[0, 0]
    assert Texture(_ramp(), wrap="repeat").nearest([1.0 + c[0], c[1]]) == _ramp()[i, j]


def test_mip_levels_keep_the_mean():
    rng = np.random.default_rng(2)
    img = rng.random((37, 23, 3))
    pyr = MipPyramid(img)
    sizes = [lvl.image.shape[:2] for lvl in pyr.levels]
    assert sizes == [(37, 23), (18, 11), (9, 5), (4, 2), (2, 1), (1, 1)]
    for lvl in pyr.levels:
        assert np.allclose(lvl.image.mean(axis=(0, 1)), img.mean(axis=(0, 1)), rtol=0,
                           atol=1e-13)
    # even sizes: plain 2x2 box averages
    even = rng.random((8, 4))
    p2 = MipPyramid(even)
    assert np.allclose(p2[1].image, even.reshape(4, 2, 2, 2).mean(axis=(1, 3)), atol=1e-15)


def test_trilinear_at_integer_d_is_that_levels_bilinear():
    rng = np.random.default_rng(3)
    pyr = MipPyramid(rng.random((64, 32)))
    uv = rng.random((200, 2))
    for k in range(len(pyr)):
        assert np.array_equal(pyr.trilinear(uv, float(k)), pyr[k].bilinear(uv))
    half = pyr.trilinear(uv, 1.5)
    assert np.allclose(half, 0.5 * (pyr[1].bilinear(uv) + pyr[2].bilinear(uv)), atol=1e-15)
    assert np.array_equal(pyr.trilinear(uv, -3.0), pyr[0].bilinear(uv))
    # the level from a footprint: 2^k texels per pixel along x picks level k
    for k in range(4):
        J = np.array([[2.0 ** k, 0.0], [0.0, 0.5]])
        vals, d = sample_at_footprint(pyr, uv[:5], np.broadcast_to(J, (5, 2, 2)))
        assert np.all(d == k)
        assert np.array_equal(vals, pyr[k].bilinear(uv[:5]))
    assert lod(np.array([[3.0, 0.0], [4.0, 0.0]])) == math.log2(5.0)


def test_texture_read(tmp_path):
    PIL = pytest.importorskip("PIL.Image")
    img = (np.arange(12 * 10 * 3) % 251).astype(np.uint8).reshape(12, 10, 3)
    p = tmp_path / "t.png"
    PIL.fromarray(img).save(p)
    tex = Texture.read(p)
    assert tex.image.shape == (12, 10, 3) and np.array_equal(tex.image, img)
    with pytest.raises(mk.MeshIOError):
        Texture.read(tmp_path / "missing.png")
    with pytest.raises(InvalidInputError):
        Texture(np.zeros((0, 3)))
    with pytest.raises(InvalidInputError, match="finite"):
        Texture(img).bilinear([np.nan, 0.5])
    with pytest.raises(InvalidInputError, match="NaN"):
        MipPyramid(img[..., 0]).trilinear([0.5, 0.5], np.nan)


def test_texture_size_product_must_be_finite_positive():
    """1e-300 x 1e-300 texels underflows to 0 (texel areas divide by width x height) and
    1e200 x 1e200 overflows: both are refused, not a ZeroDivisionError later."""
    m = mk.read(SPHERE)
    for size in (1e-300, (1e-200, 1e-200), 1e200, (1e300, 1e10), float("inf")):
        with pytest.raises(InvalidInputError, match="texture_size"):
            mk.uv_footprint(m, texture_size=size)


def test_docs_spot_density_numbers():
    """docs/uv.md quotes spot's density spread at 1024² as percentiles p5 and p95 (not min and
    max, which are 7 and 1763): the quoted numbers are the measured ones."""
    import re

    text = (BUNDLED.parent / "docs" / "uv.md").read_text(encoding="utf-8")
    m = re.search(r"spot: ([\d.]+) at 1024², from p5 (\d+) to p95 (\d+) texels per unit", text)
    assert m, "docs/uv.md: spot's density sentence"
    r = mk.uv_footprint(mk.read(shared_file("keenan/spot_triangulated.obj")), texture_size=1024)
    d = r.as_dict()["density"]
    assert float(m[1]) == round(d["spread"], 1)
    assert int(m[2]) == round(d["p5"]) and int(m[3]) == round(d["p95"])
