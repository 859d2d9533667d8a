"""``make reproduce``: execute every notebook with full parameters.

Executed copies (``.ipynb`` and ``.html``) go to the git-ignored ``reports/``; the
notebooks themselves write result tables to ``data/results/`` and key figures to
``docs/figures/``. Set ``ASTAR_STUDY_FAST=1`` for the small CI-sized run.
"""

from __future__ import annotations

import os
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
NOTEBOOKS = ROOT / "notebooks"
REPORTS = ROOT / "reports"


def quickstart() -> None:
    """The README's example: one search under each preset."""
    import numpy as np

    import astar_study as ast

    m = ast.random_grid((20, 20), 0.03, seed=1, start=(1, 7), goal=(19, 19), solvable=True)
    for algorithm in ("astar", "improved_astar", "modified_astar"):
        res = ast.search(m.grid, m.start, m.goal, algorithm, "thesis")
        print(f"{algorithm:15s} moves={res.moves:3d} expanded={res.expanded:4d} "
              f"generated={res.generated:4d}")
    opt = ast.search(m.grid, m.start, m.goal, "dijkstra", "movingai")
    print(f"optimal octile cost under MOVINGAI: {opt.cost:.4f} ({np.sum(m.grid)} obstacles)")


def main(argv: list[str] | None = None) -> int:
    notebooks = sorted(NOTEBOOKS.glob("[0-9]*.ipynb"))
    if not notebooks:
        print("No notebooks yet in notebooks/; running the quickstart example instead.")
        quickstart()
        return 0
    import nbformat
    from nbclient import NotebookClient
    from nbconvert import HTMLExporter

    REPORTS.mkdir(exist_ok=True)
    total = time.perf_counter()
    for path in notebooks:
        t0 = time.perf_counter()
        print(f"executing {path.name} ...", flush=True)
        nb = nbformat.read(path, as_version=4)
        NotebookClient(nb, timeout=1800, kernel_name="python3",
                       resources={"metadata": {"path": str(NOTEBOOKS)}}).execute()
        out = REPORTS / path.name
        tmp = out.with_suffix(".ipynb.tmp")
        nbformat.write(nb, tmp)
        os.replace(tmp, out)
        html, _ = HTMLExporter().from_notebook_node(nb)
        tmp = out.with_suffix(".html.tmp")
        tmp.write_text(html, encoding="utf-8")
        os.replace(tmp, out.with_suffix(".html"))
        print(f"  done in {time.perf_counter() - t0:.1f} s -> {out.relative_to(ROOT)}")
    print(f"all {len(notebooks)} notebooks in {time.perf_counter() - total:.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
