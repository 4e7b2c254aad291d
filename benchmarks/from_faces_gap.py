"""``python -m benchmarks.from_faces_gap [ROUNDS]``: why Mesh.from_faces is slower right after
trimesh(process=True) than after gc (benchmarks/bench_core.py's docstring has the answer).

For each allocator setting, a fresh process times from_faces on icosphere(8) (1.3M triangles)
in three states per round: after gc following another meshkit call, right after trimesh, and
after touching 200 MB (a cache flush); with wall and CPU seconds and the minor page faults of
the call (/proc/self/stat). Settings: the default; 4 kB pages only (prctl PR_SET_THP_DISABLE);
glibc's M_MMAP_THRESHOLD fixed at 1 MB (every large block a fresh mapping); blocks from the heap,
never trimmed (M_MMAP_THRESHOLD 1 GB, M_TRIM_THRESHOLD 1 TB). Linux and glibc only.
"""

import os
import statistics
import subprocess
import sys

from ._harness import ROOT

_CHILD = r"""
import ctypes, gc, json, sys, time
mode, rounds = sys.argv[1], int(sys.argv[2])
libc = ctypes.CDLL("libc.so.6")
if mode == "4 kB pages":
    libc.prctl(41, 1, 0, 0, 0)          # PR_SET_THP_DISABLE
elif mode == "fresh mappings":
    libc.mallopt(-3, 1 << 20)           # M_MMAP_THRESHOLD = 1 MB, fixed
elif mode == "heap, never trimmed":
    libc.mallopt(-3, 1 << 30)           # M_MMAP_THRESHOLD = 1 GB
    libc.mallopt(-1, 1 << 40)           # M_TRIM_THRESHOLD = 1 TB
import numpy as np, trimesh
import meshkit as mk
t = trimesh.creation.icosphere(8)
V = np.asarray(t.vertices, np.float64); F = np.asarray(t.faces, np.int64)
mkf = lambda: mk.Mesh.from_faces(V, F)
tmf = lambda: trimesh.Trimesh(V, F, process=True)
flush = np.zeros(200 << 20, np.uint8)
def faults():
    with open("/proc/self/stat") as fh:
        return int(fh.read().rsplit(")", 1)[1].split()[7])
def run(fn):
    gc.collect()
    f0, c0, t0 = faults(), time.thread_time(), time.perf_counter()
    r = fn()
    out = [time.perf_counter() - t0, time.thread_time() - c0, faults() - f0]
    del r
    return out
mkf(); tmf(); mkf()
res = {"after gc": [], "after trimesh": [], "after cache flush": []}
for _ in range(rounds):
    res["after gc"].append(run(mkf))
    run(tmf)
    res["after trimesh"].append(run(mkf))
    flush[::64] += 1
    res["after cache flush"].append(run(mkf))
print(json.dumps(res))
"""

MODES = ("default", "4 kB pages", "fresh mappings", "heap, never trimmed")


def main(rounds=7):
    import json

    print(f"Mesh.from_faces, icosphere(8) = 1.3M triangles, {rounds} rounds, medians "
          f"(load average {os.getloadavg()[0]:.2f})")
    print(f"{'allocator setting':22s} {'state':18s} {'wall s':>8} {'cpu s':>8} {'minor faults':>13}")
    for mode in MODES:
        out = subprocess.run([sys.executable, "-c", _CHILD, mode, str(rounds)], cwd=ROOT,
                             capture_output=True, text=True, check=True).stdout
        for state, runs in json.loads(out.strip().splitlines()[-1]).items():
            wall, cpu, flt = (statistics.median(r[i] for r in runs) for i in range(3))
            print(f"{mode:22s} {state:18s} {wall:8.4f} {cpu:8.4f} {flt:13.0f}")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 7)
