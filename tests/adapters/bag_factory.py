"""Write tiny real bags (ROS 1 .bag, ROS 2 sqlite3 and mcap) with rosbags' writers.

The scene: two robots ``robot_1`` and ``robot_2``, each with a growing per-robot map on
``/robot_N/map``, odometry on ``/robot_N/odom``, TF ``robot_N/map -> robot_N/odom`` (static)
and ``robot_N/odom -> robot_N/base_link`` (dynamic), plus a merged ``/map`` and one
OccupancyGridUpdate patch on ``/robot_1/map_updates``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from rosbags.typesys import Stores, get_types_from_msg, get_typestore

UPDATE_MSG = """
std_msgs/Header header
int32 x
int32 y
uint32 width
uint32 height
int8[] data
"""

#: Record times of the messages start here (ns).
RECORD_START_NS = 1_700_000_000 * 10**9
#: Map header stamps lag their record time by 0.25 s (SLAM publishes late); poses do not.
HEADER_OFFSET_S = -0.25


def store(ros: int) -> Any:
    ts = get_typestore(Stores.ROS1_NOETIC if ros == 1 else Stores.ROS2_HUMBLE)
    ts.register(get_types_from_msg(UPDATE_MSG, "map_msgs/msg/OccupancyGridUpdate"))
    if "tf2_msgs/msg/TFMessage" not in ts.types:
        ts.register(
            get_types_from_msg(
                "geometry_msgs/TransformStamped[] transforms", "tf2_msgs/msg/TFMessage"
            )
        )
    return ts


@dataclass
class Message:
    topic: str
    msgtype: str
    t_record_ns: int
    build: Any  # callable(typestore) -> message object


@dataclass
class Scene:
    messages: list[Message] = field(default_factory=list)

    def add(self, topic: str, msgtype: str, t_record_ns: int, build: Any) -> None:
        self.messages.append(Message(topic, msgtype, t_record_ns, build))


def _header(ts: Any, t_s: float, frame: str) -> Any:
    """A header stamped ``t_s`` seconds, or exactly ``t_s`` nanoseconds when it is an int."""
    if isinstance(t_s, int):
        sec, nanosec = divmod(t_s, 1_000_000_000)
    else:
        sec = math.floor(t_s)
        nanosec = min(round((t_s - sec) * 1e9), 999_999_999)
    header = ts.types["std_msgs/msg/Header"]
    stamp = ts.types["builtin_interfaces/msg/Time"](sec=sec, nanosec=nanosec)
    if "seq" in header.__dataclass_fields__:  # ROS 1 headers carry a sequence number
        return header(seq=0, stamp=stamp, frame_id=frame)
    return header(stamp=stamp, frame_id=frame)


def _pose(ts: Any, x: float, y: float, yaw: float) -> Any:
    g = ts.types
    return g["geometry_msgs/msg/Pose"](
        position=g["geometry_msgs/msg/Point"](x=x, y=y, z=0.0),
        orientation=g["geometry_msgs/msg/Quaternion"](
            x=0.0, y=0.0, z=math.sin(yaw / 2), w=math.cos(yaw / 2)
        ),
    )


def grid_msg(
    data: np.ndarray, res: float, origin: tuple[float, float, float], t_s: float, frame: str
) -> Any:
    def build(ts: Any) -> Any:
        g = ts.types
        info = g["nav_msgs/msg/MapMetaData"](
            map_load_time=g["builtin_interfaces/msg/Time"](sec=0, nanosec=0),
            resolution=res,
            width=data.shape[1],
            height=data.shape[0],
            origin=_pose(ts, *origin),
        )
        return g["nav_msgs/msg/OccupancyGrid"](
            header=_header(ts, t_s, frame), info=info, data=data.astype(np.int8).ravel()
        )

    return build


def update_msg(x: int, y: int, block: np.ndarray, t_s: float) -> Any:
    def build(ts: Any) -> Any:
        return ts.types["map_msgs/msg/OccupancyGridUpdate"](
            header=_header(ts, t_s, "map"),
            x=x,
            y=y,
            width=block.shape[1],
            height=block.shape[0],
            data=block.astype(np.int8).ravel(),
        )

    return build


def odom_msg(x: float, y: float, yaw: float, t_s: float, frame: str) -> Any:
    def build(ts: Any) -> Any:
        g = ts.types
        cov = np.zeros(36)
        twist = g["geometry_msgs/msg/TwistWithCovariance"](
            twist=g["geometry_msgs/msg/Twist"](
                linear=g["geometry_msgs/msg/Vector3"](x=0.0, y=0.0, z=0.0),
                angular=g["geometry_msgs/msg/Vector3"](x=0.0, y=0.0, z=0.0),
            ),
            covariance=cov,
        )
        return g["nav_msgs/msg/Odometry"](
            header=_header(ts, t_s, frame),
            child_frame_id="base_link",
            pose=g["geometry_msgs/msg/PoseWithCovariance"](
                pose=_pose(ts, x, y, yaw), covariance=cov
            ),
            twist=twist,
        )

    return build


def pose_stamped_msg(x: float, y: float, yaw: float, t_s: float) -> Any:
    def build(ts: Any) -> Any:
        return ts.types["geometry_msgs/msg/PoseStamped"](
            header=_header(ts, t_s, "map"), pose=_pose(ts, x, y, yaw)
        )

    return build


def pose_cov_msg(x: float, y: float, yaw: float, t_s: float) -> Any:
    def build(ts: Any) -> Any:
        g = ts.types
        return g["geometry_msgs/msg/PoseWithCovarianceStamped"](
            header=_header(ts, t_s, "map"),
            pose=g["geometry_msgs/msg/PoseWithCovariance"](
                pose=_pose(ts, x, y, yaw), covariance=np.zeros(36)
            ),
        )

    return build


def tf_msg(edges: Sequence[tuple[str, str, float, float, float]], t_s: float) -> Any:
    def build(ts: Any) -> Any:
        g = ts.types
        transforms = []
        for parent, child, x, y, yaw in edges:
            transforms.append(
                g["geometry_msgs/msg/TransformStamped"](
                    header=_header(ts, t_s, parent),
                    child_frame_id=child,
                    transform=g["geometry_msgs/msg/Transform"](
                        translation=g["geometry_msgs/msg/Vector3"](x=x, y=y, z=0.0),
                        rotation=g["geometry_msgs/msg/Quaternion"](
                            x=0.0, y=0.0, z=math.sin(yaw / 2), w=math.cos(yaw / 2)
                        ),
                    ),
                )
            )
        return g["tf2_msgs/msg/TFMessage"](transforms=transforms)

    return build


def write_bag(path: Path, scene: Scene, kind: str) -> Path:
    """Write ``scene`` as ``kind`` (``ros1``, ``sqlite3`` or ``mcap``); returns the bag path."""
    msgs = sorted(scene.messages, key=lambda m: m.t_record_ns)
    if kind == "ros1":
        from rosbags.rosbag1 import Writer as Writer1

        ts = store(1)
        with Writer1(path) as writer:
            conns: dict[str, Any] = {}
            for m in msgs:
                if m.topic not in conns:
                    conns[m.topic] = writer.add_connection(m.topic, m.msgtype, typestore=ts)
                raw = ts.serialize_ros1(m.build(ts), m.msgtype)
                writer.write(conns[m.topic], m.t_record_ns, raw)
        return path
    from rosbags.rosbag2 import StoragePlugin
    from rosbags.rosbag2 import Writer as Writer2

    ts = store(2)
    plugin = StoragePlugin.MCAP if kind == "mcap" else StoragePlugin.SQLITE3
    with Writer2(path, version=9, storage_plugin=plugin) as writer:
        conns = {}
        for m in msgs:
            if m.topic not in conns:
                conns[m.topic] = writer.add_connection(m.topic, m.msgtype, typestore=ts)
            raw = ts.serialize_cdr(m.build(ts), m.msgtype)
            writer.write(conns[m.topic], m.t_record_ns, raw)
    return path


def two_robot_scene(map_period_s: float = 1.0, duration_s: float = 4.0) -> Scene:
    """The standard two-robot scene (see the module docstring).

    Robot k (1 or 2) drives along +x at 0.5 m/s from (0, k) for ``duration_s``: odometry and
    TF at 10 Hz, PoseStamped on /robot_k/pose and PoseWithCovarianceStamped on
    /robot_k/amcl_pose at 2 Hz (y = k + 10 and k + 20, to tell the sources apart). Its map
    (resolution 0.5 m) is published every ``map_period_s``, the i-th at record time
    i * map_period_s: 4 + i cells wide, columns up to 2 + i known (row 0 occupied); from
    i = 2 on the origin is 1 cell further to -x (the map grew that way) and column 0 is
    unknown. The merged map is published once at the end. After the last map, at
    ``duration_s + 0.5``, a patch on robot_1 marks cell (row 3, col 0) occupied.
    """
    s = Scene()
    t0 = RECORD_START_NS
    step = int(0.1 * 1e9)
    n_odom = int(duration_s / 0.1) + 1
    for k in (1, 2):
        for i in range(n_odom):
            t_rec = t0 + i * step
            t_head = t_rec * 1e-9
            x = 0.5 * i * 0.1
            s.add(
                f"/robot_{k}/odom",
                "nav_msgs/msg/Odometry",
                t_rec,
                odom_msg(x, float(k), 0.0, t_head, f"robot_{k}/odom"),
            )
            # base_link in odom: the same pose shifted back, odom sits at (0, k) in map
            s.add(
                "/tf",
                "tf2_msgs/msg/TFMessage",
                t_rec + 1000 * k,
                tf_msg([(f"robot_{k}/odom", f"robot_{k}/base_link", x, 0.0, 0.0)], t_head),
            )
            if i % 5 == 0:
                s.add(
                    f"/robot_{k}/pose",
                    "geometry_msgs/msg/PoseStamped",
                    t_rec + 3,
                    pose_stamped_msg(x, k + 10.0, 0.0, t_head),
                )
                s.add(
                    f"/robot_{k}/amcl_pose",
                    "geometry_msgs/msg/PoseWithCovarianceStamped",
                    t_rec + 5,
                    pose_cov_msg(x, k + 20.0, 0.0, t_head),
                )
        s.add(
            "/tf_static",
            "tf2_msgs/msg/TFMessage",
            t0 + 10 * k,
            tf_msg([(f"robot_{k}/map", f"robot_{k}/odom", 0.0, float(k), 0.0)], t0 * 1e-9),
        )
        n_maps = int(duration_s / map_period_s) + 1
        for i in range(n_maps):
            t_rec = t0 + int(i * map_period_s * 1e9) + 500 * k
            t_head = t_rec * 1e-9 + HEADER_OFFSET_S
            shift = 1 if i >= 2 else 0
            width = 4 + i
            data = np.full((4, width), -1, dtype=np.int8)
            data[:, shift : shift + 2 + i] = 0
            data[0, shift : shift + 2 + i] = 100
            origin = (-0.5 * shift, 0.0, 0.0)
            s.add(
                f"/robot_{k}/map",
                "nav_msgs/msg/OccupancyGrid",
                t_rec,
                grid_msg(data, 0.5, origin, t_head, f"robot_{k}/map"),
            )
    # the patch: row 3, col 0 of robot_1's latest map becomes occupied after the last map
    t_rec = t0 + int((duration_s + 0.5) * 1e9)
    s.add(
        "/robot_1/map_updates",
        "map_msgs/msg/OccupancyGridUpdate",
        t_rec,
        update_msg(0, 3, np.array([[100]]), t_rec * 1e-9 + HEADER_OFFSET_S),
    )
    merged = np.zeros((6, 8), dtype=np.int8)
    merged[0, :] = 100
    t_rec = t0 + int(duration_s * 1e9) + 7
    s.add(
        "/map",
        "nav_msgs/msg/OccupancyGrid",
        t_rec,
        grid_msg(merged, 0.5, (0.0, 0.0, 0.0), t_rec * 1e-9 + HEADER_OFFSET_S, "world"),
    )
    return s
