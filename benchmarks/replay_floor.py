"""The floor under an A* expansion: its neighbour scan alone, with no open list (not part
of the tests).

docs/performance.md's target is 10 M expansions/s (100 ns each) under MOVINGAI on 1024 x
1024 maps at 20 %. This script separates the open list from the rest: it records the
expansion order of our A* on the bench's seeded instances (``bench.make_instances``),
then replays only the work every A* does per expansion in that order: the 8 neighbours'
bounds, obstacle and corner tests, g + step against g of the neighbour, and for each
improved neighbour a new g, a parent and the octile h. No queue, no closed set, no stamps,
no counts. What is left of the 100 ns after this floor is the budget for the open list
and the bookkeeping.

Run: ``python benchmarks/replay_floor.py > data/results/replay_floor.md`` (about 30 s).
"""

from __future__ import annotations

import math
import time

import numpy as np
from numba import njit

import astar_study as ast
import bench
from astar_study import kernels as K

SQRT2 = math.sqrt(2.0)


@njit
def replay(blocked, rows, cols, order, goal, g, parent):
    """Relax the neighbours of ``order``'s cells, in that order (MOVINGAI moves)."""
    gr = goal // cols
    gc = goal % cols
    acc = 0.0
    for i in range(order.shape[0]):
        x = order[i]
        xr = x // cols
        xc = x % cols
        gx = g[x]
        for k in range(8):
            dr = K.DR8[k]
            dc = K.DC8[k]
            yr = xr + dr
            yc = xc + dc
            if yr < 0 or yr >= rows or yc < 0 or yc >= cols:
                continue
            y = yr * cols + yc
            if blocked[y]:
                continue
            diagonal = dr != 0 and dc != 0
            if diagonal and (blocked[xr * cols + yc] or blocked[yr * cols + xc]):
                continue
            gy = gx + (SQRT2 if diagonal else 1.0)
            if gy < g[y]:
                g[y] = gy
                parent[y] = x
                a = abs(yr - gr)
                b = abs(yc - gc)
                acc += max(a, b) + (SQRT2 - 1.0) * min(a, b)
    return acc


@njit
def reset(g, start):
    for i in range(g.shape[0]):
        g[i] = np.inf
    g[start] = 0.0


def main() -> None:
    print("## The neighbour scan alone, replayed in A*'s expansion order (MOVINGAI, 20 %)\n")
    print("| size | seed | expansions | replay ns/expansion | our A* (time_query) ns/expansion |")
    print("|---|---|---|---|---|")
    for size, queries in ((64, 3), (256, 3), (1024, 3)):
        for inst in bench.make_instances(size, 0.2, queries, "movingai"):
            res = ast.search(inst.grid, inst.start, inst.goal, "astar", "movingai", trace=True)
            pops = res.trace[res.trace["event"] == "pop"]
            order = (pops["row"].to_numpy() * size + pops["col"].to_numpy()).astype(np.int64)
            blocked = np.ascontiguousarray(inst.grid, dtype=np.bool_).reshape(-1)
            g = np.empty(size * size)
            parent = np.empty(size * size, np.int32)
            s = inst.start[0] * size + inst.start[1]
            t = inst.goal[0] * size + inst.goal[1]
            reset(g, s)
            replay(blocked, size, size, order, t, g, parent)  # compile, warm
            reps = max(3, int(2e6 // len(order)))
            best_reset = best_total = math.inf
            for _ in range(5):
                t0 = time.perf_counter()
                for _ in range(reps):
                    reset(g, s)
                best_reset = min(best_reset, (time.perf_counter() - t0) / reps)
                t0 = time.perf_counter()
                for _ in range(reps):
                    reset(g, s)
                    replay(blocked, size, size, order, t, g, parent)
                best_total = min(best_total, (time.perf_counter() - t0) / reps)
            floor = (best_total - best_reset) / len(order) * 1e9
            ours = ast.time_query(inst.grid, inst.start, inst.goal, "astar", "movingai")
            print(f"| {size} | {inst.seed} | {len(order)} | {floor:.0f} | "
                  f"{ours / res.expanded * 1e9:.0f} |")


if __name__ == "__main__":
    main()
