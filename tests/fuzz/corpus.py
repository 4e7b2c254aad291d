"""A deterministic corpus of malformed (and a few unusual but valid) mesh files.

Nothing is stored: :func:`cases` builds every file from a few small meshes at test time, so the
corpus is the same on every run and machine. Each case is (name, extension, bytes, expect):

- ``"error"``: garbage; reading must raise a meshkit error (never succeed silently);
- ``("ok", n_faces)``: unusual but valid (BOM, CRLF, mixed line endings, huge polygon ...);
  reading must succeed and give a valid mesh with that many faces;
- ``"any"``: damaged at random (truncation, byte flips); either a meshkit error or a valid
  mesh with finite positions.
"""

import io
import struct

import numpy as np

# a closed quad cube with one vt per corner and a crease: exercises every OBJ record kind
_CUBE_V = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0],
                    [0, 0, 1], [1, 0, 1], [1, 1, 1], [0, 1, 1]], float) * 0.5 + 0.006242
_CUBE_F = np.array([[0, 3, 2, 1], [4, 5, 6, 7], [0, 1, 5, 4], [1, 2, 6, 5], [2, 3, 7, 6],
                    [3, 0, 4, 7]])
# a closed octahedron (triangles) for STL and PLY tristrips
_OCTA_V = np.array([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]], float)
_OCTA_F = np.array([[0, 2, 4], [2, 1, 4], [1, 3, 4], [3, 0, 4], [2, 0, 5], [1, 2, 5], [3, 1, 5],
                    [0, 3, 5]])


def _obj(v=_CUBE_V, f=_CUBE_F, uv=True, crease=True):
    out = [f"v {x!r} {y!r} {z!r}" for x, y, z in np.asarray(v, float).tolist()]
    if uv:
        out += [f"vt {0.25 * (i % 4)!r} {0.5 * (i // 4)!r}" for i in range(len(v))]
        out += ["f " + " ".join(f"{i + 1}/{i + 1}" for i in face) for face in f]
    else:
        out += ["f " + " ".join(str(i + 1) for i in face) for face in f]
    if crease:
        out.append("t crease 2/1/0 0 1 2.5")
    return ("\n".join(out) + "\n").encode()


def _off(v=_CUBE_V, f=_CUBE_F):
    out = ["OFF", f"{len(v)} {len(f)} 0"]
    out += [f"{x!r} {y!r} {z!r}" for x, y, z in np.asarray(v, float).tolist()]
    out += [f"{len(face)} " + " ".join(map(str, face)) for face in f]
    return ("\n".join(out) + "\n").encode()


def _off_binary(v=_CUBE_V, f=_CUBE_F):
    parts = [b"OFF BINARY\n", np.array([len(v), len(f), 0], ">i4").tobytes(),
             np.asarray(v, ">f4").tobytes()]
    for face in np.asarray(f).tolist():
        parts.append(np.array([len(face), *face, 0], ">i4").tobytes())
    return b"".join(parts)


def _ply_ascii(v=_CUBE_V, f=_CUBE_F, extra_header="", face_lines=None):
    head = ["ply", "format ascii 1.0", f"element vertex {len(v)}", "property float x",
            "property float y", "property float z", f"element face {len(f)}",
            "property list uchar int vertex_indices"]
    if extra_header:
        head.append(extra_header)
    head.append("end_header")
    body = [f"{x!r} {y!r} {z!r}" for x, y, z in np.asarray(v, float).tolist()]
    body += face_lines if face_lines is not None else [
        f"{len(face)} " + " ".join(map(str, face)) for face in f]
    return ("\n".join(head + body) + "\n").encode()


def _ply_binary(v=_CUBE_V, f=_CUBE_F):
    head = ("ply\nformat binary_little_endian 1.0\n"
            f"element vertex {len(v)}\nproperty float x\nproperty float y\nproperty float z\n"
            f"element face {len(f)}\nproperty list uchar int vertex_indices\nend_header\n")
    buf = io.BytesIO()
    buf.write(head.encode())
    buf.write(np.asarray(v, "<f4").tobytes())
    for face in f:
        buf.write(struct.pack("<B", len(face)) + np.asarray(face, "<i4").tobytes())
    return buf.getvalue()


def _stl_binary(v=_OCTA_V, f=_OCTA_F, count=None):
    rec = np.zeros(len(f), [("n", "<f4", 3), ("v", "<f4", (3, 3)), ("a", "<u2")])
    rec["v"] = v[f]
    n = len(f) if count is None else count
    return b"meshkit fuzz".ljust(80, b" ") + struct.pack("<I", n) + rec.tobytes()


def _stl_ascii(v=_OCTA_V, f=_OCTA_F):
    out = ["solid fuzz"]
    for tri in v[f].tolist():
        out += ["facet normal 0 0 0", " outer loop"]
        out += [f"  vertex {x!r} {y!r} {z!r}" for x, y, z in tri]
        out += [" endloop", "endfacet"]
    out.append("endsolid fuzz")
    return ("\n".join(out) + "\n").encode()


BASES = {
    "obj": ("obj", _obj()),
    "obj_plain": ("obj", _obj(uv=False, crease=False)),
    "off": ("off", _off()),
    "off_binary": ("off", _off_binary()),
    "ply_ascii": ("ply", _ply_ascii()),
    "ply_binary": ("ply", _ply_binary()),
    "stl_ascii": ("stl", _stl_ascii()),
    "stl_binary": ("stl", _stl_binary()),
}


def _ngon(n, repeat=False):
    a = np.linspace(0, 2 * np.pi, n, endpoint=False)
    v = np.column_stack([np.cos(a), np.sin(a), np.zeros(n)])
    f = np.arange(n)
    if repeat:
        f = f.copy()
        f[-1] = 0
    return v, f


def _crafted():
    """Hand-made cases: (name, ext, data, expect)."""
    c = []
    tri = b"v 0 0 0\nv 1 0 0\nv 0 1 0\n"
    obj_err = {
        "bare_f": tri + b"f\n",
        "f_two": tri + b"f 1 2\n",
        "f_index0": tri + b"f 0 1 2\n",
        "f_out_of_range": tri + b"f 1 2 4\n",
        "f_negative_out_of_range": tri + b"f -1 -2 -4\n",
        "f_int64_overflow": tri + b"f 1 2 99999999999999999999999\n",
        "f_int64_overflow_negative": tri + b"f 1 2 -99999999999999999999999\n",
        "f_int32_overflow": tri + b"f 1 2 4294967298\n",
        "f_float_index": tri + b"f 1 2 3.0\n",
        "f_underscore_index": tri + b"f 1 2 3_0\n",
        "f_junk_token": tri + b"f 1 2 x\n",
        "f_repeat": tri + b"f 1 2 1\n",
        "v_nan": b"v nan 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
        "v_inf": b"v 0 0 0\nv inf 0 0\nv 0 1 0\nf 1 2 3\n",
        "v_overflow_to_inf": b"v 0 0 0\nv 1e999 0 0\nv 0 1 0\nf 1 2 3\n",
        "v_underscore": b"v 0 0 0\nv -0_5 0 0\nv 0 1 0\nf 1 2 3\n",
        "v_underscore_1000": b"v 0 0 0\nv 1_000 0 0\nv 0 1 0\nf 1 2 3\n",
        "v_two_coords": b"v 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
        "v_non_utf8_number": b"v 0 0 0\nv \xff 0 0\nv 0 1 0\nf 1 2 3\n",
        "vt_nan": tri + b"vt nan 0\nvt 0 0\nvt 1 1\nf 1/1 2/2 3/3\n",
        "vt_inf": tri + b"vt 0 inf\nvt 0 0\nvt 1 1\nf 1/1 2/2 3/3\n",
        "vt_missing": tri + b"f 1/1 2/2 3/3\n",
        "vn_nan": tri + b"vn nan 0 1\nf 1//1 2//1 3//1\n",
        "crease_nan": tri + b"f 1 2 3\nt crease 2/1/0 0 1 nan\n",
        "crease_negative": tri + b"f 1 2 3\nt crease 2/1/0 0 1 -1\n",
        "crease_not_edge": b"v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3\nt crease 2/1/0 0 3 1\n",
        "crease_bad_vertex": tri + b"f 1 2 3\nt crease 2/1/0 0 7 1\n",
        "crease_malformed": tri + b"f 1 2 3\nt crease 2/x/0 0 1 1\n",
        "corner_nan": tri + b"f 1 2 3\nt corner 1/1/0 0 nan\n",
        "corner_negative": tri + b"f 1 2 3\nt corner 1/1/0 0 -2\n",
        "faces_no_vertices": b"f 1 2 3\n",
        "v_trailing_junk": b"v 0 0 0 junk\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
        "v_colour_junk": b"v 0 0 0 1 0 x\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
        "empty": b"",
        "only_comments": b"# nothing\n# here\n",
        "nul_bytes": tri + b"f 1 2 3\n\0\0\0",
        "huge_repeat_face": None,   # filled below
    }
    v, f = _ngon(100_000, repeat=True)
    obj_err["huge_repeat_face"] = (
        "".join(f"v {x!r} {y!r} 0\n" for x, y, _ in v.tolist()) + "f " + " ".join(str(i + 1) for i in f)
        + "\n").encode()
    for name, data in obj_err.items():
        c.append((f"obj_{name}", "obj", data, "error"))
    v, f = _ngon(100_000)
    big_obj = ("".join(f"v {x!r} {y!r} 0\n" for x, y, _ in v.tolist()) + "f "
               + " ".join(str(i + 1) for i in f) + "\n").encode()
    obj_ok = {
        "v_w_and_colours": b"v 0 0 0 1\nv 1 0 0 1 0 0\nv 0 1 0 0.5 0.5 0.5\nf 1 2 3\n",
        "bom": b"\xef\xbb\xbf" + _obj(),
        "crlf": _obj().replace(b"\n", b"\r\n"),
        "mixed_line_endings": b"".join(
            line + (b"\r\n" if i % 2 else b"\n") for i, line in enumerate(_obj().split(b"\n"))),
        "cr_only": _obj(uv=False, crease=False).replace(b"\n", b"\r"),
        "non_utf8_comment": b"# caf\xe9 \xff\xfe\n" + _obj(),
        "tabs_and_indent": _obj().replace(b"v ", b"\tv\t").replace(b"f ", b"  f  "),
        "negative_indices": tri + b"f -3 -2 -1\n",
        "degenerate_zero_area": b"v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n",
        "huge_polygon": big_obj,
        "extra_v_values": b"v 0 0 0 1 0.5 0.5\nv 1 0 0 1 0.5 0.5\nv 0 1 0 1 0.5 0.5\nf 1 2 3\n",
        "line_continuation": b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 \\\n3\n",
        "points_only": tri,
    }
    obj_faces = {"negative_indices": 1, "degenerate_zero_area": 1, "huge_polygon": 1,
                 "v_w_and_colours": 1,
                 "extra_v_values": 1, "line_continuation": 1, "points_only": 0}
    for name, data in obj_ok.items():
        c.append((f"obj_{name}", "obj", data, ("ok", obj_faces.get(name, 6))))

    off_err = {
        "zero_length_face": b"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n0\n",
        "two_vertex_face": b"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n2 0 1\n",
        "huge_counts": b"OFF\n999999999999 1 0\n0 0 0\n",
        "huge_face_count": b"OFF\n3 999999999999 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n",
        "negative_counts": b"OFF\n-3 1 0\n",
        "count_overflow": b"OFF\n99999999999999999999999 1 0\n",
        "index_overflow": b"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 99999999999999999999999\n",
        "index_out_of_range": b"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n",
        "index_negative": b"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 -1\n",
        "float_index": b"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2.5\n",
        "float_size": b"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3.5 0 1 2\n",
        "nan_vertex": b"OFF\n3 1 0\nnan 0 0\n1 0 0\n0 1 0\n3 0 1 2\n",
        "inf_vertex": b"OFF\n3 1 0\n0 0 0\n1 -inf 0\n0 1 0\n3 0 1 2\n",
        "underscore": b"OFF\n3 1 0\n0 0 0\n1_0 0 0\n0 1 0\n3 0 1 2\n",
        "missing_face": b"OFF\n3 2 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n",
        "file_twice": _off() + _off(),
        "trailing_text": _off() + b"hello world\n",
        "vertex_junk": b"OFF\n3 1 0\n0 0 0 junk\n1 0 0\n0 1 0\n3 0 1 2\n",
        "face_junk": b"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2 extra junk\n",
        "size_mismatch": b"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n4 0 1 2\n",
        "no_header": b"3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n",
        "empty": b"",
        "header_only": b"OFF\n",
        "binary_truncated_header": b"OFF BINARY\n\0\0",
        "binary_huge_counts": b"OFF BINARY\n" + np.array([2**30, 2**30, 0], ">i4").tobytes(),
        "binary_nan": _off_binary(np.array([[np.nan, 0, 0], [1, 0, 0], [0, 1, 0]]),
                                  np.array([[0, 1, 2]])),
    }
    v, f = _ngon(100_000, repeat=True)
    off_err["huge_repeat_face"] = _off(v, [f])
    for name, data in off_err.items():
        c.append((f"off_{name}", "off", data, "error"))
    v, f = _ngon(100_000)
    off_ok = {
        "bom": b"\xef\xbb\xbf" + _off(),
        "crlf": _off().replace(b"\n", b"\r\n"),
        "comments": b"# made by hand\n" + _off().replace(b"\n3 ", b"\n# a face\n3 ", 1),
        "coff": _off().replace(b"OFF", b"COFF", 1).replace(b"\n4 ", b"\n4 ", 1),
        "counts_on_header_line": _off().replace(b"OFF\n", b"OFF ", 1),
        "huge_polygon": _off(v, [f]),
        "points_only": b"OFF\n3 0 0\n0 0 0\n1 0 0\n0 1 0\n",
        "colours": b"OFF\n3 1 0\n0 0 0 1 0 0\n1 0 0\n0 1 0\n3 0 1 2 255 0 0\n",
    }
    off_faces = {"huge_polygon": 1, "points_only": 0, "colours": 1}
    for name, data in off_ok.items():
        c.append((f"off_{name}", "off", data, ("ok", off_faces.get(name, 6))))

    tri3 = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], float)
    ply_err = {
        "zero_index_face": _ply_ascii(tri3, [[]], face_lines=["0"]),
        "two_index_face": _ply_ascii(tri3, [[0, 1]], face_lines=["2 0 1"]),
        "index_out_of_range": _ply_ascii(tri3, [[0, 1, 3]]),
        "index_negative": _ply_ascii(tri3, [[0, -1, 2]]),
        "float_index": _ply_ascii(tri3, [[0, 1, 2]]).replace(
            b"list uchar int vertex_indices", b"list uchar float vertex_indices").replace(
            b"3 0 1 2", b"3 0 1 2.5"),
        "nan_vertex": _ply_ascii(np.array([[np.nan, 0, 0], [1, 0, 0], [0, 1, 0]]), [[0, 1, 2]]),
        "inf_vertex": _ply_ascii(np.array([[0, 0, 0], [np.inf, 0, 0], [0, 1, 0]]), [[0, 1, 2]]),
        "underscore": _ply_ascii(tri3, [[0, 1, 2]]).replace(b"\n1.0 0.0 0.0", b"\n1_0 0.0 0.0"),
        "uv_out_of_range_index": (
            b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
            b"property float z\nproperty float u\nproperty float v\nelement face 1\n"
            b"property list uchar int vertex_indices\nend_header\n0 0 0 0 0\n1 0 0 1 0\n"
            b"0 1 0 0 1\n3 0 1 5\n"),
        "odd_texcoord": (
            b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
            b"property float z\nelement face 1\nproperty list uchar int vertex_indices\n"
            b"property list uchar float texcoord\nend_header\n0 0 0\n1 0 0\n0 1 0\n"
            b"3 0 1 2 5 0 0 1 0 0\n"),
        "nan_texcoord": (
            b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
            b"property float z\nelement face 1\nproperty list uchar int vertex_indices\n"
            b"property list uchar float texcoord\nend_header\n0 0 0\n1 0 0\n0 1 0\n"
            b"3 0 1 2 6 0 0 1 0 nan 1\n"),
        "tristrips_no_list": (
            b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
            b"property float z\nelement tristrips 1\nproperty int vertex_indices\nend_header\n"
            b"0 0 0\n1 0 0\n0 1 0\n0\n"),
        "tristrips_out_of_range": (
            b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
            b"property float z\nelement tristrips 1\nproperty list int int vertex_indices\n"
            b"end_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n"),
        "x_is_list": (
            b"ply\nformat ascii 1.0\nelement vertex 3\nproperty list uchar float x\n"
            b"property float y\nproperty float z\nelement face 1\n"
            b"property list uchar int vertex_indices\nend_header\n1 0 0 0\n1 1 0 0\n1 0 1 0\n"
            b"3 0 1 2\n"),
        "vertex_indices_scalar": (
            b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
            b"property float z\nelement face 1\nproperty int vertex_indices\nend_header\n"
            b"0 0 0\n1 0 0\n0 1 0\n2\n"),
        "huge_vertex_count": _ply_ascii(tri3, [[0, 1, 2]]).replace(b"element vertex 3",
                                                                    b"element vertex 999999999999"),
        "negative_count": _ply_ascii(tri3, [[0, 1, 2]]).replace(b"element vertex 3",
                                                                 b"element vertex -3"),
        "no_faces": _ply_ascii(tri3, []).replace(b"element face 0\n", b"").replace(
            b"property list uchar int vertex_indices\n", b""),
        "no_vertex_element": b"ply\nformat ascii 1.0\nelement face 0\n"
                             b"property list uchar int vertex_indices\nend_header\n",
        "not_ply": b"plx\nformat ascii 1.0\n",
        "bad_format": b"ply\nformat ascii 9.0\nend_header\n",
        "empty": b"",
        "binary_truncated": _ply_binary()[:-7],
        "binary_huge_list": _ply_binary(tri3, [[0, 1, 2]])[:-13] + b"\xff" + b"\0" * 12,
    }
    for name, data in ply_err.items():
        c.append((f"ply_{name}", "ply", data, "error"))
    ply_ok = {
        "crlf_body": _ply_ascii().replace(b"end_header\n", b"end_header\r\n"),
        "tristrips": (
            b"ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\n"
            b"property float z\nelement tristrips 1\nproperty list int int vertex_indices\n"
            b"end_header\n0 0 0\n1 0 0\n0 1 0\n1 1 0\n4 0 1 2 3\n"),
        "uv_per_vertex": (
            b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
            b"property float z\nproperty float u\nproperty float v\nelement face 1\n"
            b"property list uchar int vertex_indices\nend_header\n0 0 0 0 0\n1 0 0 1 0\n"
            b"0 1 0 0 1\n3 0 1 2\n"),
        "extra_properties": _ply_ascii(extra_header="property uchar red").replace(
            b"\n4 0 3 2 1\n", b"\n4 0 3 2 1 255\n").replace(b"\n4 4 5 6 7\n", b"\n4 4 5 6 7 0\n")
        .replace(b"\n4 0 1 5 4\n", b"\n4 0 1 5 4 1\n").replace(b"\n4 1 2 6 5\n", b"\n4 1 2 6 5 2\n")
        .replace(b"\n4 2 3 7 6\n", b"\n4 2 3 7 6 3\n").replace(b"\n4 3 0 4 7\n", b"\n4 3 0 4 7 4\n"),
    }
    ply_faces = {"tristrips": 2, "uv_per_vertex": 1}
    for name, data in ply_ok.items():
        c.append((f"ply_{name}", "ply", data, ("ok", ply_faces.get(name, 6))))

    stl_err = {
        "binary_nan": _stl_binary(np.array([[np.nan, 0, 0], [1, 0, 0], [0, 1, 0]]),
                                  np.array([[0, 1, 2]])),
        "binary_inf": _stl_binary(np.array([[np.inf, 0, 0], [1, 0, 0], [0, 1, 0]]),
                                  np.array([[0, 1, 2]])),
        "binary_count_too_large": _stl_binary(count=2**32 - 1),
        "binary_count_too_small": _stl_binary(count=3),
        "binary_zero_triangles": _stl_binary(f=np.zeros((0, 3), int)),
        "ascii_nan": _stl_ascii().replace(b"vertex 1.0 0.0 0.0", b"vertex nan 0.0 0.0", 1),
        "ascii_inf": _stl_ascii().replace(b"vertex 1.0 0.0 0.0", b"vertex 1e999 0.0 0.0", 1),
        "ascii_underscore": _stl_ascii().replace(b"vertex 1.0 0.0 0.0", b"vertex 1_0 0.0 0.0", 1),
        "ascii_four_vertices": b"solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\n"
                               b"vertex 1 0 0\nvertex 0 1 0\nvertex 1 1 0\nendloop\nendfacet\n"
                               b"endsolid x\n",
        "ascii_bad_number": _stl_ascii().replace(b"vertex 1.0 0.0 0.0", b"vertex 1.0 x 0.0", 1),
        "ascii_empty_solid": b"solid x\nendsolid x\n",
        "degenerate_triangle": _stl_binary(np.array([[0, 0, 0], [0, 0, 0], [0, 0, 0]], float),
                                           np.array([[0, 1, 2]])),
        "empty": b"",
        "not_stl": b"hello world\n",
    }
    for name, data in stl_err.items():
        c.append((f"stl_{name}", "stl", data, "error"))
    stl_ok = {
        "ascii_crlf": _stl_ascii().replace(b"\n", b"\r\n"),
        "ascii_indented_tabs": _stl_ascii().replace(b"  vertex", b"\t\tvertex"),
        "binary_header_says_solid": b"solid " + _stl_binary()[6:],
    }
    for name, data in stl_ok.items():
        c.append((f"stl_{name}", "stl", data, ("ok", 8)))
    return c


def _mutations():
    """Random damage to every base file: truncations and byte flips, seeded per case."""
    c = []
    for base, (ext, data) in BASES.items():
        n = len(data)
        for frac in (0.0, 0.05, 0.25, 0.5, 0.75, 0.95):
            c.append((f"{base}_trunc{int(frac * 100):02d}", ext, data[:int(frac * n)], "any"))
        c.append((f"{base}_trunc_last", ext, data[:-1], "any"))
        rng = np.random.default_rng(len(base) * 7919 + n)
        for k in range(10):
            b = bytearray(data)
            for pos in rng.integers(0, n, size=1 + k % 3):
                b[pos] = int(rng.integers(0, 256))
            c.append((f"{base}_flip{k}", ext, bytes(b), "any"))
        c.append((f"{base}_doubled", ext, data + data, "any"))
    return c


def cases():
    """Every corpus case, in a fixed order."""
    out = _crafted() + _mutations()
    names = [c[0] for c in out]
    assert len(set(names)) == len(names), "duplicate case names"
    return out
