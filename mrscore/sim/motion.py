"""One motion step of the whole fleet, compiled: path following, contacts, odometry.

:func:`move_fleet` does for every robot, in fleet order, what :mod:`mrscore.sim.following`
and the contact rule of :mod:`mrscore.sim.stages.motion` describe: advance the
look-ahead waypoint, compute the command, integrate it over one step at the true heading, and
refuse a step that would bring the body (or the laser's ray starts) closer than the keep-out
distance to a wall or into another robot or moving obstacle, sliding along the wall, robot
or obstacle when one axis of the step stays clear of everything. A robot type with
acceleration limits (its navigation factors) reaches the command only as fast as they allow
from its velocity of the last step. Robots
move one after the other, so a robot sees the positions its predecessors in the fleet order
already took in this step. Then every robot's estimated pose follows: the true pose for a
perfect localiser, the true pose plus its scan-matching error after one more step of that
error's process for a robot localised by scan matching (see :mod:`mrscore.sim.scan_matching`),
else its odometry reports the step with the spec's noise (see :mod:`mrscore.sim.odometry`) and
dead reckoning composes it into the estimated pose.

The motion stage keeps the events (collisions, bumps, blocked timers) in Python; this kernel
reports who touched what.
"""

from __future__ import annotations

import math

import numba
import numpy as np
import numpy.typing as npt

from mrscore.sim.following import lookahead_index, velocity
from mrscore.sim.odometry import compose_pose, frame_increment, reported_increment
from mrscore.sim.raycast import _distance
from mrscore.sim.scan_matching import ou_step

#: Codes of ``touched`` in :func:`move_fleet`.
NO_PATH = -1
FREE = 0
WALL = 1
OTHER = 2

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]


#: The least share of a refused step's length that the axis kept by a slide must have.
SLIDE_MIN_SHARE = 0.5


@numba.njit(cache=True)
def _touches(
    i: int,
    x: float,
    y: float,
    nx: float,
    ny: float,
    keep: float,
    xy: FloatArray,
    radii: FloatArray,
    moving: FloatArray,
    edges: FloatArray,
    start: IntArray,
    index: IntArray,
    ox: float,
    oy: float,
    size: float,
    rows: int,
    cols: int,
    robot_hits: npt.NDArray[np.bool_],
    moving_hits: npt.NDArray[np.bool_],
    record: bool,
) -> int:
    """WALL and/or OTHER bits for robot ``i`` stepping from (x, y) to (nx, ny); moving away
    from a contact is allowed. With ``record`` the robots and moving obstacles touched are
    marked in row ``i`` of ``robot_hits`` / ``moving_hits``."""
    out = FREE
    c_new = _distance(nx, ny, keep, edges, start, index, ox, oy, size, rows, cols)
    if c_new < keep:
        c_old = _distance(x, y, keep, edges, start, index, ox, oy, size, rows, cols)
        if c_new <= c_old:
            out |= WALL
    rad = radii[i]
    for j in range(xy.shape[0]):
        if j == i:
            continue
        d_new = math.hypot(xy[j, 0] - nx, xy[j, 1] - ny)
        if d_new < rad + radii[j] and d_new <= math.hypot(xy[j, 0] - x, xy[j, 1] - y):
            out |= OTHER
            if record:
                robot_hits[i, j] = True
    for m in range(moving.shape[0]):
        d = math.hypot(nx - moving[m, 0], ny - moving[m, 1])
        if d < rad + moving[m, 2] and d <= math.hypot(x - moving[m, 0], y - moving[m, 1]):
            out |= OTHER
            if record:
                moving_hits[i, m] = True
    return out


@numba.njit(cache=True)
def move_by_commands(
    dt: float,
    command: FloatArray,
    active: npt.NDArray[np.bool_],
    pose: FloatArray,
    est: FloatArray,
    radii: FloatArray,
    keep: FloatArray,
    perfect: npt.NDArray[np.bool_],
    pos_std: FloatArray,
    rot_std: FloatArray,
    noise: FloatArray,
    matched: npt.NDArray[np.bool_],
    match: FloatArray,
    err: FloatArray,
    match_noise: FloatArray,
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
    """Move every ``active`` robot one step of ``dt`` seconds with ``command`` (n, 3):
    forward, lateral (m/s) and angular (rad/s) velocity in the robot frame, in place; the
    others stand still (:data:`NO_PATH`). Integration at the mid-step heading, the contact
    rule (a step into a wall slides along it when one axis stays clear, a step into a robot
    or moving obstacle is refused, moving away from a contact is allowed), then every
    robot's estimated pose (scan-matching error, or odometry noise and dead reckoning). The
    other arguments and the result are those of :func:`move_fleet`."""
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
        if not active[i]:
            touched[i] = NO_PATH
            continue
        x = pose[i, 0]
        y = pose[i, 1]
        yaw = pose[i, 2]
        v = command[i, 0]
        vl = command[i, 1]
        w = command[i, 2]
        # The command is in the robot frame; the estimated and true headings differ only by
        # the odometry error, so the true motion uses the true heading.
        mid = yaw + 0.5 * w * dt
        nx = x + (v * math.cos(mid) - vl * math.sin(mid)) * dt
        ny = y + (v * math.sin(mid) + vl * math.cos(mid)) * dt
        nyaw = math.atan2(math.sin(yaw + w * dt), math.cos(yaw + w * dt))
        # What the step touches is recorded now (and forgotten if a slide below succeeds).
        hit = _touches(
            i, x, y, nx, ny, keep[i], xy, radii, moving, edges, start, index,
            ox, oy, size, rows, cols, robot_hits, moving_hits, True,
        )  # fmt: skip
        if hit != FREE:
            # Slide along the wall, robot or obstacle: keep the axis of the step that stays
            # clear of everything (two robots that touch while each steps a little towards
            # the other slide apart instead of holding each other for good). Along a wall,
            # only an axis that keeps at least SLIDE_MIN_SHARE of the step slides: a robot
            # driving nearly straight into a wall is stopped by it (and bumps it), not left
            # creeping along. A robot or obstacle slides on any clear axis: two robots
            # passing each other with a small sideways part of their steps would otherwise
            # hold each other for good.
            least = SLIDE_MIN_SHARE * math.hypot(nx - x, ny - y) if hit == WALL else 0.0
            for s in range(2):
                sx = nx if s == 0 else x
                sy = y if s == 0 else ny
                if (sx == x and sy == y) or abs(sx - x) + abs(sy - y) < least:
                    continue
                slide = _touches(
                    i, x, y, sx, sy, keep[i], xy, radii, moving, edges, start, index,
                    ox, oy, size, rows, cols, robot_hits, moving_hits, False,
                )  # fmt: skip
                if slide == FREE:
                    nx = sx
                    ny = sy
                    hit = FREE
                    robot_hits[i, :] = False
                    moving_hits[i, :] = False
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
        if matched[i]:
            # The error of scan matching takes one step of its process (every step, moving
            # or not); the estimate is the true pose displaced by it.
            tau = match[i, 2]
            err[i, 0] = ou_step(err[i, 0], dt, tau, match[i, 0], match_noise[0, i])
            err[i, 1] = ou_step(err[i, 1], dt, tau, match[i, 0], match_noise[1, i])
            err[i, 2] = ou_step(err[i, 2], dt, tau, match[i, 1], match_noise[2, i])
            est[i, 0] = pose[i, 0] + err[i, 0]
            est[i, 1] = pose[i, 1] + err[i, 1]
            # Wrapped only when it leaves (-pi, pi], so that a zero error is the true pose
            # bit for bit (atan2 of sin and cos may move an angle by a rounding).
            yaw = pose[i, 2] + err[i, 2]
            if yaw > math.pi or yaw <= -math.pi:
                yaw = math.atan2(math.sin(yaw), math.cos(yaw))
            est[i, 2] = yaw
            continue
        # The true increment in the frame of the start pose, reported with noise.
        f, lat, dyaw = frame_increment(
            old[i, 0], old[i, 1], old[i, 2], pose[i, 0], pose[i, 1], pose[i, 2]
        )
        nf, nl, nd = reported_increment(
            f, lat, dyaw, pos_std[i], rot_std[i], noise[0, i], noise[1, i], noise[2, i]
        )
        est[i, 0], est[i, 1], est[i, 2] = compose_pose(est[i, 0], est[i, 1], est[i, 2], nf, nl, nd)
    return touched, bump_dir, robot_hits, moving_hits


@numba.njit(cache=True)
def move_fleet(
    dt: float,
    paths: FloatArray,
    path_start: IntArray,
    path_index: IntArray,
    pose: FloatArray,
    est: FloatArray,
    v_max: FloatArray,
    w_max: FloatArray,
    holonomic: npt.NDArray[np.bool_],
    a_max: FloatArray,
    alpha_max: FloatArray,
    vel: FloatArray,
    radii: FloatArray,
    keep: FloatArray,
    perfect: npt.NDArray[np.bool_],
    pos_std: FloatArray,
    rot_std: FloatArray,
    noise: FloatArray,
    matched: npt.NDArray[np.bool_],
    match: FloatArray,
    err: FloatArray,
    match_noise: FloatArray,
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
    """Move every robot one step of ``dt`` seconds along its path, in place: the path
    follower's command of every robot with a path, limited by its acceleration limits, then
    :func:`move_by_commands`.

    Args:
        paths: (P, 2) every robot's waypoints, concatenated; robot ``i`` has rows
            ``path_start[i]:path_start[i + 1]`` (none: no goal, it stands still).
        path_index: (n,) index of the look-ahead waypoint within each path (updated).
        pose: (n, 3) true poses x, y, yaw (updated).
        est: (n, 3) estimated poses (updated: the true pose when ``perfect``, the true pose
            plus the error when ``matched``, else dead reckoning).
        v_max, w_max, holonomic: the locomotion limits and model of every robot.
        a_max, alpha_max: largest change of the linear (each of forward and lateral, m/s²)
            and angular (rad/s²) velocity per second; ``inf``: the command is taken at once.
        vel: (n, 3) every robot's velocity of the last step, forward, lateral (m/s) and
            angular (rad/s) in the robot frame (updated: the command taken, 0 for a robot
            without a path or whose step was refused).
        radii: footprint radii; ``keep``: distance every robot keeps from the walls.
        pos_std, rot_std: odometry noise of every robot; ``noise``: (3, n) standard normal draws.
        matched: (n,) whether each robot localises by scan matching.
        match: (n, 3) of every such robot its position and heading drift intensities
            (m/sqrt(s), rad/sqrt(s)) and correction time (s).
        err: (n, 3) every such robot's scan-matching error dx, dy (world frame, metres) and
            dyaw (radians) (updated).
        match_noise: (3, n') standard normal draws of the errors' step, read only for the
            ``matched`` robots (n' = 0 when there are none).
        moving: (m, 3) moving obstacles as x, y, radius.
        edges ... cols: the wall outlines' :class:`~mrscore.sim.raycast.EdgeIndex`.

    Returns:
        ``(touched, bump_dir, robot_hits, moving_hits)``: per robot :data:`NO_PATH`,
        :data:`FREE`, or the :data:`WALL` / :data:`OTHER` bits of the refused step;
        the refused step's direction relative to the heading (radians; for bumps); which
        robots (n, n) and moving obstacles (n, m) each robot touched.
    """
    n = pose.shape[0]
    command = np.zeros((n, 3))
    active = np.zeros(n, dtype=np.bool_)
    for i in range(n):
        a = path_start[i]
        b = path_start[i + 1]
        if b == a:
            continue
        active[i] = True
        path = paths[a:b]
        k = lookahead_index(path, path_index[i], est[i, 0], est[i, 1])
        path_index[i] = k
        v, vl, w = velocity(
            v_max[i], w_max[i], holonomic[i], est[i, 0], est[i, 1], est[i, 2],
            path[k, 0], path[k, 1],
        )  # fmt: skip
        # Without a limit (inf) the command is the follower's, untouched.
        if not math.isinf(a_max[i]):
            dv = a_max[i] * dt
            v = min(max(v, vel[i, 0] - dv), vel[i, 0] + dv)
            vl = min(max(vl, vel[i, 1] - dv), vel[i, 1] + dv)
        if not math.isinf(alpha_max[i]):
            dw = alpha_max[i] * dt
            w = min(max(w, vel[i, 2] - dw), vel[i, 2] + dw)
        command[i, 0] = v
        command[i, 1] = vl
        command[i, 2] = w
    out = move_by_commands(
        dt, command, active, pose, est, radii, keep, perfect, pos_std, rot_std, noise,
        matched, match, err, match_noise, moving, edges, start, index, ox, oy, size, rows, cols,
    )  # fmt: skip
    touched = out[0]
    for i in range(n):
        # A robot that stands still (no path) or was stopped by a contact has no speed left.
        moved = touched[i] == FREE
        for a in range(3):
            vel[i, a] = command[i, a] if moved else 0.0
    return out


__all__ = ["FREE", "NO_PATH", "OTHER", "SLIDE_MIN_SHARE", "WALL", "move_by_commands", "move_fleet"]
