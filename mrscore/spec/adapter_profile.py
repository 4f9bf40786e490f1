"""Adapter profiles: which topics or files of a foreign stack hold the maps, the poses and
the clock (kind ``adapter_profile``, spec v1).

A profile is declarative. Topic and frame patterns may contain ``{robot}``, which matches
:attr:`AdapterProfile.robot_pattern` and names the robot: with ``/{robot}/map``, the topic
``/tb3_0/map`` is the map of robot ``tb3_0``. A topic of one robot that is not namespaced
(a single robot's ``/odom``) names the robot in the source's ``robot`` field instead.
Shipped profiles live in the top-level ``adapters/`` folder and are found by name with
:func:`mrscore.adapters.profile.load_profile`.
"""

from __future__ import annotations

import re
from typing import Annotated, Literal

from pydantic import Field, field_validator, model_validator

from mrscore.spec.base import SpecModel

ProfileName = Annotated[str, Field(pattern=r"^[a-z0-9][a-z0-9_\-]*$", max_length=64)]
PoseTopicType = Literal["odometry", "pose_stamped", "pose_with_covariance", "tf"]
PoseSourceName = Literal["ground_truth", "estimate"]

#: ROS message type of each pose source type (ROS 2 spelling; ROS 1 bags are matched on the
#: same names without the ``/msg/`` part).
POSE_MSGTYPES: dict[str, str] = {
    "odometry": "nav_msgs/msg/Odometry",
    "pose_stamped": "geometry_msgs/msg/PoseStamped",
    "pose_with_covariance": "geometry_msgs/msg/PoseWithCovarianceStamped",
    "tf": "tf2_msgs/msg/TFMessage",
}
MAP_MSGTYPE = "nav_msgs/msg/OccupancyGrid"
MAP_UPDATE_MSGTYPE = "map_msgs/msg/OccupancyGridUpdate"

_PLACEHOLDER = "{robot}"


def _check_pattern(
    value: str, field: str, *, need_robot: bool = False, robot: str | None = None
) -> str:
    """Check a topic or frame pattern; ``need_robot``: it must tell the robot, by
    ``{robot}`` or, when the source names its ``robot``, by being that robot's alone."""
    stripped = value.replace(_PLACEHOLDER, "")
    if "{" in stripped or "}" in stripped:
        msg = f"{field} = {value!r}: the only placeholder allowed is {{robot}}"
        raise ValueError(msg)
    if need_robot and robot is not None and _PLACEHOLDER in value:
        msg = (
            f"{field} = {value!r}: a source with robot = {robot!r} has one fixed topic; "
            "drop {robot} from the pattern, or drop robot"
        )
        raise ValueError(msg)
    if need_robot and robot is None and _PLACEHOLDER not in value:
        msg = (
            f"{field} = {value!r}: must contain {{robot}} to tell the robots apart, or name "
            "the robot it belongs to (robot: NAME)"
        )
        raise ValueError(msg)
    return value


#: A robot name given in a profile (the names ``{robot}`` captures are checked against
#: :attr:`AdapterProfile.robot_pattern` instead).
RobotName = Annotated[str, Field(pattern=r"^[A-Za-z][A-Za-z0-9_\-]*$", max_length=64)]


class MapTopic(SpecModel):
    """A topic of nav_msgs/OccupancyGrid maps."""

    #: ``/{robot}/map`` (one map per robot) or ``/map`` (one merged map).
    topic: str = Field(min_length=1)
    role: Literal["per_robot", "merged"] = "per_robot"
    type: Literal["OccupancyGrid"] = "OccupancyGrid"
    #: map_msgs/OccupancyGridUpdate patches of the same map, e.g. ``/{robot}/map_updates``.
    updates_topic: str | None = None
    #: When False, a bag without a matching topic is not an error.
    required: bool = True
    #: The robot a fixed topic (without ``{robot}``, e.g. ``/map`` of a single robot's SLAM)
    #: belongs to; per_robot maps only.
    robot: RobotName | None = None

    @model_validator(mode="after")
    def _patterns(self) -> MapTopic:
        _check_pattern(self.topic, "topic", need_robot=self.role == "per_robot", robot=self.robot)
        if self.role == "merged" and _PLACEHOLDER in self.topic:
            msg = f"topic = {self.topic!r}: a merged map has no {{robot}} in its topic"
            raise ValueError(msg)
        if self.role == "merged" and self.robot is not None:
            msg = f"robot = {self.robot!r}: a merged map is the fleet's, not one robot's"
            raise ValueError(msg)
        if self.updates_topic is not None:
            _check_pattern(self.updates_topic, "updates_topic")
        return self

    def robot_of(self, match: re.Match[str]) -> str:
        """The robot of a per_robot map topic this source matched."""
        return self.robot if self.robot is not None else match.group("robot")


class PoseTopic(SpecModel):
    """A topic of robot poses: Odometry, PoseStamped, PoseWithCovarianceStamped or TF."""

    #: ``/{robot}/odom``; for TF ``/tf`` (``/tf_static`` is read along with it).
    topic: str = Field(min_length=1)
    type: PoseTopicType
    #: TF only: the frame the pose is expressed in, e.g. ``map`` or ``{robot}/map``.
    parent_frame: str | None = None
    #: TF only: the robot's body frame, e.g. ``{robot}/base_link``.
    child_frame: str | None = None
    source: PoseSourceName = "estimate"
    required: bool = True
    #: The robot a fixed topic (without ``{robot}``, e.g. a single robot's ``/odom``) belongs
    #: to; for TF, the robot whose fixed ``child_frame`` (e.g. ``base_link``) it is.
    robot: RobotName | None = None

    @model_validator(mode="after")
    def _frames(self) -> PoseTopic:
        if self.type == "tf":
            if self.parent_frame is None or self.child_frame is None:
                msg = (
                    "a tf pose source needs parent_frame and child_frame "
                    "(e.g. map and {robot}/base_link)"
                )
                raise ValueError(msg)
            _check_pattern(self.parent_frame, "parent_frame")
            _check_pattern(self.child_frame, "child_frame", need_robot=True, robot=self.robot)
            if self.robot is not None and _PLACEHOLDER in self.parent_frame:
                msg = (
                    f"parent_frame = {self.parent_frame!r}: a source with robot = "
                    f"{self.robot!r} names fixed frames; drop {{robot}}"
                )
                raise ValueError(msg)
            _check_pattern(self.topic, "topic")
        else:
            if self.parent_frame is not None or self.child_frame is not None:
                msg = f"parent_frame and child_frame are for tf sources only, not {self.type}"
                raise ValueError(msg)
            _check_pattern(self.topic, "topic", need_robot=True, robot=self.robot)
        return self

    def robot_of(self, match: re.Match[str]) -> str:
        """The robot of a topic (or, for TF, a child frame) this source matched."""
        return self.robot if self.robot is not None else match.group("robot")


class FilePatterns(SpecModel):
    """Files of a file-based stack, as glob patterns relative to the folder scored.

    ``{robot}`` in a pattern matches :attr:`AdapterProfile.robot_pattern` and names the
    robot (``poses/{robot}.tum``); a pattern without it names fleet-wide files.
    """

    #: map_server YAML files of per-robot maps, e.g. ``maps/{robot}.yaml``.
    robot_maps: tuple[str, ...] = ()
    #: map_server YAML of the merged map, e.g. ``map.yaml``.
    merged_map: str | None = None
    #: trajectory files, e.g. ``poses/{robot}.tum``.
    trajectories: tuple[str, ...] = ()
    trajectory_format: Literal["auto", "tum", "kitti", "euroc", "csv", "parquet"] = "auto"
    trajectory_source: PoseSourceName = "ground_truth"

    @field_validator("robot_maps", "trajectories")
    @classmethod
    def _robot_patterns(cls, value: tuple[str, ...]) -> tuple[str, ...]:
        for v in value:
            _check_pattern(v, "pattern", need_robot=True)
        return value


class FrameTransform(SpecModel):
    """The known transform from the stack's map frame to the ground truth's world frame:
    a point p of the map frame is at ``R(yaw_rad) p + (x_m, y_m)`` in the world frame."""

    x_m: float = Field(allow_inf_nan=False)
    y_m: float = Field(allow_inf_nan=False)
    yaw_rad: float = Field(default=0.0, allow_inf_nan=False)


class AdapterProfile(SpecModel):
    """How to read the logs of one external stack (kind ``adapter_profile``)."""

    kind: Literal["adapter_profile"] = "adapter_profile"
    spec_version: Literal[1] = 1
    name: ProfileName
    #: What the profile assumes about the stack (topics, frames, clock), in prose.
    description: str = Field(min_length=1)
    #: The system the logs come from, e.g. "ROS 1 Noetic, explore_lite + multirobot_map_merge".
    stack: str = Field(min_length=1)
    #: ROS generation of the bags ("any" for file-based stacks).
    ros: Literal[1, 2, "any"] = "any"
    #: Regular expression a ``{robot}`` placeholder matches.
    robot_pattern: str = r"[A-Za-z][A-Za-z0-9_]*"
    maps: tuple[MapTopic, ...] = ()
    poses: tuple[PoseTopic, ...] = ()
    files: FilePatterns | None = None
    clock: Literal["header", "record"] = "header"
    frame_transform: FrameTransform | None = None
    #: The logs are mrscore RunLogs already (the project's own simulator): nothing to convert.
    native_runlog: bool = False

    @field_validator("robot_pattern")
    @classmethod
    def _regex(cls, value: str) -> str:
        try:
            compiled = re.compile(value)
        except re.error as exc:
            msg = f"robot_pattern = {value!r} is not a regular expression ({exc})"
            raise ValueError(msg) from None
        if compiled.groups:
            msg = f"robot_pattern = {value!r} must not contain groups; use (?:...)"
            raise ValueError(msg)
        return value

    @model_validator(mode="after")
    def _something_to_read(self) -> AdapterProfile:
        if not (self.maps or self.poses or self.files or self.native_runlog):
            msg = "the profile names no maps, poses or files; say where the stack's data is"
            raise ValueError(msg)
        return self

    def topic_regex(self, pattern: str) -> re.Pattern[str]:
        """A regex that matches a topic or frame name of ``pattern`` in full and captures
        the robot name in group ``robot``. Leading slashes are optional on both sides."""
        body = pattern.lstrip("/")
        parts = [re.escape(p) for p in body.split(_PLACEHOLDER)]
        expr = f"(?P<robot>{self.robot_pattern})".join(parts)
        return re.compile(f"^/?{expr}$")

    def glob_of(self, pattern: str) -> str:
        """The file glob of a file pattern (``{robot}`` becomes ``*``)."""
        return pattern.replace(_PLACEHOLDER, "*")


__all__ = [
    "MAP_MSGTYPE",
    "MAP_UPDATE_MSGTYPE",
    "POSE_MSGTYPES",
    "AdapterProfile",
    "FilePatterns",
    "FrameTransform",
    "MapTopic",
    "PoseSourceName",
    "PoseTopic",
    "PoseTopicType",
    "ProfileName",
]
