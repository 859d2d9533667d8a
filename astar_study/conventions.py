"""Search conventions: connectivity, step cost, heuristic, corner rule, goal test, ties,
and how a costmap prices a move.

The thesis and the Moving AI benchmark disagree on almost every one of these, and every
count the thesis reports depends on them, so they are explicit values, never globals.

References
----------
Thesis §2.4 and §4.3 (8 neighbours, unit steps, Manhattan h, corner cutting, goal on
generation); N. Sturtevant, "Benchmarks for Grid-Based Pathfinding", IEEE TCIAIG 4(2), 2012
(octile costs, no corner cutting).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from enum import IntEnum

import numpy as np

from .errors import ConventionError


class StepCost(IntEnum):
    UNIT = 0  # every move costs 1, diagonals too (the thesis)
    OCTILE = 1  # straight 1, diagonal sqrt(2) (Moving AI)


class Heuristic(IntEnum):
    ZERO = 0
    MANHATTAN = 1  # not admissible for 8-connected moves: it overestimates diagonals
    EUCLIDEAN = 2
    OCTILE = 3  # exact on an empty 8-connected grid with octile costs
    CHEBYSHEV = 4  # exact on an empty 8-connected grid with unit costs


class CornerRule(IntEnum):
    ALLOWED = 0  # a diagonal into any free cell, even between two obstacles (thesis §4.3)
    IF_ONE_FREE = 1  # at least one of the two orthogonal cells passed must be free
    NEVER = 2  # both orthogonal cells must be free (Moving AI)


class GoalTest(IntEnum):
    GENERATE = 0  # stop when the goal is generated as a child (thesis §4.3 step 3)
    EXPAND = 1  # stop when the goal is popped (needed for optimality)


class TieBreak(IntEnum):
    FIFO = 0  # equal f: first pushed first (a stable sort of an appended list)
    LIFO = 1  # equal f: last pushed first
    LARGER_G = 2  # equal f: larger g first, then FIFO
    SMALLER_H = 3  # equal f: smaller h first, then FIFO


class CostRule(IntEnum):
    """The cell cost a move pays on a costmap (``search(..., costs=...)``), times its
    step cost."""

    ENTERED = 0  # the cell entered (pyastar2d, tcod)
    MEAN = 1  # the mean of the cell left and the cell entered (scikit-image MCP_Geometric)


_ENUMS = {
    "step_cost": StepCost,
    "heuristic": Heuristic,
    "corner_cutting": CornerRule,
    "goal_test": GoalTest,
    "tie_break": TieBreak,
    "cost_rule": CostRule,
}


def _names(enum) -> list[str]:
    return [m.name.lower() for m in enum]


@dataclass(frozen=True)
class Conventions:
    """The rules of one grid search.

    Parameters
    ----------
    connectivity : {8, 4}
        Neighbours of a cell: the 4 orthogonal ones, or those plus the 4 diagonal ones.
    step_cost : {"unit", "octile"}
        ``"unit"``: every move costs 1 (the thesis); ``"octile"``: diagonals cost sqrt(2).
    heuristic : {"manhattan", "euclidean", "octile", "chebyshev", "zero"}
        Estimate h(n) of the remaining cost. Manhattan is the thesis's choice; it is not
        admissible with diagonal moves.
    corner_cutting : {"allowed", "if_one_free", "never"}
        When a diagonal move is legal: into any free cell; only if at least one of the two
        orthogonal cells it passes is free; only if both are free.
    goal_test : {"generate", "expand"}
        Stop when the goal is first generated as a child (thesis), or when it is popped.
    tie_break : {"fifo", "lifo", "larger_g", "smaller_h"}
        Order among open-list entries of equal f. Every rule is deterministic.
    cost_rule : {"entered", "mean"}
        With a costmap (``search(..., costs=...)``), the cell cost a move pays, times its
        step cost: the cell entered (default, as pyastar2d and tcod), or the mean of the
        cell left and the cell entered (as scikit-image's ``MCP_Geometric``). Without
        costs it has no effect. Not part of :meth:`codes` (the kernels get it with the
        costmap).

    Examples
    --------
    >>> import astar_study as ast
    >>> ast.THESIS.replace(heuristic="chebyshev").heuristic
    'chebyshev'
    """

    connectivity: int = 8
    step_cost: str = "unit"
    heuristic: str = "manhattan"
    corner_cutting: str = "allowed"
    goal_test: str = "generate"
    tie_break: str = "fifo"
    cost_rule: str = "entered"

    def __post_init__(self):
        c = self.connectivity
        if isinstance(c, bool) or not isinstance(c, (int, float, np.integer, np.floating)) \
                or c not in (4, 8):
            raise ConventionError(f"connectivity must be 4 or 8, got {c!r}")
        object.__setattr__(self, "connectivity", int(c))  # a plain int, hashable, exact
        for field, enum in _ENUMS.items():
            value = getattr(self, field)
            if not isinstance(value, str) or value.lower() not in _names(enum):
                raise ConventionError(
                    f"unknown {field} {value!r}; choose one of {_names(enum)}"
                )
            object.__setattr__(self, field, value.lower())
        # The codes, once: search() asks for them on every call, and the enum lookups
        # would cost more than a small search's validation.
        object.__setattr__(self, "_codes", (
            self.connectivity,
            int(StepCost[self.step_cost.upper()]),
            int(Heuristic[self.heuristic.upper()]),
            int(CornerRule[self.corner_cutting.upper()]),
            int(GoalTest[self.goal_test.upper()]),
            int(TieBreak[self.tie_break.upper()]),
        ))

    def replace(self, **changes) -> Conventions:
        """Return a copy with some fields changed (validated like the constructor)."""
        try:
            return dataclasses.replace(self, **changes)
        except TypeError as exc:  # an unknown field name
            fields = [f.name for f in dataclasses.fields(self)]
            raise ConventionError(f"{exc}; Conventions fields are {fields}") from None

    def codes(self) -> tuple[int, int, int, int, int, int]:
        """The integer codes the kernels take, in the kernels' argument order (every
        field but ``cost_rule``, which they get with a costmap)."""
        return self._codes


#: The thesis: 8 neighbours, unit steps, Manhattan h, corners cut, goal on generation.
#: FIFO ties: the thesis "ranks the nodes in the open list" after appending the new ones,
#: which a stable sort turns into first-in-first-out among equal f.
THESIS = Conventions()

#: The Moving AI benchmark: octile costs and heuristic, no corner cutting, goal on
#: expansion, ties toward larger g (the usual choice: it reaches the goal sooner).
MOVINGAI = Conventions(
    connectivity=8,
    step_cost="octile",
    heuristic="octile",
    corner_cutting="never",
    goal_test="expand",
    tie_break="larger_g",
)

#: The presets by the names every ``conventions=`` argument takes.
PRESETS = {"thesis": THESIS, "movingai": MOVINGAI}


def as_conventions(conventions) -> Conventions:
    """Accept a preset name or a :class:`Conventions` value."""
    if isinstance(conventions, Conventions):
        return conventions
    if isinstance(conventions, str):
        try:
            return PRESETS[conventions.lower()]
        except KeyError:
            raise ConventionError(
                f"unknown conventions preset {conventions!r}; choose one of "
                f"{sorted(PRESETS)} or pass astar_study.Conventions(...)"
            ) from None
    raise ConventionError(
        f"conventions must be a preset name or a Conventions value, got "
        f"{type(conventions).__name__}"
    )
