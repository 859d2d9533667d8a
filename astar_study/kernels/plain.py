"""A straightforward Numba A*: the yardstick of the speed target, not one of our kernels.

The performance issue asks for 10 M expansions/s from A* under MOVINGAI on 1024 x 1024
maps at 20 % and says that a straightforward Numba A* reaches about 6 M on such a
machine. This is that A*, timed by the bench beside ours on the same instances
(``python -m astar_study.bench``) so that every run shows what the machine gives the
yardstick at that moment (this VM's speed drifts 1.5-2x within hours):

* 8 neighbours, no corner cutting, octile costs summed move by move, octile h;
* a binary heap of (f, cell) with lazy deletion, ties in whatever order the heap leaves
  them (``ties=True``: the package's heap and MOVINGAI's tie rule, f then the larger g
  then first in, which every count of the package depends on);
* a closed flag per cell, g reset to inf before each run; no parents, no path, no
  counts but expansions.

Its expansions differ slightly from ours (ties, and sums that round differently along
different paths); its cost agrees with ours to rounding.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .moves import DC8, DR8
from .queues import _heap_pop, _heap_push, heap_arrays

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


def workspace(n: int, ties: bool = False) -> tuple:
    """The arrays of :func:`plain_astar` for grids of up to ``n`` cells, allocated once
    and reused, as our searches reuse theirs (fresh memory would add a page fault per 4
    KiB to every call). The heap holds every push of a search: a cell is pushed at most
    once per expanded neighbour, so at most 8 n entries (the start once). Only the heap
    that ``ties`` uses is that large."""
    cap, cap_ties = (1, 8 * n) if ties else (8 * n, 1)
    return (np.empty(n), np.empty(n, np.bool_), np.empty(cap), np.empty(cap, np.int64)
            ) + tuple(heap_arrays(cap_ties))


@njit(cache=True, nogil=True)
def plain_astar(blocked, rows, cols, start, goal, reps, ties, ws):
    """``reps`` runs of the straightforward A* from flat cell ``start`` to ``goal`` in a
    :func:`workspace` (``ws``); ``ties``: the package's heap and tie rule. Returns
    (expansions, cost) of the last run (cost inf when the goal is unreachable)."""
    g, closed, hf, hc, tf, tt, ts, tc = ws
    gr = goal // cols
    gc = goal % cols
    expanded = 0
    for _ in range(reps):
        g[:] = np.inf
        closed[:] = False
        g[start] = 0.0
        h0 = _octile(start // cols, start % cols, gr, gc)
        if ties:
            _heap_push(tf, tt, ts, tc, 0, h0, -0.0, 0, start)
        else:
            _push(hf, hc, 0, h0, start)
        size = 1
        seq = 1
        expanded = 0
        while size > 0:
            if ties:
                _, x = _heap_pop(tf, tt, ts, tc, size)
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
                dr = DR8[k]
                dc = DC8[k]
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
                        _heap_push(tf, tt, ts, tc, size, fy, -gy, seq, y)
                    else:
                        _push(hf, hc, size, fy, y)
                    size += 1
                    seq += 1
    return expanded, g[goal]
