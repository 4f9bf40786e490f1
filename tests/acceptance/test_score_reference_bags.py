"""Issue-level acceptance: ``mrscore score`` gives the paper's five metrics for a two-robot run
recorded as a ROS 1 bag and as ROS 2 bags (sqlite3 and mcap), against the reference setup
``paper2015/loop-n2-v1``, and they equal values computed by hand from the scene.

The scene (header stamps equal record times, seconds from the start of the bag):

- ``robot_0`` stands at (-38, 38) until t = 1 s, then drives along +x at 0.5 m/s;
  ``robot_1`` stands at (-38, 36) until t = 2 s, then does the same. Odometry at 10 Hz.
- ``/robot_0/map`` at t = 1 s knows the west half of the ground truth (x < 0), at t = 11 s all
  of it; ``/robot_1/map`` at t = 1 s knows the east half. Maps are exact copies of the
  ground-truth cells, in the ground truth's frame.
- The merged ``/map`` at t = 11 s knows every cell but the five columns of the east edge
  (x > 39 m), ten corridor cells of it wrongly occupied; at t = 15 s it knows the east edge
  too. The robots keep driving until t = 15 s.

By hand, with P = |E|·a the explorable area (a = 0.04 m²), every metric at the end of the
run t_end = 11 s (robot_0's map reaches 99 % then; what comes after is ignored):
exploration time = 11 - 1 = 10 s (motion starts at t = 1 s); cost = 0.5·(11 - 1) +
0.5·(11 - 2) = 9.5 m (paths up to t_end, not to 15 s); completeness = M/P with M the area of
E outside the east edge (the merged map at 11 s; the edge known at 15 s comes too late);
quality = (M - 10·a)/P; efficiency = M/9.5 m² per m.

P is counted here independently of the scorer's region code: scipy's 4-connected labelling
of the free cells from the start cells, plus the occupied cells 8-adjacent to them.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "adapters"))
from bag_factory import RECORD_START_NS, Scene, grid_msg, odom_msg, write_bag

from mrscore.adapters.ground_truth import load_ground_truth
from mrscore.maps.ground_truth import start_cells
from mrscore.setups.registry import default_registry

SETUP_ID = "paper2015/loop-n2-v1"
RESOLUTION_M = 0.2
CELL_AREA_M2 = RESOLUTION_M * RESOLUTION_M
WRONG_CELLS = 10


def _ns(t_s: float) -> int:
    return RECORD_START_NS + round(t_s * 1e9)


def _explorable_by_scipy(classes: np.ndarray, starts: list[tuple[int, int]]) -> np.ndarray:
    from scipy import ndimage

    labels, _ = ndimage.label(classes == 0)  # the default structure: 4-connected
    free = np.isin(labels, [labels[r, c] for r, c in starts if labels[r, c] > 0])
    walls = ndimage.binary_dilation(free, structure=np.ones((3, 3), bool)) & (classes == 100)
    out: np.ndarray = free | walls
    return out


EAST_EDGE_COLS = 5


def _scene() -> tuple[Scene, float, float]:
    setup = default_registry().get(SETUP_ID)
    truth = load_ground_truth(setup).grid(RESOLUTION_M)
    classes = np.asarray(truth.data, dtype=np.int8)
    region = _explorable_by_scipy(classes, start_cells(setup, truth))
    p_m2 = float(region.sum()) * CELL_AREA_M2
    m_m2 = float(region[:, :-EAST_EDGE_COLS].sum()) * CELL_AREA_M2
    origin = truth.origin
    half = classes.shape[1] // 2
    west = np.full_like(classes, -1)
    west[:, :half] = classes[:, :half]
    east = np.full_like(classes, -1)
    east[:, half:] = classes[:, half:]
    merged = classes.copy()
    # Ten free cells of the west corridor (x = -36 m), read as occupied by the merged map.
    rows = np.arange(150, 150 + WRONG_CELLS)
    assert (merged[rows, 20] == 0).all() and region[rows, 20].all()
    merged[rows, 20] = 100
    merged_early = merged.copy()
    merged_early[:, -EAST_EDGE_COLS:] = -1

    scene = Scene()
    t_s = 0.0
    for i in range(151):  # 0 .. 15 s at 10 Hz
        t_s = i * 0.1
        for k, (y, start_s) in enumerate(((38.0, 1.0), (36.0, 2.0))):
            x = -38.0 + 0.5 * max(0.0, t_s - start_s)
            scene.add(
                f"/robot_{k}/odom",
                "nav_msgs/msg/Odometry",
                _ns(t_s) + k,
                odom_msg(x, y, 0.0, RECORD_START_NS * 1e-9 + t_s, "world"),
            )

    def add_map(topic: str, data: np.ndarray, t: float) -> None:
        stamp = RECORD_START_NS * 1e-9 + t
        build = grid_msg(data, RESOLUTION_M, origin, stamp, "world")
        scene.add(topic, "nav_msgs/msg/OccupancyGrid", _ns(t) + 7, build)

    add_map("/robot_0/map", west, 1.0)
    add_map("/robot_1/map", east, 1.0)
    add_map("/robot_0/map", classes, 11.0)
    add_map("/map", merged_early, 11.0)
    add_map("/map", merged, 15.0)
    return scene, p_m2, m_m2


@pytest.fixture(scope="module")
def scene() -> tuple[Scene, float, float]:
    return _scene()


@pytest.mark.parametrize("kind", ["ros1", "sqlite3", "mcap"])
def test_bag_of_a_two_robot_run_scores_as_computed_by_hand(
    kind: str, scene: tuple[Scene, float, float], tmp_path: Path
) -> None:
    recorded, p_m2, m_m2 = scene
    bag = write_bag(tmp_path / ("run.bag" if kind == "ros1" else "run"), recorded, kind)
    done = subprocess.run(
        [
            sys.executable,
            "-m",
            "mrscore",
            "score",
            "--setup",
            SETUP_ID,
            "--bag",
            str(bag),
            "--profile",
            "explore_lite_multirobot_map_merge",
            "--json",
        ],
        capture_output=True,
        text=True,
        check=False,
    )
    assert done.returncode == 0, done.stderr
    doc = json.loads(done.stdout)
    assert doc["setup_id"] == SETUP_ID
    m = doc["metrics"]
    assert m["exploration_time"] == pytest.approx(10.0, abs=1e-6)
    assert m["exploration_cost"] == pytest.approx(9.5, abs=1e-6)
    assert m_m2 < p_m2
    assert m["map_completeness"] == pytest.approx(m_m2 / p_m2)
    assert m["map_quality"] == pytest.approx((m_m2 - WRONG_CELLS * CELL_AREA_M2) / p_m2)
    assert m["exploration_efficiency"] == pytest.approx(m_m2 / 9.5)
    assert doc["status"] == "success"
