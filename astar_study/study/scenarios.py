"""Moving AI scenarios through the experiment runner, and the benchmark of notebook 07:
several maps, their summary per map, and how the thesis's variants compare with A*.

References
----------
N. Sturtevant, "Benchmarks for Grid-Based Pathfinding", IEEE TCIAIG 4(2):144-148, 2012.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from ..errors import AstarStudyError
from ..lazy import pd
from ..maps.movingai import read_map, read_scen
from .experiment import Instance, as_spec, run_experiment
from .outputs import write_results

#: Algorithms whose cost must equal the scenario's optimum under MOVINGAI conventions.
OPTIMAL = ("astar", "dijkstra", "jps")

#: Relative tolerance on the optimum: the files print 6 to 8 significant digits.
RTOL = 1e-5


def select(scen: pd.DataFrame, buckets=None, limit=None) -> pd.DataFrame:
    """Scenarios of the given buckets (all by default); with ``limit``, at most that many,
    spread evenly over the selection (every k-th row) so every bucket stays represented."""
    out = scen
    if buckets is not None:
        wanted = sorted({int(b) for b in buckets})
        known = set(scen["bucket"])
        missing = [b for b in wanted if b not in known]
        if missing:
            raise AstarStudyError(
                f"buckets {missing} are not in the scenario file "
                f"(it has {min(known)}..{max(known)})"
            )
        out = out[out["bucket"].isin(wanted)]
    if limit is not None:
        limit = int(limit)
        if limit <= 0:
            raise AstarStudyError(f"limit must be positive, got {limit}")
        if len(out) > limit:
            idx = np.unique(np.linspace(0, len(out) - 1, limit).round().astype(int))
            out = out.iloc[idx]
    return out


def run_scenarios(map_path, scen_path, algorithms=("astar",), buckets=None, limit=None,
                  conventions="movingai", repeats: int = 3, timing: bool = True,
                  progress: bool = True, executor=None, out=None,
                  timer: str = "kernel") -> pd.DataFrame:
    """Run algorithms on the scenarios of one Moving AI map.

    Parameters
    ----------
    map_path, scen_path : str or path
        A ``.map`` file and its ``.scen`` file; the scenarios must name this map and fit
        its size, and their endpoints must be free (else ScenarioFormatError).
    algorithms : sequence
        As for :func:`astar_study.run_experiment`.
    buckets : iterable of int, optional
        Only these buckets (a bucket groups scenarios of similar optimal length).
    limit : int, optional
        At most this many scenarios, spread evenly over the selection (:func:`select`).
    conventions : str or Conventions
        Default ``"movingai"``, the conventions the optimal lengths are computed under.
    repeats, timing, progress, executor, out, timer
        As for :func:`astar_study.run_experiment` (``timer="search"`` to compare jps or
        theta_star with the best-first algorithms).

    Returns
    -------
    pandas.DataFrame
        The runner's table with ``map``, ``bucket``, ``scenario`` (row in the file) and
        ``optimal_length`` columns; ``optimum`` is the scenario's optimal length and
        ``matches_optimal`` says whether ``cost`` equals it within a relative 1e-5.
    """
    grid = read_map(map_path)
    name = os.path.basename(str(map_path))
    scen = read_scen(scen_path, grid=grid, map_name=name)
    scen = select(scen, buckets, limit)
    insts = [
        Instance(f"{name}#{k}", grid, (int(r.start_row), int(r.start_col)),
                 (int(r.goal_row), int(r.goal_col)),
                 dict(map=name, bucket=int(r.bucket), scenario=int(k),
                      optimal_length=float(r.optimal_length)))
        for k, r in scen.iterrows()
    ]
    specs = [as_spec(a) for a in algorithms]
    df = run_experiment(insts, specs, conventions, repeats=repeats, timing=timing,
                        optimum="optimal_length", executor=executor, progress=progress,
                        out=None, timer=timer)
    df["matches_optimal"] = np.isclose(df["cost"], df["optimal_length"], rtol=RTOL, atol=0)
    if out is not None:
        write_results(df, out)
    return df


def summary(df: pd.DataFrame) -> pd.DataFrame:
    """Per algorithm: scenarios, share matching the optimum, median expanded, median time,
    median suboptimality."""
    g = df.groupby("algorithm", sort=False)
    return pd.DataFrame({
        "scenarios": g.size(),
        "matches_optimal": g["matches_optimal"].mean(),
        "median_expanded": g["expanded"].median(),
        "median_time_s": g["time_s"].median(),
        "median_suboptimality": g["suboptimality"].median(),
    })


def missed_optima(df: pd.DataFrame) -> pd.DataFrame:
    """The rows of :func:`run_scenarios`'s table where an algorithm of :data:`OPTIMAL`
    missed the scenario's optimum (empty when every optimum is met). Meaningful under the
    MOVINGAI conventions only, the conventions the optima are computed under."""
    return df[df["algorithm_name"].isin(OPTIMAL) & ~df["matches_optimal"]]


def run_benchmark(map_dir, maps, algorithms, limit=None, all_scenarios=(), repeats: int = 1,
                  progress: bool = False, timer: str = "search") -> pd.DataFrame:
    """:func:`run_scenarios` on several Moving AI maps of one folder, concatenated.

    Parameters
    ----------
    map_dir : str or path
        A folder holding ``<name>.map`` and ``<name>.map.scen`` for every name of ``maps``
        (in a clone of the repository: ``data/movingai``).
    maps : sequence of str
        Map names without the suffix, e.g. ``"arena"``.
    algorithms : sequence
        As for :func:`run_scenarios`.
    limit : int, optional
        At most this many scenarios per map (:func:`select`), except for the maps in
        ``all_scenarios``, which run every scenario.
    repeats, progress, timer
        As for :func:`run_scenarios`; ``timer="search"`` by default, so that JPS and
        Theta* are timed like the best-first algorithms.

    Returns
    -------
    pandas.DataFrame
        One row per map x scenario x algorithm, as :func:`run_scenarios`.
    """
    map_dir = Path(map_dir)
    frames = []
    for name in maps:
        frames.append(run_scenarios(map_dir / f"{name}.map", map_dir / f"{name}.map.scen",
                                    algorithms, limit=None if name in all_scenarios else limit,
                                    repeats=repeats, progress=progress, timer=timer))
    return pd.concat(frames, ignore_index=True)


def map_summary(runs: pd.DataFrame) -> pd.DataFrame:
    """Per map x algorithm (in order of appearance): scenarios, share matching the
    optimum, median expanded, median time in ms, mean and max suboptimality in %."""
    return (runs.groupby(["map", "algorithm"], sort=False)
            .agg(scenarios=("cost", "size"), matches_optimal=("matches_optimal", "mean"),
                 median_expanded=("expanded", "median"),
                 median_time_ms=("time_s", lambda t: 1e3 * t.median()),
                 mean_suboptimality_pct=("suboptimality", lambda s: 100 * s.mean()),
                 max_suboptimality_pct=("suboptimality", lambda s: 100 * s.max())))


def carry_over(runs: pd.DataFrame, weighted: str = "weighted_astar_w2") -> pd.DataFrame:
    """Per map: the thesis's variants against A* (median per-scenario ratio of expanded
    cells, mean suboptimality beside that of the weighted A* labelled ``weighted``) and
    the median ratio of A*'s time to JPS's. Needs the algorithms ``astar``,
    ``improved_astar``, ``modified_astar``, ``jps`` and ``weighted`` in ``runs``."""
    piv = runs.pivot_table(index=["map", "scenario"], columns="algorithm",
                           values=["expanded", "suboptimality", "time_s"])
    missing = sorted({"astar", "improved_astar", "modified_astar", "jps", weighted}
                     - set(piv.columns.get_level_values("algorithm")))
    if missing:
        raise AstarStudyError(f"carry_over needs runs of {missing}; the table has "
                              f"{sorted(set(runs['algorithm']))}")
    expanded, subopt, time_s = piv["expanded"], piv["suboptimality"], piv["time_s"]
    return pd.DataFrame({
        "modified/A* expanded (median ratio)":
            (expanded["modified_astar"] / expanded["astar"]).groupby("map").median(),
        "improved/A* expanded (median ratio)":
            (expanded["improved_astar"] / expanded["astar"]).groupby("map").median(),
        "modified mean suboptimality (%)": 100 * subopt["modified_astar"].groupby("map").mean(),
        "weighted w=2 mean suboptimality (%)": 100 * subopt[weighted].groupby("map").mean(),
        "A*/JPS time (median ratio)": (time_s["astar"] / time_s["jps"]).groupby("map").median(),
    })
