"""The experiment runner: instances x algorithms -> one tidy DataFrame.

Every number a notebook shows comes from :func:`run_experiment` (or from the thesis's own
tables in :mod:`astar_study.paper`), is written where the notebook says (``data/results/``
of the repository, see :func:`astar_study.output_dirs`) and summarized by
:func:`summarize`.
"""

from __future__ import annotations

import math
import os
import time
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field

import numpy as np

from ..batch import search_many, time_query
from ..conventions import PRESETS, Conventions, as_conventions
from ..errors import AlgorithmError, AstarStudyError
from ..lazy import pd
from ..maps.grids import random_free_cell, random_grid
from ..search import SPECIAL, algorithm_codes, as_cell, as_grid, search
from .outputs import write_results

#: Result columns, in order, after the instance's own metadata columns.
COLUMNS = [
    "instance", "algorithm", "algorithm_name", "conventions", "found", "cost", "moves",
    "length", "expanded", "generated", "pushes", "reopened", "optimum", "suboptimality",
    "time_s",
]


@dataclass(frozen=True)
class Instance:
    """One query: a grid with start and goal, and metadata that becomes columns.

    Attributes
    ----------
    name : str
    grid : ndarray of bool, shape (rows, cols)
    start, goal : tuple of int
        0-based (row, col).
    meta : dict
        E.g. ``{"test": 3, "seed": 17, "density": 0.22}``; one column per key.
    """

    name: str
    grid: np.ndarray
    start: tuple
    goal: tuple
    meta: dict = field(default_factory=dict)


@dataclass(frozen=True)
class AlgorithmSpec:
    """An algorithm with its options, under a label used as the ``algorithm`` column."""

    label: str
    algorithm: str
    weight: float = 1.0
    options: dict = field(default_factory=dict)


def as_spec(spec) -> AlgorithmSpec:
    """Accept ``"astar"``, an :class:`AlgorithmSpec`, or a dict
    ``{"algorithm": ..., "label": ..., "weight": ..., **options}``; validate it."""
    if isinstance(spec, AlgorithmSpec):
        out = spec
    elif isinstance(spec, str):
        out = AlgorithmSpec(spec, spec)
    elif isinstance(spec, dict):
        d = dict(spec)
        if "algorithm" not in d:
            raise AlgorithmError(f"algorithm spec {spec!r} needs an 'algorithm' key")
        name = d.pop("algorithm")
        label = d.pop("label", name)
        weight = d.pop("weight", 1.0)
        out = AlgorithmSpec(str(label), name, weight, d)
    else:
        raise AlgorithmError(f"cannot read an algorithm from {spec!r}; pass a name or a dict")
    algorithm_codes(out.algorithm, out.weight, **out.options)  # validates or raises
    return out


def conventions_label(conv: Conventions) -> str:
    """The preset name of ``conv``, or a compact description of a custom one."""
    for name, preset in PRESETS.items():
        if conv == preset:
            return name
    return (f"{conv.connectivity}c/{conv.step_cost}/{conv.heuristic}/{conv.corner_cutting}/"
            f"{conv.goal_test}/{conv.tie_break}")


def random_instances(
    shape,
    density: float,
    seeds: Iterable[int],
    start=None,
    goal=None,
    conventions="thesis",
    solvable: bool = True,
    random_endpoints: bool = False,
    name: str = "random",
    block: int = 1,
    **meta,
) -> list[Instance]:
    """Seeded random maps of one size and density as instances.

    With ``random_endpoints=True`` start and goal are drawn (from the same seed) among the
    free cells of each map; ``solvable`` then redraws the endpoints, not the map, until
    they are connected (at most 100 times, then the map is redrawn with the next seed
    offset). Otherwise ``start``/``goal`` (default: the corners) are kept free and the map
    is redrawn until solvable (:func:`astar_study.random_grid`). ``block`` is
    :func:`astar_study.random_grid`'s (obstacles in b x b squares; 1, the default, draws
    each cell alone); a value other than 1 is also put in each instance's meta.
    """
    if block != 1:
        meta = dict(meta, block=block)
    conv = as_conventions(conventions)
    out = []
    for seed in seeds:
        if not random_endpoints:
            m = random_grid(shape, density, int(seed), start, goal, solvable, conv,
                            block=block)
            out.append(Instance(f"{name}-{seed}", m.grid, m.start, m.goal,
                                dict(meta, seed=int(seed), density=density, rows=shape[0],
                                     cols=shape[1], draws=m.draws)))
            continue
        rng = np.random.default_rng([int(seed), 7])
        for attempt in range(1000):
            m = random_grid(shape, density, int(seed) * 1000 + attempt, (0, 0), (0, 0),
                            block=block)
            grid = m.grid.copy()
            grid[0, 0] = rng.random() < density  # (0, 0) was kept free by random_grid
            if grid.all():
                continue
            for _ in range(100):
                s = random_free_cell(grid, rng)
                t = random_free_cell(grid, rng)
                if not solvable or search(grid, s, t, "bfs", conv).found:
                    break
            else:
                continue
            out.append(Instance(f"{name}-{seed}", grid, s, t,
                                dict(meta, seed=int(seed), density=density, rows=shape[0],
                                     cols=shape[1], draws=attempt + 1)))
            break
        else:
            raise AstarStudyError(f"no map with connected random endpoints at density {density}")
    return out


#: How ``run_experiment`` measures ``time_s``.
TIMERS = ("kernel", "search")


def _chunk_rows(chunk: Sequence[Instance], specs, conv, repeats, timing, optimum,
                timer="kernel"):
    """Run every spec on a chunk of instances; a list of row dicts (picklable work unit)."""
    # Instances that share one grid object (scenarios of one map) share it in the batch.
    unique, index, seen = [], [], {}
    for inst in chunk:
        key = id(inst.grid)
        if key not in seen:
            seen[key] = len(unique)
            unique.append(as_grid(inst.grid))
        index.append(seen[key])
    grids = [unique[k] for k in index]
    starts = [as_cell(i.start, g, "start") for i, g in zip(chunk, grids)]
    goals = [as_cell(i.goal, g, "goal") for i, g in zip(chunk, grids)]
    n = len(chunk)
    if optimum is True:
        opt = search_many(unique, starts, goals, "dijkstra", conv.replace(goal_test="expand"),
                          grid_index=index)
        best = opt.cost
    elif optimum is False:
        best = np.full(n, np.nan)
    else:  # the name of a metadata entry that holds a known optimum (a scenario's)
        best = np.array([float(i.meta[optimum]) for i in chunk])
    label = conventions_label(conv)
    rows = []
    for spec in specs:
        if spec.algorithm in SPECIAL:
            res = [search(g, s, t, spec.algorithm, conv) for g, s, t in zip(grids, starts, goals)]
            cols = {k: np.array([getattr(r, k) for r in res]) for k in
                    ("found", "cost", "moves", "length", "expanded", "generated", "pushes",
                     "reopened")}
        else:
            b = search_many(unique, starts, goals, spec.algorithm, conv, spec.weight,
                            grid_index=index, **spec.options)
            cols = {k: getattr(b, k) for k in ("found", "cost", "moves", "length", "expanded",
                                               "generated", "pushes", "reopened")}
        for q, inst in enumerate(chunk):
            t = math.nan
            if timing:
                if spec.algorithm in SPECIAL or timer == "search":
                    args = (grids[q], starts[q], goals[q], spec.algorithm, conv, spec.weight)
                    search(*args, **spec.options)  # untimed: compiles, warms the caches
                    samples = []
                    for _ in range(max(1, repeats)):
                        t0 = time.perf_counter()
                        search(*args, **spec.options)
                        samples.append(time.perf_counter() - t0)
                    t = float(np.median(samples))
                else:
                    t = time_query(grids[q], starts[q], goals[q], spec.algorithm, conv,
                                   spec.weight, repeats=repeats, **spec.options)
            cost = float(cols["cost"][q])
            row = dict(inst.meta)
            row.update(
                instance=inst.name, algorithm=spec.label, algorithm_name=spec.algorithm,
                conventions=label, found=bool(cols["found"][q]), cost=cost,
                moves=int(cols["moves"][q]), length=float(cols["length"][q]),
                expanded=int(cols["expanded"][q]), generated=int(cols["generated"][q]),
                pushes=int(cols["pushes"][q]), reopened=int(cols["reopened"][q]),
                optimum=float(best[q]),
                suboptimality=cost / best[q] - 1.0 if best[q] > 0 else
                (0.0 if cost == best[q] else math.nan),
                time_s=t,
            )
            rows.append(row)
    return rows


def run_experiment(
    instances: Sequence[Instance],
    algorithms,
    conventions="thesis",
    repeats: int = 5,
    timing: bool = True,
    optimum=True,
    executor=None,
    chunk_size: int = 64,
    progress: bool = True,
    out: str | os.PathLike | None = None,
    timer: str = "kernel",
) -> pd.DataFrame:
    """Run algorithms on instances; one row per instance x algorithm.

    Parameters
    ----------
    instances : sequence of Instance
        Objects with ``grid``, ``start``, ``goal`` (and optionally ``name``, ``meta``), e.g.
        from :func:`random_instances`, or :class:`~astar_study.RandomGrid` values.
    algorithms : sequence
        Names, dicts or :class:`AlgorithmSpec` values (:func:`as_spec`).
    conventions : str or Conventions
    repeats : int
        Timing repeats; ``time_s`` is their median.
    timing : bool
        Measure ``time_s`` (nan otherwise).
    timer : {"kernel", "search"}
        ``"kernel"``: around the kernel (:func:`astar_study.time_query`: the query is
        repeated inside one jitted call and the time divided), the thesis-style time;
        jps and theta_star, which have kernels of their own, are timed around
        :func:`search`, which adds its validation and dispatch (about 20 us). ``"search"``:
        every algorithm around one :func:`search` call (after an untimed one), what a
        caller waits for; use it to compare jps or theta_star with the others.
    optimum : bool or str
        True: compute ``optimum`` as Dijkstra's cost under the same conventions with the
        goal tested on expansion, i.e. the true optimum of the step costs. A string: take
        it from that key of each instance's ``meta`` (a scenario's optimal length).
        ``suboptimality`` is ``cost / optimum - 1``.
    executor : concurrent.futures.Executor, optional
        Run chunks of instances on it (e.g. a ProcessPoolExecutor or a Dask client's
        ``get_executor()``); default in-process.
    chunk_size : int
        Instances per work unit (each unit is batched through :func:`search_many`).
    progress : bool
        A tqdm progress bar (if tqdm is installed).
    out : str or path, optional
        Also write the table as CSV to this file (ending in ``.csv``, relative to the
        current folder), atomically: see :func:`astar_study.write_results`.

    Returns
    -------
    pandas.DataFrame
        Metadata columns of the instances, then :data:`COLUMNS`. Deterministic apart from
        ``time_s``.
    """
    conv = as_conventions(conventions)
    if timer not in TIMERS:
        raise AstarStudyError(f"timer must be one of {TIMERS}, got {timer!r}")
    specs = [as_spec(a) for a in algorithms]
    if not specs:
        raise AlgorithmError("no algorithms given")
    labels = [s.label for s in specs]
    if len(set(labels)) != len(labels):
        raise AlgorithmError(f"algorithm labels must be unique, got {labels}")
    insts = [_as_instance(i, k) for k, i in enumerate(instances)]
    names = [i.name for i in insts]
    if len(set(names)) != len(names):
        raise AstarStudyError("instance names must be unique (they key the result rows)")
    chunk_size = max(1, int(chunk_size))
    chunks = [insts[i:i + chunk_size] for i in range(0, len(insts), chunk_size)]
    bar = progress_bar(len(insts), progress)
    results: list = [None] * len(chunks)
    try:
        if executor is None:
            for k, chunk in enumerate(chunks):
                results[k] = _chunk_rows(chunk, specs, conv, repeats, timing, optimum, timer)
                bar.update(len(chunk))
        else:
            from concurrent.futures import as_completed

            futures = {executor.submit(_chunk_rows, chunk, specs, conv, repeats, timing,
                                       optimum, timer): k for k, chunk in enumerate(chunks)}
            for fut in as_completed(futures):
                k = futures[fut]
                results[k] = fut.result()
                bar.update(len(chunks[k]))
    finally:
        bar.close()
    rows = [r for chunk in results for r in chunk]
    # One order whatever the chunking: algorithms in the given order, then instances.
    position = {inst.name: k for k, inst in enumerate(insts)}
    rank = {label: k for k, label in enumerate(labels)}
    rows.sort(key=lambda r: (rank[r["algorithm"]], position[r["instance"]]))
    df = pd.DataFrame(rows)
    if len(df):
        meta = [c for c in df.columns if c not in COLUMNS]
        df = df[meta + COLUMNS]
    else:
        df = pd.DataFrame(columns=COLUMNS)
    if out is not None:
        write_results(df, out)
    return df


def _as_instance(obj, k) -> Instance:
    if isinstance(obj, Instance):
        return obj
    try:
        return Instance(getattr(obj, "name", f"instance-{k}"), obj.grid, obj.start, obj.goal,
                        dict(getattr(obj, "meta", {}) or {}))
    except AttributeError:
        raise AstarStudyError(
            f"instance {k} ({type(obj).__name__}) has no grid/start/goal; use astar_study.Instance"
        ) from None


class _NoBar:
    def update(self, n):
        pass

    def close(self):
        pass


def progress_bar(total, enabled, unit="instance"):
    """A tqdm bar of ``total`` steps, or a silent stand-in when not ``enabled`` or when
    tqdm is not installed (the runners and the sweeps share it)."""
    if not enabled:
        return _NoBar()
    try:
        from tqdm.auto import tqdm
    except ImportError:
        return _NoBar()
    return tqdm(total=total, unit=unit, leave=False)


def summarize(
    df: pd.DataFrame,
    by=("algorithm",),
    metrics=("time_s", "moves", "cost", "expanded", "generated", "pushes", "suboptimality"),
    ci: float = 0.95,
    method: str = "t",
    n_boot: int = 2000,
    seed: int = 0,
) -> pd.DataFrame:
    """Mean and confidence interval of each metric per group (long format).

    Parameters
    ----------
    df : DataFrame from :func:`run_experiment`
    by : sequence of str
        Grouping columns.
    metrics : sequence of str
        Columns to summarize; rows with nan in a metric (e.g. not found) are left out of it.
    ci : float
        Confidence level.
    method : {"t", "bootstrap"}
        Student-t interval of the mean, or a percentile bootstrap (``n_boot`` resamples,
        seeded) of the mean.

    Returns
    -------
    DataFrame with columns ``*by, metric, n, mean, std, median, ci_low, ci_high``.
    """
    if method not in ("t", "bootstrap"):
        raise AstarStudyError(f"method must be 't' or 'bootstrap', got {method!r}")
    if not 0 < ci < 1:
        raise AstarStudyError(f"ci must be in (0, 1), got {ci}")
    by = list(by)
    missing = [c for c in by + list(metrics) if c not in df.columns]
    if missing:
        raise AstarStudyError(f"columns {missing} not in the table; it has {list(df.columns)}")
    rng = np.random.default_rng(seed)
    out = []
    for key, grp in df.groupby(by, sort=False):
        key = key if isinstance(key, tuple) else (key,)
        for m in metrics:
            x = pd.to_numeric(grp[m], errors="coerce").to_numpy(dtype=float)
            x = x[np.isfinite(x)]
            n = len(x)
            mean = float(x.mean()) if n else math.nan
            std = float(x.std(ddof=1)) if n > 1 else math.nan
            lo = hi = math.nan
            if n > 1 and method == "t":
                import scipy.stats  # lazily: it costs about 1 s of import time

                half = scipy.stats.t.ppf(0.5 + ci / 2, n - 1) * std / math.sqrt(n)
                lo, hi = mean - half, mean + half
            elif n > 1:
                idx = rng.integers(0, n, size=(n_boot, n))
                means = x[idx].mean(axis=1)
                lo, hi = (float(v) for v in np.quantile(means, [(1 - ci) / 2, (1 + ci) / 2]))
            elif n == 1:
                lo = hi = mean
            out.append(dict(zip(by, key), metric=m, n=n, mean=mean, std=std,
                            median=float(np.median(x)) if n else math.nan,
                            ci_low=lo, ci_high=hi))
    return pd.DataFrame(out)
