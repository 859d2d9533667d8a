"""astar_study.study.worked_example: the open list rebuilt from a trace, step by step, and
set beside the lists printed in thesis §4.3 (also in
astar_study/study/data/paper/worked_example.csv).

Besides the thesis's own numbers, the rebuilt order is checked against the kernel's: the
head of each list is the next cell the search pops, on seeded random maps.
"""

import pandas as pd
import pytest

import astar_study as ast
from astar_study.errors import TraceError
from astar_study.study.worked_example import compare_open_list, open_list_after_steps

THESIS_ALGS = ["astar", "improved_astar", "modified_astar"]


def test_open_lists_reproduce_the_worked_example(example_result):
    lists = open_list_after_steps(example_result, one_based=True)
    assert len(lists) == example_result.expanded + 1 == 4
    start = lists[0]
    assert start[["row", "col", "g", "h", "h_parent", "f"]].values.tolist() == [[2, 1, 0, 5, 0, 5]]
    assert start.parent_row.isna().all()
    step1 = lists[1]
    assert step1.f.tolist() == [9, 10, 11, 12]
    assert list(zip(step1.row, step1.col)) == [(3, 2), (3, 1), (1, 2), (1, 1)]
    assert list(zip(step1.parent_row, step1.parent_col)) == [(2, 1)] * 4
    step2 = lists[2]
    assert step2.f.tolist() == [6, 7, 8, 8, 10, 11, 12]  # new ones, then the older ones
    assert list(zip(step2.row, step2.col))[:2] == [(4, 3), (4, 2)]
    assert set(list(zip(step2.row, step2.col))[2:4]) == {(4, 1), (2, 3)}
    assert (step2.g.tolist(), step2.h_parent.tolist()) == (
        [2, 2, 2, 2, 1, 1, 1], [3, 3, 3, 3, 5, 5, 5])
    assert step2.position.tolist() == list(range(1, 8))


def test_open_lists_against_the_printed_tables(example_result):
    printed = ast.paper.worked_example()
    lists = open_list_after_steps(example_result, one_based=True)
    for step in (0, 1):
        table = compare_open_list(lists[step], printed[printed.step == step])
        assert (table.match == "match").all(), table
    table = compare_open_list(lists[2], printed[printed.step == 2]).set_index("cell")
    # the thesis repeats the popped (3,2); FIFO puts (2,3) before (4,1), the thesis after
    assert table.loc["(3,2)", "match"] == "only in thesis"
    assert table.loc["(4,1)", "match"] == table.loc["(2,3)", "match"] == "match, order differs"
    others = table.drop(index=["(3,2)", "(4,1)", "(2,3)"])
    assert (others.match == "match").all()
    assert table.loc["(4,3)", "our_f"] == table.loc["(4,3)", "thesis_f"] == 6


def test_lifo_ties_give_the_printed_order(example):
    res = ast.search(example["grid"], example["start"], example["goal"], "improved_astar",
                     ast.THESIS.replace(tie_break="lifo"), trace=True)
    printed = ast.paper.worked_example()
    table = compare_open_list(open_list_after_steps(res, one_based=True)[2],
                                  printed[printed.step == 2])
    assert sorted(table.match.unique()) == ["match", "only in thesis"]


def test_compare_open_list_reports_mismatch_and_extra(example_result):
    printed = ast.paper.worked_example()
    step1 = printed[printed.step == 1].copy()
    step1.loc[step1.index[0], "f"] = 99
    step1 = step1.iloc[:3]  # drop (1,1): then it is only in ours
    table = compare_open_list(open_list_after_steps(example_result, one_based=True)[1],
                                  step1).set_index("cell")
    assert table.loc["(3,2)", "match"] == "mismatch: f"
    assert table.loc["(1,1)", "match"] == "only in ours"


@pytest.mark.parametrize("tie", ["fifo", "lifo", "larger_g", "smaller_h"])
@pytest.mark.parametrize("alg", THESIS_ALGS)
def test_open_list_head_is_the_next_pop(alg, tie):
    """The rebuilt order is the kernel's: the head of list k is the (k+1)-th cell popped."""
    conv = ast.THESIS.replace(tie_break=tie)
    for seed in range(6):
        m = ast.random_grid((10, 12), 0.2, seed=seed)
        res = ast.search(m.grid, m.start, m.goal, alg, conv, trace=True)
        lists = open_list_after_steps(res)
        pops = res.trace[res.trace.event == "pop"]
        assert len(lists) == len(pops) + 1
        for k, pop in enumerate(pops.itertuples()):
            head = lists[k].iloc[0]
            assert (head.row, head.col, head.f) == (pop.row, pop.col, pop.f)
        assert all(lst.f.is_monotonic_increasing for lst in lists)


def test_open_list_updates_replace_entries(example):
    """compare='f' (the literal reading) re-parents (3,1) at step 2: one entry, f 10 -> 9."""
    res = ast.search(example["grid"], example["start"], example["goal"], "improved_astar",
                     trace=True, compare="f", reopen=False)
    step2 = open_list_after_steps(res, one_based=True)[2].set_index(["row", "col"])
    assert step2.index.is_unique
    entry = step2.loc[(3, 1)]
    assert (entry.event, entry.parent_row, entry.parent_col, entry.g, entry.f) == (
        "update", 3, 2, 2, 9)


def test_open_list_errors(example):
    res = ast.search(example["grid"], example["start"], example["goal"], "astar")
    with pytest.raises(TraceError):
        open_list_after_steps(res)
    with pytest.raises(ast.AstarStudyError, match="tie_break"):
        open_list_after_steps(pd.DataFrame(columns=["event", "row", "col"]), "random")
