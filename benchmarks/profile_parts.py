"""Where a robot-second goes: one run under cProfile, its time split into the simulator's parts.

``python benchmarks/profile_parts.py [--setup paper2015/zigzag-n30-v1] [--merger greedy]
[--sim-s 300]`` simulates the setup's first seed (the protocol's first, to ``--sim-s``
simulated seconds or the end of the run), once without the profiler for its CPU time and
robot-seconds per second, once under cProfile, and prints per part the time spent in its
functions (their own time, callees not included) and its share. The parts:

- ray casting: the compiled caster and the Python that builds the rays and reads the hits;
- scan integration: the compiled mapping of the step's scans and the Python around it;
- map exchange: links, group passes, adoptions;
- planning: the planning grid's updates, Dijkstra, the frontier views, the replanning checks;
- motion: the compiled fleet step and its packing;
- the rest: the step loop, recording, events.

The time of numpy's Python, the standard library and built-ins goes to the part that called
them.

cProfile adds a cost per Python call, so the Python parts weigh more here than in a run
without it (the script prints the run's CPU time without the profiler too).
"""

from __future__ import annotations

import argparse
import cProfile
import pstats
import time

from mrscore.setups.registry import load_setup
from mrscore.sim import FleetSimulation, SimOptions, build_simulation

#: (part, substrings of "file:function" that belong to it), first match wins.
PARTS: tuple[tuple[str, tuple[str, ...]], ...] = (
    ("ray casting", ("trirays.py", "lidar.py", "sensing.py", "world.py")),
    ("scan integration", ("sim/mapping.py:map_scans", "stages/mapping.py")),
    ("map exchange", ("exchange.py", "comms.py", "mapping.py:merge_group", "mapping.py:adopt")),
    ("planning", ("planning.py", "paths.py", "explorers", "frontiers.py")),
    ("motion", ("motion.py", "following.py", "odometry.py")),
)


def _simulation(ref: str, merger: str) -> FleetSimulation:
    setup = load_setup(ref)
    return build_simulation(setup, SimOptions(merger=merger, seed=setup.protocol.seeds[0]))


def _run(sim: FleetSimulation, sim_s: float) -> float:
    """Step to ``sim_s`` (after ten warm-up steps, which load the compiled kernels); returns
    the CPU seconds of the steps."""
    for _ in range(10):
        sim.step()
    t0 = time.process_time()
    try:
        while sim.t < sim_s and not sim.step():
            pass
    finally:
        sim.world.close()
    return time.process_time() - t0


def _part(key: str) -> str:
    for part, needles in PARTS:
        if any(n in key for n in needles):
            return part
    return "the rest"


def _attributed(  # type: ignore[no-untyped-def]
    key, tottime: float, callers, stats, depth: int
) -> list[tuple[str, float]]:
    """The parts ``tottime`` of function ``key`` belongs to: its own part for mrscore's
    functions; for numpy's, the standard library's and built-ins, the parts of its callers
    (up to three calls up), in proportion to the time spent in each call."""
    file, _, func = key
    if "mrscore" in file or depth == 3 or not callers:
        return [(_part(f"{file}:{func}"), tottime)]
    weights = {caller: edge[2] for caller, edge in callers.items()}
    total = sum(weights.values())
    if total <= 0.0:
        return [(_part(f"{file}:{func}"), tottime)]
    out: list[tuple[str, float]] = []
    for caller, weight in weights.items():
        upper = stats.get(caller)
        up_callers = upper[4] if upper is not None else {}
        out += _attributed(caller, tottime * weight / total, up_callers, stats, depth + 1)
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--setup", default="paper2015/zigzag-n30-v1")
    parser.add_argument("--merger", default="probabilistic")
    parser.add_argument("--sim-s", type=float, default=300.0)
    args = parser.parse_args()
    plain = _simulation(args.setup, args.merger)
    cpu = _run(plain, args.sim_s)
    robot_s = len(plain.robots) * (plain.t - 1.0)
    sim = _simulation(args.setup, args.merger)
    profiler = cProfile.Profile(time.process_time)
    profiler.enable()
    profiled = _run(sim, args.sim_s)
    profiler.disable()
    stats = pstats.Stats(profiler).stats  # type: ignore[attr-defined]
    totals: dict[str, float] = {}
    for key, (_, _, tottime, _, callers) in stats.items():
        for part, seconds in _attributed(key, tottime, callers, stats, 0):
            totals[part] = totals.get(part, 0.0) + seconds
    whole = sum(totals.values())
    print(
        f"{args.setup}, {args.merger} merger, {plain.t:.0f} s simulated, {robot_s:.0f} "
        f"robot-seconds: {cpu:.2f} s of CPU without the profiler "
        f"({robot_s / cpu:.0f} robot-s/s), {profiled:.2f} s with it"
    )
    print(f"{'part':<18} {'s (profiled)':>12} {'share':>7}")
    for part in [p for p, _ in PARTS] + ["the rest"]:
        s = totals.get(part, 0.0)
        print(f"{part:<18} {s:>12.2f} {s / whole:>7.1%}")


if __name__ == "__main__":
    main()
