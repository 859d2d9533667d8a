"""Drawings for Figures 4.6 and 4.7: the reconstructed map, the three searches as text,
the count distribution over seeded maps. The numbers come from
:mod:`astar_study.study.figures46`.

References
----------
Thesis §4.4 (Fig 4.6 and 4.7).
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from . import cell_sets, plot_count_distribution, plot_grid, render_text

__all__ = ["plot_reconstructed", "side_by_side_text", "plot_seeded_distribution"]


def plot_reconstructed(fig46: Mapping, ax=None):
    """The reconstructed map (``paper.fig46_map()``) with 1-based ticks, the guessed
    obstacles crossed in white. Returns the axes."""
    grid = fig46["grid"]
    guessed = grid & ~fig46["legible"]
    ax = plot_grid(grid, fig46["start"], fig46["goal"], ax=ax, one_based_ticks=True,
                   title="reconstructed Fig 4.6 map (x: guessed obstacle)")
    gr, gc = np.nonzero(guessed)
    ax.plot(gc, gr, "x", color="white", ms=7, mew=2)
    return ax


def side_by_side_text(grid, start, goal, results: Mapping) -> str:
    """The searches of ``results`` (``{label: SearchResult}`` traced) in the thesis's
    text format, side by side under their labels: ``*`` marks expanded cells (which
    include the path), S, G and ``#`` as in Fig 4.6."""
    texts = {a: render_text(grid, start, goal, path=r.path,
                            traversed=cell_sets(r, grid)["expanded"]).splitlines()
             for a, r in results.items()}
    lines = ["   ".join(f"{a:<20}" for a in texts)]
    lines += ["   ".join(row) for row in zip(*texts.values())]
    return "\n".join(lines)


def plot_seeded_distribution(runs, metrics, algorithms, thesis_counts: Mapping,
                             density: float, by: str = "conventions"):
    """:func:`astar_study.viz.plot_count_distribution` of the seeded maps like the
    figure's, titled with their number, size and density. Returns the figure."""
    fig = plot_count_distribution(runs, list(metrics), list(algorithms),
                                  thesis_counts=thesis_counts, by=by)
    fig.suptitle(f"{runs.instance.nunique()} seeded 20 x 20 maps, density {density:.0%}, "
                 "start (1,8), goal (20,20); dashed: the thesis's count", y=1.02)
    return fig
