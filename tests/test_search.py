"""``astar_study.search``: invariants of every algorithm of the family, the options of the
thesis's variants, hand-checked scenarios, traces, input conversion and determinism."""

from __future__ import annotations

import collections
import dataclasses
import math
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from hypothesis import given
from hypothesis import strategies as st

import astar_study as ast
from conftest import (
    CORE_ALGORITHMS,
    THESIS_VARIANTS,
    algorithm_options,
    conventions,
    grid_cases,
    make_grid,
)
from invariants import check_result, check_trace, digest
from reference import (
    ALGORITHM_TABLE,
    CORNER_RULES,
    SQRT2,
    reachable_from_distances,
    scipy_distances,
    shortest_cost,
)

#: Conventions the seeded invariant sweep runs under: the two presets and mixtures.
SWEEP_CONVENTIONS = {
    "thesis": ast.THESIS,
    "movingai": ast.MOVINGAI,
    "thesis_expand_octile": ast.THESIS.replace(goal_test="expand", step_cost="octile"),
    "movingai_cut_lifo": ast.MOVINGAI.replace(corner_cutting="allowed", tie_break="lifo"),
    "four_connected": ast.Conventions(4, "unit", "manhattan", "never", "generate", "smaller_h"),
    "one_free_euclid": ast.Conventions(8, "octile", "euclidean", "if_one_free", "expand", "fifo"),
}


def truth(grid, start, goal, conv):
    """(optimum, reachable set) from the references."""
    dist = scipy_distances(grid, start, conv)
    return float(dist[tuple(goal)]), reachable_from_distances(dist)


def cycle_allowed(kw):
    """SearchError (parent cycle) is documented for compare='f' only; it needs a closed
    cell to be re-parented, so never happens without re-opening."""
    return kw.get("compare", "g") == "f" and kw.get("reopen", True)


def run_checked(grid, start, goal, algorithm, conv, kw=None, trace=False, truth_=None):
    """Search and check every invariant; return the result or None on a documented
    parent cycle."""
    kw = kw or {}
    optimum, reachable = truth_ or truth(grid, start, goal, conv)
    try:
        res = ast.search(grid, start, goal, algorithm, conv, trace=trace, **kw)
    except ast.SearchError as exc:
        assert cycle_allowed(kw), f"SearchError with {kw}: {exc}"
        assert "parent pointers form a cycle" in str(exc)
        return None
    check_result(res, grid, start, goal, conv, optimum=optimum, reachable=reachable)
    assert res.algorithm == algorithm and res.conventions == conv
    return res


# --- the core algorithms are all there --------------------------------------------------


def test_every_best_first_algorithm_is_offered():
    assert set(ALGORITHM_TABLE) <= set(ast.ALGORITHMS)
    assert CORE_ALGORITHMS == tuple(a for a in ast.ALGORITHMS if a in ALGORITHM_TABLE)


# --- invariants on random grids ---------------------------------------------------------


@pytest.mark.parametrize("algorithm", CORE_ALGORITHMS)
@given(data=st.data(), case=grid_cases(max_side=40), conv=conventions())
def test_invariants_hypothesis(algorithm, data, case, conv):
    grid, start, goal = case
    kw = data.draw(algorithm_options(algorithm), label="options")
    trace = data.draw(st.booleans(), label="trace")
    run_checked(grid, start, goal, algorithm, conv, kw, trace=trace)


def test_invariants_seeded_sweep():
    """250 grids x 6 conventions x 7 algorithms, default options."""
    for seed in range(250):
        rng = np.random.default_rng(seed)
        rows, cols = (int(v) for v in rng.integers(1, 49, 2))
        grid, start, goal = make_grid(rows, cols, float(rng.uniform(0, 0.6)), rng)
        for conv in SWEEP_CONVENTIONS.values():
            t = truth(grid, start, goal, conv)
            for algorithm in CORE_ALGORITHMS:
                res = run_checked(grid, start, goal, algorithm, conv, truth_=t)
                assert res is not None


THESIS_OPTIONS = [
    dict(optimal_child=child, compare=compare, reopen=reopen, penalty_on_update=pou,
         penalty_scale=scale, weight=weight)
    for child in ("min_h", "min_f", "min_h_any")
    for compare in ("g", "f")
    for reopen in (True, False)
    for pou in (False, True)
    for scale, weight in ((1.0, 1.0), (0.25, 0.5), (2.0, 2.0))
]


def thesis_kw(algorithm, kw):
    if algorithm == "modified_astar":
        return kw
    return {k: kw[k] for k in ("compare", "reopen", "weight")}


def test_thesis_variant_options_keep_invariants():
    """Every combination of the thesis's ambiguities (docs/thesis_reading.md,
    "Ambiguities"), on 40 grids under THESIS
    and MOVINGAI, for improved and modified A*."""
    for seed in range(40):
        rng = np.random.default_rng(1000 + seed)
        rows, cols = (int(v) for v in rng.integers(2, 33, 2))
        grid, start, goal = make_grid(rows, cols, float(rng.uniform(0, 0.5)), rng)
        for conv in (ast.THESIS, ast.MOVINGAI):
            t = truth(grid, start, goal, conv)
            for algorithm in THESIS_VARIANTS:
                seen = set()
                for kw in THESIS_OPTIONS:
                    kw = thesis_kw(algorithm, kw)
                    if repr(kw) in seen:
                        continue
                    seen.add(repr(kw))
                    run_checked(grid, start, goal, algorithm, conv, kw, truth_=t)


def fingerprint(res):
    return (res.expanded, res.generated, res.pushes, res.reopened, res.path.tobytes())


@pytest.mark.parametrize(
    "option, values",
    [
        ("optimal_child", ["min_h", "min_f", "min_h_any"]),
        ("penalty_on_update", [False, True]),
        ("penalty_scale", [1.0, 0.1]),
        ("weight", [1.0, 2.0]),
        ("compare", ["g", "f"]),
        ("reopen", [True, False]),
    ],
)
def test_each_option_changes_something(option, values):
    """No option is silently ignored: on some seeded THESIS grid, each value of each
    option of modified_astar gives different counts or path from the default."""
    # compare='f' with re-opening mostly ends in a parent cycle: compare it without
    base = dict(reopen=False) if option == "compare" else {}
    # min_f differs from min_h only through the step cost (see the next test), and not even
    # then with Manhattan h: a diagonal changes it by 0 or 2, so h and f rank alike.
    conv = ast.THESIS
    if option == "optimal_child":
        conv = ast.THESIS.replace(step_cost="octile", heuristic="octile")
    differs = {v: False for v in values[1:]}
    for seed in range(60):
        grid, start, goal = make_grid(24, 24, 0.25, seed, (0, 0), (23, 23))
        ref = ast.search(grid, start, goal, "modified_astar", conv, **base, **{option: values[0]})
        for v in values[1:]:
            kw = {**base, option: v}
            try:
                res = ast.search(grid, start, goal, "modified_astar", conv, **kw)
            except ast.SearchError:
                continue
            differs[v] |= fingerprint(res) != fingerprint(ref)
        if all(differs.values()):
            break
    assert all(differs.values()), differs


@given(case=grid_cases(max_side=24), conv=conventions(step_cost="unit"))
def test_min_f_is_min_h_with_unit_steps(case, conv):
    """With unit steps every child of x has f = g(x) + 1 + w (h(y) + h(x)) before V, so
    the smallest f is the smallest h: optimal_child='min_f' is 'min_h' under THESIS."""
    grid, start, goal = case
    a = ast.search(grid, start, goal, "modified_astar", conv, optimal_child="min_h")
    b = ast.search(grid, start, goal, "modified_astar", conv, optimal_child="min_f")
    assert fingerprint(a) == fingerprint(b)


def test_compare_f_parent_cycles_are_counted():
    """compare='f' (the literal "compare the value of Y") lets a closed cell be
    're-improved' through its own descendant, so the parent pointers can loop and
    ``search`` raises SearchError. This counts how often on 300 solvable random maps (the
    numbers are reported in the test output with -s); the outcome is documented, so the
    test only pins that it happens, that the message says what to do, and that
    reopen=False and compare='g' never cycle."""
    counts = collections.Counter()
    for seed in range(300):
        rng = np.random.default_rng(20_000 + seed)
        rows, cols = (int(v) for v in rng.integers(5, 49, 2))
        grid, start, goal = make_grid(rows, cols, float(rng.uniform(0, 0.4)), rng)
        for cname, conv in (("thesis", ast.THESIS), ("movingai", ast.MOVINGAI)):
            if start == goal or not ast.search(grid, start, goal, "bfs", conv).found:
                continue
            for algorithm in THESIS_VARIANTS:
                for reopen in (True, False):
                    key = (cname, algorithm, f"reopen={reopen}")
                    counts[key + ("runs",)] += 1
                    try:
                        ast.search(grid, start, goal, algorithm, conv, compare="f", reopen=reopen)
                    except ast.SearchError as exc:
                        counts[key + ("cycles",)] += 1
                        assert "use compare='g'" in str(exc)
                ast.search(grid, start, goal, algorithm, conv)  # compare='g': never raises
    lines = []
    for key in sorted({k[:3] for k in counts}):
        runs, cycles = counts[key + ("runs",)], counts[key + ("cycles",)]
        lines.append(f"{' '.join(key)}: {cycles}/{runs} = {100 * cycles / runs:.1f} %")
        if key[2] == "reopen=False":
            assert cycles == 0
    print("\ncompare='f' parent cycles on solvable random maps:\n  " + "\n  ".join(lines))
    assert counts[("thesis", "improved_astar", "reopen=True", "cycles")] > 0


# --- hand-checked scenarios, as data ----------------------------------------------------
# S start, G goal (S alone: start == goal), '#' obstacle. "optimum" maps
# (connectivity, corner rule) to the optimal (moves with unit steps, cost with octile
# steps), or None when the goal is unreachable; 4-connected moves ignore the corner rule.

R2 = SQRT2
SCENARIOS = [
    dict(
        name="unreachable_goal_behind_a_wall",
        map=["S.#..", "..#.G", "..#.."],
        optimum={(8, c): None for c in CORNER_RULES} | {(4, "any"): None},
        reachable_cells=6,
    ),
    dict(
        name="start_is_goal",
        map=["...", ".S.", "..."],
        optimum={(8, c): (0, 0.0) for c in CORNER_RULES} | {(4, "any"): (0, 0.0)},
    ),
    dict(
        name="one_by_one_grid",
        map=["S"],
        optimum={(8, c): (0, 0.0) for c in CORNER_RULES} | {(4, "any"): (0, 0.0)},
    ),
    dict(
        name="one_by_two_grid",
        map=["SG"],
        optimum={(8, c): (1, 1.0) for c in CORNER_RULES} | {(4, "any"): (1, 1.0)},
    ),
    dict(
        name="squeeze_between_two_obstacles",
        map=["S#", "#G"],
        optimum={
            (8, "allowed"): (1, R2),
            (8, "if_one_free"): None,
            (8, "never"): None,
            (4, "any"): None,
        },
    ),
    dict(
        name="diagonal_past_one_obstacle",
        map=["S#", ".G"],
        optimum={
            (8, "allowed"): (1, R2),
            (8, "if_one_free"): (1, R2),
            (8, "never"): (2, 2.0),
            (4, "any"): (2, 2.0),
        },
    ),
    dict(
        name="one_cell_wide_snake_corridor",
        map=["S#...", ".#.#.", ".#.#.", "...#G"],
        # 4-connected: down 3, right 2, up 3, right 2, down 3 = 13. Diagonals may cut the
        # four inner corners (each passes one obstacle and one free cell): 9 moves,
        # 5 straight + 4 diagonal.
        optimum={
            (8, "allowed"): (9, 5 + 4 * R2),
            (8, "if_one_free"): (9, 5 + 4 * R2),
            (8, "never"): (13, 13.0),
            (4, "any"): (13, 13.0),
        },
    ),
    dict(
        name="straight_corridor",
        map=["#######", "S.....G", "#######"],
        optimum={(8, c): (6, 6.0) for c in CORNER_RULES} | {(4, "any"): (6, 6.0)},
    ),
    dict(
        name="diagonal_wall_with_cut_gaps",
        # a diagonal wall whose only crossing is between two obstacles
        map=["S..#", "..#.", ".#..", "#..G"],
        optimum={
            (8, "allowed"): (3, 3 * R2),
            (8, "if_one_free"): None,
            (8, "never"): None,
            (4, "any"): None,
        },
    ),
    dict(
        name="open_room_corner_to_corner",
        map=["S...", "....", "...G"],
        optimum={(8, c): (3, 1 + 2 * R2) for c in CORNER_RULES} | {(4, "any"): (5, 5.0)},
    ),
]


def parse_map(rows):
    grid = np.array([[ch == "#" for ch in row] for row in rows], dtype=bool)
    where = {ch: (r, c) for r, row in enumerate(rows) for c, ch in enumerate(row) if ch in "SG"}
    return grid, where["S"], where.get("G", where["S"])


def scenario_params():
    for sc in SCENARIOS:
        for (conn, corner), want in sc["optimum"].items():
            corners = CORNER_RULES if corner == "any" else (corner,)
            for c in corners:
                yield pytest.param(sc, conn, c, want, id=f"{sc['name']}-{conn}-{c}")


@pytest.mark.parametrize("scenario, connectivity, corner, want", list(scenario_params()))
def test_hand_checked_scenario(scenario, connectivity, corner, want):
    grid, start, goal = parse_map(scenario["map"])
    h_for = {(8, "unit"): "chebyshev", (8, "octile"): "octile", (4, "unit"): "manhattan",
             (4, "octile"): "manhattan"}
    for step, k in (("unit", 0), ("octile", 1)):
        rules = dict(connectivity=connectivity, step_cost=step, corner=corner)
        ref = shortest_cost(grid, start, goal, **rules)
        assert (want is None and math.isinf(ref)) or (want and math.isclose(ref, want[k]))
        optimal = ast.Conventions(connectivity, step, h_for[(connectivity, step)], corner,
                                  "expand", "fifo")
        for algorithm in ("astar", "dijkstra", "bfs"):
            res = run_checked(grid, start, goal, algorithm, optimal)
            if want is None:
                assert not res.found
                assert res.path.shape == (0, 2) and math.isnan(res.cost) and res.moves == -1
                if "reachable_cells" in scenario:
                    assert res.generated == scenario["reachable_cells"]
            else:
                assert res.found
                if algorithm == "bfs" or step == "unit":
                    assert res.moves == want[0]
                if algorithm != "bfs":
                    assert math.isclose(res.cost, want[k], abs_tol=1e-12)
        # every algorithm under thesis-like rules agrees on reachability
        thesis_like = ast.Conventions(connectivity, step, "manhattan", corner, "generate", "fifo")
        for algorithm in CORE_ALGORITHMS:
            res = run_checked(grid, start, goal, algorithm, thesis_like)
            assert res.found == (want is not None)
            if start == goal:
                assert (res.expanded, res.generated, res.pushes, res.moves) == (0, 1, 1, 0)
                assert res.path.tolist() == [list(start)] and res.cost == 0 and res.length == 0


def test_not_found_result_shape():
    grid, start, goal = parse_map(SCENARIOS[0]["map"])
    for algorithm in CORE_ALGORITHMS:
        for conv in (ast.THESIS, ast.MOVINGAI):
            res = ast.search(grid, start, goal, algorithm, conv, trace=True)
            assert res.found is False
            assert isinstance(res.path, np.ndarray) and res.path.shape == (0, 2)
            assert np.issubdtype(res.path.dtype, np.integer)
            assert math.isnan(res.cost) and math.isnan(res.length) and res.moves == -1
            assert res.generated == 6 and res.expanded == 6 + res.reopened
            assert not (res.trace["event"] == "goal").any()


# --- the result record ------------------------------------------------------------------


def test_result_record_types():
    grid, start, goal = parse_map(SCENARIOS[6]["map"])
    res = ast.search(grid, start, goal, "astar", "movingai")
    assert isinstance(res, ast.SearchResult)
    assert type(res.found) is bool and isinstance(res.cost, float) and isinstance(res.length, float)
    for name in ("moves", "expanded", "generated", "pushes", "reopened"):
        assert type(getattr(res, name)) is int, name
    assert res.path.dtype == np.int64 and res.path.shape == (res.moves + 1, 2)
    assert res.trace is None
    assert res.conventions == ast.MOVINGAI and res.algorithm == "astar"
    with pytest.raises(dataclasses.FrozenInstanceError):
        res.found = False  # type: ignore[misc]


def test_presets():
    assert ast.THESIS == ast.Conventions(8, "unit", "manhattan", "allowed", "generate", "fifo")
    assert (ast.MOVINGAI.connectivity, ast.MOVINGAI.step_cost, ast.MOVINGAI.heuristic,
            ast.MOVINGAI.corner_cutting, ast.MOVINGAI.goal_test) == (
        8, "octile", "octile", "never", "expand")
    assert ast.PRESETS == {"thesis": ast.THESIS, "movingai": ast.MOVINGAI}
    grid, start, goal = make_grid(20, 20, 0.2, 3, (0, 0), (19, 19))
    for name, conv in ast.PRESETS.items():
        by_name = ast.search(grid, start, goal, "modified_astar", name)
        by_value = ast.search(grid, start, goal, "modified_astar", conv)
        by_upper = ast.search(grid, start, goal, "modified_astar", name.upper())
        assert digest(by_name) == digest(by_value) == digest(by_upper)


def test_conventions_replace_and_case():
    conv = ast.THESIS.replace(heuristic="CHEBYSHEV", corner_cutting="Never")
    assert conv.heuristic == "chebyshev" and conv.corner_cutting == "never"
    assert ast.THESIS.heuristic == "manhattan"  # frozen: replace made a copy


# --- traces -----------------------------------------------------------------------------

TRACE_COLUMNS = ["event", "row", "col", "parent_row", "parent_col", "g", "h", "h_parent", "V", "f"]


@pytest.mark.parametrize("algorithm", CORE_ALGORITHMS)
@pytest.mark.parametrize("preset", ["thesis", "movingai"])
def test_trace_is_consistent_and_does_not_change_the_result(algorithm, preset):
    grid, start, goal = make_grid(30, 30, 0.25, 11, (0, 0), (29, 29))
    plain = ast.search(grid, start, goal, algorithm, preset)
    traced = ast.search(grid, start, goal, algorithm, preset, trace=True)
    assert isinstance(traced.trace, pd.DataFrame)
    assert list(traced.trace.columns) == TRACE_COLUMNS
    assert set(traced.trace["event"]) <= {"push", "update", "pop", "reopen", "goal"}
    assert fingerprint(plain) == fingerprint(traced)
    assert plain.found == traced.found and plain.moves == traced.moves
    first = traced.trace.iloc[0]
    assert first["event"] == "push" and (first["row"], first["col"]) == start
    assert first["parent_row"] == -1 and first["g"] == 0
    check_trace(traced)


@pytest.mark.parametrize("goal_test", ["generate", "expand"])
def test_trace_has_a_goal_event(goal_test):
    """The trace lists push, update, pop, reopen and goal events: a found search
    ends with one 'goal' row, whichever the goal test. (SearchResult docs; the kernel
    records it on generation and for start == goal.)"""
    grid = np.zeros((1, 3), dtype=bool)
    conv = ast.THESIS.replace(goal_test=goal_test)
    res = ast.search(grid, (0, 0), (0, 2), "astar", conv, trace=True)
    goal_rows = res.trace[res.trace["event"] == "goal"]
    assert len(goal_rows) == 1, res.trace
    assert res.trace.iloc[-1]["event"] == "goal"
    assert (goal_rows.iloc[0]["row"], goal_rows.iloc[0]["col"]) == (0, 2)


def test_trace_grows_past_its_first_allocation():
    """Tens of thousands of events: the trace buffer must grow, and stay consistent."""
    grid, start, goal = make_grid(150, 150, 0.2, 5, (0, 0), (149, 149))
    res = ast.search(grid, start, goal, "dijkstra", ast.MOVINGAI, trace=True)
    assert len(res.trace) > 10_000
    check_trace(res)


# --- input conversion -------------------------------------------------------------------


def test_grid_dtypes_and_layouts_give_the_same_result():
    grid, start, goal = make_grid(23, 31, 0.3, 8, (0, 0), (22, 30))
    want = digest(ast.search(grid, start, goal, "modified_astar", "thesis", trace=True))
    big = np.zeros((46, 62), dtype=bool)
    big[::2, ::2] = grid
    variants = {
        "int": grid.astype(int),
        "uint8": grid.astype(np.uint8),
        "float": grid.astype(float) * 3.5,
        "list": grid.tolist(),
        "int list": grid.astype(int).tolist(),
        "fortran": np.asfortranarray(grid),
        "strided view": big[::2, ::2],
        "transposed twice": grid.T.copy().T,
        "negative obstacles": -grid.astype(np.int16),
    }
    for name, g in variants.items():
        res = ast.search(g, start, goal, "modified_astar", "thesis", trace=True)
        assert digest(res) == want, name


def test_public_inputs_never_add_a_kernel_specialisation():
    """Every input variant is normalised before the kernel, so the kernel keeps one
    compiled signature per process (each new one costs seconds of JIT): read-only grids
    (np.load(mmap_mode='r'), setflags), numpy scalars for endpoints and options,
    float connectivity, truthy non-bool flags."""
    from astar_study import kernels

    kernel = getattr(kernels, "best_first", None)
    if kernel is None or not hasattr(kernel, "signatures"):
        pytest.skip("no best_first dispatcher to inspect")
    grid, start, goal = make_grid(12, 12, 0.2, 6, (0, 0), (11, 11))
    ast.search(grid, start, goal, "astar", "thesis")
    ast.search(grid, start, goal, "modified_astar", "thesis", trace=True)
    before = [str(s) for s in kernel.signatures]
    readonly = grid.copy()
    readonly.setflags(write=False)
    calls = [
        lambda: ast.search(readonly, start, goal, "astar", "thesis"),
        lambda: ast.search(grid.astype(np.int8), (np.int32(0), np.int64(0)), (np.uint16(11), 11)),
        lambda: ast.search(np.asfortranarray(grid), start, goal, "astar", ast.MOVINGAI),
        lambda: ast.search(grid, start, goal, "weighted_astar", ast.Conventions(connectivity=8.0),
                           weight=np.float32(1.5)),
        lambda: ast.search(grid, start, goal, "modified_astar", "thesis", trace=1, reopen=0,
                           penalty_on_update=1, penalty_scale=np.int64(2), weight=2),
    ]
    for i, call in enumerate(calls):
        call()
        after = [str(s) for s in kernel.signatures]
        assert after == before, f"call {i} compiled a new specialisation: {after[len(before):]}"


def test_search_does_not_mutate_its_input():
    grid, start, goal = make_grid(20, 20, 0.3, 2, (0, 0), (19, 19))
    before = grid.copy()
    for algorithm in CORE_ALGORITHMS:
        ast.search(grid, start, goal, algorithm, "thesis", trace=True)
    assert np.array_equal(grid, before) and grid.dtype == bool


def test_endpoint_types_are_accepted():
    grid, start, goal = make_grid(10, 10, 0.2, 4, (0, 0), (9, 9))
    want = digest(ast.search(grid, start, goal, "astar", "thesis"))
    for s, t in [
        ([0, 0], [9, 9]),
        (np.array([0, 0]), np.array([9, 9])),
        ((np.int64(0), np.int32(0)), (np.uint8(9), np.int16(9))),
    ]:
        assert digest(ast.search(grid, s, t, "astar", "thesis")) == want


# --- determinism ------------------------------------------------------------------------


DETERMINISM_CASES = [
    (algorithm, preset, kw)
    for algorithm in CORE_ALGORITHMS
    for preset in ("thesis", "movingai")
    for kw in ([{}] if algorithm not in THESIS_VARIANTS
               else [{}, {"compare": "f", "reopen": False}])
]


@pytest.mark.parametrize("algorithm, preset, kw", DETERMINISM_CASES)
def test_same_inputs_same_results_bit_for_bit(algorithm, preset, kw):
    grid, start, goal = make_grid(40, 40, 0.25, 99, (0, 0), (39, 39))
    first = ast.search(grid, start, goal, algorithm, preset, trace=True, **kw)
    # another search in between, on another grid: no state is kept between calls
    other, s2, t2 = make_grid(17, 9, 0.1, 1, (0, 0), (16, 8))
    ast.search(other, s2, t2, algorithm, preset, trace=True, **kw)
    second = ast.search(grid.copy(), start, goal, algorithm, preset, trace=True, **kw)
    assert digest(first) == digest(second)
    pd.testing.assert_frame_equal(first.trace, second.trace, check_exact=True)
    assert first.path.tobytes() == second.path.tobytes()
    assert float(first.cost).hex() == float(second.cost).hex()


DIGEST_SCRIPT = textwrap.dedent(
    """
    import sys
    sys.path.insert(0, {tests!r})
    import astar_study as ast
    from conftest import make_grid
    from invariants import digest
    grid, start, goal = make_grid(40, 40, 0.25, 99, (0, 0), (39, 39))
    for algorithm, preset in {cases!r}:
        print(digest(ast.search(grid, start, goal, algorithm, preset, trace=True)))
    """
)


def test_same_results_across_processes():
    """A fresh interpreter (its own JIT load) gives the same bits."""
    cases = [("astar", "movingai"), ("improved_astar", "thesis"), ("modified_astar", "thesis")]
    grid, start, goal = make_grid(40, 40, 0.25, 99, (0, 0), (39, 39))
    here = [digest(ast.search(grid, start, goal, a, p, trace=True)) for a, p in cases]
    script = DIGEST_SCRIPT.format(tests=str(Path(__file__).resolve().parent), cases=cases)
    out = subprocess.run(
        [sys.executable, "-c", script], capture_output=True, text=True, timeout=300
    )
    assert out.returncode == 0, out.stderr
    assert out.stdout.split() == here


def test_convention_codes_follow_every_way_of_making_a_value():
    """The codes are computed once per value (search asks for them on every call); a
    replaced, copied or unpickled value has its own, equal to a fresh construction's."""
    import copy
    import pickle

    fields = ("connectivity", "step_cost", "heuristic", "corner_cutting", "goal_test",
              "tie_break")

    def fresh(conv):
        return ast.Conventions(**{f: getattr(conv, f) for f in fields}).codes()

    moved = ast.THESIS.replace(connectivity=4, step_cost="octile", tie_break="lifo")
    assert moved.codes() == (4, 1, 1, 0, 0, 1) == fresh(moved)
    assert ast.THESIS.codes() == (8, 0, 1, 0, 0, 0)
    for conv in (ast.MOVINGAI, moved):
        for copied in (copy.copy(conv), copy.deepcopy(conv), pickle.loads(pickle.dumps(conv))):
            assert copied == conv and copied.codes() == fresh(conv)


def test_endpoint_fast_path_accepts_and_rejects_as_the_general_one():
    grid = np.zeros((3, 4), bool)
    grid[1, 2] = True
    for cell in [(0, 0), [2, 3], (np.int64(2), 0), (1.0, 3)]:
        res = ast.search(grid, cell, (2, 3), "astar", "movingai")
        assert res.found and tuple(res.path[0]) == (int(cell[0]), int(cell[1]))
    for bad, match in [((True, 0), "pair of integers"), ((0, 0.5), "pair of integers"),
                       ((3, 0), "outside the grid"), ((-1, 0), "outside the grid"),
                       ((1, 2), "obstacle"), ((0, 0, 0), "pair of integers")]:
        with pytest.raises(ast.EndpointError, match=match):
            ast.search(grid, bad, (2, 3), "astar", "movingai")


def test_kept_plans_never_let_a_bad_option_through():
    """search() keeps its validated kernel arguments per call (kernel_plan): an option
    equal to a kept one but of another type is still checked, and unhashable ones too."""
    from astar_study.search import kernel_plan

    grid = np.zeros((4, 4), bool)
    ok = ast.search(grid, (0, 0), (3, 3), "weighted_astar", "movingai", weight=1.0)
    assert digest(ast.search(grid, (0, 0), (3, 3), "weighted_astar", "movingai",
                             weight=1)) == digest(ok)  # an int is a number: accepted
    for bad, match in [(True, "weight must be a number"), (np.bool_(True), "must be a number"),
                       ([1.0], "must be a number"), (math.nan, "finite")]:
        for _ in range(2):  # and not kept after the first refusal
            with pytest.raises(ast.AlgorithmError, match=match):
                ast.search(grid, (0, 0), (3, 3), "weighted_astar", "movingai", weight=bad)
    with pytest.raises(ast.AlgorithmError, match="does not apply"):
        ast.search(grid, (0, 0), (3, 3), "astar", "movingai", weight=2.0)
    with pytest.raises(ast.AlgorithmError, match="options of 'modified_astar' only"):
        ast.search(grid, (0, 0), (3, 3), "astar", "movingai", penalty_scale=2)
    # the same answer as building it afresh, for every preset and algorithm
    from astar_study.search import ALGORITHMS, algorithm_codes, kernel_args
    for conv in ast.PRESETS.values():
        for algorithm in ALGORITHMS:
            args, live = kernel_plan(algorithm, conv)
            assert args == kernel_args(algorithm, conv, algorithm_codes(algorithm))
            assert live == (algorithm in ("greedy", "improved_astar", "modified_astar"))


def test_result_constructor_sets_every_field_as_the_frozen_init():
    names = [f.name for f in dataclasses.fields(ast.SearchResult)]
    values = dict(found=True, path=np.zeros((1, 2), np.int64), cost=0.0, moves=0, length=0.0,
                  expanded=1, generated=1, pushes=1, reopened=0, trace=None,
                  algorithm="jps", conventions=ast.MOVINGAI, scanned=5)
    counts = (values["expanded"], values["generated"], values["pushes"], values["reopened"])
    fast = ast.SearchResult._of(True, values["path"], 0.0, 0.0, counts, None, "jps",
                                ast.MOVINGAI, 5)
    slow = ast.SearchResult(**values)
    assert vars(fast).keys() == vars(slow).keys() and repr(fast) == repr(slow)
    assert all(getattr(fast, k) == getattr(slow, k) for k in names if k != "path")
    assert fast.path is slow.path
    with pytest.raises(dataclasses.FrozenInstanceError):
        fast.cost = 1.0  # type: ignore[misc]


_PLAIN_PYTHON_RUNS = textwrap.dedent("""
    import json, numpy as np, astar_study as ast
    g = np.zeros((6, 70), bool); g[2, 1:60] = True; g[4, 3] = True
    q = [((0, 0), (5, 69)), ((5, 0), (0, 65))]
    runs = [(a, c) for a in ("astar", "modified_astar", "bfs") for c in ("thesis", "movingai")]
    runs += [("jps", "movingai"), ("theta_star", "movingai")]
    out = [[r.expanded, r.cost]
           for r in (ast.search(g, s, t, a, c) for a, c in runs for s, t in q)]
    many = ast.search_many(g, [s for s, _ in q], [t for _, t in q], "astar", "movingai")
    print(json.dumps([out, many.expanded.tolist(), many.cost.tolist()]))
""")


def test_kernels_run_as_plain_python():
    """Under NUMBA_DISABLE_JIT=1 (to step through a kernel in a debugger) every kernel runs
    as Python, bit intrinsics and the batch's search function included, with the jitted
    results (on a grid wider than one 64-bit word of JPS's bit lines)."""
    import json
    import os

    env = dict(os.environ, NUMBA_DISABLE_JIT="1")
    proc = subprocess.run([sys.executable, "-c", _PLAIN_PYTHON_RUNS], env=env,
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr[-2000:]
    plain = json.loads(proc.stdout.strip().splitlines()[-1])
    jitted = json.loads(subprocess.run([sys.executable, "-c", _PLAIN_PYTHON_RUNS],
                                       capture_output=True, text=True, timeout=600,
                                       check=True).stdout.strip().splitlines()[-1])
    assert plain == jitted


def test_the_algorithm_table_agrees_with_the_references_table():
    """astar_study.algorithms.TABLE (what search() reads) against the tests' own table of
    the best-first family (reference.ALGORITHM_TABLE, written independently), and every
    other row dispatched to a kernel of its own."""
    from astar_study.algorithms import ALGORITHMS, BEST_FIRST, TABLE
    from astar_study.search import SPECIAL, kernel_conventions

    assert ast.ALGORITHMS == ALGORITHMS == tuple(TABLE)
    assert set(BEST_FIRST) == set(ALGORITHM_TABLE)
    for name, (g_coef, weighted, hp_coef, penalty, zero_h, unit) in ALGORITHM_TABLE.items():
        row = TABLE[name]
        assert (row.g_coef, row.weighted, row.hp_coef, row.penalty,
                row.heuristic == "zero", row.unit_priority) == (
                    g_coef, weighted, hp_coef, penalty, zero_h, unit), name
        assert row.tie_break == ("fifo" if name == "bfs" else None), name
        # what the kernel runs with: the forced heuristic and tie rule in place
        _, _, h_kind, _, _, tie = kernel_conventions(name, ast.MOVINGAI)
        assert h_kind == (0 if zero_h else ast.MOVINGAI.codes()[2])
        assert tie == (0 if name == "bfs" else ast.MOVINGAI.codes()[5])
    assert set(SPECIAL) == set(TABLE) - set(BEST_FIRST)
    assert SPECIAL["theta_star"] is SPECIAL["lazy_theta_star"] is not SPECIAL["jps"]


@pytest.mark.parametrize("empty", [[], np.empty((0, 2), np.int64)])
def test_search_many_of_no_queries_is_an_empty_result(empty):
    grid = np.zeros((5, 5), bool)
    out = ast.search_many(grid, empty, empty, "astar", "movingai", paths=True)
    assert len(out) == 0 and out.paths == []
    for name in ("found", "cost", "moves", "length", "expanded", "generated", "pushes",
                 "reopened"):
        assert getattr(out, name).shape == (0,)
    assert out.found.dtype == bool and out.cost.dtype == np.float64


def test_search_many_still_checks_that_starts_and_goals_pair_up():
    with pytest.raises(ast.EndpointError, match="1 goals for 0 queries"):
        ast.search_many(np.zeros((5, 5), bool), [], [(1, 1)], "astar")
