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

from enum import IntEnum
from typing import NamedTuple

import numpy as np
from numba import njit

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
    NO_ROW,
    NOT_FOUND,
    TRACE_COLUMNS,
    U1,
    trailing_zeros,
)
from .moves import (
    CONN4_BITS,
    DC4,
    DC8,
    DR4,
    DR8,
    MOVES,
    corner_ok,
    count_scale,
    counts_priority,
    heuristic,
    heuristic_counts,
    octile_value,
    pack_counts,
    priority_from_counts,
    step_cost,
    unpack_counts,
)
from .paths import NO_MOVE, _record, parent_of, walk_back
from .queues import (
    LAYER_RING,
    LAYER_SCALE,
    LAYER_SCRATCH,
    RING,
    _bucket_push,
    _heap_pop,
    _heap_push,
    _next_layer,
    bucket_ok,
    layered_ok,
    make_room,
    push_entry,
    stale_by_f,
    tie_key,
)

class ChildRule(IntEnum):
    """How the modified A* picks its optimal child P (thesis §4.5 "find the optimal
    child P"): the ``optimal_child`` option of :func:`astar_study.search`."""

    NONE = 0  # no penalty: every algorithm but modified_astar
    MIN_H = 1  # smallest h among the free, reachable, not closed neighbours
    MIN_F = 2  # smallest f (before V) among the same
    MIN_H_ANY = 3  # smallest h among all in-grid neighbours; no V if P is unusable


#: The optimal-child codes as plain ints.
CHILD_NONE, CHILD_MIN_H, CHILD_MIN_F, CHILD_MIN_H_ANY = (int(c) for c in ChildRule)


class Rule(NamedTuple):
    """How one search runs: the codes of its conventions (as the algorithm runs them,
    :func:`astar_study.search.kernel_conventions`) and its algorithm's coefficients and
    options (:func:`astar_study.search.algorithm_codes`): best_first's arguments after
    ``goal`` and before ``trace_on``, in this order."""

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
