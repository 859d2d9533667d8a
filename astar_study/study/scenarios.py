"""Moving AI scenarios through the experiment runner.

References
----------
N. Sturtevant, "Benchmarks for Grid-Based Pathfinding", IEEE TCIAIG 4(2):144-148, 2012.
"""

from __future__ import annotations

import os

import numpy as np
from ..lazy import pd

from ..errors import AstarStudyError
from .experiment import Instance, as_spec, run_experiment
from ..maps.movingai import read_map, read_scen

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
                f"buckets {missing} are not in the scenario file (it has {min(known)}..{max(known)})"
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
        from .experiment import write_results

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
