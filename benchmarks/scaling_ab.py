"""``search_many``'s speed-up on 2 threads over 1 for two checkouts, in alternating processes.

Each run is a fresh ``python -c`` with ``PYTHONPATH`` set to one checkout and a Numba
cache of that checkout's own (kept across its runs, so only its first run compiles). It
builds seeded batches with NumPy alone (no helper of either checkout, so any two versions
of the package compare), warms ``search_many`` up, then times each batch on 1 and 2
threads (``numba.set_num_threads``) in the order 1, 2, 2, 1 for ``--rounds`` rounds and
prints the median of the rounds' speed-ups. Runs alternate old, new, new, old, ... so
that a slow spell of the shared machine's second core falls on both sides.

Run::

    python benchmarks/scaling_ab.py /tmp/old [NEW] --pairs 3

Batches: ``uneven``, 16 maps of 512 x 512 alternating with 16 of 64 x 64 (bench.py's
uneven batch), and ``even``, 64 maps of 256 x 256; 20 % random obstacles, corner to
corner under MOVINGAI A*. Prints each run's speed-ups, then per side and batch the
median and range over its runs.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parents[1]

CHILD = """
import json, statistics, time
import numba, numpy as np
import astar_study as ast
rng = np.random.default_rng(0)
def batch(sizes):
    g, s, t = [], [], []
    for n in sizes:
        m = rng.random((n, n)) < 0.2
        m[0, 0] = m[n - 1, n - 1] = False
        g.append(m); s.append((0, 0)); t.append((n - 1, n - 1))
    return g, s, t
batches = {"uneven": batch([512, 64] * 16), "even": batch([256] * 64)}
def run(b, k):
    numba.set_num_threads(k)
    t0 = time.perf_counter()
    ast.search_many(*b, "astar", "movingai")
    return time.perf_counter() - t0
out = {}
for name, b in batches.items():
    run(b, 1); run(b, 2)
    r = []
    for _ in range(ROUNDS):
        a = run(b, 1); c = run(b, 2); c2 = run(b, 2); a2 = run(b, 1)
        r.append((a + a2) / (c + c2))
    out[name] = statistics.median(r)
print(json.dumps(out))
"""


def one_run(checkout: Path, cache: str, rounds: int) -> dict:
    """The speed-ups of one fresh process of ``checkout``."""
    env = dict(os.environ, PYTHONPATH=str(checkout), NUMBA_CACHE_DIR=cache)
    proc = subprocess.run([sys.executable, "-c", CHILD.replace("ROUNDS", str(rounds))],
                          env=env, capture_output=True, text=True)
    if proc.returncode != 0:
        raise SystemExit(f"{checkout}: the run failed:\n{proc.stderr[-2000:]}")
    return json.loads(proc.stdout.strip().splitlines()[-1])


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("old", type=Path)
    p.add_argument("new", type=Path, nargs="?", default=HERE)
    p.add_argument("--pairs", type=int, default=3, help="runs per side (default 3)")
    p.add_argument("--rounds", type=int, default=7, help="rounds per run (default 7)")
    a = p.parse_args(argv)
    sides = {"old": a.old.resolve(), "new": a.new.resolve()}
    for side, checkout in sides.items():
        if not (checkout / "astar_study" / "__init__.py").is_file():
            raise SystemExit(f"{side}: {checkout} holds no astar_study/ package")
    results = {side: [] for side in sides}
    with tempfile.TemporaryDirectory(prefix="nc-scaling-") as tmp:
        caches = {side: os.path.join(tmp, side) for side in sides}
        for i in range(a.pairs):
            for side in (("old", "new") if i % 2 == 0 else ("new", "old")):
                got = one_run(sides[side], caches[side], a.rounds)
                results[side].append(got)
                print(f"run {i + 1} {side}: " + ", ".join(f"{k} {v:.2f}x"
                                                          for k, v in got.items()),
                      flush=True)
    print(f"\n2 threads vs 1, median of {a.rounds} rounds per run; per side the median "
          f"(range) over {a.pairs} runs")
    for side in sides:
        parts = []
        for name in results[side][0]:
            vals = [r[name] for r in results[side]]
            parts.append(f"{name} {statistics.median(vals):.2f}x "
                         f"({min(vals):.2f}-{max(vals):.2f})")
        print(f"{side}: " + ", ".join(parts))
    return 0


if __name__ == "__main__":
    sys.exit(main())
