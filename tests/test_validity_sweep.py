"""Validity sweep: every mesh of ../shared/data (loaded with repair=True when it is not
manifold as stored) through Loop, Catmull-Clark, simplify to 10% and 1%, and remesh; every
output must pass validate() (half-edge invariants and finite positions) and keep its face
count law where one exists (Loop x4 faces, Catmull-Clark one quad per corner).

About 30 s for the 56 meshes on the reference machine (2 cores): one subdivision level, one
remeshing iteration on meshes above 20,000 faces, three below.
"""

import os

import pytest

import meshkit as mk

from .conftest import DATA

EXTENSIONS = (".obj", ".off", ".ply", ".stl")


def _files():
    if not DATA.exists():
        return []
    return sorted(str(p.relative_to(DATA)) for p in DATA.rglob("*") if p.suffix in EXTENSIONS)


FILES = _files()


def test_shared_data_present():
    if not FILES:
        if os.environ.get("CI") == "true":
            pytest.fail(f"../shared/data is missing under CI ({DATA})")
        pytest.skip("../shared/data not available")
    assert len(FILES) >= 50


@pytest.mark.parametrize("rel", FILES)
def test_every_operation_gives_a_valid_mesh(rel):
    try:
        mesh = mk.read(DATA / rel)
    except mk.NonManifoldError:
        mesh = mk.read(DATA / rel, repair=True)
    mesh.validate()
    tri = mesh if mesh.is_triangle_mesh() else mesh.triangulate().validate()
    loop = mk.subdivide(tri, "loop").validate()
    assert loop.n_faces == 4 * tri.n_faces
    cc = mk.subdivide(mesh, "catmull-clark").validate()
    assert cc.n_faces == int(mesh.face_degrees().sum())
    for ratio in (0.1, 0.01):
        out = mk.simplify(mesh, ratio=ratio).validate()
        assert out.n_faces <= tri.n_faces
    if mesh.n_faces:
        mk.remesh(mesh, iterations=1 if mesh.n_faces > 20_000 else 3).validate()
