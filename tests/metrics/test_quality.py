"""Map error, tolerance and the per-class breakdown, by hand."""

from __future__ import annotations

import numpy as np
import pytest

from mrscore.maps.grid import FREE, OCCUPIED, UNKNOWN
from mrscore.metrics.quality import class_counts, map_error_cells, tolerant_error_cells

UN, FR, OC = UNKNOWN, FREE, OCCUPIED

TRUTH = np.array(
    [
        [OC, OC, OC, OC, OC, OC],
        [OC, FR, FR, FR, FR, OC],
        [OC, FR, FR, FR, FR, OC],
        [OC, OC, OC, OC, OC, OC],
    ],
    np.int8,
)


def test_errors_are_known_cells_of_another_class() -> None:
    m = TRUTH.copy()
    m[1, 1] = OC  # free marked occupied
    m[0, 3] = FR  # wall marked free
    m[2, 2] = UN  # unknown is no error
    assert map_error_cells(m, TRUTH) == 2
    assert map_error_cells(m, TRUTH, outside_cells=3) == 5


def test_a_known_cell_where_the_truth_has_no_class_is_an_error() -> None:
    truth = TRUTH.copy()
    truth[0, 0] = UN
    assert map_error_cells(TRUTH, truth) == 1


def test_tolerance_forgives_errors_next_to_a_cell_of_the_same_class() -> None:
    m = TRUTH.copy()
    m[1, 1] = OC  # a wall drawn one cell too far in: an occupied truth cell is adjacent
    m[2, 3] = OC  # also adjacent (diagonally and below) to the bottom wall
    assert tolerant_error_cells(m, TRUTH, 0) == 2
    assert tolerant_error_cells(m, TRUTH, 1) == 0


def test_tolerance_is_a_chebyshev_distance() -> None:
    truth = np.full((7, 7), FR, np.int8)
    truth[0, 0] = OC
    m = truth.copy()
    m[3, 3] = OC  # three cells from the only occupied cell
    m[2, 1] = OC  # two cells from it
    assert tolerant_error_cells(m, truth, 1) == 2
    assert tolerant_error_cells(m, truth, 2) == 1
    assert tolerant_error_cells(m, truth, 3) == 0
    assert tolerant_error_cells(m, truth, 3, outside_cells=4) == 4
    with pytest.raises(ValueError, match="must be >= 0"):
        tolerant_error_cells(m, truth, -1)


def test_per_class_precision_and_recall() -> None:
    region = np.ones(TRUTH.shape, dtype=bool)
    m = np.full(TRUTH.shape, UN, np.int8)
    m[1, 1:5] = FR  # four right
    m[2, 1] = OC  # one wrong
    m[0, :] = OC  # six right
    free = class_counts(m, TRUTH, region, FR)
    occ = class_counts(m, TRUTH, region, OC, outside_cells=1)
    assert (free.precision, free.recall) == (1.0, 0.5)
    assert occ.known == 8 and occ.correct == 6
    assert occ.precision == pytest.approx(6 / 8)
    assert occ.recall == pytest.approx(6 / 16)
    empty = class_counts(np.full(TRUTH.shape, UN, np.int8), TRUTH, region, FR)
    assert empty.precision is None


def brute_force_tolerant(m: np.ndarray, truth: np.ndarray, k: int) -> int:
    n = 0
    for r, c in zip(*np.nonzero((m != UN) & (m != truth)), strict=True):
        window = truth[max(r - k, 0) : r + k + 1, max(c - k, 0) : c + k + 1]
        n += int(not (window == m[r, c]).any())
    return n


@pytest.mark.parametrize("error_rate", [0.002, 0.5], ids=["sparse", "dense"])
@pytest.mark.parametrize("k", [1, 2])
def test_both_tolerance_paths_match_a_brute_force_count(error_rate: float, k: int) -> None:
    rng = np.random.default_rng(5)
    truth = np.where(rng.random((60, 50)) < 0.15, OC, FR).astype(np.int8)
    m = truth.copy()
    flip = rng.random(truth.shape) < error_rate
    m[flip] = np.where(truth[flip] == FR, OC, FR)
    m[rng.random(truth.shape) < 0.1] = UN
    assert tolerant_error_cells(m, truth, k) == brute_force_tolerant(m, truth, k)
