"""Replanning on a map that changes: D* Lite (a moving robot) and LPA* (a fixed start).

Both keep their search between calls and, after :meth:`update` changes cells of the
known map, re-expand only what the change can affect (the kernels are in
:mod:`astar_study.kernels.dstar`; the queue is the keyed heap of
:mod:`astar_study.kernels.keyed`).

>>> import numpy as np, astar_study as ast
>>> planner = ast.DStarLite(np.zeros((5, 5), bool), (0, 0), (4, 4))
>>> planner.plan().cost == 4 * 2 ** 0.5
True
>>> planner.update([(1, 1), (2, 2)], True)
>>> round(planner.plan().cost, 3)  # round the wall: 4 + 2 sqrt 2
6.828

References
----------
S. Koenig and M. Likhachev, "Fast Replanning for Navigation in Unknown Terrain", IEEE
Transactions on Robotics 21(3), 2005 (D* Lite, Fig. 4: the optimised version); S. Koenig,
M. Likhachev and D. Furcy, "Lifelong Planning A*", Artificial Intelligence 155, 2004.
"""

from __future__ import annotations

import math
import threading

import numpy as np

from .conventions import Conventions, as_conventions
from .errors import ReplanningError, SearchError
from .kernels import dstar, keyed
from .kernels.moves import SQRT2, corner_ok_py
from .results import SearchResult
from .search import NO_COSTS, _as_pair, as_cell, as_costs, as_grid

#: The heuristics the replanners take for each (connectivity, step cost): the consistent
#: ones, h(s) <= c(s, s') + h(s') for every move, which D* Lite's and LPA*'s optimality
#: needs, that are sums of moves (the kernels keep keys exact as move counts:
#: astar_study.kernels.dstar). Euclidean is consistent where octile is, and octile
#: dominates it.
CONSISTENT = {
    (4, "unit"): ("zero", "manhattan", "octile", "chebyshev"),
    (4, "octile"): ("zero", "manhattan", "octile", "chebyshev"),
    (8, "unit"): ("zero", "chebyshev"),
    (8, "octile"): ("zero", "chebyshev", "octile"),
}


def check_consistent(conv: Conventions, name: str) -> None:
    """Raise :class:`ReplanningError` unless ``conv.heuristic`` is consistent for its
    moves (:data:`CONSISTENT`)."""
    ok = CONSISTENT[(conv.connectivity, conv.step_cost)]
    if conv.heuristic == "euclidean":
        raise ReplanningError(
            f"{name}: the euclidean heuristic is not supported: its keys are not sums of "
            "moves, which the kernels keep exact (a tie broken by rounding can stop the "
            f"search too early); use one of {list(ok)} (octile dominates euclidean)")
    if conv.heuristic not in ok:
        raise ReplanningError(
            f"{name}: heuristic {conv.heuristic!r} is not consistent with "
            f"connectivity={conv.connectivity} and step_cost={conv.step_cost!r} (it "
            "overestimates a move), and an incremental search with it returns paths that "
            f"are not the shortest; use one of {list(ok)}, e.g. "
            f"conventions.replace(heuristic={ok[-1]!r})")


#: Per thread, the per-cell arrays of a planner that :func:`astar_study.navigate` has
#: finished with (:meth:`LPAStar._release`), for the next planner of as many cells.
_spare = threading.local()


def _state_arrays(n: int, exact: bool) -> tuple:
    """(g, rhs, gc, rc, onpath, heap) for a planner of ``n`` cells (``gc``, ``rc`` and
    ``onpath`` of one cell where not ``exact``): the thread's spare set where it has one
    of this size, else fresh. Either way :func:`~astar_study.kernels.dstar.initialize`
    sets every value: reuse only spares the fresh memory's page faults (4 MB on a
    256 x 256 map, a millisecond), as :mod:`astar_study.workspace` does for A*."""
    spare = getattr(_spare, "arrays", None)
    if spare is not None and spare[0] == (n, exact):
        _spare.arrays = None
        return spare[1]
    m = n if exact else 1
    return (np.empty(n, dtype=np.float64), np.empty(n, dtype=np.float64),
            np.empty(m, dtype=np.int64),  # move counts (exact keys)
            np.empty(m, dtype=np.int64), np.empty(m, dtype=np.int32),  # the trail's cells
            keyed.keyed_heap(n))


_BOOL = np.dtype(bool)
_TRUE = np.ones(1, dtype=bool)  # one value for every cell of an update
_FALSE = np.zeros(1, dtype=bool)


class LPAStar:
    """Lifelong Planning A*: shortest paths from a fixed start to a goal on a grid whose
    cells change between plans.

    Parameters
    ----------
    grid : array_like of bool or numbers, shape (rows, cols)
        The known map; nonzero / True is an obstacle. The planner keeps a copy.
    start, goal : tuple of int
        ``(row, col)``; the start must be free (and stays so: :meth:`update` refuses to
        block it); the goal must be free now, and may be blocked by an update.
    conventions : str or Conventions
        Connectivity, step cost, heuristic and corner rule as for :func:`search`. The
        heuristic must be consistent for the moves (:data:`CONSISTENT`: on 8 neighbours
        with unit steps only ``chebyshev`` and ``zero``; with octile steps ``octile``,
        ``chebyshev``, ``zero``; on 4 neighbours any but ``euclidean``), else
        :class:`ReplanningError`: with an inconsistent h the incremental search's
        termination test no longer proves g(target) optimal. ``euclidean`` is refused
        too: the kernels keep keys exact as move counts, which it is not. ``goal_test`` and
        ``tie_break`` do not apply: the search stops by its own test (the target's key
        no larger than the queue's least, and the target not underconsistent: the goal
        test on expansion of an incremental search), and equal keys (k1, k2) are ordered
        by cell id.
    costs : array_like of float, shape (rows, cols), optional
        A costmap, as :func:`search` takes it (``conventions.cost_rule`` prices a move;
        ``inf`` blocks a cell). Every h is scaled by the smallest cost of a free cell at
        construction, so an update may not give a free cell a smaller cost. A grid
        obstacle later freed by ``update(cells, False)`` costs its value in ``costs``,
        or that smallest cost where the value is not finite or below it.

    Attributes
    ----------
    start, goal : tuple of int
    grid : ndarray of bool
        A copy of the known map.
    conventions : Conventions
    expanded_total : int
        Expansions over every :meth:`plan` so far.

    Notes
    -----
    State: per cell g and rhs (float64), the known map (1 byte), the keyed heap's
    record (k1, k2, cell and a word of padding: 32 bytes, two siblings to a cache line)
    and the cell's heap position (4 bytes), and without a costmap g and rhs again as
    exact move counts and the cell's index on the last path (8 + 8 + 4 bytes): 73 bytes
    per cell; on a costmap 53 plus the costs' 8, 61 (:meth:`state_bytes`). Plus the
    last path's cells and their costs to go, which the next plan joins (16 bytes per
    place of a buffer of 64 + 2 (rows + cols) places, doubled when a path needs more).
    """

    _toward = False  # LPA*: rhs looks back at the start
    _name = "lpa_star"

    def __init__(self, grid, start, goal, conventions="movingai", costs=None):
        arr = as_grid(grid)
        conv = as_conventions(conventions)
        check_consistent(conv, type(self).__name__)
        self._shape = arr.shape
        rows, cols = arr.shape
        if costs is not None:
            cm = as_costs(costs, arr)
            blocked = np.array(cm.blocked, dtype=bool, order="C")
            flat = np.array(costs, dtype=np.float64).reshape(-1)
            smallest = cm.smallest
            # (only obstacles can hold these: a free cell costs at least the smallest)
            flat[~(np.isfinite(flat) & (flat >= smallest))] = smallest
            self._floor = smallest
        else:
            blocked = arr.copy()
            flat = NO_COSTS
            smallest = 1.0
            self._floor = None
        s = as_cell(start, blocked, "start")
        t = as_cell(goal, blocked, "goal")
        self._blocked = blocked.reshape(-1)
        self._costs = flat
        self._conv = conv
        exact = flat is NO_COSTS
        self._rule = (conv.connectivity, conv.codes()[1], conv.codes()[2], conv.codes()[3],
                      self._toward, conv.cost_rule == "mean",
                      float(smallest), exact)
        n = rows * cols
        self._g, self._rhs, self._gc, self._rc, self._onpath, self._heap = \
            _state_arrays(n, exact)
        self._meta = np.empty(2, dtype=np.int64)
        # the trail: the last path from the source, its costs to the source, its length
        self._trail = np.empty(64 + 2 * (rows + cols), dtype=np.int64)
        self._togo = np.empty_like(self._trail)
        self._m = 0
        self._start = s
        self._goal = t
        self._km = 0.0
        self._kmc = 0
        self.expanded_total = 0
        self._field = (self._blocked, self._costs, rows, cols, self._g, self._rhs, self._gc,
                       self._rc, self._onpath, self._meta)  # the kernels' Field, for life
        dstar.initialize(self._field, self._rule, self._ends(), self._heap)

    def _release(self) -> None:
        """Hand the per-cell arrays to the thread's next planner of as many cells
        (:func:`_state_arrays`); this planner is unusable after (navigate's, at the end
        of a run)."""
        exact = self._rule[7]
        _spare.arrays = ((self._g.shape[0], exact),
                         (self._g, self._rhs, self._gc, self._rc, self._onpath, self._heap))
        self._field = self._heap = None

    # -- the kernels' arguments

    def _flat(self, cell):
        return cell[0] * self._shape[1] + cell[1]

    def _ends(self):
        """(source, target, k_m): LPA* searches from the start toward the goal."""
        return (self._flat(self._start), self._flat(self._goal), 0.0, 0)

    # -- public face
    @property
    def start(self) -> tuple:
        return self._start

    @property
    def goal(self) -> tuple:
        return self._goal

    @property
    def conventions(self) -> Conventions:
        return self._conv

    @property
    def grid(self) -> np.ndarray:
        """A copy of the known map, (rows, cols) bool, True = obstacle."""
        return self._blocked.reshape(self._shape).copy()

    @property
    def costs(self) -> np.ndarray | None:
        """A copy of the known costmap (inf where blocked), or None."""
        if self._costs is None:
            return None
        out = self._costs.copy()
        out[self._blocked] = np.inf
        return out.reshape(self._shape)

    def state_bytes(self) -> int:
        """Bytes of the per-cell state (Notes)."""
        arrays = (self._g, self._rhs, self._gc, self._rc, self._onpath, self._blocked,
                  self._trail, self._togo, *self._heap[:2])
        extra = self._costs.nbytes if self._costs is not None else 0
        return sum(a.nbytes for a in arrays) + extra

    def plan(self) -> SearchResult:
        """Bring the search up to date and return the current shortest path.

        Returns
        -------
        SearchResult
            ``path`` from the robot's (the start's) cell to the goal, ``cost`` (``nan``
            and ``found`` False when the known map does not connect them), ``expanded``
            of this call (over- and underconsistent expansions), ``generated`` the
            queue insertions of this call, ``pushes`` insertions and key changes,
            ``reopened`` the underconsistent expansions (cells whose settled g was
            raised). ``algorithm`` is ``"dstar_lite"`` or ``"lpa_star"``.
        """
        self._before_plan()
        counts, status, path, cost, length, self._trail, self._togo, self._m = dstar.plan(
            self._field, self._rule, self._ends(), self._heap, self._trail, self._togo,
            self._m)
        self.expanded_total += counts[0]
        if status == dstar.BROKEN:
            raise SearchError(f"{self._name}: the g values do not lead from "
                              f"{self._start} to {self._goal}; this is a bug, please "
                              "report it with the map and the updates")
        if status == dstar.FOUND:
            return SearchResult._of(True, path, cost, length, counts, None, self._name,
                                    self._conv)
        return SearchResult._of(False, path, math.nan, math.nan, counts, None, self._name,
                                self._conv)

    def _before_plan(self):
        pass

    def update(self, cells, blocked=None, *, costs=None) -> None:
        """Change cells of the known map.

        Parameters
        ----------
        cells : array_like of int, shape (k, 2) or (2,)
            ``(row, col)`` cells, inside the map.
        blocked : bool or array_like of k bools, optional
            True: the cell becomes an obstacle; False: free (at its known cost, on a
            costmap).
        costs : float or array_like of k floats, optional (keyword)
            On a planner built with ``costs``: the cells' new costs, each finite and at
            least the smallest cost the planner was built with, or ``inf`` to block.
            Give ``blocked`` or ``costs``, not both.

        Raises
        ------
        ReplanningError
            Cells outside the map or not integer pairs, a value count that does not
            match, blocking the robot's cell (the start), ``costs`` without a costmap,
            or a cost below the floor.
        """
        name = type(self).__name__
        if (blocked is None) == (costs is None):
            raise ReplanningError(f"{name}.update: give either blocked (True/False per "
                                  "cell) or costs= (new cell costs), exactly one of them")
        arr = self._cell_array(cells, name)
        k = arr.shape[0]
        if k == 0:
            return
        force = False
        if costs is not None:
            new_costs = self._cost_values(costs, k, name)
            values = new_costs == np.inf
        elif blocked is True or blocked is False or type(blocked) is np.bool_:
            values = _TRUE if blocked else _FALSE
        else:
            values = self._blocked_values(blocked, k, name)
        if costs is not None:  # checked in full before the costs are written
            self._check_cells(arr, values, name)
            flat = arr[:, 0] * self._shape[1] + arr[:, 1]
            keep = ~values
            self._costs[flat[keep]] = new_costs[keep]
            force = True
        self._before_update()
        status, i = dstar.update(self._field, self._rule, self._ends(), self._heap, arr,
                                 values, self._flat(self._start), force)
        if status != dstar.UPDATED:
            self._raise_bad_cell(status, arr[i], name)


    def _check_cells(self, arr, values, name):
        """The kernel's checks (:func:`~astar_study.kernels.dstar.update`), in Python."""
        rows, cols = self._shape
        outside = ((arr[:, 0] < 0) | (arr[:, 0] >= rows) | (arr[:, 1] < 0)
                   | (arr[:, 1] >= cols))
        if outside.any():
            self._raise_bad_cell(dstar.OUTSIDE, arr[np.argmax(outside)], name)
        robot = (arr[:, 0] == self._start[0]) & (arr[:, 1] == self._start[1]) & values
        if robot.any():
            self._raise_bad_cell(dstar.ROBOT_BLOCKED, arr[np.argmax(robot)], name)

    def _raise_bad_cell(self, status, cell, name):
        rows, cols = self._shape
        cell = (int(cell[0]), int(cell[1]))
        if status == dstar.OUTSIDE:
            raise ReplanningError(
                f"{name}.update: cell {cell} is outside the map of shape {self._shape} "
                f"(rows 0..{rows - 1}, cols 0..{cols - 1}); update only cells inside the "
                "map (nothing was changed)")
        raise ReplanningError(
            f"{name}.update: cell {cell} is the robot's own cell and cannot become an "
            "obstacle; a robot senses its own cell as free (move it first; nothing was "
            "changed)")

    @staticmethod
    def _cell_array(cells, name):
        """``cells`` as a C-contiguous (k, 2) int64 array, or ReplanningError."""
        if type(cells) is np.ndarray:
            arr = cells
        else:
            try:
                arr = np.asarray(cells)
            except Exception as exc:
                raise ReplanningError(f"{name}.update: cells is not an array of (row, col) "
                                      f"pairs: {exc}") from None
        if arr.ndim == 1 and arr.shape[0] == 2:
            arr = arr.reshape(1, 2)
        if arr.size == 0:
            arr = arr.reshape(0, 2)
        if arr.ndim != 2 or arr.shape[1] != 2:
            raise ReplanningError(f"{name}.update: cells must have shape (k, 2) of (row, "
                                  f"col) pairs, got shape {arr.shape}")
        kind = arr.dtype.kind
        if kind not in "iu" and not (kind == "f" and np.all(arr == np.floor(arr))):
            raise ReplanningError(f"{name}.update: cells must be integer (row, col) pairs, "
                                  f"got dtype {arr.dtype}")
        if arr.dtype != np.int64 or not arr.flags.c_contiguous:
            arr = np.ascontiguousarray(arr, dtype=np.int64)
        return arr

    def _before_update(self):
        pass

    @staticmethod
    def _blocked_values(blocked, k, name):
        if type(blocked) is np.ndarray and blocked.dtype is _BOOL and blocked.shape == (k,):
            return np.ascontiguousarray(blocked)  # the common case, without the checks
        vals = np.asarray(blocked)
        if vals.dtype.kind not in "biu" or not np.all((vals == 0) | (vals == 1)):
            raise ReplanningError(f"{name}.update: blocked must be a bool or k bools (True "
                                  f"= obstacle), got {blocked!r}")
        vals = np.broadcast_to(vals.astype(bool), (k,)) if vals.ndim == 0 else vals
        if vals.shape != (k,):
            raise ReplanningError(f"{name}.update: blocked has shape {vals.shape} but there "
                                  f"are {k} cells; pass one bool, or one per cell")
        return np.array(vals, dtype=bool)

    def _cost_values(self, costs, k, name):
        if self._costs is None:
            raise ReplanningError(f"{name}.update: costs= needs a planner built with a "
                                  "costmap (costs=...); this one has none, so pass "
                                  "blocked=True/False instead")
        try:
            vals = np.asarray(costs, dtype=np.float64)
        except (TypeError, ValueError):
            raise ReplanningError(f"{name}.update: costs must be numbers, got {costs!r}") \
                from None
        vals = np.broadcast_to(vals, (k,)) if vals.ndim == 0 else vals
        if vals.shape != (k,):
            raise ReplanningError(f"{name}.update: costs has shape {vals.shape} but there "
                                  f"are {k} cells; pass one cost, or one per cell")
        bad = np.isnan(vals) | (vals < self._floor)
        if bad.any():
            raise ReplanningError(
                f"{name}.update: cost {vals[np.argmax(bad)]} is NaN or below "
                f"{self._floor:g}, the smallest cost the planner was built with (its "
                "heuristic is scaled by it, and would overestimate); give costs >= it, "
                "inf to block, or build a new planner")
        return np.array(vals)


class DStarLite(LPAStar):
    """D* Lite (Koenig and Likhachev 2005, Fig. 4, optimised, with the key modifier k_m):
    a robot's shortest path to a goal on a known map that changes as it moves.

    It searches from the goal toward the robot, so that its g values (distances to the
    goal) stay valid as the robot moves; after :meth:`update` only the cells whose
    distance changed and that can matter for the robot's cell are re-expanded. Parameters
    as :class:`LPAStar` (``start`` is the robot's first cell), with the same requirement
    of a consistent heuristic: D* Lite also needs h to obey the triangle inequality
    between robot positions, h(a, s) <= h(a, b) + h(b, s), for k_m to keep the queue's
    keys lower bounds; every heuristic of :data:`CONSISTENT` is a metric, so does.

    Among paths of equal cost, :meth:`plan` returns the one its g values give from the
    robot's cell: at each cell the first neighbour, in the package's neighbour order
    (row-major over the 3 x 3 block), of least move cost plus g. A* breaks the same ties
    by its ``tie_break`` rule instead, so the two may return different optimal paths on
    the same known map; a robot that follows them senses different cells, and the
    costs they travel in unknown terrain can then differ (each step is optimal for what
    it knows).

    Attributes
    ----------
    start : tuple of int
        The robot's current cell (:meth:`move_to` moves it).
    goal, grid, conventions, expanded_total
        As :class:`LPAStar`'s.

    Examples
    --------
    >>> import numpy as np, astar_study as ast
    >>> planner = ast.DStarLite(np.zeros((3, 3), bool), (0, 0), (2, 2))
    >>> planner.move_to(tuple(planner.plan().path[1])); planner.start
    (1, 1)
    """

    _toward = True  # D* Lite: rhs looks toward the goal
    _name = "dstar_lite"

    def __init__(self, grid, start, goal, conventions="movingai", costs=None):
        super().__init__(grid, start, goal, conventions, costs)
        self._last = self._start  # s_last of Fig. 4

    def _ends(self):
        """(source, target, k_m): D* Lite searches from the goal toward the robot."""
        return (self._flat(self._goal), self._flat(self._start), self._km, self._kmc)

    def _rebase(self):
        """Fig. 4's k_m += h(s_last, s_start); s_last = s_start, where the robot moved."""
        if self._last != self._start:
            h, counts = self._h_between(self._last, self._start)
            self._km += h
            self._kmc += counts  # packed counts add as pairs (fewer than 2**32 moves)
            self._last = self._start

    def _h_between(self, a, b):
        """h(a, b) as the kernel's keys have it, and its packed move counts (the kernel's
        heuristic_counts and octile_value, written out: equal floats bit for bit)."""
        dr, dc = abs(a[0] - b[0]), abs(a[1] - b[1])
        lo, hi = (dr, dc) if dr < dc else (dc, dr)
        kind = self._conv.heuristic
        if kind == "manhattan":
            straight, diagonal = dr + dc, 0
        elif kind == "octile":
            straight, diagonal = hi - lo, lo
        elif kind == "chebyshev":
            straight, diagonal = hi, 0
        else:
            straight, diagonal = 0, 0
        h = float(straight) + SQRT2 * float(diagonal)
        return h * self._rule[6], (straight << 32) | diagonal

    _before_plan = _rebase
    _before_update = _rebase

    def move_to(self, cell) -> None:
        """Move the robot to ``cell``, one legal move from its current cell on the known
        map (a neighbour under the connectivity, free, and allowed by the corner rule).

        Raises
        ------
        ReplanningError
            If ``cell`` is not a (row, col) pair, is outside the map, is not a neighbour,
            is an obstacle on the known map, or the corner rule forbids the move.
        """
        name = "DStarLite.move_to"
        try:
            r, c = _as_pair(cell, "cell")
        except Exception as exc:
            raise ReplanningError(f"{name}: {exc}") from None
        rows, cols = self._shape
        if not (0 <= r < rows and 0 <= c < cols):
            raise ReplanningError(f"{name}: cell {(r, c)} is outside the map of shape "
                                  f"{self._shape}; move to a neighbour inside it")
        sr, sc = self._start
        dr, dc = r - sr, c - sc
        conv = self._conv
        if max(abs(dr), abs(dc)) != 1 or (conv.connectivity == 4 and dr != 0 and dc != 0):
            raise ReplanningError(
                f"{name}: {(r, c)} is not a {conv.connectivity}-connected neighbour of the "
                f"robot's cell {self._start}; move one step at a time (plan().path[1])")
        if self._blocked[r * cols + c]:
            raise ReplanningError(f"{name}: {(r, c)} is an obstacle on the known map; "
                                  "move to a free neighbour (plan().path[1])")
        if not corner_ok_py(self._blocked, self._shape[1], sr, sc, dr, dc,
                            conv.codes()[3]):
            raise ReplanningError(
                f"{name}: the diagonal move {self._start} -> {(r, c)} cuts a corner, which "
                f"corner_cutting={conv.corner_cutting!r} forbids; go round it")
        self._start = (r, c)
