"""Which bag topics an adapter profile reads, and as what (maps, patches, poses, TF)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Literal

from mrscore.adapters.profile import (
    MAP_MSGTYPE,
    MAP_UPDATE_MSGTYPE,
    POSE_MSGTYPES,
    AdapterProfile,
)
from mrscore.adapters.ros_messages import msgtype_matches
from mrscore.errors import AdapterError
from mrscore.runlog.model import MERGED
from mrscore.trajectories.trajectory import PoseSource


@dataclass
class TopicHandler:
    """What is done with the messages of one topic."""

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


def match_topics(
    p: Path, profile: AdapterProfile, topics: dict[str, str]
) -> dict[str, TopicHandler]:
    """The handler of every topic of the bag at ``p`` that ``profile`` reads.

    Raises:
        AdapterError: a required topic is missing, a topic has the wrong type, or the
            profile reads no topic of the bag.
    """
    handlers: dict[str, TopicHandler] = {}
    listing = ", ".join(f"{n} ({t})" for n, t in sorted(topics.items())) or "none"

    def claim(topic: str, h: TopicHandler, expected: str) -> None:
        found = topics[topic]
        if not msgtype_matches(found, expected):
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
            claim(topic, TopicHandler("map", robot, 0), MAP_MSGTYPE)
            if src.updates_topic is not None:
                up = src.updates_topic.replace("{robot}", robot).lstrip("/")
                for cand in topics:
                    if cand.lstrip("/") == up:
                        claim(cand, TopicHandler("patch", robot, 0), MAP_UPDATE_MSGTYPE)
    for i, pose_src in enumerate(profile.poses):
        rx = profile.topic_regex(pose_src.topic)
        hits = [t for t in topics if rx.match(t)]
        if not hits and pose_src.required:
            raise missing(pose_src.topic, f"{pose_src.type} poses")
        for topic in hits:
            m = rx.match(topic)
            assert m is not None
            if pose_src.type == "tf":
                claim(topic, TopicHandler("tf", "", i, pose_src.source, "tf"), POSE_MSGTYPES["tf"])
                static = "/tf_static" if topic.startswith("/") else "tf_static"
                if static in topics:
                    claim(static, TopicHandler("tf_static", "", i), POSE_MSGTYPES["tf"])
                continue
            robot = pose_src.robot_of(m)
            claim(
                topic,
                TopicHandler("pose", robot, i, pose_src.source, pose_src.type),
                POSE_MSGTYPES[pose_src.type],
            )
    if not handlers:
        raise AdapterError(
            f"{p}: no topic of profile {profile.name!r} is in the bag; the bag has: {listing}; "
            "choose the profile of the stack that recorded it, or write one"
        )
    return handlers
