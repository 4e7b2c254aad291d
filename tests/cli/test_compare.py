"""meshkit compare: the crossval table from the command line."""

import json

from ..conftest import BUNDLED
from .test_info_convert import run_cli


def test_compare_simplify_table_and_json():
    r = run_cli("compare", BUNDLED / "bumpy_torus.obj", "--ratio", "0.1", "--samples", "2000",
                "--against", "pymeshlab")
    assert r.returncode == 0, r.stderr
    lines = r.stdout.splitlines()
    assert lines[0].startswith("simplify of 7,680 faces")
    assert [ln.split()[0] for ln in lines[3:]] == ["meshkit", "pymeshlab", "pymeshlab"]
    r = run_cli("compare", BUNDLED / "bumpy_torus.obj", "--faces", "500", "--samples", "2000",
                "--against", "fast-simplification", "--json")
    assert r.returncode == 0, r.stderr
    rows = json.loads(r.stdout)["rows"]
    assert [row["name"] for row in rows] == ["meshkit", "fast-simplification"]
    assert rows[0]["faces"] == 500 and rows[0]["nonmanifold_edges"] == 0


def test_compare_remesh_json():
    r = run_cli("compare", BUNDLED / "bumpy_torus.obj", "--operation", "remesh",
                "--iterations", "3", "--samples", "2000", "--json")
    assert r.returncode == 0, r.stderr
    rows = json.loads(r.stdout)["rows"]
    assert [row["name"] for row in rows] == ["meshkit", "pymeshlab"]
    assert 0 < rows[0]["valence 6"] <= 1 and rows[0]["edge CV"] > 0


def test_compare_usage_errors():
    assert run_cli("compare", BUNDLED / "bumpy_torus.obj").returncode == 2
    assert run_cli("compare", BUNDLED / "bumpy_torus.obj", "--operation", "remesh",
                   "--ratio", "0.5").returncode == 2
    r = run_cli("compare", BUNDLED / "bumpy_torus.obj", "--operation", "remesh", "--against",
                "libigl")
    assert r.returncode == 1 and r.stderr.startswith("error:")
