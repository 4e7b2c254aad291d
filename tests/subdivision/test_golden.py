"""Every case of ../shared/golden/opensubdiv (OpenSubdiv 3.5.0, double precision): Loop and
Catmull-Clark with creases, fractional sharpness, Chaikin, darts, corners, both boundary modes,
mixed polygons, fandisk features, holes; several levels; to 1e-10 of the bounding-box diagonal."""

import json

import pytest

import meshkit as mk

from ..conftest import GOLDEN
from ._compare import assert_same_geometry


def _cases():
    path = GOLDEN / "cases.json"
    if not path.exists():
        return []
    return [(c, level) for c in json.loads(path.read_text()) for level in c["levels"]]


@pytest.mark.parametrize("case, level", _cases(),
                         ids=lambda x: x["case"] if isinstance(x, dict) else f"L{x}")
def test_matches_opensubdiv(case, level):
    d = GOLDEN / case["case"]
    mesh = mk.read(d / "input.obj")
    assert ("crease" in mesh.edge_data) == (case["n_creases"] > 0)
    out = mk.subdivide(mesh, case["scheme"], level, boundary=case["boundary"],
                       crease_rule=case["crease_rule"])
    out.validate()
    ref = mk.read(d / f"level{level}.obj")
    rv, rf = ref.to_faces()
    assert_same_geometry(out, rv, rf, tol=1e-10)


def test_golden_data_present_or_skipped():
    if not (GOLDEN / "cases.json").exists():
        pytest.skip("../shared/golden/opensubdiv not available")
    cases = json.loads((GOLDEN / "cases.json").read_text())
    assert {c["scheme"] for c in cases} == {"loop", "catmull-clark"}
