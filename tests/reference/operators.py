"""Slow pure-Python reference operators on face lists (tuples of vertex ids): what flipping,
splitting and collapsing an edge does to the set of faces. No meshkit code."""


def _rot(f):
    f = list(f)
    k = f.index(min(f))
    return tuple(f[k:] + f[:k])


def _with_edge(faces, a, b):
    """Index of the face using the directed edge a -> b, or None."""
    for i, f in enumerate(faces):
        for k in range(len(f)):
            if f[k] == a and f[(k + 1) % len(f)] == b:
                return i
    return None


def flip(faces, a, b):
    faces = [tuple(f) for f in faces]
    i, j = _with_edge(faces, a, b), _with_edge(faces, b, a)
    f1, f2 = faces[i], faces[j]
    c = [v for v in f1 if v not in (a, b)][0]
    d = [v for v in f2 if v not in (a, b)][0]
    out = [f for k, f in enumerate(faces) if k not in (i, j)]
    return {_rot(f) for f in out} | {_rot((a, d, c)), _rot((b, c, d))}


def split(faces, a, b, m):
    out = []
    for f in faces:
        f = list(f)
        n = len(f)
        done = False
        for k in range(n):
            u, v = f[k], f[(k + 1) % n]
            if {u, v} == {a, b}:
                g = f[:k + 1] + [m] + f[k + 1:]
                if n == 3:
                    # cut the new quad u m v w by the edge m - w
                    w = [x for x in f if x not in (a, b)][0]
                    out += [(u, m, w), (m, v, w)]
                else:
                    out.append(tuple(g))
                done = True
                break
        if not done:
            out.append(tuple(f))
    return {_rot(f) for f in out}


def collapse(faces, a, b):
    """Vertex a merges into b; faces that become degenerate disappear."""
    out = []
    for f in faces:
        g = [b if v == a else v for v in f]
        # drop the duplicated consecutive vertex of a polygon that had edge a-b
        h = [g[k] for k in range(len(g)) if g[k] != g[k - 1]]
        if len(h) >= 3 and len(set(h)) == len(h):
            out.append(tuple(h))
    return {_rot(f) for f in out}
