"""The bench's measures beside the table: the memory of one large search, the start-up
with a cold and a warm Numba cache, and ``search_many`` (thread scaling, per-query
overhead). The first two run in fresh processes; each returns a dict that the bench saves
as JSON and :mod:`report` renders.
"""

from __future__ import annotations

import functools
import json
import math
import os
import statistics
import subprocess
import sys
import tempfile
import textwrap
import time
from collections.abc import Callable
from pathlib import Path

import numba
import numpy as np

import astar_study as ast
from astar_study import batch as B
from astar_study import kernels as K
from instances import make_instances, query_arrays
from machine import REPO, StealMeter, chase_rows
from table import time_call
from targets import (
    TARGET_BYTES_PER_CELL,
    TARGET_COLD_S,
    TARGET_OVERHEAD_US,
    TARGET_THREAD_SPEEDUP,
    TARGET_WARM_S,
)

# --------------------------------------------------------------------------- memory

_MEMORY_CHILD = textwrap.dedent("""
    import json, resource, sys
    import numpy as np
    import astar_study as ast

    def status(key):
        with open("/proc/self/status") as fh:
            for line in fh:
                if line.startswith(key + ":"):
                    return int(line.split()[1]) * 1024
        return -1

    grid = np.load(sys.argv[1])
    n = grid.shape[0]
    ast.search(np.zeros((8, 8), bool), (0, 0), (7, 7), "astar", "movingai")  # warm up
    max0 = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
    rss0 = status("VmRSS")
    try:  # reset the peak (VmHWM) to the current RSS (Linux >= 4.0)
        with open("/proc/self/clear_refs", "w") as fh:
            fh.write("5")
        reset = True
    except OSError:
        reset = False
    res = ast.search(grid, (0, 0), (n - 1, n - 1), "astar", "movingai")
    max1 = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
    hwm1 = status("VmHWM")
    print(json.dumps(dict(found=bool(res.found), expanded=int(res.expanded),
                          maxrss_before=max0, maxrss_after=max1, rss_before=rss0,
                          hwm_after=hwm1, hwm_reset=reset)))
""")

#: Runs the program argv[1] on argv[2] in a child and exits with its status. A child's
#: ru_maxrss starts from the peak of the process that spawned it (Linux carries it over
#: exec), and the bench may have peaked high (the map's drawing, a table run); this
#: intermediate interpreter's peak is a bare interpreter's.
_LAUNCHER = ("import subprocess, sys; sys.exit(subprocess.run([sys.executable, "
             "'-c', sys.argv[1], sys.argv[2]]).returncode)")


def measure_memory(size: int = 4096, density: float = 0.2, seed: int = 0) -> dict:
    """Peak resident memory of one MOVINGAI A* search, corner to corner, in a child.

    The map is drawn (solvable) here and handed to a fresh process as a ``.npy`` file, so
    that nothing but loading it (``size**2`` bytes) and a warm-up search on an 8 x 8 grid
    happens there before the baseline is read. Two figures, both in bytes per cell beyond
    the grid: ``ru_maxrss`` after the search minus before it (it can only understate, when
    a transient before the baseline peaked above the search's own), and the peak resident
    set (``VmHWM``, reset to the current RSS just before the search through
    ``/proc/self/clear_refs``) minus the RSS before it.
    """
    m = ast.random_grid((size, size), density, seed, solvable=True, conventions="movingai")
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "grid.npy"
        np.save(path, m.grid)
        proc = subprocess.run([sys.executable, "-c", _LAUNCHER, _MEMORY_CHILD, str(path)],
                              capture_output=True, text=True, check=True)
    out = json.loads(proc.stdout.strip().splitlines()[-1])
    cells = size * size
    out.update(
        size=size, density=density, seed=seed, cells=cells,
        maxrss_bytes_per_cell=(out["maxrss_after"] - out["maxrss_before"]) / cells,
        hwm_bytes_per_cell=(out["hwm_after"] - out["rss_before"]) / cells
        if out["hwm_reset"] else math.nan,
        target_bytes_per_cell=TARGET_BYTES_PER_CELL,
    )
    return out


# --------------------------------------------------------------------------- start-up


STARTUP_STEPS = (
    ("astar", 'ast.search(g, (0, 0), (7, 7), "astar", "movingai")'),
    ("bfs", 'ast.search(g, (0, 0), (7, 7), "bfs", "movingai")'),
    ("modified_astar", 'ast.search(g, (0, 0), (7, 7), "modified_astar", "thesis")'),
    ("jps", 'ast.search(g, (0, 0), (7, 7), "jps", "movingai")'),
    ("theta_star", 'ast.search(g, (0, 0), (7, 7), "theta_star", "movingai")'),
    ("search_many", 'ast.search_many(g, [(0, 0)], [(7, 7)], "astar", "movingai")'),
)

#: The timed program: import, then the first search of every kernel. It prints the time
#: of each step (seen from inside; the wall time measured outside also has the
#: interpreter's own start-up).
STARTUP_CODE = "\n".join(
    ["import time", "t = [time.perf_counter()]", "import numpy as np",
     "import astar_study as ast", "t.append(time.perf_counter())",
     "g = np.zeros((8, 8), bool)"]
    + [f"{code}; t.append(time.perf_counter())" for _, code in STARTUP_STEPS]
    + ["import json; print(json.dumps([b - a for a, b in zip(t, t[1:])]))"]
)


def measure_startup(warm_runs: int = 3) -> dict:
    """Wall time of a fresh ``python -c`` that imports the package and runs the first
    search of every kernel: once with an empty ``NUMBA_CACHE_DIR`` (a new temporary
    directory), then ``warm_runs`` times with the cache that run filled (median), with the
    time of each step (import, then each kernel's first search) of the cold run and of the
    warm run of median time."""
    names = ["import"] + [name for name, _ in STARTUP_STEPS]
    with tempfile.TemporaryDirectory(prefix="astar_bench_cache_") as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache)
        env.pop("NUMBA_DISABLE_JIT", None)

        def once():
            t0 = time.perf_counter()
            proc = subprocess.run([sys.executable, "-c", STARTUP_CODE], env=env, check=True,
                                  capture_output=True, text=True)
            wall = time.perf_counter() - t0
            steps = json.loads(proc.stdout.strip().splitlines()[-1])
            return wall, dict(zip(names, steps))

        with StealMeter() as cold_steal:
            cold, cold_steps = once()
        with StealMeter() as warm_steal:
            warm = sorted((once() for _ in range(max(1, warm_runs))), key=lambda w: w[0])
        warm_s, warm_steps = warm[len(warm) // 2]
    return dict(cold_s=cold, warm_s=warm_s, warm_runs=len(warm),
                cold_steps=cold_steps, warm_steps=warm_steps,
                cold_steal=cold_steal.share, warm_steal=warm_steal.share,
                target_cold_s=TARGET_COLD_S, target_warm_s=TARGET_WARM_S,
                code=STARTUP_CODE)


# --------------------------------------------------------------------------- batch

#: ``measure_batch``'s arguments for ``--quick``.
QUICK_BATCH = dict(overhead_maps=20, tile=5, scaling_queries=8, repeats=2,
                   scenario_map=None, uneven=(128, 16, 2))


def _timed(fn, repeats: int) -> float:
    """Median wall seconds of ``repeats`` calls of ``fn``, the garbage collector off as in
    :func:`table.time_call`: a full collection of the process's objects landing inside
    one call would outweigh a per-query overhead of a microsecond or two."""
    return time_call(fn, math.inf, repeats)[0]


def _abba(time_a: Callable[[], float], time_b: Callable[[], float]) -> tuple:
    """One paired round: times A, B, B, A back to back and returns the mean of each
    side's two calls. The mirrored order cancels a drift that is linear over the round
    and any advantage of running first or second (which a plain alternation of AB and BA
    rounds leaves in the median of an odd number of rounds)."""
    a1, b1, b2, a2 = time_a(), time_b(), time_b(), time_a()
    return (a1 + a2) / 2, (b1 + b2) / 2


def _jitted_batch(grids, starts, goals) -> Callable:
    """``run(threads)``: the jitted batch of MOVINGAI A* alone on these queries, packed
    once here (the packing, validation and result building of ``search_many`` left out)."""
    _, args = B._kernel_args("astar", "movingai", 1.0, {})
    grids, flat, offsets, rows, cols, grid_of = B._pack(grids, len(grids), None)
    where = (grids, grid_of, flat, offsets, rows, cols)
    s_cells = B._cells(starts, "starts", *where)
    t_cells = B._cells(goals, "goals", *where)

    queues = B.queue_args(args)  # the open list, as search_many picks it

    def run(threads):
        out_i = np.zeros((len(s_cells), 6), dtype=np.int64)
        out_f = np.zeros((len(s_cells), 2), dtype=np.float64)
        K.batch_search(B.search_function(args, False, queues), (flat, offsets, rows, cols),
                       None, grid_of, s_cells, t_cells, args,
                       B.worker_count(len(s_cells), threads), out_i, out_f, queues)
    return run


def _measure_overhead(maps: int, tile: int, repeats: int) -> dict:
    """``search_many``'s time per query beyond the jitted batch's, on the current thread
    count (see :func:`measure_batch`)."""
    grids, starts, goals = query_arrays(make_instances(20, 0.2, maps, "movingai"))
    repeat_us = statistics.fmean(
        ast.time_query(g, tuple(s), tuple(t), "astar", "movingai")
        for g, s, t in zip(grids, starts, goals)) * 1e6
    grids = grids * tile
    starts, goals = np.tile(starts, (tile, 1)), np.tile(goals, (tile, 1))
    nq = len(grids)
    jitted = _jitted_batch(grids, starts, goals)
    ast.search_many(grids[:2], starts[:2], goals[:2], "astar", "movingai")
    jitted(1)
    api_call = lambda: ast.search_many(grids, starts, goals, "astar", "movingai")  # noqa: E731
    jit_call = lambda: jitted(1)  # noqa: E731
    with StealMeter() as steal:
        rounds = [_abba(lambda: _timed(api_call, 1) / nq * 1e6,
                        lambda: _timed(jit_call, 1) / nq * 1e6) for _ in range(repeats)]
    diffs = [a - j for a, j in rounds]
    return dict(maps=maps, tile=tile, queries=nq, repeats=repeats,
                search_many_us=statistics.median(a for a, _ in rounds),
                kernel_us=statistics.median(j for _, j in rounds),
                overhead_us=statistics.median(diffs), overhead_us_min=min(diffs),
                overhead_us_max=max(diffs), time_query_us=repeat_us, steal=steal.share)


def _scaling_calls(size: int, queries: int, scenario_map: str | None,
                   uneven: tuple | None) -> tuple[dict, dict]:
    """The sides of the scaling rounds, each a ``call(threads)`` already warmed up, in
    the order they are timed, and what the report says about the optional ones."""
    grids, starts, goals = query_arrays(make_instances(size, 0.2, queries, "movingai"))
    calls = {"api": lambda threads: ast.search_many(grids, starts, goals, "astar",
                                                    "movingai"),
             "jit": _jitted_batch(grids, starts, goals)}
    # The machine's own 2-thread speed-up in the same rounds: a dependent-load chase
    # through 2 MB per thread (a 256 x 256 search's workspace is about 1.4 MB).
    rng = np.random.default_rng(0)
    nxt_rows = np.stack([rng.permutation(2**18) for _ in range(2)]).astype(np.int64)
    calls["ref"] = lambda threads: chase_rows(nxt_rows, 2**21)
    calls["ref"](1)  # compile outside the rounds
    about = {}
    if uneven is not None:
        large, small, pairs = uneven
        mix = [i for two in zip(make_instances(large, 0.2, pairs, "movingai"),
                                make_instances(small, 0.2, pairs, "movingai"))
               for i in two]
        m_grids, m_starts, m_goals = query_arrays(mix)
        calls["uneven"] = lambda threads: ast.search_many(m_grids, m_starts, m_goals,
                                                          "astar", "movingai")
        calls["uneven"](1)  # warm-up
        about.update(uneven_large=large, uneven_small=small, uneven_pairs=pairs)
    if scenario_map is not None:
        path = REPO / "data" / "movingai" / f"{scenario_map}.map"
        grid = ast.read_map(path)
        scen = ast.read_scen(f"{path}.scen", grid)
        s_rc = scen[["start_row", "start_col"]].to_numpy()
        t_rc = scen[["goal_row", "goal_col"]].to_numpy()
        calls["scen"] = lambda threads: ast.search_many(grid, s_rc, t_rc, "astar",
                                                        "movingai")
        calls["scen"](1)  # warm-up
        about.update(scen_map=scenario_map, scen_queries=len(s_rc))
    return calls, about


def _paired_scaling(calls: dict, repeats: int) -> tuple[dict, float | None]:
    """Seconds per call of every side on 1 and 2 threads, ``repeats`` paired rounds each
    (``{(side, threads): [seconds per round]}``), and the CPU time stolen meanwhile."""
    def on(threads, side):  # one timed call of a side on that many threads
        def run():
            numba.set_num_threads(threads)
            return _timed(functools.partial(calls[side], threads), 1)
        return run

    times = {(side, k): [] for side in calls for k in (1, 2)}
    with StealMeter() as steal:
        for _ in range(repeats):
            for side in calls:
                one, two = _abba(on(1, side), on(2, side))
                times[(side, 1)].append(one)
                times[(side, 2)].append(two)
    return times, steal.share


def _speedups(times: dict, side: str) -> dict:
    """A side's median seconds on 1 and 2 threads and the median, least and most of its
    rounds' own speed-ups, keyed ``<side>_1_s``, ``<side>_speedup``, ..."""
    ratios = [a / b for a, b in zip(times[(side, 1)], times[(side, 2)])]
    return {f"{side}_1_s": statistics.median(times[(side, 1)]),
            f"{side}_2_s": statistics.median(times[(side, 2)]),
            f"{side}_speedup": statistics.median(ratios),
            f"{side}_speedup_min": min(ratios), f"{side}_speedup_max": max(ratios)}


def measure_batch(overhead_maps: int = 200, tile: int = 50, scaling_size: int = 256,
                  scaling_queries: int = 64, repeats: int = 7,
                  scenario_map: str | None = "Berlin_0_256",
                  uneven: tuple | None = (512, 64, 16)) -> dict:
    """``search_many`` against its targets: thread scaling and per-query overhead.

    The maps are the table's seeded instances (``make_instances``, 20 % obstacles,
    corner to corner, MOVINGAI A*). Overhead: ``overhead_maps`` 20 x 20 maps, the list
    repeated ``tile`` times, one grid per query, on one thread: ``search_many``'s time
    per query minus that of the jitted batch alone on the same packed queries (the
    kernel's own time; packing, validation and result arrays are the difference). The
    mean ``time_query`` of the same maps is reported beside it: one query repeated
    inside one call, a best case (its branches are learned by the predictor).
    Scaling: ``scaling_queries`` queries on their own ``scaling_size`` maps, with
    ``numba.set_num_threads(1)`` and 2, through ``search_many`` and through the jitted
    batch alone; and, unless ``scenario_map`` is None, through ``search_many`` on every
    scenario of that map of ``data/movingai/`` in file order, which is sorted by length
    (the queries of a Moving AI benchmark run, one shared grid); and, unless ``uneven`` is
    None, through ``search_many`` on ``uneven = (large, small, pairs)``: ``pairs`` large
    maps alternating with as many small ones, a batch whose costs depend on the position
    (fixed shares of the queries, as 1, 3, 5, ... on one thread, would give one thread
    every large map). Beside them, the machine's own speed-up on a memory-bound loop
    that runs none of our code (:func:`machine.chase_rows`).

    Both figures are paired: each of ``repeats`` rounds times the two sides back to back
    in the order A, B, B, A (:func:`_abba`), and the figure is the median over rounds of
    that round's difference (overhead) or ratio (speed-up), so that a slow spell of a
    shared machine falls on both sides of a pair. The range over rounds and the CPU time
    the hypervisor stole meanwhile (:class:`machine.StealMeter`) are reported with them.
    The caller's Numba thread count is restored.
    """
    before = numba.get_num_threads()
    try:
        numba.set_num_threads(1)
        overhead = _measure_overhead(overhead_maps, tile, repeats)
        calls, about = _scaling_calls(scaling_size, scaling_queries, scenario_map, uneven)
        times, steal = _paired_scaling(calls, repeats)
    finally:
        numba.set_num_threads(before)
    scaling = dict(size=scaling_size, queries=scaling_queries, repeats=repeats)
    for side in calls:
        scaling.update(_speedups(times, side))
    scaling.update(about, steal=steal)
    return dict(overhead=overhead, scaling=scaling,
                target_speedup=TARGET_THREAD_SPEEDUP, target_overhead_us=TARGET_OVERHEAD_US)
