"""meshkit compare: every operation against every library that has it, from the command line.

Exact agreements where the rules coincide (Loop weights: pymeshlab and trimesh; Warren:
igl.loop; OpenSubdiv's oracle when built), the known difference of pymeshlab's Catmull-Clark
vertex rule, the quality relations the operations promise, and refusals that equal the
operation's own (same exit status, same message).
"""

import json

import pytest

from ..conftest import BUNDLED
from .test_info_convert import run_cli


def _rows(*args):
    r = run_cli("compare", *args, "--samples", "2000", "--json")
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    return out, {row["name"]: row for row in out["rows"]}


def test_compare_loop_against_pymeshlab_trimesh_libigl():
    # valences 5, 6 and 24: Loop's and Warren's weights differ here
    out, rows = _rows(BUNDLED / "sphere_uv.obj", "--operation", "loop", "--levels", "2",
                      "--against", "pymeshlab", "--against", "trimesh", "--against", "libigl")
    assert list(rows) == ["meshkit", "meshkit warren", "pymeshlab", "trimesh", "igl.loop"]
    for name in ("pymeshlab", "trimesh", "igl.loop"):          # same rules: equal
        assert rows[name]["max dev"] < 1e-12, (name, rows[name])
    for row in rows.values():
        assert row["faces"] == 16 * 528 and row["nonmanifold_edges"] == 0
        assert row["folded_edges"] == 0
    # Loop vs Warren really differ on this mesh: their rows are not the same surface
    assert abs(rows["meshkit"]["hausdorff_mean"] - rows["meshkit warren"]["hausdorff_mean"]) > 0
    assert out["params"]["levels"] == 2


def test_compare_catmull_clark_against_pymeshlab(tmp_path):
    import numpy as np

    import meshkit as mk
    from meshkit import shapes

    torus = shapes.torus(1, 0.3, 12, 8, quads=True)
    src = tmp_path / "torus.obj"
    mk.write(torus, src)
    _, rows = _rows(src, "--operation", "catmull-clark", "--against", "pymeshlab")
    assert list(rows) == ["meshkit", "pymeshlab"]
    # pymeshlab's vertex rule uses the new edge points (docs/crossval.md): on a closed smooth
    # quad mesh it moves vertices by a few percent of an edge length, not more
    diag = np.linalg.norm(np.ptp(torus.positions, axis=0))
    dev = rows["pymeshlab"]["max dev"] * diag / mk.geometry.edge_lengths(torus).max()
    assert 1e-3 < dev < 0.06, dev
    assert rows["pymeshlab"]["faces"] == rows["meshkit"]["faces"] == 4 * torus.n_faces
    assert rows["pymeshlab"]["nonmanifold_edges"] == rows["meshkit"]["nonmanifold_edges"] == 0


def test_compare_catmull_clark_against_opensubdiv():
    from meshkit.crossval import find_osd_oracle

    if find_osd_oracle() is None:
        pytest.skip("OpenSubdiv oracle osd_ref not built (../shared/tools/osd_ref/build.sh, or "
                    "set MESHKIT_OSD_REF)")
    for extra in ((), ("--crease-rule", "chaikin", "--boundary", "edge_and_corner")):
        _, rows = _rows(BUNDLED / "cube_creases.obj", "--operation", "catmull-clark",
                        "--levels", "3", "--against", "opensubdiv", *extra)
        assert rows["opensubdiv"]["max dev"] < 1e-10


def test_compare_simplify_against_all():
    _, rows = _rows(BUNDLED / "bumpy_torus.obj", "--ratio", "0.1")
    assert list(rows)[:1] == ["meshkit"]
    assert {"pymeshlab", "pymeshlab preservetopology", "fast-simplification",
            "igl.qslim"} <= set(rows)
    mine = rows["meshkit"]
    assert mine["faces"] == 768
    assert mine["nonmanifold_edges"] == 0 and mine["folded_edges"] == 0
    assert mine["hausdorff_mean"] <= 1.1 * rows["pymeshlab"]["hausdorff_mean"]
    assert mine["slivers"] <= rows["fast-simplification"]["slivers"]


def test_compare_remesh_hits_the_target():
    _, rows = _rows(BUNDLED / "bumpy_torus.obj", "--operation", "remesh", "--edge-length",
                    "0.07", "--iterations", "5")
    assert list(rows) == ["meshkit", "pymeshlab"]
    mine = rows["meshkit"]
    assert abs(mine["edge/target"] - 1) <= 0.03, mine
    assert mine["valence 6"] > 0.75 and mine["min_angle"] > 20


def test_compare_text_table():
    r = run_cli("compare", BUNDLED / "bumpy_torus.obj", "--ratio", "0.1", "--samples", "2000",
                "--against", "pymeshlab")
    assert r.returncode == 0, r.stderr
    lines = r.stdout.splitlines()
    assert lines[0].startswith("simplify of 7,680 faces")
    assert [ln.split()[0] for ln in lines[3:]] == ["meshkit", "pymeshlab", "pymeshlab"]


@pytest.mark.parametrize("budget", [["--ratio", "2"], ["--ratio", "0"], ["--ratio", "1.5"],
                                    ["--faces", "-1"]])
def test_compare_refuses_what_simplify_refuses(budget, tmp_path):
    src = BUNDLED / "bumpy_torus.obj"
    mine = run_cli("compare", src, *budget)
    theirs = run_cli("simplify", src, tmp_path / "out.obj", *budget)
    assert theirs.returncode != 0
    assert mine.returncode == theirs.returncode
    # the same message after the command's own name ("meshkit compare: error: ...")
    assert mine.stderr.strip().splitlines()[-1].split("error: ")[-1] == \
        theirs.stderr.strip().splitlines()[-1].split("error: ")[-1]
    assert "internal error" not in mine.stderr and mine.stdout == ""


def test_compare_refuses_what_remesh_and_subdivide_refuse(tmp_path):
    src = BUNDLED / "bumpy_torus.obj"
    mine = run_cli("compare", src, "--operation", "remesh", "--edge-length", "-1")
    theirs = run_cli("remesh", src, tmp_path / "out.obj", "--edge-length", "-1")
    assert mine.returncode == theirs.returncode != 0
    assert mine.stderr.strip().splitlines()[-1].split("error: ")[-1] == \
        theirs.stderr.strip().splitlines()[-1].split("error: ")[-1]
    mine = run_cli("compare", src, "--operation", "remesh", "--iterations", "-1")
    theirs = run_cli("remesh", src, tmp_path / "out.obj", "--iterations", "-1")
    assert mine.returncode == theirs.returncode != 0
    assert mine.stderr.strip().splitlines()[-1].split("error: ")[-1] == \
        theirs.stderr.strip().splitlines()[-1].split("error: ")[-1]
    mine = run_cli("compare", src, "--operation", "loop", "--levels", "-1")
    theirs = run_cli("subdivide", src, tmp_path / "out.obj", "--scheme", "loop", "--levels", "-1")
    assert mine.returncode == theirs.returncode != 0
    assert mine.stderr.strip().splitlines()[-1].split("error: ")[-1] == \
        theirs.stderr.strip().splitlines()[-1].split("error: ")[-1]
    quads = BUNDLED / "cube_creases.obj"
    mine = run_cli("compare", quads, "--operation", "loop")
    theirs = run_cli("subdivide", quads, tmp_path / "out.obj", "--scheme", "loop")
    assert mine.returncode == theirs.returncode == 1
    assert mine.stderr == theirs.stderr


def test_compare_usage_errors():
    src = BUNDLED / "bumpy_torus.obj"
    assert run_cli("compare", src).returncode == 2
    assert run_cli("compare", src, "--operation", "remesh", "--ratio", "0.5").returncode == 2
    assert run_cli("compare", src, "--operation", "loop", "--faces", "5").returncode == 2
    r = run_cli("compare", src, "--operation", "remesh", "--against", "libigl")
    assert r.returncode == 1 and r.stderr.startswith("error:")
    assert "remesh is compared with pymeshlab" in r.stderr
