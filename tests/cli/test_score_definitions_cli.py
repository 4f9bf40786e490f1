"""Metric definitions v2 through ``mrscore score`` as a user runs it, on files the ROS tools
write: map_server ground truths and maps (map_saver's PGM + YAML) and a ROS 2 bag written with
the rosbags writer. Every expected value is counted by hand in the comments.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "adapters"))
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "scoring"))
from bag_factory import RECORD_START_NS, Scene, grid_msg, odom_msg, write_bag


def write_pgm(path: Path, classes: np.ndarray) -> None:
    """A map_saver image: 254 free, 0 occupied, 205 unknown; row 0 is the top (north) row."""
    pixels = np.full(classes.shape, 205, np.uint8)
    pixels[classes == 0] = 254
    pixels[classes == 100] = 0
    rows, cols = pixels.shape
    path.write_bytes(f"P5\n{cols} {rows}\n255\n".encode() + np.flipud(pixels).tobytes())


def write_map(folder: Path, name: str, classes: np.ndarray, resolution_m: float) -> Path:
    """``classes`` (row 0 = south) as ``name``.pgm + ``name``.yaml, as map_saver writes them."""
    write_pgm(folder / f"{name}.pgm", classes)
    path = folder / f"{name}.yaml"
    path.write_text(
        f"image: {name}.pgm\nresolution: {resolution_m:.6f}\n"
        "origin: [0.000000, 0.000000, 0.000000]\nnegate: 0\n"
        "occupied_thresh: 0.65\nfree_thresh: 0.196\n\n"
    )
    return path


def write_setup(
    folder: Path,
    ground_truth: str,
    extent: tuple[float, float],
    start: tuple[float, float] = (0.5, 0.5),
    **protocol: Any,
) -> Path:
    body = {
        "kind": "setup",
        "spec_version": 1,
        "id": "test/room-v1",
        "robot_types": [
            {
                "name": "bot",
                "locomotion": {
                    "max_linear_speed_m_s": 1.2,
                    "max_angular_speed_rad_s": 3.0,
                    "footprint_radius_m": 0.2,
                },
                "laser": {
                    "beams": 90,
                    "field_of_view_deg": 180,
                    "max_range_m": 4.0,
                    "rate_hz": 5.0,
                },
            }
        ],
        "fleet": {
            "groups": [{"robot_type": "bot", "count": 1}],
            "start": {"kind": "explicit", "poses": [{"x_m": start[0], "y_m": start[1]}]},
        },
        "environment": {
            "extent": {"x_min_m": 0.0, "y_min_m": 0.0, "x_max_m": extent[0], "y_max_m": extent[1]},
            "ground_truth": {"kind": "occupancy_map", "yaml": ground_truth},
        },
        "protocol": {
            "target_explored_fraction": 0.99,
            "timeout_s": 2000.0,
            "sampling_rate_hz": 5.0,
            "scoring_resolution_m": 1.0,
            **protocol,
        },
    }
    path = folder / "room.setup.yaml"
    path.write_text(yaml.safe_dump(body))
    return path


def score(*args: str) -> tuple[dict[str, Any], str]:
    done = subprocess.run(
        [sys.executable, "-m", "mrscore", "score", *args, "--json"],
        capture_output=True,
        text=True,
        check=False,
    )
    assert done.returncode == 0, done.stderr
    doc: dict[str, Any] = json.loads(done.stdout)
    return doc, done.stderr


def anti_diagonal(n: int) -> np.ndarray:
    """n x n FREE cells with a wall one cell thick on the anti-diagonal (row + col = n - 1)."""
    g = np.zeros((n, n), np.int8)
    r = np.arange(n)
    g[r, n - 1 - r] = 100
    return g


def reachable_side(g: np.ndarray) -> np.ndarray:
    """The map of the side of the anti-diagonal wall that holds (0, 0), the wall included;
    the far side unknown."""
    n = g.shape[0]
    rows, cols = np.indices(g.shape)
    out = np.full(g.shape, -1, np.int8)
    near = rows + cols <= n - 1
    out[near] = g[near]
    return out


@pytest.mark.parametrize(
    ("truth_resolution_m", "map_resolution_m"),
    [(1.0, 1.0), (0.5, 1.0), (1.0, 0.5)],
    ids=["1 m", "ground truth at 0.5 m scored at 1 m", "map at 0.5 m scored at 1 m"],
)
def test_a_one_pixel_diagonal_wall_closes(
    tmp_path: Path, truth_resolution_m: float, map_resolution_m: float
) -> None:
    # A 10 m x 10 m map_server ground truth with a one-pixel anti-diagonal wall. The start
    # (0.5, 0.5) m sees the 45 free cells below the wall and the 10 wall cells: P = 55 m²
    # (v1 leaked through the diagonal, P = 100 m², and at 0.5 m the wall vanished at 1 m).
    # The explored map is a perfect map of that side, at 1 m or at 0.5 m: a 0.5 m map must
    # keep its thin wall on the 1 m grid too.
    k = round(1.0 / truth_resolution_m)
    gt = write_map(tmp_path, "truth", anti_diagonal(10 * k), truth_resolution_m)
    setup = write_setup(tmp_path, gt.name, (10.0, 10.0))
    n = round(10 / map_resolution_m)
    explored = write_map(tmp_path, "explored", reachable_side(anti_diagonal(n)), map_resolution_m)
    doc, _ = score("--setup", str(setup), "--map", str(explored))
    m = doc["metrics"]
    assert m["explorable_area"] == 55.0
    assert m["map_completeness"] == 1.0
    assert m["map_quality"] == 1.0
    assert doc["status"] == "success"


def _corridor() -> np.ndarray:
    # 10 m x 4 m at 1 m: a ring of walls around an 8 x 2 corridor: E = 16 free + 24 walls.
    g = np.full((4, 10), 100, np.int8)
    g[1:3, 1:9] = 0
    return g


def _known_first(truth: np.ndarray, n: int) -> np.ndarray:
    """The truth with only its first ``n`` cells in column-major order known (west first)."""
    out = np.full(truth.shape, -1, np.int8)
    cols, rows = np.unravel_index(np.arange(n), truth.T.shape)
    out[rows, cols] = truth[rows, cols]
    return out


def test_a_failed_run_stops_at_the_timeout(tmp_path: Path) -> None:
    # One robot drives at 1 m/s from t = 0 along the corridor and back (1.5 <-> 8.5 m) until
    # t = 30 s; the merged map knows 23 of the 40 cells of E at 20 s and 33 at 30 s. With a
    # 20 s timeout the run stops at t0 + 20 s: cost 20 m, completeness 23/40 = 0.575 (v1:
    # 30 m and 33/40 = 0.825 from the part of the log after the timeout).
    truth = _corridor()
    gt = write_map(tmp_path, "truth", truth, 1.0)
    setup = write_setup(tmp_path, gt.name, (10.0, 4.0), (1.5, 1.5), timeout_s=20.0)

    scene = Scene()
    origin = (0.0, 0.0, 0.0)
    base_s = RECORD_START_NS * 1e-9
    for i in range(301):  # 0 .. 30 s at 10 Hz
        t = i * 0.1
        leg = t % 14.0  # 7 m east, then 7 m west
        x = 1.5 + (leg if leg <= 7.0 else 14.0 - leg)
        ns = RECORD_START_NS + round(t * 1e9)
        scene.add(
            "/robot_0/odom", "nav_msgs/msg/Odometry", ns, odom_msg(x, 1.5, 0.0, base_s + t, "map")
        )
    for t, n in ((20.0, 23), (30.0, 33)):
        ns = RECORD_START_NS + round(t * 1e9) + 7
        msg = grid_msg(_known_first(truth, n), 1.0, origin, base_s + t, "map")
        scene.add("/map", "nav_msgs/msg/OccupancyGrid", ns, msg)
    bag = write_bag(tmp_path / "run", scene, "mcap")

    doc, _ = score(
        "--setup", str(setup), "--bag", str(bag), "--profile", "explore_lite_multirobot_map_merge"
    )
    m = doc["metrics"]
    assert doc["status"] == "failed"
    assert m["exploration_cost"] == pytest.approx(20.0, abs=1e-9)
    assert m["map_completeness"] == pytest.approx(0.575)
    assert m["map_quality"] == pytest.approx(0.575)
    assert m["exploration_time"] == 20.0  # censored at the timeout


def test_times_print_at_the_clock_s_precision(tmp_path: Path) -> None:
    # The corridor explored fully at 2.7 s (a map at 0.1 s steps): the exploration time is
    # 2.7 - 0.2 = 2.5 s exactly, not a float32 or float64 neighbour. Header stamps are exact
    # integer nanoseconds of a real epoch (1.7e9 s, where a float second resolves 2.4e-7 s).
    truth = _corridor()
    gt = write_map(tmp_path, "truth", truth, 1.0)
    setup = write_setup(tmp_path, gt.name, (10.0, 4.0), (1.5, 1.5))
    scene = Scene()
    for i in range(40):
        t = i * 0.1
        x = 1.5 + max(0.0, t - 0.2)
        ns = RECORD_START_NS + round(t * 1e9)
        scene.add("/robot_0/odom", "nav_msgs/msg/Odometry", ns, odom_msg(x, 1.5, 0.0, ns, "map"))
    for t, n in ((1.3, 20), (2.7, 40)):
        ns = RECORD_START_NS + round(t * 1e9)
        msg = grid_msg(_known_first(truth, n), 1.0, (0.0, 0.0, 0.0), ns, "map")
        scene.add("/map", "nav_msgs/msg/OccupancyGrid", ns + 7, msg)
    bag = write_bag(tmp_path / "run", scene, "mcap")
    doc, _ = score(
        "--setup", str(setup), "--bag", str(bag), "--profile", "explore_lite_multirobot_map_merge"
    )
    assert doc["status"] == "success"
    assert repr(doc["metrics"]["exploration_time"]) == "2.5"


def test_doors_the_schedule_opens_are_part_of_the_region(tmp_path: Path) -> None:
    # The office's eight doors are closed at t = 0 and all open by t = 450 s, within the
    # 2000 s protocol: E is the whole floor, not the start corridor. Counted independently:
    # scipy's 4-connected labelling of the floor rasterised with every door open, plus the
    # walls 8-adjacent to it.
    from scipy import ndimage

    from mrscore.adapters.ground_truth import load_ground_truth
    from mrscore.maps.ground_truth import start_cells
    from mrscore.setups.registry import default_registry

    setup = default_registry().get("dynamic/office-doors-n4-v1")
    gt = load_ground_truth(setup)
    res = setup.protocol.scoring_resolution_m
    grid = gt.grid(res, frozenset(gt.doors))
    classes = np.asarray(grid.data)
    labels, _ = ndimage.label(classes == 0)
    starts = start_cells(setup, grid)
    free = np.isin(labels, [labels[r, c] for r, c in starts])
    walls = ndimage.binary_dilation(free, structure=np.ones((3, 3), bool)) & (classes == 100)
    expected_m2 = float((free | walls).sum()) * res * res

    done = subprocess.run(
        [sys.executable, "-m", "mrscore", "setups", "describe", setup.id, "--json"],
        capture_output=True,
        text=True,
        check=True,
    )
    described = json.loads(done.stdout)["explorable_area_m2"]
    closed = ndimage.label(np.asarray(gt.grid(res, gt.initially_open).data) == 0)[0]
    start_room_m2 = float(np.isin(closed, [closed[r, c] for r, c in starts]).sum()) * res * res
    assert described == pytest.approx(expected_m2)
    assert described > 2 * start_room_m2


def test_trajectories_alone_score_the_cost_with_a_warning(tmp_path: Path) -> None:
    # A robot walks 2 m in the corridor; no map is given: cost 2 m, map metrics null, exit 0,
    # and one warning line says what is missing.
    truth = _corridor()
    gt = write_map(tmp_path, "truth", truth, 1.0)
    setup = write_setup(tmp_path, gt.name, (10.0, 4.0), (1.5, 1.5))
    tum = tmp_path / "robot_0.tum"
    tum.write_text("0 1.5 1.5 0 0 0 0 1\n1 2.5 1.5 0 0 0 0 1\n2 3.5 1.5 0 0 0 0 1\n")
    doc, stderr = score("--setup", str(setup), "--trajectory", str(tum))
    assert doc["status"] == "unknown"
    assert doc["metrics"]["exploration_cost"] == pytest.approx(2.0)
    assert doc["metrics"]["map_quality"] is None
    assert doc["reasons"]["map_quality"] == "the run has no map"
    lines = [line for line in stderr.splitlines() if line.strip()]
    assert len(lines) == 1 and lines[0].startswith("mrscore: warning: the run has no map")


def test_a_stored_scorecard_of_an_older_definition_is_named(tmp_path: Path) -> None:
    # A RunLog folder whose scorecard.json holds version-1 values: rescoring it says so.
    from scoring_world import box_run, write_box

    from mrscore.adapters.trajectory_files import AdapterWarning
    from mrscore.runlog.io import write_runlog
    from mrscore.scoring.foreign import score_foreign
    from mrscore.scoring.score import score_run, write_scorecard

    setup = write_box(tmp_path / "box")
    run = box_run(setup)
    folder = tmp_path / "run"
    write_runlog(run, folder)
    card = score_run(run, setup)
    old = {k: v.model_copy(update={"version": 1}) for k, v in card.metrics.items()}
    write_scorecard(card.model_copy(update={"metrics": old}), folder / "scorecard.json")
    with pytest.warns(AdapterWarning, match=r"computed under an older metric definition"):
        score_foreign(setup, runlog_dir=folder)
