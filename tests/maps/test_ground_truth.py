"""Loading ground truth (geometry files and map_server rasters), doors, start cells."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt
import pytest
import yaml

from mrscore.adapters.ground_truth import load_geometry, load_ground_truth
from mrscore.adapters.map_server import write_map
from mrscore.errors import GroundTruthError
from mrscore.maps.grid import FREE, OCCUPIED, UNKNOWN, OccupancyGrid
from mrscore.maps.ground_truth import resample_classes, start_cells
from mrscore.maps.rasterize import grid_shape
from mrscore.spec.setup import Extent, Setup

EXTENT = {"x_min_m": 0.0, "y_min_m": 0.0, "x_max_m": 10.0, "y_max_m": 4.0}


def geometry_doc(**extra: Any) -> dict[str, Any]:
    """Two rooms split by a wall at x = 5 with a door from y = 1 to 3."""
    doc: dict[str, Any] = {
        "kind": "geometry",
        "spec_version": 1,
        "extent": EXTENT,
        "obstacles": [
            {"id": "wall_low", "polygon": [[4.9, 0.0], [5.1, 0.0], [5.1, 1.0], [4.9, 1.0]]},
            {"id": "wall_high", "polygon": [[4.9, 3.0], [5.1, 3.0], [5.1, 4.0], [4.9, 4.0]]},
            {
                "id": "door_a",
                "role": "door",
                "polygon": [[4.9, 1.0], [5.1, 1.0], [5.1, 3.0], [4.9, 3.0]],
            },
        ],
    }
    doc.update(extra)
    return doc


def setup_doc(ground_truth: dict[str, Any], **env: Any) -> dict[str, Any]:
    return {
        "kind": "setup",
        "spec_version": 1,
        "id": "test/rooms-v1",
        "robot_types": [
            {
                "name": "bot",
                "locomotion": {
                    "max_linear_speed_m_s": 1.0,
                    "max_angular_speed_rad_s": 1.0,
                    "footprint_radius_m": 0.2,
                },
                "laser": {"beams": 10, "field_of_view_deg": 180, "max_range_m": 5, "rate_hz": 5},
            }
        ],
        "fleet": {
            "groups": [{"robot_type": "bot", "count": 2}],
            "start": {"kind": "line", "first": {"x_m": 1.0, "y_m": 1.0}, "step_y_m": 1.0},
        },
        "environment": {"extent": EXTENT, "ground_truth": ground_truth, **env},
    }


def make_setup(tmp_path: Path, geometry: dict[str, Any] | None = None, **env: Any) -> Setup:
    (tmp_path / "rooms.geometry.yaml").write_text(yaml.safe_dump(geometry or geometry_doc()))
    doc = setup_doc({"kind": "geometry", "file": "rooms.geometry.yaml"}, **env)
    return Setup.model_validate(doc).with_base_dir(tmp_path)


def test_geometry_grid_with_doors_closed_and_open(tmp_path: Path) -> None:
    gt = load_ground_truth(make_setup(tmp_path))
    assert not gt.is_raster and set(gt.doors) == {"door_a"}
    assert gt.obstacles is not None and gt.obstacles.area == pytest.approx(0.8)
    closed = gt.grid(0.1)
    opened = gt.grid(0.1, frozenset({"door_a"}))
    assert closed.data.shape == (40, 100) and closed.origin == (0.0, 0.0, 0.0)
    r, c = closed.world_to_cell(5.0, 2.0)
    assert closed.data[r, c] == OCCUPIED and opened.data[r, c] == FREE
    assert gt.grid(0.1) is closed  # cached
    assert not closed.data.flags.writeable


def test_initially_open_door(tmp_path: Path) -> None:
    doc = geometry_doc()
    doc["obstacles"][2]["initially_open"] = True
    gt = load_ground_truth(make_setup(tmp_path, doc))
    assert gt.initially_open == frozenset({"door_a"})


def test_json_geometry_file(tmp_path: Path) -> None:
    (tmp_path / "rooms.geometry.json").write_text(json.dumps(geometry_doc()))
    doc = setup_doc({"kind": "geometry", "file": "rooms.geometry.json"})
    gt = load_ground_truth(Setup.model_validate(doc).with_base_dir(tmp_path))
    assert len(gt.static) == 2


def test_unknown_open_door_is_refused(tmp_path: Path) -> None:
    gt = load_ground_truth(make_setup(tmp_path))
    with pytest.raises(GroundTruthError, match=r"doors = 'door_x': is not a door .*door_a"):
        gt.grid(0.1, frozenset({"door_x"}))


def test_door_event_must_name_a_door(tmp_path: Path) -> None:
    events = [{"kind": "door", "t_s": 5.0, "door": "wall_low", "action": "open"}]
    with pytest.raises(
        GroundTruthError,
        match=r"environment\.events\.0\.door = 'wall_low': is not a door obstacle of rooms",
    ):
        load_ground_truth(make_setup(tmp_path, events=events))


def test_missing_file(tmp_path: Path) -> None:
    doc = setup_doc({"kind": "geometry", "file": "nowhere.geometry.yaml"})
    setup = Setup.model_validate(doc).with_base_dir(tmp_path)
    with pytest.raises(
        GroundTruthError,
        match=r"test/rooms-v1: environment\.ground_truth\.file = 'nowhere\.geometry\.yaml': "
        r"names a missing file",
    ):
        load_ground_truth(setup)


def test_self_intersecting_obstacle_names_its_id(tmp_path: Path) -> None:
    doc = geometry_doc()
    doc["obstacles"][0]["polygon"] = [[1, 1], [2, 2], [2, 1], [1, 2]]
    with pytest.raises(GroundTruthError, match=r"obstacle 'wall_low': polygon is not a simple"):
        load_ground_truth(make_setup(tmp_path, doc))


def test_degenerate_obstacle(tmp_path: Path) -> None:
    doc = geometry_doc()
    doc["obstacles"][0]["polygon"] = [[1, 1], [2, 2], [3, 3]]
    with pytest.raises(GroundTruthError, match=r"obstacle 'wall_low': polygon has zero area"):
        load_ground_truth(make_setup(tmp_path, doc))


def test_obstacle_outside_the_extent(tmp_path: Path) -> None:
    doc = geometry_doc()
    doc["obstacles"][1]["polygon"] = [[4.9, 3.0], [5.1, 3.0], [5.1, 4.5], [4.9, 4.5]]
    with pytest.raises(
        GroundTruthError, match=r"obstacles\.1 \('wall_high'\): vertex \(5\.1, 4\.5\) lies outside"
    ):
        load_ground_truth(make_setup(tmp_path, doc))


def test_duplicate_ids(tmp_path: Path) -> None:
    doc = geometry_doc()
    doc["obstacles"][1]["id"] = "wall_low"
    with pytest.raises(GroundTruthError, match=r"obstacles\.1\.id = 'wall_low' is used twice"):
        load_ground_truth(make_setup(tmp_path, doc))


def test_initially_open_on_a_wall(tmp_path: Path) -> None:
    doc = geometry_doc()
    doc["obstacles"][0]["initially_open"] = True
    with pytest.raises(GroundTruthError, match=r"initially_open is only meaningful for role"):
        load_ground_truth(make_setup(tmp_path, doc))


def test_extent_mismatch(tmp_path: Path) -> None:
    doc = geometry_doc(extent={**EXTENT, "x_max_m": 12.0})
    with pytest.raises(GroundTruthError, match=r"extent = .*differs from the setup's"):
        load_ground_truth(make_setup(tmp_path, doc))


def test_not_a_geometry_file(tmp_path: Path) -> None:
    with pytest.raises(GroundTruthError, match=r"kind = 'setup': is not 'geometry'"):
        load_ground_truth(make_setup(tmp_path, geometry_doc(kind="setup")))
    (tmp_path / "bad.geometry.yaml").write_text("kind: [geometry\n")
    with pytest.raises(GroundTruthError, match=r"bad\.geometry\.yaml: cannot be parsed"):
        load_geometry(tmp_path / "bad.geometry.yaml")


def test_raster_ground_truth_resampled(tmp_path: Path) -> None:
    # 0.05 m map: a one-pixel wall at x = 5.0 m, unknown strip at the top.
    data = np.zeros((80, 200), dtype=np.int8)
    data[:, 100] = OCCUPIED
    data[76:, :] = UNKNOWN
    write_map(OccupancyGrid(data, 0.05, (0.0, 0.0, 0.0)), tmp_path / "map.yaml")
    doc = setup_doc({"kind": "occupancy_map", "yaml": "map.yaml"})
    gt = load_ground_truth(Setup.model_validate(doc).with_base_dir(tmp_path))
    assert gt.is_raster and gt.obstacles is None
    same = gt.grid(0.05)
    assert np.array_equal(same.data, data)  # k = 1: nearest neighbour
    coarse = gt.grid(0.2)
    assert coarse.data.shape == (20, 50)
    assert (coarse.data[:19, 25] == OCCUPIED).all()  # the thin wall survives
    assert (coarse.data[:19, :25] == FREE).all() and (coarse.data[19] == UNKNOWN).all()


def test_raster_ground_truth_with_yaw(tmp_path: Path) -> None:
    # A 4 x 2 m map turned a quarter turn: its x axis points along world +y. The map's
    # origin corner sits at world (4, 0); its first column is the world's bottom row band.
    data = np.zeros((20, 40), dtype=np.int8)  # 0.1 m cells: 40 along the map's x
    data[:, :10] = OCCUPIED  # the first metre along the map's x
    write_map(OccupancyGrid(data, 0.1, (4.0, 0.0, np.pi / 2)), tmp_path / "map.yaml")
    doc = setup_doc({"kind": "occupancy_map", "yaml": "map.yaml"})
    grid = load_ground_truth(Setup.model_validate(doc).with_base_dir(tmp_path)).grid(0.1)

    def at(x: float, y: float) -> int:
        r, c = grid.world_to_cell(x, y)
        return int(grid.data[int(r), int(c)])

    assert at(3.0, 0.5) == OCCUPIED  # map x in [0, 1) -> world y in [0, 1)
    assert at(3.0, 2.5) == FREE
    assert at(1.0, 0.5) == UNKNOWN  # beyond the map's 2 m width (world x < 2)


def test_raster_ground_truth_missing_image(tmp_path: Path) -> None:
    (tmp_path / "map.yaml").write_text("image: gone.pgm\nresolution: 0.1\norigin: [0, 0, 0]\n")
    doc = setup_doc({"kind": "occupancy_map", "yaml": "map.yaml"})
    with pytest.raises(GroundTruthError, match=r"image = 'gone\.pgm': names a missing file"):
        load_ground_truth(Setup.model_validate(doc).with_base_dir(tmp_path))


def test_start_cells(tmp_path: Path) -> None:
    setup = make_setup(tmp_path)
    grid = load_ground_truth(setup).grid(0.5)
    assert start_cells(setup, grid) == [(2, 2), (4, 2)]


def test_start_outside_the_map(tmp_path: Path) -> None:
    setup = make_setup(tmp_path)
    doc = setup.model_dump()
    doc["fleet"]["start"] = {
        "kind": "explicit",
        "poses": [{"x_m": 1, "y_m": 1}, {"x_m": 11, "y_m": 1}],
    }
    moved = Setup.model_validate(doc)
    grid = load_ground_truth(setup).grid(0.5)
    with pytest.raises(
        GroundTruthError, match=r"fleet\.start \(robot 1\) = \(11\.0, 1\.0\): lies outside"
    ):
        start_cells(moved, grid)


def test_more_robots_than_start_poses(tmp_path: Path) -> None:
    setup = make_setup(tmp_path)
    doc = setup.model_dump()
    doc["fleet"]["start"] = {"kind": "explicit", "poses": [{"x_m": 1, "y_m": 1}]}
    with pytest.raises(GroundTruthError, match=r"fleet\.start: 2 robots but only 1 start poses"):
        start_cells(Setup.model_validate(doc), load_ground_truth(setup).grid(0.5))


def per_point_resample(
    source: OccupancyGrid, extent: Extent, resolution_m: float
) -> npt.NDArray[np.int8]:
    """The rule of ``resample_classes`` written point by point with ``world_to_cell``: the
    reference the per-axis implementation must reproduce."""
    rows, cols = grid_shape(extent, resolution_m)
    classes = source.trinary()
    k = max(1, math.ceil(resolution_m / source.resolution_m - 1e-9))
    offsets = (np.arange(k) + 0.5) / k * resolution_m
    cx = extent.x_min_m + np.arange(cols) * resolution_m
    cy = extent.y_min_m + np.arange(rows) * resolution_m
    counts = {cls: np.zeros((rows, cols), dtype=np.int32) for cls in (OCCUPIED, FREE, UNKNOWN)}
    for oy in offsets:
        for ox in offsets:
            xx, yy = np.meshgrid(cx + ox, cy + oy)
            r, c = source.world_to_cell(xx, yy)
            inside = (r >= 0) & (r < source.rows) & (c >= 0) & (c < source.cols)
            sample = np.full((rows, cols), UNKNOWN, dtype=np.int8)
            sample[inside] = classes[r[inside], c[inside]]
            for cls, n in counts.items():
                n += sample == cls
    data = np.full((rows, cols), UNKNOWN, dtype=np.int8)
    data[counts[FREE] >= counts[UNKNOWN]] = FREE
    data[counts[OCCUPIED] >= 1] = OCCUPIED  # any occupied sub-sample keeps a thin wall
    return data


@pytest.mark.parametrize(
    ("origin", "resolution_m"),
    [
        ((0.5, -1.0, 0.0), 0.05),  # the same lattice shifted by whole cells
        ((0.013, -0.41, 0.0), 0.05),  # same yaw, offset by a fraction of a cell
        ((0.013, -0.41, 0.0), 0.2),  # coarser: 4 x 4 sub-samples
        ((3.1, -0.7, 0.5), 0.05),  # rotated
        ((3.1, -0.7, 0.5), 0.13),  # rotated, resolution not a multiple of the source's
        ((5.0, 5.0, -2.0), 0.3),  # rotated past a quarter turn
    ],
)
def test_resample_classes_matches_the_per_point_rule(
    origin: tuple[float, float, float], resolution_m: float
) -> None:
    rng = np.random.default_rng(3)
    # Blobs of every class (and occupancy values between the thresholds) so that each cell
    # of the target mixes classes.
    coarse = rng.choice(np.array([-1, 0, 10, 40, 70, 100], dtype=np.int8), size=(30, 40))
    data = np.repeat(np.repeat(coarse, 3, axis=0), 3, axis=1)
    data[rng.random(data.shape) < 0.003] = 100  # scattered thin walls
    source = OccupancyGrid(data, 0.05, origin)
    extent = Extent(x_min_m=-1.0, y_min_m=-2.0, x_max_m=7.0, y_max_m=6.0)
    got = resample_classes(source, extent, resolution_m)
    expected = per_point_resample(source, extent, resolution_m)
    assert got.data.shape == expected.shape
    assert got.origin == (-1.0, -2.0, 0.0) and got.resolution_m == resolution_m
    assert np.array_equal(got.data, expected)
    # Not a trivial agreement: every class is present.
    assert {int(v) for v in np.unique(got.data)} == {UNKNOWN, FREE, OCCUPIED}
