"""The shipped reference setup database: every setup loads, its ground truth rasterises and
every robot starts in free, reachable space clear of walls."""

from __future__ import annotations

import functools

import numpy as np
import pytest
from scipy import ndimage

from mrscore.adapters.ground_truth import load_ground_truth
from mrscore.maps.ground_truth import GroundTruth, start_cells
from mrscore.maps.regions import explorable_region
from mrscore.resources import data_dir
from mrscore.setups.registry import SetupDatabase
from mrscore.spec.setup import Setup

FAMILIES = (
    "paper2015",
    "paper2015-testbed",
    "mazes",
    "office",
    "fields",
    "large",
    "hetero",
    "comms",
    "dynamic",
)


@functools.cache
def registry() -> SetupDatabase:
    return SetupDatabase()


@functools.cache
def clearance_m(gt: GroundTruth, res: float, doors: frozenset[str]) -> np.ndarray:
    grid = gt.grid(res, doors)
    return ndimage.distance_transform_edt(grid.data == 0) * res


def test_database_loads_without_errors() -> None:
    assert registry().load_errors == []
    families = {i.split("/")[0] for i in registry().ids()}
    assert set(FAMILIES) <= families


def test_database_is_small_on_disk() -> None:
    root = data_dir("reference_setups")
    total = sum(p.stat().st_size for p in root.rglob("*") if p.is_file())
    assert total < 1_000_000


def test_testbed_family_is_the_paper_sweep_with_the_testbed_navigation() -> None:
    from mrscore.resources import resolve_setup_path
    from mrscore.spec.hashing import setup_hash
    from mrscore.spec.setup import ScanMatching

    sweep = registry().sweep("paper2015-testbed/sweep-v1")
    assert sweep.size == 120
    for terrain in ("loop", "cross", "zigzag", "maze"):
        for n in (1, 11, 30):
            ideal = registry().get(f"paper2015/{terrain}-n{n}-v1")
            testbed = registry().get(f"paper2015-testbed/{terrain}-n{n}-v1")
            nav = testbed.robot_types[0].navigation
            assert nav is not None and ideal.robot_types[0].navigation is None
            # The testbed's parameter files: explore, TrajectoryPlannerROS, costmaps.
            assert (nav.progress_timeout_s, nav.max_linear_accel_m_s2) == (3.0, 2.5)
            assert (nav.max_angular_accel_rad_s2, nav.peers_as_obstacles) == (3.2, True)
            assert (nav.obstacle_range_m, nav.inflation_radius_m) == (2.5, 0.55)
            # Everything else is the idealised setup's: the same terrain, fleet and protocol.
            # The pose each robot maps at: a scan-matching estimate, as the testbed's gmapping.
            assert testbed.robot_types[0].localization == "scan_matching"
            # Its drift is written out, the documented defaults (docs/simulator.md).
            assert testbed.robot_types[0].scan_matching == ScanMatching()
            bare = testbed.robot_types[0].model_copy(
                update={"navigation": None, "localization": "perfect", "scan_matching": None}
            )
            assert bare == ideal.robot_types[0]
            assert testbed.fleet == ideal.fleet and testbed.protocol == ideal.protocol
            assert (
                resolve_setup_path(
                    testbed.base_dir, testbed.environment.ground_truth.file
                ).resolve()
                == resolve_setup_path(ideal.base_dir, ideal.environment.ground_truth.file).resolve()
            )
            assert setup_hash(testbed) != setup_hash(ideal)


def test_paper_sweep() -> None:
    sweep = registry().sweep("paper2015/sweep-v1")
    assert sweep.size == 120
    ids = registry().ids()
    for terrain in ("loop", "cross", "zigzag", "maze"):
        for n in (1, 11, 30):
            assert f"paper2015/{terrain}-n{n}-v1" in ids
    setup = registry().get("paper2015/maze-n30-v1")
    robot = setup.robot_types[0]
    assert (robot.laser.beams, robot.laser.field_of_view_deg, robot.laser.max_range_m) == (
        180,
        180.0,
        30.0,
    )
    assert (robot.locomotion.max_linear_speed_m_s, robot.locomotion.max_angular_speed_rad_s) == (
        1.2,
        5.24,
    )
    assert (robot.odometry_noise.position_std_m, robot.odometry_noise.rotation_std_rad) == (
        0.022,
        0.02,
    )
    p = setup.protocol
    assert (p.target_explored_fraction, p.timeout_s, p.runs, p.sampling_rate_hz) == (
        0.99,
        2000.0,
        5,
        5.0,
    )
    assert p.seeds is not None and len(p.seeds) >= p.runs
    assert setup.fleet.communication.range_m == 200.0
    poses = setup.start_poses()
    assert [(q.x_m, q.y_m) for q in poses[:2]] == [(-38.0, 38.0), (-38.0, 36.0)]
    assert poses[-1].y_m == 38.0 - 2 * 29
    assert sweep.algorithms is not None
    assert sweep.algorithms.explorers == ("nearest_frontier",)
    assert sweep.algorithms.mergers == ("greedy", "probabilistic")
    assert sweep.description is not None and "transcri" in sweep.description


@pytest.mark.parametrize("setup_id", sorted(registry().ids()))
def test_every_start_is_free_reachable_and_clear(setup_id: str) -> None:
    setup: Setup = registry().get(setup_id)
    assert setup.description, "every reference setup explains why it exists"
    assert setup.protocol.seeds is not None, "reference setups use fixed seeds"
    gt = load_ground_truth(setup)
    res = setup.protocol.scoring_resolution_m
    grid = gt.grid(res, gt.initially_open)
    cells = start_cells(setup, grid)
    region = explorable_region(grid.data, cells, "free")
    clear = clearance_m(gt, res, gt.initially_open)
    for (robot_id, robot), cell in zip(setup.robots(), cells, strict=True):
        assert region[cell], f"{robot_id} starts outside the free explorable space"
        # The footprint fits: the distance to the nearest wall cell exceeds its radius.
        assert clear[cell] >= robot.locomotion.footprint_radius_m, robot_id
    # Every robot shares the first robot's region (no robot is walled in on its own).
    assert region.sum() == explorable_region(grid.data, cells[:1], "free").sum()
