"""A tiny real world for report and leaderboard tests: a 10 m x 10 m room with one block as a
reference setup in a temporary registry, RunLogs built in code, written, scored and turned into
a results table with the library's own writers."""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import yaml

from mrscore.maps.grid import OccupancyGrid
from mrscore.runlog.model import MERGED, InMemoryMaps, MapSnapshot, RunLog
from mrscore.setups.registry import SetupDatabase
from mrscore.spec.runlog import AlgorithmInfo, RunMeta
from mrscore.spec.scorecard import ScoreCard
from mrscore.spec.setup import Setup
from mrscore.trajectories.trajectory import Trajectory

GEOMETRY = {
    "kind": "geometry",
    "spec_version": 1,
    "extent": {"x_min_m": 0.0, "y_min_m": 0.0, "x_max_m": 10.0, "y_max_m": 10.0},
    "obstacles": [
        {"id": "south", "polygon": [[0, 0], [10, 0], [10, 0.5], [0, 0.5]]},
        {"id": "north", "polygon": [[0, 9.5], [10, 9.5], [10, 10], [0, 10]]},
        {"id": "west", "polygon": [[0, 0.5], [0.5, 0.5], [0.5, 9.5], [0, 9.5]]},
        {"id": "east", "polygon": [[9.5, 0.5], [10, 0.5], [10, 9.5], [9.5, 9.5]]},
        {"id": "block", "role": "block", "polygon": [[4, 4], [6, 4], [6, 6], [4, 6]]},
    ],
}


def setup_doc(
    terrain: str, fleet: int, runs: int = 2, resolution_m: float = 0.5
) -> dict[str, object]:
    return {
        "kind": "setup",
        "spec_version": 1,
        "id": f"tiny/{terrain}-n{fleet}-v1",
        "title": f"tiny {terrain}, {fleet} robots",
        "labels": {"terrain": terrain, "fleet_size": str(fleet)},
        "robot_types": [
            {
                "name": "bot",
                "locomotion": {
                    "max_linear_speed_m_s": 1.0,
                    "max_angular_speed_rad_s": 1.0,
                    "footprint_radius_m": 0.2,
                },
                "laser": {"beams": 181, "field_of_view_deg": 180, "max_range_m": 4.0, "rate_hz": 5},
            }
        ],
        "fleet": {
            "groups": [{"robot_type": "bot", "count": fleet}],
            "start": {"kind": "line", "first": {"x_m": 2.5, "y_m": 7.5}, "step_y_m": -1.5},
        },
        "environment": {
            "extent": {"x_min_m": 0.0, "y_min_m": 0.0, "x_max_m": 10.0, "y_max_m": 10.0},
            "ground_truth": {"kind": "geometry", "file": "room.geometry.yaml"},
        },
        "protocol": {
            "target_explored_fraction": 0.9,
            "timeout_s": 100.0,
            "runs": runs,
            "scoring_resolution_m": resolution_m,
        },
    }


def make_registry(
    root: Path,
    terrains: tuple[str, ...] = ("room",),
    fleets: tuple[int, ...] = (1, 2),
    runs: int = 2,
    resolution_m: float = 0.5,
) -> SetupDatabase:
    """A registry under ``root`` with one setup per terrain × fleet size (the scoring
    resolution is also the simulator's map resolution)."""
    root.mkdir(parents=True, exist_ok=True)
    (root / "room.geometry.yaml").write_text(yaml.safe_dump(GEOMETRY))
    for terrain in terrains:
        for n in fleets:
            doc = setup_doc(terrain, n, runs, resolution_m)
            (root / f"{terrain}-n{n}.yaml").write_text(yaml.safe_dump(doc))
    return SetupDatabase(root)


def make_runlog(
    setup: Setup,
    *,
    explorer: str,
    merger: str,
    run_index: int,
    speed: float = 1.0,
    fail: bool = False,
    name: str | None = None,
) -> RunLog:
    """A run whose robots sweep the room left to right: cell (r, c) becomes known at
    t = c / speed seconds; two cells are wrong (map errors); ``fail`` leaves the right
    third unknown so the target is never reached."""
    from mrscore.adapters.ground_truth import load_ground_truth
    from mrscore.spec.hashing import setup_hash

    gt = load_ground_truth(setup).grid(0.5)
    data = gt.data.copy()
    rows, cols = data.shape
    first = np.tile((np.arange(cols, dtype=np.float32) + 1.0) / speed, (rows, 1))
    if fail:
        data[:, 2 * cols // 3 :] = -1
        first[:, 2 * cols // 3 :] = np.nan
    data[3, 3] = 100 - data[3, 3]  # a wrong cell
    data[10, 12] = 100 - data[10, 12]  # another
    end = float(np.nanmax(first)) + 1.0
    robots = [rid for rid, _ in setup.robots()]
    snaps = []
    trajectories = {}
    for i, rid in enumerate(robots):
        t = np.linspace(0.0, end, 25)
        y = 8.5 - i * 1.0 + 0.3 * np.sin(t + run_index)
        x = 1.5 + 7.0 * t / end
        path = Trajectory(t, np.column_stack([x, y]), np.zeros_like(t))
        trajectories[rid] = {"ground_truth": path}
        grid = OccupancyGrid(data.copy(), 0.5, gt.origin)
        snaps.append(MapSnapshot(end, rid, grid, first.copy()))
    merged = OccupancyGrid(data.copy(), 0.5, gt.origin)
    snaps.append(MapSnapshot(end, MERGED, merged, first.copy()))
    meta = RunMeta(
        run_id=f"{setup.id.replace('/', '__')}__{explorer}__{merger}__r{run_index}",
        setup_id=setup.id,
        setup_hash=setup_hash(setup),
        algorithm=AlgorithmInfo(explorer=explorer, merger=merger, name=name),
        seed=1000 + run_index,
        run_index=run_index,
        status="timeout" if fail else "completed",
        robots=tuple(robots),
        start_time_s=0.0,
        end_time_s=end,
    )
    return RunLog(meta=meta, trajectories=trajectories, maps=InMemoryMaps(snaps))


@dataclass
class Sweep:
    """What :func:`make_sweep` wrote."""

    out: Path
    registry: SetupDatabase
    cards: list[ScoreCard]


def make_sweep(
    tmp: Path,
    *,
    algorithms: tuple[tuple[str, str], ...] = (
        ("frontier", "greedy"),
        ("frontier", "probabilistic"),
    ),
    terrains: tuple[str, ...] = ("room",),
    fleets: tuple[int, ...] = (1, 2),
    runs: int = 2,
    fail_last: bool = True,
    name: str | None = None,
) -> Sweep:
    """A ``mrscore run``-shaped output folder: runs/<id>/ (RunLog + scorecard.json) and
    results.parquet, scored by the real scorer. With ``fail_last`` every run of the last
    algorithm on the largest fleet fails. ``name`` gives every run the same display name
    (as a simulator does)."""
    from mrscore.runlog.io import write_runlog
    from mrscore.scoring.results import scorecards_to_table, write_results
    from mrscore.scoring.score import score_run, write_scorecard

    registry = make_registry(tmp / "registry", terrains, fleets, runs)
    tmp.mkdir(parents=True, exist_ok=True)
    out = tmp / "sweep"
    (out / "runs").mkdir(parents=True)
    cards = []
    setups = {}
    for terrain in terrains:
        for n in fleets:
            setup = registry.get(f"tiny/{terrain}-n{n}-v1")
            setups[setup.id] = setup
            for a, (explorer, merger) in enumerate(algorithms):
                for r in range(runs):
                    fail = fail_last and a == len(algorithms) - 1 and n == fleets[-1]
                    speed = (1.0 + 0.3 * a) * math.sqrt(n) * (1.0 + 0.05 * r)
                    log = make_runlog(
                        setup,
                        explorer=explorer,
                        merger=merger,
                        run_index=r,
                        speed=speed,
                        fail=fail,
                        name=name,
                    )
                    run_dir = out / "runs" / log.meta.run_id
                    write_runlog(log, run_dir)
                    card = score_run(log, setup)
                    write_scorecard(card, run_dir / "scorecard.json")
                    cards.append(card)
    write_results(scorecards_to_table(cards, setups), out / "results.parquet")
    return Sweep(out=out, registry=registry, cards=cards)
