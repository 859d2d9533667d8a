"""The bucket queue (``kernels.bucket_ok``): where it is used, and that it pops in the
heap's exact (f, tie key, sequence) order, so every count and trace equals the reference's
(the plain-Python heapq transcription in ``tests/reference.py``) and ``search_many`` equals
``search`` bit for bit."""

from __future__ import annotations

import numpy as np
import pytest

import astar_study as ast
import test_differential as td
from cases import assert_batch_equals_search, queue_of, random_queries

TIE_BREAKS = ("fifo", "lifo", "larger_g", "smaller_h")

# (connectivity, step_cost, heuristic): the rules a bucket queue serves for A*
BUCKET_RULES = [(8, "unit", "chebyshev"), (4, "unit", "manhattan"), (8, "unit", "zero")]


def uses_bucket(algorithm, conv, weight=1.0):
    return queue_of(algorithm, conv, weight) == "bucket"


def test_bucket_ok_only_where_priorities_are_integers_that_never_drop():
    pyastar2d = ast.Conventions(8, "unit", "chebyshev", "allowed", "expand", "larger_g")
    assert uses_bucket("astar", pyastar2d)
    assert uses_bucket("dijkstra", ast.THESIS)  # unit steps, h forced to zero
    assert uses_bucket("bfs", ast.MOVINGAI)  # unit priorities whatever the costs
    assert uses_bucket("astar", ast.THESIS.replace(connectivity=4))  # Manhattan on 4
    # octile costs, Manhattan on 8 neighbours (f can drop), h(parent) terms, V, weights
    assert not uses_bucket("astar", ast.MOVINGAI)
    assert not uses_bucket("dijkstra", ast.MOVINGAI)
    assert not uses_bucket("astar", ast.THESIS)
    assert not uses_bucket("improved_astar", pyastar2d)
    assert not uses_bucket("modified_astar", pyastar2d)
    assert not uses_bucket("greedy", pyastar2d)
    assert not uses_bucket("weighted_astar", pyastar2d, weight=2.0)


@pytest.mark.parametrize("tie", TIE_BREAKS)
@pytest.mark.parametrize("goal_test", ["generate", "expand"])
@pytest.mark.parametrize("rule", BUCKET_RULES)
def test_counts_and_traces_equal_the_reference(rule, goal_test, tie):
    td.compare_rule_with_reference(rule, goal_test, tie, ("astar", "dijkstra", "bfs"), 12,
                                   "bucket")


def test_unreachable_goal_and_start_on_goal():
    conv = ast.Conventions(8, "unit", "chebyshev", "never", "expand", "larger_g")
    grid = np.zeros((9, 9), bool)
    grid[4, :] = True
    td.compare_with_reference(grid, (0, 0), (8, 8), conv, "astar", {})
    res = ast.search(grid, (0, 0), (8, 8), "astar", conv)
    assert not res.found and res.expanded == 36  # every reachable cell, once
    td.compare_with_reference(grid, (2, 2), (2, 2), conv, "astar", {})


def test_long_search_grows_the_entry_pool():
    # A 120 x 120 open grid, LIFO ties: far more entries than the initial 1800-entry pool.
    conv = ast.Conventions(8, "unit", "zero", "allowed", "expand", "lifo")
    grid = np.zeros((120, 120), bool)
    ref = td.compare_with_reference(grid, (0, 0), (119, 119), conv, "astar", {},
                                    events=False)
    assert ref["pushes"] > 1800


def test_search_many_equals_search_bit_for_bit():
    rng = np.random.default_rng(11)
    conv = ast.Conventions(8, "unit", "chebyshev", "allowed", "expand", "larger_g")
    grids, starts, goals = random_queries(rng, 40, 40, 0.4)
    out = ast.search_many(grids, starts, goals, "astar", conv)
    assert_batch_equals_search(out, grids, starts, goals, "astar", conv)
