"""Poses read from bags: compact series of (t, x, y, yaw) and the trajectories made of them
(per robot and source, with the trajectory files' rules on stamps)."""

from __future__ import annotations

from array import array
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import numpy.typing as npt

from mrscore.adapters.profile import AdapterProfile
from mrscore.adapters.trajectory_files import make_trajectory
from mrscore.errors import AdapterError
from mrscore.trajectories.trajectory import PoseSource, Trajectory

if TYPE_CHECKING:
    from mrscore.adapters.tf import TfBuffer


class PoseSeries:
    """A growing table of (t, x, y, yaw) doubles (32 bytes a pose)."""

    def __init__(self) -> None:
        self.values = array("d")

    def add(self, t: float, x: float, y: float, yaw: float) -> None:
        self.values.extend((t, x, y, yaw))

    def __len__(self) -> int:
        return len(self.values) // 4

    def table(self) -> npt.NDArray[np.float64]:
        return np.frombuffer(self.values, dtype=np.float64).reshape(-1, 4).copy()


def bag_trajectories(
    p: Path,
    profile: AdapterProfile,
    series: dict[tuple[str, int], PoseSeries],
    tf: TfBuffer,
    allow_unsorted: bool,
    origin_s: float,
) -> dict[str, dict[PoseSource, Trajectory]]:
    """Trajectories per robot and source; the first source of the profile that has poses
    for a robot and source wins."""
    out: dict[str, dict[PoseSource, Trajectory]] = {}
    frames = tf.frames()
    for i, src in enumerate(profile.poses):
        if src.type == "tf":
            assert src.parent_frame is not None and src.child_frame is not None
            rx = profile.topic_regex(src.child_frame)
            for frame in sorted(frames):
                m = rx.match(frame)
                if m is None:
                    continue
                robot = src.robot_of(m)
                if src.source in out.get(robot, {}):
                    continue
                parent = src.parent_frame.replace("{robot}", robot).lstrip("/")
                table = tf.chain(parent, frame, origin_s)
                if table is None:
                    continue
                out.setdefault(robot, {})[src.source] = to_trajectory(
                    f"{p}: /tf {parent} -> {frame}", table, src.source, "pose", True, origin_s
                )
            continue
        for (robot, index), s in sorted(series.items()):
            if index != i or src.source in out.get(robot, {}):
                continue
            topic = src.topic.replace("{robot}", robot)
            out.setdefault(robot, {})[src.source] = to_trajectory(
                f"{p}: {topic}", s.table(), src.source, "message", allow_unsorted, origin_s
            )
    return out


def check_increasing(
    where: str, what: str, t_rel: npt.NDArray[np.float64], origin_s: float
) -> None:
    """Raise on the first stamp (seconds since ``origin_s``) that does not come after the
    one before, as the trajectory file readers do; the message gives absolute stamps."""
    steps = np.diff(t_rel)
    if steps.size == 0 or bool((steps > 0).all()):
        return
    i = int(np.argmin(steps > 0)) + 1
    raise AdapterError(
        f"{where}: {what} {i + 1}: time stamp {float(t_rel[i]) + origin_s:.9f} s does not come "
        f"after {float(t_rel[i - 1]) + origin_s:.9f} s (a zero header stamp is replaced by the "
        "record time); stamps must increase strictly: allow unsorted input (--allow-unsorted) "
        "to sort them and drop repeated stamps, or use the record clock (--clock record)"
    )


def to_trajectory(
    where: str,
    table: npt.NDArray[np.float64],
    source: PoseSource,
    what: str,
    allow_unsorted: bool,
    origin_s: float,
) -> Trajectory:
    """A planar trajectory of an (N, 4: t, x, y, yaw) table, with the trajectory files'
    rules on stamps; ``where`` and ``what`` name the input in errors."""
    # Messages come in record order, times are seconds into the bag; header stamps that
    # repeat or step back are refused as in trajectory files, or sorted with allow_unsorted.
    # (A TF chain is sampled at sorted stamps; its edges were checked in TfBuffer.chain.)
    if not allow_unsorted:
        check_increasing(where, what, table[:, 0], origin_s)
    return make_trajectory(
        where,
        table[:, 0],
        table[:, 1],
        table[:, 2],
        table[:, 3],
        source=source,
        allow_unsorted=allow_unsorted,
        what=what,
    )
