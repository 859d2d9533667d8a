"""Slow, obviously-correct references for the kernel tests.

Nothing here imports the package's kernels: the move rules are written out again from
docs/thesis_reading.md ("Conventions") and the Conventions docstring, once as a
plain-Python heapq Dijkstra over a dict of neighbours and once as a vectorised edge list
for ``scipy.sparse.csgraph.dijkstra``, and the two are checked against each other in
``test_differential.py``.

Conventions are passed as plain strings (or any object with the ``Conventions`` field
names, read by attribute): connectivity 4 or 8; step cost "unit" (every move 1) or
"octile" (diagonal sqrt 2); corner rule "allowed" (a diagonal into any free cell),
"if_one_free" (not both orthogonal cells passed are obstacles), "never" (both free).
"""

from __future__ import annotations

import heapq
import math
from collections import deque
from fractions import Fraction

import numpy as np
import scipy.sparse
from scipy.sparse.csgraph import dijkstra as csgraph_dijkstra

SQRT2 = math.sqrt(2.0)
INF = math.inf

OFFSETS4 = ((-1, 0), (0, -1), (0, 1), (1, 0))
OFFSETS8 = tuple((dr, dc) for dr in (-1, 0, 1) for dc in (-1, 0, 1) if (dr, dc) != (0, 0))
CORNER_RULES = ("allowed", "if_one_free", "never")


def offsets(connectivity):
    if connectivity == 4:
        return OFFSETS4
    if connectivity == 8:
        return OFFSETS8
    raise ValueError(f"connectivity {connectivity!r}")


def move_cost(dr, dc, step_cost):
    """Cost of one move of (dr, dc) under a step-cost name."""
    if step_cost == "unit":
        return 1.0
    if step_cost == "octile":
        return SQRT2 if (dr != 0 and dc != 0) else 1.0
    raise ValueError(f"step_cost {step_cost!r}")


def corner_passable(grid, r, c, dr, dc, corner):
    """Whether the diagonal-or-straight move (r, c) -> (r+dr, c+dc) passes its corner.

    The two orthogonal cells a diagonal passes are (r+dr, c) and (r, c+dc).
    """
    if dr == 0 or dc == 0:
        return True
    a = bool(grid[r + dr][c])
    b = bool(grid[r][c + dc])
    if corner == "allowed":
        return True
    if corner == "if_one_free":
        return not (a and b)
    if corner == "never":
        return not (a or b)
    raise ValueError(f"corner rule {corner!r}")


def legal_move(grid, r, c, dr, dc, corner):
    """Whether the move lands in the grid, on a free cell, without a forbidden cut."""
    rows, cols = len(grid), len(grid[0])
    nr, nc = r + dr, c + dc
    if not (0 <= nr < rows and 0 <= nc < cols):
        return False
    if grid[nr][nc]:
        return False
    return corner_passable(grid, r, c, dr, dc, corner)


def neighbours(grid, r, c, connectivity, step_cost, corner):
    """(nr, nc, cost) of every legal move out of (r, c)."""
    out = []
    for dr, dc in offsets(connectivity):
        if legal_move(grid, r, c, dr, dc, corner):
            out.append((r + dr, c + dc, move_cost(dr, dc, step_cost)))
    return out


def _rules(conventions=None, connectivity=8, step_cost="unit", corner="allowed"):
    if conventions is not None:
        return conventions.connectivity, conventions.step_cost, conventions.corner_cutting
    return connectivity, step_cost, corner


def distances(grid, start, conventions=None, *, connectivity=8, step_cost="unit", corner="allowed"):
    """Single-source shortest distances by a textbook heapq Dijkstra.

    Returns an ndarray of float, shape (rows, cols), ``inf`` where unreachable (and on
    obstacles).
    """
    connectivity, step_cost, corner = _rules(conventions, connectivity, step_cost, corner)
    g = np.asarray(grid, dtype=bool)
    rows, cols = g.shape
    cells = g.tolist()  # plain lists: fast indexing in pure Python
    dist = [[INF] * cols for _ in range(rows)]
    sr, sc = start
    dist[sr][sc] = 0.0
    heap = [(0.0, sr, sc)]
    done = set()
    while heap:
        d, r, c = heapq.heappop(heap)
        if (r, c) in done:
            continue
        done.add((r, c))
        for nr, nc, w in neighbours(cells, r, c, connectivity, step_cost, corner):
            nd = d + w
            if nd < dist[nr][nc]:
                dist[nr][nc] = nd
                heapq.heappush(heap, (nd, nr, nc))
    return np.array(dist, dtype=float)


def shortest_cost(grid, start, goal, conventions=None, **rules):
    """Optimal cost from start to goal (``inf`` if unreachable), heapq Dijkstra."""
    return float(distances(grid, start, conventions, **rules)[tuple(goal)])


def reachable_cells(grid, start, conventions=None, *, connectivity=8, corner="allowed"):
    """The set of cells reachable from start (plain BFS), start included."""
    if conventions is not None:
        connectivity, corner = conventions.connectivity, conventions.corner_cutting
    cells = np.asarray(grid, dtype=bool).tolist()
    seen = {tuple(start)}
    queue = deque([tuple(start)])
    while queue:
        r, c = queue.popleft()
        for nr, nc, _ in neighbours(cells, r, c, connectivity, "unit", corner):
            if (nr, nc) not in seen:
                seen.add((nr, nc))
                queue.append((nr, nc))
    return seen


def path_exists_4(grid, start, goal):
    """4-connected reachability (what 'solvable' means without corner cutting)."""
    return tuple(goal) in reachable_cells(grid, start, connectivity=4, corner="never")


# --- an independent second reference: an edge list for scipy's csgraph -----------------


def grid_graph(grid, conventions=None, *, connectivity=8, step_cost="unit", corner="allowed"):
    """The grid as a directed sparse graph (CSR, n = rows * cols nodes, id = r * cols + c).

    Built by slicing whole arrays per offset, so it shares no code with ``neighbours``.
    """
    connectivity, step_cost, corner = _rules(conventions, connectivity, step_cost, corner)
    blocked = np.asarray(grid, dtype=bool)
    rows, cols = blocked.shape
    free = ~blocked
    ids = np.arange(rows * cols).reshape(rows, cols)
    src, dst, wts = [], [], []
    for dr, dc in offsets(connectivity):
        r0, r1 = max(0, -dr), rows - max(0, dr)  # source rows whose target is in the grid
        c0, c1 = max(0, -dc), cols - max(0, dc)
        if r0 >= r1 or c0 >= c1:
            continue
        source = (slice(r0, r1), slice(c0, c1))
        target = (slice(r0 + dr, r1 + dr), slice(c0 + dc, c1 + dc))
        ok = free[source] & free[target]
        if dr != 0 and dc != 0:
            vertical = blocked[r0 + dr : r1 + dr, c0:c1]  # cell (r + dr, c)
            horizontal = blocked[r0:r1, c0 + dc : c1 + dc]  # cell (r, c + dc)
            if corner == "if_one_free":
                ok &= ~(vertical & horizontal)
            elif corner == "never":
                ok &= ~(vertical | horizontal)
            elif corner != "allowed":
                raise ValueError(f"corner rule {corner!r}")
            w = SQRT2 if step_cost == "octile" else 1.0
        else:
            w = 1.0
        src.append(ids[source][ok])
        dst.append(ids[target][ok])
        wts.append(np.full(int(ok.sum()), w))
    n = rows * cols
    if src:
        src_a, dst_a, w_a = np.concatenate(src), np.concatenate(dst), np.concatenate(wts)
    else:
        src_a = dst_a = np.empty(0, dtype=np.int64)
        w_a = np.empty(0)
    return scipy.sparse.csr_matrix((w_a, (src_a, dst_a)), shape=(n, n))


def scipy_distances(grid, start, conventions=None, **rules):
    """Distances from start to every cell, shape (rows, cols), ``inf`` if unreachable."""
    shape = np.asarray(grid).shape
    graph = grid_graph(grid, conventions, **rules)
    dist = csgraph_dijkstra(graph, directed=True, indices=start[0] * shape[1] + start[1])
    return dist.reshape(shape)


def scipy_cost(grid, start, goal, conventions=None, **rules):
    """Optimal cost by ``scipy.sparse.csgraph.dijkstra`` (``inf`` if unreachable)."""
    return float(scipy_distances(grid, start, conventions, **rules)[tuple(goal)])


def reachable_from_distances(dist):
    """The set of (row, col) cells with a finite distance."""
    return {(int(r), int(c)) for r, c in zip(*np.nonzero(np.isfinite(dist)))}


# --- the best-first family, transcribed from its documentation -------------------------
#
# A plain-Python transcription of the documented semantics of ``astar_study.search``
# (astar_study.algorithms' table, docs/thesis_reading.md "The three algorithms" and
# "Conventions"), used to
# check the kernel's *counts and traces* exactly, not only its costs:
#
#   f(Y) = g_coef * g(Y) + weight * (h(Y) + hp_coef * h(X)) + V      (X = Y's parent)
#   start: f = weight * h(start); neighbours in row-major order of the 3 x 3 block;
#   open list ordered by (f, tie key, push sequence): fifo (seq), lifo (-seq),
#   larger_g (-g, then seq), smaller_h (h, then seq); an improved open cell's entry is
#   replaced (here: a new entry, the old one skipped when popped, told by its sequence
#   number: a cell's f can come back to an old entry's value, so f does not tell);
#   V (modified A*) = penalty_scale * rows * cols * h(X) / h(start) (0 if h(start) = 0),
#   added to every child newly opened except the optimal child P.

ALGORITHM_TABLE = {
    # name: (g_coef, uses weight, hp_coef, penalty, heuristic forced to zero, unit priority)
    "astar": (1.0, False, 0.0, False, False, False),
    "dijkstra": (1.0, False, 0.0, False, True, False),
    "bfs": (1.0, False, 0.0, False, True, True),
    "greedy": (0.0, False, 0.0, False, False, False),
    "weighted_astar": (1.0, True, 0.0, False, False, False),
    "improved_astar": (1.0, True, 1.0, False, False, False),
    "modified_astar": (1.0, True, 1.0, True, False, False),
}


class Octile:
    """An exact cost ``a + b sqrt 2`` (a, b integers, or fractions once multiplied by a
    weight such as 1.5), ordered exactly, with no float.

    The kernels keep octile costs as move counts and compare their floats
    (``kernels.octile_value``); the references order the exact values, so every test that
    compares counts or traces with them also checks that the floats keep the exact order.
    """

    __slots__ = ("a", "b")

    def __init__(self, a, b):
        self.a, self.b = Fraction(a), Fraction(b)

    def __add__(self, other):
        return Octile(self.a + other.a, self.b + other.b)

    def __neg__(self):
        return Octile(-self.a, -self.b)

    def __rmul__(self, k):
        # Fraction(k) is exact for any float; the reference multiplies only by the
        # coefficients the kernels keep exact (scaled_coefficients).
        return Octile(Fraction(k) * self.a, Fraction(k) * self.b)

    def _sign(self, other):
        """Sign of self - other, exactly: of a + b sqrt 2 with rational a, b."""
        a, b = self.a - other.a, self.b - other.b
        if a >= 0 and b >= 0:
            return int(a > 0 or b > 0)
        if a <= 0 and b <= 0:
            return -1
        # Opposite signs: compare a**2 with 2 b**2 (never equal: sqrt 2 is irrational).
        bigger_a = a * a > 2 * b * b
        return (1 if bigger_a else -1) if a > 0 else (-1 if bigger_a else 1)

    def __lt__(self, other):
        return self._sign(other) < 0

    def __le__(self, other):
        return self._sign(other) <= 0

    def __gt__(self, other):
        return self._sign(other) > 0

    def __ge__(self, other):
        return self._sign(other) >= 0

    def __eq__(self, other):
        return isinstance(other, Octile) and (self.a, self.b) == (other.a, other.b)

    def __hash__(self):
        return hash((self.a, self.b))

    def __float__(self):
        # The kernels' one float of these counts (kernels.octile_value), scaled by 1 / q
        # for a weight with denominator q (a power of two, so the same float: the kernels
        # round q a + sqrt 2 q b, then divide exactly).
        return float(self.a) + SQRT2 * float(self.b)

    def __repr__(self):
        return f"Octile({self.a}, {self.b})"


def scaled_coefficients(g_coef, w, hp_coef):
    """Whether f = g_coef g + w (h + hp_coef h(parent)) is kept exact: hp_coef whole and
    some power of two q <= 1024 making q g_coef and q w whole (the kernels'
    ``count_scale``; their bounds, 0 <= x <= 1e6, too)."""
    def whole(x):
        return 0.0 <= x <= 1e6 and float(x).is_integer()

    return whole(hp_coef) and any(whole(q * g_coef) and whole(q * w)
                                  for q in (2 ** k for k in range(11)))


def heuristic_octile(name, r, c, gr, gc):
    """The heuristics that are sums of moves, as exact :class:`Octile` values."""
    dr, dc = abs(r - gr), abs(c - gc)
    if name == "manhattan":
        return Octile(dr + dc, 0)
    if name == "octile":
        lo = min(dr, dc)
        return Octile(max(dr, dc) - lo, lo)
    if name == "chebyshev":
        return Octile(max(dr, dc), 0)
    if name == "zero":
        return Octile(0, 0)
    raise ValueError(f"heuristic {name!r} is not a sum of moves")


def heuristic_value(name, r, c, gr, gc):
    dr, dc = abs(r - gr), abs(c - gc)
    if name == "manhattan":
        return float(dr + dc)
    if name == "euclidean":
        return math.sqrt(float(dr * dr + dc * dc))
    if name == "octile":
        lo = min(dr, dc)
        return float(max(dr, dc) - lo) + SQRT2 * lo
    if name == "chebyshev":
        return float(max(dr, dc))
    if name == "zero":
        return 0.0
    raise ValueError(f"heuristic {name!r}")


def best_first_reference(
    grid,
    start,
    goal,
    conventions,
    algorithm="astar",
    weight=1.0,
    *,
    optimal_child="min_h",
    compare="g",
    reopen=True,
    penalty_on_update=False,
    penalty_scale=1.0,
    parent_weight=1.0,
):
    """Run one search of the family; return a dict of status, path, counts and events.

    ``parent_weight`` multiplies the algorithm's coefficient of h(parent).

    ``status`` is "found", "not_found" or "cycle" (parent pointers loop, compare='f').
    ``events`` lists (event, (row, col), parent (row, col) or None, g, h, h_parent, V, f).
    """
    g_coef, weighted, hp_coef, penalty, zero_h, unit_priority = ALGORITHM_TABLE[algorithm]
    hp_coef = hp_coef * float(parent_weight)
    w = float(weight) if weighted else 1.0
    hname = "zero" if zero_h else conventions.heuristic
    tie_rule = "fifo" if algorithm == "bfs" else conventions.tie_break
    corner = conventions.corner_cutting
    cells = np.asarray(grid, dtype=bool).tolist()
    rows, cols = len(cells), len(cells[0])
    gr, gc = goal
    nbrs = offsets(conventions.connectivity)

    # Exact (Octile) values: g under octile steps; g, h and f (before V) wherever h is a
    # sum of moves and the coefficients are kept exact (scaled_coefficients: whole, or a
    # w with a power-of-two denominator), under any step cost; float() of them is what
    # the kernels report. V is a float: with it, f = float(f
    # before V) + V.
    exact = conventions.step_cost == "octile" and not unit_priority

    exact_f = scaled_coefficients(g_coef, w, hp_coef) and hname != "euclidean"

    def f_of(base, vy):
        if not exact_f:
            return base + vy
        return num(base) + vy if penalty else base

    def h(cell):
        if exact_f:
            return heuristic_octile(hname, cell[0], cell[1], gr, gc)
        return heuristic_value(hname, cell[0], cell[1], gr, gc)

    def step(dr, dc):
        if exact:
            return Octile(0, 1) if (dr != 0 and dc != 0) else Octile(1, 0)
        if exact_f:  # unit steps
            return Octile(1, 0)
        return 1.0 if unit_priority else move_cost(dr, dc, conventions.step_cost)

    def num(x):
        return float(x)

    zero_g = Octile(0, 0) if (exact or exact_f) else 0.0

    g, fval, parent, state, vcell = {}, {}, {}, {}, {}  # state: 1 open, 2 closed
    live = {}  # cell -> sequence number of its current open-list entry
    heap, events = [], []
    counter = {"seq": 0, "pushes": 0}

    def push(cell, f, gy, hy):
        if tie_rule == "larger_g":
            key = (f, -gy, counter["seq"])
        elif tie_rule == "smaller_h":
            key = (f, hy, counter["seq"])
        elif tie_rule == "lifo":
            key = (f, 0.0, -counter["seq"])
        else:
            key = (f, 0.0, counter["seq"])
        heapq.heappush(heap, key + (counter["seq"], cell))
        live[cell] = counter["seq"]
        counter["seq"] += 1
        counter["pushes"] += 1

    start, goal = tuple(start), tuple(goal)
    h_start = h(start)
    v_unit = penalty_scale * rows * cols / float(h_start) if float(h_start) > 0.0 else 0.0
    g[start], parent[start], state[start], vcell[start] = zero_g, None, 1, 0.0
    fval[start] = f_of(w * h_start, 0.0)
    push(start, fval[start], zero_g, h_start)
    events.append(("push", start, None, 0.0, num(h_start), 0.0, 0.0, num(fval[start])))
    expanded = reopened = 0
    generated = 1
    found = start == goal
    if found:
        events.append(("goal", start, None, 0.0, num(h_start), 0.0, 0.0, num(fval[start])))
    while heap and not found:
        f, _, _, seq, x = heapq.heappop(heap)
        if state[x] == 2 or seq != live[x]:
            continue
        state[x] = 2
        expanded += 1
        hx, gx = h(x), g[x]
        px = parent[x]
        events.append(("pop", x, px, num(gx), num(hx), 0.0 if px is None else num(h(px)),
                       vcell[x], num(f)))
        if conventions.goal_test == "expand" and x == goal:
            found = True
            events.append(("goal",) + events[-1][1:])
            break
        v, p_child = 0.0, None
        if penalty:
            v = v_unit * float(hx)
            best, usable = None, False
            for dr, dc in nbrs:
                y = (x[0] + dr, x[1] + dc)
                if not (0 <= y[0] < rows and 0 <= y[1] < cols):
                    continue
                ok = legal_move(cells, x[0], x[1], dr, dc, corner) and state.get(y) != 2
                if optimal_child != "min_h_any" and not ok:
                    continue
                if optimal_child == "min_f" and exact_f:
                    val = g_coef * (gx + step(dr, dc)) + w * (h(y) + hp_coef * hx)
                elif optimal_child == "min_f":
                    val = g_coef * num(gx + step(dr, dc)) + w * (h(y) + hp_coef * hx)
                else:
                    val = h(y)
                if best is None or val < best:
                    best, p_child, usable = val, y, ok
            if optimal_child == "min_h_any" and not usable:
                v = 0.0
        for dr, dc in nbrs:
            if not legal_move(cells, x[0], x[1], dr, dc, corner):
                continue
            y = (x[0] + dr, x[1] + dc)
            gy = gx + step(dr, dc)
            hy = h(y)
            if exact_f:
                base = g_coef * gy + w * (hy + hp_coef * hx)
            else:
                base = g_coef * num(gy) + w * (hy + hp_coef * hx)
            sy = state.get(y, 0)
            if sy == 0:
                vy = v if y != p_child else 0.0
                kind = "push"
                generated += 1
            else:
                vy = v if (penalty_on_update and y != p_child) else 0.0
                fy = f_of(base, vy)
                better = (fy < fval[y]) if compare == "f" else (gy < g[y])
                if not better:
                    continue
                if sy == 2:
                    if not reopen:
                        continue
                    reopened += 1
                    kind = "reopen"
                else:
                    kind = "update"
            fy = f_of(base, vy)
            g[y], parent[y], fval[y], state[y], vcell[y] = gy, x, fy, 1, vy
            events.append((kind, y, x, num(gy), num(hy), num(hx), vy, num(fy)))
            push(y, fy, gy, hy)
            if conventions.goal_test == "generate" and y == goal:
                found = True
                events.append(("goal", y, x, num(gy), num(hy), num(hx), vy, num(fy)))
                break
    status, path = ("found" if found else "not_found"), []
    if found:
        cur, seen = goal, set()
        while cur is not None and cur not in seen:
            seen.add(cur)
            path.append(cur)
            cur = parent[cur]
        if cur is not None:
            status, path = "cycle", []
        path.reverse()
    return dict(
        status=status,
        path=path,
        expanded=expanded,
        generated=generated,
        pushes=counter["pushes"],
        reopened=reopened,
        events=events,
    )
