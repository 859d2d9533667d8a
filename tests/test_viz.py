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
from astar_study.viz import style  # noqa: E402
from figure_checks import (  # noqa: E402
    STYLE,
    check_figure,
    check_legend_words,
    legend_texts,
    rc_unchanged,
    tick_labels,
)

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
    fig = check_figure(lambda: viz.plot_traversed(m["grid"], m["start"], m["goal"], results,
                                                  "generated", thesis))
    assert isinstance(fig, matplotlib.figure.Figure)
    assert len(fig.axes) == 3
    for ax, (label, res) in zip(fig.axes, results.items()):
        title = ax.get_title()
        assert title.startswith(style.algorithm_label(label) + "\n") and "_" not in title
        assert f"{res.expanded} expanded" in title and f"{res.pushes} pushes" in title
        assert ("thesis: " in title) == (label in thesis)
        assert ax.get_xlabel() == "column (1-based)" and ax.get_ylabel() == "row (1-based)"
    # the thesis's count beside ours, with no difference printed (it does not say what it
    # counts, so a difference would mean nothing)
    assert title_line(fig.axes[0], -1) == (
        f"thesis: 388 traversed (ours: {results['astar'].generated} generated)")
    assert not any("(-" in ax.get_title() or "(+" in ax.get_title() for ax in fig.axes)
    with pytest.raises(ast.AstarStudyError, match="metric"):
        viz.plot_traversed(m["grid"], m["start"], m["goal"], results, "time")
    with pytest.raises(TraceError):
        viz.plot_traversed(m["grid"], m["start"], m["goal"],
                           {"a": ast.search(m["grid"], m["start"], m["goal"])})


def title_line(ax, k):
    return ax.get_title().splitlines()[k]


def test_plot_steps(example, example_result):
    fig = check_figure(lambda: viz.plot_steps(example["grid"], example["start"],
                                              example["goal"], example_result))
    assert tick_labels(fig.axes[0]) == ["1", "2", "3", "4", "5"]
    assert len(fig.axes) == example_result.expanded + 1
    assert fig.axes[1].get_title() == "step 1: expand (2,1)"
    fig = viz.plot_steps(example["grid"], example["start"], example["goal"], example_result,
                         steps=[0, 2])
    assert len(fig.axes) == 2
    with pytest.raises(ast.AstarStudyError, match="steps"):
        viz.plot_steps(example["grid"], example["start"], example["goal"], example_result,
                       steps=[9])


def _texts(ax):
    return [t.get_text() for t in ax.texts]


def test_plot_count_distribution():
    inst = ast.random_instances((12, 12), 0.1, range(8), start=(0, 3), goal=(11, 11))
    df = ast.run_experiment(inst, THESIS_ALGS, timing=False, optimum=False, progress=False)
    fig = check_figure(lambda: viz.plot_count_distribution(df, thesis_counts={"astar": 500}))
    assert len(fig.axes) == 9
    ax = fig.axes[0]
    lo, hi = ax.get_xlim()
    # 500 is far beyond these counts: named at the edge, the axis keeps the data's range
    assert hi < 500 and "thesis: 500 →" in _texts(ax)
    assert hi <= df[df.algorithm == "astar"].expanded.max() + 1
    assert [a.get_xlabel() for a in fig.axes[:3]] == ["expanded cells"] * 3
    assert [a.get_title() for a in fig.axes[:3]] == [style.algorithm_label(a)
                                                      for a in THESIS_ALGS]
    assert f"mean {df[df.algorithm == 'astar'].expanded.mean():.1f}" in _texts(ax)
    near = df[df.algorithm == "astar"].expanded.max() + 1
    fig = viz.plot_count_distribution(df, metrics=["expanded"], algorithms=["astar"],
                                      thesis_counts={"astar": near})
    assert len(fig.axes) == 1
    heights = sum(p.get_height() for p in fig.axes[0].patches)
    assert heights == 8  # every map in one histogram
    lo, hi = fig.axes[0].get_xlim()
    assert lo < near < hi  # a thesis value near the data is drawn to scale
    both = pd.concat([df.assign(conventions="thesis"), df.assign(conventions="movingai")])
    fig = viz.plot_count_distribution(both, ["expanded"], ["astar"], by="conventions")
    assert sum(p.get_height() for p in fig.axes[0].patches if p.get_fill()) == 8
    texts = check_legend_words(fig)
    assert texts == ["ours, THESIS conventions", "our mean, THESIS conventions",
                     "ours, Moving AI conventions", "our mean, Moving AI conventions"]
    with pytest.raises(ast.AstarStudyError, match="columns"):
        viz.plot_count_distribution(df, metrics=["nope"])


def test_plot_count_distribution_counts_a_long_tail():
    # 40 maps of 10 to 14 and two far beyond: the axis ends near the bulk, the two counted
    counts = [10 + k % 5 for k in range(40)] + [300, 400]
    df = pd.DataFrame({"algorithm": "astar", "expanded": counts})
    fig = viz.plot_count_distribution(df, metrics=["expanded"])
    ax = fig.axes[0]
    assert ax.get_xlim()[1] < 30
    assert "2 maps beyond, up to 400 →" in _texts(ax)
    assert sum(p.get_height() for p in ax.patches) == 40


def _box(artist, renderer):
    return artist.get_window_extent(renderer)


def test_count_notes_clear_of_every_line_and_named_by_group():
    # a far thesis value and a long tail: two notes under the means; no line reaches them
    counts = [10 + k % 5 for k in range(40)] + [300, 400]
    one = pd.DataFrame({"algorithm": "astar", "expanded": counts})
    both = pd.concat([one.assign(conventions="thesis"),
                      one.assign(conventions="movingai", expanded=one.expanded + 1)])
    fig = viz.plot_count_distribution(both, ["expanded"], ["astar"], by="conventions",
                                      thesis_counts={"astar": 5000})
    ax = fig.axes[0]
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    notes = [t for t in ax.texts if t.get_text()]
    assert [t.get_text() for t in notes] == [
        f"means: THESIS {one.expanded.mean():.1f} · Moving AI {one.expanded.mean() + 1:.1f}",
        "4 maps beyond, up to 401 →", "thesis: 5000 →"]  # both groups
    lowest = min(_box(t, renderer).y0 for t in notes)
    assert len(ax.lines) == 2  # the two means
    for line in ax.lines:
        assert _box(line, renderer).y1 < lowest
    tallest = max(p.get_height() for p in ax.patches if hasattr(p, "get_height"))
    assert ax.transData.transform((0, tallest))[1] < lowest


def test_plot_radius_says_the_runs_behind_each_point():
    from astar_study.viz import replanning as rv

    rows = [dict(setting="random", map="random 64x64", density=d, radius=r, planner=p,
                 runs=8, median_expanded=100.0 * r + (p == "astar") * 50)
            for d in (0.1, 0.2) for r in (1, 2, 4) for p in ("astar", "modified_astar")]
    summary = pd.DataFrame(rows).set_index(["setting", "map", "density", "radius", "planner"])
    fig = check_figure(lambda: rv.plot_radius(summary, title="Expansions against radius",
                                              ylabel="expanded cells (median)"))
    assert fig._suptitle.get_text() == ("Expansions against radius\n"
                                        "(median over 8 runs per point)")
    assert [ax.get_title() for ax in fig.axes if ax.get_visible()] == [
        "random 64x64, 10%", "random 64x64, 20%"]
    # one row of panels: the y label on two lines, so that it is no taller than a panel
    assert fig.axes[0].get_ylabel() == "expanded cells (median)"
    long = "expanded cells, all plans (median)"
    fig = rv.plot_radius(summary, ylabel=long)
    label = fig.axes[0].get_ylabel()
    assert label.replace("\n", " ") == long and "\n" in label


def test_grid_figures_take_a_title_above_their_panels(example, example_result):
    grid, start, goal = example["grid"], example["start"], example["goal"]
    fig = check_figure(lambda: viz.plot_steps(grid, start, goal, example_result,
                                              title="The worked example"))
    assert fig._suptitle.get_text() == "The worked example"
    assert [ax.get_title() for ax in fig.axes][:2] == ["step 0: start in the open list",
                                                       "step 1: expand (2,1)"]
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    title = fig._suptitle.get_window_extent(renderer)
    assert all(ax.title.get_window_extent(renderer).y1 < title.y0 for ax in fig.axes)
    results = {a: ast.search(grid, start, goal, a, "thesis", trace=True) for a in THESIS_ALGS}
    fig = check_figure(lambda: viz.plot_traversed(grid, start, goal, results, title="Three"))
    assert fig._suptitle.get_text() == "Three"
    assert viz.plot_traversed(grid, start, goal, results)._suptitle is None


def test_style_leaves_interactive_mode_as_the_session_set_it():
    # a notebook's inline backend turns interactive mode on as it loads, possibly while
    # the first styled figure is drawn; leaving the style must not turn it off again
    before = plt.isinteractive()
    try:
        plt.interactive(False)
        with style.paper_style():
            plt.interactive(True)
        assert plt.isinteractive()
        with style.paper_style():
            plt.interactive(False)
        assert not plt.isinteractive()
    finally:
        plt.interactive(before)


def test_draw_search():
    m = ast.random_grid((15, 15), 0.2, seed=2, solvable=True)
    with rc_unchanged():
        ax, res = viz.draw_search(m.grid, m.start, m.goal, "modified_astar", "thesis",
                                  penalty_scale=0.5)
    assert res.found and f"{res.expanded} expanded" in ax.get_title()
    assert ax.get_title().startswith("modified A* (thesis §4.4), THESIS conventions")
    assert tick_labels(ax)[0] == "1" and ax.get_xlabel() == "column (1-based)"
    check_legend_words(ax.figure)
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


def test_animation_is_one_based(example, collect_animations):
    anim = viz.animate_search(example["grid"], example["start"], example["goal"],
                              "improved_astar")
    ax = anim._fig.axes[0]
    assert tick_labels(ax) == ["1", "2", "3", "4", "5"]
    assert ax.get_xlabel() == "column (1-based)"
    anim._func(0)
    assert ax.get_title().startswith("improved A* (thesis §4.1): expansion")


# --- style and names -----------------------------------------------------------------------


def test_every_algorithm_has_words_a_colour_and_a_marker():
    for name in (*ast.ALGORITHMS, "weighted_astar_w2", "weighted_astar_w1.5"):
        label = style.algorithm_label(name)
        assert "_" not in label and label != name
        assert style.algorithm_color(name).startswith("#")
        assert style.algorithm_marker(name)
    assert style.algorithm_label("weighted_astar_w1.5") == "weighted A* (w = 1.5)"
    assert style.algorithm_label("weighted_astar_w2") == "weighted A* (w = 2)"
    assert style.algorithm_color("weighted_astar_w2") == style.algorithm_color("weighted_astar")
    # the algorithms the figures compare have colours of their own
    main = ["astar", "improved_astar", "modified_astar", "weighted_astar", "jps",
            "theta_star", "dijkstra"]
    assert len({style.algorithm_color(a) for a in main}) == len(main)
    assert len({style.algorithm_marker(a) for a in main}) == len(main)
    assert style.algorithm_label("some_label") == "some label"


def test_style_is_shipped_and_applied_only_inside():
    from pathlib import Path

    import tomllib

    assert style.STYLE_FILE.is_file()
    pyproject = tomllib.loads((Path(__file__).resolve().parent.parent / "pyproject.toml")
                              .read_text())
    data = pyproject["tool"]["setuptools"]["package-data"]["astar_study.viz"]
    assert style.STYLE_FILE.name in data or "*.mplstyle" in data
    assert float(STYLE["font.size"]) == 8.0 and STYLE["legend.frameon"] is False
    before = plt.rcParams["font.size"]
    with rc_unchanged():
        with style.paper_style():
            assert plt.rcParams["font.size"] == float(STYLE["font.size"])
    assert plt.rcParams["font.size"] == before
    fig, ax = plt.subplots()  # outside the style: matplotlib's defaults
    assert ax.xaxis.label.get_fontsize() == matplotlib.rcParamsDefault["font.size"] == 10.0
    assert legend_texts(fig) == []
