"""The metric definitions on hand-computable runs: a 4 x 4 ground truth at 1 m (a ring of
walls around a 2 x 2 room, so E is all 16 cells and P = 16 m²), robots with known maps and
trajectories."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from mrscore.errors import ScoringError
from mrscore.maps.grid import FREE, OCCUPIED, UNKNOWN, OccupancyGrid
from mrscore.maps.regions import explorable_region
from mrscore.metrics.catalog import get_metric, registered_metrics
from mrscore.metrics.definitions import NO_MAP_HISTORY, NO_TRAJECTORIES
from mrscore.metrics.inputs import MetricInputs, prepare_inputs
from mrscore.metrics.registry import Outcome, metric
from mrscore.runlog.model import MERGED, InMemoryMaps, MapSnapshot, RunEvent
from mrscore.spec.scorecard import MetricValue
from mrscore.trajectories.trajectory import Trajectory

UN, FR, OC = UNKNOWN, FREE, OCCUPIED
TRUTH = np.array([[OC, OC, OC, OC], [OC, FR, FR, OC], [OC, FR, FR, OC], [OC, OC, OC, OC]], np.int8)
G = OccupancyGrid(TRUTH.copy(), 1.0)
START = [(1, 1)]


def known_rows(
    n_rows: int, extra: tuple[tuple[int, int], ...] = (), errors: tuple[tuple[int, int], ...] = ()
) -> OccupancyGrid:
    """The truth with rows >= n_rows unknown, plus ``extra`` cells known, ``errors`` flipped."""
    data = TRUTH.copy()
    data[n_rows:, :] = UN
    for r, c in extra:
        data[r, c] = TRUTH[r, c]
    for r, c in errors:
        data[r, c] = FR if TRUTH[r, c] == OC else OC
    return OccupancyGrid(data, 1.0)


def traj(t: list[float], xy: list[tuple[float, float]]) -> Trajectory:
    return Trajectory(np.asarray(t, float), np.asarray(xy, float), np.zeros(len(t)))


#: Robot a walks a 1 m square between t = 1 s and t = 5 s; robot b never moves.
SQUARE = traj([0, 1, 2, 3, 4, 5], [(1, 1), (1, 1), (2, 1), (2, 2), (1, 2), (1, 1)])
STILL = traj([0, 6], [(2.5, 2.5), (2.5, 2.5)])


def two_robot_maps() -> InMemoryMaps:
    return InMemoryMaps(
        [
            MapSnapshot(2.0, "a", known_rows(1)),  # 4 cells
            MapSnapshot(4.0, "a", known_rows(2)),  # 8 cells
            MapSnapshot(6.0, "a", known_rows(3)),  # 12 cells
            MapSnapshot(5.0, "b", known_rows(3, extra=((3, 0),), errors=((1, 1),))),  # 13
        ]
    )


def inputs(
    maps: InMemoryMaps,
    trajectories: dict[str, Trajectory] | None = None,
    *,
    target: float = 0.75,
    truth: OccupancyGrid = G,
    **kwargs: Any,
) -> MetricInputs:
    classes = truth.trinary()
    trs = {"a": SQUARE, "b": STILL} if trajectories is None else trajectories
    return prepare_inputs(
        truth,
        explorable_region(classes, START, "explorable"),
        maps,
        trs,
        target_fraction=target,
        timeout_s=100.0,
        sampling_rate_hz=1.0,
        free_region=explorable_region(classes, START, "free"),
        pose_sources={r: "ground_truth" for r in trs},
        **kwargs,
    )


def values(inp: MetricInputs) -> dict[str, MetricValue]:
    out: dict[str, MetricValue] = {}
    for spec in registered_metrics().values():
        out.update(spec.evaluate(inp))
    return out


def test_two_robots_by_hand() -> None:
    events = [
        RunEvent(1.0, "collision", "a"),
        RunEvent(2.0, "goal", "a"),
        RunEvent(3.0, "collision", "b"),
    ]
    inp = inputs(two_robot_maps(), events=events)
    v = values(inp)
    assert inp.t0_s == 1.0 and inp.t0_source == "motion"
    # 12 cells needed; b gets there at 5 s, a only at 6 s.
    assert v["exploration_time"].value == pytest.approx(4.0)
    assert v["exploration_time"].provenance["reached_by"] == "b"
    assert v["exploration_time"].provenance["censored"] is False
    assert v["exploration_cost"].value == pytest.approx(4.0)
    assert v["exploration_cost"].provenance["pose_source"] == "ground_truth"
    # The end map is b's (13 known cells, one of them wrong).
    assert v["map_completeness"].provenance["end_map"] == "b"
    assert v["explored_area"].value == pytest.approx(13.0)
    assert v["explorable_area"].value == pytest.approx(16.0)
    assert v["map_completeness"].value == pytest.approx(13 / 16)
    assert v["map_error"].value == 1
    assert v["map_quality"].value == pytest.approx(12 / 16)
    assert v["exploration_efficiency"].value == pytest.approx(13 / 4)
    assert v["robot_distance/a"].value == pytest.approx(4.0)
    assert v["robot_distance/b"].value == 0.0
    assert v["robot_distance/a"].params["robot"] == "a"
    # At t_end = 5 s, a's map is its 4 s snapshot (rows 0-1, 8 cells), all of which b knows
    # too; a's 6 s snapshot comes after the end and is ignored.
    assert v["shared_map_area"].value == pytest.approx(8.0)
    assert v["shared_map_fraction"].value == pytest.approx(0.5)
    assert inp.t_end_s == 5.0 and inp.end_rule == "target reached"
    assert inp.after_end.snapshots == 1 and inp.after_end.poses == 1  # a at 6 s, b at 6 s
    assert inp.after_end.seconds == pytest.approx(1.0)
    assert v["time_to_50"].value == pytest.approx(3.0)  # 8 cells: a at 4 s
    assert v["time_to_90"].value == 100.0 and v["time_to_90"].provenance["censored"] is True
    # c(t) at 1..4 s: 0, 4, 4, 8 cells, each held for 1 s, over [t0, t_end] = [1, 5] s.
    assert v["normalised_coverage_area"].value == pytest.approx(16 / 64)
    assert v["collisions"].value == 2
    # The wrong cell (1, 1) touches walls, so a one-cell tolerance forgives it.
    assert v["map_quality_tolerant"].value == pytest.approx(13 / 16)
    assert v["free_precision"].value == pytest.approx(3 / 3)
    assert v["free_recall"].value == pytest.approx(3 / 4)
    assert v["occupied_precision"].value == pytest.approx(9 / 10)
    assert v["occupied_recall"].value == pytest.approx(9 / 12)
    assert v["map_completeness_free"].value == pytest.approx(1.0)
    assert v["map_quality_free"].value == pytest.approx(3 / 4)


def test_not_reached_is_censored_at_the_timeout_and_costs_the_whole_run() -> None:
    inp = inputs(two_robot_maps(), target=0.99)
    v = values(inp)
    assert inp.reached is None
    assert v["exploration_time"].value == 100.0
    assert v["exploration_time"].provenance["censored"] is True
    assert v["exploration_cost"].value == pytest.approx(4.0)
    assert v["exploration_cost"].provenance["to_s"] == inp.t_end_s == 6.0


def test_reached_after_the_timeout_is_a_failure() -> None:
    maps = InMemoryMaps(
        [MapSnapshot(50.0, "a", known_rows(1)), MapSnapshot(500.0, "a", known_rows(4))]
    )
    inp = inputs(maps, {"a": SQUARE}, end_time_s=600.0)
    # The run ends at t0 + timeout = 101 s; the complete map at 500 s is after the end.
    assert inp.t_end_s == 101.0 and inp.end_rule == "timeout"
    assert inp.reaching(0.75) is None
    assert inp.reached is None
    v = values(inp)
    assert v["exploration_time"].provenance["censored"] is True
    assert v["map_completeness"].value == pytest.approx(4 / 16)  # the 50 s map: row 0
    assert inp.after_end.snapshots == 1
    assert inp.after_end.seconds == pytest.approx(499.0)


def test_first_known_times_give_the_exact_crossing() -> None:
    fk = np.arange(16, dtype=np.float32).reshape(4, 4) * 0.5 + 1.0  # 1.0, 1.5, ... 8.5 s
    maps = InMemoryMaps([MapSnapshot(9.0, MERGED, known_rows(4), fk)])
    inp = inputs(maps, {"a": SQUARE})
    v = values(inp)
    assert inp.coverage_source == "merged"
    # The 12th cell became known at 1.0 + 11 * 0.5 = 6.5 s; t0 = 1 s.
    assert v["exploration_time"].value == pytest.approx(5.5)
    assert v["exploration_time"].provenance["reached_by"] == MERGED
    assert v["map_completeness"].provenance["end_map_choice"] == "merged map"
    assert v["shared_map_area"].value is None


def test_the_merged_map_is_the_end_map_but_robots_give_the_coverage() -> None:
    maps = two_robot_maps()
    maps.add(MapSnapshot(5.0, MERGED, known_rows(4)))
    inp = inputs(maps)
    v = values(inp)
    assert inp.coverage_source == "robots"
    assert v["exploration_time"].provenance["reached_by"] == "b"
    assert v["map_completeness"].value == 1.0
    assert v["map_quality"].value == 1.0


def test_a_single_final_map_has_no_exploration_time() -> None:
    maps = InMemoryMaps([MapSnapshot(0.0, MERGED, known_rows(4))])
    inp = inputs(maps, {}, map_time_known=False)
    v = values(inp)
    assert v["exploration_time"].value is None
    assert v["exploration_time"].reason == NO_MAP_HISTORY
    assert v["time_to_50"].value is None
    assert v["normalised_coverage_area"].value is None
    assert v["exploration_cost"].reason == NO_TRAJECTORIES
    assert v["exploration_efficiency"].value is None
    assert v["map_completeness"].value == 1.0
    assert inp.t0_source == "run start"


def test_known_cells_outside_the_ground_truth_are_errors() -> None:
    wide = np.zeros((4, 5), np.int8)
    wide[:, :4] = TRUTH
    wide[:, 4] = FR  # a column beyond x = 4 m
    maps = InMemoryMaps([MapSnapshot(3.0, "a", OccupancyGrid(wide, 1.0))])
    v = values(inputs(maps, {"a": SQUARE}))
    assert v["map_completeness"].value == 1.0
    assert v["map_error"].value == 4
    assert v["map_error"].provenance["outside_cells"] == 4
    assert v["map_quality"].value == pytest.approx(12 / 16)
    assert v["free_precision"].value == pytest.approx(4 / 8)


def test_a_robot_that_never_moves_starts_the_clock_at_its_first_pose() -> None:
    maps = InMemoryMaps([MapSnapshot(3.0, "b", known_rows(4))])
    inp = inputs(maps, {"b": traj([0.5, 6], [(2.5, 2.5), (2.5, 2.5)])})
    assert (inp.t0_s, inp.t0_source) == (0.5, "first pose")
    v = values(inp)
    assert v["exploration_time"].value == pytest.approx(2.5)
    assert v["exploration_efficiency"].value is None
    assert "0 m" in str(v["exploration_efficiency"].reason)


@pytest.mark.parametrize("name", sorted(registered_metrics()))
def test_every_registered_metric_stamps_its_values(name: str) -> None:
    spec = registered_metrics()[name]
    assert spec.version >= 1 and spec.unit and spec.description
    out = spec.evaluate(inputs(two_robot_maps()))
    assert out
    for key, mv in out.items():
        assert key == name or key.startswith(f"{name}/")
        assert (mv.name, mv.version, mv.unit) == (name, spec.version, spec.unit)
        assert mv.value is not None or mv.reason
        if mv.value is not None:
            assert math.isfinite(mv.value)


def test_unknown_metric_names_suggest_the_closest() -> None:
    assert get_metric("map_quality").unit == "fraction"
    with pytest.raises(
        ScoringError,
        match="metric = 'exploraton_time': no such metric; did you mean 'exploration_time'",
    ):
        get_metric("exploraton_time")


def test_registering_twice_or_badly_is_refused() -> None:
    def dummy(inp: MetricInputs) -> Outcome:
        return Outcome(0.0)

    with pytest.raises(ValueError, match="registered twice"):
        metric(name="map_quality", version=1, unit="fraction")(dummy)
    with pytest.raises(ValueError, match="snake_case"):
        metric(name="Map Quality", version=1, unit="fraction")
    with pytest.raises(ValueError, match="at least 1"):
        metric(name="some_metric", version=0, unit="fraction")


# ------------------------------------------------------------------------- properties

classes_st = st.sampled_from([UN, FR, OC])


@settings(max_examples=40, deadline=None, derandomize=True, database=None)
@given(
    truth=st.lists(classes_st, min_size=25, max_size=25),
    robot_maps=st.lists(
        st.tuples(st.lists(classes_st, min_size=25, max_size=25), st.integers(0, 2**31 - 1)),
        min_size=1,
        max_size=3,
    ),
    steps=st.lists(st.tuples(st.floats(-2, 2), st.floats(-2, 2)), min_size=1, max_size=20),
    target=st.floats(0.05, 1.0),
)
def test_properties(
    truth: list[int],
    robot_maps: list[tuple[list[int], int]],
    steps: list[tuple[float, float]],
    target: float,
) -> None:
    tr = np.asarray(truth, np.int8).reshape(5, 5)
    tr[2, 2] = FR  # the start cell is free, so E is not empty
    grid = OccupancyGrid(tr, 0.5)
    snaps = []
    for i, (cells, seed) in enumerate(robot_maps):
        rng = np.random.default_rng(seed)
        fk = rng.uniform(0, 10, size=(5, 5)).astype(np.float32)
        snaps.append(
            MapSnapshot(
                10.0, f"r{i}", OccupancyGrid(np.asarray(cells, np.int8).reshape(5, 5), 0.5), fk
            )
        )
    xy = np.cumsum(np.asarray([(0.0, 0.0), *steps]), axis=0)
    trajectory = Trajectory(np.arange(len(xy), dtype=float), xy, np.zeros(len(xy)))
    classes = grid.trinary()
    inp = prepare_inputs(
        grid,
        explorable_region(classes, [(2, 2)], "explorable"),
        InMemoryMaps(snaps),
        {"r0": trajectory},
        target_fraction=target,
        timeout_s=50.0,
        sampling_rate_hz=2.0,
        free_region=explorable_region(classes, [(2, 2)], "free"),
    )
    v = values(inp)
    _, c = inp.curve
    assert ((c >= 0) & (c <= 1)).all()
    assert np.all(np.diff(c) >= 0)  # first-known snapshots only grow
    completeness = v["map_completeness"].value
    quality = v["map_quality"].value
    assert completeness is not None and quality is not None
    assert 0.0 <= completeness <= 1.0
    assert quality <= completeness + 1e-12
    cost = v["exploration_cost"].value
    assert cost is not None and cost >= 0.0
    t = v["exploration_time"].value
    assert t is not None and 0.0 <= t <= 50.0
