"""The compiled ray caster agrees with pybullet and with exact geometry."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from shapely.geometry import LineString, Point, box
from shapely.ops import unary_union
from sim_setups import build_setup

from mrscore.sim import simulate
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


def test_compiled_backend_runs_the_same_exploration(tmp_path: Path) -> None:
    setup = build_setup(tmp_path, walls=((5.0, 0.0, 5.2, 7.5),), starts=((1.5, 1.5), (1.5, 3.5)))
    ref = simulate(setup, seed=4)
    fast = simulate(setup, seed=4, laser_backend="compiled")
    assert fast.meta.status == ref.meta.status == "completed"
    assert fast.meta.notes["simulator"]["laser_backend"] == "compiled"
    a = ref.maps.snapshot("merged", 0).grid.trinary()
    b = fast.maps.snapshot("merged", 0).grid.trinary()
    known = (a >= 0) & (b >= 0)
    assert (a[known] == b[known]).mean() > 0.97
