"""meshkit view: look at one or more meshes (window, or an off-screen PNG)."""

import os

from ._common import UsageError

HELP = "show meshes in a window, or render them to a PNG (needs meshkit[viz])"
DESCRIPTION = (
    "Show one or more meshes side by side with linked cameras in an interactive PyVista "
    "window, or, with --screenshot or when there is no display, render them off-screen to a "
    "PNG. Boundary edges (crimson), crease edges (gold) and what was non-manifold in the file "
    "(magenta: edges the reader cut open and vertices it split; view always reads with "
    "--repair) are highlighted unless --no-highlight is given. --scalars colours the surface "
    "by a vertex or face attribute of the file or by a computed field: valence, min-angle "
    "(degrees, per triangle), area (per face), curvature (angle-defect Gaussian curvature), "
    "distance (of each vertex to the other mesh: the first file to the second, the others to "
    "the first). Needs PyVista: pip install \"meshkit[viz]\".")
EXAMPLES = """examples:
  meshkit view data/cube_creases.obj
  meshkit view data/bumpy_torus.obj --edges --screenshot out/torus.png
  meshkit view data/bumpy_torus.obj out/torus_low.obj --scalars distance --screenshot out/d.png
  meshkit view data/sphere_uv.obj --scalars valence --camera xz --screenshot out/valence.png
"""

CAMERAS = ["iso", "xy", "yx", "xz", "zx", "yz", "zy"]


def add_arguments(p):
    p.add_argument("inputs", metavar="IN", nargs="+", help="mesh files (.obj, .off, .ply, .stl)")
    p.add_argument("--screenshot", metavar="OUT.png",
                   help="render off-screen to this PNG instead of opening a window")
    p.add_argument("--scalars", metavar="NAME",
                   help="colour by an attribute or by valence, min-angle, area, curvature, "
                        "distance")
    p.add_argument("--edges", action="store_true", help="draw the edges")
    p.add_argument("--no-highlight", dest="highlight", action="store_false",
                   help="do not highlight boundary, crease and non-manifold elements")
    p.add_argument("--color", default="lightsteelblue",
                   help="surface colour without --scalars (a name or #rrggbb; default "
                        "lightsteelblue)")
    p.add_argument("--camera", choices=CAMERAS, default=None,
                   help="view direction (default: PyVista's isometric view)")
    p.add_argument("--window-size", metavar="WxH", default=None,
                   help="pixels of the window or PNG (default 800x600 per mesh)")


def _window_size(text):
    if text is None:
        return None
    try:
        w, h = (int(x) for x in text.lower().split("x"))
    except ValueError:
        raise UsageError(f"--window-size {text!r}: expected WIDTHxHEIGHT, e.g. 1200x800")
    if not (16 <= w <= 8192 and 16 <= h <= 8192):
        raise UsageError(f"--window-size {text!r}: width and height must be 16..8192")
    return (w, h)


def run(args):
    import sys

    from meshkit._optional import require

    require("pyvista", "meshkit view")
    from meshkit import viz

    size = _window_size(args.window_size)
    if args.screenshot is not None and not args.screenshot.lower().endswith(".png"):
        raise UsageError(f"--screenshot {args.screenshot}: the output must be a .png file")
    if args.scalars == "distance" and len(args.inputs) < 2:
        raise UsageError("--scalars distance needs two meshes (IN OTHER)")
    if args.screenshot is None and not viz.has_display():
        print("error: meshkit view: no display to open a window on (DISPLAY is not set); "
              "pass --screenshot OUT.png to render off-screen", file=sys.stderr)
        return 1
    if args.screenshot is not None:
        directory = os.path.dirname(os.path.abspath(args.screenshot))
        if not os.path.isdir(directory):
            print(f"error: {args.screenshot}: directory {directory} does not exist",
                  file=sys.stderr)
            return 1

    from ._common import read_mesh

    meshes = [read_mesh(path, repair=True) for path in args.inputs]
    for path, m in zip(args.inputs, meshes):
        marks = viz.highlights(m) if args.highlight else {}
        parts = [f"{len(marks['boundary']):,} boundary edges"] if "boundary" in marks else []
        if "crease" in marks:
            parts.append(f"{len(marks['crease']):,} crease edges")
        if "non-manifold" in marks:
            e, v = marks["non-manifold"]
            parts.append(f"{len(e):,} non-manifold edges cut open, {len(v):,} vertices split")
        extra = f"; {', '.join(parts)}" if parts else ""
        print(f"view: {path}: {m.n_vertices:,} vertices, {m.n_faces:,} faces{extra}")
    titles = [os.path.basename(p) for p in args.inputs]
    out = viz.view(meshes, args.screenshot, titles=titles if len(meshes) > 1 else None,
                   scalars=args.scalars, show_edges=args.edges, highlight=args.highlight,
                   color=args.color, window_size=size, camera=args.camera)
    if args.screenshot is not None:
        print(f"wrote {out}")
    return 0
