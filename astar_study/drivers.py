"""The Python side of the kernels with loops of their own (JPS, Theta* and Lazy Theta*).

Each driver takes a query :func:`astar_study.search` has validated (a C-contiguous bool
grid, free start and goal cells), checks that the kernel supports the conventions, runs
the kernel in the calling thread's workspace (:mod:`astar_study.workspace`) and builds
the :class:`~astar_study.results.SearchResult`. :data:`astar_study.search.SPECIAL` maps
the algorithm names to them.
"""

from __future__ import annotations

import functools
import math

import numpy as np

from .conventions import Conventions
from .errors import AlgorithmError
from .kernels import jps, queues, theta
from .results import SearchResult, rows_cols, trace_frame
from .workspace import workspace

#: What JPS supports (besides connectivity 8 and octile steps); named in the errors.
HEURISTICS = ("octile", "euclidean", "chebyshev", "zero")
CORNER_RULES = ("never", "allowed", "if_one_free")


@functools.lru_cache(maxsize=None)
def jps_layered_ok(h_kind: int, tie: int) -> bool:
    """Whether JPS may use its layer stack under these heuristic and tie codes (octile
    costs on 8 neighbours, the A* kernel's :func:`~astar_study.kernels.layered_ok`);
    cached, as the convention codes are, so a query pays no extra jitted call."""
    return bool(queues.layered_ok(8, 1, h_kind, False, 1.0, 1.0, 0.0, 0, tie))


def check_jps(conv: Conventions) -> None:
    """Raise :class:`AlgorithmError` unless JPS supports ``conv``."""
    supported = (
        "JPS supports connectivity=8, step_cost='octile', goal_test='expand', heuristic in "
        f"{list(HEURISTICS)}, corner_cutting in {list(CORNER_RULES)} and any tie_break "
        "(astar_study.MOVINGAI is such a setting)"
    )
    if conv.connectivity != 8:
        raise AlgorithmError(
            f"jps: connectivity {conv.connectivity} is not supported (jump points are "
            f"defined on 8-connected grids); {supported}"
        )
    if conv.step_cost != "octile":
        raise AlgorithmError(
            f"jps: step_cost {conv.step_cost!r} is not supported (the pruning rules assume "
            f"a diagonal costs sqrt(2)); {supported}"
        )
    if conv.heuristic not in HEURISTICS:
        raise AlgorithmError(
            f"jps: heuristic {conv.heuristic!r} is not admissible with diagonal moves, so "
            f"JPS would lose optimality; {supported}"
        )
    if conv.goal_test != "expand":
        raise AlgorithmError(
            f"jps: goal_test {conv.goal_test!r} is not supported (JPS is optimal only when "
            f"it stops on expanding the goal); {supported}"
        )
    if conv.corner_cutting not in CORNER_RULES:  # all current rules; kept for new ones
        raise AlgorithmError(f"jps: corner_cutting {conv.corner_cutting!r}; {supported}")


def ring_args(ws, rows, cols, layered):
    """``jps_kernel``'s ring (``bhead``, ``rmask``) for a grid of ``rows`` x ``cols``,
    from workspace ``ws``: RING_SCALE * 3 * max(rows, cols) + 2 buckets rounded up to a
    power of two (jps_kernel's Notes say why that many), one bucket unless ``layered``.
    The workspace keeps the array between queries, all -1: allocated and set per query,
    it made a one-step query on a 512 x 512 map 113 -> 120 us (8room, random512)."""
    need = jps.RING_SCALE * 3 * max(rows, cols) + 2 if layered else 1
    buckets = 1 << (need - 1).bit_length()
    return ws.ring(buckets), buckets - 1


def run_jps(algorithm, grid, start, goal, conventions, trace):
    """Run JPS on a validated grid and endpoints (called by :func:`astar_study.search`).

    Parameters
    ----------
    algorithm : str
        ``"jps"``.
    grid : ndarray of bool, shape (rows, cols)
        C-contiguous obstacle map (validated by the caller).
    start, goal : tuple of int
        Validated (row, col) free cells.
    conventions : Conventions
    trace : bool

    Returns
    -------
    SearchResult
        With ``scanned`` set (see the module docstring for every count).

    Raises
    ------
    AlgorithmError
        Conventions JPS does not support (see :func:`check_jps`).
    """

    check_jps(conventions)
    _, _, h_kind, corner, _, tie = conventions.codes()
    rows, cols = grid.shape
    layered = jps_layered_ok(h_kind, tie)
    ws = workspace(rows * cols, rows + cols, live=True)  # live: the layer stack
    try:
        found, flat, cost, length, expanded, generated, pushes, scanned, tr, *heap = (
            jps.jps_kernel(
                grid.reshape(-1),
                jps.row_words(grid),
                jps.successor_table(),
                rows,
                cols,
                start[0] * cols + start[1],
                goal[0] * cols + goal[1],
                h_kind,
                corner,
                tie,
                bool(trace),
                *ws.state_args(ws.take(), layer_stack=True),
                *ring_args(ws, rows, cols, layered),
                layered,
            )
        )
    except BaseException:  # a MemoryError mid-search: the ring may hold this query's
        ws.drop_ring()  # buckets, so the next query gets a fresh one
        raise
    ws.keep_heap(*heap)
    path = rows_cols(flat, cols) if found else np.empty((0, 2), np.int64)
    return SearchResult._of(
        found=bool(found),
        path=path,
        cost=float(cost) if found else math.nan,
        moves=int(len(flat) - 1) if found else -1,
        length=float(length) if found else math.nan,
        expanded=int(expanded),
        generated=int(generated),
        pushes=int(pushes),
        reopened=0,
        trace=trace_frame(tr, cols) if trace else None,
        algorithm=algorithm,
        conventions=conventions,
        scanned=int(scanned),
    )


def check_theta(conv: Conventions, algorithm: str = "theta_star") -> None:
    """Raise :class:`AlgorithmError` unless Theta* supports ``conv``."""
    supported = (
        f"{algorithm} supports connectivity=8, step_cost='octile', goal_test='expand', any "
        "corner_cutting and tie_break, and always uses the Euclidean heuristic "
        "(astar_study.MOVINGAI is such a setting)"
    )
    if conv.connectivity != 8:
        raise AlgorithmError(
            f"{algorithm}: connectivity {conv.connectivity} is not supported (any-angle "
            f"search grows from 8-connected moves); {supported}"
        )
    if conv.step_cost != "octile":
        raise AlgorithmError(
            f"{algorithm}: step_cost {conv.step_cost!r} is not supported (segments cost their "
            f"Euclidean length, so a diagonal move costs sqrt(2)); {supported}"
        )
    if conv.goal_test != "expand":
        raise AlgorithmError(
            f"{algorithm}: goal_test {conv.goal_test!r} is not supported (Theta* stops when "
            f"it expands the goal); {supported}"
        )


def run_theta(algorithm, grid, start, goal, conventions, trace):
    """Run Theta* (``"theta_star"``) or Lazy Theta* (``"lazy_theta_star"``) on a validated
    grid and endpoints (called by :func:`astar_study.search`).

    Parameters
    ----------
    algorithm : {"theta_star", "lazy_theta_star"}
    grid : ndarray of bool, shape (rows, cols)
        C-contiguous obstacle map (validated by the caller).
    start, goal : tuple of int
        Validated (row, col) free cells.
    conventions : Conventions
    trace : bool

    Returns
    -------
    SearchResult
        ``path`` of turning points; ``cost == length`` (Euclidean). See the module
        docstring.

    Raises
    ------
    AlgorithmError
        Conventions Theta* does not support (see :func:`check_theta`).
    """

    if algorithm not in ("theta_star", "lazy_theta_star"):
        raise AlgorithmError(f"theta.run: unknown algorithm {algorithm!r}")
    check_theta(conventions, algorithm)
    _, _, _, corner, _, tie = conventions.codes()
    rows, cols = grid.shape
    ws = workspace(rows * cols, rows + cols)
    found, flat, length, expanded, generated, pushes, _, tr, *heap = theta.theta_kernel(
        grid.reshape(-1),
        rows,
        cols,
        start[0] * cols + start[1],
        goal[0] * cols + goal[1],
        corner,
        tie,
        algorithm == "lazy_theta_star",
        bool(trace),
        *ws.state_args(ws.take()),
    )
    ws.keep_heap(*heap)
    path = rows_cols(flat, cols) if found else np.empty((0, 2), np.int64)
    return SearchResult._of(
        found=bool(found),
        path=path,
        cost=float(length) if found else math.nan,
        moves=int(len(flat) - 1) if found else -1,
        length=float(length) if found else math.nan,
        expanded=int(expanded),
        generated=int(generated),
        pushes=int(pushes),
        reopened=0,
        trace=trace_frame(tr, cols) if trace else None,
        algorithm=algorithm,
        conventions=conventions.replace(heuristic="euclidean"),
    )
