"""ROS bags (ROS 1 ``.bag``; ROS 2 ``.db3`` and ``.mcap``, as bag folders or single files)
read through ``rosbags``.

What is read is said by an :class:`~mrscore.adapters.profile.AdapterProfile`: maps
(nav_msgs/OccupancyGrid per robot or merged, with map_msgs/OccupancyGridUpdate patches
applied to the latest full map of the topic) and poses (nav_msgs/Odometry,
geometry_msgs/PoseStamped, PoseWithCovarianceStamped, or TF chains such as
``map -> odom -> base_link`` composed from ``/tf`` and ``/tf_static``).

The bag is streamed, so memory does not grow with the bag's length: a map topic keeps only
its latest grid and, per cell, the time the cell first became known (the RunLog's
``first_known_s``), which describes the map at every earlier instant. Full map messages
closer together than the protocol's sampling period are not decoded (the last one always
is); poses are kept, all of them, in compact arrays of doubles.

Times are seconds relative to :attr:`BagContents.time_origin_s`, the first stamp of the
chosen clock seen in the bag (float32 first-known times stay precise that way). ``header``
uses each message's ``header.stamp`` (a zero stamp falls back to the record time and is
counted); ``record`` uses the time the message was written to the bag.

Poses follow the rules of trajectory files: stamps must increase strictly per robot and
source (``allow_unsorted`` sorts them and drops repeats), and an all-zero quaternion is an
error. Map messages must have a positive resolution and a finite origin within
:data:`~mrscore.adapters.map_server.MAX_ORIGIN_M` of their frame. A profile written for the
other ROS generation (``ros``) than the bag's gives an
:class:`~mrscore.adapters.trajectory_files.AdapterWarning`.
"""

from __future__ import annotations

import math
import warnings
from array import array
from collections import deque
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

import numpy as np
import numpy.typing as npt

from mrscore.adapters.map_server import MAX_ORIGIN_M
from mrscore.adapters.profile import (
    MAP_MSGTYPE,
    MAP_UPDATE_MSGTYPE,
    POSE_MSGTYPES,
    AdapterProfile,
)
from mrscore.adapters.trajectory_files import AdapterWarning, make_trajectory
from mrscore.errors import AdapterError
from mrscore.maps.grid import OccupancyGrid
from mrscore.runlog.model import MERGED, MapSnapshot, natural_key
from mrscore.trajectories.trajectory import PoseSource, Trajectory

Clock = Literal["header", "record"]

#: map_msgs/msg/OccupancyGridUpdate is not in rosbags' built-in stores; its definition:
_OCCUPANCY_GRID_UPDATE_MSG = """
std_msgs/Header header
int32 x
int32 y
uint32 width
uint32 height
int8[] data
"""


@dataclass
class BagContents:
    """What a bag holds, in mrscore's terms.

    Attributes:
        maps: one snapshot per map topic (robot name or :data:`MERGED`), at the time of its
            last message, carrying ``first_known_s`` (seconds since ``time_origin_s``).
        trajectories: robot -> pose source -> planar trajectory (seconds since the origin).
        clock: the clock the times come from.
        time_origin_s: the absolute time (s) that all times are relative to.
        notes: counts and choices worth recording in the RunLog (topics used, messages
            decoded and skipped, zero stamps replaced, ...).
        path: the bag read (as given), or None.
        ros: the ROS generation of the bag (1 or 2), or None.
    """

    maps: list[MapSnapshot]
    trajectories: dict[str, dict[PoseSource, Trajectory]]
    clock: Clock
    time_origin_s: float
    notes: dict[str, Any] = field(default_factory=dict)
    path: Path | None = None
    ros: int | None = None
    topics: dict[str, str] = field(default_factory=dict)

    @property
    def robots(self) -> tuple[str, ...]:
        """Robot names found (maps or poses), without :data:`MERGED`, sorted naturally."""
        names = {s.robot for s in self.maps if s.robot != MERGED} | set(self.trajectories)
        return tuple(sorted(names, key=natural_key))


def _typestore(ros: int) -> Any:
    from rosbags.typesys import Stores, get_types_from_msg, get_typestore

    store = get_typestore(Stores.ROS1_NOETIC if ros == 1 else Stores.ROS2_HUMBLE)
    store.register(get_types_from_msg(_OCCUPANCY_GRID_UPDATE_MSG, MAP_UPDATE_MSGTYPE))
    if POSE_MSGTYPES["tf"] not in store.types:  # the ROS 1 store lacks tf2_msgs
        store.register(
            get_types_from_msg("geometry_msgs/TransformStamped[] transforms", POSE_MSGTYPES["tf"])
        )
    return store


#: Storage files of ROS 2 bags, which rosbags also opens alone (without metadata.yaml).
_ROS2_STORAGE = (".db3", ".mcap")


def _bag_paths(path: Path) -> tuple[list[Path], int]:
    """The paths AnyReader opens and the ROS generation (1 or 2).

    A ROS 2 storage file (``.mcap``, ``.db3``) is read through its folder's metadata.yaml
    when there is one (it may split the bag into several files), else on its own: most
    shared recordings are a single ``.mcap``. A folder without metadata.yaml holding one
    storage file is that file.
    """
    if not path.exists():
        raise AdapterError(
            f"{path}: no such bag; give a ROS 1 .bag file, a ROS 2 bag folder or a .mcap/.db3 file"
        )
    if path.is_file() and path.suffix == ".bag":
        return _readable([path]), 1
    if path.is_file() and path.suffix in _ROS2_STORAGE:
        if (path.parent / "metadata.yaml").is_file():
            return _readable([path.parent]), 2
        return _readable([path]), 2
    if path.is_dir():
        if (path / "metadata.yaml").is_file():
            return _readable([path]), 2
        try:
            storage = sorted(p for p in path.iterdir() if p.suffix in _ROS2_STORAGE)
        except OSError as exc:
            raise _no_permission(path, exc) from None
        if len(storage) == 1:
            return _readable(storage), 2
        if storage:
            names = ", ".join(p.name for p in storage[:4]) + (", ..." if len(storage) > 4 else "")
            raise AdapterError(
                f"{path}: folder without metadata.yaml holding {len(storage)} bag files "
                f"({names}); give one of them, or restore metadata.yaml (ros2 bag reindex)"
            )
        raise AdapterError(
            f"{path}: folder without metadata.yaml or a .mcap/.db3 file, so not a ROS 2 bag; "
            "give a bag folder, a .mcap/.db3 file or a ROS 1 .bag file"
        )
    raise AdapterError(
        f"{path}: not a bag; give a ROS 1 .bag file, a ROS 2 bag folder or a .mcap/.db3 file"
    )


def _no_permission(path: Path, exc: OSError) -> AdapterError:
    reason = exc.strerror or type(exc).__name__
    return AdapterError(
        f"{exc.filename or path}: the bag cannot be read ({reason}); give read permission to "
        "it (and to its folder)"
    )


def _readable(paths: list[Path]) -> list[Path]:
    """``paths`` once every file they are made of can be opened (rosbags would report a
    refused file as a corrupt bag)."""
    for path in paths:
        files = [path]
        try:
            if path.is_dir():
                files = [p for p in path.iterdir() if p.is_file()]
            for f in files:
                with f.open("rb"):
                    pass
        except OSError as exc:
            raise _no_permission(path, exc) from None
    return paths


def _unreadable(path: Path, exc: BaseException) -> AdapterError:
    text = " ".join(str(exc).split()) or type(exc).__name__
    if len(text) > 160:
        text = text[:157] + "..."
    return AdapterError(
        f"{path}: the bag cannot be read ({text}); it may be truncated or corrupt: re-record "
        "it, or repair it (rosbag reindex for ROS 1, ros2 bag reindex for ROS 2)"
    )


def _yaw(q: Any) -> float:
    x, y, z, w = float(q.x), float(q.y), float(q.z), float(q.w)
    return math.atan2(2.0 * (w * z + x * y), w * w + x * x - y * y - z * z)


def _zero_quaternion(q: Any) -> bool:
    return float(q.x) == 0.0 and float(q.y) == 0.0 and float(q.z) == 0.0 and float(q.w) == 0.0


def _zero_quaternion_error(where: str) -> AdapterError:
    """An all-zero quaternion is no rotation at all (the TUM reader refuses it too)."""
    return AdapterError(
        f"{where}: the orientation quaternion x y z w is all zeros; the recording holds an "
        "invalid pose (a unit quaternion, 0 0 0 1 for no rotation, is needed): fix the "
        "publisher, or leave the topic out of the profile"
    )


def _ns_text(t_ns: int) -> str:
    """Nanoseconds as exact decimal seconds (a double would round the last digits)."""
    return f"{t_ns // 10**9}.{t_ns % 10**9:09d}"


def _stamp_ns(header: Any) -> int:
    """A header stamp in integer nanoseconds: times stay exact until they are made relative
    to the bag's first stamp (a float of 1.7e9 s resolves only 2.4e-7 s)."""
    return int(header.stamp.sec) * 1_000_000_000 + int(header.stamp.nanosec)


def _msgtype_matches(found: str | None, expected: str) -> bool:
    if found is None:
        return False
    return found.replace("/msg/", "/") == expected.replace("/msg/", "/")


# --------------------------------------------------------------------------- maps


class _MapTrack:
    """The latest grid of one map topic and the first-known time of every cell."""

    def __init__(self, name: str, min_period_s: float, bag: str = "bag") -> None:
        self.name = name
        self.bag = bag
        self.min_period_s = min_period_s
        self.data: npt.NDArray[np.int8] | None = None
        self.resolution_m = 0.0
        self.origin = (0.0, 0.0, 0.0)
        self.first_known: npt.NDArray[np.float32] | None = None
        self.t_last = -math.inf
        self.last_decoded_record = -math.inf
        self.pending: tuple[bytes, str, int] | None = None
        self.decoded = 0
        self.skipped = 0
        self.patches = 0
        self.orphan_patches = 0

    def grid(self) -> OccupancyGrid:
        assert self.data is not None
        return OccupancyGrid(self.data.copy(), self.resolution_m, self.origin)

    def final_first_known(self) -> npt.NDArray[np.float32]:
        """First-known times, NaN for cells the final map does not know (a full map may
        forget cells that a patch or an earlier map knew; the final map decides)."""
        assert self.data is not None and self.first_known is not None
        out = self.first_known.copy()
        out[~self._known(self.data)] = np.nan
        return out

    def _known(self, d: npt.NDArray[np.int8]) -> npt.NDArray[np.bool_]:
        # Known = FREE or OCCUPIED under map_server's thresholds (19.6 %, 65 %), as K(t).
        return (d >= 0) & ((d <= 19) | (d >= 65))

    def full_map(self, msg: Any, t: float) -> None:
        info = msg.info
        rows, cols = int(info.height), int(info.width)
        raw = np.asarray(msg.data, dtype=np.int8)
        where = f"{self.bag}: " + (
            "the merged map" if self.name == MERGED else f"map of {self.name}"
        )
        if raw.size != rows * cols or rows == 0 or cols == 0:
            raise AdapterError(
                f"{where}: a map message has {raw.size} cells for "
                f"{cols} x {rows}; the bag holds a malformed nav_msgs/OccupancyGrid"
            )
        res = float(info.resolution)
        if not (res > 0 and math.isfinite(res)):
            raise AdapterError(
                f"{where}: resolution = {res!r}: a map message needs a "
                "positive resolution in metres"
            )
        pose = info.origin
        origin = (float(pose.position.x), float(pose.position.y), _yaw(pose.orientation))
        if not all(math.isfinite(v) for v in origin) or max(map(abs, origin[:2])) > MAX_ORIGIN_M:
            shown = (float(pose.position.x), float(pose.position.y))
            q = pose.orientation
            raise AdapterError(
                f"{where}: info.origin = position {shown!r}, orientation "
                f"{(float(q.x), float(q.y), float(q.z), float(q.w))!r}: a map message needs a "
                f"finite origin within {MAX_ORIGIN_M:g} m of its frame; the bag holds a corrupt "
                "nav_msgs/OccupancyGrid (re-record it, or leave the topic out of the profile)"
            )
        data = raw.reshape(rows, cols).copy()
        if self.first_known is not None and (
            data.shape != self.first_known.shape
            or origin != self.origin
            or res != self.resolution_m
        ):
            self.first_known = self._reproject(data.shape, res, origin)
        if self.first_known is None:
            self.first_known = np.full(data.shape, np.nan, dtype=np.float32)
        self.data, self.resolution_m, self.origin = data, res, origin
        fk = self.first_known
        fk[self._known(data) & np.isnan(fk)] = np.float32(t)
        self.t_last = max(self.t_last, t)
        self.decoded += 1

    def _reproject(
        self, shape: tuple[int, ...], res: float, origin: tuple[float, float, float]
    ) -> npt.NDArray[np.float32]:
        """First-known times carried over to a map that grew or moved (nearest cell)."""
        assert self.first_known is not None
        old = OccupancyGrid(np.zeros((1, 1), np.int8), self.resolution_m, self.origin)
        new = OccupancyGrid(np.zeros((1, 1), np.int8), res, origin)
        rows, cols = int(shape[0]), int(shape[1])
        out = np.full((rows, cols), np.nan, dtype=np.float32)
        gy, gx = np.mgrid[0:rows, 0:cols]
        wx, wy = new.grid_to_world((gx + 0.5) * res, (gy + 0.5) * res)
        r, c = old.world_to_cell(wx, wy)
        inside = (r >= 0) & (r < self.first_known.shape[0]) & (c >= 0)
        inside &= c < self.first_known.shape[1]
        out[inside] = self.first_known[r[inside], c[inside]]
        return out

    def patch(self, msg: Any, t: float) -> None:
        if self.data is None or self.first_known is None:
            self.orphan_patches += 1
            return
        x0, y0 = int(msg.x), int(msg.y)
        w, h = int(msg.width), int(msg.height)
        vals = np.asarray(msg.data, dtype=np.int8)
        if vals.size != w * h:
            raise AdapterError(
                f"{self.bag}: map updates of {self.name}: a patch has {vals.size} cells for "
                f"{w} x {h}; the bag holds a malformed map_msgs/OccupancyGridUpdate"
            )
        block = vals.reshape(h, w) if w and h else vals.reshape(0, 0)
        # Clip to the map: a patch beyond the latest full map changes only what overlaps.
        r0, c0 = max(y0, 0), max(x0, 0)
        r1 = min(y0 + h, self.data.shape[0])
        c1 = min(x0 + w, self.data.shape[1])
        if r1 <= r0 or c1 <= c0:
            return
        sub = block[r0 - y0 : r1 - y0, c0 - x0 : c1 - x0]
        self.data[r0:r1, c0:c1] = sub
        fk = self.first_known[r0:r1, c0:c1]
        fk[self._known(sub) & np.isnan(fk)] = np.float32(t)
        self.t_last = max(self.t_last, t)
        self.patches += 1


# --------------------------------------------------------------------------- poses


class _Series:
    """A growing table of (t, x, y, yaw) doubles (32 bytes a pose)."""

    def __init__(self) -> None:
        self.values = array("d")

    def add(self, t: float, x: float, y: float, yaw: float) -> None:
        self.values.extend((t, x, y, yaw))

    def __len__(self) -> int:
        return len(self.values) // 4

    def table(self) -> npt.NDArray[np.float64]:
        return np.frombuffer(self.values, dtype=np.float64).reshape(-1, 4).copy()


def _compose(a: npt.NDArray[np.float64], b: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
    """Planar poses a ∘ b, row-wise, columns (x, y, yaw) in columns 1..3 of (N, 4) tables."""
    out = b.copy()
    c, s = np.cos(a[:, 3]), np.sin(a[:, 3])
    out[:, 1] = a[:, 1] + c * b[:, 1] - s * b[:, 2]
    out[:, 2] = a[:, 2] + s * b[:, 1] + c * b[:, 2]
    out[:, 3] = a[:, 3] + b[:, 3]
    return out


def _invert(a: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
    out = a.copy()
    c, s = np.cos(a[:, 3]), np.sin(a[:, 3])
    out[:, 1] = -(c * a[:, 1] + s * a[:, 2])
    out[:, 2] = -(-s * a[:, 1] + c * a[:, 2])
    out[:, 3] = -a[:, 3]
    return out


def _sample(table: npt.NDArray[np.float64], t: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
    """An edge's transform at times ``t``: linear in x, y and unwrapped yaw, held beyond
    its first and last sample."""
    out = np.empty((t.shape[0], 4))
    out[:, 0] = t
    if table.shape[0] == 1:
        out[:, 1:] = table[0, 1:]
        return out
    order = np.argsort(table[:, 0], kind="stable")
    tab = table[order]
    out[:, 1] = np.interp(t, tab[:, 0], tab[:, 1])
    out[:, 2] = np.interp(t, tab[:, 0], tab[:, 2])
    out[:, 3] = np.interp(t, tab[:, 0], np.unwrap(tab[:, 3]))
    return out


class _TfBuffer:
    """Every transform seen on /tf (time series) and /tf_static (latest value)."""

    def __init__(self, bag: str = "bag", allow_unsorted: bool = True) -> None:
        self.bag = bag
        self.allow_unsorted = allow_unsorted
        self.dynamic: dict[tuple[str, str], _Series] = {}
        self.static: dict[tuple[str, str], tuple[float, float, float]] = {}

    def add(
        self,
        msg: Any,
        t_record_ns: int,
        clock: Clock,
        origin: Callable[[int], float],
        static: bool,
    ) -> int:
        zero = 0
        topic = "/tf_static" if static else "/tf"
        for tr in msg.transforms:
            parent = str(tr.header.frame_id).lstrip("/")
            child = str(tr.child_frame_id).lstrip("/")
            q = tr.transform.rotation
            x, y = float(tr.transform.translation.x), float(tr.transform.translation.y)
            if _zero_quaternion(q):
                when = _ns_text(t_record_ns)
                raise _zero_quaternion_error(
                    f"{self.bag}: {topic} {parent} -> {child} at record time {when} s"
                )
            yaw = _yaw(q)
            if static:
                self.static[(parent, child)] = (x, y, yaw)
                continue
            t = t_record_ns
            if clock == "header":
                stamp = _stamp_ns(tr.header)
                if stamp == 0:
                    zero += 1
                else:
                    t = stamp
            self.dynamic.setdefault((parent, child), _Series()).add(origin(t), x, y, yaw)
        return zero

    def frames(self) -> set[str]:
        names: set[str] = set()
        for p, c in list(self.dynamic) + list(self.static):
            names.update((p, c))
        return names

    def chain(
        self, parent: str, child: str, origin_s: float = 0.0
    ) -> npt.NDArray[np.float64] | None:
        """Poses (N, 4: t, x, y, yaw) of ``child`` in ``parent`` at the stamps of the
        fastest dynamic edge of the chain, or None if the frames are not connected.
        ``origin_s``: the absolute time of t = 0 (for messages)."""
        links: dict[str, list[tuple[str, tuple[str, str], bool]]] = {}
        for edge in list(self.dynamic) + list(self.static):
            p, c = edge
            links.setdefault(p, []).append((c, edge, False))
            links.setdefault(c, []).append((p, edge, True))
        prev: dict[str, tuple[str, tuple[str, str], bool]] = {}
        seen = {parent}
        queue = deque([parent])
        while queue:
            node = queue.popleft()
            if node == child:
                break
            for nxt, edge, inverted in links.get(node, []):
                if nxt not in seen:
                    seen.add(nxt)
                    prev[nxt] = (node, edge, inverted)
                    queue.append(nxt)
        if child not in seen or child == parent:
            return None
        path: list[tuple[tuple[str, str], bool]] = []
        node = child
        while node != parent:
            back, edge, inverted = prev[node]
            path.append((edge, inverted))
            node = back
        path.reverse()
        tables = {e: self.dynamic[e].table() for e, _ in path if e in self.dynamic}
        if not tables:
            return None  # only static transforms: no time at which the robot was anywhere
        if not self.allow_unsorted:
            for (p, c), tab in tables.items():
                _check_increasing(f"{self.bag}: /tf {p} -> {c}", "transform", tab[:, 0], origin_s)
        fastest = max(tables, key=lambda e: tables[e].shape[0])
        t = np.sort(tables[fastest][:, 0])
        # Before every link of the chain has spoken, the pose is not defined.
        start = max(float(tab[:, 0].min()) for tab in tables.values())
        t = t[t >= start]
        if t.size == 0:
            return None
        pose = np.zeros((t.shape[0], 4))
        pose[:, 0] = t
        for edge, inverted in path:
            if edge in tables:
                step = _sample(tables[edge], t)
            else:
                step = np.empty((t.shape[0], 4))
                step[:, 0] = t
                step[:, 1:] = self.static[edge]
            pose = _compose(pose, _invert(step) if inverted else step)
        pose[:, 3] = np.arctan2(np.sin(pose[:, 3]), np.cos(pose[:, 3]))
        return pose


# --------------------------------------------------------------------------- reading


@dataclass
class _Handler:
    kind: Literal["map", "patch", "pose", "tf", "tf_static"]
    robot: str
    index: int  # the profile's source index (poses) or 0
    source: PoseSource = "estimate"
    pose_type: str = ""


def robot_sources(profile: AdapterProfile) -> str:
    """The topics (and TF frames) where ``profile`` looks for robots, for messages."""
    parts = [f"{m.topic} (map)" for m in profile.maps if m.role == "per_robot"]
    for pose in profile.poses:
        if pose.type == "tf":
            parts.append(f"{pose.topic} ({pose.parent_frame} -> {pose.child_frame})")
        else:
            parts.append(f"{pose.topic} ({pose.type})")
    return ", ".join(parts) or "no topic"


def list_topics(path: str | Path) -> dict[str, str]:
    """Topics of a bag and their message types (ROS 2 spelling).

    Raises:
        AdapterError: the path is not a readable bag.
    """
    from rosbags.highlevel import AnyReader

    p = Path(path)
    paths, ros = _bag_paths(p)
    try:
        with AnyReader(paths, default_typestore=_typestore(ros)) as reader:
            return {name: str(info.msgtype) for name, info in reader.topics.items()}
    except AdapterError:
        raise
    except Exception as exc:  # rosbags raises many kinds on damaged input; all mean "corrupt"
        raise _unreadable(p, exc) from None


def _match_topics(p: Path, profile: AdapterProfile, topics: dict[str, str]) -> dict[str, _Handler]:
    handlers: dict[str, _Handler] = {}
    listing = ", ".join(f"{n} ({t})" for n, t in sorted(topics.items())) or "none"

    def claim(topic: str, h: _Handler, expected: str) -> None:
        found = topics[topic]
        if not _msgtype_matches(found, expected):
            raise AdapterError(
                f"{p}: topic {topic!r} has type {found}, but profile {profile.name!r} reads "
                f"it as {expected}; fix the topic in the profile or record the right type"
            )
        handlers.setdefault(topic, h)

    def missing(pattern: str, what: str) -> AdapterError:
        return AdapterError(
            f"{p}: no topic matches {pattern!r} ({what}) of profile {profile.name!r}; the bag "
            f"has: {listing}; fix the profile's topic or mark the source required: false"
        )

    for src in profile.maps:
        rx = profile.topic_regex(src.topic)
        hits = [t for t in topics if rx.match(t)]
        if not hits and src.required:
            raise missing(src.topic, "maps")
        for topic in hits:
            m = rx.match(topic)
            assert m is not None
            robot = src.robot_of(m) if src.role == "per_robot" else MERGED
            claim(topic, _Handler("map", robot, 0), MAP_MSGTYPE)
            if src.updates_topic is not None:
                up = src.updates_topic.replace("{robot}", robot).lstrip("/")
                for cand in topics:
                    if cand.lstrip("/") == up:
                        claim(cand, _Handler("patch", robot, 0), MAP_UPDATE_MSGTYPE)
    for i, pose_src in enumerate(profile.poses):
        rx = profile.topic_regex(pose_src.topic)
        hits = [t for t in topics if rx.match(t)]
        if not hits and pose_src.required:
            raise missing(pose_src.topic, f"{pose_src.type} poses")
        for topic in hits:
            m = rx.match(topic)
            assert m is not None
            if pose_src.type == "tf":
                claim(topic, _Handler("tf", "", i, pose_src.source, "tf"), POSE_MSGTYPES["tf"])
                static = "/tf_static" if topic.startswith("/") else "tf_static"
                if static in topics:
                    claim(static, _Handler("tf_static", "", i), POSE_MSGTYPES["tf"])
                continue
            robot = pose_src.robot_of(m)
            claim(
                topic,
                _Handler("pose", robot, i, pose_src.source, pose_src.type),
                POSE_MSGTYPES[pose_src.type],
            )
    if not handlers:
        raise AdapterError(
            f"{p}: no topic of profile {profile.name!r} is in the bag; the bag has: {listing}; "
            "choose the profile of the stack that recorded it, or write one"
        )
    return handlers


def _progress(enabled: bool, total: int, label: str) -> Any:
    """A started rich progress bar on stderr, or None."""
    if not enabled:
        return None
    from rich.console import Console
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn

    progress = Progress(
        TextColumn(label),
        BarColumn(),
        MofNCompleteColumn(),
        transient=True,
        console=Console(stderr=True),
    )
    progress.start()
    progress.add_task(label, total=total)
    return progress


def read_bag(
    path: str | Path,
    profile: AdapterProfile,
    *,
    sampling_rate_hz: float = 5.0,
    clock: Clock | None = None,
    progress: bool | None = None,
    allow_unsorted: bool = False,
) -> BagContents:
    """Read the maps and poses that ``profile`` names from the bag at ``path``.

    Args:
        path: a ROS 1 ``.bag`` file, a ROS 2 bag folder, or a ``.db3``/``.mcap`` file (read
            through the metadata.yaml beside it if there is one, else on its own).
        profile: which topics hold what.
        sampling_rate_hz: full map messages are decoded at most this often per topic
            (the protocol's sampling rate); the last message of each topic always is.
        clock: ``header`` or ``record``; None takes the profile's.
        progress: show a progress bar over the messages (None: when stderr is a terminal).
        allow_unsorted: sort each robot's poses by time and drop repeated stamps, instead of
            raising on a stamp that does not come after the one before (as the trajectory
            file readers do).

    Returns:
        The maps (one first-known snapshot per topic) and trajectories.

    Raises:
        AdapterError: a missing, truncated or corrupt bag, an empty bag, a topic of the
            profile that is missing or of the wrong type, malformed messages.
    """
    import sys

    from rosbags.highlevel import AnyReader

    p = Path(path)
    use_clock: Clock = clock if clock is not None else profile.clock
    if not (sampling_rate_hz > 0 and math.isfinite(sampling_rate_hz)):
        raise AdapterError(
            f"sampling_rate_hz = {sampling_rate_hz!r}: must be a positive number of hertz"
        )
    paths, ros = _bag_paths(p)
    if profile.ros != "any" and profile.ros != ros:
        warnings.warn(
            f"{p}: a ROS {ros} bag read with profile {profile.name!r}, which is written for "
            f"ROS {profile.ros} (ros: {profile.ros}); check that its topics, frames and clock "
            f"fit the bag, or use a profile for ROS {ros}",
            AdapterWarning,
            stacklevel=2,
        )
    show = sys.stderr.isatty() if progress is None else progress
    min_period = 1.0 / sampling_rate_hz
    tracks: dict[str, _MapTrack] = {}
    series: dict[tuple[str, int], _Series] = {}
    tf = _TfBuffer(str(p), allow_unsorted)
    origin_holder: list[int] = []  # the first stamp, ns
    zero_stamps = 0
    decoded_total = 0

    def rel(t_ns: int) -> float:
        if not origin_holder:
            origin_holder.append(t_ns)
        return (t_ns - origin_holder[0]) / 1e9  # exact to the nanosecond

    try:
        with AnyReader(paths, default_typestore=_typestore(ros)) as reader:
            topics = {name: str(info.msgtype) for name, info in reader.topics.items()}
            if reader.message_count == 0:
                raise AdapterError(
                    f"{p}: the bag holds no messages; record the run again with the map and "
                    "pose topics"
                )
            handlers = _match_topics(p, profile, topics)
            conns = [c for c in reader.connections if c.topic in handlers]
            total = sum(
                int(info.msgcount) for name, info in reader.topics.items() if name in handlers
            )
            bar = _progress(show, total, f"reading {p.name}")
            count = 0

            def decode(raw: bytes, msgtype: str) -> Any:
                nonlocal decoded_total
                decoded_total += 1
                return reader.deserialize(raw, msgtype)

            def stamp_of(msg: Any, t_rec_ns: int) -> int:
                nonlocal zero_stamps
                if use_clock == "record":
                    return t_rec_ns
                stamp = _stamp_ns(msg.header)
                if stamp == 0:
                    zero_stamps += 1
                    return t_rec_ns
                return stamp

            def flush(track: _MapTrack) -> None:
                if track.pending is None:
                    return
                raw, msgtype, pending_ns = track.pending
                track.pending = None
                msg = decode(raw, msgtype)
                track.full_map(msg, rel(stamp_of(msg, pending_ns)))

            messages: Iterator[tuple[Any, int, bytes]] = reader.messages(connections=conns)
            for conn, t_ns, raw in messages:
                count += 1
                if bar is not None and count % 200 == 0:
                    bar.update(bar.task_ids[0], completed=count)
                h = handlers[conn.topic]
                t_rec = t_ns * 1e-9
                if h.kind == "map":
                    track = tracks.setdefault(h.robot, _MapTrack(h.robot, min_period, str(p)))
                    if t_rec - track.last_decoded_record < min_period:
                        if track.pending is not None:
                            track.skipped += 1
                        track.pending = (bytes(raw), conn.msgtype, t_ns)
                        continue
                    if track.pending is not None:
                        track.skipped += 1
                    track.pending = None
                    track.last_decoded_record = t_rec
                    msg = decode(raw, conn.msgtype)
                    track.full_map(msg, rel(stamp_of(msg, t_ns)))
                elif h.kind == "patch":
                    track = tracks.setdefault(h.robot, _MapTrack(h.robot, min_period, str(p)))
                    flush(track)
                    msg = decode(raw, conn.msgtype)
                    track.patch(msg, rel(stamp_of(msg, t_ns)))
                elif h.kind in ("tf", "tf_static"):
                    msg = decode(raw, conn.msgtype)
                    zero_stamps += tf.add(msg, t_ns, use_clock, rel, h.kind == "tf_static")
                else:
                    msg = decode(raw, conn.msgtype)
                    t = rel(stamp_of(msg, t_ns))
                    pose = msg.pose if h.pose_type == "pose_stamped" else msg.pose.pose
                    if _zero_quaternion(pose.orientation):
                        raise _zero_quaternion_error(
                            f"{p}: {conn.topic} at record time {_ns_text(t_ns)} s"
                        )
                    yaw = _yaw(pose.orientation)
                    series.setdefault((h.robot, h.index), _Series()).add(
                        t, float(pose.position.x), float(pose.position.y), yaw
                    )
            for track in tracks.values():
                flush(track)
            if bar is not None:
                bar.stop()
    except AdapterError:
        raise
    except Exception as exc:  # rosbags raises many kinds on damaged input; all mean "corrupt"
        raise _unreadable(p, exc) from None

    maps = [
        MapSnapshot(t_s=tr.t_last, robot=name, grid=tr.grid(), first_known_s=tr.final_first_known())
        for name, tr in tracks.items()
        if tr.data is not None
    ]
    origin_s = origin_holder[0] / 1e9 if origin_holder else 0.0
    trajectories = _trajectories(p, profile, series, tf, allow_unsorted, origin_s)
    if not maps and not trajectories:
        raise AdapterError(
            f"{p}: the topics of profile {profile.name!r} hold no map and no pose; check the "
            "topics and frames of the profile against the bag"
        )
    notes: dict[str, Any] = {
        "bag": p.name,
        "topics_read": sorted(handlers),
        "messages_decoded": decoded_total,
        "map_messages_skipped": sum(t.skipped for t in tracks.values()),
        "map_patches_applied": sum(t.patches for t in tracks.values()),
    }
    orphans = sum(t.orphan_patches for t in tracks.values())
    if orphans:
        notes["map_patches_before_first_map"] = orphans
    if zero_stamps:
        notes["zero_header_stamps_replaced_by_record_time"] = zero_stamps
    return BagContents(
        maps=maps,
        trajectories=trajectories,
        clock=use_clock,
        time_origin_s=origin_s,
        notes=notes,
        path=p,
        ros=ros,
        topics=topics,
    )


def _trajectories(
    p: Path,
    profile: AdapterProfile,
    series: dict[tuple[str, int], _Series],
    tf: _TfBuffer,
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
                out.setdefault(robot, {})[src.source] = _to_trajectory(
                    f"{p}: /tf {parent} -> {frame}", table, src.source, "pose", True, origin_s
                )
            continue
        for (robot, index), s in sorted(series.items()):
            if index != i or src.source in out.get(robot, {}):
                continue
            topic = src.topic.replace("{robot}", robot)
            out.setdefault(robot, {})[src.source] = _to_trajectory(
                f"{p}: {topic}", s.table(), src.source, "message", allow_unsorted, origin_s
            )
    return out


def _check_increasing(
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


def _to_trajectory(
    where: str,
    table: npt.NDArray[np.float64],
    source: PoseSource,
    what: str,
    allow_unsorted: bool,
    origin_s: float,
) -> Trajectory:
    # Messages come in record order, times are seconds into the bag; header stamps that
    # repeat or step back are refused as in trajectory files, or sorted with allow_unsorted.
    # (A TF chain is sampled at sorted stamps; its edges were checked in _TfBuffer.chain.)
    if not allow_unsorted:
        _check_increasing(where, what, table[:, 0], origin_s)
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


__all__ = ["BagContents", "Clock", "list_topics", "natural_key", "read_bag", "robot_sources"]
