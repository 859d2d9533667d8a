"""Moves on the grid: neighbour order, corner rules, step costs, a costmap's move costs,
heuristics, and the exact octile arithmetic (costs kept as counts of unit and diagonal
moves)."""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..conventions import CornerRule, Heuristic, StepCost
from .jit import INNER

SQRT2 = math.sqrt(2.0)

# Neighbour order, fixed: row-major scan of the 3 x 3 block around the cell. Every count
# depends on it through ties, so it is part of the conventions (docs/thesis_reading.md,
# "Conventions").
DR8 = np.array([-1, -1, -1, 0, 0, 1, 1, 1], dtype=np.int64)
DC8 = np.array([-1, 0, 1, -1, 1, -1, 0, 1], dtype=np.int64)
DR4 = np.array([-1, 0, 0, 1], dtype=np.int64)
DC4 = np.array([0, -1, 1, 0], dtype=np.int64)


@njit(**INNER)
def octile_value(straight, diagonal):
    """The float of a cost of ``straight`` unit moves and ``diagonal`` sqrt 2 moves.

    Every octile g, h and f is this one function of integer counts, never a running sum:
    sums built move by move round differently along different paths (1 + r2 + r2 and
    r2 + 1 + r2 differ in the last bit), so that A* would reopen closed cells under the
    consistent octile heuristic and rounding, not the tie rule, would order equal f.
    With counts, equal costs are equal floats, and distinct ones keep their
    exact order: two costs of at most M moves each differ by A + B sqrt 2 with |A|, |B|
    <= M, which is 0 or at least 1 / |A - B sqrt 2| >= 1 / (2.5 M) (A**2 - 2 B**2 is a
    nonzero integer), far above the rounding of either (about M * 1e-16).
    """
    return float(straight) + SQRT2 * float(diagonal)


@njit(**INNER)
def heuristic(kind, r, c, gr, gc):
    """h of cell (r, c) towards goal (gr, gc); ``kind`` is a :class:`Heuristic` code."""
    if kind == Heuristic.EUCLIDEAN:  # the one kind that is not a sum of moves
        dr = abs(r - gr)
        dc = abs(c - gc)
        return math.sqrt(float(dr * dr + dc * dc))
    straight, diagonal = heuristic_counts(kind, r, c, gr, gc)
    return octile_value(straight, diagonal)


@njit(**INNER)
def heuristic_counts(kind, r, c, gr, gc):
    """The heuristics that are sums of moves (every kind but Euclidean) as (unit moves,
    diagonal moves); :func:`heuristic` is ``octile_value`` of them. Zero for
    ``Heuristic.ZERO``."""
    dr = abs(r - gr)
    dc = abs(c - gc)
    if kind == Heuristic.MANHATTAN:
        return dr + dc, np.int64(0)
    if kind == Heuristic.OCTILE:
        lo = min(dr, dc)
        return max(dr, dc) - lo, lo
    if kind == Heuristic.CHEBYSHEV:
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
    with whole h every term of the formula is a whole float, the float formula gives the
    same bits, and it takes fewer instructions."""
    octile_terms = ((cost_kind == StepCost.OCTILE and not priority_unit)
                    or h_kind == Heuristic.OCTILE)
    return (octile_terms and h_kind != Heuristic.EUCLIDEAN
            and count_scale(g_coef, weight, hp_coef) > 0)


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

    The target cell is assumed in the grid and free. ``corner``, a :class:`CornerRule`
    code: ``ALLOWED`` (even between two obstacles, as the thesis's move (3,2)->(2,3) in
    §4.3), ``IF_ONE_FREE`` if at least one of the two orthogonal cells is free, ``NEVER``
    only if both are free (Moving AI).
    """
    if dr == 0 or dc == 0 or corner == CornerRule.ALLOWED:
        return True
    a = blocked[(r + dr) * cols + c]
    b = blocked[r * cols + (c + dc)]
    if corner == CornerRule.IF_ONE_FREE:
        return not (a and b)
    return not (a or b)


#: corner_ok as plain Python, for tables built at import (its ``py_func``; under
#: ``NUMBA_DISABLE_JIT=1`` the function itself, which has none).
corner_ok_py = getattr(corner_ok, "py_func", corner_ok)


def _move_table():
    """``MOVES[corner, ob]``: the bits k of the moves (DR8[k], DC8[k]) that a cell whose
    3 x 3 block has obstacle bits ``ob`` (bit k set: the k-th neighbour is blocked or off
    the grid) may make under the corner rule ``corner``, as :func:`corner_ok` decides."""
    table = np.zeros((len(CornerRule), 256), dtype=np.uint8)
    for corner in range(len(CornerRule)):  # the codes are 0, 1, 2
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
    """Cost of one move; ``kind`` a :class:`StepCost` code."""
    if kind == StepCost.OCTILE and dr != 0 and dc != 0:
        return SQRT2
    return 1.0


# A call, not inlined in Numba's IR: its callers' costmap branches are pruned in the
# specialisation without costs, and an IR inline would be made there first, at every
# call site, before the pruning (LLVM inlines it in the specialisation with costs).
@njit(**INNER)
def move_cost(step, left, entered, mean):
    """Cost of one move on a costmap: its ``step`` cost (:func:`step_cost`) times the
    cell cost of the :class:`~astar_study.conventions.CostRule`: the cell ``entered``'s
    cost, or with ``mean`` the mean of it and the cost of the cell ``left``. The search's
    g and the path's reported cost both add these, in path order, so that the cost of a
    path read back equals its g bit for bit."""
    if mean:
        return step * (0.5 * (left + entered))
    return step * entered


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
