"""The keyed heap of the incremental searches (D* Lite, LPA*: :mod:`.dstar`).

They change and remove the key of a cell that is in the queue, which lazy deletion
cannot do without losing their correctness argument (a cell is in the queue exactly
when it is locally inconsistent). So they use an indexed 4-ary heap: one entry per
cell at most, ``pos[cell]`` its position (-1: not in the heap), keys (k1, k2) compared
lexicographically, then the cell id, so that the pop order is fully determined by the
keys.

Layout: an entry is one record of 4 words, (k1, k2, cell, unused), in one float64
array (the cell's word read through an int64 pointer to the same memory), positions
from 1. The heap is 4-ary: the children of position i are 4i - 2 .. 4i + 1, whose 128
bytes start at a multiple of 64 and so are two whole cache lines (NumPy and Numba align
arrays of this size to 64 bytes), and the parent of j is (j + 2) // 4. D* Lite's
re-keyed entries and its removals' holes go down to the bottom (their keys grew, or a
removal's hole takes the heap's last entry), and a 4-ary heap has half a binary one's
levels: half the entries moved, each move a write of the moved cell's position (a
random cell of the map). A removal moves the hole down to a leaf along the least
children, one choice of four per level, and sifts the heap's last entry up from there
(bottom-up: that entry usually belongs near the bottom); a key change sifts the entry
up from its place, or, where it does not belong higher, the same way as a removal.

Keys compare as the int64 words of their bits: the keys are never negative (sums of
non-negative costs, +0.0 at the least, or +inf), and non-negative IEEE doubles order as
their bits do, so a comparison is three integer ones, without the unordered (NaN) cases
that float comparisons compile to.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit

from .jit import INNER, JIT, pointer, pointer_as

#: Words per entry of a KeyedHeap's ``keys``.
KEY_WORDS = 4


class KeyedHeap(NamedTuple):
    """An indexed 4-ary heap of cells keyed by (k1, k2) (:func:`keyed_heap`)."""

    keys: np.ndarray  # float64 (KEY_WORDS (n + 1),): the entry at position i (1 .. size)
    #                   is (k1, k2, cell as int64 bits, unused) at KEY_WORDS * i
    pos: np.ndarray  # int32 (n,): per cell, its position in the heap, -1 if not in it
    size: np.ndarray  # int64 (1,): entries


class KeyedPointers(NamedTuple):
    """The pointers the heap's functions take (:func:`keyed_pointers`)."""

    keys: object  # float64 words of ``KeyedHeap.keys``
    cells: object  # the same memory as int64 words (the entries' cells)
    pos: object
    size: object


@njit(**JIT)
def keyed_heap(n):
    """An empty :class:`KeyedHeap` for cells 0 .. n - 1 (as a plain tuple): room for every
    cell once, so it never grows."""
    pos = np.empty(n, dtype=np.int32)
    for i in range(n):
        pos[i] = -1
    size = np.empty(1, dtype=np.int64)
    size[0] = 0
    return np.empty(KEY_WORDS * (n + 1), dtype=np.float64), pos, size


@njit(inline="always")
def keyed_pointers(heap):
    """The :class:`KeyedPointers` of the plain tuple ``heap`` (the caller keeps it alive:
    :func:`~astar_study.kernels.jit.pointer`)."""
    keys, pos, size = heap
    return KeyedPointers(pointer(keys), pointer_as(keys, np.int64), pointer(pos),
                         pointer(size))


@njit(inline="always")
def keyed_top(kh):
    """(k1, k2, cell) of the smallest entry (the heap is not empty)."""
    return kh.keys[KEY_WORDS], kh.keys[KEY_WORDS + 1], kh.cells[KEY_WORDS + 2]


@njit(inline="always")
def keyed_key(kh, cell):
    """(k1, k2) of ``cell``, which is in the heap."""
    at = np.int64(kh.pos[cell]) * KEY_WORDS
    return kh.keys[at], kh.keys[at + 1]


@njit(inline="always")
def _bits(kh, k1, k2):
    """The int64 words of the keys ``k1`` and ``k2`` (the module docstring: in the
    floats' order), through the spare words of record 0 (positions start at 1)."""
    kh.keys[2] = k1
    kh.keys[3] = k2
    return kh.cells[2], kh.cells[3]


@njit(inline="always")
def _keyed_before(a1, a2, ac, b1, b2, bc):
    # (k1, k2, cell) order, on the keys' bits
    if a1 != b1:
        return a1 < b1
    if a2 != b2:
        return a2 < b2
    return ac < bc


@njit(inline="always")
def _keyed_before_flat(a1, a2, ac, b1, b2, bc):
    # _keyed_before without branches, for the choice between two children (a coin flip
    # for the branch predictor)
    return (a1 < b1) | ((a1 == b1) & ((a2 < b2) | ((a2 == b2) & (ac < bc))))


@njit(inline="always")
def _keyed_move(kh, to, at):
    """Copy the entry at position ``at`` to position ``to``."""
    t = to * KEY_WORDS
    a = at * KEY_WORDS
    w = kh.cells
    w[t] = w[a]
    w[t + 1] = w[a + 1]
    cell = w[a + 2]
    w[t + 2] = cell
    kh.pos[cell] = to


@njit(inline="always")
def _keyed_set(kh, i, k1, k2, cell):
    """Write the entry (k1, k2, cell), keys as bits, at position ``i``."""
    at = i * KEY_WORDS
    w = kh.cells
    w[at] = k1
    w[at + 1] = k2
    w[at + 2] = cell
    kh.pos[cell] = i


@njit(inline="always")
def keyed_parent(i):
    """The position of the parent of position ``i`` >= 2 (the module docstring)."""
    return (i + 2) >> 2


@njit(inline="always")
def _lesser(kh, a, b):
    """Whichever of positions ``a`` and ``b`` holds the smaller entry (no two are
    equal: their cells differ), without branches (a coin flip for the predictor)."""
    w = kh.cells
    x = a * KEY_WORDS
    y = b * KEY_WORDS
    return b if _keyed_before_flat(w[y], w[y + 1], w[y + 2], w[x], w[x + 1],
                                   w[x + 2]) else a


@njit(inline="always")
def _least_child(kh, i, size):
    """The position of the least child of position ``i`` (which has one) in a heap of
    ``size`` entries."""
    c = 4 * i - 2
    if c + 3 <= size:  # all four (the common case: a tournament of three choices)
        return _lesser(kh, _lesser(kh, c, c + 1), _lesser(kh, c + 2, c + 3))
    best = c
    for j in range(c + 1, size + 1):
        best = _lesser(kh, best, j)
    return best


@njit(**INNER)
def _keyed_up(kh, i, k1, k2, cell):
    """Put the entry (k1, k2, cell), keys as bits, at hole ``i`` and sift it up to its
    place."""
    w = kh.cells
    while i > 1:
        up = keyed_parent(i)
        u = up * KEY_WORDS
        if not _keyed_before(k1, k2, cell, w[u], w[u + 1], w[u + 2]):
            break
        _keyed_move(kh, i, up)
        i = up
    _keyed_set(kh, i, k1, k2, cell)


@njit(**INNER)
def _keyed_sink(kh, i, k1, k2, cell):
    """Put the entry (k1, k2, cell), keys as bits, no smaller than the entry above hole
    ``i``, at the hole: the hole goes down to a leaf along the least children, then
    the entry up from there (bottom-up: one choice of four per level on the way down,
    and the entry usually belongs near the bottom: a removed entry's hole takes the heap's
    last entry, a re-keyed one's key grew)."""
    size = kh.size[0]
    while 4 * i - 2 <= size:
        c = _least_child(kh, i, size)
        _keyed_move(kh, i, c)
        i = c
    _keyed_up(kh, i, k1, k2, cell)


@njit(inline="always")
def _above_parent(kh, i, k1, k2, cell):
    """Whether the entry (k1, k2, cell), keys as bits, put at hole ``i``, comes before
    the parent of ``i`` (so it belongs higher up)."""
    if i <= 1:
        return False
    u = keyed_parent(i) * KEY_WORDS
    w = kh.cells
    return _keyed_before(k1, k2, cell, w[u], w[u + 1], w[u + 2])


@njit(inline="always")
def _keyed_place(kh, i, k1, k2, cell):
    """Put the entry (k1, k2, cell), keys as bits, at hole ``i`` and sift it to its
    place."""
    if _above_parent(kh, i, k1, k2, cell):
        _keyed_up(kh, i, k1, k2, cell)
    else:
        _keyed_sink(kh, i, k1, k2, cell)


@njit(**JIT)
def keyed_push(kh, cell, k1, k2):
    """Insert ``cell``, which is not in the heap, with key (k1, k2)."""
    i = kh.size[0] + 1
    kh.size[0] = i
    b1, b2 = _bits(kh, k1, k2)
    _keyed_up(kh, i, b1, b2, np.int64(cell))


@njit(**JIT)
def keyed_update(kh, cell, k1, k2):
    """Change the key of ``cell``, which is in the heap, to (k1, k2)."""
    b1, b2 = _bits(kh, k1, k2)
    _keyed_place(kh, np.int64(kh.pos[cell]), b1, b2, np.int64(cell))


@njit(**JIT)
def keyed_remove(kh, cell):
    """Remove ``cell``, which is in the heap: the last entry fills its hole."""
    i = np.int64(kh.pos[cell])
    kh.pos[cell] = -1
    last = kh.size[0]
    kh.size[0] = last - 1
    if i != last:
        at = last * KEY_WORDS
        w = kh.cells
        _keyed_place(kh, i, w[at], w[at + 1], w[at + 2])


@njit(**JIT)
def keyed_pop(kh):
    """Remove the smallest entry (the heap is not empty) and return its cell."""
    cell = kh.cells[KEY_WORDS + 2]
    keyed_remove(kh, cell)
    return cell


@njit(**JIT)
def keyed_clear(kh):
    """Empty the heap (every ``pos`` of its entries back to -1)."""
    for i in range(1, kh.size[0] + 1):
        kh.pos[kh.cells[i * KEY_WORDS + 2]] = -1
    kh.size[0] = 0
