"""Readers for the Moving AI benchmark formats (``.map`` and version-1 ``.scen``).

References
----------
N. Sturtevant, "Benchmarks for Grid-Based Pathfinding", IEEE TCIAIG 4(2):144-148, 2012;
https://movingai.com/benchmarks/formats.html (also ``data/movingai/SOURCE.md``).
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from ..errors import MapFormatError, ScenarioFormatError
from ..lazy import pd

#: Passable terrain in the benchmark's octile setting: ground, and swamp (S).
PASSABLE = frozenset(".GS")
#: Impassable: out of bounds (@, O), trees (T), water (W).
BLOCKED = frozenset("@OTW")

_LOOKUP = np.full(256, 2, dtype=np.uint8)  # 0 free, 1 obstacle, 2 unknown
for _ch in PASSABLE:
    _LOOKUP[ord(_ch)] = 0
for _ch in BLOCKED:
    _LOOKUP[ord(_ch)] = 1

SCEN_COLUMNS = [
    "bucket",
    "map",
    "map_width",
    "map_height",
    "start_row",
    "start_col",
    "goal_row",
    "goal_col",
    "optimal_length",
]


def _read_text(path, error) -> list[str]:
    try:
        raw = Path(path).read_bytes()
    except OSError as exc:
        raise error(f"cannot read {path}: {exc.strerror or exc}") from None
    try:
        text = raw.decode("ascii")
    except UnicodeDecodeError as exc:
        raise error(
            f"{path}: byte {raw[exc.start]:#04x} at offset {exc.start} is not ASCII; "
            "Moving AI files are plain ASCII"
        ) from None
    # Berlin_0_256.map uses CRLF line endings: they are valid.
    return text.replace("\r\n", "\n").replace("\r", "\n").split("\n")


def _header_int(lines, i, key, path) -> int:
    parts = lines[i].split() if i < len(lines) else []
    if len(parts) != 2 or parts[0] != key:
        got = lines[i] if i < len(lines) else "end of file"
        raise MapFormatError(f"{path}: line {i + 1} should be '{key} N', got {got!r}")
    try:
        value = int(parts[1])
    except ValueError:
        raise MapFormatError(
            f"{path}: line {i + 1}: {key} {parts[1]!r} is not an integer") from None
    if value <= 0:
        raise MapFormatError(f"{path}: line {i + 1}: {key} must be positive, got {value}")
    return value


def read_map(path) -> np.ndarray:
    """Read a Moving AI ``.map`` file.

    Parameters
    ----------
    path : str or os.PathLike

    Returns
    -------
    grid : ndarray of bool, shape (height, width)
        True = obstacle (``@ O T W``); ``. G S`` are passable.

    Raises
    ------
    MapFormatError
        Unreadable or non-ASCII file, header lines out of order or malformed, a row count
        or width that disagrees with the header, or an unknown terrain character.

    Examples
    --------
    >>> import astar_study as ast
    >>> ast.read_map(ast.data_path("movingai/arena.map")).shape
    (49, 49)
    """
    lines = _read_text(path, MapFormatError)
    if not lines or lines[0].split() != ["type", "octile"]:
        got = lines[0] if lines else "an empty file"
        raise MapFormatError(f"{path}: line 1 should be 'type octile', got {got!r}")
    height = _header_int(lines, 1, "height", path)
    width = _header_int(lines, 2, "width", path)
    if len(lines) < 4 or lines[3].strip() != "map":
        got = lines[3] if len(lines) > 3 else "end of file"
        raise MapFormatError(f"{path}: line 4 should be 'map', got {got!r}")
    body = lines[4:]
    while body and body[-1].strip() == "":  # trailing newline(s) or blank lines
        body.pop()
    if len(body) != height:
        raise MapFormatError(
            f"{path}: header says height {height} but the file has {len(body)} map rows"
        )
    codes = np.empty((height, width), dtype=np.uint8)
    for r, row in enumerate(body):
        if len(row) != width:
            raise MapFormatError(
                f"{path}: map row {r} (line {r + 5}) has {len(row)} characters, "
                f"header says width {width}"
            )
        codes[r] = _LOOKUP[np.frombuffer(row.encode("ascii"), dtype=np.uint8)]
    bad = np.argwhere(codes == 2)
    if len(bad):
        r, c = bad[0]
        raise MapFormatError(
            f"{path}: unknown terrain character {body[r][c]!r} at row {r}, col {c}; "
            f"known: passable {''.join(sorted(PASSABLE))}, blocked {''.join(sorted(BLOCKED))}"
        )
    return codes == 1


def read_scen(path, grid: np.ndarray | None = None, map_name: str | None = None) -> pd.DataFrame:
    """Read a Moving AI version-1 ``.scen`` file.

    Parameters
    ----------
    path : str or os.PathLike
    grid : ndarray of bool, optional
        The map the scenarios belong to; if given, its size must match the scenario's, and
        every start and goal must be a free cell of it.
    map_name : str, optional
        If given, the scenarios' map field (base name) must equal it.

    Returns
    -------
    pandas.DataFrame
        One row per scenario: ``bucket``, ``map`` (base name), ``map_width``,
        ``map_height``, ``start_row``, ``start_col``, ``goal_row``, ``goal_col`` (0-based;
        the file stores x = column, y = row), ``optimal_length``, and ``start`` and
        ``goal`` as (row, col) tuples.

    Raises
    ------
    ScenarioFormatError
        A missing or wrong version line, a row without 9 tab-separated fields, a field
        that is not a number, coordinates outside the stated map size, or a disagreement
        with ``grid`` or ``map_name``.
    """
    lines = _read_text(path, ScenarioFormatError)
    if not lines or lines[0].split() not in (["version", "1"], ["version", "1.0"]):
        got = lines[0] if lines else "an empty file"
        raise ScenarioFormatError(f"{path}: line 1 should be 'version 1', got {got!r}")
    records = []
    for i, line in enumerate(lines[1:], start=2):
        if line.strip() == "":
            continue
        fields = line.split("\t")
        if len(fields) != 9:
            fields = line.split()  # some copies use spaces; still need 9 fields
        if len(fields) != 9:
            raise ScenarioFormatError(
                f"{path}: line {i} has {len(fields)} fields, a scenario needs 9 "
                "(bucket, map, width, height, start x, start y, goal x, goal y, optimal length)"
            )
        try:
            bucket, w, h, sx, sy, gx, gy = (int(fields[k]) for k in (0, 2, 3, 4, 5, 6, 7))
            opt = float(fields[8])
        except ValueError:
            raise ScenarioFormatError(
                f"{path}: line {i} has a non-numeric field: {line!r}") from None
        if w <= 0 or h <= 0:
            raise ScenarioFormatError(f"{path}: line {i}: map size {w} x {h} is not positive")
        for name, x, y in (("start", sx, sy), ("goal", gx, gy)):
            if not (0 <= x < w and 0 <= y < h):
                raise ScenarioFormatError(
                    f"{path}: line {i}: {name} (x={x}, y={y}) is outside the "
                    f"{w} x {h} map"
                )
        if not np.isfinite(opt) or opt < 0:
            raise ScenarioFormatError(f"{path}: line {i}: optimal length {opt} is not >= 0")
        base = os.path.basename(fields[1].replace("\\", "/"))
        records.append((bucket, base, w, h, sy, sx, gy, gx, opt))
    df = pd.DataFrame.from_records(records, columns=SCEN_COLUMNS)
    if map_name is not None:
        wrong = df.loc[df["map"] != os.path.basename(str(map_name)), "map"]
        if len(wrong):
            raise ScenarioFormatError(
                f"{path}: scenarios name map {wrong.iloc[0]!r}, "
                f"not {os.path.basename(str(map_name))!r}"
            )
    if grid is not None:
        from ..search import as_grid

        _check_against_grid(df, as_grid(grid), path)
    df["start"] = list(zip(df["start_row"], df["start_col"]))
    df["goal"] = list(zip(df["goal_row"], df["goal_col"]))
    return df


def _check_against_grid(df: pd.DataFrame, grid: np.ndarray, path) -> None:
    if df.empty:
        return
    rows, cols = grid.shape
    size = df[["map_height", "map_width"]].drop_duplicates()
    bad = size[(size["map_height"] != rows) | (size["map_width"] != cols)]
    if len(bad):
        raise ScenarioFormatError(
            f"{path}: scenarios are for a {bad.iloc[0]['map_width']} x "
            f"{bad.iloc[0]['map_height']} (width x height) map, the map given is {cols} x {rows}"
        )
    for which in ("start", "goal"):
        on = grid[df[f"{which}_row"].to_numpy(), df[f"{which}_col"].to_numpy()]
        if on.any():
            k = int(np.argmax(on))
            raise ScenarioFormatError(
                f"{path}: scenario {k} has its {which} "
                f"({df[f'{which}_row'].iloc[k]}, {df[f'{which}_col'].iloc[k]}) on an obstacle"
            )
