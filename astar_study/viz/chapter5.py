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


def plot_traversed(df: pd.DataFrame, ax=None):
    """Per test: the thesis's traversed counts beside our expanded and generated means
    (95 % CI bars), with Dijkstra's expansions and the number of free cells for scale;
    log scale. Returns the figure."""
    import matplotlib.pyplot as plt

    thesis = paper.chapter5_wide().set_index(["test", "package_algorithm"])["traversed"]
    summ = summarize(df, by=("test", "algorithm"), metrics=("expanded", "generated",
                                                            "free_cells"))
    summ = summ.set_index(["test", "algorithm", "metric"])
    tests = sorted(df["test"].unique())
    if ax is None:
        fig, ax = plt.subplots(figsize=(12, 4.5))
    else:
        fig = ax.figure
    colors = {"improved_astar": "tab:blue", "modified_astar": "tab:orange", "astar": "tab:green"}
    width = 0.09
    for k, alg in enumerate(ALGORITHMS):
        for j, (kind, marker) in enumerate((("thesis", "s"), ("expanded", "o"),
                                            ("generated", "^"))):
            x = np.arange(len(tests)) + (k * 3 + j - 4) * width
            if kind == "thesis":
                y = [thesis.loc[(t, alg)] for t in tests]
                ax.scatter(x, y, marker=marker, color=colors[alg], edgecolor="k", zorder=3,
                           label=f"{alg}: thesis 'traversed'")
            else:
                rows = [summ.loc[(t, alg, kind)] for t in tests]
                y = np.array([r["mean"] for r in rows])
                err = np.array([[r["mean"] - r.ci_low, r.ci_high - r["mean"]] for r in rows]).T
                ax.errorbar(x, y, yerr=err, fmt=marker, color=colors[alg], mfc="white",
                            label=f"{alg}: ours, {kind}")
    if "dijkstra" in set(df["algorithm"]):
        y = [summ.loc[(t, "dijkstra", "expanded")]["mean"] for t in tests]
        ax.scatter(np.arange(len(tests)) + 5 * width, y, marker="x", color="k",
                   label="dijkstra: ours, expanded")
    y = [summ.loc[(t, ALGORITHMS[0], "free_cells")]["mean"] for t in tests]
    ax.scatter(np.arange(len(tests)) + 5 * width, y, marker="_", s=300, color="grey",
               label="free cells of the map")
    ax.set_yscale("log")
    ax.set_xticks(np.arange(len(tests)), [f"Test {t}" for t in tests])
    ax.set_ylabel("cells")
    ax.set_title("Chapter 5 'traversed' cells: thesis (one map) vs ours (mean, 95% CI "
                 "over seeded maps), THESIS conventions")
    ax.legend(fontsize=7, ncol=4, loc="upper center", bbox_to_anchor=(0.5, -0.1))
    ax.grid(axis="y", alpha=0.3)
    return fig
