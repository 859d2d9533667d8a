"""A costmap's cells as the search reads them: one pass that checks them and packs whole
costs into two bytes a cell."""

from __future__ import annotations

import numba
import numpy as np
from numba import njit, types
from numba.extending import overload

from .jit import INNER, JIT, pointer

#: Whole cell costs below this go to the kernels as uint16 (:func:`scan_costs`).
WHOLE_LIMIT = 65536.0


@njit(**JIT)
def scan_costs(values, grid, packed):
    """What :func:`astar_study.search.as_costs` checks of the costs ``values`` (float64,
    flat) of a grid ``grid`` (bool, flat, True = obstacle), and ``packed`` (uint16, as
    many cells) filled with the free cells' costs (0 on the others) where they are all
    whole numbers below :data:`WHOLE_LIMIT`.

    Returns (whether some cell, obstacles included, is NaN: then nothing else holds;
    whether some free cell of the grid costs inf; the smallest and the largest finite
    cost of a free cell, inf and -inf where there is none; whether every such cost is a
    whole number in [0, WHOLE_LIMIT), in which case ``packed`` holds them exactly).

    A search on whole costs reads ``packed``, a quarter of the float64 costs' cache
    lines, and gives the same sums: every whole number below 2**16 is exact in float64,
    so that a move costs the same float either way.

    One pass finds NaN, inf, whole costs, the packed copy and, on the packed copy, the
    range, without branches on the cells (obstacles and inf cells lie at random on a map:
    a branch on them would be mispredicted at every fifth cell), so that LLVM vectorises
    it: its integer minimum and maximum it does, float ones it does not (their NaN
    cases). Only where some free cost is not whole does a second pass find the range in
    floats, four chains side by side."""
    has_nan, inf_free, whole, lo, hi = _scan(values, grid, packed)
    if has_nan:
        return True, inf_free, np.inf, -np.inf, False
    if not whole:
        lo, hi = _free_range(values, grid)
    return False, inf_free, lo, hi, whole


@njit(**INNER)
def _free(values, grid, i):
    """Whether cell ``i`` is free: not an obstacle of the grid, and of finite cost."""
    return (not grid[i]) & (values[i] != np.inf)


@njit(**INNER)
def _scan(values, grid, packed):
    """(some cell is NaN, some free cell of the grid costs inf, every free cell's cost is
    a whole number in [0, WHOLE_LIMIT), and then the smallest and the largest of them,
    inf and -inf where no cell is free); ``packed[i]`` = the cost of free cell i where
    it is such a number, else 0."""
    nan = False
    inf_free = False
    bad = False
    lo = np.int32(WHOLE_LIMIT)  # above every packed cost
    hi = np.int32(-1)
    any_free = False
    for i in range(values.shape[0]):
        v = values[i]
        open_cell = not grid[i]
        nan |= v != v
        inf_free |= open_cell & (v == np.inf)
        free = open_cell & (v != np.inf)
        ok = (v >= 0.0) & (v < WHOLE_LIMIT) & (v == np.floor(v))
        bad |= free & ~ok
        p = np.int32(v if free & ok else 0.0)  # (in range: no undefined conversion)
        packed[i] = np.uint16(p)
        lo = min(lo, p if free else np.int32(WHOLE_LIMIT))
        hi = max(hi, p if free else np.int32(-1))
        any_free |= free
    if not any_free:
        return nan, inf_free, not bad, np.inf, -np.inf
    return nan, inf_free, not bad, float(lo), float(hi)


@njit(**INNER)
def _free_range(values, grid):
    """The smallest and the largest cost of a free cell (no NaN anywhere)."""
    n = values.shape[0]
    l0 = l1 = l2 = l3 = np.inf
    h0 = h1 = h2 = h3 = -np.inf
    m = n - n % 4
    for i in range(0, m, 4):
        v0 = values[i]
        v1 = values[i + 1]
        v2 = values[i + 2]
        v3 = values[i + 3]
        f0 = _free(values, grid, i)
        f1 = _free(values, grid, i + 1)
        f2 = _free(values, grid, i + 2)
        f3 = _free(values, grid, i + 3)
        l0 = min(l0, v0 if f0 else np.inf)
        l1 = min(l1, v1 if f1 else np.inf)
        l2 = min(l2, v2 if f2 else np.inf)
        l3 = min(l3, v3 if f3 else np.inf)
        h0 = max(h0, v0 if f0 else -np.inf)
        h1 = max(h1, v1 if f1 else -np.inf)
        h2 = max(h2, v2 if f2 else -np.inf)
        h3 = max(h3, v3 if f3 else -np.inf)
    for i in range(m, n):
        f0 = _free(values, grid, i)
        l0 = min(l0, values[i] if f0 else np.inf)
        h0 = max(h0, values[i] if f0 else -np.inf)
    return min(min(l0, l1), min(l2, l3)), max(max(h0, h1), max(h2, h3))


def cost_cells(costs, g):
    """The pointer of a costmap's cells (``costs``, a
    :class:`~astar_study.kernels.core.Costs`), of their dtype (float64, or uint16 for
    whole costs); without one (None), ``g``'s, never read. An
    overload, not a branch on ``costs is None``: Numba keeps both sides of that test
    where ``costs`` is not None, and a variable cannot be a pointer of two types. A
    call that LLVM inlines (INNER), not an IR inline: inlined in Numba's IR
    (``inline="always"``) it miscompiled in the search loop, as kernels.jit's costmap
    helpers note of such overloads."""
    return pointer(g) if costs is None else pointer(costs.cells)


if not numba.config.DISABLE_JIT:  # (as Python, the function itself)
    @overload(cost_cells, jit_options=INNER)
    def _cost_cells(costs, g):
        if isinstance(costs, types.NoneType):
            return lambda costs, g: pointer(g)
        return lambda costs, g: pointer(costs.cells)
