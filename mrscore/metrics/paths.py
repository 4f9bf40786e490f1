"""Path lengths and the start of motion, from trajectories (pure numpy, vectorised)."""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np

from mrscore.trajectories.trajectory import Trajectory

#: A pose further than this from the robot's first pose means it has started moving.
MOTION_THRESHOLD_M = 0.01
MOTION_THRESHOLD_RAD = 0.01


def path_length_m(
    trajectory: Trajectory, start_s: float = -math.inf, stop_s: float = math.inf
) -> float:
    """Planar length (m) of ``trajectory`` between ``start_s`` and ``stop_s``.

    Positions at the two bounds are interpolated linearly between the neighbouring poses, so
    a bound inside a segment counts the part of the segment within the interval. Bounds
    beyond the trajectory are clipped to its first and last pose.
    """
    t = trajectory.t_s
    if t.shape[0] < 2 or stop_s <= start_s:
        return 0.0
    lo = max(start_s, float(t[0]))
    hi = min(stop_s, float(t[-1]))
    if hi <= lo:
        return 0.0
    i0 = int(np.searchsorted(t, lo, side="right"))
    i1 = int(np.searchsorted(t, hi, side="left"))
    x, y = trajectory.xy_m[:, 0], trajectory.xy_m[:, 1]
    xs = np.concatenate(([np.interp(lo, t, x)], x[i0:i1], [np.interp(hi, t, x)]))
    ys = np.concatenate(([np.interp(lo, t, y)], y[i0:i1], [np.interp(hi, t, y)]))
    return float(np.hypot(np.diff(xs), np.diff(ys)).sum())


def motion_start_s(
    trajectory: Trajectory,
    threshold_m: float = MOTION_THRESHOLD_M,
    threshold_rad: float = MOTION_THRESHOLD_RAD,
) -> float | None:
    """The instant (s) the robot starts moving: the time of the last pose before the first
    pose displaced from the first one by more than ``threshold_m`` or turned by more than
    ``threshold_rad``. None if it never moves."""
    if len(trajectory) < 2:
        return None
    d = trajectory.xy_m - trajectory.xy_m[0]
    dyaw = np.abs(np.remainder(trajectory.yaw_rad - trajectory.yaw_rad[0] + math.pi, 2 * math.pi))
    turned = np.abs(dyaw - math.pi) > threshold_rad
    moved = (np.hypot(d[:, 0], d[:, 1]) > threshold_m) | turned
    hits = np.flatnonzero(moved)
    if hits.size == 0:
        return None
    return float(trajectory.t_s[max(int(hits[0]) - 1, 0)])


def fleet_motion_start_s(trajectories: Mapping[str, Trajectory]) -> float | None:
    """t0: the first instant (s) any robot of the fleet starts moving; None if none moves."""
    starts = [s for s in (motion_start_s(tr) for tr in trajectories.values()) if s is not None]
    return min(starts) if starts else None
