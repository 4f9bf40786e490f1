"""What an explorer sees when a robot needs a goal: :class:`FrontierView` and :class:`PeerInfo`."""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import numpy.typing as npt

from mrscore.sim.paths import ALL_EXITS
from mrscore.sim.planning import dijkstra, extract_path

if TYPE_CHECKING:
    from mrscore.sim.stages.state import FleetState

FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True)
class PeerInfo:
    """A robot the deciding robot can communicate with: its position and current goal (world
    frame, metres; ``goal_xy_m`` is None when it has none)."""

    xy_m: tuple[float, float]
    goal_xy_m: tuple[float, float] | None


def block_index(
    xy_m: tuple[float, float],
    origin_xy_m: tuple[float, float],
    block_m: float,
    shape: tuple[int, ...],
) -> int:
    """Flat index of the planning block containing a world point, on a grid of ``shape``
    blocks of ``block_m`` from ``origin_xy_m`` (clipped to the grid)."""
    nr, nc = int(shape[0]), int(shape[1])
    c = min(nc - 1, max(0, math.floor((xy_m[0] - origin_xy_m[0]) / block_m)))
    r = min(nr - 1, max(0, math.floor((xy_m[1] - origin_xy_m[1]) / block_m)))
    return r * nc + c


class FrontierView:
    """What an explorer sees when ``robot`` needs a goal: the frontier targets of its map and
    path distances to them on its inflated planning grid.

    Attributes:
        robot: id of the deciding robot.
        time_s: simulated time.
        xy_m: its estimated position.
        frontier_xy_m: (K, 2) world positions of the frontier targets (planning-block centres).
        peers: the robots it can communicate with now, by id.
        laser_range_m: its laser's maximum range (how far a goal lets it see).

    ``anchors_xy_m`` (blocks, 2), when given, are the world points a path passes in every
    planning block (see :func:`~mrscore.sim.planning.planning_grid`); else block centres.

    ``fleet`` and ``robot_index``, when the simulator builds the view, are its fleet state
    and the deciding robot's index in it, for explorers that observe more than the frontiers
    (the policies of :mod:`mrscore.env`); None outside the simulator.

    ``start_exits`` are the neighbours of the robot's block that its paths may step into
    directly (see :func:`mrscore.sim.planning.start_exits`; default all). ``start_block``, when
    given, is the block its paths start from instead of the one it stands in (a robot boxed in
    by the inflation leaves by another: :func:`mrscore.sim.planning.escape_block`).
    """

    def __init__(
        self,
        robot: str,
        time_s: float,
        xy_m: tuple[float, float],
        traversable: npt.NDArray[np.uint8],
        goal_blocks: npt.NDArray[np.int64],
        block_m: float,
        origin_xy_m: tuple[float, float],
        peers: Mapping[str, PeerInfo],
        laser_range_m: float,
        anchors_xy_m: FloatArray | None = None,
        fleet: FleetState | None = None,
        robot_index: int | None = None,
        start_exits: int = ALL_EXITS,
        start_block: int | None = None,
    ) -> None:
        self.robot = robot
        self.start_exits = start_exits
        self.fleet = fleet
        self.robot_index = robot_index
        self.time_s = time_s
        self.xy_m = xy_m
        self.peers = dict(peers)
        self.laser_range_m = laser_range_m
        self._trav = traversable
        self._blocks = goal_blocks
        self._block_m = block_m
        self._origin = origin_xy_m
        self._anchors = anchors_xy_m
        nc = traversable.shape[1]
        self.frontier_xy_m: FloatArray = (
            np.stack(
                [
                    origin_xy_m[0] + ((goal_blocks % nc) + 0.5) * block_m,
                    origin_xy_m[1] + ((goal_blocks // nc) + 0.5) * block_m,
                ],
                axis=1,
            )
            if goal_blocks.size
            else np.zeros((0, 2))
        )
        self._goal_mask = np.zeros(traversable.shape, dtype=np.uint8)
        self._goal_mask.ravel()[goal_blocks] = 1
        self._start = self.block_of(xy_m) if start_block is None else start_block
        self._full: tuple[FloatArray, npt.NDArray[np.int64]] | None = None
        self._early: tuple[FloatArray, npt.NDArray[np.int64], int] | None = None
        self._clusters: npt.NDArray[np.int64] | None = None

    def block_of(self, xy_m: tuple[float, float]) -> int:
        """Flat index of the planning block containing a world point (clipped to the grid)."""
        return block_index(xy_m, self._origin, self._block_m, self._trav.shape)

    def __len__(self) -> int:
        return int(self._blocks.size)

    def block(self, index: int) -> int:
        """Flat index of the planning block of target ``index``."""
        return int(self._blocks[index])

    def nearest(self) -> int | None:
        """Index of the frontier target with the shortest path (None if none is reachable);
        Dijkstra stops at the first target reached."""
        if self._early is None:
            self._early = dijkstra(
                self._trav, self._start, self._goal_mask, True, self.start_exits
            )
        found = self._early[2]
        if found < 0:
            return None
        return int(np.flatnonzero(self._blocks == found)[0])

    def distances_m(self) -> FloatArray:
        """(K,) path length from the robot to every target, metres (inf: unreachable)."""
        if self._full is None:
            dist, parent, _ = dijkstra(
                self._trav, self._start, self._goal_mask, False, self.start_exits
            )
            self._full = (dist, parent)
        return self._full[0][self._blocks] * self._block_m

    def distances_from_m(self, xy_m: tuple[float, float]) -> FloatArray:
        """(K,) path length from another point (a peer's position) on this robot's planning
        grid, metres; one full Dijkstra per call."""
        dist, _, _ = dijkstra(self._trav, self.block_of(xy_m), self._goal_mask, False)
        return dist[self._blocks] * self._block_m

    def clusters(self) -> npt.NDArray[np.int64]:
        """(K,) label of the 8-connected frontier cluster of every target, from 0."""
        if self._clusters is None:
            from scipy import ndimage  # only the coordinated explorers ask for clusters

            labels, _ = ndimage.label(self._goal_mask, structure=np.ones((3, 3)))
            self._clusters = labels.ravel()[self._blocks].astype(np.int64) - 1
        return self._clusters

    def path_to(self, index: int) -> FloatArray:
        """World waypoints (P, 2) of the shortest path to target ``index``, start first."""
        goal = int(self._blocks[index])
        parent: npt.NDArray[np.int64] | None = None
        if (
            self._early is not None
            and np.isfinite(self._early[0][goal])
            and (self._early[2] == goal)
        ):
            parent = self._early[1]
        if parent is None:
            self.distances_m()
            assert self._full is not None
            parent = self._full[1]
        nc = self._trav.shape[1]
        blocks = extract_path(parent, goal)
        if self._anchors is not None:
            # Anchors keep the path on FREE cells outside the inflation even where a block
            # centre is not (a narrow door).
            return np.ascontiguousarray(self._anchors[blocks])
        return np.stack(
            [
                self._origin[0] + ((blocks % nc) + 0.5) * self._block_m,
                self._origin[1] + ((blocks // nc) + 0.5) * self._block_m,
            ],
            axis=1,
        )


__all__ = ["FloatArray", "FrontierView", "PeerInfo", "block_index"]
