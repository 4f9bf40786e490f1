"""score_run against a real setup and ground truth (geometry rasterised from a file)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from scoring_world import SQUARE, box_run, known_rows, traj, write_box

from mrscore.errors import ScoringError, SpecError, SpecVersionError
from mrscore.maps.grid import OccupancyGrid
from mrscore.runlog.io import read_runlog, write_runlog
from mrscore.runlog.model import MERGED, InMemoryMaps, MapSnapshot, RunLog
from mrscore.scoring.score import read_scorecard, score_run, write_scorecard
from mrscore.spec.scorecard import PAPER_METRICS
from mrscore.spec.setup import Setup


@pytest.fixture
def setup(tmp_path: Path) -> Setup:
    return write_box(tmp_path / "box")


def test_the_box_run_by_hand(setup: Setup) -> None:
    card = score_run(box_run(setup), setup)
    m = card.metrics
    assert list(m)[:5] == list(PAPER_METRICS)
    assert card.status == "success"
    assert (card.run_id, card.setup_id, card.seed, card.run_index) == ("box-0", "test/box-v1", 3, 0)
    assert card.algorithm["explorer"] == "nearest_frontier"
    # 12 of 16 cells: robot_1 at 5 s, robot_0 at 6 s; t0 = 1 s.
    assert m["exploration_time"].value == pytest.approx(4.0)
    assert m["exploration_cost"].value == pytest.approx(4.0)
    assert m["exploration_cost"].provenance["pose_source"] == "mixed"
    assert m["exploration_cost"].provenance["pose_sources"] == {
        "robot_0": "ground_truth",
        "robot_1": "estimate",
    }
    # Every metric is taken at t_end = 5 s: robot_0's map is then its 4 s snapshot (8 cells;
    # its 6 s one comes after the end), so the end map is robot_1's: 12 cells, one wrong.
    assert card.run_end is not None
    assert (card.run_end.t_end_s, card.run_end.rule) == (5.0, "target reached")
    assert card.run_end.ignored_snapshots == 1 and card.run_end.ignored_s == 1.0
    assert m["map_completeness"].value == pytest.approx(12 / 16)
    assert m["map_completeness"].provenance["end_map"] == "robot_1"
    assert m["map_quality"].value == pytest.approx(11 / 16)
    assert m["exploration_efficiency"].value == pytest.approx(12 / 4)
    assert m["map_completeness"].params == {"area_basis": "explorable", "resolution_m": 1.0}
    assert m["collisions"].value == 1
    assert card.coverage_curve[0] == (0.0, 0.0)
    assert card.coverage_curve[-1] == (4.0, 0.75)  # t_end - t0


def test_other_resolution_and_offset_give_the_same_scores(setup: Setup) -> None:
    run = box_run(setup)
    fine = [
        MapSnapshot(
            s.t_s,
            s.robot,
            OccupancyGrid(np.kron(s.grid.data, np.ones((4, 4), np.int8)).astype(np.int8), 0.25),
        )
        for s in run.maps
    ]
    pad = [
        # Two unknown columns on the left, origin moved 2 cells west: same world content.
        MapSnapshot(
            s.t_s,
            s.robot,
            OccupancyGrid(
                np.pad(s.grid.data, ((0, 0), (2, 0)), constant_values=-1), 1.0, (-2.0, 0.0, 0.0)
            ),
        )
        for s in run.maps
    ]
    base = score_run(run, setup).metrics
    for snaps in (fine, pad):
        other = score_run(
            RunLog(run.meta, run.trajectories, InMemoryMaps(snaps), run.events), setup
        ).metrics
        for key in PAPER_METRICS:
            assert other[key].value == pytest.approx(base[key].value), key


def test_scoring_from_disk_equals_scoring_in_memory(setup: Setup, tmp_path: Path) -> None:
    run = box_run(setup)
    back = read_runlog(write_runlog(run, tmp_path / "run"))
    a, b = score_run(run, setup), score_run(back, setup)
    assert a.model_dump(exclude={"software"}) == b.model_dump(exclude={"software"})


def test_free_area_basis(setup: Setup) -> None:
    card = score_run(box_run(setup), setup, area_basis="free")
    assert card.metrics["explorable_area"].value == pytest.approx(4.0)
    assert card.metrics["map_completeness"].value == pytest.approx(1.0)
    assert card.metrics["map_completeness"].params["area_basis"] == "free"
    with pytest.raises(
        ScoringError, match="area_basis = 'walls': unknown area basis; use 'explorable' or 'free'"
    ):
        score_run(box_run(setup), setup, area_basis="walls")


def test_censored_run_fails(tmp_path: Path) -> None:
    setup = write_box(tmp_path / "box", target_explored_fraction=0.99, timeout_s=50.0)
    card = score_run(box_run(setup), setup)
    assert card.status == "failed"
    assert card.metrics["exploration_time"].value == 50.0
    assert card.metrics["exploration_time"].provenance["censored"] is True


def test_a_changed_setup_is_refused_unless_the_run_is_foreign(setup: Setup) -> None:
    run = box_run(setup, setup_hash="0" * 64)
    with pytest.raises(
        ScoringError,
        match=r"run 'box-0': setup_hash = '0{64}': differs from the hash of setup 'test/box-v1'",
    ) as exc:
        score_run(run, setup)
    assert "\n" not in str(exc.value)
    foreign = box_run(setup, setup_hash="0" * 64, setup_id="their/lab-v1", status="foreign")
    card = score_run(foreign, setup)
    assert card.setup_hash != "0" * 64 and card.setup_id == "test/box-v1"
    with pytest.raises(
        ScoringError, match="setup_id = 'their/lab-v1': the run was made for another setup"
    ):
        score_run(box_run(setup, setup_id="their/lab-v1"), setup)


def test_a_robot_without_trajectory(setup: Setup) -> None:
    run = box_run(setup)
    del run.trajectories["robot_1"]
    with pytest.raises(
        ScoringError,
        match="trajectories = 'robot_1': this robot has no trajectory while others have",
    ):
        score_run(run, setup)


def test_no_maps_empty_maps_and_maps_outside(setup: Setup) -> None:
    run = box_run(setup)
    with pytest.raises(ScoringError, match="the run has neither a map snapshot nor a trajectory"):
        score_run(RunLog(run.meta, {}, InMemoryMaps(), []), setup)
    # A map with no known cell, or one lying wholly beyond G, is scored by the definitions:
    # M = 0, and every known cell beyond G's extent is an error.
    empty = InMemoryMaps(
        [MapSnapshot(1.0, MERGED, OccupancyGrid(np.full((4, 4), -1, np.int8), 1.0))]
    )
    card = score_run(RunLog(run.meta, run.trajectories, empty, []), setup)
    assert card.metrics["map_completeness"].value == 0.0
    assert card.metrics["map_quality"].value == 0.0
    away = InMemoryMaps(
        [MapSnapshot(1.0, MERGED, OccupancyGrid(np.zeros((4, 4), np.int8), 1.0, (40.0, 40.0, 0.0)))]
    )
    card = score_run(RunLog(run.meta, run.trajectories, away, []), setup)
    assert card.metrics["map_error"].value == 16
    assert card.metrics["map_error"].provenance["outside_cells"] == 16
    assert card.metrics["map_quality"].value == pytest.approx(-16 / 16)
    late = InMemoryMaps([MapSnapshot(200.0, MERGED, known_rows(4))])
    with pytest.raises(ScoringError, match=r"no map snapshot lies at or before the end of the run"):
        score_run(RunLog(run.meta, run.trajectories, late, []), setup)


def test_trajectories_without_a_map_give_the_cost_and_null_map_metrics(setup: Setup) -> None:
    run = box_run(setup)
    card = score_run(RunLog(run.meta, run.trajectories, InMemoryMaps(), []), setup)
    assert card.status == "unknown"
    # No map, so no reach: t_end is the log's end (6 s, before t0 + timeout = 101 s); robot_0
    # walks its 4 m square between t0 = 1 s and 5 s, robot_1 does not move.
    assert card.run_end is not None and card.run_end.rule == "log end"
    assert card.metrics["exploration_cost"].value == pytest.approx(4.0)
    assert card.metrics["robot_distance/robot_0"].value == pytest.approx(4.0)
    assert card.metrics["robot_distance/robot_1"].value == 0.0
    for name in ("exploration_time", "exploration_efficiency", "map_completeness", "map_quality"):
        assert card.metrics[name].value is None
        assert card.metrics[name].reason == "the run has no map"


def test_robots_that_go_on_after_the_target_cost_nothing_more(setup: Setup) -> None:
    # robot_0 keeps walking and robot_1 keeps mapping after the target is reached at 5 s; a
    # later, better map and the extra path must not count (hand count: the box run).
    run = box_run(setup)
    run.trajectories["robot_0"]["ground_truth"] = traj(
        [0, 1, 2, 3, 4, 5, 6, 7], [*SQUARE, (2.5, 1.5), (2.5, 2.5)]
    )
    run.maps.add(MapSnapshot(7.0, "robot_1", known_rows(4)))
    card = score_run(run, setup)
    assert card.metrics["exploration_time"].value == pytest.approx(4.0)
    assert card.metrics["exploration_cost"].value == pytest.approx(4.0)
    assert card.metrics["map_completeness"].value == pytest.approx(12 / 16)
    assert card.metrics["map_quality"].value == pytest.approx(11 / 16)
    assert card.metrics["exploration_efficiency"].value == pytest.approx(12 / 4)
    assert card.run_end is not None
    assert card.run_end.ignored_snapshots == 2 and card.run_end.ignored_poses == 3


def test_a_failed_run_is_scored_at_the_timeout(tmp_path: Path) -> None:
    # Timeout 3 s after t0 = 1 s: the run stops at 4 s. robot_0 has then walked 3 m (the
    # square's first three sides), and its map at 4 s knows rows 0..1 (8 cells); robot_1's
    # 12-cell map at 5 s and the rest of the path are after the end.
    setup = write_box(tmp_path / "short", timeout_s=3.0)
    card = score_run(box_run(setup), setup)
    assert card.status == "failed"
    assert card.run_end is not None
    assert (card.run_end.t_end_s, card.run_end.rule) == (4.0, "timeout")
    assert card.metrics["exploration_time"].value == 3.0
    assert card.metrics["exploration_time"].provenance["censored"] is True
    assert card.metrics["exploration_cost"].value == pytest.approx(3.0)
    assert card.metrics["map_completeness"].value == pytest.approx(8 / 16)
    assert card.metrics["map_quality"].value == pytest.approx(8 / 16)


def test_a_lone_final_map_without_time(setup: Setup) -> None:
    run = box_run(setup, status="foreign", notes={"map_time_known": False})
    maps = InMemoryMaps([MapSnapshot(0.0, MERGED, known_rows(4))])
    card = score_run(RunLog(run.meta, {}, maps, []), setup)
    assert card.metrics["exploration_time"].value is None
    assert (
        card.metrics["exploration_time"].reason
        == "the input has no map history (a single final map)"
    )
    assert card.metrics["map_completeness"].value == 1.0
    assert card.status == "success"
    assert card.coverage_curve == ()


def test_estimates_are_used_when_there_is_no_ground_truth(setup: Setup) -> None:
    run = box_run(setup)
    run.trajectories["robot_0"] = {
        "estimate": traj([0, 1, 2, 3, 4, 5], [(1.5, 1.5)] * 2 + [(3.5, 1.5)] * 4, "estimate")
    }
    card = score_run(run, setup)
    assert card.metrics["exploration_cost"].value == pytest.approx(2.0)
    assert card.metrics["exploration_cost"].provenance["pose_source"] == "estimate"


def test_scorecard_file_round_trip(setup: Setup, tmp_path: Path) -> None:
    card = score_run(box_run(setup), setup)
    path = write_scorecard(card, tmp_path / "cards" / "scorecard.json")
    assert [p.name for p in path.parent.iterdir()] == ["scorecard.json"]
    assert read_scorecard(path) == card
    doc = json.loads(path.read_text())
    doc["spec_version"] = 9
    path.write_text(json.dumps(doc))
    with pytest.raises(SpecVersionError, match="newer format"):
        read_scorecard(path)
    with pytest.raises(SpecError, match="does not exist"):
        read_scorecard(tmp_path / "missing.json")
    bad = card.model_copy(
        update={
            "metrics": {
                **card.metrics,
                "map_quality": card.metrics["map_quality"].model_copy(
                    update={"value": float("nan")}
                ),
            }
        }
    )
    with pytest.raises(ScoringError, match=r"metrics\.map_quality\.value = nan: is not finite"):
        write_scorecard(bad, tmp_path / "bad.json")
    assert not (tmp_path / "bad.json").exists()


def test_quality_at_other_resolutions(setup: Setup) -> None:
    card = score_run(box_run(setup), setup, quality_resolutions_m=(0.5,))
    # At 0.5 m, E is the 6 x 6 block inside the outer ring of cells; the end map (known for
    # y < 3 m) covers its rows 1..5: 30 of 36 cells, all of them right.
    completeness = card.metrics["map_completeness@0.5m"]
    assert completeness.value == pytest.approx(30 / 36)
    assert completeness.params["resolution_m"] == 0.5
    # The end map (robot_1's at t_end) has room cell (1, 1) wrong: 4 cells of 0.5 m.
    assert card.metrics["map_quality@0.5m"].value == pytest.approx(26 / 36)
    assert card.metrics["map_quality"].params["resolution_m"] == 1.0
    with pytest.raises(ScoringError, match=r"quality_resolutions_m = -1\.0: must be a positive"):
        score_run(box_run(setup), setup, quality_resolutions_m=(-1.0,))


def test_bad_tolerance_and_a_start_inside_a_wall(setup: Setup, tmp_path: Path) -> None:
    with pytest.raises(ScoringError, match="tolerance_cells = -1: must be >= 0"):
        score_run(box_run(setup), setup, tolerance_cells=-1)
    walled = write_box(tmp_path / "walled")
    body = walled.model_dump()
    body["fleet"]["start"] = {"kind": "explicit", "poses": [{"x_m": 0.5, "y_m": 0.5}] * 2}
    inside_wall = Setup.model_validate(body).with_base_dir(walled.base_dir)
    with pytest.raises(
        ScoringError, match="the explorable region is empty: no start pose lies on free"
    ):
        score_run(box_run(inside_wall), inside_wall)
