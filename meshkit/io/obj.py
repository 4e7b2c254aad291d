"""Wavefront OBJ with per-corner texture coordinates and OpenSubdiv crease tags.

Hand-written because no maintained Python reader keeps what meshkit needs: polygons as they are
(trimesh triangulates and splits vertices at UV seams), ``vt`` indices per corner and the
OpenSubdiv ``t crease`` / ``t corner`` tags.

Supported: ``v x y z [w]`` (extra values such as vertex colours are ignored), ``vt u v [w]``,
``vn``, ``f`` with ``v``, ``v/vt``, ``v//vn``, ``v/vt/vn`` tokens and negative (relative)
indices, ``t crease n/1/0 v0 v1 ... s`` (a chain of edges, 0-based vertex indices, as OpenSubdiv
writes them) and ``t corner n/1/0 v ... s``. Groups, materials, smoothing groups, lines and other
tags are skipped.
"""

import warnings

import numpy as np

from ..errors import MeshIOError
from .off import check_numeric_tokens

INF_SHARPNESS = 10.0


def _floats(rows, what, path, linenos, width):
    """Rows of number strings -> (n, width) float64; names the line of anything that is not a
    plain finite number (Python's float() would also take '1_000' and 'nan')."""
    arr = None
    try:
        arr = np.array(rows, dtype=np.float64)
        if not (arr.ndim == 2 and arr.shape[1] == width):
            arr = None
    except ValueError:
        pass
    if arr is not None and np.isfinite(arr).all() and not any("_" in x for r in rows for x in r):
        return arr
    for row, ln in zip(rows, linenos):
        if len(row) < width:
            raise MeshIOError(f"{path}:{ln}: {what} needs {width} numbers, got {len(row)}")
        for x in row:
            try:
                if "_" in x:
                    raise ValueError
                val = float(x)
            except ValueError:
                raise MeshIOError(f"{path}:{ln}: {what} has a value that is not a number: "
                                  f"{' '.join(row)}") from None
            if not np.isfinite(val):
                raise MeshIOError(f"{path}:{ln}: {what} has a non-finite value: "
                                  f"{' '.join(row)}")
    raise MeshIOError(f"{path}: could not parse the {what} records")  # pragma: no cover


_INDEX_LIMIT = 2 ** 62


def _resolve(tok, n_at_line, what, path, ln):
    """OBJ index strings -> 0-based int64 (negative ones relative to the count at the line)."""
    i = None
    if not any("_" in t for t in tok):
        try:
            i = np.array(tok, dtype=np.int64)
        except (ValueError, OverflowError):
            pass
    if i is None:
        for t, l in zip(tok, ln):
            try:
                if "_" in t:
                    raise ValueError
                v = int(t)
            except ValueError:
                raise MeshIOError(f"{path}:{l}: {what} index {t!r} is not an integer") from None
            if abs(v) >= _INDEX_LIMIT:
                raise MeshIOError(f"{path}:{l}: {what} index {t} is far beyond any vertex "
                                  f"count")
        raise MeshIOError(f"{path}: could not parse the {what} indices")  # pragma: no cover
    if np.any(i == 0):
        k = int(np.flatnonzero(i == 0)[0])
        raise MeshIOError(f"{path}:{ln[k]}: {what} index 0 (OBJ indices start at 1)")
    out = np.where(i > 0, i - 1, n_at_line + i)
    bad = (out < 0) | (out >= n_at_line)
    if bad.any():
        k = int(np.flatnonzero(bad)[0])
        raise MeshIOError(f"{path}:{ln[k]}: {what} index {tok[k]} refers to a {what} not defined "
                          f"before this line ({int(n_at_line[k])} so far)")
    return out





def _bulk_numbers(chunk, dtype):
    """All numbers of a bytes chunk (keywords and slashes already blanked), or None."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        try:
            return np.fromstring(chunk, dtype=dtype, sep=" ")
        except (ValueError, DeprecationWarning):
            return None


def _parse_fast(raw):
    """Parse well-formed OBJ bytes with bulk numpy conversion (no Python loop over lines).

    Lines are classified by their first two bytes; each record kind is cut out as one chunk
    and converted by numpy. Returns None whenever the file needs the careful line-by-line
    parser: relative (negative) indices, tabs, indented records, line continuations, mixed face
    token styles, rows of varying width, or anything malformed (the careful parser then
    reports the line).
    """
    if b"\\\n" in raw or b"\t" in raw or b"\n " in raw or raw.startswith(b" "):
        return None
    a = np.frombuffer(raw, np.uint8)
    nl = np.flatnonzero(a == 10)
    starts = np.concatenate([[0], nl + 1])
    ends = np.concatenate([nl, [len(a)]])
    keep = starts < ends
    starts, ends = starts[keep], ends[keep]
    pad = np.concatenate([a, [0, 0]])
    c0, c1, c2 = pad[starts], pad[starts + 1], pad[np.minimum(starts + 2, len(a))]
    sp = ord(" ")

    def chunk(mask):
        idx = np.flatnonzero(mask)
        if len(idx) == 0:
            return b"", 0
        if idx[-1] - idx[0] + 1 == len(idx):
            return raw[starts[idx[0]]:ends[idx[-1]]], len(idx)
        return b"\n".join(raw[s:e] for s, e in zip(starts[idx].tolist(), ends[idx].tolist())), len(idx)

    def table(mask, keyword, min_width, width):
        text, n = chunk(mask)
        if n == 0:
            return None
        vals = _bulk_numbers(text.replace(keyword, b" "), np.float64)
        if vals is None or len(vals) % n or len(vals) // n < min_width:
            return False
        if not np.isfinite(vals).all():
            return False   # the careful parser names the line
        return vals.reshape(n, -1)[:, :width].copy() if len(vals) // n >= width else np.column_stack(
            [vals.reshape(n, -1), np.zeros((n, width - len(vals) // n))])

    # a record keyword alone on its line ("f", "v"): garbage the careful parser reports
    lone = (ends - starts == 1) | (c1 == 13)
    if (lone & ((c0 == ord("f")) | (c0 == ord("v")))).any():
        return None
    v, vt, vn = ord("v"), ord("t"), ord("n")
    positions = table((c0 == v) & (c1 == sp), b"v", 3, 3)
    uvs = table((c0 == v) & (c1 == vt) & (c2 == sp), b"vt", 1, 2)
    normals = table((c0 == v) & (c1 == vn) & (c2 == sp), b"vn", 3, 3)
    if positions is None or positions is False or uvs is False or normals is False:
        return None
    ftext, nf = chunk((c0 == ord("f")) & (c1 == sp))
    b = np.frombuffer(ftext, np.uint8)
    if nf and not np.isin(np.unique(b), np.frombuffer(b"0123456789 /f\r\n", np.uint8)).all():
        return None  # signs (relative indices) or junk
    # tokens per line: starts of non-blank runs, minus the keyword
    blank = (b == sp) | (b == 10) | (b == 13)
    tok_start = ~blank & np.concatenate([[True], blank[:-1]])
    line_of = np.cumsum(b == 10)
    sizes = np.bincount(line_of[tok_start], minlength=nf)[:nf] - 1
    if nf and sizes.min() < 3:
        return None
    # every index token must have the same number of slashes (one style for the whole file)
    tok_id = np.cumsum(tok_start) - 1
    n_all = int(tok_start.sum())
    per_tok = np.bincount(tok_id[b == ord("/")], minlength=n_all)
    is_kw = b[tok_start] == ord("f")
    k = per_tok[~is_kw]
    if len(k) and (k.min() != k.max() or per_tok[is_kw].any()):
        return None
    doubles = ftext.count(b"//")
    n_slash = int(k[0]) if len(k) else 0
    if n_slash == 0:
        per, slots = 1, (0,)
    elif n_slash == 1:
        per, slots = 2, (0, 1)
    elif doubles == 0:
        per, slots = 3, (0, 1, 2)
    elif doubles == len(k):
        per, slots = 2, (0, 2)
    else:
        return None
    n_tok = int(sizes.sum())
    idx = _bulk_numbers(ftext.replace(b"f", b" ").replace(b"/", b" "), np.int64)
    if idx is None or idx.size != per * n_tok:
        return None
    idx = idx.reshape(n_tok, per) - 1
    counts = {0: len(positions), 1: 0 if uvs is None else len(uvs),
              2: 0 if normals is None else len(normals)}
    if idx.size and (idx.min() < 0 or any(idx[:, k].max() >= counts[s]
                                          for k, s in enumerate(slots))):
        return None
    face_start = np.zeros(nf + 1, np.int64)
    np.cumsum(sizes, out=face_start[1:])
    by_slot = dict(zip(slots, idx.T))
    tag_lines = np.flatnonzero((c0 == ord("t")) & (c1 == sp))
    # line number of a line = newlines before its start + 1
    tags = [(int(np.searchsorted(nl, starts[i])) + 1,
             raw[starts[i]:ends[i]].decode("latin-1").split()[1:]) for i in tag_lines]
    creases, corner_tags = _parse_tags(tags, len(positions), "<obj>") if tags else ([], [])
    return {"positions": positions, "corners": np.ascontiguousarray(by_slot[0]),
            "face_start": face_start,
            "uv": uvs[by_slot[1]] if 1 in by_slot else None,
            "normal": normals[by_slot[2]] if 2 in by_slot else None,
            "creases": creases, "corner_sharpness": corner_tags, "tags": tags}


def parse(raw, path="<string>"):
    """Parse OBJ bytes into a dict of arrays (positions, corners, face_start, uv, normal, tags):
    the bulk parser when it can, else the careful line-by-line one (which names bad lines)."""
    try:
        fast = _parse_fast(raw)
    except MeshIOError:
        fast = None
    if fast is not None:
        return fast
    # latin-1 never fails; the records themselves are ASCII, comments may be anything
    return _parse_careful(raw.decode("latin-1"), path)


def _parse_careful(text, path):
    if "\\\n" in text:
        text = text.replace("\\\n", " ")
    v_rows, v_ln, v_extra = [], [], []
    vt_rows, vt_ln = [], []
    vn_rows, vn_ln = [], []
    f_tok, f_size, f_ln, f_nv, f_nvt, f_nvn = [], [], [], [], [], []
    tags = []
    for ln, line in enumerate(text.split("\n"), 1):
        if not line:
            continue
        c = line[0]
        if c == " " or c == "\t":
            line = line.lstrip()
            if not line:
                continue
            c = line[0]
        if c == "v":
            c1 = line[1:2]
            if c1 == " " or c1 == "\t":
                parts = line.split()
                v_rows.append(parts[1:4])
                v_ln.append(ln)
                if len(parts) > 4:      # 'v x y z w' or 'v x y z r g b': numbers only
                    v_extra.append((ln, line, parts[4:]))
            elif c1 == "t":
                vt_rows.append(line.split()[1:3])
                vt_ln.append(ln)
            elif c1 == "n":
                vn_rows.append(line.split()[1:4])
                vn_ln.append(ln)
            elif not c1.strip():
                raise MeshIOError(f"{path}:{ln}: vertex needs 3 numbers, got 0")
        elif c == "f":
            parts = line.split()
            if parts[0] != "f":
                continue
            toks = parts[1:]
            f_tok.extend(toks)
            f_size.append(len(toks))
            f_ln.append(ln)
            f_nv.append(len(v_rows))
            f_nvt.append(len(vt_rows))
            f_nvn.append(len(vn_rows))
        elif c == "t" and line[1:2] in (" ", "\t"):
            tags.append((ln, line.split()[1:]))
    if not v_rows and f_tok:
        raise MeshIOError(f"{path}: faces but no vertices")
    for ln, line, extra in v_extra:
        check_numeric_tokens(extra, path, ln, "vertex", line)
    positions = _floats(v_rows, "vertex", path, v_ln, 3) if v_rows else np.zeros((0, 3))
    if len(vt_rows):
        vt_rows = [r if len(r) >= 2 else r + ["0"] for r in vt_rows]
    uvs = _floats(vt_rows, "texture coordinate", path, vt_ln, 2) if vt_rows else None
    normals = _floats(vn_rows, "normal", path, vn_ln, 3) if vn_rows else None

    sizes = np.array(f_size, dtype=np.int64)
    face_start = np.zeros(len(sizes) + 1, np.int64)
    np.cumsum(sizes, out=face_start[1:])
    small = np.flatnonzero(sizes < 3)
    if len(small):
        raise MeshIOError(f"{path}:{f_ln[small[0]]}: a face needs at least 3 vertices, got "
                          f"{int(sizes[small[0]])}")
    corner_ln = np.repeat(np.array(f_ln, dtype=np.int64), sizes)
    rep = lambda a: np.repeat(np.array(a, dtype=np.int64), sizes)  # noqa: E731
    has_slash = any("/" in t for t in f_tok)
    vt_idx = vn_idx = None
    if not has_slash:
        corners = _resolve(f_tok, rep(f_nv), "vertex", path, corner_ln)
    else:
        split = [t.split("/") for t in f_tok]
        corners = _resolve([s[0] for s in split], rep(f_nv), "vertex", path, corner_ln)
        vt_tok = [s[1] if len(s) > 1 else "" for s in split]
        vn_tok = [s[2] if len(s) > 2 else "" for s in split]
        if any(vt_tok):
            have = np.array([bool(t) for t in vt_tok])
            vt_idx = np.full(len(split), -1, np.int64)
            if uvs is None:
                raise MeshIOError(f"{path}:{corner_ln[np.argmax(have)]}: face refers to texture "
                                  f"coordinates but the file has no vt records")
            vt_idx[have] = _resolve([t for t in vt_tok if t], rep(f_nvt)[have],
                                    "texture coordinate", path, corner_ln[have])
        if any(vn_tok):
            have = np.array([bool(t) for t in vn_tok])
            vn_idx = np.full(len(split), -1, np.int64)
            if normals is None:
                raise MeshIOError(f"{path}:{corner_ln[np.argmax(have)]}: face refers to normals "
                                  f"but the file has no vn records")
            vn_idx[have] = _resolve([t for t in vn_tok if t], rep(f_nvn)[have], "normal", path,
                                    corner_ln[have])
    corner_uv = corner_normal = None
    if vt_idx is not None:
        corner_uv = np.where(vt_idx[:, None] >= 0, uvs[np.maximum(vt_idx, 0)], np.nan)
    if vn_idx is not None:
        corner_normal = np.where(vn_idx[:, None] >= 0, normals[np.maximum(vn_idx, 0)], np.nan)
    creases, corner_tags = _parse_tags(tags, len(positions), path)
    return {"positions": positions, "corners": corners, "face_start": face_start,
            "uv": corner_uv, "normal": corner_normal, "creases": creases,
            "corner_sharpness": corner_tags, "tags": tags}


def _parse_tags(tags, n_vertices, path):
    creases = []   # (ln, u, v, s)
    corners = []   # (ln, v, s)
    for ln, parts in tags:
        name = parts[0] if parts else ""
        if name not in ("crease", "corner"):
            continue
        try:
            ni, nf, ns = (int(x) for x in parts[1].split("/"))
            ints = [int(x) for x in parts[2:2 + ni]]
            floats = [float(x) for x in parts[2 + ni:2 + ni + nf]]
        except (IndexError, ValueError):
            raise MeshIOError(f"{path}:{ln}: malformed tag; expected e.g. 't {name} "
                              f"{'2/1/0 v0 v1 s' if name == 'crease' else '1/1/0 v s'}'") from None
        if len(ints) != ni or len(floats) != nf or nf < 1:
            raise MeshIOError(f"{path}:{ln}: tag announces {ni} integers and {nf} floats but has "
                              f"fewer")
        if not all(np.isfinite(x) and x >= 0 for x in floats) or any(
                "_" in x for x in parts[2:2 + ni + nf]):
            raise MeshIOError(f"{path}:{ln}: {name} sharpness must be a number >= 0, got "
                              f"{' '.join(parts[2 + ni:2 + ni + nf])}")
        bad = [i for i in ints if not 0 <= i < n_vertices]
        if bad:
            raise MeshIOError(f"{path}:{ln}: tag refers to vertex {bad[0]} (0-based), but there "
                              f"are {n_vertices} vertices")
        if name == "crease":
            if ni < 2:
                raise MeshIOError(f"{path}:{ln}: crease tag needs at least two vertices")
            n_edges = ni - 1
            if nf not in (1, n_edges):
                raise MeshIOError(f"{path}:{ln}: crease tag over {n_edges} edges needs 1 or "
                                  f"{n_edges} sharpness values, got {nf}")
            for k in range(n_edges):
                creases.append((ln, ints[k], ints[k + 1], floats[k if nf > 1 else 0]))
        else:
            if nf not in (1, ni):
                raise MeshIOError(f"{path}:{ln}: corner tag over {ni} vertices needs 1 or {ni} "
                                  f"sharpness values, got {nf}")
            for k in range(ni):
                corners.append((ln, ints[k], floats[k if nf > 1 else 0]))
    return creases, corners


def normalize_text(raw):
    """Drop a UTF-8 byte-order mark; turn CRLF and lone CR line endings into LF."""
    if raw.startswith(b"\xef\xbb\xbf"):
        raw = raw[3:]
    if b"\r" in raw:
        raw = raw.replace(b"\r\n", b"\n").replace(b"\r", b"\n")
    return raw


def read(path, *, repair=False):
    with open(path, "rb") as fh:
        raw = fh.read()
    if b"\0" in raw[:65536]:
        raise MeshIOError(f"{path}: binary data, not an OBJ text file")
    raw = normalize_text(raw)
    return from_parsed(parse(raw, path), path, repair=repair)


def from_parsed(d, path, repair=False):
    from ..mesh import Mesh

    corners, face_start = d["corners"], d["face_start"]
    if len(d["positions"]) == 0:
        raise MeshIOError(f"{path}: no vertices (v records) in the file")
    sizes = np.diff(face_start)
    if len(sizes) and sizes.min() == sizes.max():
        faces = corners.reshape(len(sizes), int(sizes[0]))
    else:
        faces = np.split(corners, face_start[1:-1]) if len(face_start) > 1 else []
    corner_data = {}
    if d["uv"] is not None:
        corner_data["uv"] = d["uv"]
    if d["normal"] is not None:
        corner_data["normal"] = d["normal"]
    mesh = Mesh.from_faces(d["positions"], faces, repair=repair, corner_data=corner_data or None)
    apply_tags(mesh, d["creases"], d["corner_sharpness"], path)
    return mesh


def apply_tags(mesh, creases, corners, path):
    """Store crease / corner tags in ``edge_data["crease"]`` / ``vertex_data["corner"]``."""
    origin = mesh.build_info.vertex_origin if mesh.build_info is not None else None
    if creases:
        sharp = np.zeros(mesh.n_edge_slots)
        arr = np.array([(u, v) for _, u, v, _ in creases], dtype=np.int64)
        e = np.asarray(mesh.find_edge(arr[:, 0], arr[:, 1]))
        missing = np.flatnonzero(e < 0)
        if len(missing) and origin is not None:
            # vertex splitting in repair mode moved some edges to copies of the vertices
            for k in missing:
                cu = np.flatnonzero(origin == arr[k, 0])
                cv = np.flatnonzero(origin == arr[k, 1])
                for a in cu:
                    for b in cv:
                        ee = mesh.find_edge(int(a), int(b))
                        if ee >= 0:
                            sharp[ee] = creases[k][3]
                            e[k] = ee
            missing = np.flatnonzero(e < 0)
        if len(missing):
            ln, u, v, _ = creases[missing[0]]
            raise MeshIOError(f"{path}:{ln}: crease tag on ({u}, {v}), which is not an edge of "
                              f"the mesh")
        sharp[e] = [c[3] for c in creases]
        mesh.edge_data["crease"] = sharp
    if corners:
        sharp = np.zeros(mesh.n_vertex_slots)
        for _, v, s in corners:
            if origin is not None:
                sharp[origin == v] = s
            else:
                sharp[v] = s
        mesh.vertex_data["corner"] = sharp


def _spec(precision):
    """printf spec of one float: shortest round-trip text (repr) when precision is None."""
    return "%r" if precision is None else f"%.{int(precision)}g"


def _fmt(x, precision):
    return _spec(precision) % float(x)


def dumps(mesh, *, precision=None, **options):
    """OBJ text (bytes) of a mesh: v, vt (deduplicated corner UVs), vn (corner normals), f, and
    crease / corner tags for non-zero sharpness (infinite sharpness is written as 10)."""
    if options:
        raise TypeError(f"OBJ writer got unexpected options {sorted(options)}")
    verts, faces = mesh.to_faces()
    _, offsets, hes = mesh.face_loops()
    nv = mesh.n_vertex_slots
    vmap = np.cumsum(~mesh.v_dead) - 1
    out = ["# written by meshkit"]
    fv = "v " + " ".join([_spec(precision)] * 3)
    out.extend(fv % tuple(r) for r in verts.tolist())
    corner_v = vmap[mesh.he_tail[hes]] + 1
    # per corner "v", "v/vt", "v//vn" or "v/vt/vn": corners whose UV or normal is missing
    # (NaN, as the reader stores faces without vt) get no index, never a "vt nan nan" record
    tokens = corner_v.astype(str).astype(object)
    n_c = len(hes)
    vt_col = vn_col = None
    if "uv" in mesh.corner_data:
        uv = mesh.corner_data["uv"][hes]
        have = np.isfinite(uv).all(axis=1)
        uniq, inv = np.unique(uv[have], axis=0, return_inverse=True)
        fvt = "vt " + " ".join([_spec(precision)] * 2)
        out.extend(fvt % tuple(r) for r in uniq.tolist())
        vt_col = np.full(n_c, "", dtype=object)
        vt_col[have] = (inv.ravel() + 1).astype(str)
    if "normal" in mesh.corner_data:
        nrm = mesh.corner_data["normal"][hes]
        have = np.isfinite(nrm).all(axis=1)
        uniq, inv = np.unique(nrm[have], axis=0, return_inverse=True)
        fvn = "vn " + " ".join([_spec(precision)] * 3)
        out.extend(fvn % tuple(r) for r in uniq.tolist())
        vn_col = np.full(n_c, "", dtype=object)
        vn_col[have] = (inv.ravel() + 1).astype(str)
    if vt_col is not None or vn_col is not None:
        vt_part = vt_col if vt_col is not None else np.full(n_c, "", dtype=object)
        with_vn = vn_col != "" if vn_col is not None else np.zeros(n_c, bool)
        with_vt = vt_part != ""
        slash1 = np.where(with_vt | with_vn, "/", "").astype(object)
        tokens = tokens + slash1 + vt_part
        if vn_col is not None:
            tokens = tokens + np.where(with_vn, "/", "").astype(object) + vn_col
    tokens = list(tokens)
    for a, b in zip(offsets[:-1].tolist(), offsets[1:].tolist()):
        out.append("f " + " ".join(tokens[a:b]))
    if "crease" in mesh.edge_data:
        s = mesh.edge_data["crease"]
        e = np.flatnonzero((s > 0) & ~mesh.e_dead)
        ev = vmap[mesh.edge_vertices()[e]]
        for (u, v), val in zip(ev.tolist(), s[e].tolist()):
            out.append(f"t crease 2/1/0 {u} {v} {_fmt(min(val, INF_SHARPNESS), precision)}")
    if "corner" in mesh.vertex_data:
        s = mesh.vertex_data["corner"]
        vs = np.flatnonzero((s[:nv] > 0) & ~mesh.v_dead)
        for v, val in zip(vmap[vs].tolist(), s[vs].tolist()):
            out.append(f"t corner 1/1/0 {v} {_fmt(min(val, INF_SHARPNESS), precision)}")
    return ("\n".join(out) + "\n").encode("ascii")
