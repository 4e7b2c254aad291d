"""meshkit uv: report, JSON, camera, plots and screenshots, exit codes."""

import json
import subprocess
import sys

import numpy as np
import pytest

import meshkit as mk

from ..conftest import BUNDLED

SPHERE = BUNDLED / "sphere_uv.obj"
CAM = "eye=0,-4,1,target=0,0,0,up=0,0,1,fov=35,size=160x90"


def run_cli(*args):
    return subprocess.run([sys.executable, "-m", "meshkit_cli.main", *map(str, args)],
                          capture_output=True, text=True)


def test_table():
    r = run_cli("uv", SPHERE)
    assert r.returncode == 0, r.stderr
    assert "UV islands" in r.stdout and "seam edges" in r.stdout
    assert "camera" not in r.stdout


def test_json_matches_the_api():
    r = run_cli("uv", SPHERE, "--texture-size", "1024x512", "--camera", CAM, "--json")
    assert r.returncode == 0, r.stderr
    rep = json.loads(r.stdout)
    cam = mk.texture.Camera.parse(CAM)
    api = mk.uv_footprint(mk.read(SPHERE), texture_size=(1024, 512), camera=cam)
    assert rep["texture_size"] == [1024, 512]
    assert rep["islands"] == api.summary["islands"] == 1
    assert rep["density"]["p50"] == pytest.approx(api.summary["density"]["p50"], rel=1e-12)
    assert rep["camera"]["visible_faces"] == int(api.visible.sum())
    assert sum(rep["camera"]["D_histogram"]["pixels"]) == rep["camera"]["covered_pixels"]
    r = run_cli("uv", SPHERE, "--json", "--per-face")
    faces = json.loads(r.stdout)["faces"]
    assert len(faces["stretch_l2"]) == 528
    assert np.allclose(faces["stretch_l2"], mk.uv_footprint(
        mk.read(SPHERE), texture_size=2048).stretch_l2, rtol=1e-12)


def test_plot_and_screenshot(tmp_path):
    pytest.importorskip("matplotlib")
    pytest.importorskip("pyvista")
    plot, shot = tmp_path / "h.png", tmp_path / "s.png"
    r = run_cli("uv", SPHERE, "--camera", CAM, "--plot", plot, "--color", "stretch",
                "--screenshot", shot)
    assert r.returncode == 0, r.stderr
    for p in (plot, shot):
        assert p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert sorted(x.name for x in tmp_path.iterdir()) == ["h.png", "s.png"]


@pytest.mark.parametrize("args, code, message", [
    (["--camera", "eye=0,0,1"], 2, "--camera: missing target"),
    (["--camera", "eye=0,0,1,target=0,0,1"], 2, "coincide"),
    (["--texture-size", "0"], 2, "--texture-size"),
    (["--color", "stretch"], 2, "--color needs --screenshot"),
    (["--per-face"], 2, "--per-face applies to --json"),
    (["--color", "D", "--screenshot", "out.png"], 2, "--color D needs --camera"),
    (["--plot", "/nonexistent/dir/h.png"], 2, "does not exist"),
    (["--plot", "h.txt"], 2, ".png"),
    (["--uv", "st"], 1, "no corner attribute 'st'"),
])
def test_errors(args, code, message):
    r = run_cli("uv", SPHERE, *args)
    assert r.returncode == code
    assert message in r.stderr
    assert "Traceback" not in r.stderr


def test_mesh_without_uvs(tmp_path):
    p = tmp_path / "ico.obj"
    mk.write(mk.shapes.icosphere(1), p)
    r = run_cli("uv", p)
    assert r.returncode == 1
    assert r.stderr.startswith("error: mesh has no corner attribute 'uv'")
    assert len(r.stderr.strip().splitlines()) == 1


@pytest.mark.parametrize("size", ["1e400", "1e-300", "1e200x1e200", "inf"])
def test_texture_size_not_finite_is_bad_usage(size):
    r = run_cli("uv", SPHERE, "--texture-size", size)
    assert r.returncode == 2, (r.returncode, r.stderr)
    assert "--texture-size" in r.stderr and "Traceback" not in r.stderr


def test_screenshot_uses_the_camera_fov(tmp_path):
    """The --screenshot picture is taken with the camera's fov (what D was measured for): a
    narrower fov shows the sphere larger, as in the camera's z-buffer."""
    pytest.importorskip("pyvista")
    mi = pytest.importorskip("matplotlib.image")
    share, covered = {}, {}
    for fov in (35, 70):
        cam = f"eye=0,-4,1,target=0,0,0,up=0,0,1,fov={fov},size=320x240"
        shot = tmp_path / f"s{fov}.png"
        r = run_cli("uv", SPHERE, "--camera", cam, "--screenshot", shot, "--json")
        assert r.returncode == 0, r.stderr
        covered[fov] = json.loads(r.stdout)["camera"]["covered_pixels"] / (320 * 240)
        img = np.asarray(mi.imread(str(shot)))[..., :3]
        img = img[img.shape[0] // 8:]                     # below the title
        share[fov] = (np.abs(img - img[-1, 0]).sum(axis=-1) > 0.05).mean()
    # the sphere's image shrinks with the camera's fov (before: VTK's 30 degrees for both);
    # the colour bar adds fixed pixels, so the ratio is below the z-buffer's
    assert covered[35] > 4 * covered[70]
    assert share[35] > 2.5 * share[70]
