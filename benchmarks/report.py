"""``bench.md``: the bench's figures as markdown (machine header, the table, the targets,
memory, batch and start-up), and the atomic writes of every output file."""

from __future__ import annotations

import math
import statistics
from pathlib import Path

import numpy as np

from astar_study.study.outputs import atomic_file
from machine import reference_text, steal_text
from peers import OUR_ORDER, OURS_ASTAR, OURS_KERNEL, PLAIN, engines
from targets import (
    PREMISE_EXP_PER_S,
    TARGET_CSTAR,
    TARGET_EXP_PER_S,
    TARGET_PATHFINDING,
    TARGET_PYASTAR2D,
    TARGET_PYASTAR2D_COSTMAP,
    TARGET_SCIPY,
)

TABLE_COLUMNS = [
    ("rule", "rule"), ("size", "size"), ("density", "density"), ("engine", "engine"),
    ("queries_label", "queries"), ("median_ms", "median ms/query"),
    ("build_ms", "build ms (apart)"), ("exp_per_s", "expansions/s"),
    ("ratio_to_ours", "time / ours (median)"), ("costs_agree", "costs agree"),
    ("excess_max", "cost excess (max)"),
]

INTRO = (
    " (see `benchmarks/README.md` for what is timed and how). Rules: `octile/no-corner-cut` ="
    " MOVINGAI (8 neighbours, diagonal sqrt 2, no corner cutting); `octile/corner-cut` = the "
    "same with corners cut; `unit-diagonal/corner-cut` = pyastar2d's rule (every move 1, "
    "corners cut, Chebyshev h); `costmap/...` = the same corner-cutting rules on a seeded "
    "costmap (integer cell costs 1 to 9), a move costing its step times the cost of the "
    "cell entered (`.../mean`: times the mean of its two cells, scikit-image's "
    "`MCP_Geometric` rule). Every path is checked move by move under its row's rule and "
    "its exact cost recomputed: \"costs agree\" = equal to the optimum (scipy's Dijkstra where "
    "it runs, else our A*) for an exact engine, within its documented bound for one that only"
    " approximates the rule, whose largest excess over the optimum (relative) is \"cost "
    "excess\" (see the notes below the table). Times are medians per query over the seeded "
    "instances of a cell (corner to corner, solvable under the row's rule); \"time / ours\" is "
    "the engine's time over our `astar_study.search` A* time on the same instance, median "
    "over instances (> 1: ours is faster). \"(kernel)\" rows are timed by "
    "`astar_study.time_query`, the query repeated inside one jitted call and divided. \"1*\" "
    "queries: a slow peer timed on one instance, once."
)


def write_atomic(path: Path, text: str) -> Path:
    """Write ``text`` to ``path`` through a temporary file in the same directory."""
    with atomic_file(path) as tmp:
        Path(tmp).write_text(text)
    return Path(path)


def csv_text(rows: list) -> str:
    """``rows`` (dicts) as CSV text, one column per key."""
    import pandas as pd

    return pd.DataFrame(rows).to_csv(index=False)


def _fmt(v, nd=3):
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return ""
    if isinstance(v, (bool, np.bool_)):
        return "yes" if v else "**NO**"
    if isinstance(v, (np.integer,)):
        return str(int(v))
    if isinstance(v, (float, np.floating)):
        v = float(v)
        if abs(v) >= 1e5:
            return f"{v:.3g}"
        return f"{v:.{nd}g}" if abs(v) < 1 else f"{v:.{max(nd, len(str(int(abs(v)))))}g}"
    return str(v)


def markdown_table(rows: list, columns: list) -> str:
    """A GitHub markdown table of ``rows`` (dicts) with ``columns`` = [(key, header)]."""
    head = "| " + " | ".join(h for _, h in columns) + " |"
    sep = "|" + "|".join("---" for _ in columns) + "|"
    body = ["| " + " | ".join(_fmt(r.get(k)) for k, _ in columns) + " |" for r in rows]
    return "\n".join([head, sep] + body)


def target_rows(rows: list) -> list:
    """The performance targets (:mod:`targets`) next to the figures of this run (where the
    run has them): one row per target and size, the median over the densities run, with
    their range."""
    def pick(rule, engine, size):
        return [r for r in rows if r["rule"] == rule and r["engine"] == engine
                and r["size"] == size]

    def row(target, wanted, values, ok):
        values = [float(v) for v in values]
        mid = statistics.median(values)
        span = f"{min(values):.3g} - {max(values):.3g}" if len(values) > 1 else ""
        return dict(target=target, wanted=wanted, achieved=mid, range=span,
                    met=all(ok(v) for v in values))

    sizes = sorted({int(r["size"]) for r in rows})
    out = []
    for engine in (OURS_KERNEL, OURS_ASTAR):
        got = [r["exp_per_s"] for r in pick("octile/no-corner-cut", engine, 1024)
               if abs(r["density"] - 0.2) < 1e-9]
        if got:
            out.append(row(f"A* expansions/s, MOVINGAI, 1024, 20 % ({engine})",
                           f">= {TARGET_EXP_PER_S:.3g}", got,
                           lambda v: v >= TARGET_EXP_PER_S))
    for rule, what, want in (("unit-diagonal/corner-cut", "its rule", TARGET_PYASTAR2D),
                             ("costmap/unit-diagonal/corner-cut", "its rule on a costmap",
                              TARGET_PYASTAR2D_COSTMAP)):
        for size in (256, 1024):
            got = [1.0 / r["ratio_to_ours"] for r in pick(rule, "pyastar2d", size)]
            if got:
                out.append(row(f"our time / pyastar2d's, {what}, {size}", f"<= {want}", got,
                               lambda v, want=want: v <= want))
    for size, want in TARGET_CSTAR.items():
        got = [r["ratio_to_ours"] for r in pick("octile/corner-cut", "cstar run_astar_2D", size)]
        if got:
            out.append(row(f"cstar run_astar_2D time / ours, octile corner-cut, {size}",
                           f">= {want:g}", got, lambda v, want=want: v >= want))
    for engine, want in (("pathfinding AStarFinder", TARGET_PATHFINDING),
                         ("scipy dijkstra", TARGET_SCIPY)):
        for size in sizes:
            got = [r["ratio_to_ours"] for r in pick("octile/no-corner-cut", engine, size)]
            if got:
                out.append(row(f"{engine} time / ours, MOVINGAI, {size}", f">= {want:g}",
                               got, lambda v, want=want: v >= want))
    return out


def yardstick_text(rows: list) -> str:
    """The sentence that puts the 10 M target beside its own premise measured in this
    run: the straightforward Numba A* (:data:`peers.PLAIN`) on the same MOVINGAI
    1024 x 1024 / 20 % instances ("" when the run has no such row)."""
    def rate(engine):
        return next((r["exp_per_s"] for r in rows if r["engine"] == engine
                     and r["rule"] == "octile/no-corner-cut" and r["size"] == 1024
                     and abs(r["density"] - 0.2) < 1e-9), None)

    plain, ours = rate(PLAIN), rate(OURS_KERNEL)
    if not plain or not ours:
        return ""
    return (f"The target's yardstick, a straightforward Numba A* "
            f"(`astar_study.kernels.plain`), ran at {plain / 1e6:.2f} M expansions/s on the "
            f"same 1024 x 1024 / 20 % instances in this run, where the target's premise is "
            f"\"about 6 million on such a machine\"; ours (kernel) ran at "
            f"{ours / 1e6:.2f} M, {ours / plain:.2f} times the yardstick (medians). The "
            f"target asks for {TARGET_EXP_PER_S / PREMISE_EXP_PER_S:.2f} times the "
            f"premise's {PREMISE_EXP_PER_S / 1e6:g} M.")


def _header(info: dict, args_line: str) -> list:
    parts = [
        "# Speed against the peers",
        "",
        f"Generated by `python benchmarks/bench.py{args_line}`" + INTRO,
        "",
        f"Machine: {info['cpu']}, {info['cores']} cores; Python {info['python']}, numpy "
        f"{info['numpy']}, numba {info['numba']}, scipy {info['scipy']}, pyastar2d "
        f"{info['pyastar2d']}, pathfinding {info['pathfinding']}, networkx "
        f"{info['networkx']}, scikit-image {info['skimage']}, tcod {info.get('tcod')}, "
        f"cstar-pathfinding {info.get('cstar')}. Date {info['date']}, "
        f"commit {info['commit']}; load average at the start {info['load']} (other jobs "
        "on the machine slow every engine and blur the ratios).",
    ]
    if info.get("reference_start"):
        parts += ["", "The machine's own speed (`machine_reference` in "
                  "`benchmarks/machine.py`: workloads that run none of our code; a slower "
                  "machine shows more ns and fewer GB/s), at the start: "
                  f"{reference_text(info['reference_start'])}; at the end: "
                  f"{reference_text(info.get('reference_end'))}."]
    if info.get("steal_cells"):
        lo, hi = info["steal_cells"]
        parts[-1] += (f" CPU time stolen by the hypervisor during the table: "
                      f"{steal_text(info.get('steal'))} ({steal_text(lo)} to "
                      f"{steal_text(hi)} by cell; see `StealMeter`).")
    return parts


def pair_rows(rows: list) -> tuple[list, list]:
    """Peer time / ours per (rule, size, density): one row per cell with our A*'s median
    ms and one column per peer (the table's "time / ours" again, side by side).
    Returns (rows, the peers' names in the table's order)."""
    names = list(dict.fromkeys(r["engine"] for r in rows if r["engine"] not in OUR_ORDER))
    cells = {}
    for r in rows:
        cell = cells.setdefault((r["rule"], r["size"], r["density"]),
                                dict(rule=r["rule"], size=r["size"], density=r["density"]))
        if r["engine"] == OURS_ASTAR:
            cell["ours_ms"] = r["median_ms"]
        elif r["engine"] not in OUR_ORDER:
            cell[r["engine"]] = r["ratio_to_ours"]
    return list(cells.values()), names


def engine_notes(rows: list) -> list:
    """One line per engine of the run with its note (what it runs, how it is called,
    whether it is exact or how far it may approximate the rule)."""
    lines = []
    for rule in dict.fromkeys(r["rule"] for r in rows):
        present = {r["engine"] for r in rows if r["rule"] == rule}
        for e in engines(rule):
            if e.name in present and e.note:
                bound = "" if e.bound is None else " No fixed bound on the excess." \
                    if math.isinf(e.bound) else f" Bound on the excess: {e.bound:.3g}."
                lines.append(f"- `{rule}`, {e.name}: {e.note}.{bound}")
    return lines


def _table_section(rows: list) -> list:
    for r in rows:
        r["queries_label"] = f"{r['queries']}*" if r["capped"] else str(r["queries"])
    parts = ["", "## Time per query", "", markdown_table(rows, TABLE_COLUMNS)]
    pairs, names = pair_rows(rows)
    if names:
        parts += ["", "## Peer time / ours, pair by pair", "",
                  "Each peer's time over our `astar_study.search` A* time on the same "
                  "instances, median over the instances of the cell (the table's \"time / "
                  "ours\"); blank: the peer does not run under that rule.", "",
                  markdown_table(pairs, [("rule", "rule"), ("size", "size"),
                                         ("density", "density"), ("ours_ms", "ours ms")]
                                 + [(n, n) for n in names])]
    notes = engine_notes(rows)
    if notes:
        parts += ["", "## The engines", ""] + notes
    targets = target_rows(rows)
    if targets:
        parts += ["", "## Targets", "", markdown_table(targets, [
            ("target", "target"), ("wanted", "wanted"),
            ("achieved", "achieved (median over densities)"),
            ("range", "range over densities"), ("met", "met at every density")])]
    yardstick = yardstick_text(rows)
    if yardstick:
        parts += ["", yardstick]
    return parts


def _memory_section(memory: dict) -> list:
    hwm = memory["hwm_bytes_per_cell"]
    row = dict(
        what=f"one A* search, MOVINGAI, {memory['size']} x {memory['size']}, "
             f"{memory['density']:.0%}, corner to corner ({memory['expanded']} expansions)",
        maxrss=memory["maxrss_bytes_per_cell"], hwm=hwm,
        target=f"<= {memory['target_bytes_per_cell']:g}",
        met=max(memory["maxrss_bytes_per_cell"], hwm if math.isfinite(hwm) else 0.0)
        <= memory["target_bytes_per_cell"],
    )
    return ["", "## Memory", "", markdown_table([row], [
        ("what", "search"), ("maxrss", "ru_maxrss delta, bytes/cell"),
        ("hwm", "peak RSS (reset) - RSS, bytes/cell"), ("target", "target"),
        ("met", "met")]),
        "", "Measured in a fresh process: the map loaded from a `.npy` file, a warm-up "
            "search on an 8 x 8 grid, then the baseline, then the search; bytes per cell "
            "beyond the grid itself."]


def _spread(d: dict, key: str) -> str:
    """The range over paired rounds of ``d[key]`` ("" where the run has none)."""
    lo, hi = d.get(f"{key}_min"), d.get(f"{key}_max")
    return "" if lo is None else f"{lo:.2f} - {hi:.2f}"


def _speedup_row(what: str, sc: dict, side: str, target: float) -> dict:
    v = sc[f"{side}_speedup"]
    return dict(what=what, v=v, span=_spread(sc, f"{side}_speedup"), unit="x",
                target=f">= {target:g}", met=v >= target)


def _batch_rows(batch: dict) -> list:
    o, sc, want = batch["overhead"], batch["scaling"], batch["target_speedup"]
    rows = [
        _speedup_row(f"2 threads vs 1, `search_many`, {sc['queries']} queries on "
                     f"{sc['size']} x {sc['size']} maps", sc, "api", want),
        _speedup_row("2 threads vs 1, the jitted batch alone (no packing or validation)",
                     sc, "jit", want),
    ]
    if "scen_speedup" in sc:
        rows.append(_speedup_row(
            f"2 threads vs 1, `search_many`, the {sc['scen_queries']} scenarios of "
            f"{sc['scen_map']} in file order (sorted by length)", sc, "scen", want))
    if "uneven_speedup" in sc:
        rows.append(_speedup_row(
            f"2 threads vs 1, `search_many`, {sc['uneven_pairs']} {sc['uneven_large']} x "
            f"{sc['uneven_large']} maps alternating with {sc['uneven_pairs']} of "
            f"{sc['uneven_small']} x {sc['uneven_small']} (costs uneven by position)",
            sc, "uneven", want))
    if "ref_speedup" in sc:
        rows.append(dict(_speedup_row(
            "2 threads vs 1, the machine itself: a chase of dependent loads through 2 MB "
            "per thread, none of our code (what the machine allowed a memory-bound loop "
            "in the same rounds)", sc, "ref", want), target="(reference)", met=""))
    rows.append(dict(
        what=f"overhead per query, 20 x 20 maps, one thread ({o['queries']} queries: "
             f"{o['search_many_us']:.2f} us each through search_many, {o['kernel_us']:.2f} "
             "us in the jitted batch alone)",
        v=o["overhead_us"], span=_spread(o, "overhead_us"), unit="us",
        target=f"< {batch['target_overhead_us']:g} us",
        met=o["overhead_us"] < batch["target_overhead_us"]))
    return rows


def _batch_section(batch: dict) -> list:
    o, sc = batch["overhead"], batch["scaling"]
    scen = (f", the scenarios {sc['scen_1_s']:.3f} / {sc['scen_2_s']:.3f}"
            if "scen_1_s" in sc else "")
    note = (
        f"Each value is the median over {sc['repeats']} rounds of a paired figure: one "
        "round times both sides back to back in the order A, B, B, A (1 and 2 threads; "
        "search_many and the jitted batch). CPU time stolen by the hypervisor meanwhile: "
        f"{steal_text(sc.get('steal'))} (scaling), {steal_text(o.get('steal'))} "
        f"(overhead). Medians of the seconds per call: search_many {sc['api_1_s']:.3f} / "
        f"{sc['api_2_s']:.3f}, jitted batch {sc['jit_1_s']:.3f} / {sc['jit_2_s']:.3f}"
        f"{scen}. For the record, `time_query` on the same 20 x 20 maps gives "
        f"{o['time_query_us']:.2f} us per query, against {o['kernel_us']:.2f} us for the "
        "same queries, distinct, in the jitted batch: it repeats one query inside one call "
        "(caches and the branch predictor learn it), but on queries this short its call's "
        "own overhead, spread over a few repeats, counts too. Compare times from one "
        "method only.")
    return ["", "## Batch (`search_many`)", "", markdown_table(_batch_rows(batch), [
        ("what", "measure"), ("v", "value"), ("span", "range over rounds"),
        ("unit", "unit"), ("target", "target"), ("met", "met")]), "", note]


def _startup_section(startup: dict) -> list:
    parts = ["", "## Start-up", "", markdown_table([
        dict(what="empty NUMBA_CACHE_DIR (cold)", s=startup["cold_s"],
             target=f"< {startup['target_cold_s']:g} s",
             met=startup["cold_s"] < startup["target_cold_s"]),
        dict(what=f"warm cache (median of {startup['warm_runs']})", s=startup["warm_s"],
             target=f"< {startup['target_warm_s']:g} s",
             met=startup["warm_s"] < startup["target_warm_s"]),
    ], [("what", "run"), ("s", "wall seconds"), ("target", "target"), ("met", "met")]),
        "", "Wall time of a fresh `python -c` (interpreter start-up included) that imports "
            "the package and runs the first search of astar, bfs, modified_astar, jps, "
            "theta_star and search_many on an 8 x 8 grid. CPU time stolen by the "
            f"hypervisor: {steal_text(startup.get('cold_steal'))} (cold), "
            f"{steal_text(startup.get('warm_steal'))} (warm). "
            "Seconds per step, seen from inside the process:"]
    for label, key in (("cold", "cold_steps"), ("warm", "warm_steps")):
        steps = startup.get(key) or {}
        parts.append(f"- {label}: " + ", ".join(f"{k} {v:.2f}" for k, v in steps.items()))
    return parts


def render_markdown(info: dict, rows: list | None, memory: dict | None,
                    startup: dict | None, args_line: str,
                    batch: dict | None = None) -> str:
    """bench.md: machine header, the table, the targets, memory, batch and start-up
    (each section only where its figures are given)."""
    parts = _header(info, args_line)
    if rows:
        parts += _table_section(rows)
    if memory:
        parts += _memory_section(memory)
    if batch:
        parts += _batch_section(batch)
    if startup:
        parts += _startup_section(startup)
    return "\n".join(parts) + "\n"
