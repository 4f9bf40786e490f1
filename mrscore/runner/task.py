"""What a worker does with one run: the job it receives, the outcome it sends back, and the
default task (simulate with the reference simulator, write the RunLog, score it).

Everything here is picklable, because jobs travel to worker processes (a local process pool
or Dask workers) and outcomes travel back. A task never writes the run's final directory: it
writes the RunLog into ``job.staging_dir`` and returns the ScoreCard; the runner then moves
the directory into place and writes the scorecard, the run's completion marker. On a cluster
the output folder must therefore be on a file system that the workers share with the runner.
"""

from __future__ import annotations

import time
import traceback
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from mrscore.runner.plan import RunSpec
from mrscore.spec.scorecard import ScoreCard
from mrscore.spec.setup import Setup

if TYPE_CHECKING:
    # Only the type: importing the simulator pulls in pybullet, which a worker needs only
    # when it simulates.
    from mrscore.sim import LaserBackend

#: Receives the simulated fraction of the run done, in [0, 1].
ProgressFn = Callable[[float], None]


@dataclass(frozen=True)
class RunJob:
    """One attempt at one run, as sent to a worker.

    Attributes:
        spec: the run of the plan.
        setup: the concrete setup (with its ``base_dir``, so ground-truth files resolve).
        staging_dir: where the task writes the RunLog; it does not exist yet.
        attempt: 1 for the first attempt, 2 for the first retry, ...
        max_wall_s: wall-clock budget of the simulation in seconds (``None``: unbounded).
        laser_backend: how the simulator casts the laser beams, ``"pybullet"`` (its batched
            ray tests, the one caster); recorded by the simulator in the RunLog's
            ``meta.notes["simulator"]["laser_backend"]``.
    """

    spec: RunSpec
    setup: Setup
    staging_dir: Path
    attempt: int = 1
    max_wall_s: float | None = None
    laser_backend: LaserBackend = "pybullet"


#: A task: runs ``job`` (writing its RunLog into ``job.staging_dir``) and returns its scores.
#: It may raise anything; :func:`execute` records the error. Must be picklable (a module-level
#: function) to run in worker processes.
Task = Callable[[RunJob, ProgressFn | None], ScoreCard]


@dataclass(frozen=True)
class TaskError:
    """Why an attempt failed: exception type, message, the worker-side traceback text, and
    the ``errno`` of an :class:`OSError` (``None`` for anything else)."""

    type: str
    message: str
    traceback: str
    errno: int | None = None


@dataclass(frozen=True)
class JobResult:
    """The result of one attempt: a ScoreCard, or the error it raised.

    Attributes:
        job: the attempt.
        card: the scores when the task returned, else ``None``.
        error: the error when it raised, else ``None``.
        wall_s: wall-clock seconds the attempt took in the worker.
    """

    job: RunJob
    card: ScoreCard | None
    error: TaskError | None
    wall_s: float

    @property
    def ok(self) -> bool:
        """True when the task returned a ScoreCard."""
        return self.card is not None


def execute(task: Task, job: RunJob, progress: ProgressFn | None = None) -> JobResult:
    """Run ``task`` on ``job`` in the current process and capture any error it raises.

    Only ``KeyboardInterrupt`` and ``SystemExit`` propagate: everything else is a failed
    attempt, recorded with its traceback text (formatted here, in the worker, where the frames
    still exist).
    """
    start = time.perf_counter()
    try:
        card = task(job, progress)
    except Exception as exc:
        error = TaskError(
            type=type(exc).__name__,
            message=str(exc),
            traceback="".join(traceback.format_exception(exc)),
            errno=exc.errno if isinstance(exc, OSError) else None,
        )
        return JobResult(job=job, card=None, error=error, wall_s=time.perf_counter() - start)
    if not isinstance(card, ScoreCard):
        error = TaskError(
            type="TypeError",
            message=f"the task returned {type(card).__name__}, not a ScoreCard",
            traceback="",
        )
        return JobResult(job=job, card=None, error=error, wall_s=time.perf_counter() - start)
    return JobResult(job=job, card=card, error=None, wall_s=time.perf_counter() - start)


def simulate_and_score(job: RunJob, progress: ProgressFn | None = None) -> ScoreCard:
    """The default task: simulate ``job`` with :func:`mrscore.sim.simulate`, write the RunLog
    into ``job.staging_dir`` and score it with :func:`mrscore.scoring.score.score_run`.

    Raises whatever the simulator or the scorer raise (the runner records it as a failed
    attempt).
    """
    # Imported here so that workers pay for pybullet only when they simulate, and so that the
    # runner's machinery works with any injected task.
    from mrscore.runlog.io import write_runlog
    from mrscore.scoring.score import score_run
    from mrscore.sim import simulate

    spec = job.spec
    runlog = simulate(
        job.setup,
        explorer=spec.explorer,
        merger=spec.merger,
        seed=spec.seed,
        run_index=spec.run_index,
        progress=progress,
        max_wall_s=job.max_wall_s,
        laser_backend=job.laser_backend,
    )
    # The run's id is the plan's, whatever the simulator chose, so that the RunLog, its
    # directory and its ScoreCard agree.
    runlog.meta = runlog.meta.model_copy(update={"run_id": spec.run_id})
    write_runlog(runlog, job.staging_dir)
    return score_run(runlog, job.setup)
