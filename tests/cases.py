"""Test cases shared by the tests: random grids and queries, Moving AI scenarios."""

import numpy as np

import astar_study as ast
from astar_study import kernels as K
from astar_study.search import algorithm_codes, kernel_args


def load(name):
    """A map of data/movingai and its scenarios (checked against the map)."""
    grid = ast.read_map(ast.data_path(f"movingai/{name}.map"))
    scen = ast.read_scen(ast.data_path(f"movingai/{name}.map.scen"), grid)
    return grid, scen


def spread(scen, k):
    """k scenarios evenly spaced over the file sorted by bucket (short to long)."""
    scen = scen.sort_values("bucket", kind="stable").reset_index(drop=True)
    idx = np.unique(np.linspace(0, len(scen) - 1, k).round().astype(int))
    return scen.iloc[idx]


def random_instance(rng, max_side, max_density):
    """A random grid (side 1..max_side, density 0..max_density) with two free endpoints."""
    rows, cols = (int(v) for v in rng.integers(1, max_side + 1, 2))
    grid = rng.random((rows, cols)) < rng.uniform(0.0, max_density)
    free = np.argwhere(~grid)
    if len(free) == 0:
        grid[0, 0] = False
        free = np.argwhere(~grid)
    s, t = (tuple(int(v) for v in free[rng.integers(len(free))]) for _ in range(2))
    return grid, s, t


def random_queries(rng, count, max_side, max_density):
    """``count`` :func:`random_instance` draws as (grids, starts, goals) lists, for
    ``search_many``."""
    grids, starts, goals = [], [], []
    for _ in range(count):
        grid, s, t = random_instance(rng, max_side, max_density)
        grids.append(grid)
        starts.append(s)
        goals.append(t)
    return grids, starts, goals


def assert_batch_equals_search(out, grids, starts, goals, algorithm, conv):
    """Query by query, the ``search_many`` result ``out`` equals ``search``'s: found, every
    count, moves, cost and length bit for bit, and the paths when ``out`` has them.
    Returns the ``search`` results."""
    refs = []
    for q, (grid, s, t) in enumerate(zip(grids, starts, goals)):
        ref = ast.search(grid, s, t, algorithm, conv)
        assert out.found[q] == ref.found
        for k in ("expanded", "generated", "pushes", "reopened", "moves"):
            assert getattr(out, k)[q] == getattr(ref, k), k
        if ref.found:
            assert out.cost[q] == ref.cost and out.length[q] == ref.length
        else:
            assert np.isnan(out.cost[q])
        if out.paths is not None:
            np.testing.assert_array_equal(out.paths[q], ref.path)  # (0, 2) if not found
        refs.append(ref)
    return refs


def queue_of(algorithm, conv, weight=1.0):
    """The open list the best-first core picks for this search: "bucket", "layered" or
    "heap" (kernels.bucket_ok, then kernels.layered_ok)."""
    r = kernel_args(algorithm, conv, algorithm_codes(algorithm, weight))
    if K.bucket_ok(r.connectivity, r.step_cost, r.heuristic, r.priority_unit, r.g_coef,
                   r.weight, r.hp_coef, r.child_rule):
        return "bucket"
    if K.layered_ok(r.connectivity, r.step_cost, r.heuristic, r.priority_unit, r.g_coef,
                    r.weight, r.hp_coef, r.child_rule, r.tie_break):
        return "layered"
    return "heap"
