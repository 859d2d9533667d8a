"""Drawing and animating searches: grids, traversed cells, open-list steps."""

from .draw import (  # noqa: F401
    TraceError,
    COLORS,
    cell_sets,
    render_text,
    plot_grid,
    plot_traversed,
    plot_steps,
    plot_count_distribution,
    draw_search,
    explore,
    animate_search,
    open_list_after_steps,
    compare_open_list,
)

__all__ = [
    "TraceError",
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
    "open_list_after_steps",
    "compare_open_list",
]
