"""What every stage of the fleet loop shares: the robots, their maps, the clock and the events.

:class:`FleetState` holds the fleet (one :class:`RobotState` per robot, their log-odds maps as
slices of one array), the explorable region E the coverage is counted on, the simulated clock,
the random streams of every draw, the communication links of the last exchange and the events.
Each stage keeps its own state beside it and reads or writes this one.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import numpy.typing as npt

from mrscore.errors import SimulationError, problem
from mrscore.maps.grid import OccupancyGrid
from mrscore.runlog.model import RunEvent
from mrscore.sim.lidar import LaserModel
from mrscore.sim.mapping import new_change_log
from mrscore.sim.planning import (
    CLEARANCE_M,
    PlanningState,
    block_size,
    disc_offsets,
    inflation_offsets,
)
from mrscore.sim.scan_matching import scan_matching_rng
from mrscore.spec.setup import Locomotion, RobotType, Setup

#: Simulation step, seconds. Lasers faster than 1 / DT_S scan once per step.
DT_S = 0.1

#: Give up a goal after this long without its path getting the planning stage's progress
#: distance shorter, seconds (a robot type's ``navigation.progress_timeout_s`` replaces it).
PROGRESS_TIMEOUT_S = 10.0
#: A given-up goal (and targets within BLACKLIST_RADIUS_M of it) is avoided this long, seconds
#: (``navigation.blacklist_s`` and ``navigation.blacklist_radius_m`` replace them).
BLACKLIST_S = 30.0
BLACKLIST_RADIUS_M = 1.0

#: Row and column offsets of the cells of a disc (a footprint or an inflation).
Offsets = tuple[npt.NDArray[np.int64], npt.NDArray[np.int64]]


@dataclass
class RobotState:
    """One robot: its spec, true and estimated pose, map and the state of its stack."""

    rid: str
    locomotion: Locomotion
    laser: LaserModel
    perfect: bool
    pos_std_m: float
    rot_std_rad: float
    x: float
    y: float
    yaw: float
    ex: float
    ey: float
    eyaw: float
    logodds: npt.NDArray[np.float32]
    first_known: npt.NDArray[np.float32]
    known_e: int = 0
    next_scan_s: float = 0.0
    map_changed: bool = True
    replan: bool = True
    goal_block: int | None = None
    goal_xy: tuple[float, float] | None = None
    path: npt.NDArray[np.float64] = field(default_factory=lambda: np.zeros((0, 2)))
    path_index: int = 0
    #: Length of the path from each waypoint to its end, metres (the path's suffix sums).
    path_left_m: npt.NDArray[np.float64] = field(default_factory=lambda: np.zeros(0))
    #: The give-up rule's state: the length of path left to the goal at the last progress,
    #: metres, and when that was, seconds.
    progress_left_m: float = math.inf
    progress_t: float = 0.0
    blocked_since: float | None = None
    contacts: set[str] = field(default_factory=set)
    idle_until: float = -1.0
    blacklist: list[tuple[float, float, float]] = field(default_factory=list)
    scan_pose: tuple[float, float, float] | None = None
    scan_t: float = -1.0
    same_pose_scans: int = 0
    force_scan: bool = False
    planning: PlanningState | None = None
    #: The give-up rule: the robot type's navigation factors, else the simulator's own.
    progress_timeout_s: float = PROGRESS_TIMEOUT_S
    blacklist_s: float = BLACKLIST_S
    blacklist_radius_m: float = BLACKLIST_RADIUS_M
    #: Largest change of the linear and angular speed per second (inf: changes at once).
    max_linear_accel_m_s2: float = math.inf
    max_angular_accel_rad_s2: float = math.inf
    #: Planning around teammates: None, around the teammates it communicates with; else
    #: around those the laser sees within this range, metres, each closed as a disc of its
    #: footprint radius plus :attr:`peer_margin_m`.
    peer_obstacle_range_m: float | None = None
    peer_margin_m: float = 0.0
    #: Reach of the wall inflation of its planning grid, metres (None: the footprint radius
    #: plus the planner's clearance).
    inflation_radius_m: float | None = None
    #: Localisation by scan matching: the position and heading drift intensities
    #: (m/sqrt(s), rad/sqrt(s)) and the correction time (s) of its error (None: the robot
    #: does not localise by scan matching).
    scan_matching: tuple[float, float, float] | None = None
    #: The scan-matching error now, dx, dy (world frame, metres) and dyaw (radians): the
    #: estimated pose is the true pose displaced by it (zero at the start).
    match_error: tuple[float, float, float] = (0.0, 0.0, 0.0)

    @property
    def inflation_key(self) -> tuple[float, float]:
        """Key of :attr:`FleetState.inflation`: the radius and the clearance (metres) the
        walls of its planning grid are inflated by. An ``inflation_radius_m`` includes the
        footprint, so no clearance is added to it."""
        if self.inflation_radius_m is None:
            return (self.locomotion.footprint_radius_m, CLEARANCE_M)
        return (self.inflation_radius_m, 0.0)


def localisation_factors(rtype: RobotType) -> dict[str, Any]:
    """The :class:`RobotState` fields that robot type ``rtype``'s localisation sets: the error
    model of scan matching (docs/simulator.md, "Localisation by scan matching"), nothing for
    the other modes."""
    model = rtype.scan_matching_model
    if model is None:
        return {}
    return {
        "scan_matching": (
            model.drift_std_m_per_sqrt_s,
            model.drift_std_rad_per_sqrt_s,
            model.correction_time_s,
        )
    }


def navigation_factors(rtype: RobotType) -> dict[str, Any]:
    """The :class:`RobotState` fields that robot type ``rtype``'s navigation factors set
    (docs/simulator.md, "Navigation factors"): each factor it leaves out keeps the simulator's
    own value."""
    radius = rtype.locomotion.footprint_radius_m
    nav = rtype.navigation
    if nav is None:
        return {}
    inflation = nav.inflation_radius_m
    out: dict[str, Any] = {
        "inflation_radius_m": inflation,
        "peer_margin_m": radius + CLEARANCE_M if inflation is None else inflation,
    }
    if nav.progress_timeout_s is not None:
        out["progress_timeout_s"] = nav.progress_timeout_s
    if nav.blacklist_s is not None:
        out["blacklist_s"] = nav.blacklist_s
    if nav.blacklist_radius_m is not None:
        out["blacklist_radius_m"] = nav.blacklist_radius_m
    if nav.max_linear_accel_m_s2 is not None:
        out["max_linear_accel_m_s2"] = nav.max_linear_accel_m_s2
    if nav.max_angular_accel_rad_s2 is not None:
        out["max_angular_accel_rad_s2"] = nav.max_angular_accel_rad_s2
    if nav.peers_as_obstacles:
        reach = nav.obstacle_range_m
        out["peer_obstacle_range_m"] = rtype.laser.max_range_m if reach is None else reach
    return out


class FleetState:
    """The state every stage shares.

    Args:
        setup: the setup.
        grid: the ground-truth grid at the protocol's scoring resolution (its frame is every
            map's frame).
        explorable: bool mask of E on that grid.
        seed: seed of the random streams: :attr:`rng` for every draw of the simulator, and
            :attr:`match_rng` for the scan-matching errors (see
            :func:`~mrscore.sim.scan_matching.scan_matching_rng`).

    Raises:
        SimulationError: E does not match the grid or is empty, or the fleet has no start
            poses.
    """

    def __init__(
        self,
        setup: Setup,
        grid: OccupancyGrid,
        explorable: npt.NDArray[np.bool_],
        seed: int,
    ) -> None:
        self.setup = setup
        self.rng = np.random.default_rng(seed)
        self.res = setup.protocol.scoring_resolution_m
        self.origin = grid.origin
        self.shape: tuple[int, int] = (int(grid.data.shape[0]), int(grid.data.shape[1]))
        if explorable.shape != self.shape:
            raise SimulationError(
                problem(
                    setup.id,
                    "explorable region",
                    explorable.shape,
                    f"does not match the ground-truth grid {self.shape}",
                    "compute it on the grid at protocol.scoring_resolution_m",
                )
            )
        self.explorable = explorable.astype(np.uint8)
        self.explorable_cells = int(self.explorable.sum())
        if self.explorable_cells == 0:
            raise SimulationError(
                problem(
                    setup.id,
                    "environment",
                    None,
                    "the explorable region around the start poses is empty",
                    "check that the start poses lie in free space",
                )
            )
        #: Planning blocks: k x k map cells of block_m metres.
        self.k = block_size(self.res)
        self.block_m = self.k * self.res
        self.t = 0.0
        self.steps = 0
        self.events: list[RunEvent] = []
        self._build_robots()
        #: The stream of the scan-matching errors, only when a robot localises by scan
        #: matching: apart from :attr:`rng`, so that a fleet without such a robot draws
        #: exactly what it drew before the mode existed.
        self.match_rng: np.random.Generator | None = (
            scan_matching_rng(seed)
            if any(r.scan_matching is not None for r in self.robots)
            else None
        )
        n = len(self.robots)
        #: Who could send maps to whom at the last exchange.
        self.links = np.zeros((n, n), dtype=bool)
        #: ``heard[i, j]``: robot j's estimated pose (x, y, yaw) and the time, at the last
        #: exchange where i could hear j (NaN: never). Read by observers, not by the stages.
        self.heard = np.full((n, n, 4), np.nan)
        #: Set when a robot's path changes (the motion stage then re-packs the paths).
        self.paths_changed = True

    def _build_robots(self) -> None:
        try:
            starts = self.setup.start_poses()
        except ValueError as exc:
            raise SimulationError(
                problem(self.setup.id, "fleet.start", None, str(exc), "add start poses")
            ) from None
        self.robots: list[RobotState] = []
        # Every robot's map is a slice of one array, so that a group exchange is one pass.
        n = len(starts)
        self.maps = np.zeros((n, *self.shape), dtype=np.float32)
        self.first_known = np.full((n, *self.shape), np.nan, dtype=np.float32)
        #: Every robot's change log (:func:`mrscore.sim.mapping.new_change_log`): the cells
        #: of its map that became known or unknown since its group's last exchange; every
        #: writer of a map logs them.
        self.change_log, self.change_count = new_change_log(n)
        #: Every robot's own evidence, its scans and bumps only, for a merger with
        #: ``own_evidence`` (None otherwise; the exchange stage allocates it).
        self.own_maps: npt.NDArray[np.float32] | None = None
        for i, ((rid, rtype), pose) in enumerate(zip(self.setup.robots(), starts, strict=True)):
            logodds, first_known = self.maps[i], self.first_known[i]
            self.robots.append(
                RobotState(
                    rid=rid,
                    locomotion=rtype.locomotion,
                    laser=LaserModel.from_spec(rtype.laser, rtype.locomotion.footprint_radius_m),
                    perfect=rtype.localization == "perfect",
                    pos_std_m=rtype.odometry_noise.position_std_m,
                    rot_std_rad=rtype.odometry_noise.rotation_std_rad,
                    x=pose.x_m,
                    y=pose.y_m,
                    yaw=pose.yaw_rad,
                    ex=pose.x_m,
                    ey=pose.y_m,
                    eyaw=pose.yaw_rad,
                    logodds=logodds,
                    first_known=first_known,
                    **localisation_factors(rtype),
                    **navigation_factors(rtype),
                )
            )
        radii = {r.locomotion.footprint_radius_m for r in self.robots}
        #: Inflation offsets of the planning grid by (radius, clearance) in metres
        #: (:attr:`RobotState.inflation_key`), and footprint offsets (mapping) by footprint radius.
        self.inflation: dict[tuple[float, float], Offsets] = {
            key: inflation_offsets(key[0], self.res, key[1])
            for key in sorted({r.inflation_key for r in self.robots})
        }
        self.footprints: dict[float, Offsets] = {rad: disc_offsets(rad / self.res) for rad in radii}

    def note_links(self) -> None:
        """Record in :attr:`heard` the poses of the robots each robot hears now."""
        if not self.links.any():
            return
        poses = np.asarray([(r.ex, r.ey, r.eyaw, self.t) for r in self.robots])
        rows, cols = np.nonzero(self.links)
        self.heard[rows, cols] = poses[cols]

    def cell(self, x: float, y: float) -> tuple[int, int]:
        """(row, col) of the map cell containing the world point (may lie outside the map)."""
        return (
            math.floor((y - self.origin[1]) / self.res),
            math.floor((x - self.origin[0]) / self.res),
        )

    def event(self, kind: str, robot: str | None = None, **data: Any) -> None:
        """Record an event at the current time."""
        self.events.append(RunEvent(t_s=round(self.t, 6), kind=kind, robot=robot, data=data))

    def coverage(self) -> float:
        """Current coverage: the best robot's known share of the explorable region."""
        return max(r.known_e for r in self.robots) / self.explorable_cells


__all__ = [
    "BLACKLIST_RADIUS_M",
    "BLACKLIST_S",
    "DT_S",
    "PROGRESS_TIMEOUT_S",
    "FleetState",
    "Offsets",
    "RobotState",
    "localisation_factors",
    "navigation_factors",
]
