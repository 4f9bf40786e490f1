"""RunLog v1: the one record of a run, in memory (:mod:`~mrscore.runlog.model`) and on disk
(:mod:`~mrscore.runlog.io`: a directory written atomically, read lazily)."""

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
