"""meshkit compare: run a job through meshkit and the established libraries, side by side."""

from ._common import add_repair, emit_json, library_defaults, read_mesh

HELP = "cross-validate loop, catmull-clark, simplify or remesh against the anchor libraries"
DESCRIPTION = (
    "Run the same job on IN through meshkit and the established libraries (pymeshlab, "
    "libigl, trimesh, fast-simplification, and OpenSubdiv's osd_ref oracle when it is built) "
    "and print a table: time, faces, largest vertex deviation from meshkit where the rules "
    "coincide (subdivision), symmetric Hausdorff distance to the input (max and mean, as a "
    "fraction of the bounding-box diagonal), min angle, share of faces under 10 degrees, "
    "non-manifold and folded edges, and for remesh the valence-6 share, edge-length CV and "
    "mean edge length over the target. Options are checked by the operation's own rules "
    "before anything runs. Nothing is written.")
EXAMPLES = """examples:
  meshkit compare data/bumpy_torus.obj --operation loop --levels 2
  meshkit compare data/cube_creases.obj --operation catmull-clark --against opensubdiv
  meshkit compare scan.ply --operation simplify --ratio 0.1
  meshkit compare scan.ply --operation simplify --faces 5000 --against pymeshlab
  meshkit compare part.obj --operation remesh --edge-length 0.02 --feature-angle 40 --json
"""

_APPLIES = {
    "ratio": ("simplify",), "faces": ("simplify",),
    "edge_length": ("remesh",), "iterations": ("remesh",),
    "levels": ("loop", "catmull-clark"), "crease_rule": ("loop", "catmull-clark"),
    "boundary": ("loop", "catmull-clark"),
}


def add_arguments(p):
    # defaults and choices are the library's (the signatures of crossval.compare, mk.remesh
    # and mk.subdivide, and their OPTIONS)
    import meshkit as mk
    from meshkit import crossval
    from meshkit.subdivision import OPTIONS as SUBDIVIDE

    d = library_defaults(crossval.compare)
    libraries = list(dict.fromkeys(a for table in crossval.AGAINST.values() for a in table))
    p.add_argument("input", metavar="IN", help="input mesh")
    p.add_argument("--operation", choices=crossval.OPTIONS.choices("operation"),
                   default=d["operation"], help="the job (default: %(default)s)")
    p.add_argument("--against", action="append", choices=libraries,
                   help="library to compare with (repeatable; default: all that have the "
                        "operation and are installed)")
    p.add_argument("--ratio", type=float, help="simplify: keep this fraction of the faces")
    p.add_argument("--faces", type=int, help="simplify: face budget")
    p.add_argument("--edge-length", type=float,
                   help="remesh: target edge length (default: the mean input edge length)")
    p.add_argument("--iterations", type=int,
                   help=f"remesh: iterations (default: "
                        f"{library_defaults(mk.remesh)['iterations']})")
    p.add_argument("--levels", type=int,
                   help=f"loop, catmull-clark: levels (default: "
                        f"{library_defaults(mk.subdivide)['levels']})")
    p.add_argument("--crease-rule", choices=SUBDIVIDE.choices("crease_rule"),
                   help="loop, catmull-clark: sharpness decay (meshkit and OpenSubdiv)")
    p.add_argument("--boundary", choices=SUBDIVIDE.choices("boundary"),
                   help="loop, catmull-clark: boundary mode (meshkit and OpenSubdiv)")
    p.add_argument("--feature-angle", type=float,
                   help="remesh, loop, catmull-clark: feature dihedral angle in degrees")
    p.add_argument("--samples", type=int, default=d["samples"],
                   help="surface samples per side for the Hausdorff distance (default: "
                        "%(default)s)")
    p.add_argument("--json", action="store_true", help="rows as JSON")
    add_repair(p)


def run(args):
    from meshkit import crossval

    from ._common import UsageError, check_samples

    op = args.operation
    given = {"ratio": args.ratio, "faces": args.faces, "edge_length": args.edge_length,
             "iterations": args.iterations, "levels": args.levels,
             "crease_rule": args.crease_rule, "boundary": args.boundary}
    for name, value in given.items():
        if value is not None and op not in _APPLIES[name]:
            raise UsageError(f"--{name.replace('_', '-')} applies to --operation "
                             f"{' or '.join(_APPLIES[name])}")
    if args.feature_angle is not None and op == "simplify":
        raise UsageError("--feature-angle applies to --operation remesh, loop or "
                         "catmull-clark")
    check_samples(args.samples)
    if op == "simplify":
        if (args.ratio is None) == (args.faces is None):
            raise UsageError("simplify: give exactly one of --ratio and --faces")
        params = {"ratio": args.ratio, "target_faces": args.faces}
    elif op == "remesh":
        params = {"edge_length": args.edge_length, "iterations": args.iterations,
                  "feature_angle": args.feature_angle}
    else:
        params = {"levels": args.levels, "crease_rule": args.crease_rule,
                  "boundary": args.boundary, "feature_angle": args.feature_angle}
    params = {k: v for k, v in params.items() if v is not None}
    # the operation's command refuses out-of-range values as bad usage naming its flags
    # (exit 2): compare does the same with the same validator and flag names
    if op in ("simplify", "remesh"):
        from meshkit.remesh import check_options as check_remesh
        from meshkit.simplify import check_options as check_simplify

        from . import remesh as remesh_cmd, simplify as simplify_cmd
        from ._common import check_library_options

        check, cmd = ((check_simplify, simplify_cmd) if op == "simplify"
                      else (check_remesh, remesh_cmd))
        check_library_options(check, cmd.FLAGS, **params)
    else:
        from meshkit.subdivision import check_options as check_subdivide

        from . import subdivide as subdivide_cmd
        from ._common import check_library_options

        check_library_options(lambda **kw: check_subdivide(op, **kw), subdivide_cmd.FLAGS,
                              **params)
    # the operation's own validator, before the mesh is read or any library runs: the same
    # values are refused with the same message and exit status as by the operation's command
    crossval.check_params(op, dict(params))
    crossval.implementations(op, args.against)
    kernels = {"simplify": (("qem", "collapse_loop"),),
               "remesh": (("remesh", "split_long"),)}.get(op, ())
    mesh = read_mesh(args.input, repair=args.repair, kernels=kernels)
    c = crossval.compare(mesh, op, against=args.against, samples=args.samples, **params)
    if args.json:
        emit_json({"operation": c.operation, "input_faces": c.input_faces, "params": c.params,
                   "rows": [r.as_dict() for r in c.rows]})
    else:
        print(c.table())
    return 0
