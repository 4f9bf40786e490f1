"""Adapter profiles: every shipped profile loads; bad profiles give one line per mistake."""

from __future__ import annotations

from pathlib import Path

import pytest

from mrscore.adapters.profile import AdapterProfile, load_profile, profile_names
from mrscore.errors import AdapterError, SpecError

SHIPPED = profile_names()


def test_the_shipped_profiles_are_there() -> None:
    assert set(SHIPPED) >= {
        "explore_lite_multirobot_map_merge",
        "m_explore_ros2_slam_toolbox",
        "explore_bench",
        "stage",
        "mrscore_sim",
        "generic",
    }


@pytest.mark.parametrize("name", SHIPPED)
def test_shipped_profile_loads_and_says_what_it_assumes(name: str) -> None:
    profile = load_profile(name)
    assert isinstance(profile, AdapterProfile)
    assert profile.name == name
    assert len(profile.description) > 80


def test_topic_pattern_captures_the_robot() -> None:
    profile = load_profile("explore_lite_multirobot_map_merge")
    rx = profile.topic_regex("/{robot}/map")
    m = rx.match("/tb3_0/map")
    assert m is not None and m.group("robot") == "tb3_0"
    assert rx.match("/map") is None
    assert rx.match("/robot_1/map_updates") is None
    stage = load_profile("stage")
    assert stage.topic_regex("/{robot}/odom").match("/tb3_0/odom") is None
    assert stage.topic_regex("/{robot}/odom").match("robot_12/odom") is not None


def test_load_by_path(tmp_path: Path) -> None:
    path = tmp_path / "mine.yaml"
    path.write_text(
        "kind: adapter_profile\nspec_version: 1\nname: mine\ndescription: d\nstack: s\n"
        "poses:\n  - {topic: '/{robot}/odom', type: odometry}\n"
    )
    assert load_profile(path).poses[0].type == "odometry"


@pytest.mark.parametrize(
    ("body", "message"),
    [
        (
            "maps:\n  - {topic: /map, role: per_robot}\n",
            r"maps\.0 = .*topic = '/map': must contain \{robot\} to tell the robots apart, or "
            r"name the robot it belongs to \(robot: NAME\)",
        ),
        (
            "poses:\n  - {topic: '/{robot}/odom', type: odometry, robot: tb3}\n",
            r"topic = '/\{robot\}/odom': a source with robot = 'tb3' has one fixed topic",
        ),
        (
            "maps:\n  - {topic: /map, role: merged, robot: tb3}\n",
            r"robot = 'tb3': a merged map is the fleet's",
        ),
        (
            "poses:\n  - {topic: /tf, type: tf, parent_frame: '{robot}/map', child_frame: "
            "base_link, robot: tb3}\n",
            r"parent_frame = '\{robot\}/map': a source with robot = 'tb3' names fixed frames",
        ),
        ("poses:\n  - {topic: /odom, type: odometry, robot: 'no name'}\n", r"robot"),
        (
            "maps:\n  - {topic: '/{robot}/map', role: merged}\n",
            r"a merged map has no \{robot\} in its topic",
        ),
        (
            "poses:\n  - {topic: /tf, type: tf, parent_frame: map}\n",
            r"a tf pose source needs parent_frame and child_frame",
        ),
        (
            "poses:\n  - {topic: '/{robot}/odom', type: odometry, parent_frame: map}\n",
            r"parent_frame and child_frame are for tf sources only",
        ),
        ("poses:\n  - {topic: '/{name}/odom', type: odometry}\n", r"the only placeholder allowed"),
        ("robot_pattern: '(robot'\nposes: []\n", r"robot_pattern = '\(robot' is not a regular"),
        ("clockk: header\nposes:\n  - {topic: '/{robot}/odom', type: odometry}\n", r"clockk"),
        ("", r"the profile names no maps, poses or files"),
    ],
)
def test_bad_profiles(tmp_path: Path, body: str, message: str) -> None:
    path = tmp_path / "bad.yaml"
    path.write_text(
        "kind: adapter_profile\nspec_version: 1\nname: bad\ndescription: d\nstack: s\n" + body
    )
    with pytest.raises(SpecError, match=message) as info:
        load_profile(path)
    assert str(info.value).startswith(str(path))


def test_unknown_profile_name_lists_the_shipped_ones() -> None:
    with pytest.raises(AdapterError, match=r"profile = 'nosuch': no such profile .* stage"):
        load_profile("nosuch")


def test_not_a_profile(tmp_path: Path) -> None:
    path = tmp_path / "x.yaml"
    path.write_text(
        "kind: adapter_profile\nspec_version: 1\nname: Bad Name\ndescription: d\nstack: s\n"
        "poses:\n  - {topic: '/{robot}/odom', type: odometry}\n"
    )
    with pytest.raises(SpecError, match="name"):
        load_profile(path)


def test_the_examples_in_the_adapter_docs_are_valid(tmp_path: Path) -> None:
    import re

    docs = Path(__file__).resolve().parents[2] / "docs" / "adapters.md"
    blocks = re.findall(r"```yaml\n(.*?)```", docs.read_text(), re.S)
    assert len(blocks) >= 2
    for i, block in enumerate(blocks):
        path = tmp_path / f"example_{i}.yaml"
        path.write_text(block)
        assert isinstance(load_profile(path), AdapterProfile)


def test_a_fixed_topic_names_its_robot(tmp_path: Path) -> None:
    path = tmp_path / "single.yaml"
    path.write_text(
        "kind: adapter_profile\nspec_version: 1\nname: single\ndescription: d\nstack: s\n"
        "maps:\n  - {topic: /map, role: per_robot, robot: tb3}\n"
        "poses:\n  - {topic: /odom, type: odometry, robot: tb3}\n"
        "  - {topic: /tf, type: tf, parent_frame: map, child_frame: base_link, robot: tb3}\n"
    )
    profile = load_profile(path)
    assert [p.robot for p in profile.poses] == ["tb3", "tb3"]
    m = profile.topic_regex(profile.poses[0].topic).match("/odom")
    assert m is not None and profile.poses[0].robot_of(m) == "tb3"
    # a namespaced source still takes the robot from the topic
    generic = load_profile("generic")
    m = generic.topic_regex(generic.poses[0].topic).match("/robot_7/odom")
    assert m is not None and generic.poses[0].robot is None
    assert generic.poses[0].robot_of(m) == "robot_7"
