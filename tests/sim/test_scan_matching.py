"""Localisation by scan matching (docs/simulator.md, "Localisation by scan matching"): the
estimated pose is the true pose plus an Ornstein-Uhlenbeck error with the spec's stationary
deviation and correlation time, bounded where dead reckoning drifts; the robot maps and is
recorded at it; its draws come from a stream of their own, so runs without the mode are the
runs of before."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt
import pytest
from sim_setups import build_setup

from mrscore.adapters.ground_truth import load_ground_truth
from mrscore.maps.grid import OCCUPIED
from mrscore.maps.ground_truth import start_cells
from mrscore.maps.regions import explorable_region
from mrscore.runlog.model import RunLog
from mrscore.sim import FleetSimulation
from mrscore.sim.explorers import NearestFrontierExplorer
from mrscore.sim.mergers import GreedyMerger
from mrscore.sim.motion import move_by_commands
from mrscore.sim.options import SimOptions
from mrscore.sim.raycast import BUCKET_M, EdgeIndex
from mrscore.sim.scan_matching import ou_step, scan_matching_rng, stationary_std
from mrscore.sim.stages.state import DT_S
from mrscore.spec.setup import Setup

FloatArray = npt.NDArray[np.float64]


def _dir(path: Path) -> Path:
    path.mkdir(parents=True, exist_ok=True)
    return path


def _simulation(setup: Setup, seed: int = 0) -> FleetSimulation:
    gt = load_ground_truth(setup)
    grid = gt.grid(setup.protocol.scoring_resolution_m, gt.initially_open)
    region = explorable_region(grid.trinary(), start_cells(setup, grid))
    return FleetSimulation(
        setup,
        gt,
        np.asarray(region, dtype=bool),
        NearestFrontierExplorer(),
        GreedyMerger(),
        SimOptions(seed=seed),
    )


# --------------------------------------------------------------------------- the process


def _drive(
    steps: int,
    matched: npt.NDArray[np.bool_],
    match: FloatArray,
    odometry_std: tuple[float, float] = (0.0, 0.0),
    seed: int = 3,
) -> FloatArray:
    """Every step's ``est - pose`` (heading wrapped) of ``len(matched)`` robots driving
    circles of 1 m radius at 0.5 m/s, 10 m apart in a world without walls, moved by the
    motion kernel itself; odometry noise ``odometry_std`` (position, rotation)."""
    n = matched.shape[0]
    walls = EdgeIndex(np.zeros((0, 4)), (-5.0, -5.0, 10.0 * n, 5.0))
    pose = np.zeros((n, 3))
    pose[:, 0] = 10.0 * np.arange(n)
    est = pose.copy()
    err = np.zeros((n, 3))
    command = np.tile([0.5, 0.0, 0.5], (n, 1))
    rng = np.random.default_rng(seed)
    match_rng = np.random.default_rng(seed + 1)
    out = np.zeros((steps, n, 3))
    for k in range(steps):
        move_by_commands(
            DT_S, command, np.ones(n, dtype=np.bool_), pose, est, np.full(n, 0.25),
            np.full(n, 0.26), np.zeros(n, dtype=np.bool_), np.full(n, odometry_std[0]),
            np.full(n, odometry_std[1]), rng.standard_normal((3, n)), matched, match, err,
            match_rng.standard_normal((3, n)), np.zeros((0, 3)), walls.edges, walls.start,
            walls.index, walls.origin[0], walls.origin[1], BUCKET_M, walls.rows, walls.cols,
        )  # fmt: skip
        out[k] = est - pose
    out[:, :, 2] = np.arctan2(np.sin(out[:, :, 2]), np.cos(out[:, :, 2]))
    return out


def test_one_step_is_the_exact_discretisation_of_the_process() -> None:
    e, dt, tau, std, z = 0.03, 0.1, 2.5, 0.07, -1.3
    want = e * math.exp(-dt / tau) + std * math.sqrt(tau / 2 * (1 - math.exp(-2 * dt / tau))) * z
    assert ou_step(e, dt, tau, std, z) == pytest.approx(want, rel=1e-13)
    # No draw: the error only decays, by exp(-dt / tau).
    assert ou_step(e, dt, tau, std, 0.0) == pytest.approx(e * math.exp(-0.04), rel=1e-15)
    # Through the kernel: the error of one step, and the estimate displaced by it.
    n = 1
    walls = EdgeIndex(np.zeros((0, 4)), (-5.0, -5.0, 5.0, 5.0))
    pose = np.asarray([[1.0, 2.0, 3.1]])
    est = pose.copy()
    err = np.asarray([[0.02, -0.01, 0.05]])
    match = np.asarray([[0.05, 0.0175, 2.0]])
    z = np.asarray([[0.4], [-0.2], [1.5]])
    move_by_commands(
        DT_S, np.zeros((1, 3)), np.zeros(n, dtype=np.bool_), pose, est, np.full(n, 0.25),
        np.full(n, 0.26), np.zeros(n, dtype=np.bool_), np.zeros(n), np.zeros(n),
        np.zeros((3, n)), np.ones(n, dtype=np.bool_), match, err, z, np.zeros((0, 3)),
        walls.edges, walls.start, walls.index, walls.origin[0], walls.origin[1], BUCKET_M,
        walls.rows, walls.cols,
    )  # fmt: skip
    spread = math.sqrt(1.0 * (1 - math.exp(-0.1)))
    decay = math.exp(-0.05)
    want_err = [0.02 * decay + 0.05 * spread * 0.4, -0.01 * decay - 0.05 * spread * 0.2]
    want_err.append(0.05 * decay + 0.0175 * spread * 1.5)
    assert err[0].tolist() == pytest.approx(want_err, rel=1e-13)
    assert pose[0].tolist() == [1.0, 2.0, 3.1]  # standing still
    # The heading 3.1 + 0.06 is past pi: the estimate's is wrapped.
    wrapped = math.atan2(math.sin(3.1 + want_err[2]), math.cos(3.1 + want_err[2]))
    assert est[0].tolist() == pytest.approx([1.0 + want_err[0], 2.0 + want_err[1], wrapped])
    assert est[0, 2] < 0


def test_the_error_has_the_stationary_std_and_correlation_time_of_the_process() -> None:
    n, tau = 16, 4.0
    match = np.tile([0.08, 0.03, tau], (n, 1))
    errors = _drive(8000, np.ones(n, dtype=np.bool_), match)
    settled = errors[int(10 * tau / DT_S) :]  # 10 correction times after the zero start
    position = settled[:, :, :2]
    # drift * sqrt(tau / 2): 0.113 m per axis and 0.042 rad.
    assert position.std() == pytest.approx(stationary_std(0.08, tau), rel=0.05)
    assert settled[:, :, 2].std() == pytest.approx(stationary_std(0.03, tau), rel=0.05)
    assert abs(position.mean()) < 0.1 * stationary_std(0.08, tau)
    # Correlated over tau: the autocorrelation after one correction time is exp(-1).
    lag = int(tau / DT_S)
    x = settled[:, :, 0]
    rho = (x[lag:] * x[:-lag]).mean() / (x * x).mean()
    assert rho == pytest.approx(math.exp(-1.0), abs=0.05)
    # The three components are independent processes.
    corr = np.corrcoef(settled[:, :, 0].ravel(), settled[:, :, 1].ravel())[0, 1]
    assert abs(corr) < 0.05


def test_the_error_stays_bounded_where_dead_reckoning_drifts() -> None:
    n, steps = 16, 5000  # 500 s, 250 m of travel each
    defaults = np.tile([0.05, 0.0175, 2.0], (n, 1))
    matched = _drive(steps, np.ones(n, dtype=np.bool_), defaults)
    reckoned = _drive(steps, np.zeros(n, dtype=np.bool_), defaults, odometry_std=(0.05, 0.02))

    def rms(errors: FloatArray, t_s: float) -> float:
        """RMS position error over the robots around ``t_s`` (10 s window)."""
        k = int(t_s / DT_S)
        window = errors[k - 100 : k, :, :2]
        return float(np.sqrt((window**2).sum(axis=-1).mean()))

    bound = math.sqrt(2.0) * stationary_std(0.05, 2.0)  # 0.071 m of the two axes together
    for t_s in (50.0, 250.0, 500.0):
        assert rms(matched, t_s) == pytest.approx(bound, rel=0.25)
    assert float(np.abs(matched[:, :, :2]).max()) < 6 * stationary_std(0.05, 2.0)
    # Dead reckoning's error grows with the distance travelled, past any bound.
    assert rms(reckoned, 500.0) > 1.5 * rms(reckoned, 50.0)
    assert rms(reckoned, 500.0) > 10 * rms(matched, 500.0)


# --------------------------------------------------------------------------- the simulator


def test_the_stream_is_the_first_child_of_the_seed_and_exists_only_with_the_mode(
    tmp_path: Path,
) -> None:
    plain = _simulation(build_setup(_dir(tmp_path / "a"), localization="dead_reckoning"), 11)
    matched = _simulation(build_setup(_dir(tmp_path / "b"), localization="scan_matching"), 11)
    try:
        assert plain.fleet.match_rng is None
        assert plain.robots[0].scan_matching is None
        assert matched.robots[0].scan_matching == (0.0125, 0.004375, 32.0)  # the defaults
        assert matched.robots[0].perfect is False
        rng = matched.fleet.match_rng
        assert rng is not None
        child = np.random.default_rng(np.random.SeedSequence(11).spawn(1)[0])
        assert rng.standard_normal(5).tolist() == child.standard_normal(5).tolist()
        assert (
            scan_matching_rng(11).standard_normal(5).tolist()
            == (
                np.random.default_rng(np.random.SeedSequence(11).spawn(1)[0]).standard_normal(5)
            ).tolist()
        )
        # The run's own stream is the one it always was.
        assert matched.fleet.rng.standard_normal(3).tolist() == (
            np.random.default_rng(11).standard_normal(3).tolist()
        )
    finally:
        plain.world.close()
        matched.world.close()


def _occupied(logodds: npt.NDArray[np.float32]) -> set[tuple[int, int]]:
    rows, cols = np.nonzero(logodds > 0)
    return set(zip(rows.tolist(), cols.tolist(), strict=True))


def _first_scan_map(
    folder: Path, localization: str, error: tuple[float, float]
) -> set[tuple[int, int]]:
    """Occupied cells of the map of a robot at (5, 5) after its first scan, its scan-matching
    error set to ``error`` (dx, dy) beforehand and kept (no drift, a correction time of
    years)."""
    block = {
        "drift_std_m_per_sqrt_s": 0.0,
        "drift_std_rad_per_sqrt_s": 0.0,
        "correction_time_s": 1e8,
    }
    setup = build_setup(
        folder,
        starts=((5.0, 5.0),),
        localization=localization,
        scan_matching=block if localization == "scan_matching" else None,
    )
    sim = _simulation(setup)
    try:
        r = sim.robots[0]
        r.match_error = (error[0], error[1], 0.0)
        r.ex, r.ey = r.x + error[0], r.y + error[1]
        sim.step()  # scans and maps at the estimate, then moves
        sim.step()
        assert (r.ex - r.x, r.ey - r.y) == pytest.approx(error, abs=1e-8)
        return _occupied(r.logodds)
    finally:
        sim.world.close()


def test_a_robot_maps_at_its_estimate_so_its_walls_are_offset_by_the_error(
    tmp_path: Path,
) -> None:
    setup = build_setup(_dir(tmp_path / "truth"))
    truth = _simulation(setup)
    walls = _occupied(np.where(truth.world.grid.trinary() == OCCUPIED, 1.0, 0.0))
    truth.world.close()

    def on_walls(cells: set[tuple[int, int]], d_row: int, d_col: int) -> float:
        return sum((r - d_row, c - d_col) in walls for r, c in cells) / len(cells)

    # 0.6 m right and 0.4 m down: 3 columns and -2 rows of 0.2 m.
    shifted = _first_scan_map(_dir(tmp_path / "sm"), "scan_matching", (0.6, -0.4))
    assert len(shifted) > 50
    assert on_walls(shifted, -2, 3) > 0.9
    assert on_walls(shifted, 0, 0) < 0.2
    # The same robot without an error maps the walls where they are.
    exact = _first_scan_map(_dir(tmp_path / "none"), "scan_matching", (0.0, 0.0))
    assert on_walls(exact, 0, 0) > 0.9
    assert exact == _first_scan_map(_dir(tmp_path / "perfect"), "perfect", (0.0, 0.0))


def _run(folder: Path, seed: int, **kwargs: Any) -> RunLog:
    setup = build_setup(folder, starts=((1.0, 1.0), (1.0, 3.0)), timeout_s=12.0, **kwargs)
    return _simulation(setup, seed).run()


def _arrays(log: RunLog) -> list[FloatArray]:
    out: list[FloatArray] = []
    for rid in log.meta.robots:
        for source in ("ground_truth", "estimate"):
            tr = log.trajectories[rid][source]
            out += [tr.t_s, tr.xy_m, tr.yaw_rad]
    for snap in log.maps:
        out += [np.asarray(snap.grid.data), np.asarray(snap.first_known_s)]
    return out


def test_the_runlog_records_the_estimate_and_same_seed_gives_the_same_run(
    tmp_path: Path,
) -> None:
    # A large error (0.3 m per axis, 0.1 rad) so that it shows in 12 s.
    block = {"drift_std_m_per_sqrt_s": 0.3, "drift_std_rad_per_sqrt_s": 0.1}
    first = _run(_dir(tmp_path / "a"), 5, localization="scan_matching", scan_matching=block)
    again = _run(_dir(tmp_path / "b"), 5, localization="scan_matching", scan_matching=block)
    other = _run(_dir(tmp_path / "c"), 6, localization="scan_matching", scan_matching=block)
    for a, b in zip(_arrays(first), _arrays(again), strict=True):
        assert np.array_equal(a, b, equal_nan=True)
    gt = first.trajectories["robot_0"]["ground_truth"]
    est = first.trajectories["robot_0"]["estimate"]
    assert est.source == "estimate"
    d = est.xy_m - gt.xy_m
    assert d[0].tolist() == [0.0, 0.0]  # no error at the start
    # Within a few stationary deviations (0.3 m per axis), and not zero.
    assert 0.02 < float(np.sqrt((d[10:] ** 2).mean())) < 4 * 0.3
    assert float(np.abs(np.angle(np.exp(1j * (est.yaw_rad - gt.yaw_rad)))).max()) < 5 * 0.1
    other_est = other.trajectories["robot_0"]["estimate"]
    assert not np.array_equal(
        other_est.xy_m - other.trajectories["robot_0"]["ground_truth"].xy_m, d
    )


def test_zero_drift_is_perfect_localisation_bit_for_bit(tmp_path: Path) -> None:
    # The errors' stream is apart from the run's: drawing from it changes no other number.
    block = {"drift_std_m_per_sqrt_s": 0.0, "drift_std_rad_per_sqrt_s": 0.0}
    noise = {"range_noise_std_m": 0.02, "position_std_m": 0.05, "rotation_std_rad": 0.05}
    matched = _run(
        _dir(tmp_path / "a"), 9, localization="scan_matching", scan_matching=block, **noise
    )
    perfect = _run(_dir(tmp_path / "b"), 9, localization="perfect", **noise)
    for a, b in zip(_arrays(matched), _arrays(perfect), strict=True):
        assert np.array_equal(a, b, equal_nan=True)
    assert [e.kind for e in matched.events] == [e.kind for e in perfect.events]


#: Poses after 20 s of a dead-reckoning run of two robots (seed 7), taken on the tree before
#: the scan-matching mode existed: the mode leaves the run's random draws as they were.
DEAD_RECKONING_BEFORE = {
    "robot_0": (
        (2.2340622487612123, 3.3858223104381833, 0.1820415156493272),
        (2.6433071953827714, 3.068604244990663, 0.06572969300731858),
        2192,
    ),
    "robot_1": (
        (0.8397117903182691, 6.661692130338725, 1.5552984597058384),
        (0.9566754757162379, 6.551332060108111, 1.6491322818574052),
        2191,
    ),
}


def test_a_dead_reckoning_run_draws_what_it_drew_before_the_mode(tmp_path: Path) -> None:
    setup = build_setup(
        tmp_path, starts=((1.0, 1.0), (1.0, 3.0)), localization="dead_reckoning",
        position_std_m=0.05, rotation_std_rad=0.05, range_noise_std_m=0.01, timeout_s=30.0,
    )  # fmt: skip
    sim = _simulation(setup, 7)
    try:
        while sim.t < 20.0 and not sim.step():
            pass
    finally:
        sim.world.close()
    assert sim.fleet.match_rng is None
    for r in sim.robots:
        true, est, known = DEAD_RECKONING_BEFORE[r.rid]
        assert (r.x, r.y, r.yaw) == pytest.approx(true, abs=1e-9)
        assert (r.ex, r.ey, r.eyaw) == pytest.approx(est, abs=1e-9)
        assert r.known_e == known
