"""In-process A/B of two checkouts' kernels: the same queries through both, alternating.

    python benchmarks/ab_versions.py OLD_CHECKOUT [--rounds 7] [--quick]

``OLD_CHECKOUT`` is another clone or worktree of this repository (e.g. one made with
``git worktree add /tmp/old <commit>``). Its ``astar_study`` folder is copied into a
temporary folder under the name ``astar_study_ab_old`` (the package imports itself
relatively) and imported beside the checkout this script belongs to, so both run in one
process, on one machine state, with their own Numba caches. Each case times
``search()`` whole over a fixed set of queries; a round times both sides back to back,
in the order A, B, B, A on even rounds and B, A, A, B on odd ones, each side the minimum
of ``--reps`` passes. Counts and costs are checked equal before any timing. Printed: per
case, the median over rounds of new / old time, its range, and both medians in ms.
"""

from __future__ import annotations

import argparse
import gc
import importlib
import shutil
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

import astar_study as new  # noqa: E402

#: pyastar2d's rule: 8 neighbours, unit steps, Chebyshev h, corners cut.
PYASTAR2D_RULE = dict(connectivity=8, step_cost="unit", heuristic="chebyshev",
                      corner_cutting="allowed", goal_test="expand", tie_break="larger_g")


def load_old(checkout: Path):
    """Import ``checkout``'s package as ``astar_study_ab_old``."""
    src = checkout / "astar_study"
    if not (src / "__init__.py").is_file():
        raise SystemExit(f"{checkout} holds no astar_study/ package")
    tmp = Path(tempfile.mkdtemp(prefix="ab_old_"))
    shutil.copytree(src, tmp / "astar_study_ab_old",
                    ignore=shutil.ignore_patterns("__pycache__"))
    sys.path.insert(0, str(tmp))
    return importlib.import_module("astar_study_ab_old")


def random_queries(size: int, density: float, n: int, seed: int) -> list:
    """``n`` solvable corner-to-corner-ish queries on one seeded random map."""
    rng = np.random.default_rng(seed)
    grid = rng.random((size, size)) < density
    out = []
    while len(out) < n:
        s = (int(rng.integers(0, size // 8)), int(rng.integers(0, size // 8)))
        t = (size - 1 - int(rng.integers(0, size // 8)),
             size - 1 - int(rng.integers(0, size // 8)))
        grid[s] = grid[t] = False
        if new.search(grid, s, t, "bfs", "movingai").found:
            out.append((grid, s, t))
    return out


def scenario_queries(map_name: str, n: int) -> list:
    """The last ``n`` scenarios (the longest buckets) of a Moving AI map in data/."""
    grid = new.read_map(REPO / "data" / "movingai" / map_name)
    scen = new.read_scen(REPO / "data" / "movingai" / f"{map_name}.scen")
    rows = scen.tail(n)
    return [(grid, (int(r.start_row), int(r.start_col)), (int(r.goal_row), int(r.goal_col)))
            for r in rows.itertuples()]


def cases(quick: bool) -> list:
    """(label, algorithm, conventions, queries) of every case."""
    k = 2 if quick else 1
    rule = new.Conventions(**PYASTAR2D_RULE)
    return [
        ("A* MOVINGAI 256^2", "astar", "movingai", random_queries(256, 0.2, 8 // k, 1)),
        ("A* MOVINGAI 1024^2", "astar", "movingai", random_queries(1024, 0.2, 4 // k, 2)),
        ("A* pyastar2d rule 256^2", "astar", rule, random_queries(256, 0.2, 8 // k, 3)),
        ("A* pyastar2d rule 1024^2", "astar", rule, random_queries(1024, 0.2, 4 // k, 4)),
        ("JPS 8room", "jps", "movingai", scenario_queries("8room_000.map", 10 // k)),
        ("JPS Berlin", "jps", "movingai", scenario_queries("Berlin_0_256.map", 10 // k)),
        ("Theta* 8room", "theta_star", "movingai", scenario_queries("8room_000.map", 10 // k)),
    ]


def conventions_of(module, conventions):
    """The same conventions as a value of ``module``'s own Conventions class."""
    if isinstance(conventions, str):
        return conventions
    return module.Conventions(**{f: getattr(conventions, f) for f in PYASTAR2D_RULE})


def run_all(module, algorithm, conventions, queries) -> list:
    conv = conventions_of(module, conventions)
    return [module.search(g, s, t, algorithm, conv) for g, s, t in queries]


def timed(module, algorithm, conventions, queries, reps: int) -> float:
    """The smallest time of ``reps`` passes over the queries."""
    conv = conventions_of(module, conventions)
    best = float("inf")
    for _ in range(reps):
        t0 = time.perf_counter()
        for g, s, t in queries:
            module.search(g, s, t, algorithm, conv)
        best = min(best, time.perf_counter() - t0)
    return best


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("old", type=Path, help="the other checkout (holds astar_study/)")
    p.add_argument("--rounds", type=int, default=7)
    p.add_argument("--reps", type=int, default=3)
    p.add_argument("--quick", action="store_true", help="half the queries, 3 rounds")
    args = p.parse_args(argv)
    old = load_old(args.old.resolve())
    rounds = 3 if args.quick else args.rounds
    print(f"old: {args.old} | new: {REPO} | {rounds} rounds, min of {args.reps} passes")
    print(f"{'case':26s} {'new/old':>8s} {'range':>13s} {'old ms':>9s} {'new ms':>9s}")
    for label, algorithm, conventions, queries in cases(args.quick):
        a = run_all(old, algorithm, conventions, queries)  # compiles, and checks equality
        b = run_all(new, algorithm, conventions, queries)
        for ra, rb in zip(a, b):
            if (ra.expanded, ra.generated, ra.moves) != (rb.expanded, rb.generated, rb.moves) \
                    or not np.isclose(ra.cost, rb.cost, rtol=1e-12):
                raise SystemExit(f"{label}: old and new disagree ({ra} vs {rb})")
        ratios, t_old, t_new = [], [], []
        gc.disable()
        try:
            for r in range(rounds):
                order = (old, new, new, old) if r % 2 == 0 else (new, old, old, new)
                times = {id(old): [], id(new): []}
                for m in order:
                    times[id(m)].append(timed(m, algorithm, conventions, queries, args.reps))
                to, tn = min(times[id(old)]), min(times[id(new)])
                ratios.append(tn / to)
                t_old.append(to)
                t_new.append(tn)
        finally:
            gc.enable()
        print(f"{label:26s} {statistics.median(ratios):8.3f} "
              f"{min(ratios):6.3f}-{max(ratios):.3f} {1e3 * statistics.median(t_old):9.2f} "
              f"{1e3 * statistics.median(t_new):9.2f}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
