"""The experiment runner on a real Dask cluster (docs/cluster.md).

A ``LocalCluster`` of two worker *processes* (one thread each) runs the chunks of
:func:`astar_study.run_experiment` through ``client.get_executor()``; the table must equal
the in-process run exactly, column by column (``time_s`` aside: timing is off).

Needs the optional extra: ``pip install -e ".[distributed]"`` (``make test`` installs it);
skipped without it.

Start-up order matters for speed: the in-process run goes first, so the kernels are
compiled (or loaded) once in this process and written to the Numba cache; the workers,
spawned afterwards with the same ``NUMBA_CACHE_DIR``, load them from there instead of
compiling them again, each on its own.

Workers are started with ``spawn``, never ``fork``: Numba's OpenMP threading layer (the
one ``search_many`` runs on here) is not fork-safe once it has been started, and this
process has started it by then. ``spawn`` is the default of recent ``distributed``; it is
set explicitly so a site config cannot switch it to ``fork``.
"""

from __future__ import annotations

import logging

import numpy as np
import pandas as pd
import pytest

import astar_study as ast

distributed = pytest.importorskip("distributed")
dask = pytest.importorskip("dask")

ALGORITHMS = ["astar", "improved_astar", "modified_astar", "dijkstra"]


def _instances():
    """A few dozen seeded instances: three sizes and densities, corner-to-corner and
    random endpoints, and a group sharing one grid object (as a map's scenarios do)."""
    insts = []
    insts += ast.random_instances((24, 24), 0.2, range(12), name="corner24")
    insts += ast.random_instances((40, 32), 0.3, range(12), random_endpoints=True,
                                  name="free40")
    insts += ast.random_instances((17, 53), 0.1, range(6), name="wide17")
    shared = ast.random_grid((48, 48), 0.25, seed=99)
    rng = np.random.default_rng(5)
    for k in range(8):
        s = ast.random_free_cell(shared.grid, rng)
        t = ast.random_free_cell(shared.grid, rng)
        insts.append(ast.Instance(f"shared-{k}", shared.grid, s, t, dict(seed=99, density=0.25)))
    return insts


@pytest.fixture(scope="module")
def in_process():
    insts = _instances()
    df = ast.run_experiment(insts, ALGORITHMS, "thesis", timing=False, progress=False)
    return insts, df


@pytest.fixture(scope="module")
def client(in_process):  # after in_process: the kernels are in the Numba cache by now
    from dask.distributed import Client, LocalCluster

    with dask.config.set({"distributed.worker.multiprocessing-method": "spawn"}):
        with LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                          dashboard_address=None, silence_logs=logging.ERROR) as cluster, \
                Client(cluster) as cl:
            # Load the kernels in both workers before anything is timed or scheduled.
            cl.run(ast.search_many, np.zeros((2, 2), bool), [(0, 0)], [(1, 1)], "astar",
                   "thesis")
            yield cl


def _columns(df):
    return [c for c in df.columns if c != "time_s"]


def test_workers_are_spawned_processes(client):
    import os
    from pathlib import Path

    import numba

    pids = client.run(os.getpid)
    assert len(set(pids.values())) == 2 and os.getpid() not in pids.values()
    for pid in pids.values():
        cmdline = Path(f"/proc/{pid}/cmdline")
        if cmdline.exists():  # Linux: a spawned child runs multiprocessing's spawn_main
            assert b"spawn_main" in cmdline.read_bytes(), "worker was not spawned"
    # search_many ran its parallel kernel in each worker (threading_layer raises before).
    layers = client.run(numba.threading_layer)
    assert len(layers) == 2


def test_dask_executor_equals_in_process(client, in_process):
    insts, df = in_process
    with distributed.get_task_stream(client) as ts:
        dist = ast.run_experiment(insts, ALGORITHMS, "thesis", timing=False,
                                  executor=client.get_executor(), chunk_size=5,
                                  progress=False)
    assert len(dist) == len(insts) * len(ALGORITHMS)
    assert list(dist.columns) == list(df.columns)
    pd.testing.assert_frame_equal(df[_columns(df)], dist[_columns(dist)])
    assert dist["time_s"].isna().all()
    # Every chunk ran as one task on a worker, and both workers took part.
    chunks = [t for t in ts.data if str(t["key"]).startswith("_chunk_rows")]
    assert len(chunks) == -(-len(insts) // 5)
    assert len({t["worker"] for t in chunks}) == 2


def test_dask_executor_scenarios(client):
    """The scenario entry point ships one map per chunk and matches in-process too."""
    path = ast.data_path("movingai", "arena.map")
    scen = ast.data_path("movingai", "arena.map.scen")
    kw = dict(algorithms=("astar", "dijkstra"), limit=60, timing=False, progress=False)
    here = ast.run_scenarios(path, scen, **kw)
    there = ast.run_scenarios(path, scen, executor=client.get_executor(), **kw)
    pd.testing.assert_frame_equal(here[_columns(here)], there[_columns(there)])
    assert there["matches_optimal"].all()
