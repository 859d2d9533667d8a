"""``astar-study reproduce`` (what ``make reproduce`` runs): execute every notebook of a
clone of the repository with full parameters.

The clone is found from the current folder (it or one of its parents holds
``pyproject.toml`` beside a ``notebooks/`` folder of numbered notebooks), never from where
the package is installed. Each notebook runs with ``notebooks/`` as its working folder and
writes its result tables and figures where its parameters cell says (``data/results/`` and
``docs/figures/`` of the clone); the executed copies (``.ipynb`` and ``.html``) go to the
git-ignored ``reports/``. Set ``ASTAR_STUDY_FAST=1`` for the small CI-sized run. Each
executed copy records the mode it ran in (``metadata["astar_study"]["fast"]``), which the
documentation site shows (``docs/stage_notebooks.py``).
"""

from __future__ import annotations

import subprocess
import sys
import time
from pathlib import Path

from .outputs import atomic_file, fast_mode

#: Exit status outside a clone (the command line's status for unusable arguments).
NOT_A_CHECKOUT = 2


def notebooks_of(root) -> list[Path]:
    """The numbered notebooks (``notebooks/NN_*.ipynb``) of the clone at ``root``, sorted."""
    return sorted((Path(root) / "notebooks").glob("[0-9]*.ipynb"))


def find_checkout(start=None) -> Path | None:
    """The clone of the repository that holds ``start`` (default: the current folder).

    Returns
    -------
    Path or None
        The nearest of ``start`` and its parents that has a ``pyproject.toml`` beside a
        ``notebooks/`` folder with numbered notebooks; None when there is none.
    """
    here = (Path.cwd() if start is None else Path(start)).resolve()
    for folder in (here, *here.parents):
        if (folder / "pyproject.toml").is_file() and notebooks_of(folder):
            return folder
    return None


def execute_notebook(path: Path, out_dir: Path, html: bool = True,
                     timeout: int = 1800, quiet: bool = False) -> Path:
    """Execute the notebook at ``path`` in its own folder; write the executed copy to
    ``out_dir`` (same name; ``.html`` beside it when ``html``), atomically.

    ``timeout`` is per cell, in seconds; a notebook's ``metadata["execution"]["timeout"]``
    (as nbmake reads it) overrides it. ``quiet`` drops the kernel's own stderr (its
    start-up warnings; a failing cell is still raised, as nbclient's CellExecutionError).
    The copy's ``metadata["astar_study"]["fast"]`` records whether it ran in fast mode
    (:func:`~astar_study.study.outputs.fast_mode`). Returns the executed ``.ipynb``.
    """
    import nbformat
    from nbclient import NotebookClient

    nb = nbformat.read(path, as_version=4)
    timeout = nb.metadata.get("execution", {}).get("timeout", timeout)
    NotebookClient(nb, timeout=timeout, kernel_name="python3",
                   resources={"metadata": {"path": str(path.parent)}}).execute(
        **({"stderr": subprocess.DEVNULL} if quiet else {}))
    nb.metadata["astar_study"] = {"fast": fast_mode()}
    out_dir.mkdir(parents=True, exist_ok=True)
    out = out_dir / path.name
    with atomic_file(out) as tmp:
        nbformat.write(nb, tmp)
    if html:
        from nbconvert import HTMLExporter

        body, _ = HTMLExporter().from_notebook_node(nb)
        with atomic_file(out.with_suffix(".html")) as tmp:
            Path(tmp).write_text(body, encoding="utf-8")
    return out


def run_notebooks(root: Path) -> int:
    """Execute every notebook of the clone at ``root``; executed copies to ``reports/``."""
    notebooks = notebooks_of(root)
    reports = root / "reports"
    total = time.perf_counter()
    for path in notebooks:
        t0 = time.perf_counter()
        print(f"executing {path.name} ...", flush=True)
        out = execute_notebook(path, reports)
        print(f"  done in {time.perf_counter() - t0:.1f} s -> {out.relative_to(root)}")
    print(f"all {len(notebooks)} notebooks in {time.perf_counter() - total:.1f} s")
    return 0


def main(argv: list[str] | None = None) -> int:
    """Run the notebooks of the clone around the current folder; outside a clone, print
    one line saying what is needed and return :data:`NOT_A_CHECKOUT`."""
    root = find_checkout()
    if root is None:
        print(f"astar-study reproduce: run it from a clone of the repository (a folder with "
              f"pyproject.toml and notebooks/, or one inside it); {Path.cwd()} is not in one",
              file=sys.stderr)
        return NOT_A_CHECKOUT
    return run_notebooks(root)


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
