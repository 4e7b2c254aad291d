"""Indexed 8-ary min-heap over edges with in-place key updates.

Each node is one int64: (float32 bits of the key, rounded down to one significant binary digit)
<< 32 | edge. Keys are >= 0, whose float32 bit patterns order like the floats, so nodes compare as
integers (ties by edge index). The eight children of a node are one 64-byte cache line when the
caller aligns element 1 to a line (simplify._heap_array); ``hpos[e]`` is edge e's node (-1 if
absent) and ``hsize[0]`` the number of nodes.

Keys are the costs rounded down to 1 or 1.5 times a power of two, so collapses of nearly equal
cost come out in edge order, which follows the input's face order: consecutive collapses then
touch nearby memory instead of random places (see KEY_MASK).
"""

import numpy as np
from numba import njit

from . import NOALLOC

EDGE_BITS = 0xFFFFFFFF


# Bits of a float32 key that order the heap: sign, exponent and the leading mantissa bit, i.e.
# costs in [1, 1.5) and [1.5, 2) times a power of two tie, and ties pop in edge order. Edges
# are numbered along the input's faces, so the loop then sweeps through memory instead of
# jumping to a random place for every collapse: same-process A/B against exact float32 keys,
# 0.79-0.89x the time on 328k and 1.3M icospheres (clean and noisy); mean Hausdorff at 10% and
# 1% within +-6% on bunny, armadillo, nefertiti, spot, bun_zipper and a noisy sphere (better as
# often as worse), fandisk +13% at 10% (still 0.72x pymeshlab's) and -7% at 1%. No mantissa
# bit (power-of-two bins) was 0.65-0.85x but cost ~10% of mean Hausdorff; two bits ~0.95x.
KEY_MASK = np.uint32(0xFFC00000)


@njit(inline="always")
def node(e, key):
    """Heap node of edge e with key ``key`` (>= 0)."""
    return (np.int64(np.float32(key).view(np.uint32) & KEY_MASK) << 32) | e


@njit(inline="always")
def node_edge(v):
    """Edge of heap node v."""
    return v & EDGE_BITS


@njit(inline="always")
def sift_up(heap, hpos, i, v):
    while i > 0:
        p = (i - 1) >> 3
        pv = heap[p]
        if pv <= v:
            break
        heap[i] = pv
        hpos[pv & EDGE_BITS] = i
        i = p
    heap[i] = v
    hpos[v & EDGE_BITS] = i


@njit(inline="always")
def sift_down(heap, hpos, i, n, v):
    while True:
        c = 8 * i + 1
        if c >= n:
            break
        best = c
        m = heap[c]
        if c + 8 <= n:
            for j in range(c + 1, c + 8):
                t = heap[j]
                if t < m:
                    m = t
                    best = j
        else:
            for j in range(c + 1, n):
                t = heap[j]
                if t < m:
                    m = t
                    best = j
        if m >= v:
            break
        heap[i] = m
        hpos[m & EDGE_BITS] = i
        i = best
    heap[i] = v
    hpos[v & EDGE_BITS] = i


@njit(inline="always")
def heap_set(heap, hpos, hsize, e, key):
    """Insert edge e or change its key in place."""
    v = node(e, key)
    i = hpos[e]
    up = True
    if i < 0:
        i = hsize[0]
        hsize[0] = i + 1
    else:
        up = v < heap[i]
    if up:      # one inlined sift_up for both cases (compile time)
        sift_up(heap, hpos, i, v)
    else:
        sift_down(heap, hpos, i, hsize[0], v)


@njit(inline="always")
def heap_remove(heap, hpos, hsize, e):
    """Remove edge e if present."""
    i = hpos[e]
    if i < 0:
        return
    hpos[e] = -1
    n = hsize[0] - 1
    hsize[0] = n
    if i == n:
        return
    v = heap[n]
    if i > 0 and v < heap[(i - 1) >> 3]:
        sift_up(heap, hpos, i, v)
    else:
        sift_down(heap, hpos, i, n, v)


@njit(inline="always")
def heap_pop(heap, hpos, hsize, e):
    """Remove the top node, edge e (= node_edge(heap[0])): heap_remove(e) without its sift_up,
    which the top never needs (one inlined sift less, compile time)."""
    hpos[e] = -1
    n = hsize[0] - 1
    hsize[0] = n
    if n == 0:
        return
    sift_down(heap, hpos, 0, n, heap[n])


@njit(inline="always")
def heap_push(heap, hpos, hsize, e, key):
    """Insert edge e, which is not in the heap: heap_set(e, key) without its sift_down, which
    an insertion never needs."""
    i = hsize[0]
    hsize[0] = i + 1
    sift_up(heap, hpos, i, node(e, key))


@njit(inline="always")
def heap_update(heap, hpos, hsize, e, key, keep):
    """heap_set(e, key) if ``keep``, else heap_remove(e), with one inlined sift of each kind
    for both (compile time)."""
    i = hpos[e]
    if keep:
        v = node(e, key)
        up = True
        if i < 0:
            i = hsize[0]
            hsize[0] = i + 1
        else:
            up = v < heap[i]
    else:
        if i < 0:
            return
        hpos[e] = -1
        n = hsize[0] - 1
        hsize[0] = n
        if i == n:
            return
        v = heap[n]
        up = i > 0 and v < heap[(i - 1) >> 3]
    if up:
        sift_up(heap, hpos, i, v)
    else:
        sift_down(heap, hpos, i, hsize[0], v)


@njit(**NOALLOC)
def heapify(heap, hpos, hsize, keys, valid):
    """Build the heap from every edge e with ``valid[e]`` set, with key ``keys[e]`` (O(E))."""
    n = 0
    for e in range(keys.shape[0]):
        if valid[e]:
            heap[n] = node(e, keys[e])
            hpos[e] = n
            n += 1
        else:
            hpos[e] = -1
    hsize[0] = n
    for i in range((n - 2) // 8, -1, -1):
        sift_down(heap, hpos, i, n, heap[i])
