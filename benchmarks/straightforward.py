"""How far our A* is from a straightforward Numba A*, and why (not part of the tests).

The speed target (``docs/performance.md``) is 10 M expansions/s for A* under MOVINGAI on
1024 x 1024 maps at 20 %, set against a straightforward Numba A* at about 6 M. This script
times, on the bench's own seeded instances (``instances.make_instances``):

1. ``plain``: a straightforward Numba A* (``astar_study.kernels.plain``): 8 neighbours, no
   corner cutting, octile costs summed move by move, a binary heap on f alone (ties in
   whatever order the heap leaves them), a closed flag, g reset to inf before each run.
   The bench times it too, beside ours.
2. ``plain + ties``: the same with the package's heap and the MOVINGAI tie rule (f, then
   larger g, then first in), which every count in this package depends on.
3. ``ours``: ``astar_study.time_query`` (the package's kernel, MOVINGAI conventions).

Each is timed by repeating the query inside one call (best of 3), as ``time_query`` does.
The bare searches are deliberately minimal (no parent pointers, no path, no counts but
expansions), and reuse their arrays from call to call, as ours do; their expansions
differ slightly from ours because of their ties and sums.

Run: ``python benchmarks/straightforward.py`` (about 1 minute) or ``--size 256``.
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np

import astar_study as ast
from astar_study.kernels.plain import plain_astar, workspace
from instances import make_instances


def _timed(fn, reps):
    best = math.inf
    out = None
    for _ in range(3):
        t0 = time.perf_counter()
        out = fn(reps)
        best = min(best, (time.perf_counter() - t0) / reps)
    return best, out


def _repeated(flat, rows, cols, s, t, ties, ws):
    """``run(reps)``: the plain A* of one query, repeated ``reps`` times in one call."""
    return lambda reps: plain_astar(flat, rows, cols, s, t, reps, ties, ws)


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--size", type=int, default=1024)
    ap.add_argument("--density", type=float, default=0.2)
    ap.add_argument("--queries", type=int, default=3)
    args = ap.parse_args(argv)
    print(f"## Straightforward Numba A* vs ours: MOVINGAI, {args.size} x {args.size}, "
          f"{args.density:.0%}, bench seeds\n")
    print("| seed | engine | expansions | ms/query | M expansions/s |")
    print("|---|---|---|---|---|")
    for inst in make_instances(args.size, args.density, args.queries, "movingai"):
        flat = np.ascontiguousarray(inst.grid, dtype=np.bool_).reshape(-1)
        rows, cols = inst.grid.shape
        s = inst.start[0] * cols + inst.start[1]
        t = inst.goal[0] * cols + inst.goal[1]
        ours = ast.search(inst.grid, inst.start, inst.goal, "astar", "movingai")
        reps = max(1, int(1e6 // max(ours.expanded, 1)))
        rows_out = []
        for name, ties in (("plain", False), ("plain + ties", True)):
            ws = workspace(rows * cols, ties)
            plain_astar(flat, rows, cols, s, t, 1, ties, ws)  # compile, touch ws
            sec, (exp, _) = _timed(_repeated(flat, rows, cols, s, t, ties, ws), reps)
            rows_out.append((name, exp, sec))
        sec = ast.time_query(inst.grid, inst.start, inst.goal, "astar", "movingai")
        rows_out.append(("ours (time_query)", ours.expanded, sec))
        for name, exp, sec in rows_out:
            print(f"| {inst.seed} | {name} | {exp} | {1e3 * sec:.1f} | {exp / sec / 1e6:.2f} |")


if __name__ == "__main__":
    main()
