"""The robot's loop compiled: sense, update, plan and move for a whole run in one jitted
call, with D* Lite (:func:`dstar_drive`, on the kernels of :mod:`.dstar`) or with a
best-first search from scratch (:func:`search_drive`, calling
:func:`~astar_study.kernels.core.best_first` once per plan).

Both run the loop of :func:`astar_study.navigate` step for step (its docstring: what the
robot senses, when it plans again), so that a run gives the same trajectory, plans and
counts as the Python loop; only the Python calls between the steps are gone. A plan is
kept as a *route* of flat cell ids: the search's path for a search from scratch (robot
first), D* Lite's trail (goal first, :func:`astar_study.kernels.dstar._walk`) read
backwards.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit

from ..conventions import CornerRule, StepCost
from .batch import search_in_room
from .dstar import (
    Rule,
    _field_pointers,
    _heap_pointers,
    _new_trail,
    _requeue_block,
    compute,
    ends_of,
)
from .jit import FOUND, JIT, NOT_FOUND, PARENT_CYCLE, pointer_as
from .moves import heuristic_counts, octile_value
from .state import Cells, restamp

#: How a run ended (the first value :func:`dstar_drive` and :func:`search_drive` return).
REACHED, UNREACHABLE, MAX_STEPS, FAILED = 0, 1, 2, 3


class Drive(NamedTuple):
    """The run's true map and the loop's rules (a plain tuple across the boundary)."""

    true: np.ndarray  # bool (n,): the true map, flat, C order
    rows: int
    cols: int
    radius: int  # sensor radius (Chebyshev), 0 .. rows + cols (a larger one senses as much)
    limit: int  # at most this many moves; -1: no limit
    every_change: bool  # plan after every change of the known map (replan="change")
    corner: int  # a CornerRule code (the plan's legality, replan="path")
    step_cost: int  # a StepCost code (the travelled cost's diagonal moves)


@njit(inline="always")
def _loop_buffers(d, robot):
    """A loop's buffers: the changed cells of one sensing and their new states (room for
    a whole sensor window, or the 3 cells a move reads), the trajectory (``robot``
    first) and the expansions per plan; the last two grow as needed (``_append``)."""
    width = 2 * min(d.radius, d.rows + d.cols) + 1  # (a window never holds more cells)
    out = np.empty(max(3, min(width * width, d.rows * d.cols)), dtype=np.int64)
    vals = np.empty(out.shape[0], dtype=np.uint8)
    traj = np.empty(64, dtype=np.int64)
    traj[0] = robot
    return out, vals, traj, np.empty(16, dtype=np.int64)


@njit(inline="always")
def _halt(status, d, nt):
    """Why the robot stops before its next move, its plan's ``status`` and its ``nt``
    trajectory cells given: UNREACHABLE or FAILED (no plan), MAX_STEPS, or REACHED if it
    goes on."""
    if status != FOUND:
        return UNREACHABLE if status == NOT_FOUND else FAILED
    if d.limit >= 0 and nt - 1 >= d.limit:
        return MAX_STEPS
    return REACHED


@njit(inline="always")
def _count_move(d, a, b, cols, straight, diagonal):
    """The travelled moves' counts after the move ``a -> b``: a diagonal under octile
    steps counts as diagonal, every other move as straight (it costs 1)."""
    if _is_diagonal(a, b, cols) and d.step_cost == StepCost.OCTILE:
        return straight, diagonal + 1
    return straight + 1, diagonal


@njit(inline="always")
def _sense_cell(true, known, s, out, vals, k):
    """Copy the true state of cell ``s`` into ``known``; if it changed, record it as the
    ``k``-th change (``out``, ``vals``). Returns the number of changes recorded."""
    v = np.uint8(true[s])
    if known[s] != v:
        known[s] = v
        out[k] = s
        vals[k] = v
        k += 1
    return k


@njit(inline="always")
def _sense_disk(d, true, known, cell, out, vals):
    """Copy the true state of the cells within Chebyshev ``d.radius`` of ``cell`` into
    ``known`` (bytes); the changed ones, row by row, into ``out[:k]`` and their new
    state into ``vals[:k]``. Returns k."""
    cols = d.cols
    r = cell // cols
    c = cell % cols
    k = 0
    for y in range(max(r - d.radius, 0), min(r + d.radius + 1, d.rows)):
        for x in range(max(c - d.radius, 0), min(c + d.radius + 1, cols)):
            k = _sense_cell(true, known, y * cols + x, out, vals, k)
    return k


@njit(inline="always")
def _sense_move(d, true, known, a, b, out, vals):
    """:func:`_sense_disk` of the cells the move ``a -> b`` reads: ``b``, and for a
    diagonal the two cells beside it (in this order, as navigate's ``_move_cells``)."""
    cols = d.cols
    ar, ac, br, bc = a // cols, a % cols, b // cols, b % cols
    k = _sense_cell(true, known, b, out, vals, 0)
    if ar != br and ac != bc:
        k = _sense_cell(true, known, br * cols + ac, out, vals, k)
        k = _sense_cell(true, known, ar * cols + bc, out, vals, k)
    return k


@njit(inline="always")
def _route_ok(known, cols, route, lo, hi, corner):
    """Whether the route's cells ``route[lo:hi]`` are free on ``known`` and each of its
    diagonal moves passes its corner under ``corner`` (navigate's ``plan_valid``; a
    move's legality does not depend on its direction)."""
    for i in range(lo, hi):
        if known[route[i]]:
            return False
    if corner == CornerRule.ALLOWED:
        return True
    for i in range(lo, hi - 1):
        a = route[i]
        b = route[i + 1]
        ar, ac, br, bc = a // cols, a % cols, b // cols, b % cols
        if ar != br and ac != bc:
            u = known[br * cols + ac]
            v = known[ar * cols + bc]
            if (u and v) if corner == CornerRule.IF_ONE_FREE else (u or v):
                return False
    return True


@njit(inline="always")
def _append(buf, count, value):
    """``buf`` with ``value`` at ``count`` (doubled first when full)."""
    if count == buf.shape[0]:
        grown = np.empty(2 * count, dtype=np.int64)
        for i in range(count):
            grown[i] = buf[i]
        buf = grown
    buf[count] = value
    return buf


@njit(inline="always")
def _trajectory(traj, nt, cols):
    """The visited flat cells ``traj[:nt]`` as (row, col) rows."""
    out = np.empty((nt, 2), dtype=np.int64)
    for i in range(nt):
        out[i, 0] = traj[i] // cols
        out[i, 1] = traj[i] % cols
    return out


@njit(inline="always")
def _is_diagonal(a, b, cols):
    return a // cols != b // cols and a % cols != b % cols


@njit(inline="always")
def _dstar_plan(field, rule, ends, heap, trail, togo, m):
    """D* Lite's plan (:func:`~astar_study.kernels.dstar.plan` without the path array):
    (expanded, status, trail, togo, m); the route is ``trail[:m]``, goal first."""
    counts = compute(field, rule, ends, heap)
    status, _, _, trail, togo, m = _new_trail(_field_pointers(field), Rule(*rule),
                                              ends_of(ends, field[3]), trail, togo, m)
    return counts[0], status, trail, togo, m


@njit(inline="always")
def take_changes(f, r, kh, ends, last, out, vals, k):
    """What D* Lite does with the ``k`` changes of one sensing (cells ``out[:k]``, new
    states ``vals[:k]``, already in the known map): k_m += h(s_last, s_start) where the
    robot (``ends``' target) moved since ``last`` (Fig. 4, before the edge updates),
    then the changed cells' 3 x 3 blocks requeued. ``f``, ``r``, ``kh``: the field's
    pointers, the Rule, the heap's pointers. Returns (k_m, its counts, the new s_last,
    whether some cell was freed)."""
    source, robot, km, kmc = ends
    cols = f.cols
    if last != robot:
        hs, hd = heuristic_counts(r.heuristic, last // cols, last % cols, robot // cols,
                                  robot % cols)
        km += octile_value(hs, hd) * r.h_scale
        kmc += (hs << 32) | hd
    now = ends_of((source, robot, km, kmc), cols)
    freed = False
    for j in range(k):
        _requeue_block(f, r, now, kh, out[j])
        freed = freed or vals[j] == 0
    return km, kmc, robot, freed


@njit(**JIT)
def dstar_drive(field, rule, ends, heap, trail_state, drive):
    """A whole run with D* Lite, the planner built (:func:`~.dstar.initialize`, on the
    known map after the first sensing) but not yet planned.

    Parameters
    ----------
    field, rule, ends, heap
        As :func:`~astar_study.kernels.dstar.plan` takes them (exact values: no
        costmap); ``ends`` with the robot's cell as the target. ``field``'s map is the
        robot's known map: the loop senses into it.
    trail_state : tuple
        (trail, togo, m) of the planner (:func:`~astar_study.kernels.dstar.plan`).
    drive : tuple
        The fields of :class:`Drive`.

    Returns
    -------
    tuple
        (how it ended: :data:`REACHED`, :data:`UNREACHABLE`, :data:`MAX_STEPS`, or
        :data:`FAILED` where the g values did not lead to the goal; trajectory (k, 2);
        straight and diagonal moves; expanded per plan; the planner's new state:
        trail, togo, m, k_m, its counts, the robot's cell).
    """
    f = _field_pointers(field)
    kh = _heap_pointers(heap)
    r = Rule(*rule)
    d = Drive(*drive)
    source, robot, km, kmc = ends
    trail, togo, m = trail_state
    cols = d.cols
    out, vals, traj, expanded = _loop_buffers(d, robot)
    nt = 1
    last = robot
    e, status, trail, togo, m = _dstar_plan(field, rule, (source, robot, km, kmc), heap,
                                            trail, togo, m)
    expanded[0] = e
    nplans = 1
    i = 0  # the robot's place on the route: it stands on trail[m - 1 - i]
    straight = 0
    diagonal = 0
    how = REACHED
    while robot != source:
        how = _halt(status, d, nt)
        if how != REACHED:
            break
        nxt = trail[m - 2 - i]
        k = 0
        if d.radius == 0:
            k = _sense_move(d, d.true, f.blocked, robot, nxt, out, vals)
        if k == 0:  # the move is legal on the true map: make it
            straight, diagonal = _count_move(d, robot, nxt, cols, straight, diagonal)
            robot = nxt
            i += 1
            traj = _append(traj, nt, robot)
            nt += 1
            k = _sense_disk(d, d.true, f.blocked, robot, out, vals)
            if k == 0:
                continue
        km, kmc, last, freed = take_changes(f, r, kh, (source, robot, km, kmc), last, out,
                                            vals, k)
        if d.every_change or freed or not _route_ok(f.blocked, cols, trail, 0, m - i,
                                                    d.corner):
            e, status, trail, togo, m = _dstar_plan(field, rule, (source, robot, km, kmc),
                                                    heap, trail, togo, m)
            expanded = _append(expanded, nplans, e)
            nplans += 1
            i = 0
    return (how, _trajectory(traj, nt, cols), straight, diagonal, expanded[:nplans].copy(),
            trail, togo, m, km, kmc, robot)


@njit(inline="always")
def _search_plan(search_fn, query, rule, cells, stamp, open_list, queues, route):
    """One search from scratch (``query``: the known map and the robot's cell): (status,
    expanded, route (flat path, robot first) and its length, the next stamp base, the
    open list). No search where the known map blocks the goal (not found, 0 expanded:
    navigate's FromScratch)."""
    known, rows, cols, start, goal = query
    if known[goal]:
        return NOT_FOUND, np.int64(0), route, np.int64(0), stamp, open_list
    res, stamp, open_list = search_in_room(search_fn, query, rule, cells, stamp, open_list,
                                           None, queues, None)
    if res.path.shape[1] == 0:  # an exception inside a call through an address
        return np.int64(-1), np.int64(0), route, np.int64(0), stamp, open_list
    stamp = restamp(Cells(*cells).mark, stamp)
    k = res.path.shape[0]
    if k > route.shape[0]:
        route = np.empty(max(k, 2 * route.shape[0]), dtype=np.int64)
    for j in range(k):
        route[j] = res.path[j, 0] * cols + res.path[j, 1]
    return np.int64(res.status), np.int64(res.expanded), route, np.int64(k), stamp, open_list


@njit(**JIT)
def search_drive(search_fn, query, rule, cells, base, open_list, queues, drive):
    """A whole run replanning from scratch with ``search_fn`` (:func:`best_first`, or its
    first-class function: :func:`astar_study.batch.search_function`) on the known map.

    ``query`` is best_first's (the known map, flat, which the loop senses into; rows,
    cols; the robot's first cell; the goal), ``rule``, ``cells``, ``base``,
    ``open_list`` and ``queues`` (``(heap, bucket, layered)``) as :func:`best_first` and
    :func:`~astar_study.kernels.batch.repeat_search` take them, ``drive`` the fields of
    :class:`Drive`. Returns (how it ended, as :func:`dstar_drive`'s, :data:`FAILED` for
    a parent cycle or an exception in the search; trajectory (k, 2); straight and
    diagonal moves; expanded per plan; the next stamp base; the heap arrays)."""
    d = Drive(*drive)
    known, rows, cols, robot, goal = query
    kn = pointer_as(known, np.uint8)
    out, vals, traj, expanded = _loop_buffers(d, robot)
    nt = 1
    route = np.empty(64 + 2 * (rows + cols), dtype=np.int64)
    status, e, route, length, stamp, open_list = _search_plan(
        search_fn, (known, rows, cols, robot, goal), rule, cells, base, open_list, queues,
        route)
    expanded[0] = e
    nplans = 1
    i = 0  # the robot stands on route[i]
    straight = 0
    diagonal = 0
    how = REACHED
    while robot != goal:
        how = _halt(status, d, nt)
        if how != REACHED:
            break
        nxt = route[i + 1]
        k = 0
        if d.radius == 0:
            k = _sense_move(d, d.true, kn, robot, nxt, out, vals)
        if k == 0:
            straight, diagonal = _count_move(d, robot, nxt, cols, straight, diagonal)
            robot = nxt
            i += 1
            traj = _append(traj, nt, robot)
            nt += 1
            k = _sense_disk(d, d.true, kn, robot, out, vals)
            if k == 0:
                continue
        freed = False
        for j in range(k):
            freed = freed or vals[j] == 0
        if d.every_change or freed or not _route_ok(kn, cols, route, i, length, d.corner):
            status, e, route, length, stamp, open_list = _search_plan(
                search_fn, (known, rows, cols, robot, goal), rule, cells, stamp, open_list,
                queues, route)
            expanded = _append(expanded, nplans, e)
            nplans += 1
            i = 0
    if status == PARENT_CYCLE:
        how = FAILED
    return (how, _trajectory(traj, nt, cols), straight, diagonal, expanded[:nplans].copy(),
            stamp, open_list[:4])
