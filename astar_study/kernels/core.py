"""The best-first core: one search loop for every algorithm of the best-first family.

The algorithms differ only in how a child's priority is computed::

    f(Y) = g_coef * g(Y) + weight * (h(Y) + hp_coef * h(X)) + V

where X is the cell being expanded (Y's parent for this entry) and V the penalty of the
modified A* (thesis §4.4). Each algorithm's coefficients, and the heuristic and tie rule
it forces, are its row of :data:`astar_study.algorithms.TABLE`; a search gets them in its
:class:`Rule`.

State travels as named tuples: :class:`Query` (the grid and the endpoints), :class:`Rule`,
the workspace's :class:`~astar_study.kernels.state.Cells` and
:class:`~astar_study.kernels.queues.OpenList` in, :class:`Result` out. Across the boundary
with Python they are plain tuples in the named tuples' field order, and
:func:`best_first` names them on entry: Numba's dispatcher types a named tuple argument
through Python code (its class and field names) on every call, and boxes a named tuple
result by calling its class, both slow next to a small search.

The open list is a bucket queue where every priority is an integer that never drops
(:func:`bucket_ok`), else a layered queue where f = g + h is exact and consistent and
ties go to the larger g (:func:`layered_ok`), else a binary heap of parallel arrays with
lazy deletion; all three pop in the same (f, tie key, sequence) order. In the heap, an
improved entry is pushed anew, and a popped entry that is not its cell's latest, or whose
cell is closed, is stale and skipped. Which entry is the latest: where every improvement
strictly lowers f (g_coef > 0, no h(parent) term, no V; reopenings included), the one
whose f is the cell's current f; otherwise (greedy, improved and modified A*) a cell's f
can come back to an older entry's value (an f-test would then pop that entry in the
latest one's place, out of tie order), so the latest entry's sequence key is kept
(``live[cell]``), and only there: keeping it costs a store per push and a load per pop.

Octile costs are kept as move counts (unit and diagonal moves), and every g, h and, where
:func:`counts_priority` allows (whole coefficients, or a weight with a power-of-two
denominator), f is the one float :func:`octile_value` of its counts, so that rounding
never decides a comparison of equal costs.

On a costmap (:class:`Costs`) a move costs its step cost times a cell cost
(:func:`~astar_study.kernels.moves.move_cost`), g is a float sum of those, and every h is
scaled by the smallest cell cost of the map, so that a heuristic admissible (consistent)
for unit cell costs stays so. Sums of arbitrary floats are not counts, so a costed search
has its own open lists (:mod:`~astar_study.kernels.queues`): the bucket queue where
every cell cost is a whole number and :func:`bucket_ok`'s rule holds (f, g and h are
then integers: :func:`~astar_study.kernels.queues.costed_ring`), else the band queue
where f has no h(parent) term or V (:func:`~astar_study.kernels.queues.band_scale`),
else the heap; the band queue and the heap tell stale entries by their ``live`` keys
(an improvement smaller than an ulp of f would leave f unchanged). BFS's priority
counts moves whatever the costs; only its reported cost is the costmap's. A search
without a costmap passes None, a type of its own: its specialisation holds no costmap
code, as every piece of it sits under a test of ``costs is not None``, which Numba
decides on the argument's type before it types the code (dead-branch pruning), so that
it neither compiles nor runs.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit

from ..conventions import GoalTest, StepCost, TieBreak
from .costmaps import cost_cells
from .jit import (
    EV_GOAL_T,
    EV_POP_T,
    EV_PUSH,
    EV_PUSH_T,
    EV_REOPEN,
    EV_UPDATE,
    FOUND,
    INNER,
    JIT,
    NO_CELL,
    NO_ROOM,
    NO_ROW,
    NOT_FOUND,
    TRACE_COLUMNS,
    U1,
    ChildRule,
    constants_of,
    cost_constants_of,
    pointer,
    pointer_as,
    trailing_zeros,
)
from .moves import (
    CONN4_BITS,
    DC4,
    DC8,
    DR4,
    DR8,
    MOVES,
    SQRT2,
    corner_ok,
    count_scale,
    counts_priority,
    heuristic,
    heuristic_counts,
    move_cost,
    octile_value,
    pack_counts,
    priority_from_counts,
    step_cost,
    unpack_counts,
)
from .paths import NO_MOVE, _record, parent_of, read_path
from .queues import (
    BANDS,
    LAYER_SCRATCH,
    RING,
    OpenList,
    Queue,
    _heap_pop,
    _heap_push,
    _next_layer,
    band_pop,
    band_push,
    band_scale,
    band_start,
    bucket_arrays,
    bucket_cell,
    bucket_mark,
    bucket_ok,
    bucket_pop,
    bucket_pop_bits,
    bucket_push,
    bucket_start,
    costed_ring,
    layer_pop,
    layer_push,
    layer_start,
    layered_ok,
    make_room,
    open_list_at,
    pointers,
    stale_by_f,
    tie_key,
)
from .state import Cells, cells_at

#: The optimal-child codes as plain ints (:class:`~astar_study.kernels.jit.ChildRule`).
CHILD_NONE, CHILD_MIN_H, CHILD_MIN_F, CHILD_MIN_H_ANY = (int(c) for c in ChildRule)


class Query(NamedTuple):
    """One query: the grid and its endpoints."""

    blocked: np.ndarray  # bool, shape (rows * cols,): C-order obstacle map, True = blocked
    rows: int
    cols: int
    start: int  # flat cell ids, row * cols + col, free and in the grid
    goal: int


class Costs(NamedTuple):
    """A query's costmap (:func:`best_first`'s ``costs``; None for none)."""

    cells: np.ndarray  # shape (rows * cols,): cell costs, > 0 and finite on the free
    #                    cells (empty where not ``on``); float64, or uint16 where
    #                    ``whole`` (:func:`~astar_study.kernels.costmaps.scan_costs`)
    h_scale: float  # the smallest cost of a free cell, h's factor (1.0 where not on)
    mean: bool  # a move pays the mean of its two cells (CostRule.MEAN), else the entered
    on: bool  # the grid has a costmap (a batch's grid without one: False)
    largest: float  # the largest cost of a free cell (1.0 where not on)
    whole: bool  # every free cell's cost a whole number below 2**16 (the costed bucket
    #              queue's condition, with costed_ring's bound)


class Rule(NamedTuple):
    """How one search runs: the codes of its conventions (as the algorithm runs them,
    :func:`astar_study.search.kernel_conventions`) and its algorithm's coefficients and
    options (:func:`astar_study.search.algorithm_codes`)."""

    connectivity: int  # 4 or 8
    step_cost: int  # a StepCost code
    heuristic: int  # a Heuristic code
    corner_cutting: int  # a CornerRule code
    goal_test: int  # a GoalTest code
    tie_break: int  # a TieBreak code
    priority_unit: bool  # unit steps in the priority whatever step_cost says (BFS)
    g_coef: float  # the priority formula's coefficients (module docstring)
    weight: float
    hp_coef: float
    child_rule: int  # a ChildRule code
    v_scale: float  # factor on the penalty V
    v_on_update: bool  # V also on improved entries
    compare_f: bool  # improve an entry on a smaller f, not a smaller g
    reopen: bool  # move an improved closed cell back to the open list


#: The positions of Rule's fields that a search may pass as compile-time constants
#: (best_first's ``codes``): all of them, the coefficients too, so that A*'s g + h has
#: no multiplication left in a specialised loop.
CODE_FIELDS = tuple(range(len(Rule._fields)))


class Result(NamedTuple):
    """What :func:`best_first` returns (as a plain tuple in this order)."""

    status: int  # FOUND, NOT_FOUND, PARENT_CYCLE, or NO_ROOM (batch.search_in_room)
    path: np.ndarray  # int64, shape (k, 2): (row, col) cells, start first; (0, 2) if none
    cost: float  # sum of move costs (step costs, times cell costs on a costmap), from the path
    length: float  # Euclidean length of the path
    expanded: int  # expansions (closings, re-expansions included)
    generated: int  # distinct cells ever put in the open list
    pushes: int  # all insertions
    reopened: int  # closed cells moved back to the open list
    trace: np.ndarray | None  # float64, shape (events, 8), when tracing; else None
    heap: tuple | None  # (hf, ht, hs, hc): the heap's new arrays where a traced search
    #                     grew them, else None (the workspace's are still the heap)


class Priority(NamedTuple):
    """What a child's g and f need, fixed for one search (:func:`_priority`)."""

    exact: bool  # octile steps in g: g is kept as packed move counts (Notes)
    exact_f: bool  # f from move counts (counts_priority): f = octile_value(...) / q
    gi: int  # q g_coef, q w and hp_coef as whole numbers (exact_f only; count_scale)
    wi: int
    pi: int
    inv_q: float  # 1 / q, exact: q is a power of two
    g_coef: float  # the coefficients, for f in floats
    weight: float
    hp_coef: float
    unit: bool  # unit steps in the priority (Rule.priority_unit)
    step_cost: int
    heuristic: int
    gr: int  # the goal's row and column
    gc: int
    h_scale: float  # the factor on h: the smallest cell cost where costed, else 1.0


class Node(NamedTuple):
    """The cell being expanded, X: its row and column, g and h, and their move counts
    where the priority is built from counts (else 0)."""

    r: int
    c: int
    g: float
    h: float
    sg: int  # unit and diagonal moves of g (exact, or exact_f under unit steps: sg only)
    dg: int
    sh: int  # unit and diagonal moves of h (exact_f only)
    dh: int


@njit(inline="always")
def _priority(rule, goal, cols, costed, h_scale):
    """The search's :class:`Priority` (``costed``: moves cost their cells' costs; h is
    times ``h_scale``)."""
    exact = rule.step_cost == StepCost.OCTILE and not rule.priority_unit and not costed
    exact_f = counts_priority(rule.step_cost, rule.priority_unit, rule.heuristic,
                              rule.g_coef, rule.weight, rule.hp_coef) and not costed
    q = count_scale(rule.g_coef, rule.weight, rule.hp_coef) if exact_f else np.int64(1)
    gi = np.int64(rule.g_coef * q) if exact_f else np.int64(0)  # whole when exact_f
    wi = np.int64(rule.weight * q) if exact_f else np.int64(0)
    pi = np.int64(rule.hp_coef) if exact_f else np.int64(0)
    return Priority(exact, exact_f, gi, wi, pi, 1.0 / q, rule.g_coef, rule.weight,
                    rule.hp_coef, rule.priority_unit, rule.step_cost, rule.heuristic,
                    goal // cols, goal % cols, h_scale)


@njit(inline="always")
def queue_of(rule):
    """The open list the search uses (:class:`~astar_study.kernels.queues.Queue`)."""
    if bucket_ok(rule.connectivity, rule.step_cost, rule.heuristic, rule.priority_unit,
                 rule.g_coef, rule.weight, rule.hp_coef, rule.child_rule):
        return Queue.BUCKET
    if layered_ok(rule.connectivity, rule.step_cost, rule.heuristic, rule.priority_unit,
                  rule.g_coef, rule.weight, rule.hp_coef, rule.child_rule, rule.tie_break):
        return Queue.LAYERED
    return Queue.HEAP


# The helpers below are inlined into the search loop; the arrays they read come as
# pointers (jit.pointer says why).


@njit(inline="always")
def _g_of(pri, g, gbits, u):
    """g of cell ``u`` (unsigned), from its packed counts (``gbits``, the same words as
    ``g``) where ``pri.exact`` (best_first's Notes)."""
    if pri.exact:
        straight, diagonal = unpack_counts(gbits[u])
        return octile_value(straight, diagonal)
    return g[u]


@njit(inline="always")
def _node(pri, g, gbits, ux, cols):
    """The :class:`Node` of cell ``ux`` (unsigned), about to be expanded (h times
    ``pri.h_scale``: 1.0 but on a costmap, where h is a float formula)."""
    r = np.int64(ux // np.uint64(cols))
    c = np.int64(ux % np.uint64(cols))
    sg = np.int64(0)
    dg = np.int64(0)
    if pri.exact:  # the counts of g, packed (see best_first's Notes)
        sg, dg = unpack_counts(gbits[ux])
        gx = octile_value(sg, dg)
    else:
        gx = g[ux]
        if pri.exact_f:  # unit steps: g is a whole number of moves
            sg = np.int64(gx)
    sh = np.int64(0)
    dh = np.int64(0)
    if pri.exact_f:  # h from its counts, as heuristic() builds it
        sh, dh = heuristic_counts(pri.heuristic, r, c, pri.gr, pri.gc)
        hx = octile_value(sh, dh)
    else:
        hx = heuristic(pri.heuristic, r, c, pri.gr, pri.gc) * pri.h_scale
    return Node(r, c, gx, hx, sg, dg, sh, dh)


@njit(inline="always")
def _child_g(pri, x, dr, dc, cost_rule, cp, ux, uy):
    """g of X's neighbour Y = (x.r + dr, x.c + dc) through X, and the diagonal moves
    that step adds to the counts (exact only, else 0); on a costmap the move costs its
    cells' costs too: ``cost_rule`` is None without one, else (whether moves pay cell
    costs, the mean rule), and ``cp`` the pointer of its cells (``ux``, ``uy``: X's and
    Y's cells, unsigned). Not the :class:`Costs` itself: an inlined helper given a named
    tuple that holds an array counts a reference to it, an atomic add and subtract per
    move."""
    if pri.exact:
        dd = np.int64(1) if (dr != 0 and dc != 0) else np.int64(0)
        return octile_value(x.sg + 1 - dd, x.dg + dd), dd
    if cost_rule is not None:  # (decided when it compiles: the module docstring)
        on, mean = cost_rule
        if on and not pri.unit:
            # The step without a branch on the move: 1, or 1 + (sqrt 2 - 1) = sqrt 2
            # (both exact) on a diagonal under octile steps (dr & dc & 1: both nonzero).
            # A branch there is a coin flip for the predictor, once per neighbour.
            diagonal = float(dr & dc & 1) if pri.step_cost == StepCost.OCTILE else 0.0
            step = 1.0 + diagonal * (SQRT2 - 1.0)
            return x.g + move_cost(step, float(cp[ux]), float(cp[uy]), mean), np.int64(0)
    step = 1.0 if pri.unit else step_cost(pri.step_cost, dr, dc)
    return x.g + step, np.int64(0)


@njit(inline="always")
def _child_f(pri, x, yr, yc, gy, dd):
    """(h, f before V) of X's neighbour (yr, yc) reached with g ``gy`` (``dd``: from
    :func:`_child_g`): from the counts of g, h and h(X) where ``pri.exact_f``, else the
    formula of the module docstring in floats, with h times ``pri.h_scale``."""
    if pri.exact_f:
        sh, dh = heuristic_counts(pri.heuristic, yr, yc, pri.gr, pri.gc)
        f = priority_from_counts(pri.gi, pri.wi, pri.pi, x.sg + 1 - dd, x.dg + dd, sh, dh,
                                 x.sh, x.dh, pri.inv_q)
        return octile_value(sh, dh), f
    hy = heuristic(pri.heuristic, yr, yc, pri.gr, pri.gc) * pri.h_scale
    return hy, pri.g_coef * gy + pri.weight * (hy + pri.hp_coef * x.h)


@njit(inline="always")
def _moves(bu, mark, closed_s, rows, cols, ux, x, corner, conn_bits, skip_closed):
    """The moves X (cell ``ux``, unsigned) may make, as bits k of DR8 / DC8 order: from
    its 3 x 3 block of obstacles (``bu``, the grid as bytes; cells off the grid count as
    obstacles) through the corner rule's table, and, where ``skip_closed``, without its
    closed neighbours (read for interior cells only; the loop skips the others itself)."""
    cl = np.int64(0)
    if x.r > 0 and x.r < rows - 1 and x.c > 0 and x.c < cols - 1:
        up = ux - np.uint64(cols)
        dn = ux + np.uint64(cols)
        ob = (np.int64(bu[up - U1]) | (np.int64(bu[up]) << 1)
              | (np.int64(bu[up + U1]) << 2) | (np.int64(bu[ux - U1]) << 3)
              | (np.int64(bu[ux + U1]) << 4) | (np.int64(bu[dn - U1]) << 5)
              | (np.int64(bu[dn]) << 6) | (np.int64(bu[dn + U1]) << 7))
        if skip_closed:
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
            yr = x.r + DR8[k]
            yc = x.c + DC8[k]
            if yr < 0 or yr >= rows or yc < 0 or yc >= cols or bu[yr * cols + yc]:
                ob |= np.int64(1) << k
    return np.int64(MOVES[np.uint64(corner), np.uint64(ob)]) & conn_bits & ~cl


@njit(**INNER)
def _optimal_child(q, rule, pri, x, mark, closed_s, v_unit, cost_rule, cp):
    """The modified A*'s optimal child P of X and the expansion's penalty V (thesis
    §4.5): (V, P's cell, -1 if none). A min_f child's f is the loop's
    (:func:`_child_g`, :func:`_child_f`, with the search's ``cost_rule`` and ``cp``).
    A call, not part of the search loop: it runs only for modified_astar, and out of the
    loop it compiles faster."""
    v = v_unit * x.h
    p_child = -1
    best = np.inf
    usable = False
    eight = rule.connectivity == 8
    for k in range(8 if eight else 4):
        dr = DR8[k] if eight else DR4[k]
        dc = DC8[k] if eight else DC4[k]
        yr = x.r + dr
        yc = x.c + dc
        if yr < 0 or yr >= q.rows or yc < 0 or yc >= q.cols:
            continue
        y = yr * q.cols + yc
        ok = (
            not q.blocked[y]
            and mark[y] != closed_s
            and corner_ok(q.blocked, q.cols, x.r, x.c, dr, dc, rule.corner_cutting)
        )
        if rule.child_rule != ChildRule.MIN_H_ANY and not ok:
            continue
        if rule.child_rule == ChildRule.MIN_F:
            gy, dd = _child_g(pri, x, dr, dc, cost_rule, cp, np.uint64(x.r * q.cols + x.c),
                              np.uint64(y))
            _, val = _child_f(pri, x, yr, yc, gy, dd)
        else:  # (unscaled: a factor h_scale > 0 keeps the order)
            val = heuristic(rule.heuristic, yr, yc, pri.gr, pri.gc)
        if val < best:  # strict: the first in neighbour order wins ties
            best = val
            p_child = y
            usable = ok
    if rule.child_rule == ChildRule.MIN_H_ANY and not usable:
        # "if it finds an obstacle then it will try to expand the other cells with
        # previous priority" (thesis §4.4): no penalty this expansion.
        v = 0.0
    return v, p_child


@njit(**INNER)
def _record_expanded(tr, ntr, kind, cell, x, pmove, pri, cols, v, f):
    """Trace row ``ntr``: event ``kind`` (pop, or goal on expansion) of ``cell``, X, its
    parent's h times ``pri.h_scale``; returns the rows written, ``ntr + 1``. A call, not
    inlined: it runs only when tracing."""
    px = parent_of(pmove, cell, cols)
    hp = 0.0
    if px >= 0:
        hp = heuristic(pri.heuristic, px // cols, px % cols, pri.gr, pri.gc) * pri.h_scale
    _record(tr, ntr, kind, cell, px, x.g, x.h, hp, v, f)
    return ntr + 1


@njit(inline="always")
def _queue_of_args(bucket, layered):
    """The :class:`~astar_study.kernels.queues.Queue` best_first's ``bucket`` and
    ``layered`` choose (the heap where both are None)."""
    if bucket is not None:  # (decided when it compiles: see best_first's heap)
        return Queue.BUCKET
    if layered is not None:
        return Queue.LAYERED
    return Queue.HEAP


@njit(inline="always")
def _open_start(q, rule, pri, cells, ol, heap, bucket, layered, open_s, tr, trace, keyed):
    """Put the start in the open list (g = 0, no parent, h(parent) = 0: thesis §4.3),
    ``ol`` the open list's pointers (queues.pointers) of the queue best_first's
    ``heap``, ``bucket`` and ``layered`` choose (under ``heap``, the heap's one entry: a
    costed search's own open list starts from it, :func:`_costed_start`), and trace its
    push (and its goal event if it is the goal) in ``tr``; h is times ``pri.h_scale``,
    and ``keyed`` searches keep ``live`` keys. Returns (h(start), f(start), the queue's
    first level or ring position, trace rows written)."""
    start = q.start
    sr = start // q.cols
    sc = start % q.cols
    h0 = heuristic(rule.heuristic, sr, sc, pri.gr, pri.gc) * pri.h_scale
    f0 = rule.weight * h0
    if pri.exact_f:
        sh, dh = heuristic_counts(rule.heuristic, sr, sc, pri.gr, pri.gc)
        zero = np.int64(0)
        f0 = priority_from_counts(pri.gi, pri.wi, pri.pi, zero, zero, sh, dh, zero, zero,
                                  pri.inv_q)
    cells.g[start] = 0.0  # also the packed counts (0, 0) of octile costs: 64 zero bits
    cells.pmove[start] = NO_MOVE
    cells.fval[start] = f0
    cells.mark[start] = open_s
    if trace is not None and trace:
        cells.vcell[start] = 0.0
    if keyed:
        cells.live[start] = 0  # else live may be a 1-cell stand-in (workspace_arrays)
    tie = rule.tie_break
    level = np.int64(0)
    if heap is not None:  # the heap's one entry (what _heap_push writes into an empty heap)
        ol.hf[0] = f0
        ol.ht[0] = h0 if tie == TieBreak.SMALLER_H else 0.0
        ol.hs[0] = 0
        ol.hc[0] = start
    if layered is not None:
        level = layer_start(ol, start, f0)
    if bucket is not None:
        level = np.int64(f0)
        by_h = tie == TieBreak.LARGER_G or tie == TieBreak.SMALLER_H
        bucket_start(ol, q.rows + q.cols + 1, start, level,
                     np.int64(h0) if by_h else np.int64(0), tie == TieBreak.LIFO,
                     np.int64(RING - 1))
    ntr = 0
    if trace is not None and trace:
        _record(tr, NO_ROW, EV_PUSH_T, np.int64(start), NO_CELL, 0.0, h0, 0.0, 0.0, f0)
        ntr = 1
        if start == q.goal:
            _record(tr, NO_ROW + 1, EV_GOAL_T, np.int64(start), NO_CELL, 0.0, h0, 0.0, 0.0,
                    f0)
            ntr = 2
    return h0, f0, level, ntr


@njit(inline="always")
def _cost_terms(costs, rule):
    """What the loop reads of a costmap ``costs`` (:class:`Costs`) but its cells
    (:func:`~astar_study.kernels.costmaps.cost_cells`): :func:`_child_g`'s
    ``cost_rule`` (whether moves pay cell costs, the mean rule: no array in it),
    whether moves cost their cells' costs in g (the costmap on, and not BFS's unit
    moves), and the factor on h (the smallest cell cost where they do, else 1.0)."""
    costed = costs.on and not rule.priority_unit
    return (costs.on, costs.mean), costed, costs.h_scale if costed else 1.0


@njit(inline="always")
def _stale(mark, fv, live, ux, closed_s, by_f, monotone, f, key):
    """Whether the entry just popped for cell ``ux`` (unsigned), at f ``f`` with live key
    ``key``, is stale: its cell closed since, or improved since, told by f where ``by_f``
    (``fv``: fval), else by the cell's latest key (``live``; all three pointers). In the
    bucket and layered queues (``monotone``) an open cell popped is never stale: f = g +
    h with h consistent, so its newer entries have a smaller f and popped first."""
    if mark[ux] == closed_s:
        return True
    if by_f:
        return not monotone and f != fv[ux]
    return key != live[ux]


@njit(inline="always")
def _event(rule, seen, y, p_child, v, fbase, cmp_g, fv, uy):
    """What the loop does with X's neighbour Y (cell ``y``, ``uy`` unsigned), ``seen`` 0
    (unseen), 1 (open) or 2 (closed) and not rejected on g: (EV_PUSH, EV_UPDATE,
    EV_REOPEN, or -1 for nothing: not improved on f where not ``cmp_g``, or closed and
    ``rule.reopen`` off; Y's V; Y's f). ``fbase`` is its f before V (:func:`_child_f`);
    V is ``v`` but on the optimal child ``p_child``, and on improved entries only where
    ``rule.v_on_update``; ``fv`` is the pointer of fval."""
    if seen == 0:
        vy = v if y != p_child else 0.0
        return EV_PUSH, vy, fbase + vy
    vy = v if (rule.v_on_update and y != p_child) else 0.0
    fy = fbase + vy
    if not cmp_g and not fy < fv[uy]:  # (cmp_g: gy < g[y], tested by the loop)
        return -1, vy, fy
    if seen == 2:
        return (EV_REOPEN if rule.reopen else -1), vy, fy
    return EV_UPDATE, vy, fy


@njit(inline="always")
def _room(olist, tr, size, ntr, room, trace_on):
    """:func:`~astar_study.kernels.queues.make_room` for the open list ``olist`` (an
    :class:`~astar_study.kernels.queues.OpenList` of arrays) of ``size`` entries and the
    trace ``tr`` of ``ntr`` rows: (``olist``, its heap replaced by larger arrays where it
    needed room, the trace, whether the heap was replaced). Outside the hot loop."""
    hf, ht, hs, hc, tr = make_room(olist.hf, olist.ht, olist.hs, olist.hc, tr, size, ntr,
                                   room, trace_on)
    grew = hf.shape[0] != olist.hf.shape[0]
    return (OpenList(hf, ht, hs, hc, olist.bhead, olist.btail, olist.bcount, olist.bmin), tr,
            grew)


class CostedQueue(NamedTuple):
    """A costed search's own open list, fixed for one search (:func:`_costed_open_list`):
    the costed bucket queue (:func:`~astar_study.kernels.queues.costed_ring`) or the band
    queue (:func:`~astar_study.kernels.queues.band_scale`)."""

    bucket: bool  # the costed bucket queue, else the band queue (or neither: the heap)
    levels: int  # the bucket queue's lists per level (rows + cols + 1: one per h)
    rmask: int  # its levels less one
    scale: float  # the band queue's bands per unit of f (0.0 for the bucket queue)
    h_scale: float  # the factor on h: a bucket queue's list is h / h_scale, a whole number
    by_h: bool  # lists by h (larger_g and smaller_h ties), else one list per level
    lifo: bool  # LIFO ties


@njit(inline="always")
def _costed_open_list(costs, rule, pri, olist, levels):
    """The open list of a search on a costmap (``costs``) whose rule is ``rule``: the
    costed bucket queue where the costs are whole numbers and :func:`bucket_ok`'s rule
    holds, else the band queue where f has no h(parent) term or V, else the heap (module
    docstring). Returns (its :class:`~astar_study.kernels.queues.Queue`, ``olist`` with
    its own lists where it has some, its bitmap of non-empty lists (bucket_arrays), its
    :class:`CostedQueue`)."""
    costed = costs.on and not pri.unit
    ring = np.int64(0)  # the costed bucket queue's levels, or 0
    scale = 0.0  # the band queue's bands per unit of f, or 0
    if costed and not costs.mean and queue_of(rule) == Queue.BUCKET:
        ring = costed_ring(costs.whole, costs.largest, pri.h_scale, levels)
    if costed and ring == 0 and rule.hp_coef == 0.0 and rule.child_rule == CHILD_NONE:
        g_step = rule.g_coef * (SQRT2 if rule.step_cost == StepCost.OCTILE else 1.0)
        scale = band_scale(costs.largest, g_step, 2.0 * rule.weight * pri.h_scale)
    bh, bt, bc, bm, bits = (bucket_arrays(ring, levels) if ring > 0 else
                            bucket_arrays(BANDS if scale > 0.0 else 0, 1))
    queue = Queue.HEAP
    if ring > 0:
        queue = Queue.BUCKET
    elif scale > 0.0:
        queue = Queue.BANDS
    if ring > 0 or scale > 0.0:  # (the heap's arrays, with lists of its own)
        olist = OpenList(olist.hf, olist.ht, olist.hs, olist.hc, bh, bt, bc, bm)
    tie = rule.tie_break
    cq = CostedQueue(ring > 0, levels, ring - 1 if ring > 0 else np.int64(RING - 1), scale,
                     pri.h_scale, tie == TieBreak.LARGER_G or tie == TieBreak.SMALLER_H,
                     tie == TieBreak.LIFO)
    return queue, olist, bits, cq


@njit(inline="always")
def _costed_start(ol, bits, cq, start, f0, h0, level):
    """Start a costed search's own open list (``ol``, pointers; ``bits``, the pointer of
    its bitmap; ``cq``, its :class:`CostedQueue`) from the heap's one entry that
    :func:`_open_start` wrote for ``start`` at f ``f0`` and h ``h0``. Returns (the first
    level: ``level`` where not the bucket queue, the band queue's state)."""
    if cq.bucket:  # the costed bucket queue, and its bitmap of non-empty lists
        level = np.int64(f0)
        hb = np.int64(h0 / cq.h_scale) if cq.by_h else np.int64(0)  # (exact: costed_ring)
        bucket_start(ol, cq.levels, start, level, hb, cq.lifo, cq.rmask)
        bucket_mark(bits, level, hb, cq.levels, cq.rmask)
    state = (np.int64(0), np.int64(-1), np.int64(1))  # the band queue's (band_start)
    if cq.scale > 0.0:  # (its cell, f and tie key written as the heap's)
        state = band_start(ol, f0, cq.scale)
    return level, state


@njit(inline="always")
def _costed_pop(ol, bits, cq, level, state, size, in_queue):
    """Take the next entry of a costed search's own open list (:func:`_costed_start`'s
    arguments): the costed bucket queue's, with its bitmap, or the band queue's, with its
    ``state``. Returns (its live key: the band queue's entry, 0 on the bucket queue; its
    f; its cell; ``level``, ``state``, ``size`` and ``in_queue`` after it)."""
    if cq.bucket:
        e, level = bucket_pop_bits(ol, bits, level, cq.levels, cq.rmask)
        return np.int64(0), float(level), bucket_cell(ol, e), level, state, size, in_queue - 1
    key, f, x, state = band_pop(ol, state, cq.lifo)
    return key, f, x, level, state, size - 1, in_queue


@njit(inline="always")
def _costed_push(ol, bits, cq, e, y, fy, tie, hu, state, in_queue):
    """Put cell ``y`` at f ``fy`` (tie key ``tie``; ``hu``: its h before the factor
    ``h_scale``) in a costed search's own open list (:func:`_costed_pop`'s arguments): as
    entry ``e`` of the costed bucket queue (its f and ``hu`` are integers: costed_ring),
    or in the band queue.
    Returns (the entry's live key: the band queue's entry, 0 on the bucket queue, which
    tells stale entries by f; ``state`` and ``in_queue`` after it)."""
    if cq.bucket:
        hb = np.int64(hu) if cq.by_h else np.int64(0)
        bucket_push(ol, e, y, np.int64(fy), hb, cq.lifo, cq.levels, cq.rmask)
        bucket_mark(bits, np.int64(fy), hb, cq.levels, cq.rmask)
        return np.int64(0), state, in_queue + 1
    key, state = band_push(ol, fy, tie, y, state, cq.scale)
    return key, state, in_queue


@njit(**JIT)
def best_first(query, rule, cells, base, open_list, trace, costs, heap=True, bucket=None,
               layered=None, codes=None):
    """Best-first search on a flat grid: every algorithm of the module docstring.

    One query in a caller-owned workspace. The open list is the bucket queue where
    :func:`bucket_ok` allows it, else the layered queue where :func:`layered_ok` does,
    else the heap; all three pop in the same order. ``mark`` is never cleared: the query
    stamps its open and closed cells with ``base + 1`` and ``base + 2``.

    The search loop is written in this function and its helpers are inlined into it
    (``inline="always"``), so that it is one jitted level: on a cold start every jitted
    call level re-optimises the code of the functions it calls (Numba links their IR
    into the caller's module and runs the module passes again).

    Parameters
    ----------
    query : tuple
        The fields of :class:`Query`: the grid, flat, and the endpoints' flat ids.
    rule : tuple
        The fields of :class:`Rule` (:func:`astar_study.search.kernel_plan`).
    cells : tuple
        The fields of :class:`~astar_study.kernels.state.Cells`: a workspace
        (:func:`workspace_arrays`) for at least this grid, with ``live`` and ``vcell``
        as this search needs them.
    base : int
        The stamp base (:func:`restamp`): the search stamps ``base + 1`` and ``base + 2``,
        which no value left in ``mark`` may equal.
    open_list : tuple
        The fields of :class:`~astar_study.kernels.queues.OpenList`, of the same
        workspace.
    trace : bool or None
        Record every push, update, pop, reopen and goal event (True), or not: None, a
        type of its own, whose specialisation holds no trace code (every piece of it sits
        under a test of ``trace is not None``, decided when it compiles, as ``costs``'s).
        False records nothing too, but compiles the trace code.
    costs : Costs or None
        The query's costmap (:class:`Costs`, a named tuple: costed searches pay its
        typing), or None for none: the specialisation without costmap code (module
        docstring). With costs, ``cells`` must hold ``live``.
    heap, bucket, layered : True or None
        The open list, one of the three True and the others None: ``heap`` (the
        default) for the binary heap, ``bucket`` or ``layered`` for the bucket or the
        layered queue where :func:`queue_of` picks it and there is no costmap on
        (:func:`astar_study.search.queue_args` says). The heap gives the same pops in
        the same order, only slower where a list queue applies. A search with ``costs``
        runs with ``heap`` True: its own open lists (the costed bucket queue, the band
        queue: module docstring) sit under it, in the specialisation with costs only.
        Typed apart as ``trace``: Numba decides a test of ``x is None`` when it compiles
        only where ``x`` is None, so each queue's code sits under a test of its own
        argument, and the specialisation of each holds none of the others': the first
        search of a rule compiles only the queue it runs.
    codes : Codes or None
        ``rule``'s fields at :data:`CODE_FIELDS` as a :class:`~astar_study.kernels.jit.Codes`
        (their values, which must be ``rule``'s), and its ``cost_fields``, the fields of
        ``costs`` it fixes (their values too), for a specialisation of this rule alone,
        whose loop tests none of them; or None (default) for the one specialisation that
        reads them from ``rule`` and ``costs`` at run time.

    Returns
    -------
    tuple
        The fields of :class:`Result`.

    Notes
    -----
    The hot loop runs until the goal is found, the open list is empty, or the open list's
    arrays or the trace could overflow in the next expansion. Then a traced search grows
    them and resumes the loop. An untraced one returns ``NO_ROOM`` instead, and its caller
    grows the open list (:func:`~astar_study.kernels.batch.grow_open_list`, or the
    workspace's :meth:`~astar_study.workspace.Workspace.grow_open_list`) and runs the
    search again from the start (:func:`~astar_study.kernels.batch.search_in_room`): so
    its specialisation compiles no code that grows arrays, a large share of a first
    search's compile, and a workspace that once grew keeps its larger arrays, so only
    the first searches of a large grid run twice.
    Arrays are never replaced inside the hot loop: an array variable assigned
    there is a value carried around the loop, whose reference count Numba updates at
    each assignment and whose data pointer and length LLVM can no longer keep in
    registers. A cell is open when ``mark`` holds ``base + 1``, closed when it holds
    ``base + 2``, and unseen otherwise: a workspace reused across queries is never
    cleared, only re-stamped.

    The loop's inlined helpers get pointers, not arrays (:func:`~astar_study.kernels.jit.pointer`
    says why): the open list's as the OpenList ``ol`` of its pointers
    (:func:`~astar_study.kernels.queues.pointers`), taken again after the heap grew.

    With the bucket and layered queues entry ``e`` lives at position ``e`` of the open
    list's arrays (:class:`~astar_study.kernels.queues.OpenList`); ``size`` counts the
    entries ever made (the heap arrays' room check still applies) and ``in_queue`` the
    live ones. ``level`` is the bucket level being expanded, or the layered queue's ring
    position; ``lhead`` is the head of the current layer, -1 when the next layer must
    come from the ring, and ``free`` the list of reusable entry slots.

    The hot loop indexes its arrays with unsigned copies of cell and entry ids (``ux``,
    ``uy``, ...), all known to be >= 0 (see :data:`~astar_study.kernels.jit.U0`).

    A cell's parent is kept as the move that reached it, ``pmove[cell]`` (k of DR8 /
    DC8 order, :data:`NO_MOVE` for the start; :func:`parent_of`): one byte written per
    push instead of a four-byte cell id.

    Octile costs (``Priority.exact``) are kept as counts: the 64 bits of ``g[cell]`` hold
    its unit moves times 2**32 plus its diagonal moves (``gbits``, a view of ``g`` as
    int64), and every g, and f where :func:`counts_priority` allows, is
    :func:`octile_value` of integer counts. One word per cell, not g and an array of
    counts: at 1024 x 1024 the loop waits on the cell state's cache misses.
    """
    blocked, rows, cols, start, goal = query
    rule = Rule(*constants_of(rule, codes))
    q = Query(blocked, rows, cols, start, goal)
    cells = Cells(*cells_at(cells))
    olist = OpenList(*open_list_at(open_list))  # the heap's arrays are replaced where
    #                                             they need room
    # The hot loop indexes arrays, and its inlined helpers get pointers (jit.pointer).
    g, fval, mark, pmove, live, vcell = (cells.g, cells.fval, cells.mark, cells.pmove,
                                         cells.live, cells.vcell)
    gbits = pointer_as(g, np.int64)  # packed octile counts (see Notes)
    bu = pointer_as(blocked, np.uint8)
    block = (bu, pointer(mark), gbits, pointer(pmove))  # what an expansion reads first
    open_s = base + 1
    closed_s = base + 2
    costed = False  # moves cost their cells' costs in g (a costmap, and not BFS's moves)
    h_scale = 1.0  # the factor on h: the smallest cell cost where costed
    cp = cost_cells(costs, g)  # the costmap's cells (_child_g), where costs
    if costs is not None:  # (decided when it compiles: the module docstring)
        # (not costs rebound: Numba drops the branches of an argument that is None only)
        cost_rule, costed, h_scale = _cost_terms(cost_constants_of(costs, codes), rule)
    else:
        cost_rule = None
    pri = _priority(rule, goal, cols, costed, h_scale)
    # The caller passes bucket or layered only where queue_of(rule) says so, and never
    # with a costmap on (float sums of cell costs are neither counts nor integers: the
    # heap, module docstring). Under heap, a costed search takes its own open list where
    # it can: the bucket queue where the costs are whole numbers and bucket_ok's rule
    # holds, else the band queue (module docstring).
    queue = _queue_of_args(bucket, layered)
    levels = rows + cols + 1  # the bucket queue's lists per level: one per value of h
    rmask = np.int64(RING - 1)  # its levels less one
    if costs is not None:  # (decided when it compiles: the module docstring)
        queue, olist, bbits, cq = _costed_open_list(cost_constants_of(costs, codes), rule,
                                                    pri, olist, levels)
        rmask = cq.rmask
    # f = g + h, exact, h consistent (bucket_ok, layered_ok)
    monotone = queue == Queue.BUCKET or queue == Queue.LAYERED
    by_f = stale_by_f(rule.g_coef, rule.hp_coef, rule.child_rule) and (
        queue == Queue.BUCKET or not costed)
    # Improve on g, or on f (compare_f): the same test where f = g + h is exact.
    cmp_g = monotone or not rule.compare_f
    by_h = rule.tie_break == TieBreak.LARGER_G or rule.tie_break == TieBreak.SMALLER_H
    lifo = rule.tie_break == TieBreak.LIFO
    nnb = 8 if rule.connectivity == 8 else 4
    conn_bits = np.int64(0xFF) if rule.connectivity == 8 else np.int64(CONN4_BITS)
    tr = np.empty((256 if trace is not None and trace else 1, TRACE_COLUMNS), dtype=np.float64)
    # the layered queue's sort scratch (a 1-entry stand-in for the other queues)
    scratch = LAYER_SCRATCH if queue == Queue.LAYERED else 1
    lkey = np.empty(scratch, dtype=np.float64)
    lid = np.empty(scratch, dtype=np.int64)

    h0, f0, level, ntr = _open_start(q, rule, pri, cells, pointers(olist), heap, bucket,
                                     layered, open_s, tr, trace, not by_f)
    if costs is not None:  # a costed open list's start, from the heap's one entry written
        level, state = _costed_start(pointers(olist), pointer(bbits), cq, start, f0, h0, level)
    # The thesis's V = h(x) / h(start) * rows * cols; with h(start) = 0 there is no
    # scale, and V is taken as 0 (only start == goal or the zero heuristic). On a
    # costmap V is in cost units, times the smallest cost as h is, so that scaling every
    # cost scales f and changes no choice (h_scale is 1.0 otherwise: V as the thesis's).
    v_unit = rule.v_scale * rows * cols * h_scale / h0 if h0 > 0.0 else 0.0
    size = 1  # heap entries, or entries ever made (bucket and layered queues)
    seq = np.int64(1)  # typed, not a literal (see jit.NO_TRACE)
    in_queue = 1  # live entries of the bucket or layered queue
    lhead = 0  # the layer's head (layered queue): the start's entry
    free = np.int64(-1)  # the layered queue's reusable slots (typed, as seq)
    ng = 0  # entries this expansion put in the layer (layered queue)
    expanded = 0
    generated = 1
    pushes = 1
    reopened = 0
    status = FOUND if start == goal else NOT_FOUND

    grown = False  # the heap replaced by larger arrays
    more = True
    while more:  # the hot loop, then room for it outside (never grown inside, see Notes)
        ol = pointers(olist)  # (again after the heap was replaced)
        cap = olist.hf.shape[0]
        more = False
        while (in_queue > 0 if monotone else size > 0) and status == NOT_FOUND:
            if size + nnb > cap or (trace is not None and trace and ntr + nnb + 2 > tr.shape[0]):
                more = True
                break
            key = 0  # the popped entry's sequence key (heap: for the live test)
            x = np.int32(0)  # the popped cell and its f (set by one queue's code below)
            f = 0.0
            if heap is not None:  # (decided when it compiles, as each queue's: see heap)
                if costs is not None and queue != Queue.HEAP:  # a costed search's own list
                    key, f, x, level, state, size, in_queue = _costed_pop(
                        ol, pointer(bbits), cq, level, state, size, in_queue)
                else:
                    key = ol.hs[0]
                    f, x = _heap_pop(ol.hf, ol.ht, ol.hs, ol.hc, size)
                    size -= 1
            if bucket is not None:
                e, level = bucket_pop(ol, level, levels, rmask)
                in_queue -= 1
                x = bucket_cell(ol, e)
                f = float(level)
            if layered is not None:  # the layer's front, or the next layer
                if lhead < 0:
                    # (pointers: passed as arrays, each would be counted in and out)
                    lhead, _, level, stale, free = _next_layer(
                        ol.hf, ol.ht, ol.hs, ol.hc, ol.bhead, ol.btail, level,
                        pointer(lkey), pointer(lid), pointer(mark), closed_s, free)
                    in_queue -= stale
                    if lhead < 0:
                        continue  # every entry at that f was stale: the next f
                x, f, lhead, free = layer_pop(ol, lhead, free, block, cols)
                in_queue -= 1
                ng = 0
            ux = np.uint64(x)
            if _stale(pointer(mark), pointer(fval), pointer(live), ux, closed_s, by_f,
                      monotone, f, key):
                continue
            mark[ux] = closed_s
            expanded += 1
            xn = _node(pri, pointer(g), gbits, ux, cols)
            if trace is not None and trace:
                ntr = _record_expanded(tr, ntr, EV_POP_T, np.int64(x), xn, pmove, pri, cols,
                                       vcell[x], f)
            if rule.goal_test == GoalTest.EXPAND and x == goal:
                status = FOUND
                if trace is not None and trace:
                    ntr = _record_expanded(tr, ntr, EV_GOAL_T, np.int64(x), xn, pmove, pri,
                                           cols, vcell[x], f)
                break

            # Modified A*: the optimal child P and this expansion's penalty V (§4.5);
            # never on the list queues (bucket_ok, layered_ok: no child rule).
            v = 0.0
            p_child = -1
            if heap is not None and rule.child_rule != ChildRule.NONE:
                v, p_child = _optimal_child(q, rule, pri, xn, mark, closed_s, v_unit,
                                            cost_rule, cp)

            moves = _moves(bu, pointer(mark), closed_s, rows, cols, ux, xn,
                           rule.corner_cutting, conn_bits, monotone)
            while moves != 0:
                k = trailing_zeros(moves)
                moves &= moves - 1
                dr = DR8[np.uint64(k)]
                dc = DC8[np.uint64(k)]
                yr = xn.r + dr
                yc = xn.c + dc
                y = yr * cols + yc
                uy = np.uint64(y)
                my = mark[uy]
                # With h consistent and f = g + h exact (monotone), a closed cell's g is
                # already the least: skip it before computing its g.
                if monotone and my == closed_s:
                    continue
                gy, dd = _child_g(pri, xn, dr, dc, cost_rule, cp, ux, uy)
                seen = 1 if my == open_s else (2 if my == closed_s else 0)
                # the common rejection, decided before computing h
                if seen != 0 and cmp_g and not gy < _g_of(pri, pointer(g), gbits, uy):
                    continue
                if monotone:  # past the rejection every monotone neighbour is written
                    pmove[uy] = k  # (none is closed, and g decides): k dies here
                hy, fbase = _child_f(pri, xn, yr, yc, gy, dd)
                kind, vy, fy = _event(rule, seen, y, p_child, v, fbase, cmp_g, pointer(fval),
                                      uy)
                if kind < 0:
                    continue
                if kind == EV_PUSH:
                    generated += 1
                elif kind == EV_REOPEN:
                    reopened += 1
                if pri.exact:
                    gbits[uy] = pack_counts(xn.sg + 1 - dd, xn.dg + dd)
                else:
                    g[uy] = gy
                if not monotone:  # (monotone: pmove set above, fval never read)
                    pmove[uy] = k
                    fval[uy] = fy
                mark[uy] = open_s
                if trace is not None and trace:
                    vcell[uy] = vy
                    _record(tr, ntr, kind, np.int64(y), np.int64(x), gy, hy, xn.h, vy, fy)
                    ntr += 1
                if heap is not None:  # (decided when it compiles: see heap)
                    if costs is not None and queue != Queue.HEAP:  # a costed search's own
                        key, state, in_queue = _costed_push(
                            ol, pointer(bbits), cq, size, y, fy, tie_key(rule.tie_break, gy, hy),
                            heuristic(pri.heuristic, yr, yc, pri.gr, pri.gc), state, in_queue)
                    else:
                        key = -seq if lifo else seq  # (push_entry's steps)
                        _heap_push(ol.hf, ol.ht, ol.hs, ol.hc, size, fy,
                                   tie_key(rule.tie_break, gy, hy), key, y)
                    if not by_f:  # (never on the costed bucket queue: it tells by f)
                        live[uy] = key
                    size += 1
                if bucket is not None:  # f and h are integers here (bucket_ok)
                    bucket_push(ol, size, y, np.int64(fy),
                                np.int64(hy) if by_h else np.int64(0), lifo, levels, rmask)
                    size += 1
                    in_queue += 1
                if layered is not None:
                    lhead, ng, free, size = layer_push(
                        ol, y, fy, tie_key(rule.tie_break, gy, hy), (lhead, ng, free, size),
                        f)
                    in_queue += 1
                seq += 1
                pushes += 1
                if rule.goal_test == GoalTest.GENERATE and y == goal:
                    status = FOUND
                    if trace is not None and trace:
                        _record(tr, ntr, EV_GOAL_T, np.int64(y), np.int64(x),
                                gy, hy, xn.h, vy, fy)
                        ntr += 1
                    break

        if more:
            if trace is not None:  # grown here, and the loop resumed (its views, above)
                olist, tr, grew = _room(olist, tr, size, ntr, nnb, trace)
                grown = grown or grew
            else:  # the caller grows the open list and runs the search again (Notes)
                status = NO_ROOM
                more = False
    # With compare on g the parents form a tree (g strictly drops along every pointer);
    # with compare on f a cycle is possible and reported (read_path).
    status, path, cost, length = read_path(status, pmove, start, goal, rows * cols, cols,
                                           rule.step_cost, costs)
    # None where not traced and where the heap kept its arrays: every array returned is
    # boxed, a few hundred nanoseconds each, a sizeable share of a small search's call.
    trace_out = tr[:ntr].copy() if trace is not None and trace else None
    heap_out = None
    if trace is not None and grown:  # (no growth code where trace is None)
        heap_out = (olist.hf, olist.ht, olist.hs, olist.hc)
    return (status, path, cost, length, expanded, generated, pushes, reopened, trace_out,
            heap_out)
