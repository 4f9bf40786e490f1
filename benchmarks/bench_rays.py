"""Laser caster: CPU time per ray of the simulator's caster against pybullet's ``rayTestBatch``.

Records the rays a real run casts (the first ``--sim-s`` simulated seconds of each setup, the
protocol's first seed, as :func:`mrscore.sim.simulate` casts them), keeps the run's world with
its robots where they were at each cast, and casts every recorded batch again with
:meth:`mrscore.sim.world.World.cast` (the compiled copy of Bullet's ray test) and with
:meth:`~mrscore.sim.world.World.cast_pybullet`, twice each, alternating; prints microseconds
of CPU time per ray (the better of the two passes), checks that both give the same fractions
and bodies bit for bit, and prints what pybullet costs for the same rays cut to 1 mm (its
per-ray cost before any geometry: the call, the command buffer and one Python result per
ray).

Usage: ``python benchmarks/bench_rays.py [--setups paper2015/maze-n4-v1,...] [--sim-s 200]``.
Pin it to one core: ``taskset -c 1 python benchmarks/bench_rays.py``.
"""

from __future__ import annotations

import argparse
import time

import numpy as np
import numpy.typing as npt

import mrscore.sim.world as world_module
from mrscore.setups.registry import default_registry
from mrscore.sim import simulate
from mrscore.sim.world import World

Batch = tuple[npt.NDArray[np.float64], npt.NDArray[np.float64], npt.NDArray[np.float64]]


def record(setup_id: str, sim_s: float) -> tuple[World, list[Batch]]:
    """The world of a run of ``setup_id`` and every batch it cast (rays and robot places)."""
    setup = default_registry().get(setup_id)
    proto = setup.protocol.model_copy(update={"timeout_s": sim_s})
    setup = setup.model_copy(update={"protocol": proto})
    batches: list[Batch] = []
    kept: list[World] = []
    cast = World.cast
    close = World.close

    def recording(self: World, a: npt.NDArray[np.float64], b: npt.NDArray[np.float64]):  # type: ignore[no-untyped-def]
        slot = self._slots()
        movers = [*self.robot_bodies, *self.moving_bodies]
        places = np.asarray([self._mirror_pos[slot[m]][:2] for m in movers]).reshape(-1, 2)
        batches.append((a.copy(), b.copy(), places))
        if not kept:
            kept.append(self)
        return cast(self, a, b)

    world_module.World.cast = recording  # type: ignore[method-assign]
    world_module.World.close = lambda self: None  # type: ignore[method-assign]
    try:
        simulate(setup, seed=setup.protocol.seed_for(0))
    finally:
        world_module.World.cast = cast  # type: ignore[method-assign]
        world_module.World.close = close  # type: ignore[method-assign]
    return kept[0], batches


def per_ray_us(world: World, batches: list[Batch], which: str) -> float:
    """CPU microseconds per ray of ``which`` caster over the recorded batches."""
    fn = world.cast if which == "mrscore" else world.cast_pybullet
    rays = 0
    spent = 0.0
    for a, b, places in batches:
        world.place([*world.robot_bodies, *world.moving_bodies], places)
        world.sync_pybullet()
        t0 = time.process_time()
        fn(a, b)
        spent += time.process_time() - t0
        rays += a.shape[0]
    return 1e6 * spent / rays


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--setups", default="paper2015/maze-n4-v1,paper2015/zigzag-n15-v1")
    ap.add_argument("--sim-s", type=float, default=200.0)
    args = ap.parse_args()
    print("setup                      rays     mrscore us/ray  pybullet us/ray  1 mm rays  same")
    for setup_id in args.setups.split(","):
        world, batches = record(setup_id, args.sim_s)
        try:
            # Robots and moving obstacles are put back where they were; doors stay as the
            # run left them, so use setups without door events.
            same = True
            for a, b, places in batches:
                world.place([*world.robot_bodies, *world.moving_bodies], places)
                f1, b1 = world.cast(a, b)
                f0, b0 = world.cast_pybullet(a, b)
                same = same and bool(np.array_equal(f0, f1) and np.array_equal(b0, b1))
            ours = min(per_ray_us(world, batches, "mrscore") for _ in range(2))
            theirs = min(per_ray_us(world, batches, "pybullet") for _ in range(2))
            short = [
                (a, a + (b - a) * (1e-3 / np.linalg.norm(b - a, axis=1))[:, None], p)
                for a, b, p in batches
            ]
            stub = min(per_ray_us(world, short, "pybullet") for _ in range(2))
            n = sum(a.shape[0] for a, _, _ in batches)
            print(
                f"{setup_id:26s} {n:8d} {ours:15.3f} {theirs:16.3f} {stub:10.3f}  "
                f"{'yes' if same else 'NO'}"
            )
        finally:
            world_module.World.close(world)


if __name__ == "__main__":
    main()
