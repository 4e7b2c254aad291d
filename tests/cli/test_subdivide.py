"""meshkit subdivide: results equal the API, crease tags survive so levels compose."""

import meshkit as mk

from ..conftest import BUNDLED
from ..subdivision._compare import assert_same_geometry
from .test_info_convert import run_cli


def test_subdivide_cli_matches_api_and_composes(tmp_path):
    src = BUNDLED / "cube_creases.obj"
    a = tmp_path / "a.obj"
    b = tmp_path / "b.obj"
    r = run_cli("subdivide", src, a, "--scheme", "catmull-clark", "--levels", "2")
    assert r.returncode == 0, r.stderr
    assert "6 -> 96 faces" in r.stdout
    out = mk.read(a)
    api = mk.subdivide(mk.read(src), "catmull-clark", 2)
    assert_same_geometry(out, *api.to_faces(), tol=1e-15)
    assert "crease" in out.edge_data            # child sharpness written as tags
    r = run_cli("subdivide", a, b, "--scheme", "catmull-clark")
    assert r.returncode == 0, r.stderr
    three = mk.subdivide(mk.read(src), "catmull-clark", 3)
    assert_same_geometry(mk.read(b), *three.to_faces(), tol=1e-15)


def test_subdivide_loop_options(tmp_path):
    out = tmp_path / "s.obj"
    r = run_cli("subdivide", BUNDLED / "sphere_uv.obj", out, "--scheme", "loop", "--levels",
                "1", "--weights", "warren", "--boundary", "edge_and_corner", "--crease-rule",
                "chaikin")
    assert r.returncode == 0, r.stderr
    m = mk.read(out)
    assert m.n_faces == 4 * 528 and "uv" in m.corner_data
    api = mk.subdivide(mk.read(BUNDLED / "sphere_uv.obj"), "loop", weights="warren")
    assert_same_geometry(m, *api.to_faces(), tol=1e-15)


def test_subdivide_errors(tmp_path):
    r = run_cli("subdivide", BUNDLED / "cube_creases.obj", tmp_path / "x.obj", "--scheme", "loop")
    assert r.returncode == 1 and r.stderr.count("\n") == 1 and "--triangulate" in r.stderr
    assert not (tmp_path / "x.obj").exists()
    r = run_cli("subdivide", BUNDLED / "cube_creases.obj", tmp_path / "x.obj", "--scheme",
                "loop", "--triangulate")
    assert r.returncode == 0
    r = run_cli("subdivide", BUNDLED / "cube_creases.obj", tmp_path / "y.obj", "--weights", "warren")
    assert r.returncode == 2
    r = run_cli("subdivide", "--help")
    assert r.returncode == 0 and "examples:" in r.stdout


def test_subdivide_feature_angle(tmp_path):
    from ..conftest import shared_file

    src = shared_file("pmp/fandisk_quads.off")
    out = tmp_path / "f.obj"
    r = run_cli("subdivide", src, out, "--levels", "2", "--feature-angle", "40")
    assert r.returncode == 0, r.stderr
    m = mk.read(out)
    api = mk.subdivide(mk.read(src), "catmull-clark", 2, feature_angle=40)
    assert_same_geometry(m, *api.to_faces(), tol=1e-15)
    assert (m.edge_data["crease"] >= 10).sum() == 4 * 265     # 265 input edges over 40 deg
    for bad in ("0", "180", "nan"):
        r = run_cli("subdivide", src, tmp_path / "bad.obj", "--feature-angle", bad)
        assert r.returncode == 2 and "--feature-angle must lie in (0, 180)" in r.stderr
        assert not (tmp_path / "bad.obj").exists()
