"""Figures of the audit of the thesis's numbers (notebook 05).

Each function reads the tables of :mod:`astar_study.study.audit` (or
:func:`astar_study.summarize` output of them) and returns a matplotlib Figure, in the
colours and names of :mod:`astar_study.viz.style`. matplotlib is imported when a figure is
drawn, not with the module.
"""

from __future__ import annotations

import textwrap
from collections.abc import Sequence

import numpy as np

from ..errors import AstarStudyError
from ..lazy import pd
from ..study.audit import READING_KEYS, select_reading, thesis_traversed
from .style import (
    PAGE_WIDTH,
    algorithm_color,
    algorithm_label,
    algorithm_marker,
    algorithm_rank,
    styled,
)
from .sweeps import METRIC_LABELS, figure_legend, log_axis, plot_sweep

__all__ = [
    "READING_WORDS",
    "FAMILY_WORDS",
    "admissible_figure",
    "fit_figure",
    "readings_figure",
    "reading_words",
    "sensitivity_figure",
]

#: The key of the readings figure: per option, its heading (on two lines) and the words
#: for each value.
READING_WORDS = {
    "optimal_child": ("optimal\nchild P", {"min_h": "least h, free", "min_f": "least f",
                                          "min_h_any": "least h of 8"}),
    "compare": ("compare\non", {"g": "g", "f": "f"}),
    "reopen": ("re-open", {True: "yes", False: "no"}),
    "penalty_on_update": ("V on\nupdate", {True: "yes", False: "no"}),
    "goal_test": ("goal\ntest", {"generate": "on generation", "expand": "on expansion"}),
    "tie_break": ("ties", {"fifo": "FIFO", "lifo": "LIFO", "larger_g": "larger g",
                           "smaller_h": "smaller h"}),
    "traversed_metric": ("counts", {"expanded": "expanded", "generated": "generated",
                                    "pushes": "insertions"}),
}


def _value(v):
    if isinstance(v, str) and v.lower() in ("true", "false"):
        return v.lower() == "true"
    if isinstance(v, (bool, np.bool_)):
        return bool(v)
    return v


def reading_words(row) -> list:
    """One reading (a row of :func:`closest_readings`) as the words of
    :data:`READING_WORDS`, one per option (``traversed_metric`` last).

    Examples
    --------
    >>> reading_words(dict(optimal_child="min_h", compare="g", reopen=True,
    ...                    penalty_on_update=False, goal_test="generate", tie_break="fifo",
    ...                    traversed_metric="pushes"))
    ['least h, free', 'g', 'yes', 'no', 'on generation', 'FIFO', 'insertions']
    """
    out = []
    for key in (*READING_KEYS, "traversed_metric"):
        words = READING_WORDS[key][1]
        v = _value(row[key])
        out.append(words.get(v, str(v)))
    return out


def _key_table(ax, show: pd.DataFrame, ypos: np.ndarray) -> None:
    """The readings in words, one column per option, aligned with the bars."""
    heads = ["rank"] + [READING_WORDS[k][0] for k in (*READING_KEYS, "traversed_metric")]
    rows = [[f"#{int(row['rank'])}"] + reading_words(row) for _, row in show.iterrows()]
    # column widths from the longest text (a bold character is about 1.1 plain ones)
    widths = np.array([max(max(len(line) for line in h.split("\n")) * 1.15,
                           max(len(r[k]) for r in rows) * 1.15) + 1.5
                       for k, h in enumerate(heads)])
    xs = np.concatenate([[0.0], np.cumsum(widths[:-1])]) / widths.sum()
    top = ypos.max() + 0.75
    for x, head in zip(xs, heads):
        ax.text(x, top, head, ha="left", va="bottom", fontsize=6.5, fontweight="bold")
    for y, (_, row), cells in zip(ypos, show.iterrows(), rows):
        weight = "bold" if row["is_default"] else "normal"
        for x, cell in zip(xs, cells):
            ax.text(x, y, cell, ha="left", va="center", fontsize=6.5, fontweight=weight)
    ax.set_xlim(0, 1)
    ax.set_axis_off()


#: Where a point's label may go, in points from the point: right and up first.
_LABEL_OFFSETS = ((3, 2), (3, -8), (-11, 2), (-11, -8), (3, 9), (-11, 9), (3, -15),
                  (-11, -15))


def _label_points(ax, xs, ys, texts, fontsize=5.5) -> None:
    """Label each point with the first of :data:`_LABEL_OFFSETS` at which its text
    overlaps no label placed before it and no marker: the scatter's T1-T7 labels never
    sit on one another."""
    fig = ax.figure
    fig.canvas.draw()  # the axes' final limits, for display coordinates
    renderer = fig.canvas.get_renderer()
    # every marker of the axes (both readings' points), in pixels
    centres = np.vstack([c.get_offset_transform().transform(c.get_offsets())
                         for c in ax.collections if len(c.get_offsets())])
    radius = 2.5 * fig.dpi / 72  # about a marker's half width
    taken = []
    for (x, y), text in zip(zip(xs, ys), texts):
        own = ax.transData.transform((x, y))
        others = centres[np.hypot(*(centres - own).T) > 1.0]
        label = None
        for dx, dy in _LABEL_OFFSETS:
            if label is not None:
                label.remove()
            label = ax.annotate(text, (x, y), xytext=(dx, dy), textcoords="offset points",
                                fontsize=fontsize, color="#555555")
            box = label.get_window_extent(renderer)
            free = not any(box.overlaps(b) for b in taken) and not any(
                box.x0 - radius < cx < box.x1 + radius and box.y0 - radius < cy < box.y1 + radius
                for cx, cy in others)
            if free:
                break
        taken.append(label.get_window_extent(renderer))


@styled
def readings_figure(scores: pd.DataFrame, our_means: pd.DataFrame,
                    thesis_values: pd.DataFrame | None = None, top: int = 10):
    """Top: the ``top`` closest readings and the package's default one (in bold), each
    spelled out in words beside its distance to the thesis. Bottom: our mean counts
    against the thesis's, per test and algorithm, for the closest reading (filled) and
    the default one (hollow); log-log, the diagonal is a perfect match.

    Parameters
    ----------
    scores : DataFrame
        :func:`closest_readings` output.
    our_means : DataFrame
        :func:`reading_means` output.
    thesis_values : DataFrame, optional
    top : int

    Returns
    -------
    matplotlib Figure
        ``fig.axes[0]`` the bars, ``[1]`` the scatter, ``[2]`` the key in words.
    """
    import matplotlib.pyplot as plt
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    th = thesis_traversed() if thesis_values is None else thesis_values
    best = scores.iloc[:top]
    default = scores[scores["is_default"]]
    show = pd.concat([best, default[~default["rank"].isin(best["rank"])]])
    top_height = 0.2 * len(show) + 0.75
    height = top_height + 3.6
    fig = plt.figure(figsize=(PAGE_WIDTH, height))
    # two grids: the key runs from the left edge, the scatter leaves room for its y label
    split = 1 - (top_height + 0.35) / height
    upper = fig.add_gridspec(1, 2, width_ratios=[5.2, 1.8], wspace=0.02, left=0.01,
                             right=0.97, top=1 - 0.3 / height, bottom=split + 0.55 / height)
    lower = fig.add_gridspec(1, 1, left=0.11, right=0.97, top=split - 0.15 / height,
                             bottom=0.62 / height)
    a1 = fig.add_subplot(upper[0, 1])
    a2 = fig.add_subplot(lower[0, 0])
    key = fig.add_subplot(upper[0, 0], sharey=a1)
    ypos = np.arange(len(show), dtype=float)[::-1]
    colours = ["black" if d else "#aaaaaa" for d in show["is_default"]]
    a1.barh(ypos, show["distance"], color=colours, height=0.7)
    for y, d, f in zip(ypos, show["distance"], show["factor"]):
        a1.text(d, y, f" {d:.3f} (×{f:.2f})", va="center", fontsize=6.5)
    a1.set_xlabel("distance d: mean |ln(ours / thesis)|\nover 7 tests × 3 algorithms")
    a1.set_xlim(0, show["distance"].max() * 1.9)
    a1.set_ylim(-0.7, len(show) + 0.9)
    a1.tick_params(axis="y", left=False, labelleft=False)
    a1.grid(axis="x", alpha=0.4)
    _key_table(key, show, ypos)
    key.set_title(f"The {top} closest readings of {len(scores)} and the package's "
                  "defaults (bold, black bars)", loc="left", pad=2)
    algs = sorted(th["algorithm"].unique(), key=algorithm_rank)
    lo, hi = np.inf, 0.0
    labelled = []
    for which, row in (("closest", scores.iloc[0]),
                       ("default", default.iloc[0] if len(default) else None)):
        if row is None:
            continue
        m = select_reading(our_means, row).merge(th, on=["test", "algorithm"])
        for alg in algs:
            part = m[m["algorithm"] == alg]
            c = algorithm_color(alg)
            a2.scatter(part["value"], part["mean"], marker=algorithm_marker(alg), s=22,
                       facecolor=c if which == "closest" else "none", edgecolor=c, lw=0.9)
        if which == "closest":
            labelled.append(m)
        lo = min(lo, m["value"].min(), m["mean"].min())
        hi = max(hi, m["value"].max(), m["mean"].max())
    a2.plot([lo * 0.8, hi * 1.25], [lo * 0.8, hi * 1.25], "k-", lw=0.7)
    from matplotlib.ticker import FuncFormatter, LogLocator

    a2.set_xscale("log")
    a2.xaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
    a2.xaxis.set_minor_locator(LogLocator(subs=(2, 3, 5)))
    a2.xaxis.set_minor_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
    a2.tick_params(axis="x", which="minor", labelsize=6)
    log_axis(a2)
    a2.set_xlabel("the thesis's traversed count (Chapter 5, one map per test)")
    a2.set_ylabel("our mean count on\ntest-like maps")
    first = scores.iloc[0]
    a2.set_title(f"Per test (T1-T7) and algorithm: the closest reading (#{int(first['rank'])}"
                 f", counting {READING_WORDS['traversed_metric'][1][first['traversed_metric']]}"
                 ") and the default one", loc="left")
    a2.grid(alpha=0.4, which="major")
    handles = [Patch(color=algorithm_color(a), label=algorithm_label(a)) for a in algs]
    handles += [
        Line2D([], [], marker="o", color="#555555", linestyle="none", ms=4,
               label="filled: the closest reading"),
        Line2D([], [], marker="o", mfc="none", mec="#555555", linestyle="none", ms=4,
               label="hollow: the package's default reading"
               + (f" (counting {READING_WORDS['traversed_metric'][1].get(default.iloc[0]['traversed_metric'])})"  # noqa: E501
                  if len(default) else "")),
        Line2D([], [], color="black", lw=0.7, label="ours = thesis"),
    ]
    a2.legend(handles=handles, loc="upper left", ncol=2)
    if labelled:  # last: the axes are final, their labels placed in pixels
        m = labelled[0]
        _label_points(a2, m["value"].to_numpy(float), m["mean"].to_numpy(float),
                      [f"T{int(t)}" for t in m["test"]])
    fig.text(0.01, 0.005, "P: the modified A*'s optimal child (least h among the free "
             "neighbours, least f, or least h among all 8); V: its penalty;\ncounts: "
             "expanded cells, generated cells or open-list insertions; (×2.94): e^d, the "
             "factor by which a count is typically off.", fontsize=6,
             ha="left", va="bottom")
    return fig


@styled
def sensitivity_figure(weight_summary: pd.DataFrame, penalty_summary: pd.DataFrame,
                       metrics=("expanded_vs_astar", "suboptimality")):
    """Two rows (w, then the scale of V) x ``metrics`` panels, from :func:`summarize`
    output of :func:`sensitivity` tables (grouped by ``weight`` / ``penalty_scale`` and
    ``algorithm``). The scale of V is drawn on a symmetric-log axis (it includes 0); a
    dotted line marks the thesis's own value (w = 1, V as printed).

    Returns
    -------
    matplotlib Figure
    """
    import matplotlib.pyplot as plt

    metrics = list(metrics)
    fig, axes = plt.subplots(2, len(metrics), figsize=(PAGE_WIDTH, 4.8), squeeze=False)
    for i, (summ, x, xlabel) in enumerate(((weight_summary, "weight", "weight w"),
                                           (penalty_summary, "penalty_scale",
                                            "scale of V (1 = the thesis's V)"))):
        for j, m in enumerate(metrics):
            ax = axes[i, j]
            plot_sweep(summ, x, m, ax=ax, legend=(j == 0), few=None)
            if m.endswith("_vs_astar"):
                ax.axhline(1.0, color="black", lw=0.7)
                part = summ[summ["metric"] == m]
                if part["ci_high"].max() / max(part["ci_low"].min(), 1e-12) > 4:
                    log_axis(ax)
            if x == "penalty_scale":
                from matplotlib.ticker import FuncFormatter

                ax.set_xscale("symlog", linthresh=0.01)
                ax.set_xlim(-0.002, summ[x].max() * 1.6)
                ax.xaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
            ax.axvline(1.0, color="gray", lw=0.7, ls=":")
            ax.set_xlabel(xlabel)
        axes[i, 0].set_title("f = g + w (h(n) + h(p)) [+ V]" if x == "weight" else
                             "V = scale × h(x) / h(start) × rows × cols", loc="left")
    n = int(weight_summary["n"].min()) if "n" in weight_summary else None
    fig.tight_layout(rect=(0, 0, 1, 0.93), h_pad=1.0)
    fig.suptitle("Sensitivity to the weight w and to the size of the penalty V (THESIS "
                 "conventions" + (f", {n} test-like maps" if n else "")
                 + ")\nmean, 95 % CI; dotted: the thesis's own w = 1 and V", y=0.997)
    return fig


@styled
def admissible_figure(summary: pd.DataFrame, metrics=("expanded_vs_astar", "suboptimality"),
                      settings: Sequence[str] | None = None):
    """Grouped bars with 95 % CIs: x = setting (conventions / heuristic), bars = algorithm
    (in the legend's order: A*, improved, modified, weighted), one panel per metric, each
    bar's mean written above its error bar. From :func:`summarize` output of
    :func:`compare_settings` grouped by ``setting`` and ``algorithm``.

    Returns
    -------
    matplotlib Figure
    """
    import matplotlib.pyplot as plt

    settings = list(settings) if settings is not None else list(dict.fromkeys(summary["setting"]))
    algs = sorted(dict.fromkeys(summary["algorithm"]), key=algorithm_rank)
    fig, axes = plt.subplots(1, len(metrics), figsize=(PAGE_WIDTH, 3.0), squeeze=False)
    width = 0.8 / len(algs)
    for j, m in enumerate(metrics):
        ax = axes[0, j]
        top = 0.0
        for k, alg in enumerate(algs):
            part = summary[(summary["metric"] == m) & (summary["algorithm"] == alg)]
            part = part.set_index("setting").reindex(settings)
            xs = np.arange(len(settings)) + (k - (len(algs) - 1) / 2) * width
            mean = part["mean"].to_numpy(float)
            lo = np.clip(part["ci_low"].to_numpy(float), 0.0, None)
            hi = part["ci_high"].to_numpy(float)
            err = np.vstack([mean - lo, hi - mean])
            ax.bar(xs, mean, width * 0.95, yerr=np.nan_to_num(err), capsize=1.5,
                   error_kw=dict(lw=0.7), color=algorithm_color(alg),
                   label=algorithm_label(alg))
            for x_, v, h in zip(xs, mean, hi):
                if np.isfinite(v):
                    y = h if np.isfinite(h) else v
                    ax.annotate(f"{v:.2f}", (x_, y), xytext=(0, 2.5),
                                textcoords="offset points", ha="center", va="bottom",
                                fontsize=5.5, rotation=90)
                    top = max(top, y)
        ax.set_ylim(0, top * 1.25 if top > 0 else 1)
        ax.set_xticks(np.arange(len(settings)),
                      [textwrap.fill(str(lab), 15) for lab in settings], fontsize=6.5)
        ax.tick_params(axis="x", length=0)
        ax.set_ylabel(METRIC_LABELS.get(m, m))
        if m.endswith("_vs_astar"):
            ax.axhline(1.0, color="black", lw=0.7)
        ax.grid(alpha=0.4, axis="y")
    n = ""
    if "n" in summary:
        lo, hi = int(summary["n"].min()), int(summary["n"].max())
        n = f" over {lo} maps" if lo == hi else f" over {lo}-{hi} maps"
    fig.tight_layout(rect=(0, 0, 1, 0.84))
    fig.suptitle("With an admissible heuristic: expansions against A* and path excess "
                 f"(mean{n}, 95 % CI)", y=0.995)
    figure_legend(fig, axes, y=0.93)
    return fig


#: The families of the fit (:mod:`astar_study.study.fit`) in words, and their colours.
FAMILY_WORDS = {
    "defaults": "package defaults",
    "full_weight": "full-weight heuristics",
    "one_weight": "one weight for the three",
    "per_algorithm": "a weight per algorithm",
    "overall": "best overall (+ block maps)",
}
_FAMILY_COLORS = ("#999999", "#E69F00", "#56B4E9", "#009E73", "#D55E00")


@styled
def fit_figure(table: pd.DataFrame, families: Sequence[str] | None = None):
    """The thesis's traversed counts beside each family's best reading, test by test.

    One panel per algorithm; x = the seven tests; y (log) = the count; the thesis's value
    as a black line across each test, each family's mean over fresh maps with its 95 %
    interval, side by side. From :func:`astar_study.study.fit.evaluate` tables concatenated with a
    ``family`` column (``data/results/audit_fit_families.csv``).

    Returns
    -------
    matplotlib Figure
    """
    import matplotlib.pyplot as plt

    need = {"family", "test", "algorithm", "thesis", "mean", "ci_low", "ci_high"}
    missing = sorted(need - set(table.columns))
    if missing:
        raise AstarStudyError(f"fit_figure needs the columns {missing}; pass "
                              "study.fit.evaluate tables with a 'family' column")
    fams = list(dict.fromkeys(table["family"])) if families is None else list(families)
    algs = sorted(dict.fromkeys(table["algorithm"]), key=algorithm_rank)
    fig, axes = plt.subplots(1, len(algs), figsize=(PAGE_WIDTH, 3.0), squeeze=False,
                             sharey=True)
    width = 0.8 / len(fams)
    for j, alg in enumerate(algs):
        ax = axes[0, j]
        part = table[table["algorithm"] == alg]
        tests = sorted(part["test"].unique())
        xs = np.arange(len(tests))
        th = part.drop_duplicates("test").set_index("test").reindex(tests)["thesis"]
        ax.hlines(th, xs - 0.45, xs + 0.45, color="black", lw=1.4, label="thesis",
                  zorder=1)
        for k, fam in enumerate(fams):
            f = part[part["family"] == fam].set_index("test").reindex(tests)
            x = xs - 0.4 + (k + 0.5) * width
            mean = f["mean"].to_numpy(float)
            err = np.vstack([mean - np.clip(f["ci_low"].to_numpy(float), 1e-9, None),
                             f["ci_high"].to_numpy(float) - mean])
            order = list(FAMILY_WORDS).index(fam) if fam in FAMILY_WORDS else k
            ax.errorbar(x, mean, yerr=np.nan_to_num(err), fmt="o", ms=2.6, lw=0.8,
                        capsize=1.2, color=_FAMILY_COLORS[order % len(_FAMILY_COLORS)],
                        label=FAMILY_WORDS.get(fam, fam))
        log_axis(ax)  # plain tick labels (100, 1000), as every other log axis
        ax.set_xticks(xs, [str(t) for t in tests])
        ax.set_xlabel("Chapter 5 test")
        ax.set_title(algorithm_label(alg), loc="left")
        ax.grid(alpha=0.4, axis="y", which="both")
    axes[0, 0].set_ylabel("cells traversed (log scale)")
    n = int(table["n"].min()) if "n" in table else None
    fig.tight_layout(rect=(0, 0, 1, 0.8))
    fig.suptitle("The thesis's traversed counts beside the best reading of each family"
                 + (f"\n(mean over {n} fresh maps per test, 95 % CI)" if n else ""),
                 y=0.995)
    figure_legend(fig, axes, y=0.87)
    return fig

