"""Compile every kernel into Numba's on-disk cache ahead of use: :func:`warmup`.

A kernel is compiled on its first call for each distinct set of argument types (a
specialisation) and kept in the cache (``NUMBA_CACHE_DIR``), from which later processes
load it in a fraction of a second. :func:`warmup` makes those first calls, one small
search per specialisation the package's public functions use, each in a process of its
own, as many at a time as there are CPUs, printing a line per kernel as it finishes. It
does not make a cold first call fast: it moves the compiling to a moment of the user's
choosing (``make test`` and ``make reproduce`` run it first, ``astar-study warmup`` runs
it alone), where several kernels compile side by side.

Two processes that compile different specialisations of one function both rewrite its
index in the cache, and the later write can drop the earlier one's entry (Numba reads,
updates and writes the index without a lock). So after the parallel pass one process
runs every kernel once more: whatever a lost entry left out is compiled then, and the
cache holds all of them.
"""

from __future__ import annotations

import os
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor

#: The kernels, by name: (what it is, the code that makes its first calls). The code runs
#: with ``np`` (NumPy), ``ast`` (the package), ``S`` (its search module), ``g`` (an 8 x 8
#: grid, free but for one cell) and ``c`` (a costmap for it) defined. Each call is a
#: specialisation of its own: A* on the layered queue, BFS on the bucket queue, A* for
#: each rule compiled apart, A* on the heap, traced, on a costmap, the batch, the timer, JPS,
#: Theta*, D* Lite, the robot's loop, smoothing, the yardstick.
KERNELS = {
    "astar": ("A* and BFS (the layered and the bucket queue)",
              'ast.search(g, (0, 0), (7, 7), "astar", "movingai")\n'
              'ast.search(g, (0, 0), (7, 7), "bfs", "movingai")'),
    "rules": ("A* compiled for each rule of search.SPECIALISED_RULES (but MOVINGAI's)",
              'for a, conv in S.SPECIALISED_RULES:\n'
              '    if conv != "movingai":\n'
              '        ast.search(g, (0, 0), (7, 7), a, conv)'),
    "rules_costs": ("A* compiled for each rule of search.SPECIALISED_RULES, on a costmap",
                    'for a, conv in S.SPECIALISED_RULES:\n'
                    '    if conv != "movingai":\n'
                    '        ast.search(g, (0, 0), (7, 7), a, conv, costs=c)'),
    "rules_mean": ("the same, under the mean cost rule",
                   'for a, conv in S.SPECIALISED_RULES:\n'
                   '    conv = S.as_conventions(conv).replace(cost_rule="mean")\n'
                   '    ast.search(g, (0, 0), (7, 7), a, conv, costs=c)'),
    "astar_heap": ("A*, modified A* and the others on the heap",
                   'ast.search(g, (0, 0), (7, 7), "modified_astar", "thesis")'),
    "traced": ("traced searches",
               'ast.search(g, (0, 0), (7, 7), "astar", "movingai", trace=True)\n'
               'ast.search(g, (0, 0), (7, 7), "astar", "thesis", trace=True)'),
    "costs": ("searches on a costmap",
              'ast.search(g, (0, 0), (7, 7), "astar", "movingai", costs=c)\n'
              'ast.search(g, (0, 0), (7, 7), "astar", "movingai", costs=c, trace=True)'),
    "search_many": ("search_many",
                    'ast.search_many(g, [(0, 0)], [(7, 7)], "astar", "movingai")\n'
                    'ast.search_many(g, [(0, 0)], [(7, 7)], "astar", "thesis")\n'
                    'ast.search_many(g, [(0, 0)], [(7, 7)], "bfs", "movingai")\n'
                    'ast.search_many(g, [(0, 0)], [(7, 7)], "astar", "movingai", '
                    'costs=np.arange(1.0, 65.0).reshape(8, 8))'),
    "time_query": ("time_query",
                   'ast.time_query(g, (0, 0), (7, 7), "astar", "movingai", repeats=1)\n'
                   'ast.time_query(g, (0, 0), (7, 7), "astar", "thesis", repeats=1)\n'
                   'ast.time_query(g, (0, 0), (7, 7), "bfs", "movingai", repeats=1)'),
    "jps": ("Jump Point Search", 'ast.search(g, (0, 0), (7, 7), "jps", "movingai")'),
    "theta": ("Theta* and Lazy Theta*",
              'ast.search(g, (0, 0), (7, 7), "theta_star", "movingai")\n'
              'ast.search(g, (0, 0), (7, 7), "lazy_theta_star", "movingai")'),
    "replanning": ("D* Lite and LPA* (plan, update, move)",
                   'p = ast.DStarLite(g, (0, 0), (7, 7), "movingai")\np.plan()\n'
                   'p.update([(5, 5)], True)\np.move_to(tuple(p.plan().path[1]))\np.plan()\n'
                   'ast.LPAStar(g, (0, 0), (7, 7), "movingai").plan()'),
    "navigate": ("the robot's loop compiled, with D* Lite and with A* from scratch",
                 'ast.navigate(g, (0, 0), (7, 7), "dstar_lite", 1)\n'
                 'ast.navigate(g, (0, 0), (7, 7), "astar", 1)\n'
                 'ast.navigate(g, (0, 0), (7, 7), "modified_astar", 1, conventions="thesis")'),
    "smooth": ("line-of-sight path smoothing",
               'ast.smooth(g, ast.search(g, (0, 0), (7, 7), "astar", "movingai").path, '
               '"movingai")'),
    "plain": ("the straightforward Numba A* (the bench's yardstick)",
              "from astar_study.kernels.plain import plain_astar, workspace\n"
              "plain_astar(g.reshape(-1), 8, 8, 0, 63, 1, False, workspace(64))"),
}

_PRELUDE = ("import importlib\nimport numpy as np\nimport astar_study as ast\n"
            "S = importlib.import_module('astar_study.search')\n"
            "g = np.zeros((8, 8), bool)\ng[3, 4] = True\n"
            "c = np.arange(1.0, 65.0).reshape(8, 8)\n")


def kernel_code(names) -> str:
    """The Python code that makes the first calls of the kernels ``names``."""
    return _PRELUDE + "\n".join(KERNELS[name][1] for name in names) + "\n"


def _run(names, env) -> float:
    """Run the first calls of ``names`` in a fresh process; its wall seconds."""
    t0 = time.perf_counter()
    proc = subprocess.run([sys.executable, "-c", kernel_code(names)], env=env,
                          capture_output=True, text=True)
    if proc.returncode != 0:
        raise RuntimeError(f"warmup of {', '.join(names)} failed:\n{proc.stderr[-2000:]}")
    return time.perf_counter() - t0


def warmup(progress: bool = True, processes: int | None = None) -> dict:
    """Compile every kernel of :data:`KERNELS` into Numba's cache, in parallel processes.

    Parameters
    ----------
    progress : bool
        Print a line per kernel when it is ready, and one for the final check.
    processes : int, optional
        Processes at a time (default: the CPUs this process may use).

    Returns
    -------
    dict
        Wall seconds per kernel name, and ``"check"`` for the final pass that runs them
        all in one process (module docstring).

    Notes
    -----
    The kernels are compiled into ``NUMBA_CACHE_DIR`` (Numba's default cache folders
    where it is unset), as every later process of the same environment loads them. With
    ``NUMBA_DISABLE_JIT`` set nothing is compiled and this returns at once.
    """
    import numba

    if numba.config.DISABLE_JIT:
        return {}
    if processes is None:
        processes = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") \
            else (os.cpu_count() or 1)
    env = dict(os.environ)
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    env["PYTHONPATH"] = os.pathsep.join(filter(None, [root, env.get("PYTHONPATH")]))
    times = {}

    def one(name):
        seconds = _run([name], env)
        if progress:
            print(f"warmup: {name:12s} {seconds:6.1f} s  {KERNELS[name][0]}", flush=True)
        return name, seconds

    t0 = time.perf_counter()
    with ThreadPoolExecutor(max(1, int(processes))) as pool:
        times.update(pool.map(one, KERNELS))
    times["check"] = _run(list(KERNELS), env)
    if progress:
        print(f"warmup: every kernel loads from the cache ({times['check']:.1f} s); "
              f"{time.perf_counter() - t0:.1f} s in all", flush=True)
    return times
