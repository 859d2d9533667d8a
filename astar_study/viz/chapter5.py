"""The Chapter 5 figure: the thesis's "traversed" counts beside ours, per test.

References
----------
Thesis, Chapter 5 (seven tests).
"""

from __future__ import annotations

import numpy as np

from ..lazy import pd
from ..study import paper
from ..study.chapter5 import ALGORITHMS
from ..study.experiment import summarize
from .style import (
    PAGE_WIDTH,
    algorithm_color,
    algorithm_label,
    algorithm_rank,
    conventions_label,
    styled,
)
from .sweeps import log_axis

__all__ = ["plot_traversed"]

#: Where, within a test's slot of width 1, each algorithm's group of three markers sits,
#: the Dijkstra marker after them; the marks of a group are this far apart.
_GROUPS = (-0.29, -0.05, 0.19)
_DIJKSTRA = 0.37
_STEP = 0.065
_HALF = 0.45  # the free-cells line spans the slot, within +-_HALF


@styled
def plot_traversed(df: pd.DataFrame, ax=None):
    """Per test: the thesis's traversed count beside our expanded and generated cells
    (mean, its 95 % confidence interval and the 5th-95th percentile of the maps), with
    Dijkstra's expansions and the number of free cells for scale; log scale.

    Parameters
    ----------
    df : DataFrame
        :func:`astar_study.study.chapter5.run` output (columns ``test``, ``algorithm``,
        ``expanded``, ``generated``, ``free_cells``; Dijkstra rows optional).
    ax : matplotlib Axes, optional

    Returns
    -------
    matplotlib.figure.Figure
        Its legend names the algorithms by colour and the quantities by marker.
    """
    import matplotlib.pyplot as plt
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    thesis = paper.chapter5_wide().set_index(["test", "package_algorithm"])["traversed"]
    summ = summarize(df, by=("test", "algorithm"), metrics=("expanded", "generated",
                                                            "free_cells"))
    summ = summ.set_index(["test", "algorithm", "metric"])
    spread = df.groupby(["test", "algorithm"])[["expanded", "generated"]].quantile(
        [0.05, 0.95])
    tests = sorted(df["test"].unique())
    xs = np.arange(len(tests), dtype=float)
    if ax is None:
        fig, ax = plt.subplots(figsize=(PAGE_WIDTH, 3.3))
    else:
        fig = ax.figure
    algorithms = sorted(ALGORITHMS, key=algorithm_rank)
    for offset, alg in zip(_GROUPS, algorithms):
        colour = algorithm_color(alg)
        ax.scatter(xs + offset - _STEP, [thesis.loc[(t, alg)] for t in tests], marker="s",
                   s=16, color=colour, edgecolor="black", lw=0.5, zorder=4)
        for k, (kind, marker) in enumerate((("expanded", "o"), ("generated", "^"))):
            x = xs + offset + k * _STEP
            mean = np.array([summ.loc[(t, alg, kind), "mean"] for t in tests])
            lo = np.array([summ.loc[(t, alg, kind), "ci_low"] for t in tests])
            hi = np.array([summ.loc[(t, alg, kind), "ci_high"] for t in tests])
            p05 = np.array([spread.loc[(t, alg, 0.05), kind] for t in tests])
            p95 = np.array([spread.loc[(t, alg, 0.95), kind] for t in tests])
            ax.vlines(x, p05, p95, color=colour, lw=0.6, zorder=2)
            ax.vlines(x, lo, hi, color=colour, lw=2.2, zorder=3)
            # hollow, so that a confidence interval narrower than the marker shows inside it
            ax.scatter(x, mean, marker=marker, s=14, facecolor="none", edgecolor=colour,
                       lw=0.9, zorder=4)
    handles = [Patch(color=algorithm_color(a), label=algorithm_label(a)) for a in algorithms]
    handles += [
        Line2D([], [], marker="s", color="#888888", mec="black", mew=0.5, linestyle="none",
               ms=4, label="thesis: traversed (one map)"),
        Line2D([], [], marker="o", mfc="none", mec="black", linestyle="none", ms=4,
               label="ours: expanded (mean)"),
        Line2D([], [], marker="^", mfc="none", mec="black", linestyle="none", ms=4,
               label="ours: generated (mean)"),
        Line2D([], [], color="black", lw=2.2, label="95 % CI of our mean"),
        Line2D([], [], color="black", lw=0.6, label="5th-95th percentile of our maps"),
    ]
    if "dijkstra" in set(df["algorithm"]):
        y = [summ.loc[(t, "dijkstra", "expanded"), "mean"] for t in tests]
        ax.scatter(xs + _DIJKSTRA, y, marker="x", s=16, color="black", lw=0.9, zorder=4)
        handles.append(Line2D([], [], marker="x", color="black", linestyle="none", ms=4,
                              label="ours: Dijkstra expanded (mean)"))
    y = np.array([summ.loc[(t, ALGORITHMS[0], "free_cells"), "mean"] for t in tests])
    ax.hlines(y, xs - _HALF, xs + _HALF, color="#999999", lw=1.6, zorder=1)
    handles.append(Line2D([], [], color="#999999", lw=1.6, label="free cells of the map"))
    for x in xs[1:] - 0.5:
        ax.axvline(x, color="#dddddd", lw=0.5, zorder=0)
    log_axis(ax)
    ax.set_xlim(-0.5, len(tests) - 0.5)
    ax.set_xticks(xs, [f"Test {t}" for t in tests])
    ax.tick_params(axis="x", length=0)
    ax.set_ylabel("cells (log scale)")
    n = int(df.groupby("test")["instance"].nunique().min())
    conv = conventions_label(df["conventions"].iloc[0]) if "conventions" in df else "THESIS"
    ax.set_title("Chapter 5's 'traversed' cells: the thesis's (one map per test) against "
                 f"ours ({n} seeded maps per test, {conv} conventions)")
    ax.grid(axis="y", which="major", alpha=0.4)
    ax.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, -0.1), ncol=4)
    fig.tight_layout()
    return fig
