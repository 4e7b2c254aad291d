"""Compiling ahead on a first run (meshkit/_ahead.py): on an empty numba cache a second
process compiles the later stages' kernels of simplify and remesh, this process loads them
from the cache instead of compiling them, the result is the one of a run without the second
process, and a warm cache starts no second process."""

import importlib
import json
import os
import subprocess
import sys

import numpy as np
import pytest

import meshkit as mk
from meshkit import _ahead

from .conftest import BUNDLED

# one run in a fresh process: which kernels this process compiled (numba's compile events; a
# kernel loaded from the cache has none), how many second processes it started, the result
_RUN = r"""
import json, sys
from numba.core import event
compiled = set()
class L(event.Listener):
    def on_start(self, ev):
        pass
    def on_end(self, ev):
        fn = getattr(ev.data.get("dispatcher"), "py_func", None)
        if fn is not None:
            compiled.add(fn.__qualname__)
event.register("numba:compile", L())
import numpy as np
import meshkit as mk
from meshkit import _ahead
started = []
real_popen = _ahead.subprocess.Popen
def popen(*a, **k):
    started.append(a[0][3])
    return real_popen(*a, **k)
_ahead.subprocess.Popen = popen
mesh = mk.read(sys.argv[2])
if sys.argv[1] == "simplify":
    out = mk.simplify(mesh, ratio=0.1)
else:
    out = mk.remesh(mesh, edge_length=0.1, feature_angle=40, iterations=2)
v, f = out.to_faces()
np.save(sys.argv[3] + "_v.npy", v)
np.save(sys.argv[3] + "_f.npy", np.asarray(f))
json.dump({"compiled": sorted(compiled), "started": started}, open(sys.argv[3] + ".json", "w"))
"""


def _fresh_run(tmp_path, operation, mesh, tag):
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path / "cache"), _ahead.ENV: "1"}
    root = os.path.dirname(os.path.dirname(os.path.abspath(mk.__file__)))
    env["PYTHONPATH"] = os.pathsep.join([root, env.get("PYTHONPATH", "")])
    stem = str(tmp_path / f"{operation}_{tag}")
    r = subprocess.run([sys.executable, "-c", _RUN, operation, str(mesh), stem], env=env,
                       capture_output=True, text=True, timeout=900)
    assert r.returncode == 0, r.stderr[-3000:]
    with open(stem + ".json") as fh:
        info = json.load(fh)
    return set(info["compiled"]), info["started"], np.load(stem + "_v.npy"), \
        np.load(stem + "_f.npy")


def _names(*kernels):
    return [k.py_func.__qualname__ for k in kernels]


def _check(tmp_path, monkeypatch, operation, path, run, here, ahead):
    compiled, started, v, f = _fresh_run(tmp_path, operation, path, "cold")
    assert len(started) == 1
    for name in here:
        assert name in compiled, (name, sorted(compiled))
    for name in ahead:
        assert name not in compiled, (name, sorted(compiled))
    # the same as without a second process
    monkeypatch.setenv(_ahead.ENV, "0")
    wv, wf = run(mk.read(path)).to_faces()
    assert np.array_equal(v, wv) and np.array_equal(f, np.asarray(wf))
    # on the cache the first run filled: no second process, nothing compiled
    compiled, started, v2, f2 = _fresh_run(tmp_path, operation, path, "warm")
    assert started == [] and compiled == set()
    assert np.array_equal(v2, v) and np.array_equal(f2, f)


def test_simplify_first_run(tmp_path, monkeypatch):
    from meshkit._kernels import bucketq, flips, qem, topology

    # this process compiles the loop, the other one the costing, flips and compaction
    _check(tmp_path, monkeypatch, "simplify", BUNDLED / "bumpy_torus.obj",
           lambda m: mk.simplify(m, ratio=0.1),
           here=_names(qem.collapse_loop),
           ahead=_names(qem.init_costs, bucketq.fill, flips.delaunay_flips,
                        topology.compact_connectivity))


def test_remesh_first_run(tmp_path, monkeypatch):
    from meshkit._kernels import flips, remesh as kr, topology

    _check(tmp_path, monkeypatch, "remesh", BUNDLED / "cube_creases.obj",
           lambda m: mk.remesh(m, edge_length=0.1, feature_angle=40, iterations=2),
           here=_names(kr.split_long, flips.valence_flips),
           ahead=_names(kr.tangential_smooth, kr.undo_folds, flips.delaunay_flips,
                        topology.compact_connectivity))


@pytest.mark.parametrize("features", [False, True])
def test_simplify_stages_run_on_the_tiny_mesh(features):
    """What the second process runs (its errors are not shown anywhere), for both kinds; the
    tiny mesh takes simplify's feature specialization exactly when asked to."""
    simplify = importlib.import_module("meshkit.simplify")   # the module, not the function

    mesh = simplify._tiny(features)
    hf = mesh.he_face.reshape(-1, 2)
    assert (hf < 0).sum() == 0 and (("crease" in mesh.edge_data) == features)
    simplify._compile_stages(features)


def test_remesh_stages_run_on_the_tiny_mesh():
    importlib.import_module("meshkit.remesh")._compile_stages()


def _uncompiled_args():
    """Arguments of remesh's edge_lengths kernel with float32 positions: a signature no
    meshkit code compiles."""
    from meshkit._kernels import remesh as kr

    mesh = mk.shapes.icosphere(1)
    pos32 = np.asarray(mesh.vertex_data.raw("position"), np.float32)
    return kr.edge_lengths, (mesh._conn(), pos32, np.empty(mesh.n_edges))


def test_cached_tells_compiled_signatures():
    from meshkit._kernels import remesh as kr

    mesh = mk.shapes.icosphere(1)
    args = (mesh._conn(), mesh.vertex_data.raw("position"), np.empty(mesh.n_edges))
    kr.edge_lengths(*args)
    assert _ahead.cached(kr.edge_lengths, args)
    assert not _ahead.cached(*_uncompiled_args())


def test_no_second_process_when_switched_off(monkeypatch):
    probe, args = _uncompiled_args()
    with _ahead.off():
        assert _ahead.start("meshkit.remesh:_compile_stages", {}, probe, args).proc is None
    monkeypatch.setenv(_ahead.ENV, "0")
    assert _ahead.start("meshkit.remesh:_compile_stages", {}, probe, args).proc is None


def test_a_failing_second_process_costs_nothing_else(monkeypatch):
    """A second process that fails (here: its stages cannot be imported) ends the wait;
    only one runs at a time."""
    monkeypatch.setattr(_ahead, "_usable", lambda: True)
    probe, args = _uncompiled_args()
    a = _ahead.start("meshkit.no_such_module:f", {}, probe, args)
    assert a.proc is not None
    assert _ahead.start("meshkit.no_such_module:f", {}, probe, args).proc is None
    a.wait()
    assert a.proc is None
    b = _ahead.start("meshkit.no_such_module:f", {}, probe, args)
    assert b.proc is not None
    b.close()
