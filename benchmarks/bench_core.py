"""Construction and I/O: Mesh.from_faces vs trimesh and pymeshlab, mk.read vs trimesh.load,
import and first-call (numba) cost."""

import os
import subprocess
import sys
import tempfile

import numpy as np

from ._harness import DATA, Group


def _icosphere_arrays(subdivisions):
    import trimesh

    t = trimesh.creation.icosphere(subdivisions)
    return np.asarray(t.vertices, np.float64), np.asarray(t.faces, np.int64)


def from_faces_groups(quick):
    import pymeshlab
    import trimesh

    import meshkit as mk

    mk.shapes.icosphere(1)  # load the kernels
    groups = []
    for sub in ((5, 7) if quick else (5, 7, 8)):
        V, F = _icosphere_arrays(sub)
        g = Group(f"from_faces {len(F) // 1000}k tri")
        rep = 3 if sub >= 8 else 5
        probe = lambda impl: (__name__, "probe_from_faces", (impl, sub))  # noqa: E731
        g.add("meshkit", lambda: mk.Mesh.from_faces(V, F), repeat=rep, memory=probe("meshkit"))
        g.add("trimesh(process=True)", lambda: trimesh.Trimesh(V, F, process=True), repeat=rep,
              memory=probe("trimesh"))
        g.add("pymeshlab.Mesh", lambda: pymeshlab.Mesh(V, F), repeat=rep,
              memory=probe("pymeshlab"))
        if sub == 8:
            g.targets.append(("trimesh(process=True)", 0.5))
        groups.append(g)
    return groups


def probe_from_faces(impl, sub):
    V0, F0 = _icosphere_arrays(1)
    V, F = _icosphere_arrays(sub)
    if impl == "meshkit":
        import meshkit as mk

        make = mk.Mesh.from_faces
    elif impl == "trimesh":
        import trimesh

        def make(v, f):
            return trimesh.Trimesh(v, f, process=True)
    else:
        import pymeshlab

        make = pymeshlab.Mesh
    make(V0, F0)
    return lambda: make(V, F)


def read_groups(quick):
    import trimesh

    import meshkit as mk

    groups = []
    for rel in ("pmp/bunny.off", "scans/nefertiti.obj"):
        p = DATA / rel
        if not p.exists():
            continue
        g = Group(f"read {rel}")
        g.add("meshkit", lambda: mk.read(p), repeat=3)
        g.add("trimesh.load(process=False)", lambda: trimesh.load(p, process=False), repeat=3)
        groups.append(g)
    return groups


_COLD = r"""
import time
t0 = time.perf_counter()
import meshkit
t1 = time.perf_counter()
m = meshkit.shapes.icosphere(2)
m.validate(); m.topology()
t2 = time.perf_counter()
print(t1 - t0, t2 - t1)
"""


def cold_start_groups(quick):
    """Import time and first call (numba kernels loaded from the on-disk cache, or compiled
    from nothing into an empty cache)."""
    def run(env):
        out = subprocess.run([sys.executable, "-c", _COLD], capture_output=True, text=True,
                             env=env, check=True).stdout.split()
        return float(out[0]), float(out[1])

    env = dict(os.environ)
    run(env)  # make sure the cache is populated
    imports, firsts = zip(*[run(env) for _ in range(3)])
    with tempfile.TemporaryDirectory() as d:
        env_cold = dict(env, NUMBA_CACHE_DIR=d)
        _, compile_first = run(env_cold)
    g = Group("start-up (icosphere + validate + topology)")
    from ._harness import Row

    g.rows.append(Row(g.case, "import meshkit", float(np.median(imports))))
    g.rows.append(Row(g.case, "first call, cached kernels", float(np.median(firsts))))
    g.rows.append(Row(g.case, "first call, compiling", compile_first))
    return [g]


def groups(quick):
    return from_faces_groups(quick) + read_groups(quick) + cold_start_groups(quick)
