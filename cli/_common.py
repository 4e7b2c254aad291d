"""Shared plumbing of the subcommands: error reporting, timing, JSON output."""

import json
import os
import sys
import time
from contextlib import contextmanager

import numpy as np


class UsageError(Exception):
    """Bad combination of arguments (exit code 2)."""


def add_repair(parser):
    parser.add_argument("--repair", action="store_true",
                        help="cut open non-manifold edges and split non-manifold vertices "
                             "instead of refusing the input")


def read_mesh(path, repair=False):
    import meshkit as mk

    return mk.read(path, repair=repair)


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
