"""The explorable region E on hand-computable grids."""

from __future__ import annotations

import numpy as np
import pytest

from mrscore.maps.grid import FREE, OCCUPIED, UNKNOWN
from mrscore.maps.regions import explorable_region, reachable_free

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


def test_diagonal_gap_connects() -> None:
    # Free cells touching at a corner only are 8-connected.
    g = grid([[F, O], [O, F]])
    assert reachable_free(g, [(0, 0)]).tolist() == [[True, False], [False, True]]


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
