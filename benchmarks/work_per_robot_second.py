"""The work of a robot-second and what the two compiled hot spots cost per unit of it.

Runs setups of the paper's sweep (the protocol's first seed, whole runs or the first
``--sim-s`` seconds) and counts, per robot-second simulated:

- the laser rays cast (every processed scan's beams) and the CPU time of the caster per ray
  (``World.cast``, the compiled copy of pybullet's ray test);
- the grid cells the scan mapping walks (each beam's Amanatides-Woo walk from the robot to its
  end point: ``|dcol| + |drow| + 1`` cells, the walks behind the hits not counted) and the
  CPU time of the mapping kernel per cell (``map_scans``).

Then, from the paper's sweep as the shipped results table recorded it (exploration time times
fleet size, summed over every run: the sweep's robot-seconds), what casting and mapping alone
cost the sweep at these rates, against the budget of the 30-minute goal on two cores. Prints
figures, asserts nothing::

    taskset -c 1 python benchmarks/work_per_robot_second.py [--setups maze-n10,zigzag-n30]
        [--merger greedy] [--sim-s 2000] [--map-update 1.0,0.5]

``--map-update M,RAD`` is a what-if: the runs process a scan after M metres or RAD radians of
motion instead of the simulator's 0.3 m and 0.3 rad (``mrscore.sim.stages.sensing``), so
they are no longer the runs of the sweep; the exploration time of each run is printed to
show how they differ.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path
from typing import Any

import numpy as np

import mrscore.sim.stages.mapping as mapping_stage
import mrscore.sim.stages.sensing as sensing_stage
from mrscore.setups.registry import load_setup
from mrscore.sim import SimOptions, build_simulation
from mrscore.sim.world import World

BASELINES = Path(__file__).resolve().parents[1] / "reference_setups/paper2015/baselines.parquet"
GOAL_S = 30 * 60
CORES = 2


def sweep_robot_seconds(path: Path) -> tuple[float, int]:
    """Sum of exploration time x fleet size over the runs of a results table, and the runs."""
    import pyarrow.parquet as pq

    rows = pq.ParquetFile(path).read().to_pylist()
    runs = [r for r in rows if r["metric"] == "exploration_time" and r["value"] is not None]
    return sum(float(r["value"]) * int(r["fleet_size"]) for r in runs), len(runs)


class Counters:
    """CPU time and units of work of the caster and the mapping kernel."""

    def __init__(self) -> None:
        self.cast_s = 0.0
        self.rays = 0
        self.map_s = 0.0
        self.cells = 0

    def install(self) -> None:
        cast = World.cast
        map_scans = mapping_stage.map_scans  # type: ignore[attr-defined]

        def counted_cast(world: World, ray_from: Any, ray_to: Any) -> Any:
            t = time.process_time()
            out = cast(world, ray_from, ray_to)
            self.cast_s += time.process_time() - t
            self.rays += int(ray_from.shape[0])
            return out

        def counted_map(*a: Any) -> Any:
            t = time.process_time()
            out = map_scans(*a)
            self.map_s += time.process_time() - t
            # The walks' cells: from the robot's grid point to each beam's end point.
            (beam_start, x0, y0, cos_a, sin_a, frac, noise, mate) = a[6:14]
            start, least, most, res = a[14], a[15], a[16], a[17]
            counts = np.diff(beam_start)
            lo_b, min_b, hi_b = (np.repeat(v, counts) for v in (start, least, most))
            # The ranges as the kernel decides them: a return in [min, max), else max.
            measured = lo_b + frac * (hi_b - lo_b) + noise
            rng_m = np.where((frac < 1.0) & (measured >= min_b) & (measured < hi_b), measured, hi_b)
            rng_m = np.where(mate, rng_m - 0.5 * res, rng_m)
            xs, ys = np.repeat(x0, counts), np.repeat(y0, counts)
            ex = xs + rng_m * cos_a / res
            ey = ys + rng_m * sin_a / res
            walked = np.abs(np.floor(ex) - np.floor(xs)) + np.abs(np.floor(ey) - np.floor(ys)) + 1
            self.cells += int(walked.sum())
            return out

        World.cast = counted_cast  # type: ignore[method-assign,assignment]
        mapping_stage.map_scans = counted_map  # type: ignore[attr-defined,assignment]


def measure(setup_id: str, merger: str, sim_s: float) -> dict[str, float]:
    setup = load_setup(setup_id)
    seed = setup.protocol.seed_for(0)
    # A first short run loads the kernels, so that the counted run is warm.
    warm = build_simulation(setup, SimOptions(merger=merger, seed=seed))
    for _ in range(20):
        warm.step()
    warm.world.close()
    counters = Counters()
    counters.install()
    sim = build_simulation(setup, SimOptions(merger=merger, seed=seed))
    t0 = time.process_time()
    while sim.fleet.t < sim_s and not sim.step():
        pass
    cpu = time.process_time() - t0
    sim.world.close()
    robot_s = len(sim.fleet.robots) * sim.fleet.t
    return {
        "time_s": sim.fleet.t,
        "robot_s": robot_s,
        "cpu_us": cpu / robot_s * 1e6,
        "rays": counters.rays / robot_s,
        "ray_us": counters.cast_s / max(counters.rays, 1) * 1e6,
        "cells": counters.cells / robot_s,
        "cell_ns": counters.map_s / max(counters.cells, 1) * 1e9,
        "cast_share": counters.cast_s / cpu,
        "map_share": counters.map_s / cpu,
    }


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--setups", default="loop-n10,cross-n20,maze-n10,zigzag-n30")
    parser.add_argument("--merger", default="greedy")
    parser.add_argument("--sim-s", type=float, default=2000.0)
    parser.add_argument("--map-update", help="what-if: M,RAD of motion between processed scans")
    args = parser.parse_args()
    if args.map_update:
        metres, radians = (float(v) for v in args.map_update.split(","))
        sensing_stage.MAP_UPDATE_M, sensing_stage.MAP_UPDATE_RAD = metres, radians
    print(
        f"a scan processed after {sensing_stage.MAP_UPDATE_M} m or "
        f"{sensing_stage.MAP_UPDATE_RAD} rad of motion"
    )
    print(
        f"{'setup':<24}{'time s':>8}{'robot-s':>9}{'CPU us/robot-s':>16}{'rays/robot-s':>14}"
        f"{'us/ray':>8}{'cells/robot-s':>15}{'ns/cell':>9}{'cast':>7}{'map':>7}"
    )
    results = []
    for name in args.setups.split(","):
        r = measure(f"paper2015/{name}-v1", args.merger, args.sim_s)
        results.append(r)
        print(
            f"{name:<24}{r['time_s']:>8.1f}{r['robot_s']:>9.0f}{r['cpu_us']:>16.0f}{r['rays']:>14.0f}"
            f"{r['ray_us']:>8.2f}{r['cells']:>15.0f}{r['cell_ns']:>9.1f}"
            f"{r['cast_share']:>7.0%}{r['map_share']:>7.0%}"
        )
    weight = [r["robot_s"] for r in results]

    def mean(key: str) -> float:
        return float(np.average([r[key] for r in results], weights=weight))

    per_robot_s_us = mean("rays") * mean("ray_us") + mean("cells") * mean("cell_ns") / 1e3
    total, runs = sweep_robot_seconds(BASELINES)
    budget_us = GOAL_S * CORES / total * 1e6
    print(f"\nthe paper's sweep as shipped: {runs} runs, {total / 1e6:.2f} M robot-seconds")
    print(
        f"budget of the {GOAL_S // 60}-minute goal on {CORES} cores: {budget_us:.0f} us of CPU "
        "per robot-second"
    )
    print(
        f"casting and mapping alone at the rates above (weighted by robot-seconds): "
        f"{per_robot_s_us:.0f} us per robot-second, {per_robot_s_us / budget_us:.0%} of the "
        "budget; "
        f"the sweep's whole CPU at the measured {mean('cpu_us'):.0f} us: "
        f"{total * mean('cpu_us') / 1e6 / 3600:.2f} h on one core, "
        f"{total * mean('cpu_us') / 1e6 / 3600 / CORES:.2f} h on {CORES}"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
