"""Costmaps as a robot's navigation stack builds them: inflation, clearance, keepout masks,
and the per-cell entry costs that ``search(..., costs=...)`` takes.

The cost values and their meaning are those of ROS 2 Navigation (Nav2, ``nav2_costmap_2d``):
a layer is a uint8 array with 0 (:data:`FREE_SPACE`) .. 252 (:data:`MAX_NON_OBSTACLE`) for
passable cells of rising cost, 253 (:data:`INSCRIBED_INFLATED_OBSTACLE`: the robot's centre
there puts its body in collision), 254 (:data:`LETHAL_OBSTACLE`) and 255
(:data:`NO_INFORMATION`: unknown).

The pipeline from a map to a search::

    layer = inflation_layer(grid, resolution, inscribed_radius, inflation_radius, k)
    layer = combine_layers(layer, mask_layer(keepout_occupancy))   # optional
    costs = costs_from_layer(layer)                                # inf = blocked
    search(grid, start, goal, costs=costs)

Distances are between cell centres (a cell is the square of side ``resolution`` around its
centre), computed exactly by :func:`scipy.ndimage.distance_transform_edt`; Nav2 also uses an
exact Euclidean transform (Felzenszwalb-Huttenlocher) in its current inflation layer.

References
----------
Nav2 source, ``ros-navigation/navigation2``: ``nav2_costmap_2d/include/nav2_costmap_2d/
cost_values.hpp`` (the values), ``.../inflation_layer.hpp`` (``InflationLayer::computeCost``),
``nav2_costmap_2d/plugins/inflation_layer.cpp``, ``nav2_costmap_2d/src/costmap_2d.cpp``
(``Costmap2D`` from an ``OccupancyGrid``), ``nav2_costmap_2d/src/costmap_layer.cpp``
(``updateWithMax``), ``nav2_costmap_2d/plugins/costmap_filters/keepout_filter.cpp``,
``nav2_smac_planner/src/node_2d.cpp`` (``Node2D::getTraversalCost``) and
``nav2_smac_planner/src/collision_checker.cpp``. Documentation: docs.nav2.org, "Inflation
Layer Parameters", "Keepout Filter Parameters" and "Smac 2D Planner".
"""

from __future__ import annotations

import math
import numbers

import numpy as np
from scipy import ndimage

from ..errors import CostmapError
from ..search import as_grid

#: Nav2's cost of a cell known to be free.
FREE_SPACE = 0
#: The highest cost of a passable cell; the inflation decay starts from it.
MAX_NON_OBSTACLE = 252
#: A cell within the robot's inscribed radius of an obstacle: the robot's centre there
#: puts its body in collision whatever its heading.
INSCRIBED_INFLATED_OBSTACLE = 253
#: An obstacle cell.
LETHAL_OBSTACLE = 254
#: A cell of which nothing is known.
NO_INFORMATION = 255

#: Distances and radii compare equal within this many cells. The same radius given in
#: metres is often not a float multiple of the resolution (0.15 / 0.05 = 2.9999999999999996
#: and 3 * 0.05 = 0.15000000000000002), so an exact test would put a cell exactly at the
#: radius inside or outside it depending on the resolution's binary expansion. Distances
#: between cell centres are square roots of integers, and two distinct ones on a map of up to
#: 10**7 cells a side differ by more than 3e-8 cells, so this tolerance merges none of them.
RADIUS_TOLERANCE = 1e-9

#: The Smac 2D planner's default ``cost_travel_multiplier`` (docs.nav2.org, "Smac 2D
#: Planner"): the default ``factor`` of :func:`costs_from_layer`.
SMAC_COST_TRAVEL_MULTIPLIER = 2.0

_UNKNOWN_POLICIES = ("obstacle", "free")


# --- argument checks ----------------------------------------------------------------------

def _real(value, name: str, func: str) -> float:
    """A finite real number (a bool is refused: it is never a radius or a factor)."""
    if isinstance(value, bool | np.bool_) or not isinstance(value, numbers.Real):
        raise CostmapError(
            f"{func}: {name} must be a real number, got {type(value).__name__} {value!r}"
        )
    out = float(value)
    if not math.isfinite(out):
        raise CostmapError(f"{func}: {name} must be finite, got {out}")
    return out


def _non_negative(value, name: str, func: str, unit: str) -> float:
    out = _real(value, name, func)
    if out < 0:
        raise CostmapError(f"{func}: {name} must be >= 0 {unit}, got {out}")
    return out


def _positive(value, name: str, func: str, unit: str) -> float:
    out = _real(value, name, func)
    if out <= 0:
        raise CostmapError(f"{func}: {name} must be > 0 {unit}, got {out}")
    return out


def _integer_array(values, name: str, func: str, what: str) -> np.ndarray:
    """A non-empty 2-D array of an integer dtype (bools and floats refused)."""
    try:
        arr = np.asarray(values)
    except Exception as exc:  # ragged nested lists and the like
        raise CostmapError(f"{func}: {name} is not convertible to an array: {exc}") from None
    if arr.ndim != 2:
        hint = (f"; pass the layers as separate arguments, {func}(*layers)"
                if func == "combine_layers" and arr.ndim == 3 else "")
        raise CostmapError(
            f"{func}: {name} must be 2-D (rows, cols), got {arr.ndim}-D shape {arr.shape}{hint}"
        )
    if arr.size == 0:
        raise CostmapError(f"{func}: {name} is empty (shape {arr.shape})")
    if arr.dtype.kind not in "iu":
        raise CostmapError(f"{func}: {name} has dtype {arr.dtype}; pass {what}")
    return arr


def _as_layer(layer, name: str, func: str) -> np.ndarray:
    """A costmap layer: a 2-D integer array of values in 0..255, returned as uint8."""
    arr = _integer_array(layer, name, func, "uint8 Nav2 costs in 0..255 (see inflation_layer)")
    if arr.dtype != np.uint8:
        lo, hi = int(arr.min()), int(arr.max())
        if lo < 0 or hi > NO_INFORMATION:
            raise CostmapError(
                f"{func}: {name} holds values from {lo} to {hi}; costmap costs lie in 0..255"
            )
    return np.ascontiguousarray(arr, dtype=np.uint8)


def _cost_value(value, name: str, func: str, lo: int, hi: int) -> int:
    """An integer cost value in lo..hi."""
    if isinstance(value, bool | np.bool_) or not isinstance(value, numbers.Integral):
        raise CostmapError(
            f"{func}: {name} must be an integer cost in {lo}..{hi}, got "
            f"{type(value).__name__} {value!r}"
        )
    if not lo <= int(value) <= hi:
        raise CostmapError(f"{func}: {name} must lie in {lo}..{hi}, got {int(value)}")
    return int(value)


# --- distances -------------------------------------------------------------------------------

def _distance_cells(obstacles: np.ndarray) -> np.ndarray:
    """Distance in cells from each cell's centre to the nearest obstacle cell's centre (0 on
    obstacles). The caller checks that there is at least one obstacle: with none, scipy
    measures to a background that is not there."""
    return ndimage.distance_transform_edt(~obstacles)


def clearance(grid, resolution=1.0) -> np.ndarray:
    """Distance from each cell's centre to the nearest obstacle cell's centre.

    Parameters
    ----------
    grid : array_like of bool, shape (rows, cols)
        Obstacle grid (nonzero / True = obstacle), e.g. ``RosMap.grid``.
    resolution : float, optional
        Side of a cell in metres (``RosMap.resolution``); 1 gives the distance in cells.

    Returns
    -------
    ndarray of float64, shape (rows, cols)
        The distance, 0 on obstacles, ``inf`` everywhere on a map without obstacles. The
        clearance of a path is its minimum over the path's cells.

    Raises
    ------
    GridError
        If ``grid`` is not a 2-D obstacle grid.
    CostmapError
        If ``resolution`` is not a finite number > 0.

    Examples
    --------
    >>> grid = np.zeros((1, 4), bool); grid[0, 0] = True
    >>> clearance(grid, 0.5).tolist()
    [[0.0, 0.5, 1.0, 1.5]]
    """
    obstacles = as_grid(grid)
    res = _positive(resolution, "resolution", "clearance", "metres per cell")
    if not obstacles.any():
        return np.full(obstacles.shape, np.inf)
    return _distance_cells(obstacles) * res


def inflate(grid, radius_cells) -> np.ndarray:
    """Binary inflation: every cell whose centre lies within ``radius_cells`` of an obstacle
    cell's centre becomes an obstacle.

    This is the configuration space of a disc-shaped robot of that radius (in cells), placed
    by its centre: a binary dilation of the obstacles by the disc of cells whose centres lie
    within the radius. A cell exactly at the radius is inside it (within
    :data:`RADIUS_TOLERANCE` cells).

    Parameters
    ----------
    grid : array_like of bool, shape (rows, cols)
        Obstacle grid (nonzero / True = obstacle).
    radius_cells : float
        Radius in cells, >= 0; fractional radii count (1.5 takes in the diagonal neighbours,
        sqrt(2) = 1.414 cells away). For a radius in metres pass ``metres / resolution``.
        Radius 0 returns a copy of the grid.

    Returns
    -------
    ndarray of bool, shape (rows, cols)
        The inflated grid, a new array.

    Raises
    ------
    GridError
        If ``grid`` is not a 2-D obstacle grid.
    CostmapError
        If ``radius_cells`` is negative, not finite or not a number.

    Examples
    --------
    >>> grid = np.zeros((3, 3), bool); grid[1, 1] = True
    >>> inflate(grid, 1).astype(int).tolist()
    [[0, 1, 0], [1, 1, 1], [0, 1, 0]]
    """
    obstacles = as_grid(grid)
    radius = _non_negative(radius_cells, "radius_cells", "inflate", "cells")
    if radius == 0 or not obstacles.any():
        return obstacles.copy()
    return _distance_cells(obstacles) <= radius + RADIUS_TOLERANCE


def inflation_layer(grid, resolution, inscribed_radius, inflation_radius,
                    cost_scaling_factor) -> np.ndarray:
    """Nav2's inflation layer: costs that fall off exponentially with the distance to the
    nearest obstacle.

    With ``d`` the distance in metres from a cell's centre to the nearest obstacle cell's
    centre, ``r_in`` the inscribed radius, ``r`` the inflation radius and ``k`` the cost
    scaling factor, a cell costs

    - 254 (:data:`LETHAL_OBSTACLE`) on an obstacle (d = 0);
    - 253 (:data:`INSCRIBED_INFLATED_OBSTACLE`) for 0 < d <= r_in;
    - ``int(252 * exp(-k * (d - r_in)))`` for r_in < d <= r, truncated towards zero (252 is
      :data:`MAX_NON_OBSTACLE`, one below the inscribed cost);
    - 0 (:data:`FREE_SPACE`) for d > r.

    The formula is Nav2's ``InflationLayer::computeCost`` (``inflation_layer.hpp``): it
    tests ``d <= r_in`` inclusively, so a cell exactly at the inscribed radius costs 253,
    and it converts ``(INSCRIBED_INFLATED_OBSTACLE - 1) * factor`` to ``unsigned char`` by
    a C cast, which truncates; a cell just outside ``r_in`` therefore costs 251 unless
    ``k = 0`` (then every cell of the band costs 252). Thresholds compare within
    :data:`RADIUS_TOLERANCE` cells, so a radius that is a whole number of cells takes in
    the cells at that distance whatever the resolution's binary rounding.

    Two details of Nav2's implementation are not copied, both artefacts of its lookup
    tables rather than of the documented model: it stops inflating at
    ``ceil(inflation_radius / resolution)`` cells rather than at the radius (up to one cell
    further when the radius is not a whole number of cells), and it looks the cost up by
    the distance rounded to 1/100 of a cell. Here ``d`` is exact and the band ends at the
    radius, as the Nav2 documentation describes ``inflation_radius``.

    Parameters
    ----------
    grid : array_like of bool, shape (rows, cols)
        Obstacle grid (nonzero / True = obstacle), e.g. ``RosMap.grid``: its obstacle cells
        are the lethal cells that Nav2 inflates around.
    resolution : float
        Side of a cell in metres (> 0), e.g. ``RosMap.resolution``.
    inscribed_radius : float
        Radius in metres (>= 0) of the largest circle inside the robot's footprint.
    inflation_radius : float
        Radius in metres (>= ``inscribed_radius``) up to which costs are raised; Nav2's
        default is 0.55.
    cost_scaling_factor : float
        Decay rate ``k`` in 1/metre (>= 0); Nav2's default is 10. Larger values let the
        cost fall faster, so paths pass closer to obstacles.

    Returns
    -------
    ndarray of uint8, shape (rows, cols)
        The layer.

    Raises
    ------
    GridError
        If ``grid`` is not a 2-D obstacle grid.
    CostmapError
        If an argument is not a finite number, ``resolution <= 0``, a radius or the factor
        is negative, or ``inflation_radius < inscribed_radius``.

    References
    ----------
    Nav2 ``nav2_costmap_2d``: ``InflationLayer::computeCost`` in ``inflation_layer.hpp``,
    ``InflationLayer::updateCosts`` in ``plugins/inflation_layer.cpp``; docs.nav2.org,
    "Inflation Layer Parameters".

    Examples
    --------
    >>> grid = np.zeros((1, 6), bool); grid[0, 0] = True
    >>> inflation_layer(grid, 0.1, 0.1, 0.4, 10.0).tolist()
    [[254, 253, 92, 34, 12, 0]]
    """
    func = "inflation_layer"
    obstacles = as_grid(grid)
    res = _positive(resolution, "resolution", func, "metres per cell")
    r_in = _non_negative(inscribed_radius, "inscribed_radius", func, "metres")
    r_out = _non_negative(inflation_radius, "inflation_radius", func, "metres")
    k = _non_negative(cost_scaling_factor, "cost_scaling_factor", func, "per metre")
    if r_out < r_in:
        raise CostmapError(
            f"{func}: inflation_radius ({r_out} m) is smaller than inscribed_radius "
            f"({r_in} m); make it at least the inscribed radius"
        )
    layer = np.zeros(obstacles.shape, dtype=np.uint8)
    if not obstacles.any():
        return layer
    d = _distance_cells(obstacles) * res
    tie = RADIUS_TOLERANCE * res
    inscribed = d <= r_in + tie
    band = (d <= r_out + tie) & ~inscribed
    with np.errstate(over="ignore"):  # a huge k: exp(-inf) = 0, the cost Nav2 gives
        decay = np.exp(-k * (d[band] - r_in))
    layer[band] = np.trunc(MAX_NON_OBSTACLE * decay).astype(np.uint8)
    layer[inscribed] = INSCRIBED_INFLATED_OBSTACLE
    layer[obstacles] = LETHAL_OBSTACLE
    return layer


def mask_layer(occupancy) -> np.ndarray:
    """A ROS occupancy mask (e.g. a Nav2 keepout mask) as a costmap layer.

    Nav2's costmap filters read their mask as an ``OccupancyGrid`` and convert it with the
    ``Costmap2D`` constructor: -1 (unknown) becomes 255 (:data:`NO_INFORMATION`), and a
    value v in 0..100 becomes ``round(v * 254 / 100)``, rounding halves up (``std::round``),
    so 0 is free, 100 lethal (254) and the values between are scaled (50 -> 127, 25 -> 64).
    The keepout filter then merges the mask into the costmap as :func:`combine_layers` does,
    its unknown cells leaving the costmap as it is.

    Parameters
    ----------
    occupancy : array_like of int, shape (rows, cols)
        Occupancy in ROS values: 0..100, -1 unknown (``RosMap.occupancy``, int8), in any
        integer dtype.

    Returns
    -------
    ndarray of uint8, shape (rows, cols)

    Raises
    ------
    CostmapError
        If ``occupancy`` is not a 2-D integer array or holds a value outside -1..100.

    References
    ----------
    Nav2 ``nav2_costmap_2d``: ``Costmap2D::Costmap2D(const nav_msgs::msg::OccupancyGrid &)``
    in ``src/costmap_2d.cpp``; ``KeepoutFilter::process`` in
    ``plugins/costmap_filters/keepout_filter.cpp``.

    Examples
    --------
    >>> mask_layer(np.array([[0, 25, 50, 99, 100, -1]], np.int8)).tolist()
    [[0, 64, 127, 251, 254, 255]]
    """
    occ = _integer_array(occupancy, "occupancy", "mask_layer",
                         "ROS occupancy values (int8: 0..100, -1 unknown)")
    values = occ.astype(np.int32)
    bad = (values < -1) | (values > 100)
    if bad.any():
        r, c = map(int, np.argwhere(bad)[0])
        raise CostmapError(
            f"mask_layer: occupancy[{r}, {c}] = {int(values[r, c])} is not a ROS occupancy "
            "value (0..100, -1 unknown)"
        )
    # round(v * 254 / 100) with halves up, in integers: exact (v * 254 / 100 is x.5 for v
    # = 25 and 75, where numpy's round-half-even would give 63 and 190 instead of 64, 191).
    scaled = (np.maximum(values, 0) * (LETHAL_OBSTACLE - FREE_SPACE) + 50) // 100
    return np.where(values == -1, NO_INFORMATION, scaled).astype(np.uint8)


def combine_layers(*layers) -> np.ndarray:
    """Merge costmap layers cell by cell as Nav2 does: the maximum known cost.

    A layer's 255 (:data:`NO_INFORMATION`) says nothing about the cell and is skipped; the
    result is the maximum of the other layers' values there, and 255 only where every layer
    says 255. This is Nav2's ``CostmapLayer::updateWithMax`` (how the static and obstacle
    layers combine) and the rule by which the keepout filter applies its mask. Nav2 applies
    filters after the inflation layer, so a keepout zone merged here is not inflated; to
    keep the robot's body out of it as well, inflate an obstacle grid that includes it.

    Parameters
    ----------
    *layers : array_like of uint8, shape (rows, cols)
        One or more layers of the same shape (costs 0..255, any integer dtype).

    Returns
    -------
    ndarray of uint8, shape (rows, cols)

    Raises
    ------
    CostmapError
        If no layer is given, one is not a 2-D array of costs in 0..255, or the shapes
        differ.

    References
    ----------
    Nav2 ``nav2_costmap_2d``: ``CostmapLayer::updateWithMax`` in ``src/costmap_layer.cpp``;
    ``KeepoutFilter::process`` in ``plugins/costmap_filters/keepout_filter.cpp``.

    Examples
    --------
    >>> combine_layers(np.array([[0, 200, 255, 255]]), np.array([[100, 50, 7, 255]])).tolist()
    [[100, 200, 7, 255]]
    """
    if not layers:
        raise CostmapError("combine_layers: give at least one layer")
    arrays = [_as_layer(layer, f"layers[{i}]", "combine_layers")
              for i, layer in enumerate(layers)]
    shape = arrays[0].shape
    for i, arr in enumerate(arrays[1:], start=1):
        if arr.shape != shape:
            raise CostmapError(
                f"combine_layers: layers[{i}] has shape {arr.shape}, layers[0] has {shape}; "
                "layers must cover the same cells"
            )
    out = np.full(shape, -1, dtype=np.int16)  # -1: no layer knows the cell yet
    for arr in arrays:
        known = arr != NO_INFORMATION
        np.maximum(out, arr.astype(np.int16), out=out, where=known)
    out[out < 0] = NO_INFORMATION
    return out.astype(np.uint8)


def _unknown_value(unknown) -> int | None:
    """The layer value unknown cells are charged at, or None for blocked."""
    if isinstance(unknown, str):
        if unknown not in _UNKNOWN_POLICIES:
            raise CostmapError(
                f"costs_from_layer: unknown={unknown!r} is not a policy; use 'obstacle', "
                "'free' or a cost value in 0..255"
            )
        return None if unknown == "obstacle" else FREE_SPACE
    return _cost_value(unknown, "unknown", "costs_from_layer", FREE_SPACE, NO_INFORMATION)


def costs_from_layer(layer, lethal=INSCRIBED_INFLATED_OBSTACLE, neutral=1.0,
                     factor=SMAC_COST_TRAVEL_MULTIPLIER, unknown="obstacle") -> np.ndarray:
    """Per-cell entry costs for ``search(..., costs=...)`` from a costmap layer.

    A cell of layer value c costs ``neutral + factor * c / 252``: the neutral cost of moving
    plus a penalty that grows linearly with the costmap cost, 252 (:data:`MAX_NON_OBSTACLE`)
    costing ``neutral + factor``. Cells at or above ``lethal`` are blocked (``inf``). With
    the defaults (neutral 1, factor 2, lethal 253) and the search's ``cost_rule="entered"``,
    a move costs its length times ``1 + 2 * c / 252`` for the cell c it enters, which is
    the travel cost of Nav2's Smac 2D planner (``Node2D::getTraversalCost``, default
    ``cost_travel_multiplier`` 2.0), and the Smac planners' centre-point collision test
    blocks the same cells (cost >= 253: lethal or inscribed). A factor of 2 makes the cells
    next to an obstacle at most three times as dear as open floor, enough to keep paths off
    walls where there is room without long detours; 0 ignores the costs (only lethal cells
    count).

    Parameters
    ----------
    layer : array_like of uint8, shape (rows, cols)
        Costmap layer, e.g. from :func:`inflation_layer` or :func:`combine_layers`.
    lethal : int, optional
        Cells of this value or more are blocked, 1..254. The default 253 blocks lethal and
        inscribed cells (a robot whose centre is there collides); 254 blocks only obstacles
        (a point robot).
    neutral : float, optional
        Cost of entering a free cell (> 0), the cost scale of the map.
    factor : float, optional
        Weight of the costmap cost (>= 0), Smac's ``cost_travel_multiplier``.
    unknown : {"obstacle", "free"} or int, optional
        Policy for cells of value 255 (:data:`NO_INFORMATION`), applied before the lethal
        test: "obstacle" (default, as ``read_ros_map`` treats unknown cells) blocks them;
        "free" charges them as free space; an integer v in 0..255 charges them as a cell of
        value v and never blocks them. ``unknown=255`` is Smac 2D with its default
        ``allow_unknown: true`` (the raw 255 enters the penalty).

    Returns
    -------
    ndarray of float64, shape (rows, cols)
        Costs > 0 and finite on passable cells, ``inf`` on blocked ones.

    Raises
    ------
    CostmapError
        If ``layer`` is not a 2-D array of costs in 0..255, or an option is out of range.

    References
    ----------
    Nav2 ``nav2_smac_planner``: ``Node2D::getTraversalCost`` in ``src/node_2d.cpp``,
    ``GridCollisionChecker::inCollision`` in ``src/collision_checker.cpp``; docs.nav2.org,
    "Smac 2D Planner" (``cost_travel_multiplier``, ``allow_unknown``).

    Examples
    --------
    >>> costs_from_layer(np.array([[0, 126, 252, 253, 254, 255]])).tolist()
    [[1.0, 2.0, 3.0, inf, inf, inf]]
    """
    func = "costs_from_layer"
    arr = _as_layer(layer, "layer", func)
    lethal = _cost_value(lethal, "lethal", func, 1, LETHAL_OBSTACLE)
    neutral = _positive(neutral, "neutral", func, "(the cost of a free cell)")
    factor = _non_negative(factor, "factor", func, "(the weight of the costmap cost)")
    charge_unknown = _unknown_value(unknown)
    unknown_cells = arr == NO_INFORMATION
    values = arr.astype(np.float64)
    if charge_unknown is not None:
        values[unknown_cells] = charge_unknown
    costs = neutral + factor * (values / MAX_NON_OBSTACLE)
    blocked = (arr >= lethal) & ~unknown_cells
    if charge_unknown is None:
        blocked |= unknown_cells
    costs[blocked] = np.inf
    return costs
