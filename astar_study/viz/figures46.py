"""Drawings for Figures 4.6 and 4.7: the thesis's printed pattern beside our searches on the
reconstructed map, the reconstructed map alone, the three searches as text, the count
distribution over seeded maps. The numbers come from :mod:`astar_study.study.figures46`.

References
----------
Thesis §4.4 (Fig 4.6 and 4.7).
"""

from __future__ import annotations

import textwrap
from collections.abc import Mapping

import numpy as np

from ..errors import AstarStudyError
from ..search import as_grid
from ..study.figures46 import ocr_cells
from .counts import plot_count_distribution
from .grid import COLORS, _legend_handles, cell_sets, grid_frame, plot_grid, render_text
from .style import PAGE_WIDTH, algorithm_label, conventions_label, styled

__all__ = [
    "OCR_COLORS",
    "plot_reconstructed",
    "plot_thesis_beside_ours",
    "side_by_side_text",
    "plot_seeded_distribution",
]

#: Fill of each class of the OCR's glyphs (:data:`astar_study.study.figures46.OCR_CLASSES`;
#: S and G are free cells with their markers on top).
OCR_COLORS = {
    "traversed": "#F5C98B",
    "free": COLORS["free"],
    "obstacle": COLORS["obstacle"],
    "start": COLORS["free"],
    "goal": COLORS["free"],
    "unreadable": "#d9d9d9",
    "lost": "#d9d9d9",
}


def _mark_guessed(ax, fig46: Mapping) -> None:
    """White crosses on the guessed obstacles (one line, marker ``"x"``)."""
    gr, gc = np.nonzero(fig46["grid"] & ~fig46["legible"])
    ax.plot(gc, gr, "x", color="white", ms=5, mew=1.5, linestyle="none", zorder=4)


@styled
def plot_reconstructed(fig46: Mapping, ax=None):
    """The reconstructed map (``paper.fig46_map()``) with 1-based ticks, the guessed
    obstacles crossed in white. Returns the axes."""
    ax = plot_grid(fig46["grid"], fig46["start"], fig46["goal"], ax=ax, one_based_ticks=True,
                   title="Reconstructed map of Fig 4.6 (x: guessed obstacle)")
    _mark_guessed(ax, fig46)
    return ax


def _draw_ocr(ax, cells, shape) -> None:
    """The OCR's glyphs as slices of their bands, the bands' edges drawn."""
    from matplotlib.collections import PatchCollection
    from matplotlib.patches import Rectangle

    rows, cols = shape
    patches, faces, hatched = [], [], []
    for r in cells.itertuples():
        rect = Rectangle((r.col - 1.5, r.top - 0.5), 1.0, r.bottom - r.top)
        (hatched if r.cls in ("lost", "unreadable") else patches).append(rect)
        if r.cls not in ("lost", "unreadable"):
            faces.append(OCR_COLORS[r.cls])
    ax.add_collection(PatchCollection(patches, facecolor=faces, edgecolor="none", zorder=1))
    ax.add_collection(PatchCollection(hatched, facecolor=OCR_COLORS["lost"], hatch="////",
                                      edgecolor="#9a9a9a", lw=0, zorder=1))
    grid_frame(ax, rows, cols, one_based_ticks=True)
    edges = sorted(set(cells["first_row"]) - {1})  # a band starts below each edge
    ax.hlines(np.array(edges, float) - 1.5, -0.5, cols - 0.5, color="#555555", lw=0.7,
              zorder=2)
    marker = min(9.0, max(3.0, 110.0 / max(rows, cols)))
    for cls, m, size in (("start", "s", marker), ("goal", "*", marker * 1.3)):
        sel = cells[cells["cls"] == cls]
        ax.plot(sel["col"] - 1, (sel["top"] + sel["bottom"]) / 2 - 0.5, marker=m,
                color=COLORS[cls], ms=size, linestyle="none", zorder=4)


def _same_search(a, b, shape) -> bool:
    sa, sb = cell_sets(a, shape), cell_sets(b, shape)
    return (a.found == b.found and np.array_equal(a.path, b.path)
            and all(np.array_equal(sa[k], sb[k]) for k in ("expanded", "generated")))


def _groups(results: Mapping, shape) -> list:
    """Labels of ``results`` grouped by identical searches (same cells, same path)."""
    groups: list = []
    for label, res in results.items():
        for g in groups:
            if _same_search(results[g[0]], res, shape):
                g.append(label)
                break
        else:
            groups.append([label])
    return groups


def _names(labels) -> str:
    # no line break inside a name: "improved A* (thesis §4.1)" stays whole
    words = [algorithm_label(k).replace(" ", "\u00a0") for k in labels]
    return words[0] if len(words) == 1 else ", ".join(words[:-1]) + " and " + words[-1]


def _wrap(lines, side: float) -> str:
    """Lines wrapped to a panel ``side`` inches wide (about 19 characters an inch at the
    style's 8 pt titles)."""
    width = max(20, int(side * 19))
    return "\n".join(w for line in lines for w in textwrap.wrap(line, width))


def _ours_title(labels, res, thesis_counts: Mapping, conventions, side: float) -> str:
    same = ": one and the same search" if len(labels) > 1 else ""
    lines = [f"Ours, {conventions_label(conventions)} conventions, reconstructed map:",
             _names(labels) + same]
    status = f"{res.moves} moves" if res.found else "no path"
    lines.append(f"{status}, {res.expanded} expanded, {res.generated} generated")
    printed = [f"{thesis_counts[k]:g}" for k in labels if k in thesis_counts]
    if printed:
        lines.append("thesis: " + " / ".join(printed) + " traversed")
    return _wrap(lines, side)


@styled
def plot_thesis_beside_ours(fig46: Mapping, results: Mapping, thesis_counts: Mapping,
                            conventions="thesis", ocr=None):
    """The thesis's Fig 4.6 as far as its OCR shows it, beside our searches on the
    reconstructed map.

    Left: the OCR's table of the printed figure (:func:`~astar_study.study.figures46.
    ocr_pattern`), each OCR cell drawn over the band of grid rows it covers, its glyphs
    stacked top to bottom (traversed ``*`` pale orange, obstacle ``#`` dark, dots white,
    cells the OCR lost or garbled hatched grey); thick lines are the bands' edges. Right:
    one panel per distinct search of ``results`` (algorithms whose searches are the same,
    cell for cell, share a panel), on the reconstructed map with the guessed obstacle
    crossed.

    Parameters
    ----------
    fig46 : dict
        :func:`astar_study.paper.fig46_map`.
    results : dict of str -> SearchResult
        Traced searches on that map, keyed by algorithm label.
    thesis_counts : dict of str -> number
        The thesis's traversed count per label (Test 1 = the figures).
    conventions : str
        The conventions ``results`` ran under (named in the titles).
    ocr : DataFrame, optional
        :func:`~astar_study.study.figures46.ocr_cells` (default: read it).

    Returns
    -------
    matplotlib.figure.Figure
        ``fig.axes[0]`` the thesis's pattern, then one axes per distinct search.
    """
    import matplotlib.pyplot as plt
    from matplotlib.legend_handler import HandlerTuple
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    if not results:
        raise AstarStudyError("results is empty; pass {label: SearchResult}")
    grid = as_grid(fig46["grid"])
    cells = ocr_cells() if ocr is None else ocr
    groups = _groups(results, grid.shape)
    n = 1 + len(groups)
    side = min(3.1, (PAGE_WIDTH - 0.3) / n)
    fig, axes = plt.subplots(1, n, figsize=(side * n + 0.3, side + 1.55), squeeze=False)
    axes = axes[0]
    _draw_ocr(axes[0], cells, grid.shape)
    improved = thesis_counts.get("improved_astar")
    axes[0].set_title(_wrap([
        "Thesis, Fig 4.6: improved A* (§4.1), as its OCR shows it",
        (f"{improved:g} traversed printed; " if improved is not None else "")
        + "Fig 4.7 (modified A*, 131): only its count survives the OCR"], side))
    for ax, labels in zip(axes[1:], groups):
        res = results[labels[0]]
        sets = cell_sets(res, grid.shape)
        plot_grid(grid, fig46["start"], fig46["goal"], path=res.path,
                  expanded=sets["expanded"], generated=sets["generated"], ax=ax,
                  title=_ours_title(labels, res, thesis_counts, conventions, side))
        _mark_guessed(ax, fig46)
    ours = _legend_handles(endpoints=True)
    guessed = (Patch(facecolor=COLORS["obstacle"]),
               Line2D([], [], marker="x", color="white", mew=1.3, linestyle="none", ms=5))
    handles = [Patch(facecolor=OCR_COLORS["traversed"]),
               Patch(facecolor="white", edgecolor="#999999", lw=0.5),
               Patch(facecolor=OCR_COLORS["lost"], hatch="////", edgecolor="#9a9a9a", lw=0),
               Line2D([], [], color="#555555", lw=0.9),
               ours[0], guessed, *ours[1:]]
    labels = ["thesis: traversed (*)", "thesis: free, untraversed (.)",
              "thesis: lost or garbled in the OCR", "thesis: edge of an OCR row",
              "obstacle (#); ours: read from the OCR", "ours: obstacle guessed",
              *(h.get_label() for h in ours[1:])]
    height = fig.get_figheight()
    fig.tight_layout(rect=(0, 1.08 / height, 1, 1 - 0.32 / height), w_pad=1.0)
    fig.suptitle("Fig 4.6 of the thesis beside our searches on the reconstructed 20 × 20 "
                 "map (start (1,8), goal (20,20), 1-based)", y=0.995)
    fig.legend(handles, labels, loc="lower center", ncol=3,
               bbox_to_anchor=(0.5, 0.33 / height),
               handler_map={tuple: HandlerTuple(ndivide=1)})
    fig.text(0.5, 0.0, "The OCR's 10 rows cover the 20 grid rows (taken as rows 1-3, 4-5, "
             "..., 18-19, 20; each band possibly a row off), the glyphs of a cell stacked "
             "top to bottom.\nThe reconstructed map's obstacles are read from it (each "
             "row ±1); one is guessed to reach the 3 % density of Chapter 5 Test 1.",
             ha="center", va="bottom", fontsize=6.5)
    return fig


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


@styled
def plot_seeded_distribution(runs, metrics, algorithms, thesis_counts: Mapping,
                             density: float, by: str = "conventions"):
    """:func:`astar_study.viz.plot_count_distribution` of the seeded maps like the
    figure's, titled with their number, size and density. Returns the figure."""
    fig = plot_count_distribution(runs, list(metrics), list(algorithms),
                                  thesis_counts=thesis_counts, by=by)
    fig.suptitle(f"{runs.instance.nunique()} seeded 20 × 20 maps like Fig 4.6 ({density:.0%} "
                 "obstacles, start (1,8), goal (20,20)): our counts and the thesis's")
    return fig
