"""search()'s quick path (options checked before), best_first's typed-apart trace and open
list, and its results without the arrays it did not change."""

from __future__ import annotations

import importlib
import re

import numpy as np
import pytest

import astar_study as ast
from astar_study import kernels as K
from astar_study.workspace import Workspace
from invariants import digest

S = importlib.import_module("astar_study.search")  # (ast.search is the function)
PYASTAR2D = ast.Conventions(8, "unit", "chebyshev", "allowed", "expand", "larger_g")


def _grid(seed, size=24, density=0.25):
    g = np.random.default_rng(seed).random((size, size)) < density
    g[0, 0] = g[-1, -1] = False
    return g


@pytest.mark.parametrize("conv", ["thesis", "movingai"])
def test_quick_path_equals_the_checked_path(conv):
    """Every algorithm: the first call (checked, then kept) and the next (quick) equal a
    call whose options are equal but not the defaults' own objects (checked every time)."""
    grid = _grid(1)
    end = (23, 23)
    for algorithm in ast.ALGORITHMS:
        try:
            first = ast.search(grid, (0, 0), end, algorithm, conv)
        except ast.AlgorithmError as exc:  # (JPS and Theta* refuse THESIS): every time
            for options in ({}, {"penalty_scale": float("1.0")}):
                with pytest.raises(ast.AlgorithmError, match=re.escape(str(exc))):
                    ast.search(grid, (0, 0), end, algorithm, conv, **options)
            continue
        second = ast.search(grid, (0, 0), end, algorithm, conv)
        slow = ast.search(grid, (0, 0), end, algorithm, conv, penalty_scale=float("1.0"))
        assert digest(first) == digest(second) == digest(slow), algorithm
        assert first.algorithm == second.algorithm == algorithm
        assert second.conventions == first.conventions == slow.conventions


def test_calls_that_alternate_their_options_each_get_their_own():
    """search() remembers the objects of its last call (S._LAST) to skip the dict key: calls
    that alternate algorithm, conventions and weight, given as the same objects or as
    equal new ones, each run with their own options, and an invalid weight after a valid
    one is still refused."""
    grid = _grid(3)
    end = (23, 23)
    octile_cut = ast.MOVINGAI.replace(corner_cutting="allowed")
    calls = [("astar", "movingai", 1.0), ("astar", "thesis", 1.0),
             ("weighted_astar", "movingai", 2.0), ("astar", octile_cut, 1.0),
             ("dijkstra", "movingai", 1.0)]
    want = {i: digest(ast.search(grid, (0, 0), end, a, S.as_conventions(c),
                                 weight=float(str(w)), penalty_scale=float("1.0")))
            for i, (a, c, w) in enumerate(calls)}  # (an option: the checked path)
    for i in [0, 0, 1, 0, 2, 2, 3, 1, 3, 4, 0, 4]:
        a, c, w = calls[i]
        for conv in (c, S.as_conventions(c)):
            res = ast.search(grid, (0, 0), end, a, conv, weight=w)
            assert digest(res) == want[i], (i, conv)
            assert res.algorithm == a and res.conventions == S.as_conventions(c)
    ast.search(grid, (0, 0), end, "astar", "movingai", 1.0)
    with pytest.raises(ast.AlgorithmError):
        ast.search(grid, (0, 0), end, "astar", "movingai", True)


def test_quick_path_still_checks_the_grid_and_the_endpoints():
    grid = np.zeros((5, 5), bool)
    grid[2, 2] = True
    ast.search(grid, (0, 0), (4, 4), "astar", "movingai")  # kept
    with pytest.raises(ast.EndpointError, match="is an obstacle"):
        ast.search(grid, (2, 2), (4, 4), "astar", "movingai")
    with pytest.raises(ast.EndpointError, match="outside the grid"):
        ast.search(grid, (0, 0), (5, 4), "astar", "movingai")
    with pytest.raises(ast.EndpointError, match="pair of integers"):
        ast.search(grid, (0, 0), "a4", "astar", "movingai")
    with pytest.raises(ast.GridError, match="2-D"):
        ast.search(np.zeros((2, 2, 2), bool), (0, 0), (1, 1), "astar", "movingai")
    # another grid type is converted as before: a read-only view, ints, a list
    ro = grid.copy()
    ro.setflags(write=False)
    want = digest(ast.search(grid, (0, 0), (4, 4), "astar", "movingai"))
    assert digest(ast.search(ro, (0, 0), (4, 4), "astar", "movingai")) == want
    assert digest(ast.search(grid.astype(int), (0, 0), (4, 4), "astar", "movingai")) == want
    assert digest(ast.search(grid.tolist(), (0, 0), (4, 4), "astar", "movingai")) == want


def test_quick_path_keeps_a_heap_the_search_grew():
    """A search whose heap outgrows the workspace's runs again on a grown open list; the
    workspace keeps it, and the next searches agree with the checked path."""
    from astar_study import workspace as W

    W.release()
    grid = np.zeros((120, 120), bool)  # Dijkstra on the heap pushes about every cell
    runs = [ast.search(grid, (0, 0), (119, 119), "dijkstra", "thesis") for _ in range(3)]
    ws = W.workspace(grid.size, sum(grid.shape))
    assert ws.open_list.hf.shape[0] > max(1024, grid.size // 8)  # grown and kept
    slow = ast.search(grid, (0, 0), (119, 119), "dijkstra", "thesis",
                      penalty_scale=float("1.0"))
    assert len({digest(r) for r in runs + [slow]}) == 1
    assert runs[0].found and runs[0].pushes > 1024


def test_best_first_returns_none_for_what_it_did_not_make():
    """No trace array unless traced, no heap unless it grew."""
    grid = np.zeros((6, 6), bool)
    args, live = S.kernel_plan("astar", ast.THESIS)
    ws = Workspace(36, 12, live, True)
    query = (grid.reshape(-1), 6, 6, 0, 35)
    out = K.Result._make(K.best_first(query, args, *ws.search_args(ws.take()), None, None))
    assert out.status == K.FOUND and out.trace is None and out.heap is None
    traced = K.Result._make(K.best_first(query, args, *ws.search_args(ws.take()), True,
                                         None))
    assert traced.trace.shape[1] == K.TRACE_COLUMNS and len(traced.trace) > 0
    assert traced.expanded == out.expanded and traced.heap is None


def test_queue_args_pick_the_list_queues_only_where_queue_of_does():
    on = {K.Queue.HEAP: S.ON_HEAP, K.Queue.BUCKET: S.ON_BUCKET,
          K.Queue.LAYERED: S.ON_LAYERED}
    picked = set()
    for algorithm in ("astar", "dijkstra", "bfs", "weighted_astar", "modified_astar"):
        for conv in (ast.THESIS, ast.MOVINGAI, PYASTAR2D, ast.MOVINGAI.replace(
                connectivity=4, step_cost="unit", heuristic="manhattan")):
            args = S.kernel_plan(algorithm, conv)[0]
            queue = K.queue_of(K.Rule(*args))
            assert S.queue_args(args) == on[queue], (algorithm, conv)
            assert S.queue_args(args, costed=True) == S.ON_HEAP
            picked.add(queue)
    assert picked == set(on)  # each queue is somebody's
    # one of each, by the rules of queues.bucket_ok and layered_ok
    assert S.queue_args(S.kernel_plan("astar", ast.THESIS)[0]) == S.ON_HEAP  # Euclidean h
    assert S.queue_args(S.kernel_plan("astar", ast.MOVINGAI)[0]) == S.ON_LAYERED  # sqrt 2
    assert S.queue_args(S.kernel_plan("bfs", ast.MOVINGAI)[0]) == S.ON_BUCKET  # unit


@pytest.mark.parametrize("conv", [ast.MOVINGAI, PYASTAR2D, ast.MOVINGAI.replace(
    corner_cutting="allowed")], ids=["movingai", "pyastar2d", "octile-corner-cut"])
@pytest.mark.parametrize("algorithm", ["astar", "dijkstra", "bfs"])
def test_the_heap_pops_as_the_list_queues_do(conv, algorithm):
    """The same query on the heap and on the list queue (best_first's heap / lists):
    the same status, path, cost and counts (the kernels' docstring: the same pops in
    the same order)."""
    args, live = S.kernel_plan(algorithm, conv)
    if S.queue_args(args) == S.ON_HEAP:
        pytest.skip("no list queue for this rule")
    for seed in range(6):
        grid = _grid(seed, 30, 0.3)
        query = (grid.reshape(-1), 30, 30, 0, 899)
        outs = []
        for queues in (S.ON_HEAP, S.queue_args(args)):
            ws = Workspace(900, 60, live, False)
            out = K.Result._make(K.best_first(query, args, *ws.search_args(ws.take()), None,
                                              None, *queues))
            outs.append((out.status, out.path.tolist(), out.cost, out.expanded,
                         out.generated, out.pushes, out.reopened))
        assert outs[0] == outs[1], seed


def test_the_quick_path_calls_the_compiled_entry_point():
    grid = np.zeros((4, 4), bool)
    for _ in range(2):
        ast.search(grid, (0, 0), (3, 3), "astar", "movingai")
    quick = S._QUICK[("astar", "movingai", 1.0, float)]
    run = S._ENTRY[quick.entry_key]
    assert quick.entry[0] is run  # kept by the Quick: no lookup of its types per call
    import numba

    if not numba.config.DISABLE_JIT:
        assert run is not K.best_first  # the compiled wrapper, not the dispatcher


@pytest.mark.parametrize("live,vcell", [(False, False), (True, True)])
def test_python_workspace_arrays_are_the_kernels(live, vcell):
    """workspace.arrays (NumPy) allocates what kernels.workspace_arrays does (the batch's
    workers): the same dtypes and sizes, mark and vcell zeroed."""
    from astar_study import workspace as W

    for n, span in ((1, 2), (100, 20), (50_000, 500)):
        ours = W.arrays(n, span, live, vcell)
        theirs = K.workspace_arrays(n, span, live, vcell)
        for mine, jitted in zip(ours[0] + ours[1], theirs[0] + theirs[1], strict=True):
            assert mine.dtype == jitted.dtype and mine.shape == jitted.shape
            assert mine.flags.c_contiguous and mine.flags.writeable
        cells = K.Cells(*ours[0])
        assert not cells.mark.any() and not cells.vcell.any()


def _shrunk(ws, cap=8):
    """``ws`` with heap arrays of ``cap`` entries (grow_open_list doubles them)."""
    ws.keep_heap(np.empty(cap), np.empty(cap), np.empty(cap, np.int64),
                 np.empty(cap, np.int32))
    return ws


@pytest.mark.parametrize("conv", [ast.THESIS, ast.MOVINGAI, PYASTAR2D],
                         ids=["heap", "layered", "bucket"])
def test_a_search_out_of_room_runs_again_on_a_grown_open_list(conv):
    """Untraced, best_first returns NO_ROOM where its open list could overflow (it grows
    no arrays itself); search, search_many and repeat_search grow the open list and run
    it again. Each gives what a traced search gives (it grows its arrays in place), and
    a workspace keeps what it grew."""
    from astar_study import workspace as W

    grid = ast.random_grid((150, 150), 0.15, seed=4).grid
    start, goal = (0, 0), (149, 149)
    grid[start] = grid[goal] = False
    args, live = S.kernel_plan("dijkstra", conv)
    queues = S.queue_args(args)
    query = (grid.reshape(-1), 150, 150, 0, 150 * 150 - 1)
    ws = _shrunk(Workspace(grid.size, 300, live, True))
    out = K.Result._make(K.best_first(query, args, *ws.search_args(ws.take()), None, None,
                                      *queues))
    assert out.status == K.NO_ROOM and out.heap is None
    traced = K.Result._make(K.best_first(query, args, *ws.search_args(ws.take()), True,
                                         None, *queues))
    assert traced.status == K.FOUND and traced.heap[0].shape[0] > 8  # grown in place

    def seen(r):
        return (r.path.tolist(), r.cost, r.expanded, r.generated, r.pushes, r.reopened)

    W.release()
    ws = _shrunk(W.for_best_first(150, 150, args, False, live))
    first = ast.search(grid, start, goal, "dijkstra", conv)
    assert W._local.ws is ws and ws.open_list.hf.shape[0] > 8  # grown, and kept
    again = ast.search(grid, start, goal, "dijkstra", conv)
    assert seen(first) == seen(again) == seen(traced)
    W.release()
    rerun = K.repeat_search(query, args, 2, *_shrunk(Workspace(grid.size, 300, live,
                                                               False)).search_args(0),
                            None, *queues)
    assert rerun[0] == traced.expanded and rerun[2][0].shape[0] > 8
    if queues == S.ON_HEAP:  # (its own workspaces: room for a frontier, not all pushes)
        many = ast.search_many(grid, [start, goal], [goal, start], "dijkstra", conv)
        assert traced.pushes > max(1024, grid.size // 8)
        assert many.cost[0] == traced.cost and many.expanded[0] == traced.expanded
        assert many.pushes[0] == traced.pushes


@pytest.mark.parametrize("conv", [ast.THESIS, ast.MOVINGAI], ids=["heap", "layered"])
def test_the_compiled_robot_loop_runs_a_search_again_when_out_of_room(conv):
    """The robot's compiled loop (search_in_room) on a workspace whose open list is too
    small for its plans: the same run as the Python loop, whose searches go through
    search()."""
    from astar_study import workspace as W

    grid = ast.random_grid((60, 60), 0.2, seed=2).grid
    grid[0, 0] = grid[59, 59] = False
    runs = []
    for compiled in (True, False):
        W.release()
        args, live = S.kernel_plan("astar", conv)
        ws = _shrunk(W.for_best_first(60, 60, args, False, live))
        res = ast.navigate(grid, (0, 0), (59, 59), "astar", 2, conventions=conv,
                           compiled=compiled)
        assert W._local.ws is ws and ws.open_list.hf.shape[0] > 8  # grown, and kept
        runs.append((res.reached, res.trajectory.tolist(), res.cost,
                     res.expanded_per_plan.tolist()))
    W.release()
    assert runs[0] == runs[1] and runs[0][0]


def _generic(grid, start, goal, algorithm, conv, costs=None):
    """best_first's one specialisation for every rule (codes=None), as search() would
    call it: the reference of the rules search() compiles apart."""
    args, live = S.kernel_plan(algorithm, S.as_conventions(conv))
    rows, cols = grid.shape
    kc = None
    if costs is not None:
        cm = S.as_costs(costs, grid)
        kc, live, grid = S.kernel_costs(cm, S.as_conventions(conv)), True, cm.blocked
    ws = Workspace(grid.size, rows + cols, live, False)
    query = (grid.reshape(-1), rows, cols, start[0] * cols + start[1],
             goal[0] * cols + goal[1])
    out = K.Result._make(K.best_first(query, args, *ws.search_args(ws.take()), None, kc,
                                      *S.queue_args(args, kc is not None), None))
    return (out.status == K.FOUND, out.path.tolist(), out.expanded, out.generated,
            out.pushes, out.reopened, out.cost if out.status == K.FOUND else None)


@pytest.mark.parametrize("algorithm,conv", S.SPECIALISED_RULES,
                         ids=["thesis", "movingai", "octile-cut", "pyastar2d"])
def test_a_rule_compiled_apart_searches_as_the_generic_kernel(algorithm, conv):
    """search() runs the rules of SPECIALISED_RULES on best_first compiled for each alone
    (its codes as constants, and on a costmap its cost rule): the same paths, costs and
    counts as the specialisation that reads them at run time, found or not, with and
    without a costmap, under either cost rule."""
    args, _ = S.kernel_plan(algorithm, S.as_conventions(conv))
    assert S.kernel_codes(args) is not None
    mean_conv = S.as_conventions(conv).replace(cost_rule="mean")
    rng = np.random.default_rng(11)
    for seed in range(8):
        grid = _grid(seed, size=31, density=0.1 + 0.05 * seed)
        costs = np.where(grid, np.inf, rng.integers(1, 9, grid.shape).astype(float))
        if seed % 2:
            costs = costs + rng.random(grid.shape)  # fractional: the band queue
        for cv, kw in ((conv, {}), (conv, {"costs": costs}), (mean_conv, {"costs": costs})):
            res = ast.search(grid, (0, 0), (30, 30), algorithm, cv, **kw)
            want = _generic(grid, (0, 0), (30, 30), algorithm, cv, kw.get("costs"))
            assert (res.found, res.path.tolist(), res.expanded, res.generated,
                    res.pushes, res.reopened) == want[:6]
            if res.found:
                assert res.cost == want[6]
    compiled = {(c.fields, c.cost_fields) for c in (sig[-1] for sig in K.best_first.signatures)
                if isinstance(c, K.jit.CodesType)}
    fields = S.kernel_codes(args).fields
    assert {(fields, ()), (fields, S.cost_codes(False)), (fields, S.cost_codes(True))} <= compiled
    # every field is in the codes, so search passes none of them (rule_arg)
    assert all(len(sig[1]) == 0 for sig in K.best_first.signatures
               if isinstance(sig[-1], K.jit.CodesType) and sig[-1].fields == fields)


def test_rule_arg_passes_no_fields_only_where_the_codes_hold_all():
    """rule_arg gives best_first () for the rule only where the codes fix every field of
    it (constants_of then builds the whole rule from them), else the fields themselves."""
    args, _ = S.kernel_plan("astar", ast.MOVINGAI)
    codes = S.kernel_codes(args)
    assert len(codes.fields) == len(args) and S.rule_arg(args, codes) == ()
    assert S.rule_arg(args, None) == args
    partial = K.Codes(codes.fields[:-1])
    assert S.rule_arg(args, partial) == args


def test_other_rules_run_the_generic_kernel():
    """kernel_codes gives no Codes for rules outside SPECIALISED_RULES (each would be a
    compile of its own), nor for A* with another option."""
    for algorithm, conv, options in (("dijkstra", "movingai", {}),
                                     ("astar", ast.MOVINGAI.replace(connectivity=4), {}),
                                     ("astar", "thesis", {"reopen": False}),
                                     ("modified_astar", "thesis", {})):
        args, _ = S.kernel_plan(algorithm, S.as_conventions(conv), **options)
        assert S.kernel_codes(args) is None


def test_the_queue_rules_run_as_python_give_the_compiled_answers():
    """search evaluates bucket_ok, layered_ok and stale_by_f as Python (jit.as_python, so
    a first search compiles none of them): the compiled functions' answers, on every
    combination of the codes and on coefficients that do and do not allow counts."""
    import itertools

    from astar_study.conventions import Heuristic, StepCost, TieBreak

    py = {f: K.as_python(f) for f in (K.bucket_ok, K.layered_ok, K.stale_by_f)}
    assert all(p is not f and not hasattr(p, "py_func") for f, p in py.items())
    for conn, cost, h, unit, g_coef, weight, hp, child in itertools.product(
            (4, 8), [int(c) for c in StepCost], [int(c) for c in Heuristic], (False, True),
            (0.0, 1.0), (1.0, 1.5, 1.1), (0.0, 1.0), (0, 1)):
        common = (conn, cost, h, unit, g_coef, weight, hp, child)
        assert py[K.bucket_ok](*common) == K.bucket_ok(*common)
        for tie in (int(t) for t in TieBreak):
            assert py[K.layered_ok](*common, tie) == K.layered_ok(*common, tie)
        assert py[K.stale_by_f](g_coef, hp, child) == K.stale_by_f(g_coef, hp, child)
