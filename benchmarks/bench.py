"""Speed against the Python peers, on the same seeded instances under matching rules.

    python benchmarks/bench.py                     # the table (about 5-10 min on 2 cores)
    python benchmarks/bench.py --quick             # a tiny run, to reports/fast/results/
    python benchmarks/bench.py --memory --startup  # the memory and start-up figures
    python benchmarks/bench.py --all               # the table, memory, batch, start-up

``make bench`` runs the first. It installs nothing. The peers come with the optional
extra (``pip install -e ".[bench]"``: pyastar2d, pathfinding, networkx, scikit-image,
tcod, cstar-pathfinding; scipy is a runtime dependency); a peer that is not importable is
skipped with one line saying so. This is a script of the repository, not of the package:
it finds ``data/`` and writes its results (``data/results/``, or ``reports/fast/results/``
with ``--quick``) from its own location.

The parts, one module each beside this one:

- :mod:`instances`: the rules, the seeded instances, the move-by-move path check;
- :mod:`peers`: one adapter per engine (ours and the peers');
- :mod:`table`: timing every engine on every instance, the summary rows;
- :mod:`measures`: memory, start-up and ``search_many`` figures;
- :mod:`machine`: the machine, its stolen CPU time and its own speed;
- :mod:`targets`: the performance targets; :mod:`report`: the markdown.

A cost disagreement or an invalid path is printed loudly and makes the command exit with
status 1 (after the results are written).

References
----------
N. Sturtevant, "Benchmarks for Grid-Based Pathfinding", IEEE TCIAIG 4(2), 2012 (the
octile, no-corner-cutting rule).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from instances import RULES
from machine import REPO, machine_info, machine_reference, reference_text
from measures import QUICK_BATCH, measure_batch, measure_memory, measure_startup
from peers import INSTALL_HINT
from report import csv_text, render_markdown, write_atomic
from table import run_table, summarize_runs


def parse_args(argv=None):
    ap = argparse.ArgumentParser(
        prog="python benchmarks/bench.py",
        description="Time astar_study against pyastar2d, python-pathfinding, networkx, "
                    "scipy, scikit-image, tcod and cstar-pathfinding on the same seeded "
                    "instances, under matching rules. Installs nothing: "
                    f"{INSTALL_HINT} for the peers.")
    ap.add_argument("--sizes", type=int, nargs="+", default=[64, 256, 1024])
    ap.add_argument("--densities", type=float, nargs="+", default=[0.1, 0.2, 0.3])
    ap.add_argument("--queries", type=int, default=10,
                    help="instances per (size, density) cell (default 10); networkx and "
                         "python-pathfinding are timed on one, once, above 256")
    ap.add_argument("--rules", nargs="+", choices=list(RULES), default=list(RULES))
    ap.add_argument("--budget", type=float, default=0.1,
                    help="seconds of repeated calls per engine and instance (default 0.1)")
    ap.add_argument("--max-reps", type=int, default=100,
                    help="at most this many timed calls per engine and instance")
    ap.add_argument("--out", type=Path, default=None,
                    help="markdown file (default data/results/bench.md; with --quick "
                         "reports/fast/results/bench.md); CSVs are written beside it")
    ap.add_argument("--quick", action="store_true",
                    help="a tiny run: sizes 32 64, densities 0.2, 2 queries")
    ap.add_argument("--memory", action="store_true",
                    help="peak memory of one 4096 x 4096 A* search (fresh process)")
    ap.add_argument("--memory-size", type=int, default=4096)
    ap.add_argument("--startup", action="store_true",
                    help="import + first search of every kernel, cold and warm cache")
    ap.add_argument("--batch", action="store_true",
                    help="search_many: 2 threads vs 1, and per-query overhead on 20 x 20")
    ap.add_argument("--all", action="store_true",
                    help="the table, --memory, --batch and --startup")
    args = ap.parse_args(argv)
    if args.quick:
        args.sizes, args.densities, args.queries = [32, 64], [0.2], 2
        args.memory_size = min(args.memory_size, 512)
    if args.out is None:
        base = REPO / "reports" / "fast" / "results" if args.quick else REPO / "data" / "results"
        args.out = base / "bench.md"
    args.table = args.all or not (args.memory or args.startup or args.batch)
    args.memory = args.memory or args.all
    args.batch = args.batch or args.all
    args.startup = args.startup or args.all
    return args


def _read_json(path: Path) -> dict | None:
    try:
        return json.loads(path.read_text())
    except (OSError, ValueError):
        return None


def _saved_table(stem: Path) -> list | None:
    """The table of an earlier run (``<stem>.csv``), kept in the markdown of a run that
    measures something else."""
    import pandas as pd

    try:
        return pd.read_csv(f"{stem}.csv").to_dict("records")
    except (OSError, ValueError):
        return None


def _measure(name: str, wanted: bool, stem: Path, date: str, measure) -> dict | None:
    """``measure()`` saved as ``<stem>_<name>.json`` when ``wanted``, else the figures an
    earlier run saved there (None if none)."""
    path = Path(f"{stem}_{name}.json")
    if not wanted:
        return _read_json(path)
    figures = measure()
    figures["date"] = date
    write_atomic(path, json.dumps(figures, indent=1) + "\n")
    return figures


def main(argv=None) -> int:
    args = parse_args(argv)
    out_md = Path(args.out)
    stem = out_md.with_suffix("")
    info = machine_info()
    print(f"# {info['cpu']}, {info['cores']} cores, numba {info['numba']}, "
          f"numpy {info['numpy']}, python {info['python']}", file=sys.stderr)
    info["reference_start"] = machine_reference()
    print(f"  machine at the start: {reference_text(info['reference_start'])}",
          file=sys.stderr)
    problems = []
    if args.table:
        runs, problems, steal = run_table(args.rules, args.sizes, args.densities,
                                          args.queries, args.budget, args.max_reps)
        info.update(steal)
        rows = summarize_runs(runs)
        write_atomic(Path(f"{stem}_runs.csv"), csv_text(runs))
        write_atomic(Path(f"{stem}.csv"), csv_text(rows))
    else:
        rows = _saved_table(stem)
    memory = _measure("memory", args.memory, stem, info["date"],
                      lambda: measure_memory(args.memory_size))
    batch = _measure("batch", args.batch, stem, info["date"],
                     lambda: measure_batch(**(QUICK_BATCH if args.quick else {})))
    startup = _measure("startup", args.startup, stem, info["date"], measure_startup)
    info["reference_end"] = machine_reference()
    print(f"  machine at the end: {reference_text(info['reference_end'])}",
          file=sys.stderr)
    argv_line = "" if argv is None and len(sys.argv) <= 1 else " " + " ".join(
        sys.argv[1:] if argv is None else argv)
    md = render_markdown(info, rows, memory, startup, argv_line, batch)
    write_atomic(out_md, md)
    print(md)
    print(f"written: {out_md}", file=sys.stderr)
    if problems:
        print(f"!!! {len(problems)} COST DISAGREEMENT(S) OR INVALID PATH(S); see above",
              file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
