"""Mapping, frontiers and planning kernels on hand-made maps."""

from __future__ import annotations

import math

import numpy as np
import pytest

from mrscore.maps.grid import OccupancyGrid
from mrscore.sim.frontiers import block_is_frontier, frontier_counts
from mrscore.sim.mapping import (
    L_CLAMP,
    L_HIT,
    L_MISS,
    integrate_scan,
    known_mask,
    new_change_log,
    new_map,
    to_occupancy_grid,
)
from mrscore.sim.planning import (
    CLOSED,
    OPEN,
    REACHABLE,
    block_size,
    dijkstra,
    disc_offsets,
    extract_path,
    traversable_blocks,
)


def test_scan_marks_free_cells_and_the_hit_with_depth() -> None:
    lo, first = new_map((5, 10))
    region = np.ones((5, 10), dtype=np.uint8)
    # One beam along row 2 from x = 0.5 to a return at x = 6.5 cells.
    args = (np.array([6.5]), np.array([2.5]), np.array([True]))
    stamp = np.zeros((5, 10), dtype=np.int32)
    log = (*new_change_log(1), 0, lo, False)
    delta = integrate_scan(lo, first, region, 0.5, 2.5, *args, 3.0, stamp, 1, *log)
    assert np.allclose(lo[2, :6], L_MISS) and lo[2, 6] == pytest.approx(L_HIT)
    assert lo[2, 7] == pytest.approx(L_HIT)  # one cell of depth behind the surface
    assert not lo[2, 8:].any() and not lo[[0, 1, 3, 4]].any()
    # One pass is enough for FREE, one hit for OCCUPIED.
    assert delta == 8 and first[2, 6] == 3.0 and first[2, 0] == 3.0 and np.isnan(first[0, 0])
    delta = integrate_scan(lo, first, region, 0.5, 2.5, *args, 4.0, stamp, 2, *log)
    assert delta == 0 and first[2, 0] == 3.0
    for i in range(20):
        integrate_scan(lo, first, region, 0.5, 2.5, *args, 5.0, stamp, 3 + i, *log)
    assert lo.max() == L_CLAMP and lo.min() == -L_CLAMP
    # Two beams crossing the same cells in one scan give one free-space update each.
    lo2, first2 = new_map((5, 10))
    two = (np.array([6.5, 6.5]), np.array([2.5, 2.6]), np.array([False, False]))
    integrate_scan(lo2, first2, region, 0.5, 2.5, *two, 1.0, stamp, 100, *log)
    assert np.allclose(lo2[2, :7], L_MISS)


def test_map_converts_to_a_grid_with_consistent_classes() -> None:
    lo = np.array([[-6.0, -1.5, -1.0, 0.0, 0.7, 6.0]], dtype=np.float32)
    grid = to_occupancy_grid(lo, 0.2, (1.0, 2.0, 0.0))
    assert isinstance(grid, OccupancyGrid) and grid.origin == (1.0, 2.0, 0.0)
    assert grid.data.tolist() == [[0, 18, -1, -1, 67, 100]]
    assert grid.trinary().tolist() == [[0, 0, -1, -1, 100, 100]]
    assert known_mask(lo).tolist() == [[True, True, False, False, True, True]]


def test_frontiers_are_free_cells_next_to_unknown() -> None:
    lo = np.zeros((4, 8), dtype=np.float32)
    lo[:, :4] = -3.0  # left half FREE, right half unknown
    counts = frontier_counts(lo, 2)
    assert counts.tolist() == [[0, 2, 0, 0], [0, 2, 0, 0]]
    assert block_is_frontier(lo, 2, 0, 1) and not block_is_frontier(lo, 2, 0, 0)


def test_planning_grid_codes_and_inflation() -> None:
    lo = np.full((8, 8), -3.0, dtype=np.float32)
    lo[:, 6:] = 0.0  # an unknown strip on the right
    lo[0, 0] = 3.0  # one obstacle in the corner
    off_r, off_c = disc_offsets(1.0)
    assert len(off_r) == 5
    codes = traversable_blocks(lo, 2, off_r, off_c)
    assert codes[0, 0] == OPEN  # centre (1, 1) is outside the 1-cell inflation of (0, 0)
    assert (codes[:, 3] == CLOSED).all() and (codes[:, 2] == OPEN).all()  # unknown strip
    big_r, big_c = disc_offsets(1.5)
    assert traversable_blocks(lo, 2, big_r, big_c)[0, 0] == CLOSED
    lo[:, 5] = -3.0
    lo[:, 6] = 0.0
    lo[:, 7] = -3.0
    assert traversable_blocks(lo, 2, off_r, off_c)[1, 3] == REACHABLE  # free but partly unknown
    assert block_size(0.2) == 2 and block_size(0.05) == 8 and block_size(1.0) == 1


def test_dijkstra_distances_and_no_corner_cutting() -> None:
    grid = np.full((5, 5), OPEN, dtype=np.uint8)
    goals = np.zeros((5, 5), dtype=np.uint8)
    dist, parent, found = dijkstra(grid, 0, goals, False)
    assert found == -1
    assert dist[24] == pytest.approx(4 * math.sqrt(2))
    assert extract_path(parent, 24).tolist() == [0, 6, 12, 18, 24]
    # A wall with one gap: the path must go through it, without cutting its corners.
    grid[2, :4] = CLOSED
    dist, _, _ = dijkstra(grid, 0, goals, False)
    assert dist[20] == pytest.approx(8 + 2 * math.sqrt(2))
    # Early exit returns the nearest goal; a REACHABLE goal may end a path but not carry it.
    goals[4, 0] = goals[0, 4] = 1
    _, _, nearest = dijkstra(grid, 0, goals, True)
    assert nearest == 4  # (0, 4) after 4 steps, against 8.8 to (4, 0)
    line = np.array([[OPEN, OPEN, REACHABLE, OPEN]], dtype=np.uint8)
    none = np.zeros((1, 4), dtype=np.uint8)
    assert np.isinf(dijkstra(line, 0, none, False)[0][2:]).all()
    only = none.copy()
    only[0, 2] = 1
    dist, _, found = dijkstra(line, 0, only, False)
    assert dist[2] == 2.0 and np.isinf(dist[3])
