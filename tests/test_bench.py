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


# --------------------------------------------------------------------------- the C peers


def _instance(grid, start, goal, costs=None):
    """A hand-built bench instance (the fields the adapters read)."""
    return instances.BenchInstance(np.ascontiguousarray(grid), start, goal, grid.shape[0],
                                   0.0, 0, 0, 1, costs)


def _dijkstra(grid, start, goal, costs, octile=True, mean=False):
    """The optimum by a plain Dijkstra on the grid itself (8 neighbours, corners cut, a
    move costs its step times the cost of the cell entered, or with ``mean`` the mean of
    its two cells): independent of the bench's edge lists."""
    import heapq

    rows, cols = grid.shape
    best = {start: 0.0}
    heap = [(0.0, start)]
    while heap:
        d, (r, c) = heapq.heappop(heap)
        if (r, c) == goal:
            return d
        if d > best[(r, c)]:
            continue
        for dr in (-1, 0, 1):
            for dc in (-1, 0, 1):
                nr, nc = r + dr, c + dc
                if (dr or dc) and 0 <= nr < rows and 0 <= nc < cols and not grid[nr, nc]:
                    step = math.sqrt(2) if (dr and dc and octile) else 1.0
                    cell = (costs[r, c] + costs[nr, nc]) / 2 if mean else costs[nr, nc]
                    nd = d + step * cell
                    if nd < best.get((nr, nc), math.inf):
                        best[(nr, nc)] = nd
                        heapq.heappush(heap, (nd, (nr, nc)))
    return math.inf


def _v_or_u(k=10, r=5):
    """Two corridors from S to G: a V of 2k diagonal moves (cost 2k sqrt 2, through
    squeezes between obstacles) and a U of 2r + 2k - 4 straight moves and 2 diagonals
    (its corners cut). The V is shorter by the exact rule (28.28 < 28.83 for k=10, r=5),
    the U by integer steps 2 and 3 (58 < 60)."""
    m = r + 1
    grid = np.ones((m + k + 1, 2 * k + 1), bool)
    for i in range(k + 1):
        grid[m + i, i] = grid[m + k - i, k + i] = False
    grid[m - r:m + 1, 0] = grid[m - r:m + 1, 2 * k] = grid[m - r, :] = False
    return grid, (m, 0), (m, 2 * k)


def test_cstar_cuts_corners_with_octile_steps():
    pytest.importorskip("cstar.pathfinding")
    grid = np.zeros((3, 3), bool)
    grid[0, 1] = grid[1, 0] = True
    conv = instances.RULES["octile/corner-cut"]
    inst = _instance(grid, (0, 0), (2, 2))
    out = peers._cstar_query(peers._cstar_build(inst, conv), inst, conv)
    assert out.path.tolist() == [[0, 0], [1, 1], [2, 2]]  # through the squeeze
    assert out.cost == pytest.approx(2 * math.sqrt(2))
    grid, s, t = _v_or_u()
    inst = _instance(grid, s, t)
    out = peers._cstar_query(peers._cstar_build(inst, conv), inst, conv)
    assert instances.path_cost(grid, out.path, s, t, conv) == pytest.approx(20 * math.sqrt(2))
    with pytest.raises(ValueError, match="occupancy grid only"):
        peers._cstar_build(_instance(grid, s, t, np.ones(grid.shape)), conv)


def test_tcod_astar_cuts_corners_rows_first_and_lists_the_cells_after_the_start():
    tcod_path = pytest.importorskip("tcod.path")
    conv = instances.RULES["octile/corner-cut"]
    grid = np.zeros((3, 3), bool)
    grid[0, 1] = grid[1, 0] = True
    cost = np.where(grid, 0, 1).astype(np.float32)
    assert tcod_path.AStar(cost, diagonal=math.sqrt(2)).get_path(0, 0, 2, 2) == [(1, 1), (2, 2)]
    wide = np.zeros((3, 5), bool)
    wide[1:, 2] = True  # the only way across column 2 is row 0
    inst = _instance(wide, (2, 0), (2, 4))
    out = peers._tcod_astar_query(peers._tcod_astar_build(inst, conv), inst, conv)
    assert tuple(out.path[0]) == (2, 0) and tuple(out.path[-1]) == (2, 4)
    assert (0, 2) in map(tuple, out.path.tolist())
    assert instances.path_cost(wide, out.path, (2, 0), (2, 4), conv) == pytest.approx(
        4 * math.sqrt(2)) == _dijkstra(wide, (2, 0), (2, 4), np.ones(wide.shape))
    walled = np.zeros((4, 4), bool)
    walled[:, 2] = True
    inst = _instance(walled, (0, 0), (3, 3))
    out = peers._tcod_astar_query(peers._tcod_astar_build(inst, conv), inst, conv)
    assert out.path is None and math.isnan(out.cost)


def test_tcod_integer_steps_only_approximate_octile():
    """Steps 2 and 3 take the U (cost 26 + 2 sqrt 2) where the optimum is the V (20 sqrt
    2), an excess inside the bound; 70 and 99 take the V."""
    pytest.importorskip("tcod.path")
    conv = instances.RULES["octile/corner-cut"]
    grid, s, t = _v_or_u()
    optimum = _dijkstra(grid, s, t, np.ones(grid.shape))
    assert optimum == pytest.approx(20 * math.sqrt(2))
    inst = _instance(grid, s, t)
    got = {}
    for cardinal, diagonal in ((2, 3), (70, 99)):
        graph = peers._tcod_graph_build(cardinal, diagonal)(inst, conv)
        out = peers._tcod_graph_query(graph, inst, conv)
        got[diagonal] = instances.path_cost(grid, out.path, s, t, conv)
    assert got[3] == pytest.approx(26 + 2 * math.sqrt(2))
    excess = instances.cost_excess(got[3], optimum)
    assert 0.019 < excess < peers.integer_octile_bound(2, 3) == pytest.approx(
        3 / (2 * math.sqrt(2)) - 1)
    assert got[99] == pytest.approx(optimum, rel=1e-12)
    assert instances.excess_problem("2/3", got[3], optimum, peers.integer_octile_bound(2, 3)) \
        is None
    assert "more than its approximation allows" in instances.excess_problem(
        "2/3", got[3], optimum, peers.integer_octile_bound(70, 99))
    assert "below the optimum" in instances.excess_problem("x", optimum - 0.1, optimum, 0.1)
    # the bound is the worst case over paths: k = max(r / sqrt 2, sqrt 2 / r)
    assert peers.integer_octile_bound(1, 1) == pytest.approx(math.sqrt(2) - 1)


@pytest.mark.parametrize("name", ["cstar run_astar_2D", "tcod AStar",
                                  f"tcod Pathfinder {peers.TCOD_CARDINAL}/{peers.TCOD_DIAGONAL}"])
def test_new_peers_agree_with_scipy_on_seeded_instances(name):
    rule = "octile/corner-cut"
    (engine,) = [e for e in peers.engines(rule) if e.name == name]
    pytest.importorskip(engine.requires)
    conv = instances.RULES[rule]
    for inst in instances.make_instances(24, 0.3, 4, conv):
        state = engine.build(inst, conv)
        out = engine.query(state, inst, conv)
        cost = instances.path_cost(inst.grid, out.path, inst.start, inst.goal, conv)
        ref = peers._scipy_query(peers._scipy_build(inst, conv), inst, conv).cost
        if engine.bound is None:
            assert cost == pytest.approx(ref, rel=1e-12)
            assert out.cost == pytest.approx(cost, rel=1e-12)
        else:
            assert instances.excess_problem(name, cost, ref, engine.bound) is None


def test_missing_c_peers_are_skipped_with_one_line(monkeypatch, capsys):
    real = peers.importlib.import_module

    def fake(name, *a, **k):
        if name in ("tcod", "cstar.pathfinding"):
            raise ImportError(f"No module named {name!r}")
        return real(name, *a, **k)

    monkeypatch.setattr(peers, "_AVAILABLE", {})
    monkeypatch.setattr(peers.importlib, "import_module", fake)
    runs, problems = table.run_cell("octile/corner-cut", 12, 0.2, 1, 1e-4, 1)
    assert problems == []
    names = {r["engine"] for r in runs}
    assert not any(n.startswith(("tcod", "cstar")) for n in names)
    assert peers.OURS_ASTAR in names
    # Only the two faked peers count: other optional peers may be missing on this machine.
    hints = [line for line in capsys.readouterr().err.splitlines()
             if line.startswith(("skipping tcod", "skipping cstar"))]
    assert len(hints) == 2 and all(peers.INSTALL_HINT in line for line in hints)


def test_an_approximating_peer_reports_its_excess_and_fails_past_its_bound(monkeypatch):
    """A peer that returns the V/U map's U (2 % longer): within a bound of 5 % it agrees
    and its excess is reported; with a bound of 1 % it is a disagreement."""
    grid, s, t = _v_or_u()
    conv = instances.RULES["octile/corner-cut"]
    u_only = grid.copy()
    u_only[s[0] + 1:, :] = True  # the V removed: our A* finds the U
    longer = ast.search(u_only, s, t, "astar", conv).path

    def u_peer(state, inst, c):
        return peers.Outcome(path=longer)

    monkeypatch.setattr(table, "make_instances", lambda *a: [_instance(grid, s, t)])
    for bound, ok in ((0.05, True), (0.01, False)):
        fake = [e for e in peers.engines("octile/corner-cut")
                if e.name in (peers.OURS_ASTAR, peers.SCIPY)]
        fake.append(peers.Engine("u peer", "octile/corner-cut", u_peer, bound=bound))
        monkeypatch.setattr(table, "engines", lambda rule, fake=fake: fake)
        runs, problems = table.run_cell("octile/corner-cut", 21, 0.0, 1, 1e-4, 1)
        assert (problems == []) is ok
        (row,) = [r for r in runs if r["engine"] == "u peer"]
        assert row["excess"] == pytest.approx((26 + 2 * math.sqrt(2)) / (20 * math.sqrt(2)) - 1)
        assert row["cost_ok"] is ok
        assert row["optimum"] == pytest.approx(20 * math.sqrt(2))


# --------------------------------------------------------------------------- costmaps


def test_costmap_instances_reach_the_graph_and_the_path_check():
    """A costmap (the cost of entering each cell) gives scipy's graph directed weights:
    its optimum is a plain Dijkstra's on the grid, and the path check prices its path the
    same; the tcod and pyastar2d adapters take the same costmap."""
    rng = np.random.default_rng(7)
    conv = instances.RULES["octile/corner-cut"]
    checked = 0
    for _ in range(4):
        grid = rng.random((14, 14)) < 0.2
        grid[0, 0] = grid[-1, -1] = False
        costs = rng.integers(1, 9, grid.shape).astype(float)
        costs[rng.random(grid.shape) < 0.05] = np.inf  # blocked by its cost
        # tcod's AStar stops when it generates the goal and its h is the unscaled
        # Euclidean distance: exact only while every cost is >= 1 and the goal's is 1.
        costs[0, 0] = costs[-1, -1] = 1.0
        inst = _instance(grid, (0, 0), (13, 13), costs)
        want = _dijkstra(grid | np.isinf(costs), (0, 0), (13, 13), costs)
        if not math.isfinite(want):
            continue
        checked += 1
        out = peers._scipy_query(peers._scipy_build(inst, conv), inst, conv)
        assert out.cost == pytest.approx(want, rel=1e-12)
        assert instances.path_cost(grid, out.path, (0, 0), (13, 13), conv, costs) == \
            pytest.approx(want, rel=1e-12)
        if peers.available("tcod"):
            for build, query, bound in (
                    (peers._tcod_astar_build, peers._tcod_astar_query, peers.TCOD_ASTAR_BOUND),
                    (peers._tcod_graph_build(70, 99), peers._tcod_graph_query,
                     peers.integer_octile_bound(70, 99))):
                got = query(build(inst, conv), inst, conv)
                cost = instances.path_cost(grid, got.path, (0, 0), (13, 13), conv, costs)
                assert instances.excess_problem("tcod", cost, want, bound) is None
        if peers.available("pyastar2d"):
            unit = instances.RULES["unit-diagonal/corner-cut"]
            got = peers._pyastar2d_query(peers._pyastar2d_build(inst, unit), inst, unit)
            assert instances.path_cost(grid, got.path, (0, 0), (13, 13), unit, costs) == \
                pytest.approx(_dijkstra(grid | np.isinf(costs), (0, 0), (13, 13), costs,
                                        octile=False), rel=1e-6)
    assert checked >= 2
    with pytest.raises(ValueError, match="cost inf"):
        instances.path_cost(np.zeros((1, 2), bool), [(0, 0), (0, 1)], (0, 0), (0, 1), conv,
                            np.array([[1.0, np.inf]]))
    with pytest.raises(ValueError, match="integer cell costs"):
        peers.integer_costs(_instance(np.zeros((2, 2), bool), (0, 0), (1, 1),
                                      np.full((2, 2), 1.5)))


def test_cell_costs_are_one_on_free_cells_without_a_costmap():
    grid = np.array([[False, True], [False, False]])
    c = instances.cell_costs(_instance(grid, (0, 0), (1, 1)))
    assert c.tolist() == [[1.0, math.inf], [1.0, 1.0]]
    costs = np.array([[2.0, 5.0], [np.inf, 3.0]])
    c = instances.cell_costs(_instance(grid, (0, 0), (1, 1), costs))
    assert c.tolist() == [[2.0, math.inf], [math.inf, 3.0]]
    assert costs[0, 1] == 5.0  # the instance's array is not written


# --------------------------------------------------------------------------- costmap rules

COSTMAP_RULES = [r for r in instances.RULES if instances.is_costmap_rule(r)]


def test_costmap_instances_are_seeded_integer_costs_on_the_same_maps():
    conv = instances.RULES["costmap/unit-diagonal/corner-cut"]
    a = instances.make_instances(24, 0.3, 3, conv, True)
    b = instances.make_instances(24, 0.3, 3, conv, True)
    plain = instances.make_instances(24, 0.3, 3, conv)
    for x, y, p in zip(a, b, plain):
        assert np.array_equal(x.grid, p.grid) and p.costs is None
        assert np.array_equal(x.costs, y.costs)
        free = x.costs[~x.grid]
        assert np.isinf(x.costs[x.grid]).all()
        assert np.array_equal(free, np.round(free))
        assert free.min() >= instances.COST_LOW and free.max() <= instances.COST_HIGH
        assert len(np.unique(free)) == instances.COST_HIGH - instances.COST_LOW + 1
    assert not np.array_equal(a[0].costs, a[1].costs)


@pytest.mark.parametrize("rule", COSTMAP_RULES)
def test_costmap_peers_agree_with_an_independent_dijkstra(rule):
    """On tiny seeded costmaps every exact engine of the rule (scipy's graph, ours,
    pyastar2d, MCP, tcod's Pathfinder 1/1) costs what a plain Dijkstra on the grid gives;
    an approximating one (tcod) is never below it and within its bound; a missing peer
    is skipped."""
    conv = instances.RULES[rule]
    octile = conv.step_cost == "octile"
    ran = set()
    for inst in instances.make_instances(16, 0.2, 4, conv, True):
        want = _dijkstra(inst.grid, inst.start, inst.goal, inst.costs, octile=octile,
                         mean=conv.cost_rule == "mean")
        for e in peers.engines(rule):
            if not peers.available(e.requires):
                continue
            state = None if e.build is None else e.build(inst, conv)
            out = e.query(state, inst, conv)
            if e.kernel_timed:
                out = out[1]
            cost = table._checked_cost(out, inst, conv)
            if e.bound is None:
                assert cost == pytest.approx(want, rel=1e-12), e.name
            else:
                assert instances.excess_problem(e.name, cost, want, e.bound) is None, e.name
            ran.add(e.name)
    assert {peers.OURS_ASTAR, peers.OURS_KERNEL, peers.SCIPY} <= ran
    assert peers.OURS_JPS not in ran and peers.PLAIN not in ran


def test_costmap_unit_rule_names_its_peers():
    names = {e.name for e in peers.engines("costmap/unit-diagonal/corner-cut")}
    assert {"pyastar2d", "skimage MCP", "tcod Pathfinder 1/1", "tcod AStar"} <= names
    octile = {e.name: e for e in peers.engines("costmap/octile/corner-cut")}
    assert "cstar run_astar_2D" not in octile and "pyastar2d" not in octile
    assert math.isinf(octile["tcod AStar"].bound)
    mean = {e.name for e in peers.engines("costmap/octile/corner-cut/mean")}
    assert "skimage MCP_Geometric" in mean  # the one peer that charges the mean
    assert not mean & {"pyastar2d", "tcod AStar", "skimage MCP"}
    assert octile[f"tcod Pathfinder {peers.TCOD_CARDINAL}/{peers.TCOD_DIAGONAL}"].bound == \
        peers.integer_octile_bound(peers.TCOD_CARDINAL, peers.TCOD_DIAGONAL)


def test_pyastar2d_refuses_weights_below_one_so_the_adapter_scales_them():
    pyastar2d = pytest.importorskip("pyastar2d")
    conv = instances.RULES["costmap/unit-diagonal/corner-cut"]
    rng = np.random.default_rng(3)
    grid = rng.random((12, 12)) < 0.2
    grid[0, 0] = grid[-1, -1] = False
    costs = rng.integers(1, 8, grid.shape) / 4.0  # 0.25 to 1.75: exact in float32
    inst = _instance(grid, (0, 0), (11, 11), costs)
    raw = np.where(grid, np.inf, costs).astype(np.float32)
    with pytest.raises(ValueError, match="Minimum cost"):
        pyastar2d.astar_path(raw, (0, 0), (11, 11), allow_diagonal=True)
    weights = peers._pyastar2d_build(inst, conv)
    assert float(weights[np.isfinite(weights)].min()) == 1.0
    out = peers._pyastar2d_query(weights, inst, conv)
    want = _dijkstra(grid, (0, 0), (11, 11), np.where(grid, np.inf, costs), octile=False)
    assert math.isfinite(want)
    assert instances.path_cost(grid, out.path, (0, 0), (11, 11), conv, costs) == \
        pytest.approx(want, rel=1e-12)


@pytest.mark.parametrize("rule", [r for r in COSTMAP_RULES
                                  if instances.RULES[r].cost_rule == "entered"])
def test_tcod_astar_stops_when_it_generates_a_dear_goal(rule):  # (tcod: entered only)
    """S = (1, 0), G = (0, 2) costing 10; (0, 0) and (1, 2) blocked. A = (1, 1) (cost 1)
    is G's diagonal neighbour, B = (0, 1) (cost 2) its straight one. tcod's AStar pops A
    first (f = 1 + its h, the distance to G, below B's) and stops on generating G from
    it: 1 + 10 d. Under octile (d = sqrt 2) the optimum enters G straight from B, g(B) +
    10, so the excess grows with the goal's cost (no fixed bound); under unit diagonals
    (d = 1) A's way is the optimum."""
    pytest.importorskip("tcod.path")
    conv = instances.RULES[rule]
    d = math.sqrt(2) if conv.step_cost == "octile" else 1.0
    grid = np.array([[True, False, False], [False, False, True]])
    costs = np.array([[1.0, 2.0, 10.0], [1.0, 1.0, 1.0]])
    inst = _instance(grid, (1, 0), (0, 2), costs)
    (engine,) = [e for e in peers.engines(rule) if e.name == "tcod AStar"]
    out = engine.query(engine.build(inst, conv), inst, conv)
    cost = instances.path_cost(grid, out.path, (1, 0), (0, 2), conv, costs)
    optimum = _dijkstra(grid, (1, 0), (0, 2), np.where(grid, np.inf, costs), octile=d != 1)
    g_b = min(2.0 * d, 1.0 + 2.0)  # B diagonally from S, or through A
    assert optimum == pytest.approx(min(1.0 + 10.0 * d, g_b + 10.0))
    assert out.path.tolist() == [[1, 0], [1, 1], [0, 2]]
    assert cost == pytest.approx(1.0 + 10.0 * d)
    if d != 1:
        assert optimum == pytest.approx(g_b + 10.0)
        assert instances.cost_excess(cost, optimum) > 0.1
    else:  # unit diagonals: entering G costs 10 from A as from B, and A is nearer S
        assert cost == pytest.approx(optimum)
    assert instances.excess_problem("tcod AStar", cost, optimum, engine.bound) is None
    assert "below the optimum" in instances.excess_problem("tcod AStar", optimum - 1,
                                                           optimum, engine.bound)


def test_costmap_pyastar2d_target_reaches_the_report():
    row = dict(rule="costmap/unit-diagonal/corner-cut", engine="pyastar2d", size=256,
               density=0.2, ratio_to_ours=2.0)
    (target,) = report.target_rows([row, dict(row, engine=peers.OURS_ASTAR,
                                              ratio_to_ours=1.0)])
    assert "costmap" in target["target"] and target["achieved"] == 0.5 and target["met"]
    (slow,) = report.target_rows([dict(row, ratio_to_ours=1.25)])
    assert slow["achieved"] == 0.8 and not slow["met"]


def test_dstar_profile_runs_navigates_loop_with_its_plans_and_expansions():
    """benchmarks/dstar_profile.py's copy of the compiled D* Lite loop plans as often and
    expands as many cells as navigate's own loop on the same run."""
    import dstar_profile

    conv = dstar_profile.CONV
    rg = ast.random_grid((24, 24), 0.2, 3, solvable=True, conventions=conv)
    acc, gap = dstar_profile.profile(rg.grid, (0, 0), (23, 23), 2)
    res = ast.navigate(rg.grid, (0, 0), (23, 23), "dstar_lite", 2, conventions=conv,
                       replan="change")
    steps = len(dstar_profile.STEPS)
    assert res.reached and acc[steps] == len(res.expanded_per_plan) - 1 > 0
    assert acc[steps + 1] == res.expanded - res.expanded_per_plan[0]
    assert (acc[:steps] > 0).all() and (gap >= 0).all()


def test_interleaved_costmap_duel_checks_costs_and_writes_its_table(tmp_path, capsys):
    pytest.importorskip("pyastar2d")
    import interleaved

    out = tmp_path / "duel.md"
    assert interleaved.main(["--costmap", "--sizes", "16", "--densities", "0.2",
                             "--instances", "2", "--blocks", "1", "--out", str(out)]) == 0
    text = out.read_text()
    (row,) = [line for line in text.splitlines() if line.startswith("| pyastar2d |")]
    cells = [c.strip() for c in row.strip("|").split("|")]
    assert cells[1] == "costmap/unit-diagonal/corner-cut" and cells[2:4] == ["16", "0.2"]
    lo, hi = map(float, cells[5].split("-"))
    assert 0 < lo <= float(cells[4]) <= hi and float(cells[6]) > 0 and float(cells[7]) > 0
    assert text.startswith("# python benchmarks/interleaved.py --costmap")
    assert "the machine at the end" in text and not list(tmp_path.glob("*.tmp"))
