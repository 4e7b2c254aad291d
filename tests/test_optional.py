"""Optional dependencies: the base install imports none of them, and a missing one is named
with the extra that provides it."""

import subprocess
import sys
from pathlib import Path

import pytest

import meshkit as mk
from meshkit._optional import MissingDependencyError, missing_message, require

OPTIONAL = ["pyvista", "vtk", "matplotlib", "pymeshlab", "fast_simplification", "trimesh"]


def test_importing_meshkit_and_its_cli_loads_no_optional_library():
    code = ("import sys, meshkit, meshkit.interop, meshkit_cli.main as m\n"
            "m.build_parser()\n"
            f"print([n for n in {OPTIONAL!r} if n in sys.modules])")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip() == "[]"


def test_missing_message_names_the_extra():
    assert (missing_message("pyvista", "meshkit view")
            == 'meshkit view needs pyvista: pip install "meshkit[viz]"')
    assert missing_message("pymeshlab", "x") == 'x needs pymeshlab: pip install "meshkit[compare]"'
    assert missing_message("fast_simplification.core", "x").endswith('"meshkit[compare]"')
    assert missing_message("igl", "x") == "x needs igl: pip install libigl"


def test_require_imports_or_raises_a_meshkit_error(monkeypatch):
    assert require("numpy", "x").__name__ == "numpy"
    monkeypatch.setitem(sys.modules, "trimesh", None)      # as if it were not installed
    with pytest.raises(MissingDependencyError, match=r'pip install "meshkit\[compare\]"') as e:
        mk.interop.to_trimesh(mk.shapes.icosphere(1))
    assert isinstance(e.value, mk.MeshkitError) and isinstance(e.value, ImportError)
    monkeypatch.setitem(sys.modules, "pyvista", None)
    with pytest.raises(MissingDependencyError, match="meshkit.viz needs pyvista"):
        mk.viz.screenshot(mk.shapes.icosphere(1), "unused.png")


# A library call whose extra is missing raises MissingDependencyError naming the extra. Each
# case runs in a fresh interpreter where the module is blocked (a None entry in sys.modules
# makes its import fail as if it were not installed), so nothing was imported before.
_MESH = "m = mk.shapes.icosphere(1)\n"
_CALLS = {
    "crossval pymeshlab": ("pymeshlab", "compare",
                           _MESH + "mk.crossval.compare(m, 'simplify', against='pymeshlab', "
                                   "ratio=0.5, samples=100)"),
    "crossval trimesh": ("trimesh", "compare",
                         _MESH + "mk.crossval.compare(m, 'loop', against='trimesh', samples=100)"),
    "crossval fast_simplification": (
        "fast_simplification", "compare",
        _MESH + "mk.crossval.compare(m, 'simplify', against='fast-simplification', ratio=0.5, "
                "samples=100)"),
    # the adapters themselves (reached when a library is found but fails to import)
    "crossval adapter": ("pymeshlab", "compare",
                         _MESH + "from meshkit.crossval import ADAPTERS, Job\n"
                                 "v, f = m.to_faces()\n"
                                 "ADAPTERS[('remesh', 'pymeshlab')](Job(m, v, f, "
                                 "{'edge_length': 0.1, 'iterations': 1}))"),
    "texture plot": ("matplotlib", "viz",
                     "m = mk.read('data/sphere_uv.obj')\n"
                     "mk.uv_footprint(m, texture_size=64).plot(OUT + '/hist.png')"),
    "batch distributed": ("distributed", "dask",
                          "mk.batch.run(['data/grid_open.obj'], 'info', out_dir=OUT + '/b', "
                          "scheduler='local', progress=False)"),
    "batch dask": ("dask", "dask",
                   "mk.batch.run(['data/grid_open.obj'], 'info', out_dir=OUT + '/b', "
                   "scheduler='local', progress=False)"),
    "batch fsspec": ("fsspec", "dask",
                     "mk.batch.run(['s3://no-bucket/*.obj'], 'info', out_dir=OUT + '/b', "
                     "progress=False)"),
}


@pytest.mark.parametrize("case", sorted(_CALLS))
def test_library_call_without_its_extra_names_the_extra(case, tmp_path):
    module, extra, call = _CALLS[case]
    code = (f"import sys\nsys.modules[{module!r}] = None\n"
            "import meshkit as mk\n"
            "from meshkit._optional import MissingDependencyError\n"
            f"OUT = {str(tmp_path)!r}\n"
            "try:\n" + "".join(f"    {line}\n" for line in call.splitlines()) +
            "except MissingDependencyError as exc:\n"
            "    print('MissingDependencyError:', exc)\n"
            "else:\n"
            "    print('no error')\n")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                       cwd=Path(__file__).resolve().parents[1])
    assert r.returncode == 0, r.stderr                   # no other exception escaped
    assert r.stdout.startswith("MissingDependencyError:"), r.stdout
    assert f'pip install "meshkit[{extra}]"' in r.stdout
    assert list(tmp_path.iterdir()) == []                # refused before writing anything
