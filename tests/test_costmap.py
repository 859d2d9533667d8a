"""Costmaps (astar_study.maps.costmap): inflation, clearance, Nav2 cost layers, keepout masks
and search costs, each checked against a brute-force computation of its documented rule."""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy import ndimage

import astar_study as ast

TOL = 1e-9  # the documented tie tolerance, in cells


# --- brute-force references -------------------------------------------------------------

def brute_distance(grid) -> list[list[float]]:
    """Distance in cells from every cell centre to the nearest obstacle centre, by trying
    every obstacle (inf without obstacles)."""
    grid = np.asarray(grid, bool)
    rows, cols = grid.shape
    obstacles = [(r, c) for r in range(rows) for c in range(cols) if grid[r, c]]
    return [[min((math.hypot(r - orow, c - ocol) for orow, ocol in obstacles), default=math.inf)
             for c in range(cols)] for r in range(rows)]


def brute_inflate(grid, radius) -> np.ndarray:
    d = brute_distance(grid)
    return np.array([[v <= radius + TOL for v in row] for row in d], dtype=bool)


def brute_cost(d_cells, res, r_in, r_out, k) -> int:
    """The documented formula for one cell (Nav2's computeCost, cut at the radius)."""
    if d_cells == 0:
        return 254
    d = d_cells * res
    if d <= r_in + TOL * res:
        return 253
    if d <= r_out + TOL * res:
        return int(252 * math.exp(-k * (d - r_in)))
    return 0


def brute_layer(grid, res, r_in, r_out, k) -> np.ndarray:
    return np.array([[brute_cost(v, res, r_in, r_out, k) for v in row]
                     for row in brute_distance(grid)], dtype=np.uint8)


def brute_combine(*layers) -> np.ndarray:
    rows, cols = np.shape(layers[0])
    out = np.empty((rows, cols), np.uint8)
    for r in range(rows):
        for c in range(cols):
            known = [int(layer[r][c]) for layer in layers if int(layer[r][c]) != 255]
            out[r, c] = max(known) if known else 255
    return out


def round_half_up(x: Fraction) -> int:
    return math.floor(x + Fraction(1, 2))


# --- strategies -------------------------------------------------------------------------

@st.composite
def grids(draw, max_side=10):
    rows = draw(st.integers(1, max_side))
    cols = draw(st.integers(1, max_side))
    density = draw(st.sampled_from([0.0, 0.05, 0.2, 0.5, 1.0]))
    seed = draw(st.integers(0, 2**32 - 1))
    return np.random.default_rng(seed).random((rows, cols)) < density


RADII = [0, 0.5, 1, math.sqrt(2), 1.5, 2, math.sqrt(5), 2.5, 3.7, 7, 100]
radii = st.sampled_from(RADII) | st.floats(0, 15, allow_nan=False)

RESOLUTIONS = [0.03, 0.05, 0.1, 0.25, 1.0]


@st.composite
def layer_params(draw):
    res = draw(st.sampled_from(RESOLUTIONS))
    r_in = draw(st.sampled_from([0.0, 0.5, 1.0, 1.5, 2.0]) | st.floats(0, 4)) * res
    r_out = r_in + draw(st.sampled_from([0.0, 1.0, 2.5, 4.0]) | st.floats(0, 8)) * res
    k = draw(st.sampled_from([0.0, 1.0, 3.0, 10.0, 50.0]) | st.floats(0, 100))
    return res, r_in, r_out, k


@st.composite
def layers(draw, shape=None):
    if shape is None:
        shape = (draw(st.integers(1, 6)), draw(st.integers(1, 6)))
    values = st.sampled_from([0, 1, 100, 252, 253, 254, 255]) | st.integers(0, 255)
    flat = draw(st.lists(values, min_size=shape[0] * shape[1], max_size=shape[0] * shape[1]))
    return np.array(flat, np.uint8).reshape(shape)


# --- inflate ----------------------------------------------------------------------------

@given(grids(), radii)
def test_inflate_matches_brute_force(grid, radius):
    out = ast.inflate(grid, radius)
    assert out.dtype == bool and out.shape == grid.shape
    np.testing.assert_array_equal(out, brute_inflate(grid, radius))
    assert not (grid & ~out).any()  # an obstacle stays one


def test_inflate_matches_dilation_by_a_disc():
    """An independent route: binary dilation by the disc of cells within the radius."""
    grid = np.random.default_rng(7).random((60, 70)) < 0.03
    for radius in (1, 1.5, 2.3, 4):
        n = int(radius)
        offs = np.arange(-n, n + 1)
        disc = np.hypot(offs[:, None], offs[None, :]) <= radius
        np.testing.assert_array_equal(ast.inflate(grid, radius),
                                      ndimage.binary_dilation(grid, structure=disc))


def test_inflate_radius_zero_is_a_copy():
    grid = np.zeros((3, 4), bool)
    grid[1, 2] = True
    out = ast.inflate(grid, 0)
    np.testing.assert_array_equal(out, grid)
    assert out is not grid
    out[0, 0] = True
    assert not grid[0, 0]


def test_inflate_hand_examples():
    grid = np.zeros((5, 5), bool)
    grid[2, 2] = True
    ring1 = ast.inflate(grid, 1)
    assert ring1.sum() == 5  # the cell and its 4 neighbours
    assert ast.inflate(grid, 1.4).sum() == 5  # sqrt 2 = 1.414 is still out
    assert ast.inflate(grid, math.sqrt(2)).sum() == 9  # exactly at the radius: in
    assert ast.inflate(grid, 2).sum() == 13
    # a radius in metres over the resolution: 0.1 / 0.05 = 2 but 0.3 / 0.1 = 2.9999999999999996
    # and 0.15 / 0.05 = 2.9999999999999996; the cells 3 away are at the radius, so in
    assert ast.inflate(np.pad(grid, 1), 0.3 / 0.1).sum() == ast.inflate(np.pad(grid, 1), 3).sum()
    assert ast.inflate(np.pad(grid, 1), 0.15 / 0.05).sum() == 29
    assert ast.inflate(grid, 100).all()  # a radius larger than the map
    assert not ast.inflate(np.zeros((3, 3), bool), 100).any()  # nothing to inflate
    # numbers as the grid (nonzero = obstacle), as search takes them
    np.testing.assert_array_equal(ast.inflate(grid.astype(np.uint8), 1), ring1)


# --- clearance --------------------------------------------------------------------------

@given(grids(), st.sampled_from(RESOLUTIONS))
def test_clearance_matches_brute_force(grid, res):
    expected = np.array(brute_distance(grid)) * res
    np.testing.assert_allclose(ast.clearance(grid, res), expected, rtol=1e-12)


# --- inflation_layer --------------------------------------------------------------------

@given(grids(), layer_params())
def test_inflation_layer_matches_brute_force(grid, params):
    res, r_in, r_out, k = params
    out = ast.inflation_layer(grid, res, r_in, r_out, k)
    assert out.dtype == np.uint8 and out.shape == grid.shape
    np.testing.assert_array_equal(out, brute_layer(grid, res, r_in, r_out, k))


def _row(n, res, r_in, r_out, k):
    """One row: an obstacle at column 0 and n free cells, at distances res, 2 res, ..."""
    grid = np.zeros((1, n + 1), bool)
    grid[0, 0] = True
    return ast.inflation_layer(grid, res, r_in, r_out, k)[0].tolist()


# Radii written as a user writes them, a whole number of cells at resolutions whose binary
# rounding goes either way (0.15 / 0.05 = 2.9999999999999996, 3 * 0.05 = 0.15000000000000002).
@pytest.mark.parametrize("res", [0.05, 0.1, 0.07, 0.3, 1.0])
@pytest.mark.parametrize("n_in, n_out", [(0, 0), (0, 2), (1, 1), (3, 5), (2, 6)])
def test_thresholds_at_the_radii(res, n_in, n_out):
    r_in = round(n_in * res, 12)
    r_out = round(n_out * res, 12)
    k = 1.0 / res  # a decay of e per cell: the band is nonzero up to its end for n_out <= 6
    row = _row(n_out + 2, res, r_in, r_out, k)
    assert row[0] == 254
    for i in range(1, n_in + 1):  # d <= r_in, the last one exactly at it: inscribed
        assert row[i] == 253, (i, row)
    for i in range(n_in + 1, n_out + 1):  # r_in < d <= r_out, the last one exactly at r_out
        expected = int(252 * math.exp(-(i - n_in)))
        assert row[i] == expected > 0, (i, row)
    assert row[n_out + 1] == row[n_out + 2] == 0  # beyond the inflation radius


def test_diagonal_threshold():
    grid = np.zeros((3, 3), bool)
    grid[0, 0] = True
    r = math.sqrt(2) * 0.05  # cell (1, 1) exactly at the inscribed radius
    layer = ast.inflation_layer(grid, 0.05, r, 2 * r, 10.0)
    assert layer[1, 1] == 253 and layer[0, 1] == layer[1, 0] == 253
    assert layer[0, 2] == int(252 * math.exp(-10.0 * (0.1 - r)))  # d = 0.1 m


def test_nav2_truncation_and_plateau():
    # just outside r_in the decay is below 1: the C cast makes it 251, never 252 ...
    assert _row(2, 0.05, 0.05, 0.1, 1e-9) == [254, 253, 251]
    # ... except without decay, when the whole band costs 252 = INSCRIBED - 1
    assert _row(4, 0.05, 0.05, 0.15, 0.0) == [254, 253, 252, 252, 0]
    assert ast.MAX_NON_OBSTACLE == ast.INSCRIBED_INFLATED_OBSTACLE - 1 == 252
    # a steep decay reaches 0 inside the band; an overflowing one is 0, not an error
    assert _row(3, 1.0, 0.0, 3.0, 1e308) == [254, 0, 0, 0]
    # Nav2's defaults at 5 cm, an inscribed radius of 0.2 m
    row = _row(14, 0.05, 0.2, 0.55, 10.0)
    assert row[:5] == [254, 253, 253, 253, 253]
    assert row[5:] == [int(252 * math.exp(-10.0 * (i * 0.05 - 0.2))) for i in range(5, 12)] \
        + [0, 0, 0]


def test_inflation_layer_extremes():
    empty = np.zeros((4, 5), bool)
    assert not ast.inflation_layer(empty, 0.05, 0.1, 0.5, 10).any()
    full = np.ones((2, 3), bool)
    assert (ast.inflation_layer(full, 0.05, 0.1, 0.5, 10) == 254).all()
    grid = np.zeros((4, 4), bool)
    grid[0, 0] = True
    only_lethal = ast.inflation_layer(grid, 0.05, 0, 0, 10)
    assert only_lethal[0, 0] == 254 and only_lethal.sum() == 254


@given(grids(), layer_params())
def test_inscribed_band_is_the_binary_inflation(grid, params):
    res, r_in, r_out, k = params
    layer = ast.inflation_layer(grid, res, r_in, r_out, k)
    np.testing.assert_array_equal(layer >= 253, ast.inflate(grid, r_in / res))


# --- mask_layer -------------------------------------------------------------------------

def test_mask_layer_every_value():
    occ = np.arange(-1, 101, dtype=np.int8).reshape(2, 51)
    out = ast.mask_layer(occ)
    assert out.dtype == np.uint8
    expected = [255] + [round_half_up(Fraction(v * 254, 100)) for v in range(101)]
    assert out.ravel().tolist() == expected
    hand = ast.mask_layer(np.array([[0, 25, 50, 75, 99, 100, -1]], np.int8))
    assert hand.tolist() == [[0, 64, 127, 191, 251, 254, 255]]


def test_mask_layer_other_integer_dtypes():
    occ = [[0, 100], [-1, 50]]
    expected = [[0, 254], [255, 127]]
    for dtype in (np.int8, np.int16, np.int64):
        assert ast.mask_layer(np.array(occ, dtype)).tolist() == expected
    assert ast.mask_layer(occ).tolist() == expected


# --- combine_layers ---------------------------------------------------------------------

@given(st.integers(1, 4).flatmap(
    lambda n: st.tuples(st.integers(1, 5), st.integers(1, 5)).flatmap(
        lambda shape: st.lists(layers(shape), min_size=n, max_size=n))))
def test_combine_matches_brute_force(stack):
    out = ast.combine_layers(*stack)
    assert out.dtype == np.uint8
    np.testing.assert_array_equal(out, brute_combine(*stack))


def test_combine_hand_example():
    a = np.array([[0, 200, 255, 255, 254]], np.uint8)
    b = np.array([[100, 50, 7, 255, 0]], np.uint8)
    assert ast.combine_layers(a, b).tolist() == [[100, 200, 7, 255, 254]]
    assert ast.combine_layers(b, a).tolist() == [[100, 200, 7, 255, 254]]
    assert ast.combine_layers(a).tolist() == a.tolist()


def test_keepout_pipeline():
    """A keepout mask merged over an inflated map, then turned into search costs."""
    grid = np.zeros((1, 8), bool)
    grid[0, 0] = True
    layer = ast.inflation_layer(grid, 0.1, 0.1, 0.3, 10.0)  # 254 253 92 34 0 0 0 0
    mask = np.array([[-1, -1, 0, 0, 50, 100, -1, 0]], np.int8)
    merged = ast.combine_layers(layer, ast.mask_layer(mask))
    assert merged.tolist() == [[254, 253, 92, 34, 127, 254, 0, 0]]
    costs = ast.costs_from_layer(merged)
    assert np.isinf(costs[0, [0, 1, 5]]).all()
    assert costs[0, 4] == pytest.approx(1 + 2 * 127 / 252)
    assert costs[0, 6] == costs[0, 7] == 1.0


# --- costs_from_layer -------------------------------------------------------------------

@given(layers(), st.integers(1, 254), st.floats(0.01, 100), st.floats(0, 50),
       st.sampled_from(["obstacle", "free", 0, 100, 252, 253, 255]))
def test_costs_from_layer_rule(layer, lethal, neutral, factor, unknown):
    costs = ast.costs_from_layer(layer, lethal=lethal, neutral=neutral, factor=factor,
                                 unknown=unknown)
    assert costs.dtype == np.float64 and costs.shape == layer.shape
    for (r, c), v in np.ndenumerate(layer):
        v = int(v)
        if v == 255:
            if unknown == "obstacle":
                assert costs[r, c] == math.inf
                continue
            v = 0 if unknown == "free" else unknown
        elif v >= lethal:
            assert costs[r, c] == math.inf
            continue
        assert costs[r, c] == pytest.approx(neutral + factor * v / 252, rel=1e-12)
        assert 0 < costs[r, c] < math.inf


@given(st.integers(1, 254), st.floats(0.01, 100), st.floats(0, 50))
def test_costs_are_monotone_in_the_layer(lethal, neutral, factor):
    ramp = np.arange(255, dtype=np.uint8).reshape(1, -1)  # 0..254, no unknown
    costs = ast.costs_from_layer(ramp, lethal=lethal, neutral=neutral, factor=factor)[0]
    assert np.isinf(costs[lethal:]).all() and np.isfinite(costs[:lethal]).all()
    steps = np.diff(costs[:lethal])
    assert (steps >= 0).all()
    if factor >= 1e-6 * neutral:  # (a smaller one can vanish in neutral's rounding)
        assert (steps > 0).all()
    assert costs[0] == neutral


def test_costs_defaults_are_smac_2d():
    layer = np.array([[0, 126, 252, 253, 254, 255]], np.uint8)
    assert ast.costs_from_layer(layer).tolist() == [[1.0, 2.0, 3.0] + [math.inf] * 3]
    # unknown=255: Smac 2D's allow_unknown, the raw 255 in the penalty, not blocked
    assert ast.costs_from_layer(layer, unknown=255)[0, 5] == pytest.approx(1 + 2 * 255 / 252)
    assert ast.costs_from_layer(layer, unknown="free")[0, 5] == 1.0
    # lethal=254: a point robot may enter inscribed cells
    assert ast.costs_from_layer(layer, lethal=254)[0, 3] == pytest.approx(1 + 2 * 253 / 252)


def test_costs_from_layer_accepts_integer_dtypes():
    expected = ast.costs_from_layer(np.array([[0, 253]], np.uint8))
    for dtype in (np.int16, np.int64, np.uint16):
        np.testing.assert_array_equal(ast.costs_from_layer(np.array([[0, 253]], dtype)), expected)


# --- bad input --------------------------------------------------------------------------

def test_costmap_error_is_a_package_error():
    assert issubclass(ast.CostmapError, ast.AstarStudyError)
    assert issubclass(ast.CostmapError, ValueError)


GRID = np.zeros((3, 3), bool)
GRID[1, 1] = True
NOT_NUMBERS = [("str", "1", "must be a real number"), ("None", None, "must be a real number"),
               ("bool", True, "must be a real number"),
               ("complex", 1j, "must be a real number"),
               ("list", [1.0], "must be a real number")]
NOT_FINITE = [("nan", math.nan, "must be finite"), ("inf", math.inf, "must be finite"),
              ("-inf", -math.inf, "must be finite"),
              ("np nan", np.float64("nan"), "must be finite")]


@pytest.mark.parametrize("label, radius, message", NOT_NUMBERS + NOT_FINITE + [
    ("negative", -1, r"radius_cells must be >= 0 cells, got -1.0"),
    ("small negative", -1e-12, "radius_cells must be >= 0"),
], ids=lambda x: x if isinstance(x, str) else "")
def test_inflate_bad_radius(label, radius, message):
    with pytest.raises(ast.CostmapError, match="inflate: .*" + message):
        ast.inflate(GRID, radius)


def test_bad_grids_are_grid_errors():
    for func in (lambda g: ast.inflate(g, 1), lambda g: ast.clearance(g, 0.05),
                 lambda g: ast.inflation_layer(g, 0.05, 0.1, 0.2, 10)):
        with pytest.raises(ast.GridError, match="must be 2-D"):
            func([0, 1, 0])
        with pytest.raises(ast.GridError, match="empty"):
            func(np.zeros((0, 3)))
        with pytest.raises(ast.GridError, match="NaN or infinite"):
            func([[0.0, math.nan]])


GOOD = dict(resolution=0.05, inscribed_radius=0.1, inflation_radius=0.5,
            cost_scaling_factor=10.0)
BAD_LAYER_ARGS = [
    ("resolution", 0, "resolution must be > 0 metres per cell, got 0.0"),
    ("resolution", -0.05, "resolution must be > 0"),
    ("inscribed_radius", -0.1, "inscribed_radius must be >= 0 metres, got -0.1"),
    ("inflation_radius", -1, "inflation_radius must be >= 0 metres"),
    ("inflation_radius", 0.05, r"inflation_radius \(0.05 m\) is smaller than inscribed_radius"
                               r" \(0.1 m\)"),
    ("cost_scaling_factor", -1, "cost_scaling_factor must be >= 0 per metre, got -1.0"),
] + [(name, value, message) for name in GOOD for _, value, message in NOT_NUMBERS + NOT_FINITE]


@pytest.mark.parametrize("name, value, message", BAD_LAYER_ARGS)
def test_inflation_layer_bad_arguments(name, value, message):
    args = dict(GOOD, **{name: value})
    with pytest.raises(ast.CostmapError, match="inflation_layer: .*" + message):
        ast.inflation_layer(GRID, **args)


@pytest.mark.parametrize("value, message", [
    (0, "resolution must be > 0"), (-1, "resolution must be > 0"),
    (math.nan, "resolution must be finite"), ("0.05", "resolution must be a real number"),
])
def test_clearance_bad_resolution(value, message):
    with pytest.raises(ast.CostmapError, match="clearance: " + message):
        ast.clearance(GRID, value)


BAD_LAYERS = [
    ("float", np.zeros((2, 2)), "dtype float64; pass uint8 Nav2 costs"),
    ("bool", np.zeros((2, 2), bool), "dtype bool; pass uint8"),
    ("strings", [["a", "b"]], "dtype <U1"),
    ("objects", np.array([[0, None]], dtype=object), "dtype object"),
    ("1-D", np.zeros(3, np.uint8), "must be 2-D .* got 1-D"),
    ("3-D", np.zeros((2, 2, 2), np.uint8), "must be 2-D .* got 3-D"),
    ("empty", np.zeros((0, 2), np.uint8), r"is empty \(shape \(0, 2\)\)"),
    ("ragged", [[0, 1], [0]], "not convertible to an array"),
    ("256", np.array([[0, 256]], np.int16), "values from 0 to 256; costmap costs lie in 0..255"),
    ("-1", np.array([[-1, 0]], np.int16), "values from -1 to 0"),
]


@pytest.mark.parametrize("label, layer, message", BAD_LAYERS, ids=[b[0] for b in BAD_LAYERS])
def test_bad_layers(label, layer, message):
    with pytest.raises(ast.CostmapError, match="costs_from_layer: layer .*" + message):
        ast.costs_from_layer(layer)
    with pytest.raises(ast.CostmapError, match=r"combine_layers: layers\[1\] .*" + message):
        ast.combine_layers(np.zeros((2, 2), np.uint8), layer)


LAYER = np.array([[0, 100, 253]], np.uint8)


@pytest.mark.parametrize("kw, message", [
    (dict(lethal=0), "lethal must lie in 1..254, got 0"),
    (dict(lethal=255), "lethal must lie in 1..254, got 255"),
    (dict(lethal=253.0), "lethal must be an integer cost in 1..254, got float"),
    (dict(lethal=True), "lethal must be an integer cost"),
    (dict(lethal="253"), "lethal must be an integer cost"),
    (dict(neutral=0), "neutral must be > 0"),
    (dict(neutral=-1.0), "neutral must be > 0"),
    (dict(neutral=math.inf), "neutral must be finite"),
    (dict(neutral=math.nan), "neutral must be finite"),
    (dict(neutral="1"), "neutral must be a real number"),
    (dict(factor=-0.5), "factor must be >= 0"),
    (dict(factor=math.inf), "factor must be finite"),
    (dict(factor=math.nan), "factor must be finite"),
    (dict(factor=None), "factor must be a real number"),
    (dict(unknown="maybe"), "unknown='maybe' is not a policy; use 'obstacle', 'free'"),
    (dict(unknown="Obstacle"), "is not a policy"),
    (dict(unknown=256), "unknown must lie in 0..255, got 256"),
    (dict(unknown=-1), "unknown must lie in 0..255, got -1"),
    (dict(unknown=1.5), "unknown must be an integer cost in 0..255"),
    (dict(unknown=None), "unknown must be an integer cost"),
    (dict(unknown=False), "unknown must be an integer cost"),
])
def test_costs_from_layer_bad_options(kw, message):
    with pytest.raises(ast.CostmapError, match="costs_from_layer: .*" + message):
        ast.costs_from_layer(LAYER, **kw)


@pytest.mark.parametrize("occupancy, message", [
    (np.array([[0, 101]], np.int16), r"occupancy\[0, 1\] = 101 is not a ROS occupancy value"),
    (np.array([[-2, 0]], np.int8), r"occupancy\[0, 0\] = -2"),
    (np.array([[127]], np.int8), r"occupancy\[0, 0\] = 127"),
    (np.array([[0], [255]], np.uint8), r"occupancy\[1, 0\] = 255"),
    (np.zeros((2, 2)), "dtype float64; pass ROS occupancy values"),
    (np.zeros((2, 2), bool), "dtype bool"),
    (np.zeros(4, np.int8), "must be 2-D"),
    (np.zeros((2, 0), np.int8), "is empty"),
])
def test_mask_layer_bad_input(occupancy, message):
    with pytest.raises(ast.CostmapError, match="mask_layer: .*" + message):
        ast.mask_layer(occupancy)


def test_combine_layers_bad_calls():
    a = np.zeros((2, 3), np.uint8)
    with pytest.raises(ast.CostmapError, match="give at least one layer"):
        ast.combine_layers()
    with pytest.raises(ast.CostmapError,
                       match=r"layers\[2\] has shape \(3, 2\), layers\[0\] has \(2, 3\)"):
        ast.combine_layers(a, a, np.zeros((3, 2), np.uint8))
    with pytest.raises(ast.CostmapError, match=r"pass the layers as separate arguments"):
        ast.combine_layers([a, a])
