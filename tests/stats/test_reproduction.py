"""The paper's findings F1–F5 as tests (mrscore.stats.reproduction, ``mrscore reproduce``):
results built by hand so that each finding holds, or fails in one known way."""

from __future__ import annotations

import json
import math
import sys
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pyarrow as pa
import pytest

from mrscore.cli import main
from mrscore.maps.grid import OccupancyGrid
from mrscore.runlog.io import write_runlog
from mrscore.runlog.model import MapSnapshot
from mrscore.scoring.results import RESULTS_SCHEMA, write_results
from mrscore.stats.reproduction import (
    check_findings,
    contribution_shares,
    failure_cause,
    holm,
)

SIZES = (1, 2, 4, 6, 8, 11, 14, 20, 25, 30)
TERRAINS = ("loop", "cross", "zigzag", "maze")
Metrics = Callable[[str, int, str, int], dict[str, float]]


def paper_like(terrain: str, n: int, merger: str, run: int) -> dict[str, float]:
    """Metrics that follow every finding: time and cost grow with n except on the maze, whose
    optimum is at 11 robots; zigzag is slowest; greedy maps are better, nothing else differs."""
    jitter = 1.0 + 0.01 * ((run * 7 + n * 3) % 5 - 2)  # the same for both mergers
    if terrain == "maze":
        time = 600.0 + 3.0 * (n - 11) ** 2
    else:
        time = {"loop": 150.0, "cross": 250.0, "zigzag": 900.0}[terrain] + 20.0 * n
    time *= jitter
    cost = 2.0 * time * (1 + (0.0 if terrain == "maze" else 0.1 * n))
    quality = (0.982 if merger == "greedy" else 0.978) + 0.0005 * ((run + n) % 3)
    return {
        "exploration_time": time,
        "exploration_cost": cost,
        "exploration_efficiency": 5000.0 / cost,
        "map_completeness": 0.99,
        "map_quality": quality,
    }


def table_of(metrics: Metrics, terrains: tuple[str, ...] = TERRAINS, runs: int = 5) -> pa.Table:
    rows: dict[str, list[object]] = {name: [] for name in RESULTS_SCHEMA.names}
    for terrain in terrains:
        for n in SIZES:
            for merger in ("greedy", "probabilistic"):
                for run in range(runs):
                    run_id = f"paper2015__{terrain}-n{n}-v1__nearest_frontier__{merger}__r{run}"
                    for metric, value in metrics(terrain, n, merger, run).items():
                        row = {
                            "results_version": 1,
                            "setup_id": f"paper2015/{terrain}-n{n}-v1",
                            "setup_hash": "0" * 64,
                            "sweep_id": "paper2015/sweep-v1",
                            "terrain": terrain,
                            "fleet_size": n,
                            "explorer": "nearest_frontier",
                            "merger": merger,
                            "algorithm": f"nearest_frontier+{merger}",
                            "run_id": run_id,
                            "run_index": run,
                            "seed": 2015 + run,
                            "status": "success",
                            "metric": metric,
                            "metric_version": 2,
                            "value": value,
                            "unit": "",
                            "censored": False,
                        }
                        for k, v in row.items():
                            rows[k].append(v)
    return pa.Table.from_pydict(rows, schema=RESULTS_SCHEMA)


def verdicts(table: pa.Table) -> dict[str, bool | None]:
    return {v.finding: v.holds for v in check_findings(table)}


def test_holm_adjusts_step_down() -> None:
    assert holm([0.01, 0.04, 0.03]) == pytest.approx([0.03, 0.06, 0.06])
    assert holm([0.5, 0.9]) == [1.0, 1.0]


def test_results_that_follow_the_paper_hold_f1_to_f4() -> None:
    # F5 needs the maps (its part b): untested from a results table alone.
    assert verdicts(table_of(paper_like)) == {
        "F1": True, "F2": True, "F3": True, "F4": True, "F5": None,
    }  # fmt: skip


def test_a_merger_slower_everywhere_breaks_f1_and_so_f4() -> None:
    def slower(terrain: str, n: int, merger: str, run: int) -> dict[str, float]:
        m = paper_like(terrain, n, merger, run)
        if merger == "probabilistic":
            m["exploration_time"] *= 1.3
        return m

    got = verdicts(table_of(slower))
    assert got["F1"] is False
    assert got["F4"] is False  # quality differs, but not "mainly"
    assert got["F2"] is True


def test_time_falling_with_the_fleet_breaks_f2() -> None:
    def falling(terrain: str, n: int, merger: str, run: int) -> dict[str, float]:
        m = paper_like(terrain, n, merger, run)
        if terrain == "loop":
            m["exploration_time"] = 3000.0 / n * (1 + 0.01 * run)
        return m

    v = {x.finding: x for x in check_findings(table_of(falling))}
    assert v["F2"].holds is False
    assert any(line.startswith("loop time") and "✗" in line for line in v["F2"].details)


def test_a_maze_best_with_the_largest_fleet_breaks_f3() -> None:
    def largest(terrain: str, n: int, merger: str, run: int) -> dict[str, float]:
        m = paper_like(terrain, n, merger, run)
        if terrain == "maze":
            m["exploration_time"] = 2000.0 / n
            m["exploration_cost"] = 1000.0 + n
        return m

    v = {x.finding: x for x in check_findings(table_of(largest))}
    assert v["F3"].holds is False
    assert "best fleet 30" in v["F3"].details[0]


def test_equal_quality_breaks_f4() -> None:
    def equal(terrain: str, n: int, merger: str, run: int) -> dict[str, float]:
        m = paper_like(terrain, n, "greedy", run)
        return m

    got = verdicts(table_of(equal))
    assert got["F1"] is True
    assert got["F4"] is False


def test_findings_whose_terrains_were_not_run_are_untested() -> None:
    v = {x.finding: x for x in check_findings(table_of(paper_like, terrains=("maze",), runs=3))}
    assert v["F2"].holds is None and "loop, cross or zigzag" in v["F2"].statistic
    assert v["F5"].holds is None
    assert v["F3"].holds is True
    assert v["F1"].holds is True


def _two_robot_run(tmp_path: Path, first_a: np.ndarray, first_b: np.ndarray) -> Path:
    from mrscore.runlog.model import RunLog
    from mrscore.setups.registry import default_registry
    from mrscore.sim import simulate

    setup = default_registry().get("paper2015/loop-n2-v1")
    proto = setup.protocol.model_copy(update={"timeout_s": 2.0})
    log = simulate(setup.model_copy(update={"protocol": proto}), seed=2015)
    grid = OccupancyGrid(np.zeros(first_a.shape, dtype=np.int8), 0.2)
    maps = [
        MapSnapshot(10.0, "robot_0", grid, first_a.astype(np.float32)),
        MapSnapshot(10.0, "robot_1", grid, first_b.astype(np.float32)),
    ]
    log = RunLog(log.meta, log.trajectories, maps, log.events)
    return write_runlog(log, tmp_path / "run")


def test_contribution_credits_each_cell_to_the_robot_that_knew_it_first(tmp_path: Path) -> None:
    nan = math.nan
    a = np.array([[1.0, 1.0, 1.0], [1.0, nan, 5.0]])
    b = np.array([[2.0, 2.0, 1.0], [nan, nan, 3.0]])
    run = _two_robot_run(tmp_path, a, b)
    # Five cells known; robot_0 first on three, robot_1 on one, one in the same step: split.
    assert contribution_shares(run) == pytest.approx({"robot_0": 0.7, "robot_1": 0.3})


def test_reproduce_prints_the_verdicts_of_a_results_file(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    path = tmp_path / "results.parquet"
    write_results(table_of(paper_like), path)
    monkeypatch.setattr(sys, "argv", ["mrscore", "reproduce", str(path)])
    with pytest.raises(SystemExit) as exc:
        main()
    assert exc.value.code == 0
    out = capsys.readouterr().out
    assert "F1 holds" in out and "F3 holds" in out and "F5 untested" in out
    monkeypatch.setattr(sys, "argv", ["mrscore", "reproduce", str(path), "--json"])
    with pytest.raises(SystemExit):
        main()
    doc = json.loads(capsys.readouterr().out)
    assert doc["runs"] == {"success": len(TERRAINS) * len(SIZES) * 2 * 5}
    got = {v["finding"]: v["verdict"] for v in doc["findings"]}
    assert got == {
        "F1": "holds", "F2": "holds", "F3": "holds", "F4": "holds", "F5": "untested",
    }  # fmt: skip


def test_reproduce_refuses_a_folder_without_results_in_one_line(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.setattr(sys, "argv", ["mrscore", "reproduce", str(tmp_path)])
    with pytest.raises(SystemExit) as exc:
        main()
    assert exc.value.code == 1
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "holds no results.parquet" in err


def test_a_failed_run_is_told_stalled_from_still_exploring() -> None:
    rising = [(0.0, 0.0), (1000.0, 0.5), (1600.0, 0.8), (2000.0, 0.95)]
    stalled = [(0.0, 0.0), (300.0, 0.877), (2000.0, 0.879)]
    assert failure_cause(rising) == "timeout while exploring"
    assert failure_cause(stalled) == "no progress"
    assert failure_cause([]) == "no progress"


def test_mergers_neither_equal_nor_different_leave_f1_and_f4_inconclusive() -> None:
    def erratic(terrain: str, n: int, merger: str, run: int) -> dict[str, float]:
        m = paper_like(terrain, n, merger, run)
        if merger == "probabilistic":
            # 15 % slower at one size, 15 % faster at the next: no direction, no equivalence.
            m["exploration_time"] *= 1.15 if SIZES.index(n) % 2 else 1 / 1.15
        return m

    v = {x.finding: x for x in check_findings(table_of(erratic))}
    assert v["F1"].label == "inconclusive"
    assert v["F4"].label == "inconclusive"
    assert v["F2"].label == "holds"
