"""Obstacle maps: seeded random grids and the map formats the package reads."""

from .grids import RandomGrid, data_path, random_free_cell, random_grid, reachable
from .images import read_image_map
from .movingai import read_map, read_scen
from .ros import RosMap, read_ros_map, write_ros_map

__all__ = ["RandomGrid", "RosMap", "data_path", "random_free_cell", "random_grid",
           "reachable", "read_image_map", "read_map", "read_ros_map", "read_scen",
           "write_ros_map"]
