"""Compiling ahead on a first run (meshkit/_ahead.py): on an empty numba cache a second
process compiles the later stages' kernels of simplify and remesh, this process loads them
from the cache instead of compiling them, and the result is the one of a warm run."""

import json
import os
import subprocess
import sys

import numpy as np
import pytest

import meshkit as mk
from meshkit import _ahead

from .conftest import BUNDLED

# one cold run in a fresh process: which kernels this process compiled (numba's compile
# events; a kernel loaded from the cache has none), and the result
_COLD = r"""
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
mesh = mk.read(sys.argv[2])
if sys.argv[1] == "simplify":
    out = mk.simplify(mesh, ratio=0.1)
else:
    out = mk.remesh(mesh, edge_length=0.1, feature_angle=40, iterations=2)
v, f = out.to_faces()
np.save(sys.argv[3] + "_v.npy", v)
np.save(sys.argv[3] + "_f.npy", np.asarray(f))
json.dump(sorted(compiled), open(sys.argv[3] + ".json", "w"))
"""


def _cold_run(tmp_path, operation, mesh, ahead=True):
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path / "cache"),
           _ahead.ENV: "1" if ahead else "0"}
    root = os.path.dirname(os.path.dirname(os.path.abspath(mk.__file__)))
    env["PYTHONPATH"] = os.pathsep.join([root, env.get("PYTHONPATH", "")])
    stem = str(tmp_path / operation)
    r = subprocess.run([sys.executable, "-c", _COLD, operation, str(mesh), stem], env=env,
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr[-3000:]
    with open(stem + ".json") as fh:
        compiled = set(json.load(fh))
    return compiled, np.load(stem + "_v.npy"), np.load(stem + "_f.npy")


def test_simplify_first_run_loads_the_later_kernels(tmp_path):
    path = BUNDLED / "bumpy_torus.obj"
    compiled, v, f = _cold_run(tmp_path, "simplify", path)
    # this process compiled the loop; the other one the costing, flips and compaction
    assert "collapse_loop" in compiled
    from meshkit._kernels import bucketq, flips, qem, topology
    assert all(callable(k) for k in (qem.init_costs, flips.delaunay_flips,
                                     topology.compact_connectivity, bucketq.fill))
    for name in ("init_costs", "delaunay_flips", "compact_connectivity", "fill"):
        assert name not in compiled, (name, sorted(compiled))
    wv, wf = mk.simplify(mk.read(path), ratio=0.1).to_faces()
    assert np.array_equal(v, wv) and np.array_equal(f, np.asarray(wf))


def test_remesh_first_run_loads_the_later_kernels(tmp_path):
    path = BUNDLED / "cube_creases.obj"
    compiled, v, f = _cold_run(tmp_path, "remesh", path)
    assert "split_long" in compiled and "valence_flips" in compiled
    from meshkit._kernels import flips, remesh as kr
    assert all(callable(k) for k in (kr.tangential_smooth, kr.undo_folds,
                                     flips.delaunay_flips))
    for name in ("tangential_smooth", "undo_folds", "delaunay_flips"):
        assert name not in compiled, (name, sorted(compiled))
    wv, wf = mk.remesh(mk.read(path), edge_length=0.1, feature_angle=40,
                       iterations=2).to_faces()
    assert np.array_equal(v, wv) and np.array_equal(f, np.asarray(wf))


@pytest.mark.parametrize("kind", [{"uv": False, "features": False},
                                  {"uv": True, "features": False},
                                  {"uv": False, "features": True},
                                  {"uv": True, "features": True}])
def test_tiny_mesh_has_the_kind_asked_for(kind):
    """The second process's mesh makes simplify take the specialization of the mesh at hand:
    UVs without seams (no feature from them), one crease edge for features."""
    from meshkit._kernels import features as kf

    from meshkit.simplify import _tiny

    mesh = _tiny(**kind)
    assert ("uv" in mesh.corner_data) == kind["uv"]
    hf = mesh.he_face.reshape(-1, 2)
    uv = mesh.corner_data["uv"] if kind["uv"] else None
    crease = mesh.edge_data["crease"] if kind["features"] else None
    feat = kf.feature_edge_flags(mesh.he_face, mesh.he_next, boundary=True,
                                 crease=None if crease is None else np.asarray(crease),
                                 uv=None if uv is None else np.ascontiguousarray(uv))
    assert (hf < 0).sum() == 0
    assert bool(feat.any()) == kind["features"]
    mk.simplify(mesh, ratio=0.5)    # and it simplifies (the stages run on it)


def test_cached_tells_compiled_signatures():
    from meshkit._kernels import remesh as kr

    mesh = mk.shapes.icosphere(1)
    lengths = np.empty(mesh.n_edges)
    kr.edge_lengths(mesh._conn(), mesh.vertex_data.raw("position"), lengths)
    assert _ahead.cached(kr.edge_lengths, (mesh._conn(), mesh.vertex_data.raw("position"),
                                           lengths))
    # a signature nobody compiled: float32 positions
    pos32 = np.asarray(mesh.vertex_data.raw("position"), np.float32)
    assert not _ahead.cached(kr.edge_lengths, (mesh._conn(), pos32, lengths))


def test_no_second_process_when_switched_off(monkeypatch):
    from meshkit._kernels import remesh as kr

    mesh = mk.shapes.icosphere(1)
    pos32 = np.asarray(mesh.vertex_data.raw("position"), np.float32)
    args = (mesh._conn(), pos32, np.empty(mesh.n_edges))
    monkeypatch.setenv(_ahead.ENV, "0")
    assert _ahead.start("remesh", {}, kr.edge_lengths, args).proc is None
