"""Opening ROS bags: which paths rosbags opens for a bag path, the message types it needs,
and the one-line errors for a bag that is missing, refused or corrupt."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from mrscore.adapters.profile import MAP_UPDATE_MSGTYPE, POSE_MSGTYPES
from mrscore.errors import AdapterError

#: map_msgs/msg/OccupancyGridUpdate is not in rosbags' built-in stores; its definition:
_OCCUPANCY_GRID_UPDATE_MSG = """
std_msgs/Header header
int32 x
int32 y
uint32 width
uint32 height
int8[] data
"""


def typestore(ros: int) -> Any:
    """The rosbags type store of ROS ``ros`` (1 or 2), with the map update and TF types the
    built-in stores lack."""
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


def bag_paths(path: Path) -> tuple[list[Path], int]:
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


def unreadable_bag(path: Path, exc: BaseException) -> AdapterError:
    """The error for a bag that rosbags fails on: ``exc`` shortened to one line."""
    text = " ".join(str(exc).split()) or type(exc).__name__
    if len(text) > 160:
        text = text[:157] + "..."
    return AdapterError(
        f"{path}: the bag cannot be read ({text}); it may be truncated or corrupt: re-record "
        "it, or repair it (rosbag reindex for ROS 1, ros2 bag reindex for ROS 2)"
    )
