"""A 4 m x 4 m box at 1 m scoring resolution, written into a temporary folder: walls fill the
outer ring of cells and a 2 x 2 room is free, so E is all 16 cells (P = 16 m²), the free-only
region 4 cells. Runs on it are built by hand so every metric can be computed on paper."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import yaml

from mrscore.maps.grid import FREE, OCCUPIED, UNKNOWN, OccupancyGrid
from mrscore.runlog.model import InMemoryMaps, MapSnapshot, RunEvent, RunLog
from mrscore.spec.hashing import setup_hash
from mrscore.spec.loader import load_setup
from mrscore.spec.runlog import RunMeta
from mrscore.spec.setup import Setup
from mrscore.trajectories.trajectory import PoseSource, Trajectory

UN, FR, OC = UNKNOWN, FREE, OCCUPIED
TRUTH = np.array([[OC, OC, OC, OC], [OC, FR, FR, OC], [OC, FR, FR, OC], [OC, OC, OC, OC]], np.int8)

EXTENT = {"x_min_m": 0.0, "y_min_m": 0.0, "x_max_m": 4.0, "y_max_m": 4.0}
GEOMETRY: dict[str, Any] = {
    "kind": "geometry",
    "spec_version": 1,
    "extent": EXTENT,
    "obstacles": [
        {"id": "south", "polygon": [[0.1, 0.1], [3.9, 0.1], [3.9, 0.9], [0.1, 0.9]]},
        {"id": "north", "polygon": [[0.1, 3.1], [3.9, 3.1], [3.9, 3.9], [0.1, 3.9]]},
        {"id": "west", "polygon": [[0.1, 1.1], [0.9, 1.1], [0.9, 2.9], [0.1, 2.9]]},
        {"id": "east", "polygon": [[3.1, 1.1], [3.9, 1.1], [3.9, 2.9], [3.1, 2.9]]},
    ],
}


def setup_body(**protocol: Any) -> dict[str, Any]:
    return {
        "kind": "setup",
        "spec_version": 1,
        "id": "test/box-v1",
        "labels": {"terrain": "box"},
        "robot_types": [
            {
                "name": "bot",
                "locomotion": {
                    "max_linear_speed_m_s": 1.0,
                    "max_angular_speed_rad_s": 3.0,
                    "footprint_radius_m": 0.15,
                },
                "laser": {
                    "beams": 60,
                    "field_of_view_deg": 360,
                    "max_range_m": 4.0,
                    "rate_hz": 5.0,
                },
            }
        ],
        "fleet": {
            "groups": [{"robot_type": "bot", "count": 2}],
            "start": {
                "kind": "explicit",
                "poses": [{"x_m": 1.5, "y_m": 1.5}, {"x_m": 2.5, "y_m": 2.5}],
            },
        },
        "environment": {
            "extent": dict(EXTENT),
            "ground_truth": {"kind": "geometry", "file": "box.geometry.yaml"},
        },
        "protocol": {
            "target_explored_fraction": 0.75,
            "timeout_s": 100.0,
            "sampling_rate_hz": 1.0,
            "scoring_resolution_m": 1.0,
            **protocol,
        },
    }


def write_box(folder: Path, **protocol: Any) -> Setup:
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "box.geometry.yaml").write_text(yaml.safe_dump(GEOMETRY))
    path = folder / "box.setup.yaml"
    path.write_text(yaml.safe_dump(setup_body(**protocol)))
    return load_setup(path)


def known_rows(
    n_rows: int, errors: tuple[tuple[int, int], ...] = (), resolution_m: float = 1.0
) -> OccupancyGrid:
    """The truth with rows >= n_rows unknown and ``errors`` flipped."""
    data = TRUTH.copy()
    data[n_rows:, :] = UN
    for r, c in errors:
        data[r, c] = FR if TRUTH[r, c] == OC else OC
    if resolution_m != 1.0:
        k = round(1.0 / resolution_m)
        data = np.kron(data, np.ones((k, k), np.int8)).astype(np.int8)
    return OccupancyGrid(data, resolution_m)


def traj(
    t: list[float], xy: list[tuple[float, float]], source: PoseSource = "ground_truth"
) -> Trajectory:
    return Trajectory(np.asarray(t, float), np.asarray(xy, float), np.zeros(len(t)), source=source)


SQUARE = [(1.5, 1.5), (1.5, 1.5), (2.5, 1.5), (2.5, 2.5), (1.5, 2.5), (1.5, 1.5)]


def box_run(setup: Setup, **meta: Any) -> RunLog:
    """Two robots: robot_0 walks a 1 m square from t = 1 s to 5 s (ground truth poses),
    robot_1 stays (estimates only). robot_0's maps know 4, 8, 12 cells at 2, 4, 6 s;
    robot_1's one map at 5 s knows 12 cells, one of them wrong."""
    fields: dict[str, Any] = {
        "run_id": "box-0",
        "setup_id": setup.id,
        "setup_hash": setup_hash(setup),
        "robots": ("robot_0", "robot_1"),
        "seed": 3,
        "run_index": 0,
        "algorithm": {"explorer": "nearest_frontier", "merger": "greedy"},
    }
    fields.update(meta)
    snaps = [
        MapSnapshot(2.0, "robot_0", known_rows(1)),
        MapSnapshot(4.0, "robot_0", known_rows(2)),
        MapSnapshot(6.0, "robot_0", known_rows(3)),
        MapSnapshot(5.0, "robot_1", known_rows(3, errors=((1, 1),))),
    ]
    trajectories: dict[str, dict[PoseSource, Trajectory]] = {
        "robot_0": {"ground_truth": traj([0, 1, 2, 3, 4, 5], SQUARE)},
        "robot_1": {"estimate": traj([0, 6], [(2.5, 2.5), (2.5, 2.5)], "estimate")},
    }
    return RunLog(
        RunMeta.model_validate(fields),
        trajectories,
        InMemoryMaps(snaps),
        [RunEvent(3.0, "collision", "robot_0")],
    )
