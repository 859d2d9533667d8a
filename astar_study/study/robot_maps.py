"""Planning on a robot's own map (notebook 08): places in metres, inflation, clearance.

A ROS ``map_server`` map (:func:`~astar_study.maps.ros.read_ros_map`) is planned on as a
robot stack does: the robot's footprint is taken into account by inflating the obstacles
(a binary inflation by the robot's radius, or a Nav2-style inflation layer whose costs
keep paths away from walls), places are given in metres in the map's frame, and results
are reported in metres. Clearance is the distance from a path's cells to the nearest
obstacle of the map as read (before inflation), from cell centre to cell centre.

The tables here feed notebook 08 and :mod:`astar_study.viz.robot`.
"""

from __future__ import annotations

import time

import numpy as np

from ..errors import EndpointError
from ..lazy import pd
from ..maps.costmap import (
    clearance,
    combine_layers,
    costs_from_layer,
    inflate,
    inflation_layer,
    mask_layer,
)
from ..search import search

#: The algorithms notebook 08 compares: A*, the thesis's two variants, weighted A*, and
#: the two with kernels of their own.
ROBOT_ALGORITHMS = ("astar", "improved_astar", "modified_astar", "weighted_astar", "jps",
                    "theta_star")


def cell_of(rosmap, xy, name: str = "place") -> tuple[int, int]:
    """The (row, col) cell of a point ``(x, y)`` in metres, in the map's frame."""
    try:
        row, col = rosmap.world_to_cell(float(xy[0]), float(xy[1]))
    except (TypeError, IndexError):
        raise EndpointError(f"{name} must be an (x, y) pair in metres, got {xy!r}") from None
    return int(row), int(col)


def path_cells(path) -> np.ndarray:
    """Every cell a path passes through, in order: the path itself for grid paths (each
    step to a neighbour), and for any-angle paths (Theta*: turning points) the cells of
    each straight segment, sampled at a quarter of a cell."""
    path = np.asarray(path, dtype=np.int64).reshape(-1, 2)
    if len(path) < 2 or np.abs(np.diff(path, axis=0)).max() <= 1:
        return path
    pieces = [path[:1]]
    for a, b in zip(path[:-1], path[1:]):
        n = max(1, int(np.ceil(4 * np.abs(b - a).max())))
        t = np.linspace(0.0, 1.0, n + 1)[1:, None]
        pieces.append(np.rint(a + t * (b - a)).astype(np.int64))
    cells = np.concatenate(pieces)
    keep = np.ones(len(cells), bool)
    keep[1:] = (cells[1:] != cells[:-1]).any(axis=1)
    return cells[keep]


def path_clearance(distance, path) -> np.ndarray:
    """The clearance of every cell a path passes through (:func:`path_cells`), read from
    ``distance`` (metres to the nearest obstacle per cell, :func:`clearance`)."""
    cells = path_cells(path)
    return distance[cells[:, 0], cells[:, 1]]


def _row(res, distance, resolution, seconds) -> dict:
    """The metric columns of one search on a map of ``resolution`` metres per cell."""
    found = bool(res.found)
    clear = path_clearance(distance, res.path) if found else np.array([np.nan])
    return {
        "found": found,
        "length_m": res.length * resolution if found else np.nan,
        "cost": res.cost,
        "moves": res.moves,
        "expanded": res.expanded,
        "generated": res.generated,
        "reopened": res.reopened,
        "min_clearance_m": float(clear.min()),
        "mean_clearance_m": float(clear.mean()),
        "time_s": seconds,
    }


def _timed(grid, start, goal, algorithm, conventions, weight=1.5, costs=None, **options):
    """One search timed whole, after an untimed one (compiles the kernel on first use and
    warms the workspace); ``weight`` applies to weighted A* only (the thesis's variants
    keep their own w = 1)."""
    kwargs = dict(options) if costs is None else dict(options, costs=costs)
    if algorithm == "weighted_astar":
        kwargs["weight"] = weight
    search(grid, start, goal, algorithm, conventions, **kwargs)
    t0 = time.perf_counter()
    res = search(grid, start, goal, algorithm, conventions, **kwargs)
    return res, time.perf_counter() - t0


def plan_places(rosmap, places: dict, pairs, algorithms=ROBOT_ALGORITHMS, radius=0.0,
                conventions="movingai", weight=1.5) -> pd.DataFrame:
    """Plan between named places of a ROS map with each algorithm, on the map inflated by
    the robot's radius.

    Parameters
    ----------
    rosmap : RosMap
        From :func:`~astar_study.maps.ros.read_ros_map`.
    places : dict
        Name -> ``(x, y)`` in metres, in the map's frame.
    pairs : sequence of (str, str)
        (from, to) names of ``places``.
    algorithms : sequence of str
        :func:`~astar_study.search` algorithm names.
    radius : float
        The robot's radius in metres: every cell within it of an obstacle is blocked
        (:func:`~astar_study.maps.costmap.inflate`).
    conventions : str or Conventions
        Default ``"movingai"``: octile steps, no corner cutting (a robot does not squeeze
        between two diagonal obstacles), goal on expansion.
    weight : float
        w of weighted A* (the improved and modified A* keep the thesis's w = 1).

    Returns
    -------
    DataFrame
        One row per (pair, algorithm): ``from``, ``to``, ``algorithm``, ``radius_m``,
        ``found``, ``length_m`` (the path's geometric length), ``cost``, ``moves``,
        ``expanded``, ``generated``, ``min_clearance_m`` and ``mean_clearance_m`` (to
        the obstacles of the map as read), ``time_s`` (``search`` timed whole, once,
        after an untimed call).

    Raises
    ------
    EndpointError
        A place outside the map, or on a cell the inflated map blocks.
    """
    res_m = float(rosmap.resolution)
    grid = inflate(rosmap.grid, radius / res_m) if radius > 0 else rosmap.grid
    distance = clearance(rosmap.grid, res_m)
    rows = []
    for a, b in pairs:
        start, goal = cell_of(rosmap, places[a], a), cell_of(rosmap, places[b], b)
        for name, cell in ((a, start), (b, goal)):
            if grid[cell]:
                raise EndpointError(
                    f"place {name!r} {places[name]} (cell {cell}) is blocked on the map "
                    f"inflated by {radius} m: move it into free space or use a smaller "
                    "radius")
        for algorithm in algorithms:
            res, seconds = _timed(grid, start, goal, algorithm, conventions, weight)
            rows.append({"from": a, "to": b, "algorithm": algorithm, "radius_m": radius,
                         **_row(res, distance, res_m, seconds)})
    return pd.DataFrame(rows)


def clearance_tradeoff(rosmap, start_xy, goal_xy, inscribed_radius, inflation_radii,
                       cost_scaling_factors, algorithm="astar", conventions="movingai",
                       factor=2.0) -> pd.DataFrame:
    """Path length against clearance over Nav2 inflation layers.

    For each inflation radius and cost scaling factor, the map's inflation layer
    (:func:`~astar_study.maps.costmap.inflation_layer`, with ``inscribed_radius``) is
    turned into costs (:func:`~astar_study.maps.costmap.costs_from_layer` with
    ``factor``: cells within the inscribed radius are blocked) and searched; a higher
    cost near walls buys clearance with length.

    Returns
    -------
    DataFrame
        One row per (``inflation_radius_m``, ``cost_scaling_factor``), with the columns
        of :func:`plan_places` (``cost`` in metres times the cell costs).
    """
    res_m = float(rosmap.resolution)
    start, goal = cell_of(rosmap, start_xy, "start"), cell_of(rosmap, goal_xy, "goal")
    distance = clearance(rosmap.grid, res_m)
    rows = []
    for r_inf in inflation_radii:
        for k in cost_scaling_factors:
            layer = inflation_layer(rosmap.grid, res_m, inscribed_radius, r_inf, k)
            costs = costs_from_layer(layer, factor=factor)
            res, seconds = _timed(rosmap.grid, start, goal, algorithm, conventions,
                                  costs=costs)
            rows.append({"inflation_radius_m": r_inf, "cost_scaling_factor": k,
                         "algorithm": algorithm, **_row(res, distance, res_m, seconds)})
    return pd.DataFrame(rows)


def keepout_plans(rosmap, mask, start_xy, goal_xy, inscribed_radius, inflation_radius,
                  cost_scaling_factor, algorithm="astar", conventions="movingai",
                  factor=2.0):
    """One route planned on the inflated map without and with a keepout mask.

    The mask (a ROS occupancy map of the same size, :func:`read_ros_map`'s ``occupancy``
    of a Nav2 keepout filter mask) becomes a cost layer
    (:func:`~astar_study.maps.costmap.mask_layer`) combined with the inflation layer by
    the per-cell maximum, as Nav2 applies its costmap filters.

    Returns
    -------
    table : DataFrame
        Two rows, ``layers`` = ``"inflation"`` and ``"inflation + keepout"``, with the
        columns of :func:`plan_places`.
    paths : dict
        The same labels -> each search's path (k x 2 cells).
    """
    res_m = float(rosmap.resolution)
    start, goal = cell_of(rosmap, start_xy, "start"), cell_of(rosmap, goal_xy, "goal")
    distance = clearance(rosmap.grid, res_m)
    inflation = inflation_layer(rosmap.grid, res_m, inscribed_radius, inflation_radius,
                                cost_scaling_factor)
    layers = {"inflation": inflation,
              "inflation + keepout": combine_layers(inflation, mask_layer(mask.occupancy))}
    rows, paths = [], {}
    for label, layer in layers.items():
        costs = costs_from_layer(layer, factor=factor)
        res, seconds = _timed(rosmap.grid, start, goal, algorithm, conventions, costs=costs)
        rows.append({"layers": label, "algorithm": algorithm,
                     **_row(res, distance, res_m, seconds)})
        paths[label] = res.path
    return pd.DataFrame(rows), paths


def reopening(rosmap, start_xy, goal_xy, algorithms=("improved_astar", "weighted_astar"),
              radius=0.0, conventions="movingai", weight=1.5) -> pd.DataFrame:
    """One route with and without reopening closed cells, for algorithms whose priority
    is not consistent (the thesis's variants, weighted A*): a cell closed too early is
    re-expanded when a cheaper route to it appears (``reopen=True``, the thesis's
    pseudo-code and the default), or left closed (``reopen=False``: fewer expansions,
    a path that may be longer). A*'s row is the reference.

    Returns
    -------
    DataFrame
        One row per (algorithm, ``reopen``), with the columns of :func:`plan_places`.
    """
    res_m = float(rosmap.resolution)
    grid = inflate(rosmap.grid, radius / res_m) if radius > 0 else rosmap.grid
    start, goal = cell_of(rosmap, start_xy, "start"), cell_of(rosmap, goal_xy, "goal")
    distance = clearance(rosmap.grid, res_m)
    rows = []
    for algorithm, reopen in [("astar", True)] + [(a, r) for a in algorithms
                                                   for r in (True, False)]:
        res, seconds = _timed(grid, start, goal, algorithm, conventions, weight,
                              reopen=reopen)
        rows.append({"algorithm": algorithm, "reopen": reopen,
                     **_row(res, distance, res_m, seconds)})
    return pd.DataFrame(rows)


def versus_astar(table: pd.DataFrame, keys=("from", "to")) -> pd.DataFrame:
    """Each algorithm's expansions and path length relative to A*'s on the same route:
    ``expanded_vs_astar`` (ratio) and ``length_vs_astar_pct`` (per cent longer)."""
    ref = (table[table.algorithm == "astar"][[*keys, "expanded", "length_m"]]
           .rename(columns={"expanded": "expanded_astar", "length_m": "length_m_astar"}))
    out = table.merge(ref, on=list(keys), how="left")
    out["expanded_vs_astar"] = out.expanded / out.expanded_astar
    out["length_vs_astar_pct"] = 100 * (out.length_m / out.length_m_astar - 1)
    return out.drop(columns=["expanded_astar", "length_m_astar"])
