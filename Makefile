# The two commands of the README. Each creates .venv if missing and installs the package
# into it (editable) with the extras it needs; on a fresh machine with Python 3.10+ they
# are the whole set-up.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
# Numba's on-disk cache; CI points this at a throwaway directory (.ci/run).
export NUMBA_CACHE_DIR ?= $(CURDIR)/.numba_cache

.PHONY: test reproduce bench soak clean numba-cache

# Numba's cache keys a function on its own file only, so a kernel in jps.py that inlines
# helpers of kernels.py would keep a stale copy after kernels.py changes: drop the whole
# cache whenever any package source is newer than it.
numba-cache:
	@stamp="$(NUMBA_CACHE_DIR)/.stamp"; \
	if [ ! -f "$$stamp" ] || [ -n "$$(find astar_study -name '*.py' -newer "$$stamp")" ]; then \
		rm -rf "$(NUMBA_CACHE_DIR)"; mkdir -p "$(NUMBA_CACHE_DIR)"; touch "$$stamp"; fi

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip

$(VENV)/.installed-test: pyproject.toml | $(BIN)/python
	$(BIN)/python -m pip install --quiet -e ".[dev,notebooks,distributed]"
	touch $@

$(VENV)/.installed-reproduce: pyproject.toml | $(BIN)/python
	$(BIN)/python -m pip install --quiet -e ".[notebooks]"
	touch $@

# Unit tests, then every notebook in fast mode under nbmake.
test: $(VENV)/.installed-test numba-cache
	$(BIN)/python -m pytest -q
	ASTAR_STUDY_FAST=1 $(BIN)/python -m pytest -q --nbmake --nbmake-timeout=900 notebooks/

# The package's main job: every notebook with full parameters (see README).
reproduce: $(VENV)/.installed-reproduce numba-cache
	$(BIN)/python -m astar_study.reproduce

# Speed against the peers (pyastar2d, python-pathfinding, networkx, scipy, scikit-image).
# Installs nothing itself: first `.venv/bin/pip install -e ".[bench]"`.
bench: numba-cache
	$(BIN)/python -m astar_study.bench

# Load test, not in the default run: a million queries through search_many.
soak: $(VENV)/.installed-test numba-cache
	$(BIN)/python -m pytest -q -m soak tests/

clean:
	rm -rf $(VENV) .numba_cache reports .pytest_cache .hypothesis
