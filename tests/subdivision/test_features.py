"""subdivide(..., feature_angle=DEG): untagged CAD feature lines stay sharp.

Oracles: the input's own dihedral angles (independent of the subdivision code), the child
numbering contract (parent vertex i stays i, edge e's point is V + e), distances between the
input feature polyline and the output's sharp edges, and the dihedral angles of the output.
"""

import numpy as np
import pytest
from scipy.spatial import cKDTree

import meshkit as mk
from meshkit import geometry, shapes

from ..conftest import shared_file


def _dihedral(mesh):
    """Per edge, degrees between the two face normals (0 on boundary edges)."""
    hf = mesh.he_face.reshape(-1, 2)
    n = geometry.face_normals(mesh)
    c = np.einsum("ij,ij->i", n[hf[:, 0]], n[hf[:, 1]])
    out = np.degrees(np.arccos(np.clip(c, -1, 1)))
    out[(hf < 0).any(axis=1)] = 0
    return out


def _segment_points(p, edges, k):
    t = np.linspace(0, 1, k)[:, None, None]
    return (p[edges[:, 0]][None] * (1 - t) + p[edges[:, 1]][None] * t).reshape(-1, 3)


def _sharp(mesh):
    return (mesh.edge_data["crease"] >= 10 if "crease" in mesh.edge_data
            else np.zeros(mesh.n_edges, bool))


@pytest.fixture(scope="module")
def fandisk():
    return mk.read(shared_file("pmp/fandisk_quads.off"))


@pytest.mark.parametrize("scheme", ["catmull-clark", "loop"])
def test_fandisk_feature_lines_stay_sharp(fandisk, scheme):
    src = fandisk if scheme == "catmull-clark" else fandisk.triangulate()
    diag = np.linalg.norm(np.ptp(src.positions, axis=0))
    feature = _dihedral(src) > 40
    fe = src.he_tail.reshape(-1, 2)[feature]
    assert feature.sum() > 200                       # fandisk_quads: 265 edges over 40 degrees
    # level 1, topologically: both child halves of every feature edge are infinitely sharp
    one = mk.subdivide(src, scheme, 1, feature_angle=40)
    child = {tuple(sorted(e)) for e in one.he_tail.reshape(-1, 2)[_sharp(one)].tolist()}
    ids = np.flatnonzero(feature)
    for (a, b), e in zip(fe.tolist(), ids):
        mid = src.n_vertices + int(e)
        assert tuple(sorted((a, mid))) in child and tuple(sorted((mid, b))) in child
    assert len(child) == 2 * feature.sum()
    # level 3, geometrically: the sharp output edges cover the input feature polyline and lie
    # on it (a cubic B-spline of it: within 1% of the diagonal; measured 0.59-0.77%)
    out = mk.subdivide(src, scheme, 3, feature_angle=40)
    sharp = _sharp(out)
    assert sharp.sum() == 8 * feature.sum()
    se = out.he_tail.reshape(-1, 2)[sharp]
    cover = cKDTree(_segment_points(out.positions, se, 9)).query(
        _segment_points(src.positions, fe, 9))[0].max() / diag
    on = cKDTree(_segment_points(src.positions, fe, 50)).query(
        out.positions[np.unique(se)])[0].max() / diag
    assert cover < 0.01 and on < 0.01, (cover, on)
    # the surface stays creased across them (measured mean 85.5 degrees); without the option
    # the same mesh is rounded everywhere (largest dihedral angle 20-25 degrees at level 3)
    assert _dihedral(out)[sharp].mean() > 80
    plain = mk.subdivide(src, scheme, 3)
    assert _dihedral(plain).max() < 30 and not _sharp(plain).any()


def test_corners_where_three_feature_edges_meet():
    cube = shapes.cube()
    tagged = mk.subdivision.tag_features(cube, 40)
    assert np.all(tagged.edge_data["crease"] == np.inf)
    assert np.all(tagged.vertex_data["corner"] == np.inf)          # 8 corners of valence 3
    out = mk.subdivide(cube, "catmull-clark", 2, feature_angle=40)
    # an infinitely sharp cube subdivides to itself: every vertex on the input's faces
    lo, hi = cube.positions.min(0), cube.positions.max(0)
    on_face = np.isclose(out.positions, lo).any(1) | np.isclose(out.positions, hi).any(1)
    assert on_face.all()
    assert np.allclose(out.positions[:8], cube.positions)           # corners do not move


def test_file_tags_win():
    cube = shapes.cube()
    crease = np.zeros(cube.n_edges)
    crease[0] = 2.0
    cube.edge_data["crease"] = crease
    corner = np.zeros(cube.n_vertices)
    corner[3] = 0.5
    cube.vertex_data["corner"] = corner
    tagged = mk.subdivision.tag_features(cube, 40)
    assert tagged.edge_data["crease"][0] == 2.0
    assert np.all(tagged.edge_data["crease"][1:] == np.inf)
    assert tagged.vertex_data["corner"][3] == 0.5
    assert cube.edge_data["crease"][1] == 0             # the input is not changed
    # a smooth sphere has no feature over 40 degrees: the option changes nothing
    ico = shapes.icosphere(2)
    same = mk.subdivide(ico, "loop", 1, feature_angle=40)
    assert np.array_equal(same.positions, mk.subdivide(ico, "loop", 1).positions)


@pytest.mark.parametrize("bad", [0, 180, -5, float("nan"), "x", True])
def test_bad_feature_angle(bad):
    with pytest.raises(mk.InvalidInputError, match="feature_angle must lie in"):
        mk.subdivide(shapes.cube(), "catmull-clark", 1, feature_angle=bad)
