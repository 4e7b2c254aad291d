"""Numba kernels: pure functions over arrays. Never imported by users.

Importing this package does not import numba; each kernel module does, and the public wrappers
import kernel modules lazily so that ``import meshkit`` stays light.

Every kernel that can fail returns a :class:`Status` code and writes the offending element into a
small output array; the Python wrapper turns it into a typed exception.
"""

from enum import IntEnum

#: Options of hot kernels that allocate nothing (``@njit(**NOALLOC)``): cached, and with numba's
#: reference counting switched off. With it on, every inlined helper that receives arrays inside
#: a branch costs a few atomic increments and decrements per call; measured here on a
#: 328k-triangle mesh, that made a flip 3x slower (968 -> 308 ns) and a split 2.5x
#: (1250 -> 508 ns). Such kernels take their scratch arrays from the caller.
NOALLOC = {"cache": True, "_nrt": False}


class Status(IntEnum):
    OK = 0
    OUT_OF_CAPACITY = 1
    BAD_ELEMENT = 2          # index out of range or dead
    REFUSED = 3              # the operator's predicate is false
    # validation (the invariant of docs/conventions.md that is broken)
    NEXT_PREV_MISMATCH = 10
    NEXT_FACE_MISMATCH = 11
    NEXT_TAIL_MISMATCH = 12
    DANGLING_REFERENCE = 13
    VERTEX_HALFEDGE = 14
    BOUNDARY_VERTEX_HALFEDGE = 15
    FACE_HALFEDGE = 16
    SHORT_FACE = 17
    FACE_LOOP = 18
    COUNT_MISMATCH = 19
    NONMANIFOLD_VERTEX = 20
    DOUBLE_BOUNDARY_EDGE = 21
    SELF_LOOP_EDGE = 22
    MULTI_EDGE = 23
    ISOLATED_VERTEX_HAS_EDGES = 24


# Layout of the small int64 ``counts`` array every mutating kernel takes (slots used, then live).
V_SLOTS, E_SLOTS, F_SLOTS, V_LIVE, E_LIVE, F_LIVE = range(6)
