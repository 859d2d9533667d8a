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
is blocked or the corner rule forbids it (:func:`~astar_study.kernels.moves.corner_ok`,
symmetric in the move's direction); so a blocked source (D* Lite's goal) keeps rhs = 0,
but no neighbour can use it.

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

The queue is the keyed heap of :mod:`.queues` (:class:`~astar_study.kernels.queues.KeyedHeap`).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from ..conventions import StepCost
from .jit import FOUND, INNER, JIT, NOT_FOUND, cell_cost, costs_pointer, has_costs
from .moves import (
    DC4,
    DC8,
    DR4,
    DR8,
    corner_ok,
    heuristic,
    heuristic_counts,
    move_cost,
    octile_value,
    pack_counts,
    step_cost,
    unpack_counts,
)
from .paths import path_metrics
from .queues import KeyedHeap, keyed_clear, keyed_push, keyed_remove, keyed_update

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


@njit(**INNER)
def _value(counts):
    """The float of packed move counts (infinite for NO_COUNTS)."""
    if counts < 0:
        return INF
    straight, diagonal = unpack_counts(counts)
    return octile_value(straight, diagonal)


@njit(**INNER)
def _edge(f, rule, s, sr, sc, dr, dc):
    """c(s, s') of rhs(s) through its neighbour s' = (sr + dr, sc + dc), in the grid."""
    cols = f.cols
    t = s + dr * cols + dc
    if f.blocked[s] or f.blocked[t]:
        return INF
    if not corner_ok(f.blocked, cols, sr, sc, dr, dc, rule.corner):
        return INF
    step = step_cost(rule.step_cost, dr, dc)
    if has_costs(f.costs):
        cp = costs_pointer(f.costs)
        if rule.toward:  # the robot moves s -> t
            return move_cost(step, cell_cost(cp, s), cell_cost(cp, t), rule.mean)
        return move_cost(step, cell_cost(cp, t), cell_cost(cp, s), rule.mean)
    return step


@njit(**INNER)
def _through(f, rule, s, sr, sc, dr, dc, gt, gtc):
    """c(s, s') + g(s') for the neighbour s' = (sr + dr, sc + dc) whose g is ``gt``
    (counts ``gtc``): (value, packed counts; NO_COUNTS unless exact)."""
    e = _edge(f, rule, s, sr, sc, dr, dc)
    if e == INF or gt == INF:
        return INF, NO_COUNTS
    if rule.exact:
        diagonal = rule.step_cost == StepCost.OCTILE and dr != 0 and dc != 0
        c = gtc + (np.int64(1) if diagonal else np.int64(1) << 32)
        return _value(c), c
    return e + gt, NO_COUNTS


@njit(**INNER)
def _via(f, rule, s, sr, sc, dr, dc):
    """c(s, s') + g(s') for the neighbour s' = (sr + dr, sc + dc) (:func:`_through`)."""
    t = s + dr * f.cols + dc
    return _through(f, rule, s, sr, sc, dr, dc, f.g[t], f.gc[t] if rule.exact else NO_COUNTS)


@njit(**INNER)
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
    r, c, tr, tc = s // cols, s % cols, ends.target // cols, ends.target % cols
    if rule.exact:
        hs, hd = heuristic_counts(rule.heuristic, r, c, tr, tc)
        ks, kd = unpack_counts(kc)
        ms, md = unpack_counts(ends.kmc)
        return octile_value(ks + hs + ms, kd + hd + md), k2
    h = heuristic(rule.heuristic, r, c, tr, tc) * rule.h_scale
    return k2 + h + ends.km, k2


@njit(**INNER)
def _best_rhs(f, rule, s):
    """min over neighbours s' of c(s, s') + g(s'), and its counts (the rhs of a cell
    that is not the source)."""
    rows, cols = f.rows, f.cols
    sr = s // cols
    sc = s % cols
    eight = rule.connectivity == 8
    best = INF
    bestc = NO_COUNTS
    for k in range(8 if eight else 4):
        dr = DR8[k] if eight else DR4[k]
        dc = DC8[k] if eight else DC4[k]
        r = sr + dr
        c = sc + dc
        if r < 0 or r >= rows or c < 0 or c >= cols:
            continue
        v, vc = _via(f, rule, s, sr, sc, dr, dc)
        if v < best:
            best = v
            bestc = vc
    return best, bestc


@njit(**INNER)
def _set_rhs(f, rule, s, v, vc):
    f.rhs[s] = v
    if rule.exact:
        f.rc[s] = vc


@njit(**INNER)
def _update_vertex(f, rule, ends, kh, u):
    """UpdateVertex(u) of Fig. 4: queue u with its key while g(u) != rhs(u), else take it
    out. Returns 1 for an insertion, 2 for a key update, 0 otherwise."""
    if f.g[u] != f.rhs[u]:
        k1, k2 = _key(f, rule, ends, u)
        if kh.pos[u] >= 0:
            keyed_update(kh, u, k1, k2)
            return 2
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
    f = Field(*field)
    kh = KeyedHeap(*heap)
    ends = Ends(*ends)
    rule = Rule(*rule)
    for i in range(f.g.shape[0]):
        f.g[i] = INF
        f.rhs[i] = INF
    for i in range(f.gc.shape[0]):
        f.gc[i] = NO_COUNTS
        f.rc[i] = NO_COUNTS
    keyed_clear(kh)
    _set_rhs(f, rule, ends.source, 0.0, np.int64(0))
    _update_vertex(f, rule, ends, kh, np.int64(ends.source))


@njit(**JIT)
def compute(field, rule, ends, heap):
    """ComputeShortestPath() of Fig. 4 (optimised), toward ``ends.target``.

    Returns (expanded, generated, pushes, reopened): cells expanded (over- and
    underconsistent), queue insertions, insertions and key changes, underconsistent
    expansions (a cell whose g had settled put back into the queue)."""
    f = Field(*field)
    rule = Rule(*rule)
    ends = Ends(*ends)
    kh = KeyedHeap(*heap)
    g, rhs = f.g, f.rhs
    rows, cols = f.rows, f.cols
    eight = rule.connectivity == 8
    nnb = 8 if eight else 4
    target = np.int64(ends.target)
    source = np.int64(ends.source)
    expanded = 0
    generated = 0
    pushes = 0
    reopened = 0
    while kh.size[0] > 0:
        t1, t2 = _key(f, rule, ends, target)
        top1 = kh.k1[0]
        top2 = kh.k2[0]
        if not (_before_target(rule.exact, top1, top2, t1, t2) or rhs[target] > g[target]):
            break
        u = np.int64(kh.hc[0])
        n1, n2 = _key(f, rule, ends, u)
        if _less(top1, top2, n1, n2):  # a stale key (k_m grew since): re-key, no expansion
            keyed_update(kh, u, n1, n2)
            pushes += 1
            continue
        expanded += 1
        ur = u // cols
        uc = u % cols
        if g[u] > rhs[u]:  # overconsistent: g settles
            g[u] = rhs[u]
            if rule.exact:
                f.gc[u] = f.rc[u]
            keyed_remove(kh, u)
            for k in range(nnb):
                dr = DR8[k] if eight else DR4[k]
                dc = DC8[k] if eight else DC4[k]
                r = ur + dr
                c = uc + dc
                if r < 0 or r >= rows or c < 0 or c >= cols:
                    continue
                s = r * cols + c
                if s == source:
                    continue
                v, vc = _via(f, rule, s, r, c, -dr, -dc)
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
            for k in range(nnb):
                dr = DR8[k] if eight else DR4[k]
                dc = DC8[k] if eight else DC4[k]
                r = ur + dr
                c = uc + dc
                if r < 0 or r >= rows or c < 0 or c >= cols:
                    continue
                s = r * cols + c
                if s == source or rhs[s] == INF:
                    continue
                v, _ = _through(f, rule, s, r, c, -dr, -dc, g_old, g_oldc)
                if rhs[s] == v:  # s relied on u (the same sum, computed again: exact)
                    v, vc = _best_rhs(f, rule, s)
                    _set_rhs(f, rule, s, v, vc)
                    kind = _update_vertex(f, rule, ends, kh, s)
                    generated += np.int64(kind == 1)
                    pushes += np.int64(kind != 0)
            kind = _update_vertex(f, rule, ends, kh, u)  # (rhs(u) does not use g(u))
            generated += np.int64(kind == 1)
            pushes += np.int64(kind != 0)
    return expanded, generated, pushes, reopened


@njit(**JIT)
def change(field, rule, ends, heap, cells, blocked):
    """Set the known map's ``cells`` (flat ids) to ``blocked`` (bools; on a costmap the
    caller has written their new costs), then recompute rhs and requeue every cell of
    their 3 x 3 blocks: every move whose cost a cell changes (into it, out of it, or past
    its corner) starts and ends in its block. The caller has updated k_m first (Fig. 4,
    before the edge updates)."""
    f = Field(*field)
    rule = Rule(*rule)
    ends = Ends(*ends)
    kh = KeyedHeap(*heap)
    rows, cols = f.rows, f.cols
    for i in range(cells.shape[0]):
        f.blocked[cells[i]] = blocked[i]
    for i in range(cells.shape[0]):
        xr = cells[i] // cols
        xc = cells[i] % cols
        for r in range(max(xr - 1, 0), min(xr + 2, rows)):
            for c in range(max(xc - 1, 0), min(xc + 2, cols)):
                s = np.int64(r * cols + c)
                if s != ends.source:
                    v, vc = _best_rhs(f, rule, s)
                    _set_rhs(f, rule, s, v, vc)
                _update_vertex(f, rule, ends, kh, s)


@njit(**JIT)
def read_plan(field, rule, ends):
    """The path from the target to the source along the g values, after :func:`compute`:
    from each cell the neighbour s' of least c(s, s') + g(s') (the first in neighbour
    order among equals). Returns (status, path as flat ids from the robot's cell, its
    cost, its Euclidean length): D* Lite's walk is the robot's way, LPA*'s is reversed.

    The cost is added in the robot's direction (start to goal) as
    :func:`~astar_study.kernels.paths.read_path` adds it."""
    f = Field(*field)
    rule = Rule(*rule)
    ends = Ends(*ends)
    rows, cols = f.rows, f.cols
    n = rows * cols
    eight = rule.connectivity == 8
    target = np.int64(ends.target)
    if f.rhs[target] == INF:
        return NOT_FOUND, np.empty(0, dtype=np.int64), INF, INF
    buf = np.empty(n, dtype=np.int64)
    buf[0] = target
    count = 1
    cur = target
    while cur != ends.source:
        if count >= n:
            return BROKEN, np.empty(0, dtype=np.int64), INF, INF
        sr = cur // cols
        sc = cur % cols
        best = INF
        nxt = np.int64(-1)
        for k in range(8 if eight else 4):
            dr = DR8[k] if eight else DR4[k]
            dc = DC8[k] if eight else DC4[k]
            r = sr + dr
            c = sc + dc
            if r < 0 or r >= rows or c < 0 or c >= cols:
                continue
            v, _ = _via(f, rule, cur, sr, sc, dr, dc)
            if v < best:
                best = v
                nxt = r * cols + c
        if nxt < 0:
            return BROKEN, np.empty(0, dtype=np.int64), INF, INF
        buf[count] = nxt
        count += 1
        cur = nxt
    path = buf[:count].copy()
    if not rule.toward:  # LPA*: the walk went goal -> start
        path = path[::-1].copy()
    cost, length = path_metrics(path, cols, rule.step_cost)
    if has_costs(f.costs):
        cp = costs_pointer(f.costs)
        cost = 0.0
        for i in range(1, count):
            dr = path[i] // cols - path[i - 1] // cols
            dc = path[i] % cols - path[i - 1] % cols
            cost += move_cost(step_cost(rule.step_cost, dr, dc), cell_cost(cp, path[i - 1]),
                              cell_cost(cp, path[i]), rule.mean)
    return FOUND, path, cost, length


@njit(**JIT)
def heuristic_between(rule, cols, a, b):
    """h between flat cells ``a`` and ``b`` under ``rule`` (scaled as the keys' h), and
    its packed counts (0 unless exact): D* Lite's k_m increment h(s_last, s_start)."""
    rule = Rule(*rule)
    ar, ac, br, bc = a // cols, a % cols, b // cols, b % cols
    if rule.exact:
        straight, diagonal = heuristic_counts(rule.heuristic, ar, ac, br, bc)
        return octile_value(straight, diagonal), pack_counts(straight, diagonal)
    return heuristic(rule.heuristic, ar, ac, br, bc) * rule.h_scale, np.int64(0)
