"""The peer benchmark (``benchmarks/``): its instances, path and cost checks, the rules it
puts each peer under, and one tiny run end to end (peers that are not installed are
skipped). No timing is asserted."""

from __future__ import annotations

import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import astar_study as ast
import bench
import instances
import machine
import measures
import peers
import report
import table


def test_instances_are_seeded_corner_to_corner_and_solvable():
    for rule, conv in instances.RULES.items():
        a = instances.make_instances(24, 0.3, 3, conv)
        b = instances.make_instances(24, 0.3, 3, conv)
        assert [i.seed for i in a] == [instances.instance_seed(24, 0.3, q) for q in range(3)]
        assert len({i.seed for i in a}) == 3
        for x, y in zip(a, b):
            assert np.array_equal(x.grid, y.grid)
            assert x.start == (0, 0) and x.goal == (23, 23)
            assert x.grid.shape == (24, 24) and int(x.grid.sum()) == round(0.3 * 24 * 24)
            assert ast.reachable(x.grid, x.start, x.goal, conv), rule


def test_same_seeds_for_every_rule():
    seeds = {rule: [i.seed for i in instances.make_instances(16, 0.2, 2, conv)]
             for rule, conv in instances.RULES.items()}
    assert len({tuple(s) for s in seeds.values()}) == 1


def test_path_cost_checks_every_move():
    grid = np.zeros((3, 3), bool)
    grid[0, 1] = grid[1, 0] = True  # (0,0) -> (1,1) squeezes between two obstacles
    squeeze = [(0, 0), (1, 1), (2, 2)]
    cut = instances.RULES["octile/corner-cut"]
    assert instances.path_cost(grid, squeeze, (0, 0), (2, 2), cut) == pytest.approx(
        2 * math.sqrt(2))
    unit = instances.RULES["unit-diagonal/corner-cut"]
    assert instances.path_cost(grid, squeeze, (0, 0), (2, 2), unit) == 2.0
    with pytest.raises(ValueError, match="corner"):
        instances.path_cost(grid, squeeze, (0, 0), (2, 2), instances.RULES["octile/no-corner-cut"])
    with pytest.raises(ValueError, match="obstacle"):
        instances.path_cost(grid, [(0, 0), (0, 1), (1, 2), (2, 2)], (0, 0), (2, 2), cut)
    with pytest.raises(ValueError, match="neighbour"):
        instances.path_cost(grid, [(0, 0), (2, 2)], (0, 0), (2, 2), cut)
    with pytest.raises(ValueError, match="not"):
        instances.path_cost(grid, squeeze[:2], (0, 0), (2, 2), cut)


def test_cost_disagreements():
    ok = {"ours": 10.0 + 4 * math.sqrt(2), "peer": 10.0 + math.sqrt(2) * 4 * (1 + 1e-13)}
    assert instances.cost_disagreements(ok, "ours") == []
    off = dict(ok, other=ok["ours"] * (1 + 1e-6))
    (msg,) = instances.cost_disagreements(off, "ours")
    assert "other" in msg
    missing = dict(ok, lost=math.nan)
    assert len(instances.cost_disagreements(missing, "ours")) == 1
    assert instances.cost_disagreements({"ours": math.nan, "peer": 1.0}, "ours")


@pytest.mark.parametrize("rule", list(instances.RULES))
def test_graph_of_a_rule_gives_our_costs(rule):
    """The edge list the graph peers search is the rule's move graph."""
    import scipy.sparse
    from scipy.sparse.csgraph import dijkstra

    conv = instances.RULES[rule]
    for inst in instances.make_instances(20, 0.3, 3, conv):
        u, v, w = peers.grid_edges(inst.grid, conv)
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


@pytest.mark.parametrize("rule", list(instances.RULES))
def test_run_cell_agrees(rule):
    runs, problems = table.run_cell(rule, 20, 0.25, 2, budget=1e-4, max_reps=2)
    assert problems == []
    names = {r["engine"] for r in runs}
    assert peers.OURS_ASTAR in names and peers.OURS_KERNEL in names
    for e in peers.engines(rule):
        if peers.available(e.requires):
            assert e.name in names
    rows = table.summarize_runs(runs)
    assert all(r["costs_agree"] for r in rows)
    ours = [r for r in rows if r["engine"] == peers.OURS_ASTAR]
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
    real = peers.importlib.import_module

    def fake(name, *a, **k):
        if name in ("scipy", "networkx", "pathfinding"):
            raise ImportError(f"No module named {name!r}")
        return real(name, *a, **k)

    monkeypatch.setattr(peers, "_AVAILABLE", {})
    monkeypatch.setattr(peers.importlib, "import_module", fake)
    runs, problems = table.run_cell("octile/no-corner-cut", 12, 0.2, 1, 1e-4, 1)
    assert problems == []
    assert {r["engine"] for r in runs} == {peers.OURS_ASTAR, peers.OURS_KERNEL, peers.OURS_JPS,
                                           peers.PLAIN}  # the yardstick needs only numba
    err = capsys.readouterr().err.splitlines()
    hints = [line for line in err if line.startswith("skipping")]
    assert len(hints) == 3 and all(peers.INSTALL_HINT in line for line in hints)


def test_a_disagreement_is_loud_and_fails_the_command(tmp_path, monkeypatch, capsys):
    real = peers.engines

    def with_a_wrong_peer(rule):
        def wrong(state, inst, conv):
            res = ast.search(inst.grid, inst.start, inst.goal, "astar", conv)
            return peers.Outcome(cost=res.cost + 1.0)
        return real(rule)[:1] + [peers.Engine("wrong peer", rule, wrong)]

    monkeypatch.setattr(table, "engines", with_a_wrong_peer)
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
    res = measures.measure_batch(overhead_maps=3, tile=2, scaling_size=16, scaling_queries=4,
                              repeats=1, uneven=(24, 8, 2))
    assert numba.get_num_threads() == before
    o, s = res["overhead"], res["scaling"]
    assert o["queries"] == 6
    # one round: the paired difference and ratio are those of its two sides
    assert o["overhead_us"] == pytest.approx(o["search_many_us"] - o["kernel_us"])
    assert o["overhead_us_min"] == o["overhead_us"] == o["overhead_us_max"]
    assert s["api_speedup"] == pytest.approx(s["api_1_s"] / s["api_2_s"])
    assert s["jit_speedup"] == pytest.approx(s["jit_1_s"] / s["jit_2_s"])
    # every scenario of the map, through search_many
    assert s["scen_map"] == "Berlin_0_256" and s["scen_queries"] == 930
    assert s["scen_speedup"] == pytest.approx(s["scen_1_s"] / s["scen_2_s"])
    assert all(math.isfinite(v) and v > 0 for v in
               (o["kernel_us"], o["time_query_us"], s["api_1_s"], s["jit_2_s"]))
    md = report.render_markdown(machine.machine_info(), None, None, None, "", res)
    assert "## Batch (`search_many`)" in md and "2 threads vs 1" in md
    assert "930 scenarios of Berlin_0_256 in file order" in md
    assert s["ref_speedup"] > 0 and "the machine itself" in md
    assert s["uneven_speedup"] == pytest.approx(s["uneven_1_s"] / s["uneven_2_s"])
    assert "2 24 x 24 maps alternating with 2 of 8 x 8" in md
    assert "stolen by the hypervisor" in md


def test_batch_figures_are_medians_of_paired_rounds(monkeypatch):
    """Each figure is the median over rounds of that round's own difference or ratio, not
    a difference or ratio of medians (which a slow spell on one side would move)."""
    # seconds per call, in each side's call order: 3 overhead rounds (A B B A: each
    # side twice), then 3 scaling rounds of search_many (1, 2, 2, 1 threads), each
    # followed by one of the jitted batch
    api = iter([10.0, 10.0, 20.0, 20.0, 30.0, 30.0] + [4.0, 2.0, 2.0, 4.0] + [3.0, 1.0, 1.0, 3.0]
               + [8.0, 2.0, 2.0, 8.0])
    jit = iter([9.0, 9.0, 11.0, 11.0, 29.0, 29.0] + [2.0, 1.0, 1.0, 2.0] * 3)
    # and of the machine's own reference (a chase of loads, 1 thread then 2)
    ref = iter([3.0, 2.0, 2.0, 3.0] + [4.0, 2.0, 2.0, 4.0] + [3.0, 3.0, 3.0, 3.0])

    def fake_timed(fn, repeats):  # the side from the callable: search_many, jitted, ref
        code = getattr(fn, "func", fn).__code__  # (a functools.partial's function)
        if "chase_rows" in code.co_names:
            return next(ref)
        return next(api if "search_many" in code.co_names else jit)

    monkeypatch.setattr(measures, "_timed", fake_timed)
    res = measures.measure_batch(overhead_maps=2, tile=1, scaling_size=12, scaling_queries=2,
                              repeats=3, scenario_map=None, uneven=None)
    o, s = res["overhead"], res["scaling"]
    per_us = 1e6 / o["queries"]
    assert o["overhead_us"] == pytest.approx(1.0 * per_us)  # diffs 1, 9, 1 (not 20 - 11)
    assert (o["overhead_us_min"], o["overhead_us_max"]) == pytest.approx((per_us, 9 * per_us))
    assert s["api_speedup"] == pytest.approx(3.0)  # ratios 2, 3, 4 (medians: 4 / 2)
    assert (s["api_1_s"], s["api_2_s"]) == (4.0, 2.0)
    assert (s["api_speedup_min"], s["api_speedup_max"]) == pytest.approx((2.0, 4.0))
    assert s["jit_speedup"] == pytest.approx(2.0)
    assert s["ref_speedup"] == pytest.approx(1.5)  # ratios 1.5, 2, 1
    assert (s["ref_speedup_min"], s["ref_speedup_max"]) == pytest.approx((1.0, 2.0))
    assert all(next(it, None) is None for it in (api, jit, ref))  # every call was timed


def test_cpu_jiffies_reads_the_cpu_line(tmp_path):
    stat = tmp_path / "stat"
    # user nice system idle iowait irq softirq steal guest guest_nice
    stat.write_text("cpu  100 5 20 900 7 1 2 30 0 0\ncpu0 50 2 10 450 3 0 1 15 0 0\n")
    assert machine.cpu_jiffies(str(stat)) == (30, 100 + 5 + 20 + 1 + 2 + 30)
    stat.write_text("intr 1 2 3\n")
    assert machine.cpu_jiffies(str(stat)) is None
    stat.write_text("cpu  1 2 x\n")
    assert machine.cpu_jiffies(str(stat)) is None
    assert machine.cpu_jiffies(str(tmp_path / "missing")) is None


def test_steal_meter_share_of_the_time_wanted(tmp_path):
    stat = tmp_path / "stat"
    stat.write_text("cpu  100 0 0 900 0 0 0 10 0 0\n")
    with machine.StealMeter(str(stat)) as m:
        stat.write_text("cpu  160 0 0 2000 0 0 0 50 0 0\n")  # +60 run, +40 stolen
    assert m.share == pytest.approx(40 / 100)
    with machine.StealMeter(str(stat)) as idle:
        pass  # nothing ran: no share
    assert idle.share is None
    with machine.StealMeter(str(tmp_path / "missing")) as unknown:
        pass
    assert unknown.share is None
    with machine.StealMeter() as real:  # this machine's, where /proc/stat exists
        sum(range(10**5))
    assert real.share is None or 0.0 <= real.share <= 1.0



def test_query_arrays_keep_the_instances_in_order():
    insts = instances.make_instances(10, 0.2, 3, "movingai")
    grids, starts, goals = instances.query_arrays(insts)
    assert [g is i.grid for g, i in zip(grids, insts)] == [True] * 3
    assert starts.tolist() == [list(i.start) for i in insts]
    assert goals.tolist() == [list(i.goal) for i in insts]
    assert ast.search_many(grids, starts, goals, "astar", "movingai").found.all()


def test_machine_reference_is_positive_and_reaches_the_header():
    ref = machine.machine_reference(repeats=1)
    assert set(ref) == {"python_loop_ns", "copy_gb_s", "chase_ns"}
    assert all(math.isfinite(v) and v > 0 for v in ref.values())
    info = dict(machine.machine_info(), reference_start=ref, reference_end=ref,
                steal=0.02, steal_cells=(0.01, 0.05))
    md = report.render_markdown(info, None, None, None, "", None)
    assert f"{ref['copy_gb_s']:.1f} GB/s" in md and "stolen by the hypervisor" in md
    assert "2.0 %" in md and "1.0 % to 5.0 % by cell" in md


@pytest.mark.parametrize("ties", [False, True])
def test_plain_astar_finds_our_optimal_costs(ties):
    """The yardstick A* is a real A*: on seeded MOVINGAI instances its cost is ours (to
    rounding), its expansions are near ours (ties differ), and an unreachable goal gives
    inf; a reused workspace gives the same answer again."""
    from astar_study.kernels.plain import plain_astar, workspace

    for inst in instances.make_instances(24, 0.3, 4, "movingai"):
        rows, cols = inst.grid.shape
        flat = inst.grid.reshape(-1)
        s = inst.start[0] * cols + inst.start[1]
        t = inst.goal[0] * cols + inst.goal[1]
        ws = workspace(rows * cols, ties)
        exp, cost = plain_astar(flat, rows, cols, s, t, 2, ties, ws)
        ours = ast.search(inst.grid, inst.start, inst.goal, "astar", "movingai")
        assert cost == pytest.approx(ours.cost, rel=1e-12)
        assert 0.8 * ours.expanded <= exp <= 1.25 * ours.expanded
        assert plain_astar(flat, rows, cols, s, t, 1, ties, ws) == (exp, cost)
    walled = np.zeros((5, 5), bool)
    walled[:, 2] = True
    exp, cost = plain_astar(walled.reshape(-1), 5, 5, 0, 24, 1, ties, workspace(25, ties))
    assert cost == math.inf and exp == 10  # every free cell left of the wall


def test_yardstick_sentence_puts_the_target_beside_its_premise():
    rows = [dict(engine=e, rule="octile/no-corner-cut", size=1024, density=0.2,
                 exp_per_s=v) for e, v in ((peers.PLAIN, 3.5e6), (peers.OURS_KERNEL, 7e6))]
    text = report.yardstick_text(rows)
    assert "3.50 M expansions/s" in text and "7.00 M, 2.00 times the yardstick" in text
    assert "1.67 times the premise" in text
    assert report.yardstick_text(rows[:1]) == ""  # no row of ours: no sentence


def test_outputs_and_data_are_found_from_the_script_not_the_current_folder(tmp_path,
                                                                           monkeypatch):
    monkeypatch.chdir(tmp_path)
    repo = machine.REPO
    assert (repo / "benchmarks" / "bench.py").is_file()
    assert (repo / "data" / "movingai" / "Berlin_0_256.map.scen").is_file()
    assert bench.parse_args([]).out == repo / "data" / "results" / "bench.md"
    assert bench.parse_args(["--quick"]).out == repo / "reports" / "fast" / "results" / "bench.md"
    assert bench.parse_args(["--out", "x.md"]).out == Path("x.md")


def test_the_scripts_beside_the_bench_import_its_modules():
    import jps_vs_astar
    import replay_floor
    import straightforward

    assert straightforward.make_instances is instances.make_instances
    assert replay_floor.make_instances is instances.make_instances
    assert jps_vs_astar.StealMeter is machine.StealMeter


def test_bench_runs_as_a_script_from_another_folder(tmp_path):
    proc = subprocess.run([sys.executable, str(machine.REPO / "benchmarks" / "bench.py"),
                           "--help"], cwd=tmp_path, capture_output=True, text=True,
                          timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert "usage: python benchmarks/bench.py" in proc.stdout
