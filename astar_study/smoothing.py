"""Post-processing of grid paths: line-of-sight shortcuts (:func:`smooth`)."""

from __future__ import annotations

import numpy as np

from .conventions import as_conventions
from .errors import OutsideMapError, PathError
from .kernels.smooth import (
    PATH_NOT_A_MOVE,
    PATH_OBSTACLE,
    PATH_OK,
    PATH_OUTSIDE,
    check_path,
    shortcut,
)
from .search import as_grid


def as_path(path, grid: np.ndarray, conventions, caller: str = "smooth") -> np.ndarray:
    """A grid path as a (k, 2) int64 array of (row, col), checked against ``grid`` and the
    conventions' moves, or raise.

    Every cell must lie in the grid and be free, and every step must be one move of the
    conventions: to one of the 4 or 8 neighbours (no repeated cell), a diagonal only
    where ``corner_cutting`` lets it pass its corner.

    Raises
    ------
    PathError
        Not a (k, 2) array of integers with k >= 1, a cell on an obstacle, or a step that
        is not a legal move.
    OutsideMapError
        A cell outside the grid.
    """
    try:
        arr = np.asarray(path)
    except Exception as exc:  # ragged nested lists and the like
        raise PathError(f"{caller}: path is not convertible to an array: {exc}") from None
    if arr.ndim != 2 or arr.shape[1] != 2 or len(arr) == 0:
        raise PathError(f"{caller}: path must be a (k, 2) array of (row, col) cells with "
                        f"k >= 1, got shape {arr.shape}")
    if arr.dtype.kind not in "iuf" or (arr.dtype.kind == "f"
                                       and not np.all(np.isfinite(arr) & (arr == np.round(arr)))):
        raise PathError(f"{caller}: path cells must be integers (row, col), got dtype "
                        f"{arr.dtype}")
    cells = arr.astype(np.int64)
    conv = as_conventions(conventions)
    rows, cols = grid.shape
    rows_ = np.ascontiguousarray(cells[:, 0])
    cols_ = np.ascontiguousarray(cells[:, 1])
    verdict, i = check_path(grid.reshape(-1), rows, cols, rows_, cols_, conv.connectivity,
                            conv.codes()[3])
    if verdict == PATH_OK:
        return cells
    here = tuple(cells[i].tolist())
    if verdict == PATH_OUTSIDE:
        raise OutsideMapError(
            f"{caller}: path cell {i} {here} is outside the grid of shape {grid.shape} "
            f"(rows 0..{rows - 1}, cols 0..{cols - 1})")
    if verdict == PATH_OBSTACLE:
        raise PathError(f"{caller}: path cell {i} {here} is an obstacle; a path must run "
                        "through free cells")
    there = tuple(cells[i + 1].tolist())
    if verdict == PATH_NOT_A_MOVE:
        raise PathError(
            f"{caller}: path cells {i} {here} and {i + 1} {there} are not "
            f"{conv.connectivity}-neighbours; every step of a grid path must be one move "
            "(an any-angle path such as Theta*'s is already smooth)")
    raise PathError(
        f"{caller}: the diagonal step from path cell {i} {here} to {there} cuts a corner, "
        f"which corner_cutting={conv.corner_cutting!r} forbids")
    return cells


def smooth(grid, path, conventions="movingai") -> np.ndarray:
    """Shorten a grid path by line-of-sight shortcuts ("string pulling").

    Walking along the path, the last waypoint is kept until the next cell is no longer
    visible from it; the cell before that becomes the next waypoint. Visibility is the
    line of sight of Theta* and Lazy Theta* (:func:`astar_study.kernels.theta.line_of_sight`,
    documented in :mod:`astar_study.kernels.theta`): a segment between cell centres meets
    no obstacle's interior, and at each grid corner it passes exactly, the two cells
    beside it obey ``conventions.corner_cutting``. The corner rule is read for any
    connectivity (under 4-connected conventions with ``"allowed"`` a segment may pass
    between two obstacles that touch at a corner).

    Parameters
    ----------
    grid : array_like of bool or numbers, shape (rows, cols)
        Obstacle map; nonzero / True is an obstacle.
    path : array_like of int, shape (k, 2)
        A grid path: (row, col) cells, each step one legal move of ``conventions`` (as
        :func:`astar_study.search`'s paths of the grid algorithms, JPS's included).
    conventions : str or Conventions
        Its connectivity and corner rule check the path; the corner rule is the line of
        sight's. Default ``"movingai"``.

    Returns
    -------
    ndarray of int64, shape (m, 2)
        Waypoints, a sub-sequence of the path with its first and last cell; every segment
        between consecutive waypoints is visible, and the Euclidean length is at most the
        path's. A 1- or 2-cell path comes back as it is.

    Raises
    ------
    GridError, ConventionError, PathError, OutsideMapError
        Bad grid or conventions; a path that is not a (k, 2) array of integers, leaves
        the grid, enters an obstacle, or makes a step that is not a legal move.

    Examples
    --------
    >>> import numpy as np, astar_study as ast
    >>> grid = np.zeros((5, 5), bool); grid[1, 1:4] = True
    >>> res = ast.search(grid, (0, 0), (4, 4), "astar", "movingai")
    >>> ast.smooth(grid, res.path, "movingai").tolist()
    [[0, 0], [2, 0], [4, 4]]
    """
    arr = as_grid(grid)
    conv = as_conventions(conventions)
    cells = as_path(path, arr, conv)
    rows_ = np.ascontiguousarray(cells[:, 0])
    cols_ = np.ascontiguousarray(cells[:, 1])
    keep = shortcut(arr.reshape(-1), arr.shape[1], rows_, cols_, conv.codes()[3])
    return cells[keep]


def path_length(path) -> float:
    """The Euclidean length of a path of (row, col) points (cell centres)."""
    p = np.asarray(path, dtype=np.float64).reshape(-1, 2)
    return float(np.hypot(*np.diff(p, axis=0).T).sum()) if len(p) > 1 else 0.0
