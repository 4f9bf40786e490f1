"""Explored area, coverage and the coverage history of a map, by hand."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from mrscore.maps.grid import FREE, OCCUPIED, UNKNOWN
from mrscore.metrics.coverage import (
    CoverageSeries,
    cells_needed,
    coverage,
    coverage_curve,
    explored_area_m2,
    normalised_area,
    thin_curve,
    time_grid,
)

UN, FR, OC = UNKNOWN, FREE, OCCUPIED


def test_explored_area_counts_known_cells_of_the_region_only() -> None:
    classes = np.array([[FR, OC, UN], [UN, FR, FR]], np.int8)
    region = np.array([[True, True, True], [True, True, False]])
    # Known and in E: (0,0), (0,1), (1,1) -> 3 cells of 0.25 m2.
    assert explored_area_m2(classes, region, 0.25) == pytest.approx(0.75)
    assert coverage(classes, region) == pytest.approx(3 / 5)
    assert coverage(classes, np.zeros_like(region)) == 0.0


def test_cells_needed_is_not_fooled_by_rounding() -> None:
    assert cells_needed(0.99, 100) == 99
    assert cells_needed(0.99, 1000) == 990
    # 0.7 * 10 is 7.000000000000001 in binary floating point.
    assert cells_needed(0.7, 10) == 7
    assert cells_needed(0.75, 10) == 8
    assert cells_needed(1.0, 3) == 3


def test_full_snapshots_hold_until_the_next_one() -> None:
    s = CoverageSeries.from_snapshots("r", [1.0, 3.0], [2, 5], [None, None])
    assert s.count_at([0.0, 1.0, 2.0, 3.0, 4.0]).tolist() == [0, 2, 2, 5, 5]
    assert s.first_reaching(3) == 3.0
    assert s.first_reaching(2) == 1.0
    assert s.first_reaching(6) is None
    assert s.final_count == 5


def test_first_known_times_describe_every_earlier_instant() -> None:
    s = CoverageSeries.from_snapshots("r", [10.0], [3], [np.array([6.0, 2.0, 4.0])])
    assert s.count_at([0.0, 2.0, 3.0, 4.0, 10.0, 11.0]).tolist() == [0, 1, 1, 2, 3, 3]
    assert s.first_reaching(2) == 4.0
    assert s.first_reaching(3) == 6.0
    assert s.first_reaching(4) is None


def test_a_later_first_known_snapshot_decides_between_snapshots() -> None:
    s = CoverageSeries.from_snapshots("r", [1.0, 5.0], [1, 3], [None, np.array([0.5, 2.0, 4.0])])
    assert s.count_at([0.5, 1.0, 3.0, 5.0, 6.0]).tolist() == [0, 1, 2, 3, 3]
    # Reaching 2 cells: the second snapshot says t = 2 s, after the first snapshot's 1 s.
    assert s.first_reaching(2) == 2.0
    # Its first cell dates from 0.5 s, but up to 1 s the first snapshot decides (1 cell).
    assert s.first_reaching(1) == 1.0


def test_the_last_of_simultaneous_snapshots_is_the_state_at_that_instant() -> None:
    s = CoverageSeries.from_snapshots("r", [0.0, 0.0, 1.0], [1, 0, 2], [None, None, None])
    assert s.times_s.tolist() == [0.0, 1.0]
    assert s.count_at([0.0, 0.5, 1.0]).tolist() == [0, 0, 2]
    assert s.first_reaching(1) == 1.0
    with pytest.raises(ValueError, match="in time order"):
        CoverageSeries.from_snapshots("r", [1.0, 0.0], [1, 1], [None, None])


def test_coverage_curve_is_the_maximum_over_maps() -> None:
    a = CoverageSeries.from_snapshots("a", [2.0], [2], [np.array([1.0, 2.0])])
    b = CoverageSeries.from_snapshots("b", [0.0, 3.0], [1, 3], [None, None])
    t = np.array([0.0, 1.0, 2.0, 3.0])
    assert coverage_curve([a, b], 4, t).tolist() == [0.25, 0.25, 0.5, 0.75]
    assert coverage_curve([], 4, t).tolist() == [0.0] * 4


def test_time_grid_joins_sampling_instants_and_snapshot_times() -> None:
    s = CoverageSeries.from_snapshots("a", [1.0, 2.25, 9.0], [1, 1, 1], [None] * 3)
    assert time_grid([s], 2.0, 4.0, 2.0).tolist() == [2.0, 2.25, 2.5, 3.0, 3.5, 4.0]
    assert time_grid([], 2.0, 1.0, 1.0).tolist() == [2.0]


def test_normalised_area_holds_each_value_until_the_next_instant() -> None:
    t = np.array([0.0, 1.0, 2.0])
    c = np.array([0.0, 0.5, 1.0])
    assert normalised_area(t, c) == pytest.approx(0.25)
    assert normalised_area(np.array([1.0]), np.array([0.3])) is None


def test_thin_curve_keeps_the_changes_and_caps_the_length() -> None:
    t = np.arange(6, dtype=float)
    c = np.array([0.0, 0.0, 0.0, 0.5, 0.5, 0.5])
    assert thin_curve(t, c) == ((0.0, 0.0), (2.0, 0.0), (3.0, 0.5), (5.0, 0.5))
    long_t = np.arange(5000, dtype=float)
    thinned = thin_curve(long_t, long_t / 5000, max_points=100)
    assert len(thinned) == 100
    assert thinned[0] == (0.0, 0.0) and thinned[-1][0] == 4999.0


@settings(max_examples=80, deadline=None, derandomize=True, database=None)
@given(
    snaps=st.lists(
        st.tuples(st.floats(0, 20), st.booleans(), st.integers(0, 12)), min_size=1, max_size=5
    ),
    seed=st.integers(0, 10_000),
    n=st.integers(1, 12),
)
def test_first_reaching_is_the_first_instant_count_at_reaches(
    snaps: list[tuple[float, bool, int]], seed: int, n: int
) -> None:
    rng = np.random.default_rng(seed)
    times, counts, fks = [], [], []
    for t, with_times, count in sorted(snaps):
        times.append(t)
        counts.append(count)
        fks.append(rng.uniform(0, t, size=count) if with_times else None)
    s = CoverageSeries.from_snapshots("r", times, counts, fks)
    # c(t) only changes at snapshot times and first-known times: check those and just after.
    known = [f for f in s.first_known if f is not None]
    cands = np.unique(np.concatenate([np.asarray(times), *known]))
    after = np.nextafter(cands.astype(np.float32), np.float32(np.inf))
    probe = np.sort(np.concatenate([cands, after]))
    reached = probe[s.count_at(probe) >= n]
    first = s.first_reaching(n)
    if reached.size == 0:
        assert first is None
    else:
        assert first is not None
        # Reached at ``first``, or just after it when ``first`` is the snapshot time that
        # ends the earlier snapshot's say (the infimum of an open interval).
        assert s.count_at([first])[0] >= n or first in s.times_s
        assert first <= reached[0] + 1e-6
        assert not (s.count_at(probe[probe < first - 1e-6]) >= n).any()
