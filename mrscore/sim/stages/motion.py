"""The motion stage: every robot follows its path for one step, and contacts are recorded.

The compiled kernel :func:`mrscore.sim.motion.move_fleet` moves the whole fleet (path
following, contacts with walls, robots and moving obstacles, the scan-matching errors, odometry
noise and dead reckoning); this stage packs the fleet's state into its arrays, draws the step's
odometry noise (and, when a robot localises by scan matching, its errors' draws from their own
stream, :attr:`~mrscore.sim.stages.state.FleetState.match_rng`), and turns what it reports into
events (a ``collision`` for every new contact), blocked timers and bumper marks in the robot's
map (:meth:`mrscore.sim.stages.mapping.MappingStage.bump`).
A robot's progress towards its goal is sampled here for the planning stage's progress rule.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import numpy.typing as npt

from mrscore.sim.motion import FREE, NO_PATH, WALL, move_fleet
from mrscore.sim.raycast import BUCKET_M
from mrscore.sim.stages.mapping import MappingStage
from mrscore.sim.stages.planning import PROGRESS_DISTANCE_M, path_left
from mrscore.sim.stages.state import DT_S, FleetState, RobotState
from mrscore.sim.stages.world import WorldStage

#: Gap kept between a wall and the start of the laser's rays, metres.
CONTACT_MARGIN_M = 0.001

_NO_MOVING = np.zeros((0, 3))
#: The scan-matching draws of a step when no robot localises by scan matching (none are read).
_NO_MATCH_NOISE = np.zeros((3, 0))


class MotionArrays:
    """The fleet's state as the arrays :func:`~mrscore.sim.motion.move_fleet` works on."""

    def __init__(self, robots: Sequence[RobotState]) -> None:
        n = len(robots)
        self.pose = np.zeros((n, 3))
        self.est = np.zeros((n, 3))
        self.path_index = np.zeros(n, dtype=np.int64)
        self.v_max = np.asarray([r.locomotion.max_linear_speed_m_s for r in robots], dtype=float)
        self.w_max = np.asarray([r.locomotion.max_angular_speed_rad_s for r in robots], dtype=float)
        self.holonomic = np.asarray([r.locomotion.model == "holonomic" for r in robots])
        # Acceleration limits (inf: none) and the velocity each robot left the last step with.
        self.a_max = np.asarray([r.max_linear_accel_m_s2 for r in robots], dtype=float)
        self.alpha_max = np.asarray([r.max_angular_accel_rad_s2 for r in robots], dtype=float)
        self.vel = np.zeros((n, 3))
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
        # Scan matching: who, each one's drift intensities and correction time, its error.
        self.matched = np.asarray([r.scan_matching is not None for r in robots], dtype=np.bool_)
        self.any_matched = bool(self.matched.any())
        self.match = np.asarray(
            [r.scan_matching or (0.0, 0.0, 1.0) for r in robots], dtype=float
        ).reshape(n, 3)
        self.err = np.zeros((n, 3))
        self.paths = np.zeros((0, 2))
        self.path_start = np.zeros(n + 1, dtype=np.int64)

    def set_paths(self, paths: Sequence[npt.NDArray[np.float64]]) -> None:
        self.path_start[1:] = np.cumsum([p.shape[0] for p in paths])
        self.paths = np.ascontiguousarray(np.concatenate([p.reshape(-1, 2) for p in paths]))


class MotionStage:
    """Moves the fleet one step."""

    def __init__(self, fleet: FleetState, world: WorldStage, mapping: MappingStage) -> None:
        self.fleet = fleet
        self.world = world
        self.mapping = mapping
        self._arrays: MotionArrays | None = None

    def move(self) -> None:
        """Move every robot one step of :data:`~mrscore.sim.stages.state.DT_S` along its path."""
        fleet = self.fleet
        robots = fleet.robots
        m = self._pack()
        if fleet.paths_changed:
            fleet.paths_changed = False
            m.set_paths([r.path for r in robots])
        m.path_index[:] = [r.path_index for r in robots]
        for r in robots:
            if r.path.shape[0]:
                left = path_left(r)
                if left < r.progress_left_m - PROGRESS_DISTANCE_M:
                    r.progress_left_m = left
                    r.progress_t = fleet.t
        noise = fleet.rng.standard_normal((3, len(robots)))
        match_noise = self._match_noise()
        moving = self._moving()
        ei = self.world.edge_index
        result = move_fleet(
            DT_S, m.paths, m.path_start, m.path_index, m.pose, m.est,
            m.v_max, m.w_max, m.holonomic, m.a_max, m.alpha_max, m.vel, m.radii, m.keep,
            m.perfect, m.pos_std, m.rot_std, noise, m.matched, m.match, m.err, match_noise,
            moving, ei.edges, ei.start, ei.index, ei.origin[0], ei.origin[1], BUCKET_M,
            ei.rows, ei.cols,
        )  # fmt: skip
        self._unpack(m, *result)

    def _pack(self) -> MotionArrays:
        """The fleet's arrays with every robot's true and estimated pose (one conversion per
        array, not one numpy row write per robot: the same doubles)."""
        robots = self.fleet.robots
        if self._arrays is None:
            self._arrays = MotionArrays(robots)
        m = self._arrays
        m.pose[:] = [(r.x, r.y, r.yaw) for r in robots]
        m.est[:] = [(r.ex, r.ey, r.eyaw) for r in robots]
        if m.any_matched:
            m.err[:] = [r.match_error for r in robots]
        return m

    def _match_noise(self) -> npt.NDArray[np.float64]:
        """The step's standard normal draws of the scan-matching errors, (3, n), from their own
        stream; none (and nothing drawn) when no robot localises by scan matching."""
        rng = self.fleet.match_rng
        if rng is None:
            return _NO_MATCH_NOISE
        return rng.standard_normal((3, len(self.fleet.robots)))

    def _moving(self) -> npt.NDArray[np.float64]:
        """The moving obstacles now, as rows x, y, radius."""
        obstacles = self.world.moving
        if not obstacles:
            return _NO_MOVING
        radii = [ob.radius_m for ob in obstacles]
        return np.column_stack([self.world.moving_xy, radii]).astype(np.float64)

    def _unpack(
        self,
        m: MotionArrays,
        touched: npt.NDArray[np.int64],
        bump_dir: npt.NDArray[np.float64],
        robot_hits: npt.NDArray[np.bool_],
        moving_hits: npt.NDArray[np.bool_],
    ) -> None:
        """Back to the robots: poses, path indices, blocked timers, contacts and their
        ``collision`` events, bumper marks."""
        fleet = self.fleet
        robots = fleet.robots
        obstacles = self.world.moving
        codes = touched.tolist()
        poses = m.pose.tolist()
        ests = m.est.tolist()
        errs = m.err.tolist() if m.any_matched else None
        indices = m.path_index.tolist()
        for i, r in enumerate(robots):
            code = codes[i]
            if code == NO_PATH:
                r.blocked_since = None
            elif code == FREE:
                r.blocked_since = None
                r.contacts = set()
            else:
                hit: set[str] = {robots[j].rid for j in np.flatnonzero(robot_hits[i])}
                hit |= {obstacles[j].name for j in np.flatnonzero(moving_hits[i])}
                if code & WALL:
                    hit.add("wall")
                if r.blocked_since is None:
                    r.blocked_since = fleet.t
                # Sorted: a set's order follows the per-process string hash seed.
                for what in sorted(hit - r.contacts):
                    fleet.event("collision", r.rid, **{"with": what})
                if code & WALL:
                    self.mapping.bump(i, float(bump_dir[i]))
                r.contacts = hit
            r.x, r.y, r.yaw = poses[i]
            r.ex, r.ey, r.eyaw = ests[i]
            if errs is not None:
                r.match_error = (errs[i][0], errs[i][1], errs[i][2])
            r.path_index = indices[i]


__all__ = ["CONTACT_MARGIN_M", "MotionArrays", "MotionStage"]
