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

import numpy as np
import numpy.typing as npt

FloatArray = npt.NDArray[np.float64]


def robot_frame_increment(
    x0: FloatArray,
    y0: FloatArray,
    yaw0: FloatArray,
    x1: FloatArray,
    y1: FloatArray,
    yaw1: FloatArray,
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Motion from pose 0 to pose 1 in the frame of pose 0: (forward, lateral, rotation)."""
    dx, dy = x1 - x0, y1 - y0
    c, s = np.cos(yaw0), np.sin(yaw0)
    d_yaw = np.arctan2(np.sin(yaw1 - yaw0), np.cos(yaw1 - yaw0))
    return c * dx + s * dy, -s * dx + c * dy, d_yaw


def noisy_increment(
    d_fwd: FloatArray,
    d_lat: FloatArray,
    d_yaw: FloatArray,
    position_std_m: FloatArray,
    rotation_std_rad: FloatArray,
    rng: np.random.Generator,
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """The increments as odometry reports them (see the module docstring); arrays of shape (n,)."""
    dist = np.hypot(d_fwd, d_lat)
    z = rng.standard_normal((3, d_fwd.shape[0]))
    sp = position_std_m * np.sqrt(dist)
    sr = rotation_std_rad * np.sqrt(np.abs(d_yaw) + dist)
    return d_fwd + sp * z[0], d_lat + sp * z[1], d_yaw + sr * z[2]


def compose(
    x: FloatArray,
    y: FloatArray,
    yaw: FloatArray,
    d_fwd: FloatArray,
    d_lat: FloatArray,
    d_yaw: FloatArray,
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Pose after applying a robot-frame increment (dead reckoning)."""
    c, s = np.cos(yaw), np.sin(yaw)
    new_yaw = yaw + d_yaw
    return (
        x + c * d_fwd - s * d_lat,
        y + s * d_fwd + c * d_lat,
        np.arctan2(np.sin(new_yaw), np.cos(new_yaw)),
    )


__all__ = ["compose", "noisy_increment", "robot_frame_increment"]
