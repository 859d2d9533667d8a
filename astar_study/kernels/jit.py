"""What every kernel shares: the JIT options, bit and atomic intrinsics, status, event
and option codes."""

from __future__ import annotations

from enum import IntEnum

import numba
import numpy as np
from numba.cpython.unsafe import numbers as _bits

if numba.config.DISABLE_JIT:  # Numba's bit intrinsics do not run as Python
    def trailing_zeros(x):
        """Zero bits below the lowest set bit of a nonzero 64-bit ``x``."""
        v = int(x)
        return (v & -v).bit_length() - 1

    def leading_zeros(x):
        """Zero bits above the highest set bit of a nonzero 64-bit ``x``."""
        return 64 - int(x).bit_length()
else:
    trailing_zeros = _bits.trailing_zeros
    leading_zeros = _bits.leading_zeros


def _fetch_add_py(counter, value):
    """``counter[0] += value``, returning the old ``counter[0]`` (as Python: one thread)."""
    old = int(counter[0])
    counter[0] = old + int(value)
    return old


if numba.config.DISABLE_JIT:
    fetch_add = _fetch_add_py
else:
    from numba.core import types as _types
    from numba.core.imputils import impl_ret_borrowed
    from numba.extending import intrinsic as _intrinsic
    from numba.np.arrayobj import populate_array
    from numba.np.numpy_support import as_dtype as _as_dtype

    @_intrinsic
    def fetch_add(typingctx, counter, value):
        """Atomically ``counter[0] += value`` (an int64 array shared by the threads of a
        ``prange``) and return the old ``counter[0]``: one ``lock xadd``, so two threads
        never take the same value. Numba has no atomics of its own."""
        if not (isinstance(counter, _types.Array) and counter.dtype == _types.int64
                and isinstance(value, _types.Integer)):
            return None
        sig = _types.int64(counter, value)

        def codegen(context, builder, signature, args):
            ary = context.make_array(signature.args[0])(context, builder, args[0])
            add = context.cast(builder, args[1], signature.args[1], _types.int64)
            return builder.atomic_rmw("add", ary.data, add, "seq_cst")

        return sig, codegen


if numba.config.DISABLE_JIT:
    def pointer(a):
        """``a`` itself: as Python, an array indexes as its pointer would."""
        return a

    def pointer_as(a, dtype):
        """``a`` viewed as ``dtype``: as Python, what its pointer would index."""
        return a.view(dtype)
else:
    @_intrinsic
    def pointer(typingctx, a):
        """The data pointer of the C-contiguous 1-D array ``a``, which indexes like ``a``
        (``p[i]``, ``p[i] = v``) with no shape, no bounds and no reference count.

        The search loops give their inlined helpers pointers, not arrays: Numba counts
        the references to an array whenever a variable takes it (each parameter of an
        inlined helper, each field read from a named tuple), an atomic add and later an
        atomic subtract in the loop unless LLVM can prove the pair matched, which the
        helpers' branches and loops often prevent; and the counting code makes the
        compiled loop larger, which a cold start pays for. A pointer is counted nowhere.

        A pointer is valid while its array is: a kernel takes pointers only to arrays it
        or its caller keeps alive for the whole loop, and never returns or stores one.
        """
        if not (isinstance(a, _types.Array) and a.ndim == 1 and a.layout == "C"):
            return None

        def codegen(context, builder, signature, args):
            return context.make_array(a)(context, builder, args[0]).data

        return _types.CPointer(a.dtype)(a), codegen

    @_intrinsic
    def pointer_as(typingctx, a, dtype):
        """:func:`pointer` of ``a`` reinterpreted as elements of ``dtype`` (a NumPy scalar
        type of the same size): ``pointer_as(g, np.int64)`` reads a float64 array's words
        as integers, as ``a.view(dtype)`` would, without compiling Numba's view."""
        if not (isinstance(a, _types.Array) and a.ndim == 1 and a.layout == "C"
                and isinstance(dtype, (_types.NumberClass, _types.DType))):
            return None
        target = dtype.dtype
        if _as_dtype(a.dtype).itemsize != _as_dtype(target).itemsize:
            return None
        ptr = _types.CPointer(target)

        def codegen(context, builder, signature, args):
            data = context.make_array(a)(context, builder, args[0]).data
            return builder.bitcast(data, context.get_value_type(ptr))

        return ptr(a, dtype), codegen


def as_python(fn):
    """The Python function of the jitted function ``fn``, its jitted callees replaced by
    their own Python functions (recursively): the same code run as Python, which
    compiles nothing. For the small rules ``search`` evaluates from Python before its
    first call (``bucket_ok``, ``layered_ok``, ``stale_by_f``): their compiles were a
    tenth of a first A*'s. Calling the jitted callees from Python instead would crash:
    most are compiled without a CPython wrapper (INNER)."""
    f = getattr(fn, "py_func", fn)
    scope = dict(f.__globals__)
    for name in f.__code__.co_names:
        callee = scope.get(name)
        if isinstance(callee, numba.core.dispatcher.Dispatcher):
            scope[name] = as_python(callee)
    return type(f)(f.__code__, scope, f.__name__, f.__defaults__, f.__closure__)


def _arrays_at_py(places):
    """``places`` itself: as Python, callers pass the arrays (see :func:`arrays_at`)."""
    return places


def arrays_at(dtypes: tuple):
    """A jitted function that takes one workspace's tuple of 1-D arrays of ``dtypes`` (a
    NumPy dtype per array) in either of two forms and returns the arrays: the arrays
    themselves (returned as they are), or one int, the address of an int64 table of
    each array's address and length, flat (address, length, address, length, ...),
    whose arrays it builds on that memory (C-contiguous, counted by no reference).

    The table is for calls from Python: Numba converts every array argument of a call
    from Python into its own array (about 700 instructions, with the reference it takes
    and drops), and every int of a tuple with a call of its own (a pair per array of a
    workspace, 30 ints, take a third of a microsecond), one int next to nothing. The
    caller keeps the arrays and the table alive for the whole call
    (:meth:`astar_study.workspace.Workspace.places`); the arrays made from them are
    never returned or stored."""
    if numba.config.DISABLE_JIT:
        return _arrays_at_py
    kinds = tuple(numba.from_dtype(np.dtype(d)) for d in dtypes)
    arrtys = tuple(_types.Array(k, 1, "C") for k in kinds)
    ret = _types.Tuple(arrtys)

    @_intrinsic
    def at(typingctx, places):
        if places == ret:
            def codegen(context, builder, signature, args):
                return impl_ret_borrowed(context, builder, ret, args[0])
            return ret(places), codegen
        if not isinstance(places, _types.Integer):
            return None

        def codegen(context, builder, signature, args):
            i64 = context.get_value_type(_types.int64)
            words = builder.inttoptr(args[0], i64.as_pointer())
            out = []
            for i, arrty in enumerate(arrtys):
                address, length = (builder.load(builder.gep(
                    words, [context.get_constant(_types.intp, 2 * i + j)])) for j in (0, 1))
                item = context.get_data_type(arrty.dtype)
                size = context.get_constant(_types.intp, context.get_abi_sizeof(item))
                ary = context.make_array(arrty)(context, builder)
                populate_array(ary, data=builder.inttoptr(address, item.as_pointer()),
                               shape=[length], strides=[size], itemsize=size,
                               meminfo=None)
                out.append(ary._getvalue())
            return context.make_tuple(builder, ret, out)

        return ret(places), codegen

    return at


class Codes:
    """Some fields of two tuples as a value whose Numba type holds them: each value is a
    type of its own, as each literal is, so a jitted function compiles once per value it
    is given, and :func:`constants_of` (:func:`cost_constants_of`) puts them in the tuple
    as constants of the compiled code. Nothing is passed at run time.

    ``fields`` and ``cost_fields`` are tuples of (position, value) pairs, the values
    ints, bools or floats: the search's rule's, and its costmap's (empty: none fixed).
    The search loop tests its rule's codes (the heuristic, the corner rule, the tie rule,
    ...) and its costmap's rule for every neighbour of every expansion; given them as
    constants, LLVM drops the tests and the code of every other rule."""

    __slots__ = ("fields", "cost_fields", "_hash")

    def __init__(self, fields, cost_fields=()):
        self.fields, self.cost_fields = (
            tuple((int(i), v if type(v) in (bool, float) else int(v)) for i, v in group)
            for group in (fields, cost_fields))
        # (the key of dicts of compiled code)
        self._hash = hash((Codes, self.fields, self.cost_fields))

    def __eq__(self, other):
        return (type(other) is Codes and other.fields == self.fields
                and other.cost_fields == self.cost_fields)

    def __hash__(self):
        return self._hash

    def __repr__(self):
        return f"Codes({self.fields}, {self.cost_fields})"


if numba.config.DISABLE_JIT:
    def _put_in(values, fields):
        if values is None:
            return None
        out = list(values) if len(values) else [None] * len(fields)  # (): every field
        for i, v in fields:
            out[i] = v
        return type(values)(*out) if hasattr(values, "_fields") else tuple(out)

    def constants_of(values, codes):
        """``values`` (a tuple) with the ``fields`` of ``codes`` (a :class:`Codes`, or
        None for none) put in."""
        return values if codes is None else _put_in(values, codes.fields)

    def cost_constants_of(costs, codes):
        """``costs`` (a tuple, or None) with the ``cost_fields`` of ``codes`` (a
        :class:`Codes`, or None for none) put in."""
        return costs if codes is None else _put_in(costs, codes.cost_fields)
else:
    from numba.core.imputils import impl_ret_borrowed as _borrowed
    from numba.extending import NativeValue as _NativeValue
    from numba.extending import models as _models
    from numba.extending import register_model as _register_model
    from numba.extending import typeof_impl as _typeof_impl
    from numba.extending import unbox as _unbox

    class CodesType(_types.Dummy):
        """The Numba type of one :class:`Codes` value: it holds the fields, and its
        instances carry no data."""

        def __init__(self, fields: tuple, cost_fields: tuple = ()):
            self.fields = fields
            self.cost_fields = cost_fields
            super().__init__(name=f"Codes{fields}{cost_fields}")

    @_typeof_impl.register(Codes)
    def _typeof_codes(val, c):
        return CodesType(val.fields, val.cost_fields)

    _register_model(CodesType)(_models.OpaqueModel)

    @_unbox(CodesType)
    def _unbox_codes(typ, obj, c):
        return _NativeValue(c.context.get_dummy_value())

    def _put_in(values, codes, group):
        """The typing of :func:`constants_of` and :func:`cost_constants_of`: ``values``
        with the fields of ``codes`` that ``group`` picks put in as constants (None:
        ``values`` is not a tuple of such fields, or ``codes`` not a Codes)."""
        if isinstance(codes, _types.NoneType) or isinstance(values, _types.NoneType):
            fields = ()
        elif isinstance(codes, CodesType) and isinstance(values, _types.BaseTuple):
            fields = group(codes)
            if len(values) == 0 and [i for i, _ in fields] == list(range(len(fields))):
                return _whole(fields, values, codes)
            if not all(0 <= i < len(values) and isinstance(
                    values[i], (_types.Integer, _types.Boolean, _types.Float))
                    for i, _ in fields):
                return None
        else:
            return None

        def codegen(context, builder, signature, args):
            out = args[0]
            for i, v in fields:
                out = builder.insert_value(out, context.get_constant(values[i], v), i)
            # the same arrays (a costmap's cells) as the argument: a reference more
            return _borrowed(context, builder, signature.return_type, out)

        return values(values, codes), codegen

    #: The Numba type of a field's value as a call from Python would pass it.
    _SCALAR = {bool: _types.boolean, int: _types.int64, float: _types.float64}

    def _whole(fields, values, codes):
        """The typing of :func:`constants_of` given ``()`` for ``values``, where the codes
        hold every field (0 to n - 1): the tuple of them all, typed as the fields' values
        are when a call from Python passes them."""
        tys = tuple(_SCALAR[type(v)] for _, v in fields)
        ret = _types.Tuple(tys)

        def codegen(context, builder, signature, args):
            return context.make_tuple(builder, ret, [context.get_constant(t, v) for t, (_, v)
                                                     in zip(tys, fields)])

        return ret(values, codes), codegen

    @_intrinsic
    def constants_of(typingctx, values, codes):
        """``values`` (a tuple of scalars) with the ``fields`` of ``codes`` (a
        :class:`Codes`) put in as constants of the compiled code; ``values`` itself where
        ``codes`` is None. ``values`` may be ``()`` where ``codes`` holds every field: a
        call from Python then passes none of them."""
        return _put_in(values, codes, lambda c: c.fields)

    @_intrinsic
    def cost_constants_of(typingctx, costs, codes):
        """``costs`` (a named tuple, or None) with the ``cost_fields`` of ``codes`` (a
        :class:`Codes`) put in as constants of the compiled code; ``costs`` itself where
        ``codes`` or ``costs`` is None."""
        return _put_in(costs, codes, lambda c: c.cost_fields)


if numba.config.DISABLE_JIT:
    def prefetch(p, i):
        """A hint to the CPU (nothing, as Python)."""
else:
    from llvmlite import ir as _ir

    @_intrinsic
    def prefetch(typingctx, p, i):
        """Ask the CPU to fetch the cache line of ``p[i]`` (``p`` a :func:`pointer`) ahead
        of its use: a hint, which never faults, so ``i`` may lie outside the array.
        A search on a large map waits on its cells' cache misses; the cell it expands
        next is often known one expansion ahead (the layered queue's next entry)."""
        if not (isinstance(p, _types.CPointer) and isinstance(i, _types.Integer)):
            return None

        def codegen(context, builder, signature, args):
            i8p = _ir.IntType(8).as_pointer()
            i32 = _ir.IntType(32)
            fnty = _ir.FunctionType(_ir.VoidType(), [i8p, i32, i32, i32])
            fn = builder.module.declare_intrinsic("llvm.prefetch", [i8p], fnty)
            address = builder.bitcast(builder.gep(args[0], [args[1]]), i8p)
            builder.call(fn, [address, i32(0), i32(3), i32(1)])  # read, keep, data
            return context.get_dummy_value()

        return _types.none(p, i), codegen


# A costmap argument that is None is a type of its own (D* Lite's Field.costs):
# the kernels compile one specialisation for it, where has_costs is the constant False
# and the branches that read costs compile away, so that the loops run as they would
# with no costmap code at all; a costmap compiles the other, once. These helpers are
# intrinsics, not overloads: their constants are in the caller's own code before LLVM
# optimises it, not behind a call that LLVM inlines only at the end (and overloads
# inlined in Numba's IR miscompiled inside the search loop's inlined helpers).
if numba.config.DISABLE_JIT:
    def has_costs(costs):
        """Whether a query has a costmap: ``costs`` (flat, or None) is not None and not
        empty (a batch's grid without one gets an empty slice of the batch's costs)."""
        return costs is not None and len(costs) > 0

    def cell_cost(cp, cell):
        """The cost of ``cell``, from :func:`costs_pointer`'s ``cp``; 1.0 where ``cp`` is
        None (never read there: see :func:`has_costs`)."""
        return 1.0 if cp is None else cp[cell]

    def costs_pointer(costs):
        """``costs`` itself (None, or an array: what its pointer would index)."""
        return costs

else:
    def _flat(a):
        return isinstance(a, _types.Array) and a.ndim == 1 and a.layout == "C"

    @_intrinsic
    def has_costs(typingctx, costs):
        """Whether a query has a costmap: ``costs`` (flat, or None) is not None and not
        empty; for None the constant False."""
        if isinstance(costs, _types.NoneType):
            def codegen(context, builder, signature, args):
                return context.get_constant(_types.boolean, False)
        elif _flat(costs):
            def codegen(context, builder, signature, args):
                ary = context.make_array(signature.args[0])(context, builder, args[0])
                n = builder.extract_value(ary.shape, 0)
                return builder.icmp_signed(">", n, n.type(0))
        else:
            return None
        return _types.boolean(costs), codegen

    @_intrinsic
    def costs_pointer(typingctx, costs):
        """:func:`pointer` of a query's costs, or None where it has none."""
        if isinstance(costs, _types.NoneType):
            def codegen(context, builder, signature, args):
                return context.get_dummy_value()
            return _types.none(costs), codegen
        if not _flat(costs):
            return None

        def codegen(context, builder, signature, args):
            return context.make_array(costs)(context, builder, args[0]).data

        return _types.CPointer(costs.dtype)(costs), codegen

    @_intrinsic
    def cell_cost(typingctx, cp, cell):
        """``cp[cell]`` of a :func:`costs_pointer`; the constant 1.0 where it is None."""
        if not isinstance(cell, _types.Integer):
            return None
        if isinstance(cp, _types.NoneType):
            def codegen(context, builder, signature, args):
                return context.get_constant(_types.float64, 1.0)
            return _types.float64(cp, cell), codegen
        if not (isinstance(cp, _types.CPointer) and cp.dtype == _types.float64):
            return None

        def codegen(context, builder, signature, args):
            return builder.load(builder.gep(args[0], [args[1]]))

        return _types.float64(cp, cell), codegen


# Numba's on-disk cache keys a function on its own source file only: a jitted caller keeps
# a stale compiled copy of a callee changed in another module of this folder. `make`
# therefore drops the whole cache whenever any source of the package is newer than it.
#: One place for JIT options. No fastmath: the kernels compare floats for equality
#: (stale heap entries) and against inf.
JIT = dict(cache=True, nogil=True)
#: For functions called only from other jitted functions: no CPython wrapper (the code
#: that converts Python arguments and results) is compiled for them. Calling one from
#: Python raises.
INNER = dict(JIT, no_cpython_wrapper=True, no_cfunc_wrapper=True)

# Numba compiles a callee once per argument-type signature, and a literal argument (1,
# False) is its own type (Literal[int](1)), so a literal where another caller passes a
# variable compiles the callee again (for best_first, its whole search loop). Calls
# between jitted functions therefore pass np.int64(...) or this typed False, never a
# literal (a global np.int64 is typed int64, not literal).
NO_TRACE = np.bool_(False)

# Status codes returned by the core.
NOT_FOUND = 0
FOUND = 1
PARENT_CYCLE = 2  # only possible when entries are compared on f (compare="f")
NO_ROOM = 3  # best_first untraced: the open list's arrays ran out (its Notes)
OUT_OF_MEMORY = -1  # batch_search only: the search raised (see there)

# Trace event kinds (columns of the trace array: kind, cell, parent, g, h, h_parent, V, f).
EV_PUSH, EV_UPDATE, EV_POP, EV_REOPEN, EV_GOAL = 0, 1, 2, 3, 4
#: The same kinds typed, and the first trace row and a missing cell, for _record's calls.
EV_PUSH_T, EV_POP_T, EV_GOAL_T = np.int64(EV_PUSH), np.int64(EV_POP), np.int64(EV_GOAL)
NO_ROW = np.int64(0)
NO_CELL = np.int64(-1)
TRACE_COLUMNS = 8


# The hot loops index their arrays with unsigned copies (np.uint64) of ids known to be
# >= 0: Numba gives every signed index a fix-up for negative values (compare, add the
# length, often a reload of the length), and none to an unsigned one.
#: 0 and 1 as unsigned indexes: a literal would be a signed int64, and Numba compares and
#: adds uint64 with int64 in float64.
U0 = np.uint64(0)
U1 = np.uint64(1)


class ChildRule(IntEnum):
    """How the modified A* picks its optimal child P (thesis §4.5 "find the optimal
    child P"): the ``optimal_child`` option of :func:`astar_study.search`."""

    NONE = 0  # no penalty: every algorithm but modified_astar
    MIN_H = 1  # smallest h among the free, reachable, not closed neighbours
    MIN_F = 2  # smallest f (before V) among the same
    MIN_H_ANY = 3  # smallest h among all in-grid neighbours; no V if P is unusable
