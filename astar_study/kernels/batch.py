"""Many queries in one jitted call: the parallel batch and the repeated single query."""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from .core import best_first
from .jit import FOUND, JIT, NO_TRACE, OUT_OF_MEMORY, fetch_add
from .queues import stale_by_f
from .state import restamp, workspace_arrays


@njit(parallel=True, **JIT)
def batch_search(search_fn, flat, offsets, rows, cols, grid_of, starts, goals, args,
                 workers, out_i, out_f):
    """Run queries ``q`` on grid ``grid_of[q]`` (flat, at ``offsets``) in parallel.

    ``workers`` ``prange`` iterations (one per thread) each take the next query not yet
    taken, from a counter shared by all and advanced atomically (:func:`fetch_add`), until
    none is left; each runs its queries one after another in one workspace of its own for
    the largest grid, re-stamped per query instead of cleared (per-query allocation made
    two threads no faster than one in a measured run: the allocator's shared counters).
    Writes (status, moves, expanded, generated, pushes, reopened) to ``out_i`` and (cost,
    length) to ``out_f``, by query, so the result does not depend on which worker ran
    what. ``args`` are best_first's arguments after ``goal``, without ``trace_on``.

    ``search_fn`` is :func:`best_first` itself or, as :func:`astar_study.batch.search_many`
    passes it, its first-class function (:func:`astar_study.batch.search_function`),
    called through its address. On a cold start every jitted level re-optimises the
    search loop it links; called through an address, the loop is not linked, and this
    function's first compile took 2.0-2.2 instead of 6.0-6.2 s (AMD EPYC VM). Through
    an address an exception inside the call is printed, ignored and returned as zeros,
    so a call that returns an empty heap (a MemoryError while growing it or the path:
    the only exception the search can raise) marks its query ``OUT_OF_MEMORY`` and
    stops every worker; queries not run keep ``OUT_OF_MEMORY`` too, and the caller raises.

    Queries are taken one at a time, not in fixed shares, because Numba schedules
    ``prange`` statically (thread k of t runs the k-th contiguous t-th of the iterations;
    seen with ``numba.get_thread_id``, OpenMP layer, ``set_parallel_chunksize`` or not),
    and queries differ in cost: contiguous shares gave the second thread most of a Moving
    AI scenario file (sorted by length), 1.13-1.15x on 2 threads on 8room, Berlin and
    random512. Strided shares (k, k + t, ...) balanced those (1.82-1.88x), but not a
    batch whose costs depend on the position: 16 512 x 512 maps alternating with 16 of
    64 x 64 ran 1.02x faster on 2 threads than on 1 (every large map on one thread), and
    1.60x with the counter (in-process A/B, 5 paired rounds).

    The worker's loop is written in the ``prange`` body: a function between the two cost
    1.0 s more of a cold start (compile events: 18.4 s in all against 19.4 s).
    """
    nq = starts.shape[0]
    (conn, cost_kind, h_kind, corner, goal_test, tie, unit, g_coef, w, hp, child,
     v_scale, v_upd, cmp_f, reopen) = args
    with_live = not stale_by_f(g_coef, hp, child)
    n = np.int64(0)  # typed, not a literal 0 (see NO_TRACE)
    span = np.int64(0)  # largest rows + cols, for the bucket arrays
    for q in range(nq):  # any worker may take any query
        n = max(n, rows[grid_of[q]] * cols[grid_of[q]])
        span = max(span, rows[grid_of[q]] + cols[grid_of[q]])
        out_i[q, 0] = OUT_OF_MEMORY  # until the query is run
    # queries taken so far, shared (fetch_add); np.empty and a store, not np.zeros (its
    # overload compiles np.empty and a zero fill once more: 0.15 s of a cold start)
    taken = np.empty(1, dtype=np.int64)
    taken[0] = 0
    for c in prange(workers):
        (g, fval, _, mark, vcell, live, hf, ht, hs, hc, bhead, btail, bcount, bmin,
         pmove) = workspace_arrays(n, span, with_live, NO_TRACE)
        stamp = np.int64(0)
        q = fetch_add(taken, 1)
        while q < nq:
            gi = grid_of[q]
            nr = rows[gi]
            nc = cols[gi]
            res = search_fn(
                flat[offsets[gi]: offsets[gi] + nr * nc], nr, nc, starts[q], goals[q],
                conn, cost_kind, h_kind, corner, goal_test, tie, unit, g_coef, w, hp,
                child, v_scale, v_upd, cmp_f, reopen, NO_TRACE, g, fval, pmove, mark,
                stamp, vcell, live, hf, ht, hs, hc, bhead, btail, bcount, bmin,
            )
            if res[9].shape[0] == 0:  # the call raised (see above): no heap is empty
                fetch_add(taken, nq)  # no worker takes another query
                break
            hf, ht, hs, hc = res[9], res[10], res[11], res[12]
            stamp = restamp(mark, stamp)
            out_i[q, 1] = res[1].shape[0] - 1 if res[0] == FOUND else -1
            out_i[q, 2] = res[4]
            out_i[q, 3] = res[5]
            out_i[q, 4] = res[6]
            out_i[q, 5] = res[7]
            out_f[q, 0] = res[2]
            out_f[q, 1] = res[3]
            out_i[q, 0] = res[0]
            q = fetch_add(taken, 1)


@njit(**JIT)
def repeat_search(blocked, rows, cols, start, goal, args, times, g, fval, pmove, mark,
                  base, vcell, live, hf, ht, hs, hc, bhead, btail, bcount, bmin):
    """Run one query ``times`` times in the caller's workspace (stamp base ``base``), as
    :func:`astar_study.search` runs it: a workspace already touched, so no timed query
    pays the page faults of fresh memory. Returns (the last expansion count, the stamp
    base of the next query, hf, ht, hs, hc)."""
    (conn, cost_kind, h_kind, corner, goal_test, tie, unit, g_coef, w, hp, child,
     v_scale, v_upd, cmp_f, reopen) = args
    last = 0
    stamp = base
    for _ in range(times):
        res = best_first(
            blocked, rows, cols, start, goal, conn, cost_kind, h_kind, corner, goal_test,
            tie, unit, g_coef, w, hp, child, v_scale, v_upd, cmp_f, reopen, NO_TRACE,
            g, fval, pmove, mark, stamp, vcell, live, hf, ht, hs, hc, bhead, btail,
            bcount, bmin,
        )
        hf, ht, hs, hc = res[9], res[10], res[11], res[12]
        stamp = restamp(mark, stamp)
        last = res[4]
    return last, stamp, hf, ht, hs, hc
