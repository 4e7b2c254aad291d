"""meshkit: half-edge geometry processing.

The public API (see docs/ and DESIGN): :class:`Mesh`, :func:`read` / :func:`write`, and the
algorithm families (subdivision, simplification, remeshing). Heavy dependencies (numba kernels,
pyvista, pymeshlab, igl, trimesh) are imported lazily where used.
"""

from .errors import (InvalidInputError, MeshIOError, MeshkitError, NonManifoldError,
                     TopologyError)
from .mesh import AttributeTable, Mesh, Topology
from . import batch, crossval, geometry, shapes, texture, viz
from . import interop
from ._optional import MissingDependencyError
from .io import read, write
from .subdivision import subdivide
from .simplify import simplify
from .remesh import remesh
from . import bezier
from .bezier import (BezierCurve, BezierSpline, BezierSurface, catmull_rom, hermite, read_bpt,
                     tessellate)
from .texture import Camera, MipPyramid, Texture, sample_at_footprint, uv_footprint

__version__ = "0.1.0"

__all__ = [
    "Mesh", "AttributeTable", "Topology",
    "read", "write", "subdivide", "simplify", "remesh",
    "batch", "crossval", "geometry", "shapes", "viz",
    "texture", "uv_footprint", "Camera", "Texture", "MipPyramid", "sample_at_footprint",
    "bezier", "tessellate", "read_bpt", "BezierCurve", "BezierSpline", "BezierSurface", "hermite",
    "catmull_rom",
    "MeshkitError", "InvalidInputError", "TopologyError", "NonManifoldError", "MeshIOError",
    "interop", "MissingDependencyError",
]
