"""Chapter 5 reproduction: instances follow the thesis's parameters; tables are shaped."""

import numpy as np
import pytest

import astar_study as ast
from astar_study.study import chapter5 as c5


@pytest.fixture(scope="module")
def runs():
    return c5.run(3, repeats=1, progress=False)


def test_instances_follow_the_thesis():
    insts = c5.instances(2)
    wide = ast.paper.chapter5_wide().drop_duplicates("test").set_index("test")
    assert len(insts) == 14
    for inst in insts:
        t = wide.loc[inst.meta["test"]]
        assert inst.grid.shape == (t.rows, t.cols)
        assert inst.start == (t.start_row, t.start_col) and inst.goal == (t.goal_row, t.goal_col)
        assert inst.grid.sum() == round(t.density * t.rows * t.cols)
        assert ast.reachable(inst.grid, inst.start, inst.goal, "thesis")


def test_table_layout(runs):
    tab = c5.table(runs, 4)
    assert tab.shape == (len(c5.METRIC_ROWS), 9)
    assert tab.loc["path length = moves", ("modified", "thesis")] == 17
    sub = runs[(runs.test == 4) & (runs.algorithm == "astar")]
    assert tab.loc["traversed = expanded", ("astar", "ours mean")] == pytest.approx(
        sub.expanded.mean())
    assert (runs.moves_minus_1 == runs.moves - 1).all()


def test_summary_comparison(runs):
    comp = c5.summary_comparison(runs)
    row = comp.query("quantity == 'path_length' and baseline == 'previous_improved' "
                     "and method == 'mean_difference'").iloc[0]
    assert row["thesis tables"] == pytest.approx(1 / 7)
    assert row["claimed"] == pytest.approx(0.1428)
    assert row["our pairs"] == 21
    ours = runs.pivot_table(index="instance", columns="algorithm", values="moves")
    assert row["ours"] == pytest.approx((ours.modified_astar - ours.improved_astar).mean())
    assert np.isfinite(comp["ours"]).all()


def test_plot_traversed_draws_every_test(runs):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from astar_study.viz import chapter5 as c5_viz
    from astar_study.viz.style import algorithm_label
    from figure_checks import check_figure, check_legend_words

    fig = check_figure(lambda: c5_viz.plot_traversed(runs))
    ax = fig.axes[0]
    assert [t.get_text() for t in ax.get_xticklabels()] == [f"Test {t}" for t in range(1, 8)]
    assert ax.get_yscale() == "log" and ax.get_ylabel()
    labels = check_legend_words(fig)
    # a factored legend: one colour per algorithm, one marker per quantity
    assert len(labels) <= 12
    assert {algorithm_label(a) for a in c5.ALGORITHMS} <= set(labels)
    assert "ours: Dijkstra expanded (mean)" in labels and "free cells of the map" in labels
    # every mark stays inside its test's slot (x = test - 1, +-0.5)
    for coll in ax.collections:
        offsets = coll.get_offsets() if hasattr(coll, "get_offsets") else []
        for x, _ in np.asarray(offsets).reshape(-1, 2):
            assert abs(x - round(x)) < 0.5
    # the thick bars are the 95 % CIs of our means, from summarize
    summ = ast.summarize(runs, by=("test", "algorithm"), metrics=("expanded",))
    want = summ[(summ.test == 1) & (summ.algorithm == "astar")].iloc[0]
    thick = [c for c in ax.collections if np.isclose(c.get_linewidth()[0], 2.2)]
    segs = [s for c in thick for s in c.get_segments()]
    assert any(np.allclose(sorted(s[:, 1]), [want.ci_low, want.ci_high]) for s in segs)
    plt.close(fig)


def test_scale_table(runs):
    scale = c5.scale_table(runs)
    assert list(scale.index) == list(range(1, 8))
    t1 = runs[(runs.test == 1) & (runs.algorithm == "astar")]
    assert scale.loc[1, "free cells (ours, mean)"] == 400 - round(0.03 * 400)  # 3 % of 20 x 20
    assert scale.loc[1, "A* expanded (ours)"] == pytest.approx(t1.expanded.mean())
    assert scale.loc[1, "thesis A* traversed"] == 388
    dij = runs[(runs.test == 1) & (runs.algorithm == "dijkstra")].expanded.mean()
    assert scale.loc[1, "dijkstra expanded (ours)"] == pytest.approx(dij)


def test_modified_wins(runs):
    wins = c5.modified_wins(runs, "generated")
    t = runs.pivot_table(index="instance", columns="algorithm", values="generated")
    assert wins["modified < A* (generated)"] == pytest.approx(
        (t.modified_astar < t.astar).sum() / len(t))
    assert wins["modified < improved (generated)"] + wins["modified == improved (generated)"] \
        == pytest.approx((t.modified_astar <= t.improved_astar).mean())
