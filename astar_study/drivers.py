"""The Python side of the kernels with loops of their own: JPS, Theta* and Lazy Theta*.

Each driver takes a query :func:`astar_study.search` has validated (a C-contiguous bool
grid, free start and goal cells), checks that its kernel supports the conventions, runs
the kernel in the calling thread's workspace (:mod:`astar_study.workspace`) and builds
the :class:`~astar_study.results.SearchResult`; :data:`astar_study.search.SPECIAL` maps
the algorithm names to them. The kernels (:mod:`astar_study.kernels.jps`,
:mod:`astar_study.kernels.theta`) return the same values in the same order, so one
function builds both results.

The kernels take named tuples (:class:`~astar_study.kernels.theta.Query`,
:class:`~astar_study.kernels.theta.Cells`, :class:`~astar_study.kernels.theta.Heap`,
the rules and :class:`~astar_study.kernels.jps.Layers`); the drivers pass the plain
tuples of their fields, which Numba types faster (see
:func:`~astar_study.kernels.jps.jps_kernel`).
"""

from __future__ import annotations

import functools
import math

import numpy as np

from .conventions import Conventions, StepCost
from .errors import AlgorithmError
from .kernels import jps, queues, theta
from .results import SearchResult, rows_cols, trace_frame
from .workspace import Workspace, workspace

#: What JPS supports (besides connectivity 8 and octile steps); named in the errors.
HEURISTICS = ("octile", "euclidean", "chebyshev", "zero")
CORNER_RULES = ("never", "allowed", "if_one_free")
#: The algorithms :func:`run_theta` runs.
THETAS = ("theta_star", "lazy_theta_star")

#: For each family, the conventions it needs: (field, the values it takes, why).
_JPS_NEEDS = (
    ("connectivity", (8,), "jump points are defined on 8-connected grids"),
    ("step_cost", ("octile",), "the pruning rules assume a diagonal costs sqrt(2)"),
    ("heuristic", HEURISTICS,
     "it is not admissible with diagonal moves, so JPS would lose optimality"),
    ("goal_test", ("expand",), "JPS is optimal only when it stops on expanding the goal"),
    ("corner_cutting", CORNER_RULES, "JPS has no pruning rules for it"),
)
_THETA_NEEDS = (
    ("connectivity", (8,), "any-angle search grows from 8-connected moves"),
    ("step_cost", ("octile",),
     "segments cost their Euclidean length, so a diagonal move costs sqrt(2)"),
    ("goal_test", ("expand",), "Theta* stops when it expands the goal"),
)
#: best_first's codes for what JPS runs: octile steps (StepCost.OCTILE) on 8 neighbours.
_OCTILE = int(StepCost.OCTILE)


def _require(conv: Conventions, algorithm: str, needs: tuple, supported: str) -> None:
    """Raise :class:`AlgorithmError` at the first field of ``conv`` outside ``needs``."""
    for field, values, why in needs:
        value = getattr(conv, field)
        if value not in values:
            raise AlgorithmError(
                f"{algorithm}: {field} {value!r} is not supported ({why}); {supported}")


def check_jps(conv: Conventions) -> None:
    """Raise :class:`AlgorithmError` unless JPS supports ``conv``."""
    _require(conv, "jps", _JPS_NEEDS,
             "JPS supports connectivity=8, step_cost='octile', goal_test='expand', "
             f"heuristic in {list(HEURISTICS)}, corner_cutting in {list(CORNER_RULES)} and "
             "any tie_break (astar_study.MOVINGAI is such a setting)")


def check_theta(conv: Conventions, algorithm: str = "theta_star") -> None:
    """Raise :class:`AlgorithmError` unless Theta* (``algorithm``) supports ``conv``."""
    _require(conv, algorithm, _THETA_NEEDS,
             f"{algorithm} supports connectivity=8, step_cost='octile', goal_test='expand', "
             "any corner_cutting and tie_break, and always uses the Euclidean heuristic "
             "(astar_study.MOVINGAI is such a setting)")


@functools.cache
def jps_layered_ok(h_kind: int, tie: int) -> bool:
    """Whether JPS may use its layer stack and ring under these heuristic and tie codes
    (octile costs on 8 neighbours, the A* kernel's
    :func:`~astar_study.kernels.layered_ok`); cached, as the convention codes are, so a
    query pays no extra jitted call."""
    return bool(queues.layered_ok(8, _OCTILE, h_kind, False, 1.0, 1.0, 0.0, 0, tie))


def ring_args(ws: Workspace, rows: int, cols: int, layered: bool) -> tuple:
    """``jps_kernel``'s ring (``bhead``, ``rmask``) for a grid of ``rows`` x ``cols``,
    from workspace ``ws``: RING_SCALE * 3 * max(rows, cols) + 2 buckets rounded up to a
    power of two (jps_kernel's Notes say why that many), one bucket unless ``layered``.
    The workspace keeps the array between queries, all -1, so that no query allocates
    and sets it."""
    need = jps.RING_SCALE * 3 * max(rows, cols) + 2 if layered else 1
    buckets = 1 << (need - 1).bit_length()
    return ws.ring(buckets), buckets - 1


def _query(grid: np.ndarray, start: tuple, goal: tuple) -> tuple:
    """The kernels' :class:`~astar_study.kernels.theta.Query`, as a plain tuple."""
    rows, cols = grid.shape
    return grid.reshape(-1), rows, cols, start[0] * cols + start[1], goal[0] * cols + goal[1]


def _state(ws: Workspace, layer_stack: bool = False) -> tuple:
    """A fresh stamp base's :class:`~astar_study.kernels.theta.Cells` and the
    :class:`~astar_study.kernels.theta.Heap` of ``ws``, as plain tuples, and the layer
    stack (a list of it, empty unless ``layer_stack``)."""
    g, fval, parent, mark, base, hf, ht, hs, hc, *stack = ws.state_args(ws.take(),
                                                                        layer_stack)
    return (g, fval, parent, mark, base), (hf, ht, hs, hc), stack


def jps_args(ws: Workspace, grid: np.ndarray, start: tuple, goal: tuple, codes: tuple,
             trace: bool, layered: bool) -> tuple:
    """The arguments of :func:`~astar_study.kernels.jps.jps_kernel` for one validated
    query in workspace ``ws`` (which must hold the ``live`` array: the layer stack);
    ``codes``: the heuristic, corner and tie codes."""
    rows, cols = grid.shape
    cells, heap, (stack,) = _state(ws, layer_stack=True)
    bhead, rmask = ring_args(ws, rows, cols, layered)
    return (_query(grid, start, goal), (jps.row_words(grid), jps.successor_table()),
            (*codes, trace, layered), cells, heap, (stack, bhead, rmask))


def run_jps(algorithm, grid, start, goal, conventions, trace) -> SearchResult:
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
        With ``scanned`` set (see :mod:`astar_study.kernels.jps` for every count).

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
        out = jps.jps_kernel(*jps_args(ws, grid, start, goal, (h_kind, corner, tie),
                                       trace, layered))
    except BaseException:  # a MemoryError mid-search: the ring may hold this query's
        ws.drop_ring()  # buckets, so the next query gets a fresh one
        raise
    return _result(ws, out, cols, algorithm, conventions, trace)


def run_theta(algorithm, grid, start, goal, conventions, trace) -> SearchResult:
    """Run Theta* (``"theta_star"``) or Lazy Theta* (``"lazy_theta_star"``) on a validated
    grid and endpoints (called by :func:`astar_study.search`); the parameters are
    :func:`run_jps`'s.

    Returns
    -------
    SearchResult
        ``path`` of turning points; ``cost == length`` (Euclidean); ``conventions`` with
        ``heuristic="euclidean"``, the one Theta* uses. See
        :mod:`astar_study.kernels.theta`.

    Raises
    ------
    AlgorithmError
        Conventions Theta* does not support (see :func:`check_theta`).
    """
    if algorithm not in THETAS:
        raise AlgorithmError(f"run_theta: unknown algorithm {algorithm!r}; choose one of "
                             f"{list(THETAS)}")
    check_theta(conventions, algorithm)
    _, _, _, corner, _, tie = conventions.codes()
    ws = workspace(grid.size, sum(grid.shape))
    cells, heap, _ = _state(ws)
    out = theta.theta_kernel(_query(grid, start, goal),
                             (corner, tie, algorithm == "lazy_theta_star", trace), cells,
                             heap)
    return _result(ws, out, grid.shape[1], algorithm, _euclidean(conventions), trace)


@functools.lru_cache(maxsize=256)
def _euclidean(conventions: Conventions) -> Conventions:
    """``conventions`` with the heuristic Theta* uses (cached: ``replace`` validates)."""
    return conventions.replace(heuristic="euclidean")


def _result(ws: Workspace, out: tuple, cols: int, algorithm: str, conventions: Conventions,
            trace: bool) -> SearchResult:
    """The result of one kernel call: ``out`` holds the values both kernels return, in
    their order; the heap arrays among them (grown or not) go back to ``ws``."""
    found, flat, cost, length, expanded, generated, pushes, scanned, tr, *heap = out
    ws.keep_heap(*heap)
    frame = trace_frame(tr, cols) if trace else None
    # Numba returns its int64, float64 and bool results as Python int, float and bool.
    counts = (expanded, generated, pushes, 0)
    if found:
        return SearchResult._of(True, rows_cols(flat, cols), cost, length, counts, frame,
                                algorithm, conventions, scanned)
    return SearchResult._of(False, np.empty((0, 2), np.int64), math.nan, math.nan, counts,
                            frame, algorithm, conventions, scanned)
