"""Replanning in unknown terrain (notebook 09): D* Lite against repeated A*, the thesis's
variants as replanners, and path smoothing against any-angle search.

Koenig and Likhachev's experiment: a robot that knows nothing of the map (the freespace
assumption) drives to its goal, senses the cells around it and replans; D* Lite repairs
its search where repeated A* starts over. :func:`run_navigation` runs
:func:`astar_study.navigate` for every case, sensor radius and planner (the planners
side by side on each case and radius), :func:`versus` puts each run beside the
reference planner's on the same case, :func:`summarize_navigation` gives the medians.
:func:`smoothing_comparison` compares A* followed by :func:`astar_study.smooth` with
Theta* and Lazy Theta* on the Moving AI scenarios.

References
----------
S. Koenig and M. Likhachev, "Fast Replanning for Navigation in Unknown Terrain", IEEE
Transactions on Robotics 21(3), 2005; A. Nash, K. Daniel, S. Koenig and A. Felner,
"Theta*: Any-Angle Path Planning on Grids", AAAI 2007.
"""

from __future__ import annotations

import importlib.util
import time
from functools import partial
from pathlib import Path
from typing import NamedTuple

import numpy as np

from ..errors import AstarStudyError
from ..lazy import pd
from ..maps.grids import random_grid
from ..maps.movingai import read_map, read_scen
from ..navigation import PLANNERS, navigate
from ..search import search
from ..smoothing import path_length, smooth
from .experiment import progress_bar
from .scenarios import select

#: The planners notebook 09 compares: D* Lite, A* from scratch, and the thesis's two.
REPLANNERS = ("dstar_lite", "astar", "improved_astar", "modified_astar")
#: The methods of :func:`smoothing_comparison`.
SMOOTHING_METHODS = ("astar", "astar+smooth", "theta_star", "lazy_theta_star")


def dstar_available() -> bool:
    """Whether this installation has D* Lite (:mod:`astar_study.replanning`)."""
    return importlib.util.find_spec("astar_study.replanning") is not None


class Case(NamedTuple):
    """One navigation task: a true map, a start and a goal, and what names it."""

    label: str
    grid: np.ndarray
    start: tuple
    goal: tuple
    meta: dict  # setting, map, size, density, seed or scenario: columns of the table


def random_cases(sizes, densities, seeds, conventions="movingai") -> list[Case]:
    """Seeded square random maps, corner to corner, each solvable under ``conventions``
    (:func:`astar_study.random_grid` redraws from the same seed until it is)."""
    cases = []
    for n in sizes:
        for density in densities:
            for seed in seeds:
                m = random_grid((int(n), int(n)), float(density), int(seed), solvable=True,
                                conventions=conventions)
                cases.append(Case(f"random {n}x{n} {density:.0%} #{seed}", m.grid, m.start,
                                  m.goal, dict(setting="random", map=f"random {n}x{n}",
                                               size=int(n), density=float(density),
                                               seed=int(seed), scenario=-1)))
    return cases


def movingai_cases(map_dir, maps, limit, upper: float = 1.0) -> list[Case]:
    """Scenarios of Moving AI maps (``<map_dir>/<name>.map`` and ``.map.scen``), at most
    ``limit`` per map spread over the buckets (:func:`astar_study.study.scenarios.select`)
    of the ``upper`` share of the map's buckets (1: all; 0.5: the longer half of the
    routes). Every scenario of the benchmark is solvable."""
    if not 0.0 < float(upper) <= 1.0:
        raise AstarStudyError(f"upper must be in (0, 1], got {upper!r}")
    map_dir = Path(map_dir)
    cases = []
    for name in maps:
        grid = read_map(map_dir / f"{name}.map")
        scen = read_scen(map_dir / f"{name}.map.scen", grid=grid, map_name=f"{name}.map")
        top = int(scen["bucket"].max())
        scen = select(scen[scen["bucket"] >= (1.0 - float(upper)) * (top + 1)], limit=limit)
        for k, r in scen.iterrows():
            cases.append(Case(f"{name}#{k}", grid, (int(r.start_row), int(r.start_col)),
                              (int(r.goal_row), int(r.goal_col)),
                              dict(setting="movingai", map=name, size=int(max(grid.shape)),
                                   density=float(grid.mean()), seed=-1, scenario=int(k))))
    return cases


def _check_planners(planners) -> list:
    planners = list(planners)
    bad = [p for p in planners if p not in PLANNERS]
    if bad or not planners:
        raise AstarStudyError(f"planners {bad or planners} are not navigate planners; "
                              f"choose from {list(PLANNERS)}")
    if "dstar_lite" in planners and not dstar_available():
        raise AstarStudyError("dstar_lite is not in this installation "
                              "(astar_study.replanning); drop it from the planners")
    return planners


def run_navigation(cases, planners=REPLANNERS, radii=(1, 2, 4), conventions="movingai",
                   progress: bool = False, max_steps=None, replan="path") -> pd.DataFrame:
    """:func:`astar_study.navigate` on every case, sensor radius and planner, with the
    freespace assumption (the robot knows no obstacle at the start).

    Parameters
    ----------
    cases : sequence of Case
        :func:`random_cases`, :func:`movingai_cases`.
    planners : sequence of str
        Names of :data:`astar_study.PLANNERS`; on each case and radius they run one after
        the other (the machine's load falls on all of them alike), after one untimed run
        each on a small map (which loads their kernels).
    radii : sequence of int
        Sensor radii (Chebyshev).
    conventions : str or Conventions
    progress : bool
        A progress bar over the (case, radius) pairs (tqdm, if installed).
    max_steps : int, optional
    replan : {"path", "change"}
        As :func:`astar_study.navigate`'s.

    Returns
    -------
    DataFrame
        One row per (case, radius, planner): the case's ``meta`` columns, ``case``,
        ``radius``, ``planner``, ``replan``, ``reached``, ``reason``, ``cost`` (travelled),
        ``moves``, ``replans``, ``expanded`` (all plans), ``first_plan_expanded``,
        ``replan_expanded`` (the plans after the first), ``expanded_per_move``,
        ``plan_time_s`` (time in the planner), ``time_s`` (the whole run),
        ``plan_time_per_move_s``, ``optimal_cost`` (A* on the true map: what a robot
        that knew the map would travel) and ``cost_vs_optimal_pct``.
    """
    planners = _check_planners(planners)
    for planner in planners:  # load (or compile) every planner's kernels before timing
        warm = np.zeros((4, 4), bool)
        warm[1:3, 1] = True
        navigate(warm, (2, 0), (2, 3), planner, 1, conventions=conventions, replan=replan)
    rows = []
    bar = progress_bar(len(cases) * len(radii), progress, unit="run")
    for case in cases:
        best = search(case.grid, case.start, case.goal, "astar", conventions).cost
        for radius in radii:
            for planner in planners:
                res = navigate(case.grid, case.start, case.goal, planner, int(radius),
                               conventions=conventions, max_steps=max_steps, replan=replan)
                per_plan = res.expanded_per_plan
                moves = max(res.moves, 1)
                rows.append({
                    **case.meta, "case": case.label, "radius": int(radius),
                    "planner": planner, "replan": replan, "reached": res.reached,
                    "reason": res.reason,
                    "cost": res.cost, "moves": res.moves, "replans": res.replans,
                    "expanded": res.expanded, "first_plan_expanded": int(per_plan[0]),
                    "replan_expanded": int(per_plan[1:].sum()),
                    "expanded_per_move": res.expanded / moves,
                    "plan_time_s": res.plan_time_s, "time_s": res.time_s,
                    "plan_time_per_move_s": res.plan_time_s / moves,
                    "optimal_cost": best,
                    "cost_vs_optimal_pct": 100.0 * (res.cost / best - 1.0) if best else 0.0,
                })
            bar.update(1)
    bar.close()
    return pd.DataFrame(rows)


def versus(runs: pd.DataFrame, reference: str = "astar") -> pd.DataFrame:
    """Each run beside the ``reference`` planner's run on the same case and radius:
    ``expanded_vs_ref`` and ``plan_time_vs_ref`` (ratios) and ``cost_vs_ref_pct``
    (travelled cost, per cent above the reference's)."""
    if reference not in set(runs["planner"]):
        raise AstarStudyError(f"versus: no runs of the reference {reference!r}; the table "
                              f"has {sorted(set(runs['planner']))}")
    keys = ["case", "radius"] + (["replan"] if "replan" in runs.columns else [])
    ref = runs[runs.planner == reference][keys + ["expanded", "plan_time_s", "cost"]].rename(
        columns={"expanded": "_e", "plan_time_s": "_t", "cost": "_c"})
    out = runs.merge(ref, on=keys, how="left")
    out["expanded_vs_ref"] = out.expanded / out._e
    out["plan_time_vs_ref"] = out.plan_time_s / out._t
    out["cost_vs_ref_pct"] = 100.0 * (out.cost / out._c - 1.0)
    return out.drop(columns=["_e", "_t", "_c"])


def summarize_navigation(runs: pd.DataFrame, reference: str = "astar",
                         by=("setting", "map", "density", "radius")) -> pd.DataFrame:
    """Per group of ``by`` and planner: runs, share reached, median total expansions,
    median expansions per move, median ratio of expansions and of planner time to the
    ``reference``'s on the same case (:func:`versus`), mean travelled cost above the
    reference's and above the true map's optimum (%), median replans, planner time per
    run (ms) and per move (us)."""
    table = versus(runs, reference)
    g = table.groupby([*by, "planner"], sort=False)
    return g.agg(runs=("cost", "size"), reached=("reached", "mean"),
                 median_expanded=("expanded", "median"),
                 median_expanded_per_move=("expanded_per_move", "median"),
                 expanded_vs_ref=("expanded_vs_ref", "median"),
                 plan_time_vs_ref=("plan_time_vs_ref", "median"),
                 cost_vs_ref_pct=("cost_vs_ref_pct", "mean"),
                 cost_vs_optimal_pct=("cost_vs_optimal_pct", "mean"),
                 median_replans=("replans", "median"),
                 median_plan_time_ms=("plan_time_s", lambda t: 1e3 * t.median()),
                 median_plan_us_per_move=("plan_time_per_move_s",
                                          lambda t: 1e6 * t.median()))


def _timed(fn, repeats: int):
    """``fn()``'s value and the median of ``repeats`` timings, after one untimed call."""
    value = fn()
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        value = fn()
        times.append(time.perf_counter() - t0)
    return value, float(np.median(times))


def smoothing_comparison(map_dir, maps, limit=20, repeats: int = 3,
                         conventions="movingai", progress: bool = False) -> pd.DataFrame:
    """A* with :func:`astar_study.smooth` against Theta* and Lazy Theta* on Moving AI
    scenarios: path length and time.

    Per scenario the four methods run one after another, each timed as the median of
    ``repeats`` calls after an untimed one; ``astar+smooth``'s time is A*'s plus the
    smoothing's (its ``smooth_time_s``).

    Returns
    -------
    DataFrame
        One row per (scenario, method of :data:`SMOOTHING_METHODS`): ``map``,
        ``scenario``, ``bucket``, ``optimal_length`` (the scenario's octile optimum),
        ``method``, ``length`` (Euclidean, recomputed from the waypoints), ``waypoints``,
        ``expanded``, ``time_s``, ``smooth_time_s`` (``astar+smooth`` only, else 0),
        ``length_vs_astar_pct`` (per cent against A*'s grid path).
    """
    map_dir = Path(map_dir)
    rows = []
    scenarios = []
    for name in maps:
        grid = read_map(map_dir / f"{name}.map")
        scen = select(read_scen(map_dir / f"{name}.map.scen", grid=grid,
                                map_name=f"{name}.map"), limit=limit)
        scenarios += [(name, grid, k, r) for k, r in scen.iterrows()]
    bar = progress_bar(len(scenarios), progress, unit="scenario")
    for name, grid, k, r in scenarios:
        s, t = (int(r.start_row), int(r.start_col)), (int(r.goal_row), int(r.goal_col))
        base = dict(map=name, scenario=int(k), bucket=int(r.bucket),
                    optimal_length=float(r.optimal_length))
        astar, t_astar = _timed(partial(search, grid, s, t, "astar", conventions), repeats)
        waypoints, t_smooth = _timed(partial(smooth, grid, astar.path, conventions), repeats)
        a_len = path_length(astar.path)
        found = [("astar", astar.path, astar.expanded, t_astar, 0.0),
                 ("astar+smooth", waypoints, astar.expanded, t_astar + t_smooth, t_smooth)]
        for method in ("theta_star", "lazy_theta_star"):
            res, t_m = _timed(partial(search, grid, s, t, method, conventions), repeats)
            found.append((method, res.path, res.expanded, t_m, 0.0))
        for method, path, expanded, seconds, smooth_s in found:
            length = path_length(path)
            rows.append({**base, "method": method, "length": length,
                         "waypoints": len(path), "expanded": expanded, "time_s": seconds,
                         "smooth_time_s": smooth_s,
                         "length_vs_astar_pct": 100.0 * (length / a_len - 1.0)})
        bar.update(1)
    bar.close()
    return pd.DataFrame(rows)


def smoothing_summary(table: pd.DataFrame) -> pd.DataFrame:
    """Per map and method: scenarios, mean length against A*'s grid path (%), median
    waypoints, median time (ms), and median time against A*'s (ratio per scenario)."""
    ref = table[table.method == "astar"][["map", "scenario", "time_s"]].rename(
        columns={"time_s": "_t"})
    t = table.merge(ref, on=["map", "scenario"])
    t["time_vs_astar"] = t.time_s / t._t
    return (t.groupby(["map", "method"], sort=False)
            .agg(scenarios=("length", "size"),
                 length_vs_astar_pct=("length_vs_astar_pct", "mean"),
                 median_waypoints=("waypoints", "median"),
                 median_time_ms=("time_s", lambda s: 1e3 * s.median()),
                 time_vs_astar=("time_vs_astar", "median")))
