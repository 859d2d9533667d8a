"""Moving AI cases shared by the JPS and Theta* tests."""

import numpy as np

import astar_study as ast


def load(name):
    """A map of data/movingai and its scenarios (checked against the map)."""
    grid = ast.read_map(ast.data_path(f"movingai/{name}.map"))
    scen = ast.read_scen(ast.data_path(f"movingai/{name}.map.scen"), grid)
    return grid, scen


def spread(scen, k):
    """k scenarios evenly spaced over the file sorted by bucket (short to long)."""
    scen = scen.sort_values("bucket", kind="stable").reset_index(drop=True)
    idx = np.unique(np.linspace(0, len(scen) - 1, k).round().astype(int))
    return scen.iloc[idx]
