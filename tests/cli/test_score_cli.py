"""``mrscore score`` end to end: a small setup in tmp_path, a map_server map and TUM files
scored with hand-computed values; bad input gives one line and exit 1."""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

import numpy as np
import pytest
from map_setup import write_map_setup

from mrscore.adapters.map_server import write_map
from mrscore.cli import main
from mrscore.maps.grid import OccupancyGrid


def _room() -> np.ndarray:
    """10 x 10 cells of 1 m: a wall ring around 8 x 8 free cells."""
    d = np.zeros((10, 10), np.int8)
    d[0, :] = d[-1, :] = d[:, 0] = d[:, -1] = 100
    return d


@pytest.fixture()
def world(tmp_path: Path) -> Path:
    """The setup, its ground truth, an explored half map with 2 wrong cells, two TUM files.

    Hand-computed scores: the explorable region E is all 100 cells (64 free + the 36 wall
    cells around them), P = 100 m². The map knows columns 0-4 (50 cells, all in E), two of
    them wrongly occupied: completeness 50/100 = 0.5, quality (50 - 2)/100 = 0.48. robot_0
    drives 4 m and robot_1 3 m: cost 7 m, efficiency 50/7 m²/m. The map carries no time, so
    there is no exploration time.
    """
    write_map_setup(
        tmp_path,
        "test/room-v1",
        OccupancyGrid(_room(), 1.0, (0.0, 0.0, 0.0)),
        [(2.5, 2.5), (3.5, 2.5)],
        {"scoring_resolution_m": 1.0},
    )
    explored = _room()
    explored[:, 5:] = -1
    explored[4, 2] = explored[5, 2] = 100
    write_map(OccupancyGrid(explored, 1.0, (0.0, 0.0, 0.0)), tmp_path / "explored.yaml")
    (tmp_path / "robot_0.tum").write_text(
        "".join(f"{t} 2.5 {2.5 + t} 0 0 0 0 1\n" for t in range(5))
    )
    (tmp_path / "robot_1.tum").write_text(
        "".join(f"{t} {3.5 + t} 2.5 0 0 0 0 1\n" for t in range(4))
    )
    return tmp_path


def run_cli(
    args: list[str], monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> tuple[int, str, str]:
    monkeypatch.setattr(sys, "argv", ["mrscore", *args])
    code = 0
    try:
        main()
    except SystemExit as exc:
        code = int(exc.code or 0)
    out, err = capsys.readouterr()
    return code, out, err


def _base(world: Path) -> list[str]:
    return [
        "score",
        "--setup",
        str(world / "setup.yaml"),
        "--map",
        str(world / "explored.yaml"),
        "--trajectory",
        str(world / "robot_0.tum"),
        "--trajectory",
        f"robot_1={world / 'robot_1.tum'}",
    ]


def test_json_scores_match_hand_computed_values(
    world: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    code, out, err = run_cli([*_base(world), "--json"], monkeypatch, capsys)
    assert code == 0, err
    doc = json.loads(out)
    assert doc["setup_id"] == "test/room-v1"
    assert len(doc["setup_hash"]) == 64
    m = doc["metrics"]
    assert m["map_completeness"] == pytest.approx(0.5)
    assert m["map_quality"] == pytest.approx(0.48)
    assert m["exploration_cost"] == pytest.approx(7.0)
    assert m["exploration_efficiency"] == pytest.approx(50.0 / 7.0)
    assert m["exploration_time"] is None
    assert "exploration_time" in doc["reasons"]
    assert doc["map_time_known"] is False
    assert doc["robots"] == ["robot_0", "robot_1"]


def test_table_and_out_dir(
    world: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    out_dir = world / "result"
    code, out, err = run_cli([*_base(world), "--out", str(out_dir)], monkeypatch, capsys)
    assert code == 0, err
    for name in ("exploration_time", "exploration_cost", "map_quality", "m2/m"):
        assert name in out
    card = json.loads((out_dir / "scorecard.json").read_text())
    assert card["metrics"]["map_quality"]["value"] == pytest.approx(0.48)
    assert (out_dir / "runlog" / "runlog.json").is_file()
    # the RunLog written is scored to the same values
    code, out, err = run_cli(
        [
            "score",
            "--setup",
            str(world / "setup.yaml"),
            "--runlog",
            str(out_dir / "runlog"),
            "--json",
        ],
        monkeypatch,
        capsys,
    )
    assert code == 0, err
    assert json.loads(out)["metrics"]["map_quality"] == pytest.approx(0.48)


def test_given_alignment_moves_map_and_poses(
    world: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    # the same map written in a frame shifted by (-2, -1): --align 2,1,0 puts it back
    explored = _room()
    explored[:, 5:] = -1
    write_map(OccupancyGrid(explored, 1.0, (-2.0, -1.0, 0.0)), world / "shifted.yaml")
    args = [
        "score",
        "--setup",
        str(world / "setup.yaml"),
        "--map",
        str(world / "shifted.yaml"),
        "--align",
        "2,1,0",
        "--json",
    ]
    code, out, err = run_cli(args, monkeypatch, capsys)
    assert code == 0, err
    doc = json.loads(out)
    assert doc["metrics"]["map_quality"] == pytest.approx(0.5)
    assert doc["alignment"]["transform"]["x_m"] == 2.0


def _bad_tum(world: Path, text: str) -> list[str]:
    (world / "robot_0.tum").write_text(text)
    return _base(world)


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("0 2.5 2.5 0 0 0 0 1\n1 nan 2.5 0 0 0 0 1\n", r"robot_0\.tum:2: the pose has a NaN"),
        ("1 2.5 2.5 0 0 0 0 1\n0 2.5 3.5 0 0 0 0 1\n", r"robot_0\.tum:2: time stamp 0\.0 does not"),
        ("0 2.5 2.5 0 0 0 0\n", r"robot_0\.tum:1: a TUM line has 8 numbers .*, found 7"),
        ("", r"robot_0\.tum: holds no poses"),
    ],
)
def test_bad_trajectories_give_one_line_and_exit_1(
    world: Path,
    monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture[str],
    text: str,
    message: str,
) -> None:
    import re

    code, _out, err = run_cli(_bad_tum(world, text), monkeypatch, capsys)
    assert code == 1
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("mrscore: error: ")
    assert re.search(message, lines[0]), lines[0]


def test_allow_unsorted(
    world: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    args = _bad_tum(world, "".join(f"{t} 2.5 {2.5 + t} 0 0 0 0 1\n" for t in (4, 0, 1, 2, 3)))
    code, out, err = run_cli([*args, "--allow-unsorted", "--json"], monkeypatch, capsys)
    assert code == 0, err
    assert json.loads(out)["metrics"]["exploration_cost"] == pytest.approx(7.0)


def test_empty_map_gives_one_line(
    world: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    write_map(OccupancyGrid(np.full((10, 10), -1, np.int8), 1.0), world / "explored.yaml")
    code, _out, err = run_cli(_base(world), monkeypatch, capsys)
    assert code == 1
    assert len(err.strip().splitlines()) == 1
    assert "the final map has no known cell" in err


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (["--align", "1,2"], r"--align = '1,2': use none, auto or X,Y,YAW"),
        (["--clock", "wall"], r"--clock = 'wall': use header or record"),
        (["--profile", "nosuch"], r"profile = 'nosuch': no such profile"),
        (["--format", "gpx"], r"--format = 'gpx'"),
    ],
)
def test_bad_options(
    world: Path,
    monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture[str],
    extra: list[str],
    message: str,
) -> None:
    import re

    code, _out, err = run_cli([*_base(world), *extra], monkeypatch, capsys)
    assert code == 1
    assert len(err.strip().splitlines()) == 1
    assert re.search(message, err), err


def test_nothing_to_score(
    world: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    code, _out, err = run_cli(["score", "--setup", str(world / "setup.yaml")], monkeypatch, capsys)
    assert code == 1
    assert "nothing to score" in err


def test_bag_errors_through_the_cli(
    world: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    from rosbags.rosbag1 import Writer
    from rosbags.typesys import Stores, get_typestore

    ts = get_typestore(Stores.ROS1_NOETIC)
    bag = world / "run.bag"
    g = ts.types
    with Writer(bag) as writer:
        conn = writer.add_connection("/robot_0/odom", "nav_msgs/msg/Odometry", typestore=ts)
        for i in range(200):
            pose = g["geometry_msgs/msg/Pose"](
                position=g["geometry_msgs/msg/Point"](x=2.5 + 0.01 * i, y=2.5, z=0.0),
                orientation=g["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=0.0, w=1.0),
            )
            vec = g["geometry_msgs/msg/Vector3"](x=0.0, y=0.0, z=0.0)
            msg = g["nav_msgs/msg/Odometry"](
                header=g["std_msgs/msg/Header"](
                    seq=i, stamp=g["builtin_interfaces/msg/Time"](sec=i, nanosec=0), frame_id="odom"
                ),
                child_frame_id="base_link",
                pose=g["geometry_msgs/msg/PoseWithCovariance"](pose=pose, covariance=np.zeros(36)),
                twist=g["geometry_msgs/msg/TwistWithCovariance"](
                    twist=g["geometry_msgs/msg/Twist"](linear=vec, angular=vec),
                    covariance=np.zeros(36),
                ),
            )
            writer.write(conn, (i + 1) * 10**9, ts.serialize_ros1(msg, "nav_msgs/msg/Odometry"))
    base = [
        "score",
        "--setup",
        str(world / "setup.yaml"),
        "--bag",
        str(bag),
        "--map",
        str(world / "explored.yaml"),
    ]
    # a profile whose map topic is not in the bag: the topics that exist are listed
    code, out, err = run_cli([*base, "--profile", "explore_bench"], monkeypatch, capsys)
    assert code == 1 and len(err.strip().splitlines()) == 1
    assert "no topic matches '/{robot}/odom' (odometry poses) of profile 'explore_bench'" in err
    assert "the bag has: /robot_0/odom (nav_msgs/msg/Odometry)" in err
    # a good read: odometry as the estimate, the map file as the merged map
    code, out, err = run_cli([*base, "--profile", "generic", "--json"], monkeypatch, capsys)
    assert code == 0, err
    doc = json.loads(out)
    assert doc["clock"] == "header"
    assert doc["metrics"]["exploration_cost"] == pytest.approx(1.99)
    # truncated
    raw = bag.read_bytes()
    bag.write_bytes(raw[: len(raw) // 3])
    code, out, err = run_cli([*base, "--profile", "generic"], monkeypatch, capsys)
    assert code == 1 and len(err.strip().splitlines()) == 1
    assert "the bag cannot be read" in err
    # no profile
    code, out, err = run_cli(base, monkeypatch, capsys)
    assert code == 1 and "name one with --profile" in err


def test_auto_alignment_through_the_cli(
    world: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    # the full room seen from a frame turned by 90 degrees: --align auto finds it
    yaw = -math.pi / 2
    full = _room()
    full[3, 3:6] = 100  # an inner wall to break the room's symmetry
    full[3:7, 6] = 100
    write_map(OccupancyGrid(full, 1.0, (0.0, 0.0, 0.0)), world / "gt.yaml")
    # cell (row r, col c) of the map is cell (row c, col 9 - r) of the ground truth: a point
    # p of the map frame is at R(-90 deg) p + (0, 10) in the world
    rotated = np.rot90(full, k=-1).copy()
    write_map(OccupancyGrid(rotated, 1.0, (0.0, 0.0, 0.0)), world / "rot.yaml")
    args = [
        "score",
        "--setup",
        str(world / "setup.yaml"),
        "--map",
        str(world / "rot.yaml"),
        "--align",
        "auto",
        "--json",
    ]
    code, out, err = run_cli(args, monkeypatch, capsys)
    assert code == 0, err
    doc = json.loads(out)
    est = doc["alignment"]["estimates"]["merged"]
    assert abs(math.remainder(est["yaw_rad"] - yaw, 2 * math.pi)) < math.radians(1)
    assert est["residual_m"] < 0.05
    assert est["x_m"] == pytest.approx(0.0, abs=0.05) and est["y_m"] == pytest.approx(
        10.0, abs=0.05
    )
    assert doc["metrics"]["map_quality"] == pytest.approx(1.0)


def test_kitti_through_the_cli(
    world: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    rows = [f"1 0 0 2.5 0 1 0 {2.5 + i} 0 0 1 0" for i in range(5)]
    (world / "robot_0.kitti").write_text("\n".join(rows) + "\n")
    args = [
        "score",
        "--setup",
        str(world / "setup.yaml"),
        "--map",
        str(world / "explored.yaml"),
        "--trajectory",
        str(world / "robot_0.kitti"),
    ]
    code, _out, err = run_cli(args, monkeypatch, capsys)
    assert code == 1 and "KITTI pose files carry no time stamps" in err
    code, out, err = run_cli([*args, "--kitti-rate", "2", "--json"], monkeypatch, capsys)
    assert code == 0, err
    assert json.loads(out)["metrics"]["exploration_cost"] == pytest.approx(4.0)
