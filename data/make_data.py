"""Regenerate the small bundled meshes of data/ (run: python data/make_data.py).

Every file here is made by this script from meshkit's own procedural shapes, so the project owns
it outright. See data/README.md for what each is for.
"""

from pathlib import Path

import numpy as np

import meshkit as mk
from meshkit import shapes

HERE = Path(__file__).resolve().parent


def cube_creases():
    """Quad cube, 4 edges of the top face semi-sharp (2.0), one vertical edge infinitely sharp,
    one corner sharp (3.0): the classic OpenSubdiv crease example."""
    m = shapes.cube()
    crease = np.zeros(m.n_edges)
    top = [v for v in range(8) if m.positions[v, 2] > 0]
    for e, (a, b) in enumerate(m.edge_vertices()):
        if a in top and b in top:
            crease[e] = 2.0
    crease[m.find_edge(0, 4)] = np.inf
    m.edge_data["crease"] = crease
    corner = np.zeros(8)
    corner[1] = 3.0
    m.vertex_data["corner"] = corner
    return m


def grid_open():
    """6 x 4 quad grid with a smooth bump: an open surface with one boundary loop."""
    m = shapes.grid(6, 4, size=(3.0, 2.0), quads=True)
    p = m.positions
    p[:, 2] = 0.4 * np.sin(np.pi * p[:, 0] / 3.0) * np.sin(np.pi * p[:, 1] / 2.0)
    return m


def sphere_uv():
    """Triangulated latitude-longitude sphere with an equirectangular UV map: a seam along
    longitude 0 (corners there carry u = 0 on one side and u = 1 on the other)."""
    m = shapes.uv_sphere(12, 24)
    _, offsets, hes = m.face_loops()
    p = m.positions[m.he_tail[hes]].reshape(-1, 3, 3)
    phi = np.arctan2(p[..., 1], p[..., 0]) % (2 * np.pi)
    spread = phi.max(axis=1) - phi.min(axis=1)
    wrap = spread > np.pi
    phi[wrap] = np.where(phi[wrap] < np.pi, phi[wrap] + 2 * np.pi, phi[wrap])
    pole = np.abs(p[..., 2]) > 1 - 1e-12
    # a pole corner takes the mean longitude of the other two corners of its triangle
    others = np.where(pole, np.nan, phi)
    mean = np.nanmean(others, axis=1, keepdims=True)
    phi = np.where(pole, mean, phi)
    u = phi / (2 * np.pi)
    v = np.arccos(np.clip(p[..., 2], -1, 1)) / np.pi
    uv = np.zeros((m.n_halfedge_slots, 2))
    uv[hes] = np.stack([u, 1 - v], -1).reshape(-1, 2)
    m.corner_data["uv"] = uv
    return m


def bumpy_torus():
    """7,680-triangle torus with a ridged surface and a little deterministic noise, like a
    small scan: the input of the Quick start's simplification."""
    m = shapes.torus(1.0, 0.35, 96, 40)
    p = m.positions
    theta = np.arctan2(p[:, 1], p[:, 0])                     # around the axis
    ring = np.c_[np.cos(theta), np.sin(theta), np.zeros(len(p))]
    tube = p - ring                                          # from the tube's centre line
    phi = np.arctan2(tube[:, 2], np.einsum("ij,ij->i", tube, ring))
    bump = 1.0 + 0.12 * np.sin(5 * theta) * np.cos(3 * phi)
    bump += 0.004 * np.random.default_rng(7).standard_normal(len(p))
    m.positions[:] = ring + tube * bump[:, None]
    return m


def main():
    for name, make, precision in (("cube_creases.obj", cube_creases, 12),
                                  ("grid_open.obj", grid_open, 12),
                                  ("sphere_uv.obj", sphere_uv, 12),
                                  ("bumpy_torus.obj", bumpy_torus, 7)):
        mk.write(make(), HERE / name, precision=precision)
        print("wrote", HERE / name)


if __name__ == "__main__":
    main()
