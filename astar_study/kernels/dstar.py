"""Incremental search: LPA* and D* Lite, one kernel family.

Lifelong Planning A* (S. Koenig, M. Likhachev and D. Furcy, Artificial Intelligence 155,
2004) keeps, per cell, g (its distance from a *source*, as last expanded) and rhs (its
one-step lookahead)::

    rhs(s) = 0 at the source, else min over neighbours s' of c(s, s') + g(s')

and a queue of the locally inconsistent cells (g != rhs), keyed::

    key(s) = [min(g(s), rhs(s)) + h(s, target) + k_m ;  min(g(s), rhs(s))]

When cells change it re-expands only the cells whose distance changed and that can
matter for the *target*. D* Lite (S. Koenig and M. Likhachev, "Fast Replanning for
Navigation in Unknown Terrain", IEEE T-RO 21(3), 2005, Fig. 4: the optimised version)
is LPA* with the goal as source and the robot as target, so that the g values stay valid
as the robot moves; the key modifier k_m (the sum of h(s_last, s_start) over the robot's
moves between replans) keeps every queued key a lower bound of its current key, which
the search checks lazily on pop (``k_old < k_new``: re-key, do not expand).

``c(s, s')`` is the cost of the robot's move s -> s' under D* Lite (``toward``: rhs
looks toward the goal) and of s' -> s under LPA* (rhs looks back at the start); the two
differ only on a costmap priced by the cell entered. A move is infinite when either cell
is blocked or the corner rule forbids it (the A* kernel's table of legal moves,
:data:`~astar_study.kernels.moves.MOVES`, symmetric in the move's direction); so a
blocked source (D* Lite's goal) keeps rhs = 0, but no neighbour can use it.

Exact keys. The search's correctness argument compares keys exactly: a tie of k1
broken by k2 decides whether a cell is expanded before the search stops, and the heap's
order decides which cell the stop test sees. Float sums of 1 and sqrt 2 break exact ties
by rounding (1 + 7.2426... + 2 against 8.2426... + 2), and a search that stops on a key
one ulp too small leaves the target's value stale: a wrong cost, not a slower search.
So without a costmap (``Rule.exact``) g, rhs and k_m are kept as move counts (unit and
diagonal moves, packed in an int64 as :func:`~astar_study.kernels.moves.pack_counts`
does; ``Field.gc``, ``Field.rc``; -1 for infinity), and every g, rhs and key is the one
float :func:`~astar_study.kernels.moves.octile_value` of its counts, whose order is the
exact order (that function's docstring): equal costs are equal floats. The heuristic
must then be a sum of moves (every kind but Euclidean). On a costmap the values are
float sums of the cell costs, which no counts represent; the stop test is then widened
to every key whose k1 ties the target's within a relative :data:`KEY_TOL` (expanding an
inconsistent cell is never wrong, only work), which the tests check on costmaps with
many exact ties (uniform costs).

The queue is the keyed heap of :mod:`.keyed` (:class:`~astar_study.kernels.keyed.KeyedHeap`).

Reading the path. After a search the path is the walk from the target that moves to the
neighbour of least c + g. A robot replans every step, and most of its path stays: the
last path is kept as the *trail* (its cells from the source, their costs to the source,
``Field.onpath`` their indices), and a new walk stops at the first trail cell whose g
still equals its cost along the trail and near which no cell changed since (``update``
records the smallest such index in ``Field.meta``): the trail's rest is then still legal
and costs that cell's distance, so it is a shortest path (:func:`_walk`). On a costmap
no trail is kept.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from ..conventions import StepCost
from .jit import (
    FOUND,
    INNER,
    JIT,
    NOT_FOUND,
    cell_cost,
    costs_pointer,
    has_costs,
    pointer,
    pointer_as,
    trailing_zeros,
)
from .keyed import (
    keyed_clear,
    keyed_key,
    keyed_pointers,
    keyed_push,
    keyed_remove,
    keyed_top,
    keyed_update,
)
from .moves import (
    CONN4_BITS,
    DC8,
    DR8,
    MOVES,
    SQRT2,
    heuristic,
    heuristic_counts,
    move_cost,
    octile_value,
    step_cost,
    unpack_counts,
)

INF = math.inf
#: read_plan's status when the g values do not lead from the target to the source (a
#: bug, never expected: the kernel's invariants make every step lower g).
BROKEN = np.int64(-2)
#: The packed counts of an infinite value.
NO_COUNTS = np.int64(-1)
#: Relative tolerance of the stop test on a costmap (:func:`_before_target`).
KEY_TOL = 1e-9


class Field(NamedTuple):
    """The known map and the search's values (plain tuples across the boundary)."""

    blocked: np.ndarray  # bool (n,): the known map, flat, C order
    costs: np.ndarray  # float64 (n,) cell costs, or None (every move its step cost)
    rows: int
    cols: int
    g: np.ndarray  # float64 (n,)
    rhs: np.ndarray  # float64 (n,)
    gc: np.ndarray  # int64 (n,): g as packed move counts (Rule.exact; else 1 cell, unused)
    rc: np.ndarray  # int64 (n,): rhs as packed move counts (the same)
    onpath: np.ndarray  # int32 (n,): the cell's index on the trail (the last path, from
    #                     the source), or -1 (Rule.exact; else 1 cell, unused: _walk)
    meta: np.ndarray  # int64 (2,): the smallest and the largest trail index near a cell
    #                   changed since the last plan, or CLEAN and -1 (update, plan)


class Rule(NamedTuple):
    """The conventions' codes and the search's direction."""

    connectivity: int  # 4 or 8
    step_cost: int  # a StepCost code
    heuristic: int  # a Heuristic code (consistent for these moves: replanning.py checks)
    corner: int  # a CornerRule code
    toward: bool  # True: D* Lite (c(s, s') is the move s -> s'); False: LPA*
    mean: bool  # costmap priced by the mean of the two cells (CostRule.MEAN)
    h_scale: float  # factor on h: the smallest cell cost (1.0 without costs)
    exact: bool  # values as move counts (no costmap; module docstring)


class Ends(NamedTuple):
    """The search's end points and key modifier."""

    source: int  # rhs = 0 here: D* Lite's goal, LPA*'s start
    target: int  # the cell whose distance is wanted: D* Lite's robot, LPA*'s goal
    km: float  # D* Lite's key modifier (0 for LPA*)
    kmc: int  # the same as packed move counts (Rule.exact)
    trow: int  # the target's row and column (every key's h is toward it)
    tcol: int


@njit(inline="always")
def ends_of(ends, cols):
    """The :class:`Ends` of the plain tuple ``ends`` (source, target, km, kmc) on a map of
    ``cols`` columns."""
    source, target, km, kmc = ends
    return Ends(source, target, km, kmc, target // cols, target % cols)


@njit(inline="always")
def _field_pointers(field):
    """The :class:`Field` of the data pointers of the plain tuple ``field`` (jit.pointer
    says why: the helpers below get many arrays per call, each a reference count
    otherwise), the map's bools read as bytes. The caller keeps the arrays alive."""
    blocked, costs, rows, cols, g, rhs, gc, rc, onpath, meta = field
    return Field(pointer_as(blocked, np.uint8), costs_pointer(costs), rows, cols, pointer(g),
                 pointer(rhs), pointer(gc), pointer(rc), pointer(onpath), pointer(meta))


@njit(inline="always")
def _heap_pointers(heap):
    """The :class:`~astar_study.kernels.queues.KeyedPointers` of ``heap``."""
    return keyed_pointers(heap)


@njit(inline="always")
def _value(counts):
    """The float of packed move counts (infinite for NO_COUNTS)."""
    if counts < 0:
        return INF
    straight, diagonal = unpack_counts(counts)
    return octile_value(straight, diagonal)


@njit(inline="always")
def _legal(f, rule, s):
    """The moves out of cell ``s`` that are legal on the known map, as bits k of DR8 /
    DC8 order (with 4 neighbours only the orthogonal ones, CONN4_BITS): into a free cell
    of the grid, past its corner as the corner rule allows, from a free ``s`` (none from
    a blocked one). The same table as the A* kernel's (moves.MOVES). A move is legal
    exactly when its reverse is, so these are also the moves into ``s``."""
    if f.blocked[s]:
        return np.int64(0)
    rows, cols = f.rows, f.cols
    r = s // cols
    c = s % cols
    bu = f.blocked
    if r > 0 and r < rows - 1 and c > 0 and c < cols - 1:
        up = s - cols
        dn = s + cols
        ob = (np.int64(bu[up - 1]) | (np.int64(bu[up]) << 1) | (np.int64(bu[up + 1]) << 2)
              | (np.int64(bu[s - 1]) << 3) | (np.int64(bu[s + 1]) << 4)
              | (np.int64(bu[dn - 1]) << 5) | (np.int64(bu[dn]) << 6)
              | (np.int64(bu[dn + 1]) << 7))
    else:
        ob = np.int64(0)
        for k in range(8):
            yr = r + DR8[k]
            yc = c + DC8[k]
            if yr < 0 or yr >= rows or yc < 0 or yc >= cols or bu[yr * cols + yc]:
                ob |= np.int64(1) << k
    bits = np.int64(MOVES[rule.corner, ob])
    return bits if rule.connectivity == 8 else bits & CONN4_BITS


@njit(inline="always")
def _through(f, rule, s, k, gt, gtc):
    """c(s, s') + g(s') for the legal move k (DR8 / DC8) from s to s' whose g is ``gt``
    (counts ``gtc``): (value, packed counts; NO_COUNTS unless exact). c is the step cost,
    on a costmap times the cells' costs in the robot's direction (module docstring)."""
    if gt == INF:
        return INF, NO_COUNTS
    dr = DR8[k]
    dc = DC8[k]
    if rule.exact:
        diagonal = rule.step_cost == StepCost.OCTILE and dr != 0 and dc != 0
        c = gtc + (np.int64(1) if diagonal else np.int64(1) << 32)
        return _value(c), c
    step = step_cost(rule.step_cost, dr, dc)
    cp = f.costs  # a costmap (without one it is None, and cell_cost's constant 1.0
    t = s + dr * f.cols + dc  # keeps this branch, never taken, typed)
    if rule.toward:  # the robot moves s -> t
        return move_cost(step, cell_cost(cp, s), cell_cost(cp, t), rule.mean) + gt, NO_COUNTS
    return move_cost(step, cell_cost(cp, t), cell_cost(cp, s), rule.mean) + gt, NO_COUNTS


@njit(inline="always")
def _via(f, rule, s, k):
    """c(s, s') + g(s') for the legal move k from s (:func:`_through`)."""
    t = s + DR8[k] * f.cols + DC8[k]
    return _through(f, rule, s, k, f.g[t], f.gc[t] if rule.exact else NO_COUNTS)


@njit(inline="always")
def _key(f, rule, ends, s):
    """key(s) as (k1, k2) (module docstring)."""
    if f.g[s] <= f.rhs[s]:
        k2 = f.g[s]
        kc = f.gc[s] if rule.exact else NO_COUNTS
    else:
        k2 = f.rhs[s]
        kc = f.rc[s] if rule.exact else NO_COUNTS
    if k2 == INF:
        return INF, INF
    cols = f.cols
    r, c, tr, tc = s // cols, s % cols, ends.trow, ends.tcol
    if rule.exact:
        hs, hd = heuristic_counts(rule.heuristic, r, c, tr, tc)
        ks, kd = unpack_counts(kc)
        ms, md = unpack_counts(ends.kmc)
        return octile_value(ks + hs + ms, kd + hd + md), k2
    h = heuristic(rule.heuristic, r, c, tr, tc) * rule.h_scale
    return k2 + h + ends.km, k2


@njit(inline="always")
def _best_rhs(f, rule, s):
    """min over neighbours s' of c(s, s') + g(s'), its counts (the rhs of a cell that is
    not the source) and the move k to that s' (-1 if every one is infinite); the first
    in neighbour order among equals."""
    best = INF
    bestc = NO_COUNTS
    bestk = np.int64(-1)
    moves = _legal(f, rule, s)
    while moves != 0:
        k = trailing_zeros(moves)
        moves &= moves - 1
        v, vc = _via(f, rule, s, k)
        if v < best:
            best = v
            bestc = vc
            bestk = np.int64(k)
    return best, bestc, bestk


@njit(inline="always")
def _set_rhs(f, rule, s, v, vc):
    f.rhs[s] = v
    if rule.exact:
        f.rc[s] = vc


@njit(inline="always")
def _update_vertex(f, rule, ends, kh, u):
    """UpdateVertex(u) of Fig. 4: queue u with its key while g(u) != rhs(u), else take it
    out. Returns 1 for an insertion, 2 for a key update, 0 otherwise.

    A queued u whose key grew keeps its old key: a queued key need only be a lower bound
    of the cell's key, as k_m makes it anyway (:func:`compute` re-keys a popped cell
    whose key is stale instead of expanding it), so the cells expanded are the same,
    in the same order, and a cell that never reaches the top is never moved down."""
    if f.g[u] != f.rhs[u]:
        k1, k2 = _key(f, rule, ends, u)
        if kh.pos[u] >= 0:
            q1, q2 = keyed_key(kh, u)
            if _less(k1, k2, q1, q2):
                keyed_update(kh, u, k1, k2)
                return 2
            return 0
        keyed_push(kh, u, k1, k2)
        return 1
    if kh.pos[u] >= 0:
        keyed_remove(kh, u)
    return 0


@njit(inline="always")
def _less(a1, a2, b1, b2):
    return a1 < b1 or (a1 == b1 and a2 < b2)


@njit(inline="always")
def _before_target(exact, a1, a2, b1, b2):
    """Whether the queue's least key (a1, a2) keeps the search going against the
    target's (b1, b2): a < b where the keys are exact; on a costmap also every k1 within
    a relative :data:`KEY_TOL` of b1 (module docstring)."""
    if exact or b1 == INF:
        return _less(a1, a2, b1, b2)
    return a1 <= b1 + KEY_TOL * max(1.0, abs(b1))


@njit(**JIT)
def initialize(field, rule, ends, heap):
    """Initialize() of Fig. 4: every g and rhs infinite, rhs(source) = 0, the source
    alone in the (emptied) queue."""
    f = _field_pointers(field)
    kh = _heap_pointers(heap)
    ends = ends_of(ends, field[3])
    rule = Rule(*rule)
    for i in range(field[4].shape[0]):
        f.g[i] = INF
        f.rhs[i] = INF
    for i in range(field[6].shape[0]):
        f.gc[i] = NO_COUNTS
        f.rc[i] = NO_COUNTS
        f.onpath[i] = -1
    f.meta[0] = CLEAN
    f.meta[1] = -1
    keyed_clear(kh)
    _set_rhs(f, rule, ends.source, 0.0, np.int64(0))
    _update_vertex(f, rule, ends, kh, np.int64(ends.source))


@njit(**JIT)
def compute(field, rule, ends, heap):
    """ComputeShortestPath() of Fig. 4 (optimised), toward ``ends.target``.

    Returns (expanded, generated, pushes, reopened): cells expanded (over- and
    underconsistent), queue insertions, insertions and key changes, underconsistent
    expansions (a cell whose g had settled put back into the queue)."""
    f = _field_pointers(field)
    rule = Rule(*rule)
    ends = ends_of(ends, field[3])
    kh = _heap_pointers(heap)
    g, rhs = f.g, f.rhs
    cols = f.cols
    target = np.int64(ends.target)
    source = np.int64(ends.source)
    expanded = 0
    generated = 0
    pushes = 0
    reopened = 0
    t1, t2 = _key(f, rule, ends, target)
    tg, trhs = g[target], rhs[target]  # the target's key changes only with these
    while kh.size[0] > 0:
        if g[target] != tg or rhs[target] != trhs:
            t1, t2 = _key(f, rule, ends, target)
            tg, trhs = g[target], rhs[target]
        top1, top2, u = keyed_top(kh)
        if not (_before_target(rule.exact, top1, top2, t1, t2) or rhs[target] > g[target]):
            break
        n1, n2 = _key(f, rule, ends, u)
        if _less(top1, top2, n1, n2):  # a stale key (k_m grew since): re-key, no expansion
            keyed_update(kh, u, n1, n2)
            pushes += 1
            continue
        expanded += 1
        if g[u] > rhs[u]:  # overconsistent: g settles
            g[u] = rhs[u]
            if rule.exact:
                f.gc[u] = f.rc[u]
            keyed_remove(kh, u)
            moves = _legal(f, rule, u)  # (the moves into u: the reverses of these)
            while moves != 0:
                k = trailing_zeros(moves)
                moves &= moves - 1
                s = u + DR8[k] * cols + DC8[k]
                if s == source:
                    continue
                v, vc = _via(f, rule, s, 7 - k)  # 7 - k: the reverse move (DR8 order)
                if v < rhs[s]:
                    _set_rhs(f, rule, s, v, vc)
                    kind = _update_vertex(f, rule, ends, kh, s)
                    generated += np.int64(kind == 1)
                    pushes += np.int64(kind != 0)
        else:  # underconsistent: g goes to infinity, and what relied on it is recomputed
            g_old = g[u]
            g_oldc = f.gc[u] if rule.exact else NO_COUNTS
            g[u] = INF
            if rule.exact:
                f.gc[u] = NO_COUNTS
            reopened += 1
            moves = _legal(f, rule, u)
            while moves != 0:
                k = trailing_zeros(moves)
                moves &= moves - 1
                s = u + DR8[k] * cols + DC8[k]
                if s == source or rhs[s] == INF:
                    continue
                v, _ = _through(f, rule, s, 7 - k, g_old, g_oldc)
                if rhs[s] == v:  # s relied on u (the same sum, computed again: exact)
                    v, vc, _ = _best_rhs(f, rule, s)
                    _set_rhs(f, rule, s, v, vc)
                    kind = _update_vertex(f, rule, ends, kh, s)
                    generated += np.int64(kind == 1)
                    pushes += np.int64(kind != 0)
            kind = _update_vertex(f, rule, ends, kh, u)  # (rhs(u) does not use g(u))
            generated += np.int64(kind == 1)
            pushes += np.int64(kind != 0)
    return expanded, generated, pushes, reopened


@njit(**INNER)
def _next_cell(f, rule, cur):
    """The neighbour s' of ``cur`` of least c(cur, s') + g(s') (the first in neighbour
    order among equals), or -1 if every one is infinite."""
    _, _, k = _best_rhs(f, rule, cur)
    if k < 0:
        return np.int64(-1)
    return cur + DR8[k] * f.cols + DC8[k]


@njit(inline="always")
def _move_of(d, cols):
    """(dr, dc) of the move between two neighbouring cells whose flat ids differ by
    ``d`` on a map of ``cols`` >= 3 columns: d = dr cols + dc with dr, dc in -1 .. 1,
    which only one such pair gives when cols >= 3 (no division)."""
    dr = np.int64(0)
    if d >= cols - 1:
        dr = np.int64(1)
    elif d <= 1 - cols:
        dr = np.int64(-1)
    return dr, d - dr * cols


@njit(inline="always")
def _step_counts(rule, a, b, cols):
    """Packed move counts of the move a -> b (flat ids of neighbours)."""
    if cols >= 3:  # (:func:`_move_of`: a diagonal changes the id by cols +- 1)
        d = abs(b - a)
        diagonal = d != 1 and d != cols
    else:
        diagonal = a // cols != b // cols and a % cols != b % cols
    diagonal = diagonal and rule.step_cost == StepCost.OCTILE
    return np.int64(1) if diagonal else np.int64(1) << 32


#: Trail.meta[0] where no cell of the trail is near a change.
CLEAN = np.int64(1) << 62


@njit(**INNER)
def _walk(f, rule, ends, trail, togo, m, clean_below, dirty_above):
    """Walk from the target along :func:`_next_cell` until the source, or, where the
    values are exact, until a cell ``trail[j]`` of the last path (``f.onpath`` maps a
    cell to j, -1 elsewhere) whose g still equals ``togo[j]``, its cost to the source
    along the trail, with ``j < clean_below`` (no move of ``trail[:j + 1]`` is near a
    cell changed since: those moves are all still legal). The trail's rest then costs
    what it did, which is the cell's distance now: it is a shortest path from there.

    The target's end of the trail is kept the same way: where the target is
    ``trail[jt]`` and its distance is still ``togo[jt]``, the moves of ``trail[q:jt +
    1]``, ``q = dirty_above + 1`` (the largest trail index near a change, plus one),
    are all still legal and cost what they did; where ``trail[q]``'s g is still
    ``togo[q]`` too, that piece is a shortest path to ``trail[q]`` (its cost is the
    target's distance less ``trail[q]``'s), and the walk starts at ``trail[q]``.

    Returns (status, the walk's cells from its start, their count, j or -1, q or -1
    where the walk starts at the target, jt)."""
    n = f.rows * f.cols
    target = np.int64(ends.target)
    source = np.int64(ends.source)
    buf = np.empty(min(n, 64 + 2 * (f.rows + f.cols)), dtype=np.int64)  # doubled when full
    cur = target
    q = np.int64(-1)
    jt = np.int64(-1)
    if rule.exact and m > 0 and dirty_above >= 0:
        jt = np.int64(f.onpath[target])
        if jt > dirty_above + 1 and togo[jt] == f.rc[target]:
            if f.gc[trail[dirty_above + 1]] == togo[dirty_above + 1]:
                q = dirty_above + 1
                cur = trail[q]
    buf[0] = cur
    count = 1
    while cur != source:
        if rule.exact and m > 0:
            j = np.int64(f.onpath[cur])
            # the cell's distance: rhs at the target (which may stop overconsistent),
            # g on the walk's other cells (the walk is a shortest path: their g is exact)
            here = f.rc[cur] if cur == target else f.gc[cur]
            if j >= 0 and j < clean_below and togo[j] == here:
                return FOUND, buf, count, j, q, jt
        cur = _next_cell(f, rule, cur)
        if cur < 0 or count >= n:
            return BROKEN, buf, count, np.int64(-1), q, jt
        if count == buf.shape[0]:
            grown = np.empty(min(n, 2 * count), dtype=np.int64)
            for i in range(count):
                grown[i] = buf[i]
            buf = grown
        buf[count] = cur
        count += 1
    return FOUND, buf, count, np.int64(-1), q, jt


@njit(**INNER)
def _retrail(f, rule, trail, togo, m, buf, count, j, q, jt):
    """The new trail (source first): ``trail[:j + 1]`` kept (j = -1: none), then the
    walk ``buf[:count]`` from its end back to its start (``buf[count - 1]`` is
    ``trail[j]`` where j >= 0, the source otherwise), with the costs to the source
    (``togo``) and ``f.onpath`` updated; then, where the walk started at ``trail[q]``
    (q >= 0: ``buf[0]``), the kept piece ``trail[q:jt + 1]`` up to the target
    ``trail[jt]``, moved to follow the walk, its costs unchanged (:func:`_walk`). The
    old trail's other cells leave it. Returns (trail, togo, length), the arrays grown
    where they lacked room."""
    cols = f.cols
    keep = q >= 0
    for i in range((jt + 1) if keep else (j + 1), m):
        f.onpath[trail[i]] = -1
    if keep:
        for i in range(j + 1, q):
            f.onpath[trail[i]] = -1
    first = 1 if j >= 0 else 0  # buf[count - 1] is trail[j], kept
    last = 1 if keep else 0  # buf[0] is trail[q], moved with the kept piece
    walked = count - first - last  # the walk's cells written between
    at_piece = j + 1 + walked  # where trail[q] goes
    size = at_piece + (jt - q + 1) if keep else at_piece
    if size > trail.shape[0]:
        cap = max(size, 2 * trail.shape[0])
        grown = np.empty(cap, dtype=np.int64)
        grown_togo = np.empty(cap, dtype=np.int64)
        for i in range(m):
            grown[i] = trail[i]
            grown_togo[i] = togo[i]
        trail = grown
        togo = grown_togo
    if keep:  # move the kept piece first (its old place may overlap the walk's new one)
        shift = at_piece - q
        if shift > 0:
            for i in range(jt, q - 1, -1):
                trail[i + shift] = trail[i]
                togo[i + shift] = togo[i]
                f.onpath[trail[i]] = i + shift
        elif shift < 0:
            for i in range(q, jt + 1):
                trail[i + shift] = trail[i]
                togo[i + shift] = togo[i]
                f.onpath[trail[i]] = i + shift
    at = j + 1
    for i in range(count - 1 - first, last - 1, -1):
        cell = buf[i]
        trail[at] = cell
        togo[at] = 0 if at == 0 else togo[at - 1] + _step_counts(rule, trail[at - 1], cell,
                                                                  cols)
        f.onpath[cell] = at
        at += 1
    return trail, togo, size


@njit(**INNER)
def _new_trail(f, rule, ends, trail, togo, m):
    """The walk of :func:`_walk` after a search, kept as the new trail where the values
    are exact (the trail is dropped otherwise, and where no path was found), the trail
    then clean (``Field.meta``). Returns (status, the walk's cells from the target,
    their count, trail, togo, trail length): the path from the target is
    ``buf[:count]``, or with exact values the trail ``trail[:m]`` read backwards."""
    if f.rhs[ends.target] == INF:
        status, buf, count = NOT_FOUND, trail, np.int64(0)
        j = q = jt = np.int64(-1)
    else:
        status, buf, count, j, q, jt = _walk(f, rule, ends, trail, togo, m, f.meta[0],
                                             f.meta[1])
    if status != FOUND or not rule.exact:
        for i in range(m):  # the trail is dropped
            f.onpath[trail[i]] = -1
        m = 0
    else:
        trail, togo, m = _retrail(f, rule, trail, togo, m, buf, count, j, q, jt)
    f.meta[0] = CLEAN
    f.meta[1] = -1
    return status, buf, count, trail, togo, m


@njit(**INNER)
def _read_plan(f, rule, ends, costed, trail, togo, m):
    """The path after the search, from the robot's cell: the walk of :func:`_walk`
    (joined with the last path where it can), kept as the trail (exact values; on a
    costmap none is kept). Returns (status, path as (row, col) rows, its cost, its
    Euclidean length, trail, togo, trail length).

    The cost is added in the robot's direction (start to goal) as
    :func:`~astar_study.kernels.paths.read_path` adds it: move counts under the step
    cost (:func:`~astar_study.kernels.paths.path_metrics`' sums), or on a costmap
    (``costed``) the moves' costs in path order."""
    cols = f.cols
    status, buf, count, trail, togo, m = _new_trail(f, rule, ends, trail, togo, m)
    if status != FOUND:
        return status, np.empty((0, 2), dtype=np.int64), INF, INF, trail, togo, m
    size = m if rule.exact else count
    path = np.empty((size, 2), dtype=np.int64)
    straight = 0.0
    diagonal = 0.0
    cost = 0.0
    cp = f.costs
    r = c = prev = np.int64(0)
    for i in range(size):
        if rule.exact:  # the trail from the source: D* Lite reads it backwards
            cell = trail[size - 1 - i] if rule.toward else trail[i]
        else:  # the walk from the target: LPA* reads it backwards
            cell = buf[i] if rule.toward else buf[size - 1 - i]
        if i == 0 or cols < 3:
            nr = cell // cols
            nc = cell % cols
        else:  # (a division per cell costs more than the rest of the loop)
            dr, dc = _move_of(cell - prev, cols)
            nr = r + dr
            nc = c + dc
        path[i, 0] = nr
        path[i, 1] = nc
        if i > 0:
            dr = nr - r
            dc = nc - c
            if dr != 0 and dc != 0:
                diagonal += 1.0
            else:
                straight += 1.0
            if costed:
                cost += move_cost(step_cost(rule.step_cost, dr, dc), cell_cost(cp, prev),
                                  cell_cost(cp, cell), rule.mean)
        r = nr
        c = nc
        prev = cell
    if not costed:  # as path_metrics sums them
        cost = straight + (SQRT2 if rule.step_cost == StepCost.OCTILE else 1.0) * diagonal
    return FOUND, path, cost, straight + SQRT2 * diagonal, trail, togo, m


@njit(**JIT)
def plan(field, rule, ends, heap, trail, togo, m):
    """:func:`compute`, then the path (:func:`_read_plan`, from the trail of the last
    plan, ``trail[:m]`` and its costs to the source ``togo``), in one call: (the four
    counts of :func:`compute`, status, path, cost, length, trail, togo, m). The trail
    is then clean (``Field.meta``) until an update changes cells near it."""
    counts = compute(field, rule, ends, heap)
    f = _field_pointers(field)
    status, path, cost, length, trail, togo, m = _read_plan(
        f, Rule(*rule), ends_of(ends, field[3]), has_costs(field[1]), trail, togo, m)
    return counts, status, path, cost, length, trail, togo, m


#: :func:`update`'s statuses.
UPDATED, OUTSIDE, ROBOT_BLOCKED = 0, 1, 2


@njit(**JIT)
def update(field, rule, ends, heap, cells, blocked, robot, force):
    """Check, then apply, an update of the known map: ``cells`` (k, 2) (row, col), their
    new ``blocked`` values (k of them, or 1 for all).

    Returns (status, index): ``OUTSIDE`` and the first cell outside the map, or
    ``ROBOT_BLOCKED`` and the first that makes the cell ``robot`` (flat) an obstacle,
    and then nothing is applied; else ``UPDATED`` and the number of cells that changed.
    Those (all of them where ``force``: their costs did, written by the caller) are
    set, and the rhs of their 3 x 3 blocks recomputed and requeued (every move whose
    cost a cell changes, into it, out of it or past its corner, starts and ends in its
    block). The caller has updated k_m first (Fig. 4, before the edge updates)."""
    f = _field_pointers(field)
    rule = Rule(*rule)
    ends = ends_of(ends, field[3])
    kh = _heap_pointers(heap)
    rows, cols = f.rows, f.cols
    k = cells.shape[0]
    one = blocked.shape[0] == 1
    for i in range(k):
        r = cells[i, 0]
        c = cells[i, 1]
        if r < 0 or r >= rows or c < 0 or c >= cols:
            return OUTSIDE, i
        if r * cols + c == robot and blocked[0 if one else i]:
            return ROBOT_BLOCKED, i
    changed = np.empty(k, dtype=np.bool_)
    count = 0
    for i in range(k):
        x = cells[i, 0] * cols + cells[i, 1]
        v = np.uint8(blocked[0 if one else i])
        changed[i] = force or f.blocked[x] != v
        count += changed[i]
        f.blocked[x] = v
    for i in range(k):
        if changed[i]:
            _requeue_block(f, rule, ends, kh, cells[i, 0] * cols + cells[i, 1])
    return UPDATED, np.int64(count)


@njit(**INNER)
def _requeue_block(f, rule, ends, kh, x):
    """After cell ``x`` of the known map changed (written by the caller): recompute the
    rhs of its 3 x 3 block and requeue it (:func:`update`), and note the smallest trail
    index near it (``Field.meta``)."""
    rows, cols = f.rows, f.cols
    xr = x // cols
    xc = x % cols
    for r in range(max(xr - 1, 0), min(xr + 2, rows)):
        for c in range(max(xc - 1, 0), min(xc + 2, cols)):
            s = np.int64(r * cols + c)
            if rule.exact and f.onpath[s] >= 0:  # a move of the trail near the change
                f.meta[0] = min(f.meta[0], f.onpath[s])  # may have lost legality
                f.meta[1] = max(f.meta[1], f.onpath[s])
            if s == ends.source:
                continue  # (rhs 0 and g as they were: as consistent as it was)
            v, vc, _ = _best_rhs(f, rule, s)
            if v == f.rhs[s]:
                continue  # (its queue entry, if any, still holds a lower bound of its key)
            _set_rhs(f, rule, s, v, vc)
            _update_vertex(f, rule, ends, kh, s)
