"""The machine a benchmark ran on: what it is, how fast it was, and how much of it we had.

- :func:`machine_info`: CPU model, cores, load average, library versions, date and the
  checkout's git commit.
- :class:`StealMeter`: the share of the CPU time that the hypervisor gave to other guests
  while a block ran (Linux ``/proc/stat``).
- :func:`machine_reference`: three fixed workloads that run none of our code (the
  interpreter's speed, memory bandwidth, memory latency), taken at the start and the end
  of a run.

Every script of ``benchmarks/`` prints these beside its timings, so that a reader can tell
a slow machine from slow code.
"""

from __future__ import annotations

import datetime as _dt
import os
import platform
import subprocess
import timeit
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path

import numba
import numpy as np

#: The checkout these scripts belong to (``benchmarks/`` is one of its folders): where the
#: bench finds ``data/`` and writes its results, whatever the current folder.
REPO = Path(__file__).resolve().parent.parent

#: Peer modules and the distributions that provide them, for the version line.
PEER_DISTRIBUTIONS = (("pyastar2d", "pyastar2d"), ("pathfinding", "pathfinding"),
                      ("networkx", "networkx"), ("skimage", "scikit-image"),
                      ("tcod", "tcod"), ("cstar", "cstar-pathfinding"))


def cpu_jiffies(path: str = "/proc/stat") -> tuple | None:
    """(stolen, wanted) CPU time of all CPUs since boot, in jiffies, from the ``cpu`` line
    of ``/proc/stat`` (Linux), or None where it cannot be read.

    ``stolen`` is the time a virtual CPU was ready to run while the hypervisor ran
    something else; ``wanted`` is every non-idle time, stolen included (user, nice,
    system, irq, softirq, steal: a CPU with nothing to run accrues no steal, so idle time
    is left out)."""
    try:
        with open(path) as fh:
            fields = fh.readline().split()
        # user nice system idle iowait irq softirq steal (guest time is inside user)
        user, nice, system, _idle, _iowait, irq, softirq, steal = map(int, fields[1:9])
    except (OSError, ValueError):
        return None
    if fields[0] != "cpu":
        return None
    return steal, user + nice + system + irq + softirq + steal


class StealMeter:
    """The share of the CPU time wanted while a ``with`` block ran that the hypervisor
    gave to others (``share``, from :func:`cpu_jiffies`; None where that is unknown or
    nothing ran). A few per cent is usual on a shared VM; tens of per cent mean the
    machine was busy elsewhere, and every time measured in the block is inflated."""

    def __init__(self, path: str = "/proc/stat"):
        self.path = path
        self.share: float | None = None

    def __enter__(self) -> StealMeter:
        self._before = cpu_jiffies(self.path)
        return self

    def __exit__(self, *exc) -> bool:
        after = cpu_jiffies(self.path)
        if self._before is not None and after is not None and after[1] > self._before[1]:
            self.share = (after[0] - self._before[0]) / (after[1] - self._before[1])
        return False


def steal_text(share: float | None) -> str:
    """A :class:`StealMeter` share as text: ``"1.6 %"``, or ``"unknown"`` where the
    machine does not report stolen time (``None``)."""
    return "unknown" if share is None else f"{100 * share:.1f} %"


def _python_loop(n: int) -> int:
    s = 0
    for i in range(n):
        s += i & 7
    return s


@numba.njit(cache=False)
def chase(nxt: np.ndarray, steps: int) -> int:
    """Follow ``steps`` links of the permutation ``nxt``: one dependent load per step."""
    i = 0
    for _ in range(steps):
        i = nxt[i]
    return i


@numba.njit(parallel=True, cache=False)
def chase_rows(nxt_rows: np.ndarray, steps: int) -> np.ndarray:
    """:func:`chase` through each row of ``nxt_rows`` (one permutation per row), the rows
    spread over Numba's threads by ``prange``: the same work on 1 thread or 2, none of it
    ours, so its 2-thread speed-up is what the machine allows a memory-bound loop at that
    moment."""
    out = np.empty(nxt_rows.shape[0], np.int64)
    for r in numba.prange(nxt_rows.shape[0]):
        i = 0
        for _ in range(steps):
            i = nxt_rows[r, i]
        out[r] = i
    return out


def machine_reference(repeats: int = 5, seed: int = 0) -> dict:
    """The machine's own speed, by three fixed workloads that run none of our code: a
    pure-Python loop (ns per iteration: the interpreter, i.e. the core's clock), one
    copy of a 64 MB array (GB/s read + written: memory bandwidth), and a chase of 2**20
    random links through a 32 MB int64 permutation (ns per dependent load: memory
    latency, which the A* loop waits on at 1024 x 1024). Best of ``repeats`` each.

    A VM's speed can drift within an hour in ways its stolen time (:class:`StealMeter`)
    does not show; these figures, taken at the start and the end of a run, say how fast
    the machine was.
    """
    def best(fn):  # timeit's own loop: the fastest of ``repeats`` single calls
        return min(timeit.repeat(fn, number=1, repeat=repeats))

    n_loop = 1_000_000
    a = np.ones(8 * 2**20)  # 64 MB
    b = np.empty_like(a)
    nxt = np.random.default_rng(seed).permutation(4 * 2**20).astype(np.int64)  # 32 MB
    steps = 2**20
    chase(nxt, 16)  # compile outside the timing
    return dict(python_loop_ns=best(lambda: _python_loop(n_loop)) / n_loop * 1e9,
                copy_gb_s=2 * a.nbytes / best(lambda: np.copyto(b, a)) / 1e9,
                chase_ns=best(lambda: chase(nxt, steps)) / steps * 1e9)


def reference_text(ref: dict | None) -> str:
    """A :func:`machine_reference` reading as one line of text (``"not measured"`` for
    none), as the bench's markdown and the benchmark scripts print it."""
    if not ref:
        return "not measured"
    return (f"Python loop {ref['python_loop_ns']:.1f} ns/iteration, copy "
            f"{ref['copy_gb_s']:.1f} GB/s, dependent load {ref['chase_ns']:.1f} ns")


def _cpu_model() -> str:
    try:
        with open("/proc/cpuinfo") as fh:
            for line in fh:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def _versions() -> dict:
    import scipy

    out = {"python": platform.python_version(), "numpy": np.__version__,
           "numba": numba.__version__, "scipy": scipy.__version__}
    for module, dist in PEER_DISTRIBUTIONS:
        try:
            out[module] = version(dist)
        except PackageNotFoundError:
            out[module] = "not installed"
    return out


def git_commit(repo: Path = REPO) -> str:
    """The short commit of ``repo``, with ``" (package sources modified)"`` when
    ``astar_study/`` differs from it, or ``"unknown"`` outside a git checkout."""
    try:
        commit = subprocess.run(["git", "-C", str(repo), "rev-parse", "--short", "HEAD"],
                                capture_output=True, text=True, check=True).stdout.strip()
        dirty = subprocess.run(["git", "-C", str(repo), "status", "--porcelain",
                                "astar_study"], capture_output=True, text=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"
    return commit + (" (package sources modified)" if dirty else "")


def machine_info() -> dict:
    """CPU model, cores, load average, versions, date and git commit of this run."""
    try:
        load = "{:.2f} {:.2f} {:.2f}".format(*os.getloadavg())
    except OSError:
        load = "unknown"
    return dict(date=_dt.datetime.now().astimezone().isoformat(timespec="seconds"),
                cpu=_cpu_model(), cores=os.cpu_count(), load=load, commit=git_commit(),
                **_versions())
