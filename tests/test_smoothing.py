"""ast.smooth: line-of-sight shortcuts of grid paths, checked with the independent
visibility test of tests/visibility.py (not the kernel's line of sight), on random legal
walks and on search paths."""

from __future__ import annotations

import doctest
import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import astar_study as ast
import astar_study.smoothing
import reference as ref
from visibility import visible

CORNERS = ("never", "allowed", "if_one_free")


def random_walk(grid, rng, steps, connectivity, corner):
    """A random legal walk on ``grid`` (it may cross itself and turn back), from a random
    free cell; the cells of a path any grid planner could have been given."""
    free = np.argwhere(~grid)
    cur = tuple(int(v) for v in free[rng.integers(len(free))])
    cells = grid.tolist()
    walk = [cur]
    for _ in range(steps):
        moves = ref.neighbours(cells, *cur, connectivity, "unit", corner)
        if not moves:
            break
        r, c, _ = moves[rng.integers(len(moves))]
        cur = (r, c)
        walk.append(cur)
    return np.array(walk, dtype=np.int64)


def check_smoothed(grid, path, out, corner):
    """The documented properties of ``smooth``'s output for input ``path``."""
    assert out.ndim == 2 and out.shape[1] == 2 and out.dtype == np.int64
    assert out[0].tolist() == path[0].tolist() and out[-1].tolist() == path[-1].tolist()
    assert len(out) <= len(path)
    if len(path) <= 2:
        assert out.tolist() == path.tolist()
    # a sub-sequence of the input's cells, in order
    j = 0
    for cell in out.tolist():
        while path[j].tolist() != cell:
            j += 1
        j += 1
    for a, b in zip(out[:-1].tolist(), out[1:].tolist()):
        assert visible(grid, tuple(a), tuple(b), corner), (a, b)
    assert ast.path_length(out) <= ast.path_length(path) + 1e-9


def test_random_walks_every_rule():
    rng = np.random.default_rng(23)
    for _ in range(300):
        rows, cols = (int(v) for v in rng.integers(1, 30, 2))
        grid = rng.random((rows, cols)) < rng.uniform(0.0, 0.45)
        grid[rng.integers(rows), rng.integers(cols)] = False
        corner = CORNERS[rng.integers(3)]
        connectivity = int(rng.choice([4, 8]))
        conv = ast.Conventions(connectivity=connectivity, corner_cutting=corner)
        path = random_walk(grid, rng, int(rng.integers(0, 80)), connectivity, corner)
        check_smoothed(grid, path, ast.smooth(grid, path, conv), corner)


@given(rows=st.integers(1, 24), cols=st.integers(1, 24),
       density=st.sampled_from([0.0, 0.1, 0.25, 0.4]), seed=st.integers(0, 2**32 - 1),
       corner=st.sampled_from(CORNERS), connectivity=st.sampled_from([4, 8]),
       steps=st.integers(0, 60))
def test_hypothesis_random_walks(rows, cols, density, seed, corner, connectivity, steps):
    rng = np.random.default_rng(seed)
    grid = rng.random((rows, cols)) < density
    grid[0, 0] = False
    conv = ast.Conventions(connectivity=connectivity, corner_cutting=corner)
    path = random_walk(grid, rng, steps, connectivity, corner)
    check_smoothed(grid, path, ast.smooth(grid, path, conv), corner)


@pytest.mark.parametrize("algorithm", ["astar", "jps", "modified_astar", "bfs"])
def test_search_paths(algorithm):
    rng = np.random.default_rng(7)
    for _ in range(60):
        rows, cols = (int(v) for v in rng.integers(2, 40, 2))
        grid = rng.random((rows, cols)) < 0.3
        free = np.argwhere(~grid)
        if len(free) < 2:
            continue
        s, t = (tuple(int(v) for v in free[rng.integers(len(free))]) for _ in range(2))
        res = ast.search(grid, s, t, algorithm, "movingai")
        if res.found:
            check_smoothed(grid, res.path, ast.smooth(grid, res.path, "movingai"), "never")


def test_open_grid_straight_and_two_cell_paths():
    grid = np.zeros((9, 12), bool)
    line = np.array([(4, c) for c in range(12)])
    assert ast.smooth(grid, line).tolist() == [[4, 0], [4, 11]]
    diagonal = np.array([(k, k) for k in range(9)])
    assert ast.smooth(grid, diagonal).tolist() == [[0, 0], [8, 8]]
    # an L-shaped path on an open grid becomes its one straight segment
    ell = np.array([(0, c) for c in range(6)] + [(r, 5) for r in range(1, 9)])
    assert ast.smooth(grid, ell).tolist() == [[0, 0], [8, 5]]
    for two in ([(3, 3), (3, 4)], [(3, 3), (4, 4)]):
        assert ast.smooth(grid, two).tolist() == [list(c) for c in two]
    assert ast.smooth(grid, [(2, 2)]).tolist() == [[2, 2]]


def test_squeeze_follows_the_corner_rule():
    # two obstacles touching at a corner on the straight line (0,0)-(2,2)
    grid = np.zeros((3, 3), bool)
    grid[0, 1] = grid[1, 0] = True
    grid[1, 2] = True
    path = np.array([(0, 0), (1, 1), (2, 2)])  # legal only with "allowed" corners
    assert ast.smooth(grid, path, ast.THESIS).tolist() == [[0, 0], [2, 2]]
    with pytest.raises(ast.PathError, match="cuts a corner"):
        ast.smooth(grid, path, "movingai")


def test_matches_theta_star_rule_on_a_detour():
    # The docstring's map: the shortcut ends at the corner cell, as Theta*'s path does.
    grid = np.zeros((5, 5), bool)
    grid[1, 1:4] = True
    res = ast.search(grid, (0, 0), (4, 4), "astar", "movingai")
    theta = ast.search(grid, (0, 0), (4, 4), "theta_star", "movingai")
    out = ast.smooth(grid, res.path, "movingai")
    assert math.isclose(ast.path_length(out), theta.length)


def test_input_not_modified_and_lists_accepted():
    grid = np.zeros((4, 4), bool)
    path = np.array([(0, 0), (0, 1), (1, 2), (2, 3)])
    before = path.copy()
    ast.smooth(grid, path)
    assert (path == before).all()
    assert ast.smooth(grid.tolist(), path.tolist()).tolist() == [[0, 0], [2, 3]]


@pytest.mark.parametrize("path, error, words", [
    ([(0, 0), (0, 1), (0, 7)], ast.OutsideMapError, "outside the grid"),
    ([(-1, 0), (0, 0)], ast.OutsideMapError, "outside the grid"),
    ([(0, 0), (1, 1), (2, 2)], ast.PathError, "is an obstacle"),
    ([(0, 0), (0, 2)], ast.PathError, "not 8-neighbours"),
    ([(0, 0), (0, 0)], ast.PathError, "not 8-neighbours"),
    ([], ast.PathError, "k >= 1"),
    ([1, 2, 3], ast.PathError, r"\(k, 2\)"),
    ([(0, 0.5)], ast.PathError, "integers"),
    ([("a", "b")], ast.PathError, "integers"),
    ([[0, 0], [1]], ast.PathError, "convertible|shape"),
])
def test_bad_paths(path, error, words):
    grid = np.zeros((3, 3), bool)
    grid[1, 1] = True
    with pytest.raises(error, match=words):
        ast.smooth(grid, path)


def test_bad_moves_under_the_conventions():
    grid = np.zeros((3, 3), bool)
    with pytest.raises(ast.PathError, match="not 4-neighbours"):
        ast.smooth(grid, [(0, 0), (1, 1)], ast.Conventions(connectivity=4))
    grid[0, 1] = True
    with pytest.raises(ast.PathError, match="cuts a corner"):
        ast.smooth(grid, [(0, 0), (1, 1)], "movingai")
    assert ast.smooth(grid, [(0, 0), (1, 1)], ast.THESIS).tolist() == [[0, 0], [1, 1]]
    with pytest.raises(ast.GridError):
        ast.smooth(np.zeros(3), [(0, 0)])
    with pytest.raises(ast.ConventionError):
        ast.smooth(grid, [(0, 0)], "nope")


def test_docstring_examples():
    assert doctest.testmod(astar_study.smoothing, raise_on_error=True).attempted >= 1
