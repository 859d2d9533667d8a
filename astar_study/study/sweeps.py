"""Density sweeps: random maps over obstacle densities and sizes (notebook 04).

For every size and density, random (map, start, goal) draws are made once
(:func:`draw_pairs`) and searched under each conventions preset (:func:`density_sweep`).
Unsolvable draws are counted (``solvable_share``), not redrawn away, and only the solvable
ones are searched, through :func:`astar_study.run_experiment` (one jitted, parallel call per
batch). :func:`summarize_sweep`, :func:`relative_to` and :func:`headline_table` turn the rows
into the notebook's tables; the figures are in :mod:`astar_study.viz.sweeps`.

References
----------
Thesis §4.1-4.5 (the previous improved and the modified A*), Chapter 5 (Tests 1-7);
N. Sturtevant, "Benchmarks for Grid-Based Pathfinding", IEEE TCIAIG 4(2), 2012 (the Moving
AI conventions).
"""

from __future__ import annotations

import math

import numpy as np
import scipy.stats

from ..batch import search_many
from ..conventions import Conventions, as_conventions
from ..errors import AstarStudyError
from ..lazy import pd
from .experiment import (
    AlgorithmSpec,
    Instance,
    as_spec,
    conventions_label,
    progress_bar,
    random_instances,
    run_experiment,
    summarize,
)

__all__ = [
    "density_sweep",
    "draw_pairs",
    "headline_table",
    "relative_to",
    "size_label",
    "summarize_sweep",
    "wilson_interval",
]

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
    specs = [as_spec(a) for a in algorithms]
    draws = {(shape, d): draw_pairs(shape, d, n_pairs, seed) for shape in shapes for d in dens}
    cells = [(c, shape, d) for c in convs for shape in shapes for d in dens]
    bar = progress_bar(len(cells), progress, unit="it")
    frames = []
    try:
        for conv, shape, d in cells:
            frames.append(_sweep_cell(draws[(shape, d)], specs, conv, repeats, timing))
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


def _sweep_cell(insts: list[Instance], specs: list[AlgorithmSpec], conv: Conventions,
                repeats: int, timing: bool) -> pd.DataFrame:
    """The rows of one (conventions, size, density) cell of :func:`density_sweep`: the
    solvable draws searched by every algorithm, the unsolvable ones as rows with
    ``found=False`` and no counts; algorithms in the given order, then draws."""
    ok = search_many([i.grid for i in insts], [i.start for i in insts],
                     [i.goal for i in insts], "bfs", conv).found
    solvable = [i for i, f in zip(insts, ok) if f]
    searched = run_experiment(solvable, specs, conv, repeats=repeats, timing=timing,
                              optimum=True, progress=False)
    label = conventions_label(conv)
    missing = [dict(inst.meta, instance=inst.name, algorithm=s.label,
                    algorithm_name=s.algorithm, conventions=label, found=False)
               for inst, found in zip(insts, ok) if not found for s in specs]
    part = pd.concat([searched, pd.DataFrame(missing)], ignore_index=True) \
        if missing else searched.copy()
    rank = {s.label: k for k, s in enumerate(specs)}
    part = part.assign(_a=part["algorithm"].map(rank)).sort_values(
        ["_a", "pair"], kind="stable").drop(columns="_a")
    part["solvable"] = part["instance"].map(
        {i.name: bool(f) for i, f in zip(insts, ok)}).astype(bool)
    part["solvable_share"] = float(np.mean(ok))
    part["n_draws"] = len(insts)
    return part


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
    lo = 0.0 if successes <= 0 else max(0.0, float(centre - half))
    hi = 1.0 if successes >= n else min(1.0, float(centre + half))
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
