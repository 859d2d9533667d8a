"""The performance targets the bench reports against (README "Performance" and
``docs/performance.md``). A target is a goal for the code, not a measured result."""

#: A*, MOVINGAI, 1024 x 1024 at 20 %: expansions per second.
TARGET_EXP_PER_S = 10e6
#: The target's premise: "a straightforward Numba A* reaches about 6 million" (the bench's
#: ``plain Numba A* (kernel)`` row measures it on the same machine).
PREMISE_EXP_PER_S = 6e6
#: Our time / pyastar2d's, at 256 and 1024, on its rule.
TARGET_PYASTAR2D = 0.67
#: The same on a costmap (its weights, unit diagonals, Chebyshev h: the rule
#: ``costmap/unit-diagonal/corner-cut``), at 256 and 1024.
TARGET_PYASTAR2D_COSTMAP = 0.67
#: cstar-pathfinding's time / ours (``search``), octile steps with corners cut, by size.
TARGET_CSTAR = {64: 1.2, 1024: 2.5}
#: python-pathfinding's time / ours.
TARGET_PATHFINDING = 100.0
#: scipy dijkstra's time / ours.
TARGET_SCIPY = 5.0
#: Peak resident memory of one 4096 x 4096 search, beyond the grid, bytes per cell.
TARGET_BYTES_PER_CELL = 40.0
#: Wall seconds of the first search of every kernel, empty Numba cache.
TARGET_COLD_S = 20.0
#: The same with the cache filled.
TARGET_WARM_S = 2.0
#: ``search_many`` on 2 threads over the same call on 1.
TARGET_THREAD_SPEEDUP = 1.8
#: ``search_many``'s time per query beyond the jitted batch's, 20 x 20 maps, microseconds.
TARGET_OVERHEAD_US = 2.0
