"""Optional dependencies: import them lazily, and say which extra to install when one is missing.

The base install (numpy, scipy, numba, plyfile, tqdm, libigl) runs ``meshkit info / convert /
subdivide / simplify / remesh``. Rendering and conversion to other libraries need extras:

=====================  =====================  ==========================================
module                 pip package            extra
=====================  =====================  ==========================================
pyvista, matplotlib    same                   ``meshkit[viz]``
pymeshlab, trimesh     same                   ``meshkit[compare]``
fast_simplification    fast-simplification    ``meshkit[compare]``
igl                    libigl                 base install (also in ``meshkit[compare]``)
dask, distributed      dask[distributed]      ``meshkit[dask]``
fsspec                 fsspec                 ``meshkit[dask]``
=====================  =====================  ==========================================

Use :func:`require` instead of a bare ``import`` for any of them::

    pv = require("pyvista", "meshkit.viz.screenshot")
"""

import importlib

from .errors import MeshkitError

__all__ = ["MissingDependencyError", "require", "missing_message", "EXTRAS"]

# importable module name -> (pip package, extra that provides it or None for the base install)
EXTRAS = {
    "pyvista": ("pyvista", "viz"),
    "vtk": ("pyvista", "viz"),
    "matplotlib": ("matplotlib", "viz"),
    "pymeshlab": ("pymeshlab", "compare"),
    "fast_simplification": ("fast-simplification", "compare"),
    "trimesh": ("trimesh", "compare"),
    "igl": ("libigl", None),
    "dask": ("dask[distributed]", "dask"),
    "distributed": ("dask[distributed]", "dask"),
    "fsspec": ("fsspec", "dask"),
}


class MissingDependencyError(MeshkitError, ImportError):
    """An optional library a feature needs is not installed. The message names the feature,
    the module and the ``pip install`` command that provides it."""


def missing_message(module, feature):
    """``"<feature> needs <module>: pip install "meshkit[<extra>]""`` for a module of
    :data:`EXTRAS` (the bare pip package for a base dependency or an unknown module)."""
    top = module.split(".")[0]
    package, extra = EXTRAS.get(top, (top, None))
    how = f'pip install "meshkit[{extra}]"' if extra else f"pip install {package}"
    return f"{feature} needs {top}: {how}"


def require(module, feature):
    """Import and return ``module``, or raise :class:`MissingDependencyError`.

    Parameters
    ----------
    module : str
        Importable name, e.g. ``"pyvista"``.
    feature : str
        What needs it, for the message, e.g. ``"meshkit view"`` or ``"meshkit.interop.to_trimesh"``.

    Returns
    -------
    module

    Raises
    ------
    MissingDependencyError
        When the import fails because ``module`` (or a library it loads) is not installed, with
        the message of :func:`missing_message`.
    """
    try:
        return importlib.import_module(module)
    except ImportError as exc:
        raise MissingDependencyError(missing_message(module, feature)) from exc
