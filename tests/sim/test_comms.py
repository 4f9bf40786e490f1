"""Map exchange under the communication models, and the two mergers."""

from __future__ import annotations

import itertools
import math
from pathlib import Path

import numpy as np
import pytest
from sim_setups import build_setup

from mrscore.sim import DT_S, GreedyMerger, ProbabilisticMerger, create_merger, mergers, simulate
from mrscore.sim.comms import link_matrix, transfer_delay_s, walls_crossed
from mrscore.sim.mapping import L_CLAMP, L_FREE_MAX, L_OCC_MIN, known_mask
from mrscore.spec.setup import Communication

# A 20 m x 10 m room cut in two by a full wall at x = 10: each robot stays on its side.
WALL = ((10.0, 0.0, 10.2, 10.0),)
STARTS = ((2.0, 5.0), (18.0, 5.0))


def _two_rooms(tmp_path: Path, communication: dict[str, object]):  # type: ignore[no-untyped-def]
    return build_setup(
        tmp_path,
        width_m=20.0,
        walls=WALL,
        starts=STARTS,
        communication=communication,
        timeout_s=20.0,
        target=0.999,
    )


def _knows_other_side(log, robot: str, x_min_m: float, x_max_m: float) -> bool:  # type: ignore[no-untyped-def]
    snap = log.maps.snapshot(robot, 0)
    cols = slice(int(x_min_m / 0.2), int(x_max_m / 0.2))
    return bool((snap.grid.data[:, cols] >= 0).any())


def test_robots_out_of_disc_range_never_exchange(tmp_path: Path) -> None:
    log = _two_rooms(tmp_path, {"model": "disc", "range_m": 1.0})
    out = simulate(log, seed=1)
    assert not [e for e in out.events if e.kind == "exchange"]
    assert not _knows_other_side(out, "robot_0", 10.6, 20.0)


def test_robots_in_disc_range_exchange_through_walls(tmp_path: Path) -> None:
    out = simulate(_two_rooms(tmp_path, {"model": "disc", "range_m": 50.0}), seed=1)
    senders = {tuple(e.data["senders"]) for e in out.events if e.kind == "exchange"}
    assert ("robot_1",) in senders and ("robot_0",) in senders
    assert _knows_other_side(out, "robot_0", 10.6, 20.0)


def test_line_of_sight_is_blocked_by_the_wall(tmp_path: Path) -> None:
    out = simulate(_two_rooms(tmp_path, {"model": "line_of_sight", "range_m": 50.0}), seed=1)
    assert not [e for e in out.events if e.kind == "exchange"]


def test_bandwidth_and_latency_delay_the_merge(tmp_path: Path) -> None:
    comm = {"model": "unlimited", "bandwidth_mbit_s": 0.5, "latency_s": 0.3}
    setup = build_setup(
        tmp_path, starts=((2.0, 2.0), (8.0, 8.0)), communication=comm, timeout_s=10.0, target=0.999
    )
    out = simulate(setup, seed=1)
    cells = 50 * 50
    nominal = 0.3 + 8 * cells / 0.5e6  # 0.34 s
    assert transfer_delay_s(Communication(**comm), 1, cells) == pytest.approx(nominal)  # type: ignore[arg-type]
    ex = [e for e in out.events if e.kind == "exchange"]
    assert ex
    for e in ex:
        # Applied at the first step after the transfer ends.
        assert nominal - 1e-9 <= e.data["delay_s"] < nominal + DT_S + 1e-9
        assert e.t_s == pytest.approx(e.data["sent_s"] + e.data["delay_s"])


def test_link_models_on_a_grid_with_one_wall() -> None:
    occ = np.zeros((10, 40), dtype=np.uint8)
    occ[:, 20] = 1  # a wall at x = 4.0..4.2 m on a 0.2 m grid
    xy = np.array([[1.0, 1.0], [3.0, 1.0], [7.0, 1.0]])
    assert walls_crossed(occ, 5.0, 5.0, 35.0, 5.0) == 1
    assert walls_crossed(occ, 5.0, 5.0, 15.0, 5.0) == 0

    def links(**kw: object) -> np.ndarray:  # type: ignore[type-arg]
        return link_matrix(Communication(**kw), xy, occ, (0.0, 0.0), 0.2)  # type: ignore[arg-type]

    assert links(model="unlimited").sum() == 6
    disc = links(model="disc", range_m=4.5)
    assert disc[0, 1] and disc[1, 2] and not disc[0, 2]
    los = links(model="line_of_sight", range_m=100.0)
    assert los[0, 1] and not los[1, 2] and not los[0, 2]
    # Loss 40 + 20 log10(d) + 5 per wall: 0-1: 46.0 dB; 1-2: 57.0 dB; 0-2: 60.6 dB.
    pl = {"reference_loss_db": 40.0, "exponent": 2.0, "wall_attenuation_db": 5.0}
    loose = links(model="path_loss", path_loss={**pl, "max_loss_db": 58.0})
    assert loose[0, 1] and loose[1, 2] and not loose[0, 2]
    assert 40 + 20 * math.log10(4.0) + 5 < 58.0 < 40 + 20 * math.log10(6.0) + 5
    tight = links(model="path_loss", path_loss={**pl, "max_loss_db": 50.0})
    assert tight[0, 1] and not tight[1, 2]
    assert not np.diag(links(model="unlimited")).any()


def test_greedy_and_probabilistic_differ_on_a_conflict() -> None:
    assert {"greedy", "probabilistic"} <= set(mergers())
    mine = np.zeros((1, 3), dtype=np.float32)
    other = np.zeros((1, 3), dtype=np.float32)
    mine[0, 0], other[0, 0] = -2.0, 3.0  # FREE here, OCCUPIED (more strongly) there
    other[0, 1] = 2.0  # unknown here, OCCUPIED there
    mine[0, 2] = -1.5  # FREE here, unknown there
    greedy = GreedyMerger().fuse(mine, other)
    prob = ProbabilisticMerger().fuse(mine, other)
    assert greedy[0, 0] == -2.0 and prob[0, 0] == pytest.approx(1.0)  # kept vs. overruled
    assert greedy[0, 1] == 2.0 and prob[0, 1] == 2.0
    assert greedy[0, 2] == -1.5 and prob[0, 2] == -1.5
    assert mine[0, 0] == -2.0 and other[0, 0] == 3.0  # inputs untouched
    # Probabilistic fusion is clamped; greedy receiving the same map twice changes nothing.
    big = np.full((1, 3), 5.0, dtype=np.float32)
    assert ProbabilisticMerger().fuse(big, big).max() == L_CLAMP
    g = create_merger("greedy")
    assert np.array_equal(g.fuse(greedy, other), greedy)
    assert known_mask(greedy).all()


@pytest.mark.parametrize("name", ["greedy", "probabilistic"])
def test_combine_is_associative(name: str) -> None:
    rng = np.random.default_rng(0)
    a, b, c = (rng.choice([-2.0, 0.0, 1.5], size=(4, 4)).astype(np.float32) for _ in range(3))
    m = create_merger(name)
    left = m.combine([m.combine([a, b]), c])
    right = m.combine([a, m.combine([b, c])])
    assert np.allclose(left, right)


def test_probabilistic_cells_two_robots_saw_as_opposite_classes_are_not_frontiers() -> None:
    # A conflict whose evidence sums into the unknown band keeps the robot's own reading; any
    # other cell is the clamped sum, as before.
    own = np.array([[4.0, -4.0, 4.0, 0.3, -1.2, 5.0]], dtype=np.float32)
    received = np.array([[-4.5, 3.5, -1.0, -1.2, 6.0, 4.0]], dtype=np.float32)
    out = ProbabilisticMerger().fuse(own, received)
    summed = np.clip(own + received, -L_CLAMP, L_CLAMP)
    np.testing.assert_array_equal(out[0, :2], own[0, :2])  # conflicts: own reading
    np.testing.assert_array_equal(out[0, 2:], summed[0, 2:])  # the rest: the clamped sum
    np.testing.assert_allclose(out, [[4.0, -4.0, 3.0, -0.9, 4.8, L_CLAMP]], atol=1e-6)
    assert L_FREE_MAX < -0.5 < L_OCC_MIN  # the first two sums were unknown
    assert L_FREE_MAX < -0.9 < L_OCC_MIN  # the fourth stays unknown: its own 0.3 is unknown


def test_compiled_merge_equals_the_merger() -> None:
    from mrscore.sim.mapping import adopt, adopt_merge

    rng = np.random.default_rng(1)
    own = rng.choice([-3.0, -0.5, 0.0, 0.8, 4.0], size=(6, 7)).astype(np.float32)
    recv = rng.choice([-6.0, -1.0, 0.0, 1.0, 6.0], size=(6, 7)).astype(np.float32)
    region = rng.integers(0, 2, size=(6, 7)).astype(np.uint8)
    a, b = own.copy(), own.copy()
    fa = np.full((6, 7), np.nan, dtype=np.float32)
    fb = fa.copy()
    fa[known_mask(own)] = fb[known_mask(own)] = 0.0
    merger = create_merger("greedy")
    expected = adopt(a, fa, region, merger.fuse(own, recv).astype(np.float32), 2.0)
    got = adopt_merge(b, fb, region, recv, 2.0)
    assert got == expected and got[0] > 0
    assert np.array_equal(a, b) and np.array_equal(fa, fb, equal_nan=True)


def test_leave_one_out_shortcut_equals_prefix_suffix() -> None:
    from mrscore.sim.stages.exchange import leave_one_out

    rng = np.random.default_rng(2)
    maps = [rng.choice([-1.5, 0.0, 0.9], size=(5, 5)).astype(np.float32) for _ in range(4)]
    merger = ProbabilisticMerger()
    fast = merger.combine_others(maps)
    slow = leave_one_out(merger, maps)
    for a, b in zip(fast, slow, strict=True):
        assert np.allclose(a, b, atol=1e-5)
    greedy = leave_one_out(GreedyMerger(), maps)
    assert np.array_equal(greedy[0], GreedyMerger().combine(maps[1:]))


def _footprint_free(sim, i: int) -> np.ndarray:  # type: ignore[no-untyped-def]
    """A mask of the cells away from every robot's footprint (adoption clears a robot's own
    footprint in the map it takes)."""
    fleet = sim.fleet
    mask = np.ones(fleet.shape, dtype=bool)
    for r in fleet.robots:
        row, col = fleet.cell(r.ex, r.ey)
        mask[max(0, row - 3) : row + 4, max(0, col - 3) : col + 4] = False
    return mask


def test_the_probabilistic_merger_counts_every_robots_evidence_once(tmp_path: Path) -> None:
    # Two robots in two rooms that hear each other: after an exchange each one's map is its
    # own scans plus the other's own scans, clamped; exchanging again with no new scan
    # changes nothing. Summing the maps as received (which already hold the other's
    # evidence) would double every value at each exchange.
    from mrscore.sim import SimOptions, build_simulation

    setup = _two_rooms(tmp_path, {"model": "disc", "range_m": 50.0})
    sim = build_simulation(setup, SimOptions(merger="probabilistic", seed=1))
    try:
        while sim.t < 3.0:
            sim.step()
        sim.observe()  # t = 3.0 s: scans, then the exchange
        own = sim.fleet.own_maps
        assert own is not None
        assert sim.exchange.next_exchange_s == pytest.approx(4.0)
        away = _footprint_free(sim, 0)
        both = np.clip(own[0] + own[1], -L_CLAMP, L_CLAMP)
        for r in sim.robots:
            np.testing.assert_allclose(r.logodds[away], both[away], atol=1e-5)
        # Both robots have seen their own room: the other room's cells come from the other.
        assert known_mask(own[1])[:, 60:].any() and not known_mask(own[0])[:, 60:].any()
        assert known_mask(sim.robots[0].logodds)[:, 60:].any()
        before = [r.logodds.copy() for r in sim.robots]
        for _ in range(3):  # three more exchanges, no scan in between
            sim.exchange.next_exchange_s = sim.t
            sim.exchange.step(sim.world.occupied)
        for r, b in zip(sim.robots, before, strict=True):
            np.testing.assert_allclose(r.logodds[away], b[away], atol=1e-5)
    finally:
        sim.world.close()


def test_a_robots_own_scans_still_change_what_the_fleet_agreed_on() -> None:
    # The cell is FREE in the other robot's own evidence (-6, the clamp) and the robot
    # sees it OCCUPIED once (+0.9): its map gets -5.1, and as it keeps seeing it the evidence
    # adds up, however many exchanges happen in between; once the sum is in the unknown band
    # while its own evidence is OCCUPIED, the conflict takes the robot's own reading.
    merger = ProbabilisticMerger()
    assert merger.own_evidence
    other = np.full((1, 1), -L_CLAMP, dtype=np.float32)
    own = np.zeros((1, 1), dtype=np.float32)
    values = []
    for _ in range(20):
        own = np.clip(own + np.float32(0.9), -L_CLAMP, L_CLAMP)
        values.append(float(merger.fuse(own, other)[0, 0]))
    assert values[0] == pytest.approx(-5.1, abs=1e-6)
    assert values[4] == pytest.approx(-1.5, abs=1e-5)  # still FREE: no conflict to decide
    assert values[5] == pytest.approx(5.4, abs=1e-5)  # -0.6 is unknown: its own +5.4 decides
    assert values[-1] == pytest.approx(L_CLAMP, abs=1e-6)  # own at +6 against the other's -6
    assert all(b >= a for a, b in itertools.pairwise(values))
