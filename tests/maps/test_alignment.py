"""Alignment of a foreign map to the ground truth: known transforms are recovered."""

from __future__ import annotations

import math

import numpy as np
import pytest

from mrscore.maps.alignment import (
    Alignment,
    apply_alignment,
    estimate_alignment,
    occupied_points,
)
from mrscore.maps.grid import OccupancyGrid


def _ground_truth() -> OccupancyGrid:
    """A 30 m x 20 m floor with an irregular set of inner walls (no symmetry)."""
    d = np.zeros((200, 300), np.int8)
    d[0, :] = d[-1, :] = 100
    d[:, 0] = d[:, -1] = 100
    d[:120, 100] = 100
    d[80:, 200] = 100
    d[50, 200:260] = 100
    d[150, 20:80] = 100
    d[120:160, 240] = 100
    return OccupancyGrid(d, 0.1, (-5.0, -3.0, 0.0))


def _foreign(gt: OccupancyGrid, true: Alignment, *, keep_from: float = 0.0) -> OccupancyGrid:
    """The ground truth's walls seen from another frame, re-rasterised on an axis-aligned
    grid of that frame (so cells do not line up), optionally only partly explored."""
    pts = occupied_points(gt)
    c, s = math.cos(-true.yaw_rad), math.sin(-true.yaw_rad)
    local = (pts - np.array([true.x_m, true.y_m])) @ np.array([[c, -s], [s, c]]).T
    res = gt.resolution_m
    lo = local.min(axis=0) - 1.0
    idx = np.floor((local - lo) / res).astype(int)
    data = np.full(tuple(idx.max(axis=0)[::-1] + 10), -1, np.int8)
    data[idx[:, 1], idx[:, 0]] = 100
    data[:, : int(keep_from * data.shape[1])] = -1
    return OccupancyGrid(data, res, (float(lo[0]), float(lo[1]), 0.0))


@pytest.mark.parametrize(
    "true",
    [
        Alignment(2.3, -1.7, math.radians(37.0)),
        Alignment(-4.0, 6.5, math.radians(-121.0)),
        Alignment(0.35, 0.2, math.radians(3.0)),
    ],
)
def test_recovers_known_transform_within_a_cell_and_a_degree(true: Alignment) -> None:
    gt = _ground_truth()
    foreign = _foreign(gt, true, keep_from=0.3)
    got = estimate_alignment(foreign, gt)
    assert math.hypot(got.x_m - true.x_m, got.y_m - true.y_m) < gt.resolution_m
    dyaw = math.atan2(math.sin(got.yaw_rad - true.yaw_rad), math.cos(got.yaw_rad - true.yaw_rad))
    assert abs(math.degrees(dyaw)) < 1.0
    assert got.residual_m < gt.resolution_m
    assert got.inlier_fraction > 0.95


def test_apply_alignment_moves_the_origin_not_the_cells() -> None:
    gt = _ground_truth()
    true = Alignment(1.0, 2.0, math.radians(90.0))
    foreign = _foreign(gt, true)
    moved = apply_alignment(foreign, true)
    assert moved.data is foreign.data
    # the cell centres of the moved map's walls lie on the ground truth's walls
    after = occupied_points(moved)
    truth = occupied_points(gt)
    from scipy.spatial import cKDTree

    d, _ = cKDTree(truth).query(after)
    assert float(np.sqrt(np.mean(d * d))) < gt.resolution_m
    assert moved.origin[2] == pytest.approx(math.radians(90.0))


def test_identity_on_the_ground_truth_itself() -> None:
    gt = _ground_truth()
    got = estimate_alignment(gt, gt)
    assert abs(got.x_m) < 1e-6 and abs(got.y_m) < 1e-6 and abs(got.yaw_rad) < 1e-6
    assert got.residual_m == pytest.approx(0.0, abs=1e-9)
    assert got.inlier_fraction == 1.0


def test_map_without_walls_cannot_be_aligned() -> None:
    gt = _ground_truth()
    empty = OccupancyGrid(np.zeros((10, 10), np.int8), 0.1)
    with pytest.raises(ValueError, match="the map has no occupied cell"):
        estimate_alignment(empty, gt)
