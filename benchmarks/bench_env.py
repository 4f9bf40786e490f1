"""Environment throughput: steps per second of :mod:`mrscore.env` on one core.

For N = 1, 4 and 16 robots on ``paper2015/maze-n{N}-v1``, runs whole episodes (to the target
coverage or the timeout; ``--sim-s`` caps them) driven by the nearest-frontier rule over the
observations (``mrscore.env.greedy_frontier``), after one warm-up episode, and prints:

- steps per second (one step = 0.1 s simulated for the whole fleet), and robot-seconds per
  second (steps x N x 0.1), the median over the episodes; seconds are the process's CPU
  time, so that other processes on a shared machine weigh less on the figures;
- the same simulation without the environment (``mrscore.sim.simulate`` with
  ``nearest_frontier``, the same seed: the same run), so the environment's own cost shows;
- the time of a reset (the world is kept; a new fleet at t = 0 and its first scans);
- with ``--profile``, the top functions of one episode (cProfile).

Usage: ``python benchmarks/bench_env.py [--sizes 1,4,16] [--sim-s S] [--episodes 2]
[--crop 64] [--profile]``. Pin it to one core: ``taskset -c 1 python benchmarks/bench_env.py``.
"""

from __future__ import annotations

import argparse
import cProfile
import io
import pstats
import statistics
import time

from mrscore.env import greedy_frontier, make_env
from mrscore.setups.registry import load_setup
from mrscore.sim import simulate
from mrscore.spec.setup import Setup


def capped(setup_id: str, sim_s: float | None) -> Setup:
    setup = load_setup(setup_id)
    if sim_s is None or sim_s >= setup.protocol.timeout_s:
        return setup
    proto = setup.protocol.model_copy(update={"timeout_s": sim_s})
    return setup.model_copy(update={"protocol": proto})


def episode(env, seed: int) -> tuple[int, float, float]:  # type: ignore[no-untyped-def]
    """Steps, CPU seconds of the steps (policy included), CPU seconds of the reset."""
    t0 = time.process_time()
    obs, _ = env.reset(seed=seed, options={"run_index": 0})
    reset_s = time.process_time() - t0
    steps = 0
    t0 = time.process_time()
    while env.agents:
        obs, *_ = env.step({a: greedy_frontier(obs[a]) for a in env.agents})
        steps += 1
    return steps, time.process_time() - t0, reset_s


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", default="1,4,16")
    ap.add_argument("--sim-s", type=float, default=None, help="cap on simulated seconds")
    ap.add_argument("--episodes", type=int, default=2)
    ap.add_argument("--crop", type=int, default=64, help="crop_cells of the observations")
    ap.add_argument("--profile", action="store_true")
    args = ap.parse_args()
    seed = 2015
    print(f"{'robots':>6} {'steps':>6} {'steps/s':>8} {'robot-s/s':>9} {'sim only':>9} "
          f"{'env cost':>9} {'reset ms':>8}")  # fmt: skip
    for n in (int(s) for s in args.sizes.split(",")):
        setup = capped(f"paper2015/maze-n{n}-v1", args.sim_s)
        env = make_env(setup, seed=seed, crop_cells=args.crop, explorer_name="nearest_frontier")
        episode(env, seed)  # warm-up: the world, the compiled kernels
        rates, resets, steps = [], [], 0
        for _ in range(args.episodes):
            steps, wall, reset_s = episode(env, seed)
            rates.append(steps / wall)
            resets.append(reset_s)
        sim_rates = []
        for _ in range(args.episodes):
            t0 = time.process_time()
            log = simulate(setup, explorer="nearest_frontier", seed=seed)
            sim_rates.append(round(log.meta.sim_time_s / 0.1) / (time.process_time() - t0))
        sim_rate = statistics.median(sim_rates)
        rate = statistics.median(rates)
        env_cost_us = 1e6 * (1.0 / rate - 1.0 / sim_rate)
        print(
            f"{n:>6} {steps:>6} {rate:>8.0f} {rate * n * 0.1:>9.0f} {sim_rate:>9.0f} "
            f"{env_cost_us:>7.0f}us {1e3 * statistics.median(resets):>8.1f}"
        )
        if args.profile:
            prof = cProfile.Profile()
            prof.enable()
            episode(env, seed)
            prof.disable()
            out = io.StringIO()
            pstats.Stats(prof, stream=out).sort_stats("tottime").print_stats(12)
            print(out.getvalue())
        env.close()
    print("seconds of CPU time; steps/s: median of the episodes;")
    print("sim only: the same runs with mrscore.sim.simulate (includes building the world);")
    print("env cost: the environment's time per step beyond the simulator's (observations,")
    print("candidates, actions, rewards, the policy).")


if __name__ == "__main__":
    main()
