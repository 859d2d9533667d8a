"""search_many, time_query and the experiment runner."""

import multiprocessing as mp
from concurrent.futures import ProcessPoolExecutor

import numba
import numpy as np
import pandas as pd
import pytest

import astar_study as ast
import astar_study.study.experiment as E
from astar_study import kernels as K
from cases import assert_batch_equals_search

ALGS = ["astar", "dijkstra", "bfs", "greedy", "weighted_astar", "improved_astar", "modified_astar"]


@pytest.fixture(scope="module")
def maps():
    return [ast.random_grid((12 + i % 9, 15 + i % 7), 0.25, seed=i) for i in range(40)]


@pytest.mark.parametrize("conv", ["thesis", "movingai"])
@pytest.mark.parametrize("alg", ALGS)
def test_search_many_equals_search(maps, alg, conv):
    grids = [m.grid for m in maps]
    starts = [m.start for m in maps]
    goals = [m.goal for m in maps]
    out = ast.search_many(grids, starts, goals, alg, conv, paths=True)
    assert_batch_equals_search(out, grids, starts, goals, alg, conv)


def test_search_many_shared_grid_and_threads():
    import numba

    m = ast.random_grid((64, 64), 0.2, seed=5)
    rng = np.random.default_rng(0)
    cells = [ast.random_free_cell(m.grid, rng) for _ in range(200)]
    starts, goals = cells[:100], cells[100:]
    before = numba.get_num_threads()
    try:
        numba.set_num_threads(1)
        one = ast.search_many(m.grid, starts, goals, "modified_astar", "thesis")
    finally:
        numba.set_num_threads(before)
    many = ast.search_many(m.grid, starts, goals, "modified_astar", "thesis")
    np.testing.assert_array_equal(one.expanded, many.expanded)
    np.testing.assert_array_equal(one.cost, many.cost)


def test_search_many_errors():
    grid = np.zeros((4, 4), bool)
    grid[1, 1] = True
    with pytest.raises(ast.EndpointError, match="obstacle"):
        ast.search_many(grid, [(0, 0), (1, 1)], [(3, 3), (3, 3)])
    with pytest.raises(ast.EndpointError, match="outside"):
        ast.search_many(grid, [(0, 0)], [(4, 0)])
    with pytest.raises(ast.EndpointError, match="shape"):
        ast.search_many(grid, [0, 0, 1], [(3, 3)])
    with pytest.raises(ast.GridError, match="grids for"):
        ast.search_many([grid, grid], [(0, 0)] * 3, [(3, 3)] * 3)
    with pytest.raises(ast.AlgorithmError, match="unknown algorithm"):
        ast.search_many(grid, [(0, 0)], [(3, 3)], "dfs")
    with pytest.raises(ast.AlgorithmError, match="on_cycle must be 'raise' or 'flag'"):
        ast.search_many(grid, [(0, 0)], [(3, 3)], on_cycle="ignore")


def test_search_many_calls_the_search_through_its_address():
    """The batch gets best_first as a first-class function (not linked in: a third of its
    cold compile), once per argument types."""
    from numba.core.types import WrapperAddressProtocol

    from astar_study import batch

    _, args = batch._kernel_args("astar", "movingai", 1.0, {})
    fn = batch.search_function(args)
    assert isinstance(fn, WrapperAddressProtocol) and fn.__wrapper_address__() > 0
    assert batch.search_function(args) is fn


def test_search_many_links_the_search_where_no_address_is_had(monkeypatch):
    """If Numba gives no address (a version without the private helper), the batch gets
    best_first itself and links it: slower to compile, the same results."""
    import numba.experimental.function_type as ft

    from astar_study import batch

    def no_address(*a):
        raise TypeError("no wrapper address in this Numba")

    monkeypatch.setattr(ft, "_get_wrapper_address", no_address)
    monkeypatch.setattr(batch, "_SEARCH_FNS", {})
    _, args = batch._kernel_args("astar", "movingai", 1.0, {})
    assert batch.search_function(args) is K.best_first
    m = ast.random_grid((30, 30), 0.25, seed=9)
    rng = np.random.default_rng(1)
    cells = [ast.random_free_cell(m.grid, rng) for _ in range(20)]
    out = ast.search_many(m.grid, cells[:10], cells[10:], "astar", "movingai")
    assert_batch_equals_search(out, [m.grid] * 10, cells[:10], cells[10:], "astar",
                               "movingai")


@numba.njit
def _search_or_fail(query, rule, cells, base, open_list, trace, costs, heap, bucket,
                    layered, codes):
    """best_first, but a MemoryError for queries from cell 5 (as a heap that cannot grow)."""
    if query[3] == 5:
        raise MemoryError("no room")
    return K.best_first(query, rule, cells, base, open_list, trace, costs, heap, bucket,
                        layered, codes)


@pytest.mark.filterwarnings("ignore::pytest.PytestUnraisableExceptionWarning")
def test_search_many_raises_when_a_search_runs_out_of_memory(monkeypatch):
    """Through an address, an exception inside the search is printed and returned as
    zeros; the batch marks that query, stops every worker (queries not taken keep the
    mark), and search_many raises MemoryError naming that query instead of returning
    zeros."""
    from numba.core.types import WrapperAddressProtocol
    from numba.experimental.function_type import _get_wrapper_address

    from astar_study import batch

    grid = np.zeros((6, 6), bool)
    starts = [(0, 1), (0, 5), (1, 0), (2, 2)]  # cells 1, 5 (fails), 6, 14
    goals = [(5, 5)] * 4
    _, args = batch._kernel_args("astar", "movingai", 1.0, {})
    queues = batch.queue_args(args)  # as search_many passes them
    real = batch.search_function(args, False, queues)
    sig = real.signature()
    _search_or_fail.compile(sig.args)
    addr = _get_wrapper_address(_search_or_fail, sig)

    class Failing(WrapperAddressProtocol):
        def __wrapper_address__(self):
            return addr

        def signature(self):
            return sig

    flat = grid.reshape(-1)
    wants = [ast.search(grid, s, (5, 5), "astar", "movingai") for s in starts]

    def run(workers):
        out_i = np.zeros((4, 6), np.int64)
        out_f = np.zeros((4, 2))
        K.batch_search(Failing(), (flat, np.zeros(1, np.int64), np.array([6]), np.array([6])),
                       None, np.zeros(4, np.int64), np.array([1, 5, 6, 14]), np.full(4, 35),
                       args, workers, out_i, out_f, queues)
        return out_i, out_f

    # One worker takes the queries in order: 0 runs, 1 fails, 2 and 3 are never taken.
    out_i, out_f = run(1)
    assert out_i[:, 0].tolist() == [K.FOUND, K.OUT_OF_MEMORY, K.OUT_OF_MEMORY,
                                    K.OUT_OF_MEMORY]
    assert out_i[0, 2] == wants[0].expanded and out_f[0, 0] == wants[0].cost
    # Two workers: query 0 was taken before query 1 failed, so it ran; 2 and 3 ran or
    # were never taken, depending on the threads' timing, and then hold their results.
    for _ in range(20):
        out_i, out_f = run(2)
        assert out_i[0, 0] == K.FOUND and out_i[1, 0] == K.OUT_OF_MEMORY
        for q in (0, 2, 3):
            if out_i[q, 0] != K.OUT_OF_MEMORY:
                assert out_i[q, 0] == K.FOUND
                assert out_i[q, 2] == wants[q].expanded and out_f[q, 0] == wants[q].cost

    monkeypatch.setattr(batch, "search_function", lambda *a: Failing())
    with pytest.raises(MemoryError,
                       match=r"query 1 ran out .* [1-3] of 4 queries have no result"):
        ast.search_many(grid, starts, goals, "astar", "movingai")


def test_fetch_add_never_gives_two_threads_the_same_value():
    """The batch's shared counter: every prange iteration takes values from one counter;
    with a plain (non-atomic) read and write, two threads would take the same value and
    the counter would end short of the total."""
    counter, taken = _take_all(np.zeros(1, np.int64), 200_000)
    assert counter[0] == 200_000
    assert np.array_equal(np.sort(taken), np.arange(200_000))
    assert K.jit._fetch_add_py(np.array([5], np.int64), 3) == 5  # the DISABLE_JIT fallback


@numba.njit(parallel=True)
def _take_all(counter, total):
    taken = np.empty(total, np.int64)
    workers = numba.get_num_threads()
    for w in numba.prange(workers):
        for i in range(w, total, workers):  # each iteration takes total / workers values
            taken[i] = K.fetch_add(counter, 1)
    return counter, taken


def test_time_query_positive():
    m = ast.random_grid((20, 20), 0.1, seed=1)
    t = ast.time_query(m.grid, m.start, m.goal, "astar", repeats=3)
    assert 0 < t < 0.01


@pytest.fixture(scope="module")
def table():
    insts = ast.random_instances((20, 20), 0.2, range(12), test=3)
    algs = ["astar", {"algorithm": "modified_astar", "label": "mod_w2", "weight": 2.0},
            "improved_astar"]
    return insts, algs, ast.run_experiment(insts, algs, "thesis", repeats=2, progress=False)


def test_run_experiment_table(table):
    insts, algs, df = table
    assert len(df) == len(insts) * len(algs)
    assert list(df.columns[-len(E.COLUMNS):]) == E.COLUMNS
    assert set(df["algorithm"]) == {"astar", "mod_w2", "improved_astar"}
    assert (df["test"] == 3).all() and df["found"].all()
    # optimum is Dijkstra's, checked independently here by BFS on unit steps
    for inst in insts:
        row = df[(df.instance == inst.name) & (df.algorithm == "astar")].iloc[0]
        assert row.optimum == ast.search(inst.grid, inst.start, inst.goal, "bfs", "thesis").moves
        assert row.cost >= row.optimum
        assert row.suboptimality == pytest.approx(row.cost / row.optimum - 1)
    assert (df["time_s"] > 0).all()


def test_run_experiment_deterministic(table):
    insts, algs, df = table
    again = ast.run_experiment(insts, algs, "thesis", timing=False, progress=False)
    cols = [c for c in df.columns if c != "time_s"]
    pd.testing.assert_frame_equal(df[cols], again[cols])


def test_run_experiment_executor_equals_in_process(table):
    insts, algs, df = table
    with ProcessPoolExecutor(2, mp_context=mp.get_context("spawn")) as ex:
        dist = ast.run_experiment(insts, algs, "thesis", timing=False, executor=ex,
                                  chunk_size=5, progress=False)
    cols = [c for c in df.columns if c != "time_s"]
    pd.testing.assert_frame_equal(df[cols], dist[cols])


def test_write_results_atomic(tmp_path, table):
    df = table[2]
    path = ast.write_results(df, tmp_path / "r.csv")
    back = pd.read_csv(path)
    assert len(back) == len(df)
    assert [p.name for p in tmp_path.iterdir()] == ["r.csv"]

    class Boom(Exception):
        pass

    class Bad(pd.DataFrame):
        def to_csv(self, *a, **k):
            raise Boom

    with pytest.raises(Boom):
        ast.write_results(Bad(df), tmp_path / "s.csv")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["r.csv"]  # no half file left


def test_summarize_t_and_bootstrap():
    df = pd.DataFrame({"algorithm": ["a"] * 50 + ["b"] * 50,
                       "x": np.r_[np.arange(50.0), np.full(50, 3.0)]})
    s = ast.summarize(df, metrics=["x"])
    a = s[s.algorithm == "a"].iloc[0]
    # t interval of the mean of 0..49: mean 24.5, sd 14.577, t(0.975, 49) = 2.0096
    assert a["mean"] == 24.5
    assert a.ci_high - a["mean"] == pytest.approx(2.009575 * 14.57738 / np.sqrt(50), rel=1e-5)
    b = s[s.algorithm == "b"].iloc[0]
    assert b.ci_low == b.ci_high == 3.0
    boot = ast.summarize(df, metrics=["x"], method="bootstrap")
    ab = boot[boot.algorithm == "a"].iloc[0]
    assert ab.ci_low < 24.5 < ab.ci_high
    with pytest.raises(ast.AstarStudyError, match="method"):
        ast.summarize(df, metrics=["x"], method="exact")
    with pytest.raises(ast.AstarStudyError, match="not in the table"):
        ast.summarize(df, metrics=["y"])


def test_run_experiment_search_timer_times_every_algorithm_around_search(table, monkeypatch):
    # timer="search" times each algorithm around search() (jps too, with the same
    # method), never through the kernel timer; every other column is as with "kernel".
    insts, algs, df = table
    import astar_study.study.experiment as E

    def no_kernel_timer(*args, **kwargs):
        raise AssertionError("time_query called with timer='search'")

    monkeypatch.setattr(E, "time_query", no_kernel_timer)
    timed = ast.run_experiment(insts, algs + ["jps"], "movingai", repeats=2, progress=False,
                               timer="search")
    assert (timed["time_s"] > 0).all() and len(timed) == len(insts) * 4
    again = ast.run_experiment(insts, algs + ["jps"], "movingai", timing=False,
                               progress=False)
    cols = [c for c in timed.columns if c != "time_s"]
    pd.testing.assert_frame_equal(timed[cols], again[cols])
    with pytest.raises(AssertionError, match="time_query"):  # the default uses it
        ast.run_experiment(insts[:1], ["astar"], "movingai", repeats=1, progress=False)


def test_runner_rejects_bad_specs():
    insts = ast.random_instances((5, 5), 0.0, [0])
    with pytest.raises(ast.AlgorithmError, match="unique"):
        ast.run_experiment(insts, ["astar", "astar"], progress=False)
    with pytest.raises(ast.AlgorithmError, match="algorithm"):
        ast.run_experiment(insts, [{"label": "x"}], progress=False)
    with pytest.raises(ast.AlgorithmError, match="weight"):
        ast.run_experiment(insts, [{"algorithm": "astar", "weight": 2}], progress=False)
    with pytest.raises(ValueError, match="timer must be one of"):
        ast.run_experiment(insts, ["astar"], progress=False, timer="wall")


def test_random_instances_random_endpoints():
    insts = ast.random_instances((30, 30), 0.3, range(10), random_endpoints=True)
    again = ast.random_instances((30, 30), 0.3, range(10), random_endpoints=True)
    for a, b in zip(insts, again):
        assert a.start == b.start and a.goal == b.goal
        np.testing.assert_array_equal(a.grid, b.grid)
        assert not a.grid[a.start] and not a.grid[a.goal]
        assert ast.search(a.grid, a.start, a.goal, "bfs").found


def test_worker_count_is_one_worker_per_thread_and_never_zero():
    from astar_study.batch import worker_count

    assert worker_count(5, threads=2) == 2
    assert worker_count(1, threads=2) == 1  # never more workers than queries
    assert worker_count(0, threads=2) == 1  # (batch_search is not called then)
    assert worker_count(1000, threads=8) == 8
