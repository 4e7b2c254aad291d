"""Exception types raised by meshkit.

Every error a user can trigger with bad input is one of these, raised at the API boundary with a
message that names the offending element (vertex, edge, face, file line); numba kernels report
problems through status codes and never raise themselves.
"""

__all__ = [
    "MeshkitError",
    "InvalidInputError",
    "TopologyError",
    "NonManifoldError",
    "MeshIOError",
]


class MeshkitError(Exception):
    """Base class of every meshkit error."""


class InvalidInputError(MeshkitError, ValueError):
    """An argument has the wrong shape, dtype, range or value."""


class TopologyError(MeshkitError):
    """The connectivity is broken, or an operation would break it."""


class NonManifoldError(TopologyError):
    """The input is not an oriented 2-manifold (with boundary).

    Attributes
    ----------
    edges : list of (int, int)
        Offending edges as vertex pairs (first few only).
    vertices : list of int
        Offending vertices (first few only).
    """

    def __init__(self, message, edges=(), vertices=()):
        super().__init__(message)
        self.edges = list(edges)
        self.vertices = list(vertices)


class MeshIOError(MeshkitError, OSError):
    """A mesh file cannot be read or written (malformed, unsupported, missing)."""
