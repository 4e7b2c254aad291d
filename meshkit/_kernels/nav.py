"""Inline helpers every kernel module shares (the only definitions of these ideas).

Kernels write the pair arithmetic directly (docs/conventions.md): the twin of halfedge h is
``h ^ 1``, its edge ``h >> 1``, the halfedges of edge e are ``2 e`` and ``2 e + 1``, and the next
outgoing halfedge of tail(h) clockwise is ``he_next[h ^ 1]``. Here: loop links
(:func:`link`), the boundary-vertex test (:func:`is_boundary_vertex`), union-find
(:func:`find_root`), and ``prefetch(arr, i)``, the hint latency-bound loops (the simplification
loop) use to start loading an element they will need a little later.
"""

from llvmlite import ir
from numba import njit, types
from numba.core import cgutils
from numba.extending import intrinsic


@njit(inline="always")
def is_boundary_vertex(he_face, v_he, v):
    """True if v's outgoing halfedge is a boundary halfedge (a boundary vertex points at its
    boundary halfedge, docs/conventions.md)."""
    h = v_he[v]
    return h >= 0 and he_face[h] < 0


@njit(inline="always")
def find_root(parent, i):
    """Root of ``i`` in a union-find forest ``parent`` (int array), halving the path on the way."""
    while parent[i] != i:
        parent[i] = parent[parent[i]]
        i = parent[i]
    return i


@njit(inline="always")
def link(he_next, he_prev, a, b):
    """Make b follow a in its loop (sets next and prev together)."""
    he_next[a] = b
    he_prev[b] = a


def _emit_prefetch(context, builder, aty, arr, idx):
    """The llvm.prefetch of element ``idx`` (a list of intp values) of array ``arr``."""
    a = context.make_array(aty)(context, builder, arr)
    ptr = cgutils.get_item_pointer(context, builder, aty, a, idx,
                                   wraparound=False, boundscheck=False)
    i8p = ir.IntType(8).as_pointer()
    i32 = ir.IntType(32)
    fnty = ir.FunctionType(ir.VoidType(), [i8p, i32, i32, i32])
    fn = cgutils.get_or_insert_function(builder.module, fnty, "llvm.prefetch.p0i8")
    # read, keep in all cache levels, data cache
    builder.call(fn, [builder.bitcast(ptr, i8p), i32(0), i32(3), i32(1)])
    return context.get_dummy_value()


@intrinsic
def prefetch(typingctx, arr, i):
    """Hint the CPU to start loading ``arr[i]`` (row i of a 2-d array) into the caches; no
    effect on results."""
    if not isinstance(arr, types.Array) or not isinstance(i, types.Integer):
        return None

    def codegen(context, builder, signature, args):
        aty = signature.args[0]
        intp = context.get_value_type(types.intp)
        row = context.cast(builder, args[1], signature.args[1], types.intp)
        return _emit_prefetch(context, builder, aty, args[0],
                              [row] + [intp(0)] * (aty.ndim - 1))

    return types.void(arr, i), codegen


@intrinsic
def prefetch_at(typingctx, arr, i, j):
    """Like :func:`prefetch`, for element (i, j) of a 2-d array: a later cache line of a row
    wider than one line (a vertex's 128-byte position + quadric row)."""
    if not isinstance(arr, types.Array) or arr.ndim != 2 or not (
            isinstance(i, types.Integer) and isinstance(j, types.Integer)):
        return None

    def codegen(context, builder, signature, args):
        idx = [context.cast(builder, args[1], signature.args[1], types.intp),
               context.cast(builder, args[2], signature.args[2], types.intp)]
        return _emit_prefetch(context, builder, signature.args[0], args[0], idx)

    return types.void(arr, i, j), codegen
