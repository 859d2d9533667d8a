"""A/B of the best-first kernel between two checkouts, in alternating processes.

Each side runs in a process of its own (``PYTHONPATH`` set to its checkout, a Numba cache
of its own), so the two versions of ``astar_study`` never meet in one interpreter. Each
round runs both sides once, the order alternating (old-new, then new-old, ...), so that a
slow spell of a shared machine falls on both; a side's process compiles (or loads its
cache), warms up, and times every case with :func:`astar_study.time_query` (the kernel's
time, the query repeated inside one jitted call in a workspace already touched), keeping
per query the minimum over its repeats.

Cases (seeded corner-to-corner maps at 20 % obstacles, as the peer benchmark draws them):
A* under MOVINGAI at 256 x 256 and 1024 x 1024, and A* under pyastar2d's rule (8
neighbours, unit steps, Chebyshev heuristic, corners cut, goal on expansion, larger-g
ties; ``benchmarks/bench.py``'s ``unit-diagonal/corner-cut``) at the same sizes.

Prints, per case, each side's best time per expansion over the rounds and their ratio
(min of N: on a shared machine the best time is the least disturbed), and the per-round
ratio new / old (median and range). Expansion counts must be equal on both sides; a
difference is reported and makes the exit status 1.

``--in-process`` loads both checkouts into one interpreter instead (each package under a
name of its own, ``ab_old`` and ``ab_new``; the package imports itself only relatively)
and alternates the two query by query, old-new then new-old: the pairs are seconds apart,
so a slow spell of a shared machine falls on both sides of most of them.

Run::

    python benchmarks/ab_kernels.py /work/old /path/to/new --rounds 6
    python benchmarks/ab_kernels.py /work/old /path/to/new --in-process --rounds 6

Only the public API is used (``random_grid``, ``search``, ``time_query``), so any two
checkouts of the package can be compared.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile

#: name -> (size, rule name, queries)
CASES = {
    "movingai-256": (256, "movingai", 12),
    "movingai-1024": (1024, "movingai", 3),
    "pyastar2d-256": (256, "pyastar2d", 12),
    "pyastar2d-1024": (1024, "pyastar2d", 3),
}
DENSITY = 0.2


def _conventions(ast, rule):
    if rule == "movingai":
        return ast.MOVINGAI
    return ast.Conventions(connectivity=8, step_cost="unit", heuristic="chebyshev",
                           corner_cutting="allowed", goal_test="expand",
                           tie_break="larger_g")


def worker(cases, repeats):
    """Time ``cases`` with the ``astar_study`` on the path; print one JSON line."""
    import astar_study as ast

    out = {"file": ast.__file__}
    small = ast.random_grid((16, 16), 0.2, 1, solvable=True)
    for name in cases:  # compile (or load) every specialisation first
        conv = _conventions(ast, CASES[name][1])
        ast.time_query(small.grid, small.start, small.goal, "astar", conv, repeats=1)
    for name in cases:
        size, rule, queries = CASES[name]
        conv = _conventions(ast, rule)
        seconds = 0.0
        expanded = 0
        for q in range(queries):
            seed = 1_000_000 * size + 1_000 * round(100 * DENSITY) + q  # bench's seeds
            m = ast.random_grid((size, size), DENSITY, seed, solvable=True,
                                conventions=conv)
            res = ast.search(m.grid, m.start, m.goal, "astar", conv)
            best = min(ast.time_query(m.grid, m.start, m.goal, "astar", conv, repeats=3)
                       for _ in range(repeats))
            seconds += best
            expanded += res.expanded
        out[name] = {"seconds": seconds, "expanded": expanded}
    print(json.dumps(out))


def load_as(name, checkout):
    """The package ``astar_study`` of ``checkout``, imported as ``name``."""
    import importlib.util

    init = os.path.join(checkout, "astar_study", "__init__.py")
    spec = importlib.util.spec_from_file_location(
        name, init, submodule_search_locations=[os.path.dirname(init)])
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return module


def in_process(old, new, cases, rounds, repeats):
    """Both sides in this process, alternated query by query; returns the exit status."""
    sides = {"old": load_as("ab_old", old), "new": load_as("ab_new", new)}
    print(f"old: {sides['old'].__file__}\nnew: {sides['new'].__file__}")
    for ast in sides.values():  # compile (or load) every specialisation first
        small = ast.random_grid((16, 16), 0.2, 1, solvable=True)
        for name in cases:
            conv = _conventions(ast, CASES[name][1])
            ast.time_query(small.grid, small.start, small.goal, "astar", conv, repeats=1)
    status = 0
    print(f"{'case':16} {'old ns/exp':>10} {'new ns/exp':>10} {'best/best':>11} "
          f"{'pairs: range':>13}")
    for name in cases:
        size, rule, queries = CASES[name]
        best = {"old": 0.0, "new": 0.0}
        ratios = []
        expanded = 0
        for q in range(queries):
            seed = 1_000_000 * size + 1_000 * round(100 * DENSITY) + q
            got = {}
            for side, ast in sides.items():
                conv = _conventions(ast, rule)
                m = ast.random_grid((size, size), DENSITY, seed, solvable=True,
                                    conventions=conv)
                got[side] = (ast, conv, m, ast.search(m.grid, m.start, m.goal, "astar",
                                                     conv).expanded)
            if got["old"][3] != got["new"][3]:
                print(f"{name} query {q}: EXPANSION COUNTS DIFFER: "
                      f"{got['old'][3]} != {got['new'][3]}")
                status = 1
            expanded += got["old"][3]
            times = {"old": [], "new": []}
            for r in range(rounds):
                for side in (("old", "new") if r % 2 == 0 else ("new", "old")):
                    ast, conv, m, _ = got[side]
                    times[side].append(ast.time_query(m.grid, m.start, m.goal, "astar", conv,
                                                      repeats=repeats))
            for side in best:
                best[side] += min(times[side])
            ratios += [b / a for a, b in zip(times["old"], times["new"])]
        ns = {side: best[side] / expanded * 1e9 for side in best}
        ratios.sort()
        print(f"{name:16} {ns['old']:10.1f} {ns['new']:10.1f} "
              f"{best['new'] / best['old']:11.3f} {ratios[0]:6.3f}-{ratios[-1]:.3f}"
              f"  (pairs: median {statistics.median(ratios):.3f})", flush=True)
    return status


def run_side(path, cache, cases, repeats):
    env = dict(os.environ, PYTHONPATH=path, NUMBA_CACHE_DIR=cache)
    proc = subprocess.run(
        [sys.executable, os.path.abspath(__file__), "--worker", "--repeats", str(repeats),
         "--cases", *cases],
        env=env, capture_output=True, text=True, cwd=tempfile.gettempdir())
    if proc.returncode != 0:
        raise SystemExit(f"{path}: worker failed:\n{proc.stderr[-3000:]}")
    return json.loads(proc.stdout.strip().splitlines()[-1])


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("old", nargs="?")
    p.add_argument("new", nargs="?")
    p.add_argument("--rounds", type=int, default=6)
    p.add_argument("--repeats", type=int, default=3,
                   help="time_query calls per query in each process (minimum kept)")
    p.add_argument("--cases", nargs="+", default=list(CASES), choices=list(CASES))
    p.add_argument("--cache", default=os.path.join(tempfile.gettempdir(), "nc-ab"),
                   help="prefix of the two sides' Numba cache folders")
    p.add_argument("--in-process", action="store_true",
                   help="both checkouts in this process, alternated query by query")
    p.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    a = p.parse_args(argv)
    if a.worker:
        worker(a.cases, a.repeats)
        return 0
    if not (a.old and a.new):
        p.error("give the old and the new checkout")
    if a.in_process:
        return in_process(os.path.abspath(a.old), os.path.abspath(a.new), a.cases,
                          a.rounds, a.repeats)
    sides = {"old": a.old, "new": a.new}
    runs = {"old": [], "new": []}
    for r in range(a.rounds):
        order = ("old", "new") if r % 2 == 0 else ("new", "old")
        for side in order:
            runs[side].append(run_side(sides[side], f"{a.cache}-{side}", a.cases,
                                       a.repeats))
        line = "  ".join(
            f"{c} {runs['new'][-1][c]['seconds'] / runs['old'][-1][c]['seconds']:.3f}"
            for c in a.cases)
        print(f"round {r + 1} ({'-'.join(order)}): new/old {line}", flush=True)
    print(f"old: {runs['old'][0]['file']}\nnew: {runs['new'][0]['file']}")
    status = 0
    print(f"{'case':16} {'old ns/exp':>10} {'new ns/exp':>10} {'best/best':>10} "
          f"{'rounds: median':>15} {'range':>13}")
    for c in a.cases:
        exp = {side: {run[c]["expanded"] for run in runs[side]} for side in runs}
        if exp["old"] != exp["new"] or len(exp["old"]) != 1:
            print(f"{c}: EXPANSION COUNTS DIFFER: {exp}")
            status = 1
        n = runs["old"][0][c]["expanded"]
        best = {side: min(run[c]["seconds"] for run in runs[side]) / n * 1e9
                for side in runs}
        ratios = [b[c]["seconds"] / o[c]["seconds"]
                  for o, b in zip(runs["old"], runs["new"])]
        print(f"{c:16} {best['old']:10.1f} {best['new']:10.1f} "
              f"{best['new'] / best['old']:10.3f} {statistics.median(ratios):15.3f} "
              f"{min(ratios):6.3f}-{max(ratios):.3f}")
    return status


if __name__ == "__main__":
    sys.exit(main())
