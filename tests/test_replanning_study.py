"""The tables of notebook 09 (astar_study/study/replanning.py), checked against direct
calls and the plain-Python references."""

from __future__ import annotations

import math

import numpy as np
import pytest

import astar_study as ast
import reference as ref
from astar_study.study import replanning as rp
from visibility import visible

FROM_SCRATCH = ("astar", "improved_astar", "modified_astar")


@pytest.fixture(scope="module")
def runs():
    cases = rp.random_cases([12, 20], [0.1, 0.3], [0, 1])
    return cases, rp.run_navigation(cases, FROM_SCRATCH, radii=(1, 3))


def test_run_navigation_rows_match_navigate(runs):
    cases, table = runs
    assert len(table) == len(cases) * 2 * len(FROM_SCRATCH)
    assert table.reached.all()  # random_cases are solvable, and navigate is complete
    for case in cases[::3]:
        best = ref.shortest_cost(case.grid, case.start, case.goal, ast.MOVINGAI)
        rows = table[table.case == case.label]
        assert np.allclose(rows.optimal_cost, best)
        assert (rows.cost >= best - 1e-9).all()
        for _, row in rows.iterrows():
            res = ast.navigate(case.grid, case.start, case.goal, row.planner, row.radius)
            assert math.isclose(res.cost, row.cost) and res.expanded == row.expanded
            assert res.replans == row.replans
            assert row.first_plan_expanded + row.replan_expanded == row.expanded


def test_versus_and_summary(runs):
    _, table = runs
    v = rp.versus(table, "astar")
    own = v[v.planner == "astar"]
    assert (own.expanded_vs_ref == 1).all() and (own.cost_vs_ref_pct == 0).all()
    s = rp.summarize_navigation(table)
    assert len(s) == 2 * 2 * 2 * len(FROM_SCRATCH)  # maps x densities x radii x planners
    assert s.runs.sum() == len(table)
    with pytest.raises(ast.AstarStudyError, match="reference"):
        rp.versus(table, "jps")


def test_movingai_cases_and_bad_planners():
    cases = rp.movingai_cases(ast.data_path("movingai"), ["arena"], 5)
    assert len(cases) == 5
    for c in cases:
        assert not c.grid[c.start] and not c.grid[c.goal]
    scen = ast.read_scen(ast.data_path("movingai/arena.map.scen"))
    top = int(scen.bucket.max())
    longer = rp.movingai_cases(ast.data_path("movingai"), ["arena"], 1000, upper=0.5)
    assert len(longer) == int((scen.bucket >= (top + 1) / 2).sum()) < len(scen)
    with pytest.raises(ast.AstarStudyError, match="upper"):
        rp.movingai_cases(ast.data_path("movingai"), ["arena"], 5, upper=0)
    with pytest.raises(ast.AstarStudyError, match="planners"):
        rp.run_navigation(cases, ["theta_star"])
    if not rp.dstar_available():
        with pytest.raises(ast.AstarStudyError, match="dstar_lite"):
            rp.run_navigation(cases, ["dstar_lite"])


def test_smoothing_comparison():
    table = rp.smoothing_comparison(ast.data_path("movingai"), ["arena", "8room_000"],
                                    limit=3, repeats=1)
    assert len(table) == 2 * 3 * len(rp.SMOOTHING_METHODS)
    grids = {m: ast.read_map(ast.data_path(f"movingai/{m}.map")) for m in ("arena", "8room_000")}
    for _, rows in table.groupby(["map", "scenario"]):
        by = rows.set_index("method")
        # A* is optimal: its grid path has the scenario's octile length
        assert math.isclose(by.loc["astar", "length"], by.loc["astar", "optimal_length"],
                            rel_tol=1e-5)
        assert by.loc["astar+smooth", "length"] <= by.loc["astar", "length"] + 1e-9
        assert by.loc["astar+smooth", "expanded"] == by.loc["astar", "expanded"]
        assert by.loc["astar+smooth", "smooth_time_s"] > 0
    # the smoothed paths themselves: visible segments under the Moving AI corner rule
    scen = ast.read_scen(ast.data_path("movingai/8room_000.map.scen"), grids["8room_000"])
    r = scen.iloc[len(scen) // 2]
    s, t = (int(r.start_row), int(r.start_col)), (int(r.goal_row), int(r.goal_col))
    way = ast.smooth(grids["8room_000"],
                     ast.search(grids["8room_000"], s, t, "astar", "movingai").path)
    for a, b in zip(way[:-1].tolist(), way[1:].tolist()):
        assert visible(grids["8room_000"], tuple(a), tuple(b), "never")
    summary = rp.smoothing_summary(table)
    assert (summary.xs("astar", level="method").time_vs_astar == 1).all()


def test_animation_and_radius_figure(tmp_path):
    import matplotlib.pyplot as plt

    from astar_study.viz import replanning as rv

    m = ast.random_grid((24, 24), 0.25, 4, solvable=True, conventions="movingai")
    res = ast.navigate(m.grid, m.start, m.goal, "astar", 2, record=True)
    # known_at after the last move: the true map wherever the robot ever sensed
    known = rv.known_at(res, m.grid, res.moves)
    assert (known == (m.grid & (res.sensed_at >= 0))).all()
    assert not rv.known_at(res, m.grid, -1).any()
    anim = rv.animate_navigation(m.grid, res, max_frames=10)
    assert anim.n_frames == min(10, res.moves + 1)
    out = ast.save_animation(anim, tmp_path / "run.gif", fps=5)
    assert out.read_bytes()[:6] in (b"GIF89a", b"GIF87a") and out.stat().st_size < 2e6
    with pytest.raises(ast.AstarStudyError, match=".gif"):
        ast.save_animation(anim, tmp_path / "run.png")
    with pytest.raises(ast.AstarStudyError, match="record=True"):
        rv.animate_navigation(m.grid, ast.navigate(m.grid, m.start, m.goal, "astar"))
    cases = rp.random_cases([12], [0.1, 0.2], [0])
    summary = rp.summarize_navigation(rp.run_navigation(cases, FROM_SCRATCH, radii=(1, 2)))
    fig = rv.plot_radius(summary)
    axes = [ax for ax in fig.axes if ax.get_visible()]
    assert len(axes) == 2 and all(len(ax.lines) == len(FROM_SCRATCH) for ax in axes)
    plt.close(fig)
