"""The bench's table: every available engine timed on every instance, its path checked.

Each engine is timed on each instance back to back (the garbage collector off, as
``timeit`` does), repeating the call until ``budget`` seconds or ``max_reps`` calls and
keeping the median. Ours are timed twice: through ``astar_study.search`` (the public API,
the fair comparison with the peers, whose times include their Python wrappers) and at
kernel level with :func:`astar_study.time_query` (the query repeated inside one jitted
call and divided, without the wrapper). Work that a user does once per map (scipy's and
networkx's graphs, python-pathfinding's ``Grid``, pyastar2d's float32 weights, the MCP
object) is timed separately in ``build_ms``. The ratio to ours is the peer's time over
our API A* time on the same instance, and the median of those ratios is reported.

Every instance's costs are checked: every engine's path is checked move by move under the
rule (:func:`instances.path_cost`) and its cost recomputed. The optimum is scipy's
Dijkstra's where it runs under the rule, else our A*'s; an exact engine's cost must agree
with it to :data:`instances.REL_TOL` relative, an approximating engine's must lie between
it and its bound (``Engine.bound``), and the excess of every cost over the optimum is
kept. The disagreements are returned (and printed) as problems.
"""

from __future__ import annotations

import gc
import math
import statistics
import sys
import time
from collections.abc import Callable

import numpy as np

import astar_study as ast
from instances import (
    REL_TOL,
    RULES,
    cost_disagreements,
    cost_excess,
    excess_problem,
    is_costmap_rule,
    make_instances,
    path_cost,
)
from machine import StealMeter, steal_text
from peers import OUR_ORDER, OURS_ASTAR, SCIPY, available, engines


def time_call(fn: Callable, budget: float, max_reps: int):
    """(median seconds, last result) of ``fn()`` called until ``budget`` seconds or
    ``max_reps`` calls, at least once, with the garbage collector off (as ``timeit``)."""
    times = []
    out = None
    enabled = gc.isenabled()
    gc.disable()
    try:
        total = 0.0
        while True:
            t0 = time.perf_counter()
            out = fn()
            dt = time.perf_counter() - t0
            times.append(dt)
            total += dt
            if len(times) >= max_reps or total >= budget:
                break
    finally:
        if enabled:
            gc.enable()
    return statistics.median(times), out


def warm_up() -> None:
    """Compile (or load from the cache) every kernel the bench calls, outside the timing."""
    g = np.zeros((6, 6), bool)
    # Non-uniform costs: a uniform costmap runs as the grid without costs (search's
    # docstring), which would leave the costed specialisation uncompiled.
    costs = np.ones(g.shape)
    costs[2, 3] = 2.0
    for rule, conv in RULES.items():
        kw = {"costs": costs} if is_costmap_rule(rule) else {}
        ast.search(g, (0, 0), (5, 5), "astar", conv, **kw)
        ast.time_query(g, (0, 0), (5, 5), "astar", conv, repeats=1, **kw)
        if conv.step_cost == "octile" and not kw:
            ast.search(g, (0, 0), (5, 5), "jps", conv)


def _checked_cost(out, inst, conv) -> float:
    """The cost of an engine's answer: its path's, checked move by move (and against the
    cost the engine reports, if any), else the reported cost, else nan.

    Raises
    ------
    ValueError
        If the path is invalid or its cost is not the one the engine reported.
    """
    if out.path is not None and len(out.path):
        cost = path_cost(inst.grid, out.path, inst.start, inst.goal, conv, inst.costs)
        if out.cost is not None and abs(out.cost - cost) > REL_TOL * max(1, cost):
            raise ValueError(f"reported cost {out.cost!r} != its path's {cost!r}")
        return cost
    return math.nan if out.cost is None else out.cost


def _time_engine(engine, inst, conv, budget: float, reps: int) -> tuple:
    """(query seconds, build seconds or nan, Outcome) of one engine on one instance."""
    state, build_s = None, math.nan
    if engine.build is not None:
        t0 = time.perf_counter()
        state = engine.build(inst, conv)
        build_s = time.perf_counter() - t0
    if engine.kernel_timed:
        seconds, out = engine.query(state, inst, conv)
    else:
        seconds, out = time_call(lambda: engine.query(state, inst, conv), budget, reps)
    return seconds, build_s, out


def run_cell(rule: str, size: int, density: float, queries: int, budget: float,
             max_reps: int) -> tuple[list, list]:
    """Time every available engine of ``rule`` on the instances of one cell.

    Returns
    -------
    runs : list of dict
        One row per (instance, engine): seconds, build seconds, expansions, cost, the
        optimum and the cost's excess over it, whether the cost passed its check.
    problems : list of str
        Cost disagreements and invalid paths, already printed.
    """
    conv = RULES[rule]
    todo = [e for e in engines(rule) if available(e.requires)]
    runs, problems = [], []
    for inst in make_instances(size, density, queries, conv, is_costmap_rule(rule)):
        where = f"{rule} {size} {density} seed {inst.seed}"
        costs, cell, invalid = {}, [], set()
        for e in todo:
            capped = e.cap_size is not None and size > e.cap_size
            if capped and inst.query > 0:
                continue
            seconds, build_s, out = _time_engine(e, inst, conv, budget,
                                                 1 if capped else max_reps)
            try:
                cost = _checked_cost(out, inst, conv)
            except ValueError as exc:
                problems.append(f"{where}: {e.name}: invalid path: {exc}")
                invalid.add(e.name)
                cost = math.nan
            costs[e.name] = cost
            cell.append((e, dict(
                rule=rule, size=size, density=density, query=inst.query, seed=inst.seed,
                engine=e.name, seconds=seconds, build_seconds=build_s,
                expanded=out.expanded, cost=cost, capped=capped,
            )))
        problems += [f"{where}: {msg}" for msg in _check_costs(cell, costs, invalid)]
        runs += [row for _, row in cell]
    for msg in problems:
        print(f"!!! COST DISAGREEMENT: {msg}", file=sys.stderr)
    return runs, problems


def _check_costs(cell: list, costs: dict, invalid: set) -> list:
    """Check one instance's costs against the optimum (scipy's where it ran, else our
    A*'s): exact engines equal to it, approximating ones within their bound. Fills each
    run row's ``optimum``, ``excess`` and ``cost_ok``; returns the messages."""
    reference = SCIPY if SCIPY in costs else OURS_ASTAR
    optimum = costs[reference]
    messages, bad = [], set(invalid)
    if not math.isfinite(optimum):  # no optimum: no cost can be checked
        messages.append(f"{reference} has no finite cost ({optimum})")
        bad |= set(costs)
    else:
        for e, _ in cell:
            if e.name == reference:
                continue
            if e.bound is None:
                found = cost_disagreements({reference: optimum, e.name: costs[e.name]},
                                           reference)
            else:
                found = [m for m in [excess_problem(e.name, costs[e.name], optimum,
                                                    e.bound)] if m]
            if found and e.name not in invalid:  # an invalid path is reported already
                messages += found
            if found:
                bad.add(e.name)
    for e, row in cell:
        row.update(optimum=optimum, excess=cost_excess(costs[e.name], optimum),
                   cost_ok=e.name not in bad)
    return messages


def run_table(rules, sizes, densities, queries: int, budget: float,
              max_reps: int) -> tuple[list, list, dict]:
    """:func:`run_cell` over every (rule, size, density), after the warm-up.

    Returns
    -------
    runs, problems : list
        As :func:`run_cell`'s, over every cell.
    steal : dict
        ``steal``: the CPU time stolen by the hypervisor over the whole table (a
        :class:`machine.StealMeter` share), ``steal_cells``: (least, most) over the cells,
        or None where the machine does not say.
    """
    for rule in rules:  # one line per missing peer, before any timing
        for e in engines(rule):
            available(e.requires)
    warm_up()
    runs, problems, cell_steal = [], [], []
    t_start = time.perf_counter()
    with StealMeter() as table_steal:
        for rule in rules:
            for size in sizes:
                for density in densities:
                    t0 = time.perf_counter()
                    with StealMeter() as steal:
                        cell_runs, cell_problems = run_cell(rule, size, density, queries,
                                                            budget, max_reps)
                    runs += cell_runs
                    problems += cell_problems
                    cell_steal.append(steal.share)
                    print(f"  {rule:33s} {size:5d} {density:.2f}: "
                          f"{time.perf_counter() - t0:6.1f} s, stolen "
                          f"{steal_text(steal.share)}", file=sys.stderr)
    print(f"  table: {time.perf_counter() - t_start:.0f} s, stolen "
          f"{steal_text(table_steal.share)}", file=sys.stderr)
    known = [v for v in cell_steal if v is not None]
    return runs, problems, dict(steal=table_steal.share,
                                steal_cells=(min(known), max(known)) if known else None)


def summarize_runs(runs: list) -> list:
    """One row per (rule, size, density, engine): medians, the ratio to our A*, whether
    every cost passed its check, and (approximating engines) the largest excess."""
    import pandas as pd

    df = pd.DataFrame(runs)
    key = ["rule", "size", "density", "seed"]
    ref = df[df.engine == OURS_ASTAR].set_index(key)["seconds"]
    df["ratio"] = df["seconds"].to_numpy() / ref.reindex(
        pd.MultiIndex.from_frame(df[key])).to_numpy()
    df["exp_per_s"] = df["expanded"].astype(float) / df["seconds"]
    approximate = {e.name for rule in df.rule.unique() for e in engines(rule)
                   if e.bound is not None}
    rows = []
    order = {name: i for i, name in enumerate(OUR_ORDER)}
    for (rule, size, density, engine), g in df.groupby(
            ["rule", "size", "density", "engine"], sort=False):
        rows.append(dict(
            rule=rule, size=int(size), density=float(density), engine=engine,
            queries=len(g), capped=bool(g.capped.any()),
            median_ms=1e3 * g.seconds.median(),
            build_ms=1e3 * g.build_seconds.median() if g.build_seconds.notna().any()
            else math.nan,
            median_expanded=g.expanded.median() if g.expanded.notna().any() else math.nan,
            exp_per_s=g.exp_per_s.median() if g.exp_per_s.notna().any() else math.nan,
            ratio_to_ours=g.ratio.median(),
            costs_agree=bool(g.cost_ok.all()),
            excess_max=float(g.excess.max()) if engine in approximate else math.nan,
            _order=order.get(engine, len(order)),
        ))
    rows.sort(key=lambda r: (list(RULES).index(r["rule"]), r["size"], r["density"],
                             r["_order"]))
    for r in rows:
        del r["_order"]
    return rows
