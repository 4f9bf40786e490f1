"""The baselines fail only when exploring fails: the livelocks once seen in the paper sweep.

Each case is a run that used to end at the timeout with robots re-taking the same goal every
two seconds or idling beside reachable frontiers; each is replayed on its own seed far enough
to show the livelock would have set in, and the rule that removed it is tested on its own.
"""

from __future__ import annotations

from collections import Counter

import numpy as np
import pytest

from mrscore.setups.registry import load_setup
from mrscore.sim import FleetSimulation, SimOptions, build_simulation
from mrscore.sim.paths import ALL_EXITS, CLOSED, OPEN, REACHABLE, dijkstra, exit_bit
from mrscore.sim.planning import escape_block, segment_hits_occupied, start_exits


def _simulation(ref: str, merger: str, seed: int) -> FleetSimulation:
    return build_simulation(load_setup(ref), SimOptions(merger=merger, seed=seed))


def _run_until(sim: FleetSimulation, t_s: float) -> None:
    try:
        while sim.t < t_s and not sim.step():
            pass
    finally:
        sim.world.close()


def _most_repeated_goal(sim: FleetSimulation) -> int:
    goals = Counter(
        (e.robot, e.data["x_m"], e.data["y_m"]) for e in sim.fleet.events if e.kind == "goal"
    )
    return max(goals.values())


def test_robots_pressed_against_a_thin_wall_do_not_plan_through_it() -> None:
    # zigzag-n4, probabilistic merger, run 1 (seed 2016): from t = 100 s all four robots sat
    # against the first thin wall, each planning straight through it to the corridor beyond
    # and re-taking the same goals every 2 s; the run ended at 2000 s with 14.8 % explored.
    sim = _simulation("paper2015/zigzag-n4-v1", "probabilistic", 2016)
    _run_until(sim, 400.0)
    assert sim.coverage() > 0.3  # 0.148 at 400 s (and at 2000 s) with the livelock
    assert _most_repeated_goal(sim) < 20  # was over 60 by 400 s
    # They left the first corridor (west of the wall at x = -32).
    assert all(r.x > -31.9 for r in sim.robots)


def test_a_robot_whose_teammates_close_the_only_way_out_does_not_idle() -> None:
    # maze-n3, greedy merger, run 2 (seed 2017): at 265 s robot_0 found every frontier cut off
    # by its teammates behind it and stopped in a door as idle; the two others, blocked by
    # it, re-took the same goals until the timeout (87.7 % explored).
    sim = _simulation("paper2015/maze-n3-v1", "greedy", 2017)
    _run_until(sim, 400.0)
    assert not [e for e in sim.fleet.events if e.kind == "idle"]
    assert sim.coverage() > 0.89  # 0.877 from 265 s on with the livelock
    assert _most_repeated_goal(sim) < 20


def test_line_of_sight_fleet_explores_the_maze_without_idling() -> None:
    # comms/maze-line-of-sight-n6 (seed 101, its first run): five of six robots declared
    # themselves idle between 52 s and 398 s and the run timed out at 96.6 %.
    sim = _simulation("comms/maze-line-of-sight-n6-v1", "greedy", 101)
    _run_until(sim, 600.0)
    assert sim.status == "completed"
    assert not [e for e in sim.fleet.events if e.kind == "idle"]


def test_a_robot_driving_in_a_cycle_gives_its_goal_up() -> None:
    # maze-n3, probabilistic merger, run 3 (seed 2018): from t = 320 s robot_0 drove a 15 s
    # cycle over 1.4 m, re-planning to the goal (15.8, 16.6) every 2.5 s; counting distance
    # driven as progress, the give-up rule never fired and the run stopped at 86.0 %. Its
    # path to the goal gets no shorter, so the goal is now given up and the fleet finishes.
    sim = _simulation("paper2015/maze-n3-v1", "probabilistic", 2018)
    _run_until(sim, 600.0)
    assert sim.status == "completed"
    assert _most_repeated_goal(sim) < 20  # 118 by 700 s with the livelock


def test_two_touching_robots_do_not_hold_each_other() -> None:
    # maze-n3, probabilistic merger, run 2 (seed 2017): robot_0 and robot_1 touched at
    # (23.8, -9.1) from t = 860 s, each stepping a little towards the other, and re-planned
    # every 2 s until the timeout (97.9 %): a step into a robot now slides as along a wall.
    sim = _simulation("paper2015/maze-n3-v1", "probabilistic", 2017)
    _run_until(sim, 700.0)
    assert sim.status == "completed"
    assert _most_repeated_goal(sim) < 20


def test_two_robots_passing_each_other_do_not_hold_each_other() -> None:
    # zigzag-n2, probabilistic merger, run 0 (seed 2015): from t = 192 s the two robots stood
    # touching at (-31.2, 32.5), each driving past the other with a small sideways part of its
    # step; the slide was refused because the clear axis held less than half the step (the
    # rule for walls), and the run ended at the timeout with 14.7 % explored.
    sim = _simulation("paper2015/zigzag-n2-v1", "probabilistic", 2015)
    _run_until(sim, 500.0)
    assert sim.coverage() > 0.3  # 0.147 from 192 s on with the deadlock
    a, b = sim.robots
    assert max(abs(a.x + 31.2), abs(a.y - 32.5), abs(b.x + 31.2), abs(b.y - 32.5)) > 2.0


def test_a_robot_boxed_in_by_the_inflation_leaves_by_the_nearest_open_block() -> None:
    # maze-n1, run 3 (seed 2018; with one robot the mergers are the same run): at 1,222 s the
    # robot stood at (16.3, -7.7), the goal it had just reached by a wall corner, in a block
    # whose side neighbours the inflation of that corner had all closed; with no path out it
    # went idle beside 220 frontier targets, and the run ended at the timeout with 96.8 %.
    sim = _simulation("paper2015/maze-n1-v1", "greedy", 2018)
    _run_until(sim, 1300.0)
    assert sim.status == "completed"  # at 806 s in the sweep
    assert not [e for e in sim.fleet.events if e.kind == "idle"]


def _boxed_codes() -> np.ndarray:
    # 7 x 7 blocks, all OPEN but the robot's block (3, 3) and its side neighbours: CLOSED,
    # or (3, 4) REACHABLE, a goal a path may end in but not pass.
    codes = np.full((7, 7), OPEN, dtype=np.uint8)
    codes[2:5, 2:5] = CLOSED
    codes[3, 4] = REACHABLE
    return codes


def _anchors(n: int) -> np.ndarray:
    # Blocks of 1 m on cells of 1 m: block b's anchor is its centre.
    return np.asarray([((b % n) + 0.5, (b // n) + 0.5) for b in range(n * n)])


def test_escape_block_is_the_nearest_open_block_in_a_straight_line() -> None:
    codes = _boxed_codes()
    lo = np.full((7, 7), -5.0, dtype=np.float32)
    start = 3 * 7 + 3
    # Without it no path leaves the start (side neighbours not OPEN, so no diagonal either).
    goals = (codes == OPEN).astype(np.uint8)
    assert dijkstra(codes, start, goals, True, ALL_EXITS)[2] == -1
    # The robot at (3.2, 3.5), nearer the west: it leaves by (3, 1), 1.7 m away.
    assert escape_block(lo, codes, _anchors(7), start, 3.2, 3.5, 0.0, 0.0, 1.0) == 3 * 7 + 1
    # A wall cell between it and (3, 1): the next nearest, (1, 3) or (5, 3), through no wall.
    lo[3, 2] = 5.0
    got = escape_block(lo, codes, _anchors(7), start, 3.2, 3.5, 0.0, 0.0, 1.0)
    assert got is not None and got != 3 * 7 + 1
    ax, ay = _anchors(7)[got]
    assert not segment_hits_occupied(lo, 3.2, 3.5, float(ax), float(ay))
    assert np.hypot(ax - 3.2, ay - 3.5) == pytest.approx(np.hypot(0.3, 2.0))


def test_escape_block_is_none_when_a_path_can_leave_or_nothing_is_near() -> None:
    lo = np.full((7, 7), -5.0, dtype=np.float32)
    start = 3 * 7 + 3
    codes = _boxed_codes()
    codes[2, 3] = OPEN  # a side neighbour open: paths leave as usual
    assert escape_block(lo, codes, _anchors(7), start, 3.5, 3.5, 0.0, 0.0, 1.0) is None
    closed = np.full((7, 7), CLOSED, dtype=np.uint8)  # nothing open within reach
    assert escape_block(lo, closed, _anchors(7), start, 3.5, 3.5, 0.0, 0.0, 1.0) is None


def _wall_map() -> np.ndarray:
    # 8 x 8 cells of 1 m, all FREE but for a one-cell wall along column 3.
    lo = np.full((8, 8), -5.0, dtype=np.float32)
    lo[:, 3] = 5.0
    return lo


def test_segment_test_sees_a_one_cell_wall() -> None:
    lo = _wall_map()
    assert segment_hits_occupied(lo, 2.5, 4.5, 4.5, 4.5)  # straight through it
    assert segment_hits_occupied(lo, 2.9, 0.5, 4.1, 7.5)  # steeply through it
    assert not segment_hits_occupied(lo, 0.5, 0.5, 2.9, 7.5)  # along it, on the free side
    assert not segment_hits_occupied(lo, 4.5, 1.5, 7.5, 6.5)  # beyond it


def test_start_exits_forbid_the_blocks_behind_a_wall_the_robot_touches() -> None:
    lo = _wall_map()
    # Blocks of 2 x 2 cells: the robot at x = 2.7 (block column 1) touches the wall, which
    # lies in block column 1 too; block column 2 is open beyond it.
    codes = np.full((4, 4), OPEN, dtype=np.uint8)
    anchors = np.empty((16, 2))
    for b in range(16):
        col = b % 4
        # A free cell of each block: the one off the wall in block column 1.
        anchors[b] = (2 * col + (0.5 if col == 1 else 1.5), 2 * (b // 4) + 1.5)
    start = 2 * 4 + 1  # row 2, column 1
    exits = start_exits(lo, codes, anchors, start, 2.7, 4.6, 0.0, 0.0, 1.0)
    for dr in (-1, 0, 1):
        assert not exits & exit_bit(dr, 1)  # anchors at x = 5.5, behind the wall
        assert exits & exit_bit(dr, -1)  # anchors at x = 1.5, on the robot's side
    # Without the rule the nearest path steps from the start straight through the wall (the
    # wall closes blocks only through its inflation, which the start block is exempt from).
    goals = np.zeros((4, 4), dtype=np.uint8)
    goals[2, 2] = 1
    _, _, found = dijkstra(codes, start, goals, True, ALL_EXITS)
    # With every other block open the search goes round: reached, but not straight from the
    # start.
    _, parent, found = dijkstra(codes, start, goals, True, exits)
    assert found == 2 * 4 + 2
    assert parent[found] != start


@pytest.mark.parametrize("exits", [ALL_EXITS, 0])
def test_start_exits_leave_other_blocks_alone(exits: int) -> None:
    codes = np.full((3, 3), OPEN, dtype=np.uint8)
    goals = np.zeros((3, 3), dtype=np.uint8)
    goals[2, 2] = 1
    dist, _, found = dijkstra(codes, 0, goals, True, exits)
    assert (found == 8) == (exits == ALL_EXITS)
    if exits == 0:
        assert np.isinf(dist[1:]).all()  # the start's exits only: nothing else is reached


@pytest.mark.parametrize(
    ("ref", "seed"),
    [("paper2015/maze-n2-v1", 2016), ("paper2015/maze-n2-v1", 2018),
     ("paper2015-testbed/maze-n2-v1", 2015)],
)  # fmt: skip
def test_a_wall_two_robots_saw_differently_no_longer_holds_them(ref: str, seed: int) -> None:
    # maze-n2, probabilistic merger: runs 1 and 3 of the idealised family and run 0 of the
    # testbed family ended at 2000 s with no progress (93.7 %, 98.9 % and 98.6 % known), the
    # two robots taking goals along one wall face whose cells robot_0's scans held OCCUPIED
    # and robot_1's FREE: summed, they sat in the unknown band, and a frontier that no visit
    # could close came back after every scan. With the conflict rule each finishes in 518 s,
    # 547 s and 541 s.
    sim = _simulation(ref, "probabilistic", seed)
    _run_until(sim, 2000.0)
    assert sim.coverage() >= 0.99
    assert sim.t < 800.0
