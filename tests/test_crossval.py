"""Cross-validation of mk.simplify against pymeshlab, fast-simplification and igl.qslim.

The issue's acceptance bar, measured side by side on the same input: meshkit's mean Hausdorff
distance at most 1.1x pymeshlab's, no non-manifold edge, fewer triangles under 10 degrees than
fast-simplification (or none when it has none), and no fold-over.
"""

import os

import numpy as np
import pytest

import meshkit as mk
from meshkit import crossval, shapes

from .conftest import shared_file


def noisy_icosphere():
    m = shapes.icosphere(6)                  # 81,920 triangles
    rng = np.random.default_rng(0)
    m.positions[:] *= (1.0 + 0.01 * rng.standard_normal(m.n_vertices))[:, None]
    return m


CASES = {
    "bunny": lambda: mk.read(shared_file("pmp/bunny.off")),
    "fandisk": lambda: mk.read(shared_file("cad/fandisk.obj")),
    "noisy_icosphere": noisy_icosphere,
}


@pytest.mark.parametrize("ratio", [0.1, 0.01])
@pytest.mark.parametrize("case", sorted(CASES))
def test_simplify_against_the_anchors(case, ratio):
    mesh = CASES[case]()
    c = crossval.compare(mesh, "simplify", against=("pymeshlab", "fast-simplification"),
                         ratio=ratio, samples=50_000)
    mine, pml, fs = c.row("meshkit"), c.row("pymeshlab"), c.row("fast-simplification")
    report = "\n" + c.table()
    assert abs(mine.faces - pml.faces) <= 2, report
    assert mine.hausdorff_mean <= 1.1 * pml.hausdorff_mean, report
    assert mine.nonmanifold_edges == 0, report
    assert mine.folded_edges == 0, report
    if fs.slivers > 0:
        assert mine.slivers < fs.slivers, report
    else:
        assert mine.slivers == 0, report


@pytest.mark.parametrize("path", ["boundary/camelhead.off", "boundary/beetle.off"])
def test_open_meshes_at_one_percent(path):
    # meshes with boundaries and input slivers, at 1%: meshkit keeps the border (pymeshlab's
    # default does not), so its error may be a little higher, but not a different league (a
    # per-face quality rule once trapped the input slivers here: 12x pymeshlab on camelhead,
    # with 63% of the triangles under 10 degrees)
    mesh = mk.read(shared_file(path))
    c = crossval.compare(mesh, "simplify", against="pymeshlab", ratio=0.01, samples=50_000)
    mine, pml = c.row("meshkit"), c.row("pymeshlab")
    report = "\n" + c.table()
    assert mine.hausdorff_mean <= 1.25 * pml.hausdorff_mean, report
    assert mine.hausdorff_max <= 1.5 * pml.hausdorff_max, report
    assert mine.slivers <= 0.2 and mine.nonmanifold_edges == 0, report


def test_all_anchors_run_and_report():
    mesh = mk.read(shared_file("bunny/bunny_closed_small.off"))
    c = crossval.compare(mesh, "simplify", ratio=0.2, samples=5_000)
    names = [r.name for r in c.rows]
    assert names == ["meshkit", "pymeshlab", "pymeshlab preservetopology",
                     "fast-simplification", "igl.qslim"]
    target = round(0.2 * mesh.n_faces)
    for r in c.rows:
        assert abs(r.faces - target) <= 2, c.table()
        assert 0 <= r.hausdorff_mean <= r.hausdorff_max < 0.1
    text = c.table()
    assert "igl.qslim" in text and "H mean" in text


def test_hausdorff_closed_form():
    # two parallel unit squares 0.25 apart: every point is 0.25 from the other square
    v = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0.0]])
    f = np.array([[0, 1, 2], [0, 2, 3]])
    w = v + [0, 0, 0.25]
    hmax, hmean = crossval.hausdorff((v, f), (w, f), samples=1000)
    diag = np.sqrt(2.0)
    assert hmax == pytest.approx(0.25 / diag) and hmean == pytest.approx(0.25 / diag)


def test_quality_measures_closed_form():
    # a right isosceles triangle and a second one folded back over it: its corners at 1 and 2
    # are 45 - atan(1/4) degrees, and the two normals are opposite (dot < -0.9)
    v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0.2, 0.2, 0.01], [0, 0, 1.0]])
    f = np.array([[0, 1, 2], [1, 3, 2]])
    min_angle, slivers, nonmanifold, folded = crossval.face_list_quality(v, f)
    assert nonmanifold == 0 and folded == 1 and slivers == 0.0
    assert min_angle == pytest.approx(45 - np.degrees(np.arctan(0.25)), abs=0.05)
    # a needle counts as a sliver; three triangles on one edge make it non-manifold
    needle = np.array([[0, 0, 0], [1, 0, 0], [0.5, 0.01, 0], [0, 0, 1.0], [0, 1, 0]])
    f3 = np.array([[0, 1, 2], [1, 0, 3], [0, 1, 4]])
    min_angle, slivers, nonmanifold, _ = crossval.face_list_quality(needle, f3)
    assert nonmanifold == 1 and slivers == pytest.approx(1 / 3)
    assert min_angle == pytest.approx(np.degrees(np.arctan(0.02)), rel=1e-6)


def test_bad_arguments():
    m = shapes.icosphere(2)
    with pytest.raises(mk.InvalidInputError, match="face budget"):
        crossval.compare(m, "simplify")
    with pytest.raises(mk.InvalidInputError, match="not 'blender'"):
        crossval.compare(m, "simplify", against="blender", ratio=0.5)
    with pytest.raises(mk.InvalidInputError, match="operation"):
        crossval.compare(m, "smooth", ratio=0.5)
    # the operation's own validator and message, before any library runs
    for params in ({"ratio": 2}, {"ratio": 0}, {"target_faces": -1}, {"ratio": float("nan")}):
        with pytest.raises(mk.InvalidInputError) as mine:
            crossval.compare(m, "simplify", **params)
        with pytest.raises(mk.InvalidInputError) as theirs:
            mk.simplify(m, **params)
        assert str(mine.value) == str(theirs.value)
    for op, params, call in [("remesh", {"edge_length": 0}, lambda: mk.remesh(m, edge_length=0)),
                             ("loop", {"levels": -1}, lambda: mk.subdivide(m, "loop", -1)),
                             ("catmull-clark", {"feature_angle": 0},
                              lambda: mk.subdivide(m, "catmull-clark", feature_angle=0))]:
        with pytest.raises(mk.InvalidInputError) as mine:
            crossval.compare(m, op, **params)
        with pytest.raises(mk.InvalidInputError) as theirs:
            call()
        assert str(mine.value) == str(theirs.value)
    with pytest.raises(mk.InvalidInputError, match="no parameter 'ratio'"):
        crossval.compare(m, "loop", ratio=0.5)


def test_one_adapter_per_library_and_operation():
    for op, libraries in crossval.AGAINST.items():
        assert (op, "meshkit") in crossval.ADAPTERS
        for impls in libraries.values():
            for name in impls:
                assert (op, name) in crossval.ADAPTERS


def test_loop_rows_agree_where_the_rules_coincide():
    # valences 4 to 8 on a jittered, subdivided octahedron-like mesh: Loop != Warren here
    m = mk.subdivide(shapes.cube(), "catmull-clark").triangulate()
    c = crossval.compare(m, "loop", against=("pymeshlab", "trimesh", "libigl"), levels=1,
                         samples=2000)
    assert c.row("pymeshlab").extra["max dev"] < 1e-12
    assert c.row("trimesh").extra["max dev"] < 1e-12
    assert c.row("igl.loop").extra["max dev"] < 1e-12
    mk_loop = mk.subdivide(m, "loop").positions
    mk_warren = mk.subdivide(m, "loop", weights="warren").positions
    assert np.abs(mk_loop - mk_warren).max() > 1e-3
    assert "max dev" in c.table() and "| max dev |" in c.markdown()


def test_empty_output_is_measured_not_crashed():
    v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0.0]])
    f = np.array([[0, 1, 2]])
    assert all(np.isnan(crossval.hausdorff((v, f), (v, f[:0]))))
    assert crossval.face_list_quality(v, f[:0])[2:] == (0, 0)


def test_crossval_page_is_the_generators_output():
    """docs/crossval.md is written by ``python -m benchmarks --crossval``: its fixed text is the
    generator's, and it holds a table for every job of the generator whose input exists."""
    from pathlib import Path

    from benchmarks import bench_crossval

    page = (Path(__file__).resolve().parents[1] / "docs" / "crossval.md").read_text()
    intro = bench_crossval.INTRO.replace("{samples:,}", f"{bench_crossval.SAMPLES:,}")
    assert page.startswith(intro)
    for op, jobs in bench_crossval.JOBS.items():
        for title, load, _ in jobs:
            if title.startswith("data/") or title.startswith("noisy"):
                assert f"**{title}**" in page, title
    assert "../shared/golden/opensubdiv-random" in page or not (
        bench_crossval.SHARED / "golden" / "opensubdiv-random").exists()


@pytest.mark.parametrize("operation, params", [("simplify", {"ratio": 0.2}),
                                               ("remesh", {"iterations": 2})])
def test_library_rows_in_a_second_process_are_the_same_rows(monkeypatch, operation, params):
    # on the first run (meshkit's kernels not compiled yet) the libraries' rows run in another
    # process meanwhile: the rows must be those of running them here, in the same order
    mesh = shapes.icosphere(3)
    here = crossval.compare(mesh, operation, samples=2000, **params)
    started = []
    real = crossval._SideRows

    class Recorded(real):
        def __init__(self, *args):
            super().__init__(*args)
            started.append(self.proc)

    monkeypatch.setattr(crossval, "_compiles_first", lambda operation: True)
    monkeypatch.setattr(crossval, "_SideRows", Recorded)
    there = crossval.compare(mesh, operation, samples=2000, **params)
    assert started and started[0] is not None and started[0].returncode == 0
    assert [r.name for r in there.rows] == [r.name for r in here.rows]
    for a, b in zip(here.rows, there.rows):
        da, db = a.as_dict(), b.as_dict()
        da.pop("seconds"), db.pop("seconds")
        assert da == pytest.approx(db, nan_ok=True), a.name


def test_library_rows_fall_back_to_this_process(monkeypatch):
    # the second process failing (here: it cannot unpickle the job) changes nothing but time
    mesh = shapes.icosphere(2)
    here = crossval.compare(mesh, "simplify", ratio=0.3, samples=500)
    monkeypatch.setattr(crossval, "_compiles_first", lambda operation: True)
    real_init = crossval._SideRows.__init__

    def broken(self, *args):
        real_init(self, *args)
        with open(os.path.join(self.tmp, "job.pickle"), "wb") as fh:
            fh.write(b"not a pickle")

    monkeypatch.setattr(crossval._SideRows, "__init__", broken)
    there = crossval.compare(mesh, "simplify", ratio=0.3, samples=500)
    assert [(r.name, r.faces, r.hausdorff_max) for r in there.rows] == \
        [(r.name, r.faces, r.hausdorff_max) for r in here.rows]
