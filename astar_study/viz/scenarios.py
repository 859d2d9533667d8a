"""The Moving AI benchmark's figure: expansions, time and suboptimality by bucket, per map.
The numbers come from :func:`astar_study.study.scenarios.run_benchmark`.

References
----------
N. Sturtevant, "Benchmarks for Grid-Based Pathfinding", IEEE TCIAIG 4(2):144-148, 2012.
"""

from __future__ import annotations

__all__ = ["plot_by_bucket"]


def plot_by_bucket(runs, maps=None):
    """One row per map, three panels: median expanded (log), median time in ms (log) and
    mean suboptimality in %, against the bucket, one line per algorithm.

    Parameters
    ----------
    runs : DataFrame
        From :func:`astar_study.study.scenarios.run_benchmark` (columns ``map``,
        ``algorithm``, ``bucket``, ``expanded``, ``time_s``, ``suboptimality``).
    maps : sequence of str, optional
        Values of ``runs.map`` (file names such as ``"arena.map"``) to draw, in order;
        default all, in order of appearance.

    Returns
    -------
    matplotlib Figure
    """
    import matplotlib.pyplot as plt

    maps = list(runs["map"].unique()) if maps is None else list(maps)
    fig, axes = plt.subplots(len(maps), 3, figsize=(15, 3.2 * len(maps)), squeeze=False)
    for row, name in zip(axes, maps):
        sub = runs[runs["map"] == name]
        for alg, grp in sub.groupby("algorithm", sort=False):
            b = grp.groupby("bucket")
            row[0].plot(b["expanded"].median().index, b["expanded"].median(), marker=".",
                        label=alg)
            row[1].plot(b["time_s"].median().index, 1e3 * b["time_s"].median(), marker=".",
                        label=alg)
            row[2].plot(b["suboptimality"].mean().index, 100 * b["suboptimality"].mean(),
                        marker=".", label=alg)
        row[0].set_yscale("log")
        row[1].set_yscale("log")
        row[0].set_ylabel(f"{name}\nmedian expanded")
        row[1].set_ylabel("median time (ms)")
        row[2].set_ylabel("mean suboptimality (%)")
        for ax in row:
            ax.set_xlabel("bucket")
            ax.grid(alpha=0.3)
    axes[0, 0].legend(fontsize=8)
    fig.suptitle("Moving AI scenarios under MOVINGAI conventions (JPS: jump points expanded)")
    fig.tight_layout()
    return fig
