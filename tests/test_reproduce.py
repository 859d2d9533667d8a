"""``astar-study reproduce`` finds the clone from the current folder, runs its notebooks
there, and outside a clone says in one line what it needs."""

import os
import subprocess
import sys
from pathlib import Path

import pytest

from astar_study.study import reproduce

REPO = Path(__file__).resolve().parents[1]


def cli(*args, cwd):
    env = {k: v for k, v in os.environ.items() if k != "ASTAR_STUDY_FAST"}  # a full run
    return subprocess.run([sys.executable, "-m", "astar_study", *args], capture_output=True,
                          text=True, env=env, cwd=cwd, timeout=600)


def _fake_clone(root: Path, cells=("print('hello')",)) -> Path:
    import nbformat

    (root / "notebooks").mkdir(parents=True)
    (root / "pyproject.toml").write_text("[project]\nname = 'x'\n")
    nb = nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell(c) for c in cells])
    nbformat.write(nb, root / "notebooks" / "01_tiny.ipynb")
    return root


def test_outside_a_clone_one_line_and_non_zero(tmp_path):
    r = cli("reproduce", cwd=tmp_path)
    assert r.returncode == reproduce.NOT_A_CHECKOUT != 0
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in r.stderr
    assert "run it from a clone of the repository" in lines[0]
    assert str(tmp_path) in lines[0]
    assert r.stdout == ""
    assert list(tmp_path.iterdir()) == []  # nothing written


def test_find_checkout(tmp_path):
    assert reproduce.find_checkout(REPO) == REPO
    assert reproduce.find_checkout(REPO / "notebooks") == REPO
    assert reproduce.find_checkout(tmp_path) is None
    (tmp_path / "pyproject.toml").write_text("")
    (tmp_path / "notebooks").mkdir()
    assert reproduce.find_checkout(tmp_path) is None  # no numbered notebook
    (tmp_path / "notebooks" / "01_a.ipynb").write_text("{}")
    (tmp_path / "deep" / "er").mkdir(parents=True)
    assert reproduce.find_checkout(tmp_path / "deep" / "er") == tmp_path


def test_runs_the_notebooks_of_the_clone_around_the_current_folder(tmp_path):
    pytest.importorskip("nbclient")
    pytest.importorskip("nbconvert")
    # the notebook runs in notebooks/, so ".." is the clone
    clone = _fake_clone(tmp_path / "clone", cells=[
        "from pathlib import Path\n"
        "assert Path.cwd().name == 'notebooks'\n"
        "Path('..', 'ran.txt').write_text('ok')"])
    (clone / "sub").mkdir()
    r = cli("reproduce", cwd=clone / "sub")
    assert r.returncode == 0, r.stderr
    assert "executing 01_tiny.ipynb" in r.stdout and "all 1 notebooks" in r.stdout
    assert (clone / "ran.txt").read_text() == "ok"
    assert (clone / "reports" / "01_tiny.ipynb").is_file()
    assert (clone / "reports" / "01_tiny.html").is_file()
    import nbformat

    executed = nbformat.read(clone / "reports" / "01_tiny.ipynb", as_version=4)
    assert executed.metadata["astar_study"] == {"fast": False}  # the mode it ran in
    assert sorted(p.name for p in (clone / "reports").iterdir()) == [
        "01_tiny.html", "01_tiny.ipynb"]  # no temporary file left
