"""Jump Point Search: optimal 8-connected search that expands only jump points.

JPS (Harabor and Grastien 2011) is A* on a pruned graph: from a cell reached in direction
d, only the *natural* neighbours (those no other optimal path reaches more cheaply without
passing the cell) and the *forced* ones (those an obstacle makes reachable only through
the cell) are kept, and instead of generating a neighbour the search *jumps* along d until
it meets a cell with a forced neighbour, the goal, or (moving diagonally) a cell from which
a straight jump finds one. Only those jump points enter the open list; the cells passed on
the way are *scanned*. The result is optimal: its cost equals A*'s on every instance.

Two rule sets, chosen by ``conventions.corner_cutting``:

``"never"`` (the Moving AI benchmark; Harabor and Grastien 2014)
    A diagonal step needs both orthogonal cells it passes free. Diagonal moves have no
    forced neighbours. Moving straight, a cell is a jump point when a side cell is free
    and the side cell of the previous cell is blocked (the obstacle has just ended): the
    side cell (and the diagonal ahead of it) can be reached optimally only from here.
``"allowed"`` and ``"if_one_free"`` (the original 2011 rules)
    Diagonal steps may cut corners (into any free cell, or only if at least one of the two
    orthogonal cells is free). Moving straight, a cell is a jump point when a side cell is
    blocked and the diagonal ahead of it is free; moving diagonally, when a cell behind
    (orthogonal to the move) is blocked and the diagonal beyond it is free. Every move the
    pruned set proposes is still checked against the corner rule.

Supported conventions: ``connectivity=8``, ``step_cost="octile"``, ``goal_test="expand"``
(JPS must close the goal to be optimal; ``"generate"`` raises rather than being silently
reinterpreted), any admissible heuristic (``"octile"``, ``"euclidean"``, ``"chebyshev"``,
``"zero"``; ``"manhattan"`` overestimates diagonals and would cost optimality, so it
raises), any tie rule (applied to jump points as the A* kernel applies it to cells).

Counts: ``expanded`` = jump points closed; ``generated`` = distinct jump points ever put in
the open list (start included); ``pushes`` = all insertions; ``reopened`` = 0 (with a
consistent heuristic no closed jump point is improved; none is reopened); ``scanned`` =
cells stepped onto by the jumps, counted every time a jump passes them (repeated scans of
the same cell included), jump points themselves included. ``path`` is the full
cell-by-cell path: the jump points with the straight or diagonal runs between them filled
in, so consecutive cells are adjacent and ``cost`` is the recomputed octile cost.

``trace=True`` records push, update and pop events of jump points (``V`` and, for the
start, ``h_parent`` are 0).

References
----------
D. Harabor and A. Grastien, "Online Graph Pruning for Pathfinding on Grid Maps", AAAI 2011;
D. Harabor and A. Grastien, "Improving Jump Point Search", ICAPS 2014 (no corner cutting).

Examples
--------
>>> import numpy as np, astar_study as ast
>>> grid = np.zeros((5, 5), bool); grid[1, 1:4] = True
>>> res = ast.search(grid, (0, 0), (4, 4), "jps", "movingai")
>>> res.found, res.moves, round(res.cost, 3)
(True, 6, 6.828)
"""

from __future__ import annotations

import functools
from typing import NamedTuple

import numpy as np
from numba import njit

from .jit import (
    EV_POP_T,
    EV_PUSH,
    EV_UPDATE,
    INNER,
    JIT,
    NO_TRACE,
    TRACE_COLUMNS,
    U1,
    leading_zeros,
    trailing_zeros,
)
from .moves import (
    DC8,
    DR8,
    corner_ok_py,
    counts_priority,
    heuristic,
    heuristic_counts,
    octile_value,
    pack_counts,
    unpack_counts,
)
from .paths import _record, path_metrics
from .queues import (
    _heap_pop,
    _heap_push,
    grown_heap,
    make_room,
    push_entry,
    push_start,
    tie_key,
)
from .theta import (
    CORNER_IF_ONE_FREE,
    CORNER_NEVER,
    COST_OCTILE,
    H_OCTILE,
    Cells,
    Heap,
    Query,
)

#: Ring buckets per unit of f (layered JPS, see jps_kernel); a power of two, so
#: f * RING_SCALE is exact. Finer buckets keep the heap shallower, coarser ones the ring
#: smaller (a query walks its empty buckets, and the workspace keeps 4 bytes a bucket).
RING_SCALE = 32


class JumpTables(NamedTuple):
    """What JPS reads besides the query's map."""

    row_bits: np.ndarray  # uint64, (rows, cols // 64 + 1): row_words(grid)
    succ: np.ndarray  # int8, (3, 9, 256, 9): successor_table()


class JpsRule(NamedTuple):
    """What a JPS query runs with besides its map."""

    heuristic: int  # a Heuristic code, admissible (not Manhattan)
    corner: int  # a CornerRule code
    tie_break: int  # a TieBreak code
    trace: bool  # record every open-list event
    layered: bool  # the layer stack and the ring of buckets (jps_kernel's Notes)


class Layers(NamedTuple):
    """The layered open list's arrays, kept by the workspace between queries."""

    stack: np.ndarray  # int32, at least rows * cols: the layer stack
    bhead: np.ndarray  # int32, rmask + 1 (a power of two): the ring's bucket heads, all
    #                    -1, and left all -1 on return
    rmask: int


class Scan(NamedTuple):
    """What :func:`_jump` needs besides the bit lines and where it jumps from."""

    rows: int
    cols: int
    goal: int  # flat cell id
    gr: int  # the goal's row and column
    gc: int
    corner: int  # a CornerRule code


class Pool(NamedTuple):
    """The ring's entries (layered JPS): f, tie key, sequence and cell as in the heap,
    and the link to the next entry of the bucket or the free list."""

    rf: np.ndarray  # float64
    rt: np.ndarray  # float64
    rs: np.ndarray  # int64
    rc: np.ndarray  # int32
    rn: np.ndarray  # int32

#: Bit constants, typed: Numba mixes uint64 with int64 into float64.
_ONES = np.uint64(0xFFFFFFFFFFFFFFFF)
_U1 = U1
_U63 = np.uint64(63)
_TOP = np.uint64(1) << np.uint64(63)


@njit(**INNER)
def _line_words(rows, cols):
    """Length of the array :func:`_pack_lines` fills."""
    return (rows // 64 + 1) * (cols + 2) + (cols // 64 + 1) * (rows + 2)


def row_words(grid):
    """The rows of a (rows, cols) bool grid as bits: a (rows, cols // 64 + 1) uint64 array,
    bit c & 63 of word c >> 6 set where cell (r, c) is an obstacle, 0 past the row's end
    (:func:`_pack_lines`' input): numpy's packbits, viewed as little-endian words, with
    no loop over cells or bytes. Python, not jitted: it runs before the kernel."""
    rows, cols = grid.shape
    rb = np.packbits(grid, axis=1, bitorder="little")
    out = np.zeros((rows, 8 * (cols // 64 + 1)), np.uint8)
    out[:, :rb.shape[1]] = rb
    # little-endian words; a no-op conversion on little-endian machines
    return out.view("<u8").astype(np.uint64, copy=False)


@njit(**INNER)
def _pack_lines(row_words, rows, cols, lines, blk):
    """Write the obstacle map as bit lines into ``lines``, for the scans of :func:`_jump`.

    ``row_words`` is :func:`row_words` of the grid; ``lines`` has :func:`_line_words`
    entries and holds two line sets. Axis 0: one line per column, bit r of word r >> 6 is
    cell (r, c); word w of column c at ``w * (cols + 2) + c + 1``. Axis 1: one line per
    row, bit c of word c >> 6 is cell (r, c); word w of row r at ``base1 + w * (rows + 2)
    + r + 1`` with ``base1 = (rows // 64 + 1) * (cols + 2)``. A set bit is an obstacle.
    Outside the grid counts as blocked: the lines -1 and cols (rows) beside the grid are
    all ones, and so are the positions past the end of every line (each line has
    ``limit // 64 + 1`` words, so position ``limit`` exists and stops every forward scan).

    The rows are ``row_words`` copied; the columns are its 64 x 64 bit blocks transposed
    in ``blk`` by 6 rounds of swapping off-diagonal blocks of 32, 16, ..., 1 bits (Warren,
    Hacker's Delight, 7-3), a word at a time rather than a bit per cell. ``blk`` is 64
    uint64 of scratch, the caller's: Numba compiles ``np.empty`` once per kind of caller
    (INNER or JIT flags), so an allocation here would add a compile to a cold start. The
    block is transposed in 64 contiguous words of its own, not in place in ``lines``,
    where the words of one block lie ``cols + 2`` apart.
    """
    w0 = rows // 64 + 1
    s0 = cols + 2
    w1 = cols // 64 + 1
    s1 = rows + 2
    base1 = w0 * s0
    for w in range(w1):
        o = base1 + w * s1
        lines[o] = _ONES
        for r in range(rows):
            lines[o + r + 1] = row_words[r, w]
        lines[o + rows + 1] = _ONES
    pad = _ONES << np.uint64(cols & 63)
    for i in range(s1):
        lines[base1 + (w1 - 1) * s1 + i] |= pad
    for br in range(w0):
        for bw in range(w1):
            for i in range(64):  # bit j of blk[i] is entry (i, j) of the block
                r = 64 * br + i
                blk[i] = row_words[r, bw] if r < rows else np.uint64(0)
            j = np.uint64(32)
            m = np.uint64(0x00000000FFFFFFFF)  # the low half of every 2j-bit group
            while j != 0:
                for k in range(64):
                    if (k & j) == 0:
                        t = ((blk[k] >> j) ^ blk[k + j]) & m
                        blk[k] ^= t << j
                        blk[k + j] ^= t
                j >>= np.uint64(1)
                m ^= m << j
            for k in range(min(64, cols - 64 * bw)):
                lines[br * s0 + 64 * bw + k + 1] = blk[k]
        lines[br * s0] = _ONES
        lines[br * s0 + cols + 1] = _ONES
    pad = _ONES << np.uint64(rows & 63)
    for i in range(s0):
        lines[(w0 - 1) * s0 + i] |= pad


@njit(**INNER)
def _jump(lines, scan, r, c, dr, dc):
    """Jump from (r, c) in direction (dr, dc); a diagonal's first step is legal (caller),
    a straight jump's first step is checked here. ``lines`` is the map as
    :func:`_pack_lines` writes it, the only array read (each array argument is 7 machine
    arguments of the call, which runs for every pruned direction of every expansion);
    ``scan`` a :class:`Scan`.

    Returns (jump point or -1, cells scanned, the straight scans of a diagonal included).

    One function with no calls inside: the straight scan is written once and run once
    for a straight jump, twice (vertical, then horizontal) from every diagonal step.
    Numba does not prune reference counts across two levels of calls (a known Numba limitation),
    so scans split into functions called from the diagonal loop would incref and decref
    ``lines`` on every call.

    The straight scan reads 64 cells per word (block-based jumps, Harabor and Grastien
    2014): in the scan's line and its two side lines it forms the word of cells that stop
    the scan (an obstacle, a cell with a forced neighbour, the goal) and takes the first
    set bit in the direction of the scan. The cells before it are the scanned ones.
    """
    rows, cols, goal = scan.rows, scan.cols, scan.goal
    gr, gc, corner = scan.gr, scan.gc, scan.corner
    scanned = 0
    cell = r * cols + c
    vstep = dr * cols
    s0 = cols + 2  # cell (r, c) is bit r & 63 of lines[(r >> 6) * s0 + c + 1]
    base1 = (rows // 64 + 1) * s0
    diagonal = dr != 0 and dc != 0
    axis = 0 if dc == 0 else 1  # the straight jump's one scan: 0 vertical, 1 horizontal
    while True:
        if diagonal:
            r += dr
            c += dc
            cell += vstep + dc
            scanned += 1
            if cell == goal:
                return cell, scanned
            if corner != CORNER_NEVER:
                # 2011 rules: a blocked cell behind, orthogonal to the move, with a free
                # diagonal beyond it.
                if 0 <= c - dc < cols and 0 <= r + dr < rows:  # (indexes >= 0: unsigned)
                    w = lines[np.uint64((r >> 6) * s0 + c - dc + 1)]
                    wn = lines[np.uint64(((r + dr) >> 6) * s0 + c - dc + 1)]
                    if (w >> np.uint64(r & 63)) & _U1 and not (
                        (wn >> np.uint64((r + dr) & 63)) & _U1
                    ):
                        return cell, scanned
                if 0 <= r - dr < rows and 0 <= c + dc < cols:
                    i = ((r - dr) >> 6) * s0 + 1
                    sh = np.uint64((r - dr) & 63)
                    if ((lines[np.uint64(i + c)] >> sh) & _U1
                            and not ((lines[np.uint64(i + c + dc)] >> sh) & _U1)):
                        return cell, scanned
            axis = 0
        while axis < 2:
            # One straight scan from position ``pos`` of its line in direction ``d``;
            # word w of the line is lines[i0 + w * stride], its side lines are at -/+ 1.
            if axis == 0:
                pos, d, limit = r, dr, rows
                i0 = c + 1
                stride = s0
                gpos = gr if gc == c else -1
            else:
                pos, d, limit = c, dc, cols
                i0 = base1 + r + 1
                stride = rows + 2
                gpos = gc if gr == r else -1
            words = limit // 64 + 1
            x = np.int64(-1)  # where the scan stops (-1: off the start of the line)
            bw = _ONES
            x0 = pos + d
            w = x0 >> 6  # -1 when x0 == -1: no word to read
            if d > 0:
                mask = _ONES << np.uint64(x0 & 63)
            else:
                mask = _ONES >> np.uint64(63 - (x0 & 63))
            # A side cell is compared with its neighbour behind (no corner cutting: free
            # where the one behind is blocked) or ahead (corner cutting: blocked where the
            # one ahead, the diagonal ahead, is free); ``lower`` when that neighbour is
            # at the lower position x - 1. Off the line counts as blocked.
            lower = (d > 0) == (corner == CORNER_NEVER)
            ustride = np.uint64(stride)
            while w >= 0:  # a forward scan stops at the latest on the padding at ``limit``
                i = np.uint64(i0 + w * stride)  # >= 0: unsigned, no negative-index fix-up
                bw = lines[i]
                lw = lines[i - _U1]
                hw = lines[i + _U1]
                # The carried bit is read only where the mask keeps the bit it lands on
                # (bit 0 from below, bit 63 from above): a scan's first word rarely does.
                if lower:
                    if w > 0 and mask & _U1:
                        ln = (lw << _U1) | (lines[i - ustride - _U1] >> _U63)
                        hn = (hw << _U1) | (lines[i - ustride + _U1] >> _U63)
                    else:
                        ln = (lw << _U1) | _U1
                        hn = (hw << _U1) | _U1
                else:
                    if w + 1 < words and mask & _TOP:
                        ln = (lw >> _U1) | (lines[i + ustride - _U1] << _U63)
                        hn = (hw >> _U1) | (lines[i + ustride + _U1] << _U63)
                    else:
                        ln = (lw >> _U1) | _TOP
                        hn = (hw >> _U1) | _TOP
                if corner == CORNER_NEVER:
                    m = (ln & ~lw) | (hn & ~hw)
                else:
                    m = (lw & ~ln) | (hw & ~hn)
                m |= bw
                if gpos >= 0 and gpos >> 6 == w:
                    m |= _U1 << np.uint64(gpos & 63)
                m &= mask
                if m != 0:
                    if d > 0:
                        x = w * 64 + np.int64(trailing_zeros(m))
                    else:
                        x = w * 64 + 63 - np.int64(leading_zeros(m))
                    break
                w += d
                mask = _ONES
            stop = _U1 if x < 0 else (bw >> np.uint64(x & 63)) & _U1
            k = (x - pos) * d
            jp = -1
            if stop != 0:
                scanned += k - 1  # the scan ended before an obstacle or the grid's edge
            else:
                scanned += k  # a forced neighbour or the goal at x
                jp = x * cols + c if axis == 0 else r * cols + x
            if not diagonal:
                return jp, scanned
            if jp >= 0:
                return cell, scanned  # the diagonal cell a straight scan found one from
            axis += 1
        # The next diagonal step: in the grid, free, and past its corner.
        if r + dr < 0 or r + dr >= rows or c + dc < 0 or c + dc >= cols:
            return -1, scanned
        i = ((r + dr) >> 6) * s0 + 1  # (the cells are in the grid: indexes unsigned)
        sh = np.uint64((r + dr) & 63)
        if (lines[np.uint64(i + c + dc)] >> sh) & _U1:
            return -1, scanned
        a = (lines[np.uint64(i + c)] >> sh) & _U1 != 0
        b = (lines[np.uint64((r >> 6) * s0 + c + dc + 1)] >> np.uint64(r & 63)) & _U1 != 0
        if (corner == CORNER_NEVER and (a or b)) or (corner == CORNER_IF_ONE_FREE and a and b):
            return -1, scanned


@njit(**INNER)
def _sign(v):
    if v > 0:
        return 1
    if v < 0:
        return -1
    return 0


def _pruned(corner, pdr, pdc, blocked):
    """The directions JPS keeps from a cell reached in direction (pdr, pdc) ((0, 0): the
    start), natural ones then forced ones, whose first move is legal. ``blocked(dr, dc)``
    tells whether the neighbour at that offset is an obstacle or off the grid."""
    if pdr == 0 and pdc == 0:
        cand = list(zip(DR8.tolist(), DC8.tolist()))
    elif pdr != 0 and pdc != 0:
        cand = [(pdr, 0), (0, pdc), (pdr, pdc)]
        if corner != CORNER_NEVER:  # 2011 rules: a blocked cell behind, orthogonal to the move
            if blocked(0, -pdc):
                cand.append((pdr, -pdc))
            if blocked(-pdr, 0):
                cand.append((-pdr, pdc))
    else:
        cand = [(pdr, pdc)]
        for s in (-1, 1):
            if pdr == 0:
                side, behind, o = (s, 0), (s, -pdc), (s, 0)
            else:
                side, behind, o = (0, s), (-pdr, s), (0, s)
            if corner == CORNER_NEVER:  # a free side cell whose predecessor is blocked
                if not blocked(*side) and blocked(*behind):
                    cand += [o, (pdr + o[0], pdc + o[1])]
            elif blocked(*side):  # 2011 rules: a blocked side cell
                cand.append((pdr + o[0], pdc + o[1]))

    # The 3 x 3 block as a flat map (centre free), for the A* loop's own corner rule,
    # kernels.corner_ok, run as Python (corner_ok_py).
    block = [False if dr == dc == 0 else blocked(dr, dc) for dr in (-1, 0, 1)
             for dc in (-1, 0, 1)]
    return [(dr, dc) for dr, dc in cand
            if not blocked(dr, dc) and corner_ok_py(block, 3, 1, 1, dr, dc, corner)]


@functools.cache
def successor_table() -> np.ndarray:
    """JPS's pruning as a table: ``[corner, p, mask, :8]`` the pruned directions (indices
    into ``kernels.DR8`` / ``DC8``) and ``[corner, p, mask, 8]`` their number, for the
    corner rule code, the arrival direction ``p`` (its DR8 index; 8 for the start) and
    the obstacle mask of the 8 neighbours (bit k: neighbour k blocked or off the grid).

    Pruning reads only the 3 x 3 neighbourhood, so the table is exact. It is built in
    Python once per process (6,912 cases, :func:`_pruned`): as a table, the pruning adds
    nothing to a cold start's compile time, as a jitted function it would."""
    index = {(int(dr), int(dc)): k for k, (dr, dc) in enumerate(zip(DR8, DC8))}
    table = np.zeros((3, 9, 256, 9), dtype=np.int8)
    for corner in range(3):
        for p in range(9):
            pdr, pdc = (0, 0) if p == 8 else (int(DR8[p]), int(DC8[p]))
            for mask in range(256):
                dirs = _pruned(corner, pdr, pdc,
                               lambda dr, dc, mask=mask: bool(mask >> index[dr, dc] & 1))
                table[corner, p, mask, :len(dirs)] = [index[d] for d in dirs]
                table[corner, p, mask, 8] = len(dirs)
    table.setflags(write=False)
    return table


@njit(**JIT)  # JIT, not INNER: its np.empty calls share the kernel's compiles
def _grow_pool(pool):
    """The ring's :class:`Pool` (one length), doubled: its first four arrays have the
    heap's dtypes and grow as the heap does (:func:`astar_study.kernels.grown_heap`).
    A function of its own, called outside the hot loop, so that the copy does not sit
    in the kernel's code."""
    nf, nt, ns, nc = grown_heap(pool.rf, pool.rt, pool.rs, pool.rc)  # the heap's growth
    nn = np.empty(nf.shape[0], dtype=np.int32)
    for i in range(pool.rn.shape[0]):  # a loop, not slices (see kernels._grow_rows)
        nn[i] = pool.rn[i]
    return Pool(nf, nt, ns, nc, nn)


@njit(**INNER)
def _ring_to_heap(heap, pool, bhead, rmask, bucket, free):
    """Move the ring's next non-empty bucket after ``bucket`` into the empty
    :class:`Heap` (room is the caller's job); its slots in ``pool`` go on the free list.
    Every queued f lies within the ring's span above the expanded f (jps_kernel), so that
    bucket holds the smallest f.

    Returns (heap size, the bucket's unwrapped index, free list head). A call, not part
    of the loop: it runs once per bucket, and a call compiles faster than the same code
    inlined into the kernel."""
    hf, ht, hs, hc = heap
    rf, rt, rs, rc, rn = pool
    bucket += 1
    while bhead[bucket & rmask] < 0:
        bucket += 1
    e = bhead[bucket & rmask]
    bhead[bucket & rmask] = -1
    size = 0
    while e >= 0:
        _heap_push(hf, ht, hs, hc, size, rf[e], rt[e], rs[e], rc[e])
        size += 1
        nx = rn[e]
        rn[e] = free
        free = e
        e = nx
    return size, bucket, free


@njit(inline="always")
def _obstacles(blocked, rows, cols, xr, xc):
    """The obstacle mask of the 8 neighbours of (xr, xc), the successor table's index:
    bit k set when neighbour k (DR8[k], DC8[k]) is blocked or off the grid."""
    mask = 0
    for k in range(8):
        nr = xr + DR8[k]
        nc = xc + DC8[k]
        if (nr < 0 or nr >= rows or nc < 0 or nc >= cols
                or blocked[np.uint64(nr * cols + nc)]):
            mask |= 1 << k
    return mask


@njit(inline="always")
def _full_path(parent, start, goal, cols):
    """The cells from ``start`` to ``goal`` (flat ids), the straight and diagonal runs
    between consecutive jump points (``parent``) filled in."""
    count = 1
    cur = goal
    while cur != start:
        p = parent[cur]
        count += max(abs(cur // cols - p // cols), abs(cur % cols - p % cols))
        cur = p
    path = np.empty(count, dtype=np.int64)
    i = count - 1
    cur = goal
    path[i] = cur
    while cur != start:
        p = parent[cur]
        dr = _sign(p // cols - cur // cols)
        dc = _sign(p % cols - cur % cols)
        r = cur // cols
        c = cur % cols
        while r * cols + c != p:
            r += dr
            c += dc
            i -= 1
            path[i] = r * cols + c
        cur = p
    return path


@njit(**JIT)
def jps_kernel(query, tables, rule, cells, heap, layers):
    """Jump Point Search on a flat grid, octile costs, goal tested on expansion.

    Parameters
    ----------
    query : Query
    tables : JumpTables
    rule : JpsRule
        ``rule.layered``: put the jump points at their parent's f on the stack instead of
        the heap (the same pop order; allowed where
        :func:`~astar_study.kernels.layered_ok` is true).
    cells : Cells
        A workspace's arrays and the query's stamp base.
    heap : Heap
        The workspace's heap arrays (any capacity of at least 1).
    layers : Layers
        The workspace's layer stack and ring (:func:`astar_study.drivers.ring_args`).

    Each may be the plain tuple of its fields, as :func:`astar_study.drivers.run_jps`
    passes them (:func:`~astar_study.kernels.theta.theta_kernel` says why).

    Returns
    -------
    found : bool
    path : ndarray of int64
        Flat cell ids of the full cell-by-cell path, start first; empty unless found.
    cost, length, expanded, generated, pushes, scanned, trace, hf, ht, hs, hc
        The octile cost and Euclidean length of the path, the counts (module docstring),
        the trace (events, 8) and the heap arrays, grown if needed; the values and order
        :func:`~astar_study.kernels.theta.theta_kernel` returns.

    Notes
    -----
    One function holds the whole loop (each jitted level costs compile time on a cold
    start); the heap, the ring's pool and the trace grow outside the hot loop, which
    reassigns no array. Costs are kept as counts, packed into the bits of ``g[cell]`` as
    in the A* loop (:func:`~astar_study.kernels.best_first`'s Notes), and g and f are
    :func:`~astar_study.kernels.octile_value` of counts.

    With ``layered`` a jump point at its parent's f skips the heap: it comes before every
    queued entry (the argument of :func:`~astar_study.kernels.layered_ok`), so the
    children at the expanded f go on ``stack`` (the smallest in tie order on top) and are
    popped before the heap. Such an entry is never stale: under a consistent h no later
    expansion improves a cell at the smallest f.

    Also with ``layered``, the heap holds only the entries of one bucket of f (width
    1 / RING_SCALE); the larger f wait in a ring of buckets, and when the heap and the
    stack are empty the next non-empty bucket moves into the heap. A jump from x to y
    raises f by d(x, y) + h(y) - h(x) <= 2 d(x, y) < 3 max(rows, cols) (h consistent), and
    no queued f lies below the expanded one, so all queued f lie within 3 max(rows, cols)
    of the bucket being expanded: a ring of RING_SCALE * 3 * max(rows, cols) + 2 buckets
    never wraps onto itself. The heap orders the bucket as it would have ordered the whole
    open list (the keys are the same), so the pop order does not change, and the heap
    stays a few entries deep instead of hundreds. The ring is the workspace's and is left
    empty, so that no query pays for setting its buckets.
    """
    q, tab, rule, c, lay = (Query(*query), JumpTables(*tables), JpsRule(*rule),
                            Cells(*cells), Layers(*layers))
    blocked, rows, cols, start, goal = q.blocked, q.rows, q.cols, q.start, q.goal
    g, fval, parent, mark, stack, bhead = c.g, c.fval, c.parent, c.mark, lay.stack, lay.bhead
    hf, ht, hs, hc = heap  # locals: grown (reassigned) outside the hot loop
    h_kind, corner, tie_break, trace_on, layered = (rule.heuristic, rule.corner,
                                                    rule.tie_break, rule.trace, rule.layered)
    succ, rmask = tab.succ, lay.rmask
    gr = goal // cols
    gc = goal % cols
    h0 = heuristic(h_kind, start // cols, start % cols, gr, gc)
    tr = np.empty((256 if trace_on else 1, TRACE_COLUMNS), dtype=np.float64)
    ntr = push_start(tr, cells, heap, start, h0, np.int64(-1), tie_break, trace_on)
    gbits = g.view(np.int64)  # packed counts; push_start's g = 0.0 is (0, 0) packed
    open_s = c.base + 1
    closed_s = c.base + 2
    lines = np.empty(_line_words(rows, cols), dtype=np.uint64)
    # the transposes' scratch; a typed 64, not a literal (see NO_TRACE)
    _pack_lines(tab.row_bits, rows, cols, lines, np.empty(np.int64(64), dtype=np.uint64))
    scan = Scan(rows, cols, goal, gr, gc, corner)
    size = 1  # the heap holds the start (push_start)
    seq = np.int64(1)  # typed, not a literal (see NO_TRACE)
    expanded = 0
    generated = 1
    pushes = 1
    scanned = 0
    sp = 0  # entries on the layer stack
    found = 0
    grp_c = np.empty(8, dtype=np.int64)  # this expansion's children at its f, in tie order
    grp_t = np.empty(8, dtype=np.float64)
    # f = g + h from counts where the A* loop would build it so (not Euclidean h)
    exact_f = counts_priority(COST_OCTILE, NO_TRACE, h_kind, 1.0, 1.0, 0.0)
    # The ring (layered only): buckets of f at RING_SCALE per unit, entries (a Pool: rf,
    # rt, rs, rc) linked through rn from bhead, a free list through rn from ``free``.
    # ``bucket`` is the bucket whose entries are in the heap (unwrapped index).
    cap = min(1024, hf.shape[0]) if layered else 1  # a test starts the heap tiny
    rf = np.empty(cap, dtype=np.float64)
    rt = np.empty(cap, dtype=np.float64)
    rs = np.empty(cap, dtype=np.int64)
    rc = np.empty(cap, dtype=np.int32)
    rn = np.empty(cap, dtype=np.int32)
    used = 0  # slots ever taken
    free = np.int64(-1)  # typed, not a literal (see NO_TRACE)
    queued = 0  # entries in the ring
    bucket = np.int64(h0 * RING_SCALE)
    more = True
    while more:  # the hot loop, then room for it outside (as in kernels.best_first)
        more = False
        while size > 0 or sp > 0 or queued > 0:
            # An expansion pushes at most 8 jump points and records at most 9 events; a
            # bucket moved to the heap has at most ``used`` entries.
            if (size + used + 8 > hf.shape[0] or used + 8 > rf.shape[0]
                    or (trace_on and ntr + 9 > tr.shape[0])):
                more = True
                break
            if sp > 0:
                sp -= 1
                x = np.int64(stack[sp])
                f = fval[x]
            else:
                if size == 0:
                    size, bucket, free = _ring_to_heap(Heap(hf, ht, hs, hc),
                                                       Pool(rf, rt, rs, rc, rn), bhead,
                                                       rmask, bucket, free)
                    queued -= size
                f, x = _heap_pop(hf, ht, hs, hc, size)
                size -= 1
            ux = np.uint64(x)  # indexes unsigned (see best_first's Notes)
            if mark[ux] == closed_s or f != fval[ux]:
                continue  # stale
            mark[ux] = closed_s
            expanded += 1
            xr = np.int64(ux // np.uint64(cols))
            xc = np.int64(ux % np.uint64(cols))
            sx, dx = unpack_counts(gbits[ux])
            gx = octile_value(sx, dx)
            hx = heuristic(h_kind, xr, xc, gr, gc)
            px = parent[ux]
            if trace_on:
                hpx = heuristic(h_kind, px // cols, px % cols, gr, gc) if px >= 0 else 0.0
                _record(tr, ntr, EV_POP_T, np.int64(x), np.int64(px), gx, hx, hpx, 0.0, f)
                ntr += 1
            if x == goal:
                found = 1
                break
            # The arrival direction's DR8 index (row-major 3 x 3 without its centre; 8
            # for the start) and the neighbours' obstacles index the successor table.
            p = 8
            if px >= 0:
                p = (_sign(xr - px // cols) + 1) * 3 + _sign(xc - px % cols) + 1
                p -= 1 if p > 4 else 0
            mask = _obstacles(blocked, rows, cols, xr, xc)
            ng = 0
            # succ indexed whole, not through a row view: a view takes a reference on
            # succ's memory and gives it back after the loop, an atomic incref and
            # decref per expansion.
            uc = np.uint64(corner)
            upp = np.uint64(p)
            um = np.uint64(mask)
            for k in range(succ[uc, upp, um, np.uint64(8)]):
                move = np.uint64(succ[uc, upp, um, np.uint64(k)])
                y, steps = _jump(lines, scan, xr, xc, DR8[move], DC8[move])
                scanned += steps
                if y < 0:
                    continue
                uy = np.uint64(y)  # >= 0 here
                my = mark[uy]
                if my == closed_s:
                    continue
                sy = 1 if my == open_s else 0
                yr = y // cols
                yc = y % cols
                # Along a straight or diagonal run the octile distance is the cost.
                js, jd = heuristic_counts(H_OCTILE, xr, xc, yr, yc)
                gy = octile_value(sx + js, dx + jd)
                if sy == 1:
                    sold, dold = unpack_counts(gbits[uy])
                    if gy >= octile_value(sold, dold):
                        continue
                if exact_f:  # h from its counts, as heuristic() builds it
                    hsy, hdy = heuristic_counts(h_kind, yr, yc, gr, gc)
                    hy = octile_value(hsy, hdy)
                    fy = octile_value(sx + js + hsy, dx + jd + hdy)
                else:
                    hy = heuristic(h_kind, yr, yc, gr, gc)
                    fy = gy + hy
                if sy == 0:
                    generated += 1
                    kind = EV_PUSH
                else:
                    kind = EV_UPDATE
                gbits[uy] = pack_counts(sx + js, dx + jd)
                parent[uy] = x
                fval[uy] = fy
                mark[uy] = open_s
                if trace_on:
                    _record(tr, ntr, kind, np.int64(y), np.int64(x), gy, hy, hx, 0.0, fy)
                    ntr += 1
                if layered and fy == f:
                    tie = tie_key(tie_break, gy, hy)
                    j = ng
                    while j > 0 and grp_t[j - 1] > tie:  # stable: push order among equals
                        grp_t[j] = grp_t[j - 1]
                        grp_c[j] = grp_c[j - 1]
                        j -= 1
                    grp_t[j] = tie
                    grp_c[j] = y
                    ng += 1
                elif layered and np.int64(fy * RING_SCALE) != bucket:
                    if free >= 0:
                        e = free
                        free = rn[e]
                    else:
                        e = used
                        used += 1
                    rf[e] = fy
                    rt[e] = tie_key(tie_break, gy, hy)
                    rs[e] = seq  # larger_g and smaller_h: the key is the sequence number
                    rc[e] = y
                    b = np.int64(fy * RING_SCALE) & rmask
                    rn[e] = bhead[b]
                    bhead[b] = e
                    queued += 1
                else:
                    push_entry(hf, ht, hs, hc, size, fy, gy, hy, seq, tie_break, y)
                    size += 1
                seq += 1
                pushes += 1
            for j in range(ng - 1, -1, -1):  # the first in tie order on top
                stack[sp] = grp_c[j]
                sp += 1
        if more:
            hf, ht, hs, hc, tr = make_room(hf, ht, hs, hc, tr, size + used, ntr,
                                           np.int64(8), trace_on)
            if used + 8 > rf.shape[0]:
                rf, rt, rs, rc, rn = _grow_pool(Pool(rf, rt, rs, rc, rn))

    # Leave the ring empty for the next query: every non-empty bucket's head is a slot
    # this query took, so clearing those is enough (and cheaper than all the buckets).
    for e in range(used):
        bhead[np.int64(rf[e] * RING_SCALE) & rmask] = -1
    path = np.empty(0, dtype=np.int64)
    cost = 0.0
    length = 0.0
    if found:
        path = _full_path(parent, start, goal, cols)
        cost, length = path_metrics(path, cols, COST_OCTILE)
    return (found == 1, path, cost, length, expanded, generated, pushes, scanned,
            tr[:ntr].copy(), hf, ht, hs, hc)
