"""Our ``search`` against the compiled peers, timed interleaved.

    python benchmarks/interleaved.py [--sizes 64 ...] [--densities 0.1 0.2 0.3]
        [--blocks 9] [--instances 10] [--costmap] [--out FILE]

``make bench`` times each engine for 0.1 s in turn; on a 64 x 64 map a query takes
15-40 us, so a change in the machine's speed between two engines' turns moves their
ratio, and on 1024 x 1024 the budget gives an engine one or two calls an instance.
Here each instance's engines take turns block by block (a block: as many calls as make
about 0.3 ms, at least one), ``--blocks`` turns each, and an engine's time on the
instance is its median block. Prints per density and peer the median over the
instances of the peer's time over ours (> 1: ours is faster), with its range, and the
median times. The instances and the peers' calls are the bench's
(``instances.make_instances``, ``peers``): cstar-pathfinding under octile steps with
corners cut and pyastar2d under its own rule, or with ``--costmap`` pyastar2d under its
rule on the bench's costmaps (``costmap/unit-diagonal/corner-cut``: our call includes
the costmap's checks, as the table's does); a peer that is not installed is left out.
Every path's cost is checked equal to ours before timing. ``make bench`` runs the
costmap duel at 256 and 1024 after the table, for the target our time / pyastar2d's
<= 0.67 there (the printed ratio is the inverse: peer / ours >= 1.49).
"""

from __future__ import annotations

import argparse
import gc
import math
import statistics
import sys
import time
from functools import partial
from pathlib import Path

import astar_study as ast
from instances import RULES, is_costmap_rule, make_instances
from machine import machine_info, machine_reference, reference_text
from peers import (
    _cstar_build,
    _cstar_query,
    _pyastar2d_build,
    _pyastar2d_query,
    available,
)
from report import write_atomic
from table import _checked_cost


def _block(fn, n: int) -> float:
    t0 = time.perf_counter()
    for _ in range(n):
        fn()
    return (time.perf_counter() - t0) / n


def duel(rule: str, build, query, size: int, density: float, blocks: int,
         instances: int = 10) -> tuple:
    """(median peer / ours over the instances, its min, its max, our median seconds, the
    peer's) for one peer under ``rule`` on the bench's ``instances`` instances of one
    cell (with their costmaps where ``rule`` is a costmap rule)."""
    conv = RULES[rule]
    costmap = is_costmap_rule(rule)
    ratios, ours_s, peer_s = [], [], []
    for inst in make_instances(size, density, instances, conv, costmap=costmap):
        state = build(inst, conv)
        ours = partial(ast.search, inst.grid, inst.start, inst.goal, "astar", conv,
                       **({"costs": inst.costs} if costmap else {}))
        peer = partial(query, state, inst, conv)
        mine, theirs = ours().cost, _checked_cost(peer(), inst, conv)  # (path checked)
        if not math.isclose(mine, theirs, rel_tol=1e-9):
            raise SystemExit(f"{rule} seed {inst.seed}: costs differ, ours {mine}, "
                             f"the peer's {theirs}")
        n = max(1, int(3e-4 / max(_block(ours, 1), 1e-7)))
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
    ap.add_argument("--sizes", type=int, nargs="+", default=[64])
    ap.add_argument("--densities", type=float, nargs="+", default=[0.1, 0.2, 0.3])
    ap.add_argument("--blocks", type=int, default=9, help="turns per engine and instance")
    ap.add_argument("--instances", type=int, default=10, help="instances per density")
    ap.add_argument("--costmap", action="store_true",
                    help="pyastar2d on the bench's costmaps under its rule, not the two "
                         "peers on plain grids")
    ap.add_argument("--out", type=Path, help="also write the table here, with a header "
                    "line (the command, the date, the machine's speed before and after)")
    a = ap.parse_args(argv)
    if a.costmap:
        pairs = [("pyastar2d", "costmap/unit-diagonal/corner-cut", "pyastar2d",
                  _pyastar2d_build, _pyastar2d_query)]
    else:
        pairs = [("cstar run_astar_2D", "octile/corner-cut", "cstar.pathfinding",
                  _cstar_build, _cstar_query),
                 ("pyastar2d", "unit-diagonal/corner-cut", "pyastar2d",
                  _pyastar2d_build, _pyastar2d_query)]
    info = machine_info()
    lines = [f"# python benchmarks/interleaved.py {' '.join(argv or sys.argv[1:])}   "
             f"({info['date']}, {info['cpu']}, {info['cores']} cores, load average "
             f"{info['load']} at the start; the machine at the start: "
             f"{reference_text(machine_reference())})",
             "| peer | rule | size | density | peer / ours (median) | range | ours us | "
             "peer us |", "|---|---|---|---|---|---|---|---|"]
    print("\n".join(lines), flush=True)
    enabled = gc.isenabled()
    gc.disable()
    try:
        for name, rule, module, build, query in pairs:
            if not available(module):
                lines.append(f"(not installed: {module}; `pip install -e \".[bench]\"`)")
                print(lines[-1])
                continue
            for size in a.sizes:
                for density in a.densities:
                    med, lo, hi, ours_s, peer_s = duel(rule, build, query, size, density,
                                                       a.blocks, a.instances)
                    lines.append(f"| {name} | {rule} | {size} | {density} | {med:.2f} | "
                                 f"{lo:.2f}-{hi:.2f} | {1e6 * ours_s:.1f} | "
                                 f"{1e6 * peer_s:.1f} |")
                    print(lines[-1], flush=True)
    finally:
        if enabled:
            gc.enable()
    lines.append(f"(the machine at the end: {reference_text(machine_reference())})")
    print(lines[-1])
    if a.out is not None:
        write_atomic(a.out, "\n".join(lines) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
