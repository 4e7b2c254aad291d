"""UV footprint side by side with libigl: meshkit.uv_footprint on a ~1M-triangle UV sphere
(shapes.uv_sphere(500, 1000, uv=True); 250k with --quick), without a camera and with a 1920x1080
camera, against igl.grad applied to the u and v columns (the same per-face gradients, and
nothing else: no singular values, islands, coverage or z-buffer).

igl.grad needs one vertex per distinct (position, UV) pair, so the mesh is handed to it split
along the seams (as an OBJ loader that splits vertices would); the split is not timed. The
meshkit rows time the full report as a user calls it. The spot row (../shared) times both on a
small real mesh.
"""

import numpy as np

from ._harness import DATA, Group


def _igl_arrays(mesh):
    """Vertices split along UV seams, triangles and per-vertex UVs, for igl.grad."""
    _, offsets, hes = mesh.face_loops()
    hes = hes.reshape(-1, 3)
    uv = mesh.corner_data["uv"][hes].reshape(-1, 2)
    key = np.concatenate([mesh.he_tail[hes].reshape(-1, 1).astype(np.float64), uv], 1)
    _, first, inv = np.unique(key, axis=0, return_index=True, return_inverse=True)
    V = np.ascontiguousarray(mesh.positions[mesh.he_tail[hes].ravel()[first]])
    return V, np.ascontiguousarray(inv.reshape(-1, 3).astype(np.int64)), uv[first]


def _igl_gradients(V, F, UV, size):
    import igl

    G = igl.grad(V, F)
    return G @ (UV[:, 0] * size[0]), G @ (UV[:, 1] * size[1])


def groups(quick):
    import meshkit as mk

    size = (2048, 2048)
    mk.uv_footprint(mk.shapes.uv_sphere(8, 16, uv=True),
                    camera=mk.Camera(eye=(0, -3, 0), target=(0, 0, 0), up=(0, 0, 1),
                                     size=(8, 8)))  # compile
    mesh = mk.shapes.uv_sphere(250 if quick else 500, 500 if quick else 1000, uv=True)
    V, F, UV = _igl_arrays(mesh)
    cam = mk.Camera(eye=(0.3, -2.6, 0.9), target=(0, 0, 0), up=(0, 0, 1), fov=45,
                    size=(1920, 1080))
    rep = 3 if quick else 5
    ntri = mesh.n_faces
    out = []
    for label, camera in (("no camera", None), ("1920x1080 camera", cam)):
        g = Group(f"uv footprint {ntri // 1000}k tri, {label}")
        g.add("meshkit", lambda: mk.uv_footprint(mesh, texture_size=size, camera=camera),
              repeat=rep)
        g.add("igl.grad + G @ u, G @ v", lambda: _igl_gradients(V, F, UV, size), repeat=rep,
              note=f"{len(V)} split vertices")
        g.targets.append(("igl.grad + G @ u, G @ v", 1.5))
        out.append(g)
    spot = DATA / "keenan" / "spot_triangulated.obj"
    if spot.exists():
        m = mk.read(spot)
        Vs, Fs, UVs = _igl_arrays(m)
        g = Group(f"uv footprint spot {m.n_faces // 1000}k tri, no camera")
        g.add("meshkit", lambda: mk.uv_footprint(m, texture_size=1024), repeat=7)
        g.add("igl.grad + G @ u, G @ v", lambda: _igl_gradients(Vs, Fs, UVs, (1024, 1024)),
              repeat=7)
        out.append(g)
    return out
