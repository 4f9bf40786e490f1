"""The API tests of PettingZoo (``parallel_api_test``) and Gymnasium (``env_checker``) on the
environment, with goal and velocity actions."""

from __future__ import annotations

import math

import numpy as np
import pytest
from env_helpers import capped
from gymnasium.utils.env_checker import check_env
from pettingzoo.test import parallel_api_test

from mrscore.env import EnvError, make_env, make_single_env


@pytest.mark.parametrize("action", ["goal", "velocity"])
def test_parallel_api(action: str) -> None:
    env = make_env("paper2015/maze-n4-v1", seed=1, action=action, crop_cells=32)
    parallel_api_test(env, num_cycles=150)
    env.close()


@pytest.mark.parametrize("action", ["goal", "velocity"])
def test_gymnasium_env_checker_on_a_one_robot_setup(action: str) -> None:
    env = make_single_env("paper2015/maze-n1-v1", seed=1, action=action, crop_cells=32)
    check_env(env, skip_render_check=True)
    env.close()


def test_spaces_hold_what_the_env_gives() -> None:
    env = make_env(
        "paper2015/maze-n4-v1", seed=1, crop_cells=24, crop_resolution_m=0.4, max_frontiers=8
    )
    obs, infos = env.reset()
    space = env.observation_space("robot_0")
    assert set(obs["robot_0"]) == {
        "map", "crop_origin", "pose", "t_s", "peers", "frontiers", "needs_goal",
    }  # fmt: skip
    assert obs["robot_0"]["map"].shape == (24, 24)
    assert obs["robot_0"]["peers"].shape == (3, 5)
    assert obs["robot_0"]["frontiers"].shape == (8, 4)
    for a in env.agents:
        assert space.contains(obs[a])
    # At t = 0 every robot asks for a goal and has candidates, nearest first.
    assert all(int(o["needs_goal"]) == 1 for o in obs.values())
    rows = obs["robot_0"]["frontiers"]
    valid = rows[rows[:, 0] > 0]
    assert len(valid) > 0 and np.all(np.diff(valid[:, 3]) >= 0)
    # The robot stands in known free space (a frontier cell may share its crop cell) and
    # its first scan saw walls; the first exchange (t = 0, 200 m radio range) made every
    # other robot heard.
    m = obs["robot_0"]["map"]
    assert m[12, 12] in (1, 2) and (m == 3).any()
    peers = obs["robot_0"]["peers"]
    assert peers[:, 0].tolist() == [1.0, 1.0, 1.0] and peers[:, 4].tolist() == [0.0] * 3
    assert infos["robot_0"]["t_s"] == 0.0
    env.close()


def test_rewards_count_new_area_and_the_options_subtract_cost() -> None:
    plain = make_env(capped("paper2015/maze-n4-v1", 10.0), seed=1)
    costly = make_env(capped("paper2015/maze-n4-v1", 10.0), seed=1, cost_weight=100.0)
    totals = []
    for env in (plain, costly):
        obs, _ = env.reset()
        total = 0.0
        while env.agents:
            acts = {a: obs[a]["frontiers"][0, 1:3] for a in env.agents}
            obs, rew, *_ = env.step(acts)
            total += sum(rew.values())
        totals.append(total)
        env.close()
    assert totals[0] > 0  # explored area, m²
    assert totals[1] < totals[0]  # the robots drove, and paid for it


def test_unknown_options_are_refused() -> None:
    with pytest.raises(EnvError, match="crop_size"):
        make_env("paper2015/maze-n1-v1", crop_size=3)
    with pytest.raises(EnvError, match="crop_resolution_m"):
        make_env("paper2015/maze-n1-v1", crop_resolution_m=0.3)
    with pytest.raises(EnvError, match="single-agent"):
        make_single_env("paper2015/maze-n4-v1")


def test_the_first_velocity_command_moves_the_robot() -> None:
    env = make_env("paper2015/maze-n1-v1", seed=0, action="velocity")
    env.reset(seed=0)
    agent = env.agents[0]
    x0 = env._sim.fleet.robots[0].x
    env.step({agent: np.array([1.0, 0.0], dtype=np.float32)})
    # 1 m/s forward for one 0.1 s step from the start pose (heading +x, nothing in the way).
    assert env._sim.fleet.robots[0].x - x0 == pytest.approx(0.1)


def test_velocity_commands_move_a_scan_matching_robot_with_its_error() -> None:
    setup = capped("paper2015/maze-n1-v1", 5.0)
    robot = setup.robot_types[0].model_copy(update={"localization": "scan_matching"})
    setup = setup.model_copy(update={"robot_types": (robot,)})
    env = make_env(setup, seed=0, action="velocity")
    obs, _ = env.reset(seed=0)
    agent = env.agents[0]
    for _ in range(20):
        obs, *_ = env.step({agent: np.array([0.5, 0.0], dtype=np.float32)})
    r = env._sim.fleet.robots[0]
    assert env._sim.fleet.match_rng is not None
    dx, dy, dyaw = r.match_error
    # The estimate is the true pose displaced by the error, and the agent is shown it.
    assert 0.0 < math.hypot(dx, dy) < 0.5 and dyaw != 0.0
    assert (r.ex, r.ey) == pytest.approx((r.x + dx, r.y + dy), abs=1e-12)
    assert obs[agent]["pose"][:2] == pytest.approx([r.ex, r.ey], abs=1e-5)
