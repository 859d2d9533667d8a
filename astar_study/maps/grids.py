"""Seeded random grids, reachability, and the package's data directory."""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..conventions import as_conventions
from ..errors import (
    AstarStudyError,
    DataNotFoundError,
    EndpointError,
    GridError,
    UnsolvableError,
)
from ..search import as_cell, as_grid, search

#: Environment variable that names the data directory (the ``data/`` folder of a clone of
#: the repository) wherever the current folder is.
DATA_ENV = "ASTAR_STUDY_DATA"


def _is_checkout(folder: Path) -> bool:
    """Whether ``folder`` is the root of a clone of the repository: it holds the package's
    sources beside ``data/``."""
    return (folder / "data").is_dir() and (folder / "astar_study" / "__init__.py").is_file()


def data_dir() -> Path:
    """The data directory: ``$ASTAR_STUDY_DATA`` when set, else the ``data/`` folder of the
    clone of the repository that holds the current folder (the current folder or one of
    its parents).

    The data (Moving AI maps, the thesis's tables, committed results) ship with the
    repository, not with the installed package, so an installed package finds them only
    through one of these two.

    Raises
    ------
    DataNotFoundError
        If ``ASTAR_STUDY_DATA`` names no directory, or it is unset and the current folder
        is not inside a clone; the message says what to do.
    """
    env = os.environ.get(DATA_ENV, "")
    if env:
        p = Path(env).expanduser()
        if not p.is_dir():
            raise DataNotFoundError(
                f"{DATA_ENV}={env} is not a directory; set it to the data/ folder of a "
                "clone of the astar_study repository"
            )
        return p
    here = Path.cwd().resolve()
    for folder in (here, *here.parents):
        if _is_checkout(folder):
            return folder / "data"
    raise DataNotFoundError(
        f"no data directory: {here} is not inside a clone of the astar_study repository; "
        f"run from the clone, or set {DATA_ENV} to its data/ folder"
    )


def data_path(*parts: str) -> Path:
    """Path of a file under the data directory (:func:`data_dir`), e.g.
    ``data_path("movingai", "arena.map")``.

    Raises
    ------
    DataNotFoundError
        If there is no data directory (see :func:`data_dir`) or the file is not in it.
    """
    root = data_dir()
    p = root.joinpath(*parts)
    if not p.exists():
        raise DataNotFoundError(f"{p} not found (data directory: {root})")
    return p


@dataclass(frozen=True)
class RandomGrid:
    """A seeded random map with its endpoints.

    Attributes
    ----------
    grid : ndarray of bool, shape (rows, cols)
        True = obstacle; exactly ``obstacles`` of them.
    start, goal : tuple of int
        0-based (row, col), always free.
    density : float
        Requested obstacle share of all cells.
    obstacles : int
        ``round(density * rows * cols)``, placed uniformly among the cells other than
        start and goal.
    seed : int
    draws : int
        Maps drawn until one was solvable (1 without ``solvable``).
    """

    grid: np.ndarray
    start: tuple
    goal: tuple
    density: float
    obstacles: int
    seed: int
    draws: int


def reachable(grid, start, goal, conventions="thesis") -> bool:
    """Whether a path exists under the conventions' connectivity and corner rule.

    Note that without corner cutting an 8-connected path exists exactly when a
    4-connected one does (every legal diagonal has a free orthogonal detour), so
    8-connected reachability of the cells alone is not the test.
    """
    return search(grid, start, goal, "bfs", conventions).found


def random_grid(
    shape,
    density: float,
    seed: int,
    start=None,
    goal=None,
    solvable: bool = False,
    conventions="thesis",
    max_draws: int = 1000,
    block: int = 1,
) -> RandomGrid:
    """Draw a random obstacle map.

    Parameters
    ----------
    shape : tuple of int
        (rows, cols).
    density : float
        Share of obstacle cells, 0 <= density <= 1. Exactly ``round(density * rows * cols)``
        obstacles are placed (the thesis states a density per test, not a probability).
    seed : int
        Seed of ``numpy.random.default_rng``; the same arguments give the same map.
    start, goal : tuple of int, optional
        0-based (row, col); default the top-left and bottom-right corners. Kept free.
    solvable : bool
        Redraw (from the same seeded stream) until a path exists under ``conventions``.
    conventions : str or Conventions
        Used for the solvability test only.
    max_draws : int
        Give up after this many draws with :class:`UnsolvableError`.
    block : int
        Side of the square blocks the obstacles come in. 1 (default): each obstacle cell
        is drawn alone, uniformly (the map the thesis describes). ``b > 1``: b x b squares
        at uniformly drawn top-left cells (clipped at the border, overlaps allowed, start
        and goal left out) until the count is reached, the last square only in part (its
        cells in a random order), so the count is still exact; the same density in larger
        clumps, with wider free corridors between them.

    Returns
    -------
    RandomGrid

    Examples
    --------
    >>> import astar_study as ast
    >>> m = ast.random_grid((20, 20), 0.22, seed=3, solvable=True)
    >>> int(m.grid.sum()), m.start, m.goal
    (88, (0, 0), (19, 19))
    """
    try:
        rows, cols = shape
        if any(isinstance(v, (bool, np.bool_)) or int(v) != v for v in (rows, cols)):
            raise TypeError
        rows, cols = int(rows), int(cols)
    except (TypeError, ValueError, OverflowError):
        raise GridError(f"shape must be (rows, cols), got {shape!r}; use two integers") from None
    if rows <= 0 or cols <= 0:
        raise GridError(f"shape must be positive, got {(rows, cols)}")
    try:
        density = float(density)
    except (TypeError, ValueError):
        raise AstarStudyError(f"density must be a number in [0, 1], got {density!r}") from None
    if not (0.0 <= density <= 1.0) or math.isnan(density):
        raise AstarStudyError(f"density must be in [0, 1], got {density}")
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)):
        raise AstarStudyError(f"seed must be an integer, got {seed!r}")
    if seed < 0:
        raise AstarStudyError(f"seed must be >= 0 (numpy's generators take no negative "
                              f"seeds), got {seed}")
    if isinstance(max_draws, bool) or not isinstance(max_draws, (int, np.integer)) \
            or max_draws < 1:
        raise AstarStudyError(f"max_draws must be a positive integer, got {max_draws!r}")
    if isinstance(block, bool) or not isinstance(block, (int, np.integer)) or block < 1:
        raise AstarStudyError(f"block must be a positive integer (the side of the obstacle "
                              f"squares; 1 = cells drawn alone), got {block!r}")
    conv = as_conventions(conventions)
    empty = np.zeros((rows, cols), dtype=bool)
    s = as_cell((0, 0) if start is None else start, empty, "start")
    t = as_cell((rows - 1, cols - 1) if goal is None else goal, empty, "goal")
    n = rows * cols
    k = int(round(density * n))
    keep = {s[0] * cols + s[1], t[0] * cols + t[1]}
    candidates = np.delete(np.arange(n, dtype=np.int64), sorted(keep))
    if k > len(candidates):
        raise AstarStudyError(
            f"density {density} asks for {k} obstacles, but only {len(candidates)} cells "
            "are not start or goal"
        )
    rng = np.random.default_rng(int(seed))
    for draw in range(1, max_draws + 1):
        if block == 1:
            flat = np.zeros(n, dtype=bool)
            flat[rng.choice(candidates, size=k, replace=False)] = True
            grid = flat.reshape(rows, cols)
        else:
            grid = _blocks(rows, cols, k, int(block), s, t, rng)
        if not solvable or reachable(grid, s, t, conv):
            return RandomGrid(grid, s, t, density, k, int(seed), draw)
    raise UnsolvableError(
        f"no solvable {rows} x {cols} map at density {density} from {s} to {t} in "
        f"{max_draws} draws (seed {seed}); lower the density or raise max_draws"
    )


def _blocks(rows: int, cols: int, k: int, b: int, s, t, rng) -> np.ndarray:
    """Exactly ``k`` obstacles in b x b squares (:func:`random_grid`'s ``block``), never on
    the cells ``s`` and ``t``."""
    grid = np.zeros((rows, cols), dtype=bool)
    keep = np.zeros((rows, cols), dtype=bool)
    keep[s] = keep[t] = True
    placed = 0
    while placed < k:
        r = int(rng.integers(-(b - 1), rows))
        c = int(rng.integers(-(b - 1), cols))
        square = np.zeros((rows, cols), dtype=bool)
        square[max(r, 0):r + b, max(c, 0):c + b] = True
        new = np.flatnonzero((square & ~grid & ~keep).reshape(-1))
        if len(new) > k - placed:  # the last square: as many of its cells as are missing
            new = rng.permutation(new)[:k - placed]
        grid.reshape(-1)[new] = True
        placed += len(new)
    return grid


def random_free_cell(grid, rng: np.random.Generator) -> tuple[int, int]:
    """A uniformly drawn free cell of ``grid``."""
    arr = as_grid(grid)
    free = np.flatnonzero(~arr.reshape(-1))
    if len(free) == 0:
        raise EndpointError("the grid has no free cell")
    i = int(free[rng.integers(len(free))])
    return divmod(i, arr.shape[1])
