"""Runs and sweeps: the run matrix, the executors (local process pool, Dask), and the runner
that writes every finished run atomically, resumes interrupted sweeps and retries crashed runs.
"""

from mrscore.runner.executors import (
    DaskExecutor,
    Executor,
    InProcessExecutor,
    LocalExecutor,
    make_executor,
)
from mrscore.runner.options import RunOptions
from mrscore.runner.plan import RunSpec, build_plan, make_run_id
from mrscore.runner.reference import ResolvedReference, resolve_reference
from mrscore.runner.store import RunStore
from mrscore.runner.summary import SummaryRow
from mrscore.runner.sweep import RunSummary, run
from mrscore.runner.task import JobResult, RunJob, Task, TaskError, execute, simulate_and_score

__all__ = [
    "DaskExecutor",
    "Executor",
    "InProcessExecutor",
    "JobResult",
    "LocalExecutor",
    "ResolvedReference",
    "RunJob",
    "RunOptions",
    "RunSpec",
    "RunStore",
    "RunSummary",
    "SummaryRow",
    "Task",
    "TaskError",
    "build_plan",
    "execute",
    "make_executor",
    "make_run_id",
    "resolve_reference",
    "run",
    "simulate_and_score",
]
