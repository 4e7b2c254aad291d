"""Local operators on the half-edge arrays: edge flip, split and collapse, each with its
predicate. These are the one implementation of each operator: the public Mesh methods wrap them
and the bulk algorithms (simplification, remeshing) call them in their loops.

Arguments: the connectivity record ``conn`` (:class:`.layout.Conn`: he_next, he_prev, he_tail,
he_face, v_he, f_he, v_dead, e_dead, f_dead, counts), then the element and outputs. Arrays are
full-capacity buffers; new elements are appended at ``counts[*_SLOTS]``; a kernel that needs
room it does not have returns OUT_OF_CAPACITY without changing anything.

The compiled entry points are ``NOALLOC`` kernels (see meshkit._kernels): they allocate
nothing and take scratch arrays from the caller.
"""

from numba import njit

from . import NOALLOC
from .layout import E_LIVE, E_SLOTS, F_LIVE, F_SLOTS, V_LIVE, V_SLOTS
from .status import BAD_ELEMENT, OK, OUT_OF_CAPACITY, REFUSED


# ---------------------------------------------------------------------------------------------
# small helpers
# ---------------------------------------------------------------------------------------------

@njit(inline="always")
def _valence_at_least(he_next, v_he, v, k):
    """valence(v) >= k, stopping after k steps."""
    h0 = v_he[v]
    if h0 < 0:
        return k <= 0
    n = 0
    h = h0
    while True:
        n += 1
        if n >= k:
            return True
        h = he_next[h ^ 1]
        if h == h0:
            return False


# ---------------------------------------------------------------------------------------------
# flip
# ---------------------------------------------------------------------------------------------

@njit(inline="always")
def _rotation_at_least(he_next, h0, k):
    """At least k outgoing halfedges around tail(h0), stopping after k steps."""
    n = 0
    h = h0
    while True:
        n += 1
        if n >= k:
            return True
        h = he_next[h ^ 1]
        if h == h0:
            return False


@njit(inline="always")
def _can_flip_edge(conn, e):
    """True if edge e lies between two triangles, its flipped edge does not exist yet, and
    neither endpoint would drop below valence 3 (interior) / 2 (boundary)."""
    he_next = conn.he_next
    he_prev = conn.he_prev
    he_tail = conn.he_tail
    he_face = conn.he_face
    v_he = conn.v_he
    e_dead = conn.e_dead
    counts = conn.counts
    if not (0 <= e < counts[E_SLOTS] and not e_dead[e]):
        return False
    h = 2 * e
    t = h + 1
    if he_face[h] < 0 or he_face[t] < 0:
        return False
    hp = he_prev[h]
    tp = he_prev[t]
    if he_next[he_next[h]] != hp or he_next[he_next[t]] != tp:
        return False
    c = he_tail[hp]
    d = he_tail[tp]
    if c == d:
        return False
    # does c-d exist? rotate around c starting from the known c -> a
    g = hp
    while True:
        if he_tail[g ^ 1] == d:
            return False
        g = he_next[g ^ 1]
        if g == hp:
            break
    a = he_tail[h]
    b = he_tail[t]
    min_a = 2 if (v_he[a] >= 0 and he_face[v_he[a]] < 0) else 3
    min_b = 2 if (v_he[b] >= 0 and he_face[v_he[b]] < 0) else 3
    return _rotation_at_least(he_next, h, min_a + 1) and _rotation_at_least(he_next, t, min_b + 1)


@njit(inline="always")
def _flip_edge(conn, e):
    """Flip edge e (a-b between triangles a b c and b a d) into c-d, in place.

    Afterwards halfedge 2e runs d -> c in the face of the old 2e (d c a) and 2e+1 runs c -> d
    in the other (c d b). Returns REFUSED (and changes nothing) unless can_flip_edge.
    """
    he_next = conn.he_next
    he_prev = conn.he_prev
    he_tail = conn.he_tail
    he_face = conn.he_face
    v_he = conn.v_he
    f_he = conn.f_he
    if not _can_flip_edge(conn, e):
        return REFUSED
    h = 2 * e
    t = h + 1
    hn = he_next[h]      # b -> c
    hp = he_prev[h]      # c -> a
    tn = he_next[t]      # a -> d
    tp = he_prev[t]      # d -> b
    a = he_tail[h]
    b = he_tail[t]
    fa = he_face[h]
    fb = he_face[t]
    he_tail[h] = he_tail[tp]     # d
    he_tail[t] = he_tail[hp]     # c
    he_next[h] = hp
    he_prev[hp] = h
    he_next[hp] = tn
    he_prev[tn] = hp
    he_next[tn] = h
    he_prev[h] = tn
    he_next[t] = tp
    he_prev[tp] = t
    he_next[tp] = hn
    he_prev[hn] = tp
    he_next[hn] = t
    he_prev[t] = hn
    he_face[tn] = fa
    he_face[hn] = fb
    f_he[fa] = h
    f_he[fb] = t
    if v_he[a] == h:
        v_he[a] = tn
    if v_he[b] == t:
        v_he[b] = hn
    return OK


# ---------------------------------------------------------------------------------------------
# split
# ---------------------------------------------------------------------------------------------

@njit(inline="always")
def _can_split_edge(conn, e):
    """True for every live edge except the middle edge of a two-triangle pillow (both sides
    triangles with the same opposite vertex, where the two new edges would coincide)."""
    he_next = conn.he_next
    he_prev = conn.he_prev
    he_tail = conn.he_tail
    he_face = conn.he_face
    e_dead = conn.e_dead
    counts = conn.counts
    if not (0 <= e < counts[E_SLOTS] and not e_dead[e]):
        return False
    h = 2 * e
    t = h + 1
    if he_face[h] >= 0 and he_face[t] >= 0 and he_next[he_next[he_next[h]]] == h and \
            he_next[he_next[he_next[t]]] == t and he_tail[he_prev[h]] == he_tail[he_prev[t]]:
        return False
    return True


@njit(inline="always")
def _split_edge(conn, e, out):
    """Insert a new vertex m on edge e = (a, b), in place; triangles on either side are cut in
    two by an edge to their opposite vertex, larger polygons just gain the vertex.

    Halfedge 2e keeps running a -> m and 2e+1 becomes m -> a; the new edge (m, b) is
    halfedges 2e' (m -> b, same side as 2e) and 2e'+1 (b -> m).
    out = [m, e', new edge on 2e's side, new edge on 2e+1's side, new face on 2e's side,
    new face on 2e+1's side] (-1 where nothing was made). Positions are the caller's job.
    """
    he_next = conn.he_next
    he_prev = conn.he_prev
    he_tail = conn.he_tail
    he_face = conn.he_face
    v_he = conn.v_he
    f_he = conn.f_he
    v_dead = conn.v_dead
    e_dead = conn.e_dead
    f_dead = conn.f_dead
    counts = conn.counts
    for k in range(6):
        out[k] = -1
    if not (0 <= e < counts[E_SLOTS] and not e_dead[e]):
        return BAD_ELEMENT
    if not _can_split_edge(conn, e):
        return REFUSED
    h = 2 * e
    t = h + 1
    f1 = he_face[h]
    f2 = he_face[t]
    tri1 = f1 >= 0 and he_next[he_next[h]] == he_prev[h]
    tri2 = f2 >= 0 and he_next[he_next[t]] == he_prev[t]
    need_e = 1 + (1 if tri1 else 0) + (1 if tri2 else 0)
    need_f = (1 if tri1 else 0) + (1 if tri2 else 0)
    if (counts[V_SLOTS] + 1 > v_dead.size or counts[E_SLOTS] + need_e > e_dead.size
            or counts[F_SLOTS] + need_f > f_dead.size):
        return OUT_OF_CAPACITY
    a = he_tail[h]
    b = he_tail[t]
    hn = he_next[h]
    hp = he_prev[h]
    tn = he_next[t]
    tp = he_prev[t]
    m = counts[V_SLOTS]
    counts[V_SLOTS] += 1
    counts[V_LIVE] += 1
    v_dead[m] = False
    e1 = counts[E_SLOTS]
    counts[E_SLOTS] += 1
    counts[E_LIVE] += 1
    e_dead[e1] = False
    h1 = 2 * e1          # m -> b
    t1 = h1 + 1          # b -> m
    # the a-m / m-b chain on both sides
    he_tail[t] = m
    he_tail[h1] = m
    he_tail[t1] = b
    he_face[h1] = f1
    he_face[t1] = f2
    he_next[h] = h1
    he_prev[h1] = h
    he_next[h1] = hn
    he_prev[hn] = h1
    he_next[tp] = t1
    he_prev[t1] = tp
    he_next[t1] = t
    he_prev[t] = t1
    if v_he[b] == t:
        v_he[b] = t1
    # m points at a boundary halfedge if it is on the boundary
    if f1 < 0:
        v_he[m] = h1
    else:
        v_he[m] = t
    out[0] = m
    out[1] = e1
    if tri1:
        # quad a m b c -> (a m c) keeps f1, (m b c) is new
        c = he_tail[hp]
        e2 = counts[E_SLOTS]
        counts[E_SLOTS] += 1
        counts[E_LIVE] += 1
        e_dead[e2] = False
        q = 2 * e2           # c -> m
        qt = q + 1           # m -> c
        g = counts[F_SLOTS]
        counts[F_SLOTS] += 1
        counts[F_LIVE] += 1
        f_dead[g] = False
        he_tail[q] = c
        he_tail[qt] = m
        he_next[h] = qt
        he_prev[qt] = h
        he_next[qt] = hp
        he_prev[hp] = qt
        he_next[hp] = h
        he_prev[h] = hp
        he_face[qt] = f1
        he_next[h1] = hn
        he_prev[hn] = h1
        he_next[hn] = q
        he_prev[q] = hn
        he_next[q] = h1
        he_prev[h1] = q
        he_face[h1] = g
        he_face[hn] = g
        he_face[q] = g
        f_he[f1] = h
        f_he[g] = h1
        out[2] = e2
        out[4] = g
    elif f1 >= 0:
        f_he[f1] = h
    if tri2:
        # quad b m a d -> (m a d) keeps f2, (b m d) is new
        d = he_tail[tp]
        e3 = counts[E_SLOTS]
        counts[E_SLOTS] += 1
        counts[E_LIVE] += 1
        e_dead[e3] = False
        r = 2 * e3           # d -> m
        rt = r + 1           # m -> d
        g2 = counts[F_SLOTS]
        counts[F_SLOTS] += 1
        counts[F_LIVE] += 1
        f_dead[g2] = False
        he_tail[r] = d
        he_tail[rt] = m
        he_next[t] = tn
        he_prev[tn] = t
        he_next[tn] = r
        he_prev[r] = tn
        he_next[r] = t
        he_prev[t] = r
        he_face[r] = f2
        he_next[t1] = rt
        he_prev[rt] = t1
        he_next[rt] = tp
        he_prev[tp] = rt
        he_next[tp] = t1
        he_prev[t1] = tp
        he_face[t1] = g2
        he_face[rt] = g2
        he_face[tp] = g2
        f_he[f2] = t
        f_he[g2] = t1
        out[3] = e3
        out[5] = g2
    elif f2 >= 0:
        f_he[f2] = t
    return OK


# ---------------------------------------------------------------------------------------------
# collapse
# ---------------------------------------------------------------------------------------------

@njit(inline="always")
def _can_collapse_edge(conn, h):
    """True if moving tail(h) into tip(h) keeps the mesh a simple manifold.

    Checks (Dey et al. 1999 link condition and boundary rules): the two endpoints share no
    neighbour other than the third vertex of a triangle on either side of the edge; no face
    other than those two contains both endpoints; the edge between two boundary vertices must
    itself be a boundary edge; no triangle with both other edges on the boundary is removed
    (that would leave an edge with no face); the two triangles are not the last two faces of a
    tetrahedron-like pocket (triangles a c d and b c d both existing) nor a two-triangle pillow.
    """
    he_next = conn.he_next
    he_prev = conn.he_prev
    he_tail = conn.he_tail
    he_face = conn.he_face
    v_he = conn.v_he
    e_dead = conn.e_dead
    counts = conn.counts
    if h < 0 or h >= 2 * counts[E_SLOTS] or e_dead[h >> 1]:
        return False
    t = h ^ 1
    a = he_tail[h]
    b = he_tail[t]
    f1 = he_face[h]
    f2 = he_face[t]
    tri1 = f1 >= 0 and he_next[he_next[h]] == he_prev[h]
    tri2 = f2 >= 0 and he_next[he_next[t]] == he_prev[t]
    c = he_tail[he_prev[h]] if tri1 else -1
    d = he_tail[he_prev[t]] if tri2 else -1
    if c >= 0 and c == d:
        return False  # the two triangles of a pillow: nothing would be left
    # boundary rule
    if f1 >= 0 and f2 >= 0 and (v_he[a] >= 0 and he_face[v_he[a]] < 0) and \
            (v_he[b] >= 0 and he_face[v_he[b]] < 0):
        return False
    # a triangle whose other two edges are both boundary would vanish into a dangling edge
    if tri1 and he_face[he_next[h] ^ 1] < 0 and he_face[he_prev[h] ^ 1] < 0:
        return False
    if tri2 and he_face[he_next[t] ^ 1] < 0 and he_face[he_prev[t] ^ 1] < 0:
        return False
    # link condition on vertices: no neighbour of a other than b, c, d is a neighbour of b.
    # The inner rotation around b re-reads the same few cache lines, so this stays cheap.
    ga0 = h
    gb0 = t
    ga = ga0
    val_a = 0
    while True:
        val_a += 1
        w = he_tail[ga ^ 1]
        if w != b and w != c and w != d:
            gb = gb0
            while True:
                if he_tail[gb ^ 1] == w:
                    return False
                gb = he_next[gb ^ 1]
                if gb == gb0:
                    break
        # a face other than the edge's two that contains both a and b (only a polygon can)
        f = he_face[ga]
        if f >= 0 and f != f1 and f != f2 and he_next[he_next[he_next[ga]]] != ga:
            k = he_next[ga]
            while k != ga:
                if he_tail[k] == b:
                    return False
                k = he_next[k]
        ga = he_next[ga ^ 1]
        if ga == ga0:
            break
    # link condition on edges: the only possible edge of both links is c-d, present exactly
    # when triangles a c d and b c d exist, i.e. a and b are interior vertices of valence 3
    # (c and d are then consecutive around both): the last two faces of a tetrahedron
    if c >= 0 and d >= 0 and val_a == 3 and not (v_he[a] >= 0 and he_face[v_he[a]] < 0) and \
            not (v_he[b] >= 0 and he_face[v_he[b]] < 0) and not _valence_at_least(
                he_next, v_he, b, 4):
        return False
    return True


@njit(inline="always")
def _merge_into(he_next, he_prev, he_face, f_he, keep, outer):
    """The kept inner halfedge of a removed triangle takes the place of ``outer`` (the twin of
    the dropped inner halfedge) in its face or boundary loop."""
    pn = he_prev[outer]
    nn = he_next[outer]
    of = he_face[outer]
    he_next[pn] = keep
    he_prev[keep] = pn
    he_next[keep] = nn
    he_prev[nn] = keep
    he_face[keep] = of
    if of >= 0 and f_he[of] == outer:
        f_he[of] = keep


@njit(inline="always")
def _collapse_edge(conn, h, out):
    """Collapse halfedge h = a -> b: vertex a moves into b and disappears, in place.

    A triangle on either side is removed and its two other edges merge, keeping the edge at b
    (next(h) on h's side, prev(twin h) on the other); a larger polygon loses corner a; a
    boundary loop loses the edge. out = [b, merged-away edge on h's side, on the twin's side,
    removed face on h's side, on the twin's side] (-1 where none). Positions are the caller's.
    Returns REFUSED (and changes nothing) unless can_collapse_edge.
    """
    if not _can_collapse_edge(conn, h):
        for k in range(5):
            out[k] = -1
        return REFUSED
    return collapse_edge_unchecked(conn, h, out)


@njit(inline="always")
def collapse_edge_unchecked(conn, h, out):
    """:func:`_collapse_edge` for a caller that has already checked
    :func:`_can_collapse_edge` (the bulk kernels check first, then geometry, then collapse)."""
    he_next = conn.he_next
    he_prev = conn.he_prev
    he_tail = conn.he_tail
    he_face = conn.he_face
    v_he = conn.v_he
    f_he = conn.f_he
    v_dead = conn.v_dead
    e_dead = conn.e_dead
    f_dead = conn.f_dead
    counts = conn.counts
    for k in range(5):
        out[k] = -1
    t = h ^ 1
    a = he_tail[h]
    b = he_tail[t]
    f1 = he_face[h]
    f2 = he_face[t]
    hn = he_next[h]
    hp = he_prev[h]
    tn = he_next[t]
    tp = he_prev[t]
    tri1 = f1 >= 0 and he_next[hn] == hp
    tri2 = f2 >= 0 and he_next[tn] == tp
    va = v_he[a]
    a_boundary = he_face[va] < 0
    # every halfedge leaving a will leave b
    g = va
    while True:
        he_tail[g] = b
        g = he_next[g ^ 1]
        if g == va:
            break
    if tri1:
        # triangle a b c goes; edge c-a merges into b-c: hn takes the place of a -> c
        c = he_tail[hp]
        _merge_into(he_next, he_prev, he_face, f_he, hn, hp ^ 1)
        if v_he[c] == hp:
            v_he[c] = hn ^ 1
        e_dead[hp >> 1] = True
        f_dead[f1] = True
        counts[E_LIVE] -= 1
        counts[F_LIVE] -= 1
        out[1] = hp >> 1
        out[3] = f1
    else:
        he_next[hp] = hn
        he_prev[hn] = hp
        if f1 >= 0 and f_he[f1] == h:
            f_he[f1] = hn
    if tri2:
        # triangle b a d goes; edge a-d merges into d-b: tp takes the place of d -> a
        d = he_tail[tp]
        _merge_into(he_next, he_prev, he_face, f_he, tp, tn ^ 1)
        if v_he[d] == (tn ^ 1):
            v_he[d] = tp
        e_dead[tn >> 1] = True
        f_dead[f2] = True
        counts[E_LIVE] -= 1
        counts[F_LIVE] -= 1
        out[2] = tn >> 1
        out[4] = f2
    else:
        # read the neighbours again: removing h's triangle may have relinked them
        p2 = he_prev[t]
        n2 = he_next[t]
        he_next[p2] = n2
        he_prev[n2] = p2
        if f2 >= 0 and f_he[f2] == t:
            f_he[f2] = he_next[t]
    # b's outgoing halfedge: a's boundary halfedge if a was on the boundary (b inherits it),
    # else any live one if it pointed at the dying twin
    if a_boundary and va != h:
        v_he[b] = hn if (tri1 and va == (hp ^ 1)) else va
    elif v_he[b] == t:
        v_he[b] = hn  # live in every case: kept edge, shrunk polygon or boundary loop
    e_dead[h >> 1] = True
    counts[E_LIVE] -= 1
    v_dead[a] = True
    v_he[a] = -1
    counts[V_LIVE] -= 1
    out[0] = b
    return OK


# ---------------------------------------------------------------------------------------------
# public kernels (cached, called from Python one operation at a time, and from the remeshing
# passes). Each compiles its implementation's body directly (``njit(...)(impl.py_func)``)
# rather than inlining it into a one-line wrapper: an inlined copy costs numba a copy and
# re-run of the callee's IR passes, a third of the compile. The bulk loops of simplification
# inline the implementations above instead, so the operator is compiled into their loops.
# ---------------------------------------------------------------------------------------------

#: See :func:`_can_flip_edge`.
can_flip_edge = njit(**NOALLOC)(_can_flip_edge.py_func)

#: See :func:`_flip_edge`.
flip_edge = njit(**NOALLOC)(_flip_edge.py_func)

#: See :func:`_can_split_edge`.
can_split_edge = njit(**NOALLOC)(_can_split_edge.py_func)

#: See :func:`_split_edge`.
split_edge = njit(**NOALLOC)(_split_edge.py_func)

#: See :func:`_can_collapse_edge`.
can_collapse_edge = njit(**NOALLOC)(_can_collapse_edge.py_func)

# the collapse itself, compiled once for :func:`collapse_edge`
_collapse_unchecked = njit(**NOALLOC)(collapse_edge_unchecked.py_func)


@njit(**NOALLOC)
def collapse_edge(conn, h, out):
    """See :func:`_collapse_edge` (the check and the collapse are separately compiled
    kernels, each compiled once)."""
    if not can_collapse_edge(conn, h):
        for k in range(5):
            out[k] = -1
        return REFUSED
    return _collapse_unchecked(conn, h, out)


# ---------------------------------------------------------------------------------------------
# batch drivers (benchmarks, bulk edits): apply an operator to a list of elements where allowed
# ---------------------------------------------------------------------------------------------

@njit(**NOALLOC)
def flip_edges(conn, edges):
    """Flip every edge of ``edges`` that can be flipped when its turn comes; return how many."""
    n = 0
    for e in edges:
        if _flip_edge(conn, e) == OK:
            n += 1
    return n


@njit(**NOALLOC)
def split_edges(conn, positions, edges, out):
    """Split every listed edge at its midpoint (new vertex positions written); stops at
    OUT_OF_CAPACITY. ``out``: (6,) int64 scratch. Returns how many were split."""
    he_tail = conn.he_tail
    n = 0
    for e in edges:
        a = he_tail[2 * e]
        b = he_tail[2 * e + 1]
        s = _split_edge(conn, e, out)
        if s == OUT_OF_CAPACITY:
            break
        if s == OK:
            m = out[0]
            for k in range(3):
                positions[m, k] = 0.5 * (positions[a, k] + positions[b, k])
            n += 1
    return n


@njit(**NOALLOC)
def collapse_halfedges(conn, halfedges, out):
    """Collapse every listed (live) halfedge that passes can_collapse_edge when its turn comes;
    ``out``: (5,) int64 scratch. Returns how many."""
    e_dead = conn.e_dead
    n = 0
    for h in halfedges:
        if e_dead[h >> 1]:
            continue
        if _collapse_edge(conn, h, out) == OK:
            n += 1
    return n


@njit(inline="always")
def _new_halfedge(emap, h):
    return 2 * emap[h >> 1] + (h & 1)


@njit(**NOALLOC)
def compact_connectivity(conn, vmap, emap, fmap, out):
    """Connectivity without tombstones, in one pass per element kind: the survivors keep their
    order (``vmap``/``emap``/``fmap``: old -> new index, -1 removed, as Mesh.compact makes
    them) and every reference is renumbered. ``out`` = (he_next, he_prev, he_tail, he_face,
    v_he, f_he) of the result, sized to the live counts. ``conn``'s dead flags are sliced to
    the slots in use."""
    he_next = conn.he_next
    he_prev = conn.he_prev
    he_tail = conn.he_tail
    he_face = conn.he_face
    v_he = conn.v_he
    f_he = conn.f_he
    v_dead = conn.v_dead
    e_dead = conn.e_dead
    f_dead = conn.f_dead
    o_next, o_prev, o_tail, o_face, o_v_he, o_f_he = out
    for e in range(e_dead.size):
        if e_dead[e]:
            continue
        for s in range(2):
            h = 2 * e + s
            j = 2 * emap[e] + s
            o_next[j] = _new_halfedge(emap, he_next[h])
            o_prev[j] = _new_halfedge(emap, he_prev[h])
            o_tail[j] = vmap[he_tail[h]]
            f = he_face[h]
            o_face[j] = fmap[f] if f >= 0 else -1
    for v in range(v_dead.size):
        if not v_dead[v]:
            g = v_he[v]
            o_v_he[vmap[v]] = _new_halfedge(emap, g) if g >= 0 else -1
    for f in range(f_dead.size):
        if not f_dead[f]:
            o_f_he[fmap[f]] = _new_halfedge(emap, f_he[f])


@njit(**NOALLOC)
def live_map(dead, out):
    """out[i] = rank of element i among the live ones (-1 if dead); returns the live count."""
    n = 0
    for i in range(dead.size):
        if dead[i]:
            out[i] = -1
        else:
            out[i] = n
            n += 1
    return n


@njit(**NOALLOC)
def halfedge_map(emap, out):
    """Old -> new halfedge index from the edge map (halfedges 2e, 2e + 1 follow edge e)."""
    for e in range(emap.size):
        k = emap[e]
        out[2 * e] = 2 * k if k >= 0 else -1
        out[2 * e + 1] = 2 * k + 1 if k >= 0 else -1
