"""meshkit compare: run a job through meshkit and the established libraries, side by side."""

from ._common import add_repair, emit_json, read_mesh

HELP = "cross-validate simplify or remesh against pymeshlab, fast-simplification, libigl"
DESCRIPTION = (
    "Run the same job on IN through meshkit and the established libraries and print a table: "
    "time, faces, symmetric Hausdorff distance to the input (max and mean, as a fraction of "
    "the bounding-box diagonal), min angle, share of triangles under 10 degrees, non-manifold "
    "and folded edges (and for remesh the edge-length CV and valence-6 share). Nothing is "
    "written.")
EXAMPLES = """examples:
  meshkit compare scan.ply --operation simplify --ratio 0.1
  meshkit compare scan.ply --operation simplify --faces 5000 --against pymeshlab
  meshkit compare part.obj --operation remesh --feature-angle 40 --json
"""


def add_arguments(p):
    p.add_argument("input", metavar="IN", help="input mesh")
    p.add_argument("--operation", choices=["simplify", "remesh"], default="simplify",
                   help="the job (default: simplify)")
    p.add_argument("--against", action="append",
                   choices=["pymeshlab", "fast-simplification", "libigl"],
                   help="library to compare with (repeatable; default: all that apply)")
    p.add_argument("--ratio", type=float, help="simplify: keep this fraction of the faces")
    p.add_argument("--faces", type=int, help="simplify: face budget")
    p.add_argument("--edge-length", type=float, help="remesh: target edge length")
    p.add_argument("--iterations", type=int, default=10, help="remesh: iterations")
    p.add_argument("--feature-angle", type=float, help="remesh: feature dihedral angle")
    p.add_argument("--samples", type=int, default=100_000,
                   help="surface samples per side for the Hausdorff distance")
    p.add_argument("--json", action="store_true", help="rows as JSON")
    add_repair(p)


def run(args):
    from meshkit import crossval

    from ._common import UsageError

    params = {}
    if args.operation == "simplify":
        if (args.ratio is None) == (args.faces is None):
            raise UsageError("simplify: give exactly one of --ratio and --faces")
        if args.edge_length is not None or args.feature_angle is not None:
            raise UsageError("--edge-length and --feature-angle apply to --operation remesh")
        params = {"ratio": args.ratio} if args.ratio is not None else {"target_faces": args.faces}
    else:
        if args.ratio is not None or args.faces is not None:
            raise UsageError("--ratio and --faces apply to --operation simplify")
        params = {"edge_length": args.edge_length, "iterations": args.iterations,
                  "feature_angle": args.feature_angle}
    kernels = ((("qem", "collapse_loop"),) if args.operation == "simplify"
               else (("remesh", "split_long"),))
    mesh = read_mesh(args.input, repair=args.repair, kernels=kernels)
    c = crossval.compare(mesh, args.operation, against=args.against, samples=args.samples,
                         **params)
    if args.json:
        emit_json({"operation": c.operation, "input_faces": c.input_faces,
                   "rows": [r.as_dict() for r in c.rows]})
    else:
        print(c.table())
    return 0
