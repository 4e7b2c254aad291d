"""Shared fixtures: mesh groups and the location of ../shared (real meshes, golden data).

The suite runs its numba kernels with bounds checking (NUMBA_BOUNDSCHECK=1), so an index bug
fails a test with an IndexError instead of corrupting memory. Bounds-checked machine code is
cached in its own directory: numba's on-disk cache does not key on the bounds-check flag.
"""

import os
from pathlib import Path

_ROOT = Path(__file__).resolve().parents[1]
os.environ.setdefault("NUMBA_BOUNDSCHECK", "1")
if os.environ["NUMBA_BOUNDSCHECK"] == "1":
    os.environ.setdefault("NUMBA_CACHE_DIR", str(_ROOT / ".numba_cache_boundscheck"))

import numpy as np  # noqa: E402
import pytest  # noqa: E402

import meshkit as mk  # noqa: E402
from meshkit import shapes  # noqa: E402

SHARED = Path(os.environ.get("MESHKIT_SHARED", _ROOT.parent / "shared"))
DATA = SHARED / "data"
GOLDEN = SHARED / "golden" / "opensubdiv"
BUNDLED = _ROOT / "data"


def missing_shared(message):
    """Skip the test because ../shared data is absent, or fail it under ``CI=true`` (CI lays
    ../shared beside the clone, so missing data there is a broken setup, not a skip)."""
    if os.environ.get("CI") == "true":
        pytest.fail(f"{message} (CI=true: ../shared must be present)")
    pytest.skip(message)


def shared_file(rel):
    """Path of a file under ../shared/data, skipping the test when it is absent (failing it
    under ``CI=true``)."""
    p = DATA / rel
    if not p.exists():
        missing_shared(f"../shared/data/{rel} not available")
    return p


# Manifold meshes of ../shared/data with their known genus and boundary loop count
# (from ../shared/data/MANIFEST.md).
MANIFOLD_FILES = {
    "bunny/bunny_closed_small.off": (0, 0),
    "bunny/bunny_closed_remeshed.obj": (0, 0),
    "bunny/stanford-bunny.obj": (0, 5),
    "bunny/bun_zipper.ply": (0, 5),
    "keenan/spot_quadrangulated.obj": (0, 0),
    "keenan/spot_triangulated.obj": (0, 0),
    "keenan/spot_control_mesh.obj": (0, 0),
    "keenan/blub_quadrangulated.obj": (0, 0),
    "keenan/blub_control_mesh.obj": (0, 0),
    "keenan/blub_triangulated_blender.obj": (0, 0),
    "scans/armadillo.obj": (0, 0),
    "scans/nefertiti.obj": (0, 0),
    "cad/fandisk.obj": (0, 0),
    "cad/fandisk_aimatshape.off": (0, 0),
    "boundary/camelhead.off": (0, 1),
    "boundary/beetle.off": (0, 11),
    "boundary/lion.off": (0, 1),
    "boundary/halftunnel.off": (0, 3),
    "boundary/hemisphere.obj": (0, 1),
    "boundary/annulus.obj": (0, 2),
    "uv/fuze.obj": (0, 0),
    "defective/cube_with_fold.ply": (0, 0),
    "defective/bunny-1hole.obj": (0, 1),
    "defective/cube-1side.obj": (0, 1),
    "defective/cgal/degtri_single.off": (0, 1),
    "defective/cgal/existing_flip.off": (0, 0),
    "pmp/bunny.off": (0, 0),
    "pmp/fandisk.off": (0, 0),
    "pmp/fandisk_quads.off": (0, 0),
    "pmp/sphere.off": (0, 0),
    "pmp/sphere_low.off": (0, 0),
    "pmp/hemisphere.off": (0, 1),
}

# Files that are not manifold as stored: they must raise NonManifoldError without repair.
NON_MANIFOLD_FILES = [
    "defective/degenerated.obj",
    "defective/joined_tetrahedra.obj",
    "defective/beetle_sutherland.obj",
    "defective/cgal/three_triangles_sharing_a_vertex.off",
    "defective/cgal/fused_vertices.off",
    "defective/cgal/incompatible_orientation.off",
    "scans/dragon_vrip_res2.ply",
    "pmp/beetle.off",
]


def _pentagon_fan():
    ang = np.arange(5) * 2 * np.pi / 5
    v = np.vstack([np.c_[np.cos(ang), np.sin(ang), np.zeros(5)], [0.0, 0.0, 0.0]])
    return mk.Mesh.from_faces(v, [[5, i, (i + 1) % 5] for i in range(5)])


def closed_meshes():
    return {
        "tetrahedron": shapes.tetrahedron(),
        "cube": shapes.cube(),
        "cube_tri": shapes.cube(triangles=True),
        "icosphere2": shapes.icosphere(2),
        "uv_sphere_quads": shapes.uv_sphere(8, 12, quads=True),
        "torus": shapes.torus(1.0, 0.3, 12, 8),
        "torus_quads": shapes.torus(1.0, 0.3, 12, 8, quads=True),
    }


def boundary_meshes():
    return {
        "grid": shapes.grid(5, 4),
        "grid_quads": shapes.grid(5, 4, quads=True),
        "strip": shapes.grid(6, 1),
        "single_triangle": mk.Mesh.from_faces([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]]),
        "pentagon_fan": _pentagon_fan(),
        "open_cube": mk.Mesh.from_faces(shapes.cube().positions, shapes.cube().to_faces()[1][1:]),
    }


CLOSED = closed_meshes()
BOUNDARY = boundary_meshes()
ALL_SHAPES = {**CLOSED, **BOUNDARY}


@pytest.fixture(params=sorted(CLOSED))
def closed_mesh(request):
    return CLOSED[request.param].copy()


@pytest.fixture(params=sorted(BOUNDARY))
def boundary_mesh(request):
    return BOUNDARY[request.param].copy()


@pytest.fixture(params=sorted(ALL_SHAPES))
def any_mesh(request):
    return ALL_SHAPES[request.param].copy()


def face_set(vertices, faces):
    """Faces as a set of cyclic tuples (rotated so the smallest index comes first)."""
    out = set()
    for f in faces:
        f = [int(x) for x in f]
        k = f.index(min(f))
        out.add(tuple(f[k:] + f[:k]))
    return out
