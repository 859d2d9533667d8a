"""What a search returns: :class:`SearchResult` and the trace as a table."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from . import kernels as K
from .conventions import Conventions
from .errors import TraceError
from .lazy import pd

EVENTS = {K.EV_PUSH: "push", K.EV_UPDATE: "update", K.EV_POP: "pop", K.EV_REOPEN: "reopen",
          K.EV_GOAL: "goal"}


@dataclass(frozen=True)
class SearchResult:
    """Outcome of one search.

    Attributes
    ----------
    found : bool
    path : ndarray of int64, shape (k, 2)
        (row, col) cells, start first; shape (0, 2) when not found.
    cost : float
        Sum of the step costs of ``path`` under the conventions (``nan`` if not found).
    moves : int
        ``k - 1`` (``-1`` if not found).
    length : float
        Euclidean length of the path (``nan`` if not found).
    expanded : int
        Expansions: cells closed, re-expansions of reopened cells included.
    generated : int
        Distinct cells ever put in the open list (the start and, with goal-on-generate,
        the goal included).
    pushes : int
        All open-list insertions, duplicates (improved entries) included.
    reopened : int
        Closed cells moved back to the open list.
    trace : pandas.DataFrame or None
        With ``trace=True``: one row per event (push, update, pop, reopen, goal).
    algorithm : str
    conventions : Conventions
    scanned : int
        JPS only: cells stepped onto by its jumps (repeated scans included); ``-1`` for
        the algorithms where it does not apply.
    """

    found: bool
    path: np.ndarray = field(repr=False)
    cost: float
    moves: int
    length: float
    expanded: int
    generated: int
    pushes: int
    reopened: int
    trace: pd.DataFrame | None = field(default=None, repr=False)
    algorithm: str = "astar"
    conventions: Conventions = field(default_factory=Conventions, repr=False)
    scanned: int = -1

    @classmethod
    def _of(cls, found, path, cost, length, counts, trace, algorithm, conventions,
            scanned=-1) -> SearchResult:
        """The package's own constructor: the same frozen record, given its ``__dict__``
        whole, where the frozen ``__init__`` would set the fields one by one through
        ``object.__setattr__`` (a sizeable share of a small search's call). ``counts`` is
        (expanded, generated, pushes, reopened); ``moves`` follows from ``path``. Its
        callers pass values already converted."""
        obj = object.__new__(cls)
        expanded, generated, pushes, reopened = counts
        object.__setattr__(obj, "__dict__", {
            "found": found, "path": path, "cost": cost,
            "moves": len(path) - 1 if found else -1, "length": length,
            "expanded": expanded, "generated": generated, "pushes": pushes,
            "reopened": reopened, "trace": trace, "algorithm": algorithm,
            "conventions": conventions, "scanned": scanned})
        return obj


def rows_cols(flat: np.ndarray, cols: int) -> np.ndarray:
    """Flat cell ids -> a (k, 2) int64 array of (row, col); one divmod into the result
    (a third of the time of stacking ``flat // cols`` and ``flat % cols``)."""
    out = np.empty((len(flat), 2), np.int64)
    np.divmod(flat, cols, out=(out[:, 0], out[:, 1]))
    return out


def trace_frame(tr: np.ndarray, cols: int) -> pd.DataFrame:
    """The kernel's trace array as a DataFrame with 0-based (row, col) cells."""
    cell = tr[:, 1].astype(np.int64)
    parent = tr[:, 2].astype(np.int64)
    has_parent = parent >= 0
    return pd.DataFrame(
        {
            "event": [EVENTS[int(k)] for k in tr[:, 0]],
            "row": cell // cols,
            "col": cell % cols,
            "parent_row": np.where(has_parent, parent // cols, -1),
            "parent_col": np.where(has_parent, parent % cols, -1),
            "g": tr[:, 3],
            "h": tr[:, 4],
            "h_parent": tr[:, 5],
            "V": tr[:, 6],
            "f": tr[:, 7],
        }
    )


def trace_of(obj, caller: str) -> pd.DataFrame:
    """The trace DataFrame of a SearchResult (or a trace DataFrame itself), checked.

    Parameters
    ----------
    obj : SearchResult or DataFrame
        A result computed with ``trace=True``, or its ``trace``.
    caller : str
        The public function that needs the trace, named in the error message.

    Returns
    -------
    DataFrame
        The trace, with at least the columns ``event``, ``row`` and ``col``.

    Raises
    ------
    TraceError
        If ``obj`` is a result without a trace, neither a result nor a DataFrame, or a
        table without those columns.
    """
    if isinstance(obj, pd.DataFrame):
        trace = obj
    elif isinstance(obj, SearchResult):
        trace = obj.trace
        if trace is None:
            raise TraceError(
                f"{caller} needs the search's trace, but this {obj.algorithm} result has "
                "trace=None; rerun it as ast.search(..., trace=True)"
            )
    else:
        raise TraceError(
            f"{caller} takes a SearchResult computed with trace=True or its trace DataFrame, "
            f"got {type(obj).__name__}"
        )
    missing = {"event", "row", "col"} - set(trace.columns)
    if missing:
        raise TraceError(f"{caller}: the trace lacks the columns {sorted(missing)}")
    return trace
