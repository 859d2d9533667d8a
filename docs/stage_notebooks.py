"""Stage the executed notebooks into the documentation's source tree (``docs/notebooks/``).

``make docs`` runs this before Sphinx. For every ``notebooks/NN_*.ipynb`` of the clone it
takes the first of these that is fresh (newer than the notebook, or executed from the same
cells):

1. ``reports/NN_name.ipynb``, the copy ``make reproduce`` (``astar-study reproduce``)
   executed;
2. ``reports/fast/notebooks/NN_name.ipynb``, a fast-mode copy an earlier run of this
   script executed.

A notebook with neither is executed here in fast mode (``ASTAR_STUDY_FAST=1``, as
``make test`` runs it: small sweeps, outputs to ``reports/fast/``) into
``reports/fast/notebooks/``, after one line saying so; ``--no-execute`` stages it without
outputs instead, and ``--no-outputs`` stages every notebook as committed (no outputs; what
``tests/test_docs.py`` builds). So the site never re-executes what is fresh and always
builds. A page
made from a fast-mode run says so in a note under its title, since the notebooks' texts
quote the full run's numbers.

Staging also rewrites the notebooks' links to the documentation (``../docs/x.md`` from
``notebooks/``) to where the pages are in the site, drops progress bars, replaces the
outputs of interactive widgets (which need a kernel) by one line saying so, and removes
staged copies whose notebook is gone. A file is rewritten only when its content
changes, so that Sphinx rebuilds only what changed. Any failure is one line on stderr and
exit status 1.

Usage: ``python docs/stage_notebooks.py [--root CLONE] [--dest FOLDER] [--no-execute]
[--no-outputs]``.
"""

from __future__ import annotations

import argparse
import json
import os
import posixpath
import re
import sys
import time
from pathlib import Path

FAST_ENV = "ASTAR_STUDY_FAST"  # astar_study.study.outputs.FAST_ENV, without importing it
#: Where this script keeps its own fast-mode executions, under the clone.
FAST_COPIES = Path("reports", "fast", "notebooks")

FAST_NOTE = (
    "```{note}\n"
    "This page shows a **fast-mode** run of the notebook (`ASTAR_STUDY_FAST=1`: small "
    "sweeps, outputs to `reports/fast/`), so its tables and figures differ from the "
    "numbers its text quotes, which are from the full run. `make reproduce`, then "
    "`make docs`, puts the full run here.\n"
    "```"
)

WIDGET_MIME = "application/vnd.jupyter.widget-view+json"
WIDGET_NOTE = ("[interactive widgets: they need a live kernel; open this notebook in Jupyter "
               "to use them]\n")

#: Parts of widget model names that take input (sliders, menus, boxes, buttons).
CONTROLS = ("Slider", "Dropdown", "Text", "Checkbox", "Button", "Select", "Toggle", "Picker",
            "Play", "Combobox")

_LINK = re.compile(r"(\]\()([^)\s]+)(\))")


class StageError(Exception):
    """A failure reported in one line."""


def numbered_notebooks(root: Path) -> list[Path]:
    """``notebooks/NN_*.ipynb`` of the clone at ``root``, sorted (as ``make reproduce``
    runs them)."""
    return sorted((root / "notebooks").glob("[0-9][0-9]_*.ipynb"))


def _cell_sources(path: Path) -> list | None:
    try:
        nb = json.loads(path.read_text(encoding="utf-8"))
        return [(c.get("cell_type"), _source_text(c)) for c in nb.get("cells", [])]
    except (OSError, ValueError, AttributeError):
        return None


def is_fresh(copy: Path, source: Path) -> bool:
    """Whether ``copy`` is an execution of the notebook ``source`` as it is now: newer
    than it, or with the same cells (a checkout rewrites a notebook's time, not its
    cells)."""
    if not copy.is_file():
        return False
    if copy.stat().st_mtime >= source.stat().st_mtime:
        return True
    return _cell_sources(copy) == _cell_sources(source)


def executed_copy(root: Path, source: Path) -> Path | None:
    """The first fresh executed copy of ``source`` (see the module's docstring), or None."""
    for copy in (root / "reports" / source.name, root / FAST_COPIES / source.name):
        if is_fresh(copy, source):
            return copy
    return None


def is_fast(nb: dict) -> bool:
    """Whether an executed notebook ran in fast mode: what ``astar-study reproduce`` and
    this script record in its metadata; copies from before that record count as full."""
    return bool(nb.get("metadata", {}).get("astar_study", {}).get("fast", False))


def _rewrite_link(target: str) -> str:
    """A link written from ``notebooks/`` as seen from ``docs/notebooks/``: only links
    into ``docs/`` move; a page of the site keeps its anchor."""
    if re.match(r"^[a-z][a-z0-9+.-]*:|^#|^/", target, re.IGNORECASE):
        return target
    path, _, anchor = target.partition("#")
    in_repo = posixpath.normpath(posixpath.join("notebooks", path))
    if not in_repo.startswith("docs/"):
        return target
    moved = posixpath.relpath(in_repo, "docs/notebooks")
    return moved + ("#" + anchor if anchor else "")


def _source_text(cell: dict) -> str:
    src = cell.get("source", "")
    return "".join(src) if isinstance(src, list) else src


def _is_widget(output: dict) -> bool:
    return WIDGET_MIME in output.get("data", {})


def _widget_models(model_id: str, states: dict) -> set:
    """The model names of the widget ``model_id`` and its children, from the notebook's
    saved widget state (empty when the state was not saved)."""
    names, todo, seen = set(), [model_id], set()
    while todo:
        mid = todo.pop()
        if mid in seen or mid not in states:
            continue
        seen.add(mid)
        state = states[mid].get("state", {})
        names.add(state.get("_model_name", ""))
        todo += [c.removeprefix("IPY_MODEL_") for c in state.get("children", [])
                 if isinstance(c, str)]
    return names


def _is_progress_bar(output: dict, states: dict) -> bool:
    """A tqdm bar (a progress widget without controls): its text form shows its first
    state (``0%|``), never how the run went."""
    names = _widget_models(output["data"][WIDGET_MIME].get("model_id", ""), states)
    if names:
        return (any(n.endswith("ProgressModel") for n in names)
                and not any(k in n for n in names for k in CONTROLS))
    return bool(re.match(r"\s*\d+%\|", "".join(output["data"].get("text/plain", ""))))


def _without_widgets(outputs: list, states: dict) -> list:
    """``outputs`` without progress bars and with its other widget views replaced by one
    line: a static page has no kernel to run them, and their text form
    (``VBox(children=...``) says nothing."""
    outputs = [o for o in outputs if not (_is_widget(o) and _is_progress_bar(o, states))]
    if not any(_is_widget(o) for o in outputs):
        return outputs
    first = next(i for i, o in enumerate(outputs) if _is_widget(o))
    kept = [o for o in outputs if not _is_widget(o)]
    note = {"output_type": "stream", "name": "stdout", "text": WIDGET_NOTE}
    return kept[:first] + [note] + kept[first:]


def prepare(nb: dict, fast: bool) -> dict:
    """The notebook as the site shows it: links moved, widget views replaced by a line
    (see :func:`_without_widgets`), the fast-mode note added."""
    states = nb.get("metadata", {}).get("widgets", {}).get(
        "application/vnd.jupyter.widget-state+json", {}).get("state", {})
    cells = []
    for cell in nb.get("cells", []):
        if cell.get("cell_type") == "markdown":
            text = _LINK.sub(lambda m: m[1] + _rewrite_link(m[2]) + m[3], _source_text(cell))
            cell = {**cell, "source": text}
        elif cell.get("outputs"):
            cell = {**cell, "outputs": _without_widgets(cell["outputs"], states)}
        cells.append(cell)
    metadata = {k: v for k, v in nb.get("metadata", {}).items() if k != "widgets"}
    if fast:
        note = {"cell_type": "markdown", "metadata": {}, "source": FAST_NOTE}
        if (nb.get("nbformat"), nb.get("nbformat_minor", 0)) >= (4, 5):
            note["id"] = "astar-study-fast-mode-note"  # cell ids are required from 4.5 on
        first_md = next((i for i, c in enumerate(cells) if c.get("cell_type") == "markdown"),
                        None)
        cells.insert(0 if first_md is None else first_md + 1, note)
    return {**nb, "metadata": metadata, "cells": cells}


def _write_if_changed(path: Path, text: str) -> bool:
    if path.is_file() and path.read_text(encoding="utf-8") == text:
        return False
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(text, encoding="utf-8")
    os.replace(tmp, path)
    return True


_ANSI = re.compile(r"\x1b\[[0-9;]*m")


def _one_line(exc: BaseException) -> str:
    """``exc`` in one line; for a failed cell (nbclient's CellExecutionError, which has
    ``ename`` and ``evalue``) the cell's own exception."""
    if getattr(exc, "ename", None):
        inner = f"{exc.ename}: {exc.evalue}"
    else:
        lines = [ln.strip() for ln in _ANSI.sub("", str(exc)).splitlines() if ln.strip()]
        inner = lines[-1] if lines else ""
    return f"{type(exc).__name__}: {_ANSI.sub('', inner).splitlines()[0] if inner else ''}"


def execute_fast(root: Path, sources: list[Path]) -> None:
    """Execute ``sources`` in fast mode into ``reports/fast/notebooks/``."""
    try:
        from astar_study.study.reproduce import execute_notebook
    except ImportError as exc:
        raise StageError(f"cannot execute notebooks ({_one_line(exc)}); install the package "
                         "with its docs extra: pip install -e '.[docs]'") from None
    os.environ[FAST_ENV] = "1"  # the kernels inherit it: small sweeps, reports/fast/
    for source in sources:
        t0 = time.perf_counter()
        try:
            execute_notebook(source, root / FAST_COPIES, html=False, timeout=300,
                             quiet=True)
        except ImportError as exc:
            raise StageError(f"cannot execute notebooks ({_one_line(exc)}); install the "
                             "package with its docs extra: pip install -e '.[docs]'") from None
        except Exception as exc:  # noqa: BLE001 (any failure of a notebook is one line)
            raise StageError(f"executing {source.relative_to(root)} in fast mode failed: "
                             f"{_one_line(exc)}; `make test` runs the notebooks and shows "
                             "the failing cell") from None
        print(f"  {source.name} in {time.perf_counter() - t0:.0f} s", flush=True)


def stage(root: Path, dest: Path, execute: bool = True, outputs: bool = True) -> dict:
    """Stage every numbered notebook of the clone at ``root`` into ``dest``: with
    ``outputs``, its fresh executed copy (executed here in fast mode if there is none and
    ``execute``), else the notebook as committed.

    Returns
    -------
    dict
        Notebook name -> ``"full"``, ``"fast"`` or ``"no outputs"``: what its page shows.
    """
    sources = numbered_notebooks(root)
    if not sources:
        raise StageError(f"no notebooks/NN_*.ipynb under {root}; run this from a clone")
    copies = {s: executed_copy(root, s) if outputs else None for s in sources}
    missing = [s for s, copy in copies.items() if copy is None]
    if missing and execute and outputs:
        names = ", ".join(s.name[:2] for s in missing)
        print(f"docs: no fresh executed copy of notebook(s) {names} (run `make reproduce` "
              f"for the full run); executing them in fast mode into {FAST_COPIES}/",
              flush=True)
        execute_fast(root, missing)
        copies.update({s: executed_copy(root, s) for s in missing})
    dest.mkdir(parents=True, exist_ok=True)
    shown = {}
    for source, copy in copies.items():
        path = copy if copy is not None else source
        try:
            nb = json.loads(path.read_text(encoding="utf-8"))
        except (OSError, ValueError) as exc:
            raise StageError(f"{path}: not a readable notebook ({_one_line(exc)}); delete "
                             "it and run `make docs` again") from None
        fast = copy is not None and is_fast(nb)
        shown[source.name] = "no outputs" if copy is None else ("fast" if fast else "full")
        text = json.dumps(prepare(nb, fast), indent=1, ensure_ascii=False) + "\n"
        _write_if_changed(dest / source.name, text)
    for old in dest.glob("*.ipynb"):
        if old.name not in shown:
            old.unlink()
    return shown


def main(argv: list[str] | None = None) -> int:
    here = Path(__file__).resolve().parent
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--root", type=Path, default=here.parent,
                        help="the clone (default: the one holding this script)")
    parser.add_argument("--dest", type=Path, default=here / "notebooks",
                        help="where the staged copies go (default: docs/notebooks/)")
    parser.add_argument("--no-execute", action="store_true",
                        help="stage a notebook without a fresh executed copy without outputs")
    parser.add_argument("--no-outputs", action="store_true",
                        help="stage every notebook as committed, without outputs")
    args = parser.parse_args(argv)
    try:
        shown = stage(args.root.resolve(), args.dest, execute=not args.no_execute,
                      outputs=not args.no_outputs)
    except StageError as exc:
        print(f"docs: {exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("docs: interrupted", file=sys.stderr)
        return 130
    counts = {k: sum(v == k for v in shown.values()) for k in ("full", "fast", "no outputs")}
    print("docs: staged " + ", ".join(f"{n} {k}" for k, n in counts.items() if n)
          + f" notebook(s) into {args.dest}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
