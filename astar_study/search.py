"""The public search function: convert, validate, call the kernel, wrap the result."""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from . import kernels as K
from .algorithms import ALGORITHMS, OPTIONS, PENALIZED, TABLE, WEIGHTED
from .conventions import Conventions, Heuristic, TieBreak, as_conventions
from .drivers import run_jps, run_theta
from .errors import AlgorithmError, CostError, EndpointError, GridError, SearchError
from .results import SearchResult, trace_frame
from .workspace import for_best_first, needs_live, workspace

#: The runner of each family with a kernel of its own (:data:`astar_study.algorithms.TABLE`).
_RUNNERS = {"jps": run_jps, "theta": run_theta}

#: Algorithms with kernels of their own: name -> ``run(algorithm, grid, start, goal,
#: conventions, trace)`` returning a SearchResult.
SPECIAL = {a.name: _RUNNERS[a.family] for a in TABLE.values() if a.family != "best_first"}

#: Values of the modified A*'s ``optimal_child`` option (docs/thesis_reading.md,
#: "Ambiguities") and the kernel's codes for them.
OPTIMAL_CHILD = {"min_h": K.ChildRule.MIN_H, "min_f": K.ChildRule.MIN_F,
                 "min_h_any": K.ChildRule.MIN_H_ANY}
COMPARE = ("g", "f")


_BOOL = np.dtype(np.bool_)



def as_grid(grid) -> np.ndarray:
    """Convert to a C-contiguous 2-D bool obstacle array, or raise :class:`GridError`."""
    try:
        arr = np.asarray(grid)
    except Exception as exc:  # ragged nested lists and the like
        raise GridError(f"grid is not convertible to an array: {exc}") from None
    if arr.ndim != 2:
        raise GridError(f"grid must be 2-D (rows, cols), got {arr.ndim}-D shape {arr.shape}")
    if arr.size == 0:
        raise GridError(f"grid is empty (shape {arr.shape}); it needs at least one cell")
    if arr.dtype is _BOOL or arr.dtype == bool:  # (the identity test first: it is cheaper)
        # A read-only array (np.load(mmap_mode="r"), setflags) is another Numba type and
        # would compile the kernel again: copy it instead.
        flags = arr.flags
        if flags.writeable and flags.c_contiguous:  # the common case, returned as is
            return arr
        return np.array(arr, order="C") if not flags.writeable else np.ascontiguousarray(arr)
    if arr.dtype.kind not in "biuf":
        raise GridError(
            f"grid dtype {arr.dtype} is not convertible to bool; pass numbers or bools "
            "(nonzero / True = obstacle)"
        )
    if arr.dtype.kind == "f" and not np.all(np.isfinite(arr)):
        raise GridError("grid contains NaN or infinite values; use 0/1 or False/True")
    return np.ascontiguousarray(arr != 0)


#: The kernels' ``costs`` where there are none: None, a type of its own, whose
#: specialisation of the kernels has no costmap code (astar_study.kernels.core).
NO_COSTS = None


class Costmap(NamedTuple):
    """A validated ``costs`` array (:func:`as_costs`)."""

    blocked: np.ndarray  # bool, (rows, cols): the grid, or the grid | (costs == inf)
    flat: np.ndarray | None  # float64, (rows * cols,), C order; None where every free
    #                          cell costs the same (``uniform``)
    uniform: float  # that one cost, or nan
    smallest: float  # the smallest cost of a free cell (1.0 if none is free)
    largest: float
    whole: bool  # every free cell's cost a whole number below 2**16
    cells: np.ndarray | None  # the kernels' cells (Costs.cells): ``flat``, or where
    #                           ``whole`` the same costs as uint16 (0 on blocked cells)


#: Why JPS and the Theta* variants take uniform costs only (:func:`search`).
UNIFORM_ONLY = {
    "jps": "its pruning of symmetric paths assumes that every move costs its length",
    "theta": "its line-of-sight segments cost their length, not the cells they cross",
}


def as_costs(costs, grid: np.ndarray) -> Costmap:
    """Validate a costmap for ``grid`` (:func:`as_grid`'s) or raise :class:`CostError`.

    ``costs`` must be numbers of the grid's shape, no NaN, > 0 on every free cell; +inf
    blocks a cell as the grid does; values on the grid's obstacles are not read (but for
    NaN). Sums of the largest cost along a path must stay finite.
    """
    try:
        arr = np.asarray(costs)
    except Exception as exc:  # ragged nested lists and the like
        raise CostError(f"costs is not convertible to an array: {exc}; pass a float array "
                        f"of the grid's shape {grid.shape}") from None
    if arr.dtype.kind == "b":
        raise CostError("costs is a bool array; pass cell costs as numbers (> 0 on free "
                        "cells, inf to block a cell), not an obstacle mask (that is the grid)")
    if arr.dtype.kind not in "iuf":
        raise CostError(f"costs dtype {arr.dtype} is not numeric; pass a float array of the "
                        f"grid's shape {grid.shape} (> 0 on free cells, inf to block a cell)")
    if arr.shape != grid.shape:
        raise CostError(f"costs has shape {arr.shape} but the grid has shape {grid.shape}; "
                        "pass one cost per cell of the grid")
    # float64, C order and writeable, as the kernels take it (a read-only array is
    # another Numba type and would compile the kernel again)
    if arr.dtype != np.float64 or not arr.flags.c_contiguous or not arr.flags.writeable:
        arr = np.array(arr, dtype=np.float64, order="C")
    # one jitted pass finds NaN, inf on free cells, the range and whole costs (several
    # NumPy passes, each over the whole map, cost a twentieth of a 1024 x 1024 search)
    packed = np.empty(arr.size, dtype=np.uint16)
    has_nan, inf_free, lo, hi, whole = K.scan_costs(arr.reshape(-1), grid.reshape(-1),
                                                    packed)
    if has_nan:
        nan = np.isnan(arr)
        r, c = np.argwhere(nan)[0]
        raise CostError(f"costs has {int(nan.sum())} NaN cell(s), the first at "
                        f"{(int(r), int(c))}; give every cell a number: a cost > 0, or inf "
                        "to block it")
    blocked = grid | (arr == np.inf) if inf_free else grid
    if lo <= 0:
        bad = ~blocked & ~(arr > 0)
        r, c = np.argwhere(bad)[0]
        raise CostError(
            f"costs[{int(r)}, {int(c)}] = {arr[r, c]} on a free cell ({int(bad.sum())} free "
            "cell(s) cost <= 0); a move must cost > 0: give free cells positive costs, and "
            "block a cell with inf (or in the grid)")
    if lo == np.inf:  # every cell blocked: the endpoints' checks say so
        return Costmap(blocked, None, 1.0, 1.0, 1.0, False, None)
    if not math.isfinite(hi * 2.0 * math.sqrt(2.0) * grid.size):
        raise CostError(f"costs up to {hi:g} would overflow the cost of a path on this grid "
                        f"of {grid.size} cells; scale the costs down")
    if lo == hi:
        return Costmap(blocked, None, lo, lo, hi, whole, None)
    flat = arr.reshape(-1)
    return Costmap(blocked, flat, math.nan, lo, hi, whole, packed if whole else flat)


def _uniform_only(algorithm: str, cm: Costmap) -> None:
    """Raise :class:`CostError` if ``algorithm`` (a kernel of its own) gets a costmap
    whose free cells do not all cost the same."""
    if cm.flat is not None:
        raise CostError(
            f"{algorithm}: costs are not uniform (free cells cost {cm.smallest:g} to "
            f"{cm.largest:g}); {UNIFORM_ONLY[TABLE[algorithm].family]}, so it takes only "
            "costs equal on every free cell. Use astar or dijkstra on this costmap, or "
            "pass costs=None")


def _scaled(res: SearchResult, c: float) -> SearchResult:
    """``res`` of a search on a uniform costmap run without it, its cost and trace
    values times the one cost ``c`` (:func:`search`)."""
    if c == 1.0:
        return res
    frame = res.trace
    if frame is not None:
        for column in ("g", "h", "h_parent", "V", "f"):
            frame[column] = frame[column] * c
    counts = (res.expanded, res.generated, res.pushes, res.reopened)
    return SearchResult._of(res.found, res.path, res.cost * c, res.length, counts, frame,
                            res.algorithm, res.conventions, res.scanned)


def as_cell(cell, grid: np.ndarray, name: str) -> tuple[int, int]:
    """Validate a (row, col) cell: two integers, inside the grid, not an obstacle."""
    if type(cell) is tuple and len(cell) == 2 and type(cell[0]) is int \
            and type(cell[1]) is int:  # the common case, without the checks below
        r, c = cell
    else:
        r, c = _as_pair(cell, name)
    rows, cols = grid.shape
    if not (0 <= r < rows and 0 <= c < cols):
        raise EndpointError(
            f"{name} {(r, c)} is outside the grid of shape {grid.shape} "
            f"(rows 0..{rows - 1}, cols 0..{cols - 1}; cells are 0-based (row, col))"
        )
    if grid[r, c]:
        raise EndpointError(f"{name} {(r, c)} is an obstacle; choose a free cell")
    return r, c


def _as_pair(cell, name: str) -> tuple[int, int]:
    """Any (row, col) pair of integral values as two ints, or raise EndpointError."""
    try:
        if isinstance(cell, (set, frozenset, dict, str, bytes)):
            raise TypeError  # unordered or not a pair of numbers
        r, c = cell
        if isinstance(r, (bool, np.bool_)) or isinstance(c, (bool, np.bool_)):
            raise TypeError
        if int(r) != r or int(c) != c:
            raise TypeError
        return int(r), int(c)
    except (TypeError, ValueError, OverflowError):
        raise EndpointError(f"{name} must be a (row, col) pair of integers, got {cell!r}") from None


def _weight(name: str, value) -> float:
    """``value`` as a finite float >= 0 (not a bool or a string), or raise
    :class:`AlgorithmError` naming the option ``name``."""
    try:
        if isinstance(value, (bool, np.bool_, str, bytes)):
            raise TypeError
        value = float(value)
    except (TypeError, ValueError):
        raise AlgorithmError(f"{name} must be a number, got {value!r}") from None
    if not math.isfinite(value) or value < 0:
        raise AlgorithmError(f"{name} must be finite and >= 0, got {value}")
    return value


def algorithm_codes(algorithm: str, weight: float = 1.0, **options) -> dict:
    """Validate an algorithm and its options against its row of
    :data:`astar_study.algorithms.TABLE`; return the kernel's priority arguments (the
    fields of :class:`astar_study.kernels.Rule` after the conventions' codes).

    ``options`` are those of :data:`astar_study.algorithms.OPTIONS`, each defaulting
    to its value there."""
    unknown = [name for name in options if name not in OPTIONS]
    if unknown:
        raise AlgorithmError(f"unknown option {unknown[0]!r}; the options are "
                             f"{', '.join(OPTIONS)} (and weight, conventions, costs, trace)")
    opts = {**OPTIONS, **options}
    optimal_child, compare, reopen = opts["optimal_child"], opts["compare"], opts["reopen"]
    penalty_on_update, penalty_scale = opts["penalty_on_update"], opts["penalty_scale"]
    parent_weight = opts["parent_weight"]
    if not isinstance(algorithm, str) or algorithm not in TABLE:
        raise AlgorithmError(f"unknown algorithm {algorithm!r}; choose one of {list(ALGORITHMS)}")
    row = TABLE[algorithm]
    weight = _weight("weight", weight)
    if weight != 1.0 and not row.weighted:
        raise AlgorithmError(
            f"weight={weight} does not apply to {algorithm!r}; it is a parameter of "
            f"{list(WEIGHTED)}"
        )
    if not isinstance(optimal_child, str) or optimal_child not in OPTIMAL_CHILD:
        raise AlgorithmError(
            f"unknown optimal_child {optimal_child!r}; choose one of {list(OPTIMAL_CHILD)}"
        )
    if not isinstance(compare, str) or compare not in COMPARE:
        raise AlgorithmError(f"unknown compare {compare!r}; choose 'g' or 'f'")
    try:
        penalty_scale = float(penalty_scale)
    except (TypeError, ValueError):
        raise AlgorithmError(f"penalty_scale must be a number, got {penalty_scale!r}") from None
    if not math.isfinite(penalty_scale) or penalty_scale < 0:
        raise AlgorithmError(f"penalty_scale must be finite and >= 0, got {penalty_scale}")
    parent_weight = _weight("parent_weight", parent_weight)
    if parent_weight != 1.0 and not row.hp_coef:
        raise AlgorithmError(
            f"parent_weight={parent_weight} does not apply to {algorithm!r}: its priority "
            "has no h(parent) term; it is an option of "
            f"{[a.name for a in TABLE.values() if a.hp_coef]}")
    if not row.penalty and (
        optimal_child != "min_h" or penalty_on_update or penalty_scale != 1.0
    ):
        raise AlgorithmError(
            "optimal_child, penalty_on_update and penalty_scale are options of "
            f"{' and '.join(map(repr, PENALIZED))} only, not of {algorithm!r}"
        )
    # Plain int, float and bool values only: an IntEnum member or a numpy scalar is
    # another Numba type, and would compile the kernel again.
    return dict(
        priority_unit=row.unit_priority,
        g_coef=float(row.g_coef),
        weight=weight,
        hp_coef=float(row.hp_coef) * parent_weight,
        child_rule=int(OPTIMAL_CHILD[optimal_child] if row.penalty else K.ChildRule.NONE),
        v_scale=penalty_scale,
        v_on_update=bool(penalty_on_update),
        compare_f=compare == "f",
        reopen=bool(reopen),
    )


def kernel_conventions(algorithm: str, conv: Conventions) -> tuple:
    """The convention codes the kernel runs with (:meth:`Conventions.codes`), with the
    heuristic and tie rule the algorithm's row forces in their place (dijkstra and bfs
    ignore the heuristic, bfs its tie rule too: FIFO makes the open list a queue)."""
    connectivity, cost_kind, h_kind, corner, goal_test, tie = conv.codes()
    row = TABLE[algorithm]
    if row.heuristic is not None:
        h_kind = int(Heuristic[row.heuristic.upper()])
    if row.tie_break is not None:
        tie = int(TieBreak[row.tie_break.upper()])
    return connectivity, cost_kind, h_kind, corner, goal_test, tie


def kernel_args(algorithm: str, conv: Conventions, codes: dict) -> K.Rule:
    """The kernel's :class:`~astar_study.kernels.Rule`: the conventions' codes as the
    algorithm runs them (:func:`kernel_conventions`) and its priority arguments
    (:func:`algorithm_codes`). Pass it to the kernels as a plain tuple
    (:func:`kernel_plan` does)."""
    return K.Rule(*kernel_conventions(algorithm, conv), **codes)


#: kernel_plan's answers, keyed by the algorithm, the conventions' codes and every option
#: with its type (True == 1 == 1.0 as keys, and weight=True is an error, weight=1 is not).
_PLANS: dict = {}
#: At most this many are kept (a sweep over many weights would otherwise grow it).
PLAN_LIMIT = 4096


def kernel_plan(algorithm, conv: Conventions, weight=1.0, **options) -> tuple:
    """Validate the algorithm and its options (:func:`algorithm_codes`) and return
    ``(args, live)``: :func:`kernel_args` as a plain tuple (the kernels take plain tuples:
    see :func:`astar_study.kernels.best_first`) and whether the search needs per-cell
    ``live`` keys (:func:`astar_study.workspace.needs_live`).

    Answers are kept per distinct call, so that a repeated search skips the checks and
    the building. Only valid options are kept, so bad ones always reach the checks and
    raise there.
    """
    key = (type(algorithm), algorithm, conv.codes(), type(weight), weight,
           *((name, type(value), value) for name, value in sorted(options.items())))
    try:
        plan = _PLANS.get(key)
    except TypeError:  # an unhashable option: the checks say what is wrong with it
        key = plan = None
    if plan is None:
        rule = kernel_args(algorithm, conv, algorithm_codes(algorithm, weight, **options))
        plan = (tuple(rule), needs_live(rule))
        if key is not None:
            if len(_PLANS) >= PLAN_LIMIT:
                _PLANS.clear()
            _PLANS[key] = plan
    return plan


#: The rules whose searches compile best_first for that rule alone (its ``codes``): A*
#: under the presets, under MOVINGAI with corners cut (cstar-pathfinding's rule and
#: tcod's) and under pyastar2d's rule (8 neighbours, every move 1, Chebyshev h, corners
#: cut), each with or without a costmap. Each is a compile of its own (a few seconds on
#: a cold cache); every other rule runs the one specialisation that reads its codes at
#: run time, which gives the same searches (tests/test_quick.py).
SPECIALISED_RULES = (
    ("astar", "thesis"),
    ("astar", "movingai"),
    ("astar", Conventions(connectivity=8, step_cost="octile", heuristic="octile",
                          corner_cutting="allowed", goal_test="expand",
                          tie_break="larger_g")),
    ("astar", Conventions(connectivity=8, step_cost="unit", heuristic="chebyshev",
                          corner_cutting="allowed", goal_test="expand",
                          tie_break="larger_g")),
)
_SPECIALISED: dict = {}


def kernel_codes(args: tuple, costs: K.Costs | None = None) -> K.Codes | None:
    """best_first's ``codes`` for the kernel's ``args`` and ``costs`` (the kernels'
    costmap, or None): their fields as a :class:`~astar_study.kernels.Codes` where they
    are those of a rule of :data:`SPECIALISED_RULES` (with a costmap: and its cost rule,
    either), else None."""
    if not _SPECIALISED:  # keyed by the whole rule: CODE_FIELDS is every field of it
        for algorithm, conv in SPECIALISED_RULES:
            rule, _ = kernel_plan(algorithm, as_conventions(conv))
            fields = tuple((i, rule[i]) for i in K.CODE_FIELDS)
            _SPECIALISED[rule, None] = K.Codes(fields)
            for mean in (False, True):
                _SPECIALISED[rule, mean] = K.Codes(fields, cost_codes(mean))
    return _SPECIALISED.get((tuple(args), None if costs is None else bool(costs.mean)))


def rule_arg(args: tuple, codes: K.Codes | None) -> tuple:
    """best_first's ``rule`` for the kernel's ``args`` under ``codes``
    (:func:`kernel_codes`): ``()`` where the codes hold every field of it, so that a call
    from Python converts none of them (:func:`~astar_study.kernels.jit.constants_of`),
    else ``args``."""
    return () if codes is not None and len(codes.fields) == len(args) else args


def cost_codes(mean: bool) -> tuple:
    """The :class:`~astar_study.kernels.Costs` fields that a specialised costed search
    fixes: the cost rule (``mean``) and that the costmap is on."""
    return ((K.Costs._fields.index("mean"), mean), (K.Costs._fields.index("on"), True))


#: queue_args's answers, by the kernel's args.
_QUEUES: dict = {}
#: The kernels' rules of the list queues, run as Python (no compile before a first search).
_BUCKET_OK, _LAYERED_OK = K.as_python(K.bucket_ok), K.as_python(K.layered_ok)
#: best_first's ``heap``, ``bucket`` and ``layered`` for each of its open lists.
ON_HEAP = (True, None, None)
ON_BUCKET = (None, True, None)
ON_LAYERED = (None, None, True)


def queue_args(args: tuple, costed: bool = False) -> tuple:
    """:func:`astar_study.kernels.best_first`'s ``(heap, bucket, layered)`` for a search
    with the kernel's ``args`` (:func:`kernel_plan`), on a costmap where ``costed``:
    :data:`ON_BUCKET` or :data:`ON_LAYERED` where it runs on the bucket or the layered
    queue (:func:`astar_study.kernels.queue_of`, never on a costmap), else
    :data:`ON_HEAP` (on a costmap, the kernel picks its costed open list under it).
    Kept per distinct ``args`` (at most PLAN_LIMIT)."""
    if costed:
        return ON_HEAP
    queues = _QUEUES.get(args)
    if queues is None:
        r = K.Rule(*args)
        common = (r.connectivity, r.step_cost, r.heuristic, r.priority_unit, r.g_coef,
                  r.weight, r.hp_coef, r.child_rule)
        if _BUCKET_OK(*common):
            queues = ON_BUCKET
        elif _LAYERED_OK(*common, r.tie_break):
            queues = ON_LAYERED
        else:
            queues = ON_HEAP
        if len(_QUEUES) >= PLAN_LIMIT:
            _QUEUES.clear()
        _QUEUES[args] = queues
    return queues


def search(
    grid,
    start,
    goal,
    algorithm: str = "astar",
    conventions="thesis",
    weight: float = 1.0,
    trace: bool = False,
    *,
    costs=None,
    **options,
) -> SearchResult:
    """Find a path on a grid with one of the best-first algorithms.

    Parameters
    ----------
    grid : array_like of bool or numbers, shape (rows, cols)
        Obstacle map; nonzero / True is an obstacle.
    start, goal : tuple of int
        ``(row, col)``, 0-based, free cells.
    algorithm : str
        ``"astar"``, ``"dijkstra"``, ``"bfs"``, ``"greedy"`` (f = h), ``"weighted_astar"``
        (f = g + w h), ``"improved_astar"`` (the thesis's "previous improved",
        f = g + w (h(n) + h(parent))) or ``"modified_astar"`` (the thesis's own: improved
        plus the penalty V on every new child but the optimal one); also ``"jps"`` (Jump
        Point Search, 8-connected octile costs, goal on expansion), ``"theta_star"`` and
        ``"lazy_theta_star"`` (any-angle; ``path`` holds the turning points), each with
        a kernel of its own (``astar_study.jps``, ``astar_study.theta``).
    conventions : str or Conventions
        ``"thesis"``, ``"movingai"`` or a :class:`Conventions` value.
    weight : float
        w of weighted, improved and modified A* (default 1, as in the thesis's example).
    trace : bool
        Record every open-list event in ``result.trace``.
    costs : array_like of float, shape (rows, cols), optional
        A costmap: the cost of each cell, > 0 and finite on free cells; ``inf`` blocks a
        cell as the grid does (values on the grid's obstacles are not read, but NaN is an
        error). A move then costs its step cost (1, or sqrt 2 for a diagonal under octile
        steps) times the cell cost that ``conventions.cost_rule`` picks: the cell entered
        (``"entered"``, default) or the mean of the two cells (``"mean"``). Every h is
        scaled by the smallest cost of a free cell, so an admissible heuristic stays
        admissible: A* and Dijkstra stay optimal, weighted A* within w of the optimum.
        The modified A*'s V is scaled by that cost too, so that multiplying every cost by
        a constant changes no choice of any algorithm. BFS still orders by moves; its
        cost is the costmap's. ``cost``, the trace's g, h and f, and the counts mean what
        they mean without costs. A uniform costmap (every free cell one cost c) runs as
        the grid without costs, with ``cost`` and the trace's values times c; JPS,
        Theta* and Lazy Theta* take only such a one (their pruning and line-of-sight
        rules assume uniform costs). Default None: every cell costs 1.
    **options
        The options of the thesis's variants below (Other Parameters), by keyword;
        :data:`astar_study.algorithms.OPTIONS` lists them with their defaults. Another
        name is an :class:`~astar_study.errors.AlgorithmError`.

    Returns
    -------
    SearchResult

    Other Parameters
    ----------------
    optimal_child : {"min_h", "min_f", "min_h_any"}
        Modified A* only: P is the free, reachable, not closed neighbour of smallest h
        (default), of smallest f, or the smallest-h neighbour among all in the grid, with
        no penalty at all when that one is an obstacle or closed.
    compare : {"g", "f"}
        When a cell already seen is reached again, improve it if the new g is smaller
        (default, standard, and what the §4.3 example shows), or if the new f is smaller
        (the literal "compare the value of Y").
    reopen : bool
        Move an improved closed cell back to the open list (default True, as the thesis's
        pseudo-code).
    penalty_on_update : bool
        Modified A* only: also add V when an entry is improved (default False: the
        pseudo-code adds V only to children newly put in the open list).
    penalty_scale : float
        Modified A* only: factor on V = h(x) / h(start) * rows * cols (default 1).
    parent_weight : float
        Improved and modified A* only: the weight of h(parent) beside h(n) inside the
        weighted term, f = g + w (h(n) + parent_weight * h(parent)) (+ V); default 1, as
        the thesis; 0 makes the improved A* a weighted A*.

    Raises
    ------
    GridError, EndpointError, AlgorithmError, ConventionError, CostError
        All ``ValueError`` subclasses, for bad input. An unreachable goal is not an error.

    References
    ----------
    Thesis §2.1 (A*), §4.1-4.3 (previous improved A*, after Lin et al. 2017), §4.4-4.5
    (modified A*).

    Examples
    --------
    >>> import numpy as np, astar_study as ast
    >>> grid = np.zeros((5, 5), bool); grid[1, 1:4] = True
    >>> res = ast.search(grid, (0, 0), (4, 4), "astar", "movingai")
    >>> res.found, res.moves, round(res.cost, 3)
    (True, 6, 6.828)

    On a costmap, A* goes round the expensive cells when that is cheaper:

    >>> costs = np.ones((5, 5)); costs[1:4, 1:4] = 10.0
    >>> res = ast.search(np.zeros((5, 5), bool), (2, 0), (2, 4), "astar", "movingai",
    ...                  costs=costs)
    >>> res.moves, round(res.cost, 3)
    (6, 6.828)
    """
    quick = None
    plain = costs is None and trace is False and not options
    if plain:  # every option but the weight left out: the checks passed before?
        last = _LAST
        if last[0] is algorithm and last[1] is conventions and last[2] is weight:
            return _quick(grid, start, goal, last[3])  # (the same objects: the same key)
        key = (algorithm, conventions, weight, type(weight))
        try:
            quick = _QUICK.get(key)
        except TypeError:  # an unhashable argument: the checks say what is wrong with it
            plain = False
        if quick is not None:
            _remember(algorithm, conventions, weight, quick)
            return _quick(grid, start, goal, quick)
    arr = as_grid(grid)
    conv = as_conventions(conventions)
    cm = None
    if costs is not None:
        cm = as_costs(costs, arr)
    s = as_cell(start, arr, "start")
    t = as_cell(goal, arr, "goal")
    args, live = kernel_plan(algorithm, conv, weight, **options)
    if cm is not None:
        return _costed(arr, cm, s, t, algorithm, conv, args, live, trace)
    if plain:  # valid: the next such call goes straight to _quick
        if len(_QUICK) >= PLAN_LIMIT:
            _QUICK.clear()
        runner = SPECIAL.get(algorithm)  # (queue_args compiles what JPS and Theta* skip)
        queues = queue_args(args) if runner is None else ON_HEAP
        codes = kernel_codes(args)
        args = rule_arg(args, codes)
        entry_key = (queues, codes, *map(type, args))
        _QUICK[key] = quick = Quick(algorithm, conv, args, live, queues, codes, runner,
                                    entry_key, [_ENTRY.get(entry_key)])
        _remember(algorithm, conventions, weight, quick)
        return _quick(arr, s, t, quick)
    if algorithm in SPECIAL:
        return SPECIAL[algorithm](algorithm, arr, s, t, conv, bool(trace))
    return _best_first(arr, s, t, NO_COSTS, algorithm, conv, args, live, trace)


class Quick(NamedTuple):
    """What :func:`search` needs of a call whose options it checked before
    (:data:`_QUICK`)."""

    algorithm: str
    conventions: Conventions
    args: tuple  # kernel_plan's, or () where the codes hold all of it
    live: bool
    queues: tuple  # queue_args's
    codes: K.Codes | None  # kernel_codes's
    runner: object  # SPECIAL's runner, or None for best_first
    entry_key: tuple  # the types _quick's call to best_first varies in (_ENTRY)
    entry: list  # [the compiled entry point for them (_ENTRY's)], None until compiled


#: :func:`search`'s checked calls without costs, trace or any option but the weight:
#: (algorithm, conventions as given, weight, its type) -> :class:`Quick`. The weight's type
#: is in the key as in kernel_plan's (weight=True is an error, weight=1 is not). At most
#: PLAN_LIMIT are kept.
_QUICK: dict = {}

#: The last (algorithm, conventions, weight, Quick) that :func:`search` used: a call
#: with the same three objects (``is``, as a loop of queries passes them) has that key,
#: without hashing the conventions for the dict. Replaced whole, never changed in
#: place, so another thread reads either the old tuple or the new one.
_NOTHING = object()  # matches no argument
_LAST: tuple = (_NOTHING, _NOTHING, _NOTHING, None)


def _remember(algorithm, conventions, weight, quick: Quick) -> None:
    global _LAST
    _LAST = (algorithm, conventions, weight, quick)


#: best_first's compiled entry points for _quick's calls, by Quick.entry_key: the rest of
#: their argument types never varies (a 1-D C-order bool grid, Python ints, the
#: workspace's arrays, None). See entry_point.
_ENTRY: dict = {}


def entry_point(dispatcher, call: tuple):
    """The compiled function Numba's ``dispatcher`` runs for the arguments ``call`` (its
    CPython wrapper), or ``dispatcher`` itself where there is none (``NUMBA_DISABLE_JIT``,
    or a Numba without ``overloads``).

    Calling the wrapper skips the dispatcher's matching of the argument types to a
    compiled signature, about a microsecond for best_first's 36 arguments (a third of
    the call on a small map). The wrapper converts its arguments as that signature
    says without checking their types, so a caller may call it only with arguments of
    exactly the types of ``call``."""
    try:
        import numba

        sig = tuple(numba.typeof(v) for v in call)
        return dispatcher.overloads[sig].entry_point
    except (AttributeError, KeyError, TypeError, ValueError):
        return dispatcher


def _quick(grid, start, goal, quick: Quick) -> SearchResult:
    """:func:`search` on options checked before (``quick``): only the grid and the
    endpoints are checked, and the kernel's result goes straight into the SearchResult."""
    arr = as_grid(grid)
    s = as_cell(start, arr, "start")
    t = as_cell(goal, arr, "goal")
    algorithm, conv, args, live, queues, codes, runner, _, _ = quick
    if runner is not None:
        return runner(algorithm, arr, s, t, conv, False)
    rows, cols = arr.shape
    ws = workspace(rows * cols, rows + cols, live)  # (for_best_first's, untraced)
    query = (arr.reshape(-1), rows, cols, s[0] * cols + s[1], t[0] * cols + t[1])
    while True:  # again on a grown open list after NO_ROOM (best_first's Notes)
        cells, base, open_list = ws.places(ws.take())  # (ws holds the arrays)
        call = (query, args, cells, base, open_list, None, NO_COSTS, *queues, codes)
        run = quick.entry[0]
        if run is None:  # the first call of these types: the dispatcher, which compiles
            out = K.best_first(*call)
            quick.entry[0] = _ENTRY[quick.entry_key] = entry_point(K.best_first, call)
        else:
            out = run(*call)
        if out[0] != K.NO_ROOM:
            break
        ws.grow_open_list()
    status, path, cost, length, expanded, generated, pushes, reopened, _, _ = out
    counts = (expanded, generated, pushes, reopened)
    if status == K.FOUND:
        return SearchResult._of(True, path, cost, length, counts, None, algorithm, conv)
    if status == K.PARENT_CYCLE:
        raise _cycle(algorithm, None)
    return SearchResult._of(False, path, math.nan, math.nan, counts, None, algorithm, conv)


def _costed(arr, cm: Costmap, s, t, algorithm, conv, args, live, trace) -> SearchResult:
    """:func:`search` on a validated costmap ``cm`` of grid ``arr``, from validated
    endpoints ``s`` and ``t``, with :func:`kernel_plan`'s ``args`` and ``live``."""
    for name, cell in (("start", s), ("goal", t)):
        if cm.blocked[cell]:
            raise EndpointError(f"{name} {cell} costs inf in costs (a blocked cell); choose "
                                "a free cell")
    if cm.flat is None:  # uniform: the grid's search, in units of that cost
        if algorithm in SPECIAL:
            res = SPECIAL[algorithm](algorithm, cm.blocked, s, t, conv, bool(trace))
        else:
            res = _best_first(cm.blocked, s, t, NO_COSTS, algorithm, conv, args, live, trace)
        return _scaled(res, cm.uniform)
    if algorithm in SPECIAL:
        _uniform_only(algorithm, cm)
    # live keys on every costmap (kernels.core's docstring)
    return _best_first(cm.blocked, s, t, kernel_costs(cm, conv), algorithm, conv, args,
                       True, trace)


def kernel_costs(cm: Costmap, conv: Conventions) -> K.Costs:
    """The kernels' :class:`~astar_study.kernels.Costs` of a non-uniform costmap."""
    return K.Costs(cm.cells, cm.smallest, conv.cost_rule == "mean", True, cm.largest,
                   cm.whole)


def _best_first(blocked, s, t, costs, algorithm, conv, args, live, trace) -> SearchResult:
    """One best-first search (what :func:`search` runs inline without costs): obstacles
    ``blocked``, the kernels' ``costs`` (:func:`kernel_costs`, or :data:`NO_COSTS`)."""
    rows, cols = blocked.shape
    ws = for_best_first(rows, cols, args, trace, live)
    query = (blocked.reshape(-1), rows, cols, s[0] * cols + s[1], t[0] * cols + t[1])
    queues = queue_args(args, costs is not None)
    codes = None if trace else kernel_codes(args, costs)  # (traces: one compile for all)
    rule = rule_arg(args, codes)
    while True:  # again on a grown open list after NO_ROOM (best_first's Notes)
        cells, base, open_list = ws.search_args(ws.take())
        out = K.Result._make(K.best_first(query, rule, cells, base, open_list,
                                          True if trace else None, costs, *queues, codes))
        if out.status != K.NO_ROOM:
            break
        ws.grow_open_list()
    if out.heap is not None:  # a traced search grew it itself
        ws.keep_heap(*out.heap)
    return _result(out, cols, algorithm, conv, trace)


def _cycle(algorithm: str, frame) -> SearchError:
    """The error of a search whose parent pointers form a cycle (trace ``frame``)."""
    return SearchError(
        f"{algorithm}: the parent pointers form a cycle, so no path can be read back. "
        "This happens only with compare='f' (the literal reading), where an entry can "
        "be 'improved' by a longer route; use compare='g'.",
        trace=frame,
    )


def _result(out: K.Result, cols, algorithm, conv, trace) -> SearchResult:
    frame = trace_frame(out.trace, cols) if trace else None
    if out.status == K.PARENT_CYCLE:
        raise _cycle(algorithm, frame)
    # Numba returns its int64 and float64 results as Python int and float already; the
    # path is (row, col) cells from the kernel, (0, 2) if not found.
    counts = (out.expanded, out.generated, out.pushes, out.reopened)
    if out.status == K.FOUND:
        return SearchResult._of(True, out.path, out.cost, out.length, counts, frame,
                                algorithm, conv)
    return SearchResult._of(False, out.path, math.nan, math.nan, counts, frame, algorithm,
                            conv)
