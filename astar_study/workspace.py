"""Per-thread search workspaces: the arrays a search needs, kept from one call to the next.

Every search needs g, f, parent and a mark per cell, plus its open list. Allocated anew
for each call they are fresh memory, and the first touch of every 4 KiB page of fresh
memory is a page fault: thousands per query on the larger Moving AI maps, a large share of
the query's time (docs/performance.md). So :func:`astar_study.search` keeps one workspace
per thread and reuses it: cells are never cleared, only stamped (a query stamps its open
and closed cells with two numbers no earlier query used; see
:func:`astar_study.kernels.restamp`), so a query reads only what it wrote itself.

The cost is memory held between calls: about 22 bytes per cell of the largest grid
searched (g, f, parent cells for JPS and Theta*, parent moves for the others, stamps;
plus 4 for the modified, improved and greedy searches and JPS, 8 more after a traced one,
and the open list; pages never written take no memory), for grids of up to
:data:`CACHE_CELLS` cells. Larger grids get a workspace of their own, freed after the
search. :func:`release` drops the calling thread's workspace.
"""

from __future__ import annotations

import threading

import numba
import numpy as np

from . import kernels as K

#: Grids of up to this many cells (2048 x 2048) reuse their thread's workspace, which
#: then holds about 100 MB; larger grids get a fresh workspace per search.
CACHE_CELLS = 1 << 22

_local = threading.local()

#: Whether the kernels are compiled (else they run as Python, on arrays: places).
_JIT = not numba.config.DISABLE_JIT

#: Workspaces of up to this many cells are allocated by NumPy (:func:`arrays`), larger
#: ones by :func:`astar_study.kernels.workspace_arrays`. NumPy asks the kernel for huge
#: pages (2 MiB) for every array of 4 MiB or more, and a huge page is resident as soon as
#: one byte of it is written: a search touching a fraction of a large grid's cells would
#: hold most of its workspace (9.9 instead of 5.8 bytes per cell on a 4096 x 4096 A*).
#: Up to this size no array reaches 4 MiB (``g``: 8 bytes a cell).
NUMPY_CELLS = 1 << 18


class Workspace:
    """The arrays of :func:`astar_study.kernels.workspace_arrays` (allocated by
    :func:`arrays`) and the stamp base of the next query on them.

    Parameters
    ----------
    n : int
        Cells of the largest grid it serves.
    span : int
        Largest rows + cols it serves (the bucket queue's lists).
    live, vcell : bool
        Whether it holds the per-cell ``live`` keys (searches where stale entries are not
        told by f) and the per-cell V of traces.

    Attributes
    ----------
    cells : astar_study.kernels.Cells
        The per-cell arrays.
    open_list : astar_study.kernels.OpenList
        The open list's arrays; its heap arrays are replaced when a search grew them
        (:meth:`keep_heap`) or ran out of them (:meth:`grow_open_list`).
    next_base : int
        The stamp base the next query takes (:meth:`take`).
    """

    def __init__(self, n: int, span: int, live: bool, vcell: bool):
        self.n, self.span, self.live, self.vcell = int(n), int(span), bool(live), bool(vcell)
        allocate = arrays if self.n <= NUMPY_CELLS else K.workspace_arrays
        cells, open_list = allocate(self.n, self.span, self.live, self.vcell)
        self.cells = K.Cells(*cells)
        self.open_list = K.OpenList(*open_list)
        self._plain = (cells, open_list)  # as best_first takes them (search_args)
        self._places = None  # places' two table addresses, and the tables they point to
        self.next_base = 0
        self._ring = None  # JPS's ring of buckets (ring)

    def fits(self, n: int, span: int, live: bool, vcell: bool) -> bool:
        """Whether it can serve a search of ``n`` cells and rows + cols ``span``."""
        return (n <= self.n and span <= self.span and (self.live or not live)
                and (self.vcell or not vcell))

    def take(self) -> int:
        """The stamp base for one query; the next call gives a fresh one."""
        base = self.next_base
        # K.restamp's two cases, without a call into Numba (whose first call in a process
        # would load or compile it in the middle of a user's loop of queries)
        if base > K.STAMP_LIMIT:  # mark cleared, stamps start over
            self.cells.mark.fill(0)
            self.next_base = 0
        else:
            self.next_base = base + 2
        return base

    def search_args(self, base: int) -> tuple:
        """The workspace arguments of :func:`astar_study.kernels.best_first`: (cells,
        ``base``, open list), the two as plain tuples."""
        cells, open_list = self._plain
        return cells, base, open_list

    def places(self, base: int) -> tuple:
        """:meth:`search_args` with each group of arrays as the address of an int64 table
        of their addresses and lengths, the cheaper arguments of a call from Python
        (:func:`astar_study.kernels.jit.arrays_at`): valid while this workspace keeps its
        arrays, so its caller holds it for the call. The arrays themselves where Numba's
        JIT is off."""
        p = self._places
        if p is None:
            if _JIT:
                tables = tuple(np.array([v for a in arrays for v in (a.ctypes.data, len(a))],
                                        np.int64) for arrays in self._plain)
                p = (tables[0].ctypes.data, tables[1].ctypes.data, tables)  # (kept alive)
            else:
                p = (*self._plain, None)
            self._places = p
        return p[0], base, p[1]

    def state_args(self, base: int, layer_stack: bool = False) -> tuple:
        """The workspace arguments of the JPS (``layer_stack``: with the ``live`` array as
        its layer stack, so the workspace must hold it) and Theta* kernels."""
        c, ol = self.cells, self.open_list
        stack = (c.live,) if layer_stack else ()
        return (c.g, c.fval, c.parent, c.mark, base, ol.hf, ol.ht, ol.hs, ol.hc) + stack

    def ring(self, buckets: int) -> np.ndarray:
        """JPS's ring of bucket heads, at least ``buckets`` long and all -1 (each JPS query
        leaves it so); allocated on first use and grown as needed."""
        if self._ring is None or len(self._ring) < buckets:
            self._ring = np.full(buckets, -1, np.int32)
        return self._ring

    def drop_ring(self) -> None:
        """Forget JPS's ring (after a query that did not finish and so may not have left
        it empty); the next JPS query allocates a fresh one."""
        self._ring = None

    def grow_open_list(self) -> None:
        """Replace the open list's heap arrays by empty ones twice as long: after a search
        that returned ``NO_ROOM``, which then runs again (best_first's Notes). Allocated as
        :func:`arrays` allocates them, or by the kernels beyond :data:`NUMPY_CELLS`."""
        cap = 2 * len(self.open_list.hf)
        if self.n <= NUMPY_CELLS:
            self.keep_heap(np.empty(cap, np.float64), np.empty(cap, np.float64),
                           np.empty(cap, np.int64), np.empty(cap, np.int32))
        else:
            self.keep_heap(*K.heap_arrays(cap))

    def keep_heap(self, hf, ht, hs, hc) -> None:
        """Keep the heap arrays a search returned (grown if it needed more room: the four
        grow together, so ``hf`` tells)."""
        if hf is not self.open_list.hf:
            self.open_list = self.open_list._replace(hf=hf, ht=ht, hs=hs, hc=hc)
            self._plain = (self._plain[0], tuple(self.open_list))
            self._places = None


def arrays(n: int, span: int, live: bool, vcell: bool) -> tuple:
    """:func:`astar_study.kernels.workspace_arrays`'s arrays, the same dtypes and sizes,
    allocated by NumPy (``tests/test_quick.py`` compares the two): a first search on a
    grid of up to :data:`NUMPY_CELLS` cells then does not compile that function (about a
    tenth of the first A*'s compile). As there, only ``mark`` and ``vcell`` are zeroed
    (np.zeros: pages of zeros, not written until a search writes them)."""
    m = max(K.RING * (span + 1), K.LAYER_RING)
    cap = max(1024, n // 8)
    cells = tuple(make(k, d) for make, k, d in zip(
        (np.empty, np.empty, np.empty, np.zeros, np.zeros, np.empty, np.empty),
        (n, n, n, n, n if vcell else 1, n if live else 1, n), K.CELL_DTYPES))
    open_list = tuple(np.empty(k, d) for k, d in zip(
        (cap, cap, cap, cap, m, m, K.RING, K.RING), K.OPEN_LIST_DTYPES))
    return cells, open_list


def workspace(n: int, span: int, live: bool = False, vcell: bool = False) -> Workspace:
    """The calling thread's workspace, grown if it cannot serve this search; a fresh,
    uncached one when ``n`` exceeds :data:`CACHE_CELLS`."""
    ws = getattr(_local, "ws", None)
    if ws is not None and ws.fits(n, span, live, vcell):
        return ws
    if n > CACHE_CELLS:
        return Workspace(n, span, live, vcell)
    if ws is not None:  # grown to serve what the old one served too
        n, span = max(n, ws.n), max(span, ws.span)
        live, vcell = live or ws.live, vcell or ws.vcell
    _local.ws = Workspace(n, span, live, vcell)
    return _local.ws


def needs_live(rule: tuple) -> bool:
    """Whether :func:`astar_study.kernels.best_first` with ``rule`` (a
    :class:`~astar_study.kernels.Rule` or the plain tuple of its fields,
    :func:`astar_study.search.kernel_plan`) needs the per-cell ``live`` keys: where stale
    entries are not told by f (:func:`astar_study.kernels.stale_by_f`). On a costmap
    every search needs them (:mod:`astar_study.kernels.core`); its callers pass
    ``live=True`` to :func:`for_best_first` then."""
    rule = K.Rule(*rule)
    return not _STALE_BY_F(rule.g_coef, rule.hp_coef, rule.child_rule)


#: The kernels' rule, run as Python (no compile before a first search: jit.as_python).
_STALE_BY_F = K.as_python(K.stale_by_f)


def for_best_first(rows: int, cols: int, rule: tuple, trace: bool = False,
                   live: bool | None = None) -> Workspace:
    """The calling thread's workspace for :func:`astar_study.kernels.best_first` with
    ``rule`` (see :func:`needs_live`; ``live``, if given, is its answer), with the
    per-cell V of traces when ``trace``."""
    if live is None:
        live = needs_live(rule)
    return workspace(rows * cols, rows + cols, live=live, vcell=bool(trace))


def release() -> None:
    """Drop the calling thread's workspace (its memory is freed when no search uses it)."""
    _local.ws = None
