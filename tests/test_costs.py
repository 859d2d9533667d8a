"""Costmaps in the search (``search(..., costs=...)``, ``search_many(..., costs=...)``).

The reference is ``scipy.sparse.csgraph.dijkstra`` on a graph built here from the grid,
the costs and the move rules, written out again from the documented semantics (the
``search`` and ``Conventions`` docstrings): a move of (dr, dc) is legal when it lands in
the grid on a cell that is neither an obstacle nor of cost inf and passes its corner under
the corner rule (an inf cell counts as an obstacle there too); it costs its step cost (1,
or sqrt 2 for a diagonal under octile steps) times the cost of the cell entered
(``"entered"``) or the mean of the two cells (``"mean"``). Nothing here calls the
package's kernels or helpers to build a reference.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.sparse
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.sparse.csgraph import dijkstra as csgraph_dijkstra

import astar_study as ast
from conftest import ADMISSIBLE, TIE_BREAKS

SQRT2 = math.sqrt(2.0)
CORNERS = ("allowed", "if_one_free", "never")
COST_RULES = ("entered", "mean")
BEST_FIRST = ("astar", "dijkstra", "bfs", "greedy", "weighted_astar", "improved_astar",
              "modified_astar")
OWN_KERNELS = ("jps", "theta_star", "lazy_theta_star")
REL = 1e-9  # float sums of the same moves in another order


# --- the independent reference -------------------------------------------------------


def offsets(connectivity):
    if connectivity == 4:
        return [(-1, 0), (0, -1), (0, 1), (1, 0)]
    return [(dr, dc) for dr in (-1, 0, 1) for dc in (-1, 0, 1) if (dr, dc) != (0, 0)]


def blocked_of(grid, costs):
    return np.asarray(grid, bool) | ~np.isfinite(costs)


def corner_ok(blocked, r, c, dr, dc, corner):
    if dr == 0 or dc == 0 or corner == "allowed":
        return True
    a, b = blocked[r + dr, c], blocked[r, c + dc]
    return not (a and b) if corner == "if_one_free" else not (a or b)


def move_cost(costs, a, b, dr, dc, conv):
    step = SQRT2 if (conv.step_cost == "octile" and dr != 0 and dc != 0) else 1.0
    cell = costs[b] if conv.cost_rule == "entered" else (costs[a] + costs[b]) / 2.0
    return step * cell


def cost_graph(grid, costs, conv):
    """The costmap as a directed CSR graph, node r * cols + c, in plain Python loops."""
    blocked = blocked_of(grid, costs)
    rows, cols = blocked.shape
    src, dst, wts = [], [], []
    for r in range(rows):
        for c in range(cols):
            if blocked[r, c]:
                continue
            for dr, dc in offsets(conv.connectivity):
                nr, nc = r + dr, c + dc
                if not (0 <= nr < rows and 0 <= nc < cols) or blocked[nr, nc]:
                    continue
                if not corner_ok(blocked, r, c, dr, dc, conv.corner_cutting):
                    continue
                src.append(r * cols + c)
                dst.append(nr * cols + nc)
                wts.append(move_cost(costs, (r, c), (nr, nc), dr, dc, conv))
    n = rows * cols
    return scipy.sparse.csr_matrix((np.array(wts, float), (np.array(src, int),
                                                           np.array(dst, int))), shape=(n, n))


def optimum(grid, costs, start, goal, conv):
    """The cheapest path's cost by scipy (inf if none)."""
    cols = np.asarray(grid).shape[1]
    dist = csgraph_dijkstra(cost_graph(grid, costs, conv), directed=True,
                            indices=start[0] * cols + start[1])
    return float(dist[goal[0] * cols + goal[1]])


def check_path(res, grid, costs, start, goal, conv):
    """A legal path from start to goal whose move costs, recomputed, sum to ``cost``."""
    blocked = blocked_of(grid, costs)
    cells = [tuple(int(v) for v in p) for p in res.path]
    assert cells[0] == tuple(start) and cells[-1] == tuple(goal)
    assert res.moves == len(cells) - 1
    total = []
    for a, b in zip(cells, cells[1:]):
        dr, dc = b[0] - a[0], b[1] - a[1]
        assert (dr, dc) in offsets(conv.connectivity), f"{a} -> {b} is not a move"
        assert not blocked[b], f"the path enters the blocked cell {b}"
        assert corner_ok(blocked, a[0], a[1], dr, dc, conv.corner_cutting), f"{a} -> {b}"
        total.append(move_cost(costs, a, b, dr, dc, conv))
    want = math.fsum(total)
    assert math.isclose(res.cost, want, rel_tol=REL, abs_tol=1e-12), (res.cost, want)


# --- instances -----------------------------------------------------------------------


def costmap(rows, cols, density, inf_share, seed, kind):
    """A seeded grid and costmap: costs uniform in [0.1, 10), or whole numbers 1..5
    (many ties), with a share of the cells at inf; start and goal free and finite."""
    rng = np.random.default_rng(seed)
    grid = rng.random((rows, cols)) < density
    if kind == "whole":
        costs = rng.integers(1, 6, (rows, cols)).astype(float)
    else:
        costs = rng.uniform(0.1, 10.0, (rows, cols))
    costs[rng.random((rows, cols)) < inf_share] = np.inf
    start = (int(rng.integers(rows)), int(rng.integers(cols)))
    goal = (int(rng.integers(rows)), int(rng.integers(cols)))
    for cell in (start, goal):
        grid[cell] = False
        if not np.isfinite(costs[cell]):
            costs[cell] = 1.0
    return grid, costs, start, goal


@st.composite
def costed_cases(draw, max_side=14):
    rows = draw(st.integers(1, max_side))
    cols = draw(st.integers(1, max_side))
    density = draw(st.sampled_from([0.0, 0.1, 0.25, 0.4]))
    inf_share = draw(st.sampled_from([0.0, 0.05, 0.15]))
    kind = draw(st.sampled_from(["real", "whole"]))
    seed = draw(st.integers(0, 2**32 - 1))
    return costmap(rows, cols, density, inf_share, seed, kind)


@st.composite
def costed_conventions(draw, admissible=True):
    connectivity = draw(st.sampled_from([4, 8]))
    step_cost = draw(st.sampled_from(["unit", "octile"]))
    heuristics = (ADMISSIBLE[(connectivity, step_cost)] if admissible
                  else ("manhattan", "euclidean", "octile", "chebyshev", "zero"))
    return ast.Conventions(
        connectivity=connectivity, step_cost=step_cost,
        heuristic=draw(st.sampled_from(heuristics)),
        corner_cutting=draw(st.sampled_from(CORNERS)),
        goal_test="expand" if admissible else draw(st.sampled_from(["generate", "expand"])),
        tie_break=draw(st.sampled_from(TIE_BREAKS)),
        cost_rule=draw(st.sampled_from(COST_RULES)))


# --- optimality against scipy --------------------------------------------------------


@settings(max_examples=200)
@given(costed_cases(), costed_conventions())
def test_dijkstra_and_astar_cost_what_scipy_finds(case, conv):
    grid, costs, start, goal = case
    best = optimum(grid, costs, start, goal, conv)
    for algorithm in ("dijkstra", "astar"):
        res = ast.search(grid, start, goal, algorithm, conv, costs=costs)
        assert res.found == math.isfinite(best), (algorithm, res.found, best)
        if res.found:
            check_path(res, grid, costs, start, goal, conv)
            assert math.isclose(res.cost, best, rel_tol=REL, abs_tol=1e-12), (
                algorithm, res.cost, best)
            assert res.expanded <= res.generated + res.reopened <= res.pushes + res.reopened


@settings(max_examples=150)
@given(costed_cases(), costed_conventions(), st.sampled_from([1.0, 1.5, 2.0, 4.0]))
def test_weighted_astar_stays_within_w_of_the_optimum(case, conv, w):
    grid, costs, start, goal = case
    best = optimum(grid, costs, start, goal, conv)
    res = ast.search(grid, start, goal, "weighted_astar", conv, weight=w, costs=costs)
    assert res.found == math.isfinite(best)
    if res.found:
        check_path(res, grid, costs, start, goal, conv)
        assert res.cost <= w * best * (1 + REL) + 1e-12, (res.cost, w, best)
        assert res.cost >= best * (1 - REL) - 1e-12


@settings(max_examples=150)
@given(costed_cases(), costed_conventions(admissible=False),
       st.sampled_from(["greedy", "bfs", "improved_astar", "modified_astar",
                        "weighted_astar"]),
       st.sampled_from([0.5, 1.0, 2.0]))
def test_every_best_first_algorithm_finds_a_legal_path_it_costs_right(case, conv, algorithm,
                                                                       w):
    grid, costs, start, goal = case
    best = optimum(grid, costs, start, goal, conv)
    kw = {"weight": w} if algorithm in ("weighted_astar", "improved_astar",
                                        "modified_astar") else {}
    res = ast.search(grid, start, goal, algorithm, conv, costs=costs, **kw)
    assert res.found == math.isfinite(best)
    if res.found:
        check_path(res, grid, costs, start, goal, conv)
        assert res.cost >= best * (1 - REL) - 1e-12


def test_the_cost_rules_by_hand():
    """A 1 x 3 corridor of costs 1, 3, 5: entering costs 3 + 5, the means (1 + 3) / 2 +
    (3 + 5) / 2; octile diagonals cost sqrt 2 times the cell cost."""
    grid = np.zeros((1, 3), bool)
    costs = np.array([[1.0, 3.0, 5.0]])
    entered = ast.MOVINGAI
    mean = ast.MOVINGAI.replace(cost_rule="mean")
    assert ast.search(grid, (0, 0), (0, 2), "astar", entered, costs=costs).cost == 8.0
    assert ast.search(grid, (0, 0), (0, 2), "astar", mean, costs=costs).cost == 6.0
    assert ast.search(grid, (0, 2), (0, 0), "astar", entered, costs=costs).cost == 4.0
    diag = np.array([[1.0, 9.0], [9.0, 2.0]])
    res = ast.search(np.zeros((2, 2), bool), (0, 0), (1, 1), "astar", entered, costs=diag)
    assert res.moves == 1 and res.cost == SQRT2 * 2.0
    res = ast.search(np.zeros((2, 2), bool), (0, 0), (1, 1), "astar", mean, costs=diag)
    assert res.moves == 1 and res.cost == SQRT2 * 1.5


def test_a_star_goes_round_an_expensive_block_only_when_it_pays():
    """Through a block of cost k or round it: round (6 moves, 2 diagonals) when k is
    high, straight through (4 moves) when k is low."""
    grid = np.zeros((5, 5), bool)
    for k, moves in ((10.0, 6), (1.1, 4)):
        costs = np.ones((5, 5))
        costs[1:4, 1:4] = k
        res = ast.search(grid, (2, 0), (2, 4), "astar", "movingai", costs=costs)
        best = optimum(grid, costs, (2, 0), (2, 4), ast.MOVINGAI)
        assert res.moves == moves and math.isclose(res.cost, best, rel_tol=1e-12)


def test_heuristic_and_trace_are_in_cost_units():
    """h is scaled by the smallest free cost (2 here: the cells of cost 0.5 and 1 are
    the grid's obstacles and not read); the goal's g in the trace is the reported cost,
    bit for bit (both add the same move costs from the start)."""
    rng = np.random.default_rng(3)
    grid = np.zeros((12, 12), bool)
    grid[0, 11] = grid[11, 0] = True
    costs = rng.uniform(2.0, 6.0, (12, 12))
    costs[5, 5] = 2.0
    costs[0, 11], costs[11, 0] = 0.5, -1.0
    res = ast.search(grid, (0, 0), (11, 11), "astar", "movingai", costs=costs, trace=True)
    first = res.trace.iloc[0]
    assert first.event == "push" and first.h == 2.0 * 11 * SQRT2 and first.g == 0.0
    goal = res.trace[(res.trace.event == "pop") & (res.trace.row == 11)
                     & (res.trace.col == 11)].iloc[-1]
    assert goal.g == res.cost
    # the scaled h never exceeds the cheapest cost to the goal (scipy, backwards)
    to_goal = csgraph_dijkstra(cost_graph(grid, costs, ast.MOVINGAI).T, directed=True,
                               indices=11 * 12 + 11).reshape(12, 12)
    for row in res.trace[res.trace.event == "pop"].itertuples():
        assert row.h <= to_goal[row.row, row.col] * (1 + REL)


# --- uniform costs, JPS and Theta* ---------------------------------------------------


@pytest.mark.parametrize("algorithm", BEST_FIRST + OWN_KERNELS)
@pytest.mark.parametrize("c", [0.5, 3.0, 7.25])
def test_uniform_costs_scale_the_cost_of_every_algorithm(algorithm, c):
    m = ast.random_grid((24, 24), 0.25, seed=11, solvable=True)
    base = ast.search(m.grid, m.start, m.goal, algorithm, "movingai", trace=True)
    res = ast.search(m.grid, m.start, m.goal, algorithm, "movingai", trace=True,
                     costs=np.full(m.grid.shape, c))
    assert res.found and res.cost == c * base.cost and res.length == base.length
    np.testing.assert_array_equal(res.path, base.path)
    for name in ("expanded", "generated", "pushes", "reopened", "scanned"):
        assert getattr(res, name) == getattr(base, name), name
    for column in ("g", "h", "f"):
        np.testing.assert_array_equal(res.trace[column], c * base.trace[column])


def _with_an_island(grid, island_cost, c):
    """``grid`` with two rows below it: obstacles, then one free cell (the island, no
    neighbour free) of cost ``island_cost``; every other cell costs ``c``. The island is
    never reached, but makes the costmap non-uniform."""
    rows, cols = grid.shape
    padded = np.ones((rows + 2, max(cols, 2)), bool)
    padded[:rows, :cols] = grid
    padded[:rows, cols:] = True
    padded[rows + 1, 0] = False
    costs = np.full(padded.shape, c)
    costs[rows + 1, 0] = island_cost
    return padded, costs


@settings(max_examples=120)
@given(st.integers(0, 2**32 - 1), st.sampled_from(BEST_FIRST),
       st.sampled_from([0.5, 2.0, 4.0]),
       st.sampled_from(["manhattan", "chebyshev", "euclidean", "zero"]),
       st.sampled_from([4, 8]), st.sampled_from(TIE_BREAKS),
       st.sampled_from(["generate", "expand"]), st.sampled_from([1.0, 1.5, 3.0]))
def test_the_costed_kernel_runs_a_scaled_unit_map_as_the_plain_one(seed, algorithm, c, h,
                                                                   connectivity, tie, goal_test,
                                                                   w):
    """Under unit steps, costs of c everywhere reached (a power of two: every sum, h, f
    and V exact) make the costed search (the costmap is non-uniform through an island no
    search reaches) the plain one with every value times c: the same pops, counts and
    path."""
    rng = np.random.default_rng(seed)
    side = int(rng.integers(2, 16))
    grid = rng.random((side, side)) < 0.3
    start = (int(rng.integers(side)), int(rng.integers(side)))
    goal = (int(rng.integers(side)), int(rng.integers(side)))
    grid[start] = grid[goal] = False
    padded, costs = _with_an_island(grid, 1000.0 * c, c)
    conv = ast.Conventions(connectivity, "unit", h, "allowed", goal_test, tie)
    kw = {"weight": w} if algorithm in ("weighted_astar", "improved_astar",
                                        "modified_astar") else {}
    plain = ast.search(padded, start, goal, algorithm, conv, trace=True, **kw)
    costed = ast.search(padded, start, goal, algorithm, conv, trace=True, costs=costs, **kw)
    assert costed.found == plain.found
    for name in ("expanded", "generated", "pushes", "reopened"):
        assert getattr(costed, name) == getattr(plain, name), name
    np.testing.assert_array_equal(costed.path, plain.path)
    if plain.found:
        assert costed.cost == c * plain.cost
    assert len(costed.trace) == len(plain.trace)
    np.testing.assert_array_equal(costed.trace.event, plain.trace.event)
    scale = 1.0 if algorithm == "bfs" else c  # (BFS orders by moves: its g counts them)
    for column in ("g", "h", "h_parent", "V", "f"):
        np.testing.assert_array_equal(costed.trace[column], scale * plain.trace[column])


@pytest.mark.parametrize("algorithm", OWN_KERNELS)
def test_jps_and_theta_refuse_non_uniform_costs(algorithm):
    grid = np.zeros((6, 6), bool)
    costs = np.ones((6, 6))
    costs[2, 3] = 2.0
    with pytest.raises(ast.CostError, match=r"costs are not uniform \(free cells cost 1 to "
                                            r"2\).*Use astar or dijkstra"):
        ast.search(grid, (0, 0), (5, 5), algorithm, "movingai", costs=costs)
    # the cells the grid blocks are not read: a uniform map for them
    grid[2, 3] = True
    res = ast.search(grid, (0, 0), (5, 5), algorithm, "movingai", costs=costs)
    assert res.found and res.cost == ast.search(grid, (0, 0), (5, 5), algorithm,
                                                "movingai").cost


def test_inf_blocks_a_cell_as_the_grid_does():
    m = ast.random_grid((20, 20), 0.2, seed=5, solvable=True)
    walls = np.random.default_rng(5).random(m.grid.shape) < 0.15
    walls[m.start] = walls[m.goal] = False
    costs = np.where(walls, np.inf, 1.0)
    for algorithm in BEST_FIRST + OWN_KERNELS:
        a = ast.search(m.grid, m.start, m.goal, algorithm, "movingai", costs=costs)
        b = ast.search(m.grid | walls, m.start, m.goal, algorithm, "movingai")
        assert (a.found, a.expanded, a.generated, a.pushes) == (b.found, b.expanded,
                                                                b.generated, b.pushes)
        np.testing.assert_array_equal(a.path, b.path)


@pytest.mark.parametrize("cost_rule", COST_RULES)
def test_inf_cells_of_a_costmap_are_the_grid_s_obstacles(cost_rule):
    """A non-uniform costmap: its inf cells block (moves and corners) exactly as the
    same cells made obstacles in the grid do."""
    grid, costs, start, goal = costmap(18, 18, 0.15, 0.15, 9, "whole")
    conv = ast.MOVINGAI.replace(corner_cutting="if_one_free", cost_rule=cost_rule)
    walls = ~np.isfinite(costs)
    for algorithm in BEST_FIRST:
        a = ast.search(grid, start, goal, algorithm, conv, costs=costs)
        b = ast.search(grid | walls, start, goal, algorithm, conv,
                       costs=np.where(walls, 1.0, costs))
        assert (a.found, a.cost, a.expanded, a.generated, a.pushes) == (
            b.found, b.cost, b.expanded, b.generated, b.pushes)


def test_costs_none_and_the_cost_rule_change_nothing_without_costs():
    m = ast.random_grid((30, 30), 0.25, seed=2, solvable=True)
    for algorithm in BEST_FIRST:
        a = ast.search(m.grid, m.start, m.goal, algorithm, "thesis")
        b = ast.search(m.grid, m.start, m.goal, algorithm, ast.THESIS.replace(cost_rule="mean"),
                       costs=None)
        assert (a.cost, a.expanded, a.generated, a.pushes) == (b.cost, b.expanded,
                                                               b.generated, b.pushes)
    assert ast.THESIS.codes() == ast.THESIS.replace(cost_rule="mean").codes()
    assert ast.THESIS.cost_rule == "entered" == ast.MOVINGAI.cost_rule


def test_costs_of_other_layouts_and_dtypes_give_the_same_search():
    grid, costs, start, goal = costmap(12, 15, 0.2, 0.05, 7, "whole")
    want = ast.search(grid, start, goal, "astar", "movingai", costs=costs)
    read_only = costs.copy()
    read_only.setflags(write=False)
    strided = np.repeat(costs, 2, axis=1)[:, ::2]  # not contiguous
    for other in (costs.astype(np.float32), np.asfortranarray(costs), read_only,
                  costs.tolist(), strided):
        res = ast.search(grid, start, goal, "astar", "movingai", costs=other)
        assert (res.cost, res.expanded) == (want.cost, want.expanded)
    whole = np.where(np.isfinite(costs), costs, 0).astype(np.int64)  # ints; 0s on obstacles
    res = ast.search(grid | ~np.isfinite(costs), start, goal, "astar", "movingai", costs=whole)
    assert (res.cost, res.expanded) == (want.cost, want.expanded)


# --- search_many ---------------------------------------------------------------------


def test_search_many_agrees_with_search():
    rng = np.random.default_rng(4)
    grids, cost_list, starts, goals, grid_index = [], [], [], [], []
    for i in range(5):
        grid, costs, _, _ = costmap(10 + i, 14, 0.2, 0.05, 100 + i, "real")
        if i == 3:
            costs = None
        elif i == 4:
            costs = np.full(grid.shape, 2.5)
        grids.append(grid)
        cost_list.append(costs)
    blocked = [g if c is None else blocked_of(g, c) for g, c in zip(grids, cost_list)]
    for _ in range(30):
        i = int(rng.integers(len(grids)))
        free = np.argwhere(~blocked[i])
        starts.append(tuple(free[rng.integers(len(free))]))
        goals.append(tuple(free[rng.integers(len(free))]))
        grid_index.append(i)
    for algorithm, conv in (("astar", ast.MOVINGAI), ("modified_astar", ast.THESIS),
                            ("dijkstra", ast.MOVINGAI.replace(cost_rule="mean")),
                            ("bfs", ast.MOVINGAI)):
        out = ast.search_many(grids, starts, goals, algorithm, conv, grid_index=grid_index,
                              costs=cost_list, paths=True)
        for q in range(len(starts)):
            g, c = grids[grid_index[q]], cost_list[grid_index[q]]
            ref = ast.search(g, starts[q], goals[q], algorithm, conv, costs=c)
            assert out.found[q] == ref.found
            got = (out.expanded[q], out.generated[q], out.pushes[q], out.reopened[q])
            assert got == (ref.expanded, ref.generated, ref.pushes, ref.reopened)
            if ref.found:
                assert out.cost[q] == ref.cost and out.moves[q] == ref.moves
                np.testing.assert_array_equal(out.paths[q], ref.path)


def test_search_many_on_one_grid_with_one_costmap():
    grid, costs, start, goal = costmap(16, 16, 0.15, 0.05, 21, "real")
    free = np.argwhere(~blocked_of(grid, costs))
    rng = np.random.default_rng(0)
    starts = [tuple(free[i]) for i in rng.integers(len(free), size=12)]
    goals = [tuple(free[i]) for i in rng.integers(len(free), size=12)]
    out = ast.search_many(grid, starts, goals, "astar", "movingai", costs=costs)
    for q in range(12):
        ref = ast.search(grid, starts[q], goals[q], "astar", "movingai", costs=costs)
        assert out.cost[q] == ref.cost or (np.isnan(out.cost[q]) and not ref.found)
        assert out.expanded[q] == ref.expanded


def test_time_query_takes_costs():
    grid, costs, start, goal = costmap(20, 20, 0.1, 0.0, 8, "real")
    assert ast.time_query(grid, start, goal, "astar", "movingai", costs=costs, repeats=2) > 0


# --- bad input -----------------------------------------------------------------------


def _bad_costs():
    ok = np.ones((4, 5))
    nan = ok.copy()
    nan[1, 2] = np.nan
    zero = ok.copy()
    zero[2, 1] = 0.0
    negative = ok.copy()
    negative[3, 4] = -2.0
    minus_inf = ok.copy()
    minus_inf[0, 3] = -np.inf
    return [
        (np.ones((5, 4)), r"costs has shape \(5, 4\) but the grid has shape \(4, 5\); "
                          "pass one cost per cell"),
        (np.ones(20), r"costs has shape \(20,\)"),
        (nan, r"costs has 1 NaN cell\(s\), the first at \(1, 2\); give every cell a number"),
        (zero, r"costs\[2, 1\] = 0.0 on a free cell .*give free cells positive costs, and "
               "block a cell with inf"),
        (negative, r"costs\[3, 4\] = -2.0 on a free cell"),
        (minus_inf, r"costs\[0, 3\] = -inf on a free cell"),
        (np.full((4, 5), "a"), r"costs dtype <U1 is not numeric; pass a float array"),
        (np.ones((4, 5), complex), r"costs dtype complex128 is not numeric"),
        (np.ones((4, 5), object), r"costs dtype object is not numeric"),
        (np.ones((4, 5), bool), r"costs is a bool array; .*not an obstacle mask"),
        ([[1.0, 2.0], [1.0]], r"costs is not convertible to an array|costs dtype object"),
        (np.full((4, 5), 1e307), r"costs up to 1e\+307 would overflow .*scale the costs down"),
    ]


@pytest.mark.parametrize("costs, match", _bad_costs())
@pytest.mark.parametrize("algorithm", ["astar", "jps"])
def test_bad_costs_raise_cost_error_saying_what_to_do(costs, match, algorithm):
    grid = np.zeros((4, 5), bool)
    with pytest.raises(ast.CostError, match=match):
        ast.search(grid, (0, 0), (3, 0), algorithm, "movingai", costs=costs)
    with pytest.raises(ast.CostError, match=match):
        ast.search_many(grid, [(0, 0)], [(3, 0)], "astar", "movingai", costs=costs)


def test_cost_error_is_an_astar_study_error():
    assert issubclass(ast.CostError, ast.AstarStudyError)
    assert issubclass(ast.CostError, ValueError)


def test_endpoints_on_inf_cells_are_refused():
    grid = np.zeros((4, 4), bool)
    costs = np.ones((4, 4))
    costs[0, 0] = costs[3, 3] = np.inf
    with pytest.raises(ast.EndpointError, match=r"start \(0, 0\) costs inf in costs"):
        ast.search(grid, (0, 0), (2, 2), "astar", costs=costs)
    with pytest.raises(ast.EndpointError, match=r"goal \(3, 3\) costs inf in costs"):
        ast.search(grid, (1, 1), (3, 3), "astar", costs=costs)
    with pytest.raises(ast.EndpointError, match=r"goals\[0\] = \(3, 3\) is an obstacle"):
        ast.search_many(grid, [(1, 1)], [(3, 3)], costs=costs)


def test_search_many_costs_must_match_a_list_of_grids():
    grid = np.zeros((4, 4), bool)
    with pytest.raises(ast.CostError, match=r"costs must be a list of one costmap \(or None\) "
                                            r"per grid, 2 in all.*got list of 1"):
        ast.search_many([grid, grid], [(0, 0)] * 2, [(3, 3)] * 2, costs=[np.ones((4, 4))])
    with pytest.raises(ast.CostError, match="got ndarray"):
        ast.search_many([grid, grid], [(0, 0)] * 2, [(3, 3)] * 2, costs=np.ones((4, 4)))


def test_unknown_cost_rule():
    with pytest.raises(ast.ConventionError, match=r"unknown cost_rule 'sum'; choose one of "
                                                  r"\['entered', 'mean'\]"):
        ast.MOVINGAI.replace(cost_rule="sum")


@settings(max_examples=150)
@given(st.integers(0, 2**32 - 1),
       st.lists(st.sampled_from([0.0, -1.0, np.nan, np.inf, -np.inf, 1e-300, 1e300, 2.0]),
                min_size=1, max_size=4),
       st.sampled_from(BEST_FIRST + OWN_KERNELS))
def test_any_costmap_gives_a_valid_result_or_a_clear_error(seed, specials, algorithm):
    """Costmaps with special values sprinkled in: a search either returns a legal path
    with its cost, or raises CostError / EndpointError; never anything else."""
    rng = np.random.default_rng(seed)
    grid = rng.random((6, 7)) < 0.2
    costs = rng.uniform(0.5, 3.0, (6, 7))
    for value in specials:
        costs[int(rng.integers(6)), int(rng.integers(7))] = value
    start, goal = (0, 0), (5, 6)
    grid[start] = grid[goal] = False
    try:
        res = ast.search(grid, start, goal, algorithm, "movingai", costs=costs)
    except (ast.CostError, ast.EndpointError):
        return
    if res.found and algorithm not in ("theta_star", "lazy_theta_star"):
        check_path(res, grid, costs, start, goal, ast.MOVINGAI)


_PLAIN_PYTHON_COSTED = """
import json
import numpy as np
import astar_study as ast
rng = np.random.default_rng(6)
grid = rng.random((9, 11)) < 0.2
costs = rng.uniform(0.5, 4.0, grid.shape)
costs[rng.random(grid.shape) < 0.1] = np.inf
grid[0, 0] = grid[8, 10] = False
costs[0, 0] = costs[8, 10] = 1.0
mean = ast.MOVINGAI.replace(cost_rule="mean")
out = [[r.expanded, r.cost] for r in (
    ast.search(grid, (0, 0), (8, 10), a, c, costs=costs)
    for a in ("astar", "modified_astar", "bfs") for c in (ast.MOVINGAI, mean))]
many = ast.search_many([grid, grid], [(0, 0)] * 2, [(8, 10)] * 2, "astar", "movingai",
                       costs=[costs, None])
print(json.dumps([out, many.expanded.tolist(), many.cost.tolist()]))
"""


def test_costed_kernels_run_as_plain_python():
    """Under NUMBA_DISABLE_JIT=1 the costmap's helpers (the overloads that compile away
    without costs) run as Python, with the jitted results."""
    import json
    import os
    import subprocess
    import sys

    runs = []
    for disable in ("1", "0"):
        env = dict(os.environ, NUMBA_DISABLE_JIT=disable)
        proc = subprocess.run([sys.executable, "-c", _PLAIN_PYTHON_COSTED], env=env,
                              capture_output=True, text=True, timeout=600)
        assert proc.returncode == 0, proc.stderr[-2000:]
        runs.append(json.loads(proc.stdout.strip().splitlines()[-1]))
    assert runs[0] == runs[1]


def test_searches_without_costs_compile_only_the_specialisation_without_them():
    """costs=None passes None in the query (a type of its own), so that the kernels
    compiled for it hold no costmap code; a process that never passes costs compiles
    no other specialisation (search and search_many alike)."""
    import subprocess
    import sys

    script = """
import numpy as np, astar_study as ast
from astar_study import kernels as K
g = np.zeros((6, 6), bool)
for a, c in (("astar", "movingai"), ("modified_astar", "thesis"), ("bfs", "thesis")):
    ast.search(g, (0, 0), (5, 5), a, c)
ast.search_many(g, [(0, 0)], [(5, 5)], "astar", "movingai")
print(sorted({str(sig[6]) for sig in K.best_first.signatures}))
"""
    out = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                         timeout=600)
    assert out.returncode == 0, out.stderr[-2000:]
    assert out.stdout.split("\n")[-2] == "['none']"
