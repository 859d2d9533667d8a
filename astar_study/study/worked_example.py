"""The thesis's worked example (§4.3): the open list after each expansion, rebuilt from a
search's trace, and set beside the lists the thesis prints.

References
----------
Thesis §4.3 (the worked example's open lists after the initiation, step 1 and step 2).
"""

from __future__ import annotations

import numpy as np

from ..conventions import TieBreak
from ..errors import AstarStudyError, TraceError
from ..lazy import pd
from ..results import SearchResult, trace_of

__all__ = ["open_list_after_steps", "compare_open_list"]

#: Tie rules of the open list (as :class:`~astar_study.Conventions` ``tie_break``).
TIE_BREAKS = tuple(rule.name.lower() for rule in TieBreak)

_OPEN_COLUMNS = ["position", "row", "col", "parent_row", "parent_col", "g", "h", "h_parent",
                 "V", "f", "event", "seq"]


def _tie_key(tie_break: str, entry: dict) -> tuple:
    """The sort key among equal f: the kernel's tie rule, then insertion order (``seq``)."""
    if tie_break == "lifo":
        return (0.0, -entry["seq"])
    if tie_break == "larger_g":
        return (-entry["g"], entry["seq"])
    if tie_break == "smaller_h":
        return (entry["h"], entry["seq"])
    return (0.0, entry["seq"])


def open_list_after_steps(trace, tie_break: str | None = None,
                          one_based: bool = False) -> list:
    """The open list after each expansion, rebuilt from a search's trace.

    Each cell has at most one live entry (the kernel's open list: an improved entry
    replaces the old one). A ``push``, ``update`` or ``reopen`` event adds or replaces
    the live entry of its cell; a ``pop`` removes it.

    Parameters
    ----------
    trace : SearchResult or DataFrame
        A result computed with ``trace=True``, or its ``trace``.
    tie_break : {"fifo", "lifo", "larger_g", "smaller_h"}, optional
        Order among equal f, as the kernel's: FIFO = first inserted first. Default: the
        result's conventions (``"fifo"`` for a bare trace or a bfs result).
    one_based : bool, default False
        Report cells and parents 1-based, as the thesis prints them (§4.3).

    Returns
    -------
    list of DataFrame
        Element ``k`` is the open list after the ``k``-th expansion, element 0 the one
        before any (the start alone); ``len == number of expansions + 1``. Columns:
        ``position`` (1 = next to be popped), ``row``, ``col``, ``parent_row``,
        ``parent_col`` (nullable ``Int64``, ``<NA>`` for the start), ``g``, ``h``,
        ``h_parent``, ``V``, ``f``, ``event`` (how the entry got there: push, update or
        reopen), ``seq`` (the event's index in the trace, i.e. insertion order). Sorted
        by f, then the tie rule.

    References
    ----------
    Thesis §4.3: the lists printed after the initiation, step 1 and step 2.

    Examples
    --------
    >>> import astar_study as ast
    >>> ex = ast.paper.worked_example_grid()
    >>> res = ast.search(ex["grid"], ex["start"], ex["goal"], "improved_astar", trace=True)
    >>> lists = open_list_after_steps(res, one_based=True)
    >>> lists[1].f.tolist()
    [9.0, 10.0, 11.0, 12.0]
    """
    df = trace_of(trace, "open_list_after_steps")
    if tie_break is None:
        tie_break = "fifo"
        if isinstance(trace, SearchResult) and trace.algorithm != "bfs":
            tie_break = trace.conventions.tie_break
    if tie_break not in TIE_BREAKS:
        raise AstarStudyError(f"tie_break must be one of {list(TIE_BREAKS)}, got {tie_break!r}")
    need = {"parent_row", "parent_col", "g", "h", "h_parent", "V", "f"} - set(df.columns)
    if need:
        raise TraceError(f"open_list_after_steps: the trace lacks the columns {sorted(need)}")
    off = 1 if one_based else 0
    live: dict = {}
    out = []

    def snapshot():
        entries = sorted(live.values(), key=lambda e: (e["f"], *_tie_key(tie_break, e)))
        table = pd.DataFrame(entries, columns=_OPEN_COLUMNS[1:])
        table.insert(0, "position", np.arange(1, len(table) + 1))
        for col in ("row", "col"):
            table[col] = table[col].astype(np.int64) + off
        for col in ("parent_row", "parent_col"):
            vals = table[col].to_numpy(dtype=np.int64)
            table[col] = pd.array([v + off if v >= 0 else pd.NA for v in vals], dtype="Int64")
        table["seq"] = table["seq"].astype(np.int64)
        return table

    for seq, ev in enumerate(df.itertuples(index=False)):
        key = (int(ev.row), int(ev.col))
        if ev.event == "pop":
            out.append(snapshot())
            live.pop(key, None)
        elif ev.event in ("push", "update", "reopen"):
            live[key] = dict(row=key[0], col=key[1], parent_row=int(ev.parent_row),
                             parent_col=int(ev.parent_col), g=float(ev.g), h=float(ev.h),
                             h_parent=float(ev.h_parent), V=float(ev.V), f=float(ev.f),
                             event=ev.event, seq=seq)
    out.append(snapshot())
    return out


def compare_open_list(ours: pd.DataFrame, printed: pd.DataFrame) -> pd.DataFrame:
    """Set an open list rebuilt from a trace beside one printed in the thesis.

    Parameters
    ----------
    ours : DataFrame
        One element of :func:`open_list_after_steps` (in the same coordinates as
        ``printed``: pass ``one_based=True`` for the thesis's lists).
    printed : DataFrame
        The thesis's entries of the same step, e.g. ``paper.worked_example()`` filtered
        on ``step``: columns ``order``, ``cell_row``, ``cell_col``, ``parent_row``,
        ``parent_col``, ``g``, ``h``, ``h_parent``, ``f`` and optionally ``note``.

    Returns
    -------
    DataFrame
        One row per cell in either list, in the thesis's order (ours-only rows last):
        ``cell``, ``thesis_order``, ``our_order``, ``thesis_parent``, ``our_parent``, then
        ``thesis_*`` / ``our_*`` for ``g``, ``h``, ``h_parent``, ``f``, and ``match``:
        ``"match"`` (same parent, g, h, h(p) and f, and the same rank among the matching
        cells of both lists), ``"match, order differs"`` (same values, another rank: a tie
        broken the other way),
        ``"mismatch: <fields>"``, ``"only in thesis"`` or ``"only in ours"``; and the
        thesis's ``note``.
    """
    need = {"order", "cell_row", "cell_col", "parent_row", "parent_col", "g", "h",
            "h_parent", "f"}
    missing = need - set(printed.columns)
    if missing:
        raise AstarStudyError(f"printed lacks the columns {sorted(missing)}")

    def cell(r, c):
        if pd.isna(r) or pd.isna(c):
            return ""
        return f"({int(r)},{int(c)})"

    rows = []
    mine = {(int(e.row), int(e.col)): e for e in ours.itertuples(index=False)}
    seen = set()
    for p in printed.sort_values("order").itertuples(index=False):
        key = (int(p.cell_row), int(p.cell_col))
        e = mine.get(key) if key not in seen else None
        seen.add(key)
        row = dict(cell=cell(*key), thesis_order=int(p.order),
                   thesis_parent=cell(p.parent_row, p.parent_col))
        for col in ("g", "h", "h_parent", "f"):
            row[f"thesis_{col}"] = float(getattr(p, col))
        if e is None:
            row.update(our_order=pd.NA, our_parent="", match="only in thesis")
        else:
            row.update(our_order=int(e.position), our_parent=cell(e.parent_row, e.parent_col))
            for col in ("g", "h", "h_parent", "f"):
                row[f"our_{col}"] = float(getattr(e, col))
            wrong = [c for c in ("g", "h", "h_parent", "f")
                     if row[f"thesis_{c}"] != row[f"our_{c}"]]
            if row["thesis_parent"] != row["our_parent"]:
                wrong.insert(0, "parent")
            if wrong:
                row["match"] = "mismatch: " + ", ".join(wrong)
            else:
                row["match"] = "match"
        row["note"] = str(getattr(p, "note", "") or "")
        rows.append(row)
    # Order: compare ranks among the cells in both lists, so that one extra or missing
    # entry does not shift every later one.
    both = [r for r in rows if r["match"] == "match"]
    by_ours = sorted(both, key=lambda r: r["our_order"])
    for r, r_ours in zip(both, by_ours):
        if r is not r_ours:
            r["match"] = "match, order differs"
    for key, e in mine.items():
        if key in seen:
            continue
        row = dict(cell=cell(*key), thesis_order=pd.NA, thesis_parent="",
                   our_order=int(e.position), our_parent=cell(e.parent_row, e.parent_col),
                   match="only in ours", note="")
        for col in ("g", "h", "h_parent", "f"):
            row[f"our_{col}"] = float(getattr(e, col))
        rows.append(row)
    cols = ["cell", "thesis_order", "our_order", "thesis_parent", "our_parent"]
    for col in ("g", "h", "h_parent", "f"):
        cols += [f"thesis_{col}", f"our_{col}"]
    cols += ["match", "note"]
    out = pd.DataFrame(rows).reindex(columns=cols)
    for col in ("thesis_order", "our_order"):
        out[col] = out[col].astype("Int64")
    return out
