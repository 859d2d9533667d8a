"""Figures of the density sweeps (notebook 04), and what every study figure shares: one
colour and one name per algorithm, the metric labels, a log axis with plain tick labels and
one legend per figure (:mod:`astar_study.viz.audit` draws with them too).

The figures read the tables of :mod:`astar_study.study.sweeps` (or
:func:`astar_study.summarize` output) and return a matplotlib Figure (:func:`plot_sweep`:
an Axes). matplotlib is imported when a figure is drawn, not with the module.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ..errors import AstarStudyError
from ..lazy import pd
from ..study.experiment import summarize
from ..study.sweeps import relative_to, summarize_sweep

__all__ = [
    "ALGORITHM_COLORS",
    "ALGORITHM_NAMES",
    "METRIC_LABELS",
    "SWEEP_METRICS",
    "algorithm_label",
    "conventions_figure",
    "figure_legend",
    "log_axis",
    "plot_sweep",
    "sweep_figure",
]

#: Metrics of the density sweep, in panel order (``solvable`` is the share of draws).
SWEEP_METRICS = ("expanded", "generated", "suboptimality", "time_s", "solvable")

#: Axis label of each metric (and of its ratio to A*).
METRIC_LABELS = {
    "expanded": "expanded cells",
    "generated": "generated cells",
    "pushes": "open-list insertions",
    "suboptimality": "cost / optimum - 1",
    "time_s": "time per query (µs)",
    "solvable": "share of solvable draws",
    "moves": "moves",
    "expanded_vs_astar": "expanded / A* expanded",
    "generated_vs_astar": "generated / A* generated",
    "time_s_vs_astar": "time / A* time",
}

#: One colour per algorithm, the same in every figure.
ALGORITHM_COLORS = {
    "astar": "tab:blue",
    "improved_astar": "tab:orange",
    "modified_astar": "tab:green",
    "dijkstra": "tab:gray",
    "weighted_astar": "tab:purple",
    "weighted_astar_w2": "tab:purple",
    "(all draws)": "black",
}

#: How the figures name each algorithm (and the share of solvable draws).
ALGORITHM_NAMES = {
    "astar": "A*",
    "improved_astar": "previous improved A*",
    "modified_astar": "modified A*",
    "weighted_astar": "weighted A*",
    "weighted_astar_w2": "weighted A* (w = 2)",
    "dijkstra": "Dijkstra",
    "(all draws)": "all draws",
}

#: Algorithms in the order the figure legends list them; the others follow.
_LEGEND_ORDER = [ALGORITHM_NAMES[k] for k in
                 ("astar", "improved_astar", "modified_astar", "weighted_astar", "(all draws)")]

#: Metrics :func:`sweep_figure` draws on a log axis.
_LOG_METRICS = {"expanded", "generated", "pushes", "time_s"}


def algorithm_label(name) -> str:
    """The name a figure gives an algorithm label (``"improved_astar"`` ->
    ``"previous improved A*"``); unknown labels as they are."""
    return ALGORITHM_NAMES.get(name, str(name))


def log_axis(ax):
    """A log y axis with plain tick labels (12, 50, 200 rather than 1.2 x 10^1)."""
    from matplotlib.ticker import FuncFormatter, LogLocator

    ax.set_yscale("log")
    fmt = FuncFormatter(lambda v, _: f"{v:g}")
    ax.yaxis.set_major_formatter(fmt)
    ax.yaxis.set_minor_locator(LogLocator(subs=(2, 3, 5)))
    ax.yaxis.set_minor_formatter(fmt)
    ax.tick_params(axis="y", which="minor", labelsize=7)


def figure_legend(fig, axes, ncol=None, y=0.965):
    """One legend for the whole figure, above the panels, gathered from every axes of
    ``axes`` (each label once), in a fixed order: A*, previous improved, modified, ..."""
    handles = {}
    for ax in np.ravel(axes):
        for h, lab in zip(*ax.get_legend_handles_labels()):
            handles.setdefault(lab, h)

    def key(lab):  # stable: labels of one algorithm keep the order they were drawn in
        for k, name in enumerate(_LEGEND_ORDER):
            if lab == name or lab.startswith(name + " ("):
                return k
        return len(_LEGEND_ORDER)

    labels = sorted(handles, key=key)
    fig.legend([handles[k] for k in labels], labels, loc="upper center",
               ncol=ncol or len(labels), bbox_to_anchor=(0.5, y), frameon=False)


def plot_sweep(
    summary: pd.DataFrame,
    x: str = "density",
    metric: str = "expanded",
    hue: str = "algorithm",
    ax=None,
    ylabel: str | None = None,
    *,
    style: str | None = None,
    scale: float = 1.0,
    colors: dict | None = None,
    legend: bool = True,
    label_format: str = "{hue}",
):
    """Lines with 95 % confidence bands from :func:`astar_study.summarize` output.

    Parameters
    ----------
    summary : DataFrame
        Long format, columns ``x``, ``hue`` (and ``style``), ``metric``, ``mean``,
        ``ci_low``, ``ci_high``. Filter it to one panel's worth first (e.g. one size and
        one conventions): each (hue, style, x) must occur once.
    x : str
        Column on the horizontal axis.
    metric : str
        Which ``metric`` rows to draw.
    hue : str
        One line (and colour) per value of this column.
    ax : matplotlib Axes, optional
        Drawn into; a new figure's axes otherwise.
    ylabel : str, optional
        Default: a label for the metric (:data:`METRIC_LABELS`).
    style : str, optional
        A second column, shown by line style (e.g. ``"conventions"``).
    scale : float
        Factor on mean and bands (e.g. 1e6 for seconds -> µs).
    colors : dict, optional
        Colour per hue value (default :data:`ALGORITHM_COLORS`, then the colour cycle).
    legend : bool
    label_format : str
        Legend text, with ``{hue}`` and ``{style}`` fields.

    Returns
    -------
    matplotlib Axes

    Raises
    ------
    AstarStudyError
        If a column is missing, the metric has no rows, or a (hue, style, x) repeats.

    Examples
    --------
    >>> import pandas as pd
    >>> s = pd.DataFrame({"density": [0.0, 0.1] * 2, "algorithm": ["a", "a", "b", "b"],
    ...                   "metric": "expanded", "mean": [1, 2, 2, 3], "ci_low": [0, 1, 1, 2],
    ...                   "ci_high": [2, 3, 3, 4]})
    >>> ax = plot_sweep(s, metric="expanded")
    >>> len(ax.lines)
    2
    """
    import matplotlib.pyplot as plt

    need = [x, hue, "metric", "mean", "ci_low", "ci_high"] + ([style] if style else [])
    missing = [c for c in need if c not in summary.columns]
    if missing:
        raise AstarStudyError(f"summary lacks the columns {missing}; pass the long output of "
                              "astar_study.summarize")
    sel = summary[summary["metric"] == metric]
    if sel.empty:
        raise AstarStudyError(f"no rows of metric {metric!r}; have "
                              f"{sorted(summary['metric'].unique())}")
    group = [hue] + ([style] if style else [])
    if sel.duplicated(group + [x]).any():
        raise AstarStudyError(
            f"several rows per ({', '.join(group + [x])}); filter the summary to one panel "
            "(e.g. one size and one conventions) first"
        )
    if ax is None:
        _, ax = plt.subplots(figsize=(5, 3.5))
    colors = dict(ALGORITHM_COLORS, **(colors or {}))
    cycle = plt.rcParams["axes.prop_cycle"].by_key().get("color", ["C0"])
    styles = ["-", "--", ":", "-."]
    hue_values = list(dict.fromkeys(sel[hue]))
    style_values = list(dict.fromkeys(sel[style])) if style else [None]
    for hi, hv in enumerate(hue_values):
        color = colors.get(hv, cycle[hi % len(cycle)])
        for si, sv in enumerate(style_values):
            part = sel[sel[hue] == hv]
            if style:
                part = part[part[style] == sv]
            if part.empty:
                continue
            part = part.sort_values(x)
            xs = part[x].to_numpy(float)
            ax.plot(xs, part["mean"].to_numpy(float) * scale, styles[si % len(styles)],
                    marker="o", ms=3, color=color,
                    label=label_format.format(hue=algorithm_label(hv), style=sv))
            ax.fill_between(xs, part["ci_low"].to_numpy(float) * scale,
                            part["ci_high"].to_numpy(float) * scale, color=color,
                            alpha=0.18, lw=0)
    ax.set_xlabel(x.replace("_", " "))
    ax.set_ylabel(ylabel if ylabel is not None else METRIC_LABELS.get(metric, metric))
    ax.grid(alpha=0.3)
    if legend:
        ax.legend(fontsize=8)
    return ax


def sweep_figure(
    summary: pd.DataFrame,
    conventions: str = "thesis",
    sizes: Sequence[str] | None = None,
    metrics: Sequence[str] = SWEEP_METRICS,
    title: str | None = None,
):
    """A grid of sweep panels for one conventions preset: rows = sizes, cols = metrics.

    Parameters
    ----------
    summary : DataFrame
        :func:`summarize_sweep` output (columns ``conventions``, ``size``, ``density``,
        ``algorithm``, ``metric``, ``mean``, ``ci_low``, ``ci_high``).
    conventions : str
        The ``conventions`` label to draw (``"thesis"``, ``"movingai"``, ...).
    sizes : sequence of str, optional
        ``size`` labels, top to bottom (default: as they occur).
    metrics : sequence of str
        Panel columns; counts and time on a log axis, time in µs.
    title : str, optional

    Returns
    -------
    matplotlib Figure
    """
    import matplotlib.pyplot as plt

    sub = summary[summary["conventions"] == conventions]
    if sub.empty:
        raise AstarStudyError(f"no rows for conventions {conventions!r}; have "
                              f"{sorted(summary['conventions'].unique())}")
    sizes = list(sizes) if sizes is not None else list(dict.fromkeys(sub["size"]))
    metrics = list(metrics)
    fig, axes = plt.subplots(len(sizes), len(metrics), figsize=(3.6 * len(metrics),
                             2.8 * len(sizes)), squeeze=False, sharex=True)
    for i, size in enumerate(sizes):
        for j, m in enumerate(metrics):
            ax = axes[i, j]
            part = sub[(sub["size"] == size) & (sub["metric"] == m)]
            if part.empty:
                ax.set_visible(False)
                continue
            plot_sweep(part, "density", m, ax=ax, legend=False,
                       scale=1e6 if m == "time_s" else 1.0,
                       ylabel=METRIC_LABELS.get(m, m) if j else
                       f"{size}\n{METRIC_LABELS.get(m, m)}")
            if m in _LOG_METRICS:
                log_axis(ax)
            if m == "solvable":
                ax.set_ylim(-0.03, 1.03)
            if i == 0:
                ax.set_title(METRIC_LABELS.get(m, m), fontsize=10)
            if i < len(sizes) - 1:
                ax.set_xlabel("")
            else:
                ax.set_xlabel("obstacle density")
    fig.suptitle(title or f"Density sweep under {conventions.upper()} conventions "
                 "(mean, 95 % CI)", y=0.995)
    fig.tight_layout(rect=(0, 0, 1, 1 - 0.55 / fig.get_figheight()))
    figure_legend(fig, axes, y=1 - 0.3 / fig.get_figheight())
    return fig


def conventions_figure(
    df: pd.DataFrame,
    sizes: Sequence[str] | None = None,
    baseline: str = "astar",
    conventions: Sequence[str] = ("thesis", "movingai"),
    method: str = "t",
):
    """THESIS vs MOVINGAI in one figure: columns = sizes; rows = expansions relative to
    A* on the same draw, cost over the optimum, share of solvable draws. Colour = algorithm,
    line style = conventions (solid the first, dashed the second).

    Parameters
    ----------
    df : DataFrame
        :func:`density_sweep` output with both conventions.
    sizes : sequence of str, optional
    baseline : str
        Algorithm the expansions are divided by (paired, per draw).
    conventions : sequence of str
        ``conventions`` labels to compare.
    method : {"t", "bootstrap"}

    Returns
    -------
    matplotlib Figure
    """
    import matplotlib.pyplot as plt

    sub = df[df["conventions"].isin(list(conventions))]
    if sub["conventions"].nunique() < 2:
        raise AstarStudyError(f"need rows of at least two of {list(conventions)}")
    rel = relative_to(sub[sub["solvable"]], baseline, metrics=("expanded",),
                      keys=("conventions", "instance"))
    ratio = f"expanded_vs_{baseline}"
    by = ["conventions", "size", "density", "algorithm"]
    s_rel = summarize(rel[rel["algorithm"] != baseline], by=by, metrics=[ratio], method=method)
    s_sub = summarize(rel, by=by, metrics=["suboptimality"], method=method)
    s_solv = summarize_sweep(sub, metrics=("expanded",))
    s_solv = s_solv[s_solv["metric"] == "solvable"]
    rows = [(s_rel, ratio, f"expanded / {algorithm_label(baseline)} expanded"),
            (s_sub, "suboptimality", "cost / optimum - 1"),
            (s_solv, "solvable", "share of solvable draws")]
    sizes = list(sizes) if sizes is not None else list(dict.fromkeys(sub["size"]))
    fig, axes = plt.subplots(len(rows), len(sizes), figsize=(4.4 * len(sizes), 3.0 * len(rows)),
                             squeeze=False, sharex=True)
    for j, size in enumerate(sizes):
        for i, (summ, m, lab) in enumerate(rows):
            ax = axes[i, j]
            part = summ[summ["size"] == size]
            plot_sweep(part, "density", m, hue="algorithm", style="conventions", ax=ax,
                       legend=False, ylabel=lab if j == 0 else "",
                       label_format="{hue} ({style})")
            if m == ratio:
                ax.axhline(1.0, color="k", lw=0.8)
                log_axis(ax)
            if m == "solvable":
                ax.set_ylim(-0.03, 1.03)
            if i == 0:
                ax.set_title(size)
            ax.set_xlabel("obstacle density" if i == len(rows) - 1 else "")
    fig.suptitle(f"{conventions[0].upper()} (solid) vs {conventions[1].upper()} (dashed): "
                 "mean, 95 % CI", y=0.995)
    fig.tight_layout(rect=(0, 0, 1, 1 - 0.8 / fig.get_figheight()))
    figure_legend(fig, axes, ncol=4, y=1 - 0.3 / fig.get_figheight())
    return fig
