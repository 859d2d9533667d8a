"""Shared test set-up: Hypothesis profiles, the helpers' import path, common strategies.

Profiles (select with ``HYPOTHESIS_PROFILE=name``; "ci" is the default):

- ``ci``: deadline off (the first call of a Numba kernel compiles it, about 10 s, once per
  process; a cached compile still takes a second to load), example counts sized so that
  these test files run in about 1.5 minutes on a 2-core machine (20 s of it compiling),
  derandomized so that CI is reproducible run to run.
- ``dev``: fewer examples, for a quick edit-test loop.
- ``thorough``: 10x the examples, randomized, for a soak by hand.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, settings
from hypothesis import strategies as st

# tests/ is not a package: make reference.py and invariants.py importable.
sys.path.insert(0, str(Path(__file__).resolve().parent))
# the peer benchmark lives beside the package, not in it (benchmarks/bench.py)
sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "benchmarks"))

import astar_study as ast  # noqa: E402
from reference import ALGORITHM_TABLE, CORNER_RULES  # noqa: E402

_common = dict(
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
    print_blob=True,
)
settings.register_profile("ci", max_examples=300, derandomize=True, **_common)
settings.register_profile("dev", max_examples=25, **_common)
settings.register_profile("thorough", max_examples=1000, **_common)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))

#: The algorithms of the best-first core (the literature ones - jps, theta_star, ... -
#: have their own kernels and tests).
CORE_ALGORITHMS = tuple(a for a in ast.ALGORITHMS if a in ALGORITHM_TABLE)
WEIGHTED = ("weighted_astar", "improved_astar", "modified_astar")
THESIS_VARIANTS = ("improved_astar", "modified_astar")

CONNECTIVITIES = (4, 8)
STEP_COSTS = ("unit", "octile")
HEURISTICS = ("manhattan", "euclidean", "octile", "chebyshev", "zero")
GOAL_TESTS = ("generate", "expand")
TIE_BREAKS = ("fifo", "lifo", "larger_g", "smaller_h")

#: Heuristics admissible *and consistent* for each (connectivity, step cost): never above
#: the cost of a single move, so A* with goal_test="expand" is optimal.
ADMISSIBLE = {
    (8, "octile"): ("octile", "euclidean", "chebyshev", "zero"),
    (8, "unit"): ("chebyshev", "zero"),
    (4, "unit"): ("manhattan", "octile", "euclidean", "chebyshev", "zero"),
    (4, "octile"): ("manhattan", "octile", "euclidean", "chebyshev", "zero"),
}


def make_grid(rows, cols, density, seed, start=None, goal=None):
    """A seeded random obstacle grid with start and goal made free.

    Start and goal default to two cells drawn from the same stream.
    """
    rng = np.random.default_rng(seed)
    grid = rng.random((rows, cols)) < density
    if start is None:
        start = (int(rng.integers(rows)), int(rng.integers(cols)))
    if goal is None:
        goal = (int(rng.integers(rows)), int(rng.integers(cols)))
    grid[start] = False
    grid[goal] = False
    return grid, tuple(start), tuple(goal)


@st.composite
def grid_cases(draw, max_side=32, max_density=0.6):
    """(grid, start, goal): size, density and seed drawn, so that failures shrink."""
    rows = draw(st.integers(1, max_side))
    cols = draw(st.integers(1, max_side))
    density = draw(st.sampled_from([0.0, 0.05, 0.1, 0.2, 0.3, 0.4, 0.5, max_density]))
    seed = draw(st.integers(0, 2**32 - 1))
    start = (draw(st.integers(0, rows - 1)), draw(st.integers(0, cols - 1)))
    goal = (draw(st.integers(0, rows - 1)), draw(st.integers(0, cols - 1)))
    return make_grid(rows, cols, density, seed, start, goal)


@st.composite
def conventions(draw, **fixed):
    """Any Conventions value; keyword arguments pin fields."""
    fields = dict(
        connectivity=st.sampled_from(CONNECTIVITIES),
        step_cost=st.sampled_from(STEP_COSTS),
        heuristic=st.sampled_from(HEURISTICS),
        corner_cutting=st.sampled_from(CORNER_RULES),
        goal_test=st.sampled_from(GOAL_TESTS),
        tie_break=st.sampled_from(TIE_BREAKS),
    )
    values = {k: (st.just(fixed[k]) if k in fixed else v) for k, v in fields.items()}
    return ast.Conventions(**{k: draw(v) for k, v in values.items()})


@st.composite
def admissible_conventions(draw):
    """Conventions under which A* and Dijkstra must return optimal costs."""
    connectivity = draw(st.sampled_from(CONNECTIVITIES))
    step_cost = draw(st.sampled_from(STEP_COSTS))
    heuristic = draw(st.sampled_from(ADMISSIBLE[(connectivity, step_cost)]))
    return draw(
        conventions(
            connectivity=connectivity, step_cost=step_cost, heuristic=heuristic, goal_test="expand"
        )
    )


@st.composite
def algorithm_options(draw, algorithm):
    """Keyword arguments of ``search`` valid for ``algorithm`` (the thesis's ambiguities)."""
    kw = {}
    if algorithm in WEIGHTED:
        kw["weight"] = draw(st.sampled_from([0.0, 0.5, 1.0, 1.5, 3.0]))
    kw["compare"] = draw(st.sampled_from(["g", "f"]))
    kw["reopen"] = draw(st.booleans())
    if algorithm in ("improved_astar", "modified_astar"):
        kw["parent_weight"] = draw(st.sampled_from([1.0, 0.0, 0.5, 2.0]))
    if algorithm == "modified_astar":
        kw["optimal_child"] = draw(st.sampled_from(["min_h", "min_f", "min_h_any"]))
        kw["penalty_on_update"] = draw(st.booleans())
        kw["penalty_scale"] = draw(st.sampled_from([0.0, 0.1, 1.0, 2.0]))
    return kw


@pytest.fixture(scope="session")
def warm_kernels():
    """Compile (or load) the kernels once before timing-sensitive tests."""
    ast.search(np.zeros((2, 2), bool), (0, 0), (1, 1), "astar", "thesis", trace=True)
    ast.search(np.zeros((2, 2), bool), (0, 0), (1, 1), "astar", "thesis")


@pytest.fixture(scope="session")
def example():
    """The thesis's worked example (§4.3): its grid, start and goal, 0-based."""
    return ast.paper.worked_example_grid()


@pytest.fixture(scope="session")
def example_result(example):
    """The worked example searched as the thesis does: previous improved A*, traced."""
    return ast.search(example["grid"], example["start"], example["goal"], "improved_astar",
                      "thesis", trace=True)
