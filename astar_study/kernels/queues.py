"""The open lists: a binary heap of parallel arrays with lazy deletion, a bucket queue for
integer priorities, a layered queue for exact, consistent f, and for costmaps a bucket
queue of more levels (whole cell costs) and a band queue (any costs); all pop in (f, tie
key, sequence) order.

They share one set of arrays, :class:`OpenList` (a workspace's, :mod:`.state`; a costed
search's own ring of lists, :func:`bucket_arrays`): the heap keeps its entries in
``hf``, ``ht``, ``hs``, ``hc``; the other queues keep entry ``e`` at position ``e`` of
the same arrays, ``hs[e]`` holding its successor in a linked list whose heads and tails
are ``bhead`` and ``btail`` (the bucket queue keeps the entry's cell in the same word,
:func:`bucket_cell`).
"""

from __future__ import annotations

from enum import IntEnum
from typing import NamedTuple

import numpy as np
from numba import njit

from ..conventions import Heuristic, StepCost, TieBreak
from .jit import (
    EV_PUSH_T,
    INNER,
    JIT,
    NO_CELL,
    NO_ROW,
    U0,
    U1,
    ChildRule,
    arrays_at,
    pointer,
    prefetch,
    trailing_zeros,
)
from .moves import counts_priority
from .paths import _grow_rows, _record


class OpenList(NamedTuple):
    """The open list's arrays (the layout :func:`heap_arrays` and
    :func:`astar_study.kernels.workspace_arrays` allocate)."""

    hf: np.ndarray  # float64: the entry's f (heap, layered queue)
    ht: np.ndarray  # float64: its tie key (heap, layered queue; :func:`tie_key`)
    hs: np.ndarray  # int64: its sequence key (heap) or its list successor, -1 last (the
    #                 bucket queue: successor and cell in one word, bucket_cell)
    hc: np.ndarray  # int32: its cell (not the bucket queue's)
    bhead: np.ndarray  # int32: list heads (bucket queue: RING levels of lists by h;
    btail: np.ndarray  # int32: list tails  layered queue: the LAYER_RING buckets)
    bcount: np.ndarray  # int64: entries per level (bucket queue)
    bmin: np.ndarray  # int64: per level, the smallest list that may be non-empty


#: The dtypes of :class:`OpenList`'s arrays, in its field order.
OPEN_LIST_DTYPES = (np.float64, np.float64, np.int64, np.int32, np.int32, np.int32,
                    np.int64, np.int64)
#: An open list given as its arrays or as the address of a table of their addresses and
#: lengths: its arrays (jit.arrays_at).
open_list_at = arrays_at(OPEN_LIST_DTYPES)


class Queue(IntEnum):
    """Which open list a search uses (:func:`astar_study.kernels.core.queue_of`)."""

    HEAP = 0
    BUCKET = 1  # bucket_ok (on a costmap, costed_ring)
    LAYERED = 2  # layered_ok
    BANDS = 3  # band_scale: costmaps only


@njit(inline="always")
def _before(fi, ti, si, fj, tj, sj):
    # Heap order: smaller f, then smaller tie key, then smaller sequence number.
    if fi != fj:
        return fi < fj
    if ti != tj:
        return ti < tj
    return si < sj


@njit(inline="always")
def _before_flat(fi, ti, si, fj, tj, sj):
    # _before without branches, for the choice between two children: that choice is a
    # coin flip for the branch predictor (benchmarks/open_list.py).
    return (fi < fj) | ((fi == fj) & ((ti < tj) | ((ti == tj) & (si < sj))))


# Both sifts move a hole and write the moving entry once. They are inlined into the
# search loops (Numba's IR inliner): a sift is a few instructions per level, and a call
# would also pass the four arrays and return its result through memory.
@njit(inline="always")
def _heap_push(hf, ht, hs, hc, size, f, tie, seq, cell):
    """Insert at position ``size`` (capacity is the caller's job) and sift up. Positions
    are unsigned (see best_first's Notes on unsigned indexes)."""
    i = np.uint64(size)
    while i != U0:
        up = (i - U1) >> U1
        if not _before(f, tie, seq, hf[up], ht[up], hs[up]):
            break
        hf[i] = hf[up]
        ht[i] = ht[up]
        hs[i] = hs[up]
        hc[i] = hc[up]
        i = up
    hf[i] = f
    ht[i] = tie
    hs[i] = seq
    hc[i] = cell


@njit(inline="always")
def _heap_pop(hf, ht, hs, hc, size):
    """Remove the top (returned as (f, cell)); ``size`` is the size before the pop."""
    top_f = hf[0]
    top_cell = hc[0]
    last = np.uint64(size - 1)  # positions unsigned, as in _heap_push
    f = hf[last]
    tie = ht[last]
    seq = hs[last]
    cell = hc[last]
    i = U0
    while True:
        best = (i << U1) | U1
        if best >= last:
            break
        if best + U1 < last:
            r = best + U1
            best += np.uint64(_before_flat(hf[r], ht[r], hs[r], hf[best], ht[best], hs[best]))
        if not _before(hf[best], ht[best], hs[best], f, tie, seq):
            break
        hf[i] = hf[best]
        ht[i] = ht[best]
        hs[i] = hs[best]
        hc[i] = hc[best]
        i = best
    hf[i] = f  # with size 1 this rewrites slot 0, now outside the heap
    ht[i] = tie
    hs[i] = seq
    hc[i] = cell
    return top_f, top_cell


# tie_key and push_entry are calls (INNER), not inlined in Numba's IR as the heap's sifts
# are: they are small enough for LLVM to inline, and Numba's IR inliner would type their
# body again at every call site of every kernel, which a cold start pays.
@njit(**INNER)
def tie_key(tie_break, g, h):
    """The tie key of an entry with ``g`` and ``h`` under ``tie_break`` (a TieBreak code),
    smaller first: -g for larger g, h for smaller h, 0 for FIFO and LIFO (their order is
    the sequence number's). The heap, the layered queue and JPS's layer stack all use it."""
    if tie_break == TieBreak.LARGER_G:
        return -g
    if tie_break == TieBreak.SMALLER_H:
        return h
    return 0.0


@njit(**INNER)
def push_entry(hf, ht, hs, hc, size, f, g, h, seq, tie_break, cell):
    """Push an open-list entry with the tie key of ``tie_break`` (:func:`tie_key`): FIFO
    by sequence number, LIFO by its negation. Returns the sequence key stored (``seq`` or
    ``-seq``)."""
    tie = tie_key(tie_break, g, h)
    key = -seq if tie_break == TieBreak.LIFO else seq
    _heap_push(hf, ht, hs, hc, size, f, tie, key, cell)
    return key


@njit(**JIT)
def stale_by_f(g_coef, hp_coef, child_rule):
    """Whether f tells stale heap entries exactly: every improvement strictly lowers f
    (module docstring). Distinct path costs differ by far more than an ulp of f (sums of
    1 and sqrt 2), so the rounded f drops too. Otherwise ``live`` must hold every cell."""
    return g_coef > 0.0 and hp_coef == 0.0 and child_rule == ChildRule.NONE


#: Levels of the bucket queue's ring: while level F is expanded every live entry has
#: f in [F, F + 2] (bucket_ok), so 4 levels never mix two values of f.
RING = 4


@njit(**JIT)
def bucket_ok(connectivity, cost_kind, h_kind, priority_unit, g_coef, weight, hp_coef,
              child_rule):
    """Whether the open list can be a bucket queue, with the heap's exact pop order.

    It can when every priority is an integer and a move changes it by 0, 1 or 2: unit
    steps in the priority, f = g + h, and h zero, Chebyshev on 8 neighbours or Manhattan
    on 4 (each changes by at most 1 per move, so f never drops). Then a ring of RING
    levels of f, each split by h (the larger_g / smaller_h ties: at one f, smaller h is
    larger g) into FIFO lists (stacks for LIFO), pops in (f, tie key, sequence) order.
    pyastar2d's rule, BFS and unit-cost Dijkstra qualify; octile costs and THESIS's
    Manhattan on 8 neighbours do not. A pop and a push are then O(1) list operations
    instead of O(log n) sifts (benchmarks/open_list.py compares the two in a bare A*).
    """
    unit = priority_unit or cost_kind == StepCost.UNIT
    h_ok = (h_kind == Heuristic.ZERO
            or (h_kind == Heuristic.CHEBYSHEV and connectivity == 8)
            or (h_kind == Heuristic.MANHATTAN and connectivity == 4))
    return (unit and h_ok and g_coef == 1.0 and weight == 1.0 and hp_coef == 0.0
            and child_rule == ChildRule.NONE)


#: Buckets of the layered queue's ring, and buckets per unit of f: while layer F is
#: expanded every queued f lies in [F, F + 2 sqrt 2] (layered_ok), inside the ring's
#: span of LAYER_RING / LAYER_SCALE = 4, so the ring never wraps onto itself.
LAYER_RING = 256
LAYER_SCALE = 64.0


@njit(**JIT)
def layered_ok(connectivity, cost_kind, h_kind, priority_unit, g_coef, weight, hp_coef,
               child_rule, tie_break):
    """Whether the open list can be the layered queue, with the heap's exact pop order.

    It can when f = g + h is exact (integer counts, :func:`counts_priority`, or whole
    numbers), h is consistent for the moves (so f never drops along a move, and no closed
    cell is ever improved), and ties go to the larger g (``larger_g``, or ``smaller_h``,
    the same order when f is equal and exact). MOVINGAI's A* and Dijkstra qualify.

    The queue, in pop order, is the current layer (a list of entries, all at the f of
    the cell being expanded, sorted by tie key and sequence) and then a ring of
    buckets of f holding every entry with a larger f. Why the layer can be a list: a
    child at its parent's f has a larger g than the parent, which was the smallest of
    the whole queue, so the child comes before every queued entry and is put at the
    front (among its siblings, in tie order); a layer's other entries were pushed from
    smaller f, and are sorted once, when the ring hands the layer over.
    """
    unit = priority_unit or cost_kind == StepCost.UNIT
    if connectivity == 4:
        consistent = h_kind != Heuristic.EUCLIDEAN
    elif unit:
        consistent = h_kind == Heuristic.ZERO or h_kind == Heuristic.CHEBYSHEV
    else:
        consistent = (h_kind == Heuristic.ZERO or h_kind == Heuristic.OCTILE
                      or h_kind == Heuristic.CHEBYSHEV)
    exact = counts_priority(cost_kind, priority_unit, h_kind, g_coef, weight, hp_coef) or (
        unit and h_kind != Heuristic.EUCLIDEAN and h_kind != Heuristic.OCTILE)
    return (consistent and exact and g_coef == 1.0 and weight == 1.0 and hp_coef == 0.0
            and child_rule == ChildRule.NONE
            and (tie_break == TieBreak.LARGER_G or tie_break == TieBreak.SMALLER_H))


@njit(**INNER)
def _sort_layer(head, key, nxt):
    """Sort the linked list from ``head`` (successors in ``nxt``) by ``key``, stably,
    and return its new head: a bottom-up merge sort (S. Tatham's), in place, O(m log m).
    The list comes in push order, so stability keeps the sequence order of equal keys."""
    if head < 0:
        return head
    k = 1
    while True:
        p = head
        head = -1
        tail = -1
        merges = 0
        while p >= 0:
            merges += 1
            q = p
            psize = 0
            for _ in range(k):
                psize += 1
                q = nxt[q]
                if q < 0:
                    break
            qsize = k
            while psize > 0 or (qsize > 0 and q >= 0):
                if psize == 0:
                    e = q
                    q = nxt[q]
                    qsize -= 1
                elif qsize == 0 or q < 0 or key[p] <= key[q]:
                    e = p
                    p = nxt[p]
                    psize -= 1
                else:
                    e = q
                    q = nxt[q]
                    qsize -= 1
                if tail < 0:
                    head = e
                else:
                    nxt[tail] = e
                tail = e
            p = q
        nxt[tail] = -1
        if merges <= 1:
            return head
        k *= 2


#: Layers of up to this many entries are sorted in a contiguous scratch (keys copied
#: once), larger ones as a linked list (:func:`_sort_layer`). On random maps with a fifth
#: of the cells blocked, layers hold tens of entries, rarely a thousand.
LAYER_SCRATCH = 2048


@njit(**INNER)
def _insertion_sort(key, idx, lo, hi, budget):
    """Insertion sort of ``key[lo:hi]`` (and ``idx`` with it), stable, stopping once it
    has moved entries more than ``budget`` places in all. Returns where it stopped, i:
    ``key[lo:i]`` is sorted, and all of it once i >= hi.

    Live layers come nearly sorted: entries pushed later mostly have a smaller g, so
    they come after the earlier ones in larger_g order, and a layer's sort usually
    finishes in a few moves per entry (:func:`_next_layer` gives it 8 per entry, and
    sorts a layer farther from sorted as a linked list)."""
    i = lo + 1
    while i < hi:
        # indexes unsigned (all >= lo >= 0): no negative-index fix-up (see jit.U0)
        k = key[np.uint64(i)]
        e = idx[np.uint64(i)]
        j = i
        while j > lo and key[np.uint64(j - 1)] > k:  # strict: equal keys keep their order
            uj = np.uint64(j)
            key[uj] = key[uj - U1]
            idx[uj] = idx[uj - U1]
            j -= 1
        key[np.uint64(j)] = k
        idx[np.uint64(j)] = e
        budget -= i - j
        i += 1
        if budget < 0:
            break
    return i


# ------------------------------------------------------------------ the bucket queue
# The helpers below are inlined into the search loop (inline="always"), which gives them
# the OpenList of its arrays' pointers (:func:`pointers`; jit.pointer says why not the
# arrays). Their list operations use unsigned positions: every entry id and list index
# is >= 0.


@njit(inline="always")
def pointers(ol):
    """The :class:`OpenList` of the data pointers of ``ol``'s arrays (jit.pointer)."""
    return OpenList(pointer(ol.hf), pointer(ol.ht), pointer(ol.hs), pointer(ol.hc),
                    pointer(ol.bhead), pointer(ol.btail), pointer(ol.bcount),
                    pointer(ol.bmin))


@njit(inline="always")
def bucket_start(ol, levels, cell, f, b, lifo, rmask):
    """Empty the bucket queue of ``rmask + 1`` levels (a power of two: RING, or
    :func:`costed_ring`'s) of ``levels`` lists each (rows + cols + 1: one per h) and make
    entry 0 for ``cell`` at integer priority ``f``, alone in list ``b`` of its level (as
    :func:`bucket_push` would: a stack's tail is not kept)."""
    ring = rmask + 1
    for i in range(ring * levels):  # loops, not slice fills (see _grow_rows)
        ol.bhead[i] = -1
        ol.btail[i] = -1
    for i in range(ring):
        ol.bcount[i] = 0
        ol.bmin[i] = levels
    lv = np.uint64(f & rmask)  # (f >= 0)
    i = lv * np.uint64(levels) + np.uint64(b)
    ol.hs[0] = _entry_word(-1, cell)
    ol.bhead[i] = 0
    if not lifo:
        ol.btail[i] = 0
    ol.bcount[lv] = 1
    ol.bmin[lv] = b


#: The low half of a bucket entry's word: its cell (:func:`bucket_cell`).
CELL_BITS = np.int64(0xFFFFFFFF)


@njit(inline="always")
def _entry_word(nxt, cell):
    """A bucket queue entry's word ``hs[e]``: its successor ``nxt`` (-1: none) in the high
    32 bits, its cell (>= 0, below 2**31) in the low 32, so that a pop reads one word of
    the entry, not two, and the word is negative exactly when there is no successor."""
    return (np.int64(nxt) << 32) | np.int64(cell)


@njit(inline="always")
def bucket_cell(ol, e):
    """The cell of the bucket queue's entry ``e`` (:func:`_entry_word`)."""
    return ol.hs[np.uint64(e)] & CELL_BITS


@njit(inline="always")
def bucket_push(ol, e, cell, f, b, lifo, levels, rmask):
    """Make entry ``e`` (>= 0) for ``cell`` at integer priority ``f`` (>= 0), in list ``b``
    of its level (its h under larger_g / smaller_h ties, else 0): at the end (FIFO) or at
    the front (``lifo``: the list is a stack, and its tail is not kept). ``rmask``: the
    levels less one (:func:`bucket_start`)."""
    hs, bhead, btail = ol.hs, ol.bhead, ol.btail
    lv = np.uint64(f & rmask)
    ue = np.uint64(e)
    i = lv * np.uint64(levels) + np.uint64(b)
    if lifo:
        hs[ue] = _entry_word(bhead[i], cell)
        bhead[i] = e
    else:
        hs[ue] = _entry_word(-1, cell)
        if btail[i] < 0:
            bhead[i] = e
        else:
            t = np.uint64(btail[i])
            hs[t] = _entry_word(e, bucket_cell(ol, t))
        btail[i] = e
    ol.bcount[lv] += 1
    ol.bmin[lv] = min(ol.bmin[lv], b)


@njit(inline="always")
def bucket_pop(ol, level, levels, rmask):
    """Take the first entry of the smallest non-empty list from ``level`` on (the queue
    is not empty). Returns (entry, its level: its integer f)."""
    hs, bhead, bcount, bmin = ol.hs, ol.bhead, ol.bcount, ol.bmin
    lv = np.uint64(level & rmask)
    while bcount[lv] == 0:  # fewer than rmask + 1 steps: live f lie in [level, level + rmask)
        level += 1
        lv = np.uint64(level & rmask)
    b = bmin[lv]
    while bhead[lv * np.uint64(levels) + np.uint64(b)] < 0:
        b += 1
    bmin[lv] = b
    i = lv * np.uint64(levels) + np.uint64(b)
    e = bhead[i]
    w = hs[np.uint64(e)]
    bhead[i] = w >> 32  # (the successor: _entry_word)
    if w < 0:
        ol.btail[i] = -1
    bcount[lv] -= 1
    if bcount[lv] == 0:
        bmin[lv] = levels
    return e, level


#: The costed bucket queue's largest ring (levels of f), and its most lists in all
#: (ring x lists per level; two int32 each): beyond, a costed search keeps the heap.
COSTED_RING_MAX = 1024
COSTED_LISTS_MAX = 1 << 22


@njit(**INNER)
def costed_ring(whole, largest, h_scale, levels):
    """The levels of a bucket queue for a costmap search whose rule :func:`bucket_ok`
    takes (unit steps, f = g + h with h zero, Chebyshev on 8 neighbours or Manhattan on
    4, times ``h_scale``), and the cost of the cell entered; 0 where it cannot have one.

    It can when every free cell's cost is a whole number (``whole``; the largest is
    ``largest``: :class:`~astar_study.kernels.core.Costs`): g, h (h_scale is the smallest
    cost, whole too) and f are then integers, exact in float64. A move from X to Y
    changes f by c(Y) + h_scale (h(Y) - h(X)), in [0, c_max + h_scale] (h is consistent:
    a move costs at least h_scale and changes the unscaled h by at most 1), so while
    level F is expanded every live entry has f in [F, F + c_max + h_scale], and a ring
    of more levels than that (a power of two, at most :data:`COSTED_RING_MAX`, and
    ``levels`` lists each, within :data:`COSTED_LISTS_MAX`) never mixes two values of f.
    Each level's lists are by the unscaled h, as in the uniform queue (at one f, smaller
    h is larger g), so the pop order is the heap's (f, tie key, sequence) order: every
    count is the heap's.

    No pass over the costs: the costmap's one pass found both
    (:func:`~astar_study.kernels.costmaps.scan_costs`)."""
    if not whole or h_scale != np.floor(h_scale) or largest >= COSTED_RING_MAX:
        return np.int64(0)
    top = max(h_scale, largest)
    ring = np.int64(RING)
    while ring <= top + h_scale:  # ring - 1 >= c_max + h_scale
        ring *= 2
    if ring > COSTED_RING_MAX or ring * levels > COSTED_LISTS_MAX:
        return np.int64(0)
    return ring


@njit(**JIT)  # JIT, not INNER: its np.empty calls share workspace_arrays' compiles
def bucket_arrays(ring, levels):
    """The list heads and tails of a bucket queue of ``ring`` levels of ``levels`` lists,
    its per-level counts and smallest lists (:class:`OpenList`'s ``bhead``, ``btail``,
    ``bcount``, ``bmin``), and the bitmap of its non-empty lists, cleared
    (:func:`bucket_pop_bits`: ``bit_words(levels)`` words per level)."""
    bits = np.empty(ring * bit_words(levels), dtype=np.uint64)
    for i in range(bits.shape[0]):  # a loop, not np.zeros (see the note atop kernels.paths)
        bits[i] = 0
    return (np.empty(ring * levels, dtype=np.int32), np.empty(ring * levels, dtype=np.int32),
            np.empty(ring, dtype=np.int64), np.empty(ring, dtype=np.int64), bits)


@njit(inline="always")
def bit_words(levels):
    """64-bit words of a level's bitmap of ``levels`` lists."""
    return (levels + 63) >> 6


@njit(inline="always")
def bucket_mark(bits, f, b, levels, rmask):
    """Mark list ``b`` of the level of ``f`` non-empty in the bitmap ``bits`` (a pointer,
    :func:`bucket_arrays`); after :func:`bucket_start` and every :func:`bucket_push`."""
    w = np.uint64(f & rmask) * np.uint64(bit_words(levels)) + np.uint64(b >> 6)
    bits[w] |= U1 << np.uint64(b & 63)


@njit(inline="always")
def bucket_pop_bits(ol, bits, level, levels, rmask):
    """:func:`bucket_pop` with the bitmap ``bits`` of the non-empty lists (a pointer,
    :func:`bucket_mark`): the smallest non-empty list of a level is the lowest set bit
    from its smallest list that may be non-empty on, a word (64 lists) at a time.

    For the costed queue (:func:`costed_ring`), whose levels hold entries of many values
    of h (a costmap's wave front) in lists far apart: there, the list-by-list search of
    bucket_pop reads many empty lists per pop."""
    hs, bhead, bcount, bmin = ol.hs, ol.bhead, ol.bcount, ol.bmin
    lv = np.uint64(level & rmask)
    while bcount[lv] == 0:  # fewer than rmask + 1 steps (costed_ring)
        level += 1
        lv = np.uint64(level & rmask)
    words = np.uint64(bit_words(levels))
    b = np.uint64(bmin[lv])
    w = lv * words + (b >> np.uint64(6))
    word = bits[w] & (~U0 << (b & np.uint64(63)))
    while word == U0:  # the level is not empty: a set bit follows
        w += U1
        word = bits[w]
    b = (w - lv * words) * np.uint64(64) + np.uint64(trailing_zeros(word))
    bmin[lv] = b
    i = lv * np.uint64(levels) + b
    e = bhead[i]
    word = hs[np.uint64(e)]
    bhead[i] = word >> 32  # (the successor: _entry_word)
    if word < 0:
        ol.btail[i] = -1
        bits[w] &= ~(U1 << (b & np.uint64(63)))
    bcount[lv] -= 1
    if bcount[lv] == 0:
        bmin[lv] = levels
    return e, level


# ------------------------------------------------------------------- the band queue
# For costed searches that the bucket queue cannot take (fractional costs, octile steps,
# the mean rule): entries in a ring of BANDS lists, band k holding the f in
# [k / S, (k + 1) / S) for a power of two S (band_scale), each list in push order, entry
# e at position e of the open list's arrays (``hs[e]`` its successor) and popped slots
# reused through a free list. A pop takes the smallest (f, tie key) of the lowest
# non-empty band, the first of equals in list order (the last under LIFO), which is the
# heap's (f, tie key, sequence) order: every entry of a higher band has a larger f, and
# an entry pushed below the current band (its f dropped, by rounding or an inconsistent
# h) goes into the current band, where it is compared exactly too. The queue's state is
# the tuple (current band, free list's head, entries ever made).

#: Bands of the band queue's ring: a power of two.
BANDS = 16384


@njit(**INNER)
def band_scale(largest, g_step, h_rise):
    """Bands per unit of f (a power of two, or 0.0 for none) of a band queue for a
    costmap search whose f = g_coef g + w h rises by at most ``g_step`` (g_coef times the
    largest step cost) times the largest cell cost (``largest``, of the free cells) plus
    ``h_rise`` (w times the scaled h's largest change in one move) in one move, so that
    while band k is current every live f lies below (k + BANDS - 1) / S: the ring never
    wraps onto itself."""
    rise = (g_step * largest + h_rise) * 1.001 + 1e-9  # (with room for the rounding of f)
    if not (rise < np.inf):
        return 0.0
    scale = 1.0
    while scale * rise > BANDS - 4:
        scale *= 0.5
    while 2.0 * scale * rise <= BANDS - 4:
        scale *= 2.0
    if scale < 2.0 ** -60 or scale > 2.0 ** 60:
        return 0.0
    return scale


@njit(inline="always")
def band_start(ol, f, scale):
    """Empty the ring and make entry 0 at ``f`` (its cell and tie key already written,
    as for the heap's one entry) alone in its band. Returns the queue's state."""
    for i in range(BANDS):
        ol.bhead[i] = -1
        ol.btail[i] = -1
    k = np.int64(f * scale)
    b = np.uint64(k & (BANDS - 1))
    ol.hs[0] = -1
    ol.bhead[b] = 0
    ol.btail[b] = 0
    return k, np.int64(-1), np.int64(1)


@njit(inline="always")
def _take_slot(hs, free, top):
    """An entry slot for a list queue: the head of the free list ``free`` (chained
    through ``hs``), else a new one at ``top``. Returns (the slot, the free list's head,
    the slots ever made)."""
    if free >= 0:
        return free, hs[np.uint64(free)], top
    return top, free, top + 1


@njit(inline="always")
def band_push(ol, f, tie, cell, state, scale):
    """Make an entry for ``cell`` at ``f`` with tie key ``tie``, in a free slot or a new
    one, at the end of its band's list (the current band's if ``f`` lies below it).
    Returns (the entry, the queue's state)."""
    cur, free, top = state
    hs = ol.hs
    e, free, top = _take_slot(hs, free, top)
    ue = np.uint64(e)
    ol.hf[ue] = f
    ol.ht[ue] = tie
    ol.hc[ue] = cell
    hs[ue] = -1
    b = np.uint64(max(np.int64(f * scale), cur) & (BANDS - 1))
    if ol.bhead[b] < 0:
        ol.bhead[b] = e
    else:
        hs[np.uint64(ol.btail[b])] = e
    ol.btail[b] = e
    return e, (cur, free, top)


@njit(inline="always")
def band_pop(ol, state, lifo):
    """Take the smallest entry (the queue is not empty) and free its slot. Returns (the
    entry, its f, its cell, the queue's state)."""
    cur, free, top = state
    hf, ht, hs, bhead = ol.hf, ol.ht, ol.hs, ol.bhead
    while bhead[np.uint64(cur & (BANDS - 1))] < 0:  # fewer than BANDS steps
        cur += 1
    b = np.uint64(cur & (BANDS - 1))
    best = bhead[b]
    before = np.int64(-1)  # best's predecessor in the list
    bf = hf[np.uint64(best)]
    bt = ht[np.uint64(best)]
    prev = best
    p = hs[np.uint64(best)]
    while p >= 0:
        up = np.uint64(p)
        fp = hf[up]
        tp = ht[up]
        if fp < bf or (fp == bf and (tp < bt or (lifo and tp == bt))):
            best = p
            before = prev
            bf = fp
            bt = tp
        prev = p
        p = hs[up]
    ub = np.uint64(best)
    nxt = hs[ub]
    if before < 0:
        bhead[b] = nxt
    else:
        hs[np.uint64(before)] = nxt
    if nxt < 0:
        ol.btail[b] = before
    hs[ub] = free
    return np.int64(best), bf, ol.hc[ub], (cur, np.int64(best), top)


# ----------------------------------------------------------------- the layered queue


@njit(inline="always")
def layer_start(ol, cell, f):
    """Empty the ring and make entry 0 for ``cell`` at ``f``, alone in the current layer
    (whose head is then 0). Returns the ring position of ``f``."""
    for i in range(LAYER_RING):
        ol.bhead[i] = -1
        ol.btail[i] = -1
    ol.hf[0] = f
    ol.ht[0] = 0.0
    ol.hc[0] = cell
    ol.hs[0] = -1
    return np.int64(f * LAYER_SCALE) & (LAYER_RING - 1)


@njit(inline="always")
def layer_pop(ol, head, free, block, cols):
    """Take the current layer's first entry, ``head`` (>= 0), and put its slot on the
    free list from ``free``. Returns (its cell, its f, the layer's new head, the free
    list's).

    The new head is the likely next pop: the rows above, at and below its cell of each
    pointer of ``block`` (the arrays an expansion reads first) are prefetched, so that
    they arrive during this expansion (a large map's search waits on their misses)."""
    ue = np.uint64(head)
    nxt = ol.hs[ue]
    ol.hs[ue] = free  # the entry is done with: its slot is reused
    if nxt >= 0:
        bu, mark, gbits, pmove = block
        cell = np.int64(ol.hc[np.uint64(nxt)])
        for d in range(-1, 2):
            i = cell + d * cols
            prefetch(bu, i)
            prefetch(mark, i)
            prefetch(gbits, i)
            prefetch(pmove, i)
    return ol.hc[ue], ol.hf[ue], nxt, head


@njit(inline="always")
def layer_push(ol, cell, f, tie, lists, layer_f):
    """Make an entry for ``cell`` at ``f`` with tie key ``tie``, in a popped entry's slot
    (the free list) or a new one. At the current layer's f (``layer_f``) it goes into the
    layer (:func:`layered_ok` says why there), among the entries this expansion put at the
    layer's front, in tie order; else at the end of its ring bucket.

    ``lists`` is (the layer's head, the entries this expansion put in the layer, the free
    list's head, entries ever made); returns it updated."""
    head, siblings, free, size = lists
    ht, hs = ol.ht, ol.hs
    e, free, size = _take_slot(hs, free, size)
    ue = np.uint64(e)
    ol.hf[ue] = f
    ht[ue] = tie
    ol.hc[ue] = cell
    if f == layer_f:
        prev = -1
        cur = head
        j = 0
        while j < siblings and ht[np.uint64(cur)] <= tie:
            prev = cur
            cur = hs[np.uint64(cur)]
            j += 1
        hs[ue] = cur
        if prev < 0:
            head = e
        else:
            hs[np.uint64(prev)] = e
        return head, siblings + 1, free, size
    b = np.uint64(np.int64(f * LAYER_SCALE) & (LAYER_RING - 1))
    hs[ue] = -1
    if ol.bhead[b] < 0:
        ol.bhead[b] = e
    else:
        hs[np.uint64(ol.btail[b])] = e
    ol.btail[b] = e
    return head, siblings, free, size


@njit(**INNER)
def _next_layer(hf, ht, hs, hc, bhead, btail, cb, lkey, lid, mark, closed_s, free):
    """Hand the ring's smallest f over as the new layer: every live entry at that f,
    sorted by tie key and sequence (``lkey``, ``lid``: scratch of LAYER_SCRATCH).
    The arrays may come as pointers (:func:`~astar_study.kernels.jit.pointer`, as the
    search loop passes them: no reference counts) or as arrays.

    An entry whose cell is closed (``mark`` holds ``closed_s``) is stale, and its slot
    goes to the free list from ``free`` instead of the sort: under this queue's
    conditions (:func:`layered_ok`) a cell improved after its push has a newer entry at
    a smaller f, popped and closed before this layer, so these are exactly the entries
    the search would pop and skip. Returns (head of the layer, or -1 if every entry was
    stale; live entries in it; ring position; stale entries dropped; head of the free
    list)."""
    while bhead[np.uint64(cb)] < 0:  # fewer than LAYER_RING steps: the ring is not empty
        cb = (cb + 1) & (LAYER_RING - 1)
    e = bhead[np.uint64(cb)]
    fmin = hf[np.uint64(e)]
    while e >= 0:  # a bucket may hold several values of f (indexes >= 0: unsigned)
        ue = np.uint64(e)
        if hf[ue] < fmin:
            fmin = hf[ue]
        e = hs[ue]
    e = bhead[np.uint64(cb)]
    lh = -1  # the layer, then the bucket's rest, both kept in push order
    lt = -1
    rh = -1
    rt = -1
    m = 0
    stale = 0
    while e >= 0:
        ue = np.uint64(e)
        nx = hs[ue]
        hs[ue] = -1
        if hf[ue] == fmin and mark[np.uint64(hc[ue])] == closed_s:
            hs[ue] = free
            free = e
            stale += 1
        elif hf[ue] == fmin:
            if m < LAYER_SCRATCH:
                lkey[np.uint64(m)] = ht[ue]
                lid[np.uint64(m)] = e
            m += 1
            if lt < 0:
                lh = e
            else:
                hs[np.uint64(lt)] = e
            lt = e
        else:
            if rt < 0:
                rh = e
            else:
                hs[np.uint64(rt)] = e
            rt = e
        e = nx
    bhead[np.uint64(cb)] = rh
    btail[np.uint64(cb)] = rt
    if m == 0:
        return np.int64(-1), m, cb, stale, free
    # Nearly sorted, as layers come, in the scratch; larger or farther from sorted (rare),
    # as the linked list (the scratch's keys are copies: the list is still in push order).
    if m > LAYER_SCRATCH or _insertion_sort(lkey, lid, np.int64(0), m, 8 * m) < m:
        return np.int64(_sort_layer(lh, ht, hs)), m, cb, stale, free
    for i in range(m - 1):  # entry ids are >= 0: unsigned
        ui = np.uint64(i)
        hs[np.uint64(lid[ui])] = lid[ui + U1]
    hs[np.uint64(lid[np.uint64(m - 1)])] = -1
    return np.int64(lid[0]), m, cb, stale, free


# ------------------------------------------------------------ allocation and growth


@njit(**JIT)  # JIT, not INNER: its np.empty calls share workspace_arrays' compiles
def heap_arrays(cap):
    """An empty open list of capacity ``cap``: f, tie key, sequence number, cell."""
    return (np.empty(cap, dtype=np.float64), np.empty(cap, dtype=np.float64),
            np.empty(cap, dtype=np.int64), np.empty(cap, dtype=np.int32))


@njit(**INNER)
def push_start(tr, cells, heap, start, h0, start_parent, tie_break, trace_on):
    """First entry of the searches with loops of their own (JPS, Theta*).

    ``cells`` is the workspace's :class:`~astar_study.kernels.state.Cells` (its stamp
    ``base``: open cells are stamped ``base + 1``, closed ones ``base + 2``) and ``heap``
    its four heap arrays (f, tie key, sequence, cell), empty. The start becomes open with
    g = 0, f = ``h0`` and parent ``start_parent``, the heap's one entry. Returns the trace
    rows used: the start's push is recorded in ``tr`` (the caller's, at least 1 row) when
    ``trace_on``.
    """
    g, fval, parent, mark, base = cells
    hf, ht, hs, hc = heap
    g[start] = 0.0
    parent[start] = start_parent
    fval[start] = h0
    mark[start] = base + 1
    _heap_push(hf, ht, hs, hc, 0, h0, h0 if tie_break == TieBreak.SMALLER_H else 0.0, 0,
               start)
    ntr = 0
    if trace_on:
        _record(tr, NO_ROW, EV_PUSH_T, np.int64(start), NO_CELL, 0.0, h0, 0.0, 0.0, h0)
        ntr = 1
    return ntr


@njit(**INNER)
def grown_heap(hf, ht, hs, hc):
    """Four arrays of one length with :func:`heap_arrays`' dtypes (f, tie key, sequence,
    cell: the heap's, and the first four of JPS's ring pool), doubled, their entries
    copied (a loop, not slices: see :func:`_grow_rows`)."""
    nf, nt, ns, nc = heap_arrays(2 * hf.shape[0])
    for i in range(hf.shape[0]):
        nf[i] = hf[i]
        nt[i] = ht[i]
        ns[i] = hs[i]
        nc[i] = hc[i]
    return nf, nt, ns, nc


@njit(**INNER)
def make_room(hf, ht, hs, hc, tr, size, ntr, room, trace_on):
    """Double the heap if ``room`` more entries might not fit, and the trace if
    ``room + 2`` more rows might not; called outside the hot loops, never inside."""
    if size + room > hf.shape[0]:
        hf, ht, hs, hc = grown_heap(hf, ht, hs, hc)
    if trace_on and ntr + room + 2 > tr.shape[0]:
        tr = _grow_rows(tr)
    return hf, ht, hs, hc, tr
