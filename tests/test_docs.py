"""The documentation site: the staging of the executed notebooks (docs/stage_notebooks.py),
the internal link check (docs/check_links.py), and one whole build with ``-W``.

The build runs on a copy of docs/ in a temporary folder, with the committed notebooks
staged without outputs plus one executed stub (its outputs and the fast-mode note must
reach its page), so it needs no executed notebook and takes about half a minute.
"""

from __future__ import annotations

import importlib.util
import json
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
DOCS = REPO / "docs"


def _load(name: str):
    spec = importlib.util.spec_from_file_location(name, DOCS / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


stage_nb = _load("stage_notebooks")
check_links = _load("check_links")

# A one-pixel PNG, as a notebook stores an image output.
PNG = ("iVBORw0KGgoAAAANSUhEUgAAAAEAAAABCAYAAAAfFcSJAAAADUlEQVR42mP8z8BQDwAEhQGAhKmMIQAAAABJ"
       "RU5ErkJggg==")


def _notebook(cells, executed=False, fast=None) -> dict:
    nb = {"nbformat": 4, "nbformat_minor": 5, "metadata": {"kernelspec": {
        "name": "python3", "display_name": "Python 3", "language": "python"}}, "cells": []}
    for i, (kind, source) in enumerate(cells):
        cell = {"cell_type": kind, "id": f"c{i}", "metadata": {}, "source": source}
        if kind == "code":
            cell.update(execution_count=None, outputs=[])
        nb["cells"].append(cell)
    if executed:
        for cell in nb["cells"]:
            if cell["cell_type"] == "code":
                cell["execution_count"] = 1
                cell["outputs"] = [
                    {"output_type": "stream", "name": "stdout",
                     "text": "printed by the executed copy\n"},
                    {"output_type": "display_data", "metadata": {},
                     "data": {"image/png": PNG, "text/plain": "<Figure>"}},
                ]
    if fast is not None:
        nb["metadata"]["astar_study"] = {"fast": fast}
    return nb


STUB = [("markdown", "# 99. A stub notebook\n\nIts text, [a page](../docs/conventions.md)."),
        ("code", "print('printed by the executed copy')")]


def _write(path: Path, nb: dict) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(nb))
    return path


def _clone(root: Path, cells=STUB, name="99_stub.ipynb") -> Path:
    _write(root / "notebooks" / name, _notebook(cells))
    return root


def _age(path: Path, seconds: float) -> None:
    t = path.stat().st_mtime - seconds
    os.utime(path, (t, t))


# --- staging --------------------------------------------------------------------------

def test_picks_the_reproduce_copy_then_the_fast_copy_then_none(tmp_path):
    root = _clone(tmp_path)
    source = root / "notebooks" / "99_stub.ipynb"
    assert stage_nb.executed_copy(root, source) is None
    fast = _write(root / "reports" / "fast" / "notebooks" / source.name,
                  _notebook(STUB, executed=True, fast=True))
    assert stage_nb.executed_copy(root, source) == fast
    full = _write(root / "reports" / source.name, _notebook(STUB, executed=True, fast=False))
    assert stage_nb.executed_copy(root, source) == full


def test_a_copy_of_other_cells_older_than_the_notebook_is_stale(tmp_path):
    root = _clone(tmp_path)
    source = root / "notebooks" / "99_stub.ipynb"
    other = [("markdown", "# 99. A stub notebook"), ("code", "print('an older version')")]
    copy = _write(root / "reports" / source.name, _notebook(other, executed=True))
    _age(copy, 60)
    assert stage_nb.executed_copy(root, source) is None
    # the same cells, older (a checkout rewrote the notebook's time): fresh
    copy = _write(root / "reports" / source.name, _notebook(STUB, executed=True))
    _age(copy, 60)
    assert stage_nb.executed_copy(root, source) == copy
    # other cells but newer than the notebook (executed after its last edit): fresh
    copy = _write(root / "reports" / source.name, _notebook(other, executed=True))
    _age(source, 60)
    assert stage_nb.executed_copy(root, source) == copy


def test_stage_marks_fast_copies_moves_links_and_drops_old_pages(tmp_path):
    root = _clone(tmp_path)
    _clone(root, cells=[("markdown", "# 01. Another"), ("code", "1")], name="01_other.ipynb")
    _write(root / "reports" / "99_stub.ipynb", _notebook(STUB, executed=True, fast=True))
    _write(root / "reports" / "01_other.ipynb", _notebook(
        [("markdown", "# 01. Another"), ("code", "1")], executed=True))  # no mode: full
    dest = tmp_path / "site" / "notebooks"
    _write(dest / "42_removed.ipynb", _notebook(STUB))
    shown = stage_nb.stage(root, dest, execute=False)
    assert shown == {"01_other.ipynb": "full", "99_stub.ipynb": "fast"}
    assert sorted(p.name for p in dest.iterdir()) == ["01_other.ipynb", "99_stub.ipynb"]
    stub = json.loads((dest / "99_stub.ipynb").read_text())
    kinds = [c["cell_type"] for c in stub["cells"]]
    assert kinds == ["markdown", "markdown", "code"]  # the note right under the title cell
    assert "fast-mode" in stub["cells"][1]["source"]
    assert "](../conventions.md)" in stub["cells"][0]["source"]  # from docs/notebooks/
    assert stub["cells"][2]["outputs"][0]["text"] == "printed by the executed copy\n"
    other = json.loads((dest / "01_other.ipynb").read_text())
    assert not any("fast-mode" in stage_nb._source_text(c) for c in other["cells"])
    # nothing changed: nothing is rewritten (Sphinx rebuilds by file time)
    before = (dest / "99_stub.ipynb").stat().st_mtime_ns
    stage_nb.stage(root, dest, execute=False)
    assert (dest / "99_stub.ipynb").stat().st_mtime_ns == before


def test_no_outputs_stages_the_committed_notebooks(tmp_path):
    root = _clone(tmp_path)
    _write(root / "reports" / "99_stub.ipynb", _notebook(STUB, executed=True))
    dest = tmp_path / "dest"
    assert stage_nb.stage(root, dest, outputs=False) == {"99_stub.ipynb": "no outputs"}
    staged = json.loads((dest / "99_stub.ipynb").read_text())
    assert all(c.get("outputs", []) == [] for c in staged["cells"])


@pytest.mark.parametrize("target, expected", [
    ("../docs/thesis_reading.md#ambiguities", "../thesis_reading.md#ambiguities"),
    ("../docs/figures/x.png", "../figures/x.png"),
    ("../astar_study/study/data/paper/README.md", "../astar_study/study/data/paper/README.md"),
    ("https://example.org/a.md", "https://example.org/a.md"),
    ("#a-heading", "#a-heading"),
    ("02_figures.ipynb", "02_figures.ipynb"),
])
def test_links_into_docs_move_with_the_notebook(target, expected):
    assert stage_nb._rewrite_link(target) == expected


def test_progress_bars_go_controls_become_one_line():
    def view(model_id, text):
        return {"output_type": "display_data", "metadata": {}, "data": {
            "application/vnd.jupyter.widget-view+json": {"model_id": model_id},
            "text/plain": text}}

    def model(name, children=()):
        return {"model_name": name, "state": {"_model_name": name,
                                              "children": [f"IPY_MODEL_{c}" for c in children]}}

    states = {"bar": model("HBoxModel", ["html", "progress"]), "html": model("HTMLModel"),
              "progress": model("FloatProgressModel"),
              "ui": model("VBoxModel", ["row"]), "row": model("HBoxModel", ["slider"]),
              "slider": model("IntSliderModel")}
    nb = _notebook([("code", "run()")])
    nb["cells"][0]["outputs"] = [view("bar", "  0%|   | 0/1400"), view("ui", "VBox(...)")]
    nb["metadata"]["widgets"] = {"application/vnd.jupyter.widget-state+json": {
        "state": states}}
    assert [o.get("text") for o in stage_nb.prepare(nb, False)["cells"][0]["outputs"]] == [
        stage_nb.WIDGET_NOTE]
    del nb["metadata"]["widgets"]  # no saved state: tqdm's text form tells a bar
    assert [o.get("text") for o in stage_nb.prepare(nb, False)["cells"][0]["outputs"]] == [
        stage_nb.WIDGET_NOTE]
    nb["cells"][0]["outputs"] = [view("bar", "  0%|   | 0/1400")]
    assert stage_nb.prepare(nb, False)["cells"][0]["outputs"] == []


def test_widget_views_become_one_line():
    widget = {"output_type": "display_data", "metadata": {}, "data": {
        "application/vnd.jupyter.widget-view+json": {"model_id": "x"},
        "text/plain": "VBox(children=(...))"}}
    text = {"output_type": "stream", "name": "stdout", "text": "after\n"}
    nb = _notebook([("code", "ui")])
    nb["cells"][0]["outputs"] = [widget, dict(widget), text]
    nb["metadata"]["widgets"] = {"state": {}}
    shown = stage_nb.prepare(nb, fast=False)
    outputs = shown["cells"][0]["outputs"]
    assert [o.get("text") for o in outputs] == [stage_nb.WIDGET_NOTE, "after\n"]
    assert "widgets" not in shown["metadata"]


def test_a_failing_notebook_is_one_line_and_exit_1(tmp_path):
    pytest.importorskip("nbclient")
    pytest.importorskip("ipykernel")
    root = _clone(tmp_path, cells=[("markdown", "# 99. Broken"),
                                   ("code", "raise ValueError('the stub fails here')")])
    (root / "pyproject.toml").write_text("[project]\nname = 'x'\n")
    env = {**os.environ, "PYTHONPATH": str(REPO)}
    r = subprocess.run([sys.executable, str(DOCS / "stage_notebooks.py"), "--root", str(root),
                        "--dest", str(tmp_path / "dest")], capture_output=True, text=True,
                       env=env, timeout=300)
    assert r.returncode == 1
    errors = [ln for ln in r.stderr.splitlines() if ln.startswith("docs:")]
    assert errors == [
        "docs: executing notebooks/99_stub.ipynb in fast mode failed: CellExecutionError: "
        "ValueError: the stub fails here; `make test` runs the notebooks and shows the "
        "failing cell"], r.stderr
    assert "Traceback" not in r.stderr
    assert "executing them in fast mode" in r.stdout  # the one line saying what it does
    assert not (tmp_path / "dest").exists()  # nothing staged
    assert list((root / "reports" / "fast" / "notebooks").glob("*")) == []  # no partial copy


def test_outside_a_clone_one_line(tmp_path):
    r = subprocess.run([sys.executable, str(DOCS / "stage_notebooks.py"), "--root",
                        str(tmp_path)], capture_output=True, text=True, timeout=60)
    assert r.returncode == 1
    assert r.stderr.strip().splitlines() == [
        f"docs: no notebooks/NN_*.ipynb under {tmp_path}; run this from a clone"]


# --- the link check -------------------------------------------------------------------

def test_check_links_finds_missing_files_and_anchors(tmp_path):
    (tmp_path / "sub").mkdir()
    (tmp_path / "index.html").write_text(
        '<h1 id="top">t</h1><a href="sub/page.html#here">ok</a> <a href="#top">ok</a>'
        '<a href="https://example.org/x">external</a> <img src="missing.png">'
        '<a href="sub/page.html#gone">bad anchor</a> <a href="nowhere.html">bad</a>')
    (tmp_path / "sub" / "page.html").write_text('<p id="here"></p><a href="../index.html">up'
                                                '</a><a href="../../out.html">out</a>')
    problems = check_links.broken_links(tmp_path)
    assert [p.split(": ", 1)[1] for p in problems] == [
        "missing.png: no such file",
        "sub/page.html#gone: no anchor #gone in sub/page.html",
        "nowhere.html: no such file",
        "../../out.html: points outside the site",
    ]


# --- the whole site -------------------------------------------------------------------

def _copy_sources(dest: Path) -> Path:
    """docs/ without its build products, and the repository files its pages include."""
    ignore = shutil.ignore_patterns("_build", "notebooks", "generated", "_generated",
                                    "__pycache__")
    shutil.copytree(DOCS, dest / "docs", ignore=ignore)
    for page in DOCS.glob("*.md"):
        for included in re.findall(r"```\{include\}\s+(\.\./\S+)", page.read_text()):
            target = (dest / "docs" / included).resolve()
            target.parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2((DOCS / included).resolve(), target)
    return dest / "docs"


@pytest.mark.slow
def test_the_site_builds_without_a_warning(tmp_path):
    for module in ("sphinx", "myst_nb", "numpydoc", "pydata_sphinx_theme"):
        pytest.importorskip(module, reason="the docs extra is not installed: "
                                           "pip install -e '.[docs]'")
    src = _copy_sources(tmp_path / "src")
    # the committed notebooks without outputs, and a stub with an executed fast-mode copy
    clone = tmp_path / "clone"
    shutil.copytree(REPO / "notebooks", clone / "notebooks",
                    ignore=shutil.ignore_patterns(".ipynb_checkpoints"))
    _clone(clone)
    _write(clone / "reports" / "99_stub.ipynb", _notebook(STUB, executed=True, fast=True))
    shown = stage_nb.stage(clone, src / "notebooks", execute=False)
    committed = sorted(p.name for p in stage_nb.numbered_notebooks(REPO))
    assert shown == {**dict.fromkeys(committed, "no outputs"), "99_stub.ipynb": "fast"}

    out = tmp_path / "html"
    env = {**os.environ, "PYTHONPATH": str(REPO)}
    r = subprocess.run([sys.executable, "-m", "sphinx", "-W", "--keep-going", "-q", "-b",
                        "html", "-d", str(tmp_path / "doctrees"), str(src), str(out)],
                       capture_output=True, text=True, env=env, timeout=600)
    assert r.returncode == 0, r.stderr[-3000:]
    assert r.stderr.strip() == "" or "WARNING" not in r.stderr, r.stderr[-3000:]

    for name in committed:  # a page per notebook, with its title
        page = out / "notebooks" / name.replace(".ipynb", ".html")
        assert page.is_file(), name
    stub = (out / "notebooks" / "99_stub.html").read_text()
    assert re.search(r'class="cell_output.*?printed by the executed copy', stub, re.S)
    assert "<img" in stub and "fast-mode" in stub
    import astar_study as ast

    algorithms = (out / "algorithms.html").read_text()
    rows = re.findall(r'<tr class="row-(?:odd|even)"><td><p><code[^>]*><span class="pre">'
                      r'(\w+)</span>', algorithms)
    assert rows == list(ast.ALGORITHMS)  # the generated table: every algorithm, in order
    api = (out / "api.html").read_text()
    for name in ("search", "search_many", "time_query", "Conventions", "SearchResult",
                 "BatchResult", "read_map", "read_scen", "read_ros_map", "read_image_map",
                 "random_grid", "run_experiment", "run_scenarios", "inflate", "clearance"):
        assert (out / "generated" / f"astar_study.{name}.html").is_file(), name
        assert f'href="generated/astar_study.{name}.html' in api, name
    for module in ("study.chapter5", "study.sweeps", "study.audit", "viz", "viz.style"):
        assert (out / "generated" / f"astar_study.{module}.html").is_file(), module
    assert check_links.broken_links(out) == []
    # no page shows where the package was built from (a path's value, say)
    assert [p.name for p in out.rglob("*.html") if str(REPO) in p.read_text()] == []
