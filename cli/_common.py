"""Shared plumbing of the subcommands: error reporting, timing, JSON output."""

import json
import os
import sys
import time
from contextlib import contextmanager

import numpy as np


class UsageError(Exception):
    """Bad combination of arguments (exit code 2)."""


class Terminated(BaseException):
    """SIGTERM arrived (exit code 143). A BaseException, like KeyboardInterrupt, so that no
    ``except Exception`` swallows it and every ``finally`` (mk.write's temp-file removal) runs."""


def check_output(path):
    """Refuse an output path before any work: an unknown extension is bad usage (exit 2); a
    missing or unwritable directory, or a directory given as OUT, is an error naming the
    path (exit 1)."""
    from pathlib import Path

    from meshkit.io import FORMATS, check_writable

    import os

    if os.path.isdir(path):
        check_writable(path)   # "is a directory", naming the path
    ext = Path(path).suffix.lstrip(".").lower()
    if ext not in FORMATS:
        raise UsageError(f"OUT {path}: unknown mesh format {ext!r}; use "
                         f"{', '.join('.' + f for f in FORMATS)}")
    check_writable(path)


def check_library_options(check, names, **options):
    """Run a library option validator (``check_options`` of meshkit.simplify, meshkit.remesh,
    meshkit.subdivision, or ``OptionSpec.check``) with the command's flag names; a bad value
    is bad usage (exit 2)."""
    from meshkit.errors import InvalidInputError

    try:
        check(names=names, **options)
    except InvalidInputError as exc:
        raise UsageError(str(exc)) from None


def library_defaults(function):
    """The keyword defaults of a library function (its signature): the CLI's defaults are
    the library's, written once."""
    from meshkit._options import defaults

    return defaults(function)


def check_samples(samples):
    """Refuse a bad ``--samples`` with the rule of :func:`meshkit.crossval.compare`'s
    ``samples`` option (bad usage, exit 2)."""
    from meshkit.crossval import OPTIONS

    check_library_options(lambda names, **kw: OPTIONS.check(kw, names), {"samples": "--samples"},
                          samples=samples)


def add_repair(parser):
    parser.add_argument("--repair", action="store_true",
                        help="cut open non-manifold edges and split non-manifold vertices "
                             "instead of refusing the input")


def read_mesh(path, repair=False, kernels=()):
    """Read a mesh for a command that goes on to use ``kernels`` (see :func:`compile_notice`)."""
    import meshkit as mk

    compile_notice(*kernels)
    return mk.read(path, repair=repair)


# kernels whose first use compiles for a while (module of meshkit._kernels, function): reading
# a mesh builds it, the commands add theirs
_READ_KERNELS = (("build", "assemble"), ("build", "pair_halfedges"))


def compile_notice(*kernels):
    """On a terminal, say so before numba compiles kernels (the first run after installing:
    numba's on-disk cache is empty; docs/guide.md, "First run", says how long); silent when
    they are cached or stderr is not a terminal. ``kernels``: (module, function) pairs of
    meshkit._kernels."""
    if not sys.stderr.isatty():
        return
    try:
        cold = any(_needs_compiling(m, f) for m, f in _READ_KERNELS + tuple(kernels))
    except Exception:   # noqa: BLE001 - numba internals moved: just say nothing
        return
    if cold:
        print("meshkit: compiling numba kernels (first run only, cached afterwards; see "
              "docs/guide.md, 'First run') ...", file=sys.stderr, flush=True)


def _needs_compiling(module, function):
    import importlib

    kernel = getattr(importlib.import_module(f"meshkit._kernels.{module}"), function)
    index = kernel._cache._cache_file._index_path
    return not os.path.exists(index)


def emit_json(obj):
    json.dump(obj, sys.stdout, indent=2, default=_json_default)
    sys.stdout.write("\n")


def _json_default(o):
    if isinstance(o, np.integer):
        return int(o)
    if isinstance(o, np.floating):
        return float(o)
    if isinstance(o, np.ndarray):
        return o.tolist()
    raise TypeError(f"not JSON serializable: {type(o).__name__}")


@contextmanager
def timed():
    t = {"start": time.perf_counter()}
    yield t
    t["seconds"] = time.perf_counter() - t["start"]


def debug():
    return os.environ.get("MESHKIT_DEBUG", "") not in ("", "0")


def progress(total, desc, enabled=True):
    """A tqdm progress bar on stderr; silent when stderr is not a terminal (logs, pipes)."""
    from tqdm import tqdm

    return tqdm(total=total, desc=desc, file=sys.stderr, disable=None if enabled else True,
                leave=False, dynamic_ncols=True)
