"""ROS map_server maps and image maps: every mode, negate and threshold edge against the
documented reading (computed here pixel by pixel), colour and alpha, the write -> read
round trip, Nav2's real maps, world <-> cell conversion, and every bad input.

The reading under test is nav2_map_server's (map_io.cpp): shade = mean of the channels /
255 (alpha averaged in only in trinary mode), occ = 1 - shade (or shade with negate),
trinary 100 if occ > occupied, 0 if occ < free, else -1; scale -1 unless opaque, else the
same two tests and rint((occ - free) / (occupied - free) * 100) between; raw the rounded
mean of red, green and blue, -1 above 100.
"""

from __future__ import annotations

import math
import os
import struct
import zlib
from pathlib import Path

import numpy as np
import pytest
import yaml
from PIL import Image

import astar_study as ast

ROS = ast.data_path("ros")


# --- helpers ---------------------------------------------------------------------------

def write_image(path: Path, pixels: np.ndarray, mode: str | None = None, **save) -> Path:
    Image.fromarray(pixels, mode).save(path, **save)
    return path


def write_yaml(folder: Path, image: str, name: str = "map.yaml", **fields) -> Path:
    doc = {"image": image, "resolution": 0.05, "origin": [0.0, 0.0, 0.0], "negate": 0,
           "occupied_thresh": 0.65, "free_thresh": 0.196}
    doc.update(fields)
    doc = {k: v for k, v in doc.items() if v is not None}
    path = folder / name
    # repr keeps every float exact; PyYAML writes floats with repr too.
    path.write_text(yaml.safe_dump(doc, default_flow_style=None))
    return path


def ros_map(tmp_path, pixels, pil_mode=None, suffix=".png", **fields):
    image = write_image(tmp_path / f"img{suffix}", pixels, pil_mode)
    return ast.read_ros_map(write_yaml(tmp_path, image.name, **fields))


def grey_row(values) -> np.ndarray:
    return np.asarray([values], dtype=np.uint8)


def reference(channels, alpha, mode, negate, occupied, free, maxval=255):
    """The documented reading of one pixel, written out directly. ``channels`` are the
    red, green and blue values (a grey pixel is three equal ones)."""
    values = list(channels) + ([alpha] if mode == "trinary" and alpha is not None else [])
    shade = sum(values) / len(values) / maxval
    if mode == "raw":
        v = math.floor(shade * 255 + 0.5)
        return v if v <= 100 else -1
    if mode == "scale" and alpha is not None and alpha != maxval:
        return -1
    occ = shade if negate else 1.0 - shade
    if occ > occupied:
        return 100
    if occ < free:
        return 0
    if mode == "trinary":
        return -1
    # in map_io.cpp's order: a tie such as 87.5 can come out as 87.49999999999999
    return int(np.rint((occ - free) / (occupied - free) * 100.0))


def occ(x: int) -> float:
    """Occupancy of grey value x without negate."""
    return 1.0 - x / 255


# --- every mode, negate, and all 256 grey values ----------------------------------------

@pytest.mark.parametrize("mode", ["trinary", "scale", "raw"])
@pytest.mark.parametrize("negate", [0, 1])
@pytest.mark.parametrize("thresholds", [(0.65, 0.196), (0.65, 0.25), (1.0, 0.0), (0.9, 0.1)])
def test_every_grey_value(tmp_path, mode, negate, thresholds):
    occupied, free = thresholds
    pixels = np.arange(256, dtype=np.uint8).reshape(16, 16)
    m = ros_map(tmp_path, pixels, mode=mode, negate=negate, occupied_thresh=occupied,
                free_thresh=free)
    want = np.array([[reference((x, x, x), None, mode, negate, occupied, free)
                      for x in row] for row in pixels.tolist()], dtype=np.int8)
    assert m.occupancy.dtype == np.int8 and m.occupancy.shape == (16, 16)
    assert (m.occupancy == want).all()
    assert m.mode == mode and m.negate == bool(negate)


def test_hand_values_trinary_scale_raw(tmp_path):
    """A few pixels worked out by hand, not through the reference function."""
    px = grey_row([0, 100, 205, 254, 255])
    tri = ros_map(tmp_path, px, mode="trinary")
    assert tri.occupancy.tolist() == [[100, -1, -1, 0, 0]]  # 205: occ 0.19608 > 0.196
    assert ros_map(tmp_path, px, mode="trinary", free_thresh=0.25).occupancy.tolist() \
        == [[100, -1, 0, 0, 0]]  # depot's 0.25 reads 205 as free
    # scale, thresholds 0 / 1: rint(100 * occ): 100, rint(60.78) = 61, rint(19.6) = 20, 0, 0
    sc = ros_map(tmp_path, px, mode="scale", occupied_thresh=1.0, free_thresh=0.0)
    assert sc.occupancy.tolist() == [[100, 61, 20, 0, 0]]
    raw = ros_map(tmp_path, grey_row([0, 42, 100, 101, 255]), mode="raw")
    assert raw.occupancy.tolist() == [[0, 42, 100, -1, -1]]
    # negate does not apply in raw mode (Nav2)
    assert ros_map(tmp_path, grey_row([0, 42, 100, 101, 255]), mode="raw",
                   negate=1).occupancy.tolist() == [[0, 42, 100, -1, -1]]


def test_default_mode_is_trinary_and_mode_case(tmp_path):
    px = grey_row([0, 128, 255])
    assert ros_map(tmp_path, px, mode=None).mode == "trinary"
    assert ros_map(tmp_path, px, mode=None).occupancy.tolist() == [[100, -1, 0]]
    assert ros_map(tmp_path, px, mode="Scale").mode == "scale"


# --- threshold edges --------------------------------------------------------------------

def test_trinary_edges_exactly_at_thresholds(tmp_path):
    """occupied = occ(100), free = occ(200): both comparisons strict, so the two pixels
    exactly at a threshold are unknown."""
    px = grey_row([99, 100, 101, 199, 200, 201])
    m = ros_map(tmp_path, px, occupied_thresh=occ(100), free_thresh=occ(200))
    assert m.occupancy.tolist() == [[100, -1, -1, -1, -1, 0]]


def test_trinary_edges_negated(tmp_path):
    """With negate occ = x / 255: occupied = 200/255, free = 100/255."""
    px = grey_row([99, 100, 101, 199, 200, 201])
    m = ros_map(tmp_path, px, negate=1, occupied_thresh=200 / 255, free_thresh=100 / 255)
    assert m.occupancy.tolist() == [[0, -1, -1, -1, -1, 100]]


@pytest.mark.parametrize("negate", [0, 1])
def test_edges_one_ulp_either_side(tmp_path, negate):
    """A threshold one float step below a pixel's occupancy makes it occupied (free one
    step above); exactly equal, it is unknown."""
    x = 90
    p = x / 255 if negate else occ(x)
    px = grey_row([x])
    below, above = np.nextafter(p, -1.0), np.nextafter(p, 2.0)
    read = lambda o, f: ros_map(tmp_path, px, negate=negate, occupied_thresh=float(o),  # noqa: E731
                                free_thresh=float(f)).occupancy[0, 0]
    assert read(below, 0.0) == 100
    assert read(p, 0.0) == -1
    assert read(1.0, above) == 0
    assert read(1.0, p) == -1


def test_scale_edges(tmp_path):
    """occupied = occ(50) = 205/255, free = occ(200) = 55/255: at a threshold the formula
    gives 0 or 100 exactly; one grey step inside gives 1 and 99."""
    px = grey_row([49, 50, 51, 199, 200, 201])
    m = ros_map(tmp_path, px, mode="scale", occupied_thresh=occ(50), free_thresh=occ(200))
    # 51: rint(100 * 149 / 150) = 99; 199: rint(100 * 1 / 150) = 1
    assert m.occupancy.tolist() == [[100, 100, 99, 1, 0, 0]]


def test_scale_rounds_half_to_even(tmp_path):
    """Thresholds 0.1 / 0.9 put pixels 51 and 102 exactly on ties in floating point:
    (1 - 51/255 - 0.1) / 0.8 * 100 = 87.5 and 62.5, which rint takes to the even 88 and
    62 (half-up would give 63); with negate, 51 and 153 give 12.5 -> 12 and 62.5 -> 62."""
    kw = dict(mode="scale", occupied_thresh=0.9, free_thresh=0.1)
    assert ros_map(tmp_path, grey_row([51, 102]), **kw).occupancy.tolist() == [[88, 62]]
    assert ros_map(tmp_path, grey_row([51, 153]), negate=1, **kw).occupancy.tolist() \
        == [[12, 62]]


# --- colour, alpha, formats -------------------------------------------------------------

def test_colour_is_the_mean_of_the_channels(tmp_path):
    rgb = np.array([[[30, 60, 90], [0, 0, 255], [255, 255, 0], [200, 210, 220]]], np.uint8)
    for mode in ("trinary", "scale"):
        colour = ros_map(tmp_path, rgb, mode=mode, free_thresh=0.3)
        means = rgb.astype(int).mean(axis=2).astype(np.uint8)  # all means are integers
        (tmp_path / "grey").mkdir(exist_ok=True)
        grey = ros_map(tmp_path / "grey", means, mode=mode, free_thresh=0.3)
        assert (colour.occupancy == grey.occupancy).all(), mode
    # means 60, 85, 170, 210: occ 0.765 and 2/3 > 0.65 occupied, 1/3 unknown, 0.176 free
    assert ros_map(tmp_path, rgb).occupancy.tolist() == [[100, 100, -1, 0]]


def test_raw_colour_mean_rounded(tmp_path):
    rgb = np.array([[[1, 2, 2], [1, 1, 2], [100, 100, 101], [100, 101, 101]]], np.uint8)
    assert ros_map(tmp_path, rgb, mode="raw").occupancy.tolist() == [[2, 1, 100, -1]]


def test_alpha_in_trinary_is_averaged_in(tmp_path):
    """Nav2 averages (R, G, B, A) in trinary mode: white transparent = mean 191.25,
    occ 0.25 -> unknown; black transparent -> occupied; an LA pixel (255, 0) counts its
    grey three times: (3 * 255 + 0) / 4, the same."""
    rgba = np.array([[[255, 255, 255, 0], [0, 0, 0, 0], [255, 255, 255, 255],
                      [255, 255, 255, 128]]], np.uint8)
    m = ros_map(tmp_path, rgba, "RGBA")
    # last: mean (765 + 128) / 4 = 223.25, occ 0.1245 < 0.196 -> free
    assert m.occupancy.tolist() == [[-1, 100, 0, 0]]
    la = np.array([[[255, 0], [0, 0], [255, 255]]], np.uint8)
    assert ros_map(tmp_path, la, "LA").occupancy.tolist() == [[-1, 100, 0]]


def test_alpha_in_scale_is_unknown_unless_opaque(tmp_path):
    rgba = np.array([[[0, 0, 0, 255], [0, 0, 0, 254], [0, 0, 0, 0], [255, 255, 255, 255],
                      [128, 128, 128, 255]]], np.uint8)
    m = ros_map(tmp_path, rgba, "RGBA", mode="scale", occupied_thresh=1.0, free_thresh=0.0)
    # 128: occ 127/255 -> rint(49.8) = 50
    assert m.occupancy.tolist() == [[100, -1, -1, 0, 50]]


def test_alpha_ignored_in_raw(tmp_path):
    rgba = np.array([[[7, 7, 7, 0], [7, 7, 7, 255]]], np.uint8)
    assert ros_map(tmp_path, rgba, "RGBA", mode="raw").occupancy.tolist() == [[7, 7]]


@pytest.mark.parametrize("mode", ["trinary", "scale", "raw"])
def test_rgba_against_reference(tmp_path, mode):
    rng = np.random.default_rng(7)
    rgba = rng.integers(0, 256, size=(12, 12, 4), dtype=np.uint8)
    rgba[::2, :, 3] = 255  # half of the pixels opaque
    m = ros_map(tmp_path, rgba, "RGBA", mode=mode, free_thresh=0.3, occupied_thresh=0.7)
    want = [[reference(p[:3], p[3], mode, 0, 0.7, 0.3) for p in row] for row in rgba.tolist()]
    assert m.occupancy.tolist() == want


def test_palette_with_transparency(tmp_path):
    """A palette PNG whose entry 0 is transparent: alpha 0 for those pixels."""
    im = Image.fromarray(np.array([[0, 1]], np.uint8), "P")
    im.putpalette([0, 0, 0, 255, 255, 255] + [0] * 762)
    im.save(tmp_path / "p.png", transparency=0)
    m = ast.read_ros_map(write_yaml(tmp_path, "p.png", mode="scale"))
    assert m.occupancy.tolist() == [[-1, 0]]


@pytest.mark.parametrize("suffix", [".pgm", ".png", ".bmp", ".tiff", ".gif"])
def test_grey_formats_agree(tmp_path, suffix):
    px = np.arange(0, 256, 4, dtype=np.uint8).reshape(8, 8)
    m = ros_map(tmp_path, px, suffix=suffix, free_thresh=0.3)
    want = [[reference((x, x, x), None, "trinary", 0, 0.65, 0.3) for x in r]
            for r in px.tolist()]
    assert m.occupancy.tolist() == want


def test_bilevel_bmp(tmp_path):
    im = Image.fromarray(np.array([[0, 255, 0]], np.uint8)).convert("1")
    im.save(tmp_path / "b.bmp")
    assert ast.read_ros_map(write_yaml(tmp_path, "b.bmp")).occupancy.tolist() \
        == [[100, 0, 100]]


def test_sixteen_bit_grey(tmp_path):
    """16-bit grey: shade = value / 65535."""
    values = np.array([[0, 22937, 22938, 65535]], np.uint16)  # occ 0.65000..., 0.64999...
    Image.fromarray(values).save(tmp_path / "g16.png")
    m = ast.read_ros_map(write_yaml(tmp_path, "g16.png"))
    want = [reference((v, v, v), None, "trinary", 0, 0.65, 0.196, 65535)
            for v in values[0].tolist()]
    assert m.occupancy.tolist() == [want]
    assert want == [100, 100, -1, 0]


# --- image path, orientation, grid ------------------------------------------------------

def test_image_path_is_relative_to_the_yaml(tmp_path, monkeypatch):
    (tmp_path / "maps" / "img").mkdir(parents=True)
    write_image(tmp_path / "maps" / "img" / "a.png", grey_row([0, 255]))
    y = write_yaml(tmp_path / "maps", "img/a.png")
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    monkeypatch.chdir(elsewhere)
    m = ast.read_ros_map(os.path.relpath(y, elsewhere))
    assert m.occupancy.tolist() == [[100, 0]]
    assert m.image.resolve() == (tmp_path / "maps" / "img" / "a.png").resolve()
    absolute = write_yaml(tmp_path / "maps", str(tmp_path / "maps" / "img" / "a.png"),
                          name="abs.yaml")
    assert ast.read_ros_map(absolute).occupancy.tolist() == [[100, 0]]


def test_orientation_is_the_images(tmp_path):
    px = np.array([[0, 255], [255, 255]], np.uint8)  # top-left black
    m = ros_map(tmp_path, px)
    assert m.occupancy.tolist() == [[100, 0], [0, 0]]


def test_grid_policies_and_lethal(tmp_path):
    px = grey_row([0, 128, 255, 100])
    m = ros_map(tmp_path, px)
    assert m.occupancy.tolist() == [[100, -1, 0, -1]]
    assert m.grid.tolist() == [[True, True, False, True]]
    free = ast.read_ros_map(write_yaml(tmp_path, "img.png"), unknown="free")
    assert free.grid.tolist() == [[True, False, False, False]]
    scale = ast.read_ros_map(write_yaml(tmp_path, "img.png", mode="scale",
                                        occupied_thresh=1.0, free_thresh=0.0), lethal=50)
    # scale values: 100, rint(49.8) = 50, 0, rint(60.8) = 61
    assert scale.occupancy.tolist() == [[100, 50, 0, 61]]
    assert scale.grid.tolist() == [[True, True, False, True]]
    assert not m.occupancy.flags.writeable and not m.grid.flags.writeable


# --- Nav2's real maps -------------------------------------------------------------------

def parse_pgm(path: Path) -> np.ndarray:
    """A binary 8-bit PGM read by hand (no Pillow): header tokens, then the raster."""
    data = path.read_bytes()
    tokens, i = [], 0
    while len(tokens) < 4:
        while data[i:i + 1].isspace():
            i += 1
        if data[i:i + 1] == b"#":
            i = data.index(b"\n", i) + 1
            continue
        j = i
        while not data[j:j + 1].isspace():
            j += 1
        tokens.append(data[i:j])
        i = j
    assert tokens[0] == b"P5" and tokens[3] == b"255"
    w, h = int(tokens[1]), int(tokens[2])
    return np.frombuffer(data[i + 1:i + 1 + w * h], np.uint8).reshape(h, w)


@pytest.mark.parametrize("name", ["depot", "warehouse", "tb3_sandbox", "depot_keepout",
                                  "depot_speed"])
def test_real_maps_match_their_yaml_and_image(name):
    meta = yaml.safe_load((ROS / f"{name}.yaml").read_text())
    pixels = parse_pgm(ROS / meta["image"])
    m = ast.read_ros_map(ROS / f"{name}.yaml")
    assert m.shape == pixels.shape
    assert m.resolution == meta["resolution"]
    assert m.origin == tuple(float(v) for v in meta["origin"])
    assert m.mode == meta.get("mode", "trinary")
    # every pixel by the documented rule, from the hand-parsed raster
    mode = meta.get("mode", "trinary")
    lut = np.array([reference((x, x, x), None, mode, meta["negate"],
                              meta["occupied_thresh"], meta["free_thresh"])
                    for x in range(256)], np.int8)
    assert (m.occupancy == lut[pixels]).all()


def test_real_map_free_fractions():
    depot = ast.read_ros_map(ROS / "depot.yaml")
    warehouse = ast.read_ros_map(ROS / "warehouse.yaml")
    assert depot.shape == (307, 604) and depot.resolution == 0.05
    assert warehouse.shape == (1674, 1006) and warehouse.resolution == 0.03
    # depot's free_thresh 0.25 reads its grey border as free: mostly free, walls ~3 %
    assert 0.9 < (depot.occupancy == 0).mean() < 0.99
    assert 0.01 < (depot.occupancy == 100).mean() < 0.1
    # warehouse: free floor, shelves occupied, unknown outside the walls
    assert 0.7 < (warehouse.occupancy == 0).mean() < 0.95
    assert 0.05 < (warehouse.occupancy == -1).mean() < 0.25
    assert (warehouse.grid == (warehouse.occupancy != 0)).all()


# --- world <-> cell ---------------------------------------------------------------------

def make_map(shape=(4, 6), resolution=0.5, origin=(1.0, 2.0, 0.0)):
    z = np.zeros(shape, np.int8)
    return ast.RosMap(z, z.astype(bool), resolution, origin)


def test_hand_worked_cells():
    m = make_map((2, 3), 0.5, (1.0, 2.0, 0.0))
    assert m.cell_to_world(1, 0) == (1.25, 2.25)   # bottom-left cell = image's last row
    assert m.cell_to_world(0, 2) == (2.25, 2.75)   # top-right
    assert m.world_to_cell(1.0, 2.0) == (1, 0)     # the origin corner itself
    assert m.world_to_cell(2.49, 2.99) == (0, 2)
    assert m.world_to_cell(1.5, 2.5) == (0, 1)     # a shared corner: the cell above-right
    assert m.extent == (1.0, 2.5, 2.0, 3.0)


@pytest.mark.parametrize("origin", [(0.0, 0.0, 0.0), (-15.1, -25.0, 0.0), (3.3, -7.7, 0.7),
                                    (-2.0, 5.0, -math.pi / 2), (0.5, 0.5, 7.0)])
def test_inverse_on_cell_centres(origin):
    m = make_map((7, 11), 0.03, origin)
    rows, cols = np.meshgrid(np.arange(7), np.arange(11), indexing="ij")
    x, y = m.cell_to_world(rows, cols)
    r, c = m.world_to_cell(x, y)
    assert (r == rows).all() and (c == cols).all()
    assert r.dtype == np.int64 and x.shape == (7, 11)


def test_matches_costmap_formula_without_yaw():
    """Nav2's Costmap2D: mx = int((wx - ox) / res), my likewise, counted from the bottom;
    the centre of (mx, my) is origin + (m + 0.5) * res."""
    m = make_map((40, 60), 0.05, (-3.0, 1.25, 0.0))
    rng = np.random.default_rng(11)
    wx = rng.uniform(-3.0, -3.0 + 60 * 0.05, 500)
    wy = rng.uniform(1.25, 1.25 + 40 * 0.05, 500)
    mx = ((wx + 3.0) / 0.05).astype(int)
    my = ((wy - 1.25) / 0.05).astype(int)
    r, c = m.world_to_cell(wx, wy)
    assert (c == mx).all() and (r == 39 - my).all()
    x, y = m.cell_to_world(39 - my, mx)
    assert np.allclose(x, -3.0 + (mx + 0.5) * 0.05, rtol=0, atol=1e-12)
    assert np.allclose(y, 1.25 + (my + 0.5) * 0.05, rtol=0, atol=1e-12)


def test_origin_corner_cases():
    m = make_map((4, 6), 0.5, (1.0, 2.0, 0.0))
    right, top = 1.0 + 6 * 0.5, 2.0 + 4 * 0.5
    assert m.world_to_cell(np.nextafter(right, 0), 2.0) == (3, 5)
    assert m.world_to_cell(1.0, np.nextafter(top, 0)) == (0, 0)
    for x, y in [(right, 2.0), (1.0, top), (np.nextafter(1.0, 0), 2.0),
                 (1.0, np.nextafter(2.0, 0))]:
        with pytest.raises(ast.OutsideMapError, match="lies outside the map"):
            m.world_to_cell(x, y)
        assert m.world_to_cell(x, y, strict=False) is None


def test_yaw_rotates_the_map_frame():
    """yaw = pi/2: the map's x axis points along world +y, its y axis along world -x."""
    m = make_map((4, 6), 1.0, (10.0, 20.0, math.pi / 2))
    x, y = m.cell_to_world(3, 0)  # bottom-left cell, local centre (0.5, 0.5)
    assert x == pytest.approx(9.5) and y == pytest.approx(20.5)
    x, y = m.cell_to_world(3, 5)  # local (5.5, 0.5)
    assert x == pytest.approx(9.5) and y == pytest.approx(25.5)
    assert m.world_to_cell(9.5, 25.5) == (3, 5)
    with pytest.raises(ast.OutsideMapError):
        m.world_to_cell(10.5, 20.5)  # local (0.5, -0.5): below the map


def test_yaw_read_as_given(tmp_path):
    write_image(tmp_path / "a.png", grey_row([255, 255]))
    for yaw in (0.7853981633974483, -3.0, 7.0):
        m = ast.read_ros_map(write_yaml(tmp_path, "a.png", origin=[-1.5, 2.25, yaw]))
        assert m.origin == (-1.5, 2.25, yaw)


def test_vectorised_and_masked():
    m = make_map((4, 6), 0.5, (0.0, 0.0, 0.0))
    r, c = m.world_to_cell(np.array([0.1, 2.9, 5.0]), 0.1, strict=False)
    assert isinstance(r, np.ma.MaskedArray)
    assert r.mask.tolist() == [False, False, True] and c.mask.tolist() == [False, False, True]
    assert r.compressed().tolist() == [3, 3] and c.compressed().tolist() == [0, 5]
    r, c = m.world_to_cell([[0.1], [0.6]], [0.1, 1.9])  # broadcasting (2,1) x (2,)
    assert r.shape == (2, 2) and r.tolist() == [[3, 0], [3, 0]] and c.tolist() == [[0, 0],
                                                                                   [1, 1]]
    with pytest.raises(ast.OutsideMapError, match="1 of 3 points outside"):
        m.world_to_cell([0.1, 2.9, 5.0], 0.1)


def test_bad_world_points_and_cells():
    m = make_map()
    with pytest.raises(ast.OutsideMapError, match="must be finite"):
        m.world_to_cell(float("nan"), 2.5)
    with pytest.raises(ast.OutsideMapError, match="numbers"):
        m.world_to_cell("a", 2.5)
    with pytest.raises(ast.OutsideMapError, match=r"cell \(4, 0\) is outside the map"):
        m.cell_to_world(4, 0)
    with pytest.raises(ast.OutsideMapError, match="integer rows and columns"):
        m.cell_to_world(0.5, 1)
    for bad in (float("nan"), 1e300, True, "x"):
        with pytest.raises(ast.OutsideMapError, match="integer rows and columns"):
            m.cell_to_world(bad, 1)
    assert m.cell_to_world(np.float64(1.0), 2) == m.cell_to_world(1, 2)
    z = np.zeros((2, 2), np.int8)
    for resolution, origin in ((0.0, (0, 0, 0)), (math.inf, (0, 0, 0)), (1.0, (0, 0)),
                               (1.0, (0, math.nan, 0)), ("a", (0, 0, 0))):
        with pytest.raises(ast.RosMapError, match="RosMap: origin"):
            ast.RosMap(z, z.astype(bool), resolution, origin)


# --- write -> read round trip -----------------------------------------------------------

def test_round_trip_trinary(tmp_path):
    rng = np.random.default_rng(3)
    occupancy = rng.choice(np.array([-1, 0, 100], np.int8), size=(23, 31))
    path = ast.write_ros_map(occupancy, tmp_path / "t.yaml", resolution=0.025,
                             origin=(-3.2, 1e-7, 0.3))
    back = ast.read_ros_map(path)
    assert back.mode == "trinary" and back.image.name == "t.pgm"
    assert (back.occupancy == occupancy).all()
    assert back.resolution == 0.025 and back.origin == (-3.2, 1e-7, 0.3)
    # the image holds Nav2's map-saver values, the YAML every required field
    assert set(np.unique(parse_pgm(tmp_path / "t.pgm")).tolist()) == {0, 205, 254}
    meta = yaml.safe_load((tmp_path / "t.yaml").read_text())
    assert meta == {"image": "t.pgm", "mode": "trinary", "resolution": 0.025,
                    "origin": [-3.2, 1e-7, 0.3], "negate": 0, "occupied_thresh": 0.65,
                    "free_thresh": 0.196}


def test_round_trip_scale_every_value(tmp_path):
    occupancy = np.arange(-1, 101, dtype=np.int8).reshape(6, 17)
    path = ast.write_ros_map(occupancy, tmp_path / "s.yaml", resolution=0.05)
    back = ast.read_ros_map(path)
    assert back.mode == "scale" and back.image.suffix == ".png"
    assert (back.occupancy == occupancy).all()


def test_round_trip_raw(tmp_path):
    occupancy = np.arange(-1, 101, dtype=np.int8).reshape(17, 6)
    back = ast.read_ros_map(ast.write_ros_map(occupancy, tmp_path / "r.yml", 0.1,
                                              mode="raw"))
    assert back.mode == "raw" and (back.occupancy == occupancy).all()


@pytest.mark.parametrize("name", ["warehouse", "depot_speed"])
def test_round_trip_real_maps(tmp_path, name):
    m = ast.read_ros_map(ROS / f"{name}.yaml")
    back = ast.read_ros_map(ast.write_ros_map(m, tmp_path / f"{name}.yaml"))
    assert (back.occupancy == m.occupancy).all()
    assert (back.resolution, back.origin, back.mode) == (m.resolution, m.origin, m.mode)
    # writing the read-back map again gives the same bytes
    first = (tmp_path / f"{name}.yaml").read_bytes(), back.image.read_bytes()
    ast.write_ros_map(back, tmp_path / f"{name}.yaml")
    assert ((tmp_path / f"{name}.yaml").read_bytes(), back.image.read_bytes()) == first


def test_write_replaces_atomically(tmp_path, monkeypatch):
    old = ast.write_ros_map(np.zeros((2, 2), np.int8), tmp_path / "m.yaml", 1.0)
    before = sorted(p.name for p in tmp_path.iterdir())
    contents = {p.name: p.read_bytes() for p in tmp_path.iterdir()}

    def fail(self, *args, **kwargs):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(Image.Image, "save", fail)
    with pytest.raises(ast.RosMapError, match="cannot write: No space left"):
        ast.write_ros_map(np.full((3, 3), 100, np.int8), old, 1.0)
    assert sorted(p.name for p in tmp_path.iterdir()) == before  # no temporary left
    assert {p.name: p.read_bytes() for p in tmp_path.iterdir()} == contents


def test_write_bad_input(tmp_path):
    z = np.zeros((2, 2), np.int8)
    cases = [
        ((np.zeros(3), tmp_path / "a.yaml", 1.0), {}, "non-empty 2-D array"),
        ((np.zeros((0, 2)), tmp_path / "a.yaml", 1.0), {}, "non-empty 2-D array"),
        ((np.array([[0, 101]]), tmp_path / "a.yaml", 1.0), {}, r"occupancy\[0, 1\] = 101"),
        ((np.array([[0.5, 0]]), tmp_path / "a.yaml", 1.0), {}, "must hold integers"),
        ((np.array([[np.nan, 0]]), tmp_path / "a.yaml", 1.0), {}, "must hold integers"),
        ((np.array([[True]]), tmp_path / "a.yaml", 1.0), {}, "non-empty 2-D array"),
        ((np.array([[50]]), tmp_path / "a.yaml", 1.0), {"mode": "trinary"}, "values 1..99"),
        ((z, tmp_path / "a.yaml", 1.0), {"mode": "binary"}, "unknown mode 'binary'"),
        ((z, tmp_path / "a.txt", 1.0), {}, r"must end in \.yaml or \.yml"),
        ((z, tmp_path / "no" / "a.yaml", 1.0), {}, "does not exist"),
        ((z, tmp_path / "a.yaml"), {}, "resolution .* is required"),
        ((z, tmp_path / "a.yaml", 0.0), {}, "resolution must be positive"),
        ((z, tmp_path / "a.yaml", "x"), {}, "'resolution' must be a number"),
        ((z, tmp_path / "a.yaml", 1.0), {"origin": (0, 0)}, r"origin must be \(x, y, yaw\)"),
        ((z, tmp_path / "a.yaml", 1.0), {"origin": (0, 0, math.inf)}, "must be finite"),
    ]
    for args, kwargs, message in cases:
        with pytest.raises(ast.RosMapError, match=message):
            ast.write_ros_map(*args, **kwargs)
    assert list(tmp_path.iterdir()) == []


# --- bad input: the YAML ----------------------------------------------------------------

def write_text(tmp_path, text: str, name: str = "m.yaml") -> Path:
    write_image(tmp_path / "a.png", grey_row([0, 255]))
    path = tmp_path / name
    path.write_text(text)
    return path


GOOD = ("image: a.png\nresolution: 0.05\norigin: [0.0, 0.0, 0.0]\nnegate: 0\n"
        "occupied_thresh: 0.65\nfree_thresh: 0.196\n")


def with_field(key: str, value: str | None) -> str:
    lines = [line for line in GOOD.splitlines() if not line.startswith(key + ":")]
    if value is not None:
        lines.append(f"{key}: {value}")
    return "\n".join(lines) + "\n"


def test_good_text_reads(tmp_path):
    assert ast.read_ros_map(write_text(tmp_path, GOOD)).occupancy.tolist() == [[100, 0]]


@pytest.mark.parametrize("key,value,message", [
    ("resolution", None, "field 'resolution' is missing"),
    ("resolution", "abc", "field 'resolution' must be a number, got 'abc'"),
    ("resolution", "[1]", "field 'resolution' must be a number"),
    ("resolution", "true", "field 'resolution' must be a number, got True"),
    ("resolution", "0", "field 'resolution' must be positive"),
    ("resolution", "-0.05", "field 'resolution' must be positive"),
    ("resolution", ".nan", "field 'resolution' must be finite"),
    ("resolution", ".inf", "field 'resolution' must be finite"),
    ("image", None, "field 'image' must name the image file"),
    ("image", "''", "field 'image' must name the image file"),
    ("image", "[a.png]", "field 'image' must name the image file"),
    ("origin", None, r"field 'origin' must be \[x, y, yaw\]"),
    ("origin", "[0, 0]", r"field 'origin' must be \[x, y, yaw\]"),
    ("origin", "[0, 0, x]", "field 'origin' must be a number, got 'x'"),
    ("origin", "0", r"field 'origin' must be \[x, y, yaw\]"),
    ("occupied_thresh", None, "field 'occupied_thresh' is missing"),
    ("occupied_thresh", "1.5", r"field 'occupied_thresh' must be in \[0, 1\], got 1.5"),
    ("occupied_thresh", "high", "field 'occupied_thresh' must be a number"),
    ("free_thresh", None, "field 'free_thresh' is missing"),
    ("free_thresh", "-0.1", r"field 'free_thresh' must be in \[0, 1\], got -0.1"),
    ("free_thresh", "0.65", "free_thresh 0.65 must be below occupied_thresh 0.65"),
    ("free_thresh", "0.9", "free_thresh 0.9 must be below occupied_thresh 0.65"),
    ("negate", None, "field 'negate' is missing"),
    ("negate", "0.5", "field 'negate' must be 0, 1 or a boolean, got 0.5"),
    ("negate", "maybe", "field 'negate' must be 0, 1 or a boolean, got 'maybe'"),
    ("mode", "binary", "unknown mode 'binary'; choose one of trinary, scale, raw"),
    ("mode", "3", "unknown mode 3"),
    ("mode", "", "unknown mode None"),
])
def test_bad_fields(tmp_path, key, value, message):
    path = write_text(tmp_path, with_field(key, value))
    with pytest.raises(ast.RosMapError, match=message) as info:
        ast.read_ros_map(path)
    assert str(path) in str(info.value)


@pytest.mark.parametrize("key,value,expected", [
    ("resolution", "'0.05'", 0.05),   # yaml-cpp converts a quoted number too
    ("resolution", "5e-2", 0.05),     # a string to PyYAML (no dot), a number to yaml-cpp
    ("resolution", "1", 1.0),
    ("negate", "true", True),
    ("negate", "'1'", True),
    ("negate", "'no'", False),
    ("negate", "2", True),            # Nav2 reads an int: nonzero is true
])
def test_accepted_spellings(tmp_path, key, value, expected):
    m = ast.read_ros_map(write_text(tmp_path, with_field(key, value)))
    assert getattr(m, key) == expected


@pytest.mark.parametrize("text,message", [
    ("- a\n- b\n", "the YAML is a list, not a mapping"),
    ("just a string\n", "the YAML is a str, not a mapping"),
    ("", "the YAML is a NoneType, not a mapping"),
    ("image: [a.png\n", "not valid YAML"),
    ("\tbad: indentation\n", "not valid YAML"),
    ("{[1, 2]: 3}\n", "not valid map YAML"),
    ("image: a.png\nresolution: 2001-13-45\n", "not a readable YAML map file"),
    ("image: a.png\nresolution: !!timestamp 2001-13-45\n", "not a readable YAML map file"),
    ("image: " + "[" * 5000 + "]" * 5000 + "\n", "not a readable YAML map file|not valid"),
])
def test_bad_yaml_documents(tmp_path, text, message):
    path = write_text(tmp_path, text)
    with pytest.raises(ast.RosMapError, match=message):
        ast.read_ros_map(path)


def test_python_tags_are_refused_and_nothing_runs(tmp_path):
    marker = tmp_path / "ran"
    text = (GOOD.replace("image: a.png", f"image: !!python/object/apply:os.system "
                                         f"['touch {marker}']"))
    path = write_text(tmp_path, text)
    with pytest.raises(ast.RosMapError, match="YAML tag refused .*safe loader"):
        ast.read_ros_map(path)
    assert not marker.exists()
    path.write_text(GOOD + "x: !!python/object:pathlib.Path {}\n")
    with pytest.raises(ast.RosMapError, match="YAML tag refused"):
        ast.read_ros_map(path)


def test_alias_bomb_is_harmless(tmp_path):
    """Aliases share one object under safe_load; the error quotes a shortened value."""
    text = GOOD.replace("origin: [0.0, 0.0, 0.0]", "a: &a [1, 1, 1, 1, 1, 1, 1, 1, 1]\n"
                        + "".join(f"{b}: &{b} [{', '.join(['*' + p] * 9)}]\n"
                                  for p, b in zip("abcdefgh", "bcdefghi"))
                        + "origin: [*i, 0, 0]")
    with pytest.raises(ast.RosMapError, match="field 'origin' must be a number") as info:
        ast.read_ros_map(write_text(tmp_path, text))
    assert len(str(info.value)) < 1000


def test_missing_and_odd_yaml_paths(tmp_path):
    with pytest.raises(ast.RosMapError, match="no such YAML file"):
        ast.read_ros_map(tmp_path / "none.yaml")
    with pytest.raises(ast.RosMapError, match="not a regular file"):
        ast.read_ros_map(tmp_path)
    with pytest.raises(ast.RosMapError, match="must be a str or path"):
        ast.read_ros_map(None)
    big = tmp_path / "big.yaml"
    big.write_bytes(b"#" * (2 << 20))
    with pytest.raises(ast.RosMapError, match="too large for a map YAML"):
        ast.read_ros_map(big)
    binary = tmp_path / "bin.yaml"
    binary.write_bytes(b"image: \xff\xfe\x00a.png\n")
    with pytest.raises(ast.RosMapError, match="not valid YAML"):
        ast.read_ros_map(binary)


def test_bad_arguments(tmp_path):
    path = write_text(tmp_path, GOOD)
    with pytest.raises(ast.AstarStudyError, match="unknown='maybe': choose 'obstacle'"):
        ast.read_ros_map(path, unknown="maybe")
    for lethal in (0, 101, 50.5, True):
        with pytest.raises(ast.AstarStudyError, match="lethal must be an integer in 1..100"):
            ast.read_ros_map(path, lethal=lethal)
    with pytest.raises(ast.AstarStudyError, match="max_pixels must be a positive integer"):
        ast.read_ros_map(path, max_pixels=0)


# --- bad input: the image ---------------------------------------------------------------

def test_missing_image(tmp_path):
    path = write_yaml(tmp_path, "gone.png")
    with pytest.raises(ast.MapImageError, match=r"m\w*\.yaml: field 'image': .*gone\.png: "
                                                "no such image file"):
        ast.read_ros_map(path)
    (tmp_path / "dir.png").mkdir()
    with pytest.raises(ast.MapImageError, match="field 'image': .*dir.png: not a file"):
        ast.read_ros_map(write_yaml(tmp_path, "dir.png"))


@pytest.mark.parametrize("content,message", [
    (b"", "not an image in a format read here"),
    (b"hello, not an image", "not an image in a format read here"),
    (b"%!PS-Adobe-3.0 EPSF-3.0\n%%BoundingBox: 0 0 10 10\n", "not an image in a format"),
    (b"P5\n4 4\n255\n\x00\x01", "corrupt or truncated"),
    (b"P5\n0 4\n255\n", "not an image in a format|no pixels"),  # Pillow refuses width 0
])
def test_unreadable_images(tmp_path, content, message):
    (tmp_path / "bad.pgm").write_bytes(content)
    with pytest.raises(ast.MapImageError, match=message) as info:
        ast.read_ros_map(write_yaml(tmp_path, "bad.pgm"))
    assert "field 'image'" in str(info.value) and "bad.pgm" in str(info.value)


def test_truncated_png(tmp_path):
    write_image(tmp_path / "a.png", np.random.default_rng(0).integers(0, 256, (64, 64),
                                                                      dtype=np.uint8))
    data = (tmp_path / "a.png").read_bytes()
    (tmp_path / "a.png").write_bytes(data[: len(data) // 2])
    with pytest.raises(ast.MapImageError, match="corrupt or truncated image data"):
        ast.read_ros_map(write_yaml(tmp_path, "a.png"))


def test_bit_depth_the_mode_cannot_take(tmp_path):
    Image.fromarray(np.array([[0, 65535]], np.uint16)).save(tmp_path / "g16.png")
    with pytest.raises(ast.MapImageError, match="field 'mode' is raw, which stores 8-bit "
                                                "pixel values, but the image .*16-bit"):
        ast.read_ros_map(write_yaml(tmp_path, "g16.png", mode="raw"))
    Image.fromarray(np.array([[0.5, 1.0]], np.float32)).save(tmp_path / "f.tiff")
    with pytest.raises(ast.MapImageError, match="pixel format 'F' has no grey or colour"):
        ast.read_ros_map(write_yaml(tmp_path, "f.tiff"))
    Image.fromarray(np.array([[0, 70000]], np.int32), "I").save(tmp_path / "i.tiff")
    with pytest.raises(ast.MapImageError, match="32-bit integer pixels outside 0..65535"):
        ast.read_ros_map(write_yaml(tmp_path, "i.tiff"))


def png_claiming(width: int, height: int) -> bytes:
    """A PNG whose header claims width x height grey pixels, with one tiny IDAT."""
    def chunk(kind: bytes, body: bytes) -> bytes:
        return struct.pack(">I", len(body)) + kind + body + struct.pack(
            ">I", zlib.crc32(kind + body) & 0xFFFFFFFF)
    ihdr = struct.pack(">IIBBBBB", width, height, 8, 0, 0, 0, 0)
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr)
            + chunk(b"IDAT", zlib.compress(b"\x00" * 64)) + chunk(b"IEND", b""))


@pytest.mark.parametrize("width,height", [(100_000, 100_000), (9000, 9000)])
def test_decompression_bomb_refused_before_decoding(tmp_path, width, height):
    """1e10 pixels trip Pillow's own check; 8.1e7 only ours (above 2**26)."""
    (tmp_path / "bomb.png").write_bytes(png_claiming(width, height))
    with pytest.raises(ast.ImageTooLargeError, match="decompression bomb") as info:
        ast.read_ros_map(write_yaml(tmp_path, "bomb.png"))
    assert "bomb.png" in str(info.value)
    (tmp_path / "bomb.pgm").write_bytes(f"P5\n{width} {height}\n255\n".encode() + b"\0" * 9)
    with pytest.raises(ast.ImageTooLargeError):
        ast.read_ros_map(write_yaml(tmp_path, "bomb.pgm"))


def test_max_pixels_is_the_limit(tmp_path):
    write_image(tmp_path / "a.png", np.zeros((10, 10), np.uint8))
    path = write_yaml(tmp_path, "a.png")
    assert ast.read_ros_map(path, max_pixels=100).shape == (10, 10)
    with pytest.raises(ast.ImageTooLargeError, match="10 x 10 = 100 pixels, more than "
                                                     "max_pixels=99"):
        ast.read_ros_map(path, max_pixels=99)


# --- read_image_map ---------------------------------------------------------------------

def test_image_map_threshold_edges(tmp_path):
    px = grey_row([0, 127, 128, 255])
    p = write_image(tmp_path / "a.png", px)
    assert ast.read_image_map(p).tolist() == [[True, True, False, False]]
    # brightness exactly at the threshold is not below it: free
    assert ast.read_image_map(p, threshold=128 / 255).tolist() == [[True, True, False, False]]
    assert ast.read_image_map(p, threshold=np.nextafter(128 / 255, 1)).tolist() \
        == [[True, True, True, False]]
    assert ast.read_image_map(p, threshold=0.0).tolist() == [[False] * 4]
    assert ast.read_image_map(p, threshold=1.0).tolist() == [[True, True, True, False]]
    # negate: 1 - brightness < 0.5, so 128 and 255 are obstacles
    assert ast.read_image_map(p, negate=True).tolist() == [[False, False, True, True]]


def test_image_map_colour_alpha_and_formats(tmp_path):
    rgb = np.array([[[255, 0, 0], [0, 255, 255], [100, 100, 100]]], np.uint8)
    p = write_image(tmp_path / "c.bmp", rgb)
    # means 85, 170, 100 -> brightness 1/3, 2/3, 0.39
    assert ast.read_image_map(p).tolist() == [[True, False, True]]
    rgba = np.array([[[0, 0, 0, 0], [0, 0, 0, 255], [0, 0, 0, 128], [0, 0, 0, 127]]],
                    np.uint8)
    # over white: brightness 1, 0, 1 - 128/255 = 0.498, 1 - 127/255 = 0.502
    assert ast.read_image_map(write_image(tmp_path / "a.png", rgba, "RGBA")).tolist() \
        == [[False, True, True, False]]
    blocks = np.kron(np.array([[0, 255], [255, 0]], np.uint8), np.ones((8, 8), np.uint8))
    want = blocks == 0
    for name, save in [("b.gif", {}), ("b.tiff", {}), ("b.webp", {"lossless": True}),
                       ("b.jpg", {"quality": 95}), ("b.pgm", {})]:
        got = ast.read_image_map(write_image(tmp_path / name, blocks, **save))
        assert (got == want).all(), name
    g16 = np.array([[0, 32767, 32768, 65535]], np.uint16)
    Image.fromarray(g16).save(tmp_path / "g16.png")
    assert ast.read_image_map(tmp_path / "g16.png").tolist() == [[True, True, False, False]]


def test_image_map_bad_input(tmp_path):
    p = write_image(tmp_path / "a.png", grey_row([0, 255]))
    for threshold in (-0.1, 1.5, float("nan"), "0.5", True):
        with pytest.raises(ast.AstarStudyError, match="threshold must be"):
            ast.read_image_map(p, threshold=threshold)
    with pytest.raises(ast.AstarStudyError, match="negate must be True or False"):
        ast.read_image_map(p, negate="yes")
    with pytest.raises(ast.MapImageError, match="no such image file"):
        ast.read_image_map(tmp_path / "none.png")
    (tmp_path / "bomb.png").write_bytes(png_claiming(20000, 20000))
    with pytest.raises(ast.ImageTooLargeError):
        ast.read_image_map(tmp_path / "bomb.png")


def test_errors_are_package_errors():
    for cls in (ast.RosMapError, ast.MapImageError, ast.ImageTooLargeError):
        assert issubclass(cls, ast.MapFormatError)
    assert issubclass(ast.OutsideMapError, ast.AstarStudyError)
    assert issubclass(ast.ImageTooLargeError, ast.MapImageError)
