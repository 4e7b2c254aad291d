"""The half-edge mesh: struct-of-arrays connectivity, attribute tables, tombstones.

See docs/conventions.md for the layout diagram and the invariants. In short:

- halfedges come in pairs, ``twin(h) = h ^ 1``, ``edge(h) = h >> 1``, ``halfedge(e, i) = 2 e + i``;
- ``he_next``/``he_prev`` walk a face loop or an explicit boundary loop (``he_face == -1``);
- ``he_tail[h]`` is the origin of ``h``, ``tip(h) = he_tail[h ^ 1]``; corner k of face f is the
  halfedge leaving vertex k inside f, so corner attributes are indexed by halfedge;
- ``v_he[v]`` is an outgoing halfedge, the outgoing *boundary* halfedge on a boundary vertex,
  -1 on an isolated vertex; ``f_he[f]`` is any halfedge of the face (corner 0 after construction);
- deleted elements are tombstoned (``v_dead``, ``e_dead``, ``f_dead``) until :meth:`Mesh.compact`.

Buffers have a capacity that grows by doubling; the public array properties are read-only views
trimmed to the slots in use (live and dead); ``n_vertices`` and friends count live elements.
"""

from collections.abc import MutableMapping
from dataclasses import dataclass, field

import numpy as np

from ._kernels import E_LIVE, E_SLOTS, F_LIVE, F_SLOTS, V_LIVE, V_SLOTS, Status
from .errors import InvalidInputError, TopologyError

__all__ = ["Mesh", "AttributeTable", "Topology"]

INDEX = np.int32

# Attributes with a fixed meaning get a fixed dtype and trailing shape (DESIGN section 2).
_KNOWN = {
    ("vertex", "position"): (np.float64, (3,)),
    ("vertex", "corner"): (np.float64, ()),
    ("edge", "crease"): (np.float64, ()),
    ("corner", "uv"): (np.float64, (2,)),
}

def _check_known(kind, name, arr):
    """No NaN or inf enters a mesh through positions; sharpness is a number >= 0 (inf allowed)."""
    if name == "position":
        if np.isfinite(arr).all():         # one flat pass (a reduction along axis -1 is slow)
            return
        ok = np.isfinite(arr).all(axis=-1) if arr.ndim > 1 else np.isfinite(arr)
        if not ok.all():
            i = int(np.flatnonzero(~ok)[0])
            raise InvalidInputError(f"vertex {i} has a non-finite position {arr[i].tolist()}")
    elif name in ("corner", "crease"):
        bad = np.isnan(arr) | (arr < 0)
        if bad.any():
            i = int(np.flatnonzero(bad)[0])
            what = "vertex" if kind == "vertex" else "edge"
            raise InvalidInputError(f"{what} {i} has {name} sharpness {arr[i]!r}; sharpness is a "
                                    f"number >= 0 (inf or >= 10: infinitely sharp)")


_SLOT_INDEX = {"vertex": V_SLOTS, "edge": E_SLOTS, "face": F_SLOTS}


class AttributeTable(MutableMapping):
    """Named per-element arrays of one element kind (vertex, edge, face or corner).

    ``table[name]`` is a view of the rows in use (one per slot, dead slots included), so
    ``mesh.vertex_data["corner"][v]`` is vertex v's value. Assigning an array whose leading
    dimension is not the number of slots raises :class:`InvalidInputError`. Growth and
    compaction of the mesh go through the table, so attributes never fall out of step with the
    connectivity. Corner attributes are indexed by halfedge (boundary halfedges have rows too,
    holding no meaningful value).
    """

    def __init__(self, mesh, kind, capacity):
        # the mesh's counts array, not the mesh: a table that pointed back at its mesh would
        # make every Mesh a reference cycle, freed only by the cycle collector (a loop that
        # builds large meshes would then keep several generations of them alive)
        self._counts = mesh._counts
        self.kind = kind
        self._capacity = int(capacity)
        self._data = {}

    @property
    def size(self):
        """Rows in use (slots, live and dead)."""
        c = self._counts
        if self.kind == "corner":
            return 2 * int(c[E_SLOTS])
        return int(c[_SLOT_INDEX[self.kind]])

    def __getitem__(self, name):
        return self._data[name][: self.size]

    def raw(self, name):
        """The whole buffer, capacity rows long (for kernels)."""
        return self._data[name]

    def __setitem__(self, name, value):
        if not isinstance(name, str) or not name:
            raise InvalidInputError(f"attribute names are non-empty strings, got {name!r}")
        arr = np.asarray(value)
        known = _KNOWN.get((self.kind, name))
        if known is not None:
            dtype, tail = known
            if arr.shape[1:] != tail:
                raise InvalidInputError(
                    f"{self.kind} attribute {name!r} must have shape (n, {', '.join(map(str, tail))})"
                    if tail else f"{self.kind} attribute {name!r} must have shape (n,)"
                    f"; got {arr.shape}")
            try:
                arr = arr.astype(dtype, copy=False)
            except (TypeError, ValueError):
                raise InvalidInputError(f"{self.kind} attribute {name!r} must hold numbers, "
                                        f"not {arr.dtype}") from None
            _check_known(self.kind, name, arr)
        if arr.ndim == 0:
            raise InvalidInputError(f"{self.kind} attribute {name!r} must be an array, one row per {self.kind}")
        n = arr.shape[0]
        size = self.size
        if n != size and n != self._capacity:
            raise InvalidInputError(
                f"{self.kind} attribute {name!r} has {n} rows but the mesh has {size} {self.kind} slots")
        old = self._data.get(name)
        if old is not None and old.shape[1:] == arr.shape[1:] and old.dtype == arr.dtype:
            old[:n] = arr  # keep existing views valid
            return
        buf = np.zeros((self._capacity,) + arr.shape[1:], dtype=arr.dtype)
        buf[:n] = arr
        self._data[name] = buf

    def _adopt(self, name, arr):
        """Store ``arr`` as attribute ``name`` without copying it (for constructors that made
        the array themselves): it must be C-contiguous with exactly ``capacity`` rows and, for
        the known attributes, the right dtype and row shape."""
        known = _KNOWN.get((self.kind, name))
        ok = (isinstance(arr, np.ndarray) and arr.ndim >= 1 and arr.flags.c_contiguous
              and arr.shape[0] == self._capacity)
        if ok and known is not None:
            ok = arr.dtype == known[0] and arr.shape[1:] == known[1]
        if not ok:
            self[name] = arr          # the checked, copying path
            return
        if known is not None:
            _check_known(self.kind, name, arr)
        self._data[name] = arr

    def __delitem__(self, name):
        if self.kind == "vertex" and name == "position":
            raise InvalidInputError("vertex positions cannot be deleted")
        del self._data[name]

    def __iter__(self):
        return iter(self._data)

    def __len__(self):
        return len(self._data)

    def __repr__(self):
        items = ", ".join(f"{k}: {v.dtype}{list(v.shape[1:])}" for k, v in self._data.items())
        return f"AttributeTable({self.kind}, {{{items}}})"

    # -- used by Mesh only ------------------------------------------------------------------
    def _resize(self, capacity):
        for name, arr in self._data.items():
            buf = np.zeros((capacity,) + arr.shape[1:], dtype=arr.dtype)
            n = min(capacity, arr.shape[0])
            buf[:n] = arr[:n]
            self._data[name] = buf
        self._capacity = int(capacity)

    def _take(self, old_to_new, n):
        """Keep the n rows whose ``old_to_new`` entry is >= 0, in order; capacity becomes n."""
        if self._data:      # (an empty table needs no row index)
            index = np.flatnonzero(old_to_new >= 0)
            for name, arr in self._data.items():
                self._data[name] = arr[index]     # fancy indexing: already a new array
        self._capacity = int(n)

    def _copy_to(self, other):
        other._capacity = self._capacity
        other._data = {k: v.copy() for k, v in self._data.items()}


@dataclass
class Topology:
    """Topological summary of a mesh (see :meth:`Mesh.topology`).

    ``genus`` is the sum over connected components (isolated vertices excluded) of
    ``(2 - chi_c - b_c) / 2``, with ``chi_c`` the Euler characteristic and ``b_c`` the number of
    boundary loops of component c; meshkit meshes are oriented, so this is an integer.
    """

    n_vertices: int
    n_edges: int
    n_faces: int
    n_isolated_vertices: int
    n_boundary_edges: int
    n_boundary_loops: int
    n_components: int
    euler_characteristic: int
    genus: int
    face_degrees: dict = field(default_factory=dict)

    @property
    def is_closed(self):
        return self.n_boundary_edges == 0

    def as_dict(self):
        d = dict(self.__dict__)
        d["face_degrees"] = {int(k): int(v) for k, v in self.face_degrees.items()}
        d["is_closed"] = self.is_closed
        return d


def _readonly(a):
    v = a.view()
    v.flags.writeable = False
    return v


class Mesh:
    """Half-edge mesh of polygons with boundaries (see the module docstring and
    docs/conventions.md).

    Build one with :meth:`Mesh.from_faces`, the readers in :mod:`meshkit.io` or
    :mod:`meshkit.shapes`. Algorithms return new meshes; methods that change this mesh in place
    say so.
    """

    def __init__(self):
        self._counts = np.zeros(6, np.int64)
        self._he_next = np.empty(0, INDEX)
        self._he_prev = np.empty(0, INDEX)
        self._he_tail = np.empty(0, INDEX)
        self._he_face = np.empty(0, INDEX)
        self._v_he = np.empty(0, INDEX)
        self._f_he = np.empty(0, INDEX)
        self._v_dead = np.empty(0, np.bool_)
        self._e_dead = np.empty(0, np.bool_)
        self._f_dead = np.empty(0, np.bool_)
        self.vertex_data = AttributeTable(self, "vertex", 0)
        self.edge_data = AttributeTable(self, "edge", 0)
        self.face_data = AttributeTable(self, "face", 0)
        self.corner_data = AttributeTable(self, "corner", 0)
        self.vertex_data._data["position"] = np.zeros((0, 3))
        self._version = 0
        self._cache = {}
        #: What ``from_faces(..., repair=True)`` changed (a :class:`meshkit.build.BuildInfo`),
        #: else None.
        self.build_info = None

    # -- construction -------------------------------------------------------------------------
    @classmethod
    def from_faces(cls, vertices, faces, *, repair=False, vertex_data=None, face_data=None,
                   corner_data=None):
        """Build a mesh from vertex positions and faces.

        Parameters
        ----------
        vertices : (n_vertices, 3) float
            Positions (an (n, 2) array is placed in the z = 0 plane).
        faces : (n_faces, k) int or sequence of int sequences
            Vertex indices of each face, counter-clockwise seen from outside; mixed polygon sizes
            are allowed as a list of sequences.
        repair : bool
            If False (default), non-manifold or inconsistently oriented input raises
            :class:`NonManifoldError`. If True, faces with fewer than 3 distinct vertices are
            dropped, surfaces are cut open along non-manifold edges and non-manifold vertices are
            split into one vertex per fan; ``mesh.build_info`` records what changed.
        vertex_data, face_data : dict of name -> array, optional
            Attributes, one row per input vertex / face.
        corner_data : dict of name -> array, optional
            Attributes per face corner, in face order (all corners of face 0, then face 1, ...),
            e.g. ``{"uv": (n_corners, 2) float}``.

        Returns
        -------
        Mesh

        Raises
        ------
        InvalidInputError
            Bad shapes, indices out of range, non-finite coordinates.
        NonManifoldError
            Without ``repair``: an edge with more than two faces, two faces using an edge in the
            same direction (inconsistent orientation), a vertex whose faces form several fans, or
            a face repeating a vertex. The message names the first elements and the counts.

        Notes
        -----
        Unreferenced vertices are kept as isolated vertices (``v_he == -1``), never renumbered.
        Edges are numbered in order of their first face corner; corner k of face f is the
        halfedge ``f_he[f]`` advanced k times.
        """
        from .build import build_arrays

        return cls._from_build(build_arrays(vertices, faces, repair=repair,
                                            vertex_data=vertex_data, face_data=face_data,
                                            corner_data=corner_data))

    @classmethod
    def _from_build(cls, arrays):
        """Wrap a :class:`meshkit.build.MeshArrays` (compact connectivity and attributes, as
        :func:`~meshkit.build.build_arrays` returns it); attributes are checked and copied like
        ``table[name] = arr``."""
        m = cls._from_arrays(arrays.positions, arrays.he_next, arrays.he_prev, arrays.he_tail,
                             arrays.he_face, arrays.v_he, arrays.f_he)
        for table, attrs in ((m.vertex_data, arrays.vertex_data), (m.face_data, arrays.face_data),
                             (m.corner_data, arrays.corner_data), (m.edge_data, arrays.edge_data)):
            for name, arr in attrs.items():
                table[name] = arr
        m.build_info = arrays.build_info
        return m

    @classmethod
    def _from_arrays(cls, positions, he_next, he_prev, he_tail, he_face, v_he, f_he, *,
                     vertex_data=None, face_data=None, corner_data=None, adopt=False):
        """Wrap arrays that already satisfy the invariants (compact, no tombstones).

        The optional attribute dicts (name -> array with one row per vertex / face / halfedge)
        are taken over without copying when they are C-contiguous with the right length and
        dtype (copied and checked like ``table[name] = arr`` otherwise). ``positions`` is
        copied unless ``adopt`` (then taken over like the attributes: only for arrays the
        caller made and does not keep).
        """
        m = cls()
        nv = len(positions)
        nh = len(he_next)
        nf = len(f_he)
        m._he_next = np.ascontiguousarray(he_next, INDEX)
        m._he_prev = np.ascontiguousarray(he_prev, INDEX)
        m._he_tail = np.ascontiguousarray(he_tail, INDEX)
        m._he_face = np.ascontiguousarray(he_face, INDEX)
        m._v_he = np.ascontiguousarray(v_he, INDEX)
        m._f_he = np.ascontiguousarray(f_he, INDEX)
        m._v_dead = np.zeros(len(m._v_he), np.bool_)
        m._e_dead = np.zeros(len(m._he_next) // 2, np.bool_)
        m._f_dead = np.zeros(len(m._f_he), np.bool_)
        m._counts[:] = [nv, nh // 2, nf, nv, nh // 2, nf]
        m.vertex_data = AttributeTable(m, "vertex", len(m._v_he))
        m.edge_data = AttributeTable(m, "edge", len(m._e_dead))
        m.face_data = AttributeTable(m, "face", len(m._f_dead))
        m.corner_data = AttributeTable(m, "corner", len(m._he_next))
        if adopt:
            m.vertex_data._adopt("position", np.asarray(positions, np.float64))
        else:
            m.vertex_data["position"] = np.asarray(positions, np.float64)
        for table, extra in ((m.vertex_data, vertex_data), (m.face_data, face_data),
                             (m.corner_data, corner_data)):
            for name, arr in (extra or {}).items():
                table._adopt(name, arr)
        return m

    def copy(self):
        """A deep copy (connectivity, attributes; capacity kept)."""
        m = Mesh()
        m._counts[:] = self._counts       # in place: the attribute tables hold this array
        for name in ("_he_next", "_he_prev", "_he_tail", "_he_face", "_v_he", "_f_he",
                     "_v_dead", "_e_dead", "_f_dead"):
            setattr(m, name, getattr(self, name).copy())
        for kind in ("vertex", "edge", "face", "corner"):
            getattr(self, f"{kind}_data")._copy_to(getattr(m, f"{kind}_data"))
        return m

    # -- counts and arrays ----------------------------------------------------------------------
    @property
    def n_vertices(self):
        """Live vertices."""
        return int(self._counts[V_LIVE])

    @property
    def n_edges(self):
        """Live edges."""
        return int(self._counts[E_LIVE])

    @property
    def n_faces(self):
        """Live faces."""
        return int(self._counts[F_LIVE])

    @property
    def n_halfedges(self):
        """Live halfedges (2 per live edge, boundary halfedges included)."""
        return 2 * int(self._counts[E_LIVE])

    @property
    def n_vertex_slots(self):
        """Vertex slots in use, live and dead: the length of per-vertex arrays."""
        return int(self._counts[V_SLOTS])

    @property
    def n_edge_slots(self):
        return int(self._counts[E_SLOTS])

    @property
    def n_face_slots(self):
        return int(self._counts[F_SLOTS])

    @property
    def n_halfedge_slots(self):
        return 2 * int(self._counts[E_SLOTS])

    @property
    def is_compact(self):
        """True when there are no tombstones (every slot is live)."""
        c = self._counts
        return c[V_SLOTS] == c[V_LIVE] and c[E_SLOTS] == c[E_LIVE] and c[F_SLOTS] == c[F_LIVE]

    def _view(self, arr, n):
        return _readonly(arr[:n])

    he_next = property(lambda s: s._view(s._he_next, s.n_halfedge_slots),
                       doc="(n_halfedge_slots,) int32, read-only: next halfedge in the loop")
    he_prev = property(lambda s: s._view(s._he_prev, s.n_halfedge_slots),
                       doc="(n_halfedge_slots,) int32, read-only: previous halfedge in the loop")
    he_tail = property(lambda s: s._view(s._he_tail, s.n_halfedge_slots),
                       doc="(n_halfedge_slots,) int32, read-only: origin vertex")
    he_face = property(lambda s: s._view(s._he_face, s.n_halfedge_slots),
                       doc="(n_halfedge_slots,) int32, read-only: face, -1 on the boundary")
    v_he = property(lambda s: s._view(s._v_he, s.n_vertex_slots),
                    doc="(n_vertex_slots,) int32, read-only: outgoing halfedge (boundary one on "
                        "a boundary vertex, -1 if isolated)")
    f_he = property(lambda s: s._view(s._f_he, s.n_face_slots),
                    doc="(n_face_slots,) int32, read-only: a halfedge of the face")
    v_dead = property(lambda s: s._view(s._v_dead, s.n_vertex_slots), doc="vertex tombstones")
    e_dead = property(lambda s: s._view(s._e_dead, s.n_edge_slots), doc="edge tombstones")
    f_dead = property(lambda s: s._view(s._f_dead, s.n_face_slots), doc="face tombstones")

    @property
    def positions(self):
        """(n_vertex_slots, 3) float64 view of ``vertex_data["position"]`` (writeable).

        Assigning (``mesh.positions = arr``, ``mesh.vertex_data["position"] = arr``) refuses
        NaN and inf. Values written into the view in place are checked where they leave the
        mesh: :meth:`validate`, ``mk.write`` and every algorithm (subdivide, simplify, remesh,
        triangulate) raise InvalidInputError naming the first non-finite vertex.
        """
        return self.vertex_data["position"]

    @positions.setter
    def positions(self, value):
        self.vertex_data["position"] = value

    @property
    def version(self):
        """Incremented by every change of connectivity (cache key for derived data)."""
        return self._version

    def _touch(self):
        self._version += 1
        self._cache.clear()

    def _conn(self):
        """The connectivity record the kernels take (``_kernels.layout.Conn``): the half-edge
        buffers at full capacity and the counts. Make it again after anything that may grow
        the buffers (:meth:`reserve`, :meth:`compact`)."""
        from ._kernels.layout import Conn

        return Conn(self._he_next, self._he_prev, self._he_tail, self._he_face, self._v_he,
                    self._f_he, self._v_dead, self._e_dead, self._f_dead, self._counts)

    # -- capacity -------------------------------------------------------------------------------
    def reserve(self, n_vertices=0, n_edges=0, n_faces=0):
        """Make room (in place) for at least this many vertex / edge / face slots in total,
        growing capacity by doubling."""
        def grow(cur, need):
            cap = max(cur, 4)
            while cap < need:
                cap *= 2
            return cap

        if n_vertices > len(self._v_he):
            cap = grow(len(self._v_he), n_vertices)
            self._v_he = _resized(self._v_he, cap, -1)
            self._v_dead = _resized(self._v_dead, cap, True)
            self.vertex_data._resize(cap)
        if n_edges > len(self._e_dead):
            cap = grow(len(self._e_dead), n_edges)
            for name in ("_he_next", "_he_prev", "_he_tail", "_he_face"):
                setattr(self, name, _resized(getattr(self, name), 2 * cap, -1))
            self._e_dead = _resized(self._e_dead, cap, True)
            self.edge_data._resize(cap)
            self.corner_data._resize(2 * cap)
        if n_faces > len(self._f_he):
            cap = grow(len(self._f_he), n_faces)
            self._f_he = _resized(self._f_he, cap, -1)
            self._f_dead = _resized(self._f_dead, cap, True)
            self.face_data._resize(cap)

    @property
    def capacity(self):
        """(vertices, edges, faces) the buffers can hold without growing."""
        return len(self._v_he), len(self._e_dead), len(self._f_he)

    # -- compaction -----------------------------------------------------------------------------
    def compact(self):
        """Remove tombstoned elements, in place, keeping the order of the survivors.

        Returns
        -------
        dict
            ``{"vertex", "edge", "face", "halfedge"}`` -> (old_slots,) int64 array mapping an old
            index to its new one (-1 for removed elements). Attributes are compacted too.
        """
        from ._kernels import topology as kt
        from ._kernels.layout import Conn

        nv, ne, nf = self.n_vertex_slots, self.n_edge_slots, self.n_face_slots
        v_dead, e_dead, f_dead = self._v_dead[:nv], self._e_dead[:ne], self._f_dead[:nf]
        vmap, emap, fmap = np.empty(nv, np.int64), np.empty(ne, np.int64), np.empty(nf, np.int64)
        nv_new = kt.live_map(v_dead, vmap)
        ne_new = kt.live_map(e_dead, emap)
        nf_new = kt.live_map(f_dead, fmap)
        hmap = np.empty(2 * ne, np.int64)
        kt.halfedge_map(emap, hmap)
        maps = {"vertex": vmap, "edge": emap, "face": fmap, "halfedge": hmap}
        if self.is_compact:
            return maps
        conn = [np.empty(2 * ne_new, INDEX) for _ in range(4)]
        o_v_he = np.empty(nv_new, INDEX)
        o_f_he = np.empty(nf_new, INDEX)
        sliced = Conn(self._he_next, self._he_prev, self._he_tail, self._he_face, self._v_he,
                      self._f_he, v_dead, e_dead, f_dead, self._counts)
        kt.compact_connectivity(sliced, vmap, emap, fmap, (*conn, o_v_he, o_f_he))
        self._he_next, self._he_prev, self._he_tail, self._he_face = conn
        self._v_he, self._f_he = o_v_he, o_f_he
        self._v_dead = np.zeros(nv_new, np.bool_)
        self._e_dead = np.zeros(ne_new, np.bool_)
        self._f_dead = np.zeros(nf_new, np.bool_)
        tables = ((self.vertex_data, vmap, nv_new), (self.edge_data, emap, ne_new),
                  (self.face_data, fmap, nf_new), (self.corner_data, hmap, 2 * ne_new))
        for table, old_to_new, n in tables:
            table._take(old_to_new, n)
        self._counts[:] = [nv_new, ne_new, nf_new] * 2
        self._touch()
        return maps

    def compacted(self):
        """A compact copy (this mesh is left as it is)."""
        m = self.copy()
        m.compact()
        return m

    # -- validation -----------------------------------------------------------------------------
    def validate(self):
        """Check every half-edge invariant (docs/conventions.md); return self.

        Raises
        ------
        TopologyError
            Naming the first broken invariant and the element.
        InvalidInputError
            A live vertex has a NaN or infinite coordinate.
        """
        from ._kernels import validate as kv
        from ._kernels.layout import Conn

        out = np.zeros(2, np.int64)
        nh, nv, nf = self.n_halfedge_slots, self.n_vertex_slots, self.n_face_slots
        ne = self.n_edge_slots
        conn = Conn(self._he_next[:nh], self._he_prev[:nh], self._he_tail[:nh],
                    self._he_face[:nh], self._v_he[:nv], self._f_he[:nf], self._v_dead[:nv],
                    self._e_dead[:ne], self._f_dead[:nf], self._counts)
        status = kv.validate(conn, out)
        if status != Status.OK:
            raise TopologyError(_validation_message(Status(status), int(out[0]), int(out[1])))
        self.check_positions()
        return self

    def check_positions(self):
        """Raise InvalidInputError if a live vertex has a NaN or infinite coordinate (they can
        only get there by writing into the :attr:`positions` view in place); return self."""
        nv = self.n_vertex_slots
        pos = self.vertex_data.raw("position")[:nv]
        if np.isfinite(pos).all():      # the usual case, without a per-row reduction
            return self
        ok = np.isfinite(pos).all(axis=1) | self._v_dead[:nv]
        if not ok.all():
            i = int(np.flatnonzero(~ok)[0])
            raise InvalidInputError(f"vertex {i} has a non-finite position {pos[i].tolist()}")
        return self

    def is_valid(self):
        """True if :meth:`validate` passes."""
        try:
            self.validate()
        except (TopologyError, InvalidInputError):
            return False
        return True

    # -- navigation (single elements; vectorized forms below) ----------------------------------
    @staticmethod
    def twin(h):
        """The opposite halfedge, ``h ^ 1``."""
        return h ^ 1

    @staticmethod
    def edge(h):
        """The edge of halfedge h, ``h >> 1``."""
        return h >> 1

    @staticmethod
    def halfedge(e, i=0):
        """Halfedge ``i`` (0 or 1) of edge e, ``2 e + i``."""
        return 2 * e + i

    def tail(self, h):
        """Origin vertex of halfedge h (vectorized over arrays)."""
        return self._he_tail[h]

    def tip(self, h):
        """Destination vertex of halfedge h (vectorized over arrays)."""
        return self._he_tail[np.asarray(h) ^ 1]

    def next(self, h):
        return self._he_next[h]

    def prev(self, h):
        return self._he_prev[h]

    def face(self, h):
        """Face of halfedge h, -1 for a boundary halfedge."""
        return self._he_face[h]

    def _check_vertex(self, v):
        if not (0 <= v < self.n_vertex_slots) or self._v_dead[v]:
            raise InvalidInputError(f"vertex {v} is not a live vertex of this mesh")

    def _check_face(self, f):
        if not (0 <= f < self.n_face_slots) or self._f_dead[f]:
            raise InvalidInputError(f"face {f} is not a live face of this mesh")

    def _check_edge(self, e):
        if not (0 <= e < self.n_edge_slots) or self._e_dead[e]:
            raise InvalidInputError(f"edge {e} is not a live edge of this mesh")

    def _check_halfedge(self, h):
        if not (0 <= h < self.n_halfedge_slots) or self._e_dead[h >> 1]:
            raise InvalidInputError(f"halfedge {h} is not a live halfedge of this mesh")

    def vertex_halfedges(self, v):
        """Outgoing halfedges of vertex v, counter-clockwise, starting at ``v_he[v]`` (so on a
        boundary vertex the boundary halfedge comes first). (k,) int array."""
        self._check_vertex(v)
        h0 = int(self._v_he[v])
        if h0 < 0:
            return np.empty(0, INDEX)
        out = [h0]
        h = int(self._he_prev[h0]) ^ 1
        while h != h0:
            out.append(h)
            h = int(self._he_prev[h]) ^ 1
            if len(out) > self.n_halfedge_slots:
                raise TopologyError(f"the halfedges around vertex {v} do not close up")
        return np.array(out, INDEX)

    def vertex_neighbors(self, v):
        """The one-ring of vertex v (tips of its outgoing halfedges), counter-clockwise."""
        return self._he_tail[self.vertex_halfedges(v) ^ 1]

    def vertex_faces(self, v):
        """Faces around vertex v, counter-clockwise (no -1 entries)."""
        f = self._he_face[self.vertex_halfedges(v)]
        return f[f >= 0]

    def face_halfedges(self, f):
        """Halfedges (corners) of face f in loop order, starting at ``f_he[f]``."""
        self._check_face(f)
        h0 = int(self._f_he[f])
        out = [h0]
        h = int(self._he_next[h0])
        while h != h0:
            out.append(h)
            h = int(self._he_next[h])
        return np.array(out, INDEX)

    def face_vertices(self, f):
        """Vertices of face f in order (corner 0 first)."""
        return self._he_tail[self.face_halfedges(f)]

    def find_halfedge(self, u, v):
        """The halfedge from vertex u to vertex v, or -1 if there is no such edge.

        u and v may be arrays (vectorized)."""
        from ._kernels import build as kb

        us = np.atleast_1d(np.asarray(u, INDEX))
        vs = np.atleast_1d(np.asarray(v, INDEX))
        if us.shape != vs.shape:
            raise InvalidInputError("u and v must have the same shape")
        nv = self.n_vertex_slots
        if us.size and (us.min() < 0 or vs.min() < 0 or us.max() >= nv or vs.max() >= nv):
            raise InvalidInputError(f"vertex indices must lie in [0, {nv})")
        out = np.empty(us.size, INDEX)
        kb.find_halfedges(self._he_next, self._he_tail, self._v_he, us.ravel(), vs.ravel(), out)
        if np.ndim(u) == 0 and np.ndim(v) == 0:
            return int(out[0])
        return out.reshape(us.shape)

    def find_edge(self, u, v):
        """The edge joining vertices u and v, or -1 (vectorized like :meth:`find_halfedge`)."""
        h = self.find_halfedge(u, v)
        return np.where(np.asarray(h) >= 0, np.asarray(h) >> 1, -1) if np.ndim(h) else (
            h >> 1 if h >= 0 else -1)

    # -- vectorized queries --------------------------------------------------------------------
    def _live_halfedges(self):
        return np.flatnonzero(~np.repeat(self._e_dead[: self.n_edge_slots], 2))

    def valence(self):
        """(n_vertex_slots,) int: number of edges at each vertex (0 for isolated/dead)."""
        h = self._live_halfedges()
        return np.bincount(self._he_tail[h], minlength=self.n_vertex_slots)

    def is_boundary_vertex(self):
        """(n_vertex_slots,) bool: vertices on a boundary loop."""
        nv = self.n_vertex_slots
        vh = self._v_he[:nv]
        out = np.zeros(nv, bool)
        ok = (vh >= 0) & ~self._v_dead[:nv]
        out[ok] = self._he_face[vh[ok]] < 0
        return out

    def is_boundary_edge(self):
        """(n_edge_slots,) bool: edges with a boundary halfedge (False for dead edges)."""
        ne = self.n_edge_slots
        hf = self._he_face[: 2 * ne].reshape(-1, 2)
        return ((hf[:, 0] < 0) | (hf[:, 1] < 0)) & ~self._e_dead[:ne]

    def edge_vertices(self):
        """(n_edge_slots, 2) int32: tail of halfedge 2e and tail of 2e+1 (tip of 2e)."""
        return self._he_tail[: self.n_halfedge_slots].reshape(-1, 2).copy()

    def face_loops(self):
        """Halfedges of every live face in CSR form, cached until the connectivity changes.

        Returns
        -------
        face_ids : (n_faces,) int32
            Live face indices in increasing order.
        offsets : (n_faces + 1,) int64
        halfedges : (n_corners,) int32
            ``halfedges[offsets[i]:offsets[i+1]]`` are the corners of face ``face_ids[i]``
            starting at ``f_he``.
        """
        key = "face_loops"
        if key not in self._cache:
            from ._kernels import query as kq

            nf = self.n_face_slots
            self._cache[key] = kq.face_loops(self._he_next, self._f_he[:nf], self._f_dead[:nf])
        return self._cache[key]

    def face_degrees(self):
        """(n_faces,) int: number of sides of each live face (in face_loops order)."""
        _, offsets, _ = self.face_loops()
        return np.diff(offsets)

    def face_corner_matrix(self):
        """(n_faces, k) int32 halfedges when every live face has k sides, else None."""
        _, offsets, hes = self.face_loops()
        deg = np.diff(offsets)
        if len(deg) == 0 or deg.min() != deg.max():
            return None
        return hes.reshape(len(deg), int(deg[0]))

    def is_triangle_mesh(self):
        # every face has at least 3 sides (validate()'s SHORT_FACE), so all are triangles
        # exactly when the face halfedges number 3 per face
        nh = self.n_halfedge_slots
        inner = self._he_face[:nh] >= 0
        if not self.is_compact:
            inner &= np.repeat(~self._e_dead[:self.n_edge_slots], 2)
        return bool(np.count_nonzero(inner) == 3 * self.n_faces)

    def boundary_loops(self):
        """List of boundary loops, each a (k,) int32 array of boundary halfedges in order."""
        from ._kernels import query as kq

        nh = self.n_halfedge_slots
        offsets, hes = kq.boundary_loops(self._he_next[:nh], self._he_face[:nh],
                                         self._e_dead[: self.n_edge_slots])
        return [hes[offsets[i]:offsets[i + 1]] for i in range(len(offsets) - 1)]

    def connected_components(self):
        """(labels, n): component label per vertex slot (-1 for dead), and the number of
        components (an isolated vertex is a component of its own)."""
        from ._kernels import query as kq

        return kq.vertex_components(self._he_tail[: self.n_halfedge_slots],
                                    self._e_dead[: self.n_edge_slots],
                                    self._v_dead[: self.n_vertex_slots])

    def topology(self):
        """Counts, boundary loops, components, Euler characteristic and genus (a
        :class:`Topology`)."""
        nv = self.n_vertex_slots
        labels, n_comp = self.connected_components()
        isolated = (~self._v_dead[:nv]) & (self._v_he[:nv] < 0)
        n_iso = int(isolated.sum())
        loops = self.boundary_loops()
        chi = self.n_vertices - self.n_edges + self.n_faces
        # genus over non-trivial components: sum_c (2 - chi_c - b_c) / 2
        n_real = n_comp - n_iso
        genus2 = 2 * n_real - (chi - n_iso) - len(loops)
        deg = self.face_degrees()
        sizes, counts = np.unique(deg, return_counts=True)
        return Topology(
            n_vertices=self.n_vertices, n_edges=self.n_edges, n_faces=self.n_faces,
            n_isolated_vertices=n_iso,
            n_boundary_edges=int(sum(len(lp) for lp in loops)),
            n_boundary_loops=len(loops), n_components=int(n_comp),
            euler_characteristic=int(chi), genus=int(genus2 // 2),
            face_degrees={int(s): int(c) for s, c in zip(sizes, counts)})

    # -- local operators (in place) ----------------------------------------------------------
    def can_flip_edge(self, e):
        """True if :meth:`flip_edge` would succeed on edge e."""
        from ._kernels import topology as kt

        return bool(kt.can_flip_edge(self._conn(), int(e)))

    def flip_edge(self, e):
        """Flip edge e, in place: the diagonal a-b of the two triangles (a, b, c) and (b, a, d)
        becomes c-d.

        Afterwards halfedge 2e runs d -> c and 2e + 1 runs c -> d. Corner attributes stay with
        their vertex: the new corners of d and c (halfedges 2e and 2e + 1) take the values d
        and c had in the other triangle, which is right unless the edge is an attribute seam
        (algorithms do not flip seams). Edge attributes stay with the edge index.

        Raises
        ------
        TopologyError
            If e is a boundary edge, a side is not a triangle, the edge c-d already exists, or
            an endpoint would drop below valence 3 (interior) / 2 (boundary); the mesh is then
            unchanged (see :meth:`can_flip_edge`).
        """
        from ._kernels import topology as kt

        self._check_edge(e)
        h, t = 2 * e, 2 * e + 1
        hp, tp = int(self._he_prev[h]), int(self._he_prev[t])
        if kt.flip_edge(self._conn(), int(e)) != Status.OK:
            raise TopologyError(f"cannot flip edge {e}: {self._flip_refusal(e)}")
        for arr in self.corner_data._data.values():
            arr[h], arr[t] = arr[tp].copy(), arr[hp].copy()
        self._touch()

    def _flip_refusal(self, e):
        h, t = 2 * e, 2 * e + 1
        if self._he_face[h] < 0 or self._he_face[t] < 0:
            return "it is a boundary edge"
        if len(self.face_halfedges(self._he_face[h])) != 3 or \
                len(self.face_halfedges(self._he_face[t])) != 3:
            return "flips need a triangle on both sides"
        c, d = self._he_tail[self._he_prev[h]], self._he_tail[self._he_prev[t]]
        if self.find_halfedge(int(c), int(d)) >= 0:
            return f"vertices {c} and {d} are already joined by an edge"
        return "an endpoint would drop below valence 3 (2 on the boundary)"

    def can_split_edge(self, e):
        """True if :meth:`split_edge` would succeed: every live edge except the middle edge of
        a two-triangle pillow (both sides triangles with the same third vertex)."""
        from ._kernels import topology as kt

        return bool(kt.can_split_edge(self._conn(), int(e)))

    def split_edge(self, e, t=0.5):
        """Insert a vertex on edge e at ``(1 - t) * tail + t * tip`` of halfedge 2e, in place.

        A triangle on either side is split into two by an edge to its opposite vertex; a larger
        polygon simply gains the vertex; a boundary side just gets a longer boundary loop.
        Vertex attributes are interpolated linearly (non-float ones copied from the nearer
        endpoint; vertex sharpness ``"corner"`` is 0 on the new vertex), corner attributes are
        interpolated within each face (so UVs on both sides of a seam stay separate), both
        halves of the edge keep its edge attributes (crease sharpness), new faces copy their
        parent face's attributes and new diagonal edges get zeros.

        Returns
        -------
        int
            The new vertex. Halfedge 2e then runs tail -> new vertex.

        Raises
        ------
        TopologyError
            On the middle edge of a two-triangle pillow (see :meth:`can_split_edge`).
        """
        from ._kernels import topology as kt

        self._check_edge(e)
        if not self.can_split_edge(e):
            raise TopologyError(f"cannot split edge {e}: both sides are triangles with the same "
                                f"third vertex, so the two new edges would coincide")
        t = float(t)
        if not 0.0 <= t <= 1.0:
            raise InvalidInputError(f"split parameter t must lie in [0, 1], got {t}")
        self.reserve(self.n_vertex_slots + 1, self.n_edge_slots + 3, self.n_face_slots + 2)
        h, tw = 2 * e, 2 * e + 1
        old = {"hn": int(self._he_next[h]), "hp": int(self._he_prev[h]),
               "tn": int(self._he_next[tw]), "tp": int(self._he_prev[tw])}
        a, b = int(self._he_tail[h]), int(self._he_tail[tw])
        f1, f2 = int(self._he_face[h]), int(self._he_face[tw])
        corner_old = {name: arr[[h, tw, old["hn"], old["hp"], old["tn"], old["tp"]]].copy()
                      for name, arr in self.corner_data._data.items()}
        out = np.full(6, -1, np.int64)
        status = kt.split_edge(self._conn(), int(e), out)
        if status != Status.OK:  # pragma: no cover - capacity was reserved above
            raise TopologyError(f"cannot split edge {e} ({Status(status).name})")
        m, e1, e2, e3, g1, g2 = (int(x) for x in out)
        for name, arr in self.vertex_data._data.items():
            if name == "corner":
                arr[m] = 0.0
            elif np.issubdtype(arr.dtype, np.floating):
                arr[m] = (1.0 - t) * arr[a] + t * arr[b]
            else:
                arr[m] = arr[a] if t < 0.5 else arr[b]
        for name, arr in self.edge_data._data.items():
            arr[e1] = arr[e]
            for k in (e2, e3):
                if k >= 0:
                    arr[k] = 0
        for name, arr in self.face_data._data.items():
            if g1 >= 0:
                arr[g1] = arr[f1]
            if g2 >= 0:
                arr[g2] = arr[f2]
        h1, t1 = 2 * e1, 2 * e1 + 1
        for name, arr in self.corner_data._data.items():
            c_h, c_t, c_hn, c_hp, c_tn, c_tp = corner_old[name]
            lerp = np.issubdtype(arr.dtype, np.floating)
            if f1 >= 0:
                mid = (1.0 - t) * c_h + t * c_hn if lerp else (c_h if t < 0.5 else c_hn)
                arr[h1] = mid
                if e2 >= 0:
                    arr[2 * e2] = c_hp          # corner of the opposite vertex in the new face
                    arr[2 * e2 + 1] = mid       # corner of the new vertex in the kept face
            if f2 >= 0:
                mid = (1.0 - t) * c_tn + t * c_t if lerp else (c_tn if t < 0.5 else c_t)
                arr[t1] = c_t                   # the old corner of b moved to t1
                arr[tw] = mid                   # 2e + 1 is now the corner of the new vertex
                if e3 >= 0:
                    arr[2 * e3] = c_tp
                    arr[2 * e3 + 1] = mid
        self._touch()
        return m

    def can_collapse_edge(self, h):
        """True if :meth:`collapse_edge` would succeed on halfedge h."""
        from ._kernels import topology as kt

        return bool(kt.can_collapse_edge(self._conn(), int(h)))

    def collapse_edge(self, h, position=None):
        """Collapse halfedge h, in place: its tail moves into its tip and disappears.

        A triangle on either side of the edge is removed and its two other edges merge into
        the one at the tip; a larger polygon loses the corner; a boundary loop loses the edge.
        The surviving vertex is moved to ``position`` if given (else it stays where the tip
        was).

        Attributes: the tip keeps its vertex attributes (sharpness ``"corner"`` becomes the
        larger of the two); a merged edge keeps the surviving edge's attributes, with crease
        sharpness the larger of the two. Corners of the removed vertex take the value of the
        tip's corner in the removed face they connect to without crossing an attribute seam
        (so a UV chart stays continuous), and keep their own value across a seam.

        Returns
        -------
        int
            The surviving vertex (the tip of h).

        Raises
        ------
        TopologyError
            If the collapse would break the mesh (see :meth:`can_collapse_edge`: link
            condition, boundary rules); the mesh is then unchanged.
        """
        from ._kernels import features as kf
        from ._kernels import topology as kt

        self._check_halfedge(h)
        if position is not None:
            position = np.asarray(position, np.float64)
            if position.shape != (3,) or not np.isfinite(position).all():
                raise InvalidInputError("position must be 3 finite coordinates")
        a, b = int(self._he_tail[h]), int(self._he_tail[h ^ 1])
        if not self.can_collapse_edge(h):
            raise TopologyError(
                f"cannot collapse halfedge {h} (vertex {a} into {b}): the link condition or "
                f"a boundary rule fails (the endpoints share another neighbour, the edge joins "
                f"two boundary vertices through the interior, or a face would degenerate)")
        corner_updates = self._collapse_corner_values(h)
        keep1, keep2 = int(self._he_next[h]) >> 1, int(self._he_prev[h ^ 1]) >> 1
        out = np.full(5, -1, np.int64)
        kt.collapse_edge(self._conn(), int(h), out)
        # the after-collapse rule of the bulk kernels (features.collapse_attributes): merged
        # edges keep the larger crease, the survivor the larger vertex sharpness
        none = np.zeros(1)
        kf.collapse_attributes(np.zeros(1, np.uint8), self.edge_data._data.get("crease", none),
                               self.vertex_data._data.get("corner", none), out, a, keep1, keep2)
        for name, (idx, vals) in corner_updates.items():
            self.corner_data._data[name][idx] = vals
        if position is not None:
            self.vertex_data._data["position"][b] = position
        self._touch()
        return b

    def _collapse_corner_values(self, h):
        """New values of the corners of tail(h) for every corner attribute (see
        :meth:`collapse_edge`).

        Walking around the tail from each face of the edge while the attribute is continuous
        across edges, the tail's corners take the tip's value in that face. Corners behind a
        seam (another chart) are shifted by the tip-minus-tail difference of the first face, the
        best estimate of where the tip lies in their chart (non-float attributes keep theirs).
        """
        if not len(self.corner_data):
            return {}
        t = h ^ 1
        nxt, prv, face = self._he_next, self._he_prev, self._he_face
        sources = []
        if face[t] >= 0:   # twin's face: a-corner next(t), b-corner t; walk clockwise
            sources.append((int(nxt[t]), int(t), lambda g: int(nxt[g ^ 1])))
        if face[h] >= 0:   # h's face: a-corner h, b-corner next(h); walk counter-clockwise
            sources.append((int(h), int(nxt[h]), lambda g: int(prv[g]) ^ 1))
        # corners of a in faces that survive (the faces of h and t excluded)
        ring = []
        g = int(nxt[t])
        while True:
            g = int(nxt[g ^ 1])
            if g == int(nxt[t]):
                break
            if g != h and face[g] >= 0:
                ring.append(g)
        # a polygon on the twin's side keeps its corner next(t), which now sits at the tip and
        # must take the tip's value there (the tip's own corner t leaves the loop)
        shrink2 = face[t] >= 0 and int(nxt[nxt[nxt[t]]]) != t
        # a removed triangle's kept inner halfedge takes the place of the outer one in the
        # neighbouring face (see the collapse kernel), so it takes that corner's value too
        tri1 = face[h] >= 0 and int(nxt[nxt[nxt[h]]]) == h
        tri2 = face[t] >= 0 and not shrink2
        moves = []
        if tri1:
            moves.append((int(prv[h]) ^ 1, int(nxt[h])))      # a -> c replaced by b -> c
        if tri2:
            moves.append((int(nxt[t]) ^ 1, int(prv[t])))      # d -> a replaced by d -> b
        updates = {}
        for name, arr in self.corner_data._data.items():
            new = {}
            if shrink2:
                new[int(nxt[t])] = arr[t].copy()
            for a_corner, b_corner, step in sources:
                value_a = arr[a_corner]
                g = step(a_corner)
                while g != h and g != int(nxt[t]) and face[g] >= 0 and g not in new:
                    if not np.array_equal(arr[g], value_a):
                        break
                    new[g] = arr[b_corner].copy()
                    g = step(g)
            if sources and np.issubdtype(arr.dtype, np.floating):
                a_corner, b_corner, _ = sources[0]
                delta = arr[b_corner] - arr[a_corner]
                for g in ring:
                    if g not in new:
                        new[g] = arr[g] + delta
            for outer, keep in moves:
                new[keep] = new.pop(outer, arr[outer].copy())
            if new:
                updates[name] = (np.array(list(new)), np.array(list(new.values())))
        return updates

    def triangulate(self):
        """A new mesh with every polygon split into triangles (triangles are kept as they are).

        Each polygon is cut by ear clipping that always takes the shortest available diagonal
        (a quad is split along its shorter diagonal). Corner, vertex and face attributes are
        carried (new triangles copy their polygon's face attributes); edges of the input keep
        their edge attributes, new diagonals get zeros.

        Returns
        -------
        Mesh

        Notes
        -----
        The result is always a valid manifold. A diagonal that would join two vertices already
        joined by an edge (or by another face's diagonal, as when two quads share two
        consecutive edges) is avoided: a quad takes its other diagonal, and a face with no
        such choice is fanned around a new vertex at its centroid (vertex and corner
        attributes: the mean over the face, or the first corner's value for non-float data).
        Ear clipping runs in numba with a heap of ears and a grid of reflex corners: a convex
        100,000-gon takes well under a second.
        """
        from .triangulate import triangulate_arrays

        arrays = triangulate_arrays(self)
        return self.compacted() if arrays is None else Mesh._from_build(arrays)

    # -- export ---------------------------------------------------------------------------------
    def to_faces(self):
        """Positions and faces of the live elements, renumbered compactly.

        Returns
        -------
        vertices : (n_vertices, 3) float64
        faces : (n_faces, k) int32 array when all faces have k sides, else a list of (k_i,) arrays

        Raises
        ------
        InvalidInputError
            A live vertex has a non-finite position (written into :attr:`positions` in place).
        """
        from .build import faces_of

        self.check_positions()
        _, offsets, hes = self.face_loops()
        return faces_of(self.positions, self._v_dead[:self.n_vertex_slots], self._he_tail,
                        offsets, hes)

    def __repr__(self):
        return (f"Mesh(n_vertices={self.n_vertices}, n_edges={self.n_edges}, "
                f"n_faces={self.n_faces})")


def _resized(a, n, fill):
    out = np.full(n, fill, dtype=a.dtype)
    out[: len(a)] = a
    return out


_MESSAGES = {
    Status.NEXT_PREV_MISMATCH: "he_prev is not the inverse of he_next at halfedge {a}",
    Status.NEXT_FACE_MISMATCH: "halfedge {a} and its next lie in different faces",
    Status.NEXT_TAIL_MISMATCH: "next of halfedge {a} does not start where halfedge {a} ends",
    Status.DANGLING_REFERENCE: "element {a} refers to a dead or out-of-range element ({b})",
    Status.VERTEX_HALFEDGE: "v_he of vertex {a} (halfedge {b}) does not leave vertex {a}",
    Status.BOUNDARY_VERTEX_HALFEDGE: "boundary vertex {a} does not point at its boundary halfedge "
                                     "(v_he = {b})",
    Status.FACE_HALFEDGE: "f_he of face {a} (halfedge {b}) lies in another face",
    Status.SHORT_FACE: "face {a} has only {b} sides",
    Status.FACE_LOOP: "face {a} is not a single loop (loop from f_he has {b} halfedges)",
    Status.COUNT_MISMATCH: "live {kind} count is {b} but the mesh records another",
    Status.NONMANIFOLD_VERTEX: "vertex {a} is not manifold (its halfedges form several fans)",
    Status.DOUBLE_BOUNDARY_EDGE: "edge of halfedge {a} has no face on either side",
    Status.SELF_LOOP_EDGE: "edge of halfedge {a} starts and ends at the same vertex",
    Status.MULTI_EDGE: "vertex {a} has two edges to vertex {b}",
    Status.ISOLATED_VERTEX_HAS_EDGES: "vertex {a} has v_he = -1 but halfedges leave it",
}


def _validation_message(status, a, b):
    kind = ("vertex", "edge", "face")[a] if status == Status.COUNT_MISMATCH and 0 <= a < 3 else ""
    return "invalid mesh: " + _MESSAGES[status].format(a=a, b=b, kind=kind)
