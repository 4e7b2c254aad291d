"""The info report of a mesh (``meshkit info --json`` and ``meshkit batch info`` write it).

:func:`info_report` measures an exactly rescaled copy (a power of two) of meshes with extreme
coordinates, so lengths and angles neither overflow at 1e200 nor underflow at 1e-200;
:func:`dumps` writes it as strict JSON (a value that is undefined, NaN, becomes ``null``;
an infinite value is an error, never ``Infinity``).
"""

import json
import math

import numpy as np

__all__ = ["info_report", "dumps"]


def _stats(x):
    x = x[np.isfinite(x)]
    if len(x) == 0:
        return None
    m = float(np.abs(x).max()) or 1.0   # std of x / m: no overflow at 1e200
    return {"min": float(x.min()), "mean": float(m * (x / m).mean()), "max": float(x.max()),
            "std": float(m * (x / m).std())}


def info_report(mesh):
    """The info report of a mesh as a JSON-friendly dict.

    Parameters
    ----------
    mesh : Mesh

    Returns
    -------
    dict
        Counts (vertices, edges, faces, isolated vertices, face sizes), boundary loops and
        their sizes, components, Euler characteristic, genus, closed, manifold / repairs,
        valence histogram, ``bounding_box`` (``min``, ``max``, ``diagonal``), statistics
        (``min``, ``mean``, ``max``, ``std``; None when there is nothing to measure) of edge
        lengths, corner angles (degrees), triangle minimum angles (degrees) and aspect
        ratios, triangles under 10 degrees, attribute names, crease and corner counts.

    Notes
    -----
    Lengths are measured on a copy scaled by an exact power of two and scaled back, so the
    report of a mesh at 1e200 or 1e-200 equals that of the same mesh at 1, times the scale.
    """
    from . import geometry

    topo = mesh.topology()
    val = mesh.valence()[~mesh.v_dead]
    vals, counts = np.unique(val, return_counts=True)
    loops = mesh.boundary_loops()
    # extreme coordinates: measure an exactly rescaled copy (squares would overflow/underflow)
    scale = geometry.power_of_two_scale(mesh)
    geo = mesh
    if scale != 1.0:
        geo = mesh.copy()
        geo.positions = geo.positions * scale
    lengths = geometry.edge_lengths(geo) / scale
    min_angle, aspect = geometry.triangle_quality(geo)
    corner = geometry.corner_angles(geo)
    lo, hi = geometry.bounding_box(mesh)
    rep = {
        "vertices": topo.n_vertices,
        "edges": topo.n_edges,
        "faces": topo.n_faces,
        "isolated_vertices": topo.n_isolated_vertices,
        "face_sizes": {str(k): v for k, v in topo.face_degrees.items()},
        "boundary_loops": topo.n_boundary_loops,
        "boundary_loop_sizes": sorted((len(lp) for lp in loops), reverse=True),
        "boundary_edges": topo.n_boundary_edges,
        "components": topo.n_components,
        "euler_characteristic": topo.euler_characteristic,
        "genus": topo.genus,
        "closed": topo.is_closed,
        "manifold": True,
        "repairs": None,
        "valence_histogram": {str(int(k)): int(c) for k, c in zip(vals, counts)},
        "bounding_box": {"min": lo.tolist(), "max": hi.tolist(),
                         "diagonal": geometry.diagonal_length(lo, hi)},
        "edge_length": _stats(lengths),
        "corner_angle_deg": _stats(np.degrees(corner)),
        "triangle_min_angle_deg": _stats(min_angle),
        "triangles_below_10_deg": int(np.count_nonzero(min_angle < 10)),
        "triangle_aspect_ratio": _stats(aspect[np.isfinite(aspect)]),
        "attributes": {kind: sorted(getattr(mesh, f"{kind}_data"))
                       for kind in ("vertex", "edge", "face", "corner")},
    }
    if mesh.build_info is not None and mesh.build_info.changed:
        rep["manifold"] = False
        rep["repairs"] = list(mesh.build_info.messages)
    if "crease" in mesh.edge_data:
        s = mesh.edge_data["crease"][~mesh.e_dead]
        rep["crease_edges"] = {"semi_sharp": int(np.count_nonzero((s > 0) & (s < 10))),
                               "infinitely_sharp": int(np.count_nonzero(s >= 10))}
    if "corner" in mesh.vertex_data:
        rep["corner_vertices"] = int(np.count_nonzero(mesh.vertex_data["corner"] > 0))
    return rep


def _plain(o):
    """numpy scalars and arrays to Python; NaN (an undefined value) to None."""
    if isinstance(o, dict):
        return {k: _plain(v) for k, v in o.items()}
    if isinstance(o, (list, tuple, np.ndarray)):
        return [_plain(v) for v in o]
    if isinstance(o, (bool, np.bool_)):
        return bool(o)
    if isinstance(o, (int, np.integer)):
        return int(o)
    if isinstance(o, (float, np.floating)):
        return None if math.isnan(o) else float(o)
    return o


def dumps(obj, indent=2):
    """Strict JSON text of ``obj`` (numpy values converted, NaN written as ``null``).

    Raises
    ------
    ValueError
        An infinite value (never written as the invalid ``Infinity``).
    """
    return json.dumps(_plain(obj), indent=indent, allow_nan=False)
