"""ast.warmup and `astar-study warmup`: every kernel's first calls, in processes of their own."""

from __future__ import annotations

import importlib

import pytest

import astar_study as ast
from astar_study import cli

W = importlib.import_module("astar_study.warmup")  # (ast.warmup is the function)


def test_every_kernels_calls_run_as_the_package_is():
    """The code warmup runs for each kernel is valid against the package as it is (run
    here in-process: `make test` warmed these up first, so they load from the cache)."""
    assert set(W.KERNELS) >= {"astar", "rules", "rules_costs", "rules_mean", "astar_heap",
                              "traced", "costs", "search_many", "time_query", "jps", "theta",
                              "replanning", "navigate", "smooth", "plain"}
    scope: dict = {}
    exec(W.kernel_code(list(W.KERNELS)), scope)
    # the prelude's grid is what every call searched: one obstacle, the corners free
    assert scope["g"].sum() == 1 and not scope["g"][0, 0] and not scope["g"][7, 7]


def test_warmup_runs_each_kernel_in_a_process_and_prints_a_line(monkeypatch, capsys):
    """Two cheap kernels: a line per kernel, then the final check, and their times."""
    monkeypatch.setattr(W, "KERNELS", {
        "plain": W.KERNELS["plain"],
        "probe": ("a probe", "assert g[3, 4] and ast.search(g, (0, 0), (0, 1)).found"),
    })
    times = ast.warmup(processes=2)
    out = capsys.readouterr().out.splitlines()
    assert sorted(line.split()[1] for line in out[:2]) == ["plain", "probe"]
    assert "every kernel loads from the cache" in out[2]
    assert set(times) == {"plain", "probe", "check"}
    assert all(t > 0 for t in times.values())


def test_warmup_reports_a_failing_kernel(monkeypatch):
    monkeypatch.setattr(W, "KERNELS", {"broken": ("a broken one", "raise SystemExit(3)")})
    with pytest.raises(RuntimeError, match="warmup of broken failed"):
        ast.warmup(progress=False, processes=1)


def test_cli_warmup_refuses_zero_processes(capsys):
    assert cli.main(["warmup", "--processes", "0"]) == cli.USAGE_ERROR
    assert "--processes must be >= 1" in capsys.readouterr().err


def test_kernel_code_names_unknown_kernels():
    with pytest.raises(KeyError):
        W.kernel_code(["no_such_kernel"])
    assert "np.zeros((8, 8), bool)" in W.kernel_code([])
