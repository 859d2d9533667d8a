"""The ``astar-study`` command line (also ``python -m astar_study``).

Bad arguments and bad files print one line on stderr and exit with status 2.
"""

from __future__ import annotations

import argparse
import sys

from .errors import AstarStudyError
from .lazy import pd
from .maps.movingai import read_map
from .search import ALGORITHMS, search
from .study.outputs import write_results
from .study.reproduce import main as reproduce
from .study.scenarios import missed_optima, run_scenarios, summary
from .viz.grid import render_text

USAGE_ERROR = 2


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, exit 2, no usage dump
        raise _UsageError(f"{self.prog}: {message}")


class _UsageError(Exception):
    pass


def _cell(text: str) -> tuple[int, int]:
    try:
        r, c = (int(v) for v in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected ROW,COL (0-based integers), got {text!r}") from None
    return r, c


def build_parser() -> argparse.ArgumentParser:
    p = _Parser(prog="astar-study", description="Grid path planning: the thesis's A* "
                "variants, JPS and Theta*, on Moving AI maps.")
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)

    s = sub.add_parser("scen", help="run the scenarios of a Moving AI map",
                       description="Run scenarios; exit 1 if an optimal algorithm misses an "
                       "optimum.")
    s.add_argument("map")
    s.add_argument("scen")
    s.add_argument("--algorithm", "-a", action="extend", nargs="+", choices=ALGORITHMS,
                   help="one or more (the flag may repeat); default astar")
    s.add_argument("--buckets", type=int, nargs="+", help="only these buckets")
    s.add_argument("--limit", type=int, help="at most N scenarios, spread over the buckets")
    s.add_argument("--conventions", default="movingai", choices=["thesis", "movingai"])
    s.add_argument("--csv", metavar="FILE.csv",
                   help="write the per-scenario table to this file (relative to the "
                   "current folder)")

    q = sub.add_parser("search", help="one search on a Moving AI map")
    q.add_argument("map")
    q.add_argument("--start", type=_cell, required=True, help="ROW,COL (0-based)")
    q.add_argument("--goal", type=_cell, required=True, help="ROW,COL (0-based)")
    q.add_argument("--algorithm", "-a", default="astar", choices=ALGORITHMS)
    q.add_argument("--conventions", default="movingai", choices=["thesis", "movingai"])
    q.add_argument("--show", action="store_true",
                   help="print the map in the thesis's text format with the path")

    sub.add_parser("reproduce", help="execute every notebook of the clone of the repository "
                   "around the current folder (what `make reproduce` runs)")
    return p


def _scen(args) -> int:
    algorithms = args.algorithm or ["astar"]
    df = run_scenarios(args.map, args.scen, algorithms, args.buckets, args.limit,
                       args.conventions, progress=sys.stderr.isatty())
    if args.csv:
        write_results(df, args.csv)
    with pd.option_context("display.width", 120):
        print(summary(df).to_string(float_format=lambda v: f"{v:.4g}"))
    if args.conventions != "movingai":
        return 0
    missed = missed_optima(df)
    if len(missed):
        print(f"{len(missed)} scenario(s) where an optimal algorithm missed the optimum",
              file=sys.stderr)
        return 1
    return 0


def _search(args) -> int:
    grid = read_map(args.map)
    res = search(grid, args.start, args.goal, args.algorithm, args.conventions)
    print(f"found={res.found} cost={res.cost:.6g} moves={res.moves} length={res.length:.6g} "
          f"expanded={res.expanded} generated={res.generated} pushes={res.pushes}")
    if args.show:
        print(render_text(grid, args.start, args.goal, path=res.path))
    return 0


def main(argv=None) -> int:
    try:
        args = build_parser().parse_args(argv)
        if args.command == "scen":
            return _scen(args)
        if args.command == "search":
            return _search(args)
        return reproduce([])
    except _UsageError as exc:
        print(str(exc), file=sys.stderr)
        return USAGE_ERROR
    except (AstarStudyError, FileNotFoundError, IsADirectoryError, PermissionError) as exc:
        print(f"astar-study: error: {exc}", file=sys.stderr)
        return USAGE_ERROR


if __name__ == "__main__":
    sys.exit(main())
