"""The sample recording in docs/examples/maze-n2: small, reproducible, and one run in all forms."""

from __future__ import annotations

import importlib.util
import math
from pathlib import Path

import numpy as np
import pytest

import mrscore
from mrscore.adapters.bags import list_topics
from mrscore.validate import validate_paths

REPO = Path(__file__).resolve().parents[2]
EXAMPLES = REPO / "docs" / "examples"
SAMPLE = EXAMPLES / "maze-n2"
SETUP = "paper2015/maze-n2-v1"


def _files(folder: Path) -> dict[str, bytes]:
    return {str(p.relative_to(folder)): p.read_bytes() for p in folder.rglob("*") if p.is_file()}


def test_the_sample_is_small() -> None:
    total = sum(len(b) for b in _files(SAMPLE).values())
    assert total < 400 * 1024, f"{total} bytes"


@pytest.mark.slow
def test_the_script_makes_the_committed_files(tmp_path: Path) -> None:
    spec = importlib.util.spec_from_file_location("make_examples", EXAMPLES / "make_examples.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    out = module.main(tmp_path / "maze-n2")
    made, committed = _files(out), _files(SAMPLE)
    assert sorted(made) == sorted(committed)
    assert [name for name in made if made[name] != committed[name]] == []


def test_the_examples_folder_validates() -> None:
    # the two-rooms setup and geometry, and the three maps; the bag's metadata.yaml is data
    report = validate_paths([EXAMPLES])
    assert report.errors == [] and report.warnings == []
    assert len(report.files) == 5


@pytest.mark.parametrize("bag", ["run.bag", "rosbag2_run"])
def test_the_bags_hold_what_the_profiles_read(bag: str) -> None:
    topics = list_topics(SAMPLE / bag)
    assert set(topics) == {"/tf", "/map", "/robot_0/map", "/robot_1/map"}
    assert topics["/tf"].endswith("TFMessage")
    assert topics["/map"].endswith("OccupancyGrid")


def _path_length(tum: Path) -> float:
    """The planar path length of a TUM file, computed here from its text."""
    rows = [
        [float(v) for v in line.split()]
        for line in tum.read_text().splitlines()
        if line.strip() and not line.startswith("#")
    ]
    xy = np.array(rows)[:, 1:3]
    return float(np.hypot(*np.diff(xy, axis=0).T).sum())


def test_bags_and_files_are_one_run() -> None:
    ros1 = mrscore.score_files(
        SETUP, bags=[SAMPLE / "run.bag"], profile="explore_lite_multirobot_map_merge"
    ).card
    ros2 = mrscore.score_files(
        SETUP, bags=[SAMPLE / "rosbag2_run"], profile="m_explore_ros2_slam_toolbox"
    ).card
    files = mrscore.score_files(
        SETUP,
        maps=[str(SAMPLE / "final_map.yaml")],
        trajectories=[(r, str(SAMPLE / f"{r}.tum")) for r in ("robot_0", "robot_1")],
    ).card
    cost = _path_length(SAMPLE / "robot_0.tum") + _path_length(SAMPLE / "robot_1.tum")
    for card in (ros1, ros2, files):
        assert math.isclose(card.metrics["exploration_cost"].value, cost, rel_tol=1e-9)
    completeness = [c.metrics["map_completeness"].value for c in (ros1, ros2, files)]
    assert completeness[0] == completeness[1] == completeness[2]
    # a short run: about a quarter of the maze, not nothing and not all
    assert 0.1 < completeness[0] < 0.5
    # the bags have map history, the single final map has none
    assert ros1.metrics["exploration_time"].value == ros2.metrics["exploration_time"].value
    assert files.metrics["exploration_time"].value is None
