"""ast.navigate: the robot's loop in unknown terrain, checked against the true map with
the plain-Python references of tests/reference.py (legal moves, BFS reachability,
Dijkstra), on seeded random maps, under several conventions and planners, and with
Hypothesis."""

from __future__ import annotations

import doctest
import math
import zlib

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import astar_study as ast
import astar_study.navigation as nav
import reference as ref
from astar_study.replanning import CONSISTENT

SETTINGS = {
    "movingai": ast.MOVINGAI,
    "thesis": ast.THESIS,
    "four_unit": ast.Conventions(connectivity=4, heuristic="manhattan", goal_test="expand"),
    "if_one_free": ast.MOVINGAI.replace(corner_cutting="if_one_free"),
    "allowed_unit": ast.Conventions(heuristic="chebyshev", goal_test="expand"),
}
#: Planners and the settings they support (JPS: 8-connected octile, goal on expansion).
#: D* Lite: a consistent heuristic (astar_study.replanning.CONSISTENT).
PLANNERS = ("dstar_lite", "astar", "improved_astar", "modified_astar", "weighted_astar",
            "greedy", "bfs", "dijkstra", "jps")


def planners_for(conv):
    jps = conv.connectivity == 8 and conv.step_cost == "octile" and conv.goal_test == "expand" \
        and conv.heuristic != "manhattan"
    dstar = conv.heuristic in CONSISTENT[(conv.connectivity, conv.step_cost)]
    return [p for p in PLANNERS if (p != "jps" or jps) and (p != "dstar_lite" or dstar)]


def check_run(true, s, t, res, conv):
    """Every documented property of a run that the true map decides."""
    traj = res.trajectory
    assert traj.ndim == 2 and traj.shape[1] == 2 and traj.dtype == np.int64
    assert tuple(traj[0]) == s
    assert res.moves == len(traj) - 1
    cells = true.tolist()
    cost = 0.0
    for (r, c), (nr, nc) in zip(traj[:-1].tolist(), traj[1:].tolist()):
        dr, dc = nr - r, nc - c
        assert (dr, dc) in ref.offsets(conv.connectivity), ((r, c), (nr, nc))
        assert ref.legal_move(cells, r, c, dr, dc, conv.corner_cutting), ((r, c), (nr, nc))
        cost += ref.move_cost(dr, dc, conv.step_cost)
    assert not true[traj[:, 0], traj[:, 1]].any()
    assert math.isclose(res.cost, cost, rel_tol=1e-12, abs_tol=1e-12)
    connected = tuple(t) in ref.reachable_cells(true, s, conv)
    assert res.reached == (tuple(traj[-1]) == t)
    assert res.reason in ("", "unreachable", "max_steps")
    assert (res.reason == "") == res.reached
    assert len(res.expanded_per_plan) == res.replans + 1
    assert res.expanded == int(res.expanded_per_plan.sum())
    assert res.plan_time_s <= res.time_s
    return connected


def random_case(rng, max_side=24, max_density=0.4):
    rows, cols = (int(v) for v in rng.integers(2, max_side + 1, 2))
    true = rng.random((rows, cols)) < rng.uniform(0.0, max_density)
    free = np.argwhere(~true)
    if len(free) < 2:
        true[0, 0] = true[-1, -1] = False
        free = np.argwhere(~true)
    s, t = (tuple(int(v) for v in free[rng.integers(len(free))]) for _ in range(2))
    return true, s, t


@pytest.mark.parametrize("setting", list(SETTINGS))
def test_random_maps_reach_whenever_connected(setting):
    conv = SETTINGS[setting]
    rng = np.random.default_rng(2302)
    reached = unreachable = 0
    for k in range(40):
        true, s, t = random_case(rng)
        planner = planners_for(conv)[k % len(planners_for(conv))]
        radius = int(rng.integers(0, 4))
        res = ast.navigate(true, s, t, planner, radius, conventions=conv)
        connected = check_run(true, s, t, res, conv)
        assert res.reached == connected, (planner, radius, s, t)
        if not connected:
            assert res.reason == "unreachable"
            unreachable += 1
        reached += res.reached
    assert reached > 10 and unreachable > 0  # both outcomes exercised


@given(rows=st.integers(1, 16), cols=st.integers(1, 16),
       density=st.sampled_from([0.0, 0.1, 0.25, 0.4, 0.55]), seed=st.integers(0, 2**32 - 1),
       setting=st.sampled_from(list(SETTINGS)), radius=st.integers(0, 3),
       pick=st.integers(0, 100))
def test_hypothesis_runs(rows, cols, density, seed, setting, radius, pick):
    conv = SETTINGS[setting]
    rng = np.random.default_rng(seed)
    true = rng.random((rows, cols)) < density
    s = (int(rng.integers(rows)), int(rng.integers(cols)))
    t = (int(rng.integers(rows)), int(rng.integers(cols)))
    true[s] = true[t] = False
    planners = planners_for(conv)
    res = ast.navigate(true, s, t, planners[pick % len(planners)], radius, conventions=conv)
    assert check_run(true, s, t, res, conv) == res.reached


def known_after(res, true, initial, moves):
    """The robot's known map after ``moves`` moves, from ``record=True``'s sensed_at."""
    seen = (res.sensed_at >= 0) & (res.sensed_at <= moves)
    return np.where(seen, true, initial)


@pytest.mark.parametrize("replan", ["path", "change"])
@pytest.mark.parametrize("planner", ["astar", "dstar_lite"])
@pytest.mark.parametrize("setting", ["movingai", "four_unit", "allowed_unit"])
def test_every_plan_is_optimal_on_its_known_map(setting, planner, replan):
    conv = SETTINGS[setting]
    rng = np.random.default_rng(99)
    checked = 0
    for _ in range(25):
        true, s, t = random_case(rng, max_side=18)
        res = ast.navigate(true, s, t, planner, int(rng.integers(1, 4)), conventions=conv,
                           replan=replan, record=True)
        check_run(true, s, t, res, conv)
        assert len(res.plans) == res.replans + 1
        initial = np.zeros_like(true)
        for moves, path in res.plans:
            known = known_after(res, true, initial, moves)
            assert tuple(path[0]) == tuple(res.trajectory[moves]) if len(path) else True
            best = ref.shortest_cost(known, tuple(res.trajectory[moves]), t, conv)
            if len(path):
                cost = sum(ref.move_cost(b - d, e - f, conv.step_cost)
                           for (d, f), (b, e) in zip(path[:-1].tolist(), path[1:].tolist()))
                assert math.isclose(cost, best), (moves, cost, best)
                checked += 1
            else:
                assert best == math.inf
    assert checked > 25


def test_known_true_map_travels_the_optimum():
    rng = np.random.default_rng(5)
    for _ in range(30):
        true, s, t = random_case(rng)
        best = ref.shortest_cost(true, s, t, ast.MOVINGAI)
        for planner in ("astar", "jps", "dijkstra", "dstar_lite"):
            res = ast.navigate(true, s, t, planner, 1, known=true)
            check_run(true, s, t, res, ast.MOVINGAI)
            assert res.replans == 0
            if best < math.inf:
                assert res.reached and math.isclose(res.cost, best)
            else:
                assert res.reason == "unreachable" and res.moves == 0


@pytest.mark.parametrize("planner", ["astar", "dstar_lite"])
def test_known_subset_of_true_obstacles_still_reaches(planner):
    rng = np.random.default_rng(11)
    for _ in range(30):
        true, s, t = random_case(rng)
        known = true & (rng.random(true.shape) < 0.5)
        res = ast.navigate(true, s, t, planner, 1, known=known)
        assert check_run(true, s, t, res, ast.MOVINGAI) == res.reached


@pytest.mark.parametrize("planner", ["astar", "dstar_lite"])
def test_false_obstacles_are_freed_and_replanned(planner):
    true = np.zeros((5, 9), bool)
    known = np.zeros_like(true)
    known[1:, 4] = True  # the robot believes in a wall, open at row 0, that is not there
    res = ast.navigate(true, (4, 0), (4, 8), planner, 1, known=known, record=True)
    check_run(true, (4, 0), (4, 8), res, ast.MOVINGAI)
    assert res.reached and res.replans >= 1  # freed cells make it replan
    assert res.cost < ref.shortest_cost(known, (4, 0), (4, 8), ast.MOVINGAI)
    assert known[1:, 4].all()  # the caller's array is not written into
    # a known map that disconnects them: unreachable on the known map, as documented
    known[0, 4] = True
    res = ast.navigate(true, (4, 0), (4, 8), planner, 1, known=known)
    assert not res.reached and res.reason == "unreachable" and res.moves == 0
    # the goal itself believed blocked: unreachable on the known map, a stated result
    blocked_goal = np.zeros_like(true)
    blocked_goal[2, 8] = True
    res = ast.navigate(true, (2, 0), (2, 8), planner, 1, known=blocked_goal)
    assert not res.reached and res.reason == "unreachable" and res.moves == 0


@pytest.mark.parametrize("planner", ["astar", "dstar_lite"])
def test_unreachable_goal_is_a_result(planner):
    true = np.zeros((7, 7), bool)
    true[2:5, 2] = true[2:5, 4] = true[2, 2:5] = true[4, 2:5] = True  # a box round (3, 3)
    res = ast.navigate(true, (0, 0), (3, 3), planner, 1)
    assert check_run(true, (0, 0), (3, 3), res, ast.MOVINGAI) is False
    assert not res.reached and res.reason == "unreachable" and res.moves > 0


def test_replan_after_every_change():
    rng = np.random.default_rng(17)
    for _ in range(20):
        true, s, t = random_case(rng)
        for planner in ("astar", "dstar_lite"):
            lazy = ast.navigate(true, s, t, planner, 2, record=True)
            eager = ast.navigate(true, s, t, planner, 2, replan="change", record=True)
            check_run(true, s, t, eager, ast.MOVINGAI)
            assert eager.reached == lazy.reached
            # one plan per move after which the known map changed, and the first
            changed = {int(m) for m in np.unique(eager.sensed_at[true]) if m > 0}
            assert [m for m, _ in eager.plans[1:]] == sorted(changed)
            assert lazy.replans <= eager.replans


def test_max_steps_and_start_on_goal():
    true = np.zeros((6, 6), bool)
    res = ast.navigate(true, (0, 0), (5, 5), "astar", 1, max_steps=2)
    assert not res.reached and res.reason == "max_steps" and res.moves == 2
    res = ast.navigate(true, (0, 0), (5, 5), "astar", 1, max_steps=0)
    assert res.reason == "max_steps" and res.moves == 0
    res = ast.navigate(true, (0, 0), (5, 5), "astar", 1, max_steps=5)
    assert res.reached and res.moves == 5
    res = ast.navigate(true, (3, 3), (3, 3), "astar", 0, max_steps=0)
    assert res.reached and res.moves == 0 and res.cost == 0.0


def test_radius_zero_senses_only_what_it_touches():
    true = np.zeros((5, 5), bool)
    true[1:4, 2] = True
    res = ast.navigate(true, (2, 0), (2, 4), "astar", 0, record=True)
    check_run(true, (2, 0), (2, 4), res, ast.MOVINGAI)
    assert res.reached
    sensed = res.sensed_at >= 0
    assert sensed[2, 2]  # bumped into the wall
    # it read only its own cells and those its moves touch: all next to its trajectory
    near = np.zeros_like(sensed)
    for r, c in res.trajectory.tolist():
        near[max(r - 1, 0):r + 2, max(c - 1, 0):c + 2] = True
    assert not (sensed & ~near).any()
    assert sensed.sum() < (ast.navigate(true, (2, 0), (2, 4), "astar", 1, record=True)
                           .sensed_at >= 0).sum()


def test_weight_option_and_planner_names():
    true = np.zeros((10, 10), bool)
    true[2:8, 5] = True
    res = ast.navigate(true, (5, 0), (5, 9), "weighted_astar", 2, options={"weight": 2.0})
    assert check_run(true, (5, 0), (5, 9), res, ast.MOVINGAI) and res.reached
    assert ast.PLANNERS[0] == "dstar_lite" and set(ast.GRID_PLANNERS) == set(ast.PLANNERS[1:])
    assert "theta_star" not in ast.PLANNERS


@pytest.mark.parametrize("kwargs, error, words", [
    (dict(start=(0, 1)), ast.EndpointError, "obstacle"),
    (dict(goal=(0, 1)), ast.EndpointError, "obstacle"),
    (dict(start=(9, 0)), ast.EndpointError, "outside"),
    (dict(goal=(0, -1)), ast.EndpointError, "outside"),
    (dict(sensor_radius=-1), ast.NavigationError, "sensor_radius must be >= 0"),
    (dict(sensor_radius=1.5), ast.NavigationError, "whole number"),
    (dict(sensor_radius=True), ast.NavigationError, "whole number"),
    (dict(sensor_radius="2"), ast.NavigationError, "whole number"),
    (dict(max_steps=-3), ast.NavigationError, "max_steps must be >= 0"),
    (dict(known=np.zeros((3, 4), bool)), ast.NavigationError, "shape"),
    (dict(known="abc"), ast.GridError, "known: grid must be 2-D"),
    (dict(planner="a_star"), ast.AlgorithmError, "dstar_lite.*astar"),
    (dict(planner="theta_star"), ast.AlgorithmError, "any-angle.*smooth"),
    (dict(planner="lazy_theta_star"), ast.AlgorithmError, "any-angle"),
    (dict(planner=None), ast.AlgorithmError, "unknown planner"),
    (dict(planner="astar", options=[1]), ast.NavigationError, "dict"),
    (dict(planner="astar", options={"weight": 2.0}), ast.AlgorithmError, "weight"),
    (dict(planner="weighted_astar", options={"weight": -1}), ast.AlgorithmError, ">= 0"),
    (dict(planner="dstar_lite", options={"weight": 2.0}), ast.NavigationError, "no search"),
    (dict(replan="always"), ast.NavigationError, "replan"),
    (dict(planner="jps", conventions="thesis"), ast.AlgorithmError, "jps"),
    (dict(planner="dstar_lite", conventions="thesis"), ast.ReplanningError, "consistent"),
    (dict(conventions="nope"), ast.ConventionError, "preset"),
])
def test_bad_input(kwargs, error, words):
    true = np.zeros((4, 4), bool)
    true[0, 1] = True
    args = dict(true_grid=true, start=(0, 0), goal=(3, 3), planner="astar")
    args.update(kwargs)
    with pytest.raises(error, match=words):
        ast.navigate(**args)
    with pytest.raises(ValueError):  # every input error is a ValueError
        ast.navigate(**args)


class FakeDStarLite(nav.FromScratch):
    """A stand-in with D* Lite's interface (A* from scratch inside), recording calls."""

    calls: list = []

    def __init__(self, grid, start, goal, conventions="movingai", costs=None):
        super().__init__(grid, start, goal, "astar", ast.MOVINGAI, {})
        self.calls.append(("init", tuple(start)))

    def update(self, cells, blocked):
        assert np.asarray(cells).shape[1] == 2
        self.calls.append(("update", len(cells)))
        super().update(cells, blocked)

    def move_to(self, cell):
        r, c = self.start
        assert max(abs(cell[0] - r), abs(cell[1] - c)) == 1  # one move at a time
        self.calls.append(("move", tuple(cell)))
        super().move_to(cell)


def test_dstar_lite_path_drives_the_interface(monkeypatch):
    import sys
    import types

    fake = types.ModuleType("astar_study.replanning")
    fake.DStarLite = FakeDStarLite
    monkeypatch.setitem(sys.modules, "astar_study.replanning", fake)
    FakeDStarLite.calls = []
    rng = np.random.default_rng(3)
    true, s, t = random_case(rng)
    res = ast.navigate(true, s, t, "dstar_lite", 2)
    check_run(true, s, t, res, ast.MOVINGAI)
    moves = [c[1] for c in FakeDStarLite.calls if c[0] == "move"]
    assert moves == [tuple(x) for x in res.trajectory[1:].tolist()]
    same = ast.navigate(true, s, t, "astar", 2)  # the same planner inside: the same run
    assert same.trajectory.tolist() == res.trajectory.tolist()
    assert same.expanded_per_plan.tolist() == res.expanded_per_plan.tolist()


def test_bad_true_grid():
    with pytest.raises(ast.GridError):
        ast.navigate(np.zeros(4), (0, 0), (0, 3), "astar")


def test_docstring_examples():
    assert doctest.testmod(nav, raise_on_error=True).attempted >= 1


# --- the compiled loop (astar_study.kernels.robot) against the Python loop -----------------


def same_run(a, b):
    """Two runs that took the same steps, plans and counts."""
    assert a.trajectory.tolist() == b.trajectory.tolist()
    assert a.reason == b.reason and a.reached == b.reached
    assert a.cost == b.cost and a.moves == b.moves and a.replans == b.replans
    assert a.expanded_per_plan.tolist() == b.expanded_per_plan.tolist()
    assert a.expanded == b.expanded


COMPILED = [("dstar_lite", {}), ("astar", {}), ("modified_astar", {}),
            ("weighted_astar", {"weight": 1.5}), ("improved_astar", {"reopen": False}),
            ("bfs", {}), ("greedy", {})]


@pytest.mark.parametrize("setting", list(SETTINGS))
def test_compiled_loop_matches_the_python_loop(setting):
    conv = SETTINGS[setting]
    rng = np.random.default_rng(zlib.crc32(setting.encode()))
    planners = [(p, o) for p, o in COMPILED if p in planners_for(conv)]
    outcomes = set()
    for k in range(36):
        true, s, t = random_case(rng, max_side=20)
        planner, options = planners[k % len(planners)]
        radius = int(rng.integers(0, 4))
        replan = ("path", "change")[k % 2]
        limit = None if k % 5 else int(rng.integers(0, 30))
        known = None
        if k % 7 == 3:  # a known map with false obstacles, the goal among them
            known = rng.random(true.shape) < 0.2
            known[s] = False
            known[t] = True
        runs = [ast.navigate(true, s, t, planner, radius, known, conventions=conv,
                             max_steps=limit, options=dict(options), replan=replan,
                             compiled=compiled) for compiled in (False, True)]
        same_run(*runs)
        check_run(true, s, t, runs[1], conv)
        assert runs[1].plans is None and runs[1].sensed_at is None
        outcomes.add(runs[1].reason)
    assert outcomes == {"", "unreachable", "max_steps"}  # each ending exercised


@given(rows=st.integers(1, 14), cols=st.integers(1, 14),
       density=st.sampled_from([0.0, 0.15, 0.3, 0.5]), seed=st.integers(0, 2**32 - 1),
       radius=st.integers(0, 3), pick=st.integers(0, 100),
       replan=st.sampled_from(["path", "change"]))
def test_hypothesis_compiled_equals_python(rows, cols, density, seed, radius, pick, replan):
    rng = np.random.default_rng(seed)
    true = rng.random((rows, cols)) < density
    s = (int(rng.integers(rows)), int(rng.integers(cols)))
    t = (int(rng.integers(rows)), int(rng.integers(cols)))
    true[s] = true[t] = False
    planner, options = COMPILED[pick % len(COMPILED)]
    a, b = (ast.navigate(true, s, t, planner, radius, replan=replan, options=dict(options),
                         compiled=compiled) for compiled in (False, True))
    same_run(a, b)


def test_compiled_choice_and_its_errors():
    true = np.zeros((6, 6), bool)
    true[1:5, 3] = True
    auto = ast.navigate(true, (3, 0), (3, 5), "dstar_lite", 1)
    same_run(auto, ast.navigate(true, (3, 0), (3, 5), "dstar_lite", 1, compiled=True))
    assert nav.compiled_ok("dstar_lite", {}, False) and nav.compiled_ok("astar", {}, False)
    assert not nav.compiled_ok("jps", {}, False)  # a kernel of its own: the Python loop
    assert not nav.compiled_ok("astar", {}, True)  # record: the Python loop
    assert not nav.compiled_ok("astar", {"costs": 1}, False)
    for planner in ("dstar_lite", "astar"):  # radii and budgets beyond int64 and the map
        big = [ast.navigate(true, (3, 0), (3, 5), planner, 10**30, max_steps=10**30,
                            compiled=compiled) for compiled in (False, True)]
        same_run(*big)
        assert big[1].sensor_radius == 10**30 and big[1].replans == 0  # it saw everything
    jps = ast.navigate(true, (3, 0), (3, 5), "jps", 1)  # compiled=None: Python, no error
    assert jps.reached
    for kwargs, words in [(dict(planner="jps", compiled=True), "runs only in Python"),
                          (dict(record=True, compiled=True), "record=True"),
                          (dict(compiled="yes"), "None, True or False")]:
        args = dict(true_grid=true, start=(3, 0), goal=(3, 5), planner="astar")
        args.update(kwargs)
        with pytest.raises(ast.NavigationError, match=words):
            ast.navigate(**args)


def test_a_planner_after_a_compiled_run_reuses_its_arrays_correctly():
    """navigate hands its D* Lite's arrays to the thread's next planner of as many cells:
    that planner's costs still equal a fresh Dijkstra after updates."""
    rng = np.random.default_rng(8)
    for _ in range(6):
        true, s, t = random_case(rng, max_side=12)
        ast.navigate(true, s, t, "dstar_lite", 1, conventions="movingai")
        grid = rng.random(true.shape) < 0.25
        a, b = (tuple(int(v) for v in np.argwhere(~grid)[i]) for i in (0, -1))
        planner = ast.DStarLite(grid, a, b, "movingai")
        for _ in range(4):
            res = planner.plan()
            want = ref.shortest_cost(planner.grid, planner.start, b, ast.MOVINGAI)
            assert (res.cost == pytest.approx(want)) if res.found else want == math.inf
            cells = rng.integers(0, grid.shape, (3, 2))
            cells = cells[[tuple(c) != planner.start for c in cells.tolist()]]
            planner.update(cells, rng.random(len(cells)) < 0.5)
