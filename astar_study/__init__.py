"""astar_study: Numba grid path-planning kernels that reproduce and audit the thesis
"Improved A* Search Algorithm for Path Planning of Mobile Robots".

>>> import astar_study as ast
>>> res = ast.search(grid, start, goal, algorithm="modified_astar", conventions="thesis")
"""

from .batch import BatchResult, search_many, time_query
from .conventions import MOVINGAI, PRESETS, THESIS, Conventions
from .errors import (
    AlgorithmError,
    AstarStudyError,
    ConventionError,
    CostError,
    DataNotFoundError,
    EndpointError,
    GridError,
    ImageTooLargeError,
    MapFormatError,
    MapImageError,
    OutsideMapError,
    RosMapError,
    ScenarioFormatError,
    SearchError,
    UnsolvableError,
)
from .maps.grids import RandomGrid, data_path, random_free_cell, random_grid, reachable
from .maps.images import read_image_map
from .maps.movingai import read_map, read_scen
from .maps.ros import RosMap, read_ros_map, write_ros_map
from .results import SearchResult
from .search import ALGORITHMS, search
from .study.experiment import (
    AlgorithmSpec,
    Instance,
    random_instances,
    run_experiment,
    summarize,
)
from .study.scenarios import run_scenarios
from .warmup import warmup

__version__ = "0.1.0"

from .study import paper  # noqa: E402  (the thesis's numbers as data)
from .study.outputs import OutputDirs, fast_mode, output_dirs, save_figure, write_results

__all__ = [
    "AlgorithmSpec",
    "Instance",
    "paper",
    "OutputDirs",
    "fast_mode",
    "output_dirs",
    "save_figure",
    "random_instances",
    "run_experiment",
    "run_scenarios",
    "summarize",
    "write_results",
    "ALGORITHMS",
    "AlgorithmError",
    "AstarStudyError",
    "BatchResult",
    "ConventionError",
    "CostError",
    "DataNotFoundError",
    "Conventions",
    "EndpointError",
    "GridError",
    "ImageTooLargeError",
    "MOVINGAI",
    "MapFormatError",
    "MapImageError",
    "OutsideMapError",
    "PRESETS",
    "RandomGrid",
    "RosMap",
    "RosMapError",
    "ScenarioFormatError",
    "SearchError",
    "SearchResult",
    "THESIS",
    "UnsolvableError",
    "data_path",
    "random_free_cell",
    "random_grid",
    "reachable",
    "read_image_map",
    "read_map",
    "read_ros_map",
    "read_scen",
    "search",
    "search_many",
    "time_query",
    "warmup",
    "write_ros_map",
]

# --- costmaps: inflation, clearance, Nav2 cost layers ---
from .errors import CostmapError  # noqa: E402
from .maps.costmap import (  # noqa: E402
    FREE_SPACE,
    INSCRIBED_INFLATED_OBSTACLE,
    LETHAL_OBSTACLE,
    MAX_NON_OBSTACLE,
    NO_INFORMATION,
    clearance,
    combine_layers,
    costs_from_layer,
    inflate,
    inflation_layer,
    mask_layer,
)

__all__ += [
    "CostmapError",
    "FREE_SPACE",
    "INSCRIBED_INFLATED_OBSTACLE",
    "LETHAL_OBSTACLE",
    "MAX_NON_OBSTACLE",
    "NO_INFORMATION",
    "clearance",
    "combine_layers",
    "costs_from_layer",
    "inflate",
    "inflation_layer",
    "mask_layer",
]

# --- replanning: D* Lite and LPA* ---
from .errors import ReplanningError  # noqa: E402
from .replanning import DStarLite, LPAStar  # noqa: E402

__all__ += ["DStarLite", "LPAStar", "ReplanningError"]

# --- the robot's loop: navigation in unknown terrain, path smoothing ---
from .errors import NavigationError, PathError  # noqa: E402
from .navigation import GRID_PLANNERS, PLANNERS, NavigationResult, navigate  # noqa: E402
from .smoothing import path_length, smooth  # noqa: E402
from .study.outputs import save_animation  # noqa: E402

__all__ += [
    "GRID_PLANNERS",
    "NavigationError",
    "NavigationResult",
    "PLANNERS",
    "PathError",
    "navigate",
    "path_length",
    "save_animation",
    "smooth",
]
