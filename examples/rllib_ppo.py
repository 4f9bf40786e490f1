"""One shared PPO policy over every robot of a setup, with RLlib.

The environment is a PettingZoo ``ParallelEnv`` (``mrscore.env.make_env``); RLlib takes it
through its PettingZoo wrapper, and every agent maps to one shared policy (the robots of a
reference fleet are alike). The observation is a ``Dict`` (the map crop as an image, the pose,
the others' poses, the goal candidates); the action a goal point, snapped by the simulator to
the nearest goal candidate. After training, the policy is registered as an explorer and run
like a baseline (``docs/env.md``).

    pip install "ray[rllib]" torch
    python examples/rllib_ppo.py --iterations 5

``python examples/rllib_ppo.py --check`` needs neither RLlib nor torch: it prints the spaces
and runs the environment the way a multi-agent rollout worker does (reset, one action per
live agent from its action space, step until every agent is done) and scores the episode.
"""

from __future__ import annotations

import argparse
from typing import Any

from mrscore.env import make_env

SETUP = "paper2015/maze-n4-v1"
ENV_OPTIONS: dict[str, Any] = {
    "crop_cells": 32,
    "crop_resolution_m": 0.4,
    "timeout_s": 300.0,
    "cost_weight": 0.1,
    "collision_penalty": 1.0,
}


def check(steps: int = 200) -> None:
    """The spaces, and a rollout as a multi-agent sampler makes one (random actions)."""
    env = make_env(SETUP, seed=0, **{**ENV_OPTIONS, "timeout_s": steps * 0.1})
    agent = env.possible_agents[0]
    print("agents:", env.possible_agents)
    print("observation space:", env.observation_space(agent))
    print("action space:", env.action_space(agent))
    obs, _ = env.reset(seed=0)
    for a in env.agents:
        assert env.observation_space(a).contains(obs[a])
    returns = dict.fromkeys(env.possible_agents, 0.0)
    while env.agents:
        actions = {a: env.action_space(a).sample() for a in env.agents}
        obs, rewards, _, _, _ = env.step(actions)
        for a, r in rewards.items():
            returns[a] += r
    card = env.scorecard()
    print("returns:", {a: round(r, 1) for a, r in returns.items()})
    print("map quality:", card.metrics["map_quality"].value)
    env.close()


def train(iterations: int) -> None:
    """PPO with one policy shared by every robot."""
    from ray.rllib.algorithms.ppo import PPOConfig
    from ray.rllib.env.wrappers.pettingzoo_env import ParallelPettingZooEnv
    from ray.tune.registry import register_env

    register_env("mrscore_maze", lambda cfg: ParallelPettingZooEnv(make_env(SETUP, **cfg)))
    config = (
        PPOConfig()
        .environment("mrscore_maze", env_config=ENV_OPTIONS)
        .multi_agent(policies={"robot"}, policy_mapping_fn=lambda agent_id, *a, **k: "robot")
        .env_runners(num_env_runners=1)
    )
    algo = config.build()
    for i in range(iterations):
        result = algo.train()
        print(i, result.get("env_runners", {}).get("episode_return_mean"))
    algo.save("mrscore_ppo_checkpoint")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--check", action="store_true", help="spaces and a rollout, no RLlib")
    ap.add_argument("--iterations", type=int, default=5)
    args = ap.parse_args()
    if args.check:
        check()
    else:
        train(args.iterations)


if __name__ == "__main__":
    main()
