"""The RunLog's metadata, ``runlog.json`` (spec v1, ``spec/v1/runlog.md``): what run it is,
of which setup, made by what, and how it ended. The arrays of a run (trajectories, map
snapshots, events) are :class:`mrscore.runlog.model.RunLog`.
"""

from __future__ import annotations

from typing import Any, Literal

from pydantic import Field

from mrscore.spec.base import SpecModel

#: Where a trajectory's poses come from: the true poses (a simulator, motion capture) or the
#: robot's own estimate (odometry, SLAM).
PoseSource = Literal["ground_truth", "estimate"]

RunStatus = Literal["completed", "timeout", "failed", "foreign"]
#: The RunLog folder layouts (``spec/v1/runlog.md``): 1, the first (events as plain JSON lines,
#: every raster compressed alone); 2, the compact one (float64 poses); 3, poses as whole
#: millimetres and microradians.
RunLogLayout = Literal[1, 2, 3]
#: The layout that writers write.
RUNLOG_LAYOUT: RunLogLayout = 3
ClockSource = Literal["simulation", "header", "record", "wall", "file"]


class AlgorithmInfo(SpecModel):
    """What produced the run."""

    explorer: str | None = None
    merger: str | None = None
    name: str | None = None
    version: str | None = None


class RunMeta(SpecModel):
    """Metadata of a run (``runlog.json`` on disk)."""

    kind: Literal["runlog"] = "runlog"
    spec_version: Literal[1] = 1
    run_id: str
    setup_id: str
    setup_hash: str
    algorithm: AlgorithmInfo = AlgorithmInfo()
    seed: int | None = None
    run_index: int | None = None
    clock: ClockSource = "simulation"
    status: RunStatus = "completed"
    error: str | None = None
    robots: tuple[str, ...] = Field(default=())
    start_time_s: float | None = None
    end_time_s: float | None = None
    sim_time_s: float | None = None
    wall_time_s: float | None = None
    software: dict[str, str] = Field(default_factory=dict)
    notes: dict[str, Any] = Field(default_factory=dict)
    #: How the folder beside ``runlog.json`` stores the arrays (1 when absent: RunLogs written
    #: before layout 2). Says how the run is stored, not what it is; writers set it.
    layout_version: RunLogLayout = 1


__all__ = [
    "RUNLOG_LAYOUT",
    "AlgorithmInfo",
    "ClockSource",
    "PoseSource",
    "RunLogLayout",
    "RunMeta",
    "RunStatus",
]
