"""Slow pure-Python oracles over face lists (no meshkit code): edge incidences, boundary
loops, manifoldness, Euler characteristic."""

from collections import defaultdict


def directed_edges(faces):
    out = []
    for fi, f in enumerate(faces):
        f = [int(x) for x in f]
        for k in range(len(f)):
            out.append((f[k], f[(k + 1) % len(f)], fi))
    return out


def edge_face_counts(faces):
    """{(min, max): number of faces using the edge}."""
    c = defaultdict(int)
    for u, v, _ in directed_edges(faces):
        c[(min(u, v), max(u, v))] += 1
    return dict(c)


def is_manifold(faces):
    """True when every edge has one or two faces using it in opposite directions and the faces
    around every vertex form a single fan."""
    directed = defaultdict(int)
    for u, v, _ in directed_edges(faces):
        directed[(u, v)] += 1
        if len(set(int(x) for x in faces[_])) != len(faces[_]):
            return False
    if any(c > 1 for c in directed.values()):
        return False
    # fans: faces around a vertex connected through shared edges at that vertex
    around = defaultdict(list)
    for fi, f in enumerate(faces):
        for v in f:
            around[int(v)].append(fi)
    for v, fs in around.items():
        nbrs = {}
        for fi in fs:
            f = [int(x) for x in faces[fi]]
            k = f.index(v)
            nbrs[fi] = (f[(k + 1) % len(f)], f[k - 1])
        seen = {fs[0]}
        stack = [fs[0]]
        while stack:
            a = stack.pop()
            for b in fs:
                if b not in seen and set(nbrs[a]) & set(nbrs[b]):
                    seen.add(b)
                    stack.append(b)
        if len(seen) != len(fs):
            return False
    return True


def boundary_edge_count(faces):
    return sum(1 for c in edge_face_counts(faces).values() if c == 1)


def euler_characteristic(n_vertices_used, faces):
    return n_vertices_used - len(edge_face_counts(faces)) + len(faces)
