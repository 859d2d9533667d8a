"""Theta* and Lazy Theta*: any-angle paths between cell centres.

Basic Theta* (Nash, Daniel, Koenig and Felner 2007) is A* on the 8-connected grid whose
update step tries to give a neighbour ``y`` of the expanded cell ``x`` the parent of ``x``
directly, when ``parent(x)`` sees ``y``: paths are chains of straight segments between
cell centres, not of grid moves. Lazy Theta* (Nash, Koenig and Tovey 2010) assumes the
line of sight when it updates ``y`` and checks it only when ``y`` is expanded; if the
check fails, ``y`` takes the best closed neighbour as its parent instead. Neither is
optimal among any-angle paths, but with the Euclidean heuristic Theta*'s paths are never
longer than the optimal 8-connected grid path.

Line of sight (``corner_cutting`` decides the corner case)
---------------------------------------------------------
Cell ``(r, c)`` is the closed unit square centred on ``(r, c)``; a segment joins two cell
centres. It has line of sight when

1. it meets the interior of no obstacle cell, and
2. at every grid corner it passes exactly through, the two cells beside the segment
   (the two of the four cells at that corner that it does not cross) obey the corner
   rule: ``"never"``: both free; ``"if_one_free"``: not both blocked; ``"allowed"``:
   no condition (it may squeeze between two diagonally touching obstacles).

A segment between cell centres never runs along a cell edge (edges lie on half-integer
lines, a segment with a constant row or column lies on an integer line), so it can touch
an obstacle without entering it only at corner points, and rule 2 is the whole corner
question. With ``"never"`` the two rules together say: the segment does not touch any
obstacle cell at all, not even at a corner. For a single diagonal move the rule is exactly
the grid's corner rule (:func:`astar_study.kernels.corner_ok`), so every grid move is a
visible segment and the search's neighbours are the grid's legal moves. The check walks
the cells the segment crosses in exact integer arithmetic (no floating point).

Supported conventions: ``connectivity=8``, ``step_cost="octile"`` (a one-cell move costs
its Euclidean length, 1 or sqrt(2); every segment costs its Euclidean length),
``goal_test="expand"``, any ``corner_cutting``, any ``tie_break``. The heuristic is always
the Euclidean distance, the one of the papers and the only consistent one among the
package's that is not weaker: ``conventions.heuristic`` is not used (octile and Manhattan
overestimate straight-line paths), and the result's ``conventions`` records
``heuristic="euclidean"``.

Result: ``path`` holds the turning points, start and goal included (consecutive points may
be far apart); ``moves`` is the number of segments; ``length`` is the Euclidean length
and ``cost`` equals it; ``expanded``, ``generated`` and ``pushes`` count cells as in A*;
``reopened`` is 0 (closed cells are never updated, as in the papers); ``scanned`` is -1.
``trace=True`` records push, update and pop events (``h_parent`` is h of the entry's
parent, ``V`` is 0).

The kernel's arguments are the named tuples below (:class:`Query`, :class:`Cells`,
:class:`Heap`, which JPS takes too, and :class:`ThetaRule`); the codes of the
conventions' enums that the two kernels compare with are defined here as well, once.
:func:`astar_study.drivers.run_theta` checks the conventions and builds the result.

References
----------
A. Nash, K. Daniel, S. Koenig and A. Felner, "Theta*: Any-Angle Path Planning on Grids",
AAAI 2007; A. Nash, S. Koenig and C. Tovey, "Lazy Theta*: Any-Angle Path Planning and
Path Length Analysis in 3D", AAAI 2010.

Examples
--------
>>> import numpy as np, astar_study as ast
>>> grid = np.zeros((5, 5), bool); grid[1, 1:4] = True
>>> res = ast.search(grid, (0, 0), (4, 4), "theta_star", "movingai")
>>> res.path.tolist(), round(res.length, 3)  # A*'s octile optimum is 6.828
([[0, 0], [2, 0], [4, 4]], 6.472)
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from .jit import EV_POP_T, EV_PUSH, EV_UPDATE, INNER, JIT, TRACE_COLUMNS
from .moves import DC8, DR8, corner_ok, heuristic, step_cost
from .paths import _record
from .queues import _heap_pop, make_room, push_entry, push_start

# The codes of astar_study.conventions' IntEnums that JPS and Theta* compare with (their
# values; kernels/ sits below conventions.py and does not import it, and
# tests/test_theta.py checks that the two agree). Typed int64, not literals: a literal
# argument compiles a callee once more (see kernels.jit.NO_TRACE).
CORNER_ALLOWED = np.int64(0)  # CornerRule.ALLOWED
CORNER_IF_ONE_FREE = np.int64(1)  # CornerRule.IF_ONE_FREE
CORNER_NEVER = np.int64(2)  # CornerRule.NEVER
H_EUCLIDEAN = np.int64(2)  # Heuristic.EUCLIDEAN
H_OCTILE = np.int64(3)  # Heuristic.OCTILE
COST_OCTILE = np.int64(1)  # StepCost.OCTILE


class Query(NamedTuple):
    """One query of the kernels with loops of their own (Theta*, JPS)."""

    blocked: np.ndarray  # bool, shape (rows * cols,): the C-order map, True = obstacle
    rows: int
    cols: int
    start: int  # flat cell ids (r * cols + c), free and in the grid
    goal: int


class Cells(NamedTuple):
    """The per-cell arrays of a workspace (:func:`~astar_study.kernels.workspace_arrays`)
    and the query's stamp base: a cell is open when ``mark`` holds ``base + 1``, closed
    when it holds ``base + 2``, else unseen, so that nothing needs clearing between
    queries."""

    g: np.ndarray  # float64 (JPS: the packed octile counts in its bits)
    fval: np.ndarray  # float64: f of the cell's current open entry
    parent: np.ndarray  # int32: the parent cell
    mark: np.ndarray  # uint8 stamps
    base: int


class Heap(NamedTuple):
    """The open list's binary heap, as parallel arrays of one capacity
    (:func:`~astar_study.kernels.heap_arrays`); the kernels return them, grown if the
    search needed more room."""

    hf: np.ndarray  # float64: f
    ht: np.ndarray  # float64: tie key (kernels.tie_key)
    hs: np.ndarray  # int64: sequence number
    hc: np.ndarray  # int32: cell


class ThetaRule(NamedTuple):
    """What a Theta* query runs with besides its map."""

    corner: int  # a CornerRule code: the line of sight's corner rule and the moves'
    tie_break: int  # a TieBreak code
    lazy: bool  # Lazy Theta*: line of sight assumed on update, checked on expansion
    trace: bool  # record every open-list event


@njit(**JIT)
def line_of_sight(blocked, cols, r0, c0, r1, c1, corner):
    """Whether the segment between the centres of (r0, c0) and (r1, c1) is visible.

    Both cells are in the grid and free (the caller's job). The rule is the module's:
    no obstacle interior crossed; at each grid corner passed exactly, the two cells beside
    the segment obey ``corner`` (a CornerRule code).

    The walk: the segment crosses the row boundaries at t = (2i + 1) / (2 |dr|) and the
    column boundaries at t = (2j + 1) / (2 |dc|); comparing (2i + 1) |dc| with
    (2j + 1) |dr| orders the crossings exactly, equality being a corner.
    """
    dr = r1 - r0
    dc = c1 - c0
    sr = 1 if dr > 0 else -1
    sc = 1 if dc > 0 else -1
    ar = abs(dr)
    ac = abs(dc)
    r = r0
    c = c0
    i = 0
    j = 0
    while i < ar or j < ac:
        if i < ar and (j >= ac or (2 * i + 1) * ac < (2 * j + 1) * ar):
            r += sr
            i += 1
        elif j < ac and (i >= ar or (2 * j + 1) * ar < (2 * i + 1) * ac):
            c += sc
            j += 1
        else:  # through the corner shared by (r, c), (r + sr, c), (r, c + sc), (r+sr, c+sc)
            # cells of the grid: ids >= 0, indexed unsigned (no negative-index fix-up)
            a = blocked[np.uint64((r + sr) * cols + c)]
            b = blocked[np.uint64(r * cols + c + sc)]
            if corner == CORNER_NEVER and (a or b):
                return False
            if corner == CORNER_IF_ONE_FREE and a and b:
                return False
            r += sr
            c += sc
            i += 1
            j += 1
        if blocked[np.uint64(r * cols + c)]:
            return False
    return True


@njit(inline="always")
def _neighbour(blocked, rows, cols, xr, xc, k):
    """The cell that move k (DR8[k], DC8[k]) from (xr, xc) reaches, as (cell, row, col),
    if it is in the grid and free; a cell of -1 if not. Whether the move may pass its
    corner is the caller's next test (corner_ok), after the cell's stamp: most cells an
    expansion looks at are closed. Inlined: both of the kernel's neighbour loops run it."""
    yr = xr + DR8[k]
    yc = xc + DC8[k]
    if yr < 0 or yr >= rows or yc < 0 or yc >= cols:
        return -1, yr, yc
    y = yr * cols + yc
    if blocked[np.uint64(y)]:
        return -1, yr, yc
    return y, yr, yc


@njit(**INNER)
def _dist(a, b, cols):
    dr = a // cols - b // cols
    dc = a % cols - b % cols
    return math.sqrt(float(dr * dr + dc * dc))


@njit(**JIT)
def theta_kernel(query, rule, cells, heap):
    """Basic Theta* (``rule.lazy`` False) or Lazy Theta*, Euclidean h.

    Parameters
    ----------
    query : Query
    rule : ThetaRule
    cells : Cells
        A workspace's arrays and the query's stamp base.
    heap : Heap
        The workspace's heap arrays (any capacity of at least 1).

    Each may be the plain tuple of its fields, as :func:`astar_study.drivers.run_theta`
    passes them: Numba types a plain tuple argument from a fingerprint of its items in
    C, a named tuple through Python, which costs a short query a few per cent.

    Returns
    -------
    found : bool
    path : ndarray of int64
        Flat ids of the turning points, start first; empty unless found.
    cost, length : float
        Both the Euclidean length of the path.
    expanded, generated, pushes : int
    scanned : int
        -1 (JPS's count; the return values are JPS's).
    trace : ndarray of float64, shape (events, 8)
    hf, ht, hs, hc : ndarray
        The heap arrays, grown if needed.

    Notes
    -----
    One function holds the whole loop (each jitted level costs compile time on a cold
    start); the heap and trace grow outside the hot loop, which reassigns no array.
    """
    q, rule, c = Query(*query), ThetaRule(*rule), Cells(*cells)
    blocked, cols, g, fval, parent, mark = q.blocked, q.cols, c.g, c.fval, c.parent, c.mark
    hf, ht, hs, hc = heap  # locals: grown (reassigned) outside the hot loop
    start, goal, corner, lazy, trace_on = q.start, q.goal, rule.corner, rule.lazy, rule.trace
    gr = goal // cols
    gc = goal % cols
    h0 = heuristic(H_EUCLIDEAN, start // cols, start % cols, gr, gc)
    # The papers' convention: the start is its own parent.
    tr = np.empty((256 if trace_on else 1, TRACE_COLUMNS), dtype=np.float64)
    ntr = push_start(tr, cells, heap, start, h0, start, rule.tie_break, trace_on)
    open_s = c.base + 1
    closed_s = c.base + 2
    size = 1  # the heap holds the start (push_start)
    seq = np.int64(1)  # typed, not a literal (see NO_TRACE)
    expanded = 0
    generated = 1
    pushes = 1
    found = 0
    more = True
    while more:  # the hot loop, then room for it outside (as in kernels.best_first)
        more = False
        while size > 0:
            if size + 8 > hf.shape[0] or (trace_on and ntr + 9 > tr.shape[0]):
                more = True
                break
            f, x = _heap_pop(hf, ht, hs, hc, size)
            size -= 1
            # Cell ids are >= 0: per-cell arrays are indexed through unsigned copies, as
            # in kernels.best_first (Numba gives a signed index a negative-index fix-up).
            ux = np.uint64(x)
            if mark[ux] == closed_s or f != fval[ux]:
                continue  # stale
            xr = x // cols
            xc = x % cols
            if lazy and parent[ux] != x:
                p = parent[ux]
                if not line_of_sight(blocked, cols, p // cols, p % cols, xr, xc, corner):
                    # SetVertex: the assumed parent is not visible; take the best closed
                    # neighbour (one exists: the cell whose expansion updated x).
                    best = np.inf
                    best_p = -1
                    for k in range(8):
                        y, _, _ = _neighbour(blocked, q.rows, cols, xr, xc, k)
                        if y < 0 or mark[np.uint64(y)] != closed_s:
                            continue
                        if not corner_ok(blocked, cols, xr, xc, DR8[k], DC8[k], corner):
                            continue
                        val = g[np.uint64(y)] + step_cost(COST_OCTILE, DR8[k], DC8[k])
                        if val < best:
                            best = val
                            best_p = y
                    g[ux] = best
                    parent[ux] = best_p
            mark[ux] = closed_s
            expanded += 1
            gx = g[ux]
            hx = heuristic(H_EUCLIDEAN, xr, xc, gr, gc)
            px = parent[ux]
            if trace_on:
                hpx = heuristic(H_EUCLIDEAN, px // cols, px % cols, gr, gc) if px != x else 0.0
                _record(tr, ntr, EV_POP_T, np.int64(x), np.int64(px if px != x else -1),
                        gx, hx, hpx, 0.0, f)
                ntr += 1
            if x == goal:
                found = 1
                break
            pr = px // cols
            pc = px % cols
            gp = g[np.uint64(px)]
            for k in range(8):
                y, yr, yc = _neighbour(blocked, q.rows, cols, xr, xc, k)
                if y < 0:
                    continue
                uy = np.uint64(y)
                if mark[uy] == closed_s:
                    continue
                if not corner_ok(blocked, cols, xr, xc, DR8[k], DC8[k], corner):
                    continue
                # Path 2 (through parent(x)) if it sees y (Lazy Theta*: assumed), else path 1.
                via_parent = False
                if px != x:
                    via_parent = lazy or line_of_sight(blocked, cols, pr, pc, yr, yc, corner)
                if via_parent:
                    ddr = yr - pr
                    ddc = yc - pc
                    gy = gp + math.sqrt(float(ddr * ddr + ddc * ddc))
                    py = px
                else:
                    gy = gx + step_cost(COST_OCTILE, DR8[k], DC8[k])
                    py = x
                sy = 1 if mark[uy] == open_s else 0  # not closed (tested above)
                if sy == 1 and gy >= g[uy]:
                    continue
                hy = heuristic(H_EUCLIDEAN, yr, yc, gr, gc)
                fy = gy + hy
                if sy == 0:
                    generated += 1
                    kind = EV_PUSH
                else:
                    kind = EV_UPDATE
                g[uy] = gy
                parent[uy] = py
                fval[uy] = fy
                mark[uy] = open_s
                if trace_on:
                    hpy = heuristic(H_EUCLIDEAN, py // cols, py % cols, gr, gc)
                    _record(tr, ntr, kind, np.int64(y), np.int64(py), gy, hy, hpy, 0.0, fy)
                    ntr += 1
                push_entry(hf, ht, hs, hc, size, fy, gy, hy, seq, rule.tie_break, y)
                size += 1
                seq += 1
                pushes += 1
        if more:
            hf, ht, hs, hc, tr = make_room(hf, ht, hs, hc, tr, size, ntr, np.int64(8),
                                           trace_on)

    path = np.empty(0, dtype=np.int64)
    length = 0.0
    if found:
        count = 1
        cur = goal
        while cur != start:
            cur = parent[cur]
            count += 1
        path = np.empty(count, dtype=np.int64)
        cur = goal
        for i in range(count - 1, -1, -1):
            path[i] = cur
            cur = parent[cur]
        for i in range(1, count):
            length += _dist(path[i - 1], path[i], cols)
    return (found == 1, path, length, length, expanded, generated, pushes, np.int64(-1),
            tr[:ntr].copy(), hf, ht, hs, hc)
