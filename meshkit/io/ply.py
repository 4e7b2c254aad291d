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


def read(path, *, repair=False):
    from plyfile import PlyData, PlyParseError

    try:
        ply = PlyData.read(path)
    except PlyParseError as exc:
        raise MeshIOError(f"{path}: malformed PLY: {exc}") from None
    except (ValueError, EOFError, KeyError, IndexError, TypeError) as exc:
        raise MeshIOError(f"{path}: malformed or truncated PLY ({exc})") from None
    names = [e.name for e in ply.elements]
    if "vertex" not in names:
        raise MeshIOError(f"{path}: PLY has no 'vertex' element")
    vert = ply["vertex"].data
    props = vert.dtype.names or ()
    if not all(p in props for p in "xyz"):
        raise MeshIOError(f"{path}: PLY vertex element lacks x, y, z properties")
    positions = np.column_stack([vert["x"], vert["y"], vert["z"]]).astype(np.float64)
    corner_data = {}
    if "face" in names:
        fdata = ply["face"].data
        fprops = fdata.dtype.names or ()
        key = "vertex_indices" if "vertex_indices" in fprops else (
            "vertex_index" if "vertex_index" in fprops else None)
        if key is None:
            raise MeshIOError(f"{path}: PLY face element has no vertex_indices list")
        lists = fdata[key]
        try:
            faces = np.stack(lists).astype(np.int64) if len(lists) else np.zeros((0, 3), int)
        except ValueError:
            faces = [np.asarray(f, dtype=np.int64) for f in lists]
        if "texcoord" in fprops:
            tc = np.concatenate([np.asarray(t, np.float64) for t in fdata["texcoord"]])
            corner_data["uv"] = tc.reshape(-1, 2)
    elif "tristrips" in names:
        sdata = ply["tristrips"].data
        key = "vertex_indices" if "vertex_indices" in sdata.dtype.names else sdata.dtype.names[0]
        faces = _strips_to_triangles(sdata[key])
    else:
        raise MeshIOError(f"{path}: PLY has neither a 'face' nor a 'tristrips' element "
                          f"(a point cloud is not a mesh)")
    uvn = _uv_names(props)
    if uvn and "uv" not in corner_data:
        vuv = np.column_stack([vert[uvn[0]], vert[uvn[1]]]).astype(np.float64)
        flat = faces.ravel() if isinstance(faces, np.ndarray) else np.concatenate(faces)
        corner_data["uv"] = vuv[flat]
    from ..mesh import Mesh

    return Mesh.from_faces(positions, faces, repair=repair, corner_data=corner_data or None)


def dumps(mesh, *, binary=True, **options):
    """PLY bytes (binary little-endian by default, ``binary=False`` for ASCII): double x/y/z,
    int face lists, and a per-face ``texcoord`` list when the mesh has corner UVs."""
    from plyfile import PlyData, PlyElement

    if options:
        raise TypeError(f"PLY writer got unexpected options {sorted(options)}")
    verts, faces = mesh.to_faces()
    vert = np.empty(len(verts), dtype=[("x", "f8"), ("y", "f8"), ("z", "f8")])
    vert["x"], vert["y"], vert["z"] = verts.T
    _, offsets, hes = mesh.face_loops()
    fields = [("vertex_indices", "O")]
    has_uv = "uv" in mesh.corner_data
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
