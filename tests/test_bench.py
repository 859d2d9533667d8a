"""``astar_study.bench``: its instances, path and cost checks, the rules it puts each peer
under, and one tiny run end to end (peers that are not installed are skipped). No timing
is asserted."""

from __future__ import annotations

import math

import numpy as np
import pytest

import astar_study as ast
from astar_study import bench


def test_instances_are_seeded_corner_to_corner_and_solvable():
    for rule, conv in bench.RULES.items():
        a = bench.make_instances(24, 0.3, 3, conv)
        b = bench.make_instances(24, 0.3, 3, conv)
        assert [i.seed for i in a] == [bench.instance_seed(24, 0.3, q) for q in range(3)]
        assert len({i.seed for i in a}) == 3
        for x, y in zip(a, b):
            assert np.array_equal(x.grid, y.grid)
            assert x.start == (0, 0) and x.goal == (23, 23)
            assert x.grid.shape == (24, 24) and int(x.grid.sum()) == round(0.3 * 24 * 24)
            assert ast.reachable(x.grid, x.start, x.goal, conv), rule


def test_same_seeds_for_every_rule():
    seeds = {rule: [i.seed for i in bench.make_instances(16, 0.2, 2, conv)]
             for rule, conv in bench.RULES.items()}
    assert len({tuple(s) for s in seeds.values()}) == 1


def test_path_cost_checks_every_move():
    grid = np.zeros((3, 3), bool)
    grid[0, 1] = grid[1, 0] = True  # (0,0) -> (1,1) squeezes between two obstacles
    squeeze = [(0, 0), (1, 1), (2, 2)]
    cut = bench.RULES["octile/corner-cut"]
    assert bench.path_cost(grid, squeeze, (0, 0), (2, 2), cut) == pytest.approx(2 * math.sqrt(2))
    unit = bench.RULES["unit-diagonal/corner-cut"]
    assert bench.path_cost(grid, squeeze, (0, 0), (2, 2), unit) == 2.0
    with pytest.raises(ValueError, match="corner"):
        bench.path_cost(grid, squeeze, (0, 0), (2, 2), bench.RULES["octile/no-corner-cut"])
    with pytest.raises(ValueError, match="obstacle"):
        bench.path_cost(grid, [(0, 0), (0, 1), (1, 2), (2, 2)], (0, 0), (2, 2), cut)
    with pytest.raises(ValueError, match="neighbour"):
        bench.path_cost(grid, [(0, 0), (2, 2)], (0, 0), (2, 2), cut)
    with pytest.raises(ValueError, match="not"):
        bench.path_cost(grid, squeeze[:2], (0, 0), (2, 2), cut)


def test_cost_disagreements():
    ok = {"ours": 10.0 + 4 * math.sqrt(2), "peer": 10.0 + math.sqrt(2) * 4 * (1 + 1e-13)}
    assert bench.cost_disagreements(ok, "ours") == []
    off = dict(ok, other=ok["ours"] * (1 + 1e-6))
    (msg,) = bench.cost_disagreements(off, "ours")
    assert "other" in msg
    missing = dict(ok, lost=math.nan)
    assert len(bench.cost_disagreements(missing, "ours")) == 1
    assert bench.cost_disagreements({"ours": math.nan, "peer": 1.0}, "ours")


@pytest.mark.parametrize("rule", list(bench.RULES))
def test_graph_of_a_rule_gives_our_costs(rule):
    """The edge list the graph peers search is the rule's move graph."""
    import scipy.sparse
    from scipy.sparse.csgraph import dijkstra

    conv = bench.RULES[rule]
    for inst in bench.make_instances(20, 0.3, 3, conv):
        u, v, w = bench.grid_edges(inst.grid, conv)
        n = inst.grid.size
        g = scipy.sparse.csr_matrix((w, (u, v)), shape=(n, n))
        dist = dijkstra(g, directed=False, indices=0)
        res = ast.search(inst.grid, inst.start, inst.goal, "astar", conv)
        assert dist[n - 1] == pytest.approx(res.cost, rel=1e-12)


def test_pyastar2d_rule_is_unit_diagonal_with_corner_cutting():
    pyastar2d = pytest.importorskip("pyastar2d")
    w = np.ones((3, 3), np.float32)
    w[0, 1] = w[1, 0] = np.inf
    path = pyastar2d.astar_path(w, (0, 0), (2, 2), allow_diagonal=True)
    assert path.tolist() == [[0, 0], [1, 1], [2, 2]]  # through the squeeze, 2 moves


def test_skimage_mcp_cuts_corners():
    graph = pytest.importorskip("skimage.graph")
    c = np.ones((2, 2))
    c[0, 1] = c[1, 0] = np.inf
    for cls, cost in ((graph.MCP, 2.0), (graph.MCP_Geometric, math.sqrt(2))):
        cum, _ = cls(c, fully_connected=True).find_costs([(0, 0)], [(1, 1)])
        assert cum[1, 1] == pytest.approx(cost)  # plain MCP counts the start cell too


@pytest.mark.parametrize("rule", list(bench.RULES))
def test_run_cell_agrees(rule):
    runs, problems = bench.run_cell(rule, 20, 0.25, 2, budget=1e-4, max_reps=2)
    assert problems == []
    names = {r["engine"] for r in runs}
    assert bench.OURS_ASTAR in names and bench.OURS_KERNEL in names
    for e in bench.engines(rule):
        if bench.available(e.requires):
            assert e.name in names
    rows = bench.summarize_runs(runs)
    assert all(r["costs_agree"] for r in rows)
    ours = [r for r in rows if r["engine"] == bench.OURS_ASTAR]
    assert all(r["ratio_to_ours"] == 1.0 for r in ours)


def test_main_writes_markdown_and_csv(tmp_path, capsys):
    out = tmp_path / "b" / "bench.md"
    code = bench.main(["--sizes", "12", "--densities", "0.2", "--queries", "1",
                       "--budget", "0.0001", "--max-reps", "1", "--out", str(out)])
    assert code == 0
    text = out.read_text()
    assert "| rule | size |" in text and "Machine:" in text
    for name in ("bench.csv", "bench_runs.csv"):
        assert (tmp_path / "b" / name).stat().st_size > 0
    assert not list((tmp_path / "b").glob("*.tmp"))


def test_missing_peer_is_skipped_with_one_line(monkeypatch, capsys):
    real = bench.importlib.import_module

    def fake(name, *a, **k):
        if name in ("scipy", "networkx", "pathfinding"):
            raise ImportError(f"No module named {name!r}")
        return real(name, *a, **k)

    monkeypatch.setattr(bench, "_AVAILABLE", {})
    monkeypatch.setattr(bench.importlib, "import_module", fake)
    runs, problems = bench.run_cell("octile/no-corner-cut", 12, 0.2, 1, 1e-4, 1)
    assert problems == []
    assert {r["engine"] for r in runs} == {bench.OURS_ASTAR, bench.OURS_KERNEL, bench.OURS_JPS}
    err = capsys.readouterr().err.splitlines()
    hints = [line for line in err if line.startswith("skipping")]
    assert len(hints) == 3 and all(bench.INSTALL_HINT in line for line in hints)


def test_a_disagreement_is_loud_and_fails_the_command(tmp_path, monkeypatch, capsys):
    real = bench.engines

    def with_a_wrong_peer(rule):
        def wrong(state, inst, conv):
            res = ast.search(inst.grid, inst.start, inst.goal, "astar", conv)
            return bench.Outcome(cost=res.cost + 1.0)
        return real(rule)[:1] + [bench.Engine("wrong peer", rule, wrong)]

    monkeypatch.setattr(bench, "engines", with_a_wrong_peer)
    code = bench.main(["--sizes", "12", "--densities", "0.2", "--queries", "1",
                       "--rules", "octile/no-corner-cut", "--budget", "0.0001",
                       "--max-reps", "1", "--out", str(tmp_path / "bench.md")])
    assert code == 1
    err = capsys.readouterr().err
    assert "!!! COST DISAGREEMENT" in err and "wrong peer" in err
    assert "**NO**" in (tmp_path / "bench.md").read_text()


def test_batch_measure_runs_and_restores_the_thread_count(tmp_path):
    import numba

    before = numba.get_num_threads()
    res = bench.measure_batch(overhead_maps=3, tile=2, scaling_size=16, scaling_queries=4,
                              repeats=1)
    assert numba.get_num_threads() == before
    o, s = res["overhead"], res["scaling"]
    assert o["queries"] == 6
    assert o["overhead_us"] == pytest.approx(o["search_many_us"] - o["kernel_us"])
    assert all(math.isfinite(v) and v > 0 for v in
               (o["kernel_us"], o["time_query_us"], s["api_1_s"], s["jit_2_s"]))
    md = bench.render_markdown(bench.machine_info(), None, None, None, "", res)
    assert "## Batch (`search_many`)" in md and "2 threads vs 1" in md



def test_query_arrays_keep_the_instances_in_order():
    insts = bench.make_instances(10, 0.2, 3, "movingai")
    grids, starts, goals = bench._query_arrays(insts)
    assert [g is i.grid for g, i in zip(grids, insts)] == [True] * 3
    assert starts.tolist() == [list(i.start) for i in insts]
    assert goals.tolist() == [list(i.goal) for i in insts]
    assert ast.search_many(grids, starts, goals, "astar", "movingai").found.all()
