"""The pybullet world, the laser and the motion model."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pybullet
import pytest
from shapely.geometry import box
from sim_setups import build_setup

from mrscore.sim import simulate
from mrscore.sim.lidar import LaserModel, beam_angles
from mrscore.sim.odometry import compose, noisy_increment, robot_frame_increment
from mrscore.sim.world import World
from mrscore.spec.setup import Laser


def test_laser_sees_a_wall_at_the_right_distance() -> None:
    # Wall face at x = 9.0; robot at (5, 5) heading +x: the straight-ahead beam reads 4 m.
    world = World([box(9.0, 0.0, 9.5, 10.0)], {}, 2.0, [0.25], [0.6])
    try:
        world.place(world.robot_bodies, np.array([[5.0, 5.0]]))
        laser = LaserModel.from_spec(
            Laser(beams=181, field_of_view_deg=180, max_range_m=30.0, rate_hz=10), 0.25
        )
        start, end = laser.rays(5.0, 5.0, 0.0)
        frac, body = world.cast(start, end)
        ranges, hit = laser.ranges(frac, np.random.default_rng(0))
        ahead = int(np.argmin(np.abs(laser.angles_rad)))
        assert hit[ahead] and ranges[ahead] == pytest.approx(4.0, abs=1e-4)
        # A beam at 40 degrees meets the face at 4 / cos(40°) m.
        k = int(np.argmin(np.abs(laser.angles_rad - math.radians(40))))
        assert ranges[k] == pytest.approx(4.0 / math.cos(laser.angles_rad[k]), abs=1e-4)
        # Beams pointing away (+-90°) see nothing within range and report max range.
        assert not hit[0] and ranges[0] == 30.0
        # Rays start outside the robot's own body, so it never sees itself.
        assert world.robot_bodies[0] not in set(body.tolist())
    finally:
        world.close()


def test_other_robots_are_seen_and_doors_come_and_go() -> None:
    door = box(7.0, 4.0, 7.2, 6.0)
    world = World([], {"d1": door}, 2.0, [0.25, 0.25], [0.6, 0.6])
    try:
        world.place(world.robot_bodies, np.array([[1.0, 5.0], [3.0, 5.0]]))
        ray = np.array([[1.3, 5.0, 0.3]]), np.array([[21.0, 5.0, 0.3]])
        frac, body = world.cast(*ray)
        assert body[0] == world.robot_bodies[1]
        assert 1.3 + frac[0] * 19.7 == pytest.approx(2.75, abs=0.01)
        world.place(world.robot_bodies, np.array([[1.0, 5.0], [3.0, 1.0]]))
        frac, body = world.cast(*ray)
        assert 1.3 + frac[0] * 19.7 == pytest.approx(7.0, abs=1e-4)
        world.set_door("d1", is_open=True)
        frac, _ = world.cast(*ray)
        assert frac[0] == 1.0
        world.set_door("d1", is_open=False)
        frac, _ = world.cast(*ray)
        assert frac[0] < 1.0
    finally:
        world.close()


def test_world_disconnects_its_client() -> None:
    world = World([box(1, 1, 2, 2)], {}, 2.0, [], [])
    client = world.client
    world.close()
    world.close()
    assert not pybullet.isConnected(physicsClientId=client)


def test_beam_angles_spread_over_the_field_of_view() -> None:
    half = beam_angles(180, 180)
    assert half[0] == pytest.approx(-math.pi / 2) and half[-1] == pytest.approx(math.pi / 2)
    full = beam_angles(4, 360)
    assert np.allclose(np.diff(full), math.pi / 2) and full.max() < math.pi


def test_odometry_noise_variance_grows_with_distance_not_steps() -> None:
    rng = np.random.default_rng(0)
    n = 20000
    one = np.ones(n)
    # 1 m straight in 10 steps of 0.1 m versus in one step: same position spread.
    x = np.zeros(n)
    y = np.zeros(n)
    yaw = np.zeros(n)
    for _ in range(10):
        f, lat, dy = noisy_increment(0.1 * one, 0 * one, 0 * one, 0.022 * one, 0 * one, rng)
        x, y, yaw = compose(x, y, yaw, f, lat, dy)
    f, lat, _ = noisy_increment(one, 0 * one, 0 * one, 0.022 * one, 0 * one, rng)
    assert np.std(y) == pytest.approx(np.std(lat), rel=0.05)
    assert np.std(lat) == pytest.approx(0.022, rel=0.05)
    # Standing still gives no error at all.
    f, lat, dy = noisy_increment(0 * one, 0 * one, 0 * one, 0.022 * one, 0.02 * one, rng)
    assert not f.any() and not lat.any() and not dy.any()


def test_robot_frame_increment_inverts_compose() -> None:
    x, y, yaw = np.array([1.0]), np.array([2.0]), np.array([0.7])
    f, lat, dy = np.array([0.3]), np.array([-0.1]), np.array([0.2])
    x1, y1, yaw1 = compose(x, y, yaw, f, lat, dy)
    back = robot_frame_increment(x, y, yaw, x1, y1, yaw1)
    assert np.allclose(np.concatenate(back), [0.3, -0.1, 0.2])


@pytest.mark.parametrize("holonomic", [False, True])
def test_motion_respects_the_speed_limits(tmp_path: Path, holonomic: bool) -> None:
    setup = build_setup(
        tmp_path, walls=((5.0, 0.0, 5.2, 7.5),), holonomic=holonomic, timeout_s=30.0, target=0.999
    )
    log = simulate(setup, seed=2)
    traj = log.trajectories["robot_0"]["ground_truth"]
    dt = np.diff(traj.t_s)
    speed = np.hypot(*np.diff(traj.xy_m, axis=0).T) / dt
    turn = np.abs(np.angle(np.exp(1j * np.diff(traj.yaw_rad)))) / dt
    loco = setup.robot_types[0].locomotion
    assert speed.max() > 0.5 * loco.max_linear_speed_m_s  # it did drive
    assert speed.max() <= loco.max_linear_speed_m_s + 1e-9
    assert turn.max() <= loco.max_angular_speed_rad_s + 1e-9
