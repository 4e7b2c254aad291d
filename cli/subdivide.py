"""meshkit subdivide: Loop or Catmull-Clark subdivision with creases, boundaries and UVs."""

from ._common import add_repair, library_defaults, progress, read_mesh, timed

HELP = "Loop or Catmull-Clark subdivision (OpenSubdiv rules: creases, corners, boundaries, UVs)"
DESCRIPTION = (
    "Subdivide IN and write OUT. Edge and vertex sharpness come from OpenSubdiv-style OBJ tags "
    "('t crease 2/1/0 v0 v1 s', 't corner 1/1/0 v s'); the subdivided mesh is written with the "
    "decremented child sharpness, so subdividing the output again equals subdividing once "
    "with more levels. Corner UVs are interpolated linearly inside each face.")
EXAMPLES = """examples:
  meshkit subdivide data/cube_creases.obj cube_smooth.obj --scheme catmull-clark --levels 3
  meshkit subdivide data/sphere_uv.obj sphere4.obj --scheme loop --levels 2
  meshkit subdivide scan.ply scan_loop.ply --scheme loop --weights warren   # like igl.loop
  meshkit subdivide quads.obj tris.obj --scheme loop --triangulate
  meshkit subdivide part.off part_cc.obj --levels 2 --feature-angle 40   # keep CAD edges sharp
"""

# library parameter -> flag, for the messages of meshkit.subdivision.check_options
FLAGS = {"levels": "--levels", "weights": "--weights", "boundary": "--boundary",
         "crease_rule": "--crease-rule", "feature_angle": "--feature-angle"}


# The command's one default of its own: Catmull-Clark takes any polygons, so a file of any
# faces subdivides without options (mk.subdivide defaults to Loop, as its signature says)
SCHEME = "catmull-clark"


def add_arguments(p):
    # defaults and choices are the library's (mk.subdivide's signature and OPTIONS), but SCHEME
    import meshkit as mk
    from meshkit.subdivision import OPTIONS

    d = library_defaults(mk.subdivide)
    p.add_argument("input", metavar="IN", help="input mesh")
    p.add_argument("output", metavar="OUT", help="output mesh (OBJ keeps UVs and crease tags)")
    p.add_argument("--scheme", choices=OPTIONS.choices("scheme"), default=SCHEME,
                   help="subdivision scheme (default: %(default)s)")
    p.add_argument("--levels", type=int, default=d["levels"], metavar="N",
                   help="refinement levels (default: %(default)s)")
    p.add_argument("--weights", choices=OPTIONS.choices("weights"), default=d["weights"],
                   help="Loop smooth-vertex weights: loop (OpenSubdiv, pymeshlab) or warren "
                        "(libigl) (default: %(default)s)")
    p.add_argument("--boundary", choices=OPTIONS.choices("boundary"), default=d["boundary"],
                   help="boundary interpolation (edge_and_corner pins corners of one face; "
                        "default: %(default)s)")
    p.add_argument("--crease-rule", choices=OPTIONS.choices("crease_rule"),
                   default=d["crease_rule"],
                   help="how sharpness decays per level (default: %(default)s)")
    p.add_argument("--feature-angle", type=float, metavar="DEG", default=d["feature_angle"],
                   help="edges whose dihedral angle exceeds DEG become infinitely sharp "
                        "(corners where 3 or more meet); crease tags in the file win "
                        "(default: none)")
    p.add_argument("--triangulate", action="store_true",
                   help="triangulate polygons first (Loop needs triangles)")
    add_repair(p)


def check_args(args):
    """Refuse bad option values before any work (UsageError, exit 2, naming the flag); also
    used by ``meshkit batch subdivide``."""
    import meshkit as mk

    from ._common import UsageError, check_library_options

    if args.scheme == "catmull-clark" and args.weights != "loop":
        raise UsageError("--weights applies to --scheme loop only")
    check_library_options(mk.subdivision.check_options, FLAGS, scheme=args.scheme,
                          levels=args.levels, weights=args.weights, boundary=args.boundary,
                          crease_rule=args.crease_rule, feature_angle=args.feature_angle)


def run(args):
    import meshkit as mk

    from ._common import UsageError, check_output

    check_args(args)
    check_output(args.output)
    mesh = read_mesh(args.input, repair=args.repair)
    if args.triangulate:
        mesh = mesh.triangulate()
    # every level multiplies the faces by about 4: refuse what cannot fit before working
    try:
        mk.subdivision.check_size(mesh, args.scheme, args.levels, name="--levels")
    except mk.InvalidInputError as exc:
        raise UsageError(str(exc)) from None
    with timed() as t, progress(args.levels, f"{args.scheme} levels") as bar:
        out = mk.subdivide(mesh, args.scheme, args.levels, weights=args.weights,
                           boundary=args.boundary, crease_rule=args.crease_rule,
                           feature_angle=args.feature_angle,
                           progress=lambda level, total: bar.update(1))
    mk.write(out, args.output)
    print(f"{args.scheme} x{args.levels}: {mesh.n_faces:,} -> {out.n_faces:,} faces, "
          f"{out.n_vertices:,} vertices in {t['seconds']:.2f} s; wrote {args.output}")
    return 0
