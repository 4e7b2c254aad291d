"""Tessellation side by side: the Utah teapot (32 bicubic patches) at resolution 64 (262k
triangles) with meshkit (welded, normals, UVs, a valid half-edge Mesh), geomdl's own
tessellation of the same patches, and a plain numpy Bernstein-matrix evaluation (points and a
triangle list per patch: no welding, no normals, no Mesh)."""

import math

import numpy as np

from ._harness import ROOT, Group, Row, median_time

TEAPOT = ROOT / "data" / "teapot.bpt"


def numpy_bernstein(nets, r):
    """Plain tensor-product evaluation B(u) P B(v)^T per patch, plus its grid's triangles."""
    t = np.linspace(0.0, 1.0, r + 1)
    g = r + 1
    i, j = np.meshgrid(np.arange(r), np.arange(r), indexing="ij")
    a = (i * g + j).ravel()
    cell = np.concatenate([np.c_[a, a + g, a + g + 1], np.c_[a, a + g + 1, a + 1]])
    points, faces = [], []
    for k, net in enumerate(nets):
        m, n = net.shape[0] - 1, net.shape[1] - 1
        bu = np.stack([math.comb(m, q) * t ** q * (1 - t) ** (m - q) for q in range(m + 1)], 1)
        bv = np.stack([math.comb(n, q) * t ** q * (1 - t) ** (n - q) for q in range(n + 1)], 1)
        points.append(np.einsum("ai,ijd,bj->abd", bu, net, bv, optimize=True).reshape(-1, 3))
        faces.append(cell + k * g * g)
    return np.concatenate(points), np.concatenate(faces)


def geomdl_tessellate(nets, r):
    from geomdl import BSpline

    vertices, faces = [], []
    for net in nets:
        s = BSpline.Surface()
        s.degree_u, s.degree_v = net.shape[0] - 1, net.shape[1] - 1
        s.ctrlpts2d = net.tolist()
        s.knotvector_u = [0.0] * net.shape[0] + [1.0] * net.shape[0]
        s.knotvector_v = [0.0] * net.shape[1] + [1.0] * net.shape[1]
        s.sample_size = r + 1
        s.tessellate()
        vertices.append(s.vertices)
        faces.append(s.faces)
    return vertices, faces


def groups(quick):
    import meshkit as mk

    patches = mk.read_bpt(TEAPOT)
    nets = [p.control_net for p in patches]
    mk.tessellate(patches, resolution=2)                  # kernels loaded, imports done
    r = 32 if quick else 64
    n_tri = 2 * 32 * r * r
    g = Group(f"tessellate teapot r{r} {n_tri // 1000}k tri")
    g.add("meshkit", lambda: mk.tessellate(patches, resolution=r), repeat=5,
          note="welded + normals + UVs + Mesh")
    g.add("numpy Bernstein matrices", lambda: numpy_bernstein(nets, r), repeat=5,
          note="points + triangle list only")
    try:
        import geomdl  # noqa: F401
    except ImportError:
        pass
    else:
        # pure Python, about a minute at r = 64: timed once
        t = median_time(lambda: geomdl_tessellate(nets, r), repeat=1, warmup=0)
        g.rows.append(Row(g.case, "geomdl 5 Surface.tessellate", t, note="timed once"))
        g.targets.append(("geomdl 5 Surface.tessellate", 1 / 50))
    g.targets.append(("numpy Bernstein matrices", 1.5))
    out = [g]
    a = Group("tessellate teapot adaptive 1e-3")
    a.add("meshkit", lambda: mk.tessellate(patches, tolerance=1e-3), repeat=5,
          note=f"{mk.tessellate(patches, tolerance=1e-3).n_faces:,} tri")
    out.append(a)
    return out
