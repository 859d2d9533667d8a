"""D* Lite and LPA* (astar_study/replanning.py), and the keyed heap they use.

References: after every update, the planner's cost must equal a fresh Dijkstra on the
known map from the robot's cell (the package's ``search(..., "dijkstra")``, and on a few
sequences the heapq Dijkstra and scipy's csgraph Dijkstra of tests/reference.py, which
share no code with the package); every path must be legal on the known map and cost what
is reported. The expansion properties are exact consequences of the algorithms' key
order, checked against reference distances.
"""

from __future__ import annotations

import math
import zlib

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from numba import njit

import astar_study as ast
from astar_study.kernels import keyed
from astar_study.replanning import CONSISTENT
from reference import distances, legal_move, move_cost, scipy_cost

CORNERS = ("allowed", "if_one_free", "never")


def all_rules():
    """Every consistent (connectivity, step cost, heuristic) with every corner rule."""
    out = []
    for (conn, step), hs in sorted(CONSISTENT.items()):
        for h in hs:
            for corner in CORNERS:
                out.append(ast.Conventions(connectivity=conn, step_cost=step, heuristic=h,
                                           corner_cutting=corner))
    return out


RULES = all_rules()


def rule_id(conv):
    return f"{conv.connectivity}-{conv.step_cost}-{conv.heuristic}-{conv.corner_cutting}"


# --- checks ------------------------------------------------------------------------------


def fresh_cost(grid, start, goal, conv, costs=None):
    """The optimal cost on the known map by the package's Dijkstra (inf if none)."""
    if grid[goal]:
        return math.inf
    # (goal on expansion: Dijkstra stopping on generation is not optimal)
    res = ast.search(grid, start, goal, "dijkstra", conv.replace(goal_test="expand"),
                     costs=costs)
    return res.cost if res.found else math.inf


def check_path(res, grid, start, goal, conv, costs=None):
    """The path is legal on the known map, from start to goal, and costs res.cost."""
    path = [tuple(map(int, p)) for p in res.path]
    assert path[0] == tuple(start) and path[-1] == tuple(goal)
    total = 0.0
    cells = grid.tolist()
    for (r, c), (nr, nc) in zip(path, path[1:]):
        dr, dc = nr - r, nc - c
        assert max(abs(dr), abs(dc)) == 1, (path, r, c)
        if conv.connectivity == 4:
            assert dr == 0 or dc == 0
        assert legal_move(cells, r, c, dr, dc, conv.corner_cutting), ((r, c), (nr, nc))
        step = move_cost(dr, dc, conv.step_cost)
        if costs is not None:
            cell = costs[nr, nc] if conv.cost_rule == "entered" else \
                0.5 * (costs[r, c] + costs[nr, nc])
            step *= cell
        total += step
    assert not grid[path[0]]
    assert math.isclose(total, res.cost, rel_tol=1e-9, abs_tol=1e-9)
    assert res.moves == len(path) - 1


def check_plan(planner, res, conv, costs=None):
    grid = planner.grid
    want = fresh_cost(grid, planner.start, planner.goal, conv, costs)
    if math.isinf(want):
        assert not res.found and res.path.shape == (0, 2) and math.isnan(res.cost)
    else:
        assert res.found
        assert math.isclose(res.cost, want, rel_tol=1e-9, abs_tol=1e-9), (res.cost, want)
        check_path(res, grid, planner.start, planner.goal, conv, costs)
    return want


def random_sequence(rng, conv, size, density, steps, planner_cls=ast.DStarLite,
                    moves=True, reference=False):
    """One random update sequence; returns the number of plans checked."""
    rows, cols = size
    grid = rng.random((rows, cols)) < density
    free = np.argwhere(~grid)
    if len(free) < 2:
        return 0
    i, j = rng.choice(len(free), 2, replace=False)
    start, goal = tuple(map(int, free[i])), tuple(map(int, free[j]))
    planner = planner_cls(grid, start, goal, conv)
    checked = 0
    for _ in range(steps):
        res = planner.plan()
        want = check_plan(planner, res, conv)
        if reference:  # the independent references on the known map
            known = planner.grid
            ref = math.inf if known[planner.goal] else scipy_cost(
                known, planner.start, planner.goal, conv)
            assert (math.isinf(ref) and math.isinf(want)) or math.isclose(ref, want)
            d = distances(known, planner.start, conv)[planner.goal]
            d = math.inf if known[planner.goal] else d
            assert (math.isinf(d) and math.isinf(want)) or math.isclose(d, want)
        checked += 1
        if moves and res.found and len(res.path) > 1 and rng.random() < 0.5:
            planner.move_to(tuple(map(int, res.path[1])))
        # a few cells flip; sometimes the goal itself is blocked or freed
        k = int(rng.integers(1, 4))
        cells = rng.integers(0, [rows, cols], size=(k, 2))
        if rng.random() < 0.15:
            cells[0] = planner.goal
        cells = [tuple(map(int, c)) for c in cells if tuple(map(int, c)) != planner.start]
        if not cells:
            continue
        if rng.random() < 0.5:
            blocked = rng.random(len(cells)) < 0.6
        else:
            blocked = bool(rng.random() < 0.6)
        planner.update(cells, blocked)
    return checked


# --- the keyed heap -----------------------------------------------------------------------


@njit
def _heap_op(heap, op, cell, k1, k2):
    """One operation of the keyed heap on its arrays (the heap's functions take
    pointers, which only jitted code makes): push, update, remove, pop (the popped
    cell) or clear."""
    kh = keyed.keyed_pointers(heap)
    if op == 0:
        keyed.keyed_push(kh, cell, k1, k2)
    elif op == 1:
        keyed.keyed_update(kh, cell, k1, k2)
    elif op == 2:
        keyed.keyed_remove(kh, cell)
    elif op == 3:
        return keyed.keyed_pop(kh)
    else:
        keyed.keyed_clear(kh)
    return -1


@settings(max_examples=60)
@given(st.lists(st.tuples(st.sampled_from("pucr"), st.integers(0, 15),
                          st.integers(0, 4), st.integers(0, 3)), max_size=80))
def test_keyed_heap_matches_a_sorted_reference(ops):
    n = 16
    heap = keyed.keyed_heap(n)
    keys, pos, size_of = heap
    cells = keys.view(np.int64)
    w = keyed.KEY_WORDS
    ref = {}  # cell -> (k1, k2)
    for op, cell, a, b in ops:
        k1, k2 = float(a), float(b)
        if op == "p" and cell not in ref:
            _heap_op(heap, 0, cell, k1, k2)
            ref[cell] = (k1, k2)
        elif op == "u" and cell in ref:
            _heap_op(heap, 1, cell, k1, k2)
            ref[cell] = (k1, k2)
        elif op == "r" and cell in ref:
            _heap_op(heap, 2, cell, k1, k2)
            del ref[cell]
        elif op == "c" and ref:  # pop
            want = min(ref, key=lambda c: (*ref[c], c))
            assert _heap_op(heap, 3, 0, 0.0, 0.0) == want
            del ref[want]
        size = int(size_of[0])
        assert size == len(ref)
        for c in range(n):  # positions (from 1) index the entries, -1 outside the heap
            p = int(pos[c])
            assert (p >= 1) == (c in ref) and p >= -1 and p != 0
            if p >= 1:
                assert cells[w * p + 2] == c and (keys[w * p], keys[w * p + 1]) == ref[c]
        for i in range(2, size + 1):  # heap order
            up = (i + 2) // 4  # (keyed.keyed_parent: a 4-ary heap)
            assert ((keys[w * up], keys[w * up + 1], cells[w * up + 2])
                    <= (keys[w * i], keys[w * i + 1], cells[w * i + 2]))
    _heap_op(heap, 4, 0, 0.0, 0.0)
    assert size_of[0] == 0 and np.all(pos == -1)


# --- costs equal a fresh Dijkstra after every update ---------------------------------------


@pytest.mark.parametrize("conv", RULES, ids=rule_id)
def test_dstar_lite_matches_dijkstra_over_random_updates(conv):
    rng = np.random.default_rng(zlib.crc32(rule_id(conv).encode()))
    checked = 0
    for _ in range(20):
        size = (int(rng.integers(3, 14)), int(rng.integers(3, 14)))
        checked += random_sequence(rng, conv, size, float(rng.uniform(0.0, 0.45)), 12)
    assert checked > 100


@pytest.mark.parametrize("conv", RULES[::3], ids=rule_id)
def test_lpa_star_matches_dijkstra_over_random_updates(conv):
    rng = np.random.default_rng(7 + zlib.crc32(rule_id(conv).encode()))
    checked = 0
    for _ in range(20):
        size = (int(rng.integers(3, 14)), int(rng.integers(3, 14)))
        checked += random_sequence(rng, conv, size, float(rng.uniform(0.0, 0.45)), 12,
                                   planner_cls=ast.LPAStar, moves=False)
    assert checked > 100


@pytest.mark.parametrize("conv", [ast.MOVINGAI, RULES[0], RULES[-1]], ids=rule_id)
def test_against_the_independent_references(conv):
    rng = np.random.default_rng(23)
    for _ in range(6):
        random_sequence(rng, conv, (9, 11), 0.3, 8, reference=True)


@st.composite
def update_sequences(draw):
    rows = draw(st.integers(2, 9))
    cols = draw(st.integers(2, 9))
    grid = np.array(draw(st.lists(st.booleans(), min_size=rows * cols,
                                  max_size=rows * cols)), bool).reshape(rows, cols)
    cell = st.tuples(st.integers(0, rows - 1), st.integers(0, cols - 1))
    start = draw(cell)
    goal = draw(cell)
    grid[start] = grid[goal] = False
    steps = draw(st.lists(st.tuples(st.lists(cell, min_size=1, max_size=4), st.booleans(),
                                    st.booleans()), max_size=10))
    conv = draw(st.sampled_from(RULES))
    return grid, start, goal, steps, conv


@given(update_sequences())
def test_hypothesis_update_sequences(case):
    grid, start, goal, steps, conv = case
    planner = ast.DStarLite(grid, start, goal, conv)
    lpa = ast.LPAStar(grid, start, goal, conv)
    check_plan(planner, planner.plan(), conv)
    for cells, value, move in steps:
        res = planner.plan()
        if move and res.found and len(res.path) > 1:
            planner.move_to(tuple(map(int, res.path[1])))
        cells = [c for c in cells if c != planner.start]
        if cells:
            planner.update(cells, value)
        check_plan(planner, planner.plan(), conv)
        lcells = [c for c in cells if c != lpa.start]
        if lcells:
            lpa.update(lcells, value)
        check_plan(lpa, lpa.plan(), conv)


def test_goal_blocked_then_freed():
    grid = np.zeros((6, 6), bool)
    planner = ast.DStarLite(grid, (0, 0), (5, 5), "movingai")
    first = planner.plan()
    planner.update([(5, 5)], True)
    assert not planner.plan().found
    planner.move_to((1, 1))
    planner.update([(5, 5)], False)
    res = planner.plan()
    assert res.found and math.isclose(res.cost, first.cost - math.sqrt(2))
    # walled off, then reopened
    planner.update([(4, c) for c in range(6)], True)
    assert not planner.plan().found
    planner.update([(4, 3)], False)
    check_plan(planner, planner.plan(), ast.MOVINGAI)


@pytest.mark.parametrize("kind", ["uniform", "integer", "real"])
def test_costmaps_match_dijkstra_on_the_costmap(kind):
    """Float keys on a costmap: uniform and integer costs make many exact ties (the
    widened stop test's case, kernels/dstar.py), real ones almost none."""
    rng = np.random.default_rng(5)
    for rule in ("entered", "mean"):
        for cls in (ast.DStarLite, ast.LPAStar):
            conv = ast.MOVINGAI.replace(cost_rule=rule)
            for _ in range(15):
                grid = rng.random((9, 9)) < 0.2
                if kind == "uniform":
                    costs = np.full((9, 9), 2.0)
                elif kind == "integer":
                    costs = rng.integers(1, 4, (9, 9)).astype(float)
                else:
                    costs = rng.uniform(1.0, 5.0, (9, 9))
                costs[0, 0] = 1.0  # the floor: updates draw costs from 1 up
                grid[0, 0] = grid[8, 8] = False
                planner = cls(grid, (0, 0), (8, 8), conv, costs=costs.copy())
                for _ in range(8):
                    res = planner.plan()
                    known = planner.costs
                    check_plan(planner, res, conv, known)
                    if cls is ast.DStarLite and res.found and len(res.path) > 1:
                        planner.move_to(tuple(map(int, res.path[1])))
                    cells = rng.integers(0, 9, (3, 2))
                    cells = [tuple(map(int, c)) for c in cells
                             if tuple(map(int, c)) != planner.start]
                    if not cells:
                        continue
                    values = (rng.integers(1, 4, len(cells)).astype(float)
                              if kind != "real" else rng.uniform(1.0, 8.0, len(cells)))
                    values[rng.random(len(cells)) < 0.3] = np.inf
                    planner.update(cells, costs=values)
                    if rng.random() < 0.3:
                        planner.update(cells[:1], False)


def test_a_freed_obstacle_costs_at_least_the_floor():
    """Costs on the grid's obstacles are not read until an update frees the cell; one
    below the smallest free cost would make the scaled heuristic overestimate, so the
    cell then costs that smallest cost."""
    grid = np.zeros((5, 5), bool)
    grid[2, :] = True
    costs = np.full((5, 5), 4.0)
    costs[2, 2] = 0.01  # on an obstacle: allowed (not read)
    costs[2, 0] = np.inf
    for cls in (ast.DStarLite, ast.LPAStar):
        planner = cls(grid, (0, 2), (4, 2), costs=costs)
        assert not planner.plan().found
        planner.update([(2, 2), (2, 0)], False)
        assert planner.costs[2, 2] == 4.0 and planner.costs[2, 0] == 4.0
        check_plan(planner, planner.plan(), ast.MOVINGAI, planner.costs)


# --- expansion properties -------------------------------------------------------------------


def h_of(conv, a, b):
    dr, dc = abs(a[0] - b[0]), abs(a[1] - b[1])
    return {"zero": 0.0, "manhattan": dr + dc, "chebyshev": max(dr, dc),
            "octile": max(dr, dc) + (math.sqrt(2) - 1) * min(dr, dc)}[conv.heuristic]


@pytest.mark.parametrize("conv", RULES[::2], ids=rule_id)
def test_first_plan_expands_between_the_a_star_bounds(conv):
    """A first plan is A* with the same consistent h: it must expand every cell with
    d(source, s) + h(s, target) < C* and none with more than C* (each at most once),
    where d are the reference distances; A* obeys the same bounds."""
    rng = np.random.default_rng(11)
    for _ in range(15):
        grid = rng.random((12, 12)) < 0.25
        free = np.argwhere(~grid)
        i, j = rng.choice(len(free), 2, replace=False)
        start, goal = tuple(map(int, free[i])), tuple(map(int, free[j]))
        for cls, source, target in ((ast.LPAStar, start, goal), (ast.DStarLite, goal, start)):
            d = distances(grid, source, conv)
            best = d[target]
            if math.isinf(best):
                continue
            f = np.array([[d[r, c] + h_of(conv, (r, c), target) for c in range(12)]
                          for r in range(12)])
            lo = int((f < best - 1e-9).sum())
            hi = int((f <= best + 1e-9).sum())
            res = cls(grid, start, goal, conv).plan()
            assert res.reopened == 0
            assert lo <= res.expanded <= hi, (cls.__name__, lo, res.expanded, hi)


def test_a_change_far_from_the_search_expands_nothing():
    """A changed cell whose whole 3 x 3 block has d(goal, s) + h(s, robot) above C*
    queues keys above the robot's, so the replan expands no cell; a change next to the
    path must expand some."""
    rng = np.random.default_rng(3)
    conv = ast.MOVINGAI
    zero_checked = 0
    for _ in range(20):
        grid = rng.random((40, 40)) < 0.2
        grid[0, 0] = grid[39, 39] = False
        if not ast.search(grid, (0, 0), (39, 39), "astar", conv).found:
            continue
        planner = ast.DStarLite(grid, (0, 0), (39, 39), conv)
        first = planner.plan()
        d = distances(grid, (39, 39), conv)
        far = [(r, c) for r in range(1, 39) for c in range(1, 39)
               if not grid[r, c] and all(
                   d[r + a, c + b] + h_of(conv, (r + a, c + b), (0, 0)) > first.cost + 1e-9
                   for a in (-1, 0, 1) for b in (-1, 0, 1))]
        if not far:
            continue
        cell = far[int(rng.integers(len(far)))]
        planner.update([cell], True)
        res = planner.plan()
        assert res.expanded == 0 and math.isclose(res.cost, first.cost)
        zero_checked += 1
        on_path = tuple(map(int, first.path[len(first.path) // 2]))
        planner.update([on_path], True)
        res = planner.plan()
        assert res.expanded > 0
        check_plan(planner, res, conv)
    assert zero_checked >= 5


def test_a_second_plan_without_changes_expands_nothing():
    grid = np.zeros((10, 10), bool)
    for cls in (ast.DStarLite, ast.LPAStar):
        planner = cls(grid, (0, 0), (9, 9))
        first = planner.plan()
        again = planner.plan()
        assert again.expanded == 0 and again.cost == first.cost
        assert planner.expanded_total == first.expanded


# --- the interface ---------------------------------------------------------------------------


def test_attributes_and_copies():
    grid = np.zeros((4, 5), bool)
    planner = ast.DStarLite(grid, (0, 0), (3, 4), "movingai")
    grid[1, 1] = True  # the caller's array is not the planner's
    assert not planner.grid[1, 1]
    known = planner.grid
    known[2, 2] = True  # nor is the copy it hands out
    assert not planner.grid[2, 2]
    assert planner.start == (0, 0) and planner.goal == (3, 4)
    assert planner.conventions == ast.MOVINGAI
    res = planner.plan()
    assert isinstance(res, ast.SearchResult) and res.algorithm == "dstar_lite"
    assert planner.expanded_total == res.expanded
    planner.move_to((1, 1))
    assert planner.start == (1, 1)
    planner.update(np.empty((0, 2), int), True)  # nothing to do
    # 73 bytes per cell, the heap's unused record 0 (32 bytes), and the last path's cells
    # and costs: 16 per place of its buffer
    assert 73 * 20 < planner.state_bytes() <= 73 * 20 + 32 + 16 * (64 + 2 * (4 + 5))
    lpa = ast.LPAStar(np.zeros((4, 5)), (0, 0), (3, 4))
    assert not hasattr(lpa, "move_to") and lpa.plan().algorithm == "lpa_star"


# --- bad input ---------------------------------------------------------------------------------


def test_bad_input():
    grid = np.zeros((4, 4), bool)
    grid[1, 2] = grid[2, 1] = True
    p = ast.DStarLite(grid, (1, 1), (3, 3), "movingai")
    err = ast.ReplanningError
    with pytest.raises(err, match="outside the map"):
        p.update([(4, 0)], True)
    with pytest.raises(err, match="outside the map"):
        p.update([(0, -1)], False)
    with pytest.raises(err, match="robot's own cell"):
        p.update([(0, 0), (1, 1)], True)
    assert not p.grid[0, 0]  # nothing applied
    with pytest.raises(err, match="shape"):
        p.update([[1, 2, 3]], True)
    with pytest.raises(err, match="integer"):
        p.update([(0.5, 1)], True)
    with pytest.raises(err, match="one per cell"):
        p.update([(0, 0), (0, 1)], [True, False, True])
    with pytest.raises(err, match="bool"):
        p.update([(0, 0)], 2)
    with pytest.raises(err, match="exactly one"):
        p.update([(0, 0)])
    with pytest.raises(err, match="built with a costmap"):
        p.update([(0, 0)], costs=[2.0])
    with pytest.raises(err, match="not a 8-connected neighbour"):
        p.move_to((3, 3))
    with pytest.raises(err, match="obstacle"):
        p.move_to((1, 2))
    with pytest.raises(err, match="cuts a corner"):
        p.move_to((2, 2))
    with pytest.raises(err, match="outside"):
        p.move_to((-1, 0))
    with pytest.raises(err, match="pair"):
        p.move_to("ab")
    p4 = ast.DStarLite(np.zeros((3, 3)), (1, 1), (2, 2),
                       ast.MOVINGAI.replace(connectivity=4, heuristic="manhattan"))
    with pytest.raises(err, match="4-connected"):
        p4.move_to((2, 2))
    with pytest.raises(err, match="not consistent"):
        ast.DStarLite(grid, (0, 0), (3, 3), "thesis")
    with pytest.raises(err, match="not consistent"):
        ast.LPAStar(grid, (0, 0), (3, 3), ast.MOVINGAI.replace(step_cost="unit"))
    with pytest.raises(ast.EndpointError):
        ast.DStarLite(grid, (1, 2), (3, 3))
    with pytest.raises(ast.EndpointError):
        ast.LPAStar(grid, (0, 0), (9, 9))
    lpa = ast.LPAStar(grid, (0, 0), (3, 3))
    with pytest.raises(err, match="robot's own cell"):
        lpa.update([(0, 0)], True)
    costs = np.full((4, 4), 2.0)
    pc = ast.DStarLite(grid, (0, 0), (3, 3), costs=costs)
    with pytest.raises(err, match="below 2"):
        pc.update([(0, 1)], costs=[1.0])
    with pytest.raises(err, match="NaN"):
        pc.update([(0, 1)], costs=[math.nan])
    with pytest.raises(err, match="robot's own cell"):
        pc.update([(0, 0)], costs=[math.inf])
    with pytest.raises(ast.CostError):
        ast.DStarLite(grid, (0, 0), (3, 3), costs=np.zeros((4, 4)))
    assert issubclass(err, ast.AstarStudyError)



_PLAIN_PYTHON_RUN = """
import json, numpy as np, astar_study as ast
rng = np.random.default_rng(4)
out = []
for cls, costed in ((ast.DStarLite, False), (ast.DStarLite, True), (ast.LPAStar, False),
                    (ast.LPAStar, True)):
    grid = rng.random((6, 7)) < 0.25
    grid[0, 0] = grid[5, 6] = False
    costs = rng.integers(1, 4, (6, 7)).astype(float) if costed else None
    if costed:
        costs[0, 0] = 1.0
    p = cls(grid, (0, 0), (5, 6), ast.MOVINGAI, costs=costs)
    for step in range(8):
        r = p.plan()
        out.append([r.found, r.cost if r.found else -1, r.expanded, r.path.tolist()])
        if cls is ast.DStarLite and r.found and len(r.path) > 1:
            p.move_to(tuple(map(int, r.path[1])))
        cells = [tuple(map(int, c)) for c in rng.integers(0, [6, 7], (3, 2))
                 if tuple(map(int, c)) != p.start]
        if cells:
            p.update(cells, rng.random(len(cells)) < 0.6)
print(json.dumps(out))
"""


def test_kernels_run_as_plain_python():
    """Under NUMBA_DISABLE_JIT=1 the kernels run as Python with numpy's bounds checks
    (the pointers are the arrays themselves), on costmaps and without, with the jitted
    results: an index outside an array raises there instead of writing past it."""
    import json
    import os
    import subprocess
    import sys

    runs = []
    for disable in ("1", "0"):
        env = dict(os.environ, NUMBA_DISABLE_JIT=disable)
        proc = subprocess.run([sys.executable, "-c", _PLAIN_PYTHON_RUN], env=env,
                              capture_output=True, text=True, timeout=600)
        assert proc.returncode == 0, proc.stderr[-2000:]
        runs.append(json.loads(proc.stdout.strip().splitlines()[-1]))
    assert runs[0] == runs[1]


# --- the benchmark's robot loop (benchmarks/replanning.py) --------------------------------


def test_the_benchmarks_robot_loop():
    """The benchmark's sensing against a reference; its planners reach the goal on maps
    that connect it, travelling no less than the optimum of the true map, the same runs
    compiled and in Python; its run of D* Lite through the planner's API (queue_work)
    takes the compiled run's steps; and its one-change timings through the API and
    inside one compiled call re-expand the same cells."""
    import replanning as bench

    rng = np.random.default_rng(8)
    for _ in range(30):
        true = rng.random((12, 12)) < 0.3
        known = np.where(rng.random((12, 12)) < 0.5, true, False)
        cell = tuple(map(int, rng.integers(0, 12, 2)))
        want = {(r, c) for r in range(12) for c in range(12)
                if max(abs(r - cell[0]), abs(c - cell[1])) <= 2 and true[r, c] != known[r, c]}
        before = known.copy()
        cells, values = bench.sense(true, known, cell, 2)
        assert {tuple(map(int, x)) for x in cells} == want
        assert np.array_equal(values, true[cells[:, 0], cells[:, 1]])
        changed = np.argwhere(before != known)
        assert {tuple(map(int, x)) for x in changed} == want
    for seed in range(3):
        true = ast.random_grid((24, 24), 0.2, seed, solvable=True, conventions=bench.CONV).grid
        best = distances(true, (0, 0), bench.CONV)[23, 23]
        for _, planner, replan in bench.PLANNERS:
            runs = [bench.run(true, (0, 0), (23, 23), planner, replan, 2, compiled)
                    for compiled in (True, False)]
            assert all(r["reached"] and r["cost"] >= best - 1e-9 for r in runs)
            assert np.array_equal(runs[0]["trajectory"], runs[1]["trajectory"])
            assert runs[0]["expanded"] == runs[1]["expanded"]
            if (planner, replan) == ("dstar_lite", "change"):
                work = bench.queue_work(true, (0, 0), (23, 23), 2)
                assert np.array_equal(work["trajectory"], runs[0]["trajectory"])
                assert work["expanded"] == runs[0]["expanded"]
                assert work["plans"] == runs[0]["plans"]
        picks = bench.change_cells(true, (0, 0), (23, 23), 6)
        api = bench.one_change_api(true, (0, 0), (23, 23), picks, 2)
        kernel = bench.one_change_kernel(true, (0, 0), (23, 23), picks, 2, 1e9)
        assert [e for _, e in api] == [e for _, e in kernel]
        assert all(t > 0 for t, _ in api + kernel)
