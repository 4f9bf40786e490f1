"""The inputs that the ``files`` patterns of an adapter profile find in a folder."""

from __future__ import annotations

import os
import re
from pathlib import Path
from typing import TYPE_CHECKING

from mrscore.errors import AdapterError
from mrscore.runlog.model import MERGED

if TYPE_CHECKING:
    from mrscore.adapters.profile import AdapterProfile


def files_in_folder(
    profile: AdapterProfile, folder: Path
) -> tuple[list[tuple[str, Path]], list[tuple[str, Path]]]:
    """The maps and the trajectory files that the ``files`` patterns of ``profile`` find in
    ``folder`` (what ``files_dir`` reads), as ``(robot, path)`` pairs.

    Raises:
        AdapterError: ``folder`` is not a readable folder, or the profile has no ``files``.
    """
    if not folder.is_dir():
        raise AdapterError(f"{folder}: no such folder; give the folder holding the logs")
    if not os.access(folder, os.R_OK | os.X_OK):  # else its files would seem missing
        raise AdapterError(
            f"{folder}: the folder cannot be read (Permission denied); give read permission to it"
        )
    if profile.files is None:
        raise AdapterError(
            f"profile = {profile.name!r}: has no files section, so it cannot read a folder; "
            "use a profile with files patterns (e.g. generic)"
        )
    return _files_from_profile(profile, folder)


def _files_from_profile(
    profile: AdapterProfile, folder: Path
) -> tuple[list[tuple[str, Path]], list[tuple[str, Path]]]:
    """Maps and trajectory files of a file-based profile inside ``folder``."""
    assert profile.files is not None
    files = profile.files
    maps: list[tuple[str, Path]] = []
    trajectories: list[tuple[str, Path]] = []

    def matches(pattern: str) -> list[tuple[str, Path]]:
        rx = _file_regex(profile, pattern)
        found = []
        for p in sorted(folder.glob(profile.glob_of(pattern))):
            m = rx.match(p.relative_to(folder).as_posix())
            if m is not None and p.is_file():
                found.append((m.group("robot"), p))
        return found

    for pattern in files.robot_maps:
        maps.extend(matches(pattern))
    if files.merged_map is not None and (folder / files.merged_map).is_file():
        maps.append((MERGED, folder / files.merged_map))
    for pattern in files.trajectories:
        trajectories.extend(matches(pattern))
    return maps, trajectories


def _file_regex(profile: AdapterProfile, pattern: str) -> re.Pattern[str]:
    """A regex for a file glob with ``{robot}``: ``*`` and ``?`` stay within a folder."""
    parts = []
    for piece in pattern.split("{robot}"):
        parts.append(re.escape(piece).replace(r"\*", "[^/]*").replace(r"\?", "[^/]"))
    return re.compile("^" + f"(?P<robot>{profile.robot_pattern})".join(parts) + "$")
