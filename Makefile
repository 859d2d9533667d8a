# The two commands of the README. Each creates .venv if missing and installs the package
# into it (editable) with the extras it needs; on a fresh machine with Python 3.10+ they
# are the whole set-up.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
# Numba's on-disk cache; CI points this at a throwaway directory (.ci/run).
export NUMBA_CACHE_DIR ?= $(CURDIR)/.numba_cache

.PHONY: test reproduce bench soak clean

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip

$(VENV)/.installed-test: pyproject.toml | $(BIN)/python
	$(BIN)/python -m pip install --quiet -e ".[dev,notebooks]"
	touch $@

$(VENV)/.installed-reproduce: pyproject.toml | $(BIN)/python
	$(BIN)/python -m pip install --quiet -e ".[notebooks]"
	touch $@

# Unit tests, then every notebook in fast mode under nbmake.
test: $(VENV)/.installed-test
	$(BIN)/python -m pytest -q
	ASTAR_STUDY_FAST=1 $(BIN)/python -m pytest -q --nbmake --nbmake-timeout=900 notebooks/

# The package's main job: every notebook with full parameters (see README).
reproduce: $(VENV)/.installed-reproduce
	$(BIN)/python -m astar_study.reproduce

clean:
	rm -rf $(VENV) .numba_cache reports .pytest_cache .hypothesis
