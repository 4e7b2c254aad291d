"""Stanford PLY, ASCII and binary, through the ``plyfile`` library.

plyfile parses the header and the element tables (any property types, list properties,
either endianness); this module maps them to a mesh: ``vertex`` x/y/z, ``face``
``vertex_indices`` (or ``vertex_index``) polygons, ``tristrips`` (strips with -1 restarts, turned
into consistently oriented triangles), per-vertex ``u v`` / ``s t`` / ``texture_u texture_v`` and
per-face ``texcoord`` lists as corner UVs.
"""

import io

import numpy as np

from ..errors import MeshIOError


def _strips_to_triangles(strips):
    tris = []
    for strip in strips:
        strip = np.asarray(strip, dtype=np.int64)
        runs = np.split(strip, np.flatnonzero(strip < 0))
        for run in runs:
            run = run[run >= 0]
            for k in range(len(run) - 2):
                a, b, c = run[k], run[k + 1], run[k + 2]
                if a == b or b == c or a == c:
                    continue  # degenerate joining triangle
                tris.append((a, b, c) if k % 2 == 0 else (b, a, c))
    return np.array(tris, dtype=np.int64).reshape(-1, 3)


def _uv_names(props):
    for u, v in (("u", "v"), ("s", "t"), ("texture_u", "texture_v"), ("texture_s", "texture_t")):
        if u in props and v in props:
            return u, v
    return None


def _is_list(element, name):
    from plyfile import PlyListProperty

    return any(p.name == name and isinstance(p, PlyListProperty) for p in element.properties)


def _int_lists(lists, what, path):
    """A PLY list column -> (n, k) int64 array or list of int64 arrays; refuses fractions,
    NaN and values beyond int64."""
    arrays = [np.asarray(f) for f in lists]
    kinds = {a.dtype.kind for a in arrays}
    if kinds - {"i", "u", "f"}:
        raise MeshIOError(f"{path}: PLY {what} lists must hold integers")
    if "f" in kinds:
        for k, a in enumerate(arrays):
            if a.dtype.kind == "f" and not (np.isfinite(a).all() and (np.mod(a, 1) == 0).all()
                                            and (np.abs(a) < 2.0 ** 62).all()):
                raise MeshIOError(f"{path}: PLY {what} {k} has a non-integer vertex index "
                                  f"({a[~(np.mod(a, 1) == 0)][:1].tolist() or a.tolist()[:3]})")
    sizes = np.fromiter((a.size for a in arrays), np.int64, len(arrays))
    if len(arrays) and sizes.min() == sizes.max():
        return np.stack(arrays).astype(np.int64).reshape(len(arrays), int(sizes[0]))
    return [a.astype(np.int64) for a in arrays]


def read(path, *, repair=False):
    import warnings

    from plyfile import PlyData, PlyParseError

    from .obj import normalize_text

    with open(path, "rb") as fh:
        raw = fh.read()
    head = raw[:4096]
    if b"format ascii" in head:
        if b"\r" in raw:
            raw = normalize_text(raw)
        k = raw.find(b"end_header")
        if k >= 0 and b"_" in raw[k + 10:]:
            # Python's float() (which parses ASCII PLY values) would read 1_0 as 10
            ln = raw.count(b"\n", 0, k + 10 + raw[k + 10:].find(b"_")) + 1
            raise MeshIOError(f"{path}:{ln}: not a plain number (contains '_')")
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")   # numpy's loadtxt notes on empty list rows
            ply = PlyData.read(io.BytesIO(raw))
    except PlyParseError as exc:
        raise MeshIOError(f"{path}: malformed PLY: {exc}") from None
    except (ValueError, EOFError, KeyError, IndexError, TypeError, OverflowError) as exc:
        raise MeshIOError(f"{path}: malformed or truncated PLY ({exc})") from None
    names = [e.name for e in ply.elements]
    if "vertex" not in names:
        raise MeshIOError(f"{path}: PLY has no 'vertex' element")
    vert = ply["vertex"].data
    props = vert.dtype.names or ()
    if not all(p in props for p in "xyz"):
        raise MeshIOError(f"{path}: PLY vertex element lacks x, y, z properties")
    for p in "xyz":
        if _is_list(ply["vertex"], p) or vert.dtype[p].kind not in "iuf":
            raise MeshIOError(f"{path}: PLY vertex property {p} must be a number, not a list")
    positions = np.column_stack([vert["x"], vert["y"], vert["z"]]).astype(np.float64)
    corner_data = {}
    if "face" in names:
        fel = ply["face"]
        fdata = fel.data
        fprops = fdata.dtype.names or ()
        key = "vertex_indices" if "vertex_indices" in fprops else (
            "vertex_index" if "vertex_index" in fprops else None)
        if key is None:
            raise MeshIOError(f"{path}: PLY face element has no vertex_indices list")
        if not _is_list(fel, key):
            raise MeshIOError(f"{path}: PLY face property {key} must be a list")
        faces = _int_lists(fdata[key], "face", path) if len(fdata) else np.zeros((0, 3), int)
        if "texcoord" in fprops:
            if not _is_list(fel, "texcoord"):
                raise MeshIOError(f"{path}: PLY face property texcoord must be a list")
            tcs = [np.asarray(t, np.float64).ravel() for t in fdata["texcoord"]]
            sizes = (np.full(len(faces), faces.shape[1]) if isinstance(faces, np.ndarray)
                     else np.array([len(f) for f in faces]))
            for k, (t, n) in enumerate(zip(tcs, sizes)):
                if len(t) != 2 * n:
                    raise MeshIOError(f"{path}: PLY face {k} has {n} vertices but {len(t)} "
                                      f"texcoord values (needs {2 * n})")
            tc = np.concatenate(tcs) if tcs else np.zeros(0)
            if not np.isfinite(tc).all():
                raise MeshIOError(f"{path}: PLY texcoord values must be finite numbers")
            corner_data["uv"] = tc.reshape(-1, 2)
    elif "tristrips" in names:
        sel = ply["tristrips"]
        sdata = sel.data
        snames = sdata.dtype.names or ()
        key = "vertex_indices" if "vertex_indices" in snames else (snames[0] if snames else None)
        if key is None or not _is_list(sel, key):
            raise MeshIOError(f"{path}: PLY tristrips element needs a vertex_indices list")
        strips = _int_lists(sdata[key], "tristrip", path)
        faces = _strips_to_triangles(list(strips))
    else:
        raise MeshIOError(f"{path}: PLY has neither a 'face' nor a 'tristrips' element "
                          f"(a point cloud is not a mesh)")
    uvn = _uv_names(props)
    if uvn and "uv" not in corner_data:
        vuv = np.column_stack([vert[uvn[0]], vert[uvn[1]]]).astype(np.float64)
        flat = faces.ravel() if isinstance(faces, np.ndarray) else (
            np.concatenate(faces) if len(faces) else np.zeros(0, np.int64))
        if len(flat) and (flat.min() >= 0 and flat.max() < len(vuv)):
            if not np.isfinite(vuv).all():
                raise MeshIOError(f"{path}: PLY vertex texture coordinates must be finite")
            corner_data["uv"] = vuv[flat]
        # out-of-range indices: from_faces names the face
    from ..mesh import Mesh

    return Mesh.from_faces(positions, faces, repair=repair, corner_data=corner_data or None)


def dumps(mesh, *, binary=True, **options):
    """PLY bytes (binary little-endian by default, ``binary=False`` for ASCII): double x/y/z,
    int face lists, and a per-face ``texcoord`` list when every corner has a UV (corners read
    from OBJ faces without ``vt`` have none)."""
    from plyfile import PlyData, PlyElement

    if options:
        raise TypeError(f"PLY writer got unexpected options {sorted(options)}")
    verts, faces = mesh.to_faces()
    vert = np.empty(len(verts), dtype=[("x", "f8"), ("y", "f8"), ("z", "f8")])
    vert["x"], vert["y"], vert["z"] = verts.T
    _, offsets, hes = mesh.face_loops()
    fields = [("vertex_indices", "O")]
    # PLY has no "this corner has no UV": texcoord is written only when every corner has one
    has_uv = "uv" in mesh.corner_data and bool(np.isfinite(mesh.corner_data["uv"][hes]).all())
    if has_uv:
        fields.append(("texcoord", "O"))
    face = np.empty(len(offsets) - 1, dtype=fields)
    flist = list(faces) if not isinstance(faces, list) else faces
    face["vertex_indices"] = [np.asarray(f, dtype=np.int32) for f in flist]
    if has_uv:
        uv = mesh.corner_data["uv"][hes]
        face["texcoord"] = [uv[a:b].ravel()
                            for a, b in zip(offsets[:-1], offsets[1:])]
    elements = [PlyElement.describe(vert, "vertex"),
                PlyElement.describe(face, "face",
                                    val_types={"vertex_indices": "i4", "texcoord": "f8"},
                                    len_types={"vertex_indices": "u1" if _max_deg(offsets) < 256
                                               else "i4", "texcoord": "u2"})]
    if not binary:
        return _ascii(verts, flist, uv_rows=list(face["texcoord"]) if has_uv else None)
    buf = io.BytesIO()
    PlyData(elements, text=False, byte_order="<").write(buf)
    return buf.getvalue()


def _ascii(verts, faces, uv_rows=None):
    """ASCII PLY with the shortest round-trip text of every float (plyfile writes %.18g,
    which turns 0.006242 into 0.00624200000000000015)."""
    head = ["ply", "format ascii 1.0", "comment written by meshkit",
            f"element vertex {len(verts)}", "property double x", "property double y",
            "property double z", f"element face {len(faces)}",
            "property list uchar int vertex_indices" if max((len(f) for f in faces), default=0)
            < 256 else "property list int int vertex_indices"]
    if uv_rows is not None:
        head.append("property list ushort double texcoord")
    head.append("end_header")
    out = head
    out.extend("%r %r %r" % tuple(r) for r in verts.tolist())
    for k, f in enumerate(faces):
        f = np.asarray(f).tolist()
        line = f"{len(f)} " + " ".join(map(str, f))
        if uv_rows is not None:
            t = np.asarray(uv_rows[k], np.float64).tolist()
            line += f" {len(t)} " + " ".join(map(repr, t))
        out.append(line)
    return ("\n".join(out) + "\n").encode("ascii")


def _max_deg(offsets):
    return int(np.diff(offsets).max()) if len(offsets) > 1 else 0
