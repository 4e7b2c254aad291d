"""meshkit tessellate: Bézier patches (.bpt) to a welded, watertight mesh."""

import math

from ._common import compile_notice, emit_json, timed

HELP = "tessellate Bézier patches (.bpt, e.g. the Utah teapot) into a welded mesh"
DESCRIPTION = (
    "Read the Bézier patches of IN (a .bpt file: the number of patches, then per patch a line "
    "'u_degree v_degree' and its control points row by row) and write their tessellation to "
    "OUT. Uniform: --resolution N gives N x N cells per patch. Adaptive: --tolerance T splits "
    "each patch until its triangles are within T of the surface (a fraction of the bounding-box "
    "diagonal of the control points) of the mesh, with no cracks between cells of different "
    "size. Patch edges with the same control points are welded; collapsed patch edges become "
    "one vertex. OBJ output keeps the patch parameters as UVs and the surface normals. The "
    "summary gives the patches, faces, boundary loops and the largest distance from surface "
    "samples to the mesh.")
EXAMPLES = """examples:
  meshkit tessellate data/teapot.bpt out/teapot.obj --resolution 16
  meshkit tessellate data/teapot.bpt out/teapot_adaptive.obj --tolerance 1e-3 --reverse
  meshkit tessellate data/teapot.bpt out/teapot_quads.obj --resolution 8 --quads --json
"""


def add_arguments(p):
    p.add_argument("input", metavar="IN", help="Bézier patch file (.bpt)")
    p.add_argument("output", metavar="OUT", help="output mesh (.obj, .ply, .off, .stl)")
    mode = p.add_mutually_exclusive_group()
    mode.add_argument("--resolution", type=int, default=None, metavar="N",
                      help="uniform: N x N cells per patch (default: 16)")
    mode.add_argument("--tolerance", type=float, default=None, metavar="T",
                      help="adaptive: largest surface-to-mesh distance, as a fraction of the "
                           "bounding-box diagonal (e.g. 1e-3)")
    p.add_argument("--quads", action="store_true",
                   help="uniform mode: write quads instead of triangle pairs")
    p.add_argument("--reverse", action="store_true",
                   help="flip the orientation (the Newell teapot's patches face inwards)")
    p.add_argument("--samples", type=int, default=32, metavar="K",
                   help="surface samples per patch direction for the reported deviation "
                        "(default: 32; 0 skips it)")
    p.add_argument("--json", action="store_true", help="print the summary as JSON")


def run(args):
    import meshkit as mk

    from ._common import UsageError

    if args.resolution is not None and args.resolution < 1:
        raise UsageError("--resolution must be >= 1")
    if args.tolerance is not None and not (args.tolerance > 0 and math.isfinite(args.tolerance)):
        raise UsageError("--tolerance must be a finite number > 0")
    if args.quads and args.tolerance is not None:
        raise UsageError("--quads applies to the uniform mode (--resolution) only")
    if args.samples < 0:
        raise UsageError("--samples must be >= 0")
    patches = mk.read_bpt(args.input)
    if args.samples:
        try:
            mk.bezier.check_deviation_samples(len(patches), args.samples)
        except mk.InvalidInputError as exc:
            raise UsageError(f"--samples: {exc}") from None
    compile_notice()
    with timed() as t:
        if args.tolerance is not None:
            mesh = mk.tessellate(patches, tolerance=args.tolerance, reverse=args.reverse)
        else:
            mesh = mk.tessellate(patches, resolution=args.resolution or 16, quads=args.quads,
                                 reverse=args.reverse)
    topo = mesh.topology()
    diag = mk.bezier.control_diagonal(patches)
    dev = mk.bezier.max_deviation(mesh, patches, samples=args.samples) if args.samples else None
    # OBJ writes per-corner normals (vn): give every corner its vertex's surface normal
    mesh.corner_data["normal"] = mesh.vertex_data["normal"][mesh.he_tail]
    mk.write(mesh, args.output)
    report = {
        "patches": len(patches),
        "mode": "adaptive" if args.tolerance is not None else "uniform",
        "resolution": None if args.tolerance is not None else (args.resolution or 16),
        "tolerance": args.tolerance,
        "vertices": mesh.n_vertices, "faces": mesh.n_faces,
        "face_degrees": topo.face_degrees,
        "boundary_loops": topo.n_boundary_loops,
        "boundary_loop_sizes": sorted(len(lp) for lp in mesh.boundary_loops()),
        "components": topo.n_components,
        "max_deviation": dev, "max_deviation_relative": None if dev is None else dev / diag,
        "seconds": t["seconds"], "output": args.output,
    }
    if args.json:
        emit_json(report)
        return 0
    how = (f"tolerance {args.tolerance:g}" if args.tolerance is not None
           else f"resolution {report['resolution']}")
    dev_text = ("" if dev is None else
                f"; max deviation {dev:.3g} ({dev / diag:.2e} of the diagonal, "
                f"{args.samples}x{args.samples} samples per patch)")
    print(f"{len(patches)} patches, {how}: {mesh.n_faces:,} faces, {mesh.n_vertices:,} vertices, "
          f"{topo.n_components} parts, {topo.n_boundary_loops} boundary loops in "
          f"{t['seconds']:.2f} s{dev_text}; wrote {args.output}")
    return 0
