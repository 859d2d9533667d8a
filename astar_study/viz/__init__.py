"""Drawing and animating searches: grids, traversed cells, open-list steps."""

from .grid import (  # noqa: F401
    COLORS,
    cell_sets,
    render_text,
    plot_grid,
    plot_traversed,
    plot_steps,
)
from .counts import plot_count_distribution  # noqa: F401
from .explorer import draw_search, explore, animate_search  # noqa: F401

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
]
