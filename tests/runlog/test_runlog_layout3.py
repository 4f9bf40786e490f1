"""RunLog layout 3: poses as whole millimetres and microradians plus what the step leaves.

Every RunLog reads back bit for bit and scores the same. The simulator records poses at that
precision (the rest is zero, the file small); what recording at that precision does to the
scores of a run recorded in float64 is measured on an older RunLog: the exploration cost moves
by less than a millimetre per metre, and nothing else moves.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
import pytest
from test_runlog_layout2 import EXAMPLE_SETUP, OLD_RUN, card_json, content, short

from mrscore.errors import SpecError
from mrscore.runlog import io as runlog_io
from mrscore.runlog.io import RunLogWriter, read_runlog, write_runlog
from mrscore.runlog.model import InMemoryMaps, RunLog
from mrscore.scoring.score import read_scorecard, score_run
from mrscore.setups.registry import default_registry
from mrscore.spec.loader import load_setup
from mrscore.spec.runlog import RunMeta
from mrscore.trajectories.trajectory import Trajectory, join_steps, split_steps


def test_a_simulated_run_is_recorded_at_stored_precision_and_reads_back_bit_for_bit(
    tmp_path: Path,
) -> None:
    from mrscore.sim import simulate

    setup = short(default_registry().get("paper2015-testbed/loop-n2-v1"), 20.0)
    log = simulate(setup, explorer="nearest_frontier", merger="greedy", seed=2015, run_index=0)
    for by_source in log.trajectories.values():
        for tr in by_source.values():
            again = tr.at_stored_precision()
            assert tr.xy_m.tobytes() == again.xy_m.tobytes()
            assert tr.yaw_rad.tobytes() == again.yaw_rad.tobytes()
    out = write_runlog(log, tmp_path / "run")
    assert sorted(p.name for p in out.iterdir()) == sorted(runlog_io.LAYOUT_FILES[3])
    back = read_runlog(out)
    assert back.meta.layout_version == 3
    assert list(content(back)) == list(content(log))
    assert card_json(score_run(back, setup)) == card_json(score_run(log, setup))
    # The testbed's robots localise by scan matching: truth and estimate stored apart.
    table = pq.read_table(out / "trajectories.parquet")
    assert set(table["source"].to_pylist()) == {"ground_truth", "estimate"}
    assert table.schema.field("x_mm").type == pa.int64()
    column = pq.ParquetFile(out / "trajectories.parquet").metadata.row_group(0).column(3)
    assert column.path_in_schema == "x_mm"
    assert "DELTA_BINARY_PACKED" in column.encodings
    # Recorded at stored precision: the steps hold every pose, the rests are zero.
    for rest in ("x_rest_m", "y_rest_m", "yaw_rest_rad"):
        assert not table[rest].to_numpy().any()


def test_an_older_runlog_rewritten_in_layout3_reads_back_bit_for_bit(tmp_path: Path) -> None:
    setup = short(load_setup(EXAMPLE_SETUP), 30.0)
    old = read_runlog(OLD_RUN)
    stored = read_scorecard(OLD_RUN / "scorecard.json")
    out = write_runlog(old, tmp_path / "new")
    new = read_runlog(out)
    assert new.meta.layout_version == 3
    assert list(content(new)) == list(content(old))
    assert card_json(score_run(new, setup)) == card_json(stored)
    # Its float64 poses are not at stored precision: the rests carry what the steps do not.
    rest = pq.read_table(out / "trajectories.parquet", columns=["x_rest_m"])["x_rest_m"]
    assert np.count_nonzero(rest.to_numpy()) > 0


def test_poses_at_stored_precision_move_only_the_distances_and_by_little() -> None:
    setup = short(load_setup(EXAMPLE_SETUP), 30.0)
    old = read_runlog(OLD_RUN)
    stored = read_scorecard(OLD_RUN / "scorecard.json")
    rounded = old.at_stored_precision()
    for robot, by_source in old.trajectories.items():
        for source, tr in by_source.items():
            got = rounded.trajectories[robot][source]
            assert np.abs(got.xy_m - tr.xy_m).max() <= 0.0005
            assert np.abs(got.yaw_rad - tr.yaw_rad).max() <= 0.5e-6
            assert got.t_s.tobytes() == tr.t_s.tobytes()
    card = score_run(rounded, setup)
    for name, mv in stored.metrics.items():
        value = card.metrics[name].value
        if name in {"exploration_cost", "exploration_efficiency"} or "distance" in name:
            # One rounding per pose, of either sign: below a millimetre per metre driven.
            assert value is not None and mv.value is not None
            assert math.isclose(value, mv.value, rel_tol=1e-3), name
            assert value != mv.value, name  # the rounding did reach the score
        else:
            assert value == mv.value, name


def test_steps_round_half_to_even_and_give_every_value_back_bit_for_bit() -> None:
    values = np.array([0.0005, 0.0015, -0.0005, 1.2344999, -7.25, 123456.789, -0.0, 1e-300])
    steps, rest = split_steps(values, 1000.0)
    assert steps.tolist() == [0, 2, 0, 1234, -7250, 123456789, 0, 0]
    assert join_steps(steps, rest, 1000.0).tobytes() == values.tobytes()
    rng = np.random.default_rng(3)
    many = np.concatenate([rng.uniform(-1e6, 1e6, 10_000), rng.uniform(-0.01, 0.01, 10_000)])
    for per_unit in (1000.0, 1e6):
        steps, rest = split_steps(many, per_unit)
        assert join_steps(steps, rest, per_unit).tobytes() == many.tobytes()
    # Values at stored precision leave no rest; -0 is stored as the step 0 and reads as +0.
    tr = Trajectory(
        np.zeros(3),
        np.array([[-1e-4, 2.0], [1.0015, -3.0], [7e-4, 0.0]]),
        np.array([-1e-9, 0.5, 3.1415926535]),
    ).at_stored_precision()
    assert math.copysign(1.0, tr.xy_m[0, 0]) == 1.0 and math.copysign(1.0, tr.yaw_rad[0]) == 1.0
    assert tr.xy_m.tolist() == [[0.0, 2.0], [1.002, -3.0], [0.001, 0.0]]
    assert not split_steps(tr.xy_m.ravel(), 1000.0)[1].any()
    assert not split_steps(tr.yaw_rad, 1e6)[1].any()
    with pytest.raises(
        ValueError, match=r"nan is not finite or too large to store in steps of 0.001"
    ):
        split_steps(np.array([1.0, np.nan]), 1000.0)
    with pytest.raises(ValueError, match=r"1e\+13 is not finite or too large"):
        split_steps(np.array([1e13]), 1000.0)


def meta() -> RunMeta:
    return RunMeta(run_id="r", setup_id="test/box-v1", setup_hash="ab" * 32, robots=("robot_0",))


def test_a_pose_that_cannot_be_stored_in_steps_fails_the_write_and_leaves_nothing(
    tmp_path: Path,
) -> None:
    with (
        pytest.raises(ValueError, match=r"y_m: inf is not finite"),
        RunLogWriter(tmp_path / "run", meta()) as w,
    ):
        w.add_pose("robot_0", "ground_truth", 0.0, 1.0, math.inf, 0.0)
    assert list(tmp_path.iterdir()) == []


def test_a_null_step_is_refused_as_a_non_finite_pose(tmp_path: Path) -> None:
    tr = Trajectory(np.array([0.0, 1.0]), np.array([[0.0, 0.0], [1.0, 0.5]]), np.zeros(2))
    log = RunLog(meta(), {"robot_0": {"ground_truth": tr}}, InMemoryMaps())
    out = write_runlog(log, tmp_path / "run")
    table = pq.read_table(out / "trajectories.parquet")
    k = table.schema.get_field_index("y_mm")
    table = table.set_column(k, "y_mm", pa.array([0, None], pa.int64()))
    pq.write_table(table, out / "trajectories.parquet")
    with pytest.raises(SpecError, match=r"robot_0/ground_truth: has non-finite poses") as exc:
        read_runlog(out)
    assert "\n" not in str(exc.value)


def test_layout3_columns_of_the_wrong_type_are_one_line(tmp_path: Path) -> None:
    tr = Trajectory(np.array([0.0]), np.zeros((1, 2)), np.zeros(1))
    out = write_runlog(
        RunLog(meta(), {"robot_0": {"ground_truth": tr}}, InMemoryMaps()), tmp_path / "r"
    )
    table = pq.read_table(out / "trajectories.parquet")
    k = table.schema.get_field_index("x_mm")
    table = table.set_column(k, "x_mm", pa.array([0.0], pa.float64()))
    pq.write_table(table, out / "trajectories.parquet")
    with pytest.raises(
        SpecError, match=r"trajectories\.parquet: x_mm = 'double': column has the wrong type"
    ):
        read_runlog(out)
