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
    "thesis_test1",
    "thesis_counts",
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
