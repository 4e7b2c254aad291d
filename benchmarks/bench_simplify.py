"""Simplification to 10% side by side: meshkit, fast-simplification, meshlib's decimateMesh
(when the ``meshlib`` package is installed) and pymeshlab's quadric edge collapse on icospheres
of 328k and 1.3M triangles (plain, and with 0.2% radial noise)."""

import numpy as np

from ._harness import Group, Row


def _meshlib():
    """meshlib's (mrmeshpy, mrmeshnumpy) modules, or None when it is not installed (it is a
    benchmark-only dependency: ``pip install meshlib``)."""
    try:
        import meshlib.mrmeshnumpy as mn
        import meshlib.mrmeshpy as mm
    except ImportError:
        return None
    return mm, mn


def _meshlib_decimate(mm, mn, v, f, target):
    """meshlib's decimateMesh down to ``target`` faces (its default settings otherwise, so
    with its parallel subdivision into parts; no error bound), vertices and faces back as
    arrays (conversions included, as for the other anchors)."""
    m = mn.meshFromFacesVerts(np.ascontiguousarray(f, np.int32), np.ascontiguousarray(v))
    s = mm.DecimateSettings()
    s.maxError = float("inf")
    s.packMesh = True
    s.maxDeletedFaces = m.topology.numValidFaces() - target
    mm.decimateMesh(m, s)
    return mn.getNumpyVerts(m), mn.getNumpyFaces(m.topology)


def _sphere(sub, noise):
    import trimesh

    t = trimesh.creation.icosphere(sub)
    v = np.asarray(t.vertices, np.float64)
    if noise:
        rng = np.random.default_rng(0)
        v = v * (1.0 + noise * rng.standard_normal(len(v)))[:, None]
    return v, np.asarray(t.faces, np.int64)


def groups(quick):
    import fast_simplification
    import pymeshlab

    import meshkit as mk
    from meshkit.crossval import face_list_quality, hausdorff

    mk.simplify(mk.shapes.icosphere(2), ratio=0.5)
    ml = _meshlib()
    cases = [(6, 0.0), (6, 0.002)] if quick else [(7, 0.0), (7, 0.002), (8, 0.0), (8, 0.002)]
    groups = []
    for sub, noise in cases:
        v, f = _sphere(sub, noise)
        target = len(f) // 10
        mesh = mk.Mesh.from_faces(v, f)
        label = f"simplify 10% {len(f) // 1000}k tri" + (" noisy" if noise else "")
        g = Group(label)
        # medians of three for meshkit and fast-simplification at every size (a single run
        # of each drifted by 10-15% on this shared machine); pymeshlab once (~20 s at 1.3M)
        rep = 3
        outputs = {}

        def run_mk():
            outputs["meshkit"] = mk.simplify(mesh, target_faces=target).to_faces()

        def run_fs():
            outputs["fast-simplification"] = fast_simplification.simplify(
                v, f, target_reduction=0.9)

        def run_pml(ms):
            ms.meshing_decimation_quadric_edge_collapse(targetfacenum=target)
            c = ms.current_mesh()
            outputs["pymeshlab"] = (c.vertex_matrix(), c.face_matrix())

        def pml_setup():
            ms = pymeshlab.MeshSet()
            ms.add_mesh(pymeshlab.Mesh(v, f))
            return ms

        g.add("meshkit", run_mk, repeat=rep)
        g.add("fast-simplification", run_fs, repeat=rep)
        if ml is not None:
            def run_ml():
                outputs["meshlib decimateMesh"] = _meshlib_decimate(*ml, v, f, target)

            g.add("meshlib decimateMesh", run_ml, repeat=rep)
        g.add("pymeshlab", run_pml, repeat=1, setup=pml_setup)
        for row in g.rows:
            ov, of = outputs[row.impl]
            hmax, hmean = hausdorff((v, f), (ov, np.asarray(of)), samples=50_000)
            min_ang, sliv, nm, fold = face_list_quality(ov, np.asarray(of))
            row.note = (f"H mean {hmean:.2e}  min angle {min_ang:5.2f}  <10 deg "
                        f"{100 * sliv:5.2f}%  non-manifold {nm}  folded {fold}")
        if ml is None:
            g.rows.append(Row(g.case, "meshlib decimateMesh", float("nan"),
                              note="skipped: meshlib not installed (pip install meshlib)"))
        # issue #21: at most fast-simplification's time on the noisy spheres, 0.9x on the clean
        g.targets += [("fast-simplification", 1.0 if noise else 0.9), ("pymeshlab", 0.15)]
        groups.append(g)
    return groups + cold_start_groups(quick)


_COLD = """
import time
import meshkit
m = meshkit.shapes.icosphere(2)
t0 = time.perf_counter()
meshkit.simplify(m, ratio=0.5)
print(time.perf_counter() - t0)
"""


def cold_start_groups(quick):
    """First simplify call of a process: kernels loaded from numba's on-disk cache, and
    compiled into an empty cache (what the very first run on a machine costs)."""
    import os
    import subprocess
    import sys
    import tempfile

    def run(env):
        return float(subprocess.run([sys.executable, "-c", _COLD], capture_output=True,
                                    text=True, env=env, check=True).stdout.split()[-1])

    env = dict(os.environ)
    run(env)
    cached = [run(env) for _ in range(3)]
    g = Group("first simplify call (icosphere(2))")
    g.rows.append(Row(g.case, "cached kernels", float(np.median(cached))))
    if not quick:
        with tempfile.TemporaryDirectory() as d:
            g.rows.append(Row(g.case, "compiling", run(dict(env, NUMBA_CACHE_DIR=d))))
    return [g]
