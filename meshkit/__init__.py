"""meshkit: half-edge geometry processing.

The public API (see docs/ and DESIGN): :class:`Mesh`, :func:`read` / :func:`write`, and the
algorithm families (subdivision, simplification, remeshing). Heavy dependencies (numba kernels,
pyvista, pymeshlab, igl, trimesh) are imported lazily where used.
"""

from .errors import (InvalidInputError, MeshIOError, MeshkitError, NonManifoldError,
                     TopologyError)
from .mesh import AttributeTable, Mesh, Topology
from . import crossval, geometry, shapes, viz
from .io import read, write
from .subdivision import subdivide
from .simplify import simplify
from .remesh import remesh
from . import bezier
from .bezier import (BezierCurve, BezierSpline, BezierSurface, catmull_rom, hermite, read_bpt,
                     tessellate)

__version__ = "0.1.0"

__all__ = [
    "Mesh", "AttributeTable", "Topology",
    "read", "write", "subdivide", "simplify", "remesh",
    "crossval", "geometry", "shapes", "viz",
    "bezier", "tessellate", "read_bpt", "BezierCurve", "BezierSpline", "BezierSurface", "hermite",
    "catmull_rom",
    "MeshkitError", "InvalidInputError", "TopologyError", "NonManifoldError", "MeshIOError",
]
