"""Layout of the small arrays every mutating kernel shares (no numba import here).

``counts`` is a (6,) int64 array: slots used per element kind, then live elements.
"""

from collections import namedtuple

# slots of the ``counts`` array
V_SLOTS, E_SLOTS, F_SLOTS, V_LIVE, E_LIVE, F_LIVE = range(6)

#: The connectivity record every topology-aware kernel takes as its first argument: the
#: half-edge arrays at full capacity (``Mesh._conn()`` makes it). A namedtuple of arrays is a
#: numba record type; the class lives at module level so that cached kernels find it again.
Conn = namedtuple("Conn", ["he_next", "he_prev", "he_tail", "he_face", "v_he", "f_he",
                           "v_dead", "e_dead", "f_dead", "counts"])
