"""Numba kernels: pure functions over arrays. Never imported by users.

Importing this package does not import numba; each kernel module does, and the public wrappers
import kernel modules lazily so that ``import meshkit`` stays light.

Every kernel that can fail returns a status code (an int of :mod:`.status`; :class:`Status` is
their IntEnum) and writes the offending element into a small output array; the Python wrapper
turns it into a typed exception.
"""

from enum import IntEnum

from . import status as _status
from .layout import E_LIVE, E_SLOTS, F_LIVE, F_SLOTS, V_LIVE, V_SLOTS  # noqa: F401 (re-exported)

#: Options of hot kernels that allocate nothing (``@njit(**NOALLOC)``): cached, and with numba's
#: reference counting switched off. With it on, every inlined helper that receives arrays inside
#: a branch costs a few atomic increments and decrements per call; measured here on a
#: 328k-triangle mesh, that made a flip 3x slower (968 -> 308 ns) and a split 2.5x
#: (1250 -> 508 ns). Such kernels take their scratch arrays from the caller.
NOALLOC = {"cache": True, "_nrt": False}


#: Kernel status codes as an IntEnum (kernels use the ints of :mod:`.status`).
Status = IntEnum("Status", _status.CODES)
