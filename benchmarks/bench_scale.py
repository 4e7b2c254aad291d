"""``python -m benchmarks --scale``: read -> simplify to 1% -> write of generated noisy tori of
1M, 4M and 10M triangles (binary PLY), each size in a fresh process: time and peak memory per
input triangle of every stage (read = parse + build, build alone, simplify, Loop subdivision
at 1M and 4M, write of the full mesh), the whole pipeline's peak, and the 10M/1M time ratio.
Targets: simplify <= 400 bytes per input triangle, 10M/1M time ratio <= 12."""

import gc
import json
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

from ._harness import ROOT, _status

SIZES = {"1M": (1000, 500), "4M": (2000, 1000), "10M": (3163, 1581)}   # torus grid n x m
QUICK_SIZES = {"250k": (500, 250), "1M": (1000, 500)}


def noisy_torus(n, m, noise=0.002, seed=0):
    """(vertices (n*m, 3) float64, triangles (2*n*m, 3) int32) of a closed torus grid with
    radial noise (a fraction of the tube radius)."""
    rng = np.random.default_rng(seed)
    u = np.repeat(np.linspace(0, 2 * np.pi, n, endpoint=False), m)
    w = np.tile(np.linspace(0, 2 * np.pi, m, endpoint=False), n)
    r = 0.3 * (1 + noise * rng.standard_normal(n * m))
    v = np.column_stack([(1 + r * np.cos(w)) * np.cos(u), (1 + r * np.cos(w)) * np.sin(u),
                         r * np.sin(w)])
    i, j = np.divmod(np.arange(n * m, dtype=np.int64), m)
    a = i * m + j
    b = ((i + 1) % n) * m + j
    c = ((i + 1) % n) * m + (j + 1) % m
    d = i * m + (j + 1) % m
    f = np.concatenate([np.column_stack([a, b, c]), np.column_stack([a, c, d])])
    return v, f.astype(np.int32)


def write_ply(path, v, f):
    """Binary PLY (double x/y/z, uchar-counted int lists) written with numpy directly, so
    making a 10M-triangle input costs no more than its arrays."""
    head = (f"ply\nformat binary_little_endian 1.0\nelement vertex {len(v)}\n"
            f"property double x\nproperty double y\nproperty double z\n"
            f"element face {len(f)}\nproperty list uchar int vertex_indices\nend_header\n")
    rec = np.empty(len(f), dtype=[("n", "u1"), ("i", "<i4", (3,))])
    rec["n"] = 3
    rec["i"] = f
    with open(path, "wb") as fh:
        fh.write(head.encode())
        fh.write(np.ascontiguousarray(v, "<f8").tobytes())
        fh.write(rec.tobytes())


class _Meter:
    """Time and peak resident memory above the level at the start, per stage (VmHWM reset)."""

    def __init__(self):
        self.stages = {}

    def __call__(self, name, fn):
        gc.collect()
        with open("/proc/self/clear_refs", "w") as fh:
            fh.write("5")
        before = _status("VmRSS")
        t0 = time.perf_counter()
        out = fn()
        seconds = time.perf_counter() - t0
        self.stages[name] = {"seconds": seconds, "peak_mb": _status("VmHWM") - before,
                             "high_water_mb": _status("VmHWM")}
        return out


def mesh_bytes(mesh):
    """Bytes of a Mesh's arrays: connectivity, tombstones and every attribute table."""
    total = sum(a.nbytes for a in vars(mesh).values() if isinstance(a, np.ndarray))
    for kind in ("vertex", "edge", "face", "corner"):
        total += sum(a.nbytes for a in getattr(mesh, f"{kind}_data").values())
    return total


def probe(path, n_tri, subdivide):
    """In a fresh process: every stage on the file at ``path``; prints JSON."""
    import meshkit as mk

    small = mk.shapes.icosphere(2)               # load kernels, warm imports
    mk.simplify(small, ratio=0.5)
    mk.subdivide(small, "loop", 1)
    mk.write(small, path + ".warm.ply")
    mk.read(path + ".warm.ply")
    os.unlink(path + ".warm.ply")
    gc.collect()
    base = _status("VmRSS")
    meter = _Meter()
    out_path = path + ".out.ply"
    mesh = meter("read", lambda: mk.read(path))
    arrays = mesh_bytes(mesh) / 2**20
    out = meter("simplify", lambda: mk.simplify(mesh, ratio=0.01))
    meter("write", lambda: mk.write(out, out_path))
    os.unlink(out_path)
    pipeline_peak = max(meter.stages[k]["high_water_mb"] for k in ("read", "simplify", "write"))
    del out
    full_path = path + ".full.ply"
    meter("write_full", lambda: mk.write(mesh, full_path))
    os.unlink(full_path)
    v, f = mesh.to_faces()
    if subdivide:
        sub = meter("subdivide", lambda: mk.subdivide(mesh, "loop", 1))
        del sub
    del mesh
    gc.collect()
    meter("build", lambda: mk.Mesh.from_faces(v, f))
    res = {"n_tri": n_tri, "stages": meter.stages, "mesh_mb": arrays,
           "base_mb": base, "pipeline_peak_mb": pipeline_peak - base}
    print(json.dumps(res))


def _probe_env():
    # a fixed mmap threshold: glibc then maps every large array on its own and unmaps it on
    # free, so the resident set drops after a stage and the next stage's peak is its own
    # (by default the threshold grows after large frees and freed arrays stay in the heap)
    env = dict(os.environ)
    env["MALLOC_MMAP_THRESHOLD_"] = str(1 << 17)
    return env


def main(quick=False):
    sizes = QUICK_SIZES if quick else SIZES
    tmp = tempfile.mkdtemp(prefix="meshkit-scale-")
    rows = []
    print("scale: read -> simplify to 1% -> write, noisy torus, binary PLY; each size in a "
          "fresh process; peak = resident memory above the level before the stage")
    for label, (n, m) in sizes.items():
        v, f = noisy_torus(n, m)
        path = os.path.join(tmp, f"torus_{label}.ply")
        write_ply(path, v, f)
        n_tri = len(f)
        del v, f
        sub = n_tri <= 4_200_000
        r = subprocess.run([sys.executable, "-m", "benchmarks.bench_scale", "_probe", path,
                            str(n_tri), "1" if sub else "0"], capture_output=True, text=True,
                           cwd=ROOT, env=_probe_env())
        os.unlink(path)
        try:
            res = json.loads(r.stdout.strip().splitlines()[-1])
        except (ValueError, IndexError):
            print(f"  {label}: probe failed:\n{r.stderr[-2000:]}")
            continue
        rows.append((label, res))
        st = res["stages"]
        pipe = st["read"]["seconds"] + st["simplify"]["seconds"] + st["write"]["seconds"]
        print(f"\n{label} ({n_tri:,} triangles): mesh arrays {res['mesh_mb']:.0f} MB = "
              f"{1e6 * res['mesh_mb'] / n_tri:.0f} B/tri; read->simplify->write {pipe:.1f} s, "
              f"peak {res['pipeline_peak_mb']:.0f} MB = "
              f"{1e6 * res['pipeline_peak_mb'] / n_tri:.0f} B/tri")
        print(f"  {'stage':12} {'seconds':>9} {'peak MB':>9} {'B/input tri':>12}")
        for name in ("read", "build", "simplify", "write", "write_full", "subdivide"):
            if name in st:
                s = st[name]
                print(f"  {name:12} {s['seconds']:9.2f} {s['peak_mb']:9.0f} "
                      f"{1e6 * s['peak_mb'] / n_tri:12.0f}")
        sys.stdout.flush()
    print()
    if rows:
        print("targets:")
        for label, res in rows:
            b = 1e6 * res["stages"]["simplify"]["peak_mb"] / res["n_tri"]
            print(f"  simplify peak {label}: {b:.0f} B/tri above the loaded mesh (target <= "
                  f"400) {'PASS' if b <= 400 else 'MISS'}")
        first, last = rows[0][1], rows[-1][1]

        def pipe(res):
            return sum(res["stages"][k]["seconds"] for k in ("read", "simplify", "write"))
        ratio = pipe(last) / pipe(first)
        size_ratio = last["n_tri"] / first["n_tri"]
        print(f"  time {rows[-1][0]}/{rows[0][0]}: {ratio:.2f} for {size_ratio:.1f}x the "
              f"triangles (target <= {1.2 * size_ratio:.0f}) "
              f"{'PASS' if ratio <= 1.2 * size_ratio else 'MISS'}")
    os.rmdir(tmp)
    return 0


if __name__ == "__main__":
    if sys.argv[1] == "_probe":
        probe(sys.argv[2], int(sys.argv[3]), sys.argv[4] == "1")
