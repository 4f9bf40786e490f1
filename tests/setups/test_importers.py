"""Importers: MovingAI .map grids and map_server maps to setups."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from mrscore.adapters.ground_truth import load_ground_truth
from mrscore.adapters.map_server import read_map, write_map
from mrscore.errors import AdapterError
from mrscore.maps.grid import FREE, OCCUPIED, OccupancyGrid
from mrscore.maps.ground_truth import start_cells
from mrscore.maps.regions import reachable_free
from mrscore.setups.importers import (
    import_houseexpo,
    import_map_server,
    import_movingai,
    read_houseexpo,
    read_movingai,
)
from mrscore.spec.loader import load_setup

TINY = """type octile
height 6
width 9
map
@@@@@@@@@
@...T...@
@.G.T.S.@
@...T...@
@...W...@
@@@@@@@@@
"""


def write(tmp_path: Path, text: str, name: str = "tiny.map") -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


def test_read_movingai_characters_and_orientation(tmp_path: Path) -> None:
    grid = read_movingai(write(tmp_path, TINY), cell_m=0.5)
    assert grid.data.shape == (6, 9) and grid.resolution_m == 0.5
    # File row 1 (just below the top border) is grid row 4; T at column 4 blocks.
    assert grid.data[4].tolist() == [
        OCCUPIED,
        FREE,
        FREE,
        FREE,
        OCCUPIED,
        FREE,
        FREE,
        FREE,
        OCCUPIED,
    ]
    assert grid.data[3, 2] == FREE and grid.data[3, 6] == FREE  # G and S are passable
    assert grid.data[1, 4] == OCCUPIED  # W blocks a ground robot


def test_import_movingai_writes_map_and_setup(tmp_path: Path) -> None:
    out = tmp_path / "out"
    setup_path = import_movingai(write(tmp_path, TINY), "mine/tiny-v1", out, robots=2)
    assert setup_path == out / "tiny-v1.yaml"
    setup = load_setup(setup_path)
    assert setup.id == "mine/tiny-v1" and setup.fleet.size == 2
    gt = load_ground_truth(setup)
    grid = gt.grid(1.0)
    assert np.array_equal(grid.data, read_movingai(tmp_path / "tiny.map").data)
    assert np.array_equal(read_map(out / "tiny-v1_map.yaml").data, grid.data)
    cells = start_cells(setup, grid)
    reach = reachable_free(grid.data, cells[:1])
    assert all(reach[c] for c in cells)  # all starts in one free region


def test_starts_go_to_the_largest_free_region(tmp_path: Path) -> None:
    text = "type octile\nheight 5\nwidth 10\nmap\n" + "\n".join(
        ["@@@@@@@@@@", "@.@......@", "@@@......@", "@@@......@", "@@@@@@@@@@"]
    )
    setup = load_setup(import_movingai(write(tmp_path, text), "mine/two-v1", tmp_path, robots=1))
    pose = setup.start_poses()[0]
    assert pose.x_m > 3.0  # not the one-cell pocket at x = 1.5


def test_no_room_for_the_fleet(tmp_path: Path) -> None:
    text = "type octile\nheight 3\nwidth 3\nmap\n@@@\n@.@\n@@@\n"
    with pytest.raises(AdapterError, match=r"room for only 1 of 3 robots"):
        import_movingai(write(tmp_path, text), "mine/cell-v1", tmp_path, robots=3)


@pytest.mark.parametrize(
    ("text", "message"),
    [
        (
            "type octile\nheight 2\nwidth 2\n@@\n@@\n",
            r"tiny\.map:4: header line '@@' is not one of",
        ),
        ("type octile\nheight 2\nmap\n@@\n@@\n", r"tiny\.map:3: width: is missing from the header"),
        ("type grid\nheight 1\nwidth 1\nmap\n.\n", r"type = 'grid': is not 'octile'"),
        ("type octile\nheight x\nwidth 1\nmap\n.\n", r"height = 'x': must be a positive whole"),
        (
            "type octile\nheight 3\nwidth 2\nmap\n..\n..\n",
            r"tiny\.map:6: height = 3: promises 3 rows",
        ),
        ("type octile\nheight 2\nwidth 3\nmap\n...\n..\n", r"tiny\.map:6: width = 3: row has 2"),
        (
            "type octile\nheight 1\nwidth 3\nmap\n.X.\n",
            r"tiny\.map:5: column 2 = 'X': is not a Moving",
        ),
        ("type octile\nheight 1\nwidth 1\n", r"tiny\.map:3: the line 'map' that starts the grid"),
    ],
)
def test_movingai_errors_name_file_and_line(tmp_path: Path, text: str, message: str) -> None:
    with pytest.raises(AdapterError, match=message):
        read_movingai(write(tmp_path, text))


def test_bad_setup_id_and_missing_file(tmp_path: Path) -> None:
    with pytest.raises(AdapterError, match=r"setup_id = 'Tiny': is not a setup id"):
        import_movingai(write(tmp_path, TINY), "Tiny", tmp_path)
    with pytest.raises(AdapterError, match=r"none\.map: MovingAI map file does not exist"):
        read_movingai(tmp_path / "none.map")


def test_import_map_server_copies_and_keeps_the_frame(tmp_path: Path) -> None:
    data = np.full((30, 40), FREE, dtype=np.int8)
    data[0, :] = data[-1, :] = data[:, 0] = data[:, -1] = OCCUPIED
    src = tmp_path / "src"
    src.mkdir()
    write_map(OccupancyGrid(data, 0.1, (-2.0, -1.5, 0.0)), src / "lab.yaml", image_format="png")
    setup_path = import_map_server(src / "lab.yaml", "mine/lab-v2", tmp_path / "out", robots=3)
    out = tmp_path / "out"
    assert sorted(p.name for p in out.iterdir()) == [
        "lab-v2.yaml",
        "lab-v2_map.png",
        "lab-v2_map.yaml",
    ]
    setup = load_setup(setup_path)
    e = setup.environment.extent
    assert (e.x_min_m, e.y_min_m, e.x_max_m, e.y_max_m) == (-2.0, -1.5, 2.0, 1.5)
    grid = load_ground_truth(setup).grid(0.1)
    assert np.array_equal(grid.data, data)
    assert all(grid.data[c] == FREE for c in start_cells(setup, grid))


def test_import_map_server_bad_map(tmp_path: Path) -> None:
    (tmp_path / "m.yaml").write_text("image: gone.png\nresolution: 0.1\norigin: [0, 0, 0]\n")
    with pytest.raises(AdapterError, match=r"image = 'gone\.png': names a missing file"):
        import_map_server(tmp_path / "m.yaml", "mine/m-v1", tmp_path / "out")


def write_house(tmp_path: Path, verts: object) -> Path:
    path = tmp_path / "house.json"
    path.write_text(json.dumps({"id": "house", "room_num": 2, "verts": verts}))
    return path


def test_import_houseexpo_outline_becomes_walls(tmp_path: Path) -> None:
    # An L-shaped house of 48 m², listed clockwise (the importer orients it).
    verts = [[0, 0], [0, 3], [4, 3], [4, 6], [10, 6], [10, 0]]
    setup = load_setup(
        import_houseexpo(write_house(tmp_path, verts), "mine/house-v1", tmp_path, robots=2)
    )
    assert (tmp_path / "house-v1.geometry.yaml").is_file()
    e = setup.environment.extent
    assert (e.x_min_m, e.y_min_m, e.x_max_m, e.y_max_m) == (-0.15, -0.15, 10.15, 6.15)
    gt = load_ground_truth(setup)
    grid = gt.grid(0.1)
    cells = start_cells(setup, grid)
    region = reachable_free(grid.data, cells)
    # The house's floor, less the boundary cells the thin walls take.
    assert 44.0 <= region.sum() * 0.01 <= 48.0
    x, y = grid.cell_centers_world()
    assert not region[(x < 4.0) & (y > 3.1)].any()  # the notch of the L is outside


@pytest.mark.parametrize(
    ("verts", "message"),
    [
        ([[0, 0], [1, 1]], r"verts = \[\[0, 0\], \[1, 1\]\]: must list the house outline"),
        ([[0, 0], [2, 2], [2, 0], [0, 2]], r"verts: the outline crosses itself or has no area"),
    ],
)
def test_houseexpo_errors(tmp_path: Path, verts: object, message: str) -> None:
    with pytest.raises(AdapterError, match=message):
        read_houseexpo(write_house(tmp_path, verts))
    (tmp_path / "bad.json").write_text("{not json")
    with pytest.raises(AdapterError, match=r"bad\.json: is not valid JSON"):
        read_houseexpo(tmp_path / "bad.json")
