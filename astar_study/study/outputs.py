"""Where a study's outputs go, and writing them atomically.

Every writer takes the path it writes, and writes exactly there: a relative path is
relative to the current folder, as for :func:`open`. The package never picks a folder by
itself and refuses to write inside its own installed files. The notebooks pass the
repository's folders: their parameters cell calls ``ast.output_dirs(Path(".."))``, which
names ``data/results/`` and ``docs/figures/`` of the clone, or ``reports/fast/results/``
and ``reports/fast/figures/`` in fast mode.

``ASTAR_STUDY_FAST=1`` (set by ``make test``) shrinks every sweep so the notebooks run in
seconds under nbmake, and :func:`output_dirs` then sends their outputs to the git-ignored
``reports/fast/``, so a test run never overwrites the committed full-size results.

Examples
--------
::

    import astar_study as ast

    ast.write_results(df, "runs.csv")                # ./runs.csv
    out = ast.output_dirs("path/to/clone")           # OutputDirs(results=..., figures=...)
    ast.write_results(df, out.results / "runs.csv")  # path/to/clone/data/results/runs.csv
    ast.save_figure(fig, out.figures / "runs.png")   # path/to/clone/docs/figures/runs.png
"""

from __future__ import annotations

import os
import tempfile
from contextlib import contextmanager
from pathlib import Path
from typing import NamedTuple

from ..errors import AstarStudyError
from ..lazy import pd

__all__ = ["FAST_ENV", "OutputDirs", "fast_mode", "output_dirs", "write_results",
           "save_figure", "save_animation", "atomic_file"]

#: The environment variable of fast mode.
FAST_ENV = "ASTAR_STUDY_FAST"

#: The installed package's own folder, which no writer here writes into.
_PACKAGE_DIR = Path(__file__).resolve().parents[1]


def fast_mode() -> bool:
    """True when ``ASTAR_STUDY_FAST`` is set to a non-empty value other than ``0``."""
    return os.environ.get(FAST_ENV, "") not in ("", "0")


class OutputDirs(NamedTuple):
    """The two output folders of a study run (not created until something is written).

    Attributes
    ----------
    results : Path
        Tables (CSV), for :func:`write_results`.
    figures : Path
        Figures (PNG), for :func:`save_figure`.
    """

    results: Path
    figures: Path


def output_dirs(root, fast: bool | None = None) -> OutputDirs:
    """The output folders of a clone of the repository at ``root``.

    Parameters
    ----------
    root : str or path
        An existing folder, normally the repository's root (``Path("..")`` from
        ``notebooks/``).
    fast : bool, optional
        Fast mode; default :func:`fast_mode` (the ``ASTAR_STUDY_FAST`` variable).

    Returns
    -------
    OutputDirs
        ``root/data/results`` and ``root/docs/figures``; in fast mode
        ``root/reports/fast/results`` and ``root/reports/fast/figures``.

    Raises
    ------
    AstarStudyError
        If ``root`` is not an existing folder.
    """
    root = Path(root)
    if not root.is_dir():
        raise AstarStudyError(
            f"output_dirs: {str(root)!r} is not an existing folder; pass the repository's "
            "root (Path('..') from notebooks/) or another folder to write into"
        )
    fast = fast_mode() if fast is None else bool(fast)
    if fast:
        base = root / "reports" / "fast"
        return OutputDirs(base / "results", base / "figures")
    return OutputDirs(root / "data" / "results", root / "docs" / "figures")


def _target(path, suffixes, caller: str) -> Path:
    """``path`` as a Path, checked: its suffix is one of ``suffixes`` and it does not lie
    inside the installed package."""
    if not isinstance(path, (str, os.PathLike)):
        raise AstarStudyError(f"{caller}: path must be a str or path, got "
                              f"{type(path).__name__}")
    p = Path(path)
    if p.suffix.lower() not in suffixes:
        example = f"{p.name or 'results'}{suffixes[0]}"
        raise AstarStudyError(
            f"{caller}: {str(path)!r} does not end in {', '.join(suffixes)}; give the "
            f"file's full name (e.g. {example!r}, or output_dirs(root).results / "
            f"{example!r}): a path is written exactly where it says"
        )
    if p.resolve().is_relative_to(_PACKAGE_DIR):
        raise AstarStudyError(
            f"{caller}: {str(path)!r} lies inside the installed package ({_PACKAGE_DIR}); "
            "write outputs elsewhere, e.g. into the current folder"
        )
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
    interrupted run never leaves half a file. ``path``'s folder is created if missing."""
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


def write_results(df: pd.DataFrame, path) -> Path:
    """Write ``df`` as CSV (no index) to ``path``, atomically.

    Parameters
    ----------
    df : DataFrame
    path : str or path
        The file to write, ending in ``.csv``; relative to the current folder. Its folder
        is created if missing. A bare name such as ``"runs"`` is refused (it says neither
        where nor what), as is a path inside the installed package.

    Returns
    -------
    Path
        ``path``.

    Raises
    ------
    AstarStudyError
        If ``path`` does not end in ``.csv`` or lies inside the package.
    """
    path = _target(path, (".csv",), "write_results")
    with atomic_file(path) as tmp:
        df.to_csv(tmp, index=False)
    return path


def save_figure(fig, path, dpi: int = 200) -> Path:
    """Save a matplotlib figure to ``path``, atomically, in the format its suffix names.

    Parameters
    ----------
    fig : matplotlib Figure
    path : str or path
        The file to write, ending in a format matplotlib writes (``.png``, ``.pdf``,
        ``.svg``, ...); relative to the current folder. Its folder is created if
        missing. A bare name is refused, as is a path inside the installed package.
    dpi : int
        Resolution of raster formats; the default suits a paper (a page-wide figure of
        the package's style, 7 in, is 1400 px wide).

    Returns
    -------
    Path
        ``path``.

    Raises
    ------
    AstarStudyError
        If the suffix is not a format matplotlib writes, or ``path`` lies inside the
        package.
    """
    formats = tuple(sorted((f".{k}" for k in fig.canvas.get_supported_filetypes()),
                           key=lambda f: (f != ".png", f)))  # .png first, in the message
    path = _target(path, formats, "save_figure")
    with atomic_file(path, suffix=".tmp" + path.suffix) as tmp:
        fig.savefig(tmp, format=path.suffix[1:].lower(), dpi=dpi, bbox_inches="tight")
    return path


def save_animation(anim, path, fps: int = 8) -> Path:
    """Save a matplotlib animation as a GIF (Pillow's writer) to ``path``, atomically.

    Parameters
    ----------
    anim : matplotlib.animation.Animation
    path : str or path
        The file to write, ending in ``.gif``; a path inside the package is refused.
    fps : int
        Frames per second.

    Returns
    -------
    Path
        ``path``.

    Raises
    ------
    AstarStudyError
        If ``path`` does not end in ``.gif`` or lies inside the package.
    """
    from matplotlib.animation import PillowWriter

    path = _target(path, (".gif",), "save_animation")
    with atomic_file(path, suffix=".tmp.gif") as tmp:
        anim.save(tmp, writer=PillowWriter(fps=int(fps)))
    return path
