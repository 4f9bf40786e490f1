"""Doors on schedule, collisions, and plugins registered by third parties."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from sim_setups import build_setup

from mrscore.adapters.ground_truth import load_ground_truth
from mrscore.errors import SimulationError
from mrscore.maps.ground_truth import start_cells
from mrscore.maps.regions import explorable_region
from mrscore.sim import (
    FleetSimulation,
    FrontierView,
    create_explorer,
    create_merger,
    explorers,
    register_explorer,
    simulate,
    unregister_explorer,
)
from mrscore.sim.plugins import Registry

# Left and right halves of a 10 m room, joined only by a door at x = 5.0..5.2, y = 4..6.
WALLS = ((5.0, 0.0, 5.2, 4.0), (5.0, 6.0, 5.2, 10.0))
DOOR = {"door1": (5.0, 4.0, 5.2, 6.0)}


def _sim(setup):  # type: ignore[no-untyped-def]
    gt = load_ground_truth(setup)
    grid = gt.grid(setup.protocol.scoring_resolution_m, gt.initially_open)
    region = explorable_region(grid.trinary(), start_cells(setup, grid))
    return FleetSimulation(
        setup, gt, region, create_explorer("nearest_frontier"), create_merger("greedy")
    )


def test_a_closed_door_blocks_until_it_opens(tmp_path: Path) -> None:
    # E is taken with the door in its initial (closed) state, as the scorer does; a target of
    # the whole of E keeps the run going after the door opens.
    events = [{"kind": "door", "t_s": 6.0, "door": "door1", "action": "open"}]
    setup = build_setup(
        tmp_path,
        walls=WALLS,
        doors=DOOR,
        events=events,
        timeout_s=30.0,
        target=1.0,
        max_range_m=2.5,
    )
    log = simulate(setup, seed=0)
    doors = [e for e in log.events if e.kind == "door"]
    assert [(e.t_s, e.data) for e in doors] == [(6.0, {"door": "door1", "action": "open"})]
    first = log.maps.snapshot("robot_0", 0).first_known_s
    assert first is not None
    right = first[:, 28:]  # x >= 5.6 m: beyond the door
    assert np.isfinite(right).any()  # explored once the door opened ...
    assert np.nanmin(right) >= 6.0  # ... and never before


def test_door_events_must_name_a_door(tmp_path: Path) -> None:
    from mrscore.errors import GroundTruthError

    events = [{"kind": "door", "t_s": 1.0, "door": "nodoor", "action": "open"}]
    setup = build_setup(tmp_path, walls=WALLS, doors=DOOR, events=events)
    with pytest.raises(GroundTruthError, match="nodoor"):
        simulate(setup)


def test_collisions_are_counted_and_prevented(tmp_path: Path) -> None:
    setup = build_setup(tmp_path, starts=((3.0, 5.0), (4.0, 5.0), (0.6, 2.0)))
    sim = _sim(setup)
    try:
        a, b, c = sim.robots
        # Drive the first two at each other and the third into the outer wall at x = 0.2.
        a.path = np.array([[3.0, 5.0], [6.0, 5.0]])
        b.path = np.array([[4.0, 5.0], [1.0, 5.0]])
        b.yaw = b.eyaw = math.pi
        c.path = np.array([[0.6, 2.0], [-1.0, 2.0]])
        c.yaw = c.eyaw = math.pi
        for _ in range(30):
            sim.motion.move()
            sim.fleet.steps += 1
            sim.fleet.t = sim.fleet.steps * 0.1
            assert math.hypot(a.x - b.x, a.y - b.y) >= 0.5 - 1e-9
            assert c.x >= 0.2 + 0.25 - 0.2  # never deeper than one cell into the wall
        hits = [(e.robot, e.data["with"]) for e in sim.fleet.events if e.kind == "collision"]
        assert ("robot_0", "robot_1") in hits and ("robot_1", "robot_0") in hits
        assert ("robot_2", "wall") in hits
    finally:
        sim.world.close()


def test_third_party_explorer_is_used_by_simulate(tmp_path: Path) -> None:
    calls: list[int] = []

    @register_explorer("test_farthest")
    class FarthestFrontier:
        def reset(self, seed: int) -> None:
            calls.clear()

        def choose(self, view: FrontierView) -> int | None:
            d = view.distances_m()
            calls.append(len(view))
            ok = np.isfinite(d)
            return int(np.argmax(np.where(ok, d, -1.0))) if ok.any() else None

    try:
        assert "test_farthest" in explorers()
        setup = build_setup(tmp_path, walls=WALLS[:1], target=0.9)
        log = simulate(setup, explorer="test_farthest", seed=0)
        assert calls and log.meta.algorithm.explorer == "test_farthest"
        assert log.meta.status == "completed"
        with pytest.raises(SimulationError, match="already registered"):
            register_explorer("test_farthest")(lambda: None)
    finally:
        unregister_explorer("test_farthest")
    assert "test_farthest" not in explorers()


def test_registry_loads_entry_points(monkeypatch: pytest.MonkeyPatch) -> None:
    from importlib.metadata import EntryPoint

    import mrscore.registry

    ep = EntryPoint(
        "ep_nearest", "mrscore.sim.explorers:NearestFrontierExplorer", "mrscore.explorers"
    )
    monkeypatch.setattr(
        mrscore.registry, "entry_points", lambda group: [ep] if group == "g" else []
    )
    reg: Registry[object] = Registry("explorer", "g")
    assert reg.names() == ["ep_nearest"]
    assert type(reg.create("ep_nearest")).__name__ == "NearestFrontierExplorer"
