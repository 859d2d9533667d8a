"""The first call of each kernel, cold (empty Numba cache) and warm, beside ``plain``'s.

    python benchmarks/first_call.py [CHECKOUT] [--rounds 3] [--kernels astar plain ...]
        [--old OLD_CHECKOUT --old-kernels astar] [--warmup]

Each run is a fresh ``python -c`` with ``PYTHONPATH`` set to the checkout (default: the
one this script belongs to) that imports the package, compiles a trivial function
(Numba's own start-up, which the first compile of a process pays whatever it compiles)
and makes one call of one kernel on an 8 x 8 map, timing each step from inside, in wall
and in the process's CPU time (on a shared machine less noisy than wall time: time the
CPU spends on other work does not count). A cold run gets a new, empty
``NUMBA_CACHE_DIR``; the warm run after it reuses that cache, so it loads what the cold
run compiled. The kernels alternate within each round (their order reversed on odd
rounds), so that a slow spell of a shared machine falls on several of them; ``--old``
adds runs of another checkout (rows ``old:KERNEL``) to the alternation.

``plain`` is the straightforward Numba A* (:mod:`astar_study.kernels.plain`), the
yardstick of the first-call target: the first A* ``search`` on an empty cache at most 4
times ``plain``'s first call in the same run. The ratio is printed on the calls alone
(``cold CPU/plain``) and with Numba's start-up added to both (``with start/plain``).
With ``--warmup`` every cold run first runs ``astar_study.warmup()`` (timed apart): the
call is then a load from the cache the warm-up filled.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parents[1]

CALLS = {
    "plain": ("from astar_study.kernels.plain import plain_astar, workspace\n"
              "plain_astar(g.reshape(-1), 8, 8, 0, 63, 1, False, workspace(64))"),
    "astar": 'ast.search(g, (0, 0), (7, 7), "astar", "movingai")',
    "astar_thesis": 'ast.search(g, (0, 0), (7, 7), "astar", "thesis")',
    "modified_astar": 'ast.search(g, (0, 0), (7, 7), "modified_astar", "thesis")',
    "jps": 'ast.search(g, (0, 0), (7, 7), "jps", "movingai")',
    "theta_star": 'ast.search(g, (0, 0), (7, 7), "theta_star", "movingai")',
    "search_many": 'ast.search_many(g, [(0, 0)], [(7, 7)], "astar", "movingai")',
    "costs": ('ast.search(g, (0, 0), (7, 7), "astar", "movingai", '
              'costs=np.arange(1.0, 65.0).reshape(8, 8))'),
}
DEFAULT = ("plain", "astar", "jps", "theta_star", "search_many")
#: The timed steps of a run.
STEPS = ("import", "numba", "warmup", "call")


def program(kernel: str, warmup: bool) -> str:
    """The code of one run: import, Numba's own start-up (a trivial function compiled),
    [warm-up], the call; each step's wall and CPU seconds as JSON."""
    lines = ["import time", "c = time.process_time", "w = time.perf_counter",
             "t = [(w(), c())]", "import numpy as np", "import astar_study as ast",
             "t.append((w(), c()))", "import numba", "numba.njit(lambda x: x + 1)(1)",
             "t.append((w(), c()))", "g = np.zeros((8, 8), bool)"]
    if warmup:
        lines += ["ast.warmup(progress=False)"]
    lines += ["t.append((w(), c()))", CALLS[kernel], "t.append((w(), c()))",
              "import json",
              "print(json.dumps([[b[0] - a[0], b[1] - a[1]] for a, b in zip(t, t[1:])]))"]
    return "\n".join(lines)


def run(checkout: str, kernel: str, cache: str, warmup: bool = False) -> dict:
    """(import, warm-up, call) seconds of one fresh process on ``cache``."""
    env = dict(os.environ, PYTHONPATH=checkout, NUMBA_CACHE_DIR=cache)
    env.pop("NUMBA_DISABLE_JIT", None)
    proc = subprocess.run([sys.executable, "-c", program(kernel, warmup)], env=env,
                          capture_output=True, text=True, cwd=tempfile.gettempdir())
    if proc.returncode != 0:
        raise SystemExit(f"{kernel}: the run failed:\n{proc.stderr[-3000:]}")
    steps = json.loads(proc.stdout.strip().splitlines()[-1])
    return {name: wall for name, (wall, _) in zip(STEPS, steps)} | {
        name + "_cpu": cpu for name, (_, cpu) in zip(STEPS, steps)}


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("checkout", nargs="?", default=str(HERE))
    p.add_argument("--rounds", type=int, default=3)
    p.add_argument("--kernels", nargs="+", choices=sorted(CALLS), default=list(DEFAULT))
    p.add_argument("--warmup", action="store_true",
                   help="run astar_study.warmup() before each cold call")
    p.add_argument("--old", metavar="CHECKOUT",
                   help="also run --old-kernels on this checkout, alternated with the first "
                   "(its rows are labelled old:KERNEL)")
    p.add_argument("--old-kernels", nargs="+", choices=sorted(CALLS), default=["astar"])
    a = p.parse_args(argv)
    runs = [(k, a.checkout, k) for k in a.kernels]
    if a.old:
        runs += [(f"old:{k}", a.old, k) for k in a.old_kernels]
    labels = [label for label, _, _ in runs]
    cold = {k: [] for k in labels}
    warm = {k: [] for k in labels}
    for i in range(a.rounds):
        for label, checkout, kernel in (runs if i % 2 == 0 else runs[::-1]):
            with tempfile.TemporaryDirectory(prefix="first_call_cache_") as cache:
                c = run(checkout, kernel, cache, a.warmup)
                w = run(checkout, kernel, cache)
            cold[label].append(c)
            warm[label].append(w)
            kernel = label
            extra = f" (after warmup {c['warmup']:.2f})" if a.warmup else ""
            print(f"round {i} {kernel:14s} import {c['import']:.2f}  numba start "
                  f"{c['numba']:.2f}  cold call {c['call']:.2f} s (CPU {c['call_cpu']:.2f})"
                  f"{extra}  warm call {w['call']:.3f} (CPU {w['call_cpu']:.3f})",
                  flush=True)

    def med(rs, key):
        return statistics.median(r[key] for r in rs)

    print(f"\nmedians of {a.rounds} rounds, seconds, a fresh process each (machine shared: "
          "the CPU columns count only this process's own time)")
    cols = ("numba start", "cold call", "cold CPU", "warm call", "warm CPU", "cold CPU/plain",
            "with start/plain")
    print(f"{'kernel':14s} " + " ".join(f"{c:>16s}" for c in cols))
    base = base_all = None
    if "plain" in cold:
        base = med(cold["plain"], "call_cpu")
        base_all = base + med(cold["plain"], "numba_cpu")
    for kernel in labels:
        cc = med(cold[kernel], "call_cpu")
        ca = cc + med(cold[kernel], "numba_cpu")
        vals = [med(cold[kernel], "numba_cpu"), med(cold[kernel], "call"), cc,
                med(warm[kernel], "call"), med(warm[kernel], "call_cpu"),
                cc / base if base else float("nan"),
                ca / base_all if base_all else float("nan")]
        print(f"{kernel:14s} " + " ".join(f"{v:16.3f}" for v in vals))
    return 0


if __name__ == "__main__":
    sys.exit(main())
