"""Load test (``make soak``): a million queries through ``search_many`` and 100,000
through ``search``, with memory sampled after every batch.

Not in the default run (``-m soak`` only; pyproject's addopts deselect it): run it with
``make soak`` or ``pytest -m soak tests/test_soak.py``. About 2 to 8 minutes on a
2-core box (6.0, 7.6, 2.7 and 2.0 measured). Smaller runs for a quick look: ``ASTAR_SOAK_BATCHES``
(batches of 10,000 ``search_many`` queries, default 100) and ``ASTAR_SOAK_SEARCHES``
(``search`` calls, default 100,000).

What it checks:

- memory stays flat: the resident set size (``/proc/self/statm``) sampled after every
  batch never rises more than ``RSS_BOUND`` above its value at the end of the warm-up
  batches, and the Numba runtime's count of live allocations (NRT statistics) returns to
  the same value after every batch (a kernel that leaked one array per query would show
  up there first);
- every result passes the invariants of the test suite (``tests/invariants.py``):
  ``check_counts`` on each of the 1.1 million results, full path checks
  (``check_result``: endpoints, adjacency, free cells, corner rule, cost and length
  recomputed) on every ``search`` result, and on a sample ``found`` against reachability
  and ``cost`` against the optimum (the package's Dijkstra on a large sample, the
  independent scipy reference of ``tests/reference.py`` on a small one, where a failed
  search must also have exhausted exactly the reachable cells).

Sizes are drawn log-uniformly in 16..256 (``search``: 16..128) per side, densities
uniformly in 0..0.4, endpoints uniformly among free cells (so some goals are
unreachable); each batch of ``search_many`` runs one (algorithm, conventions) pair over
50 grids, cycling through every pair.
"""

from __future__ import annotations

import math
import os
import resource
import time
from types import SimpleNamespace

import numpy as np
import pytest

import astar_study as ast
from invariants import (
    check_counts,
    check_not_below,
    check_optimal,
    check_result,
)
from reference import reachable_from_distances, scipy_distances

pytestmark = pytest.mark.soak

BATCH = 10_000  # search_many queries per call
BATCHES = int(os.environ.get("ASTAR_SOAK_BATCHES", "100"))
GRIDS_PER_BATCH = 50
SEARCHES = int(os.environ.get("ASTAR_SOAK_SEARCHES", "100000"))
SEARCH_BATCH = 1_000  # search calls between memory samples
GRIDS_PER_SEARCH_BATCH = 20
WARMUP = 5  # batches before the memory baseline is taken
RSS_BOUND = 50 * 2**20  # bytes the RSS may rise above the baseline
OPT_SAMPLE = 500  # queries per batch checked against the package's Dijkstra optimum
REF_SAMPLE = 3  # queries per batch checked against the scipy reference
SEARCH_REF_EVERY = 100  # every k-th search call also checked against the reference

ALGORITHMS = ("astar", "dijkstra", "bfs", "greedy", "weighted_astar", "improved_astar",
              "modified_astar")
WEIGHTED = ("weighted_astar", "improved_astar", "modified_astar")
WEIGHTS = (1.0, 1.5, 3.0)  # cycled for the weighted algorithms
CONVENTIONS = {
    "thesis": ast.THESIS,
    "movingai": ast.MOVINGAI,
    "four_connected": ast.Conventions(4, "unit", "manhattan", "never", "generate", "smaller_h"),
    "one_free_euclid": ast.Conventions(8, "octile", "euclidean", "if_one_free", "expand", "fifo"),
}
#: Admissible, consistent heuristic and goal tested on expansion: A* is optimal.
OPTIMAL_UNDER = ("movingai", "one_free_euclid")
#: JPS (search only) needs goal_test="expand" on 8 neighbours with octile costs.
JPS_UNDER = ("movingai", "one_free_euclid")

SQRT2 = math.sqrt(2.0)
MB = 2**20


# --- memory -----------------------------------------------------------------------------


def rss() -> int:
    """Current resident set size in bytes (peak RSS where /proc is missing)."""
    try:
        with open("/proc/self/statm") as fh:
            return int(fh.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")
    except OSError:
        return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024


def _nrt_stats():
    """Numba runtime statistics switched on (private API: None if it moved)."""
    try:
        from numba.core.runtime import _nrt_python, rtsys

        _nrt_python.memsys_enable_stats()
        return rtsys
    except (ImportError, AttributeError):
        return None


def live_allocations(rtsys) -> int | None:
    if rtsys is None:
        return None
    s = rtsys.get_allocation_stats()
    return s.alloc - s.free


class Memory:
    """RSS and live NRT allocations, sampled after every batch."""

    def __init__(self):
        self.rtsys = _nrt_stats()
        self.rss = []
        self.live = []

    def sample(self):
        self.rss.append(rss())
        self.live.append(live_allocations(self.rtsys))

    def check_flat(self, label):
        base = self.rss[WARMUP]  # after WARMUP batches (sample 0 is before the first)
        rest = self.rss[WARMUP:]
        growth = max(rest) - base
        assert growth <= RSS_BOUND, (
            f"{label}: RSS rose {growth / MB:.1f} MB above {base / MB:.1f} MB after the "
            f"warm-up (bound {RSS_BOUND / MB:.0f} MB); samples in MB: "
            f"{[round(r / MB, 1) for r in self.rss]}"
        )
        if self.live[0] is not None:
            live = self.live[WARMUP:]
            assert max(live) == min(live) == self.live[WARMUP], (
                f"{label}: live Numba allocations drift between batches: {self.live}"
            )

    def report(self, label, queries, seconds):
        r = [v / MB for v in self.rss]
        total = (f"{self.rtsys.get_allocation_stats().alloc:,}" if self.rtsys is not None
                 else "n/a")
        return (f"\n[soak] {label}: {queries:,} queries in {seconds:.1f} s "
                f"({seconds / queries * 1e6:.1f} us/query, {len(r) - 1} batches); RSS MB "
                f"start {r[0]:.1f}, after warm-up {r[WARMUP]:.1f}, max {max(r):.1f}, "
                f"end {r[-1]:.1f}; live NRT allocations {self.live[WARMUP]} -> "
                f"{self.live[-1]} (of {total} made)")


# --- random work ------------------------------------------------------------------------


def random_grids(rng, n, max_log2):
    grids = []
    for _ in range(n):
        rows, cols = (int(v) for v in 2.0 ** rng.uniform(4, max_log2, size=2))
        grid = rng.random((rows, cols)) < rng.uniform(0.0, 0.4)
        grid[rng.integers(rows), rng.integers(cols)] = False  # at least one free cell
        grids.append(grid)
    return grids


def random_queries(rng, grids, n):
    """(grid_index, starts, goals): endpoints uniform among each grid's free cells."""
    index = rng.integers(0, len(grids), size=n)
    starts = np.empty((n, 2), np.int64)
    goals = np.empty((n, 2), np.int64)
    for g, grid in enumerate(grids):
        q = np.flatnonzero(index == g)
        free = np.flatnonzero(~grid.reshape(-1))
        for out in (starts, goals):
            cells = free[rng.integers(0, len(free), size=len(q))]
            out[q, 0], out[q, 1] = np.divmod(cells, grid.shape[1])
    return index, starts, goals


def pair(b):
    """The (algorithm, conventions name, weight) of batch ``b``: every pair in turn."""
    names = list(CONVENTIONS)
    alg = ALGORITHMS[b % len(ALGORITHMS)]
    conv = names[(b // len(ALGORITHMS)) % len(names)]
    weight = WEIGHTS[(b // (len(ALGORITHMS) * len(names))) % len(WEIGHTS)]
    return alg, conv, weight if alg in WEIGHTED else 1.0


def truth(grid, start, goal, conv):
    """(optimum, reachable set) from the scipy reference, independent of the kernels."""
    dist = scipy_distances(grid, start, conv)
    return float(dist[tuple(goal)]), reachable_from_distances(dist)


# --- checks of a batch ------------------------------------------------------------------


def check_batch(out, conv, starts, goals):
    """Invariants of every query of a BatchResult (no paths: counts and the scalars)."""
    n = len(starts)
    assert len(out) == n
    for q in range(n):  # the suite's own checker, query by query
        check_counts(SimpleNamespace(
            expanded=int(out.expanded[q]), generated=int(out.generated[q]),
            pushes=int(out.pushes[q]), reopened=int(out.reopened[q])))
    found = out.found
    assert found.dtype == bool
    miss = ~found
    assert np.all(out.moves[miss] == -1) and np.all(np.isnan(out.cost[miss]))
    assert np.all(np.isnan(out.length[miss]))
    moves, cost, length = out.moves[found], out.cost[found], out.length[found]
    assert np.all(np.isfinite(cost)) and np.all(np.isfinite(length)) and np.all(moves >= 0)
    d = np.abs(starts[found] - goals[found])
    lower = d.sum(axis=1) if conv.connectivity == 4 else d.max(axis=1)
    assert np.all(moves >= lower), "a path shorter than the distance between its endpoints"
    eps = 1e-9 * np.maximum(1.0, moves)
    assert np.all(length >= moves - eps) and np.all(length <= moves * SQRT2 + eps)
    if conv.connectivity == 4 or conv.step_cost == "unit":
        assert np.all(cost == moves)
    else:
        assert np.all(cost >= moves - eps) and np.all(cost <= moves * SQRT2 + eps)
    if conv.connectivity == 4:
        assert np.all(length == moves)
    same = np.all(starts == goals, axis=1)
    assert np.all(found[same]) and np.all(out.moves[same] == 0)


def check_optimum_sample(out, grids, index, starts, goals, alg, conv_name, rng):
    """found against reachability and cost against the optimum (package Dijkstra)."""
    conv = CONVENTIONS[conv_name]
    q = rng.choice(len(starts), size=min(OPT_SAMPLE, len(starts)), replace=False)
    opt = ast.search_many(grids, starts[q], goals[q], "dijkstra",
                          conv.replace(goal_test="expand"), grid_index=index[q])
    np.testing.assert_array_equal(out.found[q], opt.found, "found disagrees with reachability")
    for k, qq in enumerate(q):
        if not out.found[qq]:
            continue
        res = SimpleNamespace(cost=float(out.cost[qq]))
        check_not_below(res, float(opt.cost[k]))
        if conv_name in OPTIMAL_UNDER and alg in ("astar", "dijkstra"):
            check_optimal(res, float(opt.cost[k]))


def check_reference_sample(out, grids, index, starts, goals, alg, conv_name, weight, rng):
    """A few queries in full: search() with its path, against the scipy reference, and
    equal to the batch's row."""
    conv = CONVENTIONS[conv_name]
    for qq in rng.choice(len(starts), size=REF_SAMPLE, replace=False):
        grid = grids[index[qq]]
        s, t = tuple(int(v) for v in starts[qq]), tuple(int(v) for v in goals[qq])
        optimum, reach = truth(grid, s, t, conv)
        res = ast.search(grid, s, t, alg, conv, weight)
        check_result(res, grid, s, t, conv, optimum=optimum, reachable=reach)
        assert res.found == out.found[qq]
        for k in ("expanded", "generated", "pushes", "reopened", "moves"):
            assert getattr(res, k) == getattr(out, k)[qq], k
        if res.found:
            assert res.cost == out.cost[qq] and res.length == out.length[qq]
        del res


# --- the soak ---------------------------------------------------------------------------


def test_soak_search_many(capsys):
    assert BATCHES > WARMUP
    ast.search_many(np.zeros((2, 2), bool), [(0, 0)], [(1, 1)])  # compile / load first
    mem = Memory()
    mem.sample()
    queries = 0
    t0 = time.perf_counter()
    for b in range(BATCHES):
        rng = np.random.default_rng([2024, b])
        alg, conv_name, weight = pair(b)
        conv = CONVENTIONS[conv_name]
        grids = random_grids(rng, GRIDS_PER_BATCH, 8)
        index, starts, goals = random_queries(rng, grids, BATCH)
        out = ast.search_many(grids, starts, goals, alg, conv, weight, grid_index=index)
        queries += len(out)
        check_batch(out, conv, starts, goals)
        check_optimum_sample(out, grids, index, starts, goals, alg, conv_name, rng)
        check_reference_sample(out, grids, index, starts, goals, alg, conv_name, weight, rng)
        del out, grids, index, starts, goals
        mem.sample()
    seconds = time.perf_counter() - t0
    with capsys.disabled():
        print(mem.report("search_many", queries, seconds))
    assert queries == BATCHES * BATCH
    mem.check_flat("search_many")


def test_soak_search(capsys):
    batches = max(WARMUP + 1, SEARCHES // SEARCH_BATCH)
    ast.search(np.zeros((2, 2), bool), (0, 0), (1, 1))
    ast.search(np.zeros((2, 2), bool), (0, 0), (1, 1), "jps", ast.MOVINGAI)
    mem = Memory()
    mem.sample()
    queries = found = 0
    algorithms = ALGORITHMS + ("jps",)
    names = list(CONVENTIONS)
    t0 = time.perf_counter()
    for b in range(batches):
        rng = np.random.default_rng([2025, b])
        grids = random_grids(rng, GRIDS_PER_SEARCH_BATCH, 7)
        index, starts, goals = random_queries(rng, grids, SEARCH_BATCH)
        for q in range(SEARCH_BATCH):
            alg = algorithms[int(rng.integers(len(algorithms)))]
            conv_name = names[int(rng.integers(len(names)))]
            if alg == "jps" and conv_name not in JPS_UNDER:
                conv_name = JPS_UNDER[int(rng.integers(len(JPS_UNDER)))]
            conv = CONVENTIONS[conv_name]
            weight = float(WEIGHTS[int(rng.integers(len(WEIGHTS)))]) \
                if alg in WEIGHTED else 1.0
            grid = grids[index[q]]
            s, t = tuple(int(v) for v in starts[q]), tuple(int(v) for v in goals[q])
            res = ast.search(grid, s, t, alg, conv, weight)
            queries += 1
            found += bool(res.found)
            if queries % SEARCH_REF_EVERY == 0:
                optimum, reach = truth(grid, s, t, conv)
                # JPS generates jump points only: a failed JPS has not generated every
                # reachable cell, so it is checked against the optimum alone.
                check_result(res, grid, s, t, conv, optimum=optimum,
                             reachable=None if alg == "jps" else reach)
                if conv_name in OPTIMAL_UNDER and alg in ("astar", "dijkstra", "jps") \
                        and res.found:
                    check_optimal(res, optimum)
            else:
                check_result(res, grid, s, t, conv)
            del res
        del grids, index, starts, goals
        mem.sample()
    seconds = time.perf_counter() - t0
    with capsys.disabled():
        print(mem.report("search", queries, seconds) + f"; {found:,} found")
    assert queries == batches * SEARCH_BATCH
    mem.check_flat("search")
