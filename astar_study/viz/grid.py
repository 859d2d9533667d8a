"""Figures of one grid map: the cells a traced search touched, the thesis's text maps,
the map drawn with its expanded and generated cells, side-by-side panels, step-by-step
panels; and the colours and legend every drawing shares.

Everything here reads a :class:`~astar_study.SearchResult` computed with ``trace=True``
(its ``trace`` DataFrame: one row per ``push``, ``update``, ``pop``, ``reopen`` or
``goal`` event).

Only the object-oriented matplotlib API is used (no ``plt.show``), so every function works
under the headless Agg backend (nbmake, CI). :func:`plot_grid`, :func:`plot_traversed` and
:func:`plot_steps` create their figures with ``matplotlib.pyplot`` when no axes are given
(so a notebook shows them); close them with ``plt.close(fig)`` in scripts and tests.

Colours: obstacles dark grey, generated (ever put in the open list) light blue, expanded
(popped and closed) medium blue, the path an orange line, S a bluish-green square and G a
vermillion star (Okabe-Ito colours, told apart with colour-vision deficiencies; the shapes
differ too). Rows and columns are labelled 1-based, as the thesis prints them, and the
axis labels say so. Every figure is drawn in the package's style
(:mod:`astar_study.viz.style`).

References
----------
Thesis §4.3 (the worked example drawn step by step), §4.4 Fig 4.6 and 4.7 (the text
rendering: S start, G goal, ``*`` traversed, ``#`` obstacle, ``.`` free).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping

import numpy as np

from ..errors import AstarStudyError
from ..lazy import pd
from ..results import SearchResult, trace_of
from ..search import as_cell, as_grid
from .style import PAGE_WIDTH, algorithm_label, styled

__all__ = [
    "COLORS",
    "cell_sets",
    "render_text",
    "plot_grid",
    "plot_traversed",
    "plot_steps",
]

#: Colours of the drawings, by cell class (and the path and endpoints).
COLORS = {
    "free": "#ffffff",
    "generated": "#c6dbef",
    "expanded": "#6baed6",
    "obstacle": "#2b2b2b",
    "path": "#E69F00",
    "start": "#009E73",
    "goal": "#D55E00",
}

#: Count attributes of a SearchResult that a panel title reports.
COUNTS = ("expanded", "generated", "pushes")

# --- helpers -------------------------------------------------------------------------------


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


def cell_sets(result, shape, steps: int | None = None) -> dict:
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
    trace = trace_of(result, "cell_sets")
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


def _legend_handles(endpoints: bool = True):
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    handles = [
        Patch(facecolor=COLORS["obstacle"], label="obstacle"),
        Patch(facecolor=COLORS["generated"], edgecolor="#999999", lw=0.5,
              label="generated (put in the open list)"),
        Patch(facecolor=COLORS["expanded"], label="expanded (closed)"),
        Line2D([], [], color=COLORS["path"], lw=2, label="path"),
    ]
    if endpoints:
        handles += [
            Line2D([], [], marker="s", color=COLORS["start"], linestyle="none", ms=5,
                   label="start S"),
            Line2D([], [], marker="*", color=COLORS["goal"], linestyle="none", ms=7,
                   label="goal G"),
        ]
    return handles


def _axis_labels(ax, one_based: bool) -> None:
    suffix = " (1-based)" if one_based else " (0-based)"
    ax.set_xlabel("column" + suffix)
    ax.set_ylabel("row" + suffix)


def _tick_positions(n: int, offset: int, most: int = 8) -> list:
    """0-based tick positions whose labels (position + offset) are round numbers."""
    step = next(k for k in (1, 2, 5, 10, 20, 25, 50, 100, 200, 250, 500, 1000, 2000, 5000,
                            10000, 10 ** 9) if n / k <= most)
    first = (-offset) % step  # smallest position with a multiple of step as label
    ticks = list(range(first, n, step))
    if offset and step > 1 and 0 not in ticks:
        ticks.insert(0, 0)  # label 1, the thesis's first row / column
    return ticks


def grid_frame(ax, rows: int, cols: int, one_based_ticks: bool = True,
               gridlines: bool | None = None) -> None:
    """The frame of a map drawing: cell ``(r, c)`` (0-based) centred at ``x = c, y = r``,
    row 0 at the top, round tick labels (1-based by default, said in the axis labels),
    thin lines between cells (default for maps of at most 60 x 60)."""
    if gridlines is None:
        gridlines = max(rows, cols) <= 60
    if gridlines:  # two line collections: far cheaper to draw than minor-tick grids
        ax.vlines(np.arange(0.5, cols - 1, 1.0), -0.5, rows - 0.5, color="#bbbbbb", lw=0.3,
                  zorder=2)
        ax.hlines(np.arange(0.5, rows - 1, 1.0), -0.5, cols - 0.5, color="#bbbbbb", lw=0.3,
                  zorder=2)
    offset = 1 if one_based_ticks else 0
    for n, setter in ((cols, ax.set_xticks), (rows, ax.set_yticks)):
        ticks = _tick_positions(n, offset)
        setter(ticks, [str(k + offset) for k in ticks])  # fixed ticks: cheap to redraw
    ax.set_xlim(-0.5, cols - 0.5)
    ax.set_ylim(rows - 0.5, -0.5)
    _axis_labels(ax, one_based_ticks)


@styled
def plot_grid(grid, start, goal, path=None, expanded=None, generated=None, ax=None,
              title: str | None = None, one_based_ticks: bool = True,
              legend: bool = False, gridlines: bool | None = None):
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
    one_based_ticks : bool, default True
        Label rows and columns from 1, as the thesis prints them (§4.3, Fig 4.6); the
        axis labels say which (``"column (1-based)"``). The cells passed in stay 0-based.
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
        side = 3.0 if max(rows, cols) <= 30 else 4.5
        _, ax = plt.subplots(figsize=(side * cols / max(rows, cols) + 0.6,
                                      side * rows / max(rows, cols) + 0.5))
    codes = _codes(arr, _as_mask(expanded, arr.shape, "expanded"),
                   _as_mask(generated, arr.shape, "generated"))
    ax.imshow(codes, cmap=_cmap(), vmin=-0.5, vmax=3.5, interpolation="nearest",
              origin="upper")
    rows, cols = arr.shape
    grid_frame(ax, rows, cols, one_based_ticks, gridlines)
    p = _as_path(path)
    if len(p):
        ax.plot(p[:, 1], p[:, 0], color=COLORS["path"], lw=2, solid_capstyle="round",
                zorder=3)
    marker = min(9.0, max(3.0, 110.0 / max(rows, cols)))
    ax.plot([s[1]], [s[0]], marker="s", color=COLORS["start"], ms=marker, zorder=4,
            linestyle="none")
    ax.plot([t[1]], [t[0]], marker="*", color=COLORS["goal"], ms=marker * 1.3, zorder=4,
            linestyle="none")
    if title is not None:
        ax.set_title(title)
    if legend:
        ax.legend(handles=_legend_handles(), loc="upper left", bbox_to_anchor=(1.02, 1.0))
    return ax


def _panel_title(label: str, res: SearchResult, metric: str, thesis: float | None) -> str:
    """``label`` in words, our counts, and the thesis's count beside the one of ``metric``
    (no difference is printed: the thesis does not say what it counts)."""
    status = f"{res.moves} moves" if res.found else "no path"
    text = (f"{algorithm_label(label)}\n{status}, {res.expanded} expanded,\n"
            f"{res.generated} generated, {res.pushes} pushes")
    if thesis is not None and not (isinstance(thesis, float) and math.isnan(thesis)):
        text += f"\nthesis: {thesis:g} traversed (ours: {getattr(res, metric)} {metric})"
    return text


#: Inches a figure's title takes above the panels.
_TITLE_ROOM = 0.25


def _figure_title(fig, title, bottom: float, w_pad: float) -> None:
    """Lay the panels out above ``bottom`` inches (the legend's room) and below the
    figure's ``title``, if any."""
    height = fig.get_figheight()
    top = 1 - (_TITLE_ROOM / height if title else 0.0)
    fig.tight_layout(rect=(0, bottom / height, 1, top), w_pad=w_pad)
    if title:
        fig.suptitle(title, y=1 - 0.04 / height, va="top")


@styled
def plot_traversed(grid, start, goal, results: Mapping[str, SearchResult],
                   metric: str = "expanded", thesis_counts: Mapping | None = None,
                   one_based_ticks: bool = True, panel_size: float | None = None,
                   title: str | None = None):
    """Side-by-side panels of the cells each algorithm traversed, with their counts.

    Parameters
    ----------
    grid : array_like of bool, shape (rows, cols)
    start, goal : tuple of int
        0-based (row, col).
    results : dict of str -> SearchResult
        One panel per entry, in order; each computed with ``trace=True`` on this grid.
        The keys are algorithm labels (``"astar"``, ``"weighted_astar_w2"``), titled in
        words (:func:`~astar_study.viz.style.algorithm_label`).
    metric : {"expanded", "generated", "pushes"}
        Our count that the thesis's number is set beside in the titles.
    thesis_counts : dict of str -> number, optional
        The thesis's "traversed" count per key of ``results`` (keys missing here get no
        thesis line).
    one_based_ticks : bool, default True
        Tick labels from 1, as the thesis's figures.
    panel_size : float, optional
        Inches per panel; default: the panels share a page's width (at most 3.2 in each).
    title : str, optional
        The figure's title, above the panels' own.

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
    side = panel_size if panel_size is not None else min(3.2, PAGE_WIDTH / n)
    extra = (0.75 if thesis_counts else 0.6) + (_TITLE_ROOM if title else 0.0)
    fig, axes = plt.subplots(1, n, figsize=(side * n, side + extra + 0.1), squeeze=False)
    for ax, (label, res) in zip(axes[0], results.items()):
        sets = cell_sets(res, arr.shape)
        plot_grid(arr, start, goal, path=res.path, expanded=sets["expanded"],
                  generated=sets["generated"], ax=ax, one_based_ticks=one_based_ticks,
                  title=_panel_title(label, res, metric, thesis_counts.get(label)))
    _figure_title(fig, title, bottom=0.4, w_pad=0.8)
    fig.legend(handles=_legend_handles(), loc="lower center", ncol=3,
               bbox_to_anchor=(0.5, 0.0))
    return fig


@styled
def plot_steps(grid, start, goal, result: SearchResult, steps: Iterable[int] | None = None,
               one_based_ticks: bool = True, panel_size: float | None = None,
               title: str | None = None):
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
    panel_size : float, optional
        Inches per panel; default: the panels share a page's width (at most 2.6 in each).
    title : str, optional
        The figure's title, above the panels' own.

    Returns
    -------
    matplotlib.figure.Figure
        One axes per step.

    References
    ----------
    Thesis §4.3, Fig 4.2-4.5 (the worked example drawn step by step).
    """
    import matplotlib.pyplot as plt
    from matplotlib.lines import Line2D

    arr = as_grid(grid)
    trace = trace_of(result, "plot_steps")
    pops = trace[trace["event"] == "pop"]
    n_pops = len(pops)
    steps = list(range(n_pops + 1)) if steps is None else [int(k) for k in steps]
    if not steps:
        raise AstarStudyError("steps is empty")
    if min(steps) < 0 or max(steps) > n_pops:
        raise AstarStudyError(f"steps must lie in 0..{n_pops} (the expansions), got {steps}")
    off = 1 if one_based_ticks else 0
    side = panel_size if panel_size is not None else min(2.6, PAGE_WIDTH / len(steps))
    fig, axes = plt.subplots(1, len(steps), squeeze=False, figsize=(
        side * len(steps), side + 0.6 + (_TITLE_ROOM if title else 0.0)))
    for ax, k in zip(axes[0], steps):
        sets = cell_sets(trace, arr.shape, steps=k)
        last = k == n_pops and k == max(steps)
        path = result.path if (last and result.found) else None
        if k == 0:
            panel = "step 0: start in the open list"
        else:
            cur = pops.iloc[k - 1]
            panel = f"step {k}: expand ({int(cur.row) + off},{int(cur.col) + off})"
        plot_grid(arr, start, goal, path=path, expanded=sets["closed"],
                  generated=sets["open"], ax=ax, title=panel, one_based_ticks=one_based_ticks)
        if k > 0:
            ax.plot([cur.col], [cur.row], marker="o", ms=min(14.0, 300.0 / max(arr.shape)),
                    mfc="none", mec="black", mew=1.2, linestyle="none", zorder=5)
    _figure_title(fig, title, bottom=0.42, w_pad=0.6)
    handles = _legend_handles()
    handles.append(Line2D([], [], marker="o", mfc="none", mec="black", linestyle="none",
                          ms=7, label="expanded at this step"))
    fig.legend(handles=handles, loc="lower center", ncol=4, bbox_to_anchor=(0.5, 0.0))
    return fig
