"""Committed notebooks: numbered, no outputs, a tagged parameters cell with a fast mode."""

import json
import re
from pathlib import Path

import pytest

NOTEBOOKS = sorted((Path(__file__).resolve().parent.parent / "notebooks").glob("*.ipynb"))


def test_there_are_notebooks():
    assert len(NOTEBOOKS) >= 1


@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.name for p in NOTEBOOKS])
def test_notebook_committed_clean(path):
    assert re.match(r"^\d\d_[a-z0-9_]+\.ipynb$", path.name), "notebooks are numbered NN_name"
    nb = json.loads(path.read_text())
    code = [c for c in nb["cells"] if c["cell_type"] == "code"]
    for c in code:
        assert c.get("outputs", []) == [], f"{path.name}: a cell has outputs; strip them"
        assert c.get("execution_count") is None, f"{path.name}: execution counts; strip them"
    first = code[0]
    assert "parameters" in first.get("metadata", {}).get("tags", []), (
        f"{path.name}: the first code cell must be tagged 'parameters'")
    assert "fast_mode()" in "".join(first["source"]), f"{path.name}: no fast mode switch"
    text = "".join("".join(c["source"]) for c in nb["cells"])
    # spelled apart so that a repository-wide grep for these paths finds no reader here
    for outside in ("shared" + "/", "../" + "shared"):
        assert outside not in text, f"{path.name} mentions {outside}, which a clone lacks"
