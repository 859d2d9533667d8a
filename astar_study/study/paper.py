"""The thesis's own numbers, transcribed, and tools to check them.

Everything here is read from small files shipped inside the package, under
``astar_study/study/data/paper/`` and ``astar_study/study/data/maps/`` (never from the thesis
PDF or its OCR at run time), so it works from an installed wheel as from a checkout. What
each file holds, and every transcription decision and typo, is written down in
``data/paper/README.md`` and ``data/maps/fig46_reconstructed.md`` there.

Coordinates: Chapter 5 prints 0-based (row, col) cells; §4.3 and the figures print 1-based
ones. The tables keep each as printed (see each loader); :func:`worked_example_grid` and
:func:`fig46_map` return numpy-ready **0-based** cells.

References
----------
Md. Ishrak Tawsif Nirob, "Improved A* Search Algorithm for Path Planning of Mobile Robots",
B.Sc. thesis, Daffodil International University: §4.3 (worked example), §4.4 (Fig 4.6 and
4.7), Chapter 5 (seven tests and the summary claims).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from ..errors import AstarStudyError
from ..lazy import pd

__all__ = [
    "THESIS_TO_PACKAGE",
    "METRICS",
    "SUMMARY_METHODS",
    "chapter5",
    "chapter5_wide",
    "figures",
    "summary_claims",
    "worked_example",
    "worked_example_grid",
    "fig46_map",
    "recompute_summary",
    "data_file",
]

#: Thesis algorithm names (as used in ``study/data/paper``) -> the package's algorithm names.
THESIS_TO_PACKAGE = {
    "previous_improved": "improved_astar",  # Lin et al. 2017, thesis §4.1-4.3
    "modified": "modified_astar",  # the thesis's own, §4.4-4.5
    "astar": "astar",  # §2.1
}
_PACKAGE_TO_THESIS = {v: k for k, v in THESIS_TO_PACKAGE.items()}

#: The three Chapter 5 metrics, in the order the thesis prints them.
METRICS = ("time_s", "path_length", "traversed")

#: Summary quantity (as in ``summary_claims.csv``) -> metric column.
_QUANTITY_METRIC = {"time": "time_s", "path_length": "path_length", "traversed": "traversed"}

#: Methods :func:`recompute_summary` offers.
SUMMARY_METHODS = ("mean_of_ratios", "ratio_of_means", "mean_difference")

#: Obstacles of the Fig 4.6 reconstruction that were guessed, not read from the OCR
#: (0-based (row, col)); study/data/maps/fig46_reconstructed.md gives the reasons.
_FIG46_GUESSED = ((3, 18),)

#: The transcriptions, shipped as package data (``[tool.setuptools.package-data]`` in
#: pyproject.toml), so an installed wheel carries them.
DATA_DIR = Path(__file__).resolve().parent / "data"


def data_file(*parts: str) -> Path:
    """Path of one transcription file, e.g. ``data_file("paper", "chapter5.csv")`` or
    ``data_file("maps", "fig46_reconstructed.txt")``.

    Raises
    ------
    FileNotFoundError
        If the file is missing: the installation is incomplete (reinstall the package).
    """
    path = DATA_DIR.joinpath(*parts)
    if not path.is_file():
        raise FileNotFoundError(
            f"astar_study.paper needs {path}, which is missing: it ships with the package "
            "(astar_study/study/data/), so the installation is incomplete; reinstall it "
            "(pip install astar_study, or pip install -e . in a clone)."
        )
    return path


def _paper_file(filename: str) -> Path:
    return data_file("paper", filename)


def _read_csv(filename: str) -> pd.DataFrame:
    df = pd.read_csv(_paper_file(filename))
    if "note" in df:
        df["note"] = df["note"].fillna("").astype(str)
    return df


def chapter5() -> pd.DataFrame:
    """The seven Chapter 5 tests, one row per test x algorithm x metric (63 rows).

    Returns
    -------
    DataFrame
        Columns: ``test`` (1..7), ``heading_tag`` (the number printed in parentheses after
        each heading, e.g. 2 for "Test 1: (2)"; its meaning is not stated), ``rows``,
        ``cols``, ``size`` (printed "Size of grid", = rows * cols), ``start_row``,
        ``start_col``, ``goal_row``, ``goal_col`` (0-based, as printed), ``density_printed``
        (e.g. "3%"), ``density`` (fraction), ``algorithm`` (``previous_improved``,
        ``modified``, ``astar``), ``package_algorithm`` (``improved_astar``,
        ``modified_astar``, ``astar``), ``metric`` (``time_s``, ``path_length``,
        ``traversed``), ``value`` (float, as printed), ``likely_value`` (our suggested
        correction of a likely typo, NaN elsewhere), ``note`` (str, "" if none).

    Notes
    -----
    The time unit is not printed; ``time_s`` assumes seconds. The thesis labels both grid
    dimensions "Number of row"; the second is read as columns (Tests 5 and 7 have start
    columns 47 and 54, which fit only that way). See ``study/data/paper/README.md``.

    References
    ----------
    Thesis, Chapter 5 "Results and discussions", Tests 1-7.

    Examples
    --------
    >>> df = chapter5()
    >>> df.shape[0]
    63
    >>> df.query("test == 5 and algorithm == 'astar' and metric == 'time_s'").value.item()
    0.000259
    """
    return _read_csv("chapter5.csv")


def chapter5_wide(corrected: bool = False) -> pd.DataFrame:
    """Chapter 5 as one row per test x algorithm (21 rows), one column per metric.

    Parameters
    ----------
    corrected : bool, default False
        If False, the values as printed. If True, the two likely typos are replaced by our
        suggested corrections (the ``likely_value`` column of :func:`chapter5`): Test 1
        modified time 0.00000131 -> 0.0000131 and Test 5 A* time 0.000259 -> 0.0000259.

    Returns
    -------
    DataFrame
        Columns ``test``, ``heading_tag``, ``rows``, ``cols``, ``size``, ``start_row``,
        ``start_col``, ``goal_row``, ``goal_col``, ``density``, ``algorithm``,
        ``package_algorithm``, ``time_s``, ``path_length``, ``traversed``, ``note`` (the
        notes of the three metric rows, joined, deduplicated).

    References
    ----------
    Thesis, Chapter 5.

    Examples
    --------
    >>> wide = chapter5_wide()
    >>> wide.set_index(["test", "algorithm"]).loc[(4, "modified"), "path_length"]
    np.float64(17.0)
    """
    long = chapter5()
    if corrected:
        fix = long["likely_value"].notna()
        long.loc[fix, "value"] = long.loc[fix, "likely_value"]
    keys = [
        "test", "heading_tag", "rows", "cols", "size", "start_row", "start_col",
        "goal_row", "goal_col", "density", "algorithm", "package_algorithm",
    ]
    wide = long.pivot_table(index=keys, columns="metric", values="value", aggfunc="first")
    wide = wide.reindex(columns=list(METRICS)).reset_index()
    wide.columns.name = None

    def _join(notes):
        seen = []
        for text in notes:
            for part in text.split("; "):
                if part and part not in seen:
                    seen.append(part)
        return "; ".join(seen)

    notes = long.groupby(["test", "algorithm"], sort=False)["note"].agg(_join)
    wide = wide.merge(notes.reset_index(), on=["test", "algorithm"], how="left")
    # the thesis's column order: previous improved, modified, A*
    wide["_order"] = wide["algorithm"].map({name: i for i, name in enumerate(THESIS_TO_PACKAGE)})
    wide = wide.sort_values(["test", "_order"]).drop(columns="_order")
    return wide.reset_index(drop=True)


def figures() -> pd.DataFrame:
    """Facts printed with Figures 4.6 and 4.7 (one row per figure).

    Returns
    -------
    DataFrame
        Columns ``figure`` ("4.6", "4.7"), ``algorithm``, ``package_algorithm``, ``rows``,
        ``cols``, ``start_row``, ``start_col``, ``goal_row``, ``goal_col`` (**1-based**, as
        printed: start (1,8), goal (20,20)), ``traversed`` (222, 131), ``note``.

    References
    ----------
    Thesis §4.4, Fig 4.6 and Fig 4.7 and the sentences under them.
    """
    df = pd.read_csv(_paper_file("figures.csv"), dtype={"figure": str})
    df["note"] = df["note"].fillna("").astype(str)
    return df


def summary_claims() -> pd.DataFrame:
    """The six summary claims at the end of Chapter 5.

    Returns
    -------
    DataFrame
        Columns ``quantity`` (``time``, ``path_length``, ``traversed``), ``baseline``
        (``astar``, ``previous_improved``), ``direction`` (``decreased``/``increased``),
        ``percent`` (as printed, unsigned: 19.49, 6.82, 0.4286, 0.1428, 21.493, 8.82),
        ``printed_text``, ``note``, and the derived ``signed_percent`` (negative for
        "decreased"), comparable with the ``value`` of :func:`recompute_summary`.

    References
    ----------
    Thesis, Chapter 5, the list after Test 7 ("Based on these 7 cases ...").
    """
    df = _read_csv("summary_claims.csv")
    sign = df["direction"].map({"decreased": -1.0, "increased": 1.0})
    if sign.isna().any():
        raise AstarStudyError("summary_claims.csv: direction must be 'decreased' or 'increased'")
    df["signed_percent"] = sign * df["percent"]
    return df


def worked_example() -> pd.DataFrame:
    """The open lists printed in the §4.3 worked example (previous improved A*).

    Returns
    -------
    DataFrame
        One row per printed entry. Columns ``step`` (0 = initiation, 1, 2), ``order``
        (1-based position in the printed list), ``cell_row``, ``cell_col``, ``parent_row``,
        ``parent_col`` (**1-based** as printed; parent is ``<NA>`` for the start), ``g``,
        ``h``, ``h_parent``, ``f`` (f = g + h + h_parent as printed), ``note``.

    Notes
    -----
    The step-2 list repeats (3,2) with f = 9, although (3,2) was popped as the current cell
    of that step; the row is kept as printed and flagged in ``note``.

    References
    ----------
    Thesis §4.3, "Demonstration of improved A* algorithm" (Fig 4.2-4.5).
    """
    df = _read_csv("worked_example.csv")
    for col in ("parent_row", "parent_col"):
        df[col] = df[col].astype("Int64")
    return df


def worked_example_grid() -> dict:
    """The §4.3 worked-example grid, in **0-based** coordinates.

    Returns
    -------
    dict
        ``grid`` : ndarray of bool, shape (5, 5), True = obstacle;
        ``start`` : tuple (row, col), 0-based, = (1, 0) (printed 1-based (2,1));
        ``goal`` : tuple (row, col), 0-based, = (4, 2) (printed (5,3));
        ``path`` : list of 0-based (row, col), the printed path
        (2,1) -> (3,2) -> (4,3) -> (5,3) shifted by one.

    Notes
    -----
    :func:`worked_example` keeps the printed 1-based cells; subtract 1 from both
    coordinates to index this ``grid``.

    References
    ----------
    Thesis §4.3: 5 x 5 grid, start (2,1), goal (5,3), obstacles (1,3), (2,2), (3,3).

    Examples
    --------
    >>> ex = worked_example_grid()
    >>> ex["grid"].shape, ex["start"], ex["goal"], int(ex["grid"].sum())
    ((5, 5), (1, 0), (4, 2), 3)
    """
    with open(_paper_file("worked_example.json"), encoding="utf-8") as fh:
        spec = json.load(fh)

    def zero_based(cell):
        return (int(cell[0]) - 1, int(cell[1]) - 1)

    grid = np.zeros((spec["rows"], spec["cols"]), dtype=bool)
    for cell in spec["obstacles"]:
        grid[zero_based(cell)] = True
    return dict(
        grid=grid,
        start=zero_based(spec["start"]),
        goal=zero_based(spec["goal"]),
        path=[zero_based(c) for c in spec["path"]],
    )


def _read_text_map(path: Path):
    """Parse a map of '.', '#', 'S', 'G' lines; return (grid, start, goal), 0-based."""
    lines = [ln.strip() for ln in path.read_text(encoding="utf-8").splitlines() if ln.strip()]
    if not lines or len({len(ln) for ln in lines}) != 1:
        raise AstarStudyError(f"{path}: every line must have the same number of characters")
    bad = set("".join(lines)) - set(".#SG")
    if bad:
        raise AstarStudyError(f"{path}: unexpected characters {sorted(bad)}; use . # S G only")
    chars = np.array([list(ln) for ln in lines])
    cells = {}
    for mark in "SG":
        found = np.argwhere(chars == mark)
        if len(found) != 1:
            raise AstarStudyError(f"{path}: expected exactly one {mark!r}, found {len(found)}")
        cells[mark] = (int(found[0][0]), int(found[0][1]))
    return chars == "#", cells["S"], cells["G"]


def fig46_map() -> dict:
    """Our reconstruction of the 20 x 20 map of Figures 4.6 and 4.7, **0-based**.

    The thesis's figure is a screenshot that survives only as a garbled OCR; the map was
    rebuilt from what is legible there (S, G, 11 '#') plus one guessed obstacle to reach
    the 3 % density of Test 1. See ``study/data/maps/fig46_reconstructed.md`` for each cell's
    evidence and the uncertainty.

    Returns
    -------
    dict
        ``grid`` : ndarray of bool, shape (20, 20), True = obstacle (12 obstacles);
        ``start`` : (0, 7), the printed 1-based (1,8);
        ``goal`` : (19, 19), the printed 1-based (20,20);
        ``legible`` : ndarray of bool, shape (20, 20), True at obstacles read from the OCR
        (11), False elsewhere, so ``grid & ~legible`` are the guessed obstacles.

    References
    ----------
    Thesis §4.4, Fig 4.6 (the OCR'd grid) and Fig 4.7; Chapter 5 Test 1 (density 3 %,
    traversed 222 / 131 as in the figures).

    Examples
    --------
    >>> m = fig46_map()
    >>> m["grid"].shape, m["start"], m["goal"], int(m["grid"].sum()), int(m["legible"].sum())
    ((20, 20), (0, 7), (19, 19), 12, 11)
    """
    path = data_file("maps", "fig46_reconstructed.txt")
    grid, start, goal = _read_text_map(path)
    legible = grid.copy()
    for cell in _FIG46_GUESSED:
        if not grid[cell]:
            raise AstarStudyError(
                f"{path}: guessed obstacle {cell} (0-based) is not '#' in the map")
        legible[cell] = False
    return dict(grid=grid, start=start, goal=goal, legible=legible)


def _thesis_names(algorithms: pd.Series) -> pd.Series:
    names = algorithms.astype(str).map(lambda a: _PACKAGE_TO_THESIS.get(a, a))
    unknown = sorted(set(names) - set(THESIS_TO_PACKAGE))
    if unknown:
        raise AstarStudyError(
            f"unknown algorithm names {unknown}; use {sorted(THESIS_TO_PACKAGE)} or "
            f"{sorted(_PACKAGE_TO_THESIS)}"
        )
    return names


def recompute_summary(
    wide_df: pd.DataFrame,
    method="mean_of_ratios",
    by=("test",),
) -> pd.DataFrame:
    """Recompute the Chapter 5 summary figures (modified vs each baseline) from a table.

    Parameters
    ----------
    wide_df : DataFrame
        Shaped like :func:`chapter5_wide`: the key columns in ``by``, an algorithm column
        (``package_algorithm`` if present, else ``algorithm``; thesis or package names),
        and any of the metric columns ``time_s``, ``path_length``, ``traversed``. Rows of
        the modified algorithm are paired with the baseline rows that share the ``by``
        keys.
    method : str or sequence of str, default "mean_of_ratios"
        ``"mean_of_ratios"``: mean over pairs of (mod - base) / base * 100;
        ``"ratio_of_means"``: (sum mod / sum base - 1) * 100;
        ``"mean_difference"``: mean over pairs of (mod - base), in the metric's own units
        (moves for path length: the thesis's 0.1428 "%" is 1/7 of a move). Several
        methods give the rows of each, concatenated.
    by : sequence of str, default ("test",)
        Columns that identify one comparison unit, e.g. ``("test", "seed")`` for many
        random maps per test. Each (unit, algorithm) must occur once.

    Returns
    -------
    DataFrame
        Columns ``quantity`` (``time``, ``path_length``, ``traversed``), ``baseline``
        (``astar``, ``previous_improved``), ``method``, ``value`` (signed: negative means
        the modified algorithm is lower), ``unit`` (``"percent"`` or ``"metric units"``),
        ``n`` (pairs used). Metrics or baselines absent from ``wide_df`` are skipped.

    References
    ----------
    Thesis, Chapter 5: "we calculate the average time decreased, average path length
    increased and average number of traversed cell decreased" (the method is not stated).

    Examples
    --------
    >>> r = recompute_summary(chapter5_wide(), method="mean_difference")
    >>> r.query("quantity == 'path_length' and baseline == 'previous_improved'").value.item()
    0.14285714285714285
    """
    methods = [method] if isinstance(method, str) else list(method)
    for m in methods:
        if m not in SUMMARY_METHODS:
            raise AstarStudyError(f"unknown method {m!r}; choose from {list(SUMMARY_METHODS)}")
    by = [by] if isinstance(by, str) else list(by)
    alg_col = "package_algorithm" if "package_algorithm" in wide_df else "algorithm"
    missing = [c for c in [*by, alg_col] if c not in wide_df]
    if missing:
        raise AstarStudyError(f"wide_df lacks the columns {missing}")
    metrics = [m for m in METRICS if m in wide_df]
    if not metrics:
        raise AstarStudyError(f"wide_df has none of the metric columns {list(METRICS)}")

    df = wide_df[[*by, alg_col, *metrics]].copy()
    df["_alg"] = _thesis_names(df[alg_col])
    dup = df.duplicated([*by, "_alg"])
    if dup.any():
        raise AstarStudyError(
            f"{int(dup.sum())} rows repeat a ({', '.join(by)}, algorithm) key; "
            "pass the columns that make each comparison unit unique as `by`"
        )
    mod = df[df["_alg"] == "modified"].set_index(by)[metrics]
    if mod.empty:
        raise AstarStudyError("wide_df has no rows of the modified algorithm")

    rows = []
    for m in methods:
        for quantity, metric in _QUANTITY_METRIC.items():
            if metric not in metrics:
                continue
            for baseline in ("astar", "previous_improved"):
                base = df[df["_alg"] == baseline].set_index(by)[metric]
                if base.empty:
                    continue
                pair = pd.concat([mod[metric].rename("mod"), base.rename("base")], axis=1,
                                 join="inner")
                pair = pair.dropna()
                x, b = pair["mod"].to_numpy(float), pair["base"].to_numpy(float)
                if m == "mean_of_ratios":
                    value = float(np.mean((x - b) / b) * 100) if len(b) else np.nan
                elif m == "ratio_of_means":
                    value = float((x.sum() / b.sum() - 1) * 100) if len(b) else np.nan
                else:
                    value = float(np.mean(x - b)) if len(b) else np.nan
                rows.append(
                    dict(
                        quantity=quantity,
                        baseline=baseline,
                        method=m,
                        value=value,
                        unit="metric units" if m == "mean_difference" else "percent",
                        n=len(b),
                    )
                )
    return pd.DataFrame(rows, columns=["quantity", "baseline", "method", "value", "unit", "n"])
