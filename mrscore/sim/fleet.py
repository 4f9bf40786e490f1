"""The fleet loop: every robot's stack stepped in simulated time, and :func:`simulate`.

One step is :data:`DT_S` seconds. In each step, in this order: scheduled events fire (doors,
moving obstacles); robots whose laser is due scan (ray tests at the true pose, mapping at the
estimated pose, see :meth:`FleetSimulation._scan_needed` for which scans are processed); maps
that finished their transfer are merged in and, every :data:`EXCHANGE_PERIOD_S`, linked robots
send their maps; the stop rule is checked; poses are sampled at the protocol's rate; robots
that need a goal plan; every robot moves.

Replanning is event-driven: a robot plans when it has no goal, reaches it, its goal block and
the blocks around it are no longer frontiers (checked after each map change), an obstacle
appears on the next stretch of its path, it has been blocked for :data:`BLOCKED_REPLAN_S`, or
it did not move :data:`PROGRESS_DISTANCE_M` in :data:`PROGRESS_TIMEOUT_S` (the goal is then
avoided for :data:`BLACKLIST_S`, as is a goal reached while still a frontier).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from importlib.metadata import PackageNotFoundError, version
from typing import Any, Literal, Protocol

import numba
import numpy as np
import numpy.typing as npt
from shapely.geometry import Polygon

from mrscore.errors import SimulationError, problem
from mrscore.maps.grid import OCCUPIED, OccupancyGrid
from mrscore.runlog.model import MERGED, InMemoryMaps, MapSnapshot, RunEvent, RunLog
from mrscore.sim.comms import link_matrix, transfer_delay_s
from mrscore.sim.explorers import Explorer, FrontierView, PeerInfo, create_explorer
from mrscore.sim.frontiers import MIN_FRONTIER_CELLS, block_is_frontier
from mrscore.sim.lidar import LaserModel, rays
from mrscore.sim.mapping import (
    L_CLAMP,
    L_FREE_MAX,
    L_OCC_MIN,
    adopt,
    adopt_merge,
    clear_disc,
    map_scans,
    merge_group,
    to_occupancy_grid,
)
from mrscore.sim.mergers import GreedyMerger, Merger, ProbabilisticMerger, create_merger
from mrscore.sim.motion import FREE, NO_PATH, WALL, move_fleet
from mrscore.sim.planning import (
    CLOSED,
    PlanningState,
    block_size,
    disc_offsets,
    inflation_offsets,
    path_blocked,
)
from mrscore.sim.raycast import BUCKET_M, EdgeIndex, polygon_edges
from mrscore.sim.world import World
from mrscore.spec.runlog import AlgorithmInfo, RunMeta, RunStatus
from mrscore.spec.setup import DoorEvent, Locomotion, MovingObstacle, Setup
from mrscore.trajectories.trajectory import PoseSource, Trajectory

LaserBackend = Literal["pybullet", "compiled"]

#: Simulation step, seconds. Lasers faster than 1 / DT_S scan once per step.
DT_S = 0.1
#: Scans from an unchanged pose after which further ones are not processed.
STATIC_SCANS = 4
STATIC_RESCAN_S = 1.0
#: Motion after which the mapper processes the next scan (gmapping's linearUpdate and
#: angularUpdate; gmapping's defaults are 1.0 m and 0.5 rad).
MAP_UPDATE_M = 0.3
MAP_UPDATE_RAD = 0.3
#: Period of map exchanges between linked robots, seconds.
EXCHANGE_PERIOD_S = 1.0
#: A goal closer than this (metres, estimated pose) is reached.
GOAL_TOLERANCE_M = 0.6
#: Replan after being blocked by a contact this long, seconds.
BLOCKED_REPLAN_S = 2.0
#: Give up a goal after this long without moving PROGRESS_DISTANCE_M, seconds.
PROGRESS_TIMEOUT_S = 10.0
PROGRESS_DISTANCE_M = 0.5
#: A given-up goal (and targets within BLACKLIST_RADIUS_M of it) is avoided this long, seconds.
BLACKLIST_S = 30.0
BLACKLIST_RADIUS_M = 1.0
#: A robot without a reachable frontier asks its explorer again after this long, seconds.
IDLE_RETRY_S = 1.0
#: How many upcoming waypoints are checked for newly seen obstacles.
PATH_CHECK_WAYPOINTS = 10


#: Gap kept between a wall and the start of the laser's rays, metres.
CONTACT_MARGIN_M = 0.001


class GroundTruthLike(Protocol):
    """What the simulator needs from a ground truth (see :mod:`mrscore.maps.ground_truth`);
    an ``initially_open`` set of door ids and an ``is_raster`` flag are used when present."""

    @property
    def static(self) -> Sequence[Polygon]: ...

    @property
    def doors(self) -> dict[str, Polygon]: ...

    def grid(self, resolution_m: float, open_doors: frozenset[str] = ...) -> OccupancyGrid: ...


@dataclass
class _Robot:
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
    progress_xy: tuple[float, float] = (0.0, 0.0)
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


@dataclass
class _Pending:
    apply_s: float
    sent_s: float
    robot: int
    payload: npt.NDArray[np.float32]
    senders: tuple[str, ...]


def _software() -> dict[str, str]:
    out: dict[str, str] = {}
    for name in ("mrscore", "pybullet", "numpy", "numba"):
        try:
            out[name] = version(name)
        except PackageNotFoundError:
            out[name] = "unknown"
    return out


def _moving_position(ob: MovingObstacle, t_s: float) -> tuple[float, float]:
    pts = np.asarray((*ob.waypoints, ob.waypoints[0]), dtype=np.float64)
    seg = np.hypot(*np.diff(pts, axis=0).T)
    total = float(seg.sum())
    if total <= 0.0 or t_s <= ob.start_s:
        return float(pts[0, 0]), float(pts[0, 1])
    s = (ob.speed_m_s * (t_s - ob.start_s)) % total
    i = int(np.searchsorted(np.cumsum(seg), s, side="right"))
    i = min(i, len(seg) - 1)
    before = float(np.cumsum(seg)[i] - seg[i])
    f = (s - before) / seg[i] if seg[i] > 0 else 0.0
    p = pts[i] + f * (pts[i + 1] - pts[i])
    return float(p[0]), float(p[1])


_NO_MOVING = np.zeros((0, 3))


class _ScanConstants:
    """Every robot's laser and footprint as arrays, for mapping several scans at once."""

    def __init__(
        self,
        robots: Sequence[_Robot],
        footprints: dict[float, tuple[npt.NDArray[np.int64], npt.NDArray[np.int64]]],
    ) -> None:
        lasers = [r.laser for r in robots]
        self.beams = np.asarray([las.angles_rad.shape[0] for las in lasers], dtype=np.int64)
        self.start_m = np.asarray([las.start_m for las in lasers], dtype=np.float64)
        self.min_m = np.asarray([las.min_range_m for las in lasers], dtype=np.float64)
        self.max_m = np.asarray([las.max_range_m for las in lasers], dtype=np.float64)
        self.height_m = np.asarray([las.height_m for las in lasers], dtype=np.float64)
        self.noise_std_m = np.asarray([las.noise_std_m for las in lasers], dtype=np.float64)
        self._angles = [las.angles_rad for las in lasers]
        same = all(np.array_equal(a, self._angles[0]) for a in self._angles)
        self._uniform_angles: npt.NDArray[np.float64] | None = self._angles[0] if same else None
        self._fp = [footprints[r.locomotion.footprint_radius_m] for r in robots]
        radii = {r.locomotion.footprint_radius_m for r in robots}
        self._uniform_fp = self._fp[0] if len(radii) == 1 else None

    def angles(self, due: Sequence[int]) -> npt.NDArray[np.float64]:
        """The beam angles of the scans of robots ``due``, concatenated."""
        if self._uniform_angles is not None:
            return np.tile(self._uniform_angles, len(due))
        return np.concatenate([self._angles[i] for i in due])

    def footprints(
        self, due: Sequence[int]
    ) -> tuple[npt.NDArray[np.int64], npt.NDArray[np.int64], npt.NDArray[np.int64]]:
        """Footprint offsets of robots ``due``, concatenated, and where each one starts."""
        if self._uniform_fp is not None:
            fr, fc = self._uniform_fp
            start = np.arange(len(due) + 1, dtype=np.int64) * fr.shape[0]
            return np.tile(fr, len(due)), np.tile(fc, len(due)), start
        parts = [self._fp[i] for i in due]
        start = np.zeros(len(due) + 1, dtype=np.int64)
        np.cumsum([f[0].shape[0] for f in parts], out=start[1:])
        return (
            np.concatenate([f[0] for f in parts]),
            np.concatenate([f[1] for f in parts]),
            start,
        )


class _MotionArrays:
    """The fleet's state as the arrays :func:`~mrscore.sim.motion.move_fleet` works on."""

    def __init__(self, robots: Sequence[_Robot]) -> None:
        n = len(robots)
        self.pose = np.zeros((n, 3))
        self.est = np.zeros((n, 3))
        self.path_index = np.zeros(n, dtype=np.int64)
        self.v_max = np.asarray([r.locomotion.max_linear_speed_m_s for r in robots], dtype=float)
        self.w_max = np.asarray([r.locomotion.max_angular_speed_rad_s for r in robots], dtype=float)
        self.holonomic = np.asarray([r.locomotion.model == "holonomic" for r in robots])
        self.radii = np.asarray([r.locomotion.footprint_radius_m for r in robots], dtype=float)
        # The body must stay off the walls, and so must the laser's ray starts (just outside
        # the body): a ray starting inside a wall would see through it.
        self.keep = np.asarray(
            [
                max(r.locomotion.footprint_radius_m, r.laser.start_m) + CONTACT_MARGIN_M
                for r in robots
            ],
            dtype=float,
        )
        self.perfect = np.asarray([r.perfect for r in robots])
        self.pos_std = np.asarray([r.pos_std_m for r in robots], dtype=float)
        self.rot_std = np.asarray([r.rot_std_rad for r in robots], dtype=float)
        self.paths = np.zeros((0, 2))
        self.path_start = np.zeros(n + 1, dtype=np.int64)

    def set_paths(self, paths: Sequence[npt.NDArray[np.float64]]) -> None:
        self.path_start[1:] = np.cumsum([p.shape[0] for p in paths])
        self.paths = np.ascontiguousarray(np.concatenate([p.reshape(-1, 2) for p in paths]))


class FleetSimulation:
    """One run of a setup: the world, every robot's stack and the records.

    Args:
        setup: the setup.
        ground_truth: its ground truth (exact geometry with doors).
        explorable: bool mask of the explorable region E on the ground-truth grid at the
            protocol's scoring resolution.
        explorer, merger: the strategies.
        seed: seed of every random draw (laser and odometry noise).

    Use :meth:`run` to simulate to the end and get the :class:`RunLog`; :meth:`step` advances
    one step and returns True when the run is over.
    """

    def __init__(
        self,
        setup: Setup,
        ground_truth: GroundTruthLike,
        explorable: npt.NDArray[np.bool_],
        explorer: Explorer,
        merger: Merger,
        seed: int,
        *,
        explorer_name: str = "",
        merger_name: str = "",
        run_index: int = 0,
        setup_hash: str = "",
        laser_backend: LaserBackend = "pybullet",
    ) -> None:
        if laser_backend not in ("pybullet", "compiled"):
            raise SimulationError(
                problem(
                    None,
                    "laser_backend",
                    laser_backend,
                    "is not a laser backend",
                    "use 'pybullet' or 'compiled'",
                )
            )
        self.laser_backend = laser_backend
        self.setup = setup
        self.gt = ground_truth
        self.explorer = explorer
        self.merger = merger
        self.seed = seed
        self.run_index = run_index
        self.explorer_name = explorer_name
        self.merger_name = merger_name
        self.setup_hash = setup_hash
        self.rng = np.random.default_rng(seed)
        proto = setup.protocol
        self.res = proto.scoring_resolution_m
        self.open_doors: set[str] = self._initial_open_doors()
        grid = ground_truth.grid(self.res, open_doors=frozenset(self.open_doors))
        self.origin = grid.origin
        self.shape = grid.data.shape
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
        self._set_occupancy(grid)
        # Scan stamps shared by all robots: scan ids are unique across the fleet.
        self.stamp = np.zeros(self.shape, dtype=np.int32)
        self.scan_id = 0
        self.k = block_size(self.res)
        self.block_m = self.k * self.res
        self.t = 0.0
        self.steps = 0
        self.status: RunStatus | None = None
        self.error: str | None = None
        self.events: list[RunEvent] = []
        self.pending: list[_Pending] = []
        self.next_exchange_s = 0.0
        self.door_events = sorted(
            (e for e in setup.environment.events if isinstance(e, DoorEvent)), key=lambda e: e.t_s
        )
        self.door_cursor = 0
        self.door_t = -1.0
        self.moving = [e for e in setup.environment.events if isinstance(e, MovingObstacle)]
        self._build_robots()
        self._scan_consts = _ScanConstants(self.robots, self.footprints)
        self._motion: _MotionArrays | None = None
        self._is_robot_body: npt.NDArray[np.bool_] | None = None
        self._placed_xy = np.full((len(self.robots), 2), np.nan)
        self._paths_changed = True
        self.links = np.zeros((len(self.robots), len(self.robots)), dtype=bool)
        proto_rate = proto.sampling_rate_hz
        self.sample_period = 1.0 / proto_rate
        self.next_sample_s = 0.0
        cap = math.ceil(proto.timeout_s * proto_rate) + 4
        n = len(self.robots)
        self.sample_t = np.zeros(cap)
        self.sample_true = np.zeros((n, cap, 3))
        self.sample_est = np.zeros((n, cap, 3))
        self.samples = 0
        self.explorer.reset(seed)
        self._static_polygons = self._static_geometry()
        self.world = World(
            static=self._static_polygons,
            doors=dict(ground_truth.doors),
            obstacle_height_m=setup.environment.obstacle_height_m,
            robot_radii_m=[r.locomotion.footprint_radius_m for r in self.robots],
            robot_heights_m=[max(0.5, 2.0 * r.laser.height_m) for r in self.robots],
            moving_radii_m=[m.radius_m for m in self.moving],
            open_doors=self.open_doors,
        )
        # The exact outlines: the compiled laser casts on them and the motion model keeps every
        # robot's body (and the laser's ray starts) off them.
        self.edge_index: EdgeIndex | None = None
        try:
            self._build_edge_index()
        except BaseException:
            self.world.close()
            raise

    # ------------------------------------------------------------------ set-up

    def _initial_open_doors(self) -> set[str]:
        return set(getattr(self.gt, "initially_open", frozenset()))

    def _static_geometry(self) -> list[Polygon]:
        static = getattr(self.gt, "static", None)
        if static is not None and not getattr(self.gt, "is_raster", False):
            return list(static)
        # A raster ground truth: every row run of OCCUPIED cells becomes a rectangle.
        grid = self.gt.grid(self.res, open_doors=frozenset(self.gt.doors))
        occ = grid.data >= OCCUPIED
        ox, oy = self.origin[0], self.origin[1]
        out: list[Polygon] = []
        for r in range(occ.shape[0]):
            row = np.concatenate([[False], occ[r], [False]])
            edges = np.flatnonzero(row[1:] != row[:-1])
            for a, b in zip(edges[::2], edges[1::2], strict=True):
                x0, x1 = ox + a * self.res, ox + b * self.res
                y0, y1 = oy + r * self.res, oy + (r + 1) * self.res
                out.append(Polygon([(x0, y0), (x1, y0), (x1, y1), (x0, y1)]))
        return out

    def _build_edge_index(self) -> None:
        e = self.setup.environment.extent
        polys = list(self._static_polygons) + [
            p for d, p in self.gt.doors.items() if d not in self.open_doors
        ]
        self.edge_index = EdgeIndex(
            polygon_edges(polys), (e.x_min_m, e.y_min_m, e.x_max_m, e.y_max_m)
        )

    def _set_occupancy(self, grid: OccupancyGrid) -> None:
        self.occupied = (grid.data >= OCCUPIED).astype(np.uint8)

    def _build_robots(self) -> None:
        try:
            starts = self.setup.start_poses()
        except ValueError as exc:
            raise SimulationError(
                problem(self.setup.id, "fleet.start", None, str(exc), "add start poses")
            ) from None
        self.robots: list[_Robot] = []
        # Every robot's map is a slice of one array, so that a group exchange is one pass.
        n = len(starts)
        self.maps = np.zeros((n, *self.shape), dtype=np.float32)
        self.first_known = np.full((n, *self.shape), np.nan, dtype=np.float32)
        for i, ((rid, rtype), pose) in enumerate(zip(self.setup.robots(), starts, strict=True)):
            logodds, first_known = self.maps[i], self.first_known[i]
            self.robots.append(
                _Robot(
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
                )
            )
        radii = {r.locomotion.footprint_radius_m for r in self.robots}
        self.inflation = {rad: inflation_offsets(rad, self.res) for rad in radii}
        self.footprints = {rad: disc_offsets(rad / self.res) for rad in radii}

    # ------------------------------------------------------------------ helpers

    def _cell(self, x: float, y: float) -> tuple[int, int]:
        return (
            math.floor((y - self.origin[1]) / self.res),
            math.floor((x - self.origin[0]) / self.res),
        )

    def _clearance(self, x: float, y: float, reach_m: float) -> float:
        """Metres from (x, y) to the nearest edge of the exact static geometry and closed
        doors (at most ``reach_m``)."""
        assert self.edge_index is not None  # built with the world
        return self.edge_index.distance(x, y, reach_m)

    def _event(self, kind: str, robot: str | None = None, **data: Any) -> None:
        self.events.append(RunEvent(t_s=round(self.t, 6), kind=kind, robot=robot, data=data))

    # ------------------------------------------------------------------ the step

    def step(self) -> bool:
        """Advance one step of :data:`DT_S`; True when the run has ended."""
        if self.status is not None:
            return True
        proto = self.setup.protocol
        self._fire_events()
        self._scan()
        self._exchange()
        best = max(r.known_e for r in self.robots) / self.explorable_cells
        if best >= proto.target_explored_fraction:
            self.status = "completed"
        elif self.t >= proto.timeout_s - 1e-9:
            self.status = "timeout"
        if self.status is not None or self.t >= self.next_sample_s - 1e-9:
            self._sample()
        if self.status is not None:
            return True
        self._plan()
        self._move()
        self.steps += 1
        self.t = self.steps * DT_S
        return False

    def _fire_events(self) -> None:
        changed = False
        while (
            self.door_cursor < len(self.door_events)
            and self.door_events[self.door_cursor].t_s <= self.t + 1e-9
        ):
            ev = self.door_events[self.door_cursor]
            self.door_cursor += 1
            if ev.door not in self.gt.doors:
                raise SimulationError(
                    problem(
                        self.setup.id,
                        "environment.events.door",
                        ev.door,
                        "is not a door of the ground-truth geometry",
                        f"use one of {sorted(self.gt.doors)}",
                    )
                )
            is_open = ev.action == "open"
            if (ev.door in self.open_doors) == is_open:
                continue
            if is_open:
                self.open_doors.add(ev.door)
            else:
                self.open_doors.discard(ev.door)
            self.world.set_door(ev.door, is_open=is_open)
            if self.edge_index is not None:
                self._build_edge_index()
            self._event("door", None, door=ev.door, action=ev.action)
            self.door_t = self.t
            changed = True
        if changed:
            self._set_occupancy(self.gt.grid(self.res, open_doors=frozenset(self.open_doors)))
        if self.moving:
            self.moving_xy = np.asarray([_moving_position(m, self.t) for m in self.moving])
            self.world.place(self.world.moving_bodies, self.moving_xy)

    def _scan_needed(self, r: _Robot) -> bool:
        """Whether the mapper processes the scan ``r``'s laser takes now. As gmapping's
        ``linearUpdate``/``angularUpdate``, a scan is processed after the robot moved
        :data:`MAP_UPDATE_M` or turned :data:`MAP_UPDATE_RAD` since the last processed one;
        a robot standing still processes :data:`STATIC_SCANS` scans of its pose, then one every
        :data:`STATIC_RESCAN_S` (others may have moved); any scan is processed while doors
        change or obstacles move."""
        if r.scan_pose is None or r.force_scan or self.moving or self.door_t >= r.scan_t:
            return True
        x, y, yaw = r.scan_pose
        if (x, y, yaw) == (r.x, r.y, r.yaw):
            # Standing still (often waiting for another robot): look again now and then.
            return r.same_pose_scans < STATIC_SCANS or self.t - r.scan_t >= STATIC_RESCAN_S
        turn = abs(math.atan2(math.sin(r.yaw - yaw), math.cos(r.yaw - yaw)))
        return math.hypot(r.x - x, r.y - y) >= MAP_UPDATE_M or turn >= MAP_UPDATE_RAD

    def _scan(self) -> None:
        due: list[int] = []
        for i, r in enumerate(self.robots):
            if self.t < r.next_scan_s - 1e-9:
                continue
            r.next_scan_s += r.laser.period_s
            if r.next_scan_s <= self.t:
                r.next_scan_s = self.t + r.laser.period_s
            if self._scan_needed(r):
                due.append(i)
        if not due:
            return
        robots = self.robots
        xy = np.asarray([[r.x, r.y] for r in robots])
        # Only the robots that moved since their bodies were last placed.
        moved = np.flatnonzero((xy != self._placed_xy).any(axis=1))
        if moved.size:
            self.world.place([self.world.robot_bodies[j] for j in moved], xy[moved])
            self._placed_xy[moved] = xy[moved]
        sc = self._scan_consts
        d = np.asarray(due, dtype=np.int64)
        counts = sc.beams[d]
        beam_start = np.zeros(len(due) + 1, dtype=np.int64)
        np.cumsum(counts, out=beam_start[1:])
        angles = sc.angles(due)
        pose = np.asarray([(robots[i].x, robots[i].y, robots[i].yaw) for i in due])
        # Rays at the true poses.
        start_m, max_m = sc.start_m[d], sc.max_m[d]
        ray_from, ray_to = rays(
            np.repeat(pose[:, 0], counts),
            np.repeat(pose[:, 1], counts),
            np.repeat(pose[:, 2], counts) + angles,
            np.repeat(start_m, counts),
            np.repeat(max_m, counts),
            np.repeat(sc.height_m[d], counts),
        )
        if self.laser_backend == "compiled":
            assert self.edge_index is not None
            circles = [(o.x, o.y, o.locomotion.footprint_radius_m) for o in robots]
            circles += [
                (float(mx), float(my), m.radius_m)
                for m, (mx, my) in zip(self.moving, getattr(self, "moving_xy", []), strict=False)
            ]
            frac, what = self.edge_index.cast(ray_from, ray_to, np.asarray(circles))
            teammate = (what >= 0) & (what < len(robots))
        else:
            frac, body = self.world.cast(ray_from, ray_to)
            if self._is_robot_body is None:
                ids = np.asarray(self.world.robot_bodies, dtype=np.int64)
                self._is_robot_body = np.zeros(int(ids.max(initial=0)) + 2, dtype=bool)
                self._is_robot_body[ids] = True
            # Body ids beyond the table (or -1, no hit) are not robots.
            table = self._is_robot_body
            teammate = table[np.clip(body, -1, table.shape[0] - 1)]
        # Range noise: one draw per beam of every noisy laser, in the order of the scans.
        noise = np.zeros(frac.shape[0])
        std = np.repeat(sc.noise_std_m[d], counts)
        sel = std > 0
        if sel.any():
            noise[sel] = std[sel] * self.rng.standard_normal(int(sel.sum()))
        # Mapping uses the robot's own pose estimate: drift shows in the map.
        est = np.asarray([(robots[i].ex, robots[i].ey, robots[i].eyaw) for i in due])
        ea = np.repeat(est[:, 2], counts) + angles
        ox, oy = self.origin[0], self.origin[1]
        fp_r, fp_c, fp_start = sc.footprints(due)
        gained = map_scans(
            self.maps,
            self.first_known,
            self.explorable,
            self.stamp,
            self.scan_id,
            d,
            beam_start,
            (est[:, 0] - ox) / self.res,
            (est[:, 1] - oy) / self.res,
            np.cos(ea),
            np.sin(ea),
            frac,
            noise,
            teammate,
            start_m,
            sc.min_m[d],
            max_m,
            self.res,
            fp_r,
            fp_c,
            fp_start,
            self.t,
        )
        self.scan_id += len(due)
        for q, i in enumerate(due):
            r = robots[i]
            r.known_e += int(gained[q])
            r.map_changed = True
            r.force_scan = False
            here = (r.x, r.y, r.yaw)
            r.same_pose_scans = r.same_pose_scans + 1 if here == r.scan_pose else 1
            r.scan_pose = here
            r.scan_t = self.t

    # ------------------------------------------------------------------ exchange

    def _exchange(self) -> None:
        comm = self.setup.fleet.communication
        n = len(self.robots)
        if self.pending:
            keep: list[_Pending] = []
            for p in self.pending:
                if p.apply_s <= self.t + 1e-9:
                    self._apply(p)
                else:
                    keep.append(p)
            self.pending = keep
        if n < 2 or self.t < self.next_exchange_s - 1e-9:
            return
        self.next_exchange_s += EXCHANGE_PERIOD_S
        xy = np.asarray([[r.x, r.y] for r in self.robots])
        self.links = link_matrix(comm, xy, self.occupied, self.origin[:2], self.res)
        ncomp, labels = _components(self.links)
        cells = self.shape[0] * self.shape[1]
        for comp in range(ncomp):
            members = [int(i) for i in np.flatnonzero(labels == comp)]
            if len(members) < 2:
                continue
            sub = self.links[np.ix_(members, members)]
            maps = [self.robots[i].logodds for i in members]
            if bool(sub.sum() == len(members) * (len(members) - 1)):
                if type(self.merger) in (GreedyMerger, ProbabilisticMerger) and (
                    transfer_delay_s(comm, len(members) - 1, cells) <= 1e-9
                ):
                    # Everyone hears everyone at once: the built-in mergers in one pass.
                    deltas, firsts = merge_group(
                        self.maps,
                        self.first_known,
                        self.explorable,
                        np.asarray(members, dtype=np.int64),
                        self.t,
                        type(self.merger) is ProbabilisticMerger,
                    )
                    for q, i in enumerate(members):
                        src = tuple(self.robots[j].rid for j in members if j != i)
                        self._adopted(self.robots[i], int(deltas[q]), int(firsts[q]), src, self.t)
                    continue
                if getattr(self.merger, "idempotent", False):
                    # One combination for the whole group; own cells come back unchanged.
                    everything = self.merger.combine(maps)
                    payloads = [everything] * len(members)
                elif hasattr(self.merger, "combine_others"):
                    payloads = list(self.merger.combine_others(maps))
                else:
                    payloads = _leave_one_out(self.merger, maps)
                senders = [tuple(self.robots[j].rid for j in members if j != i) for i in members]
            else:
                payloads = []
                senders = []
                for i in members:
                    nb = [j for j in members if self.links[i, j]]
                    payloads.append(self.merger.combine([self.robots[j].logodds for j in nb]))
                    senders.append(tuple(self.robots[j].rid for j in nb))
            for i, payload, src in zip(members, payloads, senders, strict=True):
                delay = transfer_delay_s(comm, len(src), cells)
                p = _Pending(self.t + delay, self.t, i, payload, src)
                if delay <= 1e-9:
                    self._apply(p)
                else:
                    self.pending.append(p)

    def _apply(self, p: _Pending) -> None:
        r = self.robots[p.robot]
        if type(self.merger) in (GreedyMerger, ProbabilisticMerger):
            # The built-in mergers, fused with the adoption in one compiled pass.
            delta_e, newly_all = adopt_merge(
                r.logodds,
                r.first_known,
                self.explorable,
                p.payload,
                self.t,
                type(self.merger) is ProbabilisticMerger,
            )
        else:
            fused = self.merger.fuse(r.logodds, p.payload)
            delta_e, newly_all = adopt(
                r.logodds, r.first_known, self.explorable, fused.astype(np.float32), self.t
            )
        self._adopted(r, delta_e, newly_all, p.senders, p.sent_s)

    def _adopted(
        self, r: _Robot, delta_e: int, newly_all: int, senders: tuple[str, ...], sent_s: float
    ) -> None:
        """What follows the adoption of a received map: counts, the footprint, the event."""
        r.known_e += delta_e
        ox, oy = self.origin[0], self.origin[1]
        r.known_e += clear_disc(
            r.logodds,
            r.first_known,
            self.explorable,
            (r.ex - ox) / self.res,
            (r.ey - oy) / self.res,
            *self.footprints[r.locomotion.footprint_radius_m],
            self.t,
        )
        r.map_changed = True
        if newly_all:
            self._event(
                "exchange",
                r.rid,
                senders=list(senders),
                sent_s=round(sent_s, 6),
                delay_s=round(self.t - sent_s, 6),
                new_cells=int(newly_all),
            )

    # ------------------------------------------------------------------ planning

    def _plan(self) -> None:
        for i, r in enumerate(self.robots):
            if r.goal_xy is not None and not r.replan:
                nc = -(-self.shape[1] // self.k)
                if math.hypot(r.goal_xy[0] - r.ex, r.goal_xy[1] - r.ey) < GOAL_TOLERANCE_M:
                    if r.scan_pose != (r.x, r.y, r.yaw):
                        # Judge the goal on a scan taken here: process the next one.
                        r.force_scan = True
                        continue
                    r.replan = True
                    if r.goal_block is not None and block_is_frontier(
                        r.logodds, self.k, r.goal_block // nc, r.goal_block % nc
                    ):
                        # Reached but still a frontier: its unknown cells cannot be seen from
                        # here (e.g. the inside of a wall), so do not come back at once.
                        r.blacklist.append((r.goal_xy[0], r.goal_xy[1], self.t + BLACKLIST_S))
                elif (
                    r.map_changed
                    and r.goal_block is not None
                    and (
                        not self._frontier_near(r, r.goal_block // nc, r.goal_block % nc)
                        or self._path_blocked(r)
                    )
                ):
                    r.replan = True
                if r.goal_xy is not None and self.t - r.progress_t > PROGRESS_TIMEOUT_S:
                    r.progress_t = self.t
                    r.blacklist.append((r.goal_xy[0], r.goal_xy[1], self.t + BLACKLIST_S))
                    self._event("goal_abandoned", r.rid, x_m=r.goal_xy[0], y_m=r.goal_xy[1])
                    r.replan = True
                if r.blocked_since is not None and self.t - r.blocked_since > BLOCKED_REPLAN_S:
                    r.replan = True
                    r.blocked_since = self.t
            r.map_changed = False
            if r.goal_xy is None and self.t >= r.idle_until:
                r.replan = True
            if r.replan:
                self._replan(i, r)

    def _frontier_near(self, r: _Robot, br: int, bc: int) -> bool:
        """True while the goal block or one of its 8 neighbours is still a frontier: a goal
        that merely shifts by a block as the map grows is kept, saving a replan per scan."""
        nr, nc = -(-self.shape[0] // self.k), -(-self.shape[1] // self.k)
        for dr in (0, -1, 1):
            for dc in (0, -1, 1):
                if (
                    0 <= br + dr < nr
                    and 0 <= bc + dc < nc
                    and block_is_frontier(r.logodds, self.k, br + dr, bc + dc)
                ):
                    return True
        return False

    def _path_blocked(self, r: _Robot) -> bool:
        return bool(
            path_blocked(
                r.logodds,
                r.path,
                r.path_index,
                PATH_CHECK_WAYPOINTS,
                self.origin[0],
                self.origin[1],
                self.res,
            )
        )

    def _replan(self, i: int, r: _Robot) -> None:
        r.replan = False
        if r.planning is None:
            offr, offc = self.inflation[r.locomotion.footprint_radius_m]
            r.planning = PlanningState(
                self.shape, self.k, offr, offc, self.res, (self.origin[0], self.origin[1])
            )
        codes, anchors_m, clear, counts = r.planning.update(r.logodds)
        trav = codes.copy()
        # Teammates are not in the maps, but their positions are shared: plan around the ones
        # it can communicate with (its own block stays open).
        nr, nc = trav.shape
        for j in np.flatnonzero(self.links[i]):
            o = self.robots[j]
            br = math.floor((o.ey - self.origin[1]) / self.block_m)
            bc = math.floor((o.ex - self.origin[0]) / self.block_m)
            trav[max(0, br - 1) : br + 2, max(0, bc - 1) : bc + 2] = CLOSED
        # Goals only where the block centre is clear of walls: a frontier hugging a wall is
        # mostly the wall's unseen inside, and chasing those costs long detours; passages
        # narrower than a block still plan through their anchors.
        goal_mask = (counts >= MIN_FRONTIER_CELLS) & (trav > 0) & (clear > 0)
        r.blacklist = [b for b in r.blacklist if b[2] > self.t]
        if r.blacklist:
            nr, nc = goal_mask.shape
            cy = self.origin[1] + (np.arange(nr) + 0.5) * self.block_m
            cx = self.origin[0] + (np.arange(nc) + 0.5) * self.block_m
            for bx, by, _ in r.blacklist:
                near = (cy[:, None] - by) ** 2 + (cx[None, :] - bx) ** 2
                goal_mask &= near > BLACKLIST_RADIUS_M**2
        blocks = np.flatnonzero(goal_mask.ravel()).astype(np.int64)
        peers = {
            self.robots[j].rid: PeerInfo(
                (self.robots[j].ex, self.robots[j].ey), self.robots[j].goal_xy
            )
            for j in np.flatnonzero(self.links[i])
        }
        view = FrontierView(
            r.rid,
            self.t,
            (r.ex, r.ey),
            trav,
            blocks,
            self.block_m,
            (self.origin[0], self.origin[1]),
            peers,
            r.laser.max_range_m,
            anchors_xy_m=anchors_m,
        )
        choice = self.explorer.choose(view) if len(view) else None
        had_goal = r.goal_xy is not None
        if choice is None:
            if r.goal_xy is not None:
                self._event("idle", r.rid)
            r.goal_xy = None
            r.goal_block = None
            r.path = np.zeros((0, 2))
            self._paths_changed = True
            r.idle_until = self.t + IDLE_RETRY_S
            return
        r.goal_block = int(blocks[choice])
        gx, gy = view.frontier_xy_m[choice]
        r.goal_xy = (float(gx), float(gy))
        r.path = view.path_to(choice)
        self._paths_changed = True
        r.path_index = 0
        if not had_goal:
            r.progress_xy = (r.x, r.y)
            r.progress_t = self.t
        self._event("goal", r.rid, x_m=round(float(gx), 3), y_m=round(float(gy), 3))

    # ------------------------------------------------------------------ motion

    def _move(self) -> None:
        robots = self.robots
        n = len(robots)
        if self._motion is None:
            self._motion = _MotionArrays(robots)
        m = self._motion
        if self._paths_changed:
            self._paths_changed = False
            m.set_paths([r.path for r in robots])
        for i, r in enumerate(robots):
            m.pose[i] = (r.x, r.y, r.yaw)
            m.est[i] = (r.ex, r.ey, r.eyaw)
            m.path_index[i] = r.path_index
            if r.path.shape[0] and (
                math.hypot(r.x - r.progress_xy[0], r.y - r.progress_xy[1]) > PROGRESS_DISTANCE_M
            ):
                r.progress_xy = (r.x, r.y)
                r.progress_t = self.t
        noise = self.rng.standard_normal((3, n))
        moving = _NO_MOVING
        if self.moving:
            radii = [ob.radius_m for ob in self.moving]
            moving = np.column_stack([self.moving_xy, radii]).astype(np.float64)
        ei = self.edge_index
        assert ei is not None  # built with the world
        touched, bump_dir, robot_hits, moving_hits = move_fleet(
            DT_S, m.paths, m.path_start, m.path_index, m.pose, m.est,
            m.v_max, m.w_max, m.holonomic, m.radii, m.keep, m.perfect, m.pos_std, m.rot_std,
            noise, moving, ei.edges, ei.start, ei.index, ei.origin[0], ei.origin[1], BUCKET_M,
            ei.rows, ei.cols,
        )  # fmt: skip
        for i, r in enumerate(robots):
            code = int(touched[i])
            if code == NO_PATH:
                r.blocked_since = None
            elif code == FREE:
                r.blocked_since = None
                r.contacts = set()
            else:
                hit: set[str] = {robots[j].rid for j in np.flatnonzero(robot_hits[i])}
                hit |= {self.moving[j].name for j in np.flatnonzero(moving_hits[i])}
                if code & WALL:
                    hit.add("wall")
                if r.blocked_since is None:
                    r.blocked_since = self.t
                for what in hit - r.contacts:
                    self._event("collision", r.rid, **{"with": what})
                if code & WALL:
                    self._bump(r, float(bump_dir[i]))
                r.contacts = hit
            x, y, yaw = m.pose[i]
            r.x, r.y, r.yaw = float(x), float(y), float(yaw)
            ex, ey, eyaw = m.est[i]
            r.ex, r.ey, r.eyaw = float(ex), float(ey), float(eyaw)
            r.path_index = int(m.path_index[i])

    def _bump(self, r: _Robot, rel_dir_rad: float) -> None:
        """A wall contact marks the cells in front of the bumper OCCUPIED in the robot's map
        (at its estimated pose): a map that shows a way through a wall it has only seen at a
        grazing angle is corrected where the robot actually touched it."""
        reach = r.locomotion.footprint_radius_m + 0.5 * self.res
        for da in (-0.5, 0.0, 0.5):
            a = r.eyaw + rel_dir_rad + da
            row, col = self._cell(r.ex + reach * math.cos(a), r.ey + reach * math.sin(a))
            if 0 <= row < self.shape[0] and 0 <= col < self.shape[1]:
                if r.logodds[row, col] < L_OCC_MIN:
                    if r.logodds[row, col] > L_FREE_MAX:
                        r.known_e += int(self.explorable[row, col])
                    if math.isnan(r.first_known[row, col]):
                        r.first_known[row, col] = self.t
                r.logodds[row, col] = L_CLAMP
        r.map_changed = True

    # ------------------------------------------------------------------ records

    def _sample(self) -> None:
        k = self.samples
        if k > 0 and self.sample_t[k - 1] >= self.t - 1e-9:
            return
        if k >= self.sample_t.shape[0]:
            return
        self.sample_t[k] = self.t
        for i, r in enumerate(self.robots):
            self.sample_true[i, k] = (r.x, r.y, r.yaw)
            self.sample_est[i, k] = (r.ex, r.ey, r.eyaw)
        self.samples += 1
        while self.next_sample_s <= self.t + 1e-9:
            self.next_sample_s += self.sample_period

    def coverage(self) -> float:
        """Current coverage: the best robot's known share of the explorable region."""
        return max(r.known_e for r in self.robots) / self.explorable_cells

    def run(
        self,
        progress: Callable[[float], None] | None = None,
        max_wall_s: float | None = None,
    ) -> RunLog:
        """Simulate to the end (target coverage, timeout or ``max_wall_s`` of wall-clock time)
        and return the RunLog. ``progress`` receives the simulated fraction of the timeout done.
        The physics client is disconnected in every case."""
        wall0 = time.perf_counter()
        timeout = self.setup.protocol.timeout_s
        last_report = -1.0
        try:
            while not self.step():
                if progress is not None and self.t - last_report >= 1.0:
                    last_report = self.t
                    progress(min(1.0, self.t / timeout))
                if (
                    max_wall_s is not None
                    and self.steps % 10 == 0
                    and time.perf_counter() - wall0 > max_wall_s
                ):
                    self.status = "failed"
                    self.error = (
                        f"wall-clock limit of {max_wall_s} s reached at simulated "
                        f"t = {self.t:.1f} s"
                    )
                    self._sample()
                    break
        finally:
            self.world.close()
        if progress is not None:
            progress(1.0)
        return self._runlog(time.perf_counter() - wall0)

    def _runlog(self, wall_s: float) -> RunLog:
        k = self.samples
        t = self.sample_t[:k].copy()
        trajectories: dict[str, dict[PoseSource, Trajectory]] = {}
        for i, r in enumerate(self.robots):
            gt = self.sample_true[i, :k]
            es = self.sample_est[i, :k]
            trajectories[r.rid] = {
                "ground_truth": Trajectory(t, gt[:, :2].copy(), gt[:, 2].copy(), "ground_truth"),
                "estimate": Trajectory(t.copy(), es[:, :2].copy(), es[:, 2].copy(), "estimate"),
            }
        snaps = [
            MapSnapshot(
                self.t, r.rid, to_occupancy_grid(r.logodds, self.res, self.origin), r.first_known
            )
            for r in self.robots
        ]
        maps = [r.logodds for r in self.robots]
        merged = (
            maps[0] if len(maps) == 1 else self.merger.fuse(maps[0], self.merger.combine(maps[1:]))
        )
        fk = self.robots[0].first_known.copy()
        for r in self.robots[1:]:
            np.fmin(fk, r.first_known, out=fk)
        snaps.append(
            MapSnapshot(
                self.t,
                MERGED,
                to_occupancy_grid(np.asarray(merged, dtype=np.float32), self.res, self.origin),
                fk,
            )
        )
        status: RunStatus = self.status if self.status is not None else "failed"
        run_id = (
            f"{self.setup.id.replace('/', '--')}--{self.explorer_name}-{self.merger_name}"
            f"--r{self.run_index}-s{self.seed}"
        )
        meta = RunMeta(
            run_id=run_id,
            setup_id=self.setup.id,
            setup_hash=self.setup_hash,
            algorithm=AlgorithmInfo(explorer=self.explorer_name, merger=self.merger_name),
            seed=self.seed,
            run_index=self.run_index,
            clock="simulation",
            status=status,
            error=self.error,
            robots=tuple(r.rid for r in self.robots),
            start_time_s=0.0,
            end_time_s=self.t,
            sim_time_s=self.t,
            wall_time_s=wall_s,
            software=_software(),
            notes={
                "simulator": {
                    "dt_s": DT_S,
                    "exchange_period_s": EXCHANGE_PERIOD_S,
                    "planning_cell_m": self.block_m,
                    "laser_backend": self.laser_backend,
                },
                "coverage": self.coverage(),
                "collisions": sum(1 for e in self.events if e.kind == "collision"),
            },
        )
        return RunLog(
            meta=meta, trajectories=trajectories, maps=InMemoryMaps(snaps), events=self.events
        )


@numba.njit(cache=True)
def _components(links: npt.NDArray[np.bool_]) -> tuple[int, npt.NDArray[np.int64]]:
    """Connected components of the (symmetric) link matrix: their number and every robot's
    label, labels numbered in the order of their lowest robot index."""
    n = links.shape[0]
    labels = np.full(n, -1, dtype=np.int64)
    queue = np.empty(n, dtype=np.int64)
    count = 0
    for s in range(n):
        if labels[s] >= 0:
            continue
        labels[s] = count
        head, tail = 0, 1
        queue[0] = s
        while head < tail:
            u = queue[head]
            head += 1
            for v in range(n):
                if (links[u, v] or links[v, u]) and labels[v] < 0:
                    labels[v] = count
                    queue[tail] = v
                    tail += 1
        count += 1
    return count, labels


def _leave_one_out(
    merger: Merger, maps: Sequence[npt.NDArray[np.float32]]
) -> list[npt.NDArray[np.float32]]:
    """For every map, the combination of all the others (prefix/suffix, 3n combines)."""
    n = len(maps)
    prefix: list[npt.NDArray[np.float32] | None] = [None] * (n + 1)
    suffix: list[npt.NDArray[np.float32] | None] = [None] * (n + 1)
    for i in range(n):
        prev = prefix[i]
        prefix[i + 1] = maps[i] if prev is None else merger.combine([prev, maps[i]])
    for i in range(n - 1, -1, -1):
        nxt = suffix[i + 1]
        suffix[i] = maps[i] if nxt is None else merger.combine([maps[i], nxt])
    out: list[npt.NDArray[np.float32]] = []
    for i in range(n):
        left, right = prefix[i], suffix[i + 1]
        parts = [m for m in (left, right) if m is not None]
        out.append(merger.combine(parts) if len(parts) > 1 else parts[0].copy())
    return out


def simulate(
    setup: Setup,
    *,
    explorer: str = "nearest_frontier",
    merger: str = "greedy",
    seed: int = 0,
    run_index: int = 0,
    progress: Callable[[float], None] | None = None,
    max_wall_s: float | None = None,
    laser_backend: LaserBackend = "pybullet",
) -> RunLog:
    """Run the reference simulator on ``setup`` and return the run's RunLog.

    The run ends when one robot's own map covers ``protocol.target_explored_fraction`` of the
    explorable region E (status ``completed``), at ``protocol.timeout_s`` of simulated time
    (``timeout``) or after ``max_wall_s`` seconds of wall-clock time (``failed``). The same
    seed gives identical arrays.

    Args:
        setup: the setup (its ground truth is loaded relative to ``setup.base_dir``).
        explorer, merger: registered names (see :func:`explorers`, :func:`mergers`).
        seed: seed of the laser and odometry noise.
        run_index: recorded in the RunLog's metadata.
        progress: called with the fraction of the timeout simulated so far.
        max_wall_s: wall-clock budget in seconds (None: unlimited).
        laser_backend: ``"pybullet"`` casts the beams with pybullet's batched ray tests (the
            reference); ``"compiled"`` with :mod:`mrscore.sim.raycast` on the same outlines
            (same ranges, robots as exact circles instead of 16-sided prisms, several times
            faster).

    Raises:
        SimulationError: unknown explorer or merger, or a setup the simulator cannot run.
        GroundTruthError: the ground truth cannot be loaded.
    """
    from mrscore.adapters.ground_truth import load_ground_truth
    from mrscore.maps.ground_truth import scoring_doors, start_cells
    from mrscore.maps.regions import explorable_region
    from mrscore.spec.hashing import setup_hash

    exp = create_explorer(explorer)
    mer = create_merger(merger)
    gt = load_ground_truth(setup)
    # The scorer's E: the doors the schedule opens within the protocol's time open.
    grid = gt.grid(setup.protocol.scoring_resolution_m, scoring_doors(setup, gt))
    region = explorable_region(
        grid.trinary(), start_cells(setup, grid), basis=setup.protocol.area_basis
    )
    sim = FleetSimulation(
        setup,
        gt,
        np.asarray(region, dtype=bool),
        exp,
        mer,
        seed,
        explorer_name=explorer,
        merger_name=merger,
        run_index=run_index,
        setup_hash=setup_hash(setup),
        laser_backend=laser_backend,
    )
    return sim.run(progress=progress, max_wall_s=max_wall_s)


__all__ = [
    "DT_S",
    "EXCHANGE_PERIOD_S",
    "FleetSimulation",
    "GroundTruthLike",
    "LaserBackend",
    "simulate",
]
