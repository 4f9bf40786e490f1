"""Exploration strategies (where each robot goes next) and the :class:`Explorer` interface.

When a robot needs a goal the simulator builds a :class:`FrontierView` of its own map and asks
the run's explorer to pick one of the frontier targets. Baselines:

- ``nearest_frontier``: Yamauchi (1998), decentralised; each robot heads for the nearest
  frontier on its own map (the strategy of the paper).
- ``utility``: Burgard et al. (2005), coordinated; the utility of targets near the goals of
  robots it can communicate with is reduced, and the robot picks the best utility minus cost.
- ``minpos``: Bautin et al. (2012); each robot picks the frontier for which it has the best
  rank (fewest communicating robots closer to it), ties broken by its own distance.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Protocol, TypeVar, runtime_checkable

import numpy as np
import numpy.typing as npt
from scipy import ndimage

from mrscore.sim.planning import dijkstra, extract_path
from mrscore.sim.plugins import Registry

FloatArray = npt.NDArray[np.float64]
F = TypeVar("F", bound=Callable[[], object])


@dataclass(frozen=True)
class PeerInfo:
    """A robot the deciding robot can communicate with: its position and current goal (world
    frame, metres; ``goal_xy_m`` is None when it has none)."""

    xy_m: tuple[float, float]
    goal_xy_m: tuple[float, float] | None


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
    ) -> None:
        self.robot = robot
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
        self._start = self.block_of(xy_m)
        self._full: tuple[FloatArray, npt.NDArray[np.int64]] | None = None
        self._early: tuple[FloatArray, npt.NDArray[np.int64], int] | None = None
        self._clusters: npt.NDArray[np.int64] | None = None

    def block_of(self, xy_m: tuple[float, float]) -> int:
        """Flat index of the planning block containing a world point (clipped to the grid)."""
        nr, nc = int(self._trav.shape[0]), int(self._trav.shape[1])
        c = min(nc - 1, max(0, math.floor((xy_m[0] - self._origin[0]) / self._block_m)))
        r = min(nr - 1, max(0, math.floor((xy_m[1] - self._origin[1]) / self._block_m)))
        return r * nc + c

    def __len__(self) -> int:
        return int(self._blocks.size)

    def nearest(self) -> int | None:
        """Index of the frontier target with the shortest path (None if none is reachable);
        Dijkstra stops at the first target reached."""
        if self._early is None:
            self._early = dijkstra(self._trav, self._start, self._goal_mask, True)
        found = self._early[2]
        if found < 0:
            return None
        return int(np.flatnonzero(self._blocks == found)[0])

    def distances_m(self) -> FloatArray:
        """(K,) path length from the robot to every target, metres (inf: unreachable)."""
        if self._full is None:
            dist, parent, _ = dijkstra(self._trav, self._start, self._goal_mask, False)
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


@runtime_checkable
class Explorer(Protocol):
    """Chooses the next goal of a robot. One instance serves every robot of a run."""

    def reset(self, seed: int) -> None:
        """Forget everything; called once before a run with the run's seed."""
        ...

    def choose(self, view: FrontierView) -> int | None:
        """Index into ``view.frontier_xy_m`` of the robot's next goal, or None to wait."""
        ...


_REGISTRY: Registry[Explorer] = Registry("explorer", "mrscore.explorers")


def register_explorer(name: str) -> Callable[[F], F]:
    """Decorator registering an :class:`Explorer` factory (e.g. the class) under ``name``."""
    return _REGISTRY.register(name)


def unregister_explorer(name: str) -> None:
    """Remove explorer ``name`` from the registry (no error if absent)."""
    _REGISTRY.unregister(name)


def explorers() -> list[str]:
    """Names of every registered explorer, sorted."""
    return _REGISTRY.names()


def create_explorer(name: str) -> Explorer:
    """A new explorer called ``name``; raises :class:`~mrscore.errors.SimulationError` if
    unknown."""
    return _REGISTRY.create(name)


@register_explorer("nearest_frontier")
class NearestFrontierExplorer:
    """Yamauchi (1998): go to the nearest reachable frontier of my own map."""

    def reset(self, seed: int) -> None:
        pass

    def choose(self, view: FrontierView) -> int | None:
        return view.nearest()


@register_explorer("utility")
class UtilityExplorer:
    """Burgard et al. (2005): maximise ``U - beta * V`` where V is my path cost normalised by
    the largest reachable one and U starts at 1 and is reduced by ``1 - d / laser range`` for
    every communicating robot's goal at distance ``d`` (the chance that robot sees the target).

    Args:
        beta: weight of the cost against the utility.
    """

    def __init__(self, beta: float = 1.0) -> None:
        self.beta = beta

    def reset(self, seed: int) -> None:
        pass

    def choose(self, view: FrontierView) -> int | None:
        d = view.distances_m()
        ok = np.isfinite(d)
        if not ok.any():
            return None
        utility = np.ones(len(view))
        for peer in view.peers.values():
            if peer.goal_xy_m is None:
                continue
            gap = np.hypot(
                view.frontier_xy_m[:, 0] - peer.goal_xy_m[0],
                view.frontier_xy_m[:, 1] - peer.goal_xy_m[1],
            )
            utility -= np.clip(1.0 - gap / view.laser_range_m, 0.0, None)
        cost = d / max(float(d[ok].max()), 1e-9)
        score = np.where(ok, utility - self.beta * cost, -np.inf)
        return int(np.argmax(score))


@register_explorer("minpos")
class MinPosExplorer:
    """Bautin et al. (2012): for each frontier cluster, my rank is the number of communicating
    robots closer to it than me (path distances on my map); pick the cluster where my rank is
    lowest, then the nearest target in it."""

    def reset(self, seed: int) -> None:
        pass

    def choose(self, view: FrontierView) -> int | None:
        d = view.distances_m()
        ok = np.isfinite(d)
        if not ok.any():
            return None
        labels = view.clusters()
        # One representative target per cluster: the one nearest to me.
        reps: list[int] = []
        for lab in np.unique(labels[ok]):
            idx = np.flatnonzero((labels == lab) & ok)
            reps.append(int(idx[np.argmin(d[idx])]))
        rank = np.zeros(len(reps), dtype=np.int64)
        for peer in view.peers.values():
            dp = view.distances_from_m(peer.xy_m)
            rank += np.asarray([dp[i] < d[i] for i in reps], dtype=np.int64)
        order = sorted(range(len(reps)), key=lambda k: (rank[k], d[reps[k]]))
        return reps[order[0]]


__all__ = [
    "Explorer",
    "FrontierView",
    "MinPosExplorer",
    "NearestFrontierExplorer",
    "PeerInfo",
    "UtilityExplorer",
    "create_explorer",
    "explorers",
    "register_explorer",
    "unregister_explorer",
]
