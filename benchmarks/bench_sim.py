"""Simulator throughput: robot-seconds simulated per wall-clock second on one core.

Runs the reference simulator on ``paper2015/maze-n{N}-v1`` (with ``--family paper2015-testbed``,
``paper2015-testbed/maze-n{N}-v1``: the testbed's navigation factors on; the paper's robot: 180
beams over 180°, 30 m, 10 Hz; the paper's fleet and protocol) for N = 1, 10 and 30 robots, whole
runs (to the target coverage or the timeout; ``--sim-s`` caps them), ``--repeat`` times each,
and prints robot-seconds per second (the median of the repeats, with their range) and where the
time went (cProfile, top functions, from one more run: the figures come from runs without the
profiler). Then it estimates the wall time of the paper's whole sweep (4 terrains x 30 fleet
sizes x 2 mergers x 5 runs = 1200 runs) on this machine:

- for each terrain, full runs (to the target or the 2000 s timeout) at a few sample fleet sizes
  give the wall time of a run; the wall time at other fleet sizes is interpolated linearly in
  the fleet size between the samples (flat beyond the ends);
- both mergers are measured; the sweep total is the sum over terrains, mergers and fleet sizes
  of (interpolated wall time x 5 runs) (the 5 runs of a size differ only in their seed, so one
  is measured), divided by the speed-up measured for running one run per core at once (runs
  are independent, one per process; two cores of a virtual machine may give less than 2x).

Runs cast their lasers with pybullet's batched ray tests, the simulator's one caster (the
compiled caster of :mod:`mrscore.sim.raycast` is a test oracle and casts no run).

Usage: ``python benchmarks/bench_sim.py [--family F] [--sim-s S] [--repeat 3]
[--sweep-sizes 1,10,30] [--no-sweep] [--no-profile] [--backends pybullet]``.
Pin it to one core for clean figures, e.g. ``taskset -c 0 python benchmarks/bench_sim.py``.
"""

from __future__ import annotations

import argparse
import cProfile
import io
import os
import pstats
import shutil
import subprocess
import sys
import time

import numpy as np

from mrscore.setups.registry import default_registry
from mrscore.sim import simulate

TERRAINS = ("loop", "cross", "zigzag", "maze")


#: The family measured (``--family``): ``paper2015`` or ``paper2015-testbed``.
FAMILY = ["paper2015"]


def _setup(terrain: str, n: int, sim_s: float | None):  # type: ignore[no-untyped-def]
    setup = default_registry().get(f"{FAMILY[0]}/{terrain}-n{n}-v1")
    if sim_s is not None:
        proto = setup.protocol.model_copy(update={"timeout_s": sim_s})
        setup = setup.model_copy(update={"protocol": proto})
    return setup


def throughput(n: int, sim_s: float | None, profile: bool, backend: str, repeat: int) -> float:
    """Robot-seconds per wall-clock second on the maze with ``n`` robots: the median of
    ``repeat`` runs of the same seed.

    The figure comes from runs without the profiler (cProfile slows Python code by a third or
    more); with ``profile`` the run is repeated once more under cProfile for the table only.
    """
    setup = _setup("maze", n, sim_s)
    seed = setup.protocol.seed_for(0)
    rates: list[float] = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        log = simulate(setup, seed=seed, laser_backend=backend)  # type: ignore[arg-type]
        wall = time.perf_counter() - t0
        sim = float(log.meta.sim_time_s or 0.0)
        rates.append(n * sim / wall)
    rate = float(np.median(rates))
    print(
        f"[{backend:8s}] maze n={n:2d}: {log.meta.status} at {sim:6.1f} s simulated "
        f"(coverage {log.meta.notes['coverage']:.3f}) in {n * sim / rate:5.1f} s wall -> "
        f"{rate:6.1f} robot-s/s (median of {repeat}; {min(rates):.0f}..{max(rates):.0f})"
    )
    if profile:
        prof = cProfile.Profile()
        prof.enable()
        simulate(setup, seed=seed, laser_backend=backend)  # type: ignore[arg-type]
        prof.disable()
        out = io.StringIO()
        pstats.Stats(prof, stream=out).sort_stats("tottime").print_stats(10)
        lines = [ln for ln in out.getvalue().splitlines() if ln.strip()]
        start = next(i for i, ln in enumerate(lines) if ln.lstrip().startswith("ncalls"))
        print("    (profiled run of the same seed, cProfile)")
        print("\n".join("    " + ln for ln in lines[start : start + 11]))
    return rate


def sweep_estimate(sizes: list[int], backend: str) -> None:
    """Print the estimated wall time of the paper's whole sweep on one core and on this machine."""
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
    speedup = parallel_speedup(backend)
    print(
        f"paper sweep (1200 runs, {backend} lasers) ~ {total_s / 3600:.2f} h on one core, "
        f"~ {total_s / speedup / 3600:.2f} h on this machine's {os.cpu_count()} cores "
        f"(measured speed-up {speedup:.2f})"
    )


_CHILD = """
import sys, time
from mrscore.setups.registry import default_registry
from mrscore.sim import simulate
setup = default_registry().get(sys.argv[1])
t0 = time.perf_counter()
simulate(setup, seed=setup.protocol.seed_for(0), laser_backend=sys.argv[2])
print(time.perf_counter() - t0)
"""


def parallel_speedup(backend: str, setup_id: str = "paper2015/maze-n10-v1") -> float:
    """Throughput of as many concurrent runs as there are cores (one process per core, as the
    sweep runs them) relative to one run alone: cores may share a physical core or memory
    bandwidth, so the sweep estimate uses this measured figure instead of the core count."""
    cores = os.cpu_count() or 1

    def wall_of(procs: list[subprocess.Popen[str]]) -> list[float]:
        return [float(proc.communicate()[0].strip().splitlines()[-1]) for proc in procs]

    def start(core: int) -> subprocess.Popen[str]:
        cmd = [sys.executable, "-c", _CHILD, setup_id, backend]
        if shutil.which("taskset"):
            cmd = ["taskset", "-c", str(core), *cmd]
        return subprocess.Popen(cmd, stdout=subprocess.PIPE, text=True)

    # The faster of two lone runs (a conservative reference), then one run per core at once;
    # a figure above the core count can only be noise and is capped.
    alone = min(wall_of([start(0)])[0] for _ in range(2))
    together = wall_of([start(c) for c in range(cores)])
    speedup = min(float(cores), cores * alone / max(together))
    print(
        f"{setup_id}: one run alone {alone:.1f} s wall; {cores} at once "
        f"{', '.join(f'{w:.1f}' for w in together)} s -> speed-up {speedup:.2f} on {cores} cores"
    )
    return speedup


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--sim-s",
        type=float,
        default=None,
        help="cap on the simulated seconds of a throughput run (default: whole runs)",
    )
    parser.add_argument("--repeat", type=int, default=3, help="runs per throughput figure")
    parser.add_argument(
        "--family",
        default="paper2015",
        choices=("paper2015", "paper2015-testbed"),
        help="the setups measured: the idealised reference or the testbed-faithful family",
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
        default="pybullet",
        help="laser backends to measure (the sweep uses the last one); only pybullet",
    )
    args = parser.parse_args()
    FAMILY[0] = args.family
    backends = args.backends.split(",")
    for backend in backends:
        # Compile (numba caches to disk) outside the measurements.
        simulate(_setup("maze", 1, 1.0), laser_backend=backend)
        for n in (1, 10, 30):
            throughput(n, args.sim_s, not args.no_profile, backend, args.repeat)
    if not args.no_sweep:
        sweep_estimate([int(x) for x in args.sweep_sizes.split(",")], backends[-1])


if __name__ == "__main__":
    main()
