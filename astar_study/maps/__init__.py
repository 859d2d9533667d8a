"""Obstacle maps: seeded random grids, the map formats the package reads (Moving AI, ROS
``map_server``, images) and the costmaps built on them (inflation, Nav2 cost layers)."""

from .costmap import (
    clearance,
    combine_layers,
    costs_from_layer,
    inflate,
    inflation_layer,
    mask_layer,
)
from .grids import RandomGrid, data_path, random_free_cell, random_grid, reachable
from .images import read_image_map
from .movingai import read_map, read_scen
from .ros import RosMap, read_ros_map, write_ros_map

__all__ = ["RandomGrid", "RosMap", "clearance", "combine_layers", "costs_from_layer",
           "data_path", "inflate", "inflation_layer", "mask_layer", "random_free_cell",
           "random_grid", "reachable", "read_image_map", "read_map", "read_ros_map",
           "read_scen", "write_ros_map"]
