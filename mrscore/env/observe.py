"""What a robot observes, shared by the environment and by policies run as explorers.

One function of the simulator's state gives a robot's observation, whether the robot is an
agent of :class:`mrscore.env.MrscoreParallelEnv` or a robot of ``mrscore run`` driven by a
policy registered as an explorer (:mod:`mrscore.env.policy`): a policy sees the same arrays in
both, so a policy trained in the environment makes the same decisions in a sweep.

This module needs numpy and numba only (not PettingZoo or Gymnasium): the spaces that
describe these arrays are built in :mod:`mrscore.env.spaces`.

The keys (``docs/env.md`` describes them with their spaces):

- ``map``: (S, S) uint8 crop of the robot's own map around its estimated position, world
  axes (row 0 southmost, column 0 westmost), every crop cell the highest code of the map cells
  it covers: 0 unknown, 1 free, 2 frontier (free with an unknown 4-neighbour), 3 occupied;
  outside the map: 0.
- ``crop_origin``: (2,) float32 world x, y (m) of the crop's south-west corner.
- ``pose``: (3,) float32 estimated x, y (m), yaw (rad).
- ``t_s``: (1,) float32 simulated time.
- ``peers``: (N - 1, 5) float32, the other robots in fleet order: known (0/1), x, y, yaw as
  heard at the last map exchange over a link, and the age of that pose (s); absent with one
  robot.
- ``frontiers`` (goal actions): (K, 4) float32 goal candidates of the robot's last decision:
  valid (0/1), x, y (m, planning-block centre), path length (m); nearest first, ties in the
  order the simulator's planner reaches them, a candidate in the robot's own block last.
- ``needs_goal`` (goal actions): 1 when the robot asks for a goal now, else 0.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numba
import numpy as np
import numpy.typing as npt

from mrscore.errors import MrscoreError, problem
from mrscore.sim.explorers.view import FrontierView
from mrscore.sim.mapping import L_FREE_MAX, L_OCC_MIN
from mrscore.sim.paths import ALL_EXITS, OPEN, _pop, _push, expand
from mrscore.sim.stages.state import FleetState

#: Codes of the ``map`` crop.
UNKNOWN_CODE = 0
FREE_CODE = 1
FRONTIER_CODE = 2
OCCUPIED_CODE = 3


class EnvError(MrscoreError):
    """A bad environment option or action, or an episode that cannot go on."""


@dataclass(frozen=True)
class ObservationOptions:
    """What a robot observes.

    Attributes:
        crop_cells: side S of the ``map`` crop, in crop cells.
        crop_resolution_m: size of a crop cell, a whole multiple of the setup's map
            resolution (``protocol.scoring_resolution_m``); None: the map resolution.
        max_frontiers: rows K of ``frontiers``: the K nearest goal candidates.
    """

    crop_cells: int = 64
    crop_resolution_m: float | None = None
    max_frontiers: int = 16

    def check_sizes(self, where: str | None = None) -> None:
        """Raises EnvError for a crop or frontier count below 1."""
        if self.crop_cells < 1:
            raise EnvError(problem(where, "crop_cells", self.crop_cells, "is below 1", "use 64"))
        if self.max_frontiers < 1:
            raise EnvError(
                problem(where, "max_frontiers", self.max_frontiers, "is below 1", "use 16")
            )

    def factor(self, map_resolution_m: float, where: str | None = None) -> int:
        """Map cells per crop cell.

        Raises:
            EnvError: a crop size or resolution that does not fit the map.
        """
        self.check_sizes(where)
        if self.crop_resolution_m is None:
            return 1
        f = self.crop_resolution_m / map_resolution_m
        if not math.isfinite(f) or f < 1.0 - 1e-9 or abs(f - round(f)) > 1e-6:
            raise EnvError(
                problem(
                    where,
                    "crop_resolution_m",
                    self.crop_resolution_m,
                    f"is not a whole multiple of the map resolution {map_resolution_m} m",
                    f"use {map_resolution_m} m or a multiple of it",
                )
            )
        return round(f)


@numba.njit(cache=True)
def crop_codes(
    logodds: npt.NDArray[np.float32], r0: int, c0: int, size: int, f: int
) -> npt.NDArray[np.uint8]:
    """(size, size) crop codes of the fine map from fine cell (r0, c0), ``f`` fine cells per
    crop cell, each crop cell the maximum code of its fine cells."""
    rows, cols = logodds.shape
    span = size * f
    # The window's classes with a one-cell margin (unknown 0, free 1, occupied 3; outside
    # the map: 4, which is neither unknown nor a cell a frontier can border).
    cls = np.full((span + 2, span + 2), 4, dtype=np.uint8)
    for i in range(span + 2):
        r = r0 + i - 1
        if r < 0 or r >= rows:
            continue
        for j in range(span + 2):
            c = c0 + j - 1
            if c < 0 or c >= cols:
                continue
            v = logodds[r, c]
            if v >= L_OCC_MIN:
                cls[i, j] = OCCUPIED_CODE
            elif v <= L_FREE_MAX:
                cls[i, j] = FREE_CODE
            else:
                cls[i, j] = UNKNOWN_CODE
    out = np.zeros((size, size), dtype=np.uint8)
    # Crop cell of every window row / column (no division in the loop).
    cell = np.empty(span, dtype=np.int64)
    for j in range(span):
        cell[j] = j // f
    for i in range(span):
        a = cell[i]
        above = cls[i]
        here = cls[i + 1]
        below = cls[i + 2]
        row = out[a]
        for j in range(span):
            code = here[j + 1]
            if code == 4 or code == 0:
                continue
            if code == FREE_CODE and (
                above[j + 1] == 0 or below[j + 1] == 0 or here[j] == 0 or here[j + 2] == 0
            ):
                code = FRONTIER_CODE
            b = cell[j]
            if code > row[b]:
                row[b] = code
    return out


@numba.njit(cache=True)
def crop_fleet(
    maps: npt.NDArray[np.float32],
    which: npt.NDArray[np.int64],
    r0: npt.NDArray[np.int64],
    c0: npt.NDArray[np.int64],
    size: int,
    f: int,
) -> npt.NDArray[np.uint8]:
    """(len(which), size, size): :func:`crop_codes` of the maps ``maps[which[k]]``, each
    from its own corner (r0[k], c0[k])."""
    out = np.empty((which.shape[0], size, size), dtype=np.uint8)
    for k in range(which.shape[0]):
        out[k] = crop_codes(maps[which[k]], r0[k], c0[k], size, f)
    return out


@numba.njit(cache=True)
def _assemble(
    maps: npt.NDArray[np.float32],
    which: npt.NDArray[np.int64],
    poses: npt.NDArray[np.float64],
    heard: npt.NDArray[np.float64],
    t: float,
    ox: float,
    oy: float,
    res: float,
    half: int,
    size: int,
    f: int,
) -> tuple[
    npt.NDArray[np.uint8], npt.NDArray[np.float32], npt.NDArray[np.float32], npt.NDArray[np.float32]
]:
    # The arrays of the observations of robots ``which`` (poses: their estimated poses):
    # map crops, crop corners, poses and peer rows (every other robot, fleet order).
    m = which.shape[0]
    n = heard.shape[0]
    crops = np.empty((m, size, size), dtype=np.uint8)
    corners = np.empty((m, 2), dtype=np.float32)
    out_poses = np.empty((m, 3), dtype=np.float32)
    peers = np.zeros((m, max(n - 1, 0), 5), dtype=np.float32)
    for k in range(m):
        r0 = math.floor((poses[k, 1] - oy) / res) - half
        c0 = math.floor((poses[k, 0] - ox) / res) - half
        crops[k] = crop_codes(maps[which[k]], r0, c0, size, f)
        corners[k, 0] = ox + c0 * res
        corners[k, 1] = oy + r0 * res
        for d in range(3):
            out_poses[k, d] = poses[k, d]
        i = which[k]
        row = 0
        for j in range(n):
            if j == i:
                continue
            if not math.isnan(heard[i, j, 3]):
                peers[k, row, 0] = 1.0
                peers[k, row, 1] = heard[i, j, 0]
                peers[k, row, 2] = heard[i, j, 1]
                peers[k, row, 3] = heard[i, j, 2]
                peers[k, row, 4] = t - heard[i, j, 3]
            row += 1
    return crops, corners, out_poses, peers


@numba.njit(cache=True)
def _nearest_goals(
    traversable: npt.NDArray[np.uint8],
    start: int,
    goals: npt.NDArray[np.uint8],
    k: int,
    total: int,
    hd: npt.NDArray[np.float64],
    hi: npt.NDArray[np.int64],
    start_exits: int,
) -> tuple[
    npt.NDArray[np.int64], npt.NDArray[np.float64], npt.NDArray[np.float64], npt.NDArray[np.int64]
]:
    # The search of mrscore.sim.paths.dijkstra, stopped after the k-th goal block settled:
    # the goal blocks in the order it settles them, their distances in blocks, and the
    # search's distances and parents. Up to the first goal it does what the planner's early
    # exit does, and a settled block's parent is final, so the path to any goal found is the
    # planner's. The start block, which the planner takes only when no other goal is
    # reachable, comes last. ``total``: how many goal blocks there are (the search stops when
    # it has found them all).
    nr, nc = traversable.shape
    n = nr * nc
    dist = np.full(n, np.inf)
    parent = np.full(n, -1, dtype=np.int64)
    found = np.empty(k, dtype=np.int64)
    fdist = np.empty(k)
    m = 0
    size = _push(hd, hi, 0, 0.0, start)
    dist[start] = 0.0
    flat_t = traversable.ravel()
    flat_g = goals.ravel()
    inv_nc = 1.0 / nc
    wanted = min(k, total - (1 if flat_g[start] else 0))
    while size > 0 and m < wanted:
        d = hd[0]
        u = hi[0]
        size = _pop(hd, hi, size)
        if d > dist[u]:
            continue
        if flat_g[u] and u != start:
            found[m] = u
            fdist[m] = d
            m += 1
            continue
        if flat_t[u] != OPEN and u != start:
            continue
        exits = start_exits if u == start else ALL_EXITS
        size = expand(u, d, flat_t, flat_g, nr, nc, inv_nc, dist, parent, hd, hi, size, exits)
    if m < k and flat_g[start]:
        found[m] = start
        fdist[m] = 0.0
        m += 1
    return found[:m], fdist[:m], dist, parent


_HEAPS: dict[int, tuple[npt.NDArray[np.float64], npt.NDArray[np.int64]]] = {}


@dataclass(frozen=True)
class Candidates:
    """The goal candidates of one decision: ``rows`` (K, 4) as in ``frontiers``, for every
    valid row the index of its target in the :class:`FrontierView` and its planning block,
    and the search's distances and parents (the planner's paths to those blocks)."""

    rows: npt.NDArray[np.float32]
    targets: npt.NDArray[np.int64]
    blocks: npt.NDArray[np.int64]
    dist: npt.NDArray[np.float64] | None = None
    parent: npt.NDArray[np.int64] | None = None

    @property
    def count(self) -> int:
        """How many rows are valid (reachable candidates)."""
        return int(self.targets.size)


def candidates(view: FrontierView, k: int) -> Candidates:
    """The ``k`` nearest reachable goal candidates of ``view``, in the planner's order (the
    first is the target ``view.nearest()`` gives)."""
    rows = np.zeros((k, 4), dtype=np.float32)
    if len(view) == 0:
        none = np.zeros(0, dtype=np.int64)
        return Candidates(rows, none, none)
    # The view's planning grid, its start block and goal mask (the planner's own inputs).
    trav, start, mask = view._trav, view._start, view._goal_mask
    n = int(trav.size)
    heap = _HEAPS.get(n)
    if heap is None:
        heap = (np.empty(8 * n + 8), np.empty(8 * n + 8, dtype=np.int64))
        _HEAPS.clear()
        _HEAPS[n] = heap
    blocks, dist, search_dist, parent = _nearest_goals(
        trav, start, mask, k, len(view), heap[0], heap[1], view.start_exits
    )
    targets = np.searchsorted(view._blocks, blocks).astype(np.int64)
    m = targets.size
    rows[:m, 0] = 1.0
    rows[:m, 1:3] = view.frontier_xy_m[targets]
    rows[:m, 3] = dist * view._block_m
    return Candidates(rows, targets, blocks, search_dist, parent)


def choose(view: FrontierView, cands: Candidates, row: int) -> int:
    """The view's target index of candidate ``row``, with the view set to follow the path
    the search found to it (the planner's path, without searching again)."""
    assert cands.dist is not None and cands.parent is not None
    # FrontierView.path_to takes the parents of an early-exit search that found this goal.
    view._early = (cands.dist, cands.parent, int(cands.blocks[row]))
    return int(cands.targets[row])


def snap_goal(agent: str, goal: object, cands: Candidates) -> int:
    """Index (into ``cands``) of the valid candidate nearest to goal point ``goal``.

    Raises:
        EnvError: the goal is not two finite numbers.
    """
    xy = check_vector(agent, goal, 2, "goal")
    d = np.hypot(cands.rows[: cands.count, 1] - xy[0], cands.rows[: cands.count, 2] - xy[1])
    return int(np.argmin(d))


def check_vector(agent: str, action: object, size: int, what: str) -> npt.NDArray[np.float64]:
    """``action`` as a float64 vector of ``size`` finite numbers.

    Raises:
        EnvError: wrong shape, not numbers, or NaN / infinite values; the message names the
            agent.
    """
    try:
        arr = np.asarray(action, dtype=np.float64)
    except (TypeError, ValueError):
        raise EnvError(
            problem(f"agent {agent}", "action", action, f"is not a {what} of {size} numbers")
        ) from None
    if arr.shape != (size,):
        raise EnvError(
            problem(
                f"agent {agent}",
                "action",
                action,
                f"has shape {arr.shape}, a {what} has shape ({size},)",
                f"give {size} numbers",
            )
        )
    if not np.isfinite(arr).all():
        raise EnvError(
            problem(f"agent {agent}", "action", action, f"is not a finite {what}", "no NaN or inf")
        )
    return arr


def check_goal(
    agent: str, action: object, bounds: tuple[float, float, float, float]
) -> npt.NDArray[np.float64]:
    """A goal action as (x, y), checked to lie on the map.

    Raises:
        EnvError: not two finite numbers, or outside the map; the message names the agent.
    """
    xy = check_vector(agent, action, 2, "goal")
    x0, y0, x1, y1 = bounds
    tol = 1e-3
    if not (x0 - tol <= xy[0] <= x1 + tol and y0 - tol <= xy[1] <= y1 + tol):
        raise EnvError(
            problem(
                f"agent {agent}",
                "action",
                xy.tolist(),
                f"is outside the map [{x0:g}, {x1:g}] x [{y0:g}, {y1:g}] m",
                "give a point of the map",
            )
        )
    return xy


class Observer:
    """Builds the observations of a fleet's robots.

    Args:
        fleet: the simulator's fleet state.
        options: what a robot observes.
        goals: whether the robots take goal actions (adds ``frontiers`` and ``needs_goal``).
    """

    def __init__(self, fleet: FleetState, options: ObservationOptions, *, goals: bool) -> None:
        self.fleet = fleet
        self.options = options
        self.goals = goals
        self.f = options.factor(fleet.res, fleet.setup.id)
        self.n = len(fleet.robots)
        self._span = options.crop_cells * self.f
        self.rows = [np.zeros((options.max_frontiers, 4), dtype=np.float32) for _ in range(self.n)]
        self._others = [np.asarray([j for j in range(self.n) if j != i]) for i in range(self.n)]

    def observe(self, i: int, needs_goal: bool = False) -> dict[str, object]:
        """The observation of robot ``i`` now (``frontiers`` are its last decision's rows)."""
        needs = np.zeros(self.n, dtype=bool)
        needs[i] = needs_goal
        return self._build([i], needs)[0]

    def observe_all(self, needs_goal: npt.NDArray[np.bool_]) -> list[dict[str, object]]:
        """The observations of every robot now, in fleet order."""
        return self._build(range(self.n), needs_goal)

    def _build(
        self, which: Sequence[int], needs_goal: npt.NDArray[np.bool_]
    ) -> list[dict[str, object]]:
        fleet = self.fleet
        robots = fleet.robots
        idx = np.asarray(which, dtype=np.int64)
        poses = np.asarray([(robots[i].ex, robots[i].ey, robots[i].eyaw) for i in idx])
        t = fleet.t
        crops, corners, poses32, peers = _assemble(
            fleet.maps, idx, poses, fleet.heard, t, float(fleet.origin[0]),
            float(fleet.origin[1]), fleet.res, self._span // 2, self.options.crop_cells, self.f,
        )  # fmt: skip
        out: list[dict[str, object]] = []
        for k, i in enumerate(idx):
            obs: dict[str, object] = {
                "map": crops[k],
                "crop_origin": corners[k],
                "pose": poses32[k],
                "t_s": np.asarray([t], dtype=np.float32),
            }
            if self.n > 1:
                obs["peers"] = peers[k]
            if self.goals:
                obs["frontiers"] = self.rows[i].copy()
                obs["needs_goal"] = np.int64(1 if needs_goal[i] else 0)
            out.append(obs)
        return out


__all__ = [
    "FREE_CODE",
    "FRONTIER_CODE",
    "OCCUPIED_CODE",
    "UNKNOWN_CODE",
    "Candidates",
    "EnvError",
    "ObservationOptions",
    "Observer",
    "candidates",
    "check_goal",
    "check_vector",
    "choose",
    "crop_codes",
    "snap_goal",
]
