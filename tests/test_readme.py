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
