"""RunLog v1: the one record of a run, in memory (:mod:`~mrscore.runlog.model`) and on disk
(:mod:`~mrscore.runlog.io`: a directory written atomically, read lazily).

The names are imported on first use: the in-memory model does not need ``pyarrow``, which
only the on-disk format does.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import lazy_loader

if TYPE_CHECKING:
    from mrscore.runlog.io import ParquetMaps, RunLogWriter, read_runlog, write_runlog
    from mrscore.runlog.model import MERGED, InMemoryMaps, MapSnapshot, MapSource, RunEvent, RunLog

__getattr__, __dir__, _ = lazy_loader.attach(
    __name__,
    submod_attrs={
        "io": ["ParquetMaps", "RunLogWriter", "read_runlog", "write_runlog"],
        "model": [
            "InMemoryMaps",
            "MERGED",
            "MapSnapshot",
            "MapSource",
            "RunEvent",
            "RunLog",
        ],
    },
)


__all__ = [
    "MERGED",
    "InMemoryMaps",
    "MapSnapshot",
    "MapSource",
    "ParquetMaps",
    "RunEvent",
    "RunLog",
    "RunLogWriter",
    "read_runlog",
    "write_runlog",
]
