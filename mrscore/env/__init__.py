"""Learned explorers on the reference benchmark: a PettingZoo environment over the simulator.

``make_env("paper2015/maze-n4-v1", seed=0)`` gives a PettingZoo ``ParallelEnv`` with one agent
per robot on the simulator of ``mrscore run``; ``make_single_env`` a Gymnasium ``Env`` for a
one-robot setup. Every episode is a RunLog and ``env.scorecard()`` its ScoreCard. A policy (a
callable from one robot's observation to its action) registers as an explorer with
:func:`register_policy`, so that sweeps, leaderboards and reports take it beside the frontier
baselines. ``docs/env.md`` has the spaces, the semantics and a complete example.

Needs the ``env`` extra (``pip install mrscore[env]``: PettingZoo and Gymnasium) for the
environments; :func:`register_policy`, :func:`policy_explorer` and the policies of
:mod:`mrscore.env.policy` need numpy only.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

from mrscore.env.observe import EnvError, ObservationOptions
from mrscore.env.policy import (
    Policy,
    PolicyExplorer,
    RandomFrontier,
    greedy_frontier,
    policy_explorer,
    register_policy,
)

if TYPE_CHECKING:
    from mrscore.env.gym import SingleRobotEnv
    from mrscore.env.parallel import EnvOptions, MrscoreParallelEnv
    from mrscore.spec.setup import Setup


def make_env(setup: str | Path | Setup, *, seed: int = 0, **options: Any) -> MrscoreParallelEnv:
    """A PettingZoo ``ParallelEnv`` over ``setup`` (a reference id, a setup file or a Setup).

    ``options`` are the fields of :class:`~mrscore.env.parallel.EnvOptions` (``action``,
    ``merger``, ``reward_scope``, ``cost_weight``, ``collision_penalty``,
    ``terminate_on_collision``, ``timeout_s``, ``runlog_dir``, ``explorer_name``) and of
    :class:`~mrscore.env.observe.ObservationOptions` (``crop_cells``, ``crop_resolution_m``,
    ``max_frontiers``).

    Raises:
        EnvError: an unknown or bad option.
        SetupError, RegistryError: the setup cannot be found or loaded.
    """
    from mrscore.env.parallel import EnvOptions, MrscoreParallelEnv, with_options

    if isinstance(setup, str | Path):
        from mrscore.setups.registry import load_setup

        setup = load_setup(setup)
    return MrscoreParallelEnv(setup, seed=seed, options=with_options(EnvOptions(), **options))


def make_single_env(setup: str | Path | Setup, *, seed: int = 0, **options: Any) -> SingleRobotEnv:
    """A Gymnasium ``Env`` over a one-robot setup (options as :func:`make_env`).

    Raises:
        EnvError: the setup has more than one robot, or a bad option.
    """
    from mrscore.env.gym import SingleRobotEnv

    return SingleRobotEnv(make_env(setup, seed=seed, **options))


def __getattr__(name: str) -> Any:
    # The environment classes import PettingZoo and Gymnasium: only when asked for.
    if name in ("EnvOptions", "MrscoreParallelEnv"):
        from mrscore.env import parallel

        return getattr(parallel, name)
    if name == "SingleRobotEnv":
        from mrscore.env import gym

        return gym.SingleRobotEnv
    raise AttributeError(f"module 'mrscore.env' has no attribute {name!r}")


__all__ = [
    "EnvError",
    "EnvOptions",
    "MrscoreParallelEnv",
    "ObservationOptions",
    "Policy",
    "PolicyExplorer",
    "RandomFrontier",
    "SingleRobotEnv",
    "greedy_frontier",
    "make_env",
    "make_single_env",
    "policy_explorer",
    "register_policy",
]
