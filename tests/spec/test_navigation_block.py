"""The robot type's ``navigation`` block: absent from the dump when not given (every setup
written before it keeps its hash), present when given, and checked like the other fields."""

from __future__ import annotations

import shutil
from pathlib import Path
from typing import Any

import pytest
import yaml

from mrscore.errors import MrscoreError
from mrscore.setups.registry import default_registry, load_setup
from mrscore.spec.hashing import canonical_json, setup_hash
from mrscore.spec.loader import load_setup as load_setup_file
from mrscore.spec.problems import problems_of
from mrscore.spec.setup import Navigation, Setup

CORPUS = Path(__file__).parent / "corpus" / "v1"

#: The hashes of reference setups before robot types had a navigation block.
HASHES_BEFORE_NAVIGATION = {
    "paper2015/maze-n4-v1": "429a645a1e258c4d2785e8845b1c1648ba076d6947d168b659ed28d29c095365",
    "paper2015/zigzag-n4-v1": "21f4f28797ca2b5ed6e8bcde7a556d2071ff8ae85270e205ef8e41e94593f1b6",
    "comms/maze-line-of-sight-n6-v1": (
        "ea7e9f639e943b88e5cbdd30441790e68b91176b53481c9d4b9e2ba8a8181769"
    ),
    "dynamic/office-doors-n4-v1": (
        "9531100b575c144e86d424a83d81736b1f537053be58c1babfeea875e6babdbb"
    ),
}


@pytest.mark.parametrize("setup_id", sorted(HASHES_BEFORE_NAVIGATION))
def test_reference_setups_keep_their_hash(setup_id: str) -> None:
    assert setup_hash(load_setup(setup_id)) == HASHES_BEFORE_NAVIGATION[setup_id]


#: The family that models its testbed's navigation factors, so its setups dump the block.
WITH_NAVIGATION = "paper2015-testbed/"


def test_no_reference_setup_dumps_a_navigation_key() -> None:
    db = default_registry()
    for setup_id in db.ids():
        if setup_id in db.sweep_ids():
            continue
        setup = db.get(setup_id)
        robots = setup.model_dump(mode="json")["robot_types"]
        if setup_id.startswith(WITH_NAVIGATION):
            assert all("navigation" in robot for robot in robots), setup_id
            continue
        for robot in robots:
            assert "navigation" not in robot, setup_id
        assert '"navigation"' not in canonical_json(setup), setup_id


def _room(tmp_path: Path, navigation: dict[str, Any] | None) -> Path:
    shutil.copytree(CORPUS, tmp_path / "w")
    path = tmp_path / "w" / "room.setup.yaml"
    doc = yaml.safe_load(path.read_text())
    if navigation is not None:
        doc["robot_types"][0]["navigation"] = navigation
    path.write_text(yaml.safe_dump(doc))
    return path


def test_navigation_is_dumped_and_hashed_when_given(tmp_path: Path) -> None:
    plain = load_setup_file(_room(tmp_path / "a", None))
    nav = load_setup_file(_room(tmp_path / "b", {"progress_timeout_s": 3.0}))
    assert nav.robot_types[0].navigation == Navigation(progress_timeout_s=3.0)
    dumped = nav.model_dump(mode="json")["robot_types"][0]["navigation"]
    assert dumped["progress_timeout_s"] == 3.0 and dumped["peers_as_obstacles"] is False
    assert Setup.model_validate(nav.model_dump(mode="json")) == nav.with_base_dir(None)
    assert setup_hash(nav) != setup_hash(plain)
    # Only the navigation key is left out when absent: the other defaults stay in the dump.
    robot = plain.model_dump(mode="json")["robot_types"][0]
    assert set(robot) == {
        "name", "model_name", "locomotion", "computing", "laser", "odometry_noise",
        "localization",
    }  # fmt: skip
    assert robot["computing"]["clock_ghz"] is None


def _problems(tmp_path: Path, navigation: dict[str, Any]) -> list[str]:
    path = _room(tmp_path, navigation)
    with pytest.raises(MrscoreError) as info:
        load_setup_file(path)
    return [p.line() for p in problems_of(info.value, str(path))]


@pytest.mark.parametrize(
    ("navigation", "field", "words"),
    [
        ({"progress_timeout_s": -1.0}, "progress_timeout_s = -1.0", "greater than 0"),
        ({"blacklist_s": 0.0}, "blacklist_s = 0.0", "greater than 0"),
        ({"blacklist_radius_m": "1"}, "blacklist_radius_m = '1'", "must be a number"),
        ({"max_linear_accel_m_s2": -2.5}, "max_linear_accel_m_s2 = -2.5", "m/s²"),
        ({"max_angular_accel_rad_s2": 0}, "max_angular_accel_rad_s2 = 0", "rad/s²"),
        ({"peers_as_obstacles": "yes"}, "peers_as_obstacles = 'yes'", "true or false"),
        ({"inflation_radius_m": 0.1}, "inflation_radius_m = 0.1", "below the footprint"),
        (
            {"peers_as_obstacles": True, "obstacle_range_m": 40.0},
            "obstacle_range_m = 40.0",
            "beyond the laser's max_range_m",
        ),
        ({"obstacle_range_m": 2.5}, "obstacle_range_m = 2.5", "only with peers_as_obstacles"),
        ({"progres_timeout_s": 3.0}, "progres_timeout_s = 3.0", "did you mean 'progress_"),
    ],
)
def test_bad_navigation_values_are_one_line_problems_naming_the_field(
    tmp_path: Path, navigation: dict[str, Any], field: str, words: str
) -> None:
    lines = _problems(tmp_path, navigation)
    assert len(lines) == 1, lines
    assert f"robot_types.0.navigation.{field}: " in lines[0]
    assert words in lines[0]
    assert "\n" not in lines[0]
