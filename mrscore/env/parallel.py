"""The PettingZoo environment over the reference simulator: :class:`MrscoreParallelEnv`.

One agent per robot, on the simulator of ``mrscore run``: same world, sensors, communication
model, map merging and stop rule. One :meth:`~MrscoreParallelEnv.step` is one simulator step
of :data:`~mrscore.sim.DT_S` = 0.1 s for the whole fleet.

**Where a step is cut.** A simulator step runs world, sensing, mapping, exchange, the stop
rule and recording, then planning, then motion (:meth:`mrscore.sim.FleetSimulation.step`).
The environment cuts it before planning: :meth:`reset` and every :meth:`step` end after
recording and after the planning stage's replanning rules, so an observation is what an
explorer would see at that instant and ``needs_goal`` says which robots the planner would ask
for a goal now. The next :meth:`step` gives those robots the goals of the actions (the
simulator's planner finds and follows the paths), then moves the fleet and runs the first
part of the following step. A robot that does not need a goal keeps its goal and path; its
action is checked and otherwise ignored. With the nearest candidate as action, every robot
gets the goal ``nearest_frontier`` would give it at the same instant, and the episode's RunLog
is that of ``mrscore run`` with ``nearest_frontier`` and the same seed, bit for bit.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, Literal

import numpy as np
import numpy.typing as npt
from pettingzoo import ParallelEnv

from mrscore.env.observe import (
    Candidates,
    EnvError,
    ObservationOptions,
    Observer,
    candidates,
    check_goal,
    check_vector,
    choose,
    snap_goal,
)
from mrscore.env.spaces import goal_space, observation_space, velocity_space
from mrscore.env.velocity import CommandedMotion
from mrscore.errors import problem
from mrscore.maps.ground_truth import GroundTruth
from mrscore.runlog.model import RunLog
from mrscore.sim.explorers.view import FrontierView
from mrscore.sim.fleet import FleetSimulation
from mrscore.sim.mergers import create_merger
from mrscore.sim.options import SimOptions
from mrscore.sim.stages.recording import RunEnd
from mrscore.sim.stages.world import WorldStage
from mrscore.spec.runlog import RunStatus
from mrscore.spec.scorecard import ScoreCard
from mrscore.spec.setup import Setup

ActionKind = Literal["goal", "velocity"]
RewardScope = Literal["own", "fleet"]


@dataclass(frozen=True)
class EnvOptions:
    """How the environment runs.

    Attributes:
        action: ``"goal"`` (a point of the map; the simulator plans to the goal candidate
            nearest to it and follows the path) or ``"velocity"`` (velocity commands).
        observation: what a robot observes (crop size and resolution, frontier rows).
        merger: the map merger of the exchanges (a registered name).
        explorer_name: the explorer name recorded in every episode's RunLog.
        reward_scope: ``"own"``: newly explored area of the robot's own map (m², cells of the
            explorable region, maps received by exchange included); ``"fleet"``: the increase
            of the fleet's coverage as the scorer counts it (the best robot's map), the same
            for every agent.
        cost_weight: reward minus ``cost_weight`` times the metres the robot drove in the step.
        collision_penalty: reward minus this for every new contact of the robot.
        terminate_on_collision: end the episode (status ``failed``) at the first contact.
        timeout_s: the episode's timeout; None: the setup's ``protocol.timeout_s``. Another
            value makes a variant of the setup (its own hash), which scores the episodes.
        runlog_dir: when set, every finished episode's RunLog is written to
            ``runlog_dir/episode-NNNN`` in the RunLog folder format.
    """

    action: ActionKind = "goal"
    observation: ObservationOptions = field(default_factory=ObservationOptions)
    merger: str = "greedy"
    explorer_name: str = "policy"
    reward_scope: RewardScope = "own"
    cost_weight: float = 0.0
    collision_penalty: float = 0.0
    terminate_on_collision: bool = False
    timeout_s: float | None = None
    runlog_dir: Path | None = None


class _NoExplorer:
    """The explorer of an environment's simulation: the agents choose the goals."""

    def reset(self, seed: int) -> None:
        pass

    def choose(self, view: FrontierView) -> int | None:
        raise EnvError("the environment's robots take their goals from the agents' actions")


@dataclass
class _Decision:
    robot: int
    view: FrontierView
    cands: Candidates
    mark: int


_TERRAINS: dict[str, tuple[GroundTruth, npt.NDArray[np.bool_]]] = {}


def _terrain(setup: Setup, key: str) -> tuple[GroundTruth, npt.NDArray[np.bool_]]:
    """The ground truth and the scorer's explorable region E, as ``simulate_options`` builds
    them; kept per setup hash for the process."""
    if key in _TERRAINS:
        return _TERRAINS[key]
    from mrscore.adapters.ground_truth import load_ground_truth
    from mrscore.maps.ground_truth import scoring_doors, start_cells
    from mrscore.maps.regions import explorable_region

    gt = load_ground_truth(setup)
    grid = gt.grid(setup.protocol.scoring_resolution_m, scoring_doors(setup, gt))
    region = explorable_region(
        grid.trinary(), start_cells(setup, grid), basis=setup.protocol.area_basis
    )
    _TERRAINS[key] = (gt, np.asarray(region, dtype=bool))
    return _TERRAINS[key]


class MrscoreParallelEnv(ParallelEnv):  # type: ignore[misc]
    """A PettingZoo ``ParallelEnv`` over one setup; see the module docstring and
    ``docs/env.md``. Build it with :func:`mrscore.env.make_env`.

    Args:
        setup: the setup.
        seed: the seed of the first episode; an episode reset without a seed takes the
            previous episode's seed plus one.
        options: how the environment runs.

    Raises:
        EnvError: an option that does not fit the setup.
    """

    metadata: dict[str, Any] = {"name": "mrscore_v0", "render_modes": []}  # noqa: RUF012

    def __init__(self, setup: Setup, *, seed: int = 0, options: EnvOptions | None = None) -> None:
        from mrscore.spec.hashing import setup_hash

        self.options = options if options is not None else EnvOptions()
        opts = self.options
        if opts.action not in ("goal", "velocity"):
            raise EnvError(
                problem(
                    setup.id,
                    "action",
                    opts.action,
                    "is not an action kind",
                    "use 'goal' or 'velocity'",
                )
            )
        if opts.reward_scope not in ("own", "fleet"):
            raise EnvError(
                problem(
                    setup.id,
                    "reward_scope",
                    opts.reward_scope,
                    "is not a reward scope",
                    "use 'own' or 'fleet'",
                )
            )
        if opts.timeout_s is not None and opts.timeout_s != setup.protocol.timeout_s:
            if not (math.isfinite(opts.timeout_s) and opts.timeout_s > 0):
                raise EnvError(
                    problem(setup.id, "timeout_s", opts.timeout_s, "is not a positive time", "")
                )
            proto = setup.protocol.model_copy(update={"timeout_s": float(opts.timeout_s)})
            setup = setup.model_copy(update={"protocol": proto})
        self.setup = setup
        self._hash = setup_hash(setup)
        self._merger_name = opts.merger
        create_merger(opts.merger)  # an unknown merger fails now
        self._gt, self._region = _terrain(setup, self._hash)
        robots = setup.robots()
        self.possible_agents: list[str] = [rid for rid, _ in robots]
        self.agents: list[str] = []
        self._index = {a: i for i, a in enumerate(self.possible_agents)}
        self._goals = opts.action == "goal"
        opts.observation.factor(setup.protocol.scoring_resolution_m, setup.id)
        self._obs_spaces = {
            a: observation_space(len(robots), opts.observation, goals=self._goals)
            for a in self.possible_agents
        }
        self._world: WorldStage | None = None
        self._sim: FleetSimulation | None = None
        grid = self._gt.grid(setup.protocol.scoring_resolution_m)
        ox, oy = float(grid.origin[0]), float(grid.origin[1])
        res = setup.protocol.scoring_resolution_m
        h, w = grid.data.shape
        self._bounds = (ox, oy, ox + w * res, oy + h * res)
        self._act_spaces = {
            rid: goal_space(self._bounds) if self._goals else velocity_space(rtype.locomotion)
            for rid, rtype in robots
        }
        self._holonomic = [rtype.locomotion.model == "holonomic" for _, rtype in robots]
        self._next_seed = int(seed)
        self._episode = -1
        self._decisions: list[_Decision] = []
        self._needs = np.zeros(len(robots), dtype=bool)
        self._runlog: RunLog | None = None
        self._card: ScoreCard | None = None
        self._wall0 = 0.0

    # ------------------------------------------------------------------ spaces

    def observation_space(self, agent: str) -> Any:
        """The observation space of ``agent`` (a Gymnasium ``Dict``)."""
        return self._obs_spaces[agent]

    def action_space(self, agent: str) -> Any:
        """The action space of ``agent`` (a Gymnasium ``Box``)."""
        return self._act_spaces[agent]

    # ------------------------------------------------------------------ episodes

    def reset(
        self, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[dict[str, Any], dict[str, dict[str, Any]]]:
        """Start an episode: the robots at their start poses, t = 0, the world kept.

        ``options`` may hold ``run_index`` (recorded in the RunLog; default the episode's
        number from 0)."""
        if seed is not None:
            self._next_seed = int(seed)
        run_seed = self._next_seed
        self._next_seed += 1
        self._episode += 1
        run_index = int((options or {}).get("run_index", self._episode))
        sim_options = SimOptions(
            explorer=self.options.explorer_name,
            merger=self._merger_name,
            seed=run_seed,
            run_index=run_index,
        )
        self._sim = FleetSimulation(
            self.setup,
            self._gt,
            self._region,
            _NoExplorer(),
            create_merger(self._merger_name),
            sim_options,
            setup_hash=self._hash,
            world=self._world,
        )
        self._world = self._sim.world
        if not self._goals:
            self._sim.motion = CommandedMotion(self._sim.fleet, self._sim.world, self._sim.mapping)
        self._observer = Observer(self._sim.fleet, self.options.observation, goals=self._goals)
        self._runlog = None
        self._card = None
        self.agents = list(self.possible_agents)
        self._wall0 = time.perf_counter()
        if self._sim.observe():
            obs = self._observations()
            self._finish(self._sim.status or "failed", None)
            return obs, {a: self._info(a, 0) for a in self.possible_agents}
        self._decide()
        return self._observations(), {a: self._info(a, 0) for a in self.agents}

    def step(
        self, actions: dict[str, Any]
    ) -> tuple[
        dict[str, Any],
        dict[str, float],
        dict[str, bool],
        dict[str, bool],
        dict[str, dict[str, Any]],
    ]:
        """Apply the agents' actions and advance 0.1 s.

        Raises:
            EnvError: the episode is over (call :meth:`reset`), an agent is missing or
                unknown, or an action is malformed (the message names the agent). A failure
                inside the simulator ends the episode (status ``failed``) and is raised.
        """
        sim = self._sim
        if sim is None or not self.agents:
            raise EnvError("the episode is over (or was never started); call reset() first")
        parsed = self._parse(actions)
        fleet = sim.fleet
        robots = fleet.robots
        known0 = [r.known_e for r in robots]
        best0 = max(known0)
        xy0 = [(r.x, r.y) for r in robots]
        try:
            if self._goals:
                self._give_goals(parsed)
            else:
                assert isinstance(sim.motion, CommandedMotion)
                sim.motion.command = np.asarray(parsed, dtype=np.float64)
            first_new = len(fleet.events)
            sim.act()
            for r in robots:
                if not (math.isfinite(r.x) and math.isfinite(r.y) and math.isfinite(r.yaw)):
                    raise EnvError(
                        problem(f"agent {r.rid}", "pose", (r.x, r.y, r.yaw), "is not finite")
                    )
            ended = sim.observe()
        except Exception as exc:
            message = str(exc) or type(exc).__name__
            self._finish("failed", message)
            raise EnvError(
                f"{self.setup.id}: the episode failed at t = {fleet.t:.1f} s: {message}"
            ) from exc
        agents = self.possible_agents
        collisions = dict.fromkeys(agents, 0)
        for e in fleet.events[first_new:]:
            if e.kind == "collision" and e.robot is not None:
                collisions[e.robot] += 1
        error: str | None = None
        if not ended and self.options.terminate_on_collision:
            hit = [a for a in agents if collisions[a]]
            if hit:
                error = f"{hit[0]} collided at t = {fleet.t:.1f} s (terminate_on_collision)"
        opts = self.options
        res2 = fleet.res * fleet.res
        fleet_gain = (max(r.known_e for r in robots) - best0) * res2
        cost_w, hit_w = opts.cost_weight, opts.collision_penalty
        own = opts.reward_scope == "own"
        rewards: dict[str, float] = {}
        for i, a in enumerate(agents):
            r = robots[i]
            gain = (r.known_e - known0[i]) * res2 if own else fleet_gain
            if cost_w:
                gain -= cost_w * math.hypot(r.x - xy0[i][0], r.y - xy0[i][1])
            if hit_w:
                gain -= hit_w * collisions[a]
            rewards[a] = float(gain)
        if not ended and error is None:
            self._decide()
        obs = self._observations()
        status: RunStatus | None = "failed" if error is not None else sim.status
        done = status is not None
        terminated = dict.fromkeys(agents, done and status != "timeout")
        truncated = dict.fromkeys(agents, status == "timeout")
        coverage = fleet.coverage()
        t = fleet.t
        infos = {
            a: {
                "t_s": t,
                "goal": robots[i].goal_xy,
                "collisions": collisions[a],
                "coverage": coverage,
                "status": status,
            }
            for i, a in enumerate(agents)
        }
        if done:
            assert status is not None
            self._finish(status, error)
        return obs, rewards, terminated, truncated, infos

    def _parse(self, actions: dict[str, Any]) -> list[npt.NDArray[np.float64]]:
        missing = [a for a in self.agents if a not in actions]
        if missing:
            raise EnvError(
                problem(
                    self.setup.id,
                    "actions",
                    None,
                    f"no action for agent {missing[0]}",
                    "give one action per agent",
                )
            )
        unknown = [a for a in actions if a not in self._index]
        if unknown:
            raise EnvError(
                problem(
                    self.setup.id,
                    "actions",
                    None,
                    f"{unknown[0]!r} is not an agent",
                    f"use {self.possible_agents}",
                )
            )
        out: list[npt.NDArray[np.float64]] = []
        for i, a in enumerate(self.possible_agents):
            if self._goals:
                out.append(check_goal(a, actions[a], self._bounds))
            else:
                out.append(self._check_velocity(i, a, actions[a]))
        return out

    def _check_velocity(self, i: int, agent: str, action: object) -> npt.NDArray[np.float64]:
        space = self._act_spaces[agent]
        n = int(space.shape[0])
        v = check_vector(agent, action, n, "velocity command")
        low, high = space.low.astype(np.float64), space.high.astype(np.float64)
        tol = 1e-6 * np.maximum(1.0, np.abs(high))
        if ((v < low - tol) | (v > high + tol)).any():
            raise EnvError(
                problem(
                    f"agent {agent}",
                    "action",
                    v.tolist(),
                    f"exceeds the robot's limits {high.tolist()}",
                    "keep every component within ± the limit",
                )
            )
        v = np.clip(v, low, high)
        return v if n == 3 else np.asarray([v[0], 0.0, v[1]])

    def _decide(self) -> None:
        """The replanning rules of the planning stage for every robot, and the goal
        candidates of the robots that need a goal (their views built as the planner does)."""
        sim = self._sim
        assert sim is not None
        fleet = sim.fleet
        k = self.options.observation.max_frontiers
        self._decisions = []
        self._needs[:] = False
        for i, r in enumerate(fleet.robots):
            if not sim.planning.check(r):
                continue
            mark = len(fleet.events)
            view = sim.planning.view(i, r)
            cands = candidates(view, k)
            self._observer.rows[i] = cands.rows
            self._decisions.append(_Decision(i, view, cands, mark))
            self._needs[i] = cands.count > 0

    def _give_goals(self, goals: list[npt.NDArray[np.float64]]) -> None:
        """The decided robots get their goals, in fleet order; their goal events go where the
        planning stage would have recorded them (right after that robot's own checks)."""
        sim = self._sim
        assert sim is not None
        events = sim.fleet.events
        inserted: list[tuple[int, list[Any]]] = []
        for d in self._decisions:
            r = sim.fleet.robots[d.robot]
            choice: int | None = None
            if d.cands.count:
                choice = choose(d.view, d.cands, snap_goal(r.rid, goals[d.robot], d.cands))
            before = len(events)
            sim.planning.apply(r, d.view, choice)
            inserted.append((d.mark, events[before:]))
            del events[before:]
        if any(new for _, new in inserted):
            out: list[Any] = []
            prev = 0
            for mark, new in inserted:
                out.extend(events[prev:mark])
                out.extend(new)
                prev = mark
            out.extend(events[prev:])
            events[:] = out
        self._decisions = []

    def _observations(self) -> dict[str, Any]:
        return dict(zip(self.possible_agents, self._observer.observe_all(self._needs), strict=True))

    def _info(self, i: int | str, collisions: int) -> dict[str, Any]:
        sim = self._sim
        assert sim is not None
        idx = self._index[i] if isinstance(i, str) else i
        r = sim.fleet.robots[idx]
        return {
            "t_s": sim.fleet.t,
            "goal": r.goal_xy,
            "collisions": collisions,
            "coverage": sim.fleet.coverage(),
            "status": None,
        }

    def _finish(self, status: RunStatus, error: str | None) -> None:
        """End the episode: its RunLog (written when ``runlog_dir`` is set)."""
        sim = self._sim
        assert sim is not None
        sim.status = status
        if status == "failed":
            sim.recording.sample()
        end = RunEnd(status, error, time.perf_counter() - self._wall0)
        self._runlog = sim.recording.runlog(sim.options, sim.merger, sim.setup_hash, end)
        self.agents = []
        if self.options.runlog_dir is not None:
            from mrscore.runlog.io import write_runlog

            write_runlog(
                self._runlog,
                Path(self.options.runlog_dir) / f"episode-{self._episode:04d}",
                overwrite=True,
            )

    # ------------------------------------------------------------------ results

    def runlog(self) -> RunLog:
        """The RunLog of the last finished episode.

        Raises:
            EnvError: no episode has finished yet.
        """
        if self._runlog is None:
            raise EnvError(
                problem(
                    self.setup.id,
                    "runlog",
                    None,
                    "no episode has finished yet",
                    "step until the agents are done",
                )
            )
        return self._runlog

    def scorecard(self) -> ScoreCard:
        """The ScoreCard of the last finished episode: what ``mrscore score`` gives for its
        RunLog and this environment's setup (:attr:`setup`)."""
        if self._card is None:
            from mrscore.scoring.score import score_run

            self._card = score_run(self.runlog(), self.setup, ground_truth=self._gt)
        return self._card

    @property
    def simulation(self) -> FleetSimulation:
        """The running simulation (its fleet state, stages and world)."""
        if self._sim is None:
            raise EnvError("call reset() first")
        return self._sim

    def render(self) -> None:
        """No rendering: the RunLog and ``mrscore report`` show an episode."""
        return None

    def close(self) -> None:
        """Disconnect the physics client."""
        if self._world is not None:
            self._world.close()
            self._world = None
        self._sim = None
        self.agents = []


def with_options(base: EnvOptions, **changes: Any) -> EnvOptions:
    """``base`` with some fields changed, observation fields (``crop_cells``,
    ``crop_resolution_m``, ``max_frontiers``) included.

    Raises:
        EnvError: an unknown option.
    """
    obs_fields = {"crop_cells", "crop_resolution_m", "max_frontiers"}
    env_fields = set(EnvOptions.__dataclass_fields__)
    obs_changes = {k: v for k, v in changes.items() if k in obs_fields}
    env_changes = {k: v for k, v in changes.items() if k in env_fields}
    unknown = sorted(set(changes) - obs_fields - env_fields)
    if unknown:
        raise EnvError(
            problem(
                None,
                "option",
                unknown[0],
                "is not an environment option",
                f"use one of {sorted(obs_fields | env_fields)}",
            )
        )
    if obs_changes:
        env_changes["observation"] = replace(
            env_changes.get("observation", base.observation), **obs_changes
        )
    if "runlog_dir" in env_changes and env_changes["runlog_dir"] is not None:
        env_changes["runlog_dir"] = Path(env_changes["runlog_dir"])
    return replace(base, **env_changes)


__all__ = ["ActionKind", "EnvOptions", "MrscoreParallelEnv", "RewardScope", "with_options"]
