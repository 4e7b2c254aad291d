"""The CLI says so on a terminal before numba compiles (first run after installing), and only
then."""

import io
import os
import subprocess
import sys

import meshkit as mk
from meshkit_cli import _common


def test_an_empty_numba_cache_is_detected(tmp_path):
    code = ("from meshkit_cli._common import _needs_compiling as n; "
            "print(n('qem', 'collapse_loop'), n('build', 'assemble'))")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                       env=dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path)))
    assert r.returncode == 0, r.stderr
    assert r.stdout.split() == ["True", "True"]


def test_compiled_kernels_are_not_announced():
    mk.simplify(mk.shapes.icosphere(1), ratio=0.5)      # compiles or loads the kernels
    assert not _common._needs_compiling("qem", "collapse_loop")
    assert not _common._needs_compiling("build", "assemble")


class _Terminal(io.StringIO):
    def isatty(self):
        return True


def test_notice_only_on_a_terminal_and_only_when_cold(monkeypatch):
    for tty, cold, expect in [(True, True, 1), (True, False, 0), (False, True, 0)]:
        err = _Terminal() if tty else io.StringIO()
        monkeypatch.setattr(sys, "stderr", err)
        monkeypatch.setattr(_common, "_needs_compiling", lambda m, f, cold=cold: cold)
        _common.compile_notice(("qem", "collapse_loop"))
        assert err.getvalue().count("compiling numba kernels") == expect
