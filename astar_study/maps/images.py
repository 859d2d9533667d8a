"""Image maps: decoding PGM, PNG, BMP and other common images as untrusted input, and
:func:`read_image_map` for maps drawn by hand.

Images are decoded with Pillow, restricted to the raster formats in :data:`FORMATS` (no
format whose plugin runs an external program, such as EPS). The header is read first
(Pillow opens lazily) and an image that declares more than ``max_pixels`` pixels is refused
before a pixel is decoded, so a small file that claims a huge size (a decompression bomb)
cannot exhaust memory.
"""

from __future__ import annotations

import math
import warnings
from pathlib import Path
from typing import NamedTuple

import numpy as np

from ..errors import AstarStudyError, ImageTooLargeError, MapImageError

#: Default limit of an image's pixel count, 2**26 (about 8200 x 8200 pixels, a 410 m square
#: at 5 cm per pixel). Decoding takes at most about 8 bytes per pixel (an RGBA image and
#: its channel sums), so the limit bounds a read at about 0.5 GB. It is below Pillow's own
#: decompression-bomb warning (``PIL.Image.MAX_IMAGE_PIXELS``, about 89 million); pass a
#: larger ``max_pixels`` to read a larger map.
MAX_PIXELS = 2**26

#: The Pillow formats an image map may be in (PPM covers PGM, PBM and PPM).
FORMATS = ("PNG", "PPM", "BMP", "GIF", "TIFF", "JPEG", "WEBP")

# Pillow modes decoded through RGB(A): palette, colour, and JPEG's colour spaces.
_COLOUR_MODES = frozenset({"P", "RGB", "RGBX", "CMYK", "YCbCr"})
_ALPHA_MODES = frozenset({"LA", "La", "PA", "RGBA", "RGBa"})
_GREY16_MODES = frozenset({"I;16", "I;16L", "I;16B", "I;16N"})


class Pixels(NamedTuple):
    """An image's pixels, reduced to what a map reading needs.

    Attributes
    ----------
    total : ndarray of uint16 or uint32, shape (rows, cols)
        The sum of the red, green and blue values of each pixel; a grey pixel counts as
        three equal channels (as an image library expands grey to RGB), so ``total / 3``
        is always the channels' mean.
    alpha : ndarray of uint8, shape (rows, cols), or None
        Opacity (``maxval`` = opaque, 0 = transparent), or None if the image has no alpha
        channel and no transparent colour.
    maxval : int
        The largest channel value: 255 for 8-bit images, 65535 for 16-bit grey.
    mode : str
        Pillow's name of the stored pixel format (``"L"``, ``"RGBA"``, ``"I;16"``, ...).
    """

    total: np.ndarray
    alpha: np.ndarray | None
    maxval: int
    mode: str


def check_max_pixels(max_pixels) -> int:
    """``max_pixels`` as a positive int, or an AstarStudyError saying what to pass."""
    if isinstance(max_pixels, bool) or not isinstance(max_pixels, (int, np.integer)) \
            or max_pixels < 1:
        raise AstarStudyError(f"max_pixels must be a positive integer, got {max_pixels!r}")
    return int(max_pixels)


def load_pixels(path, max_pixels: int = MAX_PIXELS, context: str = "") -> Pixels:
    """Decode an image file into :class:`Pixels`, refusing what is not a sound image.

    Parameters
    ----------
    path : str or os.PathLike
    max_pixels : int
        The largest pixel count accepted (see :data:`MAX_PIXELS`), checked against the
        header before decoding.
    context : str
        Prefix of every error message (e.g. the YAML file and field that named the image).

    Returns
    -------
    Pixels

    Raises
    ------
    MapImageError
        A missing or unreadable file, one that is not an image in :data:`FORMATS`, a
        corrupt or truncated image, or a pixel format with no grey or colour reading
        (floating point, 32-bit integers beyond 16 bits, LAB, HSV).
    ImageTooLargeError
        If the header declares more than ``max_pixels`` pixels.
    """
    from PIL import Image, UnidentifiedImageError

    max_pixels = check_max_pixels(max_pixels)
    p = Path(path)
    where = f"{context}{p}"
    if not p.exists():
        raise MapImageError(f"{where}: no such image file; check the path (a ROS map's "
                            "image is relative to its YAML file)")
    if not p.is_file():
        raise MapImageError(f"{where}: not a file; give the path of an image")
    try:
        with warnings.catch_warnings():
            # Pillow warns above its own limit; the check below against max_pixels decides.
            warnings.simplefilter("ignore", Image.DecompressionBombWarning)
            im = Image.open(p, formats=FORMATS)
    except Image.DecompressionBombError as exc:
        raise ImageTooLargeError(f"{where}: refused as a possible decompression bomb "
                                 f"({exc})") from None
    except UnidentifiedImageError:
        raise MapImageError(f"{where}: not an image in a format read here "
                            f"({', '.join(FORMATS)}; PPM includes PGM)") from None
    except OSError as exc:
        raise MapImageError(f"{where}: cannot read: {exc.strerror or exc}") from None
    except Exception as exc:  # plugins raise SyntaxError, ValueError, ...
        raise MapImageError(f"{where}: corrupt image header: {exc}") from None
    with im:
        width, height = im.size
        if width <= 0 or height <= 0:
            raise MapImageError(f"{where}: the image has no pixels ({width} x {height})")
        if width * height > max_pixels:
            raise ImageTooLargeError(
                f"{where}: the header declares {width} x {height} = {width * height} "
                f"pixels, more than max_pixels={max_pixels}; refused before decoding (a "
                "possible decompression bomb). Pass a larger max_pixels if the map is real"
            )
        try:
            return _decode(im, where)
        except MapImageError:
            raise
        except MemoryError:
            raise ImageTooLargeError(f"{where}: out of memory decoding {width} x {height} "
                                     "pixels; lower max_pixels or free memory") from None
        except Exception as exc:  # truncated data: OSError, zlib.error, ...
            raise MapImageError(f"{where}: corrupt or truncated image data: {exc}") from None


def _decode(im, where: str) -> Pixels:
    """The pixels of an opened Pillow image (decoding happens here)."""
    mode = im.mode
    if mode in _GREY16_MODES:
        grey = np.asarray(im).astype(np.uint32)
        return Pixels(grey * 3, None, 65535, mode)
    if mode == "I":  # Pillow's 32-bit integers: 16-bit PGM/PPM and some TIFFs
        grey = np.asarray(im)
        if grey.min() < 0 or grey.max() > 65535:
            raise MapImageError(f"{where}: 32-bit integer pixels outside 0..65535; save "
                                "the map as 8-bit (or 16-bit) grey or colour")
        return Pixels(grey.astype(np.uint32) * 3, None, 65535, mode)
    transparent = "transparency" in im.info
    if mode in ("1", "L") and not transparent:
        grey = np.asarray(im.convert("L")).astype(np.uint16)
        return Pixels(grey * 3, None, 255, mode)
    if mode in _ALPHA_MODES or (transparent and mode in _COLOUR_MODES | {"1", "L"}):
        rgba = np.asarray(im.convert("RGBA"))
        return Pixels(rgba[..., :3].sum(axis=2, dtype=np.uint16), rgba[..., 3].copy(),
                      255, mode)
    if mode in _COLOUR_MODES:
        rgb = np.asarray(im.convert("RGB"))
        return Pixels(rgb.sum(axis=2, dtype=np.uint16), None, 255, mode)
    raise MapImageError(f"{where}: pixel format {mode!r} has no grey or colour reading; "
                        "save the map as 8-bit grey, RGB or RGBA (PNG, PGM or BMP)")


def _unit_number(value, name: str) -> float:
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, float, np.number)):
        raise AstarStudyError(f"{name} must be a number in [0, 1], got {value!r}")
    value = float(value)
    if not (0.0 <= value <= 1.0) or math.isnan(value):
        raise AstarStudyError(f"{name} must be in [0, 1], got {value}")
    return value


def read_image_map(path, threshold: float = 0.5, negate: bool = False,
                   max_pixels: int = MAX_PIXELS) -> np.ndarray:
    """Read an image drawn as a map (PNG, PGM, BMP, GIF, TIFF, JPEG or WebP): dark pixels
    are obstacles.

    Each pixel's brightness is the mean of its colour channels divided by the largest
    channel value (255, or 65535 for 16-bit grey), so black is 0 and white is 1; a grey
    pixel is its grey value. A pixel with alpha is first laid over white (a transparent
    background is free): brightness = a * c + (1 - a), with a the opacity and c the
    colour's brightness, both in [0, 1]. A pixel is an obstacle when
    ``brightness < threshold``, or with ``negate`` when ``1 - brightness < threshold``
    (light pixels are obstacles). Row 0 of the grid is the image's top row.

    Parameters
    ----------
    path : str or os.PathLike
    threshold : float
        In [0, 1]; 0.5 splits the grey scale in the middle (127 is dark, 128 light).
    negate : bool
        Read light pixels as obstacles instead.
    max_pixels : int
        Refuse an image whose header declares more pixels (:data:`MAX_PIXELS`).

    Returns
    -------
    grid : ndarray of bool, shape (height, width)
        True = obstacle.

    Raises
    ------
    MapImageError
        Missing, unreadable, corrupt or unsupported image (see :func:`load_pixels`).
    ImageTooLargeError
        More pixels than ``max_pixels``.
    AstarStudyError
        ``threshold`` not a number in [0, 1], or ``negate`` not a bool.

    Examples
    --------
    >>> import numpy as np, tempfile, os
    >>> from PIL import Image
    >>> import astar_study as ast
    >>> path = os.path.join(tempfile.mkdtemp(), "room.png")
    >>> Image.fromarray(np.array([[255, 0, 255]], dtype=np.uint8)).save(path)
    >>> ast.read_image_map(path)
    array([[False,  True, False]])
    """
    threshold = _unit_number(threshold, "threshold")
    if not isinstance(negate, (bool, np.bool_)):
        raise AstarStudyError(f"negate must be True or False, got {negate!r}")
    px = load_pixels(path, max_pixels)
    m = px.maxval
    if px.alpha is None:
        key = px.total  # brightness = total / (3 m)
        scale = 3 * m
    else:
        # Over white, in integers: a*total + (m - a)*3m, divided by 3 m**2.
        a = px.alpha.astype(np.int32)
        key = a * px.total.astype(np.int32) + (m - a) * (3 * m)
        scale = 3 * m * m
    brightness = np.arange(scale + 1, dtype=np.float64) / scale
    value = 1.0 - brightness if negate else brightness
    return (value < threshold)[key]
