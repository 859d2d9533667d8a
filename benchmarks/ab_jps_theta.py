"""A/B of two checkouts of astar_study on JPS and Theta*: speed, cold start, same counts.

Each side runs in processes of its own (``PYTHONPATH`` set to its checkout), the two
alternating, so that both see the same machine load:

- warm: JPS on the scenarios of the last buckets of ``8room_000`` and ``Berlin_0_256``,
  Theta* on those of ``8room_000``, MOVINGAI conventions, through ``astar_study.search``
  (the Python driver's cost included). Per scenario the fastest of ``--repeat`` runs,
  summed over the scenarios of a workload, in wall time and in the thread's CPU time
  (which a busy machine disturbs less: time spent descheduled does not count). Every
  process also reports each scenario's counts, path and cost, and the two sides must
  agree exactly.
- in-process: both checkouts in one process (OLD's package imported under another
  name through a symbolic link), the two sides' runs of each scenario interleaved, so
  that a change of machine load between processes does not fall on one side;
  ``--inprocess`` such processes, the same workloads and statistics.
- cold: the first JPS search of a process with an empty ``NUMBA_CACHE_DIR`` (every
  kernel compiled), and the import before it, in wall and process CPU time; a fresh
  cache per process.

    python benchmarks/ab_jps_theta.py OLD NEW [--rounds 5] [--inprocess 3] [--repeat 5]
        [--cold 3]

Prints, per workload, each side's fastest round, new / old of the fastest rounds, and
the median and range of the ratios of the paired rounds (new after old, old after new).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

DATA = Path(__file__).resolve().parents[1] / "data" / "movingai"
#: (name, algorithm, map, how many of the last buckets, repeats factor)
WORKLOADS = (
    ("jps 8room", "jps", "8room_000", 3, 1),
    ("jps Berlin", "jps", "Berlin_0_256", 3, 4),  # short queries: more repeats
    ("theta_star 8room", "theta_star", "8room_000", 3, 1),
)
#: The cold start's query (the docstring example of astar_study.kernels.jps).
COLD_QUERY = "import numpy as np; g = np.zeros((5, 5), bool); g[1, 1:4] = True"


def _queries(ast, map_name: str, buckets: int) -> tuple:
    """The grid and the (start, goal) pairs of the last ``buckets`` buckets of a map."""
    grid = ast.read_map(DATA / f"{map_name}.map")
    scen = ast.read_scen(DATA / f"{map_name}.map.scen", grid)
    last = sorted(scen["bucket"].unique())[-buckets:]
    return grid, [(sc.start, sc.goal) for sc in scen[scen["bucket"].isin(last)].itertuples()]


def _timed(search, args: tuple) -> tuple:
    """(wall, thread CPU) seconds of one call."""
    c0, t0 = time.thread_time(), time.perf_counter()
    search(*args)
    return time.perf_counter() - t0, time.thread_time() - c0


def _counts(res) -> list:
    return [bool(res.found), res.expanded, res.generated, res.pushes, res.reopened,
            res.scanned, res.moves, repr(res.cost), res.path.tolist()]


def child_warm(repeat: int) -> dict:
    """Time the workloads in this process (the checkout on sys.path)."""
    import astar_study as ast

    out = {}
    for name, algorithm, map_name, buckets, factor in WORKLOADS:
        grid, queries = _queries(ast, map_name, buckets)
        total = cpu = 0.0
        counts = []
        for s, t in queries:
            args = (grid, s, t, algorithm, "movingai")
            counts.append(_counts(ast.search(*args)))  # and warm
            best = [min(v) for v in zip(*(_timed(ast.search, args)
                                          for _ in range(repeat * factor)))]
            total += best[0]
            cpu += best[1]
        out[name] = {"seconds": total, "cpu": cpu, "scenarios": len(counts), "counts": counts}
    return out


def child_inprocess(old: str, repeat: int) -> dict:
    """Time the workloads of both sides in this process: OLD's package under the name
    ``astar_ab_old`` (a link in a temporary folder), the new one (on sys.path) as
    ``astar_study``; each scenario's runs alternate between the two."""
    import importlib

    link = tempfile.mkdtemp(prefix="ab-jps-theta-link-")
    os.symlink(Path(old) / "astar_study", Path(link) / "astar_ab_old")
    sys.path.insert(0, link)
    packages = {"old": importlib.import_module("astar_ab_old"),
                "new": importlib.import_module("astar_study")}
    out = {"old": {}, "new": {}}
    for name, algorithm, map_name, buckets, factor in WORKLOADS:
        grid, queries = _queries(packages["new"], map_name, buckets)
        sums = {side: [0.0, 0.0] for side in packages}
        for s, t in queries:
            args = (grid, s, t, algorithm, "movingai")
            counts = {side: _counts(p.search(*args)) for side, p in packages.items()}
            if counts["old"] != counts["new"]:
                raise SystemExit(f"{name} {s} -> {t}: the two sides' results differ")
            best = {side: [float("inf")] * 2 for side in packages}
            for i in range(repeat * factor):
                for side in (("old", "new") if i % 2 == 0 else ("new", "old")):
                    best[side] = [min(b, x) for b, x in
                                  zip(best[side], _timed(packages[side].search, args))]
            for side in packages:
                sums[side] = [a + b for a, b in zip(sums[side], best[side])]
        for side in packages:
            out[side][name] = {"seconds": sums[side][0], "cpu": sums[side][1]}
    return out


def child_cold() -> dict:
    """Import and the first JPS search, timed in wall and CPU time (run with an empty
    NUMBA_CACHE_DIR: the search compiles every kernel it calls)."""
    c0, t0 = time.process_time(), time.perf_counter()
    import astar_study as ast

    c1, t1 = time.process_time(), time.perf_counter()
    ns: dict = {}
    exec(COLD_QUERY, ns)
    ast.search(ns["g"], (0, 0), (4, 4), "jps", "movingai")
    c2, t2 = time.process_time(), time.perf_counter()
    return {"import": t1 - t0, "first_jps": t2 - t1, "import_cpu": c1 - c0,
            "first_jps_cpu": c2 - c1}


def run_child(checkout: str, mode: str, cache: str, repeat: int, old: str = "") -> dict:
    env = dict(os.environ, PYTHONPATH=checkout, NUMBA_CACHE_DIR=cache)
    proc = subprocess.run([sys.executable, __file__, "--child", mode, "--repeat",
                           str(repeat), "--old-checkout", old], env=env, cwd=checkout,
                          capture_output=True, text=True, check=True)
    return json.loads(proc.stdout.splitlines()[-1])


def summary(label: str, old: list, new: list, unit: float, fmt: str) -> str:
    """One line: fastest of each side, new / old of those, paired ratios' median and
    range (round i's new against round i's old)."""
    ratios = [n / o for o, n in zip(old, new)]
    return (f"{label:<18} old {min(old) * unit:{fmt}}  new {min(new) * unit:{fmt}}  "
            f"new/old {min(new) / min(old):.3f}  paired median "
            f"{statistics.median(ratios):.3f} range {min(ratios):.3f}-{max(ratios):.3f}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("old", nargs="?", help="checkout A (the baseline)")
    ap.add_argument("new", nargs="?", help="checkout B")
    ap.add_argument("--rounds", type=int, default=5, help="warm processes per side")
    ap.add_argument("--repeat", type=int, default=5, help="runs per scenario (fastest)")
    ap.add_argument("--inprocess", type=int, default=3, help="in-process A/B processes")
    ap.add_argument("--cold", type=int, default=3, help="cold-start processes per side")
    ap.add_argument("--child", choices=("warm", "inprocess", "cold"), help=argparse.SUPPRESS)
    ap.add_argument("--old-checkout", default="", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.child:
        result = {"warm": lambda: child_warm(args.repeat), "cold": child_cold,
                  "inprocess": lambda: child_inprocess(args.old_checkout, args.repeat)}
        print(json.dumps(result[args.child]()))
        return
    if not (args.old and args.new):
        ap.error("give the two checkouts: OLD NEW")
    sides = {"old": str(Path(args.old).resolve()), "new": str(Path(args.new).resolve())}
    with tempfile.TemporaryDirectory(prefix="ab-jps-theta-") as tmp:
        caches = {side: os.path.join(tmp, side) for side in sides}
        for side in sides:  # fill each side's cache, untimed; and check the counts
            first = run_child(sides[side], "warm", caches[side], 1)
            if side == "old":
                want = first
            for name in want:
                if first[name]["counts"] != want[name]["counts"]:
                    raise SystemExit(f"{name}: counts, paths or costs differ between sides")
        print("counts, paths and costs: identical on every scenario "
              + ", ".join(f"{n} ({want[n]['scenarios']})" for n in want))
        warm = {side: [] for side in sides}
        for i in range(args.rounds):
            order = ("old", "new") if i % 2 == 0 else ("new", "old")
            for side in order:
                warm[side].append(run_child(sides[side], "warm", caches[side],
                                            args.repeat))
        both = [run_child(sides["new"], "inprocess", os.path.join(tmp, "both"), args.repeat,
                          sides["old"]) for _ in range(args.inprocess)]
        inproc = {side: [r[side] for r in both] for side in sides}
        for label, runs in (("alternating processes", warm), ("in-process", inproc)):
            for key in ("seconds", "cpu") if runs["old"] else ():
                print(f"{label}, {'wall' if key == 'seconds' else 'thread CPU'} time:")
                for name, *_ in WORKLOADS:
                    print(summary(name, [r[name][key] for r in runs["old"]],
                                  [r[name][key] for r in runs["new"]], 1e3, "8.2f"), "ms")
        cold = {side: [] for side in sides}
        for i in range(args.cold):
            order = ("old", "new") if i % 2 == 0 else ("new", "old")
            for side in order:
                with tempfile.TemporaryDirectory(dir=tmp) as empty:
                    cold[side].append(run_child(sides[side], "cold", empty, 1))
        for key in ("import", "first_jps", "import_cpu", "first_jps_cpu") if args.cold else ():
            print(summary(f"cold {key}", [r[key] for r in cold["old"]],
                          [r[key] for r in cold["new"]], 1.0, "6.2f"), "s")
            print(" " * 19 + "old " + ", ".join(f"{r[key]:.2f}" for r in cold["old"])
                  + "  new " + ", ".join(f"{r[key]:.2f}" for r in cold["new"]))


if __name__ == "__main__":
    main()
