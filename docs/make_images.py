"""Render the images of docs/ off-screen with PyVista (run: python docs/make_images.py)."""

from pathlib import Path

import numpy as np

import meshkit as mk
from meshkit import shapes, viz

OUT = Path(__file__).resolve().parent / "images"


def patch():
    """A small triangulated hexagonal patch: a valence-6 vertex and its neighbours."""
    ang = np.arange(6) * np.pi / 3
    ring = np.c_[np.cos(ang), np.sin(ang), np.zeros(6)]
    outer = np.c_[2 * np.cos(ang + np.pi / 6), 2 * np.sin(ang + np.pi / 6), np.zeros(6)]
    v = np.vstack([[[0, 0, 0]], ring, outer * 0.95])
    faces = [[0, 1 + i, 1 + (i + 1) % 6] for i in range(6)]
    faces += [[1 + i, 7 + i, 1 + (i + 1) % 6] for i in range(6)]
    return mk.Mesh.from_faces(v, faces)


def main():
    OUT.mkdir(exist_ok=True)
    cam = "xy"
    m = patch()
    e = m.find_edge(0, 1)
    after = m.copy()
    after.flip_edge(e)
    viz.compare(m, after, OUT / "flip.png", titles=("flip_edge(e): before", "after"),
                camera=cam, options_a={"highlight_edges": [e]},
                options_b={"highlight_edges": [e]})
    after = m.copy()
    v = after.split_edge(e, 0.5)
    new = [after.find_edge(v, int(w)) for w in after.vertex_neighbors(v)]
    viz.compare(m, after, OUT / "split.png", titles=("split_edge(e): before", "after"),
                camera=cam, options_a={"highlight_edges": [e]},
                options_b={"highlight_edges": new, "highlight_vertices": [v]})
    h = m.find_halfedge(1, 0)
    after = m.copy()
    b = after.collapse_edge(h)
    viz.compare(m, after, OUT / "collapse.png",
                titles=("collapse_edge(h), h = 1 -> 0: before", "after"),
                camera=cam, options_a={"highlight_edges": [h >> 1], "highlight_vertices": [1]},
                options_b={"highlight_vertices": [b]})
    cage = mk.read(Path(__file__).resolve().parents[1] / "data" / "cube_creases.obj")
    levels = [cage] + [mk.subdivide(cage, "catmull-clark", k) for k in (1, 3)]
    import pyvista as pv

    p = pv.Plotter(shape=(1, 3), off_screen=True, window_size=[1500, 520])
    titles = ["cage: 4 edges sharpness 2, one edge infinite, one corner 3", "1 level", "3 levels"]
    for k, (m, title) in enumerate(zip(levels, titles)):
        p.subplot(0, k)
        sharp = np.flatnonzero(m.edge_data["crease"] > 0) if "crease" in m.edge_data else []
        viz._add(p, m, highlight_edges=sharp, title=title)
        p.camera_position = "iso"
    p.link_views()
    viz._save(p, OUT / "catmull_clark_creases.png", None)
    simplification_images()
    remeshing_images()
    uv_images()
    view_images()
    bezier_images()
    print("wrote", sorted(p.name for p in OUT.glob("*.png")))


def simplification_images():
    torus = mk.read(Path(__file__).resolve().parents[1] / "data" / "bumpy_torus.obj")
    low = mk.simplify(torus, ratio=0.1)
    viz.compare(torus, low, OUT / "simplify_torus.png",
                titles=(f"bumpy_torus.obj: {torus.n_faces:,} triangles",
                        f"mk.simplify(ratio=0.1): {low.n_faces:,}"), camera="iso")
    c = shapes.cube()
    c.edge_data["crease"] = np.full(c.n_edges, np.inf)
    cube = mk.subdivide(c, "catmull-clark", 3).triangulate()
    low = mk.simplify(cube, target_faces=12)
    viz.compare(cube, low, OUT / "simplify_crease_cube.png",
                titles=(f"{cube.n_faces} triangles, 96 sharp edges", "target_faces=12"),
                camera="iso",
                options_a={"highlight_edges": np.flatnonzero(cube.edge_data["crease"] > 0)},
                options_b={"highlight_edges": np.flatnonzero(low.edge_data["crease"] > 0)})



def remeshing_images():
    shared = Path(__file__).resolve().parents[2] / "shared" / "data" / "cad" / "fandisk.obj"
    if shared.exists():
        src = mk.read(shared)
        out = mk.remesh(src, feature_angle=40)
        title = "fandisk.obj"
    else:
        src = mk.read(Path(__file__).resolve().parents[1] / "data" / "bumpy_torus.obj")
        out = mk.remesh(src)
        title = "bumpy_torus.obj"
    viz.compare(src, out, OUT / "remesh_fandisk.png",
                titles=(f"{title}: {src.n_faces:,} triangles",
                        f"mk.remesh(feature_angle=40): {out.n_faces:,}"), camera="iso",
                options_b={"highlight_edges": np.flatnonzero(out.edge_data["feature"] > 0)})


#: The two views of docs/uv.md (spot faces -z, y up): a close-up of the head and the whole cow
#: seen from about 8 times farther with the same lens.
UV_CLOSE = dict(eye=(-0.7, 0.9, -1.6), target=(0.0, 0.6, -0.3), up=(0, 1, 0), fov=40,
                size=(1920, 1080))
UV_FAR = dict(eye=(-5.6, 3.0, -11.2), target=(0.0, 0.1, 0.15), up=(0, 1, 0), fov=40,
              size=(1920, 1080))


def uv_images():
    """Spot coloured by stretch, and the D histograms of a close and a far view (spot is in
    ../shared; without it the bundled UV sphere stands in)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import pyvista as pv

    spot = Path(__file__).resolve().parents[2] / "shared" / "data" / "keenan" / \
        "spot_triangulated.obj"
    if not spot.exists():
        print("uv images need ../shared/data/keenan/spot_triangulated.obj: skipped")
        return
    mesh = mk.read(spot)
    rep = mk.uv_footprint(mesh, texture_size=1024)
    stretch = rep.face_values("stretch_l2")
    flipped = rep.face_values("flipped") > 0
    p = pv.Plotter(shape=(1, 2), off_screen=True, window_size=[1500, 620])
    views = [[(2.6, 1.2, 3.2), (0, 0.1, 0.15), (0, 1, 0)],
             [(-2.6, 1.2, -3.2), (0, 0.1, 0.15), (0, 1, 0)]]
    for k, view in enumerate(views):
        p.subplot(0, k)
        poly = viz.to_pyvista(mesh)
        poly.cell_data["stretch L2"] = np.log2(np.clip(stretch[mesh.face_loops()[0]],
                                                       2 ** -2, 2 ** 2))
        p.add_mesh(poly, scalars="stretch L2", cmap="coolwarm", clim=(-2, 2),
                   show_edges=False,
                   scalar_bar_args={"title": "log2 stretch L2 (> 0: more texels than average)"})
        p.add_mesh(viz.to_pyvista(mesh).extract_cells(np.flatnonzero(flipped[
            mesh.face_loops()[0]])), style="wireframe", color="black", line_width=1)
        p.add_text("spot, texture 1024^2: stretch L2 per face (from behind)" if k == 0 else
                   "from the front; wireframe: the flipped (mirrored) ear", font_size=11)
        p.camera_position = view
    viz._save(p, OUT / "uv_spot_stretch.png", None)

    fig, axes = plt.subplots(1, 2, figsize=(10, 3.4), constrained_layout=True, sharey=False)
    for ax, (name, view) in zip(axes, (("close", UV_CLOSE), ("far", UV_FAR))):
        r = mk.uv_footprint(mesh, texture_size=1024, camera=mk.Camera(**view))
        h = r.summary["camera"]["D_histogram"]
        e = np.asarray(h["edges"])
        ax.bar(e[:-1], h["pixels"], width=np.diff(e), align="edge", color="tab:green")
        ax.axvline(0, color="k", lw=0.8)
        c = r.summary["camera"]
        ax.set_title(f"{name} view: {c['covered_pixels']:,} pixels, "
                     f"{100 * c['magnified_share']:.0f}% magnified, "
                     f"{100 * c['minified_share']:.0f}% minified", fontsize=10)
        ax.set_xlabel("D = log2 texels per pixel (1024^2 texture, 1920x1080 image)")
        ax.set_ylabel("pixels")
    fig.savefig(OUT / "uv_spot_lod.png", dpi=110)
    plt.close(fig)
def view_images():
    """What `meshkit view` highlights, and a distance colouring (docs/guide.md)."""
    data = Path(__file__).resolve().parents[1] / "data"
    fin = mk.Mesh.from_faces([[0, 0, 0], [1, 0, 0], [0.5, 0.8, 0], [0.5, -0.8, 0],
                              [0.5, 0.2, 0.8]], [[0, 1, 2], [1, 0, 3], [0, 1, 4]], repair=True)
    viz.view([mk.read(data / "grid_open.obj"), mk.read(data / "cube_creases.obj"), fin],
             OUT / "view_highlights.png", window_size=(1500, 500),
             titles=["boundary (grid_open.obj)", "creases (cube_creases.obj)",
                     "non-manifold edge, cut open"])
    torus = mk.read(data / "bumpy_torus.obj")
    low = mk.simplify(torus, ratio=0.1)
    viz.view([torus, low], OUT / "view_distance.png", scalars="distance",
             titles=["input: distance to the 10%", "10%: distance to the input"], window_size=(1400, 600))


if __name__ == "__main__":
    main()


def de_casteljau_figure(path):
    """The de Casteljau construction of a cubic at t = 0.4 (matplotlib, off-screen)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    p = np.array([[0.0, 0.0], [1.0, 2.2], [3.2, 2.4], [4.0, 0.3]])
    t = 0.4
    curve = mk.BezierCurve(p)
    fig, ax = plt.subplots(figsize=(7.5, 4.2), dpi=110)
    xy = curve.evaluate(np.linspace(0, 1, 200))
    ax.plot(xy[:, 0], xy[:, 1], color="black", lw=2.5, label="curve")
    levels = [p]
    while len(levels[-1]) > 1:
        q = levels[-1]
        levels.append((1 - t) * q[:-1] + t * q[1:])
    colours = ["tab:blue", "tab:green", "tab:orange", "tab:red"]
    names = ["control points P0..P3", "level 1", "level 2", "C(0.4)"]
    for q, c, name in zip(levels, colours, names):
        ax.plot(q[:, 0], q[:, 1], "-o", color=c, lw=1.2, ms=6, label=name)
    for k, q in enumerate(p):
        ax.annotate(f"P{k}", q, textcoords="offset points", xytext=(6, 6))
    left, right = curve.split(t)
    ax.plot(left.control_points[:, 0], left.control_points[:, 1], ":", color="purple", lw=1,
            label="left half's control polygon")
    ax.set_title("de Casteljau at t = 0.4: repeated linear interpolation gives C(0.4);\n"
                 "the first point of each level is the left half's control polygon",
                 fontsize=9)
    ax.set_aspect("equal")
    ax.axis("off")
    ax.legend(loc="lower center", fontsize=8, ncol=3, bbox_to_anchor=(0.5, -0.22))
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def bezier_images():
    de_casteljau_figure(OUT / "de_casteljau.png")
    patches = mk.read_bpt(Path(__file__).resolve().parents[1] / "data" / "teapot.bpt")
    uniform = mk.tessellate(patches, resolution=14, reverse=True)
    adaptive = mk.tessellate(patches, tolerance=1e-3, reverse=True)
    cam = [(7.5, -6.5, 5.5), (0.3, 0.0, 1.4), (0.0, 0.0, 1.0)]
    viz.compare(uniform, adaptive, OUT / "teapot_uniform_adaptive.png",
                titles=(f"resolution=14: {uniform.n_faces:,} triangles",
                        f"tolerance=1e-3: {adaptive.n_faces:,} triangles"),
                window_size=(1400, 620), camera=cam,
                options_a={"scalars": uniform.face_data["patch"], "cmap": "tab20"},
                options_b={"scalars": adaptive.face_data["patch"], "cmap": "tab20"})
