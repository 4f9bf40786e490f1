"""RunLog v1: the one record of a run, in memory (:mod:`~mrscore.runlog.model`) and on disk
(:mod:`~mrscore.runlog.io`: a directory written atomically, read lazily).

The names are imported on first use: the in-memory model does not need ``pyarrow``, which
only the on-disk format does.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from mrscore.runlog.io import ParquetMaps, RunLogWriter, read_runlog, write_runlog
    from mrscore.runlog.model import (
        MERGED,
        AlgorithmInfo,
        InMemoryMaps,
        MapSnapshot,
        MapSource,
        RunEvent,
        RunLog,
        RunMeta,
    )

_LAZY = {
    "MERGED": "mrscore.runlog.model",
    "AlgorithmInfo": "mrscore.runlog.model",
    "InMemoryMaps": "mrscore.runlog.model",
    "MapSnapshot": "mrscore.runlog.model",
    "MapSource": "mrscore.runlog.model",
    "ParquetMaps": "mrscore.runlog.io",
    "RunEvent": "mrscore.runlog.model",
    "RunLog": "mrscore.runlog.model",
    "RunLogWriter": "mrscore.runlog.io",
    "RunMeta": "mrscore.runlog.model",
    "read_runlog": "mrscore.runlog.io",
    "write_runlog": "mrscore.runlog.io",
}


def __getattr__(name: str) -> Any:
    module = _LAZY.get(name)
    if module is None:
        msg = f"module 'mrscore.runlog' has no attribute {name!r}"
        raise AttributeError(msg)
    return getattr(importlib.import_module(module), name)


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_LAZY))


__all__ = [
    "MERGED",
    "AlgorithmInfo",
    "InMemoryMaps",
    "MapSnapshot",
    "MapSource",
    "ParquetMaps",
    "RunEvent",
    "RunLog",
    "RunLogWriter",
    "RunMeta",
    "read_runlog",
    "write_runlog",
]
