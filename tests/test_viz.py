"""astar_study.viz: traced cell sets, the text rendering, and the figures and animation
built on them.

The worked-example numbers are the thesis's §4.3 open lists (also in study/data/paper); the
other checks are invariants against the search's own counts on seeded random maps.
"""

import gc
import warnings

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
import pytest  # noqa: E402

import astar_study as ast  # noqa: E402
from astar_study import viz  # noqa: E402
from astar_study.errors import TraceError  # noqa: E402

pytestmark = pytest.mark.filterwarnings("ignore:Animation was deleted without rendering")

THESIS_ALGS = ["astar", "improved_astar", "modified_astar"]


@pytest.fixture(autouse=True)
def close_figures():
    yield
    plt.close("all")


@pytest.fixture
def collect_animations():
    yield
    with warnings.catch_warnings():  # animations not rendered in a test are collected here
        warnings.filterwarnings("ignore", "Animation was deleted without rendering")
        gc.collect()


def random_results():
    """Traced searches on seeded random maps: (grid, result) pairs, several variants."""
    out = []
    for seed in range(12):
        m = ast.random_grid((9 + seed % 5, 11 + seed % 4), 0.25, seed=seed)
        for alg in THESIS_ALGS + ["dijkstra"]:
            for conv in ("thesis", "movingai"):
                out.append((m, alg, conv, ast.search(m.grid, m.start, m.goal, alg, conv,
                                                     trace=True)))
    return out


RANDOM = random_results()


# --- cell_sets -----------------------------------------------------------------------------


def test_cell_sets_needs_a_trace(example):
    res = ast.search(example["grid"], example["start"], example["goal"], "astar")
    with pytest.raises(TraceError, match="trace=True"):
        viz.cell_sets(res, example["grid"].shape)
    assert issubclass(TraceError, ast.AstarStudyError)
    assert issubclass(TraceError, ValueError)
    with pytest.raises(TraceError, match="SearchResult"):
        viz.cell_sets([1, 2], (5, 5))


def test_cell_sets_worked_example(example, example_result):
    sets = viz.cell_sets(example_result, example["grid"])  # a grid is accepted as shape
    expanded = {tuple(c) for c in np.argwhere(sets["expanded"])}
    # expanded: (2,1), (3,2), (4,3) 1-based, the thesis's three current cells
    assert expanded == {(1, 0), (2, 1), (3, 2)}
    assert int(sets["generated"].sum()) == example_result.generated == 13
    assert {tuple(c) for c in np.argwhere(sets["path"])} == set(example["path"])
    assert not (sets["generated"] & example["grid"]).any()
    with pytest.raises(ast.AstarStudyError, match="outside"):
        viz.cell_sets(example_result, (3, 3))


@pytest.mark.parametrize("case", range(len(RANDOM)))
def test_cell_sets_equal_the_counts(case):
    m, alg, conv, res = RANDOM[case]
    sets = viz.cell_sets(res, m.grid.shape)
    assert int(sets["generated"].sum()) == res.generated
    if res.reopened == 0:
        assert int(sets["expanded"].sum()) == res.expanded
    else:
        assert int(sets["expanded"].sum()) <= res.expanded
    assert int(sets["reopened"].sum()) <= res.reopened
    # every generated cell is either in the open list or closed at the end, never both
    assert not (sets["open"] & sets["closed"]).any()
    np.testing.assert_array_equal(sets["open"] | sets["closed"], sets["generated"])
    assert not (sets["generated"] & m.grid).any()
    assert int(sets["path"].sum()) == (res.moves + 1 if res.found else 0)


def test_cell_sets_by_step(example, example_result):
    counts = [(int(s["closed"].sum()), int(s["open"].sum()), int(s["generated"].sum()))
              for s in (viz.cell_sets(example_result, (5, 5), steps=k) for k in range(5))]
    # step 0: the start; step 1: +4 children; step 2: +4; step 3: +4 (goal among them)
    assert counts == [(0, 1, 1), (1, 4, 5), (2, 7, 9), (3, 10, 13), (3, 10, 13)]
    with pytest.raises(ast.AstarStudyError, match="steps"):
        viz.cell_sets(example_result, (5, 5), steps=-1)


# --- render_text ---------------------------------------------------------------------------


def test_render_text_worked_example(example, example_result):
    sets = viz.cell_sets(example_result, example["grid"])
    text = viz.render_text(example["grid"], example["start"], example["goal"],
                           path=example_result.path, traversed=sets["generated"])
    # 1-based: obstacles (1,3), (2,2), (3,3); S (2,1); G (5,3); every generated cell '*'
    assert text == "\n".join([
        "**#..",
        "S#*..",
        "**#*.",
        "****.",  # (4,3)'s children stop at the goal: (5,4) is never generated
        ".*G..",
    ])
    only_path = viz.render_text(example["grid"], example["start"], example["goal"],
                                path=example_result.path)
    assert only_path.splitlines() == ["..#..", "S#...", ".*#..", "..*..", "..G.."]


def test_render_text_precedence_and_options():
    grid = np.zeros((3, 4), bool)
    grid[1, 1] = True
    traversed = np.ones((3, 4), bool)  # includes the obstacle, S and G: they win
    text = viz.render_text(grid, (0, 0), (2, 3), path=[(0, 0), (1, 2), (2, 3)],
                           traversed=traversed, path_mark="o")
    assert text.split("\n") == ["S***", "*#o*", "***G"]
    assert viz.render_text(grid, (0, 0), (2, 3), traversed=[(0, 1), (2, 2)], sep=" ") == (
        "S * . .\n. # . .\n. . * G"
    )
    assert not text.endswith("\n")
    with pytest.raises(ast.EndpointError):
        viz.render_text(grid, (1, 1), (2, 3))
    with pytest.raises(ast.AstarStudyError, match="outside"):
        viz.render_text(grid, (0, 0), (2, 3), traversed=[(5, 5)])
    with pytest.raises(ast.AstarStudyError, match="one character"):
        viz.render_text(grid, (0, 0), (2, 3), path_mark="**")


def test_render_text_reconstructed_map_round_trip():
    m = ast.paper.fig46_map()
    text = viz.render_text(m["grid"], m["start"], m["goal"])
    rows = text.splitlines()
    assert len(rows) == 20 and {len(r) for r in rows} == {20}
    assert rows[0][7] == "S" and rows[19][19] == "G"
    assert text.count("#") == int(m["grid"].sum()) == 12


# --- figures -------------------------------------------------------------------------------


def test_plot_grid_draws_the_classes(example, example_result):
    sets = viz.cell_sets(example_result, example["grid"])
    ax = viz.plot_grid(example["grid"], example["start"], example["goal"],
                       path=example_result.path, expanded=sets["expanded"],
                       generated=sets["generated"], title="t", one_based_ticks=True,
                       legend=True)
    assert isinstance(ax, matplotlib.axes.Axes)
    codes = np.asarray(ax.images[0].get_array())
    np.testing.assert_array_equal(codes == 3, example["grid"])
    np.testing.assert_array_equal(codes == 2, sets["expanded"])
    np.testing.assert_array_equal(codes == 1, sets["generated"] & ~sets["expanded"])
    labels = [t.get_text() for t in ax.get_xticklabels()]
    assert labels[0] == "1" and labels[-1] == "5"
    path_line = [ln for ln in ax.lines if len(ln.get_xdata()) == len(example_result.path)]
    assert path_line, "the path is drawn"
    assert ax.get_title() == "t" and ax.get_legend() is not None
    fig, own = plt.subplots()
    assert viz.plot_grid(example["grid"], example["start"], example["goal"], ax=own) is own


def test_plot_traversed_panels_and_titles():
    m = ast.paper.fig46_map()
    results = {a: ast.search(m["grid"], m["start"], m["goal"], a, trace=True)
               for a in THESIS_ALGS}
    thesis = {"astar": 388, "improved_astar": 222}
    fig = viz.plot_traversed(m["grid"], m["start"], m["goal"], results, "generated", thesis)
    assert isinstance(fig, matplotlib.figure.Figure)
    assert len(fig.axes) == 3
    for ax, (label, res) in zip(fig.axes, results.items()):
        title = ax.get_title()
        assert label in title
        assert f"expanded {res.expanded}" in title and f"pushes {res.pushes}" in title
        assert ("thesis" in title) == (label in thesis)
    assert f"thesis 388 vs our generated {results['astar'].generated}" in fig.axes[0].get_title()
    with pytest.raises(ast.AstarStudyError, match="metric"):
        viz.plot_traversed(m["grid"], m["start"], m["goal"], results, "time")
    with pytest.raises(TraceError):
        viz.plot_traversed(m["grid"], m["start"], m["goal"],
                           {"a": ast.search(m["grid"], m["start"], m["goal"])})


def test_plot_steps(example, example_result):
    fig = viz.plot_steps(example["grid"], example["start"], example["goal"], example_result)
    assert len(fig.axes) == example_result.expanded + 1
    assert fig.axes[1].get_title() == "step 1: expand (2,1)"
    fig = viz.plot_steps(example["grid"], example["start"], example["goal"], example_result,
                         steps=[0, 2])
    assert len(fig.axes) == 2
    with pytest.raises(ast.AstarStudyError, match="steps"):
        viz.plot_steps(example["grid"], example["start"], example["goal"], example_result,
                       steps=[9])


def test_plot_count_distribution():
    inst = ast.random_instances((12, 12), 0.1, range(8), start=(0, 3), goal=(11, 11))
    df = ast.run_experiment(inst, THESIS_ALGS, timing=False, optimum=False, progress=False)
    fig = viz.plot_count_distribution(df, thesis_counts={"astar": 500})
    assert len(fig.axes) == 9
    lo, hi = fig.axes[0].get_xlim()
    assert lo < 500 < hi  # the thesis's value is in view
    fig = viz.plot_count_distribution(df, metrics=["expanded"], algorithms=["astar"])
    assert len(fig.axes) == 1
    heights = sum(p.get_height() for p in fig.axes[0].patches)
    assert heights == 8  # every map in one histogram
    both = pd.concat([df.assign(conventions="thesis"), df.assign(conventions="other")])
    fig = viz.plot_count_distribution(both, ["expanded"], ["astar"], by="conventions")
    assert sum(p.get_height() for p in fig.axes[0].patches) == 16
    assert len(fig.axes[0].get_legend().get_texts()) == 2
    with pytest.raises(ast.AstarStudyError, match="columns"):
        viz.plot_count_distribution(df, metrics=["nope"])


def test_draw_search():
    m = ast.random_grid((15, 15), 0.2, seed=2, solvable=True)
    ax, res = viz.draw_search(m.grid, m.start, m.goal, "modified_astar", "thesis",
                              penalty_scale=0.5)
    assert res.found and f"expanded {res.expanded}" in ax.get_title()
    np.testing.assert_array_equal(np.asarray(ax.images[0].get_array()) == 2,
                                  viz.cell_sets(res, m.grid)["expanded"])


# --- animation -----------------------------------------------------------------------------


def test_animation_frames(collect_animations):
    m = ast.paper.fig46_map()
    res = ast.search(m["grid"], m["start"], m["goal"], "modified_astar", "movingai")
    anim = viz.animate_search(m["grid"], m["start"], m["goal"], "modified_astar",
                              "movingai", max_frames=1000)
    assert anim.n_frames == res.expanded == anim.result.expanded
    assert len(list(anim.new_frame_seq())) == res.expanded
    small = viz.animate_search(m["grid"], m["start"], m["goal"], "modified_astar",
                               "movingai", max_frames=25)
    assert small.n_frames == 25 and len(list(small.new_frame_seq())) == 25
    with pytest.raises(ast.AstarStudyError, match="max_frames"):
        viz.animate_search(m["grid"], m["start"], m["goal"], max_frames=0)


def test_animation_renders_expansion_order(example, collect_animations):
    anim = viz.animate_search(example["grid"], example["start"], example["goal"],
                              "improved_astar", "thesis", interval=10)
    assert anim.n_frames == 3
    ax = anim._fig.axes[0]
    anim._func(0)
    codes = np.asarray(ax.images[0].get_array())
    assert int((codes == 2).sum()) == 1 and int((codes == 1).sum()) == 4
    anim._func(2)
    codes = np.asarray(ax.images[0].get_array())
    assert int((codes == 2).sum()) == 3 and "3 moves" in ax.get_title()
    html = anim.to_jshtml()
    assert html.count("data:image/png;base64") == 3


def test_explore_drops_options_that_do_not_apply():
    ax, res, ignored = viz.explore(12, 0.2, 3, (0, 0), None, "astar", "thesis", weight=2.0,
                                   penalty_scale=0.5, compare="g")
    assert ignored == ["penalty_scale", "weight"]
    assert res.algorithm == "astar" and ax.images
    ax, res, ignored = viz.explore((8, 10), 0.1, 1, (0, 99), (-1, 0), "modified_astar",
                                   weight=1.5, penalty_scale=0.5, optimal_child="min_f")
    assert ignored == [] and res.found
    assert tuple(res.path[0]) == (0, 9) and tuple(res.path[-1]) == (7, 0)  # clipped, negative
    with pytest.raises(ast.AstarStudyError, match="unknown options"):
        viz.explore(5, 0.0, 0, colour="red")
