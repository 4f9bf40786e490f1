"""Path lengths and the start of motion, from trajectories (pure numpy, vectorised)."""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np
import numpy.typing as npt

from mrscore.trajectories.trajectory import Trajectory

#: A pose further than this from the robot's first pose means it has started moving.
MOTION_THRESHOLD_M = 0.01
MOTION_THRESHOLD_RAD = 0.01

#: Poses looked at first for the start of motion (then four times as many each time).
_FIRST_BLOCK = 4096
#: Segments of a path measured at a time.
_BLOCK = 16384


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
    # The path is (x(lo), y(lo)), the poses i0..i1-1, (x(hi), y(hi)). Its segment lengths
    # are computed a block at a time into one array, which is then summed as a whole (the
    # same pairwise sum as over any array of these values): the blocks' temporaries stay in
    # the cache instead of making several arrays as long as the trajectory.
    xs = _Ends(_at(t, x, lo), x, i0, i1, _at(t, x, hi))
    ys = _Ends(_at(t, y, lo), y, i0, i1, _at(t, y, hi))
    n = i1 - i0 + 1  # segments
    seg = np.empty(n, dtype=np.float64)
    for k in range(0, n, _BLOCK):
        stop = min(n, k + _BLOCK)
        np.hypot(xs.diff(k, stop), ys.diff(k, stop), out=seg[k:stop])
    return float(seg.sum())


def _at(t: npt.NDArray[np.float64], v: npt.NDArray[np.float64], s: float) -> float:
    """``np.interp(s, t, v)`` for ``t[0] <= s <= t[-1]``, from the two poses around ``s``
    (interp itself would first copy the strided ``v`` whole)."""
    j = int(np.searchsorted(t, s, side="right")) - 1
    return float(np.interp(s, t[j : j + 2], v[j : j + 2]))


class _Ends:
    """The points ``first, v[i0], ..., v[i1 - 1], last`` without building them as an array."""

    def __init__(
        self, first: float, v: npt.NDArray[np.float64], i0: int, i1: int, last: float
    ) -> None:
        self.first, self.v, self.i0, self.i1, self.last = float(first), v, i0, i1, float(last)

    def points(self, a: int, b: int) -> npt.NDArray[np.float64]:
        """Points ``a`` to ``b - 1`` of the sequence."""
        n = self.i1 - self.i0 + 2
        out = np.empty(b - a, dtype=np.float64)
        lo, hi = max(a, 1), min(b, n - 1)  # the part that lies in v
        if a == 0:
            out[0] = self.first
        if b == n:
            out[-1] = self.last
        if hi > lo:
            out[lo - a : hi - a] = self.v[self.i0 + lo - 1 : self.i0 + hi - 1]
        return out

    def diff(self, a: int, b: int) -> npt.NDArray[np.float64]:
        """Differences ``point[k + 1] - point[k]`` for ``a <= k < b``: ``np.diff`` of the
        sequence, a block of it."""
        return np.diff(self.points(a, b + 1))


def motion_start_s(
    trajectory: Trajectory,
    threshold_m: float = MOTION_THRESHOLD_M,
    threshold_rad: float = MOTION_THRESHOLD_RAD,
) -> float | None:
    """The instant (s) the robot starts moving: the time of the last pose before the first
    pose displaced from the first one by more than ``threshold_m`` or turned by more than
    ``threshold_rad``. None if it never moves."""
    n = len(trajectory)
    if n < 2:
        return None
    xy0 = trajectory.xy_m[0]
    yaw0 = trajectory.yaw_rad[0]
    # Blocks of growing size from the start: a robot usually moves early, and the test is
    # per pose, so the first hit is the same as over the whole trajectory at once.
    lo, size = 0, _FIRST_BLOCK
    while lo < n:
        hi = min(n, lo + size)
        d = trajectory.xy_m[lo:hi] - xy0
        dyaw = np.abs(np.remainder(trajectory.yaw_rad[lo:hi] - yaw0 + math.pi, 2 * math.pi))
        turned = np.abs(dyaw - math.pi) > threshold_rad
        moved = (np.hypot(d[:, 0], d[:, 1]) > threshold_m) | turned
        hits = np.flatnonzero(moved)
        if hits.size:
            return float(trajectory.t_s[max(lo + int(hits[0]) - 1, 0)])
        lo, size = hi, 4 * size
    return None


def fleet_motion_start_s(trajectories: Mapping[str, Trajectory]) -> float | None:
    """t0: the first instant (s) any robot of the fleet starts moving; None if none moves."""
    starts = [s for s in (motion_start_s(tr) for tr in trajectories.values()) if s is not None]
    return min(starts) if starts else None
