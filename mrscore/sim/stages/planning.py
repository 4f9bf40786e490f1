"""The planning stage: when a robot needs a new goal, and the explorer's choice of it.

Replanning is event-driven: a robot plans when it has no goal, reaches it, its goal block and
the blocks around it are no longer frontiers (checked after each map change), an obstacle
appears on the next stretch of its path, it has been blocked for :data:`BLOCKED_REPLAN_S`, or
it did not move :data:`PROGRESS_DISTANCE_M` in :data:`PROGRESS_TIMEOUT_S` (the goal is then
avoided for :data:`BLACKLIST_S`, as is a goal reached while still a frontier). A plan updates
the robot's planning grid (:class:`mrscore.sim.planning.PlanningState`), builds the
:class:`~mrscore.sim.explorers.FrontierView` of its goal candidates and asks the explorer.
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

from mrscore.sim.explorers import Explorer, FrontierView, PeerInfo
from mrscore.sim.frontiers import MIN_FRONTIER_CELLS, block_is_frontier
from mrscore.sim.planning import CLOSED, PlanningState, path_blocked, start_exits
from mrscore.sim.stages.state import FleetState, RobotState

#: A goal closer than this (metres, estimated pose) is reached.
GOAL_TOLERANCE_M = 0.6
#: Replan after being blocked by a contact this long, seconds.
BLOCKED_REPLAN_S = 2.0
#: Give up a goal after this long without moving PROGRESS_DISTANCE_M, seconds.
PROGRESS_TIMEOUT_S = 10.0
PROGRESS_DISTANCE_M = 0.5
#: A given-up goal (and targets within BLACKLIST_RADIUS_M of it) is avoided this long, seconds.
BLACKLIST_S = 30.0
BLACKLIST_RADIUS_M = 1.0
#: A robot without a reachable frontier asks its explorer again after this long, seconds.
IDLE_RETRY_S = 1.0
#: How many upcoming waypoints are checked for newly seen obstacles.
PATH_CHECK_WAYPOINTS = 10


class PlanningStage:
    """Decides who replans and gives them goals and paths."""

    def __init__(self, fleet: FleetState, explorer: Explorer) -> None:
        self.fleet = fleet
        self.explorer = explorer

    def plan(self) -> None:
        """Check every robot's goal and replan those that need it."""
        for i, r in enumerate(self.fleet.robots):
            if self.check(r):
                self._replan(i, r)

    def check(self, r: RobotState) -> bool:
        """Apply the replanning rules to robot ``r`` now (their events included); True when
        it needs a goal. :meth:`plan` is ``check`` then :meth:`_replan` robot by robot."""
        fleet = self.fleet
        t = fleet.t
        k = fleet.k
        if r.goal_xy is not None and not r.replan:
            nc = -(-fleet.shape[1] // k)
            if math.hypot(r.goal_xy[0] - r.ex, r.goal_xy[1] - r.ey) < GOAL_TOLERANCE_M:
                if r.scan_pose != (r.x, r.y, r.yaw):
                    # Judge the goal on a scan taken here: process the next one.
                    r.force_scan = True
                    return False
                r.replan = True
                if r.goal_block is not None and block_is_frontier(
                    r.logodds, k, r.goal_block // nc, r.goal_block % nc
                ):
                    # Reached but still a frontier: its unknown cells cannot be seen from
                    # here (e.g. the inside of a wall), so do not come back at once.
                    r.blacklist.append((r.goal_xy[0], r.goal_xy[1], t + BLACKLIST_S))
            elif (
                r.map_changed
                and r.goal_block is not None
                and (
                    not self._frontier_near(r, r.goal_block // nc, r.goal_block % nc)
                    or self._path_blocked(r)
                )
            ):
                r.replan = True
            if r.goal_xy is not None and t - r.progress_t > PROGRESS_TIMEOUT_S:
                r.progress_t = t
                r.blacklist.append((r.goal_xy[0], r.goal_xy[1], t + BLACKLIST_S))
                fleet.event("goal_abandoned", r.rid, x_m=r.goal_xy[0], y_m=r.goal_xy[1])
                r.replan = True
            if r.blocked_since is not None and t - r.blocked_since > BLOCKED_REPLAN_S:
                r.replan = True
                r.blocked_since = t
        r.map_changed = False
        if r.goal_xy is None and t >= r.idle_until:
            r.replan = True
        return r.replan

    def _frontier_near(self, r: RobotState, br: int, bc: int) -> bool:
        """True while the goal block or one of its 8 neighbours is still a frontier: a goal
        that merely shifts by a block as the map grows is kept, saving a replan per scan."""
        k = self.fleet.k
        nr, nc = -(-self.fleet.shape[0] // k), -(-self.fleet.shape[1] // k)
        for dr in (0, -1, 1):
            for dc in (0, -1, 1):
                if (
                    0 <= br + dr < nr
                    and 0 <= bc + dc < nc
                    and block_is_frontier(r.logodds, k, br + dr, bc + dc)
                ):
                    return True
        return False

    def _path_blocked(self, r: RobotState) -> bool:
        origin = self.fleet.origin
        return bool(
            path_blocked(
                r.logodds,
                r.path,
                r.path_index,
                PATH_CHECK_WAYPOINTS,
                origin[0],
                origin[1],
                self.fleet.res,
            )
        )

    def _replan(self, i: int, r: RobotState) -> None:
        view = self.view(i, r)
        self.apply(r, view, self.explorer.choose(view) if len(view) else None)

    def view(self, i: int, r: RobotState) -> FrontierView:
        """The :class:`FrontierView` of robot ``i`` (``r``) asking for a goal now: its
        planning grid brought up to date, its goal candidates and the peers it hears.

        Teammates it hears are planned around; when they leave it no reachable frontier (a
        teammate in the only door), the view is the one without them: a robot waits idle only
        when its own map has no frontier it can reach."""
        fleet = self.fleet
        origin = fleet.origin
        r.replan = False
        if r.planning is None:
            offr, offc = fleet.inflation[r.locomotion.footprint_radius_m]
            r.planning = PlanningState(
                fleet.shape, fleet.k, offr, offc, fleet.res, (origin[0], origin[1])
            )
        codes, anchors_m, clear, counts = r.planning.update(r.logodds)
        links = np.flatnonzero(fleet.links[i])
        view = self._view(i, r, codes, anchors_m, clear, counts, links)
        if links.size and view.nearest() is None:
            view = self._view(i, r, codes, anchors_m, clear, counts, links[:0])
        return view

    def _view(
        self,
        i: int,
        r: RobotState,
        codes: npt.NDArray[np.uint8],
        anchors_m: npt.NDArray[np.float64],
        clear: npt.NDArray[np.uint8],
        counts: npt.NDArray[np.int32],
        avoid: npt.NDArray[np.intp],
    ) -> FrontierView:
        """The view on the planning grid ``codes`` with the teammates ``avoid`` (fleet
        indices) closed off."""
        fleet = self.fleet
        origin = fleet.origin
        trav = codes.copy()
        # Teammates are not in the maps, but their positions are shared: plan around the ones
        # it can communicate with (its own block stays open).
        for j in avoid:
            o = fleet.robots[j]
            br = math.floor((o.ey - origin[1]) / fleet.block_m)
            bc = math.floor((o.ex - origin[0]) / fleet.block_m)
            trav[max(0, br - 1) : br + 2, max(0, bc - 1) : bc + 2] = CLOSED
        # Goals only where the block centre is clear of walls: a frontier hugging a wall is
        # mostly the wall's unseen inside, and chasing those costs long detours; passages
        # narrower than a block still plan through their anchors.
        goal_mask = (counts >= MIN_FRONTIER_CELLS) & (trav > 0) & (clear > 0)
        r.blacklist = [b for b in r.blacklist if b[2] > fleet.t]
        if r.blacklist:
            nr, nc = goal_mask.shape
            cy = origin[1] + (np.arange(nr) + 0.5) * fleet.block_m
            cx = origin[0] + (np.arange(nc) + 0.5) * fleet.block_m
            for bx, by, _ in r.blacklist:
                near = (cy[:, None] - by) ** 2 + (cx[None, :] - bx) ** 2
                goal_mask &= near > BLACKLIST_RADIUS_M**2
        blocks = np.flatnonzero(goal_mask.ravel()).astype(np.int64)
        peers = {
            fleet.robots[j].rid: PeerInfo(
                (fleet.robots[j].ex, fleet.robots[j].ey), fleet.robots[j].goal_xy
            )
            for j in np.flatnonzero(fleet.links[i])
        }
        start = math.floor((r.ey - origin[1]) / fleet.block_m), math.floor(
            (r.ex - origin[0]) / fleet.block_m
        )
        nr, nc = trav.shape
        start_block = min(nr - 1, max(0, start[0])) * nc + min(nc - 1, max(0, start[1]))
        exits = start_exits(
            r.logodds, trav, anchors_m, start_block, r.ex, r.ey, origin[0], origin[1], fleet.res
        )
        view = FrontierView(
            r.rid,
            fleet.t,
            (r.ex, r.ey),
            trav,
            blocks,
            fleet.block_m,
            (origin[0], origin[1]),
            peers,
            r.laser.max_range_m,
            anchors_xy_m=anchors_m,
            fleet=fleet,
            robot_index=i,
            start_exits=exits,
        )
        return view

    def apply(self, r: RobotState, view: FrontierView, choice: int | None) -> None:
        """Give robot ``r`` goal ``choice`` (an index of ``view``'s targets) and its path, or
        none (None: it waits and asks again after :data:`IDLE_RETRY_S`)."""
        fleet = self.fleet
        had_goal = r.goal_xy is not None
        if choice is None:
            if r.goal_xy is not None:
                fleet.event("idle", r.rid)
            r.goal_xy = None
            r.goal_block = None
            r.path = np.zeros((0, 2))
            fleet.paths_changed = True
            r.idle_until = fleet.t + IDLE_RETRY_S
            return
        r.goal_block = view.block(choice)
        gx, gy = view.frontier_xy_m[choice]
        r.goal_xy = (float(gx), float(gy))
        r.path = view.path_to(choice)
        fleet.paths_changed = True
        r.path_index = 0
        if not had_goal:
            r.progress_xy = (r.x, r.y)
            r.progress_t = fleet.t
        fleet.event("goal", r.rid, x_m=round(float(gx), 3), y_m=round(float(gy), 3))


__all__ = [
    "BLACKLIST_RADIUS_M",
    "BLACKLIST_S",
    "BLOCKED_REPLAN_S",
    "GOAL_TOLERANCE_M",
    "IDLE_RETRY_S",
    "PATH_CHECK_WAYPOINTS",
    "PROGRESS_DISTANCE_M",
    "PROGRESS_TIMEOUT_S",
    "PlanningStage",
]
