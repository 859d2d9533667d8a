"""Median time per scenario of JPS (and Theta*) against A* on the Moving AI maps.

Runs the scenarios of the last buckets (longest paths) of every map in ``data/movingai/``
under MOVINGAI conventions through the public ``astar_study.search`` (so the Python
wrapper's overhead, the same for every algorithm, is included), each search repeated
``--repeat`` times keeping the fastest, and prints, per map and algorithm, the median time
per scenario, the median expansions and JPS's median cells scanned.

    python benchmarks/jps_vs_astar.py [--buckets 3] [--repeat 3] [--theta]
"""

from __future__ import annotations

import argparse
import time

import numpy as np
import pandas as pd

import astar_study as ast
from machine import StealMeter, machine_reference, reference_text, steal_text

MAPS = ("arena", "8room_000", "Berlin_0_256", "maze512-1-0", "random512-20-0")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--buckets", type=int, default=3, help="how many of the last buckets")
    ap.add_argument("--repeat", type=int, default=3, help="runs per search (fastest kept)")
    ap.add_argument("--theta", action="store_true", help="also time theta_star")
    args = ap.parse_args()
    algorithms = ["astar", "jps"] + (["theta_star"] if args.theta else [])
    grid0 = np.zeros((4, 4), bool)
    for a in algorithms:  # compile (or load from the cache) outside the timings
        ast.search(grid0, (0, 0), (3, 3), a, "movingai")
    rows = []
    start = machine_reference()
    with StealMeter() as steal:  # the hypervisor's share, printed at the end
        for name in MAPS:
            grid = ast.read_map(ast.data_path(f"movingai/{name}.map"))
            scen = ast.read_scen(ast.data_path(f"movingai/{name}.map.scen"), grid)
            last = sorted(scen["bucket"].unique())[-args.buckets:]
            scen = scen[scen["bucket"].isin(last)]
            for sc in scen.itertuples():
                for a in algorithms:
                    best = np.inf
                    for _ in range(args.repeat):
                        t0 = time.perf_counter()
                        res = ast.search(grid, sc.start, sc.goal, a, "movingai")
                        best = min(best, time.perf_counter() - t0)
                    rows.append(dict(map=name, buckets=f"{last[0]}-{last[-1]}",
                                     algorithm=a, seconds=best, expanded=res.expanded,
                                     scanned=res.scanned, cost=res.cost,
                                     optimal=sc.optimal_length))
    df = pd.DataFrame(rows)
    summary = df.groupby(["map", "buckets", "algorithm"]).agg(
        scenarios=("seconds", "size"),
        median_ms=("seconds", lambda s: 1e3 * s.median()),
        median_expanded=("expanded", "median"),
        median_scanned=("scanned", "median"),
    )
    pd.set_option("display.width", 160)
    print(summary.round(3).to_string())
    ms = summary["median_ms"].unstack("algorithm")
    print("\nA* median time / JPS median time:")
    print((ms["astar"] / ms["jps"]).round(1).to_string())
    print(f"\nCPU time stolen by the hypervisor during the timings: "
          f"{steal_text(steal.share)}")
    print(f"The machine (machine.machine_reference), at the start: "
          f"{reference_text(start)}; at the end: {reference_text(machine_reference())}")


if __name__ == "__main__":
    main()
