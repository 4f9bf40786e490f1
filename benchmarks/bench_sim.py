"""Simulator throughput: robot-seconds simulated per wall-clock second on one core.

Runs the reference simulator on ``paper2015/maze-n{N}-v1`` (the paper's robot: 180 beams over
180°, 30 m, 10 Hz; the paper's fleet and protocol) for N = 1, 10 and 30 robots, each run capped
at ``--sim-s`` simulated seconds, and prints robot-seconds per second and where the time went
(cProfile, top functions, from a repeat of each run: the figures come from runs without
the profiler). Then it estimates the wall time of the paper's whole sweep
(4 terrains x 30 fleet sizes x 2 mergers x 5 runs = 1200 runs) on a 2-core machine:

- for each terrain, full runs (to the target or the 2000 s timeout) at a few sample fleet sizes
  give the wall time of a run; the wall time at other fleet sizes is interpolated linearly in
  the fleet size between the samples (flat beyond the ends);
- both mergers are measured; the sweep total is the sum over terrains, mergers and fleet sizes
  of (interpolated wall time x 5 runs), divided by the 2 cores (runs are independent, one per
  process; the 5 runs of a size differ only in their seed, so one is measured).

Both laser backends are measured: ``pybullet`` (batched ray tests, the default of
:func:`mrscore.sim.simulate`) and ``compiled`` (:mod:`mrscore.sim.raycast`).

Usage: ``python benchmarks/bench_sim.py [--sim-s 120] [--sweep-sizes 1,10,30] [--no-sweep]``.
Pin it to one core for clean figures, e.g. ``taskset -c 0 python benchmarks/bench_sim.py``.
"""

from __future__ import annotations

import argparse
import cProfile
import io
import pstats
import time

import numpy as np

from mrscore.setups.registry import default_registry
from mrscore.sim import simulate

TERRAINS = ("loop", "cross", "zigzag", "maze")


def _setup(terrain: str, n: int, sim_s: float | None):  # type: ignore[no-untyped-def]
    setup = default_registry().get(f"paper2015/{terrain}-n{n}-v1")
    if sim_s is not None:
        proto = setup.protocol.model_copy(update={"timeout_s": sim_s})
        setup = setup.model_copy(update={"protocol": proto})
    return setup


def throughput(n: int, sim_s: float, profile: bool, backend: str) -> float:
    """Robot-seconds per wall-clock second on the maze with ``n`` robots.

    The figure comes from a run without the profiler (cProfile slows Python code by a third or
    more); with ``profile`` the same run is repeated under cProfile for the table only.
    """
    setup = _setup("maze", n, sim_s)
    seed = setup.protocol.seed_for(0)
    t0 = time.perf_counter()
    log = simulate(setup, seed=seed, laser_backend=backend)  # type: ignore[arg-type]
    wall = time.perf_counter() - t0
    sim = float(log.meta.sim_time_s or 0.0)
    rate = n * sim / wall
    print(
        f"[{backend:8s}] maze n={n:2d}: {sim:7.1f} s simulated in {wall:6.1f} s wall -> "
        f"{rate:7.1f} robot-s/s ({log.meta.status}, coverage {log.meta.notes['coverage']:.3f})"
    )
    if profile:
        prof = cProfile.Profile()
        prof.enable()
        simulate(setup, seed=seed, laser_backend=backend)  # type: ignore[arg-type]
        prof.disable()
        out = io.StringIO()
        pstats.Stats(prof, stream=out).sort_stats("tottime").print_stats(8)
        lines = [ln for ln in out.getvalue().splitlines() if ln.strip()]
        start = next(i for i, ln in enumerate(lines) if ln.lstrip().startswith("ncalls"))
        print("    (profiled repeat of the same run, cProfile)")
        print("\n".join("    " + ln for ln in lines[start : start + 9]))
    return rate


def sweep_estimate(sizes: list[int], backend: str) -> None:
    """Print the estimated wall time of the paper's whole sweep on 2 cores."""
    total_s = 0.0
    for terrain in TERRAINS:
        terrain_s = 0.0
        for merger in ("greedy", "probabilistic"):
            walls: list[float] = []
            for n in sizes:
                setup = _setup(terrain, n, None)
                t0 = time.perf_counter()
                log = simulate(
                    setup,
                    merger=merger,
                    seed=setup.protocol.seed_for(0),
                    laser_backend=backend,  # type: ignore[arg-type]
                )
                walls.append(time.perf_counter() - t0)
                print(
                    f"{terrain:6s} {merger:13s} n={n:2d}: {log.meta.status:9s} at "
                    f"{log.meta.sim_time_s:7.1f} s simulated, {walls[-1]:6.1f} s wall"
                )
            per_size = np.interp(np.arange(1, 31), sizes, walls)
            terrain_s += float(per_size.sum()) * 5
        total_s += terrain_s
        print(f"{terrain:6s}: 300 runs ~ {terrain_s / 3600:.2f} h on one core")
    print(
        f"paper sweep (1200 runs, {backend} lasers) ~ {total_s / 3600:.2f} h on one core, "
        f"~ {total_s / 2 / 3600:.2f} h on 2 cores"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--sim-s", type=float, default=120.0, help="simulated seconds per throughput run"
    )
    parser.add_argument(
        "--sweep-sizes",
        default="1,10,30",
        help="fleet sizes of the full runs behind the sweep estimate",
    )
    parser.add_argument("--no-sweep", action="store_true", help="skip the sweep estimate")
    parser.add_argument("--no-profile", action="store_true", help="skip the cProfile tables")
    parser.add_argument(
        "--backends",
        default="pybullet,compiled",
        help="laser backends to measure (the sweep uses the last one)",
    )
    args = parser.parse_args()
    backends = args.backends.split(",")
    for backend in backends:
        # Compile (numba caches to disk) outside the measurements.
        simulate(_setup("maze", 1, 1.0), laser_backend=backend)  # type: ignore[arg-type]
        for n in (1, 10, 30):
            throughput(n, args.sim_s, not args.no_profile, backend)
    if not args.no_sweep:
        sweep_estimate([int(x) for x in args.sweep_sizes.split(",")], backends[-1])


if __name__ == "__main__":
    main()
