"""What every figure of the package shares: the style file, the colour, marker and name of
each algorithm, the names of the conventions presets, and the sizes of a paper's page.

Every figure function of :mod:`astar_study.viz` draws inside :func:`paper_style` (through
the :func:`styled` decorator), so a figure looks the same in a notebook, in
``docs/figures/`` and in a script, and matplotlib's global settings are left as they were.

Colours are the Okabe-Ito palette (M. Okabe and K. Ito, "Color Universal Design", 2008),
told apart with every common colour-vision deficiency; each algorithm keeps one colour
and one marker in every figure.

Examples
--------
>>> algorithm_label("improved_astar")
'improved A* (thesis §4.1)'
>>> algorithm_label("weighted_astar_w1.5")
'weighted A* (w = 1.5)'
>>> import matplotlib.pyplot as plt
>>> with paper_style():
...     fig, ax = plt.subplots()
>>> ax.title.get_fontsize()
8.0
>>> plt.close(fig)
"""

from __future__ import annotations

import contextlib
import functools
import re
from pathlib import Path

__all__ = [
    "ALGORITHM_COLORS",
    "ALGORITHM_MARKERS",
    "ALGORITHM_NAMES",
    "ALGORITHM_ORDER",
    "COLUMN_WIDTH",
    "CONVENTIONS_NAMES",
    "FEW",
    "PAGE_WIDTH",
    "STYLE_FILE",
    "algorithm_color",
    "algorithm_label",
    "algorithm_marker",
    "algorithm_rank",
    "conventions_label",
    "paper_style",
    "styled",
]

#: The style file, shipped with the package (``astar_study/viz/astar_study.mplstyle``).
#:
#: :meta hide-value:
STYLE_FILE = Path(__file__).with_name("astar_study.mplstyle")

#: Width of a page-wide and of a column-wide figure, in inches (two-column paper layout).
PAGE_WIDTH = 7.0
COLUMN_WIDTH = 3.4

#: Below this many samples a mean is drawn faded, its n said (the sweeps, the benchmark).
FEW = 10

#: Okabe-Ito colours by name.
_OKABE_ITO = {
    "blue": "#0072B2",
    "orange": "#E69F00",
    "bluish green": "#009E73",
    "reddish purple": "#CC79A7",
    "sky blue": "#56B4E9",
    "vermillion": "#D55E00",
    "yellow": "#F0E442",
    "black": "#000000",
    "grey": "#999999",
}

#: One colour per algorithm (package name), the same in every figure.
ALGORITHM_COLORS = {
    "astar": _OKABE_ITO["blue"],
    "improved_astar": _OKABE_ITO["orange"],
    "modified_astar": _OKABE_ITO["bluish green"],
    "weighted_astar": _OKABE_ITO["reddish purple"],
    "jps": _OKABE_ITO["sky blue"],
    "theta_star": _OKABE_ITO["vermillion"],
    "lazy_theta_star": _OKABE_ITO["vermillion"],
    "dijkstra": _OKABE_ITO["black"],
    "bfs": "#555555",
    "greedy": _OKABE_ITO["grey"],
    "dstar_lite": _OKABE_ITO["vermillion"],
    "(all draws)": _OKABE_ITO["black"],
}

#: One marker per algorithm, so that a figure printed in grey still tells them apart.
ALGORITHM_MARKERS = {
    "astar": "o",
    "improved_astar": "s",
    "modified_astar": "^",
    "weighted_astar": "D",
    "jps": "v",
    "theta_star": "P",
    "lazy_theta_star": "X",
    "dijkstra": "x",
    "bfs": "+",
    "greedy": "*",
    "dstar_lite": "h",
    "(all draws)": "o",
}

#: How a figure names each algorithm: in words, with the thesis's section for its two.
ALGORITHM_NAMES = {
    "astar": "A*",
    "improved_astar": "improved A* (thesis §4.1)",
    "modified_astar": "modified A* (thesis §4.4)",
    "weighted_astar": "weighted A*",
    "jps": "JPS",
    "theta_star": "Theta*",
    "lazy_theta_star": "Lazy Theta*",
    "dijkstra": "Dijkstra",
    "bfs": "breadth-first search",
    "greedy": "greedy best-first",
    "dstar_lite": "D* Lite",
    "(all draws)": "all draws",
}

#: The order legends list algorithms in (and grouped bars stand in); others follow.
ALGORITHM_ORDER = ("astar", "improved_astar", "modified_astar", "weighted_astar", "jps",
                   "theta_star", "lazy_theta_star", "dijkstra", "bfs", "greedy",
                   "dstar_lite", "(all draws)")

#: How a figure names the conventions presets.
CONVENTIONS_NAMES = {"thesis": "THESIS", "movingai": "Moving AI"}

# A weighted A* labelled with its weight, as the notebooks do: "weighted_astar_w2",
# "weighted_astar_w1.5" (or "_w1_5").
_WEIGHTED = re.compile(r"^weighted_astar_w(\d+)(?:[._](\d+))?$")


def _base(name) -> str:
    """The package name behind a label (``"weighted_astar_w2"`` -> ``"weighted_astar"``)."""
    name = str(name)
    return "weighted_astar" if _WEIGHTED.match(name) else name


def algorithm_label(name) -> str:
    """The words a figure uses for an algorithm label.

    Parameters
    ----------
    name : str
        A package name (``"improved_astar"``), a weighted A* labelled with its weight
        (``"weighted_astar_w2"``, ``"weighted_astar_w1.5"``) or ``"(all draws)"``.

    Returns
    -------
    str
        E.g. ``"improved A* (thesis §4.1)"``, ``"weighted A* (w = 2)"``; a name that is not
        an algorithm's is returned with its underscores as spaces.
    """
    name = str(name)
    m = _WEIGHTED.match(name)
    if m:
        w = m.group(1) + (f".{m.group(2)}" if m.group(2) else "")
        return f"weighted A* (w = {w})"
    return ALGORITHM_NAMES.get(name, name.replace("_", " "))


def algorithm_color(name, default: str = _OKABE_ITO["grey"]) -> str:
    """The colour of an algorithm label (weighted A* of any weight share one)."""
    return ALGORITHM_COLORS.get(_base(name), default)


def algorithm_marker(name, default: str = "o") -> str:
    """The marker of an algorithm label."""
    return ALGORITHM_MARKERS.get(_base(name), default)


def algorithm_rank(name) -> int:
    """Position of an algorithm label in :data:`ALGORITHM_ORDER` (unknown ones last)."""
    base = _base(name)
    return ALGORITHM_ORDER.index(base) if base in ALGORITHM_ORDER else len(ALGORITHM_ORDER)


def conventions_label(name) -> str:
    """``"thesis"`` -> ``"THESIS"``, ``"movingai"`` -> ``"Moving AI"``; others unchanged."""
    return CONVENTIONS_NAMES.get(str(name), str(name))


@contextlib.contextmanager
def paper_style():
    """Draw inside the package's style (:data:`STYLE_FILE`); its settings are restored after
    (interactive mode, a setting of the session, stays as the code inside left it).

    Examples
    --------
    >>> import matplotlib.pyplot as plt
    >>> before = plt.rcParams["font.size"]
    >>> with paper_style():
    ...     inside = plt.rcParams["font.size"]
    >>> inside, plt.rcParams["font.size"] == before
    (8.0, True)
    """
    import matplotlib.pyplot as plt

    # Interactive mode is the session's, not the style's: a notebook's inline backend
    # turns it on as it loads, which can happen inside the first figure drawn here, and
    # restoring it to off on leaving would stop the notebook showing any later figure.
    with plt.style.context(STYLE_FILE):
        try:
            yield
        finally:
            interactive = plt.isinteractive()
    plt.interactive(interactive)


def styled(func):
    """Decorator: run a figure function inside :func:`paper_style`."""

    @functools.wraps(func)
    def wrapper(*args, **kwargs):
        with paper_style():
            return func(*args, **kwargs)

    return wrapper
