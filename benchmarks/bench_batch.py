"""Batch simplification to 10% of 200 meshes (jittered copies of five ../shared/data meshes):
a serial loop in one process, the process pool of ``meshkit.batch`` and a Dask LocalCluster
with as many workers as cores. States the pool's speed-up per worker (target >= 0.8) and the
Dask overhead per task."""

import os
import shutil
import tempfile
import time

import numpy as np

from ._harness import DATA, Group

SOURCES = ["keenan/spot_triangulated.obj", "cad/fandisk.obj", "boundary/camelhead.off",
           "bunny/bunny_closed_remeshed.obj", "boundary/hemisphere.obj"]


def make_inputs(folder, n, seed=0):
    """``n`` jittered binary-PLY copies of the SOURCES (0.1% of the diagonal, per vertex)."""
    import meshkit as mk

    rng = np.random.default_rng(seed)
    meshes = []
    for rel in SOURCES:
        p = DATA / rel
        if p.exists():
            meshes.append((p.stem, mk.read(p).to_faces()))
    if not meshes:
        raise SystemExit(f"benchmarks batch: none of {SOURCES} under {DATA}")
    faces = 0
    for i in range(n):
        stem, (v, f) = meshes[i % len(meshes)]
        diag = np.linalg.norm(np.ptp(v, axis=0))
        w = v + 1e-3 * diag * rng.standard_normal(v.shape)
        mk.write(mk.Mesh.from_faces(w, f), os.path.join(folder, f"{stem}_{i:03d}.ply"))
        faces += len(f)
    return faces


def groups(quick):
    import meshkit as mk
    from meshkit import batch

    n_files = 40 if quick else 200
    workers = os.cpu_count() or 1
    tmp = tempfile.mkdtemp(prefix="meshkit-bench-batch-")
    opts = {"ratio": 0.1, "samples": 0}
    try:
        src = os.path.join(tmp, "in")
        os.makedirs(src)
        faces = make_inputs(src, n_files)
        mk.simplify(mk.shapes.icosphere(2), ratio=0.5)          # this process: kernels loaded
        label = f"simplify 10% x {n_files} files ({faces / 1e6:.1f}M tri)"
        g = Group(label)
        times = {}

        def serial():
            batch.run(src, "simplify", out_dir=os.path.join(tmp, "serial"), options=opts,
                      workers=0, resume=False, progress=False)

        def pool():
            rep = batch.run(src, "simplify", out_dir=os.path.join(tmp, "pool"), options=opts,
                            workers=workers, resume=False, progress=False)
            assert rep.n_ok == n_files, rep.failed[:1]

        times["serial"] = g.add("meshkit", serial, repeat=1, note="serial loop, 1 process")
        times["pool"] = g.add(f"batch pool x{workers}", pool, repeat=1,
                              note="incl. worker start-up")
        try:
            import distributed
        except ImportError:
            distributed = None
        if distributed is not None:
            t0 = time.perf_counter()
            cluster = distributed.LocalCluster(n_workers=workers, threads_per_worker=1,
                                               processes=True, dashboard_address=None,
                                               silence_logs=40)
            start = time.perf_counter() - t0
            try:
                def dask():
                    rep = batch.run(src, "simplify", out_dir=os.path.join(tmp, "dask"),
                                    options=opts, scheduler=cluster.scheduler_address,
                                    resume=False, progress=False)
                    assert rep.n_ok == n_files, rep.failed[:1]

                times["dask"] = g.add(f"batch dask LocalCluster x{workers}", dask, repeat=1,
                                      note=f"cluster start-up {start:.1f} s not included")
                # the round trip of a task that does nothing, for the fixed cost per task
                client = distributed.Client(cluster)
                try:
                    client.gather(client.map(_noop, range(20), pure=False))
                    t0 = time.perf_counter()
                    client.gather(client.map(_noop, range(n_files, 2 * n_files), pure=False))
                    times["noop"] = (time.perf_counter() - t0) / n_files
                finally:
                    client.close()
            finally:
                cluster.close()
        speedup = times["serial"] / times["pool"]
        print(f"batch: {n_files} files, {faces:,} triangles, {workers} workers on "
              f"{os.cpu_count()} CPUs")
        print(f"  pool speed-up {speedup:.2f}x = {speedup / workers:.2f} per worker "
              f"(target >= 0.8 per worker) {'PASS' if speedup / workers >= 0.8 else 'MISS'}")
        if "dask" in times:
            over = (times["dask"] - times["pool"]) / n_files
            print(f"  Dask: {times['serial'] / times['dask']:.2f}x the serial loop; vs the pool "
                  f"{1e3 * over:+.1f} ms per task; a no-op task's round trip "
                  f"{1e3 * times['noop']:.1f} ms")
        print()
        return [g]
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def _noop(i):
    return i
