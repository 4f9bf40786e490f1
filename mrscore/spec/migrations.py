"""Migrations between spec versions: pure ``dict -> dict`` steps, one version at a time.

``MIGRATIONS[kind][v]`` turns a document of version ``v`` into version ``v + 1``. The loader
applies the steps in order until the document reaches :data:`~mrscore.spec.base.SPEC_VERSION`,
then validates it. A step never drops data silently: keys it does not understand are carried
into the output under their old name, so validation reports them as unknown fields.

Setup v0 (the draft format, identified by ``version: 0``) had one robot type and flat,
unit-less fields::

    version: 0
    name: lab/maze-v1                 # became ``id``
    title: ...                        # optional, as description
    robot:
      model: pioneer3dx               # became robot_types[0].model_name; name "robot"
      drive: differential             # or holonomic
      max_speed: 1.2                  # m/s
      max_rotation_speed: 5.24        # rad/s
      radius: 0.25                    # m
      cpus: 2                         # with ram_gb, optional
      ram_gb: 2
      laser: {model: SICK LMS500, beams: 180, fov: 180, range: 30, rate: 10, noise: 0.0}
      odometry_noise: [0.022, 0.02]   # position std m, rotation std rad
    n_robots: 3
    start: {x: -38, y: 38, yaw: 0, spacing: 2}     # a line downwards; or poses: [[x, y, yaw]]
    comm_range: 200                   # disc model; omitted or null: unlimited
    terrain:
      extent: [-40, -40, 40, 40]      # x_min y_min x_max y_max; or size: [w, h] about 0, 0
      geometry: terrains/maze.geometry.yaml      # or map: maps/maze.yaml
      wall_height: 2
    protocol: {target: 0.99, timeout: 2000, runs: 5, rate: 5, resolution: 0.2, seeds: [1, 2]}
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any

Document = dict[str, Any]
Migration = Callable[[Document], Document]


class MigrationError(ValueError):
    """A step cannot migrate a document; ``field`` and ``value`` say where and what."""

    def __init__(self, field: str, value: object, what: str, fix: str | None = None) -> None:
        self.field = field
        self.value = value
        self.what = what
        self.fix = fix
        super().__init__(f"{field} = {value!r}: {what}")


def _mapping(data: Document, key: str, where: str) -> Document:
    value = data.pop(key, None)
    if value is None:
        return {}
    if not isinstance(value, dict):
        raise MigrationError(f"{where}{key}", value, "must be a mapping", "write key: value pairs")
    return dict(value)


def _move(src: Document, key: str, dst: Document, new_key: str) -> None:
    if key in src:
        dst[new_key] = src.pop(key)


def _rename(src: Document, dst: Document, new_names: Mapping[str, str]) -> None:
    """:func:`_move` every old key of ``new_names`` (old → new name), in the table's order."""
    for key, new_key in new_names.items():
        _move(src, key, dst, new_key)


def _carry(src: Document, dst: Document) -> None:
    # Unknown keys keep their old names so that validation reports them, never drops them.
    for key, value in src.items():
        dst.setdefault(key, value)


def _pose(value: object, field: str) -> Document:
    if not isinstance(value, list | tuple) or len(value) not in (2, 3):
        raise MigrationError(field, value, "a v0 pose is a list [x, y] or [x, y, yaw]")
    pose: Document = {"x_m": value[0], "y_m": value[1]}
    if len(value) == 3:
        pose["yaw_rad"] = value[2]
    return pose


def _setup_v0_to_v1(doc: Document) -> Document:
    data = dict(doc)
    data.pop("version", None)
    data.pop("kind", None)
    out: Document = {"kind": "setup", "spec_version": 1}
    _move(data, "name", out, "id")
    _move(data, "title", out, "title")
    _move(data, "description", out, "description")

    robot = _mapping(data, "robot", "")
    laser_v0 = _mapping(robot, "laser", "robot.")
    laser: Document = {}
    _rename(laser_v0, laser, {
        "model": "model_name",
        "beams": "beams",
        "fov": "field_of_view_deg",
        "min_range": "min_range_m",
        "range": "max_range_m",
        "rate": "rate_hz",
        "noise": "range_noise_std_m",
    })  # fmt: skip
    _carry(laser_v0, laser)
    drive = robot.pop("drive", "differential")
    drives = {"differential": "differential_drive", "holonomic": "holonomic"}
    if not isinstance(drive, str) or drive not in drives:
        raise MigrationError("robot.drive", drive, "must be differential or holonomic")
    locomotion: Document = {"model": drives[drive]}
    _rename(robot, locomotion, {
        "max_speed": "max_linear_speed_m_s",
        "max_rotation_speed": "max_angular_speed_rad_s",
        "radius": "footprint_radius_m",
    })  # fmt: skip
    robot_type: Document = {"name": "robot"}
    _move(robot, "model", robot_type, "model_name")
    robot_type["locomotion"] = locomotion
    if "cpus" in robot or "ram_gb" in robot:
        computing: Document = {}
        _move(robot, "cpus", computing, "cpus")
        _move(robot, "ram_gb", computing, "ram_gb")
        robot_type["computing"] = computing
    robot_type["laser"] = laser
    if "odometry_noise" in robot:
        noise = robot.pop("odometry_noise")
        if not isinstance(noise, list | tuple) or len(noise) != 2:
            raise MigrationError(
                "robot.odometry_noise", noise, "a v0 odometry noise is [position_std, rotation_std]"
            )
        robot_type["odometry_noise"] = {"position_std_m": noise[0], "rotation_std_rad": noise[1]}
    _carry(robot, robot_type)
    out["robot_types"] = [robot_type]

    start_v0 = _mapping(data, "start", "")
    start: Document
    if "poses" in start_v0:
        poses = start_v0.pop("poses")
        if not isinstance(poses, list):
            raise MigrationError("start.poses", poses, "must be a list of [x, y, yaw]")
        start = {
            "kind": "explicit",
            "poses": [_pose(p, f"start.poses.{i}") for i, p in enumerate(poses)],
        }
    else:
        first: Document = {}
        _rename(start_v0, first, {"x": "x_m", "y": "y_m", "yaw": "yaw_rad"})
        start = {"kind": "line", "first": first, "step_x_m": 0.0}
        spacing = start_v0.pop("spacing", 2.0)
        if isinstance(spacing, bool) or not isinstance(spacing, int | float):
            raise MigrationError("start.spacing", spacing, "must be a number of metres")
        start["step_y_m"] = -float(spacing)
    _carry(start_v0, start)
    group: Document = {"robot_type": "robot"}
    _move(data, "n_robots", group, "count")
    fleet: Document = {"groups": [group], "start": start}
    comm_range = data.pop("comm_range", None)
    fleet["communication"] = (
        {"model": "unlimited"} if comm_range is None else {"model": "disc", "range_m": comm_range}
    )
    out["fleet"] = fleet

    terrain = _mapping(data, "terrain", "")
    environment: Document = {}
    if "extent" in terrain:
        ext = terrain.pop("extent")
        if not isinstance(ext, list | tuple) or len(ext) != 4:
            raise MigrationError("terrain.extent", ext, "must be [x_min, y_min, x_max, y_max]")
        environment["extent"] = dict(
            zip(("x_min_m", "y_min_m", "x_max_m", "y_max_m"), ext, strict=True)
        )
    elif "size" in terrain:
        size = terrain.pop("size")
        if (
            not isinstance(size, list | tuple)
            or len(size) != 2
            or not all(isinstance(s, int | float) and not isinstance(s, bool) for s in size)
        ):
            raise MigrationError("terrain.size", size, "must be [width, height] in metres")
        w, h = float(size[0]), float(size[1])
        environment["extent"] = {
            "x_min_m": -w / 2,
            "y_min_m": -h / 2,
            "x_max_m": w / 2,
            "y_max_m": h / 2,
        }
    if "geometry" in terrain:
        environment["ground_truth"] = {"kind": "geometry", "file": terrain.pop("geometry")}
    elif "map" in terrain:
        environment["ground_truth"] = {"kind": "occupancy_map", "yaml": terrain.pop("map")}
    _move(terrain, "wall_height", environment, "obstacle_height_m")
    _carry(terrain, environment)
    out["environment"] = environment

    protocol_v0 = _mapping(data, "protocol", "")
    protocol: Document = {}
    _rename(protocol_v0, protocol, {
        "target": "target_explored_fraction",
        "timeout": "timeout_s",
        "runs": "runs",
        "rate": "sampling_rate_hz",
        "resolution": "scoring_resolution_m",
        "seeds": "seeds",
    })  # fmt: skip
    _carry(protocol_v0, protocol)
    out["protocol"] = protocol
    _carry(data, out)
    return out


#: kind -> {from version -> step to version + 1}.
MIGRATIONS: dict[str, dict[int, Migration]] = {
    "setup": {0: _setup_v0_to_v1},
}


def oldest_version(kind: str, current: int) -> int:
    """The oldest version of ``kind`` that migrates to ``current``."""
    steps = MIGRATIONS.get(kind, {})
    version = current
    while version - 1 in steps:
        version -= 1
    return version


def migrate(kind: str, data: Document, from_version: int, to_version: int) -> Document:
    """Apply the steps of ``kind`` from ``from_version`` up to ``to_version``.

    Raises:
        KeyError: a step is missing (the caller checks :func:`oldest_version` first).
        MigrationError: the document cannot be migrated (the message names the field).
    """
    out = data
    for version in range(from_version, to_version):
        out = MIGRATIONS[kind][version](out)
    return out


__all__ = ["MIGRATIONS", "MigrationError", "migrate", "oldest_version"]
