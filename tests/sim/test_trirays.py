"""The compiled laser caster answers every ray as pybullet's ``rayTestBatch`` does, bit for bit.

:meth:`World.cast` (mrscore.sim.trirays) is checked against :meth:`World.cast_pybullet` on the
rays of real runs, on random rays through a maze, and on the rays that decide whether the two
agree at all: rays grazing a thin wall's end within Bullet's edge tolerance, where only
Bullet's quantized tree decides whether a hit counts, axis-aligned rays, and rays from outside
the scene.
"""

from __future__ import annotations

import numpy as np
import pytest
from shapely.geometry import box

import mrscore.sim.world as world_module
from mrscore.setups.registry import default_registry
from mrscore.sim import simulate
from mrscore.sim.world import World


def _same(world: World, ray_from: np.ndarray, ray_to: np.ndarray) -> tuple[int, int]:
    """Rays where the two casters' fractions, and bodies, differ."""
    frac, body = world.cast(ray_from, ray_to)
    ref_frac, ref_body = world.cast_pybullet(ray_from, ray_to)
    return int((frac != ref_frac).sum()), int((body != ref_body).sum())


def test_rays_grazing_a_thin_wall_end_are_answered_as_pybullet_does() -> None:
    # A 0.1 m thick wall ending at x = 10.0; rays along y pass its end face at offsets from
    # 3 mm inside to 3 mm outside in steps of 10 µm, from both sides, at several heights.
    world = World([box(0.0, 4.95, 10.0, 5.05)], {}, 2.0, [0.25], [0.6])
    try:
        offsets = np.arange(-3e-3, 3e-3, 1e-5)
        rays_from, rays_to = [], []
        for z in (0.1, 0.3, 1.0):
            for x in 10.0 + offsets:
                rays_from += [[x, 0.0, z], [x, 10.0, z], [x + 0.5, 2.0, z]]
                rays_to += [[x, 10.0, z], [x, 0.0, z], [x - 0.5, 8.0, z]]
        a, b = np.asarray(rays_from), np.asarray(rays_to)
        frac, _ = world.cast_pybullet(a, b)
        # The case is real: pybullet reports hits beyond the end face and misses before it.
        grazing = frac[: 3 * len(offsets)].reshape(-1, 3)[:, 0]
        assert (grazing < 1.0).any() and (grazing == 1.0).any()
        assert _same(world, a, b) == (0, 0)
    finally:
        world.close()


def test_axis_aligned_and_outside_rays_are_answered_as_pybullet_does() -> None:
    world = World([box(2.0, 2.0, 4.0, 4.0), box(6.0, 0.0, 6.2, 8.0)], {}, 2.0, [0.25], [0.6])
    try:
        world.place(world.robot_bodies, np.array([[5.0, 5.0]]))
        a = np.array(
            [
                [0.0, 3.0, 0.3],  # along +x exactly: dy = 0
                [3.0, 10.0, 0.3],  # along -y exactly
                [-50.0, 5.0, 0.3],  # from far outside the scene, into it
                [-50.0, -50.0, 0.3],  # outside and staying outside
                [5.0, 5.0, 0.3],  # from inside a robot's body
                [2.0, 1.0, 0.3],  # along a face's plane
            ]
        )
        b = np.array(
            [
                [30.0, 3.0, 0.3],
                [3.0, -20.0, 0.3],
                [-20.0, 5.0, 0.3],
                [-50.0, -20.0, 0.3],
                [35.0, 5.0, 0.3],
                [2.0, 9.0, 0.3],
            ]
        )
        b[2] = [10.0, 5.0, 0.3]
        assert _same(world, a, b) == (0, 0)
    finally:
        world.close()


def test_random_rays_through_a_maze_and_its_robots() -> None:
    setup = default_registry().get("paper2015/maze-n4-v1")
    from mrscore.adapters.ground_truth import load_ground_truth
    from mrscore.sim.stages.world import WorldStage

    stage = WorldStage(setup, load_ground_truth(setup))
    world = World(stage.static_polygons, {}, 2.0, [0.25] * 4, [0.6] * 4)
    try:
        rng = np.random.default_rng(7)
        world.place(world.robot_bodies, rng.uniform(-38, 38, size=(4, 2)))
        n = 60_000
        xy = rng.uniform(-42, 42, size=(n, 2))
        ang = rng.uniform(-np.pi, np.pi, n)
        length = rng.uniform(0.5, 30.0, n)
        a = np.column_stack([xy, np.full(n, 0.3)])
        b = np.column_stack(
            [xy[:, 0] + length * np.cos(ang), xy[:, 1] + length * np.sin(ang), np.full(n, 0.3)]
        )
        frac, _ = world.cast_pybullet(a, b)
        assert 0.3 < (frac < 1.0).mean() < 1.0
        assert _same(world, a, b) == (0, 0)
    finally:
        world.close()


@pytest.mark.parametrize(
    ("setup_id", "sim_s"),
    [
        ("paper2015/zigzag-n6-v1", 60.0),
        ("dynamic/office-doors-n4-v1", 130.0),  # doors open and close
        ("dynamic/loop-moving-n4-v1", 60.0),  # moving obstacles
        ("hetero/cross-2scout-2mapper-v1", 60.0),
    ],
)
def test_the_rays_of_a_run_are_answered_as_pybullet_does(
    setup_id: str, sim_s: float, monkeypatch: pytest.MonkeyPatch
) -> None:
    setup = default_registry().get(setup_id)
    proto = setup.protocol.model_copy(update={"timeout_s": sim_s})
    setup = setup.model_copy(update={"protocol": proto})
    cast = world_module.World.cast
    seen = {"rays": 0, "frac": 0, "body": 0}

    def checked(self: World, ray_from: np.ndarray, ray_to: np.ndarray):  # type: ignore[no-untyped-def]
        frac, body = cast(self, ray_from, ray_to)
        ref_frac, ref_body = self.cast_pybullet(ray_from, ray_to)
        seen["rays"] += frac.shape[0]
        seen["frac"] += int((frac != ref_frac).sum())
        seen["body"] += int((body != ref_body).sum())
        return frac, body

    monkeypatch.setattr(world_module.World, "cast", checked)
    simulate(setup, seed=setup.protocol.seed_for(0))
    assert seen["rays"] > 10_000
    assert (seen["frac"], seen["body"]) == (0, 0)
