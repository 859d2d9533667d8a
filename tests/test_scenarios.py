"""The Moving AI benchmark of notebook 07 (study.scenarios.run_benchmark and its tables,
viz.scenarios): which scenarios run, what the tables compute."""

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

import astar_study as ast  # noqa: E402
from astar_study.study import scenarios as sc  # noqa: E402
from astar_study.viz import scenarios as sc_viz  # noqa: E402
from figure_checks import check_figure, check_legend_words  # noqa: E402

ALGORITHMS = ["astar", "improved_astar", "modified_astar",
              {"algorithm": "weighted_astar", "weight": 2.0, "label": "weighted_astar_w2"},
              "jps"]


@pytest.fixture(scope="module")
def runs():
    return sc.run_benchmark(ast.data_path("movingai"), ["arena", "8room_000"], ALGORITHMS,
                            limit=6, repeats=1)


def test_run_benchmark_maps_and_limits(runs):
    assert list(runs["map"].unique()) == ["arena.map", "8room_000.map"]
    per_map = runs.groupby("map").scenario.nunique()
    assert (per_map == 6).all()
    assert set(runs.algorithm) == {"astar", "improved_astar", "modified_astar",
                                   "weighted_astar_w2", "jps"}
    # the maps in all_scenarios run every scenario of their file
    scen = ast.read_scen(ast.data_path("movingai", "arena.map.scen"))
    full = sc.run_benchmark(ast.data_path("movingai"), ["arena"], ["astar"], limit=6,
                            all_scenarios=["arena"], repeats=1)
    assert len(full) == len(scen)


def test_missed_optima(runs):
    assert sc.missed_optima(runs).empty
    broken = runs.copy()
    k = broken.index[broken.algorithm == "jps"][0]
    broken.loc[k, "matches_optimal"] = False
    assert list(sc.missed_optima(broken).index) == [k]
    # a suboptimal algorithm missing an optimum is not a miss
    w = broken.index[broken.algorithm == "weighted_astar_w2"][0]
    broken.loc[w, "matches_optimal"] = False
    assert list(sc.missed_optima(broken).index) == [k]


def test_map_summary(runs):
    table = sc.map_summary(runs)
    assert list(table.index.get_level_values("map").unique()) == ["arena.map", "8room_000.map"]
    sub = runs[(runs["map"] == "8room_000.map") & (runs.algorithm == "modified_astar")]
    row = table.loc[("8room_000.map", "modified_astar")]
    assert row.scenarios == len(sub)
    assert row.median_expanded == sub.expanded.median()
    assert row.max_suboptimality_pct == pytest.approx(100 * sub.suboptimality.max())
    assert table.loc[("arena.map", "astar"), "matches_optimal"] == 1.0


def test_carry_over(runs):
    carry = sc.carry_over(runs)
    sub = runs[runs["map"] == "8room_000.map"].set_index(["scenario", "algorithm"])
    ratio = (sub.xs("modified_astar", level="algorithm").expanded
             / sub.xs("astar", level="algorithm").expanded)
    assert carry.loc["8room_000.map", "modified/A* expanded (median ratio)"] == pytest.approx(
        np.median(ratio))
    assert carry.loc["arena.map", "weighted w=2 mean suboptimality (%)"] >= 0
    with pytest.raises(ast.AstarStudyError, match="jps"):
        sc.carry_over(runs[runs.algorithm != "jps"])


def test_plot_by_bucket(runs):
    fig = check_figure(lambda: sc_viz.plot_by_bucket(runs))
    assert len(fig.axes) == 2 * 3
    axes = np.array(fig.axes).reshape(3, 2)  # rows: expanded, time, suboptimality
    assert axes[0, 0].get_ylabel() == "expanded cells\n(median)"
    assert axes[0, 0].get_title().startswith("arena\ngame map")
    assert len(axes[0, 0].lines) == runs.algorithm.nunique()
    assert "optimal path length ÷ 4" in fig.get_supxlabel()
    assert "Theta*" in fig.get_suptitle()
    texts = check_legend_words(fig)
    assert "weighted A* (w = 2)" in texts and "JPS" in texts
    # each point is the median of a group of neighbouring buckets
    arena = runs[(runs["map"] == "arena.map") & (runs.algorithm == "astar")]
    x, y = axes[0, 0].lines[0].get_data()
    first = arena[arena.bucket == arena.bucket.min()]
    assert x[0] == pytest.approx(first.bucket.mean()) and y[0] == first.expanded.median()
    plt.close(fig)
    fig = sc_viz.plot_by_bucket(runs, maps=["8room_000.map"])
    assert len(fig.axes) == 3
    plt.close(fig)
    with pytest.raises(ast.AstarStudyError, match="not in the runs"):
        sc_viz.plot_by_bucket(runs, maps=["nope.map"])
