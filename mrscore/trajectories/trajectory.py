"""A planar trajectory: time-stamped poses of one robot (pure numpy). Where its poses come
from, :data:`PoseSource`, is part of the file formats (:mod:`mrscore.spec.runlog`)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from mrscore.spec.runlog import PoseSource


@dataclass(frozen=True, eq=False)
class Trajectory:
    """Poses of one robot.

    Attributes:
        t_s: float64 (N,), strictly increasing time stamps in seconds.
        xy_m: float64 (N, 2), positions in the world frame, metres.
        yaw_rad: float64 (N,), headings in radians.
        source: whether the poses are ground truth or the robot's own estimate.
    """

    t_s: npt.NDArray[np.float64]
    xy_m: npt.NDArray[np.float64]
    yaw_rad: npt.NDArray[np.float64]
    source: PoseSource = "ground_truth"

    def __post_init__(self) -> None:
        n = self.t_s.shape[0]
        if self.t_s.ndim != 1 or self.xy_m.shape != (n, 2) or self.yaw_rad.shape != (n,):
            msg = (
                f"trajectory arrays disagree: t_s {self.t_s.shape}, xy_m {self.xy_m.shape}, "
                f"yaw_rad {self.yaw_rad.shape}; expected (N,), (N, 2), (N,)"
            )
            raise ValueError(msg)

    def __len__(self) -> int:
        return int(self.t_s.shape[0])


__all__ = ["PoseSource", "Trajectory"]
