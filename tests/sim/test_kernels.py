"""The fleet-wide compiled kernels give exactly what the per-robot building blocks give."""

from __future__ import annotations

import math

import numpy as np
import pytest

from mrscore.sim.following import advance, command
from mrscore.sim.frontiers import frontier_counts
from mrscore.sim.lidar import LaserModel
from mrscore.sim.mapping import (
    CHANGE_LOG_CELLS,
    L_CLAMP,
    L_MISS,
    adopt,
    adopt_evidence_sum,
    adopt_merge,
    clear_disc,
    integrate_scan,
    known_mask,
    map_scans,
    merge_group,
    new_change_log,
)
from mrscore.sim.mergers import create_merger
from mrscore.sim.motion import FREE, NO_PATH, OTHER, SLIDE_MIN_SHARE, WALL, move_fleet
from mrscore.sim.odometry import compose, noisy_increment, robot_frame_increment
from mrscore.sim.planning import (
    PlanningState,
    disc_offsets,
    inflation_offsets,
    path_blocked,
    planning_grid,
)
from mrscore.sim.raycast import BUCKET_M, EdgeIndex, polygon_edges
from mrscore.spec.setup import Laser, Locomotion

VALUES = np.array([-6.0, -1.5, 0.0, 0.0, 0.0, 0.9, 2.0, 6.0], dtype=np.float32)


@pytest.mark.parametrize("shape", [(7, 9), (37, 41), (130, 70)])
def test_planning_state_follows_the_map_exactly(shape: tuple[int, int]) -> None:
    rng = np.random.default_rng(sum(shape))
    off_r, off_c = inflation_offsets(0.26, 0.2)
    lo = np.zeros(shape, dtype=np.float32)
    state = PlanningState(shape, 2, off_r, off_c, 0.2, (-3.0, 4.0))
    for step in range(25):
        # Sparse changes most steps (as between two replans), a rewrite now and then.
        n = lo.size if step % 10 == 9 else int(rng.integers(1, max(2, lo.size // 20)))
        idx = rng.integers(0, lo.size, n)
        lo.ravel()[idx] = rng.choice(VALUES, n)
        codes, anchors_m, clear, counts = state.update(lo)
        want_codes, want_anchors, want_clear = planning_grid(lo, 2, off_r, off_c)
        assert np.array_equal(codes, want_codes), step
        assert np.array_equal(anchors_m, want_anchors * 0.2 + np.array([-3.0, 4.0])), step
        assert np.array_equal(clear, want_clear), step
        assert np.array_equal(counts, frontier_counts(lo, 2)), step


def test_group_merge_equals_every_member_adopting_the_others() -> None:
    rng = np.random.default_rng(3)
    n, shape = 5, (70, 90)  # more cells than one chunk of the kernel, not a multiple of it
    maps = rng.choice(VALUES, size=(n, *shape)).astype(np.float32)
    # Large agreeing areas (as after earlier exchanges) besides the random disagreements.
    maps[:, :20] = maps[0, :20]
    first = np.where(known_mask(maps), np.float32(1.0), np.float32(np.nan)).astype(np.float32)
    region = rng.integers(0, 2, size=shape).astype(np.uint8)
    members = np.array([0, 2, 3, 4], dtype=np.int64)
    merger = create_merger("greedy")
    want_maps, want_first = maps.copy(), first.copy()
    payload = merger.combine([maps[i].copy() for i in members])
    want = [adopt_merge(want_maps[i], want_first[i], region, payload, 7.0) for i in members]
    deltas, firsts = merge_group(maps, first, region, members, 7.0, *new_change_log(n), False)
    assert [(int(d), int(f)) for d, f in zip(deltas, firsts, strict=True)] == want
    assert any(d > 0 for d, _ in want)  # the members learnt cells from each other
    assert np.array_equal(maps, want_maps)
    assert np.array_equal(first, want_first, equal_nan=True)
    assert np.array_equal(maps[1], want_maps[1])  # not a member: untouched


def test_evidence_sum_equals_every_target_adopting_the_fused_others() -> None:
    rng = np.random.default_rng(5)
    n, shape = 6, (70, 90)  # more cells than one chunk of the kernel, not a multiple of it
    # Own evidence of several scans' worth: sums that reach the clamp, and cells on the
    # thresholds of FREE and OCCUPIED.
    own = rng.choice(VALUES, size=(n, *shape)).astype(np.float32)
    own[:, :10] = np.float32(2.0 * L_MISS)
    maps = rng.choice(VALUES, size=(n, *shape)).astype(np.float32)
    first = np.where(known_mask(maps), np.float32(1.0), np.float32(np.nan)).astype(np.float32)
    region = rng.integers(0, 2, size=shape).astype(np.uint8)
    members = np.array([0, 2, 3, 5], dtype=np.int64)
    targets = np.array([2, 5], dtype=np.int64)  # 0 and 3 remember a robot outside the group
    merger = create_merger("probabilistic")
    others = merger.combine_others([own[i].copy() for i in members])  # type: ignore[attr-defined]
    want_maps, want_first = maps.copy(), first.copy()
    want = []
    for i in targets:
        received = others[int(np.flatnonzero(members == i)[0])]
        fused = merger.fuse(own[i], received).astype(np.float32)
        # Conflicts the sum would leave unknown are decided by the own reading, in both.
        assert (fused != np.clip(own[i] + received, -L_CLAMP, L_CLAMP)).any()
        want.append(adopt(want_maps[i], want_first[i], region, fused, 7.5))
    before = own.copy()
    deltas, firsts = adopt_evidence_sum(maps, first, region, own, members, targets, 7.5)
    assert [(int(d), int(f)) for d, f in zip(deltas, firsts, strict=True)] == want
    assert any(f > 0 for _, f in want) and any(d != 0 for d, _ in want)
    assert np.array_equal(maps, want_maps)  # members 0 and 3 and the others untouched
    assert np.array_equal(first, want_first, equal_nan=True)
    assert np.array_equal(own, before)
    assert (np.abs(maps[targets]) == np.float32(6.0)).any()  # the clamp was reached


@pytest.mark.parametrize("with_own", [False, True])
def test_fleet_scan_mapping_equals_one_scan_at_a_time(with_own: bool) -> None:
    # With own-evidence maps, they take the same scans as a pass of their own would give.
    rng = np.random.default_rng(4)
    shape = (60, 60)
    laser = LaserModel.from_spec(
        Laser(beams=37, field_of_view_deg=270, max_range_m=5.0, rate_hz=10, range_noise_std_m=0.02),
        0.2,
    )
    poses = [(3.0, 4.0, 0.3), (8.0, 6.5, -2.0)]
    fracs = rng.uniform(0.05, 1.0, size=2 * 37)
    fracs[::5] = 1.0  # beams without a return
    teammate = np.zeros(2 * 37, dtype=bool)
    teammate[3] = teammate[40] = True
    # The range noise of scan q is what LaserModel.ranges draws from a generator seeded q.
    noise = np.concatenate([np.random.default_rng(q).normal(0.0, 0.02, 37) for q in range(2)])
    fp_r, fp_c = disc_offsets(0.2 / 0.2)
    region = rng.integers(0, 2, size=shape).astype(np.uint8)
    maps = np.zeros((3, *shape), dtype=np.float32)
    first = np.full((3, *shape), np.nan, dtype=np.float32)
    want_maps, want_first = maps.copy(), first.copy()
    stamp, want_stamp = np.zeros(shape, np.int32), np.zeros(shape, np.int32)
    log, want_log = _empty_logs(3), _empty_logs(3)
    # Own evidence unlike the maps (near the clamp in places), mapped apart for the reference.
    own = rng.choice(VALUES, size=(3, *shape)).astype(np.float32)
    want_own, own_first, own_stamp = own.copy(), first.copy(), np.zeros(shape, np.int32)
    own_before = own.copy()
    own_log = _empty_logs(3)
    robots = np.array([2, 0], dtype=np.int64)
    want = []
    for q, (i, (x, y, yaw)) in enumerate(zip(robots, poses, strict=True)):
        part = slice(37 * q, 37 * (q + 1))
        ranges, hit = laser.ranges(fracs[part], np.random.default_rng(q))
        hit &= ~teammate[part]
        ranges = np.where(teammate[part], ranges - 0.5 * 0.2, ranges)
        ang = yaw + laser.angles_rad
        x0, y0 = x / 0.2, y / 0.2
        ex, ey = x0 + ranges * np.cos(ang) / 0.2, y0 + ranges * np.sin(ang) / 0.2
        d = integrate_scan(
            want_maps[i], want_first[i], region, x0, y0, ex, ey, hit, 1.5, want_stamp, 11 + q,
            *want_log, i, own[i], False,
        )  # fmt: skip
        d += clear_disc(
            want_maps[i], want_first[i], region, x0, y0, fp_r, fp_c, 1.5, *want_log, i,
            own[i], False,
        )  # fmt: skip
        want.append(d)
        if with_own:
            integrate_scan(
                want_own[i], own_first[i], region, x0, y0, ex, ey, hit, 1.5, own_stamp, 11 + q,
                *own_log, i, own[i], False,
            )  # fmt: skip
            clear_disc(
                want_own[i], own_first[i], region, x0, y0, fp_r, fp_c, 1.5, *own_log, i,
                own[i], False,
            )  # fmt: skip
    ang = np.concatenate([yaw + laser.angles_rad for _, _, yaw in poses])
    got = map_scans(
        maps,
        first,
        region,
        stamp,
        10,
        robots,
        np.array([0, 37, 74], dtype=np.int64),
        np.array([p[0] / 0.2 for p in poses]),
        np.array([p[1] / 0.2 for p in poses]),
        np.cos(ang),
        np.sin(ang),
        fracs,
        noise,
        teammate,
        np.full(2, laser.start_m),
        np.full(2, laser.min_range_m),
        np.full(2, laser.max_range_m),
        0.2,
        np.concatenate([fp_r, fp_r]),
        np.concatenate([fp_c, fp_c]),
        np.array([0, fp_r.shape[0], 2 * fp_r.shape[0]], dtype=np.int64),
        1.5,
        *log,
        own,
        with_own,
    )
    assert got.tolist() == want
    assert np.array_equal(own, want_own)
    assert np.array_equal(own, own_before) == (not with_own)
    assert np.array_equal(maps, want_maps) and np.array_equal(stamp, want_stamp)
    assert np.array_equal(first, want_first, equal_nan=True)
    assert maps[0].any() and maps[2].any() and not maps[1].any()
    assert log[1].tolist() == want_log[1].tolist() and log[1][1] == 0
    for i in (0, 2):  # the changed cells logged, and only those (some more than once)
        changed = np.flatnonzero(maps[i].ravel() != 0)
        assert np.unique(log[0][i, : log[1][i]]).tolist() == changed.tolist()


def _empty_logs(robots: int) -> tuple[np.ndarray, np.ndarray]:
    log, count = new_change_log(robots)
    count[:] = 0
    return log, count


def test_group_merge_of_the_logged_cells_equals_the_full_pass() -> None:
    # A group exchanging every second while its members scan between exchanges (through the
    # real writers, which log what they change): merging only the logged cells gives the
    # maps, first-known times and counts of merging the whole maps, bit for bit.
    rng = np.random.default_rng(12)
    n, shape = 4, (80, 110)  # more than one chunk of the full pass
    maps = np.zeros((n, *shape), dtype=np.float32)
    first = np.full((n, *shape), np.nan, dtype=np.float32)
    region = rng.integers(0, 2, size=shape).astype(np.uint8)
    stamps = np.zeros((2, *shape), dtype=np.int32)
    log, count = new_change_log(n)
    members = np.array([0, 1, 3], dtype=np.int64)
    full_maps, full_first = maps.copy(), first.copy()
    fp_r, fp_c = disc_offsets(1.5)
    scan_id = 0
    logged_passes = 0
    for step in range(15):
        for i in range(n):
            x0, y0 = rng.uniform(5, 100), rng.uniform(5, 75)
            ang = rng.uniform(-np.pi, np.pi, 25)
            reach = rng.uniform(3, 40, 25)
            ex, ey = x0 + reach * np.cos(ang), y0 + reach * np.sin(ang)
            hit = rng.random(25) < 0.6
            scan_id += 1
            copies = ((maps, first, (log, count)), (full_maps, full_first, _empty_logs(n)))
            for k, (m, f, lg) in enumerate(copies):
                integrate_scan(
                    m[i], f[i], region, x0, y0, ex, ey, hit, float(step), stamps[k], scan_id,
                    *lg, i, m[i], False,
                )  # fmt: skip
                clear_disc(m[i], f[i], region, x0, y0, fp_r, fp_c, float(step), *lg, i, m[i], False)
        # The logged pass needs every member's log within its capacity.
        logged_passes += int(step > 0 and count[members].max() <= CHANGE_LOG_CELLS)
        got = merge_group(maps, first, region, members, float(step), log, count, step > 0)
        want = merge_group(
            full_maps, full_first, region, members, float(step), *new_change_log(n), False
        )
        assert [a.tolist() for a in got] == [b.tolist() for b in want], step
        assert np.array_equal(maps, full_maps), step
        assert np.array_equal(first, full_first, equal_nan=True), step
        assert (count[members[1:]] == 0).all()
    assert logged_passes == 14
    assert maps[members].any() and not np.array_equal(maps[0], maps[2])


def _fleet_step(
    poses: list[tuple[float, float, float]],
    paths: list[np.ndarray],
    walls: EdgeIndex,
    holonomic: bool = False,
    moving: np.ndarray | None = None,
    radius: float = 0.25,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    n = len(poses)
    pose = np.asarray(poses, dtype=np.float64)
    est = pose.copy()
    start = np.zeros(n + 1, dtype=np.int64)
    start[1:] = np.cumsum([p.shape[0] for p in paths])
    index = np.zeros(n, dtype=np.int64)
    out = move_fleet(
        0.1,
        np.concatenate([p.reshape(-1, 2) for p in paths]),
        start,
        index,
        pose,
        est,
        np.full(n, 0.5),
        np.full(n, 1.0),
        np.full(n, holonomic),
        np.full(n, np.inf),
        np.full(n, np.inf),
        np.zeros((n, 3)),
        np.full(n, radius),
        np.full(n, 0.3),
        np.ones(n, dtype=bool),
        np.zeros(n),
        np.zeros(n),
        np.zeros((3, n)),
        np.zeros(n, dtype=bool),
        np.zeros((n, 3)),
        np.zeros((n, 3)),
        np.zeros((3, 0)),
        np.zeros((0, 3)) if moving is None else moving,
        walls.edges,
        walls.start,
        walls.index,
        walls.origin[0],
        walls.origin[1],
        BUCKET_M,
        walls.rows,
        walls.cols,
    )
    return pose, est, index, *out


def _walls() -> EdgeIndex:
    from shapely.geometry import box

    return EdgeIndex(polygon_edges([box(5.0, 0.0, 5.2, 10.0)]), (0.0, 0.0, 10.0, 10.0))


@pytest.mark.parametrize("holonomic", [False, True])
def test_fleet_motion_follows_the_path_like_the_controller(holonomic: bool) -> None:
    path = np.array([[1.0, 1.0], [1.3, 1.2], [2.0, 2.5], [3.0, 2.5]])
    pose, est, index, touched, _, _, _ = _fleet_step([(1.0, 1.0, 0.2)], [path], _walls(), holonomic)
    k = advance(path, 0, 1.0, 1.0)
    loco = Locomotion(
        model="holonomic" if holonomic else "differential_drive",
        max_linear_speed_m_s=0.5,
        max_angular_speed_rad_s=1.0,
        footprint_radius_m=0.25,
    )
    v, vl, w = command(loco, 1.0, 1.0, 0.2, *path[k])
    mid = 0.2 + 0.5 * w * 0.1
    want = (
        1.0 + (v * math.cos(mid) - vl * math.sin(mid)) * 0.1,
        1.0 + (v * math.sin(mid) + vl * math.cos(mid)) * 0.1,
        0.2 + w * 0.1,
    )
    assert touched.tolist() == [FREE] and index.tolist() == [k]
    assert pose[0].tolist() == pytest.approx(want, abs=1e-12)
    assert np.array_equal(est, pose)  # perfect localisation


def test_fleet_motion_stops_at_walls_and_robots_and_reports_them() -> None:
    toward_wall = np.array([[4.7, 5.0], [9.0, 5.0]])
    toward_robot = np.array([[2.0, 8.0], [1.0, 8.0]])
    idle = np.zeros((0, 2))
    pose, _, _, touched, bump, robots, _ = _fleet_step(
        [(4.69, 5.0, 0.0), (2.0, 8.0, math.pi), (1.5, 8.0, 0.0), (1.0, 1.0, 0.0)],
        [toward_wall, toward_robot, np.array([[2.5, 8.0], [3.0, 8.0]]), idle],
        _walls(),
    )
    assert touched.tolist() == [WALL, OTHER, OTHER, NO_PATH]
    assert pose[0, :2].tolist() == [4.69, 5.0] and bump[0] == pytest.approx(0.0, abs=1e-9)
    assert robots[1].tolist() == [False, False, True, False]
    assert robots[2].tolist() == [False, True, False, False]
    # A moving obstacle in the way counts as OTHER too.
    _, _, _, touched, _, _, hit_moving = _fleet_step(
        [(1.0, 1.0, 0.0)],
        [np.array([[1.5, 1.0], [3.0, 1.0]])],
        _walls(),
        moving=np.array([[1.5, 1.0, 0.3]]),
    )
    assert touched.tolist() == [OTHER] and hit_moving.tolist() == [[True]]


def test_fleet_motion_slides_along_a_wall() -> None:
    # Heading diagonally into the wall at x = 5: the y part of the step survives.
    path = np.array([[4.69, 5.0], [9.0, 9.3]])
    pose, _, _, touched, _, _, _ = _fleet_step([(4.69, 5.0, math.pi / 4)], [path], _walls())
    assert touched.tolist() == [FREE]
    assert pose[0, 0] == 4.69 and pose[0, 1] > 5.0


def test_fleet_motion_stops_a_robot_driving_nearly_straight_into_a_wall() -> None:
    # 0.1 rad off the wall's normal the step's y part is a tenth of it, below
    # SLIDE_MIN_SHARE: the robot is stopped and bumps the wall instead of creeping along it
    # (zigzag-n4, probabilistic merger, seed 2016: a robot whose laser did not see the thin
    # wall it touched crept along it for minutes, planning through it, never bumping).
    path = np.array([[4.69, 5.0], [9.0, 5.0 + 4.31 * math.tan(0.1)]])
    pose, _, _, touched, bump, _, _ = _fleet_step([(4.69, 5.0, 0.1)], [path], _walls())
    assert math.sin(0.1) < SLIDE_MIN_SHARE
    assert touched.tolist() == [WALL]
    assert pose[0, :2].tolist() == [4.69, 5.0]
    assert bump[0] == pytest.approx(0.0, abs=0.05)


def test_fleet_motion_slides_two_touching_robots_apart() -> None:
    # maze-n3, probabilistic merger, run 2 (seed 2017): two robots touching (0.525 m apart,
    # radii 0.265 m), each heading past the other with a small part of its step towards it,
    # held each other from t = 860 s to the timeout. The axis of the step that leads away
    # survives, as along a wall; nothing touched is reported. (Their poses and paths, moved
    # by (-20, 12) into the test's walls.)
    a = np.array([[3.75, 2.88], [3.3, 3.3], [3.3, 3.7]])
    b = np.array([[4.02, 3.33], [4.5, 2.9], [4.5, 2.5]])
    pose, _, _, touched, _, robots, _ = _fleet_step(
        [(3.75, 2.88, 2.39), (4.02, 3.33, -0.73)], [a, b], _walls(), radius=0.265
    )
    assert touched.tolist() == [FREE, FREE]
    assert not robots.any()
    assert pose[0, 0] < 3.75 and pose[1, 0] > 4.02
    gap = math.hypot(pose[1, 0] - pose[0, 0], pose[1, 1] - pose[0, 1])
    assert gap > 0.525


def test_odometry_array_helpers_match_the_scalar_model() -> None:
    rng = np.random.default_rng(5)
    x0, y0, yaw0 = rng.normal(size=(3, 4))
    x1, y1, yaw1 = x0 + 0.1, y0 - 0.05, yaw0 + 0.02
    f, lat, dy = robot_frame_increment(x0, y0, yaw0, x1, y1, yaw1)
    back = compose(x0, y0, yaw0, f, lat, dy)
    assert np.allclose(back[0], x1) and np.allclose(back[1], y1) and np.allclose(back[2], yaw1)
    a, b = np.random.default_rng(6), np.random.default_rng(6)
    nf, _, nd = noisy_increment(f, lat, dy, np.full(4, 0.02), np.full(4, 0.01), a)
    z = b.standard_normal((3, 4))
    dist = np.hypot(f, lat)
    assert np.allclose(nf, f + 0.02 * np.sqrt(dist) * z[0])
    assert np.allclose(nd, dy + 0.01 * np.sqrt(np.abs(dy) + dist) * z[2])


def test_path_blocked_looks_at_the_next_waypoints_only() -> None:
    lo = np.zeros((10, 10), dtype=np.float32)
    lo[5, 8] = 6.0
    path = np.array([[0.5, 5.5], [2.5, 5.5], [4.5, 5.5], [8.5, 5.5], [20.0, 5.5]])
    assert path_blocked(lo, path, 0, 4, 0.0, 0.0, 1.0)
    assert not path_blocked(lo, path, 0, 3, 0.0, 0.0, 1.0)
    assert not path_blocked(lo, path, 4, 3, 0.0, 0.0, 1.0)  # off the map


def test_link_components_are_labelled_like_scipy() -> None:
    from scipy.sparse.csgraph import connected_components

    from mrscore.sim.stages.exchange import components

    rng = np.random.default_rng(7)
    for _ in range(200):
        n = int(rng.integers(1, 12))
        links = rng.random((n, n)) < rng.random()
        links = links | links.T
        np.fill_diagonal(links, False)
        want_n, want = connected_components(links.astype(np.int8), directed=False)
        got_n, got = components(links)
        assert got_n == want_n and np.array_equal(got, want)
