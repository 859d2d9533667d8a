"""Figures of the audit of the thesis's numbers (notebook 05).

Each function reads the tables of :mod:`astar_study.study.audit` (or
:func:`astar_study.summarize` output of them) and returns a matplotlib Figure, in the
colours and names of :mod:`astar_study.viz.sweeps`. matplotlib is imported when a figure is
drawn, not with the module.
"""

from __future__ import annotations

import textwrap
from collections.abc import Sequence

import numpy as np

from ..lazy import pd
from ..study.audit import select_reading, thesis_traversed
from .sweeps import (
    ALGORITHM_COLORS,
    METRIC_LABELS,
    algorithm_label,
    figure_legend,
    log_axis,
    plot_sweep,
)

__all__ = [
    "admissible_figure",
    "readings_figure",
    "sensitivity_figure",
]

def readings_figure(scores: pd.DataFrame, our_means: pd.DataFrame,
                    thesis_values: pd.DataFrame | None = None, top: int = 10):
    """Left: the distances of the ``top`` closest readings and of the default one. Right:
    our mean counts against the thesis's, per test and algorithm, for the closest reading
    and the default reading (log-log, the diagonal is a perfect match).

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
    """
    import matplotlib.pyplot as plt

    th = thesis_traversed() if thesis_values is None else thesis_values
    best = scores.iloc[:top]
    default = scores[scores["is_default"]]
    show = pd.concat([best, default[~default["rank"].isin(best["rank"])]])
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(14, 0.32 * len(show) + 3.2),
                                 gridspec_kw=dict(width_ratios=[1.35, 1]))
    ypos = np.arange(len(show))[::-1]
    colors = ["tab:red" if d else "tab:blue" for d in show["is_default"]]
    a1.barh(ypos, show["distance"], color=colors)
    a1.set_yticks(ypos, [f"#{r}  {lab}" for r, lab in zip(show["rank"], show["label"])],
                  fontsize=7.5)
    for y, d, f in zip(ypos, show["distance"], show["factor"]):
        a1.text(d, y, f" {d:.3f} (x{f:.2f})", va="center", fontsize=7.5)
    a1.set_xlabel("mean |ln(ours / thesis)| over tests x algorithms")
    a1.set_title("Closest readings (red: the package defaults)", fontsize=10)
    a1.set_xlim(0, show["distance"].max() * 1.35)
    markers = {"astar": "o", "improved_astar": "s", "modified_astar": "^"}
    lo, hi = np.inf, 0
    for which, row, face in (("closest", scores.iloc[0], "tab:blue"),
                             ("default", default.iloc[0] if len(default) else None, "tab:red")):
        if row is None:
            continue
        m = select_reading(our_means, row).merge(th, on=["test", "algorithm"])
        for alg, part in m.groupby("algorithm"):
            a2.scatter(part["value"], part["mean"], marker=markers.get(alg, "o"), s=36,
                       facecolor=face if which == "closest" else "none", edgecolor=face,
                       label=f"{which} ({row['traversed_metric']}): {algorithm_label(alg)}")
        if which == "closest":
            for _, r in m.iterrows():
                a2.annotate(f"T{int(r.test)}", (r["value"], r["mean"]), fontsize=6,
                            xytext=(3, 2), textcoords="offset points", color=face)
        lo = min(lo, m["value"].min(), m["mean"].min())
        hi = max(hi, m["value"].max(), m["mean"].max())
    a2.plot([lo * 0.8, hi * 1.25], [lo * 0.8, hi * 1.25], "k-", lw=0.8, label="ours = thesis")
    a2.set_xscale("log")
    a2.set_yscale("log")
    a2.set_xlabel("thesis's traversed count (Chapter 5)")
    a2.set_ylabel("our mean count on test-like maps")
    a2.set_title("Per test and algorithm: closest vs default reading", fontsize=10)
    a2.legend(fontsize=7)
    a2.grid(alpha=0.3, which="both")
    fig.tight_layout()
    return fig


def sensitivity_figure(weight_summary: pd.DataFrame, penalty_summary: pd.DataFrame,
                       metrics=("expanded_vs_astar", "suboptimality")):
    """Two rows (w, then the scale of V) x ``metrics`` panels, from :func:`summarize`
    output of :func:`sensitivity` tables (grouped by ``weight`` / ``penalty_scale`` and
    ``algorithm``). The scale of V is drawn on a symmetric-log axis (it includes 0).

    Returns
    -------
    matplotlib Figure
    """
    import matplotlib.pyplot as plt

    metrics = list(metrics)
    fig, axes = plt.subplots(2, len(metrics), figsize=(5 * len(metrics), 7), squeeze=False)
    for i, (summ, x, xlabel) in enumerate(((weight_summary, "weight", "weight w"),
                                           (penalty_summary, "penalty_scale",
                                            "scale of V (1 = the thesis's V)"))):
        for j, m in enumerate(metrics):
            ax = axes[i, j]
            plot_sweep(summ, x, m, ax=ax, legend=(j == 0))
            if m.endswith("_vs_astar"):
                ax.axhline(1.0, color="k", lw=0.8)
                part = summ[summ["metric"] == m]
                if part["ci_high"].max() / max(part["ci_low"].min(), 1e-12) > 4:
                    log_axis(ax)
            if x == "penalty_scale":
                ax.set_xscale("symlog", linthresh=0.01)
                ax.set_xlim(-0.002, summ[x].max() * 1.6)
            ax.axvline(1.0, color="gray", lw=0.8, ls=":")
            ax.set_xlabel(xlabel)
        axes[i, 0].set_title("f = g + w (h(n) + h(p)) [+ V]" if x == "weight" else
                             "V = scale x h(x) / h(start) x rows x cols", fontsize=10,
                             loc="left")
    fig.tight_layout()
    return fig


def admissible_figure(summary: pd.DataFrame, metrics=("expanded_vs_astar", "suboptimality"),
                      settings: Sequence[str] | None = None):
    """Grouped bars with 95 % CIs: x = setting (conventions / heuristic), bars = algorithm,
    one panel per metric. From :func:`summarize` output of :func:`compare_settings`
    grouped by ``setting`` and ``algorithm``.

    Returns
    -------
    matplotlib Figure
    """
    import matplotlib.pyplot as plt

    settings = list(settings) if settings is not None else list(dict.fromkeys(summary["setting"]))
    algs = list(dict.fromkeys(summary["algorithm"]))
    fig, axes = plt.subplots(1, len(metrics), figsize=(5.5 * len(metrics), 4.4), squeeze=False)
    width = 0.8 / len(algs)
    for j, m in enumerate(metrics):
        ax = axes[0, j]
        top = 0.0
        for k, alg in enumerate(algs):
            part = summary[(summary["metric"] == m) & (summary["algorithm"] == alg)]
            part = part.set_index("setting").reindex(settings)
            xs = np.arange(len(settings)) + (k - (len(algs) - 1) / 2) * width
            mean = part["mean"].to_numpy(float)
            hi = part["ci_high"].to_numpy(float)
            err = np.vstack([mean - part["ci_low"].to_numpy(float), hi - mean])
            ax.bar(xs, mean, width, yerr=np.nan_to_num(err), capsize=2.5,
                   error_kw=dict(lw=0.9), color=ALGORITHM_COLORS.get(alg),
                   label=algorithm_label(alg))
            for x_, v, h in zip(xs, mean, hi):
                if np.isfinite(v):
                    y = h if np.isfinite(h) else v
                    ax.text(x_, y, f"{v:.2f}", ha="center", va="bottom", fontsize=6.5,
                            rotation=90)
                    top = max(top, y)
        ax.set_ylim(0, top * 1.18 if top > 0 else 1)
        ax.set_xticks(np.arange(len(settings)),
                      [textwrap.fill(str(lab), 20) for lab in settings], fontsize=8)
        ax.set_ylabel(METRIC_LABELS.get(m, m))
        if m.endswith("_vs_astar"):
            ax.axhline(1.0, color="k", lw=0.8)
        ax.grid(alpha=0.3, axis="y")
    fig.tight_layout(rect=(0, 0, 1, 0.9))
    figure_legend(fig, axes, y=0.99)
    return fig
