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

    Returns (whether some cell, obstacles included, is NaN: then nothing else is read;
    whether some free cell of the grid costs inf; the smallest and the largest finite
    cost of a free cell, inf and -inf where there is none; whether every such cost is a
    whole number in [0, WHOLE_LIMIT), in which case ``packed`` holds them exactly).

    A search on whole costs reads ``packed``, an eighth of the float64 costs' cache
    lines, and gives the same sums: every whole number below 2**16 is exact in float64,
    so that a move costs the same float either way."""
    lo = np.inf
    hi = -np.inf
    whole = True
    inf_free = False
    for i in range(values.shape[0]):
        v = values[i]
        if v != v:
            return True, inf_free, lo, hi, False
        if grid[i]:
            packed[i] = 0
        elif v == np.inf:
            inf_free = True
            packed[i] = 0
        else:
            lo = min(lo, v)
            hi = max(hi, v)
            if whole and 0.0 <= v < WHOLE_LIMIT and v == np.floor(v):
                packed[i] = np.uint16(v)
            else:
                whole = False
    return False, inf_free, lo, hi, whole
