"""Numba kernels: one best-first core for every variant the thesis compares.

The core takes only flat arrays and integer codes; the public wrapper in :mod:`.search`
converts and validates before calling it (Numba does no bounds checks, so nothing here
checks its input).

Every variant differs only in how a child's priority is computed::

    f(Y) = g_coef * g(Y) + weight * (h(Y) + hp_coef * h(X)) + V

where X is the cell being expanded (Y's parent for this entry) and V the penalty of the
modified A* (thesis §4.4). The table:

==================  ======  ======  =======  ===========================================
algorithm           g_coef  weight  hp_coef  V
==================  ======  ======  =======  ===========================================
astar               1       1       0        0
dijkstra            1       --      0        0 (heuristic forced to zero)
bfs                 1       --      0        0 (zero heuristic, unit priorities, FIFO)
greedy              0       1       0        0
weighted_astar      1       w       0        0
improved_astar      1       w       1        0
modified_astar      1       w       1        V on every new child but the optimal one
==================  ======  ======  =======  ===========================================

The open list is a bucket queue where every priority is an integer that never drops
(:func:`bucket_ok`), else a layered queue where f = g + h is exact and consistent and
ties go to the larger g (:func:`layered_ok`), else a binary heap of parallel arrays with
lazy deletion; all three pop in the same (f, tie key, sequence) order. In the heap, an
improved entry is
pushed anew, and a popped entry that is not its cell's latest, or whose cell is closed, is
stale and skipped. Which entry is the latest: where every improvement strictly lowers f
(g_coef > 0, no h(parent) term, no V; reopenings included), the one whose f is the
cell's current f; otherwise (greedy, improved and modified A*) a cell's f can come back to
an older entry's value (an f-test then popped that entry in the latest one's place, out of
tie order), so the latest entry's sequence key is kept (``live[cell]``). Keeping it
always cost 6-12 % on 256 and 1024 maps (A/B).

Octile costs are kept as move counts (unit and diagonal moves), and every g, h and, where
:func:`counts_priority` allows (whole coefficients, or a weight with a power-of-two
denominator), f is the one float :func:`octile_value` of its counts, so that rounding
never decides a comparison of equal costs; keeping them cost 2-6 % per expansion on 1024
x 1024 maps (A/B).
"""

from __future__ import annotations

import math

import numba
import numpy as np
from numba import njit, prange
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
    from numba.extending import intrinsic as _intrinsic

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

# Numba's on-disk cache keys a function on its own source file only: a jitted caller in
# another module keeps a stale compiled copy of a kernel changed here. So every jitted
# function that calls best_first lives in this file.
#: One place for JIT options. No fastmath: the kernels compare floats for equality
#: (stale heap entries) and against inf.
JIT = dict(cache=True, nogil=True)
#: For functions called only from other jitted functions: no CPython wrapper (the code
#: that converts Python arguments and results) is compiled for them. Calling one from
#: Python raises.
INNER = dict(JIT, no_cpython_wrapper=True, no_cfunc_wrapper=True)

SQRT2 = math.sqrt(2.0)

# Neighbour order, fixed: row-major scan of the 3 x 3 block around the cell. Every count
# depends on it through ties, so it is part of the conventions (documented in README).
DR8 = np.array([-1, -1, -1, 0, 0, 1, 1, 1], dtype=np.int64)
DC8 = np.array([-1, 0, 1, -1, 1, -1, 0, 1], dtype=np.int64)
DR4 = np.array([-1, 0, 0, 1], dtype=np.int64)
DC4 = np.array([0, -1, 1, 0], dtype=np.int64)

# Numba compiles a callee once per argument-type signature, and a literal argument (1,
# False) is its own type (Literal[int](1)), so a literal where another caller passes a
# variable compiles the callee again (the whole search loop: 3 s, measured). Calls
# between jitted functions therefore pass np.int64(...) or this typed False, never a
# literal (a global np.int64 is typed int64, not literal).
NO_TRACE = np.bool_(False)

# Status codes returned by the core.
NOT_FOUND = 0
FOUND = 1
PARENT_CYCLE = 2  # only possible when entries are compared on f (compare="f")
OUT_OF_MEMORY = -1  # batch_search only: the search raised (see there)

# Trace event kinds (columns of the trace array: kind, cell, parent, g, h, h_parent, V, f).
EV_PUSH, EV_UPDATE, EV_POP, EV_REOPEN, EV_GOAL = 0, 1, 2, 3, 4
#: The same kinds typed, and the first trace row and a missing cell, for _record's calls.
EV_PUSH_T, EV_POP_T, EV_GOAL_T = np.int64(EV_PUSH), np.int64(EV_POP), np.int64(EV_GOAL)
NO_ROW = np.int64(0)
NO_CELL = np.int64(-1)
TRACE_COLUMNS = 8

# Optimal-child rules of the modified A* (thesis §4.5 "find the optimal child P").
CHILD_NONE = 0  # no penalty: every algorithm but modified_astar
CHILD_MIN_H = 1  # smallest h among the free, reachable, not closed neighbours
CHILD_MIN_F = 2  # smallest f (before V) among the same
CHILD_MIN_H_ANY = 3  # smallest h among all in-grid neighbours; no V if P is unusable


@njit(**INNER)
def octile_value(straight, diagonal):
    """The float of a cost of ``straight`` unit moves and ``diagonal`` sqrt 2 moves.

    Every octile g, h and f is this one function of integer counts, never a running sum:
    sums built move by move round differently along different paths (1 + r2 + r2 and
    r2 + 1 + r2 differ in the last bit), which made A* reopen closed cells under the
    consistent octile heuristic (470 reopenings in 306,137 expansions on a 1024 x 1024
    map at 20 %, and in 95 % of the 8room scenarios) and let rounding, not the tie rule,
    order equal f. With counts, equal costs are equal floats, and distinct ones keep their
    exact order: two costs of at most M moves each differ by A + B sqrt 2 with |A|, |B|
    <= M, which is 0 or at least 1 / |A - B sqrt 2| >= 1 / (2.5 M) (A**2 - 2 B**2 is a
    nonzero integer), far above the rounding of either (about M * 1e-16).
    """
    return float(straight) + SQRT2 * float(diagonal)


@njit(**INNER)
def heuristic(kind, r, c, gr, gc):
    """h of cell (r, c) towards goal (gr, gc); ``kind`` is a :class:`Heuristic` code."""
    if kind == 2:  # euclidean, the one kind that is not a sum of moves
        dr = abs(r - gr)
        dc = abs(c - gc)
        return math.sqrt(float(dr * dr + dc * dc))
    straight, diagonal = heuristic_counts(kind, r, c, gr, gc)
    return octile_value(straight, diagonal)


@njit(**INNER)
def heuristic_counts(kind, r, c, gr, gc):
    """The heuristics that are sums of moves (every kind but Euclidean, 2) as (unit moves,
    diagonal moves); :func:`heuristic` is ``octile_value`` of them."""
    dr = abs(r - gr)
    dc = abs(c - gc)
    if kind == 1:
        return dr + dc, np.int64(0)
    if kind == 3:
        lo = min(dr, dc)
        return max(dr, dc) - lo, lo
    if kind == 4:
        return max(dr, dc), np.int64(0)
    return np.int64(0), np.int64(0)


@njit(**INNER)
def counts_priority(cost_kind, priority_unit, h_kind, g_coef, weight, hp_coef):
    """Whether f (before V) is built from move counts: a heuristic that is a sum of moves
    (every kind but Euclidean) and coefficients with a scale (:func:`count_scale`): whole
    ones (astar, dijkstra, greedy, the weighted and improved A* with a whole w) or a w
    such as 1.5 or 2.25. Then q f = q g_coef g + q w (h + hp_coef h(parent)) is a + b
    sqrt 2 with integers a, b, and :func:`priority_from_counts` gives f; otherwise f is
    that formula in floats (w = 1.1, say, which no power of two makes whole).

    Under unit steps (g a count of unit moves) only the octile heuristic needs the counts:
    with whole h every term of the formula is a whole float, and the floats are the same
    (doing the counts anyway cost 4-5 % per expansion on pyastar2d's rule, A/B)."""
    octile_terms = (cost_kind == 1 and not priority_unit) or h_kind == 3
    return octile_terms and h_kind != 2 and count_scale(g_coef, weight, hp_coef) > 0


@njit(**INNER)
def _whole(x):
    return 0.0 <= x <= 1e6 and x == math.floor(x)


#: Largest power of two that :func:`count_scale` tries.
MAX_SCALE = 1024


@njit(**INNER)
def count_scale(g_coef, weight, hp_coef):
    """The smallest power of two q <= MAX_SCALE that makes q g_coef and q w whole, with
    hp_coef whole; 0 if there is none. f is then octile_value of whole counts times 1 / q,
    which is exact (a power of two): equal f are equal floats and distinct ones keep their
    order, as for whole coefficients (:func:`octile_value`)."""
    if not _whole(hp_coef):
        return np.int64(0)
    q = np.int64(1)
    while q <= MAX_SCALE:
        if _whole(q * g_coef) and _whole(q * weight):
            return q
        q *= 2
    return np.int64(0)


@njit(**INNER)
def priority_from_counts(gi, wi, pi, sg, dg, shy, dhy, shx, dhx, inv_q):
    """f (before V) of a cell whose g is (``sg``, ``dg``) moves and h (``shy``, ``dhy``),
    its parent's h (``shx``, ``dhx``), for the whole coefficients ``gi`` = q g_coef,
    ``wi`` = q w and ``pi`` = hp_coef, and ``inv_q`` = 1 / q (:func:`count_scale`)."""
    return octile_value(gi * sg + wi * (shy + pi * shx),
                        gi * dg + wi * (dhy + pi * dhx)) * inv_q


@njit(**INNER)
def corner_ok(blocked, cols, r, c, dr, dc, corner):
    """Whether the move (r, c) -> (r+dr, c+dc) may pass its corner.

    The target cell is assumed in the grid and free. ``corner``: 0 allowed (even between
    two obstacles, as the thesis's move (3,2)->(2,3) in §4.3), 1 if at least one of the
    two orthogonal cells is free, 2 only if both are free (Moving AI).
    """
    if dr == 0 or dc == 0 or corner == 0:
        return True
    a = blocked[(r + dr) * cols + c]
    b = blocked[r * cols + (c + dc)]
    if corner == 1:
        return not (a and b)
    return not (a or b)


#: corner_ok as plain Python, for tables built at import (its ``py_func``; under
#: ``NUMBA_DISABLE_JIT=1`` the function itself, which has none).
corner_ok_py = getattr(corner_ok, "py_func", corner_ok)


def _move_table():
    """``MOVES[corner, ob]``: the bits k of the moves (DR8[k], DC8[k]) that a cell whose
    3 x 3 block has obstacle bits ``ob`` (bit k set: the k-th neighbour is blocked or off
    the grid) may make under the corner rule ``corner``, as :func:`corner_ok` decides."""
    table = np.zeros((3, 256), dtype=np.uint8)
    for corner in range(3):
        for ob in range(256):
            block = np.zeros(9, dtype=np.bool_)  # the 3 x 3 block, row-major, x at 4
            for k in range(8):
                block[k if k < 4 else k + 1] = (ob >> k) & 1
            for k in range(8):
                dr, dc = int(DR8[k]), int(DC8[k])
                if not block[(1 + dr) * 3 + 1 + dc] and corner_ok_py(
                        block, 3, 1, 1, dr, dc, corner):
                    table[corner, ob] |= 1 << k
    return table


MOVES = _move_table()
#: The bits of the 4-connected moves: DR4 / DC4 are DR8 / DC8's moves 1, 3, 4 and 6.
CONN4_BITS = (1 << 1) | (1 << 3) | (1 << 4) | (1 << 6)


@njit(**INNER)
def step_cost(kind, dr, dc):
    """Cost of one move; ``kind`` 0 unit, 1 octile."""
    if kind == 1 and dr != 0 and dc != 0:
        return SQRT2
    return 1.0


@njit(inline="always")
def _before(fi, ti, si, fj, tj, sj):
    # Heap order: smaller f, then smaller tie key, then smaller sequence number.
    if fi != fj:
        return fi < fj
    if ti != tj:
        return ti < tj
    return si < sj


@njit(inline="always")
def _before_flat(fi, ti, si, fj, tj, sj):
    # _before without branches, for the choice between two children: that choice is a
    # coin flip for the branch predictor (benchmarks/open_list.py).
    return (fi < fj) | ((fi == fj) & ((ti < tj) | ((ti == tj) & (si < sj))))


#: 0 and 1 as unsigned indexes (see best_first's Notes on unsigned indexes): a literal
#: would be a signed int64, and Numba compares and adds uint64 with int64 in float64.
U0 = np.uint64(0)
U1 = np.uint64(1)


# Both sifts move a hole and write the moving entry once. Inlined into the search loops:
# as calls they cost 10 % of the search (A/B, 215 vs 193 ns per expansion on 64 x 64).
@njit(inline="always")
def _heap_push(hf, ht, hs, hc, size, f, tie, seq, cell):
    """Insert at position ``size`` (capacity is the caller's job) and sift up. Positions
    are unsigned (see best_first's Notes on unsigned indexes)."""
    i = np.uint64(size)
    while i != U0:
        up = (i - U1) >> U1
        if not _before(f, tie, seq, hf[up], ht[up], hs[up]):
            break
        hf[i] = hf[up]
        ht[i] = ht[up]
        hs[i] = hs[up]
        hc[i] = hc[up]
        i = up
    hf[i] = f
    ht[i] = tie
    hs[i] = seq
    hc[i] = cell


@njit(inline="always")
def _heap_pop(hf, ht, hs, hc, size):
    """Remove the top (returned as (f, cell)); ``size`` is the size before the pop."""
    top_f = hf[0]
    top_cell = hc[0]
    last = np.uint64(size - 1)  # positions unsigned, as in _heap_push
    f = hf[last]
    tie = ht[last]
    seq = hs[last]
    cell = hc[last]
    i = U0
    while True:
        best = (i << U1) | U1
        if best >= last:
            break
        if best + U1 < last:
            r = best + U1
            best += np.uint64(_before_flat(hf[r], ht[r], hs[r], hf[best], ht[best], hs[best]))
        if not _before(hf[best], ht[best], hs[best], f, tie, seq):
            break
        hf[i] = hf[best]
        ht[i] = ht[best]
        hs[i] = hs[best]
        hc[i] = hc[best]
        i = best
    hf[i] = f  # with size 1 this rewrites slot 0, now outside the heap
    ht[i] = tie
    hs[i] = seq
    hc[i] = cell
    return top_f, top_cell


# tie_key and push_entry are calls (INNER), not inlined in Numba's IR as the heap's sifts
# are: inlined, they cost 0.5 s more of a cold start (compile events, 2 alternations) for
# the same speed (A/B: THESIS A* and JPS on the Moving AI maps equal within 2 %).
@njit(**INNER)
def tie_key(tie_break, g, h):
    """The tie key of an entry with ``g`` and ``h`` under ``tie_break`` (a TieBreak code),
    smaller first: -g for larger g, h for smaller h, 0 for FIFO and LIFO (their order is
    the sequence number's). The heap, the layered queue and JPS's layer stack all use it."""
    if tie_break == 2:
        return -g
    if tie_break == 3:
        return h
    return 0.0


@njit(**INNER)
def push_entry(hf, ht, hs, hc, size, f, g, h, seq, tie_break, cell):
    """Push an open-list entry with the tie key of ``tie_break`` (:func:`tie_key`): FIFO
    by sequence number, LIFO by its negation. Returns the sequence key stored (``seq`` or
    ``-seq``)."""
    tie = tie_key(tie_break, g, h)
    key = -seq if tie_break == 1 else seq
    _heap_push(hf, ht, hs, hc, size, f, tie, key, cell)
    return key


# The copies in the growing functions are loops, not ``b[:m] = a``: a slice assignment
# compiles Numba's shape-mismatch error path (string formatting), 4.5 s of a cold start in
# a measured run. They allocate with the dtype classes the workspace uses, not
# ``dtype=a.dtype``: each dtype object compiles an ``np.empty`` of its own, and a copy
# helper generic over its array compiled once per dtype (7 compiles of a cold start, about
# 0.4 s in compile events, for the heap's and JPS's pool's growth).
@njit(**INNER)
def _grow_rows(a):
    """A float64 trace ``a`` with twice the rows, ``a`` copied into its first half."""
    b = np.empty((2 * a.shape[0], a.shape[1]), dtype=np.float64)
    for i in range(a.shape[0]):
        for j in range(a.shape[1]):
            b[i, j] = a[i, j]
    return b


# Trace only, so a call: inlined at its 11 sites it cost 0.3 s of a cold start. Its
# literal arguments are typed at the call (each literal value would compile a copy).
@njit(**INNER)
def _record(tr, n, kind, cell, parent, g, h, hp, v, f):
    # The caller guarantees room (see best_first); nothing grows here, so that no array
    # is reassigned inside the search loop (reassignment cost 2.5x in a measured run).
    tr[n, 0] = kind
    tr[n, 1] = cell
    tr[n, 2] = parent
    tr[n, 3] = g
    tr[n, 4] = h
    tr[n, 5] = hp
    tr[n, 6] = v
    tr[n, 7] = f


@njit(**INNER)
def _add_step(dr, dc, acc):
    # acc = (straight moves, diagonal moves, Euclidean length of longer segments)
    dr = abs(dr)
    dc = abs(dc)
    if dr + dc == 1:
        acc[0] += 1.0
    elif dr == 1 and dc == 1:
        acc[1] += 1.0
    elif dr + dc > 0:
        acc[2] += math.sqrt(float(dr * dr + dc * dc))


@njit(**INNER)
def _cost_length(acc, cost_kind):
    # Moves are counted and multiplied once, so the cost does not depend on the order of
    # summation: a path read forwards (search) or backwards (batch) gives the same bits.
    diag = SQRT2 if cost_kind == 1 else 1.0
    return acc[0] + diag * acc[1] + acc[2], acc[0] + SQRT2 * acc[1] + acc[2]


@njit(**INNER)
def path_metrics(path, cols, cost_kind):
    """(cost, Euclidean length) of a path of flat cell ids.

    Neighbour steps are counted (straight and diagonal) and costed once at the end;
    longer segments (any-angle paths) add their Euclidean length to both.
    """
    acc = _zeros3()
    for i in range(1, path.shape[0]):
        _add_step(path[i] // cols - path[i - 1] // cols, path[i] % cols - path[i - 1] % cols,
                  acc)
    return _cost_length(acc, cost_kind)


@njit(**INNER)
def _zeros3():
    # np.empty and a loop, not np.zeros: every allocator and dtype pair compiles its own
    # overload on a cold start (np.zeros's cost 0.06-0.16 s each, Numba's compile events).
    acc = np.empty(3, dtype=np.float64)
    for i in range(3):
        acc[i] = 0.0
    return acc


#: ``pmove`` of a cell with no parent (the start): no move of DR8 / DC8.
NO_MOVE = 255


@njit(**INNER)
def parent_of(pmove, cell, cols):
    """The parent of ``cell`` from its parent move (``pmove``, best_first's Notes), or -1."""
    k = pmove[cell]
    if k == NO_MOVE:
        return np.int64(-1)
    return cell - (DR8[k] * cols + DC8[k])


@njit(**INNER)
def walk_back(pmove, start, goal, n, cols, cost_kind):
    """Follow the parent moves (``pmove``) from ``goal`` to ``start`` without allocating
    a path.

    Returns (status, cells on the path, cost, length): status ``FOUND``, or
    ``PARENT_CYCLE`` with cost and length 0 when the pointers form a cycle (possible only
    with compare on f; cells is then ``n + 1``).
    """
    acc = _zeros3()
    count = 1
    cur = goal
    while cur != start and count <= n:
        k = pmove[cur]
        _add_step(DR8[k], DC8[k], acc)
        cur -= DR8[k] * cols + DC8[k]
        count += 1
    if count > n:
        return PARENT_CYCLE, count, 0.0, 0.0
    cost, length = _cost_length(acc, cost_kind)
    return FOUND, count, cost, length


@njit(**JIT)
def stale_by_f(g_coef, hp_coef, child_rule):
    """Whether f tells stale heap entries exactly: every improvement strictly lowers f
    (module docstring). Distinct path costs differ by far more than an ulp of f (sums of
    1 and sqrt 2), so the rounded f drops too. Otherwise ``live`` must hold every cell."""
    return g_coef > 0.0 and hp_coef == 0.0 and child_rule == 0


#: Levels of the bucket queue's ring: while level F is expanded every live entry has
#: f in [F, F + 2] (bucket_ok), so 4 levels never mix two values of f.
RING = 4


@njit(**JIT)
def bucket_ok(connectivity, cost_kind, h_kind, priority_unit, g_coef, weight, hp_coef,
              child_rule):
    """Whether the open list can be a bucket queue, with the heap's exact pop order.

    It can when every priority is an integer and a move changes it by 0, 1 or 2: unit
    steps in the priority, f = g + h, and h zero, Chebyshev on 8 neighbours or Manhattan
    on 4 (each changes by at most 1 per move, so f never drops). Then a ring of RING
    levels of f, each split by h (the larger_g / smaller_h ties: at one f, smaller h is
    larger g) into FIFO lists (stacks for LIFO), pops in (f, tie key, sequence) order.
    pyastar2d's rule, BFS and unit-cost Dijkstra qualify; octile costs and THESIS's
    Manhattan on 8 neighbours do not. On pyastar2d's rule with larger_g ties, A* took
    1.8-2.2x less time per expansion than with the heap (A/B, distinct queries on 64 to
    1024 maps); 2.3-3.3x in a bare A* (benchmarks/open_list.py).
    """
    unit = priority_unit or cost_kind == 0
    h_ok = h_kind == 0 or (h_kind == 4 and connectivity == 8) or (
        h_kind == 1 and connectivity == 4)
    return (unit and h_ok and g_coef == 1.0 and weight == 1.0 and hp_coef == 0.0
            and child_rule == 0)


#: Buckets of the layered queue's ring, and buckets per unit of f: while layer F is
#: expanded every queued f lies in [F, F + 2 sqrt 2] (layered_ok), inside the ring's
#: span of LAYER_RING / LAYER_SCALE = 4, so the ring never wraps onto itself.
LAYER_RING = 256
LAYER_SCALE = 64.0


@njit(**JIT)
def layered_ok(connectivity, cost_kind, h_kind, priority_unit, g_coef, weight, hp_coef,
               child_rule, tie_break):
    """Whether the open list can be the layered queue, with the heap's exact pop order.

    It can when f = g + h is exact (integer counts, :func:`counts_priority`, or whole
    numbers), h is consistent for the moves (so f never drops along a move, and no closed
    cell is ever improved), and ties go to the larger g (``larger_g``, or ``smaller_h``,
    the same order when f is equal and exact). MOVINGAI's A* and Dijkstra qualify.

    The queue, in pop order, is the current layer (a list of entries, all at the f of
    the cell being expanded, sorted by tie key and sequence) and then a ring of
    buckets of f holding every entry with a larger f. Why the layer can be a list: a
    child at its parent's f has a larger g than the parent, which was the smallest of
    the whole queue, so the child comes before every queued entry and is put at the
    front (among its siblings, in tie order); a layer's other entries were pushed from
    smaller f, and are sorted once, when the ring hands the layer over. On MOVINGAI
    1024 x 1024 maps at 20 %, 29 % of pushes stay in the layer, and layers average 60-70
    entries.
    """
    unit = priority_unit or cost_kind == 0
    if connectivity == 4:
        consistent = h_kind != 2
    elif unit:
        consistent = h_kind == 0 or h_kind == 4
    else:
        consistent = h_kind == 0 or h_kind == 3 or h_kind == 4
    exact = counts_priority(cost_kind, priority_unit, h_kind, g_coef, weight, hp_coef) or (
        unit and h_kind != 2 and h_kind != 3)
    return (consistent and exact and g_coef == 1.0 and weight == 1.0 and hp_coef == 0.0
            and child_rule == 0 and (tie_break == 2 or tie_break == 3))


@njit(**INNER)
def _sort_layer(head, key, nxt):
    """Sort the linked list from ``head`` (successors in ``nxt``) by ``key``, stably,
    and return its new head: a bottom-up merge sort (S. Tatham's), in place, O(m log m).
    The list comes in push order, so stability keeps the sequence order of equal keys."""
    if head < 0:
        return head
    k = 1
    while True:
        p = head
        head = -1
        tail = -1
        merges = 0
        while p >= 0:
            merges += 1
            q = p
            psize = 0
            for _ in range(k):
                psize += 1
                q = nxt[q]
                if q < 0:
                    break
            qsize = k
            while psize > 0 or (qsize > 0 and q >= 0):
                if psize == 0:
                    e = q
                    q = nxt[q]
                    qsize -= 1
                elif qsize == 0 or q < 0 or key[p] <= key[q]:
                    e = p
                    p = nxt[p]
                    psize -= 1
                else:
                    e = q
                    q = nxt[q]
                    qsize -= 1
                if tail < 0:
                    head = e
                else:
                    nxt[tail] = e
                tail = e
            p = q
        nxt[tail] = -1
        if merges <= 1:
            return head
        k *= 2


#: Layers of up to this many entries are sorted in a contiguous scratch (keys copied
#: once), larger ones as a linked list (:func:`_sort_layer`); on MOVINGAI 1024 x 1024
#: maps at 20 % layers average 60-70 entries and the largest held about 900.
LAYER_SCRATCH = 2048
#: Runs of this many scratch entries are insertion-sorted before the merges.
_RUN = 16


@njit(**INNER)
def _insertion_sort(key, idx, lo, hi, budget):
    """Insertion sort of ``key[lo:hi]`` (and ``idx`` with it), stable, stopping once it
    has moved entries more than ``budget`` places in all. Returns where it stopped, i:
    ``key[lo:i]`` is sorted, and all of it once i >= hi."""
    i = lo + 1
    while i < hi:
        # indexes unsigned (all >= lo >= 0): no negative-index fix-up (see best_first)
        k = key[np.uint64(i)]
        e = idx[np.uint64(i)]
        j = i
        while j > lo and key[np.uint64(j - 1)] > k:  # strict: equal keys keep their order
            uj = np.uint64(j)
            key[uj] = key[uj - U1]
            idx[uj] = idx[uj - U1]
            j -= 1
        key[np.uint64(j)] = k
        idx[np.uint64(j)] = e
        budget -= i - j
        i += 1
        if budget < 0:
            break
    return i


@njit(**INNER)
def _sort_scratch(key, idx, m):
    """Sort ``key[:m]`` (and ``idx`` with it) ascending and stably: insertion sort of the
    whole while it moves fewer than 8 entries per entry, else insertion sort on runs of
    _RUN, then bottom-up merges through the scratch's second half (``key`` and ``idx``
    hold 2 * LAYER_SCRATCH).

    Live layers come nearly sorted: pushed later, mostly at a smaller g (MOVINGAI,
    20 %: 2.4 inversions per entry at 256 x 256, 4.1 at 1024 x 1024, layers of 26 and
    40 live entries), so the first pass usually finishes (8 % less time per expansion
    at 1024 x 1024, in-process A/B)."""
    if _insertion_sort(key, idx, np.int64(0), m, 8 * m) >= m:
        return
    # far from sorted: the runs and merges, from the order the first pass left
    for lo in range(0, m, _RUN):
        # a run moves fewer than _RUN ** 2 / 2 entries: this budget never runs out
        _insertion_sort(key, idx, lo, min(lo + _RUN, m), _RUN * _RUN)
    src = 0
    dst = LAYER_SCRATCH
    width = _RUN
    while width < m:
        for lo in range(0, m, 2 * width):
            mid = min(lo + width, m)
            hi = min(lo + 2 * width, m)
            i = lo
            j = mid
            for o in range(lo, hi):
                if j >= hi or (i < mid and key[src + i] <= key[src + j]):
                    key[dst + o] = key[src + i]
                    idx[dst + o] = idx[src + i]
                    i += 1
                else:
                    key[dst + o] = key[src + j]
                    idx[dst + o] = idx[src + j]
                    j += 1
        src, dst = dst, src
        width *= 2
    if src != 0:
        for i in range(m):
            key[i] = key[src + i]
            idx[i] = idx[src + i]


@njit(**INNER)
def _next_layer(hf, ht, hs, hc, bhead, btail, cb, lkey, lid, mark, closed_s, free):
    """Hand the ring's smallest f over as the new layer: every live entry at that f,
    sorted by tie key and sequence (``lkey``, ``lid``: scratch of 2 * LAYER_SCRATCH).

    An entry whose cell is closed (``mark`` holds ``closed_s``) is stale, and its slot
    goes to the free list from ``free`` instead of the sort: under this queue's
    conditions (:func:`layered_ok`) a cell improved after its push has a newer entry at
    a smaller f, popped and closed before this layer, so these are exactly the entries
    the search would pop and skip (30 % of the pushes on MOVINGAI 256 x 256 maps at
    20 %). Returns (head of the layer, or -1 if every entry was stale; live entries in
    it; ring position; stale entries dropped; head of the free list)."""
    while bhead[np.uint64(cb)] < 0:  # fewer than LAYER_RING steps: the ring is not empty
        cb = (cb + 1) & (LAYER_RING - 1)
    e = bhead[np.uint64(cb)]
    fmin = hf[np.uint64(e)]
    while e >= 0:  # a bucket may hold several values of f (indexes >= 0: unsigned)
        ue = np.uint64(e)
        if hf[ue] < fmin:
            fmin = hf[ue]
        e = hs[ue]
    e = bhead[np.uint64(cb)]
    lh = -1  # the layer, then the bucket's rest, both kept in push order
    lt = -1
    rh = -1
    rt = -1
    m = 0
    stale = 0
    while e >= 0:
        ue = np.uint64(e)
        nx = hs[ue]
        hs[ue] = -1
        if hf[ue] == fmin and mark[np.uint64(hc[ue])] == closed_s:
            hs[ue] = free
            free = e
            stale += 1
        elif hf[ue] == fmin:
            if m < LAYER_SCRATCH:
                lkey[np.uint64(m)] = ht[ue]
                lid[np.uint64(m)] = e
            m += 1
            if lt < 0:
                lh = e
            else:
                hs[np.uint64(lt)] = e
            lt = e
        else:
            if rt < 0:
                rh = e
            else:
                hs[np.uint64(rt)] = e
            rt = e
        e = nx
    bhead[np.uint64(cb)] = rh
    btail[np.uint64(cb)] = rt
    if m == 0:
        return np.int64(-1), m, cb, stale, free
    if m > LAYER_SCRATCH:
        return np.int64(_sort_layer(lh, ht, hs)), m, cb, stale, free
    _sort_scratch(lkey, lid, m)
    for i in range(m - 1):  # entry ids are >= 0: unsigned
        ui = np.uint64(i)
        hs[np.uint64(lid[ui])] = lid[ui + U1]
    hs[np.uint64(lid[np.uint64(m - 1)])] = -1
    return np.int64(lid[0]), m, cb, stale, free


@njit(**INNER)
def _optimal_child(blocked, rows, cols, xr, xc, gr, gc, gx, hx, dr_tab, dc_tab, cost_kind,
                   h_kind, corner, priority_unit, g_coef, weight, hp_coef, child_rule,
                   v_unit, mark, closed_s, exact, exact_f, gi, wi, pi, sx, dx, shx, dhx,
                   inv_q):
    """The modified A*'s optimal child P of (xr, xc) and the expansion's penalty V
    (thesis §4.5): (V, P's cell, -1 if none). A call, not part of the search loop: it
    runs only for modified_astar, and out of the loop it compiles faster. ``exact``,
    ``exact_f`` and the counts (``gi, wi, pi, inv_q``, g's ``sx, dx``, h(x)'s ``shx,
    dhx``) are the loop's, so that a min_f child's f is the one the loop computes."""
    v = v_unit * hx
    p_child = -1
    best = np.inf
    usable = False
    for k in range(dr_tab.shape[0]):
        dr = dr_tab[k]
        dc = dc_tab[k]
        yr = xr + dr
        yc = xc + dc
        if yr < 0 or yr >= rows or yc < 0 or yc >= cols:
            continue
        y = yr * cols + yc
        ok = (
            not blocked[y]
            and mark[y] != closed_s
            and corner_ok(blocked, cols, xr, xc, dr, dc, corner)
        )
        if child_rule != 3 and not ok:
            continue
        hy = heuristic(h_kind, yr, yc, gr, gc)
        if child_rule == 2:
            dd = np.int64(1) if (exact and dr != 0 and dc != 0) else np.int64(0)
            if exact_f:  # as in best_first's loop
                shy, dhy = heuristic_counts(h_kind, yr, yc, gr, gc)
                val = priority_from_counts(gi, wi, pi, sx + 1 - dd, dx + dd, shy, dhy, shx,
                                           dhx, inv_q)
            else:
                if exact:
                    gy = octile_value(sx + 1 - dd, dx + dd)
                else:
                    gy = gx + (1.0 if priority_unit else step_cost(cost_kind, dr, dc))
                val = g_coef * gy + weight * (hy + hp_coef * hx)
        else:
            val = hy
        if val < best:  # strict: the first in neighbour order wins ties
            best = val
            p_child = y
            usable = ok
    if child_rule == 3 and not usable:
        # "if it finds an obstacle then it will try to expand the other cells with
        # previous priority" (thesis §4.4): no penalty this expansion.
        v = 0.0
    return v, p_child


@njit(**INNER)
def _bucket_push(e, cell, f, h, by_h, lifo, nh, hs, hc, bhead, btail, bcount, bmin):
    """Make entry ``e`` for ``cell`` with integer priority ``f``: its level's list for h
    (``by_h``, the larger_g / smaller_h ties) or its only list, at the end (FIFO) or the
    front (``lifo``). For the start entry. The search loop writes the same steps (and the
    pop) in place, on purpose: with this function inlined there instead, A* on
    pyastar2d's rule took 180 instead of 110 ns per expansion on 64 x 64 maps (A/B)."""
    lv = f % RING
    b = h if by_h else 0
    hc[e] = cell
    hs[e] = -1
    i = lv * nh + b
    if lifo:
        hs[e] = bhead[i]
        bhead[i] = e
    elif btail[i] < 0:
        bhead[i] = e
        btail[i] = e
    else:
        hs[btail[i]] = e
        btail[i] = e
    bcount[lv] += 1
    bmin[lv] = min(bmin[lv], b)


@njit(**JIT)  # JIT, not INNER: its np.empty calls share workspace_arrays' compiles
def heap_arrays(cap):
    """An empty open list of capacity ``cap``: f, tie key, sequence number, cell."""
    return (np.empty(cap, dtype=np.float64), np.empty(cap, dtype=np.float64),
            np.empty(cap, dtype=np.int64), np.empty(cap, dtype=np.int32))


@njit(**INNER)
def push_start(tr, g, fval, parent, mark, open_s, start, h0, start_parent, hf, ht, hs,
               hc, tie_break, trace_on):
    """First entry of the searches with loops of their own (JPS, Theta*), in a workspace
    (:func:`workspace_arrays`) stamped ``open_s`` for open cells (``open_s + 1`` closed):
    the start is open with g = 0, f = ``h0`` and parent ``start_parent``, the heap's one
    entry. Returns the trace rows used: the start's push is recorded in ``tr`` (the
    caller's, at least 1 row) when ``trace_on``."""
    g[start] = 0.0
    parent[start] = start_parent
    fval[start] = h0
    mark[start] = open_s
    _heap_push(hf, ht, hs, hc, 0, h0, h0 if tie_break == 3 else 0.0, 0, start)
    ntr = 0
    if trace_on:
        _record(tr, NO_ROW, EV_PUSH_T, np.int64(start), NO_CELL, 0.0, h0, 0.0, 0.0, h0)
        ntr = 1
    return ntr


@njit(**INNER)
def grown_heap(hf, ht, hs, hc):
    """Four arrays of one length with :func:`heap_arrays`' dtypes (f, tie key, sequence,
    cell: the heap's, and the first four of JPS's ring pool), doubled, their entries
    copied (a loop, not slices: see :func:`_grow_rows`)."""
    nf, nt, ns, nc = heap_arrays(2 * hf.shape[0])
    for i in range(hf.shape[0]):
        nf[i] = hf[i]
        nt[i] = ht[i]
        ns[i] = hs[i]
        nc[i] = hc[i]
    return nf, nt, ns, nc


@njit(**INNER)
def make_room(hf, ht, hs, hc, tr, size, ntr, room, trace_on):
    """Double the heap if ``room`` more entries might not fit, and the trace if
    ``room + 2`` more rows might not; called outside the hot loops, never inside."""
    if size + room > hf.shape[0]:
        hf, ht, hs, hc = grown_heap(hf, ht, hs, hc)
    if trace_on and ntr + room + 2 > tr.shape[0]:
        tr = _grow_rows(tr)
    return hf, ht, hs, hc, tr


#: Largest stamp before a workspace's ``mark`` is cleared and stamps start over: a query
#: stamps at most ``STAMP_LIMIT + 4`` (:func:`restamp`), and ``mark`` is uint8. One byte
#: per cell, not four, made A* 4-6 % faster on 1024 x 1024 grids (a quarter of the
#: footprint of the 3 x 3 stamp reads, in-process A/B) at the cost of clearing ``mark``
#: every 125 queries: n bytes, about 0.2 us per query on a 512 x 512 workspace.
STAMP_LIMIT = 250

#: The diagonal moves of a packed octile cost (best_first's Notes): the low 32 bits, the
#: unit moves above them. A search makes fewer than 2**31 moves along any path (its grid
#: would hold more than 2**31 cells).
COUNT_MASK = np.int64(0xFFFFFFFF)


@njit(**INNER)
def pack_counts(straight, diagonal):
    """An octile cost of ``straight`` unit and ``diagonal`` sqrt 2 moves as one int64 (the
    bits a g holds under octile costs; see :func:`best_first`'s Notes)."""
    return (straight << 32) | diagonal


@njit(**INNER)
def unpack_counts(packed):
    """(straight, diagonal) of a :func:`pack_counts` value."""
    return packed >> 32, packed & COUNT_MASK


@njit(**JIT)
def workspace_arrays(n, span, with_live, with_vcell):
    """The arrays of one search workspace, for grids of up to ``n`` cells whose rows +
    cols is at most ``span``: (g, fval, parent, mark, vcell, live, hf, ht, hs, hc, bhead,
    btail, bcount, bmin, pmove); ``parent`` holds parent cells (JPS, Theta*), ``pmove``
    parent moves (:func:`best_first`).
    ``live`` holds ``n`` cells only ``with_live`` (the algorithms where not
    :func:`stale_by_f`) and ``vcell`` only ``with_vcell`` (traces), else 1.

    Nothing but ``mark`` is initialised: a query reads only cells it stamped itself (see
    :func:`best_first`). Reusing one workspace matters: a fresh one is fresh memory,
    and its first touch costs a page fault per 4 KiB (1,400-5,300 faults per query on
    512 x 512 and 1024 x 1024 maps, 7 ms of a 16 ms query, measured)."""
    g = np.empty(n, dtype=np.float64)
    fval = np.empty(n, dtype=np.float64)  # value of the cell's current open entry
    parent = np.empty(n, dtype=np.int32)
    mark = np.empty(n, dtype=np.uint8)  # stamps: see best_first, restamp; zeroed below
    vcell = np.empty(n if with_vcell else 1, dtype=np.float64)  # V of the entry (trace)
    for i in range(n):  # loops, not np.zeros (see _zeros3)
        mark[i] = 0
    for i in range(vcell.shape[0]):
        vcell[i] = 0.0
    # int32 keys: a search pushes fewer than 2**31 entries (its heap would take 60 GB).
    live = np.empty(n if with_live else 1, dtype=np.int32)
    # The bucket queue's list heads and tails (RING levels x (span + 1) values of h, an
    # upper bound of h + 1; the layered queue's ring uses them too), and per level the
    # entry count and the smallest h that may be non-empty. Allocated here, not in helpers:
    # np.empty compiles once per caller kind (JIT or INNER flags), 35 ms each.
    m = max(RING * (span + 1), LAYER_RING)
    bhead = np.empty(m, dtype=np.int32)
    btail = np.empty(m, dtype=np.int32)
    bcount = np.empty(RING, dtype=np.int64)
    bmin = np.empty(RING, dtype=np.int64)
    hf, ht, hs, hc = heap_arrays(max(1024, n // 8))
    pmove = np.empty(n, dtype=np.uint8)  # parent moves, best_first only
    return (g, fval, parent, mark, vcell, live, hf, ht, hs, hc, bhead, btail, bcount, bmin,
            pmove)


@njit(**JIT)
def restamp(mark, stamp):
    """The stamp base of the next query on a workspace whose last base was ``stamp``:
    the query stamps ``base + 1`` (open) and ``base + 2`` (closed). Before uint8 stamps
    could wrap (bases above :data:`STAMP_LIMIT`), ``mark`` is cleared and stamps start
    over: the query on base ``stamp`` then stamps a cleared ``mark``, and ``stamp``, at
    most ``STAMP_LIMIT + 2``, leaves stamps of at most ``STAMP_LIMIT + 4`` < 256."""
    if stamp > STAMP_LIMIT:
        for i in range(mark.shape[0]):  # a loop, not a slice fill (see _grow_rows)
            mark[i] = 0
        return np.int64(0)
    return stamp + 2


@njit(**JIT)
def best_first(
    blocked,
    rows,
    cols,
    start,
    goal,
    connectivity,
    cost_kind,
    h_kind,
    corner,
    goal_test,
    tie_break,
    priority_unit,
    g_coef,
    weight,
    hp_coef,
    child_rule,
    v_scale,
    v_on_update,
    compare_f,
    reopen,
    trace_on,
    g,
    fval,
    pmove,
    mark,
    base,
    vcell,
    live,
    hf,
    ht,
    hs,
    hc,
    bhead,
    btail,
    bcount,
    bmin,
):
    """Best-first search on a flat grid; every variant of the module table.

    One query in a caller-owned workspace. The open list is the bucket queue where
    :func:`bucket_ok` allows it, else the layered queue where :func:`layered_ok` does,
    else the heap; all three pop in the same order. ``mark`` is never cleared: the query
    stamps its open and closed cells with ``base + 1`` and ``base + 2``.

    The search loop is written in this function, not one call down: on a cold start
    every jitted level re-optimises all the code below it (Numba links the callees' IR
    and runs the module passes again), and each level cost 0.5-1.1 s (Numba's compile
    events: 20.3 s with three levels, 19.4 s with one).

    Parameters
    ----------
    blocked : ndarray of bool, shape (rows * cols,)
        C-order obstacle map, True = obstacle.
    rows, cols : int
    start, goal : int
        Flat cell ids ``row * cols + col``, free and in the grid.
    connectivity, cost_kind, h_kind, corner, goal_test, tie_break : int
        Codes of :class:`~astar_study.conventions.Conventions` (see ``Conventions.codes``).
    priority_unit : bool
        Use unit step costs in the priority (BFS) whatever ``cost_kind`` says; the reported
        cost always uses ``cost_kind``.
    g_coef, weight, hp_coef : float
        Coefficients of the priority formula of the module docstring.
    child_rule : int
        ``CHILD_*`` code: how the modified A* picks its optimal child P.
    v_scale : float
        Factor on the penalty V = h(x) / h(start) * rows * cols (thesis §4.4).
    v_on_update : bool
        Also add V when an open or closed entry is improved (literal reading: no).
    compare_f : bool
        Improve an entry when the new f is smaller (literal "compare the value of Y")
        rather than the new g (standard).
    reopen : bool
        Move an improved closed cell back to the open list (the thesis's pseudo-code).
    trace_on : bool
        Record every push, update, pop, reopen and goal event.
    g, fval, pmove, mark, vcell, live, hf, ht, hs, hc, bhead, btail, bcount, bmin
        A workspace (:func:`workspace_arrays`) for at least this grid, with ``live`` and
        ``vcell`` as this search needs them.
    base : int
        The stamp base (:func:`restamp`): the search stamps ``base + 1`` and ``base + 2``,
        which no value left in ``mark`` may equal.

    Notes
    -----
    The hot loop runs until the goal is found, the open list is empty, or the heap or the
    trace could overflow in the next expansion; then the arrays are grown and the loop
    resumes. They are never replaced inside the hot loop: an array reassigned there made
    the search 2.5-3x slower (measured twice). A cell is open when ``mark`` holds
    ``base + 1``, closed when it holds ``base + 2``, and unseen otherwise: a workspace
    reused across queries is never cleared, only re-stamped.

    With the bucket queue (:func:`bucket_ok`) entry ``e``'s cell is ``hc[e]`` and its
    successor in its list ``hs[e]``; ``size`` counts the entries ever made (the heap
    arrays' room check still applies), ``in_queue`` the live ones and ``level`` the level
    being expanded.

    With the layered queue (:func:`layered_ok`) entry ``e`` has f ``hf[e]``, tie key
    ``ht[e]``, cell ``hc[e]`` and successor ``hs[e]`` in its list (the layer from
    ``lhead``, or a bucket of the ring ``bhead``, ``btail``); ``size`` and ``in_queue``
    count as for the bucket queue, ``level`` is the ring position and ``lhead`` -1 when
    the next layer must come from the ring.

    The hot loop indexes its arrays with unsigned copies of cell and entry ids (``ux``,
    ``uy``, ``ue``, ...), all known to be >= 0: Numba gives every signed index a fix-up
    for negative values (add the length), 3-4 instructions and often a reload of the
    length from the stack. Instructions counted by callgrind (4 searches on 256 x 256,
    20 %): 1,691 -> 1,353 per expansion under MOVINGAI, 1,709 -> 1,326 on pyastar2d's
    rule; time per expansion 8-15 % less at 64, 256 and 1024 (in-process A/B).

    A cell's parent is kept as the move that reached it, ``pmove[cell]`` (k of DR8 /
    DC8 order, :data:`NO_MOVE` for the start; :func:`parent_of`): one byte written per
    push instead of a four-byte cell id.

    Octile costs (``exact``) are kept as counts: the 64 bits of ``g[cell]`` hold its unit
    moves times 2**32 plus its diagonal moves (``gbits``, a view of ``g`` as int64), and
    every g, and f where :func:`counts_priority` allows, is :func:`octile_value` of
    integer counts. One word per cell instead of g and an array of diagonal counts (4-10 %
    less time per expansion under MOVINGAI, in-process A/B): at 1024 x 1024 the loop
    waits on the cell state's cache misses (see the README).

    Returns
    -------
    status : int
        ``FOUND``, ``NOT_FOUND`` or ``PARENT_CYCLE``.
    path : ndarray of int64, shape (k, 2)
        (row, col) cells, start first; shape (0, 2) unless found.
    cost, length : float
        Sum of step costs under ``cost_kind`` and Euclidean length, recomputed from the path.
    expanded, generated, pushes, reopened : int
        Expansions (closings, re-expansions included), distinct cells ever put in the open
        list, all insertions, and closed cells moved back to the open list.
    trace : ndarray of float64, shape (events, 8)
        Only filled when ``trace_on``.
    hf, ht, hs, hc : ndarray
        The heap arrays, grown if the search needed more room (keep them for the next).
    """
    n = rows * cols
    gbits = g.view(np.int64)  # packed octile counts (see Notes)
    open_s = base + 1
    closed_s = base + 2
    tr = np.empty((256 if trace_on else 1, TRACE_COLUMNS), dtype=np.float64)
    gr = goal // cols
    gc = goal % cols
    if connectivity == 8:
        dr_tab = DR8
        dc_tab = DC8
    else:
        dr_tab = DR4
        dc_tab = DC4
    h_start = heuristic(h_kind, start // cols, start % cols, gr, gc)
    # The thesis's V = h(x) / h(start) * rows * cols; with h(start) = 0 there is no
    # scale, and V is taken as 0 (only start == goal or the zero heuristic).
    v_unit = v_scale * rows * cols / h_start if h_start > 0.0 else 0.0

    g[start] = 0.0  # also the packed counts (0, 0) of octile costs: both are 64 zero bits
    pmove[start] = NO_MOVE
    f0 = weight * h_start  # g = 0 and h(parent) = 0 for the start (thesis §4.3)
    exact_f = counts_priority(cost_kind, priority_unit, h_kind, g_coef, weight, hp_coef)
    q = count_scale(g_coef, weight, hp_coef) if exact_f else np.int64(1)
    gi = np.int64(g_coef * q) if exact_f else np.int64(0)  # whole when exact_f
    wi = np.int64(weight * q) if exact_f else np.int64(0)
    pi = np.int64(hp_coef) if exact_f else np.int64(0)
    inv_q = 1.0 / q  # exact: q is a power of two
    if exact_f:
        sh0, dh0 = heuristic_counts(h_kind, start // cols, start % cols, gr, gc)
        f0 = priority_from_counts(gi, wi, pi, np.int64(0), np.int64(0), sh0, dh0,
                                  np.int64(0), np.int64(0), inv_q)
    fval[start] = f0
    mark[start] = open_s
    if trace_on:
        vcell[start] = 0.0
    bucket = bucket_ok(connectivity, cost_kind, h_kind, priority_unit, g_coef, weight,
                       hp_coef, child_rule)
    layered = not bucket and layered_ok(connectivity, cost_kind, h_kind, priority_unit,
                                        g_coef, weight, hp_coef, child_rule, tie_break)
    level = 0
    # the layered queue's sort scratch (a 1-entry stand-in for the other queues)
    lkey = np.empty(2 * LAYER_SCRATCH if layered else 1, dtype=np.float64)
    lid = np.empty(2 * LAYER_SCRATCH if layered else 1, dtype=np.int64)
    if layered:
        for i in range(LAYER_RING):
            bhead[i] = -1
            btail[i] = -1
        hf[0] = f0
        ht[0] = 0.0
        hc[0] = start
        hs[0] = -1  # the start alone is the first layer (lhead = 0)
        level = np.int64(f0 * LAYER_SCALE) & (LAYER_RING - 1)
    elif bucket:
        nh = rows + cols + 1
        for i in range(RING * nh):  # loops, not slice fills (see _grow_rows)
            bhead[i] = -1
            btail[i] = -1
        for i in range(RING):
            bcount[i] = 0
            bmin[i] = nh
        level = np.int64(f0)
        _bucket_push(np.int64(0), start, level, np.int64(h_start),
                     tie_break == 2 or tie_break == 3, tie_break == 1, nh, hs, hc, bhead,
                     btail, bcount, bmin)
    else:
        _heap_push(hf, ht, hs, hc, 0, f0, h_start if tie_break == 3 else 0.0, 0, start)
    if not stale_by_f(g_coef, hp_coef, child_rule):
        live[start] = 0  # else live is a 1-cell stand-in (workspace_arrays)
    size = 1  # heap entries, or entries ever made (bucket and layered queues)
    seq = np.int64(1)  # typed: a literal 1 compiled push_entry twice (see NO_TRACE)
    expanded = 0
    generated = 1
    pushes = 1
    reopened = 0
    ntr = 0  # trace rows
    in_queue = 1  # live entries of the bucket or layered queue
    lhead = 0  # the layer's head (layered queue)
    free = np.int64(-1)  # its list of reusable entry slots (typed, as seq)
    status = NOT_FOUND
    if trace_on:
        _record(tr, NO_ROW, EV_PUSH_T, np.int64(start), NO_CELL, 0.0, h_start, 0.0, 0.0, f0)
        ntr = 1
    if start == goal:
        status = FOUND
        if trace_on:
            _record(tr, NO_ROW + 1, EV_GOAL_T, np.int64(start), NO_CELL,
                    0.0, h_start, 0.0, 0.0, f0)
            ntr = 2

    nnb = dr_tab.shape[0]
    conn_bits = np.int64(0xFF) if connectivity == 8 else np.int64(CONN4_BITS)
    bu = blocked.view(np.uint8)
    by_f = stale_by_f(g_coef, hp_coef, child_rule)
    monotone = bucket or layered  # f = g + h, exact, h consistent (bucket_ok, layered_ok)
    # Improve on g, or on f (compare_f): the same test where f = g + h is exact.
    cmp_g = monotone or not compare_f
    ng = 0  # children put in the layer by this expansion (layered)
    nh = rows + cols + 1
    by_h = tie_break == 2 or tie_break == 3
    exact = cost_kind == 1 and not priority_unit
    sx = np.int64(0)  # unit and diagonal moves of g[x] (exact, or exact_f: unit steps)
    dx = np.int64(0)
    shx = np.int64(0)  # and of h(x) (exact_f only)
    dhx = np.int64(0)
    more = True
    while more:  # the hot loop, then room for it outside (never grown inside, see Notes)
        more = False
        while (in_queue > 0 if monotone else size > 0) and status == NOT_FOUND:
            if size + nnb > hf.shape[0] or (trace_on and ntr + nnb + 2 > tr.shape[0]):
                more = True
                break
            if bucket:  # the bucket queue's next entry (_bucket_push says why in place)
                key = 0
                lv = level % RING
                while bcount[lv] == 0:  # at most 2 steps: live f lie in [level, level + 2]
                    level += 1
                    lv = level % RING
                b = bmin[lv]
                while bhead[np.uint64(lv * nh + b)] < 0:  # (indexes >= 0: unsigned)
                    b += 1
                bmin[lv] = b
                i = np.uint64(lv * nh + b)
                ue = np.uint64(bhead[i])
                bhead[i] = hs[ue]
                if hs[ue] < 0:
                    btail[i] = -1
                bcount[lv] -= 1
                if bcount[lv] == 0:
                    bmin[lv] = nh
                in_queue -= 1
                x = hc[ue]
                f = float(level)
            elif layered:  # the layer's front, or the next layer (layered_ok says why)
                key = 0
                if lhead < 0:
                    lhead, _, level, stale, free = _next_layer(
                        hf, ht, hs, hc, bhead, btail, level, lkey, lid, mark, closed_s,
                        free)
                    in_queue -= stale
                    if lhead < 0:
                        continue  # every entry at that f was stale: the next f
                e = lhead
                ue = np.uint64(e)
                lhead = hs[ue]
                in_queue -= 1
                x = hc[ue]
                f = hf[ue]
                hs[ue] = free  # the entry is done with: its slot is reused
                free = e
                ng = 0
            else:
                key = hs[0]  # the top's sequence key (for the live test)
                f, x = _heap_pop(hf, ht, hs, hc, size)
                size -= 1
            ux = np.uint64(x)  # indexes unsigned: no negative-index fix-up
            if mark[ux] == closed_s:
                continue  # stale entry: the cell was closed since
            if by_f:
                # Stale if the cell was improved since. In the bucket and layered queues
                # an open cell popped is never stale: f = g + h with h consistent, so
                # its newer entries have a smaller f and popped first.
                if not monotone and f != fval[ux]:
                    continue
            elif key != live[ux]:
                continue
            mark[ux] = closed_s
            expanded += 1
            xr = np.int64(ux // np.uint64(cols))
            xc = np.int64(ux % np.uint64(cols))
            if exact:  # the counts of g[x], packed (see Notes)
                sx, dx = unpack_counts(gbits[ux])
                gx = octile_value(sx, dx)
            else:
                gx = g[ux]
            if exact_f and not exact:  # unit steps: g is a whole number of moves
                sx = np.int64(gx)
            if exact_f:  # h(x) from its counts, as heuristic() builds it
                shx, dhx = heuristic_counts(h_kind, xr, xc, gr, gc)
                hx = octile_value(shx, dhx)
            else:
                hx = heuristic(h_kind, xr, xc, gr, gc)
            if trace_on:
                px = parent_of(pmove, np.int64(x), cols)
                hpx = 0.0
                if px >= 0:
                    hpx = heuristic(h_kind, px // cols, px % cols, gr, gc)
                _record(tr, ntr, EV_POP_T, np.int64(x), np.int64(px),
                        gx, hx, hpx, vcell[x], f)
                ntr += 1
            if goal_test == 1 and x == goal:
                status = FOUND
                if trace_on:
                    px = parent_of(pmove, np.int64(x), cols)
                    _record(tr, ntr, EV_GOAL_T, np.int64(x), np.int64(px),
                            gx, hx, 0.0, vcell[x], f)
                    if px >= 0:
                        tr[ntr, 5] = heuristic(h_kind, px // cols, px % cols, gr, gc)
                    ntr += 1
                break

            # Modified A*: the optimal child P and this expansion's penalty V (§4.5).
            v = 0.0
            p_child = -1
            if child_rule != 0:
                v, p_child = _optimal_child(
                    blocked, rows, cols, xr, xc, gr, gc, gx, hx, dr_tab, dc_tab, cost_kind,
                    h_kind, corner, priority_unit, g_coef, weight, hp_coef, child_rule,
                    v_unit, mark, closed_s, exact, exact_f, gi, wi, pi, sx, dx, shx, dhx,
                    inv_q)

            # The moves x may make, as bits k of DR8 / DC8 order, from its 3 x 3 block
            # (cells off the grid count as obstacles) through the corner rule's table.
            cl = np.int64(0)
            if xr > 0 and xr < rows - 1 and xc > 0 and xc < cols - 1:
                up = ux - np.uint64(cols)
                dn = ux + np.uint64(cols)
                ob = (np.int64(bu[up - U1]) | (np.int64(bu[up]) << 1)
                      | (np.int64(bu[up + U1]) << 2) | (np.int64(bu[ux - U1]) << 3)
                      | (np.int64(bu[ux + U1]) << 4) | (np.int64(bu[dn - U1]) << 5)
                      | (np.int64(bu[dn]) << 6) | (np.int64(bu[dn + U1]) << 7))
                if monotone:  # the closed neighbours (skipped: see below)
                    cl = ((np.int64(mark[up - U1] == closed_s))
                           | (np.int64(mark[up] == closed_s) << 1)
                           | (np.int64(mark[up + U1] == closed_s) << 2)
                           | (np.int64(mark[ux - U1] == closed_s) << 3)
                           | (np.int64(mark[ux + U1] == closed_s) << 4)
                           | (np.int64(mark[dn - U1] == closed_s) << 5)
                           | (np.int64(mark[dn] == closed_s) << 6)
                           | (np.int64(mark[dn + U1] == closed_s) << 7))
            else:
                ob = np.int64(0)
                for k in range(8):
                    yr = xr + DR8[k]
                    yc = xc + DC8[k]
                    if yr < 0 or yr >= rows or yc < 0 or yc >= cols or blocked[yr * cols + yc]:
                        ob |= np.int64(1) << k
            moves = np.int64(MOVES[np.uint64(corner), np.uint64(ob)]) & conn_bits & ~cl
            while moves != 0:
                k = trailing_zeros(moves)
                moves &= moves - 1
                dr = DR8[np.uint64(k)]
                dc = DC8[np.uint64(k)]
                yr = xr + dr
                yc = xc + dc
                y = yr * cols + yc
                uy = np.uint64(y)  # indexes unsigned: no negative-index fix-up
                my = mark[uy]
                # With h consistent and f = g + h exact (monotone), a closed cell's g is
                # already the least: skip it before its g (7 % on pyastar2d's rule at
                # 256 x 256, 13 % under MOVINGAI at 64 x 64, A/B).
                if monotone and my == closed_s:
                    continue
                dd = np.int64(0)  # diagonal moves this step adds (exact only)
                if exact:
                    dd = np.int64(1) if (dr != 0 and dc != 0) else np.int64(0)
                    gy = octile_value(sx + 1 - dd, dx + dd)
                else:
                    gy = gx + (1.0 if priority_unit else step_cost(cost_kind, dr, dc))
                sy = 1 if my == open_s else (2 if my == closed_s else 0)
                if sy != 0 and cmp_g:  # the common rejection, decided before computing h
                    if exact:
                        sold, dold = unpack_counts(gbits[uy])
                        gold = octile_value(sold, dold)
                    else:
                        gold = g[uy]
                    if not gy < gold:
                        continue
                if monotone:  # past the rejection every monotone neighbour is written
                    pmove[uy] = k  # (none is closed, and g decides): k dies here
                if exact_f:  # f from the counts of g, h and h(parent)
                    shy, dhy = heuristic_counts(h_kind, yr, yc, gr, gc)
                    hy = octile_value(shy, dhy)
                    base = priority_from_counts(gi, wi, pi, sx + 1 - dd, dx + dd, shy, dhy,
                                                shx, dhx, inv_q)
                else:
                    hy = heuristic(h_kind, yr, yc, gr, gc)
                    base = g_coef * gy + weight * (hy + hp_coef * hx)
                if sy == 0:
                    vy = v if y != p_child else 0.0
                    fy = base + vy
                    kind = EV_PUSH
                    generated += 1
                else:
                    vy = v if (v_on_update and y != p_child) else 0.0
                    fy = base + vy
                    if cmp_g:
                        better = True  # gy < g[y]: tested above
                    else:
                        better = fy < fval[uy]
                    if not better:
                        continue
                    if sy == 2:
                        if not reopen:
                            continue
                        reopened += 1
                        kind = EV_REOPEN
                    else:
                        kind = EV_UPDATE
                if exact:
                    gbits[uy] = pack_counts(sx + 1 - dd, dx + dd)
                else:
                    g[uy] = gy
                if not monotone:  # (monotone: pmove set above, fval never read)
                    pmove[uy] = k
                    fval[uy] = fy
                mark[uy] = open_s
                if trace_on:
                    vcell[uy] = vy
                    _record(tr, ntr, kind, np.int64(y), np.int64(x), gy, hy, hx, vy, fy)
                    ntr += 1
                if bucket:  # as _bucket_push; f and h are integers here (bucket_ok)
                    lv = np.uint64(np.int64(fy) % RING)
                    b = np.int64(hy) if by_h else 0
                    us = np.uint64(size)
                    hc[us] = y
                    hs[us] = -1
                    i = lv * np.uint64(nh) + np.uint64(b)  # (lv is unsigned)
                    if tie_break == 1:  # LIFO: a stack
                        hs[us] = bhead[i]
                        bhead[i] = size
                    elif btail[i] < 0:
                        bhead[i] = size
                        btail[i] = size
                    else:
                        hs[np.uint64(btail[i])] = size
                        btail[i] = size
                    bcount[lv] += 1
                    bmin[lv] = min(bmin[lv], b)
                    in_queue += 1
                elif layered:
                    if free >= 0:  # a popped entry's slot, else a new one
                        ne = free
                        free = hs[np.uint64(ne)]
                    else:
                        ne = size
                        size += 1
                    une = np.uint64(ne)
                    tie = tie_key(tie_break, gy, hy)
                    hf[une] = fy
                    ht[une] = tie
                    hc[une] = y
                    if fy == f:  # into the layer, at the front, among its siblings in order
                        prev = -1
                        cur = lhead
                        j = 0
                        while j < ng and ht[np.uint64(cur)] <= tie:
                            prev = cur
                            cur = hs[np.uint64(cur)]
                            j += 1
                        hs[une] = cur
                        if prev < 0:
                            lhead = ne
                        else:
                            hs[np.uint64(prev)] = ne
                        ng += 1
                    else:  # into the ring, at the end of its bucket (push order)
                        b = np.uint64(np.int64(fy * LAYER_SCALE) & (LAYER_RING - 1))
                        hs[une] = -1
                        if bhead[b] < 0:
                            bhead[b] = ne
                        else:
                            hs[np.uint64(btail[b])] = ne
                        btail[b] = ne
                    in_queue += 1
                else:
                    key = push_entry(hf, ht, hs, hc, size, fy, gy, hy, seq, tie_break, y)
                    if not by_f:
                        live[uy] = key
                if not layered:  # (the layered queue counts its slots above)
                    size += 1
                seq += 1
                pushes += 1
                if goal_test == 0 and y == goal:
                    status = FOUND
                    if trace_on:
                        _record(tr, ntr, EV_GOAL_T, np.int64(y), np.int64(x),
                                gy, hy, hx, vy, fy)
                        ntr += 1
                    break

        if more:
            hf, ht, hs, hc, tr = make_room(hf, ht, hs, hc, tr, size, ntr, nnb, trace_on)
    # The path as search() returns it, (row, col) per cell: converting flat ids in
    # Python afterwards took 6.5 us of a 20 x 20 search call (numpy's divmod).
    path = np.empty((0, 2), dtype=np.int64)
    cost = 0.0
    length = 0.0
    if status == FOUND:
        # With compare on g the parents form a tree (g strictly drops along every
        # pointer); with compare on f a cycle is possible and reported.
        status, count, cost, length = walk_back(pmove, start, goal, n, cols, cost_kind)
        if status == FOUND:
            path = np.empty((count, 2), dtype=np.int64)
            cur = goal
            for i in range(count - 1, 0, -1):
                path[i, 0] = cur // cols
                path[i, 1] = cur % cols
                cur = parent_of(pmove, cur, cols)
            path[0, 0] = start // cols  # (the start's move is NO_MOVE: no step from it)
            path[0, 1] = start % cols
    return (
        status,
        path,
        cost,
        length,
        expanded,
        generated,
        pushes,
        reopened,
        tr[:ntr].copy(),
        hf,
        ht,
        hs,
        hc,
    )


@njit(parallel=True, **JIT)
def batch_search(search_fn, flat, offsets, rows, cols, grid_of, starts, goals, args,
                 workers, out_i, out_f):
    """Run queries ``q`` on grid ``grid_of[q]`` (flat, at ``offsets``) in parallel.

    ``workers`` ``prange`` iterations (one per thread) each take the next query not yet
    taken, from a counter shared by all and advanced atomically (:func:`fetch_add`), until
    none is left; each runs its queries one after another in one workspace of its own for
    the largest grid, re-stamped per query instead of cleared (per-query allocation made
    two threads no faster than one in a measured run: the allocator's shared counters).
    Writes (status, moves, expanded, generated, pushes, reopened) to ``out_i`` and (cost,
    length) to ``out_f``, by query, so the result does not depend on which worker ran
    what. ``args`` are best_first's arguments after ``goal``, without ``trace_on``.

    ``search_fn`` is :func:`best_first` itself or, as :func:`astar_study.batch.search_many`
    passes it, its first-class function (:func:`astar_study.batch.search_function`),
    called through its address. On a cold start every jitted level re-optimises the
    search loop it links; called through an address, the loop is not linked, and this
    function's first compile took 2.0-2.2 instead of 6.0-6.2 s (AMD EPYC VM). Through
    an address an exception inside the call is printed, ignored and returned as zeros,
    so a call that returns an empty heap (a MemoryError while growing it or the path:
    the only exception the search can raise) marks its query ``OUT_OF_MEMORY`` and
    stops every worker; queries not run keep ``OUT_OF_MEMORY`` too, and the caller raises.

    Queries are taken one at a time, not in fixed shares, because Numba schedules
    ``prange`` statically (thread k of t runs the k-th contiguous t-th of the iterations;
    seen with ``numba.get_thread_id``, OpenMP layer, ``set_parallel_chunksize`` or not),
    and queries differ in cost: contiguous shares gave the second thread most of a Moving
    AI scenario file (sorted by length), 1.13-1.15x on 2 threads on 8room, Berlin and
    random512. Strided shares (k, k + t, ...) balanced those (1.82-1.88x), but not a
    batch whose costs depend on the position: 16 512 x 512 maps alternating with 16 of
    64 x 64 ran 1.02x faster on 2 threads than on 1 (every large map on one thread), and
    1.60x with the counter (in-process A/B, 5 paired rounds).

    The worker's loop is written in the ``prange`` body: a function between the two cost
    1.0 s more of a cold start (compile events: 18.4 s in all against 19.4 s).
    """
    nq = starts.shape[0]
    (conn, cost_kind, h_kind, corner, goal_test, tie, unit, g_coef, w, hp, child,
     v_scale, v_upd, cmp_f, reopen) = args
    with_live = not stale_by_f(g_coef, hp, child)
    n = np.int64(0)  # typed, not a literal 0 (see NO_TRACE)
    span = np.int64(0)  # largest rows + cols, for the bucket arrays
    for q in range(nq):  # any worker may take any query
        n = max(n, rows[grid_of[q]] * cols[grid_of[q]])
        span = max(span, rows[grid_of[q]] + cols[grid_of[q]])
        out_i[q, 0] = OUT_OF_MEMORY  # until the query is run
    # queries taken so far, shared (fetch_add); np.empty and a store, not np.zeros (its
    # overload compiles np.empty and a zero fill once more: 0.15 s of a cold start)
    taken = np.empty(1, dtype=np.int64)
    taken[0] = 0
    for c in prange(workers):
        (g, fval, _, mark, vcell, live, hf, ht, hs, hc, bhead, btail, bcount, bmin,
         pmove) = workspace_arrays(n, span, with_live, NO_TRACE)
        stamp = np.int64(0)
        q = fetch_add(taken, 1)
        while q < nq:
            gi = grid_of[q]
            nr = rows[gi]
            nc = cols[gi]
            res = search_fn(
                flat[offsets[gi]: offsets[gi] + nr * nc], nr, nc, starts[q], goals[q],
                conn, cost_kind, h_kind, corner, goal_test, tie, unit, g_coef, w, hp,
                child, v_scale, v_upd, cmp_f, reopen, NO_TRACE, g, fval, pmove, mark,
                stamp, vcell, live, hf, ht, hs, hc, bhead, btail, bcount, bmin,
            )
            if res[9].shape[0] == 0:  # the call raised (see above): no heap is empty
                fetch_add(taken, nq)  # no worker takes another query
                break
            hf, ht, hs, hc = res[9], res[10], res[11], res[12]
            stamp = restamp(mark, stamp)
            out_i[q, 1] = res[1].shape[0] - 1 if res[0] == FOUND else -1
            out_i[q, 2] = res[4]
            out_i[q, 3] = res[5]
            out_i[q, 4] = res[6]
            out_i[q, 5] = res[7]
            out_f[q, 0] = res[2]
            out_f[q, 1] = res[3]
            out_i[q, 0] = res[0]
            q = fetch_add(taken, 1)


@njit(**JIT)
def repeat_search(blocked, rows, cols, start, goal, args, times, g, fval, pmove, mark,
                  base, vcell, live, hf, ht, hs, hc, bhead, btail, bcount, bmin):
    """Run one query ``times`` times in the caller's workspace (stamp base ``base``), as
    :func:`astar_study.search` runs it: a workspace already touched, so no timed query
    pays the page faults of fresh memory. Returns (the last expansion count, the stamp
    base of the next query, hf, ht, hs, hc)."""
    (conn, cost_kind, h_kind, corner, goal_test, tie, unit, g_coef, w, hp, child,
     v_scale, v_upd, cmp_f, reopen) = args
    last = 0
    stamp = base
    for _ in range(times):
        res = best_first(
            blocked, rows, cols, start, goal, conn, cost_kind, h_kind, corner, goal_test,
            tie, unit, g_coef, w, hp, child, v_scale, v_upd, cmp_f, reopen, NO_TRACE,
            g, fval, pmove, mark, stamp, vcell, live, hf, ht, hs, hc, bhead, btail,
            bcount, bmin,
        )
        hf, ht, hs, hc = res[9], res[10], res[11], res[12]
        stamp = restamp(mark, stamp)
        last = res[4]
    return last, stamp, hf, ht, hs, hc
