"""What the bench compares and how it checks the answers: the rules, the seeded
instances, and the move-by-move check of every engine's path.

Every engine runs on the same instances: square ``size x size`` maps drawn by
:func:`astar_study.random_grid` with ``solvable=True`` under the rule of the row, from the
top-left to the bottom-right corner, one seed per (size, density, query), the same for
every rule and engine (:func:`instance_seed`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

import astar_study as ast
from astar_study.conventions import MOVINGAI, Conventions

SQRT2 = math.sqrt(2.0)
#: Relative tolerance of the cost check (sums of sqrt 2 in different orders differ ~1e-15).
REL_TOL = 1e-9

#: The rules, by name: our conventions for each. Ties toward larger g everywhere (the
#: usual choice; the peers' own tie orders differ and are not configurable).
RULES: dict[str, Conventions] = {
    "octile/no-corner-cut": MOVINGAI,
    "octile/corner-cut": MOVINGAI.replace(corner_cutting="allowed"),
    "unit-diagonal/corner-cut": Conventions(
        connectivity=8, step_cost="unit", heuristic="chebyshev", corner_cutting="allowed",
        goal_test="expand", tie_break="larger_g",
    ),
    # The same two corner-cutting rules on a costmap: a move costs its step (1, or sqrt 2
    # under octile) times the cost of the cell entered, as pyastar2d and tcod charge.
    "costmap/unit-diagonal/corner-cut": Conventions(
        connectivity=8, step_cost="unit", heuristic="chebyshev", corner_cutting="allowed",
        goal_test="expand", tie_break="larger_g", cost_rule="entered",
    ),
    "costmap/octile/corner-cut": MOVINGAI.replace(corner_cutting="allowed",
                                                  cost_rule="entered"),
    # Octile steps times the mean of the two cells' costs (cost_rule="mean"), as
    # scikit-image's MCP_Geometric charges.
    "costmap/octile/corner-cut/mean": MOVINGAI.replace(corner_cutting="allowed",
                                                       cost_rule="mean"),
}

#: Cell costs of the costmap rules' instances: integers drawn uniformly from
#: [COST_LOW, COST_HIGH] on every free cell. Integers because three peers sum or take
#: them exactly only so: pyastar2d and tcod's ``AStar`` add float32s (a sum of integers
#: below 2**24 is exact in float32; a corner-to-corner path on 1024 x 1024 costs under
#: 2e4), and tcod's graphs take integer costs only. The smallest is 1 because pyastar2d
#: refuses weights below 1 (its Chebyshev h is admissible only for moves of at least 1).
#: Independent draws per cell rather than a smooth field: the cheapest path then wanders
#: cell by cell, with many near-ties, which no engine can shortcut by following a
#: gradient.
COST_LOW, COST_HIGH = 1, 9


def is_costmap_rule(rule: str) -> bool:
    """Whether a rule's instances carry a costmap (:func:`make_instances`)."""
    return rule.startswith("costmap/")


def seeded_costs(grid: np.ndarray, seed: int) -> np.ndarray:
    """The costmap of one instance: integers in [COST_LOW, COST_HIGH] (float64) on every
    free cell, ``inf`` on the obstacles, from their own random stream (``[seed, 1]``), so
    that the map itself is the one the same seed gives without costs."""
    rng = np.random.default_rng([int(seed), 1])
    costs = rng.integers(COST_LOW, COST_HIGH + 1, grid.shape).astype(np.float64)
    costs[grid] = np.inf
    return costs


@dataclass(frozen=True)
class BenchInstance:
    """One query: a seeded map and its corners.

    Attributes
    ----------
    grid : ndarray of bool, shape (size, size)
        True = obstacle, C-contiguous.
    start, goal : tuple of int
        (0, 0) and (size - 1, size - 1).
    size : int
    density : float
    query : int
        Index of the query in its (size, density) cell.
    seed : int
        Seed given to :func:`astar_study.random_grid`.
    draws : int
        Maps drawn until one was solvable under the rule.
    costs : ndarray of float, shape (size, size), or None
        A costmap: the cost of entering each cell (``inf`` blocks it, as the grid does),
        the unit of every engine's step costs. None (every instance of the current rules):
        every free cell costs 1. :func:`cell_costs` gives the array in both cases, and
        every adapter of :mod:`peers` builds its input from it.
    """

    grid: np.ndarray
    start: tuple
    goal: tuple
    size: int
    density: float
    query: int
    seed: int
    draws: int
    costs: np.ndarray | None = None


def cell_costs(inst) -> np.ndarray:
    """The cost of entering each cell of an instance, float64: its ``costs`` (1 on every
    free cell when it has none), ``inf`` on the grid's obstacles."""
    base = np.ones(inst.grid.shape) if inst.costs is None else \
        np.array(inst.costs, dtype=np.float64)
    base[inst.grid] = np.inf
    return base


def instance_seed(size: int, density: float, query: int) -> int:
    """The seed of one query: the same for every rule and engine, readable by eye."""
    return 1_000_000 * int(size) + 1_000 * int(round(100 * density)) + int(query)


def make_instances(size: int, density: float, queries: int, conventions,
                   costmap: bool = False) -> list:
    """The ``queries`` seeded corner-to-corner instances of one (size, density) cell,
    each solvable under ``conventions`` (a rule's conventions or a preset name); with
    ``costmap``, each with its :func:`seeded_costs` (costs block nothing, so the maps are
    the same)."""
    out = []
    for q in range(queries):
        seed = instance_seed(size, density, q)
        m = ast.random_grid((size, size), density, seed, solvable=True,
                            conventions=conventions)
        costs = seeded_costs(m.grid, seed) if costmap else None
        out.append(BenchInstance(m.grid, m.start, m.goal, size, density, q, seed, m.draws,
                                 costs))
    return out


def query_arrays(instances) -> tuple:
    """(grids, starts, goals) of :func:`make_instances` output, for ``search_many``."""
    return ([i.grid for i in instances], np.array([i.start for i in instances]),
            np.array([i.goal for i in instances]))


def _check_corners(grid, p, dr, dc, diag, corner_cutting: str) -> None:
    """Raise ValueError at the first diagonal of ``p`` that ``corner_cutting`` forbids."""
    r, c = p[:-1, 0][diag], p[:-1, 1][diag]
    a = grid[r + dr[diag], c]
    b = grid[r, c + dc[diag]]
    bad = (a | b) if corner_cutting == "never" else (a & b)
    if bad.any():
        k = int(np.flatnonzero(diag)[np.argmax(bad)])
        raise ValueError(f"diagonal {tuple(p[k])} -> {tuple(p[k + 1])} cuts a corner "
                         f"forbidden by corner_cutting={corner_cutting!r}")


def path_cost(grid, path, start, goal, conventions, costs=None) -> float:
    """Cost of ``path`` under ``conventions``, after checking it move by move.

    Parameters
    ----------
    grid : ndarray of bool, shape (rows, cols)
    path : array_like of int, shape (k, 2)
        (row, col) cells, start first.
    start, goal : tuple of int
    conventions : Conventions or str
    costs : ndarray of float, shape (rows, cols), optional
        A costmap (:attr:`BenchInstance.costs`): a move then costs its step cost times the
        cost of the cell entered, or the mean of the two cells where the conventions have
        ``cost_rule="mean"``; ``inf`` cells are blocked. None: every cell costs 1.

    Returns
    -------
    float
        The sum of the step costs (times the cells' costs).

    Raises
    ------
    ValueError
        If the path does not run from start to goal, leaves the grid, enters an obstacle
        (or a cell of infinite cost), makes a move that is not to a neighbour, or passes a
        corner the rule forbids.
    """
    conv = ast.Conventions() if conventions is None else conventions
    if isinstance(conv, str):
        conv = ast.PRESETS[conv]
    p = np.asarray(path, dtype=np.int64).reshape(-1, 2)
    if len(p) == 0:
        raise ValueError("empty path")
    if tuple(p[0]) != tuple(start) or tuple(p[-1]) != tuple(goal):
        raise ValueError(f"path runs {tuple(p[0])} -> {tuple(p[-1])}, not {start} -> {goal}")
    rows, cols = grid.shape
    r, c = p[:, 0], p[:, 1]
    if r.min() < 0 or c.min() < 0 or r.max() >= rows or c.max() >= cols:
        raise ValueError("path leaves the grid")
    if grid[r, c].any():
        raise ValueError(f"path enters an obstacle at {tuple(p[np.argmax(grid[r, c])])}")
    d = np.diff(p, axis=0)
    dr, dc = d[:, 0], d[:, 1]
    if len(d) and (np.abs(d).max() > 1 or np.any((dr == 0) & (dc == 0))):
        raise ValueError("path makes a move that is not to a neighbour")
    diag = (dr != 0) & (dc != 0)
    if conv.connectivity == 4 and diag.any():
        raise ValueError("diagonal move under 4-connectivity")
    if diag.any() and conv.corner_cutting != "allowed":
        _check_corners(grid, p, dr, dc, diag, conv.corner_cutting)
    if costs is not None:
        return _costed_sum(p, diag, conv, costs)
    if conv.step_cost == "octile":
        # Straight moves first, then the diagonals: the same sum as a step-by-step one
        # to ~1e-15, far inside REL_TOL.
        return float(np.count_nonzero(~diag)) + SQRT2 * float(np.count_nonzero(diag))
    return float(len(d))


def _costed_sum(p, diag, conv, costs) -> float:
    """The cost of the checked path ``p`` on a costmap (:func:`path_cost`)."""
    cell = np.asarray(costs, dtype=np.float64)[p[:, 0], p[:, 1]]
    if not np.isfinite(cell).all():
        raise ValueError(f"path enters a cell of cost {cell[~np.isfinite(cell)][0]} at "
                         f"{tuple(p[np.argmax(~np.isfinite(cell))])}")
    # cost_rule is a field of the conventions on a package with costmaps; "entered"
    # (the cell entered) is what pyastar2d and tcod charge.
    pay = (cell[:-1] + cell[1:]) / 2.0 if getattr(conv, "cost_rule", "entered") == "mean" \
        else cell[1:]
    step = np.where(diag, SQRT2, 1.0) if conv.step_cost == "octile" else np.ones(len(diag))
    return float(np.sum(step * pay))


def cost_excess(cost: float, optimum: float) -> float:
    """How much longer a path is than the optimum, relative: ``cost / optimum - 1`` (nan
    where either is not finite, or the optimum is 0)."""
    if not (math.isfinite(cost) and math.isfinite(optimum)) or optimum == 0:
        return math.nan
    return cost / optimum - 1.0


def excess_problem(name: str, cost: float, optimum: float, bound: float,
                   rel: float = REL_TOL) -> str | None:
    """The message for an approximating engine whose path's cost is not within its bound:
    below the optimum (which would make the optimum wrong), above ``optimum * (1 +
    bound)``, or missing; None when it is within.

    Parameters
    ----------
    name : str
        The engine.
    cost : float
        The exact cost of its path under the rule (:func:`path_cost`).
    optimum : float
        The reference engine's cost.
    bound : float
        The largest relative excess the engine's approximation allows (``Engine.bound``).
    rel : float
        Relative tolerance on both sides.
    """
    if not (math.isfinite(cost) and math.isfinite(optimum)):
        return f"{name} cost {cost!r}, optimum {optimum!r}: not both finite"
    slack = rel * max(1.0, abs(optimum))
    if cost < optimum - slack:
        return f"{name} cost {cost!r} is below the optimum {optimum!r}"
    if cost > optimum * (1.0 + bound) + slack:
        return (f"{name} cost {cost!r} exceeds the optimum {optimum!r} by "
                f"{cost / optimum - 1.0:.3g}, more than its approximation allows ({bound:.3g})")
    return None


def cost_disagreements(costs: dict, reference: str, rel: float = REL_TOL) -> list:
    """Messages for every engine whose cost differs from ``costs[reference]``.

    Parameters
    ----------
    costs : dict of str to float
        Engine name -> cost of its path (``nan`` when it found none, or its path failed
        :func:`path_cost`).
    reference : str
        The engine the others are compared with (our A*).
    rel : float
        Relative tolerance.

    Returns
    -------
    list of str
        Empty when every cost agrees.
    """
    ref = costs[reference]
    out = []
    if not math.isfinite(ref):
        out.append(f"{reference} has no finite cost ({ref})")
    for name, cost in costs.items():
        if name == reference:
            continue
        if not (math.isfinite(cost) and math.isfinite(ref)) or \
                abs(cost - ref) > rel * max(1.0, abs(ref)):
            out.append(f"{name} cost {cost!r} != {reference} cost {ref!r}")
    return out
