"""Compile ahead on a first run, in a second process.

numba compiles one kernel at a time, when it is first called; on the first run after
installing (its on-disk cache empty) :func:`meshkit.simplify` and :func:`meshkit.remesh`
spend most of their time compiling their kernels, one after the other, on one core. On such a
run this module starts a second Python process that compiles the kernels of the operation's
later stages -- by running those stages on a tiny mesh of the same kind, so that numba sees
the same argument types -- while this process compiles the first ones. numba's cache hands the
work over: when this process reaches those stages it waits for the other process and loads
what it compiled. On two cores that takes a fifth to a third off the first run.

It never runs when the kernel that tells (the probe) is already compiled for these argument
types, in this process or in the cache (so never after the first run), nor inside such a
second process, nor under ``MESHKIT_COMPILE_AHEAD=0`` (batch workers, which already use the
cores) or ``NUMBA_DISABLE_JIT=1``. Anything going wrong in the second process only costs the
time it took: this process compiles whatever is still missing itself.
"""

import json
import os
import subprocess
import sys

#: Environment variable: ``0`` switches compiling ahead off (and is set in the second process).
ENV = "MESHKIT_COMPILE_AHEAD"


def cached(kernel, args):
    """True when numba has ``kernel`` compiled for the types of ``args``, in this process or
    in its on-disk cache (also True when that cannot be told: numba's internals moved)."""
    try:
        sig = tuple(kernel.typeof_pyval(a) for a in args)
        if sig in kernel.overloads:
            return True
        cache = kernel._cache
        key = cache._index_key(sig, kernel.targetctx.codegen())
        return key in cache._cache_file._load_index()
    except Exception:   # noqa: BLE001 - unknown: behave as on a warm cache
        return True


class Ahead:
    """The second process (or none): :meth:`wait` before the stages it compiles,
    :meth:`close` (also on leaving a ``with`` block) stops it if it is still running."""

    def __init__(self, proc=None):
        self.proc = proc

    def wait(self):
        """Wait for the second process to finish (at once when there is none)."""
        if self.proc is not None:
            try:
                self.proc.wait()
            finally:
                self.close()

    def close(self):
        """Stop the second process if it is still running."""
        proc, self.proc = self.proc, None
        if proc is not None and proc.poll() is None:
            proc.kill()
            proc.wait()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def start(stages, kind, probe, args):
    """Start the second process when ``probe`` is not compiled for the types of ``args`` yet:
    it calls ``stages`` ("module:function", the operation's function that runs its later
    stages on a tiny mesh) with the keyword arguments ``kind`` (booleans: which kind of mesh,
    so which specialization). Returns an :class:`Ahead` (without a process when not needed)."""
    if os.environ.get(ENV, "1") == "0" or os.environ.get("NUMBA_DISABLE_JIT", "0") != "0":
        return Ahead()
    if cached(probe, args):
        return Ahead()
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    code = ("import sys; sys.path.insert(0, sys.argv[1]); "
            "from meshkit._ahead import _child; _child(sys.argv[2], sys.argv[3])")
    try:
        proc = subprocess.Popen([sys.executable, "-c", code, root, stages, json.dumps(kind)],
                                stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                                stderr=subprocess.DEVNULL, env={**os.environ, ENV: "0"})
    except Exception:   # noqa: BLE001 - no second process: this one compiles everything
        return Ahead()
    return Ahead(proc)


def _child(stages, kind):
    """Entry point of the second process: ``stages`` ("module:function") called with the
    keyword arguments of the JSON object ``kind``."""
    import importlib

    module, function = stages.split(":")
    getattr(importlib.import_module(module), function)(**json.loads(kind))
