"""The engines of the bench: ours and the peers', one adapter each, under the rules of
:data:`instances.RULES`.

A peer is compared only under the rule its own movement and costs follow:

``octile/no-corner-cut``
    8 neighbours, diagonal sqrt 2, no diagonal past an obstacle (``MOVINGAI``): ours
    (astar, jps), scipy's csgraph ``dijkstra``, networkx's ``astar_path`` (octile h),
    python-pathfinding's ``AStarFinder`` (``DiagonalMovement.only_when_no_obstacle``).
``octile/corner-cut``
    the same costs, but a diagonal may pass between two obstacles: ours (astar, jps),
    scipy's ``dijkstra`` (the optimum), scikit-image's ``MCP_Geometric``
    (``fully_connected=True`` checks no corner), cstar-pathfinding's ``run_astar_2D``
    (C++ A*: octile h, no corner test), tcod's ``AStar`` (libtcod's A* on a float32 cost
    array, diagonal multiplier sqrt 2, no corner test) and tcod's ``Pathfinder`` on a
    ``SimpleGraph`` (integer costs: 70 straight, 99 diagonal, which only approximates
    1 : sqrt 2; see :func:`integer_octile_bound`).
``unit-diagonal/corner-cut``
    8 neighbours, every move costs 1, corners cut, Chebyshev h: ours (astar),
    pyastar2d (``allow_diagonal=True``; a move costs the weight of the cell entered, 1
    here, with no corner test, and its default heuristic with diagonals is the L-inf norm,
    i.e. Chebyshev), scikit-image's plain ``MCP`` (cost = sum of the cells entered).
``costmap/unit-diagonal/corner-cut``
    the same moves on a seeded costmap (:func:`instances.seeded_costs`), a move costing
    the cost of the cell entered: ours (astar), scipy's ``dijkstra`` on the directed
    graph (the optimum), pyastar2d (its weights, scaled to a smallest of 1, which it
    requires), scikit-image's plain ``MCP``, tcod's ``Pathfinder`` on a
    ``SimpleGraph(cardinal=1, diagonal=1)`` (exact: integer costs, Chebyshev h) and
    tcod's ``AStar`` with ``diagonal=1`` (an approximation with no fixed bound: its
    Euclidean h overestimates unit diagonals, and it stops when it generates the goal).
``costmap/octile/corner-cut``
    octile steps times the cost of the cell entered: ours (astar), scipy's ``dijkstra``,
    tcod's ``AStar`` (diagonal sqrt 2; no fixed bound: stopping when the goal is
    generated is exact only while entering the goal costs its bare step, i.e. the goal
    cell costs the map's smallest) and tcod's ``Pathfinder`` 70/99 (within
    :func:`integer_octile_bound`). No JPS (ours refuses non-uniform costs), no cstar
    (an occupancy grid only), no plain kernel (no costs), no pyastar2d (unit diagonals
    only), no ``MCP_Geometric`` (it charges the mean of the two cells: the next rule).
``costmap/octile/corner-cut/mean``
    octile steps times the mean of the two cells' costs (``cost_rule="mean"``): ours
    (astar), scipy's ``dijkstra`` on the directed graph of those weights, scikit-image's
    ``MCP_Geometric`` (``fully_connected=True``: a move between two cells costs their
    mean times its length, 1 or sqrt 2). pyastar2d and tcod charge the cell entered
    only: not compared here.

An engine is exact (``Engine.bound`` None: its cost must equal the optimum) or
approximates the rule within a relative bound it documents (its path is checked move by
move all the same, and the excess of its exact cost over the optimum is reported).

Every adapter builds its input from :func:`instances.cell_costs` (the cost of entering
each cell: 1 on every free cell of today's instances), so that an instance with a
costmap reaches the peers that take one with no change here but the rule's list.

Each peer's module is imported only inside its adapter, so that a missing peer costs one
line (:func:`available`) and importing this module imports none of them.
"""

from __future__ import annotations

import importlib
import math
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

import astar_study as ast
from astar_study.batch import repeat_timed
from astar_study.conventions import Conventions
from astar_study.kernels.plain import plain_astar, workspace
from astar_study.results import rows_cols
from instances import RULES, SQRT2, cell_costs

INSTALL_HINT = 'pip install -e ".[bench]"'

OURS_ASTAR = "ours astar (search)"
OURS_KERNEL = "ours astar (kernel)"
OURS_JPS = "ours jps (search)"
#: The yardstick of the speed target (:mod:`astar_study.kernels.plain`), not a peer to beat.
PLAIN = "plain Numba A* (kernel)"
#: The optimum where it runs: scipy's Dijkstra on the rule's move graph (else our A*).
SCIPY = "scipy dijkstra"
#: The order of our rows in the table, before every peer.
OUR_ORDER = (OURS_ASTAR, OURS_KERNEL, OURS_JPS, PLAIN)


@dataclass
class Outcome:
    """What one query of an engine returned: its path (or cost only) and expansions."""

    path: np.ndarray | None = None
    cost: float | None = None  # when the engine reports a cost, checked against the path
    expanded: int | None = None


@dataclass(frozen=True)
class Engine:
    """One engine under one rule.

    ``build(inst, conv)`` makes what a user makes once per map (timed apart);
    ``query(state, inst, conv)`` is the timed call, returning an :class:`Outcome`.
    ``kernel_timed`` engines return ``(seconds, Outcome)`` from ``query`` (their own
    timer). Above ``cap_size`` only the first query of a cell is timed, once. ``bound``
    is None for an exact engine; for one that only approximates the rule, the largest
    relative excess of its path's exact cost over the optimum that its approximation
    allows (checked, and the excess reported).
    """

    name: str
    rule: str
    query: Callable
    build: Callable | None = None
    requires: str | None = None  # importable module; None = ours
    cap_size: int | None = None
    kernel_timed: bool = False
    note: str = ""
    bound: float | None = None


def grid_edges(grid: np.ndarray, conventions: Conventions):
    """Undirected edges of the 8-connected move graph under a rule, each once.

    Returns
    -------
    u, v : ndarray of int64
        Flat cell ids ``row * cols + col``.
    w : ndarray of float64
        Step costs (1 or sqrt 2 under ``octile``).
    """
    rows, cols = grid.shape
    free = ~grid
    ids = np.arange(rows * cols, dtype=np.int64).reshape(rows, cols)
    us, vs, ws = [], [], []
    offsets = ((0, 1), (1, 0)) if conventions.connectivity == 4 else \
        ((0, 1), (1, 0), (1, 1), (1, -1))
    for dr, dc in offsets:
        rs = slice(0, rows - dr)
        cs = slice(max(0, -dc), cols - max(0, dc))
        rt = slice(dr, rows)
        ct = slice(max(0, -dc) + dc, cols - max(0, dc) + dc)
        ok = free[rs, cs] & free[rt, ct]
        diagonal = dr != 0 and dc != 0
        if diagonal and conventions.corner_cutting != "allowed":
            a = free[rt, cs]  # (r + dr, c)
            b = free[rs, ct]  # (r, c + dc)
            ok &= (a & b) if conventions.corner_cutting == "never" else (a | b)
        us.append(ids[rs, cs][ok])
        vs.append(ids[rt, ct][ok])
        step = SQRT2 if diagonal and conventions.step_cost == "octile" else 1.0
        ws.append(np.full(int(ok.sum()), step))
    return np.concatenate(us), np.concatenate(vs), np.concatenate(ws)


def _flat(inst) -> tuple:
    """(cols, start id, goal id) of an instance, ids ``row * cols + col``."""
    cols = inst.grid.shape[1]
    return (cols, inst.start[0] * cols + inst.start[1], inst.goal[0] * cols + inst.goal[1])


def _octile_flat(cols):
    def h(u, v):
        ur, uc = divmod(u, cols)
        vr, vc = divmod(v, cols)
        dr, dc = abs(ur - vr), abs(uc - vc)
        return max(dr, dc) + (SQRT2 - 1.0) * min(dr, dc)
    return h


# --------------------------------------------------------------------------- ours


def _costs_kw(inst) -> dict:
    """``costs=`` for our calls when the instance has a costmap (a package with
    ``search(..., costs=...)``), nothing otherwise."""
    return {} if inst.costs is None else {"costs": inst.costs}


def _ours_api(algorithm):
    def query(state, inst, conv):
        res = ast.search(inst.grid, inst.start, inst.goal, algorithm, conv,
                         **_costs_kw(inst))
        return Outcome(path=res.path, cost=res.cost if res.found else math.nan,
                       expanded=res.expanded)
    return query


def _ours_kernel(state, inst, conv):
    seconds = ast.time_query(inst.grid, inst.start, inst.goal, "astar", conv,
                             **_costs_kw(inst))
    res = ast.search(inst.grid, inst.start, inst.goal, "astar", conv, **_costs_kw(inst))
    return seconds, Outcome(path=res.path, cost=res.cost if res.found else math.nan,
                            expanded=res.expanded)


def _plain_kernel(state, inst, conv):
    """The straightforward Numba A* of :mod:`astar_study.kernels.plain`, timed as
    :func:`astar_study.time_query` times ours (:func:`astar_study.batch.repeat_timed`):
    the query repeated inside one jitted call, in a workspace already touched."""
    rows, cols = inst.grid.shape
    flat = np.ascontiguousarray(inst.grid, dtype=np.bool_).reshape(-1)
    _, s, t = _flat(inst)
    ws = workspace(rows * cols)
    out = []

    def run(times):
        t0 = time.perf_counter()
        out[:] = plain_astar(flat, rows, cols, s, t, times, False, ws)
        return time.perf_counter() - t0

    seconds = repeat_timed(run)
    expanded, cost = out
    return seconds, Outcome(cost=float(cost) if math.isfinite(cost) else math.nan,
                            expanded=int(expanded))


# --------------------------------------------------------------------------- scipy


def directed_weights(u, v, w, costs: np.ndarray, conventions) -> tuple:
    """The weights of the moves u -> v and v -> u of :func:`grid_edges`'s edges on a
    costmap: the step cost times the cost of the cell entered, or times the mean of the
    two cells under ``cost_rule="mean"`` (a field of the conventions on a package with
    costmaps). ``costs`` is :func:`instances.cell_costs`'s (1 on every free cell: both
    directions weigh ``w``)."""
    flat = costs.reshape(-1)
    if getattr(conventions, "cost_rule", "entered") == "mean":
        mean = w * (flat[u] + flat[v]) / 2.0
        return mean, mean
    return w * flat[v], w * flat[u]


def _scipy_build(inst, conv):
    import scipy.sparse

    u, v, w = grid_edges(inst.grid, conv)
    forward, backward = directed_weights(u, v, w, cell_costs(inst), conv)
    n = inst.grid.size
    # Both directions stored, so the query runs with directed=True (no symmetrising).
    return scipy.sparse.csr_matrix(
        (np.concatenate([forward, backward]), (np.concatenate([u, v]), np.concatenate([v, u]))),
        shape=(n, n),
    )


def _scipy_query(graph, inst, conv):
    from scipy.sparse.csgraph import dijkstra

    cols, s, t = _flat(inst)
    dist, pred = dijkstra(graph, directed=True, indices=s, return_predecessors=True)
    if not math.isfinite(dist[t]):
        return Outcome(cost=math.nan)
    cells = [t]
    while cells[-1] != s:
        cells.append(int(pred[cells[-1]]))
    cells = np.array(cells[::-1], dtype=np.int64)
    return Outcome(path=rows_cols(cells, cols), cost=float(dist[t]))


# --------------------------------------------------------------------------- networkx


def _networkx_build(inst, conv):
    import networkx as nx

    u, v, w = grid_edges(inst.grid, conv)
    g = nx.Graph()
    g.add_nodes_from(np.flatnonzero(~inst.grid.reshape(-1)).tolist())
    g.add_weighted_edges_from(zip(u.tolist(), v.tolist(), w.tolist()))
    return g, _octile_flat(inst.grid.shape[1])


def _networkx_query(state, inst, conv):
    import networkx as nx

    g, h = state
    cols, s, t = _flat(inst)
    cells = np.array(nx.astar_path(g, s, t, heuristic=h, weight="weight"), dtype=np.int64)
    return Outcome(path=rows_cols(cells, cols))


# --------------------------------------------------------------------------- pathfinding


def _pathfinding_build(inst, conv):
    from pathfinding.core.diagonal_movement import DiagonalMovement
    from pathfinding.core.grid import Grid
    from pathfinding.finder.a_star import AStarFinder

    # matrix values > 0 are walkable, with that weight (1: every move costs 1 or sqrt 2).
    grid = Grid(matrix=(~inst.grid).astype(np.int8).tolist())
    finder = AStarFinder(diagonal_movement=DiagonalMovement.only_when_no_obstacle)
    return grid, finder


def _pathfinding_query(state, inst, conv):
    grid, finder = state
    # find_path runs grid.cleanup() itself when the grid is dirty (a search leaves it
    # so); marking it dirty makes every timed call include that cleanup, the first too.
    grid.dirty = True
    start = grid.node(inst.start[1], inst.start[0])  # node(x=col, y=row)
    goal = grid.node(inst.goal[1], inst.goal[0])
    path, runs = finder.find_path(start, goal, grid)
    return Outcome(path=np.array([(n.y, n.x) for n in path], dtype=np.int64).reshape(-1, 2),
                   expanded=int(runs))


# --------------------------------------------------------------------------- pyastar2d


def _pyastar2d_build(inst, conv):
    # The weight of the cell entered; np.inf never improves a cost, so it blocks.
    # pyastar2d refuses weights below 1 (astar_path checks weights.min() >= 1, since its
    # unscaled Chebyshev h is admissible only then), so a costmap is divided by its
    # smallest free cost: the same optimal paths, priced in units of that cost (exact in
    # float32 where the smallest is 1 or a power of two and the costs are integers).
    c = cell_costs(inst)
    free = np.isfinite(c)
    smallest = float(c[free].min()) if free.any() else 1.0
    return (c / smallest).astype(np.float32)


def _pyastar2d_query(weights, inst, conv):
    import pyastar2d

    path = pyastar2d.astar_path(weights, inst.start, inst.goal, allow_diagonal=True,
                                heuristic_override=pyastar2d.Heuristic.DEFAULT)
    return Outcome(path=None if path is None else np.asarray(path, dtype=np.int64))


# --------------------------------------------------------------------------- scikit-image


def _mcp_build(geometric):
    def build(inst, conv):
        import skimage.graph

        costs = cell_costs(inst)  # infinite cost: impassable
        cls = skimage.graph.MCP_Geometric if geometric else skimage.graph.MCP
        return cls(costs, fully_connected=True)
    return build


def _mcp_query(geometric):
    def query(mcp, inst, conv):
        cum, _ = mcp.find_costs([inst.start], [inst.goal])
        cost = float(cum[inst.goal])
        if not geometric:
            # plain MCP counts the start cell's own cost too (1 without a costmap)
            cost -= float(cell_costs(inst)[inst.start])
        path = np.asarray(mcp.traceback(inst.goal), dtype=np.int64)
        return Outcome(path=path, cost=cost)
    return query


# --------------------------------------------------------------------------- cstar


def _cstar_build(inst, conv):
    if inst.costs is not None:
        raise ValueError("cstar-pathfinding takes an occupancy grid only, no cell costs")
    return np.ascontiguousarray(~inst.grid)  # True = walkable, C order as its C++ reads it


def _cstar_query(walkable, inst, conv):
    from cstar.pathfinding import run_astar_2D

    # (path (k, 2) of (row, col), cost, expansions, the expanded cells as a bool grid);
    # no path: an empty path and an infinite cost.
    path, cost, expansions, _ = run_astar_2D(walkable, inst.start[0], inst.start[1],
                                             inst.goal[0], inst.goal[1])
    return Outcome(path=np.asarray(path, dtype=np.int64).reshape(-1, 2),
                   cost=float(cost) if math.isfinite(cost) else math.nan,
                   expanded=int(expansions))


# --------------------------------------------------------------------------- tcod

#: tcod ``AStar`` sums its costs in float32 (its g and f arrays are C floats): a sum of
#: n moves is off by less than n * 2**-24 of itself (6.6e-5 at the ~1,100 moves of a
#: corner-to-corner path on 1024 x 1024), and a choice between two paths whose computed
#: costs are each that far off errs by less than about twice it; 2e-4 covers paths of up
#: to 1,600 moves.
TCOD_ASTAR_BOUND = 2e-4
#: The integer steps of tcod's ``SimpleGraph`` (its own examples' 70 and 99).
TCOD_CARDINAL, TCOD_DIAGONAL = 70, 99


def integer_octile_bound(cardinal: int, diagonal: int) -> float:
    """The largest relative excess over the octile optimum of a path that is optimal for
    integer steps ``cardinal`` (straight) and ``diagonal``.

    With r = diagonal / cardinal, the integers price a straight move as octile does and
    a diagonal r / sqrt 2 times dearer, so a path's integer cost (in units of
    ``cardinal``) lies between m and M times its octile cost, m = min(1, r / sqrt 2),
    M = max(1, r / sqrt 2), for every path; the path that is optimal for the integers
    then costs at most k = M / m = max(r / sqrt 2, sqrt 2 / r) times the octile optimum.
    The same holds with cell costs (each move is scaled the same way).

    Examples
    --------
    >>> round(integer_octile_bound(2, 3), 4), round(integer_octile_bound(70, 99), 7)
    (0.0607, 5.1e-05)
    """
    r = diagonal / cardinal
    return max(r / SQRT2, SQRT2 / r) - 1.0


def _tcod_astar_build(inst, conv):
    import tcod.path

    # The cost of the cell entered, float32 (tcod reads float32 arrays natively); 0
    # blocks a cell, so the infinite costs of obstacles become 0. Indexed [i, j]: tcod's
    # "x" is the first index, the row.
    c = cell_costs(inst)
    cost = np.where(np.isfinite(c), c, 0.0).astype(np.float32)
    return tcod.path.AStar(cost, diagonal=SQRT2 if conv.step_cost == "octile" else 1.0)


def _tcod_astar_query(astar, inst, conv):
    # get_path lists the cells after the start, or nothing when there is no path.
    steps = astar.get_path(inst.start[0], inst.start[1], inst.goal[0], inst.goal[1])
    if not steps and inst.start != inst.goal:
        return Outcome(cost=math.nan)
    return Outcome(path=np.array([inst.start, *steps], dtype=np.int64).reshape(-1, 2))


def integer_costs(inst) -> np.ndarray:
    """The cell costs as tcod's integer graphs take them: 0 blocks a cell; the smallest
    signed type that holds them. A costmap of non-integers would need scaling and
    rounding (another approximation), so it is refused."""
    c = cell_costs(inst)
    free = np.isfinite(c)
    if not np.array_equal(c[free], np.round(c[free])):
        raise ValueError("tcod's SimpleGraph takes integer cell costs; scale and round the "
                         "costmap first")
    top = float(c[free].max()) if free.any() else 1.0
    dtype = np.int8 if top <= 127 else np.int32
    return np.where(free, c, 0).astype(dtype)


def _tcod_graph_build(cardinal: int, diagonal: int):
    def build(inst, conv):
        import tcod.path

        # A move costs the entered cell's cost times `cardinal` or `diagonal`; every
        # direction is an edge with no condition, so diagonals cut corners. Its heuristic
        # is the integer octile distance (greed 1), admissible for these steps.
        return tcod.path.SimpleGraph(cost=integer_costs(inst), cardinal=cardinal,
                                     diagonal=diagonal)
    return build


def _tcod_graph_query(graph, inst, conv):
    import tcod.path

    # A new Pathfinder per query, as tcod.path.path2d makes (its distance and travel
    # arrays are the per-query state); A* from the root (start) until the goal is popped.
    pf = tcod.path.Pathfinder(graph)
    pf.add_root(inst.start)
    path = pf.path_to(inst.goal)  # root first; [goal] alone when unreachable
    if len(path) == 1 and inst.start != inst.goal:
        return Outcome(cost=math.nan)
    return Outcome(path=np.asarray(path, dtype=np.int64))


# --------------------------------------------------------------------------- the table


def _ours(rule: str) -> list:
    out = [
        Engine(OURS_ASTAR, rule, _ours_api("astar")),
        Engine(OURS_KERNEL, rule, _ours_kernel, kernel_timed=True,
               note="time_query: repeated inside one jitted call"),
    ]
    if rule.startswith("octile"):
        out.append(Engine(OURS_JPS, rule, _ours_api("jps")))
    return out


def engines(rule: str) -> list:
    """The engines compared under ``rule`` (ours first; the first is the reference)."""
    if rule == "octile/no-corner-cut":
        return _ours(rule) + [
            Engine(PLAIN, rule, _plain_kernel, kernel_timed=True,
                   note="astar_study.kernels.plain: the speed target's yardstick, timed as "
                        "time_query"),
            Engine(SCIPY, rule, _scipy_query, _scipy_build, "scipy",
                   note="single-source, all cells; path read from predecessors"),
            Engine("networkx astar_path", rule, _networkx_query, _networkx_build, "networkx",
                   cap_size=256, note="octile h"),
            Engine("pathfinding AStarFinder", rule, _pathfinding_query, _pathfinding_build,
                   "pathfinding", cap_size=256,
                   note="only_when_no_obstacle; time includes its grid.cleanup()"),
        ]
    if rule == "octile/corner-cut":
        bound = integer_octile_bound(TCOD_CARDINAL, TCOD_DIAGONAL)
        return _ours(rule) + [
            Engine(SCIPY, rule, _scipy_query, _scipy_build, "scipy",
                   note="single-source, all cells; path read from predecessors; the "
                        "optimum the others are checked against"),
            Engine("skimage MCP_Geometric", rule, _mcp_query(True), _mcp_build(True),
                   "skimage", note="Dijkstra; path by traceback"),
            Engine("cstar run_astar_2D", rule, _cstar_query, _cstar_build,
                   "cstar.pathfinding",
                   note="C++ A*, octile h, diagonal whenever the diagonal cell is free, "
                        "goal on expansion; also returns an expanded-cells grid"),
            Engine("tcod AStar", rule, _tcod_astar_query, _tcod_astar_build, "tcod",
                   bound=TCOD_ASTAR_BOUND,
                   note="libtcod's A*: float32 cost array, diagonal x sqrt 2, no corner "
                        "test, Euclidean h, stops when the goal is first generated (the "
                        "goal's neighbours have h equal to their step, so the first one "
                        "expanded is on an optimal path); its float32 sums allow a path "
                        "longer by rounding"),
            Engine(f"tcod Pathfinder {TCOD_CARDINAL}/{TCOD_DIAGONAL}", rule,
                   _tcod_graph_query, _tcod_graph_build(TCOD_CARDINAL, TCOD_DIAGONAL),
                   "tcod", bound=bound,
                   note=f"SimpleGraph(cardinal={TCOD_CARDINAL}, diagonal={TCOD_DIAGONAL}): "
                        "integer steps only APPROXIMATE octile (99/70 = 1.41429 for "
                        "sqrt 2 = 1.41421), so its optimal path may cost more under the "
                        "exact rule; A* with integer octile h, goal on expansion, a new "
                        "Pathfinder per query (as path2d)"),
        ]
    if rule == "unit-diagonal/corner-cut":
        return _ours(rule) + [
            Engine("pyastar2d", rule, _pyastar2d_query, _pyastar2d_build, "pyastar2d",
                   note="allow_diagonal=True, Heuristic.DEFAULT (L-inf)"),
            Engine("skimage MCP", rule, _mcp_query(False), _mcp_build(False), "skimage",
                   note="Dijkstra; path by traceback"),
        ]
    if rule in ("costmap/unit-diagonal/corner-cut", "costmap/octile/corner-cut",
                "costmap/octile/corner-cut/mean"):
        return _ours(rule) + [_scipy_engine(rule)] + _costmap_peers(rule)
    raise ValueError(f"unknown rule {rule!r}; choose one of {list(RULES)}")


def _scipy_engine(rule: str) -> Engine:
    cell = ("the mean of its two cells' costs" if rule.endswith("/mean")
            else "the cost of the cell entered")
    return Engine(SCIPY, rule, _scipy_query, _scipy_build, "scipy",
                  note="single-source, all cells, on the directed graph of the rule's moves "
                       f"(each weighs its step times {cell}); path read from predecessors; "
                       "the optimum the others are checked against")


#: What tcod's ``AStar`` is on a costmap: no fixed bound (``Engine.bound`` inf: its cost
#: is checked against the optimum from below only, and its excess reported).
TCOD_ASTAR_COSTMAP_NOTE = (
    "libtcod's A* on the float32 costmap: a move costs the entered cell's cost times 1 or "
    "`diagonal`; Euclidean h, unscaled; it stops when it first GENERATES the goal, which "
    "is optimal only while entering the goal costs its bare step (a goal cell of the map's "
    "smallest cost) and h is admissible: an APPROXIMATION with no fixed bound here")


def _costmap_peers(rule: str) -> list:
    """The peers of the costmap rules (:func:`engines`)."""
    if rule == "costmap/octile/corner-cut/mean":
        return [
            Engine("skimage MCP_Geometric", rule, _mcp_query(True), _mcp_build(True),
                   "skimage",
                   note="Dijkstra on the costmap: a move costs the mean of its two cells "
                        "times its length (1 or sqrt 2), with no corner test; path by "
                        "traceback"),
        ]
    if rule == "costmap/unit-diagonal/corner-cut":
        return [
            Engine("pyastar2d", rule, _pyastar2d_query, _pyastar2d_build, "pyastar2d",
                   note="allow_diagonal=True, Heuristic.DEFAULT (L-inf); weights = the "
                        "costmap over its smallest free cost (pyastar2d refuses weights "
                        "below 1), float32"),
            Engine("skimage MCP", rule, _mcp_query(False), _mcp_build(False), "skimage",
                   note="Dijkstra on the costmap (a move costs the cell entered, "
                        "diagonals too); path by traceback; the start cell's cost taken "
                        "off its cumulative cost"),
            Engine("tcod Pathfinder 1/1", rule, _tcod_graph_query, _tcod_graph_build(1, 1),
                   "tcod",
                   note="SimpleGraph(cardinal=1, diagonal=1) on the integer costmap: a move "
                        "costs the entered cell's cost; integer Chebyshev h (greed 1 = the "
                        "smallest cost), goal on expansion: exact"),
            Engine("tcod AStar", rule, _tcod_astar_query, _tcod_astar_build, "tcod",
                   bound=math.inf,
                   note=TCOD_ASTAR_COSTMAP_NOTE + "; with diagonal=1 its Euclidean h "
                        "overestimates too (sqrt 2 for one diagonal move)"),
        ]
    return [
        Engine("tcod AStar", rule, _tcod_astar_query, _tcod_astar_build, "tcod",
               bound=math.inf, note=TCOD_ASTAR_COSTMAP_NOTE + " (diagonal=sqrt 2)"),
        Engine(f"tcod Pathfinder {TCOD_CARDINAL}/{TCOD_DIAGONAL}", rule,
               _tcod_graph_query, _tcod_graph_build(TCOD_CARDINAL, TCOD_DIAGONAL),
               "tcod", bound=integer_octile_bound(TCOD_CARDINAL, TCOD_DIAGONAL),
               note=f"SimpleGraph(cardinal={TCOD_CARDINAL}, diagonal={TCOD_DIAGONAL}) on the "
                    "integer costmap: integer steps APPROXIMATE octile (the bound holds with "
                    "cell costs: every move is scaled alike), integer octile h, goal on "
                    "expansion"),
    ]


#: Module name -> whether it imported (asked once per process).
_AVAILABLE: dict = {}


def available(module: str | None) -> bool:
    """Whether a peer's module imports; prints one line (once) when it does not."""
    if module is None:
        return True
    if module not in _AVAILABLE:
        try:
            importlib.import_module(module)
            _AVAILABLE[module] = True
        except Exception as exc:  # ImportError, or a broken install
            _AVAILABLE[module] = False
            print(f"skipping {module}: not importable ({type(exc).__name__}); install the "
                  f"peers with {INSTALL_HINT}", file=sys.stderr)
    return _AVAILABLE[module]
