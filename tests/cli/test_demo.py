"""meshkit demo: runs every job on bundled data and writes every file it lists."""

import json
import subprocess
import sys

import pytest

import meshkit as mk

from ..conftest import BUNDLED


def test_demo_writes_every_file_it_lists(tmp_path):
    pytest.importorskip("pyvista")
    out = tmp_path / "demo"
    r = subprocess.run([sys.executable, "-m", "meshkit", "demo", str(out)],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    files = json.loads((out / "files.json").read_text())
    written = [line[len("wrote "):] for line in r.stdout.splitlines() if line.startswith("wrote ")]
    assert sorted(written) == sorted((out / f).as_posix() for f in files)
    on_disk = sorted(p.relative_to(out).as_posix() for p in out.rglob("*") if p.is_file())
    assert on_disk == sorted(files)                    # nothing unlisted, no temp files
    for f in files:
        assert (out / f).stat().st_size > 0, f
    pngs = [f for f in files if f.endswith(".png")]
    meshes = [f for f in files if f.endswith(".obj")]
    # the jobs of this test (later jobs add their own files)
    assert {"simplify_torus.png", "subdivide_cube.png", "remesh_torus.png"} <= set(pngs)
    assert {"simplify_torus_10pct.obj", "subdivide_cube_catmull_clark.obj",
            "subdivide_cube_loop.obj", "remesh_torus.obj"} <= set(meshes)
    for f in pngs:
        assert (out / f).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    report, page = (out / "report.md").read_text(), (out / "report.html").read_text()
    for f in pngs + meshes:
        assert f"({f})" in report and f'"{f}"' in page
    # the meshes are what the jobs say: 10% of the torus, 3 levels of each scheme
    torus = mk.read(BUNDLED / "bumpy_torus.obj")
    low = mk.read(out / "simplify_torus_10pct.obj")
    assert low.n_faces == torus.n_faces // 10 and low.topology().genus == 1
    assert mk.read(out / "subdivide_cube_catmull_clark.obj").n_faces == 6 * 4 ** 3
    assert mk.read(out / "subdivide_cube_loop.obj").n_faces == 12 * 4 ** 3
    assert mk.read(out / "remesh_torus.obj").topology().genus == 1


def test_demo_only_and_no_images(tmp_path):
    r = subprocess.run([sys.executable, "-m", "meshkit", "demo", str(tmp_path), "--only",
                        "subdivide", "--no-images"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert sorted(json.loads((tmp_path / "files.json").read_text())) == sorted([
        "subdivide_cube_catmull_clark.obj", "subdivide_cube_loop.obj", "report.md",
        "report.html", "files.json"])
    r = subprocess.run([sys.executable, "-m", "meshkit", "demo", "--list"],
                       capture_output=True, text=True)
    names = [line.split()[0] for line in r.stdout.splitlines()]
    assert r.returncode == 0 and names[:3] == ["simplify", "subdivide", "remesh"]
