"""Helpers for the notebooks: fast mode, where outputs go, saving figures atomically.

``ASTAR_STUDY_FAST=1`` (set by ``make test``) shrinks every sweep so the notebooks run in
seconds under nbmake, and sends their outputs to the git-ignored ``reports/fast/``, so a
test run never overwrites the committed full-size results (``data/results/``) and figures
(``docs/figures/``).
"""

from __future__ import annotations

import os
import tempfile
from contextlib import contextmanager
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def fast_mode() -> bool:
    """True when ``ASTAR_STUDY_FAST`` is set to a non-empty value other than ``0``."""
    return os.environ.get("ASTAR_STUDY_FAST", "") not in ("", "0")


def results_dir() -> Path:
    """``data/results/`` (full runs) or ``reports/fast/results/`` (fast mode); created."""
    p = ROOT / "reports" / "fast" / "results" if fast_mode() else ROOT / "data" / "results"
    p.mkdir(parents=True, exist_ok=True)
    return p


def figures_dir() -> Path:
    """``docs/figures/`` (full runs) or ``reports/fast/figures/`` (fast mode); created."""
    p = ROOT / "reports" / "fast" / "figures" if fast_mode() else ROOT / "docs" / "figures"
    p.mkdir(parents=True, exist_ok=True)
    return p


def make_readable(path) -> None:
    """Give a ``tempfile.mkstemp`` file (owner-only) the usual umask permissions."""
    mask = os.umask(0)
    os.umask(mask)
    os.chmod(path, 0o666 & ~mask)


@contextmanager
def atomic_file(path, suffix: str = ".tmp"):
    """Yield a temporary file name beside ``path``; on success it is made readable
    (mkstemp makes it owner-only) and renamed onto ``path``, on any error removed. An
    interrupted run never leaves half a file."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=path.name + ".", suffix=suffix, dir=path.parent)
    os.close(fd)
    try:
        yield tmp
        make_readable(tmp)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def save_figure(fig, name: str, dpi: int = 130) -> Path:
    """Save a matplotlib figure as ``<figures_dir>/<name>.png`` atomically."""
    path = figures_dir() / f"{name}.png"
    with atomic_file(path, suffix=".tmp.png") as tmp:  # the suffix tells savefig the format
        fig.savefig(tmp, dpi=dpi, bbox_inches="tight")
    return path
