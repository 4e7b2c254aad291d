"""meshkit tessellate: results equal the API, the summary, exit codes and one-line errors."""

import json

import numpy as np

import meshkit as mk

from ..conftest import BUNDLED
from .test_info_convert import run_cli

TEAPOT = BUNDLED / "teapot.bpt"


def test_tessellate_uniform_matches_the_api(tmp_path):
    out = tmp_path / "teapot.obj"
    r = run_cli("tessellate", TEAPOT, out, "--resolution", "6")
    assert r.returncode == 0, r.stderr
    assert r.stdout.startswith("32 patches, resolution 6: 2,256 faces")
    assert "6 boundary loops" in r.stdout and "max deviation" in r.stdout
    m = mk.read(out)
    api = mk.tessellate(mk.read_bpt(TEAPOT), resolution=6)
    v, f = api.to_faces()
    mv, mf = m.to_faces()
    np.testing.assert_array_equal(mf, f)
    np.testing.assert_allclose(mv, v, atol=1e-15)
    np.testing.assert_allclose(m.corner_data["uv"], api.corner_data["uv"], atol=1e-15)
    vn = api.vertex_data["normal"][api.he_tail]
    inner = api.he_face >= 0
    np.testing.assert_allclose(m.corner_data["normal"][inner], vn[inner], atol=1e-15)


def test_tessellate_json_adaptive_and_quads(tmp_path):
    out = tmp_path / "a.ply"
    r = run_cli("tessellate", TEAPOT, out, "--tolerance", "3e-3", "--reverse", "--json")
    assert r.returncode == 0, r.stderr
    rep = json.loads(r.stdout)
    api = mk.tessellate(mk.read_bpt(TEAPOT), tolerance=3e-3, reverse=True)
    assert rep["mode"] == "adaptive" and rep["faces"] == api.n_faces
    assert rep["boundary_loops"] == 6 and rep["components"] == 4
    assert 0 < rep["max_deviation_relative"] <= 3e-3
    assert mk.read(out).n_faces == api.n_faces
    r = run_cli("tessellate", TEAPOT, tmp_path / "q.obj", "--resolution", "4", "--quads",
                "--json", "--samples", "0")
    rep = json.loads(r.stdout)
    assert rep["face_degrees"] == {"3": 32, "4": 480} and rep["max_deviation"] is None


def test_tessellate_errors(tmp_path):
    bad = tmp_path / "bad.bpt"
    bad.write_text("1\n3 3\n0 0 0\n")
    out = tmp_path / "x.obj"
    r = run_cli("tessellate", bad, out)
    assert r.returncode == 1 and r.stderr.count("\n") == 1
    assert r.stderr.startswith(f"error: {bad}:3:") and not out.exists()
    r = run_cli("tessellate", tmp_path / "none.bpt", out)
    assert r.returncode == 1 and "no such file" in r.stderr
    for args in (["--resolution", "0"], ["--tolerance", "-1"],
                 ["--resolution", "4", "--tolerance", "1e-3"], ["--tolerance", "1e-3", "--quads"]):
        r = run_cli("tessellate", TEAPOT, out, *args)
        assert r.returncode == 2, args
    assert not out.exists()
    r = run_cli("tessellate", TEAPOT, tmp_path / "x.xyz", "--resolution", "2")
    assert r.returncode == 1 and "unknown mesh format" in r.stderr
    r = run_cli("tessellate", "--help")
    assert r.returncode == 0 and "examples:" in r.stdout


def test_unbounded_options_are_bad_usage(tmp_path):
    """--samples 100000 (3e11 surface samples) and non-finite tolerances are exit 2 naming
    the flag, before any work and without output; so is a camera image of 1e10 pixels."""
    out = tmp_path / "x.obj"
    for args, flag in ((["--resolution", "2", "--samples", "100000"], "--samples"),
                       (["--tolerance", "inf"], "--tolerance"),
                       (["--tolerance", "nan"], "--tolerance")):
        r = run_cli("tessellate", TEAPOT, out, *args)
        assert r.returncode == 2, (args, r.stderr)
        assert "error: " + flag in r.stderr and "Traceback" not in r.stderr
    assert not out.exists()
    r = run_cli("uv", BUNDLED / "sphere_uv.obj", "--camera",
                "eye=0,-4,1,target=0,0,0,size=100000x100000")
    assert r.returncode == 2 and "--camera" in r.stderr and "pixels" in r.stderr, r.stderr


def test_library_bounds():
    patches = mk.read_bpt(TEAPOT)
    mesh = mk.tessellate(patches, resolution=2)
    import pytest

    for s in (0, 100_000, 2.5):
        with pytest.raises(mk.InvalidInputError, match="samples"):
            mk.bezier.max_deviation(mesh, patches, samples=s)
    with pytest.raises(mk.InvalidInputError, match="pixels"):
        mk.texture.Camera(eye=(0, 0, 5), target=(0, 0, 0), size=(100_000, 100_000))
