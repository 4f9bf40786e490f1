"""map_server maps: round trips, ROS 1 versus Nav2 semantics, modes, errors and the linter."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from mrscore.adapters.map_server import lint_map_problems, lint_map_yaml, read_map, write_map
from mrscore.errors import AdapterError
from mrscore.maps.grid import FREE, OCCUPIED, UNKNOWN, OccupancyGrid

GRID = np.array(
    [
        [OCCUPIED, FREE, FREE, UNKNOWN],
        [FREE, OCCUPIED, FREE, FREE],
        [UNKNOWN, UNKNOWN, FREE, OCCUPIED],
    ],
    dtype=np.int8,
)


def write_yaml(path: Path, image: str | None, **keys: object) -> Path:
    """A map YAML with map_saver's values; a key given as None is left out."""
    doc: dict[str, object] = {
        "image": image,
        "resolution": 0.1,
        "origin": [0.0, 0.0, 0.0],
        "negate": 0,
        "occupied_thresh": 0.65,
        "free_thresh": 0.196,
    }
    doc.update(keys)
    lines = [f"{k}: {v}" for k, v in doc.items() if v is not None]
    path.write_text("\n".join(lines) + "\n")
    return path


def write_pgm(path: Path, pixels: np.ndarray, maxval: int = 255) -> Path:
    rows, cols = pixels.shape
    body = pixels.astype(">u2" if maxval > 255 else np.uint8).tobytes()
    path.write_bytes(f"P5\n# test\n{cols} {rows}\n{maxval}\n".encode() + body)
    return path


@pytest.mark.parametrize("image_format", ["pgm", "png"])
@pytest.mark.parametrize("semantics", ["ros1", "nav2"])
def test_round_trip_with_yaw(tmp_path: Path, image_format: str, semantics: str) -> None:
    grid = OccupancyGrid(GRID, 0.05, (1.5, -2.25, 0.7))
    path = write_map(grid, tmp_path / "m.yaml", image_format=image_format)  # type: ignore[arg-type]
    back = read_map(path, semantics=semantics)  # type: ignore[arg-type]
    assert np.array_equal(back.data, GRID)
    assert back.resolution_m == 0.05 and back.origin == (1.5, -2.25, 0.7)
    assert (tmp_path / f"m.{image_format}").is_file()
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(["m.yaml", f"m.{image_format}"])


def test_written_pixels_are_map_saver_greys(tmp_path: Path) -> None:
    write_map(OccupancyGrid(GRID, 0.05), tmp_path / "m.yaml")
    pixels = np.asarray(Image.open(tmp_path / "m.pgm"))
    # Image row 0 is the top of the map: the grid's last row.
    assert pixels[0].tolist() == [205, 205, 254, 0]
    assert pixels[2].tolist() == [0, 254, 254, 205]
    assert lint_map_yaml(tmp_path / "m.yaml") == []


def test_scale_values_in_the_grid_become_unknown_on_write(tmp_path: Path) -> None:
    data = np.array([[0, 30, 70, 100]], dtype=np.int8)
    back = read_map(write_map(OccupancyGrid(data, 1.0), tmp_path / "m.yaml"))
    assert back.data.tolist() == [[FREE, UNKNOWN, OCCUPIED, OCCUPIED]]


def test_negate(tmp_path: Path) -> None:
    write_pgm(tmp_path / "m.pgm", np.array([[0, 255, 128]], dtype=np.uint8))
    plain = read_map(write_yaml(tmp_path / "a.yaml", "m.pgm"))
    negated = read_map(write_yaml(tmp_path / "b.yaml", "m.pgm", negate=1))
    assert plain.data.tolist() == [[OCCUPIED, FREE, UNKNOWN]]
    assert negated.data.tolist() == [[FREE, OCCUPIED, UNKNOWN]]


def test_16_bit_and_ascii_pgm(tmp_path: Path) -> None:
    write_pgm(tmp_path / "w.pgm", np.array([[0, 65535, 32768]], dtype=np.uint16), maxval=65535)
    assert read_map(write_yaml(tmp_path / "w.yaml", "w.pgm")).data.tolist() == [
        [OCCUPIED, FREE, UNKNOWN]
    ]
    (tmp_path / "a.pgm").write_text("P2\n# ascii\n3 1\n15\n0 15 8\n")
    assert read_map(write_yaml(tmp_path / "a.yaml", "a.pgm")).data.tolist() == [
        [OCCUPIED, FREE, UNKNOWN]
    ]


def test_rgb_png_averages_channels(tmp_path: Path) -> None:
    rgb = np.array([[[255, 255, 255], [0, 0, 0], [255, 0, 0]]], dtype=np.uint8)
    Image.fromarray(rgb, mode="RGB").save(tmp_path / "c.png")
    # (255 + 0 + 0) / 3 = 85: p = 0.667 > 0.65, occupied.
    assert read_map(write_yaml(tmp_path / "c.yaml", "c.png")).data.tolist() == [
        [FREE, OCCUPIED, OCCUPIED]
    ]


def test_image_rows_are_flipped(tmp_path: Path) -> None:
    write_pgm(tmp_path / "m.pgm", np.array([[0], [254]], dtype=np.uint8))
    grid = read_map(write_yaml(tmp_path / "m.yaml", "m.pgm"))
    assert grid.data[:, 0].tolist() == [FREE, OCCUPIED]  # row 0 = bottom = origin


def test_ros1_and_nav2_differ_exactly_at_a_threshold(tmp_path: Path) -> None:
    write_pgm(tmp_path / "m.pgm", np.array([[204]], dtype=np.uint8))
    y = write_yaml(tmp_path / "m.yaml", "m.pgm", free_thresh=0.2)
    assert read_map(y, semantics="ros1").data[0, 0] == UNKNOWN
    assert read_map(y, semantics="nav2").data[0, 0] == FREE


def test_scale_mode_formulas_differ(tmp_path: Path) -> None:
    write_pgm(tmp_path / "m.pgm", np.array([[128, 0, 254]], dtype=np.uint8))
    y = write_yaml(tmp_path / "m.yaml", "m.pgm", mode="scale")
    # p = 127/255 = 0.498, ratio = 0.665: ROS 1 1 + 98 * ratio = 66.2 -> 66, Nav2 66.5 -> 67.
    assert read_map(y, semantics="ros1").data.tolist() == [[66, OCCUPIED, FREE]]
    assert read_map(y, semantics="nav2").data.tolist() == [[67, OCCUPIED, FREE]]
    assert read_map(y, mode="trinary").data.tolist() == [[UNKNOWN, OCCUPIED, FREE]]


def test_alpha_channel(tmp_path: Path) -> None:
    # grey, alpha: opaque mid grey, transparent mid grey, transparent white, half-opaque black
    la = np.array([[[128, 255], [128, 0], [254, 0], [0, 128]]], dtype=np.uint8)
    Image.fromarray(la, mode="LA").save(tmp_path / "a.png")
    scale = write_yaml(tmp_path / "s.yaml", "a.png", mode="scale")
    # ROS 1 checks alpha (== 0) only between the thresholds; Nav2 makes any non-opaque unknown.
    assert read_map(scale, semantics="ros1").data.tolist() == [[66, UNKNOWN, FREE, OCCUPIED]]
    assert read_map(scale, semantics="nav2").data.tolist() == [[67, UNKNOWN, UNKNOWN, UNKNOWN]]
    # Trinary averages alpha in: (128 + 0) / 2 = 64 -> occupied; (254 + 0) / 2 = 127 -> unknown.
    trinary = write_yaml(tmp_path / "t.yaml", "a.png")
    for semantics in ("ros1", "nav2"):
        assert read_map(trinary, semantics=semantics).data.tolist() == [  # type: ignore[arg-type]
            [UNKNOWN, OCCUPIED, UNKNOWN, OCCUPIED]
        ]


def test_raw_mode(tmp_path: Path) -> None:
    write_pgm(tmp_path / "m.pgm", np.array([[0, 50, 100, 200]], dtype=np.uint8))
    y = write_yaml(tmp_path / "m.yaml", "m.pgm", mode="raw")
    assert read_map(y, semantics="ros1").data.tolist() == [[0, 50, 100, -56]]  # int8 wrap
    assert read_map(y, semantics="nav2").data.tolist() == [[0, 50, 100, UNKNOWN]]
    neg = write_yaml(tmp_path / "n.yaml", "m.pgm", mode="raw", negate=1)
    assert read_map(neg, semantics="ros1").data.tolist() == [[-1, -51, -101, 55]]
    assert read_map(neg, semantics="nav2").data.tolist() == [[0, 50, 100, UNKNOWN]]


# --------------------------------------------------------------------------- errors


def test_missing_yaml(tmp_path: Path) -> None:
    with pytest.raises(AdapterError, match=r"nope\.yaml: map YAML file does not exist"):
        read_map(tmp_path / "nope.yaml")


def test_invalid_yaml(tmp_path: Path) -> None:
    (tmp_path / "m.yaml").write_text("image: [unclosed\n")
    with pytest.raises(AdapterError, match=r"m\.yaml: not valid YAML"):
        read_map(tmp_path / "m.yaml")
    (tmp_path / "m.yaml").write_text("- a list\n")
    with pytest.raises(AdapterError, match=r"m\.yaml: map YAML must be a mapping"):
        read_map(tmp_path / "m.yaml")


@pytest.mark.parametrize(
    ("keys", "message"),
    [
        ({"image": None}, r"image: must name the map image file"),
        ({"resolution": None}, r"resolution: is missing; add 'resolution:'"),
        ({"resolution": 0}, r"resolution = 0: must be > 0 metres per pixel"),
        ({"resolution": "'fine'"}, r"resolution = 'fine': must be a finite number"),
        ({"origin": "[0, 0]"}, r"origin = \[0, 0\]: must be a list \[x, y, yaw\] of 3 numbers"),
        ({"negate": 2}, r"negate = 2: must be 0 or 1"),
        ({"occupied_thresh": 1.5}, r"occupied_thresh = 1\.5: must lie in \[0, 1\]"),
        ({"mode": "binary"}, r"mode = 'binary': must be one of trinary, scale, raw"),
        ({"image": "gone.pgm"}, r"image = 'gone\.pgm': names a missing file next to m\.yaml"),
    ],
)
def test_bad_keys_name_file_and_key(tmp_path: Path, keys: dict[str, object], message: str) -> None:
    write_pgm(tmp_path / "m.pgm", np.zeros((1, 1), dtype=np.uint8))
    rest = dict(keys)
    image = rest.pop("image", "m.pgm")
    y = write_yaml(tmp_path / "m.yaml", image if isinstance(image, str) else None, **rest)
    with pytest.raises(AdapterError, match=r"m\.yaml: " + message):
        read_map(y)


def test_corrupt_images(tmp_path: Path) -> None:
    (tmp_path / "bad.png").write_bytes(b"\x89PNG not really")
    with pytest.raises(AdapterError, match=r"bad\.png: not a readable image"):
        read_map(write_yaml(tmp_path / "a.yaml", "bad.png"))
    (tmp_path / "short.pgm").write_bytes(b"P5\n4 4\n255\n\x00\x00")
    with pytest.raises(
        AdapterError, match=r"short\.pgm: PGM body has 2 bytes, the header promises 16"
    ):
        read_map(write_yaml(tmp_path / "b.yaml", "short.pgm"))


def test_write_map_refuses_other_formats(tmp_path: Path) -> None:
    with pytest.raises(AdapterError, match=r"image_format = 'bmp': must be 'pgm' or 'png'"):
        write_map(OccupancyGrid(GRID, 0.1), tmp_path / "m.yaml", image_format="bmp")  # type: ignore[arg-type]
    assert list(tmp_path.iterdir()) == []


def test_bad_override_mode(tmp_path: Path) -> None:
    write_pgm(tmp_path / "m.pgm", np.zeros((1, 1), dtype=np.uint8))
    with pytest.raises(AdapterError, match=r"mode = 'fancy': must be one of"):
        read_map(write_yaml(tmp_path / "m.yaml", "m.pgm"), mode="fancy")


# --------------------------------------------------------------------------- lint


def _unknown_image(path: Path) -> Path:
    """A map_saver style image: a free room, walls, and a large unknown (205) surround."""
    pixels = np.full((20, 20), 205, dtype=np.uint8)
    pixels[5:15, 5:15] = 254
    pixels[5, 5:15] = 0
    return write_pgm(path, pixels)


def test_lint_missing_image(tmp_path: Path) -> None:
    y = write_yaml(tmp_path / "m.yaml", "x.pgm")
    assert lint_map_yaml(y) == [
        f"error: {y}: image = 'x.pgm': names a missing file next to m.yaml; fix the image "
        "path (it is relative to the YAML's folder)"
    ]


def test_lint_unknown_key_and_missing_expected_keys(tmp_path: Path) -> None:
    _unknown_image(tmp_path / "m.pgm")
    y = tmp_path / "m.yaml"
    y.write_text("image: m.pgm\nresolution: 0.05\norigin: [0, 0, 0]\nfree_treshold: 0.2\n")
    lines = lint_map_yaml(y)
    assert any(
        "warning:" in s and "free_treshold = 0.2: is not a map_server key" in s for s in lines
    )
    assert any("negate: is missing; ROS 1 and Nav2 map_server refuse the file" in s for s in lines)
    assert all(p.severity == "warning" for p in lint_map_problems(y))


def test_lint_thresholds(tmp_path: Path) -> None:
    _unknown_image(tmp_path / "m.pgm")
    inverted = lint_map_yaml(
        write_yaml(tmp_path / "a.yaml", "m.pgm", free_thresh=0.7, occupied_thresh=0.3)
    )
    assert any(
        "free_thresh = 0.7: is not below occupied_thresh = 0.3 (inverted" in s for s in inverted
    )
    outside = lint_map_yaml(write_yaml(tmp_path / "b.yaml", "m.pgm", occupied_thresh=65))
    assert any("occupied_thresh = 65: lies outside [0, 1]" in s for s in outside)


@pytest.mark.parametrize(
    ("keys", "became", "field"),
    [
        ({"free_thresh": 0.25}, "FREE", "free_thresh = 0.25"),
        ({"negate": 1}, "OCCUPIED", "negate = 1"),
    ],
)
def test_lint_grey_205_trap(
    tmp_path: Path, keys: dict[str, object], became: str, field: str
) -> None:
    _unknown_image(tmp_path / "m.pgm")
    y = write_yaml(tmp_path / "m.yaml", "m.pgm", **keys)
    lines = lint_map_yaml(y)
    assert len(lines) == 1
    assert lines[0].startswith(f"error: {y}: {field}: the image's most common grey level 205")
    assert f"loads as {became}, so unknown cells silently become known" in lines[0]
    # The same image with map_saver's thresholds is clean.
    assert lint_map_yaml(write_yaml(tmp_path / "ok.yaml", "m.pgm")) == []


def test_lint_implausible_resolution(tmp_path: Path) -> None:
    _unknown_image(tmp_path / "m.pgm")
    lines = lint_map_yaml(write_yaml(tmp_path / "m.yaml", "m.pgm", resolution=50))
    assert lines == [
        f"warning: {tmp_path / 'm.yaml'}: resolution = 50: is implausible for a map (expected "
        "0.001..5.0 metres per pixel); give the resolution in metres per pixel (e.g. 0.05), not "
        "cm or mm"
    ]


def test_lint_unreadable_yaml(tmp_path: Path) -> None:
    (tmp_path / "m.yaml").write_text("image: [x\n")
    (line,) = lint_map_yaml(tmp_path / "m.yaml")
    assert line.startswith("error: ") and "not valid YAML" in line


def test_numbers_as_map_server_reads_them(tmp_path: Path) -> None:
    # ROS tools (yaml-cpp) write and read exponents without a dot; YAML 1.1 would make them
    # strings. Expected values: Python's own reading of the same decimal text.
    write_pgm(tmp_path / "m.pgm", np.full((2, 3), 254, dtype=np.uint8))
    (tmp_path / "m.yaml").write_text(
        "image: m.pgm\n"
        "resolution: 2e-1\n"
        "origin: [-1e+1, 2.5E0, .5]\n"
        "negate: 0\n"
        "occupied_thresh: 6.5e-1\n"
        "free_thresh: '1.96e-1'\n"
    )
    grid = read_map(tmp_path / "m.yaml")
    assert grid.resolution_m == float("2e-1")
    assert grid.origin == (float("-1e+1"), float("2.5E0"), float(".5"))
    assert lint_map_problems(tmp_path / "m.yaml") == []
    for text, expected in (("1e-1", 0.1), (".05", 0.05), ("5E-2", 0.05), ("'0.05'", 0.05)):
        y = write_yaml(tmp_path / "n.yaml", "m.pgm", resolution=text)
        assert read_map(y).resolution_m == expected


@pytest.mark.parametrize(
    ("keys", "message"),
    [
        ({"resolution": "1e"}, r"resolution = '1e': must be a finite number"),
        ({"resolution": "0x10"}, r"resolution = '0x10': must be a finite number"),
        ({"resolution": ".inf"}, r"resolution = '.inf': must be a finite number"),
        ({"resolution": "1_0"}, r"resolution = '1_0': must be a finite number"),
        ({"origin": "[.nan, 0, 0]"}, r"origin = \['\.nan', 0, 0\]: must be a list"),
        ({"origin": "[0x10, 010, 0]"}, r"origin = \['0x10', 10, 0\]: must be a list"),
        ({"origin": "[1e300, 0, 0]"}, r"origin = \[1e\+300, 0, 0\]: lies more than 1e\+08 m"),
    ],
)
def test_numbers_map_server_refuses(tmp_path: Path, keys: dict[str, object], message: str) -> None:
    write_pgm(tmp_path / "m.pgm", np.zeros((1, 1), dtype=np.uint8))
    y = write_yaml(tmp_path / "m.yaml", "m.pgm", **keys)
    with pytest.raises(AdapterError, match=r"m\.yaml: " + message):
        read_map(y)
