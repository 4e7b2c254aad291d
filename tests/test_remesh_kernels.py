"""The remeshing pass kernels that replaced array code (fold check, edge lengths, valence
targets) decide exactly as the array formulation they replaced: checked against that
formulation (numpy) and closed forms."""

import numpy as np
import pytest

from meshkit import shapes
from meshkit._kernels import remesh as kr


def _numpy_undo_folds(pos, before, tris, cos_fold, rounds):
    """The array formulation remesh used before the kernel (the oracle)."""
    pos = pos.copy()

    def normals(p):
        return np.cross(p[tris[:, 1]] - p[tris[:, 0]], p[tris[:, 2]] - p[tris[:, 0]])

    n0 = normals(before)
    for _ in range(rounds):
        n1 = normals(pos)
        dot = np.einsum("ij,ij->i", n0, n1)
        bad = dot < cos_fold * np.linalg.norm(n0, axis=1) * np.linalg.norm(n1, axis=1)
        bad |= ~(np.linalg.norm(n1, axis=1) > 0)
        if not bad.any():
            break
        vs = np.unique(tris[bad])
        pos[vs] = before[vs]
    return pos


@pytest.mark.parametrize("seed", range(4))
@pytest.mark.parametrize("amount", [0.02, 0.2])
def test_undo_folds_matches_the_array_formulation(seed, amount):
    m = shapes.icosphere(3)
    m.reserve(m.n_vertices + 10, m.n_edges + 10, m.n_faces + 10)   # capacity beyond the slots
    pos = m.vertex_data.raw("position")
    before = pos.copy()
    rng = np.random.default_rng(seed)
    nv = m.n_vertex_slots
    pos[:nv] += amount * rng.standard_normal((nv, 3))
    pos[:3] = pos[3]                     # a few zero-area faces too
    tris = m.he_tail[m.face_corner_matrix()]
    expect = _numpy_undo_folds(pos[:nv], before[:nv], tris, 0.5, 4)
    moved = not np.array_equal(expect, pos[:nv])
    rounds = kr.undo_folds(m._conn(), pos, before, 0.5, 4, np.empty(len(pos), np.uint8))
    assert np.array_equal(pos[:nv], expect)
    assert (rounds > 0) == moved
    if amount == 0.2:
        assert moved                     # the case exercises the put-back


def test_edge_lengths_match_numpy_norm_on_a_non_compact_mesh():
    m = shapes.icosphere(3)
    m.positions = m.positions * (1.0 + 0.1 * np.random.default_rng(1).standard_normal(
        m.n_vertices))[:, None]
    for e in (5, 40, 77):
        m.collapse_edge(e)
    assert not m.is_compact
    live = np.flatnonzero(~m._e_dead[:m.n_edge_slots])
    ends = m._he_tail[: 2 * m.n_edge_slots].reshape(-1, 2)[live]
    p = m.vertex_data.raw("position")
    expect = np.linalg.norm(p[ends[:, 0]] - p[ends[:, 1]], axis=1)
    out = np.empty(len(m._e_dead))
    n = kr.edge_lengths(m._conn(), p, out)
    assert n == len(live)
    assert np.array_equal(out[:n], expect)
    assert float(out[:n].mean()) == float(expect.mean())


def test_valence_targets_on_a_grid():
    # closed forms: interior 6, straight boundary 4 (180 degrees = 3 wedges, plus one),
    # the grid's corners 3 (90 degrees) or 2 (45 degrees, the split diagonal's acute corner)
    m = shapes.grid(6, 6)
    nv = m.n_vertex_slots
    val = np.zeros(nv, np.int64)
    target = np.zeros(nv, np.int64)
    kr.valences(m._conn(), m.vertex_data.raw("position"), val, target)
    assert np.array_equal(val, m.valence())
    bnd = m.is_boundary_vertex()
    assert np.all(target[~bnd] == 6)
    p = m.positions
    x, y = p[:, 0], p[:, 1]
    lo, hi = x.min(), x.max()
    corner = ((x == lo) | (x == hi)) & ((y == y.min()) | (y == y.max()))
    side = bnd & ~corner
    assert np.all(target[side] == 4)
    # a corner's target follows its face angles: 90 degrees -> 3, 45 degrees -> 2
    assert set(target[corner].tolist()) <= {2, 3}
