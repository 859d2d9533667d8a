"""ROS ``map_server`` occupancy maps: the YAML + image pair, read and written, and the
conversion between world coordinates (metres) and cells.

Semantics
---------
The reading follows ``nav2_map_server`` (``map_io.cpp`` and ``map_mode.cpp`` of the Nav2
repository, the ROS 2 map server that loads Nav2's maps); the ROS wiki page "map_server"
describes the same format for ROS 1. In short:

YAML fields
    ``image`` (required): the image's path; a relative path is relative to the folder of
    the YAML file. ``resolution`` (required): metres per pixel. ``origin`` (required):
    ``[x, y, yaw]``, the pose of the map's lower-left pixel, that is of the outer corner
    of the bottom-left cell, in metres, with yaw in radians counterclockwise.
    ``occupied_thresh`` and ``free_thresh`` (required): thresholds on the occupancy
    probability. ``negate`` (required): 0 or 1 (or a YAML bool). ``mode`` (optional):
    ``trinary`` (the default when the field is absent), ``scale`` or ``raw``, in any case.
Pixels
    A pixel's shade is the mean of its channels divided by the largest channel value
    (255, or 65535 for 16-bit grey): black is 0, white is 1. The channels are red, green
    and blue, a grey pixel counting as three equal channels. In trinary mode an image
    with an alpha channel has its opacity averaged in as a fourth channel (Nav2 keeps
    this from ROS 1); in scale and raw modes alpha is not averaged. The occupancy
    probability is ``occ = 1 - shade``, or ``occ = shade`` with ``negate``.
``trinary``
    100 (occupied) if ``occ > occupied_thresh``; else 0 (free) if ``occ < free_thresh``;
    else -1 (unknown). Both comparisons are strict, so a pixel exactly at a threshold is
    unknown. (The comment of ROS 1's ``image_loader.h`` and Nav2's ``MapMode`` docs say
    ">=" and "<="; the code of both servers, and the ROS wiki, use ">" and "<".)
``scale``
    -1 if the pixel is not fully opaque; else 100 if ``occ > occupied_thresh``, 0 if
    ``occ < free_thresh``, else ``rint((occ - free) / (occupied - free) * 100)``, rounded
    half to even and evaluated in this order as map_io.cpp does (a tie in exact
    arithmetic, such as 87.5, may round either way in floating point): values 0 to 100.
``raw``
    The mean of red, green and blue (no alpha, and ``negate`` does not apply), rounded
    half away from zero, is the value: 0 to 100 are kept, anything above 100 is -1.
Rows
    The image's top row is the map's top edge: map_server stores image row ``r`` as the
    message's row ``height - 1 - r``. :class:`RosMap` keeps the image's orientation (row 0
    at the top, as numpy and matplotlib show it) and converts in
    :meth:`RosMap.world_to_cell` and :meth:`RosMap.cell_to_world`.

ROS 1's map_server differs in scale mode (in-between values ``99 * ratio`` in older
releases, ``1 + 98 * ratio`` in later ones, truncated; only a fully transparent pixel is
unknown) and in raw mode (``negate`` applies; values above 127 wrap around in the int8
message); the trinary reading is the same.

Validation beyond the server's own: ``resolution`` must be positive and finite, the
thresholds in [0, 1] with ``free_thresh < occupied_thresh`` (the checks Nav2's map saver
applies), ``origin`` three finite numbers. YAML is read with ``yaml.safe_load`` only: a tag
that would build a Python object (``!!python/object``) is refused and nothing is executed.
"""

from __future__ import annotations

import math
import os
import re
import reprlib
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import AstarStudyError, MapImageError, OutsideMapError, RosMapError
from .images import MAX_PIXELS, Pixels, check_max_pixels, load_pixels

#: Occupancy values of a ROS ``nav_msgs/OccupancyGrid``.
FREE, OCCUPIED, UNKNOWN = 0, 100, -1
#: The map modes, the first being the default.
MODES = ("trinary", "scale", "raw")
#: The largest YAML file read (a map's YAML is a few hundred bytes).
MAX_YAML_BYTES = 1 << 20
#: Unknown-cell policies of :func:`read_ros_map`.
UNKNOWN_POLICIES = ("obstacle", "free")

# The pixel values write_ros_map stores, as Nav2's map saver does: trinary 254 free, 0
# occupied, 205 unknown; with these thresholds they read back exactly (205 is occupancy
# 50/255 = 0.19608, just above free_thresh).
_TRINARY_PIXELS = {FREE: 254, OCCUPIED: 0, UNKNOWN: 205}
_WRITE_THRESHOLDS = {"trinary": (0.65, 0.196), "scale": (1.0, 0.0), "raw": (0.65, 0.196)}

# A decimal number as yaml-cpp converts a quoted scalar (PyYAML reads "1e-3", without a
# dot, as a string).
_NUMBER = re.compile(r"[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?")
_INTEGER = re.compile(r"[+-]?\d+")
# Values quoted in messages are shortened: a YAML alias can make a small file's value a
# structure whose full repr is exponentially long.
_REPR = reprlib.Repr()
_REPR.maxstring = _REPR.maxother = 160
_REPR.maxlevel, _REPR.maxlist = 2, 4
_short = _REPR.repr

_BOOL_WORDS = {"true": True, "yes": True, "on": True, "y": True,
               "false": False, "no": False, "off": False, "n": False}


def _frozen(a: np.ndarray) -> np.ndarray:
    a = np.ascontiguousarray(a)
    a.setflags(write=False)
    return a


@dataclass(frozen=True, eq=False)
class RosMap:
    """A ROS occupancy map in image orientation, with its metadata.

    Attributes
    ----------
    occupancy : ndarray of int8, shape (height, width)
        ROS values: 0 free, 100 occupied, -1 unknown, 1 to 99 in scale and raw modes. Row
        0 is the image's top row. Read-only.
    grid : ndarray of bool, shape (height, width)
        The obstacle grid for :func:`astar_study.search`: ``occupancy >= lethal``, and the
        unknown cells too under the ``"obstacle"`` policy. Read-only.
    resolution : float
        Metres per cell.
    origin : tuple of float
        ``(x, y, yaw)`` as read: the pose of the outer corner of the bottom-left cell.
    path : Path or None
        The YAML file read (None for a map built in memory).
    image : Path or None
        The image file read.
    mode : str
        ``"trinary"``, ``"scale"`` or ``"raw"``.
    negate : bool
    occupied_thresh, free_thresh : float
    unknown : str
        The unknown-cell policy that made ``grid``.
    lethal : int
        The occupancy at and above which a cell is an obstacle of ``grid``.
    """

    occupancy: np.ndarray = field(repr=False)
    grid: np.ndarray = field(repr=False)
    resolution: float
    origin: tuple
    path: Path | None = None
    image: Path | None = None
    mode: str = "trinary"
    negate: bool = False
    occupied_thresh: float = 0.65
    free_thresh: float = 0.25
    unknown: str = "obstacle"
    lethal: int = OCCUPIED
    _rotation: tuple = field(init=False, repr=False)

    def __post_init__(self):
        object.__setattr__(self, "occupancy", _frozen(np.asarray(self.occupancy, np.int8)))
        object.__setattr__(self, "grid", _frozen(np.asarray(self.grid, bool)))
        if self.occupancy.ndim != 2 or self.grid.shape != self.occupancy.shape:
            raise RosMapError(f"RosMap: occupancy {self.occupancy.shape} and grid "
                              f"{self.grid.shape} must be 2-D arrays of one shape")
        try:
            x, y, yaw = (float(v) for v in self.origin)
            resolution = float(self.resolution)
        except (TypeError, ValueError):
            raise RosMapError(f"RosMap: origin must be (x, y, yaw) and resolution a number, "
                              f"got {_short(self.origin)} and {_short(self.resolution)}"
                              ) from None
        if not (math.isfinite(x) and math.isfinite(y) and math.isfinite(yaw)
                and math.isfinite(resolution) and resolution > 0):
            raise RosMapError(f"RosMap: origin {(x, y, yaw)} must be finite and resolution "
                              f"{resolution} positive and finite")
        object.__setattr__(self, "origin", (x, y, yaw))
        object.__setattr__(self, "resolution", resolution)
        # yaw == 0 gives cos 1 and sin 0 exactly, so the common unrotated map converts
        # without rounding beyond the division by the resolution.
        object.__setattr__(self, "_rotation", (math.cos(yaw), math.sin(yaw)))

    def __repr__(self) -> str:
        return (f"RosMap({self._name()}, shape={self.shape}, resolution={self.resolution}, "
                f"origin={self.origin}, mode={self.mode!r}, unknown={self.unknown!r})")

    @property
    def shape(self) -> tuple:
        """(height, width) in cells."""
        return self.occupancy.shape

    @property
    def height(self) -> int:
        return self.occupancy.shape[0]

    @property
    def width(self) -> int:
        return self.occupancy.shape[1]

    @property
    def extent(self) -> tuple:
        """``(left, right, bottom, top)`` in metres, for ``imshow(..., extent=...)``: the
        map's own axis-aligned frame, which is the world frame when yaw is 0."""
        x, y, _ = self.origin
        return (x, x + self.width * self.resolution, y, y + self.height * self.resolution)

    def _name(self) -> str:
        return str(self.path) if self.path is not None else "the map"

    def world_to_cell(self, x, y, strict: bool = True):
        """The cell holding each world point.

        The map's frame has its origin at ``origin[:2]``, rotated by ``origin[2]``
        (counterclockwise); in it a point (u, v) lies in column ``floor(u / resolution)``
        and ROS row ``floor(v / resolution)`` counted from the bottom, i.e. image row
        ``height - 1 - floor(v / resolution)``. Each cell is half-open: a point on the
        boundary between two cells belongs to the one on its right / above, and a point
        on the map's right or top edge is outside. With yaw 0 this is Nav2's
        ``Costmap2D::worldToMap`` (``costmap_2d.cpp``), except for the flipped row; that
        costmap ignores yaw, while this applies it as the origin's pose says.

        Parameters
        ----------
        x, y : float or array_like
            World coordinates in metres; arrays broadcast together.
        strict : bool
            Raise :class:`OutsideMapError` for a point outside the map (default). With
            ``strict=False`` a scalar point outside gives None, and arrays give
            ``numpy.ma`` masked arrays whose outside entries are masked (their data -1).

        Returns
        -------
        (row, col)
            ints for scalar input, else int64 arrays of the broadcast shape.

        Raises
        ------
        OutsideMapError
            A point outside the map (strict), or a coordinate that is not a finite number.

        Examples
        --------
        >>> import numpy as np
        >>> from astar_study.maps.ros import RosMap
        >>> m = RosMap(np.zeros((2, 3), np.int8), np.zeros((2, 3), bool), 0.5, (1.0, 2.0, 0))
        >>> m.world_to_cell(1.1, 2.1)      # bottom-left cell: the image's last row
        (1, 0)
        >>> m.cell_to_world(0, 2)          # top-right cell's centre
        (2.25, 2.75)
        """
        try:
            xa, ya = np.broadcast_arrays(np.asarray(x, dtype=np.float64),
                                         np.asarray(y, dtype=np.float64))
        except (TypeError, ValueError):
            raise OutsideMapError(f"{self._name()}: world point ({_short(x)}, {_short(y)}) must be "
                                  "numbers or arrays of numbers (metres)") from None
        if not (np.isfinite(xa).all() and np.isfinite(ya).all()):
            raise OutsideMapError(f"{self._name()}: world coordinates must be finite")
        ox, oy, _ = self.origin
        c, s = self._rotation
        dx, dy = xa - ox, ya - oy
        u = c * dx + s * dy
        v = c * dy - s * dx
        col = np.floor(u / self.resolution)
        up = np.floor(v / self.resolution)
        inside = (col >= 0) & (col < self.width) & (up >= 0) & (up < self.height)
        row = np.where(inside, self.height - 1 - up, -1).astype(np.int64)
        col = np.where(inside, col, -1).astype(np.int64)
        scalar = xa.ndim == 0
        if not inside.all():
            if strict:
                k = int(np.flatnonzero(~inside.reshape(-1))[0])
                px, py = float(xa.reshape(-1)[k]), float(ya.reshape(-1)[k])
                x0, x1, y0, y1 = self.extent
                raise OutsideMapError(
                    f"{self._name()}: world point ({px}, {py}) lies outside the map "
                    f"({int((~inside).sum())} of {inside.size} points outside; the map "
                    f"spans x {x0}..{x1}, y {y0}..{y1} m before its yaw "
                    f"{self.origin[2]}); pass strict=False to get None / masked cells"
                )
            if scalar:
                return None
            return (np.ma.masked_array(row, mask=~inside),
                    np.ma.masked_array(col, mask=~inside))
        if scalar:
            return int(row), int(col)
        return row, col

    def cell_to_world(self, row, col):
        """The world coordinates (metres) of each cell's centre; the inverse of
        :meth:`world_to_cell` on cell centres. With yaw 0 this is Nav2's
        ``Costmap2D::mapToWorld``: ``origin + (cell + 0.5) * resolution``, with the ROS
        row ``height - 1 - row``.

        Parameters
        ----------
        row, col : int or array_like of int
            Image rows (0 = top) and columns; arrays broadcast together.

        Returns
        -------
        (x, y)
            floats for scalar input, else float64 arrays.

        Raises
        ------
        OutsideMapError
            A cell outside the map, or an index that is not an integer.
        """
        try:
            ra, ca = np.broadcast_arrays(np.asarray(row), np.asarray(col))
            with np.errstate(invalid="ignore"):  # NaN or huge floats fail the test below
                ri, ci = ra.astype(np.int64), ca.astype(np.int64)
            integral = bool((ri == ra).all() and (ci == ca).all()) \
                and ra.dtype != bool and ca.dtype != bool
        except (TypeError, ValueError, OverflowError):
            integral = False
        if not integral:
            raise OutsideMapError(f"{self._name()}: cell ({_short(row)}, {_short(col)}) must be "
                                  "integer rows and columns")
        inside = (ri >= 0) & (ri < self.height) & (ci >= 0) & (ci < self.width)
        if not inside.all():
            k = int(np.flatnonzero(~inside.reshape(-1))[0])
            raise OutsideMapError(
                f"{self._name()}: cell ({int(ri.reshape(-1)[k])}, "
                f"{int(ci.reshape(-1)[k])}) is outside the map of shape {self.shape}")
        u = (ci + 0.5) * self.resolution
        v = (self.height - 1 - ri + 0.5) * self.resolution
        ox, oy, _ = self.origin
        c, s = self._rotation
        wx, wy = ox + c * u - s * v, oy + s * u + c * v
        if ra.ndim == 0:
            return float(wx), float(wy)
        return wx, wy


# --- reading ---------------------------------------------------------------------------

def _number(doc: dict, key: str, where: str, required: bool = True):
    """A finite number field, from a YAML number or a numeric string."""
    if key not in doc:
        if required:
            raise RosMapError(f"{where}: field '{key}' is missing; a map_server YAML needs "
                              "image, resolution, origin, negate, occupied_thresh and "
                              "free_thresh")
        return None
    value = doc[key]
    if isinstance(value, str) and _NUMBER.fullmatch(value.strip()):
        value = float(value)
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise RosMapError(f"{where}: field '{key}' must be a number, got {_short(value)}")
    value = float(value)
    if not math.isfinite(value):
        raise RosMapError(f"{where}: field '{key}' must be finite, got {value}")
    return value


def _negate(doc: dict, where: str) -> bool:
    if "negate" not in doc:
        raise RosMapError(f"{where}: field 'negate' is missing; give 'negate: 0' "
                          "(dark = occupied) or 'negate: 1'")
    value = doc["negate"]
    if isinstance(value, str):
        word = value.strip()
        if _INTEGER.fullmatch(word):
            value = int(word)
        elif word.lower() in _BOOL_WORDS:
            value = _BOOL_WORDS[word.lower()]
    if not isinstance(value, int):  # bool is an int
        raise RosMapError(f"{where}: field 'negate' must be 0, 1 or a boolean, got "
                          f"{_short(value)}")
    return bool(value)


def _load_yaml(path: Path):
    import yaml

    try:
        if path.exists() and not path.is_file():
            raise RosMapError(f"{path}: not a regular file; give the map's YAML file")
        size = path.stat().st_size
        if size > MAX_YAML_BYTES:
            raise RosMapError(f"{path}: {size} bytes is too large for a map YAML "
                              f"(limit {MAX_YAML_BYTES}); is it the right file?")
        raw = path.read_bytes()
    except FileNotFoundError:
        raise RosMapError(f"{path}: no such YAML file") from None
    except OSError as exc:
        raise RosMapError(f"{path}: cannot read: {exc.strerror or exc}") from None
    try:
        return yaml.safe_load(raw)
    except yaml.constructor.ConstructorError as exc:
        if "could not determine a constructor" in str(exc.problem):
            raise RosMapError(
                f"{path}: YAML tag refused ({exc.problem}); map files are read with the "
                "safe loader, which builds only plain values: remove the tag") from None
        raise RosMapError(f"{path}: not valid map YAML: {exc}") from None
    except yaml.YAMLError as exc:
        raise RosMapError(f"{path}: not valid YAML: {exc}") from None
    except Exception as exc:
        # PyYAML's constructors raise assorted errors on odd input: RecursionError when
        # nested too deep, ValueError for a bad date, AttributeError for an explicit
        # !!timestamp tag on a non-date.
        raise RosMapError(f"{path}: not a readable YAML map file: "
                          f"{type(exc).__name__}: {exc}") from None


def _read_metadata(yaml_path) -> dict:
    """The validated fields of a map_server YAML file."""
    if not isinstance(yaml_path, (str, os.PathLike)):
        raise RosMapError(f"the YAML path must be a str or path, got {_short(yaml_path)}")
    path = Path(yaml_path)
    where = str(path)
    doc = _load_yaml(path)
    if not isinstance(doc, dict):
        raise RosMapError(f"{where}: the YAML is a {type(doc).__name__}, not a mapping of "
                          "fields (image: ..., resolution: ..., ...)")
    image = doc.get("image")
    if not isinstance(image, str) or not image.strip():
        raise RosMapError(f"{where}: field 'image' must name the image file, got "
                          f"{_short(image)}")
    if "\0" in image:
        raise RosMapError(f"{where}: field 'image' contains a NUL character")
    resolution = _number(doc, "resolution", where)
    if resolution <= 0:
        raise RosMapError(f"{where}: field 'resolution' must be positive (metres per "
                          f"pixel), got {resolution}")
    origin = doc.get("origin")
    if not isinstance(origin, (list, tuple)) or len(origin) != 3:
        raise RosMapError(f"{where}: field 'origin' must be [x, y, yaw], got {_short(origin)}")
    origin = tuple(_number({"origin": v}, "origin", where) for v in origin)
    occupied = _number(doc, "occupied_thresh", where)
    free = _number(doc, "free_thresh", where)
    for key, value in (("occupied_thresh", occupied), ("free_thresh", free)):
        if not 0.0 <= value <= 1.0:
            raise RosMapError(f"{where}: field '{key}' must be in [0, 1], got {value}")
    if free >= occupied:
        raise RosMapError(f"{where}: free_thresh {free} must be below occupied_thresh "
                          f"{occupied}")
    mode = doc.get("mode", MODES[0])
    if not isinstance(mode, str) or mode.lower() not in MODES:
        raise RosMapError(f"{where}: unknown mode {_short(mode)}; choose one of "
                          f"{', '.join(MODES)} (or leave it out for trinary)")
    return dict(path=path, image=path.parent / image, resolution=resolution,
                origin=origin, occupied_thresh=occupied, free_thresh=free,
                mode=mode.lower(), negate=_negate(doc, where))


def occupancy_from_pixels(px: Pixels, mode: str, negate: bool, occupied_thresh: float,
                          free_thresh: float) -> np.ndarray:
    """ROS occupancy values of decoded pixels, by the rules of the module docstring.

    The value depends only on the channel sum (and, in scale mode, on whether the pixel
    is opaque), so it is computed once per possible sum as a lookup table and indexed by
    the pixels: exact, and memory-light on large maps.
    """
    m = px.maxval
    if mode == "trinary" and px.alpha is not None:
        key, n = px.total.astype(np.uint32) + px.alpha, 4
    else:
        key, n = px.total, 3
    shade = (np.arange(n * m + 1, dtype=np.float64) / n) / m
    if mode == "raw":
        value = np.floor(shade * 255 + 0.5)  # std::round of a non-negative number
        lut = np.where(value <= OCCUPIED, value, UNKNOWN)
    else:
        occ = shade if negate else 1.0 - shade
        if mode == "trinary":
            middle = np.full(occ.shape, UNKNOWN, np.float64)
        else:
            middle = np.rint((occ - free_thresh) / (occupied_thresh - free_thresh) * 100.0)
        lut = np.where(occupied_thresh < occ, OCCUPIED,
                       np.where(occ < free_thresh, FREE, middle))
    occupancy = lut.astype(np.int8)[key]
    if mode == "scale" and px.alpha is not None:
        occupancy[px.alpha != m] = UNKNOWN
    return occupancy


def obstacle_grid(occupancy: np.ndarray, unknown: str = "obstacle",
                  lethal: int = OCCUPIED) -> np.ndarray:
    """The bool obstacle grid of ROS occupancy values: ``occupancy >= lethal``, plus the
    unknown (-1) cells when ``unknown == "obstacle"``."""
    grid = occupancy >= lethal
    if unknown == "obstacle":
        grid |= occupancy == UNKNOWN
    return grid


def _check_policy(unknown, lethal) -> int:
    if not isinstance(unknown, str) or unknown not in UNKNOWN_POLICIES:
        raise AstarStudyError(f"unknown={_short(unknown)}: choose 'obstacle' (unknown cells are "
                              "blocked, the safe default) or 'free'")
    if isinstance(lethal, bool) or not isinstance(lethal, (int, np.integer)) \
            or not 1 <= lethal <= OCCUPIED:
        raise AstarStudyError(f"lethal must be an integer in 1..100 (the occupancy at and "
                              f"above which a cell is an obstacle), got {_short(lethal)}")
    return int(lethal)


def read_ros_map(yaml_path, unknown: str = "obstacle", lethal: int = OCCUPIED,
                 max_pixels: int = MAX_PIXELS) -> RosMap:
    """Read a ROS ``map_server`` map: its YAML file and the image it names.

    The semantics (fields, modes, thresholds, negate, alpha) are those of Nav2's
    map_server, summarised in the docstring of :mod:`astar_study.maps.ros`.

    Parameters
    ----------
    yaml_path : str or os.PathLike
        The map's YAML file.
    unknown : {"obstacle", "free"}
        Whether unknown cells (-1) are obstacles of ``grid``.
    lethal : int
        Cells with ``occupancy >= lethal`` are obstacles of ``grid`` (1..100; 100, as in
        Nav2's static layer, blocks only fully occupied cells of a scale map).
    max_pixels : int
        Refuse an image whose header declares more pixels
        (:data:`astar_study.maps.images.MAX_PIXELS`).

    Returns
    -------
    RosMap

    Raises
    ------
    RosMapError
        The YAML file is missing, unreadable, not valid YAML, uses a tag the safe loader
        refuses, is not a mapping, or has a missing or invalid field (named).
    MapImageError
        The image is missing, unreadable or corrupt, or of a pixel format the mode cannot
        take (raw mode stores 8-bit values; 16-bit images only read in trinary and scale).
    ImageTooLargeError
        The image declares more than ``max_pixels`` pixels.
    AstarStudyError
        ``unknown``, ``lethal`` or ``max_pixels`` invalid.

    Examples
    --------
    >>> import astar_study as ast
    >>> m = ast.read_ros_map(ast.data_path("ros", "warehouse.yaml"))
    >>> m.shape, m.resolution, m.origin
    ((1674, 1006), 0.03, (-15.1, -25.0, 0.0))
    """
    lethal = _check_policy(unknown, lethal)
    max_pixels = check_max_pixels(max_pixels)
    meta = _read_metadata(yaml_path)
    px = load_pixels(meta["image"], max_pixels, context=f"{meta['path']}: field 'image': ")
    if meta["mode"] == "raw" and px.maxval != 255:
        raise MapImageError(
            f"{meta['path']}: field 'mode' is raw, which stores 8-bit pixel values, but "
            f"the image {meta['image']} has 16-bit pixels ({px.mode}); save it as 8-bit, "
            "or use mode trinary or scale")
    occupancy = occupancy_from_pixels(px, meta["mode"], meta["negate"],
                                      meta["occupied_thresh"], meta["free_thresh"])
    return RosMap(occupancy, obstacle_grid(occupancy, unknown, lethal), unknown=unknown,
                  lethal=lethal, **meta)


# --- writing ---------------------------------------------------------------------------

def _yaml_float(value: float) -> str:
    """A float as YAML 1.1 reads it back exactly (PyYAML needs a dot in the mantissa)."""
    text = repr(float(value))
    mantissa, e, exponent = text.partition("e")
    if "." not in mantissa:
        mantissa += ".0"
    if e and exponent[0] not in "+-":
        exponent = "+" + exponent
    return mantissa + (("e" + exponent) if e else "")


def _occupancy_to_write(occupancy, where: str) -> np.ndarray:
    try:
        arr = np.asarray(occupancy)
    except (TypeError, ValueError):
        arr = None
    if arr is None or arr.ndim != 2 or arr.size == 0 or not (
            np.issubdtype(arr.dtype, np.integer) or np.issubdtype(arr.dtype, np.floating)):
        raise RosMapError(f"{where}: occupancy must be a non-empty 2-D array of ROS values "
                          "(-1 unknown, 0..100)")
    if not np.isfinite(arr).all() or (arr != np.round(arr)).any():
        raise RosMapError(f"{where}: occupancy must hold integers (-1 unknown, 0..100)")
    bad = (arr != UNKNOWN) & ((arr < FREE) | (arr > OCCUPIED))
    if bad.any():
        r, c = np.argwhere(bad)[0]
        raise RosMapError(f"{where}: occupancy[{r}, {c}] = {arr[r, c]} is not a ROS value "
                          "(-1 unknown, 0..100)")
    return arr.astype(np.int8)


def _image_array(occupancy: np.ndarray, mode: str) -> tuple:
    """The pixels that read back as ``occupancy`` in ``mode``, and Pillow's mode."""
    if mode == "trinary":
        img = np.full(occupancy.shape, _TRINARY_PIXELS[UNKNOWN], np.uint8)
        img[occupancy == FREE] = _TRINARY_PIXELS[FREE]
        img[occupancy == OCCUPIED] = _TRINARY_PIXELS[OCCUPIED]
        return img, "L"
    if mode == "raw":
        return np.where(occupancy == UNKNOWN, 255, occupancy).astype(np.uint8), "L"
    # scale with thresholds 0 and 1: value = rint(100 * (1 - g / 255)); g = round(2.55 *
    # (100 - value)) is off by at most 0.5 / 255, i.e. 0.2 of a value, so it reads back.
    # Unknown is a transparent pixel, RGBA as Nav2's saver writes it.
    grey = np.round(2.55 * (100 - occupancy.astype(np.float64))).astype(np.uint8)
    unknown = occupancy == UNKNOWN
    grey[unknown] = 128
    alpha = np.where(unknown, 0, 255).astype(np.uint8)
    return np.stack([grey, grey, grey, alpha], axis=-1), "RGBA"


def _write_atomically(files: list) -> None:
    """Write each ``(path, writer)`` to a temporary file in its folder, then rename them
    all into place in order (``os.replace`` is atomic on one file system). Nothing is
    replaced unless every writer succeeded; temporary files never outlive the call."""
    temps = []
    try:
        for path, writer in files:
            fd, tmp = tempfile.mkstemp(prefix=path.name + ".", suffix=".tmp",
                                       dir=path.parent)
            os.close(fd)
            temps.append(tmp)
            writer(tmp)
            mask = os.umask(0)
            os.umask(mask)
            os.chmod(tmp, 0o666 & ~mask)  # mkstemp makes the file owner-only
        for (path, _), tmp in zip(files, temps):
            os.replace(tmp, path)
    finally:
        for tmp in temps:
            if os.path.exists(tmp):
                os.unlink(tmp)


def write_ros_map(rosmap_or_occupancy, yaml_path, resolution=None, origin=None,
                  mode: str | None = None) -> Path:
    """Write a map_server YAML + image pair that :func:`read_ros_map`, and the map
    server, read back as the same occupancy, resolution and origin.

    The image goes beside the YAML file, with its name and the suffix ``.pgm`` (trinary,
    raw) or ``.png`` (scale: it needs alpha for unknown cells). Pixels and thresholds:

    - trinary: 254 free, 0 occupied, 205 unknown (as Nav2's map saver writes),
      ``occupied_thresh: 0.65``, ``free_thresh: 0.196``;
    - scale: grey ``round(2.55 * (100 - value))``, unknown transparent, RGBA PNG,
      thresholds 1.0 and 0.0;
    - raw: the value itself, unknown 255.

    Both files are written to temporary files in the target folder and then renamed into
    place, the image first, so an interrupted write leaves the old pair (or none), never
    a half-written file.

    Parameters
    ----------
    rosmap_or_occupancy : RosMap or array_like of int, shape (height, width)
        ROS values (-1, 0..100) in image orientation (row 0 at the top).
    yaml_path : str or os.PathLike
        The YAML file to write, ending in ``.yaml`` or ``.yml``; its folder must exist.
    resolution : float, optional
        Metres per cell; required for an array, default the RosMap's.
    origin : (x, y, yaw), optional
        Default the RosMap's, or ``(0, 0, 0)`` for an array.
    mode : {"trinary", "scale", "raw"}, optional
        Default: the RosMap's mode; for an array, trinary when every value is -1, 0 or
        100, else scale.

    Returns
    -------
    Path
        ``yaml_path``.

    Raises
    ------
    RosMapError
        Occupancy not a 2-D array of ROS values, values trinary cannot store (1..99), a
        bad resolution, origin, mode or path, or a file that cannot be written.

    Examples
    --------
    >>> import numpy as np, tempfile, os
    >>> import astar_study as ast
    >>> occ = np.array([[0, 100], [-1, 0]], dtype=np.int8)
    >>> path = ast.write_ros_map(occ, os.path.join(tempfile.mkdtemp(), "m.yaml"), 0.05)
    >>> back = ast.read_ros_map(path)
    >>> bool((back.occupancy == occ).all()), back.resolution
    (True, 0.05)
    """
    path = Path(yaml_path)
    where = f"write_ros_map({str(path)!r})"
    if path.suffix.lower() not in (".yaml", ".yml"):
        raise RosMapError(f"{where}: the YAML path must end in .yaml or .yml")
    if not path.parent.is_dir():
        raise RosMapError(f"{where}: folder {path.parent} does not exist; create it first")
    if isinstance(rosmap_or_occupancy, RosMap):
        source = rosmap_or_occupancy
        occupancy = _occupancy_to_write(source.occupancy, where)
        resolution = source.resolution if resolution is None else resolution
        origin = source.origin if origin is None else origin
        mode = source.mode if mode is None else mode
    else:
        occupancy = _occupancy_to_write(rosmap_or_occupancy, where)
        if resolution is None:
            raise RosMapError(f"{where}: resolution (metres per cell) is required for an "
                              "occupancy array")
        origin = (0.0, 0.0, 0.0) if origin is None else origin
    resolution = _number({"resolution": resolution}, "resolution", where)
    if resolution <= 0:
        raise RosMapError(f"{where}: resolution must be positive, got {resolution}")
    if isinstance(origin, (str, bytes)) or not hasattr(origin, "__len__") \
            or len(origin) != 3:
        raise RosMapError(f"{where}: origin must be (x, y, yaw), got {_short(origin)}")
    origin = tuple(_number({"origin": v}, "origin", where) for v in origin)
    trinary_only = bool(np.isin(occupancy, (UNKNOWN, FREE, OCCUPIED)).all())
    if mode is None:
        mode = "trinary" if trinary_only else "scale"
    if not isinstance(mode, str) or mode not in MODES:
        raise RosMapError(f"{where}: unknown mode {_short(mode)}; choose one of {', '.join(MODES)}")
    if mode == "trinary" and not trinary_only:
        raise RosMapError(f"{where}: trinary maps store only -1, 0 and 100, but the "
                          "occupancy has values 1..99; use mode='scale' or 'raw'")
    pixels, pil_mode = _image_array(occupancy, mode)
    image_path = path.with_suffix(".png" if mode == "scale" else ".pgm")
    occupied, free = _WRITE_THRESHOLDS[mode]
    text = (f"image: {image_path.name}\n"
            f"mode: {mode}\n"
            f"resolution: {_yaml_float(resolution)}\n"
            f"origin: [{', '.join(_yaml_float(v) for v in origin)}]\n"
            f"negate: 0\n"
            f"occupied_thresh: {_yaml_float(occupied)}\n"
            f"free_thresh: {_yaml_float(free)}\n")

    def write_image(tmp):
        from PIL import Image

        Image.fromarray(pixels, pil_mode).save(tmp, format="PNG" if mode == "scale"
                                               else "PPM")

    def write_yaml(tmp):
        Path(tmp).write_text(text, encoding="ascii")

    try:
        _write_atomically([(image_path, write_image), (path, write_yaml)])
    except OSError as exc:
        raise RosMapError(f"{where}: cannot write: {exc.strerror or exc}") from None
    return path
