"""Edge priority queue of the collapse loop: one bucket per key, a bitset of edges in each.

An edge's key is its collapse cost (>= 0) rounded down to 1 or 1.5 times a power of two (the
float32 bits of KEY_MASK: exponent and the leading mantissa bit), ties in edge order. So the keys
take at most 512 values: the queue keeps one bucket per value and, in each, the set of its
edges as a hierarchical bitset (64-bit words; level 0 has one bit per edge, each level above one
bit per non-zero word of the level below, up to one word). The smallest entry is the first edge
of the first non-empty bucket. An update touches one word per level and stops at the first that
stays non-zero, usually after one or two: the upper levels are small and stay cached, where an
indexed heap sifts through several random cache lines and writes the position of every node it
moves (A/B on 327k-triangle icospheres, same decisions: 0.86-0.88x the loop's time noisy,
0.92-0.94x clean, against the indexed 8-ary heap this replaced).

Keys are rounded so that collapses of nearly equal cost come out in edge order, which follows
the input's face order: consecutive collapses then touch nearby memory instead of random places
(see KEY_MASK).

Arrays (a :class:`Queue`): ``words`` (uint64) holds bucket k's levels at ``k * stride +
lev[1 + l]`` and, after the 512 buckets, the 8 summary words (bit k: bucket k is non-empty)
and one word over those (bit i: summary word i is non-zero);
``ebin[e]`` is edge e's bucket (-1: absent); ``count[0]`` the number of entries; ``lev`` is
``[n_levels, offsets of levels 0.., stride]`` (:func:`layout`). Level 0 takes 8 bytes per 64 edges
in each of the 512 buckets (64 bytes per edge in all: 32 MB for 491k edges, 1 GB for 15M), but
untouched buckets cost virtual memory only (the words are zero pages until written).
"""

from collections import namedtuple

import numpy as np
from numba import njit
from numba.cpython.unsafe.numbers import trailing_zeros

from . import NOALLOC

# Bits of a float32 key (>= 0) that order the queue: exponent and the leading mantissa bit, i.e.
# costs in [1, 1.5) and [1.5, 2) times a power of two tie, and ties pop in edge order. Edges
# are numbered along the input's faces, so the loop then sweeps through memory instead of
# jumping to a random place for every collapse: same-process A/B against exact float32 keys,
# 0.79-0.89x the time on 328k and 1.3M icospheres (clean and noisy); mean Hausdorff at 10% and
# 1% within +-6% on bunny, armadillo, nefertiti, spot, bun_zipper and a noisy sphere (better as
# often as worse), fandisk +13% at 10% (still 0.72x pymeshlab's) and -7% at 1%. No mantissa
# bit (power-of-two bins) was 0.65-0.85x but cost ~10% of mean Hausdorff; two bits ~0.95x.
KEY_MASK = np.uint32(0x7FC00000)

N_BUCKETS = 512
_SUMMARY_WORDS = N_BUCKETS // 64

Queue = namedtuple("Queue", ["words", "ebin", "count", "lev"])


def layout(n_edges):
    """The ``lev`` array for ``n_edges`` edge slots: level sizes in words, halving by 64 until
    one word, as [n_levels, offset of level 0, offset of level 1, ..., stride]."""
    sizes = []
    n = max(int(n_edges), 1)
    while True:
        n = (n + 63) // 64
        sizes.append(n)
        if n == 1:
            break
    offsets = np.concatenate([[0], np.cumsum(sizes)])
    return np.concatenate([[len(sizes)], offsets]).astype(np.int64)


def allocate(n_edges):
    """An empty queue over ``n_edges`` edge slots."""
    lev = layout(n_edges)
    stride = int(lev[-1])
    words = np.zeros(N_BUCKETS * stride + _SUMMARY_WORDS + 1, np.uint64)
    return Queue(words, np.full(max(int(n_edges), 1), -1, np.int16), np.zeros(1, np.int64), lev)


@njit(inline="always")
def bucket(key):
    """Bucket of a key >= 0 (the loop's costs are; a negative key counts as its magnitude):
    its exponent and leading mantissa bit, which order as the keys do (NaN last)."""
    return np.int64((np.float32(key).view(np.uint32) & KEY_MASK) >> np.uint32(22))


@njit(inline="always")
def _insert(q, e, b):
    words = q.words
    lev = q.lev
    base = b * lev[lev[0] + 1]
    idx = np.int64(e)
    for level in range(lev[0]):
        p = base + lev[1 + level] + (idx >> 6)
        old = words[p]
        words[p] = old | (np.uint64(1) << np.uint64(idx & 63))
        if old != 0:
            return
        idx >>= 6
    s = N_BUCKETS * lev[lev[0] + 1]
    words[s + (b >> 6)] |= np.uint64(1) << np.uint64(b & 63)
    words[s + _SUMMARY_WORDS] |= np.uint64(1) << np.uint64(b >> 6)


@njit(inline="always")
def _erase(q, e, b):
    words = q.words
    lev = q.lev
    base = b * lev[lev[0] + 1]
    idx = np.int64(e)
    for level in range(lev[0]):
        p = base + lev[1 + level] + (idx >> 6)
        w = words[p] & ~(np.uint64(1) << np.uint64(idx & 63))
        words[p] = w
        if w != 0:
            return
        idx >>= 6
    s = N_BUCKETS * lev[lev[0] + 1]
    w = words[s + (b >> 6)] & ~(np.uint64(1) << np.uint64(b & 63))
    words[s + (b >> 6)] = w
    if w == 0:
        words[s + _SUMMARY_WORDS] &= ~(np.uint64(1) << np.uint64(b >> 6))


@njit(inline="always")
def top(q):
    """The edge with the smallest key, -1 if the queue is empty."""
    if q.count[0] == 0:
        return np.int64(-1)
    words = q.words
    lev = q.lev
    stride = lev[lev[0] + 1]
    s = N_BUCKETS * stride
    i = np.int64(trailing_zeros(words[s + _SUMMARY_WORDS]))
    b = i * 64 + np.int64(trailing_zeros(words[s + i]))
    base = b * stride
    idx = np.int64(0)
    for level in range(lev[0] - 1, -1, -1):
        w = words[base + lev[1 + level] + idx]
        idx = idx * 64 + np.int64(trailing_zeros(w))
    return idx


@njit(inline="always")
def leaf_word(q, e):
    """Index in ``q.words`` of edge e's level-0 word in its bucket (for prefetching; e must be
    in the queue)."""
    return np.int64(q.ebin[e]) * q.lev[q.lev[0] + 1] + (np.int64(e) >> 6)


@njit(inline="always")
def queue_set(q, e, key):
    """Insert edge e or change its key."""
    b = bucket(key)
    old = np.int64(q.ebin[e])
    if old == b:
        return
    if old >= 0:
        _erase(q, e, old)
    else:
        q.count[0] += 1
    _insert(q, e, b)
    q.ebin[e] = b


@njit(inline="always")
def queue_remove(q, e):
    """Remove edge e if present."""
    old = np.int64(q.ebin[e])
    if old < 0:
        return
    _erase(q, e, old)
    q.ebin[e] = -1
    q.count[0] -= 1


@njit(inline="always")
def queue_update(q, e, key, keep):
    """queue_set(e, key) if ``keep``, else queue_remove(e)."""
    if keep:
        queue_set(q, e, key)
    else:
        queue_remove(q, e)


@njit(**NOALLOC)
def fill(q, keys, valid):
    """Insert every edge e with ``valid[e]`` set, with key ``keys[e]``, into the empty queue q
    (O(E))."""
    n = 0
    for e in range(keys.shape[0]):
        if valid[e]:
            b = bucket(keys[e])
            _insert(q, e, b)
            q.ebin[e] = b
            n += 1
        else:
            q.ebin[e] = -1
    q.count[0] = n

