"""Importers that turn public environment formats into mrscore setups.

- MovingAI grid maps (``.map``, the format of the Moving AI Lab's pathfinding benchmarks):
  a header ``type octile``, ``height H``, ``width W``, ``map``, then H rows of W characters.
  ``.`` and ``G`` are passable ground and ``S`` (swamp) is passable from ground; ``@`` and
  ``O`` are out of bounds, ``T`` trees, ``W`` water (not passable from ground). For a ground
  robot the first three are FREE and the rest OCCUPIED. The first map row is the top (north).
- map_server maps (YAML + PGM/PNG), copied next to the new setup.

Each importer writes the ground truth as a map_server map (read back with
:func:`mrscore.adapters.map_server.read_map`) and a setup YAML with the paper's robot and
protocol, and start poses on the free cells of the largest free region that have the most
clearance. It returns the path of the setup file.

One module over 500 lines on purpose: the importers share one way of making a setup from a
ground truth (robot, protocol, start poses, the written file), kept beside them so that
imported setups cannot differ by the format they came from.
"""

from __future__ import annotations

import itertools
import json
import math
import re
import shutil
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt
import shapely
import yaml
from pydantic import ValidationError
from scipy import ndimage
from shapely.geometry import Polygon
from shapely.geometry.polygon import orient

from mrscore._atomic import atomic_write_text
from mrscore.adapters.map_server import MapYaml, read_map, write_map
from mrscore.errors import AdapterError, problem
from mrscore.maps.grid import FREE, OCCUPIED, OccupancyGrid
from mrscore.spec.setup import SETUP_ID_PATTERN, Setup

#: MovingAI terrain characters a ground robot can drive on.
MOVINGAI_FREE = frozenset(".GS")
#: MovingAI terrain characters that block a ground robot.
MOVINGAI_BLOCKED = frozenset("@OTW")

#: Robot of imported setups: the paper's Pioneer 3-DX with its SICK LMS500.
DEFAULT_ROBOT: dict[str, Any] = {
    "name": "pioneer3dx",
    "model_name": "Pioneer 3-DX",
    "locomotion": {
        "model": "differential_drive",
        "max_linear_speed_m_s": 1.2,
        "max_angular_speed_rad_s": 5.24,
        "footprint_radius_m": 0.26,
    },
    "computing": {"cpus": 2, "ram_gb": 2.0},
    "laser": {
        "model_name": "SICK LMS500",
        "beams": 180,
        "field_of_view_deg": 180.0,
        "max_range_m": 30.0,
        "rate_hz": 10.0,
        "range_noise_std_m": 0.01,
    },
    "odometry_noise": {"position_std_m": 0.022, "rotation_std_rad": 0.02},
}

#: Distance kept between start poses and from start poses to obstacles, beyond the footprint.
START_MARGIN_M = 0.3

_ID = re.compile(SETUP_ID_PATTERN)
_EIGHT = np.ones((3, 3), dtype=bool)


def _check_id(setup_id: str) -> str:
    if not _ID.match(setup_id):
        raise AdapterError(
            problem(
                None,
                "setup_id",
                setup_id,
                "is not a setup id",
                "use namespace/name-vN in lowercase, e.g. 'mine/warehouse-v1'",
            )
        )
    return setup_id


def _stem(setup_id: str) -> str:
    return setup_id.split("/", 1)[1]


# --------------------------------------------------------------------------- MovingAI


def read_movingai(path: Path, *, cell_m: float = 1.0) -> OccupancyGrid:
    """Read a MovingAI ``.map`` file into a FREE/OCCUPIED grid with origin (0, 0, 0).

    Raises:
        AdapterError: a malformed header or row, one line naming ``file:line``.
    """
    path = Path(path)
    if not (cell_m > 0 and math.isfinite(cell_m)):
        raise AdapterError(problem(path, "cell_m", cell_m, "must be a positive number of metres"))
    try:
        lines = path.read_text(encoding="ascii").splitlines()
    except FileNotFoundError:
        raise AdapterError(problem(path, None, None, "MovingAI map file does not exist")) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise AdapterError(
            problem(path, None, None, f"cannot be read as ASCII text ({exc})")
        ) from None
    header: dict[str, str] = {}
    expected = ("type", "height", "width")
    n = 0
    for n, raw in enumerate(lines, start=1):
        line = raw.strip()
        if not line:
            continue
        if line == "map":
            break
        parts = line.split()
        if len(parts) != 2 or parts[0] not in expected:
            raise AdapterError(
                problem(
                    f"{path}:{n}",
                    None,
                    None,
                    f"header line {line!r} is not one of 'type octile', 'height H', "
                    "'width W', 'map'",
                    "a MovingAI map starts with those four lines",
                )
            )
        header[parts[0]] = parts[1]
    else:
        raise AdapterError(
            problem(f"{path}:{n}", None, None, "the line 'map' that starts the grid is missing")
        )
    for key in expected:
        if key not in header:
            raise AdapterError(
                problem(f"{path}:{n}", key, None, "is missing from the header", f"add '{key} ...'")
            )
    if header["type"] != "octile":
        raise AdapterError(
            problem(path, "type", header["type"], "is not 'octile' (the only MovingAI grid type)")
        )
    dims: dict[str, int] = {}
    for key in ("height", "width"):
        try:
            dims[key] = int(header[key])
        except ValueError:
            dims[key] = 0
        if dims[key] <= 0:
            raise AdapterError(
                problem(path, key, header[key], "must be a positive whole number of cells")
            )
    height, width = dims["height"], dims["width"]
    rows = lines[n : n + height]
    if len(rows) < height:
        raise AdapterError(
            problem(
                f"{path}:{n + len(rows)}",
                "height",
                height,
                f"promises {height} rows but the file has {len(rows)}",
            )
        )
    occupied = np.zeros((height, width), dtype=bool)
    for i, row in enumerate(rows):
        line_no = n + 1 + i
        text = row.rstrip("\r\n")
        if len(text) != width:
            raise AdapterError(
                problem(
                    f"{path}:{line_no}",
                    "width",
                    width,
                    f"row has {len(text)} characters, the header says {width}",
                )
            )
        chars = np.frombuffer(text.encode("ascii"), dtype=np.uint8)
        strange = set(text) - MOVINGAI_FREE - MOVINGAI_BLOCKED
        if strange:
            ch = sorted(strange)[0]
            raise AdapterError(
                problem(
                    f"{path}:{line_no}",
                    f"column {text.index(ch) + 1}",
                    ch,
                    "is not a MovingAI terrain character",
                    "use . G S (passable) or @ O T W (blocked)",
                )
            )
        blocked = np.isin(
            chars, np.frombuffer("".join(sorted(MOVINGAI_BLOCKED)).encode(), np.uint8)
        )
        # File row 0 is the top of the map; grid row 0 is at the origin (bottom).
        occupied[height - 1 - i] = blocked
    data = np.where(occupied, np.int8(OCCUPIED), np.int8(FREE)).astype(np.int8)
    return OccupancyGrid(data=data, resolution_m=float(cell_m), origin=(0.0, 0.0, 0.0))


# --------------------------------------------------------------------------- starts


def choose_start_poses(
    grid: OccupancyGrid,
    count: int,
    footprint_radius_m: float,
    source: str,
    within: npt.NDArray[np.bool_] | None = None,
) -> list[dict[str, float]]:
    """``count`` start poses (x_m, y_m, yaw_rad) on FREE cells of the largest 8-connected
    FREE region: greedily the cells with the most clearance, each at least ``2 *
    footprint_radius_m + START_MARGIN_M`` from the others.

    Args:
        within: optional bool mask (grid shape) of the cells allowed at all.

    Raises:
        AdapterError: the map has no FREE region with room for ``count`` robots.
    """
    classes = grid.trinary()
    free = classes == FREE
    if within is not None:
        free &= within
    labels, n = ndimage.label(free, structure=_EIGHT)
    if n == 0:
        raise AdapterError(problem(source, None, None, "the map has no free cell to start on"))
    sizes = np.bincount(labels.ravel())
    sizes[0] = 0
    region = labels == int(np.argmax(sizes))
    clearance = ndimage.distance_transform_edt(free) * grid.resolution_m
    need = footprint_radius_m + START_MARGIN_M / 2
    spacing = 2 * footprint_radius_m + START_MARGIN_M
    candidates = np.flatnonzero(region & (clearance >= need))
    order = candidates[np.argsort(-clearance.ravel()[candidates], kind="stable")]
    rr, cc = np.unravel_index(order, free.shape)
    xs, ys = grid.grid_to_world(
        (cc.astype(np.float64) + 0.5) * grid.resolution_m,
        (rr.astype(np.float64) + 0.5) * grid.resolution_m,
    )
    chosen: list[tuple[float, float]] = []
    for x, y in zip(xs.tolist(), ys.tolist(), strict=True):
        if all(math.hypot(x - a, y - b) >= spacing for a, b in chosen):
            chosen.append((x, y))
            if len(chosen) == count:
                break
    if len(chosen) < count:
        raise AdapterError(
            problem(
                source,
                None,
                None,
                f"room for only {len(chosen)} of {count} robots (footprint radius "
                f"{footprint_radius_m} m) in the largest free region",
                "import with fewer robots or a larger cell size",
            )
        )
    return [{"x_m": round(x, 3), "y_m": round(y, 3), "yaw_rad": 0.0} for x, y in chosen]


# --------------------------------------------------------------------------- setups


def _write_setup(
    setup_id: str,
    out_dir: Path,
    grid: OccupancyGrid,
    ground_truth: dict[str, str],
    description: str,
    robots: int,
    source: str,
    within: npt.NDArray[np.bool_] | None = None,
) -> Path:
    x0, y0, x1, y1 = grid.extent_world()
    poses = choose_start_poses(
        grid, robots, float(DEFAULT_ROBOT["locomotion"]["footprint_radius_m"]), source, within
    )
    doc: dict[str, Any] = {
        "kind": "setup",
        "spec_version": 1,
        "id": setup_id,
        "title": f"Imported {Path(source).name}",
        "description": description,
        "robot_types": [DEFAULT_ROBOT],
        "fleet": {
            "groups": [{"robot_type": DEFAULT_ROBOT["name"], "count": robots}],
            "start": {"kind": "explicit", "poses": poses},
            "communication": {"model": "disc", "range_m": 200.0},
        },
        "environment": {
            "extent": {
                "x_min_m": round(x0, 6),
                "y_min_m": round(y0, 6),
                "x_max_m": round(x1, 6),
                "y_max_m": round(y1, 6),
            },
            "ground_truth": ground_truth,
            "obstacle_height_m": 2.0,
        },
        "protocol": {
            "scoring_resolution_m": float(grid.resolution_m),
            "seeds": [1, 2, 3, 4, 5],
        },
    }
    try:
        Setup.model_validate(doc)
    except ValidationError as exc:  # pragma: no cover - the importer builds valid setups
        raise AdapterError(
            problem(source, None, None, f"imported setup is invalid: {exc}")
        ) from None
    path = out_dir / f"{_stem(setup_id)}.yaml"
    text = f"# Imported from {Path(source).name} by mrscore.setups.importers.\n"
    text += yaml.safe_dump(doc, sort_keys=False, default_flow_style=None, width=96)
    atomic_write_text(path, text)
    return path


def import_movingai(
    path: Path, setup_id: str, out_dir: Path, *, cell_m: float = 1.0, robots: int = 4
) -> Path:
    """Import a MovingAI ``.map`` grid as a setup.

    Writes ``<name>_map.yaml`` + ``<name>_map.pgm`` (map_server, trinary) and ``<name>.yaml``
    (the setup; ``name`` is the id without its namespace) into ``out_dir``.

    Args:
        path: the ``.map`` file.
        setup_id: id of the new setup, ``namespace/name-vN``.
        out_dir: folder to write into (created).
        cell_m: edge of one map cell in metres.
        robots: fleet size; start poses are chosen on the largest free region.

    Returns:
        The setup file's path.

    Raises:
        AdapterError: malformed map (``file:line``), bad id, or no room for the robots.
    """
    _check_id(setup_id)
    grid = read_movingai(path, cell_m=cell_m)
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    map_yaml = write_map(grid, out_dir / f"{_stem(setup_id)}_map.yaml")
    description = (
        f"Imported from the MovingAI map {Path(path).name} ({grid.cols} x {grid.rows} cells of "
        f"{cell_m} m; . G S free, @ O T W blocked). Robot and protocol: the paper's defaults."
    )
    ref = {"kind": "occupancy_map", "yaml": map_yaml.name}
    return _write_setup(setup_id, out_dir, grid, ref, description, robots, str(path))


def import_map_server(yaml_path: Path, setup_id: str, out_dir: Path, *, robots: int = 4) -> Path:
    """Import a map_server map (YAML + image) as a setup.

    Copies the image and the YAML (its ``image`` key pointing to the copy) into ``out_dir``
    as ``<name>_map.yaml`` / ``<name>_map.<ext>`` and writes the setup ``<name>.yaml``.

    Returns:
        The setup file's path.

    Raises:
        AdapterError: the map cannot be read (file and key named), bad id, or no room for
            the robots.
    """
    _check_id(setup_id)
    yaml_path = Path(yaml_path)
    grid = read_map(yaml_path)
    meta = MapYaml(yaml_path)
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    stem = f"{_stem(setup_id)}_map"
    image_copy = out_dir / f"{stem}{meta.image_path.suffix.lower()}"
    shutil.copyfile(meta.image_path, image_copy)
    doc = yaml.safe_load(yaml_path.read_text(encoding="utf-8"))
    doc["image"] = image_copy.name
    map_copy = out_dir / f"{stem}.yaml"
    atomic_write_text(map_copy, yaml.safe_dump(doc, sort_keys=False, default_flow_style=None))
    description = (
        f"Imported from the map_server map {yaml_path.name} ({grid.cols} x {grid.rows} cells of "
        f"{grid.resolution_m} m). Robot and protocol: the paper's defaults."
    )
    ref = {"kind": "occupancy_map", "yaml": map_copy.name}
    return _write_setup(setup_id, out_dir, grid, ref, description, robots, str(yaml_path))


# --------------------------------------------------------------------------- HouseExpo


def read_houseexpo(path: Path) -> Polygon:
    """The house outline (free space, metres) of a HouseExpo JSON file: its ``verts``.

    Raises:
        AdapterError: unreadable JSON, missing or malformed ``verts``, or an outline that
            is not a simple polygon.
    """
    path = Path(path)
    try:
        doc = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise AdapterError(problem(path, None, None, "HouseExpo file does not exist")) from None
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise AdapterError(problem(path, None, None, f"is not valid JSON ({exc})")) from None
    verts = doc.get("verts") if isinstance(doc, dict) else None
    if (
        not isinstance(verts, list)
        or len(verts) < 3
        or not all(
            isinstance(v, list | tuple)
            and len(v) == 2
            and all(isinstance(c, int | float) and math.isfinite(c) for c in v)
            for v in verts
        )
    ):
        raise AdapterError(
            problem(
                path,
                "verts",
                verts,
                "must list the house outline as at least 3 [x, y] points in metres",
            )
        )
    outline = Polygon([(float(x), float(y)) for x, y in verts])
    if not outline.is_valid or outline.area <= 0:
        raise AdapterError(
            problem(path, "verts", None, "the outline crosses itself or has no area")
        )
    return orient(outline, sign=1.0)


def import_houseexpo(
    path: Path, setup_id: str, out_dir: Path, *, wall_m: float = 0.15, robots: int = 4
) -> Path:
    """Import a HouseExpo house (a JSON outline of the free space, ``verts`` in metres) as a
    setup with exact geometry: each outline edge becomes a wall of ``wall_m`` outside the
    house, the extent is the outline's bounds grown by ``wall_m``. Writes
    ``<name>.geometry.yaml`` and the setup ``<name>.yaml`` into ``out_dir``; start poses are
    chosen inside the house.

    Returns:
        The setup file's path.

    Raises:
        AdapterError: a malformed file (file and key named), bad id, or no room for the
            robots.
    """
    from mrscore.maps.ground_truth import ground_truth_from_geometry
    from mrscore.setups.generators import polygon_obstacle, write_geometry
    from mrscore.spec.geometry import Geometry
    from mrscore.spec.setup import Extent

    _check_id(setup_id)
    outline = read_houseexpo(path)
    x0, y0, x1, y1 = outline.bounds
    extent = Extent(
        x_min_m=round(x0 - wall_m, 3),
        y_min_m=round(y0 - wall_m, 3),
        x_max_m=round(x1 + wall_m, 3),
        y_max_m=round(y1 + wall_m, 3),
    )
    coords = list(outline.exterior.coords)
    walls = []
    for k, ((ax, ay), (bx, by)) in enumerate(itertools.pairwise(coords)):
        length = math.hypot(bx - ax, by - ay)
        if length < 1e-6:
            continue
        # Counter-clockwise outline: the outside is to the right of each edge.
        nx, ny = (by - ay) / length * wall_m, -(bx - ax) / length * wall_m
        piece = Polygon([(ax, ay), (bx, by), (bx + nx, by + ny), (ax + nx, ay + ny)])
        walls.append(polygon_obstacle(f"wall_{k}", piece, role="wall"))
    geometry = Geometry(
        extent=extent,
        obstacles=tuple(walls),
        description=f"imported from the HouseExpo outline {Path(path).name}",
    )
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    geometry_path = write_geometry(geometry, out_dir / f"{_stem(setup_id)}.geometry.yaml")
    res = 0.1
    grid = ground_truth_from_geometry(geometry).grid(res)
    xs, ys = grid.cell_centers_world()
    inside = np.asarray(shapely.contains_xy(outline, xs, ys), dtype=bool)
    description = (
        f"Imported from the HouseExpo house {Path(path).name} ({outline.area:.0f} m² of "
        f"floor, walls {wall_m} m). Robot and protocol: the paper's defaults."
    )
    ref = {"kind": "geometry", "file": geometry_path.name}
    return _write_setup(setup_id, out_dir, grid, ref, description, robots, str(path), within=inside)


__all__ = [
    "DEFAULT_ROBOT",
    "MOVINGAI_BLOCKED",
    "MOVINGAI_FREE",
    "choose_start_poses",
    "import_houseexpo",
    "import_map_server",
    "import_movingai",
    "read_houseexpo",
    "read_movingai",
]
