"""STL (stereolithography), binary and ASCII: a soup of triangles.

Binary STL is a fixed-size record table that numpy reads directly; ASCII STL is the same data as
``vertex x y z`` lines. Triangles carry their own corner positions, so exactly coincident
positions are welded into shared vertices to recover the connectivity (first occurrence order).
"""

import re

import numpy as np

from ..errors import MeshIOError

_RECORD = np.dtype([("normal", "<f4", 3), ("v", "<f4", (3, 3)), ("attr", "<u2")])
_VERTEX = re.compile(rb"vertex\s+(\S+)\s+(\S+)\s+(\S+)")


def read(path, *, repair=False):
    with open(path, "rb") as fh:
        raw = fh.read()
    corners = None
    if len(raw) >= 84:
        (n,) = np.frombuffer(raw, "<u4", 1, 80)
        if 84 + 50 * int(n) == len(raw):
            corners = np.frombuffer(raw, _RECORD, int(n), 84)["v"].reshape(-1, 3).astype(np.float64)
    if corners is None:
        if raw.startswith(b"\xef\xbb\xbf"):
            raw = raw[3:]
        if not raw.lstrip().startswith(b"solid"):
            raise MeshIOError(f"{path}: neither a binary STL (size does not match the triangle "
                              f"count) nor an ASCII STL (no 'solid' header)")
        found = _VERTEX.findall(raw)
        if any(b"_" in t for row in found for t in row):
            raise MeshIOError(f"{path}: an ASCII STL vertex line has a value that is not a "
                              f"plain number")
        try:
            corners = np.array(found, dtype=np.float64).reshape(-1, 3)
        except ValueError:
            raise MeshIOError(f"{path}: an ASCII STL vertex line has a value that is not a "
                              f"number") from None
        if len(corners) % 3:
            raise MeshIOError(f"{path}: {len(corners)} vertex lines is not a whole number of "
                              f"triangles")
    if len(corners) == 0:
        raise MeshIOError(f"{path}: no triangles")
    uniq, first, inv = np.unique(corners, axis=0, return_index=True, return_inverse=True)
    # renumber welded vertices in order of first appearance
    order = np.argsort(first)
    rank = np.empty_like(order)
    rank[order] = np.arange(len(order))
    faces = rank[inv.ravel()].reshape(-1, 3)
    from ..mesh import Mesh

    return Mesh.from_faces(uniq[order], faces, repair=repair)


def dumps(mesh, *, binary=True, precision=None, **options):
    """STL bytes (binary by default). Polygons are triangulated (:meth:`Mesh.triangulate`);
    normals are the facet normals."""
    if options:
        raise TypeError(f"STL writer got unexpected options {sorted(options)}")
    if not mesh.is_triangle_mesh():
        mesh = mesh.triangulate()   # ear clipping: correct for non-convex polygons too
    verts, tris = mesh.to_faces()
    tris = np.asarray(tris).reshape(-1, 3)
    p = verts[tris]
    # unit normals without overflow or underflow: edges scaled per triangle first
    e1, e2 = p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]
    s = np.maximum(np.abs(e1).max(axis=1), np.abs(e2).max(axis=1))[:, None]
    s = np.where(s > 0, s, 1.0)
    n = np.cross(e1 / s, e2 / s)
    ln = np.linalg.norm(n, axis=1, keepdims=True)
    n = np.where(ln > 0, n / np.where(ln > 0, ln, 1), 0)
    if binary:
        rec = np.zeros(len(tris), _RECORD)
        rec["normal"] = n
        rec["v"] = p
        header = b"binary STL written by meshkit".ljust(80, b" ")
        return header + np.array([len(tris)], "<u4").tobytes() + rec.tobytes()
    g = "%r" if precision is None else f"%.{int(precision)}g"
    out = ["solid meshkit"]
    for nn, tri in zip(n.tolist(), p.tolist()):
        out.append(f"  facet normal {g % nn[0]} {g % nn[1]} {g % nn[2]}")
        out.append("    outer loop")
        for q in tri:
            out.append(f"      vertex {g % q[0]} {g % q[1]} {g % q[2]}")
        out.append("    endloop")
        out.append("  endfacet")
    out.append("endsolid meshkit")
    return ("\n".join(out) + "\n").encode("ascii")
