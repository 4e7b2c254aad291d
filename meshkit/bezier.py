"""Bézier curves and tensor-product Bézier surfaces; watertight tessellation of patch models.

- :class:`BezierCurve`: any degree and dimension; de Casteljau evaluation, hodograph, splitting,
  degree elevation, convex-hull bounding box, arc length, flattening to a polyline.
- :func:`hermite`, :func:`catmull_rom`: interpolating cubics, returned as Bézier curves
  (:class:`BezierSpline` for the piecewise Catmull-Rom curve).
- :class:`BezierSurface`: (m, n) patches; de Casteljau in u, then in v on the moving curve;
  partial derivatives, normals (with the limit normal at collapsed edges), splitting, flatness.
- :func:`read_bpt`: the classic ``.bpt`` patch file (the Utah teapot).
- :func:`tessellate`: patches to one welded half-edge :class:`~meshkit.mesh.Mesh`, uniform
  (``resolution``) or adaptive (``tolerance``), crack-free across patches.

Evaluation is vectorized numpy (many parameters at once): small dense arithmetic that numpy's
array operations already do at full speed. The exception is the uniform tessellation, done by
numba kernels (:mod:`meshkit._kernels.tessellate`): grid points, derivatives and normals
evaluated straight into the welded vertices, and the half-edge arrays written from the grid
arithmetic in one pass. Numpy would make a dozen full-size temporaries on the way, and at
resolution 64 the time goes into memory traffic (measured: docs/bezier.md).
"""

import math
import os

import numpy as np

from .errors import InvalidInputError, NonManifoldError

__all__ = ["BezierCurve", "BezierSpline", "BezierSurface", "hermite", "catmull_rom",
           "read_bpt", "tessellate", "max_deviation", "control_diagonal"]


# -- shared numerics ---------------------------------------------------------------------------

def _de_casteljau(points, t):
    """De Casteljau's algorithm along axis -2.

    points : (..., k + 1, d) float; t : float array broadcastable against points.shape[:-2].
    Returns (..., d): the point at t of every curve, and its derivative.
    """
    k = points.shape[-2] - 1
    t = np.asarray(t, np.float64)[..., None, None]
    s = 1.0 - t
    q = points
    if k == 0:
        shape = np.broadcast_shapes(points.shape[:-2], t.shape[:-2]) + points.shape[-1:]
        return np.broadcast_to(points[..., 0, :], shape).copy(), np.zeros(shape)
    if k == 1:
        q = np.broadcast_to(q, np.broadcast_shapes(q.shape[:-2], t.shape[:-2]) + q.shape[-2:])
    for r in range(k, 1, -1):
        q = s * q[..., :r, :] + t * q[..., 1:r + 1, :]
    value = s[..., 0, :] * q[..., 0, :] + t[..., 0, :] * q[..., 1, :]
    return value, k * (q[..., 1, :] - q[..., 0, :])


def _split(points, t, axis=-2):
    """Both halves' control points of the curves along ``axis`` split at scalar t."""
    p = np.moveaxis(np.asarray(points, np.float64), axis, 0)
    k = p.shape[0] - 1
    left = [p[0]]
    right = [p[k]]
    q = p
    for r in range(k, 0, -1):
        q = (1.0 - t) * q[:r] + t * q[1:r + 1]
        left.append(q[0])
        right.append(q[-1])
    left = np.stack(left)
    right = np.stack(right[::-1])
    return np.moveaxis(left, 0, axis), np.moveaxis(right, 0, axis)


def _basis(k, t):
    """Bernstein basis of degree k at parameters t, (len(t), k + 1), computed by de Casteljau's
    recursion (convex combinations only), and its derivative."""
    eye = np.eye(k + 1)[None, :, :]            # curve j has control points e_j
    val, der = _de_casteljau(np.broadcast_to(eye, (1, k + 1, k + 1)), np.asarray(t)[:, None])
    return val[:, 0, :], der[:, 0, :]


def _as_points(a, name, min_points=1, ndim=2):
    try:
        arr = np.array(a, dtype=np.float64)
    except (TypeError, ValueError):
        raise InvalidInputError(f"{name} must be an array of numbers") from None
    if arr.ndim != ndim or any(s < min_points for s in arr.shape[:-1]) or arr.shape[-1] < 1:
        want = "(n + 1, d)" if ndim == 2 else "(m + 1, n + 1, d)"
        raise InvalidInputError(f"{name} must have shape {want} with at least {min_points} "
                                f"point(s) per direction, got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise InvalidInputError(f"{name} contains NaN or infinite coordinates")
    return arr


def _params(t, name="t"):
    t = np.asarray(t, np.float64)
    if not np.all(np.isfinite(t)):
        raise InvalidInputError(f"parameter {name} must be finite")
    return t


# -- curves ------------------------------------------------------------------------------------

class BezierCurve:
    """A Bézier curve of any degree n in any dimension d.

    Parameters
    ----------
    control_points : (n + 1, d) float
        Control polygon; the curve interpolates the first and the last point.

    Raises
    ------
    InvalidInputError
        Wrong shape, or NaN / infinite coordinates.

    Notes
    -----
    Evaluation uses de Casteljau's algorithm (repeated convex combinations: numerically stable,
    no binomials or powers), for many parameters at once. The parameter domain is [0, 1];
    other values extrapolate.
    """

    def __init__(self, control_points):
        self.control_points = _as_points(control_points, "control_points")
        self.control_points.setflags(write=False)

    @property
    def degree(self):
        return len(self.control_points) - 1

    @property
    def dimension(self):
        return self.control_points.shape[1]

    def __repr__(self):
        return f"BezierCurve(degree={self.degree}, dimension={self.dimension})"

    def __call__(self, t):
        return self.evaluate(t)

    def evaluate(self, t):
        """Points at parameters t.

        Parameters
        ----------
        t : float or (k,) float

        Returns
        -------
        (d,) or (k, d) float
        """
        t = _params(t)
        out, _ = _de_casteljau(self.control_points, t)
        return out

    def derivative(self, order=1):
        """The hodograph: the derivative curve, degree n - order (degree 0, zero, once the
        order exceeds n).

        Returns
        -------
        BezierCurve
        """
        p = self.control_points
        for _ in range(int(order)):
            if len(p) == 1:
                p = np.zeros_like(p)
                break
            p = (len(p) - 1) * np.diff(p, axis=0)
        return BezierCurve(p)

    def split(self, t=0.5):
        """Split at scalar t into two curves of the same degree: the left covers [0, t], the
        right [t, 1], each re-parametrized over [0, 1]."""
        left, right = _split(self.control_points, float(t), axis=0)
        return BezierCurve(left), BezierCurve(right)

    def elevate(self, times=1):
        """The same curve written with degree n + times (Forrest's degree elevation)."""
        p = self.control_points
        for _ in range(int(times)):
            n = len(p) - 1
            a = (np.arange(1, n + 1) / (n + 1))[:, None]
            mid = a * p[:-1] + (1 - a) * p[1:]
            p = np.vstack([p[:1], mid, p[-1:]])
        return BezierCurve(p)

    def bounding_box(self):
        """(lo, hi), each (d,): the box of the control points, which holds the curve on
        [0, 1] (convex hull property)."""
        return self.control_points.min(axis=0), self.control_points.max(axis=0)

    def arc_length(self, t0=0.0, t1=1.0, *, tol=1e-10):
        """Length of the curve between t0 and t1, by adaptive Gauss-Legendre quadrature.

        Each interval is accepted when its 10-point Gauss-Legendre value agrees with the sum of
        its two halves' to ``tol`` times the total (relative); otherwise it is halved.
        """
        speed_curve = self.derivative()
        x, w = np.polynomial.legendre.leggauss(10)

        def gauss(a, b):
            t = 0.5 * (b - a) * x + 0.5 * (a + b)
            return 0.5 * (b - a) * float(w @ np.linalg.norm(speed_curve.evaluate(t), axis=1))

        total = 0.0
        stack = [(float(t0), float(t1), gauss(float(t0), float(t1)), 0)]
        scale = abs(stack[0][2]) + 1e-300
        while stack:
            a, b, whole, depth = stack.pop()
            m = 0.5 * (a + b)
            left, right = gauss(a, m), gauss(m, b)
            if abs(left + right - whole) <= tol * scale or depth >= 40:
                total += left + right
            else:
                stack.append((a, m, left, depth + 1))
                stack.append((m, b, right, depth + 1))
        return total

    def flatten(self, tolerance):
        """A polyline within ``tolerance`` of the curve.

        Parameters
        ----------
        tolerance : float
            Maximum distance (in the curve's units) between the curve and the polyline.

        Returns
        -------
        points : (k, d) float
            Polyline vertices, on the curve, the first and last control points included.
        params : (k,) float
            Their parameters, increasing from 0 to 1.

        Notes
        -----
        A piece is accepted when every inner control point lies within ``tolerance`` of the
        chord; by the convex hull property the piece then lies within ``tolerance`` of it.
        """
        tolerance = float(tolerance)
        if not tolerance > 0:
            raise InvalidInputError(f"tolerance must be > 0, got {tolerance}")
        params = [0.0]
        stack = [(self.control_points, 0.0, 1.0, 0)]
        while stack:
            p, a, b, depth = stack.pop()
            if depth >= 50 or _chord_distance(p) <= tolerance:
                params.append(b)
                continue
            left, right = _split(p, 0.5, axis=0)
            m = 0.5 * (a + b)
            stack.append((right, m, b, depth + 1))
            stack.append((left, a, m, depth + 1))
        params = np.asarray(params)
        points = self.evaluate(params)
        points[0], points[-1] = self.control_points[0], self.control_points[-1]
        return points, params


def _chord_distance(p):
    """Largest distance of the control points from the chord p[0]-p[-1] (the segment)."""
    a, b = p[0], p[-1]
    ab = b - a
    L2 = float(ab @ ab)
    d = p - a
    if L2 == 0.0:
        return float(np.sqrt((d * d).sum(axis=1)).max())
    s = np.clip(d @ ab / L2, 0.0, 1.0)
    r = d - s[:, None] * ab
    return float(np.sqrt((r * r).sum(axis=1)).max())


_HERMITE_TO_BEZIER = np.array([[1.0, 0.0, 0.0, 0.0],
                               [1.0, 0.0, 1 / 3, 0.0],
                               [0.0, 1.0, 0.0, -1 / 3],
                               [0.0, 1.0, 0.0, 0.0]])


def hermite(p0, p1, m0, m1):
    """The cubic Hermite curve from p0 to p1 with end tangents m0, m1, as a Bézier curve.

    Parameters
    ----------
    p0, p1 : (d,) float
        End points.
    m0, m1 : (d,) float
        Derivatives at t = 0 and t = 1.

    Returns
    -------
    BezierCurve
        Degree 3: control points p0, p0 + m0 / 3, p1 - m1 / 3, p1.

    Notes
    -----
    H(t) = [h00 h01 h10 h11](t) . [p0 p1 m0 m1], with the Hermite basis matrix
    M_H (h00 = 2t^3 - 3t^2 + 1 ...). Writing the same cubic in the Bernstein basis,
    B = M_B^-1 M_H G; the product M_B^-1 M_H is the constant matrix used here.
    """
    try:
        g = np.vstack([np.atleast_1d(np.asarray(x, np.float64)) for x in (p0, p1, m0, m1)])
    except (TypeError, ValueError):
        raise InvalidInputError("hermite: p0, p1, m0, m1 must be points of one dimension") \
            from None
    if g.shape[0] != 4:
        raise InvalidInputError("hermite: p0, p1, m0, m1 must be points of one dimension")
    return BezierCurve(_HERMITE_TO_BEZIER @ g)


class BezierSpline:
    """A piecewise Bézier curve: segment k covers the parameters [knots[k], knots[k + 1]].

    Attributes
    ----------
    segments : list of BezierCurve
    knots : (len(segments) + 1,) float
        Increasing parameter values of the joints.
    """

    def __init__(self, segments, knots=None):
        self.segments = list(segments)
        if not self.segments:
            raise InvalidInputError("a spline needs at least one segment")
        self.knots = (np.arange(len(self.segments) + 1, dtype=np.float64) if knots is None
                      else np.asarray(knots, np.float64))
        if len(self.knots) != len(self.segments) + 1 or np.any(np.diff(self.knots) <= 0):
            raise InvalidInputError("knots must increase, one more than the segments")

    def __repr__(self):
        return f"BezierSpline({len(self.segments)} segments)"

    def __call__(self, t):
        return self.evaluate(t)

    def _locate(self, t):
        t = _params(t)
        k = np.clip(np.searchsorted(self.knots, t, side="right") - 1, 0, len(self.segments) - 1)
        h = self.knots[k + 1] - self.knots[k]
        return t, k, (t - self.knots[k]) / h, h

    def evaluate(self, t):
        """Points at spline parameters t (scalar or (k,)), in [knots[0], knots[-1]]."""
        t, k, s, _ = self._locate(t)
        nets = np.stack([seg.control_points for seg in self.segments])
        out, _ = _de_casteljau(nets[k], s)
        return out

    def derivative_at(self, t):
        """Derivative with respect to the spline parameter at t."""
        t, k, s, h = self._locate(t)
        nets = np.stack([seg.control_points for seg in self.segments])
        _, der = _de_casteljau(nets[k], s)
        return der / np.asarray(h)[..., None]


def catmull_rom(points, closed=False, alpha=0.0):
    """A Catmull-Rom spline through the points, as piecewise cubic Bézier segments.

    Parameters
    ----------
    points : (k, d) float
        At least 2 points (3 when closed); consecutive points must differ.
    closed : bool
        Also join the last point to the first, with a smooth joint there.
    alpha : float in [0, 1]
        Knot spacing |P_{i+1} - P_i|^alpha: 0 uniform, 0.5 centripetal (no cusps or
        self-intersections within a segment), 1 chordal.

    Returns
    -------
    BezierSpline
        Segment i runs from point i to point i + 1 over the knots t_i..t_{i+1} (for alpha = 0
        the knots are 0, 1, 2, ...); the spline is C1 in this parameter.

    Notes
    -----
    The tangent at P_i (per unit of the knot parameter) is the derivative of the
    Barry-Goldman pyramid, (P_i - P_{i-1}) / (t_i - t_{i-1}) - (P_{i+1} - P_{i-1}) /
    (t_{i+1} - t_{i-1}) + (P_{i+1} - P_i) / (t_{i+1} - t_i); for alpha = 0 that is the classic
    (P_{i+1} - P_{i-1}) / 2. Each segment is the Hermite cubic between its end points with these
    tangents scaled to the segment's length in knots. Open ends use a phantom point reflected
    through the end point (2 P_0 - P_1).
    """
    p = _as_points(points, "points")
    alpha = float(alpha)
    if not 0.0 <= alpha <= 1.0:
        raise InvalidInputError(f"alpha must be in [0, 1], got {alpha}")
    if len(p) < (3 if closed else 2):
        raise InvalidInputError(f"catmull_rom needs at least {3 if closed else 2} points")
    if closed:
        ext = np.vstack([p[-1:], p, p[:2]])
    else:
        ext = np.vstack([2 * p[0] - p[1], p, 2 * p[-1] - p[-2]])
    step = np.linalg.norm(np.diff(ext, axis=0), axis=1)
    if np.any(step == 0):
        raise InvalidInputError("catmull_rom: consecutive points must differ")
    knots = np.concatenate([[0.0], np.cumsum(step ** alpha)])
    # tangent at every interior point of ext (ext[1:-1], the input points + wrap)
    t = knots
    P0, P1, P2 = ext[:-2], ext[1:-1], ext[2:]
    d0 = (t[1:-1] - t[:-2])[:, None]
    d1 = (t[2:] - t[1:-1])[:, None]
    tangent = (P1 - P0) / d0 - (P2 - P0) / (d0 + d1) + (P2 - P1) / d1
    n_seg = len(p) if closed else len(p) - 1
    segments = []
    for i in range(n_seg):
        h = t[i + 2] - t[i + 1]
        segments.append(hermite(ext[i + 1], ext[i + 2], h * tangent[i], h * tangent[i + 1]))
    knots_out = t[1:n_seg + 2] - t[1]
    return BezierSpline(segments, knots_out)


# -- surfaces ----------------------------------------------------------------------------------

class BezierSurface:
    """A tensor-product Bézier patch of degree (m, n).

    Parameters
    ----------
    control_net : (m + 1, n + 1, d) float
        ``control_net[i, j]`` is the control point of the Bernstein polynomials B_i^m(u)
        B_j^n(v). d is usually 3.

    Raises
    ------
    InvalidInputError
        Wrong shape, degree 0 in a direction, or NaN / infinite coordinates.
    """

    def __init__(self, control_net):
        self.control_net = _as_points(control_net, "control_net", min_points=1, ndim=3)
        self.control_net.setflags(write=False)

    @property
    def degree(self):
        """(m, n): degrees in u and v."""
        return self.control_net.shape[0] - 1, self.control_net.shape[1] - 1

    def __repr__(self):
        return f"BezierSurface(degree={self.degree})"

    def __call__(self, u, v):
        return self.evaluate(u, v)

    def _moving_curve(self, u):
        """Control points (..., n + 1, d) of the v-curves at parameters u, and their u
        derivative."""
        net = np.swapaxes(self.control_net, 0, 1)          # (n + 1, m + 1, d): u on axis -2
        return _de_casteljau(net, np.asarray(u)[..., None])

    def evaluate(self, u, v):
        """Points S(u, v); u and v broadcast against each other.

        Returns
        -------
        (..., d) float
            One point per broadcast (u, v) pair.
        """
        u, v = np.broadcast_arrays(_params(u, "u"), _params(v, "v"))
        curve, _ = self._moving_curve(u)
        out, _ = _de_casteljau(curve, v)
        return out

    def evaluate_grid(self, u, v):
        """Points on the grid u x v: (len(u), len(v), d)."""
        u = _params(u, "u")
        v = _params(v, "v")
        return self.evaluate(u[:, None], v[None, :])

    def derivatives(self, u, v):
        """S, dS/du and dS/dv at broadcast (u, v): three (..., d) arrays."""
        u, v = np.broadcast_arrays(_params(u, "u"), _params(v, "v"))
        curve, curve_u = self._moving_curve(u)
        s, sv = _de_casteljau(curve, v)
        su, _ = _de_casteljau(curve_u, v)
        return s, su, sv

    def derivative(self, du=1, dv=0):
        """The partial derivative surface d^(du+dv) S / du^du dv^dv (a BezierSurface)."""
        net = self.control_net
        for axis, k in ((0, du), (1, dv)):
            for _ in range(int(k)):
                if net.shape[axis] == 1:
                    net = np.zeros_like(net)
                    break
                net = (net.shape[axis] - 1) * np.diff(net, axis=axis)
        return BezierSurface(net)

    def normal(self, u, v):
        """Unit normals (dS/du x dS/dv normalized), (..., 3).

        Where one partial derivative vanishes (a collapsed patch edge, as at the teapot's lid
        tip and bottom centre), the normal is the limit from inside the patch:
        dS/du x d2S/dudv on a collapsed u = const edge (dS/dv = 0), d2S/dudv x dS/dv on a
        collapsed v = const edge, with the sign of the side the patch lies on. If that is zero
        too, the normal at a point moved 1e-6 towards the patch centre is used.
        """
        if self.control_net.shape[2] != 3:
            raise InvalidInputError("normals need a patch in 3-D")
        u, v = np.broadcast_arrays(_params(u, "u"), _params(v, "v"))
        _, su, sv = self.derivatives(u, v)
        return _normals(self, u, v, su, sv)

    def split_u(self, t=0.5):
        """Two patches covering u in [0, t] and [t, 1] (v unchanged)."""
        a, b = _split(self.control_net, float(t), axis=0)
        return BezierSurface(a), BezierSurface(b)

    def split_v(self, t=0.5):
        """Two patches covering v in [0, t] and [t, 1] (u unchanged)."""
        a, b = _split(self.control_net, float(t), axis=1)
        return BezierSurface(a), BezierSurface(b)

    def flatness(self):
        """An upper bound on the distance between the patch and the bilinear patch through its
        four corners: the largest distance between a control point P_ij and that bilinear patch
        at (i / m, j / n) (the bilinear patch degree-elevated to (m, n) has exactly those control
        points; the difference surface lies in the convex hull of the differences)."""
        return float(_flatness(self.control_net[None])[0])

    def bounding_box(self):
        """(lo, hi) of the control net, which holds the patch (convex hull property)."""
        p = self.control_net.reshape(-1, self.control_net.shape[2])
        return p.min(axis=0), p.max(axis=0)


def _flatness(nets):
    """Flatness bound of many (m + 1, n + 1, d) nets at once: (P,) float."""
    m, n = nets.shape[1] - 1, nets.shape[2] - 1
    a = (np.arange(m + 1) / max(m, 1))[None, :, None, None]
    b = (np.arange(n + 1) / max(n, 1))[None, None, :, None]
    c00, c10 = nets[:, :1, :1], nets[:, -1:, :1]
    c01, c11 = nets[:, :1, -1:], nets[:, -1:, -1:]
    bil = (1 - a) * (1 - b) * c00 + a * (1 - b) * c10 + (1 - a) * b * c01 + a * b * c11
    d = nets - bil
    return np.sqrt((d * d).sum(axis=-1)).reshape(len(nets), -1).max(axis=1)


def _normals(patch, u, v, su, sv):
    # derivatives in units of the net's extent: the threshold 1e-10 scale^2 becomes 1e-10 and
    # the squared lengths neither underflow nor overflow for coordinates of 1e-100 or 1e100
    scale = np.ptp(patch.control_net.reshape(-1, 3), axis=0).max() or 1.0
    su = su / scale
    sv = sv / scale
    nrm = np.cross(su, sv)
    ln = np.linalg.norm(nrm, axis=-1)
    tiny = 1e-10
    bad = ln <= tiny
    if np.any(bad):
        ub, vb = u[bad], v[bad]
        suv = patch.derivative(1, 1).evaluate(ub, vb) / scale
        lu = np.linalg.norm(su[bad], axis=-1)
        lv = np.linalg.norm(sv[bad], axis=-1)
        # sv vanishes on a collapsed u = const edge: sv ~ (u - u0) suv
        fix = np.where((lv <= lu)[:, None],
                       np.where((ub < 0.5)[:, None], 1.0, -1.0) * np.cross(su[bad], suv),
                       np.where((vb < 0.5)[:, None], 1.0, -1.0) * np.cross(suv, sv[bad]))
        fl = np.linalg.norm(fix, axis=-1)
        still = fl <= tiny
        if np.any(still):
            uu = ub[still] + 1e-6 * np.sign(0.5 - ub[still])
            vv = vb[still] + 1e-6 * np.sign(0.5 - vb[still])
            _, a, b = patch.derivatives(uu, vv)
            fix[still] = np.cross(a / scale, b / scale)
            fl[still] = np.linalg.norm(fix[still], axis=-1)
        nrm[bad] = fix
        ln[bad] = fl
    with np.errstate(invalid="ignore", divide="ignore"):
        out = nrm / ln[..., None]
    out[ln == 0] = 0.0
    return out


# -- the .bpt reader -----------------------------------------------------------------------------

def read_bpt(path):
    """Read a ``.bpt`` Bézier patch file (the Utah teapot's classic format).

    Parameters
    ----------
    path : str or Path
        First line: the number of patches; per patch a line ``u_degree v_degree`` and then its
        (u_degree + 1) * (v_degree + 1) control points ``x y z``, one per line, row by row
        (the v index runs fastest).

    Returns
    -------
    list of BezierSurface

    Raises
    ------
    MeshIOError
        Missing file, wrong counts, non-numbers, truncated file, degrees 0 or above
        ``meshkit.io.bpt.MAX_DEGREE``; the message names the file and the line.
    """
    from .io.bpt import parse_bpt

    return [BezierSurface(net) for net in parse_bpt(path)]


# -- tessellation --------------------------------------------------------------------------------

def _as_patches(patches):
    if isinstance(patches, (BezierSurface, np.ndarray)) and (
            isinstance(patches, BezierSurface) or np.ndim(patches) == 3):
        patches = [patches]
    if isinstance(patches, (str, os.PathLike)):
        return read_bpt(patches)
    out = []
    for k, p in enumerate(patches):
        if not isinstance(p, BezierSurface):
            try:
                p = BezierSurface(p)
            except InvalidInputError as exc:
                raise InvalidInputError(f"patch {k}: {exc}") from None
        if p.control_net.shape[2] != 3:
            raise InvalidInputError(f"patch {k}: tessellation needs 3-D control points, got "
                                    f"{p.control_net.shape[2]}-D")
        out.append(p)
    if not out:
        raise InvalidInputError("tessellate: no patches")
    return out


# A patch edge: (patch, side). Sides: 0 = (u=0, v from 0 to 1), 1 = (u=1, v...), 2 = (v=0, u...),
# 3 = (v=1, u...); the edge parameter runs with v for sides 0, 1 and with u for sides 2, 3.
def _edge_rows(net):
    return (net[0], net[-1], net[:, 0], net[:, -1])


def _patch_edges(patches):
    """Edge adjacency from exactly coincident boundary control rows.

    Returns
    -------
    collapsed : set of (patch, side) whose control points are all equal (a degenerate edge).
    pairs : list of ((p, side), (q, side), reversed) edges with identical control rows, reversed
        when q's row is p's row backwards.
    """
    collapsed = set()
    groups = {}
    same = np.empty((len(patches), 4), np.bool_)       # side rows whose points are all equal
    for idx in _degree_groups(patches).values():
        nets = np.stack([patches[k].control_net for k in idx])
        for side, row in enumerate((nets[:, 0], nets[:, -1], nets[:, :, 0], nets[:, :, -1])):
            same[idx, side] = (row == row[:, :1]).all(axis=(1, 2))
    for p, patch in enumerate(patches):
        for side, row in enumerate(_edge_rows(patch.control_net)):
            if same[p, side]:
                collapsed.add((p, side))
                continue
            fwd = row.tobytes()
            rev = row[::-1].tobytes()
            key, flip = (fwd, False) if fwd <= rev else (rev, True)
            groups.setdefault(key, []).append(((p, side), flip))
    pairs = []
    for members in groups.values():
        if len(members) > 2:
            names = ", ".join(f"patch {p} side {s}" for (p, s), _ in members)
            raise NonManifoldError(f"{len(members)} patch edges share the same control points "
                                   f"({names}): more than two patches meet at one edge")
        if len(members) == 2:
            (a, fa), (b, fb) = members
            pairs.append((a, b, fa != fb))
    return collapsed, pairs


def _area_less(patches):
    """Per patch, True when all its control points lie on one line (or are one point), so the
    surface, inside their convex hull, has no area: (P,) bool. Collinear within 1e-12 of the
    net's extent (singular values of the centred points, one batched SVD per net size)."""
    out = np.empty(len(patches), np.bool_)
    by_size = {}
    for k, p in enumerate(patches):
        by_size.setdefault(p.control_net.shape[:2], []).append(k)
    for idx in by_size.values():
        idx = np.asarray(idx)
        pts = np.stack([patches[k].control_net.reshape(-1, 3) for k in idx])
        d = pts - pts[:, :1]
        ext = np.abs(d).max(axis=(1, 2))
        d /= np.where(ext > 0, ext, 1.0)[:, None, None]
        # screen: for any two rows, |d_a x d_b| <= s1 s2 and s1^2 <= 3 k (the rows are within
        # 1 of 0), so a cross product above 1e-12 * 3 k (rounding: ~1e-15) proves s2 > 1e-12 s1
        far = d[np.arange(len(idx)), np.abs(d).max(axis=2).argmax(axis=1)]
        area = np.sqrt((np.cross(d, far[:, None]) ** 2).sum(axis=2)).max(axis=1)
        out[idx] = False
        unsure = np.flatnonzero(area <= 1e-12 * 3 * d.shape[1])
        if len(unsure):
            sv = np.linalg.svd(d[unsure], compute_uv=False)
            out[idx[unsure]] = (ext[unsure] == 0) | (sv[:, 1] <= 1e-12 * sv[:, 0])
    return out


def control_diagonal(patches):
    """Length of the diagonal of the bounding box of all control points (the unit of
    ``tessellate``'s relative ``tolerance``)."""
    patches = _as_patches(patches)
    pts = np.concatenate([p.control_net.reshape(-1, 3) for p in patches])
    return float(np.linalg.norm(pts.max(axis=0) - pts.min(axis=0)))


def tessellate(patches, *, resolution=16, tolerance=None, quads=False, reverse=False):
    """Tessellate Bézier patches into one welded, watertight half-edge mesh.

    Parameters
    ----------
    patches : sequence of BezierSurface or of (m + 1, n + 1, 3) float control nets, or a path
        of a ``.bpt`` file. Any degrees, mixed.
    resolution : int
        Uniform mode: resolution x resolution cells per patch (ignored with ``tolerance``).
    tolerance : float, optional
        Adaptive mode: the largest allowed distance between the surface and the mesh, as a
        fraction of the bounding-box diagonal of all control points (:func:`control_diagonal`).
        Each patch is split in halves until its triangles are within the tolerance (see
        Notes).
    quads : bool
        Uniform mode: emit the grid cells as quads (cells next to a collapsed patch edge become
        triangles) instead of two triangles each. Adaptive mode emits triangles: quads with
        a tolerance is refused.
    reverse : bool
        Flip the orientation: faces and normals follow dS/dv x dS/du instead of
        dS/du x dS/dv. The Newell teapot's patches are written with dS/du x dS/dv pointing
        into the pot, so ``reverse=True`` gives it outward normals and a positive volume.

    Returns
    -------
    Mesh
        ``vertex_data["normal"]``: unit normals from the surface derivatives (averaged where
        patches meet); ``corner_data["uv"]``: the patch parameters (u, v) of each face corner;
        ``face_data["patch"]`` (int32): the source patch index.

    Raises
    ------
    InvalidInputError
        Not patches, non-finite coordinates, every patch degenerate, quads with a tolerance,
        resolution < 1 or so large that the mesh would exceed 50 million vertices, tolerance
        <= 0, not finite or so small that the adaptive split makes more than 2 million cells
        over all patches together (refused from an estimate on the patches' root cells, or as
        soon as the limit is reached, before any mesh is built).
    NonManifoldError
        More than two patches share one edge, or the welded patches are not consistently
        oriented.

    Notes
    -----
    Welding comes from patch adjacency, not from distances: two patch edges are glued when
    their boundary control rows are exactly equal (forwards or backwards), which makes the
    boundary curves identical; a patch edge whose control points are all equal is collapsed to
    one vertex, and the faces it would make degenerate are dropped (a quad cell loses the
    repeated corner, a triangle with a repeated vertex is left out), so there are no zero-area
    faces and the vertex stays manifold. Edges that touch without sharing control points stay
    open (boundary loops).

    Degenerate patches are dropped: a patch whose control points all lie on one line (or are
    one point, within 1e-12 of its extent) has no area and gives no faces (its neighbours'
    edges it would glue to stay open); ``face_data["patch"]`` keeps the input indices. When
    every patch is degenerate, InvalidInputError.

    Adaptive mode splits a (sub-)patch in halves, in u or in v (whichever leaves the smaller
    error in the two halves), while its two triangles are farther than the absolute tolerance
    from it, measured on a 9 x 9 grid of the cell's parameters (sides included; the sub-patch's
    control net comes from de Casteljau splitting). A cell edge shared with finer neighbours
    (in the same patch or across a glued patch edge) takes all of their vertices, the shared
    edge is tessellated once, and such a cell is fanned from a vertex at its centre: the mesh
    has no cracks and no T-junctions. The distance test is a dense sampled check, not a proven
    bound (the convex-hull bound, :meth:`BezierSurface.flatness`, is 2-3 times too pessimistic
    and would double the faces); on the teapot the libigl-measured distance stays within the
    tolerance (docs/bezier.md).
    """
    patches = _as_patches(patches)
    keep = np.flatnonzero(~_area_less(patches))
    if len(keep) == 0:
        raise InvalidInputError(f"tessellate: all {len(patches)} patches are degenerate (their "
                                f"control points are collinear: the surface has no area)")
    if len(keep) < len(patches):
        mesh = tessellate([patches[k] for k in keep], resolution=resolution,
                          tolerance=tolerance, quads=quads, reverse=reverse)
        mesh.face_data["patch"] = keep.astype(np.int32)[mesh.face_data["patch"]]
        return mesh
    if tolerance is not None:
        if quads:
            raise InvalidInputError("quads applies to the uniform mode (resolution) only; the "
                                    "adaptive mode (tolerance) emits triangles")
        tolerance = float(tolerance)
        if not (tolerance > 0 and math.isfinite(tolerance)):
            raise InvalidInputError(f"tolerance must be a positive number, got {tolerance}")
        return _tessellate_adaptive(patches, tolerance * control_diagonal(patches),
                                    bool(reverse), rel_tol=tolerance)
    try:
        ok = not isinstance(resolution, bool) and int(resolution) == resolution >= 1
    except (TypeError, ValueError):
        ok = False
    if not ok:
        raise InvalidInputError(f"resolution must be an integer >= 1, got {resolution!r}")
    if len(patches) * (int(resolution) + 1) ** 2 > _MAX_SAMPLES:
        raise InvalidInputError(f"resolution {resolution} on {len(patches)} patches makes more "
                                f"than {_MAX_SAMPLES:,} vertices")
    return _tessellate_uniform(patches, int(resolution), bool(quads), bool(reverse))


_MAX_SAMPLES = 50_000_000


def _degree_groups(patches):
    """{(m, n): [patch indices]} in order of first appearance."""
    by_degree = {}
    for k, p in enumerate(patches):
        by_degree.setdefault(p.degree, []).append(k)
    return by_degree


def _grid_bases(patches, idx, r):
    """Control nets ((G, m+1, n+1, 3)) of the patches ``idx`` (one degree (m, n)) and the
    Bernstein matrices B(u), B'(u), B(v), B'(v) at the r + 1 grid parameters (from
    :func:`_basis`: de Casteljau's recursion on the unit control points)."""
    t = np.linspace(0.0, 1.0, r + 1)
    m, n = patches[idx[0]].degree
    nets = np.stack([patches[k].control_net for k in idx])
    bu, dbu = _basis(m, t)
    bv, dbv = _basis(n, t)
    return nets, bu, dbu, bv, dbv


def _grid_samples(patches, r):
    """S, dS/du, dS/dv on the (r + 1) x (r + 1) grid of every patch: three (P, r+1, r+1, 3)
    float arrays, from the Bernstein-matrix products the uniform tessellation evaluates
    (:func:`meshkit._kernels.tessellate.grid_samples`): T = B(u) P, T' = B'(u) P per patch,
    then S = T B(v)^T, dS/du = T' B(v)^T, dS/dv = T B'(v)^T."""
    from ._kernels import tessellate as kt

    R = r + 1
    out = np.empty((3, len(patches), R, R, 3))
    for idx in _degree_groups(patches).values():
        nets, bu, dbu, bv, dbv = _grid_bases(patches, idx, r)
        part = np.empty((3, len(idx), R, R, 3))
        kt.grid_samples(nets, bu, dbu, bv, dbv, *part)
        out[:, idx] = part
    return tuple(out)


def _grid_vertices(patches, r, labels, first, multi, positions, normals):
    """Positions and unit normals ((n_labels, 3) outputs) of the welded grid vertices.

    The grids are evaluated and the sample normals (dS/du x dS/dv, the limit normal at
    collapsed edges) summed per label in one kernel pass
    (:func:`meshkit._kernels.tessellate.grid_eval`); the few samples where the limit normal
    vanishes too get the normal at a point moved 1e-6 towards the patch centre (as
    :meth:`BezierSurface.normal`); welded labels are then normalized."""
    from ._kernels import tessellate as kt

    groups = _degree_groups(patches)
    if len(groups) > 1:
        kt.welded_rows(normals, multi, False)       # sums over patches of several groups
    still = np.empty(len(labels), np.int64)          # only the first few entries are written
    lists = []
    for idx in groups.values():
        nets, bu, dbu, bv, dbv = _grid_bases(patches, idx, r)
        ns = kt.grid_eval(nets, np.asarray(idx, np.int64), bu, dbu, bv, dbv, labels, first,
                          multi, positions, normals, still)
        lists.append(still[:ns].copy())
    still = np.concatenate(lists)
    if len(still):
        t = np.linspace(0.0, 1.0, r + 1)
        g = (r + 1) ** 2
        owner = still // g
        for k in np.unique(owner):
            s = still[owner == k]
            u, v = t[s % g // (r + 1)], t[s % (r + 1)]
            _, a, b = patches[k].derivatives(u + 1e-6 * np.sign(0.5 - u),
                                             v + 1e-6 * np.sign(0.5 - v))
            scale = np.ptp(patches[k].control_net.reshape(-1, 3), axis=0).max() or 1.0
            fix = np.cross(a / scale, b / scale)
            fl = np.linalg.norm(fix, axis=-1)
            fix /= np.where(fl > 0, fl, 1.0)[:, None]
            lab = labels[s]
            one = multi[lab] == 0
            normals[lab[one]] = fix[one]
            np.add.at(normals, lab[~one], fix[~one])
    kt.welded_rows(normals, multi, True)


def _weld(n_patches, r, collapsed, pairs):
    """Labels (n_patches * (r+1)^2,) int32 of welded grid samples, the first sample of each
    label ((n_labels,) int64; labels are numbered in order of their first sample) and whether
    a label has more than one sample ((n_labels,) uint8).

    Only samples on glued or collapsed patch sides are joined (union-find over those sides,
    :func:`meshkit._kernels.tessellate.weld_grid`); every other sample is its own vertex."""
    from ._kernels import tessellate as kt

    n = n_patches * (r + 1) ** 2
    coll = np.array(sorted(collapsed), np.int64).reshape(-1, 2)
    glue = np.array([(p, sp, q, sq, rev) for (p, sp), (q, sq), rev in pairs],
                    np.int64).reshape(-1, 5)
    labels = np.empty(n, np.int32)
    first = np.empty(n, np.int64)
    multi = np.empty(n, np.uint8)
    nl = kt.weld_grid(r, coll, glue, labels, first, multi)
    return labels, first[:nl], multi[:nl]


def _weld_pairs(n, rows, cols):
    """Labels ((n,) int32) of the connected classes of n samples glued by the pairs
    (rows[k], cols[k]) (lists of int arrays), numbered in order of their lowest sample, and
    that first sample of each label ((n_labels,) int64); union-find in
    :func:`meshkit._kernels.tessellate.weld_pairs`."""
    from ._kernels import tessellate as kt

    rows = np.concatenate(rows).astype(np.int64) if rows else np.empty(0, np.int64)
    cols = np.concatenate(cols).astype(np.int64) if cols else np.empty(0, np.int64)
    labels = np.empty(n, np.int32)
    first = np.empty(n, np.int64)
    multi = np.empty(n, np.uint8)
    nl = kt.weld_pairs(rows, cols, labels, first, multi)
    return labels, first[:nl].copy()


def _welded_normals(labels, first, nrm, out=None, normalize_all=False):
    """Per-label unit mean direction ((n_labels, 3)) of the unit sample normals nrm ((3, n)):
    a sample that is its own vertex keeps its normal (renormalized with ``normalize_all``);
    welded samples are summed, then normalized."""
    if out is None:
        out = np.empty((len(first), 3))
    dup = np.ones(len(labels), np.bool_)
    dup[first] = False
    dup = np.flatnonzero(dup)
    to = labels[dup]
    for c in range(3):
        col = np.take(nrm[c], first)
        np.add.at(col, to, nrm[c][dup])
        out[:, c] = col
    if normalize_all:
        ln = np.sqrt((out * out).sum(axis=1))
        out /= np.where(ln > 0, ln, 1.0)[:, None]
    elif len(dup):
        w = np.unique(to)
        ln = np.sqrt((out[w] * out[w]).sum(axis=1))
        out[w] /= np.where(ln > 0, ln, 1.0)[:, None]
    return out


def _uniform_connectivity(P, r, labels, n_vertices, reverse):
    """Half-edge mesh arrays of the welded uniform triangle grids, from the grid's arithmetic.

    Faces are the cells' triangles (a, a + R, a + R + 1), (a, a + R + 1, a + 1) (R = r + 1,
    a = i R + j; patch after patch, cell (i, j) row-major), minus those with a repeated label
    (next to collapsed edges); with ``reverse`` each triangle's corners are reversed. Twins
    inside a patch are arithmetic; only the corners of the cells along the patch sides (where
    the welding, the collapsed edges and the dropped triangles are) are paired here by their
    welded end vertices, which also finds any edge used more than twice or twice in one
    direction. Everything is numbered exactly as ``Mesh.from_faces`` numbers the same face
    list. The arrays are written in one pass by
    :func:`meshkit._kernels.tessellate.grid_halfedges`.

    Returns
    -------
    tuple (he_next, he_prev, he_tail, he_face, v_he, f_he, uv, face_patch), or None when the
    welded faces are not an oriented manifold (the caller then goes through
    ``Mesh.from_faces``, which names the problem).
    """
    from ._kernels import tessellate as kt

    tri_ok = np.ones(P * 2 * r * r, np.bool_)
    labels = np.ascontiguousarray(labels, np.int32)
    K, tl, hl, key, arith, special, arith_side = kt.grid_side_corners(labels, P, r,
                                                                      n_vertices, tri_ok)
    status, fix_slot, fix_twin = kt.grid_side_match(K, tl, hl, key, arith, special,
                                                    arith_side)
    if status:
        return None           # an edge used more than twice or twice in one direction

    nf = int(np.count_nonzero(tri_ok))
    nh = 3 * nf + int(np.count_nonzero(fix_twin < 0))       # face and boundary halfedges
    # the outputs are views of one allocation (uv first: 8-byte aligned, then the int32
    # arrays): every byte of it is written once by the kernel
    n_int = 4 * nh + n_vertices + 2 * nf
    block = np.empty(2 * nh + (n_int + 1) // 2)
    uv = block[:2 * nh].reshape(nh, 2)
    ints = block[2 * nh:].view(np.int32)
    he_next, he_prev, he_tail, he_face = (ints[k * nh:(k + 1) * nh] for k in range(4))
    v_he = ints[4 * nh:4 * nh + n_vertices]
    f_he = ints[4 * nh + n_vertices:4 * nh + n_vertices + nf]
    face_patch = ints[4 * nh + n_vertices + nf:4 * nh + n_vertices + 2 * nf]
    n_out = np.empty(n_vertices, np.int32)
    status, n_edges = kt.grid_halfedges(labels, P, r, tri_ok, fix_slot, fix_twin,
                                        bool(reverse), n_out, (he_next, he_prev, he_tail,
                                                               he_face, v_he, f_he,
                                                               face_patch, uv))
    if status or 2 * n_edges != nh:
        return None          # a vertex with two boundary fans, or faces in several fans
    return he_next, he_prev, he_tail, he_face, v_he, f_he, uv, face_patch


def _tessellate_uniform(patches, r, quads, reverse, direct=True):
    from .mesh import Mesh

    P = len(patches)
    collapsed, pairs = _patch_edges(patches)
    labels, first, multi = _weld(P, r, collapsed, pairs)
    block = np.empty((2, len(first), 3))      # positions and normals in one allocation
    positions, vnormal = block
    _grid_vertices(patches, r, labels, first, multi, positions, vnormal)

    if direct and not quads:
        c = _uniform_connectivity(P, r, labels, len(first), reverse)
        if c is not None:
            he_next, he_prev, he_tail, he_face, v_he, f_he, uv, fpatch = c
            if reverse:
                np.negative(vnormal, out=vnormal)
            return Mesh._from_arrays(positions, he_next, he_prev, he_tail, he_face, v_he, f_he,
                                     adopt=True, vertex_data={"normal": vnormal},
                                     face_data={"patch": fpatch}, corner_data={"uv": uv})

    g = (r + 1) ** 2
    i, j = np.meshgrid(np.arange(r, dtype=np.int32), np.arange(r, dtype=np.int32),
                       indexing="ij")
    a = (i * (r + 1) + j).ravel()
    cell = np.stack([a, a + (r + 1), a + (r + 2), a + 1], axis=1)         # ccw in (u, v)
    grid = (np.arange(P, dtype=np.int32)[:, None, None] * g + cell[None]).reshape(-1, 4)
    patch_of = np.repeat(np.arange(P, dtype=np.int32), r * r)
    if quads:
        faces, corners, fpatch = _quad_faces(grid, labels, patch_of)
    else:
        corners = grid[:, [0, 1, 2, 0, 2, 3]].reshape(-1, 3)
        lt = labels[corners]
        ok = (lt[:, 0] != lt[:, 1]) & (lt[:, 1] != lt[:, 2]) & (lt[:, 2] != lt[:, 0])
        if not ok.all():
            corners = corners[ok]
            lt = lt[ok]
        faces = lt
        fpatch = np.repeat(patch_of, 2)[ok]
    flat = corners.ravel() if isinstance(corners, np.ndarray) else np.concatenate(corners)
    local = flat % g
    uv = np.stack([(local // (r + 1)) / r, (local % (r + 1)) / r], axis=1)
    return _build(Mesh, positions, faces, fpatch, uv, vnormal, reverse)


def _quad_faces(grid, labels, patch_of):
    lg = labels[grid]
    nxt = np.roll(lg, -1, axis=1)
    keep = lg != nxt                                 # drop a corner equal to the next one
    n_keep = keep.sum(axis=1)
    quads = n_keep == 4
    tris = n_keep == 3
    faces = [lg[quads]]
    corners = [grid[quads]]
    tri_rows = np.flatnonzero(tris)
    if len(tri_rows):
        k = keep[tri_rows]
        faces.append(lg[tri_rows][k].reshape(-1, 3))
        corners.append(grid[tri_rows][k].reshape(-1, 3))
    fpatch = np.concatenate([patch_of[quads], patch_of[tri_rows]])
    if len(tri_rows) == 0:
        return faces[0], corners[0], fpatch
    # mixed polygons: a list per face, quads first then triangles, patch order kept per kind
    fl = [f for block in faces for f in block]
    cl = [c for block in corners for c in block]
    return fl, cl, fpatch


def _build(Mesh, positions, faces, fpatch, corner_uv, vnormal, reverse=False):
    if reverse:
        vnormal = -vnormal
        if isinstance(faces, np.ndarray):
            k = faces.shape[1]
            order = (np.arange(faces.size).reshape(-1, k))[:, ::-1].ravel()
            faces = faces[:, ::-1]
        else:
            starts = np.cumsum([0] + [len(f) for f in faces])
            order = np.concatenate([np.arange(a, b)[::-1] for a, b in zip(starts[:-1], starts[1:])])
            faces = [f[::-1] for f in faces]
        corner_uv = corner_uv[order]
    try:
        mesh = Mesh.from_faces(positions, faces)
    except NonManifoldError as exc:
        raise NonManifoldError(f"the welded patches do not form an oriented manifold: {exc}",
                               exc.edges, exc.vertices) from None
    # face corners -> halfedges (corner k of face f is f_he[f] advanced k times)
    if isinstance(faces, np.ndarray):
        k = faces.shape[1]
        h = np.empty((len(faces), k), np.int64)
        h[:, 0] = mesh.f_he
        for c in range(1, k):
            h[:, c] = mesh.he_next[h[:, c - 1]]
        corner_he = h.ravel()
    else:
        deg = np.array([len(f) for f in faces])
        starts = np.concatenate([[0], np.cumsum(deg)[:-1]])
        corner_he = np.empty(int(deg.sum()), np.int64)
        h = mesh.f_he.astype(np.int64)
        for c in range(int(deg.max())):
            live = deg > c
            corner_he[starts[live] + c] = h[live]
            h = mesh.he_next[h]
    nh = mesh.n_halfedge_slots
    uv = np.zeros((nh, 2))
    uv[corner_he] = corner_uv
    mesh.corner_data["uv"] = uv
    mesh.face_data["patch"] = np.asarray(fpatch, np.int32)
    mesh.vertex_data["normal"] = vnormal
    return mesh


_MAX_DEPTH = 20            # cells down to 2^-20 of a patch side
_MAX_CELLS = 2_000_000    # cells made (leaves and split cells) over all patches together
_ERROR_SAMPLES = np.linspace(0.0, 1.0, 9)               # 9 x 9 samples per cell, sides included


def _cell_error(nets):
    """Largest distance, over a 9 x 9 grid of parameters (sides included), between each
    (sub-)patch and its two triangles (c00, c10, c11), (c00, c11, c01) at the same parameters:
    (K,) float (:func:`meshkit._kernels.tessellate.cell_error`: the surface by Bernstein
    matrices B(s) P B(s)^T)."""
    from ._kernels import tessellate as kt

    nets = np.ascontiguousarray(nets, np.float64)
    if not nets.flags.writeable:
        nets = nets.copy()          # one compiled signature (a read-only net is another)
    m, n = nets.shape[1] - 1, nets.shape[2] - 1
    s = _ERROR_SAMPLES
    bs, _ = _basis(m, s)
    bt, _ = _basis(n, s)
    out = np.empty(len(nets))
    kt.cell_error(nets, bs, bt, s, out)
    return out


def _adaptive_leaves(patch, tol, budget=None):
    """Leaves (i0, j0, size_u, size_v) of one patch's adaptive split (a k-d tree of halvings),
    in integer units of 2^-_MAX_DEPTH of the parameter square, and the number of cells made
    (leaves and split cells).

    ``budget`` is the number of cells the patch may make (default ``_MAX_CELLS``); the split
    stops with ``_CellLimit`` as soon as it is exceeded."""
    N = 1 << _MAX_DEPTH
    if budget is None:
        budget = _MAX_CELLS
    nets = patch.control_net[None]
    cells = np.array([[0, 0, N, N]], np.int64)
    leaves = []
    n_total = 1
    err = _cell_error(nets)
    while len(cells):
        done = (err <= tol) | ((cells[:, 2] == 1) & (cells[:, 3] == 1))
        leaves.append(cells[done])
        nets, cells, err = nets[~done], cells[~done], err[~done]
        if not len(cells):
            break
        # binary split along u or v, whichever leaves the smaller largest child error
        ua, ub = _split(nets, 0.5, axis=1)
        va, vb = _split(nets, 0.5, axis=2)
        e_ua, e_ub, e_va, e_vb = (_cell_error(x) for x in (ua, ub, va, vb))
        eu = np.maximum(e_ua, e_ub)
        ev = np.maximum(e_va, e_vb)
        split_u = ((eu <= ev) & (cells[:, 2] > 1)) | (cells[:, 3] == 1)
        n_total += 2 * len(cells)
        if n_total > budget:
            raise _CellLimit
        # early refusal: a split divides a cell's error by rho (2 when it is curved in both
        # directions, 4 in one), so a cell of error e needs about (e / tol)^(ln 2 / ln rho)
        # leaves, about twice as many cells (an underestimate); refuse above the budget
        if n_total + _predicted_cells(err, eu, ev, tol) > budget:
            raise _CellLimit
        cu, cv = cells[split_u], cells[~split_u]
        hu = cu[:, 2] // 2
        hv = cv[:, 3] // 2
        cua, cub, cva, cvb = cu.copy(), cu.copy(), cv.copy(), cv.copy()
        cua[:, 2] = hu
        cub[:, 0] += hu
        cub[:, 2] -= hu
        cva[:, 3] = hv
        cvb[:, 1] += hv
        cvb[:, 3] -= hv
        new_nets = [ua[split_u], ub[split_u], va[~split_u], vb[~split_u]]
        new_cells = [cua, cub, cva, cvb]
        nets = np.concatenate(new_nets)
        cells = np.concatenate(new_cells)
        err = np.concatenate([e_ua[split_u], e_ub[split_u], e_va[~split_u], e_vb[~split_u]])
    return np.concatenate(leaves), n_total


def _predicted_cells(err, eu, ev, tol):
    """Rough number of cells the split of cells of errors ``err`` (children's errors eu, ev
    when split in u or v) still makes."""
    rho = np.clip(err / np.maximum(np.minimum(eu, ev), 1e-300), 2.0, 4.0)
    need = np.power(np.maximum(err / tol, 1.0), np.log(2.0) / np.log(rho))
    return 2.0 * float(need.sum())


class _CellLimit(Exception):
    """The adaptive split made more than its cell budget."""


def _all_leaves(patches, tol, rel_tol):
    """_adaptive_leaves of every patch under one budget of ``_MAX_CELLS`` cells in total."""
    leaves = []
    used = 0
    try:
        predicted = 0.0           # all patches' root cells at once: refuse before any work
        for p in patches:
            e = _cell_error(p.control_net[None])
            if e[0] > tol:
                eu = max(_cell_error(x)[0] for x in _split(p.control_net[None], 0.5, axis=1))
                ev = max(_cell_error(x)[0] for x in _split(p.control_net[None], 0.5, axis=2))
                predicted += _predicted_cells(e, np.array([eu]), np.array([ev]), tol)
        if predicted > _MAX_CELLS:        # the estimate is low (teapot: 2.5 times)
            raise _CellLimit
        for p in patches:
            lv, n = _adaptive_leaves(p, tol, _MAX_CELLS - used)
            leaves.append(lv)
            used += n
    except _CellLimit:
        raise InvalidInputError(f"tolerance {rel_tol:g} needs more than {_MAX_CELLS:,} cells "
                                f"on {len(patches)} patches in total; use a larger tolerance"
                                ) from None
    return leaves


def _tessellate_adaptive(patches, tol, reverse, rel_tol=None):
    """Adaptive quadtree tessellation (see tessellate's Notes)."""
    from bisect import bisect_right

    from .mesh import Mesh

    N = 1 << _MAX_DEPTH
    P = len(patches)
    leaves = _all_leaves(patches, tol, tol if rel_tol is None else rel_tol)
    collapsed, pairs = _patch_edges(patches)
    # corner points on every horizontal (v = const: key j) and vertical (u = const: key i) line
    rows = [dict() for _ in range(P)]       # j -> set of i
    cols = [dict() for _ in range(P)]       # i -> set of j
    for p, lv in enumerate(leaves):
        i0, j0, s, t = lv[:, 0], lv[:, 1], lv[:, 2], lv[:, 3]
        for ci, cj in ((i0, j0), (i0 + s, j0), (i0, j0 + t), (i0 + s, j0 + t)):
            for a, b in zip(ci.tolist(), cj.tolist()):
                rows[p].setdefault(b, set()).add(a)
                cols[p].setdefault(a, set()).add(b)

    def edge_points(p, side):
        line = (cols[p], 0) if side == 0 else (cols[p], N) if side == 1 else \
            (rows[p], 0) if side == 2 else (rows[p], N)
        return line[0].setdefault(line[1], set())

    # the shared edge is tessellated once: both patches get the union of their points
    for (p, sp), (q, sq), rev in pairs:
        a, b = edge_points(p, sp), edge_points(q, sq)
        union = a | {N - t for t in b} if rev else a | b
        a |= union
        b |= {N - t for t in union} if rev else union
    rows = [{k: sorted(v) for k, v in d.items()} for d in rows]
    cols = [{k: sorted(v) for k, v in d.items()} for d in cols]

    def between(line, lo, hi):
        if line is None:
            return []
        return line[bisect_right(line, lo):bisect_right(line, hi - 1)]

    keys, tri_keys, tri_patch = [], [], []
    for p, lv in enumerate(leaves):
        pk = {}
        pts = []

        def vid(i, j):
            k = i * (N + 1) + j
            v = pk.get(k)
            if v is None:
                v = pk[k] = len(pts)
                pts.append((i, j))
            return v

        R, C = rows[p], cols[p]
        tris = []
        for i0, j0, s, t in lv.tolist():
            i1, j1 = i0 + s, j0 + t
            bottom = between(R.get(j0), i0, i1)
            right = between(C.get(i1), j0, j1)
            top = between(R.get(j1), i0, i1)
            left = between(C.get(i0), j0, j1)
            c00, c10, c11, c01 = vid(i0, j0), vid(i1, j0), vid(i1, j1), vid(i0, j1)
            if not (bottom or right or top or left):
                tris.append((c00, c10, c11))
                tris.append((c00, c11, c01))
                continue
            ring = [c00] + [vid(i, j0) for i in bottom] + [c10] + \
                [vid(i1, j) for j in right] + [c11] + [vid(i, j1) for i in top[::-1]] + \
                [c01] + [vid(i0, j) for j in left[::-1]]
            c = vid(i0 + s // 2, j0 + t // 2)
            tris.extend((c, ring[k], ring[(k + 1) % len(ring)]) for k in range(len(ring)))
        keys.append(np.array(pts, np.int64).reshape(-1, 2))
        tri_keys.append(np.array(tris, np.int64).reshape(-1, 3))
        tri_patch.append(np.full(len(tris), p, np.int32))

    # evaluate every point of every patch
    offsets = np.cumsum([0] + [len(k) for k in keys])
    S = np.empty((offsets[-1], 3))
    nrm = np.empty_like(S)
    uv = np.empty((offsets[-1], 2))
    for p, k in enumerate(keys):
        u, v = k[:, 0] / N, k[:, 1] / N
        s_, su, sv = patches[p].derivatives(u, v)
        S[offsets[p]:offsets[p + 1]] = s_
        nrm[offsets[p]:offsets[p + 1]] = _normals(patches[p], u, v, su, sv)
        uv[offsets[p]:offsets[p + 1]] = np.c_[u, v]

    # weld: collapsed edges and glued edges, by the integer parameters on the shared line
    lookup = [dict(zip((k[:, 0] * (N + 1) + k[:, 1]).tolist(), range(offsets[p],
                                                                      offsets[p + 1])))
              for p, k in enumerate(keys)]

    def side_ids(p, side):
        ts = (cols[p].get(0) if side == 0 else cols[p].get(N) if side == 1 else
              rows[p].get(0) if side == 2 else rows[p].get(N)) or []
        out = []
        for t in ts:
            i, j = ((0, t), (N, t), (t, 0), (t, N))[side]
            g = lookup[p].get(i * (N + 1) + j)
            out.append(-1 if g is None else g)
        return np.array(out, np.int64), np.array(ts, np.int64)

    ra, ca = [], []
    for p, side in collapsed:
        ids, _ = side_ids(p, side)
        ids = ids[ids >= 0]
        ra.append(ids)
        ca.append(np.full_like(ids, ids[0]) if len(ids) else ids)
    for (p, sp), (q, sq), rev in pairs:
        a, ta = side_ids(p, sp)
        b, tb = side_ids(q, sq)
        if rev:
            b, tb = b[::-1], N - tb[::-1]
        ok = (a >= 0) & (b >= 0)
        ra.append(a[ok])
        ca.append(b[ok])
    labels, first = _weld_pairs(int(offsets[-1]), ra, ca)

    tri = np.concatenate([t + offsets[p] for p, t in enumerate(tri_keys)])
    tpatch = np.concatenate(tri_patch)
    lt = labels[tri]
    ok = (lt[:, 0] != lt[:, 1]) & (lt[:, 1] != lt[:, 2]) & (lt[:, 2] != lt[:, 0])
    corners = tri[ok]
    vnormal = _welded_normals(labels, first, np.ascontiguousarray(nrm.T), normalize_all=True)
    flat = corners.ravel()
    return _build(Mesh, S[first], lt[ok], tpatch[ok], uv[flat], vnormal, reverse)


_MAX_DEVIATION_POINTS = 20_000_000


def check_deviation_samples(n_patches, samples):
    """Raise InvalidInputError unless ``samples`` is an integer >= 1 for which
    :func:`max_deviation` on ``n_patches`` patches queries at most 20 million points."""
    try:
        ok = not isinstance(samples, bool) and int(samples) == samples >= 1
    except (TypeError, ValueError, OverflowError):
        ok = False
    if not ok:
        raise InvalidInputError(f"samples must be an integer >= 1, got {samples!r}")
    s = int(samples)
    if n_patches * (s * s + (s + 1) ** 2) > _MAX_DEVIATION_POINTS:
        raise InvalidInputError(f"samples {s} on {n_patches} patches makes more than "
                                f"{_MAX_DEVIATION_POINTS:,} surface samples")


def max_deviation(mesh, patches, *, samples=64):
    """Largest distance from surface samples to the mesh (absolute units).

    Parameters
    ----------
    mesh : Mesh
        Triangles or polygons (polygons are triangulated for the query).
    patches : sequence of BezierSurface (or control nets, or a .bpt path)
    samples : int
        Each patch is sampled on a samples x samples grid of parameters, offset by half a step
        from the tessellation's own grid lines, plus its (samples + 1)^2 grid nodes.

    Returns
    -------
    float

    Raises
    ------
    InvalidInputError
        samples < 1, or more than 20 million surface samples in all.

    Notes
    -----
    Point-to-triangle distances come from libigl's AABB tree (``igl.point_mesh_squared_distance``).
    """
    import igl

    patches = _as_patches(patches)
    check_deviation_samples(len(patches), samples)
    tri = mesh if mesh.is_triangle_mesh() else mesh.triangulate()
    v, f = tri.to_faces()
    t1 = (np.arange(samples) + 0.5) / samples
    t2 = np.linspace(0.0, 1.0, samples + 1)
    pts = []
    for p in patches:
        pts.append(p.evaluate_grid(t1, t1).reshape(-1, 3))
        pts.append(p.evaluate_grid(t2, t2).reshape(-1, 3))
    pts = np.concatenate(pts)
    d2, _, _ = igl.point_mesh_squared_distance(pts, np.asarray(v, np.float64),
                                               np.asarray(f, np.int64))
    return float(np.sqrt(d2.max()))
