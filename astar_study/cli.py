"""The ``astar-study`` command line (also ``python -m astar_study``).

Bad arguments and bad files print one line on stderr and exit with status 2.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from .errors import AstarStudyError
from .lazy import pd
from .maps.costmap import inflate
from .maps.images import read_image_map
from .maps.movingai import read_map
from .maps.ros import read_ros_map
from .search import ALGORITHMS, search
from .study.outputs import write_results
from .study.reproduce import main as reproduce
from .study.scenarios import missed_optima, run_scenarios, summary
from .viz.grid import render_text
from .warmup import warmup

USAGE_ERROR = 2


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, exit 2, no usage dump
        raise _UsageError(f"{self.prog}: {message}")


class _UsageError(Exception):
    pass


def _pair(text: str, cast, what: str) -> tuple:
    """Two comma-separated values of type ``cast``; ``what`` names them in the error."""
    try:
        a, b = (cast(v) for v in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected {what}, got {text!r}") from None
    return a, b


def _cell(text: str) -> tuple[int, int]:
    return _pair(text, int, "ROW,COL (0-based integers)")


def _point(text: str) -> tuple[float, float]:
    return _pair(text, float, "X,Y (metres in the map's frame)")


#: Widest map ``--show`` prints as text; wider ones are drawn with ``--figure``.
SHOW_COLUMNS = 200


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

    q = sub.add_parser(
        "search", help="one search on a map: Moving AI .map, ROS map_server .yaml or image",
        description="One search. MAP is a Moving AI .map, a ROS map_server .yaml (its "
        "image beside it) or an image (PNG, PGM, BMP, ...: dark = obstacle).")
    q.add_argument("map")
    where = q.add_argument_group("endpoints (cells, or metres on a ROS map)")
    where.add_argument("--start", type=_cell, help="ROW,COL (0-based)")
    where.add_argument("--goal", type=_cell, help="ROW,COL (0-based)")
    where.add_argument("--start-xy", type=_point, help="X,Y in metres (ROS maps)")
    where.add_argument("--goal-xy", type=_point, help="X,Y in metres (ROS maps)")
    q.add_argument("--algorithm", "-a", default="astar", choices=ALGORITHMS)
    q.add_argument("--conventions", default="movingai", choices=["thesis", "movingai"])
    q.add_argument("--radius", type=float, default=0.0, metavar="METRES",
                   help="inflate the obstacles by the robot's radius (metres on a ROS "
                   "map, cells times --resolution otherwise)")
    q.add_argument("--resolution", type=float, metavar="METRES",
                   help="metres per cell of a .map or image (default 1; a ROS map has "
                   "its own)")
    q.add_argument("--unknown", default="obstacle", choices=["obstacle", "free"],
                   help="ROS maps: what unknown cells are (default obstacle)")
    q.add_argument("--show", action="store_true",
                   help="print the map in the thesis's text format with the path (maps "
                   f"up to {SHOW_COLUMNS} columns wide)")
    q.add_argument("--figure", metavar="FILE.png",
                   help="draw the map and the path into this image file")

    sub.add_parser("reproduce", help="execute every notebook of the clone of the repository "
                   "around the current folder (what `make reproduce` runs)")
    w = sub.add_parser("warmup", help="compile every kernel into Numba's cache, in parallel "
                       "processes (what `make test` and `make reproduce` run first)")
    w.add_argument("--processes", type=int, help="processes at a time (default: the CPUs)")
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


def _load(args):
    """(grid, RosMap or None, metres per cell) of ``args.map``, by its suffix."""
    suffix = Path(args.map).suffix.lower()
    if suffix in (".yaml", ".yml"):
        if args.resolution is not None:
            raise _UsageError("astar-study search: --resolution: a ROS map has its own")
        rosmap = read_ros_map(args.map, unknown=args.unknown)
        return rosmap.grid, rosmap, float(rosmap.resolution)
    if args.resolution is not None and not args.resolution > 0:
        raise _UsageError(f"astar-study search: --resolution must be > 0, got "
                          f"{args.resolution}")
    grid = read_map(args.map) if suffix == ".map" else read_image_map(args.map)
    return grid, None, args.resolution or 1.0


def _endpoint(args, rosmap, name):
    cell, xy = getattr(args, name), getattr(args, f"{name}_xy")
    if (cell is None) == (xy is None):
        raise _UsageError(f"astar-study search: give one of --{name} ROW,COL or "
                          f"--{name}-xy X,Y")
    if xy is None:
        return cell
    if rosmap is None:
        raise _UsageError(f"astar-study search: --{name}-xy needs a ROS map (.yaml); "
                          f"use --{name} ROW,COL")
    row, col = rosmap.world_to_cell(*xy)
    return int(row), int(col)


def _search(args) -> int:
    grid, rosmap, resolution = _load(args)
    start, goal = _endpoint(args, rosmap, "start"), _endpoint(args, rosmap, "goal")
    if not args.radius >= 0:
        raise _UsageError(f"astar-study search: --radius must be >= 0, got {args.radius}")
    planned = inflate(grid, args.radius / resolution) if args.radius > 0 else grid
    res = search(planned, start, goal, args.algorithm, args.conventions)
    metres = "" if rosmap is None else f" length_m={res.length * resolution:.6g}"
    print(f"found={res.found} cost={res.cost:.6g} moves={res.moves} length={res.length:.6g}"
          f"{metres} expanded={res.expanded} generated={res.generated} pushes={res.pushes}")
    if args.show:
        if grid.shape[1] > SHOW_COLUMNS:
            print(f"(the map is {grid.shape[1]} columns wide, too wide to print; draw it "
                  "with --figure FILE.png)", file=sys.stderr)
        else:
            print(render_text(planned, start, goal, path=res.path))
    if args.figure:
        _figure(args.figure, grid, rosmap, start, goal, res, args.algorithm)
    return 0


def _figure(path, grid, rosmap, start, goal, res, algorithm) -> None:
    """Draw the path on the map (in metres on a ROS map) into ``path``."""
    import matplotlib

    matplotlib.use("Agg")
    from .study.outputs import save_figure
    from .viz.grid import plot_grid
    from .viz.robot import plot_ros_map

    if rosmap is not None:
        places = {name: tuple(float(v) for v in rosmap.cell_to_world(*cell))
                  for name, cell in (("start", start), ("goal", goal))}
        ax = plot_ros_map(rosmap, {algorithm: res.path} if res.found else None, places)
    else:
        ax = plot_grid(grid, start, goal, path=res.path if res.found else None)
    save_figure(ax.figure, path)


def main(argv=None) -> int:
    try:
        args = build_parser().parse_args(argv)
        if args.command == "scen":
            return _scen(args)
        if args.command == "search":
            return _search(args)
        if args.command == "warmup":
            if args.processes is not None and args.processes < 1:
                raise _UsageError("astar-study warmup: --processes must be >= 1")
            warmup(processes=args.processes)
            return 0
        return reproduce([])
    except _UsageError as exc:
        print(str(exc), file=sys.stderr)
        return USAGE_ERROR
    except (AstarStudyError, FileNotFoundError, IsADirectoryError, PermissionError) as exc:
        print(f"astar-study: error: {exc}", file=sys.stderr)
        return USAGE_ERROR


if __name__ == "__main__":
    sys.exit(main())
