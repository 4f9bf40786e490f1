"""Pose jumps: steps of a trajectory faster than any robot can move (pure numpy).

A corrupt pose (a position of 1e300, a relocalisation across the map) turns into path length
that no robot drove. A step from pose ``i - 1`` to pose ``i`` is a jump when its length is
more than ``max(tolerance_m, max_speed_m_s * dt)``: the tolerance keeps noise of a few
centimetres between poses stamped a millisecond apart from counting.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from mrscore.trajectories.trajectory import Trajectory


@dataclass(frozen=True)
class Jumps:
    """The jumps of one trajectory.

    Attributes:
        count: how many steps are jumps.
        first: index of the pose the first jump lands on (``t_s[first]``), or -1.
        length_m: length of the first jump (metres), or 0.
        dt_s: time the first jump took (seconds), or 0.
    """

    count: int
    first: int = -1
    length_m: float = 0.0
    dt_s: float = 0.0

    @property
    def speed_m_s(self) -> float:
        """Speed of the first jump (m/s; infinite for a zero time step)."""
        return self.length_m / self.dt_s if self.dt_s > 0 else float("inf")


def find_jumps(traj: Trajectory, max_speed_m_s: float, tolerance_m: float) -> Jumps:
    """The steps of ``traj`` longer than ``max(tolerance_m, max_speed_m_s * dt)``.

    Args:
        traj: the poses, stamps increasing.
        max_speed_m_s: the fastest believable speed (metres per second).
        tolerance_m: steps up to this length never count (metres).
    """
    if len(traj) < 2:
        return Jumps(0)
    step = np.diff(traj.xy_m, axis=0)
    with np.errstate(over="ignore", invalid="ignore"):
        length = np.hypot(step[:, 0], step[:, 1])
    dt = np.diff(traj.t_s)
    allowed = np.maximum(tolerance_m, max_speed_m_s * dt)
    # An overflowing step (inf) is a jump; NaN cannot occur in a checked trajectory.
    bad = ~(length <= allowed)
    count = int(np.count_nonzero(bad))
    if count == 0:
        return Jumps(0)
    i = int(np.argmax(bad))
    return Jumps(count, i + 1, float(length[i]), float(dt[i]))


__all__ = ["Jumps", "find_jumps"]
