"""Tests of astar_study.paper: the thesis's transcribed numbers and the tools that check them.

The expected numbers below were computed by hand from the printed tables (thesis Chapter 5,
§4.3, Fig 4.6/4.7); the arithmetic is written out in the comments.
"""

from collections import deque
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import astar_study as ast
from astar_study.study import paper


def manhattan(a, b):
    return abs(a[0] - b[0]) + abs(a[1] - b[1])


def chebyshev(a, b):
    return max(abs(a[0] - b[0]), abs(a[1] - b[1]))


def value(df, test, algorithm, metric):
    sel = df[(df.test == test) & (df.algorithm == algorithm) & (df.metric == metric)]
    assert len(sel) == 1
    return sel.value.item()


def summary_value(result, quantity, baseline):
    sel = result[(result.quantity == quantity) & (result.baseline == baseline)]
    assert len(sel) == 1
    return sel.value.item()


# --- Chapter 5 tables ----------------------------------------------------------------------


def test_chapter5_shape_and_keys():
    df = paper.chapter5()
    assert df.shape[0] == 7 * 3 * 3 == 63
    assert sorted(df.test.unique()) == list(range(1, 8))
    assert set(df.algorithm) == {"previous_improved", "modified", "astar"}
    assert set(df.metric) == set(paper.METRICS)
    assert not df.duplicated(["test", "algorithm", "metric"]).any()
    assert (df.package_algorithm == df.algorithm.map(paper.THESIS_TO_PACKAGE)).all()
    assert df.value.dtype == float and df.note.map(type).eq(str).all()


def test_chapter5_spot_values():
    df = paper.chapter5()
    assert value(df, 5, "astar", "time_s") == 0.000259  # printed, likely a typo
    assert value(df, 4, "modified", "path_length") == 17
    assert value(df, 1, "modified", "time_s") == 0.00000131  # printed, likely a typo
    assert value(df, 2, "astar", "traversed") == 1466
    assert value(df, 7, "previous_improved", "traversed") == 1055
    t1 = df[df.test == 1].iloc[0]
    t1_geometry = (t1.rows, t1.cols, t1.start_row, t1.start_col, t1.goal_row, t1.goal_col)
    assert t1_geometry == (20, 20, 1, 7, 19, 19)
    assert t1.density == 0.03 and t1.heading_tag == 2  # "Test 1: (2)"
    # the heading tags are a permutation of 1..7: Tests 1..7 are tagged (2),(3),(1),(4),(6),(7),(5)
    tags = df.groupby("test").heading_tag.first().tolist()
    assert tags == [2, 3, 1, 4, 6, 7, 5]


def test_chapter5_typos_are_flagged_and_corrected_only_there():
    df = paper.chapter5()
    fixed = df[df.likely_value.notna()]
    assert sorted(zip(fixed.test, fixed.algorithm, fixed.metric)) == [
        (1, "modified", "time_s"),
        (5, "astar", "time_s"),
    ]
    assert set(fixed.likely_value) == {0.0000131, 0.0000259}
    assert fixed.note.str.startswith("likely typo").all()
    # each correction is exactly a factor of 10
    assert np.allclose(sorted(fixed.likely_value / fixed.value), [0.1, 10.0])
    raw, corr = paper.chapter5_wide(), paper.chapter5_wide(corrected=True)
    changed = (raw[list(paper.METRICS)] != corr[list(paper.METRICS)]).to_numpy()
    assert changed.sum() == 2


def test_chapter5_geometry_is_consistent():
    df = paper.chapter5()
    assert (df["size"] == df.rows * df.cols).all()  # printed "Size of grid" = rows * cols
    # the second "Number of row" is the column count: start columns 47 (Test 5) and 54
    # (Test 7) fit only in 50 and 55 columns
    assert ((df.start_col < df.cols) & (df.goal_col < df.cols)).all()
    assert ((df.start_row < df.rows) & (df.goal_row < df.rows)).all()


def test_path_lengths_against_move_minimum():
    # An 8-connected path from s to g needs at least chebyshev(s, g) moves.
    wide = paper.chapter5_wide()
    s = list(zip(wide.start_row, wide.start_col))
    g = list(zip(wide.goal_row, wide.goal_col))
    minimum = np.array([chebyshev(a, b) for a, b in zip(s, g)])
    below = wide[wide.path_length < minimum]
    # Only Test 7's A*: (0,54) -> (27,0) needs >= 54 moves, the table prints 53.
    assert list(zip(below.test, below.algorithm)) == [(7, "astar")]
    # every printed length is >= minimum - 1 (so "moves - 1" would fit all seven tests)
    assert (wide.path_length >= minimum - 1).all()


def test_chapter5_wide_shape():
    wide = paper.chapter5_wide()
    assert wide.shape[0] == 21
    assert list(wide.algorithm[:3]) == ["previous_improved", "modified", "astar"]
    row = wide[(wide.test == 4) & (wide.algorithm == "modified")].iloc[0]
    assert (row.time_s, row.path_length, row.traversed) == (0.0000106, 17, 58)
    note = wide.loc[(wide.test == 1) & (wide.algorithm == "modified"), "note"].item()
    assert "likely typo" in note


# --- summary claims and their recomputation -------------------------------------------------


def test_summary_claims_as_printed():
    claims = paper.summary_claims()
    printed = {(q, b): p for q, b, p in zip(claims.quantity, claims.baseline, claims.percent)}
    assert printed == {
        ("time", "astar"): 19.49,
        ("time", "previous_improved"): 6.82,
        ("path_length", "astar"): 0.4286,
        ("path_length", "previous_improved"): 0.1428,
        ("traversed", "astar"): 21.493,
        ("traversed", "previous_improved"): 8.82,
    }
    assert (claims.signed_percent[claims.direction == "decreased"] < 0).all()


def test_recompute_path_length_on_thesis_tables():
    wide = paper.chapter5_wide()
    # modified - previous: 0,0,0,+1 (Test 4: 17 vs 16),0,0,0 -> 1/7 moves
    md = paper.recompute_summary(wide, "mean_difference")
    assert summary_value(md, "path_length", "previous_improved") == pytest.approx(1 / 7)
    # modified - A*: 0,+1,0,+1,+1,0,+1 (Tests 2, 4, 5, 7) -> 4/7 moves (the claim is 0.4286 = 3/7)
    assert summary_value(md, "path_length", "astar") == pytest.approx(4 / 7)
    # the printed 0.1428 is 1/7 = 0.142857... truncated to 4 decimals
    assert np.floor(1 / 7 * 1e4) / 1e4 == 0.1428

    mr = paper.recompute_summary(wide, "mean_of_ratios")
    # only Test 4 differs from previous: (17 - 16) / 16 / 7 * 100 = 0.892857 %
    assert summary_value(mr, "path_length", "previous_improved") == pytest.approx(100 / 16 / 7)
    # vs A*: (1/34 + 1/16 + 1/57 + 1/53) / 7 * 100 = 1.8332 %
    expected = (1 / 34 + 1 / 16 + 1 / 57 + 1 / 53) / 7 * 100
    assert summary_value(mr, "path_length", "astar") == pytest.approx(expected)
    assert expected == pytest.approx(1.8332, abs=1e-4)

    rm = paper.recompute_summary(wide, "ratio_of_means")
    # sums: modified 18+35+26+17+58+29+54 = 237, previous 236, A* 18+34+26+16+57+29+53 = 233
    assert summary_value(rm, "path_length", "previous_improved") == pytest.approx(
        (237 / 236 - 1) * 100)
    assert summary_value(rm, "path_length", "astar") == pytest.approx((237 / 233 - 1) * 100)


def test_recompute_traversed_on_thesis_tables():
    wide = paper.chapter5_wide()
    rm = paper.recompute_summary(wide, "ratio_of_means")
    # sums: modified 131+406+130+58+745+64+754 = 2288, A* 388+1466+260+79+1593+88+2013 = 5887,
    # previous 222+649+146+67+892+74+1055 = 3105
    # -61.13
    assert summary_value(rm, "traversed", "astar") == pytest.approx((2288 / 5887 - 1) * 100)
    assert summary_value(rm, "traversed", "previous_improved") == pytest.approx(
        (2288 / 3105 - 1) * 100)
    mr = paper.recompute_summary(wide, "mean_of_ratios")
    ratios = [131 / 222, 406 / 649, 130 / 146, 58 / 67, 745 / 892, 64 / 74, 754 / 1055]
    expected = (np.mean(ratios) - 1) * 100  # -23.05 %, the thesis claims -8.82 %
    assert summary_value(mr, "traversed", "previous_improved") == pytest.approx(expected)
    assert expected == pytest.approx(-23.05, abs=0.01)


def test_recompute_time_on_thesis_tables_with_and_without_typos():
    # With both likely typos corrected, modified/A* - 1 per test (units of 1e-7 s):
    # 131/139, 141/247, 113/126, 106/108, 175/259, 106/109, 175/301
    ratios = [131 / 139, 141 / 247, 113 / 126, 106 / 108, 175 / 259, 106 / 109, 175 / 301]
    expected = (np.mean(ratios) - 1) * 100  # -19.70 %, near the claimed -19.49 %
    corr = paper.recompute_summary(paper.chapter5_wide(corrected=True), "mean_of_ratios")
    assert summary_value(corr, "time", "astar") == pytest.approx(expected)
    assert expected == pytest.approx(-19.70, abs=0.01)
    # As printed, Test 1's 0.00000131 alone gives (1.31/13.9 - 1) = -90.6 % for that test
    raw = paper.recompute_summary(paper.chapter5_wide(), "mean_of_ratios")
    ratios_raw = [1.31 / 13.9, 141 / 247, 113 / 126, 106 / 108, 175 / 2590, 106 / 109, 175 / 301]
    assert summary_value(raw, "time", "astar") == pytest.approx((np.mean(ratios_raw) - 1) * 100)
    # vs previous (corrected): 131/122, 141/165, 113/115, 106/107, 175/189, 106/107, 175/206
    ratios_prev = [131 / 122, 141 / 165, 113 / 115, 106 / 107, 175 / 189, 106 / 107, 175 / 206]
    assert summary_value(corr, "time", "previous_improved") == pytest.approx(
        (np.mean(ratios_prev) - 1) * 100
    )  # -4.75 %, the thesis claims -6.82 %


def test_recompute_summary_accepts_package_names_and_keys():
    wide = paper.chapter5_wide()
    ours = wide.drop(columns=["algorithm"])  # only package names (improved_astar, ...)
    a = paper.recompute_summary(wide, ["mean_of_ratios", "ratio_of_means", "mean_difference"])
    b = paper.recompute_summary(ours, ["mean_of_ratios", "ratio_of_means", "mean_difference"])
    pd.testing.assert_frame_equal(a, b)
    assert len(a) == 3 * 3 * 2 and set(a.n) == {7}
    # many maps per test: pairing by (test, seed); two identical seeds give the same means
    two = pd.concat([ours.assign(seed=0), ours.assign(seed=1)])
    c = paper.recompute_summary(two, "mean_of_ratios", by=("test", "seed"))
    assert np.allclose(c.value, a[a.method == "mean_of_ratios"].value) and set(c.n) == {14}
    with pytest.raises(ValueError, match="repeat"):
        paper.recompute_summary(two, "mean_of_ratios")  # by=("test",) is not unique here
    with pytest.raises(ValueError, match="unknown method"):
        paper.recompute_summary(wide, "median")


# --- §4.3 worked example ---------------------------------------------------------------------


def test_worked_example_grid():
    ex = paper.worked_example_grid()
    grid = ex["grid"]
    assert grid.shape == (5, 5) and grid.dtype == bool
    # printed 1-based: start (2,1), goal (5,3), obstacles (1,3), (2,2), (3,3)
    assert ex["start"] == (1, 0) and ex["goal"] == (4, 2)
    assert sorted(map(tuple, np.argwhere(grid).tolist())) == [(0, 2), (1, 1), (2, 2)]
    assert not grid[ex["start"]] and not grid[ex["goal"]]
    path = ex["path"]
    assert path[0] == ex["start"] and path[-1] == ex["goal"] and len(path) - 1 == 3
    assert all(chebyshev(a, b) == 1 and not grid[b] for a, b in zip(path, path[1:]))
    # (3,2) -> (2,3) in the printed 1-based terms passes between two obstacles: corner cutting
    assert grid[1, 1] and grid[2, 2] and not grid[1, 2]


def test_worked_example_f_values_match_grid():
    ex = paper.worked_example_grid()
    grid, start, goal = ex["grid"], ex["start"], ex["goal"]
    table = paper.worked_example()
    assert list(table.groupby("step").size()) == [1, 4, 8]
    g_of = {start: 0}  # 0-based cell -> g, from the printed entries
    for row in table.itertuples():
        cell = (row.cell_row - 1, row.cell_col - 1)  # printed 1-based -> 0-based
        assert not grid[cell]
        assert row.f == row.g + row.h + row.h_parent  # f = g + h + h(p), §4.1 formula (4)
        assert row.h == manhattan(cell, goal)
        if pd.isna(row.parent_row):
            assert cell == start and row.g == 0 and row.h_parent == 0
            continue
        parent = (row.parent_row - 1, row.parent_col - 1)
        assert chebyshev(cell, parent) == 1  # a neighbour, diagonals included
        assert row.h_parent == manhattan(parent, goal)
        assert row.g == g_of[parent] + 1  # unit step cost, diagonals too
        g_of.setdefault(cell, row.g)
    # e.g. the start: h(2,1) = |5-2| + |3-1| = 5; (4,3): f = 2 + 1 + 3 = 6
    assert manhattan(start, goal) == 5
    for _, lst in table.groupby("step"):
        assert list(lst.order) == list(range(1, len(lst) + 1))
        assert lst.f.is_monotonic_increasing  # printed in increasing order of f
    # step 1 holds exactly the free neighbours of the start
    step1 = {(r - 1, c - 1) for r, c in table.loc[table.step == 1, ["cell_row", "cell_col"]].values}
    free_nbrs = {
        (start[0] + dr, start[1] + dc)
        for dr in (-1, 0, 1)
        for dc in (-1, 0, 1)
        if (dr, dc) != (0, 0)
        and 0 <= start[0] + dr < 5
        and 0 <= start[1] + dc < 5
        and not grid[start[0] + dr, start[1] + dc]
    }
    assert step1 == free_nbrs
    # the step-2 list repeats the popped (3,2) (printed 1-based), flagged in the note
    repeat = table[(table.step == 2) & (table.cell_row == 3) & (table.cell_col == 2)]
    assert len(repeat) == 1 and "popped" in repeat.note.item()


# --- Figures 4.6 / 4.7 -----------------------------------------------------------------------


def test_figures():
    fig = paper.figures()
    assert list(fig.figure) == ["4.6", "4.7"]
    assert list(fig.traversed) == [222, 131]
    assert list(fig.package_algorithm) == ["improved_astar", "modified_astar"]
    assert (fig[["start_row", "start_col", "goal_row", "goal_col"]].values == [1, 8, 20, 20]).all()
    # the same counts as Chapter 5 Test 1
    ch5 = paper.chapter5()
    assert value(ch5, 1, "previous_improved", "traversed") == 222
    assert value(ch5, 1, "modified", "traversed") == 131


def _min_moves(grid, start, goal):
    """Breadth-first search, 8 neighbours, corners cut (thesis conventions)."""
    dist = {start: 0}
    queue = deque([start])
    while queue:
        r, c = queue.popleft()
        for dr in (-1, 0, 1):
            for dc in (-1, 0, 1):
                n = (r + dr, c + dc)
                inside = 0 <= n[0] < grid.shape[0] and 0 <= n[1] < grid.shape[1]
                if inside and n not in dist and not grid[n]:
                    dist[n] = dist[(r, c)] + 1
                    queue.append(n)
    return dist.get(goal)


def test_fig46_map():
    m = paper.fig46_map()
    grid, legible = m["grid"], m["legible"]
    assert grid.shape == legible.shape == (20, 20) and grid.dtype == legible.dtype == bool
    fig = paper.figures().iloc[0]
    assert m["start"] == (fig.start_row - 1, fig.start_col - 1) == (0, 7)
    assert m["goal"] == (fig.goal_row - 1, fig.goal_col - 1) == (19, 19)
    assert not grid[m["start"]] and not grid[m["goal"]]
    assert int(grid.sum()) == 12 and grid.mean() == 0.03  # Test 1 density 3 % of 400
    assert int(legible.sum()) == 11 and not (legible & ~grid).any()
    assert [tuple(c) for c in np.argwhere(grid & ~legible).tolist()] == [(3, 18)]  # guessed
    # the wall read from the OCR: column 19 (1-based), rows 13-20, left of the goal
    assert grid[12:20, 18].all()
    # Test 1 prints path length 18 for all three; the shortest path here is 19 moves
    # (the "moves - 1" reading, see test_path_lengths_against_move_minimum)
    assert _min_moves(grid, m["start"], m["goal"]) == 19


def test_missing_data_dir_has_clear_error(tmp_path, monkeypatch):
    monkeypatch.setattr(paper, "DATA_DIR", tmp_path)
    with pytest.raises(FileNotFoundError, match="ships with the package.*reinstall"):
        paper.chapter5()
    with pytest.raises(FileNotFoundError, match="ships with the package.*reinstall"):
        paper.fig46_map()


def test_transcriptions_are_package_data():
    """The files live inside the package (so a wheel carries them), and pyproject.toml
    declares every folder of them as package data."""
    import tomllib

    root = Path(ast.__file__).resolve().parent
    assert paper.DATA_DIR.resolve().is_relative_to(root)
    pyproject = Path(__file__).resolve().parents[1] / "pyproject.toml"
    declared = tomllib.loads(pyproject.read_text())["tool"]["setuptools"]["package-data"]
    globs = declared["astar_study.study"]
    for sub in sorted(p for p in paper.DATA_DIR.iterdir() if p.is_dir()):
        assert f"data/{sub.name}/*" in globs, sub.name
