"""The layered queue (``kernels.layered_ok``): where A*, Dijkstra and JPS use it, and that
it pops in the heap's exact (f, tie key, sequence) order.

A* and Dijkstra are checked event for event against the plain-Python heapq reference
(``tests/reference.py``), which knows nothing of layers; JPS, which has no such
reference, against its own heap on the same queries (``jps_kernel(..., layered=False)``).
"""

from __future__ import annotations

import zlib

import numpy as np
import pytest
from numba import njit

import astar_study as ast
import test_differential as td
from astar_study import drivers
from astar_study import kernels as K
from astar_study import workspace as W
from astar_study.kernels import jps
from astar_study.workspace import Workspace
from cases import (
    assert_batch_equals_search,
    load,
    queue_of,
    random_instance,
    random_queries,
    spread,
)

# (connectivity, step_cost, heuristic): rules where A* gets the layered queue with
# larger_g or smaller_h ties (the bucket queue serves unit steps with integer h)
LAYERED_RULES = [(8, "octile", "octile"), (8, "octile", "chebyshev"), (8, "octile", "zero"),
                 (4, "octile", "manhattan"), (4, "unit", "octile")]


def test_layered_ok_only_where_f_is_exact_consistent_and_ties_go_to_larger_g():
    assert queue_of("astar", ast.MOVINGAI) == "layered"
    assert queue_of("dijkstra", ast.MOVINGAI) == "layered"
    assert queue_of("astar", ast.MOVINGAI.replace(tie_break="smaller_h")) == "layered"
    assert queue_of("astar", ast.MOVINGAI.replace(corner_cutting="allowed")) == "layered"
    # FIFO / LIFO ties, Euclidean h (floats), Manhattan on 8 neighbours (f can drop),
    # octile h with unit diagonals (inconsistent), h(parent) terms, V, weights, greedy
    assert queue_of("astar", ast.MOVINGAI.replace(tie_break="fifo")) == "heap"
    assert queue_of("astar", ast.MOVINGAI.replace(tie_break="lifo")) == "heap"
    assert queue_of("astar", ast.MOVINGAI.replace(heuristic="euclidean")) == "heap"
    assert queue_of("astar", ast.MOVINGAI.replace(heuristic="manhattan")) == "heap"
    assert queue_of("astar", ast.Conventions(8, "unit", "octile", "allowed", "expand",
                                             "larger_g")) == "heap"
    for algorithm in ("improved_astar", "modified_astar", "greedy"):
        assert queue_of(algorithm, ast.MOVINGAI) == "heap"
    assert queue_of("weighted_astar", ast.MOVINGAI, weight=2.0) == "heap"
    assert queue_of("astar", ast.THESIS) == "heap"  # Manhattan on 8 neighbours
    # unit steps with integer h stay with the bucket queue
    pyastar2d = ast.Conventions(8, "unit", "chebyshev", "allowed", "expand", "larger_g")
    assert queue_of("astar", pyastar2d) == "bucket"


@pytest.mark.parametrize("tie", ["larger_g", "smaller_h"])
@pytest.mark.parametrize("goal_test", ["generate", "expand"])
@pytest.mark.parametrize("rule", LAYERED_RULES)
def test_counts_and_traces_equal_the_reference(rule, goal_test, tie):
    td.compare_rule_with_reference(rule, goal_test, tie, ("astar", "dijkstra"), 10,
                                   "layered")


def test_entry_pool_grows_from_a_tiny_start_and_the_ring_wraps():
    # Popped entries' slots are reused, so a natural search rarely outgrows the pool:
    # start the thread's workspace with room for 4 entries. On the open 130 x 130 grid f
    # climbs to about 184, so the ring of 4 units of f wraps about 46 times.
    grid = np.zeros((130, 130), bool)
    grid[40:90, 60] = True
    try:
        for algorithm, events in (("dijkstra", False), ("astar", True)):
            ws = W.workspace(grid.size, sum(grid.shape), vcell=events)  # as search asks
            ws.keep_heap(np.empty(4), np.empty(4), np.empty(4, np.int64),
                         np.empty(4, np.int32))
            td.compare_with_reference(grid, (0, 0), (129, 129), ast.MOVINGAI, algorithm, {},
                                      events=events)
            assert len(ws.open_list.hf) > 4  # it grew
    finally:
        W.release()


def test_unreachable_goal_and_start_on_goal():
    grid = np.zeros((9, 9), bool)
    grid[4, :] = True
    td.compare_with_reference(grid, (0, 0), (8, 8), ast.MOVINGAI, "astar", {})
    td.compare_with_reference(grid, (2, 2), (2, 2), ast.MOVINGAI, "astar", {})


def test_search_many_equals_search_bit_for_bit():
    rng = np.random.default_rng(12)
    grids, starts, goals = random_queries(rng, 40, 40, 0.4)
    out = ast.search_many(grids, starts, goals, "astar", ast.MOVINGAI)
    assert_batch_equals_search(out, grids, starts, goals, "astar", ast.MOVINGAI)


def jps_both(grid, s, t, conv, room=None):
    """JPS's traced run with the layer stack (and ring) and with the heap alone; ``room``:
    start the heap (and so the ring's pool) with that many entries. Each run's result
    with its final heap capacity last."""
    _, _, h_kind, corner, _, tie = conv.codes()
    rows, cols = grid.shape
    out = []
    for layered in (True, False):
        ws = Workspace(rows * cols, rows + cols, True, True)
        if room is not None:
            ws.keep_heap(np.empty(room), np.empty(room), np.empty(room, np.int64),
                         np.empty(room, np.int32))
        grid = np.ascontiguousarray(grid, dtype=np.bool_)
        res = jps.jps_kernel(*drivers.jps_args(ws, grid, s, t, (h_kind, corner, tie), True,
                                               layered))
        assert (ws.ring(1) == -1).all()  # the kernel leaves the ring empty
        out.append(res[:9] + (res[9],))
    return out


def assert_same_run(a, b):
    assert a[0] == b[0]
    np.testing.assert_array_equal(a[1], b[1])
    assert a[2:8] == b[2:8]
    np.testing.assert_array_equal(a[8], b[8])  # every event, in order


@pytest.mark.parametrize("tie", ["larger_g", "smaller_h"])
@pytest.mark.parametrize("heuristic", ["octile", "chebyshev", "zero"])
def test_jps_layer_stack_pops_in_the_heap_order(heuristic, tie):
    rng = np.random.default_rng(zlib.crc32(repr((heuristic, tie)).encode()))
    for corner in ("never", "allowed", "if_one_free"):
        conv = ast.MOVINGAI.replace(heuristic=heuristic, tie_break=tie,
                                    corner_cutting=corner)
        assert drivers.jps_layered_ok(conv.codes()[2], conv.codes()[5])
        for _ in range(15):
            grid, s, t = random_instance(rng, 48, 0.4)
            with_stack, heap_only = jps_both(grid, s, t, conv)
            assert_same_run(with_stack, heap_only)


def test_jps_layer_stack_on_moving_ai_scenarios():
    for name in ("8room_000", "Berlin_0_256"):
        grid, scen = load(name)
        for row in spread(scen, 6).itertuples():
            s, t = (row.start_row, row.start_col), (row.goal_row, row.goal_col)
            with_stack, heap_only = jps_both(grid, s, t, ast.MOVINGAI)
            assert_same_run(with_stack, heap_only)


def test_jps_ring_wraps_and_its_pool_grows():
    # The maze's longest scenarios cost about 4,840, so f passes the span of JPS's ring of
    # buckets (65,536 buckets of 1/32 on 512 x 512: 2,048 units) twice; with a heap of
    # room 4 the ring's pool (sized from it) and the heap both grow from 4 entries.
    grid, scen = load("maze512-1-0")
    last = scen[scen["bucket"] == scen["bucket"].max()]
    for row in list(last.itertuples())[:2]:
        s, t = (row.start_row, row.start_col), (row.goal_row, row.goal_col)
        assert row.optimal_length > 4000
        with_stack, heap_only = jps_both(grid, s, t, ast.MOVINGAI)
        assert_same_run(with_stack, heap_only)
    grid = np.zeros((130, 130), bool)
    grid[40:90, 60] = True
    grid[20, 10:120] = True
    with_stack, heap_only = jps_both(grid, (0, 0), (129, 129), ast.MOVINGAI, room=4)
    assert_same_run(with_stack, heap_only)
    assert len(with_stack[-1]) > 4  # the heap grew (and the pool, which starts as large)


def test_jps_ring_kept_between_queries_is_left_empty():
    # The thread's workspace keeps JPS's ring; each query clears the buckets it used, so
    # queries in a row (found with entries still queued, unreachable, on two map sizes)
    # equal the same queries in fresh workspaces, event for event.
    grid, scen = load("8room_000")
    rows = list(scen[scen["bucket"] == scen["bucket"].max()].itertuples())[:3]
    queries = [(grid, (r.start_row, r.start_col), (r.goal_row, r.goal_col)) for r in rows]
    walled = np.zeros((40, 40), bool)
    walled[20, :] = True
    queries += [(walled, (0, 0), (39, 39)), (grid, queries[0][1], queries[0][2])]
    W.release()
    kept = [ast.search(g, s, t, "jps", ast.MOVINGAI, trace=True) for g, s, t in queries]
    assert (W._local.ws.ring(1) == -1).all()
    assert kept[0].found and not kept[3].found
    for (g, s, t), res in zip(queries, kept):
        W.release()
        fresh = ast.search(g, s, t, "jps", ast.MOVINGAI, trace=True)
        np.testing.assert_array_equal(res.path, fresh.path)
        assert (res.expanded, res.generated, res.scanned) == (fresh.expanded,
                                                              fresh.generated, fresh.scanned)
        assert res.trace.equals(fresh.trace)


def test_jps_query_that_fails_drops_the_kept_ring(monkeypatch):
    # A query that raises (a MemoryError mid-search, say) may leave buckets set in the
    # workspace's ring; run() drops the ring, so the next query starts from a fresh one.
    grid = np.zeros((30, 30), bool)
    W.release()
    want = ast.search(grid, (0, 0), (29, 29), "jps", ast.MOVINGAI)
    real = jps.jps_kernel

    def failing(*args):
        args[-1][1][:5] = 7  # the layers' bhead, dirtied as a cut-short search leaves it
        raise MemoryError("simulated")

    monkeypatch.setattr(jps, "jps_kernel", failing)
    with pytest.raises(MemoryError):
        ast.search(grid, (0, 0), (29, 29), "jps", ast.MOVINGAI)
    assert W._local.ws._ring is None
    monkeypatch.setattr(jps, "jps_kernel", real)
    got = ast.search(grid, (0, 0), (29, 29), "jps", ast.MOVINGAI)
    assert (got.expanded, got.cost) == (want.expanded, want.cost)
    assert (W._local.ws.ring(1) == -1).all()


def test_jps_heap_only_where_layers_are_not_allowed():
    for h_kind, tie in ((3, 0), (3, 1), (2, 2), (1, 2)):  # fifo, lifo, euclidean, manhattan
        assert not drivers.jps_layered_ok(h_kind, tie)


# --- the layer's sorts and hand-over, directly ----------------------------------------


@njit
def _scratch_order(keys):
    """The scratch's insertion sort, with moves enough to finish."""
    m = keys.shape[0]
    key = np.empty(K.LAYER_SCRATCH)
    idx = np.empty(K.LAYER_SCRATCH, np.int64)
    for i in range(m):
        key[i] = keys[i]
        idx[i] = i
    if K.queues._insertion_sort(key, idx, np.int64(0), m, m * m) < m:
        return idx[:0].copy()  # (it stopped part way: the caller's check fails)
    return idx[:m].copy()


@njit
def _chain(m):
    """Successor links of the list 0 -> 1 -> ... -> m - 1."""
    nxt = np.empty(m, np.int64)
    for i in range(m):
        nxt[i] = i + 1 if i + 1 < m else -1
    return nxt


@njit
def _walk(e, nxt):
    """The entries of the list from ``e``, in order."""
    out = np.empty(nxt.shape[0], np.int64)
    n = 0
    while e >= 0:
        out[n] = e
        n += 1
        e = nxt[e]
    return out[:n].copy()


@njit
def _list_order(keys):
    nxt = _chain(keys.shape[0])
    return _walk(K.queues._sort_layer(np.int64(0), keys, nxt), nxt)


CLOSED = 9  # the closed stamp of the hand-overs below; cells not stamped so are open


@njit
def _hand_over(fs, ties, cb, closed):
    """Entries 0..m-1 (f ``fs``, tie keys ``ties``; entry i is cell i, closed where
    ``closed``) in ring bucket ``cb``, in push order: the layer _next_layer hands over,
    its live count, the ring position, what stays in the bucket, the stale entries
    dropped, and the free list they went to (it held entry -1 before: empty)."""
    m = fs.shape[0]
    hs = _chain(m)
    hc = np.arange(m).astype(np.int32)
    mark = np.where(closed, CLOSED, CLOSED - 1).astype(np.uint8)
    bhead = np.full(K.LAYER_RING, -1, np.int32)
    btail = np.full(K.LAYER_RING, -1, np.int32)
    bhead[cb] = 0
    btail[cb] = m - 1
    lkey = np.empty(K.LAYER_SCRATCH)
    lid = np.empty(K.LAYER_SCRATCH, np.int64)
    e, count, pos, stale, free = K.queues._next_layer(fs, ties, hs, hc, bhead, btail,
                                                      np.int64(0), lkey, lid, mark, CLOSED,
                                                      np.int64(-1))
    return (_walk(e, hs), count, pos, _walk(np.int64(bhead[cb]), hs), stale,
            _walk(free, hs))


@pytest.mark.parametrize("m", [1, 2, 15, 16, 17, 100, 1000, K.LAYER_SCRATCH,
                               K.LAYER_SCRATCH + 1, 5000])
def test_layer_sorts_are_stable_ascending(m):
    rng = np.random.default_rng(m)
    keys = -rng.integers(0, max(2, m // 8), m).astype(np.float64)  # many equal keys
    want = np.argsort(keys, kind="stable")
    np.testing.assert_array_equal(_list_order(keys), want)
    if m <= K.LAYER_SCRATCH:
        np.testing.assert_array_equal(_scratch_order(keys), want)


@pytest.mark.parametrize("m", [3, 40, 1000, K.LAYER_SCRATCH])
@pytest.mark.parametrize("swaps, stretch", [(0.05, 12), (0.3, 24)])
def test_hand_over_of_nearly_sorted_layers(m, swaps, stretch):
    """Layers as the search hands them over: sorted but for short reversed stretches.
    (0.05, 12): under 2 inversions per entry, the scratch's insertion sort finishes;
    (0.3, 24): 12-17 per entry, it runs out of moves part way (8 per entry) and the
    layer is sorted as a linked list instead, from push order."""
    rng = np.random.default_rng(m)
    keys = np.sort(rng.integers(0, max(2, m // 4), m)).astype(np.float64)
    for i in np.flatnonzero(rng.random(m) < swaps):
        keys[i:i + stretch] = keys[i:i + stretch][::-1].copy()
    layer, count, *_ = _hand_over(np.full(m, 10.0), keys, 5, np.zeros(m, bool))
    assert count == m
    np.testing.assert_array_equal(layer, np.argsort(keys, kind="stable"))


@pytest.mark.parametrize("m", [5, 40, K.LAYER_SCRATCH + 300])
def test_next_layer_hands_over_the_smallest_f_in_tie_order(m):
    rng = np.random.default_rng(7 + m)
    fs = 10.0 + rng.integers(0, 3, m) / 64.0  # three values of f, all in one bucket
    ties = -rng.integers(0, 5, m).astype(np.float64)
    cb = 37
    layer, count, pos, rest, stale, free = _hand_over(fs, ties, cb, np.zeros(m, bool))
    at_min = np.flatnonzero(fs == fs.min())
    assert pos == cb and count == len(at_min) and stale == 0 and len(free) == 0
    np.testing.assert_array_equal(layer, at_min[np.argsort(ties[at_min], kind="stable")])
    np.testing.assert_array_equal(rest, np.flatnonzero(fs != fs.min()))  # push order


@pytest.mark.parametrize("m", [5, 40, K.LAYER_SCRATCH + 300])
def test_next_layer_drops_the_entries_of_closed_cells(m):
    """Entries at the smallest f whose cell is closed go to the free list, not the layer;
    closed cells at other f stay in the bucket (their turn decides)."""
    rng = np.random.default_rng(11 + m)
    fs = 10.0 + rng.integers(0, 3, m) / 64.0
    ties = -rng.integers(0, 5, m).astype(np.float64)
    closed = rng.random(m) < 0.3
    layer, count, pos, rest, stale, free = _hand_over(fs, ties, 37, closed)
    at_min = fs == fs.min()
    live = np.flatnonzero(at_min & ~closed)
    assert count == len(live) and stale == np.count_nonzero(at_min & closed)
    np.testing.assert_array_equal(layer, live[np.argsort(ties[live], kind="stable")])
    np.testing.assert_array_equal(np.sort(free), np.flatnonzero(at_min & closed))
    np.testing.assert_array_equal(rest, np.flatnonzero(~at_min))


def test_next_layer_of_only_stale_entries_is_empty():
    fs = np.array([10.0, 10.5, 10.0])
    layer, count, pos, rest, stale, free = _hand_over(fs, np.zeros(3), 3,
                                                      np.array([True, False, True]))
    assert len(layer) == 0 and count == 0 and stale == 2 and pos == 3
    np.testing.assert_array_equal(rest, [1])
    np.testing.assert_array_equal(np.sort(free), [0, 2])
