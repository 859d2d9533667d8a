"""Figures over many maps: the distribution of search counts per algorithm, beside the
thesis's printed value.

The figure is created with ``matplotlib.pyplot`` (so a notebook shows it); close it with
``plt.close(fig)`` in scripts and tests.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np

from ..errors import AstarStudyError
from ..lazy import pd
from .grid import COUNTS
from .style import PAGE_WIDTH, algorithm_color, algorithm_label, conventions_label, styled

__all__ = ["COUNT_LABELS", "plot_count_distribution"]

#: The x label of each count.
COUNT_LABELS = {
    "expanded": "expanded cells",
    "generated": "generated cells",
    "pushes": "open-list insertions",
}

#: A thesis value further than this share of the data's span beyond it is not drawn to
#: scale (it would squeeze the histogram into a sliver) but named at the panel's edge.
_FAR = 0.5

#: With a long tail of a few maps, the x axis ends at the larger of this quantile of a
#: panel's counts and Tukey's far-out fence (upper quartile + 3 interquartile ranges);
#: the maps beyond are counted in a note, not drawn.
_TAIL_QUANTILE = 0.95

#: The notes in a panel's upper part (axes fraction): the means' line at the top, then
#: the tail and the thesis's value one below the other from _NOTE_TOP down; the bars
#: reach _BAR_ROOM of the height left below the lowest note.
_NOTE_TOP = 0.86
_NOTE_STEP = 0.11
_BAR_ROOM = 1.02


def _group_name(by, value) -> str:
    if by == "conventions":
        return f"{conventions_label(value)} conventions"
    return f"{by} = {value}"


def _short_name(by, value) -> str:
    """A group's name before its mean in a panel's note ("THESIS 20.2"); none without
    groups."""
    if by is None:
        return ""
    return f"{conventions_label(value) if by == 'conventions' else value} "


def _x_range(values: np.ndarray) -> tuple[float, float]:
    """The panel's range: the data's, or up to the tail's cut (:data:`_TAIL_QUANTILE`) if
    a few maps lie far beyond it (more than half the bulk's span past it)."""
    lo, hi = float(values.min()), float(values.max())
    q1, q3, qt = np.quantile(values, [0.25, 0.75, _TAIL_QUANTILE])
    cap = float(max(qt, q3 + 3 * (q3 - q1)))
    return (lo, cap) if hi > cap + _FAR * max(cap - lo, 1.0) else (lo, hi)


def _edges(lo: float, hi: float, bins: int) -> np.ndarray:
    if hi - lo <= 60:  # one bin per integer
        return np.arange(math.floor(lo), math.floor(hi) + 2) - 0.5
    return np.linspace(lo, hi, bins + 1)


@styled
def plot_count_distribution(df: pd.DataFrame, metrics=COUNTS, algorithms=None,
                            thesis_counts: Mapping | None = None, by: str | None = None,
                            bins: int = 30, panel_size: float | None = None):
    """Histograms of search counts over many maps: one row per metric, one column per
    algorithm, with our means and the thesis's value.

    Each panel's x range is its data's (when a few maps lie far beyond the bulk, up to the
    larger of the 95th percentile and the upper quartile + 3 interquartile ranges: the
    maps beyond are counted in a note at the right edge). The thesis's value is drawn as
    a dashed vermillion line when it lies near the data; when it lies far beyond (more
    than half the data's span away, the usual case for the thesis's counts) it is named
    with an arrow at the panel's edge instead, so that the histogram keeps the panel's
    width. Our means are vertical lines, printed in the panel's upper left (first group
    first); one legend for the figure.

    Parameters
    ----------
    df : DataFrame
        From :func:`astar_study.run_experiment` (columns ``algorithm`` and the metrics).
    metrics : sequence of str
        Count columns, default ``("expanded", "generated", "pushes")``.
    algorithms : sequence of str
        Values of ``df.algorithm`` to draw, in order; default all, in order of appearance.
    thesis_counts : dict of str -> number, optional
        The thesis's "traversed" count per algorithm, set beside every metric's panel (the
        thesis does not say which count it means).
    by : str, optional
        A column (e.g. ``"conventions"``) whose groups are overlaid in each panel with
        shared bins: the first filled, the others as outlines.
    bins : int
        Number of bins when the counts span more than 60 values; otherwise one bin per
        integer.
    panel_size : float, optional
        Inches per panel; default: the columns share a page's width.

    Returns
    -------
    matplotlib.figure.Figure
        ``len(metrics) * len(algorithms)`` axes; the legend is ``fig.legends[0]``.
    """
    import matplotlib.pyplot as plt
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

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
    width = panel_size or min(2.6, PAGE_WIDTH / len(algorithms))
    figsize = (width * len(algorithms), 0.72 * width * len(metrics) + 0.75)
    fig, axes = plt.subplots(len(metrics), len(algorithms), figsize=figsize, squeeze=False)
    styles = ["-", "--", ":", "-."]
    far_drawn = near_drawn = False
    for i, metric in enumerate(metrics):
        for j, alg in enumerate(algorithms):
            ax = axes[i, j]
            colour = algorithm_color(alg)
            values = []
            for _, grp in groups:
                x = pd.to_numeric(grp.loc[grp["algorithm"] == alg, metric], errors="coerce")
                values.append(x[np.isfinite(x)].to_numpy(dtype=float))
            every = np.concatenate(values) if values else np.empty(0)
            means = []
            lo, hi = _x_range(every) if len(every) else (0.0, 1.0)
            edges = _edges(lo, hi, bins)
            beyond = int((every > edges[-1]).sum())
            for k, x in enumerate(values):
                if not len(x):
                    continue
                shown = x[x <= edges[-1]]
                if k == 0:
                    ax.hist(shown, bins=edges, color=colour, alpha=0.55, edgecolor="none")
                else:
                    ax.hist(shown, bins=edges, histtype="step", color="black", lw=0.8,
                            ls=styles[(k - 1) % len(styles)])
                means.append((x.mean(), styles[k % len(styles)], groups[k][0]))
            for mean, ls, _ in means:  # cut below the notes once they are placed (below)
                ax.axvline(mean, color="black", lw=0.9, ls=ls)
            if means:
                ax.text(0.03, 0.96, ("means: " if len(means) > 1 else "mean ") +
                        " · ".join(f"{_short_name(by, name)}{m:.1f}" for m, _, name in means),
                        transform=ax.transAxes, va="top", ha="left", fontsize=6.5)
            notes = []
            if beyond:
                notes.append((f"{beyond} map{'s' if beyond > 1 else ''} beyond, up to "
                              f"{every.max():g} →", "black"))
            thesis = thesis_counts.get(alg)
            if thesis is not None and len(every):
                span = max(hi - lo, 1.0)
                if lo - _FAR * span <= thesis <= hi + _FAR * span:
                    ax.axvline(thesis, color="#D55E00", ls="--", lw=1.2)
                    ax.set_xlim(min(ax.get_xlim()[0], thesis - 0.04 * span),
                                max(ax.get_xlim()[1], thesis + 0.04 * span))
                    near_drawn = True
                else:
                    notes.append((f"thesis: {thesis:g} " + ("→" if thesis > hi else "←"),
                                  "#D55E00"))
                    far_drawn = True
            for k, (text, colour_) in enumerate(notes):
                left = text.endswith("←")
                ax.text(0.03 if left else 0.97, _NOTE_TOP - _NOTE_STEP * k, text,
                        transform=ax.transAxes, ha="left" if left else "right", va="top",
                        fontsize=6.5, color=colour_)
            # the bars and lines end below the lowest note: no line crosses a text
            clear = _NOTE_TOP - _NOTE_STEP * len(notes) - 0.02
            ax.set_ylim(0, ax.get_ylim()[1] * _BAR_ROOM / clear)
            for line in ax.lines:
                line.set_ydata([0, clear])
            ax.set_xlabel(COUNT_LABELS.get(metric, metric.replace("_", " ")))
            if i == 0:
                ax.set_title(algorithm_label(alg))
            if j == 0:
                ax.set_ylabel("maps")
    handles = []
    for k, (name, _) in enumerate(groups):
        label = "ours" if name is None else f"ours, {_group_name(by, name)}"
        handles.append(Patch(facecolor="#999999", alpha=0.55, label=label) if k == 0 else
                       Patch(facecolor="none", edgecolor="black", lw=0.8,
                             ls=styles[(k - 1) % len(styles)], label=label))
        handles.append(Line2D([], [], color="black", lw=0.9, ls=styles[k % len(styles)],
                              label="our mean" if name is None else
                              f"our mean, {_group_name(by, name)}"))
    if near_drawn:
        handles.append(Line2D([], [], color="#D55E00", ls="--", lw=1.2,
                              label="the thesis's count"))
    if far_drawn:
        # a plain marker: a mathtext arrow ("$→$") makes matplotlib look for its math
        # fonts, and a machine without them prints a line per font under the figure
        handles.append(Line2D([], [], color="#D55E00", marker=">", linestyle="none",
                              ms=4.5, label="the thesis's count, far off the scale (→)"))
    # room above the panels for the legend (two rows) and a title below the figure's top
    fig.tight_layout(rect=(0, 0, 1, 1 - 0.62 / figsize[1]), h_pad=0.8)
    fig.legend(handles=handles, loc="upper center", ncol=min(len(handles), 3),
               bbox_to_anchor=(0.5, 1 - 0.28 / figsize[1]))
    return fig
