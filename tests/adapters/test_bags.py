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

# The scene is read with a ROS 1 profile in every format; the warning that says so is tested
# on its own.
pytestmark = pytest.mark.filterwarnings(
    "ignore:.*bag read with profile:mrscore.adapters.trajectory_files.AdapterWarning"
)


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
    with pytest.raises(AdapterError, match=r"lone\.mcap: the bag cannot be read"):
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


@pytest.mark.parametrize("kind", ["sqlite3", "mcap"])
def test_a_storage_file_without_metadata_is_read_on_its_own(tmp_path: Path, kind: str) -> None:
    bag = _bag(tmp_path, kind)
    (bag / "metadata.yaml").unlink()
    (storage,) = [p for p in bag.iterdir()]
    assert storage.suffix == (".mcap" if kind == "mcap" else ".db3")
    profile = load_profile("explore_lite_multirobot_map_merge")
    for given in (storage, bag):  # the file, or its folder that holds only it
        out = read_bag(given, profile)
        assert out.robots == ("robot_1", "robot_2")
        # the scene's robot k: 41 poses at 10 Hz, ending at (2, k)
        tr = out.trajectories["robot_2"]["estimate"]
        assert len(tr) == 41
        np.testing.assert_allclose(tr.xy_m[-1], [2.0, 2.0], atol=1e-9)
        assert {s.robot for s in out.maps} == {"robot_1", "robot_2", MERGED}
    # moved anywhere, alone, a shared recording still reads
    alone = tmp_path / f"shared{storage.suffix}"
    storage.rename(alone)
    assert read_bag(alone, profile).robots == ("robot_1", "robot_2")


def test_a_folder_of_several_storage_files_without_metadata(tmp_path: Path) -> None:
    bag = _bag(tmp_path, "mcap")
    (bag / "metadata.yaml").unlink()
    (storage,) = list(bag.iterdir())
    (bag / "second.mcap").write_bytes(storage.read_bytes())
    with pytest.raises(
        AdapterError, match=r"without metadata\.yaml holding 2 bag files \(run_mcap\.mcap, second"
    ):
        read_bag(bag, load_profile("generic"))


def _one_robot(tmp_path: Path, kind: str, poses: list[tuple[float, float, float]]) -> Path:
    """A bag of /robot_1/odom messages (header stamp, x, yaw), 0.1 s apart in record time."""
    scene = Scene()
    for i, (t, x, yaw) in enumerate(poses):
        scene.add(
            "/robot_1/odom",
            "nav_msgs/msg/Odometry",
            RECORD_START_NS + i * 10**8,
            odom_msg(x, 0.0, yaw, t, "robot_1/odom"),
        )
    return _bag(tmp_path, kind, scene)


ODOM = {"poses": [{"topic": "/{robot}/odom", "type": "odometry"}]}


@pytest.mark.parametrize("kind", KINDS)
def test_stamps_going_back_are_refused_as_in_trajectory_files(tmp_path: Path, kind: str) -> None:
    bag = _one_robot(tmp_path, kind, [(10.0, 0.0, 0.0), (10.2, 0.1, 0.0), (10.1, 0.2, 0.0)])
    with pytest.raises(AdapterError) as info:
        read_bag(bag, _profile(**ODOM))
    msg = str(info.value)
    assert "/robot_1/odom: message 3: time stamp 10.100000000 s does not come after 10.2" in msg
    assert "stamps must increase strictly" in msg and "--allow-unsorted" in msg
    # allowed: sorted by stamp, as the TUM reader sorts
    tr = read_bag(bag, _profile(**ODOM), allow_unsorted=True).trajectories["robot_1"]["estimate"]
    np.testing.assert_allclose(tr.t_s, [0.0, 0.1, 0.2], atol=1e-6)
    np.testing.assert_allclose(tr.xy_m[:, 0], [0.0, 0.2, 0.1])


def test_a_zero_quaternion_in_odometry_is_refused(tmp_path: Path) -> None:
    from bag_factory import store

    scene = Scene()
    good = odom_msg(0.0, 0.0, 0.0, 1.0, "robot_1/odom")

    def zero(ts: object) -> object:
        msg = odom_msg(0.5, 0.0, 0.0, 1.1, "robot_1/odom")(ts)
        q = msg.pose.pose.orientation
        q.x = q.y = q.z = q.w = 0.0
        return msg

    scene.add("/robot_1/odom", "nav_msgs/msg/Odometry", RECORD_START_NS, good)
    scene.add("/robot_1/odom", "nav_msgs/msg/Odometry", RECORD_START_NS + 10**8, zero)
    assert store(2)  # the factory's type store builds both messages
    bag = _bag(tmp_path, "mcap", scene)
    with pytest.raises(
        AdapterError,
        match=r"run_mcap: /robot_1/odom at record time 1700000000\.100000000 s: the "
        r"orientation quaternion x y z w is all zeros",
    ):
        read_bag(bag, _profile(**ODOM))


@pytest.mark.parametrize(
    ("origin", "shown"),
    [((math.nan, 0.0), r"position \(nan, 0\.0\)"), ((1e300, 0.0), r"position \(1e\+300, 0\.0\)")],
)
def test_a_map_with_a_corrupt_origin_is_refused(
    tmp_path: Path, origin: tuple[float, float], shown: str
) -> None:
    from bag_factory import grid_msg

    scene = Scene()
    data = np.zeros((3, 3), dtype=np.int8)
    scene.add(
        "/robot_1/map",
        "nav_msgs/msg/OccupancyGrid",
        RECORD_START_NS,
        grid_msg(data, 0.5, (*origin, 0.0), 1.0, "robot_1/map"),
    )
    bag = _bag(tmp_path, "ros1", scene)
    profile = _profile(maps=[{"topic": "/{robot}/map"}])
    with pytest.raises(AdapterError) as info:
        read_bag(bag, profile)
    msg = str(info.value)
    assert msg.startswith(f"{bag}: map of robot_1: info.origin = ")
    assert re.search(shown, msg), msg
    assert "needs a finite origin" in msg and "\n" not in msg


@pytest.mark.parametrize("kind", KINDS)
def test_a_single_robots_fixed_topics(tmp_path: Path, kind: str) -> None:
    from bag_factory import grid_msg, tf_msg

    # one robot, no namespace: /map, /odom and /tf odom -> base_link (x = 0.1 i), static
    # map -> odom at (1, 2)
    scene = Scene()
    for i in range(5):
        t = 1.0 + 0.1 * i
        scene.add(
            "/odom",
            "nav_msgs/msg/Odometry",
            RECORD_START_NS + i * 10**8,
            odom_msg(0.1 * i, 0.0, 0.0, t, "odom"),
        )
        scene.add(
            "/tf",
            "tf2_msgs/msg/TFMessage",
            RECORD_START_NS + i * 10**8 + 1,
            tf_msg([("odom", "base_link", 0.1 * i, 0.0, 0.0)], t),
        )
    scene.add(
        "/tf_static",
        "tf2_msgs/msg/TFMessage",
        RECORD_START_NS,
        tf_msg([("map", "odom", 1.0, 2.0, 0.0)], 1.0),
    )
    data = np.zeros((2, 3), dtype=np.int8)
    scene.add(
        "/map",
        "nav_msgs/msg/OccupancyGrid",
        RECORD_START_NS + 5,
        grid_msg(data, 0.5, (0, 0, 0), 1.0, "map"),
    )
    bag = _bag(tmp_path, kind, scene)
    profile = _profile(
        maps=[{"topic": "/map", "robot": "tb3"}],
        poses=[
            {"topic": "/odom", "type": "odometry", "robot": "tb3", "source": "ground_truth"},
            {
                "topic": "/tf",
                "type": "tf",
                "parent_frame": "map",
                "child_frame": "base_link",
                "robot": "tb3",
            },
        ],
    )
    out = read_bag(bag, profile)
    assert out.robots == ("tb3",)
    assert [s.robot for s in out.maps] == ["tb3"]
    gt = out.trajectories["tb3"]["ground_truth"]
    np.testing.assert_allclose(gt.xy_m[:, 0], [0.0, 0.1, 0.2, 0.3, 0.4], atol=1e-12)
    est = out.trajectories["tb3"]["estimate"]
    np.testing.assert_allclose(est.xy_m[-1], [1.4, 2.0], atol=1e-12)


@pytest.mark.parametrize("kind", KINDS)
def test_a_profile_of_the_other_ros_generation_warns(tmp_path: Path, kind: str) -> None:
    import warnings

    from mrscore.adapters.trajectory_files import AdapterWarning

    bag = _bag(tmp_path, kind)
    ros1 = load_profile("explore_lite_multirobot_map_merge")
    assert ros1.ros == 1
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        out = read_bag(bag, ros1)
    found = [str(w.message) for w in caught if issubclass(w.category, AdapterWarning)]
    if kind == "ros1":
        assert found == []
    else:
        assert found == [
            f"{bag}: a ROS 2 bag read with profile 'explore_lite_multirobot_map_merge', which is "
            "written for ROS 1 (ros: 1); check that its topics, frames and clock fit the bag, "
            "or use a profile for ROS 2"
        ]
    assert out.robots == ("robot_1", "robot_2")  # read all the same


TF_POSES = {
    "poses": [
        {
            "topic": "/tf",
            "type": "tf",
            "parent_frame": "{robot}/odom",
            "child_frame": "{robot}/base_link",
        }
    ]
}


def test_tf_stamps_going_back_and_zero_rotations(tmp_path: Path) -> None:
    from bag_factory import tf_msg

    scene = Scene()
    for i, t in enumerate((5.0, 5.2, 5.1)):
        scene.add(
            "/tf",
            "tf2_msgs/msg/TFMessage",
            RECORD_START_NS + i * 10**8,
            tf_msg([("robot_1/odom", "robot_1/base_link", 0.1 * i, 0.0, 0.0)], t),
        )
    (tmp_path / "a").mkdir()
    bag = _bag(tmp_path / "a", "mcap", scene)
    with pytest.raises(
        AdapterError,
        match=r"/tf robot_1/odom -> robot_1/base_link: transform 3: time stamp 5\.100000000 s "
        r"does not come after 5\.200000000 s",
    ):
        read_bag(bag, _profile(**TF_POSES))
    tr = read_bag(bag, _profile(**TF_POSES), allow_unsorted=True).trajectories["robot_1"]
    np.testing.assert_allclose(tr["estimate"].xy_m[:, 0], [0.0, 0.2, 0.1], atol=1e-12)

    def zero(ts: object) -> object:
        msg = tf_msg([("robot_1/odom", "robot_1/base_link", 0.0, 0.0, 0.0)], 7.0)(ts)
        q = msg.transforms[0].transform.rotation
        q.x = q.y = q.z = q.w = 0.0
        return msg

    scene = Scene()
    scene.add("/tf", "tf2_msgs/msg/TFMessage", RECORD_START_NS, zero)
    (tmp_path / "b").mkdir()
    bag = _bag(tmp_path / "b", "ros1", scene)
    with pytest.raises(
        AdapterError,
        match=r"run\.bag: /tf robot_1/odom -> robot_1/base_link at record time "
        r"1700000000\.000000000 s: the orientation quaternion x y z w is all zeros",
    ):
        read_bag(bag, _profile(**TF_POSES))
