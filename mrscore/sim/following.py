"""Path following: pure pursuit on the planned waypoints, turning in place when the heading
error is large (differential drive), or driving straight at the look-ahead point (holonomic).
"""

from __future__ import annotations

import math

import numba
import numpy as np
import numpy.typing as npt

from mrscore.spec.setup import Locomotion

#: Distance (metres) of the look-ahead point along the path.
LOOKAHEAD_M = 0.6
#: Above this heading error (radians) a differential-drive robot turns in place.
TURN_IN_PLACE_RAD = math.pi / 4.0
#: Proportional gain of the heading controller, 1/s.
HEADING_GAIN = 2.5


@numba.njit(cache=True)
def lookahead_index(path_xy_m: npt.NDArray[np.float64], index: int, x: float, y: float) -> int:
    """Index of the look-ahead waypoint: the first one from ``index`` on that is farther than
    :data:`LOOKAHEAD_M` from (x, y), or the last one."""
    n = path_xy_m.shape[0]
    while index < n - 1:
        if math.hypot(path_xy_m[index, 0] - x, path_xy_m[index, 1] - y) > LOOKAHEAD_M:
            break
        index += 1
    return index


@numba.njit(cache=True)
def velocity(
    v_max: float,
    w_max: float,
    holonomic: bool,
    x: float,
    y: float,
    yaw: float,
    tx: float,
    ty: float,
) -> tuple[float, float, float]:
    """Velocity towards target (tx, ty) from pose (x, y, yaw) within the limits ``v_max``
    (m/s) and ``w_max`` (rad/s): ``(v_forward_m_s, v_lateral_m_s, omega_rad_s)`` in the robot
    frame; the lateral speed is 0 unless ``holonomic``."""
    dx = tx - x
    dy = ty - y
    dist = math.hypot(dx, dy)
    if dist < 1e-6:
        return 0.0, 0.0, 0.0
    err = math.atan2(math.sin(math.atan2(dy, dx) - yaw), math.cos(math.atan2(dy, dx) - yaw))
    omega = max(-w_max, min(w_max, HEADING_GAIN * err))
    if holonomic:
        speed = min(v_max, dist)
        return speed * math.cos(err), speed * math.sin(err), omega
    if abs(err) > TURN_IN_PLACE_RAD:
        return 0.0, 0.0, omega
    return min(v_max, dist) * math.cos(err), 0.0, omega


def advance(path_xy_m: npt.NDArray[np.float64], index: int, x: float, y: float) -> int:
    """:func:`lookahead_index` (the simulator calls it from compiled code)."""
    return int(lookahead_index(np.ascontiguousarray(path_xy_m, dtype=np.float64), index, x, y))


def command(
    locomotion: Locomotion, x: float, y: float, yaw: float, tx: float, ty: float
) -> tuple[float, float, float]:
    """:func:`velocity` within the limits and model of ``locomotion``."""
    v, vl, w = velocity(
        locomotion.max_linear_speed_m_s,
        locomotion.max_angular_speed_rad_s,
        locomotion.model == "holonomic",
        x,
        y,
        yaw,
        tx,
        ty,
    )
    return float(v), float(vl), float(w)


__all__ = [
    "HEADING_GAIN",
    "LOOKAHEAD_M",
    "TURN_IN_PLACE_RAD",
    "advance",
    "command",
    "lookahead_index",
    "velocity",
]
