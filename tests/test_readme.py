"""The README's Python examples run as printed (the cluster one needs a scheduler: only the
names it uses are checked)."""

from __future__ import annotations

import inspect
import re
from pathlib import Path

import astar_study as ast

README = Path(__file__).resolve().parents[1] / "README.md"
BLOCKS = re.findall(r"```python\n(.*?)```", README.read_text(encoding="utf-8"), re.S)


def test_readme_has_the_examples():
    assert len(BLOCKS) >= 2
    assert any("dask.distributed" in b for b in BLOCKS)


def test_local_examples_run(capsys):
    for block in BLOCKS:
        if "dask" in block:
            continue
        exec(compile(block, str(README), "exec"), {})
    out = capsys.readouterr().out
    assert "astar True" in out  # the quickstart's first line of output


def test_cluster_example_names_exist():
    block = next(b for b in BLOCKS if "dask" in b)
    assert "executor=client.get_executor()" in block
    assert "executor" in inspect.signature(ast.run_experiment).parameters
