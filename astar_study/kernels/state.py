"""One search workspace: the per-cell arrays and the stamps that make reuse safe."""

from __future__ import annotations

import numpy as np
from numba import njit

from .jit import JIT
from .queues import LAYER_RING, RING, heap_arrays

#: Largest stamp before a workspace's ``mark`` is cleared and stamps start over: a query
#: stamps at most ``STAMP_LIMIT + 4`` (:func:`restamp`), and ``mark`` is uint8. One byte
#: per cell, not four, made A* 4-6 % faster on 1024 x 1024 grids (a quarter of the
#: footprint of the 3 x 3 stamp reads, in-process A/B) at the cost of clearing ``mark``
#: every 125 queries: n bytes, about 0.2 us per query on a 512 x 512 workspace.
STAMP_LIMIT = 250


@njit(**JIT)
def workspace_arrays(n, span, with_live, with_vcell):
    """The arrays of one search workspace, for grids of up to ``n`` cells whose rows +
    cols is at most ``span``: (g, fval, parent, mark, vcell, live, hf, ht, hs, hc, bhead,
    btail, bcount, bmin, pmove); ``parent`` holds parent cells (JPS, Theta*), ``pmove``
    parent moves (:func:`best_first`).
    ``live`` holds ``n`` cells only ``with_live`` (the algorithms where not
    :func:`stale_by_f`) and ``vcell`` only ``with_vcell`` (traces), else 1.

    Nothing but ``mark`` is initialised: a query reads only cells it stamped itself (see
    :func:`best_first`). Reusing one workspace matters: a fresh one is fresh memory,
    and its first touch costs a page fault per 4 KiB (1,400-5,300 faults per query on
    512 x 512 and 1024 x 1024 maps, 7 ms of a 16 ms query, measured)."""
    g = np.empty(n, dtype=np.float64)
    fval = np.empty(n, dtype=np.float64)  # value of the cell's current open entry
    parent = np.empty(n, dtype=np.int32)
    mark = np.empty(n, dtype=np.uint8)  # stamps: see best_first, restamp; zeroed below
    vcell = np.empty(n if with_vcell else 1, dtype=np.float64)  # V of the entry (trace)
    for i in range(n):  # loops, not np.zeros (see _zeros3)
        mark[i] = 0
    for i in range(vcell.shape[0]):
        vcell[i] = 0.0
    # int32 keys: a search pushes fewer than 2**31 entries (its heap would take 60 GB).
    live = np.empty(n if with_live else 1, dtype=np.int32)
    # The bucket queue's list heads and tails (RING levels x (span + 1) values of h, an
    # upper bound of h + 1; the layered queue's ring uses them too), and per level the
    # entry count and the smallest h that may be non-empty. Allocated here, not in helpers:
    # np.empty compiles once per caller kind (JIT or INNER flags), 35 ms each.
    m = max(RING * (span + 1), LAYER_RING)
    bhead = np.empty(m, dtype=np.int32)
    btail = np.empty(m, dtype=np.int32)
    bcount = np.empty(RING, dtype=np.int64)
    bmin = np.empty(RING, dtype=np.int64)
    hf, ht, hs, hc = heap_arrays(max(1024, n // 8))
    pmove = np.empty(n, dtype=np.uint8)  # parent moves, best_first only
    return (g, fval, parent, mark, vcell, live, hf, ht, hs, hc, bhead, btail, bcount, bmin,
            pmove)


@njit(**JIT)
def restamp(mark, stamp):
    """The stamp base of the next query on a workspace whose last base was ``stamp``:
    the query stamps ``base + 1`` (open) and ``base + 2`` (closed). Before uint8 stamps
    could wrap (bases above :data:`STAMP_LIMIT`), ``mark`` is cleared and stamps start
    over: the query on base ``stamp`` then stamps a cleared ``mark``, and ``stamp``, at
    most ``STAMP_LIMIT + 2``, leaves stamps of at most ``STAMP_LIMIT + 4`` < 256."""
    if stamp > STAMP_LIMIT:
        for i in range(mark.shape[0]):  # a loop, not a slice fill (see _grow_rows)
            mark[i] = 0
        return np.int64(0)
    return stamp + 2
