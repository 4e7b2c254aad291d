"""meshkit demo: runs every job on bundled data and writes every file it lists."""

import json
import subprocess
import sys

import numpy as np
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
    assert {"simplify_torus.png", "subdivide_cube.png", "remesh_torus.png",
            "tessellate_teapot.png", "uv_sphere_histograms.png",
            "uv_sphere_stretch.png"} <= set(pngs)
    assert {"simplify_torus_10pct.obj", "subdivide_cube_catmull_clark.obj",
            "subdivide_cube_loop.obj", "remesh_torus.obj", "tessellate_teapot_uniform.obj",
            "tessellate_teapot_adaptive.obj"} <= set(meshes)
    assert "uv_sphere_summary.json" in files
    for f in pngs:
        assert (out / f).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    report, page = (out / "report.md").read_text(), (out / "report.html").read_text()
    for f in pngs + meshes + ["uv_sphere_summary.json"]:
        assert f"({f})" in report and f'"{f}"' in page
    # the meshes are what the jobs say: 10% of the torus, 3 levels of each scheme
    torus = mk.read(BUNDLED / "bumpy_torus.obj")
    low = mk.read(out / "simplify_torus_10pct.obj")
    assert low.n_faces == torus.n_faces // 10 and low.topology().genus == 1
    assert mk.read(out / "subdivide_cube_catmull_clark.obj").n_faces == 6 * 4 ** 3
    assert mk.read(out / "subdivide_cube_loop.obj").n_faces == 12 * 4 ** 3
    assert mk.read(out / "remesh_torus.obj").topology().genus == 1
    _check_teapot(out)
    _check_uv(out, report)


def _check_teapot(out):
    # the welded teapot: valid, the 4 parts and 6 boundary loops of docs/bezier.md, and the
    # same triangles as a direct tessellation of the bundled patches
    patches = mk.read_bpt(BUNDLED / "teapot.bpt")
    for name, options in (("uniform", {"resolution": 16}), ("adaptive", {"tolerance": 1e-3})):
        mesh = mk.read(out / f"tessellate_teapot_{name}.obj")
        mesh.validate()
        topo = mesh.topology()
        assert topo.n_boundary_loops == 6 and topo.n_components == 4, (name, topo)
        ref = mk.tessellate(patches, reverse=True, **options)
        assert mesh.n_faces == ref.n_faces and mesh.n_vertices == ref.n_vertices
        v, f = mesh.to_faces()
        rv, rf = ref.to_faces()
        np.testing.assert_allclose(v, rv, atol=1e-6)      # OBJ keeps ~7 significant digits
        assert np.array_equal(np.asarray(f), np.asarray(rf))
        assert "uv" in mesh.corner_data and "normal" in mesh.corner_data


def _check_uv(out, report):
    # the summary the demo wrote is the one a direct call computes, and the paragraph says so
    from meshkit_cli.demo import UV_CAMERA, UV_TEXTURE

    direct = mk.uv_footprint(mk.read(BUNDLED / "sphere_uv.obj"), texture_size=UV_TEXTURE,
                             camera=mk.Camera(**UV_CAMERA)).as_dict()
    written = json.loads((out / "uv_sphere_summary.json").read_text())
    assert written == json.loads(json.dumps(direct))    # same code, same input: same numbers
    assert written["texture_size"] == [2048, 1024] and written["camera"]["visible_faces"] > 0
    section = report.split("## UV layout analysis")[1]
    s, c = direct, direct["camera"]
    for text in (f"{s['islands']} UV island", f"{s['seam_edges']} seam edges",
                 f"{s['density']['p50']:.4g}", f"stretch L2 {s['stretch']['l2']:.4g}",
                 f"{c['visible_faces']} visible faces", f"D {c['D']['p50']:.3g}",
                 f"{100 * c['minified_share']:.1f}% of pixels minified"):
        assert text in section, text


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
    assert r.returncode == 0 and names == ["simplify", "subdivide", "remesh", "tessellate", "uv"]


def test_demo_new_jobs_without_images(tmp_path):
    # the teapot and UV jobs write their meshes and summary without PyVista or matplotlib
    r = subprocess.run([sys.executable, "-m", "meshkit", "demo", str(tmp_path), "--only",
                        "tessellate", "uv", "--no-images"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    files = json.loads((tmp_path / "files.json").read_text())
    assert sorted(files) == sorted([
        "tessellate_teapot_uniform.obj", "tessellate_teapot_adaptive.obj",
        "uv_sphere_summary.json", "report.md", "report.html", "files.json"])
    on_disk = sorted(p.relative_to(tmp_path).as_posix() for p in tmp_path.rglob("*")
                     if p.is_file())
    assert on_disk == sorted(files)
    for f in files:
        assert (tmp_path / f).stat().st_size > 0, f
    _check_teapot(tmp_path)
    _check_uv(tmp_path, (tmp_path / "report.md").read_text())
