"""The runner end to end with the real simulator on a tiny room: the output folder, executors
that agree, resume after SIGKILL, crashes recorded and retried, never overwriting, sweep
subsets (``where``), the laser backend, and the run pages of the report."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path
from typing import Any, get_args

import pyarrow as pa
import pytest
import yaml
from runner_helpers import (
    dying_task,
    flaky_task,
    seed_task,
    wait_for,
    write_setup,
    write_sweep,
)

from mrscore.errors import MrscoreError
from mrscore.runlog.io import read_runlog
from mrscore.runner import RunOptions, RunStore, RunSummary, run
from mrscore.runner import sweep as sweep_module
from mrscore.runner.options import LASER_BACKENDS
from mrscore.runner.reference import default_out_dir, plan_sweep
from mrscore.scoring.results import read_results
from mrscore.scoring.score import read_scorecard
from mrscore.setups.registry import SetupDatabase
from mrscore.sim import LaserBackend, register_explorer, unregister_explorer
from mrscore.sim.explorers import FrontierView
from mrscore.spec.hashing import setup_hash
from mrscore.spec.loader import load_sweep
from mrscore.spec.sweep import expand

N1 = "test__room-n1-v1__nearest_frontier__greedy__r0"
N2 = "test__room-n2-v1__nearest_frontier__greedy__r0"


def _seed_run(ref: str, **options: Any) -> RunSummary:
    """``run`` with the quick seed-only task, in-process, quiet, without a report."""
    defaults: dict[str, Any] = {"workers": 1, "progress": False, "report": False}
    return run(ref, RunOptions(**{**defaults, **options}), task=seed_task)


def _sorted(table: pa.Table) -> list[dict[str, Any]]:
    rows = table.to_pylist()
    return sorted(rows, key=lambda r: (r["run_id"], r["metric"]))


def _run_dirs(out: Path) -> list[str]:
    return sorted(p.name for p in (out / "runs").iterdir() if p.is_dir())


def _run_pages(out: Path) -> list[str]:
    return sorted(p.name for p in (out / "runs").glob("*.html"))


def test_a_sweep_writes_runs_results_summary_and_plan(tmp_path: Path) -> None:
    sweep_file = write_sweep(tmp_path / "in")
    out = tmp_path / "out"
    summary = run(str(sweep_file), RunOptions(out_dir=out, workers=1, progress=False))

    assert summary.report_path == out / "report.html" and summary.report_path.is_file()
    assert (summary.planned, summary.skipped, summary.executed, summary.attempts) == (2, 0, 2, 2)
    assert summary.failed == ()
    assert _run_dirs(out) == [N1, N2]  # nothing half-done (staging) left behind
    # A small sweep: the report links a page per run, written beside the run folders.
    assert _run_pages(out) == [f"{N1}.html", f"{N2}.html"]
    html = summary.report_path.read_text()
    assert f'href="runs/{N1}.html"' in html and f'href="runs/{N2}.html"' in html
    for run_id in (N1, N2):
        card = read_scorecard(out / "runs" / run_id / "scorecard.json")
        runlog = read_runlog(out / "runs" / run_id)
        assert card.run_id == runlog.meta.run_id == run_id
        assert runlog.meta.algorithm.explorer == "nearest_frontier"
    setups = expand(load_sweep(sweep_file), sweep_file.parent)
    plan = json.loads((out / "plan.json").read_text())
    assert plan["reference"] == str(sweep_file)
    assert plan["sweep_id"] == "test/room-sweep-v1"
    assert {s["id"]: s["hash"] for s in plan["setups"]} == {s.id: setup_hash(s) for s in setups}
    assert [r["run_id"] for r in plan["runs"]] == [N1, N2]
    assert [r["seed"] for r in plan["runs"]] == [1000, 1000]  # protocol.seed_for(0)

    table = read_results(out / "results.parquet")
    assert sorted(set(table.column("run_id").to_pylist())) == [N1, N2]
    assert set(table.column("sweep_id").to_pylist()) == {"test/room-sweep-v1"}
    assert sorted(set(table.column("fleet_size").to_pylist())) == [1, 2]
    csv_lines = (out / "summary.csv").read_text().splitlines()
    assert csv_lines[0].startswith("setup_id,algorithm,runs,successes,crashed,")
    assert [line.split(",")[:3] for line in csv_lines[1:]] == [
        ["test/room-n1-v1", "nearest_frontier+greedy", "1"],
        ["test/room-n2-v1", "nearest_frontier+greedy", "1"],
    ]
    assert [(r.setup_id, r.runs) for r in summary.rows] == [
        ("test/room-n1-v1", 1),
        ("test/room-n2-v1", 1),
    ]
    time_s = table.filter(pa.compute.equal(table.column("metric"), "exploration_time"))
    medians = {r.setup_id: r.metrics["exploration_time"].median for r in summary.rows}
    assert medians == dict(
        zip(time_s.column("setup_id").to_pylist(), time_s.column("value").to_pylist(), strict=True)
    )


def test_process_pool_and_dask_give_the_in_process_results(tmp_path: Path) -> None:
    sweep_file = write_sweep(tmp_path / "in")
    tables = {}
    executors: dict[str, dict[str, Any]] = {
        "inline": {"workers": 1},
        "pool": {"executor": "local", "workers": 2},
        "dask": {"executor": "dask", "workers": 2},
    }
    for name, options in executors.items():
        summary = run(
            str(sweep_file),
            RunOptions(out_dir=tmp_path / name, progress=False, report=False, **options),
        )
        assert summary.failed == () and summary.executed == 2
        tables[name] = _sorted(read_results(tmp_path / name / "results.parquet"))
    assert len(tables["inline"]) > 10
    assert tables["pool"] == tables["inline"]
    assert tables["dask"] == tables["inline"]


def _mtimes(out: Path) -> dict[str, int]:
    return {p.parent.name: p.stat().st_mtime_ns for p in (out / "runs").glob("*/scorecard.json")}


def test_resume_after_sigkill_redoes_nothing_and_loses_nothing(tmp_path: Path) -> None:
    # Runs that cannot reach the target go to the timeout: each takes long enough that the
    # kill lands between runs, not after the last one.
    sweep_file = write_sweep(tmp_path / "in", timeout_s=90.0)
    doc = yaml.safe_load(sweep_file.read_text())
    doc["base"]["protocol"]["target_explored_fraction"] = 0.999
    doc["base"]["protocol"]["runs"] = 3
    sweep_file.write_text(yaml.safe_dump(doc))
    out = tmp_path / "killed"
    command = [
        sys.executable,
        "-m",
        "mrscore",
        "run",
        str(sweep_file),
        "--out",
        str(out),
        "--workers",
        "1",
        "--no-progress",
    ]
    proc = subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    try:
        wait_for(
            lambda: list((out / "runs").glob("*/scorecard.json")), "a run finishing", proc=proc
        )
        proc.send_signal(signal.SIGKILL)
    finally:
        proc.wait()
    before = _mtimes(out)
    contents = {k: (out / "runs" / k / "scorecard.json").read_bytes() for k in before}
    assert 1 <= len(before) < 6, "the kill must land while runs remain"

    summary = run(
        str(sweep_file),
        RunOptions(out_dir=out, workers=1, resume=True, progress=False, report=False),
    )
    assert summary.skipped == len(before)
    assert summary.executed == 6 - len(before)
    after = _mtimes(out)
    assert {k: after[k] for k in before} == before  # finished runs untouched
    assert {k: (out / "runs" / k / "scorecard.json").read_bytes() for k in before} == contents
    assert len(after) == 6
    assert not [p for p in (out / "runs").iterdir() if p.name.startswith(".")]

    fresh = tmp_path / "fresh"
    run(str(sweep_file), RunOptions(out_dir=fresh, workers=1, progress=False, report=False))
    assert _sorted(read_results(out / "results.parquet")) == _sorted(
        read_results(fresh / "results.parquet")
    )


class _CrashingExplorer:
    """Chooses the nearest frontier twice, then raises (a buggy third-party explorer)."""

    def __init__(self) -> None:
        self.calls = 0

    def reset(self, seed: int) -> None:
        self.calls = 0

    def choose(self, view: FrontierView) -> int | None:
        self.calls += 1
        if self.calls > 2:
            msg = "explorer bug: no goal after 2 steps"
            raise ZeroDivisionError(msg)
        return view.nearest()


@pytest.fixture
def crashing_explorer() -> Iterator[str]:
    register_explorer("test_crashing")(_CrashingExplorer)
    yield "test_crashing"
    unregister_explorer("test_crashing")


def test_a_crashing_explorer_is_recorded_as_failed_and_retried(
    tmp_path: Path, crashing_explorer: str
) -> None:
    setup_file = write_setup(tmp_path / "in")
    out = tmp_path / "out"
    summary = run(
        str(setup_file),
        RunOptions(
            out_dir=out,
            explorers=["nearest_frontier", crashing_explorer],
            workers=1,
            retries=2,
            progress=False,
            report=False,
        ),
    )
    crashed = "test__room-v1__test_crashing__greedy__r0"
    assert summary.failed == (crashed,)
    assert summary.attempts == 1 + 3
    record = json.loads((out / "runs" / crashed / "error.json").read_text())
    assert [a["attempt"] for a in record["attempts"]] == [1, 2, 3]  # bounded: 1 + 2 retries
    for attempt in record["attempts"]:
        assert attempt["type"] == "ZeroDivisionError"
        assert attempt["message"] == "explorer bug: no goal after 2 steps"
        assert "in choose" in attempt["traceback"]
    assert record["run"]["explorer"] == crashing_explorer
    assert not (out / "runs" / crashed / "scorecard.json").exists()

    table = read_results(out / "results.parquet")
    status = dict(
        zip(table.column("run_id").to_pylist(), table.column("status").to_pylist(), strict=False)
    )
    assert status[crashed] == "failed"
    assert status["test__room-v1__nearest_frontier__greedy__r0"] == "success"
    rows = {r.algorithm: r for r in summary.rows}
    assert (rows["test_crashing+greedy"].runs, rows["test_crashing+greedy"].crashed) == (1, 1)

    # A resumed sweep tries the crashed run again (the budget is per invocation) and keeps
    # every attempt on record.
    again = run(
        str(setup_file),
        RunOptions(
            out_dir=out,
            explorers=["nearest_frontier", crashing_explorer],
            workers=1,
            retries=0,
            resume=True,
            progress=False,
            report=False,
        ),
    )
    assert (again.skipped, again.attempts, again.failed) == (1, 1, (crashed,))
    record = json.loads((out / "runs" / crashed / "error.json").read_text())
    assert [a["attempt"] for a in record["attempts"]] == [1, 2, 3, 1]


def test_a_transient_failure_succeeds_on_retry(tmp_path: Path) -> None:
    out = tmp_path / "out"
    summary = run(
        str(write_setup(tmp_path / "in")),
        RunOptions(out_dir=out, workers=1, retries=1, progress=False, report=False),
        task=flaky_task,
    )
    run_id = "test__room-v1__nearest_frontier__greedy__r0"
    assert (summary.failed, summary.attempts, summary.executed) == ((), 2, 1)
    assert (out / "runs" / run_id / "scorecard.json").is_file()
    record = json.loads((out / "runs" / run_id / "error.json").read_text())
    assert [(a["attempt"], a["type"]) for a in record["attempts"]] == [(1, "OSError")]


def test_no_retries_means_one_attempt(tmp_path: Path) -> None:
    summary = run(
        str(write_setup(tmp_path / "in")),
        RunOptions(out_dir=tmp_path / "out", workers=1, retries=0, progress=False, report=False),
        task=flaky_task,
    )
    assert (summary.attempts, len(summary.failed)) == (1, 1)


def test_a_dead_worker_process_is_retried(tmp_path: Path) -> None:
    out = tmp_path / "out"
    summary = run(
        str(write_setup(tmp_path / "in")),
        RunOptions(out_dir=out, executor="local", workers=2, progress=False, report=False),
        task=dying_task,
    )
    run_id = "test__room-v1__nearest_frontier__greedy__r0"
    assert (summary.failed, summary.attempts) == ((), 2)
    record = json.loads((out / "runs" / run_id / "error.json").read_text())
    assert [a["type"] for a in record["attempts"]] == ["WorkerDied"]


def test_a_folder_with_results_is_never_overwritten(tmp_path: Path) -> None:
    setup_file = write_setup(tmp_path / "in")
    out = tmp_path / "out"
    _seed_run(str(setup_file), out_dir=out)
    before = _mtimes(out)
    with pytest.raises(
        MrscoreError,
        match=r"out: already holds the results of a sweep and is never overwritten; add "
        r"--resume to continue it, or give another --out folder$",
    ):
        _seed_run(str(setup_file), out_dir=out)
    assert _mtimes(out) == before


def test_extend_adds_runs_and_keeps_the_finished_ones(tmp_path: Path) -> None:
    setup_file = write_setup(tmp_path / "in")
    out = tmp_path / "out"
    _seed_run(str(setup_file), out_dir=out, runs=1)
    before = _mtimes(out)
    summary = _seed_run(str(setup_file), out_dir=out, runs=3, extend=True)
    assert (summary.skipped, summary.executed, summary.planned) == (1, 2, 3)
    after = _mtimes(out)
    assert {k: after[k] for k in before} == before
    assert len(read_results(out / "results.parquet").column("run_id").unique()) == 3
    # The grown plan is the folder's plan now: a plain resume of it runs nothing.
    again = _seed_run(str(setup_file), out_dir=out, runs=3, resume=True)
    assert (again.skipped, again.executed, again.planned) == (3, 0, 3)


def test_resume_refuses_another_run_count(tmp_path: Path) -> None:
    setup_file = write_setup(tmp_path / "in")  # protocol.runs is 1
    out = tmp_path / "out"
    _seed_run(str(setup_file), out_dir=out, runs=3)
    before = _mtimes(out)
    plan = (out / "plan.json").read_bytes()
    with pytest.raises(
        MrscoreError,
        match=r"out/plan.json: runs per setup and algorithm = 3: these runs were planned with 3 "
        r"runs of each setup and algorithm, now 5; resume with --runs 3, or add --extend to "
        r"grow the folder's plan to 5 runs \(finished runs are kept\)$",
    ):
        _seed_run(str(setup_file), out_dir=out, runs=5, resume=True)
    # Without --runs the setup's protocol.runs (1) would be the count: refused as well.
    with pytest.raises(MrscoreError, match=r"now 1; resume with --runs 3 \(a folder's plan "):
        _seed_run(str(setup_file), out_dir=out, resume=True)
    assert _mtimes(out) == before and (out / "plan.json").read_bytes() == plan
    again = _seed_run(str(setup_file), out_dir=out, runs=3, resume=True)
    assert (again.skipped, again.executed) == (3, 0)
    # --extend only adds: with fewer runs the folder keeps its three.
    fewer = _seed_run(str(setup_file), out_dir=out, runs=2, extend=True)
    assert (fewer.planned, fewer.skipped, fewer.executed) == (3, 3, 0)
    assert _mtimes(out) == before


def test_resume_refuses_other_algorithms_unless_extended(tmp_path: Path) -> None:
    setup_file = write_setup(tmp_path / "in")
    out = tmp_path / "out"
    _seed_run(str(setup_file), out_dir=out, mergers=["greedy"])
    with pytest.raises(
        MrscoreError,
        match=r"plan.json: mergers = 'greedy': these runs were planned for these mergers, now "
        r"probabilistic; resume with --merger greedy, or add --extend to add them to the "
        r"folder's plan \(finished runs are kept\)$",
    ):
        _seed_run(str(setup_file), out_dir=out, mergers=["probabilistic"], resume=True)
    grown = _seed_run(str(setup_file), out_dir=out, mergers=["probabilistic"], extend=True)
    assert (grown.planned, grown.skipped, grown.executed) == (2, 1, 1)


def test_resume_refuses_a_changed_setup(tmp_path: Path) -> None:
    setup_file = write_setup(tmp_path / "in")
    out = tmp_path / "out"
    _seed_run(str(setup_file), out_dir=out)
    geometry = tmp_path / "in" / "room.geometry.yaml"
    doc = yaml.safe_load(geometry.read_text())
    doc["obstacles"][-1]["polygon"][2] = [4.2, 2.0]  # a shorter middle wall
    doc["obstacles"][-1]["polygon"][3] = [4.0, 2.0]
    geometry.write_text(yaml.safe_dump(doc))
    with pytest.raises(
        MrscoreError,
        match=r"plan.json: setup test/room-v1 hash = '[0-9a-f]{12}': the setup changed since "
        r"these runs were made \(now [0-9a-f]{12}\); results of different setups must not mix; "
        r"run it into a new --out folder$",
    ):
        _seed_run(str(setup_file), out_dir=out, resume=True)


def test_resume_refuses_another_seed(tmp_path: Path) -> None:
    setup_file = write_setup(tmp_path / "in")
    out = tmp_path / "out"
    _seed_run(str(setup_file), out_dir=out)
    with pytest.raises(
        MrscoreError,
        match=r"seed = 1000: was planned with this seed, now 7; "
        r"resume with the same --seed",
    ):
        _seed_run(str(setup_file), out_dir=out, seed=7, resume=True)


def test_resume_refuses_another_reference(tmp_path: Path) -> None:
    out = tmp_path / "out"
    _seed_run(str(write_setup(tmp_path / "a")), out_dir=out)
    other = write_setup(tmp_path / "b", setup_id="test/other-v1")
    with pytest.raises(
        MrscoreError,
        match=r"setups = 'test/room-v1': this folder holds runs of "
        r"a setup that the reference does not contain",
    ):
        _seed_run(str(other), out_dir=out, resume=True)


def test_unknown_explorer_lists_the_registered_ones(tmp_path: Path) -> None:
    with pytest.raises(
        MrscoreError,
        match=r"--explorer = 'frontierz': unknown explorer; use one "
        r"of .*nearest_frontier",
    ):
        run(
            str(write_setup(tmp_path / "in")),
            RunOptions(
                out_dir=tmp_path / "out", explorers=["frontierz"], progress=False, report=False
            ),
        )
    assert not (tmp_path / "out").exists()  # refused before anything is written


def test_missing_file_and_negative_retries_are_one_line(tmp_path: Path) -> None:
    with pytest.raises(
        MrscoreError,
        match=r"nope.yaml: no such setup or sweep file; give a "
        r"setup id, a sweep id",
    ):
        run(
            str(tmp_path / "nope.yaml"),
            RunOptions(out_dir=tmp_path / "out", progress=False, report=False),
        )
    with pytest.raises(MrscoreError, match=r"--retries = -1: must be 0 or more"):
        run(str(write_setup(tmp_path / "in")), RunOptions(out_dir=tmp_path / "o", retries=-1))


def test_registry_ids_resolve_with_the_sweep_algorithms(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    root = tmp_path / "db" / "test"
    write_sweep(root, explorers=("nearest_frontier",), mergers=("greedy", "probabilistic"))
    registry = SetupDatabase(tmp_path / "db")
    monkeypatch.setattr("mrscore.setups.registry.default_registry", lambda: registry)
    summary = _seed_run("test/room-sweep-v1", out_dir=tmp_path / "out", runs=1)
    assert summary.planned == 4
    assert _run_dirs(tmp_path / "out") == sorted(
        f"test__room-n{n}-v1__nearest_frontier__{m}__r0"
        for n in (1, 2)
        for m in ("greedy", "probabilistic")
    )
    one = _seed_run(
        "test/room-n2-v1",
        out_dir=tmp_path / "one",
        runs=1,
        mergers=["probabilistic"],
    )
    assert one.planned == 1
    assert os.listdir(tmp_path / "one" / "runs") == [
        "test__room-n2-v1__nearest_frontier__probabilistic__r0"
    ]


def test_a_folder_in_use_by_another_run_is_refused(tmp_path: Path) -> None:
    setup_file = write_setup(tmp_path / "in")
    out = tmp_path / "out"
    with (
        RunStore(out.resolve()).locked(),
        pytest.raises(
            MrscoreError,
            match=rf"out: is being written by another mrscore run \(pid {os.getpid()}\); wait",
        ),
    ):
        _seed_run(str(setup_file), out_dir=out)
    # Released with the holder: the folder is usable again.
    _seed_run(str(setup_file), out_dir=out)


# --------------------------------------------------------------------------- subsets


def test_where_runs_a_subset_records_it_and_resumes_it(tmp_path: Path) -> None:
    sweep_file = write_sweep(tmp_path / "in", sizes=(1, 2, 3))
    out = tmp_path / "out"
    summary = run(
        str(sweep_file),
        RunOptions(out_dir=out, where=["n=2..3"], workers=1, progress=False, report=False),
    )
    n3 = "test__room-n3-v1__nearest_frontier__greedy__r0"
    assert (summary.planned, summary.executed, summary.failed) == (2, 2, ())
    assert _run_dirs(out) == [N2, n3]
    plan = json.loads((out / "plan.json").read_text())
    assert plan["options"]["where"] == {"n": ["2..3"]}
    assert [s["id"] for s in plan["setups"]] == ["test/room-n2-v1", "test/room-n3-v1"]
    assert sorted(set(read_results(out / "results.parquet").column("run_id").to_pylist())) == [
        N2,
        n3,
    ]

    before = _mtimes(out)
    again = run(
        str(sweep_file),
        RunOptions(
            out_dir=out, where=["n=2..3"], workers=1, resume=True, progress=False, report=False
        ),
    )
    assert (again.planned, again.skipped, again.executed) == (2, 2, 0)
    assert _mtimes(out) == before


@pytest.mark.parametrize(
    ("where", "now"), [(["n=2"], "--where n=2"), (None, r"\(none\)"), (["n=3,2"], "--where n=3,2")]
)
def test_resume_refuses_another_subset(tmp_path: Path, where: list[str] | None, now: str) -> None:
    sweep_file = write_sweep(tmp_path / "in", sizes=(1, 2, 3))
    out = tmp_path / "out"
    options: dict[str, Any] = {"workers": 1, "progress": False, "report": False}
    run(str(sweep_file), RunOptions(out_dir=out, where=["n=2,3"], **options), task=seed_task)
    with pytest.raises(
        MrscoreError,
        match=rf"plan.json: options.where = '--where n=2,3': these runs were made for this "
        rf"subset of setups, now {now}; resume with the same --where, or run it into a new "
        r"--out folder$",
    ):
        run(
            str(sweep_file),
            RunOptions(out_dir=out, where=where, resume=True, **options),
            task=seed_task,
        )


def test_where_errors_come_before_anything_is_written(tmp_path: Path) -> None:
    sweep_file = write_sweep(tmp_path / "in")
    with pytest.raises(
        MrscoreError, match=r"--where = 'terrain': is not an axis of this sweep; use one of n$"
    ):
        run(
            str(sweep_file),
            RunOptions(out_dir=tmp_path / "out", where=["terrain=maze"], progress=False),
        )
    with pytest.raises(
        MrscoreError, match=r"--where n = '5': selects no setup; the values of n are 1, 2$"
    ):
        run(str(sweep_file), RunOptions(out_dir=tmp_path / "out", where=["n=5"], progress=False))
    assert not (tmp_path / "out").exists()


def test_plan_sweep_and_the_default_folder_of_a_subset(tmp_path: Path) -> None:
    sweep_file = write_sweep(tmp_path / "in", sizes=(1, 2, 3, 4))
    planned = plan_sweep(str(sweep_file), where=["n=1", "n=3..4"], runs=2)
    assert [s.id for s in planned.resolved.setups] == [
        "test/room-n1-v1",
        "test/room-n3-v1",
        "test/room-n4-v1",
    ]
    assert [(s.setup_id, s.run_index) for s in planned.plan][:2] == [
        ("test/room-n1-v1", 0),
        ("test/room-n1-v1", 1),
    ]
    assert len(planned.plan) == 6 and planned.where == {"n": ("1", "3..4")}
    # Each subset has its own default folder, the whole sweep keeps its plain one.
    assert default_out_dir(planned.resolved, planned.where) == Path(
        "mrscore-out/test__room-sweep-v1__n-1_3..4"
    )
    assert default_out_dir(planned.resolved) == Path("mrscore-out/test__room-sweep-v1")


# --------------------------------------------------------------------------- laser backend


def test_the_laser_backends_are_the_simulators() -> None:
    assert set(LASER_BACKENDS) == set(get_args(LaserBackend))
    assert LASER_BACKENDS[0] == "pybullet"  # the default of simulate()


def test_the_compiled_laser_is_refused_and_the_caster_is_recorded(tmp_path: Path) -> None:
    setup_file = write_setup(tmp_path / "in")
    out = tmp_path / "out"
    with pytest.raises(
        MrscoreError,
        match=r"^--laser = 'compiled': the compiled caster is a test oracle, not a caster of "
        r"runs: one setup and seed give one run, cast with pybullet's ray tests; use --laser "
        r"pybullet or leave the option out$",
    ):
        run(
            str(setup_file),
            RunOptions(out_dir=out, laser_backend="compiled", workers=1, progress=False),
        )
    assert not out.exists()

    run(str(setup_file), RunOptions(out_dir=out, workers=1, progress=False, report=False))
    run_id = "test__room-v1__nearest_frontier__greedy__r0"
    notes = read_runlog(out / "runs" / run_id).meta.notes
    assert notes["simulator"]["laser_backend"] == "pybullet"
    plan_path = out / "plan.json"
    plan = json.loads(plan_path.read_text())
    assert plan["options"]["laser_backend"] == "pybullet"

    # A folder whose runs an earlier version cast with the compiled laser is not resumed.
    plan["options"]["laser_backend"] = "compiled"
    plan_path.write_text(json.dumps(plan))
    with pytest.raises(
        MrscoreError,
        match=r"plan.json: options.laser_backend = 'compiled': these runs were cast with the "
        r"compiled laser, which no run uses any more \(it gave other runs than pybullet's for "
        r"the same seeds\); results of two casters must not mix; run it into a new --out "
        r"folder$",
    ):
        run(
            str(setup_file),
            RunOptions(out_dir=out, workers=1, resume=True, progress=False, report=False),
        )


def test_an_unknown_laser_backend_is_refused_before_anything_is_written(tmp_path: Path) -> None:
    with pytest.raises(
        MrscoreError,
        match=r"^--laser = 'optix': unknown laser backend; use one of pybullet$",
    ):
        run(
            str(write_setup(tmp_path / "in")),
            RunOptions(out_dir=tmp_path / "out", laser_backend="optix"),
        )
    assert not (tmp_path / "out").exists()


# --------------------------------------------------------------------------- resume, report


def test_resume_of_a_folder_that_does_not_exist_starts_the_run(tmp_path: Path) -> None:
    setup_file = write_setup(tmp_path / "in")
    out = tmp_path / "new" / "out"
    first = run(
        str(setup_file),
        RunOptions(out_dir=out, workers=1, resume=True, progress=False, report=False),
    )
    assert (first.planned, first.skipped, first.executed, first.failed) == (1, 0, 1, ())
    second = run(
        str(setup_file),
        RunOptions(out_dir=out, workers=1, resume=True, progress=False, report=False),
    )
    assert (second.skipped, second.executed, second.attempts) == (1, 0, 0)
    assert second.rows == first.rows


def test_a_larger_sweep_has_no_run_pages(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    # The limit is lowered so that two runs stand for a sweep too large for run pages.
    monkeypatch.setattr(sweep_module, "RUN_PAGES_MAX_RUNS", 1)
    out = tmp_path / "out"
    summary = run(
        str(write_sweep(tmp_path / "in")), RunOptions(out_dir=out, workers=1, progress=False)
    )
    assert summary.report_path == out / "report.html" and summary.report_path.is_file()
    assert _run_pages(out) == []
    assert 'href="runs/' not in summary.report_path.read_text()
