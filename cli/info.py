"""meshkit info: what a mesh file holds (counts, topology, quality, attributes)."""

import os

import numpy as np

from ._common import add_repair, emit_json, read_mesh, timed

HELP = "summarize a mesh: counts, topology, quality, attributes"
DESCRIPTION = ("Load a mesh and report its element counts, face sizes, boundary loops, "
               "components, Euler characteristic and genus, valences, bounding box, edge "
               "lengths, triangle angles and the attributes it carries. A non-manifold file is "
               "refused with the offending elements named, unless --repair is given.")
EXAMPLES = """examples:
  meshkit info data/spot_tri.obj
  meshkit info scan.ply --json
  meshkit info soup.obj --repair
"""


def add_arguments(p):
    p.add_argument("input", metavar="FILE", help="mesh file (.obj, .off, .ply, .stl)")
    p.add_argument("--json", action="store_true", help="print a JSON report instead of text")
    add_repair(p)


def _stats(x):
    x = x[np.isfinite(x)]
    if len(x) == 0:
        return None
    m = float(np.abs(x).max()) or 1.0   # std of x / m: no overflow at 1e200
    return {"min": float(x.min()), "mean": float(m * (x / m).mean()), "max": float(x.max()),
            "std": float(m * (x / m).std())}


def report(mesh):
    """The info report of a mesh as a JSON-friendly dict."""
    from meshkit import geometry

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


def _fmt_stats(s, unit=""):
    if s is None:
        return "-"
    return (f"min {s['min']:.4g}{unit}  mean {s['mean']:.4g}{unit}  max {s['max']:.4g}{unit}  "
            f"std {s['std']:.3g}{unit}")


def _hist(d, limit=12):
    items = list(d.items())
    text = "  ".join(f"{k}: {v}" for k, v in items[:limit])
    return text + ("  ..." if len(items) > limit else "")


def run(args):
    with timed() as t:
        mesh = read_mesh(args.input, repair=args.repair)
    rep = report(mesh)
    rep["file"] = args.input
    rep["file_bytes"] = os.path.getsize(args.input)
    rep["load_seconds"] = round(t["seconds"], 4)
    if args.json:
        emit_json(rep)
        return 0
    lines = [
        f"{args.input}  ({rep['file_bytes']:,} bytes, loaded in {rep['load_seconds']:.3f} s)",
        f"  vertices        {rep['vertices']:,}" + (
            f"  ({rep['isolated_vertices']:,} isolated)" if rep["isolated_vertices"] else ""),
        f"  edges           {rep['edges']:,}",
        f"  faces           {rep['faces']:,}   sizes  {_hist(rep['face_sizes'])}",
        f"  boundary        {rep['boundary_loops']} loop(s), {rep['boundary_edges']:,} edges"
        + (f"  (largest {', '.join(map(str, rep['boundary_loop_sizes'][:5]))})"
           if rep["boundary_loops"] else "  (closed)"),
        f"  components      {rep['components']}" + (
            "  (isolated vertices count as components)" if rep["isolated_vertices"] else ""),
        f"  euler / genus   chi = {rep['euler_characteristic']}, genus = {rep['genus']}",
        f"  manifold        {'yes' if rep['manifold'] else 'repaired: ' + '; '.join(rep['repairs'])}",
        f"  valence         {_hist(rep['valence_histogram'])}",
        f"  bounding box    {np.round(rep['bounding_box']['min'], 6).tolist()} .. "
        f"{np.round(rep['bounding_box']['max'], 6).tolist()}  "
        f"(diagonal {rep['bounding_box']['diagonal']:.6g})",
        f"  edge length     {_fmt_stats(rep['edge_length'])}",
    ]
    if rep["triangle_min_angle_deg"] is not None:
        lines.append(f"  min angle (tri) {_fmt_stats(rep['triangle_min_angle_deg'], ' deg')}"
                     f"  ({rep['triangles_below_10_deg']:,} under 10 deg)")
        lines.append(f"  aspect ratio    {_fmt_stats(rep['triangle_aspect_ratio'])}  "
                     f"(R / 2r, 1 = equilateral)")
    lines.append(f"  corner angles   {_fmt_stats(rep['corner_angle_deg'], ' deg')}")
    attrs = "; ".join(f"{k}: {', '.join(v)}" for k, v in rep["attributes"].items() if v)
    lines.append(f"  attributes      {attrs}")
    if "crease_edges" in rep:
        c = rep["crease_edges"]
        lines.append(f"  creases         {c['semi_sharp']} semi-sharp, {c['infinitely_sharp']} "
                     f"infinitely sharp edges")
    if "corner_vertices" in rep:
        lines.append(f"  corners         {rep['corner_vertices']} sharp vertices")
    print("\n".join(lines))
    return 0
