"""What a run or sweep shows on the console.

On stderr, while it runs (:class:`SweepDisplay`): the resume note, the start note, and a
progress bar over the runs with one line for the run executing in this process. On stdout
(:func:`stdout_console`): the plan of ``--list`` (:func:`print_plan`), the summary table
(:func:`mrscore.runner.summary.print_summary`), then the counts and the paths written
(:func:`print_outcome`).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from rich.console import Console
from rich.progress import (
    BarColumn,
    MofNCompleteColumn,
    Progress,
    TaskID,
    TextColumn,
    TimeElapsedColumn,
    TimeRemainingColumn,
)
from rich.table import Table

from mrscore.runner.plan import where_text

if TYPE_CHECKING:
    from mrscore.runner.reference import PlannedSweep
    from mrscore.runner.summary import RunSummary


def stdout_console() -> Console:
    """stdout; wide when it is a file or a pipe, so the summary table is not squeezed."""
    console = Console()
    return console if console.is_terminal else Console(width=160)


class SweepDisplay:
    """The notes and the progress bar of a sweep, on stderr; silent unless ``enabled``."""

    def __init__(self, enabled: bool, console: Console | None = None) -> None:
        self.enabled = enabled
        self.console = Console(stderr=True) if console is None else console

    def resuming(self, finished: int, total: int) -> None:
        """Say that ``finished`` of the ``total`` planned runs are on disk already."""
        if self.enabled:
            self.console.print(
                f"resuming: {finished} of {total} runs already finished, {total - finished} to run"
            )

    def starting(self, count: int, pool: str) -> None:
        """Say that ``count`` runs start on ``pool`` (an executor's ``describe()``)."""
        if self.enabled:
            self.console.print(f"running {count} runs {pool}")

    def progress_bar(self, total: int, done: int) -> RunProgress:
        """The bar over the ``total`` runs of the plan, ``done`` of them finished already."""
        return RunProgress(self.enabled, total, done, self.console)


class RunProgress:
    """The progress bar over runs, plus one line for the run executing in this process."""

    def __init__(self, enabled: bool, total: int, done: int, console: Console) -> None:
        self.enabled = enabled
        self._progress = Progress(
            TextColumn("[bold]{task.description}"),
            BarColumn(),
            MofNCompleteColumn(),
            TextColumn("{task.fields[status]}"),
            TimeElapsedColumn(),
            TextColumn("ETA"),
            TimeRemainingColumn(),
            console=console,
            disable=not enabled,
            transient=False,
        )
        self._runs: TaskID = self._progress.add_task("runs", total=total, completed=done, status="")
        self._current: TaskID | None = None
        self._current_id: str | None = None
        self._last_fraction = -1.0

    def __enter__(self) -> RunProgress:
        self._progress.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self._progress.stop()

    def runs_done(self, done: int, successes: int, failed: int, retrying: int) -> None:
        """``done`` runs of the plan finished or crashed for good, and how they went."""
        status = f"{successes} ok, {failed} failed" + (f", {retrying} retrying" if retrying else "")
        self._progress.update(self._runs, completed=done, status=status)

    def run_progress(self, run_id: str, fraction: float) -> None:
        """Simulated fraction of the run executing in this process (throttled)."""
        if not self.enabled:
            return
        current = self._current
        if current is None or run_id != self._current_id:
            if current is not None:
                self._progress.remove_task(current)
            current = self._progress.add_task(f"  {run_id}", total=1.0, status="sim time")
            self._current = current
            self._current_id = run_id
            self._last_fraction = -1.0
        if fraction - self._last_fraction >= 0.01 or fraction >= 1.0:
            self._last_fraction = fraction
            self._progress.update(current, completed=min(max(fraction, 0.0), 1.0))

    def run_finished(self) -> None:
        """Drop the line of the run that just finished in this process."""
        if self._current is not None:
            self._progress.remove_task(self._current)
            self._current = None
            self._current_id = None


def print_plan(planned: PlannedSweep, laser_backend: str, console: Console) -> None:
    """The plan as a table: one row per run, in the order the runs are submitted; then one
    line counting the runs and setups (nothing runs)."""
    table = Table(title=f"plan of {planned.resolved.reference}", title_justify="left")
    for column in ("run id", "setup", "explorer", "merger", "run", "seed"):
        table.add_column(column, justify="right" if column in ("run", "seed") else "left")
    for spec in planned.plan:
        table.add_row(
            spec.run_id,
            spec.setup_id,
            spec.explorer,
            spec.merger,
            str(spec.run_index),
            str(spec.seed),
        )
    console.print(table)
    subset = f" ({where_text(planned.where)})" if planned.where else ""
    console.print(
        f"{len(planned.plan)} runs of {len(planned.resolved.setups)} setups{subset} with the "
        f"{laser_backend} laser; nothing was run"
    )


def print_outcome(summary: RunSummary, console: Console) -> None:
    """What a finished invocation did: the counts, each crashed run with its error file, and
    the paths written."""
    console.print(
        f"{summary.planned} runs: {summary.skipped} already done, {summary.executed} run now, "
        f"{summary.successes} successful, {len(summary.failed)} crashed "
        f"({summary.wall_s:.1f} s)"
    )
    for run_id in summary.failed:
        console.print(
            f"  crashed: {run_id} (see {summary.out_dir / 'runs' / run_id / 'error.json'})"
        )
    console.print(f"runs:    {summary.out_dir / 'runs'}")
    console.print(f"results: {summary.results_path}")
    console.print(f"summary: {summary.summary_path}")
    console.print(f"plan:    {summary.plan_path}")
    if summary.report_path is not None:
        console.print(f"report:  {summary.report_path}")
