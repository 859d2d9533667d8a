"""Drawing searches: traced cell sets, the thesis's text maps, figures, an animation, and
the open list rebuilt step by step from a trace.

Everything here reads a :class:`~astar_study.SearchResult` computed with ``trace=True``
(its ``trace`` DataFrame: one row per ``push``, ``update``, ``pop``, ``reopen`` or
``goal`` event). Nothing here runs a search except :func:`animate_search` and
:func:`draw_search`, which call :func:`astar_study.search`.

Only the object-oriented matplotlib API is used (no ``plt.show``), so every function works
under the headless Agg backend (nbmake, CI). :func:`plot_grid`, :func:`plot_traversed`,
:func:`plot_steps` and :func:`plot_count_distribution` create their figures with
``matplotlib.pyplot`` when no axes are given (so a notebook shows them); close them with
``plt.close(fig)`` in scripts and tests. :func:`animate_search` builds a figure outside
pyplot, so a notebook shows only the animation's HTML.

Colours: obstacles dark grey, generated (ever put in the open list) light blue, expanded
(popped and closed) medium blue, the path an orange line, S a green and G a red marker.

References
----------
Thesis §4.3 (the worked example's open lists), §4.4 Fig 4.6 and 4.7 (the text rendering:
S start, G goal, ``*`` traversed, ``#`` obstacle, ``.`` free).
"""

from __future__ import annotations

import math
from typing import Iterable, Mapping, Optional

import numpy as np
from ..lazy import pd

from ..errors import AstarStudyError
from ..maps.grids import random_grid
from ..results import SearchResult
from ..search import WEIGHTED, as_cell, as_grid, search

__all__ = [
    "TraceError",
    "COLORS",
    "cell_sets",
    "render_text",
    "plot_grid",
    "plot_traversed",
    "plot_steps",
    "plot_count_distribution",
    "draw_search",
    "explore",
    "animate_search",
    "open_list_after_steps",
    "compare_open_list",
]

#: Colours of the drawings, by cell class (and the path and endpoints).
COLORS = {
    "free": "#ffffff",
    "generated": "#c6dbef",
    "expanded": "#6baed6",
    "obstacle": "#2b2b2b",
    "path": "#e6550d",
    "start": "#31a354",
    "goal": "#de2d26",
}

#: Count attributes of a SearchResult that a panel title reports.
COUNTS = ("expanded", "generated", "pushes")

#: Tie rules of the open list (as :class:`~astar_study.Conventions` ``tie_break``).
TIE_BREAKS = ("fifo", "lifo", "larger_g", "smaller_h")

_OPEN_COLUMNS = ["position", "row", "col", "parent_row", "parent_col", "g", "h", "h_parent",
                 "V", "f", "event", "seq"]


class TraceError(AstarStudyError):
    """A drawing or table needs ``result.trace``, but the search ran without a trace."""


# --- helpers -------------------------------------------------------------------------------


def _trace_of(obj, caller: str) -> pd.DataFrame:
    """The trace DataFrame of a SearchResult (or a trace DataFrame itself)."""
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


def _as_shape(shape) -> tuple[int, int]:
    arr = np.asarray(shape)
    if arr.ndim == 2:  # a grid was passed
        return int(arr.shape[0]), int(arr.shape[1])
    try:
        rows, cols = (int(v) for v in shape)
    except (TypeError, ValueError):
        raise AstarStudyError(f"shape must be (rows, cols) or a 2-D grid, got {shape!r}") from None
    if rows <= 0 or cols <= 0:
        raise AstarStudyError(f"shape must be positive, got {(rows, cols)}")
    return rows, cols


def _as_mask(cells, shape, name: str) -> np.ndarray:
    """A bool mask of ``shape`` from a mask or from an iterable of (row, col) cells."""
    if cells is None:
        return np.zeros(shape, dtype=bool)
    arr = np.asarray(cells)
    if arr.dtype == bool and arr.shape == tuple(shape):
        return arr
    if arr.dtype == bool:
        raise AstarStudyError(f"{name} mask has shape {arr.shape}, the grid {tuple(shape)}")
    if arr.size == 0:
        return np.zeros(shape, dtype=bool)
    arr = arr.reshape(-1, 2) if arr.ndim == 2 and arr.shape[1] == 2 else arr
    if arr.ndim != 2 or arr.shape[1] != 2 or arr.dtype.kind not in "iu":
        raise AstarStudyError(
            f"{name} must be a bool mask of shape {tuple(shape)} or (row, col) cells, "
            f"got an array of shape {arr.shape} and dtype {arr.dtype}"
        )
    rows, cols = shape
    bad = (arr[:, 0] < 0) | (arr[:, 0] >= rows) | (arr[:, 1] < 0) | (arr[:, 1] >= cols)
    if bad.any():
        raise AstarStudyError(f"{name} has cells outside the grid: {arr[bad][:3].tolist()}")
    mask = np.zeros(shape, dtype=bool)
    mask[arr[:, 0], arr[:, 1]] = True
    return mask


def _as_path(path) -> np.ndarray:
    if path is None:
        return np.empty((0, 2), dtype=np.int64)
    arr = np.asarray(path, dtype=np.int64)
    if arr.size == 0:
        return np.empty((0, 2), dtype=np.int64)
    if arr.ndim != 2 or arr.shape[1] != 2:
        raise AstarStudyError(f"path must be (row, col) cells, shape (k, 2), got {arr.shape}")
    return arr


def _steps_of(trace: pd.DataFrame) -> np.ndarray:
    """For each event, the number of expansions (pops) at or before it."""
    return np.cumsum(trace["event"].to_numpy() == "pop")


# --- cell sets and text --------------------------------------------------------------------


def cell_sets(result, shape, steps: Optional[int] = None) -> dict:
    """Boolean masks of the cells a traced search touched.

    Parameters
    ----------
    result : SearchResult
        Computed with ``trace=True`` (or its ``trace`` DataFrame).
    shape : tuple of int or ndarray
        ``(rows, cols)`` of the grid, or the grid itself. (A SearchResult does not carry
        its grid, and the trace alone cannot tell the grid's size.)
    steps : int, optional
        Only the events up to the ``steps``-th expansion and the children it generated
        (``0``: the start alone, before any expansion). Default: the whole trace.

    Returns
    -------
    dict of str -> ndarray of bool, shape (rows, cols)
        ``"expanded"``: popped (closed) at least once; its sum equals
        ``result.expanded`` when no cell was expanded twice (``result.reopened == 0``
        guarantees it). ``"generated"``: ever put in the open list (the start and, with
        goal-on-generate, the goal included); its sum equals ``result.generated``.
        ``"open"``: in the open list at that point; ``"closed"``: closed at that point;
        ``"reopened"``: moved from the closed back to the open list at least once;
        ``"path"``: on ``result.path`` (all False for a bare trace or a not-found result).

    Raises
    ------
    TraceError
        If the result has no trace (an :class:`~astar_study.AstarStudyError`, hence a
        ``ValueError``).

    Examples
    --------
    >>> import astar_study as ast
    >>> ex = ast.paper.worked_example_grid()
    >>> res = ast.search(ex["grid"], ex["start"], ex["goal"], "improved_astar", trace=True)
    >>> sets = cell_sets(res, ex["grid"].shape)
    >>> int(sets["expanded"].sum()), int(sets["generated"].sum())
    (3, 13)
    """
    trace = _trace_of(result, "cell_sets")
    rows, cols = _as_shape(shape)
    if len(trace) and (trace["row"].max() >= rows or trace["col"].max() >= cols):
        raise AstarStudyError(
            f"the trace has cells outside the shape {(rows, cols)}; pass the grid's shape"
        )
    if steps is not None:
        steps = int(steps)
        if steps < 0:
            raise AstarStudyError(f"steps must be >= 0, got {steps}")
        trace = trace[_steps_of(trace) <= steps]  # the events before the (steps + 1)-th pop
    ev = trace["event"].to_numpy()
    r = trace["row"].to_numpy(dtype=np.int64)
    c = trace["col"].to_numpy(dtype=np.int64)

    def mask(sel):
        m = np.zeros((rows, cols), dtype=bool)
        m[r[sel], c[sel]] = True
        return m

    # the last state-changing event of each cell decides open vs closed
    changing = ev != "goal"
    last = pd.DataFrame({"cell": r[changing] * cols + c[changing], "event": ev[changing]})
    last = last.groupby("cell", sort=False)["event"].last()
    open_ = np.zeros(rows * cols, dtype=bool)
    closed = np.zeros(rows * cols, dtype=bool)
    open_[last.index[last != "pop"].to_numpy()] = True
    closed[last.index[last == "pop"].to_numpy()] = True
    path = np.zeros((rows, cols), dtype=bool)
    if isinstance(result, SearchResult) and result.found and steps is None:
        p = _as_path(result.path)
        path[p[:, 0], p[:, 1]] = True
    return {
        "expanded": mask(ev == "pop"),
        "generated": mask(ev == "push"),
        "open": open_.reshape(rows, cols),
        "closed": closed.reshape(rows, cols),
        "reopened": mask(ev == "reopen"),
        "path": path,
    }


def render_text(grid, start, goal, path=None, traversed=None, path_mark: str = "*",
                sep: str = "") -> str:
    """The map in the thesis's text format (Fig 4.6 / 4.7), one grid row per line.

    Parameters
    ----------
    grid : array_like of bool, shape (rows, cols)
        True / nonzero = obstacle.
    start, goal : tuple of int
        0-based (row, col), free cells.
    path : array_like of int, shape (k, 2), optional
        Cells of a path; marked with ``path_mark``.
    traversed : ndarray of bool, shape (rows, cols), or iterable of (row, col), optional
        Cells to mark ``*``: e.g. ``cell_sets(res, grid)["expanded"]`` (the closed
        cells) or ``["generated"]``. The thesis marks "all traversed cells" with ``*``
        and does not say which of the two it means.
    path_mark : str, default "*"
        The character of path cells. The default follows the thesis, where the path is
        among the traversed cells and not told apart; pass e.g. ``"o"`` to show it.
    sep : str, default ""
        Put between the characters of a row (``" "`` for a wider look).

    Returns
    -------
    str
        ``rows`` lines joined by ``"\\n"`` (no trailing newline). Precedence, highest
        first: ``S`` start, ``G`` goal, ``#`` obstacle, ``path_mark`` on the path, ``*``
        traversed, ``.`` free and untouched.

    References
    ----------
    Thesis §4.4, Fig 4.6 and 4.7.

    Examples
    --------
    >>> import numpy as np
    >>> g = np.zeros((2, 3), bool); g[0, 1] = True
    >>> print(render_text(g, (0, 0), (1, 2), path=[(0, 0), (1, 1), (1, 2)]))
    S#.
    .*G
    """
    arr = as_grid(grid)
    s = as_cell(start, arr, "start")
    t = as_cell(goal, arr, "goal")
    if len(path_mark) != 1:
        raise AstarStudyError(f"path_mark must be one character, got {path_mark!r}")
    chars = np.full(arr.shape, ".", dtype="<U1")
    chars[_as_mask(traversed, arr.shape, "traversed")] = "*"
    p = _as_path(path)
    if len(p):
        _as_mask(p, arr.shape, "path")  # validates the cells
        chars[p[:, 0], p[:, 1]] = path_mark
    chars[arr] = "#"
    chars[s] = "S"
    chars[t] = "G"
    return "\n".join(sep.join(row) for row in chars)


# --- figures -------------------------------------------------------------------------------


def _codes(grid, expanded, generated) -> np.ndarray:
    """0 free, 1 generated, 2 expanded, 3 obstacle."""
    codes = np.zeros(grid.shape, dtype=np.int8)
    codes[generated] = 1
    codes[expanded] = 2
    codes[grid] = 3
    return codes


def _cmap():
    from matplotlib.colors import ListedColormap

    return ListedColormap([COLORS["free"], COLORS["generated"], COLORS["expanded"],
                           COLORS["obstacle"]])


def _legend_handles():
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    return [
        Patch(facecolor=COLORS["obstacle"], label="obstacle"),
        Patch(facecolor=COLORS["generated"], edgecolor="#999999", label="generated"),
        Patch(facecolor=COLORS["expanded"], label="expanded"),
        Line2D([], [], color=COLORS["path"], lw=2, label="path"),
    ]


def _tick_positions(n: int, offset: int, most: int = 8) -> list:
    """0-based tick positions whose labels (position + offset) are round numbers."""
    step = next(k for k in (1, 2, 5, 10, 20, 25, 50, 100, 200, 250, 500, 1000, 2000, 5000,
                            10000, 10 ** 9) if n / k <= most)
    first = (-offset) % step  # smallest position with a multiple of step as label
    ticks = list(range(first, n, step))
    if offset and step > 1 and 0 not in ticks:
        ticks.insert(0, 0)  # label 1, the thesis's first row / column
    return ticks


def plot_grid(grid, start, goal, path=None, expanded=None, generated=None, ax=None,
              title: Optional[str] = None, one_based_ticks: bool = False,
              legend: bool = False, gridlines: Optional[bool] = None):
    """Draw a grid with the cells a search touched, its path, S and G.

    Parameters
    ----------
    grid : array_like of bool, shape (rows, cols)
        True / nonzero = obstacle (drawn dark).
    start, goal : tuple of int
        0-based (row, col); S drawn as a green square, G as a red star.
    path : array_like of int, shape (k, 2), optional
        Drawn as an orange line through the cell centres.
    expanded, generated : ndarray of bool, shape (rows, cols), or iterable of (row, col)
        Expanded cells are drawn medium blue, generated ones light blue (expanded wins).
        Typically ``cell_sets(res, grid)["expanded"]`` and ``["generated"]``.
    ax : matplotlib Axes, optional
        Drawn into; default a new figure from ``plt.subplots``.
    title : str, optional
    one_based_ticks : bool, default False
        Label rows and columns from 1, as the thesis prints them (§4.3, Fig 4.6).
    legend : bool, default False
        Add a legend of the cell classes.
    gridlines : bool, optional
        Thin lines between cells; default on for grids of at most 60 x 60.

    Returns
    -------
    matplotlib.axes.Axes
        Row 0 at the top, as in the thesis's figures.

    Examples
    --------
    >>> import numpy as np, matplotlib.pyplot as plt
    >>> ax = plot_grid(np.zeros((3, 3), bool), (0, 0), (2, 2), path=[(0, 0), (1, 1), (2, 2)])
    >>> plt.close(ax.figure)
    """
    arr = as_grid(grid)
    s = as_cell(start, arr, "start")
    t = as_cell(goal, arr, "goal")
    if ax is None:
        import matplotlib.pyplot as plt

        rows, cols = arr.shape
        side = 4.5 if max(rows, cols) <= 30 else 6.0
        _, ax = plt.subplots(figsize=(side * cols / max(rows, cols) + 0.5,
                                      side * rows / max(rows, cols) + 0.5))
    codes = _codes(arr, _as_mask(expanded, arr.shape, "expanded"),
                   _as_mask(generated, arr.shape, "generated"))
    ax.imshow(codes, cmap=_cmap(), vmin=-0.5, vmax=3.5, interpolation="nearest",
              origin="upper")
    rows, cols = arr.shape
    if gridlines is None:
        gridlines = max(rows, cols) <= 60
    if gridlines:  # two line collections: far cheaper to draw than minor-tick grids
        ax.vlines(np.arange(0.5, cols - 1, 1.0), -0.5, rows - 0.5, color="#bbbbbb", lw=0.4,
                  zorder=2)
        ax.hlines(np.arange(0.5, rows - 1, 1.0), -0.5, cols - 0.5, color="#bbbbbb", lw=0.4,
                  zorder=2)
    p = _as_path(path)
    if len(p):
        ax.plot(p[:, 1], p[:, 0], color=COLORS["path"], lw=2, solid_capstyle="round",
                zorder=3)
    marker = min(10.0, max(3.0, 60.0 / max(rows, cols)))
    ax.plot([s[1]], [s[0]], marker="s", color=COLORS["start"], ms=marker, zorder=4,
            linestyle="none")
    ax.plot([t[1]], [t[0]], marker="*", color=COLORS["goal"], ms=marker * 1.3, zorder=4,
            linestyle="none")
    offset = 1 if one_based_ticks else 0
    for n, setter in ((cols, ax.set_xticks), (rows, ax.set_yticks)):
        ticks = _tick_positions(n, offset)
        setter(ticks, [str(k + offset) for k in ticks])  # fixed ticks: cheap to redraw
    ax.set_xlim(-0.5, cols - 0.5)
    ax.set_ylim(rows - 0.5, -0.5)
    ax.set_xlabel("column" + (" (1-based)" if one_based_ticks else ""))
    ax.set_ylabel("row" + (" (1-based)" if one_based_ticks else ""))
    if title is not None:
        ax.set_title(title, fontsize=9)
    if legend:
        ax.legend(handles=_legend_handles(), loc="upper left", bbox_to_anchor=(1.01, 1.0),
                  fontsize=8, frameon=False)
    return ax


def _panel_title(label: str, res: SearchResult, metric: str, thesis: Optional[float]) -> str:
    text = (f"{label}: {res.moves} moves\nexpanded {res.expanded} · generated "
            f"{res.generated} · pushes {res.pushes}")
    if thesis is not None and not (isinstance(thesis, float) and math.isnan(thesis)):
        ours = getattr(res, metric)
        text += f"\nthesis {thesis:g} vs our {metric} {ours} ({ours - thesis:+g})"
    return text


def plot_traversed(grid, start, goal, results: Mapping[str, SearchResult],
                   metric: str = "expanded", thesis_counts: Optional[Mapping] = None,
                   one_based_ticks: bool = True, panel_size: float = 3.6):
    """Side-by-side panels of the cells each algorithm traversed, with their counts.

    Parameters
    ----------
    grid : array_like of bool, shape (rows, cols)
    start, goal : tuple of int
        0-based (row, col).
    results : dict of str -> SearchResult
        One panel per entry, in order; each computed with ``trace=True`` on this grid.
    metric : {"expanded", "generated", "pushes"}
        Our count that the thesis's number is set beside in the titles.
    thesis_counts : dict of str -> number, optional
        The thesis's "traversed" count per key of ``results`` (keys missing here get no
        thesis line).
    one_based_ticks : bool, default True
        Tick labels from 1, as the thesis's figures.
    panel_size : float
        Inches per panel.

    Returns
    -------
    matplotlib.figure.Figure
        ``len(results)`` map axes (``fig.axes``), one legend on the figure.

    References
    ----------
    Thesis §4.4, Fig 4.6 (previous improved A*, 222 traversed) and Fig 4.7 (modified,
    131); Chapter 5 Test 1 (A*, 388).
    """
    import matplotlib.pyplot as plt

    if metric not in COUNTS:
        raise AstarStudyError(f"metric must be one of {list(COUNTS)}, got {metric!r}")
    if not results:
        raise AstarStudyError("results is empty; pass {label: SearchResult}")
    arr = as_grid(grid)
    thesis_counts = dict(thesis_counts or {})
    n = len(results)
    fig, axes = plt.subplots(1, n, figsize=(panel_size * n, panel_size + 0.9), squeeze=False)
    for ax, (label, res) in zip(axes[0], results.items()):
        sets = cell_sets(res, arr.shape)
        plot_grid(arr, start, goal, path=res.path, expanded=sets["expanded"],
                  generated=sets["generated"], ax=ax, one_based_ticks=one_based_ticks,
                  title=_panel_title(label, res, metric, thesis_counts.get(label)))
    fig.legend(handles=_legend_handles(), loc="lower center", ncol=4, fontsize=8,
               frameon=False, bbox_to_anchor=(0.5, -0.02))
    fig.tight_layout(rect=(0, 0.05, 1, 1))
    return fig


def plot_steps(grid, start, goal, result: SearchResult, steps: Optional[Iterable[int]] = None,
               one_based_ticks: bool = True, panel_size: float = 2.8):
    """The search drawn after each of the given expansions, one panel per step.

    Closed cells are drawn as expanded, cells in the open list as generated; the cell
    expanded at that step is ringed. The last panel of a found search adds the path.

    Parameters
    ----------
    grid : array_like of bool, shape (rows, cols)
    start, goal : tuple of int
        0-based (row, col).
    result : SearchResult
        Computed with ``trace=True`` on this grid.
    steps : iterable of int, optional
        Expansion counts to draw (0 = the start alone); default every step, from 0 to
        ``result.expanded``.
    one_based_ticks : bool, default True
    panel_size : float
        Inches per panel.

    Returns
    -------
    matplotlib.figure.Figure
        One axes per step.

    References
    ----------
    Thesis §4.3, Fig 4.2-4.5 (the worked example drawn step by step).
    """
    import matplotlib.pyplot as plt

    arr = as_grid(grid)
    trace = _trace_of(result, "plot_steps")
    pops = trace[trace["event"] == "pop"]
    n_pops = len(pops)
    steps = list(range(n_pops + 1)) if steps is None else [int(k) for k in steps]
    if not steps:
        raise AstarStudyError("steps is empty")
    if min(steps) < 0 or max(steps) > n_pops:
        raise AstarStudyError(f"steps must lie in 0..{n_pops} (the expansions), got {steps}")
    off = 1 if one_based_ticks else 0
    fig, axes = plt.subplots(1, len(steps), figsize=(panel_size * len(steps), panel_size + 0.6),
                             squeeze=False)
    for ax, k in zip(axes[0], steps):
        sets = cell_sets(trace, arr.shape, steps=k)
        last = k == n_pops and k == max(steps)
        path = result.path if (last and result.found) else None
        if k == 0:
            title = "step 0: start in the open list"
        else:
            cur = pops.iloc[k - 1]
            title = f"step {k}: expand ({int(cur.row) + off},{int(cur.col) + off})"
        plot_grid(arr, start, goal, path=path, expanded=sets["closed"],
                  generated=sets["open"], ax=ax, title=title, one_based_ticks=one_based_ticks)
        if k > 0:
            ax.plot([cur.col], [cur.row], marker="o", ms=14, mfc="none", mec="black", mew=1.5,
                    linestyle="none", zorder=5)
    fig.legend(handles=_legend_handles(), loc="lower center", ncol=4, fontsize=8,
               frameon=False, bbox_to_anchor=(0.5, -0.03))
    fig.tight_layout(rect=(0, 0.06, 1, 1))
    return fig


def plot_count_distribution(df: pd.DataFrame, metrics=COUNTS, algorithms=None,
                            thesis_counts: Optional[Mapping] = None, by: Optional[str] = None,
                            bins: int = 30, panel_size: float = 3.0):
    """Histograms of search counts over many maps: one row per metric, one column per
    algorithm, with our mean and the thesis's value marked.

    Parameters
    ----------
    df : DataFrame
        From :func:`astar_study.run_experiment` (columns ``algorithm`` and the metrics).
    metrics : sequence of str
        Count columns, default ``("expanded", "generated", "pushes")``.
    algorithms : sequence of str, optional
        Values of ``df.algorithm`` to draw, in order; default all, in order of appearance.
    thesis_counts : dict of str -> number, optional
        The thesis's "traversed" count per algorithm, drawn as a dashed red line on every
        metric's panel (the thesis does not say which count it means). The x range is
        widened to show it.
    by : str, optional
        A column (e.g. ``"conventions"``) whose groups are overlaid in each panel, in
        different colours with shared bins.
    bins : int
        Number of bins when the counts span more than 60 values; otherwise one bin per
        integer.
    panel_size : float

    Returns
    -------
    matplotlib.figure.Figure
        ``len(metrics) * len(algorithms)`` axes.
    """
    import matplotlib.pyplot as plt

    metrics = list(metrics)
    missing = [m for m in ["algorithm", *metrics, *([by] if by else [])] if m not in df.columns]
    if missing:
        raise AstarStudyError(f"columns {missing} not in the table; it has {list(df.columns)}")
    if algorithms is None:
        algorithms = list(pd.unique(df["algorithm"]))
    algorithms = list(algorithms)
    if not algorithms or not metrics:
        raise AstarStudyError("nothing to draw: no algorithms or no metrics")
    thesis_counts = dict(thesis_counts or {})
    groups = [(None, df)] if by is None else list(df.groupby(by, sort=False))
    palette = [COLORS["expanded"], "#fd8d3c", "#74c476", "#9e9ac8", "#969696"]
    fig, axes = plt.subplots(len(metrics), len(algorithms),
                             figsize=(panel_size * len(algorithms), 0.8 * panel_size * len(metrics)),
                             squeeze=False)
    for i, metric in enumerate(metrics):
        for j, alg in enumerate(algorithms):
            ax = axes[i, j]
            values = []
            for _, grp in groups:
                x = pd.to_numeric(grp.loc[grp["algorithm"] == alg, metric], errors="coerce")
                values.append(x[np.isfinite(x)].to_numpy(dtype=float))
            every = np.concatenate(values) if values else np.empty(0)
            if len(every):
                lo, hi = float(every.min()), float(every.max())
                edges = (np.arange(math.floor(lo), math.floor(hi) + 2) - 0.5
                         if hi - lo <= 60 else np.linspace(lo, hi, bins + 1))
            for k, ((name, _), x) in enumerate(zip(groups, values)):
                if not len(x):
                    continue
                colour = palette[k % len(palette)]
                prefix = "ours" if name is None else f"ours ({by}={name})"
                ax.hist(x, bins=edges, color=colour, alpha=0.75 if by else 1.0,
                        edgecolor="white", lw=0.3)
                ax.axvline(x.mean(), color=colour if by else "black", lw=1.2,
                           label=f"{prefix}: mean {x.mean():.1f}")
            thesis = thesis_counts.get(alg)
            if thesis is not None:
                ax.axvline(thesis, color=COLORS["goal"], ls="--", lw=1.5,
                           label=f"printed in the thesis: {thesis:g}")
                lo, hi = ax.get_xlim()
                pad = 0.04 * (max(hi, thesis) - min(lo, thesis))
                ax.set_xlim(min(lo, thesis - pad), max(hi, thesis + pad))
            ax.legend(fontsize=7, frameon=False)
            ax.set_title(f"{alg}: {metric}", fontsize=9)
            if j == 0:
                ax.set_ylabel("maps")
    fig.tight_layout()
    return fig


def draw_search(grid, start, goal, algorithm: str = "astar", conventions="thesis", ax=None,
                one_based_ticks: bool = False, legend: bool = True, **options):
    """Run one traced search and draw it: expanded and generated cells, path, counts.

    Parameters
    ----------
    grid, start, goal, algorithm, conventions
        As :func:`astar_study.search`.
    ax : matplotlib Axes, optional
    one_based_ticks, legend : bool
        As :func:`plot_grid`.
    **options
        ``weight`` and the modified A* options of :func:`astar_study.search`.

    Returns
    -------
    (matplotlib.axes.Axes, SearchResult)
    """
    res = search(grid, start, goal, algorithm, conventions, trace=True, **options)
    arr = as_grid(grid)
    sets = cell_sets(res, arr.shape)
    status = f"{res.moves} moves, cost {res.cost:.3f}" if res.found else "no path"
    title = (f"{algorithm}: {status}\nexpanded {res.expanded} · generated {res.generated} · "
             f"pushes {res.pushes} · reopened {res.reopened}")
    ax = plot_grid(arr, start, goal, path=res.path, expanded=sets["expanded"],
                   generated=sets["generated"], ax=ax, title=title,
                   one_based_ticks=one_based_ticks, legend=legend)
    return ax, res


#: Options of :func:`astar_study.search` and the algorithms they apply to (None: all).
_OPTION_SCOPE = {
    "weight": WEIGHTED,
    "optimal_child": ("modified_astar",),
    "penalty_on_update": ("modified_astar",),
    "penalty_scale": ("modified_astar",),
    "compare": None,
    "reopen": None,
}


def explore(size, density: float, seed: int, start=(0, 0), goal=None,
            algorithm: str = "astar", conventions="thesis", ax=None, **options):
    """One view of the interactive explorer: a seeded random map, searched and drawn.

    Parameters
    ----------
    size : int or tuple of int
        ``rows`` (square) or ``(rows, cols)``.
    density : float
        Share of obstacle cells (:func:`astar_study.random_grid`; the map is not redrawn
        until solvable, so a high density may leave no path, which the drawing says).
    seed : int
    start, goal : tuple of int, optional
        0-based (row, col); negative values count from the end (``(-1, -1)`` is the
        bottom-right corner, the default goal); values beyond the grid are clipped to it.
        Both are kept free.
    algorithm, conventions
        As :func:`astar_study.search`.
    ax : matplotlib Axes, optional
    **options
        ``weight``, ``compare``, ``reopen``, ``optimal_child``, ``penalty_on_update``,
        ``penalty_scale``. Those that do not apply to ``algorithm`` (e.g. ``weight`` for
        ``"astar"``) are left out and listed in the third return value, so one set of
        widgets can drive every algorithm.

    Returns
    -------
    (matplotlib.axes.Axes, SearchResult, list of str)
        The drawing, the result (with trace) and the names of the ignored options.
    """
    rows, cols = (int(size), int(size)) if np.ndim(size) == 0 else (int(v) for v in size)
    if rows < 1 or cols < 1:
        raise AstarStudyError(f"size must be positive, got {size!r}")

    def place(cell, name):
        try:
            r, c = (int(v) for v in cell)
        except (TypeError, ValueError):
            raise AstarStudyError(f"{name} must be a (row, col) pair, got {cell!r}") from None
        r = r + rows if r < 0 else r
        c = c + cols if c < 0 else c
        return min(max(r, 0), rows - 1), min(max(c, 0), cols - 1)

    s = place(start, "start")
    t = place((-1, -1) if goal is None else goal, "goal")
    unknown = sorted(set(options) - set(_OPTION_SCOPE))
    if unknown:
        raise AstarStudyError(f"unknown options {unknown}; choose from {sorted(_OPTION_SCOPE)}")
    used = {k: v for k, v in options.items()
            if _OPTION_SCOPE[k] is None or algorithm in _OPTION_SCOPE[k]}
    ignored = sorted(set(options) - set(used))
    m = random_grid((rows, cols), density, int(seed), s, t)
    ax, res = draw_search(m.grid, m.start, m.goal, algorithm, conventions, ax=ax, **used)
    return ax, res, ignored


# --- animation -----------------------------------------------------------------------------


def animate_search(grid, start, goal, algorithm: str = "astar", conventions="thesis",
                   interval: int = 50, max_frames: int = 300, one_based_ticks: bool = False,
                   figsize=(4.0, 4.2), dpi: int = 72, **options):
    """An animation of a search's expansion order, rebuilt from its trace.

    Frame ``i`` shows the closed cells (medium blue) and the open list (light blue) after
    about ``(i + 1) / n_frames`` of the expansions, with the cell just expanded ringed;
    the last frame shows every expansion and, if found, the path. With more expansions
    than ``max_frames`` several expansions share a frame.

    Parameters
    ----------
    grid, start, goal, algorithm, conventions
        As :func:`astar_study.search`.
    interval : int
        Milliseconds between frames.
    max_frames : int
        At most this many frames (keeps ``to_jshtml`` small and fast).
    one_based_ticks : bool
    figsize : tuple of float
    dpi : int
        Resolution of the frames (72 keeps the HTML small).
    **options
        ``weight`` and the modified A* options of :func:`astar_study.search`.

    Returns
    -------
    matplotlib.animation.FuncAnimation
        With ``max(1, min(expansions, max_frames))`` frames; ``anim.result`` is the
        SearchResult and ``anim.n_frames`` the frame count. The figure is not registered
        with pyplot: show it with ``IPython.display.HTML(anim.to_jshtml())``.

    Examples
    --------
    >>> import numpy as np
    >>> anim = animate_search(np.zeros((4, 4), bool), (0, 0), (3, 3), max_frames=10)
    >>> anim.n_frames == anim.result.expanded
    True
    """
    from matplotlib.animation import FuncAnimation
    from matplotlib.figure import Figure

    max_frames = int(max_frames)
    if max_frames < 1:
        raise AstarStudyError(f"max_frames must be >= 1, got {max_frames}")
    arr = as_grid(grid)
    res = search(arr, start, goal, algorithm, conventions, trace=True, **options)
    trace = res.trace
    ev = trace["event"].to_numpy()
    step = _steps_of(trace)
    rows, cols = arr.shape
    cell = trace["row"].to_numpy(np.int64) * cols + trace["col"].to_numpy(np.int64)
    big = np.iinfo(np.int64).max
    # expansion count at which each cell was first generated / first expanded
    first_push = np.full(rows * cols, big, dtype=np.int64)
    first_pop = np.full(rows * cols, big, dtype=np.int64)
    sel = ev == "push"
    np.minimum.at(first_push, cell[sel], step[sel])
    sel = ev == "pop"
    np.minimum.at(first_pop, cell[sel], step[sel])
    popped = cell[sel]
    n_exp = len(popped)
    n_frames = max(1, min(n_exp, max_frames))
    # expansions shown in frame i: ceil((i + 1) * n_exp / n_frames)
    shown = [-(-(i + 1) * n_exp // n_frames) for i in range(n_frames)]

    fig = Figure(figsize=figsize, dpi=dpi)
    ax = fig.add_subplot()
    plot_grid(arr, start, goal, ax=ax, one_based_ticks=one_based_ticks,
              gridlines=max(rows, cols) <= 40)
    image = ax.images[0]
    (path_line,) = ax.plot([], [], color=COLORS["path"], lw=2, zorder=3)
    (ring,) = ax.plot([], [], marker="o", ms=max(4.0, 120.0 / max(rows, cols)), mfc="none",
                      mec="black", mew=1.2, linestyle="none", zorder=5)
    title = ax.set_title("", fontsize=8)
    fig.tight_layout()
    obstacles = arr.reshape(-1)

    def update(i):
        k = shown[i]
        codes = np.zeros(rows * cols, dtype=np.int8)
        codes[first_push < k + 1] = 1
        codes[first_pop <= k] = 2
        codes[obstacles] = 3
        image.set_data(codes.reshape(rows, cols))
        if k > 0:
            cur = popped[k - 1]
            ring.set_data([cur % cols], [cur // cols])
        last = i == n_frames - 1
        if last and res.found:
            path_line.set_data(res.path[:, 1], res.path[:, 0])
        else:
            path_line.set_data([], [])
        status = (f", {res.moves} moves" if res.found else ", no path") if last else ""
        title.set_text(f"{algorithm}: expansion {k}/{n_exp}{status}")
        return image, path_line, ring, title

    anim = FuncAnimation(fig, update, frames=n_frames, interval=interval, blit=False,
                         repeat=False)
    anim.result = res
    anim.n_frames = n_frames
    return anim


# --- the open list, step by step -----------------------------------------------------------


def _tie_key(tie_break: str, entry: dict) -> tuple:
    if tie_break == "lifo":
        return (0.0, -entry["seq"])
    if tie_break == "larger_g":
        return (-entry["g"], entry["seq"])
    if tie_break == "smaller_h":
        return (entry["h"], entry["seq"])
    return (0.0, entry["seq"])


def open_list_after_steps(trace, tie_break: Optional[str] = None,
                          one_based: bool = False) -> list:
    """The open list after each expansion, rebuilt from a search's trace.

    Each cell has at most one live entry (the kernel's open list: an improved entry
    replaces the old one). A ``push``, ``update`` or ``reopen`` event adds or replaces
    the live entry of its cell; a ``pop`` removes it.

    Parameters
    ----------
    trace : SearchResult or DataFrame
        A result computed with ``trace=True``, or its ``trace``.
    tie_break : {"fifo", "lifo", "larger_g", "smaller_h"}, optional
        Order among equal f, as the kernel's: FIFO = first inserted first. Default: the
        result's conventions (``"fifo"`` for a bare trace or a bfs result).
    one_based : bool, default False
        Report cells and parents 1-based, as the thesis prints them (§4.3).

    Returns
    -------
    list of DataFrame
        Element ``k`` is the open list after the ``k``-th expansion, element 0 the one
        before any (the start alone); ``len == number of expansions + 1``. Columns:
        ``position`` (1 = next to be popped), ``row``, ``col``, ``parent_row``,
        ``parent_col`` (nullable ``Int64``, ``<NA>`` for the start), ``g``, ``h``,
        ``h_parent``, ``V``, ``f``, ``event`` (how the entry got there: push, update or
        reopen), ``seq`` (the event's index in the trace, i.e. insertion order). Sorted
        by f, then the tie rule.

    References
    ----------
    Thesis §4.3: the lists printed after the initiation, step 1 and step 2.

    Examples
    --------
    >>> import astar_study as ast
    >>> ex = ast.paper.worked_example_grid()
    >>> res = ast.search(ex["grid"], ex["start"], ex["goal"], "improved_astar", trace=True)
    >>> lists = open_list_after_steps(res, one_based=True)
    >>> lists[1].f.tolist()
    [9.0, 10.0, 11.0, 12.0]
    """
    df = _trace_of(trace, "open_list_after_steps")
    if tie_break is None:
        tie_break = "fifo"
        if isinstance(trace, SearchResult) and trace.algorithm != "bfs":
            tie_break = trace.conventions.tie_break
    if tie_break not in TIE_BREAKS:
        raise AstarStudyError(f"tie_break must be one of {list(TIE_BREAKS)}, got {tie_break!r}")
    need = {"parent_row", "parent_col", "g", "h", "h_parent", "V", "f"} - set(df.columns)
    if need:
        raise TraceError(f"open_list_after_steps: the trace lacks the columns {sorted(need)}")
    off = 1 if one_based else 0
    live: dict = {}
    out = []

    def snapshot():
        entries = sorted(live.values(), key=lambda e: (e["f"], *_tie_key(tie_break, e)))
        table = pd.DataFrame(entries, columns=_OPEN_COLUMNS[1:])
        table.insert(0, "position", np.arange(1, len(table) + 1))
        for col in ("row", "col"):
            table[col] = table[col].astype(np.int64) + off
        for col in ("parent_row", "parent_col"):
            vals = table[col].to_numpy(dtype=np.int64)
            table[col] = pd.array([v + off if v >= 0 else pd.NA for v in vals], dtype="Int64")
        table["seq"] = table["seq"].astype(np.int64)
        return table

    for seq, ev in enumerate(df.itertuples(index=False)):
        key = (int(ev.row), int(ev.col))
        if ev.event == "pop":
            out.append(snapshot())
            live.pop(key, None)
        elif ev.event in ("push", "update", "reopen"):
            live[key] = dict(row=key[0], col=key[1], parent_row=int(ev.parent_row),
                             parent_col=int(ev.parent_col), g=float(ev.g), h=float(ev.h),
                             h_parent=float(ev.h_parent), V=float(ev.V), f=float(ev.f),
                             event=ev.event, seq=seq)
    out.append(snapshot())
    return out


def compare_open_list(ours: pd.DataFrame, printed: pd.DataFrame) -> pd.DataFrame:
    """Set an open list rebuilt from a trace beside one printed in the thesis.

    Parameters
    ----------
    ours : DataFrame
        One element of :func:`open_list_after_steps` (in the same coordinates as
        ``printed``: pass ``one_based=True`` for the thesis's lists).
    printed : DataFrame
        The thesis's entries of the same step, e.g. ``paper.worked_example()`` filtered
        on ``step``: columns ``order``, ``cell_row``, ``cell_col``, ``parent_row``,
        ``parent_col``, ``g``, ``h``, ``h_parent``, ``f`` and optionally ``note``.

    Returns
    -------
    DataFrame
        One row per cell in either list, in the thesis's order (ours-only rows last):
        ``cell``, ``thesis_order``, ``our_order``, ``thesis_parent``, ``our_parent``, then
        ``thesis_*`` / ``our_*`` for ``g``, ``h``, ``h_parent``, ``f``, and ``match``:
        ``"match"`` (same parent, g, h, h(p) and f, and the same rank among the matching
        cells of both lists), ``"match, order differs"`` (same values, another rank: a tie
        broken the other way),
        ``"mismatch: <fields>"``, ``"only in thesis"`` or ``"only in ours"``; and the
        thesis's ``note``.
    """
    need = {"order", "cell_row", "cell_col", "parent_row", "parent_col", "g", "h",
            "h_parent", "f"}
    missing = need - set(printed.columns)
    if missing:
        raise AstarStudyError(f"printed lacks the columns {sorted(missing)}")

    def cell(r, c):
        if pd.isna(r) or pd.isna(c):
            return ""
        return f"({int(r)},{int(c)})"

    rows = []
    mine = {(int(e.row), int(e.col)): e for e in ours.itertuples(index=False)}
    seen = set()
    for p in printed.sort_values("order").itertuples(index=False):
        key = (int(p.cell_row), int(p.cell_col))
        e = mine.get(key) if key not in seen else None
        seen.add(key)
        row = dict(cell=cell(*key), thesis_order=int(p.order),
                   thesis_parent=cell(p.parent_row, p.parent_col))
        for col in ("g", "h", "h_parent", "f"):
            row[f"thesis_{col}"] = float(getattr(p, col))
        if e is None:
            row.update(our_order=pd.NA, our_parent="", match="only in thesis")
        else:
            row.update(our_order=int(e.position), our_parent=cell(e.parent_row, e.parent_col))
            for col in ("g", "h", "h_parent", "f"):
                row[f"our_{col}"] = float(getattr(e, col))
            wrong = [c for c in ("g", "h", "h_parent", "f")
                     if row[f"thesis_{c}"] != row[f"our_{c}"]]
            if row["thesis_parent"] != row["our_parent"]:
                wrong.insert(0, "parent")
            if wrong:
                row["match"] = "mismatch: " + ", ".join(wrong)
            else:
                row["match"] = "match"
        row["note"] = str(getattr(p, "note", "") or "")
        rows.append(row)
    # Order: compare ranks among the cells in both lists, so that one extra or missing
    # entry does not shift every later one.
    both = [r for r in rows if r["match"] == "match"]
    by_ours = sorted(both, key=lambda r: r["our_order"])
    for r, r_ours in zip(both, by_ours):
        if r is not r_ours:
            r["match"] = "match, order differs"
    for key, e in mine.items():
        if key in seen:
            continue
        row = dict(cell=cell(*key), thesis_order=pd.NA, thesis_parent="",
                   our_order=int(e.position), our_parent=cell(e.parent_row, e.parent_col),
                   match="only in ours", note="")
        for col in ("g", "h", "h_parent", "f"):
            row[f"our_{col}"] = float(getattr(e, col))
        rows.append(row)
    cols = ["cell", "thesis_order", "our_order", "thesis_parent", "our_parent"]
    for col in ("g", "h", "h_parent", "f"):
        cols += [f"thesis_{col}", f"our_{col}"]
    cols += ["match", "note"]
    out = pd.DataFrame(rows).reindex(columns=cols)
    for col in ("thesis_order", "our_order"):
        out[col] = out[col].astype("Int64")
    return out
