"""Trace rows and reading a path back from its parent moves."""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..conventions import StepCost
from .jit import FOUND, INNER, PARENT_CYCLE, pointer
from .moves import DC8, DR8, SQRT2, move_cost, step_cost


# The copies in the growing functions are loops, not ``b[:m] = a``: a slice assignment
# compiles Numba's shape-mismatch error path (string formatting), a large share of a cold
# start. Arrays are zeroed by np.empty and a loop, not np.zeros: every allocator and dtype
# pair compiles its own overload on a cold start. They allocate with the dtype classes the
# workspace uses, not ``dtype=a.dtype``: each dtype object compiles an ``np.empty`` of its
# own, and a copy helper generic over its array would compile once per dtype.
@njit(**INNER)
def _grow_rows(a):
    """A float64 trace ``a`` with twice the rows, ``a`` copied into its first half."""
    b = np.empty((2 * a.shape[0], a.shape[1]), dtype=np.float64)
    for i in range(a.shape[0]):
        for j in range(a.shape[1]):
            b[i, j] = a[i, j]
    return b


# Trace only, so a call, not inlined: Numba's IR inliner would type and optimise its body
# anew at each of its call sites on a cold start, for code that runs only when tracing.
# Its literal arguments are typed at the call (each literal value would compile a copy).
@njit(**INNER)
def _record(tr, n, kind, cell, parent, g, h, hp, v, f):
    # The caller guarantees room (see best_first); nothing grows here, so that no array
    # is reassigned inside a search loop (see best_first's Notes).
    tr[n, 0] = kind
    tr[n, 1] = cell
    tr[n, 2] = parent
    tr[n, 3] = g
    tr[n, 4] = h
    tr[n, 5] = hp
    tr[n, 6] = v
    tr[n, 7] = f


# A path's steps are summed as (straight moves, diagonal moves, Euclidean length of longer
# segments), a tuple of floats: no array, whose np.empty would compile on a cold start.
NO_STEPS = (0.0, 0.0, 0.0)


@njit(inline="always")
def _add_step(dr, dc, acc):
    """``acc`` (:data:`NO_STEPS`'s sums) after one more step of (``dr``, ``dc``)."""
    straight, diagonal, longer = acc
    dr = abs(dr)
    dc = abs(dc)
    if dr + dc == 1:
        return straight + 1.0, diagonal, longer
    if dr == 1 and dc == 1:
        return straight, diagonal + 1.0, longer
    if dr + dc > 0:
        return straight, diagonal, longer + math.sqrt(float(dr * dr + dc * dc))
    return acc


@njit(inline="always")
def _cost_length(acc, cost_kind):
    """(cost, Euclidean length) of the steps summed in ``acc``. Moves are counted and
    multiplied once, so the cost does not depend on the order of summation: a path read
    forwards (search) or backwards (batch) gives the same bits."""
    straight, diagonal, longer = acc
    diag = SQRT2 if cost_kind == StepCost.OCTILE else 1.0
    return straight + diag * diagonal + longer, straight + SQRT2 * diagonal + longer


@njit(**INNER)
def path_metrics(path, cols, cost_kind):
    """(cost, Euclidean length) of a path of flat cell ids.

    Neighbour steps are counted (straight and diagonal) and costed once at the end;
    longer segments (any-angle paths) add their Euclidean length to both.
    """
    acc = NO_STEPS
    for i in range(1, path.shape[0]):
        acc = _add_step(path[i] // cols - path[i - 1] // cols,
                        path[i] % cols - path[i - 1] % cols, acc)
    return _cost_length(acc, cost_kind)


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
    acc = NO_STEPS
    count = 1
    cur = goal
    while cur != start and count <= n:
        k = pmove[cur]
        acc = _add_step(DR8[k], DC8[k], acc)
        cur -= DR8[k] * cols + DC8[k]
        count += 1
    if count > n:
        return PARENT_CYCLE, count, 0.0, 0.0
    cost, length = _cost_length(acc, cost_kind)
    return FOUND, count, cost, length


@njit(inline="always")
def read_path(status, pmove, start, goal, n, cols, cost_kind, costs):
    """The path of a search that ended with ``status``: (status, path, cost, length).
    Where ``FOUND``, the path from ``start`` to ``goal`` along the parent moves, as (row,
    col) cells, start first, and its cost and length; the status turns ``PARENT_CYCLE``,
    with cost and length 0, where the pointers form a cycle (:func:`walk_back`).
    Otherwise, and then, an empty (0, 2) path.

    On a costmap (``costs``, a :class:`~astar_study.kernels.core.Costs`, or None) the
    cost is the sum of the moves' :func:`~astar_study.kernels.moves.move_cost`, added
    from the start as the search adds g (so that it equals the goal's g bit for bit);
    otherwise the step costs under ``cost_kind``.

    Built here, in (row, col) form, because search() returns it so: converting flat ids
    in Python would cost more than a small search. One allocation for every outcome: each
    distinct shape type of np.empty compiles an overload of its own on a cold start."""
    count = np.int64(0)
    cost = 0.0
    length = 0.0
    if status == FOUND:
        status, count, cost, length = walk_back(pmove, start, goal, n, cols, cost_kind)
        if status != FOUND:
            count = np.int64(0)
    path = np.empty((count, 2), dtype=np.int64)
    if count > 0:
        cur = goal
        for i in range(count - 1, 0, -1):
            path[i, 0] = cur // cols
            path[i, 1] = cur % cols
            cur = parent_of(pmove, cur, cols)
        path[0, 0] = start // cols  # (the start's move is NO_MOVE: no step from it)
        path[0, 1] = start % cols
        if costs is not None:  # (decided when it compiles: kernels.core's docstring)
            if costs.on:
                cp = pointer(costs.cells)
                cost = 0.0
                for i in range(1, count):
                    a = path[i - 1, 0] * cols + path[i - 1, 1]
                    b = path[i, 0] * cols + path[i, 1]
                    step = step_cost(cost_kind, path[i, 0] - path[i - 1, 0],
                                     path[i, 1] - path[i - 1, 1])
                    cost += move_cost(step, float(cp[a]), float(cp[b]), costs.mean)
    return status, path, cost, length
