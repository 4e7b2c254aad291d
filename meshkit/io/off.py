"""Object File Format (OFF), ASCII and binary, with polygons.

Hand-written (numpy does the number crunching): the format is a few lines of header and two
tables, and the maintained readers either triangulate polygons (trimesh) or drop binary OFF.
Header variants ST/C/N/4/n prefixes (``COFF``, ``NOFF``, ``STCNOFF`` ...) are accepted; only the
first three vertex coordinates are kept, per-vertex and per-face colours are skipped.
"""

import re
import warnings

import numpy as np

from ..errors import MeshIOError

_HEADER = re.compile(rb"^\s*(ST)?(C)?(N)?(4)?(n)?OFF(\s+BINARY)?\b", re.ASCII | re.MULTILINE)
_LEADING_COMMENTS = re.compile(rb"\A(?:[ \t]*(?:#[^\n]*)?\r?\n)*")


def check_numeric_tokens(tokens, path, ln, what, line):
    """Raise MeshIOError (file:line) unless every extra token of a record is a number (colours,
    OBJ's w: allowed; words: not)."""
    for t in tokens:
        try:
            float(t)
        except ValueError:
            raise MeshIOError(f"{path}:{ln}: {what} line has a token that is not a number: "
                              f"{t!r} in {line.strip()[:80]!r}") from None


def _lines(text):
    """Non-empty lines with comments removed, with their 1-based line numbers."""
    out = []
    for ln, line in enumerate(text.split("\n"), 1):
        k = line.find("#")
        if k >= 0:
            line = line[:k]
        line = line.strip()
        if line:
            out.append((ln, line))
    return out


def read(path, *, repair=False):
    with open(path, "rb") as fh:
        raw = fh.read()
    if raw.startswith(b"\xef\xbb\xbf"):
        raw = raw[3:]
    skip = _LEADING_COMMENTS.match(raw).end()
    m = _HEADER.match(raw, skip)
    if not m:
        raise MeshIOError(f"{path}:1: not an OFF file (the first line must be OFF, COFF, NOFF, "
                          f"...)")
    if m.group(6):
        positions, faces = _read_binary(raw, m.end(), path)
    else:
        plain = not any(m.group(i) for i in range(1, 6))
        if b"\r" in raw:
            raw = raw.replace(b"\r\n", b"\n").replace(b"\r", b"\n")
            skip = _LEADING_COMMENTS.match(raw).end()
            m = _HEADER.match(raw, skip)
        fast = _read_ascii_fast(raw[m.end():]) if plain and b"_" not in raw else None
        positions, faces = fast or _read_ascii(raw[skip:].decode("latin-1"), path)
    if len(positions) == 0:
        raise MeshIOError(f"{path}: no vertices")
    from ..mesh import Mesh

    return Mesh.from_faces(positions, faces, repair=repair)


def _read_ascii_fast(body):
    """Plain OFF without comments, parsed as one stream of numbers; None if the layout does not
    check out (the careful parser then names the bad line)."""
    if b"#" in body:
        return None
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        try:
            nums = np.fromstring(body, dtype=np.float64, sep=" ")
        except (ValueError, DeprecationWarning):
            return None
    if len(nums) < 3:
        return None
    nv, nf = int(nums[0]), int(nums[1])
    if nv < 0 or nf < 0 or nums[0] != nv or nums[1] != nf or len(nums) < 3 + 3 * nv:
        return None
    positions = nums[3:3 + 3 * nv].reshape(nv, 3)
    if not np.isfinite(positions).all():
        return None
    rest = nums[3 + 3 * nv:]
    if nf == 0 or len(rest) == 0:
        return (positions, np.zeros((0, 3), np.int64)) if nf == 0 and len(rest) == 0 else None
    k = int(rest[0])
    if k < 3 or len(rest) != nf * (k + 1):
        return None
    table = rest.reshape(nf, k + 1)
    if not (table[:, 0] == k).all() or not (np.abs(table) < 2.0 ** 53).all():
        return None
    faces = table[:, 1:].astype(np.int64)
    if not np.array_equal(faces, table[:, 1:]):
        return None
    return positions.copy(), faces


def _read_ascii(text, path):
    lines = _lines(text)
    header_ln, header = lines[0]
    rest = header.split()[1:]
    k = 1
    if not rest:
        if len(lines) < 2:
            raise MeshIOError(f"{path}: missing the vertex/face count line")
        header_ln, counts_line = lines[1]
        rest = counts_line.split()
        k = 2
    try:
        nv, nf = int(rest[0]), int(rest[1])
    except (IndexError, ValueError):
        raise MeshIOError(f"{path}:{header_ln}: expected 'n_vertices n_faces n_edges'") from None
    if nv < 0 or nf < 0:
        raise MeshIOError(f"{path}:{header_ln}: negative element count")
    vlines = lines[k:k + nv]
    flines = lines[k + nv:k + nv + nf]
    if len(vlines) < nv:
        raise MeshIOError(f"{path}: header announces {nv} vertices, the file has {len(vlines)}")
    if len(flines) < nf:
        raise MeshIOError(f"{path}: header announces {nf} faces, the file has only {len(flines)}")
    if len(lines) > k + nv + nf:
        ln, line = lines[k + nv + nf]
        raise MeshIOError(f"{path}:{ln}: content after the {nv} vertices and {nf} faces the "
                          f"header announces: {line[:80]!r}")
    for ln, line in vlines + flines:
        if "_" in line:
            raise MeshIOError(f"{path}:{ln}: not a plain number in {line!r}")
    vsplit = [ln.split() for _, ln in vlines]
    _check_extra_numbers(vsplit, [s[3:] for s in vsplit], vlines, path, "vertex")
    rows = [s[:3] for s in vsplit]
    positions = None
    try:
        positions = np.array(rows, dtype=np.float64).reshape(nv, 3)
    except ValueError:
        pass
    if positions is None or not np.isfinite(positions).all():
        for (ln, line), row in zip(vlines, rows):
            try:
                if len(row) < 3:
                    raise ValueError
                vals = [float(x) for x in row]
            except ValueError:
                raise MeshIOError(f"{path}:{ln}: vertex needs 3 numbers: {line!r}") from None
            if not all(np.isfinite(vals)):
                raise MeshIOError(f"{path}:{ln}: vertex has a non-finite coordinate: {line!r}")
        raise MeshIOError(f"{path}: could not parse the vertices")  # pragma: no cover
    frows = [ln.split() for _, ln in flines]
    faces = []
    try:
        sizes = np.array([int(r[0]) for r in frows], dtype=np.int64)
        if len(sizes) and sizes.min() == sizes.max() and all(len(r) == sizes[0] + 1 for r in frows):
            arr = np.array(frows, dtype=np.int64)
            faces = arr[:, 1:]
        else:
            faces = [np.array(r[1:1 + int(r[0])], dtype=np.int64) for r in frows]
            for f, r in zip(faces, frows):
                if len(f) != int(r[0]):
                    raise ValueError
    except (ValueError, IndexError, OverflowError):
        for (ln, line), r in zip(flines, frows):
            try:
                n = int(r[0])
                idx = [int(x) for x in r[1:1 + n]]
                if len(idx) != n or n < 0:
                    raise ValueError
            except (ValueError, IndexError):
                raise MeshIOError(f"{path}:{ln}: face must be 'k i1 ... ik': {line!r}") from None
            if any(abs(i) >= 2 ** 62 for i in idx):
                raise MeshIOError(f"{path}:{ln}: vertex index far beyond the vertex count: "
                                  f"{line[:80]!r}")
        raise MeshIOError(f"{path}: could not parse the faces")  # pragma: no cover
    # tokens after a face's k indices (a colour) must be numbers too
    _check_extra_numbers(frows, [r[1 + int(r[0]):] for r in frows], flines, path, "face")
    return positions, faces


def _check_extra_numbers(splits, extras, lines, path, what):
    """Raise MeshIOError naming the first line whose extra tokens (colours and the like, after
    the coordinates or indices) are not all numbers."""
    flat = [t for e in extras for t in e]
    if not flat:
        return
    try:
        np.array(flat, dtype=np.float64)
        return
    except ValueError:
        pass
    for (ln, line), e in zip(lines, extras):
        check_numeric_tokens(e, path, ln, what, line)


def _read_binary(raw, offset, path):
    """Binary OFF. Geomview's layout is big-endian int32 counts, float32 coordinates and per face
    ``k i1..ik n_colors colors``; pmp-library writes the same in native (little) endian without
    the colour count. The byte order is the one whose counts fit the file size, the face layout
    the one that consumes the file exactly."""
    end = raw.find(b"\n", offset)
    pos = offset if end < 0 else end + 1
    for order in (">", "<"):
        if len(raw) < pos + 12:
            break
        nv, nf, _ = (int(x) for x in np.frombuffer(raw, order + "i4", 3, pos))
        if nv < 0 or nf < 0 or pos + 12 + 12 * nv + 16 * nf > len(raw) + 4 * nf:
            continue
        vstart = pos + 12
        positions = np.frombuffer(raw, order + "f4", 3 * nv, vstart).reshape(nv, 3)
        words = np.frombuffer(raw, order + "i4", (len(raw) - vstart - 12 * nv) // 4,
                              vstart + 12 * nv)
        for with_colors in (True, False):
            faces = _binary_faces(words, nf, with_colors)
            if faces is not None:
                return positions.astype(np.float64), faces
    raise MeshIOError(f"{path}: malformed or truncated binary OFF")


def _binary_faces(words, nf, with_colors):
    faces = []
    k = 0
    n = len(words)
    for _ in range(nf):
        if k >= n:
            return None
        size = int(words[k])
        if size < 0 or k + 1 + size > n:
            return None
        faces.append(words[k + 1:k + 1 + size].astype(np.int64))
        k += 1 + size
        if with_colors:
            if k >= n:
                return None
            nc = int(words[k])
            if nc < 0 or nc > 4:
                return None
            k += 1 + nc
    if k != n:
        return None
    return faces


def dumps(mesh, *, binary=False, precision=None, **options):
    """OFF bytes: ASCII by default, Geomview binary OFF with ``binary=True`` (float32)."""
    if options:
        raise TypeError(f"OFF writer got unexpected options {sorted(options)}")
    verts, faces = mesh.to_faces()
    if isinstance(faces, np.ndarray):
        sizes = np.full(len(faces), faces.shape[1] if faces.ndim == 2 else 0)
        flat = faces.ravel()
    else:
        sizes = np.array([len(f) for f in faces])
        flat = np.concatenate(faces) if faces else np.zeros(0, int)
    if binary:
        parts = [b"OFF BINARY\n", np.array([len(verts), len(sizes), 0], ">i4").tobytes(),
                 verts.astype(">f4").tobytes()]
        offsets = np.concatenate([[0], np.cumsum(sizes)])
        for k, a, b in zip(sizes, offsets[:-1], offsets[1:]):
            parts.append(np.concatenate([[k], flat[a:b], [0]]).astype(">i4").tobytes())
        return b"".join(parts)
    n_edges = mesh.n_edges
    out = ["OFF", f"{len(verts)} {len(sizes)} {n_edges}"]
    fmt = " ".join(["%r" if precision is None else f"%.{int(precision)}g"] * 3)
    out.extend(fmt % tuple(r) for r in verts.tolist())
    offsets = np.concatenate([[0], np.cumsum(sizes)]).tolist()
    flat_s = flat.astype(str).tolist()
    for k, a, b in zip(sizes.tolist(), offsets[:-1], offsets[1:]):
        out.append(f"{k} " + " ".join(flat_s[a:b]))
    return ("\n".join(out) + "\n").encode("ascii")
