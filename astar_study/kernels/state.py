"""One search workspace: the per-cell arrays and the stamps that make reuse safe."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit

from .jit import JIT, arrays_at
from .queues import LAYER_RING, RING, heap_arrays

#: Largest stamp before a workspace's ``mark`` is cleared and stamps start over: a query
#: stamps at most ``STAMP_LIMIT + 4`` (:func:`restamp`), and ``mark`` is uint8. One byte
#: per cell keeps the stamps an expansion reads (its 3 x 3 block) in as few cache lines
#: as possible; the price is clearing ``mark`` every 125 queries (n bytes).
STAMP_LIMIT = 250


class Cells(NamedTuple):
    """A workspace's per-cell arrays (:func:`workspace_arrays`). Nothing but ``mark`` is
    initialised: a query reads only cells it stamped itself (``mark``)."""

    g: np.ndarray  # float64: g; under octile costs best_first keeps move counts in its bits
    fval: np.ndarray  # float64: f of the cell's current open entry
    parent: np.ndarray  # int32: parent cells (JPS, Theta*)
    mark: np.ndarray  # uint8: stamps (open, closed, or neither: restamp)
    vcell: np.ndarray  # float64: V of the cell's entry (traces; 1 cell otherwise)
    live: np.ndarray  # int32: sequence key of the cell's latest entry (where not
    #                   stale_by_f; 1 cell otherwise), or JPS's layer stack
    pmove: np.ndarray  # uint8: parent moves (best_first)


#: The dtypes of :class:`Cells`' arrays, in its field order.
CELL_DTYPES = (np.float64, np.float64, np.int32, np.uint8, np.float64, np.int32, np.uint8)
#: Cells given as their arrays or as the address of a table of their addresses and
#: lengths: their arrays (jit.arrays_at).
cells_at = arrays_at(CELL_DTYPES)


@njit(**JIT)
def workspace_arrays(n, span, with_live, with_vcell):
    """The arrays of one search workspace, for grids of up to ``n`` cells whose rows +
    cols is at most ``span``: the plain tuples of :class:`Cells` and
    :class:`~astar_study.kernels.queues.OpenList` (in their field order).
    ``live`` holds ``n`` cells only ``with_live`` (the algorithms where not
    :func:`stale_by_f`) and ``vcell`` only ``with_vcell`` (traces), else 1.

    Nothing but ``mark`` is initialised: a query reads only cells it stamped itself (see
    :func:`best_first`). A workspace is meant to be reused: a fresh one is fresh memory,
    and the first touch of each 4 KiB page of it is a page fault."""
    g = np.empty(n, dtype=np.float64)
    fval = np.empty(n, dtype=np.float64)
    parent = np.empty(n, dtype=np.int32)
    mark = np.empty(n, dtype=np.uint8)  # stamps: see best_first, restamp; zeroed below
    vcell = np.empty(n if with_vcell else 1, dtype=np.float64)
    for i in range(n):  # loops, not np.zeros (see the note atop kernels.paths)
        mark[i] = 0
    for i in range(vcell.shape[0]):
        vcell[i] = 0.0
    # int32 keys: a search pushes fewer than 2**31 entries (its heap would take 60 GB).
    live = np.empty(n if with_live else 1, dtype=np.int32)
    # The bucket queue's list heads and tails (RING levels x (span + 1) values of h, an
    # upper bound of h + 1; the layered queue's ring uses them too), and per level the
    # entry count and the smallest h that may be non-empty. Allocated here, not in
    # helpers: every jitted function that calls np.empty compiles a copy of it.
    m = max(RING * (span + 1), LAYER_RING)
    bhead = np.empty(m, dtype=np.int32)
    btail = np.empty(m, dtype=np.int32)
    bcount = np.empty(RING, dtype=np.int64)
    bmin = np.empty(RING, dtype=np.int64)
    hf, ht, hs, hc = heap_arrays(max(1024, n // 8))
    pmove = np.empty(n, dtype=np.uint8)
    return ((g, fval, parent, mark, vcell, live, pmove),
            (hf, ht, hs, hc, bhead, btail, bcount, bmin))


@njit(**JIT)
def restamp(mark, stamp):
    """The stamp base of the next query on a workspace whose last base was ``stamp``:
    the query stamps ``base + 1`` (open) and ``base + 2`` (closed). Before uint8 stamps
    could wrap (bases above :data:`STAMP_LIMIT`), ``mark`` is cleared and stamps start
    over: the query on base ``stamp`` then stamps a cleared ``mark``, and ``stamp``, at
    most ``STAMP_LIMIT + 2``, leaves stamps of at most ``STAMP_LIMIT + 4`` < 256."""
    if stamp > STAMP_LIMIT:
        for i in range(mark.shape[0]):  # a loop, not a slice fill (see paths._grow_rows)
            mark[i] = 0
        return np.int64(0)
    return stamp + 2

