"""The executors run jobs in this process, on a local process pool and on a real Dask local
cluster, and all yield the same outcomes; failures come back as outcomes, never as raises."""

from __future__ import annotations

import os
import sys
from pathlib import Path

import pytest
from runner_helpers import (
    always_dying_task,
    dying_task,
    failing_task,
    meeting_seed_task,
    seed_task,
    tiny_setup,
)

from mrscore.errors import MrscoreError
from mrscore.runner.executors import (
    DaskExecutor,
    Executor,
    InProcessExecutor,
    LocalExecutor,
    make_executor,
)
from mrscore.runner.plan import build_plan
from mrscore.runner.task import JobResult, RunJob, Task


def _jobs(tmp_path: Path, n: int = 4) -> list[RunJob]:
    setup = tiny_setup(runs=n)
    plan = build_plan([setup], ["h"], explorers=["e"], mergers=["m"])
    return [RunJob(spec=s, setup=setup, staging_dir=tmp_path / s.run_id) for s in plan]


def _run_all(executor: Executor, task: Task, jobs: list[RunJob]) -> list[JobResult]:
    with executor:
        for job in jobs:
            executor.submit(task, job)
        return list(executor.as_completed())


def _values(outcomes: list[JobResult]) -> dict[str, float | None]:
    out: dict[str, float | None] = {}
    for o in outcomes:
        assert o.card is not None, o.error
        out[o.job.spec.run_id] = o.card.metrics["exploration_time"].value
    return out


def test_in_process_reports_progress_per_run(tmp_path: Path) -> None:
    seen: list[tuple[str, float]] = []
    jobs = _jobs(tmp_path, 2)
    outcomes = _run_all(InProcessExecutor(lambda rid, f: seen.append((rid, f))), seed_task, jobs)
    assert [o.job.spec.run_id for o in outcomes] == [j.spec.run_id for j in jobs]
    assert seen == [
        (jobs[0].spec.run_id, 0.5),
        (jobs[0].spec.run_id, 1.0),
        (jobs[1].spec.run_id, 0.5),
        (jobs[1].spec.run_id, 1.0),
    ]
    assert (tmp_path / jobs[0].spec.run_id / "pid.txt").read_text() == str(os.getpid())


def test_process_pool_gives_the_in_process_results(tmp_path: Path) -> None:
    jobs = _jobs(tmp_path / "a")
    expected = _values(_run_all(InProcessExecutor(), seed_task, jobs))
    pool_jobs = _jobs(tmp_path / "b")
    outcomes = _run_all(LocalExecutor(2), meeting_seed_task, pool_jobs)
    assert _values(outcomes) == expected
    pids = {(j.staging_dir / "pid.txt").read_text() for j in pool_jobs}
    assert str(os.getpid()) not in pids  # ran in worker processes
    assert len(pids) == 2  # both workers, busy at the same time


def test_errors_come_back_with_their_traceback(tmp_path: Path) -> None:
    (outcome,) = _run_all(InProcessExecutor(), failing_task, _jobs(tmp_path, 1))
    assert outcome.card is None and outcome.error is not None
    assert outcome.error.type == "RuntimeError"
    assert outcome.error.message == "boom in test__room-v1__e__m__r0 attempt 1"
    assert "failing_task" in outcome.error.traceback


def test_a_dead_worker_is_a_failed_outcome_and_the_pool_recovers(tmp_path: Path) -> None:
    (job,) = _jobs(tmp_path, 1)
    with LocalExecutor(2) as pool:
        pool.submit(dying_task, job)
        outcomes = []
        for outcome in pool.as_completed():
            outcomes.append(outcome)
            if not outcome.ok:
                # Resubmitting while iterating is how the runner retries.
                pool.submit(dying_task, RunJob(job.spec, job.setup, job.staging_dir, attempt=2))
    assert [o.ok for o in outcomes] == [False, True]
    assert outcomes[0].error is not None and outcomes[0].error.type == "WorkerDied"


def test_workers_that_always_die_stop_the_pool_with_one_line(tmp_path: Path) -> None:
    (job,) = _jobs(tmp_path, 1)
    failures = 0
    with (
        pytest.raises(
            MrscoreError, match=r"--workers = 2: worker processes died 3 times in a row before"
        ),
        LocalExecutor(2) as pool,
    ):
        pool.submit(always_dying_task, job)
        for outcome in pool.as_completed():
            failures += 1
            pool.submit(
                always_dying_task,
                RunJob(job.spec, job.setup, job.staging_dir, attempt=outcome.job.attempt + 1),
            )
    assert failures == 2  # the third broken pool raises instead of yielding


def test_dask_local_cluster_gives_the_same_results(tmp_path: Path) -> None:
    expected = _values(_run_all(InProcessExecutor(), seed_task, _jobs(tmp_path / "a")))
    jobs = _jobs(tmp_path / "b")
    executor = DaskExecutor(None, workers=2)
    with executor:
        assert executor.describe() == "on a local Dask cluster of 2 workers"
        for job in jobs:
            executor.submit(seed_task, job)
        outcomes = []
        for outcome in executor.as_completed():
            outcomes.append(outcome)
            if outcome.job.attempt == 1 and outcome.job.spec.run_index == 0:
                executor.submit(
                    failing_task, RunJob(jobs[0].spec, jobs[0].setup, tmp_path / "fail", attempt=2)
                )
    by_attempt = {(o.job.spec.run_id, o.job.attempt): o for o in outcomes}
    assert len(outcomes) == 5
    failed = by_attempt[(jobs[0].spec.run_id, 2)]
    assert failed.error is not None and failed.error.type == "RuntimeError"
    assert _values([o for o in outcomes if o.job.attempt == 1]) == expected


def test_missing_dask_names_the_install_command(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(sys.modules, "distributed", None)
    with pytest.raises(MrscoreError, match=r'pip install "mrscore\[dask\]"'), DaskExecutor():
        pass


def test_unreachable_scheduler_is_one_line() -> None:
    with (
        pytest.raises(MrscoreError, match=r"^--scheduler = 'tcp://127.0.0.1:1': cannot reach"),
        DaskExecutor("tcp://127.0.0.1:1", connect_timeout_s=0.5),
    ):
        pass


def test_make_executor_choices_and_errors() -> None:
    assert isinstance(make_executor("local", workers=1), InProcessExecutor)
    assert isinstance(make_executor("local", workers=2), LocalExecutor)
    assert isinstance(make_executor("dask", workers=2), DaskExecutor)
    with pytest.raises(MrscoreError, match=r"--executor = 'slurm': unknown executor; use one of"):
        make_executor("slurm")
    with pytest.raises(MrscoreError, match=r"--workers = 0: must be at least 1"):
        make_executor("local", workers=0)
    with pytest.raises(MrscoreError, match=r"--scheduler = 'tcp://x:1': is only used by the dask"):
        make_executor("local", scheduler="tcp://x:1")
