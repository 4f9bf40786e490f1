"""End-to-end runs of the reference simulator on tiny rooms."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from sim_setups import build_setup

from mrscore.adapters.ground_truth import load_ground_truth
from mrscore.errors import SimulationError
from mrscore.maps.ground_truth import start_cells
from mrscore.maps.regions import explorable_region
from mrscore.runlog.model import MERGED
from mrscore.sim import SimOptions, simulate, simulate_options
from mrscore.spec.hashing import setup_hash

# A 10 m x 10 m room split by a wall with a 2 m gap at the top: the robot must drive through.
SPLIT = ((5.0, 0.0, 5.2, 7.5),)


def _region(setup):  # type: ignore[no-untyped-def]
    gt = load_ground_truth(setup)
    grid = gt.grid(setup.protocol.scoring_resolution_m, gt.initially_open)
    return grid, explorable_region(grid.trinary(), start_cells(setup, grid))


def test_robot_explores_closed_room_to_target(tmp_path: Path) -> None:
    setup = build_setup(tmp_path, walls=SPLIT, starts=((1.5, 1.5),), max_range_m=4.0)
    calls: list[float] = []
    log = simulate(setup, seed=3, progress=calls.append)
    meta = log.meta
    assert meta.status == "completed"
    assert meta.setup_id == setup.id and meta.setup_hash == setup_hash(setup)
    assert meta.algorithm.explorer == "nearest_frontier" and meta.algorithm.merger == "greedy"
    assert meta.seed == 3 and meta.start_time_s == 0.0
    assert meta.sim_time_s is not None and 0 < meta.sim_time_s < setup.protocol.timeout_s
    assert meta.wall_time_s is not None and meta.wall_time_s > 0
    assert {"mrscore", "pybullet", "numpy"} <= set(meta.software)
    assert calls and calls[-1] == 1.0 and calls == sorted(calls)
    # The robot had to cross into the right half: its true path goes past the split wall.
    gt_xy = log.trajectories["robot_0"]["ground_truth"].xy_m
    assert gt_xy[:, 0].max() > 5.5
    # One snapshot per robot plus the merged one, all with first-known times.
    assert sorted(log.maps.robots()) == sorted(["robot_0", MERGED])
    grid, region = _region(setup)
    snap = log.maps.snapshot("robot_0", 0)
    assert snap.first_known_s is not None and snap.grid.data.shape == grid.data.shape
    known = snap.grid.data >= 0
    coverage = (known & region).sum() / region.sum()
    assert coverage >= setup.protocol.target_explored_fraction
    first = snap.first_known_s
    assert np.all(np.isfinite(first[known]))
    assert np.nanmax(first) <= meta.sim_time_s + 1e-6
    # Samples at the protocol's 5 Hz from t0 = 0.
    t = log.trajectories["robot_0"]["ground_truth"].t_s
    assert t[0] == 0.0 and np.allclose(np.diff(t)[:-1], 0.2)


def test_timeout_ends_the_run(tmp_path: Path) -> None:
    setup = build_setup(tmp_path, walls=SPLIT, timeout_s=3.0, target=0.999)
    log = simulate(setup)
    assert log.meta.status == "timeout"
    assert log.meta.sim_time_s == pytest.approx(3.0)


def test_wall_clock_limit_fails_the_run(tmp_path: Path) -> None:
    setup = build_setup(tmp_path, walls=SPLIT, target=0.999)
    log = simulate(setup, max_wall_s=0.0)
    assert log.meta.status == "failed"
    assert log.meta.error is not None and "wall-clock limit of 0.0 s" in log.meta.error


def test_same_seed_same_run_other_seed_differs(tmp_path: Path) -> None:
    setup = build_setup(
        tmp_path,
        walls=SPLIT,
        range_noise_std_m=0.05,
        position_std_m=0.05,
        rotation_std_rad=0.05,
        localization="dead_reckoning",
        timeout_s=20.0,
        target=0.999,
    )
    a = simulate(setup, seed=7)
    b = simulate(setup, seed=7)
    c = simulate(setup, seed=8)
    for src in ("ground_truth", "estimate"):
        ta, tb = a.trajectories["robot_0"][src], b.trajectories["robot_0"][src]
        assert np.array_equal(ta.t_s, tb.t_s) and np.array_equal(ta.xy_m, tb.xy_m)
        assert np.array_equal(ta.yaw_rad, tb.yaw_rad)
    ma, mb, _mc = (x.maps.snapshot("robot_0", 0) for x in (a, b, c))
    assert np.array_equal(ma.grid.data, mb.grid.data)
    assert np.array_equal(ma.first_known_s, mb.first_known_s, equal_nan=True)
    assert not np.array_equal(
        a.trajectories["robot_0"]["estimate"].xy_m[: len(c.trajectories["robot_0"]["estimate"])],
        c.trajectories["robot_0"]["estimate"].xy_m[: len(a.trajectories["robot_0"]["estimate"])],
    )


def test_dead_reckoning_makes_the_map_worse(tmp_path: Path) -> None:
    from mrscore.scoring.score import score_run

    common = dict(walls=SPLIT, position_std_m=0.5, rotation_std_rad=0.5, timeout_s=40.0)
    perfect = build_setup(tmp_path, localization="perfect", **common)  # type: ignore[arg-type]
    drift = build_setup(tmp_path, localization="dead_reckoning", **common)  # type: ignore[arg-type]
    grid, _ = _region(perfect)
    truth = grid.trinary()

    def quality(setup) -> tuple[float, float]:  # type: ignore[no-untyped-def]
        log = simulate(setup, seed=5)
        cls = log.maps.snapshot("robot_0", 0).grid.trinary()
        known = cls >= 0
        card = score_run(log, setup)
        return float((cls[known] != truth[known]).mean()), card.metrics["map_quality"].value

    drift_error, drift_quality = quality(drift)
    perfect_error, perfect_quality = quality(perfect)
    assert drift_error > 1.3 * perfect_error
    assert drift_quality is not None and perfect_quality is not None
    assert drift_quality < perfect_quality - 0.05


def test_unknown_explorer_and_merger_are_refused(room) -> None:  # type: ignore[no-untyped-def]
    with pytest.raises(
        SimulationError,
        match=r"explorer = 'nearest': no such explorer; did you mean 'nearest_frontier'",
    ):
        simulate(room, explorer="nearest")
    with pytest.raises(SimulationError, match=r"merger = 'gredy': .*did you mean 'greedy'"):
        simulate(room, merger="gredy")


@pytest.mark.parametrize("explorer", ["nearest_frontier", "utility", "minpos"])
@pytest.mark.parametrize("merger", ["greedy", "probabilistic"])
def test_every_baseline_explores_with_two_robots(
    tmp_path: Path, explorer: str, merger: str
) -> None:
    setup = build_setup(tmp_path, walls=SPLIT, starts=((1.5, 1.5), (1.5, 3.5)), target=0.9)
    log = simulate(setup, explorer=explorer, merger=merger, seed=1)
    assert log.meta.status == "completed", log.meta
    assert log.meta.algorithm.explorer == explorer and log.meta.algorithm.merger == merger
    assert any(e.kind == "exchange" for e in log.events)
    assert any(e.kind == "goal" for e in log.events)


def test_start_inside_a_wall_is_refused(tmp_path: Path) -> None:
    setup = build_setup(tmp_path, walls=((3.0, 3.0, 5.0, 5.0),), starts=((4.0, 4.0),))
    with pytest.raises(
        SimulationError,
        match=r"test/room-v1: environment: the explorable region around the start poses is "
        r"empty; check that the start poses lie in free space",
    ):
        simulate(setup)


def test_unknown_laser_backend_is_refused(room) -> None:  # type: ignore[no-untyped-def]
    with pytest.raises(SimulationError, match=r"laser_backend = 'gpu': is not a laser backend"):
        simulate(room, laser_backend="gpu")  # type: ignore[arg-type]


def test_the_options_object_runs_the_same_run_and_records_the_caster(room) -> None:  # type: ignore[no-untyped-def]
    room = room.model_copy(update={"protocol": room.protocol.model_copy(update={"timeout_s": 8.0})})
    fractions: list[float] = []
    by_keywords = simulate(room, merger="probabilistic", seed=3, run_index=2)
    by_options = simulate_options(
        room, SimOptions(merger="probabilistic", seed=3, run_index=2, progress=fractions.append)
    )
    for log in (by_keywords, by_options):
        assert log.meta.run_id == "test--room-v1--nearest_frontier-probabilistic--r2-s3"
        assert log.meta.notes["simulator"]["laser_backend"] == "pybullet"
    a = by_keywords.trajectories["robot_0"]["ground_truth"]
    b = by_options.trajectories["robot_0"]["ground_truth"]
    assert np.array_equal(a.xy_m, b.xy_m) and np.array_equal(a.yaw_rad, b.yaw_rad)
    assert fractions[-1] == 1.0 and fractions == sorted(fractions)


def test_explorable_region_must_match_the_grid(room) -> None:  # type: ignore[no-untyped-def]
    from mrscore.sim import FleetSimulation, create_explorer, create_merger

    gt = load_ground_truth(room)
    with pytest.raises(SimulationError, match=r"explorable region = \(3, 3\): does not match"):
        FleetSimulation(
            room,
            gt,
            np.ones((3, 3), dtype=bool),
            create_explorer("nearest_frontier"),
            create_merger("greedy"),
        )
