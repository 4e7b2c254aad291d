"""meshkit simplify: quadric-error edge collapse down to a face budget or an error bound."""

from ._common import add_repair, library_defaults, progress, read_mesh, timed

HELP = "quadric-error simplification that keeps the mesh manifold (boundaries, creases, UVs)"
DESCRIPTION = (
    "Simplify IN to a face budget (--ratio or --faces) or until the cheapest collapse exceeds "
    "--max-error, and write OUT. Every collapse keeps the mesh a valid manifold of the same "
    "genus and boundary loops; boundaries, OBJ crease tags ('t crease ...') and UV seams are "
    "feature lines whose vertices only slide along them; faces never fold over. Polygons are "
    "triangulated first. The summary line gives faces in and out, the time, and the symmetric "
    "Hausdorff distance to the input (max and mean, as a fraction of the bounding-box "
    "diagonal, estimated from surface samples).")
EXAMPLES = """examples:
  meshkit simplify data/sphere_uv.obj sphere_small.obj --ratio 0.25
  meshkit simplify scan.ply scan_100k.ply --faces 100000
  meshkit simplify scan.ply scan_lod.ply --max-error 1e-8       # squared distance units
  meshkit simplify part.obj part_low.obj --ratio 0.1 --placement endpoint
"""


# library parameter -> flag, for messages of meshkit.simplify.check_options
FLAGS = {"target_faces": "--faces", "ratio": "--ratio", "max_error": "--max-error",
         "placement": "--placement", "max_normal_deviation": "--max-normal-deviation",
         "min_quality": "--min-quality", "soft_quality": "--soft-quality",
         "preserve_boundary": "--no-preserve-boundary",
         "preserve_creases": "--no-preserve-creases"}


def add_arguments(p):
    # defaults and choices are the library's (meshkit.simplify's signature and OPTIONS)
    import meshkit as mk
    from meshkit.crossval import simplification_error
    from meshkit.simplify import OPTIONS

    d = library_defaults(mk.simplify)
    p.add_argument("input", metavar="IN", help="input mesh")
    p.add_argument("output", metavar="OUT", help="output mesh (OBJ keeps UVs and crease tags)")
    budget = p.add_argument_group("budget (one of --ratio and --faces, and/or --max-error)")
    budget.add_argument("--ratio", type=float, help="keep this fraction of the (triangulated) faces")
    budget.add_argument("--faces", type=int, help="face budget")
    budget.add_argument("--max-error", type=float,
                        help="largest collapse error, in squared distance units of the input "
                             "(mean squared distance to the merged faces' planes)")
    p.add_argument("--placement", choices=OPTIONS.choices("placement"),
                   default=d["placement"],
                   help="where merged vertices go (default: %(default)s; optimal is the "
                        "quadric's minimizer)")
    p.add_argument("--no-preserve-boundary", dest="preserve_boundary", action="store_false",
                   default=d["preserve_boundary"],
                   help="let boundary vertices move off the input boundary (loops still stay "
                        "open)")
    p.add_argument("--no-preserve-creases", dest="preserve_creases", action="store_false",
                   default=d["preserve_creases"],
                   help="treat crease-tagged edges like any other edge")
    p.add_argument("--max-normal-deviation", type=float, default=d["max_normal_deviation"],
                   metavar="DEG",
                   help="degrees a face may turn in one collapse (default: %(default)s)")
    p.add_argument("--min-quality", type=float, default=d["min_quality"], metavar="Q",
                   help="triangle quality (1 = equilateral) below which no collapse may push "
                        "a triangle, unless one next to it was already worse (default: "
                        "%(default)s)")
    p.add_argument("--soft-quality", type=float, default=d["soft_quality"], metavar="Q",
                   help="a collapse that would leave a triangle below this quality waits "
                        "once, behind collapses of similar error (0: off; default: "
                        "%(default)s)")
    p.add_argument("--samples", type=int,
                   default=library_defaults(simplification_error)["samples"],
                   help="surface samples for the Hausdorff estimate (0: skip it; default: "
                        "%(default)s)")
    add_repair(p)


def check_args(args):
    """Refuse bad option values before any work (UsageError, exit 2, naming the flag); also
    used by ``meshkit batch simplify``."""
    from meshkit.simplify import check_options

    from ._common import check_library_options, check_samples

    check_library_options(check_options, FLAGS, target_faces=args.faces, ratio=args.ratio,
                          max_error=args.max_error, placement=args.placement,
                          max_normal_deviation=args.max_normal_deviation,
                          min_quality=args.min_quality, soft_quality=args.soft_quality)
    check_samples(args.samples)


def run(args):
    import meshkit as mk
    from meshkit.crossval import simplification_error

    from ._common import check_output

    check_args(args)
    check_output(args.output)
    mesh = read_mesh(args.input, repair=args.repair, kernels=(("qem", "collapse_loop"),))
    start_faces = mesh.n_faces
    with timed() as t, progress(None, "collapsing") as bar:
        state = {"first": None}

        def report(faces, target):
            if state["first"] is None:
                state["first"] = faces
                bar.reset(total=max(state["first"] - target, 1))
            bar.n = state["first"] - faces
            bar.refresh()

        out, rep = mk.simplify(mesh, target_faces=args.faces, ratio=args.ratio,
                               max_error=args.max_error, placement=args.placement,
                               preserve_boundary=args.preserve_boundary,
                               preserve_creases=args.preserve_creases,
                               max_normal_deviation=args.max_normal_deviation,
                               min_quality=args.min_quality,
                               soft_quality=args.soft_quality, progress=report,
                               return_report=True)
    tri = (f" (triangulated first: {start_faces:,} polygons -> {rep.faces_in:,} triangles)"
           if rep.triangulated else "")
    hd = ""
    if args.samples:
        err = simplification_error(mesh, out, rep, args.samples)
        hd = (", Hausdorff n/a (no faces)" if err is None else
              f", Hausdorff max {err[0]:.2e} mean {err[1]:.2e} of the diagonal")
    # written only once everything it reports is known: a failure leaves no output
    mk.write(out, args.output)
    print(f"simplify: {rep.faces_in:,} -> {rep.faces_out:,} faces{tri} in {t['seconds']:.2f} s"
          f" (stopped: {rep.stopped}){hd}; wrote {args.output}")
    return 0
