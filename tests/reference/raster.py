"""A small software rasterizer (no meshkit code): pinhole projection, z-buffer, perspective-
correct barycentric interpolation of per-corner texture coordinates, and finite differences
between neighbouring pixels. Slow and plain, for checking meshkit.texture's camera footprint.
"""

import math

import numpy as np


def pinhole(points, eye, target, up, fov_deg, width, height):
    """Pixel x (right), y (down) and view depth of world points, from the camera geometry
    directly (focal length in pixels = (height / 2) / tan(fov / 2))."""
    eye, target, up = (np.asarray(a, float) for a in (eye, target, up))
    fwd = target - eye
    fwd /= np.linalg.norm(fwd)
    right = np.cross(fwd, up)
    right /= np.linalg.norm(right)
    cam_up = np.cross(right, fwd)
    rel = np.asarray(points, float) - eye
    xc, yc, zc = rel @ right, rel @ cam_up, rel @ fwd
    f = (height / 2) / math.tan(math.radians(fov_deg) / 2)
    return width / 2 + f * xc / zc, height / 2 - f * yc / zc, zc


def rasterize(px, py, depth, tris, corner_uv, width, height):
    """Z-buffer the triangles ``tris`` ((n, 3) point indices; corner_uv (n, 3, 2) texels).

    Only triangles counter-clockwise on screen (seen from the camera) and in front of it are
    drawn. Returns (face, u, v): (height, width) arrays, face = -1 on the background, u, v the
    perspective-correct interpolated texel coordinates.
    """
    face = np.full((height, width), -1)
    inv_depth = np.full((height, width), -np.inf)   # 1 / depth is affine on screen
    u = np.full((height, width), np.nan)
    v = np.full((height, width), np.nan)
    for t, (a, b, c) in enumerate(tris):
        if min(depth[a], depth[b], depth[c]) <= 0:
            continue
        x = np.array([px[a], px[b], px[c]])
        y = np.array([py[a], py[b], py[c]])
        area = (x[1] - x[0]) * (y[2] - y[0]) - (y[1] - y[0]) * (x[2] - x[0])
        if area >= 0:      # y points down: counter-clockwise on screen has negative area here
            continue
        j0, j1 = max(int(math.floor(x.min())), 0), min(int(math.ceil(x.max())), width - 1)
        i0, i1 = max(int(math.floor(y.min())), 0), min(int(math.ceil(y.max())), height - 1)
        if j0 > j1 or i0 > i1:
            continue
        jj, ii = np.meshgrid(np.arange(j0, j1 + 1) + 0.5, np.arange(i0, i1 + 1) + 0.5)
        # barycentric coordinates of the pixel centres
        l0 = ((x[1] - jj) * (y[2] - ii) - (y[1] - ii) * (x[2] - jj)) / area
        l1 = ((x[2] - jj) * (y[0] - ii) - (y[2] - ii) * (x[0] - jj)) / area
        l2 = 1 - l0 - l1
        inside = (l0 >= 0) & (l1 >= 0) & (l2 >= 0)
        iz = np.array([1 / depth[a], 1 / depth[b], 1 / depth[c]])
        w = l0 * iz[0] + l1 * iz[1] + l2 * iz[2]
        sub = inv_depth[i0:i1 + 1, j0:j1 + 1]
        win = inside & (w > sub)
        if not win.any():
            continue
        uvt = corner_uv[t]
        uu = (l0 * iz[0] * uvt[0, 0] + l1 * iz[1] * uvt[1, 0] + l2 * iz[2] * uvt[2, 0]) / w
        vv = (l0 * iz[0] * uvt[0, 1] + l1 * iz[1] * uvt[1, 1] + l2 * iz[2] * uvt[2, 1]) / w
        sub[win] = w[win]
        face[i0:i1 + 1, j0:j1 + 1][win] = t
        u[i0:i1 + 1, j0:j1 + 1][win] = uu[win]
        v[i0:i1 + 1, j0:j1 + 1][win] = vv[win]
    return face, u, v


def footprint_by_differences(face, u, v):
    """Per pixel L = max(|(du/dx, dv/dx)|, |(du/dy, dv/dy)|) from central differences, NaN
    unless the pixel and its four neighbours belong to the same triangle."""
    H, W = face.shape
    L = np.full((H, W), np.nan)
    same = np.zeros((H, W), bool)
    c = face[1:-1, 1:-1]
    same[1:-1, 1:-1] = ((c >= 0) & (face[1:-1, 2:] == c) & (face[1:-1, :-2] == c)
                        & (face[2:, 1:-1] == c) & (face[:-2, 1:-1] == c))
    dudx = (u[1:-1, 2:] - u[1:-1, :-2]) / 2
    dvdx = (v[1:-1, 2:] - v[1:-1, :-2]) / 2
    dudy = (u[2:, 1:-1] - u[:-2, 1:-1]) / 2
    dvdy = (v[2:, 1:-1] - v[:-2, 1:-1]) / 2
    inner = np.maximum(np.hypot(dudx, dvdx), np.hypot(dudy, dvdy))
    L[1:-1, 1:-1] = np.where(same[1:-1, 1:-1], inner, np.nan)
    return L
