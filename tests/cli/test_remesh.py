"""meshkit remesh: same result as the API, summary line, clean errors."""

import numpy as np

import meshkit as mk

from ..conftest import BUNDLED
from .test_info_convert import run_cli


def test_remesh_cli_matches_api(tmp_path):
    out = tmp_path / "t.obj"
    r = run_cli("remesh", BUNDLED / "bumpy_torus.obj", out, "--iterations", "5")
    assert r.returncode == 0, r.stderr
    assert r.stdout.count("\n") == 1 and "valence 6:" in r.stdout and "min angle" in r.stdout
    got = mk.read(out)
    api = mk.remesh(mk.read(BUNDLED / "bumpy_torus.obj"), iterations=5)
    assert got.n_faces == api.n_faces
    np.testing.assert_allclose(got.positions, api.positions, atol=1e-12)
    assert got.topology().genus == 1


def test_remesh_cli_features(tmp_path):
    out = tmp_path / "c.obj"
    r = run_cli("remesh", BUNDLED / "cube_creases.obj", out, "--edge-length", "0.2",
                "--feature-angle", "40")
    assert r.returncode == 0, r.stderr
    assert " 12 -> " in r.stdout and "feature edges" in r.stdout
    m = mk.read(out)
    m.validate()
    assert np.isclose(np.abs(m.positions), 0.5).any(axis=1).all()     # still a cube


def test_remesh_cli_errors(tmp_path):
    out = tmp_path / "x.obj"
    r = run_cli("remesh", BUNDLED / "bumpy_torus.obj", out, "--edge-length", "-1")
    # bad usage: exit 2, the flag named, nothing read or written
    assert r.returncode == 2 and "error: --edge-length must be a positive number" in r.stderr
    assert not out.exists()
    r = run_cli("remesh", BUNDLED / "bumpy_torus.obj", out, "--iterations", "-1")
    assert r.returncode == 2
    r = run_cli("remesh", "--help")
    assert r.returncode == 0 and "examples:" in r.stdout
