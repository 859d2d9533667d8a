"""The Moving AI benchmark's figure: expansions, time and suboptimality against the bucket,
per map. The numbers come from :func:`astar_study.study.scenarios.run_benchmark`.

A Moving AI scenario's *bucket* is its optimal path length divided by 4, rounded down
(bucket 10 holds the scenarios of optimal length 40 to 44); the benchmark's files hold 10
scenarios per bucket.

References
----------
N. Sturtevant, "Benchmarks for Grid-Based Pathfinding", IEEE TCIAIG 4(2):144-148, 2012.
"""

from __future__ import annotations

import numpy as np

from ..errors import AstarStudyError
from .style import (
    PAGE_WIDTH,
    algorithm_color,
    algorithm_label,
    algorithm_marker,
    algorithm_rank,
    styled,
)
from .sweeps import log_axis

__all__ = ["BUCKET_LABEL", "MAP_KINDS", "plot_by_bucket"]

#: The x label of the figure: what a bucket is.
BUCKET_LABEL = "bucket (optimal path length ÷ 4, rounded down)"

#: What kind of map each of the shipped maps is (data/movingai/SOURCE.md), by name prefix.
MAP_KINDS = {
    "arena": "game map",
    "8room": "rooms",
    "Berlin": "city streets",
    "maze": "maze",
    "random": "random, 20 %",
}

#: The panel rows: (column of the runs, how it is averaged, y label, scale, log axis).
_ROWS = (
    ("expanded", "median", "expanded cells\n(median)", 1.0, True),
    ("time_s", "median", "time per search\n(ms, median)", 1e3, True),
    ("suboptimality", "mean", "path cost / optimum − 1\n(%, mean)", 100.0, False),
)


def _kind(name: str) -> str:
    stem = name.removesuffix(".map")
    kind = next((v for k, v in MAP_KINDS.items() if stem.startswith(k)), None)
    return f"{stem}\n{kind}" if kind else stem


def _groups(buckets: np.ndarray, most: int) -> list:
    """The map's buckets in at most ``most`` runs of neighbours (equal numbers of
    buckets)."""
    unique = np.unique(buckets)
    if len(unique) <= most:
        return [np.array([b]) for b in unique]
    return [chunk for chunk in np.array_split(unique, most) if len(chunk)]


@styled
def plot_by_bucket(runs, maps=None, most_points: int = 10):
    """Per map (columns): median expanded cells, median time and mean suboptimality (rows)
    against the bucket, one line per algorithm, one legend in words.

    A map's buckets are pooled into at most ``most_points`` groups of neighbouring buckets
    (the notebook runs one scenario per bucket on the large maps), each drawn at its
    scenarios' mean bucket; the titles give the scenarios per point. Theta*'s paths are
    any-angle, so they can be shorter than the 8-connected optimum of the scenario files:
    its suboptimality is below 0.

    Parameters
    ----------
    runs : DataFrame
        From :func:`astar_study.study.scenarios.run_benchmark` (columns ``map``,
        ``algorithm``, ``bucket``, ``scenario``, ``expanded``, ``time_s``,
        ``suboptimality``).
    maps : sequence of str, optional
        Values of ``runs.map`` (file names such as ``"arena.map"``) to draw, in order;
        default all, in order of appearance.
    most_points : int
        Points per line at most.

    Returns
    -------
    matplotlib Figure
        ``3 * len(maps)`` axes, row by row (expanded, time, suboptimality).
    """
    import matplotlib.pyplot as plt
    from matplotlib.lines import Line2D

    maps = list(runs["map"].unique()) if maps is None else list(maps)
    unknown = [m for m in maps if m not in set(runs["map"])]
    if unknown:
        raise AstarStudyError(f"maps {unknown} are not in the runs; have "
                              f"{sorted(runs['map'].unique())}")
    algorithms = sorted(runs["algorithm"].unique(), key=algorithm_rank)
    width = PAGE_WIDTH if len(maps) > 2 else 2.6 * len(maps) + 0.6
    height = 6.2
    fig, axes = plt.subplots(len(_ROWS), len(maps), figsize=(width, height), squeeze=False,
                             sharex="col")
    for j, name in enumerate(maps):
        sub = runs[runs["map"] == name]
        groups = _groups(sub["bucket"].to_numpy(), most_points)
        first = sub[sub["algorithm"] == algorithms[0]]
        sizes = [int(first["bucket"].isin(g).sum()) for g in groups]
        for alg in algorithms:
            grp = sub[sub["algorithm"] == alg]
            parts = [grp[grp["bucket"].isin(g)] for g in groups]
            xs = np.array([p["bucket"].mean() for p in parts])
            for i, (column, how, _, scale, _) in enumerate(_ROWS):
                ys = np.array([getattr(p[column], how)() for p in parts]) * scale
                axes[i, j].plot(xs, ys, marker=algorithm_marker(alg), ms=2.5,
                                color=algorithm_color(alg), lw=0.9, label=algorithm_label(alg))
        per = (f"{min(sizes)}" if min(sizes) == max(sizes) else f"{min(sizes)}-{max(sizes)}")
        axes[0, j].set_title(f"{_kind(name)}\n{len(first)} scenarios,\n{per} per point")
        for i, (_, _, label, _, log) in enumerate(_ROWS):
            ax = axes[i, j]
            if log:
                log_axis(ax)
            else:
                ax.axhline(0.0, color="black", lw=0.6)
            ax.grid(alpha=0.4)
            if j == 0:
                ax.set_ylabel(label)
    fig.supxlabel(BUCKET_LABEL, fontsize=8, y=0.01)
    fig.tight_layout(rect=(0, 0.02, 1, 1 - 0.75 / height), h_pad=0.5, w_pad=0.4)
    fig.suptitle("Moving AI benchmark under the Moving AI conventions (JPS counts the jump "
                 "points it expands)\nTheta*'s any-angle paths are shorter than the grid "
                 "optimum of the scenario files: its suboptimality is below 0", y=0.997)
    handles = [Line2D([], [], color=algorithm_color(a), marker=algorithm_marker(a), ms=3,
                      lw=0.9, label=algorithm_label(a)) for a in algorithms]
    fig.legend(handles=handles, loc="upper center", ncol=min(len(handles), 6),
               bbox_to_anchor=(0.5, 1 - 0.36 / height))
    return fig
