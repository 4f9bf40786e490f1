"""RunLog v1 in memory: the one record of a run that the simulator writes, every adapter
produces and the scorer reads. Its metadata model (``runlog.json``) is a file format,
:class:`mrscore.spec.runlog.RunMeta`; the on-disk layout lives in :mod:`mrscore.runlog.io`.
"""

from __future__ import annotations

import re
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field
from typing import Any, Protocol

import numpy as np
import numpy.typing as npt

from mrscore.maps.grid import OccupancyGrid
from mrscore.spec.runlog import RunMeta
from mrscore.trajectories.trajectory import PoseSource, Trajectory

#: The robot name used for a fleet-wide merged map.
MERGED = "merged"


def natural_key(name: str) -> tuple[Any, ...]:
    """Sort key for robot names that puts ``robot_2`` before ``robot_10``."""
    return tuple(int(p) if p.isdigit() else p for p in re.split(r"(\d+)", name))


@dataclass(frozen=True, eq=False)
class MapSnapshot:
    """The map of one robot (or :data:`MERGED`) at time ``t_s``.

    ``first_known_s`` (optional, float32, same shape as ``grid.data``) holds for every cell the
    time it first became known (NaN: never). A snapshot that carries it also describes every
    earlier instant: the known set at t <= t_s is ``first_known_s <= t``. The simulator writes
    one such snapshot per robot instead of thousands of full snapshots.
    """

    t_s: float
    robot: str
    grid: OccupancyGrid
    first_known_s: npt.NDArray[np.float32] | None = None


@dataclass(frozen=True)
class RunEvent:
    """Something that happened: a goal, a map exchange, a collision, a door."""

    t_s: float
    kind: str
    robot: str | None = None
    data: dict[str, Any] = field(default_factory=dict)


class MapSource(Protocol):
    """Map snapshots, possibly read lazily from disk."""

    def robots(self) -> Sequence[str]:
        """Names that have snapshots (robots and possibly :data:`MERGED`)."""
        ...

    def times(self, robot: str) -> Sequence[float]:
        """Snapshot times of ``robot``, increasing."""
        ...

    def snapshot(self, robot: str, index: int) -> MapSnapshot:
        """The ``index``-th snapshot of ``robot``."""
        ...

    def __iter__(self) -> Iterator[MapSnapshot]:
        """All snapshots, ordered by time."""
        ...


class InMemoryMaps:
    """A :class:`MapSource` over a list of snapshots."""

    def __init__(self, snapshots: Sequence[MapSnapshot] = ()) -> None:
        self._by_robot: dict[str, list[MapSnapshot]] = {}
        for snap in sorted(snapshots, key=lambda s: s.t_s):
            self._by_robot.setdefault(snap.robot, []).append(snap)

    def add(self, snap: MapSnapshot) -> None:
        lst = self._by_robot.setdefault(snap.robot, [])
        if lst and snap.t_s < lst[-1].t_s:
            msg = f"map snapshots of {snap.robot!r} must be added in time order"
            raise ValueError(msg)
        lst.append(snap)

    def robots(self) -> Sequence[str]:
        return list(self._by_robot)

    def times(self, robot: str) -> Sequence[float]:
        return [s.t_s for s in self._by_robot.get(robot, [])]

    def snapshot(self, robot: str, index: int) -> MapSnapshot:
        return self._by_robot[robot][index]

    def __iter__(self) -> Iterator[MapSnapshot]:
        allsnaps = [s for lst in self._by_robot.values() for s in lst]
        return iter(sorted(allsnaps, key=lambda s: s.t_s))


@dataclass
class RunLog:
    """One run: metadata, trajectories per robot and source, map snapshots, events."""

    meta: RunMeta
    trajectories: dict[str, dict[PoseSource, Trajectory]]
    maps: MapSource
    events: list[RunEvent] = field(default_factory=list)

    def at_stored_precision(self) -> RunLog:
        """The same run with every pose at the precision a RunLog stores it
        (:meth:`Trajectory.at_stored_precision`): what writing it and reading it back gives.
        The simulator and the adapters make their RunLogs so, so that a run scores the same in
        memory and from disk."""
        trajectories = {
            robot: {src: tr.at_stored_precision() for src, tr in by_source.items()}
            for robot, by_source in self.trajectories.items()
        }
        return RunLog(meta=self.meta, trajectories=trajectories, maps=self.maps, events=self.events)
