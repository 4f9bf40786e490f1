"""Bags in all three formats, written with rosbags' writers and read back."""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pytest
from bag_factory import RECORD_START_NS, Scene, odom_msg, two_robot_scene, write_bag

from mrscore.adapters.bags import list_topics, read_bag
from mrscore.adapters.profile import AdapterProfile, load_profile
from mrscore.errors import AdapterError
from mrscore.runlog.model import MERGED

KINDS = ["ros1", "sqlite3", "mcap"]


def _bag(tmp_path: Path, kind: str, scene: Scene | None = None) -> Path:
    name = "run.bag" if kind == "ros1" else f"run_{kind}"
    return write_bag(tmp_path / name, scene or two_robot_scene(), kind)


def _profile(**fields: object) -> AdapterProfile:
    base: dict[str, object] = {
        "kind": "adapter_profile",
        "spec_version": 1,
        "name": "test",
        "description": "test profile",
        "stack": "test",
    }
    base.update(fields)
    return AdapterProfile.model_validate(base)


@pytest.mark.parametrize("kind", KINDS)
def test_two_robots_maps_merged_patch_and_tf(tmp_path: Path, kind: str) -> None:
    bag = _bag(tmp_path, kind)
    out = read_bag(bag, load_profile("explore_lite_multirobot_map_merge"), sampling_rate_hz=5.0)
    assert out.robots == ("robot_1", "robot_2")
    assert out.clock == "header"
    # origin: the first stamp of the header clock, the first odometry message
    assert out.time_origin_s == pytest.approx(RECORD_START_NS * 1e-9, abs=1e-6)
    maps = {s.robot: s for s in out.maps}
    assert set(maps) == {"robot_1", "robot_2", MERGED}
    r1 = maps["robot_1"]
    # the map grew to 8 columns and moved one cell to -x
    assert r1.grid.data.shape == (4, 8)
    assert r1.grid.origin == pytest.approx((-0.5, 0.0, 0.0))
    # the patch after the last map is applied to it
    assert r1.grid.data[3, 0] == 100
    fk = r1.first_known_s
    assert fk is not None
    # header clock: map i is stamped i - 0.25 s; patch at 4.5 - 0.25 s
    assert fk[3, 0] == pytest.approx(4.25, abs=1e-3)
    np.testing.assert_allclose(fk[1, 1:7], [-0.25, -0.25, 0.75, 1.75, 2.75, 3.75], atol=1e-3)
    assert math.isnan(float(fk[1, 0])) and math.isnan(float(fk[1, 7]))
    assert maps["robot_2"].grid.data[3, 0] == -1
    assert r1.t_s == pytest.approx(4.25, abs=1e-3)
    assert maps[MERGED].grid.data.shape == (6, 8)
    # TF chain robot_k/map -> robot_k/odom (static, y = k) -> robot_k/base_link (x)
    for k in (1, 2):
        tr = out.trajectories[f"robot_{k}"]["estimate"]
        assert len(tr) == 41
        np.testing.assert_allclose(tr.xy_m[-1], [2.0, float(k)], atol=1e-9)
        np.testing.assert_allclose(tr.t_s[:2], [0.0, 0.1], atol=1e-6)
    assert out.notes["map_patches_applied"] == 1


@pytest.mark.parametrize("kind", KINDS)
def test_record_clock(tmp_path: Path, kind: str) -> None:
    bag = _bag(tmp_path, kind)
    out = read_bag(
        bag, load_profile("explore_lite_multirobot_map_merge"), clock="record", progress=False
    )
    assert out.clock == "record"
    fk = {s.robot: s for s in out.maps}["robot_1"].first_known_s
    assert fk is not None
    # record clock: map i at i s, the patch at 4.5 s
    assert fk[3, 0] == pytest.approx(4.5, abs=1e-3)
    np.testing.assert_allclose(fk[1, 1:4], [0.0, 0.0, 1.0], atol=1e-3)


def test_pose_sources_odometry_pose_stamped_and_covariance(tmp_path: Path) -> None:
    bag = _bag(tmp_path, "mcap")
    profile = _profile(
        poses=[
            {"topic": "/{robot}/odom", "type": "odometry", "source": "ground_truth"},
            {"topic": "/{robot}/pose", "type": "pose_stamped", "source": "estimate"},
        ]
    )
    out = read_bag(bag, profile)
    gt = out.trajectories["robot_2"]["ground_truth"]
    est = out.trajectories["robot_2"]["estimate"]
    assert len(gt) == 41 and len(est) == 9
    assert gt.xy_m[-1, 1] == 2.0 and est.xy_m[-1, 1] == 12.0
    profile = _profile(poses=[{"topic": "/{robot}/amcl_pose", "type": "pose_with_covariance"}])
    est = read_bag(bag, profile).trajectories["robot_1"]["estimate"]
    assert est.xy_m[0, 1] == 21.0 and len(est) == 9


def test_decimation_keeps_memory_to_the_sampling_rate(tmp_path: Path) -> None:
    scene = two_robot_scene(map_period_s=0.05, duration_s=2.0)
    bag = _bag(tmp_path, "sqlite3", scene)
    out = read_bag(bag, load_profile("explore_lite_multirobot_map_merge"), sampling_rate_hz=5.0)
    # 41 map messages per robot; at 5 Hz about 11 are decoded, the rest skipped
    assert out.notes["map_messages_skipped"] >= 2 * 25
    final = {s.robot: s for s in out.maps}["robot_2"]
    assert final.grid.data.shape == (4, 4 + 40)  # the last message is always decoded


def test_list_topics(tmp_path: Path) -> None:
    topics = list_topics(_bag(tmp_path, "ros1"))
    assert topics["/robot_1/map"] == "nav_msgs/msg/OccupancyGrid"
    assert topics["/robot_1/map_updates"] == "map_msgs/msg/OccupancyGridUpdate"


@pytest.mark.parametrize("kind", KINDS)
def test_truncated_bag_is_one_line(tmp_path: Path, kind: str) -> None:
    bag = _bag(tmp_path, kind)
    target = bag if kind == "ros1" else next(p for p in bag.iterdir() if p.suffix != ".yaml")
    raw = target.read_bytes()
    target.write_bytes(raw[: len(raw) // 2])
    with pytest.raises(AdapterError) as info:
        read_bag(bag, load_profile("explore_lite_multirobot_map_merge"))
    assert re.search(
        r"the bag cannot be read \(.*\); it may be truncated or corrupt", str(info.value)
    )
    assert "\n" not in str(info.value)


def test_unknown_topic_lists_what_exists(tmp_path: Path) -> None:
    bag = _bag(tmp_path, "ros1")
    profile = _profile(maps=[{"topic": "/{robot}/grid", "role": "per_robot"}])
    with pytest.raises(AdapterError) as info:
        read_bag(bag, profile)
    msg = str(info.value)
    assert "no topic matches '/{robot}/grid' (maps) of profile 'test'" in msg
    assert "/robot_1/odom (nav_msgs/msg/Odometry)" in msg


def test_wrong_topic_type(tmp_path: Path) -> None:
    bag = _bag(tmp_path, "mcap")
    profile = _profile(poses=[{"topic": "/{robot}/odom", "type": "pose_stamped"}])
    with pytest.raises(
        AdapterError,
        match=r"topic '/robot_1/odom' has type nav_msgs/msg/Odometry, but profile 'test' reads "
        r"it as geometry_msgs/msg/PoseStamped",
    ):
        read_bag(bag, profile)


@pytest.mark.parametrize("kind", KINDS)
def test_empty_bag(tmp_path: Path, kind: str) -> None:
    scene = Scene()
    bag = _bag(tmp_path, kind, scene)
    with pytest.raises(AdapterError, match="the bag holds no messages"):
        read_bag(bag, load_profile("generic"))


def test_no_profile_topic_in_bag(tmp_path: Path) -> None:
    scene = Scene()
    scene.add("/chatter", "nav_msgs/msg/Odometry", RECORD_START_NS, odom_msg(0, 0, 0, 1.0, "o"))
    bag = _bag(tmp_path, "ros1", scene)
    with pytest.raises(
        AdapterError, match=r"no topic of profile 'generic' is in the bag; the bag has: /chatter"
    ):
        read_bag(bag, load_profile("generic"))


def test_not_a_bag(tmp_path: Path) -> None:
    with pytest.raises(AdapterError, match="no such bag"):
        read_bag(tmp_path / "missing.bag", load_profile("generic"))
    (tmp_path / "folder").mkdir()
    with pytest.raises(AdapterError, match=r"folder without metadata\.yaml"):
        read_bag(tmp_path / "folder", load_profile("generic"))


def test_storage_file_inside_the_bag_folder_and_progress_bar(tmp_path: Path) -> None:
    bag = _bag(tmp_path, "sqlite3")
    db3 = next(bag.glob("*.db3"))
    out = read_bag(db3, load_profile("explore_lite_multirobot_map_merge"), progress=True)
    assert out.robots == ("robot_1", "robot_2")
    lone = tmp_path / "lone.mcap"
    lone.write_bytes(b"")
    with pytest.raises(AdapterError, match=r"without metadata\.yaml beside it"):
        read_bag(lone, load_profile("generic"))


def test_tf_chain_needs_a_moving_link(tmp_path: Path) -> None:
    scene = Scene()
    from bag_factory import tf_msg

    scene.add(
        "/tf_static",
        "tf2_msgs/msg/TFMessage",
        RECORD_START_NS,
        # published the other way round: the map's pose in the robot's frame
        tf_msg([("robot_1/base_link", "robot_1/map", 1.0, 2.0, math.pi / 2)], 1.0),
    )
    scene.add(
        "/tf",
        "tf2_msgs/msg/TFMessage",
        RECORD_START_NS + 10,
        tf_msg([("world", "robot_1/map", 0.0, 0.0, 0.0)], 1.0),
    )
    bag = _bag(tmp_path, "mcap", scene)
    profile = _profile(
        poses=[
            {
                "topic": "/tf",
                "type": "tf",
                "parent_frame": "{robot}/map",
                "child_frame": "{robot}/base_link",
            }
        ]
    )
    with pytest.raises(AdapterError, match="hold no map and no pose"):
        read_bag(bag, profile)
    # through a moving link (world -> robot_1/map) the chain composes, the static link
    # inverted: base_link in map = inverse of (1, 2, 90 deg) = (-2, 1, -90 deg)
    profile = _profile(
        poses=[
            {
                "topic": "/tf",
                "type": "tf",
                "parent_frame": "world",
                "child_frame": "{robot}/base_link",
            }
        ]
    )
    tr = read_bag(bag, profile).trajectories["robot_1"]["estimate"]
    np.testing.assert_allclose(tr.xy_m, [[-2.0, 1.0]], atol=1e-12)
    np.testing.assert_allclose(tr.yaw_rad, [-math.pi / 2], atol=1e-12)
