"""Isotropic remeshing side by side: meshkit, pymeshlab's meshing_isotropic_explicit_remeshing
(10 iterations) and meshlib's remesh (plain, and with 10 final relax iterations: the
target anchor, meshkit <= 2x its time) at the same target length (the mean input edge), on a
noisy icosphere (328k triangles; 82k with --quick) and the bunny
(../shared/data/pmp/bunny.off, if present). meshlib (``pip install meshlib``) is a
benchmark-only dependency: without it its rows are skipped with a note."""

import sys
from pathlib import Path

import numpy as np

from ._harness import Group

_BUNNY = Path(__file__).resolve().parents[2] / "shared" / "data" / "pmp" / "bunny.off"


def _noisy_sphere(sub):
    import trimesh

    t = trimesh.creation.icosphere(sub)
    v = np.asarray(t.vertices, np.float64)
    v = v * (1.0 + 0.002 * np.random.default_rng(0).standard_normal(len(v)))[:, None]
    return v, np.asarray(t.faces, np.int64)


def _meshlib():
    """meshlib's modules (mrmeshpy, mrmeshnumpy), or None with a note when not installed."""
    try:
        import meshlib.mrmeshnumpy as mn
        import meshlib.mrmeshpy as mr
    except ImportError:
        print("bench_remesh: meshlib not installed (pip install meshlib): its rows are skipped",
              file=sys.stderr)
        return None
    return mr, mn


def groups(quick):
    import pymeshlab

    import meshkit as mk
    from meshkit.crossval import face_list_quality, hausdorff
    from meshkit.remesh import remesh_quality

    mk.remesh(mk.shapes.icosphere(2), iterations=1)
    ml = _meshlib()
    cases = [("noisy icosphere", _noisy_sphere(6 if quick else 7))]
    if _BUNNY.exists() and not quick:
        b = mk.read(_BUNNY)
        v, f = b.to_faces()
        cases.append(("bunny", (v, np.asarray(f, np.int64))))
    out = []
    for name, (v, f) in cases:
        mesh = mk.Mesh.from_faces(v, f)
        ev = mesh.edge_vertices()
        L = float(np.linalg.norm(v[ev[:, 0]] - v[ev[:, 1]], axis=1).mean())
        g = Group(f"remesh 10 it. {name} {len(f) // 1000}k tri")
        results = {}

        def run_mk():
            results["meshkit"] = mk.remesh(mesh, edge_length=L)

        def pml_setup():
            ms = pymeshlab.MeshSet()
            ms.add_mesh(pymeshlab.Mesh(v, f))
            return ms

        def run_pml(ms):
            ms.meshing_isotropic_explicit_remeshing(targetlen=pymeshlab.PureValue(L),
                                                    iterations=10)
            c = ms.current_mesh()
            results["pymeshlab"] = mk.Mesh.from_faces(c.vertex_matrix(), c.face_matrix(),
                                                      repair=True)

        def ml_setup():
            mr, mn = ml
            return mn.meshFromFacesVerts(np.ascontiguousarray(f, np.int32),
                                         np.ascontiguousarray(v, np.float32))

        def ml_run(relax):
            def run(m):
                mr, mn = ml
                s = mr.RemeshSettings()
                s.targetEdgeLen = L
                s.finalRelaxIters = relax
                s.packMesh = True       # a compact result, as meshkit's
                mr.remesh(m, s)
                results[f"ml{relax}"] = (mn.getNumpyVerts(m), mn.getNumpyFaces(m.topology))
            return run

        g.add("meshkit", run_mk, repeat=1)
        g.add("pymeshlab", run_pml, repeat=1, setup=pml_setup)
        if ml is not None:
            for relax, impl in ((0, "meshlib"), (10, "meshlib +10 relax")):
                g.add(impl, ml_run(relax), repeat=3, setup=ml_setup)
                ov, of = results.pop(f"ml{relax}")
                results[impl] = mk.Mesh.from_faces(np.asarray(ov, np.float64),
                                                   np.asarray(of, np.int64), repair=True)
        for row in g.rows:
            m = results[row.impl]
            feat = (np.asarray(m.edge_data["feature"]) > 0) if "feature" in m.edge_data else None
            q = remesh_quality(m, feat)
            ov, of = m.to_faces()
            _, hmean = hausdorff((v, f), (ov, np.asarray(of)), samples=50_000)
            fold = face_list_quality(ov, np.asarray(of))[3]
            row.note = (f"{m.n_faces // 1000}k tri  CV {q['edge_cv']:.3f}  valence-6 "
                        f"{100 * q['valence6']:5.1f}%  min angle {q['min_angle']:5.1f}  "
                        f"H mean {hmean:.1e}  folded {fold}")
        g.targets.append(("pymeshlab", 1.0))
        if ml is not None:
            g.targets.append(("meshlib +10 relax", 2.0))
        out.append(g)
    return out
