"""The open lists of costed searches (``kernels.queues``): the costed bucket queue (whole
cell costs under the bucket queue's rules, ``costed_ring``) and the band queue (the other
costed best-first searches without h(parent) terms or V, ``band_scale``).

Two kinds of check, neither built from the package's own search:

- the queues alone, driven by random pushes and pops, pop in the order ``heapq`` gives the
  same entries keyed (f, tie key, sequence) (the sequence negated under LIFO);
- whole searches on costmaps equal a plain-Python heapq best-first search written here from
  the documented rules (the Conventions docstring and ``search``'s ``costs``): the same
  expanded, generated, pushed and reopened counts and the same path, so a queue changes
  neither the tie rule nor the order among equal keys.
"""

from __future__ import annotations

import heapq
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from numba import njit

import astar_study as ast
from astar_study.kernels.costmaps import scan_costs
from astar_study.kernels.queues import (
    BANDS,
    COSTED_RING_MAX,
    OpenList,
    band_pop,
    band_push,
    band_scale,
    band_start,
    bucket_arrays,
    bucket_cell,
    bucket_mark,
    bucket_pop_bits,
    bucket_push,
    bucket_start,
    costed_ring,
    heap_arrays,
)
from test_costs import optimum

SQRT2 = math.sqrt(2.0)
TIES = ("fifo", "lifo", "larger_g", "smaller_h")
# DR8 / DC8 order, the order the kernels generate moves in (their push order)
OFFSETS8 = [(-1, -1), (-1, 0), (-1, 1), (0, -1), (0, 1), (1, -1), (1, 0), (1, 1)]
OFFSETS4 = [(-1, 0), (0, -1), (0, 1), (1, 0)]


# --- the queues alone ------------------------------------------------------------------


@njit
def _run_bucket(kinds, fs, bs, ring, levels, lifo):
    """Replay pushes (kind 0: entry i at integer f ``fs[i]`` in list ``bs[i]``) and pops
    (kind 1) on a costed bucket queue holding entry 0 first; returns the popped cells."""
    hf, ht, hs, hc = heap_arrays(kinds.shape[0] + 1)
    bh, bt, bc, bm, bits = bucket_arrays(ring, levels)
    # the arrays themselves, not their pointers (queues.pointers): a pointer does not
    # keep its array alive, and this function holds no other reference to them
    ol = OpenList(hf, ht, hs, hc, bh, bt, bc, bm)
    bp = bits
    rmask = np.int64(ring - 1)
    bucket_start(ol, levels, 0, fs[0], bs[0], lifo, rmask)
    bucket_mark(bp, fs[0], bs[0], levels, rmask)
    out = np.empty(kinds.shape[0], dtype=np.int64)
    n = 0
    size = 1
    level = fs[0]
    for i in range(1, kinds.shape[0]):
        if kinds[i] == 0:
            bucket_push(ol, size, i, fs[i], bs[i], lifo, levels, rmask)
            bucket_mark(bp, fs[i], bs[i], levels, rmask)
            size += 1
        else:
            e, level = bucket_pop_bits(ol, bp, level, levels, rmask)
            out[n] = bucket_cell(ol, e)
            n += 1
    return out[:n]


@njit
def _run_bands(kinds, fs, ties, scale, lifo):
    """The same on a band queue (entry i at float f ``fs[i]`` with tie key ``ties[i]``)."""
    hf, ht, hs, hc = heap_arrays(kinds.shape[0] + 1)
    bh, bt, bc, bm, bits = bucket_arrays(BANDS, 1)
    ol = OpenList(hf, ht, hs, hc, bh, bt, bc, bm)  # (arrays: as in _run_bucket)
    hf[0] = fs[0]
    ht[0] = ties[0]
    hc[0] = 0
    state = band_start(ol, fs[0], scale)
    out = np.empty(kinds.shape[0], dtype=np.int64)
    n = 0
    for i in range(1, kinds.shape[0]):
        if kinds[i] == 0:
            _, state = band_push(ol, fs[i], ties[i], i, state, scale)
        else:
            _, _, cell, state = band_pop(ol, state, lifo)
            out[n] = cell
            n += 1
    return out[:n]


def _script(draw, n, first, push_key):
    """Random pushes and pops (a pop only of a non-empty queue) with heapq's pop order:
    ``push_key(rng_draw, last popped key)`` gives a pushed entry's (f, tie)."""
    kinds, keys = [0], [first]
    heap = [(first[0], first[1], 0)]
    want, last = [], first
    lifo = draw(st.booleans())
    for i in range(1, n):
        if heap and draw(st.integers(0, 2)) == 0:
            f, t, s = heapq.heappop(heap)
            want.append(abs(s))
            last = (f, t)
            kinds.append(1)
            keys.append(first)
        else:
            key = push_key(last)
            heapq.heappush(heap, (key[0], key[1], -i if lifo else i))
            kinds.append(0)
            keys.append(key)
    while heap:  # pop the rest
        f, t, s = heapq.heappop(heap)
        want.append(abs(s))
        kinds.append(1)
        keys.append(first)
    return np.array(kinds, np.int64), keys, want, lifo


@settings(max_examples=80, deadline=None)
@given(st.data(), st.integers(1, 300), st.sampled_from([4, 16, 64]), st.integers(1, 70))
def test_costed_bucket_pops_in_heapq_order(data, n, ring, levels):
    # pushes at f within [the last popped f, + ring - 1] (costed_ring's bound), in any of
    # the level's lists; the popped order is heapq's by (f, list, sequence)
    draw = data.draw

    def push_key(last):
        return (last[0] + draw(st.integers(0, ring - 1)), draw(st.integers(0, levels - 1)))

    first = (draw(st.integers(0, 50)), draw(st.integers(0, levels - 1)))
    kinds, keys, want, lifo = _script(draw, n, first, push_key)
    fs = np.array([k[0] for k in keys], np.int64)
    bs = np.array([k[1] for k in keys], np.int64)
    got = _run_bucket(kinds, fs, bs, ring, levels, lifo)
    assert got.tolist() == want


@settings(max_examples=80, deadline=None)
@given(st.data(), st.integers(1, 300), st.sampled_from([2.0 ** -3, 1.0, 64.0]))
def test_band_queue_pops_in_heapq_order(data, n, scale):
    # pushes at float f up to the ring's span above the last popped f, some below it
    # (an f that drops), with few distinct values so that equal keys are common
    draw = data.draw
    span = (BANDS - 4) / scale

    def push_key(last):
        step = draw(st.sampled_from([0.0, -0.5, 1.0 / 3.0, 1.0, SQRT2, span / 2, span]))
        tie = draw(st.sampled_from([0.0, -1.0, 2.5]))
        return (max(0.0, last[0] + step), tie)

    first = (draw(st.sampled_from([0.0, 7.25, 1000.0])), 0.0)
    kinds, keys, want, lifo = _script(draw, n, first, push_key)
    fs = np.array([k[0] for k in keys], np.float64)
    ties = np.array([k[1] for k in keys], np.float64)
    got = _run_bands(kinds, fs, ties, scale, lifo)
    assert got.tolist() == want


@njit
def _ring_of(whole, largest, h_scale, levels):
    return costed_ring(whole, largest, h_scale, levels)


@njit
def _scale_of(largest, g_step, h_rise):
    return band_scale(largest, g_step, h_rise)


def test_costed_ring_takes_whole_costs_only_and_covers_the_largest_rise():
    assert _ring_of(True, 9.0, 1.0, 10) == 16  # > 9 + 1 levels, a power of two
    assert _ring_of(True, 18.0, 2.0, 10) == 32  # > 18 + 2
    assert _ring_of(False, 9.0, 1.0, 10) == 0  # a fraction
    assert _ring_of(True, 9.0, 1.5, 10) == 0  # a fractional h scale
    assert _ring_of(True, float(COSTED_RING_MAX), 1.0, 10) == 0  # too many levels: the heap
    assert _ring_of(True, 9.0, 1.0, 1 << 21) == 0  # too many lists


def test_band_scale_is_a_power_of_two_whose_ring_spans_the_largest_rise():
    for costs, g_step, h_rise in [([1.0, 9.0, 2.0], SQRT2, 2.0), ([0.01, 0.02, 0.03], 1.0, 0.02),
                                  ([1e6, 1.0, 5.0], 1.0, 2.0), ([1.0, 1.0, 1.0], 0.0, 2.0)]:
        s = _scale_of(max(costs), g_step, h_rise)
        rise = g_step * max(costs) + h_rise
        assert s > 0 and math.log2(s) == int(math.log2(s))
        assert s * rise < BANDS - 4 <= 2.5 * s * rise
    assert _scale_of(np.inf, 1.0, 2.0) == 0.0


@settings(max_examples=60, deadline=None)
@given(st.integers(1, 40), st.integers(0, 2 ** 32 - 1), st.sampled_from(["whole", "frac", "big"]))
def test_scan_costs_agrees_with_numpy(n, seed, kind):
    """scan_costs's one pass against NumPy on the same cells: NaN anywhere, inf on a free
    cell, the finite free range, and the uint16 copy exactly where every free cost is
    whole and below 2**16 (obstacles' values, inf and fractions there, are not read)."""
    rng = np.random.default_rng(seed)
    grid = rng.random(n) < 0.3
    values = {"whole": rng.integers(0, 9, n).astype(float),
              "frac": rng.integers(1, 9, n) + rng.choice([0.0, 0.5], n),
              "big": rng.choice([1.0, 65535.0, 65536.0, 70000.0], n)}[kind]
    values[rng.random(n) < 0.1] = np.inf
    values[grid & (rng.random(n) < 0.3)] = 0.25  # obstacles' values are not read
    if rng.random() < 0.1:
        values[rng.integers(0, n)] = np.nan
    packed = np.empty(n, np.uint16)
    has_nan, inf_free, lo, hi, whole = scan_costs(values, grid, packed)
    assert has_nan == bool(np.isnan(values).any())
    if has_nan:
        return
    free = ~grid & (values != np.inf)
    assert inf_free == bool((~grid & (values == np.inf)).any())
    assert lo == (values[free].min() if free.any() else np.inf)
    assert hi == (values[free].max() if free.any() else -np.inf)
    fv = values[free]
    assert whole == bool(np.all((fv == np.floor(fv)) & (fv >= 0) & (fv < 65536)))
    if whole:
        assert np.array_equal(packed[free], fv.astype(np.uint16))
        assert not packed[~free].any()


def test_whole_costmaps_reach_the_kernel_as_uint16_and_search_the_same():
    """A costmap of whole costs goes to the kernel as uint16 cells, one of fractions (or
    of whole costs of 2**16 and more) as float64; both give every count and cost that
    the same search on float64 cells gives (the batch keeps float64)."""
    from astar_study.search import as_costs

    rng = np.random.default_rng(7)
    grid = rng.random((30, 30)) < 0.2
    grid[0, 0] = grid[-1, -1] = False
    rule = ast.Conventions(8, "unit", "chebyshev", "allowed", "expand", "larger_g")
    for costs, packed in [(rng.integers(1, 10, grid.shape).astype(float), True),
                          (rng.integers(1, 10, grid.shape) * 70000.0, False),
                          (rng.integers(1, 10, grid.shape) + 0.5, False)]:
        cm = as_costs(costs, grid)
        assert cm.whole == packed
        assert cm.cells.dtype == (np.uint16 if packed else np.float64)
        octile = ast.MOVINGAI.replace(corner_cutting="allowed")
        for conv in (rule, octile, octile.replace(cost_rule="mean")):
            one = ast.search(grid, (0, 0), (29, 29), "astar", conv, costs=costs)
            many = ast.search_many([grid], [(0, 0)], [(29, 29)], "astar", conv,
                                   costs=[costs])
            want = optimum(grid, costs, (0, 0), (29, 29), conv)  # scipy's Dijkstra
            assert one.cost == many.cost[0]
            assert math.isclose(one.cost, want, rel_tol=1e-12)
            assert one.expanded == many.expanded[0]


# --- whole searches against a heapq reference ----------------------------------------------


def _h(kind, r, c, gr, gc):
    dr, dc = abs(r - gr), abs(c - gc)
    if kind == "manhattan":
        return float(dr + dc)
    if kind == "octile":
        return float(max(dr, dc) - min(dr, dc)) + SQRT2 * float(min(dr, dc))
    if kind == "chebyshev":
        return float(max(dr, dc))
    if kind == "euclidean":
        return math.sqrt(float(dr * dr + dc * dc))
    return 0.0


def reference(grid, costs, start, goal, conv, algorithm, weight=1.0):
    """A*, Dijkstra, weighted A* or greedy search with a heapq open list keyed (f, tie
    key, sequence) and lazy deletion (an entry that is not its cell's latest, or whose
    cell is closed, is skipped), reopening closed cells improved on g; every h times the
    smallest free cost. Returns (expanded, generated, pushes, reopened, path)."""
    rows, cols = grid.shape
    blocked = grid | ~np.isfinite(costs)
    h_scale = float(costs[~blocked].min())
    hname = "zero" if algorithm == "dijkstra" else conv.heuristic
    g_coef = 0.0 if algorithm == "greedy" else 1.0
    w = weight if algorithm == "weighted_astar" else 1.0
    nbrs = OFFSETS8 if conv.connectivity == 8 else OFFSETS4

    def h(cell):
        return _h(hname, cell[0], cell[1], goal[0], goal[1]) * h_scale

    def legal(r, c, dr, dc):
        y = (r + dr, c + dc)
        if not (0 <= y[0] < rows and 0 <= y[1] < cols) or blocked[y]:
            return False
        if dr == 0 or dc == 0 or conv.corner_cutting == "allowed":
            return True
        a, b = blocked[r + dr, c], blocked[r, c + dc]
        return not (a and b) if conv.corner_cutting == "if_one_free" else not (a or b)

    g, parent, state, live = {start: 0.0}, {start: None}, {start: 1}, {}
    heap, seq = [], [0]
    counts = {"pushes": 0, "generated": 1, "expanded": 0, "reopened": 0}

    def push(cell, gy, hy):
        f = g_coef * gy + w * hy
        tie = {"larger_g": -gy, "smaller_h": hy}.get(conv.tie_break, 0.0)
        key = -seq[0] if conv.tie_break == "lifo" else seq[0]
        heapq.heappush(heap, (f, tie, key, cell))
        live[cell] = key
        seq[0] += 1
        counts["pushes"] += 1

    push(start, 0.0, h(start))
    found = start == goal
    while heap and not found:
        _, _, key, x = heapq.heappop(heap)
        if state[x] == 2 or key != live[x]:
            continue
        state[x] = 2
        counts["expanded"] += 1
        if conv.goal_test == "expand" and x == goal:
            found = True
            break
        for dr, dc in nbrs:
            if not legal(x[0], x[1], dr, dc):
                continue
            y = (x[0] + dr, x[1] + dc)
            step = SQRT2 if conv.step_cost == "octile" and dr and dc else 1.0
            cell = costs[y] if conv.cost_rule == "entered" else 0.5 * (costs[x] + costs[y])
            gy = g[x] + step * cell
            if y in state and not gy < g[y]:
                continue
            if y not in state:
                counts["generated"] += 1
            elif state[y] == 2:
                counts["reopened"] += 1
            g[y], parent[y], state[y] = gy, x, 1
            push(y, gy, h(y))
            if conv.goal_test == "generate" and y == goal:
                found = True
                break
    path = []
    if found:
        c = goal
        while c is not None:
            path.append(c)
            c = parent[c]
    return (counts["expanded"], counts["generated"], counts["pushes"], counts["reopened"],
            path[::-1])


def _instance(rng, side, kind):
    grid = rng.random((side, side)) < 0.2
    if kind == "whole":
        costs = rng.integers(1, 10, grid.shape).astype(float)
    elif kind == "big":  # whole, but too many levels for a bucket ring: the heap
        costs = rng.integers(1, 3 * COSTED_RING_MAX, grid.shape).astype(float)
    else:
        costs = rng.uniform(0.5, 6.0, grid.shape)
    costs[rng.random(grid.shape) < 0.05] = np.inf
    start = (int(rng.integers(side)), int(rng.integers(side)))
    goal = (int(rng.integers(side)), int(rng.integers(side)))
    for cell in (start, goal):
        grid[cell] = False
        costs[cell] = 2.0
    return grid, costs, start, goal


#: (connectivity, step cost, heuristic, cost kind, cost rule): the bucket queue's rules on
#: whole costs, then rules of the band queue (octile steps, fractions, the mean rule) and
#: of the heap (whole costs beyond the bucket ring).
RULES = [
    (8, "unit", "chebyshev", "whole", "entered"),
    (4, "unit", "manhattan", "whole", "entered"),
    (8, "octile", "octile", "whole", "entered"),
    (8, "octile", "euclidean", "real", "entered"),
    (8, "unit", "chebyshev", "real", "mean"),
    (4, "unit", "manhattan", "whole", "mean"),
    (8, "unit", "chebyshev", "big", "entered"),
]


@pytest.mark.parametrize("rule", RULES)
@pytest.mark.parametrize("tie", TIES)
def test_costed_searches_equal_the_heapq_reference(rule, tie):
    connectivity, step_cost, heuristic, kind, cost_rule = rule
    rng = np.random.default_rng(abs(hash((rule, tie))) % 2**32)
    for i in range(6):
        grid, costs, start, goal = _instance(rng, int(rng.integers(2, 24)), kind)
        conv = ast.Conventions(connectivity, step_cost, heuristic,
                               ("allowed", "if_one_free", "never")[i % 3],
                               "expand" if i % 2 else "generate", tie, cost_rule=cost_rule)
        for algorithm, weight in (("astar", 1.0), ("dijkstra", 1.0), ("weighted_astar", 1.5),
                                  ("greedy", 1.0)):
            res = ast.search(grid, start, goal, algorithm, conv, weight, costs=costs)
            want = reference(grid, costs, start, goal, conv, algorithm, weight)
            got = (res.expanded, res.generated, res.pushes, res.reopened,
                   [tuple(map(int, p)) for p in res.path])
            assert got == want, (algorithm, conv, i)


def test_search_many_mixes_costed_and_plain_queries_under_every_queue():
    # A batch's grid without a costmap, and BFS (its priority counts moves whatever the
    # costs), run uncosted in the costed specialisation, on the workspace's own queues;
    # the others on the costed bucket queue (whole costs) or the band queue (fractions).
    rng = np.random.default_rng(11)
    pyastar2d = ast.Conventions(8, "unit", "chebyshev", "allowed", "expand", "larger_g")
    grids, cost_list, starts, goals = [], [], [], []
    for kind in ("whole", None, "real", "whole"):
        grid, costs, start, goal = _instance(rng, 20, kind or "whole")
        grids.append(grid)
        cost_list.append(None if kind is None else costs)
        starts.append(start)
        goals.append(goal)
    for algorithm, conv in (("astar", pyastar2d), ("bfs", pyastar2d), ("astar", ast.MOVINGAI),
                            ("dijkstra", pyastar2d.replace(cost_rule="mean"))):
        out = ast.search_many(grids, starts, goals, algorithm, conv, costs=cost_list)
        for q in range(len(grids)):
            ref = ast.search(grids[q], starts[q], goals[q], algorithm, conv, costs=cost_list[q])
            got = (out.found[q], out.expanded[q], out.generated[q], out.pushes[q])
            assert got == (ref.found, ref.expanded, ref.generated, ref.pushes)
            if ref.found:
                assert out.cost[q] == ref.cost


_PLAIN_PYTHON = """
import json
import numpy as np
import astar_study as ast
rng = np.random.default_rng(12)
grid = rng.random((9, 11)) < 0.2
whole = rng.integers(1, 6, grid.shape).astype(float)
real = rng.uniform(0.5, 4.0, grid.shape)
grid[0, 0] = grid[8, 10] = False
rule = ast.Conventions(8, "unit", "chebyshev", "allowed", "expand", "larger_g")
out = [[r.expanded, r.pushes, r.cost] for r in (
    ast.search(grid, (0, 0), (8, 10), a, c, costs=k)
    for a in ("astar", "bfs", "weighted_astar") for c in (rule, ast.MOVINGAI)
    for k in (whole, real))]
many = ast.search_many([grid, grid, grid], [(0, 0)] * 3, [(8, 10)] * 3, "astar", rule,
                       costs=[whole, None, real])
print(json.dumps([out, many.expanded.tolist(), many.cost.tolist()]))
"""


def test_costed_queues_run_as_plain_python():
    """Under NUMBA_DISABLE_JIT=1 (pointers are the arrays themselves, bounds checked) the
    costed bucket and band queues, and the plain queues of searches not costed in a
    costed call, give the jitted results: no access outside their arrays."""
    import json
    import os
    import subprocess
    import sys

    runs = []
    for disable in ("1", "0"):
        env = dict(os.environ, NUMBA_DISABLE_JIT=disable)
        proc = subprocess.run([sys.executable, "-c", _PLAIN_PYTHON], env=env,
                              capture_output=True, text=True, timeout=600)
        assert proc.returncode == 0, proc.stderr[-2000:]
        runs.append(json.loads(proc.stdout.strip().splitlines()[-1]))
    assert runs[0] == runs[1]
