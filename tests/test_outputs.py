"""Where outputs go: write_results and save_figure write exactly where their path says
(relative to the current folder), output_dirs names the repository's folders, and nothing
is ever written inside the package."""

import os
import subprocess
import sys
import textwrap
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import pandas as pd  # noqa: E402
import pytest  # noqa: E402

import astar_study as ast  # noqa: E402

PACKAGE = Path(ast.__file__).resolve().parent
DF = pd.DataFrame({"algorithm": ["astar", "jps"], "expanded": [12, 3]})


def _tree(root: Path) -> dict:
    """Every file under ``root`` with its size and modification time; ``__pycache__``
    (byte code, and Numba's cache when NUMBA_CACHE_DIR is unset) is left out."""
    return {p: (p.stat().st_size, p.stat().st_mtime_ns) for p in root.rglob("*")
            if p.is_file() and "__pycache__" not in p.parts}


@pytest.fixture
def figure():
    fig, ax = plt.subplots(figsize=(2, 2))
    ax.plot([0, 1], [1, 0])
    yield fig
    plt.close(fig)


def test_write_results_is_relative_to_the_current_folder(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    path = ast.write_results(DF, "runs.csv")
    assert path == Path("runs.csv")
    assert (tmp_path / "runs.csv").is_file()
    pd.testing.assert_frame_equal(pd.read_csv(tmp_path / "runs.csv"), DF)
    nested = ast.write_results(DF, Path("a") / "b" / "runs.csv")  # folders are created
    assert (tmp_path / nested).is_file()
    assert sorted(str(p.relative_to(tmp_path)) for p in tmp_path.rglob("*.csv")) == [
        os.path.join("a", "b", "runs.csv"), "runs.csv"]


@pytest.mark.parametrize("bad", ["runs", "runs.txt", "data/results/runs", "out/"])
def test_write_results_refuses_a_name_without_csv(tmp_path, monkeypatch, bad):
    monkeypatch.chdir(tmp_path)
    with pytest.raises(ast.AstarStudyError, match=r"does not end in \.csv.*full name"):
        ast.write_results(DF, bad)
    assert list(tmp_path.iterdir()) == []


def test_write_results_refuses_the_package(tmp_path):
    before = _tree(PACKAGE)
    for target in (PACKAGE / "runs.csv", PACKAGE / "study" / "data" / "paper" / "x.csv"):
        with pytest.raises(ast.AstarStudyError, match="inside the installed package"):
            ast.write_results(DF, target)
    assert _tree(PACKAGE) == before
    with pytest.raises(ast.AstarStudyError, match="str or path"):
        ast.write_results(DF, 42)


def test_save_figure_writes_the_format_of_its_suffix(tmp_path, monkeypatch, figure):
    monkeypatch.chdir(tmp_path)
    png = ast.save_figure(figure, "fig.png")
    pdf = ast.save_figure(figure, Path("sub") / "fig.pdf")
    assert (tmp_path / png).read_bytes().startswith(b"\x89PNG")
    assert (tmp_path / pdf).read_bytes().startswith(b"%PDF")
    with pytest.raises(ast.AstarStudyError, match=r"does not end in \.png"):
        ast.save_figure(figure, "fig")
    with pytest.raises(ast.AstarStudyError, match="does not end in"):
        ast.save_figure(figure, "fig.csv")
    with pytest.raises(ast.AstarStudyError, match="inside the installed package"):
        ast.save_figure(figure, PACKAGE / "fig.png")
    assert sorted(p.name for p in tmp_path.rglob("*") if p.is_file()) == ["fig.pdf", "fig.png"]


def test_output_dirs(tmp_path, monkeypatch):
    full = ast.output_dirs(tmp_path, fast=False)
    assert isinstance(full, ast.OutputDirs)
    assert full == (tmp_path / "data" / "results", tmp_path / "docs" / "figures")
    fast = ast.output_dirs(tmp_path, fast=True)
    assert fast.results == tmp_path / "reports" / "fast" / "results"
    assert fast.figures == tmp_path / "reports" / "fast" / "figures"
    assert list(tmp_path.iterdir()) == []  # naming a folder creates nothing
    monkeypatch.setenv("ASTAR_STUDY_FAST", "1")
    assert ast.output_dirs(tmp_path) == fast
    monkeypatch.setenv("ASTAR_STUDY_FAST", "0")
    assert ast.output_dirs(tmp_path) == full
    with pytest.raises(ast.AstarStudyError, match="not an existing folder"):
        ast.output_dirs(tmp_path / "missing")


def test_run_experiment_out_writes_there(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    m = ast.random_grid((8, 8), 0.1, seed=3, start=(0, 0), goal=(7, 7), solvable=True)
    df = ast.run_experiment([m], ["astar"], "thesis", timing=False, progress=False,
                            out="exp.csv")
    assert len(pd.read_csv(tmp_path / "exp.csv")) == len(df) == 1


def test_a_users_script_writes_where_it_says_and_never_into_the_package(tmp_path):
    """A script run from its own folder: every output lands there (or where its path
    says), the old bare-name call is refused, and the package's files are untouched."""
    script = tmp_path / "study.py"
    script.write_text(textwrap.dedent("""
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        import astar_study as ast

        m = ast.random_grid((10, 10), 0.1, seed=1, start=(0, 0), goal=(9, 9), solvable=True)
        df = ast.run_experiment([m], ["astar", "modified_astar"], "thesis", timing=False,
                                progress=False, out="runs.csv")
        ast.write_results(df, "tables/again.csv")
        fig, ax = plt.subplots()
        ax.plot([0, 1])
        ast.save_figure(fig, "figures/one.png")
        out = ast.output_dirs(".", fast=False)
        ast.write_results(df, out.results / "in_results.csv")
        try:
            ast.write_results(df, "fig46_counts")
        except ast.AstarStudyError as exc:
            print("refused:", exc)
    """))
    before = _tree(PACKAGE)
    env = dict(os.environ)
    env.pop("ASTAR_STUDY_FAST", None)
    r = subprocess.run([sys.executable, str(script)], cwd=tmp_path, capture_output=True,
                       text=True, env=env, timeout=600)
    assert r.returncode == 0, r.stderr
    assert "refused:" in r.stdout and "fig46_counts" in r.stdout
    written = sorted(str(p.relative_to(tmp_path)) for p in tmp_path.rglob("*")
                     if p.is_file() and p != script)
    assert written == sorted([os.path.join("data", "results", "in_results.csv"),
                              os.path.join("figures", "one.png"), "runs.csv",
                              os.path.join("tables", "again.csv")])
    assert _tree(PACKAGE) == before
