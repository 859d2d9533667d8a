"""Planning on ROS maps in metres (astar_study.study.robot_maps): places, clearance,
paths through cells, and the tables of notebook 08."""

from __future__ import annotations

import numpy as np
import pytest

import astar_study as ast
from astar_study.study import robot_maps as rm

RES = 0.1  # metres per cell of the synthetic maps


@pytest.fixture()
def room(tmp_path):
    """A 30 x 50-cell room (3 m x 5 m) with a wall across its middle and a 6-cell door at
    the bottom; origin (-1, 2) m."""
    occ = np.zeros((30, 50), np.int8)
    occ[0, :] = occ[-1, :] = occ[:, 0] = occ[:, -1] = 100
    occ[:22, 25] = 100
    path = ast.write_ros_map(occ, tmp_path / "room.yaml", resolution=RES,
                             origin=(-1.0, 2.0, 0.0))
    return ast.read_ros_map(path)


def brute_clearance(grid, resolution):
    obstacles = np.argwhere(grid)
    rows, cols = np.indices(grid.shape)
    d = np.full(grid.shape, np.inf)
    for r, c in obstacles:
        d = np.minimum(d, np.hypot(rows - r, cols - c))
    return d * resolution


def test_path_cells_keeps_grid_paths_and_fills_any_angle_segments():
    grid_path = np.array([[0, 0], [1, 1], [1, 2], [2, 3]])
    assert np.array_equal(rm.path_cells(grid_path), grid_path)
    corners = np.array([[0, 0], [3, 9], [10, 9]])
    cells = rm.path_cells(corners)
    assert np.array_equal(cells[0], corners[0]) and np.array_equal(cells[-1], corners[-1])
    assert [3, 9] in cells.tolist()
    steps = np.abs(np.diff(cells, axis=0))
    assert steps.max() <= 1 and (steps.sum(axis=1) > 0).all()  # neighbours, no repeats


def test_path_clearance_reads_the_distance_to_the_nearest_obstacle(room):
    distance = ast.clearance(room.grid, room.resolution)
    assert np.allclose(distance, brute_clearance(room.grid, room.resolution))
    path = np.array([[5, 5], [6, 6], [7, 7]])
    assert np.allclose(rm.path_clearance(distance, path), distance[[5, 6, 7], [5, 6, 7]])


def test_plan_places_reports_metres_and_agrees_with_search(room):
    places = {"west": (-0.5, 3.0), "east": (3.5, 3.0)}
    table = rm.plan_places(room, places, [("west", "east")], ["astar", "theta_star"],
                           radius=0.15)
    assert list(table.algorithm) == ["astar", "theta_star"] and table.found.all()
    grid = ast.inflate(room.grid, 0.15 / RES)
    start, goal = room.world_to_cell(-0.5, 3.0), room.world_to_cell(3.5, 3.0)
    ref = ast.search(grid, start, goal, "astar", "movingai")
    a = table.iloc[0]
    assert a.expanded == ref.expanded and a.moves == ref.moves
    assert a.length_m == pytest.approx(ref.length * RES)
    # through the door: the route is longer than the straight line, shorter any-angle
    assert a.length_m > 4.0 and table.iloc[1].length_m < a.length_m
    # the inflated map keeps the path off the walls by at least the radius
    assert (table.min_clearance_m >= 0.15 - 1e-9).all()


def test_plan_places_refuses_a_place_the_inflation_blocks(room):
    places = {"by the wall": (1.45, 3.0), "east": (3.5, 3.0)}  # 0.1 m from the wall
    with pytest.raises(ast.EndpointError, match="'by the wall'.*inflated by 0.3 m"):
        rm.plan_places(room, places, [("by the wall", "east")], ["astar"], radius=0.3)


def test_plan_places_refuses_a_place_outside_the_map(room):
    with pytest.raises(ast.OutsideMapError):
        rm.plan_places(room, {"a": (-0.5, 3.0), "far": (40.0, 3.0)}, [("a", "far")],
                       ["astar"])


def test_versus_astar_is_relative_to_the_same_route(room):
    places = {"west": (-0.5, 3.0), "east": (3.5, 3.0), "north": (0.5, 4.5)}
    table = rm.plan_places(room, places, [("west", "east"), ("north", "east")],
                           ["astar", "weighted_astar"])
    rel = rm.versus_astar(table)
    astar = rel[rel.algorithm == "astar"]
    assert (astar.expanded_vs_astar == 1).all() and (astar.length_vs_astar_pct == 0).all()
    w = rel[rel.algorithm == "weighted_astar"].reset_index(drop=True)
    ref = table[table.algorithm == "astar"].reset_index(drop=True)
    assert np.allclose(w.expanded_vs_astar, w.expanded / ref.expanded)
    assert (w.length_vs_astar_pct >= -1e-9).all()  # A* is optimal on the same map


def test_clearance_tradeoff_plans_on_the_inflation_layers_costs(room):
    table = rm.clearance_tradeoff(room, (-0.5, 3.0), (3.5, 3.0), 0.15, [0.3, 0.6], [1.0, 5.0])
    assert len(table) == 4 and table.found.all()
    start, goal = room.world_to_cell(-0.5, 3.0), room.world_to_cell(3.5, 3.0)
    for row in table.itertuples():
        layer = ast.inflation_layer(room.grid, RES, 0.15, row.inflation_radius_m,
                                    row.cost_scaling_factor)
        ref = ast.search(room.grid, start, goal, "astar", "movingai",
                         costs=ast.costs_from_layer(layer))
        assert row.cost == pytest.approx(ref.cost) and row.expanded == ref.expanded
        assert row.cost >= row.length_m / RES - 1e-9  # every cell costs at least 1
    # cells within the inscribed radius are blocked: the path keeps beyond it
    assert (table.min_clearance_m > 0.15).all()


def test_keepout_plans_go_around_the_zone(room, tmp_path):
    mask = np.zeros(room.shape, np.int8)
    mask[5:28, 30:34] = 100  # a zone east of the wall, open only at the top
    path = ast.write_ros_map(mask, tmp_path / "keepout.yaml", resolution=RES,
                             origin=room.origin)
    table, paths = rm.keepout_plans(room, ast.read_ros_map(path), (-0.5, 3.0), (3.5, 3.0),
                                    0.1, 0.3, 5.0)
    assert list(table.layers) == ["inflation", "inflation + keepout"] and table.found.all()
    assert table.length_m.iloc[1] > table.length_m.iloc[0]
    cells = rm.path_cells(paths["inflation + keepout"])
    assert not mask[cells[:, 0], cells[:, 1]].any()
    cells = rm.path_cells(paths["inflation"])
    assert mask[cells[:, 0], cells[:, 1]].any()  # the zone was on the direct route


def test_reopening_rows_and_counts(room):
    table = rm.reopening(room, (-0.5, 3.0), (3.5, 3.0))
    assert list(zip(table.algorithm, table.reopen)) == [
        ("astar", True), ("improved_astar", True), ("improved_astar", False),
        ("weighted_astar", True), ("weighted_astar", False)]
    assert (table[~table.reopen].reopened == 0).all() and table.reopened.iloc[0] == 0
    optimum = table.length_m.iloc[0]
    assert (table.length_m >= optimum - 1e-9).all()


def test_robot_figures_are_in_metres_in_the_style_and_in_words(room):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from astar_study.viz import robot as robot_viz
    from figure_checks import check_figure

    start, goal = room.world_to_cell(-0.5, 3.0), room.world_to_cell(3.5, 3.0)
    paths = {a: ast.search(room.grid, start, goal, a, "movingai").path
             for a in ("astar", "theta_star")}
    ax = check_figure(lambda: robot_viz.plot_ros_map(
        room, paths, {"west": (-0.5, 3.0)}, title="room")).axes[0]
    assert ax.get_xlabel() == "x (m)" and ax.get_ylabel() == "y (m)"
    assert ax.get_xlim() == pytest.approx((-1.0, 4.0))  # the map's extent in metres
    line = ax.get_lines()[0]  # A*'s path through cell centres, in metres
    x, y = room.cell_to_world(paths["astar"][:, 0], paths["astar"][:, 1])
    assert np.allclose(line.get_xdata(), x) and np.allclose(line.get_ydata(), y)
    table = rm.clearance_tradeoff(room, (-0.5, 3.0), (3.5, 3.0), 0.15, [0.3, 0.6], [1.0])
    fig = check_figure(lambda: robot_viz.plot_tradeoff(table)[0].figure)
    assert fig.axes[1].get_ylabel() == "path length (m)"
    plt.close("all")
