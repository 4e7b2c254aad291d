"""Property-based fuzzing (hypothesis): arbitrary arrays into Mesh.from_faces, and random
sequences of operators on random meshes. Oracles: every accepted input is a valid mesh whose
faces are the input faces (a set comparison), every refusal is a typed meshkit error, and every
operator result passes validate() with finite positions."""

import os
import tempfile

import numpy as np
from hypothesis import HealthCheck, given, settings, strategies as st

import meshkit as mk
from meshkit import shapes

from ..conftest import face_set

# -- from_faces ----------------------------------------------------------------------------------

INDEX_VALUES = st.one_of(
    st.integers(-3, 12),
    st.integers(-2 ** 70, 2 ** 70),
    st.floats(allow_nan=True, allow_infinity=True, width=64),
    st.sampled_from([0.0, 1.0, 2.0, 2.5, -1.0]),
)


@st.composite
def face_inputs(draw):
    """Faces in every form a caller might pass, well-formed or not."""
    kind = draw(st.sampled_from(["int_array", "float_array", "lists", "ragged", "objects",
                                 "empty_rows", "nested"]))
    n = draw(st.integers(0, 6))
    if kind == "int_array":
        k = draw(st.integers(0, 5))
        return np.array(draw(st.lists(st.lists(st.integers(-2, 9), min_size=k, max_size=k),
                                      min_size=n, max_size=n)), dtype=np.int64).reshape(n, k)
    if kind == "float_array":
        k = draw(st.integers(1, 4))
        vals = draw(st.lists(INDEX_VALUES, min_size=n * k, max_size=n * k))
        return np.array(vals, dtype=np.float64).reshape(n, k)
    if kind == "lists":
        return draw(st.lists(st.lists(st.integers(-1, 9), min_size=0, max_size=6), max_size=6))
    if kind == "ragged":
        return draw(st.lists(st.lists(st.one_of(st.integers(0, 9), st.lists(st.integers(0, 9),
                                                                            max_size=3)),
                                      max_size=4), max_size=4))
    if kind == "objects":
        return draw(st.lists(st.one_of(st.none(), st.text(max_size=3), st.integers(0, 9),
                                       st.lists(INDEX_VALUES, max_size=4)), max_size=4))
    if kind == "empty_rows":
        return [np.zeros((draw(st.integers(0, 50)), 0), int)] + [[0, 1, 2]] * draw(
            st.integers(0, 2))
    return [[[0, 1, 2]]] * max(n, 1)


@st.composite
def vertex_inputs(draw):
    n = draw(st.integers(0, 10))
    kind = draw(st.sampled_from(["ok", "ok", "ok", "nan", "2d", "bad_shape"]))
    v = np.array(draw(st.lists(st.floats(-10, 10), min_size=3 * n, max_size=3 * n))).reshape(n, 3)
    if kind == "nan" and n:
        v[draw(st.integers(0, n - 1)), 0] = np.nan
    elif kind == "2d":
        v = v[:, :2]
    elif kind == "bad_shape":
        v = v.reshape(-1)
    return v


@settings(max_examples=300, deadline=None, suppress_health_check=list(HealthCheck))
@given(vertex_inputs(), face_inputs(), st.booleans())
def test_from_faces_accepts_valid_or_raises_typed(vertices, faces, repair):
    try:
        m = mk.Mesh.from_faces(vertices, faces, repair=repair)
    except mk.MeshkitError:
        return
    m.validate()
    assert np.isfinite(m.positions).all()
    if not repair:
        # accepted as given: the mesh's faces are exactly the input faces
        v, f = m.to_faces()
        rows = [np.asarray(x).ravel().tolist() for x in faces] if len(faces) else []
        assert face_set(v, f) == face_set(None, [[int(i) for i in r] for r in rows])


# -- random operator sequences -----------------------------------------------------------------------

BASES = {
    "tetrahedron": lambda: shapes.tetrahedron(),
    "cube": lambda: shapes.cube(),
    "icosphere": lambda: shapes.icosphere(1),
    "torus_quads": lambda: shapes.torus(1.0, 0.3, 8, 6, quads=True),
    "grid": lambda: shapes.grid(4, 3),
    "grid_quads": lambda: shapes.grid(3, 3, quads=True),
    "pentagon": lambda: mk.Mesh.from_faces(
        np.column_stack([np.cos(np.arange(5) * 1.2566), np.sin(np.arange(5) * 1.2566),
                         np.zeros(5)]), [np.arange(5)]),
    "pillow": lambda: mk.Mesh.from_faces(np.eye(3), [[0, 1, 2], [0, 2, 1]]),
    "flat": lambda: mk.Mesh.from_faces([[0, 0, 0], [1, 0, 0], [2, 0, 0], [1, 1, 0]],
                                       [[0, 1, 3], [1, 2, 3]]),
}

OPS = ["triangulate", "loop", "catmull_clark", "simplify", "remesh", "flip", "split",
       "collapse", "compact", "roundtrip_obj", "roundtrip_ply", "scale"]


def _apply(m, op, rng):
    if op == "triangulate":
        return m.triangulate()
    if op == "loop":
        if not m.is_triangle_mesh():
            m = m.triangulate()
        return mk.subdivide(m, "loop")
    if op == "catmull_clark":
        return mk.subdivide(m, "catmull-clark")
    if op == "simplify":
        return mk.simplify(m, ratio=float(rng.uniform(0.05, 1.0)))
    if op == "remesh":
        return mk.remesh(m, iterations=1)
    if op in ("flip", "split", "collapse"):
        m = m.copy()
        live = np.flatnonzero(~m.e_dead)
        for e in rng.permutation(live)[:5]:
            e = int(e)
            if op == "flip" and m.can_flip_edge(e):
                m.flip_edge(e)
            elif op == "split" and m.can_split_edge(e):
                m.split_edge(e, float(rng.uniform(0.1, 0.9)))
            elif op == "collapse" and m.can_collapse_edge(2 * e):
                m.collapse_edge(2 * e)
            m.validate()
        return m
    if op == "compact":
        return m.compacted()
    if op == "scale":
        m = m.copy()
        m.positions = m.positions * float(rng.choice([1e-150, 1e150, 3.0]))
        return m
    with tempfile.TemporaryDirectory() as d:
        path = os.path.join(d, "m." + op.split("_")[1])
        mk.write(m, path)
        return mk.read(path)


@settings(max_examples=40, deadline=None, suppress_health_check=list(HealthCheck))
@given(st.sampled_from(sorted(BASES)), st.lists(st.sampled_from(OPS), min_size=1, max_size=3),
       st.integers(0, 2 ** 32 - 1))
def test_random_operator_sequences_stay_valid(base, ops, seed):
    rng = np.random.default_rng(seed)
    m = BASES[base]()
    m.positions = m.positions + 1e-3 * rng.standard_normal(m.positions.shape)
    for op in ops:
        if m.n_faces > 3000 and op in ("loop", "catmull_clark"):
            continue
        try:
            m = _apply(m, op, rng)
        except mk.MeshkitError as exc:
            # the refusals meshkit documents; anything else is a bug
            msg = str(exc)
            assert ("pillow" in msg or "no faces" in msg or "coincide" in msg
                    or "below 1e-4" in msg), msg
            return
        m.validate()
        assert np.isfinite(m.positions).all()
