"""Procedural meshes: exact, closed-form shapes for tests, demos and benchmarks.

All closed shapes are oriented with outward normals (counter-clockwise faces seen from outside).
"""

import numpy as np

from .errors import InvalidInputError
from .mesh import Mesh

__all__ = ["tetrahedron", "cube", "icosahedron", "icosphere", "uv_sphere", "torus", "grid"]


def tetrahedron(size=1.0):
    """Regular tetrahedron inscribed in the cube [-size/2, size/2]^3 (4 triangles)."""
    s = 0.5 * size
    v = np.array([[s, s, s], [s, -s, -s], [-s, s, -s], [-s, -s, s]], float)
    f = np.array([[0, 1, 2], [0, 3, 1], [0, 2, 3], [1, 3, 2]])
    return Mesh.from_faces(v, f)


def cube(size=1.0, *, triangles=False):
    """Axis-aligned cube [-size/2, size/2]^3: 8 vertices and 6 quads (12 triangles with
    ``triangles=True``, each quad split along its 0-2 diagonal)."""
    s = 0.5 * size
    v = np.array([[x, y, z] for z in (-s, s) for y in (-s, s) for x in (-s, s)], float)
    # vertex index = x + 2 y + 4 z (bits); faces counter-clockwise seen from outside
    f = np.array([[0, 2, 3, 1], [4, 5, 7, 6], [0, 1, 5, 4], [2, 6, 7, 3], [0, 4, 6, 2],
                  [1, 3, 7, 5]])
    if triangles:
        f = np.concatenate([f[:, [0, 1, 2]], f[:, [0, 2, 3]]])
    return Mesh.from_faces(v, f)


def _icosahedron_arrays():
    t = (1.0 + 5 ** 0.5) / 2.0
    v = np.array([[-1, t, 0], [1, t, 0], [-1, -t, 0], [1, -t, 0], [0, -1, t], [0, 1, t],
                  [0, -1, -t], [0, 1, -t], [t, 0, -1], [t, 0, 1], [-t, 0, -1], [-t, 0, 1]],
                 float)
    v /= np.linalg.norm(v, axis=1, keepdims=True)
    f = np.array([[0, 11, 5], [0, 5, 1], [0, 1, 7], [0, 7, 10], [0, 10, 11], [1, 5, 9],
                  [5, 11, 4], [11, 10, 2], [10, 7, 6], [7, 1, 8], [3, 9, 4], [3, 4, 2],
                  [3, 2, 6], [3, 6, 8], [3, 8, 9], [4, 9, 5], [2, 4, 11], [6, 2, 10],
                  [8, 6, 7], [9, 8, 1]])
    return v, f


def icosahedron(radius=1.0):
    """Regular icosahedron with its vertices on the sphere of the given radius."""
    v, f = _icosahedron_arrays()
    return Mesh.from_faces(v * radius, f)


def icosphere(subdivisions=3, radius=1.0):
    """Icosahedron split ``subdivisions`` times (each triangle into 4, new vertices projected
    to the sphere): 20 * 4**subdivisions triangles, valences 5 (12 vertices) and 6."""
    if int(subdivisions) != subdivisions or subdivisions < 0:
        raise InvalidInputError("subdivisions must be a non-negative integer")
    v, f = _icosahedron_arrays()
    for _ in range(int(subdivisions)):
        e = np.sort(f[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2), axis=1)
        key = e[:, 0] * len(v) + e[:, 1]
        uniq, inv = np.unique(key, return_inverse=True)
        a, b = uniq // len(v), uniq % len(v)
        mid = v[a] + v[b]
        mid /= np.linalg.norm(mid, axis=1, keepdims=True)
        m = (inv + len(v)).reshape(-1, 3)  # midpoints of edges 01, 12, 20
        v = np.concatenate([v, mid])
        f = np.concatenate([
            np.stack([f[:, 0], m[:, 0], m[:, 2]], 1), np.stack([f[:, 1], m[:, 1], m[:, 0]], 1),
            np.stack([f[:, 2], m[:, 2], m[:, 1]], 1), m])
    return Mesh.from_faces(v * radius, f)


def uv_sphere(n_latitude=16, n_longitude=32, radius=1.0, *, quads=False, uv=False):
    """Latitude-longitude sphere: two pole vertices with triangle fans, and between them
    ``n_latitude - 2`` rings of quads (split into triangles unless ``quads=True``).

    With ``uv=True`` the corners carry the equirectangular map in ``corner_data["uv"]``:
    u = longitude / 2 pi, v = 1 - colatitude / pi, a seam along longitude 0 (u = 0 on one side,
    1 on the other), and each pole corner at the middle longitude of its triangle."""
    if n_latitude < 2 or n_longitude < 3:
        raise InvalidInputError("uv_sphere needs n_latitude >= 2 and n_longitude >= 3")
    theta = np.linspace(0, np.pi, n_latitude + 1)[1:-1]
    phi = np.linspace(0, 2 * np.pi, n_longitude, endpoint=False)
    T, P = np.meshgrid(theta, phi, indexing="ij")
    ring = np.stack([np.sin(T) * np.cos(P), np.sin(T) * np.sin(P), np.cos(T)], -1).reshape(-1, 3)
    v = np.concatenate([[[0, 0, 1]], ring, [[0, 0, -1]]]) * radius
    n_rings = n_latitude - 1
    idx = 1 + np.arange(n_rings * n_longitude).reshape(n_rings, n_longitude)
    j = np.arange(n_longitude)
    jn = (j + 1) % n_longitude
    top = np.stack([np.zeros(n_longitude, int), idx[0, j], idx[0, jn]], 1)
    south = len(v) - 1
    bottom = np.stack([np.full(n_longitude, south), idx[-1, jn], idx[-1, j]], 1)
    a = idx[:-1, j].ravel()
    b = idx[1:, j].ravel()
    c = idx[1:, jn].ravel()
    d = idx[:-1, jn].ravel()
    corner_uv = None
    if uv:
        # (u, v) of ring r (0-based from the north), longitude step j
        rr, jj = np.meshgrid(np.arange(n_rings - 1), j, indexing="ij")
        rr, jj = rr.ravel(), jj.ravel()

        def at(r, k):
            r, k = np.broadcast_arrays(r, k)
            return np.stack([k / n_longitude, 1.0 - (r + 1) / n_latitude], -1)

        top_uv = np.stack([np.stack([(j + 0.5) / n_longitude, np.ones(n_longitude)], -1),
                           at(0, j), at(0, j + 1)], 1)
        bottom_uv = np.stack([np.stack([(j + 0.5) / n_longitude, np.zeros(n_longitude)], -1),
                              at(n_rings - 1, j + 1), at(n_rings - 1, j)], 1)
        ua, ub, uc, ud = at(rr, jj), at(rr + 1, jj), at(rr + 1, jj + 1), at(rr, jj + 1)
    if quads:
        body = np.stack([a, b, c, d], 1)
        faces = [list(x) for x in top] + [list(x) for x in body] + [list(x) for x in bottom]
        if uv:
            corner_uv = {"uv": np.concatenate([top_uv.reshape(-1, 2),
                                               np.stack([ua, ub, uc, ud], 1).reshape(-1, 2),
                                               bottom_uv.reshape(-1, 2)])}
        return Mesh.from_faces(v, faces, corner_data=corner_uv)
    body = np.concatenate([np.stack([a, b, c], 1), np.stack([a, c, d], 1)])
    if uv:
        body_uv = np.concatenate([np.stack([ua, ub, uc], 1), np.stack([ua, uc, ud], 1)])
        corner_uv = {"uv": np.concatenate([top_uv, body_uv, bottom_uv]).reshape(-1, 2)}
    return Mesh.from_faces(v, np.concatenate([top, body, bottom]), corner_data=corner_uv)


def torus(major_radius=1.0, minor_radius=0.3, n_major=32, n_minor=16, *, quads=False):
    """Torus around the z axis: an n_major x n_minor periodic grid of quads (every vertex of
    valence 4), split into triangles along one diagonal unless ``quads=True``. Genus 1."""
    if n_major < 3 or n_minor < 3:
        raise InvalidInputError("torus needs n_major >= 3 and n_minor >= 3")
    u = np.arange(n_major) * 2 * np.pi / n_major
    w = np.arange(n_minor) * 2 * np.pi / n_minor
    U, W = np.meshgrid(u, w, indexing="ij")
    r = major_radius + minor_radius * np.cos(W)
    v = np.stack([r * np.cos(U), r * np.sin(U), minor_radius * np.sin(W)], -1).reshape(-1, 3)
    i = np.arange(n_major)[:, None]
    j = np.arange(n_minor)[None, :]
    a = (i * n_minor + j).ravel()
    b = (((i + 1) % n_major) * n_minor + j).ravel()
    c = (((i + 1) % n_major) * n_minor + (j + 1) % n_minor).ravel()
    d = (i * n_minor + (j + 1) % n_minor).ravel()
    if quads:
        return Mesh.from_faces(v, np.stack([a, b, c, d], 1))
    return Mesh.from_faces(v, np.concatenate([np.stack([a, b, c], 1), np.stack([a, c, d], 1)]))


def grid(nx=8, ny=8, size=(1.0, 1.0), *, quads=False):
    """Open planar grid in z = 0 over [0, size_x] x [0, size_y]: nx x ny cells (quads, or two
    triangles each), one boundary loop, normals +z."""
    if nx < 1 or ny < 1:
        raise InvalidInputError("grid needs nx >= 1 and ny >= 1")
    x = np.linspace(0, size[0], nx + 1)
    y = np.linspace(0, size[1], ny + 1)
    X, Y = np.meshgrid(x, y, indexing="ij")
    v = np.stack([X, Y, np.zeros_like(X)], -1).reshape(-1, 3)
    i = np.arange(nx)[:, None]
    j = np.arange(ny)[None, :]
    a = (i * (ny + 1) + j).ravel()
    b = ((i + 1) * (ny + 1) + j).ravel()
    c = ((i + 1) * (ny + 1) + j + 1).ravel()
    d = (i * (ny + 1) + j + 1).ravel()
    if quads:
        return Mesh.from_faces(v, np.stack([a, b, c, d], 1))
    return Mesh.from_faces(v, np.concatenate([np.stack([a, b, c], 1), np.stack([a, c, d], 1)]))
