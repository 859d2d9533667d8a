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
    MapFormatError,
    ScenarioFormatError,
    SearchError,
    UnsolvableError,
)
from .maps.grids import RandomGrid, data_path, random_free_cell, random_grid, reachable
from .maps.movingai import read_map, read_scen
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
    "MOVINGAI",
    "MapFormatError",
    "PRESETS",
    "RandomGrid",
    "ScenarioFormatError",
    "SearchError",
    "SearchResult",
    "THESIS",
    "UnsolvableError",
    "data_path",
    "random_free_cell",
    "random_grid",
    "reachable",
    "read_map",
    "read_scen",
    "search",
    "search_many",
    "time_query",
]
