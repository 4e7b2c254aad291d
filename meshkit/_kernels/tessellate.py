"""Uniform tessellation kernels (meshkit.bezier's uniform path): welding, grid evaluation and
the half-edge connectivity of welded triangle grids.

Every patch is an r x r grid of cells over its (r + 1)^2 samples (sample (i, j) at i (r + 1) + j
of the patch's block); cell (i, j) holds the slot triangles T0 = (a, a + R, a + R + 1) and
T1 = (a, a + R + 1, a + 1) (R = r + 1, a = i R + j), slot corners 6 (i r + j) + 0..5 of the
patch's block. ``labels`` maps samples to welded vertices (:func:`weld_grid`). The twins of slot
corners inside a patch are arithmetic; the corners of the cells along the patch sides are
paired by their welded end vertices (:func:`grid_side_corners`, :func:`grid_side_match`:
``fix_slot``, ``fix_twin``; -1 = boundary). :func:`grid_eval` evaluates points and normals
straight into the welded vertices and :func:`grid_halfedges` writes the half-edge arrays in one
pass: each output byte is written once, with no per-sample or per-corner temporaries (the
output, ~35 MB at r = 64 on the teapot, is what the time goes into).
"""

import numpy as np
from numba import njit


@njit(cache=True)
def grid_slot_twin(r, c, i, j):
    """Arithmetic twin (patch-local slot corner) of corner c of cell (i, j); -1 across a side."""
    if c == 0:
        return 6 * (i * r + j - 1) + 4 if j > 0 else -1
    if c == 1:
        return 6 * ((i + 1) * r + j) + 5 if i < r - 1 else -1
    if c == 2:
        return 6 * (i * r + j) + 3
    if c == 3:
        return 6 * (i * r + j) + 2
    if c == 4:
        return 6 * (i * r + j + 1) + 0 if j < r - 1 else -1
    return 6 * ((i - 1) * r + j) + 1 if i > 0 else -1


@njit(cache=True)
def _find(parent, x):
    """Root of x (path halving); roots are the lowest sample of their class."""
    while parent[x] != x:
        parent[x] = parent[parent[x]]
        x = parent[x]
    return x


@njit(cache=True)
def _union(parent, a, b):
    ra = _find(parent, a)
    rb = _find(parent, b)
    if ra < rb:
        parent[rb] = ra
    elif rb < ra:
        parent[ra] = rb


@njit(cache=True)
def _number_classes(parent, first, multi):
    """Turn the union-find forest ``parent`` ((n,) int32, every parent lower than its child)
    into labels in place: classes numbered in order of their lowest sample. ``first`` gets
    that sample per label, ``multi`` 1 for labels with more than one sample. Returns the
    number of labels."""
    nl = 0
    for s in range(parent.size):
        p = parent[s]
        if p == s:
            parent[s] = nl
            first[nl] = s
            multi[nl] = 0
            nl += 1
        else:                        # p < s: already relabelled with its class's label
            lab = parent[p]
            parent[s] = lab
            multi[lab] = 1
    return nl


@njit(cache=True)
def weld_pairs(rows, cols, labels, first, multi):
    """Connected classes of the samples 0 .. labels.size - 1 glued by the pairs
    (rows[k], cols[k]).

    Parameters
    ----------
    rows, cols : (k,) int64
        Glued sample pairs.
    labels : (n,) int32, output
        Label of each sample; labels are numbered in order of their lowest sample.
    first : (n,) int64, output
        ``first[:n_labels]``: the lowest sample of each label.
    multi : (n,) uint8, output
        ``multi[:n_labels]``: 1 for labels of more than one sample.

    Returns
    -------
    int : the number of labels.
    """
    for s in range(labels.size):
        labels[s] = s
    for k in range(rows.size):
        _union(labels, rows[k], cols[k])
    return _number_classes(labels, first, multi)


@njit(cache=True)
def _side_sample(p, side, k, r):
    """Sample (grid index p (r+1)^2 + i (r+1) + j) number k along side ``side`` of patch p
    (sides 0: u = 0, 1: u = 1, 2: v = 0, 3: v = 1; k runs with the edge parameter)."""
    R = r + 1
    if side == 0:
        i, j = 0, k
    elif side == 1:
        i, j = r, k
    elif side == 2:
        i, j = k, 0
    else:
        i, j = k, r
    return p * R * R + i * R + j


@njit(cache=True)
def weld_grid(r, collapsed, pairs, labels, first, multi):
    """:func:`weld_pairs` for the (r + 1) x (r + 1) sample grids of the patches: the samples
    of each collapsed side ((k, 2) int64 rows (patch, side)) are one class, and the sides
    glued by ``pairs`` ((k, 5) int64 rows (p, side_p, q, side_q, reversed)) share their
    samples in edge-parameter order (reversed: q's backwards)."""
    for s in range(labels.size):
        labels[s] = s
    for k in range(collapsed.shape[0]):
        a = _side_sample(collapsed[k, 0], collapsed[k, 1], 0, r)
        for t in range(1, r + 1):
            _union(labels, a, _side_sample(collapsed[k, 0], collapsed[k, 1], t, r))
    for k in range(pairs.shape[0]):
        for t in range(r + 1):
            a = _side_sample(pairs[k, 0], pairs[k, 1], t, r)
            b = _side_sample(pairs[k, 2], pairs[k, 3], r - t if pairs[k, 4] else t, r)
            _union(labels, a, b)
    return _number_classes(labels, first, multi)


@njit(cache=True, inline="always")
def _patch_tables(net, bu, dbu, T, Tu):
    """T = B(u) P and Tu = B'(u) P per coordinate: (r+1, n+1, 3) each, for one (m+1, n+1, 3)
    control net and the (r+1, m+1) basis matrices."""
    for i in range(bu.shape[0]):
        for l in range(net.shape[1]):
            for d in range(3):
                a = 0.0
                b = 0.0
                for q in range(net.shape[0]):
                    a += bu[i, q] * net[q, l, d]
                    b += dbu[i, q] * net[q, l, d]
                T[i, l, d] = a
                Tu[i, l, d] = b


@njit(cache=True, inline="always")
def _grid_row(T, Tu, bvT, dbvT, i, rows):
    """S, dS/du, dS/dv along grid row i: ``rows`` = (sx, sy, sz, ux, uy, uz, vx, vy, vz), nine
    (r+1,) float64 outputs, one per coordinate; S = T[i] B(v)^T, Su = Tu[i] B(v)^T,
    Sv = T[i] B'(v)^T, summed over the control columns in order, in loops over the row that
    vectorize. ``bvT``, ``dbvT``: (n+1, r+1) transposed basis matrices."""
    sx, sy, sz, ux, uy, uz, vx, vy, vz = rows
    R = bvT.shape[1]
    for j in range(R):
        sx[j] = sy[j] = sz[j] = ux[j] = uy[j] = uz[j] = vx[j] = vy[j] = vz[j] = 0.0
    for l in range(bvT.shape[0]):
        t0 = T[i, l, 0]
        t1 = T[i, l, 1]
        t2 = T[i, l, 2]
        w0 = Tu[i, l, 0]
        w1 = Tu[i, l, 1]
        w2 = Tu[i, l, 2]
        b = bvT[l]
        db = dbvT[l]
        for j in range(R):
            sx[j] += t0 * b[j]
            sy[j] += t1 * b[j]
            sz[j] += t2 * b[j]
            ux[j] += w0 * b[j]
            uy[j] += w1 * b[j]
            uz[j] += w2 * b[j]
            vx[j] += t0 * db[j]
            vy[j] += t1 * db[j]
            vz[j] += t2 * db[j]


@njit(cache=True)
def grid_samples(nets, bu, dbu, bv, dbv, S, Su, Sv):
    """S, dS/du, dS/dv ((G, r+1, r+1, 3) float64 outputs) on the grid of G nets
    ((G, m+1, n+1, 3)), by the products :func:`grid_eval` uses."""
    R = bu.shape[0]
    T = np.empty((R, nets.shape[2], 3))
    Tu = np.empty((R, nets.shape[2], 3))
    bvT = np.ascontiguousarray(bv.T)
    dbvT = np.ascontiguousarray(dbv.T)
    rows = np.empty((9, R))
    for k in range(nets.shape[0]):
        _patch_tables(nets[k], bu, dbu, T, Tu)
        for i in range(R):
            _grid_row(T, Tu, bvT, dbvT, i, (rows[0], rows[1], rows[2], rows[3], rows[4],
                                            rows[5], rows[6], rows[7], rows[8]))
            for j in range(R):
                for d in range(3):
                    S[k, i, j, d] = rows[d, j]
                    Su[k, i, j, d] = rows[3 + d, j]
                    Sv[k, i, j, d] = rows[6 + d, j]


@njit(cache=True)
def grid_eval(nets, idx, bu, dbu, bv, dbv, labels, first, multi, positions, normals, still):
    """Positions and summed unit normals of the welded vertices from the grids of G patches
    of one degree (m, n), in one pass over the samples.

    Parameters
    ----------
    nets : (G, m+1, n+1, 3) float64
        Control nets of the patches ``idx`` ((G,) int64).
    bu, dbu, bv, dbv : (r+1, m+1), (r+1, m+1), (r+1, n+1), (r+1, n+1) float64
        Bernstein basis matrices and their derivatives at the grid parameters.
    labels : (P (r+1)^2,) int32; first : (n_labels,) int64; multi : (n_labels,) uint8
        From :func:`weld_grid`.
    positions, normals : (n_labels, 3) float64, outputs
        A label's position is its first sample's point. A label of one sample gets that
        sample's unit normal; labels with ``multi`` get the sum of their samples' unit normals
        (the caller normalizes them); their rows must come in zeroed unless ``idx`` is all
        patches in order (then the first sample of each label comes first).
    still : (P (r+1)^2,) int64, output
        Samples whose normal needs the moved-point fallback (they contribute nothing here).

    Notes
    -----
    The normal is dS/du x dS/dv (computed on the derivatives divided by s, the largest extent
    of the patch's control net along an axis). Where its length is <= 1e-10 s^2, one partial
    vanishes (a collapsed edge): the limit
    normal dS/du x d2S/dudv (if |dS/dv| <= |dS/du|, sign + below u = 1/2) or d2S/dudv x dS/dv
    (sign + below v = 1/2) is used, as in ``meshkit.bezier._normals``; if that is tiny too,
    the sample is listed in ``still``.

    Returns
    -------
    int : the number of samples in ``still``.
    """
    R = bu.shape[0]
    r = R - 1
    g = R * R
    n1 = nets.shape[2]
    T = np.empty((R, n1, 3))
    Tu = np.empty((R, n1, 3))
    bvT = np.ascontiguousarray(bv.T)
    dbvT = np.ascontiguousarray(dbv.T)
    # one grid row (fixed i) at a time: S, Su, Sv along j (_grid_row)
    sx = np.empty(R)
    sy = np.empty(R)
    sz = np.empty(R)
    ux = np.empty(R)
    uy = np.empty(R)
    uz = np.empty(R)
    vx = np.empty(R)
    vy = np.empty(R)
    vz = np.empty(R)
    ns = 0
    # all patches in order: the samples come in order, so a label's first sample is the one
    # where the label appears first (labels are numbered in that order)
    in_order = idx.size * g == labels.size
    for k in range(idx.size):
        in_order = in_order and idx[k] == k
    next_lab = 0
    for k in range(nets.shape[0]):
        net = nets[k]
        p = idx[k]
        scale = 0.0
        for d in range(3):
            lo = net[0, 0, d]
            hi = lo
            for a in range(net.shape[0]):
                for b in range(n1):
                    lo = min(lo, net[a, b, d])
                    hi = max(hi, net[a, b, d])
            scale = max(scale, hi - lo)
        if scale == 0.0:
            scale = 1.0
        # derivatives in units of the net's extent: the threshold is scale-free and the
        # squared lengths neither underflow nor overflow for coordinates of 1e-100 or 1e100
        inv_s = 1.0 / scale
        tiny = 1e-10
        _patch_tables(net, bu, dbu, T, Tu)
        for i in range(R):
            _grid_row(T, Tu, bvT, dbvT, i, (sx, sy, sz, ux, uy, uz, vx, vy, vz))
            for j in range(R):
                s = p * g + i * R + j
                ax = ux[j] * inv_s
                ay = uy[j] * inv_s
                az = uz[j] * inv_s
                bx = vx[j] * inv_s
                by = vy[j] * inv_s
                bz = vz[j] * inv_s
                nx = ay * bz - az * by
                ny = az * bx - ax * bz
                nz = ax * by - ay * bx
                ln = np.sqrt(nx * nx + ny * ny + nz * nz)
                ok = True
                if ln <= tiny:
                    # collapsed edge: the limit normal from the mixed derivative
                    wx = wy = wz = 0.0
                    for l in range(n1):
                        dd = dbv[j, l]
                        wx += Tu[i, l, 0] * dd
                        wy += Tu[i, l, 1] * dd
                        wz += Tu[i, l, 2] * dd
                    wx *= inv_s
                    wy *= inv_s
                    wz *= inv_s
                    lu = np.sqrt(ax * ax + ay * ay + az * az)
                    lv = np.sqrt(bx * bx + by * by + bz * bz)
                    if lv <= lu:
                        sg = 1.0 if 2 * i < r else -1.0
                        nx = sg * (ay * wz - az * wy)
                        ny = sg * (az * wx - ax * wz)
                        nz = sg * (ax * wy - ay * wx)
                    else:
                        sg = 1.0 if 2 * j < r else -1.0
                        nx = sg * (wy * bz - wz * by)
                        ny = sg * (wz * bx - wx * bz)
                        nz = sg * (wx * by - wy * bx)
                    ln = np.sqrt(nx * nx + ny * ny + nz * nz)
                    if ln <= tiny:
                        still[ns] = s
                        ns += 1
                        ok = False
                if ok:
                    nx /= ln
                    ny /= ln
                    nz /= ln
                else:
                    nx = ny = nz = 0.0
                lab = labels[s]
                is_first = (lab == next_lab) if in_order else (first[lab] == s)
                if is_first:
                    next_lab += 1
                    positions[lab, 0] = sx[j]
                    positions[lab, 1] = sy[j]
                    positions[lab, 2] = sz[j]
                if (is_first and in_order) or not multi[lab]:
                    normals[lab, 0] = nx
                    normals[lab, 1] = ny
                    normals[lab, 2] = nz
                else:
                    normals[lab, 0] += nx
                    normals[lab, 1] += ny
                    normals[lab, 2] += nz
    return ns


@njit(cache=True)
def welded_rows(normals, multi, normalize):
    """Rows of ``normals`` ((n_labels, 3) float64) of the labels with ``multi`` set: zeroed,
    or (``normalize``) scaled to unit length (zero rows stay zero)."""
    for v in range(multi.size):
        if not multi[v]:
            continue
        if not normalize:
            normals[v, 0] = normals[v, 1] = normals[v, 2] = 0.0
            continue
        x = normals[v, 0]
        y = normals[v, 1]
        z = normals[v, 2]
        ln = np.sqrt(x * x + y * y + z * z)
        if ln > 0:
            normals[v, 0] = x / ln
            normals[v, 1] = y / ln
            normals[v, 2] = z / ln


@njit(cache=True)
def _rank(a, x):
    """Number of entries of the sorted array ``a`` below x (``np.searchsorted(a, x)``)."""
    lo = 0
    hi = a.size
    while lo < hi:
        mid = (lo + hi) >> 1
        if a[mid] < x:
            lo = mid + 1
        else:
            hi = mid
    return lo


@njit(cache=True)
def grid_halfedges(labels, n_patches, r, tri_ok, fix_slot, fix_twin, reverse, n_out, out):
    """The half-edge arrays of the kept slot triangles (``tri_ok``), in one pass over them.

    Faces are numbered in slot order, edges in order of their first corner (face after face,
    three corners each), as ``meshkit._kernels.build.assemble`` numbers the same face list;
    boundary halfedges are the twins of the corners without a twin. Twins inside a patch are
    arithmetic (:func:`grid_slot_twin`); ``fix_slot`` (sorted) / ``fix_twin`` override them
    for the side corners (-1: boundary). With ``reverse`` each triangle's corners are
    reversed. ``out`` = (he_next, he_prev, he_tail, he_face, v_he, f_he, face_patch, uv), the
    outputs: the half-edge arrays (int32, the Mesh layout), ``face_patch`` ((n_faces,) int32)
    and ``uv`` ((n_halfedges, 2) float64: the grid parameters (i / r, j / r) of each face
    corner, zero on boundary halfedges). ``n_out`` ((n_vertices,) int32) is scratch.

    Returns
    -------
    status, n_edges : int
        status 0; 1 when a twin refers to a dropped triangle; 2 when a vertex has more than
        one outgoing boundary halfedge; 3 when the faces around a vertex on a patch side form
        several fans (the arrays are then incomplete).
    """
    he_next, he_prev, he_tail, he_face, v_he, f_he, face_patch, uv = out
    R = r + 1
    g = R * R
    nc_patch = 6 * r * r
    nt_patch = 2 * r * r
    di = np.array([0, 1, 1, 0, 1, 0])
    dj = np.array([0, 0, 1, 0, 1, 1])
    rev_c = np.array([1, 2, 0, 4, 5, 3])
    rev_m = np.array([1, 0, 2])
    # the face of a kept slot triangle t is t minus the dropped ones before it (few: next to
    # collapsed sides)
    n_drop = 0
    for t in range(tri_ok.size):
        n_drop += not tri_ok[t]
    dropped = np.empty(n_drop, np.int64)
    n_drop = 0
    for t in range(tri_ok.size):
        if not tri_ok[t]:
            dropped[n_drop] = t
            n_drop += 1
    nf = 0                              # faces so far
    for v in range(v_he.size):
        v_he[v] = -1
        n_out[v] = 0
    inv_r = np.empty(R)
    for i in range(R):
        inv_r[i] = i / r
    nfix = fix_slot.size
    ov = np.empty(3, np.int64)
    hs = np.empty(3, np.int64)
    hc = np.empty(6, np.int64)           # halfedge of each slot corner of the current cell
    row_c1 = np.empty(r, np.int64)       # per column: slot corner 1 of the cell above
    prev_c4 = 0                          # slot corner 4 of the cell on the left
    ptr = 0
    e = 0
    for p in range(n_patches):
        base = p * g
        for i in range(r):
            j = 0
            while j < r:
                if j == 1 and 1 <= i <= r - 2:
                    # the inner cells j = 1 .. r - 2 of an inner row: both triangles kept,
                    # twins arithmetic (the side cells' corners facing inner cells keep
                    # theirs: grid_side_match), new edges at slot corners 1, 2, 4 (in that
                    # order in both orientations). Halfedges h0 .. h5 of slot corners 0 .. 5;
                    # face T0 is the cycle x0 -> x1 -> h2, T1 the cycle y0 -> y1 -> h5; the
                    # tails follow from the orientation (offsets picked above).
                    for j in range(1, r - 1):
                        c1 = row_c1[j]
                        if prev_c4 < 0 or c1 < 0:
                            return 1, e
                        # unsigned indices: numba then skips the negative-index wraparound
                        # test on each of the ~40 stores
                        h0 = np.uint64(prev_c4 ^ 1)
                        h1 = np.uint64(2 * e)
                        h2 = h1 + np.uint64(2)
                        h3 = h1 + np.uint64(3)
                        h4 = h1 + np.uint64(4)
                        h5 = np.uint64(c1 ^ 1)
                        x0 = h1 if reverse else h0
                        x1 = h0 if reverse else h1
                        y0 = h4 if reverse else h3
                        y1 = h3 if reverse else h4
                        za = h5 if reverse else h3          # the corner of T1 at a
                        f = np.uint64(nf)
                        nf += 2
                        e += 3
                        a = np.uint64(base + i * R + j)
                        va = labels[a]
                        vb = labels[a + np.uint64(R)]
                        vc = labels[a + np.uint64(R + 1)]
                        vd = labels[a + np.uint64(1)]
                        ui0 = inv_r[i]
                        ui1 = inv_r[i + 1]
                        vj0 = inv_r[j]
                        vj1 = inv_r[j + 1]
                        f_he[f] = np.int64(x0)
                        f_he[f + np.uint64(1)] = np.int64(y0)
                        he_next[x0] = np.int64(x1)
                        he_next[x1] = np.int64(h2)
                        he_next[h2] = np.int64(x0)
                        he_prev[x0] = np.int64(h2)
                        he_prev[x1] = np.int64(x0)
                        he_prev[h2] = np.int64(x1)
                        he_next[y0] = np.int64(y1)
                        he_next[y1] = np.int64(h5)
                        he_next[h5] = np.int64(y0)
                        he_prev[y0] = np.int64(h5)
                        he_prev[y1] = np.int64(y0)
                        he_prev[h5] = np.int64(y1)
                        # tails: T0 (x0, x1, h2) = (a, b, c) or (c, b, a); T1 (y0, y1, h5) =
                        # (a, c, d) or (d, c, a)
                        he_tail[x0] = vc if reverse else va
                        he_tail[x1] = vb
                        he_tail[h2] = va if reverse else vc
                        he_tail[y0] = vd if reverse else va
                        he_tail[y1] = vc
                        he_tail[h5] = va if reverse else vd
                        uv[x0, 0] = ui1 if reverse else ui0
                        uv[x0, 1] = vj1 if reverse else vj0
                        uv[x1, 0] = ui1
                        uv[x1, 1] = vj0
                        uv[h2, 0] = ui0 if reverse else ui1
                        uv[h2, 1] = vj0 if reverse else vj1
                        uv[y0, 0] = ui0
                        uv[y0, 1] = vj1 if reverse else vj0
                        uv[y1, 0] = ui1
                        uv[y1, 1] = vj1
                        uv[h5, 0] = ui0
                        uv[h5, 1] = vj0 if reverse else vj1
                        v_he[va] = np.int64(za)
                        he_face[x0] = f
                        he_face[x1] = f
                        he_face[h2] = f
                        he_face[y0] = f + np.uint64(1)
                        he_face[y1] = f + np.uint64(1)
                        he_face[h5] = f + np.uint64(1)
                        face_patch[f] = p
                        face_patch[f + np.uint64(1)] = p
                        prev_c4 = np.int64(h4)
                        row_c1[j] = np.int64(h1)
                    j = r - 1
                    continue
                # a cell on a patch side: corner by corner; the arithmetic twins (kept,
                # grid_side_match) of slot corners 0, 5, 3 come before them (left cell,
                # cell above, slot corner 2), those of 1, 2, 4 after; the other twins are
                # looked up through the faces already written (f_he, he_next)
                for tt in range(2):
                    t = p * nt_patch + 2 * (i * r + j) + tt
                    ov[0] = ov[1] = ov[2] = -2
                    while ptr < nfix and fix_slot[ptr] < 3 * t + 3:
                        ov[fix_slot[ptr] - 3 * t] = fix_twin[ptr]
                        ptr += 1
                    if not tri_ok[t]:
                        hc[3 * tt + 1] = -1
                        hc[3 * tt + 2] = -1
                        continue
                    f = nf
                    nf += 1
                    for m in range(3):
                        cm = rev_m[m] if reverse else m
                        c = 3 * tt + cm
                        tw = ov[cm]
                        if tw == -2:
                            if c == 0 or c == 5 or c == 3:
                                h = prev_c4 if c == 0 else row_c1[j] if c == 5 else hc[2]
                                if h < 0:
                                    return 1, e
                                hs[m] = h ^ 1
                            else:
                                hs[m] = 2 * e
                                e += 1
                            continue
                        if tw == -1:
                            hs[m] = 2 * e
                            e += 1
                            continue
                        ft = tw // 3
                        if not tri_ok[ft]:
                            return 1, e
                        ft -= _rank(dropped, ft)
                        pos = rev_m[tw % 3] if reverse else tw % 3
                        if 3 * f + m < 3 * ft + pos:
                            hs[m] = 2 * e
                            e += 1
                        else:
                            h = f_he[ft]
                            for _ in range(pos):
                                h = he_next[h]
                            hs[m] = h ^ 1
                    f_he[f] = hs[0]
                    face_patch[f] = p
                    for m in range(3):
                        h = hs[m]
                        c = 3 * tt + (rev_m[m] if reverse else m)
                        hc[c] = h
                        cc = rev_c[c] if reverse else c
                        a = i + di[cc]
                        b = j + dj[cc]
                        v = labels[base + a * R + b]
                        he_tail[h] = v
                        he_face[h] = f
                        he_next[h] = hs[(m + 1) % 3]
                        he_prev[h] = hs[(m + 2) % 3]
                        v_he[v] = h
                        uv[h, 0] = inv_r[a]
                        uv[h, 1] = inv_r[b]
                        if a == 0 or a == r or b == 0 or b == r:
                            n_out[v] += 1
                row_c1[j] = hc[1]
                prev_c4 = hc[4]
                j += 1
    # boundary halfedges: the twins of the corners without one (all listed in fix_twin)
    for k in range(nfix):
        if fix_twin[k] != -1:
            continue
        s = fix_slot[k]
        pos = rev_m[s % 3] if reverse else s % 3
        h = f_he[s // 3 - _rank(dropped, s // 3)]
        for _ in range(pos):
            h = he_next[h]
        bh = h ^ 1
        head = he_tail[he_next[h]]
        he_tail[bh] = head
        he_face[bh] = -1
        uv[bh, 0] = 0.0
        uv[bh, 1] = 0.0
        if he_face[v_he[head]] == -1:
            return 2, e
        v_he[head] = bh
        n_out[head] += 1
    for k in range(nfix):
        if fix_twin[k] != -1:
            continue
        s = fix_slot[k]
        pos = rev_m[s % 3] if reverse else s % 3
        h = f_he[s // 3 - _rank(dropped, s // 3)]
        for _ in range(pos):
            h = he_next[h]
        bh = h ^ 1
        nb = v_he[he_tail[h]]
        he_next[bh] = nb
        he_prev[nb] = bh
    # one fan per vertex. Only the vertices with a sample on a patch side need the test: any
    # other vertex belongs to one patch, unwelded; its faces are the grid triangles around
    # it minus dropped ones, whose two edges at the vertex were paired (grid_side_match) or
    # left as boundary (two boundary fans are refused above). Their outgoing halfedges were
    # counted above.
    for p in range(n_patches):
        for a in range(R):
            side = a == 0 or a == r
            b = 0
            while b < R:
                v = labels[p * g + a * R + b]
                b = b + 1 if side or b == r else r
                h0 = v_he[v]
                if h0 < 0 or n_out[v] < 0:
                    continue
                cnt = 0
                h = h0
                while True:
                    cnt += 1
                    h = he_next[h ^ 1]
                    if h == h0 or cnt > n_out[v]:
                        break
                if cnt != n_out[v]:
                    return 3, e
                n_out[v] = -1                     # checked
    return 0, e


@njit(cache=True)
def grid_side_corners(labels, n_patches, r, n_vertices, tri_ok):
    """Drop the degenerate slot triangles; list the kept corners of the side cells.

    Only the cells along the patch sides (i or j = 0 or r - 1) can hold a repeated label (the
    inner samples are unique), so only their triangles are tested; ``tri_ok`` (one flag per
    slot triangle, coming in all True) gets False for those with a repeated label.

    Returns
    -------
    K, tl, hl, key, arith : int64, int32, int32, int64, int64 arrays
        The kept side-cell slot corners, their tail and head labels, the key of their
        undirected edge, their arithmetic twin (-1 across a side).
    special : bool array
        The arithmetic twin is across a side or was dropped.
    arith_side : bool array
        The arithmetic twin is in a side cell.
    """
    R = r + 1
    g = R * R
    nc_patch = 6 * r * r
    di = np.array([0, 1, 1, 0, 1, 0])
    dj = np.array([0, 0, 1, 0, 1, 1])
    # cell offsets of the arithmetic twin of each slot corner
    ti = np.array([0, 1, 0, 0, 0, -1])
    tj = np.array([-1, 0, 0, 0, 1, 0])
    n_side = 4 * r - 4 if r > 1 else 1
    K = np.empty(n_patches * n_side * 6, np.int64)
    tl = np.empty(K.size, np.int32)
    hl = np.empty(K.size, np.int32)
    arith = np.empty(K.size, np.int64)
    arith_side = np.empty(K.size, np.bool_)
    nk = 0
    lab = np.empty(3, np.int64)
    for p in range(n_patches):
        for i in range(r):
            edge_row = i == 0 or i == r - 1
            j = 0
            while j < r:
                jj = j
                j = j + 1 if edge_row or j == r - 1 else r - 1
                for h in range(2):
                    for m in range(3):
                        c = 3 * h + m
                        lab[m] = labels[p * g + (i + di[c]) * R + jj + dj[c]]
                    s0 = p * nc_patch + 6 * (i * r + jj) + 3 * h
                    if lab[0] == lab[1] or lab[1] == lab[2] or lab[2] == lab[0]:
                        tri_ok[s0 // 3] = False
                        continue
                    for m in range(3):
                        c = 3 * h + m
                        K[nk] = s0 + m
                        tl[nk] = lab[m]
                        hl[nk] = lab[(m + 1) % 3]
                        tw = grid_slot_twin(r, c, i, jj)
                        arith[nk] = p * nc_patch + tw if tw >= 0 else -1
                        a = i + ti[c]
                        b = jj + tj[c]
                        arith_side[nk] = a == 0 or a == r - 1 or b == 0 or b == r - 1
                        nk += 1
    key = np.empty(nk, np.int64)
    special = np.empty(nk, np.bool_)
    for k in range(nk):
        key[k] = np.int64(min(tl[k], hl[k])) * n_vertices + max(tl[k], hl[k])
        special[k] = arith[k] < 0 or not tri_ok[arith[k] // 3]
    return K[:nk], tl[:nk], hl[:nk], key, arith[:nk], special, arith_side[:nk]


@njit(cache=True)
def grid_side_match(K, tl, hl, key, arith, special, arith_side):
    """Group the corners from :func:`grid_side_corners` by edge (``key``, through an
    open-addressing hash table).

    A corner alone is a boundary edge (special) or an edge towards the inner cells (its
    arithmetic twin is kept and outside the side cells); two corners are an edge used once in
    each direction, paired here when their arithmetic twins are not.

    Returns
    -------
    status : int
        0, or 1 when some edge is used by more than two faces, twice in one direction, or
        otherwise not as the arithmetic pairing says (the caller falls back to from_faces).
    fix_slot, fix_twin : int64 arrays
        Corners whose twin differs from the arithmetic one (in the order of ``K``), and that
        twin (-1: boundary).
    """
    nk = K.size
    cap = 16
    while cap < 2 * nk:
        cap *= 2
    table = np.full(cap, -1, np.int32)
    partner = np.full(nk, -1, np.int32)
    fix_slot = np.empty(nk, np.int64)
    fix_twin = np.empty(nk, np.int64)
    for k in range(nk):
        x = key[k] * 2654435761
        x = (x ^ (x >> 29)) & (cap - 1)
        while table[x] >= 0 and key[table[x]] != key[k]:
            x = (x + 1) & (cap - 1)
        o = table[x]
        if o < 0:
            table[x] = k
        elif partner[o] >= 0:
            return 1, fix_slot[:0], fix_twin[:0]          # a third corner on one edge
        else:
            partner[o] = k
            partner[k] = o
    nfix = 0
    for x in range(nk):
        y = partner[x]
        if y < 0:
            if special[x]:
                fix_slot[nfix] = K[x]
                fix_twin[nfix] = -1
                nfix += 1
            elif arith_side[x]:
                return 1, fix_slot[:0], fix_twin[:0]
        else:
            if tl[x] != hl[y] or special[x] != special[y]:
                return 1, fix_slot[:0], fix_twin[:0]
            if special[x]:
                fix_slot[nfix] = K[x]
                fix_twin[nfix] = K[y]
                nfix += 1
            elif arith[x] != K[y]:
                return 1, fix_slot[:0], fix_twin[:0]
    return 0, fix_slot[:nfix].copy(), fix_twin[:nfix].copy()


@njit(cache=True)
def cell_error(nets, bs, bt, s, out):
    """Largest distance, over the grid s x s of parameters, between each (sub-)patch
    ((K, m+1, n+1, 3) nets) and its two triangles (c00, c10, c11), (c00, c11, c01) at the same
    parameters: ``out`` (K,) float64. ``bs``, ``bt``: (len(s), m+1), (len(s), n+1) Bernstein
    matrices at the parameters s."""
    ns = s.size
    m1 = nets.shape[1]
    n1 = nets.shape[2]
    T = np.empty((ns, n1, 3))
    for k in range(nets.shape[0]):
        net = nets[k]
        for a in range(ns):                       # T = B(s) P
            for l in range(n1):
                for d in range(3):
                    acc = 0.0
                    for q in range(m1):
                        acc += bs[a, q] * net[q, l, d]
                    T[a, l, d] = acc
        worst = 0.0
        for a in range(ns):
            u = s[a]
            for b in range(ns):
                v = s[b]
                dd = 0.0
                for d in range(3):
                    x = 0.0
                    for l in range(n1):
                        x += T[a, l, d] * bt[b, l]
                    c00 = net[0, 0, d]
                    c10 = net[m1 - 1, 0, d]
                    c01 = net[0, n1 - 1, d]
                    c11 = net[m1 - 1, n1 - 1, d]
                    if v <= u:
                        y = c00 + u * (c10 - c00) + v * (c11 - c10)
                    else:
                        y = c00 + v * (c01 - c00) + u * (c11 - c01)
                    dd += (x - y) * (x - y)
                worst = max(worst, np.sqrt(dd))
        out[k] = worst
