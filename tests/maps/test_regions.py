"""The explorable region E on hand-computable grids, and the numpy fill against scipy's
labelling on random ones."""

from __future__ import annotations

import numpy as np
import pytest

from mrscore.maps import regions
from mrscore.maps.grid import FREE, OCCUPIED, UNKNOWN
from mrscore.maps.regions import dilate8, explorable_region, reachable_free

F, O, U = FREE, OCCUPIED, UNKNOWN  # noqa: E741 - one letter per class keeps the grids readable


def grid(rows: list[list[int]]) -> np.ndarray:
    return np.array(rows, dtype=np.int8)


ROOMS = grid(
    [
        [O, O, O, O, O, O, O],
        [O, F, F, O, F, F, O],
        [O, F, F, O, F, F, O],
        [O, O, O, O, O, O, O],
    ]
)


def test_free_basis_is_the_start_component() -> None:
    region = explorable_region(ROOMS, [(1, 1)], "free")
    assert region.sum() == 4
    assert region[1:3, 1:3].all() and not region[:, 4:].any()


def test_explorable_basis_adds_the_walls_the_sensor_sees() -> None:
    region = explorable_region(ROOMS, [(1, 1)])
    # 4 free cells + the 12 wall cells 8-adjacent to them (columns 0..3, rows 0..3).
    assert region.sum() == 16
    assert region[:, 0:4].all() and not region[:, 4:].any()


def test_two_starts_in_two_rooms_count_both() -> None:
    assert explorable_region(ROOMS, [(1, 1), (2, 5)]).sum() == 28
    assert explorable_region(ROOMS, [(1, 1), (2, 5)], "free").sum() == 8


def test_a_diagonal_gap_does_not_connect() -> None:
    # Free cells touching at a corner only: a robot cannot pass between the two walls.
    g = grid([[F, O], [O, F]])
    assert reachable_free(g, [(0, 0)]).tolist() == [[True, False], [False, False]]


def test_a_one_cell_anti_diagonal_wall_closes_and_its_cells_count() -> None:
    # 10 x 10 cells, wall on the anti-diagonal (r + c = 9): 45 free cells above it (r + c < 9)
    # are reachable from (0, 0); the 10 wall cells are 8-adjacent (indeed 4-adjacent) to them.
    g = np.full((10, 10), F, dtype=np.int8)
    r = np.arange(10)
    g[r, 9 - r] = O
    assert int(reachable_free(g, [(0, 0)]).sum()) == 45
    assert int(explorable_region(g, [(0, 0)]).sum()) == 55


def test_unknown_cells_are_not_free_and_not_counted() -> None:
    g = grid([[F, U, F], [O, O, O]])
    region = explorable_region(g, [(0, 0)])
    assert region.tolist() == [[True, False, False], [True, True, False]]


def test_start_on_a_wall_or_outside_reaches_nothing() -> None:
    assert not explorable_region(ROOMS, [(0, 0)]).any()
    assert not explorable_region(ROOMS, [(10, 10), (-1, 2)]).any()
    assert not explorable_region(ROOMS, []).any()


def test_errors() -> None:
    with pytest.raises(ValueError, match="must be a 2-D array"):
        explorable_region(np.zeros(3, dtype=np.int8), [(0, 0)])
    with pytest.raises(ValueError, match="basis = 'all' is not one of"):
        explorable_region(ROOMS, [(1, 1)], "all")  # type: ignore[arg-type]


# ---------------------------------------------------------------- numpy fill and scipy labels


def _scipy_reachable(classes: np.ndarray, starts: list[tuple[int, int]]) -> np.ndarray:
    from scipy import ndimage

    # scipy's default structure is the 4-neighbourhood.
    labels, _ = ndimage.label(classes == FREE)
    rows, cols = classes.shape
    wanted = {int(labels[r, c]) for r, c in starts if 0 <= r < rows and 0 <= c < cols} - {0}
    return np.isin(labels, sorted(wanted)) if wanted else np.zeros(classes.shape, dtype=bool)


@pytest.mark.parametrize("budget", [regions.FILL_BUDGET, 1])
def test_the_numpy_fill_and_scipy_find_the_same_cells(
    monkeypatch: pytest.MonkeyPatch, budget: int
) -> None:
    # budget 1: the fill gives up after one step on most grids, and scipy labels them.
    monkeypatch.setattr(regions, "FILL_BUDGET", budget)
    rng = np.random.default_rng(7)
    for _ in range(400):
        rows, cols = (int(v) for v in rng.integers(1, 30, 2))
        free = rng.random((rows, cols)) < rng.uniform(0.3, 0.8)
        walls = rng.choice(np.array([OCCUPIED, UNKNOWN], np.int8), size=(rows, cols))
        classes = np.where(free, np.int8(FREE), walls).astype(np.int8)
        starts = [(int(r), int(c)) for r, c in rng.integers(-2, 32, (int(rng.integers(0, 4)), 2))]
        assert np.array_equal(reachable_free(classes, starts), _scipy_reachable(classes, starts))


def test_a_serpentine_too_long_to_fill_is_labelled_by_scipy(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    classes = np.zeros((41, 40), np.int8)
    for k, row in enumerate(range(1, 41, 2)):  # walls open at alternating ends
        classes[row, (1 if k % 2 else 0) : (40 if k % 2 else 39)] = OCCUPIED
    want = _scipy_reachable(classes, [(0, 0)])
    assert want[-1, -1]
    results: list[np.ndarray | None] = []
    fill = regions._fill

    def recorded(free: np.ndarray, seeds: np.ndarray) -> np.ndarray | None:
        results.append(fill(free, seeds))
        return results[-1]

    monkeypatch.setattr(regions, "_fill", recorded)
    monkeypatch.setattr(regions, "FILL_BUDGET", 5 * classes.size)  # five steps: too few
    assert np.array_equal(reachable_free(classes, [(0, 0)]), want)
    monkeypatch.setattr(regions, "FILL_MAX_CELLS", 10)  # not even tried
    assert np.array_equal(reachable_free(classes, [(0, 0)]), want)
    monkeypatch.setattr(regions, "FILL_MAX_CELLS", classes.size)
    monkeypatch.setattr(regions, "FILL_BUDGET", 100 * classes.size)
    assert np.array_equal(reachable_free(classes, [(0, 0)]), want)
    assert len(results) == 2 and results[0] is None and results[1] is not None


def test_dilate8_is_scipys_binary_dilation() -> None:
    from scipy import ndimage

    rng = np.random.default_rng(3)
    for shape in [(1, 1), (1, 7), (6, 1), (9, 13)]:
        mask = rng.random(shape) < 0.3
        want = ndimage.binary_dilation(mask, structure=np.ones((3, 3), dtype=bool))
        assert np.array_equal(dilate8(mask), want)
