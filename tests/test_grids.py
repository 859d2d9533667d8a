"""``random_grid``, ``reachable``, ``random_free_cell`` and ``data_path``.

Bad arguments are in test_errors.py.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import astar_study as ast
from conftest import conventions, grid_cases
from reference import path_exists_4, reachable_cells


@given(
    rows=st.integers(1, 40),
    cols=st.integers(1, 40),
    density=st.floats(0.0, 0.9),
    seed=st.integers(0, 2**63),
)
def test_random_grid_count_endpoints_determinism(rows, cols, density, seed):
    n = rows * cols
    k = int(round(density * n))
    free_needed = 1 if n == 1 else 2
    if k > n - free_needed:  # more obstacles than cells: an error, see test_errors.py
        return
    m = ast.random_grid((rows, cols), density, seed)
    assert isinstance(m, ast.RandomGrid)
    assert m.grid.shape == (rows, cols) and m.grid.dtype == bool
    assert m.obstacles == k == int(m.grid.sum())
    assert m.start == (0, 0) and m.goal == (rows - 1, cols - 1)
    assert not m.grid[m.start] and not m.grid[m.goal]
    assert m.density == density and m.seed == seed and m.draws == 1
    again = ast.random_grid((rows, cols), density, seed)
    assert np.array_equal(again.grid, m.grid)


def test_random_grid_exact_counts_for_the_thesis_tests():
    """Chapter 5 sizes and densities: exactly round(density * rows * cols) obstacles."""
    for shape, density, start, goal in [
        ((20, 20), 0.03, (1, 7), (19, 19)),
        ((40, 45), 0.09, (2, 3), (36, 30)),
        ((20, 20), 0.22, (0, 0), (19, 19)),
        ((10, 10), 0.10, (0, 0), (1, 9)),
        ((45, 50), 0.28, (2, 47), (21, 0)),
        ((50, 55), 0.56, (3, 23), (27, 9)),
        ((50, 55), 0.20, (0, 54), (27, 0)),
    ]:
        for seed in range(5):
            m = ast.random_grid(shape, density, seed, start=start, goal=goal)
            assert m.grid.sum() == round(density * shape[0] * shape[1])
            assert (m.start, m.goal) == (start, goal)
            assert not m.grid[start] and not m.grid[goal]


def test_random_grid_seeds_differ_and_repeat():
    maps = [ast.random_grid((30, 30), 0.3, seed).grid for seed in range(10)]
    assert len({m.tobytes() for m in maps}) == 10
    assert np.array_equal(maps[3], ast.random_grid((30, 30), 0.3, 3).grid)
    # numpy integer seeds are the same seeds
    assert np.array_equal(maps[3], ast.random_grid((30, 30), 0.3, np.int64(3)).grid)


def test_random_grid_uses_every_candidate_cell():
    """Obstacles fall anywhere but on start and goal (over many seeds every other cell is
    hit)."""
    hits = np.zeros((6, 7), dtype=int)
    for seed in range(300):
        hits += ast.random_grid((6, 7), 0.3, seed, start=(2, 3), goal=(5, 0)).grid
    assert hits[2, 3] == 0 and hits[5, 0] == 0
    hits[2, 3] = hits[5, 0] = 1
    assert (hits > 0).all()


def test_random_grid_full_density():
    m = ast.random_grid((3, 4), 1.0 - 2 / 12, 0)
    assert m.grid.sum() == 10 and not m.grid[0, 0] and not m.grid[2, 3]
    one = ast.random_grid((1, 1), 0.0, 0)
    assert one.grid.shape == (1, 1) and not one.grid[0, 0] and one.start == one.goal == (0, 0)


@pytest.mark.parametrize("preset", ["thesis", "movingai"])
def test_random_grid_solvable_is_really_solvable(preset):
    """With solvable=True the map has a path under the conventions: checked with the
    reference, 4-connected when corners may not be cut (MOVINGAI: 'never')."""
    conv = ast.PRESETS[preset]
    redrawn = 0
    for seed in range(60):
        m = ast.random_grid((25, 25), 0.4, seed, solvable=True, conventions=preset)
        assert m.draws >= 1
        redrawn += m.draws > 1
        if conv.corner_cutting == "never":
            assert path_exists_4(m.grid, m.start, m.goal)
        else:
            assert m.goal in reachable_cells(m.grid, m.start, conv)
        assert ast.search(m.grid, m.start, m.goal, "astar", conv).found
    assert redrawn > 0  # density 0.4 needs redraws sometimes


@pytest.mark.parametrize("preset", ["thesis", "movingai"])
def test_random_grid_draws_recorded(preset):
    """draws = 1 when the first map of the seed is solvable (then it is that map); more
    when it is not. The first map of a seed is the solvable=False map."""
    conv = ast.PRESETS[preset]
    counted = 0
    for seed in range(40):
        first = ast.random_grid((20, 20), 0.45, seed)
        m = ast.random_grid((20, 20), 0.45, seed, solvable=True, conventions=preset)
        if ast.search(first.grid, first.start, first.goal, "bfs", conv).found:
            assert m.draws == 1 and np.array_equal(m.grid, first.grid)
        else:
            assert m.draws > 1 and not np.array_equal(m.grid, first.grid)
            counted += 1
        again = ast.random_grid((20, 20), 0.45, seed, solvable=True, conventions=preset)
        assert again.draws == m.draws and np.array_equal(again.grid, m.grid)
    assert counted > 0


def test_solvable_depends_on_the_corner_rule():
    """Some maps are solvable with corner cutting only: solvable=True under MOVINGAI must
    then redraw where THESIS keeps the first map."""
    found = False
    for seed in range(200):
        first = ast.random_grid((12, 12), 0.4, seed)
        cut = first.goal in reachable_cells(first.grid, first.start, ast.THESIS)
        nocut = path_exists_4(first.grid, first.start, first.goal)
        if cut and not nocut:
            draw = ast.random_grid
            assert draw((12, 12), 0.4, seed, solvable=True, conventions="thesis").draws == 1
            assert draw((12, 12), 0.4, seed, solvable=True, conventions="movingai").draws > 1
            found = True
            break
    assert found


@given(case=grid_cases(max_side=24), conv=conventions())
def test_reachable_agrees_with_reference(case, conv):
    grid, start, goal = case
    assert ast.reachable(grid, start, goal, conv) == (goal in reachable_cells(grid, start, conv))


def test_without_corner_cutting_8_connected_is_4_connected_reachability():
    """The docstring's claim, checked: with corner rule 'never', 8-connected and
    4-connected reachability coincide."""
    for seed in range(200):
        m = ast.random_grid((15, 15), 0.45, seed)
        never8 = m.goal in reachable_cells(m.grid, m.start, connectivity=8, corner="never")
        assert never8 == path_exists_4(m.grid, m.start, m.goal)
        assert ast.reachable(m.grid, m.start, m.goal, "movingai") == never8


def test_random_free_cell():
    grid = ast.random_grid((9, 11), 0.5, 1).grid
    cells = [ast.random_free_cell(grid, np.random.default_rng(s)) for s in range(200)]
    assert all(not grid[c] for c in cells)
    assert all(isinstance(v, int) for c in cells for v in c)
    assert len(set(cells)) > 20
    again = [ast.random_free_cell(grid, np.random.default_rng(s)) for s in range(200)]
    assert cells == again


def test_data_path():
    p = ast.data_path("movingai", "arena.map")
    assert p.is_file() and p.name == "arena.map"
    with pytest.raises(FileNotFoundError, match="not found"):
        ast.data_path("movingai", "no_such_map.map")


# --- obstacles in blocks -------------------------------------------------------------------


@given(
    rows=st.integers(2, 30),
    cols=st.integers(2, 30),
    density=st.floats(0.0, 0.9),
    block=st.integers(2, 9),
    seed=st.integers(0, 2**32),
)
def test_random_grid_blocks_exact_count_and_free_endpoints(rows, cols, density, block, seed):
    k = int(round(density * rows * cols))
    if k > rows * cols - 2:
        return
    m = ast.random_grid((rows, cols), density, seed, block=block)
    assert m.obstacles == k == int(m.grid.sum())
    assert not m.grid[m.start] and not m.grid[m.goal]
    again = ast.random_grid((rows, cols), density, seed, block=block)
    assert np.array_equal(again.grid, m.grid)


def _same_neighbours(grid: np.ndarray) -> float:
    """Share of the 4-neighbour pairs of obstacle cells that are both obstacles."""
    pairs = np.concatenate([(grid[1:, :] & grid[:-1, :]).ravel(),
                            (grid[:, 1:] & grid[:, :-1]).ravel()]).sum()
    return float(pairs) / max(int(grid.sum()), 1)


def test_random_grid_blocks_clump_and_block_1_is_the_uniform_map():
    """b > 1 puts obstacles next to obstacles far more often than the uniform draw (for a
    uniform map an obstacle's right and lower neighbours are obstacles with probability
    about 2 x density); block=1 is the uniform map itself, seed for seed."""
    for seed in range(5):
        uni = ast.random_grid((50, 55), 0.2, seed)
        assert np.array_equal(ast.random_grid((50, 55), 0.2, seed, block=1).grid, uni.grid)
        blocks = ast.random_grid((50, 55), 0.2, seed, block=4)
        assert _same_neighbours(uni.grid) < 0.6
        assert _same_neighbours(blocks.grid) > 1.2
        assert blocks.grid.sum() == uni.grid.sum()


def test_random_grid_blocks_solvable():
    for seed in range(5):
        m = ast.random_grid((50, 55), 0.56, seed, (3, 23), (27, 9), solvable=True, block=3)
        assert ast.reachable(m.grid, m.start, m.goal)
        assert m.grid.sum() == round(0.56 * 50 * 55)
