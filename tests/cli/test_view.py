"""meshkit view and python -m meshkit: off-screen PNGs, one-line errors without a display or
without PyVista."""

import os
import subprocess
import sys

import numpy as np
import pytest

from ..conftest import BUNDLED


def run(*args, env=None, module="meshkit_cli.main", prelude=None):
    if prelude is None:
        cmd = [sys.executable, "-m", module, *map(str, args)]
    else:
        code = (f"{prelude}\nimport sys\nfrom meshkit_cli.main import main\n"
                f"sys.exit(main({[str(a) for a in args]!r}))")
        cmd = [sys.executable, "-c", code]
    return subprocess.run(cmd, capture_output=True, text=True, env=env)


def _no_display_env():
    env = dict(os.environ)
    env.pop("DISPLAY", None)
    env.pop("WAYLAND_DISPLAY", None)
    return env


def test_view_screenshot_writes_a_png(tmp_path):
    pytest.importorskip("pyvista")
    out = tmp_path / "torus.png"
    r = run("view", BUNDLED / "grid_open.obj", "--edges", "--screenshot", out,
            "--window-size", "320x240", env=_no_display_env())
    assert r.returncode == 0, r.stderr
    data = out.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 2000
    assert "20 boundary edges" in r.stdout and f"wrote {out}" in r.stdout
    assert r.stderr == ""                             # no VTK warnings
    assert sorted(p.name for p in tmp_path.iterdir()) == ["torus.png"]


def test_view_two_meshes_by_distance_and_highlight_off(tmp_path):
    mi = pytest.importorskip("matplotlib.image")
    a, b = tmp_path / "a.png", tmp_path / "b.png"
    cube = BUNDLED / "cube_creases.obj"
    r = run("view", cube, cube, "--scalars", "distance", "--screenshot", a,
            "--window-size", "400x200")
    assert r.returncode == 0, r.stderr
    assert r.stdout.count("5 crease edges") == 2
    r = run("view", cube, cube, "--scalars", "distance", "--screenshot", b,
            "--window-size", "400x200", "--no-highlight")
    assert r.returncode == 0, r.stderr
    assert not np.array_equal(mi.imread(str(a)), mi.imread(str(b)))


def test_view_without_display_or_screenshot_is_one_error_line():
    pytest.importorskip("pyvista")
    r = run("view", BUNDLED / "cube_creases.obj", env=_no_display_env())
    assert r.returncode == 1
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: meshkit view: no display")
    assert "--screenshot" in lines[0]


def test_view_without_pyvista_is_one_error_line(tmp_path):
    # a None entry in sys.modules makes `import pyvista` fail as if it were not installed
    r = run("view", BUNDLED / "cube_creases.obj", "--screenshot", tmp_path / "x.png",
            prelude="import sys; sys.modules['pyvista'] = None")
    assert r.returncode == 1
    assert r.stderr.strip().splitlines() == [
        'error: meshkit view needs pyvista: pip install "meshkit[viz]"']
    assert list(tmp_path.iterdir()) == []


def test_missing_optional_library_in_any_command_names_the_extra(tmp_path):
    # compare imports pymeshlab inside meshkit.crossval; main() turns that into the hint
    r = run("compare", BUNDLED / "cube_creases.obj", "--against", "pymeshlab", "--ratio", "0.5",
            prelude="import sys; sys.modules['pymeshlab'] = None")
    assert r.returncode == 1
    assert r.stderr.strip().splitlines() == [
        'error: meshkit compare needs pymeshlab: pip install "meshkit[compare]"']


@pytest.mark.parametrize("args, code, text", [
    (["--screenshot", "x.jpg"], 2, ".png"),
    (["--window-size", "big"], 2, "WIDTHxHEIGHT"),
    (["--scalars", "distance", "--screenshot", "x.png"], 2, "two meshes"),
    (["--scalars", "nope", "--screenshot", "OUT/x.png"], 1, "choose one of"),
    (["--screenshot", "no/such/dir/x.png"], 1, "does not exist"),
])
def test_view_bad_arguments(tmp_path, args, code, text):
    pytest.importorskip("pyvista")
    args = [str(tmp_path / a[4:]) if a.startswith("OUT/") else a for a in args]
    r = run("view", BUNDLED / "cube_creases.obj", *args)
    assert r.returncode == code, r.stderr
    assert text in r.stderr and "Traceback" not in r.stderr


def test_python_dash_m_meshkit_is_the_meshkit_command():
    r = run("--help", module="meshkit")
    ref = run("--help")
    assert r.returncode == 0 and r.stdout == ref.stdout
    for name in ("view", "demo", "simplify", "remesh"):
        assert name in r.stdout
    r = run("info", BUNDLED / "nope.obj", module="meshkit")
    assert r.returncode == 1 and r.stderr.startswith("error: ")


def test_view_screenshot_unwritable_names_the_users_path(tmp_path):
    """The error names the path given, never the temporary file; nothing is left behind."""
    pytest.importorskip("pyvista")
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o555)
    try:
        for out in (ro / "x.png", "/proc/x.png"):
            if os.access(os.path.dirname(str(out)), os.W_OK):
                continue                                 # root: the folder is writable
            r = run("view", BUNDLED / "grid_open.obj", "--screenshot", out,
                    "--window-size", "64x48", env=_no_display_env())
            assert r.returncode == 1, r.stderr
            assert r.stderr.startswith(f"error: {out}: cannot write") and ".tmp" not in r.stderr
        assert os.listdir(ro) == []
    finally:
        ro.chmod(0o755)


def test_view_min_angle_on_quads_no_numpy_warning(tmp_path):
    """min-angle is undefined on quads (all NaN): drawn in the NaN colour, no RuntimeWarning."""
    pytest.importorskip("pyvista")
    out = tmp_path / "q.png"
    env = _no_display_env()
    env["PYTHONWARNINGS"] = "default"
    r = run("view", BUNDLED / "cube_creases.obj", "--scalars", "min-angle", "--screenshot", out,
            "--window-size", "160x120", env=env)
    assert r.returncode == 0, r.stderr
    assert "RuntimeWarning" not in r.stderr and r.stderr == "", r.stderr
    assert out.read_bytes()[:4] == b"\x89PNG"
