"""meshkit uv: texture-coordinate footprint of a mesh's UV layout, optionally for a camera."""

import math
import os

from ._common import UsageError, add_repair, emit_json, read_mesh

HELP = "UV layout report: texel density, stretch, flips, islands, coverage, mipmap levels"
DESCRIPTION = (
    "Measure how the corner texture coordinates of IN spend a texture's texels over the "
    "surface: per-face Jacobians of the surface-to-texel map, texel density (p5/p50/p95), "
    "stretch (Sander et al. 2001 norms), conformal and area distortion, flipped, degenerate "
    "and out-of-range faces, UV islands, seams, coverage and overlap of the unit square. With "
    "--camera, also which mipmap levels the view samples: per visible face (z-buffered at the "
    "image resolution) the texels per pixel L and D = log2 L, its histogram over the pixels, "
    "and the minified / magnified pixel shares. Polygons are measured as fans of triangles. "
    "Nothing is written unless --plot or --screenshot is given.")
EXAMPLES = """examples:
  meshkit uv data/sphere_uv.obj
  meshkit uv data/sphere_uv.obj --texture-size 4096x2048 --json
  meshkit uv data/sphere_uv.obj --camera eye=0,-4,1,target=0,0,0,up=0,0,1,fov=35,size=1280x720
  meshkit uv model.obj --plot out/uv_histograms.png
  meshkit uv model.obj --color stretch --screenshot out/stretch.png
"""

COLORS = {"stretch": "stretch_l2", "density": "density", "conformal": "conformal_distortion",
          "area": "area_distortion", "flipped": "flipped", "island": "island", "D": "D"}


def _size(text):
    import argparse

    parts = text.lower().split("x")
    try:
        vals = [float(p) for p in parts]
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected N or WxH, got {text!r}") from None
    if len(vals) not in (1, 2) or not all(v > 0 and math.isfinite(v) for v in vals):
        raise argparse.ArgumentTypeError(f"expected positive N or WxH, got {text!r}")
    w, h = (vals[0], vals[0]) if len(vals) == 1 else vals
    if not (w * h > 0 and math.isfinite(w * h)):
        raise argparse.ArgumentTypeError(f"{text!r}: width x height must be a finite "
                                         f"positive number of texels")
    return w, h


def add_arguments(p):
    p.add_argument("input", metavar="IN", help="mesh with texture coordinates (OBJ vt)")
    p.add_argument("--texture-size", type=_size, default=(2048, 2048), metavar="N|WxH",
                   help="texture resolution in texels (default: 2048)")
    p.add_argument("--uv", default="uv", metavar="NAME",
                   help="corner attribute holding the UVs (default: uv)")
    p.add_argument("--camera", metavar="SPEC",
                   help="pinhole camera: eye=X,Y,Z,target=X,Y,Z[,up=X,Y,Z][,fov=DEG]"
                        "[,size=WxH] (defaults: up=0,1,0, fov=45, size=640x480)")
    p.add_argument("--coverage-resolution", type=int, default=1024, metavar="N",
                   help="grid over the unit UV square for coverage and overlap (default: 1024)")
    p.add_argument("--json", action="store_true", help="print the summary as JSON")
    p.add_argument("--per-face", action="store_true",
                   help="with --json: include every per-face array")
    p.add_argument("--plot", metavar="OUT.png",
                   help="write histograms of density, stretch and D (needs matplotlib)")
    p.add_argument("--color", choices=sorted(COLORS),
                   help="per-face quantity to colour the --screenshot by (default: stretch)")
    p.add_argument("--screenshot", metavar="OUT.png",
                   help="render the mesh coloured by --color off-screen (PyVista)")
    add_repair(p)


def _check_out(path, option):
    d = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(d):
        raise UsageError(f"{option} {path}: directory {d} does not exist")
    if not path.lower().endswith(".png"):
        raise UsageError(f"{option} {path}: the output must be a .png file")


def run(args):
    import meshkit as mk
    from meshkit.texture import Camera

    if args.color and not args.screenshot:
        raise UsageError("--color needs --screenshot OUT.png")
    if args.per_face and not args.json:
        raise UsageError("--per-face applies to --json")
    if args.coverage_resolution < 1:
        raise UsageError("--coverage-resolution must be >= 1")
    for opt, path in (("--plot", args.plot), ("--screenshot", args.screenshot)):
        if path:
            _check_out(path, opt)
    if args.color == "D" and not args.camera:
        raise UsageError("--color D needs --camera")
    try:
        camera = Camera.parse(args.camera) if args.camera else None
    except mk.InvalidInputError as exc:
        msg = str(exc)
        msg = msg[len("camera: "):] if msg.startswith("camera: ") else msg
        raise UsageError(f"--camera: {msg}") from None
    if args.plot:
        try:
            import matplotlib  # noqa: F401
        except ImportError:
            raise mk.InvalidInputError('--plot needs matplotlib: pip install "meshkit[viz]"') \
                from None
    if args.screenshot:
        try:
            import pyvista  # noqa: F401
        except ImportError:
            raise mk.InvalidInputError('--screenshot needs pyvista: pip install '
                                       '"meshkit[viz]"') from None
    mesh = read_mesh(args.input, repair=args.repair, kernels=(("raster", "coverage"),
                                                                ("charts", "uv_islands")))
    report = mk.uv_footprint(mesh, texture_size=args.texture_size, uv=args.uv, camera=camera,
                             coverage_resolution=args.coverage_resolution)
    if args.plot:
        report.plot(args.plot, title=os.path.basename(args.input))
    if args.screenshot:
        name = COLORS[args.color or "stretch"]
        scalars = report.face_values(name)
        view = angle = None
        size = (1000, 800)
        if camera is not None:
            size = (camera.width, camera.height)
            if camera.eye is not None:
                view = [tuple(camera.eye), tuple(camera.target), tuple(camera.up)]
                angle = camera.fov          # the picture shows what D was measured for
        mk.viz.screenshot(mesh, args.screenshot, window_size=size, camera=view,
                          view_angle=angle, scalars=scalars, show_edges=False, cmap="viridis",
                          title=f"{args.color or 'stretch'}")
    if args.json:
        emit_json(report.as_dict(per_face=args.per_face))
    else:
        print(report.table())
        for opt, path in (("plot", args.plot), ("screenshot", args.screenshot)):
            if path:
                print(f"{opt}: {path}")
    return 0
