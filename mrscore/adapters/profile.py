"""Adapter profiles found by name or path (:func:`load_profile`). A profile says which topics
or files of a foreign stack hold the maps, the poses and the clock; its model is a file
format, :class:`mrscore.spec.adapter_profile.AdapterProfile`.
"""

from __future__ import annotations

from pathlib import Path

from mrscore.errors import AdapterError
from mrscore.resources import data_dir
from mrscore.spec.adapter_profile import (
    MAP_MSGTYPE,
    MAP_UPDATE_MSGTYPE,
    POSE_MSGTYPES,
    AdapterProfile,
    FilePatterns,
    FrameTransform,
    MapTopic,
    PoseTopic,
)


def profile_names() -> list[str]:
    """Names of the profiles shipped with mrscore."""
    return sorted(p.stem for p in data_dir("adapters").glob("*.yaml"))


def load_profile(name_or_path: str | Path) -> AdapterProfile:
    """Load a shipped profile by name (``stage``) or a profile file by path.

    Raises:
        AdapterError: no shipped profile has that name and no such file exists.
        SpecError: the file is not a valid adapter profile.
    """
    from mrscore.spec.loader import load_document

    text = str(name_or_path)
    path = Path(name_or_path)
    if not path.is_file():
        shipped = data_dir("adapters") / f"{text}.yaml"
        if "/" in text or "\\" in text or text.endswith((".yaml", ".yml")) or not shipped.is_file():
            names = ", ".join(profile_names())
            raise AdapterError(
                f"profile = {text!r}: no such profile file or shipped profile; use one of "
                f"{names}, or the path of a profile YAML"
            )
        path = shipped
    model = load_document(path)
    if not isinstance(model, AdapterProfile):
        kind = getattr(model, "kind", type(model).__name__)
        raise AdapterError(
            f"{path}: kind = {kind!r}: expected an adapter_profile; give a profile file"
        )
    return model


__all__ = [
    "MAP_MSGTYPE",
    "MAP_UPDATE_MSGTYPE",
    "POSE_MSGTYPES",
    "AdapterProfile",
    "FilePatterns",
    "FrameTransform",
    "MapTopic",
    "PoseTopic",
    "load_profile",
    "profile_names",
]
