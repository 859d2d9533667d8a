"""Chapter 5 of the thesis on many seeded maps: instances, runs, tables in its layout.

The thesis gives, per test, only the size, start, goal and obstacle density of one map it
does not publish; so each test is rebuilt as many seeded random maps with exactly those
parameters, solvable under the conventions, and reported as a distribution.

References
----------
Thesis, Chapter 5 (seven tests and the summary claims).
"""

from __future__ import annotations

import numpy as np

from ..lazy import pd
from . import paper
from .experiment import Instance, random_instances, run_experiment, summarize
from .outputs import write_results

#: The three algorithms of Chapter 5, in the thesis's column order, as package names.
ALGORITHMS = ("improved_astar", "modified_astar", "astar")

#: Our metrics shown against each thesis metric. "Path length" is shown as moves and as
#: moves - 1 (every printed length fits the latter; see study/data/paper/README.md).
METRIC_ROWS = (
    ("time_s", "time_s", "time (s), kernel-timed"),
    ("path_length", "moves", "path length = moves"),
    ("path_length", "moves_minus_1", "path length = moves - 1"),
    ("traversed", "expanded", "traversed = expanded"),
    ("traversed", "generated", "traversed = generated"),
    ("traversed", "pushes", "traversed = pushes"),
)


def instances(n_maps: int, seed0: int = 0, conventions="thesis",
              block: int = 1) -> list[Instance]:
    """``n_maps`` seeded random maps per Chapter 5 test (size, start, goal, density as
    printed, 0-based), solvable under ``conventions``; metadata ``test``, ``seed``.

    Map ``k`` of test ``t`` has seed ``seed0 + 1000 t + k``. ``block`` > 1 draws the
    obstacles in b x b squares (:func:`astar_study.random_grid`), the same density in
    clumps: a model of maps that are not uniformly random (``astar_study.study.fit``)."""
    tests = paper.chapter5_wide().drop_duplicates("test")
    out = []
    for t in tests.itertuples():
        seeds = range(seed0 + 1000 * t.test, seed0 + 1000 * t.test + n_maps)
        out += random_instances(
            (int(t.rows), int(t.cols)), float(t.density), seeds,
            start=(int(t.start_row), int(t.start_col)), goal=(int(t.goal_row), int(t.goal_col)),
            conventions=conventions, name=f"test{t.test}", block=block, test=int(t.test),
        )
    return out


#: References run beside the three: how much an uninformed search touches.
REFERENCES = ("dijkstra",)


def run(n_maps: int, conventions="thesis", repeats: int = 5, progress: bool = True,
        out=None, references=REFERENCES, **options) -> pd.DataFrame:
    """Run the three Chapter 5 algorithms (and ``references``) on :func:`instances`; the
    runner's table plus ``moves_minus_1`` and ``free_cells`` columns, also written to the
    CSV file ``out`` if given (:func:`astar_study.write_results`)."""
    insts = instances(n_maps, conventions=conventions)
    df = run_experiment(insts, list(ALGORITHMS) + list(references), conventions,
                        repeats=repeats, progress=progress, out=None, **options)
    df["moves_minus_1"] = np.where(df["found"], df["moves"] - 1, np.nan)
    free = {i.name: int((~i.grid).sum()) for i in insts}
    df["free_cells"] = df["instance"].map(free)
    if out is not None:
        write_results(df, out)
    return df


def table(df: pd.DataFrame, test: int, ci: float = 0.95) -> pd.DataFrame:
    """One test in the thesis's layout: a row per metric reading, per algorithm the
    thesis's value, our mean and the ``ci`` confidence interval of the mean."""
    thesis = paper.chapter5_wide().query("test == @test").set_index("package_algorithm")
    sub = df[df["test"] == test]
    summ = summarize(sub, by=("algorithm",), metrics=[m for _, m, _ in METRIC_ROWS], ci=ci)
    summ = summ.set_index(["algorithm", "metric"])
    rows = []
    for thesis_metric, ours, label in METRIC_ROWS:
        row = {"metric": label}
        for alg in ALGORITHMS:
            s = summ.loc[(alg, ours)]
            name = paper._PACKAGE_TO_THESIS[alg]
            row[(name, "thesis")] = thesis.loc[alg, thesis_metric]
            row[(name, "ours mean")] = s["mean"]
            row[(name, f"ours {int(ci * 100)}% CI")] = f"[{s.ci_low:.4g}, {s.ci_high:.4g}]"
        rows.append(row)
    out = pd.DataFrame(rows).set_index("metric")
    out.columns = pd.MultiIndex.from_tuples(out.columns)
    return out


def per_map_wide(df: pd.DataFrame, traversed: str = "expanded",
                 path_length: str = "moves") -> pd.DataFrame:
    """Our runs shaped like :func:`astar_study.paper.chapter5_wide` (one row per test x
    seed x algorithm, columns ``time_s``, ``path_length``, ``traversed``), for
    :func:`astar_study.paper.recompute_summary` with ``by=("test", "seed")``."""
    wide = df.loc[df["algorithm"].isin(ALGORITHMS),
                  ["test", "seed", "algorithm", "time_s", path_length, traversed]].copy()
    wide = wide.rename(columns={"algorithm": "package_algorithm", path_length: "path_length",
                                traversed: "traversed"})
    return wide


def summary_comparison(df: pd.DataFrame, traversed: str = "expanded") -> pd.DataFrame:
    """The thesis's six summary claims beside the same quantities recomputed from the
    thesis's tables and from our runs (mean of per-map ratios, and for path length also
    the mean difference in moves)."""
    claims = paper.summary_claims()
    ours = paper.recompute_summary(per_map_wide(df, traversed), ["mean_of_ratios",
                                   "mean_difference"], by=("test", "seed"))
    theirs = paper.recompute_summary(paper.chapter5_wide(), ["mean_of_ratios",
                                     "mean_difference"])
    theirs_fixed = paper.recompute_summary(paper.chapter5_wide(corrected=True),
                                           ["mean_of_ratios", "mean_difference"])
    key = ["quantity", "baseline", "method"]
    merged = (theirs.rename(columns={"value": "thesis tables"})[key + ["thesis tables"]]
              .merge(theirs_fixed.rename(columns={"value": "thesis tables, typos fixed"})[
                  key + ["thesis tables, typos fixed"]], on=key)
              .merge(ours.rename(columns={"value": "ours", "n": "our pairs"})[
                  key + ["ours", "our pairs"]], on=key))
    claimed = claims[["quantity", "baseline", "signed_percent"]].rename(
        columns={"signed_percent": "claimed"})
    return claimed.merge(merged, on=["quantity", "baseline"], how="right")


def scale_table(df: pd.DataFrame) -> pd.DataFrame:
    """Per test: the thesis's A* "traversed" count beside the free cells of our maps and
    Dijkstra's and A*'s expansions (means over the maps), to put the printed counts on a
    scale."""
    astar = df[df.algorithm == "astar"].groupby("test")
    free = astar["free_cells"].mean()
    dij = df[df.algorithm == "dijkstra"].groupby("test")["expanded"].mean()
    thesis_astar = paper.chapter5_wide().query("algorithm == 'astar'").set_index("test")[
        "traversed"]
    return pd.DataFrame({"thesis A* traversed": thesis_astar, "free cells (ours, mean)": free,
                         "thesis / free cells": thesis_astar / free,
                         "dijkstra expanded (ours)": dij,
                         "A* expanded (ours)": astar["expanded"].mean()})


def modified_wins(df: pd.DataFrame, metric: str = "expanded") -> pd.Series:
    """Share of the maps on which the modified A* does better (fewer ``metric``) than A*,
    better than the previous improved A*, and the same as it."""
    t = df.pivot_table(index="instance", columns="algorithm", values=metric)
    return pd.Series({
        f"modified < A* ({metric})": (t.modified_astar < t.astar).mean(),
        f"modified < improved ({metric})": (t.modified_astar < t.improved_astar).mean(),
        f"modified == improved ({metric})": (t.modified_astar == t.improved_astar).mean()})
