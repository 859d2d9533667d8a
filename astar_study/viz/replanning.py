"""Figures of notebook 09: one navigation run animated, and expansions against the sensor
radius per planner. The numbers come from :func:`astar_study.navigate` and
:mod:`astar_study.study.replanning`."""

from __future__ import annotations

import textwrap

import numpy as np

from ..errors import AstarStudyError
from ..search import as_grid
from .grid import COLORS
from .style import PAGE_WIDTH, algorithm_color, algorithm_label, algorithm_marker, styled
from .sweeps import figure_legend, log_axis

__all__ = ["animate_navigation", "known_at", "plot_radius"]

# Cell classes of a frame: free, obstacle the robot knows of, obstacle it has not sensed.
_FREE, _KNOWN, _UNSEEN = 0, 1, 2


def known_at(result, true_grid, moves: int, initial=None) -> np.ndarray:
    """The robot's known map after ``moves`` moves of a run made with ``record=True``:
    the true map where a cell had been sensed by then, the initial ``known`` (default
    all free) elsewhere."""
    if result.sensed_at is None:
        raise AstarStudyError("known_at needs a run made with navigate(..., record=True)")
    true = as_grid(true_grid)
    start = np.zeros(true.shape, bool) if initial is None else as_grid(initial)
    seen = (result.sensed_at >= 0) & (result.sensed_at <= moves)
    return np.where(seen, true, start)


def _plan_at(result, moves: int) -> np.ndarray:
    """The rest of the plan the robot follows after ``moves`` moves: the last plan made
    by then, from the cell it stands on (it followed that plan since)."""
    made, path = result.plans[0]
    for m, p in result.plans:
        if m > moves:
            break
        made, path = m, p
    return path[moves - made:] if len(path) else path


@styled
def animate_navigation(true_grid, result, max_frames: int = 60, interval: int = 120,
                       figsize=(3.6, 3.8), dpi: int = 80, title: str | None = None):
    """An animation of one :func:`astar_study.navigate` run made with ``record=True``.

    Each frame shows, after some number of moves: the obstacles the robot knows of
    (dark), those it has not sensed yet (light grey), its trajectory so far, the rest of
    its current plan (dashed) and its sensor's square. With more moves than
    ``max_frames`` frames skip moves evenly; the first and last moves are always shown.

    Parameters
    ----------
    true_grid : array_like
        The run's true map.
    result : NavigationResult
        With ``plans`` and ``sensed_at`` (``record=True``).
    max_frames, interval : int
        At most this many frames, ``interval`` ms apart.
    figsize, dpi
        Small by default: the GIF of notebook 09 stays well under 2 MB.
    title : str, optional
        Default: the planner in words.

    Returns
    -------
    matplotlib.animation.FuncAnimation
        ``anim.n_frames`` frames; the figure is not registered with pyplot. Save it with
        :func:`astar_study.study.outputs.save_animation`.
    """
    from matplotlib.animation import FuncAnimation
    from matplotlib.colors import ListedColormap
    from matplotlib.figure import Figure

    if result.plans is None:
        raise AstarStudyError("animate_navigation needs a run made with "
                              "navigate(..., record=True)")
    true = as_grid(true_grid)
    rows, cols = true.shape
    moves = result.moves
    n_frames = max(1, min(int(max_frames), moves + 1))
    shown = np.unique(np.linspace(0, moves, n_frames).round().astype(int))
    traj = result.trajectory
    radius = result.sensor_radius
    fig = Figure(figsize=figsize, dpi=dpi)
    ax = fig.add_subplot()
    cmap = ListedColormap([COLORS["free"], COLORS["obstacle"], "#d9d9d9"])
    image = ax.imshow(np.zeros(true.shape, np.int8), cmap=cmap, vmin=0, vmax=2,
                      interpolation="nearest")
    goal = traj[-1] if result.reached else None
    (done,) = ax.plot([], [], color=COLORS["path"], lw=1.6, zorder=3)
    (plan,) = ax.plot([], [], color=COLORS["expanded"], lw=1.0, ls="--", zorder=2)
    (robot,) = ax.plot([], [], marker="o", ms=5, color=COLORS["start"], ls="none", zorder=5)
    (sensor,) = ax.plot([], [], color=COLORS["start"], lw=0.8, zorder=4)
    ax.plot([traj[0, 1]], [traj[0, 0]], marker="s", ms=4, color=COLORS["start"], ls="none")
    if goal is not None:
        ax.plot([goal[1]], [goal[0]], marker="*", ms=8, color=COLORS["goal"], ls="none")
    ax.set_xticks([])
    ax.set_yticks([])
    name = title or algorithm_label(result.planner)
    text = ax.set_title("")
    fig.tight_layout()

    def update(i):
        m = int(shown[i])
        known = known_at(result, true, m)
        codes = np.where(known, _KNOWN, np.where(true, _UNSEEN, _FREE)).astype(np.int8)
        image.set_data(codes)
        done.set_data(traj[: m + 1, 1], traj[: m + 1, 0])
        rest = _plan_at(result, m)
        plan.set_data(rest[:, 1], rest[:, 0]) if len(rest) else plan.set_data([], [])
        r, c = traj[m]
        robot.set_data([c], [r])
        lo_r, hi_r = max(r - radius, 0) - 0.5, min(r + radius, rows - 1) + 0.5
        lo_c, hi_c = max(c - radius, 0) - 0.5, min(c + radius, cols - 1) + 0.5
        sensor.set_data([lo_c, hi_c, hi_c, lo_c, lo_c], [lo_r, lo_r, hi_r, hi_r, lo_r])
        text.set_text(f"{name}: move {m}/{moves}")
        return image, done, plan, robot, sensor, text

    anim = FuncAnimation(fig, update, frames=len(shown), interval=interval, blit=False,
                         repeat=True)
    anim.n_frames = len(shown)
    return anim


@styled
def plot_radius(summary, metric: str = "median_expanded", panels=("map", "density"),
                ylabel: str | None = None, log: bool = True, ncol: int | None = None,
                title: str | None = None):
    """``metric`` of :func:`~astar_study.study.replanning.summarize_navigation` against
    the sensor radius, one line per planner, one panel per value of the ``panels``
    columns (a density is named in per cent; the median where a panel has several rows
    per planner and radius), ``ncol`` panels a row (default up to 4).

    ``title`` is the figure's; when the summary has its ``runs`` column, the number of
    runs behind each point is said under it ("median over 8 runs per point").

    Returns
    -------
    matplotlib Figure
    """
    import matplotlib.pyplot as plt

    table = summary.reset_index()
    panels = [panels] if isinstance(panels, str) else list(panels)
    for col in ("radius", "planner", metric, *panels):
        if col not in table.columns:
            raise AstarStudyError(f"plot_radius: the summary has no column {col!r}")
    table["_panel"] = [", ".join(f"{v:.0%}" if col == "density" else str(v)
                                 for col, v in zip(panels, vals))
                       for vals in table[panels].itertuples(index=False)]
    panels = "_panel"
    keys = list(dict.fromkeys(table[panels]))
    n = len(keys)
    ncol = min(n, 4) if ncol is None else max(1, min(n, int(ncol)))
    nrow = -(-n // ncol)
    fig, axes = plt.subplots(nrow, ncol, figsize=(PAGE_WIDTH, 1.9 * nrow + 0.5),
                             squeeze=False)
    for ax, key in zip(axes.ravel(), keys):
        part = table[table[panels] == key]
        for planner, rows in part.groupby("planner", sort=False):
            rows = rows.groupby("radius")[metric].median()
            ax.plot(rows.index, rows.to_numpy(), color=algorithm_color(planner),
                    marker=algorithm_marker(planner), label=algorithm_label(planner))
        ax.set_title(str(key))
        ax.set_xlabel("sensor radius (cells)")
        ax.set_xticks(sorted(set(part.radius)))
        if log:
            log_axis(ax)
    for ax in axes.ravel()[n:]:
        ax.set_visible(False)
    label = ylabel or metric.replace("_", " ")
    # a label longer than one row of panels is tall goes on two lines
    axes[0, 0].set_ylabel(textwrap.fill(label, 24) if nrow == 1 else label)
    lines = [title] if title else []
    if "runs" in table.columns:
        lo, hi = int(table["runs"].min()), int(table["runs"].max())
        runs = f"{lo}" if lo == hi else f"{lo}-{hi}"
        lines.append(f"(median over {runs} runs per point)")
    top = 1 - (0.3 + 0.17 * len(lines)) / fig.get_figheight()
    fig.tight_layout(rect=(0, 0, 1, top))
    if lines:
        fig.suptitle("\n".join(lines), y=0.995)
    figure_legend(fig, axes, y=top + 0.22 / fig.get_figheight())
    return fig
