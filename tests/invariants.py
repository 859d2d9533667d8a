"""Reusable checkers of a SearchResult, written without the package's kernels.

Each ``check_*`` raises ``AssertionError`` with a message naming the broken property.
``check_result`` runs all of those that apply. Conventions are read by attribute
(``connectivity``, ``step_cost``, ``corner_cutting``), as strings.
"""

from __future__ import annotations

import math

import numpy as np

from reference import move_cost, offsets

REL = 1e-9  # float sums of sqrt(2) steps in a different order


def _cells(path):
    return [tuple(int(v) for v in p) for p in np.asarray(path)]


def check_not_found(res):
    """found=False: empty (0, 2) path, nan cost and length, moves -1."""
    assert res.found is False or res.found == False  # noqa: E712 (numpy bools too)
    path = np.asarray(res.path)
    assert path.shape == (0, 2), f"not found but path has shape {path.shape}"
    assert math.isnan(res.cost), f"not found but cost {res.cost}"
    assert math.isnan(res.length), f"not found but length {res.length}"
    assert res.moves == -1, f"not found but moves {res.moves}"


def check_endpoints(res, start, goal):
    path = np.asarray(res.path)
    assert path.ndim == 2 and path.shape[1] == 2 and len(path) >= 1, f"path shape {path.shape}"
    assert np.issubdtype(path.dtype, np.integer), f"path dtype {path.dtype}"
    assert tuple(path[0]) == tuple(start), f"path starts at {tuple(path[0])}, not {start}"
    assert tuple(path[-1]) == tuple(goal), f"path ends at {tuple(path[-1])}, not {goal}"
    assert res.moves == len(path) - 1, f"moves {res.moves} for {len(path)} cells"


def check_adjacent(path, connectivity):
    """Consecutive cells one legal move apart (no repeated cell either)."""
    allowed = set(offsets(connectivity))
    cells = _cells(path)
    for a, b in zip(cells, cells[1:]):
        step = (b[0] - a[0], b[1] - a[1])
        assert step in allowed, f"{a} -> {b} is not a {connectivity}-connected move"
    assert len(set(cells)) == len(cells), "path visits a cell twice"


def check_in_grid_and_free(path, grid):
    grid = np.asarray(grid, dtype=bool)
    rows, cols = grid.shape
    for r, c in _cells(path):
        assert 0 <= r < rows and 0 <= c < cols, f"path cell {(r, c)} outside {grid.shape}"
        assert not grid[r, c], f"path crosses the obstacle {(r, c)}"


def check_corners(path, grid, corner):
    """No diagonal step passes a corner the rule forbids."""
    grid = np.asarray(grid, dtype=bool)
    cells = _cells(path)
    for (r, c), (nr, nc) in zip(cells, cells[1:]):
        dr, dc = nr - r, nc - c
        if dr == 0 or dc == 0:
            continue
        a, b = grid[r + dr, c], grid[r, c + dc]
        if corner == "if_one_free":
            assert not (a and b), f"{(r, c)} -> {(nr, nc)} squeezes between two obstacles"
        elif corner == "never":
            assert not (a or b), f"{(r, c)} -> {(nr, nc)} cuts the corner of an obstacle"
        else:
            assert corner == "allowed", corner


def path_cost(path, step_cost):
    cells = _cells(path)
    return math.fsum(
        move_cost(b[0] - a[0], b[1] - a[1], step_cost) for a, b in zip(cells, cells[1:])
    )


def path_length(path):
    cells = _cells(path)
    return math.fsum(math.hypot(b[0] - a[0], b[1] - a[1]) for a, b in zip(cells, cells[1:]))


def check_cost(res, step_cost):
    """``cost`` and ``length`` equal the ones recomputed from the path."""
    want = path_cost(res.path, step_cost)
    assert math.isclose(res.cost, want, rel_tol=REL, abs_tol=1e-12), (
        f"cost {res.cost} but the path's steps sum to {want}"
    )
    length = path_length(res.path)
    assert math.isclose(res.length, length, rel_tol=REL, abs_tol=1e-12), (
        f"length {res.length} but the path's Euclidean length is {length}"
    )


def check_not_below(res, optimum):
    """No path is cheaper than the optimum (within float noise)."""
    assert res.cost >= optimum * (1 - REL) - 1e-12, f"cost {res.cost} below the optimum {optimum}"


def check_optimal(res, optimum):
    assert math.isclose(res.cost, optimum, rel_tol=REL, abs_tol=1e-12), (
        f"cost {res.cost}, optimum {optimum}"
    )


def check_counts(res):
    """expanded <= generated <= pushes, with re-expansions of reopened cells allowed for.

    ``expanded`` counts every closing, so each re-opened cell can be expanded once more:
    the exact bound is expanded <= generated + reopened (and expanded <= generated
    whenever nothing was reopened). Each reopen is a push beyond the first of its cell.
    """
    for name in ("expanded", "generated", "pushes", "reopened"):
        v = getattr(res, name)
        assert isinstance(v, int) and v >= 0, f"{name} = {v!r}"
    assert res.generated >= 1, "the start is always generated"
    assert res.generated <= res.pushes, f"generated {res.generated} > pushes {res.pushes}"
    assert res.expanded <= res.generated + res.reopened, (
        f"expanded {res.expanded} > generated {res.generated} + reopened {res.reopened}"
    )
    if res.reopened == 0:
        assert res.expanded <= res.generated, (
            f"expanded {res.expanded} > generated {res.generated} with no reopening"
        )
    assert res.reopened <= res.pushes - res.generated, (
        f"reopened {res.reopened} > pushes - generated = {res.pushes - res.generated}"
    )
    assert res.expanded <= res.pushes, f"expanded {res.expanded} > pushes {res.pushes}"


def check_exhausted(res, reachable_count):
    """A failed search closed every reachable cell exactly once per opening."""
    assert res.generated == reachable_count, (
        f"not found, but generated {res.generated} of {reachable_count} reachable cells"
    )
    assert res.expanded == res.generated + res.reopened, (
        f"not found, but expanded {res.expanded} != generated {res.generated} + reopened "
        f"{res.reopened} (the open list was drained, so every opening was closed)"
    )


def check_trace(res):
    """The event log agrees with the counters."""
    tr = res.trace
    assert tr is not None
    kinds = tr["event"].value_counts().to_dict()
    pushes = kinds.get("push", 0) + kinds.get("update", 0) + kinds.get("reopen", 0)
    assert pushes == res.pushes, f"trace has {pushes} insertions, result says {res.pushes}"
    assert kinds.get("push", 0) == res.generated, "one 'push' event per generated cell"
    assert kinds.get("pop", 0) == res.expanded, "one 'pop' event per expansion"
    assert kinds.get("reopen", 0) == res.reopened
    assert kinds.get("goal", 0) == (1 if res.found else 0), (
        f"{kinds.get('goal', 0)} 'goal' events for found={res.found}"
    )
    first_push = tr[tr["event"] == "push"]
    assert not first_push.duplicated(["row", "col"]).any(), "a cell was 'push'ed twice"
    f_want = tr["f"].to_numpy()
    assert np.all(np.isfinite(f_want)), "non-finite f in the trace"
    for _, goal in tr[tr["event"] == "goal"].iterrows():
        assert (goal["row"], goal["col"]) == tuple(res.path[-1]), "'goal' event elsewhere"


def digest(res):
    """Every field of a result as exact bytes / hex floats: equal digests = same bits."""
    import hashlib

    h = hashlib.sha256()
    h.update(repr((bool(res.found), res.moves, res.expanded, res.generated, res.pushes,
                   res.reopened, res.algorithm, res.conventions)).encode())
    h.update(float(res.cost).hex().encode() + float(res.length).hex().encode())
    path = np.ascontiguousarray(res.path)
    h.update(str(path.dtype).encode() + repr(path.shape).encode() + path.tobytes())
    if res.trace is not None:
        h.update(repr(list(res.trace.columns)).encode())
        h.update(repr(list(res.trace.dtypes.astype(str))).encode())
        for name in res.trace.columns:
            col = res.trace[name].to_numpy()
            h.update(col.tobytes() if col.dtype != object else repr(col.tolist()).encode())
    return h.hexdigest()


def check_result(res, grid, start, goal, conventions, *, optimum=None, reachable=None):
    """Every invariant that applies.

    Parameters
    ----------
    optimum : float, optional
        The optimal cost under ``conventions`` (``inf`` if unreachable).
    reachable : set, optional
        The cells reachable from start; ``found`` must agree with goal in it, and a failed
        search must have generated exactly these.
    """
    check_counts(res)
    if reachable is not None:
        assert res.found == (tuple(goal) in reachable), (
            f"found={res.found} but the goal is {'' if tuple(goal) in reachable else 'un'}reachable"
        )
    if optimum is not None:
        assert res.found == math.isfinite(optimum), f"found={res.found}, optimum {optimum}"
    if not res.found:
        check_not_found(res)
        if reachable is not None:
            check_exhausted(res, len(reachable))
    else:
        check_endpoints(res, start, goal)
        check_adjacent(res.path, conventions.connectivity)
        check_in_grid_and_free(res.path, grid)
        check_corners(res.path, grid, conventions.corner_cutting)
        check_cost(res, conventions.step_cost)
        if optimum is not None:
            check_not_below(res, optimum)
    if res.trace is not None:
        check_trace(res)
