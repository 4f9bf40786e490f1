"""A planar trajectory: time-stamped poses of one robot (pure numpy). Where its poses come
from, :data:`PoseSource`, is part of the file formats (:mod:`mrscore.spec.runlog`)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from mrscore.spec.runlog import PoseSource

#: The precision of a stored pose (``spec/v1/runlog.md``, layout 3): positions in steps of a
#: millimetre, headings of a microradian, kept as integers beside what the step leaves over
#: (zero for a pose at that precision); times keep their float64 seconds. The simulator
#: records its poses at this precision, which makes them cheap to store.
POSITION_STEPS_PER_M = 1_000.0
YAW_STEPS_PER_RAD = 1_000_000.0
#: Beyond this many steps an integer no longer converts to float64 and back exactly.
_MAX_STEPS = float(2**53)


def _whole_steps(values: npt.NDArray[np.float64], per_unit: float) -> npt.NDArray[np.float64]:
    """``values`` in whole steps of ``1 / per_unit``, rounded half to even (as floats)."""
    return np.rint(values * per_unit)


def split_steps(
    values: npt.NDArray[np.float64], per_unit: float
) -> tuple[npt.NDArray[np.int64], npt.NDArray[np.float64]]:
    """``values`` as whole steps of ``1 / per_unit`` (rounded half to even) and what each step
    leaves over, so that :func:`join_steps` gives ``values`` back bit for bit. The rest is 0
    for a value at that precision.

    Raises:
        ValueError: a value is not finite or too large for exact steps (beyond 2**53).
    """
    values = np.asarray(values, dtype=np.float64)
    scaled = _whole_steps(values, per_unit)
    if scaled.size and not (np.abs(scaled) < _MAX_STEPS).all():
        bad = float(values.ravel()[~(np.abs(scaled.ravel()) < _MAX_STEPS)][0])
        msg = f"{bad:g} is not finite or too large to store in steps of {1 / per_unit:g}"
        raise ValueError(msg)
    # value and step differ by at most half a step, so the difference is exact (Sterbenz)
    # and step + rest is the value again; a step of 0 keeps the value whole, its sign too.
    rest = values - scaled / per_unit
    rest[scaled == 0] = values[scaled == 0]
    return scaled.astype(np.int64), rest


def join_steps(
    steps: npt.NDArray[np.int64], rest: npt.NDArray[np.float64], per_unit: float
) -> npt.NDArray[np.float64]:
    """The values that :func:`split_steps` split into ``steps`` and ``rest``."""
    base = np.asarray(steps, dtype=np.int64) / per_unit
    return np.where(steps == 0, rest, base + rest)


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

    def at_stored_precision(self) -> Trajectory:
        """The same poses rounded to whole steps (:data:`POSITION_STEPS_PER_M`,
        :data:`YAW_STEPS_PER_RAD`), which layout 3 stores without a rest. Idempotent;
        non-finite values are kept as they are."""
        # + 0.0: a value rounded to -0 is the step 0, +0.
        p, y = POSITION_STEPS_PER_M, YAW_STEPS_PER_RAD
        return Trajectory(
            t_s=self.t_s,
            xy_m=_whole_steps(self.xy_m, p) / p + 0.0,
            yaw_rad=_whole_steps(self.yaw_rad, y) / y + 0.0,
            source=self.source,
        )


__all__ = [
    "POSITION_STEPS_PER_M",
    "YAW_STEPS_PER_RAD",
    "PoseSource",
    "Trajectory",
    "join_steps",
    "split_steps",
]
