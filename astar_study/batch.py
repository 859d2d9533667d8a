"""Many queries in one jitted call: ``search_many`` and the kernel timer.

The batch driver runs the same core as :func:`astar_study.search` over ``prange``
(``parallel=True``): one worker per thread (:func:`worker_count`), each taking the next
query not yet taken until none is left (``kernels.batch_search``); each worker reuses one
workspace of its own, re-stamped per query (``kernels.restamp``), so queries are
independent and the result does not depend on the number of threads or on which thread
ran which query.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numba
import numpy as np

from . import kernels as K
from .conventions import as_conventions
from .errors import AlgorithmError, CostError, EndpointError, GridError, SearchError
from .search import (
    NO_COSTS,
    ON_HEAP,
    SPECIAL,
    as_costs,
    as_grid,
    kernel_codes,
    kernel_costs,
    kernel_plan,
    queue_args,
    rule_arg,
)
from .workspace import Workspace, for_best_first

COUNTS = ("expanded", "generated", "pushes", "reopened")


@dataclass(frozen=True)
class BatchResult:
    """Per-query arrays of a :func:`search_many` call (length = number of queries).

    ``cost``, ``length`` are nan and ``moves`` is -1 where nothing was found; ``paths`` is
    a list of (k, 2) arrays when asked for, else None; ``cycle`` flags the queries whose
    parent pointers formed a cycle (only with ``compare="f"`` and ``on_cycle="flag"``).
    """

    found: np.ndarray
    cost: np.ndarray
    moves: np.ndarray
    length: np.ndarray
    expanded: np.ndarray
    generated: np.ndarray
    pushes: np.ndarray
    reopened: np.ndarray
    paths: list | None = None
    cycle: np.ndarray | None = None

    def __len__(self) -> int:
        return len(self.found)


def _kernel_args(algorithm, conventions, weight, options):
    """(conventions, the kernel's rule as a plain tuple) of a batched algorithm."""
    conv = as_conventions(conventions)
    if algorithm in SPECIAL:
        raise AlgorithmError(
            f"{algorithm!r} has its own kernel and is not batched; call search() per query"
        )
    return conv, kernel_plan(algorithm, conv, weight, **options)[0]


_SEARCH_FNS: dict = {}


def search_function(rule, costed: bool = False, queues: tuple = ON_HEAP):
    """:func:`astar_study.kernels.best_first` as a first-class function, for
    :func:`astar_study.kernels.batch_search` with the kernel's ``rule`` (a plain tuple),
    on costmaps where ``costed`` (the specialisation with costs arrays, not None), on the
    open list ``queues`` says (best_first's ``heap`` and ``lists``:
    :func:`astar_study.search.queue_args`).

    An object of Numba's wrapper address protocol: the address of best_first's compiled
    C wrapper, for the argument types the batch passes (a search's, as
    :func:`astar_study.search` passes them). The batch then calls the search loop through
    that address instead of linking it in, and its first compile takes a third of the
    time (``batch_search`` says why). The address comes from
    ``numba.experimental.function_type``; should that not work in some Numba version,
    best_first itself is returned, and the batch links it as before (slower to compile
    only).
    """
    key = (tuple(map(type, rule)), bool(costed), queues)  # the rest of the signature is fixed
    fn = _SEARCH_FNS.get(key)
    if fn is None:
        cells, base, open_list = Workspace(1, 2, False, False).search_args(0)
        query = (np.zeros(1, np.bool_), np.int64(1), np.int64(1), np.int64(0), np.int64(0))
        costs = (K.Costs(np.zeros(0, np.float64), 1.0, False, False, 1.0, False) if costed
                 else NO_COSTS)
        sample = (query, tuple(rule), cells, base, open_list, None, costs, *queues, None)
        argtypes = tuple(numba.typeof(v) for v in sample)
        try:
            from numba.core.types import FunctionType, WrapperAddressProtocol
            from numba.experimental.function_type import _get_wrapper_address

            K.best_first.compile(argtypes)
            sig = K.best_first.overloads[argtypes].signature
            addr = _get_wrapper_address(K.best_first, sig)

            class _BestFirst(WrapperAddressProtocol):
                # Numba's dispatch reads the type from here; without it, it would type
                # the object through Python code on every call.
                _numba_type_ = FunctionType(sig)

                def __wrapper_address__(self):
                    return addr

                def signature(self):
                    return sig

            fn = _BestFirst()
        except (ImportError, AttributeError, KeyError, TypeError, ValueError):
            fn = K.best_first
        _SEARCH_FNS[key] = fn
    return fn


def _pack(grids_or_grid, n_queries, grid_index):
    """Grids -> one flat bool array with offsets; ``grid_of[q]`` names each query's grid."""
    if isinstance(grids_or_grid, (list, tuple)):
        grids = [as_grid(g) for g in grids_or_grid]
        if not grids:
            raise GridError("no grids given")
        if grid_index is None:
            if len(grids) != n_queries:
                raise GridError(
                    f"{len(grids)} grids for {n_queries} queries; give one grid per query "
                    "or grid_index"
                )
            grid_of = np.arange(n_queries, dtype=np.int64)
        else:
            grid_of = np.asarray(grid_index, dtype=np.int64).reshape(-1)
            if len(grid_of) != n_queries or grid_of.min() < 0 or grid_of.max() >= len(grids):
                raise GridError("grid_index must give, per query, an index into grids")
    else:
        grids = [as_grid(grids_or_grid)]
        grid_of = np.zeros(n_queries, dtype=np.int64)
    rows = np.array([g.shape[0] for g in grids], dtype=np.int64)
    cols = np.array([g.shape[1] for g in grids], dtype=np.int64)
    offsets = np.concatenate([[0], np.cumsum(rows * cols)[:-1]]).astype(np.int64)
    return grids, _join(grids), offsets, rows, cols, grid_of


def _join(grids) -> np.ndarray:
    """The grids' cells, flat, one after another. One join of their buffers (C-contiguous,
    as as_grid returns them), cheaper than np.concatenate of their reshapes for many
    small grids. Into a bytearray, so that the array is writeable (a read-only array is
    another Numba type)."""
    return np.frombuffer(bytearray().join([g.data for g in grids]), dtype=np.bool_)


def _costmaps(costs, grids, many: bool, mean: bool):
    """Validate ``costs`` for the packed ``grids`` (``many``: a list of grids was given,
    so ``costs`` is a list too, one entry per grid, None for none; ``mean``: the cost
    rule). Returns (the grids with the costmaps' blocked cells,
    :func:`astar_study.kernels.batch_search`'s ``costs``: (cells, cost_offsets, h_scale,
    mean, largest, whole), None where no costmap is left, and per grid the factor on its
    costs: a uniform costmap's one cost, else 1)."""
    if many:
        if not isinstance(costs, (list, tuple)) or len(costs) != len(grids):
            raise CostError(
                f"costs must be a list of one costmap (or None) per grid, {len(grids)} in "
                f"all, when a list of grids is given; got {type(costs).__name__}"
                + (f" of {len(costs)}" if isinstance(costs, (list, tuple)) else ""))
        maps = [None if c is None else as_costs(c, g) for c, g in zip(costs, grids)]
    else:
        maps = [as_costs(costs, grids[0])]
    n = len(grids)
    cost_offsets = np.full(n, -1, dtype=np.int64)
    h_scale = np.ones(n, dtype=np.float64)
    largest = np.ones(n, dtype=np.float64)
    whole = np.zeros(n, dtype=np.bool_)
    factor = np.ones(n, dtype=np.float64)
    parts, at = [], 0
    for i, cm in enumerate(maps):
        if cm is None:
            continue
        if cm.flat is None:  # uniform: the grid's search, its costs times that cost
            factor[i] = cm.uniform
        else:
            cost_offsets[i] = at
            h_scale[i] = cm.smallest
            largest[i] = cm.largest
            whole[i] = cm.whole
            parts.append(cm.flat)  # (float64 for every grid: one array of one dtype)
            at += cm.flat.size
    blocked = [g if cm is None else cm.blocked for g, cm in zip(grids, maps)]
    if not parts:  # none, or uniform ones only
        return blocked, None, factor
    return blocked, (np.concatenate(parts), cost_offsets, h_scale, mean, largest, whole), factor


def _cells(points, name, grids, grid_of, flat, offsets, rows, cols):
    """Validate (row, col) cells per query, vectorized; flat cell ids within each grid."""
    arr = np.asarray(points)
    if arr.ndim == 1 and arr.size == 0:  # [] : no queries
        arr = arr.reshape(0, 2)
    if arr.ndim == 1 and arr.shape == (2,):
        arr = np.broadcast_to(arr, (len(grid_of), 2))
    if arr.ndim != 2 or arr.shape[1] != 2:
        raise EndpointError(
            f"{name} must be an array of shape (n, 2) of (row, col), got {arr.shape}")
    if arr.dtype.kind not in "iu":
        if arr.dtype.kind != "f" or not np.all(np.isfinite(arr)) or np.any(arr != np.round(arr)):
            raise EndpointError(f"{name} must hold integer (row, col) cells")
    arr = arr.astype(np.int64)
    if len(arr) != len(grid_of):
        raise EndpointError(f"{len(arr)} {name} for {len(grid_of)} queries")
    r, c = arr[:, 0], arr[:, 1]
    nr, nc = rows[grid_of], cols[grid_of]
    outside = (r < 0) | (r >= nr) | (c < 0) | (c >= nc)
    if outside.any():
        q = int(np.argmax(outside))
        raise EndpointError(f"{name}[{q}] = {(int(r[q]), int(c[q]))} is outside its grid of "
                            f"shape {grids[grid_of[q]].shape}")
    cell = r * nc + c
    blocked = flat[offsets[grid_of] + cell]
    if blocked.any():
        q = int(np.argmax(blocked))
        raise EndpointError(
            f"{name}[{q}] = {(int(r[q]), int(c[q]))} is an obstacle; choose a free cell")
    return cell


def worker_count(n_queries: int, threads: int | None = None) -> int:
    """How many workers :func:`astar_study.kernels.batch_search` runs ``n_queries`` on:
    one per thread (``numba.get_num_threads()`` unless given), never more than the
    queries, each with its own workspace. Workers take queries one at a time from a
    shared counter, so uneven queries balance without more workers than threads."""
    threads = numba.get_num_threads() if threads is None else threads
    return max(1, min(n_queries, threads))


def search_many(
    grids_or_grid,
    starts,
    goals,
    algorithm: str = "astar",
    conventions="thesis",
    weight: float = 1.0,
    *,
    grid_index=None,
    paths: bool = False,
    on_cycle: str = "raise",
    costs=None,
    **options,
) -> BatchResult:
    """Run many independent queries in one jitted, parallel call.

    Parameters
    ----------
    grids_or_grid : array_like or list of array_like
        One grid shared by every query, or a list of grids: one per query, or any number
        with ``grid_index`` saying which grid each query uses. Sizes may differ.
    starts, goals : array_like of int, shape (n, 2)
        0-based (row, col) per query (a single pair is broadcast).
    algorithm, conventions, weight, **options
        As for :func:`astar_study.search` (not ``jps`` or ``theta_star``).
    grid_index : array_like of int, optional
    on_cycle : {"raise", "flag"}
        A parent cycle (possible only with ``compare="f"``) raises SearchError, or is
        flagged in ``cycle`` (found False, counts kept: the search itself finished).
    paths : bool
        Also return every path. Paths are read back by re-running each found query
        serially, so they cost about one more search per query.
    costs : array_like or list, optional
        Costmaps, as :func:`astar_study.search` takes them: one array for the one grid,
        or with a list of grids a list of one costmap (or None) per grid.

    Returns
    -------
    BatchResult
        Equal, query by query, to what :func:`astar_study.search` returns.

    Examples
    --------
    >>> import numpy as np, astar_study as ast
    >>> grid = np.zeros((8, 8), bool)
    >>> out = ast.search_many(grid, [(0, 0), (7, 0)], [(7, 7), (0, 7)], "astar", "movingai")
    >>> out.moves.tolist()
    [7, 7]
    """
    if on_cycle not in ("raise", "flag"):  # before any search, not after the batch
        raise AlgorithmError(f"on_cycle must be 'raise' or 'flag', got {on_cycle!r}")
    conv, args = _kernel_args(algorithm, conventions, weight, options)
    starts_arr = np.asarray(starts)
    if starts_arr.ndim == 2 or starts_arr.size == 0:  # an empty list is zero queries
        n = len(starts_arr)
    else:  # one (row, col) pair for every grid
        n = len(grids_or_grid) if isinstance(grids_or_grid, (list, tuple)) else 1
    grids, flat, offsets, rows, cols, grid_of = _pack(grids_or_grid, n, grid_index)
    given = grids  # (the costmaps go to search() again where paths are read back)
    cost_maps = factor = None
    if costs is not None:
        grids, cost_maps, factor = _costmaps(costs, grids,
                                             isinstance(grids_or_grid, (list, tuple)),
                                             conv.cost_rule == "mean")
        flat = _join(grids)
    s = _cells(starts, "starts", grids, grid_of, flat, offsets, rows, cols)
    t = _cells(goals, "goals", grids, grid_of, flat, offsets, rows, cols)
    out_i = np.zeros((len(s), 6), dtype=np.int64)
    out_f = np.zeros((len(s), 2), dtype=np.float64)
    if len(s):
        queues = queue_args(args, cost_maps is not None)
        K.batch_search(search_function(args, cost_maps is not None, queues),
                       (flat, offsets, rows, cols), cost_maps, grid_of, s, t, args,
                       worker_count(len(s)), out_i, out_f, queues)
        failed = out_i[:, 0] == K.OUT_OF_MEMORY
        if failed.any():
            # the first is the query that failed (a query taken later was not run: a
            # failure stops every worker), the others were not run
            raise MemoryError(
                f"search_many: query {int(np.argmax(failed))} ran out of memory growing the "
                f"open list or the path, and {int(failed.sum())} of {len(s)} queries have no "
                "result; run fewer or smaller grids per call, or free memory")
    cycle = out_i[:, 0] == K.PARENT_CYCLE
    if on_cycle == "raise" and cycle.any():

        q = int(np.argmax(cycle))
        raise SearchError(f"query {q}: parent pointers form a cycle (compare='f'); use compare='g'")
    found = out_i[:, 0] == K.FOUND
    if factor is not None:  # uniform costmaps (search's _scaled)
        out_f[:, 0] *= factor[grid_of]
    path_list = None
    if paths:
        from .search import search

        many = isinstance(grids_or_grid, (list, tuple))
        path_list = []
        for q in range(len(s)):
            g = given[grid_of[q]]
            if not found[q]:  # not found, or a flagged cycle
                path_list.append(np.empty((0, 2), np.int64))
                continue
            c = costs[grid_of[q]] if (many and costs is not None) else costs
            r = search(g, divmod(int(s[q]), g.shape[1]), divmod(int(t[q]), g.shape[1]),
                       algorithm, conv, weight, costs=c, **options)
            path_list.append(r.path)
    return BatchResult(
        found=found,
        cost=np.where(found, out_f[:, 0], np.nan),
        moves=np.where(found, out_i[:, 1], -1),
        length=np.where(found, out_f[:, 1], np.nan),
        expanded=out_i[:, 2].copy(),
        generated=out_i[:, 3].copy(),
        pushes=out_i[:, 4].copy(),
        reopened=out_i[:, 5].copy(),
        paths=path_list,
        cycle=cycle,
    )


def time_query(grid, start, goal, algorithm="astar", conventions="thesis", weight=1.0, *,
               repeats: int = 5, min_time: float = 2e-4, costs=None, **options) -> float:
    """Median seconds per search of one query, timed around the kernel.

    Small grids take microseconds, below the resolution of one timed call, so the query
    is repeated ``inner`` times inside one jitted call (``inner`` chosen so that a call
    lasts at least ``min_time``) and the call's time divided by ``inner``; the median
    over ``repeats`` such calls is returned. Python and validation overhead are excluded.
    The calls run in the thread's workspace, as :func:`~astar_study.search` does (a
    fresh one per call would add the page faults of fresh memory to every call).

    Repeated back to back, one query is learned by the caches and the branch predictor;
    on very short queries the call's own overhead, spread over a few repeats, counts
    too, so its times differ from those of distinct queries in the jitted batch
    (``search_many``) in either direction. Compare times from one method only.

    ``costs`` is a costmap, as :func:`~astar_study.search` takes it (a uniform one is
    timed as the grid without costs, as search runs it).
    """
    arr = as_grid(grid)
    conv, args = _kernel_args(algorithm, conventions, weight, options)
    kernel_cm, live = NO_COSTS, None
    if costs is not None:
        cm = as_costs(costs, arr)
        arr = cm.blocked
        if cm.flat is not None:
            kernel_cm, live = kernel_costs(cm, conv), True
    cols = arr.shape[1]
    s = int(start[0]) * cols + int(start[1])
    t = int(goal[0]) * cols + int(goal[1])
    flat = arr.reshape(-1)
    rows = arr.shape[0]
    # The thread's workspace, as search uses it (a fresh one would add page faults).
    ws = for_best_first(rows, cols, args, live=live)

    query = (flat, rows, cols, s, t)
    queues = queue_args(args, kernel_cm is not NO_COSTS)
    codes = kernel_codes(args, kernel_cm)  # the kernel search() runs
    rule = rule_arg(args, codes)

    def run(times):
        t0 = time.perf_counter()
        _, nxt, heap = K.repeat_search(query, rule, times, *ws.search_args(ws.take()),
                                       kernel_cm, *queues, codes)
        sec = time.perf_counter() - t0
        ws.next_base = int(nxt)  # the call stamped `times` queries
        ws.keep_heap(*heap)
        return sec

    return repeat_timed(run, repeats, min_time)


def repeat_timed(run, repeats: int = 5, min_time: float = 2e-4) -> float:
    """Median seconds per query of ``run(times)``, a call that runs one query ``times``
    times inside one jitted call and returns its wall seconds: :func:`time_query`'s
    method (the bench times its yardstick A* with it too). ``run(1)`` first, untimed
    (compile, warm caches and workspace); then ``inner`` is chosen so that a call lasts
    at least ``min_time``, and the median over ``repeats`` calls of seconds / ``inner``
    is returned."""
    run(1)  # compile / warm caches and the workspace
    one = max(run(1), 1e-7)
    inner = int(min(10_000, max(1, min_time / one)))
    # A query slower than min_time is its own sample: the calibration run counts.
    samples = [one] if inner == 1 else []
    for _ in range(max(1, int(repeats)) - len(samples)):
        samples.append(run(inner) / inner)
    return float(np.median(samples))
