"""The meshkit CLI: info and convert, exit codes, one-line errors."""

import json
import subprocess
import sys

import pytest

import meshkit as mk
from meshkit import shapes

from ..conftest import BUNDLED, face_set, shared_file


def run_cli(*args):
    return subprocess.run([sys.executable, "-m", "meshkit_cli.main", *map(str, args)],
                          capture_output=True, text=True)


def test_info_on_a_real_mesh_json():
    p = shared_file("boundary/camelhead.off")
    r = run_cli("info", p, "--json")
    assert r.returncode == 0, r.stderr
    rep = json.loads(r.stdout)
    assert rep["vertices"] == 11381 and rep["faces"] == 22704
    assert rep["boundary_loops"] == 1 and rep["boundary_loop_sizes"] == [56]
    assert rep["genus"] == 0 and rep["components"] == 1 and rep["manifold"]
    assert sum(rep["valence_histogram"].values()) == 11381
    assert rep["edge_length"]["min"] > 0


def test_info_text_on_bundled_mesh():
    r = run_cli("info", BUNDLED / "cube_creases.obj")
    assert r.returncode == 0, r.stderr
    assert "genus = 0" in r.stdout and "creases" in r.stdout


@pytest.mark.parametrize("content, name", [
    ("v 0 0 0\nv 1 0 0\nf 1 2 9\n", "bad.obj"),
    ("OFF\n3 1 0\n0 0 0\n", "bad.off"),
    ("solid x\n", "bad.stl"),
])
def test_info_on_malformed_file_is_one_error_line(tmp_path, content, name):
    p = tmp_path / name
    p.write_text(content)
    r = run_cli("info", p)
    assert r.returncode == 1
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ") and str(p) in lines[0]
    assert "Traceback" not in r.stderr


def test_info_non_manifold_needs_repair():
    p = shared_file("defective/joined_tetrahedra.obj")
    r = run_cli("info", p)
    assert r.returncode == 1 and "non-manifold" in r.stderr and "--repair" in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1
    r = run_cli("info", p, "--repair", "--json")
    assert r.returncode == 0 and json.loads(r.stdout)["repairs"]


def test_bad_usage_exit_2():
    assert run_cli("info").returncode == 2
    assert run_cli("frobnicate").returncode == 2
    r = run_cli("info", "--help")
    assert r.returncode == 0 and "examples:" in r.stdout


def test_missing_file_exit_1(tmp_path):
    r = run_cli("info", tmp_path / "nothing.obj")
    assert r.returncode == 1 and "no such file" in r.stderr


def test_convert(tmp_path):
    src = tmp_path / "t.obj"
    mk.write(shapes.torus(quads=True), src)
    for ext in ("off", "ply", "stl"):
        out = tmp_path / f"t.{ext}"
        r = run_cli("convert", src, out)
        assert r.returncode == 0, r.stderr
        m = mk.read(out).validate()
        assert m.topology().genus == 1
    a, b = mk.read(src), mk.read(tmp_path / "t.ply")
    assert face_set(*a.to_faces()) == face_set(*b.to_faces())
