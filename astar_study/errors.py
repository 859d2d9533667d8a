"""Exceptions of the package.

Every error that bad input can cause is a subclass of :class:`AstarStudyError`, which is
itself a :class:`ValueError`, so ``except ValueError`` catches them all.
"""


class AstarStudyError(ValueError):
    """Base class of every input error raised by ``astar_study``."""


class GridError(AstarStudyError):
    """The grid is not a non-empty 2-D array convertible to bool."""


class EndpointError(AstarStudyError):
    """A start or goal cell lies outside the grid or on an obstacle."""


class AlgorithmError(AstarStudyError):
    """Unknown algorithm, or an option that does not apply to / is invalid for it."""


class ConventionError(AstarStudyError):
    """Unknown convention preset or field value."""


class MapFormatError(AstarStudyError):
    """A map file is malformed: a Moving AI ``.map``, or (through the subclasses below)
    a ROS map or an image map."""


class ScenarioFormatError(AstarStudyError):
    """A Moving AI ``.scen`` file is malformed or disagrees with its map."""


class UnsolvableError(AstarStudyError):
    """No solvable random map was drawn within the allowed number of draws."""


class TraceError(AstarStudyError):
    """A drawing or table needs ``result.trace``, but the search ran without a trace."""


class SearchError(AstarStudyError):
    """The search itself went wrong (not an input error); see the message.

    ``trace`` holds the event log up to the failure when the search was traced, else None.
    """

    def __init__(self, message: str, trace=None):
        super().__init__(message)
        self.trace = trace


class DataNotFoundError(AstarStudyError, FileNotFoundError):
    """The repository's ``data/`` folder, or a file in it, cannot be found: run from a
    clone of the repository or set ``ASTAR_STUDY_DATA`` to its ``data/`` folder."""


class CostmapError(AstarStudyError):
    """A costmap argument is invalid: a negative or non-finite radius, a resolution that is
    not positive, a cost layer outside 0..255, a ROS occupancy mask outside -1..100, layers
    of different shapes, or an unknown policy."""


class RosMapError(MapFormatError):
    """A ROS ``map_server`` map is malformed or unsafe: its YAML file is unreadable, not a
    mapping, refused by the safe loader, or has a missing or invalid field; or an
    occupancy array given to the writer is not one it can store."""


class MapImageError(MapFormatError):
    """An image map (a ROS map's image, or one for ``read_image_map``) is missing,
    unreadable or corrupt, or has a pixel format that the reading cannot take."""


class ImageTooLargeError(MapImageError):
    """An image's header declares more pixels than the reader's limit (a possible
    decompression bomb); it is refused before any pixel is decoded."""


class OutsideMapError(AstarStudyError):
    """A world point, or a cell, lies outside the map."""


class CostError(AstarStudyError):
    """A ``costs`` array is not a valid costmap for its grid (shape, NaN, a cost <= 0 on
    a free cell, not numeric), or an algorithm cannot run on the costs given."""


class ReplanningError(AstarStudyError):
    """A replanner (:class:`~astar_study.DStarLite`, :class:`~astar_study.LPAStar`) got
    input it cannot take: an inconsistent heuristic, an update of cells outside the map
    or of the robot's own cell to an obstacle, a cost below its floor, or an illegal
    move."""


class PathError(AstarStudyError):
    """A path given as input is not a path of the grid: not a (k, 2) array of integer
    cells, a cell on an obstacle, or a step that is not a legal move."""


class NavigationError(AstarStudyError):
    """An argument of :func:`astar_study.navigate` is invalid: a negative or non-integer
    sensor radius or ``max_steps``, a ``known`` map of the wrong shape, or a planner that
    cannot be followed move by move."""
