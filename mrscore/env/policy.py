"""Policies: callables from one robot's observation to its action, and policies as explorers.

A policy registered as an explorer (:func:`register_policy`, or an entry point in the group
``mrscore.explorers`` naming a :func:`policy_explorer` factory) is asked for a goal exactly when
the simulator asks an explorer, with the observation the environment would give the robot at
that instant (:mod:`mrscore.env.observe`); its goal is snapped to the nearest goal candidate as
in the environment. ``mrscore run --explorer NAME`` then sweeps it like any baseline.

This module needs numpy only: a sweep's workers run registered policies without PettingZoo or
Gymnasium installed.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any

import numpy as np
import numpy.typing as npt

from mrscore.env.observe import (
    EnvError,
    ObservationOptions,
    Observer,
    candidates,
    check_goal,
    choose,
    snap_goal,
)
from mrscore.errors import problem
from mrscore.sim.explorers import Explorer, register_explorer
from mrscore.sim.explorers.view import FrontierView

#: A policy: one robot's observation to its action.
Policy = Callable[[Mapping[str, Any]], Any]


def greedy_frontier(obs: Mapping[str, Any]) -> npt.NDArray[np.float32]:
    """The nearest-frontier rule on an observation: the first goal candidate (the nearest by
    path); when the robot does not ask for a goal, its own position (ignored)."""
    rows = np.asarray(obs["frontiers"])
    if int(obs["needs_goal"]) and rows[0, 0] > 0:
        return rows[0, 1:3].copy()
    return np.asarray(obs["pose"][:2], dtype=np.float32)


class RandomFrontier:
    """A random goal candidate at every decision (seeded by :meth:`reset`)."""

    def __init__(self, seed: int = 0) -> None:
        self.rng = np.random.default_rng(seed)

    def reset(self, seed: int) -> None:
        self.rng = np.random.default_rng(seed)

    def __call__(self, obs: Mapping[str, Any]) -> npt.NDArray[np.float32]:
        rows = np.asarray(obs["frontiers"])
        valid = np.flatnonzero(rows[:, 0] > 0)
        if not int(obs["needs_goal"]) or valid.size == 0:
            return np.asarray(obs["pose"][:2], dtype=np.float32)
        return rows[int(self.rng.choice(valid)), 1:3].copy()


class PolicyExplorer:
    """An :class:`~mrscore.sim.Explorer` that asks a policy.

    Args:
        policy: the policy; when it has a ``reset(seed)`` method it is called before each run.
        observation: what the robot observes (as in the environment the policy was made for).
    """

    def __init__(self, policy: Policy, observation: ObservationOptions | None = None) -> None:
        self.policy = policy
        self.observation = observation if observation is not None else ObservationOptions()
        self._observer: Observer | None = None

    def reset(self, seed: int) -> None:
        self._observer = None
        reset = getattr(self.policy, "reset", None)
        if callable(reset):
            reset(seed)

    def choose(self, view: FrontierView) -> int | None:
        fleet, i = view.fleet, view.robot_index
        if fleet is None or i is None:
            raise EnvError(
                problem(
                    view.robot, "explorer", None, "a policy explorer needs the simulator's view"
                )
            )
        if self._observer is None or self._observer.fleet is not fleet:
            self._observer = Observer(fleet, self.observation, goals=True)
        cands = candidates(view, self.observation.max_frontiers)
        self._observer.rows[i] = cands.rows
        if cands.count == 0:
            return None
        action = self.policy(self._observer.observe(i, needs_goal=True))
        res = fleet.res
        x0, y0 = float(fleet.origin[0]), float(fleet.origin[1])
        bounds = (x0, y0, x0 + fleet.shape[1] * res, y0 + fleet.shape[0] * res)
        goal = check_goal(view.robot, action, bounds)
        return choose(view, cands, snap_goal(view.robot, goal, cands))


def policy_explorer(
    policy: Policy | Callable[[], Policy],
    *,
    factory: bool = False,
    crop_cells: int = 64,
    crop_resolution_m: float | None = None,
    max_frontiers: int = 16,
) -> Callable[[], Explorer]:
    """A zero-argument explorer factory for ``policy`` (what the explorer registry and an
    entry point in ``mrscore.explorers`` hold). With ``factory=True``, ``policy`` is called
    for a new policy per run (a policy with state); otherwise one policy serves every run.
    The observation options must be those of the environment the policy was made for."""
    observation = ObservationOptions(crop_cells, crop_resolution_m, max_frontiers)
    observation.check_sizes()

    def make() -> Explorer:
        p: Policy = policy() if factory else policy  # type: ignore[assignment,call-arg]
        return PolicyExplorer(p, observation)

    return make


def register_policy(
    name: str,
    policy: Policy | Callable[[], Policy],
    *,
    factory: bool = False,
    crop_cells: int = 64,
    crop_resolution_m: float | None = None,
    max_frontiers: int = 16,
) -> None:
    """Register ``policy`` as explorer ``name`` (see :func:`policy_explorer`), for
    :func:`mrscore.sim.simulate` and in-process sweeps; a sweep on worker processes or the
    command line finds a policy through an entry point (``docs/env.md``).

    Raises:
        SimulationError: an invalid name or one already taken.
    """
    register_explorer(name)(
        policy_explorer(
            policy,
            factory=factory,
            crop_cells=crop_cells,
            crop_resolution_m=crop_resolution_m,
            max_frontiers=max_frontiers,
        )
    )


__all__ = [
    "Policy",
    "PolicyExplorer",
    "RandomFrontier",
    "greedy_frontier",
    "policy_explorer",
    "register_policy",
]
