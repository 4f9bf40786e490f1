"""EuRoC MAV ground truth (``state_groundtruth_estimate0/data.csv``): ``#timestamp [ns],
p_RS_R_x [m], p_RS_R_y [m], p_RS_R_z [m], q_RS_w [], q_RS_x [], q_RS_y [], q_RS_z [], ...``
(velocities and biases after that are ignored)."""

from __future__ import annotations

import re
from pathlib import Path

from mrscore.adapters._scan import first_data_line, read_numbers, read_table
from mrscore.adapters.poses import (
    FileFormat,
    ReadOptions,
    make_trajectory,
    planarity_warning,
    quaternion_tilt_cos,
    quaternion_yaw,
)
from mrscore.errors import AdapterError
from mrscore.trajectories.trajectory import PoseSource, Trajectory

RULE = (
    "an EuRoC ground-truth line has at least 8 comma-separated numbers "
    "(timestamp [ns], p_RS_R_x, p_RS_R_y, p_RS_R_z, q_RS_w, q_RS_x, q_RS_y, q_RS_z, ...)"
)


def read_euroc(
    path: str | Path, *, source: PoseSource = "ground_truth", allow_unsorted: bool = False
) -> Trajectory:
    """Read an EuRoC MAV ground-truth CSV.

    Raises:
        AdapterError: a line without the leading 8 numbers, or invalid poses.
    """
    p = Path(path)
    buf = read_table(p, "EuRoC ground-truth")
    first = first_data_line(buf, skip_comments=True)
    if first is None:
        raise AdapterError(f"{p}: holds no poses; {RULE}")
    ncols = len([f for f in re.split(rb"[,\s]+", first[1].strip()) if f])
    if ncols < 8:
        raise AdapterError(f"{p}:{first[0]}: {RULE}, found {ncols}")
    rule = RULE.replace("at least 8", f"{ncols}")
    table = read_numbers(p, buf, ncols=ncols, rule=rule, comma=True)
    v = table.values
    qw, qx, qy, qz = v[:, 4], v[:, 5], v[:, 6], v[:, 7]
    traj = make_trajectory(
        p,
        v[:, 0] * 1e-9,
        v[:, 1],
        v[:, 2],
        quaternion_yaw(qx, qy, qz, qw),
        line_of=table.line_of,
        source=source,
        allow_unsorted=allow_unsorted,
    )
    planarity_warning(p, v[:, 3], quaternion_tilt_cos(qx, qy, qz, qw))
    return traj


def _read(path: Path, options: ReadOptions) -> Trajectory:
    return read_euroc(path, source=options.source, allow_unsorted=options.allow_unsorted)


def _sniff(head: bytes) -> bool:
    return head.lstrip().lower().startswith(b"#timestamp")


FORMAT = FileFormat(read=_read, suffixes=(".csv",), sniff=_sniff)
