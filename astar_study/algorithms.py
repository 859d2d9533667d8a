"""The algorithms: one table that :func:`astar_study.search`, the docs and the explorer read.

Every best-first algorithm is one priority formula with its own coefficients::

    f(Y) = g_coef * g(Y) + w * (h(Y) + hp_coef * h(X)) + V

where X is the cell being expanded (Y's parent for this entry), w the weight (1 unless the
algorithm takes one) and V the modified A*'s penalty (thesis §4.4). A row of
:data:`TABLE` gives those coefficients and what the algorithm forces on the conventions
(Dijkstra and BFS ignore the heuristic; BFS also the tie rule and the step costs, in its
priority). JPS and the two Theta* variants are families of their own, with kernels of
their own; their rows say which options they take.

=================  ==========  ======  =======  ======  =======  =========  =====  =====
algorithm          family      g_coef  hp_coef  weight  penalty  heuristic  ties   unit
=================  ==========  ======  =======  ======  =======  =========  =====  =====
astar              best_first  1       0        --      --       --         --     --
dijkstra           best_first  1       0        --      --       zero       --     --
bfs                best_first  1       0        --      --       zero       fifo   yes
greedy             best_first  0       0        --      --       --         --     --
weighted_astar     best_first  1       0        w       --       --         --     --
improved_astar     best_first  1       1        w       --       --         --     --
modified_astar     best_first  1       1        w       V        --         --     --
jps                jps         1       0        --      --       --         --     --
theta_star         theta       1       0        --      --       euclidean  --     --
lazy_theta_star    theta       1       0        --      --       euclidean  --     --
=================  ==========  ======  =======  ======  =======  =========  =====  =====

("--": none, or the conventions' own.) The Theta* rows' forced heuristic is what their
kernels use and report; they do not read it from here.

Examples
--------
>>> from astar_study.algorithms import TABLE
>>> TABLE["improved_astar"].hp_coef, TABLE["bfs"].tie_break
(1.0, 'fifo')
>>> [a.name for a in TABLE.values() if a.weighted]
['weighted_astar', 'improved_astar', 'modified_astar']
"""

from __future__ import annotations

from dataclasses import dataclass

#: The families, each with its own kernel: the best-first core
#: (:func:`astar_study.kernels.best_first`), Jump Point Search and Theta*.
FAMILIES = ("best_first", "jps", "theta")

#: Options of :func:`astar_study.search` every algorithm accepts. ``compare`` and
#: ``reopen`` change only the best-first family; the others accept and ignore them (the
#: explorer passes them for every algorithm).
COMMON_OPTIONS = ("compare", "reopen")
#: Options of the algorithms that take a weight.
WEIGHT_OPTIONS = ("weight",)
#: Options of the algorithms whose priority holds the parent's h (hp_coef > 0): the factor
#: on their hp_coef, so f = g + w (h(Y) + parent_weight * hp_coef * h(X)).
PARENT_OPTIONS = ("parent_weight",)
#: Options of the algorithms with the penalty V.
PENALTY_OPTIONS = ("optimal_child", "penalty_on_update", "penalty_scale")
#: The defaults of the options above but the weight: the keyword ``**options`` of
#: :func:`astar_study.search`, :func:`~astar_study.search_many` and the plans behind them.
OPTIONS = {"optimal_child": "min_h", "compare": "g", "reopen": True,
           "penalty_on_update": False, "penalty_scale": 1.0, "parent_weight": 1.0}


@dataclass(frozen=True)
class Algorithm:
    """One row of :data:`TABLE`.

    Attributes
    ----------
    name : str
        As :func:`astar_study.search` takes it.
    family : {"best_first", "jps", "theta"}
        Which kernel runs it (:data:`FAMILIES`).
    g_coef : float
        Coefficient of g(Y) in the priority.
    hp_coef : float
        Coefficient of the parent's h, h(X), inside the weighted term.
    weighted : bool
        Whether it takes ``weight`` (w); the others run with w = 1 and refuse another.
    penalty : bool
        Whether it adds the penalty V (the modified A*, thesis §4.4-4.5), and so takes the
        penalty options.
    heuristic : str or None
        The heuristic it forces whatever the conventions say (a :class:`Conventions`
        heuristic name), or None.
    tie_break : str or None
        The tie rule it forces, or None.
    unit_priority : bool
        Whether its priority counts every move as 1 whatever the step cost (the reported
        cost still uses the conventions' step costs).
    summary : str
        One line for tables and menus.
    """

    name: str
    family: str
    g_coef: float = 1.0
    hp_coef: float = 0.0
    weighted: bool = False
    penalty: bool = False
    heuristic: str | None = None
    tie_break: str | None = None
    unit_priority: bool = False
    summary: str = ""

    @property
    def options(self) -> tuple:
        """The options of :func:`astar_study.search` that change this algorithm's search,
        in the order search() lists them."""
        own = WEIGHT_OPTIONS if self.weighted else ()
        own += PARENT_OPTIONS if self.hp_coef else ()
        own += PENALTY_OPTIONS if self.penalty else ()
        return own + (COMMON_OPTIONS if self.family == "best_first" else ())


def _rows(*algorithms: Algorithm) -> dict:
    return {a.name: a for a in algorithms}


#: name -> :class:`Algorithm`, in the order of :data:`astar_study.ALGORITHMS`.
TABLE = _rows(
    Algorithm("astar", "best_first", summary="A*: f = g + h"),
    Algorithm("dijkstra", "best_first", heuristic="zero", summary="Dijkstra: f = g"),
    Algorithm("bfs", "best_first", heuristic="zero", tie_break="fifo", unit_priority=True,
              summary="breadth-first: f = moves so far, first in first out"),
    Algorithm("greedy", "best_first", g_coef=0.0, summary="greedy best-first: f = h"),
    Algorithm("weighted_astar", "best_first", weighted=True,
              summary="weighted A*: f = g + w h"),
    Algorithm("improved_astar", "best_first", hp_coef=1.0, weighted=True,
              summary="the thesis's previous improved A*: f = g + w (h + h(parent))"),
    Algorithm("modified_astar", "best_first", hp_coef=1.0, weighted=True, penalty=True,
              summary="the thesis's modified A*: improved A* plus the penalty V"),
    Algorithm("jps", "jps", summary="Jump Point Search (8 neighbours, octile costs)"),
    Algorithm("theta_star", "theta", heuristic="euclidean",
              summary="Theta*: any-angle paths through line of sight"),
    Algorithm("lazy_theta_star", "theta", heuristic="euclidean",
              summary="Lazy Theta*: line of sight checked on expansion"),
)

#: Every algorithm name, as :func:`astar_study.search` takes them.
ALGORITHMS = tuple(TABLE)
#: The algorithms that take ``weight``.
WEIGHTED = tuple(a.name for a in TABLE.values() if a.weighted)
#: The algorithms with the penalty V (and its options).
PENALIZED = tuple(a.name for a in TABLE.values() if a.penalty)
#: The algorithms of the best-first core (the others have kernels of their own).
BEST_FIRST = tuple(a.name for a in TABLE.values() if a.family == "best_first")


def option_scope() -> dict:
    """Option of :func:`astar_study.search` -> the algorithms whose search it changes."""
    names = WEIGHT_OPTIONS + PARENT_OPTIONS + PENALTY_OPTIONS + COMMON_OPTIONS
    return {opt: tuple(a.name for a in TABLE.values() if opt in a.options) for opt in names}
