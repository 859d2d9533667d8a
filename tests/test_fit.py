"""The fitted reading of the thesis's program (astar_study.study.fit), its
published form data/results/audit_best_fit.json, and its figure."""

import json
import math

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
import pytest  # noqa: E402

import astar_study as ast  # noqa: E402
from astar_study.study import chapter5  # noqa: E402
from astar_study.study import fit as F  # noqa: E402
from astar_study.viz import audit as vau  # noqa: E402
from figure_checks import check_figure  # noqa: E402

#: Seeds of the re-run: neither the fit's (0) nor the report's (500 000).
RERUN_SEED0 = 900_000
RERUN_MAPS = 8
#: How far the distance on RERUN_MAPS fresh maps per test may lie from the reported one
#: (on 40 maps per test). Over ten seed sets of 8 maps per test, measured with
#: study.fit.evaluate when the JSON was made, its standard deviation was 0.02-0.04 per
#: family and its largest deviation from the reported value 0.084; 0.12 is three standard
#: deviations.
TOLERANCE = 0.12


@pytest.fixture(autouse=True)
def close_figures():
    yield
    plt.close("all")


def _thesis() -> dict:
    """The thesis's traversed counts, read from the transcription directly."""
    c5 = ast.paper.chapter5()
    t = c5[c5.metric == "traversed"]
    return {(int(r.test), r.package_algorithm): float(r.value) for r in t.itertuples()}


def _rerun(spec: dict, n_maps: int, seed0: int) -> dict:
    """Per (test, algorithm) our mean count: the spec's instances function and the
    ast.search_many keyword arguments as written in the JSON, nothing of study.fit."""
    module, _, name = spec["instances"]["function"].rpartition(".")
    fn = getattr(__import__(module, fromlist=[name]), name)
    insts = fn(n_maps=n_maps, seed0=seed0, **spec["instances"]["kwargs"])
    tests = np.array([i.meta["test"] for i in insts])
    out = {}
    for alg, kw in spec["algorithms"].items():
        b = ast.search_many([i.grid for i in insts], [i.start for i in insts],
                            [i.goal for i in insts], kw["algorithm"],
                            ast.Conventions(**kw["conventions"]), kw["weight"],
                            on_cycle="flag", **kw["options"])
        values = getattr(b, spec["count"])
        for t in range(1, 8):
            out[(t, alg)] = float(values[tests == t].mean())
    return out


def _distance(ours: dict) -> tuple:
    th = _thesis()
    logs = np.array([math.log(ours[k] / th[k]) for k in th])
    return float(np.abs(logs).mean()), float(np.abs(logs).max())


@pytest.fixture(scope="module")
def best_fit() -> dict:
    with open(ast.data_path("results", "audit_best_fit.json")) as fh:
        return json.load(fh)


def test_best_fit_json_has_the_rerunnable_form(best_fit):
    assert best_fit["count"] in ("expanded", "generated", "pushes")
    assert best_fit["instances"]["function"] == "astar_study.study.chapter5.instances"
    assert set(best_fit["algorithms"]) == {"astar", "improved_astar", "modified_astar"}
    for kw in best_fit["algorithms"].values():
        assert set(kw) == {"algorithm", "conventions", "weight", "options"}
        ast.Conventions(**kw["conventions"])  # valid fields
    # the top level is the best overall family's reading
    overall = best_fit["families"]["overall"]["spec"]
    assert {k: best_fit[k] for k in overall} == overall


@pytest.mark.parametrize("family", F.FAMILIES)
def test_best_fit_reruns_on_fresh_seeds(best_fit, family):
    """Every family's reading, re-run on seeds the fit never saw, lands within TOLERANCE
    of the distance reported for it (and the notebook shows)."""
    fam = best_fit["families"][family]
    d, worst = _distance(_rerun(fam["spec"], RERUN_MAPS, RERUN_SEED0))
    reported = fam["fresh"]["mean_abs_log"]
    assert abs(d - reported) <= TOLERANCE, (family, d, reported)
    assert worst >= d


def test_best_fit_meets_the_target_or_says_so(best_fit):
    """The fit's target: a mean |log| error of at most 0.5 on fresh seeds; the figures
    the README quotes are the JSON's."""
    fresh = best_fit["families"]["overall"]["fresh"]
    assert fresh["mean_abs_log"] <= 0.5
    assert best_fit["families"]["defaults"]["fresh"]["mean_abs_log"] > 1.0
    for family in F.FAMILIES:
        loo = best_fit["families"][family]["leave_one_out"]
        assert set(loo["per_test"]) == {str(t) for t in range(1, 8)}


# --- the pieces ---------------------------------------------------------------------------


def test_reading_spec_defaults_are_the_package_defaults():
    runs = F.spec_runs(F.reading_spec(F.Reading()))
    assert runs["astar"] == ("astar", ast.THESIS, 1.0, {"compare": "g", "reopen": True})
    name, conv, w, opts = runs["modified_astar"]
    assert (name, conv, w) == ("modified_astar", ast.THESIS, 1.0)
    assert opts == dict(compare="g", reopen=True, penalty_scale=1.0, optimal_child="min_h",
                        penalty_on_update=False, parent_weight=1.0)
    assert runs["improved_astar"][3] == dict(compare="g", reopen=True, parent_weight=1.0)
    spec = F.reading_spec(F.Reading(astar_weight=0.25, block=3, heuristic="octile"))
    assert spec["algorithms"]["astar"]["algorithm"] == "weighted_astar"
    assert spec["algorithms"]["astar"]["weight"] == 0.25
    assert spec["instances"]["kwargs"] == {"block": 3}
    assert F.spec_runs(spec)["improved_astar"][1].heuristic == "octile"
    json.dumps(spec)  # plain JSON


def test_evaluate_agrees_with_searches_one_by_one():
    """study.fit.evaluate against ast.search per query, by hand."""
    r = F.Reading(count="generated", astar_weight=0.3, improved_weight=0.4,
                  modified_weight=0.2, penalty_scale=0.01)
    spec = F.reading_spec(r)
    tab = F.evaluate(spec, 2, 77)
    insts = chapter5.instances(2, 77)
    th = _thesis()
    for alg, (name, conv, w, opts) in F.spec_runs(spec).items():
        for t in range(1, 8):
            vals = [ast.search(i.grid, i.start, i.goal, name, conv, w, **opts).generated
                    for i in insts if i.meta["test"] == t]
            row = tab[(tab.test == t) & (tab.algorithm == alg)].iloc[0]
            assert row["mean"] == pytest.approx(np.mean(vals))
            assert row["log_ratio"] == pytest.approx(math.log(np.mean(vals) / th[(t, alg)]))
            assert row.ci_low <= row["mean"] <= row.ci_high
    d = F.distance(tab)
    assert d["mean_abs_log"] == pytest.approx(tab.log_ratio.abs().mean())
    assert d["max_abs_log"] >= d["mean_abs_log"]


def test_evaluator_matches_evaluate_on_the_same_maps():
    r = F.Reading(count="pushes", improved_weight=0.5, compare="f")
    ev = F.Evaluator(2, 5)
    tab = F.evaluate(F.reading_spec(r), 2, 5)
    for alg in F.ALGORITHMS:
        got = ev.log_ratios(r, alg)[F.COUNTS.index("pushes")]
        want = tab[tab.algorithm == alg].sort_values("test").log_ratio.to_numpy()
        np.testing.assert_allclose(got, want)
    assert ev.score(r) == pytest.approx(tab.log_ratio.abs().mean())
    assert len(ev.runs()) == 3
    ev.score(r)  # cached: no new run
    assert len(ev.runs()) == 3


@pytest.fixture(scope="module")
def small_grid():
    ev = F.Evaluator(2, 3)
    combos = [dict(F.Reading()._asdict(), **{k: v for k, v in kv.items()})
              for kv in ({}, {"heuristic": "chebyshev", "tie_break": "lifo"})]
    combos = [{k: c[k] for k in F.SHARED} for c in combos]
    return ev, F.coarse_grid(ev, combos)


def test_families_nest_on_the_grid(small_grid):
    """Each family holds the one before it (on the same grid), so none is worse:
    defaults >= one weight >= a weight per algorithm, and defaults >= full weights."""
    ev, grid = small_grid
    best = {f: F.family_best(grid, f)[0] for f in ("defaults", "full_weight", "one_weight",
                                                  "per_algorithm")}
    d = {f: v[0] for f, v in best.items()}
    assert d["defaults"] >= d["full_weight"] - 1e-12
    assert d["defaults"] >= d["one_weight"] - 1e-12 >= d["per_algorithm"] - 2e-12
    for dist, r in best.values():  # the grid's sums are the evaluator's scores
        assert ev.score(r) == pytest.approx(dist)
    r = best["defaults"][1]
    assert r._replace(count="expanded") == F.Reading()
    w = best["one_weight"][1]
    assert w.astar_weight == w.improved_weight == w.modified_weight


def test_refine_never_worse_and_stays_in_bounds(small_grid):
    ev, grid = small_grid
    d0, r0 = F.family_best(grid, "per_algorithm")[0]
    d, r = F.refine(ev, r0, F.FREE["per_algorithm"], max_evals=15)
    assert d <= d0 + 1e-12
    assert all(0.0 <= getattr(r, k) <= 2.0 for k in ("astar_weight", "improved_weight",
                                                     "modified_weight"))
    assert 1e-4 <= r.penalty_scale <= 10.0
    assert ev.score(r) == pytest.approx(d)


def test_bad_specs_raise(tmp_path):
    p = tmp_path / "bad.json"
    p.write_text(json.dumps({"count": "expanded", "algorithms": {}}))
    with pytest.raises(ast.AstarStudyError, match="needs the key 'instances'"):
        F.load_spec(p)
    spec = F.reading_spec(F.Reading())
    p.write_text(json.dumps(dict(spec, count="moves")))
    with pytest.raises(ast.AstarStudyError, match="count must be one of"):
        F.load_spec(p)
    p.write_text(json.dumps(spec))
    assert F.load_spec(p) == spec
    bad = dict(spec, instances={"function": "astar_study.study.nowhere.maps", "kwargs": {}})
    with pytest.raises(ast.AstarStudyError, match="does not exist"):
        F.evaluate(bad, 1, 0)
    with pytest.raises(ast.AstarStudyError, match="unknown Chapter 5 algorithm"):
        F.algorithm_kwargs(F.Reading(), "jps")
    with pytest.raises(ast.AstarStudyError, match="family_best reads the grid families"):
        F.family_best(pd.DataFrame(), "overall")


def test_fit_figure():
    rows = []
    for fam in ("defaults", "overall"):
        for alg in F.ALGORITHMS:
            for t in range(1, 8):
                m = 10.0 * t + (fam == "overall")
                rows.append(dict(family=fam, test=t, algorithm=alg, thesis=12.0 * t,
                                 mean=m, ci_low=m - 1, ci_high=m + 1, n=4))
    fig = check_figure(lambda: vau.fit_figure(pd.DataFrame(rows)))
    assert len(fig.axes) == 3
    assert all(ax.get_yscale() == "log" for ax in fig.axes)
    with pytest.raises(ast.AstarStudyError, match="needs the columns"):
        vau.fit_figure(pd.DataFrame(rows).drop(columns="ci_low"))
