"""RunLog v1: the one record of a run, in memory (:mod:`~mrscore.runlog.model`) and on disk
(:mod:`~mrscore.runlog.io`: a directory written atomically, read lazily).

The names are imported on first use: the in-memory model does not need ``pyarrow``, which
only the on-disk format does.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from mrscore._lazy import lazy_exports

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


__getattr__, __dir__ = lazy_exports(__name__, _LAZY, globals())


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
