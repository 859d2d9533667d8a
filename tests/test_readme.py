"""The README's Python examples run as printed (the cluster one needs a scheduler: only the
names it uses are checked)."""

from __future__ import annotations

import inspect
import re
from pathlib import Path

import astar_study as ast

README = Path(__file__).resolve().parents[1] / "README.md"
TEXT = README.read_text(encoding="utf-8")
BLOCKS = re.findall(r"```python\n(.*?)```", TEXT, re.S)
#: A python block followed by "prints" and a text block: the output the README promises.
PRINTED = re.findall(r"```python\n(.*?)```\s*prints\s*```text\n(.*?)```", TEXT, re.S)


def test_readme_has_the_examples():
    assert len(BLOCKS) >= 2
    assert any("dask.distributed" in b for b in BLOCKS)


def test_local_examples_run(capsys):
    for block in BLOCKS:
        if "dask" in block:
            continue
        exec(compile(block, str(README), "exec"), {})
    capsys.readouterr()


def test_printed_output_is_what_the_examples_print(capsys):
    assert PRINTED, "the quickstart's printed output is missing from the README"
    for code, printed in PRINTED:
        exec(compile(code, str(README), "exec"), {})
        out = capsys.readouterr().out
        assert [line.rstrip() for line in out.splitlines()] == \
            [line.rstrip() for line in printed.splitlines()]


def test_cluster_example_names_exist():
    block = next(b for b in BLOCKS if "dask" in b)
    assert "executor=client.get_executor()" in block
    assert "executor" in inspect.signature(ast.run_experiment).parameters


# --- what the README shows and links ----------------------------------------------------

REPO = README.parent
#: The figure the README shows for each notebook (its strongest result), by number.
NOTEBOOK_FIGURES = {
    "01": "worked_example_steps.png", "02": "fig46_47_traversed.png",
    "03": "chapter5_traversed.png", "04": "density_sweep_conventions.png",
    "05": "audit_fit.png", "06": "explorer_default.png", "07": "movingai_benchmark.png",
    "08": "robot_depot_routes.png", "09": "replanning_random.png",
}


def test_readme_stays_short():
    assert len(TEXT.splitlines()) <= 250, "the longer texts go to docs/ (the site)"


def test_readme_embeds_a_figure_of_every_notebook_and_links_its_page():
    notebooks = sorted(p.stem for p in (REPO / "notebooks").glob("[0-9][0-9]_*.ipynb"))
    assert sorted(NOTEBOOK_FIGURES) == [n[:2] for n in notebooks], \
        "a new notebook needs its figure in the README (and here)"
    embedded = re.findall(r"!\[[^\]]+\]\((docs/figures/[^)]+)\)", TEXT)
    for name in NOTEBOOK_FIGURES.values():
        assert f"docs/figures/{name}" in embedded, name
    for path in embedded:
        assert (REPO / path).is_file(), path
    for stem in notebooks:  # the notebook and its page on the site
        assert f"(notebooks/{stem}.ipynb)" in TEXT, stem
        assert f"(docs/_build/html/notebooks/{stem}.html)" in TEXT, stem
