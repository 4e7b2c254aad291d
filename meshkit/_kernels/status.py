"""Status codes of the kernels: plain ints, which numba reads as compile-time constants.

:class:`meshkit._kernels.Status` is the IntEnum built from these names, for the Python
wrappers (messages, ``Status(code).name``). Kernels import the ints from here.
"""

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

#: every code, in order: the members of the Status IntEnum
CODES = {name: value for name, value in list(globals().items())
         if name.isupper() and isinstance(value, int)}
