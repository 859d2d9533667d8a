"""Obstacle maps: seeded random grids and the map formats the package reads."""

from .grids import RandomGrid, data_path, random_free_cell, random_grid, reachable
from .movingai import read_map, read_scen

__all__ = ["RandomGrid", "data_path", "random_free_cell", "random_grid", "reachable",
           "read_map", "read_scen"]
