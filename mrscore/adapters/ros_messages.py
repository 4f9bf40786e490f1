"""Fields of ROS messages read from bags: stamps, yaw, quaternion checks, type names."""

from __future__ import annotations

import math
from typing import Any, Literal

from mrscore.errors import AdapterError

Clock = Literal["header", "record"]


def yaw_of(q: Any) -> float:
    """The yaw (rad) of quaternion ``q`` (any object with x, y, z, w)."""
    x, y, z, w = float(q.x), float(q.y), float(q.z), float(q.w)
    return math.atan2(2.0 * (w * z + x * y), w * w + x * x - y * y - z * z)


def is_zero_quaternion(q: Any) -> bool:
    """Whether ``q`` is the all-zero quaternion."""
    return float(q.x) == 0.0 and float(q.y) == 0.0 and float(q.z) == 0.0 and float(q.w) == 0.0


def zero_quaternion_error(where: str) -> AdapterError:
    """An all-zero quaternion is no rotation at all (the TUM reader refuses it too)."""
    return AdapterError(
        f"{where}: the orientation quaternion x y z w is all zeros; the recording holds an "
        "invalid pose (a unit quaternion, 0 0 0 1 for no rotation, is needed): fix the "
        "publisher, or leave the topic out of the profile"
    )


def ns_text(t_ns: int) -> str:
    """Nanoseconds as exact decimal seconds (a double would round the last digits)."""
    return f"{t_ns // 10**9}.{t_ns % 10**9:09d}"


def stamp_ns(header: Any) -> int:
    """A header stamp in integer nanoseconds: times stay exact until they are made relative
    to the bag's first stamp (a float of 1.7e9 s resolves only 2.4e-7 s)."""
    return int(header.stamp.sec) * 1_000_000_000 + int(header.stamp.nanosec)


def msgtype_matches(found: str | None, expected: str) -> bool:
    """Whether message type ``found`` is ``expected``, in ROS 1 or ROS 2 spelling."""
    if found is None:
        return False
    return found.replace("/msg/", "/") == expected.replace("/msg/", "/")
