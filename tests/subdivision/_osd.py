"""Random crease cases run through the OpenSubdiv oracle ``osd_ref`` (../shared/tools/osd_ref).

The oracle is a small C++ program built against OpenSubdiv 3.5 (``apt-get install
libosd-dev``, then ``../shared/tools/osd_ref/build.sh``). :func:`find_oracle` looks for it in
``$MESHKIT_OSD_REF``, next to its sources, then on ``PATH``; tests that need it skip when it is
absent.
"""

import os
import shutil
import subprocess
from pathlib import Path

import numpy as np

import meshkit as mk
from meshkit import shapes

SHARPNESS = (0.3, 0.8, 1.0, 1.05, 1.5, 2.2, 3.7, 10.0)


def find_oracle(shared):
    """Path of an executable osd_ref, or None."""
    candidates = [os.environ.get("MESHKIT_OSD_REF"),
                  str(Path(shared) / "tools" / "osd_ref" / "osd_ref"),
                  shutil.which("osd_ref")]
    for c in candidates:
        if c and Path(c).is_file() and os.access(c, os.X_OK):
            return Path(c)
    return None


def random_case(rng, kind):
    """A jittered control mesh with a random quarter of its edges semi-sharp or sharp and one
    random vertex corner: (vertices, faces, creases [(a, b, s)], corners [(v, s)], scheme)."""
    if kind == "cube":
        m, scheme = shapes.cube(), "catmull-clark"
        m = mk.subdivide(m, "catmull-clark", 1)
    elif kind == "grid":
        m, scheme = shapes.grid(4, 3), "catmull-clark"
    elif kind == "mixed":
        v = np.array([[0, 0, 0], [1, 0, 0], [2, 0, 0], [0, 1, 0], [1, 1, 0.3], [2, 1, 0],
                      [0.5, 2, 0], [1.5, 2, 0.2]], float)
        f = [[0, 1, 4, 3], [1, 2, 5, 4], [3, 4, 6], [4, 7, 6], [4, 5, 7]]
        m, scheme = mk.Mesh.from_faces(v, f), "catmull-clark"
    else:
        m, scheme = shapes.icosphere(1), "loop"
    v, f = m.to_faces()
    v = v + rng.normal(scale=0.03, size=v.shape)
    f = [list(map(int, x)) for x in f]
    edges = sorted({tuple(sorted((a[i], a[(i + 1) % len(a)]))) for a in f for i in range(len(a))})
    pick = rng.choice(len(edges), size=max(1, len(edges) // 4), replace=False)
    creases = [(edges[i][0], edges[i][1], float(rng.choice(SHARPNESS))) for i in pick]
    corners = [(int(rng.integers(len(v))), float(rng.choice((0.5, 2.0, 10.0))))]
    return v, f, creases, corners, scheme


def write_obj(path, v, f, creases, corners):
    lines = [f"v {x:.17g} {y:.17g} {z:.17g}" for x, y, z in v]
    lines += ["f " + " ".join(str(i + 1) for i in face) for face in f]
    lines += [f"t crease 2/1/0 {a} {b} {s!r}" for a, b, s in creases]
    lines += [f"t corner 1/1/0 {a} {s!r}" for a, s in corners]
    Path(path).write_text("\n".join(lines) + "\n")


def run_oracle(oracle, src, dst, scheme, level, boundary, crease_rule):
    args = [str(oracle), "--scheme", "loop" if scheme == "loop" else "catmark",
            "--levels", str(level), "--boundary", boundary.replace("_", "-"), "--quiet"]
    if crease_rule == "chaikin":
        args.append("--chaikin")
    subprocess.run(args + [str(src), str(dst)], check=True, capture_output=True, timeout=60)
