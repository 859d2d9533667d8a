"""Jump Point Search: optimal (cost equal to A*'s), valid full paths, few expansions.

References: Harabor and Grastien, AAAI 2011 (corner cutting) and ICAPS 2014 (none).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import astar_study as ast
from invariants import check_result
from reference import scipy_cost
import cases
from cases import load, spread

MOVINGAI = ast.MOVINGAI
CORNERS = ("never", "allowed", "if_one_free")
HEURISTICS = ("octile", "euclidean", "chebyshev", "zero")
TIES = ("fifo", "lifo", "larger_g", "smaller_h")
MAPS = ("8room_000", "Berlin_0_256", "maze512-1-0", "random512-20-0")  # besides arena
SPREAD = 200  # scenarios per map beyond arena, spread evenly over the buckets


def random_instance(rng, max_side=64, max_density=0.5):
    return cases.random_instance(rng, max_side, max_density)


def check_jps(grid, s, t, conv, astar=None):
    """JPS against A* under the same conventions, plus every path invariant."""
    res = ast.search(grid, s, t, "jps", conv)
    ref = ast.search(grid, s, t, "astar", conv) if astar is None else astar
    assert res.found == ref.found, (s, t, res.found, ref.found)
    optimum = ref.cost if ref.found else math.inf
    check_result(res, grid, s, t, conv, optimum=optimum)
    if res.found:
        assert math.isclose(res.cost, ref.cost, rel_tol=1e-9, abs_tol=1e-12), (
            f"JPS cost {res.cost} != A* cost {ref.cost} for {s} -> {t}"
        )
        assert res.scanned >= res.moves  # every path cell but the start was scanned
    assert res.reopened == 0 and res.scanned >= 0
    return res, ref


# --- random grids ------------------------------------------------------------------------


@pytest.mark.parametrize(
    "corner, count", [("never", 2500), ("allowed", 1000), ("if_one_free", 1000)]
)
def test_cost_equals_astar_on_random_grids(corner, count):
    rng = np.random.default_rng({"never": 11, "allowed": 12, "if_one_free": 13}[corner])
    found = 0
    for _ in range(count):
        grid, s, t = random_instance(rng)
        conv = MOVINGAI.replace(
            corner_cutting=corner,
            heuristic=HEURISTICS[rng.integers(4)],
            tie_break=TIES[rng.integers(4)],
        )
        res, _ = check_jps(grid, s, t, conv)
        found += res.found
    assert found > count // 3  # the loop exercises paths, not only unreachable goals


def test_cost_equals_independent_dijkstra():
    """A second, kernel-free reference (scipy csgraph) on a few hundred grids."""
    rng = np.random.default_rng(21)
    for i in range(300):
        grid, s, t = random_instance(rng, max_side=32)
        conv = MOVINGAI.replace(corner_cutting=CORNERS[i % 3])
        res = ast.search(grid, s, t, "jps", conv)
        want = scipy_cost(grid, s, t, conv)
        assert res.found == math.isfinite(want)
        if res.found:
            assert math.isclose(res.cost, want, rel_tol=1e-9), (res.cost, want)


@st.composite
def instances(draw):
    rows = draw(st.integers(1, 24))
    cols = draw(st.integers(1, 24))
    density = draw(st.floats(0.0, 0.5))
    cells = draw(
        st.lists(st.floats(0.0, 1.0), min_size=rows * cols, max_size=rows * cols)
    )
    grid = np.array(cells).reshape(rows, cols) < density
    free = np.argwhere(~grid)
    if len(free) == 0:
        grid[0, 0] = False
        free = np.argwhere(~grid)
    i = draw(st.integers(0, len(free) - 1))
    j = draw(st.integers(0, len(free) - 1))
    corner = draw(st.sampled_from(CORNERS))
    return grid, tuple(int(v) for v in free[i]), tuple(int(v) for v in free[j]), corner


@given(instances())
def test_hypothesis_cost_equals_astar(instance):
    grid, s, t, corner = instance
    conv = MOVINGAI.replace(corner_cutting=corner)
    res, _ = check_jps(grid, s, t, conv)
    if res.found:  # reversing start and goal gives the same cost
        back = ast.search(grid, t, s, "jps", conv)
        assert math.isclose(back.cost, res.cost, rel_tol=1e-9)


# --- hand-made cases ---------------------------------------------------------------------


def test_docstring_example_and_counts():
    grid = np.zeros((5, 5), bool)
    grid[1, 1:4] = True
    res = ast.search(grid, (0, 0), (4, 4), "jps", "movingai")
    assert (res.found, res.moves, round(res.cost, 3)) == (True, 6, 6.828)
    assert res.algorithm == "jps" and res.reopened == 0 and res.scanned > 0
    assert res.expanded <= res.generated <= res.pushes


@pytest.mark.parametrize("corner", CORNERS)
def test_start_equals_goal(corner):
    conv = MOVINGAI.replace(corner_cutting=corner)
    for grid in (np.zeros((1, 1), bool), np.zeros((7, 5), bool)):
        res = ast.search(grid, (0, 0), (0, 0), "jps", conv)
        assert res.found and res.path.tolist() == [[0, 0]]
        assert (res.cost, res.moves, res.expanded, res.generated, res.scanned) == (0, 0, 1, 1, 0)


def test_unreachable_goal():
    grid = np.zeros((6, 6), bool)
    grid[:, 3] = True
    res = ast.search(grid, (0, 0), (5, 5), "jps", "movingai")
    assert not res.found and res.path.shape == (0, 2)
    assert math.isnan(res.cost) and res.moves == -1 and res.expanded >= 1


def test_diagonal_squeeze_depends_on_corner_rule():
    # Two obstacles touching diagonally: the squeeze (0,0) -> (1,1) is legal only with
    # "allowed"; with "if_one_free" or "never" the goal is cut off.
    grid = np.array([[0, 1], [1, 0]], bool)
    allowed = ast.search(grid, (0, 0), (1, 1), "jps", MOVINGAI.replace(corner_cutting="allowed"))
    assert allowed.found and allowed.moves == 1
    for corner in ("if_one_free", "never"):
        res = ast.search(grid, (0, 0), (1, 1), "jps", MOVINGAI.replace(corner_cutting=corner))
        assert not res.found


def test_one_cell_corridor_and_open_grid():
    grid = np.ones((9, 40), bool)
    grid[4, :] = False  # a corridor: one straight jump
    res = ast.search(grid, (4, 0), (4, 39), "jps", "movingai")
    assert res.found and res.cost == 39 and res.expanded == 2 and res.scanned == 39
    open_grid = np.zeros((64, 64), bool)
    res = ast.search(open_grid, (0, 0), (63, 40), "jps", "movingai")
    astar = ast.search(open_grid, (0, 0), (63, 40), "astar", "movingai")
    assert math.isclose(res.cost, astar.cost) and res.expanded <= 3 < 40 <= astar.expanded


def test_trace_agrees_with_counts():
    rng = np.random.default_rng(5)
    for _ in range(50):
        grid, s, t = random_instance(rng, max_side=20, max_density=0.3)
        res = ast.search(grid, s, t, "jps", "movingai", trace=True)
        kinds = res.trace["event"].value_counts().to_dict()
        assert kinds.get("push", 0) == res.generated
        assert kinds.get("push", 0) + kinds.get("update", 0) == res.pushes
        assert kinds.get("pop", 0) == res.expanded
        assert set(kinds) <= {"push", "update", "pop"}
        pops = res.trace[res.trace["event"] == "pop"]
        # Octile h is consistent on the jump-point graph: f never drops between pops.
        assert np.all(np.diff(pops["f"].to_numpy()) >= -1e-9)
        if res.found:
            last = pops.iloc[-1]
            assert (last["row"], last["col"]) == t
            assert math.isclose(last["g"], res.cost, rel_tol=1e-9)
        plain = ast.search(grid, s, t, "jps", "movingai")
        assert plain.trace is None and (plain.expanded, plain.pushes) == (res.expanded, res.pushes)


def test_other_algorithms_report_no_scans():
    res = ast.search(np.zeros((3, 3), bool), (0, 0), (2, 2), "astar", "movingai")
    assert res.scanned == -1


# --- bad conventions ---------------------------------------------------------------------


@pytest.mark.parametrize(
    "changes, words",
    [
        (dict(connectivity=4), ["connectivity 4", "connectivity=8"]),
        (dict(step_cost="unit"), ["step_cost 'unit'", "step_cost='octile'"]),
        (dict(heuristic="manhattan"), ["manhattan", "not admissible", "octile"]),
        (dict(goal_test="generate"), ["goal_test 'generate'", "goal_test='expand'"]),
    ],
)
def test_unsupported_conventions_raise(changes, words):
    grid = np.zeros((4, 4), bool)
    with pytest.raises(ast.AlgorithmError) as info:
        ast.search(grid, (0, 0), (3, 3), "jps", MOVINGAI.replace(**changes))
    message = str(info.value)
    for word in words:
        assert word in message, (word, message)


def test_thesis_conventions_raise_and_weight_is_rejected():
    grid = np.zeros((4, 4), bool)
    with pytest.raises(ast.AlgorithmError, match="jps"):
        ast.search(grid, (0, 0), (3, 3), "jps", "thesis")
    with pytest.raises(ast.AlgorithmError, match="weight"):
        ast.search(grid, (0, 0), (3, 3), "jps", "movingai", weight=2.0)
    with pytest.raises(ValueError):  # AlgorithmError is a ValueError
        ast.search(grid, (0, 0), (3, 3), "jps", MOVINGAI.replace(connectivity=4))


# --- Moving AI benchmark -----------------------------------------------------------------


def run_scenarios(grid, scen):
    rows = []
    for sc in scen.itertuples():
        astar = ast.search(grid, sc.start, sc.goal, "astar", MOVINGAI)
        res, _ = check_jps(grid, sc.start, sc.goal, MOVINGAI, astar=astar)
        assert res.found
        assert math.isclose(res.cost, sc.optimal_length, rel_tol=1e-5), (
            sc.Index, res.cost, sc.optimal_length
        )
        rows.append((res.expanded, astar.expanded))
    return np.array(rows)


def test_every_arena_scenario():
    grid, scen = load("arena")
    counts = run_scenarios(grid, scen)
    assert len(counts) == len(scen) == 160
    assert counts[:, 0].sum() < 0.25 * counts[:, 1].sum()  # measured 0.11


@pytest.mark.parametrize("name", MAPS)
def test_spread_scenarios(name):
    grid, scen = load(name)
    picked = spread(scen, SPREAD)
    assert len(picked) == SPREAD
    assert picked["bucket"].nunique() >= min(SPREAD, scen["bucket"].nunique()) * 0.9
    counts = run_scenarios(grid, picked)
    ratio = counts[:, 0].sum() / counts[:, 1].sum()
    # Far fewer expansions than A* on open maps (rooms, streets), fewer on mazes and
    # random obstacles. Measured shares: 0.10, 0.015, 0.28, 0.47.
    limit = {"8room_000": 0.2, "Berlin_0_256": 0.05, "maze512-1-0": 0.4,
             "random512-20-0": 0.6}[name]
    assert ratio < limit, f"{name}: JPS expanded {ratio:.3f} of A*'s"
