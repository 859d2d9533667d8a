"""Path smoothing by line-of-sight shortcuts, with Theta*'s line of sight.

:func:`shortcut` reads a grid path (every step a legal move) and keeps only the cells
where the straight segment from the last kept cell stops being visible: the classic
"string pulling" post-processing of a grid path. Visibility is
:func:`astar_study.kernels.theta.line_of_sight`, the function Theta* and Lazy Theta*
use, under the same corner rule, so a smoothed path and a Theta* path obey one rule.
:func:`astar_study.smoothing.smooth` validates the path and calls it.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .jit import JIT
from .moves import corner_ok
from .theta import line_of_sight

#: :func:`check_path`'s verdicts.
PATH_OK = 0
PATH_OUTSIDE = 1  # a cell outside the grid
PATH_OBSTACLE = 2  # a cell on an obstacle
PATH_NOT_A_MOVE = 3  # two consecutive cells are not neighbours under the connectivity
PATH_CORNER = 4  # a diagonal step the corner rule forbids


@njit(**JIT)
def check_path(blocked, rows, cols, rows_, cols_, connectivity, corner):
    """Whether the cells ``rows_``, ``cols_`` (int64, k >= 1) form a grid path of the
    map: every cell inside and free, every step one move of the connectivity whose
    corner the rule ``corner`` (a CornerRule code) lets it pass. Returns (verdict, i):
    a ``PATH_*`` code and the first offending cell (for a step: the cell it leaves)."""
    k = rows_.shape[0]
    for i in range(k):
        r = rows_[i]
        c = cols_[i]
        if r < 0 or r >= rows or c < 0 or c >= cols:
            return PATH_OUTSIDE, i
        if blocked[r * cols + c]:
            return PATH_OBSTACLE, i
    for i in range(k - 1):
        dr = rows_[i + 1] - rows_[i]
        dc = cols_[i + 1] - cols_[i]
        if max(abs(dr), abs(dc)) != 1 or (connectivity == 4 and dr != 0 and dc != 0):
            return PATH_NOT_A_MOVE, i
        if not corner_ok(blocked, cols, rows_[i], cols_[i], dr, dc, corner):
            return PATH_CORNER, i
    return PATH_OK, -1


@njit(**JIT)
def shortcut(blocked, cols, rows_, cols_, corner):
    """Indices of the waypoints of a grid path after line-of-sight shortcuts.

    Parameters
    ----------
    blocked : ndarray of bool, shape (rows * cols,)
        The C-order map.
    cols : int
    rows_, cols_ : ndarray of int64, shape (k,)
        The path's cells (row and column), k >= 1; every cell free and every step a
        move whose segment is visible (a legal grid move is: Theta*'s module docstring).
    corner : int
        A CornerRule code.

    Returns
    -------
    ndarray of int64
        Increasing indices into the path, ``0`` first and ``k - 1`` last (one index when
        k == 1). From the last kept cell ``a`` the walk goes on while the cell after the
        current one is visible from ``a``; the first that is not makes the current cell
        a waypoint. Every kept segment is visible, and since each replaces a sub-path
        joining the same two cells, the Euclidean length never grows (the triangle
        inequality).
    """
    k = rows_.shape[0]
    keep = np.empty(k, dtype=np.int64)
    keep[0] = 0
    n = 1
    a = 0
    for i in range(1, k - 1):
        # i is visible from a (i == a + 1 is a legal move; else it was tested last round)
        if not line_of_sight(blocked, cols, rows_[a], cols_[a], rows_[i + 1], cols_[i + 1],
                             corner):
            keep[n] = i
            n += 1
            a = i
    if k > 1:
        keep[n] = k - 1
        n += 1
    return keep[:n].copy()
