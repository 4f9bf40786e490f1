"""Bad actions get one clear error naming the agent, and an episode never goes on after a
robot crashed: it ends (status ``failed`` in its RunLog) and further steps are refused."""

from __future__ import annotations

import math

import numpy as np
import pytest
from env_helpers import capped

from mrscore.env import EnvError, make_env


@pytest.fixture(scope="module")
def env():  # type: ignore[no-untyped-def]
    e = make_env(capped("paper2015/maze-n4-v1", 5.0), seed=1, crop_cells=16)
    yield e
    e.close()


def good(env) -> dict[str, object]:  # type: ignore[no-untyped-def]
    return {a: env.simulation.robots[i].goal_xy or (1.0, 1.0) for i, a in enumerate(env.agents)}


@pytest.mark.parametrize(
    ("action", "message"),
    [
        (np.array([np.nan, 3.0]), "agent robot_2: action = .*is not a finite goal"),
        (np.array([1.0, 2.0, 3.0]), r"agent robot_2: action = .*has shape \(3,\)"),
        ("north", "agent robot_2: action = 'north': is not a goal of 2 numbers"),
        (np.array([500.0, 3.0]), r"agent robot_2: action = \[500.0, 3.0\]: is outside the map"),
    ],
)
def test_a_bad_goal_names_the_agent_and_changes_nothing(env, action, message) -> None:  # type: ignore[no-untyped-def]
    env.reset(seed=1)
    acts = good(env)
    acts["robot_2"] = action
    t = env.simulation.t
    with pytest.raises(EnvError, match=message):
        env.step(acts)
    assert env.simulation.t == t  # refused before anything moved
    env.step(good(env))  # the episode goes on with good actions
    assert env.simulation.t > t


def test_missing_and_unknown_agents_are_named(env) -> None:  # type: ignore[no-untyped-def]
    env.reset(seed=1)
    acts = good(env)
    del acts["robot_1"]
    with pytest.raises(EnvError, match="no action for agent robot_1"):
        env.step(acts)
    acts = {**good(env), "robot_9": (1.0, 1.0)}
    with pytest.raises(EnvError, match="'robot_9' is not an agent"):
        env.step(acts)


def test_velocity_beyond_the_limits_is_refused() -> None:
    env = make_env(capped("paper2015/maze-n4-v1", 5.0), seed=1, action="velocity")
    env.reset()
    acts = {a: np.zeros(2, dtype=np.float32) for a in env.agents}
    acts["robot_3"] = np.array([5.0, 0.0])
    with pytest.raises(EnvError, match=r"agent robot_3: .*exceeds the robot's limits"):
        env.step(acts)
    env.close()


def test_after_the_end_steps_are_refused(env) -> None:  # type: ignore[no-untyped-def]
    env.reset(seed=1)
    while env.agents:
        _, _, term, trunc, infos = env.step(good(env))
    assert all(trunc.values()) and not any(term.values())
    assert infos["robot_0"]["status"] == "timeout"
    with pytest.raises(EnvError, match="call reset"):
        env.step(good(env))


def test_a_robot_driven_into_a_wall_ends_the_episode_when_asked() -> None:
    env = make_env(
        capped("paper2015/maze-n1-v1", 60.0), seed=1, action="velocity",
        terminate_on_collision=True, collision_penalty=10.0,
    )  # fmt: skip
    env.reset()
    v = float(env.action_space("robot_0").high[0])
    steps = 0
    while env.agents:
        _, rew, term, _, infos = env.step({"robot_0": np.array([v, 0.0], dtype=np.float32)})
        steps += 1
    # Straight ahead at full speed until the first contact with a wall.
    assert term["robot_0"] and infos["robot_0"]["status"] == "failed"
    assert infos["robot_0"]["collisions"] == 1 and rew["robot_0"] < 0
    log = env.runlog()
    assert log.meta.status == "failed"
    assert "robot_0 collided" in (log.meta.error or "")
    assert [e.data for e in log.events if e.kind == "collision"] == [{"with": "wall"}]
    assert math.isclose(log.meta.sim_time_s, steps * 0.1, abs_tol=1e-9)
    with pytest.raises(EnvError, match="call reset"):
        env.step({"robot_0": np.zeros(2, dtype=np.float32)})
    env.close()
