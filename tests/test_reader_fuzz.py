"""Mutated Moving AI files: reading either succeeds on a still-valid file or raises the
package's format error, never anything else."""

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import astar_study as ast

MAP = ast.data_path("movingai", "arena.map").read_bytes()
# A short scenario file: the header and the first 20 scenarios.
SCEN = b"".join(ast.data_path("movingai", "arena.map.scen").read_bytes().splitlines(True)[:21])


@st.composite
def mutated(draw, data):
    out = bytearray(data)
    for _ in range(draw(st.integers(1, 3))):
        kind = draw(st.sampled_from(["cut", "duplicate", "flip", "delete"]))
        i = draw(st.integers(0, max(0, len(out) - 1)))
        if kind == "cut":
            out = out[:i]
        elif kind == "duplicate":
            j = draw(st.integers(i, min(len(out), i + 200)))
            out = out[:j] + out[i:j] + out[j:]
        elif kind == "flip" and out:
            out[i] ^= 1 << draw(st.integers(0, 7))
        elif kind == "delete" and out:
            out = out[:i] + out[i + 1:]
    return bytes(out)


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
