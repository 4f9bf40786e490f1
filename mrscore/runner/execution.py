"""The execution of one plan: submit the unfinished runs to an executor, keep each finished
run as it arrives, retry the attempts that raised, and rebuild the tables as runs finish.

A finished run is moved into place and its scorecard written before the next outcome is
taken (see :mod:`mrscore.runner.store`), so an interruption at any moment loses at most the
runs still executing.
"""

from __future__ import annotations

import os
import secrets
import time
from typing import TYPE_CHECKING, cast

from mrscore.runner.display import SweepDisplay
from mrscore.runner.executors import Executor, make_executor
from mrscore.runner.options import RunOptions
from mrscore.runner.plan import RunSpec
from mrscore.runner.reference import ResolvedReference
from mrscore.runner.results import crashed_scorecard, write_tables
from mrscore.runner.store import FULL_ERRNOS, RunStore
from mrscore.runner.summary import SummaryRow
from mrscore.runner.task import JobResult, RunJob, Task
from mrscore.spec.scorecard import ScoreCard

if TYPE_CHECKING:
    from mrscore.sim import LaserBackend

#: Rebuild results.parquet after a completed run at most this often (seconds); always at the end.
RESULTS_EVERY_S = 2.0


class SweepExecution:
    """The execution of one plan: submits the unfinished runs, keeps each finished one,
    retries failed attempts, and rebuilds the tables."""

    def __init__(
        self,
        store: RunStore,
        resolved: ResolvedReference,
        plan: list[RunSpec],
        cards: dict[str, ScoreCard],
        options: RunOptions,
        *,
        task: Task,
    ) -> None:
        self.store = store
        self.resolved = resolved
        self.plan = plan
        self.cards = cards
        self.crashed: dict[str, ScoreCard] = {}
        self.task = task
        self.options = options
        self.laser_backend = cast("LaserBackend", options.laser_backend)  # checked by run()
        self.setups = {s.id: s for s in resolved.setups}
        self.token = secrets.token_hex(3)
        self.attempts = 0
        self.executed = 0
        self._retrying: set[str] = set()

    def _job(self, spec: RunSpec, attempt: int) -> RunJob:
        return RunJob(
            spec=spec,
            setup=self.setups[spec.setup_id],
            staging_dir=self.store.staging_dir(spec.run_id, attempt, self.token),
            attempt=attempt,
            max_wall_s=self.options.max_wall_s,
            laser_backend=self.laser_backend,
        )

    def rebuild(self) -> list[SummaryRow]:
        """Rewrite results.parquet and summary.csv from the runs finished so far."""
        return write_tables(
            self.store,
            self.plan,
            self.setups,
            {**self.crashed, **self.cards},
            sweep_id=self.resolved.sweep_id,
        )

    def execute(self, display: SweepDisplay) -> None:
        """Run every unfinished run of the plan (and the retries of those that fail) on the
        options' executor (see :func:`mrscore.runner.make_executor`), shown on ``display``."""
        todo = [spec for spec in self.plan if spec.run_id not in self.cards]
        if len(todo) < len(self.plan):
            display.resuming(len(self.plan) - len(todo), len(self.plan))
        if not todo:
            return
        bar = display.progress_bar(len(self.plan), len(self.plan) - len(todo))
        workers = self.options.workers
        if workers is None and self.options.executor == "local":
            # One worker per CPU, but no more than there are runs: a single run executes in
            # this process rather than paying for a pool whose worker imports everything again.
            workers = max(1, min(os.cpu_count() or 1, len(todo)))
        pool = make_executor(
            self.options.executor,
            workers=workers,
            scheduler=self.options.scheduler,
            progress=bar.run_progress,
        )
        last_write = time.perf_counter()
        with bar, pool:
            display.starting(len(todo), pool.describe())
            for spec in todo:
                pool.submit(self.task, self._job(spec, 1))
                self.attempts += 1
            for outcome in pool.as_completed():
                bar.run_finished()
                self._take(outcome, pool)
                bar.runs_done(
                    len(self.cards) + len(self.crashed),
                    sum(1 for c in self.cards.values() if c.status == "success"),
                    len(self.crashed),
                    len(self._retrying),
                )
                if time.perf_counter() - last_write >= RESULTS_EVERY_S:
                    self.rebuild()
                    last_write = time.perf_counter()

    def _take(self, outcome: JobResult, pool: Executor) -> None:
        spec = outcome.job.spec
        self._retrying.discard(spec.run_id)
        if outcome.card is not None:
            _finish(self.store, outcome)
            self.cards[spec.run_id] = outcome.card
            self.executed += 1
            return
        error = outcome.error
        if error is not None and error.errno in FULL_ERRNOS:
            # Not the run's fault and no retry can succeed: stop; a resume runs it again.
            self.store.discard(outcome.job.staging_dir)
            raise OSError(error.errno, error.message)
        _record(self.store, outcome)
        if outcome.job.attempt <= self.options.retries:
            self._retrying.add(spec.run_id)
            pool.submit(self.task, self._job(spec, outcome.job.attempt + 1))
            self.attempts += 1
        else:
            self.crashed[spec.run_id] = crashed_scorecard(
                spec, self.store.failures(spec.run_id), self.setups[spec.setup_id]
            )

    def finish(self) -> list[SummaryRow]:
        """Count runs that crashed in an earlier invocation and were not retried, then
        rebuild the tables one last time."""
        for spec in self.plan:
            if spec.run_id not in self.cards and spec.run_id not in self.crashed:
                failures = self.store.failures(spec.run_id)
                if failures:
                    self.crashed[spec.run_id] = crashed_scorecard(
                        spec, failures, self.setups[spec.setup_id]
                    )
        return self.rebuild()


def _finish(store: RunStore, outcome: JobResult) -> None:
    """Move the run into place and write its scorecard: the run is finished after this."""
    from mrscore.scoring.score import write_scorecard

    assert outcome.card is not None
    job = outcome.job
    final = store.install(job.spec.run_id, job.staging_dir)
    write_scorecard(outcome.card, final / "scorecard.json")


def _record(store: RunStore, outcome: JobResult) -> None:
    """Keep the failed attempt's error; drop whatever it staged."""
    assert outcome.error is not None
    job = outcome.job
    store.discard(job.staging_dir)
    store.record_failure(
        job.spec.run_id,
        job.spec.to_json(),
        {
            "attempt": job.attempt,
            "type": outcome.error.type,
            "message": outcome.error.message,
            "traceback": outcome.error.traceback,
            "wall_s": round(outcome.wall_s, 3),
            "finished_at": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
        },
    )
