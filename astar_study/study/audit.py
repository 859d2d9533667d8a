"""The audit of the thesis's numbers (notebook 05).

Whether the thesis's summary claims follow from its own tables (:func:`summary_audit`),
what its path lengths count (:func:`path_length_check`), which reading of its ambiguities
(docs/thesis_reading.md, section "Ambiguities") reproduces its Chapter 5 counts
(:func:`ambiguity_grid`, :func:`reading_means`, :func:`closest_readings`,
:func:`astar_reference`), and how much its conclusions depend on w, on the size of V, and
on the heuristic being inadmissible (:func:`sensitivity`, :func:`compare_settings`), all on
random maps like its seven tests (:func:`chapter5_instances`). The figures are in
:mod:`astar_study.viz.audit`.

Every search goes through :func:`astar_study.run_experiment` /
:func:`astar_study.search_many` (one jitted, parallel call per batch).

References
----------
Thesis §4.1-4.5 (the previous improved and the modified A*), Chapter 5 (Tests 1-7 and the
summary claims).
"""

from __future__ import annotations

import itertools
import warnings
from collections.abc import Iterable, Sequence
from typing import NamedTuple

import numpy as np

from ..batch import search_many
from ..conventions import THESIS, Conventions, as_conventions
from ..errors import AstarStudyError, UnsolvableError
from ..lazy import pd
from . import paper
from .experiment import (
    Instance,
    conventions_label,
    progress_bar,
    random_instances,
    run_experiment,
)
from .sweeps import relative_to

__all__ = [
    "ALL_READINGS",
    "DEFAULT_READING",
    "READING_KEYS",
    "ReadingSpace",
    "THESIS_ALGORITHMS",
    "TRAVERSED_METRICS",
    "astar_reference",
    "ambiguity_grid",
    "chapter5_instances",
    "closest_readings",
    "compare_settings",
    "path_length_check",
    "reading_label",
    "reading_means",
    "select_reading",
    "sensitivity",
    "summary_audit",
    "thesis_traversed",
]

#: The three algorithms of Chapter 5 (package names), in the thesis's column order.
THESIS_ALGORITHMS = tuple(paper.THESIS_TO_PACKAGE.values())

#: What "traversed" in Chapter 5 may count (docs/thesis_reading.md, "Ambiguities"): cells
#: closed, distinct cells put in the open list, or every open-list insertion (duplicates of
#: improved entries included).
TRAVERSED_METRICS = ("expanded", "generated", "pushes")


class ReadingSpace(NamedTuple):
    """The values :func:`ambiguity_grid` enumerates for each ambiguous option; a *reading*
    takes one value of each. The defaults are every value the package offers, its own
    default first: four options of the modified A* and the search loop
    (:func:`astar_study.search`) and two conventions (:class:`astar_study.Conventions`).

    Examples
    --------
    >>> import math
    >>> math.prod(len(v) for v in ALL_READINGS)
    192
    >>> ReadingSpace(tie_break=("fifo",)).compare
    ('g', 'f')
    """

    optimal_child: tuple = ("min_h", "min_f", "min_h_any")
    compare: tuple = ("g", "f")
    reopen: tuple = (True, False)
    penalty_on_update: tuple = (False, True)
    goal_test: tuple = ("generate", "expand")
    tie_break: tuple = ("fifo", "lifo", "larger_g", "smaller_h")


#: Every reading the package offers (192), the default of :func:`ambiguity_grid`.
ALL_READINGS = ReadingSpace()

#: The options of a reading, in the column order of :func:`ambiguity_grid`.
READING_KEYS = ReadingSpace._fields

#: The package's defaults for those options (the THESIS preset and ``search``'s defaults).
DEFAULT_READING = dict(optimal_child="min_h", compare="g", reopen=True,
                       penalty_on_update=False, goal_test="generate", tie_break="fifo")


# --- the thesis's own tables --------------------------------------------------------------


def summary_audit() -> pd.DataFrame:
    """The thesis's summary claims beside their recomputation from its own tables.

    The tables are taken as printed, with each likely typo corrected alone, and with both
    (``astar_study/study/data/paper/README.md``): Test 1 modified time 0.00000131 ->
    0.0000131, Test 5 A* time 0.000259 -> 0.0000259. Each variant is averaged three ways
    (:func:`astar_study.paper.recompute_summary`).

    Returns
    -------
    DataFrame
        Long: ``quantity``, ``baseline``, ``variant`` (``"as printed"``, ``"Test 1 fixed"``,
        ``"Test 5 fixed"``, ``"both fixed"``), ``method``, ``value`` (signed percent, or
        moves / cells / seconds for ``mean_difference``), ``unit``, ``claim`` (the printed
        claim, signed), ``claim_minus_value``.

    References
    ----------
    Thesis, Chapter 5 (Tests 1-7 and "Based on these 7 cases ...").
    """
    long = paper.chapter5()
    fixes = long[long["likely_value"].notna()]
    variants = {"as printed": [], "both fixed": list(fixes.index)}
    for idx, row in fixes.iterrows():
        variants[f"Test {int(row.test)} fixed"] = [idx]
    claims = paper.summary_claims().set_index(["quantity", "baseline"])["signed_percent"]
    frames = []
    for name in ("as printed", *sorted(k for k in variants if k.startswith("Test")),
                 "both fixed"):
        tab = long.copy()
        idx = variants[name]
        tab.loc[idx, "value"] = tab.loc[idx, "likely_value"]
        wide = tab.pivot_table(index=["test", "package_algorithm"], columns="metric",
                               values="value", aggfunc="first").reset_index()
        r = paper.recompute_summary(wide, method=list(paper.SUMMARY_METHODS))
        r.insert(2, "variant", name)
        frames.append(r)
    out = pd.concat(frames, ignore_index=True)
    out["claim"] = [claims.get((q, b), np.nan) for q, b in zip(out.quantity, out.baseline)]
    out["claim_minus_value"] = out["claim"] - out["value"]
    return out


def chapter5_instances(
    n_maps: int,
    conventions="thesis",
    seed: int = 0,
    tests: Iterable[int] | None = None,
    on_unsolvable: str = "skip",
) -> list[Instance]:
    """Random maps like the seven Chapter 5 tests: each test's size, density, start and
    goal (:func:`astar_study.paper.chapter5`, 0-based, as printed), solvable under
    ``conventions``.

    Parameters
    ----------
    n_maps : int
        Maps per test.
    conventions : str or Conventions
        For the solvability test (corner cutting decides it).
    seed : int
        Map ``k`` of test ``t`` uses seed ``seed * 100_000 + t * 1000 + k``, so the maps
        are the same whatever the other tests or ``n_maps``.
    tests : iterable of int, optional
        Default all seven.
    on_unsolvable : {"skip", "raise"}
        A test with no solvable map in 1000 draws (Test 6, 56 %, without corner cutting) is
        left out with a warning, or raises :class:`astar_study.UnsolvableError`.

    Returns
    -------
    list of Instance
        Meta: ``test``, ``seed``, ``density``, ``rows``, ``cols``, ``draws``.
    """
    if on_unsolvable not in ("skip", "raise"):
        raise AstarStudyError(f"on_unsolvable must be 'skip' or 'raise', got {on_unsolvable!r}")
    conv = as_conventions(conventions)
    spec = paper.chapter5_wide().drop_duplicates("test").set_index("test")
    tests = list(spec.index) if tests is None else [int(t) for t in tests]
    out: list[Instance] = []
    for t in tests:
        r = spec.loc[t]
        seeds = [int(seed) * 100_000 + int(t) * 1000 + k for k in range(int(n_maps))]
        try:
            out += random_instances((int(r.rows), int(r.cols)), float(r.density), seeds,
                                    (int(r.start_row), int(r.start_col)),
                                    (int(r.goal_row), int(r.goal_col)), conv, True,
                                    name=f"test{t}", test=int(t))
        except UnsolvableError as exc:
            if on_unsolvable == "raise":
                raise
            warnings.warn(f"Test {t} left out under {conventions_label(conv)}: {exc}",
                          stacklevel=2)
    return out


def path_length_check(runs: pd.DataFrame) -> pd.DataFrame:
    """Printed Chapter 5 path lengths against the minimum number of moves.

    Parameters
    ----------
    runs : DataFrame
        :func:`astar_study.run_experiment` rows on :func:`chapter5_instances` under unit step
        costs (THESIS), with the ``test`` column and ``optimum`` (= minimum moves there).

    Returns
    -------
    DataFrame
        One row per test x algorithm: ``test``, ``algorithm`` (package name),
        ``printed`` (the thesis's path length), ``chebyshev`` (the lower bound on moves
        from start to goal on any map), ``min_moves_min`` / ``min_moves_mean`` (the fewest
        moves on our maps, over maps), ``moves_mean`` (our algorithm's mean moves),
        ``printed_minus_moves`` (printed - our mean moves), ``below_bound`` (printed <
        Chebyshev bound: cannot be a number of moves), ``below_bound_as_moves_minus_1``
        (printed + 1 < bound: not even "moves - 1" fits).
    """
    need = ["test", "algorithm_name", "moves", "optimum"]
    missing = [c for c in need if c not in runs.columns]
    if missing:
        raise AstarStudyError(f"runs lacks the columns {missing}")
    wide = paper.chapter5_wide()
    rows = []
    for _, r in wide.iterrows():
        sel = runs[(runs["test"] == r.test) & (runs["algorithm_name"] == r.package_algorithm)]
        sel = sel[sel["moves"] >= 0]
        cheb = max(abs(r.start_row - r.goal_row), abs(r.start_col - r.goal_col))
        rows.append(dict(
            test=int(r.test), algorithm=r.package_algorithm, printed=float(r.path_length),
            chebyshev=int(cheb), maps=len(sel),
            min_moves_min=float(sel["optimum"].min()) if len(sel) else np.nan,
            min_moves_mean=float(sel["optimum"].mean()) if len(sel) else np.nan,
            moves_mean=float(sel["moves"].mean()) if len(sel) else np.nan,
        ))
    out = pd.DataFrame(rows)
    out["printed_minus_moves"] = out["printed"] - out["moves_mean"]
    out["below_bound"] = out["printed"] < out["chebyshev"]
    out["below_bound_as_moves_minus_1"] = out["printed"] + 1 < out["chebyshev"]
    return out


def astar_reference(instances: Sequence[Instance],
                    candidates=(("our A*, THESIS", "astar", "thesis"),
                                ("Dijkstra, THESIS", "dijkstra", "thesis"),
                                ("Dijkstra, MOVINGAI", "dijkstra", "movingai"))) -> pd.DataFrame:
    """The thesis's A* "traversed" counts beside searches that ignore the heuristic.

    Its A* counts are close to the number of free cells (Test 1: 388 = 400 - 12
    obstacles), i.e. to what an uninformed search touches. This table puts, per test, the
    thesis's A* value beside our mean counts of each candidate on the same maps, and the
    number of free cells.

    Parameters
    ----------
    instances : sequence of Instance
        :func:`chapter5_instances` (meta ``test``).
    candidates : sequence of (label, algorithm, conventions)

    Returns
    -------
    DataFrame
        One row per test x candidate x count (``expanded``, ``generated``, and
        ``free cells``): ``test``, ``candidate``, ``count``, ``mean``, ``thesis_astar``,
        ``log_ratio`` (ln(mean / thesis)).
    """
    insts = list(instances)
    th = thesis_traversed()
    th = th[th["algorithm"] == "astar"].set_index("test")["value"]
    tests = np.array([i.meta["test"] for i in insts])
    free = pd.Series([float((~np.asarray(i.grid, bool)).sum()) for i in insts])
    free = free.groupby(tests).mean()
    rows = [dict(test=int(t), candidate="free cells", count="free cells", mean=float(v))
            for t, v in free.items()]
    for label, alg, conv in candidates:
        df = run_experiment(insts, [alg], conv, timing=False, optimum=False, progress=False)
        for count in ("expanded", "generated"):
            for t, v in df.groupby("test")[count].mean().items():
                rows.append(dict(test=int(t), candidate=label, count=count, mean=float(v)))
    out = pd.DataFrame(rows)
    out["thesis_astar"] = out["test"].map(th)
    out["log_ratio"] = np.log(out["mean"] / out["thesis_astar"])
    return out


# --- which reading of the ambiguities -----------------------------------------------------


def reading_label(reading) -> str:
    """A compact name of one reading, e.g. ``"min_h | cmp g | reopen | V new | generate |
    fifo"`` (+ ``" | expanded"`` when it has a ``traversed_metric``)."""
    r = dict(reading)
    parts = [str(r["optimal_child"]), f"cmp {r['compare']}",
             "reopen" if _truthy(r["reopen"]) else "no reopen",
             "V upd" if _truthy(r["penalty_on_update"]) else "V new",
             str(r["goal_test"]), str(r["tie_break"])]
    if "traversed_metric" in r:
        parts.append(str(r["traversed_metric"]))
    return " | ".join(parts)


def _truthy(v) -> bool:
    if isinstance(v, str):
        return v.lower() in ("true", "1", "yes")
    return bool(v)


def _counts(grids, starts, goals, algorithm, conv, weight=1.0, **options):
    """Counts of a batch, cycles included: a parent cycle (compare="f") leaves valid
    counts, only the path cannot be read back, so such queries are flagged, not raised."""
    b = search_many(list(grids), starts, goals, algorithm, conv, weight, on_cycle="flag",
                    **options)
    found = b.found
    return dict(found=found, cycle=b.cycle, moves=b.moves, cost=b.cost, expanded=b.expanded,
                generated=b.generated, pushes=b.pushes, reopened=b.reopened)


def ambiguity_grid(
    instances: Sequence[Instance],
    algorithms: Sequence[str] = THESIS_ALGORITHMS,
    base: Conventions | str = THESIS,
    space: ReadingSpace = ALL_READINGS,
    progress: bool = True,
) -> pd.DataFrame:
    """Run every reading of the thesis's ambiguities on the same instances.

    The ambiguities are described in docs/thesis_reading.md, section "Ambiguities". A
    reading is one value of each of :data:`READING_KEYS`, from ``space``.
    ``optimal_child`` and ``penalty_on_update`` change only the modified A*; for the other
    algorithms one run serves every value of them (the rows are repeated, so every reading
    has all algorithms). What "traversed" counts is the third axis; every row carries all
    three counts (:data:`TRAVERSED_METRICS`) and :func:`reading_means` puts it in long form.

    Parameters
    ----------
    instances : sequence of Instance
        E.g. :func:`chapter5_instances` (meta ``test``).
    algorithms : sequence of str
        Package algorithm names.
    base : Conventions or str
        The other conventions (8 neighbours, unit steps, Manhattan h, corner cutting of
        THESIS by default); ``goal_test`` and ``tie_break`` are replaced per reading.
    space : ReadingSpace
        The values to enumerate (default :data:`ALL_READINGS`, 192 readings).
    progress : bool

    Returns
    -------
    DataFrame
        One row per reading x instance x algorithm: the :data:`READING_KEYS`, the
        instance's meta (e.g. ``test``, ``seed``), ``instance``, ``algorithm``, ``found``,
        ``cycle`` (compare="f" only: the parents form a cycle, the counts are kept, no
        path), ``moves``, ``expanded``, ``generated``, ``pushes``, ``reopened``.
    """
    base = as_conventions(base)
    if not isinstance(space, ReadingSpace):
        raise AstarStudyError(f"space must be a ReadingSpace, got {type(space).__name__}")
    insts = list(instances)
    if not insts:
        raise AstarStudyError("no instances given")
    grids = [np.ascontiguousarray(i.grid, dtype=bool) for i in insts]
    starts = [tuple(i.start) for i in insts]
    goals = [tuple(i.goal) for i in insts]
    meta = pd.DataFrame([dict(i.meta, instance=i.name) for i in insts])
    outer = list(itertools.product(space.goal_test, space.tie_break, space.compare,
                                   space.reopen))
    inner = list(itertools.product(space.optimal_child, space.penalty_on_update))
    bar = progress_bar(len(outer), progress, unit="it")
    frames = []
    try:
        for gt, tb, cmp_, ro in outer:
            conv = base.replace(goal_test=gt, tie_break=tb)
            for alg in algorithms:
                variants = inner if alg == "modified_astar" else [None]
                for var in variants:
                    opts = dict(compare=cmp_, reopen=bool(ro))
                    if var is not None:
                        opts.update(optimal_child=var[0], penalty_on_update=bool(var[1]))
                    part = meta.assign(algorithm=alg,
                                       **_counts(grids, starts, goals, alg, conv, **opts))
                    for oc, pu in ([var] if var is not None else inner):
                        reading = dict(optimal_child=oc, compare=cmp_, reopen=bool(ro),
                                       penalty_on_update=bool(pu), goal_test=gt, tie_break=tb)
                        p = part.copy()
                        for pos, key in enumerate(READING_KEYS):
                            p.insert(pos, key, reading[key])
                        frames.append(p)
            bar.update(1)
    finally:
        bar.close()
    return pd.concat(frames, ignore_index=True)


def reading_means(grid: pd.DataFrame, by=("test",)) -> pd.DataFrame:
    """Mean counts per reading x traversed metric x test x algorithm (long format).

    Parameters
    ----------
    grid : DataFrame
        :func:`ambiguity_grid` output.
    by : sequence of str
        The comparison units (the Chapter 5 tests).

    Returns
    -------
    DataFrame
        Columns :data:`READING_KEYS`, ``traversed_metric`` (``expanded``, ``generated``,
        ``pushes``), ``*by``, ``algorithm``, ``mean``, ``n`` (maps), ``cycles`` (maps whose
        parents formed a cycle).
    """
    keys = list(READING_KEYS) + list(by) + ["algorithm"]
    g = grid.groupby(keys, sort=False)
    means = g[list(TRAVERSED_METRICS)].mean().reset_index()
    extra = g.agg(n=("instance", "size"), cycles=("cycle", "sum")).reset_index()
    means = means.merge(extra, on=keys)
    long = means.melt(id_vars=keys + ["n", "cycles"], value_vars=list(TRAVERSED_METRICS),
                      var_name="traversed_metric", value_name="mean")
    cols = list(READING_KEYS) + ["traversed_metric"] + list(by) + ["algorithm", "mean", "n",
                                                                  "cycles"]
    return long[cols]


def thesis_traversed() -> pd.DataFrame:
    """The thesis's Chapter 5 "traversed" counts: columns ``test``, ``algorithm`` (package
    names), ``value``; one row per test and algorithm."""
    c5 = paper.chapter5()
    t = c5[c5["metric"] == "traversed"]
    return pd.DataFrame({"test": t["test"].to_numpy(), "algorithm":
                         t["package_algorithm"].to_numpy(), "value": t["value"].to_numpy()})


def closest_readings(our_means: pd.DataFrame, thesis_values: pd.DataFrame | None = None,
                     by=("test",)) -> pd.DataFrame:
    """Score every reading by its distance to the thesis's Chapter 5 counts; ranked.

    The distance of a reading (the :data:`READING_KEYS` plus the ``traversed_metric``) is
    the **mean absolute log ratio** over the cells it shares with the thesis (seven tests x
    three algorithms)::

        d = mean_i | ln(ours_i / thesis_i) |

    so d = ln 2 = 0.69 means "a factor 2 off, on average", in either direction, and a cell
    of 1000 counts as much as a cell of 70. Also given: ``factor`` = exp(d); ``bias`` =
    exp(mean ln ratio) (> 1: ours larger); ``mean_rel_error`` = ``mean |ours - thesis|
    / thesis``; ``max_abs_log``; and ``ratio_distance``, the same log distance on the ratios
    modified / A* and previous / A* within each test (a reading can get the thesis's
    *relative* savings right with the wrong scale, or the reverse).

    Parameters
    ----------
    our_means : DataFrame
        :func:`reading_means` output.
    thesis_values : DataFrame, optional
        Columns ``*by``, ``algorithm`` (package names), ``value``; default the Chapter 5
        "traversed" counts.
    by : sequence of str

    Returns
    -------
    DataFrame
        One row per reading: :data:`READING_KEYS`, ``traversed_metric``, ``distance``,
        ``factor``, ``bias``, ``mean_rel_error``, ``max_abs_log``, ``ratio_distance``,
        ``cells``, ``cycles``, ``is_default`` (the package defaults,
        :data:`DEFAULT_READING`), ``label``, ``rank`` (1 = closest).

    Examples
    --------
    >>> import pandas as pd
    >>> th = pd.DataFrame({"test": [1, 1], "algorithm": ["astar", "modified_astar"],
    ...                    "value": [100.0, 50.0]})
    >>> ours = pd.DataFrame([dict(DEFAULT_READING, traversed_metric="expanded", test=1,
    ...                           algorithm=a, mean=v, n=1, cycles=0)
    ...                      for a, v in [("astar", 200.0), ("modified_astar", 100.0)]])
    >>> r = closest_readings(ours, th)
    >>> round(float(r.distance.iloc[0]), 4), round(float(r.ratio_distance.iloc[0]), 4)
    (0.6931, 0.0)
    """
    by = list(by)
    th = thesis_traversed() if thesis_values is None else thesis_values
    need = by + ["algorithm", "value"]
    missing = [c for c in need if c not in th.columns]
    if missing:
        raise AstarStudyError(f"thesis_values lacks the columns {missing}")
    reading = list(READING_KEYS) + ["traversed_metric"]
    missing = [c for c in reading + by + ["algorithm", "mean"] if c not in our_means.columns]
    if missing:
        raise AstarStudyError(f"our_means lacks the columns {missing}; pass reading_means(...)")
    m = our_means.merge(th[need], on=by + ["algorithm"], how="inner")
    if m.empty:
        raise AstarStudyError("no (test, algorithm) in common between ours and the thesis")
    m = m[(m["mean"] > 0) & (m["value"] > 0)].copy()
    m["log_ratio"] = np.log(m["mean"] / m["value"])
    m["abs_log"] = m["log_ratio"].abs()
    m["rel_err"] = (m["mean"] - m["value"]).abs() / m["value"]
    if "cycles" not in m:
        m["cycles"] = 0
    g = m.groupby(reading, sort=False)
    out = g.agg(distance=("abs_log", "mean"), mean_log=("log_ratio", "mean"),
                mean_rel_error=("rel_err", "mean"), max_abs_log=("abs_log", "max"),
                cells=("abs_log", "size"), cycles=("cycles", "sum")).reset_index()
    out["factor"] = np.exp(out["distance"])
    out["bias"] = np.exp(out["mean_log"])
    # relative savings: each algorithm over A* in the same test, ours vs the thesis's
    base = m[m["algorithm"] == "astar"][reading + by + ["mean", "value"]]
    rel = m[m["algorithm"] != "astar"].merge(base, on=reading + by, suffixes=("", "_astar"))
    if len(rel):
        rel["rd"] = np.abs(np.log(rel["mean"] / rel["mean_astar"])
                           - np.log(rel["value"] / rel["value_astar"]))
        rd = rel.groupby(reading, sort=False)["rd"].mean().rename("ratio_distance")
        out = out.merge(rd.reset_index(), on=reading, how="left")
    else:
        out["ratio_distance"] = np.nan
    out["is_default"] = np.logical_and.reduce(
        [out[k].map(_norm) == _norm(v) for k, v in DEFAULT_READING.items()])
    out["label"] = [reading_label(r) for r in out[reading].to_dict("records")]
    out = out.sort_values(["distance", "ratio_distance"], kind="stable").reset_index(drop=True)
    out["rank"] = np.arange(1, len(out) + 1)
    cols = reading + ["distance", "factor", "bias", "mean_rel_error", "max_abs_log",
                      "ratio_distance", "cells", "cycles", "is_default", "label", "rank"]
    return out[cols]


def _norm(v):
    """A reading's value in one form: booleans, and the text "True" / "False" a CSV gives
    back for them, as bool; anything else as is."""
    if isinstance(v, (bool, np.bool_)):
        return bool(v)
    if isinstance(v, str) and v.lower() in ("true", "false"):
        return v.lower() == "true"
    return v


def select_reading(table: pd.DataFrame, reading) -> pd.DataFrame:
    """The rows of ``table`` that belong to one reading.

    Parameters
    ----------
    table : DataFrame
        With the :data:`READING_KEYS` columns, e.g. :func:`ambiguity_grid`,
        :func:`reading_means` or :func:`closest_readings` output.
    reading : mapping
        A value for each of :data:`READING_KEYS`, and for ``traversed_metric`` too when it
        has one (e.g. a row of :func:`closest_readings`); booleans may be given as text.

    Returns
    -------
    DataFrame
        The matching rows.

    Examples
    --------
    >>> import pandas as pd
    >>> t = pd.DataFrame([dict(DEFAULT_READING, x=1), dict(DEFAULT_READING, reopen=False, x=2)])
    >>> select_reading(t, dict(DEFAULT_READING, reopen="False")).x.tolist()
    [2]
    """
    keys = list(READING_KEYS) + (["traversed_metric"] if "traversed_metric" in reading else [])
    missing = [k for k in keys if k not in table.columns]
    if missing:
        raise AstarStudyError(f"table lacks the reading columns {missing}")
    sel = table
    for key in keys:
        sel = sel[sel[key].map(_norm) == _norm(reading[key])]
    return sel


# --- sensitivity and the admissible heuristic ---------------------------------------------


def sensitivity(
    instances: Sequence[Instance],
    param: str,
    values: Sequence[float],
    algorithms: Sequence[str] = ("improved_astar", "modified_astar"),
    conventions="thesis",
    baseline: str = "astar",
    progress: bool = False,
) -> pd.DataFrame:
    """Vary one parameter of the thesis's variants; compare with A* on the same maps.

    Parameters
    ----------
    instances : sequence of Instance
    param : {"weight", "penalty_scale"}
        ``weight``: w of f = g + w (h + h(p)) (+ V); ``penalty_scale``: the factor on
        V = h(x) / h(start) * rows * cols (modified A* only; 0 makes it the previous
        improved A*).
    values : sequence of float
    algorithms : sequence of str
        Varied algorithms (``penalty_scale``: ``modified_astar`` only).
    conventions : str or Conventions
    baseline : str
        Run once with its defaults; its rows have ``param`` NaN.

    Returns
    -------
    DataFrame
        :func:`astar_study.run_experiment` rows (no timing) with the column ``param``
        holding the value, and ``expanded_vs_<baseline>`` / ``generated_vs_<baseline>``
        (paired ratios per instance).
    """
    if param not in ("weight", "penalty_scale"):
        raise AstarStudyError(f"param must be 'weight' or 'penalty_scale', got {param!r}")
    specs, value_of = [{"algorithm": baseline, "label": baseline}], {baseline: np.nan}
    for alg in algorithms:
        for v in values:
            label = f"{alg}@{param}={v:g}"
            spec = {"algorithm": alg, "label": label}
            if param == "weight":
                spec["weight"] = float(v)
            else:
                spec["penalty_scale"] = float(v)
            specs.append(spec)
            value_of[label] = float(v)
    df = run_experiment(list(instances), specs, conventions, timing=False, optimum=True,
                        progress=progress)
    df[param] = df["algorithm"].map(value_of)
    df = relative_to(df, baseline, metrics=("expanded", "generated"))
    df["algorithm"] = df["algorithm_name"]  # one line per algorithm, x = param
    return df


def compare_settings(settings: dict, algorithms: Sequence[str] = THESIS_ALGORITHMS,
                     baseline: str = "astar", progress: bool = False) -> pd.DataFrame:
    """Run the algorithms under several (conventions, instances) settings.

    Parameters
    ----------
    settings : dict
        ``label -> (conventions, instances)``, e.g. ``{"THESIS (Manhattan)": (THESIS,
        insts), "MOVINGAI (octile)": (MOVINGAI, insts_m)}``.
    algorithms : sequence
    baseline : str

    Returns
    -------
    DataFrame
        run_experiment rows (no timing) with ``setting`` and ``expanded_vs_<baseline>``,
        ``generated_vs_<baseline>``.
    """
    frames = []
    for label, (conv, insts) in settings.items():
        df = run_experiment(list(insts), algorithms, conv, timing=False, optimum=True,
                            progress=progress)
        df.insert(0, "setting", label)
        frames.append(df)
    df = pd.concat(frames, ignore_index=True)
    return relative_to(df, baseline, metrics=("expanded", "generated"),
                       keys=("setting", "instance"))
