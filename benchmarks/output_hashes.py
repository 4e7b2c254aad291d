"""python -m benchmarks.output_hashes: SHA-256 of simplify, subdivide and remesh results.

A refactor that must not change results (kernel layout, option plumbing) is checked by running
this before and after and comparing the lines: each hashes the output's vertex positions (float64
bytes), its face-vertex lists, and every vertex, edge, face and corner attribute array. Cases:
the bundled UV sphere (data/sphere_uv.obj, UVs carried), and when ../shared/data is present the
pmp bunny (69k triangles) and fandisk (12.9k triangles, sharp features), plus the bundled creased
cube for Catmull-Clark with creases.
"""

import hashlib
import sys
from pathlib import Path

import numpy as np

_ROOT = Path(__file__).resolve().parents[1]
_SHARED = _ROOT.parent / "shared" / "data"


def digest(mesh):
    """Hex digest of a mesh's geometry, faces and attributes (stable across runs)."""
    h = hashlib.sha256()
    v, faces = mesh.to_faces()
    h.update(np.ascontiguousarray(v, np.float64).tobytes())
    for f in (faces if isinstance(faces, list) else [faces]):
        h.update(np.ascontiguousarray(np.asarray(f, np.int64)).tobytes())
    for kind in ("vertex_data", "edge_data", "face_data", "corner_data"):
        store = getattr(mesh, kind, None)
        if store is None:
            continue
        for name in sorted(store):
            h.update(f"{kind}.{name}".encode())
            h.update(np.ascontiguousarray(np.asarray(store[name])).tobytes())
    return h.hexdigest()[:16]


def cases():
    import meshkit as mk

    meshes = {"sphere_uv": _ROOT / "data" / "sphere_uv.obj",
              "cube_creases": _ROOT / "data" / "cube_creases.obj",
              "bunny": _SHARED / "pmp" / "bunny.off",
              "fandisk": _SHARED / "cad" / "fandisk.obj"}
    for name, path in meshes.items():
        if not path.exists():
            print(f"{name}: missing {path}", file=sys.stderr)
            continue
        m = mk.read(path)
        if name == "cube_creases":
            yield name, "subdivide catmull-clark 3", lambda m=m: mk.subdivide(m, "catmull-clark",
                                                                              levels=3)
            yield name, "simplify 0.25", lambda m=m: mk.simplify(m, ratio=0.25)
            yield name, "remesh 0.1 fa40", lambda m=m: mk.remesh(m, edge_length=0.1,
                                                                 feature_angle=40)
            continue
        yield name, "simplify 0.1", lambda m=m: mk.simplify(m, ratio=0.1)
        yield name, "simplify 0.02", lambda m=m: mk.simplify(m, ratio=0.02)
        yield name, "subdivide loop 2", lambda m=m: mk.subdivide(m, "loop", levels=2)
        yield name, "subdivide catmull-clark 1", lambda m=m: mk.subdivide(m, "catmull-clark",
                                                                          levels=1)
        yield name, "remesh 10", lambda m=m: mk.remesh(m, iterations=10)


def main():
    for name, job, run in cases():
        out = run()
        print(f"{name:13s} {job:28s} {out.n_faces:8d} faces  {digest(out)}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
