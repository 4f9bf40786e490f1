"""Executors: where the runs of a sweep execute.

Every executor has the same small shape (:class:`Executor`): jobs are submitted one by one,
and :meth:`Executor.as_completed` yields their outcomes in completion order, including those of
jobs submitted while iterating (the runner resubmits failed attempts that way).

- :class:`InProcessExecutor` runs jobs one after the other in this process (``workers=1``);
  it is the only one that reports the simulated-time progress of the running job.
- :class:`LocalExecutor` runs them on a local process pool. Workers are started with the
  ``spawn`` method: pybullet is not safe to use in a child forked after it connected.
- :class:`DaskExecutor` runs them on Dask distributed: a scheduler given by address (for
  example one started by dask-jobqueue on a PBS or SLURM cluster) or a local cluster of
  single-threaded worker processes.
"""

from __future__ import annotations

import contextlib
import multiprocessing
import os
import threading
from collections import deque
from collections.abc import Callable, Iterator
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from types import TracebackType
from typing import Any, Literal, Protocol

from mrscore.errors import MrscoreError, problem
from mrscore.runner.task import JobResult, ProgressFn, RunJob, Task, TaskError, execute

#: Receives ``(run_id, simulated fraction done)`` while a job runs in this process.
JobProgressFn = Callable[[str, float], None]

ExecutorName = Literal["local", "dask"]


class Executor(Protocol):
    """Runs jobs and yields their outcomes as they complete.

    Use as a context manager: entering starts the workers, leaving stops them.
    """

    def __enter__(self) -> Executor:
        """Start the workers."""
        ...

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        """Stop the workers; jobs not yet finished are abandoned."""
        ...

    @property
    def workers(self) -> int:
        """How many jobs run at the same time."""
        ...

    def describe(self) -> str:
        """Where jobs run, e.g. ``on a local process pool of 2 workers``."""
        ...

    def submit(self, task: Task, job: RunJob) -> None:
        """Queue ``task(job)``."""
        ...

    def as_completed(self) -> Iterator[JobResult]:
        """Outcomes of the submitted jobs in completion order, until none is pending.

        Jobs submitted during the iteration are part of it. A job whose worker died yields a
        failed outcome (error type ``WorkerDied``) instead of raising.
        """
        ...


def _worker_died(job: RunJob, exc: BaseException) -> JobResult:
    error = TaskError(
        type="WorkerDied",
        message=f"the worker process running it died ({type(exc).__name__}: {exc})",
        traceback="",
    )
    return JobResult(job=job, card=None, error=error, wall_s=0.0)


def _reporter(callback: JobProgressFn, job: RunJob) -> ProgressFn:
    run_id = job.spec.run_id

    def report(fraction: float) -> None:
        callback(run_id, fraction)

    return report


class InProcessExecutor:
    """Runs jobs one at a time in this process, reporting each job's simulated progress."""

    def __init__(self, progress: JobProgressFn | None = None) -> None:
        self._queue: deque[tuple[Task, RunJob]] = deque()
        self._progress = progress

    def __enter__(self) -> InProcessExecutor:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self._queue.clear()

    @property
    def workers(self) -> int:
        return 1

    def describe(self) -> str:
        return "in this process"

    def submit(self, task: Task, job: RunJob) -> None:
        self._queue.append((task, job))

    def as_completed(self) -> Iterator[JobResult]:
        while self._queue:
            task, job = self._queue.popleft()
            report = None if self._progress is None else _reporter(self._progress, job)
            yield execute(task, job, report)


def _worker_count(workers: int | None) -> int:
    """``workers``, or one per CPU when it is ``None``.

    Raises:
        MrscoreError: ``workers < 1``.
    """
    if workers is not None and workers < 1:
        raise MrscoreError(
            problem(None, "--workers", workers, "must be at least 1", "give --workers 1 or more")
        )
    return (os.cpu_count() or 1) if workers is None else workers


#: Consecutive broken pools, with no job finished in between, after which the pool gives up.
_MAX_BARREN_POOLS = 3


def exit_with_parent() -> None:
    """Pool-worker initializer: end this worker as soon as the process that started it dies.

    A ``mrscore run`` killed with SIGKILL cannot shut its pool down; its workers would finish
    the run they hold and then wait for ever to hand the result to a parent that is gone.
    The runs already finished are on disk, and the resumed run redoes the others.
    """
    parent = multiprocessing.parent_process()
    if parent is None:
        return

    def watch() -> None:
        parent.join()  # returns when the parent's sentinel closes: the parent has exited
        os._exit(1)

    threading.Thread(target=watch, name="mrscore-parent-watch", daemon=True).start()


class LocalExecutor:
    """Runs jobs on a pool of ``workers`` local processes (default: one per CPU).

    With ``workers == 1`` use :class:`InProcessExecutor` instead (see :func:`make_executor`):
    a pool of one only adds start-up time. A worker that dies (a crash in native code, the
    out-of-memory killer) breaks the pool; the jobs it held come back as failed outcomes and a
    new pool takes the remaining ones.
    """

    def __init__(self, workers: int | None = None, *, start_method: str = "spawn") -> None:
        n = _worker_count(workers)
        self._workers = n
        self._context = multiprocessing.get_context(start_method)
        self._pool: ProcessPoolExecutor | None = None
        self._pending: dict[Future[JobResult], RunJob] = {}
        # Pools that broke in a row without a single job finishing: workers that die at
        # start-up (a main module they cannot import) would otherwise burn every retry.
        self._barren_pools = 0

    def _new_pool(self) -> ProcessPoolExecutor:
        return ProcessPoolExecutor(
            max_workers=self._workers, mp_context=self._context, initializer=exit_with_parent
        )

    def __enter__(self) -> LocalExecutor:
        self._pool = self._new_pool()
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        if self._pool is not None:
            if exc_type is not None:
                _terminate_workers(self._pool)
            self._pool.shutdown(wait=exc_type is None, cancel_futures=True)
            self._pool = None
        self._pending.clear()

    @property
    def workers(self) -> int:
        return self._workers

    def describe(self) -> str:
        return f"on a local process pool of {self._workers} workers"

    def submit(self, task: Task, job: RunJob) -> None:
        if self._pool is None:
            msg = "submit() outside of the executor's with-block"
            raise RuntimeError(msg)
        try:
            future = self._pool.submit(execute, task, job)
        except BrokenProcessPool:
            self._pool.shutdown(wait=False, cancel_futures=True)
            self._pool = self._new_pool()
            future = self._pool.submit(execute, task, job)
        self._pending[future] = job

    def as_completed(self) -> Iterator[JobResult]:
        while self._pending:
            done, _ = wait(list(self._pending), return_when=FIRST_COMPLETED)
            broken = False
            outcomes: list[JobResult] = []
            for future in done:
                job = self._pending.pop(future)
                try:
                    outcomes.append(future.result())
                    self._barren_pools = 0
                except BrokenProcessPool as exc:
                    broken = True
                    outcomes.append(_worker_died(job, exc))
            if broken:
                self._barren_pools += 1
                if self._barren_pools >= _MAX_BARREN_POOLS:
                    raise MrscoreError(
                        problem(
                            None,
                            "--workers",
                            self._workers,
                            f"worker processes died {self._barren_pools} times in a row "
                            "before finishing any run",
                            "check that the machine has memory to spare, and when calling "
                            "from Python run from a script file guarded by "
                            "if __name__ == '__main__' (or use workers=1)",
                        )
                    )
            yield from outcomes
            if broken and self._pool is not None:
                # Every job still pending on the broken pool fails with it; start a fresh
                # pool for whatever the caller submits next (typically those retries).
                self._pool.shutdown(wait=False, cancel_futures=True)
                self._pool = self._new_pool()


def _terminate_workers(pool: ProcessPoolExecutor) -> None:
    """Stop the pool's workers now (on Ctrl-C or an error), not after their current runs.

    concurrent.futures has no public way to do this; its process table is reached defensively.
    Whatever a stopped worker was running is not finished and a resumed sweep redoes it.
    """
    processes = getattr(pool, "_processes", None) or {}
    for process in list(processes.values()):
        with contextlib.suppress(Exception):
            process.terminate()


class DaskExecutor:
    """Runs jobs on Dask distributed.

    Args:
        scheduler_address: address of a running scheduler (``tcp://host:8786``), e.g. one of a
            dask-jobqueue ``SLURMCluster``/``PBSCluster``; ``None`` starts a local cluster.
        workers: worker processes of the local cluster (default: one per CPU), each with one
            thread (the simulator is single-threaded and holds the GIL). Ignored with an
            address.
        connect_timeout_s: how long to try reaching the scheduler, seconds.

    Raises:
        MrscoreError: dask.distributed is not installed, or the scheduler cannot be reached
            (on entering).
    """

    def __init__(
        self,
        scheduler_address: str | None = None,
        workers: int | None = None,
        *,
        connect_timeout_s: float = 20.0,
    ) -> None:
        n = _worker_count(workers)
        self._address = scheduler_address
        self._workers = n
        self._timeout_s = connect_timeout_s
        self._cluster: Any = None
        self._client: Any = None
        self._completed: Any = None
        self._jobs: dict[str, RunJob] = {}
        self._submitted = 0

    def __enter__(self) -> DaskExecutor:
        try:
            import logging

            import distributed
        except ImportError:
            raise MrscoreError(
                problem(
                    None,
                    "--executor",
                    "dask",
                    "needs dask.distributed, which is not installed",
                    'install it with pip install "mrscore[dask]"',
                )
            ) from None
        # distributed's constructors are untyped; everything taken from it is held as Any.
        dist: Any = distributed
        try:
            if self._address is None:
                self._cluster = dist.LocalCluster(
                    n_workers=self._workers,
                    threads_per_worker=1,
                    processes=True,
                    dashboard_address=None,
                    silence_logs=logging.ERROR,
                )
                self._client = dist.Client(self._cluster)
            else:
                self._client = dist.Client(self._address, timeout=f"{self._timeout_s}s")
                self._workers = max(
                    1,
                    sum(
                        int(w.get("nthreads", 1))
                        for w in self._client.scheduler_info().get("workers", {}).values()
                    ),
                )
        except (OSError, TimeoutError) as exc:
            self.__exit__(None, None, None)
            raise MrscoreError(
                problem(
                    None,
                    "--scheduler",
                    self._address,
                    f"cannot reach the Dask scheduler ({exc})",
                    "start the scheduler first or check the address (tcp://host:port)",
                )
            ) from None
        self._completed = dist.as_completed()
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        if self._client is not None:
            self._client.close()
            self._client = None
        if self._cluster is not None:
            self._cluster.close()
            self._cluster = None
        self._completed = None
        self._jobs.clear()

    @property
    def workers(self) -> int:
        return self._workers

    def describe(self) -> str:
        if self._address is None:
            return f"on a local Dask cluster of {self._workers} workers"
        return f"on the Dask scheduler at {self._address} ({self._workers} worker threads)"

    def submit(self, task: Task, job: RunJob) -> None:
        if self._client is None or self._completed is None:
            msg = "submit() outside of the executor's with-block"
            raise RuntimeError(msg)
        # The staging directory's name is unique per run, attempt and invocation: a task still
        # running for a killed earlier invocation never lends its result to this one.
        self._submitted += 1
        key = f"{job.staging_dir.name.lstrip('.')}-{self._submitted}"
        future = self._client.submit(execute, task, job, None, key=key, pure=False)
        self._jobs[future.key] = job
        self._completed.add(future)

    def as_completed(self) -> Iterator[JobResult]:
        if self._completed is None:
            return
        for future in self._completed:
            job = self._jobs.pop(future.key)
            try:
                outcome = future.result()
            except Exception as exc:
                # execute() catches the task's own errors, so this is the infrastructure: a
                # worker killed repeatedly (KilledWorker), a lost connection.
                outcome = _worker_died(job, exc)
            future.release()
            yield outcome


def make_executor(
    name: str,
    *,
    workers: int | None = None,
    scheduler: str | None = None,
    progress: JobProgressFn | None = None,
) -> Executor:
    """The executor called ``name`` (``local`` or ``dask``).

    ``local`` with one worker runs in this process (and reports per-run progress to
    ``progress``); with more it uses a process pool. ``scheduler`` is only for ``dask``.

    Raises:
        MrscoreError: unknown name, ``workers < 1``, or ``scheduler`` without ``dask``.
    """
    n = _worker_count(workers)
    if name == "local":
        if scheduler is not None:
            raise MrscoreError(
                problem(
                    None,
                    "--scheduler",
                    scheduler,
                    "is only used by the dask executor",
                    "add --executor dask or drop --scheduler",
                )
            )
        if n == 1:
            return InProcessExecutor(progress)
        return LocalExecutor(n)
    if name == "dask":
        return DaskExecutor(scheduler, workers)
    raise MrscoreError(
        problem(None, "--executor", name, "unknown executor", "use one of local, dask")
    )
