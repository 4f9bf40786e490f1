"""The mapping stage: scans and bumper contacts into every robot's own map.

Scans are mapped at the robot's *estimated* pose, so odometry drift shows in its map, with the
compiled kernel :func:`mrscore.sim.mapping.map_scans` (all the step's scans in one pass); a wall
contact marks the cells in front of the bumper OCCUPIED (:meth:`MappingStage.bump`). Every cell
of E a robot comes to know counts towards its coverage and gets its first-known time. With a
merger that adds evidence (``own_evidence``) the scans and contacts also go into the robot's
map of its own evidence (:attr:`FleetState.own_maps`), which is what it sends.
"""

from __future__ import annotations

import math

import numpy as np

from mrscore.sim.mapping import L_CLAMP, L_FREE_MAX, L_OCC_MIN, map_scans, note_change
from mrscore.sim.stages.sensing import ScanConstants, Scans
from mrscore.sim.stages.state import FleetState


class MappingStage:
    """Integrates scans into the robots' maps."""

    def __init__(self, fleet: FleetState, consts: ScanConstants) -> None:
        self.fleet = fleet
        self.consts = consts
        # Scan stamps shared by all robots: scan ids are unique across the fleet.
        self.stamp = np.zeros(fleet.shape, dtype=np.int32)
        self.scan_id = 0

    def integrate(self, scans: Scans) -> None:
        """Map ``scans`` at the scanning robots' estimated poses and note the processed scan
        (pose and time) on each robot."""
        fleet = self.fleet
        robots = fleet.robots
        sc = self.consts
        due = scans.due
        d = scans.index
        counts = scans.counts
        # Mapping uses the robot's own pose estimate: drift shows in the map.
        est = np.asarray([(robots[i].ex, robots[i].ey, robots[i].eyaw) for i in due])
        ea = np.repeat(est[:, 2], counts) + scans.angles
        ox, oy = fleet.origin[0], fleet.origin[1]
        fp_r, fp_c, fp_start = sc.footprints(due)
        gained = map_scans(
            fleet.maps,
            fleet.first_known,
            fleet.explorable,
            self.stamp,
            self.scan_id,
            d,
            scans.beam_start,
            (est[:, 0] - ox) / fleet.res,
            (est[:, 1] - oy) / fleet.res,
            np.cos(ea),
            np.sin(ea),
            scans.fractions,
            scans.noise,
            scans.teammate,
            sc.start_m[d],
            sc.min_m[d],
            sc.max_m[d],
            fleet.res,
            fp_r,
            fp_c,
            fp_start,
            fleet.t,
            fleet.change_log,
            fleet.change_count,
            # A merger that is sent own evidence: the scans go to the own-evidence maps too.
            fleet.maps if fleet.own_maps is None else fleet.own_maps,
            fleet.own_maps is not None,
        )
        self.scan_id += len(due)
        for q, i in enumerate(due):
            r = robots[i]
            r.known_e += int(gained[q])
            r.map_changed = True
            r.force_scan = False
            here = (r.x, r.y, r.yaw)
            r.same_pose_scans = r.same_pose_scans + 1 if here == r.scan_pose else 1
            r.scan_pose = here
            r.scan_t = fleet.t

    def bump(self, i: int, rel_dir_rad: float) -> None:
        """A wall contact marks the cells in front of the bumper OCCUPIED in the robot's map
        (at its estimated pose): a map that shows a way through a wall it has only seen at a
        grazing angle is corrected where the robot actually touched it."""
        fleet = self.fleet
        r = fleet.robots[i]
        reach = r.locomotion.footprint_radius_m + 0.5 * fleet.res
        for da in (-0.5, 0.0, 0.5):
            a = r.eyaw + rel_dir_rad + da
            row, col = fleet.cell(r.ex + reach * math.cos(a), r.ey + reach * math.sin(a))
            if 0 <= row < fleet.shape[0] and 0 <= col < fleet.shape[1]:
                old = r.logodds[row, col]
                if old < L_OCC_MIN:
                    if old > L_FREE_MAX:
                        r.known_e += int(fleet.explorable[row, col])
                    if math.isnan(r.first_known[row, col]):
                        r.first_known[row, col] = fleet.t
                r.logodds[row, col] = L_CLAMP
                if fleet.own_maps is not None:
                    fleet.own_maps[i, row, col] = L_CLAMP
                if old != L_CLAMP:  # logged for the group exchange (see clear_disc)
                    cell = row * fleet.shape[1] + col
                    note_change(fleet.change_log, fleet.change_count, i, cell)
        r.map_changed = True


__all__ = ["MappingStage"]
