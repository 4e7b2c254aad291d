"""meshkit.batch: manifests, failures that do not stop the batch, resume, time limits, and the
same outputs on the process pool, serially and on a Dask LocalCluster (also when a worker is
killed mid-batch)."""

import hashlib
import json
import os
import shutil
import signal

import numpy as np
import pytest

import meshkit as mk
from meshkit import batch, shapes
from meshkit.errors import InvalidInputError

from .conftest import BUNDLED

GOOD = ["bumpy_torus.obj", "grid_open.obj", "sphere_uv.obj", "sub/torus.off",
        "sub/deeper/ball.ply"]
MALFORMED = "sub/broken.obj"
NON_MANIFOLD = "fin.off"      # three triangles on one edge


def _write_text(path, text):
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text)


@pytest.fixture
def mixed(tmp_path):
    """A folder of good meshes (three formats, nested), a malformed OBJ, a non-manifold OFF,
    and a file of another kind that a folder search must ignore."""
    src = tmp_path / "in"
    (src / "sub" / "deeper").mkdir(parents=True)
    for name in ("bumpy_torus.obj", "grid_open.obj", "sphere_uv.obj"):
        shutil.copy(BUNDLED / name, src / name)
    mk.write(shapes.torus(24, 12), src / "sub" / "torus.off")
    mk.write(shapes.icosphere(3), src / "sub" / "deeper" / "ball.ply")
    _write_text(src / MALFORMED, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n")
    _write_text(src / NON_MANIFOLD, "OFF\n5 3 0\n0 0 0\n1 0 0\n0 1 0\n0 -1 0\n0 0 1\n"
                                    "3 0 1 2\n3 1 0 3\n3 0 1 4\n")
    _write_text(src / "notes.txt", "not a mesh\n")
    return src


def _manifest(path):
    with open(path) as fh:
        return [json.loads(line) for line in fh]


def _by_name(records, root):
    return {os.path.relpath(r["input"], root): r for r in records}


def _digest(path):
    return hashlib.sha256(open(path, "rb").read()).hexdigest()


def _digests(root):
    return {os.path.relpath(os.path.join(d, f), root): _digest(os.path.join(d, f))
            for d, _, files in os.walk(root) for f in files if not f.endswith(".jsonl")}


def test_mixed_folder_manifest(mixed, tmp_path):
    out = tmp_path / "out"
    rep = batch.run([mixed], "simplify", out_dir=out, options={"ratio": 0.5}, workers=2,
                    progress=False)
    assert (rep.n_ok, rep.n_failed, rep.n_skipped) == (5, 2, 0) and not rep.all_ok
    recs = _by_name(rep.records, mixed)
    assert sorted(recs) == sorted(GOOD + [MALFORMED, NON_MANIFOLD])   # notes.txt ignored
    lines = _manifest(out / "manifest.jsonl")
    assert sorted(_by_name(lines, mixed)) == sorted(recs) and len(lines) == 7
    assert all(list(r) == list(batch.MANIFEST_FIELDS) for r in lines)

    bad = recs[MALFORMED]
    assert bad["status"] == "error" and bad["error_type"] == "MeshIOError"
    assert "broken.obj" in bad["error"] and bad["faces_out"] is None
    fin = recs[NON_MANIFOLD]
    assert fin["status"] == "error" and fin["error_type"] == "NonManifoldError"
    assert "shared by 3 faces" in fin["error"] and "repair" in fin["error"]
    assert not (out / MALFORMED).exists() and not (out / NON_MANIFOLD).exists()

    for name in GOOD:
        r = recs[name]
        assert r["status"] == "ok" and r["error"] is None, r
        got = mk.read(r["output"])              # a complete, valid mesh mirrored under out/
        assert r["output"] == str(out / name)
        got.validate()
        src = mk.read(mixed / name)
        assert r["faces_in"] == src.n_faces and r["faces_out"] == got.n_faces
        assert got.n_faces <= 0.5 * src.triangulate().n_faces + 2
        assert 0 < r["hausdorff_mean"] <= r["hausdorff_max"] < 0.1
        assert r["seconds"] > 0
    # nothing half-written anywhere
    assert not [f for _, _, fs in os.walk(out) for f in fs if f.endswith(".tmp")]


def test_resume_redoes_only_what_is_missing(mixed, tmp_path):
    out = tmp_path / "out"
    opts = {"ratio": 0.5, "samples": 0}
    batch.run([mixed], "simplify", out_dir=out, options=opts, workers=2, progress=False)
    before = {n: os.stat(out / n).st_mtime_ns for n in GOOD}
    os.remove(out / "sub" / "torus.off")
    stale = out / "sub" / ".torus.off.x1y2z3.tmp"        # what a killed write leaves behind
    stale.write_text("partial")
    rep = batch.run([mixed], "simplify", out_dir=out, options=opts, workers=2, progress=False)
    recs = _by_name(rep.records, mixed)
    assert recs["sub/torus.off"]["status"] == "ok"          # output missing: redone
    assert not stale.exists()
    assert recs[MALFORMED]["status"] == recs[NON_MANIFOLD]["status"] == "error"  # retried
    for name in set(GOOD) - {"sub/torus.off"}:
        assert recs[name]["status"] == "skipped"
        assert recs[name]["faces_out"] == mk.read(out / name).n_faces
        assert os.stat(out / name).st_mtime_ns == before[name]    # not rewritten
    assert len(_manifest(out / "manifest.jsonl")) == 14
    # other options are another job: nothing is skipped; resume=False redoes everything
    rep = batch.run([mixed], "simplify", out_dir=out, options={"ratio": 0.25, "samples": 0},
                    workers=0, progress=False)
    assert rep.n_skipped == 0 and rep.n_ok == 5
    rep = batch.run([mixed], "simplify", out_dir=out, options={"ratio": 0.25, "samples": 0},
                    workers=0, progress=False, resume=False)
    assert rep.n_skipped == 0 and rep.n_ok == 5


def test_timeout_kills_the_file_and_the_batch_goes_on(tmp_path):
    src = tmp_path / "in"
    src.mkdir()
    mk.write(shapes.icosphere(5), src / "big.obj")           # 20,480 faces, 200 iterations
    mk.write(shapes.icosphere(1), src / "small.obj")
    out = tmp_path / "out"
    rep = batch.run([src], "remesh", out_dir=out, options={"iterations": 200}, workers=1,
                    timeout=0.5, progress=False)
    recs = _by_name(rep.records, src)
    assert recs["big.obj"]["status"] == "error" and recs["big.obj"]["error_type"] == "Timeout"
    assert 0.5 <= recs["big.obj"]["seconds"] < 5
    assert recs["small.obj"]["status"] == "ok"                 # on a replacement worker
    assert sorted(os.listdir(out)) == ["manifest.jsonl", "small.obj"]


def test_serial_and_pool_and_formats(mixed, tmp_path):
    good = [mixed / n for n in GOOD]
    a = batch.run(good, "subdivide", out_dir=tmp_path / "a", workers=0, progress=False,
                  options={"scheme": "loop", "triangulate": True, "format": "ply"})
    b = batch.run(good, "subdivide", out_dir=tmp_path / "b", workers=2, progress=False,
                  options={"scheme": "loop", "triangulate": True, "format": "ply"})
    assert a.n_ok == b.n_ok == 5
    # files given by name keep their names, in the chosen format
    assert sorted(_digests(tmp_path / "a")) == sorted(os.path.splitext(os.path.basename(n))[0]
                                                      + ".ply" for n in GOOD)
    assert _digests(tmp_path / "a") == _digests(tmp_path / "b")
    for r in a.records:                           # Loop: 4 triangles per triangle
        tris = mk.read(r["input"]).triangulate().n_faces
        assert r["faces_out"] == 4 * tris == mk.read(r["output"]).n_faces


def test_info_reports(mixed, tmp_path):
    rep = batch.run([str(mixed / "**" / "*.o*")], "info", out_dir=tmp_path / "r", workers=1,
                    progress=False)
    recs = _by_name(rep.records, mixed)
    assert sorted(recs) == ["bumpy_torus.obj", "fin.off", "grid_open.obj", "sphere_uv.obj",
                            "sub/broken.obj", "sub/torus.off"]
    info = json.loads((tmp_path / "r" / "sub" / "torus.json").read_text())
    t = shapes.torus(24, 12)
    assert info["faces"] == t.n_faces and info["genus"] == 1 and info["closed"]
    grid = json.loads((tmp_path / "r" / "grid_open.json").read_text())
    assert grid["boundary_loops"] == 1 and grid["genus"] == 0


def test_discover_and_bad_arguments(mixed, tmp_path):
    inside = mixed / "out"
    batch.run([mixed / "grid_open.obj"], "simplify", out_dir=inside, workers=0,
              options={"ratio": 0.5, "samples": 0}, progress=False)
    found = {os.path.relpath(p, mixed): rel for p, rel in batch.discover(mixed, exclude=inside)}
    assert "out/grid_open.obj" not in found and found["sub/deeper/ball.ply"] == \
        os.path.join("sub", "deeper", "ball.ply")
    assert len(batch.discover([mixed, mixed / "fin.off"], exclude=inside)) == 7  # no duplicates
    with pytest.raises(InvalidInputError, match="no file matches"):
        batch.discover(str(mixed / "*.nothing"))
    with pytest.raises(InvalidInputError, match="unknown option"):
        batch.run(mixed, "simplify", out_dir=tmp_path / "x", options={"ratoi": 0.5})
    with pytest.raises(InvalidInputError, match="give target_faces, ratio or max_error"):
        batch.run(mixed, "simplify", out_dir=tmp_path / "x")
    with pytest.raises(InvalidInputError, match="unknown operation"):
        batch.run(mixed, "smooth", out_dir=tmp_path / "x")
    # option values: the operation's own validator, before any file runs
    for op, opts, msg in [("simplify", {"ratio": 5}, r"ratio must lie in \(0, 1\]"),
                          ("simplify", {"ratio": 0.5, "min_quality": 2}, "min_quality"),
                          ("simplify", {"ratio": 0.5, "samples": -1}, "samples"),
                          ("remesh", {"iterations": -1}, "iterations"),
                          ("remesh", {"edge_length": 0}, "edge_length"),
                          ("subdivide", {"levels": -1}, "levels"),
                          ("subdivide", {"scheme": "catmull-clark", "weights": "warren"},
                           "weights")]:
        with pytest.raises(InvalidInputError, match=msg):
            batch.run(mixed, op, out_dir=tmp_path / "x", options=opts, workers=0)
        assert not (tmp_path / "x").exists()
    a, b = tmp_path / "a", tmp_path / "b"
    a.mkdir(), b.mkdir()
    shutil.copy(BUNDLED / "grid_open.obj", a / "g.obj")
    mk.write(mk.read(BUNDLED / "grid_open.obj"), a / "g.ply")
    with pytest.raises(InvalidInputError, match="would both be written"):
        batch.run([a], "simplify", out_dir=b, options={"ratio": 0.5, "format": "obj"})
    assert not os.listdir(b)


def test_fsspec_urls(tmp_path):
    fsspec = pytest.importorskip("fsspec")
    fs = fsspec.filesystem("memory")
    fs.pipe("/meshkit-batch-test/in/a/grid.obj", (BUNDLED / "grid_open.obj").read_bytes())
    try:
        rep = batch.run("memory://meshkit-batch-test/in", "subdivide",
                        out_dir="memory://meshkit-batch-test/out", workers=0, progress=False,
                        manifest=tmp_path / "m.jsonl")
        assert rep.n_ok == 1, rep.records
        assert rep.records[0]["output"] == "memory://meshkit-batch-test/out/a/grid.obj"
        local = tmp_path / "grid.obj"
        local.write_bytes(fs.cat("/meshkit-batch-test/out/a/grid.obj"))
        assert mk.read(local).n_faces == 4 * mk.read(BUNDLED / "grid_open.obj").n_faces  # quads
        assert not fs.exists("/meshkit-batch-test/out/a/grid.obj.part")
    finally:
        fs.rm("/meshkit-batch-test", recursive=True)


# ---------------------------------------------------------------------------------------------
# Dask


def _jittered_spheres(folder, n, seed=0):
    rng = np.random.default_rng(seed)
    base = shapes.icosphere(4)                     # 5,120 faces
    v, f = base.to_faces()
    for i in range(n):
        w = v * (1 + 0.05 * rng.standard_normal((len(v), 1)))
        mk.write(mk.Mesh.from_faces(w, f), folder / f"s{i:02d}.ply")


@pytest.fixture(scope="module")
def cluster():
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None, silence_logs=40) as c:
        yield c


def test_dask_local_cluster_same_outputs_as_pool(mixed, tmp_path):
    pytest.importorskip("distributed")
    opts = {"ratio": 0.3, "samples": 1000}
    pool = batch.run([mixed], "simplify", out_dir=tmp_path / "pool", options=opts, workers=2,
                     progress=False)
    dask = batch.run([mixed], "simplify", out_dir=tmp_path / "dask", options=opts, workers=2,
                     scheduler="local", progress=False, timeout=60)
    assert dask.n_ok == pool.n_ok == 5 and dask.n_failed == 2
    assert _digests(tmp_path / "pool") == _digests(tmp_path / "dask")
    strip = [("input", "status", "error_type", "error", "faces_in", "faces_out",
              "hausdorff_max")]

    def key(rep):
        return sorted(tuple(r[k] for k in strip[0]) for r in rep.records)
    assert key(pool) == key(dask)


def test_dask_worker_killed_mid_batch(cluster, tmp_path):
    distributed = pytest.importorskip("distributed")
    src = tmp_path / "in"
    src.mkdir()
    _jittered_spheres(src, 12)
    opts = {"ratio": 0.1, "samples": 0}
    ref = batch.run([src], "simplify", out_dir=tmp_path / "pool", options=opts, workers=2,
                    progress=False)
    client = distributed.Client(cluster)
    pids = client.run(os.getpid)                   # worker address -> pid
    killed = {}

    def kill_one(record):
        if killed:
            return
        processing = client.processing()
        busiest = max(pids, key=lambda a: len(processing.get(a, ())))
        killed["tasks"] = len(processing.get(busiest, ()))
        os.kill(pids[busiest], signal.SIGKILL)

    try:
        rep = batch.run([src], "simplify", out_dir=tmp_path / "dask", options=opts,
                        scheduler=cluster.scheduler_address, progress=False,
                        on_record=kill_one)
    finally:
        client.close()
    assert killed["tasks"] >= 1                    # the kill hit a worker that had work
    lines = _manifest(tmp_path / "dask" / "manifest.jsonl")
    assert sorted(r["input"] for r in lines) == sorted(str(p) for p in src.iterdir())
    assert all(r["status"] == "ok" for r in lines), lines
    assert _digests(tmp_path / "dask") == _digests(tmp_path / "pool") and ref.n_ok == 12


def test_dask_time_limit(cluster, tmp_path):
    src = tmp_path / "in"
    src.mkdir()
    mk.write(shapes.icosphere(5), src / "big.obj")
    mk.write(shapes.icosphere(1), src / "small.obj")
    rep = batch.run([src], "remesh", out_dir=tmp_path / "out", options={"iterations": 200},
                    scheduler=cluster.scheduler_address, timeout=0.5, progress=False)
    recs = _by_name(rep.records, src)
    assert recs["big.obj"]["error_type"] == "Timeout" and recs["small.obj"]["status"] == "ok"
    assert not (tmp_path / "out" / "big.obj").exists()


def test_dask_missing_is_a_clear_error(tmp_path, monkeypatch):
    import sys

    monkeypatch.setitem(sys.modules, "distributed", None)       # import fails
    with pytest.raises(mk.MeshkitError, match=r'pip install "meshkit\[dask\]"'):
        batch.run([BUNDLED / "grid_open.obj"], "info", out_dir=tmp_path, scheduler="local",
                  progress=False)


def _strict_json(text):
    def refuse(name):
        raise AssertionError(f"invalid JSON constant {name}")
    return json.loads(text, parse_constant=refuse)


@pytest.mark.parametrize("scale", [1e200, 1e-200])
def test_info_report_extreme_scale_same_schema_as_meshkit_info(tmp_path, scale):
    """batch info writes the `meshkit info --json` report (same schema), strict JSON, with
    lengths rescaled exactly at 1e200 and 1e-200 (no Infinity/NaN, no zeros)."""
    from .cli.test_info_convert import run_cli

    src = tmp_path / "in"
    src.mkdir()
    m = mk.read(BUNDLED / "grid_open.obj")
    ref = mk.read(BUNDLED / "grid_open.obj")
    m.positions = m.positions * scale
    mk.write(m, src / "g.ply")
    rep = batch.run([src / "g.ply"], "info", out_dir=tmp_path / "r", workers=0, progress=False)
    assert rep.all_ok, rep.failed
    got = _strict_json((tmp_path / "r" / "g.json").read_text())
    cli = run_cli("info", src / "g.ply", "--json")
    assert cli.returncode == 0, cli.stderr
    single = _strict_json(cli.stdout)
    assert set(got) - {"input"} == set(single) - {"file", "file_bytes", "load_seconds"}
    lo, hi = ref.positions.min(axis=0), ref.positions.max(axis=0)
    diag = float(np.linalg.norm(hi - lo)) * scale
    assert got["bounding_box"]["diagonal"] == pytest.approx(diag, rel=1e-9)
    assert single["bounding_box"]["diagonal"] == pytest.approx(diag, rel=1e-9)
    e = np.linalg.norm(ref.positions[ref.edge_vertices()[:, 1]]
                       - ref.positions[ref.edge_vertices()[:, 0]], axis=1) * scale
    assert got["edge_length"]["max"] == pytest.approx(e.max(), rel=1e-9)
    assert got["edge_length"]["min"] == pytest.approx(e.min(), rel=1e-9) and e.min() > 0
    assert got["triangle_min_angle_deg"] == single["triangle_min_angle_deg"]


def test_info_json_permissions_follow_the_umask(tmp_path):
    """batch info's JSON reports get the permissions of a new file (umask), as mk.write's
    meshes do, not mkstemp's 0600; no temporary file is left."""
    old = os.umask(0o022)
    try:
        rep = batch.run([BUNDLED / "grid_open.obj"], "info", out_dir=tmp_path / "r", workers=0,
                        progress=False)
    finally:
        os.umask(old)
    assert rep.all_ok, rep.failed
    assert sorted(os.listdir(tmp_path / "r")) == ["grid_open.json", "manifest.jsonl"]
    assert (tmp_path / "r" / "grid_open.json").stat().st_mode & 0o777 == 0o644


def test_atomic_output_unique_temp_names_and_cleanup(tmp_path):
    from meshkit.errors import MeshIOError
    from meshkit.io import atomic_output

    target = tmp_path / "a.png"
    with atomic_output(target, suffix=".tmp.png") as t1, \
            atomic_output(target, suffix=".tmp.png") as t2:
        assert t1 != t2 and t1.endswith(".tmp.png")       # two renders do not collide
        assert os.path.dirname(t1) == str(tmp_path)
        open(t1, "wb").write(b"one")
        open(t2, "wb").write(b"two")
    assert target.read_bytes() == b"one" and os.listdir(tmp_path) == ["a.png"]
    with pytest.raises(RuntimeError):
        with atomic_output(target) as t:
            open(t, "wb").write(b"half")
            raise RuntimeError
    assert target.read_bytes() == b"one" and os.listdir(tmp_path) == ["a.png"]
    with pytest.raises(MeshIOError, match=r"^/nonexistent/dir/x.obj: cannot write"):
        with atomic_output("/nonexistent/dir/x.obj"):
            pass


def test_output_folder_equal_to_the_input_folder_is_refused(tmp_path):
    """--out = the input folder: every input is under the output folder, so nothing would
    run; that is an error, not '0 files'."""
    same = tmp_path / "same"
    same.mkdir()
    shutil.copy(BUNDLED / "grid_open.obj", same / "g.obj")
    with pytest.raises(InvalidInputError, match="lies under the output folder"):
        batch.run([same], "simplify", out_dir=same, options={"ratio": 0.5, "samples": 0},
                  workers=0, progress=False)
    with pytest.raises(InvalidInputError, match="lies under the output folder"):
        batch.run([same / "g.obj"], "info", out_dir=same, workers=0, progress=False)
    assert os.listdir(same) == ["g.obj"]
    # a folder with no mesh file at all is still "no mesh files" when --out is inside it
    empty = tmp_path / "empty"
    empty.mkdir()
    with pytest.raises(InvalidInputError, match="no mesh files"):
        batch.run([empty], "info", out_dir=empty / "o", workers=0, progress=False)


def test_simplify_hausdorff_is_the_one_of_meshkit_simplify(tmp_path):
    """batch simplify records, and meshkit simplify prints, crossval.simplification_error:
    the Hausdorff distance to the (triangulated) input, checked here against hausdorff()."""
    import re

    from meshkit.crossval import hausdorff, simplification_error

    from .cli.test_info_convert import run_cli

    src = BUNDLED / "cube_creases.obj"                       # quads: triangulated first
    mesh = mk.read(src)
    out, rep = mk.simplify(mk.read(src), ratio=0.5, return_report=True)
    v0, f0 = mesh.triangulate().to_faces()
    v1, f1 = out.to_faces()
    want = hausdorff((v0, np.asarray(f0)), (v1, np.asarray(f1)), samples=2000)
    assert simplification_error(mesh, out, rep, 2000) == pytest.approx(want, rel=0, abs=0)
    assert simplification_error(mesh, out, rep, 0) is None
    r = batch.run([src], "simplify", out_dir=tmp_path / "b", workers=0, progress=False,
                  options={"ratio": 0.5, "samples": 2000})
    (record,) = r.records
    assert (record["hausdorff_max"], record["hausdorff_mean"]) == pytest.approx(want)
    cli = run_cli("simplify", src, tmp_path / "c.obj", "--ratio", "0.5", "--samples", "2000")
    assert cli.returncode == 0, cli.stderr
    hm = re.search(r"Hausdorff max (\S+) mean (\S+) of", cli.stdout)
    assert hm and float(hm[1]) == pytest.approx(want[0], rel=1e-2), cli.stdout
