# The two commands of the README. Each creates .venv if missing and installs the package
# into it (editable) with the extras it needs; on a fresh machine with Python 3.10+ they
# are the whole set-up.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
# Numba's on-disk cache; CI points this at a throwaway directory (.ci/run).
export NUMBA_CACHE_DIR ?= $(CURDIR)/.numba_cache

.PHONY: test reproduce docs linkcheck bench soak clean numba-cache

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
	$(BIN)/python -m pip install --quiet -e ".[dev,notebooks,distributed,docs]"
	touch $@

$(VENV)/.installed-reproduce: pyproject.toml | $(BIN)/python
	$(BIN)/python -m pip install --quiet -e ".[notebooks]"
	touch $@

$(VENV)/.installed-docs: pyproject.toml | $(BIN)/python
	$(BIN)/python -m pip install --quiet -e ".[docs,notebooks]"
	touch $@

# Every notebook in fast mode under nbmake. Now and then the widget cell of
# 06_explorer.ipynb waits on a kernel reply that has already come, until the cell's
# timeout, and then passes (nbclient issue #312's pattern; the reply is seen only when the
# wait times out): 2 runs in 23 here, each taking exactly the timeout more, and one CI
# rehearsal sat 8 minutes under the old 900 s. So that notebook's metadata sets 60 s per
# cell (its cells take at most 3 s), every other cell gets 300 s (the slowest notebook
# takes 21 s in all with a warm cache), and the notebooks that failed run once more
# (--lf) before the step fails.
NBMAKE = ASTAR_STUDY_FAST=1 $(BIN)/python -m pytest -q --nbmake --nbmake-timeout=300 notebooks/

# The linter, the kernels compiled into the cache (in parallel processes: `astar-study
# warmup`), the unit tests, then the notebooks.
test: $(VENV)/.installed-test numba-cache
	$(BIN)/python -m ruff check .
	$(BIN)/astar-study warmup
	$(BIN)/python -m pytest -q
	$(NBMAKE) || { echo "== running the failed notebooks once more (see the Makefile) =="; \
		$(NBMAKE) --lf; }

# The package's main job: every notebook with full parameters (see README).
reproduce: $(VENV)/.installed-reproduce numba-cache
	$(BIN)/astar-study warmup
	$(BIN)/astar-study reproduce

# The documentation site, into docs/_build/html (open its index.html): the pages of docs/,
# the API reference from the docstrings, and the notebooks as `make reproduce` executed
# them. docs/stage_notebooks.py stages the executed copies into docs/notebooks/ and
# executes in fast mode, after saying so in one line, the notebooks that have no fresh
# copy; nothing fresh is executed again. Every Sphinx warning is an error.
SPHINX = $(BIN)/python -m sphinx -W --keep-going -q
docs: $(VENV)/.installed-docs numba-cache
	@$(BIN)/python docs/stage_notebooks.py
	$(SPHINX) -b html docs docs/_build/html
	@echo "docs: the site is in docs/_build/html/index.html"

# The site's links, after building it: every internal link and anchor of every page
# (docs/check_links.py), then Sphinx's linkcheck, which checks the external addresses only
# with LINKCHECK_EXTERNAL=1 (on a machine that reaches them); report in docs/_build/linkcheck.
linkcheck: docs
	$(BIN)/python docs/check_links.py docs/_build/html
	$(SPHINX) -b linkcheck docs docs/_build/linkcheck

# Speed against the peers (pyastar2d, python-pathfinding, networkx, scipy, scikit-image).
# Installs nothing itself: first `.venv/bin/pip install -e ".[bench]"`.
bench: numba-cache
	$(BIN)/python benchmarks/bench.py
	$(BIN)/python benchmarks/interleaved.py --costmap --sizes 256 1024 \
		--out data/results/costmap_interleaved.md

# Load test, not in the default run: a million queries through search_many.
soak: $(VENV)/.installed-test numba-cache
	$(BIN)/python -m pytest -q -m soak tests/

clean:
	rm -rf $(VENV) .numba_cache reports .pytest_cache .hypothesis \
		docs/_build docs/notebooks docs/generated docs/_generated
