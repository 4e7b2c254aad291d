"""Local operators inside the kernels: 100k random flips, then 100k splits, then 100k collapses
on a 328k-triangle icosphere (target: at least 1 million operations per second each)."""

import time

import numpy as np

from ._harness import Group, Row


def groups(quick):
    import trimesh

    import meshkit as mk
    from meshkit._kernels import topology as kt

    sub = 6 if quick else 7
    t = trimesh.creation.icosphere(sub)
    mesh = mk.Mesh.from_faces(t.vertices, t.faces)
    n_ops = 25_000 if quick else 100_000
    rng = np.random.default_rng(0)
    mesh.reserve(mesh.n_vertices + n_ops, mesh.n_edges + 3 * n_ops, mesh.n_faces + 2 * n_ops)
    # warm-up on a copy (kernels loaded)
    w = mk.shapes.icosphere(2)
    w.reserve(w.n_vertices + 10, w.n_edges + 30, w.n_faces + 20)
    kt.flip_edges(w._conn(), np.arange(10, dtype=np.int64))
    s6, s5 = np.empty(6, np.int64), np.empty(5, np.int64)
    kt.split_edges(w._conn(), w.vertex_data.raw("position"), np.arange(10, dtype=np.int64), s6)
    kt.collapse_halfedges(w._conn(), np.arange(20, dtype=np.int64), s5)

    g = Group(f"operators on {len(t.faces) // 1000}k-triangle icosphere")
    edges = rng.integers(0, mesh.n_edges, n_ops).astype(np.int64)
    t0 = time.perf_counter()
    n = kt.flip_edges(mesh._conn(), edges)
    dt = time.perf_counter() - t0
    g.rows.append(Row(g.case, f"{n_ops} flips ({n} valid)", dt,
                      note=f"{n_ops / dt / 1e6:.2f} M attempts/s, {n / dt / 1e6:.2f} M flips/s"))
    edges = rng.integers(0, mesh.n_edge_slots, n_ops).astype(np.int64)
    t0 = time.perf_counter()
    n = kt.split_edges(mesh._conn(), mesh.vertex_data.raw("position"), edges, s6)
    dt = time.perf_counter() - t0
    g.rows.append(Row(g.case, f"{n_ops} splits ({n} done)", dt,
                      note=f"{n / dt / 1e6:.2f} M splits/s"))
    hs = rng.integers(0, mesh.n_halfedge_slots, 3 * n_ops).astype(np.int64)
    live = hs[~mesh.e_dead[hs >> 1]][:n_ops]
    t0 = time.perf_counter()
    n = kt.collapse_halfedges(mesh._conn(), live, s5)
    dt = time.perf_counter() - t0
    g.rows.append(Row(g.case, f"{len(live)} collapses ({n} valid)", dt,
                      note=f"{len(live) / dt / 1e6:.2f} M attempts/s, {n / dt / 1e6:.2f} M "
                           f"collapses/s"))
    mesh._touch()
    mesh.validate()
    return [g]
