"""The jitted code: arrays and integer codes in, arrays and counts out.

Nothing here validates its input (Numba does no bounds checks); the public functions
of :mod:`astar_study.search` and :mod:`astar_study.batch` convert and check first.
"""
