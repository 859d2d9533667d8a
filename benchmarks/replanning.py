"""D* Lite against repeated A* for a robot in unknown terrain, side by side in one run.

The robot starts knowing nothing (the freespace assumption: every unknown cell is free),
senses every cell within Chebyshev radius ``--radius`` after each move, tells its planner
what changed, replans and takes the first move of the plan. Three planners drive the
same robot on the same seeded maps (random, ``--size`` squared, ``--density`` obstacles,
start and goal in opposite corners, connected on the true map), interleaved map by map:

- ``dstar_lite``: one :class:`astar_study.DStarLite`, ``update`` + ``plan`` every step;
- ``astar_every_change``: :func:`astar_study.search` from scratch on the known map after
  every step whose sensing changed it (the issue's "repeated A*");
- ``astar_path_blocked``: the same, but only when the remaining planned path is no
  longer legal on the known map (under the freespace assumption cells only get blocked,
  so a still-legal path is still optimal: the cheapest correct rule for A*).

All three travel optimal paths on the known map at every step; their travelled costs
differ only where equal-cost paths are broken differently (printed). Times are of the
planner calls alone (sensing is the same for all); expansions are the planners' own
counts. Then the cost of one change: on a fully known map, a cell in the middle of the
current path is blocked, and ``update`` + ``plan`` is timed against the cells it
re-expands times the time of one A* expansion (a from-scratch A* on the same map, its
time over its expansions); and the memory of D* Lite's state per cell.

    python benchmarks/replanning.py [--fast] [--runs 10] [--size 256] [--radius 2]
                                    [--best-of 3]

The targets: D* Lite's total expansions at most 1/5 of repeated A*'s
(median over runs), its total time at most 1/3; one update + plan within 10x the time
of one A* expansion per re-expanded cell.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import astar_study as ast
from machine import StealMeter, machine_reference, reference_text, steal_text

CONV = ast.MOVINGAI  # octile steps and heuristic, no corner cutting


class Clock:
    """Wall and CPU seconds (this thread's, ``time.thread_time``) of the blocks timed
    with it. On a shared machine the scheduler takes the CPU away for whole ticks (4 ms
    stalls inside calls of microseconds); CPU time leaves those out."""

    def __init__(self):
        self.wall = 0.0
        self.cpu = 0.0

    def __enter__(self):
        self._w, self._c = time.perf_counter(), time.thread_time()
        return self

    def __exit__(self, *exc):
        self.wall += time.perf_counter() - self._w
        self.cpu += time.thread_time() - self._c


def sense(true_grid, known, cell, radius):
    """Cells within Chebyshev ``radius`` of ``cell`` whose true state differs from the
    known map: (k, 2) cells and their true values."""
    r, c = cell
    rows, cols = true_grid.shape
    r0, r1 = max(r - radius, 0), min(r + radius + 1, rows)
    c0, c1 = max(c - radius, 0), min(c + radius + 1, cols)
    diff = np.argwhere(true_grid[r0:r1, c0:c1] != known[r0:r1, c0:c1])
    diff += (r0, c0)
    return diff, true_grid[diff[:, 0], diff[:, 1]]


def legal_path(known, path, corner):
    """Whether every move of ``path`` (rows x 2) is legal on ``known``."""
    if known[path[:, 0], path[:, 1]].any():
        return False
    if corner == "allowed":
        return True
    a, b = path[:-1], path[1:]
    diag = (a[:, 0] != b[:, 0]) & (a[:, 1] != b[:, 1])
    v = known[b[:, 0], a[:, 1]]  # the two cells a diagonal passes
    h = known[a[:, 0], b[:, 1]]
    cut = (v & h) if corner == "if_one_free" else (v | h)
    return not (diag & cut).any()


def navigate_dstar(true_grid, start, goal, radius, max_steps):
    """The robot's loop with D* Lite; returns the run's figures."""
    known = np.zeros_like(true_grid)
    clocks = {k: Clock() for k in ("build", "update", "plan", "move_to")}
    with clocks["build"]:
        planner = ast.DStarLite(known, start, goal, CONV)
    cell, cost, steps, plans = start, 0.0, 0, 0
    while cell != goal and steps < max_steps:
        cells, values = sense(true_grid, known, cell, radius)
        known[cells[:, 0], cells[:, 1]] = values
        if len(cells):
            with clocks["update"]:
                planner.update(cells, values)
        with clocks["plan"]:
            res = planner.plan()
        plans += 1
        if not res.found:
            break
        nxt = (int(res.path[1, 0]), int(res.path[1, 1]))
        with clocks["move_to"]:
            planner.move_to(nxt)
        cost += np.sqrt(2.0) if (nxt[0] != cell[0] and nxt[1] != cell[1]) else 1.0
        cell, steps = nxt, steps + 1
    return dict(reached=cell == goal, cost=cost, steps=steps, plans=plans,
                expanded=planner.expanded_total,
                seconds=sum(c.wall for c in clocks.values()),
                cpu=sum(c.cpu for c in clocks.values()),
                cpu_parts={k: c.cpu for k, c in clocks.items()},
                state_bytes=planner.state_bytes())


def navigate_astar(true_grid, start, goal, radius, max_steps, only_when_blocked):
    """The robot's loop with A* from scratch (module docstring)."""
    known = np.zeros_like(true_grid)
    cell, cost, steps, plans, expanded, clock = start, 0.0, 0, 0, 0, Clock()
    path, i = None, 0  # the current plan and the robot's index on it
    while cell != goal and steps < max_steps:
        cells, values = sense(true_grid, known, cell, radius)
        known[cells[:, 0], cells[:, 1]] = values
        with clock:
            stale = path is None or (len(cells) > 0 and (
                not only_when_blocked
                or not legal_path(known, path[i:], CONV.corner_cutting)))
            if stale:
                res = ast.search(known, cell, goal, "astar", CONV)
                plans += 1
                expanded += res.expanded
                path, i = (res.path if res.found else None), 0
        if path is None:
            break
        nxt = (int(path[i + 1, 0]), int(path[i + 1, 1]))
        cost += np.sqrt(2.0) if (nxt[0] != cell[0] and nxt[1] != cell[1]) else 1.0
        cell, steps, i = nxt, steps + 1, i + 1
    return dict(reached=cell == goal, cost=cost, steps=steps, plans=plans,
                expanded=expanded, seconds=clock.wall, cpu=clock.cpu)


def one_change(true_grid, start, goal, cells_to_try, repeat):
    """Block one path cell at a time on the fully known map: (seconds of update + plan,
    cells re-expanded) per cell, best of ``repeat`` (each blocked, then freed again,
    freeing untimed), and the seconds per expansion of a from-scratch A*."""
    planner = ast.DStarLite(true_grid, start, goal, CONV)
    first = planner.plan()
    path = first.path
    rng = np.random.default_rng(0)
    picks = path[rng.choice(np.arange(2, len(path) - 2), size=min(cells_to_try,
                                                                   len(path) - 4),
                            replace=False)]
    out = []
    for cell in picks:
        best, expanded = np.inf, 0
        for _ in range(repeat):
            t0 = time.perf_counter()
            planner.update([cell], True)
            res = planner.plan()
            dt = time.perf_counter() - t0
            planner.update([cell], False)
            planner.plan()
            best, expanded = min(best, dt), res.expanded
        out.append((best, expanded))
    a_best = np.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        res = ast.search(true_grid, start, goal, "astar", CONV)
        a_best = min(a_best, time.perf_counter() - t0)
    return out, a_best / res.expanded, res.expanded


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--fast", action="store_true", help="a quick run: 3 maps of 64 x 64")
    ap.add_argument("--runs", type=int, default=10, help="seeded maps")
    ap.add_argument("--size", type=int, default=256)
    ap.add_argument("--density", type=float, default=0.2)
    ap.add_argument("--radius", type=int, default=2)
    ap.add_argument("--repeat", type=int, default=5, help="timings of one change")
    ap.add_argument("--best-of", type=int, default=3,
                    help="runs of each planner per map, the fastest kept")
    args = ap.parse_args()
    if args.fast:
        args.runs, args.size, args.repeat, args.best_of = 3, 64, 2, 1
    n = args.size
    g0 = np.zeros((4, 4), bool)  # compile (or load) outside the timings
    p = ast.DStarLite(g0, (0, 0), (3, 3), CONV)
    p.update([(1, 1)], True)
    p.move_to(tuple(p.plan().path[1]))
    p.update(np.array([[1, 2]]), np.array([True]))  # (k_m after a move, array input)
    p.plan()
    ast.search(g0, (0, 0), (3, 3), "astar", CONV)
    names = ("dstar_lite", "astar_every_change", "astar_path_blocked")
    runs = {k: [] for k in names}
    reference = machine_reference()
    with StealMeter() as steal:
        for seed in range(args.runs):
            rg = ast.random_grid((n, n), args.density, seed, solvable=True,
                                 conventions=CONV)
            grid, start, goal = rg.grid, (0, 0), (n - 1, n - 1)
            best = {}
            for rep in range(args.best_of):  # the planners interleaved, best time kept
                order = names if (seed + rep) % 2 == 0 else names[::-1]
                for name in order:
                    if name == "dstar_lite":
                        r = navigate_dstar(grid, start, goal, args.radius, 20 * n * n)
                    else:
                        r = navigate_astar(grid, start, goal, args.radius, 20 * n * n,
                                           name == "astar_path_blocked")
                    if name not in best or r["cpu"] < best[name]["cpu"]:
                        best[name] = r
            for name in names:
                runs[name].append(best[name])
        change_rows, a_per_exp = [], []
        for seed in range(min(args.runs, 3)):
            rg = ast.random_grid((n, n), args.density, 100 + seed, solvable=True,
                                 conventions=CONV)
            rows, per_exp, _ = one_change(rg.grid, (0, 0), (n - 1, n - 1), 30, args.repeat)
            change_rows += rows
            a_per_exp.append(per_exp)
    print(f"Replanning in unknown terrain: {args.runs} seeded {n} x {n} maps, "
          f"{args.density:.0%} obstacles, sensor radius {args.radius} (Chebyshev), "
          f"freespace assumption, {CONV.connectivity}-connected octile, corner rule "
          f"{CONV.corner_cutting!r}")
    print(f"(the machine is shared with other jobs: times are of one run, the planners "
          f"interleaved map by map, the fastest of {args.best_of} runs each)\n")
    print(f"{'planner':<20} {'reached':>7} {'steps':>6} {'plans':>6} {'cost':>9} "
          f"{'expanded':>10} {'cpu s':>8} {'wall s':>8}   (medians over maps)")
    for name in names:
        rs = runs[name]
        m = {k: float(np.median([r[k] for r in rs]))
             for k in ("steps", "plans", "cost", "expanded", "cpu", "seconds")}
        print(f"{name:<20} {sum(r['reached'] for r in rs):>4}/{len(rs):<2} "
              f"{m['steps']:>6.0f} {m['plans']:>6.0f} {m['cost']:>9.2f} "
              f"{m['expanded']:>10.0f} {m['cpu']:>8.4f} {m['seconds']:>8.4f}")
    d = runs["dstar_lite"]
    per_step = np.median([x["cpu"] / x["steps"] for x in d])
    parts = ", ".join(f"{k} {np.median([x['cpu_parts'][k] / x['steps'] for x in d]) * 1e6:.1f}"
                      for k in ("update", "plan", "move_to", "build"))
    print(f"\nD* Lite, CPU time per step: {per_step * 1e6:.1f} us ({parts} us)")
    for base in names[1:]:
        b = runs[base]
        ratios = {k: np.median([x[k] / y[k] for x, y in zip(d, b)])
                  for k in ("expanded", "cpu", "seconds")}
        per_plan = np.median([y["cpu"] / y["plans"] for y in b])
        print(f"\nD* Lite / {base} (medians of the per-map ratios):")
        print(f"  expansions {ratios['expanded']:.3f}   CPU time {ratios['cpu']:.3f}   "
              f"wall time {ratios['seconds']:.3f}   (targets against astar_every_change: "
              "expansions <= 0.2, time <= 0.333)")
        same = np.median([abs(x["cost"] - y["cost"]) for x, y in zip(d, b)])
        print(f"  {base}: CPU time per A* search {per_plan * 1e6:.1f} us; travelled cost, "
              f"median |D* Lite - A*| {same:.2f} (equal-cost plans broken differently "
              "lead the robot past different cells)")
    secs = np.array([t for t, _ in change_rows])
    exps = np.array([e for _, e in change_rows])
    per = float(np.median(a_per_exp))
    ok = exps > 0
    ratio = secs[ok] / (exps[ok] * per)
    print(f"\nOne change on a known {n} x {n} map: a path cell blocked, update + plan, "
          f"{len(change_rows)} cells, best of {args.repeat}")
    print(f"  A* from scratch: {per * 1e9:.0f} ns per expansion (median of "
          f"{len(a_per_exp)} maps)")
    print(f"  re-expanded cells: median {np.median(exps):.0f} "
          f"(min {exps.min()}, max {exps.max()}); update + plan: median "
          f"{np.median(secs) * 1e6:.1f} us")
    print(f"  time / (re-expanded x one A* expansion): median {np.median(ratio):.2f}, "
          f"max {ratio.max():.2f}; within the target of 10: {int((ratio <= 10).sum())}"
          f"/{len(ratio)}")
    small, big = exps <= 10, exps >= 100
    if small.any():
        print(f"  changes re-expanding at most 10 cells ({int(small.sum())}): median "
              f"{np.median(secs[small]) * 1e6:.1f} us, the calls' fixed cost (Python, "
              "dispatch, the path read back)")
    if big.any():
        print(f"  changes re-expanding 100 cells or more ({int(big.sum())}): median "
              f"{np.median(secs[big] / exps[big]) * 1e9:.0f} ns per re-expanded cell, "
              f"ratio {np.median(secs[big] / (exps[big] * per)):.2f}")
    sb = d[0]["state_bytes"]
    print(f"\nD* Lite's state: {sb} bytes for {n * n} cells = {sb / (n * n):.0f} bytes "
          "per cell (g, rhs as floats and as exact move counts, the known map, the keyed "
          "heap's key pair, cell and position, the cell's index on the last path)")
    print(f"\nCPU time stolen by the hypervisor: {steal_text(steal.share)}")
    print(f"The machine at the start: {reference_text(reference)}; at the end: "
          f"{reference_text(machine_reference())}")


if __name__ == "__main__":
    main()
