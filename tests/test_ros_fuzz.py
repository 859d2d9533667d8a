"""Mutated ROS map files and image maps: reading either succeeds on a still-valid pair or
raises one of the package's errors, never anything else, and never runs YAML code."""

import io

import numpy as np
from hypothesis import HealthCheck, given, settings
from PIL import Image

import astar_study as ast
from mutations import mutated

# A 40 x 30 crop of Nav2's depot (free, occupied and unknown pixels) as PGM, an RGBA PNG
# of it for scale mode (some pixels transparent), and a YAML naming the PGM.
_DEPOT = np.asarray(Image.open(ast.data_path("ros", "depot.pgm")))[100:130, 0:40]
_buffer = io.BytesIO()
Image.fromarray(_DEPOT).save(_buffer, format="PPM")
PGM = _buffer.getvalue()
_rgba = np.dstack([_DEPOT] * 3 + [np.where(_DEPOT == 205, 0, 255).astype(np.uint8)])
_buffer = io.BytesIO()
Image.fromarray(_rgba, "RGBA").save(_buffer, format="PNG")
PNG = _buffer.getvalue()
SHAPE = _DEPOT.shape
YAML = (b"image: img.pgm\nmode: trinary\nresolution: 0.05\norigin: [-1.5, 2.0, 0.0]\n"
        b"negate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.25\n")
MARKER = "ran_by_yaml"

# Fragments that exercise the YAML reader: structure, aliases, tags (one would run a
# command under an unsafe loader), special floats, bad dates, NUL and tab.
YAML_TOKENS = [b"[", b"]", b"{", b"}", b": ", b"\n- ", b"&a ", b"*a", b"<<: ", b"? ",
               b".nan", b".inf", b"1e400", b"-1", b"'", b'"', b"\t", b"\x00", b"~",
               b"!!binary ", b"!!timestamp 2001-13-45", b"!!python/name:os.system",
               f"!!python/object/apply:os.system ['touch {MARKER}']".encode(),
               b"image: img.png", b"mode: scale", b"mode: raw", b"negate: 1"]
IMAGE_TOKENS = [b"\x00", b"\xff" * 4, b"99999 99999", b"65535", b"IHDR", b"IDAT",
                b"\x7f\xff\xff\xff", b"P6", b"P2", b"#"]


SETTINGS = settings(max_examples=200, deadline=None,
                    suppress_health_check=[HealthCheck.function_scoped_fixture])


def check_map(m, shape=None):
    """A successful read is a sound map: int8 ROS values and a matching grid."""
    assert isinstance(m, ast.RosMap)
    assert m.occupancy.dtype == np.int8 and m.occupancy.ndim == 2
    assert ((m.occupancy >= -1) & (m.occupancy <= 100)).all()
    assert m.grid.shape == m.occupancy.shape and m.grid.dtype == bool
    assert m.resolution > 0 and all(np.isfinite(m.origin))
    if shape is not None:
        assert m.occupancy.shape == shape
    if m.mode == "trinary":
        assert set(np.unique(m.occupancy).tolist()) <= {-1, 0, 100}


@SETTINGS
@given(mutated(YAML, YAML_TOKENS, max_edits=4))
def test_mutated_yaml(tmp_path, monkeypatch, data):
    monkeypatch.chdir(tmp_path)  # a tag that ran a command would touch the marker here
    (tmp_path / "img.pgm").write_bytes(PGM)
    (tmp_path / "img.png").write_bytes(PNG)
    path = tmp_path / "m.yaml"
    path.write_bytes(data)
    try:
        m = ast.read_ros_map(path)
    except ast.AstarStudyError:
        m = None
    assert not (tmp_path / MARKER).exists()
    if m is not None:
        check_map(m, SHAPE if m.image.name in ("img.pgm", "img.png") else None)


@SETTINGS
@given(mutated(PGM, IMAGE_TOKENS, max_edits=4))
def test_mutated_pgm(tmp_path, data):
    (tmp_path / "img.pgm").write_bytes(data)
    path = tmp_path / "m.yaml"
    path.write_bytes(YAML)
    try:
        m = ast.read_ros_map(path)
    except ast.MapFormatError:
        return
    check_map(m)


@SETTINGS
@given(mutated(PNG, IMAGE_TOKENS, max_edits=4))
def test_mutated_png_scale(tmp_path, data):
    (tmp_path / "img.png").write_bytes(data)
    path = tmp_path / "m.yaml"
    path.write_bytes(YAML.replace(b"img.pgm", b"img.png").replace(b"trinary", b"scale"))
    try:
        m = ast.read_ros_map(path)
    except ast.MapFormatError:
        return
    check_map(m)


@SETTINGS
@given(mutated(PNG, IMAGE_TOKENS, max_edits=4))
def test_mutated_image_map(tmp_path, data):
    (tmp_path / "img.png").write_bytes(data)
    try:
        grid = ast.read_image_map(tmp_path / "img.png")
    except ast.MapFormatError:
        return
    assert grid.dtype == bool and grid.ndim == 2
