"""The environment is the simulator of ``mrscore run``: the nearest-frontier rule written in
Python over the environment's observations gives the RunLog of the ``nearest_frontier``
explorer for the same seed, bit for bit; so does that rule registered as an explorer; and an
episode's RunLog scores from disk as ``env.scorecard()``."""

from __future__ import annotations

from pathlib import Path

import pytest
from env_helpers import capped, differences

from mrscore.env import greedy_frontier, make_env, register_policy
from mrscore.runlog.io import read_runlog
from mrscore.scoring.score import score_run
from mrscore.sim import simulate, unregister_explorer


def run_env(setup_id: str, timeout_s: float, seed: int, **options: object):  # type: ignore[no-untyped-def]
    env = make_env(
        capped(setup_id, timeout_s), seed=seed, explorer_name="nearest_frontier", **options
    )
    obs, _ = env.reset(seed=seed, options={"run_index": 0})
    decisions = 0
    while env.agents:
        decisions += sum(int(o["needs_goal"]) for o in obs.values())
        obs, *_ = env.step({a: greedy_frontier(obs[a]) for a in env.agents})
    return env, decisions


@pytest.mark.parametrize(
    ("setup_id", "timeout_s", "seed"),
    [("paper2015/maze-n4-v1", 40.0, 2015), ("comms/maze-line-of-sight-n6-v1", 25.0, 101)],
)
def test_nearest_frontier_through_the_env_is_mrscore_run(
    setup_id: str, timeout_s: float, seed: int
) -> None:
    env, decisions = run_env(setup_id, timeout_s, seed)
    log = env.runlog()
    ref = simulate(capped(setup_id, timeout_s), explorer="nearest_frontier", seed=seed)
    assert decisions > 10  # the policy chose goals, many times
    assert len([e for e in ref.events if e.kind == "goal"]) > 10
    assert differences(log, ref) == []
    env.close()


def test_a_second_episode_on_the_same_world_is_the_same_run() -> None:
    setup_id, seed = "paper2015/loop-n4-v1", 3
    env = make_env(capped(setup_id, 20.0), seed=seed, explorer_name="nearest_frontier")
    logs = []
    for _ in range(2):
        obs, _ = env.reset(seed=seed, options={"run_index": 0})
        while env.agents:
            obs, *_ = env.step({a: greedy_frontier(obs[a]) for a in env.agents})
        logs.append(env.runlog())
    ref = simulate(capped(setup_id, 20.0), explorer="nearest_frontier", seed=seed)
    assert differences(logs[0], ref) == []
    assert differences(logs[1], ref) == []
    env.close()


def test_the_policy_registered_as_an_explorer_runs_as_in_the_env() -> None:
    setup = capped("paper2015/maze-n4-v1", 40.0)
    register_policy("test_env/greedy_policy", greedy_frontier)
    try:
        log = simulate(setup, explorer="test_env/greedy_policy", seed=2015)
    finally:
        unregister_explorer("test_env/greedy_policy")
    ref = simulate(setup, explorer="nearest_frontier", seed=2015)
    assert log.meta.algorithm.explorer == "test_env/greedy_policy"
    assert differences(log, ref, ignore_meta=frozenset({"algorithm", "run_id"})) == []


def test_an_episode_scores_from_disk_as_the_env_scores_it(tmp_path: Path) -> None:
    env = make_env(capped("paper2015/maze-n4-v1", 30.0), seed=5, runlog_dir=tmp_path / "episodes")
    obs, _ = env.reset()
    while env.agents:
        obs, *_ = env.step({a: greedy_frontier(obs[a]) for a in env.agents})
    card = env.scorecard()
    on_disk = read_runlog(tmp_path / "episodes" / "episode-0000")
    again = score_run(on_disk, env.setup)
    assert card.model_dump(exclude={"software"}) == again.model_dump(exclude={"software"})
    assert card.metrics["exploration_cost"].value > 0
    assert card.metrics["map_completeness"].value > 0
    env.close()
