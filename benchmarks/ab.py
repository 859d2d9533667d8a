"""A/B of two checkouts of astar_study: the same queries through both, alternated.

    python benchmarks/ab.py OLD [NEW] [--rounds 7] [--processes | --both-orders]
        [--cases NAME ...]

``OLD`` and ``NEW`` are clones or worktrees of this repository (``NEW`` defaults to the
checkout this script belongs to); make an old one with ``git worktree add /tmp/old
<commit>``. Only the public API is used (``search``, ``read_map``, ``read_scen``,
``Conventions``), so any two versions of the package can be compared.

Cases: A* under MOVINGAI and under pyastar2d's rule (8 neighbours, unit steps, Chebyshev
heuristic, corners cut, goal on expansion, larger-g ties) on seeded 20 % random maps of
256 x 256 and 1024 x 1024; JPS on the longest scenarios of ``8room_000`` and
``Berlin_0_256``; Theta* on those of ``8room_000``; A* on costmaps (``costmap-*``: the
same maps with seeded cell costs, whole numbers 1 to 9 or, ``-frac``, fractions in
[1, 9)) under pyastar2d's rule and under octile steps with corners cut, the bench's
two costmap rules (for packages with ``search(..., costs=...)``). Each case times ``search()`` whole
(the Python driver included) over its queries.

Two modes:

- in one process (default): both packages are imported side by side (the package
  imports itself only relatively, so it loads under another name; they compile into a
  temporary Numba cache, so a first run takes a minute longer), and each round times
  both in the order A, B, B, A (B, A, A, B on odd rounds), each timing the fastest of
  ``--reps`` passes. The pairs are seconds apart, so a slow spell of a shared machine
  falls on both sides of most of them.
- ``--processes``: each side in processes of its own (``PYTHONPATH`` its checkout, a Numba
  cache of its own), one per round and side, the order alternating. Nothing is shared, at
  the price of a noisier pairing.
- ``--both-orders``: the in-process A/B twice, each in a fresh process, the second with
  the two checkouts swapped between the slots; per case, the geometric mean of new / old
  over the two orders. In one process the package loaded second can run up to 17 %
  slower or faster than the first whatever its code (two copies of one checkout differ
  so): a ratio from one order alone measures the slot as well as the code.

Counts, moves and costs must be equal on both sides; a difference stops the run (exit
status 1). Printed per case: the median new / old of the rounds and their range, the
ratio of the two sides' fastest rounds in wall time and in thread CPU time (time spent
descheduled on a busy machine does not count in the latter), and both fastest times.
"""

from __future__ import annotations

import argparse
import gc
import importlib.util
import json
import math
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

DATA = Path(__file__).resolve().parents[1] / "data" / "movingai"
HERE = Path(__file__).resolve().parents[1]

#: pyastar2d's rule, as Conventions fields.
PYASTAR2D_RULE = dict(connectivity=8, step_cost="unit", heuristic="chebyshev",
                      corner_cutting="allowed", goal_test="expand", tie_break="larger_g")
#: Octile steps, octile h, corners cut (MOVINGAI but the corners).
OCTILE_CUT_RULE = dict(connectivity=8, step_cost="octile", heuristic="octile",
                       corner_cutting="allowed", goal_test="expand", tie_break="larger_g")

#: name -> (algorithm, rule, workload): a workload is ("random", size, queries, seed) or
#: ("scen", map file, last scenarios).
CASES = {
    "astar-octile-cut-64": ("astar", "octile-cut", ("random", 64, 40, 12)),
    "astar-pyastar2d-64": ("astar", "pyastar2d", ("random", 64, 40, 13)),
    "astar-movingai-256": ("astar", "movingai", ("random", 256, 8, 1)),
    "astar-movingai-1024": ("astar", "movingai", ("random", 1024, 4, 2)),
    "astar-pyastar2d-256": ("astar", "pyastar2d", ("random", 256, 8, 3)),
    "astar-pyastar2d-1024": ("astar", "pyastar2d", ("random", 1024, 4, 4)),
    "jps-8room": ("jps", "movingai", ("scen", "8room_000.map", 10)),
    "jps-berlin": ("jps", "movingai", ("scen", "Berlin_0_256.map", 10)),
    "theta-8room": ("theta_star", "movingai", ("scen", "8room_000.map", 10)),
    "costmap-unit-256": ("astar", "pyastar2d", ("costmap", 256, 2, 5, "whole")),
    "costmap-unit-1024": ("astar", "pyastar2d", ("costmap", 1024, 1, 6, "whole")),
    "costmap-octile-256": ("astar", "octile-cut", ("costmap", 256, 2, 7, "whole")),
    "costmap-octile-1024": ("astar", "octile-cut", ("costmap", 1024, 1, 8, "whole")),
    "costmap-unit-256-frac": ("astar", "pyastar2d", ("costmap", 256, 2, 9, "frac")),
}
#: The cases that run by default (the costmap ones on request, with ``--cases``).
DEFAULT_CASES = [name for name in CASES if not name.startswith("costmap")]


def load_package(checkout: Path, name: str):
    """``checkout``'s ``astar_study`` package, imported under ``name``."""
    init = checkout / "astar_study" / "__init__.py"
    if not init.is_file():
        raise SystemExit(f"{checkout} holds no astar_study/ package")
    spec = importlib.util.spec_from_file_location(
        name, init, submodule_search_locations=[str(init.parent)])
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return module


def queries_of(ast, workload) -> list:
    """(grid, start, goal, costs or None) of a workload, drawn with numpy only (the same
    on both sides)."""
    if workload[0] == "scen":
        _, map_name, n = workload
        grid = ast.read_map(DATA / map_name)
        rows = ast.read_scen(DATA / f"{map_name}.scen").tail(n)
        return [(grid, (int(r.start_row), int(r.start_col)),
                 (int(r.goal_row), int(r.goal_col)), None) for r in rows.itertuples()]
    size, n, seed = workload[1:4]
    rng = np.random.default_rng(seed)
    grid = rng.random((size, size)) < 0.2
    costs = None
    if workload[0] == "costmap":
        costs = (rng.integers(1, 10, grid.shape).astype(np.float64) if workload[4] == "whole"
                 else 1.0 + 8.0 * rng.random(grid.shape))
    out = []
    while len(out) < n:
        s = (int(rng.integers(0, size // 8)), int(rng.integers(0, size // 8)))
        t = (size - 1 - int(rng.integers(0, size // 8)),
             size - 1 - int(rng.integers(0, size // 8)))
        grid[s] = grid[t] = False
        if ast.search(grid, s, t, "bfs", "movingai").found:
            out.append((grid, s, t, costs))
    return out


def costs_kw(costs) -> dict:
    """``costs=`` for a query with a costmap, nothing otherwise (any version's search)."""
    return {} if costs is None else {"costs": costs}


class Case:
    """One case bound to one package: its conventions and queries, ready to time."""

    def __init__(self, ast, name: str):
        self.algorithm, rule, workload = CASES[name]
        self.ast = ast
        self.conv = rule if rule == "movingai" else ast.Conventions(
            **(PYASTAR2D_RULE if rule == "pyastar2d" else OCTILE_CUT_RULE))
        self.queries = queries_of(ast, workload)

    def results(self) -> list:
        """(expanded, generated, moves, cost) of every query; compiles on first use."""
        out = []
        for g, s, t, c in self.queries:
            r = self.ast.search(g, s, t, self.algorithm, self.conv, **costs_kw(c))
            out.append((r.expanded, r.generated, r.moves, r.cost))
        return out

    def timed(self, reps: int) -> tuple[float, float]:
        """(wall, thread CPU) seconds of the fastest of ``reps`` passes over the queries."""
        best = (float("inf"), float("inf"))
        for _ in range(reps):
            w0, c0 = time.perf_counter(), time.thread_time()
            for g, s, t, c in self.queries:
                self.ast.search(g, s, t, self.algorithm, self.conv, **costs_kw(c))
            best = min(best, (time.perf_counter() - w0, time.thread_time() - c0))
        return best


def check_equal(name: str, a: list, b: list) -> None:
    for qa, qb in zip(a, b):
        if qa[:3] != qb[:3] or not np.isclose(qa[3], qb[3], rtol=1e-12):
            raise SystemExit(f"{name}: old and new disagree: {qa} vs {qb}")


def report(name: str, old: list, new: list) -> dict:
    """Print one line: per-round new/old (median, range), best/best wall and CPU, best
    times; return the three ratios (``median``, ``wall``, ``cpu``)."""
    ratios = [n[0] / o[0] for o, n in zip(old, new)]
    bo, bn = min(t[0] for t in old), min(t[0] for t in new)
    co, cn = min(t[1] for t in old), min(t[1] for t in new)
    print(f"{name:22s} {statistics.median(ratios):7.3f} {min(ratios):6.3f}-"
          f"{max(ratios):.3f} {bn / bo:9.3f} {cn / co:8.3f} {1e3 * bo:9.2f} {1e3 * bn:9.2f}",
          flush=True)
    return {"median": statistics.median(ratios), "wall": bn / bo, "cpu": cn / co}


HEADER = (f"{'case':22s} {'new/old':>7s} {'range':>12s} {'best wall':>9s} {'best cpu':>8s} "
          f"{'old ms':>9s} {'new ms':>9s}")


def in_process(old: Path, new: Path, names: list, rounds: int, reps: int) -> dict:
    # Numba's cache keys a function by its file, and pickles its module's name: entries
    # compiled here as ab_old / ab_new would be loaded (and fail) by astar_study from a
    # shared cache, so this process compiles into a cache of its own, removed after.
    cache = tempfile.mkdtemp(prefix="nc-ab-inprocess-")
    os.environ["NUMBA_CACHE_DIR"] = cache
    try:
        return _in_process(old, new, names, rounds, reps)
    finally:
        shutil.rmtree(cache, ignore_errors=True)


def _in_process(old: Path, new: Path, names: list, rounds: int, reps: int) -> dict:
    if "numba" in sys.modules:
        raise SystemExit("ab.py: numba was imported before the cache was set")
    sides = (load_package(old, "ab_old"), load_package(new, "ab_new"))
    print(f"old: {sides[0].__file__}\nnew: {sides[1].__file__}\n"
          f"{rounds} rounds in one process, fastest of {reps} passes\n{HEADER}")
    ratios = {}
    for name in names:
        a, b = Case(sides[0], name), Case(sides[1], name)
        check_equal(name, a.results(), b.results())
        times = {id(a): [], id(b): []}
        gc.disable()
        try:
            for r in range(rounds):
                pair = {id(a): [], id(b): []}
                for case in ((a, b, b, a) if r % 2 == 0 else (b, a, a, b)):
                    pair[id(case)].append(case.timed(reps))
                for key in pair:
                    times[key].append(min(pair[key]))
        finally:
            gc.enable()
        ratios[name] = report(name, times[id(a)], times[id(b)])
    return ratios


def both_orders(old: Path, new: Path, names: list, rounds: int, reps: int) -> None:
    """The in-process A/B in two fresh processes, the checkouts swapped between the slots
    in the second; per case the geometric mean of new / old over the two orders."""
    runs = []
    for first, second in ((old, new), (new, old)):
        with tempfile.NamedTemporaryFile(suffix=".json", delete=False) as f:
            out = Path(f.name)
        try:
            subprocess.run([sys.executable, __file__, str(first), str(second), "--rounds",
                            str(rounds), "--reps", str(reps), "--cases", *names,
                            "--json", str(out)], check=True)
            runs.append(json.loads(out.read_text()))
        finally:
            out.unlink(missing_ok=True)
    forward, swapped = runs  # in swapped, "new" is the old checkout
    print(f"\nnew / old, geometric mean of the two orders (new in the second slot, then in "
          f"the first)\n{'case':22s} {'median':>7s} {'best wall':>9s} {'best cpu':>8s}")
    for name in names:
        mean = {k: math.sqrt(forward[name][k] / swapped[name][k])
                for k in ("median", "wall", "cpu")}
        print(f"{name:22s} {mean['median']:7.3f} {mean['wall']:9.3f} {mean['cpu']:8.3f}")


def worker(names: list, reps: int) -> None:
    """Time ``names`` with the ``astar_study`` on the path; print one JSON line."""
    import astar_study as ast

    out = {}
    for name in names:
        case = Case(ast, name)
        out[name] = {"results": case.results(), "time": case.timed(reps)}
    print(json.dumps(out))


def processes(old: Path, new: Path, names: list, rounds: int, reps: int) -> None:
    sides = {"old": old, "new": new}
    runs = {"old": [], "new": []}
    print(f"old: {old}\nnew: {new}\n{rounds} rounds in alternating processes, fastest of "
          f"{reps} passes")
    for r in range(rounds):
        for side in (("old", "new") if r % 2 == 0 else ("new", "old")):
            cache = os.path.join(tempfile.gettempdir(), f"nc-ab-{side}")
            env = dict(os.environ, PYTHONPATH=str(sides[side]), NUMBA_CACHE_DIR=cache)
            proc = subprocess.run(
                [sys.executable, __file__, "--worker", "--reps", str(reps), "--cases",
                 *names], env=env, capture_output=True, text=True, cwd=tempfile.gettempdir())
            if proc.returncode != 0:
                raise SystemExit(f"{side} worker failed:\n{proc.stderr[-3000:]}")
            runs[side].append(json.loads(proc.stdout.strip().splitlines()[-1]))
        print(f"round {r + 1} done", flush=True)
    print(HEADER)
    for name in names:
        check_equal(name, runs["old"][0][name]["results"], runs["new"][0][name]["results"])
        report(name, [run[name]["time"] for run in runs["old"]],
               [run[name]["time"] for run in runs["new"]])


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("old", type=Path, nargs="?", help="the old checkout (holds astar_study/)")
    p.add_argument("new", type=Path, nargs="?", default=HERE,
                   help="the new checkout (default: this one)")
    p.add_argument("--rounds", type=int, default=7)
    p.add_argument("--reps", type=int, default=3, help="passes per timing (fastest kept)")
    p.add_argument("--cases", nargs="+", default=DEFAULT_CASES, choices=list(CASES),
                   help="default: all but the costmap-* ones")
    mode = p.add_mutually_exclusive_group()
    mode.add_argument("--processes", action="store_true",
                      help="each side in processes of its own instead of one process")
    mode.add_argument("--both-orders", action="store_true",
                      help="the in-process A/B in both slot orders, their geometric mean")
    p.add_argument("--json", type=Path, help=argparse.SUPPRESS)
    p.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    a = p.parse_args(argv)
    if a.worker:
        worker(a.cases, a.reps)
        return 0
    if a.old is None:
        p.error("give the old checkout")
    if a.both_orders:
        both_orders(a.old.resolve(), a.new.resolve(), a.cases, a.rounds, a.reps)
    elif a.processes:
        processes(a.old.resolve(), a.new.resolve(), a.cases, a.rounds, a.reps)
    else:
        ratios = in_process(a.old.resolve(), a.new.resolve(), a.cases, a.rounds, a.reps)
        if a.json:
            a.json.write_text(json.dumps(ratios))
    return 0


if __name__ == "__main__":
    sys.exit(main())
