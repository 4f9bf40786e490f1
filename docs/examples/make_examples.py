"""Make the sample recording in ``docs/examples/maze-n2/`` from a simulated run.

The reference simulator runs ``paper2015/maze-n2-v1`` (two robots) for a short while, and its
RunLog is written out the way a ROS stack would have recorded it:

- ``run.bag``: a ROS 1 bag (bz2-compressed) for the ``explore_lite_multirobot_map_merge``
  profile: each robot's map on ``/robot_N/map`` (frame ``robot_N/map``), the merged map on
  ``/map`` (frame ``map``), and the poses as TF ``robot_N/map -> robot_N/odom ->
  robot_N/base_link`` on ``/tf``;
- ``rosbag2_run/``: the same as a ROS 2 bag folder (mcap storage, ``metadata.yaml``) for the
  ``m_explore_ros2_slam_toolbox`` profile;
- ``final_map.yaml`` + ``.pgm`` (the merged map at the end), ``robot_0_map.yaml`` and
  ``robot_1_map.yaml`` (each robot's own map) as map_server writes them;
- ``robot_0.tum``, ``robot_1.tum``: each robot's estimated poses.

To keep the files small, the maps are coarse (0.4 m cells, cropped to their known part) and
published every ``MAP_PERIOD_S`` seconds, poses at ``POSE_RATE_HZ``. The maps' frames are
the ground truth's world frame (the robots' start poses were given to the SLAM and to
map_merge), so the files score with ``--align none``. Run from the repository root:

    python docs/examples/make_examples.py
"""

from __future__ import annotations

import math
import shutil
from pathlib import Path
from typing import Any

import numpy as np

import mrscore
from mrscore.adapters.map_writing import write_map
from mrscore.adapters.tum_file import write_tum
from mrscore.maps.grid import OccupancyGrid
from mrscore.runlog.model import MERGED
from mrscore.trajectories.trajectory import Trajectory

SETUP = "paper2015/maze-n2-v1"
SEED = 2015
DURATION_S = 90.0
MAP_PERIOD_S = 30.0
POSE_RATE_HZ = 2.0
COARSEN = 2  # simulator cells per map cell along each axis
#: The recording's clock: seconds since the epoch at the run's start.
EPOCH_S = 1_700_000_000
OUT = Path(__file__).resolve().parent / "maze-n2"


def coarse(grid: OccupancyGrid, known: np.ndarray) -> OccupancyGrid:
    """``grid`` with only ``known`` cells, COARSEN x COARSEN cells merged into one (occupied
    wins over free, free over unknown) and cropped to its known part."""
    data = np.where(known, grid.data, -1).astype(np.int8)
    rows, cols = (s // COARSEN * COARSEN for s in data.shape)
    blocks = data[:rows, :cols].reshape(rows // COARSEN, COARSEN, cols // COARSEN, COARSEN)
    occupied = (blocks >= 65).any(axis=(1, 3))
    free = ((blocks >= 0) & (blocks < 20)).any(axis=(1, 3))
    out = np.full(occupied.shape, -1, dtype=np.int8)
    out[free] = 0
    out[occupied] = 100
    ks = np.flatnonzero((out >= 0).any(axis=1))
    kc = np.flatnonzero((out >= 0).any(axis=0))
    r0, r1, c0, c1 = ks[0], ks[-1] + 1, kc[0], kc[-1] + 1
    res = grid.resolution_m * COARSEN
    x0, y0, _ = grid.origin
    return OccupancyGrid(
        np.ascontiguousarray(out[r0:r1, c0:c1]), res, (x0 + c0 * res, y0 + r0 * res, 0.0)
    )


def snapshots(log: Any) -> dict[str, list[tuple[float, OccupancyGrid]]]:
    """Each map (robots' and merged) every MAP_PERIOD_S seconds, from the first-known times."""
    times = np.arange(MAP_PERIOD_S, DURATION_S + 1e-9, MAP_PERIOD_S)
    out: dict[str, list[tuple[float, OccupancyGrid]]] = {}
    for snap in log.maps:
        first = snap.first_known_s
        out[snap.robot] = [(float(t), coarse(snap.grid, first <= t)) for t in times]
    return out


def resample(traj: Trajectory) -> Trajectory:
    """The poses at POSE_RATE_HZ (the nearest earlier pose of the run)."""
    t = np.arange(0.0, float(traj.t_s[-1]) + 1e-9, 1.0 / POSE_RATE_HZ)
    i = np.clip(np.searchsorted(traj.t_s, t, side="right") - 1, 0, len(traj) - 1)
    return Trajectory(t, traj.xy_m[i], traj.yaw_rad[i], traj.source)


# ---- ROS messages, built with rosbags' type store ---------------------------------------


def typestore(ros: int) -> Any:
    """rosbags' message types of ROS 1 Noetic or ROS 2 Humble, with tf2_msgs/TFMessage."""
    from rosbags.typesys import Stores, get_types_from_msg, get_typestore

    ts = get_typestore(Stores.ROS1_NOETIC if ros == 1 else Stores.ROS2_HUMBLE)
    if "tf2_msgs/msg/TFMessage" not in ts.types:
        msg = "geometry_msgs/TransformStamped[] transforms"
        ts.register(get_types_from_msg(msg, "tf2_msgs/msg/TFMessage"))
    return ts


def _stamp(ts: Any, t_s: float) -> Any:
    ns = round((EPOCH_S + t_s) * 1e9)
    return ts.types["builtin_interfaces/msg/Time"](sec=ns // 10**9, nanosec=ns % 10**9)


def _header(ts: Any, t_s: float, frame: str) -> Any:
    header = ts.types["std_msgs/msg/Header"]
    if "seq" in header.__dataclass_fields__:  # ROS 1
        return header(seq=0, stamp=_stamp(ts, t_s), frame_id=frame)
    return header(stamp=_stamp(ts, t_s), frame_id=frame)


def _quat(ts: Any, yaw: float) -> Any:
    q = ts.types["geometry_msgs/msg/Quaternion"]
    return q(x=0.0, y=0.0, z=math.sin(yaw / 2), w=math.cos(yaw / 2))


def grid_msg(ts: Any, grid: OccupancyGrid, t_s: float, frame: str) -> Any:
    g = ts.types
    x, y, yaw = grid.origin
    pose = g["geometry_msgs/msg/Pose"](
        position=g["geometry_msgs/msg/Point"](x=x, y=y, z=0.0), orientation=_quat(ts, yaw)
    )
    info = g["nav_msgs/msg/MapMetaData"](
        map_load_time=_stamp(ts, t_s),
        resolution=grid.resolution_m,
        width=grid.cols,
        height=grid.rows,
        origin=pose,
    )
    return g["nav_msgs/msg/OccupancyGrid"](
        header=_header(ts, t_s, frame), info=info, data=grid.data.ravel()
    )


def tf_msg(ts: Any, edges: list[tuple[str, str, float, float, float]], t_s: float) -> Any:
    g = ts.types
    transforms = [
        g["geometry_msgs/msg/TransformStamped"](
            header=_header(ts, t_s, parent),
            child_frame_id=child,
            transform=g["geometry_msgs/msg/Transform"](
                translation=g["geometry_msgs/msg/Vector3"](x=x, y=y, z=0.0),
                rotation=_quat(ts, yaw),
            ),
        )
        for parent, child, x, y, yaw in edges
    ]
    return g["tf2_msgs/msg/TFMessage"](transforms=transforms)


def messages(
    ts: Any, maps: dict[str, list[tuple[float, OccupancyGrid]]], poses: dict[str, Trajectory]
) -> list[tuple[float, str, str, Any]]:
    """(time, topic, type, message) of the whole recording, in time order."""
    out: list[tuple[float, str, str, Any]] = []
    for robot, snaps in maps.items():
        topic, frame = ("/map", "map") if robot == MERGED else (f"/{robot}/map", f"{robot}/map")
        for t, grid in snaps:
            out.append((t, topic, "nav_msgs/msg/OccupancyGrid", grid_msg(ts, grid, t, frame)))
    for robot, traj in poses.items():
        for t, (x, y), yaw in zip(traj.t_s, traj.xy_m, traj.yaw_rad, strict=True):
            edges = [
                (f"{robot}/map", f"{robot}/odom", 0.0, 0.0, 0.0),
                (f"{robot}/odom", f"{robot}/base_link", float(x), float(y), float(yaw)),
            ]
            out.append((float(t), "/tf", "tf2_msgs/msg/TFMessage", tf_msg(ts, edges, t)))
    out.sort(key=lambda m: m[0])
    return out


def write_ros1(path: Path, maps: Any, poses: Any) -> None:
    from rosbags.rosbag1 import Writer

    ts = typestore(1)
    path.unlink(missing_ok=True)
    writer = Writer(path)
    writer.set_compression(Writer.CompressionFormat.BZ2)
    with writer:
        conns: dict[str, Any] = {}
        for t, topic, msgtype, msg in messages(ts, maps, poses):
            if topic not in conns:
                conns[topic] = writer.add_connection(topic, msgtype, typestore=ts)
            ns = round((EPOCH_S + t) * 1e9)
            writer.write(conns[topic], ns, ts.serialize_ros1(msg, msgtype))


def write_ros2(path: Path, maps: Any, poses: Any) -> None:
    from rosbags.rosbag2 import StoragePlugin, Writer

    ts = typestore(2)
    shutil.rmtree(path, ignore_errors=True)
    with Writer(path, version=9, storage_plugin=StoragePlugin.MCAP) as writer:
        conns: dict[str, Any] = {}
        for t, topic, msgtype, msg in messages(ts, maps, poses):
            if topic not in conns:
                conns[topic] = writer.add_connection(topic, msgtype, typestore=ts)
            ns = round((EPOCH_S + t) * 1e9)
            writer.write(conns[topic], ns, ts.serialize_cdr(msg, msgtype))


def main(out: Path = OUT) -> Path:
    """Simulate the run and write the sample into ``out``; returns ``out``."""
    setup = mrscore.load_setup(SETUP)
    short = setup.protocol.model_copy(update={"timeout_s": DURATION_S})
    setup = setup.model_copy(update={"protocol": short})
    log = mrscore.simulate(setup, seed=SEED)
    out.mkdir(exist_ok=True)
    maps = snapshots(log)
    poses = {r: resample(log.trajectories[r]["estimate"]) for r in log.meta.robots}
    write_ros1(out / "run.bag", maps, poses)
    write_ros2(out / "rosbag2_run", maps, poses)
    write_map(maps[MERGED][-1][1], out / "final_map.yaml")
    for robot, traj in poses.items():
        write_map(maps[robot][-1][1], out / f"{robot}_map.yaml")
        # the TUM files use the bag's clock, as a recording's poses would
        stamped = Trajectory(traj.t_s + EPOCH_S, traj.xy_m, traj.yaw_rad, traj.source)
        write_tum(stamped, out / f"{robot}.tum")
    total = sum(p.stat().st_size for p in out.rglob("*") if p.is_file())
    print(f"wrote {out} ({total // 1024} KB)")
    return out


if __name__ == "__main__":
    main()
