"""Figures 4.6 and 4.7 of the thesis: the reconstructed map, other readings of it, seeded
maps like it, and how often the thesis's ordering holds.

The thesis shows its search on one 20 x 20 map (start (1,8), goal (20,20), 1-based) and
prints how many cells each algorithm "traversed": 222 for the previous improved A\\*
(Fig 4.6), 131 for the modified one (Fig 4.7); Chapter 5 Test 1 prints the same pair for
a 20 x 20 map of density 3 %, and 388 for A\\*. The thesis does not say what "traversed"
counts, so every table here carries three counts: ``expanded`` (cells closed),
``generated`` (cells ever put in the open list) and ``pushes`` (open-list insertions,
duplicates included). The map itself is :func:`astar_study.study.paper.fig46_map`.

Notebook 02 runs these functions and writes their tables; the drawings are in
:mod:`astar_study.viz.figures46`.

References
----------
Thesis §4.4 (Fig 4.6 and 4.7), Chapter 5 Test 1.
"""

from __future__ import annotations

from collections.abc import Mapping

from ..conventions import MOVINGAI, THESIS
from ..errors import AstarStudyError
from ..lazy import pd
from ..search import search
from . import paper
from .experiment import random_instances, run_experiment, summarize

__all__ = [
    "ALGORITHMS",
    "METRICS",
    "READINGS",
    "OCR_CLASSES",
    "thesis_test1",
    "thesis_counts",
    "ocr_pattern",
    "ocr_cells",
    "search_all",
    "counts_table",
    "readings_table",
    "readings_wide",
    "closest_reading",
    "seeded_runs",
    "solved_only",
    "seeded_summary",
    "ordering",
    "ordering_shares",
    "headline",
]

#: The three algorithms of the figures and of Test 1, as package names.
ALGORITHMS = ("astar", "improved_astar", "modified_astar")

#: The three counts that "traversed" may mean.
METRICS = ("expanded", "generated", "pushes")

#: A few readings of the thesis's conventions, tried on the one map (notebook 05 searches
#: the options systematically, on many maps).
READINGS = {
    "thesis": THESIS,
    "thesis, goal on expansion": THESIS.replace(goal_test="expand"),
    "thesis, 4-connected": THESIS.replace(connectivity=4),
    "thesis, Chebyshev h": THESIS.replace(heuristic="chebyshev"),
    "thesis, Euclidean h, no corner cutting": THESIS.replace(heuristic="euclidean",
                                                             corner_cutting="never"),
    "thesis, zero h (uninformed)": THESIS.replace(heuristic="zero"),
    "movingai": MOVINGAI,
}

#: The thesis's claim per map, as (label, [(smaller, larger), ...]) over package names.
_CLAIMS = (
    ("modified < improved < A*", (("modified_astar", "improved_astar"),
                                  ("improved_astar", "astar"))),
    ("modified < improved", (("modified_astar", "improved_astar"),)),
    ("improved < A*", (("improved_astar", "astar"),)),
    ("modified < A*", (("modified_astar", "astar"),)),
)


#: What each glyph of the OCR of Fig 4.6 stands for (the figure's key: ``*`` traversed,
#: ``#`` obstacle, ``.`` free and untraversed, S, G). The OCR writes ``*`` also as ``×``
#: and the dots as ``÷``, ``•`` or ``:``; any other glyph (``1``, ``2``, ``4``, ``ł``) is
#: "unreadable", an empty cell "lost".
OCR_CLASSES = {"*": "traversed", "×": "traversed", "#": "obstacle", "S": "start",
               "G": "goal", ".": "free", "÷": "free", "•": "free", ":": "free"}

_OCR_COLUMNS = ("ocr_row", "ocr_col", "first_row", "last_row", "symbols")


def ocr_pattern() -> pd.DataFrame:
    """The printed Fig 4.6 as its OCR shows it: one row per cell of the OCR's table.

    The thesis's figure survives only as a garbled OCR table of 10 rows x 20 columns
    (``study/data/maps/fig46_ocr.csv``, transcribed symbol for symbol; see
    ``fig46_reconstructed.md``). Its columns are the grid's columns; each of its rows is a
    band of grid rows (rows 1-3, then pairs 4-5 ... 18-19, then row 20: the
    reconstruction's assumption, each band could be a row off).

    Returns
    -------
    DataFrame
        ``ocr_row``, ``ocr_col`` (1-based, 10 x 20), ``first_row``, ``last_row`` (the band
        of grid rows, 1-based), ``symbols`` (the cell's glyphs as printed, spaces kept,
        ``""`` where the OCR kept nothing), ``glyphs`` (list of the glyphs, spaces
        dropped) and ``classes`` (list of :data:`OCR_CLASSES` values, one per glyph).

    Raises
    ------
    AstarStudyError
        If the file does not have 10 x 20 cells or its bands do not tile rows 1-20.

    References
    ----------
    Thesis §4.4, Fig 4.6 (the previous improved A*; 222 traversed printed).

    Examples
    --------
    >>> ocr = ocr_pattern()
    >>> ocr.shape[0], sum(c.count("traversed") for c in ocr.classes)
    (200, 155)
    """
    path = paper.data_file("maps", "fig46_ocr.csv")
    df = pd.read_csv(path, dtype={"symbols": str}, keep_default_na=False)
    if tuple(df.columns) != _OCR_COLUMNS:
        raise AstarStudyError(f"{path}: columns must be {list(_OCR_COLUMNS)}, got "
                              f"{list(df.columns)}")
    if len(df) != 200 or set(zip(df.ocr_row, df.ocr_col)) != {
            (r, c) for r in range(1, 11) for c in range(1, 21)}:
        raise AstarStudyError(f"{path}: needs each of the 10 x 20 OCR cells once")
    bands = df.drop_duplicates("ocr_row").sort_values("ocr_row")
    if (bands.first_row.iloc[0] != 1 or bands.last_row.iloc[-1] != 20
            or (bands.first_row.to_numpy()[1:] != bands.last_row.to_numpy()[:-1] + 1).any()):
        raise AstarStudyError(f"{path}: the bands of grid rows must tile rows 1-20 in order")
    df["glyphs"] = [[g for g in s if not g.isspace()] for s in df["symbols"]]
    df["classes"] = [[OCR_CLASSES.get(g, "unreadable") for g in gl] for gl in df["glyphs"]]
    return df.sort_values(["ocr_row", "ocr_col"], ignore_index=True)


def ocr_cells(ocr: pd.DataFrame | None = None) -> pd.DataFrame:
    """:func:`ocr_pattern` spread over the grid: one row per glyph, placed in its band.

    A cell's glyphs are stacked top to bottom in reading order, each taking an equal
    slice of the band (``top``, ``bottom`` in grid rows, 0-based edges: row 1 spans 0 to
    1); a cell the OCR lost is one ``"lost"`` slice over the whole band.

    Returns
    -------
    DataFrame
        ``ocr_row``, ``col`` (1-based), ``first_row`` (the band's first grid row,
        1-based), ``top``, ``bottom``, ``glyph``, ``cls``.
    """
    ocr = ocr_pattern() if ocr is None else ocr
    rows = []
    for r in ocr.itertuples():
        top, height = r.first_row - 1, r.last_row - r.first_row + 1
        items = list(zip(r.glyphs, r.classes)) or [("", "lost")]
        step = height / len(items)
        for k, (glyph, cls) in enumerate(items):
            rows.append(dict(ocr_row=int(r.ocr_row), col=int(r.ocr_col),
                             first_row=int(r.first_row), top=top + k * step,
                             bottom=top + (k + 1) * step, glyph=glyph, cls=cls))
    return pd.DataFrame(rows)


def thesis_test1() -> pd.DataFrame:
    """Chapter 5 Test 1 as :func:`paper.chapter5_wide` prints it, indexed by package
    algorithm (``traversed``, ``path_length``, ``time_s``, ...).

    Raises
    ------
    AstarStudyError
        If the traversed counts printed with Figures 4.6 and 4.7 differ from Test 1's: the
        tables here rely on the two being the same experiment.
    """
    chapter5 = paper.chapter5_wide()
    test1 = chapter5[chapter5.test == 1].set_index("package_algorithm")
    figures = paper.figures()
    printed = dict(zip(figures.package_algorithm, figures.traversed))
    if printed != {k: int(test1.loc[k, "traversed"]) for k in printed}:
        raise AstarStudyError(
            f"the figures' traversed counts {printed} differ from Chapter 5 Test 1's "
            f"{test1['traversed'].to_dict()}: check study/data/paper/figures.csv"
        )
    return test1


def thesis_counts(test1: pd.DataFrame | None = None) -> dict:
    """The thesis's traversed count per package algorithm (Test 1 = Figures 4.6 / 4.7)."""
    test1 = thesis_test1() if test1 is None else test1
    return test1["traversed"].astype(int).to_dict()


def search_all(grid, start, goal, algorithms=ALGORITHMS, conventions="thesis",
               trace: bool = False) -> dict:
    """One :func:`astar_study.search` per algorithm, as ``{algorithm: SearchResult}``."""
    return {a: search(grid, start, goal, a, conventions, trace=trace) for a in algorithms}


def counts_table(grid, start, goal, test1: pd.DataFrame, algorithms=ALGORITHMS,
                 conventions=("thesis", "movingai")) -> pd.DataFrame:
    """Our counts beside the thesis's on one map, one row per conventions x algorithm.

    Parameters
    ----------
    grid, start, goal
        The map, e.g. from :func:`paper.fig46_map`.
    test1 : DataFrame
        :func:`thesis_test1`.
    algorithms : sequence of str
    conventions : sequence of str or Conventions

    Returns
    -------
    DataFrame
        Columns ``conventions``, ``algorithm``, ``thesis_traversed``, ``expanded``,
        ``generated``, ``pushes``, ``reopened``, ``moves``, ``thesis_path_length``.
    """
    rows = []
    for conv in conventions:
        for a in algorithms:
            r = search(grid, start, goal, a, conv)
            rows.append(dict(conventions=conv, algorithm=a,
                             thesis_traversed=int(test1.loc[a, "traversed"]),
                             expanded=r.expanded, generated=r.generated, pushes=r.pushes,
                             reopened=r.reopened, moves=r.moves,
                             thesis_path_length=int(test1.loc[a, "path_length"])))
    return pd.DataFrame(rows)


def readings_table(grid, start, goal, thesis: Mapping, readings: Mapping = READINGS,
                   algorithms=ALGORITHMS, metrics=METRICS) -> pd.DataFrame:
    """Every reading x algorithm x metric on one map, long format.

    Parameters
    ----------
    thesis : dict of str -> int
        :func:`thesis_counts`.
    readings : dict of str -> Conventions
        Default :data:`READINGS`.

    Returns
    -------
    DataFrame
        Columns ``reading``, ``algorithm``, ``metric``, ``ours``, ``thesis`` and
        ``rel_error`` = ``|ours - thesis| / thesis``.
    """
    rows = []
    for name, conv in readings.items():
        for a in algorithms:
            r = search(grid, start, goal, a, conv)
            for metric in metrics:
                rows.append(dict(reading=name, algorithm=a, metric=metric,
                                 ours=getattr(r, metric), thesis=thesis[a]))
    out = pd.DataFrame(rows)
    out["rel_error"] = (out.ours - out.thesis).abs() / out.thesis
    return out


def readings_wide(readings: pd.DataFrame, algorithms=ALGORITHMS) -> pd.DataFrame:
    """:func:`readings_table` with one row per reading x metric: our count per algorithm,
    the mean relative distance to the thesis's three numbers, and whether the thesis's
    order (modified < improved < A\\*, strictly) holds."""
    wide = readings.pivot_table(index=["reading", "metric"], columns="algorithm",
                                values="ours", sort=False)[list(algorithms)]
    wide["mean rel. distance"] = readings.groupby(["reading", "metric"],
                                                 sort=False).rel_error.mean()
    wide["thesis order holds"] = (wide.modified_astar < wide.improved_astar) & (
        wide.improved_astar < wide.astar)
    return wide


def closest_reading(wide: pd.DataFrame) -> tuple:
    """``(reading, metric, mean relative distance)`` of the row of :func:`readings_wide`
    closest to the thesis's numbers."""
    reading, metric = wide["mean rel. distance"].idxmin()
    return reading, metric, float(wide["mean rel. distance"].min())


def seeded_runs(size, density: float, seeds, start, goal, algorithms=ALGORITHMS,
                conventions=("thesis", "movingai")) -> pd.DataFrame:
    """Seeded random maps like the figure's, run under each conventions.

    The maps (``random_instances``: exactly round(density x cells) obstacles, start and
    goal free, redrawn until solvable) are solvable under the *first* conventions; under
    the others a few may not be (see :func:`solved_only`).

    Returns
    -------
    DataFrame
        :func:`astar_study.run_experiment`'s tables (no timing, no optimum), concatenated
        over ``conventions``.
    """
    conventions = list(conventions)
    instances = random_instances(size, density, seeds, start=start, goal=goal,
                                 conventions=conventions[0], name="fig46like")
    return pd.concat([run_experiment(instances, list(algorithms), conv, timing=False,
                                     optimum=False, progress=False)
                      for conv in conventions], ignore_index=True)


def solved_only(runs: pd.DataFrame) -> pd.DataFrame:
    """The rows of maps that every algorithm solved, per conventions: a failed search's
    counts measure something else than a search that reached the goal."""
    solved = runs.groupby(["conventions", "instance"]).found.transform("all")
    return runs[solved]


def seeded_summary(runs: pd.DataFrame, test1: pd.DataFrame, metrics=METRICS) -> pd.DataFrame:
    """Mean and 95 % interval of each count (and of ``moves``) per conventions x
    algorithm, with the thesis's number beside it (``thesis``: its traversed count, or
    for ``moves`` its printed path length)."""
    metrics = list(metrics)
    summary = summarize(runs, by=("conventions", "algorithm"), metrics=metrics + ["moves"])
    summary["thesis"] = [int(test1.loc[a, "traversed"]) if m in metrics
                         else int(test1.loc[a, "path_length"])
                         for a, m in zip(summary.algorithm, summary.metric)]
    return summary


def ordering(df: pd.DataFrame, metrics=METRICS) -> pd.Series:
    """Share of the maps (``df.instance``) on which each of the thesis's claims holds, per
    metric: the full order modified < improved < A\\* and its three pairwise parts."""
    wide = df.pivot_table(index="instance", columns="algorithm", values=list(metrics))
    out = {}
    for metric in metrics:
        for label, pairs in _CLAIMS:
            holds = True
            for smaller, larger in pairs:
                holds = holds & (wide[metric][smaller] < wide[metric][larger])
            out[(metric, label)] = holds.mean()
    return pd.Series(out)


def ordering_shares(runs: pd.DataFrame, counts: pd.DataFrame,
                    conventions=("thesis", "movingai"), metrics=METRICS) -> pd.DataFrame:
    """:func:`ordering` on the seeded maps (one column per conventions) and on the
    reconstructed map (``reconstructed (<conventions>)``: a share of 0 or 1); index
    ``(metric, claim)``."""
    out = pd.DataFrame({conv: ordering(runs[runs.conventions == conv], metrics)
                        for conv in conventions})
    for conv in conventions:
        out[f"reconstructed ({conv})"] = ordering(
            counts[counts.conventions == conv].assign(instance="map"), metrics)
    out.index.names = ["metric", "claim"]
    return out


def headline(runs: pd.DataFrame, summary: pd.DataFrame, shares: pd.DataFrame,
             conventions=("thesis", "movingai"), metrics=METRICS,
             algorithms=ALGORITHMS) -> pd.DataFrame:
    """Per conventions x metric: the mean count of each algorithm over the seeded maps,
    the number of maps, and the share of them on which the thesis's full order holds."""
    means = summary.pivot_table(index=["conventions", "metric"], columns="algorithm",
                                values="mean", sort=False)
    full = shares.xs(_CLAIMS[0][0], level="claim")
    rows = []
    for conv in conventions:
        maps = runs[runs.conventions == conv].instance.nunique()
        for metric in metrics:
            row = dict(conventions=conv, metric=metric, maps=maps)
            row.update({a: means.loc[(conv, metric), a] for a in algorithms})
            row["thesis order holds"] = full.loc[metric, conv]
            rows.append(row)
    return pd.DataFrame(rows).set_index(["conventions", "metric"])
