"""meshkit convert: read a mesh in one format and write it in another."""

from ._common import add_repair, read_mesh

HELP = "convert between OBJ, OFF, PLY and STL"
DESCRIPTION = ("Read IN and write OUT, choosing both formats by file extension. Corner UVs, "
               "crease and corner tags survive OBJ -> OBJ; PLY keeps UVs; OFF and STL keep "
               "geometry and faces only (STL triangulates).")
EXAMPLES = """examples:
  meshkit convert bunny.off bunny.obj
  meshkit convert scan.ply scan.stl --ascii
  meshkit convert soup.obj clean.ply --repair
"""


def add_arguments(p):
    p.add_argument("input", metavar="IN", help="input mesh (.obj, .off, .ply, .stl)")
    p.add_argument("output", metavar="OUT", help="output mesh (.obj, .off, .ply, .stl)")
    p.add_argument("--ascii", action="store_true", help="write ASCII PLY / STL / OFF")
    add_repair(p)


def run(args):
    import meshkit as mk

    from ._common import check_output

    check_output(args.output)
    mesh = read_mesh(args.input, repair=args.repair)
    fmt = args.output.rsplit(".", 1)[-1].lower()
    options = {}
    if fmt in ("ply", "stl", "off"):
        options["binary"] = not args.ascii if fmt != "off" else False
    if fmt == "stl" and mesh.n_faces == 0:
        raise mk.InvalidInputError(f"{args.output}: STL holds triangles only, and "
                                   f"{args.input} has no faces ({mesh.n_vertices} isolated "
                                   f"vertices); use OBJ, PLY or OFF")
    if fmt == "stl" and not mesh.is_triangle_mesh():
        # STL holds triangles only: write (and report) the triangulation
        tri = mesh.triangulate()
        mk.write(tri, args.output, **options)
        print(f"wrote {args.output}: {_used_vertices(tri)} vertices, {tri.n_faces} triangles "
              f"(from {mesh.n_faces} polygons)")
        return 0
    mk.write(mesh, args.output, **options)
    nv = _used_vertices(mesh) if fmt == "stl" else mesh.n_vertices
    print(f"wrote {args.output}: {nv} vertices, {mesh.n_faces} faces")
    return 0


def _used_vertices(mesh):
    """Vertices that faces use (all an STL file can hold) of a triangle mesh."""
    import numpy as np

    return int(np.unique(np.asarray(mesh.to_faces()[1]).ravel()).size)
