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
:data:`~mrscore.adapters.map_yaml.MAX_ORIGIN_M` of their frame. A profile written for the
other ROS generation (``ros``) than the bag's gives an
:class:`~mrscore.adapters.trajectory_files.AdapterWarning`.

This module holds the read loop; the parts it drives live beside it: opening bags
(:mod:`~mrscore.adapters.bag_files`), message fields (:mod:`~mrscore.adapters.ros_messages`),
topic matching (:mod:`~mrscore.adapters.bag_topics`), map tracks
(:mod:`~mrscore.adapters.bag_maps`), pose series (:mod:`~mrscore.adapters.bag_poses`) and the
TF tree (:mod:`~mrscore.adapters.tf`).
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from mrscore.adapters.bag_files import bag_paths, typestore, unreadable_bag
from mrscore.adapters.bag_maps import MapTrack
from mrscore.adapters.bag_poses import PoseSeries, bag_trajectories
from mrscore.adapters.bag_topics import match_topics, robot_sources
from mrscore.adapters.profile import AdapterProfile
from mrscore.adapters.ros_messages import (
    Clock,
    is_zero_quaternion,
    ns_text,
    stamp_ns,
    yaw_of,
    zero_quaternion_error,
)
from mrscore.adapters.tf import TfBuffer
from mrscore.adapters.trajectory_files import AdapterWarning
from mrscore.errors import AdapterError
from mrscore.runlog.model import MERGED, MapSnapshot, natural_key
from mrscore.trajectories.trajectory import PoseSource, Trajectory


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


def list_topics(path: str | Path) -> dict[str, str]:
    """Topics of a bag and their message types (ROS 2 spelling).

    Raises:
        AdapterError: the path is not a readable bag.
    """
    from rosbags.highlevel import AnyReader

    p = Path(path)
    paths, ros = bag_paths(p)
    try:
        with AnyReader(paths, default_typestore=typestore(ros)) as reader:
            return {name: str(info.msgtype) for name, info in reader.topics.items()}
    except AdapterError:
        raise
    except Exception as exc:  # rosbags raises many kinds on damaged input; all mean "corrupt"
        raise unreadable_bag(p, exc) from None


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
    paths, ros = bag_paths(p)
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
    tracks: dict[str, MapTrack] = {}
    series: dict[tuple[str, int], PoseSeries] = {}
    tf = TfBuffer(str(p), allow_unsorted)
    origin_holder: list[int] = []  # the first stamp, ns
    zero_stamps = 0
    decoded_total = 0

    def rel(t_ns: int) -> float:
        if not origin_holder:
            origin_holder.append(t_ns)
        return (t_ns - origin_holder[0]) / 1e9  # exact to the nanosecond

    try:
        with AnyReader(paths, default_typestore=typestore(ros)) as reader:
            topics = {name: str(info.msgtype) for name, info in reader.topics.items()}
            if reader.message_count == 0:
                raise AdapterError(
                    f"{p}: the bag holds no messages; record the run again with the map and "
                    "pose topics"
                )
            handlers = match_topics(p, profile, topics)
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
                stamp = stamp_ns(msg.header)
                if stamp == 0:
                    zero_stamps += 1
                    return t_rec_ns
                return stamp

            def flush(track: MapTrack) -> None:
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
                    track = tracks.setdefault(h.robot, MapTrack(h.robot, min_period, str(p)))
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
                    track = tracks.setdefault(h.robot, MapTrack(h.robot, min_period, str(p)))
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
                    if is_zero_quaternion(pose.orientation):
                        raise zero_quaternion_error(
                            f"{p}: {conn.topic} at record time {ns_text(t_ns)} s"
                        )
                    yaw = yaw_of(pose.orientation)
                    series.setdefault((h.robot, h.index), PoseSeries()).add(
                        t, float(pose.position.x), float(pose.position.y), yaw
                    )
            for track in tracks.values():
                flush(track)
            if bar is not None:
                bar.stop()
    except AdapterError:
        raise
    except Exception as exc:  # rosbags raises many kinds on damaged input; all mean "corrupt"
        raise unreadable_bag(p, exc) from None

    maps = [
        MapSnapshot(t_s=tr.t_last, robot=name, grid=tr.grid(), first_known_s=tr.final_first_known())
        for name, tr in tracks.items()
        if tr.data is not None
    ]
    origin_s = origin_holder[0] / 1e9 if origin_holder else 0.0
    trajectories = bag_trajectories(p, profile, series, tf, allow_unsorted, origin_s)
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


__all__ = ["BagContents", "Clock", "list_topics", "natural_key", "read_bag", "robot_sources"]
