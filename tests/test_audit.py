"""The audit of the thesis's numbers (astar_study.study.audit) and its figures
(astar_study.viz.audit)."""

import math

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
import pytest  # noqa: E402

import astar_study as ast  # noqa: E402
from astar_study.study import audit as au  # noqa: E402
from astar_study.study import paper  # noqa: E402
from astar_study.viz import audit as vau  # noqa: E402
from figure_checks import check_figure  # noqa: E402

ALGS = ["astar", "improved_astar", "modified_astar"]


@pytest.fixture(autouse=True)
def close_figures():
    yield
    plt.close("all")


# --- audit: the thesis's own tables ----------------------------------------------------------


def test_summary_audit_matches_recompute():
    sa = au.summary_audit()
    assert set(sa.variant) == {"as printed", "Test 1 fixed", "Test 5 fixed", "both fixed"}
    printed = paper.recompute_summary(paper.chapter5_wide(), method="mean_of_ratios")
    both = paper.recompute_summary(paper.chapter5_wide(corrected=True), method="mean_of_ratios")
    for variant, ref in (("as printed", printed), ("both fixed", both)):
        got = sa[(sa.variant == variant) & (sa.method == "mean_of_ratios")]
        m = got.merge(ref, on=["quantity", "baseline"], suffixes=("", "_ref"))
        assert len(m) == 6
        np.testing.assert_allclose(m.value, m.value_ref)
    row = sa[(sa.quantity == "path_length") & (sa.baseline == "previous_improved")
             & (sa.method == "mean_difference") & (sa.variant == "as printed")].iloc[0]
    assert row.value == pytest.approx(1 / 7) and row.claim == pytest.approx(0.1428)
    # the Test 5 typo is in A*'s time only: it cannot change time vs previous improved
    t5 = sa[(sa.variant == "Test 5 fixed") & (sa.quantity == "time")
            & (sa.baseline == "previous_improved") & (sa.method == "mean_of_ratios")]
    pr = sa[(sa.variant == "as printed") & (sa.quantity == "time")
            & (sa.baseline == "previous_improved") & (sa.method == "mean_of_ratios")]
    assert t5.value.item() == pytest.approx(pr.value.item())
    # with both fixed, time vs A* (mean of ratios) is -19.70 against the claimed -19.49
    fixed = sa[(sa.variant == "both fixed") & (sa.quantity == "time") & (sa.baseline == "astar")
               & (sa.method == "mean_of_ratios")]
    assert fixed.value.item() == pytest.approx(-19.70, abs=0.01)


@pytest.fixture(scope="module")
def test_like():
    return au.chapter5_instances(2, seed=1)


def test_chapter5_instances(test_like):
    assert len(test_like) == 14
    spec = paper.chapter5_wide().drop_duplicates("test").set_index("test")
    for inst in test_like:
        r = spec.loc[inst.meta["test"]]
        assert inst.grid.shape == (r.rows, r.cols)
        assert inst.start == (r.start_row, r.start_col) and inst.goal == (r.goal_row, r.goal_col)
        assert int(inst.grid.sum()) == round(r.density * r.rows * r.cols)
        assert ast.search(inst.grid, inst.start, inst.goal, "bfs", "thesis").found
    with pytest.warns(UserWarning, match="Test 6"):
        m = au.chapter5_instances(1, "movingai", tests=[4, 6])
    assert {i.meta["test"] for i in m} == {4}


def test_path_length_check(test_like):
    runs = ast.run_experiment(test_like, ALGS, "thesis", timing=False, progress=False)
    chk = au.path_length_check(runs)
    assert len(chk) == 21
    t7 = chk[(chk.test == 7) & (chk.algorithm == "astar")].iloc[0]
    assert t7.printed == 53 and t7.chebyshev == 54
    assert t7.below_bound and not t7.below_bound_as_moves_minus_1
    assert (chk.min_moves_min >= chk.chebyshev).all()  # no map beats the bound
    assert chk.below_bound.sum() == 1


def test_astar_reference(test_like):
    ref = au.astar_reference(test_like)
    free = ref[ref.candidate == "free cells"].set_index("test")["mean"]
    assert free[1] == 388  # 400 cells, 12 obstacles: the thesis's A* count in Test 1
    assert (ref[ref.test == 1].thesis_astar == 388).all()
    dij = ref[(ref.candidate == "Dijkstra, THESIS") & (ref["count"] == "generated")]
    ours = ref[(ref.candidate == "our A*, THESIS") & (ref["count"] == "generated")]
    assert (dij.set_index("test")["mean"] >= ours.set_index("test")["mean"]).all()


# --- audit: readings -------------------------------------------------------------------------


@pytest.fixture(scope="module")
def grid(test_like):
    return au.ambiguity_grid(test_like, progress=False)


def test_ambiguity_grid_size_and_defaults(grid, test_like):
    n_readings = 3 * 2 * 2 * 2 * 2 * 4
    assert len(grid) == n_readings * len(test_like) * 3
    assert grid.groupby(list(au.READING_KEYS)).ngroups == n_readings
    sel = grid
    for k, v in au.DEFAULT_READING.items():
        sel = sel[sel[k] == v]
    assert len(sel) == len(test_like) * 3
    for _, row in sel.iterrows():
        inst = next(i for i in test_like if i.name == row.instance)
        ref = ast.search(inst.grid, inst.start, inst.goal, row.algorithm, "thesis")
        assert (row.expanded, row.generated, row.pushes) == (ref.expanded, ref.generated,
                                                             ref.pushes)
        assert row.found and not row.cycle
    pd.testing.assert_frame_equal(au.select_reading(grid, au.DEFAULT_READING), sel)


def test_reading_space_defaults_and_thesis_algorithms():
    # every option's first value is the package's default reading
    first = {k: v[0] for k, v in au.ReadingSpace()._asdict().items()}
    assert first == au.DEFAULT_READING
    assert au.READING_KEYS == tuple(au.DEFAULT_READING)
    assert au.THESIS_ALGORITHMS == ("improved_astar", "modified_astar", "astar")


def test_ambiguity_grid_space_restricts_the_readings(grid, test_like):
    space = au.ReadingSpace(compare=("g",), reopen=(True,), tie_break=("lifo", "fifo"))
    part = au.ambiguity_grid(test_like, space=space, progress=False)
    assert len(part) == 3 * 1 * 1 * 2 * 2 * 2 * len(test_like) * 3
    assert set(part.tie_break) == {"lifo", "fifo"} and set(part["compare"]) == {"g"}
    keys = list(au.READING_KEYS) + ["instance", "algorithm"]
    both = part.merge(grid, on=keys, suffixes=("", "_full"))
    assert len(both) == len(part)  # the same readings as in the full grid, same counts
    for col in ("expanded", "generated", "pushes", "moves"):
        np.testing.assert_array_equal(both[col], both[f"{col}_full"])
    with pytest.raises(ast.AstarStudyError, match="ReadingSpace"):
        au.ambiguity_grid(test_like, space=(("min_h",),))


def test_select_reading_reads_booleans_as_text(grid):
    reading = dict(au.DEFAULT_READING, reopen=False, penalty_on_update=True)
    want = au.select_reading(grid, reading)
    assert len(want) > 0 and not want["reopen"].any() and want["penalty_on_update"].all()
    as_text = grid.astype({"reopen": str, "penalty_on_update": str})
    got = au.select_reading(as_text, dict(reading, reopen="False"))
    assert list(got.index) == list(want.index)
    with pytest.raises(ast.AstarStudyError, match="reading columns"):
        au.select_reading(grid.drop(columns="goal_test"), reading)


def test_ambiguity_grid_options_reach_the_kernel(grid, test_like):
    inst = test_like[5]
    conv = ast.THESIS.replace(goal_test="expand", tie_break="lifo")
    sel = grid[(grid.instance == inst.name) & (grid.algorithm == "modified_astar")
               & (grid.optimal_child == "min_h_any") & (grid["compare"] == "g") & grid["reopen"]
               & grid["penalty_on_update"] & (grid.goal_test == "expand")
               & (grid.tie_break == "lifo")].iloc[0]
    ref = ast.search(inst.grid, inst.start, inst.goal, "modified_astar", conv,
                     optimal_child="min_h_any", penalty_on_update=True)
    assert (sel.expanded, sel.generated, sel.pushes) == (ref.expanded, ref.generated, ref.pushes)
    # A*'s rows do not depend on the modified A*'s own options
    a = grid[grid.algorithm == "astar"]
    per = a.groupby(["instance", "compare", "reopen", "goal_test", "tie_break"]).expanded.nunique()
    assert (per == 1).all()
    # the conventions matter: not every reading gives the same counts
    assert grid[grid.algorithm == "astar"].groupby("goal_test").expanded.mean().nunique() == 2


def test_reading_means_and_closest(grid):
    means = au.reading_means(grid)
    assert set(means.traversed_metric) == set(au.TRAVERSED_METRICS)
    assert len(means) == 192 * 3 * 7 * 3
    scores = au.closest_readings(means)
    assert len(scores) == 192 * 3
    assert list(scores["rank"]) == list(range(1, len(scores) + 1))
    assert scores.distance.is_monotonic_increasing
    assert scores.is_default.sum() == 3  # the default reading, once per traversed metric
    assert (scores.cells == 21).all()
    # the distance is the mean |log ratio|, checked by hand for the first reading
    first = scores.iloc[0]
    sel = means
    for k in list(au.READING_KEYS) + ["traversed_metric"]:
        sel = sel[sel[k] == first[k]]
    th = au.thesis_traversed()
    m = sel.merge(th, on=["test", "algorithm"])
    assert first.distance == pytest.approx(np.mean(np.abs(np.log(m["mean"] / m["value"]))))
    assert first.factor == pytest.approx(np.exp(first.distance))


def test_closest_readings_synthetic():
    th = pd.DataFrame({"test": [1, 1, 2, 2], "algorithm": ["astar", "modified_astar"] * 2,
                       "value": [100.0, 50.0, 10.0, 8.0]})
    exact = dict(au.DEFAULT_READING, tie_break="lifo", traversed_metric="pushes")
    double = dict(au.DEFAULT_READING, traversed_metric="expanded")
    rows = []
    for reading, factor in ((exact, 1.0), (double, 2.0)):
        for _, r in th.iterrows():
            rows.append(dict(reading, test=r.test, algorithm=r.algorithm,
                             mean=r.value * factor, n=3, cycles=0))
    scores = au.closest_readings(pd.DataFrame(rows), th)
    assert scores.iloc[0].tie_break == "lifo" and scores.iloc[0].distance == 0.0
    second = scores.iloc[1]
    assert second.is_default and second.distance == pytest.approx(math.log(2))
    assert second.bias == pytest.approx(2.0) and second.ratio_distance == pytest.approx(0.0)
    assert second.mean_rel_error == pytest.approx(1.0)
    assert second["rank"] == 2
    with pytest.raises(ast.AstarStudyError, match="reading_means"):
        au.closest_readings(pd.DataFrame(rows).drop(columns="tie_break"), th)


def test_readings_figure(grid):
    means = au.reading_means(grid)
    scores = au.closest_readings(means)
    fig = check_figure(lambda: vau.readings_figure(scores, means, top=5))
    bars = fig.axes[0]
    # the top 5, then the default reading (with each traversed metric) wherever it ranks
    extra = int(scores.iloc[5:].is_default.sum())
    assert len(bars.patches) == 5 + extra
    assert len(fig.axes[1].collections) == 6  # closest and default, three algorithms each
    # the key spells each shown reading out in words, no option codes
    key = [t.get_text() for t in fig.axes[2].texts]
    assert not any(code in key for code in ("min_h", "min_h_any", "generate", "fifo"))
    shown = pd.concat([scores.iloc[:5], scores[scores.is_default & (scores["rank"] > 5)]])
    for _, row in shown.iterrows():
        assert f"#{int(row['rank'])}" in key
    assert set(vau.reading_words(scores.iloc[0])) <= set(key)
    bold = {t.get_text() for t in fig.axes[2].texts if t.get_fontweight() == "bold"}
    assert {f"#{int(r)}" for r in scores[scores.is_default]["rank"]} <= bold
    # the scatter's test labels: one per test and algorithm, none on another
    renderer = fig.canvas.get_renderer()
    labels = [t for t in fig.axes[1].texts if t.get_text().startswith("T")]
    assert sorted(t.get_text() for t in labels) == sorted(
        f"T{t}" for t in range(1, 8) for _ in range(3))
    boxes = [t.get_window_extent(renderer) for t in labels]
    assert not any(a.overlaps(b) for i, a in enumerate(boxes) for b in boxes[i + 1:])


# --- audit: sensitivity and admissible heuristics ---------------------------------------------


def test_sensitivity_penalty_zero_is_previous_improved(test_like):
    p = au.sensitivity(test_like, "penalty_scale", [0.0, 1.0], algorithms=["modified_astar"])
    zero = p[p.penalty_scale == 0.0].set_index("instance")
    imp = ast.run_experiment(test_like, ["improved_astar"], "thesis", timing=False,
                             progress=False).set_index("instance")
    np.testing.assert_array_equal(zero.expanded.loc[imp.index], imp.expanded)
    np.testing.assert_array_equal(zero.moves.loc[imp.index], imp.moves)
    one = p[p.penalty_scale == 1.0].set_index("instance")
    mod = ast.run_experiment(test_like, ["modified_astar"], "thesis", timing=False,
                             progress=False).set_index("instance")
    np.testing.assert_array_equal(one.expanded.loc[mod.index], mod.expanded)
    assert p[p.algorithm == "astar"].penalty_scale.isna().all()


def test_sensitivity_weight(test_like):
    w = au.sensitivity(test_like, "weight", [0.5, 2.0])
    assert set(w.algorithm) == {"astar", "improved_astar", "modified_astar"}
    assert len(w) == len(test_like) * 5
    row = w[(w.algorithm == "improved_astar") & (w.weight == 2.0)].iloc[0]
    inst = next(i for i in test_like if i.name == row.instance)
    ref = ast.search(inst.grid, inst.start, inst.goal, "improved_astar", "thesis", weight=2.0)
    base = ast.search(inst.grid, inst.start, inst.goal, "astar", "thesis")
    assert row.expanded == ref.expanded
    assert row.expanded_vs_astar == pytest.approx(ref.expanded / base.expanded)
    s = ast.summarize(w, by=["weight", "algorithm"], metrics=["expanded_vs_astar"])
    fig = check_figure(lambda: vau.sensitivity_figure(
        s, s.rename(columns={"weight": "penalty_scale"}), metrics=("expanded_vs_astar",)))
    assert len(fig.axes) == 2
    with pytest.raises(ast.AstarStudyError, match="param"):
        au.sensitivity(test_like, "w", [1.0])


def test_compare_settings_admissible(test_like):
    cheb = ast.THESIS.replace(heuristic="chebyshev")
    st = au.compare_settings({"manhattan": ("thesis", test_like), "chebyshev": (cheb, test_like)},
                             algorithms=ALGS)
    assert set(st.setting) == {"manhattan", "chebyshev"}
    a = st[(st.setting == "chebyshev") & (st.algorithm == "astar")]
    # Chebyshev is admissible and consistent under unit steps: A* finds the minimum moves
    # (the goal is tested on generation, which with unit steps costs nothing here)
    assert (a.suboptimality.abs() < 1e-12).all()
    s = ast.summarize(st, by=["setting", "algorithm"], metrics=["expanded_vs_astar",
                                                                 "suboptimality"])
    fig = check_figure(lambda: vau.admissible_figure(s))
    assert len(fig.axes) == 2
    assert len(fig.axes[0].patches) == 2 * len(ALGS)
    # the bars of a setting stand left to right in the legend's order
    ax = fig.axes[0]
    by_label = {c.get_label(): c for c in ax.containers}
    legend = [t.get_text() for t in fig.legends[0].get_texts()]
    lefts = [min(p.get_x() for p in by_label[lab].patches) for lab in legend]
    assert lefts == sorted(lefts) and len(legend) == len(ALGS)
    # every value label sits above its bar's error bar, none below 0
    for coll in ax.collections:
        for seg in getattr(coll, "get_segments", list)():
            assert min(seg[:, 1]) >= 0.0
    tops = {round(p.get_x() + p.get_width() / 2, 6): p.get_height() for p in ax.patches}
    for text in ax.texts:
        x, y = text.xy
        assert y >= tops[round(x, 6)] - 1e-12 and text.get_text() == f"{tops[round(x, 6)]:.2f}"
