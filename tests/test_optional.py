"""Optional dependencies: the base install imports none of them, and a missing one is named
with the extra that provides it."""

import subprocess
import sys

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
