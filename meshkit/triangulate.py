"""Polygon triangulation: a mesh's faces cut into triangles, as arrays.

Quads are cut along their shorter diagonal, larger polygons by ear clipping in numba
(:mod:`meshkit._kernels.triangulate`); a face whose diagonals would make the result
non-manifold is fanned around a new centroid vertex. :func:`triangulate_arrays` returns a
:class:`~meshkit.build.MeshArrays`, which :meth:`Mesh.triangulate
<meshkit.mesh.Mesh.triangulate>` wraps; like :mod:`meshkit.build`, this module never imports
:mod:`meshkit.mesh`.
"""

import numpy as np

from .build import INDEX, build_arrays

__all__ = ["triangulate_arrays"]


def _local_triangles(deg, pos, corner_v, offsets, flip_quads):
    """Local corner triples of every face's triangulation: (T, 3) local indices and the
    face (in face_loops order) of each triangle. Quads are cut along their shorter diagonal
    (the other one where ``flip_quads``), larger polygons by ear clipping."""
    from ._kernels import triangulate as kt

    n = len(deg)
    n_tri = deg - 2
    tri_start = np.zeros(n + 1, np.int64)
    np.cumsum(n_tri, out=tri_start[1:])
    local = np.empty((int(tri_start[-1]), 3), np.int64)
    face = np.repeat(np.arange(n), n_tri)
    t = np.flatnonzero(deg == 3)
    local[tri_start[t]] = [0, 1, 2]
    q = np.flatnonzero(deg == 4)
    if len(q):
        s = offsets[q]
        p = pos[corner_v[s[:, None] + np.arange(4)]]
        d02 = np.linalg.norm(p[:, 0] - p[:, 2], axis=1)
        d13 = np.linalg.norm(p[:, 1] - p[:, 3], axis=1)
        use02 = (d02 <= d13) != flip_quads[q]
        first = np.where(use02[:, None], [0, 1, 2], [1, 2, 3])
        second = np.where(use02[:, None], [0, 2, 3], [1, 3, 0])
        local[tri_start[q]] = first
        local[tri_start[q] + 1] = second
    big = np.flatnonzero(deg > 4)
    if len(big):
        sub_off = np.zeros(len(big) + 1, np.int64)
        np.cumsum(deg[big], out=sub_off[1:])
        idx = np.repeat(offsets[big] - sub_off[:-1], deg[big]) + np.arange(sub_off[-1])
        out = np.empty((int(sub_off[-1] - 2 * len(big)), 3), np.int64)
        kt.ear_clip_polygons(pos, np.ascontiguousarray(corner_v[idx]), sub_off, out,
                             np.zeros(3, np.int64))
        rows = np.repeat(tri_start[big] - (sub_off[:-1] - 2 * np.arange(len(big))), deg[big] - 2)
        local[rows + np.arange(len(out))] = out
    return local, face


def _conflicting_faces(local, face, deg, offsets, corner_v, n_vertices):
    """Faces (face_loops order) that would add a diagonal joining two vertices already joined
    by an edge of the mesh or by another face's diagonal (the result would not be manifold)."""
    k = deg[face][:, None]
    a = local
    b = np.roll(local, -1, axis=1)
    diag = ~(((b - a) % k == 1) | ((a - b) % k == 1))
    u = corner_v[offsets[face][:, None] + a]
    v = corner_v[offsets[face][:, None] + b]
    key = np.minimum(u, v).astype(np.int64) * n_vertices + np.maximum(u, v)
    uniq, inv, counts = np.unique(key.ravel(), return_inverse=True, return_counts=True)
    bad = (counts[inv.reshape(key.shape)] > 2) & diag
    return np.unique(face[bad.any(axis=1)])


def triangulate_arrays(mesh):
    """The arrays of ``mesh`` with every polygon split into triangles (the work of
    :meth:`Mesh.triangulate <meshkit.mesh.Mesh.triangulate>`, which documents the rules).

    Parameters
    ----------
    mesh : Mesh
        Read only: its connectivity views, face loops and attribute tables.

    Returns
    -------
    MeshArrays or None
        The triangulated mesh (compact; attributes carried), or None when every face already
        is a triangle (the caller then returns a compact copy).

    Raises
    ------
    InvalidInputError
        A live vertex has a non-finite position.
    """
    mesh.check_positions()
    face_ids, offsets, hes = mesh.face_loops()
    deg = np.diff(offsets).astype(np.int64)
    if len(deg) == 0 or deg.max() == 3:
        return None
    nv = mesh.n_vertex_slots
    v_live = ~mesh.v_dead
    vmap = np.cumsum(v_live) - 1
    n_live = int(v_live.sum())
    pos = np.ascontiguousarray(mesh.positions[v_live])
    corner_v = vmap[mesh.he_tail[hes]].astype(np.int64)
    offsets = offsets.astype(np.int64)

    # Two faces can ask for the same diagonal (two quads sharing two consecutive edges), or a
    # diagonal can join two vertices that an edge of the mesh already joins: the other diagonal
    # of a quad is tried first, then the face is fanned around a new centroid vertex, which can
    # never conflict.
    flip = np.zeros(len(deg), bool)
    local, face = _local_triangles(deg, pos, corner_v, offsets, flip)
    bad = _conflicting_faces(local, face, deg, offsets, corner_v, n_live)
    if len(bad):
        flip[bad[deg[bad] == 4]] = True
        local, face = _local_triangles(deg, pos, corner_v, offsets, flip)
        bad = _conflicting_faces(local, face, deg, offsets, corner_v, n_live)
    centroid = np.zeros(len(deg), bool)
    centroid[bad] = True
    keep_tri = ~centroid[face]
    # triangles as corner halfedges (for corner data) and vertex ids; centroid fans use -1 - c
    # for the new vertex of centroid face c
    tri_he = hes[offsets[face][:, None] + local][keep_tri]
    tri_v = corner_v[offsets[face][:, None] + local][keep_tri]
    tri_face = face[keep_tri]
    new_v_pos = np.zeros((0, 3))
    fan_he = np.zeros((0, 3), hes.dtype)
    if len(bad):
        k = deg[bad]
        starts = offsets[bad]
        c_face = np.repeat(bad, k)
        c_rank = np.repeat(np.arange(len(bad)), k)
        j = np.arange(int(k.sum())) - np.repeat(np.cumsum(k) - k, k)
        cur = np.repeat(starts, k) + j
        nxt = np.repeat(starts, k) + (j + 1) % np.repeat(k, k)
        new_v_pos = np.add.reduceat(pos[corner_v[np.concatenate(
            [np.arange(s, s + kk) for s, kk in zip(starts, k)])]], np.cumsum(k) - k) / k[:, None]
        fan_v = np.stack([corner_v[cur], corner_v[nxt], n_live + c_rank], axis=1)
        fan_he = np.stack([hes[cur], hes[nxt], np.full(len(cur), -1 - c_rank)], axis=1)
        tri_v = np.concatenate([tri_v, fan_v])
        tri_he = np.concatenate([tri_he.astype(np.int64), fan_he.astype(np.int64)])
        tri_face = np.concatenate([tri_face, c_face])
    order = np.argsort(tri_face, kind="stable")   # keep the input face order
    tri_v, tri_he, tri_face = tri_v[order], tri_he[order], tri_face[order]
    parent = face_ids[tri_face]
    flat = tri_he.ravel()
    is_new = flat < 0

    def corner_values(arr):
        out = arr[np.where(is_new, 0, flat)].copy()
        if is_new.any():
            # the centroid corner gets the mean of its polygon's corners
            ranks = -1 - flat[is_new]
            k = deg[bad]
            cs = np.concatenate([hes[s:s + kk] for s, kk in zip(offsets[bad], k)])
            vals = arr[cs]
            if np.issubdtype(vals.dtype, np.floating):
                means = np.add.reduceat(vals, np.cumsum(k) - k, axis=0) / (
                    k.reshape((-1,) + (1,) * (vals.ndim - 1)))
            else:
                means = vals[np.cumsum(k) - k]
            out[is_new] = means[ranks]
        return out

    def vertex_values(arr):
        live = arr[:nv][v_live]
        if not len(bad):
            return live
        cs = np.concatenate([corner_v[s:s + kk] for s, kk in zip(offsets[bad], deg[bad])])
        vals = live[cs]
        k = deg[bad]
        if np.issubdtype(vals.dtype, np.floating):
            extra = np.add.reduceat(vals, np.cumsum(k) - k, axis=0) / (
                k.reshape((-1,) + (1,) * (vals.ndim - 1)))
        else:
            extra = vals[np.cumsum(k) - k]
        return np.concatenate([live, extra.astype(live.dtype)])

    out = build_arrays(
        np.concatenate([pos, new_v_pos]), tri_v,
        vertex_data={k: vertex_values(v) for k, v in mesh.vertex_data.items()
                     if k != "position"},
        face_data={k: v[parent] for k, v in mesh.face_data.items()},
        corner_data={k: corner_values(v) for k, v in mesh.corner_data.items()})
    if len(mesh.edge_data):
        ev = mesh.edge_vertices()
        live = np.flatnonzero(~mesh.e_dead)
        ne = _find_edges(out, vmap[ev[live, 0]], vmap[ev[live, 1]])
        for name, arr in mesh.edge_data.items():
            new = np.zeros((len(out.he_next) // 2,) + arr.shape[1:], dtype=arr.dtype)
            new[ne] = arr[live]
            out.edge_data[name] = new
    return out


def _find_edges(arrays, u, v):
    """(k,) int: the edge of ``arrays`` joining vertices u[i] and v[i], -1 where none does."""
    from ._kernels import build as kb

    h = np.empty(len(u), INDEX)
    kb.find_halfedges(arrays.he_next, arrays.he_tail, arrays.v_he,
                      np.ascontiguousarray(u, INDEX), np.ascontiguousarray(v, INDEX), h)
    return np.where(h >= 0, h >> 1, -1)
