"""Drawing and animating searches; nothing here computes a result that is not drawn.

One style for every figure (:mod:`~astar_study.viz.style`: the style file
``astar_study.mplstyle``, applied by each figure function through :func:`paper_style`; one
colour, marker and name in words per algorithm, :func:`algorithm_label`), and one module
per kind of figure:

- :mod:`~astar_study.viz.grid`: figures of one grid map (the cells a traced search
  touched, the thesis's text maps, side-by-side and step-by-step panels) and the colours
  and legend every drawing shares;
- :mod:`~astar_study.viz.counts`: figures over many maps (the distribution of the search
  counts);
- :mod:`~astar_study.viz.explorer`: drawings that run their own search (one search drawn,
  the interactive explorer's view, the animation).

A figure of one of the study's experiments goes in a module named after it, drawing what
:mod:`astar_study.study` computed. Grid figures label rows and columns 1-based, as the
thesis prints them, and say so on the axes; the cells passed in are 0-based. The tables
of the worked example are in :mod:`astar_study.study.worked_example`;
:class:`~astar_study.errors.TraceError` is in :mod:`astar_study.errors`.
"""

from .counts import plot_count_distribution  # noqa: F401
from .explorer import animate_search, draw_search, explore  # noqa: F401
from .grid import (  # noqa: F401
    COLORS,
    cell_sets,
    plot_grid,
    plot_steps,
    plot_traversed,
    render_text,
)
from .style import algorithm_label, paper_style  # noqa: F401

__all__ = [
    "COLORS",
    "cell_sets",
    "render_text",
    "plot_grid",
    "plot_traversed",
    "plot_steps",
    "plot_count_distribution",
    "draw_search",
    "explore",
    "animate_search",
    "algorithm_label",
    "paper_style",
]
