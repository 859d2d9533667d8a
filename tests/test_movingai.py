"""The Moving AI benchmark: readers, and A* against the published optimal lengths.

Malformed files are in test_errors.py. Measured: the whole optimal-length sweep (every
arena scenario, and 200-360 scenarios spread over the buckets of each 512 x 512 / 256 x 256
map) takes about 10 s on a 2-core machine, so it is not marked slow.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import astar_study as ast
from invariants import check_result

MAPS = ["arena", "8room_000", "maze512-1-0", "random512-20-0", "Berlin_0_256"]
SHAPES = {
    "arena": (49, 49),
    "8room_000": (512, 512),
    "maze512-1-0": (512, 512),
    "random512-20-0": (512, 512),
    "Berlin_0_256": (256, 256),
}
MIN_SCENARIOS = 200


@pytest.fixture(scope="module", params=MAPS)
def benchmark(request):
    name = request.param
    grid = ast.read_map(ast.data_path("movingai", f"{name}.map"))
    scen = ast.read_scen(
        ast.data_path("movingai", f"{name}.map.scen"), grid=grid, map_name=f"{name}.map"
    )
    return name, grid, scen


def spread_over_buckets(scen, at_least=MIN_SCENARIOS):
    """At least ``at_least`` scenarios, from buckets evenly spread over all of them (the
    first and the last bucket included), the same number from each chosen bucket."""
    buckets = np.sort(scen["bucket"].unique())
    spread = np.linspace(0, len(buckets) - 1, min(len(buckets), at_least))
    chosen = buckets[np.unique(spread.round().astype(int))]
    per_bucket = math.ceil(at_least / len(chosen))
    picked = scen[scen["bucket"].isin(chosen)].groupby("bucket").head(per_bucket)
    return picked


def test_data_files_are_there():
    for name in MAPS:
        assert ast.data_path("movingai", f"{name}.map").is_file()
        assert ast.data_path("movingai", f"{name}.map.scen").is_file()
    assert ast.data_path("movingai", "SOURCE.md").is_file()


def test_read_map_shapes_and_terrain(benchmark):
    name, grid, scen = benchmark
    assert grid.shape == SHAPES[name] and grid.dtype == bool
    assert 0 < grid.sum() < grid.size
    assert (scen["map_height"] == grid.shape[0]).all()
    assert (scen["map_width"] == grid.shape[1]).all()


def test_read_map_cells_match_the_text(benchmark):
    """Every cell read as obstacle exactly where the text has @, O, T or W."""
    name, grid, _ = benchmark
    text = ast.data_path("movingai", f"{name}.map").read_bytes().decode("ascii")
    rows = text.replace("\r\n", "\n").split("\n")[4 : 4 + grid.shape[0]]
    want = np.array([[ch in "@OTW" for ch in row] for row in rows], dtype=bool)
    assert np.array_equal(grid, want)


def test_read_scen_columns(benchmark):
    name, grid, scen = benchmark
    for col in ["bucket", "map", "map_width", "map_height", "start_row", "start_col",
                "goal_row", "goal_col", "optimal_length", "start", "goal"]:
        assert col in scen.columns, col
    assert (scen["map"] == f"{name}.map").all()  # directory prefixes stripped
    assert scen["bucket"].is_monotonic_increasing
    assert (scen["optimal_length"] >= 0).all()
    first = scen.iloc[0]
    assert first["start"] == (first["start_row"], first["start_col"])
    assert first["goal"] == (first["goal_row"], first["goal_col"])
    assert not grid[scen["start_row"], scen["start_col"]].any()
    assert not grid[scen["goal_row"], scen["goal_col"]].any()


def test_read_scen_swaps_x_and_y():
    """The file stores x (column) before y (row); the reader gives (row, col)."""
    path = ast.data_path("movingai", "arena.map.scen")
    first = path.read_text().splitlines()[1].split("\t")
    scen = ast.read_scen(path)
    sx, sy, gx, gy = (int(v) for v in first[4:8])
    assert scen.iloc[0]["start"] == (sy, sx) and scen.iloc[0]["goal"] == (gy, gx)
    assert scen.iloc[0]["optimal_length"] == float(first[8])


def test_berlin_map_has_crlf_and_reads_like_lf(tmp_path):
    raw = ast.data_path("movingai", "Berlin_0_256.map").read_bytes()
    assert b"\r\n" in raw
    lf = tmp_path / "berlin_lf.map"
    lf.write_bytes(raw.replace(b"\r\n", b"\n"))
    crlf = ast.read_map(ast.data_path("movingai", "Berlin_0_256.map"))
    assert np.array_equal(crlf, ast.read_map(lf))


def test_astar_matches_optimal_lengths(benchmark):
    """MOVINGAI conventions: astar's cost equals the published optimal length (relative
    tolerance 1e-5: the files print 6 to 8 significant digits). Every arena scenario;
    at least 200 spread over the buckets of every other map."""
    name, grid, scen = benchmark
    picked = scen if name == "arena" else spread_over_buckets(scen)
    if name != "arena":
        assert len(picked) >= MIN_SCENARIOS
        assert picked["bucket"].min() == scen["bucket"].min()
        assert picked["bucket"].max() == scen["bucket"].max()
    bad = []
    for row in picked.itertuples():
        res = ast.search(grid, row.start, row.goal, "astar", ast.MOVINGAI)
        if not (res.found and math.isclose(res.cost, row.optimal_length, rel_tol=1e-5)):
            bad.append((row.Index, row.bucket, row.start, row.goal, res.cost, row.optimal_length))
    assert not bad, f"{len(bad)} of {len(picked)} scenarios off, first: {bad[:3]}"


def test_arena_every_scenario_all_optimal_algorithms_and_invariants():
    grid = ast.read_map(ast.data_path("movingai", "arena.map"))
    scen = ast.read_scen(ast.data_path("movingai", "arena.map.scen"), grid=grid)
    for row in scen.itertuples():
        for algorithm in ("astar", "dijkstra"):
            res = ast.search(grid, row.start, row.goal, algorithm, ast.MOVINGAI)
            assert math.isclose(res.cost, row.optimal_length, rel_tol=1e-5), (algorithm, row)
            check_result(res, grid, row.start, row.goal, ast.MOVINGAI)  # lengths are rounded


def test_read_scen_without_scenarios(tmp_path):
    """A version line and nothing else is a valid, empty scenario file, with or without
    a map to check against. (Bug: with grid=..., the empty object-dtype columns are used
    as indices and numpy raises IndexError.)"""
    path = tmp_path / "empty.scen"
    path.write_text("version 1\n")
    for kw in ({}, {"map_name": "m.map"}, {"grid": np.zeros((2, 3), dtype=bool)}):
        df = ast.read_scen(path, **kw)
        assert len(df) == 0, kw
        assert {"bucket", "start", "goal", "optimal_length"} <= set(df.columns), kw
