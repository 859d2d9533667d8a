"""Searching and drawing in one call: one traced search drawn, the interactive explorer's
view of a seeded random map, and the animation of a search's expansion order.

These are the only drawings that run a search themselves (through
:func:`astar_study.search`). :func:`animate_search` builds its figure outside pyplot, so a
notebook shows only the animation's HTML.
"""

from __future__ import annotations

import numpy as np

from ..errors import AstarStudyError
from ..maps.grids import random_grid
from ..search import WEIGHTED, as_grid, search
from .grid import COLORS, _steps_of, cell_sets, plot_grid
from .style import algorithm_label, conventions_label, styled

__all__ = ["draw_search", "explore", "animate_search"]


@styled
def draw_search(grid, start, goal, algorithm: str = "astar", conventions="thesis", ax=None,
                one_based_ticks: bool = True, legend: bool = True, **options):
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
    conv = conventions_label(conventions) if isinstance(conventions, str) else "custom"
    title = (f"{algorithm_label(algorithm)}, {conv} conventions: {status}\n"
             f"{res.expanded} expanded, {res.generated} generated, {res.pushes} pushes, "
             f"{res.reopened} re-opened")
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


@styled
def animate_search(grid, start, goal, algorithm: str = "astar", conventions="thesis",
                   interval: int = 50, max_frames: int = 300, one_based_ticks: bool = True,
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
    title = ax.set_title("")
    fig.tight_layout()
    obstacles = arr.reshape(-1)
    name = algorithm_label(algorithm)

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
        title.set_text(f"{name}: expansion {k}/{n_exp}{status}")
        return image, path_line, ring, title

    anim = FuncAnimation(fig, update, frames=n_frames, interval=interval, blit=False,
                         repeat=False)
    anim.result = res
    anim.n_frames = n_frames
    return anim
