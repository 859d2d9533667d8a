"""D* Lite against repeated A* for a robot in unknown terrain, side by side in one run.

The robot starts knowing nothing (the freespace assumption: every unknown cell is free),
senses every cell within Chebyshev radius ``--radius`` after each move, tells its planner
what changed, replans and takes the first move of its plan: :func:`astar_study.navigate`,
whose docstring states the loop. Every planner drives the same robot on the same seeded
maps (random, ``--size`` squared, ``--density`` obstacles, start and goal in opposite
corners, connected on the true map), interleaved map by map:

- ``dstar_lite``: one :class:`astar_study.DStarLite`; after every sensing that changed
  the known map, ``update`` with the changed cells, then ``plan`` (``replan="change"``);
- ``astar_every_change``: the issue's "repeated A*": :func:`astar_study.search`'s A*
  (the package's best-first kernel, ``best_first``), from the robot's cell to the goal,
  from scratch on the known map, after every sensing that changed it
  (``replan="change"``), nothing kept between searches but the thread's workspace;
- ``dstar_lite_path`` and ``astar_path_blocked``: the same two planners, planning only
  when the remaining plan is no longer legal on the known map (``replan="path"``;
  under the freespace assumption cells only get blocked, so a still-legal plan is still
  optimal: the cheapest correct rule for A*). D* Lite still gets every update.

Both planners run in the same harness: one ``navigate(..., compiled=True)`` call per run,
whose whole loop (sensing, updates, plans, moves) is one compiled call
(:mod:`astar_study.kernels.robot`): D* Lite's ``update`` and ``plan`` kernels or A*'s
``best_first`` called from the same compiled loop, so that the ratio measures the
algorithms, not Python calls. The time of a run is the whole ``navigate`` call, CPU time
of this thread (``time.thread_time``) and wall time: argument checks, the first sensing,
building the planner (D* Lite's ``initialize`` sets every cell; A* reuses its thread's
workspace, as every search does), and the loop. For reference the same runs through
the Python loop (``compiled=False``: a Python call per sensing, update, plan and move,
as before the compiled loop existed) are timed too. Then D* Lite's queue work per plan
(from the same runs through the planner's own API), the cost of one change (on a fully
known map, a cell in the middle of the current path is blocked, and ``update`` + ``plan``
is timed against the cells it re-expands times the time of one A* expansion: through the
API, and inside one compiled call with a cycle counter), and the memory of D* Lite's
state per cell.

    python benchmarks/replanning.py [--fast] [--runs 10] [--size 256] [--radius 2]
                                    [--best-of 5]

The targets: D* Lite's total expansions at most 1/5 of repeated A*'s
(median over runs), its total time at most 1/3; one update + plan within 10x the time
of one A* expansion per re-expanded cell.
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from llvmlite import ir
from numba import njit, types
from numba.core import cgutils
from numba.extending import intrinsic

import astar_study as ast
from astar_study.kernels import dstar, keyed
from machine import StealMeter, machine_reference, reference_text, steal_text

CONV = ast.MOVINGAI  # octile steps and heuristic, no corner cutting
#: (row name, navigate's planner, its replan rule)
PLANNERS = (("dstar_lite", "dstar_lite", "change"),
            ("astar_every_change", "astar", "change"),
            ("dstar_lite_path", "dstar_lite", "path"),
            ("astar_path_blocked", "astar", "path"))
#: Which row each D* Lite row is compared with.
PEERS = {"dstar_lite": "astar_every_change", "dstar_lite_path": "astar_path_blocked"}


def run(true_grid, start, goal, planner, replan, radius, compiled=True):
    """One robot run through :func:`astar_study.navigate`, timed as a whole: its figures."""
    w0, c0 = time.perf_counter(), time.thread_time()
    res = ast.navigate(true_grid, start, goal, planner, radius, conventions=CONV,
                       replan=replan, compiled=compiled)
    cpu, wall = time.thread_time() - c0, time.perf_counter() - w0
    return dict(reached=res.reached, cost=res.cost, steps=res.moves, plans=res.replans + 1,
                expanded=res.expanded, cpu=cpu, seconds=wall,
                trajectory=res.trajectory)


def sense(true_grid, known, cell, radius):
    """Write the true state of the cells within Chebyshev ``radius`` of ``cell`` into
    ``known``; return those that changed, (k, 2), and their true values."""
    r, c = cell
    r0, c0 = max(r - radius, 0), max(c - radius, 0)
    window = (slice(r0, r + radius + 1), slice(c0, c + radius + 1))
    diff = np.argwhere(true_grid[window] != known[window]) + (r0, c0)
    values = true_grid[diff[:, 0], diff[:, 1]]
    known[diff[:, 0], diff[:, 1]] = values
    return diff, values


def queue_work(true_grid, start, goal, radius):
    """D* Lite's loop through its own API, as ``dstar_lite`` runs it (a radius of 1 or
    more: the cells of a move are sensed with the robot's): plans, expansions,
    underconsistent ones, queue insertions and key changes (pushes less insertions: key
    decreases, and re-keys of popped cells whose key k_m made stale), summed over the
    run; and the run's trajectory."""
    known = np.zeros_like(true_grid)
    sense(true_grid, known, start, radius)
    planner = ast.DStarLite(known, start, goal, CONV)
    cell, trajectory = start, [start]
    plans = [planner.plan()]
    while cell != goal and plans[-1].found:
        path = plans[-1].path
        for i in range(1, len(path)):  # follow the plan until sensing changes the map
            cell = (int(path[i, 0]), int(path[i, 1]))
            planner.move_to(cell)
            trajectory.append(cell)
            diff, values = sense(true_grid, known, cell, radius)
            if len(diff):
                planner.update(diff, values)
                plans.append(planner.plan())
                break
    expanded, reopened, generated, pushes = (
        sum(getattr(p, k) for p in plans)
        for k in ("expanded", "reopened", "generated", "pushes"))
    return dict(plans=len(plans), expanded=expanded, reopened=reopened,
                generated=generated, rekeys=pushes - generated,
                queued=int(planner._heap[2][0]), trajectory=np.array(trajectory))


@intrinsic
def cycles(typingctx):
    """The processor's cycle counter (``llvm.readcyclecounter``: rdtsc, which counts at a
    constant rate on current x86), for timing inside a compiled loop."""

    def codegen(context, builder, signature, args):
        fnty = ir.FunctionType(ir.IntType(64), [])
        fn = cgutils.get_or_insert_function(builder.module, fnty, "llvm.readcyclecounter")
        return builder.call(fn, [])

    return types.int64(), codegen


@njit
def _counter():
    return cycles()


def cycle_rate():
    """Cycle counts per second of :func:`cycles` (over 50 ms of perf_counter)."""
    _counter()
    c0, t0 = _counter(), time.perf_counter()
    while time.perf_counter() - t0 < 0.05:
        pass
    return (_counter() - c0) / (time.perf_counter() - t0)


@njit
def _timed_changes(field, rule, ends, heap, trail_state, cells, repeat, out):
    """For each cell of ``cells`` (k, 2): block it, ``update`` + ``plan`` (the kernels
    DStarLite.update and DStarLite.plan call), timed by :func:`cycles`, then free it
    again untimed, ``repeat`` times: ``out[i]`` = (fewest cycles, cells re-expanded)."""
    trail, togo, m = trail_state
    block = np.ones(1, dtype=np.bool_)
    free = np.zeros(1, dtype=np.bool_)
    robot = ends[1]
    for i in range(cells.shape[0]):
        one = cells[i:i + 1]
        best = np.int64(1) << 62
        expanded = 0
        for _ in range(repeat):
            t0 = cycles()
            dstar.update(field, rule, ends, heap, one, block, robot, False)
            counts, _, _, _, _, trail, togo, m = dstar.plan(field, rule, ends, heap, trail,
                                                            togo, m)
            t1 = cycles()
            best = min(best, t1 - t0)
            expanded = counts[0]
            dstar.update(field, rule, ends, heap, one, free, robot, False)
            _, _, _, _, _, trail, togo, m = dstar.plan(field, rule, ends, heap, trail, togo,
                                                       m)
        out[i, 0] = best
        out[i, 1] = expanded
    return trail, togo, m


@njit
def _rekeys(k1, k2, raise_by):
    """Cycles of re-keying the top of a keyed heap of the entries (k1, k2) once per value
    of ``raise_by``, raising its k1 by it: what D* Lite does to a popped cell whose key
    k_m made stale."""
    heap = keyed.keyed_heap(k1.shape[0])
    kh = keyed.keyed_pointers(heap)
    for i in range(k1.shape[0]):
        keyed.keyed_push(kh, i, k1[i], k2[i])
    t0 = cycles()
    for j in range(raise_by.shape[0]):
        a, b, u = keyed.keyed_top(kh)
        keyed.keyed_update(kh, u, a + raise_by[j], b)
    return cycles() - t0


def rekey_seconds(n, rate, repeat=5, steps=20000):
    """Seconds per re-key of :func:`_rekeys` on ``n`` random keys (k1 in [100, 120), k2
    in [0, 100), raised by up to 2), best of ``repeat`` seeds."""
    best = np.inf
    for seed in range(repeat):
        rng = np.random.default_rng(seed)
        best = min(best, _rekeys(100.0 + 20.0 * rng.random(n), 100.0 * rng.random(n),
                                 2.0 * rng.random(steps)))
    return best / rate / steps


def change_cells(true_grid, start, goal, count):
    """``count`` cells of the middle of the optimal path (seeded), to block one by one."""
    path = ast.DStarLite(true_grid, start, goal, CONV).plan().path
    rng = np.random.default_rng(0)
    at = rng.choice(np.arange(2, len(path) - 2), size=min(count, len(path) - 4),
                    replace=False)
    return np.ascontiguousarray(path[at])


def one_change_api(true_grid, start, goal, picks, repeat):
    """Block each cell of ``picks`` on the fully known map: (seconds of ``update`` +
    ``plan`` through the API, cells re-expanded) per cell, best of ``repeat`` (each
    blocked, then freed again untimed)."""
    planner = ast.DStarLite(true_grid, start, goal, CONV)
    planner.plan()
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
    return out


def one_change_kernel(true_grid, start, goal, picks, repeat, rate):
    """:func:`one_change_api` inside one compiled call (:func:`_timed_changes`): the
    same kernels on the same planner state, without the Python calls."""
    planner = ast.DStarLite(true_grid, start, goal, CONV)
    planner.plan()
    out = np.zeros((len(picks), 2), dtype=np.int64)
    planner._trail, planner._togo, planner._m = _timed_changes(
        planner._field, planner._rule, planner._ends(), planner._heap,
        (planner._trail, planner._togo, planner._m), picks, repeat, out)
    return [(c / rate, int(e)) for c, e in out]


def astar_per_expansion(true_grid, start, goal, repeat):
    """Seconds per expansion of a from-scratch A* on the known map (best of ``repeat``)."""
    best = np.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        res = ast.search(true_grid, start, goal, "astar", CONV)
        best = min(best, time.perf_counter() - t0)
    return best / res.expanded


def warm(radius):
    """Compile (or load) everything timed, outside the timings."""
    g0 = ast.random_grid((12, 12), 0.2, 0, solvable=True, conventions=CONV).grid
    for _, planner, replan in PLANNERS:
        for compiled in (True, False):
            run(g0, (0, 0), (11, 11), planner, replan, radius, compiled)
    queue_work(g0, (0, 0), (11, 11), radius)
    picks = change_cells(g0, (0, 0), (11, 11), 2)
    one_change_api(g0, (0, 0), (11, 11), picks, 1)
    one_change_kernel(g0, (0, 0), (11, 11), picks, 1, 1.0)
    astar_per_expansion(g0, (0, 0), (11, 11), 1)
    rekey_seconds(16, 1.0, 1, 10)


def change_lines(name, rows):
    """The one-change summary lines of ``rows`` ((seconds, re-expanded, seconds per
    expansion of A* on the same map) per cell)."""
    secs = np.array([t for t, _, _ in rows])
    exps = np.array([e for _, e, _ in rows])
    per = np.array([p for _, _, p in rows])
    ok = exps > 0
    ratio = secs[ok] / (exps[ok] * per[ok])
    lines = [f"  {name}: update + plan median {np.median(secs) * 1e6:.1f} us; "
             f"time / (re-expanded x one A* expansion): median {np.median(ratio):.2f}, "
             f"max {ratio.max():.2f}; within the target of 10: {int((ratio <= 10).sum())}"
             f"/{len(ratio)}"]
    small, big = ok & (exps <= 10), exps >= 100
    if small.any():
        lines.append(f"    changes re-expanding 1-10 cells ({int(small.sum())}): median "
                     f"{np.median(secs[small]) * 1e6:.2f} us, ratio "
                     f"{np.median(secs[small] / (exps[small] * per[small])):.2f}")
    if big.any():
        lines.append(f"    changes re-expanding 100 cells or more ({int(big.sum())}): "
                     f"median {np.median(secs[big] / exps[big]) * 1e9:.0f} ns per "
                     f"re-expanded cell, ratio "
                     f"{np.median(secs[big] / (exps[big] * per[big])):.2f}")
    return lines


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--fast", action="store_true", help="a quick run: 3 maps of 64 x 64")
    ap.add_argument("--runs", type=int, default=10, help="seeded maps")
    ap.add_argument("--size", type=int, default=256)
    ap.add_argument("--density", type=float, default=0.2)
    ap.add_argument("--radius", type=int, default=2)
    ap.add_argument("--repeat", type=int, default=5, help="timings of one change")
    ap.add_argument("--best-of", type=int, default=5,
                    help="runs of each planner per map, the fastest kept")
    args = ap.parse_args()
    if args.fast:
        args.runs, args.size, args.repeat, args.best_of = 3, 64, 2, 1
    n = args.size
    warm(args.radius)
    names = [name for name, _, _ in PLANNERS]
    runs = {(k, c): [] for k in names for c in (True, False)}
    work = []
    reference = machine_reference()
    with StealMeter() as steal:
        for seed in range(args.runs):
            rg = ast.random_grid((n, n), args.density, seed, solvable=True,
                                 conventions=CONV)
            grid, start, goal = rg.grid, (0, 0), (n - 1, n - 1)
            best = {}
            for rep in range(args.best_of):  # the planners interleaved, best time kept
                order = PLANNERS if (seed + rep) % 2 == 0 else PLANNERS[::-1]
                for compiled in ((True, False) if rep % 2 == 0 else (False, True)):
                    for name, planner, replan in order:
                        r = run(grid, start, goal, planner, replan, args.radius, compiled)
                        key = (name, compiled)
                        if key not in best or r["cpu"] < best[key]["cpu"]:
                            best[key] = r
            for key, r in best.items():
                runs[key].append(r)
            work.append(queue_work(grid, start, goal, args.radius))
        rate = cycle_rate()
        change_api, change_kernel, a_per_exp = [], [], []
        for seed in range(min(args.runs, 3)):
            rg = ast.random_grid((n, n), args.density, 100 + seed, solvable=True,
                                 conventions=CONV)
            grid, start, goal = rg.grid, (0, 0), (n - 1, n - 1)
            picks = change_cells(grid, start, goal, 30)
            before = astar_per_expansion(grid, start, goal, args.repeat)
            api = one_change_api(grid, start, goal, picks, args.repeat)
            kernel = one_change_kernel(grid, start, goal, picks, args.repeat, rate)
            per = min(before, astar_per_expansion(grid, start, goal, args.repeat))
            a_per_exp.append(per)  # A* on this map, timed before and after its changes
            change_api += [(t, e, per) for t, e in api]
            change_kernel += [(t, e, per) for t, e in kernel]
    print(f"Replanning in unknown terrain: {args.runs} seeded {n} x {n} maps, "
          f"{args.density:.0%} obstacles, sensor radius {args.radius} (Chebyshev), "
          f"freespace assumption, {CONV.connectivity}-connected octile, corner rule "
          f"{CONV.corner_cutting!r}")
    print(f"(the machine is shared with other jobs: times are of one run, the planners "
          f"interleaved map by map, the fastest of {args.best_of} runs each; a run's time "
          "is its whole navigate call)\n")
    for compiled in (True, False):
        print("The loop compiled (navigate(..., compiled=True)): the targets" if compiled
              else "\nThe Python loop (navigate(..., compiled=False)), for reference")
        print(f"{'planner':<20} {'reached':>7} {'steps':>6} {'plans':>6} {'cost':>9} "
              f"{'expanded':>10} {'cpu s':>8} {'wall s':>8}   (medians over maps)")
        for name in names:
            rs = runs[(name, compiled)]
            m = {k: float(np.median([r[k] for r in rs]))
                 for k in ("steps", "plans", "cost", "expanded", "cpu", "seconds")}
            print(f"{name:<20} {sum(r['reached'] for r in rs):>4}/{len(rs):<2} "
                  f"{m['steps']:>6.0f} {m['plans']:>6.0f} {m['cost']:>9.2f} "
                  f"{m['expanded']:>10.0f} {m['cpu']:>8.5f} {m['seconds']:>8.5f}")
        for name, base in PEERS.items():
            d, b = runs[(name, compiled)], runs[(base, compiled)]
            ratios = {k: np.median([x[k] / y[k] for x, y in zip(d, b)])
                      for k in ("expanded", "cpu", "seconds")}
            per_plan = np.median([y["cpu"] / y["plans"] for y in b])
            per_step = np.median([x["cpu"] / x["steps"] for x in d])
            same = np.median([abs(x["cost"] - y["cost"]) for x, y in zip(d, b)])
            print(f"  {name} / {base} (medians of the per-map ratios): expansions "
                  f"{ratios['expanded']:.3f}, CPU time {ratios['cpu']:.3f}, wall time "
                  f"{ratios['seconds']:.3f}; D* Lite {per_step * 1e6:.1f} us per step, "
                  f"A* {per_plan * 1e6:.1f} us per search; travelled cost, median "
                  f"|D* Lite - A*| {same:.2f}")
    print("  (targets, dstar_lite against astar_every_change with the loop compiled: "
          "expansions <= 0.2, CPU time <= 0.333; travelled costs differ where equal-cost "
          "plans are broken differently and lead the robot past different cells)")
    same = sum(np.array_equal(w["trajectory"], r["trajectory"])
               for w, r in zip(work, runs[("dstar_lite", True)]))
    med = {k: float(np.median([w[k] / w["plans"] for w in work]))
           for k in ("expanded", "reopened", "generated", "rekeys")}
    print(f"\nD* Lite's queue work per plan (dstar_lite, through the planner's API; the "
          f"same trajectory as the compiled run on {same}/{len(work)} maps): "
          f"{med['expanded']:.1f} expansions ({med['reopened']:.1f} underconsistent), "
          f"{med['generated']:.1f} insertions, {med['rekeys']:.1f} key changes (mostly "
          "popped cells whose key k_m made stale, re-keyed and put back), medians over maps")
    queued = int(np.median([w["queued"] for w in work]))
    rekey = rekey_seconds(max(queued, 2), rate)
    floor = np.median([w["rekeys"] * rekey / y["cpu"]
                       for w, y in zip(work, runs[("astar_every_change", True)])])
    print(f"  its key changes alone, at {rekey * 1e9:.0f} ns each (re-keying the top of a "
          f"keyed heap of {queued} random entries, the median queue at the end of a run), "
          f"take {floor:.3f} of astar_every_change's CPU time (median over maps): a floor "
          "of the CPU-time ratio before any expansion")
    print(f"\nOne change on a known {n} x {n} map: a path cell blocked, update + plan, "
          f"{len(change_api)} cells, best of {args.repeat}")
    print(f"  A* from scratch on the same maps, through ast.search, best of {args.repeat} "
          "before and after each map's changes: "
          + ", ".join(f"{p * 1e9:.0f}" for p in a_per_exp) + " ns per expansion (each "
          "change is set against its own map's)")
    exps = np.array([e for _, e, _ in change_api])
    print(f"  re-expanded cells: median {np.median(exps):.0f} (min {exps.min()}, max "
          f"{exps.max()})")
    for line in change_lines("through the API (planner.update + planner.plan)", change_api):
        print(line)
    for line in change_lines("inside one compiled call (the same kernels, cycle counter)",
                             change_kernel):
        print(line)
    same = sum(a[1] == k[1] for a, k in zip(change_api, change_kernel))
    print(f"  (the two re-expand the same cells on {same}/{len(change_api)} changes)")
    planner = ast.DStarLite(np.zeros((n, n), bool), (0, 0), (n - 1, n - 1), CONV)
    sb = planner.state_bytes()
    print(f"\nD* Lite's state: {sb} bytes for {n * n} cells = {sb / (n * n):.0f} bytes "
          "per cell (g, rhs as floats and as exact move counts, the known map, the keyed "
          "heap's 32-byte record and position, the cell's index on the last path)")
    print(f"\nCPU time stolen by the hypervisor: {steal_text(steal.share)}")
    print(f"The machine at the start: {reference_text(reference)}; at the end: "
          f"{reference_text(machine_reference())}")


if __name__ == "__main__":
    main()
