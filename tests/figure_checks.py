"""Checks every figure of astar_study.viz must pass, read from the artists (no pixels):
drawn in the package's style, the global settings left alone, legends in words.

The style's sizes (8 pt axis labels, 7 pt legends) differ from matplotlib's defaults
(10 pt), so a figure drawn outside the style fails :func:`check_style`.
"""

from __future__ import annotations

import re
from contextlib import contextmanager

import matplotlib
import matplotlib.pyplot as plt

from astar_study.viz.style import STYLE_FILE

#: The style file's own settings, read independently of the package's code.
STYLE = matplotlib.rc_params_from_file(str(STYLE_FILE), use_default_template=False)

# a package name of an algorithm or option as code: a word with an underscore
_CODE = re.compile(r"[A-Za-z]_[A-Za-z]")


def legend_texts(fig) -> list[str]:
    """Every legend entry of the figure (figure legends and axes legends)."""
    legends = list(fig.legends) + [ax.get_legend() for ax in fig.axes if ax.get_legend()]
    return [t.get_text() for leg in legends for t in leg.get_texts()]


def check_legend_words(fig) -> list[str]:
    """The figure has a legend and no entry of it is a code name (no underscores)."""
    texts = legend_texts(fig)
    assert texts, "the figure has no legend"
    coded = [t for t in texts if "_" in t or _CODE.search(t)]
    assert not coded, f"legend entries in code, not words: {coded}"
    return texts


def check_style(fig) -> None:
    """Axis labels and legend texts have the style's sizes (matplotlib's default is
    10 pt for both)."""
    label_size = matplotlib.font_manager.FontProperties(size=STYLE["axes.labelsize"]) \
        .get_size_in_points()
    legend_size = matplotlib.font_manager.FontProperties(size=STYLE["legend.fontsize"]) \
        .get_size_in_points()
    labels = [lab for ax in fig.axes for lab in (ax.xaxis.label, ax.yaxis.label)
              if lab.get_text()]
    assert labels, "no axis label to check"
    assert {lab.get_fontsize() for lab in labels} == {label_size}
    legends = list(fig.legends) + [ax.get_legend() for ax in fig.axes if ax.get_legend()]
    for leg in legends:
        assert {t.get_fontsize() for t in leg.get_texts()} == {legend_size}


@contextmanager
def rc_unchanged():
    """The block leaves matplotlib's global settings as they were."""
    before = dict(matplotlib.rcParams)
    yield
    after = dict(matplotlib.rcParams)
    changed = {k for k in before if before[k] != after[k]}
    assert not changed, f"global rcParams changed: {sorted(changed)[:5]}"


def check_figure(make):
    """Draw ``make()`` (a callable returning a Figure) and run every check; returns the
    figure (closed by the tests' fixtures)."""
    with rc_unchanged():
        fig = make()
    if not isinstance(fig, matplotlib.figure.Figure):
        fig = fig.figure  # a function that returns an Axes
    check_style(fig)
    check_legend_words(fig)
    return fig


def tick_labels(ax, axis: str = "x") -> list[str]:
    ticks = ax.get_xticklabels() if axis == "x" else ax.get_yticklabels()
    return [t.get_text() for t in ticks]


def close(fig) -> None:
    plt.close(fig)
