"""Path lengths and the start of motion."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from mrscore.metrics.paths import fleet_motion_start_s, motion_start_s, path_length_m
from mrscore.trajectories.trajectory import Trajectory


def traj(
    t: list[float] | np.ndarray,
    xy: list[list[float]] | np.ndarray,
    yaw: list[float] | np.ndarray | None = None,
) -> Trajectory:
    t_arr = np.asarray(t, dtype=float)
    yaw_arr = np.zeros(t_arr.size) if yaw is None else np.asarray(yaw, dtype=float)
    return Trajectory(t_arr, np.asarray(xy, dtype=float), yaw_arr)


def test_a_unit_square_is_four_metres() -> None:
    corners = np.array([[0, 0], [1, 0], [1, 1], [0, 1], [0, 0]], dtype=float)
    # Ten poses per side, so the length is a sum over many segments.
    pts = np.concatenate(
        [np.linspace(a, b, 10, endpoint=False) for a, b in itertools.pairwise(corners)]
        + [corners[-1:]]
    )
    tr = traj(np.arange(len(pts)), pts)
    assert path_length_m(tr) == pytest.approx(4.0)


def test_bounds_inside_segments_are_interpolated() -> None:
    t = np.arange(11.0)
    tr = traj(t, np.stack([t, np.zeros_like(t)], axis=1))
    assert path_length_m(tr, 2.5, 7.25) == pytest.approx(4.75)
    assert path_length_m(tr, -5.0, 100.0) == pytest.approx(10.0)
    assert path_length_m(tr, 7.0, 7.0) == 0.0
    assert path_length_m(tr, 20.0, 30.0) == 0.0
    assert path_length_m(traj([0.0], [[1.0, 1.0]])) == 0.0


def test_a_million_poses_sum_exactly() -> None:
    n = 1_000_000
    t = np.arange(n, dtype=float) * 0.01
    xy = np.stack([np.cos(t), np.sin(t)], axis=1) * 2.0
    # A circle of radius 2 m walked for t[-1] radians: 2 * t[-1] m up to the chord error.
    assert path_length_m(traj(t, xy)) == pytest.approx(2.0 * t[-1], rel=1e-4)


def test_motion_starts_at_the_last_pose_at_rest() -> None:
    tr = traj([0, 1, 2, 3, 4], [[0, 0], [0.005, 0], [0, 0], [0.5, 0], [1, 0]])
    assert motion_start_s(tr) == 2.0


def test_turning_on_the_spot_is_moving() -> None:
    tr = traj([0, 1, 2], [[0, 0]] * 3, [0.0, 0.0, 0.5])
    assert motion_start_s(tr) == 1.0


def test_heading_noise_across_pi_is_not_moving() -> None:
    tr = traj([0, 1, 2], [[0, 0]] * 3, [math.pi - 0.001, -math.pi + 0.001, math.pi])
    assert motion_start_s(tr) is None


def test_fleet_t0_is_the_first_robot_to_move() -> None:
    still = traj([0, 10], [[0, 0], [0, 0]])
    late = traj([0, 5, 6], [[0, 0], [0, 0], [1, 0]])
    early = traj([1, 3, 4], [[2, 2], [2, 2], [2, 3]])
    assert fleet_motion_start_s({"a": still, "b": late, "c": early}) == 3.0
    assert fleet_motion_start_s({"a": still}) is None


def _length_at_once(tr: Trajectory, start_s: float, stop_s: float) -> float:
    """The path length as one expression over the whole trajectory (the reference)."""
    t = tr.t_s
    if t.shape[0] < 2 or stop_s <= start_s:
        return 0.0
    lo, hi = max(start_s, float(t[0])), min(stop_s, float(t[-1]))
    if hi <= lo:
        return 0.0
    i0, i1 = int(np.searchsorted(t, lo, side="right")), int(np.searchsorted(t, hi, side="left"))
    x, y = tr.xy_m[:, 0], tr.xy_m[:, 1]
    xs = np.concatenate(([np.interp(lo, t, x)], x[i0:i1], [np.interp(hi, t, x)]))
    ys = np.concatenate(([np.interp(lo, t, y)], y[i0:i1], [np.interp(hi, t, y)]))
    return float(np.hypot(np.diff(xs), np.diff(ys)).sum())


def _motion_start_at_once(tr: Trajectory) -> float | None:
    if len(tr) < 2:
        return None
    d = tr.xy_m - tr.xy_m[0]
    dyaw = np.abs(np.remainder(tr.yaw_rad - tr.yaw_rad[0] + math.pi, 2 * math.pi))
    moved = (np.hypot(d[:, 0], d[:, 1]) > 0.01) | (np.abs(dyaw - math.pi) > 0.01)
    hits = np.flatnonzero(moved)
    return None if hits.size == 0 else float(tr.t_s[max(int(hits[0]) - 1, 0)])


@pytest.mark.parametrize("block", [1, 2, 5, 64])
def test_lengths_and_motion_starts_by_blocks_are_those_at_once(
    monkeypatch: pytest.MonkeyPatch, block: int
) -> None:
    from mrscore.metrics import paths

    monkeypatch.setattr(paths, "_BLOCK", block)
    monkeypatch.setattr(paths, "_FIRST_BLOCK", block)
    rng = np.random.default_rng(block)
    for n in (1, 2, 3, 7, 64, 65, 300):
        t = np.cumsum(rng.uniform(0.01, 1.0, n))
        xy = np.cumsum(rng.normal(size=(n, 2)), axis=0)
        yaw = np.zeros(n)
        still = int(rng.integers(0, n + 1))  # at rest until this pose
        xy[:still] = xy[0]
        tr = traj(t, xy, yaw)
        span = float(t[-1] - t[0])
        bounds = [(-math.inf, math.inf), (t[0] - 1.0, t[0] - 0.5), (float(t[n // 2]), math.inf)]
        bounds += [tuple(sorted(t[0] + span * rng.random(2))) for _ in range(5)]
        for lo, hi in bounds:
            assert path_length_m(tr, lo, hi) == _length_at_once(tr, lo, hi), (n, lo, hi)
        assert motion_start_s(tr) == _motion_start_at_once(tr), (n, still)
