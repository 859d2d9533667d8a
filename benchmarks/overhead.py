"""A small search's fixed cost, for two checkouts side by side in one process.

    python benchmarks/overhead.py OLD [NEW] [--size 8] [--rounds 7]

Both packages are loaded side by side as ``benchmarks/ab.py`` loads them (into a
temporary Numba cache). Each round times, in the order A, B, B, A (B, A, A, B on odd
rounds), ``search`` on an empty ``size x size`` map corner to corner under MOVINGAI,
whole, and the same query's kernel call alone (``best_first`` through Numba's
dispatcher, with arguments built beforehand, in a workspace of its own, on a fresh stamp
each call). A timing is the fastest of 100 batches of 1,000 calls in the process's CPU
time (time the CPU spends on other jobs does not count). Prints per side the medians over
the rounds: ``search``, the kernel call, and their difference, what ``search`` adds to
the kernel call (validation, the workspace, building the result).
"""

from __future__ import annotations

import argparse
import gc
import importlib
import os
import shutil
import statistics
import sys
import tempfile
import time
from pathlib import Path

from ab import HERE, load_package


def best_us(fn, batch: int = 1000, batches: int = 100) -> float:
    """Fastest CPU microseconds per call of ``fn`` over ``batches`` batches."""
    best = float("inf")
    for _ in range(batches):
        t0 = time.process_time()
        for _ in range(batch):
            fn()
        best = min(best, (time.process_time() - t0) / batch)
    return best * 1e6


def calls(ast, name: str, size: int) -> tuple:
    """(search call, kernel call) of one side: the same query both ways."""
    import numpy as np

    search_mod = importlib.import_module(f"{name}.search")
    K = importlib.import_module(f"{name}.kernels")
    W = importlib.import_module(f"{name}.workspace")
    grid = np.zeros((size, size), bool)
    goal = (size - 1, size - 1)
    conv = search_mod.as_conventions("movingai")
    args, live = search_mod.kernel_plan("astar", conv)
    ws = W.Workspace(grid.size, sum(grid.shape), live, False)
    query = (grid.reshape(-1), size, size, 0, grid.size - 1)
    if hasattr(search_mod, "queue_args"):  # trace None, the open list typed apart
        tail = (None, None) + tuple(search_mod.queue_args(args))
    else:
        tail = (False, None)

    def kernel():
        cells, base, open_list = ws.search_args(ws.take())
        return K.best_first(query, args, cells, base, open_list, *tail)

    def search():
        return ast.search(grid, (0, 0), goal, "astar", "movingai")

    res = search()
    out = kernel()
    assert res.found and out[0] == K.FOUND and out[4] == res.expanded
    return search, kernel


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("old", type=Path)
    p.add_argument("new", type=Path, nargs="?", default=HERE)
    p.add_argument("--size", type=int, default=8)
    p.add_argument("--rounds", type=int, default=7)
    a = p.parse_args(argv)
    if "numba" in sys.modules:
        raise SystemExit("overhead.py: numba was imported before the cache was set")
    cache = tempfile.mkdtemp(prefix="nc-overhead-")
    os.environ["NUMBA_CACHE_DIR"] = cache
    try:
        sides = {"old": calls(load_package(a.old.resolve(), "ov_old"), "ov_old", a.size),
                 "new": calls(load_package(a.new.resolve(), "ov_new"), "ov_new", a.size)}
        times = {(side, what): [] for side in sides for what in ("search", "kernel")}
        gc.disable()
        for r in range(a.rounds):
            for side in (("old", "new", "new", "old") if r % 2 == 0 else
                         ("new", "old", "old", "new")):
                search, kernel = sides[side]
                times[side, "search"].append(best_us(search))
                times[side, "kernel"].append(best_us(kernel))
        gc.enable()
    finally:
        shutil.rmtree(cache, ignore_errors=True)
    print(f"{a.size} x {a.size}, MOVINGAI A*, {a.rounds} rounds (2 timings per side each), "
          "CPU microseconds per call, medians (fastest of 100 x 1000 calls each)")
    print(f"{'side':5s} {'search':>8s} {'kernel call':>12s} {'search adds':>12s}")
    for side in sides:
        s = statistics.median(times[side, "search"])
        k = statistics.median(times[side, "kernel"])
        print(f"{side:5s} {s:8.2f} {k:12.2f} {s - k:12.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
