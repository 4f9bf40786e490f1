"""Spec v1 of a benchmark setup: one parameter vector of the paper (robot, fleet, environment,
protocol). Units are in the field names (``_m``, ``_s``, ``_hz``, ``_rad``, ``_deg``).

Coordinates are in the world frame of the terrain: x to the right, y up, metres; yaw in
radians, counter-clockwise from +x.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Annotated, Any, Literal

from pydantic import (
    Field,
    PrivateAttr,
    SerializerFunctionWrapHandler,
    Strict,
    model_serializer,
    model_validator,
)
from pydantic_core import PydanticCustomError

from mrscore.spec.base import SpecModel

# Numbers are strict: a boolean (``count: true``) or a string (``count: "3"``) is an error,
# not 1 or 3. A float field accepts integers (``max_range_m: 30``); an integer field refuses
# floats (``count: 2.0``).
StrictFloat = Annotated[float, Strict()]
StrictInt = Annotated[int, Strict()]
PositiveFloat = Annotated[float, Strict(), Field(gt=0, allow_inf_nan=False)]
NonNegativeFloat = Annotated[float, Strict(), Field(ge=0, allow_inf_nan=False)]
Finite = Annotated[float, Strict(), Field(allow_inf_nan=False)]
Fraction = Annotated[float, Strict(), Field(gt=0, le=1, allow_inf_nan=False)]
Identifier = Annotated[str, Field(pattern=r"^[A-Za-z][A-Za-z0-9_\-]*$", max_length=64)]

#: Most cells a setup's scoring grid may have: the extent at ``protocol.scoring_resolution_m``.
#: The ground truth, the explorable region and every robot's map are grids of this size (the
#: simulator maps at the scoring resolution), so a setup above it is refused when it is loaded,
#: before anything is allocated. The square around a robot's footprint disc at that resolution
#: (the simulator's planning kernel) has the same bound. 100 million cells is a 2 km square
#: at 0.2 m.
MAX_GRID_CELLS = 100_000_000

#: ``namespace/name-vN`` (Gymnasium-style): namespace and name in lowercase, N >= 1.
SETUP_ID_PATTERN = r"^[a-z0-9][a-z0-9_\-]*/[a-z0-9][a-z0-9_.\-]*-v[1-9][0-9]*$"
SetupId = Annotated[str, Field(pattern=SETUP_ID_PATTERN, max_length=128)]


# --------------------------------------------------------------------------- robot


class Locomotion(SpecModel):
    """How the robot moves and how fast it may."""

    model: Literal["differential_drive", "holonomic"] = "differential_drive"
    max_linear_speed_m_s: PositiveFloat
    max_angular_speed_rad_s: PositiveFloat
    footprint_radius_m: PositiveFloat


class Computing(SpecModel):
    """Computing capability on board (the paper's 'robot computing capability')."""

    cpus: Annotated[int, Strict(), Field(ge=1, le=100_000)]
    ram_gb: PositiveFloat
    clock_ghz: PositiveFloat | None = None


class Laser(SpecModel):
    """A planar laser range finder; beams are spread evenly over the field of view."""

    model_name: str | None = None
    beams: Annotated[int, Strict(), Field(ge=1, le=100_000)]
    field_of_view_deg: Annotated[float, Strict(), Field(gt=0, le=360, allow_inf_nan=False)]
    min_range_m: NonNegativeFloat = 0.0
    max_range_m: PositiveFloat
    rate_hz: PositiveFloat
    range_noise_std_m: NonNegativeFloat = 0.0
    mount_height_m: NonNegativeFloat = 0.3

    @model_validator(mode="after")
    def _ranges_ordered(self) -> Laser:
        if self.min_range_m >= self.max_range_m:
            msg = (
                f"min_range_m = {self.min_range_m} is not below max_range_m = "
                f"{self.max_range_m}; the minimum range must be smaller than the maximum"
            )
            raise ValueError(msg)
        return self


class OdometryNoise(SpecModel):
    """Gaussian odometry noise, as a standard deviation per metre / radian travelled."""

    position_std_m: NonNegativeFloat = 0.0
    rotation_std_rad: NonNegativeFloat = 0.0


class Navigation(SpecModel):
    """Factors of a robot's navigation stack that the reference simulator otherwise idealises
    (docs/simulator.md, "Navigation factors"). Each is off unless set: ``None`` (or ``false``)
    keeps the simulator's own behaviour, so a setup turns on only the factors it models."""

    #: Give a goal up after this long without 0.5 m of progress, seconds (simulator: 10 s).
    progress_timeout_s: PositiveFloat | None = None
    #: How long a given-up goal is avoided, seconds (simulator: 30 s).
    blacklist_s: PositiveFloat | None = None
    #: Frontier targets this close to a given-up goal are avoided with it, metres
    #: (simulator: 1 m).
    blacklist_radius_m: PositiveFloat | None = None
    #: Largest change of the linear speed per second, m/s² (None: speed changes at once).
    max_linear_accel_m_s2: PositiveFloat | None = None
    #: Largest change of the angular speed per second, rad/s² (None: at once).
    max_angular_accel_rad_s2: PositiveFloat | None = None
    #: Plan around the teammates the laser sees (within ``obstacle_range_m``, in line of
    #: sight), instead of around the teammates the robot communicates with.
    peers_as_obstacles: Annotated[bool, Strict()] = False
    #: How far obstacles are inflated for planning, metres: the wall inflation, and the
    #: margin around a teammate seen as an obstacle (None: footprint radius plus the
    #: planner's clearance).
    inflation_radius_m: PositiveFloat | None = None
    #: Teammates within this distance are seen as obstacles, metres (None: the laser's
    #: ``max_range_m``); only with ``peers_as_obstacles``.
    obstacle_range_m: PositiveFloat | None = None

    @model_validator(mode="after")
    def _range_needs_peers(self) -> Navigation:
        if self.obstacle_range_m is not None and not self.peers_as_obstacles:
            msg = (
                "teammates are seen as obstacles only with peers_as_obstacles; set "
                "peers_as_obstacles: true, or leave obstacle_range_m out"
            )
            raise PydanticCustomError(
                "navigation_field_unused",
                msg,
                {"field_path": "obstacle_range_m", "field_value": self.obstacle_range_m},
            )
        return self


class ScanMatching(SpecModel):
    """The pose error of localisation by scan matching (docs/simulator.md, "Localisation by
    scan matching"): the pose a robot maps and plans at is its true pose plus an error whose
    components (x, y, yaw) each follow an Ornstein-Uhlenbeck process. The error diffuses like
    a random walk of the given intensity and is pulled back toward zero with the time constant
    ``correction_time_s``, as registering scans against the map corrects it, so it stays
    bounded with a stationary standard deviation of ``drift_std * sqrt(correction_time_s / 2)``.
    The defaults give 0.05 m per axis and 0.0175 rad (about 1 degree) of heading: a quarter of
    a 0.2 m map cell, so that two robots' maps are misaligned slightly but not grossly; with a
    correction time of 32 s the error is a slowly varying offset that a robot's consecutive
    scans share, as they do when each is registered against its own map."""

    #: Random-walk intensity of the position error, per axis, metres per sqrt(second).
    drift_std_m_per_sqrt_s: NonNegativeFloat = 0.0125
    #: Random-walk intensity of the heading error, radians per sqrt(second).
    drift_std_rad_per_sqrt_s: NonNegativeFloat = 0.004375
    #: Time constant with which the error is pulled back toward zero, seconds.
    correction_time_s: PositiveFloat = 32.0

    @property
    def position_std_m(self) -> float:
        """Stationary standard deviation of the position error, per axis, metres."""
        return self.drift_std_m_per_sqrt_s * math.sqrt(self.correction_time_s / 2.0)

    @property
    def heading_std_rad(self) -> float:
        """Stationary standard deviation of the heading error, radians."""
        return self.drift_std_rad_per_sqrt_s * math.sqrt(self.correction_time_s / 2.0)


class RobotType(SpecModel):
    """One kind of robot of the fleet. Heterogeneous fleets list several."""

    name: Identifier
    model_name: str | None = None
    locomotion: Locomotion
    computing: Computing | None = None
    laser: Laser
    odometry_noise: OdometryNoise = OdometryNoise()
    #: Pose the robot maps at: the true pose (a perfect localiser), its own dead-reckoned
    #: odometry, so that odometry drift shows in map quality, or a scan-matching estimate
    #: whose error stays bounded (the ``scan_matching`` block, else its defaults).
    localization: Literal["perfect", "dead_reckoning", "scan_matching"] = "perfect"
    #: Navigation factors of a real stack (all off when absent).
    navigation: Navigation | None = None
    #: The error model of ``localization: scan_matching`` (only with it; absent: the defaults
    #: of :class:`ScanMatching`).
    scan_matching: ScanMatching | None = None

    @model_serializer(mode="wrap")
    def _without_absent_blocks(self, handler: SerializerFunctionWrapHandler) -> Any:
        # A robot type without navigation factors or a scan-matching block dumps as it did
        # before those blocks existed, so that its canonical JSON, and the hash of every setup
        # written before, is unchanged.
        data = handler(self)
        if isinstance(data, dict):
            if self.navigation is None:
                data.pop("navigation", None)
            if self.scan_matching is None:
                data.pop("scan_matching", None)
        return data

    @property
    def scan_matching_model(self) -> ScanMatching | None:
        """The scan-matching error model the simulator uses: the block, its defaults when the
        block is absent, or None when the robot does not localise by scan matching."""
        if self.localization != "scan_matching":
            return None
        return self.scan_matching if self.scan_matching is not None else ScanMatching()

    @model_validator(mode="after")
    def _scan_matching_needs_its_mode(self) -> RobotType:
        if self.scan_matching is not None and self.localization != "scan_matching":
            msg = (
                f"used only with localization: scan_matching, and localization is "
                f"{self.localization!r}; set localization: scan_matching, or leave "
                "scan_matching out"
            )
            raise PydanticCustomError(
                "scan_matching_unused", msg, {"field_path": "scan_matching", "field_value": None}
            )
        return self

    @model_validator(mode="after")
    def _navigation_consistent(self) -> RobotType:
        nav = self.navigation
        if nav is None:
            return self
        radius = self.locomotion.footprint_radius_m
        if nav.inflation_radius_m is not None and nav.inflation_radius_m < radius:
            msg = (
                f"below the footprint radius of {radius:g} m, so plans would lead the body into "
                f"walls; give at least {radius:g} m, or leave it out"
            )
            raise PydanticCustomError(
                "inflation_below_footprint",
                msg,
                {
                    "field_path": "navigation.inflation_radius_m",
                    "field_value": nav.inflation_radius_m,
                },
            )
        if nav.obstacle_range_m is not None and nav.obstacle_range_m > self.laser.max_range_m:
            msg = (
                f"beyond the laser's max_range_m of {self.laser.max_range_m:g} m, which sees no "
                f"farther; give at most {self.laser.max_range_m:g} m, or leave it out"
            )
            raise PydanticCustomError(
                "obstacle_range_beyond_laser",
                msg,
                {"field_path": "navigation.obstacle_range_m", "field_value": nav.obstacle_range_m},
            )
        return self


# --------------------------------------------------------------------------- fleet


class Pose2D(SpecModel):
    """A planar pose in the world frame."""

    x_m: Finite
    y_m: Finite
    yaw_rad: Finite = 0.0


class ExplicitStarts(SpecModel):
    """Start poses listed one per robot, in fleet order."""

    kind: Literal["explicit"] = "explicit"
    poses: tuple[Pose2D, ...] = Field(min_length=1)


class LineStarts(SpecModel):
    """Robot i starts at ``first + i * step`` (the paper: top-left corner downwards every 2 m)."""

    kind: Literal["line"] = "line"
    first: Pose2D
    step_x_m: Finite = 0.0
    step_y_m: Finite = -2.0
    max_robots: Annotated[int, Strict(), Field(ge=1)] | None = None


StartPoses = Annotated[ExplicitStarts | LineStarts, Field(discriminator="kind")]


class PathLoss(SpecModel):
    """Log-distance path loss with a fixed attenuation per wall crossed."""

    reference_loss_db: NonNegativeFloat = 40.0
    exponent: PositiveFloat = 2.0
    wall_attenuation_db: NonNegativeFloat = 5.0
    max_loss_db: PositiveFloat = 90.0


class Communication(SpecModel):
    """Who can talk to whom, and how fast."""

    model: Literal["unlimited", "disc", "line_of_sight", "path_loss"] = "unlimited"
    range_m: PositiveFloat | None = None
    bandwidth_mbit_s: PositiveFloat | None = None
    latency_s: NonNegativeFloat = 0.0
    path_loss: PathLoss | None = None

    @model_validator(mode="after")
    def _model_needs(self) -> Communication:
        if self.model in ("disc", "line_of_sight") and self.range_m is None:
            msg = f"communication model {self.model!r} needs range_m; set the radio range in metres"
            raise ValueError(msg)
        if self.model == "path_loss" and self.path_loss is None:
            msg = "communication model 'path_loss' needs a path_loss section"
            raise ValueError(msg)
        return self


class FleetGroup(SpecModel):
    """``count`` robots of the robot type named ``robot_type``."""

    robot_type: Identifier
    count: Annotated[int, Strict(), Field(ge=1, le=1000)]


class Fleet(SpecModel):
    """The robots, where they start, and how they communicate."""

    groups: tuple[FleetGroup, ...] = Field(min_length=1)
    start: StartPoses
    communication: Communication = Communication()

    @property
    def size(self) -> int:
        """Total number of robots."""
        return sum(g.count for g in self.groups)

    @property
    def homogeneous(self) -> bool:
        """True when every robot is of the same type."""
        return len({g.robot_type for g in self.groups}) == 1


# --------------------------------------------------------------------------- environment


class Extent(SpecModel):
    """The terrain's axis-aligned bounds in the world frame, metres."""

    x_min_m: Finite
    y_min_m: Finite
    x_max_m: Finite
    y_max_m: Finite

    @model_validator(mode="after")
    def _ordered(self) -> Extent:
        if self.x_max_m <= self.x_min_m or self.y_max_m <= self.y_min_m:
            msg = "extent must have x_max_m > x_min_m and y_max_m > y_min_m"
            raise ValueError(msg)
        return self

    @property
    def width_m(self) -> float:
        return self.x_max_m - self.x_min_m

    @property
    def height_m(self) -> float:
        return self.y_max_m - self.y_min_m


class GeometryGroundTruth(SpecModel):
    """Exact vector geometry: a geometry file (kind ``geometry``) relative to the setup file."""

    kind: Literal["geometry"] = "geometry"
    file: str


class OccupancyMapGroundTruth(SpecModel):
    """A ground-truth occupancy map in map_server format (YAML + image), relative path."""

    kind: Literal["occupancy_map"] = "occupancy_map"
    yaml: str
    mode: Literal["trinary", "scale", "raw"] | None = None


GroundTruthRef = Annotated[
    GeometryGroundTruth | OccupancyMapGroundTruth, Field(discriminator="kind")
]


class DoorEvent(SpecModel):
    """At ``t_s`` the door (a named obstacle of the geometry) opens or closes."""

    kind: Literal["door"] = "door"
    t_s: NonNegativeFloat
    door: Identifier
    action: Literal["open", "close"]


class MovingObstacle(SpecModel):
    """A round obstacle moving along waypoints at a constant speed, looping."""

    kind: Literal["moving_obstacle"] = "moving_obstacle"
    name: Identifier
    radius_m: PositiveFloat
    speed_m_s: PositiveFloat
    waypoints: tuple[tuple[Finite, Finite], ...] = Field(min_length=2)
    start_s: NonNegativeFloat = 0.0


Event = Annotated[DoorEvent | MovingObstacle, Field(discriminator="kind")]


class Environment(SpecModel):
    """The terrain: extent, ground truth, obstacle height and what changes during a run."""

    extent: Extent
    ground_truth: GroundTruthRef
    obstacle_height_m: PositiveFloat = 2.0
    events: tuple[Event, ...] = ()


# --------------------------------------------------------------------------- protocol


class Protocol(SpecModel):
    """How runs are conducted and scored (the paper's defaults)."""

    target_explored_fraction: Fraction = 0.99
    timeout_s: PositiveFloat = 2000.0
    runs: Annotated[int, Strict(), Field(ge=1, le=10_000)] = 5
    sampling_rate_hz: PositiveFloat = 5.0
    confidence_level: Annotated[float, Strict(), Field(gt=0, lt=1, allow_inf_nan=False)] = 0.95
    scoring_resolution_m: PositiveFloat = 0.2
    area_basis: Literal["explorable", "free"] = "explorable"
    seeds: tuple[Annotated[int, Strict(), Field(ge=0, le=2**64 - 1)], ...] | None = None

    @model_validator(mode="after")
    def _seeds_cover_runs(self) -> Protocol:
        if self.seeds is not None and len(self.seeds) < self.runs:
            msg = (
                f"{len(self.seeds)} seeds for {self.runs} runs; give one seed per run "
                "or leave seeds out"
            )
            raise ValueError(msg)
        return self

    def seed_for(self, run_index: int) -> int:
        """The seed of run ``run_index`` (0-based): listed seeds, else 1000 + index."""
        if self.seeds is not None and run_index < len(self.seeds):
            return self.seeds[run_index]
        return 1000 + run_index


# --------------------------------------------------------------------------- setup


class Setup(SpecModel):
    """One benchmark setup (a concrete parameter vector)."""

    kind: Literal["setup"] = "setup"
    spec_version: Literal[1] = 1
    id: SetupId
    title: str | None = None
    description: str | None = None
    #: Axis values of the sweep this setup was expanded from, e.g. {"terrain": "maze", "n": "11"}.
    labels: dict[str, str] = Field(default_factory=dict)
    robot_types: tuple[RobotType, ...] = Field(min_length=1)
    fleet: Fleet
    environment: Environment
    protocol: Protocol = Protocol()

    # Folder that relative ground-truth paths are resolved against; set by the loader, never
    # part of the content hash.
    _base_dir: Path | None = PrivateAttr(default=None)

    @property
    def base_dir(self) -> Path | None:
        """Folder of the file this setup was loaded from (relative paths start there)."""
        return self._base_dir

    def with_base_dir(self, base_dir: Path | None) -> Setup:
        """This setup with relative paths resolved against ``base_dir``."""
        out = self.model_copy()
        out._base_dir = base_dir
        return out

    @model_validator(mode="after")
    def _robot_types_known(self) -> Setup:
        names = [r.name for r in self.robot_types]
        if len(set(names)) != len(names):
            msg = f"robot_types has duplicate names {names}; give each robot type its own name"
            raise ValueError(msg)
        for i, group in enumerate(self.fleet.groups):
            if group.robot_type not in names:
                msg = (
                    f"fleet.groups.{i}.robot_type = {group.robot_type!r} is not one of the "
                    f"robot_types {names}"
                )
                raise ValueError(msg)
        return self

    @model_validator(mode="after")
    def _grid_bounded(self) -> Setup:
        extent, res = self.environment.extent, self.protocol.scoring_resolution_m
        if grid_cells(extent, res) <= MAX_GRID_CELLS:
            return self
        cols = math.ceil(extent.width_m / res - 1e-9)
        rows = math.ceil(extent.height_m / res - 1e-9)
        # The finest resolution whose grid fits, rounded up to two significant digits.
        finest = math.sqrt(extent.width_m * extent.height_m / MAX_GRID_CELLS)
        digits = 1 - math.floor(math.log10(finest))
        finest = math.ceil(finest * 10**digits) / 10**digits
        msg = (
            f"the scoring grid of the {extent.width_m:g} m x {extent.height_m:g} m extent at "
            f"{res:g} m per cell is {cols:g} x {rows:g} = {float(cols) * rows:.3g} cells, more "
            f"than the limit of {MAX_GRID_CELLS:,} cells; set scoring_resolution_m to at least "
            f"{finest:g} m, or make the extent smaller"
        )
        raise PydanticCustomError(
            "grid_too_large",
            msg,
            {"field_path": "protocol.scoring_resolution_m", "field_value": res},
        )

    @model_validator(mode="after")
    def _footprints_bounded(self) -> Setup:
        # The simulator plans with a square kernel of the footprint disc at the scoring
        # resolution; bound it like the scoring grid.
        res = self.protocol.scoring_resolution_m
        for i, robot in enumerate(self.robot_types):
            radius = robot.locomotion.footprint_radius_m
            side = 2 * math.ceil(radius / res + 1) + 1
            if float(side) * side <= MAX_GRID_CELLS:
                continue
            msg = (
                f"a footprint of radius {radius:g} m at {res:g} m per cell is a kernel of "
                f"{side:g} x {side:g} = {float(side) * side:.3g} cells, more than the limit of "
                f"{MAX_GRID_CELLS:,} cells; give the radius in metres, or use a coarser "
                "protocol.scoring_resolution_m"
            )
            raise PydanticCustomError(
                "grid_too_large",
                msg,
                {
                    "field_path": f"robot_types.{i}.locomotion.footprint_radius_m",
                    "field_value": radius,
                },
            )
        return self

    def robot_type(self, name: str) -> RobotType:
        """The robot type called ``name``."""
        for robot in self.robot_types:
            if robot.name == name:
                return robot
        raise KeyError(name)

    def robots(self) -> list[tuple[str, RobotType]]:
        """Every robot of the fleet in order, as ``(robot id, robot type)``; ids are
        ``robot_0``, ``robot_1``, ... across groups."""
        out: list[tuple[str, RobotType]] = []
        for group in self.fleet.groups:
            robot = self.robot_type(group.robot_type)
            for _ in range(group.count):
                out.append((f"robot_{len(out)}", robot))
        return out

    def start_poses(self) -> list[Pose2D]:
        """Start pose of every robot, in fleet order. Raises ``ValueError`` if the fleet has
        more robots than start poses."""
        n = self.fleet.size
        start = self.fleet.start
        if isinstance(start, ExplicitStarts):
            if len(start.poses) < n:
                msg = f"{n} robots but only {len(start.poses)} start poses"
                raise ValueError(msg)
            return list(start.poses[:n])
        if start.max_robots is not None and n > start.max_robots:
            msg = f"{n} robots but the start line holds at most {start.max_robots}"
            raise ValueError(msg)
        return [
            Pose2D(
                x_m=start.first.x_m + i * start.step_x_m,
                y_m=start.first.y_m + i * start.step_y_m,
                yaw_rad=start.first.yaw_rad,
            )
            for i in range(n)
        ]


def grid_cells(extent: Extent, resolution_m: float) -> int:
    """Cells of the grid covering ``extent`` at ``resolution_m`` (partial cells count)."""
    cols = max(1, math.ceil(extent.width_m / resolution_m - 1e-9))
    rows = max(1, math.ceil(extent.height_m / resolution_m - 1e-9))
    return cols * rows


def wrap_angle(a: float) -> float:
    """Wrap an angle to (-pi, pi]."""
    return math.atan2(math.sin(a), math.cos(a))
