"""meshkit demo: run the main jobs on bundled data, write meshes, screenshots and a report.

Each job is one entry of :data:`JOBS`: a name, a title and a function ``job(ctx)`` that reads
bundled files (``ctx.data(name)`` reads a mesh, ``ctx.path(name)`` locates any bundled file),
writes results with ``ctx.mesh(...)``, ``ctx.image(...)`` / ``ctx.figure(...)`` and
``ctx.json(...)`` and returns the Markdown paragraph shown under its title. Adding a job is one
function and one entry.
"""

import html
import json
import os
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

from ._common import UsageError

HELP = ("run simplify, subdivide, remesh, teapot tessellation and UV analysis on bundled data; "
        "write meshes, PNGs and a report")
DESCRIPTION = (
    "Run meshkit's main jobs (simplify, subdivide, remesh, tessellate: the Utah teapot, uv: "
    "the UV sphere's UV layout) on the data bundled with it and write, under OUTDIR (default "
    "out/demo), every result mesh, the UV summary (JSON), PNG screenshots and plots "
    "(off-screen, needs PyVista and matplotlib: pip install \"meshkit[viz]\"; --no-images "
    "skips them) and a report in Markdown (report.md) and HTML "
    "(report.html) that shows them, plus files.json listing every file written. The first "
    "run after installing also compiles meshkit's numba kernels, once (docs/guide.md, "
    "'First run', says how long).")
EXAMPLES = """examples:
  meshkit demo
  meshkit demo out/demo --only simplify subdivide
  meshkit demo out/demo-teapot --only tessellate uv
  meshkit demo out/demo-meshes --no-images
  meshkit demo --list
"""


@dataclass
class Context:
    """What a job gets: where to write, and helpers that record what it wrote."""

    outdir: Path
    images: bool
    files: list = field(default_factory=list)
    _job: str = ""
    _entries: list = field(default_factory=list)

    def path(self, name):
        """Path of a bundled file (``data/NAME`` of the source tree, package ``meshkit_data``
        in an install)."""
        return _data_dir(name) / name

    def data(self, name):
        """Read a bundled mesh (``data/NAME`` of the source tree)."""
        import meshkit as mk

        return mk.read(self.path(name))

    def mesh(self, mesh, name):
        """Write ``mesh`` to OUTDIR/NAME (atomically) and record it."""
        import meshkit as mk

        path = self.outdir / name
        mk.write(mesh, path)
        self._record(path, "mesh")
        return path

    def image(self, meshes, name, **options):
        """Screenshot of one mesh or several side by side (:func:`meshkit.viz.view` options)
        to OUTDIR/NAME; nothing (None) with --no-images."""
        if not self.images:
            return None
        from meshkit import viz

        path = self.outdir / name
        viz.view(meshes, path, **options)
        self._record(path, "image")
        return path

    def figure(self, name, write):
        """A PNG made by ``write(path)`` (any off-screen renderer or plot) at OUTDIR/NAME;
        nothing (None) with --no-images."""
        if not self.images:
            return None
        path = self.outdir / name
        write(path)
        self._record(path, "image")
        return path

    def json(self, data, name):
        """Write ``data`` as JSON to OUTDIR/NAME (atomically) and record it."""
        path = self.outdir / name
        _write_text(path, json.dumps(data, indent=1) + "\n")
        self._record(path, "data")
        return path

    def _record(self, path, kind):
        rel = path.relative_to(self.outdir).as_posix()
        self.files.append(rel)
        self._entries.append((self._job, kind, rel))


def _data_dir(name="bumpy_torus.obj"):
    """The folder of the bundled file ``name``: package ``meshkit_data`` (the source tree's
    data/ folder, installed as a namespace package; the first of its locations that holds
    ``name``), else data/ next to cli/ in a bare source tree."""
    try:
        import meshkit_data

        for location in meshkit_data.__path__:
            if (Path(location) / name).is_file():
                return Path(location)
    except ImportError:
        pass
    return Path(__file__).resolve().parent.parent / "data"


# ---------------------------------------------------------------------------------------------
# the jobs
# ---------------------------------------------------------------------------------------------

def job_simplify(ctx):
    import numpy as np

    import meshkit as mk
    from meshkit.crossval import hausdorff

    scan = ctx.data("bumpy_torus.obj")
    low, rep = mk.simplify(scan, ratio=0.1, return_report=True)
    ctx.mesh(low, "simplify_torus_10pct.obj")
    v0, f0 = scan.to_faces()
    v1, f1 = low.to_faces()
    hmax, hmean = hausdorff((v0, np.asarray(f0)), (v1, np.asarray(f1)), samples=50_000)
    ctx.image([scan, low], "simplify_torus.png", titles=["input", "10%"], show_edges=True,
              window_size=(1400, 600))
    return (f"`mk.simplify(mesh, ratio=0.1)` on the bundled scan-like torus "
            f"(`data/bumpy_torus.obj`): {rep.faces_in:,} -> {rep.faces_out:,} triangles in "
            f"{rep.seconds:.2f} s (stopped: {rep.stopped}); symmetric Hausdorff distance to the "
            f"input: max {hmax:.2e}, mean {hmean:.2e} of the bounding-box diagonal.")


def job_subdivide(ctx):
    import meshkit as mk

    cage = ctx.data("cube_creases.obj")
    t0 = time.perf_counter()
    cc = mk.subdivide(cage, "catmull-clark", levels=3)
    t_cc = time.perf_counter() - t0
    tri = cage.triangulate()
    t0 = time.perf_counter()
    loop = mk.subdivide(tri, "loop", levels=3)
    t_loop = time.perf_counter() - t0
    ctx.mesh(cc, "subdivide_cube_catmull_clark.obj")
    ctx.mesh(loop, "subdivide_cube_loop.obj")
    ctx.image([cage, cc, loop], "subdivide_cube.png",
              titles=["cage", "Catmull-Clark x3", "Loop x3"], window_size=(1500, 500),
              camera=[(1.6, -3.2, 1.9), (0, 0, 0), (0, 0, 1)])   # sharp edge and corner in front
    return ("`mk.subdivide` on the bundled creased cube (`data/cube_creases.obj`: top edges "
            "of sharpness 2, one infinitely sharp vertical edge, one corner of sharpness 3; "
            "creases gold): Catmull-Clark, 3 levels, "
            f"{cage.n_faces} -> {cc.n_faces:,} quads in {t_cc:.2f} s; Loop on the triangulated "
            f"cage, 3 levels, {tri.n_faces} -> {loop.n_faces:,} triangles in {t_loop:.2f} s. "
            "Semi-sharp creases decay by one per level, so the top edges are sharp for two "
            "levels and then round off.")


def job_remesh(ctx):
    import meshkit as mk

    scan = ctx.data("bumpy_torus.obj")
    iso, rep = mk.remesh(scan, iterations=10, return_report=True)
    ctx.mesh(iso, "remesh_torus.obj")
    ctx.image([scan, iso], "remesh_torus.png", titles=["input", "remeshed"],
              scalars="min-angle", show_edges=True, window_size=(1400, 600))
    q = rep.quality
    return (f"`mk.remesh(mesh, iterations=10)` on `data/bumpy_torus.obj` at the mean input "
            f"edge length {rep.edge_length:.4g}: {rep.faces_in:,} -> {rep.faces_out:,} "
            f"triangles in {rep.seconds:.2f} s; edge length mean {q['edge_mean']:.4g}, "
            f"coefficient of variation {q['edge_cv']:.3f}; {100 * q['valence6']:.1f}% of "
            f"interior vertices of valence 6. Coloured by each triangle's smallest angle "
            f"(degrees).")


def job_tessellate(ctx):
    import meshkit as mk

    patches = mk.read_bpt(ctx.path("teapot.bpt"))
    t0 = time.perf_counter()
    uniform = mk.tessellate(patches, resolution=16, reverse=True)
    t_uniform = time.perf_counter() - t0
    t0 = time.perf_counter()
    adaptive = mk.tessellate(patches, tolerance=1e-3, reverse=True)
    t_adaptive = time.perf_counter() - t0
    topo = uniform.topology()
    for m in (uniform, adaptive):
        # OBJ writes per-corner normals (vn): each corner gets its vertex's surface normal
        m.corner_data["normal"] = m.vertex_data["normal"][m.he_tail]
    ctx.mesh(uniform, "tessellate_teapot_uniform.obj")
    ctx.mesh(adaptive, "tessellate_teapot_adaptive.obj")

    def picture(path):
        from meshkit import viz

        viz.compare(uniform, adaptive, path,
                    titles=(f"resolution=16: {uniform.n_faces:,} triangles",
                            f"tolerance=1e-3: {adaptive.n_faces:,} triangles"),
                    window_size=(1400, 620), camera=[(7.5, -6.5, 5.5), (0.3, 0.0, 1.4),
                                                     (0.0, 0.0, 1.0)],
                    options_a={"scalars": uniform.face_data["patch"], "cmap": "tab20"},
                    options_b={"scalars": adaptive.face_data["patch"], "cmap": "tab20"})

    ctx.figure("tessellate_teapot.png", picture)
    return (f"`mk.tessellate(mk.read_bpt(\"data/teapot.bpt\"), reverse=True)`: the "
            f"{len(patches)} Bézier patches of the Utah teapot welded into one mesh. Uniform "
            f"(`resolution=16`): {uniform.n_faces:,} triangles, {uniform.n_vertices:,} "
            f"vertices in {t_uniform:.2f} s; {topo.n_components} parts, "
            f"{topo.n_boundary_loops} boundary loops. Adaptive (`tolerance=1e-3` of the "
            f"control-point diagonal): {adaptive.n_faces:,} triangles in {t_adaptive:.2f} s. "
            f"Coloured by source patch; the OBJ files keep the patch parameters as UVs and "
            f"the surface normals.")


#: texture size and camera of the UV job
UV_TEXTURE = (2048, 1024)
UV_CAMERA = dict(eye=(0, -4, 1), target=(0, 0, 0), up=(0, 0, 1), fov=35, size=(1280, 720))


def job_uv(ctx):
    import meshkit as mk

    mesh = ctx.data("sphere_uv.obj")
    t0 = time.perf_counter()
    report = mk.uv_footprint(mesh, texture_size=UV_TEXTURE, camera=mk.Camera(**UV_CAMERA))
    seconds = time.perf_counter() - t0
    s = report.summary
    ctx.json(report.as_dict(), "uv_sphere_summary.json")
    ctx.figure("uv_sphere_histograms.png",
               lambda path: report.plot(path, title="data/sphere_uv.obj"))
    stretch = report.face_values("stretch_l2")

    def picture(path):
        from meshkit import viz

        viz.screenshot(mesh, path, window_size=(1000, 800), scalars=stretch,
                       show_edges=False, cmap="viridis", title="stretch L2",
                       camera=[UV_CAMERA["eye"], UV_CAMERA["target"], UV_CAMERA["up"]])

    ctx.figure("uv_sphere_stretch.png", picture)
    c = s["camera"]
    return (f"`mk.uv_footprint(mesh, texture_size=(2048, 1024), camera=...)` on the bundled "
            f"UV sphere (`data/sphere_uv.obj`) in {seconds:.2f} s: {s['islands']} UV island(s), "
            f"{s['seam_edges']} seam edges; texel density p5/p50/p95 "
            f"{s['density']['p5']:.4g}/{s['density']['p50']:.4g}/{s['density']['p95']:.4g} "
            f"texels per unit; stretch L2 {s['stretch']['l2']:.4g} (1 = uniform), conformal "
            f"distortion max {s['conformal_distortion']['max']:.4g} (the poles); "
            f"{s['flipped_faces']} flipped faces; {100 * s['coverage']['covered']:.1f}% of the "
            f"texture covered. Seen from the camera (eye (0, -4, 1), 35°, 1280x720): "
            f"{c['visible_faces']} visible faces, median mipmap level D {c['D']['p50']:.3g}, "
            f"{100 * c['minified_share']:.1f}% of pixels minified, "
            f"{100 * c['magnified_share']:.1f}% magnified. Histograms of density, stretch and "
            f"D, and the sphere coloured by per-face stretch L2; the full summary is in the "
            f"JSON file.")


@dataclass
class Job:
    name: str
    title: str
    run: object


#: The demo's jobs, in report order. Add one with a function like the ones above.
JOBS = [
    Job("simplify", "Simplification", job_simplify),
    Job("subdivide", "Subdivision with creases", job_subdivide),
    Job("remesh", "Isotropic remeshing", job_remesh),
    Job("tessellate", "Bézier teapot tessellation", job_tessellate),
    Job("uv", "UV layout analysis", job_uv),
]


# ---------------------------------------------------------------------------------------------
# the command
# ---------------------------------------------------------------------------------------------

def add_arguments(p):
    p.add_argument("outdir", metavar="OUTDIR", nargs="?", default=os.path.join("out", "demo"),
                   help="folder for the results (created; default out/demo)")
    p.add_argument("--only", metavar="JOB", nargs="+", choices=[j.name for j in JOBS],
                   help="run only these jobs (" + ", ".join(j.name for j in JOBS) + ")")
    p.add_argument("--no-images", dest="images", action="store_false",
                   help="skip the screenshots (no PyVista needed)")
    p.add_argument("--list", action="store_true", help="list the jobs and exit")


def _write_text(path, text):
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(text, encoding="utf-8")
    os.replace(tmp, path)


def _reports(ctx, sections):
    md = ["# meshkit demo", "",
          "Made by `meshkit demo` from the meshes bundled with meshkit.", ""]
    body = ["<h1>meshkit demo</h1>",
            "<p>Made by <code>meshkit demo</code> from the meshes bundled with meshkit.</p>"]
    for job, text in sections:
        md += [f"## {job.title}", "", text, ""]
        body += [f"<h2>{html.escape(job.title)}</h2>", f"<p>{_inline_html(text)}</p>"]
        for name, kind, rel in ctx._entries:
            if name != job.name:
                continue
            if kind == "image":
                md += [f"![{job.title}]({rel})", ""]
                body.append(f'<p><img src="{html.escape(rel)}" alt="{html.escape(job.title)}" '
                            f'style="max-width:100%"></p>')
        for kind, label in (("mesh", "Meshes"), ("data", "Data")):
            links = [rel for name, k, rel in ctx._entries if name == job.name and k == kind]
            if links:
                md += [f"{label}: " + ", ".join(f"[{m}]({m})" for m in links), ""]
                body.append(f"<p>{label}: " + ", ".join(
                    f'<a href="{html.escape(m)}">{html.escape(m)}</a>' for m in links) + "</p>")
    page = ("<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>meshkit demo</title>"
            "<style>body{font-family:sans-serif;max-width:1000px;margin:2em auto}</style>"
            "</head><body>\n" + "\n".join(body) + "\n</body></html>\n")
    return "\n".join(md), page


def _inline_html(text):
    # the paragraphs use `code` spans only
    parts = html.escape(text).split("`")
    return "".join(f"<code>{p}</code>" if k % 2 else p for k, p in enumerate(parts))


def run(args):
    if args.list:
        for j in JOBS:
            print(f"{j.name:12s} {j.title}")
        return 0
    if args.images:
        from meshkit._optional import require

        require("pyvista", "meshkit demo (screenshots; --no-images skips them)")
        require("matplotlib", "meshkit demo (plots; --no-images skips them)")
    outdir = Path(args.outdir)
    if outdir.exists() and not outdir.is_dir():
        raise UsageError(f"{outdir} exists and is not a folder")
    outdir.mkdir(parents=True, exist_ok=True)
    ctx = Context(outdir, args.images)
    jobs = [j for j in JOBS if not args.only or j.name in args.only]
    sections = []
    from ._common import compile_notice

    compile_notice(("qem", "collapse_loop"))
    for j in jobs:
        t0 = time.perf_counter()
        ctx._job = j.name
        before = len(ctx.files)
        sections.append((j, j.run(ctx)))
        print(f"demo: {j.name}: {len(ctx.files) - before} files in "
              f"{time.perf_counter() - t0:.1f} s", file=sys.stderr)
    md, page = _reports(ctx, sections)
    _write_text(outdir / "report.md", md)
    _write_text(outdir / "report.html", page)
    ctx.files += ["report.md", "report.html", "files.json"]
    _write_text(outdir / "files.json", json.dumps(ctx.files, indent=1) + "\n")
    for rel in ctx.files:
        print(f"wrote {(outdir / rel).as_posix()}")
    return 0
