"""The per-thread workspace (``astar_study.workspace``): a search in a reused workspace
gives exactly, bit for bit, what it gives in a fresh one, whatever ran before it, on any
grid size, across the stamp wrap, and in several threads at once."""

from __future__ import annotations

import ctypes
import threading

import numpy as np
import pytest

import astar_study as ast
from astar_study import kernels as K
from astar_study import workspace as W
from cases import assert_batch_equals_search, random_instance, random_queries
from invariants import digest

# (algorithm, conventions, trace): each kernel and each workspace need (live keys for the
# modified A*, per-cell V for traces)
RUNS = [
    ("astar", "movingai", False),
    ("astar", "thesis", True),
    ("modified_astar", "thesis", False),
    ("greedy", "thesis", True),
    ("bfs", "movingai", False),
    ("astar", ast.Conventions(8, "unit", "chebyshev", "allowed", "expand", "larger_g"), False),
    ("jps", "movingai", True),
    ("theta_star", "movingai", False),
    ("lazy_theta_star", "movingai", True),
]


def fresh(grid, start, goal, algorithm, conv, trace):
    """The search in a new workspace (the old one is dropped first, then again after)."""
    W.release()
    try:
        return ast.search(grid, start, goal, algorithm, conv, trace=trace)
    finally:
        W.release()


def queries(seed, count, max_side=24):
    rng = np.random.default_rng(seed)
    out = []
    for i in range(count):
        grid, s, t = random_instance(rng, max_side, 0.4)
        out.append((grid, s, t) + RUNS[i % len(RUNS)])
    return out


def test_reused_workspace_gives_the_fresh_result_bit_for_bit():
    """Mixed sizes (the workspace grows and then serves smaller grids), kernels and
    needs, one after another in one workspace, against each run in a fresh one."""
    qs = queries(11, 120)
    want = [digest(fresh(*q)) for q in qs]
    W.release()
    got = [digest(ast.search(g, s, t, a, c, trace=tr)) for g, s, t, a, c, tr in qs]
    assert got == want
    ws = W._local.ws
    assert ws is not None and ws.n >= max(q[0].size for q in qs)


def test_a_larger_grid_grows_the_workspace_and_smaller_ones_reuse_it():
    W.release()
    small = np.zeros((4, 5), bool)
    ast.search(small, (0, 0), (3, 4), "astar", "movingai")
    first = W._local.ws
    assert (first.n, first.span) == (20, 9)
    big = np.zeros((30, 7), bool)
    ast.search(big, (0, 0), (29, 6), "astar", "movingai")
    grown = W._local.ws
    assert grown is not first and (grown.n, grown.span) == (210, 37)
    ast.search(small, (0, 0), (3, 4), "modified_astar", "thesis", trace=True)
    assert W._local.ws.live and W._local.ws.vcell and W._local.ws.n == 210
    again = W._local.ws
    ast.search(big, (0, 0), (29, 6), "jps", "movingai")
    assert W._local.ws is again  # it serves every need it has served


def test_stamps_wrap_without_changing_a_result(monkeypatch):
    """Near the stamp limit the mark array is cleared and stamps start over; queries on
    either side of two wraps (uint8 stamps wrap every 125 queries) equal fresh ones."""
    qs = queries(5, 160, max_side=12)
    want = [digest(fresh(*q)) for q in qs]
    ws = W.workspace(12 * 12, 24, live=True, vcell=True)
    # Marks as a first query (base 0, stamps 1 and 2) leaves them: after the wrap the
    # stamps are 1 and 2 again, so a wrap that did not clear would read them as its own.
    ws.cells.mark[:] = np.arange(ws.n) % 2 + 1
    ws.next_base = K.STAMP_LIMIT - 10  # the wrap falls within the next few queries
    got = [digest(ast.search(g, s, t, a, c, trace=tr)) for g, s, t, a, c, tr in qs]
    assert got == want
    assert W._local.ws is ws and ws.next_base < 100  # it wrapped and started over
    assert ws.cells.mark.dtype == np.uint8 and K.STAMP_LIMIT + 4 < 256


def test_restamp_clears_mark_only_at_the_limit():
    mark = np.full(6, 7, dtype=np.int32)
    assert K.restamp(mark, 40) == 42 and (mark == 7).all()
    assert K.restamp(mark, K.STAMP_LIMIT + 1) == 0 and (mark == 0).all()


def test_take_follows_restamp_without_calling_it():
    """Workspace.take gives the bases restamp gives, and clears mark where it would."""
    ws = W.Workspace(6, 4, False, False)
    mark = np.full(6, 7, dtype=np.uint8)
    ws.cells.mark[:] = 7
    stamp = ws.take()
    cleared = 0
    for _ in range(3 * K.STAMP_LIMIT):
        want = K.restamp(mark, stamp)  # (take has made the same step already)
        np.testing.assert_array_equal(ws.cells.mark, mark)
        if want == 0:  # cleared: stamp them again, as a query would
            cleared += 1
            mark[:] = ws.cells.mark[:] = 3
        stamp = ws.take()
        assert stamp == want
    assert cleared >= 2


def _table(address: int, arrays) -> list:
    """The int64 table at ``address``, as long as ``arrays`` has pairs."""
    return np.ctypeslib.as_array((ctypes.c_int64 * (2 * len(arrays))).from_address(address)
                                 ).tolist()


def test_places_give_the_kernel_the_workspace_arrays_themselves():
    """Workspace.places passes each group of arrays as the address of a table of their
    (address, length) pairs, the cheaper argument of a call from Python: the kernel then
    searches in the workspace's own arrays (the same result, the same cells written, as
    given the arrays), and the table follows the open list where it is replaced."""
    import importlib

    S = importlib.import_module("astar_study.search")
    m = ast.random_grid((40, 40), 0.2, seed=3, solvable=True, conventions="movingai")
    grid = m.grid
    assert m.start == (0, 0) and m.goal == (39, 39)
    args, live = S.kernel_plan("astar", ast.MOVINGAI)
    queues = S.queue_args(args)
    query = (grid.reshape(-1), 40, 40, 0, 40 * 40 - 1)
    ws = W.Workspace(grid.size, 80, live, False)
    for arrays, address in zip(ws._plain, ws.places(0)[::2]):
        assert _table(address, arrays) == [v for a in arrays for v in (a.ctypes.data, len(a))]
    by_arrays = K.Result._make(K.best_first(query, args, *ws.search_args(ws.take()), None,
                                            None, *queues))
    mark_then = ws.cells.mark.copy()
    by_places = K.Result._make(K.best_first(query, args, *ws.places(ws.take()), None,
                                            None, *queues))
    assert by_places.status == by_arrays.status == K.FOUND
    assert by_places.path.tolist() == by_arrays.path.tolist()
    assert by_places[2:8] == by_arrays[2:8]
    # the second query stamped the same cells of the workspace's mark two higher
    np.testing.assert_array_equal(ws.cells.mark[mark_then > 0], mark_then[mark_then > 0] + 2)
    old = _table(ws.places(0)[2], ws.open_list)
    ws.grow_open_list()
    cells, _, open_list = ws.places(0)
    assert cells == ws.places(0)[0]
    new = _table(open_list, ws.open_list)
    assert new != old
    assert new[:8] == [v for a in ws.open_list[:4] for v in (a.ctypes.data, len(a))]
    assert new[1] == 2 * old[1]


def test_grids_above_the_cache_limit_get_their_own_workspace(monkeypatch):
    W.release()
    monkeypatch.setattr(W, "CACHE_CELLS", 100)
    grid = np.zeros((20, 20), bool)
    res = ast.search(grid, (0, 0), (19, 19), "astar", "movingai")
    assert res.found and getattr(W._local, "ws", None) is None  # not kept
    small = np.zeros((5, 5), bool)
    ast.search(small, (0, 0), (4, 4), "astar", "movingai")
    kept = W._local.ws
    assert kept.n == 25
    ast.search(grid, (0, 0), (19, 19), "astar", "movingai")
    assert W._local.ws is kept  # the large search left the cached one alone


def test_release_drops_the_workspace():
    ast.search(np.zeros((3, 3), bool), (0, 0), (2, 2), "astar", "movingai")
    assert W._local.ws is not None
    W.release()
    assert W._local.ws is None


def test_threads_have_workspaces_of_their_own():
    """Two threads searching at once (the kernels release the GIL) give the serial
    results: neither sees the other's stamps."""
    qs = queries(23, 60, max_side=40)
    want = [digest(fresh(*q)) for q in qs]
    got = [None] * len(qs)
    seen = {}

    def work(k):
        for i in range(k, len(qs), 2):
            g, s, t, a, c, tr = qs[i]
            got[i] = digest(ast.search(g, s, t, a, c, trace=tr))
        seen[k] = W._local.ws

    threads = [threading.Thread(target=work, args=(k,)) for k in (0, 1)]
    for th in threads:
        th.start()
    for th in threads:
        th.join()
    assert got == want
    assert seen[0] is not seen[1]


@pytest.mark.parametrize("algorithm", ["astar", "modified_astar"])
def test_batch_and_timer_workspaces_agree_with_search(algorithm):
    """``search_many``'s workers and the ``time_query`` loop reuse workspaces of their own
    inside one jitted call; their counts equal ``search``'s, query by query."""
    from astar_study.search import NO_COSTS, kernel_plan

    grids, starts, goals = random_queries(np.random.default_rng(3), 25, 20, 0.3)
    out = ast.search_many(grids, starts, goals, algorithm, "thesis")
    refs = assert_batch_equals_search(out, grids, starts, goals, algorithm, "thesis")
    rule, _ = kernel_plan(algorithm, ast.THESIS)
    for q, res in enumerate(refs):
        g, (sr, sc), (tr, tc) = grids[q], starts[q], goals[q]
        cols = g.shape[1]
        ws = W.Workspace(g.size, sum(g.shape), algorithm == "modified_astar", False)
        query = (g.reshape(-1), g.shape[0], cols, sr * cols + sc, tr * cols + tc)
        repeated, nxt, _ = K.repeat_search(query, rule, 3, *ws.search_args(ws.take()),
                                           NO_COSTS)
        assert repeated == res.expanded and nxt == 6  # bases 0, 2 and 4 used; 6 is next
