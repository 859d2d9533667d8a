"""Theta* and Lazy Theta*: any-angle paths, checked with an independent visibility test.

The line-of-sight rule (astar_study/theta.py): a segment between two cell centres may not
meet the interior of an obstacle cell, and at a grid corner it passes exactly through, the
two cells beside it obey the corner rule ("never": both free, "if_one_free": not both
blocked, "allowed": anything). The checker here does not walk cells as the kernel does:
it clips the segment against every obstacle square of its bounding box in exact integer
arithmetic, and finds the corner points it passes by divisibility. For "never" a third
form, "the segment touches no obstacle square at all, boundary included", must agree.

References: Nash, Daniel, Koenig and Felner, AAAI 2007; Nash, Koenig and Tovey, AAAI 2010.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import astar_study as ast
import cases
from astar_study.conventions import CornerRule, Heuristic, StepCost
from astar_study.kernels import theta
from astar_study.kernels.theta import line_of_sight
from cases import load, spread
from visibility import dense_sample_hits, visible

MOVINGAI = ast.MOVINGAI
CORNERS = ("never", "allowed", "if_one_free")
CORNER_CODE = {c: int(CornerRule[c.upper()]) for c in CORNERS}
THETAS = ("theta_star", "lazy_theta_star")
MAPS = ("8room_000", "Berlin_0_256", "maze512-1-0", "random512-20-0")  # besides arena


# --- checks of a result ------------------------------------------------------------------


def check_theta(grid, s, t, conv, algorithm="theta_star", optimum=None):
    res = ast.search(grid, s, t, algorithm, conv)
    if optimum is None:
        ref = ast.search(grid, s, t, "astar", conv)
        optimum = ref.cost if ref.found else math.inf
    assert res.found == math.isfinite(optimum)
    assert res.reopened == 0 and res.expanded <= res.generated <= res.pushes
    assert res.conventions.heuristic == "euclidean"
    if not res.found:
        assert res.path.shape == (0, 2) and math.isnan(res.length) and res.moves == -1
        return res, optimum
    path = [tuple(int(v) for v in p) for p in res.path]
    assert path[0] == s and path[-1] == t and res.moves == len(path) - 1
    assert len(set(path)) == len(path), "a turning point repeats"
    for p in path:
        assert not grid[p]
    length = math.fsum(math.hypot(b[0] - a[0], b[1] - a[1]) for a, b in zip(path, path[1:]))
    assert math.isclose(res.length, length, rel_tol=1e-12, abs_tol=1e-12)
    assert res.cost == res.length
    assert res.length >= math.hypot(t[0] - s[0], t[1] - s[1]) - 1e-9
    corner = conv.corner_cutting
    for a, b in zip(path, path[1:]):
        assert visible(grid, a, b, corner), f"segment {a} -> {b} has no line of sight"
        assert not dense_sample_hits(grid, a, b)
    return res, optimum


def random_instance(rng, max_side=48, max_density=0.4):
    return cases.random_instance(rng, max_side, max_density)


# --- the checker itself, and the kernel's line of sight ----------------------------------


def test_checker_on_hand_cases():
    g = np.zeros((3, 3), bool)
    g[0, 1] = g[1, 0] = True  # two obstacles touching diagonally at corner (0.5, 0.5)
    assert not visible(g, (0, 0), (1, 1), "never")
    assert not visible(g, (0, 0), (1, 1), "if_one_free")
    assert visible(g, (0, 0), (1, 1), "allowed")
    g[1, 0] = False  # one obstacle at the corner
    assert visible(g, (0, 0), (1, 1), "if_one_free") and not visible(g, (0, 0), (1, 1), "never")
    # (0, 0) -> (2, 1) crosses (0.5, 0.25)...: it enters cell (1, 0) and (1, 1), no corner.
    h = np.zeros((3, 3), bool)
    h[1, 0] = True
    assert not visible(h, (0, 0), (2, 1), "allowed")
    h[1, 0], h[1, 1] = False, True
    assert not visible(h, (0, 0), (2, 1), "allowed")
    h[1, 1], h[0, 1] = False, True  # beside the segment, not crossed
    assert visible(h, (0, 0), (2, 1), "never")


@pytest.mark.parametrize("corner", CORNERS)
def test_kernel_line_of_sight_matches_checker(corner):
    rng = np.random.default_rng(CORNER_CODE[corner] + 31)
    seen = {True: 0, False: 0}
    for _ in range(3000):
        grid, a, b = random_instance(rng, max_side=24, max_density=0.3)
        want = visible(grid, a, b, corner)
        got = line_of_sight(grid.reshape(-1), grid.shape[1], a[0], a[1], b[0], b[1],
                            CORNER_CODE[corner])
        assert got == want, (corner, a, b, got, want)
        seen[want] += 1
    assert min(seen.values()) > 300  # both answers well exercised


def test_single_moves_see_exactly_the_grid_corner_rule():
    rng = np.random.default_rng(3)
    for _ in range(500):
        grid = rng.random((3, 3)) < 0.5
        grid[1, 1] = False
        for dr in (-1, 0, 1):
            for dc in (-1, 0, 1):
                if (dr, dc) == (0, 0) or grid[1 + dr, 1 + dc]:
                    continue
                a, b = bool(grid[1 + dr, 1]), bool(grid[1, 1 + dc])
                diag = dr != 0 and dc != 0
                want = {"allowed": True, "if_one_free": not (diag and a and b),
                        "never": not (diag and (a or b))}
                for corner in CORNERS:
                    assert visible(grid, (1, 1), (1 + dr, 1 + dc), corner) == want[corner]


# --- Theta* on random grids ----------------------------------------------------------------


@pytest.mark.parametrize("corner", CORNERS)
def test_theta_star_random_grids(corner):
    rng = np.random.default_rng(CORNER_CODE[corner] + 41)
    conv = MOVINGAI.replace(corner_cutting=corner)
    found = shorter = 0
    for _ in range(700):
        grid, s, t = random_instance(rng)
        res, optimum = check_theta(grid, s, t, conv)
        if res.found:
            found += 1
            # Never longer than the optimal 8-connected path (Euclidean h is consistent).
            assert res.length <= optimum + 1e-9, (s, t, res.length, optimum)
            shorter += res.length < optimum - 1e-9
    assert found > 250 and shorter > found // 3


@pytest.mark.parametrize("corner", CORNERS)
def test_lazy_theta_star_random_grids(corner):
    """Lazy Theta* paths are valid; unlike Theta*'s they may exceed the grid optimum
    (a cell whose assumed parent is invisible is closed with a corrected, larger g), but
    rarely and on average they are shorter."""
    rng = np.random.default_rng(CORNER_CODE[corner] + 51)
    conv = MOVINGAI.replace(corner_cutting=corner)
    found = over = 0
    ratio = []
    for _ in range(700):
        grid, s, t = random_instance(rng)
        res, optimum = check_theta(grid, s, t, conv, "lazy_theta_star")
        if res.found and optimum > 0:
            found += 1
            over += res.length > optimum + 1e-9
            ratio.append(res.length / optimum)
    assert found > 250 and over <= 0.03 * found and np.mean(ratio) < 1.0


@given(
    rows=st.integers(1, 20),
    cols=st.integers(1, 20),
    density=st.floats(0.0, 0.45),
    seed=st.integers(0, 2**32 - 1),
    corner=st.sampled_from(CORNERS),
)
def test_hypothesis_theta_star(rows, cols, density, seed, corner):
    rng = np.random.default_rng(seed)
    grid = rng.random((rows, cols)) < density
    free = np.argwhere(~grid)
    if len(free) == 0:
        return
    s, t = (tuple(int(v) for v in free[rng.integers(len(free))]) for _ in range(2))
    conv = MOVINGAI.replace(corner_cutting=corner)
    res, optimum = check_theta(grid, s, t, conv)
    if res.found:
        assert res.length <= optimum + 1e-9
    check_theta(grid, s, t, conv, "lazy_theta_star", optimum=optimum)


def test_open_grid_gives_one_segment_and_docstring_example():
    g = np.zeros((30, 40), bool)
    for alg in THETAS:
        res = ast.search(g, (2, 3), (27, 38), alg, "movingai")
        assert res.path.tolist() == [[2, 3], [27, 38]] and res.moves == 1
        assert math.isclose(res.length, math.hypot(25, 35))
    grid = np.zeros((5, 5), bool)
    grid[1, 1:4] = True
    res = ast.search(grid, (0, 0), (4, 4), "theta_star", "movingai")
    assert res.path.tolist() == [[0, 0], [2, 0], [4, 4]]
    assert math.isclose(res.length, 2 + math.hypot(2, 4))  # A*: 4 + 2 sqrt(2) = 6.83


def test_squeeze_follows_corner_rule():
    # The straight line (0,0) -> (2,2) passes the corners (0.5, 0.5) and (1.5, 1.5);
    # the obstacles (0,1), (1,0) touch at the first.
    grid = np.zeros((3, 3), bool)
    grid[0, 1] = grid[1, 0] = True
    allowed = ast.search(
        grid, (0, 0), (2, 2), "theta_star", MOVINGAI.replace(corner_cutting="allowed")
    )
    assert allowed.path.tolist() == [[0, 0], [2, 2]]
    for corner in ("never", "if_one_free"):
        conv = MOVINGAI.replace(corner_cutting=corner)
        res = ast.search(grid, (0, 0), (2, 2), "theta_star", conv)
        assert not res.found


def test_start_equals_goal_and_unreachable():
    for alg in THETAS:
        res = ast.search(np.zeros((1, 1), bool), (0, 0), (0, 0), alg, "movingai")
        assert res.found and res.path.tolist() == [[0, 0]] and res.length == 0 and res.moves == 0
        wall = np.zeros((5, 5), bool)
        wall[2, :] = True
        res = ast.search(wall, (0, 0), (4, 4), alg, "movingai")
        assert not res.found and res.path.shape == (0, 2) and math.isnan(res.cost)


def test_trace_agrees_with_counts():
    rng = np.random.default_rng(8)
    for alg in THETAS:
        for _ in range(30):
            grid, s, t = random_instance(rng, max_side=20, max_density=0.3)
            res = ast.search(grid, s, t, alg, "movingai", trace=True)
            kinds = res.trace["event"].value_counts().to_dict()
            assert kinds.get("push", 0) == res.generated
            assert kinds.get("push", 0) + kinds.get("update", 0) == res.pushes
            assert kinds.get("pop", 0) == res.expanded
            plain = ast.search(grid, s, t, alg, "movingai")
            assert plain.trace is None and plain.path.tolist() == res.path.tolist()


# --- bad conventions ---------------------------------------------------------------------


@pytest.mark.parametrize("algorithm", THETAS)
@pytest.mark.parametrize(
    "changes, words",
    [
        (dict(connectivity=4), ["connectivity 4", "connectivity=8"]),
        (dict(step_cost="unit"), ["step_cost 'unit'", "step_cost='octile'"]),
        (dict(goal_test="generate"), ["goal_test 'generate'", "goal_test='expand'"]),
    ],
)
def test_unsupported_conventions_raise(algorithm, changes, words):
    with pytest.raises(ast.AlgorithmError) as info:
        ast.search(np.zeros((4, 4), bool), (0, 0), (3, 3), algorithm, MOVINGAI.replace(**changes))
    for word in [algorithm] + words:
        assert word in str(info.value), (word, str(info.value))


def test_heuristic_is_always_euclidean():
    grid = np.zeros((6, 6), bool)
    grid[2, 1:5] = True
    ref = ast.search(grid, (0, 0), (5, 5), "theta_star", MOVINGAI.replace(heuristic="euclidean"))
    for h in ("manhattan", "octile", "zero", "chebyshev"):
        res = ast.search(grid, (0, 0), (5, 5), "theta_star", MOVINGAI.replace(heuristic=h))
        assert res.path.tolist() == ref.path.tolist() and res.expanded == ref.expanded
        assert res.conventions.heuristic == "euclidean"
    with pytest.raises(ast.AlgorithmError, match="weight"):
        ast.search(grid, (0, 0), (5, 5), "theta_star", "movingai", weight=1.5)


def test_kernel_codes_are_the_conventions_codes():
    # kernels/ sits below conventions.py and keeps its own typed copies of the codes it
    # compares with; Conventions.codes() is what the drivers pass.
    assert (theta.CORNER_ALLOWED, theta.CORNER_IF_ONE_FREE, theta.CORNER_NEVER) == (
        CornerRule.ALLOWED, CornerRule.IF_ONE_FREE, CornerRule.NEVER)
    assert (theta.H_EUCLIDEAN, theta.H_OCTILE) == (Heuristic.EUCLIDEAN, Heuristic.OCTILE)
    assert theta.COST_OCTILE == StepCost.OCTILE
    for code in (theta.CORNER_NEVER, theta.H_OCTILE, theta.COST_OCTILE):
        assert type(code) is np.int64  # typed, not a Python int (a literal to Numba)


# --- Moving AI benchmark -----------------------------------------------------------------


@pytest.mark.parametrize("name, k", [("arena", 160)] + [(m, 40) for m in MAPS])
def test_movingai_scenarios(name, k):
    grid, scen = load(name)
    picked = spread(scen, k)
    shorter = 0
    for sc in picked.itertuples():
        astar = ast.search(grid, sc.start, sc.goal, "astar", MOVINGAI)
        assert math.isclose(astar.cost, sc.optimal_length, rel_tol=1e-5)
        res, _ = check_theta(grid, sc.start, sc.goal, MOVINGAI, optimum=astar.cost)
        assert res.length <= astar.cost + 1e-9, (sc.Index, res.length, astar.cost)
        shorter += res.length < astar.cost - 1e-9
        lazy, _ = check_theta(grid, sc.start, sc.goal, MOVINGAI, "lazy_theta_star",
                              optimum=astar.cost)
        assert lazy.length <= 1.01 * astar.cost
    if name == "maze512-1-0":
        # Corridors one cell wide and no corner cutting: no diagonal move, no shortcut.
        assert shorter == 0
    else:
        assert shorter >= len(picked) // 2
