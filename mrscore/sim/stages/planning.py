"""The planning stage: when a robot needs a new goal, and the explorer's choice of it.

Replanning is event-driven: a robot plans when it has no goal, reaches it, its goal block and
the blocks around it are no longer frontiers (checked after each map change), an obstacle
appears on the next stretch of its path, it has been blocked for :data:`BLOCKED_REPLAN_S`, or
the path left to its goal did not get :data:`PROGRESS_DISTANCE_M` shorter in
:data:`PROGRESS_TIMEOUT_S` (the goal is then avoided for :data:`BLACKLIST_S`, as is a goal
reached while still a frontier; :func:`path_left`); a robot type's
navigation factors replace these two times and :data:`BLACKLIST_RADIUS_M` (the resolved values
are on :class:`~mrscore.sim.stages.state.RobotState`). A plan updates the robot's planning grid
(:class:`mrscore.sim.planning.PlanningState`), builds the
:class:`~mrscore.sim.explorers.FrontierView` of its goal candidates and asks the explorer.
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

from mrscore.errors import SimulationError, problem
from mrscore.sim.comms import walls_crossed
from mrscore.sim.explorers import Explorer, FrontierView, PeerInfo
from mrscore.sim.explorers.view import block_index
from mrscore.sim.frontiers import MIN_FRONTIER_CELLS, block_is_frontier
from mrscore.sim.planning import (
    CLOSED,
    OPEN,
    PlanningState,
    escape_block,
    path_blocked,
    start_exits,
)
from mrscore.sim.stages.state import (
    BLACKLIST_RADIUS_M,
    BLACKLIST_S,
    PROGRESS_TIMEOUT_S,
    FleetState,
    RobotState,
)
from mrscore.sim.stages.world import WorldStage

#: A goal closer than this (metres, estimated pose) is reached.
GOAL_TOLERANCE_M = 0.6
#: Replan after being blocked by a contact this long, seconds.
BLOCKED_REPLAN_S = 2.0
#: Progress that resets the give-up timer (PROGRESS_TIMEOUT_S, or the robot type's
#: ``navigation.progress_timeout_s``): the path left to the goal got this much shorter than
#: at the last progress, metres.
PROGRESS_DISTANCE_M = 0.5
#: A robot without a reachable frontier asks its explorer again after this long, seconds.
IDLE_RETRY_S = 1.0
#: How many upcoming waypoints are checked for newly seen obstacles.
PATH_CHECK_WAYPOINTS = 10


def path_left(r: RobotState) -> float:
    """The length of robot ``r``'s path left to its goal, metres: from its estimated pose to
    the next waypoint, then along the path.

    The give-up rule measures progress with it, not with the distance driven: a robot that
    drives in circles, re-planning to the same goal every few seconds, moves but gets no
    closer, and gives the goal up; a detour that the map reveals does not count against a
    robot while it follows it. The lengths along the path are kept on the robot
    (:attr:`~mrscore.sim.stages.state.RobotState.path_left_m`), computed again for a path set
    without them."""
    if r.path_left_m.shape[0] != r.path.shape[0]:
        steps = np.hypot(*np.diff(r.path, axis=0).T)
        r.path_left_m = np.concatenate([np.cumsum(steps[::-1])[::-1], [0.0]])
    i = min(r.path_index, r.path.shape[0] - 1)
    return math.hypot(r.path[i, 0] - r.ex, r.path[i, 1] - r.ey) + float(r.path_left_m[i])


def close_discs(
    trav: npt.NDArray[np.uint8],
    discs: npt.NDArray[np.float64],
    block_m: float,
    origin_xy_m: tuple[float, float],
) -> None:
    """Mark :data:`~mrscore.sim.paths.CLOSED` in the planning grid ``trav`` (in place) every
    block whose square comes closer than a disc's radius to its centre (``discs``: rows x, y,
    radius, metres), as an obstacle inflated by that radius closes every cell it reaches."""
    nr, nc = trav.shape
    for x, y, radius in discs.tolist():
        c0 = max(0, math.floor((x - radius - origin_xy_m[0]) / block_m))
        c1 = min(nc - 1, math.floor((x + radius - origin_xy_m[0]) / block_m))
        r0 = max(0, math.floor((y - radius - origin_xy_m[1]) / block_m))
        r1 = min(nr - 1, math.floor((y + radius - origin_xy_m[1]) / block_m))
        for br in range(r0, r1 + 1):
            lo_y = origin_xy_m[1] + br * block_m
            gap_y = max(0.0, lo_y - y, y - (lo_y + block_m))
            for bc in range(c0, c1 + 1):
                lo_x = origin_xy_m[0] + bc * block_m
                gap_x = max(0.0, lo_x - x, x - (lo_x + block_m))
                if gap_x * gap_x + gap_y * gap_y < radius * radius:
                    trav[br, bc] = CLOSED


class PlanningStage:
    """Decides who replans and gives them goals and paths. ``world`` (the run's world stage)
    is needed when a robot type sees its teammates as obstacles (they are seen in line of
    sight on its current ground truth)."""

    def __init__(
        self, fleet: FleetState, explorer: Explorer, world: WorldStage | None = None
    ) -> None:
        self.fleet = fleet
        self.explorer = explorer
        self.world = world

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
                # Reaching a goal is progress; the next goal's path is measured afresh.
                r.progress_t = t
                r.progress_left_m = math.inf
                if r.goal_block is not None and block_is_frontier(
                    r.logodds, k, r.goal_block // nc, r.goal_block % nc
                ):
                    # Reached but still a frontier: its unknown cells cannot be seen from
                    # here (e.g. the inside of a wall), so do not come back at once.
                    r.blacklist.append((r.goal_xy[0], r.goal_xy[1], t + r.blacklist_s))
            elif (
                r.map_changed
                and r.goal_block is not None
                and (
                    not self._frontier_near(r, r.goal_block // nc, r.goal_block % nc)
                    or self._path_blocked(r)
                )
            ):
                r.replan = True
            if r.goal_xy is not None and t - r.progress_t > r.progress_timeout_s:
                r.progress_t = t
                r.progress_left_m = math.inf
                r.blacklist.append((r.goal_xy[0], r.goal_xy[1], t + r.blacklist_s))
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

        Teammates it hears are planned around (or, with the robot type's
        ``navigation.peers_as_obstacles``, the teammates its laser sees: :meth:`seen_peers`);
        when they leave it no reachable frontier (a teammate in the only door), the view is the
        one without them: a robot waits idle only when its own map has no frontier it can
        reach."""
        fleet = self.fleet
        origin = fleet.origin
        r.replan = False
        if r.planning is None:
            offr, offc = fleet.inflation[r.inflation_key]
            r.planning = PlanningState(
                fleet.shape, fleet.k, offr, offc, fleet.res, (origin[0], origin[1])
            )
        codes, anchors_m, clear, counts = r.planning.update(r.logodds)
        if r.peer_obstacle_range_m is None:
            links = np.flatnonzero(fleet.links[i])
            view = self._view(i, r, codes, anchors_m, clear, counts, links)
            if links.size and view.nearest() is None:
                view = self._view(i, r, codes, anchors_m, clear, counts, links[:0])
            return view
        seen = self.seen_peers(i, r)
        view = self._view(i, r, codes, anchors_m, clear, counts, seen_xy_r=seen)
        if seen.shape[0] and view.nearest() is None:
            view = self._view(i, r, codes, anchors_m, clear, counts, seen_xy_r=seen[:0])
        return view

    def seen_peers(self, i: int, r: RobotState) -> npt.NDArray[np.float64]:
        """The teammates robot ``i`` (``r``) sees as obstacles now: those within its
        ``peer_obstacle_range_m`` with no OCCUPIED cell of the current ground truth between
        the two (as the ``line_of_sight`` communication model), as rows x, y (in the robot's
        map frame: where its laser puts them, seen from its estimated pose) and the disc
        radius to close (their footprint radius plus its ``peer_margin_m``).

        Raises:
            SimulationError: the stage was built without the world stage.
        """
        fleet = self.fleet
        reach = r.peer_obstacle_range_m
        if reach is None:
            return np.zeros((0, 3))
        if self.world is None:
            raise SimulationError(
                problem(
                    fleet.setup.id,
                    "navigation.peers_as_obstacles",
                    True,
                    "the planning stage has no world stage to see teammates in",
                    "build PlanningStage with the run's world stage",
                )
            )
        occupied = self.world.occupied
        ox, oy = fleet.origin[0], fleet.origin[1]
        # The laser measures a teammate relative to the true pose; the robot places that
        # offset at its estimated pose (the identity under perfect localization).
        turn = r.eyaw - r.yaw
        cos_t, sin_t = math.cos(turn), math.sin(turn)
        out: list[tuple[float, float, float]] = []
        for j, o in enumerate(fleet.robots):
            if j == i:
                continue
            dx, dy = o.x - r.x, o.y - r.y
            if math.hypot(dx, dy) > reach:
                continue
            walls = walls_crossed(
                occupied,
                (r.x - ox) / fleet.res,
                (r.y - oy) / fleet.res,
                (o.x - ox) / fleet.res,
                (o.y - oy) / fleet.res,
            )
            if walls:
                continue
            out.append(
                (
                    r.ex + cos_t * dx - sin_t * dy,
                    r.ey + sin_t * dx + cos_t * dy,
                    o.locomotion.footprint_radius_m + r.peer_margin_m,
                )
            )
        return np.asarray(out, dtype=np.float64).reshape(-1, 3)

    def _view(
        self,
        i: int,
        r: RobotState,
        codes: npt.NDArray[np.uint8],
        anchors_m: npt.NDArray[np.float64],
        clear: npt.NDArray[np.uint8],
        counts: npt.NDArray[np.int32],
        avoid: npt.NDArray[np.intp] | None = None,
        seen_xy_r: npt.NDArray[np.float64] | None = None,
    ) -> FrontierView:
        """The view on the planning grid ``codes`` with the teammates ``avoid`` (fleet
        indices) closed off, or the discs ``seen_xy_r`` (rows x, y, radius: teammates seen as
        obstacles, :meth:`seen_peers`)."""
        fleet = self.fleet
        origin = fleet.origin
        trav = codes.copy()
        # Teammates are not in the maps, but their positions are shared: plan around the ones
        # it can communicate with (its own block stays open).
        for j in avoid if avoid is not None else ():
            o = fleet.robots[j]
            br = math.floor((o.ey - origin[1]) / fleet.block_m)
            bc = math.floor((o.ex - origin[0]) / fleet.block_m)
            trav[max(0, br - 1) : br + 2, max(0, bc - 1) : bc + 2] = CLOSED
        if seen_xy_r is not None and seen_xy_r.shape[0]:
            close_discs(trav, seen_xy_r, fleet.block_m, (origin[0], origin[1]))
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
                goal_mask &= near > r.blacklist_radius_m**2
        blocks = np.flatnonzero(goal_mask.ravel()).astype(np.int64)
        peers = {
            fleet.robots[j].rid: PeerInfo(
                (fleet.robots[j].ex, fleet.robots[j].ey), fleet.robots[j].goal_xy
            )
            for j in np.flatnonzero(fleet.links[i])
        }
        start_block = block_index((r.ex, r.ey), (origin[0], origin[1]), fleet.block_m, trav.shape)
        escape = escape_block(
            r.logodds, codes, anchors_m, start_block, r.ex, r.ey, origin[0], origin[1], fleet.res
        )
        if escape is not None and trav.ravel()[escape] == OPEN:
            # Boxed in by the inflation: leave by the nearest open block (escape_block).
            start_block = escape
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
            start_block=start_block,
        )
        return view

    def apply(self, r: RobotState, view: FrontierView, choice: int | None) -> None:
        """Give robot ``r`` goal ``choice`` (an index of ``view``'s targets) and its path, or
        none (None: it waits and asks again after :data:`IDLE_RETRY_S`)."""
        fleet = self.fleet
        if choice is None:
            if r.goal_xy is not None:
                fleet.event("idle", r.rid)
            r.goal_xy = None
            r.goal_block = None
            r.path = np.zeros((0, 2))
            r.path_left_m = np.zeros(0)
            fleet.paths_changed = True
            r.idle_until = fleet.t + IDLE_RETRY_S
            return
        previous = r.goal_xy
        r.goal_block = view.block(choice)
        gx, gy = view.frontier_xy_m[choice]
        r.goal_xy = (float(gx), float(gy))
        r.path = view.path_to(choice)
        r.path_left_m = np.zeros(0)  # computed by path_left below
        fleet.paths_changed = True
        r.path_index = 0
        left = path_left(r)
        if previous is None:
            r.progress_t = fleet.t
        if previous is None or (
            math.hypot(previous[0] - gx, previous[1] - gy) > r.blacklist_radius_m
        ):
            r.progress_left_m = left
        else:
            # The same goal again (or one beside it), re-planned on the way: progress is still
            # measured against the shortest path it had, so re-planning in a cycle does not
            # reset the rule (a goal reached or given up has reset it to infinity).
            r.progress_left_m = min(r.progress_left_m, left)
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
    "close_discs",
    "path_left",
]
