"""What did the thesis's program compute? Its Chapter 5 counts as a fitted model.

The audit (:mod:`astar_study.study.audit`) scores the discrete readings of the thesis's
ambiguities, every one with full-weight heuristics, and finds none closer than a factor
2.9. Here a *reading* is a model of the thesis's program with named parameters, each with
its range (:data:`PARAMETERS`): the options the three algorithms share (step costs, the
heuristic, goal test, tie rule, how a seen cell is compared and whether closed cells
reopen), what "traversed" counts, the maps (uniform random as printed, or obstacles in
b x b blocks), and per algorithm the weight of its heuristic term (A* included, as
``weighted_astar``: f = g + w h), for the improved and modified A* the weight of h(parent)
beside h(n), and for the modified A* the scale of V and its two options. The fit:

1. **Coarse grid** (:func:`coarse_grid`): every combination of the shared options on
   uniform maps, each algorithm on a grid of weights (and V scales), all on the same
   seeded maps (common random numbers). Because each algorithm's counts depend only on
   the shared options and its own parameters, a reading's distance is a sum of three
   per-algorithm terms, and the best reading of each *family* (:data:`FAMILIES`: the
   package's defaults, full-weight heuristics, one weight for all three, a weight per
   algorithm) is read off the grid (:func:`family_best`).
2. **Refinement** (:func:`refine`): Nelder-Mead (scipy, bounded) on the continuous
   parameters from the best grid points, then the block size of the maps, the modified
   A*'s options and the weights of h(parent) (:func:`fit`).
3. **Validation**: leave one test out (:func:`leave_one_out`: choose and refit on six
   tests, predict the seventh), and every family's best reading recomputed on fresh
   seeds (:func:`evaluate`), which is what is reported.

The distance is the audit's (:func:`astar_study.study.audit.closest_readings`): the mean
over the 21 traversed counts (7 tests x 3 algorithms) of ``|ln(ours / thesis)|``. The
best reading is published in a form that re-runs (:func:`reading_spec`,
``data/results/audit_best_fit.json``): the package function that makes the maps and the
keyword arguments of :func:`astar_study.search` per algorithm. Run the whole fit with
``python -m astar_study.study.fit`` (minutes; ``--help``).
"""

from __future__ import annotations

import argparse
import importlib
import itertools
import json
import math
import time
from collections.abc import Sequence
from typing import NamedTuple

import numpy as np

from ..batch import search_many
from ..conventions import Conventions
from ..errors import AstarStudyError
from ..lazy import pd
from . import paper
from .chapter5 import instances as chapter5_maps
from .outputs import _target, atomic_file, output_dirs, write_results

__all__ = [
    "ALGORITHMS",
    "FAMILIES",
    "PARAMETERS",
    "Reading",
    "SHARED",
    "coarse_grid",
    "distance",
    "evaluate",
    "family_best",
    "fit",
    "leave_one_out",
    "load_spec",
    "reading_spec",
    "refine",
    "space_summary",
    "spec_runs",
]

#: The three Chapter 5 algorithms (package names), in the thesis's column order.
ALGORITHMS = ("improved_astar", "modified_astar", "astar")
#: The seven tests.
TESTS = tuple(range(1, 8))
#: What "traversed" may count (SearchResult fields).
COUNTS = ("expanded", "generated", "pushes")


class Parameter(NamedTuple):
    """One parameter of a reading: its values (discrete) or bounds (continuous), the
    package's default, and what it means."""

    kind: str  # "discrete" or "continuous" (log: searched on a log10 scale)
    values: tuple
    default: object
    meaning: str


#: Every parameter of a reading, with its range: the space the fit searches.
PARAMETERS = {
    "count": Parameter("discrete", COUNTS, "expanded", "what 'traversed' counts"),
    "step_cost": Parameter("discrete", ("unit", "octile"), "unit", "cost of a diagonal"),
    "heuristic": Parameter("discrete", ("manhattan", "euclidean", "octile", "chebyshev"),
                           "manhattan", "h of every algorithm (weight 0 is 'none')"),
    "goal_test": Parameter("discrete", ("generate", "expand"), "generate", "goal test"),
    "tie_break": Parameter("discrete", ("fifo", "lifo", "larger_g", "smaller_h"), "fifo",
                           "order among equal f"),
    "compare": Parameter("discrete", ("g", "f"), "g", "improve a seen cell on g or f"),
    "reopen": Parameter("discrete", (True, False), True, "reopen improved closed cells"),
    "block": Parameter("discrete", (1, 2, 3, 4, 6), 1,
                       "obstacles in b x b squares (1: uniform, as printed)"),
    "astar_weight": Parameter("continuous", (0.0, 2.0), 1.0, "A*: f = g + w h"),
    "improved_weight": Parameter("continuous", (0.0, 2.0), 1.0,
                                 "improved A*: f = g + w (h + h(parent))"),
    "modified_weight": Parameter("continuous", (0.0, 2.0), 1.0,
                                 "modified A*: f = g + w (h + h(parent)) + V"),
    "penalty_scale": Parameter("log", (1e-4, 10.0), 1.0, "factor on V"),
    "improved_parent_weight": Parameter("continuous", (0.0, 2.0), 1.0,
                                        "improved A*: weight of h(parent) beside h(n)"),
    "modified_parent_weight": Parameter("continuous", (0.0, 2.0), 1.0,
                                        "modified A*: weight of h(parent) beside h(n)"),
    "optimal_child": Parameter("discrete", ("min_h", "min_f", "min_h_any"), "min_h",
                               "the modified A*'s optimal child P"),
    "penalty_on_update": Parameter("discrete", (False, True), False,
                                   "the modified A* adds V to improved entries too"),
}

#: The options the three algorithms share (the program's conventions, and its maps).
SHARED = ("step_cost", "heuristic", "goal_test", "tie_break", "compare", "reopen", "block")
#: Each algorithm's own parameters.
OWN = {"astar": ("astar_weight",),
       "improved_astar": ("improved_weight", "improved_parent_weight"),
       "modified_astar": ("modified_weight", "penalty_scale", "optimal_child",
                          "penalty_on_update", "modified_parent_weight")}


class Reading(NamedTuple):
    """One reading of the thesis's program: a value of every parameter of
    :data:`PARAMETERS`; the defaults are the package's (the THESIS preset, w = 1, V as
    printed, uniform maps), counting ``expanded``."""

    count: str = "expanded"
    step_cost: str = "unit"
    heuristic: str = "manhattan"
    goal_test: str = "generate"
    tie_break: str = "fifo"
    compare: str = "g"
    reopen: bool = True
    block: int = 1
    astar_weight: float = 1.0
    improved_weight: float = 1.0
    modified_weight: float = 1.0
    penalty_scale: float = 1.0
    optimal_child: str = "min_h"
    penalty_on_update: bool = False
    improved_parent_weight: float = 1.0
    modified_parent_weight: float = 1.0

    def label(self) -> str:
        """A compact description, e.g. ``"generated | unit | manhattan | ... | w 0.1/0.3/
        0.2 | V x 0.01"``."""
        r = self
        return (f"{r.count} | {r.step_cost} | {r.heuristic} | {r.goal_test} | "
                f"{r.tie_break} | cmp {r.compare} | {'reopen' if r.reopen else 'no reopen'}"
                f" | block {r.block} | w A* {r.astar_weight:.3g}, improved "
                f"{r.improved_weight:.3g}, modified {r.modified_weight:.3g} | V x "
                f"{r.penalty_scale:.3g}, {r.optimal_child}, "
                f"{'V upd' if r.penalty_on_update else 'V new'} | h(parent) x "
                f"{r.improved_parent_weight:.3g}/{r.modified_parent_weight:.3g}")


#: The families compared, from the fewest freedoms to the most: the package's defaults
#: (only the count chosen); full-weight heuristics (every discrete option, w = 1, V as
#: printed); one weight for the three heuristic terms (and V's scale); a weight per
#: algorithm; and the best overall (with the maps' block size and the modified A*'s
#: options refitted too).
FAMILIES = ("defaults", "full_weight", "one_weight", "per_algorithm", "overall")

#: The free parameters of each family (the discrete ones first).
FAMILY_PARAMETERS = {
    "defaults": ("count",),
    "full_weight": ("count", "step_cost", "heuristic", "goal_test", "tie_break", "compare",
                    "reopen", "optimal_child", "penalty_on_update"),
    "one_weight": ("count", "step_cost", "heuristic", "goal_test", "tie_break", "compare",
                   "reopen", "weight (one for the three)", "penalty_scale"),
    "per_algorithm": ("count", "step_cost", "heuristic", "goal_test", "tie_break",
                      "compare", "reopen", "astar_weight", "improved_weight",
                      "modified_weight", "penalty_scale"),
    "overall": tuple(PARAMETERS),
}


# --- a reading as something that re-runs -------------------------------------------------


def _conventions(r: Reading) -> Conventions:
    return Conventions(step_cost=r.step_cost, heuristic=r.heuristic, goal_test=r.goal_test,
                       tie_break=r.tie_break)


def algorithm_kwargs(r: Reading, algorithm: str) -> dict:
    """The keyword arguments of :func:`astar_study.search` that run ``algorithm`` (a
    Chapter 5 name) under reading ``r``: ``algorithm``, ``conventions`` (a dict of
    :class:`Conventions` fields), ``weight`` and ``options``. A* with a weight other than
    1 runs as ``weighted_astar`` (the same f = g + w h)."""
    conv = _conventions(r)
    options = {"compare": r.compare, "reopen": bool(r.reopen)}
    if algorithm == "astar":
        name, weight = ("astar", 1.0) if r.astar_weight == 1.0 else \
            ("weighted_astar", float(r.astar_weight))
    elif algorithm == "improved_astar":
        name, weight = algorithm, float(r.improved_weight)
        options.update(parent_weight=float(r.improved_parent_weight))
    elif algorithm == "modified_astar":
        name, weight = algorithm, float(r.modified_weight)
        options.update(parent_weight=float(r.modified_parent_weight),
                       penalty_scale=float(r.penalty_scale), optimal_child=r.optimal_child,
                       penalty_on_update=bool(r.penalty_on_update))
    else:
        raise AstarStudyError(f"unknown Chapter 5 algorithm {algorithm!r}; choose one of "
                              f"{list(ALGORITHMS)}")
    fields = {f: getattr(conv, f) for f in ("connectivity", "step_cost", "heuristic",
                                            "corner_cutting", "goal_test", "tie_break")}
    return {"algorithm": name, "conventions": fields, "weight": weight, "options": options}


def reading_spec(r: Reading) -> dict:
    """Reading ``r`` in the form that re-runs (``audit_best_fit.json``)::

        {"count": "<SearchResult field>",
         "instances": {"function": "astar_study.study.chapter5.instances",
                       "kwargs": {"block": b}},
         "algorithms": {"astar": {...}, "improved_astar": {...}, "modified_astar": {...}}}

    ``instances`` names the function that makes the Chapter 5 maps, called with
    ``n_maps`` and ``seed0`` besides its kwargs; each algorithm entry is
    :func:`algorithm_kwargs`.
    """
    return {"count": r.count,
            "instances": {"function": f"{chapter5_maps.__module__}.{chapter5_maps.__name__}",
                          "kwargs": {"block": int(r.block)}},
            "algorithms": {a: algorithm_kwargs(r, a) for a in ("astar", "improved_astar",
                                                                "modified_astar")}}


def load_spec(path) -> dict:
    """Read a reading spec (:func:`reading_spec`'s form) from a JSON file, checked."""
    with open(path) as fh:
        spec = json.load(fh)
    for key in ("count", "instances", "algorithms"):
        if key not in spec:
            raise AstarStudyError(f"{path}: a reading spec needs the key {key!r}; see "
                                  "astar_study.study.fit.reading_spec")
    if spec["count"] not in COUNTS:
        raise AstarStudyError(f"{path}: count must be one of {list(COUNTS)}, got "
                              f"{spec['count']!r}")
    missing = [a for a in ALGORITHMS if a not in spec["algorithms"]]
    if missing:
        raise AstarStudyError(f"{path}: the spec lacks the algorithms {missing}")
    return spec


def spec_instances(spec: dict, n_maps: int, seed0: int) -> list:
    """The maps of a spec: its ``instances`` function (``module.function``) called with
    ``n_maps``, ``seed0`` and its kwargs."""
    name = spec["instances"]["function"]
    module, _, func = name.rpartition(".")
    try:
        fn = getattr(importlib.import_module(module), func)
    except (ImportError, AttributeError, ValueError):
        raise AstarStudyError(f"the spec's instances function {name!r} does not exist; "
                              "give 'package.module.function'") from None
    return fn(n_maps=n_maps, seed0=seed0, **spec["instances"].get("kwargs", {}))


def spec_runs(spec: dict) -> dict:
    """Per algorithm the arguments of :func:`astar_study.search` (and
    :func:`astar_study.search_many`): ``(algorithm, Conventions, weight, options)``."""
    out = {}
    for alg in ALGORITHMS:
        a = spec["algorithms"][alg]
        out[alg] = (a["algorithm"], Conventions(**a["conventions"]), float(a["weight"]),
                    dict(a.get("options", {})))
    return out


def thesis_counts() -> pd.Series:
    """The thesis's traversed counts, indexed by (test, algorithm)."""
    c5 = paper.chapter5()
    t = c5[c5["metric"] == "traversed"]
    return pd.Series(t["value"].to_numpy(float),
                     index=pd.MultiIndex.from_arrays([t["test"].to_numpy(),
                                                      t["package_algorithm"].to_numpy()],
                                                     names=["test", "algorithm"]))


def evaluate(spec: dict, n_maps: int, seed0: int, ci: float = 0.95) -> pd.DataFrame:
    """Run a reading spec on fresh maps; per test and algorithm our mean count beside the
    thesis's.

    Parameters
    ----------
    spec : dict
        :func:`reading_spec`'s form (e.g. ``audit_best_fit.json``).
    n_maps : int
        Maps per test.
    seed0 : int
        Seed base of the maps (the fit used 0; report on others).
    ci : float
        Level of the t interval of each mean.

    Returns
    -------
    DataFrame
        One row per test x algorithm: ``test``, ``algorithm``, ``thesis``, ``mean``,
        ``ci_low``, ``ci_high``, ``n``, ``log_ratio`` (ln(mean / thesis)), ``moves_minus_1``
        (mean path length read as moves - 1), ``printed_length``, ``cycles``.
    """
    from scipy import stats

    insts = spec_instances(spec, n_maps, seed0)
    grids = [i.grid for i in insts]
    starts = [tuple(i.start) for i in insts]
    goals = [tuple(i.goal) for i in insts]
    tests = np.array([i.meta["test"] for i in insts])
    th = thesis_counts()
    printed = paper.chapter5_wide().set_index(["test", "package_algorithm"])["path_length"]
    rows = []
    for alg, (name, conv, weight, options) in spec_runs(spec).items():
        b = search_many(grids, starts, goals, name, conv, weight, on_cycle="flag",
                        **options)
        values = getattr(b, spec["count"]).astype(float)
        for t in TESTS:
            sel = tests == t
            v = values[sel]
            m, n = float(v.mean()), int(sel.sum())
            half = float(stats.t.ppf(0.5 + ci / 2, n - 1) * v.std(ddof=1) / math.sqrt(n)) \
                if n > 1 else math.nan
            found = sel & b.found
            rows.append(dict(test=t, algorithm=alg, thesis=float(th[(t, alg)]), mean=m,
                             ci_low=m - half, ci_high=m + half, n=n,
                             log_ratio=math.log(m / th[(t, alg)]),
                             moves_minus_1=float(b.moves[found].mean() - 1)
                             if found.any() else math.nan,
                             printed_length=float(printed[(t, alg)]),
                             cycles=int(b.cycle[sel].sum())))
    return pd.DataFrame(rows)


def distance(table: pd.DataFrame) -> dict:
    """The distance of an :func:`evaluate` table to the thesis: ``mean_abs_log`` (the
    mean ``|ln(ours / thesis)|`` over its cells), ``max_abs_log`` and where (``worst``),
    ``mean_abs_log_without_6`` (Test 6 left out), ``factor`` = exp(mean_abs_log)."""
    a = table["log_ratio"].abs()
    worst = table.loc[a.idxmax()]
    no6 = table[table["test"] != 6]["log_ratio"].abs()
    return {"mean_abs_log": float(a.mean()), "max_abs_log": float(a.max()),
            "worst": f"Test {int(worst.test)}, {worst.algorithm}",
            "mean_abs_log_without_6": float(no6.mean()), "factor": float(math.exp(a.mean()))}


# --- the search --------------------------------------------------------------------------


class Evaluator:
    """Runs one algorithm of a reading on fixed seeded maps (common random numbers) and
    returns its per-test signed log ratios to the thesis for each count; remembers every
    run (``log``) and answers a repeated one from its cache.

    Parameters
    ----------
    n_maps, seed0 : int
        The maps, as :func:`astar_study.study.chapter5.instances` takes them.
    """

    def __init__(self, n_maps: int, seed0: int = 0):
        self.n_maps, self.seed0 = int(n_maps), int(seed0)
        self._maps: dict = {}
        self._cache: dict = {}
        self.log: list = []
        th = thesis_counts()
        self._thesis = {a: np.array([th[(t, a)] for t in TESTS]) for a in ALGORITHMS}

    def _instances(self, block: int):
        if block not in self._maps:
            insts = chapter5_maps(self.n_maps, self.seed0, block=block)
            tests = np.array([i.meta["test"] for i in insts])
            self._maps[block] = ([i.grid for i in insts], [tuple(i.start) for i in insts],
                                 [tuple(i.goal) for i in insts],
                                 [tests == t for t in TESTS])
        return self._maps[block]

    def log_ratios(self, r: Reading, algorithm: str, stage: str = "") -> np.ndarray:
        """Shape (3, 7): ln(our mean / thesis) per count (:data:`COUNTS`) and test."""
        own = tuple(getattr(r, k) for k in OWN[algorithm])
        key = (algorithm, tuple(getattr(r, k) for k in SHARED), own)
        if key not in self._cache:
            grids, starts, goals, masks = self._instances(int(r.block))
            kw = algorithm_kwargs(r, algorithm)
            b = search_many(grids, starts, goals, kw["algorithm"],
                            Conventions(**kw["conventions"]), kw["weight"], on_cycle="flag",
                            **kw["options"])
            out = np.empty((len(COUNTS), len(TESTS)))
            for i, c in enumerate(COUNTS):
                v = getattr(b, c)
                out[i] = [math.log(v[m].mean()) for m in masks]
            out -= np.log(self._thesis[algorithm])
            self._cache[key] = out
            self.log.append(dict(zip(SHARED, key[1]), algorithm=algorithm,
                                 **dict(zip(OWN[algorithm], own)), stage=stage,
                                 **{f"{c}_t{t}": out[i, j] for i, c in enumerate(COUNTS)
                                    for j, t in enumerate(TESTS)}))
        return self._cache[key]

    def score(self, r: Reading, tests=TESTS, stage: str = "") -> float:
        """The mean ``|ln(ours / thesis)|`` of reading ``r`` over ``tests`` x 3
        algorithms."""
        cols = [TESTS.index(t) for t in tests]
        ci = COUNTS.index(r.count)
        total = sum(np.abs(self.log_ratios(r, a, stage)[ci, cols]).sum() for a in ALGORITHMS)
        return float(total / (len(cols) * len(ALGORITHMS)))

    def runs(self) -> pd.DataFrame:
        """Every run so far, one row per (shared options, algorithm, own parameters), with
        the signed log ratio per count and test (columns ``<count>_t<test>``)."""
        return pd.DataFrame(self.log)


#: The grid of the coarse stage: weights (every algorithm) and V scales.
GRID_WEIGHTS = (0.0, 0.1, 0.2, 0.3, 0.5, 0.75, 1.0, 1.5, 2.0)
GRID_MODIFIED_WEIGHTS = (0.0, 0.1, 0.2, 0.3, 0.5, 1.0, 2.0)
GRID_SCALES = (1e-3, 1e-2, 0.1, 1.0)


def shared_combos(block: int = 1):
    """Every combination of the shared options (on maps of one block size), as dicts."""
    keys = [k for k in SHARED if k != "block"]
    for values in itertools.product(*(PARAMETERS[k].values for k in keys)):
        yield dict(zip(keys, values), block=block)


def coarse_grid(ev: Evaluator, combos=None, progress: bool = False) -> pd.DataFrame:
    """Stage 1: every shared combination x each algorithm on its grid of parameters
    (:data:`GRID_WEIGHTS`, :data:`GRID_MODIFIED_WEIGHTS` x :data:`GRID_SCALES`, and the
    six variants of the modified A*'s options at w = 1, V x 1).

    Returns
    -------
    DataFrame
        :meth:`Evaluator.runs` rows of this stage (``stage`` = "grid").
    """
    combos = list(shared_combos() if combos is None else combos)
    t0 = time.perf_counter()
    for k, shared in enumerate(combos):
        base = Reading(**shared)
        for w in GRID_WEIGHTS:
            ev.log_ratios(base._replace(astar_weight=w), "astar", "grid")
            ev.log_ratios(base._replace(improved_weight=w), "improved_astar", "grid")
        for w, s in itertools.product(GRID_MODIFIED_WEIGHTS, GRID_SCALES):
            ev.log_ratios(base._replace(modified_weight=w, penalty_scale=s),
                          "modified_astar", "grid")
        for oc, pu in itertools.product(PARAMETERS["optimal_child"].values,
                                        PARAMETERS["penalty_on_update"].values):
            ev.log_ratios(base._replace(optimal_child=oc, penalty_on_update=pu),
                          "modified_astar", "grid")
        if progress and (k + 1) % 16 == 0:
            print(f"  grid: {k + 1}/{len(combos)} combinations, "
                  f"{time.perf_counter() - t0:.0f} s", flush=True)
    runs = ev.runs()
    return runs[runs["stage"] == "grid"].reset_index(drop=True)


def _abs_sums(runs: pd.DataFrame, tests) -> pd.DataFrame:
    """Long: one row per run x count with ``err`` = sum over ``tests`` of |log ratio|."""
    frames = []
    for c in COUNTS:
        cols = [f"{c}_t{t}" for t in tests]
        f = runs.drop(columns=[x for x in runs.columns if "_t" in x and x.split("_t")[0]
                               in COUNTS])
        frames.append(f.assign(count=c, err=runs[cols].abs().sum(axis=1).to_numpy()))
    return pd.concat(frames, ignore_index=True)


def family_best(grid: pd.DataFrame, family: str, tests=TESTS, top: int = 1) -> list:
    """The ``top`` best readings of ``family`` on the coarse ``grid``, scored on ``tests``.

    Returns
    -------
    list of (float, Reading)
        (mean ``|ln|`` over ``tests`` x 3 algorithms, reading), best first.
    """
    if family not in ("defaults", "full_weight", "one_weight", "per_algorithm"):
        raise AstarStudyError(f"family_best reads the grid families, not {family!r}")
    long = _abs_sums(grid, tests)
    keys = list(SHARED) + ["count"]
    d = Reading()
    mcols = ["modified_weight", "penalty_scale", "optimal_child", "penalty_on_update"]
    a = long.loc[long.algorithm == "astar", keys + ["astar_weight", "err"]]
    i = long.loc[long.algorithm == "improved_astar", keys + ["improved_weight", "err"]]
    m = long.loc[long.algorithm == "modified_astar", keys + mcols + ["err"]]
    a, i, m = (x.rename(columns={"err": f"err_{s}"}) for x, s in ((a, "a"), (i, "i"),
                                                                  (m, "m")))
    if family != "full_weight":  # the modified A*'s options at the package's
        m = m[(m.optimal_child == d.optimal_child)
              & (m.penalty_on_update == d.penalty_on_update)]
    if family in ("defaults", "full_weight"):
        a, i = a[a.astar_weight == 1.0], i[i.improved_weight == 1.0]
        m = m[(m.modified_weight == 1.0) & (m.penalty_scale == 1.0)]
        if family == "defaults":
            for k in SHARED:
                a, i, m = (x[x[k] == getattr(d, k)] for x in (a, i, m))
        m = m.loc[m.groupby(keys, sort=False)["err_m"].idxmin()]
        table = a.merge(i, on=keys).merge(m, on=keys)
    elif family == "one_weight":
        m = m.loc[m.groupby(keys + ["modified_weight"], sort=False)["err_m"].idxmin()]
        table = a.rename(columns={"astar_weight": "w"}).merge(
            i.rename(columns={"improved_weight": "w"}), on=keys + ["w"]).merge(
            m.rename(columns={"modified_weight": "w"}), on=keys + ["w"])
        table["astar_weight"] = table["improved_weight"] = table["modified_weight"] = \
            table["w"]
    else:  # per_algorithm
        a = a.loc[a.groupby(keys, sort=False)["err_a"].idxmin()]
        i = i.loc[i.groupby(keys, sort=False)["err_i"].idxmin()]
        m = m.loc[m.groupby(keys, sort=False)["err_m"].idxmin()]
        table = a.merge(i, on=keys).merge(m, on=keys)
    table = table.assign(total=table["err_a"] + table["err_i"] + table["err_m"])
    table = table.nsmallest(top, "total")
    n = len(tests) * len(ALGORITHMS)
    out = []
    for row in table.to_dict("records"):
        r = Reading(**{k: row[k] for k in keys}, astar_weight=float(row["astar_weight"]),
                    improved_weight=float(row["improved_weight"]),
                    modified_weight=float(row["modified_weight"]),
                    penalty_scale=float(row["penalty_scale"]),
                    optimal_child=row["optimal_child"],
                    penalty_on_update=bool(row["penalty_on_update"]))
        out.append((float(row["total"]) / n, _plain(r)))
    return out


def rounded(r: Reading) -> Reading:
    """``r`` with its weights to 3 decimals and V's scale to 3 significant digits: the
    form it is published and reported in."""
    return r._replace(astar_weight=round(float(r.astar_weight), 3),
                      improved_weight=round(float(r.improved_weight), 3),
                      modified_weight=round(float(r.modified_weight), 3),
                      improved_parent_weight=round(float(r.improved_parent_weight), 3),
                      modified_parent_weight=round(float(r.modified_parent_weight), 3),
                      penalty_scale=float(f"{float(r.penalty_scale):.3g}"))


def space_summary(grid: pd.DataFrame) -> pd.DataFrame:
    """The evidence that the space was searched: for every shared combination x count of
    the coarse ``grid``, the best distance of each grid family there.

    Returns
    -------
    DataFrame
        One row per shared combination x count x family: :data:`SHARED`, ``count``,
        ``family``, ``distance`` (mean ``|ln|`` over the 21 counts), ``rank`` within the
        family.
    """
    frames = []
    for family in ("full_weight", "one_weight", "per_algorithm"):
        best = family_best(grid, family, top=len(grid) * len(COUNTS))
        t = pd.DataFrame([dict(r._asdict(), distance=d) for d, r in best])
        keys = list(SHARED) + ["count"]
        t = t.loc[t.groupby(keys, sort=False)["distance"].idxmin(), keys + ["distance"]]
        t = t.sort_values("distance").assign(family=family)
        t["rank"] = np.arange(1, len(t) + 1)
        frames.append(t)
    return pd.concat(frames, ignore_index=True)


def _plain(r: Reading) -> Reading:
    """``r`` with plain Python values (numpy scalars come out of DataFrames)."""
    return Reading(*(v.item() if isinstance(v, np.generic) else v for v in r))


#: The continuous parameters each refined family frees (``weight`` = the three at once).
FREE = {"one_weight": ("weight", "penalty_scale"),
        "per_algorithm": ("astar_weight", "improved_weight", "modified_weight",
                          "penalty_scale"),
        "overall": ("astar_weight", "improved_weight", "modified_weight", "penalty_scale",
                    "improved_parent_weight", "modified_parent_weight")}


def _set(r: Reading, names, x) -> Reading:
    ch = {}
    for name, v in zip(names, x):
        if name == "penalty_scale":
            lo, hi = PARAMETERS[name].values
            ch[name] = float(10 ** np.clip(v, math.log10(lo), math.log10(hi)))
        else:
            v = float(np.clip(v, 0.0, 2.0))
            if name == "weight":
                ch.update(astar_weight=v, improved_weight=v, modified_weight=v)
            else:
                ch[name] = v
    return r._replace(**ch)


def _get(r: Reading, names) -> list:
    return [math.log10(r.penalty_scale) if n == "penalty_scale" else
            (r.astar_weight if n == "weight" else getattr(r, n)) for n in names]


def refine(ev: Evaluator, r: Reading, names: Sequence[str], tests=TESTS,
           max_evals: int = 120, stage: str = "refine") -> tuple:
    """Stage 2: Nelder-Mead (scipy, within the bounds of :data:`PARAMETERS`) on the
    continuous parameters ``names`` of reading ``r`` (``"weight"``: the three weights as
    one), the distance on ``tests`` as objective.

    Returns
    -------
    (float, Reading)
        The best distance found and its reading (never worse than ``r``).
    """
    from scipy.optimize import minimize

    names = list(names)
    x0 = np.array(_get(r, names), dtype=float)
    best = [ev.score(r, tests, stage), r]

    def objective(x):
        cand = _set(r, names, x)
        d = ev.score(cand, tests, stage)
        if d < best[0]:
            best[:] = [d, cand]
        return d

    step = np.array([0.5 if n == "penalty_scale" else 0.08 for n in names])
    simplex = np.vstack([x0] + [x0 + np.eye(len(names))[k] * step[k]
                                for k in range(len(names))])
    bounds = [(math.log10(PARAMETERS[n].values[0]), math.log10(PARAMETERS[n].values[1]))
              if n == "penalty_scale" else (0.0, 2.0) for n in names]
    simplex = np.clip(simplex, [b[0] for b in bounds], [b[1] for b in bounds])
    minimize(objective, x0, method="Nelder-Mead", bounds=bounds,
             options=dict(initial_simplex=simplex, maxfev=max_evals, xatol=1e-3,
                          fatol=1e-4))
    return best[0], best[1]


def fit(ev: Evaluator, grid: pd.DataFrame, tests=TESTS, top: int = 3,
        blocks: Sequence[int] = (2, 3, 4, 6), max_evals: int = 120,
        progress: bool = False) -> dict:
    """Stages 2 and 3 on ``tests``: each family's best reading.

    The grid families (defaults, full weights) are read off ``grid``; ``one_weight`` and
    ``per_algorithm`` are refined (:func:`refine`) from their ``top`` grid readings;
    ``overall`` starts from the ``top`` refined per-algorithm readings and refits the
    continuous parameters on maps of each block size in ``blocks``, then the modified
    A*'s two options, then every continuous parameter with the weights of h(parent).

    Returns
    -------
    dict
        family -> (distance on ``tests``, Reading), and ``"candidates"``: every refined
        (distance, Reading) of the overall stage.
    """
    out = {f: family_best(grid, f, tests)[0] for f in ("defaults", "full_weight")}
    refined = {}
    for family in ("one_weight", "per_algorithm"):
        cands = [refine(ev, r, FREE[family], tests, max_evals, f"refine {family}")
                 for _, r in family_best(grid, family, tests, top)]
        refined[family] = sorted(cands, key=lambda c: c[0])
        out[family] = refined[family][0]
        if progress:
            print(f"  {family}: {out[family][0]:.3f}", flush=True)
    cands = list(refined["per_algorithm"])
    for _, r in refined["per_algorithm"]:
        for b in blocks:
            cands.append(refine(ev, r._replace(block=b), FREE["per_algorithm"], tests,
                                max_evals, "refine blocks"))
    d, best = min(cands, key=lambda c: c[0])
    for oc, pu in itertools.product(PARAMETERS["optimal_child"].values,
                                    PARAMETERS["penalty_on_update"].values):
        r = best._replace(optimal_child=oc, penalty_on_update=pu)
        if r != best:
            cands.append(refine(ev, r, ("modified_weight", "penalty_scale"), tests,
                                max_evals // 2, "refine options"))
    d, best = min(cands, key=lambda c: c[0])
    cands.append(refine(ev, best, FREE["overall"], tests, 2 * max_evals,
                        "refine h(parent)"))
    out["overall"] = min(cands, key=lambda c: c[0])
    out["candidates"] = sorted(cands, key=lambda c: c[0])
    if progress:
        print(f"  overall: {out['overall'][0]:.3f}", flush=True)
    return out


def leave_one_out(ev: Evaluator, grid: pd.DataFrame, candidates: Sequence,
                  max_evals: int = 80, progress: bool = False) -> pd.DataFrame:
    """Fit on six tests, predict the seventh, for every test and family.

    The grid families are chosen on the six tests from ``grid``; ``one_weight`` and
    ``per_algorithm`` are refitted (:func:`refine`) from their best grid reading on the
    six; ``overall`` takes the best of ``candidates`` (the overall stage's refined readings
    of :func:`fit`, whose list was drawn up on all seven tests) on the six and refits its
    continuous parameters there.

    Returns
    -------
    DataFrame
        One row per held-out test x family: ``held_out``, ``family``, ``fit_distance``
        (on the six), ``held_out_distance`` (mean ``|ln|`` of the held-out test's three
        counts), ``held_out_max``, ``log_ratio_<algorithm>`` (the held-out test's
        ln(ours / thesis) per algorithm) and the chosen ``reading`` (label).
    """
    rows = []
    for t in TESTS:
        six = [x for x in TESTS if x != t]
        chosen = {f: family_best(grid, f, six)[0] for f in ("defaults", "full_weight")}
        for family in ("one_weight", "per_algorithm"):
            _, r = family_best(grid, family, six)[0]
            chosen[family] = refine(ev, r, FREE[family], six, max_evals, "loo")
        _, r = min(((ev.score(c, six, "loo"), c) for _, c in candidates),
                   key=lambda c: c[0])
        chosen["overall"] = refine(ev, r, FREE["overall"], six, max_evals, "loo")
        for family, (d, r) in chosen.items():
            ci = COUNTS.index(r.count)
            signed = [float(ev.log_ratios(r, a, "loo")[ci, TESTS.index(t)])
                      for a in ALGORITHMS]
            held = np.abs(signed)
            rows.append(dict(held_out=t, family=family, fit_distance=d,
                             held_out_distance=float(held.mean()),
                             held_out_max=float(held.max()),
                             **{f"log_ratio_{a}": v for a, v in zip(ALGORITHMS, signed)},
                             reading=r.label()))
        if progress:
            print(f"  held out Test {t}: done", flush=True)
    return pd.DataFrame(rows)


# --- the whole run ----------------------------------------------------------------------


#: The seeds: the fit's maps (seed0 = 0) and the fresh ones the results are reported on.
FIT_SEED0 = 0
FRESH_SEED0 = 500_000


def write_json(obj, path) -> None:
    """Write ``obj`` as indented JSON to ``path`` (``.json``), atomically."""
    path = _target(path, (".json",), "write_json")
    with atomic_file(path) as tmp, open(tmp, "w") as fh:
        json.dump(obj, fh, indent=1)
        fh.write("\n")


def run(root=".", n_maps: int = 20, fresh_maps: int = 40, combos=None,
        progress: bool = True, runs_csv: bool = False) -> dict:
    """The whole fit: grid, refinement, leave-one-out, fresh-seed evaluation; writes
    ``audit_best_fit.json``, ``audit_fit_families.csv`` (each family's best on fresh
    seeds, per test and algorithm), ``audit_fit_loo.csv``, ``audit_fit_space.csv``
    (:func:`space_summary`) and, with ``runs_csv``, ``audit_fit_runs.csv`` (every run of
    the search, about 5 MB) to ``output_dirs(root).results``.

    Parameters
    ----------
    root : path
        The repository (outputs under its ``data/results``).
    n_maps : int
        Maps per test during the fit (seeds from :data:`FIT_SEED0`).
    fresh_maps : int
        Maps per test for the reported figures (seeds from :data:`FRESH_SEED0`).
    combos : iterable of dict, optional
        The shared combinations of the grid (default all, :func:`shared_combos`).
    progress : bool
        Print each stage's progress.
    runs_csv : bool
        Also write every run.

    Returns
    -------
    dict
        What ``audit_best_fit.json`` holds.
    """
    t0 = time.perf_counter()
    dirs = output_dirs(root, fast=False)
    ev = Evaluator(n_maps, FIT_SEED0)
    combos = list(shared_combos() if combos is None else combos)
    grid = coarse_grid(ev, combos, progress)
    if progress:
        print(f"grid: {len(grid)} runs, {time.perf_counter() - t0:.0f} s", flush=True)
    best = fit(ev, grid, progress=progress)
    loo = leave_one_out(ev, grid, best["candidates"], progress=progress)
    frames, families = [], {}
    for family in FAMILIES:
        d_fit, r = best[family]
        r = rounded(r)
        d_fit = ev.score(r, TESTS, "rounded")
        spec = reading_spec(r)
        table = evaluate(spec, fresh_maps, FRESH_SEED0)
        frames.append(table.assign(family=family))
        lf = loo[loo.family == family]
        families[family] = dict(
            spec=spec, label=r.label(), free_parameters=list(FAMILY_PARAMETERS[family]),
            n_free=len(FAMILY_PARAMETERS[family]), fit_distance=d_fit,
            fresh=distance(table),
            leave_one_out={"mean_abs_log": float(lf.held_out_distance.mean()),
                           "max_abs_log": float(lf.held_out_max.max()),
                           "per_test": {int(x.held_out): float(x.held_out_distance)
                                        for x in lf.itertuples()}})
    fam = pd.concat(frames, ignore_index=True)
    write_results(fam, dirs.results / "audit_fit_families.csv")
    write_results(loo, dirs.results / "audit_fit_loo.csv")
    write_results(space_summary(grid), dirs.results / "audit_fit_space.csv")
    if runs_csv:
        write_results(ev.runs().round(4), dirs.results / "audit_fit_runs.csv")
    out = dict(families["overall"]["spec"])
    out["fit"] = dict(
        distance="mean over the 21 traversed counts of |ln(our mean / thesis)|",
        fit_maps=dict(n_maps=n_maps, seed0=FIT_SEED0),
        fresh_maps=dict(n_maps=fresh_maps, seed0=FRESH_SEED0),
        runs=len(ev.log), grid_combinations=len(combos),
        seconds=round(time.perf_counter() - t0),
        command="python -m astar_study.study.fit")
    out["families"] = families
    write_json(out, dirs.results / "audit_best_fit.json")
    return out


def main(argv=None) -> None:
    p = argparse.ArgumentParser(prog="python -m astar_study.study.fit",
                                description="Fit the readings of the thesis's program to "
                                "its Chapter 5 counts; writes data/results/"
                                "audit_best_fit.json and audit_fit_*.csv.")
    p.add_argument("--root", default=".", help="the repository (default: here)")
    p.add_argument("--maps", type=int, default=20, help="maps per test in the fit")
    p.add_argument("--fresh-maps", type=int, default=40,
                   help="maps per test for the reported figures")
    p.add_argument("--runs", action="store_true",
                   help="also write every run of the search (audit_fit_runs.csv, ~5 MB)")
    a = p.parse_args(argv)
    out = run(a.root, a.maps, a.fresh_maps, runs_csv=a.runs)
    for family, f in out["families"].items():
        print(f"{family:14s} fit {f['fit_distance']:.3f}  fresh "
              f"{f['fresh']['mean_abs_log']:.3f} (max {f['fresh']['max_abs_log']:.2f}, "
              f"{f['fresh']['worst']})  leave-one-out "
              f"{f['leave_one_out']['mean_abs_log']:.3f}  {f['label']}")


if __name__ == "__main__":
    main()
