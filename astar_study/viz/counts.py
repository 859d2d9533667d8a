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
from .grid import COLORS, COUNTS

__all__ = ["plot_count_distribution"]


def plot_count_distribution(df: pd.DataFrame, metrics=COUNTS, algorithms=None,
                            thesis_counts: Mapping | None = None, by: str | None = None,
                            bins: int = 30, panel_size: float = 3.0):
    """Histograms of search counts over many maps: one row per metric, one column per
    algorithm, with our mean and the thesis's value marked.

    Parameters
    ----------
    df : DataFrame
        From :func:`astar_study.run_experiment` (columns ``algorithm`` and the metrics).
    metrics : sequence of str
        Count columns, default ``("expanded", "generated", "pushes")``.
    algorithms : sequence of str, optional
        Values of ``df.algorithm`` to draw, in order; default all, in order of appearance.
    thesis_counts : dict of str -> number, optional
        The thesis's "traversed" count per algorithm, drawn as a dashed red line on every
        metric's panel (the thesis does not say which count it means). The x range is
        widened to show it.
    by : str, optional
        A column (e.g. ``"conventions"``) whose groups are overlaid in each panel, in
        different colours with shared bins.
    bins : int
        Number of bins when the counts span more than 60 values; otherwise one bin per
        integer.
    panel_size : float

    Returns
    -------
    matplotlib.figure.Figure
        ``len(metrics) * len(algorithms)`` axes.
    """
    import matplotlib.pyplot as plt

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
    palette = [COLORS["expanded"], "#fd8d3c", "#74c476", "#9e9ac8", "#969696"]
    figsize = (panel_size * len(algorithms), 0.8 * panel_size * len(metrics))
    fig, axes = plt.subplots(len(metrics), len(algorithms), figsize=figsize, squeeze=False)
    for i, metric in enumerate(metrics):
        for j, alg in enumerate(algorithms):
            ax = axes[i, j]
            values = []
            for _, grp in groups:
                x = pd.to_numeric(grp.loc[grp["algorithm"] == alg, metric], errors="coerce")
                values.append(x[np.isfinite(x)].to_numpy(dtype=float))
            every = np.concatenate(values) if values else np.empty(0)
            if len(every):
                lo, hi = float(every.min()), float(every.max())
                edges = (np.arange(math.floor(lo), math.floor(hi) + 2) - 0.5
                         if hi - lo <= 60 else np.linspace(lo, hi, bins + 1))
            for k, ((name, _), x) in enumerate(zip(groups, values)):
                if not len(x):
                    continue
                colour = palette[k % len(palette)]
                prefix = "ours" if name is None else f"ours ({by}={name})"
                ax.hist(x, bins=edges, color=colour, alpha=0.75 if by else 1.0,
                        edgecolor="white", lw=0.3)
                ax.axvline(x.mean(), color=colour if by else "black", lw=1.2,
                           label=f"{prefix}: mean {x.mean():.1f}")
            thesis = thesis_counts.get(alg)
            if thesis is not None:
                ax.axvline(thesis, color=COLORS["goal"], ls="--", lw=1.5,
                           label=f"printed in the thesis: {thesis:g}")
                lo, hi = ax.get_xlim()
                pad = 0.04 * (max(hi, thesis) - min(lo, thesis))
                ax.set_xlim(min(lo, thesis - pad), max(hi, thesis + pad))
            ax.legend(fontsize=7, frameon=False)
            ax.set_title(f"{alg}: {metric}", fontsize=9)
            if j == 0:
                ax.set_ylabel("maps")
    fig.tight_layout()
    return fig
