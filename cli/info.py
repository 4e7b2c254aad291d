"""meshkit info: what a mesh file holds (counts, topology, quality, attributes)."""

import os

import numpy as np

from ._common import add_repair, read_mesh, timed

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


def report(mesh):
    """The info report of a mesh as a JSON-friendly dict (:func:`meshkit.report.info_report`)."""
    from meshkit.report import info_report

    return info_report(mesh)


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
        from meshkit.report import dumps

        print(dumps(rep))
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
