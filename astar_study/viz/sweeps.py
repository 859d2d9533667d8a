"""Figures of the density sweeps (notebook 04), and what the study figures share beyond
:mod:`astar_study.viz.style`: the metric labels, the values each metric can take, a log
axis with plain tick labels and one legend per figure (:mod:`astar_study.viz.audit` draws
with them too).

The figures read the tables of :mod:`astar_study.study.sweeps` (or
:func:`astar_study.summarize` output) and return a matplotlib Figure (:func:`plot_sweep`:
an Axes). matplotlib is imported when a figure is drawn, not with the module.

Bands are 95 % confidence intervals of the mean (t intervals; Wilson for the share of
solvable draws) clipped to the values a metric can take: a count is at least 1, a time
or a ratio at least 0, ``cost / optimum - 1`` at least 0 (a t interval over a few draws
can reach below). Means over fewer than :data:`~astar_study.viz.style.FEW` draws are
drawn with hollow markers and a fainter band.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ..errors import AstarStudyError
from ..lazy import pd
from ..study.experiment import summarize
from ..study.sweeps import relative_to, summarize_sweep
from .style import (
    ALGORITHM_COLORS,
    ALGORITHM_NAMES,
    ALGORITHM_ORDER,
    FEW,
    PAGE_WIDTH,
    algorithm_color,
    algorithm_label,
    algorithm_marker,
    conventions_label,
    styled,
)

__all__ = [
    "ALGORITHM_COLORS",
    "ALGORITHM_NAMES",
    "METRIC_BOUNDS",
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

#: Axis label of each metric (and of its ratio to A*), in words with units.
METRIC_LABELS = {
    "expanded": "expanded cells",
    "generated": "generated cells",
    "pushes": "open-list insertions",
    "suboptimality": "path cost / optimum − 1",
    "time_s": "time per query (µs)",
    "solvable": "share of solvable draws",
    "moves": "moves",
    "expanded_vs_astar": "expanded / A*'s expanded",
    "generated_vs_astar": "generated / A*'s generated",
    "time_s_vs_astar": "time / A*'s time",
}

#: The values each metric can take, (lowest, highest): bands are clipped to them. A
#: search expands and generates at least its start; ``cost / optimum - 1`` is at least 0
#: when the optimum is the true one (Theta*'s any-angle paths are the exception: they are
#: not drawn by these functions).
METRIC_BOUNDS = {
    "expanded": (1.0, None),
    "generated": (1.0, None),
    "pushes": (1.0, None),
    "suboptimality": (0.0, None),
    "time_s": (0.0, None),
    "solvable": (0.0, 1.0),
    "moves": (0.0, None),
}

#: Names in the order the figure legends list them; the others follow.
_LEGEND_ORDER = [ALGORITHM_NAMES[k] for k in ALGORITHM_ORDER]

#: Metrics :func:`sweep_figure` draws on a log axis.
_LOG_METRICS = {"expanded", "generated", "pushes", "time_s"}


def _bounds(metric: str) -> tuple:
    if metric.endswith("_vs_astar") or "_vs_" in metric:
        return (0.0, None)
    return METRIC_BOUNDS.get(metric, (None, None))


def log_axis(ax):
    """A log y axis with plain tick labels (12, 50, 200 rather than 1.2 x 10^1)."""
    from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter

    ax.set_yscale("log")
    fmt = FuncFormatter(lambda v, _: f"{v:g}")
    ax.yaxis.set_major_formatter(fmt)
    ax.yaxis.set_minor_locator(LogLocator(subs=(2, 3, 5)))
    lo, hi = ax.get_ylim()
    # minor labels only where the decades are few, so that labels never crowd
    ax.yaxis.set_minor_formatter(fmt if hi / max(lo, 1e-300) < 300 else NullFormatter())
    ax.tick_params(axis="y", which="minor", labelsize=6)


def figure_legend(fig, axes, ncol=None, y=0.965, extra=()):
    """One legend for the whole figure, above the panels, gathered from every axes of
    ``axes`` (each label once), in a fixed order: A*, improved, modified, weighted, ...;
    ``extra`` handles (with labels) follow."""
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
    items = [handles[k] for k in labels] + list(extra)
    labels += [h.get_label() for h in extra]
    return fig.legend(items, labels, loc="upper center", ncol=ncol or len(labels),
                      bbox_to_anchor=(0.5, y))


def _runs(mask: np.ndarray) -> list:
    """Index runs ``[i, j]`` (inclusive) where ``mask`` holds, each widened by one point on
    either side so that bands of neighbouring runs meet."""
    out, i, n = [], 0, len(mask)
    while i < n:
        if mask[i]:
            j = i
            while j + 1 < n and mask[j + 1]:
                j += 1
            out.append((max(i - 1, 0), min(j + 1, n - 1)))
            i = j + 1
        else:
            i += 1
    return out


@styled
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
    few: int | None = FEW,
):
    """Lines with 95 % confidence bands from :func:`astar_study.summarize` output.

    Bands are clipped to the values the metric can take (:data:`METRIC_BOUNDS`; a ratio
    ``*_vs_*`` at least 0). Where the summary has a column ``n`` and a mean rests on fewer
    than ``few`` samples, its marker is hollow and its band fainter.

    Parameters
    ----------
    summary : DataFrame
        Long format, columns ``x``, ``hue`` (and ``style``), ``metric``, ``mean``,
        ``ci_low``, ``ci_high`` (and optionally ``n``). Filter it to one panel's worth
        first (e.g. one size and one conventions): each (hue, style, x) must occur once.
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
        Legend text, with ``{hue}`` (the algorithm in words) and ``{style}`` fields.
    few : int, optional
        Below this ``n`` a mean is drawn faded (default
        :data:`~astar_study.viz.style.FEW`; None: never).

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
        _, ax = plt.subplots(figsize=(3.4, 2.4))
    colors = dict(colors or {})
    cycle = plt.rcParams["axes.prop_cycle"].by_key().get("color", ["C0"])
    styles = ["-", "--", ":", "-."]
    low, high = _bounds(metric)
    hue_values = list(dict.fromkeys(sel[hue]))
    style_values = list(dict.fromkeys(sel[style])) if style else [None]
    for hi_, hv in enumerate(hue_values):
        color = colors.get(hv) or (algorithm_color(hv, default=cycle[hi_ % len(cycle)]))
        for si, sv in enumerate(style_values):
            part = sel[sel[hue] == hv]
            if style:
                part = part[part[style] == sv]
            if part.empty:
                continue
            part = part.sort_values(x)
            xs = part[x].to_numpy(float)
            mean = part["mean"].to_numpy(float) * scale
            lo = part["ci_low"].to_numpy(float)
            hi = part["ci_high"].to_numpy(float)
            lo = np.clip(lo, low, None) if low is not None else lo
            hi = np.clip(hi, None, high) if high is not None else hi
            faded = (part["n"].to_numpy(float) < few if few is not None and "n" in part
                     else np.zeros(len(part), bool))
            label = label_format.format(hue=algorithm_label(hv),
                                        style=conventions_label(sv))
            marker = algorithm_marker(hv)
            ax.plot(xs, mean, styles[si % len(styles)], color=color, label=label,
                    marker=marker, ms=2.8, markevery=[int(k) for k in np.flatnonzero(~faded)])
            if faded.any():
                ax.plot(xs[faded], mean[faded], marker, ms=2.8, mfc="white", mec=color,
                        mew=0.7, linestyle="none", zorder=3)
            for alpha, mask in ((0.2, ~faded), (0.08, faded)):
                for i, j in _runs(mask) if mask.any() else []:
                    if alpha == 0.2:  # the solid band covers its own points only
                        i, j = (i + 1 if not mask[i] else i), (j - 1 if not mask[j] else j)
                    ax.fill_between(xs[i:j + 1], lo[i:j + 1] * scale, hi[i:j + 1] * scale,
                                    color=color, alpha=alpha, lw=0)
    ax.set_xlabel(x.replace("_", " "))
    ax.set_ylabel(ylabel if ylabel is not None else METRIC_LABELS.get(metric, metric))
    ax.grid(alpha=0.4)
    if legend:
        ax.legend()
    return ax


def _few_handle():
    from matplotlib.lines import Line2D

    return Line2D([], [], marker="o", mfc="white", mec="black", linestyle="none", ms=3.5,
                  label=f"hollow: fewer than {FEW} solvable draws (fainter band)")


def _solvable_counts(ax, part: pd.DataFrame, twin: bool) -> None:
    """On a share-of-solvable-draws panel, a dotted line where :data:`FEW` draws remain
    solvable and, with ``twin``, a right-hand axis of the number of solvable draws (only
    when every density has the same number of draws)."""
    totals = set(part["n"].astype(int))
    if len(totals) != 1:
        return
    total = totals.pop()
    ax.axhline(FEW / total, color="#D55E00", lw=0.7, ls=":")
    if twin:
        right = ax.twinx()
        lo, hi = ax.get_ylim()
        right.set_ylim(lo * total, hi * total)
        right.set_ylabel(f"solvable draws (n of {total})")
        right.tick_params(axis="y", labelsize=6)



@styled
def sweep_figure(
    summary: pd.DataFrame,
    conventions: str = "thesis",
    sizes: Sequence[str] | None = None,
    metrics: Sequence[str] = SWEEP_METRICS,
    title: str | None = None,
):
    """A grid of sweep panels for one conventions preset: rows = metrics, cols = sizes.

    Parameters
    ----------
    summary : DataFrame
        :func:`summarize_sweep` output (columns ``conventions``, ``size``, ``density``,
        ``algorithm``, ``metric``, ``n``, ``mean``, ``ci_low``, ``ci_high``).
    conventions : str
        The ``conventions`` label to draw (``"thesis"``, ``"movingai"``, ...).
    sizes : sequence of str, optional
        ``size`` labels, left to right (default: as they occur).
    metrics : sequence of str
        Panel rows; counts and time on a log axis, time in µs. The share of solvable draws
        gets a second axis with their number and a dotted line at
        :data:`~astar_study.viz.style.FEW`.
    title : str, optional

    Returns
    -------
    matplotlib Figure
        ``fig.axes[:len(metrics) * len(sizes)]`` are the panels, row by row; second axes
        follow.
    """
    import matplotlib.pyplot as plt

    sub = summary[summary["conventions"] == conventions]
    if sub.empty:
        raise AstarStudyError(f"no rows for conventions {conventions!r}; have "
                              f"{sorted(summary['conventions'].unique())}")
    sizes = list(sizes) if sizes is not None else list(dict.fromkeys(sub["size"]))
    metrics = list(metrics)
    height = 1.5 * len(metrics) + 1.0
    fig, axes = plt.subplots(len(metrics), len(sizes), figsize=(PAGE_WIDTH, height),
                             squeeze=False, sharex=True)
    twins = []
    for i, m in enumerate(metrics):
        for j, size in enumerate(sizes):
            ax = axes[i, j]
            part = sub[(sub["size"] == size) & (sub["metric"] == m)]
            if part.empty:
                ax.set_visible(False)
                continue
            plot_sweep(part, "density", m, ax=ax, legend=False,
                       scale=1e6 if m == "time_s" else 1.0,
                       ylabel=METRIC_LABELS.get(m, m) if j == 0 else "")
            if m in _LOG_METRICS:
                log_axis(ax)
            if m == "solvable":
                ax.set_ylim(-0.03, 1.03)
                twins.append((ax, part, j == len(sizes) - 1))
            if i == 0:
                ax.set_title(size.replace("x", " × ") + " cells")
            ax.set_xlabel("obstacle density (share of cells)" if i == len(metrics) - 1 else "")
    for ax, part, right in twins:
        _solvable_counts(ax, part, right)
    few = (sub["n"] < FEW).any() if "n" in sub else False
    fig.tight_layout(rect=(0, 0, 1, 1 - 0.62 / height), h_pad=0.6, w_pad=0.8)
    fig.suptitle(title or f"Density sweep under the {conventions_label(conventions)} "
                 "conventions: mean over the solvable draws\n(bands: 95 % CI, clipped to "
                 f"possible values; dotted: {FEW} solvable draws)", y=0.997)
    axes_main = axes[:-1] if metrics[-1] == "solvable" else axes
    figure_legend(fig, axes_main, y=1 - 0.38 / height,
                  extra=[_few_handle()] if few else ())
    return fig


@styled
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
        ``fig.axes[:3 * len(sizes)]`` are the panels, row by row; second axes follow.
    """
    import matplotlib.pyplot as plt
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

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
    rows = [(s_rel, ratio, f"expanded / {algorithm_label(baseline)}'s expanded"),
            (s_sub, "suboptimality", METRIC_LABELS["suboptimality"]),
            (s_solv, "solvable", METRIC_LABELS["solvable"])]
    sizes = list(sizes) if sizes is not None else list(dict.fromkeys(sub["size"]))
    height = 1.75 * len(rows) + 1.0
    fig, axes = plt.subplots(len(rows), len(sizes), figsize=(PAGE_WIDTH, height),
                             squeeze=False, sharex=True)
    twins = []
    for i, (summ, m, lab) in enumerate(rows):
        for j, size in enumerate(sizes):
            ax = axes[i, j]
            part = summ[summ["size"] == size]
            plot_sweep(part, "density", m, hue="algorithm", style="conventions", ax=ax,
                       legend=False, ylabel=lab if j == 0 else "",
                       label_format="{hue} ({style})")
            if m == ratio:
                ax.axhline(1.0, color="black", lw=0.7)
                log_axis(ax)
            if m == "solvable":
                ax.set_ylim(-0.03, 1.03)
                twins.append((ax, part[part["conventions"] == conventions[0]],
                              j == len(sizes) - 1))
            if i == 0:
                ax.set_title(size.replace("x", " × ") + " cells")
            ax.set_xlabel("obstacle density (share of cells)" if i == len(rows) - 1 else "")
    for ax, part, right in twins:
        _solvable_counts(ax, part, right)
    algs = sorted(set(s_sub["algorithm"]), key=lambda a: _LEGEND_ORDER.index(
        algorithm_label(a)) if algorithm_label(a) in _LEGEND_ORDER else 99)
    handles = [Patch(color=algorithm_color(a), label=algorithm_label(a)) for a in algs]
    handles += [Line2D([], [], color="black", ls=ls, label=f"{conventions_label(c)} "
                       "conventions") for ls, c in zip(("-", "--"), conventions)]
    handles.append(_few_handle())
    fig.tight_layout(rect=(0, 0, 1, 1 - 0.74 / height), h_pad=0.6, w_pad=0.8)
    fig.suptitle(f"{conventions_label(conventions[0])} against "
                 f"{conventions_label(conventions[1])} conventions on the same draws: mean "
                 "over the solvable draws\n(bands: 95 % CI, clipped to possible values; "
                 f"dotted: {FEW} solvable draws)", y=0.997)
    fig.legend(handles=handles, loc="upper center", ncol=3,
               bbox_to_anchor=(0.5, 1 - 0.38 / height))
    return fig
