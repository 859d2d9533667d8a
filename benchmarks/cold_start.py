"""Cold start of two checkouts, alternated: the first searches on an empty Numba cache.

Each run is a fresh ``python -c`` with ``PYTHONPATH`` set to one checkout and
``NUMBA_CACHE_DIR`` set to a new, empty temporary folder; it imports the package and runs
the first search of each kernel (the steps of ``benchmarks/bench.py``'s start-up
measurement: A*, BFS, modified A*, search_many, then JPS and Theta*), timing each step
from inside. Runs alternate old, new, new, old, ... so that a slow spell of a shared
machine falls on both sides.

Run::

    python benchmarks/cold_start.py /work/old /path/to/new --pairs 3

Prints each run's step times, then per side the median and range of the first A* search
(import included), of all steps, and of the run's CPU time (user + system: on a shared
machine less noisy than wall time, since time the CPU spends on other work is not
counted).
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time

STEPS = (
    ("astar", 'ast.search(g, (0, 0), (7, 7), "astar", "movingai")'),
    ("bfs", 'ast.search(g, (0, 0), (7, 7), "bfs", "movingai")'),
    ("modified_astar", 'ast.search(g, (0, 0), (7, 7), "modified_astar", "thesis")'),
    ("search_many", 'ast.search_many(g, [(0, 0)], [(7, 7)], "astar", "movingai")'),
    ("jps", 'ast.search(g, (0, 0), (7, 7), "jps", "movingai")'),
    ("theta_star", 'ast.search(g, (0, 0), (7, 7), "theta_star", "movingai")'),
)
CODE = "\n".join(
    ["import time", "t = [time.perf_counter()]", "import numpy as np",
     "import astar_study as ast", "t.append(time.perf_counter())",
     "g = np.zeros((8, 8), bool)"]
    + [f"{code}; t.append(time.perf_counter())" for _, code in STEPS]
    + ["import json; print(json.dumps([b - a for a, b in zip(t, t[1:])]))"]
)
NAMES = ["import"] + [name for name, _ in STEPS]


def cold_run(checkout: str) -> dict:
    """Step times (s) of one run of :data:`CODE` on an empty cache."""
    with tempfile.TemporaryDirectory(prefix="cold_start_cache_") as cache:
        env = dict(os.environ, PYTHONPATH=checkout, NUMBA_CACHE_DIR=cache)
        env.pop("NUMBA_DISABLE_JIT", None)
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        t0 = time.perf_counter()
        proc = subprocess.run([sys.executable, "-c", CODE], env=env, capture_output=True,
                              text=True, cwd=tempfile.gettempdir())
        wall = time.perf_counter() - t0
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if proc.returncode != 0:
        raise SystemExit(f"{checkout}: the run failed:\n{proc.stderr[-3000:]}")
    steps = dict(zip(NAMES, json.loads(proc.stdout.strip().splitlines()[-1])))
    steps["wall"] = wall
    steps["cpu"] = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return steps


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("old")
    p.add_argument("new")
    p.add_argument("--pairs", type=int, default=3)
    a = p.parse_args(argv)
    runs = {"old": [], "new": []}
    for i in range(2 * a.pairs):
        side = ("old", "new", "new", "old")[i % 4]
        steps = cold_run(a.old if side == "old" else a.new)
        runs[side].append(steps)
        print(f"{side}: " + "  ".join(f"{k} {v:.2f}" for k, v in steps.items()), flush=True)
    for label, keys in (("first A* search (import + astar)", ("import", "astar")),
                        ("every step", NAMES), ("CPU time of the run", ("cpu",))):
        print(label)
        for side, rs in runs.items():
            vals = [sum(r[k] for k in keys) for r in rs]
            print(f"  {side}: median {statistics.median(vals):.2f} s, "
                  f"range {min(vals):.2f}-{max(vals):.2f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
