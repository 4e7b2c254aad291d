"""Texture-coordinate footprint analysis, mipmap level of detail and texture sampling.

:func:`uv_footprint` measures, from the corner texture coordinates of a mesh
(``mesh.corner_data["uv"]``, so seams are honoured), how the UV layout spends texels over the
surface: the per-face Jacobian of the surface-to-texel map and its singular values, texel
density, area and conformal distortion, stretch (Sander et al. 2001), flipped, degenerate and
out-of-range faces, UV islands and seams, coverage and overlap of the unit square; and, for a
:class:`Camera`, the screen-space footprint of a pixel in texture space (du/dx, dv/dx, du/dy,
dv/dy), the mipmap level of detail D = log2 L and its histogram over the visible pixels.

:class:`Texture` and :class:`MipPyramid` sample images (numpy arrays) with nearest, bilinear and
trilinear lookup; :func:`sample_at_footprint` picks the level from a pixel's Jacobian.

Conventions
-----------
- Texture coordinates (u, v) span the unit square, v pointing up; texel coordinates are
  ``(u * width, v * height)``. Image row 0 is the top of the texture (v = 1): texel (row i,
  column j) of a ``height x width`` image is centred at ``u = (j + 0.5) / width``,
  ``v = 1 - (i + 0.5) / height``.
- Polygons are split into a fan of triangles from corner 0 (the face's ``f_he``); every per-face
  array has one row per triangle of that fan (``report.face`` names the face of each row). On a
  triangle mesh the rows are the faces, in ``mesh.face_loops()`` order.
- Screen pixels: x to the right, y down, pixel (row i, column j) centred at (j + 0.5, i + 0.5).
"""

import math

import numpy as np

from .errors import InvalidInputError, MeshIOError

__all__ = ["Camera", "UVReport", "uv_footprint", "Texture", "MipPyramid", "lod",
           "sample_at_footprint"]

#: Two corners agree across an edge (no seam) when their UVs differ by at most this much.
SEAM_TOLERANCE = 1e-10
#: Relative threshold for a degenerate triangle (surface or UV): twice its area below this
#: times the sum of its squared edge lengths.
DEGENERATE_TOLERANCE = 1e-12


# -- camera ----------------------------------------------------------------------------------

def _vec3(x, name):
    a = np.asarray(x, dtype=np.float64)
    if a.shape != (3,) or not np.all(np.isfinite(a)):
        raise InvalidInputError(f"camera {name} must be 3 finite numbers, got {x!r}")
    return a


def _size2(size, name):
    if np.ndim(size) == 0:
        size = (size, size)
    try:
        w, h = (int(s) for s in size)
        ok = len(size) == 2 and all(float(s) == int(s) for s in size)
    except (TypeError, ValueError):
        ok = False
    if not ok or w < 1 or h < 1:
        raise InvalidInputError(f"{name} must be a positive integer or a pair (width, height), "
                                f"got {size!r}")
    if w * h > _MAX_PIXELS:
        raise InvalidInputError(f"{name} {w}x{h} has more than {_MAX_PIXELS:,} pixels "
                                f"(8192 x 8192)")
    return w, h


_MAX_PIXELS = 8192 * 8192          # camera images: the z-buffer holds a few arrays per pixel


class Camera:
    """A pinhole camera, or any 4x4 view-projection matrix, with an image size in pixels.

    Parameters
    ----------
    eye, target : (3,) float
        Camera position and the point it looks at.
    up : (3,) float, default (0, 1, 0)
        Up direction (need not be orthogonal to the viewing direction, must not be parallel).
    fov : float, default 45
        Vertical field of view in degrees, in (0, 180).
    size : int or (width, height), default (640, 480)
        Image size in pixels.
    near, far : float, optional
        Clipping distances; default ``1e-3`` and ``1e6`` times the eye-target distance.
    matrix : (4, 4) float, optional
        Instead of eye/target/up/fov: an OpenGL-style view-projection matrix mapping homogeneous
        world points to clip space (``ndc = clip[:3] / clip[3]``, visible in [-1, 1]^3, NDC y up,
        NDC z increasing away from the viewer).

    Raises
    ------
    InvalidInputError
        Non-finite or degenerate parameters (eye == target, up parallel to the view direction,
        fov outside (0, 180), non-positive size or clipping distances, a singular matrix).
    """

    def __init__(self, eye=None, target=None, up=(0.0, 1.0, 0.0), fov=45.0, size=(640, 480),
                 *, near=None, far=None, matrix=None):
        self.width, self.height = _size2(size, "camera size")
        if matrix is not None:
            if eye is not None or target is not None:
                raise InvalidInputError("give either a matrix or eye/target, not both")
            m = np.asarray(matrix, dtype=np.float64)
            if m.shape != (4, 4) or not np.all(np.isfinite(m)):
                raise InvalidInputError("camera matrix must be a finite 4x4 array")
            if abs(np.linalg.det(m)) == 0.0:
                raise InvalidInputError("camera matrix is singular")
            self.matrix = m
            self.eye = self.target = self.up = self.fov = None
            return
        if eye is None or target is None:
            raise InvalidInputError("a pinhole camera needs eye and target")
        self.eye, self.target, self.up = _vec3(eye, "eye"), _vec3(target, "target"), \
            _vec3(up, "up")
        fov = float(fov)
        if not 0.0 < fov < 180.0:
            raise InvalidInputError(f"camera fov must be in (0, 180) degrees, got {fov}")
        self.fov = fov
        f = self.target - self.eye
        dist = float(np.linalg.norm(f))
        if dist == 0.0:
            raise InvalidInputError("camera eye and target coincide")
        f /= dist
        s = np.cross(f, self.up)
        if np.linalg.norm(s) <= 1e-12 * np.linalg.norm(self.up):
            raise InvalidInputError("camera up is parallel to the viewing direction")
        s /= np.linalg.norm(s)
        u = np.cross(s, f)
        near = 1e-3 * dist if near is None else float(near)
        far = 1e6 * dist if far is None else float(far)
        if not 0.0 < near < far or not math.isfinite(far):
            raise InvalidInputError(f"camera needs 0 < near < far, got near={near}, far={far}")
        view = np.eye(4)
        view[0, :3], view[1, :3], view[2, :3] = s, u, -f
        view[:3, 3] = -view[:3, :3] @ self.eye
        t = 1.0 / math.tan(math.radians(fov) / 2.0)
        proj = np.zeros((4, 4))
        proj[0, 0] = t * self.height / self.width
        proj[1, 1] = t
        proj[2, 2] = (far + near) / (near - far)
        proj[2, 3] = 2.0 * far * near / (near - far)
        proj[3, 2] = -1.0
        self.near, self.far = near, far
        self.matrix = proj @ view

    @classmethod
    def parse(cls, spec):
        """A camera from ``"eye=X,Y,Z,target=X,Y,Z[,up=X,Y,Z][,fov=DEG][,size=WxH]"`` (the CLI's
        ``--camera``); raises InvalidInputError naming the bad part."""
        keys = {"eye": 3, "target": 3, "up": 3, "fov": 1, "size": 1, "near": 1, "far": 1}
        out, key, vals = {}, None, []
        for tok in str(spec).replace(" ", "").split(","):
            if "=" in tok:
                if key is not None:
                    out[key] = vals
                key, tok = tok.split("=", 1)
                if key not in keys:
                    raise InvalidInputError(f"camera: unknown key {key!r} (use "
                                            f"{', '.join(keys)})")
                if key in out:
                    raise InvalidInputError(f"camera: {key} given twice")
                vals = []
            if key is None:
                raise InvalidInputError(f"camera: expected key=value, got {tok!r}")
            vals.append(tok)
        if key is not None:
            out[key] = vals
        kw = {}
        for k, v in out.items():
            if len(v) != keys[k]:
                raise InvalidInputError(f"camera: {k} needs {keys[k]} value(s), got {len(v)}")
            if k == "size":
                parts = v[0].lower().split("x")
                try:
                    kw["size"] = tuple(int(p) for p in parts)
                except ValueError:
                    raise InvalidInputError(f"camera: size must be WxH, got {v[0]!r}") from None
                if len(parts) != 2:
                    raise InvalidInputError(f"camera: size must be WxH, got {v[0]!r}")
                continue
            try:
                nums = [float(x) for x in v]
            except ValueError:
                raise InvalidInputError(f"camera: {k} must be numbers, got {','.join(v)!r}") \
                    from None
            kw[k] = nums if keys[k] == 3 else nums[0]
        for k in ("eye", "target"):
            if k not in kw:
                raise InvalidInputError(f"camera: missing {k}=X,Y,Z")
        return cls(**kw)

    def clip(self, points):
        """(n, 4) float: clip-space coordinates of (n, 3) world points."""
        p = np.asarray(points, dtype=np.float64)
        m = self.matrix
        out = np.empty((len(p), 4))
        for r in range(4):   # column by column: a (n, 3) @ (3, 4) product is slow in BLAS here
            out[:, r] = p[:, 0] * m[r, 0] + p[:, 1] * m[r, 1] + p[:, 2] * m[r, 2] + m[r, 3]
        return out

    def to_pixels(self, clip):
        """Pixel coordinates (x right, y down) and NDC depth of clip-space points:
        ``(x, y, z)``, each (n,) float."""
        w = clip[:, 3]
        with np.errstate(divide="ignore", invalid="ignore"):
            x = (clip[:, 0] / w + 1.0) * (0.5 * self.width)
            y = (1.0 - clip[:, 1] / w) * (0.5 * self.height)
            z = clip[:, 2] / w
        return x, y, z

    def as_dict(self):
        d = {"size": [self.width, self.height]}
        if self.eye is not None:
            d.update(eye=self.eye.tolist(), target=self.target.tolist(), up=self.up.tolist(),
                     fov=self.fov)
        else:
            d["matrix"] = self.matrix.tolist()
        return d

    def __repr__(self):
        if self.eye is None:
            return f"Camera(matrix=..., size=({self.width}, {self.height}))"
        return (f"Camera(eye={self.eye.tolist()}, target={self.target.tolist()}, "
                f"up={self.up.tolist()}, fov={self.fov}, size=({self.width}, {self.height}))")


# -- the report ------------------------------------------------------------------------------

class UVReport:
    """What :func:`uv_footprint` measured.

    Attributes
    ----------
    faces : dict of str -> ndarray
        Per-row arrays (one row per triangle of the fan triangulation; see the module notes),
        also reachable as attributes (``report.stretch_l2``). Always present: ``face`` (int, the
        face of the row), ``corners`` ((n, 3) int, the halfedges of its corners), ``area``
        (surface area), ``uv_area`` (signed area in texels^2), ``grad_u``, ``grad_v`` ((n, 3),
        texels per unit length), ``jacobian`` ((n, 2, 2), texels per unit length, in the frame
        ``t1 = (p1 - p0) / |p1 - p0|``, ``t2 = n x t1``), ``singular_values`` ((n, 2), s1 >= s2),
        ``det``, ``density``, ``area_distortion``, ``conformal_distortion``, ``stretch_l2``,
        ``stretch_linf``, ``sander_l2``, ``sander_linf``, ``flipped``, ``degenerate``,
        ``outside``, ``island``. With a camera also ``visible``, ``front_facing``, ``pixels``,
        ``screen_point`` ((n, 2)), ``dudx``, ``dvdx``, ``dudy``, ``dvdy`` (texels per pixel),
        ``L`` and ``D``.
    summary : dict
        JSON-serializable mesh-wide numbers (see docs/uv.md).
    pixel_face : (height, width) int or None
        With a camera: the row whose triangle owns each pixel (-1: background).
    """

    def __init__(self, faces, summary, pixel_face=None, n_face_slots=None):
        self.faces = faces
        self.summary = summary
        self.pixel_face = pixel_face
        self.n_face_slots = n_face_slots

    def face_values(self, name):
        """(n_face_slots,) float: a per-row quantity per mesh face slot, ready for
        ``mesh.face_data`` or ``viz.screenshot(scalars=...)``: the area-weighted mean over the
        face's fan triangles (the value itself on a triangle mesh); NaN on dead faces and
        where the value is not finite."""
        x = np.asarray(self.faces[name], dtype=np.float64)
        if x.ndim != 1:
            raise InvalidInputError(f"{name!r} is not a scalar per-face quantity")
        n = self.n_face_slots
        out = np.full(n, np.nan)
        ok = np.isfinite(x)
        if len(x) == len(np.unique(self.face)):
            out[self.face[ok]] = x[ok]
            return out
        w = self.area * ok
        num = np.bincount(self.face, weights=np.where(ok, x, 0.0) * w, minlength=n)
        den = np.bincount(self.face, weights=w, minlength=n)
        with np.errstate(invalid="ignore", divide="ignore"):
            res = num / den
        out[den > 0] = res[den > 0]
        return out

    def plot(self, path, *, title=None):
        """Histograms of texel density, stretch (L2 per face) and, with a camera, D weighted
        by pixels, written to a PNG file (atomically). Needs matplotlib (``meshkit[viz]``)."""
        import os

        from ._optional import require

        matplotlib = require("matplotlib", "meshkit.texture.UVReport.plot")
        matplotlib.use("Agg")
        plt = require("matplotlib.pyplot", "meshkit.texture.UVReport.plot")
        path = os.fspath(path)
        directory = os.path.dirname(os.path.abspath(path))
        if not os.path.isdir(directory):
            raise InvalidInputError(f"{path}: directory {directory} does not exist")
        good = ~self.degenerate
        cam = self.summary.get("camera")
        n = 3 if cam else 2
        fig, axes = plt.subplots(1, n, figsize=(4.2 * n, 3.4), constrained_layout=True)
        dens = self.density[good]
        axes[0].hist(dens, bins=60, weights=self.area[good], color="tab:blue")
        axes[0].set_xlabel("texel density (texels per unit length)")
        axes[0].set_ylabel("surface area")
        st = self.stretch_l2[good]
        st = st[np.isfinite(st)]
        hi = np.percentile(st, 99.5) if len(st) else 1.0
        axes[1].hist(np.minimum(st, hi), bins=60, weights=self.area[good][np.isfinite(
            self.stretch_l2[good])], color="tab:orange")
        axes[1].set_xlabel("stretch L2 (1 = uniform; clipped at p99.5)")
        if cam:
            h = cam["D_histogram"]
            e = np.asarray(h["edges"])
            axes[2].bar(e[:-1], h["pixels"], width=np.diff(e), align="edge", color="tab:green")
            axes[2].axvline(0.0, color="k", lw=0.8)
            axes[2].set_xlabel("D = log2 texels per pixel (< 0 magnified)")
            axes[2].set_ylabel("pixels")
        if title:
            fig.suptitle(title)
        root, ext = os.path.splitext(path)
        tmp = f"{root}.tmp{os.getpid()}{ext or '.png'}"
        try:
            fig.savefig(tmp, dpi=110)
            os.replace(tmp, path)
        finally:
            plt.close(fig)
            if os.path.exists(tmp):
                os.unlink(tmp)
        return path

    def __getattr__(self, name):
        faces = self.__dict__.get("faces", {})
        if name in faces:
            return faces[name]
        raise AttributeError(name)

    def as_dict(self, per_face=False):
        """The summary (and with ``per_face=True`` every per-face array as lists), ready for
        ``json.dumps``."""
        d = dict(self.summary)
        if per_face:
            d["faces"] = {k: _jsonable(v) for k, v in self.faces.items()}
        return d

    def table(self):
        """The summary as an aligned text table for the terminal."""
        s = self.summary
        rows = [
            ("faces (triangles)", f"{s['faces']} ({s['triangles']})"),
            ("texture size", "x".join(str(x) for x in s["texture_size"])),
            ("surface area", _g(s["surface_area"])),
            ("UV area (unit square share)", _g(s["uv_area"])),
            ("texel density p5/p50/p95", "/".join(_g(s["density"][k])
                                                  for k in ("p5", "p50", "p95"))
             + " texels per unit"),
            ("density spread p95/p5", _g(s["density"]["spread"])),
            ("mean density (sqrt texels/area)", _g(s["density"]["mean"])),
            ("stretch L2 (mesh) / Linf (max)", f"{_g(s['stretch']['l2'])} / "
                                               f"{_g(s['stretch']['linf'])}"),
            ("Sander L2 (mesh) / Linf (max)", f"{_g(s['stretch']['sander_l2'])} / "
                                              f"{_g(s['stretch']['sander_linf'])}"),
            ("conformal distortion p50/p95/max",
             "/".join(_g(s["conformal_distortion"][k]) for k in ("p50", "p95", "max"))),
            ("area distortion p5/p95", "/".join(_g(s["area_distortion"][k])
                                                for k in ("p5", "p95"))),
            ("flipped / degenerate / outside [0,1]^2",
             f"{s['flipped_faces']} / {s['degenerate_faces']} / {s['outside_faces']}"),
            ("UV islands", str(s["islands"])),
            ("seam edges (length)", f"{s['seam_edges']} ({_g(s['seam_length'])})"),
            (f"coverage at {s['coverage']['resolution']}^2",
             f"{100 * s['coverage']['covered']:.1f}% covered, "
             f"{100 * s['coverage']['overlap']:.2f}% overlapped"),
            ("overlapping island pairs", str(s["coverage"]["overlapping_island_pairs"])),
        ]
        cam = s.get("camera")
        if cam:
            rows += [
                ("camera image", "x".join(str(x) for x in cam["size"])),
                ("visible / front-facing faces", f"{cam['visible_faces']} / "
                                                 f"{cam['front_facing_faces']}"),
                ("covered pixels", str(cam["covered_pixels"])),
                ("D (log2 texels/pixel) p5/p50/p95",
                 "/".join(_g(cam["D"][k]) for k in ("p5", "p50", "p95"))),
                (f"minified (D > {_g(cam['minify_above'])})",
                 f"{100 * cam['minified_share']:.1f}% of pixels"),
                (f"magnified (D < {_g(cam['magnify_below'])})",
                 f"{100 * cam['magnified_share']:.1f}% of pixels"),
            ]
        width = max(len(k) for k, _ in rows)
        return "\n".join(f"{k:<{width}}  {v}" for k, v in rows)


def _g(x):
    if x is None:
        return "-"
    return f"{x:.4g}"


def _jsonable(v):
    if isinstance(v, np.ndarray):
        if v.dtype.kind == "f":
            return [None if not math.isfinite(x) else x for x in v.ravel().tolist()] \
                if v.ndim == 1 else [_jsonable(r) for r in v]
        return v.tolist()
    return v


def _num(x):
    """A float for JSON: None for NaN/inf."""
    x = float(x)
    return x if math.isfinite(x) else None


def _percentiles(x, weights=None):
    x = np.asarray(x, dtype=np.float64)
    ok = np.isfinite(x)
    if weights is not None:
        ok &= np.asarray(weights) > 0
    x = x[ok]
    if len(x) == 0:
        return {"p5": None, "p50": None, "p95": None, "min": None, "max": None}
    if weights is None:
        p = np.percentile(x, [5, 50, 95])
    else:
        w = np.asarray(weights, dtype=np.float64)[ok]
        order = np.argsort(x)
        cw = np.cumsum(w[order])
        p = x[order][np.minimum(np.searchsorted(cw, np.array([0.05, 0.5, 0.95]) * cw[-1]),
                                len(x) - 1)]
    return {"p5": _num(p[0]), "p50": _num(p[1]), "p95": _num(p[2]), "min": _num(x.min()),
            "max": _num(x.max())}


# -- footprint -------------------------------------------------------------------------------

def _fan(mesh):
    """Rows of the fan triangulation: (face of each row, (n, 3) corner halfedges, face_ids)."""
    face_ids, offsets, hes = mesh.face_loops()
    deg = np.diff(offsets)
    if len(deg) and deg.min() == deg.max() == 3:
        return face_ids, hes.reshape(-1, 3).astype(np.int64), face_ids
    ntri = deg - 2
    row_face = np.repeat(np.arange(len(deg)), ntri)
    start = np.repeat(offsets[:-1], ntri)
    k = np.arange(len(row_face)) - np.repeat(np.cumsum(ntri) - ntri, ntri) + 1
    corners = np.stack([hes[start], hes[start + k], hes[start + k + 1]], 1).astype(np.int64)
    return face_ids[row_face], corners, face_ids


def _texture_size(texture_size):
    if np.ndim(texture_size) == 0:
        texture_size = (texture_size, texture_size)
    try:
        w, h = (float(s) for s in texture_size)
        ok = len(texture_size) == 2
    except (TypeError, ValueError):
        ok = False
    if not ok or not (w > 0 and h > 0 and math.isfinite(w) and math.isfinite(h)):
        raise InvalidInputError(f"texture_size must be a positive number or a pair "
                                f"(width, height), got {texture_size!r}")
    if not (w * h > 0 and math.isfinite(w * h)):       # texel areas divide by w * h
        raise InvalidInputError(f"texture_size {texture_size!r}: width x height must be a "
                                f"finite positive number of texels")
    return w, h


def _jacobians(P, du1, dv1, du2, dv2):
    """Per-triangle Jacobians, struct-of-arrays (every input and output row contiguous).

    P : three (3, n) arrays, the x, y, z of corners 0, 1, 2; du1, dv1, du2, dv2 : (n,) texel
    coordinate differences corner 1 - corner 0 and corner 2 - corner 0. Returns grad_u, grad_v
    ((n, 3) views, texels per unit length), the Jacobian entries j00, j01, j10, j11 in the frame
    (t1, t2), twice the area, and the surface-degenerate mask.
    """
    e1 = [c[1] - c[0] for c in P]
    e2 = [c[2] - c[0] for c in P]
    a = e1[0] * e1[0] + e1[1] * e1[1] + e1[2] * e1[2]
    b = e1[0] * e2[0] + e1[1] * e2[1] + e1[2] * e2[2]
    c = e2[0] * e2[0] + e2[1] * e2[1] + e2[2] * e2[2]
    cx = e1[1] * e2[2] - e1[2] * e2[1]
    cy = e1[2] * e2[0] - e1[0] * e2[2]
    cz = e1[0] * e2[1] - e1[1] * e2[0]
    gram = cx * cx + cy * cy + cz * cz            # |e1 x e2|^2 = a c - b^2, without cancelling
    area2 = np.sqrt(gram)
    degenerate = ~(area2 > DEGENERATE_TOLERANCE * (a + c))
    n = len(a)
    with np.errstate(divide="ignore", invalid="ignore"):
        inv = 1.0 / gram
        inv[degenerate] = np.nan
        # grad f = alpha e1 + beta e2 with G [alpha, beta] = [f1 - f0, f2 - f0]
        grads = []
        for d1, d2 in ((du1, du2), (dv1, dv2)):
            alpha = (c * d1 - b * d2) * inv
            beta = (a * d2 - b * d1) * inv
            g = np.empty((3, n))
            for k in range(3):
                np.multiply(alpha, e1[k], out=g[k])
                g[k] += beta * e2[k]
            grads.append(g.T)
        # frame t1 = e1 / |e1|, t2 = n x t1 = (e2 - (b / a) e1) |e1| / (2 A): since
        # grad f . e_k = df_k, grad f . t1 = df1 / |e1| and
        # grad f . t2 = (df2 - (b / a) df1) |e1| / (2 A)
        inv_sa = 1.0 / np.sqrt(a)
        inv_sa[degenerate] = np.nan
        ba = b / a
        k2 = inv_sa * a / area2
        j00, j10 = du1 * inv_sa, dv1 * inv_sa
        j01, j11 = (du2 - ba * du1) * k2, (dv2 - ba * dv1) * k2
    return grads[0], grads[1], (j00, j01, j10, j11), area2, degenerate


def _sv2(a, b, c, d):
    # [[a, b], [c, d]] is the sum of a rotation-scale [[E, -H], [H, E]] and a reflection-scale
    # [[F, G], [G, -F]] part (Blinn 1996, "Consider the lowly 2x2 matrix"); with Q = |(E, H)|
    # and R = |(F, G)|, s1 = Q + R and s2 = |Q - R|. Unlike the formula through the trace and
    # determinant of J^T J, nothing cancels when s1 and s2 are close.
    q = np.hypot((a + d) * 0.5, (c - b) * 0.5)
    r = np.hypot((a - d) * 0.5, (c + b) * 0.5)
    return q + r, np.abs(q - r)


def singular_values_2x2(jac):
    """(n, 2) float: singular values s1 >= s2 >= 0 of (n, 2, 2) matrices, in closed form
    (Blinn's decomposition into a rotation-scale and a reflection-scale part)."""
    j = np.asarray(jac, dtype=np.float64)
    s1, s2 = _sv2(j[..., 0, 0], j[..., 0, 1], j[..., 1, 0], j[..., 1, 1])
    return np.stack([s1, s2], -1)


def _islands(mesh, rows_face, face_ids, u, v):
    """UV islands of the faces (through interior edges whose two sides' corner UVs agree),
    seam edges and their total length."""
    from ._kernels import charts

    ne = mesh.n_edge_slots
    nh = mesh.n_halfedge_slots
    pos = np.full(mesh.n_face_slots, -1, np.int64)
    pos[face_ids] = np.arange(len(face_ids))
    labels = np.empty(len(face_ids), np.int64)
    seam = np.empty(ne, np.bool_)
    n_islands = charts.uv_islands(mesh.he_next, mesh.he_face, mesh.e_dead[:ne], u[:nh],
                                  v[:nh], SEAM_TOLERANCE, pos, labels, seam)
    se = np.flatnonzero(seam)
    ev = mesh.he_tail[np.stack([2 * se, 2 * se + 1], 1)]
    seam_len = float(np.linalg.norm(mesh.positions[ev[:, 0]] - mesh.positions[ev[:, 1]],
                                    axis=1).sum()) if len(se) else 0.0
    return labels[pos[rows_face]], int(n_islands), int(len(se)), seam_len


def _coverage(uu, vv, island, degenerate, resolution):
    from ._kernels import raster

    r = int(resolution)
    label = np.where(degenerate, -1, island).astype(np.int64)
    count = np.empty(r * r, np.int32)
    first = np.empty(r * r, np.int32)
    other = np.empty(r * r, np.int32)
    raster.coverage(uu, vv, label, r, count, first, other)
    both = other >= 0
    pairs = np.unique(np.sort(np.stack([first[both], other[both]], 1), axis=1), axis=0) \
        if both.any() else np.zeros((0, 2), np.int64)
    return {"resolution": r,
            "covered": float(np.count_nonzero(count) / (r * r)),
            "overlap": float(np.count_nonzero(count > 1) / (r * r)),
            "overlapping_island_pairs": int(len(pairs)),
            "island_pairs": pairs[:20].tolist()}


def _screen_derivatives(x, y, q, tu, tv, px, py):
    """Derivatives of perspective-correct u, v (texels) w.r.t. pixel x, y at (px, py).

    x, y, q : (3, n) pixel coordinates and 1 / w of the corners; tu, tv : (3, n) texel
    coordinates. 1/w and u/w are affine in screen space, so u = (u/w) / (1/w) there.
    """
    m00, m01 = x[1] - x[0], y[1] - y[0]
    m10, m11 = x[2] - x[0], y[2] - y[0]
    inv = 1.0 / (m00 * m11 - m01 * m10)
    ox, oy = px - x[0], py - y[0]

    def grad(f0, f1, f2):
        d1, d2 = f1 - f0, f2 - f0
        return (m11 * d1 - m01 * d2) * inv, (m00 * d2 - m10 * d1) * inv

    gqx, gqy = grad(q[0], q[1], q[2])
    inv_qp = 1.0 / (q[0] + gqx * ox + gqy * oy)
    out = []
    for t in (tu, tv):
        f0, f1, f2 = t[0] * q[0], t[1] * q[1], t[2] * q[2]
        gx, gy = grad(f0, f1, f2)
        val = (f0 + gx * ox + gy * oy) * inv_qp
        out.append(((gx - val * gqx) * inv_qp, (gy - val * gqy) * inv_qp))
    (dudx, dudy), (dvdx, dvdy) = out
    return dudx, dvdx, dudy, dvdy


def _camera_footprint(camera, positions, tails, uu, vv, texture_size, degenerate,
                      minify_above, magnify_below, bin_width):
    from ._kernels import raster

    n = tails.shape[1]
    clip = camera.clip(positions)                  # per vertex slot, gathered per corner below
    x, y, z = camera.to_pixels(clip)
    w = clip[:, 3]
    with np.errstate(invalid="ignore"):
        inside_v = (w > 0) & (clip[:, 2] >= -w) & (clip[:, 2] <= w)
        inside_v &= np.isfinite(x) & np.isfinite(y) & np.isfinite(z)
    W, H = camera.width, camera.height
    owner = np.empty(W * H, np.int32)
    zbuf = np.empty(W * H, np.float64)
    front = np.empty(n, np.bool_)
    # culling (frustum, back faces) happens in the kernel, as the rasterizer does it
    raster.zbuffer(x, y, z, inside_v, tails, degenerate, W, H, owner, zbuf, front)
    pix = np.empty(n, np.int64)
    sx, sy = np.empty(n), np.empty(n)
    raster.owner_stats(owner, W, pix, sx, sy)
    visible = pix > 0
    vis = np.flatnonzero(visible)
    block = np.full((8, n), np.nan)                # one allocation for the per-face results
    dudx, dvdx, dudy, dvdy, L, D, px, py = block
    with np.errstate(divide="ignore", invalid="ignore"):
        # derivatives only where they are used: the visible rows
        px[vis], py[vis] = sx[vis] / pix[vis], sy[vis] / pix[vis]
        tvis = tails[:, vis]
        q = 1.0 / w[tvis]
        d = _screen_derivatives(x[tvis], y[tvis], q, uu[:, vis] * texture_size[0],
                                vv[:, vis] * texture_size[1], px[vis], py[vis])
        dudx[vis], dvdx[vis], dudy[vis], dvdy[vis] = d
        L[vis], D[vis] = _footprint_lod(*d)
    arrays = {"front_facing": front, "visible": visible, "pixels": pix,
              "screen_point": block[6:8].T, "dudx": dudx, "dvdx": dvdx,
              "dudy": dudy, "dvdy": dvdy, "L": L, "D": D}
    total = int(pix.sum())
    ok = visible & np.isfinite(D)
    weights = pix[ok].astype(np.float64)
    Dv = D[ok]
    if len(Dv):
        lo = math.floor(Dv.min() / bin_width) * bin_width
        hi = math.ceil(Dv.max() / bin_width) * bin_width
        edges = np.arange(lo, hi + 1.5 * bin_width, bin_width)
        hist, edges = np.histogram(Dv, bins=edges, weights=weights)
    else:
        hist, edges = np.zeros(0), np.zeros(1)
    summary = {
        **camera.as_dict(),
        "front_facing_faces": int(front.sum()),
        "visible_faces": int(visible.sum()),
        "hidden_faces": int((front & ~visible).sum()),
        "covered_pixels": total,
        "covered_share": total / (W * H),
        "D": _percentiles(D[ok], weights),
        "minify_above": float(minify_above),
        "magnify_below": float(magnify_below),
        "minified_share": float(weights[Dv > minify_above].sum() / total) if total else 0.0,
        "magnified_share": float(weights[Dv < magnify_below].sum() / total) if total else 0.0,
        "D_histogram": {"edges": edges.tolist(), "pixels": hist.astype(np.int64).tolist()},
    }
    return arrays, summary, owner.reshape(H, W)


def uv_footprint(mesh, *, texture_size=(2048, 2048), uv="uv", camera=None,
                 coverage_resolution=1024, minify_above=0.0, magnify_below=0.0,
                 bin_width=0.5):
    """Texture-space footprint of a mesh's UV layout, and of a camera's pixels.

    Parameters
    ----------
    mesh : Mesh
        Any polygon mesh with per-corner texture coordinates in ``mesh.corner_data[uv]``.
    texture_size : int or (width, height), default (2048, 2048)
        Texture resolution in texels; u is scaled by width and v by height.
    uv : str, default "uv"
        Name of the corner attribute holding (n_halfedge_slots, 2) float texture coordinates.
    camera : Camera, optional
        With a camera: per-face screen-space derivatives, L, D, covered pixels and the D
        histogram of the view (see Notes).
    coverage_resolution : int, default 1024
        Side of the grid over the unit UV square used for coverage and overlap.
    minify_above, magnify_below : float, default 0
        D thresholds of the minified (aliasing without mipmaps) and magnified (blurred) pixel
        shares.
    bin_width : float, default 0.5
        Width of the D histogram bins.

    Returns
    -------
    UVReport
        Per-face arrays (one row per triangle of each face's fan), a JSON-serializable summary
        and ``.table()``.

    Raises
    ------
    InvalidInputError
        No such corner attribute or wrong shape, bad texture size, resolution or camera.

    Notes
    -----
    Per triangle with corners p0, p1, p2 and texel coordinates t_i = (u_i w, v_i h), the
    gradients of the linear interpolants are ``grad f = alpha e1 + beta e2`` with
    ``e_k = p_k - p0`` and ``[alpha, beta] = G^-1 [f1 - f0, f2 - f0]``, G the Gram matrix of
    (e1, e2): the same per-face gradients as ``igl.grad``. The Jacobian J (2x2, texels per unit
    length, in an orthonormal frame of the face) has singular values s1 >= s2; ``det J < 0`` is
    a flipped face. With rho = sqrt(total texel area / total surface area) (the mesh-wide mean
    density): ``density = sqrt(|det J|)``, ``area_distortion = |det J| / rho^2``,
    ``conformal_distortion = s1 / s2``, ``stretch_l2 = sqrt((s1^2 + s2^2) / 2) / rho``,
    ``stretch_linf = s1 / rho`` (Sander et al. 2001's L2 and Linf norms of the normalized
    surface-to-texture map), and ``sander_l2``, ``sander_linf`` the same norms of the inverse
    (texture-to-surface) map, Sander et al.'s original orientation (singular values rho / s2,
    rho / s1). The mesh norms are area-weighted root mean squares; a map that is a similarity
    everywhere scores 1 in both.

    Camera: faces with all corners between the near and far planes, counter-clockwise on
    screen and not degenerate are drawn into a z-buffer at the image resolution (pixel
    centres); a face is visible when it owns at least one pixel. Its derivatives are the exact
    perspective-correct derivatives at the centroid of its pixels, L = max(|(du/dx, dv/dx)|,
    |(du/dy, dv/dy)|) in texels per pixel and D = log2 L (negative: magnification); the
    histogram and shares weigh each face by its pixels.
    """
    from .mesh import Mesh

    if not isinstance(mesh, Mesh):
        raise InvalidInputError(f"uv_footprint needs a meshkit Mesh, got {type(mesh).__name__}")
    if uv not in mesh.corner_data:
        raise InvalidInputError(f"mesh has no corner attribute {uv!r} (texture coordinates); "
                                f"corner attributes: {sorted(mesh.corner_data) or 'none'}")
    uvs = np.asarray(mesh.corner_data[uv], dtype=np.float64)
    if uvs.ndim != 2 or uvs.shape[1] != 2:
        raise InvalidInputError(f"corner attribute {uv!r} must have 2 columns, got shape "
                                f"{uvs.shape}")
    tw, th = _texture_size(texture_size)
    res = int(coverage_resolution) if float(coverage_resolution) == int(coverage_resolution) \
        else 0
    if not 1 <= res <= 16384:
        raise InvalidInputError(f"coverage_resolution must be an integer in [1, 16384], got "
                                f"{coverage_resolution!r}")
    if camera is not None and not isinstance(camera, Camera):
        raise InvalidInputError(f"camera must be a meshkit.texture.Camera, got "
                                f"{type(camera).__name__}")
    for name, val in (("minify_above", minify_above), ("magnify_below", magnify_below),
                      ("bin_width", bin_width)):
        if not math.isfinite(float(val)):
            raise InvalidInputError(f"{name} must be finite")
    if not bin_width > 0:
        raise InvalidInputError("bin_width must be positive")

    if mesh.n_faces == 0:
        raise InvalidInputError("mesh has no faces")
    rows_face, corners, face_ids = _fan(mesh)
    cT = np.ascontiguousarray(corners.T)                 # (3, n): corner k of every row
    tails = mesh.he_tail[cT].astype(np.int64)           # (3, n) vertex of each corner
    pos = mesh.positions
    P = [np.ascontiguousarray(pos[:, k])[tails] for k in range(3)]
    ucol, vcol = np.ascontiguousarray(uvs[:, 0]), np.ascontiguousarray(uvs[:, 1])
    uu, vv = ucol[cT], vcol[cT]
    with np.errstate(invalid="ignore"):
        d1u, d1v, d2u, d2v = uu[1] - uu[0], vv[1] - vv[0], uu[2] - uu[0], vv[2] - vv[0]
        grad_u, grad_v, (j00, j01, j10, j11), area2, surf_degen = _jacobians(
            P, d1u * tw, d1v * th, d2u * tw, d2v * th)
        area = 0.5 * area2
        umin, umax = np.minimum(np.minimum(uu[0], uu[1]), uu[2]), \
            np.maximum(np.maximum(uu[0], uu[1]), uu[2])
        vmin, vmax = np.minimum(np.minimum(vv[0], vv[1]), vv[2]), \
            np.maximum(np.maximum(vv[0], vv[1]), vv[2])
        missing = ~(np.isfinite(umin) & np.isfinite(umax) & np.isfinite(vmin)
                    & np.isfinite(vmax))        # min / max propagate NaN
        outside = (umin < 0) | (umax > 1) | (vmin < 0) | (vmax > 1)
        uv_cross = d1u * d2v - d1v * d2u
        uv_degen = ~(np.abs(uv_cross) > DEGENERATE_TOLERANCE
                     * (d1u * d1u + d1v * d1v + d2u * d2u + d2v * d2v))
    degenerate = surf_degen | uv_degen | missing
    with np.errstate(divide="ignore", invalid="ignore"):
        det = uv_cross * (tw * th) / area2     # = j00 j11 - j01 j10
        det[surf_degen] = np.nan
    jac4 = np.empty((2, 2, len(det)))
    jac4[0, 0], jac4[0, 1], jac4[1, 0], jac4[1, 1] = j00, j01, j10, j11
    jac = jac4.transpose(2, 0, 1)
    s1, s2 = _sv2(j00, j01, j10, j11)
    absdet = np.abs(det)
    sv2 = np.empty((2, len(det)))
    sv2[0], sv2[1] = s1, s2
    sv = sv2.T
    uv_area = (0.5 * tw * th) * uv_cross
    good = ~degenerate
    all_good = bool(good.all())

    def G(x):      # the non-degenerate rows (no copy when that is all of them)
        return x if all_good else x[good]

    total_area = float(G(area).sum())
    total_texels = float(np.abs(G(uv_area)).sum())
    rho = math.sqrt(total_texels / total_area) if total_area > 0 and total_texels > 0 \
        else float("nan")
    with np.errstate(divide="ignore", invalid="ignore"):
        s1n, s2n = s1 / rho, s2 / rho
        density = np.sqrt(absdet)
        area_distortion = absdet / rho ** 2
        conformal = s1 / s2
        stretch_l2 = np.sqrt((s1n * s1n + s2n * s2n) * 0.5)
        stretch_linf = s1n
        sander_linf = 1 / s2n
        sander_l2 = np.sqrt((1 / (s1n * s1n) + sander_linf * sander_linf) * 0.5)
        flipped = good & (det < 0)
    island, n_islands, n_seams, seam_len = _islands(mesh, rows_face, face_ids, ucol, vcol)

    faces = {"face": rows_face, "corners": corners, "area": area, "uv_area": uv_area,
             "grad_u": grad_u, "grad_v": grad_v, "jacobian": jac, "singular_values": sv,
             "det": det, "density": density, "area_distortion": area_distortion,
             "conformal_distortion": conformal, "stretch_l2": stretch_l2,
             "stretch_linf": stretch_linf, "sander_l2": sander_l2, "sander_linf": sander_linf,
             "flipped": flipped, "degenerate": degenerate, "outside": outside,
             "island": island}
    a_good = G(area)

    def rms(x):
        return _num(np.sqrt(np.dot(a_good, G(x) ** 2) / total_area)) if total_area > 0 \
            else None

    def stat_max(x):
        return _num(G(x).max()) if good.any() else None

    def n_faces_with(mask):
        if len(corners) == len(face_ids):    # one row per face
            return int(np.count_nonzero(mask))
        return int(np.unique(rows_face[mask]).size)

    dens = _percentiles(G(density))
    dens["mean"] = _num(rho)
    dens["spread"] = _num(dens["p95"] / dens["p5"]) if dens["p5"] else None
    summary = {
        "faces": int(mesh.n_faces), "triangles": int(len(corners)),
        "texture_size": [tw if tw != int(tw) else int(tw), th if th != int(th) else int(th)],
        "uv": uv,
        "surface_area": total_area,
        "uv_area": total_texels / (tw * th),
        "density": dens,
        "stretch": {"l2": rms(stretch_l2), "linf": stat_max(stretch_linf),
                    "sander_l2": rms(sander_l2), "sander_linf": stat_max(sander_linf)},
        "conformal_distortion": _percentiles(G(conformal)),
        "area_distortion": _percentiles(G(area_distortion)),
        "flipped_faces": n_faces_with(flipped),
        "degenerate_faces": n_faces_with(degenerate),
        "outside_faces": n_faces_with(outside),
        "missing_uv_faces": n_faces_with(missing),
        "islands": n_islands, "seam_edges": n_seams, "seam_length": seam_len,
        "coverage": _coverage(uu, vv, island, degenerate, res),
    }
    pixel_face = None
    if camera is not None:
        arrays, cam_summary, pixel_face = _camera_footprint(
            camera, mesh.positions, tails, uu, vv, (tw, th), degenerate, minify_above,
            magnify_below, bin_width)
        faces.update(arrays)
        summary["camera"] = cam_summary
    return UVReport(faces, summary, pixel_face, mesh.n_face_slots)


# -- sampling --------------------------------------------------------------------------------

def _uv_array(uv):
    a = np.asarray(uv, dtype=np.float64)
    if a.shape[-1:] != (2,):
        raise InvalidInputError(f"uv must have shape (..., 2), got {a.shape}")
    if not np.isfinite(a).all():
        raise InvalidInputError("uv must be finite (a NaN or infinite texture coordinate)")
    return a


class Texture:
    """An image to sample at texture coordinates.

    Parameters
    ----------
    image : (height, width) or (height, width, channels) array
        Texel values (converted to float64; an 8-bit image keeps its 0..255 range). Row 0 is the
        top of the texture (v = 1).
    wrap : {"clamp", "repeat"}, default "clamp"
        What lies outside [0, 1]: the edge texels repeated, or the texture tiled.

    Raises
    ------
    InvalidInputError
        Not a 2-D or 3-D non-empty numeric array, or an unknown wrap mode.
    """

    def __init__(self, image, *, wrap="clamp"):
        img = np.asarray(image)
        if img.ndim not in (2, 3) or img.shape[0] < 1 or img.shape[1] < 1 or \
                img.dtype.kind not in "biuf":
            raise InvalidInputError(f"texture image must be a (height, width[, channels]) "
                                    f"numeric array, got shape {img.shape} dtype {img.dtype}")
        if wrap not in ("clamp", "repeat"):
            raise InvalidInputError(f"wrap must be 'clamp' or 'repeat', got {wrap!r}")
        self.image = np.ascontiguousarray(img, dtype=np.float64)
        self.wrap = wrap

    @classmethod
    def read(cls, path, **options):
        """Read an image file (PNG, JPEG, ... through Pillow, the ``viz`` extra)."""
        try:
            from PIL import Image
        except ImportError:   # pragma: no cover - pillow ships with matplotlib
            raise InvalidInputError('reading image files needs pillow: pip install '
                                    '"meshkit[viz]"') from None
        try:
            with Image.open(path) as im:
                return cls(np.asarray(im), **options)
        except OSError as exc:
            raise MeshIOError(f"{path}: cannot read image ({exc})") from None

    @property
    def height(self):
        return self.image.shape[0]

    @property
    def width(self):
        return self.image.shape[1]

    def _index(self, i, n):
        if self.wrap == "repeat":
            return np.mod(i, n)
        return np.clip(i, 0, n - 1)

    def nearest(self, uv):
        """Value of the texel containing each (u, v): (...,) or (..., channels) float."""
        a = _uv_array(uv)
        j = self._index(np.floor(a[..., 0] * self.width).astype(np.int64), self.width)
        i = self._index(np.floor((1.0 - a[..., 1]) * self.height).astype(np.int64),
                        self.height)
        return self.image[i, j]

    def bilinear(self, uv):
        """Bilinear interpolation between the four texel centres around each (u, v).

        With x = u W - 1/2 and y = (1 - v) H - 1/2 (texel-centre coordinates, row y down),
        j = floor(x), i = floor(y), a = x - j, b = y - i: two helper lerps along the rows i and
        i + 1, ``top = lerp(T[i, j], T[i, j+1], a)``, ``bottom = lerp(T[i+1, j], T[i+1, j+1],
        a)``, then the vertical lerp ``lerp(top, bottom, b)``, with lerp(p, q, s) = p + s (q - p).
        """
        a = _uv_array(uv)
        x = a[..., 0] * self.width - 0.5
        y = (1.0 - a[..., 1]) * self.height - 0.5
        j0 = np.floor(x)
        i0 = np.floor(y)
        fx, fy = x - j0, y - i0
        j0, i0 = j0.astype(np.int64), i0.astype(np.int64)
        j1, i1 = self._index(j0 + 1, self.width), self._index(i0 + 1, self.height)
        j0, i0 = self._index(j0, self.width), self._index(i0, self.height)
        T = self.image
        if T.ndim == 3:
            fx, fy = fx[..., None], fy[..., None]
        top = _lerp(T[i0, j0], T[i0, j1], fx)
        bottom = _lerp(T[i1, j0], T[i1, j1], fx)
        return _lerp(top, bottom, fy)


def _lerp(p, q, s):
    return p + s * (q - p)


def _area_resample_matrix(n, m):
    """(m, n) sparse matrix averaging n cells into m: output k is the mean over the input
    interval [k n / m, (k + 1) n / m) (exact box filter, so the mean is preserved)."""
    from scipy.sparse import csr_matrix

    r = n / m
    k = np.arange(m)
    lo, hi = k * r, (k + 1) * r
    base = np.floor(lo).astype(np.int64)
    rows, cols, vals = [], [], []
    for off in range(int(math.ceil(r)) + 1):
        i = base + off
        ov = np.minimum(i + 1, hi) - np.maximum(i, lo)
        keep = (ov > 0) & (i < n)
        rows.append(k[keep])
        cols.append(i[keep])
        vals.append(ov[keep] / r)
    return csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
                      shape=(m, n))


class MipPyramid:
    """Box-filtered mipmap levels of a texture, down to 1x1.

    Level k + 1 has size ``max(1, n // 2)`` per axis of level k's n; each of its texels is the
    exact area average of level k over its footprint (2 texels per axis for even n, 2 + 1/(n//2)
    for odd n, the fractional texels weighted by their overlap), so every level keeps the mean
    of level 0.

    Parameters
    ----------
    texture : Texture or array
        Level 0 (an array is wrapped in a :class:`Texture` with ``wrap``).
    wrap : {"clamp", "repeat"}, default "clamp"
        Wrap mode of an array given as level 0.
    """

    def __init__(self, texture, *, wrap="clamp"):
        base = texture if isinstance(texture, Texture) else Texture(texture, wrap=wrap)
        self.levels = [base]
        img = base.image
        while img.shape[0] > 1 or img.shape[1] > 1:
            h, w = img.shape[:2]
            mh, mw = max(1, h // 2), max(1, w // 2)
            ay, ax = _area_resample_matrix(h, mh), _area_resample_matrix(w, mw)
            rest = img.shape[2:]
            tmp = (ay @ img.reshape(h, -1)).reshape((mh, w) + rest)
            tmp = np.moveaxis(tmp, 1, 0).reshape(w, -1)
            img = np.moveaxis((ax @ tmp).reshape((mw, mh) + rest), 0, 1)
            img = np.ascontiguousarray(img)
            self.levels.append(Texture(img, wrap=base.wrap))

    def __len__(self):
        return len(self.levels)

    def __getitem__(self, k):
        return self.levels[k]

    def trilinear(self, uv, d):
        """Trilinear lookup: bilinear on levels floor(D) and floor(D) + 1, blended by the
        fraction of D. D is clamped to [0, len - 1] (magnification uses level 0).

        uv : (..., 2) float; d : float or (...,) float. Returns (...,) or (..., channels).
        """
        a = _uv_array(uv)
        d = np.broadcast_to(np.asarray(d, dtype=np.float64), a.shape[:-1])
        if np.isnan(d).any():
            raise InvalidInputError("level of detail D is NaN")
        d = np.clip(d, 0.0, len(self.levels) - 1)
        k0 = np.floor(d).astype(np.int64)
        frac = d - k0
        nch = self.levels[0].image.shape[2:]
        out = np.empty(a.shape[:-1] + nch)
        for k in np.unique(k0):
            sel = k0 == k
            lo = self.levels[k].bilinear(a[sel])
            f = frac[sel]
            if np.any(f > 0):
                hi = self.levels[int(min(k + 1, len(self.levels) - 1))].bilinear(a[sel])
                f = f.reshape(f.shape + (1,) * len(nch))
                lo = np.where(f > 0, _lerp(lo, hi, f), lo)
            out[sel] = lo
        return out


def lod(jacobian):
    """Mipmap level of detail of pixel footprints.

    jacobian : (..., 2, 2) float, ``[[du/dx, du/dy], [dv/dx, dv/dy]]`` in level-0 texels per
    pixel. Returns D = log2 max(|(du/dx, dv/dx)|, |(du/dy, dv/dy)|), (...,) float (negative:
    magnification, -inf for a zero footprint).
    """
    j = np.asarray(jacobian, dtype=np.float64)
    if j.shape[-2:] != (2, 2):
        raise InvalidInputError(f"jacobian must have shape (..., 2, 2), got {j.shape}")
    return _footprint_lod(j[..., 0, 0], j[..., 1, 0], j[..., 0, 1], j[..., 1, 1])[1]


def _footprint_lod(dudx, dvdx, dudy, dvdy):
    """The footprint length L = max(|(du/dx, dv/dx)|, |(du/dy, dv/dy)|) and D = log2 L (-inf
    for a zero footprint): the one place :func:`lod` and the camera analysis compute them."""
    L = np.maximum(np.hypot(dudx, dvdx), np.hypot(dudy, dvdy))
    with np.errstate(divide="ignore"):
        return L, np.log2(L)


def sample_at_footprint(pyramid, uv, jacobian):
    """Sample a texture the way a GPU does for a pixel: D from the pixel's Jacobian
    (:func:`lod`), then a trilinear lookup at D.

    pyramid : MipPyramid (or Texture / array, pyramid built here); uv : (..., 2) float;
    jacobian : (..., 2, 2) float in level-0 texels per pixel. Returns ``(values, D)``.
    """
    if not isinstance(pyramid, MipPyramid):
        pyramid = MipPyramid(pyramid)
    d = lod(jacobian)
    a = _uv_array(uv)
    d = np.broadcast_to(d, a.shape[:-1])
    return pyramid.trilinear(a, np.where(np.isneginf(d), 0.0, d)), d
