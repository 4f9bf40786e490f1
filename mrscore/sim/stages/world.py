"""The world stage: the scene of a run and its scheduled events.

It holds the ground truth, the doors open now, the moving obstacles' positions, the pybullet
:class:`~mrscore.sim.world.World` (the scene the lasers are cast in), the exact outlines as an
:class:`~mrscore.sim.raycast.EdgeIndex` (the motion model keeps every robot's body off them)
and the occupied cells of the current ground-truth grid (line-of-sight communication). In each
step, :meth:`WorldStage.fire_events` opens and closes the doors whose time has come and moves
the moving obstacles.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import numpy.typing as npt
from shapely.geometry import Polygon

from mrscore.errors import SimulationError, problem
from mrscore.maps.grid import OCCUPIED, OccupancyGrid
from mrscore.maps.ground_truth import GroundTruth
from mrscore.sim.raycast import EdgeIndex, polygon_edges
from mrscore.sim.stages.state import FleetState, RobotState
from mrscore.sim.world import World
from mrscore.spec.setup import DoorEvent, MovingObstacle, Setup


def moving_position(ob: MovingObstacle, t_s: float) -> tuple[float, float]:
    """Where moving obstacle ``ob`` is at ``t_s``: it loops over its waypoints at its speed
    from ``start_s`` on (at its first waypoint before)."""
    pts = np.asarray((*ob.waypoints, ob.waypoints[0]), dtype=np.float64)
    seg = np.hypot(*np.diff(pts, axis=0).T)
    total = float(seg.sum())
    if total <= 0.0 or t_s <= ob.start_s:
        return float(pts[0, 0]), float(pts[0, 1])
    s = (ob.speed_m_s * (t_s - ob.start_s)) % total
    i = int(np.searchsorted(np.cumsum(seg), s, side="right"))
    i = min(i, len(seg) - 1)
    before = float(np.cumsum(seg)[i] - seg[i])
    f = (s - before) / seg[i] if seg[i] > 0 else 0.0
    p = pts[i] + f * (pts[i + 1] - pts[i])
    return float(p[0]), float(p[1])


class WorldStage:
    """The scene of one run. Built in two steps: the constructor reads the ground truth (the
    grid every map is drawn in), :meth:`open` starts the pybullet world for the fleet.

    Args:
        setup: the setup.
        ground_truth: its ground truth (exact geometry with doors, or a raster).
    """

    def __init__(self, setup: Setup, ground_truth: GroundTruth) -> None:
        self.setup = setup
        self.gt = ground_truth
        self.res = setup.protocol.scoring_resolution_m
        self.open_doors: set[str] = set(ground_truth.initially_open)
        #: The ground-truth grid with the doors open at t = 0.
        self.grid = ground_truth.grid(self.res, open_doors=frozenset(self.open_doors))
        self._set_occupancy(self.grid)
        self.door_events = sorted(
            (e for e in setup.environment.events if isinstance(e, DoorEvent)), key=lambda e: e.t_s
        )
        self.door_cursor = 0
        #: Time of the last door change (-1: none yet).
        self.door_t = -1.0
        self.moving = [e for e in setup.environment.events if isinstance(e, MovingObstacle)]
        self.moving_xy: npt.NDArray[np.float64] = np.zeros((0, 2))
        self.static_polygons = self._static_geometry()

    def open(self, robots: Sequence[RobotState]) -> None:
        """Start the pybullet world with the fleet's bodies and build the edge index; the
        world is closed again if the index cannot be built."""
        self.world = World(
            static=self.static_polygons,
            doors=dict(self.gt.doors),
            obstacle_height_m=self.setup.environment.obstacle_height_m,
            robot_radii_m=[r.locomotion.footprint_radius_m for r in robots],
            robot_heights_m=[max(0.5, 2.0 * r.laser.height_m) for r in robots],
            moving_radii_m=[m.radius_m for m in self.moving],
            open_doors=self.open_doors,
        )
        try:
            self._build_edge_index()
        except BaseException:
            self.world.close()
            raise

    def reset(self) -> None:
        """Put an open world back in its state at t = 0 for a new run of the same fleet
        (doors as the ground truth starts them, moving obstacles at their start, schedule
        rewound), without starting a new physics client. The robots' bodies are placed again
        by the new run's sensing stage."""
        initial = set(self.gt.initially_open)
        changed = initial != self.open_doors
        for door in sorted(initial ^ self.open_doors):
            self.world.set_door(door, is_open=door in initial)
        self.open_doors = initial
        self.door_cursor = 0
        self.door_t = -1.0
        self.moving_xy = np.zeros((0, 2))
        if changed:
            self._set_occupancy(self.grid)
            self._build_edge_index()

    def close(self) -> None:
        """Disconnect the physics client."""
        self.world.close()

    def _static_geometry(self) -> list[Polygon]:
        if not self.gt.is_raster:
            return list(self.gt.static)
        # A raster ground truth: every row run of OCCUPIED cells becomes a rectangle.
        grid = self.gt.grid(self.res, open_doors=frozenset(self.gt.doors))
        occ = grid.data >= OCCUPIED
        ox, oy = self.grid.origin[0], self.grid.origin[1]
        out: list[Polygon] = []
        for r in range(occ.shape[0]):
            row = np.concatenate([[False], occ[r], [False]])
            edges = np.flatnonzero(row[1:] != row[:-1])
            for a, b in zip(edges[::2], edges[1::2], strict=True):
                x0, x1 = ox + a * self.res, ox + b * self.res
                y0, y1 = oy + r * self.res, oy + (r + 1) * self.res
                out.append(Polygon([(x0, y0), (x1, y0), (x1, y1), (x0, y1)]))
        return out

    def _build_edge_index(self) -> None:
        # The exact outlines: the motion model keeps every robot's body (and the laser's ray
        # starts) off them.
        e = self.setup.environment.extent
        polys = list(self.static_polygons) + [
            p for d, p in self.gt.doors.items() if d not in self.open_doors
        ]
        self.edge_index = EdgeIndex(
            polygon_edges(polys), (e.x_min_m, e.y_min_m, e.x_max_m, e.y_max_m)
        )

    def _set_occupancy(self, grid: OccupancyGrid) -> None:
        self.occupied = (grid.data >= OCCUPIED).astype(np.uint8)

    def clearance(self, x: float, y: float, reach_m: float) -> float:
        """Metres from (x, y) to the nearest edge of the exact static geometry and closed
        doors (at most ``reach_m``)."""
        return self.edge_index.distance(x, y, reach_m)

    def fire_events(self, fleet: FleetState) -> None:
        """Open and close the doors scheduled up to now and move the moving obstacles.

        Raises:
            SimulationError: a door event names no door of the ground truth.
        """
        changed = False
        while (
            self.door_cursor < len(self.door_events)
            and self.door_events[self.door_cursor].t_s <= fleet.t + 1e-9
        ):
            ev = self.door_events[self.door_cursor]
            self.door_cursor += 1
            if ev.door not in self.gt.doors:
                raise SimulationError(
                    problem(
                        self.setup.id,
                        "environment.events.door",
                        ev.door,
                        "is not a door of the ground-truth geometry",
                        f"use one of {sorted(self.gt.doors)}",
                    )
                )
            is_open = ev.action == "open"
            if (ev.door in self.open_doors) == is_open:
                continue
            if is_open:
                self.open_doors.add(ev.door)
            else:
                self.open_doors.discard(ev.door)
            self.world.set_door(ev.door, is_open=is_open)
            self._build_edge_index()
            fleet.event("door", None, door=ev.door, action=ev.action)
            self.door_t = fleet.t
            changed = True
        if changed:
            self._set_occupancy(self.gt.grid(self.res, open_doors=frozenset(self.open_doors)))
        if self.moving:
            self.moving_xy = np.asarray([moving_position(m, fleet.t) for m in self.moving])
            self.world.place(self.world.moving_bodies, self.moving_xy)


__all__ = ["WorldStage", "moving_position"]
