"""meshkit remesh: isotropic remeshing with feature preservation."""

from ._common import add_repair, library_defaults, progress, read_mesh, timed

HELP = "isotropic remeshing (Botsch-Kobbelt) that keeps boundaries and sharp features"
DESCRIPTION = (
    "Remesh IN into near-equilateral triangles of about --edge-length (default: the mean input "
    "edge length) with valences close to 6, and write OUT. Each iteration splits long edges, "
    "collapses short ones, flips towards valence 6, smooths tangentially and projects back "
    "onto the input. Boundaries, OBJ crease tags and (with --feature-angle) edges sharper than "
    "that dihedral angle are feature lines: kept, their vertices slide only along them, their "
    "corners never move. The summary line gives faces, the edge-length mean and coefficient of "
    "variation, the share of interior vertices of valence 6, and the minimum angle.")
EXAMPLES = """examples:
  meshkit remesh data/bumpy_torus.obj torus_iso.obj
  meshkit remesh part.obj part_iso.obj --feature-angle 40 --iterations 15
  meshkit remesh scan.ply scan_iso.ply --edge-length 0.002 --adaptive
"""


# library parameter -> flag, for messages of meshkit.remesh.check_options
FLAGS = {"edge_length": "--edge-length", "iterations": "--iterations",
         "feature_angle": "--feature-angle", "adaptive": "--adaptive",
         "preserve_boundary": "--no-preserve-boundary", "project": "--no-project"}


def add_arguments(p):
    # defaults are the library's (meshkit.remesh's signature)
    import meshkit as mk

    d = library_defaults(mk.remesh)
    p.add_argument("input", metavar="IN", help="input mesh")
    p.add_argument("output", metavar="OUT", help="output mesh")
    p.add_argument("--edge-length", type=float, metavar="L", default=d["edge_length"],
                   help="target edge length in the mesh's units (default: mean input edge)")
    p.add_argument("--iterations", type=int, default=d["iterations"], metavar="N",
                   help="iterations (default: %(default)s)")
    p.add_argument("--feature-angle", type=float, metavar="DEG", default=d["feature_angle"],
                   help="edges whose faces' normals differ by more than DEG degrees are sharp "
                        "features (default: none)")
    p.add_argument("--adaptive", action="store_true", default=d["adaptive"],
                   help="shorter edges where the surface is curved (within L/3 .. 3L)")
    p.add_argument("--no-preserve-boundary", dest="preserve_boundary", action="store_false",
                   default=d["preserve_boundary"],
                   help="treat boundary edges like interior ones")
    p.add_argument("--no-project", dest="project", action="store_false", default=d["project"],
                   help="do not project vertices back onto the input")
    add_repair(p)


def check_args(args):
    """Refuse bad option values before any work (UsageError, exit 2, naming the flag); also
    used by ``meshkit batch remesh``."""
    from meshkit.remesh import check_options

    from ._common import check_library_options

    check_library_options(check_options, FLAGS, edge_length=args.edge_length,
                          iterations=args.iterations, feature_angle=args.feature_angle,
                          adaptive=args.adaptive, preserve_boundary=args.preserve_boundary,
                          project=args.project)


def run(args):
    import meshkit as mk

    from ._common import check_output

    check_args(args)
    check_output(args.output)
    mesh = read_mesh(args.input, repair=args.repair,
                     kernels=(("remesh", "split_long"), ("remesh", "collapse_valence")))
    with timed() as t, progress(args.iterations, "remeshing iterations") as bar:
        out, rep = mk.remesh(mesh, edge_length=args.edge_length, iterations=args.iterations,
                             feature_angle=args.feature_angle, adaptive=args.adaptive,
                             preserve_boundary=args.preserve_boundary, project=args.project,
                             progress=lambda i, n: bar.update(1), return_report=True)
    mk.write(out, args.output)
    q = rep.quality
    print(f"remesh: {rep.faces_in:,} -> {rep.faces_out:,} faces in {t['seconds']:.2f} s; edge "
          f"length mean {q['edge_mean']:.4g} (target {rep.edge_length:.4g}), CV "
          f"{q['edge_cv']:.3f}; valence 6: {_percent(q['valence6'])} of interior vertices; "
          f"min angle {q['min_angle']:.1f} deg; {rep.feature_edges:,} feature edges; wrote "
          f"{args.output}")
    return 0


def _percent(share):
    """A share as a percentage; n/a when undefined (no interior vertices)."""
    return "n/a" if share != share else f"{100 * share:.1f}%"
