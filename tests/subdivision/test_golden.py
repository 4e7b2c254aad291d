"""Subdivision against OpenSubdiv 3.5.0 (double precision), to 1e-10 of the bounding-box
diagonal at every stored level:

- every case of ../shared/golden/opensubdiv (hand-made: Loop and Catmull-Clark with creases,
  fractional sharpness, Chaikin, darts, corners, both boundary modes, mixed polygons, fandisk
  features, holes) and of ../shared/golden/opensubdiv-random (random fractional creases on
  jittered shapes and the blub cage, both crease rules and boundary modes, levels 1 and 3);
- the cases committed in tests/subdivision/golden (drawn with the oracle; checked everywhere);
- fresh random cases run through the oracle ``osd_ref`` when it is built (skipped otherwise).
"""

import json
import os
from pathlib import Path

import numpy as np
import pytest

import meshkit as mk

from ..conftest import GOLDEN, SHARED
from ._compare import assert_same_geometry
from ._osd import find_oracle, random_case, run_oracle, write_obj

GOLDEN_RANDOM = SHARED / "golden" / "opensubdiv-random"
GOLDEN_LOCAL = Path(__file__).parent / "golden"
ROOTS = {"handmade": GOLDEN, "random": GOLDEN_RANDOM, "local": GOLDEN_LOCAL}


def _cases():
    out = []
    for name, root in ROOTS.items():
        path = root / "cases.json"
        if path.exists():
            out += [(name, c, level) for c in json.loads(path.read_text())
                    for level in c["levels"]]
    return out


@pytest.mark.parametrize("root, case, level", _cases(),
                         ids=lambda x: x["case"] if isinstance(x, dict) else str(x))
def test_matches_opensubdiv(root, case, level):
    d = ROOTS[root] / case["case"]
    mesh = mk.read(d / "input.obj")
    assert ("crease" in mesh.edge_data) == (case["n_creases"] > 0)
    out = mk.subdivide(mesh, case["scheme"], level, boundary=case["boundary"],
                       crease_rule=case["crease_rule"])
    out.validate()
    ref = mk.read(d / f"level{level}.obj")
    rv, rf = ref.to_faces()
    assert_same_geometry(out, rv, rf, tol=1e-10)


@pytest.mark.parametrize("root", [GOLDEN, GOLDEN_RANDOM], ids=["handmade", "random"])
def test_golden_data_present_or_skipped(root):
    if not (root / "cases.json").exists():
        if os.environ.get("CI") == "true":
            pytest.fail(f"{root} missing under CI=true")
        pytest.skip(f"{root} not available")
    cases = json.loads((root / "cases.json").read_text())
    assert {c["crease_rule"] for c in cases} == {"uniform", "chaikin"}
    if root == GOLDEN:
        assert {c["scheme"] for c in cases} == {"loop", "catmull-clark"}


@pytest.mark.parametrize("seed", range(8))
def test_random_creases_match_oracle(seed, tmp_path):
    oracle = find_oracle(SHARED)
    if oracle is None:
        pytest.skip("OpenSubdiv oracle osd_ref not built (apt-get install libosd-dev, then "
                    "../shared/tools/osd_ref/build.sh, or set MESHKIT_OSD_REF)")
    rng = np.random.default_rng(1000 + seed)
    v, f, creases, corners, scheme = random_case(rng, ("cube", "grid", "mixed", "ico")[seed % 4])
    src = tmp_path / "input.obj"
    write_obj(src, v, f, creases, corners)
    mesh = mk.read(src)
    for boundary in ("edge_only", "edge_and_corner"):
        for rule in ("uniform", "chaikin"):
            for level in (1, 3):
                dst = tmp_path / f"{boundary}_{rule}_{level}.obj"
                run_oracle(oracle, src, dst, scheme, level, boundary, rule)
                rv, rf = mk.read(dst).to_faces()
                out = mk.subdivide(mesh, scheme, level, boundary=boundary, crease_rule=rule)
                assert_same_geometry(out, rv, rf, tol=1e-10)
