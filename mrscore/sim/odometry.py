"""Wheel odometry with the spec's noise, and dead reckoning from it.

Noise model: every simulation step the true motion increment, expressed in the robot frame
at the start of the step (forward ``d_fwd``, lateral ``d_lat`` metres, rotation ``d_yaw``
radians), is corrupted by independent zero-mean Gaussians whose variance grows linearly with
the motion: position noise std ``position_std_m * sqrt(|d| / 1 m)`` on each of the forward and
lateral components, rotation noise std ``rotation_std_rad * sqrt(|d_yaw| / 1 rad + |d| / 1 m)``.
So after one metre of straight travel the position error has the spec's ``position_std_m``
and the heading error its ``rotation_std_rad``, independently of the step length. A robot
that stands still accumulates no error.
"""

from __future__ import annotations

import math

import numba
import numpy as np
import numpy.typing as npt

FloatArray = npt.NDArray[np.float64]


@numba.njit(cache=True)
def frame_increment(
    x0: float, y0: float, yaw0: float, x1: float, y1: float, yaw1: float
) -> tuple[float, float, float]:
    """Motion from pose 0 to pose 1 in the frame of pose 0: (forward, lateral, rotation)."""
    dx = x1 - x0
    dy = y1 - y0
    c = math.cos(yaw0)
    s = math.sin(yaw0)
    return (
        c * dx + s * dy,
        -s * dx + c * dy,
        math.atan2(math.sin(yaw1 - yaw0), math.cos(yaw1 - yaw0)),
    )


@numba.njit(cache=True)
def reported_increment(
    d_fwd: float,
    d_lat: float,
    d_yaw: float,
    position_std_m: float,
    rotation_std_rad: float,
    z_fwd: float,
    z_lat: float,
    z_yaw: float,
) -> tuple[float, float, float]:
    """One increment as odometry reports it, given three standard normal draws ``z_*``."""
    dist = math.hypot(d_fwd, d_lat)
    sp = position_std_m * math.sqrt(dist)
    sr = rotation_std_rad * math.sqrt(abs(d_yaw) + dist)
    return d_fwd + sp * z_fwd, d_lat + sp * z_lat, d_yaw + sr * z_yaw


@numba.njit(cache=True)
def compose_pose(
    x: float, y: float, yaw: float, d_fwd: float, d_lat: float, d_yaw: float
) -> tuple[float, float, float]:
    """Pose after applying a robot-frame increment (dead reckoning)."""
    c = math.cos(yaw)
    s = math.sin(yaw)
    new_yaw = yaw + d_yaw
    return (
        x + c * d_fwd - s * d_lat,
        y + s * d_fwd + c * d_lat,
        math.atan2(math.sin(new_yaw), math.cos(new_yaw)),
    )


@numba.njit(cache=True)
def _frame_increments(
    x0: FloatArray,
    y0: FloatArray,
    yaw0: FloatArray,
    x1: FloatArray,
    y1: FloatArray,
    yaw1: FloatArray,
) -> tuple[FloatArray, FloatArray, FloatArray]:
    n = x0.shape[0]
    f, lat, d = np.empty(n), np.empty(n), np.empty(n)
    for i in range(n):
        f[i], lat[i], d[i] = frame_increment(x0[i], y0[i], yaw0[i], x1[i], y1[i], yaw1[i])
    return f, lat, d


@numba.njit(cache=True)
def _reported(
    f: FloatArray, lat: FloatArray, d: FloatArray, sp: FloatArray, sr: FloatArray, z: FloatArray
) -> tuple[FloatArray, FloatArray, FloatArray]:
    n = f.shape[0]
    of, ol, od = np.empty(n), np.empty(n), np.empty(n)
    for i in range(n):
        of[i], ol[i], od[i] = reported_increment(
            f[i], lat[i], d[i], sp[i], sr[i], z[0, i], z[1, i], z[2, i]
        )
    return of, ol, od


@numba.njit(cache=True)
def _composed(
    x: FloatArray, y: FloatArray, yaw: FloatArray, f: FloatArray, lat: FloatArray, d: FloatArray
) -> tuple[FloatArray, FloatArray, FloatArray]:
    n = x.shape[0]
    ox, oy, oyaw = np.empty(n), np.empty(n), np.empty(n)
    for i in range(n):
        ox[i], oy[i], oyaw[i] = compose_pose(x[i], y[i], yaw[i], f[i], lat[i], d[i])
    return ox, oy, oyaw


def _f64(a: FloatArray) -> FloatArray:
    return np.ascontiguousarray(a, dtype=np.float64)


def robot_frame_increment(
    x0: FloatArray,
    y0: FloatArray,
    yaw0: FloatArray,
    x1: FloatArray,
    y1: FloatArray,
    yaw1: FloatArray,
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """:func:`frame_increment` for arrays of shape (n,)."""
    return _frame_increments(_f64(x0), _f64(y0), _f64(yaw0), _f64(x1), _f64(y1), _f64(yaw1))


def noisy_increment(
    d_fwd: FloatArray,
    d_lat: FloatArray,
    d_yaw: FloatArray,
    position_std_m: FloatArray,
    rotation_std_rad: FloatArray,
    rng: np.random.Generator,
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """The increments as odometry reports them (see the module docstring); arrays of shape (n,).
    Draws ``rng.standard_normal((3, n))``, as the simulator does once per step."""
    n = np.shape(d_fwd)[0]
    z = rng.standard_normal((3, n))
    sp = np.broadcast_to(_f64(position_std_m), (n,)).copy()
    sr = np.broadcast_to(_f64(rotation_std_rad), (n,)).copy()
    return _reported(_f64(d_fwd), _f64(d_lat), _f64(d_yaw), sp, sr, z)


def compose(
    x: FloatArray,
    y: FloatArray,
    yaw: FloatArray,
    d_fwd: FloatArray,
    d_lat: FloatArray,
    d_yaw: FloatArray,
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """:func:`compose_pose` for arrays of shape (n,)."""
    return _composed(_f64(x), _f64(y), _f64(yaw), _f64(d_fwd), _f64(d_lat), _f64(d_yaw))


__all__ = [
    "compose",
    "compose_pose",
    "frame_increment",
    "noisy_increment",
    "reported_increment",
    "robot_frame_increment",
]
