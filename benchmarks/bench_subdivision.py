"""Subdivision side by side: Loop against OpenSubdiv C++, igl.loop, pymeshlab and trimesh;
Catmull-Clark against OpenSubdiv C++ and pymeshlab. meshkit's time includes building the output
as a valid half-edge Mesh.

OpenSubdiv's time is the one the osd_ref oracle (../shared/tools/osd_ref, or $MESHKIT_OSD_REF)
reports itself with ``--reps``: the median of TopologyRefinerFactory::Create + RefineUniform +
Interpolate, one thread, without its OBJ parsing and writing. The anchor is skipped, with a
note, where the oracle is not built."""

import re
import subprocess
import tempfile
from pathlib import Path

import numpy as np

from ._harness import Group, quiet_stdout

OSD = "OpenSubdiv C++ (osd_ref)"


def _add_osd(g, mesh, scheme, levels, reps=7):
    """Time ``osd_ref --reps`` on ``mesh`` (its own Create + Refine + Interpolate median) as
    the OSD anchor of group g; True if it ran."""
    import meshkit as mk
    from meshkit.crossval import find_osd_oracle

    oracle = find_osd_oracle()
    if oracle is None:
        g.add_measured(OSD, float("nan"), note="skipped: osd_ref not built "
                       "(../shared/tools/osd_ref/build.sh, or set MESHKIT_OSD_REF)")
        return False
    with tempfile.TemporaryDirectory(prefix="meshkit-bench-osd-") as tmp:
        src, dst = Path(tmp) / "in.obj", Path(tmp) / "out.obj"
        mk.write(mesh, src)
        r = subprocess.run([str(oracle), "--scheme", scheme, "--levels", str(levels),
                            "--reps", str(reps), str(src), str(dst)],
                           capture_output=True, text=True)
    m = re.search(r"median_total=([0-9.eE+-]+)", r.stderr)
    if r.returncode != 0 or m is None:
        g.add_measured(OSD, float("nan"), note=f"skipped: osd_ref failed ({r.returncode}): "
                       f"{r.stderr.strip()[-200:]}")
        return False
    g.add_measured(OSD, float(m.group(1)), note=f"create+refine+interpolate, median of {reps}")
    return True


def _icosphere(sub):
    import trimesh

    t = trimesh.creation.icosphere(sub)
    return np.asarray(t.vertices, np.float64), np.asarray(t.faces, np.int32)


def _pymeshlab_set(v, faces, polygons=False):
    import pymeshlab

    ms = pymeshlab.MeshSet()
    with quiet_stdout():  # pymeshlab's polygon constructor prints a line from C++
        if polygons:
            ms.add_mesh(pymeshlab.Mesh(vertex_matrix=v, face_list_of_indices=[
                np.asarray(f, np.uint32) for f in faces]))
        else:
            ms.add_mesh(pymeshlab.Mesh(v, faces))
    return ms


def loop_groups(quick):
    import igl
    import pymeshlab
    import trimesh

    import meshkit as mk

    mk.subdivide(mk.shapes.icosphere(1), "loop")
    cases = [(6, 1), (7, 1), (6, 2)] if not quick else [(5, 1), (6, 1)]
    groups = []
    for sub, levels in cases:
        v, f = _icosphere(sub)
        mesh = mk.Mesh.from_faces(v, f)
        g = Group(f"loop x{levels} {len(f) // 1000}k tri")
        rep = 3
        # as many repeats as osd_ref's (the anchor with the tightest target)
        g.add("meshkit", lambda: mk.subdivide(mesh, "loop", levels), repeat=7)
        g.add("igl.loop", lambda: igl.loop(v, f, levels), repeat=rep)
        g.add("pymeshlab (threshold 0)", lambda ms: ms.meshing_surface_subdivision_loop(
            loopweight="Loop", iterations=levels, threshold=pymeshlab.PureValue(0)),
            repeat=rep, setup=lambda: _pymeshlab_set(v, f))
        g.add("trimesh.subdivide_loop", lambda: trimesh.remesh.subdivide_loop(v, f, levels),
              repeat=1)
        has_osd = _add_osd(g, mesh, "loop", levels)
        if (sub, levels) == (7, 1):
            g.targets.append(("igl.loop", 0.35))
            if has_osd:
                g.targets.append((OSD, 1.0))
        for anchor in ("igl.loop", "pymeshlab (threshold 0)", "trimesh.subdivide_loop"):
            if not (anchor == "igl.loop" and (sub, levels) == (7, 1)):   # 0.35 above
                g.targets.append((anchor, 1.0))
        groups.append(g)
    return groups


def catmull_clark_groups(quick):
    import meshkit as mk

    mk.subdivide(mk.shapes.cube(), "catmull-clark")
    n_major, n_minor = (200, 125) if quick else (400, 250)
    mesh = mk.shapes.torus(1.0, 0.3, n_major, n_minor, quads=True)
    v, f = mesh.to_faces()
    groups = []
    for levels in (1, 2):
        g = Group(f"catmull-clark x{levels} {len(f) // 1000}k quads")
        g.add("meshkit", lambda: mk.subdivide(mesh, "catmull-clark", levels), repeat=7)
        g.add("pymeshlab", lambda ms: ms.meshing_surface_subdivision_catmull_clark(
            iterations=levels), repeat=3, setup=lambda: _pymeshlab_set(v, f, polygons=True))
        has_osd = _add_osd(g, mesh, "catmark", levels)
        if levels == 1:
            g.targets.append(("pymeshlab", 0.2))
            if has_osd and not quick:
                g.targets.append((OSD, 1.0))
        groups.append(g)
    return groups


def groups(quick):
    return loop_groups(quick) + catmull_clark_groups(quick)
