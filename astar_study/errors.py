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
    """A Moving AI ``.map`` file is malformed."""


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


class CostError(AstarStudyError):
    """A ``costs`` array is not a valid costmap for its grid (shape, NaN, a cost <= 0 on
    a free cell, not numeric), or an algorithm cannot run on the costs given."""
