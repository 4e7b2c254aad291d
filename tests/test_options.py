"""The one option validator of subdivide, simplify, remesh and compare (meshkit/_options.py).

Every bad value is refused with InvalidInputError naming the option and showing the value,
before any kernel module (or numba) is imported; the CLI refuses the same values as bad usage
(exit 2, ``error: <flag> ...``) and takes its defaults from the library's signatures.
"""

import inspect
import math
import pickle
import subprocess
import sys

import numpy as np
import pytest

import meshkit as mk
from meshkit import crossval, shapes

from .conftest import BUNDLED

NAN, INF = float("nan"), float("inf")

# (option, bad value) per function; every row must raise InvalidInputError naming the option
SIMPLIFY_BAD = [
    ("ratio", True), ("ratio", "0.5"), ("ratio", NAN), ("ratio", INF), ("ratio", -1),
    ("ratio", 0.0), ("ratio", 1.5), ("ratio", [0.5]),
    ("target_faces", True), ("target_faces", "10"), ("target_faces", NAN),
    ("target_faces", INF), ("target_faces", -1), ("target_faces", 2.5),
    ("max_error", False), ("max_error", "1e-3"), ("max_error", NAN), ("max_error", -1),
    ("placement", "best"), ("placement", 1), ("placement", None),
    ("max_normal_deviation", True), ("max_normal_deviation", "60"),
    ("max_normal_deviation", NAN), ("max_normal_deviation", INF),
    ("max_normal_deviation", -1), ("max_normal_deviation", 0), ("max_normal_deviation", 181),
    ("min_quality", True), ("min_quality", "0.1"), ("min_quality", NAN), ("min_quality", -1),
    ("min_quality", 1.0),
    ("soft_quality", True), ("soft_quality", "0.3"), ("soft_quality", NAN),
    ("soft_quality", -1), ("soft_quality", 1.5),
    ("boundary_weight", True), ("boundary_weight", "10"), ("boundary_weight", NAN),
    ("boundary_weight", INF), ("boundary_weight", -1),
    ("preserve_boundary", 1), ("preserve_boundary", "no"), ("preserve_creases", None),
    ("preserve_seams", 0.0),
    ("progress", 3), ("return_report", "yes"),
]
REMESH_BAD = [
    ("edge_length", True), ("edge_length", "0.1"), ("edge_length", NAN), ("edge_length", INF),
    ("edge_length", -1), ("edge_length", 0), ("edge_length", 1e-9),
    ("iterations", True), ("iterations", "10"), ("iterations", NAN), ("iterations", INF),
    ("iterations", -1), ("iterations", 1.5), ("iterations", None),
    ("feature_angle", True), ("feature_angle", "40"), ("feature_angle", NAN),
    ("feature_angle", INF), ("feature_angle", -1), ("feature_angle", 0),
    ("feature_angle", 180),
    ("preserve_boundary", 1), ("preserve_creases", "yes"), ("project", None),
    ("adaptive", 1.0), ("progress", "bar"), ("return_report", 0),
]
SUBDIVIDE_BAD = [
    ("scheme", "butterfly"), ("scheme", 1), ("scheme", None),
    ("levels", True), ("levels", "2"), ("levels", NAN), ("levels", INF), ("levels", -1),
    ("levels", 1.5), ("levels", None),
    ("weights", "cubic"), ("weights", None), ("boundary", "none"), ("boundary", True),
    ("crease_rule", "sharp"),
    ("feature_angle", True), ("feature_angle", "40"), ("feature_angle", NAN),
    ("feature_angle", INF), ("feature_angle", -1), ("feature_angle", 0),
    ("feature_angle", 180),
    ("return_operator", 1), ("progress", 5),
]
# compare: its own options, then the operation's (the operation's own rules)
COMPARE_BAD = [
    ("simplify", "operation", "smooth"), ("simplify", "operation", None),
    ("simplify", "samples", True), ("simplify", "samples", "100"), ("simplify", "samples", NAN),
    ("simplify", "samples", -1), ("simplify", "samples", 2.5),
    ("simplify", "against", 3), ("simplify", "against", "blender"),
    ("simplify", "ratio", True), ("simplify", "ratio", "0.5"), ("simplify", "ratio", NAN),
    ("simplify", "ratio", -1), ("simplify", "placement", "best"),
    ("simplify", "min_quality", INF), ("simplify", "preserve_boundary", 1),
    ("remesh", "edge_length", True), ("remesh", "edge_length", "0.1"),
    ("remesh", "edge_length", INF), ("remesh", "iterations", -1), ("remesh", "iterations", True),
    ("remesh", "feature_angle", NAN), ("remesh", "project", "no"),
    ("loop", "levels", True), ("loop", "levels", "1"), ("loop", "levels", -1),
    ("loop", "boundary", "none"), ("catmull-clark", "crease_rule", "sharp"),
    ("catmull-clark", "feature_angle", 180), ("catmull-clark", "feature_angle", "40"),
]


def _refused(call, option, value):
    with pytest.raises(mk.InvalidInputError) as exc:
        call()
    msg = str(exc.value)
    assert exc.value.option == option, msg
    assert option in msg, msg
    # the value it got is shown (NaN as nan; strings quoted)
    shown = "nan" if isinstance(value, float) and math.isnan(value) else (
        repr(value) if not isinstance(value, (int, float)) or isinstance(value, bool)
        else None)
    if shown is not None and option not in ("against",) and "give" not in msg:
        assert shown in msg, msg
    return msg


@pytest.fixture(scope="module")
def sphere():
    return shapes.icosphere(1)


@pytest.mark.parametrize("option,value", SIMPLIFY_BAD)
def test_simplify_refuses(sphere, option, value):
    kw = {"ratio": 0.5} if option not in ("ratio", "target_faces") else {}
    kw[option] = value
    _refused(lambda: mk.simplify(sphere, **kw), option, value)


@pytest.mark.parametrize("option,value", REMESH_BAD)
def test_remesh_refuses(sphere, option, value):
    _refused(lambda: mk.remesh(sphere, **{option: value}), option, value)


@pytest.mark.parametrize("option,value", SUBDIVIDE_BAD)
def test_subdivide_refuses(sphere, option, value):
    _refused(lambda: mk.subdivide(sphere, **{option: value}), option, value)


@pytest.mark.parametrize("operation,option,value", COMPARE_BAD)
def test_compare_refuses(sphere, operation, option, value):
    kw = {"ratio": 0.5} if operation == "simplify" and option != "ratio" else {}
    kw[option] = value
    if option == "operation":
        kw["operation"] = value
        call = (lambda: crossval.compare(sphere, **kw))
    else:
        call = (lambda: crossval.compare(sphere, operation, **kw))
    _refused(call, option, value)


def test_unknown_options_are_refused(sphere):
    for call in (lambda: mk.simplify(sphere, ratio=0.5, ratoi=0.1),
                 lambda: mk.remesh(sphere, edge_lenght=0.1)):
        with pytest.raises(TypeError):     # Python's own: the signatures are keyword-only
            call()
    from meshkit.simplify import check_options

    with pytest.raises(mk.InvalidInputError, match="takes no option 'ratoi'"):
        check_options(ratio=0.5, ratoi=0.1)
    with pytest.raises(mk.InvalidInputError, match="no parameter 'ratio'"):
        crossval.compare(sphere, "loop", ratio=0.5)


def test_good_values_of_every_kind_are_accepted(sphere):
    # numpy scalars and integral floats are numbers; numpy bools are flags; aliases resolve
    out = mk.simplify(sphere, target_faces=np.int64(40), min_quality=np.float32(0.1),
                      preserve_boundary=np.bool_(True), soft_quality=0)
    assert out.n_faces == 40
    assert mk.remesh(sphere, iterations=2.0, edge_length=np.float64(0.5)).n_faces > 0
    assert mk.subdivide(sphere, "Catmull Clark", np.int32(1)).n_faces == 3 * 80
    # the kernel order does not depend on how a value was spelled
    a = mk.simplify(sphere, ratio=0.5)
    b = mk.simplify(sphere, ratio=np.float64(0.5), max_normal_deviation=60)
    np.testing.assert_array_equal(a.positions, b.positions)


def test_soft_quality_is_an_option_that_matters():
    # the default reproduces the fixed 0.3 it replaces; another value changes the order
    m = mk.read(BUNDLED / "bumpy_torus.obj")
    default = mk.simplify(m, ratio=0.1)
    same = mk.simplify(m, ratio=0.1, soft_quality=0.3)
    np.testing.assert_array_equal(default.positions, same.positions)
    off = mk.simplify(m, ratio=0.1, soft_quality=0.0)
    assert off.n_faces == default.n_faces
    assert off.positions.shape != default.positions.shape or \
        not np.array_equal(off.positions, default.positions)


# -- validation comes before any kernel import ----------------------------------------------

_FRESH = r"""
import pickle, sys
mesh = pickle.loads(sys.stdin.buffer.read())
import meshkit as mk
from meshkit import crossval
calls = {
    "simplify": lambda: mk.simplify(mesh, ratio=True),
    "remesh": lambda: mk.remesh(mesh, edge_length="0.1"),
    "subdivide": lambda: mk.subdivide(mesh, "loop", float("nan")),
    "compare": lambda: crossval.compare(mesh, "simplify", ratio=0.5, samples=-1),
    "compare-remesh": lambda: crossval.compare(mesh, "remesh", iterations=True),
}
call = calls[sys.argv[1]]
try:
    call()
except mk.InvalidInputError as exc:
    print("refused:", exc.option)
loaded = sorted(m for m in sys.modules
                if m == "numba" or m.startswith("numba.")
                or (m.startswith("meshkit._kernels.")
                    # the numba-free vocabulary Mesh itself uses (status codes, counts slots)
                    and m not in ("meshkit._kernels.layout", "meshkit._kernels.status")))
print("loaded:", loaded)
"""


@pytest.mark.parametrize("function,option", [
    ("simplify", "ratio"), ("remesh", "edge_length"), ("subdivide", "levels"),
    ("compare", "samples"), ("compare-remesh", "iterations")])
def test_bad_options_refused_before_any_kernel_import(function, option):
    mesh = shapes.icosphere(1)          # built here; the fresh process only unpickles it
    r = subprocess.run([sys.executable, "-c", _FRESH, function], input=pickle.dumps(mesh),
                       capture_output=True, cwd=str(BUNDLED.parent))
    out = r.stdout.decode()
    assert r.returncode == 0, r.stderr.decode()
    assert f"refused: {option}" in out, out
    assert "loaded: []" in out, out


# -- the CLI: same rules, bad usage, library defaults --------------------------------------

def _cli(*args):
    return subprocess.run([sys.executable, "-m", "meshkit_cli.main", *map(str, args)],
                          capture_output=True, text=True)


TORUS = BUNDLED / "bumpy_torus.obj"
CLI_BAD = [
    (["simplify", TORUS, "{out}", "--ratio", "nan"], "--ratio"),
    (["simplify", TORUS, "{out}", "--ratio", "-1"], "--ratio"),
    (["simplify", TORUS, "{out}", "--ratio", "inf"], "--ratio"),
    (["simplify", TORUS, "{out}", "--faces", "-1"], "--faces"),
    (["simplify", TORUS, "{out}", "--max-error", "nan"], "--max-error"),
    (["simplify", TORUS, "{out}", "--ratio", "0.5", "--min-quality", "nan"], "--min-quality"),
    (["simplify", TORUS, "{out}", "--ratio", "0.5", "--max-normal-deviation", "inf"],
     "--max-normal-deviation"),
    (["simplify", TORUS, "{out}", "--ratio", "0.5", "--soft-quality", "-1"], "--soft-quality"),
    (["simplify", TORUS, "{out}", "--ratio", "0.5", "--samples", "-1"], "--samples"),
    (["remesh", TORUS, "{out}", "--edge-length", "nan"], "--edge-length"),
    (["remesh", TORUS, "{out}", "--edge-length", "inf"], "--edge-length"),
    (["remesh", TORUS, "{out}", "--edge-length", "-1"], "--edge-length"),
    (["remesh", TORUS, "{out}", "--iterations", "-1"], "--iterations"),
    (["remesh", TORUS, "{out}", "--feature-angle", "nan"], "--feature-angle"),
    (["remesh", TORUS, "{out}", "--feature-angle", "180"], "--feature-angle"),
    (["subdivide", TORUS, "{out}", "--levels", "-1"], "--levels"),
    (["subdivide", TORUS, "{out}", "--feature-angle", "inf"], "--feature-angle"),
    (["compare", TORUS, "--operation", "simplify", "--ratio", "nan"], "--ratio"),
    (["compare", TORUS, "--operation", "simplify", "--ratio", "0.5", "--samples", "-1"],
     "--samples"),
    (["compare", TORUS, "--operation", "remesh", "--iterations", "-1"], "--iterations"),
    (["compare", TORUS, "--operation", "remesh", "--edge-length", "nan"], "--edge-length"),
    (["compare", TORUS, "--operation", "loop", "--levels", "-1"], "--levels"),
    (["compare", TORUS, "--operation", "loop", "--feature-angle", "0"], "--feature-angle"),
]


@pytest.mark.parametrize("argv,flag", CLI_BAD, ids=[" ".join(map(str, a[3:])) + " " + a[0]
                                                   for a, _ in CLI_BAD])
def test_cli_bad_values_are_bad_usage(tmp_path, argv, flag):
    out = tmp_path / "o.obj"
    r = _cli(*[str(a).format(out=out) for a in argv])
    last = r.stderr.strip().splitlines()[-1]
    assert r.returncode == 2, r.stderr
    assert f"error: {flag} must " in last, last
    assert "Traceback" not in r.stderr and not out.exists()


@pytest.mark.parametrize("argv", [
    ["simplify", TORUS, "o.obj", "--ratio", "0.5", "--placement", "best"],
    ["subdivide", TORUS, "o.obj", "--scheme", "butterfly"],
    ["subdivide", TORUS, "o.obj", "--levels", "1.5"],
    ["remesh", TORUS, "o.obj", "--iterations", "true"],
    ["compare", TORUS, "--operation", "smooth"],
])
def test_cli_unknown_choices_and_types_are_bad_usage(argv):
    r = _cli(*argv)
    assert r.returncode == 2 and "error:" in r.stderr.strip().splitlines()[-1], r.stderr


def test_cli_bad_option_refused_before_any_kernel_import(tmp_path):
    code = ("import sys\nfrom meshkit_cli.main import main\n"
            "try:\n    main(sys.argv[1:])\nexcept SystemExit as e:\n    print('exit', e.code)\n"
            "print('loaded:', sorted(m for m in sys.modules if m == 'numba' or "
            "(m.startswith('meshkit._kernels.') and m not in "
            "('meshkit._kernels.layout', 'meshkit._kernels.status'))))\n")
    for argv in (["simplify", TORUS, tmp_path / "o.obj", "--ratio", "2"],
                 ["remesh", TORUS, tmp_path / "o.obj", "--edge-length", "nan"],
                 ["subdivide", TORUS, tmp_path / "o.obj", "--levels", "-1"],
                 ["compare", TORUS, "--operation", "simplify", "--ratio", "0"]):
        r = subprocess.run([sys.executable, "-c", code, *map(str, argv)], capture_output=True,
                           text=True)
        assert "exit 2" in r.stdout and "loaded: []" in r.stdout, (argv, r.stdout, r.stderr)


def _parse(*argv):
    from meshkit_cli.main import build_parser

    return build_parser().parse_args([str(a) for a in argv])


def _signature_defaults(function):
    return {n: p.default for n, p in inspect.signature(function).parameters.items()
            if p.default is not inspect.Parameter.empty}


def test_cli_defaults_are_the_library_defaults():
    s = _signature_defaults(mk.simplify)
    a = _parse("simplify", "a.obj", "b.obj", "--ratio", "0.5")
    for opt in ("placement", "max_normal_deviation", "min_quality", "soft_quality",
                "preserve_boundary", "preserve_creases"):
        assert getattr(a, opt) == s[opt], opt
    assert a.samples == _signature_defaults(crossval.simplification_error)["samples"]
    r = _signature_defaults(mk.remesh)
    a = _parse("remesh", "a.obj", "b.obj")
    for opt in ("edge_length", "iterations", "feature_angle", "adaptive", "preserve_boundary",
                "project"):
        assert getattr(a, opt) == r[opt], opt
    d = _signature_defaults(mk.subdivide)
    a = _parse("subdivide", "a.obj", "b.obj")
    for opt in ("levels", "weights", "boundary", "crease_rule", "feature_angle"):
        assert getattr(a, opt) == d[opt], opt
    # the command's own choice, documented: Catmull-Clark takes any polygons
    assert a.scheme == "catmull-clark" != d["scheme"]
    c = _signature_defaults(crossval.compare)
    a = _parse("compare", "a.obj")
    assert (a.operation, a.samples) == (c["operation"], c["samples"])


def test_cli_help_shows_the_library_defaults():
    s = _signature_defaults(mk.simplify)
    text = " ".join(_cli("simplify", "--help").stdout.split())
    for value in (s["min_quality"], s["soft_quality"], s["max_normal_deviation"],
                  s["placement"]):
        assert f"default: {value}" in text, value
    text = " ".join(_cli("remesh", "--help").stdout.split())
    assert f"default: {_signature_defaults(mk.remesh)['iterations']}" in text
    text = " ".join(_cli("subdivide", "--help").stdout.split())
    d = _signature_defaults(mk.subdivide)
    for value in (d["levels"], d["weights"], d["boundary"], d["crease_rule"]):
        assert f"default: {value}" in text, value
    text = " ".join(_cli("compare", "--help").stdout.split())
    assert f"default: {_signature_defaults(crossval.compare)['samples']}" in text
    assert f"iterations (default: {_signature_defaults(mk.remesh)['iterations']})" in text


# -- the docs' option tables list the signatures' options and defaults ------------------------

def _table_rows(doc, heading="## Options"):
    text = (BUNDLED.parent / "docs" / doc).read_text()
    section = text.split(heading, 1)[1].split("\n## ", 1)[0]
    rows = {}
    for line in section.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if line.startswith("| `") and cells:
            rows[cells[0].strip("`")] = cells
    return rows


def _matches(cell, default):
    cell = cell.strip().strip("`")
    if default is None:
        return cell in ("", "None") or not cell[:1].isdigit()
    if isinstance(default, bool):
        return cell == str(default)
    if isinstance(default, (int, float)):
        try:
            return float(cell) == default
        except ValueError:
            return False
    return cell.strip('"') == default


@pytest.mark.parametrize("doc,function,column", [
    ("simplification.md", mk.simplify, 2), ("remeshing.md", mk.remesh, 2),
    ("subdivision.md", mk.subdivide, None)])
def test_docs_option_tables_match_the_signatures(doc, function, column):
    rows = _table_rows(doc)
    params = {n: p.default for n, p in inspect.signature(function).parameters.items()
              if n != "mesh"}
    assert set(rows) == set(params), (doc, set(rows) ^ set(params))
    for name, default in params.items():
        if column is not None:
            assert _matches(rows[name][column], default), (doc, name, rows[name][column])
        elif isinstance(default, str):
            assert f'"{default}"' in rows[name][1] and "(default)" in rows[name][1], name
