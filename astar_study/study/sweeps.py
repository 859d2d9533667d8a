"""Density sweeps and the audit of the thesis's numbers (notebooks 04 and 05).

Two families of helpers live here, so the notebooks stay thin:

* **Sweeps** (:func:`density_sweep`, :func:`summarize_sweep`, :func:`plot_sweep`,
  :func:`sweep_figure`, :func:`conventions_figure`): random maps over obstacle densities and
  sizes with random start and goal pairs. Unsolvable draws are counted
  (``solvable_share``), not redrawn away, and only the solvable ones are searched.
* **Audit** (:func:`summary_audit`, :func:`path_length_check`, :func:`chapter5_instances`,
  :func:`ambiguity_grid`, :func:`reading_means`, :func:`closest_readings`,
  :func:`sensitivity`, :func:`compare_settings` and their figures): which reading of the
  thesis's ambiguities (SPEC.md, "Ambiguities") reproduces its Chapter 5 counts, and how much
  its conclusions depend on w, on the size of V, and on the heuristic being inadmissible.

Every search goes through :func:`astar_study.run_experiment` /
:func:`astar_study.search_many` (one jitted, parallel call per batch).

References
----------
Thesis §4.1-4.5 (the previous improved and the modified A*), Chapter 5 (Tests 1-7 and the
summary claims); N. Sturtevant, "Benchmarks for Grid-Based Pathfinding", IEEE TCIAIG 4(2),
2012 (the Moving AI conventions).
"""

from __future__ import annotations

import itertools
import math
import warnings
from typing import Iterable, Sequence

import numpy as np
from ..lazy import pd
import scipy.stats

from . import paper
from ..batch import search_many
from ..conventions import THESIS, Conventions, as_conventions
from ..errors import AstarStudyError, UnsolvableError
from .experiment import (
    Instance,
    conventions_label,
    progress_bar,
    random_instances,
    run_experiment,
    summarize,
)

__all__ = [
    "ALGORITHM_COLORS",
    "DEFAULT_READING",
    "METRIC_LABELS",
    "READING_KEYS",
    "SWEEP_METRICS",
    "THESIS_ALGORITHMS",
    "TRAVERSED_METRICS",
    "admissible_figure",
    "astar_reference",
    "ambiguity_grid",
    "closest_readings",
    "compare_settings",
    "conventions_figure",
    "density_sweep",
    "draw_pairs",
    "headline_table",
    "path_length_check",
    "plot_sweep",
    "reading_label",
    "reading_means",
    "readings_figure",
    "relative_to",
    "sensitivity",
    "sensitivity_figure",
    "size_label",
    "summarize_sweep",
    "summary_audit",
    "sweep_figure",
    "chapter5_instances",
    "wilson_interval",
]

#: The three algorithms of Chapter 5, in the thesis's column order.
THESIS_ALGORITHMS = ("improved_astar", "modified_astar", "astar")

#: What "traversed" in Chapter 5 may count (SPEC.md): cells closed, distinct cells put in
#: the open list, or every open-list insertion (duplicates of improved entries included).
TRAVERSED_METRICS = ("expanded", "generated", "pushes")

#: The options :func:`ambiguity_grid` enumerates: four of the modified A* / search loop
#: (:func:`astar_study.search`) and two conventions (:class:`astar_study.Conventions`).
READING_KEYS = ("optimal_child", "compare", "reopen", "penalty_on_update", "goal_test",
                "tie_break")

#: The package's defaults for those options (the THESIS preset and ``search``'s defaults).
DEFAULT_READING = dict(optimal_child="min_h", compare="g", reopen=True,
                       penalty_on_update=False, goal_test="generate", tie_break="fifo")

#: Metrics of the density sweep, in panel order (``solvable`` is the share of draws).
SWEEP_METRICS = ("expanded", "generated", "suboptimality", "time_s", "solvable")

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

_ALGORITHM_NAMES = {
    "astar": "A*",
    "improved_astar": "previous improved A*",
    "modified_astar": "modified A*",
    "weighted_astar": "weighted A*",
    "weighted_astar_w2": "weighted A* (w = 2)",
    "dijkstra": "Dijkstra",
    "(all draws)": "all draws",
}

#: The sweep's rows are keyed on these columns (one random draw of map, start and goal).
_DRAW_KEYS = ["conventions", "size", "density", "pair"]


# --- sweeps --------------------------------------------------------------------------------


def size_label(rows: int, cols: int) -> str:
    """``"20x20"``: the ``size`` column of a sweep (rows x columns)."""
    return f"{int(rows)}x{int(cols)}"


def _as_shape(size) -> tuple[int, int]:
    try:
        rows, cols = (int(v) for v in size)
    except (TypeError, ValueError):
        raise AstarStudyError(f"a size must be (rows, cols), got {size!r}") from None
    if rows < 1 or cols < 1 or rows * cols < 2:
        raise AstarStudyError(f"a size needs at least two cells, got {(rows, cols)}")
    return rows, cols


def _base_seed(seed: int, shape, density: float) -> int:
    """A seed for one (size, density) cell of a sweep, independent of the conventions
    (so every preset searches the same draws) and of the other cells."""
    ss = np.random.SeedSequence([int(seed), int(shape[0]), int(shape[1]),
                                 int(round(float(density) * 10_000))])
    return int(ss.generate_state(1, np.uint32)[0])


def draw_pairs(shape, density: float, n_pairs: int, seed: int = 0) -> list[Instance]:
    """Random (map, start, goal) draws of one size and density, solvable or not.

    Each draw is :func:`astar_study.random_instances` with ``random_endpoints=True`` and
    ``solvable=False``: exactly ``round(density * rows * cols)`` obstacles (give or take the
    corner cell, which is redrawn), then start and goal uniform among the free cells. Draws
    with start == goal are skipped (and replaced), since they say nothing about a search.

    Parameters
    ----------
    shape : tuple of int
        (rows, cols).
    density : float
        Obstacle share, 0 <= density < 1.
    n_pairs : int
        Draws wanted.
    seed : int
        Master seed; the draws of one (shape, density) do not depend on other cells of a
        sweep, nor on the conventions.

    Returns
    -------
    list of Instance
        Named ``"<rows>x<cols>-d<density>-<k>"``, with meta ``pair`` (0..n_pairs-1),
        ``seed``, ``density``, ``rows``, ``cols``, ``draws``, ``size``.

    Examples
    --------
    >>> pairs = draw_pairs((10, 10), 0.2, 3, seed=1)
    >>> [p.meta["pair"] for p in pairs], pairs[0].grid.shape
    ([0, 1, 2], (10, 10))
    """
    rows, cols = _as_shape(shape)
    density = float(density)
    if not 0.0 <= density < 1.0:
        raise AstarStudyError(f"density must be in [0, 1), got {density}")
    n_pairs = int(n_pairs)
    if n_pairs < 1:
        raise AstarStudyError(f"n_pairs must be >= 1, got {n_pairs}")
    base = _base_seed(seed, (rows, cols), density)
    out: list[Instance] = []
    k = 0
    while len(out) < n_pairs:
        if k > 100 * n_pairs + 100:
            raise AstarStudyError(
                f"could not draw {n_pairs} distinct start/goal pairs on {rows}x{cols} at "
                f"density {density}; the map has too few free cells"
            )
        inst = random_instances((rows, cols), density, [base * 4096 + k], solvable=False,
                                random_endpoints=True)[0]
        k += 1
        if tuple(inst.start) == tuple(inst.goal):
            continue
        pair = len(out)
        out.append(Instance(f"{size_label(rows, cols)}-d{density:.3f}-{pair}", inst.grid,
                            inst.start, inst.goal,
                            dict(inst.meta, pair=pair, size=size_label(rows, cols))))
    return out


def _conventions_list(conventions) -> list[Conventions]:
    if isinstance(conventions, (str, Conventions)):
        return [as_conventions(conventions)]
    out = [as_conventions(c) for c in conventions]
    if not out:
        raise AstarStudyError("no conventions given")
    return out


def density_sweep(
    sizes,
    densities,
    n_pairs: int,
    algorithms,
    conventions,
    seed: int = 0,
    repeats: int = 3,
    timing: bool = True,
    progress: bool = True,
) -> pd.DataFrame:
    """Search random maps over sizes and obstacle densities with random start/goal pairs.

    For every size and density, ``n_pairs`` (map, start, goal) draws are made
    (:func:`draw_pairs`, the same draws for every conventions preset). Under each
    conventions value, the draws whose goal is reachable are searched with every algorithm
    (:func:`astar_study.run_experiment`: batched, with the optimum from Dijkstra and the
    kernel-timed ``time_s``); the unsolvable ones are kept as rows with ``solvable=False``
    and NaN metrics, so the share of solvable draws is part of the result.

    Parameters
    ----------
    sizes : sequence of (rows, cols)
    densities : sequence of float
        Obstacle shares in [0, 1).
    n_pairs : int
        Draws per size and density.
    algorithms : sequence
        As for :func:`astar_study.run_experiment` (names, dicts or AlgorithmSpec).
    conventions : str, Conventions, or a sequence of them
        E.g. ``["thesis", "movingai"]``; one block of rows each.
    seed : int
        Master seed.
    repeats : int
        Timing repeats (median), see :func:`astar_study.time_query`.
    timing : bool
        Measure ``time_s`` (NaN otherwise).
    progress : bool
        A tqdm bar over the (conventions, size, density) cells.

    Returns
    -------
    pandas.DataFrame
        One row per conventions x size x density x draw x algorithm. Columns: ``size``
        (``"20x20"``), ``rows``, ``cols``, ``density``, ``pair``, ``seed``, ``draws``,
        ``solvable`` (bool: the goal is reachable under these conventions),
        ``solvable_share`` (share of the ``n_pairs`` draws of this conventions x size x
        density that were solvable), ``n_draws`` and then the columns of
        :func:`astar_study.run_experiment` (``instance``, ``algorithm``, ..., ``found``,
        ``cost``, ``moves``, ``expanded``, ``generated``, ``pushes``, ``optimum``,
        ``suboptimality``, ``time_s``; NaN where ``solvable`` is False).

    Examples
    --------
    >>> df = density_sweep([(10, 10)], [0.0, 0.3], 4, ["astar"], "thesis", timing=False,
    ...                    progress=False)
    >>> len(df), float(df[df.density == 0.0].solvable_share.iloc[0])
    (8, 1.0)
    """
    shapes = [_as_shape(s) for s in sizes]
    dens = [float(d) for d in densities]
    if not shapes or not dens:
        raise AstarStudyError("give at least one size and one density")
    convs = _conventions_list(conventions)
    labels = [conventions_label(c) for c in convs]
    if len(set(labels)) != len(labels):
        raise AstarStudyError(f"conventions must differ, got {labels}")
    draws = {(shape, d): draw_pairs(shape, d, n_pairs, seed) for shape in shapes for d in dens}
    cells = [(c, shape, d) for c in convs for shape in shapes for d in dens]
    bar = progress_bar(len(cells), progress, unit="it")
    frames = []
    try:
        for conv, shape, d in cells:
            insts = draws[(shape, d)]
            ok = search_many([i.grid for i in insts], [i.start for i in insts],
                             [i.goal for i in insts], "bfs", conv).found
            solvable = [i for i, f in zip(insts, ok) if f]
            searched = run_experiment(solvable, algorithms, conv, repeats=repeats,
                                      timing=timing, optimum=True, progress=False)
            algs = list(dict.fromkeys(searched["algorithm"])) if len(searched) else [
                _label_of(a) for a in algorithms]
            names = dict(zip(algs, searched.drop_duplicates("algorithm")["algorithm_name"])) \
                if len(searched) else {a: a for a in algs}
            missing = []
            for inst, found in zip(insts, ok):
                if found:
                    continue
                for a in algs:
                    row = dict(inst.meta)
                    row.update(instance=inst.name, algorithm=a,
                               algorithm_name=names.get(a, a),
                               conventions=conventions_label(conv), found=False)
                    missing.append(row)
            part = pd.concat([searched, pd.DataFrame(missing)], ignore_index=True) \
                if missing else searched.copy()
            rank = {a: k for k, a in enumerate(algs)}
            part = part.assign(_a=part["algorithm"].map(rank)).sort_values(
                ["_a", "pair"], kind="stable").drop(columns="_a")
            part["solvable"] = part["instance"].map(
                {i.name: bool(f) for i, f in zip(insts, ok)}).astype(bool)
            part["solvable_share"] = float(np.mean(ok))
            part["n_draws"] = len(insts)
            frames.append(part)
            bar.update(1)
    finally:
        bar.close()
    df = pd.concat(frames, ignore_index=True)
    for col in ("moves", "expanded", "generated", "pushes", "reopened"):
        df[col] = df[col].astype(float)
    df.loc[~df["solvable"], "moves"] = np.nan
    df["found"] = df["found"].astype(bool)
    for col in ("rows", "cols", "pair", "seed", "draws", "n_draws"):
        df[col] = df[col].astype(np.int64)
    first = ["conventions", "size", "rows", "cols", "density", "pair", "seed", "draws",
             "solvable", "solvable_share", "n_draws"]
    rest = [c for c in df.columns if c not in first]
    return df[first + rest]
    return df


def _label_of(spec) -> str:
    if isinstance(spec, str):
        return spec
    if isinstance(spec, dict):
        return str(spec.get("label", spec.get("algorithm")))
    return str(getattr(spec, "label", spec))


def wilson_interval(successes: int, n: int, ci: float = 0.95) -> tuple[float, float]:
    """Wilson score interval of a proportion (sensible at 0 % and 100 %, unlike t).

    Examples
    --------
    >>> lo, hi = wilson_interval(0, 20)
    >>> lo, round(hi, 3)
    (0.0, 0.161)
    """
    if n <= 0:
        return math.nan, math.nan
    z = scipy.stats.norm.ppf(0.5 + ci / 2)
    p = successes / n
    den = 1 + z * z / n
    centre = (p + z * z / (2 * n)) / den
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / den
    lo = 0.0 if successes <= 0 else max(0.0, centre - half)
    hi = 1.0 if successes >= n else min(1.0, centre + half)
    return lo, hi


def summarize_sweep(
    df: pd.DataFrame,
    metrics=("expanded", "generated", "pushes", "suboptimality", "time_s", "moves"),
    by=("conventions", "size", "density", "algorithm"),
    ci: float = 0.95,
    method: str = "t",
) -> pd.DataFrame:
    """Summaries of a :func:`density_sweep` table, plus the share of solvable draws.

    The metrics are summarized over the solvable draws (:func:`astar_study.summarize`,
    long format). The share of solvable draws gets rows with ``metric="solvable"`` and
    ``algorithm="(all draws)"``, with a Wilson interval (a t interval collapses at 0 % and
    100 %).

    Returns
    -------
    DataFrame
        Columns ``*by, metric, n, mean, std, median, ci_low, ci_high``.
    """
    by = list(by)
    solved = df[df["solvable"]]
    out = summarize(solved, by=by, metrics=list(metrics), ci=ci, method=method)
    keys = [k for k in by if k != "algorithm"]
    one = df.drop_duplicates(keys + ["pair"])
    rows = []
    for key, grp in one.groupby(keys, sort=False):
        key = key if isinstance(key, tuple) else (key,)
        n = len(grp)
        s = int(grp["solvable"].sum())
        lo, hi = wilson_interval(s, n, ci)
        row = dict(zip(keys, key))
        if "algorithm" in by:
            row["algorithm"] = "(all draws)"
        row.update(metric="solvable", n=n, mean=s / n, std=float(grp["solvable"].std(ddof=1))
                   if n > 1 else math.nan, median=float(np.median(grp["solvable"])),
                   ci_low=lo, ci_high=hi)
        rows.append(row)
    return pd.concat([out, pd.DataFrame(rows)], ignore_index=True)


def relative_to(
    df: pd.DataFrame,
    baseline: str = "astar",
    metrics=("expanded", "generated", "time_s"),
    keys=("conventions", "instance"),
) -> pd.DataFrame:
    """Add ``<metric>_vs_<baseline>``: each row's value over the baseline's on the same
    instance (paired ratios: the fair way to average counts across maps of unequal size).

    Parameters
    ----------
    df : DataFrame
        Rows of several algorithms on the same instances (``algorithm`` column).
    baseline : str
        The ``algorithm`` label to divide by; its rows must be unique per ``keys``.
    metrics : sequence of str
    keys : sequence of str
        Columns that identify one instance (and its setting).

    Returns
    -------
    DataFrame
        A copy with the ratio columns (NaN where either value is missing or the baseline's
        is 0).
    """
    keys = list(keys)
    missing = [c for c in keys + list(metrics) + ["algorithm"] if c not in df.columns]
    if missing:
        raise AstarStudyError(f"columns {missing} not in the table")
    base = df[df["algorithm"] == baseline]
    if base.empty:
        raise AstarStudyError(f"no rows of the baseline {baseline!r}; have "
                              f"{sorted(df['algorithm'].unique())}")
    if base.duplicated(keys).any():
        raise AstarStudyError(f"baseline rows repeat a {keys} key; pass keys that identify "
                              "one instance")
    base = base.set_index(keys)[list(metrics)].astype(float)
    base.columns = [f"_{m}_base" for m in metrics]
    out = df.join(base, on=keys)
    for m in metrics:
        b = out[f"_{m}_base"].where(out[f"_{m}_base"] != 0)
        out[f"{m}_vs_{baseline}"] = out[m].astype(float) / b
    return out.drop(columns=[f"_{m}_base" for m in metrics])


def _pretty(name) -> str:
    return _ALGORITHM_NAMES.get(name, str(name))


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
                    label=label_format.format(hue=_pretty(hv), style=sv))
            ax.fill_between(xs, part["ci_low"].to_numpy(float) * scale,
                            part["ci_high"].to_numpy(float) * scale, color=color,
                            alpha=0.18, lw=0)
    ax.set_xlabel(x.replace("_", " "))
    ax.set_ylabel(ylabel if ylabel is not None else METRIC_LABELS.get(metric, metric))
    ax.grid(alpha=0.3)
    if legend:
        ax.legend(fontsize=8)
    return ax


_LOG_METRICS = {"expanded", "generated", "pushes", "time_s"}

_LEGEND_ORDER = ["A*", "previous improved A*", "modified A*", "weighted A*", "all draws"]


def _log_axis(ax):
    """A log y axis with plain tick labels (12, 50, 200 rather than 1.2 x 10^1)."""
    from matplotlib.ticker import FuncFormatter, LogLocator

    ax.set_yscale("log")
    fmt = FuncFormatter(lambda v, _: f"{v:g}")
    ax.yaxis.set_major_formatter(fmt)
    ax.yaxis.set_minor_locator(LogLocator(subs=(2, 3, 5)))
    ax.yaxis.set_minor_formatter(fmt)
    ax.tick_params(axis="y", which="minor", labelsize=7)


def _figure_legend(fig, axes, ncol=None, y=0.965):
    """One legend for the figure, in a fixed order (A*, previous improved, modified...)."""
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
                _log_axis(ax)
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
    _figure_legend(fig, axes, y=1 - 0.3 / fig.get_figheight())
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
    rows = [(s_rel, ratio, f"expanded / {_pretty(baseline)} expanded"),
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
                _log_axis(ax)
            if m == "solvable":
                ax.set_ylim(-0.03, 1.03)
            if i == 0:
                ax.set_title(size)
            ax.set_xlabel("obstacle density" if i == len(rows) - 1 else "")
    fig.suptitle(f"{conventions[0].upper()} (solid) vs {conventions[1].upper()} (dashed): "
                 "mean, 95 % CI", y=0.995)
    fig.tight_layout(rect=(0, 0, 1, 1 - 0.8 / fig.get_figheight()))
    _figure_legend(fig, axes, ncol=4, y=1 - 0.3 / fig.get_figheight())
    return fig


def headline_table(df: pd.DataFrame, by=("conventions", "size", "algorithm"),
                   baseline: str = "astar", densities=None, method: str = "t") -> pd.DataFrame:
    """One line per conventions x size x algorithm of a :func:`density_sweep`: paired
    expansion and time ratios to the baseline, cost over the optimum, pooled over the
    solvable draws of the chosen densities.

    Parameters
    ----------
    df : DataFrame
        :func:`density_sweep` output.
    by : sequence of str
    baseline : str
    densities : sequence of float, optional
        Keep only these densities (default all).
    method : {"t", "bootstrap"}

    Returns
    -------
    DataFrame
        Index ``by``; columns ``<metric>`` (mean) and ``<metric>_ci`` ("[lo, hi]" text) for
        ``expanded_vs_<baseline>``, ``time_s_vs_<baseline>``, ``suboptimality``, and ``n``.
    """
    sub = df[df["solvable"]]
    if densities is not None:
        sub = sub[np.isin(np.round(sub["density"], 6), np.round(list(densities), 6))]
    rel = relative_to(sub, baseline, metrics=("expanded", "time_s"))
    metrics = [f"expanded_vs_{baseline}", f"time_s_vs_{baseline}", "suboptimality"]
    s = summarize(rel, by=list(by), metrics=metrics, method=method)
    # float noise (an optimal octile path summed in another order: 1e-17) is not a finding
    s[["mean", "ci_low", "ci_high"]] = s[["mean", "ci_low", "ci_high"]].round(12)
    wide = s.pivot_table(index=list(by), columns="metric", values="mean", sort=False)[metrics]
    for m in metrics:
        part = s[s["metric"] == m].set_index(list(by))
        wide[f"{m}_ci"] = [f"[{lo:.3g}, {hi:.3g}]" for lo, hi in
                           zip(part.loc[wide.index, "ci_low"], part.loc[wide.index, "ci_high"])]
    wide["n"] = s[s["metric"] == metrics[-1]].set_index(list(by)).loc[wide.index, "n"]
    wide.columns.name = None
    return wide[[c for m in metrics for c in (m, f"{m}_ci")] + ["n"]]


# --- audit: the thesis's own tables --------------------------------------------------------


def summary_audit() -> pd.DataFrame:
    """The thesis's summary claims beside their recomputation from its own tables.

    The tables are taken as printed, with each likely typo corrected alone, and with both
    (``data/paper/README.md``): Test 1 modified time 0.00000131 -> 0.0000131, Test 5 A*
    time 0.000259 -> 0.0000259. Each variant is averaged three ways
    (:func:`astar_study.paper.recompute_summary`).

    Returns
    -------
    DataFrame
        Long: ``quantity``, ``baseline``, ``variant`` (``"as printed"``, ``"Test 1 fixed"``,
        ``"Test 5 fixed"``, ``"both fixed"``), ``method``, ``value`` (signed percent, or
        moves / cells / seconds for ``mean_difference``), ``unit``, ``claim`` (the printed
        claim, signed), ``claim_minus_value``.

    References
    ----------
    Thesis, Chapter 5 (Tests 1-7 and "Based on these 7 cases ...").
    """
    long = paper.chapter5()
    fixes = long[long["likely_value"].notna()]
    variants = {"as printed": [], "both fixed": list(fixes.index)}
    for idx, row in fixes.iterrows():
        variants[f"Test {int(row.test)} fixed"] = [idx]
    claims = paper.summary_claims().set_index(["quantity", "baseline"])["signed_percent"]
    frames = []
    for name in ("as printed", *sorted(k for k in variants if k.startswith("Test")),
                 "both fixed"):
        tab = long.copy()
        idx = variants[name]
        tab.loc[idx, "value"] = tab.loc[idx, "likely_value"]
        wide = tab.pivot_table(index=["test", "package_algorithm"], columns="metric",
                               values="value", aggfunc="first").reset_index()
        r = paper.recompute_summary(wide, method=list(paper.SUMMARY_METHODS))
        r.insert(2, "variant", name)
        frames.append(r)
    out = pd.concat(frames, ignore_index=True)
    out["claim"] = [claims.get((q, b), np.nan) for q, b in zip(out.quantity, out.baseline)]
    out["claim_minus_value"] = out["claim"] - out["value"]
    return out


def chapter5_instances(
    n_maps: int,
    conventions="thesis",
    seed: int = 0,
    tests: Iterable[int] | None = None,
    on_unsolvable: str = "skip",
) -> list[Instance]:
    """Random maps like the seven Chapter 5 tests: each test's size, density, start and
    goal (:func:`astar_study.paper.chapter5`, 0-based, as printed), solvable under
    ``conventions``.

    Parameters
    ----------
    n_maps : int
        Maps per test.
    conventions : str or Conventions
        For the solvability test (corner cutting decides it).
    seed : int
        Map ``k`` of test ``t`` uses seed ``seed * 100_000 + t * 1000 + k``, so the maps
        are the same whatever the other tests or ``n_maps``.
    tests : iterable of int, optional
        Default all seven.
    on_unsolvable : {"skip", "raise"}
        A test with no solvable map in 1000 draws (Test 6, 56 %, without corner cutting) is
        left out with a warning, or raises :class:`astar_study.UnsolvableError`.

    Returns
    -------
    list of Instance
        Meta: ``test``, ``seed``, ``density``, ``rows``, ``cols``, ``draws``.
    """
    if on_unsolvable not in ("skip", "raise"):
        raise AstarStudyError(f"on_unsolvable must be 'skip' or 'raise', got {on_unsolvable!r}")
    conv = as_conventions(conventions)
    spec = paper.chapter5_wide().drop_duplicates("test").set_index("test")
    tests = list(spec.index) if tests is None else [int(t) for t in tests]
    out: list[Instance] = []
    for t in tests:
        r = spec.loc[t]
        seeds = [int(seed) * 100_000 + int(t) * 1000 + k for k in range(int(n_maps))]
        try:
            out += random_instances((int(r.rows), int(r.cols)), float(r.density), seeds,
                                    (int(r.start_row), int(r.start_col)),
                                    (int(r.goal_row), int(r.goal_col)), conv, True,
                                    name=f"test{t}", test=int(t))
        except UnsolvableError as exc:
            if on_unsolvable == "raise":
                raise
            warnings.warn(f"Test {t} left out under {conventions_label(conv)}: {exc}",
                          stacklevel=2)
    return out


def path_length_check(runs: pd.DataFrame) -> pd.DataFrame:
    """Printed Chapter 5 path lengths against the minimum number of moves.

    Parameters
    ----------
    runs : DataFrame
        :func:`astar_study.run_experiment` rows on :func:`chapter5_instances` under unit step
        costs (THESIS), with the ``test`` column and ``optimum`` (= minimum moves there).

    Returns
    -------
    DataFrame
        One row per test x algorithm: ``test``, ``algorithm`` (package name),
        ``printed`` (the thesis's path length), ``chebyshev`` (the lower bound on moves
        from start to goal on any map), ``min_moves_min`` / ``min_moves_mean`` (the fewest
        moves on our maps, over maps), ``moves_mean`` (our algorithm's mean moves),
        ``printed_minus_moves`` (printed - our mean moves), ``below_bound`` (printed <
        Chebyshev bound: cannot be a number of moves), ``below_bound_as_moves_minus_1``
        (printed + 1 < bound: not even "moves - 1" fits).
    """
    need = ["test", "algorithm_name", "moves", "optimum"]
    missing = [c for c in need if c not in runs.columns]
    if missing:
        raise AstarStudyError(f"runs lacks the columns {missing}")
    wide = paper.chapter5_wide()
    rows = []
    for _, r in wide.iterrows():
        sel = runs[(runs["test"] == r.test) & (runs["algorithm_name"] == r.package_algorithm)]
        sel = sel[sel["moves"] >= 0]
        cheb = max(abs(r.start_row - r.goal_row), abs(r.start_col - r.goal_col))
        rows.append(dict(
            test=int(r.test), algorithm=r.package_algorithm, printed=float(r.path_length),
            chebyshev=int(cheb), maps=len(sel),
            min_moves_min=float(sel["optimum"].min()) if len(sel) else np.nan,
            min_moves_mean=float(sel["optimum"].mean()) if len(sel) else np.nan,
            moves_mean=float(sel["moves"].mean()) if len(sel) else np.nan,
        ))
    out = pd.DataFrame(rows)
    out["printed_minus_moves"] = out["printed"] - out["moves_mean"]
    out["below_bound"] = out["printed"] < out["chebyshev"]
    out["below_bound_as_moves_minus_1"] = out["printed"] + 1 < out["chebyshev"]
    return out


def astar_reference(instances: Sequence[Instance],
                    candidates=(("our A*, THESIS", "astar", "thesis"),
                                ("Dijkstra, THESIS", "dijkstra", "thesis"),
                                ("Dijkstra, MOVINGAI", "dijkstra", "movingai"))) -> pd.DataFrame:
    """The thesis's A* "traversed" counts beside searches that ignore the heuristic.

    Its A* counts are close to the number of free cells (Test 1: 388 = 400 - 12
    obstacles), i.e. to what an uninformed search touches. This table puts, per test, the
    thesis's A* value beside our mean counts of each candidate on the same maps, and the
    number of free cells.

    Parameters
    ----------
    instances : sequence of Instance
        :func:`chapter5_instances` (meta ``test``).
    candidates : sequence of (label, algorithm, conventions)

    Returns
    -------
    DataFrame
        One row per test x candidate x count (``expanded``, ``generated``, and
        ``free cells``): ``test``, ``candidate``, ``count``, ``mean``, ``thesis_astar``,
        ``log_ratio`` (ln(mean / thesis)).
    """
    insts = list(instances)
    th = _thesis_traversed()
    th = th[th["algorithm"] == "astar"].set_index("test")["value"]
    tests = np.array([i.meta["test"] for i in insts])
    free = pd.Series([float((~np.asarray(i.grid, bool)).sum()) for i in insts])
    free = free.groupby(tests).mean()
    rows = [dict(test=int(t), candidate="free cells", count="free cells", mean=float(v))
            for t, v in free.items()]
    for label, alg, conv in candidates:
        df = run_experiment(insts, [alg], conv, timing=False, optimum=False, progress=False)
        for count in ("expanded", "generated"):
            for t, v in df.groupby("test")[count].mean().items():
                rows.append(dict(test=int(t), candidate=label, count=count, mean=float(v)))
    out = pd.DataFrame(rows)
    out["thesis_astar"] = out["test"].map(th)
    out["log_ratio"] = np.log(out["mean"] / out["thesis_astar"])
    return out


# --- audit: which reading of the ambiguities -----------------------------------------------


def reading_label(reading) -> str:
    """A compact name of one reading, e.g. ``"min_h | cmp g | reopen | V new | generate |
    fifo"`` (+ ``" | expanded"`` when it has a ``traversed_metric``)."""
    r = dict(reading)
    parts = [str(r["optimal_child"]), f"cmp {r['compare']}",
             "reopen" if _truthy(r["reopen"]) else "no reopen",
             "V upd" if _truthy(r["penalty_on_update"]) else "V new",
             str(r["goal_test"]), str(r["tie_break"])]
    if "traversed_metric" in r:
        parts.append(str(r["traversed_metric"]))
    return " | ".join(parts)


def _truthy(v) -> bool:
    if isinstance(v, str):
        return v.lower() in ("true", "1", "yes")
    return bool(v)


def _counts(grids, starts, goals, algorithm, conv, weight=1.0, **options):
    """Counts of a batch, cycles included: a parent cycle (compare="f") leaves valid
    counts, only the path cannot be read back, so such queries are flagged, not raised."""
    b = search_many(list(grids), starts, goals, algorithm, conv, weight, on_cycle="flag",
                    **options)
    found = b.found
    return dict(found=found, cycle=b.cycle, moves=b.moves, cost=b.cost, expanded=b.expanded,
                generated=b.generated, pushes=b.pushes, reopened=b.reopened)


def ambiguity_grid(
    instances: Sequence[Instance],
    algorithms: Sequence[str] = THESIS_ALGORITHMS,
    base: Conventions | str = THESIS,
    *,
    optimal_child: Sequence[str] = ("min_h", "min_f", "min_h_any"),
    compare: Sequence[str] = ("g", "f"),
    reopen: Sequence[bool] = (True, False),
    penalty_on_update: Sequence[bool] = (False, True),
    goal_test: Sequence[str] = ("generate", "expand"),
    tie_break: Sequence[str] = ("fifo", "lifo", "larger_g", "smaller_h"),
    progress: bool = True,
) -> pd.DataFrame:
    """Run every reading of the thesis's ambiguities (SPEC.md) on the same instances.

    A reading is one value of each of :data:`READING_KEYS`. ``optimal_child`` and
    ``penalty_on_update`` change only the modified A*; for the other algorithms one run
    serves every value of them (the rows are repeated, so every reading has all
    algorithms). What "traversed" counts is the third axis; every row carries all three
    counts (:data:`TRAVERSED_METRICS`) and :func:`reading_means` puts it in long form.

    Parameters
    ----------
    instances : sequence of Instance
        E.g. :func:`chapter5_instances` (meta ``test``).
    algorithms : sequence of str
        Package algorithm names.
    base : Conventions or str
        The other conventions (8 neighbours, unit steps, Manhattan h, corner cutting of
        THESIS by default); ``goal_test`` and ``tie_break`` are replaced per reading.
    optimal_child, compare, reopen, penalty_on_update, goal_test, tie_break : sequences
        The values to enumerate (default: all the package offers).
    progress : bool

    Returns
    -------
    DataFrame
        One row per reading x instance x algorithm: the :data:`READING_KEYS`, the
        instance's meta (e.g. ``test``, ``seed``), ``instance``, ``algorithm``, ``found``,
        ``cycle`` (compare="f" only: the parents form a cycle, the counts are kept, no
        path), ``moves``, ``expanded``, ``generated``, ``pushes``, ``reopened``.
    """
    base = as_conventions(base)
    insts = list(instances)
    if not insts:
        raise AstarStudyError("no instances given")
    grids = [np.ascontiguousarray(i.grid, dtype=bool) for i in insts]
    starts = [tuple(i.start) for i in insts]
    goals = [tuple(i.goal) for i in insts]
    meta = pd.DataFrame([dict(i.meta, instance=i.name) for i in insts])
    outer = list(itertools.product(goal_test, tie_break, compare, reopen))
    inner = list(itertools.product(optimal_child, penalty_on_update))
    bar = progress_bar(len(outer), progress, unit="it")
    frames = []
    try:
        for gt, tb, cmp_, ro in outer:
            conv = base.replace(goal_test=gt, tie_break=tb)
            for alg in algorithms:
                variants = inner if alg == "modified_astar" else [None]
                for var in variants:
                    opts = dict(compare=cmp_, reopen=bool(ro))
                    if var is not None:
                        opts.update(optimal_child=var[0], penalty_on_update=bool(var[1]))
                    c = _counts(grids, starts, goals, alg, conv, **opts)
                    part = meta.copy()
                    part["algorithm"] = alg
                    for k, v in c.items():
                        part[k] = v
                    targets = [var] if var is not None else inner
                    for oc, pu in targets:
                        p = part.copy()
                        p.insert(0, "optimal_child", oc)
                        p.insert(1, "compare", cmp_)
                        p.insert(2, "reopen", bool(ro))
                        p.insert(3, "penalty_on_update", bool(pu))
                        p.insert(4, "goal_test", gt)
                        p.insert(5, "tie_break", tb)
                        frames.append(p)
            bar.update(1)
    finally:
        bar.close()
    return pd.concat(frames, ignore_index=True)


def reading_means(grid: pd.DataFrame, by=("test",)) -> pd.DataFrame:
    """Mean counts per reading x traversed metric x test x algorithm (long format).

    Parameters
    ----------
    grid : DataFrame
        :func:`ambiguity_grid` output.
    by : sequence of str
        The comparison units (the Chapter 5 tests).

    Returns
    -------
    DataFrame
        Columns :data:`READING_KEYS`, ``traversed_metric`` (``expanded``, ``generated``,
        ``pushes``), ``*by``, ``algorithm``, ``mean``, ``n`` (maps), ``cycles`` (maps whose
        parents formed a cycle).
    """
    keys = list(READING_KEYS) + list(by) + ["algorithm"]
    g = grid.groupby(keys, sort=False)
    means = g[list(TRAVERSED_METRICS)].mean().reset_index()
    extra = g.agg(n=("instance", "size"), cycles=("cycle", "sum")).reset_index()
    means = means.merge(extra, on=keys)
    long = means.melt(id_vars=keys + ["n", "cycles"], value_vars=list(TRAVERSED_METRICS),
                      var_name="traversed_metric", value_name="mean")
    cols = list(READING_KEYS) + ["traversed_metric"] + list(by) + ["algorithm", "mean", "n",
                                                                  "cycles"]
    return long[cols]


def _thesis_traversed() -> pd.DataFrame:
    c5 = paper.chapter5()
    t = c5[c5["metric"] == "traversed"]
    return pd.DataFrame({"test": t["test"].to_numpy(), "algorithm":
                         t["package_algorithm"].to_numpy(), "value": t["value"].to_numpy()})


def closest_readings(our_means: pd.DataFrame, thesis_values: pd.DataFrame | None = None,
                     by=("test",)) -> pd.DataFrame:
    """Score every reading by its distance to the thesis's Chapter 5 counts; ranked.

    The distance of a reading (the :data:`READING_KEYS` plus the ``traversed_metric``) is
    the **mean absolute log ratio** over the cells it shares with the thesis (seven tests x
    three algorithms)::

        d = mean_i | ln(ours_i / thesis_i) |

    so d = ln 2 = 0.69 means "a factor 2 off, on average", in either direction, and a cell
    of 1000 counts as much as a cell of 70. Also given: ``factor`` = exp(d); ``bias`` =
    exp(mean ln ratio) (> 1: ours larger); ``mean_rel_error`` = mean |ours - thesis| /
    thesis; ``max_abs_log``; and ``ratio_distance``, the same log distance on the ratios
    modified / A* and previous / A* within each test (a reading can get the thesis's
    *relative* savings right with the wrong scale, or the reverse).

    Parameters
    ----------
    our_means : DataFrame
        :func:`reading_means` output.
    thesis_values : DataFrame, optional
        Columns ``*by``, ``algorithm`` (package names), ``value``; default the Chapter 5
        "traversed" counts.
    by : sequence of str

    Returns
    -------
    DataFrame
        One row per reading: :data:`READING_KEYS`, ``traversed_metric``, ``distance``,
        ``factor``, ``bias``, ``mean_rel_error``, ``max_abs_log``, ``ratio_distance``,
        ``cells``, ``cycles``, ``is_default`` (the package defaults,
        :data:`DEFAULT_READING`), ``label``, ``rank`` (1 = closest).

    Examples
    --------
    >>> import pandas as pd
    >>> th = pd.DataFrame({"test": [1, 1], "algorithm": ["astar", "modified_astar"],
    ...                    "value": [100.0, 50.0]})
    >>> ours = pd.DataFrame([dict(DEFAULT_READING, traversed_metric="expanded", test=1,
    ...                           algorithm=a, mean=v, n=1, cycles=0)
    ...                      for a, v in [("astar", 200.0), ("modified_astar", 100.0)]])
    >>> r = closest_readings(ours, th)
    >>> round(float(r.distance.iloc[0]), 4), round(float(r.ratio_distance.iloc[0]), 4)
    (0.6931, 0.0)
    """
    by = list(by)
    th = _thesis_traversed() if thesis_values is None else thesis_values
    need = by + ["algorithm", "value"]
    missing = [c for c in need if c not in th.columns]
    if missing:
        raise AstarStudyError(f"thesis_values lacks the columns {missing}")
    reading = list(READING_KEYS) + ["traversed_metric"]
    missing = [c for c in reading + by + ["algorithm", "mean"] if c not in our_means.columns]
    if missing:
        raise AstarStudyError(f"our_means lacks the columns {missing}; pass reading_means(...)")
    m = our_means.merge(th[need], on=by + ["algorithm"], how="inner")
    if m.empty:
        raise AstarStudyError("no (test, algorithm) in common between ours and the thesis")
    m = m[(m["mean"] > 0) & (m["value"] > 0)].copy()
    m["log_ratio"] = np.log(m["mean"] / m["value"])
    m["abs_log"] = m["log_ratio"].abs()
    m["rel_err"] = (m["mean"] - m["value"]).abs() / m["value"]
    if "cycles" not in m:
        m["cycles"] = 0
    g = m.groupby(reading, sort=False)
    out = g.agg(distance=("abs_log", "mean"), mean_log=("log_ratio", "mean"),
                mean_rel_error=("rel_err", "mean"), max_abs_log=("abs_log", "max"),
                cells=("abs_log", "size"), cycles=("cycles", "sum")).reset_index()
    out["factor"] = np.exp(out["distance"])
    out["bias"] = np.exp(out["mean_log"])
    # relative savings: each algorithm over A* in the same test, ours vs the thesis's
    base = m[m["algorithm"] == "astar"][reading + by + ["mean", "value"]]
    rel = m[m["algorithm"] != "astar"].merge(base, on=reading + by, suffixes=("", "_astar"))
    if len(rel):
        rel["rd"] = np.abs(np.log(rel["mean"] / rel["mean_astar"])
                           - np.log(rel["value"] / rel["value_astar"]))
        rd = rel.groupby(reading, sort=False)["rd"].mean().rename("ratio_distance")
        out = out.merge(rd.reset_index(), on=reading, how="left")
    else:
        out["ratio_distance"] = np.nan
    out["is_default"] = np.logical_and.reduce(
        [out[k].map(_norm) == _norm(v) for k, v in DEFAULT_READING.items()])
    out["label"] = [reading_label(r) for r in out[reading].to_dict("records")]
    out = out.sort_values(["distance", "ratio_distance"], kind="stable").reset_index(drop=True)
    out["rank"] = np.arange(1, len(out) + 1)
    cols = reading + ["distance", "factor", "bias", "mean_rel_error", "max_abs_log",
                      "ratio_distance", "cells", "cycles", "is_default", "label", "rank"]
    return out[cols]


def _norm(v):
    if isinstance(v, (bool, np.bool_)):
        return bool(v)
    if isinstance(v, str) and v.lower() in ("true", "false"):
        return v.lower() == "true"
    return v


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

    th = _thesis_traversed() if thesis_values is None else thesis_values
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
    reading = list(READING_KEYS) + ["traversed_metric"]
    markers = {"astar": "o", "improved_astar": "s", "modified_astar": "^"}
    lo, hi = np.inf, 0
    for which, row, face in (("closest", scores.iloc[0], "tab:blue"),
                             ("default", default.iloc[0] if len(default) else None, "tab:red")):
        if row is None:
            continue
        sel = our_means
        for k in reading:
            sel = sel[sel[k].map(_norm) == _norm(row[k])]
        m = sel.merge(th, on=["test", "algorithm"])
        for alg, part in m.groupby("algorithm"):
            a2.scatter(part["value"], part["mean"], marker=markers.get(alg, "o"), s=36,
                       facecolor=face if which == "closest" else "none", edgecolor=face,
                       label=f"{which} ({row['traversed_metric']}): {_pretty(alg)}")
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


# --- audit: sensitivity and the admissible heuristic --------------------------------------


def sensitivity(
    instances: Sequence[Instance],
    param: str,
    values: Sequence[float],
    algorithms: Sequence[str] = ("improved_astar", "modified_astar"),
    conventions="thesis",
    baseline: str = "astar",
    progress: bool = False,
) -> pd.DataFrame:
    """Vary one parameter of the thesis's variants; compare with A* on the same maps.

    Parameters
    ----------
    instances : sequence of Instance
    param : {"weight", "penalty_scale"}
        ``weight``: w of f = g + w (h + h(p)) (+ V); ``penalty_scale``: the factor on
        V = h(x) / h(start) * rows * cols (modified A* only; 0 makes it the previous
        improved A*).
    values : sequence of float
    algorithms : sequence of str
        Varied algorithms (``penalty_scale``: ``modified_astar`` only).
    conventions : str or Conventions
    baseline : str
        Run once with its defaults; its rows have ``param`` NaN.

    Returns
    -------
    DataFrame
        :func:`astar_study.run_experiment` rows (no timing) with the column ``param``
        holding the value, and ``expanded_vs_<baseline>`` / ``generated_vs_<baseline>``
        (paired ratios per instance).
    """
    if param not in ("weight", "penalty_scale"):
        raise AstarStudyError(f"param must be 'weight' or 'penalty_scale', got {param!r}")
    specs, value_of = [{"algorithm": baseline, "label": baseline}], {baseline: np.nan}
    for alg in algorithms:
        for v in values:
            label = f"{alg}@{param}={v:g}"
            spec = {"algorithm": alg, "label": label}
            if param == "weight":
                spec["weight"] = float(v)
            else:
                spec["penalty_scale"] = float(v)
            specs.append(spec)
            value_of[label] = float(v)
    df = run_experiment(list(instances), specs, conventions, timing=False, optimum=True,
                        progress=progress)
    df[param] = df["algorithm"].map(value_of)
    df = relative_to(df, baseline, metrics=("expanded", "generated"))
    df["algorithm"] = df["algorithm_name"]  # one line per algorithm, x = param
    return df


def compare_settings(settings: dict, algorithms: Sequence[str] = THESIS_ALGORITHMS,
                     baseline: str = "astar", progress: bool = False) -> pd.DataFrame:
    """Run the algorithms under several (conventions, instances) settings.

    Parameters
    ----------
    settings : dict
        ``label -> (conventions, instances)``, e.g. ``{"THESIS (Manhattan)": (THESIS,
        insts), "MOVINGAI (octile)": (MOVINGAI, insts_m)}``.
    algorithms : sequence
    baseline : str

    Returns
    -------
    DataFrame
        run_experiment rows (no timing) with ``setting`` and ``expanded_vs_<baseline>``,
        ``generated_vs_<baseline>``.
    """
    frames = []
    for label, (conv, insts) in settings.items():
        df = run_experiment(list(insts), algorithms, conv, timing=False, optimum=True,
                            progress=progress)
        df.insert(0, "setting", label)
        frames.append(df)
    df = pd.concat(frames, ignore_index=True)
    return relative_to(df, baseline, metrics=("expanded", "generated"),
                       keys=("setting", "instance"))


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
                    _log_axis(ax)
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

    import textwrap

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
                   error_kw=dict(lw=0.9), color=ALGORITHM_COLORS.get(alg), label=_pretty(alg))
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
    _figure_legend(fig, axes, y=0.99)
    return fig
