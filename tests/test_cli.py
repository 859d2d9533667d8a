"""The astar-study command line, run as a subprocess, and run_scenarios."""

import os
import subprocess
import sys

import pytest

import astar_study as ast

ARENA = str(ast.data_path("movingai", "arena.map"))
ARENA_SCEN = str(ast.data_path("movingai", "arena.map.scen"))
DEPOT = str(ast.data_path("ros", "depot.yaml"))
DEPOT_PGM = str(ast.data_path("ros", "depot.pgm"))


def cli(*args, cwd=None):
    env = dict(os.environ)
    return subprocess.run([sys.executable, "-m", "astar_study", *args], capture_output=True,
                          text=True, env=env, cwd=cwd, timeout=600)


def test_scen_summary_and_csv(tmp_path):
    out = tmp_path / "arena.csv"
    r = cli("scen", ARENA, ARENA_SCEN, "--algorithm", "astar", "modified_astar", "--limit", "40",
            "--csv", str(out))
    assert r.returncode == 0, r.stderr
    assert "astar" in r.stdout and "matches_optimal" in r.stdout
    import pandas as pd

    df = pd.read_csv(out)
    assert len(df) == 80 and df[df.algorithm == "astar"].matches_optimal.all()


def test_scen_exits_1_when_an_optimal_algorithm_misses(tmp_path):
    bad = tmp_path / "arena.map.scen"
    lines = open(ARENA_SCEN).read().splitlines()
    fields = lines[5].split("\t")
    fields[8] = str(float(fields[8]) + 1.0)  # a wrong optimum
    bad.write_text("\n".join([lines[0], "\t".join(fields)]) + "\n")
    r = cli("scen", ARENA, str(bad))
    assert r.returncode == 1
    assert "missed the optimum" in r.stderr


def test_scen_repeated_flag():
    r = cli("scen", ARENA, ARENA_SCEN, "-a", "astar", "-a", "jps", "--limit", "10")
    assert r.returncode == 0, r.stderr
    assert "jps" in r.stdout and "astar" in r.stdout


def test_search_show():
    r = cli("search", ARENA, "--start", "3,3", "--goal", "40,20", "--show")
    if r.returncode != 0 and "No module named" in r.stderr:
        pytest.skip("viz module missing")
    assert r.returncode == 0, r.stderr
    assert "found=True" in r.stdout
    assert "S" in r.stdout and "G" in r.stdout


@pytest.mark.parametrize(
    "args, message",
    [
        (("search", ARENA, "--start", "3,3", "--goal", "40,x"), "ROW,COL"),
        (("search", ARENA, "--start", "0,0", "--goal", "40,20"), "obstacle"),
        (("search", ARENA, "--start", "3,3", "--goal", "400,20"), "outside"),
        (("search", "no/such.map", "--start", "3,3", "--goal", "4,4"), "cannot read"),
        (("search", ARENA, "--start", "3,3", "--goal", "4,4", "-a", "dfs"), "invalid choice"),
        (("scen", ARENA, ARENA, "--limit", "3"), "version"),
        (("scen", ARENA, ARENA_SCEN, "--limit", "0"), "limit"),
        (("scen", ARENA, ARENA_SCEN, "--buckets", "999"), "buckets"),
        (("scen", ARENA, ARENA_SCEN, "--limit", "3", "--csv", "table"), "does not end in .csv"),
        (("search", DEPOT, "--start-xy", "90,13", "--goal-xy", "28,2"), "outside the map"),
        (("search", DEPOT, "--start-xy", "9,13", "--goal-xy", "28,y"), "X,Y"),
        (("search", DEPOT, "--goal-xy", "28,2"), "give one of --start"),
        (("search", DEPOT, "--start", "1,1", "--start-xy", "1,1", "--goal-xy", "28,2"),
         "give one of --start"),
        (("search", ARENA, "--start-xy", "1,1", "--goal", "3,3"), "needs a ROS map"),
        (("search", DEPOT, "--start-xy", "9,13", "--goal-xy", "28,2", "--radius", "-1"),
         "--radius must be >= 0"),
        (("search", DEPOT, "--start-xy", "9,13", "--goal-xy", "28,2", "--resolution", "1"),
         "a ROS map has its own"),
        (("search", DEPOT, "--start-xy", "9,13", "--goal-xy", "15.5,3.5", "--radius",
          "0.3"), "obstacle"),
        (("frobnicate",), "invalid choice"),
        ((), "required"),
    ],
)
def test_errors_are_one_line_exit_2(args, message):
    r = cli(*args)
    assert r.returncode == 2, (r.stdout, r.stderr)
    assert message in r.stderr
    assert "Traceback" not in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1


def test_search_on_a_ros_map_in_metres_with_inflation(tmp_path):
    figure = tmp_path / "depot.png"
    args = ("search", DEPOT, "--start-xy", "9,13", "--goal-xy", "28,2", "-a", "astar")
    plain = cli(*args)
    inflated = cli(*args, "--radius", "0.25", "--figure", str(figure))
    assert plain.returncode == 0 and inflated.returncode == 0, inflated.stderr
    rosmap = ast.read_ros_map(DEPOT)
    start, goal = rosmap.world_to_cell(9, 13), rosmap.world_to_cell(28, 2)
    for r, grid in ((plain, rosmap.grid), (inflated, ast.inflate(rosmap.grid, 5.0))):
        ref = ast.search(grid, start, goal, "astar", "movingai")
        assert f"expanded={ref.expanded} " in r.stdout
        assert f"length_m={ref.length * 0.05:.6g} " in r.stdout
    assert figure.stat().st_size > 10_000  # a drawn PNG


def test_search_on_an_image_map_and_show():
    r = cli("search", DEPOT_PGM, "--start", "150,50", "--goal", "266,560", "--show")
    assert r.returncode == 0, r.stderr
    ref = ast.search(ast.read_image_map(DEPOT_PGM), (150, 50), (266, 560), "astar",
                     "movingai")
    assert f"expanded={ref.expanded} " in r.stdout
    assert "too wide to print" in r.stderr  # 604 columns


def test_help():
    for args in ((), ("scen",), ("search",), ("reproduce",)):
        r = cli(*args, "--help")
        assert r.returncode == 0 and "usage" in r.stdout


def test_run_scenarios_matches_and_selects():
    df = ast.run_scenarios(ARENA, ARENA_SCEN, ["astar", "weighted_astar"], limit=30,
                           timing=False, progress=False)
    assert len(df) == 60
    assert df[df.algorithm == "astar"].matches_optimal.all()
    assert df.bucket.nunique() > 3  # spread over the buckets
    one = ast.run_scenarios(ARENA, ARENA_SCEN, ["astar"], buckets=[2], timing=False,
                            progress=False)
    assert set(one.bucket) == {2}
    with pytest.raises(ast.ScenarioFormatError, match="scenarios name map"):
        ast.run_scenarios(str(ast.data_path("movingai", "8room_000.map")), ARENA_SCEN)
