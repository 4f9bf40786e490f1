"""The navigation factors of a robot type (docs/simulator.md, "Navigation factors"): each one
changes what it names when set, and nothing when left out."""

from __future__ import annotations

import itertools
import math
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt
import pytest
from sim_setups import build_setup

from mrscore.adapters.ground_truth import load_ground_truth
from mrscore.maps.grid import FREE, OCCUPIED
from mrscore.maps.ground_truth import start_cells
from mrscore.maps.regions import explorable_region
from mrscore.sim import FleetSimulation
from mrscore.sim.explorers import NearestFrontierExplorer
from mrscore.sim.mergers import GreedyMerger
from mrscore.sim.planning import CLEARANCE_M, OPEN, inflation_offsets, planning_grid
from mrscore.sim.stages.state import BLACKLIST_S, PROGRESS_TIMEOUT_S
from mrscore.spec.setup import Setup

RADIUS_M = 0.25  # the footprint of the robots of sim_setups


def _dir(path: Path) -> Path:
    path.mkdir(parents=True, exist_ok=True)
    return path


def _simulation(setup: Setup) -> FleetSimulation:
    gt = load_ground_truth(setup)
    grid = gt.grid(setup.protocol.scoring_resolution_m, gt.initially_open)
    region = explorable_region(grid.trinary(), start_cells(setup, grid))
    return FleetSimulation(
        setup, gt, np.asarray(region, dtype=bool), NearestFrontierExplorer(), GreedyMerger()
    )


# --------------------------------------------------------------------------- give-up rule


def _first_abandon(tmp_path: Path, navigation: dict[str, Any] | None) -> tuple[float, Any]:
    # A robot crawling at 1 cm/s never makes the 0.5 m of progress the rule asks for.
    setup = build_setup(_dir(tmp_path), max_linear_speed_m_s=0.01, navigation=navigation)
    sim = _simulation(setup)
    try:
        while sim.t < 15.0 and not sim.step():
            abandoned = [e for e in sim.fleet.events if e.kind == "goal_abandoned"]
            if abandoned:
                return abandoned[0].t_s, sim.robots[0]
    finally:
        sim.world.close()
    raise AssertionError("no goal was abandoned in 15 s")


def test_progress_timeout_gives_a_stuck_goal_up_after_its_time(tmp_path: Path) -> None:
    nav = {"progress_timeout_s": 3.0, "blacklist_s": 5.0, "blacklist_radius_m": 2.0}
    t_s, r = _first_abandon(tmp_path / "testbed", nav)
    assert 3.0 < t_s <= 3.0 + 0.2  # the first goal was taken at t = 0
    assert (r.progress_timeout_s, r.blacklist_s, r.blacklist_radius_m) == (3.0, 5.0, 2.0)
    # The given-up goal is avoided for blacklist_s.
    assert r.blacklist[-1][2] == pytest.approx(t_s + 5.0)
    # The simulator's own rule: 10 s, avoided for 30 s.
    t_default, r_default = _first_abandon(tmp_path / "default", None)
    assert PROGRESS_TIMEOUT_S < t_default <= PROGRESS_TIMEOUT_S + 0.2
    assert r_default.blacklist[-1][2] == pytest.approx(t_default + BLACKLIST_S)


def test_blacklist_radius_keeps_targets_near_a_given_up_goal_out_of_the_view(
    tmp_path: Path,
) -> None:
    def view_targets(radius_m: float | None, folder: Path) -> npt.NDArray[np.float64]:
        nav = None if radius_m is None else {"blacklist_radius_m": radius_m}
        sim = _simulation(build_setup(_dir(folder), navigation=nav))
        try:
            sim.observe()
            r = sim.robots[0]
            r.blacklist = [(5.0, 5.0, 100.0)]
            return sim.planning.view(0, r).frontier_xy_m
        finally:
            sim.world.close()

    def near(xy: npt.NDArray[np.float64], d: float) -> int:
        return int((np.hypot(xy[:, 0] - 5.0, xy[:, 1] - 5.0) < d).sum())

    default = view_targets(None, tmp_path / "a")
    wide = view_targets(3.0, tmp_path / "b")
    assert near(default, 1.0 - 0.3) == 0  # the simulator's own 1 m around the goal
    assert near(default, 2.5) > 0
    assert near(wide, 3.0 - 0.3) == 0


# --------------------------------------------------------------------------- acceleration


def _drive(
    tmp_path: Path, navigation: dict[str, Any] | None, target: tuple[float, float], steps: int
) -> list[tuple[float, float, float]]:
    """Poses of a robot starting still at (3, 2) facing +x, on a straight path to ``target``."""
    setup = build_setup(
        _dir(tmp_path), width_m=10.0, height_m=4.0, starts=((3.0, 2.0),), navigation=navigation
    )
    sim = _simulation(setup)
    r = sim.robots[0]
    r.path = np.asarray([[3.0, 2.0], target])
    r.goal_xy = target
    out = []
    try:
        for _ in range(steps):
            sim.motion.move()
            sim.fleet.t += 0.1
            out.append((r.x, r.y, r.yaw))
    finally:
        sim.world.close()
    return out


def test_linear_acceleration_ramps_the_speed_up_from_standstill(tmp_path: Path) -> None:
    poses = _drive(tmp_path / "a", {"max_linear_accel_m_s2": 2.5}, (8.0, 2.0), 6)
    # 0.25 m/s more every 0.1 s step up to the 1.2 m/s top speed.
    speeds = [0.25, 0.5, 0.75, 1.0, 1.2, 1.2]
    expected = 3.0 + np.cumsum(np.asarray(speeds) * 0.1)
    assert [p[0] for p in poses] == pytest.approx(expected.tolist(), abs=1e-12)
    assert all(p[2] == 0.0 for p in poses)
    # Without the limit it starts at top speed.
    instant = _drive(tmp_path / "b", None, (8.0, 2.0), 2)
    assert [p[0] for p in instant] == pytest.approx([3.12, 3.24], abs=1e-12)


def test_angular_acceleration_ramps_a_turn_in_place(tmp_path: Path) -> None:
    # The path goes straight up: the robot turns in place (heading error 90 degrees).
    poses = _drive(tmp_path / "a", {"max_angular_accel_rad_s2": 3.2}, (3.0, 3.8), 3)
    # 0.32 rad/s more every step, below the heading controller's 2.5 * error.
    assert [p[2] for p in poses] == pytest.approx([0.032, 0.096, 0.192], abs=1e-9)
    assert all(p[:2] == (3.0, 2.0) for p in poses)
    instant = _drive(tmp_path / "b", None, (3.0, 3.8), 1)
    assert instant[0][2] == pytest.approx(0.1 * 2.5 * math.pi / 2)


def test_a_stopped_robot_starts_again_from_standstill(tmp_path: Path) -> None:
    setup = build_setup(
        tmp_path,
        width_m=10.0,
        height_m=4.0,
        starts=((3.0, 2.0),),
        navigation={"max_linear_accel_m_s2": 2.5},
    )
    sim = _simulation(setup)
    r = sim.robots[0]
    try:
        r.path = np.asarray([[3.0, 2.0], [8.0, 2.0]])
        for _ in range(3):
            sim.motion.move()
        m = sim.motion._arrays
        assert m is not None and m.vel[0, 0] == pytest.approx(0.75)
        # No path: it stands still, and its speed is gone.
        r.path = np.zeros((0, 2))
        sim.fleet.paths_changed = True
        sim.motion.move()
        assert m.vel[0].tolist() == [0.0, 0.0, 0.0]
        x = r.x
        r.path = np.asarray([[x, 2.0], [8.0, 2.0]])
        r.path_index = 0
        sim.fleet.paths_changed = True
        sim.motion.move()
        assert r.x - x == pytest.approx(0.025)
    finally:
        sim.world.close()


# --------------------------------------------------------------------------- peers as obstacles


def _known_room(sim: FleetSimulation, unknown_from_x_m: float) -> None:
    """Robot 0's map is the ground truth, except unknown from ``unknown_from_x_m`` on (its
    only frontier)."""
    classes = sim.world.grid.trinary()
    lo = np.where(classes == OCCUPIED, 6.0, np.where(classes == FREE, -6.0, 0.0))
    lo[:, math.floor(unknown_from_x_m / sim.fleet.res) :] = 0.0
    sim.robots[0].logodds[:] = lo.astype(np.float32)


def _gap_to_path(path: npt.NDArray[np.float64], x: float, y: float) -> float:
    """Least distance from (x, y) to the polyline ``path``."""
    best = math.inf
    for (x0, y0), (x1, y1) in itertools.pairwise(path.tolist()):
        dx, dy = x1 - x0, y1 - y0
        f = 0.0 if dx == dy == 0 else ((x - x0) * dx + (y - y0) * dy) / (dx * dx + dy * dy)
        f = min(1.0, max(0.0, f))
        best = min(best, math.hypot(x0 + f * dx - x, y0 + f * dy - y))
    return best


def _planned_path(
    folder: Path, navigation: dict[str, Any] | None, walls: tuple[Any, ...] = ()
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """Robot 0 at (1.5, 5) plans to its only frontier (x > 8.6) with a teammate standing at
    (5, 5) on the straight line; they cannot communicate. Returns its path and the teammates
    it sees."""
    setup = build_setup(
        _dir(folder),
        starts=((1.5, 5.0), (5.0, 5.0)),
        walls=walls,
        communication={"model": "disc", "range_m": 1.0},
        navigation=navigation,
    )
    sim = _simulation(setup)
    try:
        _known_room(sim, 8.6)
        r = sim.robots[0]
        assert not sim.fleet.links.any()
        seen = sim.planning.seen_peers(0, r)
        view = sim.planning.view(0, r)
        choice = view.nearest()
        assert choice is not None
        return view.path_to(choice), seen
    finally:
        sim.world.close()


def test_a_robot_plans_around_a_teammate_its_laser_sees(tmp_path: Path) -> None:
    path, seen = _planned_path(tmp_path / "a", {"peers_as_obstacles": True})
    assert seen.tolist() == [[5.0, 5.0, RADIUS_M + RADIUS_M + CLEARANCE_M]]
    assert _gap_to_path(path, 5.0, 5.0) > 2 * RADIUS_M  # the bodies do not meet
    # Without the factor (and no link to it) the path runs straight through the teammate.
    plain, _ = _planned_path(tmp_path / "b", None)
    assert _gap_to_path(plain, 5.0, 5.0) < 0.2


def test_teammates_out_of_range_or_sight_are_not_obstacles(tmp_path: Path) -> None:
    # 3.5 m away: beyond an obstacle range of 2.5 m.
    path, seen = _planned_path(
        tmp_path / "a", {"peers_as_obstacles": True, "obstacle_range_m": 2.5}
    )
    assert seen.shape == (0, 3)
    assert _gap_to_path(path, 5.0, 5.0) < 0.2
    # Behind a wall (x = 3 .. 3.2, y 4 .. 6, short enough to plan around): not seen.
    _, hidden = _planned_path(
        tmp_path / "b", {"peers_as_obstacles": True}, walls=((3.0, 4.0, 3.2, 6.0),)
    )
    assert hidden.shape == (0, 3)


def test_the_inflation_radius_sets_the_margin_around_a_seen_teammate(tmp_path: Path) -> None:
    path, seen = _planned_path(
        tmp_path / "a", {"peers_as_obstacles": True, "inflation_radius_m": 0.55}
    )
    assert seen.tolist() == [[5.0, 5.0, RADIUS_M + 0.55]]
    assert _gap_to_path(path, 5.0, 5.0) > RADIUS_M + 0.55 - 0.1


def test_a_teammate_in_the_only_door_leaves_the_robot_planning_without_it(
    tmp_path: Path,
) -> None:
    # A wall at x = 5 with a 1 m door at y 4.5 .. 5.5, the teammate standing in it.
    walls = ((5.0, 0.0, 5.2, 4.5), (5.0, 5.5, 5.2, 10.0))
    path, seen = _planned_path(tmp_path, {"peers_as_obstacles": True}, walls=walls)
    assert seen.shape == (1, 3)
    # It still plans to the frontier beyond the door, through the teammate's disc.
    assert path[-1, 0] > 8.0
    assert _gap_to_path(path, 5.0, 5.0) < 0.3


# --------------------------------------------------------------------------- wall inflation


def test_the_inflation_radius_replaces_the_wall_inflation(tmp_path: Path) -> None:
    sim = _simulation(build_setup(tmp_path, navigation={"inflation_radius_m": 0.55}))
    sim.world.close()
    r = sim.robots[0]
    assert r.inflation_key == (0.55, 0.0)
    wide = sim.fleet.inflation[(0.55, 0.0)]
    expected = inflation_offsets(0.55, 0.2, 0.0)
    assert all(np.array_equal(a, b) for a, b in zip(wide, expected, strict=True))
    # The simulator's own inflation keeps a 1 m door open; 0.55 m closes it (a costmap
    # inflation radius taken as a hard limit: docs/simulator.md).
    own = inflation_offsets(RADIUS_M, 0.2)
    lo = np.full((12, 12), -5.0)
    lo[6, :] = 5.0
    lo[6, 3:8] = -5.0
    codes_own, _, _ = planning_grid(lo, 2, *own)
    codes_wide, _, _ = planning_grid(lo, 2, *wide)
    assert (codes_own[3] == OPEN).any()
    assert not (codes_wide[3] == OPEN).any()
