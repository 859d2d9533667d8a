"""A robot in unknown terrain: sense, replan, move (:func:`navigate`).

The robot knows a map (``known``; by default every cell free, the *freespace
assumption*), senses the true map around it, and follows a plan on what it knows,
replanning when what it senses invalidates the plan. The planner is D* Lite
(:class:`astar_study.replanning.DStarLite`, incremental: it repairs its previous search)
or any grid algorithm of :func:`astar_study.search`, which plans from scratch each time
(:class:`FromScratch`). Both sit behind one interface (``plan``, ``update``, ``move_to``),
so that the loop, its replanning rule and its counts are the same for every planner.
For D* Lite and the best-first planners the same loop also runs as one compiled call
(:mod:`astar_study.kernels.robot`, ``navigate(..., compiled=...)``), step for step: the
same trajectory, plans and counts without a Python call per step.

References
----------
S. Koenig and M. Likhachev, "Fast Replanning for Navigation in Unknown Terrain", IEEE
Transactions on Robotics 21(3), 2005 (the loop, the freespace assumption, D* Lite
against repeated A*).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from .algorithms import BEST_FIRST
from .batch import search_function
from .conventions import Conventions, as_conventions
from .drivers import THETAS
from .errors import AlgorithmError, GridError, NavigationError, SearchError
from .kernels import robot
from .results import SearchResult
from .search import as_cell, as_grid, kernel_plan, queue_args, search
from .workspace import for_best_first

#: The from-scratch planners :func:`navigate` takes: the algorithms whose paths are
#: sequences of single grid moves (the best-first family, and JPS, whose path has the
#: runs between its jump points filled in).
GRID_PLANNERS = BEST_FIRST + ("jps",)
#: Every planner name :func:`navigate` takes.
PLANNERS = ("dstar_lite",) + GRID_PLANNERS

#: When :func:`navigate` plans again: "path" (the remaining plan turned illegal, or a cell
#: turned free), "change" (after every change of the known map).
REPLAN_RULES = ("path", "change")

SQRT2 = math.sqrt(2.0)


@dataclass(frozen=True)
class NavigationResult:
    """The outcome of one :func:`navigate` run.

    Attributes
    ----------
    reached : bool
        The robot stands on the goal.
    reason : str
        ``""`` when reached; else ``"unreachable"`` (no path on the known map from the
        robot's cell: with the freespace assumption the known obstacles are true ones,
        so none on the true map either) or ``"max_steps"`` (the move budget ran out).
    trajectory : ndarray of int64, shape (k, 2)
        The cells the robot stood on, start first; every step a legal move of the true
        map.
    cost : float
        Cost travelled, under the conventions' step costs (1, or sqrt 2 for a diagonal
        under octile steps).
    moves : int
        ``len(trajectory) - 1``.
    replans : int
        Plans made after the first one.
    expanded : int
        Cells expanded by all plans.
    expanded_per_plan : ndarray of int64
        ``expanded`` of each plan, the first plan first (``replans + 1`` entries).
    time_s : float
        Wall time of the whole call (sensing, planning, moving).
    plan_time_s : float
        Of it, the time spent in the planner's calls (``plan``, ``update``, ``move_to``).
    planner : str
    conventions : Conventions
    sensor_radius : int
    plans : list of (int, ndarray) or None
        With ``record=True``: (moves made so far, the plan's path) for every plan.
    sensed_at : ndarray of int64 or None
        With ``record=True``: per cell, the number of moves made when it was first
        sensed (-1: never), so that the known map after ``m`` moves is the true map where
        ``0 <= sensed_at <= m`` and the initial ``known`` elsewhere.
    """

    reached: bool
    reason: str
    trajectory: np.ndarray = field(repr=False)
    cost: float
    moves: int
    replans: int
    expanded: int
    expanded_per_plan: np.ndarray = field(repr=False)
    time_s: float
    plan_time_s: float
    planner: str
    conventions: Conventions = field(repr=False)
    sensor_radius: int = 1
    plans: list | None = field(default=None, repr=False)
    sensed_at: np.ndarray | None = field(default=None, repr=False)


class FromScratch:
    """A planner with D* Lite's interface that searches from scratch on every ``plan``
    (:func:`astar_study.search` from the robot's cell on its known map).

    Parameters
    ----------
    grid : ndarray of bool
        The known map (copied).
    start, goal : tuple of int
        Validated cells.
    algorithm : str
        One of :data:`GRID_PLANNERS`.
    conventions : Conventions
    options : dict
        Further keyword arguments of :func:`astar_study.search` (``weight``, ...).
    """

    def __init__(self, grid, start, goal, algorithm, conventions, options):
        self.grid = np.array(grid, dtype=bool, order="C")
        self.start, self.goal = tuple(start), tuple(goal)
        self.algorithm, self.conventions, self.options = algorithm, conventions, options
        self.expanded_total = 0

    def update(self, cells, blocked) -> None:
        """Set the known state of ``cells`` (k x 2) to ``blocked`` (a bool or k bools)."""
        cells = np.asarray(cells, dtype=np.int64).reshape(-1, 2)
        self.grid[cells[:, 0], cells[:, 1]] = blocked

    def move_to(self, cell) -> None:
        """The robot now stands on ``cell``."""
        self.start = tuple(cell)

    def plan(self) -> SearchResult:
        """A path from the robot's cell to the goal on the known map."""
        if self.grid[self.goal]:  # a known map may block the goal: no path, not an error
            return SearchResult._of(False, np.empty((0, 2), np.int64), math.nan, math.nan,
                                    (0, 0, 0, 0), None, self.algorithm, self.conventions)
        res = search(self.grid, self.start, self.goal, self.algorithm, self.conventions,
                     **self.options)
        self.expanded_total += res.expanded
        return res


def _count(value, name: str, lowest: int = 0) -> int:
    """A whole number >= ``lowest`` as an int, or raise :class:`NavigationError`."""
    if isinstance(value, (bool, np.bool_)):
        raise NavigationError(f"{name} must be a whole number >= {lowest}, got {value!r}")
    try:
        number = int(value)
        whole = number == value
    except (TypeError, ValueError, OverflowError):
        whole = False
    if not whole:
        raise NavigationError(f"{name} must be a whole number >= {lowest}, got {value!r}")
    if number < lowest:
        raise NavigationError(f"{name} must be >= {lowest}, got {number}")
    return number


def _known_map(known, shape) -> np.ndarray:
    """The robot's initial map: all free by default, else a checked copy of ``known``."""
    if known is None:
        return np.zeros(shape, dtype=bool)
    try:
        arr = as_grid(known)
    except GridError as exc:
        raise GridError(f"known: {exc}") from None
    if arr.shape != shape:
        raise NavigationError(f"known has shape {arr.shape} but the true map has shape "
                              f"{shape}; pass one known state per cell (True = obstacle)")
    return np.array(arr, dtype=bool, order="C")  # a copy: the robot writes into it


def _make_planner(planner, known, start, goal, conv, options):
    """The planner object of name ``planner`` on the known map (checked names)."""
    if planner == "dstar_lite":
        if options:
            raise NavigationError(f"dstar_lite takes no search options, got {sorted(options)}")
        try:
            from .replanning import DStarLite
        except ImportError:  # pragma: no cover - the module ships with the package
            raise AlgorithmError("dstar_lite: astar_study.replanning is not available in "
                                 "this installation; use a from-scratch planner "
                                 f"({list(GRID_PLANNERS)})") from None
        if not known[goal]:
            return DStarLite(known, start, goal, conventions=conv)
        # D* Lite starts with a free goal; a known map that blocks it is an update
        free_goal = known.copy()
        free_goal[goal] = False
        planner = DStarLite(free_goal, start, goal, conventions=conv)
        planner.update(np.array([goal], np.int64), True)
        return planner
    return FromScratch(known, start, goal, planner, conv, options)


def _check_planner(planner) -> None:
    if isinstance(planner, str) and planner in THETAS:
        raise AlgorithmError(
            f"planner {planner!r} plans any-angle segments, which a robot moving cell by "
            "cell cannot follow move by move (the cells it would cross cost more than the "
            "segment); plan with a grid planner and shorten the path with ast.smooth, or "
            f"choose one of {list(PLANNERS)}")
    if not isinstance(planner, str) or planner not in PLANNERS:
        raise AlgorithmError(f"unknown planner {planner!r}; choose one of {list(PLANNERS)}")


def _sense(known, true, cells, sensed_at, moves):
    """Copy the true state of ``cells`` (k x 2, in the grid) into ``known``; return the
    cells whose known state changed and their new state (blocked)."""
    r, c = cells[:, 0], cells[:, 1]
    diff = known[r, c] != true[r, c]
    if sensed_at is not None:
        new = sensed_at[r, c] < 0
        sensed_at[r[new], c[new]] = moves
    if not diff.any():
        return None
    changed = cells[diff]
    blocked = true[changed[:, 0], changed[:, 1]]
    known[changed[:, 0], changed[:, 1]] = blocked
    return changed, blocked


def _sense_disk(known, true, cell, radius, sensed_at, moves):
    """:func:`_sense` of every cell within Chebyshev distance ``radius`` of ``cell``
    (inside the grid), compared as one window of the two maps."""
    r, c = cell
    r0, c0 = max(r - radius, 0), max(c - radius, 0)
    r1, c1 = min(r + radius + 1, true.shape[0]), min(c + radius + 1, true.shape[1])
    if sensed_at is not None:
        window = sensed_at[r0:r1, c0:c1]
        window[window < 0] = moves
    diff = known[r0:r1, c0:c1] != true[r0:r1, c0:c1]
    if not diff.any():
        return None
    changed = np.argwhere(diff)
    changed[:, 0] += r0
    changed[:, 1] += c0
    blocked = true[changed[:, 0], changed[:, 1]]
    known[changed[:, 0], changed[:, 1]] = blocked
    return changed, blocked


def _move_cells(a, b) -> np.ndarray:
    """The cells a move from ``a`` to ``b`` reads: ``b``, and for a diagonal the two
    orthogonal cells its corner rule reads."""
    (r, c), (nr, nc) = a, b
    if r != nr and c != nc:
        return np.array([[nr, nc], [nr, c], [r, nc]], np.int64)
    return np.array([[nr, nc]], np.int64)


def plan_valid(known, path, corner: str) -> bool:
    """Whether every cell of ``path`` (k x 2) is free on ``known`` and every diagonal
    step passes its corner under the rule ``corner``."""
    if known[path[:, 0], path[:, 1]].any():
        return False
    if corner == "allowed" or len(path) < 2:
        return True
    step = np.diff(path, axis=0)
    diag = (step[:, 0] != 0) & (step[:, 1] != 0)
    if not diag.any():
        return True
    p, s = path[:-1][diag], step[diag]
    a = known[p[:, 0] + s[:, 0], p[:, 1]]
    b = known[p[:, 0], p[:, 1] + s[:, 1]]
    return not ((a | b) if corner == "never" else (a & b)).any()


#: The search options a compiled run of a from-scratch planner takes (those of
#: :func:`astar_study.search.kernel_plan`); with any other, the loop runs in Python.
COMPILED_OPTIONS = ("weight", "optimal_child", "compare", "reopen", "penalty_on_update",
                    "penalty_scale", "parent_weight")
#: How a compiled run ended (astar_study.kernels.robot) as NavigationResult.reason.
_REASONS = {robot.REACHED: "", robot.UNREACHABLE: "unreachable",
            robot.MAX_STEPS: "max_steps"}


def compiled_ok(planner: str, options: dict, record: bool) -> bool:
    """Whether :func:`navigate` can run the loop as one compiled call
    (:mod:`astar_study.kernels.robot`): D* Lite, or a planner of the best-first family
    (not JPS, which has a kernel of its own) with options of :data:`COMPILED_OPTIONS`
    only; never with ``record``."""
    if record:
        return False
    if planner == "dstar_lite":
        return True
    return planner in BEST_FIRST and set(options) <= set(COMPILED_OPTIONS)


def _drive_dstar(agent, true, conv, radius, limit, every_change):
    """A compiled run of the D* Lite planner ``agent`` (built, not yet planned):
    (how, trajectory, straight, diagonal, expanded per plan); None, and nothing done,
    for an object with D* Lite's interface but not its kernels' state (a stand-in: the
    Python loop drives it)."""
    if getattr(agent, "_field", None) is None:
        return None
    drive = (true.reshape(-1), true.shape[0], true.shape[1], radius, limit, every_change,
             conv.codes()[3], conv.codes()[1])
    out = robot.dstar_drive(agent._field, agent._rule, agent._ends(), agent._heap,
                            (agent._trail, agent._togo, agent._m), drive)
    how, trajectory, straight, diagonal, per_plan = out[:5]
    agent._trail, agent._togo, agent._m, agent._km, agent._kmc, cell = out[5:]
    agent._start = agent._last = (int(cell) // true.shape[1], int(cell) % true.shape[1])
    agent.expanded_total += int(per_plan.sum())
    agent._release()  # (the planner is navigate's own: its arrays go to the next one)
    if how == robot.FAILED:
        raise SearchError(f"dstar_lite: the g values do not lead from {agent._start} to "
                          f"{agent._goal}; this is a bug, please report it with the map")
    return how, trajectory, straight, diagonal, per_plan


def _drive_search(planner, known, true, s, t, conv, options, radius, limit, every_change):
    """A compiled run replanning with the best-first ``planner`` on ``known`` (sensed
    into): (how, trajectory, straight, diagonal, expanded per plan), or None where the
    search failed (a parent cycle, or no memory: the Python loop then says so)."""
    args, live = kernel_plan(planner, conv, **options)
    queues = queue_args(args)
    rows, cols = true.shape
    ws = for_best_first(rows, cols, args, False, live)
    cells, base, open_list = ws.search_args(ws.take())
    query = (known.reshape(-1), np.int64(rows), np.int64(cols),
             np.int64(s[0] * cols + s[1]), np.int64(t[0] * cols + t[1]))
    drive = (true.reshape(-1), rows, cols, radius, limit, every_change, conv.codes()[3],
             conv.codes()[1])
    out = robot.search_drive(search_function(args, False, queues), query, args, cells,
                             base, open_list, queues, drive)
    how, trajectory, straight, diagonal, per_plan, stamp, heap = out
    ws.next_base = int(stamp)
    ws.keep_heap(*heap)
    if how == robot.FAILED:
        return None
    return how, trajectory, straight, diagonal, per_plan


def navigate(true_grid, start, goal, planner="dstar_lite", sensor_radius=1, known=None,
             conventions="movingai", max_steps=None, *, options=None, replan="path",
             record=False, compiled=None) -> NavigationResult:
    """Drive a robot from ``start`` to ``goal`` through terrain it discovers as it goes.

    The loop (Koenig and Likhachev 2005): the robot senses every cell within
    ``sensor_radius`` (Chebyshev) of its cell, at the start and after each move, and
    writes the true state of those cells into its known map; the planner gets every
    cell whose known state changed (``update``). Before a move it also senses the cells
    the move reads (the cell entered and, for a diagonal, the two cells beside it that
    the corner rule reads; with a radius of 1 or more they are sensed already), so that
    every move it makes is legal on the true map. It then takes the first move of its
    current plan.

    When it replans (``replan="path"``, the default): after sensing, the robot plans
    again (``plan``) exactly when a cell of the known map turned free (a ``known``
    obstacle that is not one), or when the remaining plan, from the robot's cell to the
    goal, is no longer legal on the known map: one of its cells turned blocked, or a
    cell beside one of its diagonal moves did so that the corner rule now forbids the
    move. Otherwise it keeps its plan: new obstacles off the plan cannot make a shorter
    path, so with an optimal planner the plan it follows is always optimal on its known
    map. With ``replan="change"`` it plans again after every sensing that changed its
    known map (D* Lite's loop in Koenig and Likhachev's paper). The rule is the same for
    every planner; D* Lite gets the same updates and repairs its search where the others
    start over.

    Parameters
    ----------
    true_grid : array_like of bool or numbers, shape (rows, cols)
        The true obstacle map (nonzero / True = obstacle).
    start, goal : tuple of int
        (row, col), free cells of the true map.
    planner : str
        ``"dstar_lite"`` (incremental, :class:`astar_study.replanning.DStarLite`) or a
        from-scratch planner of :data:`GRID_PLANNERS` (``"astar"``, ``"improved_astar"``,
        ``"modified_astar"``, ``"weighted_astar"``, ``"jps"``, ...). Theta* and Lazy
        Theta* are refused: their any-angle segments are not moves a cell-by-cell robot
        can follow (plan on the grid and shorten with :func:`astar_study.smooth`).
    sensor_radius : int
        >= 0; 0 senses the robot's cell and the cells of its next move only.
    known : array_like of bool, shape (rows, cols), optional
        The robot's map at the start (True = obstacle); default all free. Cells it
        marks blocked that are free are treated as obstacles until sensed, so
        ``"unreachable"`` then means unreachable on the known map only.
    conventions : str or Conventions
        Moves, costs, corner rule and the planner's search rules; default
        ``"movingai"``.
    max_steps : int, optional
        At most this many moves (>= 0); then the result has ``reached=False`` and
        ``reason="max_steps"``. Default: no limit (the loop ends: each cell's known state
        changes at most once, and between changes the robot follows one finite plan).
    options : dict, optional
        Keyword options of :func:`astar_study.search` for a from-scratch planner
        (``weight`` of weighted A*, ...).
    replan : {"path", "change"}
        When to plan again: when the known map's changes make the remaining plan illegal
        or free a cell (default), or after every change.
    record : bool
        Keep every plan and the move at which each cell was first sensed
        (``plans``, ``sensed_at``), for drawing a run.
    compiled : bool or None
        Run the whole loop as one compiled call (:mod:`astar_study.kernels.robot`: the
        same kernels, the same steps, the same trajectory, plans and counts as the Python
        loop, without a Python call per step): None (default) where it can
        (:func:`compiled_ok`: D* Lite, or a best-first planner with the options of
        :data:`COMPILED_OPTIONS`, and no ``record``), True to insist, False for the
        Python loop. Compiled, ``plan_time_s`` is the whole loop's time (sensing
        included) and the planner's construction.

    Returns
    -------
    NavigationResult

    Raises
    ------
    GridError, EndpointError, ConventionError
        A bad true map; start or goal outside it or on a true obstacle; bad conventions.
    AlgorithmError
        An unknown planner (the message lists them), an any-angle one, bad ``options``,
        or conventions the planner does not support.
    NavigationError
        ``sensor_radius`` or ``max_steps`` negative or not whole, ``known`` of another
        shape than the true map, options given to dstar_lite, an unknown ``replan``,
        ``compiled=True`` where the loop cannot run compiled (:func:`compiled_ok`).
    ReplanningError
        dstar_lite under conventions whose heuristic is not consistent for their moves
        (the ``thesis`` preset's Manhattan h on 8 neighbours, for one).

    Notes
    -----
    D* Lite and repeated A* both follow an optimal plan of the known map at every move,
    but the two travel the same cost only when their plans agree: where several paths
    are optimal, D* Lite (searching from the goal) and A* (from the robot) break the tie
    differently, the robot senses different cells and the runs part. With the true map
    known from the start (``known=true_grid``) both travel its optimal cost.

    Examples
    --------
    >>> import numpy as np, astar_study as ast
    >>> grid = np.zeros((6, 6), bool); grid[1:5, 3] = True
    >>> res = ast.navigate(grid, (3, 0), (3, 5), planner="astar")
    >>> res.reached, res.moves, res.replans, res.expanded_per_plan.tolist()
    (True, 10, 2, [6, 13, 15])
    """
    t0 = time.perf_counter()
    _check_planner(planner)
    true = as_grid(true_grid)
    conv = as_conventions(conventions)
    s = as_cell(start, true, "start")
    t = as_cell(goal, true, "goal")
    radius = _count(sensor_radius, "sensor_radius")
    limit = None if max_steps is None else _count(max_steps, "max_steps")
    if options is not None and not isinstance(options, dict):
        raise NavigationError(f"options must be a dict of search options, got "
                              f"{type(options).__name__}")
    options = dict(options or {})
    if replan not in REPLAN_RULES:
        raise NavigationError(f"unknown replan {replan!r}; choose one of {list(REPLAN_RULES)}")
    every_change = replan == "change"
    if compiled not in (None, True, False):
        raise NavigationError(f"compiled must be None, True or False, got {compiled!r}")
    fast = compiled_ok(planner, options, record)
    if compiled is True and not fast:
        raise NavigationError(
            f"compiled=True: planner {planner!r} with options {sorted(options)} and "
            f"record={record} runs only in Python; the compiled loop takes dstar_lite, or "
            f"a planner of {list(BEST_FIRST)} with options among {list(COMPILED_OPTIONS)}, "
            "without record (or pass compiled=None)")
    known_map = _known_map(known, true.shape)
    sensed_at = np.full(true.shape, -1, np.int64) if record else None
    _sense_disk(known_map, true, s, radius, sensed_at, 0)

    tp = time.perf_counter()
    agent = None
    if fast and compiled is not False:
        limit_code = -1 if limit is None else min(limit, 1 << 62)  # (int64 in the loop)
        reach = min(radius, sum(true.shape))  # (a larger radius senses the same cells)
        if planner == "dstar_lite":
            agent = _make_planner(planner, known_map, s, t, conv, options)
            run = _drive_dstar(agent, true, conv, reach, limit_code, every_change)
        else:  # (on a copy: a failed run starts over in Python, from the first sensing)
            run = _drive_search(planner, known_map.copy(), true, s, t, conv, options,
                                reach, limit_code, every_change)
        if run is not None:
            plan_time = time.perf_counter() - tp
            how, trajectory, straight, diagonal, per_plan = run
            return _result(how, trajectory, straight, diagonal, per_plan, conv, planner,
                           radius, t0, plan_time)
    if agent is None:
        agent = _make_planner(planner, known_map, s, t, conv, options)
    res = agent.plan()
    plan_time = time.perf_counter() - tp
    expanded = [res.expanded]
    plans = [(0, res.path)] if record else None
    path, i = res.path, 0  # the plan, and the robot's index on it
    cur = s
    trajectory = [s]
    straight = diagonal = 0
    reason = ""
    while cur != t:
        if not res.found:
            reason = "unreachable"
            break
        if limit is not None and len(trajectory) - 1 >= limit:
            reason = "max_steps"
            break
        nxt = (int(path[i + 1, 0]), int(path[i + 1, 1]))
        moves = len(trajectory) - 1
        # with a radius of 1 or more the move's cells were sensed with the robot's own
        changes = None if radius else _sense(known_map, true, _move_cells(cur, nxt),
                                             sensed_at, moves)
        if changes is None:  # the move is legal on the true map: make it
            tp = time.perf_counter()
            agent.move_to(nxt)
            plan_time += time.perf_counter() - tp
            if cur[0] != nxt[0] and cur[1] != nxt[1]:
                diagonal += 1
            else:
                straight += 1
            cur = nxt
            i += 1
            trajectory.append(cur)
            changes = _sense_disk(known_map, true, cur, radius, sensed_at, moves + 1)
            if changes is None:
                continue
        cells, blocked = changes
        tp = time.perf_counter()
        agent.update(cells, blocked)
        if every_change or not blocked.all() or not plan_valid(known_map, path[i:],
                                                                conv.corner_cutting):
            res = agent.plan()
            expanded.append(res.expanded)
            path, i = res.path, 0
            if record:
                plans.append((len(trajectory) - 1, res.path))
        plan_time += time.perf_counter() - tp

    return _result(reason, np.asarray(trajectory, dtype=np.int64), straight, diagonal,
                   np.asarray(expanded, dtype=np.int64), conv, planner, radius, t0,
                   plan_time, plans, sensed_at)


def _result(how, trajectory, straight, diagonal, per_plan, conv, planner, radius, t0,
            plan_time, plans=None, sensed_at=None) -> NavigationResult:
    """The :class:`NavigationResult` of a run (``how``: a reason, or a code of
    :mod:`astar_study.kernels.robot`); ``diagonal`` counts the diagonal moves where steps
    are octile (the compiled loop counts them as straight otherwise)."""
    reason = how if isinstance(how, str) else _REASONS[int(how)]
    if conv.step_cost == "octile":
        cost = float(straight) + SQRT2 * float(diagonal)
    else:
        cost = float(straight + diagonal)
    return NavigationResult(
        reached=reason == "", reason=reason, trajectory=trajectory, cost=cost,
        moves=len(trajectory) - 1, replans=len(per_plan) - 1,
        expanded=int(per_plan.sum()), expanded_per_plan=per_plan,
        time_s=time.perf_counter() - t0, plan_time_s=plan_time, planner=planner,
        conventions=conv, sensor_radius=radius, plans=plans, sensed_at=sensed_at)
