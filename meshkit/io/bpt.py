"""Bézier patch files (``.bpt``): the classic text layout of the Utah teapot data.

Layout (whitespace-separated, blank lines ignored, ``#`` starts a comment)::

    N                       number of patches
    m n                     degrees of patch 1 in u and v
    x y z                   (m + 1) * (n + 1) control points, row by row (u major:
    ...                     row i holds the n + 1 points of u index i)
    m n                     patch 2 ...

Parsed line by line so that every error names the file and the line.
"""

import math
import os

import numpy as np

from ..errors import MeshIOError
from .off import _lines as off_lines

__all__ = ["parse_bpt", "dumps_bpt", "MAX_DEGREE"]

#: Largest degree accepted in a patch header; anything above is taken as a corrupt file.
MAX_DEGREE = 32


def _lines(text):
    """Non-empty lines without comments as (1-based line number, fields)."""
    for ln, line in off_lines(text):
        yield ln, line.split()


def _int(tok, path, ln, what):
    try:
        return int(tok)
    except ValueError:
        raise MeshIOError(f"{path}:{ln}: {what} must be an integer, got {tok!r}") from None


def parse_bpt(path):
    """Read a ``.bpt`` file into a list of control nets.

    Parameters
    ----------
    path : str or Path

    Returns
    -------
    list of (m + 1, n + 1, 3) float64 ndarray
        One control net per patch, in file order; ``net[i, j]`` is control point (i, j), i along
        u.

    Raises
    ------
    MeshIOError
        Missing or unreadable file; a count line that is not one positive integer; a degree
        line that is not two integers in 1..MAX_DEGREE; a point line that is not three finite
        numbers; a truncated file (fewer patches or points than announced); content after the
        last announced patch. The message starts with ``path:line:``.
    """
    path = os.fspath(path)
    if not os.path.exists(path):
        raise MeshIOError(f"{path}: no such file")
    if os.path.isdir(path):
        raise MeshIOError(f"{path}: is a directory, not a patch file")
    try:
        with open(path, "rb") as fh:
            text = fh.read().decode("utf-8")
    except UnicodeDecodeError as exc:
        raise MeshIOError(f"{path}: not a text .bpt file ({exc.reason})") from None
    lines = _lines(text)
    last = max(1, text.count("\n") + (0 if text.endswith("\n") else 1))   # the last line

    def take(what):
        try:
            return next(lines)
        except StopIteration:
            raise MeshIOError(f"{path}:{last}: file ends early: expected {what}") from None

    ln, fields = take("the number of patches")
    if len(fields) != 1:
        raise MeshIOError(f"{path}:{ln}: the first line must be the number of patches, got "
                          f"{' '.join(fields)!r}")
    count = _int(fields[0], path, ln, "the number of patches")
    if count < 1:
        raise MeshIOError(f"{path}:{ln}: the number of patches must be >= 1, got {count}")
    nets = []
    for p in range(count):
        ln, fields = take(f"the degree line of patch {p + 1} of {count}")
        if len(fields) != 2:
            raise MeshIOError(f"{path}:{ln}: patch {p + 1}: expected a degree line 'u_degree "
                              f"v_degree', got {' '.join(fields)!r}")
        m, n = (_int(t, path, ln, f"patch {p + 1}: a degree") for t in fields)
        for d in (m, n):
            if not 1 <= d <= MAX_DEGREE:
                raise MeshIOError(f"{path}:{ln}: patch {p + 1}: degree {d} is out of range "
                                  f"(1..{MAX_DEGREE})")
        k = (m + 1) * (n + 1)
        pts = np.empty((k, 3))
        for i in range(k):
            ln, fields = take(f"control point {i + 1} of {k} of patch {p + 1}")
            if len(fields) != 3:
                raise MeshIOError(f"{path}:{ln}: patch {p + 1}, control point {i + 1} of {k}: "
                                  f"expected 3 coordinates, got {len(fields)} "
                                  f"({' '.join(fields)!r})")
            for c, tok in enumerate(fields):
                try:
                    x = float(tok)
                except ValueError:
                    raise MeshIOError(f"{path}:{ln}: patch {p + 1}, control point {i + 1}: "
                                      f"{tok!r} is not a number") from None
                if not math.isfinite(x):
                    raise MeshIOError(f"{path}:{ln}: patch {p + 1}, control point {i + 1}: "
                                      f"coordinate {tok!r} is not finite")
                pts[i, c] = x
        nets.append(pts.reshape(m + 1, n + 1, 3))
    extra = next(lines, None)
    if extra is not None:
        raise MeshIOError(f"{path}:{extra[0]}: unexpected content after the {count} patches "
                          f"announced on the first line")
    return nets


def dumps_bpt(nets, precision=17):
    """The ``.bpt`` text of a list of (m + 1, n + 1, 3) control nets."""
    out = [f"{len(nets)}"]
    for net in nets:
        net = np.asarray(net, np.float64)
        out.append(f"{net.shape[0] - 1} {net.shape[1] - 1}")
        for x, y, z in net.reshape(-1, 3):
            out.append(f"{x:.{precision}g} {y:.{precision}g} {z:.{precision}g}")
    return ("\n".join(out) + "\n").encode()
