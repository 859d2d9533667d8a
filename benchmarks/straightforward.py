"""How far our A* is from a straightforward Numba A*, and why (not part of the tests).

The performance issue sets 10 M expansions/s for A* under MOVINGAI on 1024 x 1024 maps at
20 % and says a straightforward Numba A* reaches about 6 M. This script times, on the
bench's own seeded instances (``astar_study.bench.make_instances``):

1. ``plain``: a straightforward Numba A*: 8 neighbours, no corner cutting, octile costs
   summed move by move, a binary heap on f alone (ties in whatever order the heap
   leaves them), a closed flag, g reset to inf before each run.
2. ``plain + ties``: the same with the package's heap and the MOVINGAI tie rule (f, then
   larger g, then first in), which every count in this package depends on.
3. ``ours``: ``astar_study.time_query`` (the package's kernel, MOVINGAI conventions).

Each is timed by repeating the query inside one call (best of 3), as ``time_query`` does.
The bare searches are deliberately minimal (no parent pointers, no path, no counts but
expansions); their expansions differ slightly from ours because of their ties and sums.

Run: ``python benchmarks/straightforward.py`` (about 1 minute) or ``--size 256``.
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np
from numba import njit

import astar_study as ast
from astar_study import bench
from astar_study import kernels as K

SQRT2 = math.sqrt(2.0)


@njit(inline="always")
def _octile(r, c, gr, gc):
    dy = abs(r - gr)
    dx = abs(c - gc)
    return (max(dx, dy) - min(dx, dy)) + SQRT2 * min(dx, dy)


@njit(inline="always")
def _push(hf, hc, size, f, cell):
    i = size
    while i > 0:
        up = (i - 1) >> 1
        if hf[up] <= f:
            break
        hf[i] = hf[up]
        hc[i] = hc[up]
        i = up
    hf[i] = f
    hc[i] = cell


@njit(inline="always")
def _pop(hf, hc, size):
    top = hc[0]
    last = size - 1
    f = hf[last]
    cell = hc[last]
    i = 0
    while True:
        b = 2 * i + 1
        if b >= last:
            break
        if b + 1 < last and hf[b + 1] < hf[b]:
            b += 1
        if hf[b] >= f:
            break
        hf[i] = hf[b]
        hc[i] = hc[b]
        i = b
    hf[i] = f
    hc[i] = cell
    return top


@njit
def plain_astar(blocked, rows, cols, start, goal, reps, ties):
    """``reps`` runs of the bare A*; ``ties``: the package's heap and tie rule."""
    n = rows * cols
    g = np.empty(n)
    closed = np.empty(n, np.bool_)
    hf = np.empty(n)
    hc = np.empty(n, np.int64)
    tf, tt, ts, tc = K.heap_arrays(n)
    gr = goal // cols
    gc = goal % cols
    expanded = 0
    for _ in range(reps):
        g[:] = np.inf
        closed[:] = False
        g[start] = 0.0
        h0 = _octile(start // cols, start % cols, gr, gc)
        if ties:
            K._heap_push(tf, tt, ts, tc, 0, h0, -0.0, 0, start)
        else:
            _push(hf, hc, 0, h0, start)
        size = 1
        seq = 1
        expanded = 0
        while size > 0:
            if ties:
                _, x = K._heap_pop(tf, tt, ts, tc, size)
            else:
                x = _pop(hf, hc, size)
            size -= 1
            if closed[x]:
                continue
            closed[x] = True
            expanded += 1
            if x == goal:
                break
            xr = x // cols
            xc = x % cols
            for k in range(8):
                dr = K.DR8[k]
                dc = K.DC8[k]
                yr = xr + dr
                yc = xc + dc
                if yr < 0 or yr >= rows or yc < 0 or yc >= cols:
                    continue
                y = yr * cols + yc
                if blocked[y] or closed[y]:
                    continue
                if dr != 0 and dc != 0:
                    if blocked[xr * cols + yc] or blocked[yr * cols + xc]:
                        continue
                    gy = g[x] + SQRT2
                else:
                    gy = g[x] + 1.0
                if gy < g[y]:
                    g[y] = gy
                    fy = gy + _octile(yr, yc, gr, gc)
                    if ties:
                        K._heap_push(tf, tt, ts, tc, size, fy, -gy, seq, y)
                    else:
                        _push(hf, hc, size, fy, y)
                    size += 1
                    seq += 1
    return expanded


def _timed(fn, reps):
    best = math.inf
    out = None
    for _ in range(3):
        t0 = time.perf_counter()
        out = fn(reps)
        best = min(best, (time.perf_counter() - t0) / reps)
    return best, out


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--size", type=int, default=1024)
    ap.add_argument("--density", type=float, default=0.2)
    ap.add_argument("--queries", type=int, default=3)
    args = ap.parse_args(argv)
    print(f"## Straightforward Numba A* vs ours: MOVINGAI, {args.size} x {args.size}, "
          f"{args.density:.0%}, bench seeds\n")
    print("| seed | engine | expansions | ms/query | M expansions/s |")
    print("|---|---|---|---|---|")
    for inst in bench.make_instances(args.size, args.density, args.queries, "movingai"):
        flat = np.ascontiguousarray(inst.grid, dtype=np.bool_).reshape(-1)
        rows, cols = inst.grid.shape
        s = inst.start[0] * cols + inst.start[1]
        t = inst.goal[0] * cols + inst.goal[1]
        ours = ast.search(inst.grid, inst.start, inst.goal, "astar", "movingai")
        reps = max(1, int(1e6 // max(ours.expanded, 1)))
        rows_out = []
        for name, ties in (("plain", False), ("plain + ties", True)):
            plain_astar(flat, rows, cols, s, t, 1, ties)  # compile
            sec, exp = _timed(lambda r, ties=ties: plain_astar(flat, rows, cols, s, t, r, ties),
                              reps)
            rows_out.append((name, exp, sec))
        sec = ast.time_query(inst.grid, inst.start, inst.goal, "astar", "movingai")
        rows_out.append(("ours (time_query)", ours.expanded, sec))
        for name, exp, sec in rows_out:
            print(f"| {inst.seed} | {name} | {exp} | {1e3 * sec:.1f} | {exp / sec / 1e6:.2f} |")


if __name__ == "__main__":
    main()
