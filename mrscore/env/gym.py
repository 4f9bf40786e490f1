"""A Gymnasium single-agent environment for one-robot setups: :class:`SingleRobotEnv`."""

from __future__ import annotations

from typing import Any

import gymnasium

from mrscore.env.observe import EnvError
from mrscore.env.parallel import MrscoreParallelEnv
from mrscore.errors import problem
from mrscore.spec.scorecard import ScoreCard


class SingleRobotEnv(gymnasium.Env):
    """The environment of a one-robot setup as a ``gymnasium.Env``: the same observation,
    action, reward and episodes as the one agent of :class:`MrscoreParallelEnv`; ``terminated``
    when the target coverage is reached, ``truncated`` at the timeout.

    Raises:
        EnvError: the setup has more than one robot.
    """

    metadata: dict[str, Any] = {"render_modes": []}  # noqa: RUF012

    def __init__(self, env: MrscoreParallelEnv) -> None:
        if len(env.possible_agents) != 1:
            raise EnvError(
                problem(
                    env.setup.id,
                    "fleet",
                    len(env.possible_agents),
                    "robots: the single-agent environment needs a one-robot setup",
                    "use make_env for a fleet",
                )
            )
        self.env = env
        self.agent = env.possible_agents[0]
        self.observation_space = env.observation_space(self.agent)
        self.action_space = env.action_space(self.agent)

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[dict[str, Any], dict[str, Any]]:
        super().reset(seed=seed)
        obs, infos = self.env.reset(seed=seed, options=options)
        return obs[self.agent], infos[self.agent]

    def step(self, action: Any) -> tuple[dict[str, Any], float, bool, bool, dict[str, Any]]:
        obs, rew, term, trunc, infos = self.env.step({self.agent: action})
        a = self.agent
        return obs[a], rew[a], term[a], trunc[a], infos[a]

    def scorecard(self) -> ScoreCard:
        """The ScoreCard of the last finished episode."""
        return self.env.scorecard()

    def close(self) -> None:
        self.env.close()


__all__ = ["SingleRobotEnv"]
