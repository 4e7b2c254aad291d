"""Fuzz suite: the corpus of tests/fuzz/corpus.py through mk.read, the CLI in-process (info,
simplify) and, for a representative subset, the installed command in a subprocess.

Every case has a time limit; none may crash, hang, warn, print a traceback or an "internal
error" line, leave files behind, or accept garbage (see corpus.py for the expectations).
"""

import os
import signal
import subprocess
import sys
import warnings
from contextlib import contextmanager

import numpy as np
import pytest

import meshkit as mk
from meshkit_cli.main import main as cli_main

from .corpus import cases

CASES = cases()
BY_NAME = {c[0]: c for c in CASES}
LIMIT = 20   # seconds per case (the slowest valid case, a 100,000-gon, takes well under 1 s)


class Hang(BaseException):
    """Raised by the alarm; a BaseException so that the CLI's error handler cannot catch it."""


@contextmanager
def time_limit(seconds):
    def on_alarm(signum, frame):
        raise Hang(f"still running after {seconds} s")

    old = signal.signal(signal.SIGALRM, on_alarm)
    signal.alarm(seconds)
    try:
        yield
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, old)


@pytest.fixture(scope="module")
def corpus_dir(tmp_path_factory):
    # compile the kernels outside the time limits (a cold numba cache takes minutes)
    from meshkit import shapes
    from meshkit.crossval import hausdorff

    warm = shapes.icosphere(1)
    out = mk.simplify(warm, ratio=0.5)
    hausdorff(warm.to_faces(), out.to_faces(), samples=10)
    mk.Mesh.from_faces(np.eye(3), [[0, 1, 2]]).validate()
    ngon = np.column_stack([np.cos(np.arange(6)), np.sin(np.arange(6)), np.zeros(6)])
    mk.simplify(mk.Mesh.from_faces(ngon, [np.arange(6)]), ratio=0.5)
    # the simplification loop has a version per kind of mesh: without and with corner UVs,
    # each without and with features (above: neither, features only)
    uv = shapes.icosphere(1)
    uv.corner_data["uv"] = np.ascontiguousarray(uv.positions[uv.he_tail][:, :2])
    mk.simplify(uv, ratio=0.5)
    uv.edge_data["crease"] = np.eye(1, uv.n_edges)[0]
    mk.simplify(uv, ratio=0.5)
    d = tmp_path_factory.mktemp("corpus")
    for name, ext, data, _ in CASES:
        (d / f"{name}.{ext}").write_bytes(data)
    return d


def test_corpus_size_and_spread():
    assert len(CASES) >= 200
    exts = {c[1] for c in CASES}
    assert exts == {"obj", "off", "ply", "stl"}
    kinds = [c[3] if isinstance(c[3], str) else c[3][0] for c in CASES]
    assert kinds.count("error") >= 80 and kinds.count("ok") >= 20 and kinds.count("any") >= 100


def _cli(argv, capsys):
    try:
        code = cli_main([str(a) for a in argv])
    except SystemExit as exc:
        code = exc.code
    out, err = capsys.readouterr()
    return code, out, err


def _check_error_line(err, path):
    assert err.startswith("error: ") and err.count("\n") == 1, err
    assert "internal error" not in err and "Traceback" not in err
    assert str(path) in err, err


@pytest.mark.parametrize("name", [c[0] for c in CASES])
def test_case(name, corpus_dir, tmp_path, capsys):
    _, ext, _, expect = BY_NAME[name]
    path = corpus_dir / f"{name}.{ext}"
    # 1. the library
    with warnings.catch_warnings(record=True) as caught, time_limit(LIMIT):
        warnings.simplefilter("always")
        try:
            mesh = mk.read(path)
        except mk.MeshkitError as exc:
            mesh = None
            assert str(path) in str(exc), str(exc)
    assert not caught, [str(w.message) for w in caught]
    if expect == "error":
        assert mesh is None, f"garbage accepted: {mesh}"
    elif expect != "any":
        assert mesh is not None, f"valid file refused"
        assert mesh.n_faces == expect[1]
    if mesh is not None:
        mesh.validate()
        assert np.isfinite(mesh.positions).all()
    # 2. the CLI, in-process: info
    with time_limit(LIMIT):
        code, out, err = _cli(["info", path], capsys)
    if mesh is None:
        assert code == 1
        _check_error_line(err, path)
    else:
        assert code == 0, err
        assert err == "" and "vertices" in out
    # 3. simplify whatever loads: output valid, or one error line and nothing left behind
    if mesh is not None:
        out_path = tmp_path / f"out.{ext}"
        with time_limit(LIMIT):
            code, out, err = _cli(["simplify", path, out_path, "--ratio", "0.5", "--samples",
                                   "200"], capsys)
        if code == 0:
            n_tri = int((mesh.face_degrees() - 2).sum())
            # simplification never adds faces (it may stop above the target when collapses
            # are blocked, so n_tri // 2 is no bound)
            assert mk.read(out_path).validate().n_faces <= n_tri
            assert os.listdir(tmp_path) == [out_path.name]
        else:
            assert code == 1
            _check_error_line(err, path)
            assert os.listdir(tmp_path) == []


# one case per failure family of the report, run through the installed command
SUBPROCESS = ["obj_f_int64_overflow", "off_index_overflow", "ply_uv_out_of_range_index",
              "ply_odd_texcoord", "ply_tristrips_no_list", "ply_x_is_list", "stl_binary_nan",
              "obj_huge_repeat_face", "obj_bom", "off_binary_flip3"]


@pytest.mark.parametrize("name", SUBPROCESS)
def test_case_subprocess(name, corpus_dir, tmp_path):
    _, ext, _, expect = BY_NAME[name]
    path = corpus_dir / f"{name}.{ext}"
    out_path = tmp_path / f"out.{ext}"
    r = subprocess.run([sys.executable, "-m", "meshkit_cli.main", "simplify", str(path),
                        str(out_path), "--ratio", "0.5", "--samples", "200"],
                       capture_output=True, text=True, timeout=120)
    assert "Traceback" not in r.stderr and "internal error" not in r.stderr
    assert "Warning" not in r.stderr
    if expect == "error":
        assert r.returncode == 1
        _check_error_line(r.stderr, path)
        assert os.listdir(tmp_path) == []
    elif r.returncode == 0:
        assert os.listdir(tmp_path) == [out_path.name]
        mk.read(out_path).validate()
    else:
        assert r.returncode == 1 and expect == "any"
        _check_error_line(r.stderr, path)
