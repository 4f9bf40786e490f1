"""Resampling explored maps onto the ground-truth grid: every path against a brute-force
oracle built on OccupancyGrid.world_to_cell, one sub-sample point at a time."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from mrscore.maps.grid import FREE, OCCUPIED, UNKNOWN, OccupancyGrid
from mrscore.maps.resample import GridSampler, known_outside_cells, resample_to_grid


def oracle(source: OccupancyGrid, target: OccupancyGrid) -> np.ndarray:
    """The thin-wall rule point by point: each target cell (yaw 0) looks at k x k points
    spread over it (k = ceil(target / source resolution)), reads the source class under each
    with ``world_to_cell``; OCCUPIED if any point is, else FREE if FREE points are at least as
    many as UNKNOWN ones, else UNKNOWN."""
    assert target.origin[2] == 0.0
    classes = source.trinary()
    k = max(1, math.ceil(target.resolution_m / source.resolution_m - 1e-9))
    rt = target.resolution_m
    out = np.full(target.data.shape, UNKNOWN, dtype=np.int8)
    for i in range(target.rows):
        for j in range(target.cols):
            seen = []
            for a in range(k):
                for b in range(k):
                    x = target.origin[0] + (j + (b + 0.5) / k) * rt
                    y = target.origin[1] + (i + (a + 0.5) / k) * rt
                    r, c = source.world_to_cell(np.array([x]), np.array([y]))
                    inside = 0 <= r[0] < source.rows and 0 <= c[0] < source.cols
                    seen.append(int(classes[r[0], c[0]]) if inside else UNKNOWN)
            if OCCUPIED in seen:
                out[i, j] = OCCUPIED
            elif seen.count(FREE) >= seen.count(UNKNOWN):
                out[i, j] = FREE
    return out


def random_classes(rng: np.random.Generator, shape: tuple[int, int]) -> np.ndarray:
    return rng.choice(np.array([UNKNOWN, FREE, OCCUPIED], dtype=np.int8), size=shape)


def test_same_frame_is_the_map_itself() -> None:
    data = np.array([[0, 100, -1], [30, 70, 0]], dtype=np.int8)
    g = OccupancyGrid(data, 0.5, (1.0, 2.0, 0.0))
    sampler = GridSampler(g, g)
    assert sampler.mode == "slice"
    out = resample_to_grid(g, g)
    # 30 % is unknown between the thresholds, 70 % occupied.
    assert out.tolist() == [[FREE, OCCUPIED, UNKNOWN], [UNKNOWN, OCCUPIED, FREE]]


def test_whole_cell_offset_is_pure_slicing() -> None:
    target = OccupancyGrid(np.zeros((5, 5), np.int8), 1.0)
    source = OccupancyGrid(np.full((3, 3), 100, np.int8), 1.0, (1.0, 2.0, 0.0))
    sampler = GridSampler(source, target)
    assert sampler.mode == "slice"
    out = resample_to_grid(source, target)
    expected = np.full((5, 5), UNKNOWN, np.int8)
    expected[2:5, 1:4] = OCCUPIED
    assert np.array_equal(out, expected)


def test_coarser_target_pools_the_cells_it_covers() -> None:
    # Map at 0.5 m, 4 x 4; G at 1 m, 2 x 2: each G cell covers 2 x 2 map cells.
    data = np.full((4, 4), -1, np.int8)
    data[0, 0], data[0, 1] = 0, 0  # G (0, 0): 2 free, 2 unknown -> FREE (a tie is free)
    data[0:2, 2:4] = 0
    data[1, 3] = 100  # G (0, 1): 3 free, 1 occupied -> OCCUPIED (the thin wall stays)
    data[2, 0] = 0  # G (1, 0): 1 free, 3 unknown -> UNKNOWN
    data[2:4, 2:4] = 0  # G (1, 1): 4 free -> FREE
    source = OccupancyGrid(data, 0.5)
    target = OccupancyGrid(np.zeros((2, 2), np.int8), 1.0)
    assert resample_to_grid(source, target).tolist() == [[FREE, OCCUPIED], [UNKNOWN, FREE]]


@pytest.mark.parametrize("anti", [False, True], ids=["diagonal", "anti-diagonal"])
def test_a_one_cell_diagonal_wall_stays_closed_on_a_coarser_grid(anti: bool) -> None:
    # A 0.5 m map of 10 m x 10 m, free but for a wall one cell thick along a diagonal; at
    # 1 m the wall must still separate the two sides (4-connected free cells).
    from mrscore.maps.regions import reachable_free

    n = 20
    data = np.zeros((n, n), np.int8)
    idx = np.arange(n)
    data[idx, n - 1 - idx if anti else idx] = 100
    source = OccupancyGrid(data, 0.5)
    target = OccupancyGrid(np.zeros((10, 10), np.int8), 1.0)
    classes = resample_to_grid(source, target)
    start = (9, 9) if anti else (9, 0)  # a corner on one side of the wall
    reached = reachable_free(classes, [start])
    # Each 1 m cell on the wall's path holds two of its cells: 10 OCCUPIED cells, and the
    # far side's 45 FREE cells are not reachable.
    assert int(np.count_nonzero(classes == OCCUPIED)) == 10
    assert int(np.count_nonzero(reached)) == 45


def test_half_cell_offset_matches_the_oracle() -> None:
    rng = np.random.default_rng(1)
    source = OccupancyGrid(random_classes(rng, (6, 7)), 1.0, (0.4, -0.3, 0.0))
    target = OccupancyGrid(np.zeros((5, 5), np.int8), 1.0)
    assert GridSampler(source, target).mode == "separable"
    assert np.array_equal(resample_to_grid(source, target), oracle(source, target))


def test_quarter_turn_rotates_the_map() -> None:
    # Map yaw +90 degrees with origin (3, 0): map cell (r, c) has its centre at world
    # (3 - (r + 0.5), c + 0.5), so G cell (i, j) at (j + 0.5, i + 0.5) reads map (2 - j, i).
    rng = np.random.default_rng(2)
    classes = random_classes(rng, (3, 2))
    source = OccupancyGrid(classes, 1.0, (3.0, 0.0, math.pi / 2))
    target = OccupancyGrid(np.zeros((2, 3), np.int8), 1.0)
    assert GridSampler(source, target).mode == "rotated"
    out = resample_to_grid(source, target)
    for i in range(2):
        for j in range(3):
            assert out[i, j] == classes[2 - j, i]


@settings(max_examples=60, deadline=None, derandomize=True, database=None)
@given(
    ox=st.floats(-3.0, 3.0),
    oy=st.floats(-3.0, 3.0),
    yaw=st.one_of(st.just(0.0), st.floats(-math.pi, math.pi)),
    res=st.sampled_from([0.25, 0.5, 0.7, 1.0, 1.3]),
    seed=st.integers(0, 1000),
)
def test_every_path_matches_the_oracle(
    ox: float, oy: float, yaw: float, res: float, seed: int
) -> None:
    rng = np.random.default_rng(seed)
    source = OccupancyGrid(random_classes(rng, (9, 8)), res, (ox, oy, yaw))
    target = OccupancyGrid(np.zeros((6, 7), np.int8), 1.0, (0.0, 0.0, 0.0))
    # A centre within a hair of a cell border may go either way (rounding); skip those.
    x, y = target.cell_centers_world()
    gx = np.cos(yaw) * (x - ox) + np.sin(yaw) * (y - oy)
    gy = -np.sin(yaw) * (x - ox) + np.cos(yaw) * (y - oy)
    frac = np.concatenate([(gx / res) % 1.0, (gy / res) % 1.0], axis=None)
    assume(bool(np.all(np.minimum(frac, 1.0 - frac) > 1e-6)))
    assert np.array_equal(resample_to_grid(source, target), oracle(source, target))


def test_values_other_than_classes_are_resampled_the_same_way() -> None:
    source = OccupancyGrid(np.zeros((2, 2), np.int8), 1.0, (1.0, 0.0, 0.0))
    target = OccupancyGrid(np.zeros((2, 3), np.int8), 1.0)
    times = np.array([[1.0, 2.0], [3.0, 4.0]], np.float32)
    out = GridSampler(source, target).sample(times, np.nan)
    assert np.isnan(out[:, 0]).all()
    assert out[:, 1:].tolist() == [[1.0, 2.0], [3.0, 4.0]]
    with pytest.raises(ValueError, match="do not match the map"):
        GridSampler(source, target).sample(np.zeros((3, 3)), 0)


@pytest.mark.parametrize(
    ("res", "shape", "yaw"),
    [(1.0, (4, 5), 0.0), (0.5, (8, 10), 0.0), (1.0, (4, 5), 1e-4)],
    ids=["slice", "separable", "rotated"],
)
def test_known_cells_beyond_the_ground_truth_are_counted_in_its_cells(
    res: float, shape: tuple[int, int], yaw: float
) -> None:
    # G covers x in [0, 4]; the map reaches x = 5: one column of 4 G cells lies outside.
    target = OccupancyGrid(np.zeros((4, 4), np.int8), 1.0)
    source = OccupancyGrid(np.zeros(shape, np.int8), res, (0.0, 0.0, yaw))
    assert known_outside_cells(source, target) == 4


def test_unknown_cells_beyond_the_ground_truth_are_no_error() -> None:
    target = OccupancyGrid(np.zeros((4, 4), np.int8), 1.0)
    data = np.full((6, 6), -1, np.int8)
    data[1:5, 1:5] = 0
    source = OccupancyGrid(data, 1.0, (-1.0, -1.0, 0.0))
    assert known_outside_cells(source, target) == 0
    data[0, 0] = 100
    assert known_outside_cells(source, target) == 1


def test_a_map_far_away_is_entirely_outside() -> None:
    target = OccupancyGrid(np.zeros((4, 4), np.int8), 1.0)
    # x in [100.2, 103.2) holds G-lattice centres 100.5, 101.5, 102.5; y in [50.2, 52.2)
    # holds 50.5 and 51.5: six cells.
    source = OccupancyGrid(np.zeros((2, 3), np.int8), 1.0, (100.2, 50.2, 0.0))
    assert (resample_to_grid(source, target) == UNKNOWN).all()
    assert known_outside_cells(source, target) == 6
