"""Density sweeps (astar_study.study.sweeps) and their figures (astar_study.viz.sweeps)."""

import math

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
import pytest  # noqa: E402

import astar_study as ast  # noqa: E402
from astar_study.study import sweeps as sw  # noqa: E402
from astar_study.viz import sweeps as vsw  # noqa: E402
from astar_study.viz.style import FEW  # noqa: E402
from figure_checks import check_figure, check_legend_words  # noqa: E402

ALGS = ["astar", "improved_astar", "modified_astar"]
SIZES = [(8, 9), (12, 12)]
DENSITIES = [0.0, 0.3, 0.6]


@pytest.fixture(scope="module")
def sweep():
    return sw.density_sweep(SIZES, DENSITIES, 6, ALGS, ["thesis", "movingai"], seed=3,
                            repeats=1, timing=True, progress=False)


@pytest.fixture(autouse=True)
def close_figures():
    yield
    plt.close("all")


# --- density_sweep ---------------------------------------------------------------------------


def test_draw_pairs_deterministic_and_distinct():
    a = sw.draw_pairs((10, 10), 0.4, 8, seed=2)
    b = sw.draw_pairs((10, 10), 0.4, 8, seed=2)
    c = sw.draw_pairs((10, 10), 0.4, 8, seed=3)
    assert [p.meta["pair"] for p in a] == list(range(8))
    for x, y in zip(a, b):
        np.testing.assert_array_equal(x.grid, y.grid)
        assert x.start == y.start and x.goal == y.goal
        assert x.start != x.goal
        assert not x.grid[x.start] and not x.grid[x.goal]
    assert any(not np.array_equal(x.grid, z.grid) for x, z in zip(a, c))
    # exactly round(density * n) obstacles, give or take the redrawn corner cell
    assert all(abs(int(p.grid.sum()) - 40) <= 1 for p in a)
    with pytest.raises(ast.AstarStudyError, match="density"):
        sw.draw_pairs((5, 5), 1.0, 1)


def test_density_sweep_shape_and_columns(sweep):
    n = 2 * len(SIZES) * len(DENSITIES) * 6 * len(ALGS)
    assert len(sweep) == n
    for col in ("conventions", "size", "density", "pair", "solvable", "solvable_share",
                "n_draws", "expanded", "generated", "suboptimality", "time_s", "optimum"):
        assert col in sweep.columns
    assert set(sweep["size"]) == {"8x9", "12x12"}
    assert set(sweep["conventions"]) == {"thesis", "movingai"}
    assert (sweep["n_draws"] == 6).all()


def test_density_sweep_counts_unsolvable_draws(sweep):
    one = sweep[sweep.algorithm == "astar"]
    share = one.groupby(["conventions", "size", "density"])["solvable"].mean()
    stated = one.groupby(["conventions", "size", "density"])["solvable_share"].first()
    pd.testing.assert_series_equal(share, stated, check_names=False)
    assert (share.xs(0.0, level="density") == 1.0).all()
    # at 60 % some draws are unsolvable; their rows stay, with NaN metrics
    assert share.xs(0.6, level="density").min() < 1.0
    bad = sweep[~sweep.solvable]
    assert len(bad) > 0
    assert not bad.found.any()
    assert bad[["expanded", "generated", "suboptimality", "time_s", "moves"]].isna().all().all()
    good = sweep[sweep.solvable]
    assert good.found.all() and (good.time_s > 0).all()
    assert (good.suboptimality >= -1e-12).all()


def test_density_sweep_same_draws_under_both_conventions(sweep):
    a = sweep[(sweep.conventions == "thesis") & (sweep.algorithm == "astar")]
    b = sweep[(sweep.conventions == "movingai") & (sweep.algorithm == "astar")]
    a = a.set_index(["size", "density", "pair"]).sort_index()
    b = b.set_index(["size", "density", "pair"]).sort_index()
    assert list(a["instance"]) == list(b["instance"])
    # corner cutting (THESIS) only adds moves: every MOVINGAI-solvable draw is THESIS-solvable
    assert (a["solvable"] | ~b["solvable"]).all()


def test_density_sweep_rows_equal_search():
    df = sw.density_sweep([(10, 11)], [0.25], 5, ALGS, "movingai", seed=1, timing=False,
                          progress=False)
    pairs = sw.draw_pairs((10, 11), 0.25, 5, seed=1)
    for p in pairs:
        for alg in ALGS:
            row = df[(df.instance == p.name) & (df.algorithm == alg)].iloc[0]
            ref = ast.search(p.grid, p.start, p.goal, alg, "movingai")
            assert row.solvable == ref.found
            if ref.found:
                assert row.expanded == ref.expanded and row.generated == ref.generated
                assert row.cost == pytest.approx(ref.cost)
                opt = ast.search(p.grid, p.start, p.goal, "dijkstra", "movingai")
                assert row.optimum == pytest.approx(opt.cost)
    again = sw.density_sweep([(10, 11)], [0.25], 5, ALGS, "movingai", seed=1, timing=False,
                             progress=False)
    pd.testing.assert_frame_equal(df, again)


def test_density_sweep_unsolvable_rows_name_the_algorithm():
    # 60 % without corner cutting: some 8x9 draws of seed 2 are solvable, no 20x20 draw is
    spec = {"algorithm": "weighted_astar", "weight": 2.0, "label": "w2"}
    df = sw.density_sweep([(8, 9), (20, 20)], [0.6], 4, [spec], "movingai", seed=2,
                          timing=False, progress=False)
    share = df.groupby("size").solvable.mean()
    assert 0 < share["8x9"] < 1 and share["20x20"] == 0
    assert (df.algorithm == "w2").all() and (df.algorithm_name == "weighted_astar").all()


def test_wilson_interval():
    lo, hi = sw.wilson_interval(0, 20)
    assert lo == 0.0 and hi == pytest.approx(0.1611, abs=1e-4)
    lo, hi = sw.wilson_interval(10, 20)
    assert lo == pytest.approx(0.2993, abs=1e-4) and hi == pytest.approx(0.7007, abs=1e-4)
    assert all(math.isnan(v) for v in sw.wilson_interval(0, 0))


def test_summarize_sweep(sweep):
    s = sw.summarize_sweep(sweep)
    solv = s[s.metric == "solvable"]
    assert set(solv.algorithm) == {"(all draws)"}
    assert len(solv) == 2 * len(SIZES) * len(DENSITIES)
    assert ((solv.ci_low <= solv["mean"]) & (solv["mean"] <= solv.ci_high)).all()
    exp = s[(s.metric == "expanded") & (s.algorithm == "astar") & (s.conventions == "thesis")
            & (s["size"] == "12x12") & (s.density == 0.3)].iloc[0]
    raw = sweep[(sweep.algorithm == "astar") & (sweep.conventions == "thesis")
                & (sweep["size"] == "12x12") & (sweep.density == 0.3) & sweep.solvable]
    assert exp["mean"] == pytest.approx(raw.expanded.mean())
    assert exp["n"] == len(raw)


def test_relative_to(sweep):
    rel = sw.relative_to(sweep[sweep.solvable], "astar", metrics=("expanded",))
    assert np.allclose(rel[rel.algorithm == "astar"].expanded_vs_astar, 1.0)
    row = rel[rel.algorithm == "modified_astar"].iloc[0]
    base = rel[(rel.algorithm == "astar") & (rel.instance == row.instance)
               & (rel.conventions == row.conventions)].iloc[0]
    assert row.expanded_vs_astar == pytest.approx(row.expanded / base.expanded)
    with pytest.raises(ast.AstarStudyError, match="baseline"):
        sw.relative_to(sweep, "bfs")


# --- plots -----------------------------------------------------------------------------------


def _toy_summary():
    return pd.DataFrame({
        "density": [0.0, 0.1, 0.2] * 2, "algorithm": ["astar"] * 3 + ["modified_astar"] * 3,
        "metric": "expanded", "mean": [1.0, 2, 3, 2, 3, 4], "ci_low": [0.5, 1, 2, 1, 2, 3],
        "ci_high": [1.5, 3, 4, 3, 4, 5]})


def test_plot_sweep_lines_and_bands():
    ax = vsw.plot_sweep(_toy_summary(), "density", "expanded")
    assert len(ax.lines) == 2
    assert len(ax.collections) == 2  # one band per line
    x, y = ax.lines[0].get_data()
    np.testing.assert_allclose(x, [0.0, 0.1, 0.2])
    np.testing.assert_allclose(y, [1.0, 2, 3])
    assert ax.get_ylabel() == "expanded cells"
    ax2 = vsw.plot_sweep(_toy_summary(), metric="expanded", scale=10, ylabel="x10")
    np.testing.assert_allclose(ax2.lines[0].get_data()[1], [10.0, 20, 30])
    assert ax2.get_ylabel() == "x10"


def test_plot_sweep_errors():
    s = _toy_summary()
    with pytest.raises(ast.AstarStudyError, match="no rows of metric"):
        vsw.plot_sweep(s, metric="generated")
    with pytest.raises(ast.AstarStudyError, match="filter"):
        vsw.plot_sweep(pd.concat([s, s]), metric="expanded")
    with pytest.raises(ast.AstarStudyError, match="columns"):
        vsw.plot_sweep(s.drop(columns="ci_low"), metric="expanded")


def _labelled_lines(ax):
    return [ln for ln in ax.lines if not ln.get_label().startswith("_")]


def _bands(ax):
    """(ymin, ymax) of every band (fill_between) of the axes."""
    out = []
    for coll in ax.collections:
        for path in coll.get_paths():
            ys = path.vertices[:, 1]
            out.append((ys.min(), ys.max()))
    return out


def test_sweep_and_conventions_figures(sweep):
    s = sw.summarize_sweep(sweep)
    fig = check_figure(lambda: vsw.sweep_figure(s, "thesis"))
    n_main = len(SIZES) * len(vsw.SWEEP_METRICS)
    axes = np.array(fig.axes[:n_main]).reshape(len(vsw.SWEEP_METRICS), len(SIZES))
    assert axes[0, 0].get_yscale() == "log"
    sub = list(vsw.SWEEP_METRICS).index("suboptimality")
    assert len(_labelled_lines(axes[sub, 1])) == len(ALGS)  # one line per algorithm
    assert len(_labelled_lines(axes[-1, 0])) == 1  # the share of solvable draws
    # the left column names the metrics, the bottom row the density; sizes head columns
    assert [ax.get_ylabel() for ax in axes[:, 0]] == [vsw.METRIC_LABELS[m]
                                                      for m in vsw.SWEEP_METRICS]
    assert {ax.get_xlabel() for ax in axes[-1]} == {"obstacle density (share of cells)"}
    assert [ax.get_title() for ax in axes[0]] == ["8 × 9 cells", "12 × 12 cells"]
    # a second axis counts the solvable draws (6 per size and density here)
    twin = fig.axes[n_main:]
    assert len(twin) == 1 and twin[0].get_ylim() == pytest.approx(
        tuple(6 * v for v in axes[-1, -1].get_ylim()))
    for ax in axes[sub]:
        assert min(lo for lo, _ in _bands(ax)) >= 0.0  # cost / optimum - 1 >= 0
    for ax in axes[-1]:
        lo, hi = zip(*_bands(ax))
        assert min(lo) >= 0.0 and max(hi) <= 1.0
    with pytest.raises(ast.AstarStudyError, match="conventions"):
        vsw.sweep_figure(s, "other")
    fig2 = check_figure(lambda: vsw.conventions_figure(sweep))
    # 3 rows x 2 sizes (then the second axes); suboptimality: 3 algorithms x 2 conventions
    assert len(fig2.axes) == 3 * len(SIZES) + 1
    assert len(_labelled_lines(fig2.axes[len(SIZES)])) == 2 * len(ALGS)
    texts = check_legend_words(fig2)
    assert "THESIS conventions" in texts and "Moving AI conventions" in texts


def _few_summary(metric="suboptimality"):
    """Two algorithms over three densities; t intervals reaching below 0; few draws at the
    last density."""
    return pd.DataFrame({
        "density": [0.0, 0.3, 0.6] * 2, "algorithm": ["astar"] * 3 + ["modified_astar"] * 3,
        "metric": metric, "mean": [0.0, 0.02, 0.05, 0.01, 0.04, 0.08],
        "ci_low": [0.0, -0.01, -0.2, 0.0, 0.01, -0.1], "ci_high": [0.0, 0.05, 0.3, 0.02,
                                                                     0.07, 0.26],
        "n": [60, 60, 3, 60, 60, 3]})


def test_plot_sweep_clips_bands_to_possible_values():
    ax = vsw.plot_sweep(_few_summary(), metric="suboptimality", few=None)
    assert min(lo for lo, _ in _bands(ax)) == 0.0  # clipped where the t interval was < 0
    assert max(hi for _, hi in _bands(ax)) == pytest.approx(0.3)  # the top is kept
    share = _few_summary("solvable").assign(ci_high=[1.0, 1.02, 1.1, 1.0, 1.0, 1.05])
    ax = vsw.plot_sweep(share, metric="solvable", few=None)
    lo, hi = zip(*_bands(ax))
    assert min(lo) == 0.0 and max(hi) == 1.0
    counts = _few_summary("expanded")
    counts[["mean", "ci_low", "ci_high"]] = counts[["mean", "ci_low", "ci_high"]] * 100 + 2
    ax = vsw.plot_sweep(counts, metric="expanded", few=None)
    assert min(lo for lo, _ in _bands(ax)) == 1.0  # a search expands at least its start


def test_plot_sweep_fades_means_of_few_draws():
    ax = vsw.plot_sweep(_few_summary(), metric="suboptimality")
    hollow = [ln for ln in ax.lines if ln.get_markerfacecolor() == "white"]
    # one hollow marker per algorithm, at the density with n = 3 < FEW
    assert 3 < FEW and len(hollow) == 2
    assert all(list(ln.get_xdata()) == [0.6] for ln in hollow)
    solid = _labelled_lines(ax)
    assert all(ln.get_markevery() == [0, 1] for ln in solid)
    # the faint band covers the last step only; the solid band stops at the last full point
    alphas = sorted({round(c.get_alpha(), 2) for c in ax.collections})
    assert alphas == [0.08, 0.2]


def test_headline_table(sweep):
    h = sw.headline_table(sweep, densities=[0.3])
    assert h.index.names == ["conventions", "size", "algorithm"]
    assert np.allclose(h.xs("astar", level="algorithm")["expanded_vs_astar"], 1.0)
    sub = sweep[sweep.solvable & (sweep.density == 0.3) & (sweep.conventions == "thesis")
                & (sweep["size"] == "12x12")]
    rel = sw.relative_to(sub, "astar", metrics=("expanded",))
    want = rel[rel.algorithm == "modified_astar"].expanded_vs_astar.mean()
    assert h.loc[("thesis", "12x12", "modified_astar"), "expanded_vs_astar"] == pytest.approx(want)
    assert h.loc[("thesis", "12x12", "modified_astar"), "n"] == len(rel) / 3
