"""Velocity commands: the fleet moved by commanded velocities instead of the path follower.

:func:`move_commanded` is the motion step of :func:`mrscore.sim.motion.move_fleet` with the
follower's command replaced by the agent's: the same integration at the mid-step heading, the
same contact rule (a step into a wall slides along it when one axis stays clear, a step into a
robot or moving obstacle is refused, moving away from a contact is allowed) and the same
odometry noise and dead reckoning. :class:`CommandedMotion` is the motion stage around it:
collision events, bumper marks and blocked timers as
:class:`~mrscore.sim.stages.motion.MotionStage`.
"""

from __future__ import annotations

import math

import numba
import numpy as np
import numpy.typing as npt

from mrscore.sim.motion import FREE, WALL, _touches
from mrscore.sim.odometry import compose_pose, frame_increment, reported_increment
from mrscore.sim.raycast import BUCKET_M
from mrscore.sim.stages.motion import MotionArrays, MotionStage
from mrscore.sim.stages.state import DT_S

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]


@numba.njit(cache=True)
def move_commanded(
    dt: float,
    command: FloatArray,
    pose: FloatArray,
    est: FloatArray,
    radii: FloatArray,
    keep: FloatArray,
    perfect: npt.NDArray[np.bool_],
    pos_std: FloatArray,
    rot_std: FloatArray,
    noise: FloatArray,
    moving: FloatArray,
    edges: FloatArray,
    start: IntArray,
    index: IntArray,
    ox: float,
    oy: float,
    size: float,
    rows: int,
    cols: int,
) -> tuple[IntArray, FloatArray, npt.NDArray[np.bool_], npt.NDArray[np.bool_]]:
    """Move every robot one step with ``command`` (n, 3): forward, lateral (m/s) and angular
    (rad/s) velocity in the robot frame; as :func:`mrscore.sim.motion.move_fleet` returns."""
    n = pose.shape[0]
    touched = np.zeros(n, dtype=np.int64)
    bump_dir = np.zeros(n)
    robot_hits = np.zeros((n, n), dtype=np.bool_)
    moving_hits = np.zeros((n, moving.shape[0]), dtype=np.bool_)
    xy = np.empty((n, 2))
    old = pose.copy()
    for i in range(n):
        xy[i, 0] = pose[i, 0]
        xy[i, 1] = pose[i, 1]
    for i in range(n):
        x = pose[i, 0]
        y = pose[i, 1]
        yaw = pose[i, 2]
        v = command[i, 0]
        vl = command[i, 1]
        w = command[i, 2]
        mid = yaw + 0.5 * w * dt
        nx = x + (v * math.cos(mid) - vl * math.sin(mid)) * dt
        ny = y + (v * math.sin(mid) + vl * math.cos(mid)) * dt
        nyaw = math.atan2(math.sin(yaw + w * dt), math.cos(yaw + w * dt))
        hit = _touches(
            i, x, y, nx, ny, keep[i], xy, radii, moving, edges, start, index,
            ox, oy, size, rows, cols, robot_hits, moving_hits, True,
        )  # fmt: skip
        if hit == WALL:
            for s in range(2):
                sx = nx if s == 0 else x
                sy = y if s == 0 else ny
                if sx == x and sy == y:
                    continue
                slide = _touches(
                    i, x, y, sx, sy, keep[i], xy, radii, moving, edges, start, index,
                    ox, oy, size, rows, cols, robot_hits, moving_hits, False,
                )  # fmt: skip
                if slide == FREE:
                    nx = sx
                    ny = sy
                    hit = FREE
                    break
        if hit != FREE:
            bump_dir[i] = math.atan2(ny - y, nx - x) - yaw
            nx = x
            ny = y
        touched[i] = hit
        pose[i, 0] = nx
        pose[i, 1] = ny
        pose[i, 2] = nyaw
        xy[i, 0] = nx
        xy[i, 1] = ny
    for i in range(n):
        if perfect[i]:
            est[i, 0] = pose[i, 0]
            est[i, 1] = pose[i, 1]
            est[i, 2] = pose[i, 2]
            continue
        f, lat, dyaw = frame_increment(
            old[i, 0], old[i, 1], old[i, 2], pose[i, 0], pose[i, 1], pose[i, 2]
        )
        nf, nl, nd = reported_increment(
            f, lat, dyaw, pos_std[i], rot_std[i], noise[0, i], noise[1, i], noise[2, i]
        )
        est[i, 0], est[i, 1], est[i, 2] = compose_pose(est[i, 0], est[i, 1], est[i, 2], nf, nl, nd)
    return touched, bump_dir, robot_hits, moving_hits


class CommandedMotion(MotionStage):
    """The motion stage moving the fleet by velocity commands (set :attr:`command` before
    each :meth:`move`)."""

    command: FloatArray

    def move(self) -> None:
        fleet = self.fleet
        robots = fleet.robots
        n = len(robots)
        if self._arrays is None:
            self._arrays = MotionArrays(robots)
            self.command = np.zeros((n, 3))
        m = self._arrays
        for i, r in enumerate(robots):
            m.pose[i] = (r.x, r.y, r.yaw)
            m.est[i] = (r.ex, r.ey, r.eyaw)
        noise = fleet.rng.standard_normal((3, n))
        obstacles = self.world.moving
        moving = np.zeros((0, 3))
        if obstacles:
            radii = [ob.radius_m for ob in obstacles]
            moving = np.column_stack([self.world.moving_xy, radii]).astype(np.float64)
        ei = self.world.edge_index
        touched, bump_dir, robot_hits, moving_hits = move_commanded(
            DT_S, self.command, m.pose, m.est, m.radii, m.keep, m.perfect, m.pos_std,
            m.rot_std, noise, moving, ei.edges, ei.start, ei.index, ei.origin[0], ei.origin[1],
            BUCKET_M, ei.rows, ei.cols,
        )  # fmt: skip
        for i, r in enumerate(robots):
            code = int(touched[i])
            if code == FREE:
                r.blocked_since = None
                r.contacts = set()
            else:
                hit: set[str] = {robots[j].rid for j in np.flatnonzero(robot_hits[i])}
                hit |= {obstacles[j].name for j in np.flatnonzero(moving_hits[i])}
                if code & WALL:
                    hit.add("wall")
                if r.blocked_since is None:
                    r.blocked_since = fleet.t
                for what in sorted(hit - r.contacts):
                    fleet.event("collision", r.rid, **{"with": what})
                if code & WALL:
                    self.mapping.bump(r, float(bump_dir[i]))
                r.contacts = hit
            x, y, yaw = m.pose[i]
            r.x, r.y, r.yaw = float(x), float(y), float(yaw)
            ex, ey, eyaw = m.est[i]
            r.ex, r.ey, r.eyaw = float(ex), float(ey), float(eyaw)


__all__ = ["CommandedMotion", "move_commanded"]
