"""meshkit simplify: same result as the API, one summary line, clean errors, no partial output."""

import numpy as np

import meshkit as mk

from ..conftest import BUNDLED
from .test_info_convert import run_cli


def test_simplify_cli_matches_api(tmp_path):
    out = tmp_path / "t.obj"
    r = run_cli("simplify", BUNDLED / "bumpy_torus.obj", out, "--ratio", "0.1")
    assert r.returncode == 0, r.stderr
    assert r.stdout.count("\n") == 1
    assert "7,680 -> 768 faces" in r.stdout and "Hausdorff max" in r.stdout
    got = mk.read(out)
    api = mk.simplify(mk.read(BUNDLED / "bumpy_torus.obj"), ratio=0.1)
    assert got.n_faces == api.n_faces == 768
    np.testing.assert_allclose(got.positions, api.positions, atol=1e-12)
    assert got.topology().genus == 1


def test_simplify_cli_polygons_creases_and_options(tmp_path):
    out = tmp_path / "c.obj"
    r = run_cli("simplify", BUNDLED / "cube_creases.obj", out, "--faces", "12", "--placement",
                "endpoint", "--samples", "0")
    assert r.returncode == 0, r.stderr
    assert "triangulated first: 6 polygons -> 12 triangles" in r.stdout
    assert "Hausdorff" not in r.stdout
    assert "crease" in mk.read(out).edge_data            # tags written back
    r = run_cli("simplify", BUNDLED / "grid_open.obj", tmp_path / "g.obj", "--max-error", "1e-3",
                "--no-preserve-boundary")
    assert r.returncode == 0, r.stderr
    assert "stopped:" in r.stdout


def test_simplify_cli_errors(tmp_path):
    out = tmp_path / "x.obj"
    r = run_cli("simplify", BUNDLED / "bumpy_torus.obj", out)
    assert r.returncode == 2 and "--ratio" in r.stderr
    r = run_cli("simplify", BUNDLED / "bumpy_torus.obj", out, "--ratio", "0.5", "--faces", "9")
    assert r.returncode == 2
    r = run_cli("simplify", BUNDLED / "bumpy_torus.obj", out, "--ratio", "1.5")
    # bad usage (exit 2) naming the flag, not the library parameter
    assert r.returncode == 2 and "error: --ratio must lie in (0, 1], got 1.5" in r.stderr
    r = run_cli("simplify", tmp_path / "missing.obj", out, "--ratio", "0.5")
    assert r.returncode == 1 and r.stderr.count("\n") == 1
    assert not out.exists()
    r = run_cli("simplify", "--help")
    assert r.returncode == 0 and "examples:" in r.stdout
