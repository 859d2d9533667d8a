"""A costmap's cells as the search reads them: one pass that checks them and packs whole
costs into two bytes a cell."""

from __future__ import annotations

import numpy as np
from numba import njit

from .jit import JIT

#: Whole cell costs below this go to the kernels as uint16 (:func:`scan_costs`).
WHOLE_LIMIT = 65536.0


@njit(**JIT)
def scan_costs(values, grid, packed):
    """One pass over the costs ``values`` (float64, flat) of a grid ``grid`` (bool, flat,
    True = obstacle): what :func:`astar_study.search.as_costs` checks, and ``packed``
    (uint16, as many cells) filled with the free cells' costs (0 on the others) while they
    are all whole numbers below :data:`WHOLE_LIMIT`.

    Returns (whether some cell, obstacles included, is NaN: then nothing else holds;
    whether some free cell of the grid costs inf; the smallest and the largest finite
    cost of a free cell, inf and -inf where there is none; whether every such cost is a
    whole number in [0, WHOLE_LIMIT), in which case ``packed`` holds them exactly).

    A search on whole costs reads ``packed``, an eighth of the float64 costs' cache
    lines, and gives the same sums: every whole number below 2**16 is exact in float64,
    so that a move costs the same float either way."""
    lo = np.inf
    hi = -np.inf
    has_nan = False
    whole = True
    inf_free = False
    # Without branches on the cells (obstacles and inf lie at random on a map: a branch
    # on them would be mispredicted at every fifth cell): selects and bitwise flags only
    # (``and`` and ``or`` would branch).
    for i in range(values.shape[0]):
        v = values[i]
        blocked = grid[i]
        has_nan |= v != v
        infinite = v == np.inf
        inf_free |= (not blocked) & infinite
        free = (not blocked) & (not infinite)
        lo = min(lo, v if free else np.inf)
        hi = max(hi, v if free else -np.inf)
        exact = (v >= 0.0) & (v < WHOLE_LIMIT) & (v == np.floor(v))
        whole &= exact | (not free)
        packed[i] = np.uint16(v) if free & exact else np.uint16(0)
    if has_nan:
        return True, inf_free, lo, hi, False
    return False, inf_free, lo, hi, whole
