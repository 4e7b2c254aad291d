"""Construction and I/O: Mesh.from_faces vs trimesh and pymeshlab, mk.read vs trimesh.load,
import and first-call (numba) cost.

from_faces is timed two ways on the largest sphere. "after gc" (the harness's way): each
implementation repeated on its own, gc.collect() before every call. "alternating": meshkit and
trimesh(process=True) one after the other in one loop, gc.collect() before every call, so meshkit
always runs on the heap trimesh just freed; the target is on this one. The notes of its rows give
the median minor page faults per call (/proc/self/stat).

Why meshkit can be slower right after trimesh (``python -m benchmarks.from_faces_gap``: 1.3M
triangles, 7-11 rounds of each state, one fresh process per allocator setting): the gap comes
and goes between runs, and it is the backing of the temporaries by 2 MB transparent huge pages,
not the cache and not the number of page faults. In runs that showed it (0.137 s after gc,
0.157 s after trimesh; main's build 0.151 / 0.187 s), flushing 200 MB of cache before the call
changed nothing and the call made as many minor faults after trimesh as after gc; with the
process kept on 4 kB pages (prctl PR_SET_THP_DISABLE) both states take the same, slower time
(0.156 s; main 0.165 s), the size of the gap; pinning glibc's malloc (M_MMAP_THRESHOLD fixed, or
M_TRIM_THRESHOLD huge) also made the two states equal. So it depends on where glibc places the
large temporaries after trimesh's frees and on whether the kernel finds free huge pages at that
moment (a shared machine's memory fragmentation), and the kernels' random-access passes (edge
buckets, twin and halfedge scatter) pay the TLB misses of 4 kB pages (no hardware counters on
this machine to show them). Fewer fresh temporaries mean less exposure: later runs showed no
gap at all (0.131 / 0.130 s).
"""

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
        if sub == 8:
            groups.append(alternating_group(V, F, rounds=7))
    return groups


def _minor_faults():
    try:
        with open("/proc/self/stat") as fh:
            return int(fh.read().rsplit(")", 1)[1].split()[7])
    except (OSError, IndexError, ValueError):
        return -1


def alternating_group(V, F, rounds=7):
    """meshkit and trimesh(process=True) timed one after the other in one loop (see the module
    docstring): median seconds, peak memory of the first round in this process, median minor
    page faults per call."""
    import gc
    import statistics
    import time

    import trimesh

    import meshkit as mk

    from ._harness import Row, peak_since_reset_mb, reset_peak_memory

    impls = {"meshkit": lambda: mk.Mesh.from_faces(V, F),
             "trimesh(process=True)": lambda: trimesh.Trimesh(V, F, process=True)}
    times = {k: [] for k in impls}
    faults = {k: [] for k in impls}
    peak = {}
    for r in range(rounds + 1):          # round 0 is the warm-up
        for name, fn in impls.items():
            gc.collect()
            before = reset_peak_memory() if r == 1 else float("nan")
            f0 = _minor_faults()
            t0 = time.perf_counter()
            result = fn()
            dt = time.perf_counter() - t0
            f1 = _minor_faults()
            if r == 1:
                peak[name] = peak_since_reset_mb(before)
            del result
            if r:
                times[name].append(dt)
                faults[name].append(f1 - f0)
    g = Group(f"from_faces {len(F) // 1000}k tri, alternating with trimesh")
    for name in impls:
        g.rows.append(Row(g.case, name, statistics.median(times[name]), peak[name],
                          f"{statistics.median(faults[name]):.0f} minor faults/call"))
    g.targets.append(("trimesh(process=True)", 0.4))
    return g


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
