"""Differential tests: the kernels against references written without them.

- Costs: under admissible, consistent settings with goal_test="expand", ``astar`` and
  ``dijkstra`` return the optimal cost of scipy's ``csgraph.dijkstra`` on a graph built in
  ``reference.grid_graph``; 2000 seeded instances plus Hypothesis (which shrinks).
- Moves: with goal_test="generate" and unit steps, ``dijkstra`` and ``bfs`` are optimal
  in moves; ``bfs`` is optimal in moves under any step cost.
- Bounds: weighted A* within ``weight`` times the optimum.
- Counts and traces: every algorithm and option equals ``reference.best_first_reference``,
  a plain-Python transcription of the documented semantics, event for event.
"""

from __future__ import annotations

import math
import zlib

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import astar_study as ast
from conftest import (
    ADMISSIBLE,
    CORE_ALGORITHMS,
    TIE_BREAKS,
    admissible_conventions,
    algorithm_options,
    conventions,
    grid_cases,
    make_grid,
)
from invariants import check_result
from reference import (
    CORNER_RULES,
    best_first_reference,
    distances,
    grid_graph,
    scipy_cost,
    shortest_cost,
)

ADMISSIBLE_SETTINGS = [
    (conn, step, h) for (conn, step), hs in sorted(ADMISSIBLE.items()) for h in hs
]


def close(a, b):
    return math.isclose(a, b, rel_tol=1e-9, abs_tol=1e-12)


# --- the two references agree with each other -----------------------------------------


@given(
    case=grid_cases(max_side=16),
    connectivity=st.sampled_from([4, 8]),
    step_cost=st.sampled_from(["unit", "octile"]),
    corner=st.sampled_from(CORNER_RULES),
)
def test_heapq_reference_equals_scipy_graph(case, connectivity, step_cost, corner):
    grid, start, _ = case
    rules = dict(connectivity=connectivity, step_cost=step_cost, corner=corner)
    mine = distances(grid, start, **rules)
    from scipy.sparse.csgraph import dijkstra

    cols = grid.shape[1]
    theirs = dijkstra(grid_graph(grid, **rules), indices=start[0] * cols + start[1])
    theirs = theirs.reshape(grid.shape)
    assert np.array_equal(np.isinf(mine), np.isinf(theirs))
    finite = np.isfinite(mine)
    assert np.allclose(mine[finite], theirs[finite], rtol=1e-12, atol=1e-12)


# Hand-checked costs of the references themselves (S start, G goal, # obstacle).
REFERENCE_CASES = [
    # rows, connectivity, step_cost, corner, expected cost
    (["S#", "#G"], 8, "unit", "allowed", 1.0),
    (["S#", "#G"], 8, "unit", "if_one_free", math.inf),
    (["S#", "#G"], 8, "unit", "never", math.inf),
    (["S#", ".G"], 8, "octile", "if_one_free", math.sqrt(2)),
    (["S#", ".G"], 8, "octile", "never", 2.0),
    (["S..", "...", "..G"], 8, "octile", "never", 2 * math.sqrt(2)),
    (["S..", "...", "..G"], 8, "unit", "never", 2.0),
    (["S..", "...", "..G"], 4, "octile", "allowed", 4.0),
    (["S.#", "#.#", "#.G"], 4, "unit", "never", 4.0),
    (["S"], 8, "unit", "never", 0.0),
]


def parse(rows):
    grid = np.array([[ch == "#" for ch in row] for row in rows], dtype=bool)

    def find(ch):
        return next((r, c) for r, row in enumerate(rows) for c, x in enumerate(row) if x == ch)

    start = find("S")
    goal = find("G") if any("G" in row for row in rows) else start
    return grid, start, goal


@pytest.mark.parametrize("rows, connectivity, step_cost, corner, want", REFERENCE_CASES)
def test_references_on_hand_cases(rows, connectivity, step_cost, corner, want):
    grid, start, goal = parse(rows)
    rules = dict(connectivity=connectivity, step_cost=step_cost, corner=corner)
    for got in (shortest_cost(grid, start, goal, **rules), scipy_cost(grid, start, goal, **rules)):
        assert (math.isinf(got) and math.isinf(want)) or close(got, want)


# --- optimal costs ----------------------------------------------------------------------


def check_optimal(grid, start, goal, conv, algorithms=("astar", "dijkstra")):
    """Optimal cost; and no cell reopened: every admissible setting here is consistent,
    and with costs kept exact (move counts) a closed cell's g is already optimal. The
    Euclidean heuristic is left out of that check: its f is a float sum of square roots."""
    opt = scipy_cost(grid, start, goal, conv)
    for algorithm in algorithms:
        res = ast.search(grid, start, goal, algorithm, conv)
        assert res.found == math.isfinite(opt), (algorithm, conv, start, goal)
        if res.found:
            assert close(res.cost, opt), (algorithm, conv, start, goal, res.cost, opt)
        if conv.heuristic != "euclidean":
            assert res.reopened == 0, (algorithm, conv, start, goal, res.reopened)
    return opt


def seeded_instance(seed, max_side=64, max_density=0.6):
    rng = np.random.default_rng(seed)
    rows, cols = (int(v) for v in rng.integers(1, max_side + 1, 2))
    density = float(rng.uniform(0.0, max_density))
    return make_grid(rows, cols, density, rng), rng


def test_astar_and_dijkstra_optimal_on_2000_seeded_grids():
    """2000 instances: sizes 1x1 to 64x64, densities 0 to 0.6, every admissible setting,
    every corner rule and tie rule, 4- and 8-connected, reachable and not."""
    reachable = unreachable = 0
    for seed in range(2000):
        (grid, start, goal), rng = seeded_instance(seed)
        conn, step, h = ADMISSIBLE_SETTINGS[seed % len(ADMISSIBLE_SETTINGS)]
        conv = ast.Conventions(
            connectivity=conn,
            step_cost=step,
            heuristic=h,
            corner_cutting=CORNER_RULES[(seed // len(ADMISSIBLE_SETTINGS)) % 3],
            goal_test="expand",
            tie_break=TIE_BREAKS[int(rng.integers(len(TIE_BREAKS)))],
        )
        opt = check_optimal(grid, start, goal, conv)
        if math.isfinite(opt):
            reachable += 1
        else:
            unreachable += 1
    assert reachable > 1000 and unreachable > 100  # both kinds really exercised


@given(case=grid_cases(max_side=64), conv=admissible_conventions())
def test_astar_and_dijkstra_optimal_hypothesis(case, conv):
    grid, start, goal = case
    opt = check_optimal(grid, start, goal, conv)
    if grid.size <= 256:  # the slow reference too, on small grids
        ref = shortest_cost(grid, start, goal, conv)
        assert (math.isinf(opt) and math.isinf(ref)) or close(opt, ref)


@given(case=grid_cases(max_side=48), conv=admissible_conventions())
def test_reversed_endpoints_same_optimal_cost(case, conv):
    """Moves are symmetric under every corner rule: s -> t costs what t -> s costs."""
    grid, start, goal = case
    there = ast.search(grid, start, goal, "astar", conv)
    back = ast.search(grid, goal, start, "astar", conv)
    assert there.found == back.found
    if there.found:
        assert close(there.cost, back.cost)


@pytest.mark.parametrize("corner", CORNER_RULES)
def test_optimal_on_obstacle_free_grids(corner):
    """On an empty grid the optimum is the matching heuristic itself: octile, Chebyshev or
    Manhattan distance between the corners."""
    for rows, cols in [(1, 1), (1, 64), (64, 1), (17, 40), (64, 64)]:
        grid = np.zeros((rows, cols), dtype=bool)
        s, t = (0, 0), (rows - 1, cols - 1)
        dr, dc = rows - 1, cols - 1
        cases = [
            (8, "octile", "octile", max(dr, dc) - min(dr, dc) + math.sqrt(2) * min(dr, dc)),
            (8, "unit", "chebyshev", max(dr, dc)),
            (4, "unit", "manhattan", dr + dc),
        ]
        for conn, step, h, want in cases:
            conv = ast.Conventions(conn, step, h, corner, "expand", "larger_g")
            res = ast.search(grid, s, t, "astar", conv)
            assert close(res.cost, want)
            assert res.expanded >= res.moves + (s != t)  # the goal is popped, too


# --- optimal in moves -------------------------------------------------------------------


def moves_optimum(grid, start, goal, conv):
    return scipy_cost(grid, start, goal, conv.replace(step_cost="unit"))


def test_dijkstra_and_bfs_optimal_in_moves_on_goal_generation_seeded():
    """goal_test="generate" (the thesis) with unit steps: the first time the goal is
    generated its parent has the smallest g of any neighbour, so the move count is
    optimal; bfs is optimal in moves under octile step costs too."""
    for seed in range(600):
        (grid, start, goal), rng = seeded_instance(10_000 + seed, max_side=48)
        conv = ast.Conventions(
            connectivity=int(rng.choice([4, 8])),
            step_cost=str(rng.choice(["unit", "octile"])),
            heuristic=str(rng.choice(["manhattan", "octile", "zero"])),
            corner_cutting=CORNER_RULES[seed % 3],
            goal_test=str(rng.choice(["generate", "expand"])),
            tie_break=TIE_BREAKS[seed % 4],
        )
        best = moves_optimum(grid, start, goal, conv)
        algorithms = ["bfs"] + (["dijkstra"] if conv.step_cost == "unit" else [])
        for algorithm in algorithms:
            res = ast.search(grid, start, goal, algorithm, conv)
            assert res.found == math.isfinite(best)
            if res.found:
                assert res.moves == best, (seed, algorithm, conv)
                if conv.step_cost == "unit":
                    assert res.cost == best


@given(
    case=grid_cases(max_side=40),
    conv=conventions(step_cost="unit", goal_test="generate"),
    algorithm=st.sampled_from(["dijkstra", "bfs"]),
)
def test_dijkstra_and_bfs_optimal_in_moves_hypothesis(case, conv, algorithm):
    grid, start, goal = case
    best = moves_optimum(grid, start, goal, conv)
    res = ast.search(grid, start, goal, algorithm, conv)
    assert res.found == math.isfinite(best)
    if res.found:
        assert res.moves == best and res.cost == best


# --- bounds and special cases of the family ---------------------------------------------


@given(
    case=grid_cases(max_side=40),
    conv=admissible_conventions(),
    weight=st.sampled_from([1.0, 1.25, 1.5, 2.0, 4.0]),
)
def test_weighted_astar_within_weight_of_optimum(case, conv, weight):
    grid, start, goal = case
    opt = scipy_cost(grid, start, goal, conv)
    res = ast.search(grid, start, goal, "weighted_astar", conv, weight=weight)
    assert res.found == math.isfinite(opt)
    if res.found:
        assert res.cost <= weight * opt * (1 + 1e-9) + 1e-12


@given(case=grid_cases(max_side=32), conv=conventions(goal_test="expand"))
def test_zero_weight_thesis_variants_are_dijkstra(case, conv):
    """With w = 0 (and no penalty) f = g: improved and modified A* become Dijkstra."""
    grid, start, goal = case
    opt = scipy_cost(grid, start, goal, conv)
    for algorithm, kw in (("improved_astar", {}), ("modified_astar", {"penalty_scale": 0.0})):
        res = ast.search(grid, start, goal, algorithm, conv, weight=0.0, **kw)
        assert res.found == math.isfinite(opt)
        if res.found:
            assert close(res.cost, opt)


@given(case=grid_cases(max_side=32), conv=conventions())
def test_special_cases_coincide_exactly(case, conv):
    """weighted_astar(w=1) is astar; modified_astar with penalty_scale=0 is improved_astar;
    improved_astar with parent_weight=0 is weighted_astar; dijkstra is astar with the zero
    heuristic: same path and counts, bit for bit."""
    grid, start, goal = case
    pairs = [
        (("astar", {}), ("weighted_astar", {"weight": 1.0}), conv),
        (("weighted_astar", {"weight": 1.5}),
         ("improved_astar", {"weight": 1.5, "parent_weight": 0.0}), conv),
        (("improved_astar", {}), ("modified_astar", {"penalty_scale": 0.0}), conv),
        (("dijkstra", {}), ("astar", {}), conv.replace(heuristic="zero")),
    ]
    for (a, kwa), (b, kwb), c in pairs:
        ra = ast.search(grid, start, goal, a, c, **kwa)
        rb = ast.search(grid, start, goal, b, c, **kwb)
        assert np.array_equal(ra.path, rb.path), (a, b)
        assert (ra.expanded, ra.generated, ra.pushes, ra.reopened) == (
            rb.expanded,
            rb.generated,
            rb.pushes,
            rb.reopened,
        ), (a, b)


# --- exact counts and traces against the transcription ----------------------------------


def kernel_events(trace):
    out = []
    for r in trace.itertuples(index=False):
        parent = None if r.parent_row < 0 else (int(r.parent_row), int(r.parent_col))
        out.append((r.event, (int(r.row), int(r.col)), parent, r.g, r.h, r.h_parent, r.V, r.f))
    return out


def compare_with_reference(grid, start, goal, conv, algorithm, kw, events=True):
    ref = best_first_reference(grid, start, goal, conv, algorithm, **kw)
    if ref["status"] == "cycle":
        with pytest.raises(ast.SearchError, match="cycle"):
            ast.search(grid, start, goal, algorithm, conv, **kw)
        return ref
    res = ast.search(grid, start, goal, algorithm, conv, trace=events, **kw)
    assert res.found == (ref["status"] == "found")
    assert [tuple(map(int, p)) for p in res.path] == ref["path"]
    got = (res.expanded, res.generated, res.pushes, res.reopened)
    want = (ref["expanded"], ref["generated"], ref["pushes"], ref["reopened"])
    assert got == want, f"(expanded, generated, pushes, reopened) {got} != reference {want}"
    if events:
        mine, theirs = kernel_events(res.trace), ref["events"]
        for i, (a, b) in enumerate(zip(mine, theirs)):
            assert a == b, f"event {i}: kernel {a} != reference {b}"
        assert len(mine) == len(theirs)
    return ref


def compare_rule_with_reference(rule, goal_test, tie, algorithms, per_corner, queue):
    """Seeded random instances (up to 30 x 30, up to 45 % obstacles) under one
    (connectivity, step_cost, heuristic) rule, each corner rule, ``goal_test`` and
    ``tie``: A* runs on ``queue`` (cases.queue_of), and each of ``algorithms`` equals the
    reference, reopening on every other instance and event for event on every third."""
    from cases import queue_of, random_instance

    connectivity, step_cost, heuristic = rule
    rng = np.random.default_rng(zlib.crc32(repr((rule, goal_test, tie)).encode()))
    for corner in ("allowed", "if_one_free", "never"):
        conv = ast.Conventions(connectivity, step_cost, heuristic, corner, goal_test, tie)
        assert queue_of("astar", conv) == queue
        for i in range(per_corner):
            grid, start, goal = random_instance(rng, 30, 0.45)
            for algorithm in algorithms:
                compare_with_reference(grid, start, goal, conv, algorithm,
                                       {"reopen": bool(i % 2)}, events=i % 3 == 0)


@pytest.mark.parametrize("algorithm", CORE_ALGORITHMS)
@settings(max_examples=60)
@given(data=st.data(), case=grid_cases(max_side=14), conv=conventions())
def test_counts_and_trace_equal_reference(algorithm, data, case, conv):
    grid, start, goal = case
    kw = data.draw(algorithm_options(algorithm), label="options")
    compare_with_reference(grid, start, goal, conv, algorithm, kw)


def test_counts_equal_reference_seeded():
    """500 more instances, up to 40 x 40, every algorithm, options drawn per seed."""
    for seed in range(500):
        (grid, start, goal), rng = seeded_instance(50_000 + seed, max_side=40)
        conv = ast.Conventions(
            connectivity=int(rng.choice([4, 8])),
            step_cost=str(rng.choice(["unit", "octile"])),
            heuristic=str(rng.choice(["manhattan", "euclidean", "octile", "chebyshev", "zero"])),
            corner_cutting=CORNER_RULES[int(rng.integers(3))],
            goal_test=str(rng.choice(["generate", "expand"])),
            tie_break=TIE_BREAKS[int(rng.integers(4))],
        )
        algorithm = CORE_ALGORITHMS[seed % len(CORE_ALGORITHMS)]
        kw = {"compare": str(rng.choice(["g", "f"])), "reopen": bool(rng.integers(2))}
        if algorithm in ("weighted_astar", "improved_astar", "modified_astar"):
            kw["weight"] = float(rng.choice([0.0, 0.5, 1.0, 2.0]))
        if algorithm == "modified_astar":
            kw["optimal_child"] = str(rng.choice(["min_h", "min_f", "min_h_any"]))
            kw["penalty_on_update"] = bool(rng.integers(2))
            kw["penalty_scale"] = float(rng.choice([0.0, 0.5, 1.0]))
        compare_with_reference(grid, start, goal, conv, algorithm, kw, events=seed % 3 == 0)


def test_heap_and_trace_growth_equal_reference():
    """A search whose open list outgrows the kernel's initial heap (at least 1024 entries)
    and its initial trace: depth-first order (greedy, zero h, LIFO) on an open 90 x 90
    grid with the goal walled off; 8096 cells, 2221 of them open at once."""
    grid = np.zeros((90, 90), dtype=bool)
    grid[88, 88] = grid[88, 89] = grid[89, 88] = True
    conv = ast.Conventions(heuristic="zero", goal_test="expand", tie_break="lifo")
    kw = {"reopen": False}
    ref = compare_with_reference(grid, (0, 0), (89, 89), conv, "greedy", kw)
    assert ref["generated"] == 90 * 90 - 4
    opened = np.cumsum([e[0] == "push" for e in ref["events"]])
    closed = np.cumsum([e[0] == "pop" for e in ref["events"]])
    assert (opened - closed).max() > 2048  # the heap had to grow at least once
    # and the open variant: the goal reachable, found at the end of a long search
    grid[88, 88] = False
    compare_with_reference(grid, (0, 0), (89, 89), conv, "greedy", kw)


@pytest.mark.parametrize("algorithm", CORE_ALGORITHMS)
def test_large_grid_invariants(algorithm):
    """One 300 x 300 instance per algorithm (grown heap, long paths)."""
    grid, start, goal = make_grid(300, 300, 0.3, 7, (0, 0), (299, 299))
    conv = ast.THESIS if algorithm in ("improved_astar", "modified_astar") else ast.MOVINGAI
    res = ast.search(grid, start, goal, algorithm, conv)
    opt = scipy_cost(grid, start, goal, conv)
    check_result(res, grid, start, goal, conv, optimum=opt)
    if algorithm in ("astar", "dijkstra"):
        assert close(res.cost, opt)
