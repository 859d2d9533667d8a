"""The worked example of thesis §4.3 (docs/thesis_reading.md, "The worked example"), an exact test.

5 x 5 grid, 1-based (row, col): start (2,1), goal (5,3), obstacles (1,3), (2,2), (3,3).
Previous improved A* (w = 1) under THESIS: 8 neighbours, unit steps, Manhattan h, corner
cutting allowed, goal on generation. The open list is rebuilt from the trace: after each
expansion (a 'pop' and the events that follow it) it holds every cell pushed, updated or
reopened and not popped since, at its latest f.
"""

from __future__ import annotations

import numpy as np
import pytest

import astar_study as ast
from invariants import check_result, check_trace

# --- the thesis's numbers, 1-based (row, col) as printed --------------------------------
START_1B, GOAL_1B = (2, 1), (5, 3)
OBSTACLES_1B = [(1, 3), (2, 2), (3, 3)]

# (cell, g, h, h(parent), f) after each step, in the thesis's printed order.
STEP0 = [((2, 1), 0, 5, 0, 5)]
STEP1 = [
    ((3, 2), 1, 3, 5, 9),
    ((3, 1), 1, 4, 5, 10),
    ((1, 2), 1, 5, 5, 11),
    ((1, 1), 1, 6, 5, 12),
]
STEP2_NEW = [
    ((4, 3), 2, 1, 3, 6),
    ((4, 2), 2, 2, 3, 7),
    ((4, 1), 2, 3, 3, 8),
    ((2, 3), 2, 3, 3, 8),
]
# The thesis's step-2 list also repeats (3,2) 9, already popped (a typo: see
# study/data/paper/worked_example.csv); the older entries stay as in step 1.
STEP2 = STEP2_NEW + STEP1[1:]
PATH_1B = [(2, 1), (3, 2), (4, 3), (5, 3)]


def to0(cell):
    return (cell[0] - 1, cell[1] - 1)


def to1(cell):
    return (int(cell[0]) + 1, int(cell[1]) + 1)


@pytest.fixture(scope="module")
def example():
    grid = np.zeros((5, 5), dtype=bool)
    for cell in OBSTACLES_1B:
        grid[to0(cell)] = True
    return grid, to0(START_1B), to0(GOAL_1B)


def open_lists(trace):
    """The open list (1-based cell -> trace row) before the first pop and after each
    expansion, rebuilt from push / update / reopen / pop events."""
    snapshots = []
    current = {}
    for row in trace.itertuples(index=False):
        cell = (row.row + 1, row.col + 1)
        if row.event in ("push", "update", "reopen"):
            current[cell] = row
        elif row.event == "pop":
            snapshots.append(dict(current))  # the list the pop chose from
            del current[cell]
    snapshots.append(dict(current))
    # snapshots[k] = open list just before the (k+1)-th pop = after step k.
    return snapshots


def events_of_step(trace, k):
    """The k-th expansion (1-based): its 'pop' row and the events up to the next pop."""
    pops = np.flatnonzero(trace["event"].to_numpy() == "pop")
    end = pops[k] if k < len(pops) else len(trace)
    return trace.iloc[pops[k - 1] : end]


def as_table(snapshot):
    """[(cell, g, h, h_parent, f)] sorted by f (stable on cell order for ties)."""
    rows = [
        (cell, int(r.g), int(r.h), int(r.h_parent), int(r.f))
        for cell, r in snapshot.items()
    ]
    return sorted(rows, key=lambda t: (t[4], t[0]))


def expected(table):
    return sorted(table, key=lambda t: (t[4], t[0]))


@pytest.fixture(scope="module")
def thesis_run(example):
    grid, start, goal = example
    res = ast.search(grid, start, goal, "improved_astar", ast.THESIS, trace=True)
    return res, open_lists(res.trace)


def test_step0_start_has_f5(thesis_run):
    _, lists = thesis_run
    assert as_table(lists[0]) == expected(STEP0)


def test_step1_open_list(thesis_run):
    _, lists = thesis_run
    assert as_table(lists[1]) == expected(STEP1)
    # the printed order is the order by f: no ties in step 1
    assert [t[0] for t in as_table(lists[1])] == [t[0] for t in STEP1]


def test_step2_open_list(thesis_run):
    _, lists = thesis_run
    table = as_table(lists[2])
    assert table == expected(STEP2)
    assert [t[4] for t in table] == [6, 7, 8, 8, 10, 11, 12]
    new = [t for t in table if t[1] == 2]
    assert sorted(new) == sorted(STEP2_NEW)  # the four new cells, f = 6, 7, 8, 8


def test_step2_tie_order_is_fifo(thesis_run):
    """(2,3) and (4,1) tie at f = 8. Neighbours are scanned row-major, so (2,3) (offset
    (-1,+1)) is pushed before (4,1) (offset (+1,-1)); with FIFO ties (2,3) pops first.
    The thesis prints (4,1) first: its order among equal f is not recoverable."""
    res, _ = thesis_run
    pushes = res.trace[res.trace["event"] == "push"]
    order = [to1((r.row, r.col)) for r in pushes.itertuples()]
    assert order.index((2, 3)) < order.index((4, 1))


def test_pops_follow_the_thesis(thesis_run):
    res, _ = thesis_run
    pops = [to1((r.row, r.col)) for r in res.trace.itertuples() if r.event == "pop"]
    assert pops == [(2, 1), (3, 2), (4, 3)]  # step 3 expands (4,3) and generates the goal


def test_goal_found_on_generation_with_thesis_path(thesis_run, example):
    res, _ = thesis_run
    grid, start, goal = example
    assert res.found
    assert [to1(p) for p in res.path] == PATH_1B
    assert res.moves == 3 and res.cost == 3.0
    assert res.length == pytest.approx(1 + 2 * np.sqrt(2))
    last = res.trace.iloc[-1]
    assert last["event"] == "goal" and to1((last["row"], last["col"])) == GOAL_1B
    assert to1((last["parent_row"], last["parent_col"])) == (4, 3)
    assert last["g"] == 3 and last["h"] == 0 and last["h_parent"] == 1 and last["f"] == 4
    assert res.expanded == 3  # (2,1), (3,2), (4,3)
    assert (res.generated, res.pushes, res.reopened) == (13, 13, 0)
    check_result(res, grid, start, goal, ast.THESIS)
    check_trace(res)


def test_corner_cut_between_obstacles(thesis_run):
    """(3,2) -> (2,3) passes between the obstacles (2,2) and (3,3): THESIS allows it."""
    res, _ = thesis_run
    row = res.trace[(res.trace["row"] == 1) & (res.trace["col"] == 2)].iloc[0]
    assert row["event"] == "push"
    assert to1((row["parent_row"], row["parent_col"])) == (3, 2)


@pytest.mark.parametrize("corner", ["if_one_free", "never"])
def test_no_squeeze_without_corner_cutting(example, corner):
    """Without corner cutting (2,3) is never a child of (3,2): both (2,2) and (3,3) are
    obstacles, so neither 'if_one_free' nor 'never' allows the move. (Under 'never' the
    start cannot even step diagonally to (3,2): (2,2) is an obstacle.)"""
    grid, start, goal = example
    conv = ast.THESIS.replace(corner_cutting=corner)
    res = ast.search(grid, start, goal, "improved_astar", conv, trace=True)
    moves = {
        (to1((r.parent_row, r.parent_col)), to1((r.row, r.col)))
        for r in res.trace.itertuples()
        if r.parent_row >= 0
    }
    assert ((3, 2), (2, 3)) not in moves
    assert ((2, 1), (3, 2)) in moves if corner == "if_one_free" else ((2, 1), (3, 2)) not in moves
    check_result(res, grid, start, goal, conv)


def test_compare_f_changes_step2(example):
    """Read literally ("compare the value of Y"), entries are compared on f: from (3,2),
    (3,1) has g = 2, h = 4, h(p) = 3, f = 9 < 10, so it is 'improved' to f = 9 via (3,2)
    although its g got worse. The thesis's table keeps (3,1) at 10: it follows compare='g'.

    compare='f' with re-opening (the default) makes a parent cycle on this very example
    ((3,2) is re-opened as a child of its own child (4,3)), so it raises SearchError; the
    step-2 list does not depend on re-opening, so it is read with reopen=False.
    """
    grid, start, goal = example
    with pytest.raises(ast.SearchError, match="parent pointers form a cycle"):
        ast.search(grid, start, goal, "improved_astar", ast.THESIS, compare="f")
    res = ast.search(
        grid, start, goal, "improved_astar", ast.THESIS, trace=True, compare="f", reopen=False
    )
    lists = open_lists(res.trace)
    assert as_table(lists[1]) == expected(STEP1)  # step 1 is the same
    table = dict((t[0], t) for t in as_table(lists[2]))
    assert table[(3, 1)] == ((3, 1), 2, 4, 3, 9)
    assert as_table(lists[2]) != expected(STEP2)
    upd = res.trace[res.trace["event"] == "update"].iloc[0]
    assert to1((upd["row"], upd["col"])) == (3, 1)
    assert to1((upd["parent_row"], upd["parent_col"])) == (3, 2)
    # with compare='g' there is no update at all in the example
    res_g = ast.search(grid, start, goal, "improved_astar", ast.THESIS, trace=True)
    assert (res_g.trace["event"] == "update").sum() == 0


def test_trace_values_of_every_push(thesis_run):
    """f = g + h + h(parent) (w = 1, V = 0) on every push of the example."""
    res, _ = thesis_run
    tr = res.trace
    assert (tr["V"] == 0).all()
    assert np.array_equal(tr["f"], tr["g"] + tr["h"] + tr["h_parent"])


def test_modified_astar_penalty_on_the_example(example):
    """Modified A*: V = h(x) / h(start) * rows * cols on every new child but P, the free
    not-closed neighbour of smallest h. Step 1: x = start, V = 5/5 * 25 = 25, P = (3,2).
    Step 2: x = (3,2), h = 3, V = 3/5 * 25 = 15, P = (4,3) (h = 1)."""
    grid, start, goal = example
    res = ast.search(grid, start, goal, "modified_astar", ast.THESIS, trace=True)
    lists = open_lists(res.trace)
    step1 = {c: (int(r.V), int(r.f)) for c, r in lists[1].items()}
    assert step1 == {(3, 2): (0, 9), (3, 1): (25, 35), (1, 2): (25, 36), (1, 1): (25, 37)}
    pushes2 = events_of_step(res.trace, 2).iloc[1:]  # the pushes of step 2
    assert (pushes2["event"] == "push").all()
    step2 = {to1((r.row, r.col)): (r.V, r.f) for r in pushes2.itertuples()}
    assert step2 == {(2, 3): (15, 23), (4, 1): (15, 23), (4, 2): (15, 22), (4, 3): (0, 6)}
    assert [to1(p) for p in res.path] == PATH_1B


def test_thesis_example_data_file_agrees():
    """The package's transcription of the printed open lists (study/data/paper/
    worked_example.csv) holds the same numbers as this file."""
    import pandas as pd

    from astar_study.study import paper

    df = pd.read_csv(paper.data_file("paper", "worked_example.csv"))
    needed = {"step", "cell_row", "cell_col", "g", "h", "h_parent", "f", "note"}
    assert needed <= set(df.columns), list(df.columns)
    for step, table in ((1, STEP1), (2, STEP2_NEW + STEP1[1:])):
        rows = df[(df["step"] == step) & ~df["note"].fillna("").str.startswith("repeated")]
        got = sorted(
            ((int(r.cell_row), int(r.cell_col)), int(r.g), int(r.h), int(r.h_parent), int(r.f))
            for r in rows.itertuples()
        )
        assert got == sorted(table)


def test_parent_cycle_keeps_the_partial_trace():
    """compare='f' with re-opening cycles on the §4.3 example itself; the error carries
    the event log up to the failure, with the re-open that made the cycle."""
    import astar_study as ast

    grid = np.zeros((5, 5), bool)
    for r, c in [(1, 3), (2, 2), (3, 3)]:
        grid[r - 1, c - 1] = True
    with pytest.raises(ast.SearchError, match="cycle") as info:
        ast.search(grid, (1, 0), (4, 2), "improved_astar", "thesis", trace=True, compare="f")
    tr = info.value.trace
    assert tr is not None and (tr["event"] == "reopen").any()
    assert tr["event"].iloc[-1] == "goal"
    with pytest.raises(ast.SearchError) as info:
        ast.search(grid, (1, 0), (4, 2), "improved_astar", "thesis", compare="f")
    assert info.value.trace is None
