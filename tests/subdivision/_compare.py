"""Geometric comparison of meshes with different vertex order: match vertices by position,
then compare faces as cycles of matched vertices."""

import numpy as np
from scipy.spatial import cKDTree


def max_vertex_distance(a_points, b_points):
    """Largest distance from a point of a to its nearest point of b, over b's bbox diagonal,
    and the matching (index into b of each point of a)."""
    diag = np.linalg.norm(np.ptp(b_points, axis=0))
    d, idx = cKDTree(b_points).query(a_points)
    return float(d.max() / diag), idx


def cycles(faces, mapping=None):
    out = set()
    for f in faces:
        f = [int(mapping[i]) if mapping is not None else int(i) for i in f]
        k = f.index(min(f))
        out.add(tuple(f[k:] + f[:k]))
    return out


def assert_same_geometry(mesh, ref_vertices, ref_faces, tol):
    v, f = mesh.to_faces()
    assert len(v) == len(ref_vertices), (len(v), len(ref_vertices))
    err, idx = max_vertex_distance(v, ref_vertices)
    assert err <= tol, f"max vertex deviation {err:.3e} > {tol:.1e} (relative to the diagonal)"
    assert len(set(idx.tolist())) == len(v), "vertex matching is not one-to-one"
    assert cycles(f, idx) == cycles(ref_faces), "faces differ"
    return err
