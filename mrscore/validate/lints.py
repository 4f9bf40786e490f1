"""Lints: checks beyond the schema for the mistakes users of benchmarks actually make.

A laser range silently different from the named sensor's, a map YAML whose image is missing,
unknown cells stored as grey 205 that a threshold turns into free space, start poses inside
walls or outside the terrain, fleets larger than their start poses, and values whose unit is
off by orders of magnitude. Most findings are warnings (``--strict`` makes them errors);
those that make a setup unusable (a robot starting inside a wall) are errors, and what could
not be checked (a laser model missing from the table of nominal ranges) is an ``info``.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from mrscore.errors import MrscoreError
from mrscore.maps.grid import OCCUPIED_THRESHOLD
from mrscore.spec.hashing import ground_truth_files
from mrscore.spec.problems import Problem, Severity
from mrscore.spec.setup import (
    ExplicitStarts,
    GeometryGroundTruth,
    OccupancyMapGroundTruth,
    Pose2D,
    Setup,
)
from mrscore.spec.sweep import Sweep, apply_axis_value

#: Nominal maximum range (m) of laser models, by a normalised model token (lowercase, no
#: spaces, dashes or underscores). Only figures from the makers' data sheets.
LASER_NOMINAL_RANGE_M: dict[str, tuple[str, float]] = {
    "lms500": ("SICK LMS500", 80.0),
    "lms100": ("SICK LMS100", 20.0),
    "lms111": ("SICK LMS111", 20.0),
    "utm30lx": ("Hokuyo UTM-30LX", 30.0),
    "urg04lx": ("Hokuyo URG-04LX", 5.6),
}


def _normalise(name: str) -> str:
    return "".join(ch for ch in name.lower() if ch.isalnum())


def nominal_laser(model_name: str) -> tuple[str, float] | None:
    """``(model, nominal range m)`` of a known laser named in ``model_name``, else None."""
    token = _normalise(model_name)
    for key, entry in LASER_NOMINAL_RANGE_M.items():
        if key in token:
            return entry
    return None


@dataclass(frozen=True)
class _Plausible:
    """A plausible range for a field in its unit; outside it, a unit slip is the likely cause.

    ``high_units`` / ``low_units`` are the slips to suggest, as (unit, factor): the intended
    value is ``value / factor`` (too high) or ``value * factor`` (too low). The one landing
    closest to ``typical`` (on a log scale) is named.
    """

    low: float | None
    high: float | None
    unit: str
    typical: float
    high_units: tuple[tuple[str, float], ...] = ()
    low_units: tuple[tuple[str, float], ...] = ()


def _slips(
    rule: _Plausible, candidates: tuple[tuple[str, float], ...], intended: Callable[[float], float]
) -> list[tuple[str, float]]:
    """The slips whose corrected value is plausible; else the one closest to typical."""
    fits: list[tuple[str, float]] = []
    scored: list[tuple[float, str, float]] = []
    for unit, factor in candidates:
        v = intended(factor)
        if v <= 0:
            continue
        if (rule.low is None or v >= rule.low) and (rule.high is None or v <= rule.high):
            fits.append((unit, v))
        scored.append((abs(math.log10(v / rule.typical)), unit, v))
    if fits or not scored:
        return fits
    best = min(scored)
    return [(best[1], best[2])]


def _suggest(value: float, rule: _Plausible) -> tuple[str, str] | None:
    if rule.high is not None and value > rule.high:
        what = f"{value:g} is implausibly large for {rule.unit} (above {rule.high:g})"
        slips = _slips(rule, rule.high_units, lambda f: value / f)
    elif rule.low is not None and value < rule.low:
        what = f"{value:g} is implausibly small for {rule.unit} (below {rule.low:g})"
        slips = _slips(rule, rule.low_units, lambda f: value * f)
    else:
        return None
    if not slips:
        return what, f"check the value; give it in {rule.unit}"
    guesses = " or ".join(f"{unit} ({v:.4g} {rule.unit}?)" for unit, v in slips)
    return f"{what}; it looks like {guesses}", f"give the value in {rule.unit}"


_LENGTH_HIGH = (("millimetres", 1000.0), ("centimetres", 100.0))
_LINEAR = _Plausible(None, 10.0, "m/s", 1.0, (("mm/s", 1000.0), ("cm/s", 100.0)))
_ANGULAR = _Plausible(None, 20.0, "rad/s", 3.0, (("degrees per second", 180.0 / math.pi),))
_LASER_RANGE = _Plausible(1.0, 1000.0, "metres", 30.0, _LENGTH_HIGH, (("kilometres", 1000.0),))
_FOOTPRINT = _Plausible(None, 5.0, "metres", 0.3, _LENGTH_HIGH)
_RESOLUTION = _Plausible(0.005, 2.0, "metres", 0.1, _LENGTH_HIGH, (("kilometres", 1000.0),))
_TERRAIN = _Plausible(1.0, 20_000.0, "metres", 100.0, _LENGTH_HIGH, (("kilometres", 1000.0),))
_TIMEOUT = _Plausible(10.0, None, "seconds", 2000.0, (), (("minutes", 60.0), ("hours", 3600.0)))
_RATE = _Plausible(None, 1000.0, "Hz", 10.0, (("millihertz", 1000.0),))
_BANDWIDTH = _Plausible(None, 100_000.0, "Mbit/s", 100.0, (("kbit/s", 1000.0), ("bit/s", 1e6)))
_LATENCY = _Plausible(None, 60.0, "seconds", 0.05, (("milliseconds", 1000.0),))
_HEIGHT = _Plausible(None, 100.0, "metres", 2.0, _LENGTH_HIGH)
_NOISE = _Plausible(None, 1.0, "metres", 0.02, _LENGTH_HIGH)
_COMM_RANGE = _Plausible(None, 1_000_000.0, "metres", 200.0, _LENGTH_HIGH)


def _fov_problem(file: str, field: str, fov_deg: float) -> Problem | None:
    # pi, 2 pi, ... written into a degrees field: the value was given in radians.
    if fov_deg > 2 * math.pi + 0.01:
        return None
    if not any(abs(fov_deg - k * math.pi) < 0.02 for k in (0.5, 1, 1.5, 2)):
        return None
    return Problem(
        file,
        field,
        fov_deg,
        f"a field of view of {fov_deg:g} degrees is tiny; it looks like radians",
        f"give degrees (did you mean {math.degrees(fov_deg):.0f}?)",
        "warning",
    )


def unit_lints(setup: Setup, file: str, prefix: str = "") -> list[Problem]:
    """Warnings for values whose unit is probably wrong, and for laser ranges above the named
    model's nominal range."""
    checked: list[tuple[str, float | None, _Plausible]] = []
    out: list[Problem] = []
    for i, robot in enumerate(setup.robot_types):
        r = f"{prefix}robot_types.{i}"
        loco, laser = robot.locomotion, robot.laser
        checked += [
            (f"{r}.locomotion.max_linear_speed_m_s", loco.max_linear_speed_m_s, _LINEAR),
            (f"{r}.locomotion.max_angular_speed_rad_s", loco.max_angular_speed_rad_s, _ANGULAR),
            (f"{r}.locomotion.footprint_radius_m", loco.footprint_radius_m, _FOOTPRINT),
            (f"{r}.laser.max_range_m", laser.max_range_m, _LASER_RANGE),
            (f"{r}.laser.rate_hz", laser.rate_hz, _RATE),
            (f"{r}.laser.range_noise_std_m", laser.range_noise_std_m, _NOISE),
            (f"{r}.odometry_noise.position_std_m", robot.odometry_noise.position_std_m, _NOISE),
        ]
        fov = _fov_problem(file, f"{r}.laser.field_of_view_deg", laser.field_of_view_deg)
        if fov is not None:
            out.append(fov)
        nominal = nominal_laser(laser.model_name) if laser.model_name else None
        if laser.model_name and nominal is None:
            out.append(
                Problem(
                    file,
                    f"{r}.laser.max_range_m",
                    laser.max_range_m,
                    f"not checked: the laser {laser.model_name!r} is not in the table of "
                    "nominal ranges",
                    "compare max_range_m with the laser's data sheet yourself",
                    "info",
                )
            )
        if nominal is not None and laser.max_range_m > nominal[1] + 1e-9:
            out.append(
                Problem(
                    file,
                    f"{r}.laser.max_range_m",
                    laser.max_range_m,
                    f"exceeds the nominal maximum range of the {nominal[0]} ({nominal[1]:g} m)",
                    f"set max_range_m to at most {nominal[1]:g}, or correct laser.model_name",
                    "warning",
                )
            )
    env, comm, proto = setup.environment, setup.fleet.communication, setup.protocol
    checked += [
        (f"{prefix}environment.obstacle_height_m", env.obstacle_height_m, _HEIGHT),
        (f"{prefix}fleet.communication.range_m", comm.range_m, _COMM_RANGE),
        (f"{prefix}fleet.communication.bandwidth_mbit_s", comm.bandwidth_mbit_s, _BANDWIDTH),
        (f"{prefix}fleet.communication.latency_s", comm.latency_s, _LATENCY),
        (f"{prefix}protocol.scoring_resolution_m", proto.scoring_resolution_m, _RESOLUTION),
        (f"{prefix}protocol.timeout_s", proto.timeout_s, _TIMEOUT),
        (f"{prefix}protocol.sampling_rate_hz", proto.sampling_rate_hz, _RATE),
    ]
    for field, value, rule in checked:
        found = _suggest(value, rule) if value is not None else None
        if found is not None:
            out.append(Problem(file, field, value, found[0], found[1], "warning"))
    for name, side in (("width", env.extent.width_m), ("height", env.extent.height_m)):
        found = _suggest(side, _TERRAIN)
        if found is not None:
            out.append(
                Problem(
                    file,
                    f"{prefix}environment.extent",
                    side,
                    f"terrain {name}: {found[0]}",
                    found[1],
                    "warning",
                )
            )
    return out


def map_yaml_lints(yaml_path: Path, file: str, field: str | None) -> list[Problem]:
    """Problems of a map_server YAML: a missing image (error) and the traps that
    :func:`mrscore.adapters.map_server.lint_map_problems` knows (such as unknown cells stored
    as grey 205 that the thresholds load as free). Its findings name the map YAML itself."""

    from mrscore.adapters.map_server import lint_map_problems

    return [p for p in lint_map_problems(yaml_path) if isinstance(p, Problem)]


def _inside_obstacles(
    setup: Setup, poses: list[Pose2D]
) -> Iterable[tuple[int, str, Severity]]:
    """``(pose index, what, severity)`` for poses in or touching obstacles of the ground truth:
    a robot that starts inside a wall cannot run (an error); one whose body overlaps a wall
    or that starts on an unknown cell may (a warning)."""
    from mrscore.adapters.ground_truth import load_ground_truth

    truth = load_ground_truth(setup)
    found: list[tuple[int, str, Severity]] = []
    robots = setup.robots()
    if not truth.is_raster:
        obstacles = truth.obstacles
        if obstacles is None or obstacles.is_empty:
            return found
        from shapely.geometry import Point

        for i, pose in enumerate(poses):
            point = Point(pose.x_m, pose.y_m)
            footprint = robots[i][1].locomotion.footprint_radius_m if i < len(robots) else 0.0
            if obstacles.covers(point):
                found.append((i, "inside an obstacle", "error"))
            elif footprint > 0 and obstacles.distance(point) < footprint:
                near = f"closer to an obstacle than the robot's radius {footprint:g} m"
                found.append((i, near, "warning"))
        return found
    grid = truth.grid(setup.protocol.scoring_resolution_m)
    rows, cols = grid.world_to_cell([p.x_m for p in poses], [p.y_m for p in poses])
    for i, (row, col) in enumerate(zip(rows.tolist(), cols.tolist(), strict=True)):
        if 0 <= row < grid.rows and 0 <= col < grid.cols:
            # Only the start cells are classified; the grid may be large.
            value = int(grid.data[row, col])
            if value < 0:
                found.append((i, "on an unknown cell of the ground-truth map", "warning"))
            elif value >= OCCUPIED_THRESHOLD * 100:
                found.append((i, "on an occupied cell of the ground-truth map", "error"))
    return found


def setup_lints(setup: Setup, file: str, prefix: str = "") -> list[Problem]:
    """Every lint of one concrete setup. ``prefix`` goes before field paths (for setups that
    are part of a larger document)."""
    out: list[Problem] = []
    start_field = f"{prefix}fleet.start"
    try:
        poses = setup.start_poses()
    except ValueError as exc:
        n = setup.fleet.size
        fix = (
            "list one pose per robot, or reduce fleet.groups counts"
            if isinstance(setup.fleet.start, ExplicitStarts)
            else "raise fleet.start.max_robots, or reduce fleet.groups counts"
        )
        out.append(Problem(file, start_field, None, f"{exc} (fleet size {n})", fix))
        poses = []
    extent = setup.environment.extent
    for i, pose in enumerate(poses):
        if not (
            extent.x_min_m <= pose.x_m <= extent.x_max_m
            and extent.y_min_m <= pose.y_m <= extent.y_max_m
        ):
            out.append(
                Problem(
                    file,
                    f"{start_field}[robot_{i}]",
                    (pose.x_m, pose.y_m),
                    "start pose is outside the terrain extent "
                    f"[{extent.x_min_m:g}, {extent.x_max_m:g}] x "
                    f"[{extent.y_min_m:g}, {extent.y_max_m:g}]",
                    "move the start pose (or the line's first pose and step) into the terrain",
                    "warning",
                )
            )
    truth_problems = ground_truth_lints(setup, file, prefix)
    out.extend(truth_problems)
    hits: list[tuple[int, str, Severity]] = []
    if not any(p.severity == "error" for p in truth_problems):
        # Loading the ground truth also checks it against the setup: the extent, door names.
        try:
            hits = list(_inside_obstacles(setup, poses))
        except MrscoreError as exc:
            out.append(Problem(file, None, None, str(exc)))
        for i, what, severity in hits:
            out.append(
                Problem(
                    file,
                    f"{start_field}[robot_{i}]",
                    (poses[i].x_m, poses[i].y_m),
                    f"start pose is {what}",
                    "move the start pose into free space",
                    severity,
                )
            )
    out.extend(unit_lints(setup, file, prefix))
    return out


def ground_truth_lints(setup: Setup, file: str, prefix: str = "") -> list[Problem]:
    """Errors for missing ground-truth files; map_server traps for occupancy maps."""
    gt = setup.environment.ground_truth
    out: list[Problem] = []
    if isinstance(gt, GeometryGroundTruth):
        field = f"{prefix}environment.ground_truth.file"
        path = ground_truth_files(setup)["file"]
        if not path.is_file():
            out.append(
                Problem(
                    file,
                    field,
                    gt.file,
                    "the geometry file does not exist",
                    "fix the path; it is relative to the setup file's folder",
                )
            )
        return out
    assert isinstance(gt, OccupancyMapGroundTruth)
    field = f"{prefix}environment.ground_truth.yaml"
    yaml_path = ground_truth_files(setup)["yaml"]
    if not yaml_path.is_file():
        out.append(
            Problem(
                file,
                field,
                gt.yaml,
                "the map YAML does not exist",
                "fix the path; it is relative to the setup file's folder",
            )
        )
        return out
    out.extend(map_yaml_lints(yaml_path, file, field))
    return out


def _leaves(value: Any, path: str = "") -> dict[str, Any]:
    if isinstance(value, Mapping):
        out: dict[str, Any] = {}
        for k, v in value.items():
            out.update(_leaves(v, f"{path}.{k}" if path else str(k)))
        return out
    if isinstance(value, list | tuple):
        out = {}
        for i, v in enumerate(value):
            out.update(_leaves(v, f"{path}.{i}" if path else str(i)))
        return out
    return {path: value}


def sweep_lints(sweep: Sweep, file: str) -> list[Problem]:
    """Warnings for patch axes that change robot parameters of the base (a patch that swaps
    the terrain should not silently change the laser range, for example)."""
    out: list[Problem] = []
    base_robots = sweep.base.get("robot_types")
    if base_robots is None:
        return out
    before = _leaves(base_robots)
    for index, axis in enumerate(sweep.axes):
        if axis.path is not None:
            continue  # an axis that names its field changes it on purpose
        for name, patch in axis.items():
            try:
                after_doc = apply_axis_value(sweep.base, axis, patch)
            except ValueError:
                continue  # reported by the expansion
            after = _leaves(after_doc.get("robot_types"))
            for leaf, new in after.items():
                old = before.get(leaf, None)
                if leaf in before and old == new:
                    continue
                shown_old = "unset" if leaf not in before else repr(old)
                out.append(
                    Problem(
                        file,
                        f"axes.{index}.values.{name}",
                        new,
                        f"axis {axis.name} value {name!r} changes robot_types.{leaf} from "
                        f"{shown_old} to {new!r}",
                        "make it a separate axis with a path if intended; otherwise remove "
                        "robot_types from the patch",
                        "warning",
                    )
                )
    return out


__all__ = [
    "LASER_NOMINAL_RANGE_M",
    "Severity",
    "ground_truth_lints",
    "map_yaml_lints",
    "nominal_laser",
    "setup_lints",
    "sweep_lints",
    "unit_lints",
]
