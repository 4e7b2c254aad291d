"""Layout of the small arrays every mutating kernel shares (no numba import here).

``counts`` is a (6,) int64 array: slots used per element kind, then live elements.
"""

# slots of the ``counts`` array
V_SLOTS, E_SLOTS, F_SLOTS, V_LIVE, E_LIVE, F_LIVE = range(6)
