"""Ingestion of foreign logs into a RunLog, and scoring it."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from bag_factory import two_robot_scene, write_bag
from map_setup import write_map_setup

from mrscore.adapters.ingest import IngestOptions, ingest
from mrscore.adapters.map_server import write_map
from mrscore.adapters.profile import load_profile
from mrscore.adapters.trajectory_files import write_tum
from mrscore.errors import AdapterError
from mrscore.maps.grid import OccupancyGrid
from mrscore.runlog.model import MERGED
from mrscore.spec.loader import load_setup
from mrscore.trajectories.trajectory import Trajectory


@pytest.fixture()
def setup_file(tmp_path: Path) -> Path:
    gt = np.zeros((6, 8), np.int8)
    gt[0, :] = 100
    return write_map_setup(
        tmp_path,
        "test/strip-v1",
        OccupancyGrid(gt, 0.5, (-0.5, 0.0, 0.0)),
        [(0.25, 1.25), (0.25, 1.75)],
        {"scoring_resolution_m": 0.5, "sampling_rate_hz": 5},
    )


def test_bag_to_runlog(tmp_path: Path, setup_file: Path) -> None:
    setup = load_setup(setup_file)
    bag = write_bag(tmp_path / "run.bag", two_robot_scene(), "ros1")
    run = ingest(setup, bags=[bag], profile=load_profile("explore_lite_multirobot_map_merge"))
    meta = run.meta
    assert meta.status == "foreign"
    assert meta.setup_id == "test/strip-v1" and len(meta.setup_hash) == 64
    assert meta.robots == ("robot_1", "robot_2")
    assert meta.clock == "header"
    assert meta.notes["time_origin_s"] == pytest.approx(1_700_000_000.0)
    assert meta.notes["profile"] == "explore_lite_multirobot_map_merge"
    assert "map_time_known" not in meta.notes  # bag maps carry their times
    assert set(run.maps.robots()) == {"robot_1", "robot_2", MERGED}
    assert set(run.trajectories["robot_1"]) == {"estimate"}
    assert meta.start_time_s == pytest.approx(-0.25, abs=1e-3)


@pytest.mark.filterwarnings("ignore:.*bag read with profile")
def test_bag_run_is_scored(tmp_path: Path, setup_file: Path) -> None:
    from mrscore.scoring.score import score_run

    setup = load_setup(setup_file)
    bag = write_bag(tmp_path / "run_mcap", two_robot_scene(), "mcap")
    run = ingest(setup, bags=[bag], profile=load_profile("explore_lite_multirobot_map_merge"))
    card = score_run(run, setup)
    # robots drive 2 m each. The merged map (6 x 8 cells of 0.5 m from (0, 0)) misses the
    # ground truth's first column (x in [-0.5, 0)) and its last column lies beyond x = 3.5:
    # 42 of 48 cells known, 6 known cells outside the ground truth count as errors.
    m = card.metrics
    assert m["exploration_cost"].value == pytest.approx(4.0, abs=1e-6)
    assert m["map_completeness"].value == pytest.approx(42 / 48)
    assert m["map_error"].value == 6
    assert m["map_quality"].value == pytest.approx((42 - 6) / 48)
    assert m["exploration_time"].provenance["coverage_source"] == "robots"


def test_files_folder_with_the_generic_profile(tmp_path: Path, setup_file: Path) -> None:
    setup = load_setup(setup_file)
    logs = tmp_path / "logs"
    (logs / "poses").mkdir(parents=True)
    (logs / "maps").mkdir()
    for k in (1, 2):
        t = 1_600_000_000.0 + np.arange(5.0)
        xy = np.column_stack([np.arange(5.0) * 0.5, np.full(5, float(k))])
        write_tum(Trajectory(t, xy, np.zeros(5)), logs / "poses" / f"robot_{k}.tum")
        grid = np.zeros((6, 8), np.int8)
        grid[0, :] = 100
        write_map(OccupancyGrid(grid, 0.5, (-0.5, 0.0, 0.0)), logs / "maps" / f"robot_{k}.yaml")
    run = ingest(setup, files_dir=logs, profile=load_profile("generic"))
    assert run.meta.robots == ("robot_1", "robot_2")
    assert run.meta.clock == "file"
    assert run.meta.notes["map_time_known"] is False
    assert run.meta.notes["time_origin_s"] == 1_600_000_000.0
    tr = run.trajectories["robot_2"]["ground_truth"]  # generic: files are ground truth
    np.testing.assert_array_equal(tr.t_s, np.arange(5.0))
    # maps without time sit at the last trajectory stamp
    assert run.maps.times("robot_1") == [4.0]


def test_auto_alignment_of_a_moved_map(tmp_path: Path, setup_file: Path) -> None:
    setup = load_setup(setup_file)
    grid = np.zeros((6, 8), np.int8)
    grid[0, :] = 100
    grid[2:5, 3] = 100
    gt = grid.copy()
    write_map(OccupancyGrid(gt, 0.5, (-0.5, 0.0, 0.0)), tmp_path / "gt.yaml")
    # the same map in a frame shifted by (+3, -2) and turned by 180 degrees
    moved = np.ascontiguousarray(grid[::-1, ::-1])
    write_map(OccupancyGrid(moved, 0.5, (3.0, -2.0, 0.0)), tmp_path / "m.yaml")
    run = ingest(setup, maps=[tmp_path / "m.yaml"], options=IngestOptions(align="auto"))
    est = run.meta.notes["alignment"]["estimates"][MERGED]
    assert abs(math.remainder(est["yaw_rad"] - math.pi, 2 * math.pi)) < math.radians(1)
    assert est["residual_m"] < 0.05 and est["inlier_fraction"] == 1.0
    snap = run.maps.snapshot(MERGED, 0)
    rows, cols = np.nonzero(snap.grid.data == 100)
    xs, ys = snap.grid.grid_to_world((cols + 0.5) * 0.5, (rows + 0.5) * 0.5)
    g = OccupancyGrid(gt, 0.5, (-0.5, 0.0, 0.0))
    r, c = g.world_to_cell(xs, ys)
    assert bool((gt[r, c] == 100).all())


def test_frame_transform_of_the_profile(tmp_path: Path, setup_file: Path) -> None:
    setup = load_setup(setup_file)
    prof = tmp_path / "p.yaml"
    prof.write_text(
        "kind: adapter_profile\nspec_version: 1\nname: shifted\ndescription: d\nstack: s\n"
        "files: {trajectories: ['{robot}.tum']}\n"
        "frame_transform: {x_m: 1.0, y_m: 2.0, yaw_rad: 0.0}\n"
    )
    write_tum(Trajectory(np.arange(3.0), np.zeros((3, 2)), np.zeros(3)), tmp_path / "robot_0.tum")
    run = ingest(setup, files_dir=tmp_path, profile=load_profile(prof))
    np.testing.assert_allclose(run.trajectories["robot_0"]["ground_truth"].xy_m[0], [1.0, 2.0])
    assert run.meta.notes["frame_transform"] == "profile"
    assert run.meta.notes["fleet_size_mismatch"] == {"found": 1, "setup": 2}


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({}, "nothing to score"),
        ({"bags": ["x.bag"]}, "bags and folders are read through an adapter profile"),
        ({"profile": "mrscore_sim", "maps": ["m.yaml"]}, "describes mrscore RunLogs"),
        ({"maps": ["a.yaml", "b.yaml"]}, "a second map for 'merged'"),
        ({"maps": ["m.yaml"], "align": (1.0, math.nan, 0.0)}, "three finite numbers"),
        ({"maps": ["m.yaml"], "align": "guess"}, "use none, auto or X,Y,YAW"),
    ],
)
def test_ingest_errors(
    tmp_path: Path, setup_file: Path, kwargs: dict[str, object], message: str
) -> None:
    setup = load_setup(setup_file)
    if kwargs.get("profile") == "mrscore_sim":
        kwargs["profile"] = load_profile("mrscore_sim")
    if "align" in kwargs:
        kwargs["options"] = IngestOptions(align=kwargs.pop("align"))  # type: ignore[arg-type]
    with pytest.raises(AdapterError, match=message):
        ingest(setup, **kwargs)  # type: ignore[arg-type]


def test_same_robot_twice(tmp_path: Path, setup_file: Path) -> None:
    setup = load_setup(setup_file)
    path = tmp_path / "robot_0.tum"
    write_tum(Trajectory(np.arange(3.0), np.zeros((3, 2)), np.zeros(3)), path)
    with pytest.raises(AdapterError, match="robot 'robot_0' already has estimate poses"):
        ingest(setup, trajectories=[(None, path), ("robot_0", path)])


def test_a_pose_jump_in_a_bag_is_a_warning_and_a_note(tmp_path: Path, setup_file: Path) -> None:
    from bag_factory import RECORD_START_NS, Scene, odom_msg

    from mrscore.adapters.trajectory_files import AdapterWarning

    # robot_1 at 10 Hz along x at 0.5 m/s, but the pose at t = 100.3 s is at x = 1e300
    scene = Scene()
    for i in range(6):
        x = 1e300 if i == 3 else 0.05 * i
        scene.add(
            "/robot_1/odom",
            "nav_msgs/msg/Odometry",
            RECORD_START_NS + i * 10**8,
            odom_msg(x, 1.25, 0.0, 100.0 + 0.1 * i, "robot_1/odom"),
        )
    bag = write_bag(tmp_path / "run.bag", scene, "ros1")
    setup = load_setup(setup_file)
    with pytest.warns(AdapterWarning) as record:
        run = ingest(setup, bags=[bag], profile=load_profile("generic"))
    (message,) = [str(w.message) for w in record]
    # the setup's robot drives 1 m/s: the bound is 10 m/s
    assert message.startswith(
        f"{bag}: robot 'robot_1' (estimate poses): 2 jumps, the first at t = 100.300000 s "
        "(0.300 s into the run) of 1e+300 m in 0.1 s"
    ), message
    assert "bound 10 m/s" in message
    jump = run.meta.notes["pose_jumps"]["robot_1"]["estimate"]
    assert jump["count"] == 2
    assert jump["t_s"] == pytest.approx(0.3, abs=1e-6)


def test_find_jumps_by_hand() -> None:
    from mrscore.trajectories.jumps import find_jumps

    # steps: 1 m in 1 s, 30 m in 1 s, 0.5 m in 0.001 s, 2 m in 0.01 s
    t = np.array([0.0, 1.0, 2.0, 2.001, 2.011])
    x = np.array([0.0, 1.0, 31.0, 31.5, 33.5])
    tr = Trajectory(t, np.column_stack([x, np.zeros(5)]), np.zeros(5))
    # bound 10 m/s, tolerance 1 m: 30 m in 1 s and 2 m in 0.01 s are jumps, the 0.5 m is not
    j = find_jumps(tr, 10.0, 1.0)
    assert (j.count, j.first, j.length_m, j.dt_s) == (2, 2, 30.0, 1.0)
    assert j.speed_m_s == 30.0
    assert find_jumps(tr, 300.0, 1.0).count == 0
    assert find_jumps(Trajectory(t[:1], np.zeros((1, 2)), np.zeros(1)), 1.0, 0.0).count == 0
