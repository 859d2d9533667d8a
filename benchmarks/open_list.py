"""Open-list experiments behind docs/performance.md's profile (not part of the tests).

Three measurements, each on seeded random maps at 20 % obstacles, corner to corner:

1. **Heap share.** A bare MOVINGAI A* records the exact sequence of its open-list
   operations (pushes with their keys, pops); replaying that sequence through the
   package's heap (``kernels.queues._heap_push`` / ``_heap_pop``) alone gives the heap's time
   per expansion, next to the full search's (``astar_study.time_query``).
2. **Heap variants** on the same replayed sequence: branch-free key comparison, sifts that
   move a hole instead of swapping, Floyd's pop, a 4-ary heap. Every variant must pop in
   the same order (the checksum column).
3. **Bucket queue vs binary heap** for integer priorities (pyastar2d's rule: unit moves,
   Chebyshev h, corners cut; FIFO ties; goal on expansion): a ring of 4 FIFO levels holds
   every live entry, since f changes by 0, 1 or 2 per move. Both must expand the same
   cells and find the same costs.

Run: ``python benchmarks/open_list.py`` (about 1 minute) or ``--quick``. Bare kernels
here are experiments, deliberately minimal; the package's kernels are in
``astar_study/kernels/`` (the open lists in ``queues.py``).
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from numba import njit

import astar_study as ast
from astar_study import kernels as K
from astar_study.conventions import CornerRule, Heuristic

OCTILE = np.int64(Heuristic.OCTILE)  # typed values, not IntEnum members: one signature
NEVER = np.int64(CornerRule.NEVER)
UNIT_CHEB = ast.Conventions(8, "unit", "chebyshev", "allowed", "expand", "fifo")


# --------------------------------------------------------------------------- 1. record


@njit
def record_ops(blocked, rows, cols, start, goal):
    """A bare MOVINGAI A* (larger-g ties) that logs its heap operations:
    rows (0, f, tie) for a push, (1, 0, 0) for a pop. Returns (ops, largest heap)."""
    n = rows * cols
    g = np.full(n, np.inf)
    closed = np.zeros(n, np.bool_)
    hf, ht, hs, hc = K.heap_arrays(n)
    ops = np.empty((4 * n, 3))
    no = 0
    gr, gc = goal // cols, goal % cols
    g[start] = 0.0
    h0 = K.heuristic(OCTILE, start // cols, start % cols, gr, gc)
    K.queues._heap_push(hf, ht, hs, hc, 0, h0, 0.0, 0, start)
    ops[0, 0], ops[0, 1], ops[0, 2] = 0.0, h0, 0.0
    no = 1
    size, seq, biggest = 1, 1, 1
    while size > 0:
        f, x = K.queues._heap_pop(hf, ht, hs, hc, size)
        size -= 1
        ops[no, 0] = 1.0
        no += 1
        xr, xc = x // cols, x % cols
        if closed[x] or f != g[x] + K.heuristic(OCTILE, xr, xc, gr, gc):
            continue
        closed[x] = True
        if x == goal:
            break
        for k in range(8):
            dr, dc = K.DR8[k], K.DC8[k]
            yr, yc = xr + dr, xc + dc
            if yr < 0 or yr >= rows or yc < 0 or yc >= cols:
                continue
            y = yr * cols + yc
            if blocked[y] or not K.corner_ok(blocked, cols, xr, xc, dr, dc, NEVER):
                continue
            gy = g[x] + K.step_cost(np.int64(1), dr, dc)
            if closed[y] or not gy < g[y]:
                continue
            g[y] = gy
            fy = gy + K.heuristic(OCTILE, yr, yc, gr, gc)
            K.queues._heap_push(hf, ht, hs, hc, size, fy, -gy, seq, y)
            size += 1
            seq += 1
            biggest = max(biggest, size)
            ops[no, 0], ops[no, 1], ops[no, 2] = 0.0, fy, -gy
            no += 1
    return ops[:no].copy(), biggest


# --------------------------------------------------------------------------- 2. variants


# The variants compare keys with the package's own comparisons (inlined): K.queues._before,
# with branches, and K.queues._before_flat, without.


@njit(inline="always")
def _hole_up(hf, ht, hs, hc, i, f, t, s, c, arity):
    while i > 0:
        p = (i - 1) // arity
        if not K.queues._before(f, t, s, hf[p], ht[p], hs[p]):
            break
        hf[i], ht[i], hs[i], hc[i] = hf[p], ht[p], hs[p], hc[p]
        i = p
    hf[i], ht[i], hs[i], hc[i] = f, t, s, c


@njit(inline="always")
def _hole_pop(hf, ht, hs, hc, size, arity, branchfree):
    top = hf[0] * hc[0]
    last = size - 1
    f, t, s, c = hf[last], ht[last], hs[last], hc[last]
    i = 0
    while True:
        b = arity * i + 1
        if b >= last:
            break
        for k in range(b + 1, min(b + arity, last)):
            if branchfree:
                b += np.int64(K.queues._before_flat(hf[k], ht[k], hs[k], hf[b], ht[b],
                                             hs[b])) * (k - b)
            elif K.queues._before(hf[k], ht[k], hs[k], hf[b], ht[b], hs[b]):
                b = k
        if not K.queues._before(hf[b], ht[b], hs[b], f, t, s):
            break
        hf[i], ht[i], hs[i], hc[i] = hf[b], ht[b], hs[b], hc[b]
        i = b
    hf[i], ht[i], hs[i], hc[i] = f, t, s, c
    return top


@njit(inline="always")
def _floyd_pop(hf, ht, hs, hc, size):
    top = hf[0] * hc[0]
    last = size - 1
    i = 0
    while True:
        b = 2 * i + 1
        if b >= last:
            break
        if b + 1 < last and K.queues._before(hf[b + 1], ht[b + 1], hs[b + 1], hf[b], ht[b], hs[b]):
            b += 1
        hf[i], ht[i], hs[i], hc[i] = hf[b], ht[b], hs[b], hc[b]
        i = b
    if i != last:
        _hole_up(hf, ht, hs, hc, i, hf[last], ht[last], hs[last], hc[last], 2)
    return top


def make_replay(variant):
    """A replay function for one variant (a constant of its own compiled function, so that
    the variants do not share one function's code layout and registers): it replays
    ``ops`` ``reps`` times and returns a checksum of the pop order. Variants: 0 the
    package's heap, 1 hole sifts, 2 hole + branch-free child choice, 3 Floyd, 4 4-ary."""
    arity = 4 if variant == 4 else 2
    branchfree = variant == 2

    @njit
    def replay(ops, cap, reps):
        hf, ht, hs, hc = K.heap_arrays(cap)
        check = 0.0
        for _ in range(reps):
            size = 0
            seq = 0
            for i in range(ops.shape[0]):
                if ops[i, 0] == 0.0:
                    if variant == 0:
                        K.queues._heap_push(hf, ht, hs, hc, size, ops[i, 1], ops[i, 2], seq, i)
                    else:
                        _hole_up(hf, ht, hs, hc, size, ops[i, 1], ops[i, 2], seq, i, arity)
                    size += 1
                    seq += 1
                else:
                    if variant == 0:
                        f, x = K.queues._heap_pop(hf, ht, hs, hc, size)
                        check += f * x
                    elif variant == 3:
                        check += _floyd_pop(hf, ht, hs, hc, size)
                    else:
                        check += _hole_pop(hf, ht, hs, hc, size, arity, branchfree)
                    size -= 1
        return check

    return replay


VARIANTS = ("package heap", "hole sifts", "hole + branch-free", "Floyd pop", "4-ary")
REPLAYS = [make_replay(v) for v in range(len(VARIANTS))]


# --------------------------------------------------------------------------- 3. buckets


@njit(inline="always")
def _cheb(r, c, gr, gc):
    return max(abs(r - gr), abs(c - gc))


@njit
def heap_unit_astar(blocked, rows, cols, start, goal):
    """Bare A*, pyastar2d's rule, FIFO ties, the package's binary heap."""
    n = rows * cols
    g = np.full(n, 1 << 30, np.int64)
    closed = np.zeros(n, np.bool_)
    hf, ht, hs, hc = K.heap_arrays(max(1024, n // 4))
    gr, gc = goal // cols, goal % cols
    g[start] = 0
    K.queues._heap_push(hf, ht, hs, hc, 0, float(_cheb(start // cols, start % cols, gr, gc)), 0.0,
                 0, start)
    size, seq, expanded = 1, 1, 0
    while size > 0:
        f, x = K.queues._heap_pop(hf, ht, hs, hc, size)
        size -= 1
        xr, xc = x // cols, x % cols
        if closed[x] or f != g[x] + _cheb(xr, xc, gr, gc):
            continue
        closed[x] = True
        expanded += 1
        if x == goal:
            break
        for k in range(8):
            yr, yc = xr + K.DR8[k], xc + K.DC8[k]
            if yr < 0 or yr >= rows or yc < 0 or yc >= cols:
                continue
            y = yr * cols + yc
            if blocked[y] or closed[y] or g[x] + 1 >= g[y]:
                continue
            g[y] = g[x] + 1
            if size >= hf.shape[0]:
                hf, ht, hs, hc, _ = K.make_room(hf, ht, hs, hc, np.empty((1, 8)), size,
                                                np.int64(0), np.int64(8), K.NO_TRACE)
            K.queues._heap_push(hf, ht, hs, hc, size, float(g[y] + _cheb(yr, yc, gr, gc)), 0.0, seq,
                         y)
            size += 1
            seq += 1
    return expanded, g[goal]


@njit
def _grown(a, cap):
    """``a`` copied into the front of a new array of ``cap`` entries."""
    b = np.empty(cap, a.dtype)
    b[: a.shape[0]] = a
    return b


@njit
def bucket_unit_astar(blocked, rows, cols, start, goal):
    """The same search with a bucket queue: a ring of 4 FIFO levels of linked entries
    (f of a live entry lies in [F, F + 2] while level F is expanded)."""
    n = rows * cols
    g = np.full(n, 1 << 30, np.int64)
    closed = np.zeros(n, np.bool_)
    ring = 4
    head = np.full(ring, -1, np.int64)
    tail = np.full(ring, -1, np.int64)
    cap = max(1024, n // 4)
    cell = np.empty(cap, np.int32)
    g_at = np.empty(cap, np.int64)
    nxt = np.empty(cap, np.int64)
    gr, gc = goal // cols, goal % cols
    g[start] = 0
    level = _cheb(start // cols, start % cols, gr, gc)
    cell[0], g_at[0], nxt[0] = start, 0, -1
    head[level % ring] = tail[level % ring] = 0
    used, live, expanded = 1, 1, 0
    while live > 0:
        lv = level % ring
        e = head[lv]
        if e < 0:
            level += 1
            continue
        head[lv] = nxt[e]
        if head[lv] < 0:
            tail[lv] = -1
        live -= 1
        x = cell[e]
        if closed[x] or g_at[e] != g[x]:
            continue
        closed[x] = True
        expanded += 1
        if x == goal:
            break
        xr, xc = x // cols, x % cols
        for k in range(8):
            yr, yc = xr + K.DR8[k], xc + K.DC8[k]
            if yr < 0 or yr >= rows or yc < 0 or yc >= cols:
                continue
            y = yr * cols + yc
            if blocked[y] or closed[y] or g[x] + 1 >= g[y]:
                continue
            g[y] = g[x] + 1
            if used >= cap:
                cap *= 2
                cell, g_at, nxt = _grown(cell, cap), _grown(g_at, cap), _grown(nxt, cap)
            cell[used], g_at[used], nxt[used] = y, g[y], -1
            to = (g[y] + _cheb(yr, yc, gr, gc)) % ring
            if tail[to] < 0:
                head[to] = used
            else:
                nxt[tail[to]] = used
            tail[to] = used
            used += 1
            live += 1
    return expanded, g[goal]


# --------------------------------------------------------------------------- main


def _best_of(fn, repeats):
    best = float("inf")
    out = None
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=[64, 256, 1024])
    ap.add_argument("--maps", type=int, default=5, help="seeded maps per size (part 3)")
    ap.add_argument("--quick", action="store_true", help="sizes 32 64, 2 maps")
    args = ap.parse_args(argv)
    if args.quick:
        args.sizes, args.maps = [32, 64], 2

    print("## 1-2. Heap share and heap variants (MOVINGAI A*, larger-g ties, seed 7)\n")
    print("| size | expansions | pushes | pops | largest heap | search ns/exp | "
          "package heap ns/exp | " + " | ".join(f"{v} ns/op" for v in VARIANTS)
          + " | same pop order |")
    print("|---" * (8 + len(VARIANTS)) + "|")
    for size in args.sizes:
        m = ast.random_grid((size, size), 0.2, 7, start=(0, 0), goal=(size - 1, size - 1),
                            solvable=True, conventions="movingai")
        ops, biggest = record_ops(m.grid.ravel(), size, size, 0, size * size - 1)
        res = ast.search(m.grid, m.start, m.goal, "astar", "movingai")
        search_ns = ast.time_query(m.grid, m.start, m.goal, "astar", "movingai") * 1e9
        reps = max(1, 2_000_000 // len(ops))
        per_op, checks = [], []
        for replay in REPLAYS:
            replay(ops, biggest + 8, 1)
            t, check = _best_of(lambda: replay(ops, biggest + 8, reps), 3)  # noqa: B023 (called at once)
            per_op.append(t / reps / len(ops) * 1e9)
            checks.append(check)
        pops = int((ops[:, 0] == 1.0).sum())
        heap_ns = per_op[0] * len(ops) / res.expanded
        print(f"| {size} | {res.expanded} | {len(ops) - pops} | {pops} | {biggest} | "
              f"{search_ns / res.expanded:.0f} | {heap_ns:.0f} | "
              + " | ".join(f"{x:.1f}" for x in per_op)
              + f" | {'yes' if len(set(checks)) == 1 else 'NO'} |")

    print("\n## 3. Bucket queue vs binary heap (unit moves, Chebyshev h, corners cut, "
          "FIFO ties)\n")
    print("| size | maps | heap ms/query | bucket ms/query | heap / bucket | "
          "bucket expansions/s | same expansions and costs |")
    print("|---|---|---|---|---|---|---|")
    for size in args.sizes:
        maps = [ast.random_grid((size, size), 0.2, s, solvable=True, conventions=UNIT_CHEB)
                for s in range(args.maps)]
        times = {heap_unit_astar: 0.0, bucket_unit_astar: 0.0}
        outs = {heap_unit_astar: [], bucket_unit_astar: []}
        for m in maps:
            b = m.grid.ravel()
            for fn in times:
                fn(b, size, size, 0, size * size - 1)
                t, out = _best_of(lambda: fn(b, size, size, 0, size * size - 1), 5)  # noqa: B023
                times[fn] += t / len(maps)
                outs[fn].append(out)
        exp = sum(e for e, _ in outs[bucket_unit_astar]) / len(maps)
        same = outs[heap_unit_astar] == outs[bucket_unit_astar]
        print(f"| {size} | {len(maps)} | {times[heap_unit_astar] * 1e3:.3f} | "
              f"{times[bucket_unit_astar] * 1e3:.3f} | "
              f"{times[heap_unit_astar] / times[bucket_unit_astar]:.2f} | "
              f"{exp / times[bucket_unit_astar]:.3g} | {'yes' if same else 'NO'} |")


if __name__ == "__main__":
    main()
