"""The compiled ray caster, the test oracle of the simulator's pybullet laser, agrees with
exact geometry and with pybullet, on chosen rays and on the rays of a run; runs refuse it."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from shapely.geometry import LineString, Point, box
from shapely.ops import unary_union
from sim_setups import build_setup

from mrscore.adapters.ground_truth import load_ground_truth
from mrscore.errors import SimulationError
from mrscore.maps.ground_truth import start_cells
from mrscore.maps.regions import explorable_region
from mrscore.sim import FleetSimulation, GreedyMerger, SimOptions, simulate
from mrscore.sim.explorers import NearestFrontierExplorer
from mrscore.sim.raycast import EDGE, NOTHING, EdgeIndex, polygon_edges
from mrscore.sim.world import World

WALLS = [box(2.0, 0.0, 2.2, 6.0), box(4.0, 3.0, 9.0, 3.3), box(6.0, 5.0, 7.0, 9.5)]


def _rays(n: int, seed: int) -> tuple[np.ndarray, np.ndarray]:  # type: ignore[type-arg]
    rng = np.random.default_rng(seed)
    start = rng.uniform(0.0, 10.0, (n, 2))
    free = np.array([not unary_union(WALLS).contains(Point(p)) for p in start])
    start = start[free]
    angle = rng.uniform(-np.pi, np.pi, start.shape[0])
    end = start + 15.0 * np.stack([np.cos(angle), np.sin(angle)], axis=1)
    z = np.full((start.shape[0], 1), 0.3)
    return np.hstack([start, z]), np.hstack([end, z])


def test_compiled_caster_matches_exact_geometry_and_pybullet() -> None:
    start, end = _rays(400, 0)
    index = EdgeIndex(polygon_edges(WALLS), (0.0, 0.0, 10.0, 10.0))
    frac, what = index.cast(start, end, np.zeros((0, 3)))
    union = unary_union(WALLS)
    for k in range(0, len(frac), 7):
        line = LineString([start[k, :2], end[k, :2]])
        inter = line.intersection(union.boundary)
        parts = getattr(inter, "geoms", [inter])
        exact = (
            1.0
            if inter.is_empty
            else min(line.project(Point(c)) for g in parts for c in g.coords) / line.length
        )
        assert frac[k] == pytest.approx(exact, abs=1e-9)
        assert what[k] == (NOTHING if inter.is_empty else EDGE)
    world = World(WALLS, {}, 2.0, [], [])
    try:
        ref, _ = world.cast(start, end)
    finally:
        world.close()
    # pybullet's triangle tests agree to well under a millimetre on 15 m rays.
    assert np.abs(ref - frac).max() * 15.0 < 1e-3


def test_compiled_caster_sees_circles_first() -> None:
    index = EdgeIndex(polygon_edges([box(8.0, 0.0, 9.0, 10.0)]), (0.0, 0.0, 10.0, 10.0))
    start = np.array([[1.0, 5.0]])
    end = np.array([[11.0, 5.0]])
    frac, what = index.cast(start, end, np.array([[4.0, 5.0, 0.5]]))
    assert frac[0] == pytest.approx(0.25) and what[0] == 0
    frac, what = index.cast(start, end, np.array([[4.0, 9.0, 0.5]]))
    assert frac[0] == pytest.approx(0.7) and what[0] == EDGE


def test_runs_refuse_the_compiled_caster_and_say_why(tmp_path: Path) -> None:
    setup = build_setup(tmp_path)
    with pytest.raises(
        SimulationError,
        match=r"^laser_backend = 'compiled': the compiled caster is a test oracle, not a caster "
        r"of runs: one setup and seed give one run, cast with pybullet's ray tests; "
        r"use 'pybullet'$",
    ):
        simulate(setup, laser_backend="compiled")  # type: ignore[arg-type]
    with pytest.raises(SimulationError, match="test oracle"):
        SimOptions(laser_backend="compiled")  # type: ignore[arg-type]


def test_the_run_caster_agrees_with_the_oracle_on_the_rays_of_a_run(tmp_path: Path) -> None:
    # Two robots in a room with an inner wall: their beams meet walls and each other.
    setup = build_setup(tmp_path, walls=((5.0, 0.0, 5.2, 7.5),), starts=((1.5, 1.5), (1.5, 3.5)))
    gt = load_ground_truth(setup)
    grid = gt.grid(setup.protocol.scoring_resolution_m, gt.initially_open)
    region = explorable_region(grid.trinary(), start_cells(setup, grid))
    sim = FleetSimulation(
        setup, gt, np.asarray(region, dtype=bool), NearestFrontierExplorer(), GreedyMerger()
    )
    recorded: list[tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]] = []  # type: ignore[type-arg]
    run_cast = sim.sensing.cast

    def recording_cast(ray_from, ray_to):  # type: ignore[no-untyped-def]
        frac, teammate = run_cast(ray_from, ray_to)
        circles = np.asarray([(r.x, r.y, r.locomotion.footprint_radius_m) for r in sim.robots])
        recorded.append((ray_from.copy(), ray_to.copy(), circles, frac, teammate))
        return frac, teammate

    sim.sensing.cast = recording_cast  # type: ignore[method-assign]
    try:
        for _ in range(150):
            if sim.step():
                break
    finally:
        sim.world.close()
    assert len(recorded) > 10
    oracle = EdgeIndex(
        polygon_edges(sim.world.static_polygons),
        (0.0, 0.0, setup.environment.extent.x_max_m, setup.environment.extent.y_max_m),
    )
    robot_hits = inside = 0
    for ray_from, ray_to, circles, frac, teammate in recorded:
        length = np.hypot(*(ray_to - ray_from)[:, :2].T)
        want, what = oracle.cast(ray_from, ray_to, circles)
        circle = what >= 0
        # Walls (and no hit): pybullet's triangles agree with the exact outlines to well under
        # a millimetre.
        walls = ~teammate & ~circle
        assert np.abs(frac[walls] - want[walls]).max() * length.max() < 1e-3
        # Robots: pybullet's 16-sided prisms have their corners on the footprint circle, so a
        # beam that meets both stops no sooner than at the circle and between the circle and
        # the prism's inscribed circle, r cos(pi / 16) from the centre.
        both = teammate & circle
        robot_hits += int(both.sum())
        assert (frac[both] - want[both]).min() * length.max() > -1e-6
        hit_xy = ray_from[both, :2] + frac[both, None] * (ray_to - ray_from)[both, :2]
        centre = circles[what[both]]
        off_m = np.hypot(*(hit_xy - centre[:, :2]).T)
        assert (off_m > centre[:, 2] * np.cos(np.pi / 16) - 1e-6).all()
        assert (off_m < centre[:, 2] + 1e-6).all()
        # The run's ranges are pybullet's: some beams end on a prism side, inside the circle.
        inside += int((off_m < centre[:, 2] - 1e-4).sum())
        # A beam grazing a robot may meet the circle and miss the prism: a few only.
        assert (teammate != circle).sum() <= 0.01 * len(frac)
    assert robot_hits > 0 and inside > 0
