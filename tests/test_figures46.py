"""Figures 4.6 / 4.7 (study.figures46 and viz.figures46): the thesis's counts, the tables on
the reconstructed map, the seeded maps and the ordering shares."""

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
import pytest  # noqa: E402

import astar_study as ast  # noqa: E402
from astar_study.study import figures46 as f46  # noqa: E402
from astar_study.study import paper  # noqa: E402
from astar_study.viz import figures46 as f46_viz  # noqa: E402
from figure_checks import check_figure, legend_texts, tick_labels  # noqa: E402


@pytest.fixture(scope="module")
def fig46():
    return paper.fig46_map()


@pytest.fixture(scope="module")
def test1():
    return f46.thesis_test1()


@pytest.fixture(scope="module")
def seeded():
    runs = f46.seeded_runs((20, 20), 0.03, range(4), (0, 7), (19, 19))
    return runs


def test_thesis_counts_are_test1_and_the_figures(test1):
    counts = f46.thesis_counts(test1)
    assert counts == f46.thesis_counts()
    assert set(counts) == set(f46.ALGORITHMS)
    figures = paper.figures()
    for row in figures.itertuples():
        assert counts[row.package_algorithm] == row.traversed


def test_thesis_test1_refuses_figures_that_disagree(monkeypatch):
    wrong = paper.figures().assign(traversed=lambda d: d.traversed + 1)
    monkeypatch.setattr(paper, "figures", lambda: wrong)
    with pytest.raises(ast.AstarStudyError, match="figures.csv"):
        f46.thesis_test1()


def test_counts_table_is_the_searches(fig46, test1):
    g, s, t = fig46["grid"], fig46["start"], fig46["goal"]
    counts = f46.counts_table(g, s, t, test1)
    assert len(counts) == 2 * len(f46.ALGORITHMS)
    for row in counts.itertuples():
        r = ast.search(g, s, t, row.algorithm, row.conventions)
        assert (row.expanded, row.generated, row.pushes, row.reopened, row.moves) == (
            r.expanded, r.generated, r.pushes, r.reopened, r.moves)
        assert row.thesis_traversed == test1.loc[row.algorithm, "traversed"]
        assert row.thesis_path_length == test1.loc[row.algorithm, "path_length"]
    # 19 rows down from (1,8) to (20,20): no 8-connected path is shorter
    assert (counts[counts.conventions == "thesis"].moves == 19).all()


def test_readings_table_and_the_uninformed_reading(fig46):
    g, s, t = fig46["grid"], fig46["start"], fig46["goal"]
    thesis = f46.thesis_counts()
    readings = f46.readings_table(g, s, t, thesis)
    assert len(readings) == len(f46.READINGS) * len(f46.ALGORITHMS) * len(f46.METRICS)
    assert np.allclose(readings.rel_error, (readings.ours - readings.thesis).abs()
                       / readings.thesis)
    # h = 0 on an almost empty map: every free cell gets generated
    zero = readings[(readings.reading == "thesis, zero h (uninformed)")
                    & (readings.metric == "generated")]
    assert (zero.ours == int((~g).sum())).all()
    wide = f46.readings_wide(readings)
    assert list(wide.columns[:3]) == list(f46.ALGORITHMS)
    assert len(wide) == len(f46.READINGS) * len(f46.METRICS)
    row = wide.loc[("movingai", "expanded")]
    assert row["thesis order holds"] == bool(
        row.modified_astar < row.improved_astar < row.astar)
    reading, metric, distance = f46.closest_reading(wide)
    assert distance == wide["mean rel. distance"].min()
    assert wide.loc[(reading, metric), "mean rel. distance"] == distance


def _runs(rows):
    """A table like run_experiment's from (conventions, instance, algorithm, expanded,
    found)."""
    df = pd.DataFrame(rows, columns=["conventions", "instance", "algorithm", "expanded",
                                     "found"])
    return df.assign(generated=df.expanded * 2, pushes=df.expanded * 3)


def test_ordering_shares_on_known_counts():
    rows = []
    for inst, (a, i, mo) in enumerate([(3, 2, 1), (3, 2, 2), (1, 2, 3), (3, 1, 2)]):
        rows += [("thesis", f"m{inst}", "astar", a, True),
                 ("thesis", f"m{inst}", "improved_astar", i, True),
                 ("thesis", f"m{inst}", "modified_astar", mo, True)]
    share = f46.ordering(_runs(rows), ["expanded"])
    assert share[("expanded", "modified < improved < A*")] == 0.25  # only m0
    assert share[("expanded", "modified < improved")] == 0.25  # m0
    assert share[("expanded", "improved < A*")] == 0.75  # m0, m1, m3
    assert share[("expanded", "modified < A*")] == 0.75  # m0, m1, m3
    counts = _runs(rows[:3]).drop(columns="instance")
    shares = f46.ordering_shares(_runs(rows), counts, conventions=("thesis",),
                                 metrics=["expanded"])
    assert list(shares.columns) == ["thesis", "reconstructed (thesis)"]
    assert shares.index.names == ["metric", "claim"]
    assert (shares["reconstructed (thesis)"] == 1.0).all()  # m0 satisfies every claim


def test_solved_only_drops_maps_per_conventions():
    rows = [("thesis", "m0", "astar", 5, True), ("thesis", "m0", "jps", 5, False),
            ("thesis", "m1", "astar", 5, True), ("movingai", "m0", "astar", 5, True)]
    kept = f46.solved_only(_runs(rows))
    assert set(zip(kept.conventions, kept.instance)) == {("thesis", "m1"), ("movingai", "m0")}


def test_seeded_runs_summary_and_headline(seeded, test1):
    assert len(seeded) == 4 * len(f46.ALGORITHMS) * 2
    assert seeded[seeded.conventions == "thesis"].found.all()  # solvable by construction
    runs = f46.solved_only(seeded)
    summary = f46.seeded_summary(runs, test1)
    moves = summary[summary.metric == "moves"]
    assert (moves.thesis == [test1.loc[a, "path_length"] for a in moves.algorithm]).all()
    counts = summary[summary.metric != "moves"]
    assert (counts.thesis == [test1.loc[a, "traversed"] for a in counts.algorithm]).all()
    shares = f46.ordering_shares(runs, f46.counts_table(*_map(), test1))
    head = f46.headline(runs, summary, shares)
    for conv in ("thesis", "movingai"):
        sub = runs[(runs.conventions == conv) & (runs.algorithm == "astar")]
        assert head.loc[(conv, "expanded"), "astar"] == pytest.approx(sub.expanded.mean())
        assert head.loc[(conv, "expanded"), "maps"] == sub.instance.nunique()
        assert head.loc[(conv, "pushes"), "thesis order holds"] == shares.loc[
            ("pushes", "modified < improved < A*"), conv]


def _map():
    m = paper.fig46_map()
    return m["grid"], m["start"], m["goal"]


def test_viz_reconstructed_marks_the_guessed_obstacle(fig46):
    ax = f46_viz.plot_reconstructed(fig46)
    crosses = [ln for ln in ax.lines if ln.get_marker() == "x"]
    assert len(crosses) == 1
    cells = set(zip(crosses[0].get_ydata().tolist(), crosses[0].get_xdata().tolist()))
    assert cells == {tuple(c) for c in np.argwhere(fig46["grid"] & ~fig46["legible"]).tolist()}
    plt.close(ax.figure)


def test_viz_side_by_side_text(fig46):
    g, s, t = fig46["grid"], fig46["start"], fig46["goal"]
    results = f46.search_all(g, s, t, trace=True)
    text = f46_viz.side_by_side_text(g, s, t, results).splitlines()
    assert len(text) == 1 + g.shape[0]
    assert text[0].split() == list(f46.ALGORITHMS)
    assert text[1 + s[0]].count("S") == len(results)


def test_viz_seeded_distribution_title(seeded):
    fig = f46_viz.plot_seeded_distribution(seeded, f46.METRICS, f46.ALGORITHMS,
                                           f46.thesis_counts(), 0.03)
    assert fig.get_suptitle().startswith(f"{seeded.instance.nunique()} seeded 20 × 20 maps")
    plt.close(fig)


# --- the printed Fig 4.6 as its OCR shows it -------------------------------------------------


def test_ocr_pattern_holds_what_the_reconstruction_notes_count():
    ocr = f46.ocr_pattern()
    assert ocr.shape[0] == 200
    classes = [c for cell in ocr["classes"] for c in cell]
    # fig46_reconstructed.md: 155 '*' (with '×') and 11 '#'
    assert classes.count("traversed") == 155 and classes.count("obstacle") == 11
    at = ocr.set_index(["ocr_row", "ocr_col"])
    assert at.loc[(1, 8), "glyphs"] == ["*", "S", "#"]  # S in the start's column 8
    assert at.loc[(10, 20), "glyphs"] == ["G"]  # G in the goal's cell (20,20)
    assert at.loc[(10, 19), "classes"] == ["obstacle"]
    assert (ocr.loc[ocr.symbols == "", "classes"].map(len) == 0).all()
    bands = ocr.drop_duplicates("ocr_row")[["first_row", "last_row"]].to_numpy().tolist()
    assert bands[0] == [1, 3] and bands[-1] == [20, 20]
    # the '#' the OCR shows are the reconstruction's legible obstacles, column for column
    legible = paper.fig46_map()["legible"]
    ocr_cols = sorted(int(r.ocr_col) for r in ocr.itertuples() for c in r.classes
                      if c == "obstacle")
    assert ocr_cols == sorted(int(c) + 1 for c in np.nonzero(legible)[1])


def test_ocr_cells_stack_the_glyphs_in_their_band():
    cells = f46.ocr_cells()
    start = cells[cells.cls == "start"].iloc[0]
    assert start.col == 8 and (start.top, start.bottom) == (1.0, 2.0)  # middle of rows 1-3
    # every band is tiled by its cell's slices, lost cells included
    for _, part in cells.groupby(["ocr_row", "col"]):
        assert part.top.min() == part.first_row.iloc[0] - 1
        assert np.isclose((part.bottom - part.top).sum(),
                          part.bottom.max() - part.top.min())
    assert set(cells.cls) == {"traversed", "free", "obstacle", "start", "goal", "lost",
                              "unreadable"}


def test_ocr_pattern_refuses_a_broken_file(tmp_path, monkeypatch):
    bad = tmp_path / "fig46_ocr.csv"
    rows = paper.data_file("maps", "fig46_ocr.csv").read_text(encoding="utf-8").splitlines()
    bad.write_text("\n".join(rows[:-1]) + "\n", encoding="utf-8")
    monkeypatch.setattr(paper, "data_file", lambda *parts: bad)
    with pytest.raises(ast.AstarStudyError, match="fig46_ocr.csv: needs each of the 10 x 20"):
        f46.ocr_pattern()


def test_viz_thesis_beside_ours_merges_identical_searches(fig46):
    g, s, t = fig46["grid"], fig46["start"], fig46["goal"]
    counts = f46.thesis_counts()
    thesis_conv = f46.search_all(g, s, t, trace=True)
    # on this map the three THESIS searches are one and the same, cell for cell
    sets = [ast.viz.cell_sets(r, g) for r in thesis_conv.values()]
    same = all(np.array_equal(a[k], sets[0][k]) for a in sets for k in ("expanded",
                                                                        "generated"))
    fig = check_figure(lambda: f46_viz.plot_thesis_beside_ours(fig46, thesis_conv, counts))
    assert len(fig.axes) == (2 if same else 1 + len(thesis_conv))
    title = fig.axes[1].get_title().replace("\u00a0", " ").replace("\n", " ")
    assert "A*, improved A* (thesis §4.1) and modified A* (thesis §4.4)" in title
    assert "thesis: 388 / 222 / 131 traversed" in title
    movingai = f46.search_all(g, s, t, conventions="movingai", trace=True)
    fig = f46_viz.plot_thesis_beside_ours(fig46, movingai, counts, "movingai")
    assert len(fig.axes) == 1 + len({r.expanded for r in movingai.values()})
    for ax in fig.axes:
        assert tick_labels(ax)[0] == "1" and ax.get_xlabel() == "column (1-based)"
    # the guessed obstacle is crossed in every panel of ours, nowhere in the thesis's
    guessed = {tuple(c) for c in np.argwhere(g & ~fig46["legible"]).tolist()}
    for ax in fig.axes[1:]:
        crosses = [ln for ln in ax.lines if ln.get_marker() == "x"]
        assert {(int(y), int(x)) for ln in crosses
                for x, y in zip(ln.get_xdata(), ln.get_ydata())} == guessed
    assert not [ln for ln in fig.axes[0].lines if ln.get_marker() == "x"]
    texts = legend_texts(fig)
    assert "ours: obstacle guessed" in texts and "thesis: traversed (*)" in texts


def test_viz_seeded_distribution_is_styled(seeded):
    fig = check_figure(lambda: f46_viz.plot_seeded_distribution(
        seeded, f46.METRICS, f46.ALGORITHMS, f46.thesis_counts(), 0.03))
    for ax, alg in zip(fig.axes, f46.ALGORITHMS):  # the far thesis counts, named at the edge
        assert ax.get_xlim()[1] < f46.thesis_counts()[alg]
        assert f"thesis: {f46.thesis_counts()[alg]} →" in [t.get_text() for t in ax.texts]
