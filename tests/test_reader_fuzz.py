"""Mutated Moving AI files: reading either succeeds on a still-valid file or raises the
package's format error, never anything else."""

import numpy as np
from hypothesis import HealthCheck, given, settings

import astar_study as ast
from mutations import mutated

MAP = ast.data_path("movingai", "arena.map").read_bytes()
# A short scenario file: the header and the first 20 scenarios.
SCEN = b"".join(ast.data_path("movingai", "arena.map.scen").read_bytes().splitlines(True)[:21])


SETTINGS = settings(max_examples=150, deadline=None,
                    suppress_health_check=[HealthCheck.function_scoped_fixture])


@SETTINGS
@given(mutated(MAP))
def test_mutated_map(tmp_path, data):
    path = tmp_path / "m.map"
    path.write_bytes(data)
    try:
        grid = ast.read_map(path)
    except ast.MapFormatError:
        return
    # still valid: the header's size, a bool grid
    lines = data.decode("ascii").replace("\r\n", "\n").split("\n")
    assert grid.dtype == bool
    assert grid.shape == (int(lines[1].split()[1]), int(lines[2].split()[1]))


@SETTINGS
@given(mutated(SCEN))
def test_mutated_scen(tmp_path, data):
    path = tmp_path / "s.scen"
    path.write_bytes(data)
    grid = ast.read_map(ast.data_path("movingai", "arena.map"))
    try:
        df = ast.read_scen(path, grid=grid, map_name="arena.map")
    except ast.ScenarioFormatError:
        return
    assert (df["map"] == "arena.map").all()
    assert not grid[df.start_row, df.start_col].any()
    assert not grid[df.goal_row, df.goal_col].any()
    assert np.isfinite(df.optimal_length).all()
