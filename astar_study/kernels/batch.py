"""Many queries in one jitted call: the parallel batch and the repeated single query, and
the search that each of them (and the robot's loop) runs until it has room."""

from __future__ import annotations

import numba
import numpy as np
from numba import njit, prange, types
from numba.extending import overload

from .core import Costs, Result, Rule, best_first
from .jit import FOUND, INNER, JIT, NO_ROOM, NO_TRACE, OUT_OF_MEMORY, fetch_add
from .queues import heap_arrays, stale_by_f
from .state import Cells, restamp, workspace_arrays


def costs_of_grid(costs, i, n):
    """The :class:`~astar_study.kernels.core.Costs` of a batch's grid ``i`` of ``n``
    cells (:func:`batch_search`'s ``costs``): None where ``costs`` is None, not ``on``
    where grid ``i`` has no costmap."""
    if costs is None:
        return None
    cells, offsets, h_scale, mean, largest, whole = costs
    at = offsets[i]
    if at < 0:
        return Costs(cells[0:0], 1.0, mean, False, 1.0, False)
    return Costs(cells[at: at + n], h_scale[i], mean, True, largest[i], whole[i])


if not numba.config.DISABLE_JIT:  # (as Python, the function itself)
    @overload(costs_of_grid, jit_options=INNER)
    def _costs_of_grid(costs, i, n):
        if isinstance(costs, types.NoneType):
            return lambda costs, i, n: None
        return costs_of_grid


@njit(inline="always")
def grow_open_list(open_list):
    """``open_list`` (an :class:`~astar_study.kernels.queues.OpenList`'s fields) with heap
    arrays twice as long and empty: for a search run again after ``NO_ROOM``."""
    return heap_arrays(2 * open_list[0].shape[0]) + open_list[4:]


@njit(inline="always")
def search_in_room(search_fn, query, rule, cells, base, open_list, costs, queues, codes):
    """An untraced :func:`~astar_study.kernels.core.best_first` (``search_fn``: it, or
    its first-class function) with ``queues`` its ``(heap, bucket, layered)`` and
    ``codes`` its ``codes`` (None for a first-class function: its signature's), run
    again on a grown open list and a fresh stamp base while it returns ``NO_ROOM``
    (best_first's Notes). Returns (its :class:`~astar_study.kernels.core.Result`, the
    stamp base it ran on, the open list it ran on)."""
    while True:
        res = Result(*search_fn(query, rule, cells, base, open_list, None, costs, queues[0],
                                queues[1], queues[2], codes))
        if res.status != NO_ROOM:
            return res, base, open_list
        open_list = grow_open_list(open_list)
        base = restamp(Cells(*cells).mark, base)


@njit(parallel=True, **JIT)
def batch_search(search_fn, maps, costs, grid_of, starts, goals, rule, workers, out_i,
                 out_f, queues):
    """Run queries ``q`` on grid ``grid_of[q]`` in parallel.

    ``maps`` is (flat, offsets, rows, cols): grid ``i`` is ``flat[offsets[i]:]``,
    ``rows[i]`` x ``cols[i]`` cells. ``costs`` is None where no grid has a costmap (the
    search's specialisation without costmap code, :mod:`astar_study.kernels.core`), else
    (cells, cost_offsets, h_scale, mean, largest, whole): grid ``i``'s costmap is
    ``cells[cost_offsets[i]:]`` (as many cells), none where ``cost_offsets[i]`` is -1,
    its smallest and largest costs ``h_scale[i]`` and ``largest[i]``, whether they are
    all whole numbers ``whole[i]``, and ``mean`` the cost rule
    (:class:`~astar_study.kernels.core.Costs`).

    ``workers`` ``prange`` iterations (one per thread) each take the next query not yet
    taken, from a counter shared by all and advanced atomically (:func:`fetch_add`), until
    none is left; each runs its queries one after another in one workspace of its own for
    the largest grid, re-stamped per query instead of cleared (allocating per query would
    make the threads wait on the allocator's shared state). Writes (status, moves,
    expanded, generated, pushes, reopened) to ``out_i`` and (cost, length) to ``out_f``,
    by query, so the result does not depend on which worker ran what. ``rule`` is the
    plain tuple of a :class:`~astar_study.kernels.core.Rule`, and ``queues`` best_first's
    ``(heap, bucket, layered)`` (the heap where ``costs`` is not None).

    ``search_fn`` is :func:`best_first` itself or, as :func:`astar_study.batch.search_many`
    passes it, its first-class function (:func:`astar_study.batch.search_function`),
    called through its address. On a cold start every jitted level re-optimises the
    search loop it links; called through an address, the loop is not linked, and this
    function compiles without it. Through an address an exception inside the call is
    printed, ignored and returned as zeros, so a call that returns a path of no
    columns (every path has two, read_path's; a MemoryError while growing the heap or
    the path: the only exception the search can raise) marks its query
    ``OUT_OF_MEMORY`` and stops every worker; queries not run keep ``OUT_OF_MEMORY``
    too, and the caller raises.

    Queries are taken one at a time, not in fixed shares, because Numba schedules
    ``prange`` statically (thread k of t runs the k-th contiguous t-th of the iterations)
    and queries differ in cost: a Moving AI scenario file is sorted by length, so
    contiguous shares give the last thread the longest queries, and any fixed shares
    leave a thread idle on a batch whose costs depend on the position (large and small
    maps alternating, say).

    The worker's loop is written in the ``prange`` body: a function between the two would
    be one more jitted level to compile on a cold start.
    """
    flat, offsets, rows, cols = maps
    nq = starts.shape[0]
    r = Rule(*rule)
    # live keys: where f does not tell stale entries, and on costmaps (core's docstring)
    with_live = not stale_by_f(r.g_coef, r.hp_coef, r.child_rule) or costs is not None
    n = np.int64(0)  # typed, not a literal 0 (see NO_TRACE)
    span = np.int64(0)  # largest rows + cols, for the bucket arrays
    for q in range(nq):  # any worker may take any query
        n = max(n, rows[grid_of[q]] * cols[grid_of[q]])
        span = max(span, rows[grid_of[q]] + cols[grid_of[q]])
        out_i[q, 0] = OUT_OF_MEMORY  # until the query is run
    # queries taken so far, shared (fetch_add); np.empty and a store, not np.zeros (its
    # overload would compile np.empty and a zero fill once more)
    taken = np.empty(1, dtype=np.int64)
    taken[0] = 0
    for _ in prange(workers):
        cells, open_list = workspace_arrays(n, span, with_live, NO_TRACE)
        mark = Cells(*cells).mark
        stamp = np.int64(0)
        q = fetch_add(taken, 1)
        while q < nq:
            gi = grid_of[q]
            nr = rows[gi]
            nc = cols[gi]
            query = (flat[offsets[gi]: offsets[gi] + nr * nc], nr, nc, starts[q], goals[q])
            res, stamp, open_list = search_in_room(
                search_fn, query, rule, cells, stamp, open_list,
                costs_of_grid(costs, gi, nr * nc), queues, None)
            if res.path.shape[1] == 0:  # the call raised (see above): a path has 2 columns
                fetch_add(taken, nq)  # no worker takes another query
                break
            stamp = restamp(mark, stamp)
            out_i[q, 1] = res.path.shape[0] - 1 if res.status == FOUND else -1
            out_i[q, 2] = res.expanded
            out_i[q, 3] = res.generated
            out_i[q, 4] = res.pushes
            out_i[q, 5] = res.reopened
            out_f[q, 0] = res.cost
            out_f[q, 1] = res.length
            out_i[q, 0] = res.status
            q = fetch_add(taken, 1)


@njit(**JIT)
def repeat_search(query, rule, times, cells, base, open_list, costs, heap=True, bucket=None,
                  layered=None, codes=None):
    """Run one query ``times`` times in the caller's workspace (stamp base ``base``), as
    :func:`astar_study.search` runs it: a workspace already touched, so no timed query
    pays the page faults of fresh memory. Arguments as :func:`best_first`'s. Returns
    (the last expansion count, the stamp base of the next query, the heap arrays)."""
    mark = Cells(*cells).mark
    last = 0
    stamp = base
    for _ in range(times):
        res, stamp, open_list = search_in_room(best_first, query, rule, cells, stamp,
                                               open_list, costs, (heap, bucket, layered),
                                               codes)
        stamp = restamp(mark, stamp)
        last = res.expanded
    return last, stamp, open_list[:4]
