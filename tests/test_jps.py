"""Jump Point Search: optimal (cost equal to A*'s), valid full paths, few expansions.

References: Harabor and Grastien, AAAI 2011 (corner cutting) and ICAPS 2014 (none).
"""

from __future__ import annotations

import ast as pyast
import math
import zlib
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from numba import njit

import astar_study as ast
import cases
from astar_study import kernels as K
from astar_study.conventions import CornerRule
from astar_study.kernels import jps
from cases import load, spread
from invariants import check_result
from reference import scipy_cost

MOVINGAI = ast.MOVINGAI
CORNERS = ("never", "allowed", "if_one_free")
HEURISTICS = ("octile", "euclidean", "chebyshev", "zero")
TIES = ("fifo", "lifo", "larger_g", "smaller_h")
MAPS = ("8room_000", "Berlin_0_256", "maze512-1-0", "random512-20-0")  # besides arena
SPREAD = 200  # scenarios per map beyond arena, spread evenly over the buckets


def random_instance(rng, max_side=64, max_density=0.5):
    return cases.random_instance(rng, max_side, max_density)


def check_jps(grid, s, t, conv, astar=None):
    """JPS against A* under the same conventions, plus every path invariant."""
    res = ast.search(grid, s, t, "jps", conv)
    ref = ast.search(grid, s, t, "astar", conv) if astar is None else astar
    assert res.found == ref.found, (s, t, res.found, ref.found)
    optimum = ref.cost if ref.found else math.inf
    check_result(res, grid, s, t, conv, optimum=optimum)
    if res.found:
        assert math.isclose(res.cost, ref.cost, rel_tol=1e-9, abs_tol=1e-12), (
            f"JPS cost {res.cost} != A* cost {ref.cost} for {s} -> {t}"
        )
        assert res.scanned >= res.moves  # every path cell but the start was scanned
    assert res.reopened == 0 and res.scanned >= 0
    return res, ref


# --- random grids ------------------------------------------------------------------------


@pytest.mark.parametrize(
    "corner, count", [("never", 2500), ("allowed", 1000), ("if_one_free", 1000)]
)
def test_cost_equals_astar_on_random_grids(corner, count):
    rng = np.random.default_rng({"never": 11, "allowed": 12, "if_one_free": 13}[corner])
    found = 0
    for _ in range(count):
        grid, s, t = random_instance(rng)
        conv = MOVINGAI.replace(
            corner_cutting=corner,
            heuristic=HEURISTICS[rng.integers(4)],
            tie_break=TIES[rng.integers(4)],
        )
        res, _ = check_jps(grid, s, t, conv)
        found += res.found
    assert found > count // 3  # the loop exercises paths, not only unreachable goals


def test_cost_equals_independent_dijkstra():
    """A second, kernel-free reference (scipy csgraph) on a few hundred grids."""
    rng = np.random.default_rng(21)
    for i in range(300):
        grid, s, t = random_instance(rng, max_side=32)
        conv = MOVINGAI.replace(corner_cutting=CORNERS[i % 3])
        res = ast.search(grid, s, t, "jps", conv)
        want = scipy_cost(grid, s, t, conv)
        assert res.found == math.isfinite(want)
        if res.found:
            assert math.isclose(res.cost, want, rel_tol=1e-9), (res.cost, want)


@st.composite
def instances(draw):
    rows = draw(st.integers(1, 24))
    cols = draw(st.integers(1, 24))
    density = draw(st.floats(0.0, 0.5))
    cells = draw(
        st.lists(st.floats(0.0, 1.0), min_size=rows * cols, max_size=rows * cols)
    )
    grid = np.array(cells).reshape(rows, cols) < density
    free = np.argwhere(~grid)
    if len(free) == 0:
        grid[0, 0] = False
        free = np.argwhere(~grid)
    i = draw(st.integers(0, len(free) - 1))
    j = draw(st.integers(0, len(free) - 1))
    corner = draw(st.sampled_from(CORNERS))
    return grid, tuple(int(v) for v in free[i]), tuple(int(v) for v in free[j]), corner


@given(instances())
def test_hypothesis_cost_equals_astar(instance):
    grid, s, t, corner = instance
    conv = MOVINGAI.replace(corner_cutting=corner)
    res, _ = check_jps(grid, s, t, conv)
    if res.found:  # reversing start and goal gives the same cost
        back = ast.search(grid, t, s, "jps", conv)
        assert math.isclose(back.cost, res.cost, rel_tol=1e-9)


# --- hand-made cases ---------------------------------------------------------------------


def test_docstring_example_and_counts():
    grid = np.zeros((5, 5), bool)
    grid[1, 1:4] = True
    res = ast.search(grid, (0, 0), (4, 4), "jps", "movingai")
    assert (res.found, res.moves, round(res.cost, 3)) == (True, 6, 6.828)
    assert res.algorithm == "jps" and res.reopened == 0 and res.scanned > 0
    assert res.expanded <= res.generated <= res.pushes


@pytest.mark.parametrize("corner", CORNERS)
def test_start_equals_goal(corner):
    conv = MOVINGAI.replace(corner_cutting=corner)
    for grid in (np.zeros((1, 1), bool), np.zeros((7, 5), bool)):
        res = ast.search(grid, (0, 0), (0, 0), "jps", conv)
        assert res.found and res.path.tolist() == [[0, 0]]
        assert (res.cost, res.moves, res.expanded, res.generated, res.scanned) == (0, 0, 1, 1, 0)


def test_unreachable_goal():
    grid = np.zeros((6, 6), bool)
    grid[:, 3] = True
    res = ast.search(grid, (0, 0), (5, 5), "jps", "movingai")
    assert not res.found and res.path.shape == (0, 2)
    assert math.isnan(res.cost) and res.moves == -1 and res.expanded >= 1


def test_diagonal_squeeze_depends_on_corner_rule():
    # Two obstacles touching diagonally: the squeeze (0,0) -> (1,1) is legal only with
    # "allowed"; with "if_one_free" or "never" the goal is cut off.
    grid = np.array([[0, 1], [1, 0]], bool)
    allowed = ast.search(grid, (0, 0), (1, 1), "jps", MOVINGAI.replace(corner_cutting="allowed"))
    assert allowed.found and allowed.moves == 1
    for corner in ("if_one_free", "never"):
        res = ast.search(grid, (0, 0), (1, 1), "jps", MOVINGAI.replace(corner_cutting=corner))
        assert not res.found


def test_one_cell_corridor_and_open_grid():
    grid = np.ones((9, 40), bool)
    grid[4, :] = False  # a corridor: one straight jump
    res = ast.search(grid, (4, 0), (4, 39), "jps", "movingai")
    assert res.found and res.cost == 39 and res.expanded == 2 and res.scanned == 39
    open_grid = np.zeros((64, 64), bool)
    res = ast.search(open_grid, (0, 0), (63, 40), "jps", "movingai")
    astar = ast.search(open_grid, (0, 0), (63, 40), "astar", "movingai")
    assert math.isclose(res.cost, astar.cost) and res.expanded <= 3 < 40 <= astar.expanded


def test_trace_agrees_with_counts():
    rng = np.random.default_rng(5)
    for _ in range(50):
        grid, s, t = random_instance(rng, max_side=20, max_density=0.3)
        res = ast.search(grid, s, t, "jps", "movingai", trace=True)
        kinds = res.trace["event"].value_counts().to_dict()
        assert kinds.get("push", 0) == res.generated
        assert kinds.get("push", 0) + kinds.get("update", 0) == res.pushes
        assert kinds.get("pop", 0) == res.expanded
        assert set(kinds) <= {"push", "update", "pop"}
        pops = res.trace[res.trace["event"] == "pop"]
        # Octile h is consistent on the jump-point graph: f never drops between pops.
        assert np.all(np.diff(pops["f"].to_numpy()) >= -1e-9)
        if res.found:
            last = pops.iloc[-1]
            assert (last["row"], last["col"]) == t
            assert math.isclose(last["g"], res.cost, rel_tol=1e-9)
        plain = ast.search(grid, s, t, "jps", "movingai")
        assert plain.trace is None and (plain.expanded, plain.pushes) == (res.expanded, res.pushes)


def test_other_algorithms_report_no_scans():
    res = ast.search(np.zeros((3, 3), bool), (0, 0), (2, 2), "astar", "movingai")
    assert res.scanned == -1


def test_kernels_import_nothing_above_them():
    # The kernels with loops of their own are jitted code on arrays and codes: results,
    # workspaces, conventions and errors sit above kernels/ (astar_study.drivers).
    for name in ("jps", "theta"):
        path = Path(ast.__file__).parent / "kernels" / f"{name}.py"
        for node in pyast.walk(pyast.parse(path.read_text())):
            if isinstance(node, pyast.ImportFrom):
                assert node.level <= 1, (name, node.module)  # siblings in kernels/ only
                assert not (node.module or "").startswith("astar_study"), name
            elif isinstance(node, pyast.Import):
                assert not any(a.name.startswith("astar_study") for a in node.names), name


# --- bad conventions ---------------------------------------------------------------------


@pytest.mark.parametrize(
    "changes, words",
    [
        (dict(connectivity=4), ["connectivity 4", "connectivity=8"]),
        (dict(step_cost="unit"), ["step_cost 'unit'", "step_cost='octile'"]),
        (dict(heuristic="manhattan"), ["manhattan", "not admissible", "octile"]),
        (dict(goal_test="generate"), ["goal_test 'generate'", "goal_test='expand'"]),
    ],
)
def test_unsupported_conventions_raise(changes, words):
    grid = np.zeros((4, 4), bool)
    with pytest.raises(ast.AlgorithmError) as info:
        ast.search(grid, (0, 0), (3, 3), "jps", MOVINGAI.replace(**changes))
    message = str(info.value)
    for word in words:
        assert word in message, (word, message)


def test_thesis_conventions_raise_and_weight_is_rejected():
    grid = np.zeros((4, 4), bool)
    with pytest.raises(ast.AlgorithmError, match="jps"):
        ast.search(grid, (0, 0), (3, 3), "jps", "thesis")
    with pytest.raises(ast.AlgorithmError, match="weight"):
        ast.search(grid, (0, 0), (3, 3), "jps", "movingai", weight=2.0)
    with pytest.raises(ValueError):  # AlgorithmError is a ValueError
        ast.search(grid, (0, 0), (3, 3), "jps", MOVINGAI.replace(connectivity=4))


# --- Moving AI benchmark -----------------------------------------------------------------


def run_scenarios(grid, scen):
    rows = []
    for sc in scen.itertuples():
        astar = ast.search(grid, sc.start, sc.goal, "astar", MOVINGAI)
        res, _ = check_jps(grid, sc.start, sc.goal, MOVINGAI, astar=astar)
        assert res.found
        assert math.isclose(res.cost, sc.optimal_length, rel_tol=1e-5), (
            sc.Index, res.cost, sc.optimal_length
        )
        rows.append((res.expanded, astar.expanded))
    return np.array(rows)


def test_every_arena_scenario():
    grid, scen = load("arena")
    counts = run_scenarios(grid, scen)
    assert len(counts) == len(scen) == 160
    assert counts[:, 0].sum() < 0.25 * counts[:, 1].sum()  # measured 0.11


@pytest.mark.parametrize("name", MAPS)
def test_spread_scenarios(name):
    grid, scen = load(name)
    picked = spread(scen, SPREAD)
    assert len(picked) == SPREAD
    assert picked["bucket"].nunique() >= min(SPREAD, scen["bucket"].nunique()) * 0.9
    counts = run_scenarios(grid, picked)
    ratio = counts[:, 0].sum() / counts[:, 1].sum()
    # Far fewer expansions than A* on open maps (rooms, streets), fewer on mazes and
    # random obstacles. Measured shares: 0.10, 0.015, 0.28, 0.47.
    limit = {"8room_000": 0.2, "Berlin_0_256": 0.05, "maze512-1-0": 0.4,
             "random512-20-0": 0.6}[name]
    assert ratio < limit, f"{name}: JPS expanded {ratio:.3f} of A*'s"


# --- the jump itself, against its definition ---------------------------------------------


@njit
def _jumps(row_bits, rows, cols, corner, goal, starts, drs, dcs):
    """jps._jump from each start cell in its direction: (jump point or -1, scanned)."""
    lines = np.empty(jps._line_words(rows, cols), dtype=np.uint64)
    jps._pack_lines(row_bits, rows, cols, lines, np.empty(64, dtype=np.uint64))
    scan = jps.Scan(rows, cols, goal, goal // cols, goal % cols, corner)
    out = np.empty((starts.shape[0], 2), dtype=np.int64)
    for i in range(starts.shape[0]):
        r = starts[i] // cols
        c = starts[i] % cols
        out[i, 0], out[i, 1] = jps._jump(lines, scan, r, c, drs[i], dcs[i])
    return out


def ref_jump(grid, r, c, dr, dc, goal, corner):
    """The jump as the module docstring defines it, cell by cell in plain Python.

    Returns (jump point as a flat id or -1, cells scanned)."""
    rows, cols = grid.shape

    def inside(a, b):
        return 0 <= a < rows and 0 <= b < cols

    def free(a, b):
        return inside(a, b) and not grid[a, b]

    def straight(a, b, da, db):
        n = 0
        while True:
            a += da
            b += db
            if not free(a, b):
                return None, n
            n += 1
            if (a, b) == goal:
                return (a, b), n
            for sa, sb in ((db, da), (-db, -da)):  # the two side cells
                side = (a + sa, b + sb)
                if corner == "never":
                    # a free side cell whose predecessor along the scan is blocked
                    if free(*side) and not free(side[0] - da, side[1] - db):
                        return (a, b), n
                elif inside(*side) and grid[side] and inside(a + da, b + db):
                    # a blocked side cell with a free cell ahead of it
                    if not grid[side[0] + da, side[1] + db]:
                        return (a, b), n

    if dr == 0 or dc == 0:
        jp, n = straight(r, c, dr, dc)
        return (-1 if jp is None else jp[0] * cols + jp[1]), n
    n = 0
    while True:
        r += dr
        c += dc
        n += 1
        if (r, c) == goal:
            return r * cols + c, n
        if corner != "never":
            if inside(r + dr, c - dc) and grid[r, c - dc] and not grid[r + dr, c - dc]:
                return r * cols + c, n
            if inside(r - dr, c + dc) and grid[r - dr, c] and not grid[r - dr, c + dc]:
                return r * cols + c, n
        for da, db in ((dr, 0), (0, dc)):
            jp, k = straight(r, c, da, db)
            n += k
            if jp is not None:
                return r * cols + c, n
        if not step_ok(grid, r, c, dr, dc, corner):
            return -1, n


def step_ok(grid, r, c, dr, dc, corner):
    """Whether the step (r, c) -> (r + dr, c + dc) is legal (straight or diagonal)."""
    rows, cols = grid.shape
    if not (0 <= r + dr < rows and 0 <= c + dc < cols) or grid[r + dr, c + dc]:
        return False
    a, b = grid[r + dr, c], grid[r, c + dc]
    return {"never": not (a or b), "if_one_free": not (a and b), "allowed": True}[corner]


@pytest.mark.parametrize("corner", CORNERS)
@pytest.mark.parametrize("shape", [(1, 70), (70, 1), (5, 5), (63, 65), (64, 64), (65, 129),
                                   (130, 64)])
def test_bit_scans_equal_the_cell_by_cell_jump(shape, corner):
    # Every free cell and legal direction (a diagonal's first step must be legal: the
    # caller checks it) on grids whose lines end inside, at and just past a 64-bit word,
    # each with a goal somewhere (so scans cross it) and at several densities.
    rng = np.random.default_rng(zlib.crc32(repr((shape, corner)).encode()))
    code = int(CornerRule[corner.upper()])
    rows, cols = shape
    for density in (0.05, 0.25, 0.5):
        grid = rng.random(shape) < density
        free = np.flatnonzero(~grid)
        if free.size == 0:
            continue
        goal = int(rng.choice(free))
        cells = rng.choice(free, size=min(free.size, 300), replace=False)
        starts, drs, dcs, want = [], [], [], []
        for cell in cells:
            r, c = divmod(int(cell), cols)
            for dr in (-1, 0, 1):
                for dc in (-1, 0, 1):
                    if (dr, dc) == (0, 0):
                        continue
                    if dr and dc and not step_ok(grid, r, c, dr, dc, corner):
                        continue
                    starts.append(cell)
                    drs.append(dr)
                    dcs.append(dc)
                    want.append(ref_jump(grid, r, c, dr, dc, divmod(goal, cols), corner))
        got = _jumps(jps.row_words(grid), rows,
                     cols, code, goal, np.array(starts, np.int64), np.array(drs, np.int64),
                     np.array(dcs, np.int64))
        np.testing.assert_array_equal(got, np.array(want, np.int64).reshape(-1, 2))


@njit
def _lines(row_bits, rows, cols):
    lines = np.full(jps._line_words(rows, cols), 12345, dtype=np.uint64)  # no zeros assumed
    jps._pack_lines(row_bits, rows, cols, lines, np.empty(64, dtype=np.uint64))
    return lines


def ref_lines(grid):
    """The bit lines as _pack_lines' docstring lays them out, bit by bit in Python."""
    rows, cols = grid.shape
    w0, s0, w1, s1 = rows // 64 + 1, cols + 2, cols // 64 + 1, rows + 2
    words = [0] * (w0 * s0 + w1 * s1)

    def blocked(r, c):
        return not (0 <= r < rows and 0 <= c < cols) or bool(grid[r, c])

    for c in range(-1, cols + 1):  # axis 0: column c, bit r of word r >> 6
        for r in range(64 * w0):
            if blocked(r, c):
                words[(r >> 6) * s0 + c + 1] |= 1 << (r & 63)
    for r in range(-1, rows + 1):  # axis 1: row r, bit c of word c >> 6
        for c in range(64 * w1):
            if blocked(r, c):
                words[w0 * s0 + (c >> 6) * s1 + r + 1] |= 1 << (c & 63)
    return np.array(words, dtype=np.uint64)


@pytest.mark.parametrize("shape", [(1, 1), (1, 64), (64, 1), (63, 65), (64, 64), (65, 63),
                                   (128, 130), (3, 200), (200, 3)])
def test_bit_lines_follow_their_layout(shape):
    # rows from row_words, columns from 64 x 64 bit-block transposes: lines that end
    # inside, at and past a word, against the layout built bit by bit
    grid = np.random.default_rng(sum(shape)).random(shape) < 0.35
    np.testing.assert_array_equal(_lines(jps.row_words(grid), *shape), ref_lines(grid))


# --- the pruning table -------------------------------------------------------------------

DIRS = list(zip(K.DR8.tolist(), K.DC8.tolist()))


def test_successor_table_on_an_open_grid():
    table = jps.successor_table()
    assert table.shape == (3, 9, 256, 9) and not table.flags.writeable
    for corner in range(3):
        start = table[corner, 8, 0]
        assert start[8] == 8 and start[:8].tolist() == list(range(8))  # every direction
        for p, (dr, dc) in enumerate(DIRS):
            row = table[corner, p, 0]
            want = [(dr, dc)] if dr == 0 or dc == 0 else [(dr, 0), (0, dc), (dr, dc)]
            assert [DIRS[k] for k in row[:row[8]]] == want  # the natural neighbours


def test_successor_table_forced_neighbours_and_legality():
    table = jps.successor_table()
    index = {d: k for k, d in enumerate(DIRS)}
    east = index[(0, 1)]
    # Moving east with the cell above blocked behind us and free beside us: under the
    # Moving AI rule, up and up-right are forced; under the 2011 rules nothing is (the
    # side cell is free), while a blocked side cell forces the diagonal ahead of it.
    behind = 1 << index[(-1, -1)]
    row = table[2, east, behind]
    assert [DIRS[k] for k in row[:row[8]]] == [(0, 1), (-1, 0), (-1, 1)]
    assert table[0, east, behind, 8] == 1
    side = 1 << index[(-1, 0)]
    row = table[0, east, side]
    assert [DIRS[k] for k in row[:row[8]]] == [(0, 1), (-1, 1)]
    assert table[2, east, side, 8] == 1  # never: a blocked side cell forces nothing
    # Every listed move is legal for its mask (step_ok on the 3 x 3 block it describes).
    for code, corner in enumerate(("allowed", "if_one_free", "never")):
        for mask in range(256):
            block = np.zeros((3, 3), bool)
            for k, (dr, dc) in enumerate(DIRS):
                block[1 + dr, 1 + dc] = bool(mask >> k & 1)
            for p in range(9):
                row = table[code, p, mask]
                for k in row[:row[8]].tolist():
                    assert step_ok(block, 1, 1, *DIRS[k], corner), (corner, p, mask, k)
