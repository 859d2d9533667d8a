"""Where D* Lite's time goes in the robot's compiled loop: each step of the loop timed by
the processor's cycle counter, and its queue's keys.

The loop is :func:`astar_study.kernels.robot.dstar_drive`'s with the sensor radius of
``--radius`` and a plan after every change (``replan="change"``), rebuilt here from the
same kernels so that each step can be timed: the move and its sensing, the requeue of
the changed cells' 3 x 3 blocks, ComputeShortestPath (:func:`~astar_study.kernels.dstar.
compute`) and the path's walk (``_new_trail``). The counter costs a few nanoseconds a
read, so the sum runs above the plain loop's time. Also printed: the queue's work per plan
(expansions, insertions, key changes) and, at the end of a run, the quantiles of the
queued keys' k1 above the least one, which a queue design has to serve.

    PYTHONPATH=benchmarks python benchmarks/dstar_profile.py [--size 256] [--runs 5]
"""

from __future__ import annotations

import argparse

import numpy as np
from numba import njit

import astar_study as ast
from astar_study.kernels.dstar import (
    Rule,
    _field_pointers,
    _heap_pointers,
    _new_trail,
    compute,
    ends_of,
)
from astar_study.kernels.jit import FOUND
from astar_study.kernels.keyed import KEY_WORDS
from astar_study.kernels.robot import (
    Drive,
    _append,
    _loop_buffers,
    _sense_disk,
    take_changes,
)
from astar_study.navigation import _sense_disk as _sense_window
from replanning import CONV, cycle_rate, cycles

#: The per-run sums of :func:`_drive`: cycles of each step, then counts.
STEPS = ("first plan", "move and sense", "requeue", "compute", "walk")
COUNTS = ("plans", "expanded", "insertions", "key changes")


@njit
def _drive(field, rule, ends, heap, trail_state, drive, acc):
    """dstar_drive's loop (a sensor radius of 1 or more, a plan after every change) with
    ``acc`` summing the cycles of each step (:data:`STEPS`) and the counts
    (:data:`COUNTS`). Returns the robot's last cell."""
    f = _field_pointers(field)
    kh = _heap_pointers(heap)
    r = Rule(*rule)
    d = Drive(*drive)
    source, robot, km, kmc = ends
    trail, togo, m = trail_state
    cols = d.cols
    out, vals, traj, _ = _loop_buffers(d, robot)
    t0 = cycles()
    compute(field, rule, ends, heap)
    status, _, _, trail, togo, m = _new_trail(f, r, ends_of(ends, cols), trail, togo, m)
    acc[0] += cycles() - t0
    last = robot
    nt = 1
    i = 0
    while robot != source and status == FOUND:
        ta = cycles()
        robot = trail[m - 2 - i]
        i += 1
        traj = _append(traj, nt, robot)
        nt += 1
        k = _sense_disk(d, d.true, f.blocked, robot, out, vals)
        tb = cycles()
        acc[1] += tb - ta
        if k == 0:
            continue
        km, kmc, last, _ = take_changes(f, r, kh, (source, robot, km, kmc), last, out,
                                        vals, k)
        tc = cycles()
        counts = compute(field, rule, (source, robot, km, kmc), heap)
        td = cycles()
        status, _, _, trail, togo, m = _new_trail(f, r, ends_of((source, robot, km, kmc),
                                                                cols), trail, togo, m)
        acc[2] += tc - tb
        acc[3] += td - tc
        acc[4] += cycles() - td
        acc[5] += 1
        acc[6] += counts[0]
        acc[7] += counts[1]
        acc[8] += counts[2] - counts[1]
        i = 0
    return robot


def profile(true_grid, start, goal, radius):
    """One run from ``start`` to ``goal``, the known map all free but the start's sensor
    window: (acc of :func:`_drive`, the queued keys' k1 less the least of them at the
    end)."""
    known = np.zeros_like(true_grid)
    _sense_window(known, true_grid, start, radius, None, 0)
    planner = ast.DStarLite(known, start, goal, CONV)
    rows, cols = true_grid.shape
    drive = (true_grid.reshape(-1), rows, cols, radius, -1, True, CONV.codes()[3],
             CONV.codes()[1])
    acc = np.zeros(len(STEPS) + len(COUNTS), dtype=np.int64)
    _drive(planner._field, planner._rule, planner._ends(), planner._heap,
           (planner._trail, planner._togo, planner._m), drive, acc)
    keys, _, size = planner._heap  # (keyed.KeyedHeap: records from position 1)
    queued = keys[KEY_WORDS:KEY_WORDS * (int(size[0]) + 1)].reshape(-1, KEY_WORDS)[:, 0]
    return acc, queued - queued.min() if len(queued) else queued


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--size", type=int, default=256)
    ap.add_argument("--density", type=float, default=0.2)
    ap.add_argument("--radius", type=int, default=2)
    ap.add_argument("--runs", type=int, default=5, help="seeded maps")
    args = ap.parse_args()
    if args.radius < 1:
        ap.error("--radius must be 1 or more (the loop senses after each move)")
    n = args.size
    rate = cycle_rate()
    warm = ast.random_grid((16, 16), args.density, 0, solvable=True, conventions=CONV)
    profile(warm.grid, (0, 0), (15, 15), args.radius)  # (compiles)
    total = np.zeros(len(STEPS) + len(COUNTS))
    gaps = []
    for seed in range(args.runs):
        rg = ast.random_grid((n, n), args.density, seed, solvable=True, conventions=CONV)
        acc, gap = profile(rg.grid, (0, 0), (n - 1, n - 1), args.radius)
        total += acc
        gaps.append(gap)
    runs = args.runs
    us = total[:len(STEPS)] / rate * 1e6 / runs
    plans = total[len(STEPS)] / runs
    print(f"D* Lite's compiled loop, {runs} seeded {n} x {n} maps, {args.density:.0%} "
          f"obstacles, sensor radius {args.radius}, a plan after every change "
          "(cycle counter; per run, means over maps)")
    share = us / us.sum()
    for name, t, s in zip(STEPS, us, share):
        print(f"  {name:15s} {t:9.0f} us  {s:6.1%}")
    print(f"  per plan ({plans:.0f} plans a run): requeue {us[2] / plans:.2f} us, "
          f"compute {us[3] / plans:.2f} us, walk {us[4] / plans:.2f} us")
    counts = total[len(STEPS) + 1:] / runs / plans
    print(f"  queue work per plan: {counts[0]:.1f} expansions, {counts[1]:.1f} insertions, "
          f"{counts[2]:.1f} key changes")
    gap = np.concatenate(gaps)
    q = np.quantile(gap, [0.1, 0.25, 0.5, 0.75, 0.9]) if len(gap) else []
    print(f"  queued keys at the end of a run ({len(gap) / runs:.0f} a run): k1 above the "
          "least, quantiles 10/25/50/75/90 %: " + ", ".join(f"{v:.1f}" for v in q))


if __name__ == "__main__":
    main()
