"""Every bad input raises a ValueError subclass of the package with a message that says
what is wrong; none crashes the interpreter. Each case asserts
the exception class and its message."""

from __future__ import annotations

import math

import numpy as np
import pytest

import astar_study as ast

GRID = np.zeros((3, 4), dtype=bool)
GRID[1, 1] = True


def search(**kw):
    args = dict(grid=GRID, start=(0, 0), goal=(2, 3))
    args.update(kw)
    return ast.search(**args)


def test_error_hierarchy():
    for cls in (
        ast.GridError,
        ast.EndpointError,
        ast.AlgorithmError,
        ast.ConventionError,
        ast.MapFormatError,
        ast.ScenarioFormatError,
        ast.UnsolvableError,
        ast.SearchError,
    ):
        assert issubclass(cls, ast.AstarStudyError) and issubclass(cls, ValueError), cls
    assert issubclass(ast.AstarStudyError, ValueError)
    # one except clause catches every error of the package, a parent cycle included
    assert issubclass(ast.SearchError, ast.AstarStudyError)


# --- the grid ---------------------------------------------------------------------------

BAD_GRIDS = [
    ("1-D", [0, 0, 0], "must be 2-D.*1-D"),
    ("3-D", np.zeros((2, 2, 2)), "must be 2-D.*3-D"),
    ("0-D", np.array(0), "must be 2-D.*0-D"),
    ("None", None, "must be 2-D"),
    ("empty rows", np.zeros((0, 3)), r"empty \(shape \(0, 3\)\)"),
    ("empty cols", [[]], r"empty \(shape \(1, 0\)\)"),
    ("strings", [["a", "b"], ["c", "d"]], "dtype <U1 is not convertible to bool"),
    ("string digits", [["0", "1"], ["1", "0"]], "not convertible to bool"),
    ("objects", np.array([[0, None], [0, 0]], dtype=object), "dtype object is not convertible"),
    ("object ints", np.array([[0, 1], [0, 0]], dtype=object), "dtype object is not convertible"),
    ("ragged", [[0, 1], [0]], "not convertible to an array"),
    ("NaN", [[0.0, math.nan], [0.0, 0.0]], "NaN or infinite"),
    ("inf", [[0.0, math.inf], [0.0, 0.0]], "NaN or infinite"),
    ("complex", np.zeros((2, 2), complex), "complex128 is not convertible"),
    ("datetimes", np.zeros((2, 2), "datetime64[s]"), "not convertible to bool"),
]


@pytest.mark.parametrize("label, grid, message", BAD_GRIDS, ids=[g[0] for g in BAD_GRIDS])
def test_bad_grid(label, grid, message):
    with pytest.raises(ast.GridError, match=message):
        ast.search(grid, (0, 0), (0, 1))


# --- start and goal ---------------------------------------------------------------------

OUTSIDE = [(-1, 0), (0, -1), (3, 0), (0, 4), (3, 4), (2**70, 0), (-(2**70), 5)]
NOT_A_PAIR = [
    None,
    5,
    "ab",
    (1,),
    (1, 2, 3),
    (0.5, 1),
    (1, 1.5),
    ("0", 1),
    (True, 0),
    (0, np.bool_(False)),
    (1 + 0j, 0),
    (math.nan, 0),
    (np.float64("nan"), 0),
    [[0, 0]],
    np.array([[0, 0]]),
]


@pytest.mark.parametrize("which", ["start", "goal"])
@pytest.mark.parametrize("cell", OUTSIDE)
def test_endpoint_outside_the_grid(which, cell):
    with pytest.raises(ast.EndpointError, match=rf"{which} .* is outside the grid of shape \(3, 4\)"):
        search(**{which: cell})


@pytest.mark.parametrize("which", ["start", "goal"])
def test_endpoint_on_an_obstacle(which):
    with pytest.raises(ast.EndpointError, match=rf"{which} \(1, 1\) is an obstacle"):
        search(**{which: (1, 1)})


@pytest.mark.parametrize("which", ["start", "goal"])
@pytest.mark.parametrize("cell", NOT_A_PAIR, ids=repr)
def test_endpoint_not_a_pair_of_ints(which, cell):
    with pytest.raises(ast.EndpointError, match=rf"{which} must be a \(row, col\) pair of integers"):
        search(**{which: cell})


@pytest.mark.parametrize("which", ["start", "goal"])
@pytest.mark.parametrize("value", [math.inf, -math.inf, np.float64("inf")])
def test_endpoint_infinite_coordinate(which, value):
    """An infinite coordinate is not an integer: EndpointError, like NaN. (Bug: int(inf)
    raises OverflowError, which as_cell does not catch.)"""
    with pytest.raises(ast.EndpointError, match=rf"{which} must be a \(row, col\) pair of integers"):
        search(**{which: (value, 0)})


def test_integral_floats_are_cells():
    """(1.0, 2.0) is accepted as (1, 2): the documented check is int(v) == v."""
    assert search(start=(0.0, 0.0)).found


# --- the algorithm and its options ------------------------------------------------------


@pytest.mark.parametrize("algorithm", ["nope", "ASTAR", "a_star", "", None, 3, ["astar"]])
def test_unknown_algorithm(algorithm):
    with pytest.raises(ast.AlgorithmError, match="unknown algorithm .*; choose one of"):
        search(algorithm=algorithm)


@pytest.mark.parametrize("algorithm", ["weighted_astar", "improved_astar", "modified_astar"])
@pytest.mark.parametrize("weight", [-1, -1e-9, -math.inf, math.inf, math.nan])
def test_negative_or_non_finite_weight(algorithm, weight):
    with pytest.raises(ast.AlgorithmError, match=r"weight must be finite and >= 0, got"):
        search(algorithm=algorithm, weight=weight)


@pytest.mark.parametrize("weight", [None, "heavy", 1j, [1.0]])
def test_weight_not_a_number(weight):
    with pytest.raises(ast.AlgorithmError, match="weight must be a number"):
        search(algorithm="weighted_astar", weight=weight)


@pytest.mark.parametrize("algorithm", ["astar", "dijkstra", "bfs", "greedy"])
@pytest.mark.parametrize("weight", [2.0, 0.0, 1.0000001])
def test_weight_with_an_unweighted_algorithm(algorithm, weight):
    with pytest.raises(ast.AlgorithmError, match=rf"weight={weight} does not apply to '{algorithm}'"):
        search(algorithm=algorithm, weight=weight)


def test_zero_weight_is_allowed_where_it_applies():
    for algorithm in ("weighted_astar", "improved_astar", "modified_astar"):
        assert search(algorithm=algorithm, weight=0.0).found


MODIFIED_ONLY = [
    {"optimal_child": "min_f"},
    {"optimal_child": "min_h_any"},
    {"penalty_on_update": True},
    {"penalty_scale": 2.0},
    {"penalty_scale": 0.0},
]


@pytest.mark.parametrize(
    "algorithm", ["astar", "dijkstra", "bfs", "greedy", "weighted_astar", "improved_astar"]
)
@pytest.mark.parametrize("option", MODIFIED_ONLY, ids=repr)
def test_modified_only_options_with_other_algorithms(algorithm, option):
    with pytest.raises(
        ast.AlgorithmError,
        match=rf"are options of 'modified_astar' only, not of '{algorithm}'",
    ):
        search(algorithm=algorithm, **option)


@pytest.mark.parametrize("value", ["max_h", "MIN_H", "", None])
def test_unknown_optimal_child(value):
    with pytest.raises(ast.AlgorithmError, match="unknown optimal_child .*; choose one of"):
        search(algorithm="modified_astar", optimal_child=value)


def test_unhashable_optimal_child():
    """A list is not an option name: AlgorithmError, not TypeError. (Bug: the membership
    test in a dict raises TypeError: unhashable type: 'list'.)"""
    with pytest.raises(ast.AlgorithmError, match="unknown optimal_child"):
        search(algorithm="modified_astar", optimal_child=["min_h"])


@pytest.mark.parametrize("value", ["h", "G", "", None, ["g"]])
def test_unknown_compare(value):
    with pytest.raises(ast.AlgorithmError, match="unknown compare .*; choose 'g' or 'f'"):
        search(algorithm="improved_astar", compare=value)


@pytest.mark.parametrize("value, message", [
    (-1.0, "penalty_scale must be finite and >= 0"),
    (math.nan, "penalty_scale must be finite and >= 0"),
    (math.inf, "penalty_scale must be finite and >= 0"),
    ("big", "penalty_scale must be a number"),
    (None, "penalty_scale must be a number"),
])
def test_bad_penalty_scale(value, message):
    with pytest.raises(ast.AlgorithmError, match=message):
        search(algorithm="modified_astar", penalty_scale=value)


@pytest.mark.parametrize("value, message", [
    (-0.5, "parent_weight must be finite and >= 0"),
    (math.nan, "parent_weight must be finite and >= 0"),
    (math.inf, "parent_weight must be finite and >= 0"),
    ("half", "parent_weight must be a number"),
    (True, "parent_weight must be a number"),
])
def test_bad_parent_weight(value, message):
    with pytest.raises(ast.AlgorithmError, match=message):
        search(algorithm="improved_astar", parent_weight=value)


@pytest.mark.parametrize("algorithm", ["astar", "dijkstra", "weighted_astar", "greedy"])
def test_parent_weight_only_where_there_is_an_h_parent(algorithm):
    with pytest.raises(ast.AlgorithmError, match="has no h\\(parent\\) term"):
        search(algorithm=algorithm, parent_weight=0.5)
    assert search(algorithm=algorithm, parent_weight=1.0).found  # the default: accepted


# --- conventions ------------------------------------------------------------------------


@pytest.mark.parametrize("preset", ["nope", "thesis ", "moving_ai", ""])
def test_unknown_preset(preset):
    with pytest.raises(ast.ConventionError, match=r"unknown conventions preset .*; choose one of \['movingai', 'thesis'\]"):
        search(conventions=preset)


@pytest.mark.parametrize("value", [None, 8, {"connectivity": 4}, ast.THESIS.codes()])
def test_conventions_of_the_wrong_type(value):
    with pytest.raises(ast.ConventionError, match="must be a preset name or a Conventions value"):
        search(conventions=value)


@pytest.mark.parametrize("field, value", [
    ("step_cost", "euclid"),
    ("step_cost", None),
    ("heuristic", "diagonal"),
    ("heuristic", 3),
    ("corner_cutting", "sometimes"),
    ("corner_cutting", True),
    ("goal_test", "pop"),
    ("tie_break", "random"),
])
def test_unknown_convention_value(field, value):
    with pytest.raises(ast.ConventionError, match=rf"unknown {field} .*; choose one of \["):
        ast.Conventions(**{field: value})
    with pytest.raises(ast.ConventionError, match=rf"unknown {field}"):
        ast.THESIS.replace(**{field: value})


@pytest.mark.parametrize("value", [6, 0, -8, "8", True, None, 8.5])
def test_bad_connectivity(value):
    with pytest.raises(ast.ConventionError, match="connectivity must be 4 or 8"):
        ast.Conventions(connectivity=value)


@pytest.mark.parametrize("value", [8.0, np.int64(8), np.int32(4)])
def test_connectivity_is_stored_as_a_python_int(value):
    """8.0 == 8 passes the check, but it must not reach the kernels as a float (Numba
    compiles a second specialisation for it, seconds of JIT) nor show up in the record as
    np.int64(8): either reject it or store int(value). (Bug: stored as given.)"""
    try:
        conv = ast.Conventions(connectivity=value)
    except ast.ConventionError:
        return
    assert type(conv.connectivity) is int and conv.connectivity == int(value)


def test_unknown_conventions_field():
    with pytest.raises(ast.ConventionError, match="Conventions fields are"):
        ast.THESIS.replace(diagonal="yes")


# --- Moving AI .map files ---------------------------------------------------------------

GOOD_MAP = "type octile\nheight 2\nwidth 3\nmap\n..@\n.T.\n"

BAD_MAPS = [
    ("wrong type", GOOD_MAP.replace("octile", "tile"), r"line 1 should be 'type octile', got 'type tile'"),
    ("no type line", GOOD_MAP.replace("type octile\n", ""), r"line 1 should be 'type octile'"),
    ("empty file", "", r"line 1 should be 'type octile', got ''"),
    ("height not a number", GOOD_MAP.replace("height 2", "height x"), r"line 2: height 'x' is not an integer"),
    ("height float", GOOD_MAP.replace("height 2", "height 2.0"), r"height '2.0' is not an integer"),
    ("height zero", GOOD_MAP.replace("height 2", "height 0"), r"height must be positive, got 0"),
    ("height negative", GOOD_MAP.replace("height 2", "height -2"), r"height must be positive, got -2"),
    ("no width line", GOOD_MAP.replace("width 3\n", ""), r"line 3 should be 'width N', got 'map'"),
    ("width and height swapped", "type octile\nwidth 3\nheight 2\nmap\n..@\n.T.\n", r"line 2 should be 'height N', got 'width 3'"),
    ("extra header token", GOOD_MAP.replace("width 3", "width 3 4"), r"line 3 should be 'width N'"),
    ("no map line", GOOD_MAP.replace("map\n", ""), r"line 4 should be 'map', got '..@'"),
    ("too few rows", GOOD_MAP.replace("height 2", "height 3"), r"header says height 3 but the file has 2 map rows"),
    ("too many rows", GOOD_MAP.replace("height 2", "height 1"), r"header says height 1 but the file has 2 map rows"),
    ("short row", GOOD_MAP.replace(".T.", ".T"), r"map row 1 \(line 6\) has 2 characters, header says width 3"),
    ("long row", GOOD_MAP.replace(".T.", ".T.."), r"map row 1 \(line 6\) has 4 characters, header says width 3"),
    ("blank row inside", GOOD_MAP.replace("..@\n", "..@\n\n").replace("height 2", "height 3"), r"map row 1 \(line 6\) has 0 characters"),
    ("unknown character", GOOD_MAP.replace(".T.", ".X."), r"unknown terrain character 'X' at row 1, col 1"),
    ("lower-case t", GOOD_MAP.replace(".T.", ".t."), r"unknown terrain character 't' at row 1, col 1"),
    ("space in a row", GOOD_MAP.replace(".T.", ". ."), r"unknown terrain character ' ' at row 1, col 1"),
    ("tab in a row", GOOD_MAP.replace(".T.", ".\t."), r"unknown terrain character '\\t' at row 1, col 1"),
]


@pytest.mark.parametrize("label, text, message", BAD_MAPS, ids=[m[0] for m in BAD_MAPS])
def test_bad_map_file(tmp_path, label, text, message):
    path = tmp_path / "bad.map"
    path.write_text(text, newline="")
    with pytest.raises(ast.MapFormatError, match=message):
        ast.read_map(path)


@pytest.mark.parametrize("raw, offset", [
    (GOOD_MAP.encode().replace(b".T.", b".\xff."), 38),
    (GOOD_MAP.replace(".T.", ".é").encode("utf-8"), 38),
    (b"\xef\xbb\xbf" + GOOD_MAP.encode(), 0),  # a UTF-8 byte-order mark
])
def test_non_ascii_map(tmp_path, raw, offset):
    path = tmp_path / "bad.map"
    path.write_bytes(raw)
    with pytest.raises(ast.MapFormatError, match=rf"byte 0x[0-9a-f]{{2}} at offset {offset} is not ASCII"):
        ast.read_map(path)


def test_missing_map_file(tmp_path):
    with pytest.raises(ast.MapFormatError, match="cannot read .*No such file"):
        ast.read_map(tmp_path / "nowhere.map")


@pytest.mark.parametrize("newline", ["\n", "\r\n", "\r"])
@pytest.mark.parametrize("trailing", ["", "\n", "\n\n"])
def test_valid_line_endings(tmp_path, newline, trailing):
    """LF, CRLF (Berlin_0_256.map) and CR are all valid; so are missing or extra final
    newlines."""
    path = tmp_path / "ok.map"
    path.write_bytes((GOOD_MAP.rstrip("\n") + trailing).replace("\n", newline).encode())
    grid = ast.read_map(path)
    assert grid.tolist() == [[False, False, True], [False, True, False]]


def test_every_terrain_character(tmp_path):
    path = tmp_path / "terrain.map"
    path.write_text("type octile\nheight 1\nwidth 7\nmap\n.GS@OTW\n")
    assert ast.read_map(path).tolist() == [[False, False, False, True, True, True, True]]


# --- Moving AI .scen files --------------------------------------------------------------

SCEN_LINE = "0\tm.map\t3\t2\t{sx}\t{sy}\t{gx}\t{gy}\t{opt}"
GOOD_SCEN = "version 1\n" + SCEN_LINE.format(sx=0, sy=0, gx=1, gy=0, opt=1) + "\n"


def scen(tmp_path, text, name="bad.scen"):
    path = tmp_path / name
    path.write_text(text, newline="")
    return path


BAD_SCENS = [
    ("version 2", GOOD_SCEN.replace("version 1", "version 2"), r"line 1 should be 'version 1', got 'version 2'"),
    ("no version", GOOD_SCEN.replace("version 1\n", ""), r"line 1 should be 'version 1', got '0\\tm.map"),
    ("empty file", "", r"line 1 should be 'version 1', got ''"),
    ("version word only", GOOD_SCEN.replace("version 1", "version"), r"line 1 should be 'version 1'"),
    ("8 fields", "version 1\n0\tm.map\t3\t2\t0\t0\t1\t0\n", r"line 2 has 8 fields, a scenario needs 9"),
    ("10 fields", "version 1\n0\tm.map\t3\t2\t0\t0\t1\t0\t1\t7\n", r"line 2 has 10 fields, a scenario needs 9"),
    ("one field", "version 1\nhello\n", r"line 2 has 1 fields, a scenario needs 9"),
    ("non-numeric x", "version 1\n" + SCEN_LINE.format(sx="x", sy=0, gx=1, gy=0, opt=1), r"line 2 has a non-numeric field"),
    ("float coordinate", "version 1\n" + SCEN_LINE.format(sx=0.5, sy=0, gx=1, gy=0, opt=1), r"line 2 has a non-numeric field"),
    ("non-numeric length", "version 1\n" + SCEN_LINE.format(sx=0, sy=0, gx=1, gy=0, opt="far"), r"line 2 has a non-numeric field"),
    ("non-numeric bucket", "version 1\nb\tm.map\t3\t2\t0\t0\t1\t0\t1\n", r"line 2 has a non-numeric field"),
    ("NaN length", "version 1\n" + SCEN_LINE.format(sx=0, sy=0, gx=1, gy=0, opt="nan"), r"optimal length nan is not >= 0"),
    ("negative length", "version 1\n" + SCEN_LINE.format(sx=0, sy=0, gx=1, gy=0, opt=-1), r"optimal length -1.0 is not >= 0"),
    ("start x outside", "version 1\n" + SCEN_LINE.format(sx=3, sy=0, gx=1, gy=0, opt=1), r"line 2: start \(x=3, y=0\) is outside the 3 x 2 map"),
    ("start y outside", "version 1\n" + SCEN_LINE.format(sx=0, sy=2, gx=1, gy=0, opt=1), r"line 2: start \(x=0, y=2\) is outside the 3 x 2 map"),
    ("goal negative", "version 1\n" + SCEN_LINE.format(sx=0, sy=0, gx=-1, gy=0, opt=1), r"line 2: goal \(x=-1, y=0\) is outside the 3 x 2 map"),
    ("second line bad", GOOD_SCEN + SCEN_LINE.format(sx=0, sy=0, gx=1, gy=5, opt=1) + "\n", r"line 3: goal \(x=1, y=5\) is outside"),
    ("zero map size", "version 1\n0\tm.map\t0\t2\t0\t0\t1\t0\t1\n", r"map size 0 x 2 is not positive"),
]


@pytest.mark.parametrize("label, text, message", BAD_SCENS, ids=[s[0] for s in BAD_SCENS])
def test_bad_scen_file(tmp_path, label, text, message):
    with pytest.raises(ast.ScenarioFormatError, match=message):
        ast.read_scen(scen(tmp_path, text))


def test_non_ascii_scen(tmp_path):
    path = tmp_path / "bad.scen"
    path.write_bytes(GOOD_SCEN.replace("m.map", "m\u00e9.map").encode("utf-8"))
    with pytest.raises(ast.ScenarioFormatError, match=r"byte 0xc3 at offset 13 is not ASCII"):
        ast.read_scen(path)


def test_missing_scen_file(tmp_path):
    with pytest.raises(ast.ScenarioFormatError, match="cannot read"):
        ast.read_scen(tmp_path / "nowhere.scen")


def test_scen_against_its_map(tmp_path):
    path = scen(tmp_path, GOOD_SCEN + SCEN_LINE.format(sx=1, sy=1, gx=2, gy=1, opt=1) + "\n")
    free = np.zeros((2, 3), dtype=bool)
    assert len(ast.read_scen(path, grid=free, map_name="m.map")) == 2
    assert len(ast.read_scen(path, map_name="some/dir/m.map")) == 2  # base names compared
    with pytest.raises(ast.ScenarioFormatError, match=r"scenarios name map 'm.map', not 'other.map'"):
        ast.read_scen(path, map_name="other.map")
    with pytest.raises(ast.ScenarioFormatError, match=r"scenarios are for a 3 x 2 \(width x height\) map, the map given is 3 x 3"):
        ast.read_scen(path, grid=np.zeros((3, 3), dtype=bool))
    with pytest.raises(ast.ScenarioFormatError, match=r"the map given is 2 x 3"):
        ast.read_scen(path, grid=np.zeros((3, 2), dtype=bool))  # transposed
    start_blocked = free.copy()
    start_blocked[0, 0] = True
    with pytest.raises(ast.ScenarioFormatError, match=r"scenario 0 has its start \(0, 0\) on an obstacle"):
        ast.read_scen(path, grid=start_blocked)
    goal_blocked = free.copy()
    goal_blocked[1, 2] = True
    with pytest.raises(ast.ScenarioFormatError, match=r"scenario 1 has its goal \(1, 2\) on an obstacle"):
        ast.read_scen(path, grid=goal_blocked)


def test_scen_against_a_grid_that_is_not_2d(tmp_path):
    """A 1-D 'map' is a bad input like any other: a package error, not a bare unpacking
    ValueError. (Bug: ``rows, cols = grid.shape`` raises 'not enough values to unpack'.)"""
    with pytest.raises(ast.AstarStudyError, match="2-D|shape"):
        ast.read_scen(scen(tmp_path, GOOD_SCEN), grid=np.zeros(6, dtype=bool))


@pytest.mark.parametrize("version", ["version 1", "version 1.0"])
def test_scen_valid_variants(tmp_path, version):
    """'version 1.0', CRLF, space-separated fields and directory prefixes (with / or \\)
    are all valid."""
    lines = [version, "0\tmaps/dao/m.map\t3\t2\t0\t0\t1\t0\t1", "1 maps\\x\\m.map 3 2 2 1 0 1 2.5"]
    path = scen(tmp_path, "\r\n".join(lines) + "\r\n")
    df = ast.read_scen(path, grid=np.zeros((2, 3), dtype=bool), map_name="m.map")
    assert df["map"].tolist() == ["m.map", "m.map"]
    assert df["start"].tolist() == [(0, 0), (1, 2)] and df["goal"].tolist() == [(0, 1), (1, 0)]
    assert df["optimal_length"].tolist() == [1.0, 2.5] and df["bucket"].tolist() == [0, 1]


# --- random_grid ------------------------------------------------------------------------


@pytest.mark.parametrize("density, message", [
    (-0.1, r"density must be in \[0, 1\], got -0.1"),
    (1.5, r"density must be in \[0, 1\], got 1.5"),
    (math.nan, r"density must be in \[0, 1\], got nan"),
    (math.inf, r"density must be in \[0, 1\], got inf"),
    ("dense", r"density must be a number in \[0, 1\], got 'dense'"),
    (None, r"density must be a number"),
])
def test_random_grid_bad_density(density, message):
    with pytest.raises(ast.AstarStudyError, match=message):
        ast.random_grid((5, 5), density, 0)


@pytest.mark.parametrize("shape, cls, message", [
    ((3,), ast.GridError, r"shape must be \(rows, cols\), got \(3,\)"),
    (3, ast.GridError, r"shape must be \(rows, cols\), got 3"),
    ((3, 3, 3), ast.GridError, r"shape must be \(rows, cols\)"),
    ((0, 3), ast.GridError, r"shape must be positive, got \(0, 3\)"),
    ((3, -1), ast.GridError, r"shape must be positive, got \(3, -1\)"),
    (None, ast.GridError, r"shape must be \(rows, cols\)"),
])
def test_random_grid_bad_shape(shape, cls, message):
    with pytest.raises(cls, match=message):
        ast.random_grid(shape, 0.1, 0)


@pytest.mark.parametrize("shape", [(2.5, 3), (3, 4.9), ("3", 4)])
def test_random_grid_non_integer_shape(shape):
    """(2.5, 3) is not a shape: a GridError, not a silent 2 x 3 map. (Bug: int() truncates
    floats and parses strings.)"""
    with pytest.raises(ast.GridError, match="shape"):
        ast.random_grid(shape, 0.1, 0)


@pytest.mark.parametrize("seed", [None, 1.0, "7", True, [1]])
def test_random_grid_bad_seed_type(seed):
    with pytest.raises(ast.AstarStudyError, match="seed must be an integer, got"):
        ast.random_grid((5, 5), 0.1, seed)


@pytest.mark.parametrize("block", [0, -2, 1.5, True, "3"])
def test_random_grid_bad_block(block):
    with pytest.raises(ast.AstarStudyError, match="block must be a positive integer"):
        ast.random_grid((5, 5), 0.1, 0, block=block)


@pytest.mark.parametrize("seed", [-1, -(2**40), np.int64(-3)])
def test_random_grid_negative_seed(seed):
    """numpy's default_rng rejects negative seeds with its own ValueError ('expected
    non-negative integer'); the package must say what is wrong itself. (Bug: the check
    lets negative integers through.)"""
    with pytest.raises(ast.AstarStudyError, match="seed"):
        ast.random_grid((5, 5), 0.1, seed)


@pytest.mark.parametrize("shape, density, start, goal, k, free", [
    ((1, 2), 1.0, None, None, 2, 0),
    ((3, 3), 1.0, None, None, 9, 7),
    ((3, 3), 0.95, (1, 1), (1, 1), 9, 8),
])
def test_random_grid_too_many_obstacles(shape, density, start, goal, k, free):
    with pytest.raises(ast.AstarStudyError, match=rf"asks for {k} obstacles, but only {free} cells are not start or goal"):
        ast.random_grid(shape, density, 0, start=start, goal=goal)


def test_random_grid_bad_endpoints_and_conventions():
    with pytest.raises(ast.EndpointError, match=r"start \(5, 5\) is outside the grid of shape \(3, 3\)"):
        ast.random_grid((3, 3), 0.1, 0, start=(5, 5))
    with pytest.raises(ast.EndpointError, match="goal must be a"):
        ast.random_grid((3, 3), 0.1, 0, goal="corner")
    with pytest.raises(ast.ConventionError, match="unknown conventions preset 'nope'"):
        ast.random_grid((3, 3), 0.1, 0, conventions="nope")


@pytest.mark.parametrize("preset", ["thesis", "movingai"])
def test_random_grid_unsolvable(preset):
    # 3 x 3 with 7 obstacles: every cell but start and goal is blocked
    with pytest.raises(ast.UnsolvableError, match=r"no solvable 3 x 3 map at density 0.78 from \(0, 0\) to \(2, 2\) in 5 draws \(seed 0\)"):
        ast.random_grid((3, 3), 0.78, 0, solvable=True, max_draws=5, conventions=preset)


def test_random_grid_unsolvable_only_without_corner_cutting():
    """A 2 x 2 map with the two other cells blocked is solvable by the corner-cutting
    diagonal (THESIS) and by nothing else (MOVINGAI)."""
    assert ast.random_grid((2, 2), 0.5, 0, solvable=True, conventions="thesis").draws == 1
    with pytest.raises(ast.UnsolvableError, match="in 3 draws"):
        ast.random_grid((2, 2), 0.5, 0, solvable=True, conventions="movingai", max_draws=3)


@pytest.mark.parametrize("max_draws", [2.5, "3", None])
def test_random_grid_bad_max_draws(max_draws):
    """max_draws must be a positive integer; a float or string is a package error, not a
    TypeError from range(). (Bug: not validated.)"""
    with pytest.raises(ast.AstarStudyError, match="max_draws"):
        ast.random_grid((3, 3), 0.1, 0, solvable=True, max_draws=max_draws)


def test_random_free_cell_of_a_full_grid():
    with pytest.raises(ast.EndpointError, match="the grid has no free cell"):
        ast.random_free_cell(np.ones((2, 2)), np.random.default_rng(0))


def test_reachable_validates_like_search():
    with pytest.raises(ast.EndpointError, match=r"start \(0, 0\) is an obstacle"):
        ast.reachable(np.ones((2, 2)), (0, 0), (1, 1))
    with pytest.raises(ast.GridError, match="must be 2-D"):
        ast.reachable([0, 0], (0, 0), (0, 1))


# --- nothing crashes: every bad input above is caught before the kernels ------------------


def test_many_bad_inputs_in_one_process():
    """Run a batch of bad calls back to back and then a good one: the interpreter is alive
    and the kernel still answers correctly (no out-of-bounds write reached Numba)."""
    bad_calls = [
        lambda: ast.search(GRID, (99, 99), (0, 0)),
        lambda: ast.search(GRID, (0, 0), (-1, -1)),
        lambda: ast.search(GRID, (0, 0), (0, 4)),
        lambda: ast.search(GRID, (1, 1), (0, 0)),
        lambda: ast.search(np.zeros((1, 0)), (0, 0), (0, 0)),
    ]
    for call in bad_calls:
        with pytest.raises(ast.AstarStudyError):
            call()
    res = ast.search(GRID, (0, 0), (2, 3), "astar", "movingai")
    # (0,0) -> (0,1) -> (0,2) -> (1,3) -> (2,3): the diagonals past (1,1) are cut corners
    assert res.found and res.cost == pytest.approx(3 + math.sqrt(2))


@pytest.mark.parametrize("weight", [True, "2", b"1"])
def test_weight_must_be_a_number_not_bool_or_text(weight):
    grid = np.zeros((3, 3), bool)
    with pytest.raises(ast.AlgorithmError, match="weight must be a number"):
        ast.search(grid, (0, 0), (2, 2), "weighted_astar", weight=weight)


@pytest.mark.parametrize("cell", [{0, 1}, {"r": 0, "c": 1}, "01"])
def test_endpoint_must_be_an_ordered_pair(cell):
    grid = np.zeros((3, 3), bool)
    with pytest.raises(ast.EndpointError, match="pair of integers"):
        ast.search(grid, cell, (2, 2))


def test_map_with_trailing_blank_lines(tmp_path):
    p = tmp_path / "m.map"
    p.write_text("type octile\nheight 2\nwidth 3\nmap\n..@\n...\n   \n\n")
    assert ast.read_map(p).tolist() == [[False, False, True], [False, False, False]]


@pytest.mark.parametrize("name", ["penalty", "optimal", "Weight", "cost"])
def test_unknown_option_names_the_options(name):
    """A misspelt option is an AlgorithmError that lists the options, in search and in
    the batch alike (not Python's TypeError, and never silently ignored)."""
    with pytest.raises(ast.AlgorithmError, match=f"unknown option '{name}'; the options "
                       "are optimal_child, compare"):
        search(algorithm="modified_astar", **{name: 1})
    with pytest.raises(ast.AlgorithmError, match=f"unknown option '{name}'"):
        ast.search_many(np.zeros((3, 3), bool), [(0, 0)], [(2, 2)], "modified_astar",
                        **{name: 1})


def test_option_defaults_name_every_option_of_the_table():
    """OPTIONS (the defaults of search's **options) names exactly the options the
    algorithms' rows accept, the weight aside."""
    from astar_study import algorithms as A

    assert set(A.OPTIONS) == set(A.PARENT_OPTIONS + A.PENALTY_OPTIONS + A.COMMON_OPTIONS)
