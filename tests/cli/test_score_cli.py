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
    assert f"wrote {out_dir / 'runlog'} and {out_dir / 'scorecard.json'}" in out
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


def test_empty_map_is_scored_with_one_warning_line(
    world: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    # The definitions give an all-unknown map values (M = 0); a user is told it is empty.
    write_map(OccupancyGrid(np.full((10, 10), -1, np.int8), 1.0), world / "explored.yaml")
    code, _out, err = run_cli(_base(world), monkeypatch, capsys)
    assert code == 0
    assert len(err.strip().splitlines()) == 1
    assert "mrscore: warning: the map (merged) knows no cell of the terrain" in err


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


def _odom_bag(bag: Path) -> Path:
    """A ROS 1 bag of 200 /robot_0/odom messages, header stamps i s (the first is 0), record
    times i + 1 s, x = 2.5 + 0.01 i."""
    from rosbags.rosbag1 import Writer
    from rosbags.typesys import Stores, get_typestore

    ts = get_typestore(Stores.ROS1_NOETIC)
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
    return bag


def test_bag_errors_through_the_cli(
    world: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    bag = _odom_bag(world / "run.bag")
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
    # the first stamp is zero and replaced by its record time, 1 s, which the second
    # message's stamp repeats: refused as a trajectory file's repeated stamp is
    code, out, err = run_cli([*base, "--profile", "generic"], monkeypatch, capsys)
    assert code == 1 and len(err.strip().splitlines()) == 1
    assert (
        f"{bag}: /robot_0/odom: message 2: time stamp 1.000000000 s does not come after "
        "1.000000000 s"
    ) in err
    # a good read with --allow-unsorted (the first pose of a stamp is kept): odometry as the
    # estimate, the map file as the merged map
    code, out, err = run_cli(
        [*base, "--profile", "generic", "--allow-unsorted", "--json"], monkeypatch, capsys
    )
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


# ---------------------------------------------------------------- pose jumps and --strict


def test_a_pose_jump_is_a_warning_and_strict_refuses_it(
    world: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    # robot_0 jumps to x = 1e300 at t = 2 and back: 2e300 m of path no robot drove
    rows = [f"{t} {1e300 if t == 2 else 2.5} {2.5 + t} 0 0 0 0 1\n" for t in range(5)]
    args = _bad_tum(world, "".join(rows))
    code, out, err = run_cli([*args, "--json"], monkeypatch, capsys)
    assert code == 0, err
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith(f"mrscore: warning: {world / 'robot_0.tum'}: robot 'robot_0' ")
    # the setup's robot type drives 1 m/s: the bound is 10 m/s
    assert "2 jumps, the first at t = 2.000000 s" in lines[0]
    assert "bound 10 m/s" in lines[0]
    assert json.loads(out)["metrics"]["exploration_cost"] == pytest.approx(2e300)
    # --strict: one line, exit 1, and the --out folder is not made
    result = world / "result"
    code, out, err = run_cli([*args, "--strict", "--out", str(result)], monkeypatch, capsys)
    assert code == 1
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("mrscore: error: ")
    assert "2 jumps" in lines[0] and "--strict treats warnings as errors" in lines[0]
    assert not result.exists()


def test_fast_but_possible_steps_are_not_jumps(
    world: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    # 9 m in 1 s (under 10 x 1 m/s) and 0.9 m in 1 ms (under the 1 m tolerance)
    rows = ["0 2.5 2.5 0 0 0 0 1\n", "1 2.5 11.5 0 0 0 0 1\n", "1.001 2.5 10.6 0 0 0 0 1\n"]
    code, out, err = run_cli(
        [*_bad_tum(world, "".join(rows)), "--strict", "--json"], monkeypatch, capsys
    )
    assert code == 0, err
    assert "warning" not in err
    assert json.loads(out)["metrics"]["exploration_cost"] == pytest.approx(9.9 + 3.0)


# ---------------------------------------------------------------- --out


def test_out_never_overwrites_a_scored_run(
    world: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    out_dir = world / "result"
    code, _out, err = run_cli([*_base(world), "--out", str(out_dir)], monkeypatch, capsys)
    assert code == 0, err
    (out_dir / "runlog" / "mine.txt").write_text("keep me")
    before = {p: p.read_bytes() for p in out_dir.rglob("*") if p.is_file()}
    code, _out, err = run_cli([*_base(world), "--out", str(out_dir)], monkeypatch, capsys)
    assert code == 1
    lines = err.strip().splitlines()
    assert len(lines) == 1
    assert lines[0] == (
        f"mrscore: error: {out_dir}: already holds runlog and scorecard.json of a scored run "
        "and is never overwritten; give another --out folder (or remove them first)"
    )
    assert {p: p.read_bytes() for p in out_dir.rglob("*") if p.is_file()} == before
    # a scorecard alone is refused too; scoring the RunLog in place writes only the card
    (out_dir / "scorecard.json").unlink()
    runlog_args = ["score", "--setup", str(world / "setup.yaml"), "--runlog"]
    code, _out, err = run_cli(
        [*runlog_args, str(out_dir / "runlog"), "--out", str(out_dir)], monkeypatch, capsys
    )
    assert code == 0, err
    assert (out_dir / "scorecard.json").is_file()
    assert (out_dir / "runlog" / "mine.txt").read_text() == "keep me"


def test_out_that_is_a_file(
    world: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    (world / "taken").write_text("x")
    code, _out, err = run_cli([*_base(world), "--out", str(world / "taken")], monkeypatch, capsys)
    assert code == 1 and "is a file, not a folder" in err
    assert (world / "taken").read_text() == "x"


@pytest.mark.parametrize("umask", [0o022, 0o077])
def test_written_files_follow_the_umask(
    world: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str], umask: int
) -> None:
    import os
    import stat

    old = os.umask(umask)
    try:
        out_dir = world / "result"
        code, _out, err = run_cli([*_base(world), "--out", str(out_dir)], monkeypatch, capsys)
    finally:
        os.umask(old)
    assert code == 0, err
    files = [p for p in out_dir.rglob("*") if p.is_file()]
    folders = [out_dir, *(p for p in out_dir.rglob("*") if p.is_dir())]
    assert {p.name for p in files} >= {"scorecard.json", "runlog.json", "trajectories.parquet"}
    assert {stat.S_IMODE(p.stat().st_mode) for p in files} == {0o666 & ~umask}
    assert {stat.S_IMODE(p.stat().st_mode) for p in folders} == {0o777 & ~umask}


# ---------------------------------------------------------------- permissions
#
# Root reads and writes whatever the mode bits say. These tests run the CLI in a child process
# that honours them: as root, the child gives up the two capabilities that override file
# permissions (CAP_DAC_OVERRIDE, CAP_DAC_READ_SEARCH) before it starts, so that mode 000 and
# a folder of mode 555 refuse it as they refuse any user. Where neither holds (a root that
# cannot drop capabilities), the tests are skipped and say so.

_PR_CAPBSET_DROP = 24
_CAP_DAC_OVERRIDE, _CAP_DAC_READ_SEARCH = 1, 2


def _drop_override() -> None:
    import ctypes
    import os

    if os.geteuid() != 0:
        return
    libc = ctypes.CDLL(None, use_errno=True)
    for cap in (_CAP_DAC_OVERRIDE, _CAP_DAC_READ_SEARCH):
        if libc.prctl(_PR_CAPBSET_DROP, cap, 0, 0, 0) != 0:
            raise OSError(ctypes.get_errno(), "prctl(PR_CAPBSET_DROP)")


def run_honouring_permissions(args: list[str]) -> tuple[int, str, str]:
    """``mrscore ARGS`` of this source tree in a child process that honours mode bits."""
    import os
    import subprocess

    import mrscore

    tree = str(Path(mrscore.__file__).resolve().parents[1])
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([tree, os.environ.get("PYTHONPATH", "")])}
    done = subprocess.run(
        [sys.executable, "-m", "mrscore", *args],
        preexec_fn=_drop_override,
        capture_output=True,
        text=True,
        env=env,
        check=False,
    )
    return done.returncode, done.stdout, done.stderr


@pytest.fixture(scope="module")
def permissions_enforced(tmp_path_factory: pytest.TempPathFactory) -> None:
    import subprocess

    locked = tmp_path_factory.mktemp("probe") / "locked"
    locked.write_text("x")
    locked.chmod(0)
    try:
        probe = subprocess.run(
            [sys.executable, "-c", f"open({str(locked)!r}).read()"],
            preexec_fn=_drop_override,
            capture_output=True,
            check=False,
        )
    except (OSError, subprocess.SubprocessError) as exc:
        pytest.skip(f"cannot start a child that honours file permissions ({exc})")
    if probe.returncode == 0:
        pytest.skip("file permissions are not enforced for this user (root that keeps them)")


@pytest.mark.usefixtures("permissions_enforced")
@pytest.mark.parametrize(
    "locked", ["setup.yaml", "explored.yaml", "explored.pgm", "robot_0.tum", "run.bag"]
)
def test_an_unreadable_input_is_one_line(world: Path, locked: str) -> None:
    _odom_bag(world / "run.bag")
    args = [*_base(world), "--bag", str(world / "run.bag"), "--profile", "generic"]
    out_dir = world / "result"
    (world / locked).chmod(0)
    code, out, err = run_honouring_permissions([*args, "--allow-unsorted", "--out", str(out_dir)])
    assert code == 1, out + err
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith(f"mrscore: error: {world / locked}"), lines[0]
    assert "Permission denied" in lines[0]
    assert not out_dir.exists()


@pytest.mark.usefixtures("permissions_enforced")
def test_an_unreadable_log_folder_is_one_line(world: Path) -> None:
    logs = world / "logs"
    (logs / "poses").mkdir(parents=True)
    (logs / "poses" / "robot_0.tum").write_text((world / "robot_0.tum").read_text())
    logs.chmod(0o311)  # may be entered, not listed
    args = ["score", "--setup", str(world / "setup.yaml"), "--dir", str(logs)]
    code, out, err = run_honouring_permissions([*args, "--profile", "generic"])
    assert code == 1, out
    assert err == (
        f"mrscore: error: {logs}: the folder cannot be read (Permission denied); give read "
        "permission to it\n"
    )


@pytest.mark.usefixtures("permissions_enforced")
@pytest.mark.parametrize("inside", ["", "new/deeper"])
def test_a_read_only_out_folder_is_one_line(world: Path, inside: str) -> None:
    locked = world / "locked"
    locked.mkdir()
    locked.chmod(0o555)
    out_dir = locked / inside if inside else locked
    code, out, err = run_honouring_permissions([*_base(world), "--out", str(out_dir)])
    assert code == 1, out
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0] == (
        f"mrscore: error: {out_dir}: --out folder: "
        + ("it" if not inside else str(locked))
        + " cannot be written (no write permission, or a read-only file system); give a "
        "folder you may write to"
    )
    assert list(locked.iterdir()) == []


def test_a_failed_write_leaves_nothing_half_written(
    world: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    # the RunLog is written, the ScoreCard cannot be (a folder of its name is made when the
    # RunLog is done): neither stays
    import mrscore.runlog.io as runlog_io

    out_dir = world / "result"
    real = runlog_io.write_runlog

    def write_then_block(runlog: object, directory: Path, **kw: object) -> Path:
        done = real(runlog, directory, **kw)  # type: ignore[arg-type]
        (out_dir / "scorecard.json").mkdir()
        return done

    monkeypatch.setattr(runlog_io, "write_runlog", write_then_block)
    code, _out, err = run_cli([*_base(world), "--out", str(out_dir)], monkeypatch, capsys)
    assert code == 1
    assert err.strip().splitlines() == [
        f"mrscore: error: {out_dir / 'scorecard.json'}: cannot be written (Is a directory); "
        f"nothing was written to {out_dir}: give an --out folder you may write to, on a disk "
        "with room"
    ]
    assert not out_dir.exists()


def _map_and_tf_bag(bag: Path, origin_x: float = 0.0, storage: str = "sqlite3") -> Path:
    """A ROS 2 bag (``storage`` sqlite3 or mcap): /tf map -> base_link at (2.5, 2.5), then the
    room as the map on /map, its origin at (origin_x, 0)."""
    from rosbags.rosbag2 import StoragePlugin, Writer
    from rosbags.typesys import Stores, get_typestore

    ts = get_typestore(Stores.ROS2_HUMBLE)
    g = ts.types
    stamp = g["builtin_interfaces/msg/Time"](sec=1, nanosec=0)
    header = g["std_msgs/msg/Header"](stamp=stamp, frame_id="map")
    origin = g["geometry_msgs/msg/Pose"](
        position=g["geometry_msgs/msg/Point"](x=origin_x, y=0.0, z=0.0),
        orientation=g["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=0.0, w=1.0),
    )
    grid = g["nav_msgs/msg/OccupancyGrid"](
        header=header,
        info=g["nav_msgs/msg/MapMetaData"](
            map_load_time=stamp, resolution=1.0, width=10, height=10, origin=origin
        ),
        data=_room().ravel(),
    )
    tf = g["tf2_msgs/msg/TFMessage"](
        transforms=[
            g["geometry_msgs/msg/TransformStamped"](
                header=header,
                child_frame_id="base_link",
                transform=g["geometry_msgs/msg/Transform"](
                    translation=g["geometry_msgs/msg/Vector3"](x=2.5, y=2.5, z=0.0),
                    rotation=g["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=0.0, w=1.0),
                ),
            )
        ]
    )
    plugin = StoragePlugin.MCAP if storage == "mcap" else StoragePlugin.SQLITE3
    with Writer(bag, version=9, storage_plugin=plugin) as writer:
        c_map = writer.add_connection("/map", "nav_msgs/msg/OccupancyGrid", typestore=ts)
        c_tf = writer.add_connection("/tf", "tf2_msgs/msg/TFMessage", typestore=ts)
        writer.write(c_tf, 10**9, ts.serialize_cdr(tf, "tf2_msgs/msg/TFMessage"))
        writer.write(c_map, 2 * 10**9, ts.serialize_cdr(grid, "nav_msgs/msg/OccupancyGrid"))
    return bag


def test_a_bag_without_robots_is_an_error(
    world: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    # a merged map and poses on /tf only: the generic profile finds the map and no robot
    bag = _map_and_tf_bag(world / "tf_only")
    args = ["score", "--setup", str(world / "setup.yaml"), "--bag", str(bag), "--json"]
    code, out, err = run_cli([*args, "--profile", "generic"], monkeypatch, capsys)
    assert code == 1, out
    lines = err.strip().splitlines()
    assert len(lines) == 1
    assert lines[0].startswith(
        f"mrscore: error: {bag}: no robot found: profile 'generic' looks for robots on "
        "/{robot}/map (map), /{robot}/odom (odometry), /{robot}/pose (pose_stamped), "
        "/{robot}/ground_truth (odometry); the bag has: /map (nav_msgs/msg/OccupancyGrid), "
        "/tf (tf2_msgs/msg/TFMessage); write a profile"
    ), lines[0]
    # a profile that names the robot of the fixed frames reads it
    profile = world / "single.yaml"
    profile.write_text(
        "kind: adapter_profile\nspec_version: 1\nname: single\ndescription: one robot\n"
        "stack: s\nros: 1\nmaps:\n  - {topic: /map, role: merged}\nposes:\n"
        "  - {topic: /tf, type: tf, parent_frame: map, child_frame: base_link, robot: bot}\n"
    )
    code, out, err = run_cli([*args, "--profile", str(profile)], monkeypatch, capsys)
    assert code == 0, err
    assert json.loads(out)["robots"] == ["bot"]
    # the profile says ROS 1, the bag is ROS 2: one warning line
    assert err.strip().splitlines() == [
        f"mrscore: warning: {bag}: a ROS 2 bag read with profile 'single', which is written for "
        "ROS 1 (ros: 1); check that its topics, frames and clock fit the bag, or use a profile "
        "for ROS 2"
    ]


@pytest.mark.parametrize(("origin_x", "shown"), [(math.nan, "nan"), (1e300, "1e+300")])
def test_a_bag_map_with_a_corrupt_origin_is_one_line(
    world: Path,
    monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture[str],
    origin_x: float,
    shown: str,
) -> None:
    bag = _map_and_tf_bag(world / "bad_origin", origin_x)
    profile = world / "single.yaml"
    profile.write_text(
        "kind: adapter_profile\nspec_version: 1\nname: single\ndescription: one robot\n"
        "stack: s\nmaps:\n  - {topic: /map, role: merged}\nposes:\n"
        "  - {topic: /tf, type: tf, parent_frame: map, child_frame: base_link, robot: bot}\n"
    )
    args = ["score", "--setup", str(world / "setup.yaml"), "--bag", str(bag)]
    code, _out, err = run_cli([*args, "--profile", str(profile)], monkeypatch, capsys)
    assert code == 1
    lines = err.strip().splitlines()
    assert len(lines) == 1
    assert lines[0].startswith(
        f"mrscore: error: {bag}: the merged map: info.origin = position ({shown}, 0.0)"
    ), lines[0]


_SINGLE_PROFILE = (
    "kind: adapter_profile\nspec_version: 1\nname: single\ndescription: one robot\n"
    "stack: s\nros: 2\nmaps:\n  - {topic: /map, role: merged}\nposes:\n"
    "  - {topic: /tf, type: tf, parent_frame: map, child_frame: base_link, robot: bot}\n"
)


@pytest.mark.parametrize("storage", ["mcap", "sqlite3"])
def test_a_lone_ros2_storage_file_is_scored(
    world: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str], storage: str
) -> None:
    folder = _map_and_tf_bag(world / "shared", storage=storage)
    (folder / "metadata.yaml").unlink()
    (lone,) = list(folder.iterdir())
    shared = world / f"recording{lone.suffix}"
    lone.rename(shared)  # a single file as it is shared, nothing beside it
    (world / "single.yaml").write_text(_SINGLE_PROFILE)
    args = ["score", "--setup", str(world / "setup.yaml"), "--bag", str(shared), "--json"]
    code, out, err = run_cli([*args, "--profile", str(world / "single.yaml")], monkeypatch, capsys)
    assert code == 0, err
    doc = json.loads(out)
    assert doc["robots"] == ["bot"]
    # the bag's map is the whole room: every cell of the ground truth known and right
    assert doc["metrics"]["map_quality"] == pytest.approx(1.0)


def test_a_map_yaml_as_ros_tools_write_it(
    world: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    text = (world / "explored.yaml").read_text()
    assert "resolution: 1.0\n" in text and "origin: [0.0, 0.0, 0.0]" in text
    text = text.replace("resolution: 1.0", "resolution: 1e0").replace(
        "origin: [0.0, 0.0, 0.0]", "origin: [0e0, -0E-1, 0]"
    )
    (world / "explored.yaml").write_text(text.replace("free_thresh: 0.196", "free_thresh: 1.96e-1"))
    code, out, err = run_cli([*_base(world), "--json"], monkeypatch, capsys)
    assert code == 0, err
    m = json.loads(out)["metrics"]
    assert m["map_completeness"] == pytest.approx(0.5)  # the hand values of the fixture
    assert m["map_quality"] == pytest.approx(0.48)


def test_a_registered_format_through_the_cli(
    world: Path,
    monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture[str],
    request: pytest.FixtureRequest,
) -> None:
    """A format added from outside the package (one reader, one entry in the table) is read
    by ``--format NAME`` and by its suffix."""
    from mrscore.adapters.poses import FileFormat, ReadOptions, make_trajectory
    from mrscore.adapters.trajectory_formats import TRAJECTORY_FORMATS
    from mrscore.trajectories.trajectory import Trajectory

    def read_semicolons(path: Path, options: ReadOptions) -> Trajectory:
        rows = [line.split(";") for line in path.read_text().splitlines() if line.strip()]
        t, x, y, yaw = np.array(rows, dtype=np.float64).T
        return make_trajectory(path, t, x, y, yaw, first_line=1, source=options.source)

    # robot_0 as in the world (4 m), robot_1 (3 m) stays a TUM file: the cost is 7 m
    (world / "robot_0.semi").write_text("".join(f"{t};2.5;{2.5 + t};0\n" for t in range(5)))
    args = ["score", "--setup", str(world / "setup.yaml"), "--map", str(world / "explored.yaml")]
    args += ["--trajectory", str(world / "robot_0.semi"), "--json"]
    code, _out, err = run_cli([*args, "--format", "semicolons"], monkeypatch, capsys)
    assert code == 1 and "--format = 'semicolons': use auto, tum, kitti, euroc, csv or" in err
    TRAJECTORY_FORMATS.register("semicolons", FileFormat(read_semicolons, (".semi",)))
    request.addfinalizer(lambda: TRAJECTORY_FORMATS.unregister("semicolons"))
    code, out, err = run_cli([*args, "--format", "semicolons"], monkeypatch, capsys)
    assert code == 0, err
    assert json.loads(out)["metrics"]["exploration_cost"] == pytest.approx(4.0)
    both = [*args, "--trajectory", f"robot_1={world / 'robot_1.tum'}"]
    code, out, err = run_cli(both, monkeypatch, capsys)  # auto: by the suffix of each file
    assert code == 0, err
    assert json.loads(out)["metrics"]["exploration_cost"] == pytest.approx(7.0)
