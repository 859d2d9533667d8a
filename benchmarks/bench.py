"""Speed against the Python peers, on the same seeded instances under matching rules.

    python benchmarks/bench.py                     # the table (about 5-10 min on 2 cores)
    python benchmarks/bench.py --quick             # a tiny run, to reports/fast/results/
    python benchmarks/bench.py --memory --startup  # the memory and start-up figures
    python benchmarks/bench.py --all               # all three

It installs nothing. The peers come with the optional extra
(``pip install -e ".[bench]"``: pyastar2d, pathfinding, networkx, scikit-image; scipy is a
runtime dependency); a peer that is not importable is skipped with one line saying so.

Every engine runs on the same instances: square ``size x size`` maps drawn by
:func:`astar_study.random_grid` with ``solvable=True`` under the rule of the row, from the
top-left to the bottom-right corner, one seed per (size, density, query). A peer is
compared only under the rule its own movement and costs follow (the table says which):

``octile/no-corner-cut``
    8 neighbours, diagonal sqrt 2, no diagonal past an obstacle (``MOVINGAI``): ours
    (astar, jps), scipy's csgraph ``dijkstra``, networkx's ``astar_path`` (octile h),
    python-pathfinding's ``AStarFinder`` (``DiagonalMovement.only_when_no_obstacle``).
``octile/corner-cut``
    the same costs, but a diagonal may pass between two obstacles: ours (astar, jps),
    scikit-image's ``MCP_Geometric`` (``fully_connected=True`` checks no corner).
``unit-diagonal/corner-cut``
    8 neighbours, every move costs 1, corners cut, Chebyshev h: ours (astar),
    pyastar2d (``allow_diagonal=True``; a move costs the weight of the cell entered, 1
    here, with no corner test, and its default heuristic with diagonals is the L-inf norm,
    i.e. Chebyshev), scikit-image's plain ``MCP`` (cost = sum of the cells entered).

Timing. Each engine is timed on each instance back to back (the garbage collector off,
as ``timeit`` does), repeating the call until ``--budget`` seconds or ``--max-reps`` calls
and keeping the median. Ours are timed twice: through ``astar_study.search`` (the public
API, the fair comparison with the peers, whose times include their Python wrappers) and
at kernel level with :func:`astar_study.time_query` (the query repeated inside one jitted
call and divided, without the wrapper). Work that a user does once per map (scipy's and
networkx's graphs, python-pathfinding's ``Grid``, pyastar2d's float32 weights, the MCP
object) is timed separately in ``build_ms``. The ratio to ours is the peer's time over
our API A* time on the same instance, and the median of those ratios is reported.

Every instance's costs are checked: every engine's path is checked move by move under the
rule (endpoints, adjacency, free cells, corner rule) and its cost recomputed, and all
costs must agree with our A*'s to 1e-9 relative. A disagreement is printed loudly and
makes the command exit with status 1 (after the results are written).

References
----------
N. Sturtevant, "Benchmarks for Grid-Based Pathfinding", IEEE TCIAIG 4(2), 2012 (the
octile, no-corner-cutting rule).
"""

from __future__ import annotations

import argparse
import datetime as _dt
import functools
import gc
import importlib
import json
import math
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import textwrap
import time
import timeit
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Optional

import numpy as np

import astar_study as ast
from astar_study.conventions import MOVINGAI, Conventions
from astar_study.maps.grids import data_path
from astar_study.results import rows_cols
from astar_study.study.outputs import atomic_file

#: The clone of the repository this script belongs to (benchmarks/ is its subfolder).
ROOT = Path(__file__).resolve().parents[1]

SQRT2 = math.sqrt(2.0)
#: Relative tolerance of the cost check (sums of sqrt 2 in different orders differ ~1e-15).
REL_TOL = 1e-9
INSTALL_HINT = 'pip install -e ".[bench]"'

#: The rules, by name: our conventions for each. Ties toward larger g everywhere (the
#: usual choice; the peers' own tie orders differ and are not configurable).
RULES: dict[str, Conventions] = {
    "octile/no-corner-cut": MOVINGAI,
    "octile/corner-cut": MOVINGAI.replace(corner_cutting="allowed"),
    "unit-diagonal/corner-cut": Conventions(
        connectivity=8, step_cost="unit", heuristic="chebyshev", corner_cutting="allowed",
        goal_test="expand", tie_break="larger_g",
    ),
}

#: Targets of the performance issue (README "Performance").
TARGET_EXP_PER_S = 10e6  # A*, MOVINGAI, 1024 x 1024 at 20 %
#: The target's premise: "a straightforward Numba A* reaches about 6 million" (PLAIN).
PREMISE_EXP_PER_S = 6e6
TARGET_PYASTAR2D = 0.67  # our time / pyastar2d's, at 256 and 1024, on its rule
TARGET_PATHFINDING = 100.0  # python-pathfinding's time / ours
TARGET_SCIPY = 5.0  # scipy dijkstra's time / ours
TARGET_BYTES_PER_CELL = 40.0  # peak RSS of one 4096 x 4096 search, beyond the grid
TARGET_COLD_S = 20.0
TARGET_WARM_S = 2.0
TARGET_THREAD_SPEEDUP = 1.8  # search_many on 2 threads over the same call on 1
TARGET_OVERHEAD_US = 2.0  # search_many's time per query beyond the kernel's, 20 x 20


# --------------------------------------------------------------------------- the machine


def cpu_jiffies(path: str = "/proc/stat") -> Optional[tuple]:
    """(stolen, wanted) CPU time of all CPUs since boot, in jiffies, from the ``cpu`` line
    of ``/proc/stat`` (Linux), or None where it cannot be read.

    ``stolen`` is the time a virtual CPU was ready to run while the hypervisor ran
    something else; ``wanted`` is every non-idle time, stolen included (user, nice,
    system, irq, softirq, steal: a CPU with nothing to run accrues no steal, so idle time
    is left out)."""
    try:
        with open(path) as fh:
            fields = fh.readline().split()
        # user nice system idle iowait irq softirq steal (guest time is inside user)
        user, nice, system, _idle, _iowait, irq, softirq, steal = map(int, fields[1:9])
    except (OSError, ValueError):
        return None
    if fields[0] != "cpu":
        return None
    return steal, user + nice + system + irq + softirq + steal


class StealMeter:
    """The share of the CPU time wanted while a ``with`` block ran that the hypervisor
    gave to others (``share``, from :func:`cpu_jiffies`; None where that is unknown or
    nothing ran). A few per cent is usual on a shared VM; tens of per cent mean the
    machine was busy elsewhere, and every time measured in the block is inflated."""

    def __init__(self, path: str = "/proc/stat"):
        self.path = path
        self.share: Optional[float] = None

    def __enter__(self) -> "StealMeter":
        self._before = cpu_jiffies(self.path)
        return self

    def __exit__(self, *exc) -> bool:
        after = cpu_jiffies(self.path)
        if self._before is not None and after is not None and after[1] > self._before[1]:
            self.share = (after[0] - self._before[0]) / (after[1] - self._before[1])
        return False


def steal_text(share: Optional[float]) -> str:
    """A :class:`StealMeter` share as text: ``"1.6 %"``, or ``"unknown"`` where the
    machine does not report stolen time (``None``)."""
    return "unknown" if share is None else f"{100 * share:.1f} %"


def _python_loop(n: int) -> int:
    s = 0
    for i in range(n):
        s += i & 7
    return s


_CHASE = None


def _chase(nxt: np.ndarray, steps: int) -> int:
    """Follow ``steps`` links of the permutation ``nxt`` (jitted on first use)."""
    global _CHASE
    if _CHASE is None:
        import numba

        @numba.njit(cache=False)
        def chase(nxt, steps):
            i = 0
            for _ in range(steps):
                i = nxt[i]
            return i

        _CHASE = chase
    return _CHASE(nxt, steps)


_CHASE_ROWS = None


def _chase_rows(nxt_rows: np.ndarray, steps: int) -> np.ndarray:
    """:func:`_chase` through each row of ``nxt_rows`` (one permutation per row), the rows
    spread over Numba's threads by ``prange``: the same work on 1 thread or 2, none of it
    ours, so its 2-thread speed-up is what the machine allows a memory-bound loop at that
    moment (jitted on first use)."""
    global _CHASE_ROWS
    if _CHASE_ROWS is None:
        import numba

        @numba.njit(parallel=True, cache=False)
        def chase_rows(nxt_rows, steps):
            out = np.empty(nxt_rows.shape[0], np.int64)
            for r in numba.prange(nxt_rows.shape[0]):
                i = 0
                for _ in range(steps):
                    i = nxt_rows[r, i]
                out[r] = i
            return out

        _CHASE_ROWS = chase_rows
    return _CHASE_ROWS(nxt_rows, steps)


def machine_reference(repeats: int = 5, seed: int = 0) -> dict:
    """The machine's own speed, by three fixed workloads that run none of our code: a
    pure-Python loop (ns per iteration: the interpreter, i.e. the core's clock), one
    copy of a 64 MB array (GB/s read + written: memory bandwidth), and a chase of 2**20
    random links through a 32 MB int64 permutation (ns per dependent load: memory
    latency, which the A* loop waits on at 1024 x 1024). Best of ``repeats`` each.

    A VM's speed drifts (here by up to 2x within an hour) in ways its stolen time does
    not show (:class:`StealMeter`: 2-6 % in a run where A* ran at half its best speed);
    these figures, taken at the start and the end of a run, say how fast the machine was.
    """
    def best(fn):  # timeit's own loop: the fastest of ``repeats`` single calls
        return min(timeit.repeat(fn, number=1, repeat=repeats))

    n_loop = 1_000_000
    a = np.ones(8 * 2**20)  # 64 MB
    b = np.empty_like(a)
    nxt = np.random.default_rng(seed).permutation(4 * 2**20).astype(np.int64)  # 32 MB
    steps = 2**20
    _chase(nxt, 16)  # compile outside the timing
    return dict(python_loop_ns=best(lambda: _python_loop(n_loop)) / n_loop * 1e9,
                copy_gb_s=2 * a.nbytes / best(lambda: np.copyto(b, a)) / 1e9,
                chase_ns=best(lambda: _chase(nxt, steps)) / steps * 1e9)


def reference_text(ref: Optional[dict]) -> str:
    """A :func:`machine_reference` reading as one line of text (``"not measured"`` for
    none), as the bench's markdown and the benchmark scripts print it."""
    if not ref:
        return "not measured"
    return (f"Python loop {ref['python_loop_ns']:.1f} ns/iteration, copy "
            f"{ref['copy_gb_s']:.1f} GB/s, dependent load {ref['chase_ns']:.1f} ns")


# --------------------------------------------------------------------------- instances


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
    """

    grid: np.ndarray
    start: tuple
    goal: tuple
    size: int
    density: float
    query: int
    seed: int
    draws: int


def instance_seed(size: int, density: float, query: int) -> int:
    """The seed of one query: the same for every rule and engine, readable by eye."""
    return 1_000_000 * int(size) + 1_000 * int(round(100 * density)) + int(query)


def make_instances(size: int, density: float, queries: int, conventions) -> list:
    """The ``queries`` seeded corner-to-corner instances of one (size, density) cell,
    each solvable under ``conventions`` (a rule's conventions or a preset name)."""
    out = []
    for q in range(queries):
        seed = instance_seed(size, density, q)
        m = ast.random_grid((size, size), density, seed, solvable=True,
                            conventions=conventions)
        out.append(BenchInstance(m.grid, m.start, m.goal, size, density, q, seed, m.draws))
    return out


# --------------------------------------------------------------------------- checks


def path_cost(grid, path, start, goal, conventions) -> float:
    """Cost of ``path`` under ``conventions``, after checking it move by move.

    Parameters
    ----------
    grid : ndarray of bool, shape (rows, cols)
    path : array_like of int, shape (k, 2)
        (row, col) cells, start first.
    start, goal : tuple of int
    conventions : Conventions or str

    Returns
    -------
    float
        The sum of the step costs.

    Raises
    ------
    ValueError
        If the path does not run from start to goal, leaves the grid, enters an obstacle,
        makes a move that is not to a neighbour, or passes a corner the rule forbids.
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
        a = grid[r[:-1][diag] + dr[diag], c[:-1][diag]]
        b = grid[r[:-1][diag], c[:-1][diag] + dc[diag]]
        bad = (a | b) if conv.corner_cutting == "never" else (a & b)
        if bad.any():
            k = int(np.flatnonzero(diag)[np.argmax(bad)])
            raise ValueError(f"diagonal {tuple(p[k])} -> {tuple(p[k + 1])} cuts a corner "
                             f"forbidden by corner_cutting={conv.corner_cutting!r}")
    if conv.step_cost == "octile":
        # Straight moves first, then the diagonals: the same sum as a step-by-step one
        # to ~1e-15, far inside REL_TOL.
        return float(np.count_nonzero(~diag)) + SQRT2 * float(np.count_nonzero(diag))
    return float(len(d))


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


# --------------------------------------------------------------------------- engines


@dataclass
class Outcome:
    """What one query of an engine returned: its path (or cost only) and expansions."""

    path: Optional[np.ndarray] = None
    cost: Optional[float] = None  # when the engine reports a cost, checked against the path
    expanded: Optional[int] = None


@dataclass(frozen=True)
class Engine:
    """One engine under one rule.

    ``build(inst, conv)`` makes what a user makes once per map (timed apart);
    ``query(state, inst, conv)`` is the timed call, returning an :class:`Outcome`.
    ``kernel_timed`` engines return ``(seconds, Outcome)`` from ``query`` (their own
    timer). Above ``cap_size`` only the first query of a cell is timed, once.
    """

    name: str
    rule: str
    query: Callable
    build: Optional[Callable] = None
    requires: Optional[str] = None  # importable module; None = ours
    cap_size: Optional[int] = None
    kernel_timed: bool = False
    note: str = ""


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


def _octile_flat(cols):
    def h(u, v):
        ur, uc = divmod(u, cols)
        vr, vc = divmod(v, cols)
        dr, dc = abs(ur - vr), abs(uc - vc)
        return max(dr, dc) + (SQRT2 - 1.0) * min(dr, dc)
    return h


# Ours.
def _ours_api(algorithm):
    def query(state, inst, conv):
        res = ast.search(inst.grid, inst.start, inst.goal, algorithm, conv)
        return Outcome(path=res.path, cost=res.cost if res.found else math.nan,
                       expanded=res.expanded)
    return query


def _ours_kernel(state, inst, conv):
    seconds = ast.time_query(inst.grid, inst.start, inst.goal, "astar", conv)
    res = ast.search(inst.grid, inst.start, inst.goal, "astar", conv)
    return seconds, Outcome(path=res.path, cost=res.cost if res.found else math.nan,
                            expanded=res.expanded)


def _plain_kernel(state, inst, conv):
    """The straightforward Numba A* of :mod:`astar_study.kernels.plain`, timed as
    :func:`astar_study.time_query` times ours (:func:`astar_study.batch.repeat_timed`):
    the query repeated inside one jitted call, in a workspace already touched."""
    from astar_study.batch import repeat_timed
    from astar_study.kernels.plain import plain_astar, workspace

    rows, cols = inst.grid.shape
    flat = np.ascontiguousarray(inst.grid, dtype=np.bool_).reshape(-1)
    s = inst.start[0] * cols + inst.start[1]
    t = inst.goal[0] * cols + inst.goal[1]
    ws = workspace(rows * cols)
    out = []

    def run(times):
        t0 = time.perf_counter()
        out[:] = plain_astar(flat, rows, cols, s, t, times, False, *ws)
        return time.perf_counter() - t0

    seconds = repeat_timed(run)
    expanded, cost = out
    return seconds, Outcome(cost=float(cost) if math.isfinite(cost) else math.nan,
                            expanded=int(expanded))


# scipy.
def _scipy_build(inst, conv):
    import scipy.sparse

    u, v, w = grid_edges(inst.grid, conv)
    n = inst.grid.size
    # Both directions stored, so the query runs with directed=True (no symmetrising).
    return scipy.sparse.csr_matrix(
        (np.concatenate([w, w]), (np.concatenate([u, v]), np.concatenate([v, u]))),
        shape=(n, n),
    )


def _scipy_query(graph, inst, conv):
    from scipy.sparse.csgraph import dijkstra

    cols = inst.grid.shape[1]
    s = inst.start[0] * cols + inst.start[1]
    t = inst.goal[0] * cols + inst.goal[1]
    dist, pred = dijkstra(graph, directed=True, indices=s, return_predecessors=True)
    if not math.isfinite(dist[t]):
        return Outcome(cost=math.nan)
    cells = [t]
    while cells[-1] != s:
        cells.append(int(pred[cells[-1]]))
    cells = np.array(cells[::-1], dtype=np.int64)
    return Outcome(path=rows_cols(cells, cols), cost=float(dist[t]))


# networkx.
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
    cols = inst.grid.shape[1]
    s = inst.start[0] * cols + inst.start[1]
    t = inst.goal[0] * cols + inst.goal[1]
    cells = np.array(nx.astar_path(g, s, t, heuristic=h, weight="weight"), dtype=np.int64)
    return Outcome(path=rows_cols(cells, cols))


# python-pathfinding.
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


# pyastar2d.
def _pyastar2d_build(inst, conv):
    return np.where(inst.grid, np.inf, 1.0).astype(np.float32)


def _pyastar2d_query(weights, inst, conv):
    import pyastar2d

    path = pyastar2d.astar_path(weights, inst.start, inst.goal, allow_diagonal=True,
                                heuristic_override=pyastar2d.Heuristic.DEFAULT)
    return Outcome(path=None if path is None else np.asarray(path, dtype=np.int64))


# scikit-image.
def _mcp_build(geometric):
    def build(inst, conv):
        import skimage.graph

        costs = np.where(inst.grid, np.inf, 1.0)  # infinite cost: impassable
        cls = skimage.graph.MCP_Geometric if geometric else skimage.graph.MCP
        return cls(costs, fully_connected=True)
    return build


def _mcp_query(geometric):
    def query(mcp, inst, conv):
        cum, _ = mcp.find_costs([inst.start], [inst.goal])
        cost = float(cum[inst.goal])
        if not geometric:
            cost -= 1.0  # plain MCP counts the start cell's own cost (1) too
        path = np.asarray(mcp.traceback(inst.goal), dtype=np.int64)
        return Outcome(path=path, cost=cost)
    return query


OURS_ASTAR = "ours astar (search)"
OURS_KERNEL = "ours astar (kernel)"
OURS_JPS = "ours jps (search)"
#: The yardstick of the speed target (:mod:`astar_study.kernels.plain`), not a peer to beat.
PLAIN = "plain Numba A* (kernel)"


def engines(rule: str) -> list:
    """The engines compared under ``rule`` (ours first; the first is the reference)."""
    ours = [
        Engine(OURS_ASTAR, rule, _ours_api("astar")),
        Engine(OURS_KERNEL, rule, _ours_kernel, kernel_timed=True,
               note="time_query: repeated inside one jitted call"),
    ]
    if rule.startswith("octile"):
        ours.append(Engine(OURS_JPS, rule, _ours_api("jps")))
    if rule == "octile/no-corner-cut":
        return ours + [
            Engine(PLAIN, rule, _plain_kernel, kernel_timed=True,
                   note="astar_study.kernels.plain: the speed target's yardstick, timed as "
                        "time_query"),
            Engine("scipy dijkstra", rule, _scipy_query, _scipy_build, "scipy",
                   note="single-source, all cells; path read from predecessors"),
            Engine("networkx astar_path", rule, _networkx_query, _networkx_build, "networkx",
                   cap_size=256, note="octile h"),
            Engine("pathfinding AStarFinder", rule, _pathfinding_query, _pathfinding_build,
                   "pathfinding", cap_size=256,
                   note="only_when_no_obstacle; time includes its grid.cleanup()"),
        ]
    if rule == "octile/corner-cut":
        return ours + [
            Engine("skimage MCP_Geometric", rule, _mcp_query(True), _mcp_build(True),
                   "skimage", note="Dijkstra; path by traceback"),
        ]
    if rule == "unit-diagonal/corner-cut":
        return ours + [
            Engine("pyastar2d", rule, _pyastar2d_query, _pyastar2d_build, "pyastar2d",
                   note="allow_diagonal=True, Heuristic.DEFAULT (L-inf)"),
            Engine("skimage MCP", rule, _mcp_query(False), _mcp_build(False), "skimage",
                   note="Dijkstra; path by traceback"),
        ]
    raise ValueError(f"unknown rule {rule!r}; choose one of {list(RULES)}")


#: Module name -> whether it imported (asked once per process).
_AVAILABLE: dict = {}


def available(module: Optional[str]) -> bool:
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


# --------------------------------------------------------------------------- timing


def time_call(fn: Callable, budget: float, max_reps: int):
    """(median seconds, last result) of ``fn()`` called until ``budget`` seconds or
    ``max_reps`` calls, at least once, with the garbage collector off (as ``timeit``)."""
    times = []
    out = None
    enabled = gc.isenabled()
    gc.disable()
    try:
        total = 0.0
        while True:
            t0 = time.perf_counter()
            out = fn()
            dt = time.perf_counter() - t0
            times.append(dt)
            total += dt
            if len(times) >= max_reps or total >= budget:
                break
    finally:
        if enabled:
            gc.enable()
    return statistics.median(times), out


def warm_up() -> None:
    """Compile (or load from the cache) every kernel the bench calls, outside the timing."""
    g = np.zeros((6, 6), bool)
    for conv in RULES.values():
        ast.search(g, (0, 0), (5, 5), "astar", conv)
        ast.time_query(g, (0, 0), (5, 5), "astar", conv, repeats=1)
        if conv.step_cost == "octile":
            ast.search(g, (0, 0), (5, 5), "jps", conv)


def run_cell(rule: str, size: int, density: float, queries: int, budget: float,
             max_reps: int, log=print) -> tuple[list, list]:
    """Time every available engine of ``rule`` on the instances of one cell.

    Returns
    -------
    runs : list of dict
        One row per (instance, engine): seconds, build seconds, expansions, cost.
    problems : list of str
        Cost disagreements and invalid paths, already printed.
    """
    conv = RULES[rule]
    todo = [e for e in engines(rule) if available(e.requires)]
    runs, problems = [], []
    for inst in make_instances(size, density, queries, conv):
        costs = {}
        for e in todo:
            capped = e.cap_size is not None and size > e.cap_size
            if capped and inst.query > 0:
                continue
            state, build_s = None, math.nan
            if e.build is not None:
                t0 = time.perf_counter()
                state = e.build(inst, conv)
                build_s = time.perf_counter() - t0
            if e.kernel_timed:
                seconds, out = e.query(state, inst, conv)
            else:
                reps = 1 if capped else max_reps
                seconds, out = time_call(lambda: e.query(state, inst, conv), budget, reps)
            del state
            cost = math.nan
            if out.path is not None and len(out.path):
                try:
                    cost = path_cost(inst.grid, out.path, inst.start, inst.goal, conv)
                    if out.cost is not None and abs(out.cost - cost) > REL_TOL * max(1, cost):
                        raise ValueError(f"reported cost {out.cost!r} != its path's {cost!r}")
                except ValueError as exc:
                    problems.append(f"{rule} {size} {density} seed {inst.seed}: "
                                    f"{e.name}: invalid path: {exc}")
                    cost = math.nan
            elif out.cost is not None:
                cost = out.cost
            costs[e.name] = cost
            runs.append(dict(
                rule=rule, size=size, density=density, query=inst.query, seed=inst.seed,
                engine=e.name, seconds=seconds, build_seconds=build_s,
                expanded=out.expanded, cost=cost, capped=capped,
            ))
        for msg in cost_disagreements(costs, OURS_ASTAR):
            problems.append(f"{rule} {size} {density} seed {inst.seed}: {msg}")
    for msg in problems:
        print(f"!!! COST DISAGREEMENT: {msg}", file=sys.stderr)
    return runs, problems


def summarize_runs(runs: list) -> list:
    """One row per (rule, size, density, engine): medians and the ratio to our A*."""
    import pandas as pd

    df = pd.DataFrame(runs)
    ref = df[df.engine == OURS_ASTAR].set_index(["rule", "size", "density", "seed"])["seconds"]
    key = ["rule", "size", "density", "seed"]
    df["ratio"] = df["seconds"].to_numpy() / ref.reindex(
        pd.MultiIndex.from_frame(df[key])).to_numpy()
    df["exp_per_s"] = df["expanded"].astype(float) / df["seconds"]
    rows = []
    order = {name: i for i, name in enumerate(
        [OURS_ASTAR, OURS_KERNEL, OURS_JPS, PLAIN])}
    for (rule, size, density, engine), g in df.groupby(
            ["rule", "size", "density", "engine"], sort=False):
        ref_costs = df[(df.engine == OURS_ASTAR) & (df.rule == rule) & (df["size"] == size)
                       & (df.density == density)].set_index("seed")["cost"]
        agree = all(
            math.isfinite(c) and abs(c - ref_costs[s]) <= REL_TOL * max(1.0, ref_costs[s])
            for s, c in zip(g.seed, g.cost)
        )
        rows.append(dict(
            rule=rule, size=int(size), density=float(density), engine=engine,
            queries=len(g), capped=bool(g.capped.any()),
            median_ms=1e3 * g.seconds.median(),
            build_ms=1e3 * g.build_seconds.median() if g.build_seconds.notna().any()
            else math.nan,
            median_expanded=g.expanded.median() if g.expanded.notna().any() else math.nan,
            exp_per_s=g.exp_per_s.median() if g.exp_per_s.notna().any() else math.nan,
            ratio_to_ours=g.ratio.median(),
            costs_agree=agree,
            _order=order.get(engine, 9),
        ))
    rows.sort(key=lambda r: (list(RULES).index(r["rule"]), r["size"], r["density"],
                             r["_order"]))
    for r in rows:
        del r["_order"]
    return rows


# --------------------------------------------------------------------------- memory


_MEMORY_CHILD = textwrap.dedent("""
    import json, resource, sys
    import numpy as np
    import astar_study as ast

    def status(key):
        with open("/proc/self/status") as fh:
            for line in fh:
                if line.startswith(key + ":"):
                    return int(line.split()[1]) * 1024
        return -1

    grid = np.load(sys.argv[1])
    n = grid.shape[0]
    ast.search(np.zeros((8, 8), bool), (0, 0), (7, 7), "astar", "movingai")  # warm up
    max0 = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
    rss0 = status("VmRSS")
    try:  # reset the peak (VmHWM) to the current RSS (Linux >= 4.0)
        with open("/proc/self/clear_refs", "w") as fh:
            fh.write("5")
        reset = True
    except OSError:
        reset = False
    res = ast.search(grid, (0, 0), (n - 1, n - 1), "astar", "movingai")
    max1 = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
    hwm1 = status("VmHWM")
    print(json.dumps(dict(found=bool(res.found), expanded=int(res.expanded),
                          maxrss_before=max0, maxrss_after=max1, rss_before=rss0,
                          hwm_after=hwm1, hwm_reset=reset)))
""")


def measure_memory(size: int = 4096, density: float = 0.2, seed: int = 0) -> dict:
    """Peak resident memory of one MOVINGAI A* search, corner to corner, in a child.

    The map is drawn (solvable) here and handed to a fresh process as a ``.npy`` file, so
    that nothing but loading it (``size**2`` bytes) and a warm-up search on an 8 x 8 grid
    happens there before the baseline is read. Two figures, both in bytes per cell beyond
    the grid: ``ru_maxrss`` after the search minus before it (what the issue asks for; it
    can only understate, when a transient before the baseline peaked above the
    search's own), and the peak resident set (``VmHWM``, reset to the current RSS just
    before the search through ``/proc/self/clear_refs``) minus the RSS before it.
    """
    m = ast.random_grid((size, size), density, seed, solvable=True, conventions="movingai")
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "grid.npy"
        np.save(path, m.grid)
        # Through an intermediate interpreter: a child's ru_maxrss starts from the peak
        # of the process that spawned it (Linux carries it over exec), and this process
        # may have peaked high (the map's drawing, a table run); the intermediate's is
        # a bare interpreter's.
        launcher = ("import subprocess, sys; sys.exit(subprocess.run([sys.executable, "
                    "'-c', sys.argv[1], sys.argv[2]]).returncode)")
        proc = subprocess.run([sys.executable, "-c", launcher, _MEMORY_CHILD, str(path)],
                              capture_output=True, text=True, check=True)
    out = json.loads(proc.stdout.strip().splitlines()[-1])
    cells = size * size
    out.update(
        size=size, density=density, seed=seed, cells=cells,
        maxrss_bytes_per_cell=(out["maxrss_after"] - out["maxrss_before"]) / cells,
        hwm_bytes_per_cell=(out["hwm_after"] - out["rss_before"]) / cells
        if out["hwm_reset"] else math.nan,
        target_bytes_per_cell=TARGET_BYTES_PER_CELL,
    )
    return out


# --------------------------------------------------------------------------- start-up


STARTUP_STEPS = (
    ("astar", 'ast.search(g, (0, 0), (7, 7), "astar", "movingai")'),
    ("bfs", 'ast.search(g, (0, 0), (7, 7), "bfs", "movingai")'),
    ("modified_astar", 'ast.search(g, (0, 0), (7, 7), "modified_astar", "thesis")'),
    ("jps", 'ast.search(g, (0, 0), (7, 7), "jps", "movingai")'),
    ("theta_star", 'ast.search(g, (0, 0), (7, 7), "theta_star", "movingai")'),
    ("search_many", 'ast.search_many(g, [(0, 0)], [(7, 7)], "astar", "movingai")'),
)

#: The timed program: import, then the first search of every kernel. It prints the time
#: of each step (seen from inside; the wall time measured outside also has the
#: interpreter's own start-up).
STARTUP_CODE = "\n".join(
    ["import time", "t = [time.perf_counter()]", "import numpy as np",
     "import astar_study as ast", "t.append(time.perf_counter())",
     "g = np.zeros((8, 8), bool)"]
    + [f"{code}; t.append(time.perf_counter())" for _, code in STARTUP_STEPS]
    + ["import json; print(json.dumps([b - a for a, b in zip(t, t[1:])]))"]
)


def measure_startup(warm_runs: int = 3) -> dict:
    """Wall time of a fresh ``python -c`` that imports the package and runs the first
    search of every kernel: once with an empty ``NUMBA_CACHE_DIR`` (a new temporary
    directory), then ``warm_runs`` times with the cache that run filled (median), with the
    time of each step (import, then each kernel's first search) of the cold run and of the
    warm run of median time."""
    names = ["import"] + [name for name, _ in STARTUP_STEPS]
    with tempfile.TemporaryDirectory(prefix="astar_bench_cache_") as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache)
        env.pop("NUMBA_DISABLE_JIT", None)

        def once():
            t0 = time.perf_counter()
            proc = subprocess.run([sys.executable, "-c", STARTUP_CODE], env=env, check=True,
                                  capture_output=True, text=True)
            wall = time.perf_counter() - t0
            steps = json.loads(proc.stdout.strip().splitlines()[-1])
            return wall, dict(zip(names, steps))

        with StealMeter() as cold_steal:
            cold, cold_steps = once()
        with StealMeter() as warm_steal:
            warm = sorted((once() for _ in range(max(1, warm_runs))), key=lambda w: w[0])
        warm_s, warm_steps = warm[len(warm) // 2]
    return dict(cold_s=cold, warm_s=warm_s, warm_runs=len(warm),
                cold_steps=cold_steps, warm_steps=warm_steps,
                cold_steal=cold_steal.share, warm_steal=warm_steal.share,
                target_cold_s=TARGET_COLD_S, target_warm_s=TARGET_WARM_S,
                code=STARTUP_CODE)


# --------------------------------------------------------------------------- batch


def _query_arrays(instances) -> tuple:
    """(grids, starts, goals) of ``make_instances`` output, for ``search_many``."""
    return ([i.grid for i in instances], np.array([i.start for i in instances]),
            np.array([i.goal for i in instances]))


def _timed(fn, repeats: int) -> float:
    """Median wall seconds of ``repeats`` calls of ``fn``, the garbage collector off as in
    :func:`time_call` (with it on, a full collection of the process's objects landed in
    some calls of ``search_many`` over 10,000 grids: 1.7 - 7.5 us of overhead a query
    where the median was 1.9)."""
    return time_call(fn, math.inf, repeats)[0]


def _abba(time_a: Callable[[], float], time_b: Callable[[], float]) -> tuple:
    """One paired round: times A, B, B, A back to back and returns the mean of each
    side's two calls. The mirrored order cancels a drift that is linear over the round
    and any advantage of running first or second (which a plain alternation of AB and BA
    rounds leaves in the median of an odd number of rounds)."""
    a1, b1, b2, a2 = time_a(), time_b(), time_b(), time_a()
    return (a1 + a2) / 2, (b1 + b2) / 2


def measure_batch(overhead_maps: int = 200, tile: int = 50, scaling_size: int = 256,
                  scaling_queries: int = 64, repeats: int = 7,
                  scenario_map: Optional[str] = "Berlin_0_256",
                  uneven: Optional[tuple] = (512, 64, 16)) -> dict:
    """``search_many`` against its targets: thread scaling and per-query overhead.

    The maps are the table's seeded instances (``make_instances``, 20 % obstacles,
    corner to corner, MOVINGAI A*). Overhead: ``overhead_maps`` 20 x 20 maps, the list
    repeated ``tile`` times, one grid per query, on one thread: ``search_many``'s time
    per query minus that of the jitted batch alone on the same packed queries (the
    kernel's own time; packing, validation and result arrays are the difference). The
    mean ``time_query`` of the same maps is reported beside it: one query repeated
    inside one call, a best case (its branches are learned by the predictor).
    Scaling: ``scaling_queries`` queries on their own ``scaling_size`` maps, with
    ``numba.set_num_threads(1)`` and 2, through ``search_many`` and through the jitted
    batch alone; and, unless ``scenario_map`` is None, through ``search_many`` on every
    scenario of that map of ``data/movingai/`` in file order, which is sorted by length
    (the queries of a Moving AI benchmark run, one shared grid); and, unless ``uneven`` is
    None, through ``search_many`` on ``uneven = (large, small, pairs)``: ``pairs`` large
    maps alternating with as many small ones, a batch whose costs depend on the position
    (fixed shares of the queries, as 1, 3, 5, ... on one thread, would give one thread
    every large map).

    Both figures are paired: each of ``repeats`` rounds times the two sides back to back
    in the order A, B, B, A (:func:`_abba`), and the figure is the median over rounds of
    that round's difference (overhead) or ratio (speed-up), so that a slow spell of a
    shared machine falls on both sides of a pair. The range over rounds and the CPU time
    the hypervisor stole meanwhile (:class:`StealMeter`) are reported with them.
    """
    import numba

    from astar_study import batch as B
    from astar_study.kernels import core as K

    _, args = B._kernel_args("astar", "movingai", 1.0, {})

    def packed(grids, starts, goals):
        grids, flat, offsets, rows, cols, grid_of = B._pack(grids, len(grids), None)
        where = (grids, grid_of, flat, offsets, rows, cols)
        s_cells = B._cells(starts, "starts", *where)
        t_cells = B._cells(goals, "goals", *where)

        def run(threads):
            out_i = np.zeros((len(s_cells), 6), dtype=np.int64)
            out_f = np.zeros((len(s_cells), 2), dtype=np.float64)
            K.batch_search(B.search_function(args), flat, offsets, rows, cols, grid_of,
                           s_cells, t_cells, args, B.worker_count(len(s_cells), threads),
                           out_i, out_f)
        return run

    before = numba.get_num_threads()
    try:
        numba.set_num_threads(1)
        grids, starts, goals = _query_arrays(make_instances(20, 0.2, overhead_maps,
                                                            "movingai"))
        repeat_us = statistics.fmean(
            ast.time_query(g, tuple(s), tuple(t), "astar", "movingai")
            for g, s, t in zip(grids, starts, goals)) * 1e6
        grids = grids * tile
        starts, goals = np.tile(starts, (tile, 1)), np.tile(goals, (tile, 1))
        nq = len(grids)
        jitted = packed(grids, starts, goals)
        ast.search_many(grids[:2], starts[:2], goals[:2], "astar", "movingai")
        jitted(1)
        api_call = lambda: ast.search_many(grids, starts, goals, "astar", "movingai")  # noqa: E731
        jit_call = lambda: jitted(1)  # noqa: E731
        with StealMeter() as steal_overhead:
            rounds = [_abba(lambda: _timed(api_call, 1) / nq * 1e6,
                            lambda: _timed(jit_call, 1) / nq * 1e6) for _ in range(repeats)]
        diffs = [a - j for a, j in rounds]
        overhead = dict(maps=overhead_maps, tile=tile, queries=nq, repeats=repeats,
                        search_many_us=statistics.median(a for a, _ in rounds),
                        kernel_us=statistics.median(j for _, j in rounds),
                        overhead_us=statistics.median(diffs), overhead_us_min=min(diffs),
                        overhead_us_max=max(diffs), time_query_us=repeat_us,
                        steal=steal_overhead.share)

        grids, starts, goals = _query_arrays(make_instances(scaling_size, 0.2,
                                                            scaling_queries, "movingai"))
        jitted = packed(grids, starts, goals)
        calls = {"api": lambda threads: ast.search_many(grids, starts, goals, "astar",
                                                        "movingai"),
                 "jit": jitted}

        def on(threads, side):  # one timed call of a side on that many threads
            def run():
                numba.set_num_threads(threads)
                return _timed(functools.partial(calls[side], threads), 1)
            return run

        # The machine's own 2-thread speed-up in the same rounds: a dependent-load chase
        # through 2 MB per thread (a 256 x 256 search's workspace is about 1.4 MB).
        rng = np.random.default_rng(0)
        nxt_rows = np.stack([rng.permutation(2**18) for _ in range(2)]).astype(np.int64)
        calls["ref"] = lambda threads: _chase_rows(nxt_rows, 2**21)
        calls["ref"](1)  # compile outside the rounds
        sides = ("api", "jit", "ref")
        if uneven is not None:
            large, small, pairs = uneven
            mix = [i for two in zip(make_instances(large, 0.2, pairs, "movingai"),
                                    make_instances(small, 0.2, pairs, "movingai"))
                   for i in two]
            m_grids, m_starts, m_goals = _query_arrays(mix)
            calls["uneven"] = lambda threads: ast.search_many(m_grids, m_starts, m_goals,
                                                              "astar", "movingai")
            calls["uneven"](1)  # warm-up
            sides += ("uneven",)
        if scenario_map is not None:
            from astar_study.maps.movingai import read_map, read_scen

            path = data_path("movingai", f"{scenario_map}.map")
            grid = read_map(path)
            scen = read_scen(f"{path}.scen", grid)
            s_rc = scen[["start_row", "start_col"]].to_numpy()
            t_rc = scen[["goal_row", "goal_col"]].to_numpy()
            calls["scen"] = lambda threads: ast.search_many(grid, s_rc, t_rc, "astar",
                                                            "movingai")
            calls["scen"](1)  # warm-up
            sides += ("scen",)
        times = {(side, k): [] for side in sides for k in (1, 2)}
        with StealMeter() as steal_scaling:
            for _ in range(repeats):
                for side in sides:
                    one, two = _abba(on(1, side), on(2, side))
                    times[(side, 1)].append(one)
                    times[(side, 2)].append(two)
    finally:
        numba.set_num_threads(before)
    med = {k: statistics.median(v) for k, v in times.items()}
    ratios = {side: [a / b for a, b in zip(times[(side, 1)], times[(side, 2)])]
              for side in sides}
    scaling = dict(size=scaling_size, queries=scaling_queries, repeats=repeats,
                   api_1_s=med[("api", 1)], api_2_s=med[("api", 2)],
                   jit_1_s=med[("jit", 1)], jit_2_s=med[("jit", 2)],
                   api_speedup=statistics.median(ratios["api"]),
                   api_speedup_min=min(ratios["api"]), api_speedup_max=max(ratios["api"]),
                   jit_speedup=statistics.median(ratios["jit"]),
                   jit_speedup_min=min(ratios["jit"]), jit_speedup_max=max(ratios["jit"]),
                   ref_speedup=statistics.median(ratios["ref"]),
                   ref_speedup_min=min(ratios["ref"]), ref_speedup_max=max(ratios["ref"]),
                   steal=steal_scaling.share)
    if "uneven" in sides:
        scaling.update(uneven_large=uneven[0], uneven_small=uneven[1],
                       uneven_pairs=uneven[2], uneven_1_s=med[("uneven", 1)],
                       uneven_2_s=med[("uneven", 2)],
                       uneven_speedup=statistics.median(ratios["uneven"]),
                       uneven_speedup_min=min(ratios["uneven"]),
                       uneven_speedup_max=max(ratios["uneven"]))
    if "scen" in sides:
        scaling.update(scen_map=scenario_map, scen_queries=len(s_rc),
                       scen_1_s=med[("scen", 1)], scen_2_s=med[("scen", 2)],
                       scen_speedup=statistics.median(ratios["scen"]),
                       scen_speedup_min=min(ratios["scen"]),
                       scen_speedup_max=max(ratios["scen"]))
    return dict(overhead=overhead, scaling=scaling,
                target_speedup=TARGET_THREAD_SPEEDUP, target_overhead_us=TARGET_OVERHEAD_US)


# --------------------------------------------------------------------------- output


def machine_info() -> dict:
    """CPU model, cores, versions, date and git commit of this run."""
    import numba
    import scipy

    cpu = platform.processor() or "unknown"
    try:
        with open("/proc/cpuinfo") as fh:
            for line in fh:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    versions = {"python": platform.python_version(), "numpy": np.__version__,
                "numba": numba.__version__, "scipy": scipy.__version__}
    for mod, dist in (("pyastar2d", "pyastar2d"), ("pathfinding", "pathfinding"),
                      ("networkx", "networkx"), ("skimage", "scikit-image")):
        try:
            from importlib.metadata import version

            versions[mod] = version(dist)
        except Exception:
            versions[mod] = "not installed"
    try:
        commit = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "--short", "HEAD"],
                                capture_output=True, text=True, check=True).stdout.strip()
        dirty = subprocess.run(["git", "-C", str(ROOT), "status", "--porcelain",
                                "astar_study"], capture_output=True, text=True).stdout.strip()
        commit += " (package sources modified)" if dirty else ""
    except Exception:
        commit = "unknown"
    try:
        load = "{:.2f} {:.2f} {:.2f}".format(*os.getloadavg())
    except OSError:
        load = "unknown"
    return dict(date=_dt.datetime.now().astimezone().isoformat(timespec="seconds"),
                cpu=cpu, cores=os.cpu_count(), load=load, commit=commit, **versions)


def _fmt(v, nd=3):
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return ""
    if isinstance(v, (bool, np.bool_)):
        return "yes" if v else "**NO**"
    if isinstance(v, (np.integer,)):
        return str(int(v))
    if isinstance(v, (float, np.floating)):
        v = float(v)
        if abs(v) >= 1e5:
            return f"{v:.3g}"
        return f"{v:.{nd}g}" if abs(v) < 1 else f"{v:.{max(nd, len(str(int(abs(v)))))}g}"
    return str(v)


def markdown_table(rows: list, columns: list) -> str:
    """A GitHub markdown table of ``rows`` (dicts) with ``columns`` = [(key, header)]."""
    head = "| " + " | ".join(h for _, h in columns) + " |"
    sep = "|" + "|".join("---" for _ in columns) + "|"
    body = ["| " + " | ".join(_fmt(r.get(k)) for k, _ in columns) + " |" for r in rows]
    return "\n".join([head, sep] + body)


TABLE_COLUMNS = [
    ("rule", "rule"), ("size", "size"), ("density", "density"), ("engine", "engine"),
    ("queries_label", "queries"), ("median_ms", "median ms/query"),
    ("build_ms", "build ms (apart)"), ("exp_per_s", "expansions/s"),
    ("ratio_to_ours", "time / ours (median)"), ("costs_agree", "costs agree"),
]


def target_rows(rows: list) -> list:
    """The issue's targets next to the figures of this run (where the run has them): one
    row per target and size, the median over the densities run, with their range."""
    def pick(rule, engine, size):
        return [r for r in rows if r["rule"] == rule and r["engine"] == engine
                and r["size"] == size]

    def row(target, wanted, values, ok):
        values = [float(v) for v in values]
        mid = statistics.median(values)
        span = f"{min(values):.3g} - {max(values):.3g}" if len(values) > 1 else ""
        return dict(target=target, wanted=wanted, achieved=mid, range=span,
                    met=all(ok(v) for v in values))

    sizes = sorted({int(r["size"]) for r in rows})
    out = []
    for engine in (OURS_KERNEL, OURS_ASTAR):
        got = [r["exp_per_s"] for r in pick("octile/no-corner-cut", engine, 1024)
               if abs(r["density"] - 0.2) < 1e-9]
        if got:
            out.append(row(f"A* expansions/s, MOVINGAI, 1024, 20 % ({engine})",
                           f">= {TARGET_EXP_PER_S:.3g}", got,
                           lambda v: v >= TARGET_EXP_PER_S))
    for size in (256, 1024):
        got = [1.0 / r["ratio_to_ours"]
               for r in pick("unit-diagonal/corner-cut", "pyastar2d", size)]
        if got:
            out.append(row(f"our time / pyastar2d's, its rule, {size}",
                           f"<= {TARGET_PYASTAR2D}", got, lambda v: v <= TARGET_PYASTAR2D))
    for engine, want in (("pathfinding AStarFinder", TARGET_PATHFINDING),
                         ("scipy dijkstra", TARGET_SCIPY)):
        for size in sizes:
            got = [r["ratio_to_ours"] for r in pick("octile/no-corner-cut", engine, size)]
            if got:
                out.append(row(f"{engine} time / ours, MOVINGAI, {size}", f">= {want:g}",
                               got, lambda v, want=want: v >= want))
    return out


def yardstick_text(rows: list) -> str:
    """The sentence that puts the 10 M target beside its own premise measured in this
    run: the straightforward Numba A* (:data:`PLAIN`) on the same MOVINGAI 1024 x 1024 /
    20 % instances ("" when the run has no such row)."""
    def rate(engine):
        return next((r["exp_per_s"] for r in rows if r["engine"] == engine
                     and r["rule"] == "octile/no-corner-cut" and r["size"] == 1024
                     and abs(r["density"] - 0.2) < 1e-9), None)

    plain, ours = rate(PLAIN), rate(OURS_KERNEL)
    if not plain or not ours:
        return ""
    return (f"The target's yardstick, a straightforward Numba A* (`astar_study.kernels.plain`), "
            f"ran at {plain / 1e6:.2f} M expansions/s on the same 1024 x 1024 / 20 % "
            f"instances in this run, where the issue expects \"about 6 million on such a "
            f"machine\"; ours (kernel) ran at {ours / 1e6:.2f} M, {ours / plain:.2f} times "
            f"the yardstick (medians). The target asks for "
            f"{TARGET_EXP_PER_S / PREMISE_EXP_PER_S:.2f} times the premise's "
            f"{PREMISE_EXP_PER_S / 1e6:g} M.")


def render_markdown(info: dict, rows: Optional[list], memory: Optional[dict],
                    startup: Optional[dict], args_line: str,
                    batch: Optional[dict] = None) -> str:
    """bench.md: machine header, the table, the targets, memory, batch and start-up."""
    parts = [
        "# Speed against the peers",
        "",
        f"Generated by `python benchmarks/bench.py{args_line}` (see `benchmarks/README.md`"
        " for what is timed and how). Rules: `octile/no-corner-cut` = MOVINGAI (8 "
        "neighbours, diagonal sqrt 2, no corner cutting); `octile/corner-cut` = the same "
        "with corners cut; `unit-diagonal/corner-cut` = pyastar2d's rule (every move 1, "
        "corners cut, Chebyshev h). Times are medians per query over the seeded "
        "instances of a cell (corner to corner, solvable under the row's rule); "
        "\"time / ours\" is the engine's time over our `astar_study.search` A* time on the "
        "same instance, median over instances (> 1: ours is faster). \"(kernel)\" rows "
        "are timed by `astar_study.time_query`, the query repeated inside one jitted call "
        "and divided. \"1*\" queries: a slow peer timed on one instance, once.",
        "",
        f"Machine: {info['cpu']}, {info['cores']} cores; Python {info['python']}, numpy "
        f"{info['numpy']}, numba {info['numba']}, scipy {info['scipy']}, pyastar2d "
        f"{info['pyastar2d']}, pathfinding {info['pathfinding']}, networkx "
        f"{info['networkx']}, scikit-image {info['skimage']}. Date {info['date']}, "
        f"commit {info['commit']}; load average at the start {info['load']} (other jobs "
        "on the machine slow every engine and blur the ratios).",
    ]
    if info.get("reference_start"):
        parts += ["", "The machine's own speed (`bench.machine_reference`: workloads that run "
                  "none of our code; a slower machine shows more ns and fewer GB/s), at the "
                  f"start: {reference_text(info['reference_start'])}; at the end: "
                  f"{reference_text(info.get('reference_end'))}."]
    if info.get("steal_cells"):
        lo, hi = info["steal_cells"]
        parts[-1] += (f" CPU time stolen by the hypervisor during the table: "
                      f"{steal_text(info.get('steal'))} ({steal_text(lo)} to "
                      f"{steal_text(hi)} by cell; see `StealMeter`).")
    if rows:
        for r in rows:
            r["queries_label"] = f"{r['queries']}*" if r["capped"] else str(r["queries"])
        parts += ["", "## Time per query", "", markdown_table(rows, TABLE_COLUMNS)]
        targets = target_rows(rows)
        if targets:
            parts += ["", "## Targets", "", markdown_table(targets, [
                ("target", "target"), ("wanted", "wanted"),
                ("achieved", "achieved (median over densities)"),
                ("range", "range over densities"), ("met", "met at every density")])]
        yardstick = yardstick_text(rows)
        if yardstick:
            parts += ["", yardstick]
    if memory:
        parts += ["", "## Memory", "", markdown_table([dict(
            what=f"one A* search, MOVINGAI, {memory['size']} x {memory['size']}, "
                 f"{memory['density']:.0%}, corner to corner "
                 f"({memory['expanded']} expansions)",
            maxrss=memory["maxrss_bytes_per_cell"], hwm=memory["hwm_bytes_per_cell"],
            target=f"<= {memory['target_bytes_per_cell']:g}",
            met=max(memory["maxrss_bytes_per_cell"], memory["hwm_bytes_per_cell"]
                    if math.isfinite(memory["hwm_bytes_per_cell"]) else 0.0)
            <= memory["target_bytes_per_cell"],
        )], [("what", "search"), ("maxrss", "ru_maxrss delta, bytes/cell"),
             ("hwm", "peak RSS (reset) - RSS, bytes/cell"), ("target", "target"),
             ("met", "met")]),
            "", "Measured in a fresh process: the map loaded from a `.npy` file, a warm-up "
                "search on an 8 x 8 grid, then the baseline, then the search; bytes per "
                "cell beyond the grid itself."]
    if batch:
        o, sc = batch["overhead"], batch["scaling"]

        def spread(d, key, fmt):  # the range over paired rounds (absent in older runs)
            lo, hi = d.get(f"{key}_min"), d.get(f"{key}_max")
            return "" if lo is None else f"{lo:{fmt}} - {hi:{fmt}}"

        parts += ["", "## Batch (`search_many`)", "", markdown_table([
            dict(what=f"2 threads vs 1, `search_many`, {sc['queries']} queries on "
                      f"{sc['size']} x {sc['size']} maps", v=sc["api_speedup"],
                 span=spread(sc, "api_speedup", ".2f"), unit="x",
                 target=f">= {batch['target_speedup']:g}",
                 met=sc["api_speedup"] >= batch["target_speedup"]),
            dict(what="2 threads vs 1, the jitted batch alone (no packing or validation)",
                 v=sc["jit_speedup"], span=spread(sc, "jit_speedup", ".2f"), unit="x",
                 target=f">= {batch['target_speedup']:g}",
                 met=sc["jit_speedup"] >= batch["target_speedup"]),
        ] + ([dict(what=f"2 threads vs 1, `search_many`, the {sc['scen_queries']} "
                        f"scenarios of {sc['scen_map']} in file order (sorted by length)",
                   v=sc["scen_speedup"], span=spread(sc, "scen_speedup", ".2f"), unit="x",
                   target=f">= {batch['target_speedup']:g}",
                   met=sc["scen_speedup"] >= batch["target_speedup"])]
             if "scen_speedup" in sc else []) + ([
            dict(what=f"2 threads vs 1, `search_many`, {sc['uneven_pairs']} "
                      f"{sc['uneven_large']} x {sc['uneven_large']} maps alternating with "
                      f"{sc['uneven_pairs']} of {sc['uneven_small']} x "
                      f"{sc['uneven_small']} (costs uneven by position)",
                 v=sc["uneven_speedup"], span=spread(sc, "uneven_speedup", ".2f"),
                 unit="x", target=f">= {batch['target_speedup']:g}",
                 met=sc["uneven_speedup"] >= batch["target_speedup"])]
             if "uneven_speedup" in sc else []) + ([
            dict(what="2 threads vs 1, the machine itself: a chase of dependent loads "
                      "through 2 MB per thread, none of our code (what the machine allowed "
                      "a memory-bound loop in the same rounds)",
                 v=sc["ref_speedup"], span=spread(sc, "ref_speedup", ".2f"), unit="x",
                 target="(reference)", met="")]
             if "ref_speedup" in sc else []) + [
            dict(what=f"overhead per query, 20 x 20 maps, one thread ({o['queries']} "
                      f"queries: {o['search_many_us']:.2f} us each through search_many, "
                      f"{o['kernel_us']:.2f} us in the jitted batch alone)",
                 v=o["overhead_us"], span=spread(o, "overhead_us", ".2f"),
                 unit="us", target=f"< {batch['target_overhead_us']:g} us",
                 met=o["overhead_us"] < batch["target_overhead_us"]),
        ], [("what", "measure"), ("v", "value"), ("span", "range over rounds"),
            ("unit", "unit"), ("target", "target"), ("met", "met")]),
            "", f"Each value is the median over {sc['repeats']} rounds of a paired "
                "figure: one round times both sides back to back in the order A, B, B, A "
                "(1 and 2 threads; search_many and the jitted batch). CPU time stolen by "
                "the hypervisor meanwhile: "
                f"{steal_text(sc.get('steal'))} (scaling), "
                f"{steal_text(o.get('steal'))} (overhead). Medians of the "
                f"seconds per call: search_many {sc['api_1_s']:.3f} / {sc['api_2_s']:.3f},"
                f" jitted batch {sc['jit_1_s']:.3f} / {sc['jit_2_s']:.3f}"
                + (f", the scenarios {sc['scen_1_s']:.3f} / {sc['scen_2_s']:.3f}"
                   if "scen_1_s" in sc else "") + ". For the "
                f"record, `time_query` on the same 20 x 20 maps gives "
                f"{o['time_query_us']:.2f} us per query, against {o['kernel_us']:.2f} us "
                "for the same queries, distinct, in the jitted batch: it repeats one query "
                "inside one call (caches and the branch predictor learn it), but on "
                "queries this short its call's own overhead, spread over a few repeats, "
                "counts too. Compare times from one method only."]
    if startup:
        parts += ["", "## Start-up", "", markdown_table([
            dict(what="empty NUMBA_CACHE_DIR (cold)", s=startup["cold_s"],
                 target=f"< {startup['target_cold_s']:g} s",
                 met=startup["cold_s"] < startup["target_cold_s"]),
            dict(what=f"warm cache (median of {startup['warm_runs']})", s=startup["warm_s"],
                 target=f"< {startup['target_warm_s']:g} s",
                 met=startup["warm_s"] < startup["target_warm_s"]),
        ], [("what", "run"), ("s", "wall seconds"), ("target", "target"), ("met", "met")]),
            "", "Wall time of a fresh `python -c` (interpreter start-up included) that "
                "imports the package and runs the first search of astar, bfs, "
                "modified_astar, jps, theta_star and search_many on an 8 x 8 grid. CPU "
                "time stolen by the hypervisor: "
                f"{steal_text(startup.get('cold_steal'))} (cold), "
                f"{steal_text(startup.get('warm_steal'))} (warm). "
                "Seconds per step, seen from inside the process:"]
        for label, key in (("cold", "cold_steps"), ("warm", "warm_steps")):
            steps = startup.get(key) or {}
            parts.append(f"- {label}: " + ", ".join(f"{k} {v:.2f}" for k, v in steps.items()))
    return "\n".join(parts) + "\n"


def write_atomic(path: Path, text: str) -> Path:
    """Write ``text`` to ``path`` through a temporary file in the same directory."""
    with atomic_file(path) as tmp:
        Path(tmp).write_text(text)
    return Path(path)


def _csv(rows: list) -> str:
    import pandas as pd

    return pd.DataFrame(rows).to_csv(index=False)


def _read_json(path: Path) -> Optional[dict]:
    try:
        return json.loads(path.read_text())
    except (OSError, ValueError):
        return None


# --------------------------------------------------------------------------- main


def parse_args(argv=None):
    ap = argparse.ArgumentParser(
        prog="python benchmarks/bench.py",
        description="Time astar_study against pyastar2d, python-pathfinding, networkx, "
                    "scipy and scikit-image on the same seeded instances, under matching "
                    f"rules. Installs nothing: {INSTALL_HINT} for the peers.")
    ap.add_argument("--sizes", type=int, nargs="+", default=[64, 256, 1024])
    ap.add_argument("--densities", type=float, nargs="+", default=[0.1, 0.2, 0.3])
    ap.add_argument("--queries", type=int, default=10,
                    help="instances per (size, density) cell (default 10); networkx and "
                         "python-pathfinding are timed on one, once, above 256")
    ap.add_argument("--rules", nargs="+", choices=list(RULES), default=list(RULES))
    ap.add_argument("--budget", type=float, default=0.1,
                    help="seconds of repeated calls per engine and instance (default 0.1)")
    ap.add_argument("--max-reps", type=int, default=100,
                    help="at most this many timed calls per engine and instance")
    ap.add_argument("--out", type=Path, default=None,
                    help="markdown file (default data/results/bench.md; with --quick "
                         "reports/fast/results/bench.md); CSVs are written beside it")
    ap.add_argument("--quick", action="store_true",
                    help="a tiny run: sizes 32 64, densities 0.2, 2 queries")
    ap.add_argument("--memory", action="store_true",
                    help="peak memory of one 4096 x 4096 A* search (fresh process)")
    ap.add_argument("--memory-size", type=int, default=4096)
    ap.add_argument("--startup", action="store_true",
                    help="import + first search of every kernel, cold and warm cache")
    ap.add_argument("--batch", action="store_true",
                    help="search_many: 2 threads vs 1, and per-query overhead on 20 x 20")
    ap.add_argument("--all", action="store_true",
                    help="the table, --memory, --batch and --startup")
    args = ap.parse_args(argv)
    if args.quick:
        args.sizes, args.densities, args.queries = [32, 64], [0.2], 2
        args.memory_size = min(args.memory_size, 512)
    if args.out is None:
        base = ROOT / "reports" / "fast" / "results" if args.quick else ROOT / "data" / "results"
        args.out = base / "bench.md"
    args.table = args.all or not (args.memory or args.startup or args.batch)
    args.memory = args.memory or args.all
    args.batch = args.batch or args.all
    args.startup = args.startup or args.all
    return args


def main(argv=None) -> int:
    args = parse_args(argv)
    out_md = Path(args.out)
    stem = out_md.with_suffix("")
    info = machine_info()
    print(f"# {info['cpu']}, {info['cores']} cores, numba {info['numba']}, "
          f"numpy {info['numpy']}, python {info['python']}", file=sys.stderr)
    info["reference_start"] = machine_reference()
    print(f"  machine at the start: {reference_text(info['reference_start'])}",
          file=sys.stderr)
    rows, problems = None, []
    if args.table:
        for rule in args.rules:
            for e in engines(rule):
                available(e.requires)
        warm_up()
        runs, cell_steal = [], []
        t_start = time.perf_counter()
        with StealMeter() as table_steal:
            for rule in args.rules:
                for size in args.sizes:
                    for density in args.densities:
                        t0 = time.perf_counter()
                        with StealMeter() as steal:
                            cell_runs, cell_problems = run_cell(
                                rule, size, density, args.queries, args.budget,
                                args.max_reps)
                        runs += cell_runs
                        problems += cell_problems
                        cell_steal.append(steal.share)
                        print(f"  {rule:26s} {size:5d} {density:.2f}: "
                              f"{time.perf_counter() - t0:6.1f} s, stolen "
                              f"{steal_text(steal.share)}", file=sys.stderr)
        known = [v for v in cell_steal if v is not None]
        info["steal"] = table_steal.share
        info["steal_cells"] = (min(known), max(known)) if known else None
        print(f"  table: {time.perf_counter() - t_start:.0f} s, stolen "
              f"{steal_text(table_steal.share)}", file=sys.stderr)
        rows = summarize_runs(runs)
        write_atomic(Path(f"{stem}_runs.csv"), _csv(runs))
        write_atomic(Path(f"{stem}.csv"), _csv(rows))
    else:  # keep the table of an earlier run in the markdown
        import pandas as pd

        try:
            rows = pd.read_csv(f"{stem}.csv").to_dict("records")
        except (OSError, ValueError):
            rows = None
    memory = _read_json(Path(f"{stem}_memory.json"))
    if args.memory:
        memory = measure_memory(args.memory_size)
        memory["date"] = info["date"]
        write_atomic(Path(f"{stem}_memory.json"), json.dumps(memory, indent=1) + "\n")
    batch = _read_json(Path(f"{stem}_batch.json"))
    if args.batch:
        batch = measure_batch(**(dict(overhead_maps=20, tile=5, scaling_queries=8,
                                      repeats=2, scenario_map=None, uneven=(128, 16, 2))
                                 if args.quick else {}))
        batch["date"] = info["date"]
        write_atomic(Path(f"{stem}_batch.json"), json.dumps(batch, indent=1) + "\n")
    startup = _read_json(Path(f"{stem}_startup.json"))
    if args.startup:
        startup = measure_startup()
        startup["date"] = info["date"]
        write_atomic(Path(f"{stem}_startup.json"), json.dumps(startup, indent=1) + "\n")
    info["reference_end"] = machine_reference()
    print(f"  machine at the end: {reference_text(info['reference_end'])}",
          file=sys.stderr)
    argv_line = "" if argv is None and len(sys.argv) <= 1 else " " + " ".join(
        sys.argv[1:] if argv is None else argv)
    md = render_markdown(info, rows, memory, startup, argv_line, batch)
    write_atomic(out_md, md)
    print(md)
    print(f"written: {out_md}", file=sys.stderr)
    if problems:
        print(f"!!! {len(problems)} COST DISAGREEMENT(S) OR INVALID PATH(S); see above",
              file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
