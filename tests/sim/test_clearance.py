"""Robots keep their body out of walls and pass doors of two footprint radii plus a little."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import shapely
from shapely.geometry import Polygon
from sim_setups import build_setup

from mrscore.adapters.ground_truth import load_ground_truth
from mrscore.maps.ground_truth import start_cells
from mrscore.maps.regions import explorable_region
from mrscore.sim import FleetSimulation, simulate
from mrscore.sim.explorers import NearestFrontierExplorer
from mrscore.sim.mergers import GreedyMerger
from mrscore.sim.planning import OPEN, inflation_offsets, planning_grid
from mrscore.sim.raycast import EdgeIndex, polygon_edges

RADIUS_M = 0.25  # the footprint of the robots of sim_setups


def test_edge_distance_is_exact() -> None:
    square = Polygon([(1.0, 1.0), (1.2, 1.0), (1.2, 1.2), (1.0, 1.2)])
    index = EdgeIndex(polygon_edges([square]), (0.0, 0.0, 10.0, 10.0))
    assert math.isclose(index.distance(1.1, 0.9, 1.0), 0.1)
    assert math.isclose(index.distance(0.7, 0.7, 1.0), math.hypot(0.3, 0.3))
    assert index.distance(0.1, 0.1, 0.5) == 0.5  # nothing within reach
    assert math.isclose(index.distance(5.0, 1.1, 4.0), 3.8)  # across buckets


def test_planning_grid_keeps_a_one_metre_door_open_at_any_alignment() -> None:
    off_r, off_c = inflation_offsets(0.26, 0.2)
    for shift in range(2):
        lo = np.full((12, 12), -5.0)
        lo[6, :] = 5.0  # a wall across the map...
        lo[6, 3 + shift : 8 + shift] = -5.0  # ...with a 5-cell (1 m) door
        codes, anchors, _ = planning_grid(lo, 2, off_r, off_c)
        door_row = 3  # blocks 3 hold the wall's row 6
        open_cols = np.flatnonzero(codes[door_row] == OPEN)
        assert open_cols.size >= 1, shift
        # The anchor of an open door block lies in the door, 0.26 m + clearance from the jambs.
        b = door_row * codes.shape[1] + int(open_cols[0])
        ax = anchors[b, 0]
        assert 3 + shift + 0.26 / 0.2 < ax < 8 + shift - 0.26 / 0.2
        # Elsewhere the wall closes its row.
        assert (codes[door_row, : (3 + shift) // 2] != OPEN).all()
    # A 0.4 m gap is narrower than the robot: closed.
    lo = np.full((12, 12), -5.0)
    lo[6, :] = 5.0
    lo[6, 4:6] = -5.0
    codes, _, _ = planning_grid(lo, 2, off_r, off_c)
    assert (codes[3] != OPEN).all()


def test_robot_passes_a_one_metre_door_between_two_rooms(tmp_path: Path) -> None:
    # Two 5 m x 4 m rooms split by a wall at x = 5 with a 1 m door (y 1.5 .. 2.5).
    walls = ((5.0, 0.0, 5.2, 1.5), (5.0, 2.5, 5.2, 4.0))
    setup = build_setup(
        tmp_path,
        width_m=10.0,
        height_m=4.0,
        walls=walls,
        starts=((1.5, 2.0),),
        target=0.95,
        max_range_m=2.0,
    )
    log = simulate(setup, seed=1)
    assert log.meta.status == "completed"
    xy = log.trajectories["robot_0"]["ground_truth"].xy_m
    assert xy[:, 0].max() > 6.5  # it went through the door into the right room


def test_robot_driving_at_a_wall_never_overlaps_it(tmp_path: Path) -> None:
    setup = build_setup(tmp_path, width_m=6.0, height_m=4.0, starts=((3.0, 2.0),))
    gt = load_ground_truth(setup)
    grid = gt.grid(0.2, gt.initially_open)
    region = explorable_region(grid.trinary(), start_cells(setup, grid))
    sim = FleetSimulation(
        setup, gt, np.asarray(region, dtype=bool), NearestFrontierExplorer(), GreedyMerger()
    )
    walls = shapely.union_all(sim.world.static_polygons)
    least_m = math.inf
    r = sim.robots[0]
    # A straight path through the right wall (x = 5.8 .. 6.0), as a wrong map would give.
    r.path = np.asarray([[3.0, 2.0], [4.0, 2.0], [5.0, 2.0], [7.0, 2.0]])
    r.goal_xy = (7.0, 2.0)
    try:
        for _ in range(80):  # 8 s at 1.2 m/s: far enough to hit the wall many times over
            sim.motion.move()
            sim.fleet.t += 0.1
            least_m = min(least_m, float(walls.distance(shapely.Point(r.x, r.y))))
    finally:
        sim.world.close()
    assert r.x > 5.0  # it did drive up to the wall...
    # ...without its body, or the laser's ray starts just outside it, entering the wall.
    assert least_m >= RADIUS_M
    assert least_m >= r.laser.start_m
    assert "wall" in r.contacts
