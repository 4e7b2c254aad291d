"""Compile ahead on a first run, in a second process.

numba compiles one kernel at a time, when it is first called; on the first run after
installing (its on-disk cache empty) :func:`meshkit.simplify` and :func:`meshkit.remesh`
spend most of their time compiling their kernels, one after the other, on one core. On such a
run this module starts a second Python process that compiles the kernels of the operation's
later stages -- by running those stages on a tiny mesh of the same kind, so that numba sees
the same argument types -- while this process compiles the first ones. numba's cache hands the
work over: when this process reaches those stages it waits for the other process and loads
what it compiled. On two cores that takes a fifth to a third off the first run.

It never runs when the kernel that tells (the probe, one the second process compiles) is
already compiled for these argument types, in this process or in the cache (so never after the
first run); nor inside such a second process or while another one of this process runs; nor
with fewer than two usable cores, in a frozen application or a host whose ``sys.executable``
is not a Python interpreter; nor under ``MESHKIT_COMPILE_AHEAD=0`` or ``NUMBA_DISABLE_JIT=1``,
nor inside :func:`off` (batch workers and Dask tasks, which already use the cores). Anything
going wrong in the second process only costs the time it took (at most :data:`WAIT_LIMIT`
seconds): this process compiles whatever is still missing itself. The second process exits
when this one dies.
"""

import contextlib
import contextvars
import json
import os
import signal
import subprocess
import sys
import threading

#: Environment variable: ``0`` switches compiling ahead off (and is set in the second process).
ENV = "MESHKIT_COMPILE_AHEAD"

#: Seconds this process waits for the second one at most (then stops it and compiles itself).
WAIT_LIMIT = 300.0

_OFF = contextvars.ContextVar("meshkit_compile_ahead_off", default=False)
_LOCK = threading.Lock()
_RUNNING = [0]      # second processes of this process now running (at most one)


@contextlib.contextmanager
def off():
    """No second process for the calls inside this block (this thread or task only)."""
    token = _OFF.set(True)
    try:
        yield
    finally:
        _OFF.reset(token)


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
        """Wait for the second process to finish (at once when there is none; at most
        :data:`WAIT_LIMIT` seconds, then it is stopped)."""
        if self.proc is not None:
            try:
                self.proc.wait(timeout=WAIT_LIMIT)
            except subprocess.TimeoutExpired:
                pass
            finally:
                self.close()

    def close(self):
        """Stop the second process if it is still running: an interrupt first (so numba
        removes its half-written cache files), a kill if it does not stop within 5 s."""
        proc, self.proc = self.proc, None
        if proc is None:
            return
        try:
            if proc.poll() is None:
                if os.name == "posix":
                    proc.send_signal(signal.SIGINT)
                    try:
                        proc.wait(timeout=5)
                    except subprocess.TimeoutExpired:
                        pass
                if proc.poll() is None:
                    proc.kill()
                    proc.wait()
        finally:
            with _LOCK:
                _RUNNING[0] -= 1

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def _usable():
    """Whether this process may start a second one at all."""
    if os.environ.get(ENV, "1") == "0" or os.environ.get("NUMBA_DISABLE_JIT", "0") != "0":
        return False
    if _OFF.get() or getattr(sys, "frozen", False):
        return False
    exe = os.path.basename(sys.executable or "").lower()
    if not exe.startswith(("python", "pypy")):
        return False
    try:
        cores = len(os.sched_getaffinity(0))
    except AttributeError:      # not on Linux
        cores = os.cpu_count() or 1
    return cores >= 2


def start(stages, kind, probe, args):
    """Start the second process when ``probe`` (a kernel the second process compiles) is not
    compiled for the types of ``args`` yet: it calls ``stages`` ("module:function", the
    operation's function that runs its later stages on a tiny mesh) with the keyword arguments
    ``kind`` (booleans: which kind of mesh, so which specialization). Returns an
    :class:`Ahead` (without a process when not needed)."""
    if not _usable() or cached(probe, args):
        return Ahead()
    with _LOCK:
        if _RUNNING[0]:
            return Ahead()
        _RUNNING[0] += 1
    # the child's sys.path is this process's (not its working directory first, as -c would
    # have it); it stops when this process is gone
    code = ("import sys; sys.path[:] = sys.argv[1].split(chr(10)); "
            "from meshkit._ahead import _child; _child(sys.argv[2], sys.argv[3], sys.argv[4])")
    try:
        proc = subprocess.Popen([sys.executable, "-c", code, "\n".join(sys.path), stages,
                                 json.dumps(kind), str(os.getpid())],
                                stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                                stderr=subprocess.DEVNULL, env={**os.environ, ENV: "0"})
    except Exception:   # noqa: BLE001 - no second process: this one compiles everything
        with _LOCK:
            _RUNNING[0] -= 1
        return Ahead()
    return Ahead(proc)


def _watch_parent(parent):
    """Exit this (second) process when ``parent`` is gone."""
    import time

    while os.getppid() == parent:
        time.sleep(0.5)
    os._exit(1)


def _child(stages, kind, parent):
    """Entry point of the second process: ``stages`` ("module:function") called with the
    keyword arguments of the JSON object ``kind``; exits early if process ``parent`` dies."""
    import importlib

    threading.Thread(target=_watch_parent, args=(int(parent),), daemon=True).start()
    module, function = stages.split(":")
    getattr(importlib.import_module(module), function)(**json.loads(kind))
