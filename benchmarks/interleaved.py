"""Our ``search`` against the compiled peers on small maps, timed interleaved.

    python benchmarks/interleaved.py [--size 64] [--densities 0.1 0.2 0.3] [--blocks 9]

``make bench`` times each engine for 0.1 s in turn; on a 64 x 64 map a query takes
15-40 us, so a change in the machine's speed between two engines' turns moves their
ratio. Here each instance's engines take turns block by block (a block: as many calls
as make about 0.3 ms), ``--blocks`` turns each, and an engine's time on the instance is
its median block. Prints per density and peer the median over the instances of the
peer's time over ours (> 1: ours is faster), with its range, and the median times.
The instances and the peers' calls are the bench's (``instances.make_instances``,
``peers``): cstar-pathfinding under octile steps with corners cut, pyastar2d under its
own rule; a peer that is not installed is left out. Every path's cost is checked equal
to ours before timing.
"""

from __future__ import annotations

import argparse
import gc
import math
import statistics
import time
from functools import partial

import astar_study as ast
from instances import RULES, make_instances
from peers import (
    _cstar_build,
    _cstar_query,
    _pyastar2d_build,
    _pyastar2d_query,
    available,
)
from table import _checked_cost


def _block(fn, n: int) -> float:
    t0 = time.perf_counter()
    for _ in range(n):
        fn()
    return (time.perf_counter() - t0) / n


def duel(rule: str, build, query, size: int, density: float, blocks: int) -> tuple:
    """(median peer / ours over the instances, its min, its max, our median seconds, the
    peer's) for one peer under ``rule`` on the bench's instances of one cell."""
    conv = RULES[rule]
    ratios, ours_s, peer_s = [], [], []
    for inst in make_instances(size, density, 10, conv):
        state = build(inst, conv)
        ours = partial(ast.search, inst.grid, inst.start, inst.goal, "astar", conv)
        peer = partial(query, state, inst, conv)
        mine, theirs = ours().cost, _checked_cost(peer(), inst, conv)  # (path checked)
        if not math.isclose(mine, theirs, rel_tol=1e-9):
            raise SystemExit(f"{rule} seed {inst.seed}: costs differ, ours {mine}, "
                             f"the peer's {theirs}")
        n = max(5, int(3e-4 / max(_block(ours, 5), 1e-7)))
        o, p = [], []
        for _ in range(blocks):
            o.append(_block(ours, n))
            p.append(_block(peer, n))
        ours_s.append(statistics.median(o))
        peer_s.append(statistics.median(p))
        ratios.append(peer_s[-1] / ours_s[-1])
    return (statistics.median(ratios), min(ratios), max(ratios),
            statistics.median(ours_s), statistics.median(peer_s))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--size", type=int, default=64)
    ap.add_argument("--densities", type=float, nargs="+", default=[0.1, 0.2, 0.3])
    ap.add_argument("--blocks", type=int, default=9, help="turns per engine and instance")
    a = ap.parse_args(argv)
    pairs = [("cstar run_astar_2D", "octile/corner-cut", "cstar.pathfinding",
              _cstar_build, _cstar_query),
             ("pyastar2d", "unit-diagonal/corner-cut", "pyastar2d",
              _pyastar2d_build, _pyastar2d_query)]
    print("| peer | rule | size | density | peer / ours (median) | range | ours us | "
          "peer us |\n|---|---|---|---|---|---|---|---|")
    enabled = gc.isenabled()
    gc.disable()
    try:
        for name, rule, module, build, query in pairs:
            if not available(module):
                print(f"(not installed: {module}; `pip install -e \".[bench]\"`)")
                continue
            for density in a.densities:
                med, lo, hi, ours_s, peer_s = duel(rule, build, query, a.size, density,
                                                   a.blocks)
                print(f"| {name} | {rule} | {a.size} | {density} | {med:.2f} | "
                      f"{lo:.2f}-{hi:.2f} | {1e6 * ours_s:.1f} | {1e6 * peer_s:.1f} |",
                      flush=True)
    finally:
        if enabled:
            gc.enable()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
