"""Terrain descriptors on hand-made terrains and on the paper's four terrains."""

from __future__ import annotations

import functools

import numpy as np
import pytest
from shapely.geometry import Polygon, box
from shapely.ops import unary_union

from mrscore.adapters.ground_truth import load_ground_truth
from mrscore.maps.descriptors import describe, describe_grid
from mrscore.maps.grid import OCCUPIED
from mrscore.maps.rasterize import rasterize
from mrscore.setups.generators import PAPER_MAZE_HORIZONTAL, PAPER_MAZE_VERTICAL
from mrscore.setups.registry import SetupDatabase
from mrscore.spec.setup import Extent, Setup

RES = 0.25
EXTENT = Extent(x_min_m=0.0, y_min_m=0.0, x_max_m=40.0, y_max_m=40.0)


def terrain(free: Polygon, start: tuple[float, float]) -> tuple[np.ndarray, list[tuple[int, int]]]:
    """Everything but ``free`` is an obstacle."""
    grid = rasterize(box(0, 0, 40, 40).difference(free), EXTENT, RES)
    r, c = grid.world_to_cell(start[0], start[1])
    return grid.data, [(int(r), int(c))]


def test_ring_has_no_fork_and_no_dead_end() -> None:
    ring = box(4, 4, 36, 36).difference(box(10, 10, 30, 30))
    d = describe_grid(*terrain(ring, (7, 20)), RES)
    assert (d.road_forks, d.dead_ends) == (0, 0)
    assert d.corridor_width_m is not None
    assert d.corridor_width_m.median == pytest.approx(6.0, abs=2 * RES)


def test_t_has_one_fork_and_three_dead_ends() -> None:
    t = unary_union([box(4, 30, 36, 34), box(18, 4, 22, 34)])
    d = describe_grid(*terrain(t, (20, 10)), RES)
    assert (d.road_forks, d.dead_ends) == (1, 3)


def test_plus_has_one_fork_and_four_dead_ends() -> None:
    plus = unary_union([box(4, 18, 36, 22), box(18, 4, 22, 36)])
    d = describe_grid(*terrain(plus, (20, 10)), RES)
    assert (d.road_forks, d.dead_ends) == (1, 4)
    assert d.corridor_width_m is not None
    assert d.corridor_width_m.median == pytest.approx(4.0, abs=2 * RES)


def test_open_square_room_has_no_fork() -> None:
    d = describe_grid(*terrain(box(5, 5, 35, 35), (20, 20)), RES)
    assert d.road_forks == 0
    assert d.free_area_m2 == pytest.approx(900.0, rel=0.02)
    assert d.terrain_area_m2 == pytest.approx(1600.0)


def test_areas_and_density_by_hand() -> None:
    # A 4 x 4 grid: a ring of walls around 2 x 2 free cells.
    classes = np.full((4, 4), OCCUPIED, dtype=np.int8)
    classes[1:3, 1:3] = 0
    d = describe_grid(classes, [(1, 1)], 1.0)
    assert d.free_area_m2 == 4.0
    assert d.explorable_area_m2 == 16.0
    assert d.occupied_area_m2 == 12.0
    assert d.obstacle_density == pytest.approx(12.0 / 16.0)


def test_nothing_reachable() -> None:
    classes = np.full((3, 3), OCCUPIED, dtype=np.int8)
    d = describe_grid(classes, [(1, 1)], 1.0)
    assert d.free_area_m2 == 0 and d.corridor_width_m is None and d.road_forks == 0


@functools.cache
def _registry() -> SetupDatabase:
    return SetupDatabase()


def _paper(terrain_name: str) -> Setup:
    return _registry().get(f"paper2015/{terrain_name}-n30-v1")


@pytest.mark.parametrize(
    ("name", "forks", "dead_ends"), [("loop", 0, 0), ("cross", 5, 0), ("zigzag", 0, 2)]
)
def test_paper_terrains(name: str, forks: int, dead_ends: int) -> None:
    d = describe(_paper(name), load_ground_truth(_paper(name)), 0.4)
    assert (d.road_forks, d.dead_ends) == (forks, dead_ends)
    assert d.corridor_width_m is not None
    assert 7.0 <= d.corridor_width_m.median <= 8.4  # the paper's 8 m corridors


def _maze_cell_graph() -> tuple[int, int]:
    """Forks (degree >= 3) and dead ends (degree 1) of the maze's 10 x 10 cell graph."""
    forks = dead = 0
    for i in range(10):
        for j in range(10):
            degree = (
                (i > 0 and j not in PAPER_MAZE_HORIZONTAL.get(i, ()))
                + (i < 9 and j not in PAPER_MAZE_HORIZONTAL.get(i + 1, ()))
                + (j > 0 and i not in PAPER_MAZE_VERTICAL.get(j, ()))
                + (j < 9 and i not in PAPER_MAZE_VERTICAL.get(j + 1, ()))
            )
            forks += degree >= 3
            dead += degree == 1
    return forks, dead


def test_paper_maze_matches_its_cell_graph() -> None:
    d = describe(_paper("maze"), load_ground_truth(_paper("maze")), 0.4)
    assert d.dead_ends >= 10
    assert (d.road_forks, d.dead_ends) == _maze_cell_graph()


def test_default_resolution_is_the_scoring_resolution() -> None:
    d = describe(_paper("loop"), load_ground_truth(_paper("loop")))
    assert d.resolution_m == 0.2
    assert (d.road_forks, d.dead_ends) == (0, 0)
    # 8 m ring corridor inside a 79 m square: (79^2 - 63^2) m^2 free.
    assert d.free_area_m2 == pytest.approx(79.0**2 - 63.0**2, rel=0.01)


def test_areas_and_widths_carry_no_floating_point_noise() -> None:
    # 10 x 10 cells of 0.1 m: 0.1 * 0.1 * 100 is 1.0000000000000002 in floating point.
    classes = np.zeros((10, 10), dtype=np.int8)
    classes[0, :] = classes[-1, :] = classes[:, 0] = classes[:, -1] = OCCUPIED
    d = describe_grid(classes, [(5, 5)], 0.1)
    # Hand counts: 100 cells, 36 walls (4 * 10 - 4), 64 free; every wall, the corners too
    # (diagonal to a free cell), is 8-adjacent to a free cell, so P is all 100 cells.
    assert (d.terrain_area_m2, d.occupied_area_m2, d.free_area_m2) == (1.0, 0.36, 0.64)
    assert d.explorable_area_m2 == 1.0
    assert d.obstacle_density == 0.36
    assert d.corridor_width_m is not None
    for width in d.corridor_width_m.model_dump().values():
        assert width == round(width, 3)
    assert "00000" not in d.model_dump_json()
