"""The sensing stage: which robots' scans are processed now, and their ranges.

Robots whose laser is due scan: their beams are cast at the true poses with pybullet's batched
ray tests (:meth:`mrscore.sim.world.World.cast`, the one laser caster of every run; see
:mod:`mrscore.sim.options`) and every noisy laser draws one range-noise value per beam, in the
order of the scans. Which scans are processed follows gmapping (see
:meth:`SensingStage.scan_needed`). The result, a :class:`Scans`, goes to the mapping stage.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from mrscore.sim.lidar import rays
from mrscore.sim.stages.state import FleetState, Offsets, RobotState
from mrscore.sim.stages.world import WorldStage

#: Scans from an unchanged pose after which further ones are not processed.
STATIC_SCANS = 4
STATIC_RESCAN_S = 1.0
#: Motion after which the mapper processes the next scan (gmapping's linearUpdate and
#: angularUpdate; gmapping's defaults are 1.0 m and 0.5 rad).
MAP_UPDATE_M = 0.3
MAP_UPDATE_RAD = 0.3


class ScanConstants:
    """Every robot's laser and footprint as arrays, for mapping several scans at once."""

    def __init__(self, robots: Sequence[RobotState], footprints: dict[float, Offsets]) -> None:
        lasers = [r.laser for r in robots]
        self.beams = np.asarray([las.angles_rad.shape[0] for las in lasers], dtype=np.int64)
        self.start_m = np.asarray([las.start_m for las in lasers], dtype=np.float64)
        self.min_m = np.asarray([las.min_range_m for las in lasers], dtype=np.float64)
        self.max_m = np.asarray([las.max_range_m for las in lasers], dtype=np.float64)
        self.height_m = np.asarray([las.height_m for las in lasers], dtype=np.float64)
        self.noise_std_m = np.asarray([las.noise_std_m for las in lasers], dtype=np.float64)
        self._angles = [las.angles_rad for las in lasers]
        same = all(np.array_equal(a, self._angles[0]) for a in self._angles)
        self._uniform_angles: npt.NDArray[np.float64] | None = self._angles[0] if same else None
        self._fp = [footprints[r.locomotion.footprint_radius_m] for r in robots]
        radii = {r.locomotion.footprint_radius_m for r in robots}
        self._uniform_fp = self._fp[0] if len(radii) == 1 else None

    def angles(self, due: Sequence[int]) -> npt.NDArray[np.float64]:
        """The beam angles of the scans of robots ``due``, concatenated."""
        if self._uniform_angles is not None:
            return np.tile(self._uniform_angles, len(due))
        return np.concatenate([self._angles[i] for i in due])

    def footprints(
        self, due: Sequence[int]
    ) -> tuple[npt.NDArray[np.int64], npt.NDArray[np.int64], npt.NDArray[np.int64]]:
        """Footprint offsets of robots ``due``, concatenated, and where each one starts."""
        if self._uniform_fp is not None:
            fr, fc = self._uniform_fp
            start = np.arange(len(due) + 1, dtype=np.int64) * fr.shape[0]
            return np.tile(fr, len(due)), np.tile(fc, len(due)), start
        parts = [self._fp[i] for i in due]
        start = np.zeros(len(due) + 1, dtype=np.int64)
        np.cumsum([f[0].shape[0] for f in parts], out=start[1:])
        return (
            np.concatenate([f[0] for f in parts]),
            np.concatenate([f[1] for f in parts]),
            start,
        )


@dataclass(frozen=True)
class Scans:
    """The scans of one step, to be mapped.

    Attributes:
        due: fleet indices of the robots that scanned, in order.
        beam_start: (len(due) + 1,) where each scan's beams start in the arrays below.
        angles: beam directions relative to each robot's heading.
        fractions: hit fraction along every ray (1.0: no hit).
        noise: range noise of every beam, metres.
        teammate: whether every beam hit a robot's body.
    """

    due: list[int]
    beam_start: npt.NDArray[np.int64]
    angles: npt.NDArray[np.float64]
    fractions: npt.NDArray[np.float64]
    noise: npt.NDArray[np.float64]
    teammate: npt.NDArray[np.bool_]

    @property
    def index(self) -> npt.NDArray[np.int64]:
        """``due`` as an array."""
        return np.asarray(self.due, dtype=np.int64)

    @property
    def counts(self) -> npt.NDArray[np.int64]:
        """Beams of every scan."""
        return np.diff(self.beam_start)


class SensingStage:
    """Scans the due robots' lasers in the pybullet world."""

    def __init__(self, fleet: FleetState, world: WorldStage) -> None:
        self.fleet = fleet
        self.world = world
        self.consts = ScanConstants(fleet.robots, fleet.footprints)
        self._is_robot_body: npt.NDArray[np.bool_] | None = None
        self._placed_xy = np.full((len(fleet.robots), 2), np.nan)

    def scan_needed(self, r: RobotState) -> bool:
        """Whether the mapper processes the scan ``r``'s laser takes now. As gmapping's
        ``linearUpdate``/``angularUpdate``, a scan is processed after the robot moved
        :data:`MAP_UPDATE_M` or turned :data:`MAP_UPDATE_RAD` since the last processed one;
        a robot standing still processes :data:`STATIC_SCANS` scans of its pose, then one every
        :data:`STATIC_RESCAN_S` (others may have moved); any scan is processed while doors
        change or obstacles move."""
        t = self.fleet.t
        if (
            r.scan_pose is None
            or r.force_scan
            or self.world.moving
            or self.world.door_t >= r.scan_t
        ):
            return True
        x, y, yaw = r.scan_pose
        if (x, y, yaw) == (r.x, r.y, r.yaw):
            # Standing still (often waiting for another robot): look again now and then.
            return r.same_pose_scans < STATIC_SCANS or t - r.scan_t >= STATIC_RESCAN_S
        turn = abs(math.atan2(math.sin(r.yaw - yaw), math.cos(r.yaw - yaw)))
        return math.hypot(r.x - x, r.y - y) >= MAP_UPDATE_M or turn >= MAP_UPDATE_RAD

    def cast(
        self, ray_from: npt.NDArray[np.float64], ray_to: npt.NDArray[np.float64]
    ) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.bool_]]:
        """Hit fraction of every ray in the pybullet world and whether it hit a robot."""
        frac, body = self.world.world.cast(ray_from, ray_to)
        if self._is_robot_body is None:
            ids = np.asarray(self.world.world.robot_bodies, dtype=np.int64)
            self._is_robot_body = np.zeros(int(ids.max(initial=0)) + 2, dtype=bool)
            self._is_robot_body[ids] = True
        # Body ids beyond the table (or -1, no hit) are not robots.
        table = self._is_robot_body
        return frac, table[np.clip(body, -1, table.shape[0] - 1)]

    def scan(self) -> Scans | None:
        """The scans processed in this step (None when there are none)."""
        fleet = self.fleet
        t = fleet.t
        due: list[int] = []
        for i, r in enumerate(fleet.robots):
            if t < r.next_scan_s - 1e-9:
                continue
            r.next_scan_s += r.laser.period_s
            if r.next_scan_s <= t:
                r.next_scan_s = t + r.laser.period_s
            if self.scan_needed(r):
                due.append(i)
        if not due:
            return None
        robots = fleet.robots
        world = self.world.world
        xy = np.asarray([[r.x, r.y] for r in robots])
        # Only the robots that moved since their bodies were last placed.
        moved = np.flatnonzero((xy != self._placed_xy).any(axis=1))
        if moved.size:
            world.place([world.robot_bodies[j] for j in moved], xy[moved])
            self._placed_xy[moved] = xy[moved]
        sc = self.consts
        d = np.asarray(due, dtype=np.int64)
        counts = sc.beams[d]
        beam_start = np.zeros(len(due) + 1, dtype=np.int64)
        np.cumsum(counts, out=beam_start[1:])
        angles = sc.angles(due)
        pose = np.asarray([(robots[i].x, robots[i].y, robots[i].yaw) for i in due])
        # Rays at the true poses.
        ray_from, ray_to = rays(
            np.repeat(pose[:, 0], counts),
            np.repeat(pose[:, 1], counts),
            np.repeat(pose[:, 2], counts) + angles,
            np.repeat(sc.start_m[d], counts),
            np.repeat(sc.max_m[d], counts),
            np.repeat(sc.height_m[d], counts),
        )
        frac, teammate = self.cast(ray_from, ray_to)
        # Range noise: one draw per beam of every noisy laser, in the order of the scans.
        noise = np.zeros(frac.shape[0])
        std = np.repeat(sc.noise_std_m[d], counts)
        sel = std > 0
        if sel.any():
            noise[sel] = std[sel] * fleet.rng.standard_normal(int(sel.sum()))
        return Scans(due, beam_start, angles, frac, noise, teammate)


__all__ = [
    "MAP_UPDATE_M",
    "MAP_UPDATE_RAD",
    "STATIC_RESCAN_S",
    "STATIC_SCANS",
    "ScanConstants",
    "Scans",
    "SensingStage",
]
